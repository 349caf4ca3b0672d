//! The domain of a scene: the one given, checked against every particle and every point a
//! moving wall sweeps, or one chosen around them.

use crate::ground::error::BuildError;
use crate::ground::model_setup::SetupState;
use crate::scene::{Scene, up_axis};
use terrasph_core::Vector;

impl<V: Vector> Scene<V> {
    /// The domain: the one given, which must hold every particle at the start and every
    /// point a moving wall sweeps, or the points' bounding box (with the nozzles' buffers)
    /// grown by 10 % and 4h, and against gravity by the scene's height.
    pub(super) fn domain(&self, state: &SetupState<V>) -> Result<(V, V), BuildError> {
        let (g, up, h) = (self.gravity.length(), up_axis(self.gravity), self.h());
        let (domain_min, domain_max) = self.domain.unwrap_or_else(|| {
            let pts = || state.points.iter().chain(&state.extent).chain(state.swept.iter().map(|s| &s.1));
            let lo = pts().fold(V::splat(f64::INFINITY), |a, &b| a.min_elem(b));
            let hi = pts().fold(V::splat(f64::NEG_INFINITY), |a, &b| a.max_elem(b));
            let margin = (hi - lo) * 0.1 + V::splat(4.0 * h);
            let (mut lo, mut hi) = (lo - margin, hi + margin);
            // Containers are open against gravity: leave room for splashes the height of the
            // scene above it (they fall back); leaving the domain elsewhere stops the run.
            if g > 0.0 {
                let extent: f64 = (0..V::DIM).map(|a| up.get(a).abs() * (hi.get(a) - lo.get(a))).sum();
                hi += up.max_elem(V::ZERO) * extent;
                lo += up.min_elem(V::ZERO) * extent;
            }
            (lo, hi)
        });
        let outside = |x: &V| {
            (0..V::DIM).any(|a| {
                self.periodic[a].is_none() && (x.get(a) < domain_min.get(a) || x.get(a) > domain_max.get(a))
            })
        };
        // A given domain must hold every particle at the start (wall layers reach
        // (layers − ½)·dx behind their wall line, further at a coarse resolution).
        if self.domain.is_some()
            && let Some(x) = state.points.iter().find(|x| outside(x))
        {
            return Err(BuildError::OutsideDomain {
                point: format!("{x:?}"),
                min: format!("{domain_min:?}"),
                max: format!("{domain_max:?}"),
            });
        }
        // A moving wall must stay inside the domain over the whole run.
        if let Some((wi, x)) = state.swept.iter().find(|(_, x)| outside(x)) {
            let name = self
                .particle_walls
                .get(*wi)
                .map(|w| w.name.clone())
                .or_else(|| self.repulsive_walls.get(wi - self.particle_walls.len()).map(|w| w.name.clone()))
                .unwrap_or_default();
            return Err(BuildError::WallLeavesDomain {
                wall: name,
                point: format!("{x:?}"),
                min: format!("{domain_min:?}"),
                max: format!("{domain_max:?}"),
            });
        }
        Ok((domain_min, domain_max))
    }
}
