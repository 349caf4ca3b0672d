//! The scenario's top-level fields: `version`, `gravity` and `seepage_cell`.

use super::Checker;
use crate::schema::{SCHEMA_VERSION, Scenario};

impl Checker {
    /// The schema version, gravity, and a seepage cell's gradient and periodic axes.
    pub(super) fn header(&mut self, s: &Scenario) {
        if s.version != SCHEMA_VERSION {
            self.push(
                "version",
                "version == 1",
                format!(
                    "unsupported scenario version {}; this program reads version {SCHEMA_VERSION}",
                    s.version
                ),
            );
        }
        self.point("gravity", "gravity", s.gravity);
        if let Some(cell) = &s.seepage_cell
            && self.point("seepage_cell.hydraulic_gradient", "hydraulic gradient", cell.hydraulic_gradient)
            && (s.periodic.x.is_none() || s.periodic.y.is_none())
        {
            self.push(
                "seepage_cell",
                "periodic x and y",
                "a seepage cell needs periodic.x and periodic.y (its mean pressure gradient replaces \
                 the pressure difference a periodic domain cannot hold)",
            );
        }
    }
}
