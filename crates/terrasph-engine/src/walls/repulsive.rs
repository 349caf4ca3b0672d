//! The paper's solid boundary: a line of repulsive ghost particles (Bui et al. 2007, Eq. 43).

use crate::cache::ParticleCache;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::{RepulsiveWall, Vector};

/// One wall segment carrying ghost particles at spacing `spacing`, from `a` to `b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RepulsiveSegment<V: Vector> {
    /// Start \[m\].
    pub a: V,
    /// End \[m\].
    pub b: V,
    /// Ghost spacing along the segment \[m\].
    pub spacing: f64,
    /// Force law.
    pub law: RepulsiveWall,
    /// Index of the wall this segment belongs to (for the wall-force probe).
    pub wall: usize,
}

/// All repulsive segments of the scene.
#[derive(Resource, Clone, Debug, Default)]
pub struct RepulsiveWalls<V: Vector> {
    /// Segments.
    pub segments: Vec<RepulsiveSegment<V>>,
}

impl<V: Vector> RepulsiveSegment<V> {
    /// Acceleration of a particle at `x` from this segment's ghosts \[m/s²\]: Σ_k F(x − x_k)
    /// over ghosts x_k = a + k·spacing·t̂ within r₀ (Eq. 43).
    #[inline]
    pub fn accel(&self, x: V) -> V {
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
}

/// System (`Forces/Extra`): add the ghost-line repulsion to every moving particle.
/// Reads cache positions and the segments; adds to cache `rates.acc`.
pub fn repulsive_walls<V: Vector>(mut cache: ResMut<ParticleCache<V>>, walls: Res<RepulsiveWalls<V>>) {
    let ParticleCache { pos, rates, mat, materials, .. } = &mut *cache;
    let (pos, mat, materials) = (&*pos, &*mat, &*materials);
    rates.par_iter_mut().with_min_len(1024).enumerate().for_each(|(i, r)| {
        if materials[mat[i] as usize].boundary {
            return;
        }
        for s in &walls.segments {
            r.acc += s.accel(pos[i]);
        }
    });
}
