//! Time spent per stage: a marker system between consecutive stage sets adds the wall time
//! since the previous marker to the stage that just ran, and closes and opens a `tracing`
//! span per stage (`stage{name=density}`, level debug, target `terrasph_engine::profile`).
//! The span is entered by one marker and exited by the next (the physics schedule runs on
//! one thread), so every event logged inside a stage carries it, and a subscriber that
//! reports span closes (the CLI at `-v`) shows each stage's busy time. With the level above
//! debug the spans are disabled: a marker then costs two clock reads and a level check.

use bevy_ecs::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// Stage names, in schedule order.
pub const STAGES: [&str; 6] = ["neighbours", "density", "stress", "forces", "integrate", "output"];

/// Accumulated wall time per stage \[s\].
#[derive(Resource, Clone, Debug, Default, Serialize)]
pub struct StageTimes {
    /// Seconds per stage, in the order of [`STAGES`].
    pub seconds: [f64; 6],
    #[serde(skip)]
    last: Option<Instant>,
    /// The span of the stage running now (entered by its marker).
    #[serde(skip)]
    span: Option<tracing::Span>,
}

impl StageTimes {
    /// (name, seconds) pairs.
    pub fn table(&self) -> Vec<(&'static str, f64)> {
        STAGES.iter().copied().zip(self.seconds).collect()
    }
}

/// The set holding the marker before stage `K` (and `6` after the last).
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct StageMark(pub u8);

/// Marker system before stage `K`: adds the time since the last marker to stage `K − 1`,
/// exits and closes that stage's span, and opens and enters the span of stage `K`. Reads
/// and writes [`StageTimes`].
pub fn mark<const K: usize>(mut t: ResMut<StageTimes>) {
    let now = Instant::now();
    if K > 0
        && let Some(last) = t.last
    {
        t.seconds[K - 1] += (now - last).as_secs_f64();
    }
    if let Some(span) = t.span.take() {
        span.with_subscriber(|(id, dispatch)| dispatch.exit(id));
        // dropped here: the span closes
    }
    if K < 6 {
        let span = tracing::debug_span!("stage", name = STAGES[K]);
        span.with_subscriber(|(id, dispatch)| dispatch.enter(id));
        t.span = Some(span);
        t.last = Some(now);
    } else {
        t.last = None;
    }
}

/// This process's peak resident size so far \[B\] (`VmHWM` of `/proc/self/status`; None where
/// the system has no such file): what a rank of a decomposed run held at most.
pub fn peak_resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.trim_start_matches("VmHWM:").trim().trim_end_matches("kB").trim().parse().ok()?;
    Some(kb * 1024)
}
