//! Case 3: Poiseuille flow (`assets/scenarios/poiseuille.ron`; Morris, Fox & Zhu 1997).
//!
//! A channel L = 1 mm wide between no-slip particle walls, periodic along x, driven by a body
//! force F. At t = 1 s the profile must match u(y) = F/(2ν) y (L − y) within 5 % of its
//! maximum F L²/(8ν) at every particle, at 20 and at 40 particles across. The paper's Eq. 23
//! viscosity (`viscosity_model=Newtonian`) is run at 20 across for information.

use std::path::Path;

use glam::DVec2;
use serde::Serialize;
use terrasph_engine::{SimConfig, Simulation};

use crate::report::{CaseReport, Check, RunInfo, Verdict};
use crate::svg::{LegendAt, Marker, PALETTE, Plot};
use crate::{Case, Event, RunSpec, ValidationError, sig};

/// Channel width L \[m\] (walls at y = 0 and y = L in `poiseuille.ron`).
pub const WIDTH: f64 = 1.0e-3;
/// End time \[s\].
pub const T_END: f64 = 1.0;
/// Bound on the worst |u − u_exact| / u_max \[-\].
pub const TOLERANCE: f64 = 0.05;

/// One layer of particles (mean over the particles within dx/2 of a row).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Layer {
    /// Mean height \[m\].
    pub y: f64,
    /// Mean streamwise speed \[m/s\].
    pub u: f64,
    /// Analytic speed at `y` \[m/s\].
    pub u_exact: f64,
    /// Particles.
    pub count: usize,
}

/// What one run measures.
#[derive(Clone, Debug, Serialize)]
pub struct Profile {
    /// Label.
    pub label: String,
    /// Spacing \[m\].
    pub dx: f64,
    /// Particles across the channel, L/dx.
    pub across: f64,
    /// Body force F \[m/s²\] (from the scenario's gravity).
    pub body_force: f64,
    /// Kinematic viscosity ν \[m²/s\] (from the material).
    pub nu: f64,
    /// Analytic maximum u_max = F L² / (8ν) \[m/s\].
    pub u_max: f64,
    /// Largest |u − u_exact(y)| / u_max over the water particles \[-\].
    pub worst_error: f64,
    /// Height of the particle with the largest error \[m\].
    pub worst_error_y: f64,
    /// Root mean square of (u − u_exact) / u_max \[-\].
    pub rms_error: f64,
    /// Largest streamwise speed of a water particle \[m/s\].
    pub u_peak: f64,
    /// Largest |v_y| / u_max \[-\].
    pub max_transverse: f64,
    /// Layer-averaged profile.
    pub layers: Vec<Layer>,
    /// (y \[m\], u \[m/s\]) of every water particle.
    #[serde(skip)]
    pub points: Vec<(f64, f64)>,
}

/// Measure the profile of a finished run.
pub fn measure(sim: &mut Simulation<DVec2>, label: &str) -> Profile {
    let (dx, f) = {
        let c = sim.world.resource::<SimConfig<DVec2>>();
        (c.dx, c.gravity.x)
    };
    let water_material = sim.materials.iter().find(|m| m.phase == "water");
    let nu = water_material.map_or(f64::NAN, |m| m.viscosity.unwrap_or(0.0) / m.rho0);
    let u_max = f / (2.0 * nu) * (WIDTH / 2.0) * (WIDTH / 2.0);
    let exact = |y: f64| f / (2.0 * nu) * y * (WIDTH - y);
    let ps = sim.particles();
    let water: Vec<_> = ps.iter().filter(|p| !sim.is_boundary(p.material)).collect();
    let (mut worst, mut worst_y, mut sq, mut peak, mut transverse) = (0.0f64, f64::NAN, 0.0, 0.0f64, 0.0f64);
    for p in &water {
        let e = (p.v.x - exact(p.x.y)).abs() / u_max;
        if e > worst {
            worst = e;
            worst_y = p.x.y;
        }
        sq += e * e;
        peak = peak.max(p.v.x);
        transverse = transverse.max(p.v.y.abs() / u_max);
    }
    let rms = (sq / water.len().max(1) as f64).sqrt();
    // Layers: rows started at y = (k + 1/2) dx.
    let n = (WIDTH / dx).round() as usize;
    let layers = (0..n)
        .filter_map(|k| {
            let lo = k as f64 * dx;
            let l: Vec<_> = water.iter().filter(|p| p.x.y >= lo && p.x.y < lo + dx).collect();
            if l.is_empty() {
                return None;
            }
            let c = l.len() as f64;
            let y = l.iter().map(|p| p.x.y).sum::<f64>() / c;
            let u = l.iter().map(|p| p.v.x).sum::<f64>() / c;
            Some(Layer { y, u, u_exact: exact(y), count: l.len() })
        })
        .collect();
    Profile {
        label: label.into(),
        dx,
        across: WIDTH / dx,
        body_force: f,
        nu,
        u_max,
        worst_error: worst,
        worst_error_y: worst_y,
        rms_error: rms,
        u_peak: peak,
        max_transverse: transverse,
        layers,
        points: water.iter().map(|p| (p.x.y, p.v.x)).collect(),
    }
}

/// Measured convergence order between two spacings a factor 2 apart: log₂(e_coarse / e_fine).
pub fn order(coarse: f64, fine: f64) -> f64 {
    (coarse / fine).log2()
}

/// Run case 3 and write `poiseuille_profile.svg` and `.png` into `out`.
pub fn run(out: &Path, progress: &mut dyn FnMut(Event<'_>)) -> Result<CaseReport, ValidationError> {
    let end = format!("time.end={T_END}");
    let specs = [
        RunSpec {
            label: "Morris, 20 across".into(),
            scenario: "poiseuille.ron",
            sets: vec!["resolution.dx=5e-5".into(), end.clone()],
        },
        RunSpec {
            label: "Morris, 40 across".into(),
            scenario: "poiseuille.ron",
            sets: vec!["resolution.dx=2.5e-5".into(), end.clone()],
        },
        RunSpec {
            label: "Eq. 23 (Newtonian), 20 across".into(),
            scenario: "poiseuille.ron",
            sets: vec!["resolution.dx=5e-5".into(), end, "materials.water.viscosity_model=Newtonian".into()],
        },
    ];
    let mut profiles = Vec::new();
    let mut runs: Vec<RunInfo> = Vec::new();
    for spec in &specs {
        let mut sim = spec.build()?;
        runs.push(spec.run(Case::Poiseuille, &mut sim, progress)?);
        profiles.push(measure(&mut sim, &spec.label));
    }
    let (m20, m40, n20) = (&profiles[0], &profiles[1], &profiles[2]);
    let reference = format!("F/(2ν) y (L − y), u_max = {} m/s", sig(m20.u_max, 3));
    let error_row = |p: &Profile, judged: bool| {
        Check::new(
            format!("worst |u − u_exact| / u_max, {} (t = {T_END} s)", p.label),
            reference.clone(),
            format!(
                "{} m/s at y = {} mm (rms {} % of u_max)",
                sig(p.worst_error * p.u_max, 3),
                sig(1e3 * p.worst_error_y, 3),
                sig(100.0 * p.rms_error, 3)
            ),
            format!("{} % of u_max", sig(100.0 * p.worst_error, 3)),
            if judged { format!("≤ {} % of u_max", 100.0 * TOLERANCE) } else { String::new() },
            if judged { Verdict::of(p.worst_error <= TOLERANCE) } else { Verdict::Info },
        )
    };
    let ord = order(m20.worst_error, m40.worst_error);
    let checks = vec![
        error_row(m20, true),
        error_row(m40, true),
        error_row(n20, false),
        Check::new(
            "convergence order of the worst error, 20 → 40 across",
            "2 for a second-order scheme",
            format!("log₂({} / {})", sig(m20.worst_error, 3), sig(m40.worst_error, 3)),
            format!("order {}", sig(ord, 3)),
            "",
            Verdict::Info,
        ),
        Check::new(
            "largest u, Morris, 40 across",
            format!("u_max = {} m/s", sig(m40.u_max, 3)),
            format!("{} m/s", sig(m40.u_peak, 4)),
            format!("{} %", sig(100.0 * (m40.u_peak / m40.u_max - 1.0), 3)),
            "",
            Verdict::Info,
        ),
        Check::new(
            "largest |v_y| / u_max, Morris, 20 / 40 across",
            "0",
            format!("{} / {} %", sig(100.0 * m20.max_transverse, 3), sig(100.0 * m40.max_transverse, 3)),
            "",
            "",
            Verdict::Info,
        ),
    ];
    // Figure: u [µm/s] against y [mm].
    let mut plot = Plot::new(
        "Poiseuille flow at t = 1 s (L = 1 mm, F = 2e-4 m/s², ν = 1e-6 m²/s)",
        "y [mm]",
        "u [µm/s]",
    );
    plot.legend = LegendAt::BottomCenter;
    plot.x_range = Some((0.0, 1.0));
    plot.y_range = Some((0.0, 30.0));
    let parabola: Vec<(f64, f64)> = (0..=200)
        .map(|i| {
            let y = WIDTH * i as f64 / 200.0;
            (1e3 * y, 1e6 * m20.body_force / (2.0 * m20.nu) * y * (WIDTH - y))
        })
        .collect();
    plot.line("analytic F/(2ν) y (L − y)", parabola, PALETTE[6], false);
    let pts = |p: &Profile| p.points.iter().map(|&(y, u)| (1e3 * y, 1e6 * u)).collect::<Vec<_>>();
    plot.markers(
        &format!("SPH {} (paper's Eq. 23)", n20.label.replace("Eq. 23 (Newtonian), ", "")),
        pts(n20),
        PALETTE[1],
        Marker::Cross,
        3.0,
    );
    plot.markers(&format!("SPH {}", m20.label), pts(m20), PALETTE[0], Marker::Circle, 3.0);
    plot.markers(&format!("SPH {}", m40.label), pts(m40), PALETTE[2], Marker::Circle, 1.6);
    let fig = "poiseuille_profile.png";
    plot.write_figures(out, "poiseuille_profile")?;
    let setup = format!(
        "`poiseuille.ron` (Morris et al. laminar viscosity, no-slip particle walls, periodic in x) \
         at 20 and 40 particles across (`--set resolution.dx=5e-5` and `2.5e-5`), run to t = \
         {T_END} s (about ten times the decay time L²/(π²ν) of the slowest transient). Every \
         water particle's u is compared with the analytic profile at its own y. The paper's \
         Eq. 23 viscosity (`materials.water.viscosity_model=Newtonian`) is run at 20 across for \
         information: it differentiates twice with first derivatives and leaves an odd–even \
         zig-zag, which is why the scenario uses Morris's form."
    );
    let details = serde_json::json!({ "width": WIDTH, "t_end": T_END, "tolerance": TOLERANCE, "order_20_40": ord, "profiles": profiles });
    let mut r = CaseReport::new(Case::Poiseuille, setup, checks, details);
    r.figures.push((
        fig.into(),
        "Streamwise speed of every water particle against y, with the analytic parabola.".into(),
    ));
    r.runs = runs;
    Ok(r)
}

#[cfg(test)]
mod tests {
    #[test]
    fn order_of_halving_errors() {
        assert!((super::order(0.04, 0.01) - 2.0).abs() < 1e-12);
    }
}
