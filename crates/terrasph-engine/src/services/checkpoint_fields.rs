//! Per-particle values that a plugin keeps across steps (a temperature, a damage variable),
//! saved in checkpoints beside the engine's own components, so that a plugin outside the
//! engine can be resumed bit for bit through the public API.
//!
//! A plugin registers each value once in its `build` with [`add_checkpoint_field`]: a name and
//! two plain functions that read it from a particle and write it back. A checkpoint stores
//! every registered field for every particle (NaN where a particle has none, which a restore
//! skips); a restore requires the checkpoint's fields and the scene's to be the same set, by
//! name, and says which one differs.

use bevy_ecs::prelude::*;

/// Reads a plugin's value of one particle (`None` when it has none).
pub type ReadField = fn(&World, Entity) -> Option<f64>;
/// Writes a plugin's value of one particle back.
pub type WriteField = fn(&mut World, Entity, f64);

/// One registered per-particle value.
#[derive(Clone, Copy, Debug)]
pub struct CheckpointField {
    /// Name in the checkpoint (unique; e.g. `heat.temperature`).
    pub name: &'static str,
    /// Reads the value.
    pub read: ReadField,
    /// Writes it back.
    pub write: WriteField,
}

/// The fields registered by the scene's plugins, in registration order.
#[derive(Resource, Clone, Debug, Default)]
pub struct CheckpointFields(pub Vec<CheckpointField>);

/// Register `field` (a second registration under the same name replaces the first).
pub fn add_checkpoint_field(world: &mut World, field: CheckpointField) {
    let mut fields = world.get_resource_or_insert_with(CheckpointFields::default);
    match fields.0.iter_mut().find(|f| f.name == field.name) {
        Some(f) => *f = field,
        None => fields.0.push(field),
    }
}

/// Why a checkpoint's plugin values do not fit the scene's registered fields.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FieldError {
    /// A field a plugin of the scene registered is not in the checkpoint.
    #[error("it holds no `{0}` values, which a plugin of the scene keeps")]
    Missing(String),
    /// The checkpoint holds a field no plugin of the scene registered.
    #[error("it holds `{0}` values, which no plugin of the scene keeps")]
    Unknown(String),
    /// Not one value per particle.
    #[error("it holds {values} `{name}` values for {particles} particles")]
    Length {
        /// The field.
        name: String,
        /// Values held.
        values: usize,
        /// Particles.
        particles: usize,
    },
}

/// The registered fields' values for `entities` (a checkpoint's particles, in its order):
/// (name, one value per entity, NaN where it has none).
pub fn save(world: &World, entities: &[Entity]) -> Vec<(String, Vec<f64>)> {
    let Some(fields) = world.get_resource::<CheckpointFields>() else { return Vec::new() };
    fields
        .0
        .iter()
        .map(|f| {
            (f.name.to_string(), entities.iter().map(|&e| (f.read)(world, e).unwrap_or(f64::NAN)).collect())
        })
        .collect()
}

/// Writes the saved `values` back to `entities` (in the checkpoint's order); the error says
/// which field is missing on either side or has the wrong length.
pub fn restore(
    world: &mut World,
    entities: &[Entity],
    values: &[(String, Vec<f64>)],
) -> Result<(), FieldError> {
    let fields = world.get_resource::<CheckpointFields>().cloned().unwrap_or_default();
    for f in &fields.0 {
        if !values.iter().any(|(name, _)| name == f.name) {
            return Err(FieldError::Missing(f.name.to_string()));
        }
    }
    for (name, vals) in values {
        let Some(f) = fields.0.iter().find(|f| f.name == name) else {
            return Err(FieldError::Unknown(name.clone()));
        };
        if vals.len() != entities.len() {
            return Err(FieldError::Length {
                name: name.clone(),
                values: vals.len(),
                particles: entities.len(),
            });
        }
        for (&e, &v) in entities.iter().zip(vals) {
            if !v.is_nan() {
                (f.write)(world, e, v);
            }
        }
    }
    Ok(())
}
