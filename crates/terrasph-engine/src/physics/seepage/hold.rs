//! Particles held in place: a fixed soil skeleton (permeameter), a support layer.

use crate::ground::components::*;
use bevy_ecs::prelude::*;
use terrasph_core::Vector;

/// Marker: the particle keeps its initial position and zero velocity (its density, stress
/// and pressure still evolve, so it carries load and seepage like the rest of its body).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Held;

/// System (`Integrate/Update`, after the integrator's update, leap-frog or symplectic): reset
/// held particles to their initial position with zero velocity. Reads InitialPosition; writes
/// Position, Velocity, HalfVelocity.
pub fn hold_in_place<V: Vector>(
    mut query: Query<
        (&InitialPosition<V>, &mut Position<V>, &mut Velocity<V>, &mut HalfVelocity<V>),
        With<Held>,
    >,
) {
    for (x0, mut x, mut v, mut vh) in query.iter_mut() {
        x.0 = x0.0;
        v.0 = V::ZERO;
        vh.0 = V::ZERO;
    }
}
