//! A sub-list of the neighbour list, kept while the list is kept: for every cache slot, the
//! listed neighbours that one pass reads, in the list's order.
//!
//! A pass that reads only some pairs of a row (the seepage coupling: a soil particle's water
//! neighbours, a water particle's soil neighbours) otherwise walks the whole row and tests
//! every entry; in a saturated soil the two phases alternate along a row, so that test is a
//! branch the processor cannot predict. [`ListRows`] holds the entries that pass a test,
//! derived once per build of the neighbour list (with a Verlet skin, once per re-sort): the
//! same entries in the same order as the full row with the others skipped, so a pass over
//! them gives the same sums bit for bit. `physics/seepage/coupling.rs` keeps one, and
//! [`crate::ground::boundary_rows`] is one (the wall particles' fluid neighbours).

use crate::ground::cache::ParticleCache;
use rayon::prelude::*;
use terrasph_core::Vector;

/// Cache slots per task of the parallel derivation.
const CHUNK: usize = 512;

/// The listed neighbours of every cache slot that pass a pair test (module doc).
#[derive(Clone, Debug, Default)]
pub struct ListRows {
    /// `NeighbourList::builds` of the list the rows were derived from (0: none yet).
    list_builds: u64,
    /// Cache slots when derived.
    len: usize,
    /// Rows in chunks of [`CHUNK`] slots, each chunk derived by one task:
    /// `start[l]..start[l + 1]` index `index` for the chunk's l-th slot.
    chunks: Vec<(Vec<u32>, Vec<u32>)>,
}

impl ListRows {
    /// Derive the rows again when the cache's neighbour list changed since the last call:
    /// slot i's row is empty unless `has_row(i)`, and then its listed neighbours j with
    /// `keep(i, j)`, in the list's order. A holder calls it with the same tests every time
    /// (the rows are not derived again for new tests over the same list).
    pub fn refresh<V: Vector>(
        &mut self,
        cache: &ParticleCache<V>,
        has_row: impl Fn(usize) -> bool + Sync,
        keep: impl Fn(usize, usize) -> bool + Sync,
    ) {
        if self.is_current(cache) {
            return;
        }
        self.list_builds = cache.neighbours.builds();
        self.len = cache.len();
        let len = self.len;
        self.chunks.resize_with(len.div_ceil(CHUNK), Default::default);
        self.chunks.par_iter_mut().enumerate().for_each(|(k, (start, index))| {
            start.clear();
            index.clear();
            start.push(0);
            for i in k * CHUNK..((k + 1) * CHUNK).min(len) {
                if has_row(i) {
                    cache.neighbours.for_each(i, |j| {
                        if keep(i, j) {
                            index.push(j as u32);
                        }
                    });
                }
                start.push(index.len() as u32);
            }
        });
    }

    /// Whether the rows were derived from the cache's present neighbour list.
    pub fn is_current<V: Vector>(&self, cache: &ParticleCache<V>) -> bool {
        let builds = cache.neighbours.builds();
        builds != 0 && builds == self.list_builds && self.len == cache.len()
    }

    /// Slot i's kept neighbours, in the list's order (call [`ListRows::refresh`] first; empty
    /// for a slot beyond the rows).
    #[inline]
    pub fn row(&self, i: usize) -> &[u32] {
        if i >= self.len {
            return &[];
        }
        let (start, index) = &self.chunks[i / CHUNK];
        let l = i % CHUNK;
        &index[start[l] as usize..start[l + 1] as usize]
    }
}
