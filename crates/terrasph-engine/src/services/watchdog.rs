//! The instability watchdog's further checks (the first ones — non-finite state, leaving
//! the domain, a non-positive step — are `integrate::watchdog`). Each failure stops the run
//! with a message naming the step, the time, the particle ids, the quantity, its value and
//! the likely cause; `Simulation::run` then writes a last frame and the CLI `summary.json`.
//!
//! 1. Δt collapsing below [`DT_FLOOR_FRACTION`] × the first step's Δt;
//! 2. density outside [`DENSITY_RANGE`] × ρ₀ (water; [`CAVITATED_DENSITY_RANGE`] for water
//!    with a cavitation pressure) or [`SOIL_DENSITY_RANGE`] × ρ₀ (soil);
//! 3. a particle through a wall — the walls plugin's own check (`physics/walls/checks.rs`,
//!    its system between [`watchdog_checks`] and [`energy_watchdog`], with its tolerance);
//! 4. total energy above what entered by more than [`ENERGY_GAIN_LIMIT`] × the scene's
//!    energy scale (see [`crate::energy`]).
//!
//! Leaving the domain is allowed through a declared outlet: an outlet plugin inserts an
//! [`OutletHook`] (checked by `integrate::watchdog` before it reports a particle outside)
//! and adds the energy it removes to `EnergyBudget::taken_out`.

use crate::ground::components::*;
use crate::ground::config::{FailureKind, RunFailure, RunStatus, SimClock};
use crate::ground::materials::MaterialRegistry;
use crate::services::energy::EnergyBudget;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::{StepLimit, Vector};

/// A step below this fraction of the first step is a collapse.
pub const DT_FLOOR_FRACTION: f64 = 1e-4;
/// Water density must stay within this range of ρ₀ (a Tait pressure of +5 B at the top).
pub const DENSITY_RANGE: (f64, f64) = (0.7, 1.3);
/// Density range of water with a cavitation pressure (`cavitation_pressure`): wide below, since
/// water that has cavitated carries no more tension and its continuity density measures the
/// volume it spreads over, not a pressure (a sheet of the 100 m/s jet spreading over the tank's
/// floor fell to 0.20 ρ₀ at dx = 5 mm); the bottom only catches a density heading for zero.
/// The top is [`DENSITY_RANGE`]'s.
pub const CAVITATED_DENSITY_RANGE: (f64, f64) = (0.05, DENSITY_RANGE.1);
/// Soil density must stay within this range of ρ₀. Wide below: the soil's stress does not
/// come from its density, and where a granular flow spreads into a layer one or two particles
/// thick its continuity density falls (to 0.5 ρ₀ at the front of the column collapse at
/// dx = 2.5 mm), which is not a failure.
pub const SOIL_DENSITY_RANGE: (f64, f64) = (0.2, 2.0);
/// Energy created beyond this fraction of the energy scale stops the run. Measured, the
/// largest (E − E_in)/scale over a whole coarse run: 2.6e-3 (upward seepage at 1.1 i_c,
/// 0.15 s: the seepage cell's imposed gradient does work the budget does not book as
/// brought in), 1.0e-3 (still water, 5 particles across, 2 s), 1.6e-4 (dam break, 5
/// across), 4e-5 (dam break, L/dx = 20), below 1e-6 for the soil cases (column collapse,
/// slope, cut, soil at rest, saturated column). 0.05 keeps a margin of 19 over the largest;
/// a time step forced to 4× the CFL limit creates 0.35 of the scale within 20 steps
/// (`tests/it/watchdog.rs`).
pub const ENERGY_GAIN_LIMIT: f64 = 0.05;
/// At most this many particle ids are listed in a message.
pub const MAX_IDS: usize = 8;

/// The density range of each material, as a fraction of its ρ₀, registered by the plugin that
/// owns the material ([`register_density_range`]: water [`DENSITY_RANGE`] or
/// [`CAVITATED_DENSITY_RANGE`], soil [`SOIL_DENSITY_RANGE`]); a material without one is not
/// checked.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct DensityRanges {
    /// (lowest, highest) ρ/ρ₀, indexed by `MaterialId.0`.
    pub by_material: Vec<Option<(f64, f64)>>,
}

/// Registers the density range (lowest, highest) × ρ₀ of `material`'s particles.
pub fn register_density_range(world: &mut World, material: MaterialId, range: (f64, f64)) {
    let mut all = world.get_resource_or_insert_with(DensityRanges::default);
    crate::services::per_material::set_for_material(&mut all.by_material, material, range);
}

/// State the watchdog keeps between steps (saved in checkpoints).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct WatchdogState {
    /// Δt of the first step \[s\] (the reference for the collapse floor).
    pub dt_first: Option<f64>,
}

/// Declared outlets: `allows(id, x)` is true where particle `id` at `x` may leave the
/// domain. Inserted by an outlet plugin; without it, leaving the domain stops the run.
#[derive(Resource)]
pub struct OutletHook<V: Vector> {
    /// Whether leaving at this place is allowed.
    pub allows: Box<dyn Fn(u64, V) -> bool + Send + Sync>,
}

impl<V: Vector> std::fmt::Debug for OutletHook<V> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("OutletHook")
    }
}

/// Where a failure happened and what limited the last step, for the messages: (`step n, t =
/// … s`, the step limit's description). Call it on a failure only (it formats a string).
pub fn failure_context(clock: &SimClock) -> (String, &'static str) {
    let at = format!("step {}, t = {:.6} s", clock.step, clock.time);
    (at, clock.last_limit.map_or("nothing yet", |l| l.describe()))
}

/// Up to [`MAX_IDS`] particle ids for a message, with how many more there are.
pub fn ids_text(ids: &[u64]) -> String {
    let shown: Vec<String> = ids.iter().take(MAX_IDS).map(|i| i.to_string()).collect();
    let more = if ids.len() > MAX_IDS { format!(" and {} more", ids.len() - MAX_IDS) } else { String::new() };
    format!("{}{more}", shown.join(", "))
}

/// The particles the watchdog reads.
pub type Checked<'w, 's, V> = Query<
    'w,
    's,
    (
        &'static ParticleId,
        &'static MaterialId,
        &'static Position<V>,
        &'static HalfVelocity<V>,
        &'static Density,
    ),
    Without<Ghost>,
>;

/// `f` over every particle, table by table in parallel (rayon over the table's slices), the
/// results in table order (callers sort them by id, so thread count never shows).
pub fn par_filter_map<V: Vector, T: Send>(
    query: &Checked<'_, '_, V>,
    f: impl Fn(&ParticleId, &MaterialId, &Position<V>, &HalfVelocity<V>, &Density) -> Option<T> + Sync,
) -> Vec<T> {
    match query.contiguous_iter() {
        Ok(tables) => {
            let mut out = Vec::new();
            for (id, m, x, vh, rho) in tables {
                out.par_extend(
                    id.par_iter()
                        .zip(m.par_iter())
                        .zip(x.par_iter())
                        .zip(vh.par_iter())
                        .zip(rho.par_iter())
                        .with_min_len(4096)
                        .filter_map(|((((id, m), x), vh), rho)| f(id, m, x, vh, rho)),
                );
            }
            out
        }
        Err(_) => query.iter().filter_map(|(id, m, x, vh, rho)| f(id, m, x, vh, rho)).collect(),
    }
}

/// System (`Integrate/Clock`, after `integrate::watchdog`): checks 1 and 2 above (the walls
/// plugin's check 3, `walls::checks::wall_checks`, and [`energy_watchdog`] follow). Reads the
/// clock, the materials, the [`DensityRanges`], ParticleId, MaterialId, Position,
/// HalfVelocity, Density; writes [`WatchdogState`] and, on a failure, [`RunStatus`].
pub fn watchdog_checks<V: Vector>(
    clock: Res<SimClock>,
    registry: Res<MaterialRegistry>,
    ranges: Option<Res<DensityRanges>>,
    mut state: ResMut<WatchdogState>,
    mut status: ResMut<RunStatus>,
    query: Checked<'_, '_, V>,
) {
    if *status != RunStatus::Running {
        return;
    }
    // 1. Δt collapse.
    let dt_first = *state.dt_first.get_or_insert(clock.dt);
    let floor = DT_FLOOR_FRACTION * dt_first;
    if !matches!(clock.last_limit, Some(StepLimit::EndTime | StepLimit::Fixed)) && clock.dt < floor {
        let (at, limit) = failure_context(&clock);
        *status = RunStatus::Failed(RunFailure::new(
            FailureKind::TimeStepFloor,
            format!(
                "{at}: the time step collapsed to {:.3e} s, below the floor {floor:.3e} s ({DT_FLOOR_FRACTION} x the first step {dt_first:.3e} s), limited by {limit}. Likely cause: the stiffness is too high for the resolution or particles are colliding (accelerations growing without bound)",
                clock.dt
            ),
        ));
        return;
    }
    let mats = registry.entries();
    // 2. Density range.
    let range = |m: &MaterialId| -> Option<(f64, f64, f64)> {
        let (lo, hi) = ranges.as_ref()?.by_material.get(m.0 as usize).copied().flatten()?;
        Some((mats[m.0 as usize].rho0, lo, hi))
    };
    let mut bad: Vec<(u64, f64, (f64, f64, f64))> = par_filter_map(&query, |id, m, _, _, rho| {
        let (rho0, lo, hi) = range(m)?;
        let r = rho.0 / rho0;
        (!(lo..=hi).contains(&r)).then_some((id.0, rho.0, (rho0, lo, hi)))
    });
    if !bad.is_empty() {
        bad.sort_by_key(|b| b.0);
        let ids: Vec<u64> = bad.iter().map(|b| b.0).collect();
        let (_, rho, (rho0, lo, hi)) = bad[0];
        let (at, limit) = failure_context(&clock);
        *status = RunStatus::Failed(RunFailure::new(
            FailureKind::Density,
            format!(
                "{at}: density of particle(s) {} is out of range: particle {} has {rho:.6e} kg/m^3, {:.3} x the reference {rho0} kg/m^3, outside [{lo}, {hi}] x rho0. Likely cause: the time step is too large or the sound speed too low for the flow (last dt = {:.3e} s, limited by {limit})",
                ids_text(&ids),
                bad[0].0,
                rho / rho0,
                clock.dt
            ),
        ));
    }
}

/// System (`Integrate/Clock`, after [`watchdog_checks`] and the plugins' checks): check 4
/// above, energy created. Reads the clock and the [`EnergyBudget`]; writes, on a failure,
/// [`RunStatus`].
pub fn energy_watchdog(
    clock: Res<SimClock>,
    budget: Option<Res<EnergyBudget>>,
    mut status: ResMut<RunStatus>,
) {
    if *status != RunStatus::Running {
        return;
    }
    // 4. Energy created.
    if let Some(b) = budget {
        let gain = b.total() - (b.initial + b.brought_in - b.taken_out);
        if gain > ENERGY_GAIN_LIMIT * b.scale {
            let (at, limit) = failure_context(&clock);
            *status = RunStatus::Failed(RunFailure::new(
                FailureKind::Energy,
                format!(
                    "{at}: total energy {:.6e} exceeds what entered ({:.6e}) by {gain:.3e}, more than {ENERGY_GAIN_LIMIT} x the scene's energy scale {:.3e} (kinetic {:.3e}, potential {:.3e}, elastic {:.3e}). Likely cause: the time step is too large or the stiffness too high: the scheme is creating energy (last dt = {:.3e} s, limited by {limit})",
                    b.total(),
                    b.initial + b.brought_in - b.taken_out,
                    b.scale,
                    b.kinetic,
                    b.potential,
                    b.elastic,
                    clock.dt
                ),
            ));
        }
    }
}
