//! The time-integrator knob (`numerics.integrator`): the paper's leap-frog and the symplectic
//! position-Verlet predictor–corrector (Leimkuhler, Reich & Skeel 1996; Domínguez et al. 2022).
//! Each runs the coarse still water and dam break stably; the symplectic scheme is second
//! order in time on the full SPH system, and bit-identical on 1 and 2 threads.

use crate::common;

use glam::DVec2;
use terrasph_validation::hydrostatic::Tank;

const INTEGRATORS: [&str; 2] = ["LeapFrog", "Symplectic"];

#[test]
fn each_integrator_keeps_still_water_still() {
    let dx: f64 = 0.04;
    for integ in INTEGRATORS {
        let (m, steps) = common::coarse_still_water(integ);
        let tank = Tank::CASE_1;
        let vref = tank.speed_scale();
        eprintln!(
            "{integ}: {} steps, band error {:.3} %, vmax {:.3} % of sqrt(gH), surface spread {:.3} dx",
            steps,
            100.0 * m.band_error,
            100.0 * m.max_speed / vref,
            m.surface_spread / dx
        );
        assert!(m.through_walls.is_empty(), "{integ}: particles through the walls");
        assert!(m.band_error < 0.02, "{integ}: band pressure error {:.2} %", 100.0 * m.band_error);
        assert!(m.max_speed < 0.01 * vref, "{integ}: max speed {} m/s", m.max_speed);
        assert!(m.surface_spread < 0.5 * dx, "{integ}: surface spread {:.2} dx", m.surface_spread / dx);
    }
}

/// Front Z = x/L at T = 1, 1.5, 2, 2.5 of the coarse dam break (L/dx = 20).
fn fronts(integ: &str) -> Vec<f64> {
    let l: f64 = 0.146;
    let ts = (2.0 * 9.81 / l).sqrt();
    let mut sim = common::build(
        "dam_break.ron",
        &["resolution.dx=0.0073", &format!("time.end={}", 2.6 / ts), &format!("numerics.integrator={integ}")],
    );
    sim.record_probes(0.01 / ts);
    sim.run(|_| true).unwrap();
    let s: Vec<(f64, f64)> = sim.probe_history().iter().map(|r| (r[0] * ts, r[1] / l)).collect();
    [1.0, 1.5, 2.0, 2.5].iter().map(|&t| terrasph_validation::data::interp(&s, t).unwrap()).collect()
}

#[test]
fn each_integrator_runs_the_coarse_dam_break_ahead_of_the_experiment() {
    // Koshizuka & Oka at T = 1, 1.5, 2, 2.5 (validation/data, interpolated)
    let path = terrasph_validation::data_path("dam_break_front_koshizuka_oka.csv");
    let ko = terrasph_validation::data::read_series(&path).unwrap().points;
    for integ in INTEGRATORS {
        let z = fronts(integ);
        for (k, &t) in [1.0, 1.5, 2.0, 2.5].iter().enumerate() {
            let zk = terrasph_validation::data::interp(&ko, t).unwrap();
            eprintln!("{integ}: T = {t}: Z = {:.3}, K&O {zk:.3}, ratio {:.3}", z[k], z[k] / zk);
            assert!(z[k] >= zk && z[k] <= 1.25 * zk, "{integ}: T = {t}: Z = {} (K&O {zk})", z[k]);
        }
    }
}

/// Positions of every moving particle of the coarse dam break (L/dx = 10) after `steps` steps
/// of the fixed step `dt`.
fn positions(integ: &str, dt: f64, steps: u64) -> Vec<DVec2> {
    let mut sim = common::build(
        "dam_break.ron",
        &[
            "resolution.dx=0.0146",
            "time.end=1.0",
            &format!("time.dt_fixed={dt}"),
            &format!("time.max_steps={steps}"),
            &format!("numerics.integrator={integ}"),
        ],
    );
    sim.run(|_| true).unwrap();
    sim.particles().into_iter().filter(|p| !sim.is_boundary(p.material)).map(|p| p.x).collect()
}

fn max_distance(a: &[DVec2], b: &[DVec2]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (*x - *y).length()).fold(0.0, f64::max)
}

#[test]
fn symplectic_is_second_order_in_time_on_the_dam_break() {
    // t = 0.04 s of the collapse at Δt = 1e-4, 5e-5, 2.5e-5 s; self-convergence of positions
    let (dt, t): (f64, f64) = (1.0e-4, 0.04);
    let mut orders = Vec::new();
    for integ in INTEGRATORS {
        let n = (t / dt).round() as u64;
        let x1 = positions(integ, dt, n);
        let x2 = positions(integ, dt / 2.0, 2 * n);
        let x4 = positions(integ, dt / 4.0, 4 * n);
        let (e1, e2) = (max_distance(&x1, &x2), max_distance(&x2, &x4));
        let p = (e1 / e2).log2();
        eprintln!("{integ}: |x(Δt) − x(Δt/2)| = {e1:.3e} m, |x(Δt/2) − x(Δt/4)| = {e2:.3e} m, order {p:.2}");
        orders.push(p);
    }
    assert!((orders[1] - 2.0).abs() < 0.25, "symplectic order {}", orders[1]);
}

#[test]
fn symplectic_is_bit_identical_on_one_and_two_threads() {
    let run = || {
        let mut sim = common::build(
            "dam_break.ron",
            &["resolution.dx=0.0146", "time.end=0.05", "numerics.integrator=Symplectic"],
        );
        sim.run(|_| true).unwrap();
        sim.particles().iter().map(|p| (p.x, p.v, p.rho)).collect::<Vec<_>>()
    };
    let one = common::with_threads(1, run);
    let two = common::with_threads(2, run);
    assert!(!one.is_empty());
    assert!(one == two, "the symplectic run differs between 1 and 2 threads");
}

#[test]
fn the_symplectic_scheme_takes_two_evaluations_per_step() {
    let sim = common::build("dam_break.ron", &["resolution.dx=0.0146", "numerics.integrator=Symplectic"]);
    let names = sim.system_names();
    assert!(names.iter().any(|n| n.contains("symplectic")), "{names:?}");
    assert!(!names.iter().any(|n| n.contains("leapfrog")), "{names:?}");
    assert_eq!(
        sim.world.resource::<terrasph::engine::StepStage>(),
        &terrasph::engine::StepStage { current: 0, count: 2 }
    );
}
