//! Particle components: one physical quantity per component (ARCHITECTURE.md, "Components and materials").
//!
//! Every particle carries all of these, so all particles share one archetype unless a
//! plugin adds its own components. Phase is a value ([`MaterialId`]), not a marker.
//! In 2D, mass is per metre of thickness (kg/m) and so are forces and energies.

use bevy_ecs::prelude::*;
use terrasph_core::{SymTensor, Vector};

/// Persistent particle id, stable across steps, restarts and storage order.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ParticleId(pub u64);

/// Handle into the [`crate::MaterialRegistry`].
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MaterialId(pub u16);

/// Position xⁿ \[m\].
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Position<V: Vector>(pub V);

/// Velocity vⁿ at the full step \[m/s\] (predicted by the leap-frog, used by the rates).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Velocity<V: Vector>(pub V);

/// Leap-frog half-step velocity v^{n−½} \[m/s\] (docs/physics.md, Time integration).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct HalfVelocity<V: Vector>(pub V);

/// Acceleration aⁿ = Dv/Dt \[m/s²\] (Eq. 22 plus body and boundary forces).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Acceleration<V: Vector>(pub V);

/// Mass \[kg\] in 3D, \[kg/m\] per metre of thickness in 2D.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Mass(pub f64);

/// Density ρⁿ \[kg/m³\].
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Density(pub f64);

/// Leap-frog half-step density ρ^{n−½} \[kg/m³\].
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct HalfDensity(pub f64);

/// Density rate Dρ/Dt \[kg/m³/s\] (continuity, Eq. 19).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct DensityRate(pub f64);

/// Pressure p \[Pa\] (compression positive): the EOS (Eq. 24) for water, −tr σ/3 for soil.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Pressure(pub f64);

/// Deviatoric (extra) stress s \[Pa\], so σ = −p δ + s (Eq. 26): the viscous τ (Eq. 15) for
/// water, the deviator of the soil stress. Full 3×3: plane strain needs s_zz.
#[derive(Component, Clone, Copy, Debug, PartialEq, Default)]
pub struct Stress(pub SymTensor);

/// Initial position x⁰ \[m\], for displacement output.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct InitialPosition<V: Vector>(pub V);

/// The components every particle is spawned with.
#[derive(Bundle, Debug)]
pub struct ParticleBundle<V: Vector> {
    /// Persistent id.
    pub id: ParticleId,
    /// Material handle.
    pub material: MaterialId,
    /// Position.
    pub position: Position<V>,
    /// Initial position.
    pub initial_position: InitialPosition<V>,
    /// Full-step velocity.
    pub velocity: Velocity<V>,
    /// Half-step velocity.
    pub half_velocity: HalfVelocity<V>,
    /// Acceleration.
    pub acceleration: Acceleration<V>,
    /// Mass.
    pub mass: Mass,
    /// Density.
    pub density: Density,
    /// Half-step density.
    pub half_density: HalfDensity,
    /// Density rate.
    pub density_rate: DensityRate,
    /// Pressure.
    pub pressure: Pressure,
    /// Deviatoric stress.
    pub stress: Stress,
}

impl<V: Vector> ParticleBundle<V> {
    /// A particle at rest state: half-step quantities equal the initial ones (the
    /// leap-frog start-up, docs/physics.md), rates zero.
    pub fn new(id: u64, material: MaterialId, x: V, v: V, mass: f64, rho: f64) -> Self {
        ParticleBundle {
            id: ParticleId(id),
            material,
            position: Position(x),
            initial_position: InitialPosition(x),
            velocity: Velocity(v),
            half_velocity: HalfVelocity(v),
            acceleration: Acceleration(V::ZERO),
            mass: Mass(mass),
            density: Density(rho),
            half_density: HalfDensity(rho),
            density_rate: DensityRate(0.0),
            pressure: Pressure(0.0),
            stress: Stress(SymTensor::ZERO),
        }
    }
}

/// Marks a ghost: a copy of a particle another rank owns, within the halo of this rank's
/// sub-domain (`services::halo`). Its state is overwritten from the owner before each
/// evaluation; the neighbour loops read it, and nothing global (time step, energy, watchdog,
/// frames) counts it. Only a decomposed run has ghosts.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Ghost;
