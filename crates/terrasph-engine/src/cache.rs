//! The particle cache: hot fields copied once per step into a structure of arrays sorted by
//! (cell, particle id), on which every neighbour loop runs with rayon (DESIGN.md: within
//! 1–4 % of a plain `Vec` loop, where `Query::get` per neighbour was 2–5× slower).
//!
//! Stage [`crate::SphSet::Neighbours`] fills it; stages up to [`crate::ForcesSet::WriteBack`]
//! read and write it; `WriteBack` copies the results into the components.

use crate::components::*;
use crate::config::SimConfig;
use crate::materials::MaterialRegistry;
use bevy_ecs::prelude::*;
use terrasph_core::{CellGrid, GridSpec, SymTensor, Vector};

/// Per-material constants the hot loops need, indexed by `MaterialId.0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairMaterial {
    /// Artificial viscosity α (Eq. 38).
    pub alpha: f64,
    /// Artificial viscosity β (Eq. 38).
    pub beta: f64,
    /// Interaction group (see [`crate::MaterialInfo::group`]).
    pub group: u8,
    /// Boundary (wall) particle: fixed, takes part in every group's sums.
    pub boundary: bool,
    /// Dynamic viscosity for the laminar term of Morris et al. (1997) [Pa·s]; 0 = off.
    pub morris_mu: f64,
}

/// Rates produced by the force stage for one particle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rates<V: Vector> {
    /// Acceleration [m/s²].
    pub acc: V,
    /// Density rate [kg/m³/s].
    pub drho: f64,
    /// Largest |φ_ij| of Eq. 39 over the particle's pairs [m/s], for the CFL of Eq. 48.
    pub max_phi: f64,
}

/// Sorted structure-of-arrays copy of the particles (see module doc).
#[derive(Resource, Debug)]
pub struct ParticleCache<V: Vector> {
    /// Entity of each sorted particle.
    pub entity: Vec<Entity>,
    /// Particle id.
    pub id: Vec<u64>,
    /// Material index.
    pub mat: Vec<u16>,
    /// Position [m] (wrapped into periodic boxes).
    pub pos: Vec<V>,
    /// Velocity vⁿ [m/s].
    pub vel: Vec<V>,
    /// Velocity used in viscous terms [m/s]: vⁿ, or for wall particles the no-slip
    /// extrapolation 2 v_w − ṽ (Adami et al. 2012).
    pub vel_visc: Vec<V>,
    /// Mass [kg, or kg/m in 2D].
    pub mass: Vec<f64>,
    /// Density [kg/m³].
    pub rho: Vec<f64>,
    /// Pressure [Pa].
    pub p: Vec<f64>,
    /// Sound speed [m/s].
    pub c: Vec<f64>,
    /// Deviatoric / extra stress [Pa].
    pub stress: Vec<SymTensor>,
    /// Outputs of the force stage.
    pub rates: Vec<Rates<V>>,
    /// Scratch: packed neighbour records, filled by the pair pass.
    pub records: Vec<crate::pair_forces::NeighbourRecord<V>>,
    /// Sorted indices of boundary particles.
    pub boundary: Vec<u32>,
    /// Entity index → sorted index (for write-back in table order).
    pub lut: Vec<u32>,
    /// Per-material constants.
    pub materials: Vec<PairMaterial>,
    /// Whether any particle carries a non-zero `stress` this step (set by the plugins that
    /// write it); the pair pass skips the stress terms otherwise.
    pub has_stress: bool,
    /// The neighbour grid.
    pub grid: CellGrid<V>,
    order: Vec<u32>,
    rank: Vec<u32>,
    tbl_pos: Vec<V>,
    tbl_id: Vec<u64>,
}

impl<V: Vector> ParticleCache<V> {
    /// An empty cache over the grid of `config`'s domain with support radius 2h.
    pub fn new(config: &SimConfig<V>) -> Result<Self, terrasph_core::GridError> {
        let grid = CellGrid::new(&GridSpec {
            min: config.domain_min,
            max: config.domain_max,
            periodic: config.periodic,
            support: 2.0 * config.h,
        })?;
        Ok(ParticleCache {
            entity: Vec::new(),
            id: Vec::new(),
            mat: Vec::new(),
            pos: Vec::new(),
            vel: Vec::new(),
            vel_visc: Vec::new(),
            mass: Vec::new(),
            rho: Vec::new(),
            p: Vec::new(),
            c: Vec::new(),
            stress: Vec::new(),
            rates: Vec::new(),
            records: Vec::new(),
            boundary: Vec::new(),
            lut: Vec::new(),
            materials: Vec::new(),
            has_stress: false,
            grid,
            order: Vec::new(),
            rank: Vec::new(),
            tbl_pos: Vec::new(),
            tbl_id: Vec::new(),
        })
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Whether the cache is empty.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Sorted index of an entity.
    #[inline]
    pub fn index_of(&self, e: Entity) -> usize {
        self.lut[e.index_u32() as usize] as usize
    }
}

/// Size `v` to `n`; existing elements are left as they are (the caller overwrites them).
fn resize<T: Clone>(v: &mut Vec<T>, n: usize, fill: T) {
    if v.len() != n {
        v.clear();
        v.resize(n, fill);
    }
}

/// Stage `Neighbours`: sort the particles by (cell, id) and copy their state into the cache.
/// Reads Position, ParticleId, Velocity, Mass, Density, Pressure, Stress, MaterialId;
/// writes the [`ParticleCache`]. Sound speeds are filled by the material plugins.
pub fn build_cache<V: Vector>(
    mut cache: ResMut<ParticleCache<V>>,
    registry: Res<MaterialRegistry>,
    query: Query<(
        Entity,
        &ParticleId,
        &MaterialId,
        &Position<V>,
        &Velocity<V>,
        &Mass,
        &Density,
        &Pressure,
        &Stress,
    )>,
) {
    let cache = &mut *cache;
    let n = query.iter().len();
    cache.tbl_pos.clear();
    cache.tbl_id.clear();
    let mut max_entity = 0;
    for (e, id, _, x, ..) in query.iter() {
        cache.tbl_pos.push(cache.grid.wrap(x.0));
        cache.tbl_id.push(id.0);
        max_entity = max_entity.max(e.index_u32() as usize);
    }
    cache.grid.sort(&cache.tbl_pos, &cache.tbl_id, &mut cache.order);
    resize(&mut cache.rank, n, 0);
    for (i, &k) in cache.order.iter().enumerate() {
        cache.rank[k as usize] = i as u32;
    }
    resize(&mut cache.entity, n, Entity::PLACEHOLDER);
    resize(&mut cache.id, n, 0);
    resize(&mut cache.mat, n, 0);
    resize(&mut cache.pos, n, V::ZERO);
    resize(&mut cache.vel, n, V::ZERO);
    resize(&mut cache.mass, n, 0.0);
    resize(&mut cache.rho, n, 0.0);
    resize(&mut cache.p, n, 0.0);
    resize(&mut cache.stress, n, SymTensor::ZERO);
    if cache.lut.len() < max_entity + 1 {
        cache.lut.resize(max_entity + 1, u32::MAX);
    }
    for (k, (e, id, m, _, v, mass, rho, p, s)) in query.iter().enumerate() {
        let i = cache.rank[k] as usize;
        cache.entity[i] = e;
        cache.id[i] = id.0;
        cache.mat[i] = m.0;
        cache.pos[i] = cache.tbl_pos[k];
        cache.vel[i] = v.0;
        cache.mass[i] = mass.0;
        cache.rho[i] = rho.0;
        cache.p[i] = p.0;
        cache.stress[i] = s.0;
        cache.lut[e.index_u32() as usize] = i as u32;
    }
    cache.vel_visc.clone_from(&cache.vel);
    resize(&mut cache.c, n, 0.0);
    resize(&mut cache.rates, n, Rates::default()); // every entry is written by the pair pass
    cache.has_stress = false;
    // Per-material table and boundary list.
    let entries = registry.entries();
    if cache.materials.len() != entries.len() {
        cache.materials = entries
            .iter()
            .map(|m| PairMaterial {
                alpha: m.viscosity.alpha,
                beta: m.viscosity.beta,
                group: m.group,
                boundary: m.boundary,
                morris_mu: 0.0,
            })
            .collect();
    }
    cache.boundary.clear();
    for i in 0..n {
        if cache.materials[cache.mat[i] as usize].boundary {
            cache.boundary.push(i as u32);
        }
    }
}

/// Stage `Forces/WriteBack`: copy the cache's results into the components.
/// Reads the [`ParticleCache`]; writes Acceleration, DensityRate, Density, Pressure, Stress.
pub fn write_back<V: Vector>(
    cache: Res<ParticleCache<V>>,
    mut query: Query<(
        Entity,
        &mut Acceleration<V>,
        &mut DensityRate,
        &mut Density,
        &mut Pressure,
        &mut Stress,
    )>,
) {
    for (e, mut a, mut drho, mut rho, mut p, mut s) in query.iter_mut() {
        let i = cache.index_of(e);
        let r = &cache.rates[i];
        a.0 = r.acc;
        drho.0 = r.drho;
        rho.0 = cache.rho[i];
        p.0 = cache.p[i];
        s.0 = cache.stress[i];
    }
}
