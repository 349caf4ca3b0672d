//! The `periodic` axes and the `domain`.

use super::Checker;
use super::text::{approx, num, pt};
use crate::schema::Scenario;

impl Checker {
    /// Each periodic axis: a range with max > min, at least 4 h long (checked when dx and
    /// h_over_dx are valid, `resolution_ok`).
    pub(super) fn periodic(&mut self, s: &Scenario, resolution_ok: bool) {
        let four_h = resolution_ok.then_some(4.0 * s.resolution.h_over_dx * s.resolution.dx);
        for (axis, range) in [("x", s.periodic.x), ("y", s.periodic.y), ("z", s.periodic.z)] {
            let Some((lo, hi)) = range else { continue };
            let path = format!("periodic.{axis}");
            if !self.point(&path, &format!("periodic range along {axis}"), (lo, hi)) {
                continue;
            }
            if hi <= lo {
                self.push(
                    &path,
                    "max > min",
                    format!(
                        "periodic range along {axis} must be (min, max) with max > min, got ({}, {})",
                        num(lo),
                        num(hi)
                    ),
                );
            } else if let Some(four_h) = four_h
                && hi - lo < four_h
            {
                self.push(
                    &path,
                    "period >= 4 h",
                    format!(
                        "the period along {axis}, {} m, is shorter than 4 h = 4 × h_over_dx × dx = {} m",
                        approx(hi - lo),
                        approx(four_h)
                    ),
                );
            }
        }
    }

    /// The domain's corners: finite, max > min.
    pub(super) fn domain(&mut self, s: &Scenario) {
        if let Some(d) = &s.domain {
            let a = self.point("domain.min", "domain min", d.min);
            let b = self.point("domain.max", "domain max", d.max);
            let (lo, hi) = (d.min.to_array(), d.max.to_array());
            let n = d.min.components().max(d.max.components());
            if a && b && !(0..n).all(|k| hi[k] > lo[k]) {
                self.push(
                    "domain",
                    "max > min",
                    format!(
                        "domain max {} must be greater than min {} on {} axes",
                        pt(d.max),
                        pt(d.min),
                        if n == 3 { "all three" } else { "both" }
                    ),
                );
            }
        }
    }
}
