//! Engine behaviour: conservation, determinism, the schedule a scene gets, 3D from the same
//! source.

use crate::common;

use glam::{DVec2, DVec3};
use terrasph::engine::*;

/// A closed water blob without walls or gravity, with a swirling and shearing start.
fn blob(model: water::ViscosityModel) -> Simulation<DVec2> {
    let dx = 0.02;
    let mut scene = Scene::<DVec2>::new("blob", dx);
    scene.gravity = DVec2::ZERO;
    let w = scene.add_material(
        "water",
        MaterialSpec::Water(WaterSpec {
            viscosity: 1e-2,
            viscosity_model: model,
            sound_speed: Some(20.0),
            alpha: 0.1,
            beta: 0.1,
            ..WaterSpec::default()
        }),
    );
    scene.add_box(w, DVec2::ZERO, DVec2::new(0.4, 0.3), DVec2::ZERO, false);
    for p in &mut scene.particles {
        let r = p.x - DVec2::new(0.2, 0.15);
        p.v = DVec2::new(-r.y, r.x) * 5.0 + DVec2::new(0.3 * (7.0 * p.x.y).sin(), 0.1);
    }
    scene.end_time = 0.05;
    scene.build().unwrap()
}

fn momentum(sim: &mut Simulation<DVec2>) -> (DVec2, f64) {
    let m = 1000.0 * 0.02 * 0.02;
    let ps = sim.particles();
    let p = ps.iter().fold(DVec2::ZERO, |a, p| a + p.v * m);
    let scale = ps.iter().map(|p| p.v.length() * m).sum();
    (p, scale)
}

#[test]
fn momentum_of_a_free_water_body_is_conserved_to_round_off() {
    for model in [water::ViscosityModel::Newtonian, water::ViscosityModel::Morris] {
        let mut sim = blob(model);
        let (p0, scale) = momentum(&mut sim);
        sim.run(|_| true).unwrap();
        assert!(sim.clock().step > 50);
        let (p1, _) = momentum(&mut sim);
        // The half-step velocity carries the momentum: Σ m v changes only by Σ m a = 0.
        let drift = (p1 - p0).length() / scale;
        assert!(drift < 1e-13, "{model:?}: momentum drift {drift:e} of Σ m|v|");
    }
}

fn final_state(threads: usize) -> Vec<(u64, [u64; 2], [u64; 2], u64)> {
    common::with_threads(threads, || {
        let mut sim = common::build("dam_break.ron", &["resolution.dx=0.0073", "time.max_steps=300"]);
        sim.run(|_| true).unwrap();
        sim.particles()
            .iter()
            .map(|p| {
                (
                    p.id,
                    [p.x.x.to_bits(), p.x.y.to_bits()],
                    [p.v.x.to_bits(), p.v.y.to_bits()],
                    p.rho.to_bits(),
                )
            })
            .collect()
    })
}

#[test]
fn runs_are_bit_identical_for_one_and_two_threads() {
    let a = final_state(1);
    let b = final_state(2);
    let c = final_state(2);
    assert_eq!(a.len(), b.len());
    assert!(a == b, "1 and 2 threads differ");
    assert!(b == c, "two runs on 2 threads differ");
}

#[test]
fn a_water_scene_schedules_only_what_it_needs() {
    let sim = common::build("dam_break.ron", &["resolution.dx=0.0146"]);
    let names = sim.system_names();
    let has = |s: &str| names.iter().any(|n| n.contains(s));
    assert_eq!(sim.plugins, vec!["core", "water", "walls"]);
    assert!(has("water_state") && has("extrapolate_wall_state") && has("pair_forces"));
    assert!(!has("soil") && !has("seepage"), "{names:?}");
    // inviscid water: the Eq. 23 pass is skipped; particle walls: no repulsive system
    assert!(!has("newtonian_stress") && !has("repulsive_walls"), "{names:?}");
    // the stages run in the documented order
    let pos = |s: &str| names.iter().position(|n| n.contains(s)).unwrap();
    assert!(pos("build_cache") < pos("water_state"));
    assert!(pos("water_state") < pos("extrapolate_wall_state"));
    assert!(pos("extrapolate_wall_state") < pos("pair_forces"));
    assert!(pos("pair_forces") < pos("write_back"));
    assert!(pos("write_back") < pos("choose_time_step"));
    assert!(pos("choose_time_step") < pos("leapfrog"));
    assert!(pos("leapfrog") < pos("advance_clock"));
    assert!(pos("leapfrog") < pos("write_frames"));

    // viscous water with repulsive walls gets the Eq. 23 pass and the ghost line instead
    let sim = common::build(
        "dam_break.ron",
        &["resolution.dx=0.0146", "materials.water.viscosity=1e-3", "walls.0.model=Repulsive()"],
    );
    let names = sim.system_names();
    let has = |s: &str| names.iter().any(|n| n.contains(s));
    assert!(has("newtonian_stress") && has("repulsive_walls") && !has("extrapolate_wall_state"), "{names:?}");
}

#[test]
fn three_dimensional_still_water_stays_still() {
    // The same source instantiated with DVec3: a box of water on a floor with side walls.
    let dx = 0.04;
    let mut scene = Scene::<DVec3>::new("box3d", dx);
    let w =
        scene.add_material("water", MaterialSpec::Water(WaterSpec { alpha: 0.05, ..WaterSpec::default() }));
    let (lx, ly, lz) = (0.32, 0.32, 0.32);
    scene.add_box(w, DVec3::ZERO, DVec3::new(lx, ly, lz), DVec3::ZERO, true);
    let mut points = Vec::new();
    let mut normals = Vec::new();
    let n = |l: f64| (l / dx).round() as i64;
    for i in -3..n(lx) + 3 {
        for j in -3..n(ly) + 3 {
            for k in -3..n(lz) + 3 {
                let p = DVec3::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx, (k as f64 + 0.5) * dx);
                let inside = (0..n(lx)).contains(&i) && (0..n(lz)).contains(&k) && j >= 0;
                if !inside {
                    points.push(p);
                    normals.push((DVec3::Y, 0.0));
                }
            }
        }
    }
    normals.clear();
    scene.particle_walls.push(ParticleWallSpec {
        name: "box".into(),
        points,
        normals,
        friction_angle: None,
        no_slip: false,
    });
    scene.end_time = 10.0;
    let mut sim = scene.build().unwrap();
    let vref = (9.81 * ly).sqrt();
    let speeds = |sim: &mut Simulation<DVec3>| {
        let ps = sim.particles();
        let w: Vec<_> = ps.iter().filter(|p| p.material.0 == 0).map(|p| p.v.length()).collect();
        let rms = (w.iter().map(|v| v * v).sum::<f64>() / w.len() as f64).sqrt();
        (w.iter().cloned().fold(0.0, f64::max), rms)
    };
    let mut worst: f64 = 0.0;
    for _ in 0..12 {
        for _ in 0..50 {
            sim.step().unwrap();
        }
        worst = worst.max(speeds(&mut sim).0);
    }
    // Measured: the top corners sag in the start-up transient (up to 2.9 % of sqrt(gH) at
    // 8 particles across), then settle (1 % after 600 steps, 0.3 s).
    let (vmax, vrms) = speeds(&mut sim);
    assert!(worst < 0.05 * vref, "3D still water reached {:.2} % of sqrt(gH)", 100.0 * worst / vref);
    assert!(
        vmax < 0.02 * vref,
        "3D still water moves at {:.2} % of sqrt(gH) after 600 steps",
        100.0 * vmax / vref
    );
    assert!(vrms < 0.005 * vref, "3D rms speed {:.2} % of sqrt(gH)", 100.0 * vrms / vref);
    let ps = sim.particles();
    let water: Vec<_> = ps.iter().filter(|p| p.material.0 == 0).collect();
    for p in &water {
        assert!(
            p.x.x > 0.0 && p.x.x < lx && p.x.z > 0.0 && p.x.z < lz && p.x.y > 0.0,
            "particle through a wall at {:?}",
            p.x
        );
    }
    // bottom pressure near rho g H
    let bottom: Vec<_> = water.iter().filter(|p| p.x.y < dx).collect();
    let pb = bottom.iter().map(|p| p.p).sum::<f64>() / bottom.len() as f64;
    let expect = 1000.0 * 9.81 * (ly - 0.5 * dx);
    assert!((pb - expect).abs() < 0.05 * 1000.0 * 9.81 * ly, "bottom pressure {pb} Pa, expected {expect} Pa");
}

#[test]
fn an_inclined_wall_holds_water() {
    // Walls are polylines at any angle: water against a 45° wall for 0.5 s.
    let text = r#"(
        version: 1,
        name: "inclined",
        resolution: (dx: 0.025),
        time: (end: 0.5),
        materials: { "water": Water(density: 1000.0, viscosity: 1.0e-3, alpha: 0.05) },
        bodies: [ (material: "water", shape: Polygon(points: [(0.0, 0.0), (0.5, 0.0), (0.5, 0.5), (-0.5, 0.5)])) ],
        walls: [ (name: "tank", points: [(-0.7, 0.7), (0.0, 0.0), (0.5, 0.0), (0.5, 0.7)]) ],
        output: (every: 0.1),
    )"#;
    let s = terrasph::scenario::load_str(text, "inclined.ron", &[]).unwrap();
    let mut sim = from_scenario::scene_from_scenario(&s).unwrap().build().unwrap();
    sim.run(|_| true).unwrap();
    let ps = sim.particles();
    for p in ps.iter().filter(|p| p.material.0 == 0) {
        // distance to the 45° wall line y = −x is (x + y)/√2; to the floor y; to the right wall 0.5 − x
        assert!(
            p.x.x + p.x.y > 0.0 && p.x.y > 0.0 && p.x.x < 0.5,
            "particle {} through a wall at {:?}",
            p.id,
            p.x
        );
    }
}

#[test]
fn density_diffusion_smooths_density_noise() {
    // A free blob without gravity, stirred: density fluctuations are smaller with δ = 0.1.
    let spread = |delta: f64| {
        let dx = 0.02;
        let mut scene = Scene::<DVec2>::new("blob", dx);
        scene.gravity = DVec2::ZERO;
        scene.density_diffusion = delta;
        let w = scene.add_material(
            "water",
            MaterialSpec::Water(WaterSpec { sound_speed: Some(20.0), alpha: 0.0, ..WaterSpec::default() }),
        );
        scene.add_box(w, DVec2::ZERO, DVec2::new(0.4, 0.4), DVec2::ZERO, false);
        for p in &mut scene.particles {
            p.v = DVec2::new((31.0 * p.x.y).sin(), (37.0 * p.x.x).cos()) * 0.5;
        }
        scene.max_steps = Some(200);
        scene.end_time = 10.0;
        let mut sim = scene.build().unwrap();
        sim.run(|_| true).unwrap();
        let ps = sim.particles();
        let inner: Vec<f64> =
            ps.iter().filter(|p| (p.x - DVec2::splat(0.2)).length() < 0.1).map(|p| p.rho).collect();
        let mean = inner.iter().sum::<f64>() / inner.len() as f64;
        (inner.iter().map(|r| (r - mean) * (r - mean)).sum::<f64>() / inner.len() as f64).sqrt()
    };
    let (plain, diffused) = (spread(0.0), spread(0.1));
    eprintln!("density spread: {plain:.3} kg/m^3 without, {diffused:.3} with delta = 0.1");
    assert!(diffused < 0.7 * plain, "density diffusion did not smooth: {diffused} vs {plain}");
}
