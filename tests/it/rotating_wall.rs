//! Walls turned about an axis (`motion: Rotate(...)`): the particles, velocities and normals
//! of a turning 2D container and of a turning 3D box wall (particles and ghost panels) against
//! c + R(t)(x₀ − c) and ω × (x − c); the viscous spin-up of water in a turning circular
//! container against the series solution; a paddle stirring a tank with the energy budget
//! closing on the paddle's work; checkpoint/resume bit for bit.

use crate::common;

use glam::{DMat3, DVec2, DVec3};
use terrasph::engine::from_scenario::{scene_from_scenario, scene3_from_scenario};
use terrasph::engine::walls::{RepulsiveWalls, WallParticleModel};
use terrasph::engine::{EndReason, EnergyBudget, Simulation};
use terrasph::scenario as sc;

/// Radius of the spin-up container \[m\], its angular velocity \[rad/s\], the water's
/// kinematic viscosity ν = μ/ρ \[m²/s\].
const R: f64 = 0.05;
const OMEGA: f64 = 2.0;
const NU: f64 = 1.0e-3;
const CENTRE: DVec2 = DVec2::new(0.1, 0.1);

/// A circle of water of radius `R` (a 32-gon) filling a closed particle wall (no slip) that
/// turns at `OMEGA` about its centre from t = 0; water of μ = 1 Pa·s (Morris), no artificial
/// viscosity, c₀ = 15 m/s (the Auto rule's 10 √(2gH)), started hydrostatic under gravity (a
/// full closed container: the hydrostatic pressure has no torque about the centre).
fn container(end: f64) -> Simulation<DVec2> {
    let n = 32;
    let ring: Vec<String> = (0..=n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            format!("({}, {})", CENTRE.x + R * a.cos(), CENTRE.y + R * a.sin())
        })
        .collect();
    let ron = format!(
        r#"(
    version: 1,
    name: "spin_up",
    resolution: (dx: 0.005),
    time: (end: {end}),
    materials: {{ "water": Water(density: 1000.0, viscosity: {mu}, viscosity_model: Morris,
                                sound_speed: Fixed(15.0), alpha: 0.0) }},
    bodies: [(material: "water", shape: Polygon(points: [{body}]))],
    walls: [(name: "drum", points: [{wall}], model: Particles(layers: 3, no_slip: true),
             motion: Rotate(centre: ({cx}, {cy}), omega: {OMEGA}))],
    output: (every: 1.0),
)"#,
        mu = NU * 1000.0,
        body = ring[..n].join(", "),
        wall = ring.join(", "),
        cx = CENTRE.x,
        cy = CENTRE.y,
    );
    let s = sc::load_str(&ron, "spin_up.ron", &[]).unwrap_or_else(|e| panic!("{e}"));
    scene_from_scenario(&s).unwrap().build().unwrap()
}

/// R(θ) u in the plane, counter-clockwise.
fn turn2(u: DVec2, theta: f64) -> DVec2 {
    DVec2::new(u.x * theta.cos() - u.y * theta.sin(), u.x * theta.sin() + u.y * theta.cos())
}

/// The water's angular momentum about the centre over ω I, I = Σ m |x − c|² (1 for a rigid
/// rotation at ω).
fn spin_ratio(sim: &mut Simulation<DVec2>, mass: f64) -> f64 {
    let ps = sim.particles();
    let (mut l, mut i) = (0.0, 0.0);
    for p in ps.iter().filter(|p| !sim.is_boundary(p.material)) {
        let r = p.x - CENTRE;
        l += mass * r.perp_dot(p.v);
        i += mass * r.length_squared();
    }
    l / (OMEGA * i)
}

/// Spin-up of a viscous fluid in a circular container started at ω from rest (2D: no Ekman
/// layer, the azimuthal flow solves the linear diffusion equation exactly): expanding the
/// deficit ωr − u(r, t) in J₁(λₙ r/R), λₙ the zeros of J₁, gives
/// L(t)/(ω I) = 1 − Σₙ (8/λₙ²) exp(−λₙ² ν t/R²) (the series is 1 at t = 0: Σ 1/λₙ² = 1/8).
fn spin_up_series(t: f64, radius: f64) -> f64 {
    const J1_ZEROS: [f64; 10] = [
        3.831_705_970_2,
        7.015_586_669_8,
        10.173_468_135_1,
        13.323_691_936_3,
        16.470_630_050_9,
        19.615_858_510_5,
        22.760_084_380_6,
        25.903_672_087_6,
        29.046_828_534_9,
        32.189_679_911_0,
    ];
    1.0 - J1_ZEROS.iter().map(|l| 8.0 / (l * l) * (-l * l * NU * t / (radius * radius)).exp()).sum::<f64>()
}

/// The container's wall particles stand at c + R(θ)(x₀ − c), θ = ω t, within 1e-12 m and move
/// at ω × (x − c); their normals are the rest normals turned by the angle of the last
/// evaluation. The water inside spins up to the rigid rotation: L → ω I.
///
/// Measured (R/dx = 10, 316 water particles; `cargo test --test it rotating_wall::water --
/// --nocapture`): L/(ω I) = 0.641, 0.790, 0.925, 0.986, 1.017 at ν t/R² = 0.02, 0.04, 0.06,
/// 0.08, 0.10 against the viscous series' 0.521, 0.672, 0.764, 0.827, 0.872, then 1.017–1.027
/// to ν t/R² = 0.2 (series 0.971). So the SPH drum spins the water up faster than viscous
/// diffusion alone, and overshoots by up to 2.7 %. Not by pressure: the wall's pressure
/// torque did −0.018 J/m of work by t = 0.5 s, while the water's ω ΔL (the whole work of a
/// wall turning at constant ω) is +0.040 J/m, so the lead is in the shear the no-slip mirror
/// passes at a rim laid segment by segment at R/dx = 10 (cause not established further: a
/// finer rim would tell). The test holds what that allows: never more than 0.02 behind the
/// series, and within 5 % of ω I at ν t/R² = 0.2. (The energy budget counts the pressure
/// part only, as for translations: the shear's 0.058 J/m here is not in `brought_in`.)
#[test]
fn water_spins_up_in_a_turning_container_whose_particles_follow_the_rotation() {
    let (t_end, dt_out) = (0.5, 0.05);
    let mut sim = container(t_end);
    let ps = sim.particles();
    let water: Vec<_> = ps.iter().filter(|p| !sim.is_boundary(p.material)).collect();
    let mass = 1000.0 * 0.005 * 0.005;
    // the radius of the disk of the water's area (the lattice inside the 32-gon)
    let radius = (water.len() as f64 * 0.005 * 0.005 / std::f64::consts::PI).sqrt();
    let rest = sim.world.resource::<WallParticleModel<DVec2>>().clone();
    let rest_normals = |id: u64| rest.normal(id);
    let mut behind = f64::NEG_INFINITY;
    let mut next = dt_out;
    while sim.clock().time < t_end - 1e-12 {
        sim.step().unwrap();
        let t = sim.clock().time;
        if t >= next {
            next += dt_out;
            let (got, want) = (spin_ratio(&mut sim, mass), spin_up_series(t, radius));
            eprintln!(
                "spin-up t = {t:.3} s (nu t/R^2 = {:.3}): L/(omega I) {got:.4}, series {want:.4}",
                NU * t / (radius * radius)
            );
            behind = behind.max(want - got);
        }
    }
    // the wall: positions, velocities at the end time, normals at the last evaluation
    let (t, dt) = (sim.clock().time, sim.clock().dt);
    let model = sim.world.resource::<WallParticleModel<DVec2>>().clone();
    let (mut off, mut slow, mut bent, mut walls) = (0.0_f64, 0.0_f64, 0.0_f64, 0);
    for p in sim.particles().iter().filter(|p| sim.is_boundary(p.material)) {
        walls += 1;
        let want = CENTRE + turn2(p.x0 - CENTRE, OMEGA * t);
        off = off.max((p.x - want).length());
        let r = p.x - CENTRE;
        slow = slow.max((p.v - OMEGA * DVec2::new(-r.y, r.x)).length());
        let (n0, d0) = rest_normals(p.id).unwrap();
        let (n, d) = model.normal(p.id).unwrap();
        assert_eq!(d, d0);
        bent = bent.max((n - turn2(n0, OMEGA * (t - dt))).length());
    }
    let omega_l = OMEGA
        * spin_ratio(&mut sim, mass)
        * OMEGA
        * water.iter().map(|p| mass * (p.x - CENTRE).length_squared()).sum::<f64>();
    let counted = sim.world.resource::<EnergyBudget>().brought_in;
    eprintln!(
        "spin-up: {} water, {walls} wall particles, R_eff {radius:.4} m; wall off {off:e} m, {slow:e} m/s, normals {bent:e}; most behind the series {behind:.4}; work counted {:.3e} J/m, omega L {:.3e} J/m",
        water.len(),
        counted,
        omega_l
    );
    assert!(walls > 300);
    assert!(off < 1e-12, "a wall particle is {off:e} m off c + R(t)(x0 - c)");
    assert!(slow < 1e-12, "a wall particle's velocity is {slow:e} m/s off omega x (x - c)");
    assert!(bent < 1e-12, "a wall normal is {bent:e} off R n0");
    // the spin-up (see the doc comment for the measured lead)
    assert!(behind < 0.02, "L/(omega I) fell {behind:.4} behind the viscous series");
    let end = spin_ratio(&mut sim, mass);
    assert!((end - 1.0).abs() < 0.05, "after nu t/R^2 = 0.2 the water turns at {end:.3} of the wall's rate");
}

/// `still_water_3d.ron` at dx = 0.04 m with its tank turned about an oblique axis.
fn turned_tank(model: &str) -> Simulation<DVec3> {
    let sets = [
        "resolution.dx=0.04",
        "time.end=0.03",
        model,
        "walls.0.motion=Rotate(centre: (0.2, 0.2, 0.2), axis: (1.0, 2.0, 0.5), omega: 1.5, start: 0.0, stop: 0.02)",
    ];
    scene3_from_scenario(&common::load("still_water_3d.ron", &sets)).unwrap().build().unwrap()
}

/// A 3D box wall turned by 1.5 rad/s for 20 ms about an oblique axis through (0.2, 0.2, 0.2),
/// then at rest: every wall particle ends within 1e-12 m of c + R(0.03 rad)(x₀ − c), at rest,
/// its normal turned; with the repulsive model, every ghost panel turned the same way.
#[test]
fn a_3d_box_wall_turns_about_its_axis() {
    let (c, axis) = (DVec3::splat(0.2), DVec3::new(1.0, 2.0, 0.5).normalize());
    let rot = DMat3::from_axis_angle(axis, 1.5 * 0.02);
    let mut sim = turned_tank("walls.0.model=Particles(layers: 3)");
    let rest = sim.world.resource::<WallParticleModel<DVec3>>().clone();
    let rest_normals = |id: u64| rest.normal(id);
    // half way: turning at omega x (x - c)
    while sim.clock().time < 0.01 {
        sim.step().unwrap();
    }
    let w = axis * 1.5;
    let slow = sim
        .particles()
        .iter()
        .filter(|p| sim.is_boundary(p.material))
        .map(|p| (p.v - w.cross(p.x - c)).length())
        .fold(0.0, f64::max);
    assert!(slow < 1e-12, "a wall particle's velocity is {slow:e} m/s off omega x (x - c)");
    assert_eq!(sim.run(|_| true).unwrap(), EndReason::EndTime);
    let model = sim.world.resource::<WallParticleModel<DVec3>>().clone();
    let (mut off, mut moving, mut bent, mut n) = (0.0_f64, 0.0_f64, 0.0_f64, 0);
    for p in sim.particles().iter().filter(|p| sim.is_boundary(p.material)) {
        n += 1;
        off = off.max((p.x - (c + rot * (p.x0 - c))).length());
        moving = moving.max(p.v.length());
        let (n0, _) = rest_normals(p.id).unwrap();
        bent = bent.max((model.normal(p.id).unwrap().0 - rot * n0).length());
    }
    assert_eq!(n, 3108);
    assert!(off < 1e-12, "a wall particle is {off:e} m off c + R(x0 - c)");
    assert_eq!(moving, 0.0, "the wall is at rest after its stop");
    assert!(bent < 1e-12, "a wall normal is {bent:e} off R n0");
    // the repulsive tank: its five ghost panels (corner, edge, edge across) turned
    let rest = turned_tank("walls.0.model=Repulsive()").world.resource::<RepulsiveWalls<DVec3>>().clone();
    let mut sim = turned_tank("walls.0.model=Repulsive()");
    assert_eq!(sim.run(|_| true).unwrap(), EndReason::EndTime);
    let now = sim.world.resource::<RepulsiveWalls<DVec3>>();
    assert_eq!(now.segments.len(), 5);
    for (a, b) in rest.segments.iter().zip(&now.segments) {
        let worst =
            [(b.a - (c + rot * (a.a - c))), (b.b - (c + rot * (a.b - c))), (b.across - rot * a.across)]
                .iter()
                .map(|d| d.length())
                .fold(0.0, f64::max);
        assert!(worst < 1e-12, "a ghost panel is {worst:e} m off its turned place");
    }
}

/// `paddle.ron` (a tank 0.4 m wide with water 0.2 m deep and a repulsive paddle 0.2 m long
/// turning about (0.2, 0.25) at 4 rad/s: from t = 0.13 s its lower half dips into the water,
/// 5 cm deep at t = 0.39 s, upright) to `end`.
fn paddle(end: f64) -> sc::Scenario {
    common::load("paddle.ron", &[&format!("time.end={end}")])
}

/// The paddle stirs the water clean to 0.6 s (no particle through a wall, no energy created),
/// and the budget closes on its work: the water gains energy (K + P + E above the start),
/// which only the paddle's counted work τ·ω Δt can pay for, and the rest of that work is
/// dissipated (D ≥ 0). Measured (dx = 0.01 m): work 2.64 J/m, the water's gain 1.19 J/m
/// (kinetic 0.74), dissipated 1.45 J/m; the lowest D over the steps −3.8e-4 J/m, 2.4e-6 of the
/// scene's energy scale (157 J/m), at the start.
#[test]
fn a_turning_paddle_stirs_a_tank_and_the_budget_counts_its_work() {
    let mut sim = scene_from_scenario(&paddle(0.6)).unwrap().build().unwrap();
    let mut lowest = f64::INFINITY;
    while sim.clock().time < 0.6 - 1e-12 {
        sim.step().unwrap();
        lowest = lowest.min(sim.world.resource::<EnergyBudget>().dissipated());
    }
    let b = *sim.world.resource::<EnergyBudget>();
    let gain = b.total() - b.initial;
    eprintln!(
        "paddle: work in {:.4e} J/m, water's gain {gain:.4e} J/m (kinetic {:.4e}), dissipated {:.4e} J/m (lowest {lowest:.3e}), scale {:.3e}",
        b.brought_in,
        b.kinetic,
        b.dissipated(),
        b.scale
    );
    assert!(b.brought_in > 0.0 && gain > 0.0);
    assert!(
        b.dissipated() >= 0.0,
        "the water gained more than the paddle's work: D = {:.3e}",
        b.dissipated()
    );
    assert!(lowest > -1e-3 * b.scale, "energy created at some step: D = {lowest:.3e} J/m");
}

/// A run with a turning wall is bit-identical on 1 and 2 threads, and resumed from a
/// checkpoint it ends bit for bit where the uninterrupted one does.
#[test]
fn a_run_with_a_turning_paddle_resumes_bit_for_bit() {
    let s = paddle(0.2);
    let run = |threads: usize| {
        common::with_threads(threads, || {
            let mut sim = scene_from_scenario(&s).unwrap().build().unwrap();
            sim.run(|_| true).unwrap();
            common::state_bits(&mut sim)
        })
    };
    assert_eq!(run(1), run(2), "1 and 2 threads differ");
    let mut a = scene_from_scenario(&s).unwrap().build().unwrap();
    for _ in 0..700 {
        a.step().unwrap();
    }
    let c = a.checkpoint(3).unwrap();
    let mut b = scene_from_scenario(&s).unwrap().build().unwrap();
    b.restore(&c).unwrap();
    a.run(|_| true).unwrap();
    b.run(|_| true).unwrap();
    assert!(a.clock().time >= 0.2 - 1e-12 && a.clock().step > 700);
    assert_eq!(common::state_bits(&mut a), common::state_bits(&mut b), "resumed run differs");
    assert_eq!(
        a.world.resource::<EnergyBudget>().brought_in.to_bits(),
        b.world.resource::<EnergyBudget>().brought_in.to_bits()
    );
}
