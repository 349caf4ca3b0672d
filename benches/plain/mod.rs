//! The same whole step as the ECS schedule, on plain vectors (the first design asked for it:
//! "keep one benchmark that runs the same whole step on plain vectors, so the ECS overhead
//! stays a measured number"; the figures are in `benches/README.md`).
//!
//! State lives in `Vec`s indexed by particle id. Each step does what the schedule of a
//! water + particle-wall scene does, stage by stage and with the same rayon loops:
//! `build_cache` → `water_state` → `extrapolate_wall_state` → `pair_forces` → `write_back`
//! → `choose_time_step` → `leapfrog` → `advance_clock` → `watchdog` → `track_energy` →
//! `watchdog_checks`, calling the same plain passes of the engine on a [`ParticleCache`]
//! filled here from the vectors. Like for like: it keeps the same energy budget (kinetic,
//! Tait internal and potential energy, summed in parallel over fixed chunks) and makes the
//! same further watchdog checks (Δt floor, density range, particles through the walls every
//! `WALL_CHECK_EVERY` steps, energy created), in parallel as the engine does. What it leaves
//! out is what only the ECS needs: the copy of the components into table-order scratch
//! arrays, the entity arrays, change ticks, the schedule and its stage timers, and the
//! `Stress` component (no stage of this scene makes a non-zero stress: μ = 0, no soil; the
//! wall extrapolation writes the cache's wall stresses, all zero here, which stay in the
//! cache as they stay in the ECS components).
//!
//! The initial state, the constants and the cache's grid are taken from a built
//! [`Simulation`], so both start from the same numbers; only the stepping differs.

use glam::DVec2;
use rayon::prelude::*;
use std::time::{Duration, Instant};
use terrasph::core::energy::tait_internal_energy;
use terrasph::core::{SymTensor, Vector};
use terrasph::engine::cache::Rates;
use terrasph::engine::energy::EnergyBudget;
use terrasph::engine::ground::boundary_rows::BoundaryFluidRows;
use terrasph::engine::integrate::step_bound;
use terrasph::engine::pair_forces::{PluginTerms, pair_forces_pass};
use terrasph::engine::walls::WallParticleModel;
use terrasph::engine::walls::particles::extrapolate_pass;
use terrasph::engine::water::WaterMaterials;
use terrasph::engine::water::state::{WaterPairTerms, water_state_pass};
use terrasph::engine::{Density, Position, Velocity};
use terrasph::engine::{
    DensityMode, HalfDensity, HalfVelocity, Mass, MaterialId, MaterialRegistry, ParticleCache, ParticleId,
    SimConfig, Simulation,
};

/// Wall time spent in each stage, summed over steps.
#[derive(Clone, Copy, Debug, Default)]
pub struct StageTimes {
    /// Sort by cell (part of `build_cache`).
    pub sort: Duration,
    /// Fill the cache in sorted order (the rest of `build_cache`).
    pub cache: Duration,
    /// Tait pressure and sound speed.
    pub state: Duration,
    /// Wall extrapolation.
    pub walls: Duration,
    /// Pair pass.
    pub pairs: Duration,
    /// Rates back into the vectors.
    pub write_back: Duration,
    /// Time step choice.
    pub dt: Duration,
    /// Leap-frog, clock, watchdog.
    pub integrate: Duration,
}

/// A simulation on plain vectors.
#[derive(Debug)]
pub struct PlainSim {
    /// Particle id (= index).
    pub id: Vec<u64>,
    /// Material index.
    pub material: Vec<u16>,
    /// Position xⁿ.
    pub x: Vec<DVec2>,
    /// Velocity vⁿ.
    pub v: Vec<DVec2>,
    /// Half-step velocity.
    pub v_half: Vec<DVec2>,
    /// Acceleration.
    pub acc: Vec<DVec2>,
    /// Density ρⁿ.
    pub rho: Vec<f64>,
    /// Half-step density.
    pub rho_half: Vec<f64>,
    /// Density rate.
    pub drho: Vec<f64>,
    /// Pressure (written back like the ECS does; the next step recomputes it).
    pub p: Vec<f64>,
    /// Mass.
    pub mass: Vec<f64>,
    /// Steps taken.
    pub step: u64,
    /// Simulated time.
    pub time: f64,
    /// Previous Δt (0 before the first step).
    pub dt_prev: f64,
    /// End time the last step lands on (as `SimClock::stop_at`).
    pub stop_at: Option<f64>,
    /// Per-stage timings (only filled by [`PlainSim::step_timed`]).
    pub times: StageTimes,
    /// The energy budget, as `track_energy` keeps it.
    pub energy: EnergyBudget,
    /// Δt of the first step (the watchdog's floor reference).
    pub dt_first: Option<f64>,
    cache: ParticleCache<DVec2>,
    order: Vec<u32>,
    /// Whether the last `sort_cells` sorted (else the skin kept the order).
    sorted: bool,
    boundary_mat: Vec<bool>,
    config: SimConfig<DVec2>,
    registry: MaterialRegistry,
    water: WaterMaterials,
    water_terms: WaterPairTerms,
    wall: WallParticleModel<DVec2>,
    /// The wall particles' fluid neighbours, as the wall plugin keeps them.
    wall_rows: BoundaryFluidRows,
}

impl PlainSim {
    /// Take the initial state and constants of a freshly built simulation.
    pub fn from_sim(sim: &mut Simulation<DVec2>) -> PlainSim {
        assert_eq!(sim.clock().step, 0, "start the plain run from a fresh simulation");
        let world = &mut sim.world;
        let config = world.resource::<SimConfig<DVec2>>().clone();
        let registry = world.resource::<MaterialRegistry>().clone();
        let water = world.resource::<WaterMaterials>().clone();
        let wall = world.resource::<WallParticleModel<DVec2>>().clone();
        let stop_at = world.resource::<terrasph::engine::SimClock>().stop_at;
        let energy = *world.resource::<EnergyBudget>();
        let mut rows: Vec<_> = world
            .query::<(
                &ParticleId,
                &MaterialId,
                &Position<DVec2>,
                &Velocity<DVec2>,
                &HalfVelocity<DVec2>,
                &Density,
                &HalfDensity,
                &Mass,
            )>()
            .iter(world)
            .map(|(id, m, x, v, vh, rho, rhoh, mass)| (id.0, m.0, x.0, v.0, vh.0, rho.0, rhoh.0, mass.0))
            .collect();
        rows.sort_by_key(|r| r.0);
        let n = rows.len();
        assert!(rows.iter().enumerate().all(|(i, r)| r.0 == i as u64), "ids must be 0..n");
        // The per-material table of the pair loops, exactly as `build_cache` makes it: run
        // that system once on this (throw-away) world and keep its table.
        let mut fill = bevy_ecs::schedule::Schedule::default();
        fill.add_systems(terrasph::engine::cache::build_cache::<DVec2>);
        fill.run(world);
        let materials = world.resource::<ParticleCache<DVec2>>().materials.clone();
        let mut cache = ParticleCache::new(&config).expect("grid");
        cache.materials = materials;
        let boundary_mat = registry.entries().iter().map(|m| m.boundary).collect();
        PlainSim {
            id: rows.iter().map(|r| r.0).collect(),
            material: rows.iter().map(|r| r.1).collect(),
            x: rows.iter().map(|r| cache.grid.wrap(r.2)).collect(),
            v: rows.iter().map(|r| r.3).collect(),
            v_half: rows.iter().map(|r| r.4).collect(),
            acc: vec![DVec2::ZERO; n],
            rho: rows.iter().map(|r| r.5).collect(),
            rho_half: rows.iter().map(|r| r.6).collect(),
            drho: vec![0.0; n],
            p: vec![0.0; n],
            mass: rows.iter().map(|r| r.7).collect(),
            step: 0,
            time: 0.0,
            dt_prev: 0.0,
            stop_at,
            times: StageTimes::default(),
            energy,
            dt_first: None,
            cache,
            order: Vec::new(),
            sorted: true,
            boundary_mat,
            config,
            registry,
            water,
            water_terms: WaterPairTerms::default(),
            wall,
            wall_rows: BoundaryFluidRows::default(),
        }
    }

    /// Number of particles (walls included).
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// One step.
    pub fn step(&mut self) -> Result<(), String> {
        self.sort_cells();
        self.fill_cache();
        self.passes_state();
        self.passes_walls();
        self.passes_pairs();
        self.write_back();
        let dt = self.time_step();
        self.leapfrog(dt);
        self.watchdog(dt)?;
        self.track_energy(dt);
        self.watchdog_checks(dt)
    }

    /// One step, adding each stage's wall time to [`PlainSim::times`].
    pub fn step_timed(&mut self) -> Result<(), String> {
        fn timed(acc: &mut Duration, f: impl FnOnce()) {
            let t = Instant::now();
            f();
            *acc += t.elapsed();
        }
        let mut t = self.times;
        timed(&mut t.sort, || self.sort_cells());
        timed(&mut t.cache, || self.fill_cache());
        timed(&mut t.state, || self.passes_state());
        timed(&mut t.walls, || self.passes_walls());
        timed(&mut t.pairs, || self.passes_pairs());
        timed(&mut t.write_back, || self.write_back());
        let mut dt = 0.0;
        timed(&mut t.dt, || dt = self.time_step());
        let mut r = Ok(());
        timed(&mut t.integrate, || {
            self.leapfrog(dt);
            r = self.watchdog(dt);
            if r.is_ok() {
                self.track_energy(dt);
                r = self.watchdog_checks(dt);
            }
        });
        self.times = t;
        r
    }

    /// `build_cache`, first part: the (cell, id) order, or the last one while the Verlet
    /// skin allows it (as the engine's `sort_or_reuse`); `sorted` says whether it sorted.
    /// Positions are kept wrapped by the leap-frog (and at the start).
    fn sort_cells(&mut self) {
        let c = &mut self.cache;
        c.skin.uses += 1;
        self.sorted = !c.skin.can_reuse(&c.grid, &self.order, &self.x, &self.id);
        if self.sorted {
            let by = c.skin.sort_positions(&c.grid, &self.x, &self.id);
            c.grid.sort(&by, &self.id, &mut self.order);
            c.skin.record(&self.order, &by, &self.id);
        }
    }

    /// `build_cache`, the rest: gather the state in sorted order (in parallel, one
    /// array at a time, as the engine does), id → sorted index table and boundary list (the
    /// per-material table is made once, in [`PlainSim::from_sim`], as the engine makes it
    /// once).
    fn fill_cache(&mut self) {
        let c = &mut self.cache;
        let order = &self.order;
        let n = order.len();
        fn gather<T: Copy + Send + Sync>(dst: &mut Vec<T>, src: &[T], order: &[u32], fill: T) {
            if dst.len() != order.len() {
                dst.clear();
                dst.resize(order.len(), fill);
            }
            dst.par_iter_mut()
                .with_min_len(4096)
                .zip(order.par_iter())
                .for_each(|(d, &k)| *d = src[k as usize]);
        }
        gather(&mut c.id, &self.id, order, 0);
        gather(&mut c.mat, &self.material, order, 0);
        gather(&mut c.pos, &self.x, order, DVec2::ZERO);
        gather(&mut c.vel, &self.v, order, DVec2::ZERO);
        gather(&mut c.mass, &self.mass, order, 0.0);
        gather(&mut c.rho, &self.rho, order, 0.0);
        gather(&mut c.p, &self.p, order, 0.0);
        // id → sorted index, for the write-back (the engine's entity → sorted index `lut`),
        // and the boundary list below: only for a new order, as the engine
        if self.sorted {
            c.lut.resize(n, u32::MAX);
            for (i, &id) in c.id.iter().enumerate() {
                c.lut[id as usize] = i as u32;
            }
        }
        if c.stress.len() != n {
            c.stress.clear();
            c.stress.resize(n, SymTensor::ZERO);
        }
        if c.vel_visc.len() != n {
            c.vel_visc.clear();
            c.vel_visc.resize(n, DVec2::ZERO);
        }
        c.vel_visc.par_iter_mut().with_min_len(4096).zip(c.vel.par_iter()).for_each(|(w, v)| *w = *v);
        if c.c.len() != n {
            c.c.clear();
            c.c.resize(n, 0.0);
        }
        if c.rates.len() != n {
            c.rates.clear();
            c.rates.resize(n, Rates::default());
        }
        c.has_stress = false;
        if self.sorted {
            c.boundary.clear();
            for i in 0..n {
                if c.materials[c.mat[i] as usize].boundary {
                    c.boundary.push(i as u32);
                }
            }
        }
        // the neighbour list of the sort, as `build_cache` makes it
        if self.sorted {
            c.build_neighbour_list();
        }
    }

    fn passes_state(&mut self) {
        water_state_pass(&mut self.cache, &self.water, &mut self.water_terms);
    }

    fn passes_walls(&mut self) {
        let cfg = &self.config;
        extrapolate_pass(&mut self.cache, &self.wall, &mut self.wall_rows, cfg.gravity, cfg.kernel, cfg.h);
    }

    fn passes_pairs(&mut self) {
        let cfg = &self.config;
        let terms =
            PluginTerms { water: Some(&self.water_terms), soil: None, soil_switch: None, wall_normals: &[] };
        pair_forces_pass(&mut self.cache, terms, cfg.kernel, cfg.h, cfg.gravity);
    }

    /// `write_back`: rates, density and pressure into the vectors, in id order with rayon.
    fn write_back(&mut self) {
        let c = &self.cache;
        self.acc
            .par_iter_mut()
            .zip(self.drho.par_iter_mut())
            .zip(self.rho.par_iter_mut())
            .zip(self.p.par_iter_mut())
            .enumerate()
            .with_min_len(4096)
            .for_each(|(k, (((a, drho), rho), p))| {
                let i = c.lut[k] as usize;
                let r = &c.rates[i];
                *a = r.acc;
                *drho = r.drho;
                *rho = c.rho[i];
                *p = c.p[i];
            });
    }

    /// `choose_time_step`, same reduction as the engine.
    fn time_step(&self) -> f64 {
        step_bound(&self.cache, self.registry.entries(), &self.config, self.dt_prev, self.time, self.stop_at)
            .dt
    }

    /// `leapfrog` (in id order with rayon) and `advance_clock`.
    fn leapfrog(&mut self, dt: f64) {
        let kick = 0.5 * (self.dt_prev + dt);
        let continuity = self.config.density == DensityMode::Continuity;
        let grid = &self.cache.grid;
        let boundary = &self.boundary_mat;
        self.material
            .par_iter()
            .zip(self.x.par_iter_mut())
            .zip(self.v.par_iter_mut())
            .zip(self.v_half.par_iter_mut())
            .zip(self.rho.par_iter_mut())
            .zip(self.rho_half.par_iter_mut())
            .zip(self.acc.par_iter())
            .zip(self.drho.par_iter())
            .with_min_len(4096)
            .for_each(|(((((((m, x), v), vh), rho), rhoh), a), drho)| {
                if boundary[*m as usize] {
                    return;
                }
                *vh += *a * kick;
                *x = grid.wrap(*x + *vh * dt);
                *v = *vh + *a * (0.5 * dt);
                if continuity {
                    *rhoh += drho * kick;
                    *rho = *rhoh + drho * (0.5 * dt);
                }
            });
        self.time += dt;
        self.step += 1;
        self.dt_prev = dt;
    }

    /// `watchdog`: non-finite state, leaving the domain, non-positive density (with rayon).
    fn watchdog(&self, dt: f64) -> Result<(), String> {
        if !dt.is_finite() || dt <= 0.0 {
            return Err(format!("step {}: time step {dt}", self.step));
        }
        let cfg = &self.config;
        let bad: Vec<u64> = self
            .id
            .par_iter()
            .zip(self.x.par_iter())
            .zip(self.v.par_iter())
            .zip(self.rho.par_iter())
            .with_min_len(4096)
            .filter_map(|(((id, x), v), rho)| {
                let out = (0..DVec2::DIM).any(|a| {
                    cfg.periodic[a].is_none()
                        && (x.get(a) < cfg.domain_min.get(a) || x.get(a) > cfg.domain_max.get(a))
                });
                let ok = x.is_finite_vec() && v.is_finite_vec() && rho.is_finite() && !out && *rho > 0.0;
                (!ok).then_some(*id)
            })
            .collect();
        if bad.is_empty() {
            Ok(())
        } else {
            Err(format!("step {}: {} particle(s) failed, first id {}", self.step, bad.len(), bad[0]))
        }
    }
}

impl PlainSim {
    /// `track_energy`: kinetic and Tait internal energy, and the work of gravity over the
    /// step, summed over fixed chunks in parallel and added in order.
    fn track_energy(&mut self, dt: f64) {
        const CHUNK: usize = 4096;
        let g = self.config.gravity;
        let (water, boundary) = (&self.water, &self.boundary_mat);
        let one = |i: usize| -> [f64; 3] {
            let m = self.material[i] as usize;
            if boundary[m] {
                return [0.0; 3];
            }
            let mass = self.mass[i];
            let stored = water.by_material[m]
                .as_ref()
                .map_or(0.0, |w| mass * tait_internal_energy(&w.tait, self.rho[i]));
            [0.5 * mass * self.v[i].length_squared(), stored, mass * g.dot(self.v_half[i])]
        };
        let add = |a: [f64; 3], b: [f64; 3]| [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
        let n = self.len();
        let parts: Vec<[f64; 3]> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| (c * CHUNK..((c + 1) * CHUNK).min(n)).fold([0.0; 3], |acc, i| add(acc, one(i))))
            .collect();
        let [k, e, power] = parts.into_iter().fold([0.0; 3], add);
        self.energy.kinetic = k;
        self.energy.elastic = e;
        self.energy.potential -= dt * power;
    }

    /// `watchdog_checks`: Δt floor, water density range, particles through the wall
    /// particles (every `WALL_CHECK_EVERY` steps, on the cache of the step), energy created.
    fn watchdog_checks(&mut self, dt: f64) -> Result<(), String> {
        use terrasph::engine::walls::checks::{WALL_CHECK_EVERY, WALL_TOLERANCE};
        use terrasph::engine::watchdog::{DENSITY_RANGE, DT_FLOOR_FRACTION, ENERGY_GAIN_LIMIT};
        let dt_first = *self.dt_first.get_or_insert(dt);
        if dt < DT_FLOOR_FRACTION * dt_first && self.stop_at.is_none_or(|t| self.time < t) {
            return Err(format!("step {}: time step collapsed to {dt}", self.step));
        }
        let mats = self.registry.entries();
        let water_rho0: Vec<Option<f64>> =
            mats.iter().map(|m| (m.phase.as_str() == "water").then_some(m.rho0)).collect();
        let bad: Vec<u64> = self
            .id
            .par_iter()
            .zip(self.material.par_iter())
            .zip(self.rho.par_iter())
            .with_min_len(4096)
            .filter_map(|((id, m), rho)| {
                let rho0 = water_rho0[*m as usize]?;
                (!(DENSITY_RANGE.0..=DENSITY_RANGE.1).contains(&(rho / rho0))).then_some(*id)
            })
            .collect();
        if let Some(id) = bad.first() {
            return Err(format!("step {}: density of particle {id} out of range", self.step));
        }
        if self.step.is_multiple_of(WALL_CHECK_EVERY) {
            let (cache, model, dx) = (&self.cache, &self.wall, self.config.dx);
            let through: Vec<u64> = (0..cache.len())
                .into_par_iter()
                .with_min_len(1024)
                .filter(|&i| !mats[cache.mat[i] as usize].boundary)
                .filter_map(|i| {
                    let mut best: Option<(f64, usize)> = None;
                    cache.grid.for_each_candidate(i, |j| {
                        if mats[cache.mat[j] as usize].boundary {
                            let d2 = (cache.pos[j] - cache.pos[i]).length_squared();
                            if best.is_none_or(|(b, _)| d2 < b) {
                                best = Some((d2, j));
                            }
                        }
                    });
                    let (_, j) = best?;
                    let (n, depth) = model.normal(cache.id[j])?;
                    let behind = (cache.pos[i] - cache.pos[j]).dot(n) - depth;
                    (behind < -WALL_TOLERANCE * dx).then_some(cache.id[i])
                })
                .collect();
            if let Some(id) = through.first() {
                return Err(format!("step {}: particle {id} went through a wall", self.step));
            }
        }
        let b = &self.energy;
        let gain = b.total() - (b.initial + b.brought_in - b.taken_out);
        if gain > ENERGY_GAIN_LIMIT * b.scale {
            return Err(format!("step {}: energy created ({gain:e})", self.step));
        }
        Ok(())
    }
}

/// Run `steps` steps of the ECS simulation and of the plain one built from the same scene,
/// and check positions, velocities and densities agree bit for bit (sorted by id).
pub fn check_identical(
    sim: &mut Simulation<DVec2>,
    plain: &mut PlainSim,
    steps: usize,
) -> Result<(), String> {
    for _ in 0..steps {
        sim.step().map_err(|e| e.to_string())?;
        plain.step()?;
    }
    let ecs = sim.particles();
    if ecs.len() != plain.len() {
        return Err(format!("{} ECS particles, {} plain", ecs.len(), plain.len()));
    }
    let bits = |v: DVec2| (v.x.to_bits(), v.y.to_bits());
    let mut differ = 0usize;
    let mut first = None;
    for (k, s) in ecs.iter().enumerate() {
        let what = if s.id != plain.id[k] {
            Some(format!("id {} vs {}", s.id, plain.id[k]))
        } else if bits(s.x) != bits(plain.x[k]) {
            Some(format!("x: ECS {:?}, plain {:?}", s.x, plain.x[k]))
        } else if bits(s.v) != bits(plain.v[k]) {
            Some(format!("v: ECS {:?}, plain {:?}", s.v, plain.v[k]))
        } else if s.rho.to_bits() != plain.rho[k].to_bits() {
            Some(format!("rho: ECS {:?}, plain {:?}", s.rho, plain.rho[k]))
        } else {
            None
        };
        if let Some(w) = what {
            differ += 1;
            first.get_or_insert((s.id, w));
        }
    }
    if let Some((id, what)) = first {
        return Err(format!("after {steps} steps {differ} particles differ; first: particle {id}, {what}"));
    }
    if sim.clock().time.to_bits() != plain.time.to_bits() {
        return Err(format!("time differs: ECS {}, plain {}", sim.clock().time, plain.time));
    }
    Ok(())
}
