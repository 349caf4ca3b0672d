//! The soil plugin: elastic–perfectly plastic soil (Bui et al. 2007, section 2.3, with the
//! fixes of docs/physics.md).
//!
//! - [`state::soil_state`] in `Stress/State`: sound speed (P-wave speed) and the artificial
//!   stress of Monaghan (2000) / Gray, Monaghan & Swift (2001);
//! - [`rates::soil_rates`] in `Stress/Rates`: strain rate and spin (Eqs. 32–33);
//! - [`switch::soil_switch`] in `Stress/Rates`, after them, when a material has a limiter of
//!   its artificial viscosity: the shear limiter per particle (docs/physics.md);
//! - [`update::soil_update`] in `Integrate/Update`: the whole stress in rate form (Eq. 27
//!   differentiated and the Jaumann rate of Eqs. 28–29), then the return to the yield surface
//!   (Eq. 34 in plane-strain invariant form, or Drucker–Prager) with the tension cut-off.
//!
//! Continuity and momentum are the core pair pass with σ = −p δ + s (Eq. 26). The stress is
//! stored as `Pressure` (p = −tr σ/3, s_zz included) and `Stress` (the deviator).

pub mod rates;
pub mod setup;
pub mod state;
pub mod switch;
pub mod update;

use crate::ground::components::MaterialId;
use crate::ground::plugin::SphPlugin;
use crate::ground::sets::{IntegrateSet, StressSet};
use bevy_ecs::prelude::*;
use terrasph_core::Vector;
use terrasph_core::constitutive::SoilModel;

/// Accumulated equivalent plastic strain ε̄_p \[-\] (von Mises measure of the deviatoric
/// stress removed by the returns, over 2G).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct PlasticStrain(pub f64);

/// Parameters of one soil material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoilParams {
    /// Elastic moduli and yield criterion.
    pub model: SoilModel,
    /// Reference density ρ₀ \[kg/m³\].
    pub rho0: f64,
    /// P-wave speed c_s = √((K + 4G/3)/ρ₀) \[m/s\] (docs/physics.md, Soil).
    pub sound_speed: f64,
    /// Artificial stress ε (0 = off).
    pub artificial_stress: f64,
    /// Compaction limit ε_c \[-\] (`None` = off; `update::soil_update`).
    pub compaction_limit: Option<f64>,
    /// Limiter of the artificial viscosity ([`switch::soil_switch`]).
    pub viscosity_switch: terrasph_core::ViscositySwitch,
}

/// Soil parameters by material (`None` for materials that are not soil).
#[derive(Resource, Clone, Debug, Default)]
pub struct SoilMaterials {
    /// Indexed by `MaterialId.0`.
    pub by_material: Vec<Option<SoilParams>>,
}

impl SoilMaterials {
    /// Parameters of `id`, if it is soil.
    pub fn get(&self, id: MaterialId) -> Option<&SoilParams> {
        self.by_material.get(id.0 as usize).and_then(|s| s.as_ref())
    }
}

/// Strain rate and spin of each particle of the cache (sorted order), from `Stress/Rates`.
#[derive(Resource, Clone, Debug, Default)]
pub struct SoilRates {
    /// ε̇ \[1/s\] (plane strain: zero z components).
    pub strain_rate: Vec<terrasph_core::SymTensor>,
    /// ω \[1/s\], convention of `terrasph_core::constitutive::jaumann`.
    pub spin: Vec<glam::DMat3>,
}

/// Adds the soil systems and inserts its [`SoilMaterials`] (made by [`setup::SoilSetup`]
/// from the scene's soil materials).
#[derive(Debug, Default)]
pub struct SoilPlugin {
    /// The soil parameters by material, inserted by `build`.
    pub materials: SoilMaterials,
}

impl<V: Vector> SphPlugin<V> for SoilPlugin {
    fn name(&self) -> &'static str {
        "soil"
    }
    fn build(&self, world: &mut World, schedule: &mut Schedule) {
        world.insert_resource(self.materials.clone());
        world.get_resource_or_insert_with(SoilRates::default);
        world.get_resource_or_insert_with(state::ArtificialStress::default);
        if self.materials.by_material.iter().flatten().any(|s| s.compaction_limit.is_some()) {
            world.get_resource_or_insert_with(update::CompactionStats::default);
        }
        // Stored elastic energy (m/ρ) (p²/2K + s:s/4G) (terrasph-core/src/energy.rs).
        let moduli: Vec<(MaterialId, f64, f64)> = world
            .resource::<SoilMaterials>()
            .by_material
            .iter()
            .enumerate()
            .filter_map(|(m, s)| {
                s.map(|s| (MaterialId(m as u16), s.model.elastic.bulk, s.model.elastic.shear))
            })
            .collect();
        for (id, k, g) in moduli {
            use crate::services::watchdog::{SOIL_DENSITY_RANGE, register_density_range};
            register_density_range(world, id, SOIL_DENSITY_RANGE);
            use crate::services::energy::{StoredEnergy, register_stored_model};
            register_stored_model(world, id, StoredEnergy::Elastic { bulk: k, shear: g });
        }
        // The soil's stress lives in the `Stress` component: gather it and write it back.
        world.resource_mut::<crate::ground::cache::ParticleCache<V>>().carry_stress = true;
        schedule.add_systems(state::soil_state::<V>.in_set(StressSet::State));
        schedule.add_systems(rates::soil_rates::<V>.in_set(StressSet::Rates));
        if switch::any_switch(world.resource::<SoilMaterials>()) {
            world.get_resource_or_insert_with(switch::ViscositySwitchFactors::default);
            schedule
                .add_systems(switch::soil_switch::<V>.after(rates::soil_rates::<V>).in_set(StressSet::Rates));
            // the pair pass reads the neighbours' limiter, from their velocity gradients: over
            // ranks, the ghosts get their owners' right after the pass
            schedule.add_systems(
                switch::refresh_switch_rows::<V>
                    .run_if(resource_exists::<crate::services::halo::Halo<V>>)
                    .after(switch::soil_switch::<V>)
                    .in_set(StressSet::Rates),
            );
            crate::ground::halo_depth::add_refreshed_level(world, "soil velocity gradient");
        }
        add_soil_frame_fields::<V>(world);
        // the plastic strain goes with a particle to the ranks that hold it (services::halo)
        crate::services::halo_record::add_halo_field(
            world,
            crate::services::checkpoint_fields::CheckpointField {
                name: "soil.plastic_strain",
                read: |w, e| w.get::<PlasticStrain>(e).map(|p| p.0),
                write: |w, e, v| {
                    w.entity_mut(e).insert(PlasticStrain(v));
                },
            },
        );
        schedule.add_systems(
            update::soil_update::<V>
                .run_if(crate::physics::integrator::last_stage)
                .in_set(IntegrateSet::Update),
        );
    }
}

/// The soil's fields in every frame (after velocity, density and pressure, before the fields
/// of plugins built later): the whole stress σ = s − p δ \[Pa\] (Eq. 26), the equivalent
/// plastic strain ε̄_p \[-\] (0 for particles that are not soil) and the displacement from
/// the initial position \[m\].
fn add_soil_frame_fields<V: Vector>(world: &mut World) {
    use crate::ground::components::{InitialPosition, Position, Pressure, Stress};
    use crate::services::output_hooks::add_frame_field;
    use terrasph_io::FieldData;
    add_frame_field(world, "stress", "Pa", |world, entities| {
        FieldData::SymTensor(
            entities
                .iter()
                .map(|&e| {
                    let (s, p) = (world.get::<Stress>(e), world.get::<Pressure>(e));
                    let s = s.map_or(terrasph_core::SymTensor::ZERO, |s| s.0)
                        - terrasph_core::SymTensor::isotropic(p.map_or(0.0, |p| p.0));
                    s.to_array()
                })
                .collect(),
        )
    });
    add_frame_field(world, "plastic_strain", "-", |world, entities| {
        FieldData::Scalar(
            entities.iter().map(|&e| world.get::<PlasticStrain>(e).map_or(0.0, |p| p.0)).collect(),
        )
    });
    add_frame_field(world, "displacement", "m", |world, entities| {
        FieldData::Vector(
            entities
                .iter()
                .map(|&e| {
                    let x = world.get::<Position<V>>(e).map_or(V::ZERO, |x| x.0);
                    let x0 = world.get::<InitialPosition<V>>(e).map_or(V::ZERO, |x| x.0);
                    (x - x0).to3().to_array()
                })
                .collect(),
        )
    });
}
