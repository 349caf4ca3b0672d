//! Extension points of the output stage: fields a plugin adds to every frame (so they reach
//! VTU and CSV), and sinks that see every frame written (e.g. the PNG renderer of the CLI).
//!
//! ```
//! use terrasph_engine::output_hooks::{add_frame_field, add_frame_sink};
//! use terrasph_io::FieldData;
//! # let mut world = bevy_ecs::world::World::new();
//! // A constant scalar per particle, written as `marker` (unit `-`).
//! add_frame_field(&mut world, "marker", "-", |_world, entities| FieldData::Scalar(vec![1.0; entities.len()]));
//! // Count frames as they are written.
//! add_frame_sink(&mut world, |frame| {
//!     assert!(frame.field("marker").is_some());
//!     Ok(())
//! });
//! ```

use bevy_ecs::prelude::*;
use terrasph_io::{FieldData, Frame, OutputError};

/// Computes one field's values for the particles `entities`, in the frame's (id) order.
pub type FieldFn = Box<dyn Fn(&mut World, &[Entity]) -> FieldData + Send + Sync>;

/// Receives every frame after it is written; an error stops the run.
pub type SinkFn = Box<dyn FnMut(&Frame) -> Result<(), OutputError> + Send + Sync>;

/// Fields plugins add to every frame: (name, unit, values).
#[derive(Resource, Default)]
pub struct FrameFields {
    /// The fields in registration order.
    pub fields: Vec<(String, String, FieldFn)>,
}

impl std::fmt::Debug for FrameFields {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.fields.iter().map(|(n, u, _)| (n, u))).finish()
    }
}

/// Consumers of written frames.
#[derive(Resource, Default)]
pub struct FrameSinks {
    /// The sinks in registration order.
    pub sinks: Vec<SinkFn>,
}

impl std::fmt::Debug for FrameSinks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "FrameSinks({})", self.sinks.len())
    }
}

/// Add a per-particle field `name` \[`unit`\] to every frame. `values` gets the world and the
/// frame's particles (sorted by id) and returns one value per particle. The name must not
/// clash with a core field (`velocity`, `density`, `pressure`, …): the frame would be
/// rejected when written.
pub fn add_frame_field(
    world: &mut World,
    name: &str,
    unit: &str,
    values: impl Fn(&mut World, &[Entity]) -> FieldData + Send + Sync + 'static,
) {
    world.get_resource_or_insert_with(FrameFields::default).fields.push((
        name.to_string(),
        unit.to_string(),
        Box::new(values),
    ));
}

/// Call `sink` with every frame written (after its files).
pub fn add_frame_sink(
    world: &mut World,
    sink: impl FnMut(&Frame) -> Result<(), OutputError> + Send + Sync + 'static,
) {
    world.get_resource_or_insert_with(FrameSinks::default).sinks.push(Box::new(sink));
}

/// Append the plugins' fields to `frame` (particles `entities`, in frame order).
pub fn append_plugin_fields(world: &mut World, entities: &[Entity], frame: &mut Frame) {
    if !world.contains_resource::<FrameFields>() {
        return;
    }
    world.resource_scope(|world, fields: Mut<FrameFields>| {
        for (name, unit, f) in &fields.fields {
            frame.fields.push(terrasph_io::Field::new(name.clone(), unit.clone(), f(world, entities)));
        }
    });
}

/// Hand `frame` to every sink; the first error is returned.
pub fn run_sinks(world: &mut World, frame: &Frame) -> Result<(), OutputError> {
    match world.get_resource_mut::<FrameSinks>() {
        Some(mut sinks) => sinks.sinks.iter_mut().try_for_each(|s| s(frame)),
        None => Ok(()),
    }
}
