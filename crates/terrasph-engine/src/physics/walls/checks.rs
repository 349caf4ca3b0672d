//! The walls plugin's watchdog check (check 3 of `services/watchdog.rs`): a particle through
//! a wall. Particle walls: more than [`WALL_TOLERANCE`] × dx behind the wall line of its
//! nearest wall particle, every [`WALL_CHECK_EVERY`] steps; repulsive walls: its last move
//! crossing a segment (2D) or a panel (3D), in the wall's frame when it moves (every step;
//! a turning wall's frame is its rest place, the move's two ends taken back by the inverse
//! poses at the step's start and end).

use super::{RepulsiveSegment, RepulsiveWalls, WallMotions, WallParticleModel};
use crate::ground::cache::ParticleCache;
use crate::ground::config::{FailureKind, RunFailure, RunStatus, SimClock, SimConfig, StepStage};
use crate::ground::materials::MaterialRegistry;
use crate::services::watchdog::{Checked, failure_context, ids_text, par_filter_map};
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::Vector;

/// How far behind a wall line, in dx, a particle counts as through the wall.
pub const WALL_TOLERANCE: f64 = 1.0;
/// Particle walls are checked every this many steps (a particle through a wall stays there).
pub const WALL_CHECK_EVERY: u64 = 10;

/// Whether segment p0→p1 crosses segment a→b (2D, proper crossing).
pub fn crosses(p0: (f64, f64), p1: (f64, f64), a: (f64, f64), b: (f64, f64)) -> bool {
    let orient =
        |o: (f64, f64), u: (f64, f64), v: (f64, f64)| (u.0 - o.0) * (v.1 - o.1) - (u.1 - o.1) * (v.0 - o.0);
    let d1 = orient(a, b, p0);
    let d2 = orient(a, b, p1);
    let d3 = orient(p0, p1, a);
    let d4 = orient(p0, p1, b);
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// Where segment p0→p1 crosses the plane through `a` spanned by `u` and `w`, relative to `a`;
/// `None` unless the ends lie strictly on opposite sides.
fn plane_hit(
    p0: glam::DVec3,
    p1: glam::DVec3,
    a: glam::DVec3,
    u: glam::DVec3,
    w: glam::DVec3,
) -> Option<glam::DVec3> {
    let n = u.cross(w);
    let (d0, d1) = ((p0 - a).dot(n), (p1 - a).dot(n));
    (d0 * d1 < 0.0).then(|| p0 + (p1 - p0) * (d0 / (d0 - d1)) - a)
}

/// Whether segment p0→p1 crosses the 3D panel from `a` spanned by `b − a` and `across`
/// (the two ends strictly on opposite sides of its plane, the crossing point inside it).
pub fn crosses_panel(
    p0: glam::DVec3,
    p1: glam::DVec3,
    a: glam::DVec3,
    b: glam::DVec3,
    across: glam::DVec3,
) -> bool {
    let (u, w) = (b - a, across);
    plane_hit(p0, p1, a, u, w).is_some_and(|hit| {
        // u ⊥ w: the coordinates are the projections
        let (t, s) = (hit.dot(u) / u.length_squared(), hit.dot(w) / w.length_squared());
        (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&s)
    })
}

/// Whether the straight path `p0 → p1` crosses the triangle `(a, b, a + across)` (ends on
/// opposite sides of its plane, the crossing point inside it or on its edges).
pub fn crosses_triangle(
    p0: glam::DVec3,
    p1: glam::DVec3,
    a: glam::DVec3,
    b: glam::DVec3,
    across: glam::DVec3,
) -> bool {
    let (u, w) = (b - a, across);
    plane_hit(p0, p1, a, u, w).is_some_and(|hit| {
        // barycentric (t, s) of hit = t u + s w: the 2×2 normal equations
        let (uu, uw, ww, hu, hw) = (u.dot(u), u.dot(w), w.dot(w), hit.dot(u), hit.dot(w));
        let det = uu * ww - uw * uw;
        let (t, s) = ((hu * ww - hw * uw) / det, (hw * uu - hu * uw) / det);
        t >= 0.0 && s >= 0.0 && t + s <= 1.0
    })
}

/// Whether the path `p0 → p1` crosses the repulsive segment, panel or triangle `s` placed at
/// `(a, b)` (its `across` turned with it: `across`).
fn crosses_segment<V: Vector>(s: &RepulsiveSegment<V>, p0: V, p1: V, a: V, b: V, across: V) -> bool {
    let xy = |v: V| (v.get(0), v.get(1));
    if s.triangle {
        crosses_triangle(p0.to3(), p1.to3(), a.to3(), b.to3(), across.to3())
    } else if across == V::ZERO {
        crosses(xy(p0), xy(p1), xy(a), xy(b))
    } else {
        crosses_panel(p0.to3(), p1.to3(), a.to3(), b.to3(), across.to3())
    }
}

/// System (`Integrate/Clock`, after `watchdog_checks`, before `energy_watchdog`): the wall
/// check. Reads the clock, the config, the materials, the cache (positions at the start of
/// the step), the wall models and motions, the stage, ParticleId, MaterialId, Position,
/// HalfVelocity; writes, on a failure, [`RunStatus`].
#[allow(clippy::too_many_arguments)]
pub fn wall_checks<V: Vector>(
    clock: Res<SimClock>,
    config: Res<SimConfig<V>>,
    registry: Res<MaterialRegistry>,
    cache: Res<ParticleCache<V>>,
    walls: Option<Res<WallParticleModel<V>>>,
    repulsive: Option<Res<RepulsiveWalls<V>>>,
    motions: Option<Res<WallMotions<V>>>,
    stage: Option<Res<StepStage>>,
    mut status: ResMut<RunStatus>,
    query: Checked<'_, '_, V>,
) {
    if *status != RunStatus::Running {
        return;
    }
    let (at, limit) = failure_context(&clock);
    let mats = registry.entries();
    // 3a. Particle walls: behind the wall line of every wall particle near the nearest one.
    if let Some(model) = walls.as_ref().filter(|_| clock.step.is_multiple_of(WALL_CHECK_EVERY)) {
        let dx = config.dx;
        let mut through: Vec<(u64, f64)> = (0..cache.len())
            .into_par_iter()
            .with_min_len(1024)
            .filter(|&i| !mats[cache.mat[i] as usize].boundary && !cache.is_ghost(i))
            .filter_map(|i| {
                // the wall particles within dx of the nearest one: behind the wall surface only
                // when behind every one's (at a convex edge the nearest particle may carry the
                // other face's normal: a particle beside the face is not behind the top)
                let boundary = |j: usize| mats[cache.mat[j] as usize].boundary;
                let mut d2_min = f64::INFINITY;
                cache.grid.for_each_candidate(i, |j| {
                    if boundary(j) {
                        d2_min = d2_min.min((cache.pos[j] - cache.pos[i]).length_squared());
                    }
                });
                let reach2 = (d2_min.sqrt() + dx).powi(2);
                let mut behind = f64::NEG_INFINITY;
                cache.grid.for_each_candidate(i, |j| {
                    if boundary(j)
                        && (cache.pos[j] - cache.pos[i]).length_squared() <= reach2
                        && let Some((n, depth)) = model.normal(cache.id[j])
                    {
                        behind = behind.max((cache.pos[i] - cache.pos[j]).dot(n) - depth);
                    }
                });
                (behind.is_finite() && behind < -WALL_TOLERANCE * dx).then_some((cache.id[i], behind))
            })
            .collect();
        if !through.is_empty() {
            through.sort_by_key(|b| b.0);
            let ids: Vec<u64> = through.iter().map(|b| b.0).collect();
            *status = RunStatus::Failed(RunFailure::new(
                FailureKind::Wall,
                format!(
                    "{at}: particle(s) {} went through a wall: particle {} is {:.3e} m behind the wall surface (more than {WALL_TOLERANCE} dx = {:.3e} m). Likely cause: the impact is too fast for the wall (a smaller time step, more wall layers or a finer resolution; last dt = {:.3e} s, limited by {limit})",
                    ids_text(&ids),
                    through[0].0,
                    -through[0].1,
                    WALL_TOLERANCE * dx,
                    clock.dt
                ),
            ));
            return;
        }
    }
    // 3b. Repulsive walls: the last move crossed a segment (2D) or a panel (3D).
    if let Some(rep) = repulsive.as_ref().filter(|r| !r.segments.is_empty()) {
        let dt = clock.dt;
        let span = (0..V::DIM)
            .map(|a| config.domain_max.get(a) - config.domain_min.get(a))
            .fold(f64::INFINITY, f64::min);
        // the segments stand where the last evaluation put them; rest positions from that
        let (t1, t_eval) = (clock.time, clock.time - stage.as_deref().map_or(1.0, |s| s.cache_lag()) * dt);
        let motions = motions.as_deref();
        let d_eval = |k: usize| motions.map_or(V::ZERO, |m| m.segment_offset(k, t_eval));
        // a turning segment's poses at the end and the start of the step, and its rest place
        let turning: Vec<_> = (0..rep.segments.len())
            .map(|k| {
                let (s, m) = motions?.turning_segment(k)?;
                Some((m.pose(t1), m.pose(t1 - dt), *s))
            })
            .collect();
        let mut crossed: Vec<(u64, usize)> = par_filter_map(&query, |id, m, x, vh, _| {
            if mats[m.0 as usize].boundary {
                return None;
            }
            let step = vh.0 * dt;
            if step.length() > 0.5 * span {
                return None; // a periodic wrap
            }
            // in the frame of a moving wall: the particle's start and end relative to the
            // segment at the start and the end of the step
            rep.segments
                .iter()
                .enumerate()
                .position(|(k, s)| {
                    if let Some((pose1, pose0, rest)) = &turning[k] {
                        // in the turning wall's frame: both ends taken back to the rest place
                        let (p0, p1) = (pose0.rest_of(x.0 - step), pose1.rest_of(x.0));
                        return crosses_segment(s, p0, p1, rest.a, rest.b, rest.across);
                    }
                    let (d1, d0) = match motions {
                        Some(m) => (m.segment_offset(k, t1), m.segment_offset(k, t1 - dt)),
                        None => (V::ZERO, V::ZERO),
                    };
                    let (a, b) = (s.a - d_eval(k), s.b - d_eval(k));
                    let (p0, p1) = (x.0 - step - d0, x.0 - d1);
                    crosses_segment(s, p0, p1, a, b, s.across)
                })
                .map(|k| (id.0, k))
        });
        if !crossed.is_empty() {
            crossed.sort();
            let ids: Vec<u64> = crossed.iter().map(|b| b.0).collect();
            let seg = &rep.segments[crossed[0].1];
            *status = RunStatus::Failed(RunFailure::new(
                FailureKind::Wall,
                format!(
                    "{at}: particle(s) {} crossed a repulsive wall (particle {} through the {} {:?}-{:?}{}). Likely cause: the wall strength is too low for the impact speed or the time step too large (last dt = {:.3e} s, limited by {limit})",
                    ids_text(&ids),
                    crossed[0].0,
                    if seg.triangle {
                        "triangle"
                    } else if seg.across == V::ZERO {
                        "segment"
                    } else {
                        "panel"
                    },
                    seg.a,
                    seg.b,
                    if seg.across == V::ZERO { String::new() } else { format!(" across {:?}", seg.across) },
                    clock.dt
                ),
            ));
        }
    }
}
