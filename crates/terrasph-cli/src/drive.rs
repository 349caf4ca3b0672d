//! The stepping loop of `terrasph run`: steps to the end, writes a checkpoint every
//! `--checkpoint-every` seconds of simulated time, and stops cleanly on Ctrl-C (SIGINT) at
//! the next step boundary, after writing a checkpoint.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use terrasph_engine::Vector;
use terrasph_engine::{CheckpointDir, EndReason, SimClock, SimError, Simulation};

/// Set by the Ctrl-C handler; read at every step boundary.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Installs the SIGINT handler (once per process): the first Ctrl-C asks the run to stop at
/// the next step boundary, a second one ends the process at once (exit code 130).
pub fn install_interrupt_handler() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        let result = ctrlc::set_handler(|| {
            if INTERRUPTED.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
        });
        if let Err(e) = result {
            tracing::warn!(
                "cannot install the Ctrl-C handler ({e}); Ctrl-C will stop the run without a checkpoint"
            );
        }
    });
}

/// When and where checkpoints go.
#[derive(Debug, Clone)]
pub struct Checkpoints {
    /// The folder.
    pub dir: CheckpointDir,
    /// Interval \[s\] of simulated time.
    pub every: f64,
    /// Scene tag written into each checkpoint.
    pub scene_tag: u64,
    /// Next checkpoint time \[s\].
    pub next: f64,
}

impl Checkpoints {
    /// Checkpoints of the run in `out` every `every` seconds, the first after time `now`.
    pub fn new(out: &Path, every: f64, scene_tag: u64, now: f64) -> Self {
        let next = ((now / every + 1e-9).floor() + 1.0) * every;
        Checkpoints { dir: CheckpointDir::new(out), every, scene_tag, next }
    }
}

/// How the loop ended without an error.
#[derive(Debug)]
pub enum Outcome {
    /// End time or step limit reached.
    Finished(EndReason),
    /// Ctrl-C: the message says where the checkpoint is and how to resume.
    Interrupted(String),
}

/// A failure of the loop.
#[derive(Debug, thiserror::Error)]
pub enum DriveError {
    /// The simulation failed (watchdog, output).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A checkpoint could not be written.
    #[error("cannot write a checkpoint: {0}")]
    Checkpoint(terrasph_io::OutputError),
}

fn write_checkpoint<V: Vector>(sim: &mut Simulation<V>, c: &Checkpoints) -> Result<PathBuf, DriveError> {
    let mut ckpt = sim.checkpoint(c.scene_tag)?;
    ckpt.checkpoint_every = Some(c.every).filter(|e| e.is_finite());
    let path = c.dir.write(&ckpt).map_err(DriveError::Checkpoint)?;
    tracing::debug!("checkpoint {} at t = {} s", path.display(), ckpt.clock.time);
    Ok(path)
}

/// Steps `sim` until it finishes, fails or is interrupted; `on_step` sees the clock after
/// every step. On a failure the state at failure is written as a last frame (frames
/// already written stay as they are).
pub fn drive<V: Vector>(
    sim: &mut Simulation<V>,
    mut checkpoints: Option<Checkpoints>,
    mut on_step: impl FnMut(&SimClock),
) -> Result<Outcome, DriveError> {
    install_interrupt_handler();
    loop {
        if let Some(reason) = sim.finished() {
            sim.flush()?;
            return Ok(Outcome::Finished(reason));
        }
        if let Err(e) = sim.step() {
            let _ = sim.flush();
            return Err(e.into());
        }
        on_step(sim.clock());
        // over several ranks every rank stops at the same step (a Ctrl-C reaches each at
        // its own moment)
        if sim.any_rank(INTERRUPTED.load(Ordering::SeqCst)) {
            let (step, time) = (sim.clock().step, sim.clock().time);
            if let Some((_, ranks)) = sim.rank() {
                sim.flush()?;
                return Ok(Outcome::Interrupted(format!(
                    "interrupted at step {step}, t = {time:.6} s (no checkpoint: not yet supported over {ranks} ranks)"
                )));
            }
            let out = sim
                .world
                .resource::<terrasph_engine::output::OutputState>()
                .dir
                .as_ref()
                .map(|d| d.path().to_path_buf());
            let Some(out) = out else {
                return Ok(Outcome::Interrupted(format!("interrupted at step {step}, t = {time:.6} s")));
            };
            let c = checkpoints.clone().unwrap_or_else(|| Checkpoints::new(&out, f64::INFINITY, 0, time));
            let c = if checkpoints.is_none() {
                // No --checkpoint-every: tag the checkpoint with the scenario text all the same.
                let text = std::fs::read(out.join("scenario.ron")).unwrap_or_default();
                Checkpoints { scene_tag: terrasph_engine::checkpoint::fnv1a(&text), ..c }
            } else {
                c
            };
            let path = write_checkpoint(sim, &c)?;
            sim.flush()?;
            return Ok(Outcome::Interrupted(format!(
                "interrupted at step {step}, t = {time:.6} s; checkpoint written to {}; continue with `terrasph run --resume {}`",
                path.display(),
                out.display()
            )));
        }
        if let Some(c) = checkpoints.as_mut() {
            let t = sim.clock().time;
            if t >= c.next - 1e-9 * c.every && sim.finished().is_none() {
                write_checkpoint(sim, c)?;
                while c.next <= t + 1e-9 * c.every {
                    c.next += c.every;
                }
            }
        }
    }
}
