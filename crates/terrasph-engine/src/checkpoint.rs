//! Checkpoints: the whole state of a run in one binary file, so a resumed run continues
//! bit for bit as if it had never stopped.
//!
//! A checkpoint holds, per particle (sorted by id): material, position, initial position,
//! velocity vⁿ, the leap-frog half-step velocity v^{n−½} and density ρ^{n−½}, acceleration,
//! mass, density, density rate, pressure, deviatoric stress and (soil) plastic strain; and
//! the clock (time, step, Δtⁿ, Δt_{n−1}, smallest/largest Δt), the output bookkeeping (next
//! frame and probe times, frames and series rows written), the energy budget, the
//! watchdog state, with inflows or outlets their state ([`InflowCheckpoint`]: the emitters'
//! offsets, the counts, the next id, which particles are in a nozzle's buffer) and, with a
//! Verlet skin, the positions of the last neighbour-grid build (so the resumed run keeps the
//! same neighbour order: [`crate::skin`]), and the per-particle values plugins registered
//! ([`crate::checkpoint_fields`]). Everything else is rebuilt from the scenario, which the run's
//! `scenario.ron` holds; a tag (a hash of that text) guards against resuming another scene.
//!
//! Format (little-endian): magic `TSPHCKPT`, format version (u32), dimensions (u32), scene
//! tag (u64), payload length (u64), payload, FNV-1a 64 checksum of all bytes before it. A
//! truncated or corrupt file is rejected with the reason; files are written atomically
//! (temporary file, sync, rename), so a kill leaves the previous checkpoint whole.

use crate::components::*;
use crate::config::{RunStatus, SimClock};
use crate::energy::{EnergyBudget, EnergySeries, energy_columns};
use crate::inflow::{FlowCount, InNozzle, InflowCheckpoint, Inflows};
use crate::output::{OutputPlan, OutputState, probe_columns};
use crate::probes::ProbeSet;
use crate::simulation::{SimError, Simulation};
use crate::soil::PlasticStrain;
use crate::watchdog::WatchdogState;
use bevy_ecs::prelude::{Entity, With};
use std::path::{Path, PathBuf};
use terrasph_core::{StepLimit, SymTensor, Vector};
use terrasph_io::{CsvSeries, Formats, OutputDir, OutputError};

/// First bytes of every checkpoint file.
pub const MAGIC: [u8; 8] = *b"TSPHCKPT";
/// Version of the layout; bumped on any change.
pub const FORMAT_VERSION: u32 = 3;
const HEADER: usize = 8 + 4 + 4 + 8 + 8;

/// Why a checkpoint could not be used.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// No checkpoint file in the folder.
    #[error("no checkpoint in {} (was the run started with --checkpoint-every?)", path.display())]
    NotFound {
        /// The folder searched.
        path: PathBuf,
    },
    /// The file could not be read.
    #[error("cannot read checkpoint {}: {error}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// OS error.
        error: std::io::Error,
    },
    /// The file is truncated, corrupt or of another version.
    #[error("checkpoint {} is unusable: {reason}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The checkpoint belongs to another scene.
    #[error("checkpoint {} does not match the scene: {reason}", path.display())]
    Mismatch {
        /// The file.
        path: PathBuf,
        /// What differs.
        reason: String,
    },
}

/// One particle's whole state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleRecord<V: Vector> {
    /// Particle id.
    pub id: u64,
    /// Material.
    pub material: u16,
    /// Position xⁿ \[m\].
    pub x: V,
    /// Initial position \[m\].
    pub x0: V,
    /// Velocity vⁿ \[m/s\].
    pub v: V,
    /// Half-step velocity v^{n−½} \[m/s\].
    pub vh: V,
    /// Acceleration \[m/s²\].
    pub a: V,
    /// Mass \[kg\] (\[kg/m\] in 2D).
    pub mass: f64,
    /// Density ρⁿ \[kg/m³\].
    pub rho: f64,
    /// Half-step density ρ^{n−½} \[kg/m³\].
    pub rho_half: f64,
    /// Density rate \[kg/m³/s\].
    pub drho: f64,
    /// Pressure \[Pa\].
    pub p: f64,
    /// Deviatoric stress \[Pa\].
    pub stress: SymTensor,
    /// Equivalent plastic strain (soil only).
    pub plastic: Option<f64>,
}

/// The state of a run at a step boundary.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint<V: Vector> {
    /// Identifies the scene (a hash of the scenario text).
    pub scene_tag: u64,
    /// The clock.
    pub clock: CheckpointClock,
    /// Next frame time \[s\].
    pub next_frame: f64,
    /// Next probe time \[s\].
    pub next_probe: f64,
    /// Frames written.
    pub frames_written: u64,
    /// Rows in `probes.csv`.
    pub probe_rows: u64,
    /// Rows in `energy.csv`.
    pub energy_rows: u64,
    /// Time of the last `energy.csv` row \[s\].
    pub energy_last: f64,
    /// The latest probe row.
    pub last_probe_row: Vec<f64>,
    /// The energy budget.
    pub energy: EnergyBudget,
    /// The watchdog state.
    pub watchdog: WatchdogState,
    /// The checkpoint interval the run was started with \[s\] (for `--resume`).
    pub checkpoint_every: Option<f64>,
    /// The inflows' and outlets' state (None: the scene has none).
    pub inflow: Option<InflowCheckpoint>,
    /// The plugins' per-particle values ([`crate::checkpoint_fields`]): (name, one value per
    /// particle in the order of `particles`, NaN where a particle has none).
    pub plugin_fields: Vec<(String, Vec<f64>)>,
    /// Every particle, sorted by id.
    pub particles: Vec<ParticleRecord<V>>,
    /// With a Verlet skin: each particle's position at the last build of the neighbour grid
    /// \[m\], in the order of `particles` (see [`crate::skin`]); `None` without a skin.
    pub neighbour_reference: Option<Vec<V>>,
}

/// The clock fields a checkpoint keeps (the end time comes from the scene).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CheckpointClock {
    /// tⁿ \[s\].
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Δt of the last step \[s\].
    pub dt: f64,
    /// Δt_{n−1} \[s\].
    pub dt_prev: f64,
    /// Smallest Δt and its limit.
    pub dt_min: Option<(f64, StepLimit)>,
    /// Largest Δt and its limit.
    pub dt_largest: Option<(f64, StepLimit)>,
    /// Limit of the last step.
    pub last_limit: Option<StepLimit>,
}

/// FNV-1a, 64 bit.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn limit_code(l: StepLimit) -> u8 {
    match l {
        StepLimit::Cfl => 0,
        StepLimit::Force => 1,
        StepLimit::Viscous => 2,
        StepLimit::Drag => 3,
        StepLimit::Max => 4,
        StepLimit::Fixed => 5,
        StepLimit::EndTime => 6,
    }
}

fn limit_of(c: u8) -> Option<StepLimit> {
    Some(match c {
        0 => StepLimit::Cfl,
        1 => StepLimit::Force,
        2 => StepLimit::Viscous,
        3 => StepLimit::Drag,
        4 => StepLimit::Max,
        5 => StepLimit::Fixed,
        6 => StepLimit::EndTime,
        _ => return None,
    })
}

struct Writer(Vec<u8>);

impl Writer {
    fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    fn u16(&mut self, v: u16) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn vec<V: Vector>(&mut self, v: V) {
        for a in 0..V::DIM {
            self.f64(v.get(a));
        }
    }
    fn opt_f64(&mut self, v: Option<f64>) {
        self.u8(v.is_some() as u8);
        self.f64(v.unwrap_or(0.0));
    }
    fn opt_limited(&mut self, v: Option<(f64, StepLimit)>) {
        self.u8(v.is_some() as u8);
        self.f64(v.map_or(0.0, |p| p.0));
        self.u8(v.map_or(0, |p| limit_code(p.1)));
    }
}

impl Writer {
    fn count(&mut self, c: &FlowCount) {
        self.u64(c.particles);
        self.f64(c.mass);
        self.f64(c.energy);
    }
    fn inflow(&mut self, f: &InflowCheckpoint) {
        self.u64(f.next_id);
        self.u64(f.nozzles.len() as u64);
        for (offset, active, emitted, released, work) in &f.nozzles {
            self.f64(*offset);
            self.u8(*active as u8);
            self.count(emitted);
            self.count(released);
            self.f64(*work);
        }
        for list in [&f.reservoirs, &f.outlets] {
            self.u64(list.len() as u64);
            for c in list {
                self.count(c);
            }
        }
        self.u64(f.buffer.len() as u64);
        for (id, k) in &f.buffer {
            self.u64(*id);
            self.u16(*k);
        }
        self.u64(f.series_rows);
        self.f64(f.series_next);
    }
}

struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        if self.buf.len() - self.pos < n {
            return Err(format!("the payload ends early (at byte {} of {})", self.pos, self.buf.len()));
        }
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u16(&mut self) -> Result<u16, String> {
        Ok(u16::from_le_bytes(self.take(2)?.try_into().map_err(|_| "u16")?))
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().map_err(|_| "u32")?))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().map_err(|_| "u64")?))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().map_err(|_| "f64")?))
    }
    fn vec<V: Vector>(&mut self) -> Result<V, String> {
        let mut v = V::ZERO;
        for a in 0..V::DIM {
            v.set(a, self.f64()?);
        }
        Ok(v)
    }
    fn flag(&mut self) -> Result<bool, String> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("bad flag byte {b} at byte {}", self.pos - 1)),
        }
    }
    fn opt_f64(&mut self) -> Result<Option<f64>, String> {
        let some = self.flag()?;
        let v = self.f64()?;
        Ok(some.then_some(v))
    }
    fn limit(&mut self) -> Result<StepLimit, String> {
        let c = self.u8()?;
        limit_of(c).ok_or_else(|| format!("unknown step limit code {c}"))
    }
    fn count(&mut self) -> Result<FlowCount, String> {
        Ok(FlowCount { particles: self.u64()?, mass: self.f64()?, energy: self.f64()? })
    }
    /// A list length, refused when it cannot fit the bytes left (`each` bytes per entry).
    fn len(&mut self, each: usize) -> Result<usize, String> {
        let n = self.u64()?;
        if n.checked_mul(each as u64).is_none_or(|b| b > (self.buf.len() - self.pos) as u64) {
            return Err(format!(
                "a list of {n} entries cannot fit the {} bytes left",
                self.buf.len() - self.pos
            ));
        }
        Ok(n as usize)
    }
    fn inflow(&mut self) -> Result<InflowCheckpoint, String> {
        let next_id = self.u64()?;
        let n = self.len(8 + 1 + 24 + 24 + 8)?;
        let mut nozzles = Vec::with_capacity(n);
        for _ in 0..n {
            nozzles.push((self.f64()?, self.flag()?, self.count()?, self.count()?, self.f64()?));
        }
        let n = self.len(24)?;
        let reservoirs = (0..n).map(|_| self.count()).collect::<Result<Vec<_>, _>>()?;
        let n = self.len(24)?;
        let outlets = (0..n).map(|_| self.count()).collect::<Result<Vec<_>, _>>()?;
        let n = self.len(10)?;
        let mut buffer = Vec::with_capacity(n);
        for _ in 0..n {
            buffer.push((self.u64()?, self.u16()?));
        }
        Ok(InflowCheckpoint {
            next_id,
            nozzles,
            reservoirs,
            outlets,
            buffer,
            series_rows: self.u64()?,
            series_next: self.f64()?,
        })
    }
    fn opt_limited(&mut self) -> Result<Option<(f64, StepLimit)>, String> {
        let some = self.flag()?;
        let v = self.f64()?;
        let l = self.limit()?;
        Ok(some.then_some((v, l)))
    }
}

impl<V: Vector> Checkpoint<V> {
    /// The file's bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer(Vec::with_capacity(HEADER + 64 + self.particles.len() * (26 * 8)));
        let c = &self.clock;
        w.f64(c.time);
        w.u64(c.step);
        w.f64(c.dt);
        w.f64(c.dt_prev);
        w.opt_limited(c.dt_min);
        w.opt_limited(c.dt_largest);
        w.u8(c.last_limit.is_some() as u8);
        w.u8(c.last_limit.map_or(0, limit_code));
        w.f64(self.next_frame);
        w.f64(self.next_probe);
        w.u64(self.frames_written);
        w.u64(self.probe_rows);
        w.u64(self.energy_rows);
        w.f64(self.energy_last);
        w.u64(self.last_probe_row.len() as u64);
        for &v in &self.last_probe_row {
            w.f64(v);
        }
        let e = &self.energy;
        for v in [e.initial, e.kinetic, e.potential, e.elastic, e.brought_in, e.taken_out, e.scale] {
            w.f64(v);
        }
        w.opt_f64(self.watchdog.dt_first);
        w.opt_f64(self.checkpoint_every);
        w.u8(self.inflow.is_some() as u8);
        if let Some(f) = &self.inflow {
            w.inflow(f);
        }
        w.u64(self.plugin_fields.len() as u64);
        for (name, values) in &self.plugin_fields {
            w.u64(name.len() as u64);
            w.0.extend_from_slice(name.as_bytes());
            w.u64(values.len() as u64);
            for &v in values {
                w.f64(v);
            }
        }
        w.u8(self.neighbour_reference.is_some() as u8);
        w.u64(self.particles.len() as u64);
        for p in &self.particles {
            w.u64(p.id);
            w.u16(p.material);
            for v in [p.x, p.x0, p.v, p.vh, p.a] {
                w.vec(v);
            }
            for v in [p.mass, p.rho, p.rho_half, p.drho, p.p] {
                w.f64(v);
            }
            for v in p.stress.to_array() {
                w.f64(v);
            }
            w.opt_f64(p.plastic);
        }
        for &x in self.neighbour_reference.iter().flatten() {
            w.vec(x);
        }
        let payload = w.0;
        let mut out = Vec::with_capacity(HEADER + payload.len() + 8);
        out.extend_from_slice(&MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(V::DIM as u32).to_le_bytes());
        out.extend_from_slice(&self.scene_tag.to_le_bytes());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&payload);
        let sum = fnv1a(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        out
    }

    /// Parses a file's bytes; the error says what is wrong.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, String> {
        if bytes.len() < HEADER + 8 {
            return Err(format!(
                "the file is truncated ({} bytes, the header alone is {HEADER})",
                bytes.len()
            ));
        }
        if bytes[..8] != MAGIC {
            return Err("not a terrasph checkpoint (bad magic bytes)".into());
        }
        let mut h = Reader { buf: &bytes[..HEADER], pos: 8 };
        let version = h.u32()?;
        if version != FORMAT_VERSION {
            return Err(format!("format version {version}; this terrasph reads version {FORMAT_VERSION}"));
        }
        let dim = h.u32()?;
        if dim as usize != V::DIM {
            return Err(format!("it is a {dim}D checkpoint; the scene is {}D", V::DIM));
        }
        let scene_tag = h.u64()?;
        let len = h.u64()?;
        let expected = (HEADER as u64).checked_add(len).and_then(|n| n.checked_add(8));
        if expected != Some(bytes.len() as u64) {
            return Err(format!(
                "the file is truncated or padded: {} bytes, the header announces {}",
                bytes.len(),
                expected.map_or_else(|| "an impossible length".to_string(), |n| n.to_string())
            ));
        }
        let body_end = bytes.len() - 8;
        let stored = u64::from_le_bytes(bytes[body_end..].try_into().map_err(|_| "checksum")?);
        if fnv1a(&bytes[..body_end]) != stored {
            return Err("the checksum does not match (the file is corrupt)".into());
        }
        let mut r = Reader { buf: &bytes[HEADER..body_end], pos: 0 };
        let clock = CheckpointClock {
            time: r.f64()?,
            step: r.u64()?,
            dt: r.f64()?,
            dt_prev: r.f64()?,
            dt_min: r.opt_limited()?,
            dt_largest: r.opt_limited()?,
            last_limit: {
                let some = r.flag()?;
                let l = r.limit()?;
                some.then_some(l)
            },
        };
        let next_frame = r.f64()?;
        let next_probe = r.f64()?;
        let frames_written = r.u64()?;
        let probe_rows = r.u64()?;
        let energy_rows = r.u64()?;
        let energy_last = r.f64()?;
        let n_row = r.u64()?;
        if n_row > (body_end as u64) / 8 {
            return Err(format!("a probe row of {n_row} values cannot fit"));
        }
        let last_probe_row = (0..n_row).map(|_| r.f64()).collect::<Result<Vec<_>, _>>()?;
        let mut e = [0.0; 7];
        for v in &mut e {
            *v = r.f64()?;
        }
        let energy = EnergyBudget {
            initial: e[0],
            kinetic: e[1],
            potential: e[2],
            elastic: e[3],
            brought_in: e[4],
            taken_out: e[5],
            scale: e[6],
        };
        let watchdog = WatchdogState { dt_first: r.opt_f64()? };
        let checkpoint_every = r.opt_f64()?;
        let inflow = if r.flag()? { Some(r.inflow()?) } else { None };
        let n_fields = r.len(16)?;
        let mut plugin_fields = Vec::with_capacity(n_fields);
        for _ in 0..n_fields {
            let len = r.len(1)?;
            let name = String::from_utf8(r.take(len)?.to_vec())
                .map_err(|_| "a plugin field's name is not UTF-8".to_string())?;
            let n = r.len(8)?;
            let values = (0..n).map(|_| r.f64()).collect::<Result<Vec<_>, _>>()?;
            plugin_fields.push((name, values));
        }
        let has_reference = r.flag()?;
        let n = r.u64()?;
        let per =
            (8 + 2 + 5 * V::DIM * 8 + 5 * 8 + 6 * 8 + 9 + if has_reference { V::DIM * 8 } else { 0 }) as u64;
        if n.checked_mul(per) != Some((r.buf.len() - r.pos) as u64) {
            return Err(format!("{n} particles do not fit the {} bytes left", r.buf.len() - r.pos));
        }
        let mut particles = Vec::with_capacity(n as usize);
        for _ in 0..n {
            let id = r.u64()?;
            let material = r.u16()?;
            let (x, x0, v, vh, a) = (r.vec()?, r.vec()?, r.vec()?, r.vec()?, r.vec()?);
            let (mass, rho, rho_half, drho, p) = (r.f64()?, r.f64()?, r.f64()?, r.f64()?, r.f64()?);
            let mut s = [0.0; 6];
            for v in &mut s {
                *v = r.f64()?;
            }
            let stress = SymTensor { xx: s[0], yy: s[1], zz: s[2], xy: s[3], yz: s[4], xz: s[5] };
            let plastic = r.opt_f64()?;
            particles.push(ParticleRecord {
                id,
                material,
                x,
                x0,
                v,
                vh,
                a,
                mass,
                rho,
                rho_half,
                drho,
                p,
                stress,
                plastic,
            });
        }
        let neighbour_reference =
            if has_reference { Some((0..n).map(|_| r.vec()).collect::<Result<Vec<V>, _>>()?) } else { None };
        Ok(Checkpoint {
            scene_tag,
            clock,
            next_frame,
            next_probe,
            frames_written,
            probe_rows,
            energy_rows,
            energy_last,
            last_probe_row,
            energy,
            watchdog,
            checkpoint_every,
            inflow,
            plugin_fields,
            particles,
            neighbour_reference,
        })
    }
}

impl<V: Vector> Simulation<V> {
    /// The state now, at a step boundary, as a checkpoint. Flushes the time series first,
    /// so the rows it counts are on disk.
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
        let mut q = self.world.query::<(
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
        )>();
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
        let plugin_fields = crate::checkpoint_fields::save(&self.world, &entities);
        // The skin's reference, when it covers exactly these particles (else the resumed run
        // rebuilds at its first step, as this one would).
        let neighbour_reference = self
            .world
            .resource::<crate::cache::ParticleCache<V>>()
            .skin
            .reference_by_id()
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
                .query::<(&ParticleId, &InNozzle)>()
                .iter(&self.world)
                .map(|(id, k)| (id.0, k.0))
                .collect();
            buffer.sort_unstable();
            let mut f = self.world.resource::<Inflows<V>>().checkpoint();
            f.buffer = buffer;
            if let Some(mut series) = self.world.get_resource_mut::<crate::inflow::series::FlowSeries>() {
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
            plugin_fields,
            particles,
            neighbour_reference,
        })
    }

    /// Puts the state of `c` into this simulation, which must be built from the same
    /// scene. The error says what does not match.
    pub fn restore(&mut self, c: &Checkpoint<V>) -> Result<(), String> {
        self.restore_inflow(c)?;
        let n = self.world.query::<&ParticleId>().iter(&self.world).count();
        if n != c.particles.len() {
            return Err(format!("it holds {} particles, the scene has {n}", c.particles.len()));
        }
        if c.particles.windows(2).any(|w| w[0].id >= w[1].id) {
            return Err("its particle ids are not sorted and unique".into());
        }
        if c.neighbour_reference.as_ref().is_some_and(|r| r.len() != c.particles.len()) {
            return Err("its neighbour-grid reference does not hold one position per particle".into());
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
                return Err(format!("particle {} of the scene is not in it", id.0));
            };
            let r = &c.particles[k];
            if r.material != m.0 {
                return Err(format!(
                    "particle {} has material {} in it, {} in the scene",
                    r.id, r.material, m.0
                ));
            }
            match (eps, r.plastic) {
                (Some(mut e), Some(v)) => e.0 = v,
                (None, None) => {}
                _ => return Err(format!("particle {} is soil in one and not in the other", r.id)),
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
        crate::checkpoint_fields::restore(&mut self.world, &entities, &c.plugin_fields)?;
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
        {
            // The neighbour grid of the interrupted run: sorted by its reference at the next
            // build (or rebuilt from the current positions when there is none).
            let mut cache = self.world.resource_mut::<crate::cache::ParticleCache<V>>();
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
        Ok(())
    }

    /// Every particle's entity, sorted by particle id (the order of a checkpoint's particles).
    fn entities_by_id(&mut self) -> Vec<Entity> {
        let mut v: Vec<(u64, Entity)> =
            self.world.query::<(&ParticleId, Entity)>().iter(&self.world).map(|(id, e)| (id.0, e)).collect();
        v.sort_unstable_by_key(|p| p.0);
        v.into_iter().map(|p| p.1).collect()
    }

    /// With inflows or outlets: makes the particles those of `c` (despawns the ones removed
    /// before it, spawns the ones born before it, marks the nozzles' buffers) and puts back
    /// the emitters' state.
    fn restore_inflow(&mut self, c: &Checkpoint<V>) -> Result<(), String> {
        let has = self.world.contains_resource::<Inflows<V>>();
        let Some(f) = &c.inflow else {
            return if has {
                Err("it has no inflow state, the scene has inflows or outlets".into())
            } else {
                Ok(())
            };
        };
        if !has {
            return Err("it has inflow state, the scene has no inflows or outlets".into());
        }
        self.world.resource_mut::<Inflows<V>>().restore(f)?;
        if c.particles.windows(2).any(|w| w[0].id >= w[1].id) {
            return Err("its particle ids are not sorted and unique".into());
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
                return Err(format!("its nozzle buffer names particle {id}, which it does not hold"));
            };
            self.world.entity_mut(e).insert(InNozzle(*k));
        }
        self.world
            .insert_resource(crate::inflow::series::FlowSeries { csv: None, next_sample: f.series_next });
        Ok(())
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
            crate::inflow::series::reopen_flow_series::<V>(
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

/// The checkpoints of a run: `<output>/checkpoints/checkpoint_<step>.bin`, the newest
/// [`CheckpointDir::KEEP`] kept.
#[derive(Clone, Debug)]
pub struct CheckpointDir {
    root: PathBuf,
}

impl CheckpointDir {
    /// Checkpoints kept (the newest, and one older in case the newest is damaged).
    pub const KEEP: usize = 2;

    /// The checkpoint folder of the output folder `out`.
    pub fn new(out: &Path) -> Self {
        CheckpointDir { root: out.join("checkpoints") }
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.root
    }

    /// Checkpoint files, oldest first, with their step.
    pub fn list(&self) -> Vec<(u64, PathBuf)> {
        let Ok(entries) = std::fs::read_dir(&self.root) else { return Vec::new() };
        let mut v: Vec<(u64, PathBuf)> = entries
            .filter_map(|e| e.ok())
            .filter_map(|e| {
                let name = e.file_name().to_str()?.to_string();
                let step = name.strip_prefix("checkpoint_")?.strip_suffix(".bin")?.parse().ok()?;
                Some((step, e.path()))
            })
            .collect();
        v.sort();
        v
    }

    /// Writes `c` atomically, then removes all but the newest [`Self::KEEP`].
    pub fn write<V: Vector>(&self, c: &Checkpoint<V>) -> Result<PathBuf, OutputError> {
        std::fs::create_dir_all(&self.root)
            .map_err(|error| OutputError::CreateDir { path: self.root.clone(), error })?;
        let path = self.root.join(format!("checkpoint_{:012}.bin", c.clock.step));
        terrasph_io::atomic_write(&path, &c.to_bytes())?;
        let all = self.list();
        for (_, old) in all.iter().take(all.len().saturating_sub(Self::KEEP)) {
            if let Err(e) = std::fs::remove_file(old) {
                tracing::warn!("cannot remove old checkpoint {}: {e}", old.display());
            }
        }
        Ok(path)
    }

    /// The newest checkpoint file.
    pub fn newest(&self) -> Result<PathBuf, CheckpointError> {
        self.list().pop().map(|(_, p)| p).ok_or_else(|| CheckpointError::NotFound { path: self.root.clone() })
    }

    /// Reads and checks a checkpoint file.
    pub fn load<V: Vector>(path: &Path) -> Result<Checkpoint<V>, CheckpointError> {
        let bytes =
            std::fs::read(path).map_err(|error| CheckpointError::Read { path: path.to_path_buf(), error })?;
        Checkpoint::from_bytes(&bytes)
            .map_err(|reason| CheckpointError::Corrupt { path: path.to_path_buf(), reason })
    }
}
