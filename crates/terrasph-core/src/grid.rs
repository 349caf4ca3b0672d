//! Neighbour search on a uniform cell grid, rebuilt every step.
//!
//! Particles are sorted by (cell, particle id), so neighbour sums visit neighbours in an order
//! that depends only on positions and ids, never on storage order or thread count
//! (DESIGN.md, Numerics: deterministic). Cells are at least the kernel support (2h) wide, so
//! the neighbours of a particle lie in its own cell and the 3^d adjacent ones. Rows of cells
//! along x are contiguous in the sorted order, so a 2D search scans 3 ranges, not 9 cells.

use crate::Vector;

/// A periodic axis: particles leaving at `max` re-enter at `min`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeriodicAxis {
    /// Lower bound of the period [m].
    pub min: f64,
    /// Upper bound of the period [m].
    pub max: f64,
}

impl PeriodicAxis {
    /// Period length [m].
    pub fn length(&self) -> f64 {
        self.max - self.min
    }
}

/// Grid geometry: a fixed box (the scene's domain), cell size ≥ support radius.
#[derive(Clone, Debug)]
pub struct GridSpec<V: Vector> {
    /// Lower corner of the box [m].
    pub min: V,
    /// Upper corner of the box [m].
    pub max: V,
    /// Periodic axes (None = bounded).
    pub periodic: [Option<PeriodicAxis>; 3],
    /// Kernel support radius (2h) [m].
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
    /// Sorting key buffer, reused between steps.
    keys: Vec<(u64, u32)>,
}

/// Largest number of cells a grid may have (memory guard: 8 bytes a cell).
pub const MAX_CELLS: usize = 1 << 28;

/// Errors of grid construction.
#[derive(Clone, Debug, PartialEq)]
pub enum GridError {
    /// The domain would need more cells than [`MAX_CELLS`].
    TooManyCells(usize),
    /// A periodic axis is shorter than three cells of kernel support.
    PeriodTooShort {
        /// Axis index.
        axis: usize,
        /// Period length [m].
        length: f64,
        /// Needed length, 3 × support [m].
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
                "periodic axis {axis} is {length} m long; it must be at least three kernel supports ({needed} m)"
            ),
        }
    }
}

impl std::error::Error for GridError {}

impl<V: Vector> CellGrid<V> {
    /// Lay out the cells of `spec`.
    pub fn new(spec: &GridSpec<V>) -> Result<Self, GridError> {
        let mut dims = [1usize; 3];
        let mut inv_cell = [0.0; 3];
        let mut origin = spec.min;
        for a in 0..V::DIM {
            if let Some(p) = spec.periodic[a] {
                let n = (p.length() / spec.support).floor() as usize;
                if n < 3 {
                    return Err(GridError::PeriodTooShort {
                        axis: a,
                        length: p.length(),
                        needed: 3.0 * spec.support,
                    });
                }
                dims[a] = n;
                inv_cell[a] = n as f64 / p.length();
                origin.set(a, p.min);
            } else {
                let len = (spec.max.get(a) - spec.min.get(a)).max(spec.support);
                dims[a] = ((len / spec.support).ceil() as usize).max(1);
                inv_cell[a] = 1.0 / spec.support;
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
            keys: Vec::new(),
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

    /// Wrap a position into the periodic box (identity on bounded axes).
    #[inline]
    pub fn wrap(&self, mut x: V) -> V {
        for a in 0..V::DIM {
            if let Some(p) = self.periodic[a] {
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

    /// Minimum-image difference x_i − x_j on periodic axes.
    #[inline(always)]
    pub fn min_image(&self, mut d: V) -> V {
        if self.any_periodic {
            for a in 0..V::DIM {
                if let Some(p) = self.periodic[a] {
                    let l = p.length();
                    let v = d.get(a);
                    d.set(a, v - l * (v / l).round());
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

    /// Sort particles by (cell, id). `order` is filled with the input indices in sorted order;
    /// on entry it may hold the previous step's order, which makes the sort nearly linear.
    pub fn sort(&mut self, positions: &[V], ids: &[u64], order: &mut Vec<u32>) {
        let n = positions.len();
        if order.len() != n || order.iter().any(|&i| i as usize >= n) {
            order.clear();
            order.extend(0..n as u32);
        }
        let mut keys = std::mem::take(&mut self.keys);
        keys.clear();
        keys.extend(order.iter().map(|&i| {
            let c = self.cell_index(positions[i as usize]) as u64;
            // Cell indices are below 2^28 (MAX_CELLS), ids below 2^36 (checked by the engine).
            ((c << 36) | (ids[i as usize] & ((1 << 36) - 1)), i)
        }));
        keys.sort_unstable_by_key(|k| k.0);
        self.keys = keys;
        order.clear();
        order.extend(self.keys.iter().map(|k| k.1));
        // Bucket boundaries.
        self.cell_start.iter_mut().for_each(|c| *c = 0);
        self.cell_of.clear();
        for k in &self.keys {
            let c = (k.0 >> 36) as usize;
            self.cell_start[c + 1] += 1;
            self.cell_of.push(c as u32);
        }
        for c in 0..self.cell_start.len() - 1 {
            self.cell_start[c + 1] += self.cell_start[c];
        }
    }

    /// Call `f(j)` for every sorted index j in the cells adjacent to sorted particle `i`
    /// (including i itself). Order is fixed: by cell row, then along the row.
    #[inline(always)]
    pub fn for_each_candidate(&self, i: usize, mut f: impl FnMut(usize)) {
        let c = self.cell_of[i] as usize;
        let nx = self.dims[0];
        let ny = self.dims[1];
        let cx = c % nx;
        let rest = c / nx;
        let cy = rest % ny;
        let cz = rest / ny;
        let zr: &[isize] = if V::DIM == 3 { &[-1, 0, 1] } else { &[0] };
        for &dz in zr {
            let Some(z) = self.shift(cz, dz, 2) else { continue };
            for dy in -1isize..=1 {
                let Some(y) = self.shift(cy, dy, 1) else { continue };
                let row = (z * ny + y) * nx;
                if self.periodic[0].is_some() {
                    for dx in -1isize..=1 {
                        let x = (cx as isize + dx).rem_euclid(nx as isize) as usize;
                        let cell = row + x;
                        for j in self.cell_start[cell]..self.cell_start[cell + 1] {
                            f(j as usize);
                        }
                    }
                } else {
                    let lo = row + cx.saturating_sub(1);
                    let hi = row + (cx + 1).min(nx - 1);
                    for j in self.cell_start[lo]..self.cell_start[hi + 1] {
                        f(j as usize);
                    }
                }
            }
        }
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
        assert!(matches!(CellGrid::new(&short), Err(GridError::PeriodTooShort { .. })));
    }
}
