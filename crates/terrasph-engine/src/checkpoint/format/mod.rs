//! The binary layout of a checkpoint file: header, payload, checksum ([`Checkpoint::to_bytes`],
//! [`Checkpoint::from_bytes`]).

use crate::physics::inflow::{FlowCount, InflowCheckpoint};
use crate::physics::seepage::PoreCouplingStats;
use crate::physics::soil::update::CompactionStats;
use crate::services::energy::EnergyBudget;
use crate::services::watchdog::WatchdogState;
use terrasph_core::{StepLimit, SymTensor, Vector};

/// First bytes of every checkpoint file.
pub const MAGIC: [u8; 8] = *b"TSPHCKPT";
/// Version of the layout; bumped on any change.
pub const FORMAT_VERSION: u32 = 4;
const HEADER: usize = 8 + 4 + 4 + 8 + 8;

/// Why a checkpoint's bytes are not a checkpoint this terrasph reads ([`Checkpoint::from_bytes`]).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FormatError {
    /// Shorter than the header and checksum.
    #[error("the file is truncated ({len} bytes, the header alone is {HEADER})")]
    TooShort {
        /// Bytes in the file.
        len: usize,
    },
    /// The first bytes are not [`MAGIC`].
    #[error("not a terrasph checkpoint (bad magic bytes)")]
    BadMagic,
    /// Another version of the layout.
    #[error("format version {found}; this terrasph reads version {FORMAT_VERSION}")]
    Version {
        /// The file's version.
        found: u32,
    },
    /// Written by a run of another dimension.
    #[error("it is a {found}D checkpoint; the scene is {expected}D")]
    Dimension {
        /// The file's dimensions.
        found: u32,
        /// The reader's dimensions.
        expected: usize,
    },
    /// The length does not match the header's payload length.
    #[error(
        "the file is truncated or padded: {len} bytes, the header announces {}",
        announced.map_or_else(|| "an impossible length".to_string(), |n| n.to_string())
    )]
    Length {
        /// Bytes in the file.
        len: usize,
        /// Bytes the header announces (None: more than a u64 holds).
        announced: Option<u64>,
    },
    /// The FNV-1a checksum differs.
    #[error("the checksum does not match (the file is corrupt)")]
    Checksum,
    /// The payload ends inside a value.
    #[error("the payload ends early (at byte {at} of {len})")]
    EndsEarly {
        /// Where the value starts.
        at: usize,
        /// The payload's length.
        len: usize,
    },
    /// A flag byte is neither 0 nor 1.
    #[error("bad flag byte {byte} at byte {at}")]
    Flag {
        /// The byte.
        byte: u8,
        /// Its offset in the payload.
        at: usize,
    },
    /// A step-limit code this terrasph does not know.
    #[error("unknown step limit code {0}")]
    StepLimit(u8),
    /// A list longer than the bytes left.
    #[error("a list of {n} entries cannot fit the {left} bytes left")]
    List {
        /// Entries announced.
        n: u64,
        /// Bytes left.
        left: usize,
    },
    /// A probe row longer than the payload.
    #[error("a probe row of {0} values cannot fit")]
    ProbeRow(u64),
    /// A plugin field's name is not UTF-8.
    #[error("a plugin field's name is not UTF-8")]
    FieldName,
    /// The particle count does not match the bytes left.
    #[error("{n} particles do not fit the {left} bytes left")]
    Particles {
        /// Particles announced.
        n: u64,
        /// Bytes left.
        left: usize,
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
    /// The pore-pressure limiter's record so far (None: the scene has no seepage soil), so that
    /// a resumed run's `summary.json` counts from the start of the run.
    pub pore_coupling: Option<PoreCouplingStats>,
    /// The compaction floor's record so far (None: no soil with a compaction limit).
    pub compaction: Option<CompactionStats>,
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
    fn take(&mut self, n: usize) -> Result<&[u8], FormatError> {
        if self.buf.len() - self.pos < n {
            return Err(FormatError::EndsEarly { at: self.pos, len: self.buf.len() });
        }
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], FormatError> {
        let mut a = [0; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }
    fn u8(&mut self) -> Result<u8, FormatError> {
        Ok(self.take(1)?[0])
    }
    fn u16(&mut self) -> Result<u16, FormatError> {
        Ok(u16::from_le_bytes(self.array::<2>()?))
    }
    fn u32(&mut self) -> Result<u32, FormatError> {
        Ok(u32::from_le_bytes(self.array::<4>()?))
    }
    fn u64(&mut self) -> Result<u64, FormatError> {
        Ok(u64::from_le_bytes(self.array::<8>()?))
    }
    fn f64(&mut self) -> Result<f64, FormatError> {
        Ok(f64::from_le_bytes(self.array::<8>()?))
    }
    fn vec<V: Vector>(&mut self) -> Result<V, FormatError> {
        let mut v = V::ZERO;
        for a in 0..V::DIM {
            v.set(a, self.f64()?);
        }
        Ok(v)
    }
    fn flag(&mut self) -> Result<bool, FormatError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            byte => Err(FormatError::Flag { byte, at: self.pos - 1 }),
        }
    }
    fn opt_f64(&mut self) -> Result<Option<f64>, FormatError> {
        let some = self.flag()?;
        let v = self.f64()?;
        Ok(some.then_some(v))
    }
    fn limit(&mut self) -> Result<StepLimit, FormatError> {
        let c = self.u8()?;
        limit_of(c).ok_or(FormatError::StepLimit(c))
    }
    fn count(&mut self) -> Result<FlowCount, FormatError> {
        Ok(FlowCount { particles: self.u64()?, mass: self.f64()?, energy: self.f64()? })
    }
    /// A list length, refused when it cannot fit the bytes left (`each` bytes per entry).
    fn len(&mut self, each: usize) -> Result<usize, FormatError> {
        let n = self.u64()?;
        if n.checked_mul(each as u64).is_none_or(|b| b > (self.buf.len() - self.pos) as u64) {
            return Err(FormatError::List { n, left: self.buf.len() - self.pos });
        }
        Ok(n as usize)
    }
    fn inflow(&mut self) -> Result<InflowCheckpoint, FormatError> {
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
    fn opt_limited(&mut self) -> Result<Option<(f64, StepLimit)>, FormatError> {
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
        w.u8(self.pore_coupling.is_some() as u8);
        if let Some(s) = &self.pore_coupling {
            w.u64(s.limited_steps);
            w.u64(s.limited_particle_steps);
            w.f64(s.smallest_factor);
            w.f64(s.largest_omega_dt);
        }
        w.u8(self.compaction.is_some() as u8);
        if let Some(s) = &self.compaction {
            w.u64(s.acted_steps);
            w.u64(s.acted_particle_steps);
            w.f64(s.densest);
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
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, FormatError> {
        if bytes.len() < HEADER + 8 {
            return Err(FormatError::TooShort { len: bytes.len() });
        }
        if bytes[..8] != MAGIC {
            return Err(FormatError::BadMagic);
        }
        let mut h = Reader { buf: &bytes[..HEADER], pos: 8 };
        let version = h.u32()?;
        if version != FORMAT_VERSION {
            return Err(FormatError::Version { found: version });
        }
        let dim = h.u32()?;
        if dim as usize != V::DIM {
            return Err(FormatError::Dimension { found: dim, expected: V::DIM });
        }
        let scene_tag = h.u64()?;
        let len = h.u64()?;
        let expected = (HEADER as u64).checked_add(len).and_then(|n| n.checked_add(8));
        if expected != Some(bytes.len() as u64) {
            return Err(FormatError::Length { len: bytes.len(), announced: expected });
        }
        let body_end = bytes.len() - 8;
        let stored = Reader { buf: &bytes[body_end..], pos: 0 }.u64()?;
        if fnv1a(&bytes[..body_end]) != stored {
            return Err(FormatError::Checksum);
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
            return Err(FormatError::ProbeRow(n_row));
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
        let pore_coupling = if r.flag()? {
            Some(PoreCouplingStats {
                limited_steps: r.u64()?,
                limited_particle_steps: r.u64()?,
                smallest_factor: r.f64()?,
                largest_omega_dt: r.f64()?,
            })
        } else {
            None
        };
        let compaction = if r.flag()? {
            Some(CompactionStats { acted_steps: r.u64()?, acted_particle_steps: r.u64()?, densest: r.f64()? })
        } else {
            None
        };
        let n_fields = r.len(16)?;
        let mut plugin_fields = Vec::with_capacity(n_fields);
        for _ in 0..n_fields {
            let len = r.len(1)?;
            let name = String::from_utf8(r.take(len)?.to_vec()).map_err(|_| FormatError::FieldName)?;
            let n = r.len(8)?;
            let values = (0..n).map(|_| r.f64()).collect::<Result<Vec<_>, _>>()?;
            plugin_fields.push((name, values));
        }
        let has_reference = r.flag()?;
        let n = r.u64()?;
        let per =
            (8 + 2 + 5 * V::DIM * 8 + 5 * 8 + 6 * 8 + 9 + if has_reference { V::DIM * 8 } else { 0 }) as u64;
        if n.checked_mul(per) != Some((r.buf.len() - r.pos) as u64) {
            return Err(FormatError::Particles { n, left: r.buf.len() - r.pos });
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
            pore_coupling,
            compaction,
            plugin_fields,
            particles,
            neighbour_reference,
        })
    }
}

#[cfg(test)]
mod tests;
