//! The water–soil interface plugin (issue 18): water and a soil without seepage interact pair
//! by pair, so neither phase passes through the other; the water's pressure acts on the soil
//! as a traction and the soil is a moving, deforming boundary for the water. Formulas:
//! `terrasph_core::interface` (Colagrossi & Landrini 2003 pressure form, central, free slip,
//! no adhesion; docs/physics.md, "Water meets an impermeable soil").
//!
//! - [`pass::interface_forces`] in `Forces/Extra`: every water particle with every interface
//!   soil particle within 2h, force equal and opposite pair by pair, the water's continuity
//!   counting the soil neighbour by volume.
//!
//! Scheduled only when a scene has water and a soil material without seepage parameters (a
//! porous soil keeps its Darcy coupling, `physics/seepage/`, and never gets this term): every
//! other scene is built and runs exactly as before.

pub mod pass;
pub mod setup;

use crate::ground::plugin::SphPlugin;
use crate::ground::sets::ExtraForcesSet;
use bevy_ecs::prelude::*;
use terrasph_core::Vector;

/// Which materials the interface couples, indexed by `MaterialId.0`.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct InterfaceMaterials {
    /// The material is water.
    pub water: Vec<bool>,
    /// The material is a soil without seepage (an impermeable soil).
    pub soil: Vec<bool>,
}

impl InterfaceMaterials {
    /// Whether material `m` is water.
    #[inline(always)]
    pub fn is_water(&self, m: u16) -> bool {
        self.water.get(m as usize).copied().unwrap_or(false)
    }
    /// Whether material `m` is an interface soil.
    #[inline(always)]
    pub fn is_soil(&self, m: u16) -> bool {
        self.soil.get(m as usize).copied().unwrap_or(false)
    }
}

/// Inserts its [`InterfaceMaterials`] (made by [`setup::InterfaceSetup`]) and adds
/// [`pass::interface_forces`] to `Forces/Extra`.
#[derive(Debug)]
pub struct InterfacePlugin {
    /// The coupled materials, inserted by `build`.
    pub materials: InterfaceMaterials,
}

impl<V: Vector> SphPlugin<V> for InterfacePlugin {
    fn name(&self) -> &'static str {
        "interface"
    }
    fn build(&self, world: &mut World, schedule: &mut Schedule) {
        world.insert_resource(self.materials.clone());
        world.get_resource_or_insert_with(pass::InterfacePressure::default);
        schedule.add_systems(
            (pass::interface_pressure::<V>, pass::interface_forces::<V>)
                .chain()
                .in_set(ExtraForcesSet::Interface),
        );
        // a water particle's pair term reads its soil neighbours' extrapolated pressure: over
        // ranks, the ghosts get their owners' between the two passes
        schedule.add_systems(
            pass::refresh_interface_rows::<V>
                .run_if(resource_exists::<crate::services::halo::Halo<V>>)
                .after(pass::interface_pressure::<V>)
                .before(pass::interface_forces::<V>)
                .in_set(ExtraForcesSet::Interface),
        );
        crate::ground::halo_depth::add_refreshed_level(world, "interface pressure");
    }
}
