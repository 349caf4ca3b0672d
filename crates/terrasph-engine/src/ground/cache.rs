//! The particle cache: hot fields copied once per step into a structure of arrays sorted by
//! (cell, particle id), on which every neighbour loop runs with rayon (measured: within
//! 1–4 % of a plain `Vec` loop, where `Query::get` per neighbour was 2–5× slower).
//!
//! Stage [`crate::SphSet::Neighbours`] fills it; stages up to [`crate::ForcesSet::WriteBack`]
//! read and write it; `WriteBack` copies the results into the components.

use crate::ground::components::*;
use crate::ground::config::SimConfig;
use crate::ground::materials::MaterialRegistry;
use crate::ground::skin::VerletSkin;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::{CellGrid, GridSpec, NeighbourList, SymTensor, Vector};

/// Per-material constants the hot loops need, indexed by `MaterialId.0`: generic ones only
/// (from the [`MaterialRegistry`]); a plugin's own constants of the pair pass live in that
/// plugin's resource (the water plugin's `WaterPairTerms`).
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
    /// Reference density ρ₀ \[kg/m³\].
    pub rho0: f64,
    /// Reference sound speed c₀ \[m/s\].
    pub c0: f64,
}

/// Rates produced by the force stage for one particle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rates<V: Vector> {
    /// Acceleration \[m/s²\].
    pub acc: V,
    /// Density rate \[kg/m³/s\].
    pub drho: f64,
    /// Largest |φ_ij| of Eq. 39 over the particle's pairs \[m/s\], for the CFL of Eq. 48.
    pub max_phi: f64,
}

/// Sorted structure-of-arrays copy of the particles (see module doc): the generic columns
/// every phase has. A plugin's own per-particle state lives in that plugin's resources, in the
/// same sorted order (the soil plugin's `ArtificialStress`), or in [`CacheColumns`].
#[derive(Resource, Debug)]
pub struct ParticleCache<V: Vector> {
    /// Entity of each sorted particle.
    pub entity: Vec<Entity>,
    /// Particle id.
    pub id: Vec<u64>,
    /// Material index.
    pub mat: Vec<u16>,
    /// Position \[m\] (wrapped into periodic boxes).
    pub pos: Vec<V>,
    /// Velocity vⁿ \[m/s\].
    pub vel: Vec<V>,
    /// Velocity used in viscous terms \[m/s\]: vⁿ, or for wall particles the no-slip
    /// extrapolation 2 v_w − ṽ (Adami et al. 2012).
    pub vel_visc: Vec<V>,
    /// Mass \[kg, or kg/m in 2D\].
    pub mass: Vec<f64>,
    /// Density \[kg/m³\].
    pub rho: Vec<f64>,
    /// Pressure \[Pa\].
    pub p: Vec<f64>,
    /// Sound speed \[m/s\].
    pub c: Vec<f64>,
    /// Deviatoric / extra stress \[Pa\].
    pub stress: Vec<SymTensor>,
    /// Outputs of the force stage.
    pub rates: Vec<Rates<V>>,
    /// Scratch: packed neighbour records, filled by the pair pass.
    pub records: Vec<NeighbourRecord<V>>,
    /// Scratch: σ/ρ² per particle \[Pa m⁶/kg²\], filled by the pair pass when it reads stress
    /// (so that each pair does not divide again).
    pub stress_r2: Vec<SymTensor>,
    /// Scratch: the volume m/ρ per particle \[m³ (2D: m²)\], filled by
    /// [`ParticleCache::fill_volumes`] for the velocity gradient.
    pub volume: Vec<f64>,
    /// Sorted indices of boundary particles.
    pub boundary: Vec<u32>,
    /// Whether each sorted particle is a ghost of another rank (`services::halo`); empty in
    /// a run of one process. The time step and the wall checks skip ghost rows.
    pub ghost: Vec<bool>,
    /// Entity index → sorted index (for write-back in table order).
    pub lut: Vec<u32>,
    /// Per-material constants.
    pub materials: Vec<PairMaterial>,
    /// Whether any particle carries a non-zero `stress` this step (set by the plugins that
    /// write it); the pair pass skips the stress terms otherwise.
    pub has_stress: bool,
    /// Whether a plugin reads or writes the `Stress` component (soil, Newtonian viscous
    /// water): only then is it gathered into `stress` and written back. Set at build.
    pub carry_stress: bool,
    /// The neighbour grid.
    pub grid: CellGrid<V>,
    /// The neighbours within the grid's support of each particle, in the grid's candidate
    /// order, rebuilt with the grid's order (`terrasph_core::neighbour_list`): a loop that
    /// cuts at 2h walks it instead of the cells, with the same sums.
    pub neighbours: NeighbourList,
    /// The list's cut-off, the grid's support (1 + s)·2h \[m\].
    list_cut: f64,
    /// Columns added by plugins (see [`CacheColumns`]).
    pub columns: CacheColumns,
    /// The Verlet skin: when the grid's order may be kept (see [`crate::skin`]).
    pub skin: VerletSkin<V>,
    order: Vec<u32>,
    table: TableCopy<V>,
}

impl<V: Vector> ParticleCache<V> {
    /// An empty cache over the grid of `config`'s domain with support radius (1 + s)·2h,
    /// s the Verlet skin (`SimConfig::neighbour_skin`, 0 = rebuilt every step).
    pub fn new(config: &SimConfig<V>) -> Result<Self, terrasph_core::GridError> {
        let s = config.neighbour_skin;
        let grid = CellGrid::new(&GridSpec {
            min: config.domain_min,
            max: config.domain_max,
            periodic: config.periodic,
            support: (1.0 + s) * 2.0 * config.h,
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
            stress_r2: Vec::new(),
            volume: Vec::new(),
            boundary: Vec::new(),
            ghost: Vec::new(),
            lut: Vec::new(),
            materials: Vec::new(),
            has_stress: false,
            carry_stress: false,
            grid,
            neighbours: NeighbourList::default(),
            list_cut: (1.0 + s) * 2.0 * config.h,
            columns: CacheColumns::default(),
            skin: VerletSkin::new(s * config.h),
            order: Vec::new(),
            table: TableCopy::default(),
        })
    }

    /// Rebuild [`ParticleCache::neighbours`] after a sort of the grid: from the positions
    /// sorted by, that is the cache's own or, with a skin, its reference (which a resumed
    /// run takes from its checkpoint), for the grid's support.
    pub fn build_neighbour_list(&mut self) {
        let skin = &self.skin.positions;
        let by = if self.skin.max_move > 0.0 && skin.len() == self.pos.len() { skin } else { &self.pos };
        self.neighbours.build(&self.grid, by, self.list_cut);
    }

    /// Fill [`ParticleCache::volume`] with m/ρ of every particle from the cache's masses and
    /// densities, once per pass that reads it (`crate::gradients::velocity_gradient`, the
    /// seepage coupling), so a pair does not divide.
    pub fn fill_volumes(&mut self) {
        let (mass, rho) = (&self.mass, &self.rho);
        self.volume.resize(mass.len(), 0.0);
        self.volume.par_iter_mut().with_min_len(4096).enumerate().for_each(|(j, v)| *v = mass[j] / rho[j]);
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Whether the cache is empty.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Whether sorted particle `i` is a ghost of another rank (see [`ParticleCache::ghost`]).
    #[inline]
    pub fn is_ghost(&self, i: usize) -> bool {
        self.ghost.get(i).copied().unwrap_or(false)
    }

    /// Sorted index of an entity.
    #[inline]
    pub fn index_of(&self, e: Entity) -> usize {
        self.lut[e.index_u32() as usize] as usize
    }
}

/// Scalar columns a plugin adds to the cache, in the cache's sorted order: the plugin
/// registers a column once ([`CacheColumns::add`], in its `build`), fills it every step
/// after `build_cache` ([`ParticleCache::fill_column`]) and reads or writes it in its own
/// neighbour loop.
#[derive(Clone, Debug, Default)]
pub struct CacheColumns {
    names: Vec<String>,
    data: Vec<Vec<f64>>,
}

/// Handle of a plugin column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ColumnId(pub usize);

impl CacheColumns {
    /// The column called `name`, created empty if new.
    pub fn add(&mut self, name: &str) -> ColumnId {
        if let Some(k) = self.names.iter().position(|n| n == name) {
            return ColumnId(k);
        }
        self.names.push(name.to_string());
        self.data.push(Vec::new());
        ColumnId(self.names.len() - 1)
    }
    /// The column called `name`, if registered.
    pub fn find(&self, name: &str) -> Option<ColumnId> {
        self.names.iter().position(|n| n == name).map(ColumnId)
    }
    /// The values of column `id`, one per sorted particle.
    pub fn get(&self, id: ColumnId) -> &[f64] {
        &self.data[id.0]
    }
    /// Mutable values of column `id`.
    pub fn get_mut(&mut self, id: ColumnId) -> &mut Vec<f64> {
        &mut self.data[id.0]
    }
    /// Two distinct columns at once, the first read-only (e.g. a field and its rate).
    pub fn pair_mut(&mut self, read: ColumnId, write: ColumnId) -> (&[f64], &mut Vec<f64>) {
        assert_ne!(read, write, "pair_mut needs two distinct columns");
        if read.0 < write.0 {
            let (a, b) = self.data.split_at_mut(write.0);
            (&a[read.0], &mut b[0])
        } else {
            let (a, b) = self.data.split_at_mut(read.0);
            (&b[0], &mut a[write.0])
        }
    }
    /// Names of the registered columns.
    pub fn names(&self) -> &[String] {
        &self.names
    }
}

impl<V: Vector> ParticleCache<V> {
    /// Size column `id` to the particle count, set every entry to `fill`, then write
    /// `values` (entity, value) at each entity's sorted index.
    pub fn fill_column(&mut self, id: ColumnId, fill: f64, values: impl Iterator<Item = (Entity, f64)>) {
        let n = self.len();
        let lut = &self.lut;
        let col = self.columns.get_mut(id);
        col.clear();
        col.resize(n, fill);
        for (e, v) in values {
            if let Some(&i) = lut.get(e.index_u32() as usize)
                && (i as usize) < n
            {
                col[i as usize] = v;
            }
        }
    }
}

/// Size `v` to `n`; existing elements are left as they are (the caller overwrites them).
fn resize<T: Clone>(v: &mut Vec<T>, n: usize, fill: T) {
    if v.len() != n {
        v.clear();
        v.resize(n, fill);
    }
}

/// Size `v` to `n` zero stresses, when its length changes (a stress nobody writes stays zero).
fn resize_zeroed(v: &mut Vec<SymTensor>, n: usize) {
    if v.len() != n {
        v.clear();
        v.resize(n, SymTensor::ZERO);
    }
}

/// `dst[i] = f(src[order[i]])`: a parallel, write-sequential gather into sorted order.
fn gather<S: Sync, T: Copy + Send>(
    dst: &mut Vec<T>,
    src: &[S],
    order: &[u32],
    fill: T,
    f: impl Fn(&S) -> T + Sync,
) {
    resize(dst, order.len(), fill);
    dst.par_iter_mut().with_min_len(4096).zip(order.par_iter()).for_each(|(d, &k)| *d = f(&src[k as usize]));
}

/// Sort the table copy's positions (wrapped) and ids by (cell, id) into the cache's order, or
/// keep the last order when the Verlet skin allows it (see [`crate::skin`]); whether it
/// sorted.
fn sort_or_reuse<V: Vector>(cache: &mut ParticleCache<V>) -> bool {
    let ParticleCache { grid, skin, order, table, .. } = cache;
    skin.uses += 1;
    if skin.can_reuse(grid, order, &table.pos, &table.id) {
        return false;
    }
    let by = skin.sort_positions(grid, &table.pos, &table.id);
    grid.sort(&by, &table.id, order);
    skin.record(order, &by, &table.id);
    true
}

/// Stage `Neighbours`: sort the particles by (cell, id) and copy their state into the cache.
/// Reads Position, ParticleId, Velocity, Mass, Density, Pressure, Stress, MaterialId;
/// writes the [`ParticleCache`]. Sound speeds are filled by the material plugins. With a
/// Verlet skin the sort is skipped while no particle has moved more than s·h since the last
/// one ([`crate::skin`]); the state is gathered in that order all the same, and the tables
/// derived from the order alone (entity → slot, the boundary list) are kept.
///
/// With every particle in one table (the usual case), the positions are copied (wrapped into
/// periodic boxes) with the ids for an O(N) counting sort, and every array is gathered in
/// sorted order straight from the table's slices with rayon. Stress is gathered only when a
/// plugin reads it ([`ParticleCache::carry_stress`]).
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
    let carry = cache.carry_stress;
    let sorted;
    // The common case: every particle in one table. Sort on a wrapped copy of the
    // positions, then gather every array straight from the table's slices.
    if let Ok(mut tables) = query.contiguous_iter()
        && let (Some((e, id, m, x, v, mass, rho, p, s)), None) = (tables.next(), tables.next())
    {
        let t = &mut cache.table;
        t.clear();
        let grid = &cache.grid;
        t.pos.par_extend(x.par_iter().map(|c| grid.wrap(c.0)));
        t.id.par_extend(id.par_iter().map(|c| c.0));
        sorted = sort_or_reuse(cache);
        let n = x.len();
        let (order, t) = (&cache.order, &cache.table);
        gather(&mut cache.entity, e, order, Entity::PLACEHOLDER, |c| *c);
        gather(&mut cache.id, &t.id, order, 0, |c| *c);
        gather(&mut cache.mat, m, order, 0, |c| c.0);
        gather(&mut cache.pos, &t.pos, order, V::ZERO, |c| *c);
        gather(&mut cache.vel, v, order, V::ZERO, |c| c.0);
        gather(&mut cache.mass, mass, order, 0.0, |c| c.0);
        gather(&mut cache.rho, rho, order, 0.0, |c| c.0);
        gather(&mut cache.p, p, order, 0.0, |c| c.0);
        if carry {
            gather(&mut cache.stress, s, order, SymTensor::ZERO, |c| c.0);
        } else {
            // Nothing reads the Stress component: the cache's stays zero (resized only).
            resize_zeroed(&mut cache.stress, n);
        }
    } else {
        // Several tables (a plugin added components to some particles): copy table by
        // table in table order, then gather from the copy.
        let t = &mut cache.table;
        t.clear();
        for (e, id, m, x, v, mass, rho, p, s) in query.iter() {
            t.push(e, id.0, m.0, x.0, v.0, mass.0, rho.0, p.0, s.0);
        }
        let grid = &cache.grid;
        t.pos.par_iter_mut().with_min_len(4096).for_each(|x| *x = grid.wrap(*x));
        sorted = sort_or_reuse(cache);
        let (order, t) = (&cache.order, &cache.table);
        gather(&mut cache.entity, &t.entity, order, Entity::PLACEHOLDER, |c| *c);
        gather(&mut cache.id, &t.id, order, 0, |c| *c);
        gather(&mut cache.mat, &t.mat, order, 0, |c| *c);
        gather(&mut cache.pos, &t.pos, order, V::ZERO, |c| *c);
        gather(&mut cache.vel, &t.vel, order, V::ZERO, |c| *c);
        gather(&mut cache.mass, &t.mass, order, 0.0, |c| *c);
        gather(&mut cache.rho, &t.rho, order, 0.0, |c| *c);
        gather(&mut cache.p, &t.p, order, 0.0, |c| *c);
        if carry {
            gather(&mut cache.stress, &t.stress, order, SymTensor::ZERO, |c| *c);
        } else {
            resize_zeroed(&mut cache.stress, order.len());
        }
    }
    if sorted {
        cache.build_neighbour_list();
    }
    let n = cache.order.len();
    if sorted {
        // a new order: the entity → slot table (without a sort the skin kept the order, the
        // same particles in the same slots, so the table stands)
        let max_entity = cache.entity.iter().map(|e| e.index_u32() as usize + 1).max().unwrap_or(0);
        if cache.lut.len() < max_entity {
            cache.lut.resize(max_entity, u32::MAX);
        }
        for (i, e) in cache.entity.iter().enumerate() {
            cache.lut[e.index_u32() as usize] = i as u32;
        }
    }
    resize(&mut cache.vel_visc, n, V::ZERO);
    cache.vel_visc.par_iter_mut().with_min_len(4096).zip(cache.vel.par_iter()).for_each(|(w, v)| *w = *v);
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
                rho0: m.rho0,
                c0: m.c0,
            })
            .collect();
    }
    if sorted {
        // (a fresh cache always sorts first: `VerletSkin::can_reuse` needs a kept order)
        cache.boundary.clear();
        for i in 0..n {
            if cache.materials[cache.mat[i] as usize].boundary {
                cache.boundary.push(i as u32);
            }
        }
    }
}

/// The components copied in table order (scratch of [`build_cache`]).
#[derive(Debug, Default)]
pub struct TableCopy<V: Vector> {
    entity: Vec<Entity>,
    id: Vec<u64>,
    mat: Vec<u16>,
    pos: Vec<V>,
    vel: Vec<V>,
    mass: Vec<f64>,
    rho: Vec<f64>,
    p: Vec<f64>,
    stress: Vec<SymTensor>,
}

impl<V: Vector> TableCopy<V> {
    fn clear(&mut self) {
        self.entity.clear();
        self.id.clear();
        self.mat.clear();
        self.pos.clear();
        self.vel.clear();
        self.mass.clear();
        self.rho.clear();
        self.p.clear();
        self.stress.clear();
    }
    fn push(&mut self, e: Entity, id: u64, m: u16, x: V, v: V, mass: f64, rho: f64, p: f64, s: SymTensor) {
        self.entity.push(e);
        self.id.push(id);
        self.mat.push(m);
        self.pos.push(x);
        self.vel.push(v);
        self.mass.push(mass);
        self.rho.push(rho);
        self.p.push(p);
        self.stress.push(s);
    }
}

/// Stage `Forces/WriteBack`: copy the cache's results into the components, table by table
/// with rayon. Reads the [`ParticleCache`]; writes Acceleration, DensityRate, Density,
/// Pressure, and Stress when a plugin carries it ([`ParticleCache::carry_stress`]).
pub fn write_back<V: Vector>(
    cache: Res<ParticleCache<V>>,
    mut query: Query<(Entity, &mut Acceleration<V>, &mut DensityRate, &mut Density, &mut Pressure)>,
    mut stresses: Query<(Entity, &mut Stress)>,
) {
    let c = &*cache;
    let one =
        |e: &Entity, a: &mut Acceleration<V>, drho: &mut DensityRate, rho: &mut Density, p: &mut Pressure| {
            let i = c.index_of(*e);
            let r = &c.rates[i];
            a.0 = r.acc;
            drho.0 = r.drho;
            rho.0 = c.rho[i];
            p.0 = c.p[i];
        };
    match query.contiguous_iter_mut() {
        Ok(tables) => {
            for (e, mut a, mut drho, mut rho, mut p) in tables {
                e.par_iter()
                    .zip(a.par_iter_mut())
                    .zip(drho.par_iter_mut())
                    .zip(rho.par_iter_mut())
                    .zip(p.par_iter_mut())
                    .with_min_len(4096)
                    .for_each(|((((e, a), drho), rho), p)| one(e, a, drho, rho, p));
            }
        }
        Err(_) => {
            for (e, mut a, mut drho, mut rho, mut p) in query.iter_mut() {
                one(&e, &mut a, &mut drho, &mut rho, &mut p);
            }
        }
    }
    if !c.carry_stress {
        return;
    }
    match stresses.contiguous_iter_mut() {
        Ok(tables) => {
            for (e, mut s) in tables {
                e.par_iter()
                    .zip(s.par_iter_mut())
                    .with_min_len(4096)
                    .for_each(|(e, s)| s.0 = c.stress[c.index_of(*e)]);
            }
        }
        Err(_) => {
            for (e, mut s) in stresses.iter_mut() {
                s.0 = c.stress[c.index_of(e)];
            }
        }
    }
}

/// What the pair pass reads of a neighbour, packed in one cache line (2D: 56 bytes) so that
/// an in-range neighbour costs one line, not seven (measured: 10 % of the pass was bounds
/// checks and indexing into separate arrays).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NeighbourRecord<V: Vector> {
    /// Velocity \[m/s\].
    pub v: V,
    /// Mass.
    pub m: f64,
    /// Density \[kg/m³\].
    pub rho: f64,
    /// p/ρ² \[Pa m⁶/kg²\].
    pub pr2: f64,
    /// Sound speed \[m/s\].
    pub c: f64,
    /// Material index.
    pub mat: u32,
}
