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

use crate::ParticleCache;
use crate::components::*;
use crate::config::{SimClock, SimConfig};
use crate::materials::MaterialRegistry;
use bevy_ecs::prelude::*;
use serde::Serialize;
use terrasph_core::Vector;
use terrasph_core::symplectic::{correct, correct_density, half_step, half_step_scalar};

/// Time integration scheme.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub enum Integrator {
    /// Bui et al. (2007), Eqs. 44–47: one force evaluation per step.
    #[default]
    LeapFrog,
    /// Symplectic position Verlet (Leimkuhler, Reich & Skeel 1996; Domínguez et al. 2022,
    /// Eqs. 19–21): two force evaluations per step, second order in time.
    Symplectic,
}

impl Integrator {
    /// Evaluations of the rates (schedule runs) per step.
    pub fn stages(self) -> u8 {
        match self {
            Integrator::LeapFrog => 1,
            Integrator::Symplectic => 2,
        }
    }
}

/// Which evaluation of the step the schedule is running (set by `Simulation::step`).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepStage {
    /// The evaluation in progress, from 0.
    pub current: u8,
    /// Evaluations per step (0 counts as 1: a schedule driven by hand is a leap-frog).
    pub count: u8,
}

impl StepStage {
    /// The first evaluation of the step (Δt is chosen here).
    pub fn is_first(&self) -> bool {
        self.current == 0
    }
    /// The last evaluation of the step (clock, soil stress, output).
    pub fn is_last(&self) -> bool {
        self.current + 1 >= self.count.max(1)
    }
    /// Fraction of Δt by which the cache's state lags the clock after the last evaluation:
    /// 1 for the leap-frog (the cache holds tⁿ), ½ for the symplectic scheme (t^{n+½}).
    pub fn cache_lag(&self) -> f64 {
        if self.count > 1 { 0.5 } else { 1.0 }
    }
}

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
    water: Option<Res<crate::water::WaterMaterials>>,
    mut query: crate::integrate::KinematicQuery<V>,
) {
    let dt = clock.dt;
    let predict = stage.is_first();
    let moving: Vec<bool> = registry.entries().iter().map(|m| !m.boundary).collect();
    let floor = crate::integrate::density_floors(moving.len(), water.as_deref());
    let continuity = config.density == crate::config::DensityMode::Continuity;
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
                rho.0 = crate::integrate::at_least(half_step_scalar(rho.0, drho.0, dt), floor[m.0 as usize]);
            }
        } else {
            let (x1, v1) = correct(x.0, vn.0, a.0, dt);
            x.0 = grid.wrap(x1);
            v.0 = v1;
            vn.0 = v1;
            if continuity {
                rho.0 = crate::integrate::at_least(
                    correct_density(rhon.0, rho.0, drho.0, dt),
                    floor[m.0 as usize],
                );
                rhon.0 = rho.0;
            }
        }
    };
    crate::integrate::for_each_kinematic(&mut query, one);
}
