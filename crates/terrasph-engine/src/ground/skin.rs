//! Verlet skin for the neighbour grid (`numerics.neighbour_skin`): reuse the (cell, id)
//! order of the particle cache for several steps.
//!
//! With a skin s the cell grid is laid out for a support of (1 + s)·2h, so two particles
//! closer than 2h now were closer than (1 + s)·2h at the last build as long as neither has
//! moved more than s·h since then (Verlet 1967; the displacement criterion of Allen &
//! Tildesley, *Computer Simulation of Liquids*, 1987, §5.3.1, with the skin split between the
//! two particles of a pair). Until one has, `build_cache` keeps the sorted order, the
//! cells and the neighbour list of the last build and only gathers the current state in that
//! order; the neighbour
//! loops still cut at 2h, so the physics is unchanged and only the summation order differs
//! from a rebuild every step. The check, the order and the rebuild depend only on positions
//! and ids, so results stay bit-identical for any thread count.
//!
//! Checkpoints store the positions of the last build ([`VerletSkin::reference_by_id`]); a
//! resumed run sorts by them at its first step ([`VerletSkin::pending`]), so it has the same
//! order, cells and reference as the run that never stopped.

use rayon::prelude::*;
use terrasph_core::{CellGrid, Vector};

/// The state of the reused neighbour grid.
#[derive(Clone, Debug, Default)]
pub struct VerletSkin<V: Vector> {
    /// Largest displacement since the last build before a rebuild, s·h \[m\]; 0 = no skin.
    pub max_move: f64,
    /// Particle id of each sorted slot at the last build.
    pub ids: Vec<u64>,
    /// Position (wrapped) of each sorted slot at the last build \[m\].
    pub positions: Vec<V>,
    /// Builds of the grid so far (sorts), for the summary.
    pub rebuilds: u64,
    /// Calls of `build_cache` so far.
    pub uses: u64,
    /// Reference positions by id from a checkpoint, sorted by id: the next build sorts by
    /// them instead of the current positions.
    pub pending: Option<Vec<(u64, V)>>,
}

impl<V: Vector> VerletSkin<V> {
    /// A skin letting particles move `max_move` \[m\] between builds (0: rebuild every step).
    pub fn new(max_move: f64) -> Self {
        VerletSkin { max_move, ..VerletSkin::default() }
    }

    /// Whether the last build's order can be kept: same particles in the same table slots
    /// (`order[i]` still holds the id of sorted slot i) and none moved more than `max_move`.
    /// `pos` and `id` are in table order; `pos` wrapped.
    pub fn can_reuse(&self, grid: &CellGrid<V>, order: &[u32], pos: &[V], id: &[u64]) -> bool {
        if self.max_move <= 0.0
            || self.pending.is_some()
            || self.ids.len() != pos.len()
            || order.len() != pos.len()
            || id.len() != pos.len()
        {
            return false;
        }
        let r2 = self.max_move * self.max_move;
        order.par_iter().with_min_len(4096).zip(self.ids.par_iter().zip(self.positions.par_iter())).all(
            |(&k, (&id0, &x0))| {
                let k = k as usize;
                id[k] == id0 && grid.min_image(pos[k] - x0).length_squared() <= r2
            },
        )
    }

    /// The positions to sort by at a rebuild, in table order: the checkpoint's reference
    /// positions when one is pending, holds every id and no particle has moved more than
    /// `max_move` from it (then the interrupted run kept the order of that build), else `pos`
    /// itself (the interrupted run rebuilt here too).
    pub fn sort_positions<'a>(
        &mut self,
        grid: &CellGrid<V>,
        pos: &'a [V],
        id: &[u64],
    ) -> std::borrow::Cow<'a, [V]> {
        let Some(pending) = self.pending.take() else { return std::borrow::Cow::Borrowed(pos) };
        let from: Option<Vec<V>> =
            id.iter().map(|i| pending.binary_search_by_key(i, |r| r.0).ok().map(|k| pending[k].1)).collect();
        let r2 = self.max_move * self.max_move;
        match from {
            Some(v)
                if v.len() == pos.len()
                    && v.iter().zip(pos).all(|(x0, x)| grid.min_image(*x - *x0).length_squared() <= r2) =>
            {
                std::borrow::Cow::Owned(v)
            }
            _ => std::borrow::Cow::Borrowed(pos),
        }
    }

    /// Remember the build just made: the sorted ids and the positions sorted by.
    pub fn record(&mut self, order: &[u32], sorted_by: &[V], id: &[u64]) {
        self.rebuilds += 1;
        if self.max_move <= 0.0 {
            return;
        }
        self.ids.clear();
        self.ids.par_extend(order.par_iter().with_min_len(4096).map(|&k| id[k as usize]));
        self.positions.clear();
        self.positions.par_extend(order.par_iter().with_min_len(4096).map(|&k| sorted_by[k as usize]));
    }

    /// The reference positions by id (sorted by id), for a checkpoint; `None` without a skin
    /// or before the first build.
    pub fn reference_by_id(&self) -> Option<Vec<(u64, V)>> {
        if self.max_move <= 0.0 || self.ids.is_empty() {
            return None;
        }
        let mut v: Vec<(u64, V)> = self.ids.iter().copied().zip(self.positions.iter().copied()).collect();
        v.sort_by_key(|r| r.0);
        Some(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;
    use terrasph_core::GridSpec;

    fn grid() -> CellGrid<DVec2> {
        CellGrid::new(&GridSpec { min: DVec2::ZERO, max: DVec2::ONE, periodic: [None; 3], support: 0.1 })
            .unwrap()
    }

    #[test]
    fn reuse_until_a_particle_moves_past_the_limit() {
        let g = grid();
        let pos: Vec<DVec2> = (0..50).map(|i| DVec2::new(0.02 * i as f64, 0.5)).collect();
        let id: Vec<u64> = (0..50).rev().collect();
        let order: Vec<u32> = (0..50).collect();
        let mut skin = VerletSkin::new(0.01);
        assert!(!skin.can_reuse(&g, &order, &pos, &id), "nothing built yet");
        skin.record(&order, &pos, &id);
        assert!(skin.can_reuse(&g, &order, &pos, &id));
        let mut moved = pos.clone();
        moved[7].y += 0.0099; // within the limit: kept
        assert!(skin.can_reuse(&g, &order, &moved, &id));
        moved[7].y += 0.0002; // past it
        assert!(!skin.can_reuse(&g, &order, &moved, &id));
        // another particle in a slot: rebuild
        let mut other = id.clone();
        other[3] = 999;
        assert!(!skin.can_reuse(&g, &order, &pos, &other));
        // no skin: never reused
        let mut none = VerletSkin::new(0.0);
        none.record(&order, &pos, &id);
        assert!(!none.can_reuse(&g, &order, &pos, &id));
        assert_eq!(none.reference_by_id(), None);
    }

    #[test]
    fn a_pending_reference_is_sorted_by_once() {
        let pos = vec![DVec2::new(0.1, 0.1), DVec2::new(0.2, 0.2)];
        let id = vec![5, 3];
        let g = grid();
        let mut skin = VerletSkin::new(0.06);
        skin.pending = Some(vec![(3, DVec2::new(0.25, 0.2)), (5, DVec2::new(0.15, 0.1))]);
        let by = skin.sort_positions(&g, &pos, &id).into_owned();
        assert_eq!(by, vec![DVec2::new(0.15, 0.1), DVec2::new(0.25, 0.2)]);
        assert!(skin.pending.is_none());
        assert_eq!(skin.sort_positions(&g, &pos, &id).into_owned(), pos);
        // a particle moved past the skin since: the interrupted run rebuilt from the positions
        skin.max_move = 0.04;
        skin.pending = Some(vec![(3, DVec2::new(0.25, 0.2)), (5, DVec2::new(0.15, 0.1))]);
        assert_eq!(skin.sort_positions(&g, &pos, &id).into_owned(), pos);
    }
}
