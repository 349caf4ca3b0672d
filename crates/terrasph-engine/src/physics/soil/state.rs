//! Soil state before the pair pass: sound speed and artificial stress ([`ArtificialStress`],
//! the soil plugin's column of the fused pair pass).

use super::SoilMaterials;
use crate::ground::cache::ParticleCache;
use crate::ground::config::SimConfig;
use crate::ground::kernel::with_kernel;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::{Kernel, SymTensor, Vector};

/// The artificial stress R of every particle, in the cache's sorted order, with 1/W(dx) for
/// the factor f_ij = W(r_ij)/W(dx) (Monaghan 2000; Gray, Monaghan & Swift 2001): the soil
/// plugin's column of the fused pair pass (`physics::pair_forces`), written by
/// [`soil_state`] every step. The pair pass adds the term when `r` has one entry per particle
/// and `inv_wdx > 0`: never without the soil plugin or with ε = 0 for every material.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct ArtificialStress {
    /// R per particle \[Pa m⁶/kg²\] (empty while no material has ε > 0).
    pub r: Vec<SymTensor>,
    /// 1/W(dx) \[m² in 2D, m³ in 3D\] (0 while no material has ε > 0).
    pub inv_wdx: f64,
}

/// Exponent n of f_ij^n in the artificial stress term (Monaghan 2000: n = 4).
pub const ART_STRESS_EXPONENT: i32 = 4;

/// System (`Stress/State`): for soil particles of the cache, the sound speed c = c_s (the
/// P-wave speed, used by the artificial viscosity and the time step), and, where the material
/// has ε > 0, the artificial stress R_i (Gray, Monaghan & Swift 2001, Eqs. 4.5–4.8): in the
/// principal frame of the in-plane stress, R'_k = −ε σ'_k/ρ² for tensile σ'_k > 0 (else 0),
/// rotated back \[Pa m⁶/kg²\]. The pair pass adds Σ_j m_j f_ij⁴ (R_i + R_j)·∇_i W_ij with
/// f_ij = W(r_ij)/W(dx). Reads cache p, s, ρ; writes cache c, `has_stress` and the
/// [`ArtificialStress`].
pub fn soil_state<V: Vector>(
    mut cache: ResMut<ParticleCache<V>>,
    soil: Res<SoilMaterials>,
    config: Res<SimConfig<V>>,
    mut art: ResMut<ArtificialStress>,
) {
    let cache = &mut *cache;
    cache.has_stress = true;
    let by_mat = &soil.by_material;
    let mat = &cache.mat;
    cache.c.par_iter_mut().enumerate().with_min_len(1024).for_each(|(i, c)| {
        if let Some(Some(s)) = by_mat.get(mat[i] as usize) {
            *c = s.sound_speed;
        }
    });
    if !by_mat.iter().flatten().any(|s| s.artificial_stress > 0.0) {
        return;
    }
    let w_dx = with_kernel!(config.kernel, config.h, V::DIM, |k| k.w(config.dx));
    art.inv_wdx = 1.0 / w_dx;
    let (p, s, rho) = (&cache.p, &cache.stress, &cache.rho);
    art.r.resize(p.len(), SymTensor::ZERO);
    art.r.par_iter_mut().enumerate().with_min_len(1024).for_each(|(i, r)| {
        *r = match by_mat.get(mat[i] as usize) {
            Some(Some(sp)) if sp.artificial_stress > 0.0 => {
                let sigma = s[i] - SymTensor::isotropic(p[i]);
                artificial_stress(&sigma, sp.artificial_stress, rho[i])
            }
            _ => SymTensor::ZERO,
        };
    });
}

/// R for stress `sigma` \[Pa\] (tension positive), ε, density ρ \[kg/m³\] (in-plane, 2D).
pub fn artificial_stress(sigma: &SymTensor, eps: f64, rho: f64) -> SymTensor {
    let theta = 0.5 * (2.0 * sigma.xy).atan2(sigma.xx - sigma.yy);
    let (sn, cs) = theta.sin_cos();
    let s1 = cs * cs * sigma.xx + 2.0 * cs * sn * sigma.xy + sn * sn * sigma.yy;
    let s2 = sn * sn * sigma.xx - 2.0 * cs * sn * sigma.xy + cs * cs * sigma.yy;
    let k = -eps / (rho * rho);
    let r1 = if s1 > 0.0 { k * s1 } else { 0.0 };
    let r2 = if s2 > 0.0 { k * s2 } else { 0.0 };
    SymTensor {
        xx: r1 * cs * cs + r2 * sn * sn,
        yy: r1 * sn * sn + r2 * cs * cs,
        xy: (r1 - r2) * sn * cs,
        ..SymTensor::ZERO
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn artificial_stress_acts_only_on_tension_along_its_principal_axis() {
        // uniaxial tension along 30°: R is −ε σ/ρ² along that axis, nothing across it
        let (s, c) = (30f64.to_radians().sin(), 30f64.to_radians().cos());
        let t = 1000.0;
        let sigma = SymTensor { xx: t * c * c, yy: t * s * s, xy: t * s * c, ..SymTensor::ZERO };
        let r = artificial_stress(&sigma, 0.3, 2000.0);
        let k = -0.3 * t / (2000.0 * 2000.0);
        assert!((r.xx - k * c * c).abs() < 1e-15 && (r.yy - k * s * s).abs() < 1e-15);
        assert!((r.xy - k * s * c).abs() < 1e-15);
        // compression: nothing
        let r = artificial_stress(&(sigma * -1.0), 0.3, 2000.0);
        assert_eq!(r, SymTensor::ZERO);
    }
}
