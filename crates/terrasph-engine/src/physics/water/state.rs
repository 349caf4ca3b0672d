//! Water state from density: the Tait equation of state.

use super::{ViscosityModel, WaterMaterials};
use crate::ground::cache::ParticleCache;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::Vector;

/// System (`Stress/State`): p = B\[(ρ/ρ₀)^γ − 1\] (Bui et al. 2007, Eq. 24) \[Pa\] and
/// c = c₀ (ρ/ρ₀)^{(γ−1)/2} \[m/s\] for every water particle of the cache; also hands the
/// Morris viscosity to the pair pass. Reads cache density; writes cache pressure, sound speed.
pub fn water_state<V: Vector>(mut cache: ResMut<ParticleCache<V>>, water: Res<WaterMaterials>) {
    water_state_pass(&mut cache, &water);
}

/// The work of [`water_state`] on plain data.
pub fn water_state_pass<V: Vector>(cache: &mut ParticleCache<V>, water: &WaterMaterials) {
    // Wall particles take the viscosity of the fluid they mirror, so that the wall shear of
    // the Morris term (μ_i + μ_j) is the fluid's own.
    let wall_mu = water.reference().filter(|w| w.model == ViscosityModel::Morris).map_or(0.0, |w| w.mu);
    for (m, pm) in cache.materials.iter_mut().enumerate() {
        if let Some(Some(w)) = water.by_material.get(m) {
            pm.morris_mu = if w.model == ViscosityModel::Morris { w.mu } else { 0.0 };
            pm.diffusive = true;
        } else if pm.boundary {
            pm.morris_mu = wall_mu;
        }
    }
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
