//! Plugins: how physics is added to a simulation.
//!
//! A plugin inserts its resources and adds its systems into the stage sets of
//! [`crate::sets`]; it never reorders the sets. The core plugin
//! ([`crate::physics::core_plugin::CorePlugin`]) configures the sets and the stages every scene
//! needs. See ARCHITECTURE.md for where a new physics plugin goes.

use bevy_ecs::prelude::*;
use terrasph_core::Vector;

/// A unit of physics added to a simulation.
pub trait SphPlugin<V: Vector>: Send + Sync {
    /// Short name, listed in `summary.json`.
    fn name(&self) -> &'static str;
    /// Insert resources and add systems into the stage sets.
    fn build(&self, world: &mut World, schedule: &mut Schedule);
    /// Whether this plugin's physics runs over several ranks (`Simulation::decompose`): every
    /// per-particle value it keeps across steps travels with ghosts and migrants
    /// (`services::halo_record::add_halo_field`, also for each checkpoint field it registers),
    /// its passes read particles only through the cache's neighbour list, within one support,
    /// and each of its passes whose per-particle result a later pass reads at a neighbour is
    /// recorded (`ground::halo_depth::add_level`, or `add_refreshed_level` with a refresh of the ghosts after the pass), so the halo is deep enough. Default `false`: a decomposed run refuses the scene, naming the plugin.
    fn supports_ranks(&self) -> bool {
        false
    }
}

/// Resource: the names of the scene's plugins that say they run over several ranks
/// ([`SphPlugin::supports_ranks`]), recorded when the simulation is built.
#[derive(Resource, Clone, Debug, Default)]
pub struct RankPlugins(pub Vec<&'static str>);

/// Names of the systems in a built schedule, in execution order (for tests and the log).
pub fn system_names(schedule: &Schedule) -> Vec<String> {
    match schedule.systems() {
        Ok(it) => it.map(|(_, s)| s.name().to_string()).collect(),
        Err(_) => Vec::new(),
    }
}
