//! Named presets of the numerical knobs: `fast`, `balanced`, `accurate`.
//!
//! A preset sets `numerics.kernel`, `numerics.integrator`, `numerics.density`,
//! `numerics.density_diffusion`, and the resolution: `resolution.dx` = the smallest extent of
//! any body (width or height of its bounding box) divided by [`Preset::across`]. The values come
//! from the dam-break study (`validation/study/README.md`): each preset is a point on its
//! Pareto front of front error against wall time.

use serde::{Deserialize, Serialize};

use crate::schema::{DensityMode, Integrator, KernelKind, Numerics, Scenario};

/// A named choice of speed against accuracy (`numerics.preset`, `terrasph run --preset`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Preset {
    /// 14 particles across, Wendland C2, leap-frog, δ = 0 (dam-break front 3.7 % from the
    /// converged one).
    Fast,
    /// 28 particles across, Wendland C2, leap-frog, δ = 0 (front 0.3 % from the converged one,
    /// about 18× the cost of `fast`).
    Balanced,
    /// 40 particles across, Wendland C2, leap-frog, δ-SPH 0.1 (front 0.14 % from the converged
    /// one, about 4× the cost of `balanced`).
    Accurate,
}

impl Preset {
    /// Every preset, cheapest first.
    pub const ALL: [Preset; 3] = [Preset::Fast, Preset::Balanced, Preset::Accurate];

    /// Its name on the command line (`fast`, `balanced`, `accurate`).
    pub fn name(self) -> &'static str {
        match self {
            Preset::Fast => "fast",
            Preset::Balanced => "balanced",
            Preset::Accurate => "accurate",
        }
    }

    /// The knobs it sets (the preset field itself is kept).
    pub fn numerics(self) -> Numerics {
        let (kernel, integrator, density_diffusion) = match self {
            Preset::Fast => (KernelKind::WendlandC2, Integrator::LeapFrog, 0.0),
            Preset::Balanced => (KernelKind::WendlandC2, Integrator::LeapFrog, 0.0),
            Preset::Accurate => (KernelKind::WendlandC2, Integrator::LeapFrog, 0.1),
        };
        Numerics {
            kernel,
            density: DensityMode::Continuity,
            density_diffusion,
            integrator,
            preset: Some(self),
            neighbour_skin: crate::schema::DEFAULT_NEIGHBOUR_SKIN,
        }
    }

    /// Particles across the smallest body dimension.
    pub fn across(self) -> u32 {
        match self {
            Preset::Fast => 14,
            Preset::Balanced => 28,
            Preset::Accurate => 40,
        }
    }

    /// Write the preset's knobs into `scenario.numerics` and its spacing into
    /// `scenario.resolution.dx` (unchanged when the scenario has no body of positive extent).
    pub fn apply(self, scenario: &mut Scenario) {
        // The neighbour skin changes the cost, not the result: a preset keeps it.
        let skin = scenario.numerics.neighbour_skin;
        scenario.numerics = self.numerics();
        scenario.numerics.neighbour_skin = skin;
        let smallest = scenario
            .bodies
            .iter()
            .map(|b| {
                let ((x0, y0), (x1, y1)) = crate::geometry::shape_bounds(&b.shape);
                (x1 - x0).min(y1 - y0)
            })
            .filter(|e| e.is_finite() && *e > 0.0)
            .fold(f64::INFINITY, f64::min);
        if smallest.is_finite() {
            scenario.resolution.dx = smallest / self.across() as f64;
        }
    }
}

impl std::fmt::Display for Preset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Preset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Preset::ALL
            .into_iter()
            .find(|p| p.name() == s.to_ascii_lowercase())
            .ok_or_else(|| format!("unknown preset `{s}` (expected one of: fast, balanced, accurate)"))
    }
}

/// Apply `scenario.numerics.preset`, if any.
pub fn apply_preset(scenario: &mut Scenario) {
    if let Some(p) = scenario.numerics.preset {
        p.apply(scenario);
    }
}

/// Whether the override `PATH=VALUE` sets the preset (`numerics.preset=...`).
pub fn sets_preset(set: &str) -> bool {
    set.split_once('=').is_some_and(|(path, _)| path.trim() == "numerics.preset")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for p in Preset::ALL {
            assert_eq!(p.name().parse::<Preset>(), Ok(p));
            assert_eq!(p.numerics().preset, Some(p));
        }
        assert_eq!(
            "quick".parse::<Preset>(),
            Err("unknown preset `quick` (expected one of: fast, balanced, accurate)".to_string())
        );
    }
}
