//! Stage [`crate::SphSet::Integrate`]: the time step (Eqs. 48–50) and the leap-frog
//! (Eqs. 44–47, written out in docs/physics.md), then the clock and the watchdog.
//!
//! With Δt_{n−1} the previous step (0 before the first, which makes the general update
//! reduce to the start-up half step):
//!
//! ```text
//! v^{n+½} = v^{n−½} + ½(Δt_{n−1} + Δt_n) aⁿ      ρ^{n+½} likewise with Dρⁿ
//! x^{n+1} = xⁿ + Δt_n v^{n+½}
//! v^{n+1} ≈ v^{n+½} + ½Δt_n aⁿ                   (prediction for the next evaluation)
//! ```

use crate::ground::cache::ParticleCache;
use crate::ground::components::*;
use crate::ground::config::{FailureKind, RunFailure, RunStatus, SimClock, SimConfig};
use crate::ground::materials::MaterialRegistry;
use crate::services::watchdog::failure_context;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::{StepBound, StepLimit, Vector, particle_bound};

/// Largest step growth between two steps (keeps the variable-step leap-frog smooth).
pub const MAX_GROWTH: f64 = 1.1;

/// Δtⁿ from the rates in `cache` (Eqs. 48–50 per particle, the smallest over the moving
/// particles), then `dt_max`, growth at most [`MAX_GROWTH`] × `dt_prev`, and the last step
/// shortened to land on `stop_at` (a step at most 1 % longer than the criterion allows is taken
/// rather than leaving a sliver). Shared by the system and the plain-vector benchmark.
pub fn step_bound<V: Vector>(
    cache: &ParticleCache<V>,
    mats: &[crate::ground::materials::MaterialInfo],
    config: &SimConfig<V>,
    dt_prev: f64,
    time: f64,
    stop_at: Option<f64>,
) -> StepBound {
    if let Some(dt) = config.dt_fixed {
        return StepBound { dt, limit: StepLimit::Fixed };
    }
    finish_bound(particles_bound(cache, mats, config), config, dt_prev, time, stop_at)
}

/// The smallest of Eqs. 48–50 over the cache's moving particles, ghosts of other ranks
/// skipped (the first smallest in the cache's order).
pub fn particles_bound<V: Vector>(
    cache: &ParticleCache<V>,
    mats: &[crate::ground::materials::MaterialInfo],
    config: &SimConfig<V>,
) -> StepBound {
    let (h, cfl) = (config.h, config.cfl);
    // Fixed chunks, each a plain loop (no call per particle), reduced in order: the first
    // smallest bound in the cache's order, as a reduction over single particles gives.
    const CHUNK: usize = 1024;
    let ghost = &cache.ghost; // empty in one process
    cache
        .mat
        .par_chunks(CHUNK)
        .zip(cache.c.par_chunks(CHUNK))
        .zip(cache.rates.par_chunks(CHUNK))
        .enumerate()
        .map(|(chunk, ((mat, c), rates))| {
            let mut b = StepBound::NONE;
            for (i, ((&k, &c), r)) in mat.iter().zip(c).zip(rates).enumerate() {
                let m = &mats[k as usize];
                if m.boundary || (!ghost.is_empty() && ghost[chunk * CHUNK + i]) {
                    continue;
                }
                b = b.min(particle_bound(
                    cfl,
                    h,
                    c,
                    m.viscosity.alpha,
                    m.viscosity.beta,
                    r.max_phi,
                    r.acc.length(),
                    m.nu,
                ));
            }
            b
        })
        .reduce(|| StepBound::NONE, StepBound::min)
}

/// `b` (the particles' bound) limited by `dt_max`, the drag, the growth limit and the end
/// time, as [`step_bound`] does.
pub fn finish_bound<V: Vector>(
    mut b: StepBound,
    config: &SimConfig<V>,
    dt_prev: f64,
    time: f64,
    stop_at: Option<f64>,
) -> StepBound {
    if let Some(max) = config.dt_max {
        b = b.with(max, StepLimit::Max);
    }
    if let Some(drag) = config.dt_drag {
        b = b.with(drag, StepLimit::Drag);
    }
    if dt_prev > 0.0 && b.dt > MAX_GROWTH * dt_prev {
        b.dt = MAX_GROWTH * dt_prev;
    }
    if let Some(end) = stop_at {
        let left = end - time;
        if left > 0.0 && left <= 1.01 * b.dt {
            b = StepBound { dt: left, limit: StepLimit::EndTime };
        }
    }
    b
}

/// System: choose Δtⁿ from the rates just computed. Reads the cache (sound speed,
/// acceleration, max φ), the materials (α, β, ν) and the config; writes `SimClock::dt`.
pub fn choose_time_step<V: Vector>(
    cache: Res<ParticleCache<V>>,
    registry: Res<MaterialRegistry>,
    config: Res<SimConfig<V>>,
    mut clock: ResMut<SimClock>,
    comm: Option<Res<crate::ground::comm::Comm>>,
) {
    let bound = match (&comm, config.dt_fixed) {
        (Some(comm), None) => {
            // the smallest bound of every rank's own particles, the first by rank
            let b = particles_bound(&cache, registry.entries(), &config);
            let all = comm.gather_f64(&[b.dt, limit_code(b.limit)]);
            let first = all.iter().fold(StepBound::NONE, |acc, r| {
                acc.min(StepBound { dt: r[0], limit: LIMITS[r[1] as usize] })
            });
            finish_bound(first, &config, clock.dt_prev, clock.time, clock.stop_at)
        }
        _ => step_bound(&cache, registry.entries(), &config, clock.dt_prev, clock.time, clock.stop_at),
    };
    clock.dt = bound.dt;
    clock.last_limit = Some(bound.limit);
    if bound.limit == StepLimit::EndTime {
        return;
    }
    if clock.dt_min.is_none_or(|(d, _)| bound.dt < d) {
        clock.dt_min = Some((bound.dt, bound.limit));
    }
    if clock.dt_largest.is_none_or(|(d, _)| bound.dt > d) {
        clock.dt_largest = Some((bound.dt, bound.limit));
    }
}

/// Every [`StepLimit`], indexed by [`limit_code`] (for the ranks' reduction).
const LIMITS: [StepLimit; 7] = [
    StepLimit::Cfl,
    StepLimit::Force,
    StepLimit::Viscous,
    StepLimit::Drag,
    StepLimit::Max,
    StepLimit::Fixed,
    StepLimit::EndTime,
];

fn limit_code(l: StepLimit) -> f64 {
    LIMITS.iter().position(|&x| x == l).unwrap_or(0) as f64
}

/// Least density of each material \[kg/m³\], indexed by `MaterialId.0`: the cavitation
/// density ρ_c = ρ(p_c) of water with a cavitation pressure (docs/physics.md, Fix
/// (cavitation)), 0 for every other material. Water that has cavitated carries no tension
/// below ρ_c; without this floor its continuity density keeps falling as spray spreads
/// (to 0.05 ρ₀ in the full-resolution jets, where the watchdog stopped them), so the
/// integrators keep it at ρ_c, as a spray droplet is water at ρ_c. The stored energy does not
/// change at p_c = 0 (e is constant below ρ_c) and falls for p_c < 0: no energy is created.
pub fn density_floors(n_materials: usize, water: Option<&crate::physics::water::WaterMaterials>) -> Vec<f64> {
    (0..n_materials)
        .map(|m| water.and_then(|w| w.get(MaterialId(m as u16))).map_or(0.0, |w| w.tait.cavitation_density()))
        .collect()
}

/// `x`, or `floor` where x is below a positive floor (a floor of 0 is none: even a negative
/// density passes unchanged, and a NaN stays NaN, for the watchdog to report).
#[inline]
pub fn at_least(x: f64, floor: f64) -> f64 {
    if floor > 0.0 && x < floor { floor } else { x }
}

/// System: the leap-frog update of every moving particle, table by table with rayon.
/// Reads Acceleration, DensityRate, MaterialId and the clock; writes Position, Velocity,
/// HalfVelocity, Density, HalfDensity. Boundary particles keep their position; their density
/// comes from the boundary plugin. Density stays at or above [`density_floors`].
pub fn leapfrog<V: Vector>(
    clock: Res<SimClock>,
    registry: Res<MaterialRegistry>,
    cache: Res<ParticleCache<V>>,
    config: Res<SimConfig<V>>,
    water: Option<Res<crate::physics::water::WaterMaterials>>,
    mut query: KinematicQuery<V>,
) {
    let dt = clock.dt;
    let kick = 0.5 * (clock.dt_prev + dt);
    let moving: Vec<bool> = registry.entries().iter().map(|m| !m.boundary).collect();
    let floor = density_floors(moving.len(), water.as_deref());
    let continuity = config.density == crate::ground::config::DensityMode::Continuity;
    let grid = &cache.grid;
    let one = |m: &MaterialId,
               x: &mut Position<V>,
               v: &mut Velocity<V>,
               vh: &mut HalfVelocity<V>,
               rho: &mut Density,
               rhoh: &mut HalfDensity,
               a: &Acceleration<V>,
               drho: &DensityRate| {
        if !moving[m.0 as usize] {
            return;
        }
        vh.0 += a.0 * kick;
        x.0 = grid.wrap(x.0 + vh.0 * dt);
        v.0 = vh.0 + a.0 * (0.5 * dt);
        if continuity {
            let least = floor[m.0 as usize];
            rhoh.0 = at_least(rhoh.0 + drho.0 * kick, least);
            rho.0 = at_least(rhoh.0 + drho.0 * (0.5 * dt), least);
        }
    };
    for_each_kinematic(&mut query, one);
}

/// System: advance the clock after the leap-frog.
pub fn advance_clock(mut clock: ResMut<SimClock>) {
    clock.time += clock.dt;
    clock.step += 1;
    clock.dt_prev = clock.dt;
}

/// System: stop the run on non-finite state or particles leaving the domain (other than
/// where a declared outlet, [`crate::watchdog::OutletHook`], allows it); the further checks
/// are [`crate::watchdog::watchdog_checks`].
/// Reads ParticleId, Position, Velocity, Density; writes [`RunStatus`].
pub fn watchdog<V: Vector>(
    clock: Res<SimClock>,
    config: Res<SimConfig<V>>,
    mut status: ResMut<RunStatus>,
    outlets: Option<Res<crate::services::watchdog::OutletHook<V>>>,
    query: Query<(&ParticleId, &Position<V>, &Velocity<V>, &Density), Without<Ghost>>,
) {
    if *status != RunStatus::Running {
        return;
    }
    if !clock.dt.is_finite() || clock.dt <= 0.0 {
        let (at, limit) = failure_context(&clock);
        *status = RunStatus::Failed(RunFailure::new(
            FailureKind::TimeStep,
            format!("{at}: the time step is {} s (limited by {limit}); the scene is unstable", clock.dt),
        ));
        return;
    }
    let check = |id: &ParticleId, x: &Position<V>, v: &Velocity<V>, rho: &Density| -> Option<(u64, String)> {
        let problem = if !x.0.is_finite_vec() || !v.0.is_finite_vec() || !rho.0.is_finite() {
            Some(format!("has a non-finite state (x = {:?}, v = {:?}, rho = {})", x.0, v.0, rho.0))
        } else if (0..V::DIM).any(|a| {
            config.periodic[a].is_none()
                && (x.0.get(a) < config.domain_min.get(a) || x.0.get(a) > config.domain_max.get(a))
        }) && !outlets.as_ref().is_some_and(|o| (o.allows)(id.0, x.0))
        {
            Some(format!("left the domain at {:?}", x.0))
        } else if rho.0 <= 0.0 {
            Some(format!("has density {} kg/m^3", rho.0))
        } else {
            None
        };
        problem.map(|p| (id.0, p))
    };
    let mut bad: Vec<(u64, String)> = match query.contiguous_iter() {
        Ok(tables) => tables
            .flat_map(|(id, x, v, rho)| {
                id.par_iter()
                    .zip(x.par_iter())
                    .zip(v.par_iter())
                    .zip(rho.par_iter())
                    .with_min_len(4096)
                    .filter_map(|(((id, x), v), rho)| check(id, x, v, rho))
                    .collect::<Vec<_>>()
            })
            .collect(),
        Err(_) => query.iter().filter_map(|(id, x, v, rho)| check(id, x, v, rho)).collect(),
    };
    if !bad.is_empty() {
        bad.sort_by_key(|b| b.0);
        let first = &bad[0];
        let (at, limit) = failure_context(&clock);
        *status = RunStatus::Failed(RunFailure::new(
            FailureKind::Particle,
            format!(
                "{at}: {} particle(s) failed; particle {} {}. Likely cause: the time step is too large for the stiffness or the resolution is too coarse (last dt = {:.3e} s, limited by {limit})",
                bad.len(),
                first.0,
                first.1,
                clock.dt
            ),
        ));
    }
}

/// The components an integrator updates, in the order [`for_each_kinematic`] passes them.
pub type KinematicQuery<'w, 's, V> = Query<
    'w,
    's,
    (
        &'static MaterialId,
        &'static mut Position<V>,
        &'static mut Velocity<V>,
        &'static mut HalfVelocity<V>,
        &'static mut Density,
        &'static mut HalfDensity,
        &'static Acceleration<V>,
        &'static DensityRate,
    ),
>;

/// Call `one` on every particle's kinematic state: over each table's contiguous slices with
/// rayon (each particle independent, so the order does not matter), else one by one.
#[allow(clippy::type_complexity)]
pub fn for_each_kinematic<V: Vector>(
    query: &mut KinematicQuery<V>,
    one: impl Fn(
        &MaterialId,
        &mut Position<V>,
        &mut Velocity<V>,
        &mut HalfVelocity<V>,
        &mut Density,
        &mut HalfDensity,
        &Acceleration<V>,
        &DensityRate,
    ) + Sync,
) {
    match query.contiguous_iter_mut() {
        Ok(tables) => {
            for (m, mut x, mut v, mut vh, mut rho, mut rhoh, a, drho) in tables {
                m.par_iter()
                    .zip(x.par_iter_mut())
                    .zip(v.par_iter_mut())
                    .zip(vh.par_iter_mut())
                    .zip(rho.par_iter_mut())
                    .zip(rhoh.par_iter_mut())
                    .zip(a.par_iter())
                    .zip(drho.par_iter())
                    .with_min_len(4096)
                    .for_each(|(((((((m, x), v), vh), rho), rhoh), a), drho)| {
                        one(m, x, v, vh, rho, rhoh, a, drho)
                    });
            }
        }
        Err(_) => {
            for (m, mut x, mut v, mut vh, mut rho, mut rhoh, a, drho) in query.iter_mut() {
                one(m, &mut x, &mut v, &mut vh, &mut rho, &mut rhoh, a, drho);
            }
        }
    }
}
