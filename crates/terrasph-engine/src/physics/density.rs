//! Density by summation, stage [`crate::SphSet::Density`] (an alternative to continuity).

use crate::ground::cache::ParticleCache;
use crate::ground::config::SimConfig;
use crate::ground::kernel::with_kernel;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::{Kernel, Vector};

/// System: ρ_i = Σ_j m_j W_ij over the particle's own group and the boundary (self
/// included) \[kg/m³\] (Monaghan 1992). Reads cache positions and masses; writes cache density
/// of non-boundary particles.
pub fn summation_density<V: Vector>(mut cache: ResMut<ParticleCache<V>>, config: Res<SimConfig<V>>) {
    with_kernel!(config.kernel, config.h, V::DIM, |k| pass(&mut cache, k))
}

/// System (`Density`, after [`summation_density`]; a decomposed run only): the ghosts get
/// their owners' summed density (`services::halo::refresh_rows`), so the pressures the later
/// passes read at a ghost are one process's, and the halo needs no support for the sum. Reads
/// and writes the cache `rho` of the non-boundary rows.
pub fn refresh_summed_rows<V: Vector>(world: &mut World) {
    let values = crate::services::halo::RowValues::<V> {
        per_row: 1,
        read: |c, i, out| out.push(c.rho[i]),
        write: |c, i, v| c.rho[i] = v[0],
    };
    crate::services::halo::refresh_rows(world, values, &|c, i| !c.materials[c.mat[i] as usize].boundary);
}

fn pass<V: Vector, K: Kernel>(cache: &mut ParticleCache<V>, kernel: K) {
    let ParticleCache { pos, mass, rho, materials, grid, neighbours, mat, .. } = cache;
    let neighbours = &*neighbours;
    let (pos, mass, materials, grid, mat) = (&*pos, &*mass, &*materials, &*grid, &*mat);
    let s2 = kernel.support() * kernel.support();
    rho.par_iter_mut().with_min_len(256).enumerate().for_each(|(i, out)| {
        let mi = materials[mat[i] as usize];
        if mi.boundary {
            return;
        }
        let mut sum = 0.0;
        neighbours.for_each(i, |j| {
            let r2 = grid.min_image(pos[i] - pos[j]).length_squared();
            let mj = materials[mat[j] as usize];
            if r2 < s2 && (mj.boundary || mj.group == mi.group) {
                sum += mass[j] * kernel.w(r2.sqrt());
            }
        });
        *out = sum;
    });
}
