//! SPH velocity gradient, shared by the Newtonian viscous stress (Bui et al. 2007, Eq. 23)
//! and the soil strain rate and spin (Eqs. 32–33).

use crate::ground::cache::ParticleCache;
use glam::DMat3;
use terrasph_core::{Kernel, Vector};

/// ∇v at sorted particle i: Σ_j (m_j/ρ_j) v_ji ⊗ ∇_i W_ij [1/s], with v_ji = v_j − v_i taken
/// from `vel_visc` (so wall particles contribute their no-slip mirror velocity). Column β of
/// the result holds ∂v/∂x^β (glam is column-major: `grad.col(β)[α]` = ∂v^α/∂x^β), the
/// convention of `terrasph_core::constitutive::jaumann`. Sums over neighbours of the same
/// interaction group and over boundary particles (a boundary particle i sums over all).
/// Reads m_j/ρ_j from [`ParticleCache::volume`]: call [`ParticleCache::fill_volumes`] first.
#[inline]
pub fn velocity_gradient<V: Vector, K: Kernel>(cache: &ParticleCache<V>, i: usize, kernel: &K) -> DMat3 {
    debug_assert_eq!(cache.volume.len(), cache.pos.len(), "fill_volumes before velocity_gradient");
    let s2 = kernel.support() * kernel.support();
    let mi = cache.materials[cache.mat[i] as usize];
    let xi = cache.pos[i];
    let vi = cache.vel_visc[i];
    // m[β][α] = ∂v^α/∂x^β, only the V::DIM × V::DIM entries (in 2D the z row and column of
    // the 3×3 sum are +0 anyway: each entry is the same products in the same order)
    let mut m = [[0.0f64; 3]; 3];
    cache.neighbours.for_each(i, |j| {
        let d = cache.grid.min_image(xi - cache.pos[j]);
        let r2 = d.length_squared();
        if r2 >= s2 || j == i {
            return;
        }
        let mj = cache.materials[cache.mat[j] as usize];
        if !(mj.boundary || mj.group == mi.group || mi.boundary) {
            return;
        }
        let g = d * kernel.grad_factor(r2.sqrt());
        let vji = (cache.vel_visc[j] - vi) * cache.volume[j];
        for (b, col) in m.iter_mut().enumerate().take(V::DIM) {
            let gb = g.get(b);
            for (a, e) in col.iter_mut().enumerate().take(V::DIM) {
                *e += vji.get(a) * gb;
            }
        }
    });
    DMat3::from_cols_array_2d(&m)
}
