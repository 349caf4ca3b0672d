//! The `time` section: end time, CFL number and step limits.

use super::Checker;
use crate::schema::Scenario;

impl Checker {
    /// `time.end`, `time.cfl`, `time.dt_max`, `time.dt_fixed` and `time.max_steps`.
    pub(super) fn time(&mut self, s: &Scenario) {
        self.positive("time.end", "end time", s.time.end, "s");
        self.in_range("time.cfl", "CFL number", s.time.cfl, (0.0, true), (1.0, false), "");
        if let Some(v) = s.time.dt_max {
            self.positive("time.dt_max", "maximum time step dt_max", v, "s");
        }
        if let Some(v) = s.time.dt_fixed {
            self.positive("time.dt_fixed", "fixed time step dt_fixed", v, "s");
        }
        if s.time.max_steps == Some(0) {
            self.push("time.max_steps", "max_steps >= 1", "max_steps must be at least 1, got 0");
        }
    }
}
