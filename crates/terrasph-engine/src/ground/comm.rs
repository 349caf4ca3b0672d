//! The communicator of a decomposed run (`services::halo`): the ranks that own the
//! sub-domains and the few collective operations the engine needs of them. A run without a
//! [`Comm`] resource is one process and calls none of this.
//!
//! The engine names no message-passing library: [`Communicator`] is implemented over MPI by
//! the CLI's `mpi` feature, and in-process by [`ThreadComm`] (ranks as threads, for tests and
//! for trying a decomposition on one machine). Every reduction here is done in rank order on
//! every rank, so all ranks get the same bits.

use bevy_ecs::prelude::*;
use std::sync::{Arc, Barrier, Mutex};

/// What the engine needs of the ranks. Every call is collective: all ranks make it, in the
/// same order.
pub trait Communicator: Send + Sync {
    /// This rank, 0-based.
    fn rank(&self) -> usize;
    /// Number of ranks.
    fn size(&self) -> usize;
    /// `sends[r]` goes to rank r (one entry per rank, this rank's own included); returns what
    /// each rank sent to this one, in rank order.
    fn exchange(&self, sends: Vec<Vec<u8>>) -> Vec<Vec<u8>>;
    /// Every rank's `bytes`, in rank order, on every rank.
    fn all_gather(&self, bytes: &[u8]) -> Vec<Vec<u8>> {
        self.exchange(vec![bytes.to_vec(); self.size()])
    }
}

/// The communicator of a decomposed run, as a world resource.
#[derive(Resource, Clone)]
pub struct Comm(pub Arc<dyn Communicator>);

impl std::fmt::Debug for Comm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Comm(rank {} of {})", self.rank(), self.size())
    }
}

impl Comm {
    /// This rank.
    pub fn rank(&self) -> usize {
        self.0.rank()
    }
    /// Number of ranks.
    pub fn size(&self) -> usize {
        self.0.size()
    }
    /// Every rank's `values` (the same length on every rank), in rank order.
    pub fn gather_f64(&self, values: &[f64]) -> Vec<Vec<f64>> {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.0
            .all_gather(&bytes)
            .iter()
            .map(|b| b.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))).collect())
            .collect()
    }
    /// The element-wise sums of `values` over the ranks, added in rank order.
    pub fn sum_f64(&self, values: &[f64]) -> Vec<f64> {
        let all = self.gather_f64(values);
        let mut out = vec![0.0; values.len()];
        for r in &all {
            for (o, v) in out.iter_mut().zip(r) {
                *o += v;
            }
        }
        out
    }
    /// Whether `flag` holds on any rank.
    pub fn any(&self, flag: bool) -> bool {
        self.0.all_gather(&[flag as u8]).iter().any(|b| b.first() == Some(&1))
    }
}

/// A communicator that clocks its calls: the wall time this rank spent in them, waiting for
/// the slower ranks included (`Simulation::decompose` wraps the given one in it, so a rank's
/// compute time is its wall time less this; the re-balancing of `services::halo` compares
/// the ranks' compute times).
pub struct Clocked {
    inner: Arc<dyn Communicator>,
    nanos: std::sync::atomic::AtomicU64,
}

impl std::fmt::Debug for Clocked {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Clocked(rank {} of {}, {} s in calls)", self.rank(), self.size(), self.seconds())
    }
}

impl Clocked {
    /// `inner`, clocked.
    pub fn new(inner: Arc<dyn Communicator>) -> Self {
        Clocked { inner, nanos: std::sync::atomic::AtomicU64::new(0) }
    }
    /// Seconds spent in calls so far.
    pub fn seconds(&self) -> f64 {
        self.nanos.load(std::sync::atomic::Ordering::Relaxed) as f64 * 1e-9
    }
    fn clock<T>(&self, f: impl FnOnce() -> T) -> T {
        let t = std::time::Instant::now();
        let out = f();
        let ns = u64::try_from(t.elapsed().as_nanos()).unwrap_or(u64::MAX);
        self.nanos.fetch_add(ns, std::sync::atomic::Ordering::Relaxed);
        out
    }
}

impl Communicator for Clocked {
    fn rank(&self) -> usize {
        self.inner.rank()
    }
    fn size(&self) -> usize {
        self.inner.size()
    }
    fn exchange(&self, sends: Vec<Vec<u8>>) -> Vec<Vec<u8>> {
        self.clock(|| self.inner.exchange(sends))
    }
    fn all_gather(&self, bytes: &[u8]) -> Vec<Vec<u8>> {
        self.clock(|| self.inner.all_gather(bytes))
    }
}

/// The clock of a decomposed run's communicator (a resource beside [`Comm`]).
#[derive(Resource, Clone)]
pub struct CommClock(pub Arc<Clocked>);

impl std::fmt::Debug for CommClock {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CommClock({} s)", self.0.seconds())
    }
}

/// Ranks as threads of one process: [`ThreadComm::group`] makes `n` communicators that
/// exchange through shared memory, one for each thread that runs a rank. A rank blocks in
/// each call until every rank has made it, so give each rank's thread its own rayon pool.
#[derive(Clone, Debug)]
pub struct ThreadComm {
    rank: usize,
    shared: Arc<Shared>,
}

#[derive(Debug)]
struct Shared {
    size: usize,
    barrier: Barrier,
    /// `slots[from][to]`: the message from one rank to another in the current call.
    slots: Mutex<Vec<Vec<Vec<u8>>>>,
}

impl ThreadComm {
    /// `n` connected ranks, 0 to n − 1.
    pub fn group(n: usize) -> Vec<ThreadComm> {
        let shared = Arc::new(Shared {
            size: n,
            barrier: Barrier::new(n),
            slots: Mutex::new(vec![vec![Vec::new(); n]; n]),
        });
        (0..n).map(|rank| ThreadComm { rank, shared: shared.clone() }).collect()
    }
}

impl Communicator for ThreadComm {
    fn rank(&self) -> usize {
        self.rank
    }
    fn size(&self) -> usize {
        self.shared.size
    }
    fn exchange(&self, sends: Vec<Vec<u8>>) -> Vec<Vec<u8>> {
        let n = self.size();
        assert_eq!(sends.len(), n, "one message per rank");
        {
            let mut slots = self.shared.slots.lock().unwrap_or_else(|p| p.into_inner());
            slots[self.rank] = sends;
        }
        self.shared.barrier.wait();
        let received = {
            let mut slots = self.shared.slots.lock().unwrap_or_else(|p| p.into_inner());
            (0..n).map(|from| std::mem::take(&mut slots[from][self.rank])).collect()
        };
        // nobody writes the next call's messages before everyone has read this one's
        self.shared.barrier.wait();
        received
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_thread_ranks_exchange_gather_and_sum_in_rank_order() {
        let comms = ThreadComm::group(3);
        let out: Vec<(Vec<Vec<u8>>, Vec<f64>, bool)> = std::thread::scope(|s| {
            let handles: Vec<_> = comms
                .into_iter()
                .map(|c| {
                    s.spawn(move || {
                        let r = c.rank() as u8;
                        let got = c.exchange((0..3).map(|to| vec![r, to as u8]).collect());
                        let comm = Comm(Arc::new(c));
                        let sum = comm.sum_f64(&[r as f64, 0.1]);
                        let any = comm.any(r == 2);
                        (got, sum, any)
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for (me, (got, sum, any)) in out.iter().enumerate() {
            assert_eq!(got, &(0..3).map(|from| vec![from as u8, me as u8]).collect::<Vec<_>>());
            assert_eq!(sum, &vec![3.0, 0.1 + 0.1 + 0.1]);
            assert!(*any);
        }
    }
}
