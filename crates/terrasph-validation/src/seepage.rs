//! Cases 6, 7 and 8 (saturated soil and seepage) at full resolution, dx = 2.5 mm (the coarse
//! variants in `tests/it/seepage.rs` run at 5 mm):
//!
//! - 6, `saturated_column.ron`: pore pressure p_w = γ_w z within 5 % of its base value at every
//!   row, vertical effective stress σ′_v = γ′ z, γ′ = (1 − n)(ρ_s − ρ_w) g, within 10 % of its
//!   base value (row averages over the last 0.1 s of 0.3 s);
//! - 7, `permeameter.ron`: Darcy discharge q = n (v̄_w − v̄_s) = k i within 10 % for
//!   k = 10⁻³ and 10⁻² m/s in the periodic cell. This part is an **implementation check**, not
//!   a validation of Darcy's law: the cell imposes i on a held uniform mixture, whose steady
//!   state is that of the coded drag n γ_w i = C (v_w − v_s), C = n² γ_w/k (docs/physics.md,
//!   Eq. 35 in its Fix form), so q = k i by construction; the run shows that the SPH sums, the
//!   hold and the periodic cell reach it. The validation is the same with real boundaries,
//!   `permeameter_head.ron` (a constant-head reservoir and an overflow, i from the heads the
//!   flow sets up, [`crate::permeameter`]);
//! - 8, `upward_seepage.ron`: the upward gradient across the sand is raised in steps of
//!   [`STEP_RATIO`] i_c from [`FIRST_RATIO`] i_c, [`STEP_TIME`] s each; the block lifts when its
//!   mean upward speed over the second half of a step exceeds [`LIFT_SPEED`]; the critical
//!   gradient found (midway between the last step at rest and the first that lifts) is within
//!   10 % of i_c = (1 − n)(G_s − 1).

use std::path::Path;

use glam::DVec2;
use serde::Serialize;
use terrasph_engine::seepage::SeepageMaterials;
use terrasph_engine::{InitialPosition, MaterialId, Position, Pressure, Simulation, Stress};

use crate::report::{CaseReport, Check, RunInfo, Table, Verdict};
use crate::{Case, Event, RunSpec, ValidationError, sig};

/// Spacing of the full runs \[m\].
pub const DX: f64 = 0.0025;
/// Standard gravity in γ_w \[m/s²\].
pub(crate) const G0: f64 = 9.81;
/// Porosity, grain and water density of the shipped seepage scenarios.
pub(crate) const N: f64 = 0.4;
const RHO_S: f64 = 2650.0;
pub(crate) const RHO_W: f64 = 1000.0;
/// Case 6 tolerances (fractions of the base value).
pub const PW_TOLERANCE: f64 = 0.05;
/// Case 6: effective stress tolerance.
pub const SV_TOLERANCE: f64 = 0.10;
/// Case 7 tolerance on q against k i.
pub const Q_TOLERANCE: f64 = 0.10;
/// Case 8 tolerance on the critical gradient.
pub const IC_TOLERANCE: f64 = 0.10;
/// Case 8: the first gradient, × i_c.
pub const FIRST_RATIO: f64 = 0.8;
/// Case 8: the gradient step, × i_c.
pub const STEP_RATIO: f64 = 0.05;
/// Case 8: the last gradient tried, × i_c.
pub const LAST_RATIO: f64 = 1.3;
/// Case 8: duration of each step \[s\].
pub const STEP_TIME: f64 = 0.1;
/// Case 8: the block lifts when it rises faster than this over the second half of a step
/// \[m/s\] (at 0.9 i_c the coarse block settles to 1.3·10⁻⁵ m/s; at 1.1 i_c it rises at 2·10⁻³).
pub const LIFT_SPEED: f64 = 1.0e-4;

/// The critical gradient i_c = (1 − n)(ρ_s/ρ_w − 1) of the shipped sand.
pub fn critical_gradient() -> f64 {
    (1.0 - N) * (RHO_S / RHO_W - 1.0)
}

/// Case 6 result.
#[derive(Clone, Debug, Serialize)]
pub struct ColumnResult {
    /// Water pressure at the lowest row \[Pa\] and γ_w z there.
    pub pw_base: (f64, f64),
    /// Worst row error of p_w, fraction of γ_w z_base.
    pub pw_error: f64,
    /// σ′_v at the lowest row \[Pa\] and γ′ z there.
    pub sv_base: (f64, f64),
    /// Worst row error of σ′_v, fraction of γ′ z_base.
    pub sv_error: f64,
    /// Rows: (y \[m\], p_w \[Pa\], σ′_v \[Pa\]).
    pub rows: Vec<(f64, f64, f64)>,
}

/// Row averages (y \[m\], value \[Pa\]) by initial row of height `dx` \[m\], for water (p)
/// and soil (σ′_v = p − σ_yy), skipping the held floor (y₀ < 0); materials: 0 = sand,
/// 1 = water (sorted by name). Shared with the coarse case 6 in `tests/it/seepage.rs` and its
/// 3D column in `tests/it/three_d.rs` (y up in both).
pub fn rows<V: terrasph_engine::Vector>(
    sim: &mut Simulation<V>,
    dx: f64,
) -> (Vec<(f64, f64)>, Vec<(f64, f64)>) {
    let mut q = sim.world.query::<(&MaterialId, &Position<V>, &InitialPosition<V>, &Pressure, &Stress)>();
    let mut water = std::collections::BTreeMap::<i64, (f64, f64, f64)>::new();
    let mut soil = std::collections::BTreeMap::<i64, (f64, f64, f64)>::new();
    for (m, x, x0, p, s) in q.iter(&sim.world) {
        let (y, y0) = (x.0.get(1), x0.0.get(1));
        if y0 < 0.0 {
            continue;
        }
        let row = (y0 / dx).floor() as i64;
        let (map, value) = match m.0 {
            0 => (&mut soil, p.0 - s.0.yy),
            1 => (&mut water, p.0),
            _ => continue,
        };
        let e = map.entry(row).or_default();
        *e = (e.0 + y, e.1 + value, e.2 + 1.0);
    }
    let avg = |m: std::collections::BTreeMap<i64, (f64, f64, f64)>| {
        m.into_values().map(|(y, v, n)| (y / n, v / n)).collect::<Vec<_>>()
    };
    (avg(water), avg(soil))
}

/// The row profiles of case 6 ([`rows`]) summed over snapshots, then averaged and compared with
/// γ_w z and γ′ z. Shared by `terrasph validate seepage` and the coarse tests (2D in
/// `tests/it/seepage.rs`, 3D in `tests/it/three_d.rs`).
#[derive(Clone, Debug, Default)]
pub struct RowAverage {
    water: Vec<(f64, f64)>,
    soil: Vec<(f64, f64)>,
    snaps: f64,
}

impl RowAverage {
    /// Adds the current state's rows of spacing `dx` \[m\].
    pub fn add<V: terrasph_engine::Vector>(&mut self, sim: &mut Simulation<V>, dx: f64) {
        let (w, so) = rows(sim, dx);
        if self.water.is_empty() {
            (self.water, self.soil) = (vec![(0.0, 0.0); w.len()], vec![(0.0, 0.0); so.len()]);
        }
        for (acc, r) in self.water.iter_mut().zip(&w).chain(self.soil.iter_mut().zip(&so)) {
            *acc = (acc.0 + r.0, acc.1 + r.1);
        }
        self.snaps += 1.0;
    }

    /// Steps `sim` to `from`, `from + every`, … (`count` times) and adds the rows there.
    ///
    /// # Errors
    /// The first step that fails.
    pub fn sample<V: terrasph_engine::Vector>(
        &mut self,
        sim: &mut Simulation<V>,
        dx: f64,
        (from, every, count): (f64, f64, usize),
    ) -> Result<(), terrasph_engine::SimError> {
        for k in 0..count {
            let t = from + every * k as f64;
            while sim.clock().time < t - 1e-9 {
                sim.step()?;
            }
            self.add(sim, dx);
        }
        Ok(())
    }

    /// Snapshots added.
    pub fn snapshots(&self) -> usize {
        self.snaps as usize
    }

    /// The averaged rows against γ_w (top − y) and γ′ (top − y), `top` the column's surface
    /// \[m\]; None before any snapshot.
    pub fn column_result(&self, top: f64) -> Option<ColumnResult> {
        if self.snaps == 0.0 || self.water.is_empty() || self.soil.is_empty() {
            return None;
        }
        let avg =
            |v: &[(f64, f64)]| v.iter().map(|r| (r.0 / self.snaps, r.1 / self.snaps)).collect::<Vec<_>>();
        let (water, soil) = (avg(&self.water), avg(&self.soil));
        let gamma_w = RHO_W * G0;
        let gamma_b = (1.0 - N) * (RHO_S - RHO_W) * 9.81;
        let pw_ref = gamma_w * (top - water[0].0);
        let sv_ref = gamma_b * (top - soil[0].0);
        let pw_error =
            water.iter().map(|&(y, p)| (p - gamma_w * (top - y)).abs()).fold(0.0, f64::max) / pw_ref;
        let sv_error =
            soil.iter().map(|&(y, s)| (s - gamma_b * (top - y)).abs()).fold(0.0, f64::max) / sv_ref;
        Some(ColumnResult {
            pw_base: (water[0].1, pw_ref),
            pw_error,
            sv_base: (soil[0].1, sv_ref),
            sv_error,
            rows: water.iter().zip(&soil).map(|(w, s)| (w.0, w.1, s.1)).collect(),
        })
    }
}

fn column(progress: &mut dyn FnMut(Event<'_>)) -> Result<(ColumnResult, RunInfo), ValidationError> {
    let spec = RunSpec {
        label: "case 6, dx = 2.5 mm".into(),
        scenario: "saturated_column.ron",
        sets: vec![format!("resolution.dx={DX}"), "output.every=10.0".into()],
    };
    let mut sim = spec.build()?;
    let mut average = RowAverage::default();
    let info = spec.run_sampled(Case::Seepage, &mut sim, progress, 0.01, &mut |s| {
        if s.clock().time >= 0.2 - 1e-9 {
            average.add(s, DX);
        }
    })?;
    let result = average
        .column_result(0.1)
        .ok_or_else(|| ValidationError::Setup("case 6: no sample after t = 0.2 s".into()))?;
    Ok((result, info))
}

/// Case 7 result for one permeability.
#[derive(Clone, Debug, Serialize)]
pub struct DarcyResult {
    /// Permeability k \[m/s\].
    pub k: f64,
    /// Hydraulic gradient i.
    pub i: f64,
    /// Discharge q = n (v̄_w − v̄_s) along and across the gradient \[m/s\].
    pub q: (f64, f64),
    /// |q_x − k i| / (k i).
    pub error: f64,
}

fn mean_velocity(sim: &mut Simulation<DVec2>, m: u16) -> DVec2 {
    let ps: Vec<_> = sim.particles().into_iter().filter(|p| p.material == MaterialId(m)).collect();
    ps.iter().fold(DVec2::ZERO, |a, p| a + p.v) / ps.len() as f64
}

fn darcy(k: f64, progress: &mut dyn FnMut(Event<'_>)) -> Result<(DarcyResult, RunInfo), ValidationError> {
    let i = 0.5;
    let spec = RunSpec {
        label: format!("case 7, k = {k:e} m/s, dx = 2.5 mm"),
        scenario: "permeameter.ron",
        sets: vec![
            format!("resolution.dx={DX}"),
            format!("materials.sand.permeability={k:e}"),
            "output.every=10.0".into(),
        ],
    };
    let mut sim = spec.build()?;
    let info = spec.run(Case::Seepage, &mut sim, progress)?;
    let q = (mean_velocity(&mut sim, 1) - mean_velocity(&mut sim, 0)) * N;
    Ok((DarcyResult { k, i, q: (q.x, q.y), error: (q.x - k * i).abs() / (k * i) }, info))
}

/// Case 8: one step of the gradient.
#[derive(Clone, Debug, Serialize)]
pub struct SeepageStep {
    /// Gradient across the sand, × i_c.
    pub ratio: f64,
    /// Mean rise of the free block since the start at the end of the step \[m\].
    pub rise: f64,
    /// Mean upward speed over the second half of the step \[m/s\].
    pub speed: f64,
    /// Whether the block lifts ([`LIFT_SPEED`]).
    pub lifts: bool,
}

/// Mean height of the free block (soil starting above the held band, y₀ > 0.02 m) \[m\].
fn block_height(sim: &mut Simulation<DVec2>) -> f64 {
    let ps: Vec<_> =
        sim.particles().into_iter().filter(|p| p.material == MaterialId(0) && p.x0.y > 0.02).collect();
    ps.iter().map(|p| p.x.y - p.x0.y).sum::<f64>() / ps.len() as f64
}

/// The imposed mean pressure gradient ∇p̄ = ρ_w g − γ_w i for a gradient `ratio` i_c across the
/// sand (the 0.17 m of sand in the 0.2 m period carry the whole head loss) \[Pa/m\].
fn imposed_gradient(ratio: f64) -> DVec2 {
    let imposed = ratio * critical_gradient() * 0.17 / 0.2;
    DVec2::new(0.0, -9.81) * RHO_W - DVec2::new(0.0, imposed) * RHO_W * G0
}

fn upward(progress: &mut dyn FnMut(Event<'_>)) -> Result<(Vec<SeepageStep>, RunInfo), ValidationError> {
    let steps = ((LAST_RATIO - FIRST_RATIO) / STEP_RATIO).round() as usize + 1;
    let spec = RunSpec {
        label: "case 8, stepped gradient, dx = 2.5 mm".into(),
        scenario: "upward_seepage.ron",
        sets: vec![
            format!("resolution.dx={DX}"),
            format!("time.end={}", STEP_TIME * steps as f64),
            "output.every=10.0".into(),
        ],
    };
    let mut sim = spec.build()?;
    let mut out: Vec<SeepageStep> = Vec::new();
    let mut half: f64 = 0.0;
    let mut step = 0usize;
    sim.world.resource_mut::<SeepageMaterials<DVec2>>().imposed_gradient = imposed_gradient(FIRST_RATIO);
    let info = spec.run_sampled(Case::Seepage, &mut sim, progress, 0.5 * STEP_TIME, &mut |s| {
        let t = s.clock().time;
        let k = (t / (0.5 * STEP_TIME)).round() as usize; // half-steps since the start
        if k == 0 {
            return;
        }
        let h = block_height(s);
        if k % 2 == 1 {
            half = h;
            return;
        }
        let ratio = FIRST_RATIO + STEP_RATIO * step as f64;
        let speed = (h - half) / (0.5 * STEP_TIME);
        out.push(SeepageStep { ratio, rise: h, speed, lifts: speed > LIFT_SPEED });
        step += 1;
        if step < steps {
            s.world.resource_mut::<SeepageMaterials<DVec2>>().imposed_gradient =
                imposed_gradient(FIRST_RATIO + STEP_RATIO * step as f64);
        }
        if speed > LIFT_SPEED {
            // lifted: one more step is not needed
            s.end_time = t;
        }
    })?;
    Ok((out, info))
}

/// Run cases 6–8.
pub fn run(_out: &Path, progress: &mut dyn FnMut(Event<'_>)) -> Result<CaseReport, ValidationError> {
    let mut runs = Vec::new();
    let (col, info) = column(progress)?;
    runs.push(info);
    let mut darcys = Vec::new();
    for k in [1e-3, 1e-2] {
        let (d, info) = darcy(k, progress)?;
        runs.push(info);
        darcys.push(d);
    }
    let mut heads = Vec::new();
    for k in [1e-3, 1e-2] {
        let (h, info) = crate::permeameter::run(k, DX, progress)?;
        runs.push(info);
        heads.push(h);
    }
    let (steps, info) = upward(progress)?;
    runs.push(info);
    let i_c = critical_gradient();
    let first_lift = steps.iter().position(|s| s.lifts);
    let measured = first_lift.map(|k| {
        if k == 0 { steps[0].ratio * i_c } else { 0.5 * (steps[k - 1].ratio + steps[k].ratio) * i_c }
    });
    let mut checks = vec![
        Check::new(
            "6: pore pressure p_w, worst row",
            format!("γ_w z, {} Pa at the base", sig(col.pw_base.1, 4)),
            format!("{} Pa at the base", sig(col.pw_base.0, 4)),
            format!("{} % of the base value", sig(100.0 * col.pw_error, 3)),
            format!("{} %", 100.0 * PW_TOLERANCE),
            Verdict::of(col.pw_error <= PW_TOLERANCE),
        ),
        Check::new(
            "6: effective stress σ′_v, worst row",
            format!("γ′ z, γ′ = (1 − n)(ρ_s − ρ_w) g; {} Pa at the base", sig(col.sv_base.1, 4)),
            format!("{} Pa at the base", sig(col.sv_base.0, 4)),
            format!("{} % of the base value", sig(100.0 * col.sv_error, 3)),
            format!("{} %", 100.0 * SV_TOLERANCE),
            Verdict::of(col.sv_error <= SV_TOLERANCE),
        ),
    ];
    for d in &darcys {
        checks.push(Check::new(
            format!(
                "7: Darcy discharge q, periodic cell (implementation check: steady state of the coded drag law), k = {:e} m/s",
                d.k
            ),
            format!("k i = {} m/s", sig(d.k * d.i, 3)),
            format!("{} m/s (across: {} m/s)", sig(d.q.0, 4), sig(d.q.1, 2)),
            format!("{} %", sig(100.0 * d.error, 3)),
            format!("{} %", 100.0 * Q_TOLERANCE),
            Verdict::of(d.error <= Q_TOLERANCE),
        ));
    }
    for h in &heads {
        checks.push(Check::new(
            format!("7: Darcy discharge q, constant head (validation), k = {:e} m/s", h.k),
            format!("k i = {} m/s, i = (H₁ − H₂)/L = {}", sig(h.k * h.gradient(), 3), sig(h.gradient(), 3)),
            format!("{} m/s", sig(h.q, 4)),
            format!("{} %", sig(100.0 * h.error(), 3)),
            format!("{} %", 100.0 * Q_TOLERANCE),
            Verdict::of(h.error().abs() <= Q_TOLERANCE),
        ));
    }
    checks.push(match measured {
        Some(m) => Check::new(
            "8: critical gradient (first lift of the block)",
            format!("i_c = (1 − n)(G_s − 1) = {}", sig(i_c, 3)),
            sig(m, 3),
            format!("{} %", sig(100.0 * (m / i_c - 1.0), 3)),
            format!("{} %", 100.0 * IC_TOLERANCE),
            Verdict::of((m / i_c - 1.0).abs() <= IC_TOLERANCE),
        ),
        None => Check::new(
            "8: critical gradient (first lift of the block)",
            format!("i_c = {}", sig(i_c, 3)),
            format!("no lift up to {} i_c", LAST_RATIO),
            "",
            format!("{} %", 100.0 * IC_TOLERANCE),
            Verdict::Fail,
        ),
    });
    let mut profile = Table {
        title: "Case 6: row averages over t = 0.2–0.3 s".into(),
        header: ["y [m]", "p_w [Pa]", "γ_w z [Pa]", "σ′_v [Pa]", "γ′ z [Pa]"].map(String::from).to_vec(),
        rows: Vec::new(),
    };
    let gamma_b = (1.0 - N) * (RHO_S - RHO_W) * 9.81;
    for &(y, p, s) in &col.rows {
        profile.rows.push(vec![
            sig(y, 3),
            sig(p, 4),
            sig(RHO_W * G0 * (0.1 - y), 4),
            sig(s, 4),
            sig(gamma_b * (0.1 - y), 4),
        ]);
    }
    let stepped = Table {
        title: format!(
            "Case 8: gradient steps of {STEP_TIME} s (lifts: rises faster than {LIFT_SPEED:e} m/s over the second half)"
        ),
        header: ["i / i_c", "mean rise since t = 0 [m]", "speed, second half [m/s]", "lifts"]
            .map(String::from)
            .to_vec(),
        rows: steps
            .iter()
            .map(|s| {
                vec![
                    sig(s.ratio, 3),
                    sig(s.rise, 3),
                    sig(s.speed, 3),
                    if s.lifts { "yes" } else { "no" }.into(),
                ]
            })
            .collect(),
    };
    let head_table = Table {
        title: format!(
            "Case 7, constant head: means over the last {} s; i and q/(k i) − 1 from the reservoir heads \
             (checked), the free-surface levels and the taps at x = {} and {} m (reported)",
            crate::permeameter::WINDOW,
            crate::permeameter::TAPS.0,
            crate::permeameter::TAPS.1
        ),
        header: [
            "k [m/s]",
            "q [m/s]",
            "heads H₁, H₂ [m]",
            "i, error",
            "levels h₁, h₂ [m]",
            "i, error",
            "taps [m]",
            "i, error",
            "added, removed",
        ]
        .map(String::from)
        .to_vec(),
        rows: heads
            .iter()
            .map(|h| {
                let pair = |a: (f64, f64)| format!("{}, {}", sig(a.0, 4), sig(a.1, 4));
                let ie = |i: f64, e: f64| format!("{}, {} %", sig(i, 3), sig(100.0 * e, 3));
                vec![
                    format!("{:e}", h.k),
                    sig(h.q, 4),
                    pair(h.heads),
                    ie(h.gradient(), h.error()),
                    pair(h.levels),
                    ie(h.level_gradient(), h.level_error()),
                    pair(h.taps),
                    ie(h.tap_gradient(), h.tap_error()),
                    format!("{}, {}", h.added, h.removed),
                ]
            })
            .collect(),
    };
    let setup = format!(
        "Full resolution dx = {} mm (the coarse tests use 5 mm), E = 0.84 MPa as shipped. \
         Density convention: soil particles carry the partial density (1 − n) ρ_s, water \
         particles ρ_w; the soil's stress is the effective stress. Case 6: `saturated_column.ron` \
         (0.1 m of sand, n = 0.4, ρ_s = 2650 kg/m³, water level at the surface) to t = 0.3 s, \
         row averages over the last 0.1 s. Case 7: `permeameter.ron` (held sand, periodic \
         seepage cell, i = 0.5) for k = 10⁻³ and 10⁻² m/s to t = 0.05 s, an implementation \
         check (the imposed i on a uniform mixture has the coded drag law's steady state \
         q = k i by construction; the run shows the SPH sums reach it); and \
         `permeameter_head.ron` (held slab 0.05 m long under a lid between a reservoir held at \
         0.10 m and an overflow at 0.075 m) to t = 0.4 and 0.25 s, means over the last 0.1 s, i \
         from the heads p/γ_w + y of the two reservoirs. Case 8: \
         `upward_seepage.ron`, the gradient across the sand raised from {FIRST_RATIO} i_c in \
         steps of {STEP_RATIO} i_c every {STEP_TIME} s in one run until the block lifts; the \
         critical gradient is taken midway between the last step at rest and the first that lifts.",
        DX * 1000.0
    );
    let details = serde_json::json!({
        "column": col, "darcy": darcys, "constant_head": heads, "upward_steps": steps, "critical_gradient": measured, "i_c": i_c,
    });
    let mut r = CaseReport::new(Case::Seepage, setup, checks, details);
    r.tables.push(profile);
    r.tables.push(head_table);
    r.tables.push(stepped);
    r.runs = runs;
    Ok(r)
}

#[cfg(test)]
mod tests {
    #[test]
    fn critical_gradient_of_the_shipped_sand() {
        assert!((super::critical_gradient() - 0.99).abs() < 1e-12);
    }

    #[test]
    fn the_imposed_gradient_is_the_scenario_rule() {
        // upward_seepage.ron: i_imposed = 0.8415 (= i_c across the sand) gives
        // ∇p̄ = ρ_w g − γ_w i with γ_w = ρ_w 9.81
        let g = super::imposed_gradient(1.0);
        assert!((g.y - (-9810.0 - 0.8415 * 9810.0)).abs() < 1e-9, "{g}");
        assert_eq!(g.x, 0.0);
    }
}
