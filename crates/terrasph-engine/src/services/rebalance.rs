//! Re-cutting a decomposed run's slabs by measured cost (the MPI issue's item 2): at every
//! [`Rebalance::every`]-th list rebuild the ranks compare their compute times, and when the
//! slowest exceeds the mean by more than [`Rebalance::threshold`] the cuts move to the
//! quantiles of the measured cost ([`Slabs::by_cost`]); the rebuild of `services::halo` then
//! hands each particle to its new owner. The answers do not depend on the cut.

use crate::services::halo::{Halo, Slabs, Timed, owned};
use bevy_ecs::prelude::*;
use terrasph_core::Vector;

/// When a decomposed run re-cuts its slabs by measured cost ([`Halo::rebalance`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rebalance {
    /// Re-cut when the slowest rank's compute time exceeds the ranks' mean by more than this
    /// fraction (the MPI issue's 10 %: 0.1).
    pub threshold: f64,
    /// Compare the ranks' compute times at every this many list rebuilds (the time between
    /// two checks is what is compared).
    pub every: u64,
}

impl Default for Rebalance {
    fn default() -> Self {
        Rebalance { threshold: 0.1, every: 4 }
    }
}

/// Bins of the cost histogram a re-cut places the cuts in.
const COST_BINS: usize = 4096;

impl Slabs {
    /// Cuts at the `ranks`-quantiles of the cost `weights` binned evenly over `[lo, hi)` on
    /// `axis` (each slab about as much cost), linearly within a bin; `None` when there is no
    /// cost or the cuts would not increase.
    pub fn by_cost(
        axis: usize,
        lo: f64,
        hi: f64,
        weights: &[f64],
        ranks: usize,
        periodic: Option<(f64, f64)>,
    ) -> Option<Slabs> {
        let total: f64 = weights.iter().sum();
        if total <= 0.0 || hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) || weights.is_empty() {
            return None;
        }
        let width = (hi - lo) / weights.len() as f64;
        let (mut cuts, mut below, mut bin) = (Vec::with_capacity(ranks - 1), 0.0, 0);
        for r in 1..ranks {
            let target = total * r as f64 / ranks as f64;
            while bin < weights.len() && below + weights[bin] < target {
                below += weights[bin];
                bin += 1;
            }
            let inside = weights.get(bin).copied().unwrap_or(0.0);
            let f = if inside > 0.0 { ((target - below) / inside).clamp(0.0, 1.0) } else { 0.0 };
            cuts.push(lo + (bin as f64 + f) * width);
        }
        cuts.windows(2).all(|w| w[0] < w[1]).then_some(Slabs { axis, cuts, periodic })
    }
}

/// At every [`Rebalance::every`]-th rebuild (before it migrates): the ranks compare their
/// compute times since the last check, and when the slowest exceeds the mean by more than
/// [`Rebalance::threshold`], every rank cuts the same new slabs: each particle weighs its
/// rank's compute time per owned particle, the weights are binned along the cut axis and
/// summed over the ranks, and the cuts go to the quantiles of that cost ([`Slabs::by_cost`]).
/// The rebuild then hands each particle to its new owner.
pub(crate) fn recut_by_cost<V: Vector>(world: &mut World, comm: &Timed) {
    let (rebalance, rebuilds, busy, axis) = {
        let h = world.resource::<Halo<V>>();
        (h.rebalance, h.rebuilds, h.busy, h.slabs.axis)
    };
    let Some(rb) = rebalance else { return };
    if rebuilds == 0 || rebuilds % rb.every.max(1) != 0 {
        return;
    }
    let mine = owned::<V>(world);
    let (lo, hi) = mine.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, x)| {
        (lo.min(x.get(axis)), hi.max(x.get(axis)))
    });
    let all = comm.call(|c| c.gather_f64(&[busy, mine.len() as f64, lo, hi]));
    world.resource_mut::<Halo<V>>().busy = 0.0;
    let mean = all.iter().map(|r| r[0]).sum::<f64>() / all.len() as f64;
    let slowest = all.iter().map(|r| r[0]).fold(0.0, f64::max);
    if mean.is_nan() || mean <= 0.0 || slowest <= (1.0 + rb.threshold) * mean {
        return;
    }
    let lo = all.iter().map(|r| r[2]).fold(f64::INFINITY, f64::min);
    let hi = all.iter().map(|r| r[3]).fold(f64::NEG_INFINITY, f64::max);
    let me = comm.rank();
    let weight = all[me][0] / all[me][1].max(1.0);
    let span = (hi - lo).max(f64::MIN_POSITIVE);
    let mut bins = vec![0.0; COST_BINS];
    for (_, x) in &mine {
        let b = (((x.get(axis) - lo) / span * COST_BINS as f64) as usize).min(COST_BINS - 1);
        bins[b] += weight;
    }
    let bins = comm.call(|c| c.sum_f64(&bins));
    // a hair past the highest particle, so that it falls in the last slab's range
    let hi = hi + span * 1e-9;
    let periodic = world.resource::<Halo<V>>().slabs.periodic;
    if let Some(slabs) = Slabs::by_cost(axis, lo, hi, &bins, comm.size(), periodic) {
        let mut h = world.resource_mut::<Halo<V>>();
        tracing::debug!(
            "rank {me}: slabs re-cut at {:?} (compute times {:?})",
            slabs.cuts,
            all.iter().map(|r| r[0]).collect::<Vec<_>>()
        );
        h.slabs = slabs;
        h.recuts += 1;
    }
}
