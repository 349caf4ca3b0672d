//! The command line: clap types for `terrasph run`, `terrasph check`, `terrasph validate` and
//! `terrasph render`.

use std::num::NonZeroUsize;
use std::path::PathBuf;

use clap::builder::TypedValueParser as _;
use clap::{Args, Parser, Subcommand};
use terrasph_render::{Slice, ViewAxis};
use terrasph_validation::Case;

const EXAMPLES: &str = "\
Examples:
  terrasph check assets/scenarios/dam_break.ron
  terrasph run assets/scenarios/dam_break.ron --out out/dam --set time.end=0.5 --threads 4
  terrasph validate hydrostatic poiseuille --out validation/report
  terrasph run assets/scenarios/dam_break.ron --out out/dam --checkpoint-every 0.1
  terrasph run --resume out/dam
  terrasph study dam-break --grid res=14,20,28 --grid kernel=CubicSpline,WendlandC2
  terrasph run assets/scenarios/dam_break.ron --preset fast

Exit status: 0 success, 1 the run failed while stepping (e.g. instability),
2 bad input (scenario, --set, missing file, unwritable output, unusable checkpoint),
130 interrupted by Ctrl-C (a checkpoint is written; continue with --resume).
Logging: RUST_LOG (e.g. RUST_LOG=debug) overrides -v/-vv/--quiet.";

/// Soil–water interaction by smoothed particle hydrodynamics (2D, and 3D scenes with `dimensions: 3`).
///
/// Reads a scenario file (RON), runs it, and writes particle frames (VTU,
/// CSV), probe time series and a JSON summary to an output folder.
#[derive(Debug, Parser)]
#[command(name = "terrasph", version, after_help = EXAMPLES, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
    /// How much to log.
    #[command(flatten)]
    pub verbosity: Verbosity,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario and write frames, probes and a summary.
    #[command(after_help = "Example:\n  terrasph run assets/scenarios/hydrostatic.ron --set time.end=0.5")]
    Run(RunArgs),
    /// Check a scenario (parse, --set, validate, build the scene) without running it.
    #[command(
        after_help = "Example:\n  terrasph check assets/scenarios/dam_break.ron --set resolution.dx=0.02"
    )]
    Check(CheckArgs),
    /// Run the validation cases of validation/README.md at full resolution and write a report.
    ///
    /// Writes report.md, results.json and one SVG figure per case into the output folder and
    /// prints the table of checks. Exit status 0 if every check passes, 1 if any fails.
    /// Progress goes to stderr: case i of n, and each run's simulated time and ETA (a bar on a
    /// terminal, a line every 5 s otherwise).
    ///
    /// A case whose run goes unstable is reported as failing, with the error, and the cases
    /// after it still run; the report is rewritten after every case.
    ///
    /// Without a CASE it runs all nine, about 4 h 20 min. Measured on the project's 2-core
    /// machine on 1 thread: hydrostatic 47 s, dam-break 2 min 08 s, poiseuille 12 s
    /// (2026-12-16), column-collapse 10 min, slope-and-cut 15 min, seepage 19 min, jet
    /// 71 min (2026-12-22, each beside another run), axisymmetric-collapse (3D) 36 min
    /// (2026-12-24, beside other runs); dam-break-obstacle (3D) about 1 h 38 min (its run
    /// on 2 threads, 54 min, times the 3D speed-up of 1.8, 2026-12-24).
    #[command(after_help = "Example:\n  terrasph validate dam-break --out validation/report")]
    Validate(ValidateArgs),
    /// Run a case over a grid of numerical knobs: error against wall time.
    ///
    /// Every combination of the --grid values is one run. Writes study.md (the table, each
    /// knob's effect, the convergence orders), study.json and study.png / study.svg (log-log
    /// error against wall time, Pareto front dashed) into the output folder.
    #[command(
        after_help = "Example:\n  terrasph study dam-break --grid res=10,20,40 --grid kernel=CubicSpline,WendlandC2 \\\n    --grid integrator=LeapFrog,Symplectic --grid delta=0,0.1 --out validation/study/dam_break"
    )]
    Study(StudyArgs),
    /// Draw the saved CSV frames of a run as PNG pictures and an animated GIF.
    ///
    /// Reads OUT_DIR/csv/frame_*.csv (and the particle spacing from OUT_DIR/scenario.ron),
    /// writes OUT_DIR/png/frame_NNNNNN.png and OUT_DIR/animation.gif. With a field, the colour
    /// range is the field's range over all frames (over the particles drawn). 3D frames are
    /// seen along --view (far particles darker) or cut to a --slice.
    #[command(
        after_help = "Examples:\n  terrasph render out/dam_break --colour-by pressure\n  terrasph render out/box3d --view y --slice 0.1:0.02"
    )]
    Render(RenderArgs),
}

/// Logging flags, shared by every subcommand.
#[derive(Debug, Clone, Copy, Default, Args)]
pub struct Verbosity {
    /// More log output: -v debug, -vv trace.
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    pub verbose: u8,
    /// Only warnings and errors: no progress, no summary.
    #[arg(short, long, global = true, conflicts_with = "verbose")]
    pub quiet: bool,
}

/// Scenario file and overrides, shared by `run` and `check`.
#[derive(Debug, Clone, Args)]
pub struct ScenarioArgs {
    /// The scenario file (RON).
    #[arg(value_name = "SCENARIO.ron")]
    pub scenario: PathBuf,
    /// Override a value of the scenario, e.g. --set time.end=0.5 (repeatable, applied in order).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Numerical preset: fast, balanced or accurate (same as --set numerics.preset=NAME,
    /// applied before the other --set overrides).
    #[arg(long, value_name = "NAME", value_parser = clap::builder::PossibleValuesParser::new(["fast", "balanced", "accurate"])
        .map(|s| s.parse::<terrasph_scenario::Preset>().expect("a listed preset")))]
    pub preset: Option<terrasph_scenario::Preset>,
}

impl ScenarioArgs {
    /// The overrides to apply in order: the preset first, then every --set.
    pub fn overrides(&self) -> Vec<String> {
        let preset = self.preset.map(|p| {
            let variant = match p {
                terrasph_scenario::Preset::Fast => "Fast",
                terrasph_scenario::Preset::Balanced => "Balanced",
                terrasph_scenario::Preset::Accurate => "Accurate",
            };
            format!("numerics.preset={variant}")
        });
        preset.into_iter().chain(self.set.iter().cloned()).collect()
    }
}

/// Arguments of `terrasph run`.
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// The scenario file (RON); not with --resume.
    #[arg(value_name = "SCENARIO.ron", required_unless_present = "resume")]
    pub scenario_file: Option<PathBuf>,
    /// Override a value of the scenario, e.g. --set time.end=0.5 (repeatable, applied in order).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Numerical preset: fast, balanced or accurate (same as --set numerics.preset=NAME,
    /// applied before the other --set overrides).
    #[arg(long, value_name = "NAME", value_parser = clap::builder::PossibleValuesParser::new(["fast", "balanced", "accurate"])
        .map(|s| s.parse::<terrasph_scenario::Preset>().expect("a listed preset")))]
    pub preset: Option<terrasph_scenario::Preset>,
    /// Write a checkpoint every T seconds of simulated time into `<output>/checkpoints`
    /// (the newest two are kept).
    #[arg(long, value_name = "T", value_parser = positive_seconds)]
    pub checkpoint_every: Option<f64>,
    /// Over MPI ranks: re-cut the ranks' boxes when the slowest rank's compute time exceeds the
    /// ranks' mean by more than FRACTION (compared at the first list rebuild and every 4th); `off` keeps the
    /// first cut. The answers are the same on any cut.
    #[arg(long, value_name = "FRACTION", default_value = "0.1", value_parser = rebalancing)]
    pub rebalance: Rebalancing,
    /// Continue the run in DIR (its output folder) from its newest checkpoint; the result
    /// is bit for bit that of an uninterrupted run.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["scenario_file", "set", "preset", "out"])]
    pub resume: Option<PathBuf>,
    /// Output folder; default `out/<scenario name>`.
    #[arg(long, value_name = "DIR", help = "Output folder [default: out/<scenario name>]")]
    pub out: Option<PathBuf>,
    /// Worker threads \[default: RAYON_NUM_THREADS, else all cores\].
    #[arg(long, value_name = "N")]
    pub threads: Option<NonZeroUsize>,
    /// Also draw every frame as a picture, OUT/png/frame_NNNNNN.png.
    #[arg(long)]
    pub png: bool,
    /// Picture colouring for --png: `phase` or a field (`pressure`, `velocity`, `density`, …).
    #[arg(long, value_name = "FIELD", default_value = "phase", requires = "png")]
    pub colour_by: String,
    /// The axis --png sees a 3D run along: z (x right, y up), y (x right, z up) or x (y right,
    /// z up); far particles are drawn darker. A 2D run can only be seen along z.
    #[arg(long, value_name = "AXIS", default_value = "z", value_parser = view_axis, requires = "png")]
    pub view: ViewAxis,
    /// With --png, draw only a slab across the view axis of a 3D run: CENTRE:THICKNESS in
    /// metres, e.g. 0.1:0.02 keeps the particles within 0.1 ± 0.01 m along the view axis.
    #[arg(
        long,
        value_name = "CENTRE:THICKNESS",
        value_parser = slice,
        allow_hyphen_values = true,
        requires = "png"
    )]
    pub slice: Option<Slice>,
}

/// Arguments of `terrasph render`.
#[derive(Debug, Clone, Args)]
pub struct RenderArgs {
    /// The output folder of a run.
    #[arg(value_name = "OUT_DIR")]
    pub dir: PathBuf,
    /// Colouring: `phase` or a field (`pressure`, `velocity`, `density`, …).
    #[arg(long, value_name = "FIELD", default_value = "phase")]
    pub colour_by: String,
    /// Picture width in pixels.
    #[arg(long, value_name = "PX", default_value_t = 800)]
    pub width: u32,
    /// Seconds each picture is shown in the GIF.
    #[arg(long, value_name = "S", default_value_t = 0.1)]
    pub gif_delay: f64,
    /// Do not write the animated GIF.
    #[arg(long)]
    pub no_gif: bool,
    /// The axis 3D frames are seen along: z (x right, y up), y (x right, z up) or x (y right,
    /// z up); far particles are drawn darker. 2D frames can only be seen along z.
    #[arg(long, value_name = "AXIS", default_value = "z", value_parser = view_axis)]
    pub view: ViewAxis,
    /// Draw only a slab across the view axis of 3D frames: CENTRE:THICKNESS in metres, e.g.
    /// 0.1:0.02 keeps the particles within 0.1 ± 0.01 m along the view axis (unshaded).
    #[arg(long, value_name = "CENTRE:THICKNESS", value_parser = slice, allow_hyphen_values = true)]
    pub slice: Option<Slice>,
}

impl RunArgs {
    /// The scenario file and overrides (None with --resume).
    pub fn scenario_args(&self) -> Option<ScenarioArgs> {
        self.scenario_file.clone().map(|scenario| ScenarioArgs {
            scenario,
            set: self.set.clone(),
            preset: self.preset,
        })
    }
}

/// A positive, finite number of seconds.
fn positive_seconds(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(t) if t.is_finite() && t > 0.0 => Ok(t),
        Ok(t) => Err(format!("{t} is not a positive number of seconds")),
        Err(e) => Err(format!("`{s}` is not a number: {e}")),
    }
}

/// The `--rebalance` threshold (None: `off`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rebalancing(pub Option<f64>);

fn rebalancing(s: &str) -> Result<Rebalancing, String> {
    if s.trim() == "off" {
        return Ok(Rebalancing(None));
    }
    match s.trim().parse::<f64>() {
        Ok(f) if f.is_finite() && f >= 0.0 => Ok(Rebalancing(Some(f))),
        Ok(f) => Err(format!("{f} is not a fraction of at least 0 (or `off`)")),
        Err(e) => Err(format!("`{s}` is not a number or `off`: {e}")),
    }
}

impl Rebalancing {
    /// The engine's setting: the threshold, compared at the first rebuild and every 4th.
    pub fn setting(self) -> Option<terrasph_engine::services::halo::Rebalance> {
        self.0.map(|threshold| terrasph_engine::services::halo::Rebalance { threshold, every: 4 })
    }
}

/// `x`, `y` or `z`.
fn view_axis(s: &str) -> Result<ViewAxis, String> {
    s.parse()
}

/// `CENTRE:THICKNESS` in metres, both finite, the thickness positive.
pub(crate) fn slice(s: &str) -> Result<Slice, String> {
    let Some((c, t)) = s.split_once(':') else {
        return Err(format!("`{s}` is not CENTRE:THICKNESS in metres (e.g. 0.1:0.02)"));
    };
    let number = |v: &str, what: &str| match v.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(x) => Err(format!("the slice {what} {x} is not a finite number of metres")),
        Err(_) => Err(format!("the slice {what} `{v}` is not a number (CENTRE:THICKNESS in metres)")),
    };
    let (centre, thickness) = (number(c, "centre")?, number(t, "thickness")?);
    if thickness <= 0.0 {
        return Err(format!("the slice thickness {thickness} m must be positive"));
    }
    Ok(Slice { centre, thickness })
}

/// Arguments of `terrasph check`.
#[derive(Debug, Clone, Args)]
pub struct CheckArgs {
    /// Scenario and overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
}

/// Arguments of `terrasph validate`.
#[derive(Debug, Clone, Args)]
pub struct ValidateArgs {
    /// Cases to run [default: all].
    #[arg(
        value_name = "CASE",
        value_parser = clap::builder::PossibleValuesParser::new(Case::names())
            .map(|s| s.parse::<Case>().expect("a listed case name"))
    )]
    pub cases: Vec<Case>,
    /// Output folder for report.md, results.json and the figures.
    #[arg(long, value_name = "DIR", default_value = "validation/report")]
    pub out: PathBuf,
}

/// Arguments of `terrasph study`.
#[derive(Debug, Clone, Args)]
pub struct StudyArgs {
    /// The case.
    #[arg(
        value_name = "CASE",
        value_parser = clap::builder::PossibleValuesParser::new(terrasph_validation::study::StudyCase::names())
            .map(|s| s.parse::<terrasph_validation::study::StudyCase>().expect("a listed case name"))
    )]
    pub case: terrasph_validation::study::StudyCase,
    /// Knob values, KEY=V1,V2 with KEY one of res, kernel, integrator, delta, cfl, skin (repeatable;
    /// default res=10,20,40 with the scenario's other knobs).
    #[arg(long, value_name = "KEY=V1,V2")]
    pub grid: Vec<String>,
    /// Output folder for study.md, study.json, study.png and study.svg.
    #[arg(long, value_name = "DIR", default_value = "validation/study")]
    pub out: PathBuf,
}
