//! A material model and its plugin from outside the engine, through the public API only
//! (ARCHITECTURE.md, "Adding a material model"): `MaterialSpec::Model` with a
//! `MaterialModel`, a plugin added with `Scene::add_plugin` that finds its material and its
//! parameters, and a scene with water on either side of it in the material list.

use bevy_ecs::prelude::*;
use glam::DVec2;
use std::sync::Arc;
use terrasph_core::ArtificialViscosity;
use terrasph_engine::material_model::{MaterialContext, MaterialModel, MaterialReport, MaterialSetup};
use terrasph_engine::{
    BuildError, MaterialId, MaterialInfo, MaterialRegistry, MaterialSpec, Scene, SphPlugin, SphSet, Velocity,
    WaterSpec,
};

/// Dust: particles without pressure (no equation of state), in an interaction group of their
/// own, so a block of it falls freely.
#[derive(Debug)]
struct Dust {
    density: f64,
    sound_speed: f64,
}

impl MaterialModel for Dust {
    fn phase(&self) -> &str {
        "dust"
    }
    fn density(&self) -> f64 {
        self.density
    }
    fn setup(&self, context: &MaterialContext<'_>) -> Result<MaterialSetup, BuildError> {
        let viscosity = ArtificialViscosity { alpha: 0.0, beta: 0.0 };
        Ok(MaterialSetup {
            info: MaterialInfo {
                name: context.name.to_string(),
                phase: "dust".into(),
                rho0: self.density,
                c0: self.sound_speed,
                viscosity,
                nu: 0.0,
                group: 2,
                boundary: false,
            },
            report: MaterialReport {
                name: context.name.to_string(),
                phase: "dust".into(),
                rho0: self.density,
                c0: self.sound_speed,
                b: None,
                c0_from: None,
                alpha: 0.0,
                beta: 0.0,
                viscosity: None,
                bulk_modulus: None,
                shear_modulus: None,
                poisson_ratio: None,
            },
            eos: None,
            typical_speed: None,
            // a plugin from outside reads its own parameters; only built-in setups read these
            params: None,
        })
    }
}

/// The dust material the plugin found and the largest spread of its particles' vertical
/// velocities after each step \[m/s\].
#[derive(Resource, Debug, Default)]
struct DustSeen {
    id: Option<MaterialId>,
    spread: f64,
    mean_vy: f64,
}

fn watch_dust(mut seen: ResMut<DustSeen>, q: Query<(&MaterialId, &Velocity<DVec2>)>) {
    let vy: Vec<f64> = q.iter().filter(|(m, _)| Some(**m) == seen.id).map(|(_, v)| v.0.y).collect();
    let (lo, hi) = vy.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
    seen.spread = hi - lo;
    seen.mean_vy = vy.iter().sum::<f64>() / vy.len() as f64;
}

struct DustPlugin;

impl SphPlugin<DVec2> for DustPlugin {
    fn name(&self) -> &'static str {
        "dust"
    }
    fn build(&self, world: &mut World, schedule: &mut Schedule) {
        let id = world.resource::<MaterialRegistry>().find("dust");
        world.insert_resource(DustSeen { id, ..DustSeen::default() });
        schedule.add_systems(watch_dust.after(SphSet::Output));
    }
}

fn scene() -> Scene<DVec2> {
    let mut scene = Scene::<DVec2>::new("dust", 0.05);
    let water = scene.add_material("water", MaterialSpec::Water(WaterSpec::default()));
    let dust = scene
        .add_material("dust", MaterialSpec::Model(Arc::new(Dust { density: 1500.0, sound_speed: 10.0 })));
    scene.add_material("pond", MaterialSpec::Water(WaterSpec { density: 1020.0, ..WaterSpec::default() }));
    scene.add_box(water, DVec2::ZERO, DVec2::new(0.3, 0.3), DVec2::ZERO, false);
    // far from the water (the groups do not interact anyway)
    scene.add_box(dust, DVec2::new(2.0, 1.0), DVec2::new(2.3, 1.2), DVec2::ZERO, false);
    scene.add_plugin(DustPlugin);
    scene
}

#[test]
fn a_material_model_from_outside_builds_in_scene_order_with_its_plugin() {
    let mut sim = scene().build().expect("builds");
    // Ids in scene order, the model's between the two waters; its report; its plugin last.
    let phases: Vec<String> =
        sim.world.resource::<MaterialRegistry>().entries().iter().map(|m| m.phase.clone()).collect();
    assert_eq!(phases, ["water", "dust", "water"]);
    let reports: Vec<(&str, &str)> =
        sim.materials.iter().map(|m| (m.name.as_str(), m.phase.as_str())).collect();
    assert_eq!(reports, [("water", "water"), ("dust", "dust"), ("pond", "water")]);
    assert_eq!(sim.plugins, ["core", "water", "dust"]);
    assert_eq!(sim.world.resource::<DustSeen>().id, Some(MaterialId(1)));
    // The water plugin holds the two waters only.
    let water = sim.world.resource::<terrasph_engine::water::WaterMaterials>();
    let is_water: Vec<bool> = water.by_material.iter().map(|w| w.is_some()).collect();
    assert_eq!(is_water, [true, false, true]);
    // Without pressure the dust block falls as one body, at g.
    for _ in 0..20 {
        sim.step().expect("steps");
    }
    let t = sim.world.resource::<terrasph_engine::SimClock>().time;
    let seen = sim.world.resource::<DustSeen>();
    assert!(seen.spread < 1e-12, "spread of the dust's velocities {}", seen.spread);
    assert!(t > 0.0 && (seen.mean_vy + 9.81 * t).abs() < 0.05 * 9.81 * t, "v = {} at t = {t}", seen.mean_vy);
}

#[test]
fn a_model_is_equal_only_to_itself() {
    let dust: Arc<dyn MaterialModel> = Arc::new(Dust { density: 1500.0, sound_speed: 10.0 });
    let other: Arc<dyn MaterialModel> = Arc::new(Dust { density: 1500.0, sound_speed: 10.0 });
    assert_eq!(MaterialSpec::Model(dust.clone()), MaterialSpec::Model(dust.clone()));
    assert_ne!(MaterialSpec::Model(dust.clone()), MaterialSpec::Model(other));
    assert_eq!(MaterialSpec::Model(dust).density(), 1500.0);
}
