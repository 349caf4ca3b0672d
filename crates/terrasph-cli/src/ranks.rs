//! The ranks of `mpirun -n N terrasph run …` (the `mpi` feature): the MPI communicator the
//! engine's decomposition exchanges through (`terrasph_engine::services::halo`). A terrasph
//! built without the feature refuses to run under a launcher of several ranks rather than
//! run N copies of the same scene into the same folder.

use crate::error::CliError;
use terrasph_engine::ground::comm::Comm;

/// The ranks this process was launched among, from the launcher's environment (Open MPI's
/// `OMPI_COMM_WORLD_SIZE`, MPICH's and Slurm's `PMI_SIZE`); `None` when not launched by one.
pub fn launched_size() -> Option<usize> {
    ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE"]
        .iter()
        .find_map(|k| std::env::var(k).ok())
        .and_then(|v| v.trim().parse().ok())
}

/// This process's place among its ranks, and what keeps MPI initialised while it lives.
pub struct Ranks {
    /// The communicator the simulation is decomposed over.
    pub comm: Comm,
    /// This rank.
    pub rank: usize,
    /// Number of ranks.
    pub size: usize,
    #[cfg(feature = "mpi")]
    _link: mpi_link::MpiLink,
}

impl std::fmt::Debug for Ranks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Ranks(rank {} of {})", self.rank, self.size)
    }
}

/// The ranks of this run: `None` in one process (not launched by `mpirun`, or by `mpirun
/// -n 1`); with the `mpi` feature, MPI initialised and this rank's communicator.
pub fn from_launcher() -> Result<Option<Ranks>, CliError> {
    match launched_size() {
        None | Some(0 | 1) => Ok(None),
        Some(n) => start(n),
    }
}

#[cfg(not(feature = "mpi"))]
fn start(n: usize) -> Result<Option<Ranks>, CliError> {
    Err(CliError::bad_input(anyhow::anyhow!(
        "launched as one of {n} MPI ranks, but this terrasph was built without MPI: build it with `cargo build --release -p terrasph-cli --features mpi` (README, \"Runs over MPI\")"
    )))
}

#[cfg(feature = "mpi")]
fn start(_n: usize) -> Result<Option<Ranks>, CliError> {
    let (link, comm) = mpi_link::MpiLink::start()
        .map_err(|e| CliError::bad_input(anyhow::anyhow!("cannot start MPI: {e}")))?;
    use terrasph_engine::ground::comm::Communicator as _;
    let (rank, size) = (comm.rank(), comm.size());
    if size == 1 {
        return Ok(None);
    }
    Ok(Some(Ranks { comm: Comm(std::sync::Arc::new(comm)), rank, size, _link: link }))
}

#[cfg(feature = "mpi")]
mod mpi_link {
    //! MPI on a thread of its own: it initialises MPI, makes every MPI call and finalises
    //! it, so MPI is used from one thread only (`Threading::Single`) while the step runs on
    //! rayon's workers; the engine's [`Communicator`] hands it each exchange over a channel.
    use mpi::Count;
    use mpi::datatype::{Partition, PartitionMut};
    use mpi::traits::{Communicator as _, CommunicatorCollectives as _};
    use std::sync::Mutex;
    use std::sync::mpsc::{Receiver, Sender, channel};
    use terrasph_engine::ground::comm::Communicator;

    enum Request {
        Exchange(Vec<Vec<u8>>),
        Finish,
    }

    /// The MPI thread; dropping it finalises MPI (after the run, when no exchange is left).
    pub struct MpiLink {
        requests: Sender<Request>,
        thread: Option<std::thread::JoinHandle<()>>,
    }

    /// The engine's communicator: each call is one request to the MPI thread and its reply.
    pub struct MpiComm {
        rank: usize,
        size: usize,
        link: Mutex<(Sender<Request>, Receiver<Vec<Vec<u8>>>)>,
    }

    impl MpiLink {
        /// Starts the MPI thread and initialises MPI on it.
        pub fn start() -> Result<(MpiLink, MpiComm), String> {
            let (requests, incoming) = channel::<Request>();
            let (reply, replies) = channel::<Vec<Vec<u8>>>();
            let (ready, started) = channel::<Result<(usize, usize), String>>();
            let thread = std::thread::Builder::new()
                .name("mpi".into())
                .spawn(move || {
                    let Some(universe) = mpi::initialize() else {
                        let _ = ready.send(Err("MPI is initialised already".into()));
                        return;
                    };
                    let world = universe.world();
                    let _ = ready.send(Ok((world.rank() as usize, world.size() as usize)));
                    while let Ok(Request::Exchange(sends)) = incoming.recv() {
                        if reply.send(exchange(&world, sends)).is_err() {
                            break;
                        }
                    }
                    drop(universe); // MPI_Finalize
                })
                .map_err(|e| e.to_string())?;
            let (rank, size) = started.recv().map_err(|e| e.to_string())??;
            let comm = MpiComm { rank, size, link: Mutex::new((requests.clone(), replies)) };
            Ok((MpiLink { requests, thread: Some(thread) }, comm))
        }
    }

    impl Drop for MpiLink {
        fn drop(&mut self) {
            let _ = self.requests.send(Request::Finish);
            if let Some(t) = self.thread.take() {
                let _ = t.join();
            }
        }
    }

    impl Communicator for MpiComm {
        fn rank(&self) -> usize {
            self.rank
        }
        fn size(&self) -> usize {
            self.size
        }
        fn exchange(&self, sends: Vec<Vec<u8>>) -> Vec<Vec<u8>> {
            let link = self.link.lock().unwrap_or_else(|p| p.into_inner());
            link.0.send(Request::Exchange(sends)).expect("the MPI thread runs until the run ends");
            link.1.recv().expect("the MPI thread replies to every exchange")
        }
    }

    /// `sends[r]` to rank r, what each rank sent here back: the sizes by `MPI_Alltoall`, the
    /// bytes by `MPI_Alltoallv`.
    fn exchange(world: &mpi::topology::SimpleCommunicator, sends: Vec<Vec<u8>>) -> Vec<Vec<u8>> {
        let n = world.size() as usize;
        assert_eq!(sends.len(), n, "one message per rank");
        let counts: Vec<Count> = sends
            .iter()
            .map(|s| Count::try_from(s.len()).expect("a message to one rank under 2 GiB"))
            .collect();
        let mut received_counts: Vec<Count> = vec![0; n];
        world.all_to_all_into(&counts[..], &mut received_counts[..]);
        let offsets = |c: &[Count]| -> Vec<Count> {
            c.iter()
                .scan(0, |at, &k| {
                    let here = *at;
                    *at += k;
                    Some(here)
                })
                .collect()
        };
        let (send_at, receive_at) = (offsets(&counts), offsets(&received_counts));
        // never an empty allocation: an empty Vec's pointer is 1, which Open MPI reads as
        // MPI_IN_PLACE (MPI_ERR_ARG from MPI_Alltoallv)
        let mut buffer: Vec<u8> = Vec::with_capacity(sends.iter().map(Vec::len).sum::<usize>().max(1));
        sends.iter().for_each(|s| buffer.extend_from_slice(s));
        let total: usize = received_counts.iter().map(|&k| k as usize).sum();
        let mut received: Vec<u8> = Vec::with_capacity(total.max(1));
        received.resize(total, 0);
        {
            let out = Partition::new(&buffer[..], &counts[..], &send_at[..]);
            let mut into = PartitionMut::new(&mut received[..], &received_counts[..], &receive_at[..]);
            world.all_to_all_varcount_into(&out, &mut into);
        }
        receive_at
            .iter()
            .zip(&received_counts)
            .map(|(&at, &k)| received[at as usize..(at + k) as usize].to_vec())
            .collect()
    }
}
