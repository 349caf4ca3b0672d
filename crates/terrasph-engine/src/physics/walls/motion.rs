//! Walls with a prescribed motion (a gate, a piston, a blade, a paddle): each moving wall is
//! moved rigidly ([`PrescribedMotion`]: a translation by d(t) or a rotation R(t) about an
//! axis through c), a function of the time alone. Its wall particles take
//! x = c + R(t)(x_rest − c) + d(t) and v = ḋ(t) + ω × (x − c − d) (the rigid-body kinematics
//! of `terrasph_core::motion`), so their position enters the density and pressure sums and
//! their velocity the continuity, artificial-viscosity and no-slip terms ([`super::particles`]);
//! the normals of a turning wall's particles turn with it, n = R(t) n_rest, and their
//! centripetal acceleration a_w = ω × (ω × (x − c)) enters the wall pressure (the (g − a_w)
//! of Adami, Hu & Adams 2012, Eq. 27; [`WallParticleModel::accel`]); a repulsive wall's
//! ghost line (or 3D panel) moves and turns with it. Because the state is recomputed from the
//! clock, a run resumed from a checkpoint places the walls exactly where an uninterrupted one
//! does, and nothing depends on the thread count.

use crate::ground::components::{Position, Velocity};
use crate::ground::config::SimClock;
use crate::ground::config::StepStage;
use crate::physics::walls::{RepulsiveWalls, WallParticleModel};
use crate::services::probes::ProbeSet;
use bevy_ecs::prelude::*;
use terrasph_core::motion::Pose;
use terrasph_core::{PrescribedMotion, Vector};

/// On each particle of a moving particle wall: which motion moves it and where it stands at
/// rest (the wall's points as given) \[m\].
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct MovingWall<V: Vector> {
    /// Index into [`WallMotions::motions`].
    pub motion: u16,
    /// Rest position x_rest \[m\]: the particle is at c + R(t)(x_rest − c) + d(t).
    pub rest: V,
}

/// A particle of a turning particle wall, whose normal and acceleration the motion changes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TurningParticle<V: Vector> {
    /// Its id ([`WallParticleModel::slot`] gives its place in the by-wall tables).
    pub id: usize,
    /// Index into [`WallMotions::motions`].
    pub motion: u16,
    /// Rest position \[m\].
    pub rest: V,
    /// Rest normal into the fluid \[-\] and depth behind the wall surface \[m\], if known.
    pub normal: Option<(V, f64)>,
}

/// A repulsive segment that moves: `RepulsiveWalls::segments[segment]` is the rest segment
/// placed by the motion's pose (a + d(t), b + d(t) for a translation; turned about the axis,
/// with its panel edge `across`, for a rotation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MovingSegment<V: Vector> {
    /// Index into [`RepulsiveWalls::segments`].
    pub segment: usize,
    /// Rest position of the start \[m\].
    pub a: V,
    /// Rest position of the end \[m\].
    pub b: V,
    /// Rest edge across a 3D panel \[m\] (zero for a 2D line).
    pub across: V,
    /// Index into [`WallMotions::motions`].
    pub motion: u16,
}

/// The scene's wall motions (inserted by the [`super::WallPlugin`] when a wall moves).
#[derive(Resource, Clone, Debug)]
pub struct WallMotions<V: Vector> {
    /// The motions, by motion index.
    pub motions: Vec<PrescribedMotion<V>>,
    /// The wall (wall-force probe index: particle walls first, then repulsive walls) of each
    /// motion.
    pub wall_of_motion: Vec<usize>,
    /// The moving repulsive segments.
    pub segments: Vec<MovingSegment<V>>,
    /// The particles of turning particle walls (empty when no particle wall turns).
    pub turning: Vec<TurningParticle<V>>,
}

impl<V: Vector> WallMotions<V> {
    /// The displacement \[m\] of the repulsive segment `segment` at time `t` \[s\] (zero for a
    /// fixed segment, and for a turning one: see [`Self::turning_segment`]).
    pub fn segment_offset(&self, segment: usize, t: f64) -> V {
        self.segments
            .iter()
            .find(|s| s.segment == segment)
            .map_or(V::ZERO, |s| self.motions[s.motion as usize].offset(t))
    }

    /// The repulsive segment `segment` if a rotation moves it: its rest place and motion.
    pub fn turning_segment(&self, segment: usize) -> Option<(&MovingSegment<V>, &PrescribedMotion<V>)> {
        let s = self.segments.iter().find(|s| s.segment == segment)?;
        let m = &self.motions[s.motion as usize];
        m.turns().then_some((s, m))
    }
}

/// The time \[s\] at which the schedule run in progress evaluates the rates: tⁿ, or
/// tⁿ + ½Δt in the second evaluation of the symplectic scheme.
pub fn evaluation_time(clock: &SimClock, stage: Option<&StepStage>) -> f64 {
    match stage {
        Some(s) if s.count > 1 && !s.is_first() => clock.time + 0.5 * clock.dt,
        _ => clock.time,
    }
}

fn place_particles<V: Vector>(
    motions: &WallMotions<V>,
    t: f64,
    query: &mut Query<(&MovingWall<V>, &mut Position<V>, &mut Velocity<V>)>,
) {
    let now: Vec<Pose<V>> = motions.motions.iter().map(|m| m.pose(t)).collect();
    for (w, mut x, mut v) in query.iter_mut() {
        let pose = &now[w.motion as usize];
        x.0 = pose.place(w.rest);
        v.0 = pose.velocity_at(x.0);
    }
}

/// The normals n = R(t) n_rest and centripetal accelerations a_w of the turning walls'
/// particles at time `t` \[s\], into the model's by-id tables.
fn turn_normals<V: Vector>(motions: &WallMotions<V>, t: f64, model: &mut WallParticleModel<V>) {
    let now: Vec<Pose<V>> = motions.motions.iter().map(|m| m.pose(t)).collect();
    for p in &motions.turning {
        let pose = &now[p.motion as usize];
        let Some(k) = model.slot(p.id as u64) else { continue };
        if let Some((n, depth)) = p.normal
            && let Some(slot) = model.normal_by_wall.get_mut(k)
        {
            *slot = Some((pose.turn_vector(n), depth));
        }
        if let Some(a) = model.accel_by_wall.get_mut(k) {
            *a = pose.acceleration_at(pose.place(p.rest));
        }
    }
}

/// System (`SphSet::Neighbours`, before `build_cache`): move every moving wall to the
/// evaluation time t ([`evaluation_time`]): wall particles to their place with their velocity
/// ([`Pose::place`], [`Pose::velocity_at`]), repulsive segments (and panel edges) to theirs,
/// and the normals and accelerations of turning wall particles. Reads the clock, the stage
/// and [`WallMotions`]; writes Position and Velocity of [`MovingWall`] particles, the
/// segments of [`RepulsiveWalls`] and of the wall-force probes ([`ProbeSet`]), and
/// `normal_by_wall`/`accel_by_wall` of [`WallParticleModel`] for turning walls.
pub fn move_walls<V: Vector>(
    clock: Res<SimClock>,
    stage: Option<Res<StepStage>>,
    motions: Res<WallMotions<V>>,
    repulsive: Option<ResMut<RepulsiveWalls<V>>>,
    probes: Option<ResMut<ProbeSet<V>>>,
    model: Option<ResMut<WallParticleModel<V>>>,
    mut query: Query<(&MovingWall<V>, &mut Position<V>, &mut Velocity<V>)>,
) {
    let t = evaluation_time(&clock, stage.as_deref());
    place_particles(&motions, t, &mut query);
    let place = |segments: &mut [crate::physics::walls::RepulsiveSegment<V>]| {
        for s in &motions.segments {
            let pose = motions.motions[s.motion as usize].pose(t);
            if let Some(seg) = segments.get_mut(s.segment) {
                seg.a = pose.place(s.a);
                seg.b = pose.place(s.b);
                seg.across = pose.turn_vector(s.across);
            }
        }
    };
    if let Some(mut r) = repulsive {
        place(&mut r.segments);
    }
    if let Some(mut p) = probes {
        place(&mut p.repulsive);
    }
    if let Some(mut m) = model.filter(|_| !motions.turning.is_empty()) {
        turn_normals(&motions, t, &mut m);
    }
}

/// System (`Integrate/Clock`, last evaluation, after the clock): wall particles to the new
/// time tⁿ⁺¹, so frames, the watchdog and checkpoints see them where the fluid is. Reads the
/// clock and [`WallMotions`]; writes Position and Velocity of [`MovingWall`] particles.
pub fn move_walls_to_clock<V: Vector>(
    clock: Res<SimClock>,
    motions: Res<WallMotions<V>>,
    mut query: Query<(&MovingWall<V>, &mut Position<V>, &mut Velocity<V>)>,
) {
    place_particles(&motions, clock.time, &mut query);
}

/// System (`Integrate/Clock`, last evaluation, after the clock): the work the moving walls did
/// on the particles this step, added to `EnergyBudget::brought_in`: W = −(F·ḋ(t) + τ·ω(t)) Δt
/// per wall \[J\] (\[J/m\] in 2D), with F the particles' force on the wall
/// ([`ProbeSet::wall_force`]: pressure part on wall particles, the whole repulsion on a
/// repulsive wall) and τ its moment about the wall's axis point c + d
/// ([`super::torque::wall_torque`], the same forces) at the evaluation time t of the cache:
/// the power of a rigid body's forces is F·v_c + τ·ω (Goldstein et al. 2002, ch. 4).
/// Without it a piston pushing water, or a paddle stirring it, would look like energy created
/// to the watchdog. Reads the clock, the stage, [`WallMotions`], the cache and [`ProbeSet`];
/// writes [`crate::EnergyBudget`].
pub fn moving_wall_work<V: Vector>(
    clock: Res<SimClock>,
    stage: Option<Res<StepStage>>,
    motions: Res<WallMotions<V>>,
    cache: Res<crate::ground::cache::ParticleCache<V>>,
    probes: Res<ProbeSet<V>>,
    mut budget: ResMut<crate::services::energy::EnergyBudget>,
    comm: Option<Res<crate::ground::comm::Comm>>,
) {
    let lag = stage.as_deref().map_or(1.0, |s| s.cache_lag());
    let t = clock.time - lag * clock.dt;
    // each motion's F·ḋ and τ·ω (this rank's own particles in a decomposed run)
    let mut power = Vec::with_capacity(2 * motions.motions.len());
    for (m, &wall) in motions.motions.iter().zip(&motions.wall_of_motion) {
        let u = m.velocity(t);
        power.push(if u != V::ZERO { probes.wall_force(&cache, wall).dot(u) } else { 0.0 });
        power.push(match m.pose(t).turn.filter(|r| r.omega != 0.0) {
            Some(turn) => (turn.axis * turn.omega).dot(super::torque::wall_torque(
                &cache,
                &probes,
                wall,
                turn.centre + m.offset(t),
            )),
            None => 0.0,
        });
    }
    if let Some(comm) = comm {
        // every rank's, added in rank order (the same bits on every rank)
        power = comm.sum_f64(&power);
    }
    for p in power {
        if p != 0.0 {
            budget.brought_in -= p * clock.dt;
        }
    }
}

/// A moving wall particle's motion index, as a halo field (`services::halo`): it goes with
/// the particle to the rank it moves to, and with its ghosts.
pub fn read_motion<V: Vector>(world: &World, e: Entity) -> Option<f64> {
    world.get::<MovingWall<V>>(e).map(|m| f64::from(m.motion))
}

/// Writes [`read_motion`]'s value back (the rest position follows in [`write_rest`]).
pub fn write_motion<V: Vector>(world: &mut World, e: Entity, k: f64) {
    let rest = world.get::<MovingWall<V>>(e).map_or(V::ZERO, |m| m.rest);
    world.entity_mut(e).insert(MovingWall { motion: k as u16, rest });
}

/// Axis `A` of a moving wall particle's rest position \[m\], as a halo field.
pub fn read_rest<V: Vector, const A: usize>(world: &World, e: Entity) -> Option<f64> {
    world.get::<MovingWall<V>>(e).map(|m| m.rest.get(A))
}

/// Writes [`read_rest`]'s value back.
pub fn write_rest<V: Vector, const A: usize>(world: &mut World, e: Entity, x: f64) {
    if let Some(mut m) = world.get_mut::<MovingWall<V>>(e) {
        m.rest.set(A, x);
    }
}
