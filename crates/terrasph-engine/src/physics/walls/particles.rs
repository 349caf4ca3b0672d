//! Fixed wall particles with the boundary condition of Adami, Hu & Adams (2012).

use crate::ground::boundary_rows::BoundaryFluidRows;
use crate::ground::cache::ParticleCache;
use crate::ground::config::SimConfig;
use crate::ground::kernel::with_kernel;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::interface::ExtrapolatedPressure;
use terrasph_core::{Kernel, KernelKind, SymTensor, Tait, Vector};

/// The fluid whose state the wall particles mirror.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct WallParticleModel<V: Vector> {
    /// Equation of state of the water next to the walls (None in a scene without water: the
    /// wall density is then ρ₀ of the mirrored soil).
    pub tait: Option<Tait>,
    /// Reference density of the mirrored material \[kg/m³\].
    pub rho0: f64,
    /// Sound speed of the mirrored material \[m/s\].
    pub c0: f64,
    /// The first wall particle's id: the tables below are by id − `first_id` (the wall
    /// particles' ids follow the bodies'), so that they hold the walls only.
    pub(crate) first_id: u64,
    /// By wall particle: tan δ of the soil–wall friction angle (∞: no cap).
    pub(crate) friction_by_wall: Vec<f64>,
    /// Whether walls are no-slip (else free slip), for every wall particle.
    pub no_slip: bool,
    /// By wall particle: the wall's unit normal into the fluid and the particle's depth
    /// behind the wall surface \[m\]; `None` where unknown.
    pub(crate) normal_by_wall: Vec<Option<(V, f64)>>,
    /// Spacing dx \[m\] (floor of the fluid distance in the no-slip mirror).
    pub dx: f64,
    /// By wall particle: its acceleration a_w \[m/s²\] in the (g − a_w) of
    /// Eq. 27, the centripetal acceleration of a turning wall (written each evaluation by
    /// `motion::move_walls`); empty when no wall turns (then a_w = 0 everywhere: the
    /// translations are piecewise linear in time).
    pub(crate) accel_by_wall: Vec<V>,
}

impl<V: Vector> WallParticleModel<V> {
    /// The index of particle `id` in the by-wall-particle tables (None before the walls').
    #[inline]
    pub fn slot(&self, id: u64) -> Option<usize> {
        id.checked_sub(self.first_id).map(|k| k as usize)
    }
    /// The normal and depth of wall particle `id` (None where unknown or not a wall's).
    #[inline]
    pub fn normal(&self, id: u64) -> Option<(V, f64)> {
        self.slot(id).and_then(|k| self.normal_by_wall.get(k).copied().flatten())
    }
    /// tan δ of wall particle `id` (∞ for any other particle).
    #[inline]
    pub fn friction(&self, id: u64) -> f64 {
        self.slot(id).and_then(|k| self.friction_by_wall.get(k).copied()).unwrap_or(f64::INFINITY)
    }
    /// a_w of wall particle `id` (None when no wall turns).
    #[inline]
    pub fn accel(&self, id: u64) -> Option<V> {
        self.slot(id).and_then(|k| self.accel_by_wall.get(k).copied())
    }
}

/// The unit normal into the fluid of every wall particle, in the cache's sorted order (zero
/// for a particle that is not a wall particle or whose normal is unknown). Written by
/// [`extrapolate_wall_state`] every step; the pair pass reads it for the soil limiter's wall
/// factor (`pair_forces::wall_factor`; docs/physics.md, Artificial viscosity).
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct WallNormals<V: Vector> {
    /// n_w \[-\] per particle of the cache.
    pub n: Vec<V>,
}

/// Largest ratio d_w/d_f of the no-slip mirror (Morris et al. 1997 cap β at 1.5 on
/// 1 + d_w/d_f for one particle; here it applies to the kernel-averaged fluid).
pub const MAX_MIRROR_RATIO: f64 = 6.0;

/// System (`Stress/Boundary`): for each wall particle w, from the fluid particles f around it
/// (Adami et al. 2012, Eqs. 22, 27):
/// p_w = (Σ_f p_f W_wf + (g − a_w)·Σ_f ρ_f x_wf W_wf) / Σ_f W_wf \[Pa\], clamped at ≥ 0 so a wall
/// never pulls fluid; ρ_w from the fluid's Tait equation inverted \[kg/m³\]; and the velocity
/// for viscous terms. No slip: Adami's 2 v_w − ṽ_w (Eq. 22), ṽ_w = Σ_f v_f W_wf / Σ_f W_wf,
/// extended by the distance ratio of Morris, Fox & Zhu (1997):
/// v_visc = v_w + (d_w / d̄_f)(v_w − ṽ_w), with d_w the wall particle's depth behind the wall
/// surface and d̄_f the kernel-averaged distance of the fluid in front of it (exact for a
/// linear profile; plain Adami puts every layer at 2 v_w − ṽ_w, which slips). Free slip: ṽ_w,
/// so no shear crosses the wall. v_w is the wall particle's own velocity (cache `vel`): zero
/// for a fixed wall, ḋ(t) + ω × (x − c) for a moving one ([`super::motion`]); a_w = 0 for a
/// translation (piecewise linear in time), the centripetal ω × (ω × (x − c)) for a turning wall
/// ([`WallParticleModel::accel`]). Reads cache positions, velocities, densities,
/// pressures and the neighbour list (through [`BoundaryFluidRows`], derived again when the list
/// was rebuilt); writes the wall particles' cache pressure, density, sound speed and
/// `vel_visc`, and their normals into [`WallNormals`].
pub fn extrapolate_wall_state<V: Vector>(
    mut cache: ResMut<ParticleCache<V>>,
    model: Res<WallParticleModel<V>>,
    config: Res<SimConfig<V>>,
    mut normals: ResMut<WallNormals<V>>,
    mut rows: ResMut<BoundaryFluidRows>,
) {
    extrapolate_pass(&mut cache, &model, &mut rows, config.gravity, config.kernel, config.h);
    wall_normals(&cache, &model, &mut normals.n);
}

/// System (`Stress/Boundary`, after [`extrapolate_wall_state`]; a decomposed run only): the
/// ghost wall particles get their owners' extrapolated pressure, density, `vel_visc` and stress
/// (`services::halo::refresh_rows`), so the fluid's passes read at a ghost wall particle what
/// one process computes, and the halo needs no support for the extrapolation. Reads and
/// writes those cache columns of the wall rows.
pub fn refresh_extrapolated_rows<V: Vector>(world: &mut World) {
    let values = crate::services::halo::RowValues::<V> {
        per_row: 2 + V::DIM + 6,
        read: |c, i, out| {
            out.extend([c.p[i], c.rho[i]]);
            out.extend((0..V::DIM).map(|a| c.vel_visc[i].get(a)));
            out.extend(c.stress[i].to_array());
        },
        write: |c, i, v| {
            (c.p[i], c.rho[i]) = (v[0], v[1]);
            for a in 0..V::DIM {
                c.vel_visc[i].set(a, v[2 + a]);
            }
            c.stress[i] = SymTensor::from_array(&v[2 + V::DIM..]);
        },
    };
    crate::services::halo::refresh_rows(world, values, &|c, i| c.materials[c.mat[i] as usize].boundary);
}

/// Fill `out` with the unit normal of every wall particle of `cache` (zero elsewhere).
pub fn wall_normals<V: Vector>(cache: &ParticleCache<V>, model: &WallParticleModel<V>, out: &mut Vec<V>) {
    out.clear();
    out.resize(cache.len(), V::ZERO);
    for &w in &cache.boundary {
        let w = w as usize;
        if let Some((n, _)) = model.normal(cache.id[w]) {
            out[w] = n;
        }
    }
}

/// The work of [`extrapolate_wall_state`] on plain data: gravity `g` \[m/s²\], smoothing
/// length `h` \[m\]; `rows` the wall particles' fluid neighbours, refreshed here when the
/// neighbour list changed.
pub fn extrapolate_pass<V: Vector>(
    cache: &mut ParticleCache<V>,
    model: &WallParticleModel<V>,
    rows: &mut BoundaryFluidRows,
    g: V,
    kernel: KernelKind,
    h: f64,
) {
    rows.refresh(cache);
    with_kernel!(kernel, h, V::DIM, |k| pass(cache, model, rows, g, k))
}

/// The extrapolated state of one wall particle.
#[derive(Clone, Copy, Debug)]
struct WallState<V: Vector> {
    p: f64,
    rho: f64,
    stress: SymTensor,
    v_visc: V,
}

fn pass<V: Vector, K: Kernel>(
    cache: &mut ParticleCache<V>,
    model: &WallParticleModel<V>,
    rows: &BoundaryFluidRows,
    g: V,
    kernel: K,
) {
    let s2 = kernel.support() * kernel.support();
    let results: Vec<Option<WallState<V>>> = {
        let cache = &*cache;
        cache
            .boundary
            .par_iter()
            .with_min_len(128)
            .map(|&w| {
                let w = w as usize;
                let row = rows.row(w);
                if row.is_empty() {
                    return None;
                }
                let xw = cache.pos[w];
                let (mut e, mut sv, mut sx) = (ExtrapolatedPressure::default(), V::ZERO, V::ZERO);
                let mut ss = SymTensor::ZERO;
                // the listed neighbours that are not boundary particles, in the list's order
                for &f in row {
                    let f = f as usize;
                    let d = cache.grid.min_image(xw - cache.pos[f]);
                    let r2 = d.length_squared();
                    if r2 >= s2 {
                        continue;
                    }
                    let wk = kernel.w(r2.sqrt());
                    e.add(cache.p[f], cache.rho[f], d, wk);
                    sv += cache.vel[f] * wk;
                    sx += d * wk;
                    ss += cache.stress[f] * wk;
                }
                let sw = e.weight;
                if sw <= 0.0 {
                    return None;
                }
                // (g − a_w) of Eq. 27: a_w non-zero on turning walls only
                let p = match model.accel(cache.id[w]) {
                    Some(a) => e.value(g - a),
                    None => e.value(g),
                };
                let v_tilde = sv / sw;
                let normal = model.normal(cache.id[w]);
                let ratio = match normal {
                    Some((n, depth)) => {
                        // centroid of the fluid weights: x_w − Σ x_wf W / Σ W
                        let d_fluid = (-(sx / sw)).dot(n) - depth;
                        (depth / d_fluid.max(0.25 * model.dx)).min(MAX_MIRROR_RATIO)
                    }
                    None => 1.0,
                };
                // the wall's own velocity v_w (zero for a fixed wall, ḋ(t) for a moving one)
                let v_wall = cache.vel[w];
                let v_visc = if model.no_slip { v_wall * (1.0 + ratio) - v_tilde * ratio } else { v_tilde };
                // Deviatoric stress: Shepard average (the soil's shear carries into the wall),
                // with the shear traction on the wall plane capped by the wall friction.
                let mut stress = ss * (1.0 / sw);
                let tan_delta = model.friction(cache.id[w]);
                if let (Some((n, _)), true) = (normal, tan_delta.is_finite()) {
                    stress = if V::DIM == 3 {
                        cap_wall_shear_3d(stress, p, n.to3(), tan_delta)
                    } else {
                        cap_wall_shear(stress, p, n.to3(), tan_delta)
                    };
                }
                let rho = model.tait.map_or(model.rho0, |t| t.density(p));
                Some(WallState { p, rho, stress, v_visc })
            })
            .collect()
    };
    for (k, state) in results.into_iter().enumerate() {
        let w = cache.boundary[k] as usize;
        let st =
            state.unwrap_or(WallState { p: 0.0, rho: model.rho0, stress: SymTensor::ZERO, v_visc: V::ZERO });
        cache.p[w] = st.p;
        cache.rho[w] = st.rho;
        cache.c[w] = model.c0;
        cache.vel_visc[w] = st.v_visc;
        cache.stress[w] = st.stress;
    }
}

/// Cap the shear traction of σ = −p δ + s on the plane of unit normal `n` (in the xy plane)
/// at tan δ times the normal compression (Coulomb friction, no adhesion): with t ⊥ n,
/// σ_nt = t·σ·n is limited to tan δ · max(−σ_nn, 0) by adding Δ (n⊗t + t⊗n) to s (trace-free).
pub fn cap_wall_shear(s: SymTensor, p: f64, n: glam::DVec3, tan_delta: f64) -> SymTensor {
    let t = glam::DVec3::new(-n.y, n.x, 0.0);
    let sigma = s - SymTensor::isotropic(p);
    let s_nt = t.dot(sigma.mul_vec3(n));
    let s_nn = n.dot(sigma.mul_vec3(n));
    let limit = tan_delta * (-s_nn).max(0.0);
    if s_nt.abs() <= limit {
        return s;
    }
    let delta = s_nt.signum() * limit - s_nt;
    let nt = SymTensor {
        xx: 2.0 * n.x * t.x,
        yy: 2.0 * n.y * t.y,
        zz: 0.0,
        xy: n.x * t.y + n.y * t.x,
        yz: 0.0,
        xz: 0.0,
    };
    s + nt * delta
}

/// The 3D form of [`cap_wall_shear`]: the whole tangential traction τ = σn − (n·σn) n on the
/// plane of unit normal `n` is capped at tan δ · max(−σ_nn, 0) (Coulomb friction, no adhesion),
/// keeping its direction, by adding (r − 1)(n⊗τ + τ⊗n) to s (trace-free since τ ⊥ n; it changes
/// σn by (r − 1)τ and nothing else of the traction), r = limit/|τ|. The 2D form caps the one
/// tangent of the x–y plane, which misses a 3D wall's shear along any other tangent.
pub fn cap_wall_shear_3d(s: SymTensor, p: f64, n: glam::DVec3, tan_delta: f64) -> SymTensor {
    let sigma = s - SymTensor::isotropic(p);
    let traction = sigma.mul_vec3(n);
    let s_nn = n.dot(traction);
    let tau = traction - n * s_nn;
    let (magnitude, limit) = (tau.length(), tan_delta * (-s_nn).max(0.0));
    if magnitude <= limit {
        return s;
    }
    let k = limit / magnitude - 1.0;
    let sym = SymTensor {
        xx: 2.0 * n.x * tau.x,
        yy: 2.0 * n.y * tau.y,
        zz: 2.0 * n.z * tau.z,
        xy: n.x * tau.y + n.y * tau.x,
        yz: n.y * tau.z + n.z * tau.y,
        xz: n.x * tau.z + n.z * tau.x,
    };
    s + sym * k
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wall_shear_is_capped_by_friction_along_every_tangent_in_3d() {
        // floor (normal +y): σ_yy = −10 kPa, shear 6 kPa along x and 8 kPa along z (|τ| = 10 kPa);
        // tan δ = 0.5 allows 5 kPa, so both shrink by half, the direction kept
        let s = SymTensor { xx: 0.0, yy: -2000.0, zz: 2000.0, xy: 6000.0, yz: 8000.0, xz: 300.0 };
        let p = 8000.0;
        let capped = cap_wall_shear_3d(s, p, glam::DVec3::Y, 0.5);
        assert!((capped.xy - 3000.0).abs() < 1e-9 && (capped.yz - 4000.0).abs() < 1e-9, "{capped:?}");
        assert_eq!((capped.yy, capped.xz), (s.yy, s.xz), "normal stress and in-plane shear kept");
        assert!((capped.trace() - s.trace()).abs() < 1e-9);
        // an oblique wall: afterwards |τ| = tan δ · (−σ_nn) exactly
        let n = glam::DVec3::new(0.3, 0.9, -0.2).normalize();
        let c = cap_wall_shear_3d(s, p, n, 0.3);
        let t = (c - SymTensor::isotropic(p)).mul_vec3(n);
        let (snn, tau) = (n.dot(t), (t - n * n.dot(t)).length());
        let before = (s - SymTensor::isotropic(p)).mul_vec3(n);
        assert!((snn - n.dot(before)).abs() < 1e-9, "σ_nn kept");
        assert!((tau - 0.3 * (-snn)).abs() < 1e-9, "|τ| {tau} vs {}", 0.3 * -snn);
        // the 2D form misses the z shear: |τ| stays above the limit
        let old = cap_wall_shear(s, p, glam::DVec3::Y, 0.5);
        assert!((old.yz - 8000.0).abs() < 1e-12);
        // within the limit: untouched
        assert_eq!(cap_wall_shear_3d(s, p, glam::DVec3::Y, 2.0), s);
    }

    #[test]
    fn wall_shear_is_capped_by_friction() {
        // floor (normal +y): σ_yy = −10 kPa, σ_xy = 8 kPa; tan δ = 0.5 allows 5 kPa
        let s = SymTensor { xx: 0.0, yy: -2000.0, zz: 2000.0, xy: 8000.0, ..SymTensor::ZERO };
        let p = 8000.0; // σ_yy = −p + s_yy = −10 kPa
        let capped = cap_wall_shear(s, p, glam::DVec3::Y, 0.5);
        assert!((capped.xy.abs() - 5000.0).abs() < 1e-9, "{capped:?}");
        assert_eq!(capped.yy, s.yy);
        assert!((capped.trace() - s.trace()).abs() < 1e-12);
        // within the limit: untouched
        assert_eq!(cap_wall_shear(s, p, glam::DVec3::Y, 1.0), s);
    }
}
