//! In-memory snapshot of all particles, as handed to the writers.

/// Values of one field, one entry per particle.
#[derive(Debug, Clone, PartialEq)]
pub enum FieldData {
    /// One number per particle.
    Scalar(Vec<f64>),
    /// A 3-vector per particle (in 2D the third component is ignored in CSV).
    Vector(Vec<[f64; 3]>),
    /// One integer per particle (written as Int64 in VTU).
    Int(Vec<i64>),
    /// Six components xx, yy, zz, xy, yz, xz of a symmetric tensor
    /// (ParaView's symmetric tensor order).
    SymTensor(Vec<[f64; 6]>),
}

impl FieldData {
    /// Number of particles (entries).
    pub fn len(&self) -> usize {
        match self {
            FieldData::Scalar(v) => v.len(),
            FieldData::Vector(v) => v.len(),
            FieldData::Int(v) => v.len(),
            FieldData::SymTensor(v) => v.len(),
        }
    }

    /// `true` if there are no entries.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of components per particle as stored in VTU (1, 3 or 6).
    pub fn components(&self) -> usize {
        match self {
            FieldData::Scalar(_) | FieldData::Int(_) => 1,
            FieldData::Vector(_) => 3,
            FieldData::SymTensor(_) => 6,
        }
    }
}

/// One named per-particle field with its unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// Field name, e.g. `velocity`, `density`, `pressure`, `stress`.
    pub name: String,
    /// SI unit, e.g. `m/s`, `kg/m^3`, `Pa` (empty or `-` if dimensionless).
    pub unit: String,
    /// The values.
    pub data: FieldData,
}

impl Field {
    /// Builds a field from its parts.
    pub fn new(name: impl Into<String>, unit: impl Into<String>, data: FieldData) -> Self {
        Field { name: name.into(), unit: unit.into(), data }
    }
}

/// A snapshot of all particles at one time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frame {
    /// Frame number, 0, 1, 2, ...; names the files (`frame_000012`).
    pub index: usize,
    /// Solver step.
    pub step: u64,
    /// Simulated time \[s\].
    pub time: f64,
    /// 2 or 3: number of position/vector components written to CSV
    /// (VTU always gets 3).
    pub dim: usize,
    /// Persistent particle id.
    pub ids: Vec<u64>,
    /// Phase index into `phase_names`.
    pub phase: Vec<u16>,
    /// Phase names, e.g. `["water", "soil", "wall"]`.
    pub phase_names: Vec<String>,
    /// Particle positions \[m\].
    pub positions: Vec<[f64; 3]>,
    /// Further per-particle fields, e.g. velocity (Vector, `m/s`),
    /// density (Scalar, `kg/m^3`), pressure (Scalar, `Pa`).
    pub fields: Vec<Field>,
}

impl Frame {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// `true` if the frame has no particles.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// The field called `name`, if any.
    pub fn field(&self, name: &str) -> Option<&Field> {
        self.fields.iter().find(|f| f.name == name)
    }

    /// Checks that the frame is consistent: `dim` is 2 or 3, all per-particle
    /// arrays have the same length, phase indices are valid, and field names
    /// are non-empty, unique and not `id`/`phase`. Returns the reason if not.
    pub fn validate(&self) -> Result<(), String> {
        if self.dim != 2 && self.dim != 3 {
            return Err(format!("frame dim must be 2 or 3, got {}", self.dim));
        }
        let n = self.ids.len();
        if self.positions.len() != n {
            return Err(format!("{} positions but {n} particle ids", self.positions.len()));
        }
        if self.phase.len() != n {
            return Err(format!("{} phases but {n} particle ids", self.phase.len()));
        }
        if let Some(&p) = self.phase.iter().find(|&&p| p as usize >= self.phase_names.len()) {
            return Err(format!(
                "phase index {p} has no name (phase_names has {} entries)",
                self.phase_names.len()
            ));
        }
        for (i, f) in self.fields.iter().enumerate() {
            if f.name.is_empty() || f.name == "id" || f.name == "phase" {
                return Err(format!("invalid field name {:?}", f.name));
            }
            if self.fields[..i].iter().any(|g| g.name == f.name) {
                return Err(format!("duplicate field name {:?}", f.name));
            }
            if f.data.len() != n {
                return Err(format!(
                    "field {:?} has {} values but the frame has {n} particles",
                    f.name,
                    f.data.len()
                ));
            }
        }
        Ok(())
    }
}
