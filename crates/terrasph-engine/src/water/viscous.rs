//! Newtonian shear stress by the SPH strain rate (Bui et al. 2007, Eqs. 15, 16, 23).

use super::WaterMaterials;
use crate::cache::ParticleCache;
use crate::config::SimConfig;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::{CubicSpline, Kernel, KernelKind, SymTensor, Vector, WendlandC2};

/// System (`Stress/Rates`): τ_i = μ ε_i with
/// ε_i^{αβ} = Σ_j (m_j/ρ_j)\[v_ji^β ∂_α W_ij + v_ji^α ∂_β W_ij − ⅔ (v_ji·∇_i W_ij) δ^{αβ}\]
/// (Eq. 23; Eqs. 15–16) \[Pa\], for water particles and for the wall particles next to them
/// (with the water's μ and their no-slip velocity, so the wall shear enters Eq. 22).
/// Reads cache positions, `vel_visc`, masses, densities; writes cache `stress`.
pub fn newtonian_stress<V: Vector>(
    mut cache: ResMut<ParticleCache<V>>,
    water: Res<WaterMaterials>,
    config: Res<SimConfig<V>>,
) {
    match config.kernel {
        KernelKind::CubicSpline => pass(&mut cache, &water, CubicSpline::new(config.h, V::DIM)),
        KernelKind::WendlandC2 => pass(&mut cache, &water, WendlandC2::new(config.h, V::DIM)),
    }
}

fn pass<V: Vector, K: Kernel>(cache: &mut ParticleCache<V>, water: &WaterMaterials, kernel: K) {
    let Some(reference) = water.reference() else { return };
    let ParticleCache { pos, vel_visc, mass, rho, stress, materials, grid, mat, has_stress, .. } = cache;
    let (pos, vel_visc, mass, rho, materials, grid, mat) =
        (&*pos, &*vel_visc, &*mass, &*rho, &*materials, &*grid, &*mat);
    *has_stress = true;
    let s2 = kernel.support() * kernel.support();
    stress.par_iter_mut().with_min_len(256).enumerate().for_each(|(i, out)| {
        let mi = materials[mat[i] as usize];
        let mu = match water.by_material.get(mat[i] as usize) {
            Some(Some(w)) => w.mu,
            _ if mi.boundary => reference.mu,
            _ => return,
        };
        if mu == 0.0 {
            *out = SymTensor::ZERO;
            return;
        }
        let xi = pos[i];
        let vi = vel_visc[i];
        let mut grad_v = glam::DMat3::ZERO; // Σ V_j v_ji ⊗ ∇W : column β holds ∂_β v
        let mut div = 0.0;
        grid.for_each_candidate(i, |j| {
            let d = grid.min_image(xi - pos[j]);
            let r2 = d.length_squared();
            if r2 >= s2 || j == i {
                return;
            }
            let mj = materials[mat[j] as usize];
            if !(mj.boundary || mj.group == mi.group || mi.boundary) {
                return;
            }
            let g = (d * kernel.grad_factor(r2.sqrt())).to3();
            let vji = (vel_visc[j] - vi).to3() * (mass[j] / rho[j]);
            // outer product vji ⊗ g: element (α, β) = vji^α g^β, stored column-major
            grad_v += glam::DMat3::from_cols(vji * g.x, vji * g.y, vji * g.z);
            div += vji.dot(g);
        });
        // ε = ∇v + ∇vᵀ − ⅔ (∇·v) δ, so τ = μ ε = 2μ sym(∇v) − ⅔ μ (∇·v) δ
        *out = (SymTensor::sym_of(&grad_v) * 2.0 - SymTensor::isotropic(2.0 / 3.0 * div)) * mu;
    });
}
