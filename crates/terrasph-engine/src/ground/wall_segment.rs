//! A repulsive wall segment and its force (Bui et al. 2007, Eq. 43): plain geometry over the
//! law of `terrasph-core/src/repulsive_wall.rs`. It lives in the ground because the walls plugin
//! (which applies it) and the wall-force probe (which sums its reaction) both read it.

use terrasph_core::{RepulsiveWall, Vector};

/// One wall segment carrying ghost particles at spacing `spacing`, from `a` to `b`; in 3D a
/// panel: the parallelogram spanned by `b − a` and `across` (orthogonal), ghosts on its
/// lattice of that spacing; or a triangle `(a, b, a + across)`, ghosts on the rows of that
/// lattice parallel to `b − a` that fall inside it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RepulsiveSegment<V: Vector> {
    /// Start \[m\].
    pub a: V,
    /// End \[m\].
    pub b: V,
    /// Second edge of a 3D panel, orthogonal to `b − a`, or of a triangle (its third corner
    /// less `a`, any direction off `b − a`) \[m\]; zero for a line (2D).
    pub across: V,
    /// Whether the panel is the triangle `(a, b, a + across)` (a mesh's or a polygon's face).
    pub triangle: bool,
    /// Ghost spacing along the segment \[m\].
    pub spacing: f64,
    /// Force law.
    pub law: RepulsiveWall,
    /// Index of the wall this segment belongs to (for the wall-force probe).
    pub wall: usize,
}

/// Relative margin on r₀² of the early exit of [`RepulsiveSegment::accel`] for a particle far
/// from a 2D segment's line \[-\].
const LINE_MARGIN: f64 = 1e-9;

impl<V: Vector> RepulsiveSegment<V> {
    /// Acceleration of a particle at `x` from this segment's ghosts \[m/s²\]: Σ_k F(x − x_k)
    /// over ghosts x_k = a + k·spacing·t̂ within r₀ (Eq. 43).
    /// For a panel, over its ghosts `a + k·spacing·t̂ + j·spacing·ŵ`.
    #[inline]
    pub fn accel(&self, x: V) -> V {
        if self.triangle {
            return self.triangle_accel(x);
        }
        if self.across != V::ZERO {
            return self.panel_accel(x);
        }
        let ab = self.b - self.a;
        let len = ab.length();
        let t_hat = ab / len;
        let rel = x - self.a;
        let t = rel.dot(t_hat);
        let r0 = self.law.r0;
        if t < -r0 || t > len + r0 {
            return V::ZERO;
        }
        // Every ghost lies on the line, so none is within r₀ of a particle r₀ or more off it:
        // the sum below would add only zeros (F = 0 at r ≥ r₀). The margin keeps the ghosts'
        // rounding (10⁻¹⁶ of a coordinate) on the safe side, so the result is the same bits.
        if (rel - t_hat * t).length_squared() >= r0 * r0 * (1.0 + LINE_MARGIN) {
            return V::ZERO;
        }
        let n_ghosts = (len / self.spacing).round() as i64;
        let k0 = (((t - r0) / self.spacing).floor() as i64).max(0);
        let k1 = (((t + r0) / self.spacing).ceil() as i64).min(n_ghosts);
        let mut acc = V::ZERO;
        for k in k0..=k1 {
            let g = self.a + t_hat * (k as f64 * self.spacing);
            let d = x - g;
            acc += d * self.law.factor(d.length_squared());
        }
        acc
    }

    /// [`Self::accel`] of a panel (Eq. 43 summed over its ghost lattice).
    fn panel_accel(&self, x: V) -> V {
        let r0 = self.law.r0;
        let (ab, lw) = (self.b - self.a, self.across.length());
        let lu = ab.length();
        let (t_hat, w_hat) = (ab / lu, self.across / lw);
        let rel = x - self.a;
        let (t, s) = (rel.dot(t_hat), rel.dot(w_hat));
        let normal = rel - t_hat * t - w_hat * s;
        if t < -r0 || t > lu + r0 || s < -r0 || s > lw + r0 || normal.length_squared() >= r0 * r0 {
            return V::ZERO;
        }
        let sp = self.spacing;
        let range = |c: f64, len: f64| {
            let n = (len / sp).round() as i64;
            ((((c - r0) / sp).floor() as i64).max(0), (((c + r0) / sp).ceil() as i64).min(n))
        };
        let ((k0, k1), (j0, j1)) = (range(t, lu), range(s, lw));
        let mut acc = V::ZERO;
        for j in j0..=j1 {
            let row = self.a + w_hat * (j as f64 * sp);
            for k in k0..=k1 {
                let d = x - (row + t_hat * (k as f64 * sp));
                acc += d * self.law.factor(d.length_squared());
            }
        }
        acc
    }

    /// [`Self::accel`] of a triangle (Eq. 43 summed over its ghosts): the rows s = j·spacing
    /// (j ≥ 0) across the edge `a`–`b`, each with the ghosts t = k·spacing along it that lie
    /// in the triangle (to 10⁻⁹ of a spacing). Two triangles sharing an edge lay their rows
    /// independently, so across a mesh's edge the ghosts may stand closer or further apart
    /// than one spacing (not measured).
    fn triangle_accel(&self, x: V) -> V {
        let r0 = self.law.r0;
        let ab = self.b - self.a;
        let lu = ab.length();
        let t_hat = ab / lu;
        let ct = self.across.dot(t_hat);
        let height_vec = self.across - t_hat * ct;
        let height = height_vec.length();
        let w_hat = height_vec / height;
        let rel = x - self.a;
        let (t, s) = (rel.dot(t_hat), rel.dot(w_hat));
        let normal = rel - t_hat * t - w_hat * s;
        let (t_lo, t_hi) = (ct.min(0.0), ct.max(lu));
        if t < t_lo - r0 || t > t_hi + r0 || s < -r0 || s > height + r0 || normal.length_squared() >= r0 * r0
        {
            return V::ZERO;
        }
        let sp = self.spacing;
        let tol = 1e-9;
        let j0 = (((s - r0) / sp).floor() as i64).max(0);
        let j1 = (((s + r0) / sp).ceil() as i64).min((height / sp + tol).floor() as i64);
        let mut acc = V::ZERO;
        for j in j0..=j1 {
            let sj = j as f64 * sp;
            let f = sj / height;
            // the row's ends on the edges a–c and b–c
            let (left, right) = (ct * f, lu + (ct - lu) * f);
            let k0 = ((left / sp - tol).ceil() as i64).max(((t - r0) / sp).floor() as i64);
            let k1 = ((right / sp + tol).floor() as i64).min(((t + r0) / sp).ceil() as i64);
            let row = self.a + w_hat * sj;
            for k in k0..=k1 {
                let d = x - (row + t_hat * (k as f64 * sp));
                acc += d * self.law.factor(d.length_squared());
            }
        }
        acc
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn segment(a: DVec3, b: DVec3, across: DVec3, triangle: bool) -> RepulsiveSegment<DVec3> {
        let law = RepulsiveWall { strength: 10.0, r0: 0.02 };
        RepulsiveSegment { a, b, across, triangle, spacing: 0.01, law, wall: 0 }
    }

    /// The ghosts a panel or triangle sums over, by brute force: every lattice point
    /// a + k sp t̂ + j sp ŵ in the shape.
    fn brute(s: &RepulsiveSegment<DVec3>, x: DVec3) -> DVec3 {
        let (t_hat, lu) = ((s.b - s.a).normalize(), (s.b - s.a).length());
        let ct = s.across.dot(t_hat);
        let hv = s.across - t_hat * ct;
        let (w_hat, h) = (hv.normalize(), hv.length());
        let mut acc = DVec3::ZERO;
        for j in 0..=((h / s.spacing + 1e-9).floor() as i64) {
            for k in -200..=200 {
                let (tk, sj) = (k as f64 * s.spacing, j as f64 * s.spacing);
                let inside = if s.triangle {
                    let f = sj / h;
                    tk >= ct * f - 1e-9 * s.spacing && tk <= lu + (ct - lu) * f + 1e-9 * s.spacing
                } else {
                    tk >= -1e-12 && tk <= lu + 1e-12
                };
                if inside {
                    let d = x - (s.a + t_hat * tk + w_hat * sj);
                    acc += d * s.law.factor(d.length_squared());
                }
            }
        }
        acc
    }

    #[test]
    fn a_lines_repulsion_is_the_sum_over_all_its_ghosts_bit_for_bit() {
        // a tilted 2D line; particles on both sides, near its ends and around the distance r₀
        // from it, where the early exit for particles off the line begins
        use glam::DVec2;
        let law = RepulsiveWall { strength: 10.0, r0: 0.02 };
        let (a, b) = (DVec2::new(0.1, 0.03), DVec2::new(0.37, 0.21));
        let line =
            RepulsiveSegment { a, b, across: DVec2::ZERO, triangle: false, spacing: 0.01, law, wall: 0 };
        let (len, t_hat) = ((b - a).length(), (b - a) / (b - a).length());
        let n_hat = DVec2::new(-t_hat.y, t_hat.x);
        let ghosts = (len / line.spacing).round() as i64;
        let (mut near, mut far) = (0, 0);
        for i in 0..2000 {
            let f = |k: u32| ((i * k) % 1009) as f64 / 1009.0;
            let off = law.r0 * (2.4 * f(17) - 1.2);
            let x = a + t_hat * (len * (1.2 * f(31) - 0.1)) + n_hat * off;
            let mut all = DVec2::ZERO;
            for k in 0..=ghosts {
                let d = x - (a + t_hat * (k as f64 * line.spacing));
                all += d * law.factor(d.length_squared());
            }
            assert_eq!(line.accel(x), all, "{x:?}, {off} off the line");
            if off.abs() < law.r0 {
                near += usize::from(all != DVec2::ZERO);
            } else {
                far += 1;
            }
        }
        assert!(near > 500 && far > 200, "both sides of r₀ sampled ({near}, {far})");
    }

    #[test]
    fn a_triangles_repulsion_is_the_sum_over_its_ghosts() {
        // an obtuse triangle tilted out of every coordinate plane
        let (a, b) = (DVec3::new(0.1, 0.0, 0.02), DVec3::new(0.25, 0.03, 0.0));
        let across = DVec3::new(-0.05, 0.09, 0.04);
        let tri = segment(a, b, across, true);
        let n = (b - a).cross(across).normalize();
        let mut hits = 0;
        for i in 0..400 {
            // points near the plane, within and around the triangle
            let f = |k: u32| ((i * k) % 97) as f64 / 97.0;
            let x =
                a + (b - a) * (1.4 * f(13) - 0.2) + across * (1.4 * f(29) - 0.2) + n * (0.03 * f(7) - 0.015);
            let (fast, slow) = (tri.accel(x), brute(&tri, x));
            assert!((fast - slow).length() <= 1e-9 * slow.length().max(1.0), "{x:?}: {fast:?} vs {slow:?}");
            hits += usize::from(slow != DVec3::ZERO);
        }
        assert!(hits > 50, "the sample reaches the ghosts ({hits})");
    }

    #[test]
    fn two_triangles_of_a_rectangle_push_as_its_panel_does_in_the_middle() {
        // the rectangle [0, 0.2] × [0, 0.1] at z = 0 as one panel and as two right triangles
        let (o, u, w) = (DVec3::ZERO, DVec3::new(0.2, 0.0, 0.0), DVec3::new(0.0, 0.1, 0.0));
        let panel = segment(o, o + u, w, false);
        let lower = segment(o, o + u, w, true);
        let upper = segment(o + u + w, o + w, -w, true);
        // above each triangle, more than r0 from the diagonal (whose ghosts both lay): the same
        // ghosts
        for x in [DVec3::new(0.05, 0.02, 0.012), DVec3::new(0.16, 0.085, 0.009)] {
            let both = lower.accel(x) + upper.accel(x);
            assert!((both - panel.accel(x)).length() <= 1e-12 * panel.accel(x).length(), "{x:?}");
            assert!(panel.accel(x).z > 0.0, "pushes away from the plane");
        }
    }
}
