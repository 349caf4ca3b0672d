//! The plugin: parameters, initial temperatures, and what `build` adds.

use crate::systems::{self, HeatColumns, HeatRate, Temperature};
use bevy_ecs::prelude::*;
use terrasph_core::Vector;
use terrasph_engine::sets::{ForcesSet, IntegrateSet, SphSet};
use terrasph_engine::{
    MaterialId, MaterialRegistry, ParticleCache, ParticleId, Position, SimConfig, SphPlugin,
};
use terrasph_io::FieldData;

/// Thermal properties of one material.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Thermal {
    /// Conductivity k \[W/(m K)\].
    pub conductivity: f64,
    /// Specific heat c \[J/(kg K)\].
    pub heat_capacity: f64,
    /// Initial temperature \[K\].
    pub initial: f64,
}

/// A box whose particles start at `temperature` (later regions win).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region<V: Vector> {
    /// Lower corner \[m\].
    pub min: V,
    /// Upper corner \[m\].
    pub max: V,
    /// Initial temperature \[K\].
    pub temperature: f64,
}

/// Heat conduction for the materials named in `materials`; other materials (and walls)
/// neither conduct nor change temperature (adiabatic).
#[derive(Clone, Debug, PartialEq)]
pub struct HeatPlugin<V: Vector> {
    /// (material name, properties).
    pub materials: Vec<(String, Thermal)>,
    /// Initial temperature boxes, applied after each material's `initial`.
    pub regions: Vec<Region<V>>,
}

/// Thermal properties by `MaterialId.0` (None: adiabatic), inserted by the plugin.
#[derive(Resource, Clone, Debug, Default)]
pub struct HeatMaterials {
    /// Properties per material.
    pub by_material: Vec<Option<Thermal>>,
}

/// Problems with a heat set-up, each naming where.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum HeatError {
    /// A property out of range.
    #[error("{path}: {message}")]
    Invalid {
        /// Dotted path, e.g. `materials.water.conductivity`.
        path: String,
        /// What is wrong.
        message: String,
    },
}

impl<V: Vector> HeatPlugin<V> {
    /// Every problem with the parameters (dotted paths relative to the plugin's section).
    pub fn problems(&self) -> Vec<HeatError> {
        let mut out = Vec::new();
        let mut bad =
            |path: String, message: &str| out.push(HeatError::Invalid { path, message: message.into() });
        for (name, t) in &self.materials {
            if !(t.conductivity.is_finite() && t.conductivity >= 0.0) {
                bad(format!("materials.{name}.conductivity"), "must be zero or positive [W/(m K)]");
            }
            if !(t.heat_capacity.is_finite() && t.heat_capacity > 0.0) {
                bad(format!("materials.{name}.heat_capacity"), "must be positive [J/(kg K)]");
            }
            if !t.initial.is_finite() {
                bad(format!("materials.{name}.initial"), "must be a finite temperature [K]");
            }
        }
        for (k, r) in self.regions.iter().enumerate() {
            if (0..V::DIM).any(|a| r.max.get(a) <= r.min.get(a)) {
                bad(format!("regions[{k}]"), "max must exceed min on every axis");
            }
            if !r.temperature.is_finite() {
                bad(format!("regions[{k}].temperature"), "must be a finite temperature [K]");
            }
        }
        out
    }
}

impl<V: Vector> SphPlugin<V> for HeatPlugin<V> {
    fn name(&self) -> &'static str {
        "heat"
    }

    /// The temperature travels with ghosts and migrants, and conduction reads the neighbour
    /// list only.
    fn supports_ranks(&self) -> bool {
        true
    }

    fn build(&self, world: &mut World, schedule: &mut Schedule) {
        // Parameters keyed by MaterialId; names not in the scene are ignored here (the
        // scenario front end reports them with their path).
        let registry = world.resource::<MaterialRegistry>().clone();
        let mut heat = HeatMaterials { by_material: vec![None; registry.entries().len()] };
        for (name, t) in &self.materials {
            if let Some(id) = registry.find(name) {
                heat.by_material[id.0 as usize] = Some(*t);
            }
        }
        // The explicit conduction bound on the step.
        let h = world.resource::<SimConfig<V>>().h;
        let bound = registry
            .entries()
            .iter()
            .zip(&heat.by_material)
            .filter_map(|(m, t)| {
                t.map(|t| crate::conduction::stable_step(t.conductivity, m.rho0, t.heat_capacity, h))
            })
            .fold(f64::INFINITY, f64::min);
        if bound.is_finite() {
            let mut config = world.resource_mut::<SimConfig<V>>();
            config.dt_max = Some(config.dt_max.map_or(bound, |d| d.min(bound)));
        }
        // Components on every particle.
        let mut q = world.query::<(Entity, &MaterialId, &Position<V>)>();
        let initial: Vec<(Entity, f64)> = q
            .iter(world)
            .map(|(e, m, x)| {
                let mut t = heat.by_material.get(m.0 as usize).copied().flatten().map_or(0.0, |t| t.initial);
                for r in &self.regions {
                    if (0..V::DIM).all(|a| x.0.get(a) >= r.min.get(a) && x.0.get(a) <= r.max.get(a)) {
                        t = r.temperature;
                    }
                }
                (e, t)
            })
            .collect();
        for (e, t) in initial {
            world.entity_mut(e).insert((Temperature(t), HeatRate(0.0)));
        }
        world.insert_resource(heat);
        // Particles born later (nozzles, reservoirs, an embedding program's spawns).
        world.add_observer(systems::temperature_at_birth);
        // The temperature carries state across steps: into the checkpoints and, in a run over
        // several ranks, to ghosts and migrants (the rate is recomputed every step before it
        // is used).
        let temperature = terrasph_engine::checkpoint_fields::CheckpointField {
            name: "heat.temperature",
            read: |world, e| world.get::<Temperature>(e).map(|t| t.0),
            write: |world, e, t| {
                world.entity_mut(e).insert(Temperature(t));
            },
        };
        terrasph_engine::checkpoint_fields::add_checkpoint_field(world, temperature);
        terrasph_engine::services::halo_record::add_halo_field(world, temperature);
        // Cache columns.
        let columns = {
            let mut cache = world.resource_mut::<ParticleCache<V>>();
            HeatColumns {
                temperature: cache.columns.add("temperature"),
                rate: cache.columns.add("heat_rate"),
            }
        };
        world.insert_resource(columns);
        // Systems into the stage sets.
        schedule.add_systems(
            systems::fill_temperature_column::<V>
                .in_set(SphSet::Neighbours)
                .after(terrasph_engine::cache::build_cache::<V>),
        );
        schedule.add_systems(systems::heat_conduction::<V>.in_set(ForcesSet::Extra));
        schedule.add_systems(systems::heat_write_back::<V>.in_set(ForcesSet::WriteBack));
        schedule.add_systems(systems::heat_update.in_set(IntegrateSet::Update));
        // The output field.
        terrasph_engine::output_hooks::add_frame_field(world, "temperature", "K", |world, entities| {
            FieldData::Scalar(
                entities.iter().map(|&e| world.get::<Temperature>(e).map_or(f64::NAN, |t| t.0)).collect(),
            )
        });
    }
}

/// (particle id, temperature \[K\]) of every particle, sorted by id.
pub fn temperatures<V: Vector>(world: &mut World) -> Vec<(u64, f64)> {
    let mut q = world.query::<(&ParticleId, &Temperature)>();
    let mut v: Vec<(u64, f64)> = q.iter(world).map(|(id, t)| (id.0, t.0)).collect();
    v.sort_by_key(|p| p.0);
    v
}
