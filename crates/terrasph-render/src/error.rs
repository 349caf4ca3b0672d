//! The error type of this crate.

use std::path::PathBuf;

/// A rendering or encoding failure; every variant says what and where.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    /// The frame has no particle to draw.
    #[error("the frame has no particles")]
    Empty,
    /// The field chosen for colouring is not in the frame.
    #[error("the frame has no field {name:?} (it has: {available})")]
    NoSuchField {
        /// The requested field.
        name: String,
        /// The frame's fields, comma-separated.
        available: String,
    },
    /// A tensor field cannot colour particles directly.
    #[error("field {0:?} is a tensor: choose a scalar or vector field")]
    TensorField(String),
    /// Bad options (e.g. a zero width or an empty view).
    #[error("render options: {0}")]
    Options(String),
    /// A 3D view (a view axis other than z, or a slice) asked of a 2D frame; the text
    /// names the option (`--view y`, `--slice`).
    #[error("the frame is 2D: {0} needs a 3D frame")]
    Needs3d(String),
    /// A slice that holds no particle of the frame.
    #[error("the slice {slice} holds no particle (the particles are at {range})")]
    EmptySlice {
        /// The slice, e.g. `z = 0.5 ± 0.01 m`.
        slice: String,
        /// The particles' coordinates along the view axis, e.g. `z = 0 to 0.2 m`.
        range: String,
    },
    /// A file could not be written.
    #[error("cannot write {}: {reason}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// A saved frame could not be read back.
    #[error(transparent)]
    Read(#[from] terrasph_io::OutputError),
    /// A saved frame is not in the expected form.
    #[error("{}: {reason}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
}
