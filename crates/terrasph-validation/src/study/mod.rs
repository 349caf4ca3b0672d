//! `terrasph study`: a case run over a grid of numerical knobs, each setting's error against
//! the converged solution set beside its cost.
//!
//! A [`Grid`] lists values per knob (resolution, kernel, integrator, density diffusion δ,
//! CFL); every combination is one [`Point`]. The case's observable (a short vector: the
//! dam-break front at T = 1, 1.5, 2, 2.5; the still-water pressure at two probes; the
//! Poiseuille speed at y = L/4, L/2, 3L/4; the column-collapse run-out and height at the wall)
//! is measured at the end of each run. The **converged solution** is the mean of the
//! observable over the runs at the finest resolution of the grid (all other knobs averaged, so
//! that no setting is favoured); a point's **error** is the mean relative distance of its
//! observable to it. SPH runs ahead of the dam-break experiments, so cruder, more dissipative
//! settings could look better against them: the distance to the experiment (or the analytic
//! solution) is reported beside the error, never instead of it. The **convergence order** of
//! each knob setting is the self-convergence order from three successive resolutions in a
//! constant ratio r, p = ln(|o₁ − o₂| / |o₂ − o₃|) / ln r, which needs no reference.
//!
//! [`run`] writes `study.md`, `study.json`, `study.png` (drawn by `terrasph-render`: error
//! against wall time on log₁₀ axes, one marker per setting, the Pareto front dashed and its
//! points ringed) and the same plot as `study.svg`.

use std::path::Path;
use std::time::Instant;

use glam::DVec2;
use serde::Serialize;
use terrasph_engine::Simulation;

use crate::data::{interp, read_series};
use crate::svg::{LegendAt, Marker, PALETTE, Plot};
use crate::{RunSpec, ValidationError, dam_break, data_path, poiseuille, sig, sig_trim};

/// A case the study can run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StudyCase {
    /// Dam-break surge front (`dam_break.ron`), resolution L/dx with L = 0.146 m.
    DamBreak,
    /// Still-water pressure (`hydrostatic.ron`), resolution H/dx with H = 1 m.
    StillWater,
    /// Poiseuille profile (`poiseuille.ron`), resolution = particles across the channel.
    Poiseuille,
    /// Granular column-collapse run-out (`column_collapse.ron`), resolution H₀/dx, H₀ = 0.1 m.
    ColumnCollapse,
}

impl StudyCase {
    /// Every case.
    pub const ALL: [StudyCase; 4] =
        [StudyCase::DamBreak, StudyCase::StillWater, StudyCase::Poiseuille, StudyCase::ColumnCollapse];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            StudyCase::DamBreak => "dam-break",
            StudyCase::StillWater => "still-water",
            StudyCase::Poiseuille => "poiseuille",
            StudyCase::ColumnCollapse => "column-collapse",
        }
    }

    /// Every command-line name.
    pub fn names() -> Vec<&'static str> {
        StudyCase::ALL.iter().map(|c| c.name()).collect()
    }

    fn scenario(self) -> &'static str {
        match self {
            StudyCase::DamBreak => "dam_break.ron",
            StudyCase::StillWater => "hydrostatic.ron",
            StudyCase::Poiseuille => "poiseuille.ron",
            StudyCase::ColumnCollapse => "column_collapse.ron",
        }
    }

    /// The length the resolution divides \[m\]: dx = length / resolution.
    pub fn length(self) -> f64 {
        match self {
            StudyCase::DamBreak => dam_break::L,
            StudyCase::StillWater => 1.0,
            StudyCase::Poiseuille => poiseuille::WIDTH,
            StudyCase::ColumnCollapse => COLUMN_H0,
        }
    }

    /// What the resolution counts, for the table header.
    fn resolution_name(self) -> &'static str {
        match self {
            StudyCase::DamBreak => "L/dx",
            StudyCase::StillWater => "H/dx",
            StudyCase::Poiseuille => "L/dx (across)",
            StudyCase::ColumnCollapse => "H₀/dx",
        }
    }

    /// Simulated end time \[s\].
    pub fn end_time(self) -> f64 {
        match self {
            StudyCase::DamBreak => STUDY_T_END / dam_break::time_scale(),
            StudyCase::StillWater => 1.0,
            StudyCase::Poiseuille => poiseuille::T_END,
            StudyCase::ColumnCollapse => 1.0,
        }
    }

    /// The observable's components, in order.
    pub fn observables(self) -> Vec<String> {
        match self {
            StudyCase::DamBreak => dam_break::T_CHECK.iter().map(|t| format!("Z(T = {t})")).collect(),
            StudyCase::StillWater => vec!["p_mid [Pa]".into(), "p_bottom [Pa]".into()],
            StudyCase::Poiseuille => {
                vec!["u(L/4) [m/s]".into(), "u(L/2) [m/s]".into(), "u(3L/4) [m/s]".into()]
            }
            StudyCase::ColumnCollapse => vec!["(L∞ − L₀)/L₀".into(), "H_wall/H₀".into()],
        }
    }

    /// What "experiment" means for the case.
    fn reference_name(self) -> &'static str {
        match self {
            StudyCase::DamBreak => "Koshizuka & Oka (1996)",
            StudyCase::StillWater => "hydrostatic p = ρ₀ g (H − y)",
            StudyCase::Poiseuille => "analytic u = F/(2ν) y (L − y)",
            StudyCase::ColumnCollapse => "experiment: full height kept at the wall (H_wall = H₀)",
        }
    }
}

impl std::fmt::Display for StudyCase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for StudyCase {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        StudyCase::ALL.into_iter().find(|c| c.name() == s).ok_or_else(|| {
            format!("unknown study case `{s}` (expected one of: {})", StudyCase::names().join(", "))
        })
    }
}

/// The dam-break study runs to T = 2.6, just past the last check time T = 2.5.
pub const STUDY_T_END: f64 = 2.6;

/// Column height H₀ of `column_collapse.ron` \[m\].
pub const COLUMN_H0: f64 = 0.1;
/// Column length L₀ of `column_collapse.ron` \[m\].
pub const COLUMN_L0: f64 = 0.2;

/// Kernel names accepted by the grid (the scenario's `numerics.kernel` values).
pub const KERNELS: [&str; 2] = ["CubicSpline", "WendlandC2"];
/// Integrator names accepted by the grid (`numerics.integrator`).
pub const INTEGRATORS: [&str; 2] = ["LeapFrog", "Symplectic"];

/// The knob values to combine.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Grid {
    /// Resolutions (particles per the case's length).
    pub resolutions: Vec<u32>,
    /// Kernels.
    pub kernels: Vec<String>,
    /// Integrators.
    pub integrators: Vec<String>,
    /// Density diffusion δ values.
    pub deltas: Vec<f64>,
    /// CFL factors.
    pub cfls: Vec<f64>,
    /// Verlet skins of the neighbour grid (`numerics.neighbour_skin`; 0 = rebuilt every step).
    pub skins: Vec<f64>,
}

impl Default for Grid {
    /// Resolutions 10, 20, 40; the scenario's other knobs (cubic spline, leap-frog, δ = 0,
    /// CFL 0.25).
    fn default() -> Self {
        Grid {
            resolutions: vec![10, 20, 40],
            kernels: vec![KERNELS[0].into()],
            integrators: vec![INTEGRATORS[0].into()],
            deltas: vec![0.0],
            cfls: vec![0.25],
            skins: vec![0.0],
        }
    }
}

impl Grid {
    /// Parse `KEY=V1,V2,...` entries (`res`, `kernel`, `integrator`, `delta`, `cfl`, `skin`) over the
    /// defaults; each entry replaces that knob's list.
    pub fn parse(entries: &[String]) -> Result<Grid, String> {
        let mut g = Grid::default();
        for e in entries {
            let Some((key, values)) = e.split_once('=') else {
                return Err(format!("--grid {e}: expected KEY=V1,V2 (e.g. res=10,20,40)"));
            };
            let vals: Vec<&str> = values.split(',').map(str::trim).filter(|v| !v.is_empty()).collect();
            if vals.is_empty() {
                return Err(format!("--grid {e}: no values after `=`"));
            }
            let num = |v: &str| -> Result<f64, String> {
                v.parse::<f64>().map_err(|_| format!("--grid {e}: `{v}` is not a number"))
            };
            // numbers, each passing `ok`, else the message `bad` makes of it
            let in_range = |vals: &[&str], ok: fn(f64) -> bool, bad: &dyn Fn(f64) -> String| {
                vals.iter()
                    .map(|v| num(v).and_then(|x| if ok(x) { Ok(x) } else { Err(bad(x)) }))
                    .collect::<Result<Vec<f64>, String>>()
            };
            let name = |v: &str, allowed: &[&str]| -> Result<String, String> {
                allowed
                    .iter()
                    .find(|a| a.eq_ignore_ascii_case(v))
                    .map(|a| a.to_string())
                    .ok_or_else(|| format!("--grid {e}: `{v}` is not one of {}", allowed.join(", ")))
            };
            match key.trim() {
                "res" | "resolution" => {
                    g.resolutions = vals
                        .iter()
                        .map(|v| match v.parse::<u32>() {
                            Ok(n) if n >= 2 => Ok(n),
                            _ => Err(format!("--grid {e}: `{v}` is not a resolution (an integer ≥ 2)")),
                        })
                        .collect::<Result<_, _>>()?
                }
                "kernel" => g.kernels = vals.iter().map(|v| name(v, &KERNELS)).collect::<Result<_, _>>()?,
                "integrator" => {
                    g.integrators = vals.iter().map(|v| name(v, &INTEGRATORS)).collect::<Result<_, _>>()?
                }
                "delta" | "density_diffusion" => {
                    g.deltas = in_range(&vals, |d| (0.0..=1.0).contains(&d), &|d| {
                        format!("--grid {e}: δ = {d} is outside [0, 1]")
                    })?
                }
                "cfl" => {
                    g.cfls = in_range(&vals, |c| c > 0.0 && c <= 1.0, &|c| {
                        format!("--grid {e}: CFL {c} is outside (0, 1]")
                    })?
                }
                "skin" | "neighbour_skin" => {
                    g.skins = in_range(&vals, |x| (0.0..=1.0).contains(&x), &|x| {
                        format!("--grid {e}: skin {x} is outside [0, 1]")
                    })?
                }
                other => {
                    return Err(format!(
                        "--grid {e}: unknown knob `{other}` (expected res, kernel, integrator, delta, cfl, skin)"
                    ));
                }
            }
        }
        g.resolutions.sort_unstable();
        g.resolutions.dedup();
        Ok(g)
    }

    /// Every combination, resolution varying slowest (coarse runs first).
    pub fn settings(&self) -> Vec<Setting> {
        let mut out = Vec::new();
        for &resolution in &self.resolutions {
            for kernel in &self.kernels {
                for integrator in &self.integrators {
                    for &delta in &self.deltas {
                        for &cfl in &self.cfls {
                            for &skin in &self.skins {
                                out.push(Setting {
                                    resolution,
                                    kernel: kernel.clone(),
                                    integrator: integrator.clone(),
                                    delta,
                                    cfl,
                                    skin,
                                });
                            }
                        }
                    }
                }
            }
        }
        out
    }

    /// The `--grid` arguments that give this grid.
    pub fn args(&self) -> String {
        let join = |v: Vec<String>| v.join(",");
        format!(
            "--grid res={} --grid kernel={} --grid integrator={} --grid delta={} --grid cfl={}{}",
            join(self.resolutions.iter().map(|r| r.to_string()).collect()),
            self.kernels.join(","),
            self.integrators.join(","),
            join(self.deltas.iter().map(|d| sig_trim(*d, 6)).collect()),
            join(self.cfls.iter().map(|c| sig_trim(*c, 6)).collect()),
            if self.skins == [0.0] {
                String::new()
            } else {
                format!(" --grid skin={}", join(self.skins.iter().map(|c| sig_trim(*c, 6)).collect()))
            },
        )
    }
}

/// One combination of knob values.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Setting {
    /// Particles per the case's length.
    pub resolution: u32,
    /// Kernel name.
    pub kernel: String,
    /// Integrator name.
    pub integrator: String,
    /// Density diffusion δ \[-\].
    pub delta: f64,
    /// CFL factor \[-\].
    pub cfl: f64,
    /// Verlet skin of the neighbour grid \[-\] (fraction of 2h; 0 = rebuilt every step).
    pub skin: f64,
}

impl Setting {
    /// The knobs other than the resolution, as a label (`WendlandC2, Symplectic, δ = 0.1,
    /// CFL 0.25`, and `, skin 0.2` with a neighbour skin).
    pub fn knobs(&self) -> String {
        let skin = if self.skin > 0.0 { format!(", skin {}", sig_trim(self.skin, 6)) } else { String::new() };
        format!(
            "{}, {}, δ = {}, CFL {}{skin}",
            self.kernel,
            self.integrator,
            sig_trim(self.delta, 6),
            sig_trim(self.cfl, 6)
        )
    }

    /// The `--set` overrides of this setting for `case`.
    pub fn sets(&self, case: StudyCase) -> Vec<String> {
        let mut sets = vec![
            format!("resolution.dx={}", sig_trim(case.length() / self.resolution as f64, 8)),
            format!("time.end={}", sig_trim(case.end_time(), 8)),
            format!("time.cfl={}", sig_trim(self.cfl, 6)),
            format!("numerics.kernel={}", self.kernel),
            format!("numerics.integrator={}", self.integrator),
            format!("numerics.density_diffusion={}", sig_trim(self.delta, 6)),
        ];
        if self.skin > 0.0 {
            sets.push(format!("numerics.neighbour_skin={}", sig_trim(self.skin, 6)));
        }
        sets
    }
}

/// One run of the study.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    /// The knob values.
    pub setting: Setting,
    /// The equivalent `terrasph run` command.
    pub command: String,
    /// Particles (walls included).
    pub particles: usize,
    /// Steps taken.
    pub steps: u64,
    /// Wall time of the stepping \[s\].
    pub wall_time: f64,
    /// particles × steps / wall time \[1/s\].
    pub particle_steps_per_second: f64,
    /// Builds of the neighbour grid per evaluation of the rates \[-\] (1 without a skin).
    pub rebuild_fraction: f64,
    /// The observable (see [`StudyCase::observables`]); empty if the run failed.
    pub observable: Vec<f64>,
    /// Mean relative distance of the observable to the converged solution \[-\].
    pub error: f64,
    /// Mean relative distance to the experiment or analytic solution \[-\].
    pub experiment: f64,
    /// Whether the point is on the Pareto front of (wall time, error).
    pub pareto: bool,
    /// Why the run failed, if it did.
    pub failed: Option<String>,
}

/// The self-convergence order of one knob setting.
#[derive(Clone, Debug, Serialize)]
pub struct Order {
    /// The knobs (resolution aside).
    pub knobs: String,
    /// The three resolutions used.
    pub resolutions: [u32; 3],
    /// ln(|o₁ − o₂| / |o₂ − o₃|) / ln r \[-\].
    pub order: f64,
}

/// A finished study.
#[derive(Clone, Debug, Serialize)]
pub struct Study {
    /// The case.
    pub case: StudyCase,
    /// The grid.
    pub grid: Grid,
    /// The command that made it.
    pub command: String,
    /// Every run, in grid order.
    pub points: Vec<Point>,
    /// The converged solution (mean at the finest resolution).
    pub reference: Vec<f64>,
    /// Self-convergence orders, per knob setting and triple of resolutions.
    pub orders: Vec<Order>,
    /// One sentence per knob with two or more values: its effect on error and cost.
    pub effects: Vec<String>,
    /// Threads used.
    pub threads: usize,
    /// Wall time of the whole study \[s\].
    pub wall_time: f64,
}

/// Relative distance of `o` to `r`, component-wise mean of |o − r| / |r| \[-\].
pub fn rel_distance(o: &[f64], r: &[f64]) -> f64 {
    if o.len() != r.len() || o.is_empty() {
        return f64::NAN;
    }
    o.iter().zip(r).map(|(a, b)| (a - b).abs() / b.abs().max(1e-300)).sum::<f64>() / o.len() as f64
}

/// Indices of the points on the Pareto front of (cost, error): no other point is at most as
/// costly and at most as wrong and better in one of them. Non-finite points are never on it.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let ok = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    (0..points.len())
        .filter(|&i| {
            ok(&points[i])
                && !points.iter().enumerate().any(|(j, q)| {
                    j != i
                        && ok(q)
                        && q.0 <= points[i].0
                        && q.1 <= points[i].1
                        && (q.0 < points[i].0 || q.1 < points[i].1)
                })
        })
        .collect()
}

/// Self-convergence order from observables at three resolutions each a factor `ratio` finer:
/// log(|o₁ − o₂| / |o₂ − o₃|) / log(ratio), with |a − b| = Σ_c |a_c − b_c| / |o₃,c| (every
/// difference scaled by the finest run).
pub fn self_convergence_order(o1: &[f64], o2: &[f64], o3: &[f64], ratio: f64) -> f64 {
    let d = |a: &[f64], b: &[f64]| -> f64 {
        a.iter().zip(b).zip(o3).map(|((x, y), s)| (x - y).abs() / s.abs().max(1e-300)).sum()
    };
    if o1.len() != o3.len() || o2.len() != o3.len() || o3.is_empty() {
        return f64::NAN;
    }
    (d(o1, o2) / d(o2, o3)).ln() / ratio.ln()
}

/// Measure the observable of a finished run and its distance to the experiment or analytic
/// solution. `probes` are the probe rows recorded during the run.
fn measure(case: StudyCase, sim: &mut Simulation<DVec2>, ko: &[(f64, f64)]) -> (Vec<f64>, f64) {
    match case {
        StudyCase::DamBreak => {
            let ts = dam_break::time_scale();
            let col = probe_column(sim, "front").unwrap_or(1);
            let series: Vec<(f64, f64)> =
                sim.probe_history().iter().map(|r| (r[0] * ts, r[col] / dam_break::L)).collect();
            let z: Vec<f64> =
                dam_break::T_CHECK.iter().map(|&t| interp(&series, t).unwrap_or(f64::NAN)).collect();
            let zk: Vec<f64> =
                dam_break::T_CHECK.iter().map(|&t| interp(ko, t).unwrap_or(f64::NAN)).collect();
            let e = rel_distance(&z, &zk);
            (z, e)
        }
        StudyCase::StillWater => {
            let (c1, c2) =
                (probe_column(sim, "p_mid").unwrap_or(1), probe_column(sim, "p_bottom").unwrap_or(2));
            // mean over the last fifth of the run (the start-up ringing has decayed)
            let rows = sim.probe_history();
            let t_end = rows.last().map_or(0.0, |r| r[0]);
            let late: Vec<&Vec<f64>> = rows.iter().filter(|r| r[0] >= 0.8 * t_end).collect();
            let mean = |c: usize| late.iter().map(|r| r[c]).sum::<f64>() / late.len().max(1) as f64;
            let p = vec![mean(c1), mean(c2)];
            let exact = [1000.0 * 9.81 * 0.5, 1000.0 * 9.81 * 0.95];
            let e = rel_distance(&p, &exact);
            (p, e)
        }
        StudyCase::Poiseuille => {
            let prof = poiseuille::measure(sim, "study");
            let layers: Vec<(f64, f64)> = prof.layers.iter().map(|l| (l.y, l.u)).collect();
            let w = poiseuille::WIDTH;
            let u: Vec<f64> = [0.25 * w, 0.5 * w, 0.75 * w]
                .iter()
                .map(|&y| interp(&layers, y).unwrap_or(f64::NAN))
                .collect();
            (u, prof.rms_error)
        }
        StudyCase::ColumnCollapse => {
            let dx = sim.world.resource::<terrasph_engine::SimConfig<DVec2>>().dx;
            let ps = sim.particles();
            let soil: Vec<DVec2> = ps.iter().filter(|p| !sim.is_boundary(p.material)).map(|p| p.x).collect();
            // front: farthest soil particle with a neighbour within 1.5 dx (isolated grains excluded)
            let front = soil
                .iter()
                .filter(|a| soil.iter().any(|b| *b != **a && (*b - **a).length() < 1.5 * dx))
                .map(|a| a.x + 0.5 * dx)
                .fold(f64::NEG_INFINITY, f64::max);
            let height = soil.iter().filter(|a| a.x < 2.0 * dx).map(|a| a.y + 0.5 * dx).fold(0.0, f64::max);
            let o = vec![(front - COLUMN_L0) / COLUMN_L0, height / COLUMN_H0];
            let e = (o[1] - 1.0).abs();
            (o, e)
        }
    }
}

fn probe_column(sim: &Simulation<DVec2>, name: &str) -> Option<usize> {
    let set = sim.world.resource::<terrasph_engine::probes::ProbeSet<DVec2>>();
    let mut col = 1;
    for p in &set.probes {
        let cols = p.columns();
        if let Some(k) = cols.iter().position(|c| c.0 == name) {
            return Some(col + k);
        }
        col += cols.len();
    }
    None
}

/// Run the study of `case` over `grid`; write `study.md`, `study.json`, `study.png` and
/// `study.svg` into `out`.
pub fn run(
    case: StudyCase,
    grid: &Grid,
    out: &Path,
    progress: &mut dyn FnMut(&str),
) -> Result<Study, ValidationError> {
    let start = Instant::now();
    std::fs::create_dir_all(out)
        .map_err(|error| terrasph_io::OutputError::CreateDir { path: out.to_path_buf(), error })?;
    let ko = read_series(&data_path(dam_break::KO_FILE))?.points;
    let settings = grid.settings();
    let total = settings.len();
    let mut points = Vec::with_capacity(total);
    for (k, setting) in settings.into_iter().enumerate() {
        let spec = RunSpec {
            label: format!(
                "[{}/{total}] {} = {}, {}",
                k + 1,
                case.resolution_name(),
                setting.resolution,
                setting.knobs()
            ),
            scenario: case.scenario(),
            sets: setting.sets(case),
        };
        let mut sim = spec.build()?;
        let probe_every = match case {
            StudyCase::DamBreak => dam_break::DT_PROBE / dam_break::time_scale(),
            _ => case.end_time() / 100.0,
        };
        sim.record_probes(probe_every);
        let particles = sim.particle_count();
        progress(&format!(
            "{case} {}: {particles} particles to t = {} s",
            spec.label,
            sig(case.end_time(), 4)
        ));
        let t0 = Instant::now();
        let failed = sim.run(|_| true).err().map(|e| e.to_string());
        let wall_time = t0.elapsed().as_secs_f64();
        let steps = sim.clock().step;
        let rebuild_fraction = {
            let skin = &sim.world.resource::<terrasph_engine::ParticleCache<DVec2>>().skin;
            skin.rebuilds as f64 / skin.uses.max(1) as f64
        };
        match &failed {
            Some(e) => progress(&format!("{case} {}: FAILED after {steps} steps: {e}", spec.label)),
            None => progress(&format!("{case} {}: {steps} steps, {} s", spec.label, sig(wall_time, 3))),
        }
        let (observable, experiment) =
            if failed.is_none() { measure(case, &mut sim, &ko) } else { (Vec::new(), f64::NAN) };
        points.push(Point {
            command: spec.command(),
            setting,
            particles,
            steps,
            wall_time,
            particle_steps_per_second: particles as f64 * steps as f64 / wall_time,
            rebuild_fraction,
            observable,
            error: f64::NAN,
            experiment,
            pareto: false,
            failed,
        });
    }
    let finest = *grid.resolutions.last().unwrap_or(&0);
    let n_obs = case.observables().len();
    let fine: Vec<&Point> =
        points.iter().filter(|p| p.setting.resolution == finest && p.observable.len() == n_obs).collect();
    let reference: Vec<f64> = (0..n_obs)
        .map(|c| fine.iter().map(|p| p.observable[c]).sum::<f64>() / fine.len().max(1) as f64)
        .collect();
    for p in &mut points {
        p.error = rel_distance(&p.observable, &reference);
    }
    let front = pareto_front(&points.iter().map(|p| (p.wall_time, p.error)).collect::<Vec<_>>());
    for i in front {
        points[i].pareto = true;
    }
    let orders = orders(grid, &points);
    let effects = effects(grid, &points);
    let command = format!("terrasph study {} {} --out {}", case.name(), grid.args(), out.display());
    let study = Study {
        case,
        grid: grid.clone(),
        command,
        points,
        reference,
        orders,
        effects,
        threads: rayon::current_num_threads(),
        wall_time: start.elapsed().as_secs_f64(),
    };
    terrasph_io::atomic_write(&out.join("study.md"), study.to_markdown().as_bytes())?;
    terrasph_io::atomic_write(&out.join("study.svg"), study.plot().to_svg().as_bytes())?;
    crate::svg::write_png(out, "study.png", &study.plot_png())?;
    let json = serde_json::to_string_pretty(&study).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
    terrasph_io::atomic_write(&out.join("study.json"), json.as_bytes())?;
    Ok(study)
}

/// Self-convergence orders of each knob setting over every triple of successive resolutions
/// in a constant ratio r (within 3 %): p = ln(|o₁ − o₂| / |o₂ − o₃|) / ln r.
fn orders(grid: &Grid, points: &[Point]) -> Vec<Order> {
    let mut out = Vec::new();
    let knob_sets: Vec<String> = {
        let mut k: Vec<String> = points.iter().map(|p| p.setting.knobs()).collect();
        k.dedup();
        let mut seen = Vec::new();
        for x in k {
            if !seen.contains(&x) {
                seen.push(x);
            }
        }
        seen
    };
    for knobs in knob_sets {
        let at = |r: u32| points.iter().find(|p| p.setting.resolution == r && p.setting.knobs() == knobs);
        for w in grid.resolutions.windows(3) {
            let (r1, r2) = (w[1] as f64 / w[0] as f64, w[2] as f64 / w[1] as f64);
            if (r2 / r1 - 1.0).abs() > 0.03 {
                continue;
            }
            if let (Some(a), Some(b), Some(c)) = (at(w[0]), at(w[1]), at(w[2]))
                && a.failed.is_none()
                && b.failed.is_none()
                && c.failed.is_none()
            {
                out.push(Order {
                    knobs: knobs.clone(),
                    resolutions: [w[0], w[1], w[2]],
                    order: self_convergence_order(
                        &a.observable,
                        &b.observable,
                        &c.observable,
                        (r1 * r2).sqrt(),
                    ),
                });
            }
        }
    }
    out
}

/// Geometric mean of the ratios.
fn geo_mean(r: &[f64]) -> f64 {
    let ok: Vec<f64> = r.iter().copied().filter(|x| x.is_finite() && *x > 0.0).collect();
    if ok.is_empty() {
        return f64::NAN;
    }
    (ok.iter().map(|x| x.ln()).sum::<f64>() / ok.len() as f64).exp()
}

/// Whether `q` is `p` with only the knob `name` changed.
fn twins(name: &str, p: &Point, q: &Point) -> bool {
    let mut s = q.setting.clone();
    match name {
        "kernel" => s.kernel = p.setting.kernel.clone(),
        "integrator" => s.integrator = p.setting.integrator.clone(),
        "δ" => s.delta = p.setting.delta,
        "skin" => s.skin = p.setting.skin,
        _ => s.cfl = p.setting.cfl,
    }
    s == p.setting
}

/// One sentence per knob with several values: the geometric-mean ratio of error and of wall
/// time between matched settings (all other knobs equal), below the finest resolution (whose
/// error is only the spread about the reference).
fn effects(grid: &Grid, points: &[Point]) -> Vec<String> {
    let finest = *grid.resolutions.last().unwrap_or(&0);
    let mut out = Vec::new();
    type Pick = fn(&Setting) -> String;
    let knobs: [(&str, Pick); 5] = [
        ("kernel", |s| s.kernel.clone()),
        ("integrator", |s| s.integrator.clone()),
        ("δ", |s| sig_trim(s.delta, 6)),
        ("CFL", |s| sig_trim(s.cfl, 6)),
        ("skin", |s| sig_trim(s.skin, 6)),
    ];
    for (name, pick) in knobs {
        let mut values: Vec<String> = points.iter().map(|p| pick(&p.setting)).collect();
        values.sort();
        values.dedup();
        if values.len() < 2 {
            continue;
        }
        let base = &values[0];
        for other in &values[1..] {
            let (mut err, mut cost, mut exp) = (Vec::new(), Vec::new(), Vec::new());
            // the largest relative difference of the observables between twins (all
            // resolutions), and the fraction of evaluations that rebuilt the neighbour grid
            let (mut diff, mut rebuilt) = (0.0f64, Vec::new());
            for p in points.iter().filter(|p| pick(&p.setting) == *base) {
                if let Some(q) = points.iter().find(|q| pick(&q.setting) == *other && twins(name, p, q)) {
                    if p.observable.len() == q.observable.len() {
                        for (a, b) in p.observable.iter().zip(&q.observable) {
                            diff = diff.max((a - b).abs() / a.abs().max(1e-300));
                        }
                    }
                    rebuilt.push(q.rebuild_fraction);
                }
            }
            for p in points.iter().filter(|p| pick(&p.setting) == *base && p.setting.resolution < finest) {
                let twin = points.iter().find(|q| pick(&q.setting) == *other && twins(name, p, q));
                if let Some(q) = twin {
                    err.push(q.error / p.error);
                    cost.push(q.wall_time / p.wall_time);
                    exp.push(q.experiment / p.experiment);
                }
            }
            if err.is_empty() {
                continue;
            }
            let extra = if name == "skin" {
                format!(
                    " The observable differs from the run with skin {base} by at most {} (relative, \
                     over every component and resolution); the grid was rebuilt at {} % of the \
                     evaluations on average.",
                    sig(diff, 2),
                    sig(100.0 * rebuilt.iter().sum::<f64>() / rebuilt.len().max(1) as f64, 3)
                )
            } else if name == "CFL" {
                format!(
                    " The observable differs from the run at CFL {base} by at most {} (relative, \
                     every component and resolution).",
                    sig(diff, 2)
                )
            } else {
                String::new()
            };
            out.push(format!(
                "**{name}** {other} instead of {base}: error against the converged solution ×{}, \
                 wall time ×{}, distance to the experiment ×{} (geometric means over {} matched \
                 pairs below the finest resolution).{extra}",
                sig(geo_mean(&err), 3),
                sig(geo_mean(&cost), 3),
                sig(geo_mean(&exp), 3),
                err.len()
            ));
        }
    }
    // Resolution: each doubling.
    let mut err = Vec::new();
    let mut cost = Vec::new();
    for w in grid.resolutions.windows(2) {
        if w[1] == finest {
            continue;
        }
        for p in points.iter().filter(|p| p.setting.resolution == w[0]) {
            let mut s = p.setting.clone();
            s.resolution = w[1];
            if let Some(q) = points.iter().find(|q| q.setting == s) {
                err.push(q.error / p.error);
                cost.push(q.wall_time / p.wall_time);
            }
        }
    }
    if !err.is_empty() {
        let steps = grid.resolutions.len().saturating_sub(1).max(1) as f64;
        let ratio = (*grid.resolutions.last().unwrap_or(&1) as f64
            / *grid.resolutions.first().unwrap_or(&1) as f64)
            .powf(1.0 / steps);
        out.push(format!(
            "**resolution** refined one step of the grid (×{} particles per length): error ×{}, \
             wall time ×{} (geometric means over {} pairs, the finest resolution excluded).",
            sig(ratio, 3),
            sig(geo_mean(&err), 3),
            sig(geo_mean(&cost), 3),
            err.len()
        ));
    }
    out
}

impl Study {
    /// Number of plotted series: distinct knob settings (resolution aside), one legend row each.
    fn series_count(&self) -> usize {
        self.points.iter().map(|p| p.setting.knobs()).collect::<std::collections::BTreeSet<_>>().len()
    }

    /// The report in markdown.
    pub fn to_markdown(&self) -> String {
        let case = self.case;
        let mut s = String::new();
        s.push_str(&format!("# Study: {} — error against wall time\n\n", case.name()));
        s.push_str(&format!("Made by:\n\n```\n{}\n```\n\n", self.command));
        s.push_str(&format!(
            "{} runs on {} thread(s), {} of wall time in all. Scenario `assets/scenarios/{}`, \
             dx = {} m / resolution, run to t = {} s. Observable: {}.\n\n",
            self.points.len(),
            self.threads,
            crate::report::duration(self.wall_time),
            case.scenario(),
            sig_trim(case.length(), 6),
            sig(case.end_time(), 4),
            case.observables().join(", ")
        ));
        s.push_str(&format!(
            "**Error** = mean relative distance of the observable to the converged solution, the \
             mean over the {} runs at the finest resolution ({} = {}): {}. At that resolution the \
             error is only the spread of the settings about their mean. **Experiment** = mean \
             relative distance to {}. Wall times are of a shared, loaded 2-core machine: compare \
             them within this table only.\n\n",
            self.points
                .iter()
                .filter(|p| Some(&p.setting.resolution) == self.grid.resolutions.last())
                .count(),
            case.resolution_name(),
            self.grid.resolutions.last().copied().unwrap_or(0),
            self.reference.iter().map(|r| sig(*r, 5)).collect::<Vec<_>>().join(", "),
            case.reference_name()
        ));
        s.push_str("![error against wall time](study.png)\n\n(also as [study.svg](study.svg))\n\n");
        if !self.effects.is_empty() {
            s.push_str("## Each knob's effect\n\n");
            for e in &self.effects {
                s.push_str(&format!("- {e}\n"));
            }
            s.push('\n');
        }
        if !self.orders.is_empty() {
            s.push_str("## Convergence order with resolution\n\n");
            s.push_str("Self-convergence p = ln(|o₁ − o₂| / |o₂ − o₃|) / ln r from three resolutions in a constant ratio r (differences scaled by the finest of the three).\n\n");
            s.push_str("| knobs | resolutions | p |\n|---|---|---|\n");
            for o in &self.orders {
                s.push_str(&format!(
                    "| {} | {}, {}, {} | {} |\n",
                    o.knobs,
                    o.resolutions[0],
                    o.resolutions[1],
                    o.resolutions[2],
                    sig(o.order, 3)
                ));
            }
            s.push('\n');
        }
        s.push_str("## Every run\n\n");
        s.push_str(&format!(
            "| {} | kernel | integrator | δ | CFL | skin | particles | steps | wall time [s] | particle-steps/s | {} | error [%] | experiment [%] | Pareto |\n",
            case.resolution_name(),
            case.observables().join(" | ")
        ));
        s.push_str(&format!("|{}\n", "---|".repeat(13 + case.observables().len())));
        for p in &self.points {
            let obs = if p.observable.is_empty() {
                vec!["failed".to_string(); case.observables().len()]
            } else {
                p.observable.iter().map(|o| sig(*o, 4)).collect()
            };
            s.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                p.setting.resolution,
                p.setting.kernel,
                p.setting.integrator,
                sig_trim(p.setting.delta, 4),
                sig_trim(p.setting.cfl, 4),
                sig_trim(p.setting.skin, 4),
                p.particles,
                p.steps,
                sig(p.wall_time, 3),
                sig(p.particle_steps_per_second, 3),
                obs.join(" | "),
                sig(100.0 * p.error, 3),
                sig(100.0 * p.experiment, 3),
                if p.pareto { "●" } else { "" }
            ));
        }
        for p in self.points.iter().filter(|p| p.failed.is_some()) {
            s.push_str(&format!(
                "\n**Failed**: {} = {}, {}: {}\n",
                case.resolution_name(),
                p.setting.resolution,
                p.setting.knobs(),
                p.failed.as_deref().unwrap_or("")
            ));
        }
        s.push_str("\nEach run again: `terrasph run` with the `--set` overrides listed in `study.json` (`points[].command`).\n");
        s
    }

    /// Error against wall time on log₁₀ axes for the renderer (PNG): one marker per setting
    /// (colour: kernel and δ; circle: leap-frog, triangle: symplectic), the Pareto front a
    /// dashed line through ringed points.
    pub fn plot_png(&self) -> terrasph_render::XyPlot {
        use terrasph_render::{LegendCorner, MarkerShape, XyPlot};
        let mut plot = XyPlot::new(
            &format!("Study {}: error against cost", self.case.name()),
            "wall time [s]",
            "error against the converged solution [-]",
        );
        plot.x.log = true;
        plot.y.log = true;
        plot.legend = LegendCorner::TopRight;
        let ok =
            |p: &Point| p.wall_time > 0.0 && p.error > 0.0 && p.wall_time.is_finite() && p.error.is_finite();
        let (ys, xs): (Vec<f64>, Vec<f64>) =
            self.points.iter().filter(|p| ok(p)).map(|p| (p.error.log10(), p.wall_time.log10())).unzip();
        if let (Some(lo), Some(hi)) =
            (ys.iter().copied().reduce(f64::min), ys.iter().copied().reduce(f64::max))
        {
            let series = self.series_count();
            // headroom above the data for the legend
            plot.y.range = Some((10f64.powf(lo.floor()), 10f64.powf(hi.ceil() + 0.18 * (series + 2) as f64)));
        }
        if let (Some(lo), Some(hi)) =
            (xs.iter().copied().reduce(f64::min), xs.iter().copied().reduce(f64::max))
        {
            plot.x.range = Some((10f64.powf(lo.floor()), 10f64.powf(hi.ceil())));
        }
        let mut front: Vec<(f64, f64)> =
            self.points.iter().filter(|p| p.pareto && ok(p)).map(|p| (p.wall_time, p.error)).collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        plot.line("Pareto front", front.clone(), [120, 120, 120], true);
        let colour_keys: Vec<String> = {
            let mut c = Vec::new();
            for p in &self.points {
                let k = format!("{}, δ = {}", p.setting.kernel, sig_trim(p.setting.delta, 4));
                if !c.contains(&k) {
                    c.push(k);
                }
            }
            c
        };
        let mut knobs: Vec<String> = Vec::new();
        for p in &self.points {
            if !knobs.contains(&p.setting.knobs()) {
                knobs.push(p.setting.knobs());
            }
        }
        for k in &knobs {
            let pts: Vec<&Point> = self.points.iter().filter(|p| p.setting.knobs() == *k).collect();
            let Some(first) = pts.first() else { continue };
            let ck = format!("{}, δ = {}", first.setting.kernel, sig_trim(first.setting.delta, 4));
            // colour by kernel and δ; by series when those do not vary (e.g. a skin study)
            let key = if colour_keys.len() > 1 {
                colour_keys.iter().position(|c| *c == ck).unwrap_or(0)
            } else {
                knobs.iter().position(|x| x == k).unwrap_or(0)
            };
            let colour = crate::svg::rgb(PALETTE[key % PALETTE.len()]);
            let shape = if first.setting.integrator == "Symplectic" {
                MarkerShape::Triangle
            } else {
                MarkerShape::Circle
            };
            plot.markers(
                k,
                pts.iter().filter(|p| ok(p)).map(|p| (p.wall_time, p.error)).collect(),
                colour,
                shape,
                7.0,
            );
        }
        plot.markers("", front, [0, 0, 0], MarkerShape::Ring, 12.0);
        plot
    }

    /// log₁₀ error against log₁₀ wall time, one marker per setting, the Pareto front dashed.
    pub fn plot(&self) -> Plot {
        let mut plot = Plot::new(
            &format!("Study {}: error against cost", self.case.name()),
            "log₁₀ wall time [s]",
            "log₁₀ error against the converged solution [-]",
        );
        plot.legend = LegendAt::TopRight;
        // headroom above the data for the legend (one decade per four series)
        let ys: Vec<f64> = self.points.iter().map(|p| p.error.log10()).filter(|y| y.is_finite()).collect();
        if let (Some(lo), Some(hi)) =
            (ys.iter().copied().reduce(f64::min), ys.iter().copied().reduce(f64::max))
        {
            let series = self.series_count();
            plot.y_range =
                Some(((2.0 * lo).floor() / 2.0, (2.0 * hi).ceil() / 2.0 + 0.25 * (series + 1) as f64));
        }
        let mut knobs: Vec<String> = Vec::new();
        for p in &self.points {
            if !knobs.contains(&p.setting.knobs()) {
                knobs.push(p.setting.knobs());
            }
        }
        let marker_of =
            |integrator: &str| if integrator == "Symplectic" { Marker::Triangle } else { Marker::Circle };
        let log = |p: &Point| (p.wall_time.log10(), p.error.log10());
        let mut front: Vec<(f64, f64)> = self
            .points
            .iter()
            .filter(|p| p.pareto)
            .map(log)
            .filter(|q| q.0.is_finite() && q.1.is_finite())
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        plot.line("Pareto front", front, "#888888", true);
        let colour_keys: Vec<String> = {
            let mut c = Vec::new();
            for p in &self.points {
                let k = format!("{}, δ = {}", p.setting.kernel, sig_trim(p.setting.delta, 4));
                if !c.contains(&k) {
                    c.push(k);
                }
            }
            c
        };
        for k in &knobs {
            let pts: Vec<&Point> = self.points.iter().filter(|p| p.setting.knobs() == *k).collect();
            let Some(first) = pts.first() else { continue };
            let ck = format!("{}, δ = {}", first.setting.kernel, sig_trim(first.setting.delta, 4));
            let colour = PALETTE[colour_keys.iter().position(|c| *c == ck).unwrap_or(0) % PALETTE.len()];
            let data: Vec<(f64, f64)> =
                pts.iter().map(|p| log(p)).filter(|q| q.0.is_finite() && q.1.is_finite()).collect();
            plot.markers(k, data, colour, marker_of(&first.setting.integrator), 5.0);
        }
        plot
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_parses_and_combines() {
        let g = Grid::parse(&[
            "res=40,10,20".into(),
            "kernel=cubicspline,WendlandC2".into(),
            "integrator=Symplectic".into(),
            "delta=0,0.1".into(),
        ])
        .unwrap();
        assert_eq!(g.resolutions, vec![10, 20, 40]);
        assert_eq!(g.kernels, vec!["CubicSpline", "WendlandC2"]);
        let s = g.settings();
        assert_eq!(s.len(), 3 * 2 * 2);
        assert_eq!(s[0].resolution, 10);
        assert_eq!(s[11].resolution, 40);
        assert_eq!(
            s[1].sets(StudyCase::DamBreak),
            vec![
                "resolution.dx=0.0146",
                "time.end=0.22428502",
                "time.cfl=0.25",
                "numerics.kernel=CubicSpline",
                "numerics.integrator=Symplectic",
                "numerics.density_diffusion=0.1"
            ]
        );
        assert_eq!(
            Grid::parse(&["kernel=Gauss".into()]),
            Err("--grid kernel=Gauss: `Gauss` is not one of CubicSpline, WendlandC2".into())
        );
        assert_eq!(
            Grid::parse(&["h=1.3".into()]),
            Err("--grid h=1.3: unknown knob `h` (expected res, kernel, integrator, delta, cfl, skin)".into())
        );
        assert!(Grid::parse(&["delta=2".into()]).is_err());
        assert!(Grid::parse(&["res=1".into()]).is_err());
    }

    #[test]
    fn pareto_front_keeps_the_undominated() {
        // (cost, error)
        let pts = [(1.0, 0.5), (2.0, 0.2), (3.0, 0.3), (4.0, 0.05), (1.0, 0.6), (f64::NAN, 0.0)];
        assert_eq!(pareto_front(&pts), vec![0, 1, 3]);
    }

    #[test]
    fn self_convergence_order_of_a_second_order_sequence() {
        // o(h) = 1 + h² with h = 1, 1/2, 1/4
        let o = |h: f64| vec![1.0 + h * h, 2.0 + 2.0 * h * h];
        let p = self_convergence_order(&o(1.0), &o(0.5), &o(0.25), 2.0);
        assert!((p - 2.0).abs() < 0.05, "{p}");
    }
}
