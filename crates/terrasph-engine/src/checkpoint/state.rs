//! A simulation's state into a [`Checkpoint`] and back ([`Simulation::checkpoint`],
//! [`Simulation::restore`], [`Simulation::resume_output`]).

use super::{Checkpoint, CheckpointClock, ParticleRecord};
use crate::ground::components::*;
use crate::ground::config::{RunStatus, SimClock};
use crate::ground::error::SimError;
use crate::physics::inflow::{InNozzle, InflowShapeError, Inflows};
use crate::physics::seepage::PoreCouplingStats;
use crate::physics::soil::PlasticStrain;
use crate::physics::soil::update::CompactionStats;
use crate::services::checkpoint_fields::FieldError;
use crate::services::energy::EnergyBudget;
use crate::services::energy_series::{EnergySeries, energy_columns};
use crate::services::output::{OutputPlan, OutputState, probe_columns};
use crate::services::probes::ProbeSet;
use crate::services::watchdog::WatchdogState;
use crate::simulation::Simulation;
use bevy_ecs::prelude::{Entity, Resource, With, Without};
use std::path::{Path, PathBuf};
use terrasph_core::Vector;
use terrasph_io::{CsvSeries, Formats, OutputDir};

/// Why a checkpoint cannot be put into a simulation ([`Simulation::restore`]): it was written
/// by another scene.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RestoreError {
    /// The scenario file changed since the checkpoint was written (its tag differs).
    #[error("{} changed since it was written", scenario.display())]
    SceneChanged {
        /// The scenario file.
        scenario: PathBuf,
    },
    /// Another particle count.
    #[error("it holds {held} particles, the scene has {scene}")]
    Particles {
        /// Particles in the checkpoint.
        held: usize,
        /// Particles in the scene.
        scene: usize,
    },
    /// Its ids are not strictly increasing.
    #[error("its particle ids are not sorted and unique")]
    Ids,
    /// The skin's reference has another length than the particles.
    #[error("its neighbour-grid reference does not hold one position per particle")]
    Reference,
    /// A particle of the scene is not in it.
    #[error("particle {0} of the scene is not in it")]
    Missing(u64),
    /// A particle's material differs.
    #[error("particle {id} has material {held} in it, {scene} in the scene")]
    Material {
        /// Particle id.
        id: u64,
        /// Material in the checkpoint.
        held: u16,
        /// Material in the scene.
        scene: u16,
    },
    /// A particle is soil in one and not in the other.
    #[error("particle {0} is soil in one and not in the other")]
    Soil(u64),
    /// The scene has inflows or outlets, the checkpoint no state of them.
    #[error("it has no inflow state, the scene has inflows or outlets")]
    NoInflowState,
    /// The checkpoint has inflow state, the scene no inflows or outlets.
    #[error("it has inflow state, the scene has no inflows or outlets")]
    InflowState,
    /// Other inflows or outlets.
    #[error(transparent)]
    Inflows(#[from] InflowShapeError),
    /// The nozzle buffer names a particle the checkpoint does not hold.
    #[error("its nozzle buffer names particle {0}, which it does not hold")]
    Buffer(u64),
    /// The plugins' per-particle values do not match.
    #[error(transparent)]
    Field(#[from] FieldError),
}

/// Marks a simulation just restored from a checkpoint (at clock step `step`), which
/// [`Simulation::decompose`] may still cut into ranks.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq)]
pub struct Restored {
    /// The checkpoint's step.
    pub step: u64,
}

impl<V: Vector> Simulation<V> {
    /// The state now, at a step boundary, as a checkpoint. Flushes the time series first,
    /// so the rows it counts are on disk. In a decomposed run this rank's share: the
    /// particles it owns (no ghosts) and their reference of the last list build, with the
    /// run's global values (clock, budget, records) and this rank's output bookkeeping (rank
    /// 0's is the folder's); [`Checkpoint::merge`] makes one checkpoint of the ranks' shares.
    pub fn checkpoint(&mut self, scene_tag: u64) -> Result<Checkpoint<V>, SimError> {
        if let Some(csv) = self.world.resource_mut::<OutputState>().probes_csv.as_mut() {
            csv.flush()?;
        }
        let mut energy_rows = 0;
        let mut energy_last = 0.0;
        if let Some(mut es) = self.world.get_resource_mut::<EnergySeries>() {
            energy_last = es.next_sample;
            if let Some(csv) = es.csv.as_mut() {
                csv.flush()?;
                energy_rows = csv.rows() as u64;
            }
        }
        let mut q = self.world.query_filtered::<(
            &ParticleId,
            &MaterialId,
            &Position<V>,
            &InitialPosition<V>,
            &Velocity<V>,
            &HalfVelocity<V>,
            &Acceleration<V>,
            &Mass,
            &Density,
            &HalfDensity,
            &DensityRate,
            &Pressure,
            &Stress,
            Option<&PlasticStrain>,
        ), Without<Ghost>>();
        let mut particles: Vec<ParticleRecord<V>> = q
            .iter(&self.world)
            .map(|(id, m, x, x0, v, vh, a, mass, rho, rhoh, drho, p, s, eps)| ParticleRecord {
                id: id.0,
                material: m.0,
                x: x.0,
                x0: x0.0,
                v: v.0,
                vh: vh.0,
                a: a.0,
                mass: mass.0,
                rho: rho.0,
                rho_half: rhoh.0,
                drho: drho.0,
                p: p.0,
                stress: s.0,
                plastic: eps.map(|e| e.0),
            })
            .collect();
        particles.sort_unstable_by_key(|p| p.id);
        let entities = self.entities_by_id();
        let plugin_fields = crate::services::checkpoint_fields::save(&self.world, &entities);
        // The skin's reference, when it covers exactly these particles (else the resumed run
        // rebuilds at its first step, as this one would).
        let neighbour_reference = self
            .world
            .resource::<crate::ground::cache::ParticleCache<V>>()
            .skin
            .reference_by_id()
            // a rank's cache also holds its ghosts, which their owners save
            .map(|r| {
                r.into_iter()
                    .filter(|(id, _)| particles.binary_search_by_key(id, |p| p.id).is_ok())
                    .collect::<Vec<_>>()
            })
            .filter(|r| r.len() == particles.len() && r.iter().zip(&particles).all(|(a, b)| a.0 == b.id))
            .map(|r| r.into_iter().map(|(_, x)| x).collect());
        let c = self.world.resource::<SimClock>();
        let clock = CheckpointClock {
            time: c.time,
            step: c.step,
            dt: c.dt,
            dt_prev: c.dt_prev,
            dt_min: c.dt_min,
            dt_largest: c.dt_largest,
            last_limit: c.last_limit,
        };
        let inflow = if self.world.contains_resource::<Inflows<V>>() {
            let mut buffer: Vec<(u64, u16)> = self
                .world
                .query_filtered::<(&ParticleId, &InNozzle), Without<Ghost>>()
                .iter(&self.world)
                .map(|(id, k)| (id.0, k.0))
                .collect();
            buffer.sort_unstable();
            let mut f = self.world.resource::<Inflows<V>>().checkpoint();
            f.buffer = buffer;
            if let Some(mut series) =
                self.world.get_resource_mut::<crate::physics::inflow::series::FlowSeries>()
            {
                f.series_next = series.next_sample;
                if let Some(csv) = series.csv.as_mut() {
                    csv.flush()?;
                    f.series_rows = csv.rows() as u64;
                }
            }
            Some(f)
        } else {
            None
        };
        let out = self.world.resource::<OutputState>();
        Ok(Checkpoint {
            scene_tag,
            clock,
            next_frame: out.next_frame,
            next_probe: out.next_probe,
            frames_written: out.frames_written as u64,
            probe_rows: out.probes_csv.as_ref().map_or(0, |c| c.rows() as u64),
            energy_rows,
            energy_last,
            last_probe_row: out.last_probe_row.clone(),
            energy: self.world.get_resource::<EnergyBudget>().copied().unwrap_or_default(),
            watchdog: self.world.get_resource::<WatchdogState>().copied().unwrap_or_default(),
            checkpoint_every: None,
            inflow,
            pore_coupling: self.world.get_resource::<PoreCouplingStats>().copied(),
            compaction: self.world.get_resource::<CompactionStats>().copied(),
            plugin_fields,
            particles,
            neighbour_reference,
        })
    }

    /// Puts the state of `c` into this simulation, which must be built from the same
    /// scene. The error says what does not match.
    pub fn restore(&mut self, c: &Checkpoint<V>) -> Result<(), RestoreError> {
        self.restore_inflow(c)?;
        let n = self.world.query::<&ParticleId>().iter(&self.world).count();
        if n != c.particles.len() {
            return Err(RestoreError::Particles { held: c.particles.len(), scene: n });
        }
        if c.particles.windows(2).any(|w| w[0].id >= w[1].id) {
            return Err(RestoreError::Ids);
        }
        if c.neighbour_reference.as_ref().is_some_and(|r| r.len() != c.particles.len()) {
            return Err(RestoreError::Reference);
        }
        let mut q = self.world.query::<(
            &ParticleId,
            &MaterialId,
            &mut Position<V>,
            &mut InitialPosition<V>,
            &mut Velocity<V>,
            &mut HalfVelocity<V>,
            &mut Acceleration<V>,
            &mut Mass,
            &mut Density,
            &mut HalfDensity,
            &mut DensityRate,
            &mut Pressure,
            &mut Stress,
            Option<&mut PlasticStrain>,
        )>();
        for (
            id,
            m,
            mut x,
            mut x0,
            mut v,
            mut vh,
            mut a,
            mut mass,
            mut rho,
            mut rhoh,
            mut drho,
            mut p,
            mut s,
            eps,
        ) in q.iter_mut(&mut self.world)
        {
            let Ok(k) = c.particles.binary_search_by_key(&id.0, |r| r.id) else {
                return Err(RestoreError::Missing(id.0));
            };
            let r = &c.particles[k];
            if r.material != m.0 {
                return Err(RestoreError::Material { id: r.id, held: r.material, scene: m.0 });
            }
            match (eps, r.plastic) {
                (Some(mut e), Some(v)) => e.0 = v,
                (None, None) => {}
                _ => return Err(RestoreError::Soil(r.id)),
            }
            x.0 = r.x;
            x0.0 = r.x0;
            v.0 = r.v;
            vh.0 = r.vh;
            a.0 = r.a;
            mass.0 = r.mass;
            rho.0 = r.rho;
            rhoh.0 = r.rho_half;
            drho.0 = r.drho;
            p.0 = r.p;
            s.0 = r.stress;
        }
        let entities = self.entities_by_id();
        crate::services::checkpoint_fields::restore(&mut self.world, &entities, &c.plugin_fields)?;
        {
            let mut clock = self.world.resource_mut::<SimClock>();
            let k = &c.clock;
            clock.time = k.time;
            clock.step = k.step;
            clock.dt = k.dt;
            clock.dt_prev = k.dt_prev;
            clock.dt_min = k.dt_min;
            clock.dt_largest = k.dt_largest;
            clock.last_limit = k.last_limit;
        }
        {
            let mut out = self.world.resource_mut::<OutputState>();
            out.next_frame = c.next_frame;
            out.next_probe = c.next_probe;
            out.frames_written = c.frames_written as usize;
            out.last_probe_row = c.last_probe_row.clone();
        }
        self.world.insert_resource(c.energy);
        self.world.insert_resource(c.watchdog);
        // the run statistics of `summary.json`, where this scene keeps them (the scene tag
        // already says it is the checkpoint's scene)
        if let Some(s) = c.pore_coupling.filter(|_| self.world.contains_resource::<PoreCouplingStats>()) {
            self.world.insert_resource(s);
        }
        if let Some(s) = c.compaction.filter(|_| self.world.contains_resource::<CompactionStats>()) {
            self.world.insert_resource(s);
        }
        {
            // The neighbour grid of the interrupted run: sorted by its reference at the next
            // build (or rebuilt from the current positions when there is none).
            let mut cache = self.world.resource_mut::<crate::ground::cache::ParticleCache<V>>();
            let skin = cache.skin.max_move > 0.0;
            cache.skin.ids.clear();
            cache.skin.pending = c
                .neighbour_reference
                .as_ref()
                .filter(|_| skin)
                .map(|r| c.particles.iter().map(|p| p.id).zip(r.iter().copied()).collect());
        }
        self.world.insert_resource(EnergySeries { csv: None, next_sample: c.energy_last });
        *self.world.resource_mut::<RunStatus>() = RunStatus::Running;
        self.world.insert_resource(Restored { step: c.clock.step });
        Ok(())
    }

    /// Every particle's entity (no ghosts), sorted by particle id (the order of a checkpoint's
    /// particles).
    fn entities_by_id(&mut self) -> Vec<Entity> {
        let mut v: Vec<(u64, Entity)> = self
            .world
            .query_filtered::<(&ParticleId, Entity), Without<Ghost>>()
            .iter(&self.world)
            .map(|(id, e)| (id.0, e))
            .collect();
        v.sort_unstable_by_key(|p| p.0);
        v.into_iter().map(|p| p.1).collect()
    }

    /// With inflows or outlets: makes the particles those of `c` (despawns the ones removed
    /// before it, spawns the ones born before it, marks the nozzles' buffers) and puts back
    /// the emitters' state.
    fn restore_inflow(&mut self, c: &Checkpoint<V>) -> Result<(), RestoreError> {
        let has = self.world.contains_resource::<Inflows<V>>();
        let Some(f) = &c.inflow else {
            return if has { Err(RestoreError::NoInflowState) } else { Ok(()) };
        };
        if !has {
            return Err(RestoreError::InflowState);
        }
        self.world.resource_mut::<Inflows<V>>().restore(f)?;
        if c.particles.windows(2).any(|w| w[0].id >= w[1].id) {
            return Err(RestoreError::Ids);
        }
        let present: Vec<(u64, Entity)> =
            self.world.query::<(&ParticleId, Entity)>().iter(&self.world).map(|(id, e)| (id.0, e)).collect();
        let mut ids: Vec<u64> = Vec::with_capacity(present.len());
        for (id, e) in present {
            if c.particles.binary_search_by_key(&id, |r| r.id).is_ok() {
                ids.push(id);
            } else {
                self.world.despawn(e);
            }
        }
        ids.sort_unstable();
        for r in &c.particles {
            if ids.binary_search(&r.id).is_err() {
                let b = ParticleBundle::new(r.id, MaterialId(r.material), r.x, r.v, r.mass, r.rho);
                let mut e = self.world.spawn(b);
                if let Some(p) = r.plastic {
                    e.insert(PlasticStrain(p));
                }
            }
        }
        let marked: Vec<Entity> =
            self.world.query_filtered::<Entity, With<InNozzle>>().iter(&self.world).collect();
        for e in marked {
            self.world.entity_mut(e).remove::<InNozzle>();
        }
        let by_id: std::collections::HashMap<u64, Entity> =
            self.world.query::<(&ParticleId, Entity)>().iter(&self.world).map(|(id, e)| (id.0, e)).collect();
        for (id, k) in &f.buffer {
            let Some(&e) = by_id.get(id) else {
                return Err(RestoreError::Buffer(*id));
            };
            self.world.entity_mut(e).insert(InNozzle(*k));
        }
        self.world.insert_resource(crate::physics::inflow::series::FlowSeries {
            csv: None,
            next_sample: f.series_next,
        });
        Ok(())
    }

    /// The output of a rank other than 0 of a resumed decomposed run (after
    /// [`Self::restore`]) whose rank 0 reopens `dir` ([`Self::resume_output`] there): from
    /// the checkpoint's next frame on, it writes its piece of each VTU frame into `dir/vtu`
    /// (as [`Self::attach_rank_output`]).
    pub fn resume_rank_output(&mut self, dir: &Path, plan: OutputPlan) {
        let mut s = self.world.resource_mut::<OutputState>();
        s.pieces = Some(terrasph_io::PieceDir::new(dir));
        s.plan = Some(plan);
    }

    /// Reattaches the output folder of the run `c` came from (after [`Self::restore`]):
    /// keeps the frames and series rows written up to the checkpoint and continues them.
    pub fn resume_output(
        &mut self,
        dir: &Path,
        formats: Formats,
        plan: OutputPlan,
        c: &Checkpoint<V>,
    ) -> Result<(), SimError> {
        let output = OutputDir::resume(dir, formats, c.frames_written as usize)?;
        let cols = probe_columns(&self.world.resource::<ProbeSet<V>>().probes);
        let probes = if cols.len() > 1 {
            let refs: Vec<(&str, &str)> = cols.iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
            Some(CsvSeries::reopen(&dir.join("probes.csv"), &refs, c.probe_rows as usize)?)
        } else {
            None
        };
        let energy =
            CsvSeries::reopen(&dir.join("energy.csv"), &energy_columns(V::DIM), c.energy_rows as usize)?;
        self.world.insert_resource(EnergySeries { csv: Some(energy), next_sample: c.energy_last });
        if let Some(f) = &c.inflow {
            crate::physics::inflow::series::reopen_flow_series::<V>(
                &mut self.world,
                dir,
                f.series_rows,
                f.series_next,
            )?;
        }
        let mut s = self.world.resource_mut::<OutputState>();
        s.dir = Some(output);
        s.plan = Some(plan);
        s.probes_csv = probes;
        Ok(())
    }
}
