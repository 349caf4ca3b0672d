//! The material registry: what every particle's [`crate::MaterialId`] points at.
//!
//! The core only knows the properties every SPH material has (reference density, sound
//! speed, artificial viscosity, which particles it interacts with). Model-specific
//! parameters live in the plugins' own resources, keyed by [`MaterialId`]; a plugin adds a
//! new material by pushing an entry here.

use crate::ground::components::MaterialId;
use bevy_ecs::prelude::*;
use terrasph_core::ArtificialViscosity;

/// Properties shared by all materials.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialInfo {
    /// Name from the scenario (e.g. "water", "sand").
    pub name: String,
    /// Phase name written to the output (`water`, `soil`, `wall`, or a plugin's own).
    pub phase: String,
    /// Reference density ρ₀ \[kg/m³\].
    pub rho0: f64,
    /// Reference sound speed c₀ \[m/s\] (Eq. 25 with the docs/physics.md fix, or the soil P-wave speed).
    pub c0: f64,
    /// Artificial viscosity α, β (Eqs. 38–40).
    pub viscosity: ArtificialViscosity,
    /// Kinematic viscosity ν = μ/ρ₀ \[m²/s\], for the time step (Eq. 50).
    pub nu: f64,
    /// Particles interact through the core pair pass only within one group (and with
    /// boundary particles): in the two-phase model water and soil are separate phases
    /// coupled by the seepage plugin, not by the pair pass (Bui et al. 2007, Eqs. 36–37).
    pub group: u8,
    /// Boundary particles (walls) take part in every group's sums and do not move.
    pub boundary: bool,
}

/// All materials of a scene.
#[derive(Resource, Clone, Debug, Default)]
pub struct MaterialRegistry {
    entries: Vec<MaterialInfo>,
}

impl MaterialRegistry {
    /// Register a material; returns its handle.
    pub fn add(&mut self, info: MaterialInfo) -> MaterialId {
        self.entries.push(info);
        MaterialId((self.entries.len() - 1) as u16)
    }
    /// The entry of `id`.
    pub fn get(&self, id: MaterialId) -> &MaterialInfo {
        &self.entries[id.0 as usize]
    }
    /// Mutable entry of `id`.
    pub fn get_mut(&mut self, id: MaterialId) -> &mut MaterialInfo {
        &mut self.entries[id.0 as usize]
    }
    /// Look a material up by name.
    pub fn find(&self, name: &str) -> Option<MaterialId> {
        self.entries.iter().position(|m| m.name == name).map(|i| MaterialId(i as u16))
    }
    /// All entries, indexed by `MaterialId.0`.
    pub fn entries(&self) -> &[MaterialInfo] {
        &self.entries
    }
    /// Distinct phase names in registration order (the output's phase table).
    pub fn phase_names(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        for m in &self.entries {
            if !names.contains(&m.phase) {
                names.push(m.phase.clone());
            }
        }
        names
    }
}
