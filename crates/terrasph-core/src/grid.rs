//! Neighbour search on a uniform cell grid, rebuilt every step (or, with a Verlet skin, laid
//! out for a support enlarged by the skin and re-sorted only when a particle has moved too
//! far: `terrasph_engine::skin`).
//!
//! Particles are sorted by (cell, particle id), so neighbour sums visit neighbours in an order
//! that depends only on positions and ids, never on storage order or thread count
//! (ARCHITECTURE.md, One step: bit-identical for any thread count). Cells are half the kernel support (h) wide, so the
//! neighbours of a particle lie within two cells of its own: a 5^d block whose area (25 h² in
//! 2D) is 30 % smaller than the 3^d block of support-sized cells (36 h²), so fewer candidates
//! are tested. Rows of cells along x are contiguous in the sorted order, so a 2D search scans
//! 5 ranges, not 25 cells. The loops of a step walk the neighbour list made from this scan
//! once per sort (`crate::neighbour_list`).

use crate::Vector;

/// A periodic axis: particles leaving at `max` re-enter at `min`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeriodicAxis {
    /// Lower bound of the period \[m\].
    pub min: f64,
    /// Upper bound of the period \[m\].
    pub max: f64,
}

impl PeriodicAxis {
    /// Period length \[m\].
    pub fn length(&self) -> f64 {
        self.max - self.min
    }
}

/// Cells per support radius: the search reaches this many cells either side.
pub const REACH: usize = 2;

/// Grid geometry: a fixed box (the scene's domain), cell size ≥ support radius / [`REACH`].
#[derive(Clone, Debug)]
pub struct GridSpec<V: Vector> {
    /// Lower corner of the box \[m\].
    pub min: V,
    /// Upper corner of the box \[m\].
    pub max: V,
    /// Periodic axes (None = bounded).
    pub periodic: [Option<PeriodicAxis>; 3],
    /// Kernel support radius (2h) \[m\].
    pub support: f64,
}

/// The cell grid with particles bucketed in (cell, id) order.
#[derive(Clone, Debug)]
pub struct CellGrid<V: Vector> {
    origin: V,
    inv_cell: [f64; 3],
    dims: [usize; 3],
    periodic: [Option<PeriodicAxis>; 3],
    any_periodic: bool,
    /// `cell_start[c]..cell_start[c+1]` are the sorted indices of the particles in cell c.
    cell_start: Vec<u32>,
    /// Cell of each sorted particle.
    cell_of: Vec<u32>,
    /// The last sorted order (input indices): the next sort starts from it.
    perm: Vec<u32>,
    /// Scratch of the sort.
    entries: Vec<SortEntry>,
}

/// One particle in the sort: its cell, its input index, its id.
#[derive(Clone, Copy, Debug)]
struct SortEntry {
    cell: u32,
    index: u32,
    id: u64,
}

/// Wrap a position into the box of the periodic axes `periodic` (identity on bounded axes).
#[inline]
pub fn wrap_periodic<V: Vector>(periodic: &[Option<PeriodicAxis>; 3], mut x: V) -> V {
    for a in 0..V::DIM {
        if let Some(p) = periodic[a] {
            let l = p.length();
            let mut v = x.get(a);
            if v < p.min || v >= p.max {
                v -= l * ((v - p.min) / l).floor();
                if v >= p.max {
                    v -= l;
                }
                x.set(a, v);
            }
        }
    }
    x
}

/// Largest number of cells a grid may have (memory guard: 8 bytes a cell).
pub const MAX_CELLS: usize = 1 << 28;

/// Errors of grid construction.
#[derive(Clone, Debug, PartialEq)]
pub enum GridError {
    /// The domain would need more cells than [`MAX_CELLS`].
    TooManyCells(usize),
    /// A periodic axis is shorter than 2·REACH + 1 cells (2.5 kernel supports).
    PeriodTooShort {
        /// Axis index.
        axis: usize,
        /// Period length \[m\].
        length: f64,
        /// Needed length \[m\].
        needed: f64,
    },
}

impl std::fmt::Display for GridError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GridError::TooManyCells(n) => write!(
                f,
                "the domain needs {n} neighbour cells (limit {MAX_CELLS}); shrink the domain or enlarge dx"
            ),
            GridError::PeriodTooShort { axis, length, needed } => write!(
                f,
                "periodic axis {axis} is {length} m long; it must be at least {needed} m (2.5 kernel supports)"
            ),
        }
    }
}

impl std::error::Error for GridError {}

/// The largest support radius \[m\] a grid with these periodic axes holds: a periodic axis
/// needs 2·[`REACH`] + 1 cells of side support/[`REACH`] (else [`GridError::PeriodTooShort`]);
/// infinite without a periodic axis.
pub fn max_support(periodic: &[Option<PeriodicAxis>; 3]) -> f64 {
    periodic
        .iter()
        .flatten()
        .map(|p| p.length() * REACH as f64 / (2 * REACH + 1) as f64)
        .fold(f64::INFINITY, f64::min)
}

impl<V: Vector> CellGrid<V> {
    /// Lay out the cells of `spec`.
    pub fn new(spec: &GridSpec<V>) -> Result<Self, GridError> {
        let mut dims = [1usize; 3];
        let mut inv_cell = [0.0; 3];
        let mut origin = spec.min;
        let cell = spec.support / REACH as f64;
        for a in 0..V::DIM {
            if let Some(p) = spec.periodic[a] {
                let n = (p.length() / cell).floor() as usize;
                if n < 2 * REACH + 1 {
                    return Err(GridError::PeriodTooShort {
                        axis: a,
                        length: p.length(),
                        needed: (2 * REACH + 1) as f64 * cell,
                    });
                }
                dims[a] = n;
                inv_cell[a] = n as f64 / p.length();
                origin.set(a, p.min);
            } else {
                let len = (spec.max.get(a) - spec.min.get(a)).max(spec.support);
                dims[a] = ((len / cell).ceil() as usize).max(1);
                inv_cell[a] = 1.0 / cell;
            }
        }
        let n: usize = dims.iter().try_fold(1usize, |acc, d| acc.checked_mul(*d)).unwrap_or(usize::MAX);
        if n > MAX_CELLS {
            return Err(GridError::TooManyCells(n));
        }
        Ok(CellGrid {
            origin,
            inv_cell,
            dims,
            periodic: spec.periodic,
            any_periodic: spec.periodic.iter().any(|p| p.is_some()),
            cell_start: vec![0; n + 1],
            cell_of: Vec::new(),
            perm: Vec::new(),
            entries: Vec::new(),
        })
    }

    /// Number of cells along each axis.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Whether any axis is periodic.
    pub fn is_periodic(&self) -> bool {
        self.any_periodic
    }

    /// Wrap a position into the periodic box (identity on bounded axes): [`wrap_periodic`].
    #[inline]
    pub fn wrap(&self, x: V) -> V {
        wrap_periodic(&self.periodic, x)
    }

    /// Minimum-image difference x_i − x_j on periodic axes.
    #[inline(always)]
    pub fn min_image(&self, mut d: V) -> V {
        if self.any_periodic {
            for a in 0..V::DIM {
                if let Some(p) = self.periodic[a] {
                    let l = p.length();
                    let v = d.get(a);
                    d.set(a, v - l * round_ties_away(v / l));
                }
            }
        }
        d
    }

    #[inline]
    fn coord(&self, x: V, a: usize) -> usize {
        let c = ((x.get(a) - self.origin.get(a)) * self.inv_cell[a]).floor();
        // Clamp: a particle outside the domain is reported by the watchdog; here it only
        // must not index out of bounds.
        (c.max(0.0) as usize).min(self.dims[a] - 1)
    }

    #[inline]
    fn cell_index(&self, x: V) -> usize {
        let mut idx = 0;
        for a in (0..V::DIM).rev() {
            idx = idx * self.dims[a] + self.coord(x, a);
        }
        idx
    }

    /// Sort particles by (cell, id). `order` is filled with the input indices in sorted order.
    ///
    /// The keys (cell, id) are unique, so the result does not depend on how it is reached.
    /// The sort starts from the previous call's order (`perm`): particles move less than a
    /// cell per step, so that input is almost sorted and rayon's merge sort, which finds the
    /// sorted runs, does little work; every stage is parallel. `cell_start` is then filled
    /// from the cell boundaries of the sorted array, each cell written once. If the number of
    /// particles changed, the sort starts from the input order.
    pub fn sort(&mut self, positions: &[V], ids: &[u64], order: &mut Vec<u32>) {
        use rayon::prelude::*;
        let n = positions.len();
        assert_eq!(ids.len(), n, "one id per position");
        assert!(n < u32::MAX as usize, "too many particles for u32 indices");
        if self.perm.len() != n {
            self.perm.clear();
            self.perm.extend(0..n as u32);
        }
        let mut entries = std::mem::take(&mut self.entries);
        entries.clear();
        let grid = &*self;
        entries.par_extend(self.perm.par_iter().with_min_len(4096).map(|&k| SortEntry {
            cell: grid.cell_index(positions[k as usize]) as u32,
            index: k,
            id: ids[k as usize],
        }));
        entries.par_sort_by(|a, b| (a.cell, a.id).cmp(&(b.cell, b.id)));
        self.perm.clear();
        self.perm.par_extend(entries.par_iter().with_min_len(4096).map(|e| e.index));
        order.clone_from(&self.perm);
        self.cell_of.clear();
        self.cell_of.par_extend(entries.par_iter().with_min_len(4096).map(|e| e.cell));
        // cell_start[c] = first sorted index with cell ≥ c: the cells from the previous
        // particle's cell + 1 up to this one's start here (cells past the last end at n).
        // cell_start[c] = number of particles in cells below c, filled chunk by chunk of
        // cells: a binary search for the chunk's first value, then a walk.
        let cell_of = &self.cell_of;
        self.cell_start.par_chunks_mut(1 << 16).enumerate().for_each(|(chunk, starts)| {
            let c0 = chunk << 16;
            let mut i = cell_of.partition_point(|&c| (c as usize) < c0);
            for (k, start) in starts.iter_mut().enumerate() {
                while i < n && (cell_of[i] as usize) < c0 + k {
                    i += 1;
                }
                *start = i as u32;
            }
        });
        self.entries = entries;
    }

    /// Call `f(j)` for every sorted index j in the cells adjacent to sorted particle `i`
    /// (including i itself). Order is fixed: by cell row, then along the row.
    #[inline(always)]
    pub fn for_each_candidate(&self, i: usize, mut f: impl FnMut(usize)) {
        for r in self.candidate_ranges(i).iter() {
            r.for_each(&mut f);
        }
    }

    /// The cell of sorted particle `i` (as of the last sort).
    #[inline(always)]
    pub fn cell_of(&self, i: usize) -> usize {
        self.cell_of[i] as usize
    }

    /// The contiguous ranges of sorted indices that [`CellGrid::for_each_candidate`] visits
    /// for sorted particle `i`, in its order, as a value: a loop over them keeps its state in
    /// registers, where a closure called per range would not (the neighbour list's scan).
    #[inline(always)]
    pub fn candidate_ranges(&self, i: usize) -> CandidateRanges {
        let mut out = CandidateRanges { ranges: [(0, 0); MAX_RANGES], len: 0 };
        let c = self.cell_of[i] as usize;
        let nx = self.dims[0];
        let ny = self.dims[1];
        let cx = c % nx;
        let rest = c / nx;
        let cy = rest % ny;
        let cz = rest / ny;
        let r = REACH as isize;
        let zr = if V::DIM == 3 { -r..=r } else { 0..=0 };
        for dz in zr {
            let Some(z) = self.shift(cz, dz, 2) else { continue };
            for dy in -r..=r {
                let Some(y) = self.shift(cy, dy, 1) else { continue };
                let row = (z * ny + y) * nx;
                if self.periodic[0].is_some() {
                    // cells cx − R … cx + R mod nx, in that order: one range, or two where the
                    // block wraps (nx ≥ 2R + 1, so no cell twice)
                    let first = (cx as isize - r).rem_euclid(nx as isize) as usize;
                    let last = (cx + REACH) % nx;
                    if first <= last {
                        out.push(self.cell_start[row + first], self.cell_start[row + last + 1]);
                    } else {
                        out.push(self.cell_start[row + first], self.cell_start[row + nx]);
                        out.push(self.cell_start[row], self.cell_start[row + last + 1]);
                    }
                } else {
                    let lo = row + cx.saturating_sub(REACH);
                    let hi = row + (cx + REACH).min(nx - 1);
                    out.push(self.cell_start[lo], self.cell_start[hi + 1]);
                }
            }
        }
        out
    }

    #[inline(always)]
    fn shift(&self, c: usize, d: isize, axis: usize) -> Option<usize> {
        let n = self.dims[axis] as isize;
        let v = c as isize + d;
        if self.periodic[axis].is_some() {
            Some(v.rem_euclid(n) as usize)
        } else if v < 0 || v >= n {
            None
        } else {
            Some(v as usize)
        }
    }
}

/// The most ranges one particle's cell scan visits: two per row (a row of a periodic x axis
/// that wraps) of a 3D block's (2·[`REACH`] + 1)² rows.
const MAX_RANGES: usize = 2 * (2 * REACH + 1) * (2 * REACH + 1);

/// The candidate ranges of one particle ([`CellGrid::candidate_ranges`]), in scan order.
#[derive(Clone, Copy, Debug)]
pub struct CandidateRanges {
    ranges: [(u32, u32); MAX_RANGES],
    len: usize,
}

impl CandidateRanges {
    #[inline(always)]
    fn push(&mut self, lo: u32, hi: u32) {
        self.ranges[self.len] = (lo, hi);
        self.len += 1;
    }

    /// The ranges, in scan order.
    #[inline(always)]
    pub fn iter(&self) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
        self.ranges[..self.len].iter().map(|&(lo, hi)| lo as usize..hi as usize)
    }
}

/// `x.round()` (half-way cases away from zero), bit for bit, signed zeros and NaN included,
/// without the call into libm that `f64::round` is on x86-64's baseline (no SSE4.1 `roundsd`):
/// with that call in `min_image`, the compiler kept the velocity gradient's running sums on the
/// stack (`perf annotate`, benches/README.md, session 19). Exact: for |x| < 2⁵² the truncation t is exact and x − t is exact; beyond, every f64
/// is an integer.
#[inline(always)]
pub fn round_ties_away(x: f64) -> f64 {
    if x.abs() < 4_503_599_627_370_496.0 {
        let t = (x as i64 as f64).copysign(x);
        let f = x - t;
        if f >= 0.5 {
            t + 1.0
        } else if f <= -0.5 {
            t - 1.0
        } else {
            t
        }
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    fn brute(pos: &[DVec2], i: usize, r: f64, grid: &CellGrid<DVec2>) -> Vec<usize> {
        let mut v: Vec<usize> =
            (0..pos.len()).filter(|&j| grid.min_image(pos[i] - pos[j]).length() < r).collect();
        v.sort();
        v
    }

    fn pseudo_random(n: usize, seed: u64) -> Vec<DVec2> {
        let mut s = seed;
        let mut next = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n).map(|_| DVec2::new(next(), next() * 0.5)).collect()
    }

    #[test]
    fn round_ties_away_is_f64_round_bit_for_bit() {
        let mut xs = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            -1.5,
            2.5,
            -2.5,
            0.49999999999999994,
            -0.49999999999999994,
            1e-300,
            -1e-300,
            4_503_599_627_370_495.5,
            -4_503_599_627_370_495.5,
            4_503_599_627_370_496.0,
            9e15,
            -9e15,
            1e300,
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
        ];
        // a deterministic spread over many magnitudes (xorshift)
        let mut z = 0x9E37_79B9_7F4A_7C15_u64;
        for _ in 0..200_000 {
            z ^= z << 13;
            z ^= z >> 7;
            z ^= z << 17;
            let x = f64::from_bits(z);
            if x.is_finite() {
                xs.push(x);
                xs.push(x.fract() + (z % 7) as f64 - 3.0);
            }
        }
        for x in xs {
            assert_eq!(round_ties_away(x).to_bits(), x.round().to_bits(), "{x:e}");
        }
        assert!(round_ties_away(f64::NAN).is_nan());
    }

    #[test]
    fn finds_exactly_the_brute_force_neighbours() {
        for periodic in [false, true] {
            let pos = pseudo_random(600, 7);
            let ids: Vec<u64> = (0..pos.len() as u64).collect();
            let support = 0.06;
            let spec = GridSpec {
                min: DVec2::ZERO,
                max: DVec2::new(1.0, 0.5),
                periodic: [periodic.then_some(PeriodicAxis { min: 0.0, max: 1.0 }), None, None],
                support,
            };
            let mut grid = CellGrid::new(&spec).unwrap();
            let mut order = Vec::new();
            grid.sort(&pos, &ids, &mut order);
            let sorted: Vec<DVec2> = order.iter().map(|&k| pos[k as usize]).collect();
            for i in 0..sorted.len() {
                let mut found = Vec::new();
                grid.for_each_candidate(i, |j| {
                    if grid.min_image(sorted[i] - sorted[j]).length() < support {
                        found.push(j);
                    }
                });
                found.sort();
                assert_eq!(found, brute(&sorted, i, support, &grid), "particle {i}, periodic {periodic}");
            }
        }
    }

    /// In 3D: the candidate scan finds every neighbour within the support, bounded and
    /// periodic along each axis, and visits each candidate once.
    #[test]
    fn finds_exactly_the_brute_force_neighbours_in_3d() {
        use glam::DVec3;
        let mut s = 17u64;
        let mut next = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let pos: Vec<DVec3> = (0..1500).map(|_| DVec3::new(next(), 0.4 * next(), 0.7 * next())).collect();
        let ids: Vec<u64> = (0..pos.len() as u64).collect();
        let support = 0.1;
        for axis in [None, Some(0), Some(1), Some(2)] {
            let len = [1.0, 0.4, 0.7];
            let periodic =
                [0, 1, 2].map(|a| (axis == Some(a)).then_some(PeriodicAxis { min: 0.0, max: len[a] }));
            let spec = GridSpec { min: DVec3::ZERO, max: DVec3::new(1.0, 0.4, 0.7), periodic, support };
            let mut grid = CellGrid::new(&spec).unwrap();
            let mut order = Vec::new();
            grid.sort(&pos, &ids, &mut order);
            let sorted: Vec<DVec3> = order.iter().map(|&k| pos[k as usize]).collect();
            for i in 0..sorted.len() {
                let mut candidates = Vec::new();
                grid.for_each_candidate(i, |j| candidates.push(j));
                let mut unique = candidates.clone();
                unique.sort();
                unique.dedup();
                assert_eq!(unique.len(), candidates.len(), "particle {i}: a candidate twice");
                let mut found: Vec<usize> = candidates
                    .into_iter()
                    .filter(|&j| grid.min_image(sorted[i] - sorted[j]).length() < support)
                    .collect();
                found.sort();
                let brute: Vec<usize> = (0..sorted.len())
                    .filter(|&j| grid.min_image(sorted[i] - sorted[j]).length() < support)
                    .collect();
                assert_eq!(found, brute, "particle {i}, periodic axis {axis:?}");
            }
        }
    }

    #[test]
    fn order_depends_on_ids_not_on_input_order() {
        let pos = pseudo_random(300, 3);
        let ids: Vec<u64> = (100..400).collect();
        let spec =
            GridSpec { min: DVec2::ZERO, max: DVec2::new(1.0, 0.5), periodic: [None; 3], support: 0.05 };
        let mut g = CellGrid::new(&spec).unwrap();
        let mut o1 = Vec::new();
        g.sort(&pos, &ids, &mut o1);
        let a: Vec<u64> = o1.iter().map(|&k| ids[k as usize]).collect();
        // reversed storage order
        let pos_r: Vec<DVec2> = pos.iter().rev().copied().collect();
        let ids_r: Vec<u64> = ids.iter().rev().copied().collect();
        let mut o2 = Vec::new();
        g.sort(&pos_r, &ids_r, &mut o2);
        let b: Vec<u64> = o2.iter().map(|&k| ids_r[k as usize]).collect();
        assert_eq!(a, b);
    }

    /// Sorting from the previous order (particles moved a little, or were added) gives the
    /// (cell, id) order of a plain sort, and `cell_start` brackets each cell's particles.
    #[test]
    fn resorting_from_the_previous_order_is_exact() {
        let spec =
            GridSpec { min: DVec2::ZERO, max: DVec2::new(1.0, 0.5), periodic: [None; 3], support: 0.04 };
        let mut g = CellGrid::new(&spec).unwrap();
        let mut pos = pseudo_random(2000, 11);
        let mut ids: Vec<u64> = (0..2000u64).map(|i| (i * 7919) % 2003).collect();
        let mut order = Vec::new();
        let jitter = pseudo_random(2100, 5);
        for step in 0..6 {
            if step == 3 {
                pos.extend(pseudo_random(100, 99));
                ids.extend(5000..5100);
            }
            for (x, d) in pos.iter_mut().zip(&jitter) {
                *x = (*x + (*d - DVec2::new(0.5, 0.25)) * 0.02).clamp(DVec2::ZERO, DVec2::new(0.999, 0.499));
            }
            g.sort(&pos, &ids, &mut order);
            let mut expect: Vec<u32> = (0..pos.len() as u32).collect();
            expect.sort_by_key(|&k| (g.cell_index(pos[k as usize]), ids[k as usize]));
            assert_eq!(order, expect, "step {step}");
            for (i, &k) in order.iter().enumerate() {
                let c = g.cell_index(pos[k as usize]);
                assert_eq!(g.cell_of[i] as usize, c);
                assert!((g.cell_start[c] as usize..g.cell_start[c + 1] as usize).contains(&i));
            }
            assert_eq!(*g.cell_start.last().unwrap() as usize, pos.len());
        }
    }

    #[test]
    fn wrap_and_min_image() {
        let spec = GridSpec {
            min: DVec2::ZERO,
            max: DVec2::new(1.0, 1.0),
            periodic: [Some(PeriodicAxis { min: 0.0, max: 1.0 }), None, None],
            support: 0.1,
        };
        let g = CellGrid::new(&spec).unwrap();
        assert_eq!(g.wrap(DVec2::new(1.25, 0.5)).x, 0.25);
        assert!((g.wrap(DVec2::new(-0.25, 0.5)).x - 0.75).abs() < 1e-15);
        assert!((g.min_image(DVec2::new(0.9, 0.0)).x + 0.1).abs() < 1e-15);
        let short = GridSpec { periodic: [Some(PeriodicAxis { min: 0.0, max: 0.2 }), None, None], ..spec };
        // 0.2 m of period holds 4 cells of 0.05 m; 5 are needed
        assert_eq!(
            CellGrid::<DVec2>::new(&short).unwrap_err(),
            GridError::PeriodTooShort { axis: 0, length: 0.2, needed: 0.25 }
        );
        assert!(matches!(CellGrid::new(&short), Err(GridError::PeriodTooShort { .. })));
    }
}
