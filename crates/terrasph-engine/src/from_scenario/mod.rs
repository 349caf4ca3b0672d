//! Scenario file → [`Scene`] (2D, plane strain).
//!
//! Walls: `Particles` walls get `layers` rows of wall particles behind the wall line, on the
//! side away from the bodies; `Repulsive` walls get a ghost line dx/2 behind the wall line, so
//! the first row of particles starts r₀ = dx from it (docs/physics.md, Solid boundary).

use crate::ground::config::DensityMode;
use crate::ground::error::BuildError;
use crate::physics::inflow::{InflowSpec, NozzleSpec, OutletSpec, ReservoirSpec};
use crate::physics::walls::geometry::{fluid_sides, wall_particles_with_normals};
use crate::physics::water::ViscosityModel;
use crate::scene::{
    MaterialSpec, ParticleSpec, ParticleWallSpec, RepulsiveWallSpec, Scene, SoilSpec, WallMotionSpec,
    WaterSpec,
};
use crate::services::probes::{Probe, ProbeKind};
use glam::DVec2;
use terrasph_core::constitutive::{
    DruckerPrager, ElasticParams, MohrCoulomb, YieldCriterion, geostatic as geostatic_stress, k0_default,
};
use terrasph_core::{KernelKind, PeriodicAxis, PrescribedMotion};
use terrasph_scenario as sc;

fn v(p: (f64, f64)) -> DVec2 {
    DVec2::new(p.0, p.1)
}

/// Convert a validated scenario into a scene.
pub fn scene_from_scenario(s: &sc::Scenario) -> Result<Scene<DVec2>, BuildError> {
    let dx = s.resolution.dx;
    // Memory before any allocation (the particle count itself is capped by validation).
    crate::limits::check_memory(crate::limits::estimated_particles(s), crate::limits::available_memory())?;
    let mut scene = Scene::<DVec2>::new(&s.name, dx);
    scene.h_over_dx = s.resolution.h_over_dx;
    scene.kernel = match s.numerics.kernel {
        sc::KernelKind::CubicSpline => KernelKind::CubicSpline,
        sc::KernelKind::WendlandC2 => KernelKind::WendlandC2,
    };
    scene.density = match s.numerics.density {
        sc::DensityMode::Continuity => DensityMode::Continuity,
        sc::DensityMode::Summation => DensityMode::Summation,
    };
    scene.gravity = v(s.gravity);
    scene.density_diffusion = s.numerics.density_diffusion;
    scene.integrator = match s.numerics.integrator {
        sc::Integrator::LeapFrog => crate::ground::config::Integrator::LeapFrog,
        sc::Integrator::Symplectic => crate::ground::config::Integrator::Symplectic,
    };
    scene.cfl = s.time.cfl;
    scene.neighbour_skin = s.numerics.neighbour_skin;
    scene.dt_max = s.time.dt_max;
    scene.dt_fixed = s.time.dt_fixed;
    scene.end_time = s.time.end;
    scene.max_steps = s.time.max_steps;
    scene.domain = s.domain.as_ref().map(|d| (v(d.min), v(d.max)));
    scene.periodic = [
        s.periodic.x.map(|(min, max)| PeriodicAxis { min, max }),
        s.periodic.y.map(|(min, max)| PeriodicAxis { min, max }),
        None,
    ];
    // Materials, in the file's (sorted) order.
    let mut index = std::collections::BTreeMap::new();
    for (name, m) in &s.materials {
        let spec = match m {
            sc::Material::Water(w) => MaterialSpec::Water(WaterSpec {
                density: w.density,
                viscosity: w.viscosity,
                viscosity_model: match w.viscosity_model {
                    sc::ViscosityModel::Newtonian => ViscosityModel::Newtonian,
                    sc::ViscosityModel::Morris => ViscosityModel::Morris,
                },
                sound_speed: match w.sound_speed {
                    sc::SoundSpeed::Auto => None,
                    sc::SoundSpeed::Fixed(c) => Some(c),
                },
                typical_speed: w.typical_speed,
                tait_gamma: w.tait_gamma,
                alpha: w.alpha,
                beta: w.beta,
                cavitation_pressure: w.cavitation_pressure,
            }),
            sc::Material::Soil(so) => {
                let elastic = match so.bulk_modulus {
                    Some(k) => ElasticParams::from_bulk_young(k, so.youngs_modulus)
                        .map_err(|error| BuildError::Elastic { material: name.clone(), error })?,
                    None => ElasticParams::from_young_poisson(so.youngs_modulus, so.poisson_ratio),
                };
                let phi = so.friction_angle.to_radians();
                let yield_criterion = match so.yield_criterion {
                    sc::YieldCriterion::MohrCoulomb => {
                        YieldCriterion::MohrCoulomb(MohrCoulomb::new(so.cohesion, phi))
                    }
                    sc::YieldCriterion::DruckerPrager => YieldCriterion::DruckerPrager(
                        DruckerPrager::from_mohr_coulomb(so.cohesion, phi)
                            .with_dilatancy(so.dilatancy_angle.to_radians()),
                    ),
                };
                MaterialSpec::Soil(SoilSpec {
                    density: so.density,
                    elastic,
                    yield_criterion,
                    alpha: so.alpha,
                    beta: so.beta,
                    viscosity_switch: match so.viscosity_switch {
                        sc::ViscositySwitch::Off => terrasph_core::ViscositySwitch::Off,
                        sc::ViscositySwitch::Balsara => terrasph_core::ViscositySwitch::Balsara,
                    },
                    artificial_stress: so.artificial_stress,
                    compaction_limit: so.compaction_limit,
                    k0: so.k0.unwrap_or_else(|| k0_default(phi)),
                })
            }
        };
        let mi = scene.add_material(name, spec);
        if let sc::Material::Soil(so) = m
            && let (Some(porosity), Some(permeability)) = (so.porosity, so.permeability)
        {
            scene.seepage.soil.insert(mi, terrasph_core::SeepageParams { porosity, permeability });
        }
        index.insert(name.clone(), mi);
    }
    // Water bodies (for the water table of the geostatic start) and the water density.
    let rho_water = s.materials.values().find_map(|m| match m {
        sc::Material::Water(w) => Some(w.density),
        sc::Material::Soil(_) => None,
    });
    let water_boxes: Vec<((f64, f64), (f64, f64))> = s
        .bodies
        .iter()
        .filter(|b| matches!(s.materials.get(&b.material), Some(sc::Material::Water(_))))
        .map(|b| sc::shape_bounds(&b.shape))
        .collect();
    if let (Some(cell), Some(rho_w)) = (&s.seepage_cell, rho_water) {
        // ∇p̄ = ρ_w g − γ_w i (schema: SeepageCell)
        let gamma_w = rho_w * terrasph_core::seepage::STANDARD_GRAVITY;
        scene.seepage.imposed_gradient = v(s.gravity) * rho_w - v(cell.hydraulic_gradient) * gamma_w;
    }
    // Bodies.
    let up = crate::ground::config::up_axis(scene.gravity);
    for (b, body) in s.bodies.iter().enumerate() {
        let m = *index.get(&body.material).ok_or(BuildError::BodyMaterial(b))?;
        let (lo, hi) = sc::shape_bounds(&body.shape);
        let top = [(lo.0, lo.1), (hi.0, lo.1), (lo.0, hi.1), (hi.0, hi.1)]
            .into_iter()
            .map(|c| v(c).dot(up))
            .fold(f64::NEG_INFINITY, f64::max);
        let top = match &body.shape {
            sc::Shape::Polygon { points } => {
                points.iter().map(|&p| v(p).dot(up)).fold(f64::NEG_INFINITY, f64::max)
            }
            sc::Shape::Rectangle { .. } => top,
        };
        let points = sc::fill_shape(&body.shape, dx);
        if body.held {
            let first = scene.particles.len();
            scene.seepage.held.extend(first..first + points.len());
        }
        let bulk = scene.body_density(m);
        let seepage = scene.seepage.soil.get(&m).copied();
        match &scene.materials[m].1 {
            MaterialSpec::Soil(soil) => {
                // Geostatic start (docs/physics.md): σ_v from the weight of the soil above each
                // particle, in its own column; σ_h = σ_zz = K₀ σ_v. Needs gravity along −y.
                let geostatic = body.hydrostatic && s.gravity.0 == 0.0 && s.gravity.1 < 0.0;
                let col = |x: f64| (x / dx).floor() as i64;
                let mut tops = std::collections::HashMap::new();
                for p in &points {
                    let t = tops.entry(col(p.0)).or_insert(f64::NEG_INFINITY);
                    *t = f64::max(*t, p.1 + 0.5 * dx);
                }
                // Effective stress: the (partial) bulk weight above the water table, the buoyant
                // weight (1 − n)(ρ_s − ρ_w) g below it (seepage soil under a water body).
                let g = -s.gravity.1;
                let weight = bulk * g;
                let buoyant = match (seepage, rho_water) {
                    (Some(sp), Some(rho_w)) => sp.buoyant_unit_weight(soil.density, rho_w, g),
                    _ => weight,
                };
                let water_level = |x: f64| {
                    water_boxes
                        .iter()
                        .filter(|(lo, hi)| lo.0 <= x && x <= hi.0)
                        .map(|(_, hi)| hi.1)
                        .fold(f64::NEG_INFINITY, f64::max)
                };
                // An impermeable soil (no seepage) under a water body carries the water's
                // pressure ρ_w g H_w as a total stress at its surface (the interface,
                // docs/physics.md): its start adds it isotropically, which is in equilibrium.
                let water_load = |x: f64, top: f64| match (seepage, rho_water) {
                    (None, Some(rho_w)) => {
                        let above = water_boxes
                            .iter()
                            .filter(|(lo, hi)| lo.0 <= x && x <= hi.0 && lo.1 >= top - 0.5 * dx)
                            .map(|(_, hi)| hi.1 - top)
                            .fold(0.0, f64::max);
                        rho_w * g * above
                    }
                    _ => 0.0,
                };
                for p in &points {
                    let top = tops[&col(p.0)];
                    let table = water_level(p.0).min(top);
                    let sigma_v = weight * (top - table.max(p.1)) + buoyant * (table - p.1).max(0.0);
                    let load = water_load(p.0, top);
                    let stress = geostatic.then(|| {
                        geostatic_stress(sigma_v, soil.k0) - terrasph_core::SymTensor::isotropic(load)
                    });
                    scene.particles.push(ParticleSpec {
                        material: m,
                        x: v(*p),
                        v: v(body.velocity),
                        surface: None,
                        stress,
                    });
                }
            }
            // a scenario file names water and soil only; a model from outside is placed as water
            MaterialSpec::Water(_) | MaterialSpec::Model(_) => {
                let surface = body.hydrostatic.then_some(top);
                for p in points {
                    scene.particles.push(ParticleSpec {
                        material: m,
                        x: v(p),
                        v: v(body.velocity),
                        surface,
                        stress: None,
                    });
                }
            }
        }
    }
    // Walls: particle walls first, then repulsive ones (the order wall-force probes index).
    let has_soil = s.materials.values().any(|m| matches!(m, sc::Material::Soil(_)));
    let body_points: Vec<DVec2> = scene.particles.iter().map(|p| p.x).collect();
    let mut wall_index = std::collections::HashMap::new();
    let mut repulsive = Vec::new();
    for (w, wall) in s.walls.iter().enumerate() {
        let poly: Vec<DVec2> = wall.points.iter().map(|&p| v(p)).collect();
        let name = if wall.name.is_empty() { format!("wall{w}") } else { wall.name.clone() };
        match wall.model {
            sc::WallModel::Particles { layers, no_slip } => {
                let sides = fluid_sides(&poly, &body_points, (layers as f64 + 2.0) * dx);
                wall_index.insert(name.clone(), scene.particle_walls.len());
                let laid = wall_particles_with_normals(&poly, &sides, dx, layers);
                scene.particle_walls.push(ParticleWallSpec {
                    name,
                    points: laid.iter().map(|p| p.0).collect(),
                    normals: laid.iter().map(|p| (p.1, p.2)).collect(),
                    // the friction cap is for soil contact; water keeps its viscous shear
                    friction_angle: has_soil.then(|| wall.friction_angle.to_radians()),
                    no_slip,
                });
            }
            sc::WallModel::Repulsive { strength } => {
                let sides = fluid_sides(&poly, &body_points, 2.0 * dx);
                let segments = poly
                    .windows(2)
                    .zip(&sides)
                    .map(|(p, side)| {
                        let t = (p[1] - p[0]).normalize();
                        let n_fluid = DVec2::new(-t.y, t.x) * *side;
                        (p[0] - n_fluid * (0.5 * dx), p[1] - n_fluid * (0.5 * dx))
                    })
                    .collect();
                repulsive.push((name, RepulsiveWallSpec { name: String::new(), segments, strength }));
            }
        }
    }
    for (name, mut spec) in repulsive {
        wall_index.insert(name.clone(), scene.particle_walls.len() + scene.repulsive_walls.len());
        spec.name = name;
        scene.repulsive_walls.push(spec);
    }
    // Inflows and outlets.
    for (i, inflow) in s.inflows.iter().enumerate() {
        let (sc::Inflow::Nozzle { material, .. } | sc::Inflow::Reservoir { material, .. }) = inflow;
        let m = *index
            .get(material)
            .ok_or_else(|| BuildError::InflowMaterialName { inflow: i, material: material.clone() })?;
        scene.inflows.push(match inflow {
            sc::Inflow::Nozzle { name, position, direction, width, speed, start, stop, .. } => {
                InflowSpec::Nozzle(NozzleSpec {
                    name: name.clone(),
                    material: m,
                    position: v(*position),
                    direction: v(*direction),
                    width: *width,
                    speed: *speed,
                    start: *start,
                    stop: *stop,
                })
            }
            sc::Inflow::Reservoir { name, region, level, .. } => InflowSpec::Reservoir(ReservoirSpec {
                name: name.clone(),
                material: m,
                min: v(region.min),
                max: v(region.max),
                level: *level,
            }),
        });
    }
    for o in &s.outlets {
        let sc::Outlet::Region { name, min, max } = o;
        scene.outlets.push(OutletSpec { name: name.clone(), min: v(*min), max: v(*max) });
    }
    // Moving walls, by the index the probes use.
    for (w, wall) in s.walls.iter().enumerate() {
        let Some(motion) = &wall.motion else { continue };
        let name = if wall.name.is_empty() { format!("wall{w}") } else { wall.name.clone() };
        let motion = match motion {
            sc::WallMotion::Translate { velocity, start, stop } => {
                PrescribedMotion::Translate { velocity: v(*velocity), start: *start, stop: *stop }
            }
            sc::WallMotion::Path { points } => {
                PrescribedMotion::Path { points: points.iter().map(|&(t, d)| (t, v(d))).collect() }
            }
        };
        scene.wall_motions.push(WallMotionSpec { wall: wall_index[&name], motion });
    }
    for p in &s.probes {
        let (name, kind) = match p {
            sc::Probe::Pressure { name, at } => (name, ProbeKind::Pressure(v(*at))),
            sc::Probe::Velocity { name, at } => (name, ProbeKind::Velocity(v(*at))),
            sc::Probe::WaterLevel { name, x } => (name, ProbeKind::WaterLevel(*x)),
            sc::Probe::Front { name, origin } => (name, ProbeKind::Front(*origin)),
            sc::Probe::Crater { name, x, half_width } => {
                (name, ProbeKind::Crater { x: *x, half_width: *half_width })
            }
            sc::Probe::MaxSpeed { name } => (name, ProbeKind::MaxSpeed),
            sc::Probe::PhaseEnergy { name } => (name, ProbeKind::PhaseEnergy),
            sc::Probe::WallForce { name, wall } => {
                let i = *wall_index
                    .get(wall)
                    .ok_or_else(|| BuildError::ProbeWallName { probe: name.clone(), wall: wall.clone() })?;
                (name, ProbeKind::WallForce(i))
            }
        };
        scene.probes.push(Probe { name: name.clone(), kind });
    }
    Ok(scene)
}
