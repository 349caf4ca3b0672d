//! The soil stress update (Bui et al. 2007, Eq. 47 with the rate form of docs/physics.md).

use super::{PlasticStrain, SoilMaterials, SoilRates};
use crate::ground::cache::ParticleCache;
use crate::ground::components::*;
use crate::ground::config::SimClock;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use terrasph_core::constitutive::compaction::compaction_pressure;
use terrasph_core::{SymTensor, Vector};

/// System (`Integrate/Update`): σⁿ⁺¹ = return(σⁿ + Δtⁿ σ̇ⁿ), σ̇ from the strain rate and spin
/// of `Stress/Rates` (Eqs. 27–29 in rate form), the return onto the yield surface with the
/// tension cut-off (Eq. 34 in plane-strain invariant form, or Drucker–Prager), then the
/// compaction limit of a soil that has one (p ≥ K(ρ/ρ_c − 1) beyond ρ_c = (1 + ε_c) ρ₀,
/// `terrasph_core::constitutive::compaction`). Reads [`SoilRates`], the clock, the cache's
/// index and densities; writes Stress (deviator), Pressure (p = −tr σ/3), [`PlasticStrain`]
/// and, in a scene with a compaction limit, [`CompactionStats`] (over every rank's own
/// particles in a decomposed run).
pub fn soil_update<V: Vector>(
    clock: Res<SimClock>,
    soil: Res<SoilMaterials>,
    rates: Res<SoilRates>,
    cache: Res<ParticleCache<V>>,
    stats: Option<ResMut<CompactionStats>>,
    comm: Option<Res<crate::ground::comm::Comm>>,
    mut query: Query<(Entity, &MaterialId, &mut Stress, &mut Pressure, &mut PlasticStrain)>,
) {
    let dt = clock.dt;
    // the compaction floor's record of this step: particles, and the largest ρ/ρ₀ (as the bits
    // of a positive f64, whose order is the order of the numbers) where it acted
    let (acted, densest) = (AtomicU64::new(0), AtomicU64::new(0));
    let one = |e: &Entity, m: &MaterialId, s: &mut Stress, p: &mut Pressure, ep: &mut PlasticStrain| {
        let Some(params) = soil.get(*m) else { return };
        let i = cache.index_of(*e);
        let sigma = s.0 - SymTensor::isotropic(p.0);
        let (new, dep) = params.model.update(sigma, &rates.strain_rate[i], &rates.spin[i], dt);
        p.0 = new.pressure();
        // the compaction limit, where the soil has one: no less than K(ρ/ρ_c − 1) beyond
        // ρ_c = (1 + ε_c) ρ₀
        if let Some(limit) = params.compaction_limit {
            let floor = compaction_pressure(cache.rho[i], params.rho0, params.model.elastic.bulk, limit);
            if floor > p.0 {
                p.0 = floor;
                // a ghost is counted by the rank that owns it
                if !cache.is_ghost(i) {
                    acted.fetch_add(1, Ordering::Relaxed);
                    densest.fetch_max((cache.rho[i] / params.rho0).to_bits(), Ordering::Relaxed);
                }
            }
        }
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
    if let Some(mut stats) = stats {
        let (mut acted, mut densest) = (acted.into_inner(), f64::from_bits(densest.into_inner()));
        if let Some(comm) = comm {
            // over several ranks: the step's record of all of them
            let all = comm.gather_f64(&[acted as f64, densest]);
            acted = all.iter().map(|r| r[0] as u64).sum();
            densest = all.iter().fold(0.0, |d, r| d.max(r[1]));
        }
        stats.record(acted, densest);
    }
}

/// Resource: the compaction floor's record over the run (`terrasph_core::constitutive::
/// compaction`), reported in `summary.json` (`compaction`) and in the log at the end; present
/// only in a scene whose soil has a `compaction_limit`. Checkpointed, so a resumed run counts
/// from the start of the run.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct CompactionStats {
    /// Steps in which the floor raised at least one soil particle's pressure.
    pub acted_steps: u64,
    /// Soil particle-steps whose pressure it raised.
    pub acted_particle_steps: u64,
    /// The largest ρ/ρ₀ at which it acted \[-\] (0 when it never did).
    pub densest: f64,
}

impl CompactionStats {
    /// Add one step's record: `particles` raised, the densest at `densest` ρ/ρ₀.
    pub fn record(&mut self, particles: u64, densest: f64) {
        if particles > 0 {
            self.acted_steps += 1;
            self.acted_particle_steps += particles;
            self.densest = self.densest.max(densest);
        }
    }
}
