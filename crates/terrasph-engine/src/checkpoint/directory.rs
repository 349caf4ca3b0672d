//! The folder of a run's checkpoints: atomic writes, the newest kept, loading with checks.

use super::{Checkpoint, CheckpointError};
use std::path::{Path, PathBuf};
use terrasph_core::Vector;
use terrasph_io::OutputError;

/// The checkpoints of a run: `<output>/checkpoints/checkpoint_<step>.bin` (a decomposed
/// run's: its shares and manifest, `super::ranks`), the newest [`CheckpointDir::KEEP`] kept.
#[derive(Clone, Debug)]
pub struct CheckpointDir {
    root: PathBuf,
}

impl CheckpointDir {
    /// Checkpoints kept (the newest, and one older in case the newest is damaged).
    pub const KEEP: usize = 2;

    /// The checkpoint folder of the output folder `out`.
    pub fn new(out: &Path) -> Self {
        CheckpointDir { root: out.join("checkpoints") }
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.root
    }

    /// One process's checkpoint files, oldest first, with their step (every kind:
    /// [`CheckpointDir::list_all`]).
    pub fn list(&self) -> Vec<(u64, PathBuf)> {
        let Ok(entries) = std::fs::read_dir(&self.root) else { return Vec::new() };
        let mut v: Vec<(u64, PathBuf)> = entries
            .filter_map(|e| e.ok())
            .filter_map(|e| {
                let name = e.file_name().to_str()?.to_string();
                let step = name.strip_prefix("checkpoint_")?.strip_suffix(".bin")?.parse().ok()?;
                Some((step, e.path()))
            })
            .collect();
        v.sort();
        v
    }

    /// Writes `c` atomically, then removes all but the newest [`Self::KEEP`].
    pub fn write<V: Vector>(&self, c: &Checkpoint<V>) -> Result<PathBuf, OutputError> {
        std::fs::create_dir_all(&self.root)
            .map_err(|error| OutputError::CreateDir { path: self.root.clone(), error })?;
        let path = self.root.join(format!("checkpoint_{:012}.bin", c.clock.step));
        terrasph_io::atomic_write(&path, &c.to_bytes())?;
        self.prune();
        Ok(path)
    }

    /// The newest checkpoint file.
    pub fn newest(&self) -> Result<PathBuf, CheckpointError> {
        self.list().pop().map(|(_, p)| p).ok_or_else(|| CheckpointError::NotFound { path: self.root.clone() })
    }

    /// Reads and checks a checkpoint file.
    pub fn load<V: Vector>(path: &Path) -> Result<Checkpoint<V>, CheckpointError> {
        let bytes =
            std::fs::read(path).map_err(|error| CheckpointError::Read { path: path.to_path_buf(), error })?;
        Checkpoint::from_bytes(&bytes)
            .map_err(|reason| CheckpointError::Corrupt { path: path.to_path_buf(), reason })
    }
}
