//! The time integrator knob (`numerics.integrator`): the paper's leap-frog
//! ([`crate::integrate::leapfrog`], one evaluation per step) or the symplectic position-Verlet
//! predictor–corrector ([`symplectic`], two evaluations per step; formulas in
//! `terrasph_core::symplectic`).
//!
//! With two evaluations, [`crate::Simulation::step`] runs the schedule twice and sets
//! [`StepStage`] before each run. Stage 0 chooses Δtⁿ from the rates at tⁿ and predicts the half
//! step; stage 1 evaluates the rates at the half step, corrects, advances the clock and runs the
//! output (whose probes then read the half-step cache, time-stamped tⁿ + ½Δt). The soil stress
//! is updated once, in the corrector, with the half-step strain rate and spin.

use crate::ground::cache::ParticleCache;
use crate::ground::components::*;
use crate::ground::config::{SimClock, SimConfig};
use crate::ground::materials::MaterialRegistry;
use bevy_ecs::prelude::*;
use terrasph_core::Vector;
use terrasph_core::symplectic::{correct, correct_density, half_step, half_step_scalar};

pub use crate::ground::config::{Integrator, StepStage};

/// Run condition: the first evaluation of the step.
pub fn first_stage(stage: Option<Res<StepStage>>) -> bool {
    stage.is_none_or(|s| s.is_first())
}

/// Run condition: the last evaluation of the step.
pub fn last_stage(stage: Option<Res<StepStage>>) -> bool {
    stage.is_none_or(|s| s.is_last())
}

/// System (`Integrate/Update`, symplectic scheme): stage 0 stores vⁿ in `HalfVelocity` and ρⁿ
/// in `HalfDensity` and moves the state to the half step; stage 1 corrects from the half-step
/// rates. Reads Acceleration, DensityRate, MaterialId, the clock, the stage; writes Position,
/// Velocity, HalfVelocity, Density, HalfDensity of moving particles (boundary particles keep
/// theirs; with summation density, ρ comes from `SphSet::Density`). Density stays at or above
/// [`crate::integrate::density_floors`].
pub fn symplectic<V: Vector>(
    clock: Res<SimClock>,
    stage: Res<StepStage>,
    registry: Res<MaterialRegistry>,
    cache: Res<ParticleCache<V>>,
    config: Res<SimConfig<V>>,
    water: Option<Res<crate::physics::water::WaterMaterials>>,
    mut query: crate::physics::integrate::KinematicQuery<V>,
) {
    let dt = clock.dt;
    let predict = stage.is_first();
    let moving: Vec<bool> = registry.entries().iter().map(|m| !m.boundary).collect();
    let floor = crate::physics::integrate::density_floors(moving.len(), water.as_deref());
    let continuity = config.density == crate::ground::config::DensityMode::Continuity;
    let grid = &cache.grid;
    let one = |m: &MaterialId,
               x: &mut Position<V>,
               v: &mut Velocity<V>,
               vn: &mut HalfVelocity<V>,
               rho: &mut Density,
               rhon: &mut HalfDensity,
               a: &Acceleration<V>,
               drho: &DensityRate| {
        if !moving[m.0 as usize] {
            return;
        }
        if predict {
            vn.0 = v.0;
            x.0 = grid.wrap(half_step(x.0, v.0, dt));
            v.0 = half_step(v.0, a.0, dt);
            if continuity {
                rhon.0 = rho.0;
                rho.0 = crate::physics::integrate::at_least(
                    half_step_scalar(rho.0, drho.0, dt),
                    floor[m.0 as usize],
                );
            }
        } else {
            let (x1, v1) = correct(x.0, vn.0, a.0, dt);
            x.0 = grid.wrap(x1);
            v.0 = v1;
            vn.0 = v1;
            if continuity {
                rho.0 = crate::physics::integrate::at_least(
                    correct_density(rhon.0, rho.0, drho.0, dt),
                    floor[m.0 as usize],
                );
                rhon.0 = rho.0;
            }
        }
    };
    crate::physics::integrate::for_each_kinematic(&mut query, one);
}
