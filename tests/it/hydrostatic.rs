//! Validation case 1 (docs/validation-plan.md): still water at rest in a tank, coarse variant.
//! The measures are those of the full variant (`terrasph validate hydrostatic`), shared from
//! `terrasph_validation::hydrostatic`.

use crate::common;

use terrasph_validation::hydrostatic::Tank;

#[test]
fn still_water_keeps_hydrostatic_pressure_and_stays_still() {
    let dx: f64 = 0.04;
    // the same run as `integrators::each_integrator_keeps_still_water_still`'s leap-frog one
    // (leap-frog is the default), computed once for both
    let (m, _) = common::coarse_still_water("LeapFrog");
    let tank = Tank::CASE_1;
    assert_eq!(m.dx, dx);
    // Speeds below 1 % of sqrt(g H).
    let vmax = m.max_speed;
    let vref = tank.speed_scale();
    eprintln!("vmax {vmax:.3e} m/s = {:.3} % of sqrt(gH)", 100.0 * vmax / vref);
    // No particle through a wall: inside [0, 1] x [0, ...].
    if let Some((id, x)) = m.through_walls.first() {
        panic!("particle {id} at {x:?} is through a wall ({} in all)", m.through_walls.len());
    }
    // Band-averaged pressure against rho0 g z (bands with z >= 2h, z measured down from the
    // fill height); surface: spread of the top particle of each column.
    let (worst, spread) = (m.band_error, m.surface_spread);
    eprintln!(
        "worst band pressure error {:.3} % of rho0 g H; surface spread {:.3} dx",
        100.0 * worst,
        spread / dx
    );
    assert!(worst < 0.02, "band pressure error {:.2} % of rho0 g H", 100.0 * worst);
    assert!(vmax < 0.01 * vref, "max speed {vmax} m/s is {:.2} % of sqrt(gH)", 100.0 * vmax / vref);
    assert!(spread < 0.5 * dx, "surface spread {:.2} dx", spread / dx);
}

/// The kernel water-level gauge (`method: Kernel`) in 2D: on the coarse still water (dx =
/// 4 cm, 1 m deep, to 0.5 s), on a lattice column (x = 0.5 m lies between the columns at 0.48
/// and 0.52; 0.54 is one) it reads the depth within 0.1 dx from the start to the end
/// (measured 2026-12-24: worst 0.017 dx on both), and the `Top` gauge on the same line within
/// dx/2. On the column next to a wall it reads low, since the wall's particles are not in its
/// sum and the kernel is cut there: measured worst 0.37 dx, asserted within dx/2.
#[test]
fn a_kernel_water_level_gauge_reads_the_depth_of_still_water_in_2d() {
    let probes = "probes: [WaterLevel(name: \"between\", x: 0.5, method: Kernel), \
                  WaterLevel(name: \"on\", x: 0.54, method: Kernel), \
                  WaterLevel(name: \"wall\", x: 0.02, method: Kernel), \
                  WaterLevel(name: \"top\", x: 0.5)],";
    let s = common::load_with_probes("hydrostatic.ron", probes, &["resolution.dx=0.04", "time.end=0.5"]);
    let mut sim = terrasph::engine::from_scenario::scene_from_scenario(&s).unwrap().build().unwrap();
    sim.record_probes(0.05);
    sim.run(|_| true).unwrap();
    let (depth, dx) = (1.0, 0.04);
    let rows = sim.probe_history();
    assert!(rows.len() >= 10, "{} rows", rows.len());
    for (k, name, tol) in [(1, "between", 0.1), (2, "on", 0.1), (3, "wall", 0.5), (4, "top", 0.5)] {
        let worst = rows
            .iter()
            .map(|r| (r[k] - depth) / dx)
            .fold(0.0, |a: f64, e| if e.is_nan() { f64::INFINITY } else { a.max(e.abs()) });
        eprintln!("2D gauge {name}: at 0.5 s {:.4} m, worst |h - H| {worst:.4} dx", rows.last().unwrap()[k]);
        assert!(worst <= tol, "{name}: worst |h - H| {worst} dx");
    }
}
