//! The SPH stages as system sets, chained in a fixed order (ARCHITECTURE.md, "One step"):
//!
//! `Neighbours → Density → Stress(State → Boundary → Rates) → Forces(Pairs → Extra →
//! WriteBack) → Integrate(TimeStep → Update → Clock) → Output`.
//!
//! The core plugin configures the sets; physics plugins only add systems into them.

use bevy_ecs::prelude::*;

/// The top-level stages of one step.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SphSet {
    /// Sort particles into the cell grid and fill the particle cache.
    Neighbours,
    /// Density by summation (when chosen) — continuity's rate is computed in `Forces`.
    Density,
    /// Pressure, sound speed, boundary extrapolation, stress rates.
    Stress,
    /// Pair forces, boundary forces, coupling terms; rates written back to components.
    Forces,
    /// Time step, leap-frog update, watchdog.
    Integrate,
    /// Probes and frames.
    Output,
}

/// Ordered sub-stages of [`SphSet::Stress`].
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StressSet {
    /// Material state from density: equations of state (p, c).
    State,
    /// Boundary particles take their state from the fluid next to them.
    Boundary,
    /// Stress and strain rates that need a neighbour pass of their own (Eq. 23, Eqs. 32–33).
    Rates,
}

/// Ordered sub-stages of [`SphSet::Forces`].
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ForcesSet {
    /// The core pair pass: continuity (Eq. 19) and momentum (Eq. 22) with artificial viscosity.
    Pairs,
    /// Forces added by plugins: repulsive walls (Eq. 43), seepage, body forces.
    Extra,
    /// Copy the cache's rates back into the components.
    WriteBack,
}

/// The built-in plugins' forces within [`ForcesSet::Extra`], in this order: each adds to
/// the cache's rates, and floating-point addition is not associative, so two of them on one
/// particle (the seepage coupling and a repulsive wall on the bottom row of a saturated bed)
/// must not swap when other systems join the schedule (a plugin, a decomposed run's halo):
/// the order would change the last bits.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ExtraForcesSet {
    /// The seepage coupling (drag and pore pressure).
    Seepage,
    /// The water–soil interface.
    Interface,
    /// Repulsive walls (Eq. 43).
    Walls,
}

/// Ordered sub-stages of [`SphSet::Integrate`].
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum IntegrateSet {
    /// Choose Δtⁿ (Eqs. 48–50).
    TimeStep,
    /// Update the state with Δtⁿ: leap-frog, stress update.
    Update,
    /// Advance the clock, then the watchdog.
    Clock,
}

/// Order the sets in `schedule`.
pub fn configure_sets(schedule: &mut Schedule) {
    use crate::ground::profile::{StageMark, mark};
    schedule.configure_sets(
        (
            StageMark(0),
            SphSet::Neighbours,
            StageMark(1),
            SphSet::Density,
            StageMark(2),
            SphSet::Stress,
            StageMark(3),
            SphSet::Forces,
            StageMark(4),
            SphSet::Integrate,
            StageMark(5),
            SphSet::Output,
            StageMark(6),
        )
            .chain(),
    );
    schedule.add_systems((
        mark::<0>.in_set(StageMark(0)),
        mark::<1>.in_set(StageMark(1)),
        mark::<2>.in_set(StageMark(2)),
        mark::<3>.in_set(StageMark(3)),
        mark::<4>.in_set(StageMark(4)),
        mark::<5>.in_set(StageMark(5)),
        mark::<6>.in_set(StageMark(6)),
    ));
    schedule.configure_sets(
        (StressSet::State, StressSet::Boundary, StressSet::Rates).chain().in_set(SphSet::Stress),
    );
    schedule.configure_sets(
        (ForcesSet::Pairs, ForcesSet::Extra, ForcesSet::WriteBack).chain().in_set(SphSet::Forces),
    );
    schedule.configure_sets(
        (ExtraForcesSet::Seepage, ExtraForcesSet::Interface, ExtraForcesSet::Walls)
            .chain()
            .in_set(ForcesSet::Extra),
    );
    schedule.configure_sets(
        (IntegrateSet::TimeStep, IntegrateSet::Update, IntegrateSet::Clock).chain().in_set(SphSet::Integrate),
    );
}
