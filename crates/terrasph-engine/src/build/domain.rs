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

/// The Verlet skin the grid can hold: `s` \[-\], or less where a periodic axis is shorter
/// than the cells of the support (1 + s)·2h need (`terrasph_core::grid::max_support`,
/// `terrasph_core::GridError::PeriodTooShort`): then the largest skin that fits, or 0.
/// The skin only changes the cost (the loops cut at 2h), so a narrow periodic box, such as the
/// 5 cm column of `upward_seepage.ron` at a coarse dx, runs with a smaller skin instead of
/// failing; the reduction is logged. An axis too short even for s = 0 is left to the grid's
/// error.
pub(crate) fn fitting_skin(s: f64, h: f64, periodic: &[Option<terrasph_core::PeriodicAxis>; 3]) -> f64 {
    // 10⁻⁹ below the bound, so that the grid's floor(L / cell) does not fall short by round-off
    let largest = terrasph_core::grid::max_support(periodic) / (2.0 * h) * (1.0 - 1e-9) - 1.0;
    let fit = s.min(largest).max(0.0);
    if fit < s {
        tracing::info!("neighbour_skin {s} reduced to {fit:.3}: a periodic axis holds no more");
    }
    fit
}

#[cfg(test)]
mod tests {
    use super::fitting_skin;
    use terrasph_core::PeriodicAxis;

    #[test]
    fn a_narrow_periodic_axis_reduces_the_skin_to_what_the_grid_holds() {
        let h = 0.0013;
        // no periodic axis, or a wide one: the skin as asked
        assert_eq!(fitting_skin(0.1, h, &[None; 3]), 0.1);
        let wide = Some(PeriodicAxis { min: 0.0, max: 1.0 });
        assert_eq!(fitting_skin(0.1, h, &[wide, None, None]), 0.1);
        // 5 cm at h = 1.3 cm: 5 cells of (1 + s)·h need s ≤ 0.05/(5 h) − 1 = −0.23 → 0
        let narrow = Some(PeriodicAxis { min: 0.0, max: 0.05 });
        assert_eq!(fitting_skin(0.1, 0.013, &[narrow, None, None]), 0.0);
        // 5 cm at h = 9.1 mm: s ≤ 0.05/(5 h) − 1 = 0.0989; the grid holds it, not 10⁻⁶ more
        let s = fitting_skin(0.1, 0.0091, &[narrow, None, None]);
        let max = 0.05 / (5.0 * 0.0091) - 1.0;
        assert!(s <= max && s > max - 1e-8, "{s} against {max}");
        let grid = |s: f64| {
            terrasph_core::CellGrid::new(&terrasph_core::GridSpec::<glam::DVec2> {
                min: glam::DVec2::ZERO,
                max: glam::DVec2::new(0.05, 1.0),
                periodic: [narrow, None, None],
                support: (1.0 + s) * 2.0 * 0.0091,
            })
        };
        assert!(grid(s).is_ok());
        assert!(grid(s + 1e-6).is_err());
    }
}
