//! Case 7 with real boundaries, `permeameter_head.ron`: a held sand slab (x = 0.075–0.125 m,
//! 0.05 m high, under a lid) between a reservoir held at h₁ = 0.10 m and an overflow at
//! h₂ = 0.075 m. The steady Darcy discharge q = n (v̄_w − v̄_s) through the slab equals k i,
//! i = (H₁ − H₂)/L, within [`crate::seepage::Q_TOLERANCE`] (docs/validation-plan.md case 7), with H₁,
//! H₂ the heads p/γ_w + y of the two reservoirs as measured (a piezometer in each, away from
//! the slab and the walls; with the reservoirs at rest they are their levels). Also reported,
//! not checked: i from the free-surface levels (the highest particle; at dx = 2.5 mm and
//! k = 10⁻² m/s the downstream one sits 2 mm below the downstream head, which the force on
//! the tank's wall confirms; not understood), and from two piezometer taps inside the slab, as a laboratory reads it (ASTM D2434 takes i between manometer taps along the
//! sample, away from its ends).
//!
//! [`HeadSampler`] holds the measures; the coarse test (`tests/it/inflow.rs`) and the full run of
//! `terrasph validate seepage` ([`crate::seepage`]) share it.

use glam::DVec2;
use serde::Serialize;
use terrasph_engine::inflow::Inflows;
use terrasph_engine::simulation::ParticleState;
use terrasph_engine::{MaterialId, MaterialRegistry, Simulation};

use crate::seepage::{G0, N, RHO_W};
use crate::{Event, ValidationError};

/// The slab's upstream and downstream faces \[m\].
pub const SLAB: (f64, f64) = (0.075, 0.125);
/// The slab's height (the lid's line) \[m\].
pub const SLAB_HEIGHT: f64 = 0.05;
/// x of the two piezometer taps inside the slab \[m\].
pub const TAPS: (f64, f64) = (0.085, 0.115);
/// x where the two reservoir levels are read, 2.25 cm from the slab's faces \[m\].
pub const LEVELS: (f64, f64) = (0.0525, 0.1475);
/// The taps and the reservoir piezometers read the water between these heights, away from
/// the floor and the lid \[m\].
pub const TAP_HEIGHTS: (f64, f64) = (0.01, 0.04);
/// x ranges of the two reservoir piezometers, 2.5–5.5 cm from the slab's faces and at least
/// 2 cm from the tank's walls \[m\].
pub const RESERVOIRS: [(f64, f64); 2] = [(0.02, 0.05), (0.15, 0.18)];
/// Unit weight of water γ_w = ρ_w g₀ \[N/m³\].
const GAMMA_W: f64 = RHO_W * G0;

/// Time-averaged measures of one run of `permeameter_head.ron`.
#[derive(Clone, Debug, Default, Serialize)]
pub struct HeadPermeameter {
    /// Permeability k \[m/s\].
    pub k: f64,
    /// Mean Darcy discharge q = n v̄_w of the water inside the slab, more than dx from its
    /// faces, floor and lid (the soil is held: v̄_s = 0) \[m/s\].
    pub q: f64,
    /// Heads p/γ_w + y of the upstream and downstream reservoirs: the mean over the water in
    /// [`RESERVOIRS`] between [`TAP_HEIGHTS`] \[m\].
    pub heads: (f64, f64),
    /// Upstream and downstream free-surface levels: the highest water particle within dx/2
    /// of [`LEVELS`], plus dx/2 \[m\].
    pub levels: (f64, f64),
    /// Heads p/γ_w + y at the two taps: the mean over the water within dx of [`TAPS`] and
    /// between [`TAP_HEIGHTS`] \[m\].
    pub taps: (f64, f64),
    /// Number of samples averaged.
    pub samples: usize,
    /// Particles the upstream reservoir added and the overflow removed over the whole run.
    pub added: u64,
    /// See `added`.
    pub removed: u64,
}

impl HeadPermeameter {
    /// Gradient from the reservoir heads, (H₁ − H₂)/L \[-\].
    pub fn gradient(&self) -> f64 {
        (self.heads.0 - self.heads.1) / (SLAB.1 - SLAB.0)
    }

    /// Gradient from the free-surface levels \[-\].
    pub fn level_gradient(&self) -> f64 {
        (self.levels.0 - self.levels.1) / (SLAB.1 - SLAB.0)
    }

    /// Gradient between the two taps \[-\].
    pub fn tap_gradient(&self) -> f64 {
        (self.taps.0 - self.taps.1) / (TAPS.1 - TAPS.0)
    }

    /// q/(k i) − 1 with i from the reservoir heads: the checked error.
    pub fn error(&self) -> f64 {
        self.q / (self.k * self.gradient()) - 1.0
    }

    /// q/(k i) − 1 with i from the free-surface levels.
    pub fn level_error(&self) -> f64 {
        self.q / (self.k * self.level_gradient()) - 1.0
    }

    /// q/(k i) − 1 with i from the taps.
    pub fn tap_error(&self) -> f64 {
        self.q / (self.k * self.tap_gradient()) - 1.0
    }
}

/// Accumulates the measures of [`HeadPermeameter`] from snapshots of a run.
#[derive(Clone, Debug)]
pub struct HeadSampler {
    dx: f64,
    water: MaterialId,
    sum: HeadPermeameter,
}

impl HeadSampler {
    /// A sampler for a run of `permeameter_head.ron` with permeability `k` \[m/s\] at spacing
    /// `dx` \[m\]; fails when the scene has no material `water`.
    pub fn new(sim: &Simulation<DVec2>, k: f64, dx: f64) -> Result<Self, ValidationError> {
        let water =
            sim.world.resource::<MaterialRegistry>().find("water").ok_or_else(|| {
                ValidationError::Setup("permeameter: the scene has no material `water`".into())
            })?;
        Ok(HeadSampler { dx, water, sum: HeadPermeameter { k, ..Default::default() } })
    }

    /// Add one snapshot.
    pub fn sample(&mut self, sim: &mut Simulation<DVec2>) {
        let dx = self.dx;
        let ps: Vec<ParticleState<DVec2>> =
            sim.particles().into_iter().filter(|p| p.material == self.water).collect();
        let inside: Vec<f64> = ps
            .iter()
            .filter(|p| p.x.x > SLAB.0 + dx && p.x.x < SLAB.1 - dx && p.x.y > dx && p.x.y < SLAB_HEIGHT - dx)
            .map(|p| p.v.x)
            .collect();
        let level = |x: f64| {
            ps.iter()
                .filter(|p| (p.x.x - x).abs() < 0.5 * dx)
                .map(|p| p.x.y)
                .fold(f64::NEG_INFINITY, f64::max)
                + 0.5 * dx
        };
        let head = |x0: f64, x1: f64| {
            let heads: Vec<f64> = ps
                .iter()
                .filter(|p| p.x.x > x0 && p.x.x < x1 && p.x.y > TAP_HEIGHTS.0 && p.x.y < TAP_HEIGHTS.1)
                .map(|p| p.p / GAMMA_W + p.x.y)
                .collect();
            heads.iter().sum::<f64>() / heads.len() as f64
        };
        let tap = |x: f64| head(x - dx, x + dx);
        let s = &mut self.sum;
        s.q += N * inside.iter().sum::<f64>() / inside.len() as f64;
        s.heads.0 += head(RESERVOIRS[0].0, RESERVOIRS[0].1);
        s.heads.1 += head(RESERVOIRS[1].0, RESERVOIRS[1].1);
        s.levels.0 += level(LEVELS.0);
        s.levels.1 += level(LEVELS.1);
        s.taps.0 += tap(TAPS.0);
        s.taps.1 += tap(TAPS.1);
        s.samples += 1;
    }

    /// The averages of the samples so far and the reservoir's and overflow's counts; fails
    /// when no sample was taken or the scene lacks its reservoir or overflow.
    pub fn result(&self, sim: &Simulation<DVec2>) -> Result<HeadPermeameter, ValidationError> {
        let mut r = self.sum.clone();
        if r.samples == 0 {
            return Err(ValidationError::Setup("permeameter: no sample was taken".into()));
        }
        let n = r.samples as f64;
        r.q /= n;
        r.heads = (r.heads.0 / n, r.heads.1 / n);
        r.levels = (r.levels.0 / n, r.levels.1 / n);
        r.taps = (r.taps.0 / n, r.taps.1 / n);
        let flows = sim.world.resource::<Inflows<DVec2>>();
        let (Some(reservoir), Some(overflow)) = (flows.reservoirs.first(), flows.outlets.first()) else {
            return Err(ValidationError::Setup(
                "permeameter: the scene has no reservoir or no outlet".into(),
            ));
        };
        r.added = reservoir.emitted.particles;
        r.removed = overflow.removed.particles;
        Ok(r)
    }
}

/// Simulated time before the averaging window at k = 10⁻³ and 10⁻² m/s \[s\]: the head
/// profile through the slab settles within L² γ_w/(k ρ_w c₀²) ≈ 0.13 and 0.013 s (the pore
/// water's diffusion time), the reservoirs' sloshing after the start takes longer.
pub fn end_time(k: f64) -> f64 {
    if k < 5e-3 { 0.4 } else { 0.25 }
}

/// Length of the averaging window before the end \[s\].
pub const WINDOW: f64 = 0.1;

/// Interval between the samples of the window \[s\].
pub const SAMPLE_EVERY: f64 = 0.002;

/// Run `permeameter_head.ron` with permeability `k` \[m/s\] at spacing `dx` \[m\] to
/// [`end_time`] and average over the last [`WINDOW`].
pub fn run(
    k: f64,
    dx: f64,
    progress: &mut dyn FnMut(Event<'_>),
) -> Result<(HeadPermeameter, crate::report::RunInfo), ValidationError> {
    let end = end_time(k);
    let spec = crate::RunSpec {
        label: format!("case 7, constant head, k = {k:e} m/s, dx = {} mm", dx * 1000.0),
        scenario: "permeameter_head.ron",
        sets: vec![
            format!("resolution.dx={dx}"),
            format!("materials.sand.permeability={k:e}"),
            format!("time.end={end}"),
            "output.every=10.0".into(),
        ],
    };
    let mut sim = spec.build()?;
    let mut sampler = HeadSampler::new(&sim, k, dx)?;
    let info = spec.run_sampled(crate::Case::Seepage, &mut sim, progress, SAMPLE_EVERY, &mut |s| {
        if s.clock().time > end - WINDOW {
            sampler.sample(s);
        }
    })?;
    Ok((sampler.result(&sim)?, info))
}
