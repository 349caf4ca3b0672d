//! Scene building: [`Scene::build`] turns a [`Scene`] into a [`Simulation`] — the materials
//! registered, the particles spawned and the plugins the scene needs scheduled. What is
//! common lives here (the bodies' particles, the domain, the config, the cache, the clock,
//! the probes, the order of the writes); each built-in model's part of the scene is its
//! setup's (`physics/<model>/setup.rs`), asked through the one list of
//! [`crate::physics::models::builtin_setups`], and each plugin inserts its own resources.

use crate::ground::cache::ParticleCache;
use crate::ground::components::*;
use crate::ground::config::{SimClock, SimConfig, StepStage};
use crate::ground::error::BuildError;
use crate::ground::material_model::MaterialContext;
use crate::ground::materials::MaterialRegistry;
use crate::ground::model_setup::{ModelSetup, SetupState, extent_along};
use crate::ground::plugin::SphPlugin;
use crate::ground::scene_spec::SceneParts;
use crate::physics::core_plugin::CorePlugin;
use crate::physics::models::{BuiltinParts, builtin_setups};
use crate::scene::{Scene, up_axis};
use crate::services::domains::SpawnShare;
use crate::services::probes::{ProbeKind, ProbePhase, ProbeSet};
use crate::simulation::Simulation;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::SingleThreadedExecutor;
use terrasph_core::Vector;

mod domain;

type Setups<'a, V> = Vec<Box<dyn ModelSetup<V> + 'a>>;

/// The vector types a scene is built for: 2D ([`glam::DVec2`]) and 3D ([`glam::DVec3`]).
///
/// Building goes through this trait so that the engine's systems (generic over the vector
/// type) are compiled and optimised once, in this crate, for both dimensions: a crate that
/// calls [`Scene::build`] links the code compiled here instead of compiling the engine again
/// (before, the validation, CLI and test crates each optimised their own copy). Implemented for
/// the two types only.
pub trait SceneDimension: Vector {
    /// [`Scene::build_onto`] for this vector type (call [`Scene::build`] instead).
    #[doc(hidden)]
    fn build_scene(
        scene: Scene<Self>,
        world: &mut World,
        schedule: Schedule,
        share: Option<(usize, usize)>,
    ) -> Result<Simulation<Self>, BuildError>;
}

/// The two impls: each an ordinary (non-generic) function of this crate, which is what makes
/// the engine's systems compiled here.
macro_rules! scene_dimension {
    ($($v:ty),*) => {$(
        impl SceneDimension for $v {
            fn build_scene(
                scene: Scene<Self>,
                world: &mut World,
                schedule: Schedule,
                share: Option<(usize, usize)>,
            ) -> Result<Simulation<Self>, BuildError> {
                scene.build_generic(world, schedule, share)
            }
        }
    )*};
}
scene_dimension!(glam::DVec2, glam::DVec3);

impl<V: SceneDimension> Scene<V> {
    /// Build the world and the schedule. Only the plugins the scene needs are added:
    /// water systems only with a water material, wall systems only with walls.
    pub fn build(self) -> Result<Simulation<V>, BuildError> {
        self.build_in(World::new())
    }

    /// [`Scene::build`] of rank `rank`'s share of a run over `ranks` (the MPI issue: a rank's
    /// memory holds its share of the scene, not all of it): every check runs on the whole
    /// scene, the boxes are cut by count over all its particles where they start, as
    /// [`Simulation::decompose`] would cut them, and only the particles in this rank's box
    /// are spawned. Then call [`Simulation::decompose`] with the communicator of that rank and
    /// size (it refuses another), before the first step: the run is the one that building
    /// the whole scene on every rank gives, bit for bit (`tests/it/decomposition.rs`).
    pub fn build_rank(self, rank: usize, ranks: usize) -> Result<Simulation<V>, BuildError> {
        V::build_scene(self, &mut World::new(), Schedule::default(), Some((rank, ranks.max(1))))
    }

    /// [`Scene::build`] into an existing `world` (e.g. a bevy `App`'s, whose resources it
    /// keeps): the particles are spawned and the resources inserted next to what is there.
    pub fn build_in(self, world: World) -> Result<Simulation<V>, BuildError> {
        let mut world = world;
        self.build_onto(&mut world, Schedule::default())
    }

    /// [`Scene::build_in`] onto a borrowed `world`, with the systems added to `schedule` (e.g.
    /// one with a label of its own, which a bevy `App` keeps with its schedules: `app.rs`); the
    /// returned simulation holds the world, `world` is left empty. Every check of the scene
    /// runs before the world is touched: on any error but [`BuildError::Schedule`] (a cycle
    /// among the systems the plugins add, found after their `build`) `world` is as it was.
    pub(crate) fn build_onto(
        self,
        world: &mut World,
        schedule: Schedule,
    ) -> Result<Simulation<V>, BuildError> {
        V::build_scene(self, world, schedule, None)
    }
}

impl<V: Vector> Scene<V> {
    /// The body of [`Scene::build_onto`], generic over the vector type; compiled in this crate
    /// for the two [`SceneDimension`]s.
    fn build_generic(
        self,
        world: &mut World,
        schedule: Schedule,
        share: Option<(usize, usize)>,
    ) -> Result<Simulation<V>, BuildError> {
        let mut schedule = schedule;
        let scene = self;
        if scene.particles.is_empty() && scene.inflows.is_empty() {
            return Err(BuildError::Empty);
        }
        if scene.particles.len() as u64 >= 1 << 36 {
            return Err(BuildError::TooManyParticles(scene.particles.len()));
        }
        let h = scene.h();
        let context = scene.parts();
        // The stages of the setups (`ground/model_setup.rs`), each in list order.
        let mut setups = builtin_setups(BuiltinParts {
            seepage: &scene.seepage,
            inflows: &scene.inflows,
            outlets: &scene.outlets,
        });
        let mut state = scene.set_up_materials(&context, &setups)?;
        scene.number_bodies(&mut state);
        for s in &mut setups {
            s.check(&context, &mut state)?;
        }
        for s in &mut setups {
            s.place(&context, &mut state)?;
        }
        let (domain_min, domain_max) = scene.domain(&state)?;
        let config = SimConfig {
            dx: scene.dx,
            h,
            kernel: scene.kernel,
            density: scene.density,
            density_diffusion: scene.density_diffusion,
            integrator: scene.integrator,
            gravity: scene.gravity,
            cfl: scene.cfl,
            neighbour_skin: domain::fitting_skin(scene.neighbour_skin, h, &scene.periodic),
            dt_max: scene.dt_max,
            dt_fixed: scene.dt_fixed,
            domain_min,
            domain_max,
            periodic: scene.periodic,
            dt_drag: state.dt_drag,
        };
        let cache = ParticleCache::new(&config)?;
        let particle_count = state.next_id as usize; // bodies and wall particles (not the wall end points)
        // one rank's share: cut by count over every particle where it starts, as a
        // decomposition of the whole scene would cut (the points of the ids come first)
        let share = share.map(|(rank, ranks)| {
            SpawnShare::by_count(&state.points[..particle_count], scene.periodic, rank, ranks)
        });
        scene.spawn_bodies(&setups, &mut state, share.as_ref());
        let stage = StepStage { current: 0, count: scene.integrator.stages() };
        let clock = SimClock { stop_at: Some(scene.end_time), ..SimClock::default() };
        let probe_set = scene.probe_set(&state);
        for p in &scene.probes {
            if let ProbeKind::WallForce(w) = p.kind
                && w >= scene.particle_walls.len() + scene.repulsive_walls.len()
            {
                return Err(BuildError::ProbeWall { probe: p.name.clone(), wall: w });
            }
        }
        for s in &mut setups {
            s.finish(&context, &state)?;
        }
        // Every check has passed: now the world is written.
        let mut plugins: Vec<Box<dyn SphPlugin<V>>> = vec![Box::new(CorePlugin)];
        for s in setups {
            plugins.extend(s.plugins(&state));
        }
        if let Some(share) = share {
            // the writes spawn this rank's particles only; `decompose` takes the boxes
            world.insert_resource(share);
        }
        for write in std::mem::take(&mut state.writes) {
            write(world);
        }
        world.insert_resource(config);
        world.insert_resource(cache);
        world.insert_resource(stage);
        world.insert_resource(clock);
        world.insert_resource(probe_set);
        world.insert_resource(state.registry);
        schedule.set_executor(SingleThreadedExecutor::default());
        for p in &plugins {
            p.build(world, &mut schedule);
        }
        for p in &scene.plugins.0 {
            p.build(world, &mut schedule);
        }
        let rank_plugins = plugins
            .iter()
            .filter(|p| p.supports_ranks())
            .map(|p| p.name())
            .chain(scene.plugins.0.iter().filter(|p| p.supports_ranks()).map(|p| p.name()))
            .collect();
        world.insert_resource(crate::ground::plugin::RankPlugins(rank_plugins));
        crate::services::energy::init_budget::<V>(world);
        schedule.initialize(world).map_err(|e| BuildError::Schedule(format!("{e}")))?;
        Ok(Simulation {
            world: std::mem::take(world),
            schedule,
            plugins: plugins
                .iter()
                .map(|p| p.name())
                .chain(scene.plugins.0.iter().map(|p| p.name()))
                .collect(),
            materials: state.materials.into_iter().map(|m| m.report).collect(),
            end_time: scene.end_time,
            max_steps: scene.max_steps,
            name: scene.name,
            particle_count,
            _v: std::marker::PhantomData,
        })
    }

    /// The scene's materials set up in scene order (`MaterialModel::setup`), so the
    /// `MaterialId`s follow the order they were written in, with the speeds the setups know
    /// their flows reach ([`ModelSetup::flow_speeds`]) and the largest speed a body of the
    /// material starts with.
    fn set_up_materials(
        &self,
        context: &SceneParts<'_, V>,
        setups: &Setups<'_, V>,
    ) -> Result<SetupState<V>, BuildError> {
        let (dx, g, up) = (self.dx, self.gravity.length(), up_axis(self.gravity));
        let mut speeds = vec![None; self.materials.len()];
        for s in setups {
            s.flow_speeds(context, &mut speeds);
        }
        // a body that starts moving: its speed is one its material's flow reaches
        for p in &self.particles {
            let v = p.v.length();
            if v > 0.0 {
                let s = &mut speeds[p.material];
                *s = Some(s.map_or(v, |a: f64| a.max(v)));
            }
        }
        let mut state = SetupState {
            materials: Vec::with_capacity(self.materials.len()),
            registry: MaterialRegistry::default(),
            next_id: 0,
            points: Vec::with_capacity(self.particles.len()),
            swept: Vec::new(),
            extent: Vec::new(),
            wall_of_id: Vec::new(),
            repulsive: Vec::new(),
            dt_drag: None,
            writes: Vec::new(),
        };
        for (m, (name, spec)) in self.materials.iter().enumerate() {
            let pts = || self.particles.iter().filter(|p| p.material == m).map(|p| p.x);
            let length =
                (0..V::DIM).map(|a| extent_along(pts(), V::axis(a)) + dx).fold(f64::INFINITY, f64::min);
            let depth = if g > 0.0 { extent_along(pts(), up) + dx } else { 0.0 };
            let setup = spec.model().setup(&MaterialContext {
                name,
                index: m,
                gravity: g,
                body_density: self.body_density(m),
                length,
                depth,
                flow_speed: speeds[m],
            })?;
            state.registry.add(setup.info.clone());
            state.materials.push(setup);
        }
        Ok(state)
    }

    /// The bodies' particles get the ids 0.. in scene order, and their points.
    fn number_bodies(&self, state: &mut SetupState<V>) {
        state.points.extend(self.particles.iter().map(|p| p.x));
        state.next_id += self.particles.len() as u64;
        state.wall_of_id = vec![u16::MAX; state.next_id as usize];
    }

    /// The bodies' particles (ids 0.., [`Self::number_bodies`]), at the hydrostatic density
    /// below their free surface where their material has an equation of state: one batch of
    /// the particles no setup claims, then each setup's batch ([`ModelSetup::spawn`]), the
    /// first writes; only those of `share` when building one rank's share.
    fn spawn_bodies(&self, setups: &Setups<'_, V>, state: &mut SetupState<V>, share: Option<&SpawnShare>) {
        let (dx, dim) = (self.dx, V::DIM as i32);
        let (g, up) = (self.gravity.length(), up_axis(self.gravity));
        let claim: Vec<Option<usize>> =
            state.materials.iter().map(|m| setups.iter().position(|s| s.claims(m))).collect();
        let mut own: Vec<Vec<ParticleBundle<V>>> = setups.iter().map(|_| Vec::new()).collect();
        let mut bundles = Vec::with_capacity(self.particles.len() / share.map_or(1, |s| s.domains.ranks));
        for (id, p) in self.particles.iter().enumerate() {
            if share.is_some_and(|s| !s.keeps(p.x)) {
                continue;
            }
            let (rho0, eos) = (self.body_density(p.material), state.materials[p.material].eos);
            let rho = match (p.surface, eos) {
                (Some(top), Some(t)) => t.density(rho0 * g * (top - p.x.dot(up)).max(0.0)),
                _ => rho0,
            };
            let mut b = ParticleBundle::new(
                id as u64,
                MaterialId(p.material as u16),
                p.x,
                p.v,
                rho0 * dx.powi(dim),
                rho,
            );
            if let Some(sigma) = p.stress {
                b.pressure = Pressure(sigma.pressure());
                b.stress = Stress(sigma.deviator());
            }
            match claim[p.material] {
                Some(k) => own[k].push(b),
                None => bundles.push(b),
            }
        }
        let mut writes: Vec<crate::ground::model_setup::WorldWrite> = vec![Box::new(move |w: &mut World| {
            w.spawn_batch(bundles);
        })];
        for (s, b) in setups.iter().zip(own) {
            writes.extend(s.spawn(b));
        }
        // before the setups' own writes, as the bodies are the first particles
        state.writes.splice(0..0, writes);
    }

    /// The probes with what they read: the walls by particle id, the repulsive segments, the
    /// phase of each material and, under each crater line, the soil's initial surface.
    fn probe_set(&self, state: &SetupState<V>) -> ProbeSet<V> {
        let (dx, dim) = (self.dx, V::DIM as i32);
        let phase: Vec<ProbePhase> = state
            .registry
            .entries()
            .iter()
            .map(|m| match (m.boundary, m.phase.as_str()) {
                (false, "water") => ProbePhase::Water,
                (false, "soil") => ProbePhase::Soil,
                _ => ProbePhase::Other,
            })
            .collect();
        // initial (position, mass) of every soil particle: the crater probes' reference
        let soil_points: Vec<(V, f64)> = self
            .particles
            .iter()
            .filter(|p| phase[p.material] == ProbePhase::Soil)
            .map(|p| (p.x, self.body_density(p.material) * dx.powi(dim)))
            .collect();
        ProbeSet {
            probes: self.probes.clone(),
            wall_of_id: state.wall_of_id.clone(),
            repulsive: state.repulsive.clone(),
            kernel: self.kernel,
            h: self.h(),
            dx,
            phase,
            gravity: self.gravity,
            initial_soil: self
                .probes
                .iter()
                .map(|p| match p.kind {
                    ProbeKind::Crater { x, z, .. } => {
                        Some(crate::services::crater::InitialSoil::new(soil_points.iter().copied(), x, z, dx))
                    }
                    _ => None,
                })
                .collect(),
        }
    }
}
