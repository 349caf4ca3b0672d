//! The [`Checker`] that collects problems, and its rules for single numbers and points.

use super::text::num;
use crate::error::Problem;
use crate::xyz::Xyz;

/// Collects the problems found, in the order the rules run.
#[derive(Default)]
pub(crate) struct Checker {
    pub(super) problems: Vec<Problem>,
}

impl Checker {
    pub(crate) fn push(&mut self, path: impl Into<String>, rule: &str, message: impl Into<String>) {
        self.problems.push(Problem::new(path, rule, message));
    }

    /// Reports a non-finite `v`; returns whether `v` is finite.
    pub(crate) fn finite(&mut self, path: &str, what: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.push(path, "finite", format!("{what} must be a finite number, got {v}"));
            false
        }
    }

    /// Reports a point or vector (a pair or an [`Xyz`]) with a non-finite coordinate; returns
    /// whether every coordinate is finite.
    pub(crate) fn point(&mut self, path: &str, what: &str, p: impl Into<Xyz>) -> bool {
        let p = p.into();
        if p.is_finite() {
            true
        } else {
            self.push(path, "finite", format!("{what} must have finite coordinates, got {p}"));
            false
        }
    }

    pub(crate) fn positive(&mut self, path: &str, what: &str, v: f64, unit: &str) -> bool {
        if !self.finite(path, what, v) {
            return false;
        }
        if v > 0.0 {
            return true;
        }
        self.push(
            path,
            &format!("{} > 0", last_key(path)),
            format!("{what} must be positive, got {}{}", num(v), unit_suffix(unit)),
        );
        false
    }

    pub(crate) fn non_negative(&mut self, path: &str, what: &str, v: f64, unit: &str) -> bool {
        if !self.finite(path, what, v) {
            return false;
        }
        if v >= 0.0 {
            return true;
        }
        self.push(
            path,
            &format!("{} >= 0", last_key(path)),
            format!("{what} must not be negative, got {}{}", num(v), unit_suffix(unit)),
        );
        false
    }

    /// `v` in an interval; `lo_open` / `hi_open` exclude the bounds.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn in_range(
        &mut self,
        path: &str,
        what: &str,
        v: f64,
        (lo, lo_open): (f64, bool),
        (hi, hi_open): (f64, bool),
        unit: &str,
    ) -> bool {
        if !self.finite(path, what, v) {
            return false;
        }
        let above = if lo_open { v > lo } else { v >= lo };
        let below = if hi_open { v < hi } else { v <= hi };
        if above && below {
            return true;
        }
        let interval = format!(
            "{}{}, {}{}",
            if lo_open { "(" } else { "[" },
            num(lo),
            num(hi),
            if hi_open { ")" } else { "]" }
        );
        self.push(
            path,
            &format!("{} in {interval}", last_key(path)),
            format!("{what} must be in {interval}{}, got {}{}", unit_suffix(unit), num(v), unit_suffix(unit)),
        );
        false
    }
}

fn last_key(path: &str) -> &str {
    path.rsplit('.').next().unwrap_or(path)
}

fn unit_suffix(unit: &str) -> String {
    match unit {
        "" => String::new(),
        "°" => "°".to_string(),
        u => format!(" {u}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn messages(c: &Checker) -> Vec<String> {
        c.problems.iter().map(|p| format!("{} [{}]", p, p.rule)).collect()
    }

    #[test]
    fn number_rules_state_the_value_and_the_unit() {
        let mut c = Checker::default();
        assert!(c.positive("materials.water.density", "density", 1000.0, "kg/m³"));
        assert!(!c.positive("materials.water.density", "density", -1000.0, "kg/m³"));
        assert!(!c.non_negative("a.viscosity", "viscosity", -1.0, "Pa s"));
        assert!(!c.finite("time.end", "end time", f64::NAN));
        assert!(!c.point("gravity", "gravity", (0.0, f64::INFINITY)));
        assert_eq!(
            messages(&c),
            [
                "materials.water.density: density must be positive, got -1000 kg/m³ [density > 0]",
                "a.viscosity: viscosity must not be negative, got -1 Pa s [viscosity >= 0]",
                "time.end: end time must be a finite number, got NaN [finite]",
                "gravity: gravity must have finite coordinates, got (0, inf) [finite]",
            ]
        );
    }

    #[test]
    fn intervals_show_open_and_closed_ends() {
        let mut c = Checker::default();
        assert!(c.in_range("s.phi", "friction angle", 0.0, (0.0, false), (90.0, true), "°"));
        assert!(!c.in_range("s.phi", "friction angle", 90.0, (0.0, false), (90.0, true), "°"));
        assert!(!c.in_range("time.cfl", "CFL number", 0.0, (0.0, true), (1.0, false), ""));
        assert_eq!(
            messages(&c),
            [
                "s.phi: friction angle must be in [0, 90)°, got 90° [phi in [0, 90)]",
                "time.cfl: CFL number must be in (0, 1], got 0 [cfl in (0, 1]]",
            ]
        );
    }
}
