//! The error type of this crate.

use std::io;
use std::path::PathBuf;

/// An output failure. Every variant names the path and the operation, and
/// its message includes the operating-system reason, e.g.
/// `cannot write /x/y/frames.csv: No space left on device (os error 28)`.
///
/// The OS error is part of the message (not exposed as `source()`), so a
/// printed error chain does not repeat it; match the variant to get at it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// The output folder (or a subfolder) could not be created.
    #[error("cannot create output folder {}: {error}", path.display())]
    CreateDir {
        /// Folder that could not be created.
        path: PathBuf,
        /// Underlying OS error.
        error: io::Error,
    },
    /// The output folder exists but a probe file could not be written to it.
    #[error("output folder {} is not writable: {error}", path.display())]
    NotWritable {
        /// The output folder.
        path: PathBuf,
        /// Underlying OS error.
        error: io::Error,
    },
    /// A file could not be written (or renamed into place).
    #[error("cannot write {}: {error}", path.display())]
    Write {
        /// Final path of the file.
        path: PathBuf,
        /// Underlying OS error.
        error: io::Error,
    },
    /// A file could not be read.
    #[error("cannot read {}: {error}", path.display())]
    Read {
        /// Path of the file.
        path: PathBuf,
        /// Underlying OS error.
        error: io::Error,
    },
    /// A file of an earlier run could not be removed.
    #[error("cannot remove old output file {}: {error}", path.display())]
    Remove {
        /// Path of the file.
        path: PathBuf,
        /// Underlying OS error.
        error: io::Error,
    },
    /// A value could not be serialized to JSON.
    #[error("cannot serialize JSON for {}: {error}", path.display())]
    Json {
        /// Destination path.
        path: PathBuf,
        /// Serializer error.
        error: serde_json::Error,
    },
    /// The data handed over is inconsistent (e.g. field length differs
    /// from the particle count); nothing was written.
    #[error("cannot write {}: {reason}", path.display())]
    Invalid {
        /// Destination path.
        path: PathBuf,
        /// What is wrong with the data.
        reason: String,
    },
    /// A file could be read but its content is not what this crate writes.
    #[error("cannot parse {}: {reason}", path.display())]
    Parse {
        /// Path of the file.
        path: PathBuf,
        /// What is wrong with the content.
        reason: String,
    },
    /// Another rank of a decomposed run could not write its piece of a frame (its own
    /// error is in that rank's output); the frame is not listed.
    #[error("rank {rank} could not write its piece of the frame: {reason}")]
    Piece {
        /// The rank.
        rank: usize,
        /// The piece it was to write.
        path: PathBuf,
        /// That rank's error.
        reason: String,
    },
}
