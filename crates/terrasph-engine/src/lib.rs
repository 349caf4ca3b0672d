//! terrasph-engine: the SPH simulation on bevy_ecs.
//!
//! Particles are entities with one component per quantity ([`components`]); the SPH stages
//! are system sets in a fixed order ([`sets`]); physics comes as plugins ([`plugin`],
//! [`water`], [`walls`]). [`Scene`] describes a scene in code, [`from_scenario`] reads one
//! from a scenario file, and [`Simulation`] drives the schedule.
#![deny(missing_docs)]

#[cfg(feature = "bevy_app")]
pub mod app;
pub mod cache;
pub mod checkpoint;
pub mod checkpoint_fields;
pub mod components;
pub mod config;
pub mod crater;
pub mod density;
pub mod energy;
pub mod from_scenario;
pub mod gradients;
pub mod inflow;
pub mod integrate;
pub mod integrator;
pub mod limits;
pub mod materials;
pub mod output;
pub mod output_hooks;
pub mod pair_forces;
pub mod plugin;
pub mod plugin_sections;
pub mod probes;
pub mod profile;
pub mod scene;
pub mod seepage;
pub mod sets;
pub mod simulation;
pub mod skin;
pub mod soil;
pub mod walls;
pub mod watchdog;
pub mod water;

pub use cache::{CacheColumns, ColumnId, ParticleCache};
pub use checkpoint::{Checkpoint, CheckpointDir, CheckpointError};
pub use components::*;
pub use config::{DensityMode, RunStatus, SimClock, SimConfig};
pub use energy::{EnergyBudget, EnergyReport};
pub use integrator::{Integrator, StepStage};
pub use materials::{MaterialInfo, MaterialRegistry};
pub use output::OutputPlan;
pub use plugin::{CorePlugin, SphPlugin};
pub use probes::{Probe, ProbeKind};
pub use scene::{
    MaterialSpec, ParticleSpec, ParticleWallSpec, RepulsiveWallSpec, Scene, SoilSpec, UserPlugins,
    WallMotionSpec, WaterSpec,
};
pub use sets::{ForcesSet, IntegrateSet, SphSet, StressSet};
pub use simulation::{BuildError, EndReason, SimError, Simulation, Summary};
