//! Water state from density: the Tait equation of state, and the water plugin's terms of the
//! fused pair pass ([`WaterPairTerms`]).

use super::{ViscosityModel, WaterMaterials};
use crate::ground::cache::{PairMaterial, ParticleCache};
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::Vector;

/// The water plugin's per-material constants of the fused pair pass
/// (`physics::pair_forces`), indexed by `MaterialId.0` like the cache's
/// [`ParticleCache::materials`]; rewritten by [`water_state`] every step. Without the water
/// plugin (no such resource) the pair pass has neither term.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct WaterPairTerms {
    /// Dynamic viscosity μ of the laminar term of Morris, Fox & Zhu (1997, Eq. 8) \[Pa·s\]; 0 =
    /// off. Wall materials take the viscosity of the fluid they mirror.
    pub morris_mu: Vec<f64>,
    /// Takes part in density diffusion (Molteni & Colagrossi 2009): the water materials.
    pub diffusive: Vec<bool>,
}

impl WaterPairTerms {
    /// Sets the terms of every material of `materials` (the cache's table) from `water`.
    pub fn update(&mut self, materials: &[PairMaterial], water: &WaterMaterials) {
        // Wall particles take the viscosity of the fluid they mirror, so that the wall shear
        // of the Morris term (μ_i + μ_j) is the fluid's own.
        let wall_mu = water.reference().filter(|w| w.model == ViscosityModel::Morris).map_or(0.0, |w| w.mu);
        self.morris_mu.clear();
        self.diffusive.clear();
        for (m, pm) in materials.iter().enumerate() {
            let (mu, diffusive) = match water.by_material.get(m) {
                Some(Some(w)) => (if w.model == ViscosityModel::Morris { w.mu } else { 0.0 }, true),
                _ if pm.boundary => (wall_mu, false),
                _ => (0.0, false),
            };
            self.morris_mu.push(mu);
            self.diffusive.push(diffusive);
        }
    }
}

/// System (`Stress/State`): p = B\[(ρ/ρ₀)^γ − 1\] (Bui et al. 2007, Eq. 24) \[Pa\] and
/// c = c₀ (ρ/ρ₀)^{(γ−1)/2} \[m/s\] for every water particle of the cache; also hands the
/// Morris viscosity and the diffusive flags to the pair pass ([`WaterPairTerms`]). Reads
/// cache density; writes cache pressure, sound speed and the [`WaterPairTerms`].
pub fn water_state<V: Vector>(
    mut cache: ResMut<ParticleCache<V>>,
    water: Res<WaterMaterials>,
    mut terms: ResMut<WaterPairTerms>,
) {
    water_state_pass(&mut cache, &water, &mut terms);
}

/// The work of [`water_state`] on plain data.
pub fn water_state_pass<V: Vector>(
    cache: &mut ParticleCache<V>,
    water: &WaterMaterials,
    terms: &mut WaterPairTerms,
) {
    terms.update(&cache.materials, water);
    let by_mat = &water.by_material;
    let mat = &cache.mat;
    let rho = &cache.rho;
    cache.p.par_iter_mut().zip(cache.c.par_iter_mut()).enumerate().with_min_len(1024).for_each(
        |(i, (p, c))| {
            if let Some(Some(w)) = by_mat.get(mat[i] as usize) {
                *p = w.tait.pressure(rho[i]);
                *c = w.tait.sound_speed(rho[i]);
            }
        },
    );
}
