//! The driver: a `World` with the particles and a `Schedule` with the stages, built from a
//! [`crate::Scene`] ([`crate::build`]). Runs in a bare bevy_ecs program; the user may also drive
//! `world` and `schedule` directly. The physics schedule uses the single-threaded executor: the
//! parallelism is rayon inside the systems (ARCHITECTURE.md, "One step").

use crate::ground::components::*;
use crate::ground::config::{RunStatus, SimClock, SimConfig};
use crate::ground::error::SimError;
use crate::ground::materials::MaterialRegistry;
use crate::ground::plugin::system_names;
use crate::services::output::{OutputPlan, OutputState, probe_columns};
use crate::services::probes::ProbeSet;
use bevy_ecs::prelude::*;
use serde::Serialize;
use std::path::Path;
use terrasph_core::{StepLimit, Vector};
use terrasph_io::{CsvSeries, OutputDir};

pub use crate::ground::material_model::MaterialReport;

/// One SPH step on `world`: `run` (the physics schedule) once per evaluation of the
/// integrator (leap-frog 1, symplectic 2), with `StepStage` set before each; stops at the
/// first evaluation after which `RunStatus` is failed. Shared by [`Simulation::step`] and the
/// bevy `App`'s `step_physics`. Reads `SimConfig` (1 evaluation without it); writes
/// `StepStage`.
pub(crate) fn step_world<V: Vector>(
    world: &mut World,
    mut run: impl FnMut(&mut World),
) -> Result<(), crate::ground::config::RunFailure> {
    let stages = world.get_resource::<SimConfig<V>>().map_or(1, |c| c.integrator.stages());
    for k in 0..stages {
        if let Some(mut stage) = world.get_resource_mut::<crate::ground::config::StepStage>() {
            stage.current = k;
        }
        run(world);
        if let RunStatus::Failed(f) = world.resource::<RunStatus>() {
            return Err(f.clone());
        }
    }
    Ok(())
}

/// How a run ended.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub enum EndReason {
    /// Reached `time.end`.
    EndTime,
    /// Reached `time.max_steps`.
    MaxSteps,
    /// Stopped by a failure; the message says why.
    Failed(String),
    /// Interrupted by the user.
    Interrupted,
}

/// A simulation: world, schedule, and the plugins it got.
pub struct Simulation<V: Vector> {
    /// The ECS world holding particles and resources.
    pub world: World,
    /// The physics schedule (one call = one step).
    pub schedule: Schedule,
    /// Names of the plugins the scene got.
    pub plugins: Vec<&'static str>,
    /// Parameters actually used, per material.
    pub materials: Vec<MaterialReport>,
    /// End time \[s\].
    pub end_time: f64,
    /// Step limit.
    pub max_steps: Option<u64>,
    /// Scene name.
    pub name: String,
    pub(crate) particle_count: usize,
    pub(crate) _v: std::marker::PhantomData<V>,
}

impl<V: Vector> std::fmt::Debug for Simulation<V> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("name", &self.name)
            .field("particles", &self.particle_count)
            .field("plugins", &self.plugins)
            .finish()
    }
}

/// What `summary.json` reports.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// terrasph version.
    pub version: &'static str,
    /// Scene name.
    pub scenario: String,
    /// Dimensions (2: mass, force and energy per metre of thickness).
    pub dimensions: usize,
    /// Particles (walls included).
    pub particles: usize,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time \[s\].
    pub simulated_time: f64,
    /// Wall-clock time of the stepping \[s\].
    pub wall_time: f64,
    /// particles × steps / wall time.
    pub particle_steps_per_second: f64,
    /// Why the run ended.
    pub end_reason: EndReason,
    /// Smoothing length h \[m\].
    pub h: f64,
    /// Spacing dx \[m\].
    pub dx: f64,
    /// Smallest Δt \[s\] and its criterion.
    pub dt_min: Option<(f64, StepLimit)>,
    /// Largest Δt \[s\] and its criterion.
    pub dt_max: Option<(f64, StepLimit)>,
    /// Per-material parameters actually used.
    pub materials: Vec<MaterialReport>,
    /// Plugins scheduled.
    pub plugins: Vec<&'static str>,
    /// Threads used (per rank in a run over several).
    pub threads: usize,
    /// Ranks of a run over several (`Simulation::decompose`); absent in one process.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ranks: Option<usize>,
    /// Rank 0's share of the halo exchange of a run over several ranks; absent in one process.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub halo: Option<crate::services::halo::HaloReport>,
    /// Frames written.
    pub frames: usize,
    /// Units note.
    pub units: &'static str,
    /// Wall time per stage \[s\], from the stage markers.
    pub stage_seconds: Vec<(&'static str, f64)>,
    /// The energy budget at the end (`energy.csv` has its time series).
    pub energy: crate::services::energy::EnergyReport,
    /// Particles and mass emitted by each inflow and removed by each outlet
    /// (`inflow_outflow.csv` has their time series); absent without inflows and outlets.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub flows: Vec<crate::physics::inflow::FlowReport>,
    /// How often the seepage plugin's stability limiter scaled the pore-pressure term down
    /// (docs/physics.md, Fix (stability of the pore-pressure term)); absent without seepage.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pore_coupling: Option<crate::physics::seepage::PoreCouplingStats>,
    /// How often the soil's compaction floor raised a pressure (docs/physics.md, Soil,
    /// Fix (compaction)); absent unless a soil has a `compaction_limit`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub compaction: Option<crate::physics::soil::update::CompactionStats>,
}

impl<V: Vector> Simulation<V> {
    /// Number of particles (walls included) now: those built plus those the inflows emitted
    /// minus those the outlets removed.
    pub fn particle_count(&self) -> usize {
        match self.world.get_resource::<crate::physics::inflow::Inflows<V>>() {
            Some(f) => (self.particle_count as u64 + f.emitted_particles() - f.removed_particles()) as usize,
            None => self.particle_count,
        }
    }
    /// The clock.
    pub fn clock(&self) -> &SimClock {
        self.world.resource::<SimClock>()
    }
    /// System names of the built schedule, in execution order.
    pub fn system_names(&self) -> Vec<String> {
        system_names(&self.schedule)
    }
    /// Attach an output folder: frames every `plan.every`, probes every `plan.probe_every`.
    /// Writes frame 0 and the first probe row now.
    pub fn attach_output(&mut self, dir: OutputDir, plan: OutputPlan) -> Result<(), SimError> {
        let cols = probe_columns(&self.world.resource::<ProbeSet<V>>().probes);
        let csv = if cols.len() > 1 {
            let refs: Vec<(&str, &str)> = cols.iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
            Some(CsvSeries::create(&dir.path().join("probes.csv"), &refs)?)
        } else {
            None
        };
        {
            let mut s = self.world.resource_mut::<OutputState>();
            s.dir = Some(dir);
            s.plan = Some(plan);
            s.probes_csv = csv;
            s.next_frame = 0.0;
            s.next_probe = 0.0;
        }
        // Frame 0 from the initial state; the energy series' first row.
        crate::services::output::write_frame_now::<V>(&mut self.world)?;
        let root = self.world.resource::<OutputState>().dir.as_ref().map(|d| d.path().to_path_buf());
        if let Some(root) = root {
            crate::services::energy_series::attach_energy_series::<V>(&mut self.world, &root)?;
            crate::physics::inflow::series::attach_flow_series::<V>(&mut self.world, &root)?;
        }
        let mut s = self.world.resource_mut::<OutputState>();
        s.next_frame = plan.every;
        Ok(())
    }
    /// The output of a rank other than 0 in a decomposed run whose rank 0 writes into `dir`
    /// (`attach_output` there): this rank writes its piece of each VTU frame into `dir/vtu`
    /// and sends its particles to rank 0 for the CSV frame; rank 0 writes everything else.
    /// Writes its piece of frame 0 now, as `attach_output` writes frame 0.
    pub fn attach_rank_output(&mut self, dir: &Path, plan: OutputPlan) -> Result<(), SimError> {
        {
            let mut s = self.world.resource_mut::<OutputState>();
            s.pieces = Some(terrasph_io::PieceDir::new(dir));
            s.plan = Some(plan);
            s.next_frame = 0.0;
            s.next_probe = 0.0;
        }
        crate::services::output::write_frame_now::<V>(&mut self.world)?;
        self.world.resource_mut::<OutputState>().next_frame = plan.every;
        Ok(())
    }
    /// Sample probes without files (keeps every row in memory): for tests and studies.
    pub fn record_probes(&mut self, probe_every: f64) {
        let mut s = self.world.resource_mut::<OutputState>();
        s.plan = Some(OutputPlan { every: f64::INFINITY, probe_every });
        s.keep_history = true;
        s.next_probe = 0.0;
        s.next_frame = f64::INFINITY;
    }
    /// Probe rows recorded so far (t first).
    pub fn probe_history(&self) -> &[Vec<f64>] {
        &self.world.resource::<OutputState>().probe_history
    }
    /// Take one step, on one of the current rayon pool's threads (`rayon::scope`; on the
    /// calling thread when it is one already).
    pub fn step(&mut self) -> Result<(), SimError> {
        let Simulation { world, schedule, .. } = self;
        // From a worker, each system's parallel loop starts there instead of handing its work
        // to the pool and waiting: on the 5k-particle column collapse (2 threads) the CLI's
        // step took 12 % and 23 % less in two alternating pairs of runs (benches/README.md).
        rayon::scope(|_| step_world::<V>(world, |w| schedule.run(w)))?;
        Ok(())
    }
    /// Whether the end time or the step limit is reached.
    pub fn finished(&self) -> Option<EndReason> {
        let c = self.clock();
        if c.time >= self.end_time * (1.0 - 1e-12) {
            Some(EndReason::EndTime)
        } else if self.max_steps.is_some_and(|m| c.step >= m) {
            Some(EndReason::MaxSteps)
        } else {
            None
        }
    }
    /// Step until the end; `on_step` sees the clock after each step and may return false to
    /// interrupt. On a failure, a last frame is written (if a folder is attached) and the
    /// error returned; frames already written are untouched.
    pub fn run(&mut self, mut on_step: impl FnMut(&SimClock) -> bool) -> Result<EndReason, SimError> {
        loop {
            if let Some(r) = self.finished() {
                self.flush()?;
                return Ok(r);
            }
            if let Err(e) = self.step() {
                // flush() writes the state at failure as a last frame (once) and the probes.
                let _ = self.flush();
                return Err(e);
            }
            if !on_step(self.clock()) {
                self.flush()?;
                return Ok(EndReason::Interrupted);
            }
        }
    }
    /// Write a final frame if the last one is not at the current time, and flush probes.
    pub fn flush(&mut self) -> Result<(), SimError> {
        let t = self.clock().time;
        let here = crate::services::output::frames_due_here(&self.world);
        let needs_frame = {
            let s = self.world.resource::<OutputState>();
            here && s.plan.is_some_and(|p| s.next_frame - p.every < t - 1e-9 * p.every)
        };
        if needs_frame {
            crate::services::output::write_frame_now::<V>(&mut self.world)?;
            let mut s = self.world.resource_mut::<OutputState>();
            let every = s.plan.map(|p| p.every).unwrap_or(f64::INFINITY);
            s.next_frame = t + every;
        }
        if let Some(csv) = self.world.resource_mut::<OutputState>().probes_csv.as_mut() {
            csv.flush()?;
        }
        if let Some(csv) = self
            .world
            .get_resource_mut::<crate::services::energy_series::EnergySeries>()
            .and_then(|s| s.into_inner().csv.as_mut())
        {
            csv.flush()?;
        }
        if let Some(csv) = self
            .world
            .get_resource_mut::<crate::physics::inflow::series::FlowSeries>()
            .and_then(|s| s.into_inner().csv.as_mut())
        {
            csv.flush()?;
        }
        Ok(())
    }
    /// Summary of the run so far.
    pub fn summary(&self, wall_time: f64, end_reason: EndReason) -> Summary {
        let clock = self.clock();
        let config = self.world.resource::<SimConfig<V>>();
        Summary {
            version: env!("CARGO_PKG_VERSION"),
            scenario: self.name.clone(),
            dimensions: V::DIM,
            particles: self.particle_count(),
            steps: clock.step,
            simulated_time: clock.time,
            wall_time,
            particle_steps_per_second: if wall_time > 0.0 {
                self.particle_count() as f64 * clock.step as f64 / wall_time
            } else {
                0.0
            },
            end_reason,
            h: config.h,
            dx: config.dx,
            dt_min: clock.dt_min,
            dt_max: clock.dt_largest,
            materials: self.materials.clone(),
            plugins: self.plugins.clone(),
            threads: rayon::current_num_threads(),
            ranks: self.rank().map(|r| r.1),
            halo: self
                .world
                .get_resource::<crate::services::halo::Halo<V>>()
                .map(|h| h.report(self.owned_count())),
            frames: self.world.resource::<OutputState>().frames_written,
            stage_seconds: self.world.resource::<crate::ground::profile::StageTimes>().table(),
            energy: crate::services::energy::EnergyReport::new(
                &self
                    .world
                    .get_resource::<crate::services::energy::EnergyBudget>()
                    .copied()
                    .unwrap_or_default(),
                V::DIM,
            ),
            flows: self
                .world
                .get_resource::<crate::physics::inflow::Inflows<V>>()
                .map(crate::physics::inflow::series::flow_reports)
                .unwrap_or_default(),
            pore_coupling: self.world.get_resource::<crate::physics::seepage::PoreCouplingStats>().copied(),
            compaction: self.world.get_resource::<crate::physics::soil::update::CompactionStats>().copied(),
            units: if V::DIM == 2 {
                "SI; 2D plane strain: mass, force and energy are per metre of thickness"
            } else {
                "SI"
            },
        }
    }
    /// Positions, velocities, densities and pressures by particle id (for tests); in a
    /// decomposed run this rank's own particles ([`Simulation::gather_particles`]: every rank's).
    pub fn particles(&mut self) -> Vec<ParticleState<V>> {
        let mut q = self.world.query_filtered::<(
            &ParticleId,
            &MaterialId,
            &Position<V>,
            &Velocity<V>,
            &Density,
            &Pressure,
            &InitialPosition<V>,
        ), Without<Ghost>>();
        let mut v: Vec<ParticleState<V>> = q
            .iter(&self.world)
            .map(|(id, m, x, v, rho, p, x0)| ParticleState {
                id: id.0,
                material: *m,
                x: x.0,
                v: v.0,
                rho: rho.0,
                p: p.0,
                x0: x0.0,
            })
            .collect();
        v.sort_by_key(|p| p.id);
        v
    }
    /// Whether material `m` is a boundary material.
    pub fn is_boundary(&self, m: crate::ground::components::MaterialId) -> bool {
        self.world.resource::<MaterialRegistry>().get(m).boundary
    }
}

/// A snapshot of one particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleState<V: Vector> {
    /// Particle id.
    pub id: u64,
    /// Material.
    pub material: crate::ground::components::MaterialId,
    /// Position \[m\].
    pub x: V,
    /// Velocity \[m/s\].
    pub v: V,
    /// Density \[kg/m³\].
    pub rho: f64,
    /// Pressure \[Pa\].
    pub p: f64,
    /// Initial position \[m\].
    pub x0: V,
}
