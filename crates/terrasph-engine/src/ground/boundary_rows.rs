//! The non-boundary neighbours of every boundary (wall) particle, kept while the neighbour
//! list is kept.
//!
//! The wall extrapolation (`physics/walls/particles.rs`) sums over the fluid particles around
//! each wall particle; most of a wall particle's listed neighbours are other wall particles (in
//! a 3D box wall of three layers, nearly all of them), and most wall particles have no fluid
//! in reach at all. [`BoundaryFluidRows`] holds, for every boundary particle of the cache, its
//! listed neighbours that are not boundary particles, in the list's order (a
//! [`ListRows`], derived once per build of the neighbour list): it lets the extrapolation walk
//! the fluid entries only (the same entries in the same order as the full row with its
//! boundary particles skipped, so the same sums bit for bit), and tells the Newtonian stress
//! which wall particles no fluid particle can see (`physics/water/viscous.rs`). Inserted by
//! the wall plugin with the particle walls.

use crate::ground::cache::ParticleCache;
use crate::ground::list_rows::ListRows;
use bevy_ecs::prelude::*;
use terrasph_core::Vector;

/// Resource: the listed non-boundary neighbours of each boundary particle (see the module
/// doc), by cache slot (empty for a slot that is not a boundary particle).
#[derive(Resource, Clone, Debug, Default)]
pub struct BoundaryFluidRows {
    rows: ListRows,
}

impl BoundaryFluidRows {
    /// Derive the rows again when the cache's neighbour list changed since the last call (the
    /// boundary list changes only with the order, which rebuilds the list).
    pub fn refresh<V: Vector>(&mut self, cache: &ParticleCache<V>) {
        let boundary = |i: usize| cache.materials[cache.mat[i] as usize].boundary;
        self.rows.refresh(cache, boundary, |_, f| !boundary(f));
    }

    /// Whether the rows were derived from the cache's present neighbour list.
    pub fn is_current<V: Vector>(&self, cache: &ParticleCache<V>) -> bool {
        self.rows.is_current(cache)
    }

    /// Whether cache slot `i` is a boundary particle with a non-boundary particle in its list
    /// row (within (1 + s)·2h at the list's build). A boundary particle without one is within
    /// 2h of no fluid particle, so no pair of a fluid particle reads it.
    #[inline]
    pub fn sees_fluid(&self, i: usize) -> bool {
        !self.row(i).is_empty()
    }

    /// The listed non-boundary neighbours of boundary particle `w` (a cache slot), in the
    /// list's order (call [`BoundaryFluidRows::refresh`] first).
    #[inline]
    pub fn row(&self, w: usize) -> &[u32] {
        self.rows.row(w)
    }
}
