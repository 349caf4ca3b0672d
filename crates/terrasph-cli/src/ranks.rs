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

/// Rank 0's `tag` on every rank (a collective call): the scene tag of the checkpoints, which
/// rank 0 takes from the scenario text it writes.
pub fn share_tag(comm: &Comm, tag: u64) -> u64 {
    let all = comm.0.all_gather(&tag.to_le_bytes());
    all.first().and_then(|b| b.get(..8)).map_or(tag, |b| u64::from_le_bytes(b.try_into().expect("8 bytes")))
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
    _universe: mpi::environment::Universe,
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
    use mpi::traits::Communicator as _;
    // the step runs on a rayon worker, so MPI is called from a thread other than the one
    // that initialised it, one call at a time: MPI_THREAD_SERIALIZED
    let Some((universe, level)) = mpi::initialize_with_threading(mpi::Threading::Serialized) else {
        return Err(CliError::bad_input(anyhow::anyhow!("cannot start MPI: it is initialised already")));
    };
    if level < mpi::Threading::Serialized {
        return Err(CliError::bad_input(anyhow::anyhow!(
            "this MPI library offers thread support {level:?}; terrasph calls it from a worker thread and needs Serialized"
        )));
    }
    let world = universe.world();
    let (rank, size) = (world.rank() as usize, world.size() as usize);
    if size == 1 {
        return Ok(None);
    }
    let comm = Comm(std::sync::Arc::new(mpi_comm::MpiComm { rank, size }));
    Ok(Some(Ranks { comm, rank, size, _universe: universe }))
}

#[cfg(feature = "mpi")]
mod mpi_comm {
    use mpi::Count;
    use mpi::datatype::{Partition, PartitionMut};
    use mpi::topology::SimpleCommunicator;
    use mpi::traits::CommunicatorCollectives as _;
    use terrasph_engine::ground::comm::Communicator;

    /// The engine's [`Communicator`] over MPI's world communicator. It holds no MPI handle:
    /// each call names `MPI_COMM_WORLD` on the thread it runs on, which MPI allows at
    /// `Threading::Serialized` (the engine makes one call at a time, from the system running
    /// the step).
    pub struct MpiComm {
        pub rank: usize,
        pub size: usize,
    }

    impl Communicator for MpiComm {
        fn rank(&self) -> usize {
            self.rank
        }
        fn size(&self) -> usize {
            self.size
        }
        /// The sizes by `MPI_Alltoall`, the bytes by `MPI_Alltoallv`.
        fn exchange(&self, sends: Vec<Vec<u8>>) -> Vec<Vec<u8>> {
            let world = SimpleCommunicator::world();
            let n = self.size;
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
}
