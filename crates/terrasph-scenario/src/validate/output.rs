//! The `output` section: frame and probe intervals.

use super::Checker;
use crate::schema::Scenario;

impl Checker {
    /// `output.every` and `output.probe_every`.
    pub(super) fn output(&mut self, s: &Scenario) {
        self.positive("output.every", "output interval", s.output.every, "s");
        if let Some(v) = s.output.probe_every {
            self.positive("output.probe_every", "probe interval", v, "s");
        }
    }
}
