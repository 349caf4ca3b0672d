//! `terrasph run`: load, build, run with progress, write the summary.

use std::io::Write as _;
use std::num::NonZeroUsize;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use terrasph_engine::Vector;
use terrasph_engine::{EndReason, OutputPlan, Simulation, Summary};
use terrasph_io::{Formats, OutputDir};
use terrasph_scenario::Scenario;

use crate::check_cmd::{CliDimension, build_share, format_sig, load_scenario};
use crate::cli::{RunArgs, Verbosity};
use crate::error::CliError;
use crate::progress::{Mode, Progress, format_duration};

/// Runs `terrasph run`. A failure while stepping still writes
/// `summary.json` (with `end_reason: Failed`) and keeps the frames written.
pub fn run(args: &RunArgs, verbosity: Verbosity) -> Result<(), CliError> {
    if let Some(dir) = &args.resume {
        return crate::resume_cmd::resume(args, dir, verbosity);
    }
    let Some(scenario_args) = args.scenario_args() else {
        return Err(CliError::bad_input(anyhow::anyhow!("no scenario file given")));
    };
    let scenario = load_scenario(&scenario_args)?;
    crate::with_dimension!(scenario, V => run_in::<V>(args, &scenario_args.scenario, &scenario, verbosity))
}

/// `terrasph run` of a scenario of dimension `V`.
fn run_in<V: CliDimension>(
    args: &RunArgs,
    path: &Path,
    scenario: &Scenario,
    verbosity: Verbosity,
) -> Result<(), CliError> {
    let scenario = scenario.clone();
    let ranks = crate::ranks::from_launcher()?;
    let threads = configure_threads(args.threads);
    // over ranks, each builds only its share of the particles
    let mut sim = build_share::<V>(path, &scenario, ranks.as_ref().map(|r| (r.rank, r.size)))?;
    let dir = args.out.clone().unwrap_or_else(|| default_out_dir(&scenario.name));
    let plan = output_plan(&scenario);
    if let Some(ranks) = &ranks {
        sim.decompose(ranks.comm.clone())
            .with_context(|| format!("{}: cannot run over {} ranks", path.display(), ranks.size))
            .map_err(CliError::bad_input)?;
        sim.set_rebalance(args.rebalance.setting());
        if ranks.rank != 0 {
            return run_other_rank(&mut sim, ranks, plan, &dir, args.checkpoint_every);
        }
    }
    // rank 0 of several tells the others whether the folder and frame 0 could be written
    let agreed =
        |sim: &Simulation<V>, failed: bool| if ranks.is_some() { sim.any_rank(failed) } else { failed };
    // the folder and the picture sink, whose failure the others must hear of before frame 0
    let prepared = prepare_output(&dir, &scenario).and_then(|p| {
        if args.png {
            crate::render_cmd::attach_png_sink(
                &mut sim,
                &dir,
                &args.colour_by,
                scenario.resolution.dx,
                args.view,
                args.slice,
            )?;
        }
        Ok(p)
    });
    agreed(&sim, prepared.is_err());
    let (output, scene_tag) = prepared?;
    if let Some(ranks) = &ranks {
        crate::ranks::share_tag(&ranks.comm, scene_tag);
    }
    log_setup(path, &scenario, &sim, threads, &dir);
    let attached = sim.attach_output(output, plan);
    agreed(&sim, attached.is_err());
    attached.context("cannot write the initial frame").map_err(CliError::bad_input)?;
    let checkpoints = crate::drive::Checkpoints::new(&dir, args.checkpoint_every, scene_tag, 0.0);
    drive_and_report(&mut sim, &dir, checkpoints, verbosity)
}

/// A rank other than 0 of a run over several: steps with the others, writing its piece of
/// each VTU frame and its share of each checkpoint into `dir` and sending its particles to
/// rank 0 for each CSV frame; rank 0 writes the rest of the output and reports. Returns when the run ends, or with rank 0's error if it
/// could not write the folder or frame 0.
fn run_other_rank<V: Vector>(
    sim: &mut Simulation<V>,
    ranks: &crate::ranks::Ranks,
    plan: OutputPlan,
    dir: &Path,
    checkpoint_every: Option<f64>,
) -> Result<(), CliError> {
    let rank_zero_failed =
        || CliError::bad_input(anyhow::anyhow!("rank 0 could not write the output folder"));
    if sim.any_rank(false) {
        return Err(rank_zero_failed());
    }
    let scene_tag = crate::ranks::share_tag(&ranks.comm, 0);
    sim.attach_rank_output(dir, plan).map_err(CliError::bad_input)?;
    if sim.any_rank(false) {
        return Err(rank_zero_failed());
    }
    let checkpoints = crate::drive::Checkpoints::new(dir, checkpoint_every, scene_tag, 0.0);
    step_other_rank(sim, checkpoints)
}

/// The stepping of a rank other than 0 (a fresh run or a resumed one): its errors are
/// rank 0's to report, so it only says that it failed.
pub(crate) fn step_other_rank<V: Vector>(
    sim: &mut Simulation<V>,
    checkpoints: crate::drive::Checkpoints,
) -> Result<(), CliError> {
    let outcome = crate::drive::drive(sim, checkpoints, |_| {});
    // this rank's load for rank 0's summary
    sim.gather_rank_loads();
    match outcome {
        Ok(_) => Ok(()),
        Err(e) => Err(CliError::run_failed(e)),
    }
}

/// Frame and probe intervals of a scenario.
pub(crate) fn output_plan(scenario: &Scenario) -> OutputPlan {
    let every = scenario.output.every;
    OutputPlan { every, probe_every: scenario.output.probe_every.unwrap_or(every / 10.0) }
}

/// Steps `sim` to its end (with checkpoints and Ctrl-C handling), then writes
/// `summary.json` and prints the summary. Shared by a fresh run and `--resume`.
pub(crate) fn drive_and_report<V: Vector>(
    sim: &mut Simulation<V>,
    dir: &Path,
    checkpoints: crate::drive::Checkpoints,
    verbosity: Verbosity,
) -> Result<(), CliError> {
    let mut progress = Progress::new(Mode::choose(verbosity.quiet), sim.end_time, sim.particle_count());
    let start = Instant::now();
    let outcome = crate::drive::drive(sim, checkpoints, |clock| progress.update(clock));
    let wall_seconds = start.elapsed().as_secs_f64();
    // every rank's load for the summary (with the others, which end their stepping alike)
    sim.gather_rank_loads();
    progress.finish();

    let (end_reason, run_error) = match outcome {
        Ok(crate::drive::Outcome::Finished(reason)) => (reason, None),
        Ok(crate::drive::Outcome::Interrupted(message)) => {
            (EndReason::Interrupted, Some(CliError::interrupted(anyhow::anyhow!(message))))
        }
        Err(e) => (EndReason::Failed(e.to_string()), Some(CliError::run_failed(e))),
    };
    let summary = sim.summary(wall_seconds, end_reason);
    let summary_path = dir.join("summary.json");
    let written = terrasph_io::write_json(&summary_path, &summary);
    if !verbosity.quiet {
        print_summary(&summary, dir);
    }
    match (run_error, written) {
        (None, written) => written.map_err(CliError::bad_input),
        (Some(e), written) => {
            if let Err(w) = written {
                let _ = writeln!(std::io::stderr(), "error: {w}");
            }
            Err(e)
        }
    }
}

/// Creates the output folder and writes the resolved scenario to
/// `scenario.ron` in it (old checkpoints are removed: they belong to an earlier run).
/// Returns the folder and the scene tag of checkpoints (a hash of that text).
fn prepare_output(dir: &Path, scenario: &Scenario) -> Result<(OutputDir, u64), CliError> {
    let formats = output_formats(scenario);
    let output = OutputDir::create(dir, formats).map_err(CliError::bad_input)?;
    let text = terrasph_scenario::to_ron_string(scenario);
    terrasph_io::atomic_write(&dir.join("scenario.ron"), text.as_bytes()).map_err(CliError::bad_input)?;
    let old = terrasph_engine::CheckpointDir::new(dir);
    for file in old.files() {
        std::fs::remove_file(&file)
            .with_context(|| format!("cannot remove the old checkpoint {}", file.display()))
            .map_err(CliError::bad_input)?;
    }
    Ok((output, terrasph_engine::checkpoint::fnv1a(text.as_bytes())))
}

/// The frame formats a scenario asks for.
pub(crate) fn output_formats(scenario: &Scenario) -> Formats {
    Formats { vtu: scenario.output.vtu, csv: scenario.output.csv }
}

/// Sets the size of rayon's global pool: `--threads`, else
/// `RAYON_NUM_THREADS`, else all cores. Returns the number of threads.
pub(crate) fn configure_threads(requested: Option<NonZeroUsize>) -> usize {
    let all_cores = || std::thread::available_parallelism().map_or(1, NonZeroUsize::get);
    let n = match requested {
        Some(n) => n.get(),
        None => match std::env::var("RAYON_NUM_THREADS") {
            Ok(v) => match v.trim().parse::<usize>() {
                Ok(0) => all_cores(),
                Ok(n) => n,
                Err(_) => {
                    tracing::warn!("ignoring RAYON_NUM_THREADS={v:?} (not a number); using all cores");
                    all_cores()
                }
            },
            Err(_) => all_cores(),
        },
    };
    if let Err(e) = rayon::ThreadPoolBuilder::new().num_threads(n).build_global() {
        tracing::debug!("thread pool already set up: {e}");
    }
    rayon::current_num_threads()
}

/// `out/<name>`, with the name reduced to characters safe in a file name.
pub fn default_out_dir(name: &str) -> PathBuf {
    let safe: String =
        name.chars().map(|c| if c.is_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect();
    let safe = if safe.is_empty() || safe.chars().all(|c| c == '.') { "run".to_string() } else { safe };
    Path::new("out").join(safe)
}

/// Logs what the run is about to do: particles, resolution, plugins and the
/// material parameters actually used.
pub(crate) fn log_setup<V: Vector>(
    path: &Path,
    scenario: &Scenario,
    sim: &Simulation<V>,
    threads: usize,
    dir: &Path,
) {
    tracing::info!("scenario {} ({})", path.display(), scenario.name);
    tracing::info!(
        "{} particles ({}D), dx = {} m, h = {} m, end time {} s, {threads} thread(s)",
        sim.particle_count(),
        V::DIM,
        format_sig(scenario.resolution.dx),
        format_sig(scenario.smoothing_length()),
        sim.end_time
    );
    tracing::info!("plugins: {}", sim.plugins.join(", "));
    for m in &sim.materials {
        let b = m.b.map_or_else(String::new, |b| format!(", B = {b:.4e} Pa"));
        let from = m.c0_from.map_or_else(String::new, |l| format!(" (c0 limited by {l:?})"));
        tracing::info!(
            "material {} ({}): rho0 = {} kg/m^3, c0 = {} m/s{b}{from}",
            m.name,
            m.phase,
            format_sig(m.rho0),
            format_sig(m.c0)
        );
    }
    tracing::info!("output folder {}", dir.display());
}

/// Prints a few lines about the finished (or failed) run to stderr.
fn print_summary(s: &Summary, dir: &Path) {
    let how = match &s.end_reason {
        EndReason::EndTime => "reached the end time",
        EndReason::MaxSteps => "stopped at time.max_steps",
        EndReason::Interrupted => "interrupted",
        EndReason::Failed(_) => "FAILED",
    };
    let mut text = format!("{}: {how}\n", s.scenario);
    let mut line = |k: &str, v: String| text.push_str(&format!("  {k:<15} {v}\n"));
    line("particles", s.particles.to_string());
    line("steps", s.steps.to_string());
    line("simulated time", format!("{:.4} s", s.simulated_time));
    line("wall time", format_duration(s.wall_time));
    line("speed", format!("{:.2e} particle-steps/s", s.particle_steps_per_second));
    if let (Some((lo, _)), Some((hi, _))) = (s.dt_min, s.dt_max) {
        line("time step", format!("{lo:.3e} .. {hi:.3e} s"));
    }
    let total: f64 = s.stage_seconds.iter().map(|(_, t)| t).sum();
    if total > 0.0 {
        let stages: Vec<String> =
            s.stage_seconds.iter().map(|(name, t)| format!("{name} {:.0} %", 100.0 * t / total)).collect();
        line("time per stage", stages.join(", "));
        let secs: Vec<String> = s.stage_seconds.iter().map(|(name, t)| format!("{name}={t:.3}s")).collect();
        tracing::info!("stage seconds: {}", secs.join(" "));
    }
    // what a limiter did over the run: its record, or that it never acted
    let acted = |steps: u64, record: String| if steps > 0 { record } else { "never acted".to_string() };
    if let Some(pc) = s.pore_coupling {
        let record = format!(
            "scaled down {} particle-steps in {} steps (smallest factor {:.3})",
            pc.limited_particle_steps, pc.limited_steps, pc.smallest_factor
        );
        let acted = acted(pc.limited_steps, record);
        line("pore spring", format!("largest omega dt {:.3}; limiter {acted}", pc.largest_omega_dt));
    }
    if let Some(c) = s.compaction {
        let record = format!(
            "raised {} particle-steps' pressure in {} steps (densest {:.3} rho0)",
            c.acted_particle_steps, c.acted_steps, c.densest
        );
        line("compaction floor", acted(c.acted_steps, record));
    }
    if let Some(h) = s.halo.as_ref().filter(|h| !h.by_rank.is_empty()) {
        // each rank's compute time (its waits left out): the slowest over the mean is the
        // imbalance that `--rebalance` acts on
        let times: Vec<f64> = h.by_rank.iter().map(|l| l.compute_seconds).collect();
        let mean = times.iter().sum::<f64>() / times.len() as f64;
        let slowest = times.iter().copied().fold(0.0, f64::max);
        let each: Vec<String> = times.iter().map(|t| format!("{t:.2}")).collect();
        let spread =
            if mean > 0.0 { format!("; slowest / mean {:.2}", slowest / mean) } else { String::new() };
        // each rank's peak memory, where the system says
        let peaks: Option<Vec<String>> =
            h.by_rank.iter().map(|l| l.peak_bytes.map(|b| format!("{:.0}", b as f64 / 1e6))).collect();
        let memory = peaks.map_or(String::new(), |p| format!("; peak MB by rank {}", p.join(" / ")));
        line(
            "ranks",
            format!(
                "{} (compute s by rank {}{spread}; boxes re-cut {} times{memory})",
                h.ranks,
                each.join(" / "),
                h.recuts
            ),
        );
    }
    line("output", format!("{} ({} frames)", dir.display(), s.frames));
    let _ = write!(std::io::stderr(), "{text}");
}

#[cfg(test)]
mod tests {
    use super::default_out_dir;
    use std::path::Path;

    #[test]
    fn out_dir_names_are_safe() {
        assert_eq!(default_out_dir("dam_break"), Path::new("out/dam_break"));
        assert_eq!(default_out_dir("a/b c"), Path::new("out/a_b_c"));
        assert_eq!(default_out_dir(".."), Path::new("out/run"));
        assert_eq!(default_out_dir(""), Path::new("out/run"));
    }
}
