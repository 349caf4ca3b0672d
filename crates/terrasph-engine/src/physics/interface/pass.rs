//! The interface pass (`Forces/Extra`): the pair terms of `terrasph_core::interface` between
//! water and impermeable soil.

use super::InterfaceMaterials;
use crate::ground::cache::ParticleCache;
use crate::ground::config::SimConfig;
use crate::ground::kernel::with_kernel;
use crate::physics::pair_forces::MIN_CHUNK;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::interface::{ExtrapolatedPressure, Side, pair};
use terrasph_core::{Kernel, Vector};

/// The water's pressure extrapolated to every interface soil particle (Adami et al. 2012,
/// Eq. 27) \[Pa\], by cache row (0 at every other row): written by [`interface_pressure`],
/// read by [`interface_forces`].
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct InterfacePressure {
    /// p̃_s by cache row \[Pa\].
    pub p: Vec<f64>,
}

/// System (`Forces/Extra`, before [`interface_forces`]): the water's pressure extrapolated to
/// every interface soil particle, p̃_s = Σ_a (p_a + ρ_a g·r_sa) W_sa / Σ_a W_sa over its water
/// neighbours a in the grid's fixed order (Adami et al. 2012, Eq. 27) \[Pa\]. Reads the cache's
/// positions, pressures, densities, materials and the scene's gravity; writes
/// [`InterfacePressure`].
pub fn interface_pressure<V: Vector>(
    cache: Res<ParticleCache<V>>,
    materials: Res<InterfaceMaterials>,
    config: Res<SimConfig<V>>,
    mut out: ResMut<InterfacePressure>,
) {
    out.p = with_kernel!(config.kernel, config.h, V::DIM, |k| extrapolated_pressure(
        &cache,
        &materials,
        config.gravity,
        k
    ));
}

/// System (`Forces/Extra`, between [`interface_pressure`] and [`interface_forces`]; a
/// decomposed run only): the ghost soil particles get their owners' p̃_s
/// (`services::halo::refresh_values`), so a water particle's pair term reads at a ghost what
/// one process computes, and the halo needs no support for the extrapolation. Reads
/// [`InterfaceMaterials`]; reads and writes [`InterfacePressure`] at the soil rows.
pub fn refresh_interface_rows<V: Vector>(world: &mut World) {
    let soil = world.resource::<InterfaceMaterials>().clone();
    crate::services::halo::refresh_resource_column::<V, InterfacePressure>(
        world,
        &|c, i| soil.is_soil(c.mat[i]),
        |r| &r.p,
        |r| &mut r.p,
    );
}

/// System (`Forces/Extra`): for every water particle a and interface soil particle s within
/// the kernel support, the pair terms of `terrasph_core::interface::pair` (Colagrossi &
/// Landrini 2003 form, the soil side at the water's pressure extrapolated to it, Adami et al.
/// 2012 Eq. 27, [`InterfacePressure`]): F_as/m_a added to the water's acceleration, −F_as/m_s to the soil's, the
/// water's density rate ρ_a V_s v_as·∇_a W_as, and the pair's |φ| into the viscous time step.
/// Reads the cache's positions, velocities, masses, densities, pressures, sound speeds and
/// materials and [`InterfacePressure`]; adds to its `rates`. Each particle sums its own neighbours in the
/// grid's fixed order, and both sides of a pair evaluate the same call on the same arguments,
/// so the forces are equal and opposite to the bit and the result is the same on any number of
/// threads.
pub fn interface_forces<V: Vector>(
    mut cache: ResMut<ParticleCache<V>>,
    materials: Res<InterfaceMaterials>,
    config: Res<SimConfig<V>>,
    pressure: Res<InterfacePressure>,
) {
    with_kernel!(config.kernel, config.h, V::DIM, |k| interface_terms(&mut cache, &materials, &pressure.p, k))
}

/// [`interface_pressure`] then [`interface_forces`] on plain data, under gravity `g` \[m/s²\]
/// with kernel `kernel`.
pub fn interface_pass<V: Vector, K: Kernel>(
    cache: &mut ParticleCache<V>,
    iface: &InterfaceMaterials,
    g: V,
    kernel: K,
) {
    let p_soil = extrapolated_pressure(cache, iface, g, kernel);
    interface_terms(cache, iface, &p_soil, kernel);
}

/// The work of [`interface_pressure`]: p̃_s by cache row \[Pa\].
pub fn extrapolated_pressure<V: Vector, K: Kernel>(
    cache: &ParticleCache<V>,
    iface: &InterfaceMaterials,
    g: V,
    kernel: K,
) -> Vec<f64> {
    let ParticleCache { pos, rho, p, mat, grid, neighbours, .. } = cache;
    let s2 = kernel.support() * kernel.support();
    (0..pos.len())
        .into_par_iter()
        .with_min_len(MIN_CHUNK)
        .map(|s| {
            if !iface.is_soil(mat[s]) {
                return 0.0;
            }
            let mut e = ExtrapolatedPressure::default();
            neighbours.for_each(s, |a| {
                if !iface.is_water(mat[a]) {
                    return;
                }
                let d = grid.min_image(pos[s] - pos[a]);
                let r2 = d.length_squared();
                if r2 < s2 {
                    e.add(p[a], rho[a], d, kernel.w(r2.sqrt()));
                }
            });
            e.value(g)
        })
        .collect()
}

/// The work of [`interface_forces`], with `p_soil` the [`InterfacePressure`] by cache row.
pub fn interface_terms<V: Vector, K: Kernel>(
    cache: &mut ParticleCache<V>,
    iface: &InterfaceMaterials,
    p_soil: &[f64],
    kernel: K,
) {
    let ParticleCache { pos, vel, mass, rho, p, c, mat, rates, materials, grid, neighbours, .. } = cache;
    let neighbours = &*neighbours;
    let (pos, vel, mass, rho, p, c, mat, materials, grid) =
        (&*pos, &*vel, &*mass, &*rho, &*p, &*c, &*mat, &*materials, &*grid);
    let h = kernel.h();
    let s2 = kernel.support() * kernel.support();
    let side = |i: usize| {
        let m = &materials[mat[i] as usize];
        Side { v: vel[i], m: mass[i], rho: rho[i], c: c[i], alpha: m.alpha, beta: m.beta }
    };
    // the pair (water a, soil s), evaluated identically from either side
    let terms = |a: usize, s: usize| {
        let d = grid.min_image(pos[a] - pos[s]);
        let r2 = d.length_squared();
        if r2 >= s2 || r2 == 0.0 {
            return None;
        }
        let grad = d * kernel.grad_factor(r2.sqrt());
        Some(pair(&side(a), &side(s), p[a], p_soil[s], d, grad, h))
    };
    rates.par_iter_mut().with_min_len(MIN_CHUNK).enumerate().for_each(|(i, out)| {
        let m = mat[i];
        if iface.is_water(m) {
            let (mut force, mut drho, mut phi) = (V::ZERO, 0.0, 0.0f64);
            neighbours.for_each(i, |j| {
                if !iface.is_soil(mat[j]) {
                    return;
                }
                if let Some(t) = terms(i, j) {
                    force += t.force;
                    drho += t.water_drho;
                    phi = phi.max(t.phi);
                }
            });
            out.acc += force * (1.0 / mass[i]);
            out.drho += drho;
            out.max_phi = out.max_phi.max(phi);
        } else if iface.is_soil(m) {
            let (mut force, mut phi) = (V::ZERO, 0.0f64);
            neighbours.for_each(i, |j| {
                if !iface.is_water(mat[j]) {
                    return;
                }
                if let Some(t) = terms(j, i) {
                    force -= t.force;
                    phi = phi.max(t.phi);
                }
            });
            out.acc += force * (1.0 / mass[i]);
            out.max_phi = out.max_phi.max(phi);
        }
    });
}
