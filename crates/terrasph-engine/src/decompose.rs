//! [`Simulation::decompose`]: turn a built simulation into one rank of a decomposed run
//! (`services::halo`), and [`Simulation::gather_particles`], the particles of every rank.

use crate::ground::cache::ParticleCache;
use crate::ground::comm::Comm;
use crate::ground::components::*;
use crate::ground::config::SimConfig;
use crate::ground::sets::{IntegrateSet, SphSet};
use crate::services::domains::{Domains, SpawnShare};
use crate::services::halo::{self, Halo};
use crate::simulation::{ParticleState, Simulation};
use bevy_ecs::prelude::*;
use terrasph_core::Vector;

/// The plugins a decomposed run supports so far.
pub const DECOMPOSED_PLUGINS: [&str; 8] =
    ["core", "water", "walls", "soil", "seepage", "hold", "inflow", "interface"];

/// Why a simulation cannot be decomposed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DecomposeError {
    /// A plugin whose state is not yet exchanged between ranks.
    #[error(
        "the scene needs the `{0}` plugin, which a run over several ranks does not support yet (supported: core, water, walls, soil, seepage, hold, inflow, interface, and a plugin whose `SphPlugin::supports_ranks` says so)"
    )]
    Plugin(&'static str),
    /// A per-particle plugin value kept in checkpoints but not carried to other ranks.
    #[error(
        "the plugin value `{0}` is kept in checkpoints but not carried to the other ranks: its plugin should register it with `halo_record::add_halo_field` too"
    )]
    NotCarried(&'static str),
    /// Built as one rank's share ([`crate::Scene::build_rank`]) of another rank or size.
    #[error(
        "the simulation was built as rank {built_rank}'s share of {built_ranks}, but is decomposed as rank {rank} of {ranks}: build it with Scene::build_rank({rank}, {ranks})"
    )]
    Share {
        /// The rank it was built for.
        built_rank: usize,
        /// Of how many.
        built_ranks: usize,
        /// The communicator's rank.
        rank: usize,
        /// Its size.
        ranks: usize,
    },
    /// Already decomposed, or stepped, or given an output folder.
    #[error("decompose a simulation right after it is built, before it steps or writes ({0})")]
    TooLate(&'static str),
}

impl<V: Vector> Simulation<V> {
    /// Make this simulation rank `comm.rank()` of `comm.size()`: every rank builds the same
    /// scene, then calls this with its communicator. The domain is cut into boxes by recursive
    /// bisection, each cut across the longest side of its particles' box with about as many
    /// particles each side as ranks ([`Domains::by_count`]): two ranks get two slabs, four in
    /// 2D blocks (the dam break's tank: across x, then one half across y). This rank keeps the particles of its box, and from the first step holds
    /// ghosts of the others' within one list support of it and one more for each chained
    /// neighbour pass the ghosts compute themselves ([`crate::ground::halo_depth`]; the passes
    /// whose results are sent to the ghosts after the pass need none). Each owned particle's state is then meant to evolve
    /// bit for bit as in one process (so it does in the scenes of `tests/it/decomposition.rs`);
    /// the energy budget's sums, added rank by rank, differ in the last digits. Call before
    /// the first step (or right after [`Simulation::restore`]: [`Simulation::decompose_into`])
    /// and before attaching output (rank 0 `attach_output`, the others
    /// [`Simulation::attach_rank_output`]: each rank writes its piece of a VTU frame, rank 0 the rest); the error
    /// says what is not supported yet.
    pub fn decompose(&mut self, comm: Comm) -> Result<(), DecomposeError> {
        self.decompose_into(comm, None)
    }

    /// [`Simulation::decompose`] into the given boxes (the cuts a decomposed checkpoint's
    /// manifest names, for a resume on as many ranks), or by particle count when `None` or
    /// when they are for another number of ranks or dimension. Right after [`Simulation::restore`] the
    /// cut is made where the particles stood at the last neighbour-list rebuild (the
    /// checkpoint's reference), which is where the interrupted run cut them: the resumed
    /// run goes on bit for bit on any number of ranks.
    pub fn decompose_into(&mut self, comm: Comm, domains: Option<Domains>) -> Result<(), DecomposeError> {
        let says_so = self.world.get_resource::<crate::ground::plugin::RankPlugins>();
        for p in &self.plugins {
            if !DECOMPOSED_PLUGINS.contains(p) && !says_so.is_some_and(|r| r.0.contains(p)) {
                return Err(DecomposeError::Plugin(p));
            }
        }
        if self.world.contains_resource::<Comm>() {
            return Err(DecomposeError::TooLate("it is decomposed already"));
        }
        let restored = self.world.get_resource::<crate::checkpoint::Restored>().map(|r| r.step);
        if self.clock().step > 0 && restored != Some(self.clock().step) {
            return Err(DecomposeError::TooLate("it has stepped"));
        }
        if self.world.resource::<crate::services::output::OutputState>().dir.is_some() {
            return Err(DecomposeError::TooLate("it has an output folder"));
        }
        // every value a plugin keeps across steps must travel with ghosts and migrants
        let carried: Vec<&'static str> = self
            .world
            .get_resource::<crate::services::halo_record::HaloFields>()
            .map(|h| h.0.iter().map(|f| f.name).collect())
            .unwrap_or_default();
        if let Some(kept) = self.world.get_resource::<crate::services::checkpoint_fields::CheckpointFields>()
            && let Some(f) = kept.0.iter().find(|f| !carried.contains(&f.name))
        {
            return Err(DecomposeError::NotCarried(f.name));
        }
        // built as one rank's share: its boxes, which its particles were chosen by
        let share = self.world.get_resource::<SpawnShare>().cloned();
        if let Some(s) = &share
            && (s.rank != comm.rank() || s.domains.ranks != comm.size())
        {
            return Err(DecomposeError::Share {
                built_rank: s.rank,
                built_ranks: s.domains.ranks,
                rank: comm.rank(),
                ranks: comm.size(),
            });
        }
        let (grid, reference) = {
            let cache = self.world.resource::<ParticleCache<V>>();
            (cache.grid.clone(), cache.skin.pending.clone())
        };
        // where to cut: at the positions of the last list rebuild when a checkpoint's
        // reference is pending (the resumed run's first build sorts by it), else now
        let mut q = self.world.query::<(Entity, &ParticleId, &Position<V>)>();
        let wrapped: Vec<(Entity, V)> = q
            .iter(&self.world)
            .map(|(e, id, x)| {
                let at = reference
                    .as_ref()
                    .and_then(|r| r.binary_search_by_key(&id.0, |p| p.0).ok().map(|k| r[k].1))
                    .unwrap_or(x.0);
                (e, grid.wrap(at))
            })
            .collect();
        // the bisection of every particle (walls included)
        let config = self.world.resource::<SimConfig<V>>();
        let depth =
            self.world.get_resource::<crate::ground::halo_depth::HaloLevels>().map_or(1, |l| l.depth());
        let width = depth as f64 * (1.0 + config.neighbour_skin) * 2.0 * config.h;
        let periodic: Vec<Option<(f64, f64)>> =
            (0..V::DIM).map(|a| config.periodic[a].map(|p| (p.min, p.max))).collect();
        let fits = |d: &Domains| {
            d.ranks == comm.size()
                && d.cuts.len() + 1 == d.ranks
                && d.cuts.iter().all(|c| c.axis < V::DIM)
                && d.periodic == periodic
        };
        let domains = match (&share, domains.filter(fits)) {
            (Some(s), _) => s.domains.clone(),
            (None, Some(d)) => d,
            (None, None) => Domains::by_count(wrapped.iter().map(|p| p.1).collect(), comm.size(), periodic),
        };
        match reference.filter(|r| r.len() == wrapped.len()) {
            // resumed: owned particles and ghosts as the interrupted run's last rebuild left them
            Some(r) => halo::resume_halo::<V>(&mut self.world, domains, (depth, width), comm.rank(), &r),
            None => {
                // a share holds its own particles only, in the build's order already
                if share.is_none() {
                    let mine: Vec<Entity> = wrapped
                        .iter()
                        .filter(|(_, x)| domains.owner(*x) == comm.rank())
                        .map(|p| p.0)
                        .collect();
                    crate::services::halo_record::keep_in_id_order::<V>(&mut self.world, &mine);
                }
                self.world.insert_resource(Halo::<V>::new(domains, depth, width));
            }
        }
        if share.is_some() {
            self.world.remove_resource::<SpawnShare>();
            // the initial budget of the whole scene, from every rank's share
            let terms = crate::services::energy::initial_terms::<V>(&mut self.world);
            let by_rank: Vec<[f64; 6]> =
                comm.gather_f64(&terms).iter().map(|t| std::array::from_fn(|k| t[k])).collect();
            crate::services::energy::set_initial_budget::<V>(&mut self.world, &by_rank);
        }
        // the communicator clocked, so a rank's compute time can be told from its waits
        let clocked = std::sync::Arc::new(crate::ground::comm::Clocked::new(comm.0.clone()));
        self.world.insert_resource(Comm(clocked.clone()));
        self.world.insert_resource(crate::ground::comm::CommClock(clocked));
        self.schedule.add_systems(
            (
                // after the walls moved to this evaluation's time: the skin's test sees them
                // where the list build does
                halo::exchange_halo::<V>
                    .after(crate::physics::walls::motion::move_walls::<V>)
                    .before(crate::ground::cache::build_cache::<V>),
                halo::mark_ghost_rows::<V>.after(crate::ground::cache::build_cache::<V>),
            )
                .in_set(SphSet::Neighbours),
        );
        // after the checks, and after the output (a frame rank 0 failed to write stops all)
        self.schedule.add_systems((
            halo::agree_status.in_set(IntegrateSet::Clock).after(crate::services::watchdog::energy_watchdog),
            halo::agree_status
                .in_set(SphSet::Output)
                .after(crate::services::energy_series::write_energy::<V>),
        ));
        Ok(())
    }

    /// Whether `flag` holds on any rank (collective in a decomposed run; `flag` itself in one
    /// process): for decisions every rank must take together, such as stopping on Ctrl-C.
    pub fn any_rank(&self, flag: bool) -> bool {
        match self.world.get_resource::<Comm>() {
            Some(c) => c.any(flag),
            None => flag,
        }
    }

    /// Particles this rank owns (ghosts not counted): every particle in one process.
    pub fn owned_count(&self) -> usize {
        let mut q = self.world.try_query_filtered::<(), (With<ParticleId>, Without<Ghost>)>();
        q.as_mut().map_or(0, |q| q.iter(&self.world).count())
    }

    /// Re-cut the boxes by measured cost (`None`: never): at the first list rebuild and every `every`-th
    /// the ranks compare their compute times since the last check, and when the slowest
    /// exceeds the mean by more than `threshold` the cuts move so that each box holds about
    /// as much cost (services::halo). The answers do not change: they are one process's on
    /// any cut. No effect in one process.
    pub fn set_rebalance(&mut self, rebalance: Option<crate::services::halo::Rebalance>) {
        if let Some(mut h) = self.world.get_resource_mut::<Halo<V>>() {
            h.rebalance = rebalance;
        }
    }

    /// The sub-domains of a decomposed run (None in one process).
    pub fn domains(&self) -> Option<Domains> {
        self.world.get_resource::<Halo<V>>().map(|h| h.domains.clone())
    }

    /// Whether this simulation is one rank of a decomposed run, and which of how many.
    pub fn rank(&self) -> Option<(usize, usize)> {
        self.world.get_resource::<Comm>().map(|c| (c.rank(), c.size()))
    }

    /// Gathers every rank's load (its particles, ghosts, compute and exchange times so far
    /// and its process's peak resident size) for the summary's `halo.by_rank`: a collective call in a decomposed run, which
    /// every rank makes once its stepping ended; nothing in one process.
    pub fn gather_rank_loads(&mut self) {
        let owned = self.owned_count();
        let (Some(comm), Some(h)) = (self.world.get_resource::<Comm>(), self.world.get_resource::<Halo<V>>())
        else {
            return;
        };
        let l = h.load(owned);
        let peak = crate::ground::profile::peak_resident_bytes().map_or(f64::NAN, |b| b as f64);
        let row =
            [l.owned as f64, l.ghosts as f64, l.compute_seconds, l.exchange_seconds, l.comm_seconds, peak];
        let loads = comm
            .gather_f64(&row)
            .iter()
            .map(|r| halo::RankLoad {
                owned: r[0] as usize,
                ghosts: r[1] as usize,
                compute_seconds: r[2],
                exchange_seconds: r[3],
                comm_seconds: r[4],
                peak_bytes: (!r[5].is_nan()).then_some(r[5] as u64),
            })
            .collect();
        self.world.resource_mut::<Halo<V>>().loads = loads;
    }

    /// Every rank's particles (no ghosts), sorted by id, on every rank: a collective call in a
    /// decomposed run, [`Simulation::particles`] in one process.
    pub fn gather_particles(&mut self) -> Vec<ParticleState<V>> {
        let mine = self.particles();
        let Some(comm) = self.world.get_resource::<Comm>().cloned() else { return mine };
        let d = V::DIM;
        let mut words: Vec<f64> = Vec::with_capacity(mine.len() * (4 + 3 * d));
        for p in &mine {
            words.push(f64::from_bits(p.id));
            words.push(p.material.0 as f64);
            for v in [p.x, p.v, p.x0] {
                words.extend((0..d).map(|a| v.get(a)));
            }
            words.push(p.rho);
            words.push(p.p);
        }
        let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
        let mut all: Vec<ParticleState<V>> = Vec::new();
        for b in comm.0.all_gather(&bytes) {
            let w: Vec<f64> =
                b.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))).collect();
            for r in w.chunks_exact(4 + 3 * d) {
                let vec_at = |k: usize| {
                    let mut v = V::ZERO;
                    for a in 0..d {
                        v.set(a, r[k + a]);
                    }
                    v
                };
                all.push(ParticleState {
                    id: r[0].to_bits(),
                    material: MaterialId(r[1] as u16),
                    x: vec_at(2),
                    v: vec_at(2 + d),
                    x0: vec_at(2 + 2 * d),
                    rho: r[2 + 3 * d],
                    p: r[3 + 3 * d],
                });
            }
        }
        all.sort_by_key(|p| p.id);
        all
    }
}
