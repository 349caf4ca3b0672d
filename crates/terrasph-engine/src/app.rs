//! Embedding (b), feature `bevy_app`: the physics as a plugin of a bevy `App`, in a schedule
//! the user chooses (`Update`, `FixedUpdate`, or their own label).
//!
//! The particles and the physics resources live in the App's world, so the user's systems
//! query `Position<V>`, `Velocity<V>`, … like any component. The physics schedule runs as
//! one exclusive system ([`step_physics`]) on bevy's single-threaded executor, with rayon
//! inside the passes: bevy's task pool and rayon do not compete for the cores. Order user
//! systems with `.after(step_physics::<V>)` / `.before(…)`.
//!
//! ```
//! use bevy_app::{App, Update};
//! use bevy_ecs::prelude::*;
//! use glam::DVec2;
//! use terrasph_engine::app::{PhysicsStatus, SphAppPlugin, step_physics};
//! use terrasph_engine::{MaterialSpec, Position, Scene, SimClock, WaterSpec};
//!
//! let mut scene = Scene::<DVec2>::new("in an app", 0.1);
//! let water = scene.add_material("water", MaterialSpec::Water(WaterSpec::default()));
//! scene.add_box(water, DVec2::ZERO, DVec2::splat(0.5), DVec2::ZERO, true);
//! let mut app = App::new();
//! app.add_plugins(SphAppPlugin::new(scene, Update));
//! app.add_systems(Update, (|q: Query<&Position<DVec2>>| assert_eq!(q.iter().count(), 25)).after(step_physics::<DVec2>));
//! app.update();
//! assert_eq!(app.world().resource::<SimClock>().step, 1);
//! assert!(matches!(app.world().resource::<PhysicsStatus>(), PhysicsStatus::Running));
//! ```

use crate::ground::config::RunStatus;
use crate::ground::error::BuildError;
use crate::scene::Scene;
use bevy_app::{App, Plugin};
use bevy_ecs::intern::Interned;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::ScheduleLabel;
use std::sync::Mutex;
use terrasph_core::Vector;

/// The physics' own schedule (one run = one SPH step), kept in the App's world.
#[derive(Resource)]
pub struct PhysicsSchedule(pub Schedule);

impl std::fmt::Debug for PhysicsSchedule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("PhysicsSchedule")
    }
}

/// Whether the physics could be built and is still running.
#[derive(Resource, Debug, PartialEq)]
pub enum PhysicsStatus {
    /// Stepping.
    Running,
    /// `Scene::build` failed: nothing is stepped.
    BuildFailed(BuildError),
    /// The watchdog stopped the run (the message says why): nothing more is stepped.
    Failed(String),
}

/// Adds a scene's particles and physics to an App, stepped once per run of `schedule`.
pub struct SphAppPlugin<V: Vector> {
    scene: Mutex<Option<Scene<V>>>,
    schedule: Interned<dyn ScheduleLabel>,
}

impl<V: Vector> std::fmt::Debug for SphAppPlugin<V> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SphAppPlugin").field("schedule", &self.schedule).finish()
    }
}

impl<V: Vector> SphAppPlugin<V> {
    /// Step `scene` once per run of `schedule` (e.g. `Update` or `FixedUpdate`).
    pub fn new(scene: Scene<V>, schedule: impl ScheduleLabel) -> Self {
        SphAppPlugin { scene: Mutex::new(Some(scene)), schedule: schedule.intern() }
    }
}

impl<V: Vector> Plugin for SphAppPlugin<V> {
    fn build(&self, app: &mut App) {
        let scene = self.scene.lock().ok().and_then(|mut s| s.take());
        let Some(scene) = scene else { return };
        // Check the scene in a world of its own first: a failed build into the App's world
        // would consume that world (and the App's schedules with it).
        if let Err(e) = scene.clone().build() {
            app.world_mut().insert_resource(PhysicsStatus::BuildFailed(e));
            return;
        }
        // Build into the App's own world (its resources, schedules included, stay).
        let world = std::mem::take(app.world_mut());
        let (world, status) = match scene.build_in(world) {
            Ok(sim) => {
                let mut world = sim.world;
                world.insert_resource(PhysicsSchedule(sim.schedule));
                (world, PhysicsStatus::Running)
            }
            // Not reached (the same scene built above); the App keeps running without physics.
            Err(e) => (World::new(), PhysicsStatus::BuildFailed(e)),
        };
        *app.world_mut() = world;
        let failed = !matches!(status, PhysicsStatus::Running);
        app.world_mut().insert_resource(status);
        if !failed {
            app.add_systems(self.schedule, step_physics::<V>);
        }
    }
}

/// Exclusive system: run the physics schedule once (one SPH step) unless stopped.
/// Reads and writes every particle component and physics resource.
pub fn step_physics<V: Vector>(world: &mut World) {
    if !matches!(world.get_resource::<PhysicsStatus>(), Some(PhysicsStatus::Running)) {
        return;
    }
    world.resource_scope(|world, mut s: Mut<PhysicsSchedule>| s.0.run(world));
    if let RunStatus::Failed(msg) = world.resource::<RunStatus>().clone() {
        world.insert_resource(PhysicsStatus::Failed(msg));
    }
}
