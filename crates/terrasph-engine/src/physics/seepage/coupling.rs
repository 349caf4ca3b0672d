//! The soil–water coupling pass (Bui et al. 2007, Eqs. 41–42 with the Fix of docs/physics.md).

use super::SeepageMaterials;
use crate::ground::cache::ParticleCache;
use crate::ground::config::SimConfig;
use crate::ground::kernel::with_kernel;
use crate::ground::list_rows::ListRows;
use bevy_ecs::prelude::*;
use rayon::prelude::*;
use terrasph_core::seepage::{
    FitGradient, LinearFit, pair_drag_accelerations, pair_drag_force, pore_coupling_frequency,
    pore_coupling_limiter, pore_coupling_stiffness, pore_reaction_density_rate,
};
use terrasph_core::{Kernel, Vector};

/// Least number of water neighbours, as a multiple of the unknowns DIM + 1, for the
/// pore-pressure fit at a soil particle (fewer: no pore-pressure term, as for dry soil).
pub const FIT_SAMPLES_PER_UNKNOWN: usize = 2;

/// Least water volume fraction Σ_a V_a W_ia around a soil particle for the pore-pressure term
/// \[-\]: a soil particle wetted on less than about half its support (a dry surface hit by a
/// few drops) gets the drag only.
pub const FIT_MIN_WET_FRACTION: f64 = 0.5;

/// System (`Forces/Extra`): the coupling of soil with a porosity n and permeability k to the
/// water around it. For soil particle i and water particle a within the kernel support, the
/// pair drag F_ia = n_i² γ_w (v_a − v_i) V_i V_a W_ia \[N/m\] (γ_w = ρ_w · 9.81 m/s², V = m/ρ)
/// adds F_ia/m_i to the soil and −F_ia/(n_i m_a) to the water (equal and opposite momentum,
/// `terrasph_core::seepage`); the soil also gets the pore-pressure term −∇p_w/ρ_s \[m/s²\]
/// with ∇p_w = Σ_a c_ia p_a⁺ from a weighted linear fit of the water pressures around it,
/// clipped at zero (p⁺ = max(p, 0): no suction, see [`coupling_pass`]; weights V_a W_ia; exact
/// for a hydrostatic field next to a wall or a free surface), whose
/// work the water pays for through the density rate of
/// `terrasph_core::seepage::pore_reaction_density_rate` (the skeleton compresses the pore
/// water; no energy is created); and both phases get the imposed mean gradient, −∇p̄/ρ_w and
/// −∇p̄/ρ_s. Reads the cache's positions, velocities, masses, densities, pressures,
/// materials and neighbour list (through the coupled pairs of [`coupled_rows`], derived again
/// when the list is built); adds to its `rates.acc` and, for water next to seepage soil,
/// `rates.drho`.
/// Where the pore-pressure spring would outrun the time step, both the term and its reaction
/// are scaled down ([`terrasph_core::seepage::pore_coupling_limiter`]), counted in
/// [`PoreCouplingStats`] (over every rank's own particles in a decomposed run).
pub fn seepage_coupling<V: Vector>(
    mut cache: ResMut<ParticleCache<V>>,
    seepage: Res<SeepageMaterials<V>>,
    config: Res<SimConfig<V>>,
    mut stats: ResMut<PoreCouplingStats>,
    comm: Option<Res<crate::ground::comm::Comm>>,
    mut fits: Local<Vec<Option<FitGradient>>>,
    mut rows: Local<ListRows>,
) {
    let fits = &mut *fits;
    coupled_rows(&cache, &seepage, &mut rows);
    let step = PoreStep { cfl_h: config.cfl * config.h, dt_fixed: config.dt_fixed };
    let limited = with_kernel!(config.kernel, config.h, V::DIM, |k| coupling_pass(
        &mut cache, &seepage, &rows, k, step, fits
    ));
    let limited = match comm {
        // over several ranks: the step's record of all of them, in rank order
        Some(comm) => comm
            .gather_f64(&[limited.particles as f64, limited.smallest, limited.largest_omega_dt])
            .iter()
            .map(|r| LimitedFits { particles: r[0] as u64, smallest: r[1], largest_omega_dt: r[2] })
            .fold(LimitedFits::NONE, LimitedFits::merge),
        None => limited,
    };
    stats.record(limited);
}

/// Bring `rows` up to date with the cache's neighbour list: a seepage soil particle's row
/// holds its listed water neighbours, a water particle's its listed seepage soil neighbours,
/// any other particle's nothing (the pairs [`coupling_pass`] reads, in the list's order).
pub fn coupled_rows<V: Vector>(cache: &ParticleCache<V>, seepage: &SeepageMaterials<V>, rows: &mut ListRows) {
    let mat = &cache.mat;
    let is_soil = |i: usize| seepage.soil.get(mat[i] as usize).is_some_and(Option::is_some);
    let is_water = |i: usize| seepage.water.get(mat[i] as usize).copied().unwrap_or(false);
    rows.refresh(
        cache,
        |i| is_soil(i) || is_water(i),
        |i, j| (is_soil(i) && is_water(j)) || (is_water(i) && is_soil(j)),
    );
}

/// The largest step the time-step criteria allow next to water of sound speed c: C h/c
/// (Eq. 48 without the viscosity terms, which only shorten it), or the scene's fixed step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoreStep {
    /// CFL factor × smoothing length \[m\].
    pub cfl_h: f64,
    /// `time.dt_fixed` \[s\], when set.
    pub dt_fixed: Option<f64>,
}

impl PoreStep {
    /// Δt \[s\] next to water whose largest sound speed is `c_max` \[m/s\].
    pub fn dt(&self, c_max: f64) -> f64 {
        self.dt_fixed.unwrap_or(self.cfl_h / c_max)
    }
}

/// How often the pore-pressure limiter acted in one step: soil particles whose term was
/// scaled down, the smallest factor (1 when none) and the largest ω Δt before limiting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitedFits {
    /// Soil particles with a factor below 1.
    pub particles: u64,
    /// Smallest factor α.
    pub smallest: f64,
    /// Largest ω_i Δt over the soil particles with a fit, before the limiter \[-\].
    pub largest_omega_dt: f64,
}

impl LimitedFits {
    /// No particle limited.
    pub const NONE: LimitedFits = LimitedFits { particles: 0, smallest: 1.0, largest_omega_dt: 0.0 };
    fn merge(self, o: LimitedFits) -> LimitedFits {
        LimitedFits {
            particles: self.particles + o.particles,
            smallest: self.smallest.min(o.smallest),
            largest_omega_dt: self.largest_omega_dt.max(o.largest_omega_dt),
        }
    }
}

/// Resource: the pore-pressure limiter's record over the run, reported in `summary.json`
/// (`pore_coupling`) and in the log at the end.
#[derive(Resource, Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct PoreCouplingStats {
    /// Steps in which at least one soil particle's pore-pressure term was scaled down.
    pub limited_steps: u64,
    /// Soil particle-steps scaled down.
    pub limited_particle_steps: u64,
    /// Smallest factor applied (1 when never limited).
    pub smallest_factor: f64,
    /// Largest ω Δt of the pore-pressure spring seen, before the limiter \[-\]
    /// (`terrasph_core::seepage::PORE_COUPLING_MAX_OMEGA_DT` is the cap).
    pub largest_omega_dt: f64,
}

impl Default for PoreCouplingStats {
    fn default() -> Self {
        PoreCouplingStats {
            limited_steps: 0,
            limited_particle_steps: 0,
            smallest_factor: 1.0,
            largest_omega_dt: 0.0,
        }
    }
}

impl PoreCouplingStats {
    /// Add one step's record.
    pub fn record(&mut self, l: LimitedFits) {
        self.largest_omega_dt = self.largest_omega_dt.max(l.largest_omega_dt);
        if l.particles > 0 {
            self.limited_steps += 1;
            self.limited_particle_steps += l.particles;
            self.smallest_factor = self.smallest_factor.min(l.smallest);
        }
    }
}

/// The work of [`seepage_coupling`] on plain data, in two parallel passes: the soil particles
/// (drag, pore-pressure term, and each one's fit kept in `fits`), then the water particles
/// (drag and the reaction of the pore-pressure term, from those fits). `fits` is scratch,
/// resized to the particle count.
///
/// The fit takes p⁺ = max(p_a, 0) and the reaction acts on water with p_a > 0 only: water in
/// tension neither pulls the skeleton nor is stretched by it. Without the clip the dry soil
/// thrown up by a 100 m/s jet stretches the few water particles among it to half their density
/// (tension of the order of −B, far beyond the cavitation of real pore water near −100 kPa);
/// with it the pair still creates no energy, since a water particle whose pressure the force
/// ignores gets no reaction.
///
/// Each fit is scaled by the limiter of `terrasph_core::seepage::pore_coupling_limiter` with
/// the step `step` allows next to its water before it is used or kept; returns how many were.
/// `rows` are the coupled pairs of [`coupled_rows`], current with the cache's list.
pub fn coupling_pass<V: Vector, K: Kernel>(
    cache: &mut ParticleCache<V>,
    seepage: &SeepageMaterials<V>,
    rows: &ListRows,
    kernel: K,
    step: PoreStep,
    fits: &mut Vec<Option<FitGradient>>,
) -> LimitedFits {
    debug_assert!(rows.is_current(cache), "coupled_rows before coupling_pass");
    // m/ρ once per particle and the drag coefficient once per pair of materials, so a pair
    // does not divide for them (the same expressions, so the same bits)
    cache.fill_volumes();
    let n_mat = cache.materials.len();
    let drag_coef: Vec<f64> = (0..n_mat * n_mat)
        .map(|k| match seepage.soil.get(k / n_mat).copied().flatten() {
            Some(s) => s.params.drag_coefficient(cache.materials[k % n_mat].rho0),
            None => 0.0,
        })
        .collect();
    let coef_of = |soil: usize, water: usize| drag_coef[soil * n_mat + water];
    let ParticleCache {
        pos, vel, mass, rho, p, c: sound, mat, rates, materials, grid, volume, ghost, ..
    } = cache;
    let (pos, vel, mass, rho, p, sound, mat, materials, grid, volume) =
        (&*pos, &*vel, &*mass, &*rho, &*p, &*sound, &*mat, &*materials, &*grid, &*volume);
    // the limiter's record counts a ghost of another rank there, not here
    let is_ghost = |i: usize| ghost.get(i).copied().unwrap_or(false);
    let s2 = kernel.support() * kernel.support();
    let soil_of = |i: usize| seepage.soil.get(mat[i] as usize).copied().flatten();
    let min_samples = FIT_SAMPLES_PER_UNKNOWN * (V::DIM + 1);
    let g_imp = seepage.imposed_gradient;
    fits.clear();
    fits.resize(pos.len(), None);
    // pass 1: soil particles
    let limited = rates
        .par_iter_mut()
        .zip(fits.par_iter_mut())
        .with_min_len(256)
        .enumerate()
        .map(|(i, (out, fit_out))| {
            let Some(s) = soil_of(i) else { return LimitedFits::NONE };
            let xi = pos[i];
            let vol_i = volume[i];
            let mut fit = LinearFit::default();
            let mut wet = 0.0;
            let mut force = V::ZERO;
            // the water neighbours (rows: in the list's order)
            for &a in rows.row(i) {
                let a = a as usize;
                let d = grid.min_image(pos[a] - xi);
                let r2 = d.length_squared();
                if r2 >= s2 {
                    continue;
                }
                let w = kernel.w(r2.sqrt());
                let vol_a = volume[a];
                wet += vol_a * w;
                // no suction: the pore water pushes the skeleton, it does not pull it
                fit.add(d, p[a].max(0.0), vol_a * w);
                let coef = coef_of(mat[i] as usize, mat[a] as usize);
                force += pair_drag_force(coef, vel[a], vel[i], vol_i, vol_a, w);
            }
            let mut acc = pair_drag_accelerations(force, mass[i], s.params.porosity, 1.0).0;
            let mut limited = LimitedFits::NONE;
            if fit.count() >= min_samples
                && wet >= FIT_MIN_WET_FRACTION
                && let Some(map) = fit.gradient_map::<V>()
            {
                // the spring's stiffness from the same samples (second sweep: c_ia needs A⁻¹)
                let (mut stiffness, mut c_max) = (0.0, 0.0_f64);
                for &a in rows.row(i) {
                    let a = a as usize;
                    let d = grid.min_image(pos[a] - xi);
                    let r2 = d.length_squared();
                    if r2 >= s2 || p[a] <= 0.0 {
                        continue; // water in tension gets no reaction, so it adds no stiffness
                    }
                    let c = map.coefficient(d, volume[a] * kernel.w(r2.sqrt()));
                    stiffness += pore_coupling_stiffness(rho[a], sound[a], mass[a], c);
                    c_max = c_max.max(sound[a]);
                }
                let omega_dt = if c_max > 0.0 {
                    pore_coupling_frequency(stiffness, mass[i], s.grain_density) * step.dt(c_max)
                } else {
                    0.0
                };
                let alpha = pore_coupling_limiter(omega_dt, 1.0);
                limited.largest_omega_dt = omega_dt;
                let map = if alpha < 1.0 {
                    limited.particles = 1;
                    limited.smallest = alpha;
                    map.scaled(alpha)
                } else {
                    map
                };
                acc -= fit.gradient::<V>(&map) / s.grain_density;
                *fit_out = Some(map);
            }
            acc -= g_imp / s.grain_density;
            out.acc += acc;
            if is_ghost(i) { LimitedFits::NONE } else { limited }
        })
        .reduce(|| LimitedFits::NONE, LimitedFits::merge);
    // pass 2: water particles
    let fits = &*fits;
    rates.par_iter_mut().with_min_len(256).enumerate().for_each(|(i, out)| {
        if !seepage.water.get(mat[i] as usize).copied().unwrap_or(false) {
            return;
        }
        let xi = pos[i];
        let vol_i = volume[i];
        let mut acc = V::ZERO;
        let mut drho = 0.0;
        // the seepage soil neighbours (rows: in the list's order)
        for &j in rows.row(i) {
            let j = j as usize;
            let Some(s) = soil_of(j) else { continue };
            let d = grid.min_image(pos[j] - xi);
            let r2 = d.length_squared();
            if r2 >= s2 {
                continue;
            }
            let w = kernel.w(r2.sqrt());
            let coef = coef_of(mat[j] as usize, mat[i] as usize);
            // the same F_ij as the soil particle computes, bit for bit
            let f = pair_drag_force(coef, vel[i], vel[j], volume[j], vol_i, w);
            acc += pair_drag_accelerations(f, 1.0, s.params.porosity, mass[i]).1;
            if let Some(map) = &fits[j]
                && p[i] > 0.0
            {
                // the soil's sample of this water particle: offset x_i − x_j, weight V_i W_ij
                let c = map.coefficient(-d, vol_i * w);
                drho += pore_reaction_density_rate(rho[i], mass[i], mass[j], s.grain_density, c, vel[j]);
            }
        }
        out.acc += acc - g_imp / materials[mat[i] as usize].rho0;
        out.drho += drho;
    });
    limited
}
