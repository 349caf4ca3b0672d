//! The `resolution` section: particle spacing and smoothing length.

use super::Checker;
use crate::schema::Scenario;

impl Checker {
    /// `resolution.dx` and `resolution.h_over_dx`; returns dx when it is valid (later rules
    /// that need dx run only then) and whether h_over_dx is.
    pub(super) fn resolution(&mut self, s: &Scenario) -> (Option<f64>, bool) {
        let dx_ok = self.positive("resolution.dx", "particle spacing dx", s.resolution.dx, "m");
        let h_ok = self.in_range(
            "resolution.h_over_dx",
            "h_over_dx",
            s.resolution.h_over_dx,
            (1.0, false),
            (3.0, false),
            "",
        );
        let dx = dx_ok.then_some(s.resolution.dx);
        (dx, h_ok)
    }
}
