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
