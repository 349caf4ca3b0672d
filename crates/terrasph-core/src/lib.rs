//! terrasph-core: the numerics of terrasph as plain functions on plain data, no ECS.
//!
//! Everything spatial is generic over [`Vector`] (2D plane strain and 3D from one source).
#![deny(missing_docs)]

pub mod artificial_viscosity;
pub mod constitutive;
pub mod energy;
pub mod eos;
pub mod grid;
pub mod interface;
pub mod kernel;
pub mod motion;
pub mod neighbour_list;
pub mod repulsive_wall;
pub mod seepage;
pub mod symplectic;
pub mod tensor;
pub mod timestep;
pub mod vector;

pub use artificial_viscosity::{ArtificialViscosity, ViscositySwitch};
pub use eos::{SoundSpeedLimit, SoundSpeedRule, Tait};
pub use grid::{CandidateRanges, CellGrid, GridError, GridSpec, PeriodicAxis};
pub use kernel::{CubicSpline, Kernel, KernelKind, WendlandC2};
pub use motion::PrescribedMotion;
pub use neighbour_list::NeighbourList;
pub use repulsive_wall::RepulsiveWall;
pub use seepage::SeepageParams;
pub use tensor::SymTensor;
pub use timestep::{StepBound, StepLimit, particle_bound};
pub use vector::Vector;
