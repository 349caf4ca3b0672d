//! Open boundaries: water entering through nozzles and constant-head reservoirs, particles
//! leaving through declared outlet regions (scenario sections `inflows` and `outlets`).
//!
//! - [`nozzle`]: a jet. Rows of particles are born in a buffer of ⌈2h/dx⌉ rows behind the
//!   exit and moved there at the prescribed velocity (their computed acceleration and density
//!   rate are discarded, [`nozzle::drive_nozzle_buffer`]) until they cross the exit plane and
//!   are released as ordinary water. This is the buffer treatment of inlets of DualSPHysics
//!   (Tafuni, Domínguez, Vacondio & Crespo 2018, "A versatile algorithm for the treatment of
//!   open boundary conditions in SPH", Comput. Methods Appl. Mech. Engrg. 342:604–624, §3):
//!   the released particles have a full kernel of jet behind them, so they are not blown apart
//!   at birth.
//! - [`reservoir`]: a constant head: a row of particles at rest is added on top of the water in
//!   a region whenever its surface falls more than dx below the level held.
//! - [`outlet`]: every particle inside an outlet box at the end of a step is removed and
//!   counted; the watchdog lets particles leave the domain there
//!   ([`crate::watchdog::OutletHook`]).
//!
//! The end-of-step work is one exclusive system, [`step::inflow_outflow_step`], in
//! `Integrate/Clock` after the watchdog (last evaluation of the step only): outlets first, then
//! nozzles, then reservoirs. It runs after the energy budget of the step, so the particles it
//! adds or removes enter the budget through [`crate::EnergyBudget::brought_in`] /
//! [`crate::EnergyBudget::taken_out`] and appear in the next step's sums.
//!
//! **Determinism.** New particles get the ids after the largest id of the scene, in the order
//! nozzle by nozzle, row by row, across the row; every neighbour loop runs on the cache sorted
//! by (cell, id), and with inflows the energy budget is summed in that order too
//! ([`crate::energy::track_energy`]), so a run is bit-identical on any number of threads and
//! after a checkpoint (which holds the emitters' state, [`InflowCheckpoint`]).
//!
//! **Energy bookkeeping.** The potential energy of a particle counts from where it was born
//! (its [`crate::InitialPosition`]): an emitted particle brings its kinetic and stored energy
//! (½ m V², 0 at ρ₀), a removed one takes its kinetic, stored and potential energy with it.
//! The nozzle's work on its buffer particles (the force that holds them at the prescribed
//! velocity against gravity and the pair forces, −m a·V per unit time) counts as brought in.

pub mod nozzle;
pub mod outlet;
pub mod reservoir;
pub mod series;
pub mod setup;
pub mod step;

use crate::ground::plugin::SphPlugin;
use crate::ground::sets::{IntegrateSet, SphSet};
use bevy_ecs::prelude::*;
use terrasph_core::Vector;

pub use nozzle::{InNozzle, Nozzle, NozzleSection, NozzleSpec};
pub use outlet::{Outlet, OutletSpec};
pub use reservoir::{Reservoir, ReservoirSpec};
pub use series::FlowReport;

/// A source of water in a scene (part of [`crate::Scene`]).
#[derive(Clone, Debug, PartialEq)]
pub enum InflowSpec<V: Vector> {
    /// A jet.
    Nozzle(NozzleSpec<V>),
    /// A constant-head reservoir.
    Reservoir(ReservoirSpec<V>),
}

/// What an inflow or outlet has moved so far.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FlowCount {
    /// Particles.
    pub particles: u64,
    /// Mass \[kg\] (\[kg/m\] in 2D).
    pub mass: f64,
    /// Energy \[J\] (\[J/m\] in 2D).
    pub energy: f64,
}

impl FlowCount {
    /// Count one particle of mass `m` carrying energy `e`.
    pub fn add(&mut self, m: f64, e: f64) {
        self.particles += 1;
        self.mass += m;
        self.energy += e;
    }
}

/// The open boundaries of a scene and their counts (a resource).
#[derive(Resource, Clone, Debug)]
pub struct Inflows<V: Vector> {
    /// Nozzles, in scenario order.
    pub nozzles: Vec<Nozzle<V>>,
    /// Reservoirs, in scenario order.
    pub reservoirs: Vec<Reservoir<V>>,
    /// Outlets, in scenario order.
    pub outlets: Vec<Outlet<V>>,
    /// Id of the next particle to be born.
    pub next_id: u64,
    /// Particle spacing dx \[m\].
    pub dx: f64,
}

impl<V: Vector> Inflows<V> {
    /// Whether a point lies in a declared outlet (where particles may leave the domain).
    pub fn in_outlet(&self, x: V) -> bool {
        self.outlets.iter().any(|o| o.contains(x))
    }
    /// Particles emitted by all nozzles and reservoirs so far.
    pub fn emitted_particles(&self) -> u64 {
        self.nozzles.iter().map(|n| n.emitted.particles).sum::<u64>()
            + self.reservoirs.iter().map(|r| r.emitted.particles).sum::<u64>()
    }
    /// Particles removed by all outlets so far.
    pub fn removed_particles(&self) -> u64 {
        self.outlets.iter().map(|o| o.removed.particles).sum()
    }
    /// The state a checkpoint keeps.
    pub fn checkpoint(&self) -> InflowCheckpoint {
        InflowCheckpoint {
            next_id: self.next_id,
            nozzles: self
                .nozzles
                .iter()
                .map(|n| (n.offset, n.active, n.emitted, n.released, n.work))
                .collect(),
            reservoirs: self.reservoirs.iter().map(|r| r.emitted).collect(),
            outlets: self.outlets.iter().map(|o| o.removed).collect(),
            buffer: Vec::new(),
            series_rows: 0,
            series_next: 0.0,
        }
    }
    /// Puts back the state of `c`; the error says what does not match the scene.
    pub fn restore(&mut self, c: &InflowCheckpoint) -> Result<(), InflowShapeError> {
        if c.nozzles.len() != self.nozzles.len()
            || c.reservoirs.len() != self.reservoirs.len()
            || c.outlets.len() != self.outlets.len()
        {
            return Err(InflowShapeError {
                held: [c.nozzles.len(), c.reservoirs.len(), c.outlets.len()],
                scene: [self.nozzles.len(), self.reservoirs.len(), self.outlets.len()],
            });
        }
        self.next_id = c.next_id;
        for (n, s) in self.nozzles.iter_mut().zip(&c.nozzles) {
            (n.offset, n.active, n.emitted, n.released, n.work) = *s;
        }
        for (r, s) in self.reservoirs.iter_mut().zip(&c.reservoirs) {
            r.emitted = *s;
        }
        for (o, s) in self.outlets.iter_mut().zip(&c.outlets) {
            o.removed = *s;
        }
        Ok(())
    }
}

/// A checkpoint's open boundaries differ from the scene's.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "it has {} nozzles, {} reservoirs and {} outlets, the scene {}, {} and {}",
    held[0], held[1], held[2], scene[0], scene[1], scene[2]
)]
pub struct InflowShapeError {
    /// Nozzles, reservoirs and outlets in the checkpoint.
    pub held: [usize; 3],
    /// Nozzles, reservoirs and outlets in the scene.
    pub scene: [usize; 3],
}

/// The open boundaries' state in a checkpoint.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InflowCheckpoint {
    /// Id of the next particle to be born.
    pub next_id: u64,
    /// Per nozzle: offset of the newest row \[m\], started, emitted, released, work of the
    /// nozzle on its buffer \[J\].
    pub nozzles: Vec<(f64, bool, FlowCount, FlowCount, f64)>,
    /// Per reservoir: emitted.
    pub reservoirs: Vec<FlowCount>,
    /// Per outlet: removed.
    pub outlets: Vec<FlowCount>,
    /// Particles in a nozzle's buffer: (id, nozzle index), sorted by id.
    pub buffer: Vec<(u64, u16)>,
    /// Rows in `inflow_outflow.csv`.
    pub series_rows: u64,
    /// Time of its last row \[s\].
    pub series_next: f64,
}

/// Inserts its [`Inflows`] (made by [`setup::InflowSetup`], for a scene with an inflow or an
/// outlet) and adds the open-boundary systems.
#[derive(Debug)]
pub struct InflowPlugin<V: Vector> {
    /// The open boundaries, inserted by `build`.
    pub inflows: Inflows<V>,
}

impl<V: Vector> SphPlugin<V> for InflowPlugin<V> {
    fn name(&self) -> &'static str {
        "inflow"
    }
    fn build(&self, world: &mut World, schedule: &mut Schedule) {
        world.insert_resource(self.inflows.clone());
        use crate::physics::integrator::last_stage;
        world.get_resource_or_insert_with(series::FlowSeries::default);
        // Particles come and go: the energy budget sums in the cache's order (see energy.rs).
        world.insert_resource(crate::services::energy::EnergySumOrder::Cache);
        // a buffer particle's nozzle goes with it to other ranks (a ghost released since
        // keeps the marker until the next rebuild: only owned particles are driven)
        crate::services::halo_record::add_halo_field(
            world,
            crate::services::checkpoint_fields::CheckpointField {
                name: "inflow.in_nozzle",
                read: |w, e| w.get::<InNozzle>(e).map(|k| f64::from(k.0)),
                write: |w, e, k| {
                    w.entity_mut(e).insert(InNozzle(k as u16));
                },
            },
        );
        let outlets: Vec<Outlet<V>> = world.resource::<Inflows<V>>().outlets.clone();
        if !outlets.is_empty() {
            world.insert_resource(crate::services::watchdog::OutletHook::<V> {
                allows: Box::new(move |_, x| outlets.iter().any(|o| o.contains(x))),
            });
        }
        schedule.add_systems(
            nozzle::drive_nozzle_buffer::<V>
                .in_set(IntegrateSet::Update)
                .before(crate::physics::integrate::leapfrog::<V>)
                .before(crate::physics::integrator::symplectic::<V>),
        );
        schedule.add_systems(
            step::inflow_outflow_step::<V>
                .run_if(last_stage)
                .in_set(IntegrateSet::Clock)
                .after(crate::services::watchdog::energy_watchdog),
        );
        schedule.add_systems(series::write_flow_series::<V>.in_set(SphSet::Output));
    }
}
