//! The inflow plugin's setup: from the scene's `inflows` and `outlets` to the [`Inflows`]
//! resource, which its [`InflowPlugin`] inserts; the jets' speeds for the sound-speed rule and
//! the nozzles' buffers for the default domain. It reads the scene's plain data through a
//! [`SceneParts`], its own inflows and outlets beside it.

use super::{InflowPlugin, InflowSpec, Inflows, Nozzle, Outlet, OutletSpec, Reservoir};
use crate::ground::components::MaterialId;
use crate::ground::config::up_axis;
use crate::ground::error::BuildError;
use crate::ground::model_setup::{ModelSetup, SetupState};
use crate::ground::plugin::SphPlugin;
use crate::ground::scene_spec::{MaterialSpec, SceneParts};
use terrasph_core::Vector;

/// Height of the lowest particle or wall point of the scene along "up" \[m\].
fn lowest<V: Vector>(scene: &SceneParts<'_, V>) -> f64 {
    let up = up_axis(scene.gravity);
    scene
        .particles
        .iter()
        .map(|p| p.x)
        .chain(scene.particle_walls.iter().flat_map(|w| w.points.iter().copied()))
        .chain(scene.repulsive_walls.iter().flat_map(|w| w.segments.iter().flat_map(|s| [s.0, s.1])))
        .map(|x| x.dot(up))
        .fold(f64::INFINITY, f64::min)
}

/// Per material: the largest speed a jet of it reaches, √(V² + 2 g Δz) with Δz the fall from
/// the nozzle's exit to the lowest point of the scene \[m/s\] (energy conservation), or None.
pub fn jet_speeds<V: Vector>(scene: &SceneParts<'_, V>, inflows: &[InflowSpec<V>]) -> Vec<Option<f64>> {
    let up = up_axis(scene.gravity);
    let g = scene.gravity.length();
    let low = lowest(scene);
    let mut v = vec![None; scene.materials.len()];
    for i in inflows {
        if let InflowSpec::Nozzle(n) = i
            && n.material < v.len()
        {
            let fall = if low.is_finite() { (n.position.dot(up) - low).max(0.0) } else { 0.0 };
            let vmax = (n.speed * n.speed + 2.0 * g * fall).sqrt();
            v[n.material] = Some(v[n.material].map_or(vmax, |a: f64| a.max(vmax)));
        }
    }
    v
}

/// The points a nozzle's buffer covers (they widen the default domain) \[m\].
pub fn extent<V: Vector>(scene: &SceneParts<'_, V>, inflows: &[InflowSpec<V>]) -> Vec<V> {
    let h = scene.h;
    inflows
        .iter()
        .filter_map(|i| match i {
            InflowSpec::Nozzle(n) => Nozzle::new(n, MaterialId(0), scene.dx, h, 1.0, 0.0).ok(),
            InflowSpec::Reservoir(_) => None,
        })
        .flat_map(|n| n.extent())
        .collect()
}

/// The [`Inflows`] resource of a scene with these `inflows` and `outlets` (None without
/// either); `next_id` is the first id after the scene's particles.
pub fn inflows<V: Vector>(
    scene: &SceneParts<'_, V>,
    inflows: &[InflowSpec<V>],
    outlets: &[OutletSpec<V>],
    next_id: u64,
) -> Result<Option<Inflows<V>>, BuildError> {
    if inflows.is_empty() && outlets.is_empty() {
        return Ok(None);
    }
    let up = up_axis(scene.gravity);
    let low = lowest(scene);
    let water = |m: usize, name: &str| -> Result<f64, BuildError> {
        match scene.materials.get(m) {
            Some((_, MaterialSpec::Water(w))) => Ok(w.density),
            Some((mat, MaterialSpec::Soil(_) | MaterialSpec::Model(_))) => {
                Err(BuildError::InflowSoil { inflow: name.to_string(), material: mat.clone() })
            }
            None => Err(BuildError::InflowMaterial { inflow: name.to_string(), material: m }),
        }
    };
    let mut f =
        Inflows { nozzles: Vec::new(), reservoirs: Vec::new(), outlets: Vec::new(), next_id, dx: scene.dx };
    for i in inflows {
        match i {
            InflowSpec::Nozzle(n) => {
                let rho0 = water(n.material, &n.name)?;
                let fall = if low.is_finite() { (n.position.dot(up) - low).max(0.0) } else { 0.0 };
                let nozzle = Nozzle::new(n, MaterialId(n.material as u16), scene.dx, scene.h, rho0, fall)?;
                f.nozzles.push(nozzle);
            }
            InflowSpec::Reservoir(r) => {
                let rho0 = water(r.material, &r.name)?;
                let res = Reservoir::new(r, MaterialId(r.material as u16), scene.dx, rho0)?;
                f.reservoirs.push(res);
            }
        }
    }
    f.outlets = outlets.iter().map(Outlet::new).collect();
    Ok(Some(f))
}

/// The inflow plugin's part of scene building (filled by [`ModelSetup::finish`]).
#[derive(Debug)]
pub struct InflowSetup<'a, V: Vector> {
    specs: (&'a [InflowSpec<V>], &'a [OutletSpec<V>]),
    inflows: Option<Inflows<V>>,
}

impl<'a, V: Vector> InflowSetup<'a, V> {
    /// The setup of the scene's `inflows` and `outlets`.
    pub fn new(inflows: &'a [InflowSpec<V>], outlets: &'a [OutletSpec<V>]) -> Self {
        InflowSetup { specs: (inflows, outlets), inflows: None }
    }
}

impl<V: Vector> ModelSetup<V> for InflowSetup<'_, V> {
    /// [`jet_speeds`].
    fn flow_speeds(&self, scene: &SceneParts<'_, V>, speeds: &mut [Option<f64>]) {
        for (s, jet) in speeds.iter_mut().zip(jet_speeds(scene, self.specs.0)) {
            if let Some(v) = jet {
                *s = Some(s.map_or(v, |a| a.max(v)));
            }
        }
    }
    /// The nozzles' buffers widen the default domain ([`extent`]).
    fn place(&mut self, scene: &SceneParts<'_, V>, state: &mut SetupState<V>) -> Result<(), BuildError> {
        state.extent.extend(extent(scene, self.specs.0));
        Ok(())
    }
    /// [`inflows`], the new particles' ids after every particle of the scene.
    fn finish(&mut self, scene: &SceneParts<'_, V>, state: &SetupState<V>) -> Result<(), BuildError> {
        self.inflows = inflows(scene, self.specs.0, self.specs.1, state.next_id)?;
        Ok(())
    }
    fn plugins(self: Box<Self>, _state: &SetupState<V>) -> Vec<Box<dyn SphPlugin<V>>> {
        self.inflows.map_or_else(Vec::new, |inflows| -> Vec<Box<dyn SphPlugin<V>>> {
            vec![Box::new(InflowPlugin { inflows })]
        })
    }
}
