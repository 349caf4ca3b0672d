//! The sub-domains of a decomposed run, by recursive coordinate bisection (the MPI issue,
//! item 2): the ranks `[0, n)` are split into `[0, n/2)` and `[n/2, n)` at a cut across the
//! longest side of their particles' box, with as many particles on each side as ranks, and
//! each half again until every rank has a box of its own. Two ranks get two slabs; four in 2D
//! get blocks where a half is about as tall as wide (the dam break's tank: across x, then its
//! left half across y and its right half across x); 64 in a cube get 4 × 4 × 4 blocks, whose
//! halos hold far fewer ghosts than 64 thin slabs would (the model in `benches/README.md`). Only geometry lives here: `services::halo` decides who owns and who
//! copies what with it.

use bevy_ecs::prelude::*;
use terrasph_core::grid::wrap_periodic;
use terrasph_core::{PeriodicAxis, Vector};

/// One cut of the bisection: positions whose coordinate `axis` is below `at` \[m\] go to the
/// lower half of the node's ranks, the others (the cut itself included) to the upper half.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cut {
    /// The axis cut across.
    pub axis: usize,
    /// Where \[m\].
    pub at: f64,
}

/// The sub-domains: rank r owns the (wrapped) positions in its box. The boxes tile space: a
/// box is open-ended where no cut bounds it (or reaches the domain's ends on a periodic axis).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Domains {
    /// Number of ranks.
    pub ranks: usize,
    /// The ranks − 1 cuts of the bisection in preorder: the node of ranks `[a, b)` (two or
    /// more) splits at its cut into `[a, m)` below and `[m, b)` above, `m = a + (b − a)/2`;
    /// the lower node's cuts follow it, then the upper node's.
    pub cuts: Vec<Cut>,
    /// Each axis's (min, max) when it is periodic \[m\], by axis.
    pub periodic: Vec<Option<(f64, f64)>>,
}

/// The share of a scene that one rank of a decomposed run spawns (`Scene::build_rank`): the
/// boxes cut by count over every particle of the scene where it starts, and this rank. While
/// the world holds it, the setups' writes spawn only the particles this rank owns
/// ([`kept`]); `Simulation::decompose` then takes its boxes, so that each rank's peak memory
/// holds its share of the particles and not the whole scene.
#[derive(Resource, Clone, Debug)]
pub struct SpawnShare {
    /// The boxes, cut by count over the scene's particles ([`Domains::by_count`]).
    pub domains: Domains,
    /// This rank.
    pub rank: usize,
    /// The periodic axes, to wrap a position before it is looked up.
    periodic: [Option<PeriodicAxis>; 3],
}

impl SpawnShare {
    /// Rank `rank`'s share of `ranks`, the boxes cut by count over `points`, every particle's
    /// starting position (unwrapped), as a decomposition would cut them after a full build.
    pub fn by_count<V: Vector>(
        points: &[V],
        periodic: [Option<PeriodicAxis>; 3],
        rank: usize,
        ranks: usize,
    ) -> SpawnShare {
        let wrapped = points.iter().map(|x| wrap_periodic(&periodic, *x)).collect();
        let bounds = (0..V::DIM).map(|a| periodic[a].map(|p| (p.min, p.max))).collect();
        SpawnShare { domains: Domains::by_count(wrapped, ranks, bounds), rank, periodic }
    }

    /// Whether this rank owns a particle starting at `x`.
    pub fn keeps<V: Vector>(&self, x: V) -> bool {
        self.domains.owner(wrap_periodic(&self.periodic, x)) == self.rank
    }
}

/// `items` without those another rank spawns when `world` is being built as one rank's share
/// ([`SpawnShare`]; `at`: an item's starting position), all of them otherwise.
pub fn kept<V: Vector, T>(world: &World, items: Vec<T>, at: impl Fn(&T) -> V) -> Vec<T> {
    match world.get_resource::<SpawnShare>() {
        Some(share) => items.into_iter().filter(|t| share.keeps(at(t))).collect(),
        None => items,
    }
}

/// Where the node of ranks `[a, b)` splits.
fn middle(a: usize, b: usize) -> usize {
    a + (b - a) / 2
}

impl Domains {
    /// The bisection of `points` (wrapped positions) into `ranks` boxes of about as many points
    /// each: every node cuts across the longest side of its points' box (the first such axis
    /// on a tie), at the point that leaves `m − a` of `b − a` shares below it.
    pub fn by_count<V: Vector>(
        mut points: Vec<V>,
        ranks: usize,
        periodic: Vec<Option<(f64, f64)>>,
    ) -> Domains {
        let mut cuts = Vec::with_capacity(ranks.saturating_sub(1));
        bisect(&mut points, 0, ranks.max(1), &mut cuts);
        Domains { ranks: ranks.max(1), cuts, periodic }
    }

    /// Walks the tree from the root to a leaf, going below each node's cut where
    /// `below(cut, m)` says so (`m`: the node's first upper rank); the leaf's rank.
    fn descend(&self, mut below: impl FnMut(Cut, usize) -> bool) -> usize {
        let (mut a, mut b, mut node) = (0, self.ranks, 0);
        while b - a >= 2 {
            let m = middle(a, b);
            if below(self.cuts[node], m) {
                node += 1;
                b = m;
            } else {
                // skip the lower node's m − a − 1 cuts
                node += m - a;
                a = m;
            }
        }
        a
    }

    /// The rank owning the wrapped position `x`.
    pub fn owner<V: Vector>(&self, x: V) -> usize {
        self.descend(|c, _| x.get(c.axis) < c.at)
    }

    /// Rank `r`'s box (lower, upper corner) as its cuts bound it, ±∞ where none does.
    fn raw_box<V: Vector>(&self, r: usize) -> (V, V) {
        let (mut lo, mut hi) = (V::splat(f64::NEG_INFINITY), V::splat(f64::INFINITY));
        self.descend(|c, m| {
            if r < m {
                hi.set(c.axis, hi.get(c.axis).min(c.at));
            } else {
                lo.set(c.axis, lo.get(c.axis).max(c.at));
            }
            r < m
        });
        (lo, hi)
    }

    /// Rank `r`'s box (lower, upper corner) \[m\]: open-ended (±∞) where no cut bounds it, up
    /// to the domain's ends on a periodic axis.
    pub fn bounds<V: Vector>(&self, r: usize) -> (V, V) {
        let (mut lo, mut hi) = self.raw_box::<V>(r);
        for (axis, p) in self.periodic.iter().enumerate().take(V::DIM) {
            if let Some((min, max)) = *p {
                lo.set(axis, lo.get(axis).max(min));
                hi.set(axis, hi.get(axis).min(max));
            }
        }
        (lo, hi)
    }

    /// Whether the wrapped position `x` is within `w` of rank `r`'s box along every axis
    /// (through the periodic images on a periodic axis): a cube around the box, which holds the
    /// ball of radius `w` around it.
    pub fn within<V: Vector>(&self, r: usize, x: V, w: f64) -> bool {
        let (lo, hi) = self.bounds::<V>(r);
        (0..V::DIM).all(|axis| {
            let (a, b) = (lo.get(axis), hi.get(axis));
            let near = |x: f64| x >= a - w && x <= b + w;
            let x = x.get(axis);
            match self.periodic.get(axis).copied().flatten() {
                Some((min, max)) => near(x) || near(x - (max - min)) || near(x + (max - min)),
                None => near(x),
            }
        })
    }

    /// The same tree with each cut moved to where `place` puts it, node by node in preorder:
    /// `place(lo, hi, axis, fraction)` is given the node's box as the new cuts above it bound
    /// it (±∞ where none does), the axis of its cut and the share `(m − a)/(b − a)` of what
    /// it holds that should lie below the cut, and returns the new cut; `None` from `place`
    /// stops the walk and makes the result `None` (no cut moves). Every node is visited in
    /// the same order on every rank, so `place` may make collective calls.
    pub fn recut<V: Vector>(
        &self,
        mut place: impl FnMut(V, V, usize, f64) -> Option<f64>,
    ) -> Option<Domains> {
        let mut cuts = self.cuts.clone();
        let lo = V::splat(f64::NEG_INFINITY);
        let hi = V::splat(f64::INFINITY);
        recut_node(&mut cuts, 0, 0, self.ranks, lo, hi, &mut place)?;
        Some(Domains { ranks: self.ranks, cuts, periodic: self.periodic.clone() })
    }

    /// The axes cut across, by node in preorder.
    pub fn axes(&self) -> Vec<usize> {
        self.cuts.iter().map(|c| c.axis).collect()
    }
}

/// Preorder bisection of `points` over ranks `[a, b)`, pushing each node's cut.
fn bisect<V: Vector>(points: &mut [V], a: usize, b: usize, cuts: &mut Vec<Cut>) {
    if b - a < 2 {
        return;
    }
    let (lo, hi) =
        points.iter().fold((V::splat(f64::INFINITY), V::splat(f64::NEG_INFINITY)), |(lo, hi), x| {
            (lo.min_elem(*x), hi.max_elem(*x))
        });
    let extent = |k: usize| hi.get(k) - lo.get(k);
    let axis = (0..V::DIM).fold(0, |best, k| if extent(k) > extent(best) { k } else { best });
    points.sort_unstable_by(|p, q| p.get(axis).total_cmp(&q.get(axis)));
    let m = middle(a, b);
    let at = points.get(points.len() * (m - a) / (b - a)).map_or(f64::INFINITY, |p| p.get(axis));
    cuts.push(Cut { axis, at });
    let below = points.partition_point(|p| p.get(axis) < at);
    let (lower, upper) = points.split_at_mut(below);
    bisect(lower, a, m, cuts);
    bisect(upper, m, b, cuts);
}

/// [`Domains::recut`] at the node of ranks `[a, b)` whose cut is `cuts[node]`, inside the box
/// `lo`–`hi`.
fn recut_node<V: Vector>(
    cuts: &mut [Cut],
    node: usize,
    a: usize,
    b: usize,
    lo: V,
    hi: V,
    place: &mut impl FnMut(V, V, usize, f64) -> Option<f64>,
) -> Option<()> {
    if b - a < 2 {
        return Some(());
    }
    let m = middle(a, b);
    let axis = cuts[node].axis;
    let at = place(lo, hi, axis, (m - a) as f64 / (b - a) as f64)?;
    cuts[node].at = at;
    let (mut below, mut above) = (hi, lo);
    below.set(axis, at);
    above.set(axis, at);
    recut_node(cuts, node + 1, a, m, lo, below, place)?;
    recut_node(cuts, node + m - a, m, b, above, hi, place)
}

/// Where to cut so that each side's work, its own cost and the cost within `reach` \[m\] of
/// the cut on the other side (its ghosts), is its share: the lower side's `fraction` of the
/// whole and the upper side's the rest, (1 − f) C(c + r) = f (T − C(c − r)), with C the cost
/// below a coordinate (the `weights` binned evenly over `[lo, hi)`, spread evenly within a bin)
/// and T the total. `None` when there is no cost or no span. With `reach` 0 it is the
/// coordinate below which `fraction` of the cost lies.
pub fn cost_cut(lo: f64, hi: f64, weights: &[f64], fraction: f64, reach: f64) -> Option<f64> {
    let total: f64 = weights.iter().sum();
    if total <= 0.0 || hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) || weights.is_empty() {
        return None;
    }
    let width = (hi - lo) / weights.len() as f64;
    let mut below = Vec::with_capacity(weights.len() + 1);
    below.push(0.0);
    for w in weights {
        below.push(below.last().copied().unwrap_or(0.0) + w);
    }
    let cum = |x: f64| {
        let t = ((x - lo) / width).clamp(0.0, weights.len() as f64);
        let b = (t as usize).min(weights.len() - 1);
        below[b] + weights[b] * (t - b as f64)
    };
    // g(c) = (1 − f) C(c + r) − f (T − C(c − r)) rises with c: bisect it
    let g = |c: f64| (1.0 - fraction) * cum(c + reach) - fraction * (total - cum(c - reach));
    let (mut a, mut b) = (lo - reach, hi + reach);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if g(m) < 0.0 { a = m } else { b = m }
    }
    Some(0.5 * (a + b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DVec2, DVec3};

    #[test]
    fn two_ranks_get_the_slabs_of_a_cut_at_the_median_of_the_longest_side() {
        let points: Vec<DVec2> =
            (0..100).map(|i| DVec2::new(i as f64 * 0.01, 0.1 * (i % 3) as f64)).collect();
        let d = Domains::by_count(points.clone(), 2, vec![None, None]);
        assert_eq!(d.cuts, vec![Cut { axis: 0, at: 0.5 }]);
        let below = points.iter().filter(|p| d.owner(**p) == 0).count();
        assert_eq!(below, 50);
        assert_eq!(d.owner(DVec2::new(0.5, 0.0)), 1, "a cut belongs to the upper side");
        assert!(d.within(1, DVec2::new(0.45, 7.0), 0.05) && !d.within(1, DVec2::new(0.44, 0.0), 0.05));
    }

    #[test]
    fn four_ranks_on_a_square_get_four_blocks_of_a_quarter_each() {
        let points: Vec<DVec2> =
            (0..40).flat_map(|i| (0..40).map(move |j| DVec2::new(i as f64, j as f64 * 1.01))).collect();
        let d = Domains::by_count(points.clone(), 4, vec![None, None]);
        assert_eq!(d.axes(), vec![1, 0, 0], "the longer side first, then across it in each half");
        let mut count = [0; 4];
        for p in &points {
            count[d.owner(*p)] += 1;
        }
        assert_eq!(count, [400; 4]);
        // each point lies in its owner's box and in no other
        for p in &points {
            for r in 0..4 {
                let (lo, hi) = d.bounds::<DVec2>(r);
                let inside = p.x >= lo.x && p.x < hi.x && p.y >= lo.y && p.y < hi.y;
                assert_eq!(inside, d.owner(*p) == r, "{p} in box {r}: {lo} {hi}");
            }
        }
        // a corner's reach: the block diagonally opposite is within 1.5 of the centre only
        let centre = DVec2::new(19.5, 20.0);
        assert!((0..4).all(|r| d.within(r, centre, 1.5)));
        assert!(!d.within(0, DVec2::new(38.0, 38.0), 1.5));
    }

    #[test]
    fn three_and_five_ranks_share_the_points_and_reach_through_periodic_ends() {
        let points: Vec<DVec3> = (0..600)
            .map(|i| DVec3::new((i % 10) as f64 * 0.1, ((i / 10) % 6) as f64 * 0.1, (i / 60) as f64 * 0.1))
            .collect();
        for ranks in [3, 5] {
            let d = Domains::by_count(points.clone(), ranks, vec![Some((0.0, 1.0)), None, None]);
            assert_eq!(d.cuts.len(), ranks - 1);
            let mut count = vec![0; ranks];
            for p in &points {
                count[d.owner(*p)] += 1;
            }
            let (min, max) = (count.iter().min().unwrap(), count.iter().max().unwrap());
            assert!(max - min <= 60, "{ranks} ranks: {count:?}");
        }
        let d = Domains::by_count(points, 2, vec![Some((0.0, 1.0)), None, None]);
        assert_eq!(d.cuts, vec![Cut { axis: 0, at: 0.5 }]);
        assert_eq!(d.bounds::<DVec3>(1).1.x, 1.0, "the upper box ends at the periodic end");
        assert!(d.within(1, DVec3::new(0.02, 0.0, 0.0), 0.05), "[0.5, 1) reaches 0.02 across the end");
        assert!(!d.within(1, DVec3::new(0.06, 0.0, 0.0), 0.05));
    }

    #[test]
    fn a_recut_places_each_node_where_the_place_says_inside_the_new_boxes() {
        let points: Vec<DVec2> =
            (0..20).flat_map(|i| (0..15).map(move |j| DVec2::new(i as f64, j as f64))).collect();
        let d = Domains::by_count(points, 4, vec![None, None]);
        assert_eq!(d.axes(), vec![0, 1, 1]);
        let mut seen = Vec::new();
        let moved = d
            .recut::<DVec2>(|lo, hi, axis, f| {
                seen.push((lo, hi, axis, f));
                Some(if axis == 0 { 7.0 } else { 3.0 })
            })
            .unwrap();
        assert_eq!(moved.axes(), d.axes());
        assert_eq!(moved.cuts.iter().map(|c| c.at).collect::<Vec<_>>(), vec![7.0, 3.0, 3.0]);
        assert_eq!(seen[1].1.x, 7.0, "the lower node is bounded by its parent's new cut");
        assert_eq!(seen[2].0.x, 7.0);
        assert!(seen.iter().all(|s| s.3 == 0.5));
        assert_eq!(d.recut::<DVec2>(|_, _, _, _| None), None);
    }

    #[test]
    fn without_halos_the_cut_puts_the_fraction_of_the_cost_below_it() {
        // cost 3 in the bin [0, 1), 1 in [1, 2): half of it lies below 2/3
        assert!((cost_cut(0.0, 2.0, &[3.0, 1.0], 0.5, 0.0).unwrap() - 2.0 / 3.0).abs() < 1e-12);
        assert!((cost_cut(0.0, 4.0, &[1.0; 4], 0.25, 0.0).unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(cost_cut(0.0, 1.0, &[0.0; 4], 0.5, 0.0), None, "no cost, no cut");
    }

    #[test]
    fn a_cut_with_halos_gives_each_side_its_share_of_its_own_and_its_ghosts_cost() {
        // uniform cost 1 per unit over [0, 10): without halos the middle
        let w = [1.0; 10];
        let c = cost_cut(0.0, 10.0, &w, 0.5, 0.0).unwrap();
        assert!((c - 5.0).abs() < 1e-9, "{c}");
        // the same halo on both sides: still the middle
        assert!((cost_cut(0.0, 10.0, &w, 0.5, 1.0).unwrap() - 5.0).abs() < 1e-9);
        // all the cost in [0, 4) (4 units) and 1 more in [9, 10): without a halo the cut lies at 2.5
        let mut w = [0.0; 10];
        w[..4].fill(1.0);
        w[9] = 1.0;
        assert!((cost_cut(0.0, 10.0, &w, 0.5, 0.0).unwrap() - 2.5).abs() < 1e-9);
        // with a reach of 1 the lower side also computes [c, c + 1) and the upper [c − 1, c):
        // at c = 2.5 both hold 3.5 (2.5 + 1 and 1.5 + 1 + 1)
        let c = cost_cut(0.0, 10.0, &w, 0.5, 1.0).unwrap();
        assert!((c - 2.5).abs() < 1e-9, "{c}");
        // one rank of three below: (2/3) C(c + 1) = (1/3) (5 − C(c − 1))
        let c = cost_cut(0.0, 10.0, &w, 1.0 / 3.0, 1.0).unwrap();
        let cum = |x: f64| x.clamp(0.0, 4.0) + (x - 9.0).clamp(0.0, 1.0);
        assert!(((2.0 / 3.0) * cum(c + 1.0) - (1.0 / 3.0) * (5.0 - cum(c - 1.0))).abs() < 1e-9, "{c}");
        assert_eq!(cost_cut(0.0, 1.0, &[0.0; 4], 0.5, 0.1), None);
    }
}
