//! The soil stress update (Bui et al. 2007, Eq. 47 with the rate form of docs/physics.md).

use super::{PlasticStrain, SoilMaterials, SoilRates};
use crate::ground::cache::ParticleCache;
use crate::ground::components::*;
use crate::ground::config::SimClock;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::{SymTensor, Vector};

/// System (`Integrate/Update`): σⁿ⁺¹ = return(σⁿ + Δtⁿ σ̇ⁿ), σ̇ from the strain rate and spin
/// of `Stress/Rates` (Eqs. 27–29 in rate form), the return onto the yield surface with the
/// tension cut-off (Eq. 34 in plane-strain invariant form, or Drucker–Prager). Reads
/// [`SoilRates`], the clock, the cache's index; writes Stress (deviator), Pressure
/// (p = −tr σ/3) and [`PlasticStrain`].
pub fn soil_update<V: Vector>(
    clock: Res<SimClock>,
    soil: Res<SoilMaterials>,
    rates: Res<SoilRates>,
    cache: Res<ParticleCache<V>>,
    mut query: Query<(Entity, &MaterialId, &mut Stress, &mut Pressure, &mut PlasticStrain)>,
) {
    let dt = clock.dt;
    let one = |e: &Entity, m: &MaterialId, s: &mut Stress, p: &mut Pressure, ep: &mut PlasticStrain| {
        let Some(params) = soil.get(*m) else { return };
        let i = cache.index_of(*e);
        let sigma = s.0 - SymTensor::isotropic(p.0);
        let (new, dep) = params.model.update(sigma, &rates.strain_rate[i], &rates.spin[i], dt);
        p.0 = new.pressure();
        s.0 = new.deviator();
        ep.0 += dep;
    };
    match query.contiguous_iter_mut() {
        Ok(tables) => {
            for (e, m, mut s, mut p, mut ep) in tables {
                e.par_iter()
                    .zip(m.par_iter())
                    .zip(s.par_iter_mut())
                    .zip(p.par_iter_mut())
                    .zip(ep.par_iter_mut())
                    .with_min_len(1024)
                    .for_each(|((((e, m), s), p), ep)| one(e, m, s, p, ep));
            }
        }
        Err(_) => {
            for (e, m, mut s, mut p, mut ep) in query.iter_mut() {
                one(&e, m, &mut s, &mut p, &mut ep);
            }
        }
    }
}
