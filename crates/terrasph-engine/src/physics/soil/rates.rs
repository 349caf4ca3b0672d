//! Soil strain rate and spin (Bui et al. 2007, Eqs. 32–33).

use super::{SoilMaterials, SoilRates};
use crate::ground::cache::ParticleCache;
use crate::ground::config::SimConfig;
use crate::ground::gradients::velocity_gradient;
use crate::ground::kernel::with_kernel;
use bevy_ecs::prelude::*;
use glam::DMat3;
use rayon::prelude::*;
use terrasph_core::constitutive::jaumann::velocity_gradient_parts;
use terrasph_core::{Kernel, SymTensor, Vector};

/// System (`Stress/Rates`): for every soil particle, from the velocity gradient
/// ∇v = Σ_j (m_j/ρ_j) v_ji ⊗ ∇_i W_ij, the strain rate ε̇ = sym ∇v (Eq. 32) and the spin
/// ω = skew ∇v (Eq. 33) \[1/s\]; wall particles contribute their no-slip mirror velocity.
/// Reads the cache; writes [`SoilRates`] (and the cache's volume scratch).
pub fn soil_rates<V: Vector>(
    mut cache: ResMut<ParticleCache<V>>,
    soil: Res<SoilMaterials>,
    config: Res<SimConfig<V>>,
    mut rates: ResMut<SoilRates>,
) {
    cache.fill_volumes();
    with_kernel!(config.kernel, config.h, V::DIM, |k| pass(&cache, &soil, &mut rates, k))
}

fn pass<V: Vector, K: Kernel>(
    cache: &ParticleCache<V>,
    soil: &SoilMaterials,
    rates: &mut SoilRates,
    kernel: K,
) {
    let n = cache.len();
    rates.strain_rate.resize(n, SymTensor::ZERO);
    rates.spin.resize(n, DMat3::ZERO);
    let SoilRates { strain_rate, spin } = rates;
    strain_rate.par_iter_mut().zip(spin.par_iter_mut()).enumerate().with_min_len(256).for_each(
        |(i, (e, w))| {
            if soil.by_material.get(cache.mat[i] as usize).is_some_and(|s| s.is_some()) {
                (*e, *w) = velocity_gradient_parts(&velocity_gradient(cache, i, &kernel));
            }
        },
    );
}
