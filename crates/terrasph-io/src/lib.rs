//! Output for terrasph: particle frames as VTK XML (`.vtu` + `series.pvd`)
//! and CSV, probe time series, and atomic JSON/file writes; and the one input format besides
//! the scenario, triangle meshes from STL files ([`read_stl`]).
//!
//! The usual entry point is [`OutputDir`]: create it once per run, then call
//! [`OutputDir::write_frame`] for every snapshot. Every file that is rewritten
//! is written atomically (see [`atomic_write`]), so a crash never leaves a
//! truncated frame, `series.pvd` or `frames.csv` behind. A decomposed run writes each VTU
//! frame as one piece per rank and a `.pvtu` that lists them ([`PieceDir`],
//! [`OutputDir::write_parallel_frame`]).
//!
//! Units are SI throughout (m, s, kg, Pa).
#![deny(missing_docs)]

mod atomic;
mod csv_frame;
mod error;
mod frame;
mod output_dir;
mod pvd;
mod pvtu;
mod series;
mod stl;
mod vtu;

pub use atomic::{atomic_write, write_json};
pub use csv_frame::{csv_columns, read_csv_frame, write_csv_frame};
pub use error::OutputError;
pub use frame::{Field, FieldData, Frame, FrameError};
pub use output_dir::{Formats, OutputDir};
pub use pvd::{read_pvd, write_pvd};
pub use pvtu::{PieceDir, piece_file, pvtu_pieces, read_frame_points, read_pvtu_points, write_pvtu};
pub use series::CsvSeries;
pub use stl::{Triangle, read_stl, write_stl};
pub use vtu::{read_vtu_points, write_vtu};
