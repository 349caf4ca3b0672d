//! The energy budget of every run: kinetic, potential, stored (elastic) energy, what came
//! in and what went out, and the rest — what the scheme dissipated.
//!
//! - kinetic K = Σ ½ m |v|², with v the full-step velocity vⁿ;
//! - potential P = −Σ m g·(x − x⁰), accumulated step by step as P ← P − Δt Σ m g·v^{n+½}
//!   (exact for the leap-frog, x^{n+1} − xⁿ = Δt v^{n+½}, and right across periodic wraps);
//! - stored E = Σ m e(ρ) for water (Tait, [`tait_internal_energy`]) and
//!   Σ (m/ρ) (p²/2K + s:s/4G) for soil ([`elastic_energy_density`]);
//! - brought in / taken out: energy carried by particles entering or leaving (the nozzles,
//!   reservoirs and outlets of [`crate::inflow`] add to [`EnergyBudget::brought_in`] /
//!   [`EnergyBudget::taken_out`]; the potential energy of a particle counts from its birth),
//!   and the work of moving walls on the particles (`walls::motion::moving_wall_work`, into
//!   `brought_in`);
//! - dissipated D = (K₀ + E₀) + in − out − (K + P + E).
//!
//! In 2D every energy is per metre of thickness \[J/m\]. Sums run in the fixed storage order,
//! so the budget is the same on any number of threads; in a scene with inflows or outlets
//! (whose spawns and despawns make the storage order depend on the history, which a resumed
//! run does not repeat) they run in the cache's (cell, id) order instead.

use crate::components::*;
use crate::config::{SimClock, SimConfig};
use crate::materials::MaterialRegistry;
use crate::output::OutputState;
use crate::soil::SoilMaterials;
use crate::water::WaterMaterials;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use serde::Serialize;
use terrasph_core::energy::{elastic_energy_density, tait_internal_energy};
use terrasph_core::{Tait, Vector};
use terrasph_io::{CsvSeries, OutputError};

/// The running energy budget \[J\] (\[J/m\] in 2D).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct EnergyBudget {
    /// K₀ + E₀: kinetic and stored energy at the start.
    pub initial: f64,
    /// Kinetic energy K now.
    pub kinetic: f64,
    /// Potential energy P now, relative to the start.
    pub potential: f64,
    /// Stored (elastic) energy E now.
    pub elastic: f64,
    /// Energy brought in by inlets so far.
    pub brought_in: f64,
    /// Energy taken out by outlets so far.
    pub taken_out: f64,
    /// The energy scale of the scene, K₀ + E₀ + M |g| H + ½ M v₀²max (H the height of the
    /// bodies): the watchdog's yardstick for "energy created".
    pub scale: f64,
}

impl EnergyBudget {
    /// K + P + E.
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential + self.elastic
    }
    /// What the scheme dissipated: initial + in − out − total.
    pub fn dissipated(&self) -> f64 {
        self.initial + self.brought_in - self.taken_out - self.total()
    }
}

/// The budget as `summary.json` reports it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EnergyReport {
    /// K₀ + E₀.
    pub initial: f64,
    /// K at the end.
    pub kinetic: f64,
    /// P at the end (relative to the start).
    pub potential: f64,
    /// E at the end.
    pub elastic: f64,
    /// K + P + E.
    pub total: f64,
    /// Brought in.
    pub brought_in: f64,
    /// Taken out.
    pub taken_out: f64,
    /// Dissipated (the rest).
    pub dissipated: f64,
    /// Units.
    pub units: &'static str,
}

impl EnergyReport {
    /// From the budget; `dim` picks the units.
    pub fn new(b: &EnergyBudget, dim: usize) -> Self {
        EnergyReport {
            initial: b.initial,
            kinetic: b.kinetic,
            potential: b.potential,
            elastic: b.elastic,
            total: b.total(),
            brought_in: b.brought_in,
            taken_out: b.taken_out,
            dissipated: b.dissipated(),
            units: if dim == 2 { "J/m" } else { "J" },
        }
    }
}

/// How a material stores energy.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Stored {
    /// Boundary particles: not part of the budget.
    Boundary,
    /// Water: the Tait EOS.
    Tait(Tait),
    /// Soil: isotropic elasticity with K and G \[Pa\].
    Soil(f64, f64),
    /// Anything else: kinetic and potential only.
    Nothing,
}

pub(crate) fn stored_models(
    registry: &MaterialRegistry,
    water: Option<&WaterMaterials>,
    soil: Option<&SoilMaterials>,
) -> Vec<Stored> {
    (0..registry.entries().len())
        .map(|m| {
            let id = crate::MaterialId(m as u16);
            if registry.get(id).boundary {
                return Stored::Boundary;
            }
            if let Some(w) = water.and_then(|w| w.by_material.get(m)).and_then(|w| w.as_ref()) {
                return Stored::Tait(w.tait);
            }
            if let Some(s) = soil.and_then(|s| s.get(id)) {
                return Stored::Soil(s.model.elastic.bulk, s.model.elastic.shear);
            }
            Stored::Nothing
        })
        .collect()
}

/// Stored energy of one particle \[J\].
pub(crate) fn stored_energy(
    model: &Stored,
    mass: f64,
    rho: f64,
    p: f64,
    s: &terrasph_core::SymTensor,
) -> f64 {
    match model {
        Stored::Tait(t) => mass * tait_internal_energy(t, rho),
        Stored::Soil(k, g) => mass / rho * elastic_energy_density(p, s, *k, *g),
        Stored::Boundary | Stored::Nothing => 0.0,
    }
}

/// Sets the initial budget from the spawned state (called at the end of `Scene::build`).
pub fn init_budget<V: Vector>(world: &mut World) {
    let models = stored_models(
        world.resource::<MaterialRegistry>(),
        world.get_resource::<WaterMaterials>(),
        world.get_resource::<SoilMaterials>(),
    );
    let g = world.resource::<SimConfig<V>>().gravity;
    let up = crate::scene::up_axis(g);
    let dx = world.resource::<SimConfig<V>>().dx;
    let mut q =
        world.query::<(&MaterialId, &Mass, &Position<V>, &Velocity<V>, &Density, &Pressure, &Stress)>();
    let (mut k, mut e, mut mass, mut v2max) = (0.0, 0.0, 0.0, 0.0f64);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (mat, m, x, v, rho, p, s) in q.iter(world) {
        let model = &models[mat.0 as usize];
        if matches!(model, Stored::Boundary) {
            continue;
        }
        k += 0.5 * m.0 * v.0.length_squared();
        e += stored_energy(model, m.0, rho.0, p.0, &s.0);
        mass += m.0;
        v2max = v2max.max(v.0.length_squared());
        lo = lo.min(x.0.dot(up));
        hi = hi.max(x.0.dot(up));
    }
    let height = if hi >= lo { hi - lo + dx } else { 0.0 };
    let mut scale = k + e + mass * g.length() * height + 0.5 * mass * v2max;
    if scale <= 0.0 {
        // A scene at rest without gravity: 1 J/kg, the energy of a motion at 1.4 m/s.
        scale = mass.max(1e-300);
    }
    world.insert_resource(EnergyBudget {
        initial: k + e,
        kinetic: k,
        elastic: e,
        scale,
        ..Default::default()
    });
}

/// System (`Integrate/Clock`, after the clock): update the budget for the step just taken.
/// Reads MaterialId, Mass, Velocity, HalfVelocity, Density, Pressure, Stress, the clock, the
/// gravity and the material models (with inflows also ParticleId and the cache's order);
/// writes [`EnergyBudget`].
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn track_energy<V: Vector>(
    clock: Res<SimClock>,
    config: Res<SimConfig<V>>,
    registry: Res<MaterialRegistry>,
    water: Option<Res<WaterMaterials>>,
    soil: Option<Res<SoilMaterials>>,
    inflows: Option<Res<crate::inflow::Inflows<V>>>,
    cache: Res<crate::ParticleCache<V>>,
    mut budget: ResMut<EnergyBudget>,
    query: Query<(
        Entity,
        &ParticleId,
        &MaterialId,
        &Mass,
        &Velocity<V>,
        &HalfVelocity<V>,
        &Density,
        &Pressure,
        &Stress,
    )>,
) {
    let models = stored_models(&registry, water.as_deref(), soil.as_deref());
    let g = config.gravity;
    // Sums over fixed chunks of each table, added in order: parallel, and the same bits
    // for any thread count.
    let one = |mat: &MaterialId,
               m: &Mass,
               v: &Velocity<V>,
               vh: &HalfVelocity<V>,
               rho: &Density,
               p: &Pressure,
               s: &Stress| {
        let model = &models[mat.0 as usize];
        if matches!(model, Stored::Boundary) {
            return [0.0; 3];
        }
        [0.5 * m.0 * v.0.length_squared(), stored_energy(model, m.0, rho.0, p.0, &s.0), m.0 * g.dot(vh.0)]
    };
    let add = |a: [f64; 3], b: [f64; 3]| [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
    // fixed chunks (the sum's bits do not depend on the thread count); 1024 so that a 10k
    // scene splits into enough chunks for two threads to share evenly
    const CHUNK: usize = 1024;
    let mut parts: Vec<[f64; 3]> = Vec::new();
    if inflows.is_some() {
        // Each particle's terms at its place in the cache's (cell, id) order; a particle not
        // in the cache (none after a step) after them, by id.
        let n = cache.len();
        let mut terms = vec![[0.0; 3]; n];
        let mut extra: Vec<(u64, [f64; 3])> = Vec::new();
        for (e, id, mat, m, v, vh, rho, p, s) in query.iter() {
            let t = one(mat, m, v, vh, rho, p, s);
            match cache.lut.get(e.index_u32() as usize).map(|&i| i as usize) {
                Some(i) if i < n && cache.entity[i] == e => terms[i] = t,
                _ => extra.push((id.0, t)),
            }
        }
        extra.sort_unstable_by_key(|x| x.0);
        parts = terms.par_chunks(CHUNK).map(|c| c.iter().fold([0.0; 3], |acc, t| add(acc, *t))).collect();
        parts.extend(extra.into_iter().map(|x| x.1));
        let [k, e, power] = parts.into_iter().fold([0.0; 3], add);
        budget.kinetic = k;
        budget.elastic = e;
        budget.potential -= clock.dt * power;
        return;
    }
    match query.contiguous_iter() {
        Ok(tables) => {
            for (_, _, mat, m, v, vh, rho, p, s) in tables {
                let chunks: Vec<[f64; 3]> = (0..mat.len().div_ceil(CHUNK))
                    .into_par_iter()
                    .map(|c| {
                        let r = c * CHUNK..((c + 1) * CHUNK).min(mat.len());
                        r.fold([0.0; 3], |acc, i| {
                            add(acc, one(&mat[i], &m[i], &v[i], &vh[i], &rho[i], &p[i], &s[i]))
                        })
                    })
                    .collect();
                parts.extend(chunks);
            }
        }
        Err(_) => {
            for (_, _, mat, m, v, vh, rho, p, s) in query.iter() {
                parts.push(one(mat, m, v, vh, rho, p, s));
            }
        }
    }
    let [k, e, power] = parts.into_iter().fold([0.0; 3], add);
    budget.kinetic = k;
    budget.elastic = e;
    budget.potential -= clock.dt * power;
}

/// The energy time series `energy.csv` and when its next row is due.
#[derive(Resource, Debug, Default)]
pub struct EnergySeries {
    /// The writer (None without an output folder).
    pub csv: Option<CsvSeries>,
    /// Time of the last row \[s\]; the next is due one probe interval later.
    pub next_sample: f64,
}

/// Columns of `energy.csv`.
pub fn energy_columns(dim: usize) -> Vec<(&'static str, &'static str)> {
    let u = if dim == 2 { "J/m" } else { "J" };
    vec![
        ("t", "s"),
        ("kinetic", u),
        ("potential", u),
        ("elastic", u),
        ("total", u),
        ("brought_in", u),
        ("taken_out", u),
        ("dissipated", u),
    ]
}

/// One row of `energy.csv` at time `t`.
pub fn energy_row(t: f64, b: &EnergyBudget) -> [f64; 8] {
    [t, b.kinetic, b.potential, b.elastic, b.total(), b.brought_in, b.taken_out, b.dissipated()]
}

/// Create `energy.csv` in `dir` and write the row for the current state.
pub fn attach_energy_series<V: Vector>(world: &mut World, dir: &std::path::Path) -> Result<(), OutputError> {
    let mut csv = CsvSeries::create(&dir.join("energy.csv"), &energy_columns(V::DIM))?;
    let t = world.resource::<SimClock>().time;
    let budget = *world.resource::<EnergyBudget>();
    csv.push(&energy_row(t, &budget))?;
    world.insert_resource(EnergySeries { csv: Some(csv), next_sample: t });
    Ok(())
}

/// System (exclusive, `Output`): append a row to `energy.csv` at the probe interval.
/// Reads the clock, [`EnergyBudget`] and the output plan; writes `energy.csv`, and
/// [`crate::RunStatus`] on a write error.
pub fn write_energy<V: Vector>(world: &mut World) {
    let Some(plan) = world.resource::<OutputState>().plan else { return };
    let t = world.resource::<SimClock>().time;
    let budget = *world.resource::<EnergyBudget>();
    let Some(mut series) = world.get_resource_mut::<EnergySeries>() else { return };
    let every = plan.probe_every;
    if series.csv.is_none() || t < series.next_sample + every - 1e-9 * every {
        return;
    }
    while series.next_sample + every <= t + 1e-9 * every {
        series.next_sample += every;
    }
    let result = series.csv.as_mut().map_or(Ok(()), |csv| csv.push(&energy_row(t, &budget)));
    if let Err(e) = result {
        *world.resource_mut::<crate::RunStatus>() = crate::RunStatus::Failed(format!("output failed: {e}"));
    }
}
