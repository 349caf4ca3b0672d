//! The wall plugin's setup: the particle walls into the wall material (mirroring a fluid of
//! the scene) and their particles, the repulsive walls into their segments (Eq. 43, strength
//! from docs/physics.md), the motions into [`WallMotions`], and all of it into the
//! [`WallPlugin`], which inserts [`WallParticleModel`], [`RepulsiveWalls`] and [`WallMotions`].

use super::motion::{MovingSegment, TurningParticle};
use super::{MovingWall, RepulsiveSegment, RepulsiveWalls, WallMotions, WallParticleModel, WallPlugin};
use crate::ground::components::{MaterialId, ParticleBundle};
use crate::ground::config::up_axis;
use crate::ground::error::BuildError;
use crate::ground::materials::MaterialInfo;
use crate::ground::model_setup::{ModelSetup, SetupState, extent_along};
use crate::ground::plugin::SphPlugin;
use crate::ground::scene_spec::SceneParts;
use bevy_ecs::prelude::*;
use terrasph_core::{RepulsiveWall, Vector};

/// The wall plugin's part of scene building (filled by [`ModelSetup::place`]).
#[derive(Debug)]
pub struct WallSetup<V: Vector> {
    /// The wall material's id, when the scene has particle walls.
    wall_material: Option<MaterialId>,
    particles: Option<WallParticleModel<V>>,
    repulsive: RepulsiveWalls<V>,
    motions: Option<WallMotions<V>>,
}

impl<V: Vector> Default for WallSetup<V> {
    fn default() -> Self {
        WallSetup {
            wall_material: None,
            particles: None,
            repulsive: RepulsiveWalls::default(),
            motions: None,
        }
    }
}

impl<V: Vector> WallSetup<V> {
    /// The wall material, mirroring the first material with an equation of state (water), else
    /// the first material (soil), and the [`WallParticleModel`]; None without particle walls.
    fn wall_material(
        &mut self,
        scene: &SceneParts<'_, V>,
        state: &mut SetupState<V>,
    ) -> Result<Option<MaterialId>, BuildError> {
        let walls = scene.particle_walls;
        if walls.is_empty() {
            return Ok(None);
        }
        let Some(mirror) = state
            .materials
            .iter()
            .position(|m| m.eos.is_some())
            .or_else(|| (!state.materials.is_empty()).then_some(0))
        else {
            return Err(BuildError::WallsNeedFluid);
        };
        let fluid = state.registry.get(MaterialId(mirror as u16)).clone();
        let no_slip = walls.iter().all(|w| w.no_slip);
        if walls.iter().any(|w| w.no_slip != no_slip) {
            return Err(BuildError::MixedNoSlip);
        }
        // the tables hold the wall particles only, whose ids follow the bodies'
        let n = scene.particles.len();
        let mut normal_by_wall = Vec::new();
        let mut friction_by_wall = Vec::new();
        for w in walls {
            if w.normals.len() == w.points.len() {
                normal_by_wall.extend(w.normals.iter().map(|n| Some(*n)));
            } else {
                normal_by_wall.extend(std::iter::repeat_n(None, w.points.len()));
            }
            let tan = w.friction_angle.map_or(f64::INFINITY, f64::tan);
            friction_by_wall.extend(std::iter::repeat_n(tan, w.points.len()));
        }
        self.particles = Some(WallParticleModel {
            tait: state.materials.iter().find_map(|m| m.eos),
            rho0: fluid.rho0,
            c0: fluid.c0,
            no_slip,
            first_id: n as u64,
            normal_by_wall,
            friction_by_wall,
            dx: scene.dx,
            // a_w by id only when a particle wall turns (moving walls are indexed particle walls first)
            accel_by_wall: if scene.wall_motions.iter().any(|m| m.motion.turns() && m.wall < walls.len()) {
                vec![V::ZERO; walls.iter().map(|w| w.points.len()).sum::<usize>()]
            } else {
                Vec::new()
            },
        });
        Ok(Some(state.registry.add(MaterialInfo {
            name: "wall".into(),
            phase: "wall".into(),
            rho0: fluid.rho0,
            c0: fluid.c0,
            viscosity: fluid.viscosity,
            nu: 0.0,
            group: u8::MAX,
            boundary: true,
        })))
    }

    /// The wall particles of every particle wall (ids after the bodies'), one fixed and one
    /// moving batch per wall; the particles of turning walls.
    fn wall_particles(
        &self,
        scene: &SceneParts<'_, V>,
        state: &mut SetupState<V>,
        motion_of_wall: &[Option<u16>],
        key_offsets: &[Vec<V>],
    ) -> Vec<TurningParticle<V>> {
        let mut turning = Vec::new();
        let Some(wm) = self.wall_material else { return turning };
        let (dx, dim) = (scene.dx, V::DIM as i32);
        let rho0 = state.registry.get(wm).rho0;
        for (wi, wall) in scene.particle_walls.iter().enumerate() {
            let motion = motion_of_wall[wi];
            let bundles: Vec<_> = wall
                .points
                .iter()
                .enumerate()
                .map(|(k_point, &rest)| {
                    let (mut x, mut v) = (rest, V::ZERO);
                    if let Some(k) = motion {
                        let m = &scene.wall_motions[k as usize].motion;
                        let pose = m.pose(0.0);
                        x = pose.place(rest);
                        v = pose.velocity_at(x);
                        if let Some((lo, hi)) = m.swept_box(rest) {
                            // a rotation: the box of the point's circle about the axis
                            state.swept.extend([(wi, lo), (wi, hi)]);
                            turning.push(TurningParticle {
                                id: state.next_id as usize,
                                motion: k,
                                rest,
                                normal: (wall.normals.len() == wall.points.len())
                                    .then(|| wall.normals[k_point]),
                            });
                        } else {
                            state.swept.extend(key_offsets[k as usize].iter().map(|d| (wi, rest + *d)));
                        }
                    }
                    state.points.push(x);
                    state.wall_of_id.push(wi as u16);
                    state.next_id += 1;
                    let b = ParticleBundle::new(state.next_id - 1, wm, x, v, rho0 * dx.powi(dim), rho0);
                    (b, motion.map(|k| MovingWall { motion: k, rest }))
                })
                .collect();
            let (fixed, moving): (Vec<_>, Vec<_>) = bundles.into_iter().partition(|b| b.1.is_none());
            let fixed = fixed.into_iter().map(|b| b.0).collect::<Vec<_>>();
            let moving = moving.into_iter().filter_map(|(b, m)| m.map(|m| (b, m))).collect::<Vec<_>>();
            state.writes.push(Box::new(move |w: &mut World| {
                // one rank's share: its own wall particles only
                let fixed = crate::services::domains::kept(w, fixed, |b| b.position.0);
                let moving = crate::services::domains::kept(w, moving, |b| b.0.position.0);
                w.spawn_batch(fixed);
                w.spawn_batch(moving);
            }));
        }
        turning
    }

    /// The repulsive walls' segments (at their place at t = 0) and the moving ones. Strength
    /// D = max(V², 5 g H) \[m²/s²\] unless given (docs/physics.md, Fix), V the largest typical
    /// speed or √(2 g H), H the depth of the deepest fluid (materials with an equation of state).
    fn segments(
        &mut self,
        scene: &SceneParts<'_, V>,
        state: &mut SetupState<V>,
        motion_of_wall: &[Option<u16>],
        key_offsets: &[Vec<V>],
    ) -> Result<Vec<MovingSegment<V>>, BuildError> {
        let (dx, g) = (scene.dx, scene.gravity.length());
        let up = up_axis(scene.gravity);
        let fluid =
            |p: &&crate::ground::scene_spec::ParticleSpec<V>| state.materials[p.material].eos.is_some();
        let fluid_pts = || scene.particles.iter().filter(fluid).map(|p| p.x);
        let depth = if g > 0.0 { extent_along(fluid_pts(), up) + dx } else { 0.0 };
        let max_typical =
            state.materials.iter().filter_map(|m| m.typical_speed).fold(0.0_f64, |a, v| a.max(v));
        let v_typ = max_typical.max((2.0 * g * depth).sqrt());
        let n_particle_walls = scene.particle_walls.len();
        let mut moving_segments = Vec::new();
        for (k, w) in scene.repulsive_walls.iter().enumerate() {
            let strength = w.strength.unwrap_or((v_typ * v_typ).max(5.0 * g * depth)).max(1e-12);
            let wi = n_particle_walls + k;
            let lines = w.segments.iter().map(|&(a, b)| (a, b, V::ZERO, false));
            let panels = w.panels.iter().map(|&(a, b, across)| (a, b, across, false));
            let triangles = w.triangles.iter().map(|&[a, b, c]| (a, b, c - a, true));
            for (rest_a, rest_b, across, triangle) in lines.chain(panels).chain(triangles) {
                let flat = triangle && (rest_b - rest_a).to3().cross(across.to3()).length() <= 0.0;
                if (rest_b - rest_a).length() <= 0.0 || flat {
                    return Err(BuildError::ZeroSegment(w.name.clone()));
                }
                let (mut a, mut b, rest_across) = (rest_a, rest_b, across);
                let mut across = across;
                if let Some(m) = motion_of_wall[wi] {
                    let motion = &scene.wall_motions[m as usize].motion;
                    let pose0 = motion.pose(0.0);
                    (a, b, across) =
                        (pose0.place(rest_a), pose0.place(rest_b), pose0.turn_vector(rest_across));
                    moving_segments.push(MovingSegment {
                        segment: self.repulsive.segments.len(),
                        a: rest_a,
                        b: rest_b,
                        across: rest_across,
                        motion: m,
                    });
                    if motion.turns() {
                        // the boxes of the corners' circles about the axis hold the panel's sweep
                        let far = if triangle { rest_a } else { rest_b } + rest_across;
                        for corner in [rest_a, rest_b, rest_a + rest_across, far] {
                            if let Some((lo, hi)) = motion.swept_box(corner) {
                                state.swept.extend([(wi, lo), (wi, hi)]);
                            }
                        }
                    } else {
                        for d in &key_offsets[m as usize] {
                            state.swept.push((wi, rest_a + *d));
                            state.swept.push((wi, rest_b + *d));
                        }
                    }
                }
                state.points.push(a);
                state.points.push(b);
                if across != V::ZERO {
                    state.points.push(a + across);
                    state.points.push(if triangle { a } else { b } + across);
                }
                self.repulsive.segments.push(RepulsiveSegment {
                    a,
                    b,
                    across,
                    triangle,
                    spacing: 0.5 * dx,
                    law: RepulsiveWall { strength, r0: dx },
                    wall: wi,
                });
            }
        }
        Ok(moving_segments)
    }
}

impl<V: Vector> ModelSetup<V> for WallSetup<V> {
    /// The wall material (last in the registry), the wall particles, the motions (errors: a
    /// motion of a wall that does not exist, two motions of one wall) and the segments.
    fn place(&mut self, scene: &SceneParts<'_, V>, state: &mut SetupState<V>) -> Result<(), BuildError> {
        self.wall_material = self.wall_material(scene, state)?;
        let n_walls = scene.particle_walls.len() + scene.repulsive_walls.len();
        let mut motion_of_wall: Vec<Option<u16>> = vec![None; n_walls];
        for (k, m) in scene.wall_motions.iter().enumerate() {
            let Some(slot) = motion_of_wall.get_mut(m.wall) else {
                return Err(BuildError::MotionWall { wall: m.wall, walls: n_walls });
            };
            if slot.is_some() {
                return Err(BuildError::TwoMotions(m.wall));
            }
            *slot = Some(k as u16);
        }
        let key_offsets: Vec<Vec<V>> =
            scene.wall_motions.iter().map(|m| m.motion.key_offsets(scene.end_time)).collect();
        let turning = self.wall_particles(scene, state, &motion_of_wall, &key_offsets);
        let moving_segments = self.segments(scene, state, &motion_of_wall, &key_offsets)?;
        state.repulsive = self.repulsive.segments.clone();
        if !scene.wall_motions.is_empty() {
            self.motions = Some(WallMotions {
                motions: scene.wall_motions.iter().map(|m| m.motion.clone()).collect(),
                wall_of_motion: scene.wall_motions.iter().map(|m| m.wall).collect(),
                segments: moving_segments,
                turning,
            });
        }
        Ok(())
    }

    fn plugins(self: Box<Self>, _state: &SetupState<V>) -> Vec<Box<dyn SphPlugin<V>>> {
        if self.wall_material.is_none() && self.repulsive.segments.is_empty() {
            return Vec::new();
        }
        let WallSetup { particles, repulsive, motions, .. } = *self;
        vec![Box::new(WallPlugin { particles, repulsive, motions })]
    }
}
