//! The seepage plugin's setup: its checks of the scene's seepage part, its resources, the
//! held particles, and its plugin values ([`SeepagePlugin`], which inserts
//! [`SeepageMaterials`], and [`HoldPlugin`]).

use super::{Held, HoldPlugin, SeepageMaterials, SeepagePlugin, SeepageSoil, SeepageSpec};
use crate::ground::components::ParticleId;
use crate::ground::error::BuildError;
use crate::ground::model_setup::{ModelSetup, SetupState};
use crate::ground::plugin::SphPlugin;
use crate::ground::scene_spec::{MaterialSpec, SceneParts};
use bevy_ecs::prelude::*;
use terrasph_core::Vector;

/// The seepage resources of a scene that needs the plugin.
#[derive(Debug)]
pub struct SeepageResources<V: Vector> {
    /// The resource the coupling pass reads.
    pub materials: SeepageMaterials<V>,
    /// The drag's step limit 0.5/λ \[s\], the smallest over the soil–water material pairs.
    pub dt_drag: f64,
}

/// Check `spec`, the seepage part of `scene`; `Some` when the scene has water and seepage soil (the
/// plugin is scheduled only then). Errors: porosity outside (0, 1), non-positive
/// permeability, seepage parameters on a material that is not soil, held particles that do
/// not exist, and particle walls (they mirror one pressure for both phases: use repulsive walls).
pub fn check<V: Vector>(
    scene: &SceneParts<'_, V>,
    spec: &SeepageSpec<V>,
) -> Result<Option<SeepageResources<V>>, BuildError> {
    for (&m, s) in &spec.soil {
        let name = scene.materials.get(m).map_or("?", |x| x.0.as_str());
        if !matches!(scene.materials.get(m), Some((_, MaterialSpec::Soil(_)))) {
            return Err(BuildError::SeepageNotSoil(name.to_string()));
        }
        if !(s.porosity > 0.0 && s.porosity < 1.0) {
            return Err(BuildError::Porosity { material: name.to_string(), value: s.porosity });
        }
        if !(s.permeability > 0.0 && s.permeability.is_finite()) {
            return Err(BuildError::Permeability { material: name.to_string(), value: s.permeability });
        }
    }
    if let Some(&i) = spec.held.iter().find(|&&i| i >= scene.particles.len()) {
        return Err(BuildError::HeldParticle { index: i, particles: scene.particles.len() });
    }
    let waters: Vec<f64> = scene
        .materials
        .iter()
        .filter_map(|(_, m)| match m {
            MaterialSpec::Water(w) => Some(w.density),
            MaterialSpec::Soil(_) | MaterialSpec::Model(_) => None,
        })
        .collect();
    if waters.is_empty() || spec.soil.is_empty() {
        return Ok(None);
    }
    if !scene.particle_walls.is_empty() {
        return Err(BuildError::SeepageParticleWalls);
    }
    let mut soil = vec![None; scene.materials.len()];
    let mut dt_drag = f64::INFINITY;
    for (&m, s) in &spec.soil {
        let grain = scene.materials[m].1.density();
        soil[m] = Some(SeepageSoil { params: *s, grain_density: grain });
        for &rho_w in &waters {
            dt_drag = dt_drag.min(s.drag_time_step(grain, rho_w));
        }
    }
    // wall materials (added after the scene's) are neither soil nor water
    soil.push(None);
    let mut water: Vec<bool> =
        scene.materials.iter().map(|(_, m)| matches!(m, MaterialSpec::Water(_))).collect();
    water.push(false);
    Ok(Some(SeepageResources {
        materials: SeepageMaterials { soil, water, imposed_gradient: spec.imposed_gradient },
        dt_drag,
    }))
}

/// Mark the particles with these indices (= particle ids, bodies are spawned first and in
/// order) as [`Held`].
pub fn insert_held(world: &mut World, held: &[usize]) {
    if held.is_empty() {
        return;
    }
    let set: std::collections::HashSet<u64> = held.iter().map(|&i| i as u64).collect();
    let mut q = world.query::<(Entity, &ParticleId)>();
    let entities: Vec<Entity> = q.iter(world).filter(|(_, id)| set.contains(&id.0)).map(|(e, _)| e).collect();
    for e in entities {
        world.entity_mut(e).insert(Held);
    }
}

/// The seepage plugin's part of scene building (filled by [`ModelSetup::check`]).
#[derive(Debug)]
pub struct SeepageSetup<'a, V: Vector> {
    spec: &'a SeepageSpec<V>,
    resources: Option<SeepageResources<V>>,
}

impl<'a, V: Vector> SeepageSetup<'a, V> {
    /// The setup of the scene's seepage part `spec`.
    pub fn new(spec: &'a SeepageSpec<V>) -> Self {
        SeepageSetup { spec, resources: None }
    }
}

impl<V: Vector> ModelSetup<V> for SeepageSetup<'_, V> {
    /// [`check`]; the drag's step limit into the config; the held particles marked right
    /// after the bodies are spawned.
    fn check(&mut self, scene: &SceneParts<'_, V>, state: &mut SetupState<V>) -> Result<(), BuildError> {
        self.resources = check(scene, self.spec)?;
        state.dt_drag = self.resources.as_ref().map(|s| s.dt_drag);
        let held = self.spec.held.clone();
        state.writes.push(Box::new(move |w: &mut World| insert_held(w, &held)));
        Ok(())
    }

    fn plugins(self: Box<Self>, _state: &SetupState<V>) -> Vec<Box<dyn SphPlugin<V>>> {
        let mut plugins: Vec<Box<dyn SphPlugin<V>>> = Vec::new();
        if let Some(s) = self.resources {
            plugins.push(Box::new(SeepagePlugin { materials: s.materials }));
        }
        if !self.spec.held.is_empty() {
            plugins.push(Box::new(HoldPlugin));
        }
        plugins
    }
}
