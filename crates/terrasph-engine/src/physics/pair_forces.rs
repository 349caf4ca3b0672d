//! The core pair pass, stage [`crate::ForcesSet::Pairs`]: for every non-boundary particle,
//! in one loop over its neighbours (same interaction group, or boundary):
//! - continuity, Dρ_i/Dt = Σ_j m_j v_ij · ∇_i W_ij (Bui et al. 2007, Eq. 19) \[kg/m³/s\];
//! - momentum, Dv_i/Dt = Σ_j m_j (σ_i/ρ_i² + σ_j/ρ_j² − Π_ij δ) · ∇_i W_ij + g (Eq. 22 with
//!   the artificial viscosity Π of Eqs. 38–40, scaled by the soil plugin's limiter
//!   [`ViscositySwitchFactors`] where it has one, docs/physics.md; σ = −p δ + s, Eq. 26) \[m/s²\];
//! - optionally density diffusion (Molteni & Colagrossi 2009, with the hydrostatic correction of
//!   Fourtakas et al. 2019) between particles of diffusive materials of one group:
//!   Dρ_i += δ h c₀ Σ_j 2 [(ρ_j − ρ_i) − ρ₀ g·x_ji / c₀²] (x_ji·∇_i W_ij)/(r_ij² + 0.01 h²) m_j/ρ_j;
//! - optionally the artificial stress against the tensile instability (Monaghan 2000; Gray,
//!   Monaghan & Swift 2001): Σ_j m_j f_ij⁴ (R_i + R_j)·∇_i W_ij, f_ij = W(r_ij)/W(dx);
//! - optionally the laminar viscosity of Morris, Fox & Zhu (1997, Eq. 8),
//!   Σ_j m_j (μ_i + μ_j) x_ij·∇_i W_ij / (ρ_i ρ_j (r_ij² + 0.01 h²)) v_ij.
//!
//! Reads the cache's positions, velocities, masses, densities, pressures, sound speeds and
//! stresses, and the plugins' state of the optional terms with static types
//! ([`PluginTerms`]: the water plugin's [`WaterPairTerms`], the soil plugin's
//! [`ArtificialStress`]); writes the cache's `rates` (and its scratch `records`, `stress_r2`).
//! Each particle sums its own neighbours in the grid's fixed order, so the result is
//! bit-identical for any number of threads.

use crate::ground::cache::{NeighbourRecord, PairMaterial, ParticleCache, Rates};
use crate::ground::config::SimConfig;
use crate::ground::kernel::with_kernel;
use crate::physics::soil::state::ArtificialStress;
use crate::physics::soil::switch::ViscositySwitchFactors;
use crate::physics::walls::WallNormals;
use crate::physics::water::state::WaterPairTerms;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::artificial_viscosity::EPS;
use terrasph_core::{CellGrid, Kernel, KernelKind, NeighbourList, SymTensor, Vector};

/// Rayon granularity: particles per task.
pub const MIN_CHUNK: usize = 256;

/// The plugins' state the fused pair pass reads, with static types (no type-erased columns in
/// the hot loop): the water plugin's Morris viscosity and diffusive flags per material, the
/// soil plugin's artificial stress and limiter per particle, the walls' normals. `None` (or
/// empty): that plugin is not in the scene, and its terms are off.
#[derive(Clone, Copy, Debug)]
pub struct PluginTerms<'a, V: Vector> {
    /// The water plugin's terms ([`WaterPairTerms`]).
    pub water: Option<&'a WaterPairTerms>,
    /// The soil plugin's artificial stress ([`ArtificialStress`]).
    pub soil: Option<&'a ArtificialStress>,
    /// The soil plugin's limiter of Π ([`ViscositySwitchFactors`]; `None` or empty: Π of
    /// Eq. 38 unscaled).
    pub soil_switch: Option<&'a ViscositySwitchFactors>,
    /// The wall particles' normals ([`WallNormals`], cache order; empty: none known).
    pub wall_normals: &'a [V],
}

/// System: run the pair pass with the scene's kernel (and density diffusion when
/// `SimConfig::density_diffusion` > 0). Reads the [`ParticleCache`], the config and the
/// plugins' [`PluginTerms`]; writes the cache's `rates`, `records` and (with stress) `stress_r2`.
pub fn pair_forces<V: Vector>(
    mut cache: ResMut<ParticleCache<V>>,
    config: Res<SimConfig<V>>,
    water: Option<Res<WaterPairTerms>>,
    soil: Option<Res<ArtificialStress>>,
    soil_switch: Option<Res<ViscositySwitchFactors>>,
    wall_normals: Option<Res<WallNormals<V>>>,
) {
    let terms = PluginTerms {
        water: water.as_deref(),
        soil: soil.as_deref(),
        soil_switch: soil_switch.as_deref(),
        wall_normals: wall_normals.as_deref().map_or(&[], |w| &w.n),
    };
    pair_forces_pass(&mut cache, terms, config.kernel, config.h, config.gravity);
    if config.density_diffusion > 0.0 {
        density_diffusion_pass(
            &mut cache,
            terms.water,
            config.kernel,
            config.h,
            config.gravity,
            config.density_diffusion,
        );
    }
}

/// Density diffusion, added to the rates of the pair pass (see the module doc), between the
/// particles that `water` marks diffusive; nothing without the water plugin's terms.
pub fn density_diffusion_pass<V: Vector>(
    cache: &mut ParticleCache<V>,
    water: Option<&WaterPairTerms>,
    kernel: KernelKind,
    h: f64,
    g: V,
    delta: f64,
) {
    let Some(water) = water else { return };
    if water.diffusive.len() != cache.materials.len() {
        debug_assert!(false, "the water terms do not cover the cache's materials");
        return;
    }
    with_kernel!(kernel, h, V::DIM, |k| diffusion(cache, &water.diffusive, k, g, delta))
}

fn diffusion<V: Vector, K: Kernel>(
    cache: &mut ParticleCache<V>,
    diffusive: &[bool],
    kernel: K,
    g: V,
    delta: f64,
) {
    let ParticleCache { pos, rates, materials, grid, neighbours, records, .. } = cache;
    let neighbours = &*neighbours;
    let (pos, materials, grid, recs) = (&*pos, &*materials, &*grid, &*records);
    let h = kernel.h();
    let s2 = kernel.support() * kernel.support();
    let eps_h2 = EPS * h * h;
    rates.par_iter_mut().with_min_len(MIN_CHUNK).enumerate().for_each(|(i, out)| {
        let ri = recs[i];
        let mi = materials[ri.mat as usize];
        if mi.boundary || !diffusive[ri.mat as usize] {
            return;
        }
        let k = delta * h * mi.c0;
        let hydro = mi.rho0 / (mi.c0 * mi.c0);
        let xi = pos[i];
        let mut d_rho = 0.0;
        neighbours.for_each(i, |j| {
            let d = grid.min_image(xi - pos[j]);
            let r2 = d.length_squared();
            if r2 >= s2 || j == i {
                return;
            }
            let rj = recs[j];
            let mj = materials[rj.mat as usize];
            if mj.boundary || !diffusive[rj.mat as usize] || mj.group != mi.group {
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

/// The work of [`pair_forces`] on plain data (without density diffusion).
pub fn pair_forces_pass<V: Vector>(
    cache: &mut ParticleCache<V>,
    terms: PluginTerms<'_, V>,
    kernel: KernelKind,
    h: f64,
    gravity: V,
) {
    with_kernel!(kernel, h, V::DIM, |k| pair_pass(cache, terms, k, gravity))
}

/// σ·∇W for σ = −p δ + s, in `V`'s space: −p ∇W + s·∇W. In 2D only the in-plane entries
/// are read: the 3D product's x and y sums differ only by the terms s_xz·0 and s_yz·0, which
/// can change nothing but the sign of an exactly zero sum.
#[inline(always)]
fn stress_dot<V: Vector>(s: &SymTensor, g: V) -> V {
    if V::DIM == 2 {
        let (gx, gy) = (g.get(0), g.get(1));
        V::from3(glam::DVec3::new(s.xx * gx + s.xy * gy, s.xy * gx + s.yy * gy, 0.0))
    } else {
        V::from3(s.mul_vec3(g.to3()))
    }
}

/// The limiter's factor of Π between a soil particle of factor `f_i` and a wall particle of
/// unit normal `n` (zero: unknown), at relative velocity `v_ij` \[m/s\]:
/// max(f_i, (v_ij·n)²/|v_ij|²) while the particle approaches the wall (v_ij·n < 0), else f_i
/// (docs/physics.md, Artificial viscosity): sliding along the wall is a shear and keeps f_i,
/// a particle driven into the wall is a compression and gets up to the full Π.
#[inline]
pub fn wall_factor<V: Vector>(f_i: f64, v_ij: V, n: V) -> f64 {
    let vn = v_ij.dot(n);
    let v2 = v_ij.length_squared();
    if vn < 0.0 && v2 > 0.0 { f_i.max(vn * vn / v2) } else { f_i }
}

/// The pair pass over the whole cache with kernel `kernel`, body force `gravity` and the
/// plugins' `terms`.
pub fn pair_pass<V: Vector, K: Kernel>(
    cache: &mut ParticleCache<V>,
    terms: PluginTerms<'_, V>,
    kernel: K,
    gravity: V,
) {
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
        neighbours,
        mat,
        records,
        stress_r2,
        ..
    } = cache;
    let neighbours = &*neighbours;
    let (art, inv_wdx): (&[SymTensor], f64) = terms.soil.map_or((&[], 0.0), |a| (&a.r, a.inv_wdx));
    let art_on = art.len() == pos.len() && inv_wdx > 0.0;
    // Π_ij scaled by the soil's limiter (empty: off, Π as Eq. 38).
    let switch: &[f64] = terms.soil_switch.map_or(&[], |s| &s.f);
    let switch_on = switch.len() == pos.len();
    let normals = terms.wall_normals;
    let normals_on = switch_on && normals.len() == pos.len();
    // The Morris viscosity per material (empty without the water plugin).
    let morris_mu: &[f64] = terms.water.map_or(&[], |w| &w.morris_mu);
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
    let has_stress = *has_stress;
    if has_stress {
        // σ_j/ρ_j² once per particle, not once per pair (the same product, so the same bits)
        stress_r2.resize(pos.len(), SymTensor::ZERO);
        stress_r2.par_iter_mut().with_min_len(4 * MIN_CHUNK).enumerate().for_each(|(i, s)| {
            *s = stress[i] * (1.0 / (rho[i] * rho[i]));
        });
    }
    let (pos, vel_visc, materials, grid, recs, s_r2) =
        (&*pos, &*vel_visc, &*materials, &*grid, &*records, &*stress_r2);
    debug_assert!(morris_mu.is_empty() || morris_mu.len() == materials.len());
    let any_morris = morris_mu.len() == materials.len() && morris_mu.iter().any(|&mu| mu > 0.0);
    let pass = Pass {
        kernel,
        gravity,
        pos,
        vel_visc,
        materials,
        grid,
        recs,
        s_r2,
        neighbours,
        has_stress,
        art,
        art_on,
        inv_wdx,
        switch,
        switch_on,
        normals,
        normals_on,
        morris_mu,
    };
    // The loop is compiled once per set of terms a scene can switch on (the soil's, Morris's),
    // so that a water scene's loop carries none of the soil's: the same operations in the same
    // order for the terms that are on, so the same bits.
    let soil = has_stress || art_on || switch_on;
    let rates = &mut *rates;
    match (soil, any_morris) {
        (false, false) => pass.run::<false, false>(rates),
        (false, true) => pass.run::<false, true>(rates),
        (true, false) => pass.run::<true, false>(rates),
        (true, true) => pass.run::<true, true>(rates),
    }
}

/// What the pair pass reads, for its loop compiled per set of terms ([`Pass::run`]).
struct Pass<'a, V: Vector, K: Kernel> {
    kernel: K,
    gravity: V,
    pos: &'a [V],
    vel_visc: &'a [V],
    materials: &'a [PairMaterial],
    grid: &'a CellGrid<V>,
    recs: &'a [NeighbourRecord<V>],
    s_r2: &'a [SymTensor],
    neighbours: &'a NeighbourList,
    has_stress: bool,
    art: &'a [SymTensor],
    art_on: bool,
    inv_wdx: f64,
    switch: &'a [f64],
    switch_on: bool,
    normals: &'a [V],
    normals_on: bool,
    morris_mu: &'a [f64],
}

impl<V: Vector, K: Kernel> Pass<'_, V, K> {
    /// The rates of every particle. `SOIL`: the stress, artificial-stress and limiter terms
    /// are compiled in (each still switched by its flag); without it they must all be off.
    /// `MORRIS`: the Morris viscosity is compiled in.
    fn run<const SOIL: bool, const MORRIS: bool>(&self, rates: &mut [Rates<V>]) {
        debug_assert!(SOIL || !(self.has_stress || self.art_on || self.switch_on));
        rates.par_iter_mut().with_min_len(MIN_CHUNK).enumerate().for_each(|(i, out)| {
            *out = self.particle::<SOIL, MORRIS>(i);
        });
    }

    /// The rates of sorted particle `i` (zero for a boundary particle).
    #[inline(always)]
    fn particle<const SOIL: bool, const MORRIS: bool>(&self, i: usize) -> Rates<V> {
        let Pass { kernel, gravity, pos, vel_visc, materials, grid, recs, s_r2, neighbours, .. } = *self;
        let (has_stress, art_on, switch_on, normals_on) =
            (SOIL && self.has_stress, SOIL && self.art_on, SOIL && self.switch_on, SOIL && self.normals_on);
        let (art, inv_wdx, switch, normals, morris_mu) =
            (self.art, self.inv_wdx, self.switch, self.normals, self.morris_mu);
        let h = kernel.h();
        let s2 = kernel.support() * kernel.support();
        let eps_h2 = EPS * h * h;
        let ri = recs[i];
        let mi = materials[ri.mat as usize];
        if mi.boundary {
            return Rates::default();
        }
        let xi = pos[i];
        let si_r2 = if has_stress { s_r2[i] } else { SymTensor::ZERO };
        let mut acc = V::ZERO;
        let mut drho = 0.0;
        let mut max_phi: f64 = 0.0;
        neighbours.for_each(i, |j| {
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
                let pi = (-alpha * 0.5 * (ri.c + rj.c) * phi + beta * phi * phi) * (2.0 / (ri.rho + rj.rho));
                // Π's factor: 1, or the limiter's (docs/physics.md, Artificial viscosity)
                let f = if !switch_on {
                    1.0
                } else if !mj.boundary {
                    0.5 * (switch[i] + switch[j])
                } else if normals_on {
                    // f_i = 1 (a particle without a limiter) stays 1
                    wall_factor(switch[i], vij, normals[j])
                } else {
                    switch[i]
                };
                scalar += pi * f;
            }
            acc -= grad * (m * scalar);
            if has_stress {
                acc += stress_dot(&(si_r2 + s_r2[j]), grad) * m;
                if art_on {
                    let f = kernel.w(r2.sqrt()) * inv_wdx;
                    let f2 = f * f;
                    acc += stress_dot(&(art[i] + art[j]), grad) * (m * f2 * f2);
                }
            }
            if MORRIS {
                let mu = morris_mu[ri.mat as usize] + morris_mu[rj.mat as usize];
                if mu > 0.0 {
                    let vv = vel_visc[i] - vel_visc[j];
                    acc += vv * (m * mu * d.dot(grad) / (ri.rho * rj.rho * (r2 + eps_h2)));
                }
            }
        });
        Rates { acc: acc + gravity, drho, max_phi }
    }
}

#[cfg(test)]
mod tests {
    use super::wall_factor;
    use glam::DVec2;

    #[test]
    fn against_a_wall_the_limiter_keeps_sliding_and_lifts_to_one_for_a_head_on_approach() {
        let (f_i, up) = (0.1, DVec2::Y);
        // v_ij = v_i − v_w: sliding along the floor keeps the soil's own factor
        assert_eq!(wall_factor(f_i, DVec2::new(2.0, 0.0), up), f_i);
        // driven straight into the floor: the full Π
        assert_eq!(wall_factor(f_i, DVec2::new(0.0, -1.0), up), 1.0);
        // leaving it: f_i (Π is zero anyway while the pair separates)
        assert_eq!(wall_factor(f_i, DVec2::new(0.0, 1.0), up), f_i);
        // at 45°: cos² = 1/2
        assert!((wall_factor(f_i, DVec2::new(1.0, -1.0), up) - 0.5).abs() < 1e-15);
        // a glancing approach whose cos² is below f_i keeps f_i
        assert_eq!(wall_factor(f_i, DVec2::new(10.0, -1.0), up), f_i);
        // at rest, or with the wall's normal unknown (zero): f_i
        assert_eq!(wall_factor(f_i, DVec2::ZERO, up), f_i);
        assert_eq!(wall_factor(f_i, DVec2::new(0.0, -1.0), DVec2::ZERO), f_i);
        // a particle without a limiter (f = 1: water, a soil with `Off`) keeps the full Π
        for v in [DVec2::new(0.0, -1.0), DVec2::new(1.0, -1.0), DVec2::new(3.0, 0.0)] {
            assert_eq!(wall_factor(1.0, v, up), 1.0);
        }
    }
}
