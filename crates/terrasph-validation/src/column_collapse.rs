//! Case 4: granular column collapse (`assets/scenarios/column_collapse.ron`; Bui et al. 2008,
//! aluminium-bar experiment).
//!
//! A cohesionless column L₀ = 0.2 m long and H₀ = a L₀ high collapses against the left wall.
//! Observables (`docs/validation-plan.md`): run-out (L∞ − L₀)/L₀ with the front at the farthest soil
//! particle that still has a neighbour within 1.5 dx, and the front where the deposit thins
//! below 5 mm; the final height at the wall; the angle of the failure surface at the onset
//! (Rankine 45° + φ/2); the final profile. Judged for a = 0.5: final height within 2 dx of H₀,
//! failure angle within 5° of Rankine's, for the shipped model (Mohr–Coulomb, ψ = 0) and for
//! Drucker–Prager with associated flow (ψ = φ). Also run: the SPHinXsys parameter set (E = 5.84 MPa,
//! ρ = 2040 kg/m³, φ = 21.9°) at a = 0.5, and a = 0.5, 1, 2, 3 in tanks L₀ (2 + 4a) long, for
//! the table of run-out and final height against a.

use std::path::Path;

use glam::DVec2;
use serde::Serialize;
use terrasph_engine::simulation::ParticleState;
use terrasph_engine::{MaterialId, SimConfig, Simulation};

use crate::report::{CaseReport, Check, RunInfo, Table, Verdict};
use crate::svg::{LegendAt, Marker, PALETTE, Plot};
use crate::{Case, Event, RunSpec, ValidationError, sig};

/// Initial column length L₀ \[m\].
pub const L0: f64 = 0.2;
/// Gravity \[m/s²\].
pub const G: f64 = 9.81;
/// Spacing of the two a = 0.5 runs judged against the experiment \[m\] (the shipped one).
pub const DX_FINE: f64 = 0.0025;
/// Spacing of the aspect-ratio series \[m\] (L₀/dx = 40).
pub const DX_SERIES: f64 = 0.005;
/// Aspect ratios a = H₀/L₀ of the series.
pub const ASPECT_RATIOS: [f64; 4] = [0.5, 1.0, 2.0, 3.0];
/// Time of the failure-angle measurement \[s\] (the onset, before the wedge runs out).
pub const T_ONSET: f64 = 0.05;
/// Thickness below which the deposit counts as thinned out \[m\].
pub const THIN: f64 = 0.005;
/// Tolerance on the failure angle \[deg\].
pub const ANGLE_TOLERANCE: f64 = 5.0;

/// What one collapse measures.
#[derive(Clone, Debug, Serialize)]
pub struct Collapse {
    /// Label.
    pub label: String,
    /// Aspect ratio a = H₀/L₀.
    pub a: f64,
    /// Spacing \[m\].
    pub dx: f64,
    /// Friction angle φ \[deg\].
    pub phi: f64,
    /// Initial height H₀ \[m\].
    pub h0: f64,
    /// Front: farthest particle with a neighbour within 1.5 dx \[m\] (its outer edge).
    pub front: f64,
    /// Front where the deposit is still at least 5 mm thick \[m\].
    pub front_thick: f64,
    /// Final height at the wall \[m\].
    pub h_wall: f64,
    /// Failure-surface angle at [`T_ONSET`] \[deg\].
    pub failure_angle: f64,
    /// Largest speed at the end \[m/s\].
    pub v_end: f64,
    /// Final positions of the soil particles \[m\].
    #[serde(skip)]
    pub profile: Vec<(f64, f64)>,
}

impl Collapse {
    /// Normalised run-out (L∞ − L₀)/L₀ from [`Collapse::front`].
    pub fn run_out(&self) -> f64 {
        (self.front - L0) / L0
    }
    /// Normalised run-out from [`Collapse::front_thick`].
    pub fn run_out_thick(&self) -> f64 {
        (self.front_thick - L0) / L0
    }
}

/// Angle of the failure surface \[deg\]: for each initial row of the column, the leftmost
/// initial x of the particles that have moved more than `threshold` \[m\]; the slope of a
/// least-squares line through those points. NaN if fewer than three rows moved.
pub fn failure_angle(ps: &[ParticleState<DVec2>], dx: f64, h0: f64, threshold: f64) -> f64 {
    let rows = (h0 / dx).round() as usize;
    let mut pts = Vec::new();
    for r in 0..rows {
        let y0 = (r as f64 + 0.5) * dx;
        let x = ps
            .iter()
            .filter(|p| (p.x0.y - y0).abs() < 0.25 * dx && (p.x - p.x0).length() > threshold)
            .map(|p| p.x0.x)
            .fold(f64::INFINITY, f64::min);
        if x.is_finite() {
            pts.push((x, y0));
        }
    }
    if pts.len() < 3 {
        return f64::NAN;
    }
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    (sxy / sxx).atan().to_degrees().abs()
}

/// Outer edge of the farthest particle (largest x) that has another particle within 1.5 dx
/// (isolated grains excluded) \[m\].
pub fn connected_front(pts: &[(f64, f64)], dx: f64) -> f64 {
    let mut by_x: Vec<(f64, f64)> = pts.to_vec();
    by_x.sort_by(|a, b| a.0.total_cmp(&b.0));
    let r2 = (1.5 * dx) * (1.5 * dx);
    for i in (0..by_x.len()).rev() {
        let (x, y) = by_x[i];
        let near = |j: usize| {
            let (u, v) = by_x[j];
            (u - x) * (u - x) + (v - y) * (v - y) <= r2
        };
        let below = (0..i).rev().take_while(|&j| x - by_x[j].0 <= 1.5 * dx).any(near);
        let above = (i + 1..by_x.len()).take_while(|&j| by_x[j].0 - x <= 1.5 * dx).any(near);
        if below || above {
            return x + 0.5 * dx;
        }
    }
    f64::NAN
}

/// Where the deposit first thins below `thin` going out from the wall (floor at y = 0): the
/// left edge of the first column of width dx whose top is lower than `thin` \[m\]. At
/// dx = 5 mm one layer is 5 mm thick, so with `thin` = 5 mm this is the end of the first
/// gap; at dx = 2.5 mm it is where the deposit is down to one layer.
pub fn thick_front(pts: &[(f64, f64)], dx: f64, thin: f64) -> f64 {
    let mut top: std::collections::BTreeMap<i64, f64> = std::collections::BTreeMap::new();
    for &(x, y) in pts {
        let e = top.entry((x / dx).floor() as i64).or_insert(0.0);
        *e = e.max(y + 0.5 * dx);
    }
    let mut k = 0;
    while top.get(&k).is_some_and(|h| *h >= thin) {
        k += 1;
    }
    k as f64 * dx
}

/// Final height at the wall: top of the particles within 2 dx of it \[m\].
pub fn wall_height(pts: &[(f64, f64)], dx: f64) -> f64 {
    pts.iter().filter(|p| p.0 < 2.0 * dx).map(|p| p.1 + 0.5 * dx).fold(0.0, f64::max)
}

/// The material parameters of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Params {
    /// The shipped file: Bui et al. (2008), Mohr–Coulomb, ψ = 0.
    Bui,
    /// The same with Drucker–Prager and associated flow, ψ = φ.
    BuiAssociated,
    /// The SPHinXsys set (E = 5.84 MPa, ρ = 2040 kg/m³, φ = 21.9°), Mohr–Coulomb, ψ = 0.
    Sphinxsys,
}

/// One collapse run: `a`, spacing, material parameters.
fn spec(a: f64, dx: f64, params: Params) -> (RunSpec, f64, f64) {
    let sphinxsys = params == Params::Sphinxsys;
    let h0 = a * L0;
    let tank = (L0 * (2.0 + 4.0 * a)).max(0.8);
    let wall_top = h0 + 0.1;
    // Long enough for the deposit to come to rest: the collapse lasts a few √(H₀/g).
    let end = (6.0 * (h0 / G).sqrt()).max(1.0);
    let phi = if sphinxsys { 21.9 } else { 19.8 };
    let mut sets = vec![
        format!("resolution.dx={dx}"),
        format!("time.end={end:.3}"),
        "output.every=10.0".to_string(),
        format!("bodies.0.shape=Rectangle(min:(0.0,0.0),max:({L0},{h0:.4}))"),
        format!("walls.0.points=[(0.0,{wall_top:.4}),(0.0,0.0),({tank:.4},0.0),({tank:.4},{wall_top:.4})]"),
    ];
    let label = if sphinxsys {
        sets.extend([
            "materials.bars.youngs_modulus=5.84e6".to_string(),
            "materials.bars.density=2040".to_string(),
            "materials.bars.friction_angle=21.9".to_string(),
            "walls.0.friction_angle=21.9".to_string(),
        ]);
        format!("SPHinXsys set, a = {a}, dx = {} mm", dx * 1e3)
    } else if params == Params::BuiAssociated {
        sets.extend([
            "materials.bars.yield_criterion=DruckerPrager".to_string(),
            "materials.bars.dilatancy_angle=19.8".to_string(),
        ]);
        format!("Bui 2008 set, Drucker–Prager ψ = φ, a = {a}, dx = {} mm", dx * 1e3)
    } else {
        format!("Bui 2008 set, a = {a}, dx = {} mm", dx * 1e3)
    };
    (RunSpec { label, scenario: "column_collapse.ron", sets }, end, phi)
}

fn soil_points(ps: &[ParticleState<DVec2>]) -> Vec<(f64, f64)> {
    ps.iter().filter(|p| p.material == MaterialId(0)).map(|p| (p.x.x, p.x.y)).collect()
}

/// Run one collapse and measure it.
fn collapse(
    a: f64,
    dx: f64,
    params: Params,
    progress: &mut dyn FnMut(Event<'_>),
) -> Result<(Collapse, RunInfo), ValidationError> {
    let (spec, _end, phi) = spec(a, dx, params);
    let mut sim: Simulation<DVec2> = spec.build()?;
    let dx_sim = sim.world.resource::<SimConfig<DVec2>>().dx;
    let h0 = a * L0;
    let mut angle = f64::NAN;
    let info = spec.run_sampled(Case::ColumnCollapse, &mut sim, progress, T_ONSET, &mut |s| {
        if angle.is_nan() && s.clock().time >= T_ONSET * (1.0 - 1e-9) {
            let ps: Vec<_> = s.particles().into_iter().filter(|p| p.material == MaterialId(0)).collect();
            angle = failure_angle(&ps, dx_sim, h0, 0.2 * dx_sim);
        }
    })?;
    let ps = sim.particles();
    let pts = soil_points(&ps);
    let v_end = ps.iter().filter(|p| p.material == MaterialId(0)).map(|p| p.v.length()).fold(0.0, f64::max);
    let c = Collapse {
        label: spec.label.clone(),
        a,
        dx: dx_sim,
        phi,
        h0,
        front: connected_front(&pts, dx_sim),
        front_thick: thick_front(&pts, dx_sim, THIN),
        h_wall: wall_height(&pts, dx_sim),
        failure_angle: angle,
        v_end,
        profile: pts,
    };
    Ok((c, info))
}

/// Least-squares exponent b of y = C xᵇ.
pub fn power_exponent(pts: &[(f64, f64)]) -> f64 {
    let l: Vec<(f64, f64)> = pts.iter().map(|&(x, y)| (x.ln(), y.ln())).collect();
    let n = l.len() as f64;
    let (mx, my) = (l.iter().map(|p| p.0).sum::<f64>() / n, l.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = l.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = l.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    sxy / sxx
}

/// Run case 4 and write the profile figures into `out`.
pub fn run(out: &Path, progress: &mut dyn FnMut(Event<'_>)) -> Result<CaseReport, ValidationError> {
    let mut runs = Vec::new();
    let (bui, info) = collapse(0.5, DX_FINE, Params::Bui, progress)?;
    runs.push(info);
    let (assoc, info) = collapse(0.5, DX_FINE, Params::BuiAssociated, progress)?;
    runs.push(info);
    let (sphx, info) = collapse(0.5, DX_SERIES, Params::Sphinxsys, progress)?;
    runs.push(info);
    let mut series = Vec::new();
    for a in ASPECT_RATIOS {
        let (c, info) = collapse(a, DX_SERIES, Params::Bui, progress)?;
        runs.push(info);
        series.push(c);
    }
    let rankine = |phi: f64| 45.0 + phi / 2.0;
    let height_row = |c: &Collapse| {
        Check::new(
            format!("final height at the wall, {}", c.label),
            format!("H₀ = {} m (experiment keeps it)", sig(c.h0, 3)),
            format!("{} m", sig(c.h_wall, 4)),
            format!("{} dx", sig((c.h_wall - c.h0) / c.dx, 3)),
            "within 2 dx",
            Verdict::of((c.h_wall - c.h0).abs() <= 2.0 * c.dx),
        )
    };
    let angle_row = |c: &Collapse| {
        Check::new(
            format!("failure-surface angle at t = {T_ONSET} s, {}", c.label),
            format!("Rankine 45° + φ/2 = {}°", sig(rankine(c.phi), 3)),
            format!("{}°", sig(c.failure_angle, 3)),
            format!("{}°", sig(c.failure_angle - rankine(c.phi), 2)),
            format!("within {ANGLE_TOLERANCE}°"),
            Verdict::of((c.failure_angle - rankine(c.phi)).abs() <= ANGLE_TOLERANCE),
        )
    };
    let runout_row = |c: &Collapse| {
        Check::new(
            format!("run-out (L∞ − L₀)/L₀, {}", c.label),
            "",
            format!(
                "{} (connected front {} m); {} where thinner than 5 mm",
                sig(c.run_out(), 3),
                sig(c.front, 3),
                sig(c.run_out_thick(), 3)
            ),
            "",
            "",
            Verdict::Info,
        )
    };
    let exponent = power_exponent(&series.iter().map(|c| (c.a, c.run_out())).collect::<Vec<_>>());
    let checks = vec![
        height_row(&bui),
        angle_row(&bui),
        runout_row(&bui),
        height_row(&assoc),
        angle_row(&assoc),
        runout_row(&assoc),
        height_row(&sphx),
        angle_row(&sphx),
        runout_row(&sphx),
        Check::new(
            "run-out exponent b in (L∞ − L₀)/L₀ ∝ aᵇ, a = 0.5 … 3",
            "0.9 ± 0.1 (Balmforth & Kerswell 2005, wide channels; material-dependent constant)",
            format!("b = {}", sig(exponent, 3)),
            "",
            "",
            Verdict::Info,
        ),
    ];
    let mut table = Table {
        title: format!(
            "Run-out and final height against the aspect ratio (dx = {} mm, L₀ = 0.2 m, tanks L₀ (2 + 4a) long, at least 0.8 m)",
            DX_SERIES * 1e3
        ),
        header: [
            "a",
            "H₀ [m]",
            "(L∞ − L₀)/L₀",
            "… front ≥ 5 mm thick",
            "H∞ at wall [m]",
            "H∞/H₀",
            "v_max at end [m/s]",
        ]
        .map(String::from)
        .to_vec(),
        rows: Vec::new(),
    };
    for c in &series {
        table.rows.push(vec![
            sig(c.a, 2),
            sig(c.h0, 3),
            sig(c.run_out(), 3),
            sig(c.run_out_thick(), 3),
            sig(c.h_wall, 3),
            sig(c.h_wall / c.h0, 3),
            sig(c.v_end, 2),
        ]);
    }
    // Figures: the final profiles.
    let mut fig_fine = Plot::new("Column collapse, a = 0.5: final deposit", "x [m]", "y [m]");
    fig_fine.legend = LegendAt::TopRight;
    fig_fine.x_range = Some((0.0, 0.8));
    fig_fine.y_range = Some((0.0, 0.4));
    fig_fine.line("initial column", vec![(0.0, 0.1), (L0, 0.1), (L0, 0.0)], PALETTE[6], true);
    fig_fine.markers(&bui.label, bui.profile.clone(), PALETTE[0], Marker::Circle, 1.2);
    fig_fine.markers(&assoc.label, assoc.profile.clone(), PALETTE[2], Marker::Circle, 1.2);
    fig_fine.markers(&sphx.label, sphx.profile.clone(), PALETTE[1], Marker::Circle, 1.2);
    let mut fig_series = Plot::new("Column collapse: final deposits for a = 0.5, 1, 2, 3", "x [m]", "y [m]");
    fig_series.legend = LegendAt::TopRight;
    let x_max = series.iter().map(|c| c.front).fold(0.8, f64::max);
    fig_series.x_range = Some((0.0, (x_max * 10.0).ceil() / 10.0));
    fig_series.y_range = Some((0.0, 0.7));
    for (k, c) in series.iter().enumerate() {
        fig_series.markers(&format!("a = {}", c.a), c.profile.clone(), PALETTE[k], Marker::Circle, 1.0);
    }
    let (f1, f2) = ("column_collapse_profile.png", "column_collapse_aspect_ratios.png");
    fig_fine.write_figures(out, "column_collapse_profile")?;
    fig_series.write_figures(out, "column_collapse_aspect_ratios")?;
    let setup = format!(
        "`column_collapse.ron`: a cohesionless column L₀ = 0.2 m long against the left wall, \
         Mohr–Coulomb, no-slip particle walls with a Coulomb friction cap at φ, geostatic start \
         (K₀ = 1 − sin φ). a = 0.5 at dx = {} mm with the parameters of Bui et al. (2008) \
         (E = 0.84 MPa, ρ = 2650 kg/m³, φ = 19.8°; Mohr–Coulomb with ψ = 0 as shipped, and \
         Drucker–Prager with associated flow ψ = φ) and with the SPHinXsys set (E = 5.84 MPa, \
         ρ = 2040 kg/m³, φ = 21.9°; at dx = {} mm, its step being 3× smaller); a = 0.5, 1, 2, 3 at dx = {} mm with H₀ raised, in tanks \
         L₀ (2 + 4a) long. Each run lasts max(1 s, 6 √(H₀/g)). Front: the farthest particle \
         with a neighbour within 1.5 dx; also where the deposit thins below 5 mm. Failure angle: \
         at t = {T_ONSET} s, per initial row the leftmost initial x of particles that moved \
         more than 0.2 dx, fitted by a line.",
        DX_FINE * 1e3,
        DX_SERIES * 1e3,
        DX_SERIES * 1e3
    );
    let details = serde_json::json!({
        "bui": bui, "bui_associated": assoc, "sphinxsys": sphx, "series": series, "runout_exponent": exponent,
    });
    let mut r = CaseReport::new(Case::ColumnCollapse, setup, checks, details);
    r.tables.push(table);
    r.figures.push((f1.into(), "Final soil particles at a = 0.5, both parameter sets.".into()));
    r.figures.push((f2.into(), "Final soil particles for a = 0.5, 1, 2 and 3.".into()));
    r.notes.push(
        "The failure angle is judged against Rankine's active wedge, 45° + φ/2, an \
         associated-flow result. With the paper's non-dilatant return (ψ = 0) the surface \
         follows Roscoe's 45° + ψ/2 instead; with Drucker–Prager and ψ = φ it is Rankine's. \
         The measured angle also depends on the displacement threshold that marks a moved \
         particle (0.2 dx here): at dx = 5 mm, ψ = 0, it reads 42.9°, 45.8° and 51.6° for \
         thresholds of 0.1, 0.2 and 0.5 dx."
            .into(),
    );
    r.runs = runs;
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fronts_ignore_isolated_grains_and_thin_tails() {
        let dx = 0.01;
        let mut pts: Vec<(f64, f64)> = (0..10).map(|i| ((i as f64 + 0.5) * dx, 0.5 * dx)).collect();
        pts.push((0.05, 1.5 * dx)); // a second layer over x = 0.05
        pts.push((0.5, 0.5 * dx)); // an isolated grain
        assert!((connected_front(&pts, dx) - 0.1).abs() < 1e-12);
        // one layer is 1 dx thick: the deposit is at least 1 dx thick out to x = 0.1, and
        // thins below 1.5 dx at once (only the column at x = 0.05 has two layers)
        assert!((thick_front(&pts, dx, dx) - 0.1).abs() < 1e-12);
        assert!(thick_front(&pts, dx, 1.5 * dx).abs() < 1e-12);
        assert!((wall_height(&pts, dx) - dx).abs() < 1e-12);
    }

    #[test]
    fn power_law_exponent() {
        let pts: Vec<(f64, f64)> =
            [0.5, 1.0, 2.0, 3.0].iter().map(|&a: &f64| (a, 1.7 * a.powf(0.9))).collect();
        assert!((power_exponent(&pts) - 0.9).abs() < 1e-12);
    }
}
