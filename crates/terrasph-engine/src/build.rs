//! Scene building: [`Scene::build`] turns a [`Scene`] into a [`Simulation`] — the materials
//! registered, the particles spawned, the resources inserted and the plugins the scene needs
//! scheduled.

use crate::ground::cache::ParticleCache;
use crate::ground::components::*;
use crate::ground::config::{SimClock, SimConfig};
use crate::ground::error::BuildError;
use crate::ground::materials::{MaterialInfo, MaterialRegistry};
use crate::ground::plugin::SphPlugin;
use crate::physics::core_plugin::CorePlugin;
use crate::physics::soil::{PlasticStrain, SoilMaterials, SoilParams, SoilPlugin};
use crate::physics::walls::{RepulsiveSegment, RepulsiveWalls, WallParticleModel, WallPlugin};
use crate::physics::water::{WaterMaterials, WaterParams, WaterPlugin};
use crate::scene::{MaterialSpec, Scene, up_axis};
use crate::services::probes::{ProbeKind, ProbePhase, ProbeSet};
use crate::simulation::{MaterialReport, Simulation};
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::SingleThreadedExecutor;
use terrasph_core::constitutive::SoilModel;
use terrasph_core::{ArtificialViscosity, RepulsiveWall, SoundSpeedRule, Tait, Vector};

fn extent_along<V: Vector>(pts: impl Iterator<Item = V> + Clone, axis: V) -> f64 {
    let (lo, hi) =
        pts.map(|x| x.dot(axis)).fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
    if hi >= lo { hi - lo } else { 0.0 }
}

impl<V: Vector> Scene<V> {
    /// Build the world and the schedule. Only the plugins the scene needs are added:
    /// water systems only with a water material, wall systems only with walls.
    pub fn build(self) -> Result<Simulation<V>, BuildError> {
        self.build_in(World::new())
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
        let mut schedule = schedule;
        let scene = self;
        if scene.particles.is_empty() && scene.inflows.is_empty() {
            return Err(BuildError::Empty);
        }
        if scene.particles.len() as u64 >= 1 << 36 {
            return Err(BuildError::TooManyParticles(scene.particles.len()));
        }
        let dim = V::DIM as i32;
        let dx = scene.dx;
        let h = scene.h();
        let g = scene.gravity.length();
        let up = up_axis(scene.gravity);
        let mut registry = MaterialRegistry::default();
        let mut water = WaterMaterials::default();
        let mut soil = SoilMaterials::default();
        let mut reports = Vec::new();
        // The writes into the world, in order, made once every check has passed.
        let mut writes: Vec<Box<dyn FnOnce(&mut World)>> = Vec::new();
        let mut taits: Vec<Option<Tait>> = Vec::new();
        // Deepest water over all water bodies, for the sound speed rule and wall strength.
        let water_pts = || {
            scene
                .particles
                .iter()
                .filter(|p| matches!(scene.materials[p.material].1, MaterialSpec::Water(_)))
                .map(|p| p.x)
        };
        let depth = if g > 0.0 { extent_along(water_pts(), up) + dx } else { 0.0 };
        let mut max_typical: f64 = 0.0;
        let jet_speed = crate::physics::inflow::build::jet_speeds(&scene.parts(), &scene.inflows);
        for (m, (name, spec)) in scene.materials.iter().enumerate() {
            match spec {
                MaterialSpec::Water(w) => {
                    let pts = || scene.particles.iter().filter(|p| p.material == m).map(|p| p.x);
                    let length = (0..V::DIM)
                        .map(|a| extent_along(pts(), V::axis(a)) + dx)
                        .fold(f64::INFINITY, f64::min);
                    let mat_depth = if g > 0.0 { extent_along(pts(), up) + dx } else { 0.0 };
                    let nu = w.viscosity / w.density;
                    // A jet's largest speed (nozzle speed and free fall below the exit) is a
                    // typical speed of the flow: c₀ ≥ 10 V_max (docs/physics.md, Eq. 25).
                    let jet = jet_speed[m];
                    let typical = match (w.typical_speed, jet) {
                        (Some(a), Some(b)) => Some(a.max(b)),
                        (a, b) => a.or(b),
                    };
                    let (c0, from) = match w.sound_speed {
                        Some(c) => {
                            if let Some(vj) = jet
                                && c < 10.0 * vj
                            {
                                tracing::warn!(
                                    "materials.{name}.sound_speed: the fixed sound speed {c} m/s is below 10 x the jet's largest speed {vj:.4} m/s (density may vary by more than 1 %); `Auto` gives {:.4} m/s",
                                    10.0 * vj
                                );
                            }
                            (c, None)
                        }
                        None => {
                            let rule = SoundSpeedRule {
                                typical_speed: typical,
                                depth: mat_depth,
                                gravity: g,
                                body_force: g,
                                kinematic_viscosity: nu,
                                length,
                            };
                            let (c, l) = rule.c0();
                            (c, Some(l))
                        }
                    };
                    max_typical = max_typical.max(typical.unwrap_or(0.0));
                    let tait = Tait::from_sound_speed(w.density, c0, w.tait_gamma)
                        .with_cavitation(w.cavitation_pressure.unwrap_or(f64::NEG_INFINITY));
                    registry.add(MaterialInfo {
                        name: name.clone(),
                        phase: "water".into(),
                        rho0: w.density,
                        c0,
                        viscosity: ArtificialViscosity { alpha: w.alpha, beta: w.beta },
                        nu,
                        group: 0,
                        boundary: false,
                    });
                    water.by_material.push(Some(WaterParams {
                        tait,
                        mu: w.viscosity,
                        model: w.viscosity_model,
                    }));
                    taits.push(Some(tait));
                    reports.push(MaterialReport {
                        name: name.clone(),
                        phase: "water".into(),
                        rho0: w.density,
                        c0,
                        b: Some(tait.b),
                        c0_from: from,
                        alpha: w.alpha,
                        beta: w.beta,
                        viscosity: Some(w.viscosity),
                        bulk_modulus: None,
                        shear_modulus: None,
                        poisson_ratio: None,
                    });
                }
                MaterialSpec::Soil(sp) => {
                    // seepage soil declares its grain density and carries (1 − n) ρ_s
                    let rho_s = scene.body_density(m);
                    let c_s = sp.elastic.p_wave_speed(rho_s);
                    registry.add(MaterialInfo {
                        name: name.clone(),
                        phase: "soil".into(),
                        rho0: rho_s,
                        c0: c_s,
                        viscosity: ArtificialViscosity { alpha: sp.alpha, beta: sp.beta },
                        nu: 0.0,
                        group: 1,
                        boundary: false,
                    });
                    water.by_material.push(None);
                    soil.by_material.push(Some(SoilParams {
                        model: SoilModel { elastic: sp.elastic, yield_criterion: sp.yield_criterion },
                        rho0: rho_s,
                        sound_speed: c_s,
                        artificial_stress: sp.artificial_stress,
                    }));
                    taits.push(None);
                    reports.push(MaterialReport {
                        name: name.clone(),
                        phase: "soil".into(),
                        rho0: rho_s,
                        c0: c_s,
                        b: None,
                        c0_from: None,
                        alpha: sp.alpha,
                        beta: sp.beta,
                        viscosity: None,
                        bulk_modulus: Some(sp.elastic.bulk),
                        shear_modulus: Some(sp.elastic.shear),
                        poisson_ratio: Some(sp.elastic.implied_poisson()),
                    });
                }
            }
        }
        let reference = water.reference();
        let seepage = crate::physics::seepage::build::check(&scene.parts(), &scene.seepage)?;
        // Wall material: mirrors the first water material, else the first soil material.
        let wall_material = if scene.particle_walls.is_empty() {
            None
        } else {
            let Some(mirror) = water
                .by_material
                .iter()
                .position(|w| w.is_some())
                .or_else(|| soil.by_material.iter().position(|s| s.is_some()))
            else {
                return Err(BuildError::WallsNeedFluid);
            };
            let fluid = registry.get(crate::ground::components::MaterialId(mirror as u16)).clone();
            let no_slip = scene.particle_walls.iter().all(|w| w.no_slip);
            if scene.particle_walls.iter().any(|w| w.no_slip != no_slip) {
                return Err(BuildError::MixedNoSlip);
            }
            let mut normal_by_id = vec![None; scene.particles.len()];
            let mut friction_by_id = vec![f64::INFINITY; scene.particles.len()];
            for w in &scene.particle_walls {
                if w.normals.len() == w.points.len() {
                    normal_by_id.extend(w.normals.iter().map(|n| Some(*n)));
                } else {
                    normal_by_id.extend(std::iter::repeat_n(None, w.points.len()));
                }
                let tan = w.friction_angle.map_or(f64::INFINITY, f64::tan);
                friction_by_id.extend(std::iter::repeat_n(tan, w.points.len()));
            }
            let model = WallParticleModel {
                tait: reference.map(|r| r.tait),
                rho0: fluid.rho0,
                c0: fluid.c0,
                no_slip,
                normal_by_id,
                friction_by_id,
                dx,
            };
            writes.push(Box::new(move |w: &mut World| {
                w.insert_resource(model);
            }));
            water.by_material.push(None);
            soil.by_material.push(None);
            Some(registry.add(MaterialInfo {
                name: "wall".into(),
                phase: "wall".into(),
                rho0: fluid.rho0,
                c0: fluid.c0,
                viscosity: fluid.viscosity,
                nu: 0.0,
                group: u8::MAX,
                boundary: true,
            }))
        };
        // Spawn: bodies first, then walls; ids in that order.
        let mut next_id: u64 = 0;
        let mut all_points: Vec<V> = Vec::with_capacity(scene.particles.len());
        let mut bundles = Vec::with_capacity(scene.particles.len());
        let mut soil_bundles = Vec::new();
        // initial (position, mass) of every soil particle: the crater probes' reference
        let mut soil_points: Vec<(V, f64)> = Vec::new();
        for p in &scene.particles {
            let (rho0, tait) = (scene.body_density(p.material), taits[p.material]);
            let rho = match (p.surface, tait) {
                (Some(top), Some(t)) => t.density(rho0 * g * (top - p.x.dot(up)).max(0.0)),
                _ => rho0,
            };
            let mut b = ParticleBundle::new(
                next_id,
                crate::ground::components::MaterialId(p.material as u16),
                p.x,
                p.v,
                rho0 * dx.powi(dim),
                rho,
            );
            if let Some(sigma) = p.stress {
                b.pressure = Pressure(sigma.pressure());
                b.stress = Stress(sigma.deviator());
            }
            if matches!(scene.materials[p.material].1, MaterialSpec::Soil(_)) {
                soil_points.push((p.x, b.mass.0));
                soil_bundles.push((b, PlasticStrain(0.0)));
            } else {
                bundles.push(b);
            }
            all_points.push(p.x);
            next_id += 1;
        }
        let held = scene.seepage.held.clone();
        writes.push(Box::new(move |w: &mut World| {
            w.spawn_batch(bundles);
            w.spawn_batch(soil_bundles);
            crate::physics::seepage::build::insert_held(w, &held);
        }));
        // Moving walls: motion index by wall index; the places they sweep (for the domain).
        let n_walls = scene.particle_walls.len() + scene.repulsive_walls.len();
        let mut motion_of_wall: Vec<Option<u16>> = vec![None; n_walls];
        for (k, m) in scene.wall_motions.iter().enumerate() {
            let Some(slot) = motion_of_wall.get_mut(m.wall) else {
                return Err(BuildError::MotionWall { wall: m.wall, walls: n_walls });
            };
            if slot.is_some() {
                return Err(BuildError::TwoMotions(m.wall));
            }
            *slot = Some(k as u16);
        }
        let key_offsets: Vec<Vec<V>> =
            scene.wall_motions.iter().map(|m| m.motion.key_offsets(scene.end_time)).collect();
        let mut swept: Vec<(usize, V)> = Vec::new();
        let mut wall_of_id = vec![u16::MAX; next_id as usize];
        if let Some(wm) = wall_material {
            let rho0 = registry.get(wm).rho0;
            for (wi, wall) in scene.particle_walls.iter().enumerate() {
                let motion = motion_of_wall[wi];
                let bundles: Vec<_> = wall
                    .points
                    .iter()
                    .map(|&rest| {
                        let (mut x, mut v) = (rest, V::ZERO);
                        if let Some(k) = motion {
                            let m = &scene.wall_motions[k as usize].motion;
                            (x, v) = (rest + m.offset(0.0), m.velocity(0.0));
                            swept.extend(key_offsets[k as usize].iter().map(|d| (wi, rest + *d)));
                        }
                        all_points.push(x);
                        wall_of_id.push(wi as u16);
                        next_id += 1;
                        let b = ParticleBundle::new(next_id - 1, wm, x, v, rho0 * dx.powi(dim), rho0);
                        (b, motion.map(|k| crate::physics::walls::MovingWall { motion: k, rest }))
                    })
                    .collect();
                let (fixed, moving): (Vec<_>, Vec<_>) = bundles.into_iter().partition(|b| b.1.is_none());
                let fixed = fixed.into_iter().map(|b| b.0).collect::<Vec<_>>();
                let moving = moving.into_iter().filter_map(|(b, m)| m.map(|m| (b, m))).collect::<Vec<_>>();
                writes.push(Box::new(move |w: &mut World| {
                    w.spawn_batch(fixed);
                    w.spawn_batch(moving);
                }));
            }
        }
        // Repulsive walls.
        let v_typ = max_typical.max((2.0 * g * depth).sqrt());
        let mut repulsive = RepulsiveWalls::<V>::default();
        let mut moving_segments = Vec::new();
        for (k, w) in scene.repulsive_walls.iter().enumerate() {
            let strength = w.strength.unwrap_or((v_typ * v_typ).max(5.0 * g * depth)).max(1e-12);
            let wi = scene.particle_walls.len() + k;
            for &(rest_a, rest_b) in &w.segments {
                if (rest_b - rest_a).length() <= 0.0 {
                    return Err(BuildError::ZeroSegment(w.name.clone()));
                }
                let (mut a, mut b) = (rest_a, rest_b);
                if let Some(m) = motion_of_wall[wi] {
                    let d0 = scene.wall_motions[m as usize].motion.offset(0.0);
                    (a, b) = (rest_a + d0, rest_b + d0);
                    moving_segments.push(crate::physics::walls::motion::MovingSegment {
                        segment: repulsive.segments.len(),
                        a: rest_a,
                        b: rest_b,
                        motion: m,
                    });
                    for d in &key_offsets[m as usize] {
                        swept.push((wi, rest_a + *d));
                        swept.push((wi, rest_b + *d));
                    }
                }
                all_points.push(a);
                all_points.push(b);
                repulsive.segments.push(RepulsiveSegment {
                    a,
                    b,
                    spacing: 0.5 * dx,
                    law: RepulsiveWall { strength, r0: dx },
                    wall: scene.particle_walls.len() + k,
                });
            }
        }
        // Domain (the default one holds the nozzles' buffers too).
        let nozzle_points = crate::physics::inflow::build::extent(&scene.parts(), &scene.inflows);
        let (domain_min, domain_max) = scene.domain.unwrap_or_else(|| {
            let pts = || all_points.iter().chain(&nozzle_points).chain(swept.iter().map(|s| &s.1));
            let lo = pts().fold(V::splat(f64::INFINITY), |a, &b| a.min_elem(b));
            let hi = pts().fold(V::splat(f64::NEG_INFINITY), |a, &b| a.max_elem(b));
            let margin = (hi - lo) * 0.1 + V::splat(4.0 * h);
            let (mut lo, mut hi) = (lo - margin, hi + margin);
            // Containers are open against gravity: leave room for splashes the height of the
            // scene above it (they fall back); leaving the domain elsewhere stops the run.
            if g > 0.0 {
                let extent: f64 = (0..V::DIM).map(|a| up.get(a).abs() * (hi.get(a) - lo.get(a))).sum();
                hi += up.max_elem(V::ZERO) * extent;
                lo += up.min_elem(V::ZERO) * extent;
            }
            (lo, hi)
        });
        // A given domain must hold every particle at the start (wall layers reach
        // (layers − ½)·dx behind their wall line, further at a coarse resolution).
        if scene.domain.is_some()
            && let Some(x) = all_points.iter().find(|x| {
                (0..V::DIM).any(|a| {
                    scene.periodic[a].is_none()
                        && (x.get(a) < domain_min.get(a) || x.get(a) > domain_max.get(a))
                })
            })
        {
            return Err(BuildError::OutsideDomain {
                point: format!("{x:?}"),
                min: format!("{domain_min:?}"),
                max: format!("{domain_max:?}"),
            });
        }
        // A moving wall must stay inside the domain over the whole run.
        if let Some((wi, x)) = swept.iter().find(|(_, x)| {
            (0..V::DIM).any(|a| {
                scene.periodic[a].is_none() && (x.get(a) < domain_min.get(a) || x.get(a) > domain_max.get(a))
            })
        }) {
            let name = scene
                .particle_walls
                .get(*wi)
                .map(|w| w.name.clone())
                .or_else(|| {
                    scene.repulsive_walls.get(wi - scene.particle_walls.len()).map(|w| w.name.clone())
                })
                .unwrap_or_default();
            return Err(BuildError::WallLeavesDomain {
                wall: name,
                point: format!("{x:?}"),
                min: format!("{domain_min:?}"),
                max: format!("{domain_max:?}"),
            });
        }
        if !scene.wall_motions.is_empty() {
            let motions = crate::physics::walls::WallMotions {
                motions: scene.wall_motions.iter().map(|m| m.motion.clone()).collect(),
                wall_of_motion: scene.wall_motions.iter().map(|m| m.wall).collect(),
                segments: moving_segments,
            };
            writes.push(Box::new(move |w: &mut World| {
                w.insert_resource(motions);
            }));
        }
        let config = SimConfig {
            dx,
            h,
            kernel: scene.kernel,
            density: scene.density,
            density_diffusion: scene.density_diffusion,
            integrator: scene.integrator,
            gravity: scene.gravity,
            cfl: scene.cfl,
            neighbour_skin: scene.neighbour_skin,
            dt_max: scene.dt_max,
            dt_fixed: scene.dt_fixed,
            domain_min,
            domain_max,
            periodic: scene.periodic,
            dt_drag: seepage.as_ref().map(|s| s.dt_drag),
        };
        let cache = ParticleCache::new(&config)?;
        let particle_count = next_id as usize; // bodies and wall particles (not the wall end points)
        let stage = crate::ground::config::StepStage { current: 0, count: scene.integrator.stages() };
        let clock = SimClock { stop_at: Some(scene.end_time), ..SimClock::default() };
        let probe_set = ProbeSet {
            probes: scene.probes.clone(),
            wall_of_id,
            repulsive: repulsive.segments.clone(),
            kernel: scene.kernel,
            h,
            dx,
            phase: registry
                .entries()
                .iter()
                .map(|m| match (m.boundary, m.phase.as_str()) {
                    (false, "water") => ProbePhase::Water,
                    (false, "soil") => ProbePhase::Soil,
                    _ => ProbePhase::Other,
                })
                .collect(),
            gravity: scene.gravity,
            initial_soil: scene
                .probes
                .iter()
                .map(|p| match p.kind {
                    ProbeKind::Crater { x, .. } => {
                        Some(crate::services::crater::InitialSoil::new(soil_points.iter().copied(), x, dx))
                    }
                    _ => None,
                })
                .collect(),
        };
        writes.push(Box::new(move |w: &mut World| {
            w.insert_resource(config);
            w.insert_resource(cache);
            w.insert_resource(stage);
            w.insert_resource(clock);
            w.insert_resource(probe_set);
        }));
        for p in &scene.probes {
            if let ProbeKind::WallForce(w) = p.kind
                && w >= scene.particle_walls.len() + scene.repulsive_walls.len()
            {
                return Err(BuildError::ProbeWall { probe: p.name.clone(), wall: w });
            }
        }
        let inflows =
            crate::physics::inflow::build::inflows(&scene.parts(), &scene.inflows, &scene.outlets, next_id)?;
        // Every check has passed: now the world is written.
        for write in writes {
            write(world);
        }
        let has_water = water.by_material.iter().any(|w| w.is_some());
        let has_soil = soil.by_material.iter().any(|s| s.is_some());
        let has_walls = wall_material.is_some() || !repulsive.segments.is_empty();
        world.insert_resource(registry);
        world.insert_resource(water);
        world.insert_resource(soil);
        world.insert_resource(repulsive);
        // Plugins by what the scene holds.
        let mut plugins: Vec<Box<dyn SphPlugin<V>>> = vec![Box::new(CorePlugin)];
        if has_water {
            plugins.push(Box::new(WaterPlugin));
        }
        if has_soil {
            plugins.push(Box::new(SoilPlugin));
        }
        if has_walls {
            plugins.push(Box::new(WallPlugin));
        }
        if let Some(s) = seepage {
            world.insert_resource(s.materials);
            plugins.push(Box::new(crate::physics::seepage::SeepagePlugin));
        }
        if !scene.seepage.held.is_empty() {
            plugins.push(Box::new(crate::physics::seepage::HoldPlugin));
        }
        if let Some(f) = inflows {
            world.insert_resource(f);
            plugins.push(Box::new(crate::physics::inflow::InflowPlugin));
        }
        schedule.set_executor(SingleThreadedExecutor::default());
        for p in &plugins {
            p.build(world, &mut schedule);
        }
        for p in &scene.plugins.0 {
            p.build(world, &mut schedule);
        }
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
            materials: reports,
            end_time: scene.end_time,
            max_steps: scene.max_steps,
            name: scene.name,
            particle_count,
            _v: std::marker::PhantomData,
        })
    }
}
