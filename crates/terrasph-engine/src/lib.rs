//! terrasph-engine: the SPH simulation on bevy_ecs.
//!
//! The engine is layered, each layer importing only from the ones below it
//! (`tests/it/layers.rs` checks the module graph):
//! - [`ground`]: components, materials, configuration and clock, stage sets, the particle
//!   cache, the plugin trait, errors;
//! - [`services`]: energy budget, watchdog, output, probes, checkpointed plugin values;
//! - [`physics`]: the plugins (core pass, integrators, water, soil, walls, seepage, inflow);
//! - the top: [`Scene`] (a scene in code), [`from_scenario`] (one from a scenario file),
//!   [`build`] (scene building), [`Simulation`] (the driver), [`checkpoint`], and `app` (the
//!   bevy `App` glue, feature `bevy_app`).
//!
//! The modules of the lower layers are re-exported here under their former names
//! (`terrasph_engine::cache`, `terrasph_engine::water`, …), so the public paths stay.
#![deny(missing_docs)]

pub mod ground;
pub mod physics;
pub mod services;

#[cfg(feature = "bevy_app")]
pub mod app;
pub mod build;
pub mod checkpoint;
pub mod decompose;
pub mod from_scenario;
pub mod limits;
pub mod plugin_sections;
pub mod scene;
pub mod simulation;

pub use ground::{
    cache, components, config, error, gradients, kernel, material_model, materials, plugin, profile, sets,
    skin,
};
pub use physics::{density, inflow, integrate, integrator, models, pair_forces, seepage, soil, walls, water};
pub use services::{
    checkpoint_fields, crater, energy, energy_series, output, output_hooks, probes, watchdog,
};

pub use build::SceneDimension;
pub use cache::{CacheColumns, ColumnId, ParticleCache};
pub use checkpoint::{Checkpoint, CheckpointDir, CheckpointError};
pub use components::*;
pub use config::{
    DensityMode, FailureKind, Integrator, RunFailure, RunStatus, SimClock, SimConfig, StepStage,
};
pub use energy::{EnergyBudget, EnergyReport};
pub use error::{BuildError, SimError};
pub use materials::{MaterialInfo, MaterialRegistry};
pub use output::OutputPlan;
pub use physics::core_plugin::CorePlugin;
pub use plugin::SphPlugin;
pub use probes::{Probe, ProbeKind};
pub use scene::{
    MaterialSpec, ParticleSpec, ParticleWallSpec, RepulsiveWallSpec, Scene, SoilSpec, UserPlugins,
    WallMotionSpec, WaterSpec,
};
pub use sets::{ExtraForcesSet, ForcesSet, IntegrateSet, SphSet, StressSet};
pub use simulation::{EndReason, Simulation, Summary};
/// The vector type a scene is generic over (`DVec2` in 2D, `DVec3` in 3D), from terrasph-core.
pub use terrasph_core::Vector;
