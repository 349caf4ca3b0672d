//! Progress of a run: an indicatif bar when stderr is a terminal, otherwise
//! (and in CI) a plain log line every few seconds of wall time.

use std::io::IsTerminal as _;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use terrasph_engine::SimClock;

use crate::logging;

/// Wall time between two progress log lines.
pub const LOG_INTERVAL: Duration = Duration::from_secs(5);
/// Wall time between two redraws of the bar.
const BAR_INTERVAL: Duration = Duration::from_millis(100);
/// Bar length: the position is simulated time / end time in thousandths.
const BAR_LENGTH: u64 = 1000;

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Not at all (`--quiet`).
    Hidden,
    /// A progress bar on stderr.
    Bar,
    /// An `info` log line every [`LOG_INTERVAL`].
    Log,
}

impl Mode {
    /// The bar on a terminal (unless `CI` is set), log lines otherwise,
    /// nothing when `quiet`.
    pub fn choose(quiet: bool) -> Mode {
        if quiet {
            Mode::Hidden
        } else if std::io::stderr().is_terminal() && std::env::var_os("CI").is_none() {
            Mode::Bar
        } else {
            Mode::Log
        }
    }
}

/// Progress reporter for one run; call [`Progress::update`] after every step
/// and [`Progress::finish`] at the end.
#[derive(Debug)]
pub struct Progress {
    mode: Mode,
    end_time: f64,
    particles: usize,
    start: Instant,
    last_report: Instant,
    bar: Option<ProgressBar>,
    label: Option<String>,
}

impl Progress {
    /// Starts the clock; `end_time` in s, `particles` for the speed.
    pub fn new(mode: Mode, end_time: f64, particles: usize) -> Progress {
        let bar = (mode == Mode::Bar).then(|| {
            let bar = ProgressBar::with_draw_target(Some(BAR_LENGTH), ProgressDrawTarget::stderr());
            if let Ok(style) = ProgressStyle::with_template("{spinner} [{bar:20}] {percent:>3}% {wide_msg}") {
                bar.set_style(style.progress_chars("=> "));
            }
            bar.enable_steady_tick(Duration::from_millis(200));
            logging::set_active_bar(Some(bar.clone()));
            bar
        });
        let now = Instant::now();
        Progress { mode, end_time, particles, start: now, last_report: now, bar, label: None }
    }

    /// The same reporter with `label` in front of every line and of the bar's message (which
    /// run of several this is, as `terrasph validate` shows it).
    pub fn with_label(mut self, label: impl Into<String>) -> Progress {
        self.label = Some(label.into());
        self
    }

    /// Reports the clock after a step, if a report is due.
    pub fn update(&mut self, clock: &SimClock) {
        if self.mode == Mode::Hidden {
            return;
        }
        let now = Instant::now();
        let interval = if self.mode == Mode::Bar { BAR_INTERVAL } else { LOG_INTERVAL };
        if now.duration_since(self.last_report) < interval {
            return;
        }
        self.last_report = now;
        let status = Status::new(clock, self.end_time, self.particles, now.duration_since(self.start));
        let label = self.label.as_deref().map(|l| format!("{l}: ")).unwrap_or_default();
        match &self.bar {
            Some(bar) => {
                bar.set_position((status.fraction * BAR_LENGTH as f64).round() as u64);
                bar.set_message(format!("{label}{}", status.bar_message()));
            }
            None => tracing::info!("{label}{}", status.log_line()),
        }
    }

    /// Removes the bar (if any) so that the summary prints on a clean line.
    pub fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            logging::set_active_bar(None);
            bar.finish_and_clear();
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.finish();
    }
}

/// A snapshot of the run's progress.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Status {
    /// Simulated time, s.
    pub time: f64,
    /// End time, s.
    pub end_time: f64,
    /// Steps taken.
    pub step: u64,
    /// `time / end_time`, in `[0, 1]`.
    pub fraction: f64,
    /// Particles × steps per wall-clock second.
    pub particle_steps_per_second: f64,
    /// Estimated wall time left, s (`None` before any progress).
    pub eta_seconds: Option<f64>,
}

impl Status {
    /// The status after `elapsed` wall time.
    pub fn new(clock: &SimClock, end_time: f64, particles: usize, elapsed: Duration) -> Status {
        let wall = elapsed.as_secs_f64();
        let fraction = if end_time > 0.0 { (clock.time / end_time).clamp(0.0, 1.0) } else { 1.0 };
        let rate = if wall > 0.0 { particles as f64 * clock.step as f64 / wall } else { 0.0 };
        let eta = (fraction > 0.0).then(|| wall * (1.0 - fraction) / fraction);
        Status {
            time: clock.time,
            end_time,
            step: clock.step,
            fraction,
            particle_steps_per_second: rate,
            eta_seconds: eta,
        }
    }

    /// `t = 0.1200 s / 0.4 s (30 %), step 1200, 8.1e5 particle-steps/s, ETA 12 s`.
    pub fn log_line(&self) -> String {
        format!(
            "t = {:.4} s / {} s ({:.0} %), step {}, {:.1e} particle-steps/s, ETA {}",
            self.time,
            self.end_time,
            100.0 * self.fraction,
            self.step,
            self.particle_steps_per_second,
            format_eta(self.eta_seconds)
        )
    }

    /// The bar's message (the bar itself shows the percentage).
    fn bar_message(&self) -> String {
        format!(
            "t = {:.4} s / {} s, step {}, {:.1e} particle-steps/s, ETA {}",
            self.time,
            self.end_time,
            self.step,
            self.particle_steps_per_second,
            format_eta(self.eta_seconds)
        )
    }
}

/// A duration for people: `12 s`, `3 min 05 s`, `2 h 07 min`; `?` if unknown.
pub fn format_eta(seconds: Option<f64>) -> String {
    match seconds {
        Some(s) if s.is_finite() && s >= 0.0 => format_duration(s),
        _ => "?".to_string(),
    }
}

/// A non-negative duration in seconds for people: `0.42 s`, `12 s`,
/// `3 min 05 s`, `2 h 07 min`.
pub fn format_duration(seconds: f64) -> String {
    if seconds < 10.0 {
        return format!("{seconds:.2} s");
    }
    let total = seconds.round() as u64;
    match total {
        0..60 => format!("{total} s"),
        60..3600 => format!("{} min {:02} s", total / 60, total % 60),
        _ => format!("{} h {:02} min", total / 3600, total % 3600 / 60),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_line_format() {
        let clock = SimClock { time: 0.12, step: 1200, ..SimClock::default() };
        let status = Status::new(&clock, 0.4, 2700, Duration::from_secs(4));
        assert_eq!(
            status.log_line(),
            "t = 0.1200 s / 0.4 s (30 %), step 1200, 8.1e5 particle-steps/s, ETA 9.33 s"
        );
    }

    #[test]
    fn no_eta_before_progress() {
        let status = Status::new(&SimClock::default(), 1.0, 10, Duration::ZERO);
        assert_eq!(status.eta_seconds, None);
        assert!(status.log_line().ends_with("ETA ?"));
    }

    #[test]
    fn durations() {
        assert_eq!(format_duration(0.423), "0.42 s");
        assert_eq!(format_duration(12.4), "12 s");
        assert_eq!(format_duration(185.0), "3 min 05 s");
        assert_eq!(format_duration(7620.0), "2 h 07 min");
    }
}
