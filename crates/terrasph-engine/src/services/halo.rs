//! Domain decomposition: each rank owns the particles of one box of the domain (the
//! recursive bisection of `services::domains`) and keeps copies ([`Ghost`]s) of the other
//! ranks' particles within a halo of its box, refreshed
//! from their owners before every evaluation (the MPI issue; ARCHITECTURE.md, "Decomposed
//! runs").
//!
//! **Same answers as one process.** The cache sorts by (cell, particle id) on a grid with the
//! same origin on every rank, and each owned particle's neighbour list holds the same
//! particles in the same order as in one process, so its sums are the same bit for bit. A
//! ghost's own sums are complete only if its neighbours are all present. So a pass whose
//! per-particle result a later pass reads at a neighbour is either refreshed at the ghosts
//! right after it ([`refresh_rows`], [`refresh_values`]: the density summation, the walls'
//! extrapolation, the Newtonian stress, the soil's limiter, the interface's pressure) or
//! computed by the ghosts themselves with the halo one list support deeper for it (the
//! pore-pressure fit; [`crate::ground::halo_depth`]); then the values of every ghost an owned
//! particle reads are exact, with one exchange of the whole particle state per evaluation
//! and one per refreshed pass. The ghosts and the particles that cross a
//! box's boundary are exchanged only when the neighbour lists are rebuilt, which all ranks
//! decide together by the Verlet skin's own test on their owned particles
//! ([`crate::skin`]); in between, the ghosts keep their table slots, so every rank's skin
//! keeps its order exactly when one process would.
//!
//! The time step (a minimum), the watchdog (a failure anywhere stops every rank) and the
//! energy budget (sums, added in rank order) are reduced over the ranks
//! (`integrate::choose_time_step`, [`agree_status`], `energy::track_energy`): only the last
//! may differ from one process, in the last digits (by at most 5.4e-14 of its total in
//! `tests/it/decomposition.rs`).

use crate::ground::cache::ParticleCache;
use crate::ground::comm::Comm;
use crate::ground::components::*;
use crate::ground::config::{FailureKind, RunFailure, RunStatus};
use crate::services::domains::{Domains, cost_cut};
use crate::services::halo_record::{apply, decode, encode, halo_fields, spawn};
use bevy_ecs::prelude::*;
use terrasph_core::Vector;

/// Whether this rank owns the point `x` (its box holds it): every point in one process.
/// For what every rank decides alike and only the owner does, such as where a nozzle's new
/// particle is born.
pub fn owns_point<V: Vector>(world: &World, x: V) -> bool {
    match (world.get_resource::<Halo<V>>(), world.get_resource::<Comm>()) {
        (Some(h), Some(c)) => {
            let x = world.resource::<ParticleCache<V>>().grid.wrap(x);
            h.domains.owner(x) == c.rank()
        }
        _ => true,
    }
}

/// Records of `per` numbers each from every rank (this rank's `mine`, sorted by id), in
/// the order of their first number, a particle id's bits (`f64::from_bits`): for the sums
/// that one process adds particle by particle in id order, added so here too. `mine`
/// itself in one process.
pub fn gather_by_id(comm: Option<&Comm>, mine: Vec<f64>, per: usize) -> Vec<f64> {
    let Some(comm) = comm else { return mine };
    let all: Vec<f64> = comm.gather_f64(&mine).into_iter().flatten().collect();
    let mut rows: Vec<&[f64]> = all.chunks_exact(per).collect();
    rows.sort_by(|a, b| a[0].total_cmp(&b[0]));
    rows.concat()
}

/// The decomposition of this rank (inserted by `Simulation::decompose`).
#[derive(Resource, Debug)]
pub struct Halo<V: Vector> {
    /// The sub-domains.
    pub domains: Domains,
    /// Halo depth \[m\]: [`Halo::depth`] list supports (1 + s)·2h.
    pub width: f64,
    /// Halo depth in list supports ([`crate::ground::halo_depth::HaloLevels::depth`]).
    pub depth: usize,
    /// The owned particles sent to each rank as ghosts at the last rebuild, in the order sent.
    sent: Vec<Vec<Entity>>,
    /// The ghosts received from each rank at the last rebuild, in the order received.
    ghosts: Vec<Vec<Entity>>,
    /// The owned particles and their wrapped positions at the last rebuild.
    reference: Vec<(Entity, V)>,
    /// Rebuilds so far.
    pub rebuilds: u64,
    /// Particle records sent so far (ghost refreshes, new ghosts and migrants).
    pub records_sent: u64,
    /// Particles this rank handed to another so far (they left its box).
    pub migrated: u64,
    /// Bytes of particle records this rank sent so far.
    pub bytes_sent: u64,
    /// Wall time in the exchange so far, waiting for the other ranks included \[s\].
    pub seconds: f64,
    /// Of which in the communicator's calls (the transfer and the wait for the slowest rank)
    /// \[s\].
    pub comm_seconds: f64,
    /// When to re-cut the boxes by cost (None: never).
    pub rebalance: Option<Rebalance>,
    /// Times the boxes were re-cut.
    pub recuts: u64,
    /// This rank's compute time so far: its wall time between exchanges less the time in the
    /// communicator's calls \[s\].
    pub compute_seconds: f64,
    /// [`Halo::compute_seconds`] at the last cost check \[s\].
    checked_at: f64,
    /// Every rank's load, by rank, once [`crate::Simulation::gather_rank_loads`] gathered it.
    pub loads: Vec<RankLoad>,
    /// Wall clock and communicator clock at the end of the last exchange.
    mark: Option<(std::time::Instant, f64)>,
}

/// When a decomposed run re-cuts its boxes by measured cost ([`Halo::rebalance`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rebalance {
    /// Re-cut when the slowest rank's compute time exceeds the ranks' mean by more than this
    /// fraction (the MPI issue's 10 %: 0.1).
    pub threshold: f64,
    /// Compare the ranks' compute times at the first list rebuild and at every this many (the
    /// time between two checks is what is compared).
    pub every: u64,
}

impl Default for Rebalance {
    fn default() -> Self {
        Rebalance { threshold: 0.1, every: 4 }
    }
}

/// Bins of the cost histogram a re-cut places the cuts in.
const COST_BINS: usize = 4096;

/// One rank's load over a decomposed run (`summary.json`: `halo.by_rank`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct RankLoad {
    /// Particles the rank owns at the end.
    pub owned: usize,
    /// Ghosts it holds at the end.
    pub ghosts: usize,
    /// Its compute time: its wall time between exchanges less the time in the
    /// communicator's calls, summed over the run (so the waits for other ranks are left out) \[s\].
    pub compute_seconds: f64,
    /// Its wall time in the exchange, waiting included \[s\].
    pub exchange_seconds: f64,
    /// Of which in the communicator's calls \[s\].
    pub comm_seconds: f64,
    /// Its process's peak resident size when the loads were gathered \[B\] (None where the
    /// system does not say; ranks as threads of one process share it).
    pub peak_bytes: Option<u64>,
}

/// What `summary.json` reports of a decomposed run (rank 0's share, and every rank's load):
/// `halo`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HaloReport {
    /// Ranks.
    pub ranks: usize,
    /// Particles rank 0 owns now.
    pub owned: usize,
    /// Ghosts rank 0 holds now.
    pub ghosts: usize,
    /// List rebuilds (ghosts re-chosen, particles migrated).
    pub rebuilds: u64,
    /// Particles rank 0 handed to another rank.
    pub migrated: u64,
    /// Bytes of particle records rank 0 sent.
    pub bytes_sent: u64,
    /// Wall time of rank 0 in the exchange, waiting included \[s\].
    pub seconds: f64,
    /// Of which in the communicator's calls: the transfer and the wait for the slowest rank
    /// \[s\].
    pub comm_seconds: f64,
    /// Times the boxes were re-cut by cost.
    pub recuts: u64,
    /// The halo's depth in list supports: 1 + the scene's chained neighbour passes.
    pub depth: usize,
    /// Each rank's load, by rank (empty unless gathered at the end of the run): the spread
    /// of their compute times is the imbalance a re-cut by cost removes.
    pub by_rank: Vec<RankLoad>,
}

impl<V: Vector> Halo<V> {
    /// A decomposition into `domains` with a halo `depth` list supports, `width` metres, deep,
    /// before its first rebuild.
    pub fn new(domains: Domains, depth: usize, width: f64) -> Self {
        let n = domains.ranks;
        Halo {
            domains,
            width,
            depth,
            sent: vec![Vec::new(); n],
            ghosts: vec![Vec::new(); n],
            reference: Vec::new(),
            rebuilds: 0,
            records_sent: 0,
            migrated: 0,
            bytes_sent: 0,
            seconds: 0.0,
            comm_seconds: 0.0,
            rebalance: None,
            recuts: 0,
            compute_seconds: 0.0,
            checked_at: 0.0,
            loads: Vec::new(),
            mark: None,
        }
    }
    /// Ghosts held now.
    pub fn ghost_count(&self) -> usize {
        self.ghosts.iter().map(Vec::len).sum()
    }
    /// The report of this rank with `owned` particles.
    pub fn report(&self, owned: usize) -> HaloReport {
        HaloReport {
            ranks: self.domains.ranks,
            owned,
            ghosts: self.ghost_count(),
            rebuilds: self.rebuilds,
            migrated: self.migrated,
            bytes_sent: self.bytes_sent,
            seconds: self.seconds,
            comm_seconds: self.comm_seconds,
            recuts: self.recuts,
            depth: self.depth,
            by_rank: self.loads.clone(),
        }
    }
    /// This rank's load now, with `owned` particles.
    pub fn load(&self, owned: usize) -> RankLoad {
        RankLoad {
            owned,
            ghosts: self.ghost_count(),
            compute_seconds: self.compute_seconds,
            exchange_seconds: self.seconds,
            comm_seconds: self.comm_seconds,
            peak_bytes: crate::ground::profile::peak_resident_bytes(),
        }
    }
}

/// Makes this world rank `me` of `domains` as it stood at the last list rebuild of a resumed
/// run: every particle's position at that rebuild is `reference` (by id, sorted by id;
/// wrapped), so the particles this rank owned then are those of its box there, and its
/// ghosts those of the other boxes within `width` of it there. Keeps those (owned ones in id
/// order, then the ghosts from each rank in id order, as their owners list them) and sets up
/// the [`Halo`] as that rebuild left it; every particle of the world must be in `reference`.
pub fn resume_halo<V: Vector>(
    world: &mut World,
    domains: Domains,
    (depth, width): (usize, f64),
    me: usize,
    reference: &[(u64, V)],
) {
    let n = domains.ranks;
    let at = |id: u64| reference.binary_search_by_key(&id, |r| r.0).map(|k| reference[k].1).ok();
    let mut q = world.query::<(Entity, &ParticleId)>();
    let mut all: Vec<(u64, Entity)> = q.iter(world).map(|(e, id)| (id.0, e)).collect();
    all.sort_unstable_by_key(|p| p.0);
    let (mut mine, mut from): (Vec<(u64, Entity)>, Vec<Vec<Entity>>) = (Vec::new(), vec![Vec::new(); n]);
    for &(id, e) in &all {
        let Some(x) = at(id) else { continue };
        let r = domains.owner(x);
        if r == me {
            mine.push((id, e));
        } else if domains.within(me, x, width) {
            from[r].push(e);
        }
    }
    let order: Vec<Entity> = mine.iter().map(|p| p.1).collect();
    let mut bytes = vec![Vec::new(); n + 1];
    encode::<V>(world, &order, &mut bytes[n]);
    for (r, es) in from.iter().enumerate() {
        encode::<V>(world, es, &mut bytes[r]);
    }
    for (_, e) in all {
        world.despawn(e);
    }
    let extra = halo_fields(world).len();
    let owned_now = spawn(world, &decode::<V>(&bytes[n], extra), false);
    let ghosts: Vec<Vec<Entity>> =
        (0..n).map(|r| spawn(world, &decode::<V>(&bytes[r], extra), true)).collect();
    // what this rank sent each other one at that rebuild: its own particles within the halo
    // of that rank's box, in id order (the order the receiver lists them in)
    let sent: Vec<Vec<Entity>> = (0..n)
        .map(|r| {
            let near = |&(&(id, _), _): &(&(u64, Entity), &Entity)| {
                r != me && at(id).is_some_and(|x| domains.within(r, x, width))
            };
            mine.iter().zip(&owned_now).filter(near).map(|(_, &e)| e).collect()
        })
        .collect();
    let grid = world.resource::<ParticleCache<V>>().grid.clone();
    let mut q = world.query_filtered::<(Entity, &ParticleId), Without<Ghost>>();
    let reference: Vec<(Entity, V)> = q
        .iter(world)
        .map(|(e, id)| {
            let k =
                reference.binary_search_by_key(&id.0, |r| r.0).expect("an owned particle has a reference");
            (e, grid.wrap(reference[k].1))
        })
        .collect();
    let mut halo = Halo::new(domains, depth, width);
    halo.sent = sent;
    halo.ghosts = ghosts;
    halo.reference = reference;
    world.insert_resource(halo);
}

/// The owned particles (not ghosts) with their wrapped positions, in storage order.
fn owned<V: Vector>(world: &mut World) -> Vec<(Entity, V)> {
    let grid = world.resource::<ParticleCache<V>>().grid.clone();
    let mut q = world.query_filtered::<(Entity, &Position<V>), Without<Ghost>>();
    q.iter(world).map(|(e, x)| (e, grid.wrap(x.0))).collect()
}

/// Whether this rank's owned particles need the neighbour lists rebuilt: the Verlet skin's
/// test ([`crate::skin::VerletSkin::can_reuse`]) on the positions at the last rebuild.
fn needs_rebuild<V: Vector>(world: &mut World) -> bool {
    let mut q = world.query_filtered::<(Entity, &Position<V>), Without<Ghost>>();
    let (halo, cache) = (world.resource::<Halo<V>>(), world.resource::<ParticleCache<V>>());
    let skin = &cache.skin;
    if skin.max_move <= 0.0 || halo.reference.is_empty() {
        return true;
    }
    let r2 = skin.max_move * skin.max_move;
    // storage order of the owned particles is unchanged between rebuilds (nothing owned is
    // spawned or despawned), so the reference lines up with the query
    let mut now = q.iter(world);
    let moved = halo.reference.iter().any(|(e0, x0)| match now.next() {
        Some((e, x)) => *e0 != e || cache.grid.min_image(cache.grid.wrap(x.0) - *x0).length_squared() > r2,
        None => true,
    });
    moved || now.next().is_some()
}

/// System (exclusive, `Neighbours`, before `build_cache`): the halo exchange of a decomposed
/// run. Decides with every rank whether the lists are rebuilt (the skin's test on the owned particles); at a
/// rebuild migrates the particles that left this rank's box, replaces the ghosts by the
/// particles now within [`Halo::width`] of it and makes `build_cache` sort; otherwise
/// overwrites each ghost with its owner's state. Reads and writes every particle component,
/// the [`Halo`] and the cache's skin.
pub fn exchange_halo<V: Vector>(world: &mut World) {
    let start = std::time::Instant::now();
    let in_comm = comm_clock(world);
    {
        // this rank's compute time since the last exchange
        let mut h = world.resource_mut::<Halo<V>>();
        if let Some((at, comm_at)) = h.mark {
            h.compute_seconds += (start - at).as_secs_f64() - (in_comm - comm_at);
        }
    }
    let comm = Timed { comm: world.resource::<Comm>().clone(), seconds: std::cell::Cell::new(0.0) };
    let need = needs_rebuild::<V>(world);
    let rebuild = comm.call(|c| c.any(need));
    if rebuild {
        recut_by_cost::<V>(world, &comm);
    }
    let bytes = if rebuild { rebuild_halo::<V>(world, &comm) } else { refresh_ghosts::<V>(world, &comm) };
    let comm_now = comm_clock(world);
    let mut h = world.resource_mut::<Halo<V>>();
    h.bytes_sent += bytes;
    h.seconds += start.elapsed().as_secs_f64();
    h.comm_seconds += comm.seconds.get();
    h.mark = Some((std::time::Instant::now(), comm_now));
}

/// Seconds this rank has spent in the communicator's calls (0 without a clock on them).
fn comm_clock(world: &World) -> f64 {
    world.get_resource::<crate::ground::comm::CommClock>().map_or(0.0, |c| c.0.seconds())
}

/// At the first rebuild and every [`Rebalance::every`]-th (before it migrates): the ranks compare their
/// compute times since the last check, and when the slowest exceeds the mean by more than
/// [`Rebalance::threshold`], every rank moves the same cuts: the rank's compute time is shared
/// among the particles it computed, its own and its ghosts, in proportion to their work by the
/// last neighbour list ([`row_work`]: a water particle's pairs, a wall particle's with
/// moving neighbours only), each owned particle carries its share, and node by node down the
/// bisection ([`Domains::recut`], one sum over the ranks a node) the weights of the particles
/// in the node's new box are binned along its axis and its cut goes where each side's work,
/// its own cost and its ghosts' within [`Halo::width`] of the cut, is the share its ranks
/// should hold ([`cost_cut`]). The rebuild then hands each particle to its new owner.
fn recut_by_cost<V: Vector>(world: &mut World, comm: &Timed) {
    let (rebalance, rebuilds, busy) = {
        let h = world.resource::<Halo<V>>();
        (h.rebalance, h.rebuilds, h.compute_seconds - h.checked_at)
    };
    let Some(rb) = rebalance else { return };
    // the first check right after the first list window (the count cut's imbalance shows
    // there), then at every `every`-th rebuild
    if rebuilds == 0 || (rebuilds != 1 && rebuilds % rb.every.max(1) != 0) {
        return;
    }
    let mine = owned::<V>(world);
    let (lo, hi) =
        mine.iter().fold((V::splat(f64::INFINITY), V::splat(f64::NEG_INFINITY)), |(lo, hi), (_, x)| {
            (lo.min_elem(*x), hi.max_elem(*x))
        });
    let d = V::DIM;
    let mut row = vec![busy, mine.len() as f64];
    row.extend((0..d).map(|k| lo.get(k)));
    row.extend((0..d).map(|k| hi.get(k)));
    let all = comm.call(|c| c.gather_f64(&row));
    {
        let mut h = world.resource_mut::<Halo<V>>();
        h.checked_at = h.compute_seconds;
    }
    let mean = all.iter().map(|r| r[0]).sum::<f64>() / all.len() as f64;
    let slowest = all.iter().map(|r| r[0]).fold(0.0, f64::max);
    if mean.is_nan() || mean <= 0.0 || slowest <= (1.0 + rb.threshold) * mean {
        return;
    }
    // the particles' extent along each axis over all ranks, a hair past the highest so that
    // it falls in the last bin
    let span: Vec<(f64, f64)> = (0..d)
        .map(|k| {
            let lo = all.iter().map(|r| r[2 + k]).fold(f64::INFINITY, f64::min);
            let hi = all.iter().map(|r| r[2 + d + k]).fold(f64::NEG_INFINITY, f64::max);
            (lo, hi + (hi - lo).max(f64::MIN_POSITIVE) * 1e-9)
        })
        .collect();
    let me = comm.rank();
    let (costs, work) = pair_costs(world, &mine);
    let per_work = if work > 0.0 { all[me][0] / work } else { 0.0 };
    let (domains, reach) = {
        let h = world.resource::<Halo<V>>();
        (h.domains.clone(), h.width)
    };
    let recut = domains.recut::<V>(|blo, bhi, axis, fraction| {
        let (lo, hi) = span[axis];
        let mut bins = vec![0.0; COST_BINS];
        for ((_, x), c) in mine.iter().zip(&costs) {
            if (0..d).all(|k| x.get(k) >= blo.get(k) && x.get(k) < bhi.get(k)) {
                let b = ((x.get(axis) - lo) / (hi - lo) * COST_BINS as f64) as usize;
                bins[b.min(COST_BINS - 1)] += c * per_work;
            }
        }
        let bins = comm.call(|c| c.sum_f64(&bins));
        cost_cut(lo, hi, &bins, fraction, reach)
    });
    if let Some(domains) = recut {
        tracing::debug!(
            "rank {me}: boxes re-cut at {:?} (compute times {:?})",
            domains.cuts,
            all.iter().map(|r| r[0]).collect::<Vec<_>>()
        );
        let mut h = world.resource_mut::<Halo<V>>();
        h.domains = domains;
        h.recuts += 1;
    }
}

/// The work of cache row `k` by the cache's last neighbour list: 1 plus the pairs of its row
/// that the passes compute, those in which it or its neighbour is not a boundary particle (a
/// wall particle deep in its wall weighs 1, one next to the water 1 + its water neighbours, a
/// water or soil particle 1 + all its neighbours).
fn row_work<V: Vector>(cache: &ParticleCache<V>, k: usize) -> f64 {
    let fixed = |k: usize| cache.materials[cache.mat[k] as usize].boundary;
    let (mut n, own_fixed) = (0usize, fixed(k));
    cache.neighbours.for_each(k, |j| {
        if j != k && (!own_fixed || !fixed(j)) {
            n += 1;
        }
    });
    1.0 + n as f64
}

/// Each of `mine`'s particles' work ([`row_work`]; 1 for a particle the last list does not
/// hold, born since), and the work of every row of the cache, ghosts included: what this
/// rank's compute time was spent on. Reads the cache.
fn pair_costs<V: Vector>(world: &World, mine: &[(Entity, V)]) -> (Vec<f64>, f64) {
    let cache = world.resource::<ParticleCache<V>>();
    if cache.neighbours.len() != cache.len() || cache.is_empty() {
        return (vec![1.0; mine.len()], mine.len() as f64);
    }
    let rows: Vec<f64> = (0..cache.len()).map(|k| row_work(cache, k)).collect();
    let costs = mine
        .iter()
        .map(|&(e, _)| {
            let k = cache.lut.get(e.index_u32() as usize).map_or(usize::MAX, |&k| k as usize);
            if cache.entity.get(k) == Some(&e) { rows[k] } else { 1.0 }
        })
        .collect();
    (costs, rows.iter().sum())
}

/// The communicator with a clock on its calls.
struct Timed {
    comm: Comm,
    seconds: std::cell::Cell<f64>,
}

impl Timed {
    fn call<T>(&self, f: impl FnOnce(&Comm) -> T) -> T {
        let t = std::time::Instant::now();
        let out = f(&self.comm);
        self.seconds.set(self.seconds.get() + t.elapsed().as_secs_f64());
        out
    }
    fn rank(&self) -> usize {
        self.comm.rank()
    }
    fn size(&self) -> usize {
        self.comm.size()
    }
    fn exchange(&self, sends: Vec<Vec<u8>>) -> Vec<Vec<u8>> {
        self.call(|c| c.0.exchange(sends))
    }
}

/// The rebuild; the bytes sent.
fn rebuild_halo<V: Vector>(world: &mut World, comm: &Timed) -> u64 {
    let (me, n) = (comm.rank(), comm.size());
    let (domains, width) = {
        let h = world.resource::<Halo<V>>();
        (h.domains.clone(), h.width)
    };
    let extra = halo_fields(world).len();
    // 1. migrants: owned particles now in another rank's box
    let mut leaving: Vec<Vec<Entity>> = vec![Vec::new(); n];
    for (e, x) in owned::<V>(world) {
        let r = domains.owner(x);
        if r != me {
            leaving[r].push(e);
        }
    }
    let mut sends = vec![Vec::new(); n];
    let mut records = 0;
    for (r, es) in leaving.iter().enumerate() {
        encode::<V>(world, es, &mut sends[r]);
        records += es.len() as u64;
    }
    let migrated = records;
    for e in leaving.into_iter().flatten() {
        world.despawn(e);
    }
    let mut bytes: u64 = sends.iter().map(|b| b.len() as u64).sum();
    let arrived = comm.exchange(sends);
    for bytes in &arrived {
        spawn(world, &decode::<V>(bytes, extra), false);
    }
    // 2. the ghosts: every owned particle within the halo of another rank's box
    let old: Vec<Entity> = world.resource::<Halo<V>>().ghosts.iter().flatten().copied().collect();
    for e in old {
        world.despawn(e);
    }
    let now = owned::<V>(world);
    let mut sent: Vec<Vec<Entity>> = vec![Vec::new(); n];
    for &(e, x) in &now {
        for (r, s) in sent.iter_mut().enumerate() {
            if r != me && domains.within(r, x, width) {
                s.push(e);
            }
        }
    }
    let mut sends = vec![Vec::new(); n];
    for (r, es) in sent.iter().enumerate() {
        encode::<V>(world, es, &mut sends[r]);
        records += es.len() as u64;
    }
    bytes += sends.iter().map(|b| b.len() as u64).sum::<u64>();
    let received = comm.exchange(sends);
    let ghosts: Vec<Vec<Entity>> =
        received.iter().map(|b| spawn(world, &decode::<V>(b, extra), true)).collect();
    // 3. the reference of the next decision, and a sort at this evaluation's build (by the
    // positions now, not by a resumed checkpoint's reference: every rank rebuilds)
    let reference = owned::<V>(world);
    let mut cache = world.resource_mut::<ParticleCache<V>>();
    cache.skin.ids.clear();
    cache.skin.pending = None;
    let mut h = world.resource_mut::<Halo<V>>();
    h.sent = sent;
    h.ghosts = ghosts;
    h.reference = reference;
    h.rebuilds += 1;
    h.records_sent += records;
    h.migrated += migrated;
    bytes
}

/// The refresh; the bytes sent.
fn refresh_ghosts<V: Vector>(world: &mut World, comm: &Timed) -> u64 {
    let extra = halo_fields(world).len();
    let sent = std::mem::take(&mut world.resource_mut::<Halo<V>>().sent);
    let mut sends = vec![Vec::new(); comm.size()];
    for (r, es) in sent.iter().enumerate() {
        encode::<V>(world, es, &mut sends[r]);
    }
    let records: u64 = sent.iter().map(|s| s.len() as u64).sum();
    let bytes = sends.iter().map(|b| b.len() as u64).sum();
    let received = comm.exchange(sends);
    let ghosts = std::mem::take(&mut world.resource_mut::<Halo<V>>().ghosts);
    for (from, bytes) in received.iter().enumerate() {
        let recs = decode::<V>(bytes, extra);
        debug_assert_eq!(recs.records.len(), ghosts[from].len(), "a refresh holds one record per ghost");
        apply(world, &ghosts[from], &recs);
    }
    let mut h = world.resource_mut::<Halo<V>>();
    h.sent = sent;
    h.ghosts = ghosts;
    h.records_sent += records;
    bytes
}

/// What a neighbour pass wrote at a cache row, for [`refresh_rows`]: `per_row` values, read
/// from an owner's row and written into a ghost's.
#[derive(Clone, Copy, Debug)]
pub struct RowValues<V: Vector> {
    /// Values per row.
    pub per_row: usize,
    /// Appends the row's `per_row` values.
    pub read: fn(&ParticleCache<V>, usize, &mut Vec<f64>),
    /// Writes the row's values.
    pub write: fn(&mut ParticleCache<V>, usize, &[f64]),
}

/// After a chained neighbour pass of a decomposed run (recorded with
/// `halo_depth::add_refreshed_level`): every rank sends what the pass wrote at the owned
/// particles it gave each rank as ghosts at the last rebuild (in the order sent), and writes
/// what it receives into its ghosts' rows, so that a later pass reads at a ghost its owner's
/// value, computed from the whole neighbourhood, and the halo needs no support for the pass.
/// Only the rows where `rows` holds are sent (the rows the pass writes, told by what the
/// particle is, so that owner and ghost agree). Nothing in one process. Reads and writes the
/// cache's rows through `values`; counts its bytes and time in the [`Halo`]'s.
pub fn refresh_rows<V: Vector>(
    world: &mut World,
    values: RowValues<V>,
    rows: &dyn Fn(&ParticleCache<V>, usize) -> bool,
) {
    let read = |w: &World, at: &[usize], out: &mut Vec<f64>| {
        let cache = w.resource::<ParticleCache<V>>();
        let mut row = Vec::with_capacity(values.per_row);
        for &i in at {
            row.clear();
            (values.read)(cache, i, &mut row);
            debug_assert_eq!(row.len(), values.per_row);
            out.extend_from_slice(&row);
        }
    };
    let mut write = |w: &mut World, at: &[usize], got: &[f64]| {
        let mut cache = w.resource_mut::<ParticleCache<V>>();
        for (&i, vals) in at.iter().zip(got.chunks_exact(values.per_row.max(1))) {
            (values.write)(&mut cache, i, vals);
        }
    };
    refresh_values::<V>(world, values.per_row, rows, &read, &mut write);
}

/// [`refresh_rows`] for values a pass keeps outside the cache (a resource by cache row):
/// `read` appends the `per_row` values of the given rows, `write` writes them.
pub fn refresh_values<V: Vector>(
    world: &mut World,
    per_row: usize,
    rows: &dyn Fn(&ParticleCache<V>, usize) -> bool,
    read: &dyn Fn(&World, &[usize], &mut Vec<f64>),
    write: &mut dyn FnMut(&mut World, &[usize], &[f64]),
) {
    let Some(h) = world.get_resource::<Halo<V>>() else { return };
    let start = std::time::Instant::now();
    let comm = Timed { comm: world.resource::<Comm>().clone(), seconds: std::cell::Cell::new(0.0) };
    let cache = world.resource::<ParticleCache<V>>();
    let rows_of = |es: &[Entity]| -> Vec<usize> {
        es.iter().map(|&e| cache.index_of(e)).filter(|&i| rows(cache, i)).collect()
    };
    let sent_rows: Vec<Vec<usize>> = h.sent.iter().map(|es| rows_of(es)).collect();
    let ghost_rows: Vec<Vec<usize>> = h.ghosts.iter().map(|es| rows_of(es)).collect();
    let sends: Vec<Vec<u8>> = sent_rows
        .iter()
        .map(|at| {
            let mut vals = Vec::with_capacity(at.len() * per_row);
            read(world, at, &mut vals);
            debug_assert_eq!(vals.len(), at.len() * per_row);
            vals.iter().flat_map(|v| v.to_le_bytes()).collect()
        })
        .collect();
    let sent: u64 = sends.iter().map(|b| b.len() as u64).sum();
    let received = comm.exchange(sends);
    for (at, bytes) in ghost_rows.iter().zip(&received) {
        let got: Vec<f64> =
            bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))).collect();
        assert_eq!(got.len(), at.len() * per_row, "a refresh holds each ghost's row");
        write(world, at, &got);
    }
    let mut h = world.resource_mut::<Halo<V>>();
    h.bytes_sent += sent;
    h.seconds += start.elapsed().as_secs_f64();
    h.comm_seconds += comm.seconds.get();
}

/// [`refresh_values`] of one value a row kept in the resource `R`: `get` and `get_mut` give
/// its column by cache row.
pub fn refresh_resource_column<V: Vector, R>(
    world: &mut World,
    rows: &dyn Fn(&ParticleCache<V>, usize) -> bool,
    get: fn(&R) -> &[f64],
    get_mut: fn(&mut R) -> &mut [f64],
) where
    R: Resource + bevy_ecs::component::Component<Mutability = bevy_ecs::component::Mutable>,
{
    let read = |w: &World, at: &[usize], out: &mut Vec<f64>| {
        let column = get(w.resource::<R>());
        out.extend(at.iter().map(|&i| column[i]));
    };
    let mut write = |w: &mut World, at: &[usize], got: &[f64]| {
        let mut r = w.resource_mut::<R>();
        let column = get_mut(&mut r);
        for (&i, &v) in at.iter().zip(got) {
            column[i] = v;
        }
    };
    refresh_values::<V>(world, 1, rows, &read, &mut write);
}

/// System (`Neighbours`, after `build_cache`): marks the cache's ghost rows
/// ([`ParticleCache::ghost`]), which the time step and the wall checks skip. Reads the
/// [`Ghost`] markers; writes the cache's `ghost` column.
pub fn mark_ghost_rows<V: Vector>(mut cache: ResMut<ParticleCache<V>>, ghosts: Query<Entity, With<Ghost>>) {
    let n = cache.len();
    cache.ghost.clear();
    cache.ghost.resize(n, false);
    for e in &ghosts {
        let i = cache.index_of(e);
        cache.ghost[i] = true;
    }
}

/// System (`Integrate/Clock`, after every check): the ranks agree on the run's status: a
/// failure on any rank (the first by rank) stops every rank with its message. Reads and
/// writes [`RunStatus`].
pub fn agree_status(comm: Res<Comm>, mut status: ResMut<RunStatus>) {
    let mine = match &*status {
        RunStatus::Failed(f) => {
            let mut b = vec![failure_code(f.kind)];
            b.extend_from_slice(f.message.as_bytes());
            b
        }
        _ => Vec::new(),
    };
    let all = comm.0.all_gather(&mine);
    if let Some((rank, b)) = all.iter().enumerate().find(|(_, b)| !b.is_empty()) {
        if matches!(*status, RunStatus::Failed(_)) && rank == comm.rank() {
            return;
        }
        let message = format!("rank {rank}: {}", String::from_utf8_lossy(&b[1..]));
        *status = RunStatus::Failed(RunFailure::new(failure_kind(b[0]), message));
    }
}

const KINDS: [FailureKind; 8] = [
    FailureKind::TimeStep,
    FailureKind::TimeStepFloor,
    FailureKind::Particle,
    FailureKind::Density,
    FailureKind::Energy,
    FailureKind::Wall,
    FailureKind::Output,
    FailureKind::Plugin,
];

fn failure_code(k: FailureKind) -> u8 {
    KINDS.iter().position(|&x| x == k).unwrap_or(KINDS.len() - 1) as u8
}

fn failure_kind(code: u8) -> FailureKind {
    KINDS.get(code as usize).copied().unwrap_or(FailureKind::Plugin)
}
