//! Validation case 3 (docs/validation-plan.md): Poiseuille flow (Morris, Fox & Zhu 1997).
//! The steady profile u(y) = F/(2ν) y (L − y) must hold within 5 % of its maximum at every y.

use crate::common;

use terrasph::engine::MaterialId;

fn profile_error(sets: &[&str]) -> (f64, f64) {
    let mut sim = common::build("poiseuille.ron", sets);
    sim.run(|_| true).unwrap();
    let (f, nu, l) = (2.0e-4, 1.0e-6, 1.0e-3);
    let umax = f / (2.0 * nu) * (l / 2.0) * (l / 2.0);
    let wall = sim.is_boundary(MaterialId(1));
    let ps = sim.particles();
    let mut worst: f64 = 0.0;
    for p in ps.iter().filter(|p| p.material.0 == 0) {
        let y = p.x.y;
        let u = f / (2.0 * nu) * y * (l - y);
        worst = worst.max((p.v.x - u).abs() / umax);
        assert!(p.v.y.abs() < 0.05 * umax, "transverse speed {} at y = {y}", p.v.y);
    }
    assert!(wall);
    (worst, umax)
}

#[test]
fn poiseuille_profile_within_5_percent_of_the_maximum() {
    let (worst, umax) = profile_error(&["resolution.dx=5e-5", "time.end=1.0"]);
    eprintln!("worst profile error {:.2} % of u_max = {umax:.3e} m/s", 100.0 * worst);
    assert!(worst < 0.05, "profile error {:.2} % of the maximum", 100.0 * worst);
}
