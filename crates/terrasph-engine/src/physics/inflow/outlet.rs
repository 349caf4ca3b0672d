//! Declared outlets: boxes where particles leave the run.

use super::FlowCount;
use terrasph_core::Vector;

/// An outlet as a scene declares it (part of [`crate::Scene::outlets`]).
#[derive(Clone, Debug, PartialEq)]
pub struct OutletSpec<V: Vector> {
    /// Name (columns of `inflow_outflow.csv`).
    pub name: String,
    /// Lower corner \[m\].
    pub min: V,
    /// Upper corner \[m\].
    pub max: V,
}

/// An outlet at run time: its box and what it has removed.
#[derive(Clone, Debug, PartialEq)]
pub struct Outlet<V: Vector> {
    /// Name.
    pub name: String,
    /// Lower corner \[m\].
    pub min: V,
    /// Upper corner \[m\].
    pub max: V,
    /// Particles removed so far (energy: kinetic + stored + potential from their birth).
    pub removed: FlowCount,
}

impl<V: Vector> Outlet<V> {
    /// The run-time outlet of `spec`.
    pub fn new(spec: &OutletSpec<V>) -> Self {
        Outlet { name: spec.name.clone(), min: spec.min, max: spec.max, removed: FlowCount::default() }
    }
    /// Whether `x` lies in the box (bounds included).
    pub fn contains(&self, x: V) -> bool {
        (0..V::DIM).all(|a| x.get(a) >= self.min.get(a) && x.get(a) <= self.max.get(a))
    }
}
