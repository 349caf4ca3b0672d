//! How deep a decomposed run's halo must be (`services::halo`): as many list supports as the
//! scene chains neighbour passes in one evaluation.
//!
//! A ghost's state is its owner's, exchanged before every evaluation, but what a pass computes
//! from its neighbours is exact at a ghost only if all of them are present. An owned particle's
//! last pass (the pair pass, the coupling, the interface) reads its neighbours' values, one
//! support out; if such a value was itself computed by an earlier neighbour pass (a wall
//! particle's extrapolated pressure, a water particle's viscous stress, a summed density, a
//! soil particle's limiter, a soil particle's pore-pressure fit), the ghost that computed it
//! needed its own neighbours, one support further; and so on down the chain. So the halo is
//! 1 + (the passes whose per-particle result a later pass reads at a neighbour) supports deep:
//! every plugin that schedules such a pass says so with [`add_level`] in its `build`.
//!
//! Unless the pass's results are exchanged after it: a plugin that also schedules a refresh
//! of the ghosts' rows right after the pass (`services::halo::refresh_rows`: each owner sends
//! what the pass wrote at its particles that are ghosts elsewhere) records the pass with
//! [`add_refreshed_level`] instead, and the halo needs no support for it: a later pass reads at
//! a ghost its owner's value, computed from the whole neighbourhood.

use bevy_ecs::prelude::*;

/// The neighbour passes of the scene whose per-particle results a later pass of the same
/// evaluation reads at a neighbour, by name, as the plugins added them: those whose results
/// the ghosts get from their owners after the pass, and the others.
#[derive(Resource, Clone, Debug, Default, PartialEq, Eq)]
pub struct HaloLevels {
    /// Passes the ghosts compute themselves: each needs one more support of halo.
    pub computed: Vec<&'static str>,
    /// Passes whose results are refreshed at the ghosts after the pass: no support each.
    pub refreshed: Vec<&'static str>,
}

impl HaloLevels {
    /// The halo's depth in list supports: the last pass plus one per chained pass that the
    /// ghosts compute themselves.
    pub fn depth(&self) -> usize {
        1 + self.computed.len()
    }
}

/// Records that the plugin building now schedules `pass`, a neighbour pass whose
/// per-particle result a later pass reads at a neighbour (a decomposed run's halo gets one
/// support deeper). A plugin that runs over ranks (`SphPlugin::supports_ranks`) calls it for
/// each such pass it schedules.
pub fn add_level(world: &mut World, pass: &'static str) {
    world.get_resource_or_insert_with(HaloLevels::default).computed.push(pass);
}

/// Records that the plugin building now schedules `pass`, a neighbour pass whose
/// per-particle result a later pass reads at a neighbour, together with a refresh of the
/// ghosts' rows right after it (`services::halo::refresh_rows`): the halo needs no support for
/// it.
pub fn add_refreshed_level(world: &mut World, pass: &'static str) {
    world.get_resource_or_insert_with(HaloLevels::default).refreshed.push(pass);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_depth_is_the_last_pass_and_one_per_chained_pass() {
        let mut world = World::new();
        assert_eq!(world.get_resource::<HaloLevels>().map_or(1, HaloLevels::depth), 1);
        add_level(&mut world, "walls");
        add_level(&mut world, "viscous stress");
        assert_eq!(world.resource::<HaloLevels>().depth(), 3);
        assert_eq!(world.resource::<HaloLevels>().computed, vec!["walls", "viscous stress"]);
        // a pass whose results are exchanged after it needs no support
        add_refreshed_level(&mut world, "refreshed");
        assert_eq!(world.resource::<HaloLevels>().depth(), 3);
        assert_eq!(world.resource::<HaloLevels>().refreshed, vec!["refreshed"]);
    }
}
