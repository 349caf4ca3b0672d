//! The paper's solid boundary: a line of repulsive ghost particles (Bui et al. 2007, Eq. 43).

use crate::ground::cache::ParticleCache;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::Vector;

pub use crate::ground::wall_segment::RepulsiveSegment;

/// All repulsive segments of the scene.
#[derive(Resource, Clone, Debug, Default)]
pub struct RepulsiveWalls<V: Vector> {
    /// Segments.
    pub segments: Vec<RepulsiveSegment<V>>,
}

/// System (`Forces/Extra`): add the ghost-line repulsion to every moving particle.
/// Reads cache positions and the segments; adds to cache `rates.acc`.
pub fn repulsive_walls<V: Vector>(mut cache: ResMut<ParticleCache<V>>, walls: Res<RepulsiveWalls<V>>) {
    let ParticleCache { pos, rates, mat, materials, .. } = &mut *cache;
    let (pos, mat, materials) = (&*pos, &*mat, &*materials);
    rates.par_iter_mut().with_min_len(1024).enumerate().for_each(|(i, r)| {
        if materials[mat[i] as usize].boundary {
            return;
        }
        for s in &walls.segments {
            r.acc += s.accel(pos[i]);
        }
    });
}
