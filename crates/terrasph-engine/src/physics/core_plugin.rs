//! The core plugin: the stages every scene needs (neighbour cache, the core pair pass,
//! write-back, time step, the chosen integrator, watchdog, energy budget, output).

use crate::ground::cache;
use crate::ground::config::{DensityMode, Integrator, RunStatus, SimClock, SimConfig, StepStage};
use crate::ground::plugin::SphPlugin;
use crate::ground::sets::{ForcesSet, IntegrateSet, SphSet, configure_sets};
use crate::physics::integrate;
use crate::physics::integrator::{first_stage, last_stage};
use crate::physics::pair_forces;
use crate::services::output;
use bevy_ecs::prelude::*;
use terrasph_core::Vector;

/// The stages every scene needs: neighbour cache, core pair pass, write-back, time step,
/// leap-frog, watchdog, output. Expects `SimConfig`, `MaterialRegistry`, `ParticleCache`.
#[derive(Debug, Default)]
pub struct CorePlugin;

impl<V: Vector> SphPlugin<V> for CorePlugin {
    fn name(&self) -> &'static str {
        "core"
    }
    fn build(&self, world: &mut World, schedule: &mut Schedule) {
        configure_sets(schedule);
        world.get_resource_or_insert_with(SimClock::default);
        world.get_resource_or_insert_with(crate::ground::profile::StageTimes::default);
        world.get_resource_or_insert_with(RunStatus::default);
        world.get_resource_or_insert_with(output::OutputState::default);
        world.get_resource_or_insert_with(crate::services::energy::EnergyBudget::default);
        world.get_resource_or_insert_with(crate::services::energy_series::EnergySeries::default);
        world.get_resource_or_insert_with(crate::services::watchdog::WatchdogState::default);
        world.get_resource_or_insert_with(StepStage::default);
        schedule.add_systems(cache::build_cache::<V>.in_set(SphSet::Neighbours));
        if world.resource::<SimConfig<V>>().density == DensityMode::Summation {
            schedule.add_systems(crate::physics::density::summation_density::<V>.in_set(SphSet::Density));
            // the pressures every later pass reads come from the summed densities: over ranks,
            // the ghosts get their owners' right after the sum
            schedule.add_systems(
                crate::physics::density::refresh_summed_rows::<V>
                    .run_if(resource_exists::<crate::services::halo::Halo<V>>)
                    .after(crate::physics::density::summation_density::<V>)
                    .in_set(SphSet::Density),
            );
            crate::ground::halo_depth::add_refreshed_level(world, "density summation");
        }
        schedule.add_systems(pair_forces::pair_forces::<V>.in_set(ForcesSet::Pairs));
        schedule.add_systems(cache::write_back::<V>.in_set(ForcesSet::WriteBack));
        schedule
            .add_systems(integrate::choose_time_step::<V>.run_if(first_stage).in_set(IntegrateSet::TimeStep));
        match world.resource::<SimConfig<V>>().integrator {
            Integrator::LeapFrog => {
                schedule.add_systems(integrate::leapfrog::<V>.in_set(IntegrateSet::Update))
            }
            Integrator::Symplectic => {
                schedule.add_systems(crate::physics::integrator::symplectic::<V>.in_set(IntegrateSet::Update))
            }
        };
        schedule.add_systems(
            (
                integrate::advance_clock.run_if(last_stage),
                integrate::watchdog::<V>,
                crate::services::energy::track_energy::<V>.run_if(last_stage),
                crate::services::watchdog::watchdog_checks::<V>.run_if(last_stage),
                crate::services::watchdog::energy_watchdog.run_if(last_stage),
            )
                .chain()
                .in_set(IntegrateSet::Clock),
        );
        schedule.configure_sets(SphSet::Output.run_if(last_stage));
        schedule.add_systems(
            (
                output::sample_probes::<V>,
                output::write_frames::<V>,
                crate::services::energy_series::write_energy::<V>,
            )
                .chain()
                .in_set(SphSet::Output),
        );
    }
}
