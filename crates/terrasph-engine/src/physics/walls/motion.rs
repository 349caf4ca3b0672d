//! Walls with a prescribed motion (a gate, a piston, a blade): each moving wall is translated
//! rigidly by d(t) ([`PrescribedMotion`]), a function of the time alone. Its wall particles
//! take x = x_rest + d(t) and v = ḋ(t), so their position enters the density and pressure sums
//! and their velocity the continuity, artificial-viscosity and no-slip terms
//! ([`super::particles`]); a repulsive wall's ghost line moves with it. Because the state is
//! recomputed from the clock, a run resumed from a checkpoint places the walls exactly where
//! an uninterrupted one does, and nothing depends on the thread count.

use crate::ground::components::{Position, Velocity};
use crate::ground::config::SimClock;
use crate::ground::config::StepStage;
use crate::physics::walls::RepulsiveWalls;
use crate::services::probes::ProbeSet;
use bevy_ecs::prelude::*;
use terrasph_core::{PrescribedMotion, Vector};

/// On each particle of a moving particle wall: which motion moves it and where it stands when
/// d = 0 (the wall's points as given) \[m\].
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct MovingWall<V: Vector> {
    /// Index into [`WallMotions::motions`].
    pub motion: u16,
    /// Rest position x_rest \[m\]: the particle is at x_rest + d(t).
    pub rest: V,
}

/// A repulsive segment that moves: `RepulsiveWalls::segments[segment]` is (a, b) + d(t).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MovingSegment<V: Vector> {
    /// Index into [`RepulsiveWalls::segments`].
    pub segment: usize,
    /// Rest position of the start \[m\].
    pub a: V,
    /// Rest position of the end \[m\].
    pub b: V,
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
}

impl<V: Vector> WallMotions<V> {
    /// The displacement \[m\] of the repulsive segment `segment` at time `t` \[s\] (zero for a
    /// fixed segment).
    pub fn segment_offset(&self, segment: usize, t: f64) -> V {
        self.segments
            .iter()
            .find(|s| s.segment == segment)
            .map_or(V::ZERO, |s| self.motions[s.motion as usize].offset(t))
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
    let now: Vec<(V, V)> = motions.motions.iter().map(|m| (m.offset(t), m.velocity(t))).collect();
    for (w, mut x, mut v) in query.iter_mut() {
        let (d, u) = now[w.motion as usize];
        x.0 = w.rest + d;
        v.0 = u;
    }
}

/// System (`SphSet::Neighbours`, before `build_cache`): move every moving wall to the
/// evaluation time t ([`evaluation_time`]): wall particles to x_rest + d(t) with velocity
/// ḋ(t), repulsive segments to (a, b) + d(t). Reads the clock, the stage and
/// [`WallMotions`]; writes Position and Velocity of [`MovingWall`] particles and the segments
/// of [`RepulsiveWalls`] and of the wall-force probes ([`ProbeSet`]).
pub fn move_walls<V: Vector>(
    clock: Res<SimClock>,
    stage: Option<Res<StepStage>>,
    motions: Res<WallMotions<V>>,
    repulsive: Option<ResMut<RepulsiveWalls<V>>>,
    probes: Option<ResMut<ProbeSet<V>>>,
    mut query: Query<(&MovingWall<V>, &mut Position<V>, &mut Velocity<V>)>,
) {
    let t = evaluation_time(&clock, stage.as_deref());
    place_particles(&motions, t, &mut query);
    let place = |segments: &mut [crate::physics::walls::RepulsiveSegment<V>]| {
        for s in &motions.segments {
            let d = motions.motions[s.motion as usize].offset(t);
            if let Some(seg) = segments.get_mut(s.segment) {
                seg.a = s.a + d;
                seg.b = s.b + d;
            }
        }
    };
    if let Some(mut r) = repulsive {
        place(&mut r.segments);
    }
    if let Some(mut p) = probes {
        place(&mut p.repulsive);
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
/// on the particles this step, added to `EnergyBudget::brought_in`: W = −F·ḋ(t) Δt per wall,
/// with F the particles' force on the wall ([`ProbeSet::wall_force`]: pressure part on wall
/// particles, the whole repulsion on a repulsive wall) at the evaluation time t of the cache.
/// Without it a piston pushing water would look like energy created to the watchdog. Reads
/// the clock, the stage, [`WallMotions`], the cache and [`ProbeSet`]; writes
/// [`crate::EnergyBudget`].
pub fn moving_wall_work<V: Vector>(
    clock: Res<SimClock>,
    stage: Option<Res<StepStage>>,
    motions: Res<WallMotions<V>>,
    cache: Res<crate::ground::cache::ParticleCache<V>>,
    probes: Res<ProbeSet<V>>,
    mut budget: ResMut<crate::services::energy::EnergyBudget>,
) {
    let lag = stage.as_deref().map_or(1.0, |s| s.cache_lag());
    let t = clock.time - lag * clock.dt;
    for (m, &wall) in motions.motions.iter().zip(&motions.wall_of_motion) {
        let u = m.velocity(t);
        if u != V::ZERO {
            budget.brought_in -= probes.wall_force(&cache, wall).dot(u) * clock.dt;
        }
    }
}
