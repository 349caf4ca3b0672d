//! Newtonian shear stress by the SPH strain rate (Bui et al. 2007, Eqs. 15, 16, 23).

use super::WaterMaterials;
use crate::ground::boundary_rows::BoundaryFluidRows;
use crate::ground::cache::ParticleCache;
use crate::ground::config::SimConfig;
use crate::ground::gradients::velocity_gradient;
use crate::ground::kernel::with_kernel;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::{Kernel, SymTensor, Vector};

/// System (`Stress/Rates`): τ_i = μ ε_i with
/// ε_i^{αβ} = Σ_j (m_j/ρ_j)\[v_ji^β ∂_α W_ij + v_ji^α ∂_β W_ij − ⅔ (v_ji·∇_i W_ij) δ^{αβ}\]
/// (Eq. 23; Eqs. 15–16) \[Pa\], for water particles and for the wall particles next to them
/// (with the water's μ and their no-slip velocity, so the wall shear enters Eq. 22). A wall
/// particle that no water particle can see (no fluid in its neighbour row,
/// [`BoundaryFluidRows::sees_fluid`]) gets τ = 0 without a sum: no pair reads it.
/// Reads cache positions, `vel_visc`, masses, densities and the wall rows; writes cache
/// `stress`.
pub fn newtonian_stress<V: Vector>(
    mut cache: ResMut<ParticleCache<V>>,
    water: Res<WaterMaterials>,
    config: Res<SimConfig<V>>,
    rows: Option<Res<BoundaryFluidRows>>,
) {
    with_kernel!(config.kernel, config.h, V::DIM, |k| pass(&mut cache, &water, rows.as_deref(), k))
}

/// System (`Stress/Rates`, after [`newtonian_stress`]; a decomposed run only): the ghost water
/// and wall particles get their owners' viscous stress (`services::halo::refresh_rows`), so
/// the pair pass reads at a ghost what one process computes, and the halo needs no support for
/// this pass. Reads [`WaterMaterials`]; reads and writes the cache `stress` of those rows.
pub fn refresh_viscous_rows<V: Vector>(world: &mut World) {
    let water: Vec<bool> =
        world.resource::<WaterMaterials>().by_material.iter().map(Option::is_some).collect();
    let values = crate::services::halo::RowValues::<V> {
        per_row: 6,
        read: |c, i, out| out.extend(c.stress[i].to_array()),
        write: |c, i, v| c.stress[i] = SymTensor::from_array(v),
    };
    let rows = |c: &ParticleCache<V>, i: usize| {
        let m = c.mat[i] as usize;
        c.materials[m].boundary || water.get(m).copied().unwrap_or(false)
    };
    crate::services::halo::refresh_rows(world, values, &rows);
}

fn pass<V: Vector, K: Kernel>(
    cache: &mut ParticleCache<V>,
    water: &WaterMaterials,
    rows: Option<&BoundaryFluidRows>,
    kernel: K,
) {
    let Some(reference) = water.reference() else { return };
    cache.has_stress = true;
    cache.fill_volumes();
    // the rows only when derived from this step's list (the walls' extrapolation refreshes them)
    let rows = rows.filter(|r| r.is_current(cache));
    let stress: Vec<Option<SymTensor>> = {
        let c = &*cache;
        (0..c.len())
            .into_par_iter()
            .with_min_len(256)
            .map(|i| {
                let mu = match water.by_material.get(c.mat[i] as usize) {
                    Some(Some(w)) => w.mu,
                    _ if c.materials[c.mat[i] as usize].boundary => {
                        if rows.is_some_and(|r| !r.sees_fluid(i)) {
                            return Some(SymTensor::ZERO);
                        }
                        reference.mu
                    }
                    _ => return None,
                };
                if mu == 0.0 {
                    return Some(SymTensor::ZERO);
                }
                let grad_v = velocity_gradient(c, i, &kernel);
                let div = grad_v.x_axis.x + grad_v.y_axis.y + grad_v.z_axis.z;
                // ε = ∇v + ∇vᵀ − ⅔ (∇·v) δ, so τ = μ ε = 2μ sym(∇v) − ⅔ μ (∇·v) δ
                Some((SymTensor::sym_of(&grad_v) * 2.0 - SymTensor::isotropic(2.0 / 3.0 * div)) * mu)
            })
            .collect()
    };
    for (out, s) in cache.stress.iter_mut().zip(stress) {
        if let Some(s) = s {
            *out = s;
        }
    }
}
