//! The limiter of the soil's artificial viscosity ([`ViscositySwitchFactors`], the soil
//! plugin's second column of the fused pair pass): a Balsara-type shear limiter per particle, from the
//! strain rate and spin of `Stress/Rates` (docs/physics.md, Artificial viscosity).

use super::{SoilMaterials, SoilRates};
use crate::ground::cache::ParticleCache;
use crate::ground::config::SimConfig;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::artificial_viscosity::balsara;
use terrasph_core::constitutive::jaumann::vorticity_magnitude;
use terrasph_core::{Vector, ViscositySwitch};

/// The factor f_i ∈ \[0, 1\] by which the pair pass scales Π_ij of Eq. 38, in the cache's
/// sorted order: Π_ij is multiplied by (f_i + f_j)/2 between two particles, and against a
/// wall particle by the wall factor max(f_i, (v_ij·n)²/|v_ij|²) while the particle approaches
/// the wall, f_i otherwise or where the wall's normal n is unknown
/// (`pair_forces::wall_factor`). Written by [`soil_switch`] every step; 1 for particles that
/// are not soil or whose material has no switch (so the wall factor is 1 for them too). Empty (the pair pass leaves Π alone) while no material
/// has a switch.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct ViscositySwitchFactors {
    /// f_i \[-\] per particle of the cache.
    pub f: Vec<f64>,
}

/// System (`Stress/Rates`, after [`soil_switch`]; a decomposed run only): the ghosts get their
/// owners' limiter f (`services::halo::refresh_values`), so the pair pass reads at a ghost what
/// one process computes, and the halo needs no support for the limiter's velocity gradients.
/// Reads and writes [`ViscositySwitchFactors`] (every row: f = 1 wherever no switch acts, on
/// the owner as on the ghost).
pub fn refresh_switch_rows<V: Vector>(world: &mut World) {
    crate::services::halo::refresh_resource_column::<V, ViscositySwitchFactors>(
        world,
        &|_, _| true,
        |r| &r.f,
        |r| &mut r.f,
    );
}

/// System (`Stress/Rates`, after `soil_rates`): for each soil particle whose material has
/// [`ViscositySwitch::Balsara`], the shear limiter
/// f_i = (|∇·v| + ε_B c_i/h) / (|∇·v| + |∇×v| + ε_B c_i/h) (`artificial_viscosity::balsara`),
/// with ∇·v = tr ε̇ and |∇×v| from the spin ω of Eq. 33 (`jaumann::vorticity_magnitude`)
/// \[1/s\]; 1 elsewhere. Reads [`SoilRates`], the cache's materials and sound speeds, h;
/// writes [`ViscositySwitchFactors`].
pub fn soil_switch<V: Vector>(
    cache: Res<ParticleCache<V>>,
    soil: Res<SoilMaterials>,
    rates: Res<SoilRates>,
    config: Res<SimConfig<V>>,
    mut factors: ResMut<ViscositySwitchFactors>,
) {
    let h = config.h;
    let by_mat = &soil.by_material;
    let n = cache.len();
    factors.f.resize(n, 1.0);
    let (mat, c) = (&cache.mat, &cache.c);
    let (e, w) = (&rates.strain_rate, &rates.spin);
    factors.f.par_iter_mut().enumerate().with_min_len(1024).for_each(|(i, f)| {
        *f = match by_mat.get(mat[i] as usize) {
            Some(Some(sp)) if sp.viscosity_switch == ViscositySwitch::Balsara => {
                balsara(e[i].trace(), vorticity_magnitude(&w[i]), c[i], h)
            }
            _ => 1.0,
        };
    });
}

/// Whether any material of `soil` has a switch (the system and its resource are added only
/// then).
pub fn any_switch(soil: &SoilMaterials) -> bool {
    soil.by_material.iter().flatten().any(|s| s.viscosity_switch != ViscositySwitch::Off)
}
