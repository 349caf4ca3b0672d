//! The moment about a point of the particles' forces on a wall: what a turning wall's work
//! needs ([`super::motion::moving_wall_work`]: power τ·ω), from the same forces as the
//! wall-force probe (`services::probes::wall_force`).

use crate::ground::cache::ParticleCache;
use crate::ground::kernel::with_kernel;
use crate::services::probes::ProbeSet;
use glam::DVec3;
use terrasph_core::{Kernel, Vector};

/// τ = Σ (x_w − c) × F_w \[N m\] (\[N\] per metre in 2D, along z) about `centre` c \[m\] of the
/// particles' forces on wall `wall` (its wall-force probe index): on its wall particles the
/// pressure part of Eq. 22 between wall particle w and fluid f,
/// F_wf = m_f m_w (p_f/ρ_f² + p_w/ρ_w²) ∇_f W_fw, acting at x_w; on its repulsive segments
/// the reaction −m_i a_i of each particle's ghost acceleration (Eq. 43). Both are central
/// forces (along x_f − x_w, or x_i − x_ghost), so their moment is the same taken at either
/// end of the pair: the repulsive reaction's is taken at the particle, (x_i − c) × (−m_i a_i).
pub fn wall_torque<V: Vector>(
    cache: &ParticleCache<V>,
    probes: &ProbeSet<V>,
    wall: usize,
    centre: V,
) -> DVec3 {
    with_kernel!(probes.kernel, probes.h, V::DIM, |k| torque(cache, probes, wall, centre, k))
}

fn torque<V: Vector, K: Kernel>(
    cache: &ParticleCache<V>,
    set: &ProbeSet<V>,
    wall: usize,
    centre: V,
    kernel: K,
) -> DVec3 {
    let fluid = |i: usize| !cache.materials[cache.mat[i] as usize].boundary;
    let s2 = kernel.support() * kernel.support();
    let mut tau = DVec3::ZERO;
    // a decomposed run's own particles only (its ghosts are their owners' to count)
    for &w in &cache.boundary {
        let w = w as usize;
        if cache.is_ghost(w) || set.wall_of_id.get(cache.id[w] as usize).copied() != Some(wall as u16) {
            continue;
        }
        let pw = cache.p[w] / (cache.rho[w] * cache.rho[w]);
        let mut f = V::ZERO;
        cache.grid.for_each_candidate(w, |j| {
            if !fluid(j) {
                return;
            }
            let d = cache.grid.min_image(cache.pos[j] - cache.pos[w]);
            let r2 = d.length_squared();
            if r2 < s2 {
                let pf = cache.p[j] / (cache.rho[j] * cache.rho[j]);
                f += d * (kernel.grad_factor(r2.sqrt()) * cache.mass[j] * cache.mass[w] * (pf + pw));
            }
        });
        tau += (cache.pos[w] - centre).to3().cross(f.to3());
    }
    for s in set.repulsive.iter().filter(|s| s.wall == wall) {
        for i in 0..cache.len() {
            if fluid(i) && !cache.is_ghost(i) {
                let f = s.accel(cache.pos[i]) * (-cache.mass[i]);
                tau += (cache.pos[i] - centre).to3().cross(f.to3());
            }
        }
    }
    tau
}
