//! One model's part of scene building: the trait [`ModelSetup`] that each built-in plugin's
//! `setup.rs` implements (`physics/<model>/setup.rs`) and the [`SetupState`] it fills.
//! `Scene::build` (`build/mod.rs`) calls every setup of the list of
//! `physics/models.rs` stage by stage, each stage in list order, and writes nothing into the
//! world until the last check has passed:
//! 1. [`ModelSetup::flow_speeds`] — speeds a material's flow is known to reach (before the
//!    materials are set up: the sound-speed rule reads them);
//! 2. the materials, in scene order (`MaterialModel::setup`, `ground/material_model.rs`), then
//!    the bodies' particles ([`ModelSetup::claims`], [`ModelSetup::spawn`]);
//! 3. [`ModelSetup::check`] — checks of the model's part of the scene against the materials;
//! 4. [`ModelSetup::place`] — what it puts in the scene (wall particles and segments, the
//!    nozzles' buffers), before the domain is chosen from it;
//! 5. [`ModelSetup::finish`] — once the domain is known and every particle has its id;
//! 6. [`ModelSetup::plugins`] — its plugin values, built in list order after the core plugin;
//!    each inserts its own resources in its `SphPlugin::build` (as `crates/terrasph-heat` does).

use crate::ground::components::ParticleBundle;
use crate::ground::error::BuildError;
use crate::ground::material_model::MaterialSetup;
use crate::ground::materials::MaterialRegistry;
use crate::ground::plugin::SphPlugin;
use crate::ground::scene_spec::SceneParts;
use crate::ground::wall_segment::RepulsiveSegment;
use bevy_ecs::prelude::*;
use terrasph_core::Vector;

/// A write into the world, made once every check of the scene has passed.
pub type WorldWrite = Box<dyn FnOnce(&mut World)>;

/// What the setups of a scene have built so far (filled stage by stage).
pub struct SetupState<V: Vector> {
    /// The scene's materials as set up, by scene index (= `MaterialId.0`).
    pub materials: Vec<MaterialSetup>,
    /// The registry: the scene's materials in scene order, then those the setups add (the
    /// wall material last).
    pub registry: MaterialRegistry,
    /// Id of the next particle: the bodies' particles have ids 0.., then the walls'.
    pub next_id: u64,
    /// Every particle and wall point at the start, in id order then the segments' ends \[m\]
    /// (the default domain holds them; a given one must).
    pub points: Vec<V>,
    /// Points a moving wall sweeps over the run, with the wall's index \[m\] (the domain must
    /// hold them).
    pub swept: Vec<(usize, V)>,
    /// Points that only widen the default domain (a nozzle's buffer) \[m\].
    pub extent: Vec<V>,
    /// By particle id: the wall it belongs to (`u16::MAX`: none), for the wall-force probes.
    pub wall_of_id: Vec<u16>,
    /// The repulsive segments, for the wall-force probes.
    pub repulsive: Vec<RepulsiveSegment<V>>,
    /// A plugin's step limit \[s\] (the seepage drag's 0.5/λ), or None.
    pub dt_drag: Option<f64>,
    /// The writes into the world, in order.
    pub writes: Vec<WorldWrite>,
}

impl<V: Vector> std::fmt::Debug for SetupState<V> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SetupState")
            .field("materials", &self.materials.len())
            .field("next_id", &self.next_id)
            .field("points", &self.points.len())
            .field("writes", &self.writes.len())
            .finish()
    }
}

/// One built-in model's part of scene building (module doc: the stages). Every method but
/// [`ModelSetup::plugins`] has a default that does nothing.
pub trait ModelSetup<V: Vector> {
    /// Raise `speeds[m]` (by material index) to a speed the flow of material m is known to
    /// reach \[m/s\].
    fn flow_speeds(&self, _scene: &SceneParts<'_, V>, _speeds: &mut [Option<f64>]) {}
    /// Whether this model spawns the bodies' particles of `material` itself ([`ModelSetup::spawn`]).
    fn claims(&self, _material: &MaterialSetup) -> bool {
        false
    }
    /// The write that spawns the particles of the materials it claims (in scene order), with
    /// its own components; called for every setup, after the unclaimed particles' batch.
    fn spawn(&self, bundles: Vec<ParticleBundle<V>>) -> Option<WorldWrite> {
        (!bundles.is_empty()).then(|| -> WorldWrite {
            Box::new(move |w: &mut World| {
                w.spawn_batch(bundles);
            })
        })
    }
    /// Check its part of the scene against the materials.
    fn check(&mut self, _scene: &SceneParts<'_, V>, _state: &mut SetupState<V>) -> Result<(), BuildError> {
        Ok(())
    }
    /// Put its particles and points into the scene (before the domain is chosen).
    fn place(&mut self, _scene: &SceneParts<'_, V>, _state: &mut SetupState<V>) -> Result<(), BuildError> {
        Ok(())
    }
    /// Last checks, with every particle's id known (`state.next_id`).
    fn finish(&mut self, _scene: &SceneParts<'_, V>, _state: &SetupState<V>) -> Result<(), BuildError> {
        Ok(())
    }
    /// Its plugin values (none when the scene does not need it), each inserting its resources
    /// in its `build`.
    fn plugins(self: Box<Self>, state: &SetupState<V>) -> Vec<Box<dyn SphPlugin<V>>>;
}

/// Extent of `pts` along the unit vector `axis` (max − min; 0 for no point) \[m\].
pub fn extent_along<V: Vector>(pts: impl Iterator<Item = V> + Clone, axis: V) -> f64 {
    let (lo, hi) =
        pts.map(|x| x.dot(axis)).fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
    if hi >= lo { hi - lo } else { 0.0 }
}
