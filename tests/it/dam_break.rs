//! Validation case 2 (docs/validation-plan.md): dam break, coarse variant (L/dx = 30; set LDX to change).
//! At L/dx = 20 the front lags Koshizuka & Oka by up to 0.4 % for T < 0.75 (it starts half a
//! spacing behind the column edge), so the coarse test runs at 30.
//! The front must lie between the Koshizuka & Oka (1996) value and 25 % above it for
//! 0.7 ≤ T ≤ 2.5 (SPH runs ahead of the experiment; docs/validation-plan.md explains why).

use crate::common;

/// Read a (T, Z) series from `validation/data/`.
fn series(file: &str) -> Vec<(f64, f64)> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/data").join(file);
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('T'))
        .map(|l| {
            let mut it = l.split(',').map(|v| v.trim().parse::<f64>().unwrap());
            (it.next().unwrap(), it.next().unwrap())
        })
        .collect()
}

/// Linear interpolation in a sorted series.
fn interp(s: &[(f64, f64)], t: f64) -> f64 {
    let k = s.iter().position(|p| p.0 >= t).unwrap();
    let (a, b) = (s[k - 1], s[k]);
    a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
}

#[test]
fn dam_break_front_is_between_koshizuka_oka_and_25_percent_ahead() {
    let l: f64 = 0.146;
    let dx = l / std::env::var("LDX").map(|v| v.parse::<f64>().unwrap()).unwrap_or(30.0);
    let tscale = (2.0 * 9.81 / l).sqrt();
    let t_end = 2.6 / tscale;
    let mut sim =
        common::build("dam_break.ron", &[&format!("resolution.dx={dx}"), &format!("time.end={t_end}")]);
    sim.record_probes(0.02 / tscale);
    sim.run(|_| true).unwrap();
    let ko = series("dam_break_front_koshizuka_oka.csv");
    // probe row: t, front, h_gate, p_right_wall, tank_fx, tank_fy
    let mut checked = 0;
    let mut failures = Vec::new();
    for row in sim.probe_history() {
        let t = row[0] * tscale;
        if !(0.7..=2.5).contains(&t) {
            continue;
        }
        let z = row[1] / l;
        let z_ko = interp(&ko, t);
        eprintln!("T = {t:.2}: Z = {z:.3}, K&O {z_ko:.3}, ratio {:.3}", z / z_ko);
        if !(z >= z_ko && z <= 1.25 * z_ko) {
            failures.push(format!("T = {t:.2}: front Z = {z:.3} outside [{z_ko:.3}, {:.3}]", 1.25 * z_ko));
        }
        checked += 1;
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(checked >= 50, "only {checked} probe rows in the window");
}
