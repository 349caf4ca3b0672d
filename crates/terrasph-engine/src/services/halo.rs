//! Domain decomposition: each rank owns the particles of one slab of the domain and keeps
//! copies ([`Ghost`]s) of the other ranks' particles within a halo of its slab, refreshed
//! from their owners before every evaluation (the MPI issue; ARCHITECTURE.md, "Decomposed
//! runs").
//!
//! **Same answers as one process.** The cache sorts by (cell, particle id) on a grid with the
//! same origin on every rank, and each owned particle's neighbour list holds the same
//! particles in the same order as in one process, so its sums are the same bit for bit. A
//! ghost's own sums are complete only if its neighbours are all present: with a halo
//! [`HALO_STAGES`] list supports deep, the values of every ghost an owned particle reads are
//! exact through that many chained neighbour passes per evaluation (the walls' extrapolation,
//! the Newtonian strain rate, the density summation, the pair pass), and one exchange of the
//! whole particle state per evaluation suffices. The ghosts and the particles that cross a
//! slab boundary are exchanged only when the neighbour lists are rebuilt, which all ranks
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
use crate::services::halo_record::{apply, decode, encode, halo_fields, spawn};
use bevy_ecs::prelude::*;
use terrasph_core::Vector;

/// Depth of the halo in list supports (1 + s)·2h: the chained neighbour passes of one
/// evaluation whose results a later pass reads at a neighbour (module doc).
pub const HALO_STAGES: f64 = 4.0;

/// Slabs along one axis: rank r owns the positions with `cuts[r − 1] ≤ x < cuts[r]` (the
/// first and last slabs open-ended, or up to the domain's ends on a periodic axis).
#[derive(Clone, Debug, PartialEq)]
pub struct Slabs {
    /// The axis cut across.
    pub axis: usize,
    /// The ranks − 1 cuts, increasing \[m\].
    pub cuts: Vec<f64>,
    /// The domain's (min, max) along the axis when it is periodic.
    pub periodic: Option<(f64, f64)>,
}

impl Slabs {
    /// Cuts at the `ranks`-quantiles of `coords` (each slab about as many particles).
    pub fn by_count(axis: usize, mut coords: Vec<f64>, ranks: usize, periodic: Option<(f64, f64)>) -> Slabs {
        coords.sort_unstable_by(f64::total_cmp);
        let n = coords.len();
        let cuts = (1..ranks).map(|r| coords.get(r * n / ranks).copied().unwrap_or(f64::INFINITY)).collect();
        Slabs { axis, cuts, periodic }
    }
    /// Number of ranks.
    pub fn ranks(&self) -> usize {
        self.cuts.len() + 1
    }
    /// The rank owning coordinate `x` (wrapped on a periodic axis).
    pub fn owner(&self, x: f64) -> usize {
        self.cuts.partition_point(|&c| c <= x)
    }
    /// Slab `r`'s (lower, upper) bounds.
    pub fn bounds(&self, r: usize) -> (f64, f64) {
        let (lo, hi) = self.periodic.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
        let a = if r == 0 { lo } else { self.cuts[r - 1] };
        let b = if r + 1 == self.ranks() { hi } else { self.cuts[r] };
        (a, b)
    }
    /// Whether coordinate `x` is within `w` of slab `r` (through the periodic images).
    pub fn within(&self, r: usize, x: f64, w: f64) -> bool {
        let (a, b) = self.bounds(r);
        let near = |x: f64| x >= a - w && x <= b + w;
        match self.periodic {
            Some((lo, hi)) => near(x) || near(x - (hi - lo)) || near(x + (hi - lo)),
            None => near(x),
        }
    }
}

/// Whether this rank owns the point `x` (its slab holds it): every point in one process.
/// For what every rank decides alike and only the owner does, such as where a nozzle's new
/// particle is born.
pub fn owns_point<V: Vector>(world: &World, x: V) -> bool {
    match (world.get_resource::<Halo<V>>(), world.get_resource::<Comm>()) {
        (Some(h), Some(c)) => {
            let x = world.resource::<ParticleCache<V>>().grid.wrap(x);
            h.slabs.owner(x.get(h.slabs.axis)) == c.rank()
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
    pub slabs: Slabs,
    /// Halo depth \[m\]: [`HALO_STAGES`] list supports.
    pub width: f64,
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
    /// Particles this rank handed to another so far (they left its slab).
    pub migrated: u64,
    /// Bytes of particle records this rank sent so far.
    pub bytes_sent: u64,
    /// Wall time in the exchange so far, waiting for the other ranks included \[s\].
    pub seconds: f64,
    /// Of which in the communicator's calls (the transfer and the wait for the slowest rank)
    /// \[s\].
    pub comm_seconds: f64,
    /// When to re-cut the slabs by cost (None: never).
    pub rebalance: Option<Rebalance>,
    /// Times the slabs were re-cut.
    pub recuts: u64,
    /// This rank's compute time since the last cost check: wall time less the time in the
    /// communicator's calls \[s\].
    busy: f64,
    /// Wall clock and communicator clock at the end of the last exchange.
    mark: Option<(std::time::Instant, f64)>,
}

/// When a decomposed run re-cuts its slabs by measured cost ([`Halo::rebalance`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rebalance {
    /// Re-cut when the slowest rank's compute time exceeds the ranks' mean by more than this
    /// fraction (the MPI issue's 10 %: 0.1).
    pub threshold: f64,
    /// Compare the ranks' compute times at every this many list rebuilds (the time between
    /// two checks is what is compared).
    pub every: u64,
}

impl Default for Rebalance {
    fn default() -> Self {
        Rebalance { threshold: 0.1, every: 4 }
    }
}

/// Bins of the cost histogram a re-cut places the cuts in.
const COST_BINS: usize = 4096;

impl Slabs {
    /// Cuts at the `ranks`-quantiles of the cost `weights` binned evenly over `[lo, hi)` on
    /// `axis` (each slab about as much cost), linearly within a bin; `None` when there is no
    /// cost or the cuts would not increase.
    pub fn by_cost(
        axis: usize,
        lo: f64,
        hi: f64,
        weights: &[f64],
        ranks: usize,
        periodic: Option<(f64, f64)>,
    ) -> Option<Slabs> {
        let total: f64 = weights.iter().sum();
        if total <= 0.0 || hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) || weights.is_empty() {
            return None;
        }
        let width = (hi - lo) / weights.len() as f64;
        let (mut cuts, mut below, mut bin) = (Vec::with_capacity(ranks - 1), 0.0, 0);
        for r in 1..ranks {
            let target = total * r as f64 / ranks as f64;
            while bin < weights.len() && below + weights[bin] < target {
                below += weights[bin];
                bin += 1;
            }
            let inside = weights.get(bin).copied().unwrap_or(0.0);
            let f = if inside > 0.0 { ((target - below) / inside).clamp(0.0, 1.0) } else { 0.0 };
            cuts.push(lo + (bin as f64 + f) * width);
        }
        cuts.windows(2).all(|w| w[0] < w[1]).then_some(Slabs { axis, cuts, periodic })
    }
}

/// What `summary.json` reports of a decomposed run (rank 0's share): `halo`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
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
    /// Times the slabs were re-cut by cost.
    pub recuts: u64,
}

impl<V: Vector> Halo<V> {
    /// A decomposition into `slabs` with a halo `width` deep, before its first rebuild.
    pub fn new(slabs: Slabs, width: f64) -> Self {
        let n = slabs.ranks();
        Halo {
            slabs,
            width,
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
            busy: 0.0,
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
            ranks: self.slabs.ranks(),
            owned,
            ghosts: self.ghost_count(),
            rebuilds: self.rebuilds,
            migrated: self.migrated,
            bytes_sent: self.bytes_sent,
            seconds: self.seconds,
            comm_seconds: self.comm_seconds,
            recuts: self.recuts,
        }
    }
}

/// Makes this world rank `me` of `slabs` as it stood at the last list rebuild of a resumed
/// run: every particle's position at that rebuild is `reference` (by id, sorted by id;
/// wrapped), so the particles this rank owned then are those of its slab there, and its
/// ghosts those of the other slabs within `width` of it there. Keeps those (owned ones in id
/// order, then the ghosts from each rank in id order, as their owners list them) and sets up
/// the [`Halo`] as that rebuild left it; every particle of the world must be in `reference`.
pub fn resume_halo<V: Vector>(
    world: &mut World,
    slabs: Slabs,
    width: f64,
    me: usize,
    reference: &[(u64, V)],
) {
    let n = slabs.ranks();
    let at =
        |id: u64| reference.binary_search_by_key(&id, |r| r.0).map(|k| reference[k].1.get(slabs.axis)).ok();
    let mut q = world.query::<(Entity, &ParticleId)>();
    let mut all: Vec<(u64, Entity)> = q.iter(world).map(|(e, id)| (id.0, e)).collect();
    all.sort_unstable_by_key(|p| p.0);
    let (mut mine, mut from): (Vec<(u64, Entity)>, Vec<Vec<Entity>>) = (Vec::new(), vec![Vec::new(); n]);
    for &(id, e) in &all {
        let Some(x) = at(id) else { continue };
        let r = slabs.owner(x);
        if r == me {
            mine.push((id, e));
        } else if slabs.within(me, x, width) {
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
    // of that rank's slab, in id order (the order the receiver lists them in)
    let sent: Vec<Vec<Entity>> = (0..n)
        .map(|r| {
            let near = |&(&(id, _), _): &(&(u64, Entity), &Entity)| {
                r != me && at(id).is_some_and(|x| slabs.within(r, x, width))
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
    let mut halo = Halo::new(slabs, width);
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
/// rebuild migrates the particles that left this rank's slab, replaces the ghosts by the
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
            h.busy += (start - at).as_secs_f64() - (in_comm - comm_at);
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

/// At every [`Rebalance::every`]-th rebuild (before it migrates): the ranks compare their
/// compute times since the last check, and when the slowest exceeds the mean by more than
/// [`Rebalance::threshold`], every rank cuts the same new slabs: each particle weighs its
/// rank's compute time per owned particle, the weights are binned along the cut axis and
/// summed over the ranks, and the cuts go to the quantiles of that cost ([`Slabs::by_cost`]).
/// The rebuild then hands each particle to its new owner.
fn recut_by_cost<V: Vector>(world: &mut World, comm: &Timed) {
    let (rebalance, rebuilds, busy, axis) = {
        let h = world.resource::<Halo<V>>();
        (h.rebalance, h.rebuilds, h.busy, h.slabs.axis)
    };
    let Some(rb) = rebalance else { return };
    if rebuilds == 0 || rebuilds % rb.every.max(1) != 0 {
        return;
    }
    let mine = owned::<V>(world);
    let (lo, hi) = mine.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, x)| {
        (lo.min(x.get(axis)), hi.max(x.get(axis)))
    });
    let all = comm.call(|c| c.gather_f64(&[busy, mine.len() as f64, lo, hi]));
    world.resource_mut::<Halo<V>>().busy = 0.0;
    let mean = all.iter().map(|r| r[0]).sum::<f64>() / all.len() as f64;
    let slowest = all.iter().map(|r| r[0]).fold(0.0, f64::max);
    if mean.is_nan() || mean <= 0.0 || slowest <= (1.0 + rb.threshold) * mean {
        return;
    }
    let lo = all.iter().map(|r| r[2]).fold(f64::INFINITY, f64::min);
    let hi = all.iter().map(|r| r[3]).fold(f64::NEG_INFINITY, f64::max);
    let me = comm.rank();
    let weight = all[me][0] / all[me][1].max(1.0);
    let span = (hi - lo).max(f64::MIN_POSITIVE);
    let mut bins = vec![0.0; COST_BINS];
    for (_, x) in &mine {
        let b = (((x.get(axis) - lo) / span * COST_BINS as f64) as usize).min(COST_BINS - 1);
        bins[b] += weight;
    }
    let bins = comm.call(|c| c.sum_f64(&bins));
    // a hair past the highest particle, so that it falls in the last slab's range
    let hi = hi + span * 1e-9;
    let periodic = world.resource::<Halo<V>>().slabs.periodic;
    if let Some(slabs) = Slabs::by_cost(axis, lo, hi, &bins, comm.size(), periodic) {
        let mut h = world.resource_mut::<Halo<V>>();
        tracing::debug!(
            "rank {me}: slabs re-cut at {:?} (compute times {:?})",
            slabs.cuts,
            all.iter().map(|r| r[0]).collect::<Vec<_>>()
        );
        h.slabs = slabs;
        h.recuts += 1;
    }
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
    let (slabs, width) = {
        let h = world.resource::<Halo<V>>();
        (h.slabs.clone(), h.width)
    };
    let axis = slabs.axis;
    let extra = halo_fields(world).len();
    // 1. migrants: owned particles now in another rank's slab
    let mut leaving: Vec<Vec<Entity>> = vec![Vec::new(); n];
    for (e, x) in owned::<V>(world) {
        let r = slabs.owner(x.get(axis));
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
    // 2. the ghosts: every owned particle within the halo of another rank's slab
    let old: Vec<Entity> = world.resource::<Halo<V>>().ghosts.iter().flatten().copied().collect();
    for e in old {
        world.despawn(e);
    }
    let now = owned::<V>(world);
    let mut sent: Vec<Vec<Entity>> = vec![Vec::new(); n];
    for &(e, x) in &now {
        for (r, s) in sent.iter_mut().enumerate() {
            if r != me && slabs.within(r, x.get(axis), width) {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slabs_split_by_count_own_each_coordinate_once_and_reach_through_periodic_ends() {
        let coords: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
        let s = Slabs::by_count(0, coords.clone(), 4, None);
        assert_eq!(s.cuts, vec![0.25, 0.5, 0.75]);
        let mut count = [0; 4];
        for &x in &coords {
            count[s.owner(x)] += 1;
        }
        assert_eq!(count, [25; 4]);
        assert_eq!(s.owner(0.25), 1, "a cut belongs to the upper slab");
        assert!(s.within(1, 0.2, 0.05) && !s.within(1, 0.19, 0.05));
        assert!(!s.within(3, 0.0, 0.1), "no reach around a closed axis");
        let p = Slabs::by_count(0, coords, 2, Some((0.0, 1.0)));
        assert!(p.within(1, 0.02, 0.05), "slab [0.5, 1) reaches 0.02 across the periodic end");
        assert!(!p.within(1, 0.06, 0.05));
    }
}
