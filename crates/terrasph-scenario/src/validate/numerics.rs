//! The `numerics` section: density diffusion and the neighbour skin.

use super::Checker;
use crate::schema::Scenario;

impl Checker {
    /// `numerics.density_diffusion` and `numerics.neighbour_skin`, both in \[0, 1\].
    pub(super) fn numerics(&mut self, s: &Scenario) {
        let delta = s.numerics.density_diffusion;
        if !(delta.is_finite() && (0.0..=1.0).contains(&delta)) {
            self.push(
                "numerics.density_diffusion",
                "0 <= density_diffusion <= 1",
                format!("density diffusion must be in [0, 1], got {delta}"),
            );
        }
        let skin = s.numerics.neighbour_skin;
        if !(skin.is_finite() && (0.0..=1.0).contains(&skin)) {
            self.push(
                "numerics.neighbour_skin",
                "0 <= neighbour_skin <= 1",
                format!("the neighbour skin must be in [0, 1] (a fraction of the support 2h), got {skin}"),
            );
        }
    }
}
