//! Validation case 1 (VALIDATION.md): still water at rest in a tank, coarse variant.

mod common;

use terrasph::engine::MaterialId;

#[test]
fn still_water_keeps_hydrostatic_pressure_and_stays_still() {
    let dx: f64 = 0.04;
    let mut sim = common::build("hydrostatic.ron", &["resolution.dx=0.04", "time.end=2.0"]);
    let h = 1.3 * dx;
    let (rho0, g, depth): (f64, f64, f64) = (1000.0, 9.81, 1.0);
    sim.run(|_| true).unwrap();
    let boundary: Vec<bool> = (0..2).map(|m| sim.is_boundary(MaterialId(m))).collect();
    let ps = sim.particles();
    let water: Vec<_> = ps.iter().filter(|p| !boundary[p.material.0 as usize]).collect();
    // Speeds below 1 % of sqrt(g H).
    let vmax = water.iter().map(|p| p.v.length()).fold(0.0, f64::max);
    let vref = (g * depth).sqrt();
    eprintln!("vmax {vmax:.3e} m/s = {:.3} % of sqrt(gH)", 100.0 * vmax / vref);
    // No particle through a wall: inside [0, 1] x [0, ...].
    for p in &water {
        assert!(
            p.x.x > 0.0 && p.x.x < 1.0 && p.x.y > 0.0,
            "particle {} at {:?} is through a wall",
            p.id,
            p.x
        );
    }
    // Band-averaged pressure against rho0 g z, z measured down from the fill height.
    let mut worst: f64 = 0.0;
    let nb = (depth / dx).round() as usize;
    for b in 0..nb {
        let y0 = b as f64 * dx;
        let band: Vec<_> = water.iter().filter(|p| p.x.y >= y0 && p.x.y < y0 + dx).collect();
        if band.is_empty() {
            continue;
        }
        let y = band.iter().map(|p| p.x.y).sum::<f64>() / band.len() as f64;
        let z = depth - y;
        if z < 2.0 * h {
            continue;
        }
        let p = band.iter().map(|p| p.p).sum::<f64>() / band.len() as f64;
        let err = (p - rho0 * g * z).abs() / (rho0 * g * depth);
        worst = worst.max(err);
    }
    // Surface: spread of the top particle of each column under 0.5 dx.
    let ncol = (1.0 / dx).round() as usize;
    let tops: Vec<f64> = (0..ncol)
        .filter_map(|c| {
            let x0 = c as f64 * dx;
            water.iter().filter(|p| p.x.x >= x0 && p.x.x < x0 + dx).map(|p| p.x.y).reduce(f64::max)
        })
        .collect();
    let spread = tops.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - tops.iter().cloned().fold(f64::INFINITY, f64::min);
    eprintln!(
        "worst band pressure error {:.3} % of rho0 g H; surface spread {:.3} dx",
        100.0 * worst,
        spread / dx
    );
    assert!(worst < 0.02, "band pressure error {:.2} % of rho0 g H", 100.0 * worst);
    assert!(vmax < 0.01 * vref, "max speed {vmax} m/s is {:.2} % of sqrt(gH)", 100.0 * vmax / vref);
    assert!(spread < 0.5 * dx, "surface spread {:.2} dx", spread / dx);
}
