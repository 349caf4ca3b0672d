//! The core pair pass, stage [`crate::ForcesSet::Pairs`]: for every non-boundary particle,
//! in one loop over its neighbours (same interaction group, or boundary):
//! - continuity, Dρ_i/Dt = Σ_j m_j v_ij · ∇_i W_ij (Bui et al. 2007, Eq. 19) \[kg/m³/s\];
//! - momentum, Dv_i/Dt = Σ_j m_j (σ_i/ρ_i² + σ_j/ρ_j² − Π_ij δ) · ∇_i W_ij + g (Eq. 22 with
//!   the artificial viscosity Π of Eqs. 38–40; σ = −p δ + s, Eq. 26) \[m/s²\];
//! - optionally density diffusion (Molteni & Colagrossi 2009, with the hydrostatic correction of
//!   Fourtakas et al. 2019) between particles of diffusive materials of one group:
//!   Dρ_i += δ h c₀ Σ_j 2 [(ρ_j − ρ_i) − ρ₀ g·x_ji / c₀²] (x_ji·∇_i W_ij)/(r_ij² + 0.01 h²) m_j/ρ_j;
//! - optionally the artificial stress against the tensile instability (Monaghan 2000; Gray,
//!   Monaghan & Swift 2001): Σ_j m_j f_ij⁴ (R_i + R_j)·∇_i W_ij, f_ij = W(r_ij)/W(dx);
//! - optionally the laminar viscosity of Morris, Fox & Zhu (1997, Eq. 8),
//!   Σ_j m_j (μ_i + μ_j) x_ij·∇_i W_ij / (ρ_i ρ_j (r_ij² + 0.01 h²)) v_ij.
//!
//! Reads the cache's positions, velocities, masses, densities, pressures, sound speeds and
//! stresses; writes its `rates`. Each particle sums its own neighbours in the grid's fixed
//! order, so the result is bit-identical for any number of threads.

use crate::ground::cache::{NeighbourRecord, ParticleCache, Rates};
use crate::ground::config::SimConfig;
use crate::ground::kernel::with_kernel;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::artificial_viscosity::EPS;
use terrasph_core::{Kernel, KernelKind, SymTensor, Vector};

/// Rayon granularity: particles per task.
pub const MIN_CHUNK: usize = 256;

/// System: run the pair pass with the scene's kernel.
pub fn pair_forces<V: Vector>(mut cache: ResMut<ParticleCache<V>>, config: Res<SimConfig<V>>) {
    pair_forces_pass(&mut cache, config.kernel, config.h, config.gravity);
    if config.density_diffusion > 0.0 {
        density_diffusion_pass(&mut cache, config.kernel, config.h, config.gravity, config.density_diffusion);
    }
}

/// Density diffusion, added to the rates of the pair pass (see the module doc).
pub fn density_diffusion_pass<V: Vector>(
    cache: &mut ParticleCache<V>,
    kernel: KernelKind,
    h: f64,
    g: V,
    delta: f64,
) {
    with_kernel!(kernel, h, V::DIM, |k| diffusion(cache, k, g, delta))
}

fn diffusion<V: Vector, K: Kernel>(cache: &mut ParticleCache<V>, kernel: K, g: V, delta: f64) {
    let ParticleCache { pos, rates, materials, grid, records, .. } = cache;
    let (pos, materials, grid, recs) = (&*pos, &*materials, &*grid, &*records);
    let h = kernel.h();
    let s2 = kernel.support() * kernel.support();
    let eps_h2 = EPS * h * h;
    rates.par_iter_mut().with_min_len(MIN_CHUNK).enumerate().for_each(|(i, out)| {
        let ri = recs[i];
        let mi = materials[ri.mat as usize];
        if mi.boundary || !mi.diffusive {
            return;
        }
        let k = delta * h * mi.c0;
        let hydro = mi.rho0 / (mi.c0 * mi.c0);
        let xi = pos[i];
        let mut d_rho = 0.0;
        grid.for_each_candidate(i, |j| {
            let d = grid.min_image(xi - pos[j]);
            let r2 = d.length_squared();
            if r2 >= s2 || j == i {
                return;
            }
            let rj = recs[j];
            let mj = materials[rj.mat as usize];
            if mj.boundary || !mj.diffusive || mj.group != mi.group {
                return;
            }
            let grad = d * kernel.grad_factor(r2.sqrt());
            // x_ji = −d; the hydrostatic part ρ₀ g·x_ji / c₀² is removed (Fourtakas et al. 2019)
            let drho_dyn = (rj.rho - ri.rho) - hydro * g.dot(-d);
            d_rho += 2.0 * drho_dyn * (-d).dot(grad) / (r2 + eps_h2) * rj.m / rj.rho;
        });
        out.drho += k * d_rho;
    });
}

/// The work of [`pair_forces`] on plain data.
pub fn pair_forces_pass<V: Vector>(cache: &mut ParticleCache<V>, kernel: KernelKind, h: f64, gravity: V) {
    with_kernel!(kernel, h, V::DIM, |k| pair_pass(cache, k, gravity))
}

/// σ·∇W for σ = −p δ + s, in `V`'s space: −p ∇W + s·∇W.
#[inline(always)]
fn stress_dot<V: Vector>(s: &SymTensor, g: V) -> V {
    V::from3(s.mul_vec3(g.to3()))
}

/// The pair pass over the whole cache with kernel `kernel` and body force `gravity`.
pub fn pair_pass<V: Vector, K: Kernel>(cache: &mut ParticleCache<V>, kernel: K, gravity: V) {
    let ParticleCache {
        pos,
        vel,
        vel_visc,
        mass,
        rho,
        p,
        c,
        stress,
        rates,
        materials,
        has_stress,
        grid,
        mat,
        records,
        art_stress,
        art_stress_inv_wdx,
        ..
    } = cache;
    let art: &[SymTensor] = art_stress;
    let art_on = art.len() == pos.len() && *art_stress_inv_wdx > 0.0;
    let inv_wdx = *art_stress_inv_wdx;
    records.resize(pos.len(), NeighbourRecord::default());
    records.par_iter_mut().with_min_len(4 * MIN_CHUNK).enumerate().for_each(|(i, r)| {
        *r = NeighbourRecord {
            v: vel[i],
            m: mass[i],
            rho: rho[i],
            pr2: p[i] / (rho[i] * rho[i]),
            c: c[i],
            mat: mat[i] as u32,
        }
    });
    let (pos, vel_visc, stress, materials, grid, recs) =
        (&*pos, &*vel_visc, &*stress, &*materials, &*grid, &*records);
    let has_stress = *has_stress;
    let h = kernel.h();
    let s2 = kernel.support() * kernel.support();
    let eps_h2 = EPS * h * h;
    let any_morris = materials.iter().any(|m| m.morris_mu > 0.0);
    rates.par_iter_mut().with_min_len(MIN_CHUNK).enumerate().for_each(|(i, out)| {
        let ri = recs[i];
        let mi = materials[ri.mat as usize];
        if mi.boundary {
            *out = Rates::default();
            return;
        }
        let xi = pos[i];
        let si_r2 = stress[i] * (1.0 / (ri.rho * ri.rho));
        let mut acc = V::ZERO;
        let mut drho = 0.0;
        let mut max_phi: f64 = 0.0;
        grid.for_each_candidate(i, |j| {
            let d = grid.min_image(xi - pos[j]);
            let r2 = d.length_squared();
            if r2 >= s2 || j == i {
                return;
            }
            let rj = recs[j];
            let mj = materials[rj.mat as usize];
            if !(mj.boundary || mj.group == mi.group) {
                return;
            }
            let grad = d * kernel.grad_factor(r2.sqrt());
            let vij = ri.v - rj.v;
            let m = rj.m;
            // Eq. 19
            drho += m * vij.dot(grad);
            // Eq. 22, pressure part, and Eqs. 38–40
            let vx = vij.dot(d);
            let mut scalar = ri.pr2 + rj.pr2;
            if vx < 0.0 {
                let phi = h * vx / (r2 + eps_h2);
                max_phi = max_phi.max(-phi);
                let alpha = 0.5 * (mi.alpha + mj.alpha);
                let beta = 0.5 * (mi.beta + mj.beta);
                scalar += (-alpha * 0.5 * (ri.c + rj.c) * phi + beta * phi * phi) * (2.0 / (ri.rho + rj.rho));
            }
            acc -= grad * (m * scalar);
            if has_stress {
                let sj_r2 = stress[j] * (1.0 / (rj.rho * rj.rho));
                acc += stress_dot(&(si_r2 + sj_r2), grad) * m;
                if art_on {
                    let f = kernel.w(r2.sqrt()) * inv_wdx;
                    let f2 = f * f;
                    acc += stress_dot(&(art[i] + art[j]), grad) * (m * f2 * f2);
                }
            }
            if any_morris {
                let mu = mi.morris_mu + mj.morris_mu;
                if mu > 0.0 {
                    let vv = vel_visc[i] - vel_visc[j];
                    acc += vv * (m * mu * d.dot(grad) / (ri.rho * rj.rho * (r2 + eps_h2)));
                }
            }
        });
        *out = Rates { acc: acc + gravity, drho, max_phi };
    });
}
