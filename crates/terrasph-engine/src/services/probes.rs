//! Probes: time series of point values, water levels, wall forces, the surge front, the
//! crater under a jet, the largest speed and the energy by phase, evaluated on the particle
//! cache (the state at the start of the step just taken). Forces in 2D are per metre of
//! thickness \[N/m\], masses \[kg/m\], energies \[J/m\]. The crater formulas are in
//! [`crate::crater`].

use crate::ground::cache::ParticleCache;
use crate::ground::kernel::with_kernel;
use crate::ground::wall_segment::RepulsiveSegment;
use crate::services::crater::{CraterPart, InitialSoil, SoilPoint, kinetic_and_potential};
use bevy_ecs::prelude::*;
use terrasph_core::{Kernel, KernelKind, Vector};

/// What a probe measures.
#[derive(Clone, Debug, PartialEq)]
pub enum ProbeKind<V: Vector> {
    /// Pressure at a point, Shepard-interpolated from the non-boundary particles \[Pa\].
    Pressure(V),
    /// Velocity at a point, Shepard-interpolated \[m/s\].
    Velocity(V),
    /// Free-surface height along the vertical line x (in 3D the line (x, z)) \[m\], found by
    /// `gauge`; NaN where there is no fluid.
    WaterLevel {
        /// Abscissa of the line \[m\].
        x: f64,
        /// z of the line in 3D \[m\] (unused in 2D).
        z: f64,
        /// How the surface is found.
        gauge: LevelGauge,
    },
    /// Force the fluid exerts on a wall (by wall index) \[N, N/m in 2D\].
    WallForce(usize),
    /// Largest x of a fluid particle minus `origin` \[m\] (the dam-break surge front).
    Front(f64),
    /// Crater under the line x = `x` (in 3D the line (x, z)) over the band of half-width
    /// `half_width` (in 3D the disc of that radius) \[m\]: depth \[m\], width \[m\], eroded and
    /// lifted soil mass \[kg/m, kg in 3D\] ([`crate::crater::measure_crater`]).
    Crater {
        /// Abscissa of the band's centre line \[m\].
        x: f64,
        /// z of the band's centre line in 3D \[m\] (unused in 2D).
        z: f64,
        /// Half-width of the band \[m\].
        half_width: f64,
    },
    /// Largest speed of the water and of the soil particles \[m/s\].
    MaxSpeed,
    /// Kinetic and potential energy of the water and of the soil, and the energy brought in
    /// by inlets \[J/m\] ([`crate::crater::kinetic_and_potential`]).
    PhaseEnergy,
}

/// How a [`ProbeKind::WaterLevel`] finds the free surface ("fluid": any particle that is
/// not a wall particle).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LevelGauge {
    /// The highest fluid particle within dx/2 of the line along x (in 3D along x and along z:
    /// the column dx × dx about it), plus dx/2.
    Top,
    /// The highest point of the line where the kernel sum of the fluid's volume
    /// Σ_j (m_j/ρ_j) W(x − x_j) is at least [`KERNEL_LEVEL_FRACTION`], between samples
    /// [`KERNEL_LEVEL_STEPS`] per dx apart, linearly interpolated.
    Kernel,
    /// The wetted length of the line above its foot y = `from`, plus `from`: the length of
    /// the line above `from` where the kernel sum c of [`LevelGauge::Kernel`] is at least
    /// [`KERNEL_LEVEL_FRACTION`], every wet stretch counted (a wire gauge's reading).
    Immersed {
        /// The gauge's foot \[m\].
        from: f64,
    },
}

/// The fluid fraction at the surface of the [`LevelGauge::Kernel`] gauge \[-\]: the kernel
/// sum Σ V_j W is ≈ 1 inside the fluid and ≈ 1/2 at its surface, where half the support is
/// filled.
pub const KERNEL_LEVEL_FRACTION: f64 = 0.5;
/// Samples per dx along the line of the [`LevelGauge::Kernel`] gauge.
pub const KERNEL_LEVEL_STEPS: f64 = 4.0;

/// The phase a probe sorts a material into.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProbePhase {
    /// Water particles.
    Water,
    /// Soil particles.
    Soil,
    /// Walls and anything else (not measured by the phase probes).
    Other,
}

/// What some probes need beyond the cache: the initial position of every cached particle
/// (same order as the cache) and the energy budget's `brought_in` \[J/m\].
#[derive(Clone, Debug, Default)]
pub struct ProbeContext<V: Vector> {
    /// `InitialPosition` by cache index (empty when no probe needs it).
    pub x0: Vec<V>,
    /// Energy brought in by inlets so far \[J/m\].
    pub brought_in: f64,
}

/// A named probe.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe<V: Vector> {
    /// Column name prefix.
    pub name: String,
    /// What it measures.
    pub kind: ProbeKind<V>,
}

/// All probes of a scene and what they need to evaluate.
#[derive(Resource, Clone, Debug)]
pub struct ProbeSet<V: Vector> {
    /// The probes.
    pub probes: Vec<Probe<V>>,
    /// Wall index by particle id (`u16::MAX` for particles that are not wall particles).
    pub wall_of_id: Vec<u16>,
    /// Repulsive segments (their force is evaluated here, not stored per step).
    pub repulsive: Vec<RepulsiveSegment<V>>,
    /// Kernel and smoothing length \[m\].
    pub kernel: KernelKind,
    /// Smoothing length \[m\].
    pub h: f64,
    /// Spacing \[m\].
    pub dx: f64,
    /// The phase of each material, by `MaterialId.0`.
    pub phase: Vec<ProbePhase>,
    /// Gravity \[m/s²\] (for the potential energy).
    pub gravity: V,
    /// By probe index: the soil's initial surface under each crater probe's line, taken from
    /// the scene's soil when the run is built (None for the other probes; a crater probe
    /// without one reads NaN).
    pub initial_soil: Vec<Option<InitialSoil>>,
}

impl<V: Vector> Probe<V> {
    /// CSV columns (name, unit) of this probe.
    pub fn columns(&self) -> Vec<(String, String)> {
        let n = &self.name;
        let axes = ["x", "y", "z"];
        match self.kind {
            ProbeKind::Pressure(_) => vec![(n.clone(), "Pa".into())],
            ProbeKind::Velocity(_) => {
                (0..V::DIM).map(|a| (format!("{n}_v{}", axes[a]), "m/s".into())).collect()
            }
            ProbeKind::WaterLevel { .. } | ProbeKind::Front(_) => vec![(n.clone(), "m".into())],
            ProbeKind::WallForce(_) => (0..V::DIM)
                .map(|a| (format!("{n}_f{}", axes[a]), if V::DIM == 2 { "N/m" } else { "N" }.into()))
                .collect(),
            ProbeKind::Crater { .. } => {
                let kg = if V::DIM == 2 { "kg/m" } else { "kg" };
                vec![
                    (format!("{n}_depth"), "m".into()),
                    (format!("{n}_width"), "m".into()),
                    (format!("{n}_eroded"), kg.into()),
                    (format!("{n}_lifted"), kg.into()),
                ]
            }
            ProbeKind::MaxSpeed => {
                vec![(format!("{n}_water"), "m/s".into()), (format!("{n}_soil"), "m/s".into())]
            }
            ProbeKind::PhaseEnergy => {
                let j = if V::DIM == 2 { "J/m" } else { "J" };
                ["water_kinetic", "water_potential", "soil_kinetic", "soil_potential", "brought_in"]
                    .iter()
                    .map(|c| (format!("{n}_{c}"), j.to_string()))
                    .collect()
            }
        }
    }

    /// Whether the probe needs [`ProbeContext::x0`].
    pub fn needs_initial_positions(&self) -> bool {
        matches!(self.kind, ProbeKind::Crater { .. } | ProbeKind::PhaseEnergy)
    }

    /// Evaluate probe number `index` of `set` on the cache of one process; `ctx` must hold
    /// the initial positions when [`Probe::needs_initial_positions`]. The same as
    /// [`Probe::part`] and [`Probe::finish`] over a single rank.
    pub fn sample(
        &self,
        index: usize,
        cache: &ParticleCache<V>,
        set: &ProbeSet<V>,
        ctx: &ProbeContext<V>,
    ) -> Vec<f64> {
        let range = self.line_range(cache, set).unwrap_or_default();
        let part = self.part(index, cache, set, ctx, &|_| true, range);
        self.finish(index, set, ctx, &[part], &|_| 0, range)
    }

    /// For a gauge that scans its line ([`LevelGauge::Kernel`], [`LevelGauge::Immersed`]):
    /// the lowest and highest y of the fluid particles of the cache within a support of the
    /// line (±∞ the wrong way round when there are none), which every rank must agree on
    /// (their minimum and maximum over the ranks) before [`Probe::part`]. None for the other
    /// probes.
    pub fn line_range(&self, cache: &ParticleCache<V>, set: &ProbeSet<V>) -> Option<(f64, f64)> {
        let ProbeKind::WaterLevel { x, z, gauge: LevelGauge::Kernel | LevelGauge::Immersed { .. } } =
            self.kind
        else {
            return None;
        };
        let fluid = |i: usize| !cache.materials[cache.mat[i] as usize].boundary;
        Some(with_kernel!(set.kernel, set.h, V::DIM, |k| {
            LineSum::new(cache, &fluid, k, x, z).y_range().unwrap_or((f64::INFINITY, f64::NEG_INFINITY))
        }))
    }

    /// What this rank's cache contributes to probe number `index` of `set`, to be combined
    /// over the ranks by [`Probe::finish`]: values at a point (and a gauge line's samples)
    /// come from the rank that `owns` the point, whose cache holds every particle within a
    /// support of it (its own and its ghosts, in one process's order, so the value is one
    /// process's bit for bit); extremes (front, top gauge, largest speed) from every rank's
    /// cache; sums (wall force, energies, the crater's masses) from the particles the rank
    /// owns, added rank by rank in `finish`. `range` is the agreed [`Probe::line_range`]
    /// (unused by the other probes).
    pub fn part(
        &self,
        index: usize,
        cache: &ParticleCache<V>,
        set: &ProbeSet<V>,
        ctx: &ProbeContext<V>,
        owns: &dyn Fn(V) -> bool,
        range: (f64, f64),
    ) -> Vec<f64> {
        let initial = set.initial_soil.get(index).and_then(Option::as_ref);
        with_kernel!(set.kernel, set.h, V::DIM, |k| self.part_with(cache, set, ctx, initial, owns, range, k))
    }

    #[allow(clippy::too_many_arguments)]
    fn part_with<K: Kernel>(
        &self,
        cache: &ParticleCache<V>,
        set: &ProbeSet<V>,
        ctx: &ProbeContext<V>,
        initial: Option<&InitialSoil>,
        owns: &dyn Fn(V) -> bool,
        range: (f64, f64),
        kernel: K,
    ) -> Vec<f64> {
        let phase = |i: usize| set.phase.get(cache.mat[i] as usize).copied().unwrap_or(ProbePhase::Other);
        let fluid = |i: usize| !cache.materials[cache.mat[i] as usize].boundary;
        let owned = |i: usize| !cache.is_ghost(i);
        let support = kernel.support();
        let shepard = |at: V| {
            let (mut sw, mut sp, mut sv) = (0.0, 0.0, V::ZERO);
            for i in 0..cache.len() {
                if !fluid(i) {
                    continue;
                }
                let r = cache.grid.min_image(at - cache.pos[i]).length();
                if r < support {
                    let w = kernel.w(r) * cache.mass[i] / cache.rho[i];
                    sw += w;
                    sp += w * cache.p[i];
                    sv += cache.vel[i] * w;
                }
            }
            if sw > 0.0 { (sp / sw, sv / sw) } else { (f64::NAN, V::splat(f64::NAN)) }
        };
        let largest = |values: &mut dyn Iterator<Item = f64>| values.fold(f64::NEG_INFINITY, f64::max);
        match self.kind {
            ProbeKind::Pressure(at) if owns(at) => vec![shepard(at).0],
            ProbeKind::Velocity(at) if owns(at) => {
                let v = shepard(at).1;
                (0..V::DIM).map(|a| v.get(a)).collect()
            }
            ProbeKind::Pressure(_) | ProbeKind::Velocity(_) => Vec::new(),
            ProbeKind::WaterLevel { x, z, gauge: LevelGauge::Kernel | LevelGauge::Immersed { .. } } => {
                let line = LineSum::new(cache, &fluid, kernel, x, z);
                let (heights, _) = self.line_heights(range, support, set.dx);
                // NaN where another rank owns the sample (finish takes each from its owner)
                heights.iter().map(|&y| if owns(line.at(y)) { line.fraction(y) } else { f64::NAN }).collect()
            }
            ProbeKind::WaterLevel { x, z, gauge: LevelGauge::Top } => {
                let near = |i: usize| {
                    let p = cache.pos[i];
                    (p.get(0) - x).abs() <= 0.5 * set.dx
                        && (V::DIM == 2 || (p.get(2) - z).abs() <= 0.5 * set.dx)
                };
                vec![largest(
                    &mut (0..cache.len()).filter(|&i| fluid(i) && near(i)).map(|i| cache.pos[i].get(1)),
                )]
            }
            ProbeKind::Front(_) => {
                vec![largest(&mut (0..cache.len()).filter(|&i| fluid(i)).map(|i| cache.pos[i].get(0)))]
            }
            ProbeKind::WallForce(wall) => {
                let f = wall_force(cache, set, wall, kernel);
                (0..V::DIM).map(|a| f.get(a)).collect()
            }
            ProbeKind::Crater { half_width, .. } => {
                let soil: Vec<usize> = (0..cache.len()).filter(|&i| phase(i) == ProbePhase::Soil).collect();
                let points: Vec<SoilPoint<V>> = soil
                    .iter()
                    .map(|&i| SoilPoint { x: cache.pos[i], x0: ctx.x0[i], mass: cache.mass[i] })
                    .collect();
                // against the stored initial soil (none: NaN in finish)
                let Some(initial) = initial else { return Vec::new() };
                CraterPart::of(&points, |k| owned(soil[k]), initial, half_width).to_words()
            }
            ProbeKind::MaxSpeed => [ProbePhase::Water, ProbePhase::Soil]
                .iter()
                .map(|&ph| {
                    largest(
                        &mut (0..cache.len())
                            .filter(|&i| phase(i) == ph)
                            .map(|i| cache.vel[i].length_squared()),
                    )
                })
                .collect(),
            ProbeKind::PhaseEnergy => {
                let mut row = Vec::with_capacity(4);
                for ph in [ProbePhase::Water, ProbePhase::Soil] {
                    let (k, p) = kinetic_and_potential(
                        (0..cache.len())
                            .filter(|&i| owned(i) && phase(i) == ph)
                            .map(|i| (cache.mass[i], cache.pos[i], ctx.x0[i], cache.vel[i])),
                        set.gravity,
                    );
                    row.extend([k, p]);
                }
                row
            }
        }
    }

    /// The heights at which a line gauge samples its line, given the fluid's `range` near it:
    /// [`LevelGauge::Kernel`] from a support above the highest particle down to a support
    /// below the lowest, dx/[`KERNEL_LEVEL_STEPS`] apart; [`LevelGauge::Immersed`] from its
    /// foot up to a support above the highest, at most that far apart (none when no fluid
    /// stands above the foot).
    fn line_heights(&self, (lo, top): (f64, f64), support: f64, dx: f64) -> (Vec<f64>, f64) {
        let mut step = dx / KERNEL_LEVEL_STEPS;
        let mut heights = Vec::new();
        if lo > top {
            return (heights, step);
        }
        match self.kind {
            ProbeKind::WaterLevel { gauge: LevelGauge::Kernel, .. } => {
                let mut y = top + support - step;
                while y >= lo - support {
                    heights.push(y);
                    y -= step;
                }
            }
            ProbeKind::WaterLevel { gauge: LevelGauge::Immersed { from }, .. } if top > from => {
                let end = top + support;
                let n = ((end - from) / step).ceil() as usize;
                step = (end - from) / n as f64;
                heights.extend((0..=n).map(|k| from + k as f64 * step));
            }
            _ => {}
        }
        (heights, step)
    }

    /// The probe's columns from the [`Probe::part`] of every rank, in rank order; `owner`
    /// names the rank that owns a point (in one process 0). `ctx` gives the energy brought
    /// in, `range` the agreed [`Probe::line_range`].
    pub fn finish(
        &self,
        index: usize,
        set: &ProbeSet<V>,
        ctx: &ProbeContext<V>,
        parts: &[Vec<f64>],
        owner: &dyn Fn(V) -> usize,
        range: (f64, f64),
    ) -> Vec<f64> {
        let largest = |k: usize| parts.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
        let sum = |k: usize| parts.iter().map(|p| p[k]).reduce(|a, b| a + b).unwrap_or(0.0);
        let root = |v2: f64| if v2.is_finite() { v2.sqrt() } else { f64::NAN };
        match self.kind {
            ProbeKind::Pressure(at) | ProbeKind::Velocity(at) => parts[owner(at)].clone(),
            ProbeKind::WaterLevel { x, z, gauge } if gauge != LevelGauge::Top => {
                let support = with_kernel!(set.kernel, set.h, V::DIM, |k| k.support());
                let (heights, step) = self.line_heights(range, support, set.dx);
                let at = |y: f64| line_point::<V>(x, y, z);
                let c: Vec<f64> = heights.iter().enumerate().map(|(s, &y)| parts[owner(at(y))][s]).collect();
                vec![match gauge {
                    LevelGauge::Immersed { from } => immersed_level(&c, step, from),
                    _ => kernel_level(&heights, &c, step),
                }]
            }
            ProbeKind::WaterLevel { .. } => {
                let top = largest(0);
                vec![if top.is_finite() { top + 0.5 * set.dx } else { f64::NAN }]
            }
            ProbeKind::Front(origin) => vec![largest(0) - origin],
            ProbeKind::WallForce(_) => (0..V::DIM).map(sum).collect(),
            ProbeKind::MaxSpeed => vec![root(largest(0)), root(largest(1))],
            ProbeKind::PhaseEnergy => {
                let mut row: Vec<f64> = (0..4).map(sum).collect();
                row.push(ctx.brought_in);
                row
            }
            ProbeKind::Crater { half_width, .. } => {
                let Some(initial) = set.initial_soil.get(index).and_then(Option::as_ref) else {
                    return vec![f64::NAN; 4];
                };
                let mut whole = CraterPart::from_words(&parts[0]);
                parts[1..].iter().for_each(|p| whole.merge(&CraterPart::from_words(p)));
                let m = whole.finish(initial, half_width);
                vec![m.depth, m.width, m.eroded, m.lifted]
            }
        }
    }
}

/// The point (x, y, z) of a vertical gauge line (z unused in 2D).
fn line_point<V: Vector>(x: f64, y: f64, z: f64) -> V {
    let mut at = V::ZERO;
    at.set(0, x);
    at.set(1, y);
    if V::DIM == 3 {
        at.set(2, z);
    }
    at
}

/// The [`LevelGauge::Kernel`] water level \[m\] from the fractions `c` at `heights`
/// (downwards, `step` = dx/[`KERNEL_LEVEL_STEPS`] apart): the first height where c reaches
/// [`KERNEL_LEVEL_FRACTION`], interpolated linearly with the sample above it (c = 0 above
/// the first); NaN where c stays below it (no fluid, or a film thinner than about h).
fn kernel_level(heights: &[f64], c: &[f64], step: f64) -> f64 {
    let mut c_above = 0.0;
    for (&y, &c) in heights.iter().zip(c) {
        if c >= KERNEL_LEVEL_FRACTION {
            return y + step * (c - KERNEL_LEVEL_FRACTION) / (c - c_above);
        }
        c_above = c;
    }
    f64::NAN
}

/// The [`LevelGauge::Immersed`] water level above the foot `from` \[m\] from the fractions
/// `c` at heights `dy` apart upwards from the foot: `from` plus the length of the
/// line where c ≥ [`KERNEL_LEVEL_FRACTION`], each crossing interpolated linearly; `from`
/// when no fluid is above the foot (no heights).
fn immersed_level(c: &[f64], dy: f64, from: f64) -> f64 {
    if c.is_empty() {
        return from;
    }
    let excess = |k: usize| c[k] - KERNEL_LEVEL_FRACTION;
    let (mut wetted, mut below) = (0.0, excess(0));
    for k in 1..c.len() {
        let above = excess(k);
        wetted += match (below >= 0.0, above >= 0.0) {
            (true, true) => dy,
            (false, false) => 0.0,
            // the wet part of a crossed interval, from its wet end to the crossing
            _ => dy * below.max(above) / (below.abs() + above.abs()),
        };
        below = above;
    }
    from + wetted
}

/// The force \[N, N/m in 2D\] the fluid exerts on wall `wall` (wall-force probe index): on
/// wall particles the pressure part of Eq. 22 between each wall particle and its fluid
/// neighbours, Σ m_f m_w (p_f/ρ_f² + p_w/ρ_w²) ∇_f W_fw (the artificial-viscosity part is left
/// out); on a repulsive wall the reaction of the Eq. 43 accelerations it gives the particles.
/// Reads the cache as it stands (the state the last evaluation used).
pub fn wall_force<V: Vector, K: Kernel>(
    cache: &ParticleCache<V>,
    set: &ProbeSet<V>,
    wall: usize,
    kernel: K,
) -> V {
    let fluid = |i: usize| !cache.materials[cache.mat[i] as usize].boundary;
    let support = kernel.support();
    let mut f = V::ZERO;
    // wall particles: pressure force of Eq. 22 between wall particle and fluid
    let s2 = support * support;
    for &w in &cache.boundary {
        let w = w as usize;
        if cache.is_ghost(w) || set.wall_of_id.get(cache.id[w] as usize).copied() != Some(wall as u16) {
            continue;
        }
        let pw = cache.p[w] / (cache.rho[w] * cache.rho[w]);
        cache.grid.for_each_candidate(w, |j| {
            if !fluid(j) {
                return;
            }
            let d = cache.grid.min_image(cache.pos[j] - cache.pos[w]);
            let r2 = d.length_squared();
            if r2 < s2 {
                let grad = d * kernel.grad_factor(r2.sqrt()); // ∇_f W_fw
                let pf = cache.p[j] / (cache.rho[j] * cache.rho[j]);
                f += grad * (cache.mass[j] * cache.mass[w] * (pf + pw));
            }
        });
    }
    // repulsive ghosts: reaction of the acceleration they give the particles
    for s in set.repulsive.iter().filter(|s| s.wall == wall) {
        for i in 0..cache.len() {
            if fluid(i) && !cache.is_ghost(i) {
                f -= s.accel(cache.pos[i]) * cache.mass[i];
            }
        }
    }
    f
}

impl<V: Vector> ProbeSet<V> {
    /// [`wall_force`] with the scene's kernel.
    pub fn wall_force(&self, cache: &ParticleCache<V>, wall: usize) -> V {
        with_kernel!(self.kernel, self.h, V::DIM, |k| wall_force(cache, self, wall, k))
    }
}

/// The kernel sum of the fluid's volume on a vertical line (x, ·, z):
/// c(y) = Σ_j (m_j/ρ_j) W(|(x, y, z) − x_j|) over the fluid particles within a support of it
/// \[-\] (≈ 1 inside the fluid; the water-level gauges read it).
struct LineSum<'a, V: Vector, K: Kernel> {
    cache: &'a ParticleCache<V>,
    kernel: K,
    x: f64,
    z: f64,
    /// The fluid particles within the support of the line (the horizontal distance).
    near: Vec<usize>,
}

impl<'a, V: Vector, K: Kernel> LineSum<'a, V, K> {
    fn new(cache: &'a ParticleCache<V>, fluid: &impl Fn(usize) -> bool, kernel: K, x: f64, z: f64) -> Self {
        let support = kernel.support();
        let mut line = Self { cache, kernel, x, z, near: Vec::new() };
        line.near = (0..cache.len())
            .filter(|&i| {
                let mut d = cache.grid.min_image(line.at(cache.pos[i].get(1)) - cache.pos[i]);
                d.set(1, 0.0);
                fluid(i) && d.length_squared() < support * support
            })
            .collect();
        line
    }

    /// The point of the line at height `y` \[m\].
    fn at(&self, y: f64) -> V {
        line_point(self.x, y, self.z)
    }

    /// c(y) \[-\].
    fn fraction(&self, y: f64) -> f64 {
        let (at, support) = (self.at(y), self.kernel.support());
        self.near
            .iter()
            .map(|&i| {
                let r = self.cache.grid.min_image(at - self.cache.pos[i]).length();
                if r < support { self.kernel.w(r) * self.cache.mass[i] / self.cache.rho[i] } else { 0.0 }
            })
            .sum()
    }

    /// The lowest and highest y of the near particles \[m\] (None when there are none).
    fn y_range(&self) -> Option<(f64, f64)> {
        let ys = self.near.iter().map(|&i| self.cache.pos[i].get(1));
        let lo = ys.clone().reduce(f64::min)?;
        Some((lo, ys.reduce(f64::max)?))
    }
}
