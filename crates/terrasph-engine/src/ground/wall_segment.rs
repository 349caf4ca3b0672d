//! A repulsive wall segment and its force (Bui et al. 2007, Eq. 43): plain geometry over the
//! law of `terrasph-core/src/repulsive_wall.rs`. It lives in the ground because the walls plugin
//! (which applies it) and the wall-force probe (which sums its reaction) both read it.

use terrasph_core::{RepulsiveWall, Vector};

/// One wall segment carrying ghost particles at spacing `spacing`, from `a` to `b`; in 3D a
/// panel: the parallelogram spanned by `b − a` and `across` (orthogonal), ghosts on its
/// lattice of that spacing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RepulsiveSegment<V: Vector> {
    /// Start \[m\].
    pub a: V,
    /// End \[m\].
    pub b: V,
    /// Second edge of a 3D panel, orthogonal to `b − a` \[m\]; zero for a line (2D).
    pub across: V,
    /// Ghost spacing along the segment \[m\].
    pub spacing: f64,
    /// Force law.
    pub law: RepulsiveWall,
    /// Index of the wall this segment belongs to (for the wall-force probe).
    pub wall: usize,
}

impl<V: Vector> RepulsiveSegment<V> {
    /// Acceleration of a particle at `x` from this segment's ghosts \[m/s²\]: Σ_k F(x − x_k)
    /// over ghosts x_k = a + k·spacing·t̂ within r₀ (Eq. 43).
    /// For a panel, over its ghosts `a + k·spacing·t̂ + j·spacing·ŵ`.
    #[inline]
    pub fn accel(&self, x: V) -> V {
        if self.across != V::ZERO {
            return self.panel_accel(x);
        }
        let ab = self.b - self.a;
        let len = ab.length();
        let t_hat = ab / len;
        let t = (x - self.a).dot(t_hat);
        let r0 = self.law.r0;
        if t < -r0 || t > len + r0 {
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
}
