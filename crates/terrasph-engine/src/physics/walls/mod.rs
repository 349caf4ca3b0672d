//! The wall plugin: solid boundaries, chosen per wall.
//!
//! - [`particles`]: layers of fixed wall particles that take part in the density, pressure
//!   and viscous sums, their pressure and velocity extrapolated from the fluid next to them
//!   (Adami, Hu & Adams 2012). Gives wall pressure and no-slip flow.
//! - [`repulsive`]: the paper's line of repulsive ghost particles (Bui et al. 2007, Eq. 43).
//!   Free slip.
//! - [`motion`]: walls of either model moved by a prescribed motion (a gate, a piston, a
//!   paddle: translated or turned about an axis); [`torque`]: the moment of the particles'
//!   forces on a wall, for a turning wall's work.
//! - [`box_shell`]: the particles of a 3D box wall, by voxels.
//! - [`mesh_fill`]: the particles of a 3D wall from a closed triangle mesh, by signed distance.
//! - [`checks`]: the watchdog's check that no particle went through a wall.

pub mod box_shell;
pub mod checks;
pub mod geometry;
pub mod mesh_fill;
pub mod motion;
pub mod particles;
pub mod polygon_fill;
pub mod repulsive;
pub mod setup;
pub mod torque;

use crate::ground::plugin::SphPlugin;
use crate::ground::sets::{ExtraForcesSet, IntegrateSet, SphSet, StressSet};
use bevy_ecs::prelude::*;
use terrasph_core::Vector;

pub use motion::{MovingWall, WallMotions};
pub use particles::{WallNormals, WallParticleModel};
pub use repulsive::{RepulsiveSegment, RepulsiveWalls};

/// Inserts the wall resources it holds (made by [`setup::WallSetup`] from the scene's walls)
/// and adds the wall systems the scene needs: extrapolation when it has wall particles
/// ([`WallParticleModel`]), repulsion when it has repulsive segments, and the motion systems
/// when a wall moves ([`WallMotions`]).
#[derive(Debug)]
pub struct WallPlugin<V: Vector> {
    /// The particle walls' model (None: no particle walls).
    pub particles: Option<WallParticleModel<V>>,
    /// The repulsive segments (empty: none).
    pub repulsive: RepulsiveWalls<V>,
    /// The walls' motions (None: every wall fixed).
    pub motions: Option<WallMotions<V>>,
}

impl<V: Vector> SphPlugin<V> for WallPlugin<V> {
    fn name(&self) -> &'static str {
        "walls"
    }
    fn build(&self, world: &mut World, schedule: &mut Schedule) {
        if let Some(model) = &self.particles {
            world.insert_resource(model.clone());
        }
        world.insert_resource(self.repulsive.clone());
        if let Some(motions) = &self.motions {
            world.insert_resource(motions.clone());
        }
        if world.contains_resource::<WallParticleModel<V>>() {
            world.insert_resource(WallNormals::<V>::default());
            world.insert_resource(crate::ground::boundary_rows::BoundaryFluidRows::default());
            schedule.add_systems(particles::extrapolate_wall_state::<V>.in_set(StressSet::Boundary));
            // the fluid's passes read the wall particles' extrapolated pressure and velocity:
            // over ranks, the ghosts get their owners' right after the pass
            schedule.add_systems(
                particles::refresh_extrapolated_rows::<V>
                    .run_if(resource_exists::<crate::services::halo::Halo<V>>)
                    .after(particles::extrapolate_wall_state::<V>)
                    .in_set(StressSet::Boundary),
            );
            crate::ground::halo_depth::add_refreshed_level(world, "wall extrapolation");
        }
        if world.get_resource::<RepulsiveWalls<V>>().is_some_and(|w| !w.segments.is_empty()) {
            schedule.add_systems(repulsive::repulsive_walls::<V>.in_set(ExtraForcesSet::Walls));
        }
        use crate::physics::integrator::last_stage;
        schedule.add_systems(
            checks::wall_checks::<V>
                .run_if(last_stage)
                .in_set(IntegrateSet::Clock)
                .after(crate::services::watchdog::watchdog_checks::<V>)
                .before(crate::services::watchdog::energy_watchdog),
        );
        if world.contains_resource::<WallMotions<V>>() {
            // a moving wall particle's motion and rest position go with it between ranks
            use crate::services::checkpoint_fields::CheckpointField;
            let fields = [
                CheckpointField {
                    name: "walls.motion",
                    read: motion::read_motion::<V>,
                    write: motion::write_motion::<V>,
                },
                CheckpointField {
                    name: "walls.rest.x",
                    read: motion::read_rest::<V, 0>,
                    write: motion::write_rest::<V, 0>,
                },
                CheckpointField {
                    name: "walls.rest.y",
                    read: motion::read_rest::<V, 1>,
                    write: motion::write_rest::<V, 1>,
                },
                CheckpointField {
                    name: "walls.rest.z",
                    read: motion::read_rest::<V, 2>,
                    write: motion::write_rest::<V, 2>,
                },
            ];
            for f in fields.into_iter().take(1 + V::DIM) {
                crate::services::halo_record::add_halo_field(world, f);
            }
            schedule.add_systems(
                motion::move_walls::<V>
                    .in_set(SphSet::Neighbours)
                    .before(crate::ground::cache::build_cache::<V>),
            );
            schedule.add_systems(
                (motion::move_walls_to_clock::<V>, motion::moving_wall_work::<V>)
                    .run_if(last_stage)
                    .in_set(IntegrateSet::Clock)
                    .after(crate::physics::integrate::advance_clock)
                    .before(crate::physics::integrate::watchdog::<V>),
            );
        }
    }
}
