//! A neighbour list: for each sorted particle, the sorted indices of the particles within a
//! cut-off, in the order [`CellGrid::for_each_candidate`] visits them.
//!
//! The cell scan tests every particle of the 5^d block of cells around a particle, in 2D
//! about twice as many as lie within the support (the block's 25 h² against the circle's
//! 4π h², `crate::grid`); every neighbour loop of a step repeats that scan. The list does it
//! once per grid build and keeps only the particles within the cut-off, in scan order. A loop
//! that walks the list instead of the cells, with the same test of its own cut-off (no larger
//! than the list's), therefore visits the same neighbours in the same order: its sums are
//! bit-identical to the cell scan's.
//!
//! With a Verlet skin s (`terrasph_engine::skin`) the list is built at each re-sort with the
//! grid's enlarged support (1 + s)·2h from the positions sorted by, and kept while the sort
//! is kept: two particles within 2h now were within (1 + s)·2h then, as neither has moved
//! more than s·h (Verlet 1967).

use crate::{CandidateRanges, CellGrid, Vector};
use rayon::prelude::*;

/// Particles per task of the parallel build.
const CHUNK: usize = 512;

/// Relative margin on the cut-off, so that a pair exactly at the skin's bound is not lost to
/// round-off (extra entries cost a test; the loops apply their own cut-off).
const MARGIN: f64 = 1e-9;

/// Candidates held in a task's scratch by the branch-free scan before they are appended (a
/// power of two; at h = 1.3 dx a particle of a 2D lattice has 25 cells × 1.69 ≈ 42 candidates,
/// of a 3D one 125 × 2.2 ≈ 275). More are appended in several pieces, the same list.
const SCRATCH: usize = 512;

/// The neighbour list, in blocks of 512 particles, each block built by one task and kept
/// where it was built: no serial concatenation after the parallel build (with it, the step's
/// 2-thread speed-up at 100k particles was 1.71, without it 1.79: benches/README.md, session
/// 18), no new allocation once the blocks have grown, and no second copy of the list.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    blocks: Vec<Block>,
    len: usize,
    builds: u64,
}

/// One block's rows (compressed: `start[l]..start[l + 1]` index `index` for its l-th particle).
#[derive(Clone, Debug, Default)]
struct Block {
    start: Vec<u32>,
    index: Vec<u32>,
}

impl NeighbourList {
    /// Rebuild from the sorted positions `pos` \[m\] (the grid's order) for the cut-off `cut`
    /// \[m\]: for every i, every j (i included) with |min_image(x_i − x_j)| < cut·(1 + 10⁻⁹),
    /// in the grid's candidate order. The result depends only on `grid` and `pos`, not on the
    /// thread count.
    pub fn build<V: Vector>(&mut self, grid: &CellGrid<V>, pos: &[V], cut: f64) {
        let n = pos.len();
        let c = cut * (1.0 + MARGIN);
        let c2 = c * c;
        let periodic = grid.is_periodic();
        self.len = n;
        self.builds += 1;
        self.blocks.resize_with(n.div_ceil(CHUNK), Block::default);
        self.blocks.par_iter_mut().enumerate().for_each(|(k, block)| {
            let (lo, hi) = (k * CHUNK, ((k + 1) * CHUNK).min(n));
            let Block { start, index } = block;
            start.clear();
            index.clear();
            start.push(0);
            let mut buf = [0u32; SCRATCH];
            // the particles of one cell share its candidate ranges (sorted by cell, they
            // follow each other): computed once per cell
            let mut last: Option<(usize, CandidateRanges)> = None;
            for i in lo..hi {
                let cell = grid.cell_of(i);
                let ranges = match &mut last {
                    Some((c, r)) if *c == cell => &*r,
                    slot => &slot.insert((cell, grid.candidate_ranges(i))).1,
                };
                if periodic {
                    scan::<V, true>(ranges, grid, pos, i, c2, &mut buf, index);
                } else {
                    scan::<V, false>(ranges, grid, pos, i, c2, &mut buf, index);
                }
                start.push(index.len() as u32);
            }
        });
    }

    /// The listed neighbours of sorted particle `i` (i itself included), in the grid's
    /// candidate order.
    #[inline(always)]
    fn row(&self, i: usize) -> &[u32] {
        let block = &self.blocks[i / CHUNK];
        let l = i % CHUNK;
        &block.index[block.start[l] as usize..block.start[l + 1] as usize]
    }

    /// Call `f(j)` for every listed neighbour j of sorted particle `i` (i itself included),
    /// in the grid's candidate order.
    #[inline(always)]
    pub fn for_each(&self, i: usize, mut f: impl FnMut(usize)) {
        for &j in self.row(i) {
            f(j as usize);
        }
    }

    /// How many times the list was built: a reader that keeps something derived from the list
    /// (`terrasph_engine`'s wall rows) knows by it when to derive it again.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// Number of particles listed (0 before the first build).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing is listed.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Append to `index` the candidates j of sorted particle `i` (in `ranges`, its cell's) with
/// |x_i − x_j|² < `c2` (minimum image when `PERIODIC`), range by range in candidate order.
/// Branch-free: every candidate is written and the end advances by the test's outcome,
/// because about half the candidates fail the test in no predictable pattern (the branch per
/// candidate drew about a fifth of the build's `perf record` samples, session 18). `buf` is the
/// caller's scratch, reused from particle to particle.
#[inline(always)]
fn scan<V: Vector, const PERIODIC: bool>(
    ranges: &CandidateRanges,
    grid: &CellGrid<V>,
    pos: &[V],
    i: usize,
    c2: f64,
    buf: &mut [u32; SCRATCH],
    index: &mut Vec<u32>,
) {
    let xi = pos[i];
    let mut w = 0;
    for r in ranges.iter() {
        if w + r.len() > SCRATCH {
            index.extend_from_slice(&buf[..w]);
            w = 0;
        }
        let start = r.start;
        if r.len() > SCRATCH {
            // a cell row denser than any SPH lattice: the plain loop
            for (k, &xj) in pos[r].iter().enumerate() {
                let d = if PERIODIC { grid.min_image(xi - xj) } else { xi - xj };
                if d.length_squared() < c2 {
                    index.push((start + k) as u32);
                }
            }
            continue;
        }
        for (k, &xj) in pos[r].iter().enumerate() {
            let d = if PERIODIC { grid.min_image(xi - xj) } else { xi - xj };
            // w < SCRATCH here (w + r.len() ≤ SCRATCH): the mask only drops the bounds check
            buf[w & (SCRATCH - 1)] = (start + k) as u32;
            w += usize::from(d.length_squared() < c2);
        }
    }
    index.extend_from_slice(&buf[..w]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GridSpec;
    use glam::DVec2;

    fn pseudo_random(n: usize, seed: u64) -> Vec<DVec2> {
        let mut s = seed;
        let mut next = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n).map(|_| DVec2::new(next(), next())).collect()
    }

    /// Sort `raw` on `grid`, build the list at cut-off 0.1 and check that every row is the
    /// cell scan's candidates within 0.1, in its order, itself included; the longest row.
    fn check_against_the_cell_scan(grid: &mut CellGrid<DVec2>, raw: &[DVec2]) -> usize {
        let ids: Vec<u64> = (0..raw.len() as u64).collect();
        let mut order = Vec::new();
        grid.sort(raw, &ids, &mut order);
        let pos: Vec<DVec2> = order.iter().map(|&k| raw[k as usize]).collect();
        let mut list = NeighbourList::default();
        list.build(grid, &pos, 0.1);
        assert_eq!(list.len(), pos.len());
        let mut longest = 0;
        for i in 0..pos.len() {
            let mut want = Vec::new();
            grid.for_each_candidate(i, |j| {
                if grid.min_image(pos[i] - pos[j]).length() < 0.1 {
                    want.push(j);
                }
            });
            let mut got = Vec::new();
            list.for_each(i, |j| got.push(j));
            assert_eq!(got, want, "particle {i}");
            assert!(got.contains(&i));
            longest = longest.max(got.len());
        }
        longest
    }

    /// The list holds exactly the candidates within the cut-off, in candidate order, for a
    /// bounded and a periodic grid.
    #[test]
    fn the_list_is_the_cell_scan_filtered_in_its_order() {
        for periodic in [false, true] {
            let axis = crate::PeriodicAxis { min: 0.0, max: 1.0 };
            let spec = GridSpec {
                min: DVec2::ZERO,
                max: DVec2::ONE,
                periodic: if periodic { [Some(axis), None, None] } else { [None; 3] },
                support: 0.1,
            };
            let mut grid = CellGrid::new(&spec).unwrap();
            check_against_the_cell_scan(&mut grid, &pseudo_random(3000, 7));
        }
    }

    /// A clump denser than the scan's scratch (a cell row of more than 512 candidates, and
    /// particles whose candidates overflow it range by range) gets the same list as the cell
    /// scan: the branch-free scan's two fall-backs.
    #[test]
    fn a_clump_denser_than_the_scratch_is_listed_like_the_cell_scan() {
        let spec = GridSpec { min: DVec2::ZERO, max: DVec2::ONE, periodic: [None; 3], support: 0.1 };
        let mut grid = CellGrid::new(&spec).unwrap();
        // 700 particles in one 0.05 m cell, 2000 spread over the box
        let mut raw: Vec<DVec2> =
            pseudo_random(700, 3).iter().map(|p| DVec2::new(0.5, 0.5) + *p * 0.05).collect();
        raw.extend(pseudo_random(2000, 5));
        let longest = check_against_the_cell_scan(&mut grid, &raw);
        assert!(longest > SCRATCH, "the clump did not overflow the scratch: {longest}");
    }
}
