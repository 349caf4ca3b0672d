//! Fixed wall particles with the boundary condition of Adami, Hu & Adams (2012).

use crate::cache::ParticleCache;
use crate::config::SimConfig;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::{CubicSpline, Kernel, KernelKind, Tait, Vector, WendlandC2};

/// The fluid whose state the wall particles mirror.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct WallParticleModel<V: Vector> {
    /// Equation of state of the fluid next to the walls.
    pub tait: Tait,
    /// Whether walls are no-slip (else free slip), for every wall particle.
    pub no_slip: bool,
    /// By particle id: the wall's unit normal into the fluid and the particle's depth behind
    /// the wall surface \[m\]; `None` where unknown.
    pub normal_by_id: Vec<Option<(V, f64)>>,
    /// Spacing dx \[m\] (floor of the fluid distance in the no-slip mirror).
    pub dx: f64,
}

/// Largest ratio d_w/d_f of the no-slip mirror (Morris et al. 1997 cap β at 1.5 on
/// 1 + d_w/d_f for one particle; here it applies to the kernel-averaged fluid).
pub const MAX_MIRROR_RATIO: f64 = 6.0;

/// System (`Stress/Boundary`): for each wall particle w, from the fluid particles f around it
/// (Adami et al. 2012, Eqs. 22, 27):
/// p_w = (Σ_f p_f W_wf + (g − a_w)·Σ_f ρ_f x_wf W_wf) / Σ_f W_wf \[Pa\], clamped at ≥ 0 so a wall
/// never pulls fluid; ρ_w from the fluid's Tait equation inverted \[kg/m³\]; and the velocity
/// for viscous terms. No slip: Adami's 2 v_w − ṽ_w, ṽ_w = Σ_f v_f W_wf / Σ_f W_wf, extended by
/// the distance ratio of Morris, Fox & Zhu (1997): v_w = −(d_w / d̄_f) ṽ_w, with d_w the wall
/// particle's depth behind the wall surface and d̄_f the kernel-averaged distance of the
/// fluid in front of it (exact for a linear profile; plain Adami puts every layer at −ṽ_w,
/// which slips). Free slip: ṽ_w, so no shear crosses the wall. Fixed walls: v_w = a_w = 0.
/// Reads cache positions, velocities, densities, pressures; writes the wall particles'
/// cache pressure, density, sound speed and `vel_visc`.
pub fn extrapolate_wall_state<V: Vector>(
    mut cache: ResMut<ParticleCache<V>>,
    model: Res<WallParticleModel<V>>,
    config: Res<SimConfig<V>>,
) {
    extrapolate_pass(&mut cache, &model, config.gravity, config.kernel, config.h);
}

/// The work of [`extrapolate_wall_state`] on plain data: gravity `g` \[m/s²\], smoothing
/// length `h` \[m\].
pub fn extrapolate_pass<V: Vector>(
    cache: &mut ParticleCache<V>,
    model: &WallParticleModel<V>,
    g: V,
    kernel: KernelKind,
    h: f64,
) {
    match kernel {
        KernelKind::CubicSpline => pass(cache, model, g, CubicSpline::new(h, V::DIM)),
        KernelKind::WendlandC2 => pass(cache, model, g, WendlandC2::new(h, V::DIM)),
    }
}

fn pass<V: Vector, K: Kernel>(cache: &mut ParticleCache<V>, model: &WallParticleModel<V>, g: V, kernel: K) {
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
                let (mut sw, mut sp, mut srx, mut sv, mut sx) = (0.0, 0.0, V::ZERO, V::ZERO, V::ZERO);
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
                    sx += d * wk;
                });
                if sw > 0.0 {
                    let p = ((sp + g.dot(srx)) / sw).max(0.0);
                    let v_tilde = sv / sw;
                    let ratio = match model.normal_by_id.get(cache.id[w] as usize) {
                        Some(Some((n, depth))) => {
                            // centroid of the fluid weights: x_w − Σ x_wf W / Σ W
                            let d_fluid = (-(sx / sw)).dot(*n) - depth;
                            (depth / d_fluid.max(0.25 * model.dx)).min(MAX_MIRROR_RATIO)
                        }
                        _ => 1.0,
                    };
                    let v_visc = if model.no_slip { -v_tilde * ratio } else { v_tilde };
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
