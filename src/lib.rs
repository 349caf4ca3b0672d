//! terrasph: soil–water interaction by smoothed particle hydrodynamics.
//!
//! This facade re-exports the workspace crates; see `ARCHITECTURE.md`.
pub use terrasph_core as core;
pub use terrasph_engine as engine;
pub use terrasph_io as io;
pub use terrasph_scenario as scenario;
