//! Checkpoints: the whole state of a run in one binary file, so a resumed run continues
//! bit for bit as if it had never stopped.
//!
//! A checkpoint holds, per particle (sorted by id): material, position, initial position,
//! velocity vⁿ, the leap-frog half-step velocity v^{n−½} and density ρ^{n−½}, acceleration,
//! mass, density, density rate, pressure, deviatoric stress and (soil) plastic strain; and
//! the clock (time, step, Δtⁿ, Δt_{n−1}, smallest/largest Δt), the output bookkeeping (next
//! frame and probe times, frames and series rows written), the energy budget, the
//! watchdog state, with inflows or outlets their state ([`crate::inflow::InflowCheckpoint`]: the emitters'
//! offsets, the counts, the next id, which particles are in a nozzle's buffer) and, with a
//! Verlet skin, the positions of the last neighbour-grid build (so the resumed run keeps the
//! same neighbour order: [`crate::skin`]), and the per-particle values plugins registered
//! ([`crate::checkpoint_fields`]), and the run statistics of `summary.json` that count from the
//! start (the pore-pressure limiter's and the compaction floor's records). Everything else is
//! rebuilt from the scenario, which the run's `scenario.ron` holds; a tag (a hash of that text) guards against resuming another scene.
//!
//! Format (little-endian): magic `TSPHCKPT`, format version (u32), dimensions (u32), scene
//! tag (u64), payload length (u64), payload, FNV-1a 64 checksum of all bytes before it. A
//! truncated or corrupt file is rejected with the reason; files are written atomically
//! (temporary file, sync, rename), so a kill leaves the previous checkpoint whole. A
//! decomposed run writes one such file per rank and a manifest (`ranks`).

mod directory;
mod format;
mod ranks;
mod state;

pub use directory::CheckpointDir;
pub use format::{Checkpoint, CheckpointClock, FORMAT_VERSION, FormatError, MAGIC, ParticleRecord, fnv1a};
pub use ranks::{Found, MergeError, RankManifest};
pub use state::{RestoreError, Restored};

use std::path::PathBuf;

/// Why a checkpoint could not be used.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// No checkpoint file in the folder.
    #[error("no checkpoint in {} (was the run started with --checkpoint-every?)", path.display())]
    NotFound {
        /// The folder searched.
        path: PathBuf,
    },
    /// The file could not be read.
    #[error("cannot read checkpoint {}: {error}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// OS error.
        error: std::io::Error,
    },
    /// The file is truncated, corrupt or of another version.
    #[error("checkpoint {} is unusable: {reason}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        #[source]
        reason: FormatError,
    },
    /// A decomposed checkpoint's manifest is unreadable or does not fit its shares.
    #[error("checkpoint {} is unusable: {reason}", path.display())]
    Manifest {
        /// The manifest.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The checkpoint belongs to another scene.
    #[error("checkpoint {} does not match the scene: {reason}", path.display())]
    Mismatch {
        /// The file.
        path: PathBuf,
        /// What differs.
        #[source]
        reason: RestoreError,
    },
}
