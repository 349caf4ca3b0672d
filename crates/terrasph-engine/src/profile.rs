//! Time spent per stage: a marker system between consecutive stage sets adds the wall time
//! since the previous marker to the stage that just ran. Costs two clock reads per stage.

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

/// Marker system before stage `K`.
pub fn mark<const K: usize>(mut t: ResMut<StageTimes>) {
    let now = Instant::now();
    if K > 0
        && let Some(last) = t.last
    {
        t.seconds[K - 1] += (now - last).as_secs_f64();
    }
    t.last = if K < 6 { Some(now) } else { None };
}
