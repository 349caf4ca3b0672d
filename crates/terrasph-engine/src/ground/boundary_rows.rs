//! The non-boundary neighbours of every boundary (wall) particle, kept while the neighbour
//! list is kept.
//!
//! The wall extrapolation (`physics/walls/particles.rs`) sums over the fluid particles around
//! each wall particle; most of a wall particle's listed neighbours are other wall particles (in
//! a 3D box wall of three layers, nearly all of them), and most wall particles have no fluid
//! in reach at all. [`BoundaryFluidRows`] holds, for every boundary particle of the cache, its
//! listed neighbours that are not boundary particles, in the list's order: derived once per
//! build of the neighbour list (with a Verlet skin, once per re-sort), it lets the
//! extrapolation walk the fluid entries only (the same entries in the same order as the full
//! row with its boundary particles skipped, so the same sums bit for bit), and tells the
//! Newtonian stress which wall particles no fluid particle can see (`physics/water/viscous.rs`).
//! Inserted by the wall plugin with the particle walls.

use crate::ground::cache::ParticleCache;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::Vector;

/// Wall particles per task of the parallel derivation.
const CHUNK: usize = 256;

/// Resource: the listed non-boundary neighbours of each boundary particle (see the module
/// doc), in the order of [`ParticleCache::boundary`].
#[derive(Resource, Clone, Debug, Default)]
pub struct BoundaryFluidRows {
    /// `NeighbourList::builds` of the list the rows were derived from (0: none yet).
    list_builds: u64,
    /// The boundary particles (cache slots) the rows are for.
    walls: Vec<u32>,
    /// Rows in chunks of [`CHUNK`] wall particles, each chunk derived by one task:
    /// `start[l]..start[l + 1]` index `index` for the chunk's l-th wall particle.
    chunks: Vec<(Vec<u32>, Vec<u32>)>,
    /// By cache slot: whether the slot is a boundary particle with a non-empty row.
    sees_fluid: Vec<bool>,
}

impl BoundaryFluidRows {
    /// Derive the rows again when the cache's neighbour list or its boundary particles changed
    /// since the last call.
    pub fn refresh<V: Vector>(&mut self, cache: &ParticleCache<V>) {
        if self.is_current(cache) {
            return;
        }
        let builds = cache.neighbours.builds();
        self.list_builds = builds;
        self.walls.clone_from(&cache.boundary);
        let walls = &self.walls;
        self.chunks.resize_with(walls.len().div_ceil(CHUNK), Default::default);
        self.chunks.par_iter_mut().enumerate().for_each(|(k, (start, index))| {
            start.clear();
            index.clear();
            start.push(0);
            for &w in &walls[k * CHUNK..((k + 1) * CHUNK).min(walls.len())] {
                cache.neighbours.for_each(w as usize, |f| {
                    if !cache.materials[cache.mat[f] as usize].boundary {
                        index.push(f as u32);
                    }
                });
                start.push(index.len() as u32);
            }
        });
        self.sees_fluid.clear();
        self.sees_fluid.resize(cache.len(), false);
        for k in 0..self.walls.len() {
            self.sees_fluid[self.walls[k] as usize] = !self.row(k).is_empty();
        }
    }

    /// Whether the rows were derived from the cache's present neighbour list and boundary
    /// particles.
    pub fn is_current<V: Vector>(&self, cache: &ParticleCache<V>) -> bool {
        let builds = cache.neighbours.builds();
        builds != 0 && builds == self.list_builds && self.walls == cache.boundary
    }

    /// Whether cache slot `i` is a boundary particle with a non-boundary particle in its list
    /// row (within (1 + s)·2h at the list's build). A boundary particle without one is within
    /// 2h of no fluid particle, so no pair of a fluid particle reads it.
    #[inline]
    pub fn sees_fluid(&self, i: usize) -> bool {
        self.sees_fluid.get(i).copied().unwrap_or(false)
    }

    /// The listed non-boundary neighbours of the k-th boundary particle of
    /// [`ParticleCache::boundary`], in the list's order (call [`BoundaryFluidRows::refresh`]
    /// first).
    #[inline]
    pub fn row(&self, k: usize) -> &[u32] {
        let (start, index) = &self.chunks[k / CHUNK];
        let l = k % CHUNK;
        &index[start[l] as usize..start[l + 1] as usize]
    }
}
