//! The water plugin: weakly compressible viscous fluid (Bui et al. 2007, section 2.2).
//!
//! - [`state::water_state`] in `Stress/State`: Tait pressure and sound speed (Eqs. 24–25);
//! - [`viscous::newtonian_stress`] in `Stress/Rates`: the Newtonian shear stress by the SPH
//!   strain rate of Eq. 23, scheduled only when some water has μ > 0 with that model.
//!
//! Continuity and momentum are the core pair pass (the same Eqs. 19 and 22 for every phase).

pub mod setup;
pub mod state;
pub mod viscous;

use crate::ground::components::MaterialId;
use crate::ground::materials::MaterialRegistry;
use crate::ground::plugin::SphPlugin;
use crate::ground::sets::StressSet;
use bevy_ecs::prelude::*;
use terrasph_core::{Tait, Vector};

pub use crate::ground::scene_spec::ViscosityModel;

/// Parameters of one water material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaterParams {
    /// Equation of state.
    pub tait: Tait,
    /// Dynamic viscosity μ \[Pa·s\].
    pub mu: f64,
    /// Viscosity discretisation.
    pub model: ViscosityModel,
}

/// Water parameters by material (`None` for materials that are not water).
#[derive(Resource, Clone, Debug, Default)]
pub struct WaterMaterials {
    /// Indexed by `MaterialId.0`.
    pub by_material: Vec<Option<WaterParams>>,
}

impl WaterMaterials {
    /// Parameters of `id`, if it is water.
    pub fn get(&self, id: MaterialId) -> Option<&WaterParams> {
        self.by_material.get(id.0 as usize).and_then(|w| w.as_ref())
    }
    /// Whether the Eq. 23 pass is needed.
    pub fn needs_stress_pass(&self) -> bool {
        self.by_material.iter().flatten().any(|w| w.mu > 0.0 && w.model == ViscosityModel::Newtonian)
    }
    /// The first water material: walls take their equation of state from it.
    pub fn reference(&self) -> Option<WaterParams> {
        self.by_material.iter().flatten().next().copied()
    }
}

/// Adds the water systems and inserts its [`WaterMaterials`] (made by [`setup::WaterSetup`]
/// from the scene's water materials).
#[derive(Debug, Default)]
pub struct WaterPlugin {
    /// The water parameters by material, inserted by `build`.
    pub materials: WaterMaterials,
}

impl<V: Vector> SphPlugin<V> for WaterPlugin {
    fn name(&self) -> &'static str {
        "water"
    }
    fn build(&self, world: &mut World, schedule: &mut Schedule) {
        world.insert_resource(self.materials.clone());
        world.get_resource_or_insert_with(state::WaterPairTerms::default);
        // Stored energy m e(ρ) of the Tait EOS (terrasph-core/src/energy.rs).
        let taits: Vec<(MaterialId, Tait)> = world
            .resource::<WaterMaterials>()
            .by_material
            .iter()
            .enumerate()
            .filter_map(|(m, w)| w.map(|w| (MaterialId(m as u16), w.tait)))
            .collect();
        for (id, tait) in taits {
            use crate::services::watchdog::{CAVITATED_DENSITY_RANGE, DENSITY_RANGE, register_density_range};
            let range = if tait.cavitates() { CAVITATED_DENSITY_RANGE } else { DENSITY_RANGE };
            register_density_range(world, id, range);
            use crate::services::energy::{StoredEnergy, register_stored_model};
            register_stored_model(world, id, StoredEnergy::Tait(tait));
        }
        let _ = world.get_resource_or_insert_with(MaterialRegistry::default);
        schedule.add_systems(state::water_state::<V>.in_set(StressSet::State));
        if world.resource::<WaterMaterials>().needs_stress_pass() {
            schedule.add_systems(viscous::newtonian_stress::<V>.in_set(StressSet::Rates));
            // the pair pass reads the neighbours' viscous stress: over ranks, the ghosts get
            // their owners' right after the pass
            schedule.add_systems(
                viscous::refresh_viscous_rows::<V>
                    .run_if(resource_exists::<crate::services::halo::Halo<V>>)
                    .after(viscous::newtonian_stress::<V>)
                    .in_set(StressSet::Rates),
            );
            crate::ground::halo_depth::add_refreshed_level(world, "viscous stress");
            // Walls extrapolate last step's viscous stress: it must persist in `Stress`.
            world.resource_mut::<crate::ground::cache::ParticleCache<V>>().carry_stress = true;
        }
    }
}
