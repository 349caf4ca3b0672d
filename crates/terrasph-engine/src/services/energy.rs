//! The energy budget of every run: kinetic, potential, stored (elastic) energy, what came
//! in and what went out, and the rest — what the scheme dissipated.
//!
//! - kinetic K = Σ ½ m |v|², with v the full-step velocity vⁿ;
//! - potential P = −Σ m g·(x − x⁰), accumulated step by step as P ← P − Δt Σ m g·v^{n+½}
//!   (exact for the leap-frog, x^{n+1} − xⁿ = Δt v^{n+½}, and right across periodic wraps);
//! - stored E = Σ e_m(m, ρ, p, s), with e_m the stored energy of the particle's material,
//!   registered by the plugin that owns the material ([`register_stored_model`]): the water
//!   plugin registers m e(ρ) ([`StoredEnergy::Tait`]), the soil plugin (m/ρ) (p²/2K + s:s/4G)
//!   ([`StoredEnergy::Elastic`]), a user plugin any function ([`register_stored_energy`]);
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

use crate::ground::components::*;
use crate::ground::config::{SimClock, SimConfig};
use crate::ground::materials::MaterialRegistry;
use crate::services::per_material::set_for_material;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::Arc;
use terrasph_core::energy::{elastic_energy_density, tait_internal_energy};
use terrasph_core::{SymTensor, Tait, Vector};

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

/// A user model's stored energy of one particle \[J\] (\[J/m\] in 2D) from its mass \[kg\]
/// (\[kg/m\]), density \[kg/m³\], pressure \[Pa\] and deviatoric stress \[Pa\].
pub type StoredEnergyFn = Arc<dyn Fn(f64, f64, f64, &SymTensor) -> f64 + Send + Sync>;

/// How the particles of one material store energy: the built-in models, evaluated without a
/// virtual call (the budget sums them over every particle every step), or the function a
/// plugin registered.
#[derive(Clone)]
pub enum StoredEnergy {
    /// m e(ρ) of the Tait equation of state (Bui et al. 2007, Eq. 24;
    /// `terrasph_core::energy::tait_internal_energy`) \[J\]: the water plugin's.
    Tait(Tait),
    /// (m/ρ) (p²/2K + s:s/4G), the linear elastic energy density times the volume
    /// (`terrasph_core::energy::elastic_energy_density`) \[J\]: the soil plugin's.
    Elastic {
        /// Bulk modulus K \[Pa\].
        bulk: f64,
        /// Shear modulus G \[Pa\].
        shear: f64,
    },
    /// Any other model: the function its plugin registered ([`register_stored_energy`]).
    Model(StoredEnergyFn),
}

impl StoredEnergy {
    /// Stored energy of one particle \[J\] (\[J/m\] in 2D) from its mass \[kg\] (\[kg/m\]),
    /// density \[kg/m³\], pressure \[Pa\] and deviatoric stress \[Pa\].
    #[inline]
    pub fn of(&self, mass: f64, rho: f64, p: f64, s: &SymTensor) -> f64 {
        match self {
            StoredEnergy::Tait(t) => mass * tait_internal_energy(t, rho),
            StoredEnergy::Elastic { bulk, shear } => mass / rho * elastic_energy_density(p, s, *bulk, *shear),
            StoredEnergy::Model(f) => f(mass, rho, p, s),
        }
    }
}

impl std::fmt::Debug for StoredEnergy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StoredEnergy::Tait(t) => f.debug_tuple("Tait").field(t).finish(),
            StoredEnergy::Elastic { bulk, shear } => {
                f.debug_struct("Elastic").field("bulk", bulk).field("shear", shear).finish()
            }
            StoredEnergy::Model(_) => f.write_str("Model(..)"),
        }
    }
}

/// The stored energy of each material, registered by the plugin that owns the material
/// ([`register_stored_model`], [`register_stored_energy`]); a material without one stores
/// nothing (kinetic and potential energy only).
#[derive(Resource, Clone, Debug, Default)]
pub struct StoredEnergies {
    /// Indexed by `MaterialId.0`.
    pub by_material: Vec<Option<StoredEnergy>>,
}

/// Registers `model` as the stored energy of the particles of `material` (a plugin calls it
/// in its `build` for each material it owns).
pub fn register_stored_model(world: &mut World, material: MaterialId, model: StoredEnergy) {
    let mut all = world.get_resource_or_insert_with(StoredEnergies::default);
    set_for_material(&mut all.by_material, material, model);
}

/// Registers `energy`, a function of (mass, ρ, p, s) \[J\], as the stored energy of the
/// particles of `material` ([`StoredEnergy::Model`]; the built-in models register theirs with
/// [`register_stored_model`]).
pub fn register_stored_energy(
    world: &mut World,
    material: MaterialId,
    energy: impl Fn(f64, f64, f64, &SymTensor) -> f64 + Send + Sync + 'static,
) {
    register_stored_model(world, material, StoredEnergy::Model(Arc::new(energy)));
}

/// How a material stores energy.
#[derive(Clone, Debug)]
pub(crate) enum Stored {
    /// Boundary particles: not part of the budget.
    Boundary,
    /// The model its plugin registered.
    Model(StoredEnergy),
    /// Anything else: kinetic and potential only.
    Nothing,
}

/// Every material's [`Stored`], indexed by `MaterialId.0`.
pub(crate) fn stored_models(registry: &MaterialRegistry, stored: Option<&StoredEnergies>) -> Vec<Stored> {
    (0..registry.entries().len())
        .map(|m| {
            let id = MaterialId(m as u16);
            if registry.get(id).boundary {
                return Stored::Boundary;
            }
            match stored.and_then(|s| s.by_material.get(m)).and_then(Option::as_ref) {
                Some(f) => Stored::Model(f.clone()),
                None => Stored::Nothing,
            }
        })
        .collect()
}

/// Stored energy of one particle \[J\].
#[inline]
pub(crate) fn stored_energy(model: &Stored, mass: f64, rho: f64, p: f64, s: &SymTensor) -> f64 {
    match model {
        Stored::Model(f) => f.of(mass, rho, p, s),
        Stored::Boundary | Stored::Nothing => 0.0,
    }
}

/// Sets the initial budget from the spawned state (called at the end of `Scene::build`).
pub fn init_budget<V: Vector>(world: &mut World) {
    let terms = initial_terms::<V>(world);
    set_initial_budget::<V>(world, &[terms]);
}

/// What the initial budget is made of, over the particles `world` holds: kinetic energy K₀
/// \[J\], stored energy E₀ \[J\], mass M \[kg\], the largest v² \[m²/s²\] and the lowest and
/// highest position along the vertical \[m\] of the non-boundary particles.
pub fn initial_terms<V: Vector>(world: &mut World) -> [f64; 6] {
    let models = stored_models(world.resource::<MaterialRegistry>(), world.get_resource::<StoredEnergies>());
    let up = crate::ground::config::up_axis(world.resource::<SimConfig<V>>().gravity);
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
    [k, e, mass, v2max, lo, hi]
}

/// Sets the initial budget from the [`initial_terms`] of each rank's particles, in rank order
/// (one process: one set of terms).
pub fn set_initial_budget<V: Vector>(world: &mut World, by_rank: &[[f64; 6]]) {
    let g = world.resource::<SimConfig<V>>().gravity;
    let dx = world.resource::<SimConfig<V>>().dx;
    let [mut k, mut e, mut mass, mut v2max, mut lo, mut hi] =
        [0.0, 0.0, 0.0, 0.0, f64::INFINITY, f64::NEG_INFINITY];
    for t in by_rank {
        k += t[0];
        e += t[1];
        mass += t[2];
        v2max = v2max.max(t[3]);
        lo = lo.min(t[4]);
        hi = hi.max(t[5]);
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

/// The order of the budget's sums: the storage order (fixed chunks of each table), or the
/// cache's (cell, id) order, which a plugin that spawns and despawns particles selects (the
/// inflow plugin: the storage order then depends on the history, which a resumed run does
/// not repeat).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EnergySumOrder {
    /// Fixed chunks of each table, in storage order.
    #[default]
    Storage,
    /// Each particle at its place in the cache.
    Cache,
}

/// System (`Integrate/Clock`, after the clock): update the budget for the step just taken.
/// Reads MaterialId, Mass, Velocity, HalfVelocity, Density, Pressure, Stress, the clock, the
/// gravity and the material models (in the cache's order, [`EnergySumOrder::Cache`], also
/// ParticleId and the cache);
/// writes [`EnergyBudget`].
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn track_energy<V: Vector>(
    clock: Res<SimClock>,
    config: Res<SimConfig<V>>,
    registry: Res<MaterialRegistry>,
    stored: Option<Res<StoredEnergies>>,
    order: Option<Res<EnergySumOrder>>,
    cache: Res<crate::ground::cache::ParticleCache<V>>,
    mut budget: ResMut<EnergyBudget>,
    query: Query<
        (
            Entity,
            &ParticleId,
            &MaterialId,
            &Mass,
            &Velocity<V>,
            &HalfVelocity<V>,
            &Density,
            &Pressure,
            &Stress,
        ),
        Without<Ghost>,
    >,
    comm: Option<Res<crate::ground::comm::Comm>>,
) {
    let models = stored_models(&registry, stored.as_deref());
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
    if order.is_some_and(|o| *o == EnergySumOrder::Cache) {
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
    } else {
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
    }
    let mut sums = parts.into_iter().fold([0.0; 3], add);
    if let Some(comm) = comm {
        // every rank's own particles, added in rank order (the same bits on every rank)
        let all = comm.sum_f64(&sums);
        sums = [all[0], all[1], all[2]];
    }
    let [k, e, power] = sums;
    budget.kinetic = k;
    budget.elastic = e;
    budget.potential -= clock.dt * power;
}
