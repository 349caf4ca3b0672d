//! A constant-head reservoir: the free surface of the water in a region is held within dx of a
//! level by adding rows of particles at rest on top of it (in 3D layers, across the region's
//! x–z extent).

use super::FlowCount;
use crate::ground::components::MaterialId;
use crate::ground::error::BuildError;
use terrasph_core::Vector;

/// A reservoir as a scene declares it (part of [`crate::Scene::inflows`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ReservoirSpec<V: Vector> {
    /// Name (columns of `inflow_outflow.csv`).
    pub name: String,
    /// Index into `Scene::materials` (a water material).
    pub material: usize,
    /// Lower corner of the region \[m\].
    pub min: V,
    /// Upper corner of the region \[m\].
    pub max: V,
    /// Level held \[m\] (along y, against gravity).
    pub level: f64,
}

/// A reservoir at run time.
#[derive(Clone, Debug, PartialEq)]
pub struct Reservoir<V: Vector> {
    /// Name.
    pub name: String,
    /// Material of the water added.
    pub material: MaterialId,
    /// Lower corner of the region \[m\].
    pub min: V,
    /// Upper corner of the region \[m\].
    pub max: V,
    /// Level held \[m\].
    pub level: f64,
    /// Spacing dx \[m\].
    pub dx: f64,
    /// Mass of a particle ρ₀ dx² \[kg/m\] (2D), ρ₀ dx³ \[kg\] (3D).
    pub mass: f64,
    /// Reference density ρ₀ \[kg/m³\].
    pub rho0: f64,
    /// Particles added so far.
    pub emitted: FlowCount,
}

impl<V: Vector> Reservoir<V> {
    /// The run-time reservoir of `spec`.
    pub fn new(
        spec: &ReservoirSpec<V>,
        material: MaterialId,
        dx: f64,
        rho0: f64,
    ) -> Result<Self, BuildError> {
        let mass = if V::DIM == 2 { rho0 * dx * dx } else { rho0 * dx * dx * dx };
        Ok(Reservoir {
            name: spec.name.clone(),
            material,
            min: spec.min,
            max: spec.max,
            level: spec.level,
            dx,
            mass,
            rho0,
            emitted: FlowCount::default(),
        })
    }

    /// Whether `x` lies in the region's columns, below the level + 2 dx (where its surface is
    /// looked for).
    pub fn watches(&self, x: V) -> bool {
        x.get(0) >= self.min.get(0)
            && x.get(0) <= self.max.get(0)
            && x.get(1) >= self.min.get(1)
            && x.get(1) <= self.level + 2.0 * self.dx
            && (V::DIM < 3 || (x.get(2) >= self.min.get(2) && x.get(2) <= self.max.get(2)))
    }

    /// Given the highest water particle in the region (`top`, None: empty), the row to add:
    /// its points, at y = top + dx (or the bottom row of an empty region), when the surface
    /// top + dx/2 lies more than dx below the level.
    pub fn refill(&self, top: Option<f64>) -> Vec<V> {
        let dx = self.dx;
        let y = match top {
            Some(t) if t + 0.5 * dx > self.level - dx => return Vec::new(),
            Some(t) => t + dx,
            None => self.min.get(1) + 0.5 * dx,
        };
        let across = |a: usize| ((self.max.get(a) - self.min.get(a)) / dx + 1e-9).floor() as usize;
        let (n, layers) = (across(0), if V::DIM < 3 { 1 } else { across(2) });
        (0..layers * n)
            .map(|k| {
                let mut p = V::ZERO;
                p.set(0, self.min.get(0) + ((k % n) as f64 + 0.5) * dx);
                p.set(1, y);
                if V::DIM == 3 {
                    p.set(2, self.min.get(2) + ((k / n) as f64 + 0.5) * dx);
                }
                p
            })
            .collect()
    }
}
