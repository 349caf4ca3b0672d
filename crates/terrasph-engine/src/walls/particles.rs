//! Fixed wall particles with the boundary condition of Adami, Hu & Adams (2012).

use crate::cache::ParticleCache;
use crate::config::SimConfig;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::{CubicSpline, Kernel, KernelKind, Tait, Vector, WendlandC2};

/// The fluid whose state the wall particles mirror.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct WallParticleModel {
    /// Equation of state of the fluid next to the walls.
    pub tait: Tait,
    /// Whether walls are no-slip (else free slip), for every wall particle.
    pub no_slip: bool,
}

/// System (`Stress/Boundary`): for each wall particle w, from the fluid particles f around it
/// (Adami et al. 2012, Eqs. 22, 27):
/// p_w = (Σ_f p_f W_wf + (g − a_w)·Σ_f ρ_f x_wf W_wf) / Σ_f W_wf [Pa], clamped at ≥ 0 so a wall
/// never pulls fluid; ρ_w from the fluid's Tait equation inverted [kg/m³]; and the velocity
/// for viscous terms 2 v_w − ṽ_w with ṽ_w = Σ_f v_f W_wf / Σ_f W_wf (no slip; free slip uses
/// ṽ_w, so no shear crosses the wall). Fixed walls: v_w = a_w = 0.
/// Reads cache positions, velocities, densities, pressures; writes the wall particles'
/// cache pressure, density, sound speed and `vel_visc`.
pub fn extrapolate_wall_state<V: Vector>(
    mut cache: ResMut<ParticleCache<V>>,
    model: Res<WallParticleModel>,
    config: Res<SimConfig<V>>,
) {
    extrapolate_pass(&mut cache, &model, config.gravity, config.kernel, config.h);
}

/// The work of [`extrapolate_wall_state`] on plain data: gravity `g` [m/s²], smoothing
/// length `h` [m].
pub fn extrapolate_pass<V: Vector>(
    cache: &mut ParticleCache<V>,
    model: &WallParticleModel,
    g: V,
    kernel: KernelKind,
    h: f64,
) {
    match kernel {
        KernelKind::CubicSpline => pass(cache, model, g, CubicSpline::new(h, V::DIM)),
        KernelKind::WendlandC2 => pass(cache, model, g, WendlandC2::new(h, V::DIM)),
    }
}

fn pass<V: Vector, K: Kernel>(cache: &mut ParticleCache<V>, model: &WallParticleModel, g: V, kernel: K) {
    let s2 = kernel.support() * kernel.support();
    let c0 = model.tait.c0();
    let results: Vec<(f64, f64, V)> = {
        let cache = &*cache;
        cache
            .boundary
            .par_iter()
            .with_min_len(128)
            .map(|&w| {
                let w = w as usize;
                let xw = cache.pos[w];
                let (mut sw, mut sp, mut srx, mut sv) = (0.0, 0.0, V::ZERO, V::ZERO);
                cache.grid.for_each_candidate(w, |f| {
                    if cache.materials[cache.mat[f] as usize].boundary {
                        return;
                    }
                    let d = cache.grid.min_image(xw - cache.pos[f]);
                    let r2 = d.length_squared();
                    if r2 >= s2 {
                        return;
                    }
                    let wk = kernel.w(r2.sqrt());
                    sw += wk;
                    sp += cache.p[f] * wk;
                    srx += d * (cache.rho[f] * wk);
                    sv += cache.vel[f] * wk;
                });
                if sw > 0.0 {
                    let p = ((sp + g.dot(srx)) / sw).max(0.0);
                    let v_tilde = sv / sw;
                    let v_visc = if model.no_slip { -v_tilde } else { v_tilde };
                    (p, model.tait.density(p), v_visc)
                } else {
                    (0.0, model.tait.rho0, V::ZERO)
                }
            })
            .collect()
    };
    for (k, &w) in cache.boundary.clone().iter().enumerate() {
        let (p, rho, v) = results[k];
        let w = w as usize;
        cache.p[w] = p;
        cache.rho[w] = rho;
        cache.c[w] = c0;
        cache.vel_visc[w] = v;
    }
}
