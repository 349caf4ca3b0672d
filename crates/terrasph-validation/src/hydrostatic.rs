//! Case 1: still water at rest in a tank (`assets/scenarios/hydrostatic.ron`).
//!
//! After 2 s the band-averaged pressure must satisfy |p̄ − ρ₀ g z| ≤ 2 % of ρ₀ g H for every
//! band one spacing thick with z ≥ 2h (z measured down from the fill height H), the largest
//! speed must stay below 1 % of √(gH), the spread of the top particles of the columns below
//! 0.5 dx, and no particle may cross a wall. The measuring functions here are shared with the
//! coarse variant, `tests/it/hydrostatic.rs`, and, generic over the dimension, with the 3D
//! still water (`still_water_3d.ron`, `tests/it/three_d.rs`), measured the same way with the
//! columns dx × dx wide.

use std::path::Path;

use serde::Serialize;
use terrasph_engine::Vector;
use terrasph_engine::simulation::ParticleState;
use terrasph_engine::{SimConfig, Simulation};

use crate::report::{CaseReport, Check, Verdict};
use crate::svg::{LegendAt, Marker, PALETTE, Plot};
use crate::{Case, Event, RunSpec, ValidationError, sig};

/// The tank of case 1: water `fill_height` deep between walls at x = 0 and x = `width` (and,
/// in 3D, z = 0 and z = `breadth`), on a floor at y = 0.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Tank {
    /// Inner width \[m\].
    pub width: f64,
    /// Fill height H \[m\].
    pub fill_height: f64,
    /// Water reference density ρ₀ \[kg/m³\].
    pub rho0: f64,
    /// Gravity g \[m/s²\].
    pub g: f64,
    /// Inner breadth along z \[m\] of a 3D tank; None in 2D.
    pub breadth: Option<f64>,
}

impl Tank {
    /// The tank of `docs/validation-plan.md` case 1 and `hydrostatic.ron`: 1 m wide, 1 m deep.
    pub const CASE_1: Tank = Tank { width: 1.0, fill_height: 1.0, rho0: 1000.0, g: 9.81, breadth: None };

    /// The 3D tank of `still_water_3d.ron`: a 0.4 m cube of water.
    pub const CASE_1_3D: Tank =
        Tank { width: 0.4, fill_height: 0.4, rho0: 1000.0, g: 9.81, breadth: Some(0.4) };

    /// ρ₀ g H \[Pa\].
    pub fn base_pressure(&self) -> f64 {
        self.rho0 * self.g * self.fill_height
    }

    /// √(g H) \[m/s\].
    pub fn speed_scale(&self) -> f64 {
        (self.g * self.fill_height).sqrt()
    }
}

/// One horizontal band of water particles, `dx` thick.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Band {
    /// Mean height of the band's particles above the floor \[m\].
    pub y: f64,
    /// Depth below the fill height, z = H − y \[m\].
    pub z: f64,
    /// Mean pressure of the band's particles \[Pa\].
    pub pressure: f64,
    /// ρ₀ g z \[Pa\].
    pub reference: f64,
    /// Particles in the band.
    pub count: usize,
    /// Whether the band is judged (z ≥ 2h).
    pub judged: bool,
}

/// What case 1 measures on the final state.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Measures {
    /// Largest water speed \[m/s\].
    pub max_speed: f64,
    /// Position of the fastest water particle \[m\] (2 or 3 components).
    pub fastest_at: Vec<f64>,
    /// Root mean square water speed \[m/s\].
    pub rms_speed: f64,
    /// Largest |p̄ − ρ₀ g z| over the judged bands, as a fraction of ρ₀ g H \[-\].
    pub band_error: f64,
    /// Depth of the band with the largest error \[m\].
    pub band_error_z: f64,
    /// Largest minus smallest height of the top particle of each column one dx wide (dx × dx
    /// in 3D) \[m\].
    pub surface_spread: f64,
    /// Water particles outside the tank (id, position \[m\]).
    pub through_walls: Vec<(u64, Vec<f64>)>,
    /// Every band from the floor up to the fill height.
    pub bands: Vec<Band>,
    /// Spacing dx \[m\].
    pub dx: f64,
    /// Smoothing length h \[m\].
    pub h: f64,
}

fn coords<V: Vector>(x: V) -> Vec<f64> {
    (0..V::DIM).map(|a| x.get(a)).collect()
}

/// The non-boundary (water) particles of a simulation.
pub fn fluid_particles<V: Vector>(sim: &mut Simulation<V>) -> Vec<ParticleState<V>> {
    let ps = sim.particles();
    ps.into_iter().filter(|p| !sim.is_boundary(p.material)).collect()
}

/// Largest speed \[m/s\].
pub fn max_speed<V: Vector>(water: &[ParticleState<V>]) -> f64 {
    water.iter().map(|p| p.v.length()).fold(0.0, f64::max)
}

/// Position of the fastest particle \[m\] (NaN if there is none).
pub fn fastest_at<V: Vector>(water: &[ParticleState<V>]) -> Vec<f64> {
    water
        .iter()
        .max_by(|a, b| a.v.length().total_cmp(&b.v.length()))
        .map_or(vec![f64::NAN; V::DIM], |p| coords(p.x))
}

/// Root mean square speed \[m/s\].
pub fn rms_speed<V: Vector>(water: &[ParticleState<V>]) -> f64 {
    (water.iter().map(|p| p.v.length_squared()).sum::<f64>() / water.len().max(1) as f64).sqrt()
}

/// Particles outside 0 < x < width, y > 0 (and 0 < z < breadth in 3D) (id, position \[m\]).
pub fn through_walls<V: Vector>(water: &[ParticleState<V>], tank: &Tank) -> Vec<(u64, Vec<f64>)> {
    let inside_z = |x: V| V::DIM < 3 || tank.breadth.is_none_or(|b| x.get(2) > 0.0 && x.get(2) < b);
    water
        .iter()
        .filter(|p| !(p.x.get(0) > 0.0 && p.x.get(0) < tank.width && p.x.get(1) > 0.0 && inside_z(p.x)))
        .map(|p| (p.id, coords(p.x)))
        .collect()
}

/// Bands [b dx, (b + 1) dx) from the floor to the fill height; a band is judged where its
/// mean depth is at least 2h.
pub fn pressure_bands<V: Vector>(water: &[ParticleState<V>], tank: &Tank, dx: f64, h: f64) -> Vec<Band> {
    let nb = (tank.fill_height / dx).round() as usize;
    (0..nb)
        .filter_map(|b| {
            let y0 = b as f64 * dx;
            let band: Vec<_> = water.iter().filter(|p| p.x.get(1) >= y0 && p.x.get(1) < y0 + dx).collect();
            if band.is_empty() {
                return None;
            }
            let n = band.len() as f64;
            let y = band.iter().map(|p| p.x.get(1)).sum::<f64>() / n;
            let z = tank.fill_height - y;
            let pressure = band.iter().map(|p| p.p).sum::<f64>() / n;
            Some(Band {
                y,
                z,
                pressure,
                reference: tank.rho0 * tank.g * z,
                count: band.len(),
                judged: z >= 2.0 * h,
            })
        })
        .collect()
}

/// Largest |p̄ − ρ₀ g z| / (ρ₀ g H) over the judged bands \[-\], and the depth where it is \[m\].
pub fn worst_band_error(bands: &[Band], tank: &Tank) -> (f64, f64) {
    bands
        .iter()
        .filter(|b| b.judged)
        .map(|b| ((b.pressure - b.reference).abs() / tank.base_pressure(), b.z))
        .fold((0.0, f64::NAN), |a, b| if b.0 > a.0 { b } else { a })
}

/// Spread of the top particle over columns one dx wide (dx × dx in 3D) \[m\].
pub fn surface_spread<V: Vector>(water: &[ParticleState<V>], tank: &Tank, dx: f64) -> f64 {
    let ncol = (tank.width / dx).round() as usize;
    let nrow = match tank.breadth {
        Some(b) if V::DIM == 3 => (b / dx).round() as usize,
        _ => 1,
    };
    let in_row = |x: V, r: usize| nrow == 1 || (x.get(2) >= r as f64 * dx && x.get(2) < (r + 1) as f64 * dx);
    let tops: Vec<f64> = (0..ncol * nrow)
        .filter_map(|k| {
            let (c, r) = (k % ncol, k / ncol);
            let x0 = c as f64 * dx;
            water
                .iter()
                .filter(|p| p.x.get(0) >= x0 && p.x.get(0) < x0 + dx && in_row(p.x, r))
                .map(|p| p.x.get(1))
                .reduce(f64::max)
        })
        .collect();
    tops.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - tops.iter().cloned().fold(f64::INFINITY, f64::min)
}

/// Every measure of case 1 on the current state of `sim` (dx and h from its configuration).
pub fn measure<V: Vector>(sim: &mut Simulation<V>, tank: &Tank) -> Measures {
    let (dx, h) = {
        let c = sim.world.resource::<SimConfig<V>>();
        (c.dx, c.h)
    };
    let water = fluid_particles(sim);
    let bands = pressure_bands(&water, tank, dx, h);
    let (band_error, band_error_z) = worst_band_error(&bands, tank);
    Measures {
        max_speed: max_speed(&water),
        fastest_at: fastest_at(&water),
        rms_speed: rms_speed(&water),
        band_error,
        band_error_z,
        surface_spread: surface_spread(&water, tank, dx),
        through_walls: through_walls(&water, tank),
        bands,
        dx,
        h,
    }
}

/// Interval of the speed history \[s\].
pub const SAMPLE_EVERY: f64 = 0.05;

/// Water speeds at one time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SpeedSample {
    /// Time \[s\].
    pub t: f64,
    /// Largest water speed \[m/s\].
    pub max_speed: f64,
    /// Root mean square water speed \[m/s\].
    pub rms_speed: f64,
}

/// Run case 1 and write `hydrostatic_pressure.svg` and `.png` into `out`.
pub fn run(out: &Path, progress: &mut dyn FnMut(Event<'_>)) -> Result<CaseReport, ValidationError> {
    let tank = Tank::CASE_1;
    let spec = RunSpec {
        label: "dx = 0.02 m".into(),
        scenario: "hydrostatic.ron",
        sets: vec!["time.end=2.0".into()],
    };
    let mut sim = spec.build()?;
    let mut history: Vec<SpeedSample> = Vec::new();
    let info = spec.run_sampled(Case::Hydrostatic, &mut sim, progress, SAMPLE_EVERY, &mut |sim| {
        let water = fluid_particles(sim);
        history.push(SpeedSample {
            t: sim.clock().time,
            max_speed: max_speed(&water),
            rms_speed: rms_speed(&water),
        });
    })?;
    let m = measure(&mut sim, &tank);
    let (pref, vref) = (tank.base_pressure(), tank.speed_scale());
    let judged = m.bands.iter().filter(|b| b.judged).count();
    let worst_band = m.bands.iter().filter(|b| b.judged).find(|b| b.z == m.band_error_z);
    let checks = vec![
        Check::new(
            format!("band-averaged pressure p̄, worst of {judged} bands with z ≥ 2h"),
            "ρ₀ g z".to_string(),
            match worst_band {
                Some(b) => format!(
                    "{} Pa at z = {} m (ρ₀gz = {} Pa)",
                    sig(b.pressure, 5),
                    sig(b.z, 3),
                    sig(b.reference, 5)
                ),
                None => "no band".into(),
            },
            format!("{} % of ρ₀gH", sig(100.0 * m.band_error, 3)),
            "≤ 2 % of ρ₀gH",
            Verdict::of(judged > 0 && m.band_error < 0.02),
        ),
        Check::new(
            "largest water speed",
            "0 (at rest)",
            format!(
                "{} m/s at (x, y) = ({}, {}) m",
                sig(m.max_speed, 3),
                sig(m.fastest_at[0], 3),
                sig(m.fastest_at[1], 3)
            ),
            format!("{} % of √(gH)", sig(100.0 * m.max_speed / vref, 3)),
            "< 1 % of √(gH)",
            Verdict::of(m.max_speed < 0.01 * vref),
        ),
        Check::new(
            "rms water speed",
            "0 (at rest)",
            format!("{} m/s", sig(m.rms_speed, 3)),
            format!("{} % of √(gH)", sig(100.0 * m.rms_speed / vref, 3)),
            "",
            Verdict::Info,
        ),
        {
            let peak = history.iter().copied().max_by(|a, b| a.max_speed.total_cmp(&b.max_speed));
            let first = history.iter().find(|h| h.max_speed >= 0.01 * vref);
            Check::new(
                format!("largest water speed during the run (every {SAMPLE_EVERY} s)"),
                "0 (at rest)",
                match peak {
                    Some(p) => format!("{} m/s at t = {} s", sig(p.max_speed, 3), sig(p.t, 3)),
                    None => "no sample".into(),
                },
                match (peak, first) {
                    (Some(p), Some(f)) => format!(
                        "{} % of √(gH); ≥ 1 % from t = {} s",
                        sig(100.0 * p.max_speed / vref, 3),
                        sig(f.t, 3)
                    ),
                    (Some(p), None) => format!("{} % of √(gH)", sig(100.0 * p.max_speed / vref, 3)),
                    _ => String::new(),
                },
                "",
                Verdict::Info,
            )
        },
        Check::new(
            "surface spread (top particle per column)",
            "level (0)",
            format!("{} mm", sig(1e3 * m.surface_spread, 3)),
            format!("{} dx", sig(m.surface_spread / m.dx, 3)),
            "< 0.5 dx",
            Verdict::of(m.surface_spread < 0.5 * m.dx),
        ),
        Check::new(
            "water particles through a wall",
            "0",
            m.through_walls.len().to_string(),
            "",
            "0",
            Verdict::of(m.through_walls.is_empty()),
        ),
    ];
    // Figure: band pressure against depth, and rho0 g z.
    let mut plot = Plot::new(
        "Hydrostatic tank: band-averaged pressure at t = 2 s (dx = 0.02 m)",
        "depth below the fill height z [m]",
        "pressure [kPa]",
    );
    plot.legend = LegendAt::TopLeft;
    plot.x_range = Some((0.0, tank.fill_height));
    plot.line("ρ₀ g z", vec![(0.0, 0.0), (tank.fill_height, 1e-3 * pref)], PALETTE[6], false);
    plot.markers(
        "SPH, bands with z ≥ 2h (judged)",
        m.bands.iter().filter(|b| b.judged).map(|b| (b.z, 1e-3 * b.pressure)).collect(),
        PALETTE[0],
        Marker::Circle,
        3.0,
    );
    plot.markers(
        "SPH, bands with z < 2h",
        m.bands.iter().filter(|b| !b.judged).map(|b| (b.z, 1e-3 * b.pressure)).collect(),
        PALETTE[1],
        Marker::Square,
        3.5,
    );
    let fig = "hydrostatic_pressure.png";
    plot.write_figures(out, "hydrostatic_pressure")?;
    let mut speed = Plot::new(
        "Hydrostatic tank: water speeds during the run (dx = 0.02 m)",
        "t [s]",
        "speed [% of √(gH)]",
    );
    speed.legend = LegendAt::TopLeft;
    speed.x_range = Some((0.0, info.simulated_time.max(SAMPLE_EVERY)));
    speed.line(
        "tolerance on the largest speed (1 %)",
        vec![(0.0, 1.0), (info.simulated_time, 1.0)],
        "#888888",
        true,
    );
    speed.line(
        "largest speed",
        history.iter().map(|h| (h.t, 100.0 * h.max_speed / vref)).collect(),
        PALETTE[1],
        false,
    );
    speed.line(
        "rms speed",
        history.iter().map(|h| (h.t, 100.0 * h.rms_speed / vref)).collect(),
        PALETTE[0],
        false,
    );
    let fig_speed = "hydrostatic_speed.png";
    speed.write_figures(out, "hydrostatic_speed")?;
    let setup = format!(
        "`hydrostatic.ron` as shipped (water 1 m deep and 1 m wide, particle walls, dx = {} m, \
         h = {} m, started from the hydrostatic density), run to t = {} s. The measures are taken \
         on the final state: bands one dx thick from the floor, z = H − (mean band height).",
        sig(m.dx, 3),
        sig(m.h, 3),
        sig(info.simulated_time, 3)
    );
    let details = serde_json::json!({ "tank": tank, "measures": m, "speed_history": history });
    let mut r = CaseReport::new(Case::Hydrostatic, setup, checks, details);
    r.figures.push((fig.into(), "Band-averaged pressure against depth, with ρ₀ g z.".into()));
    r.figures.push((
        fig_speed.into(),
        "Largest and rms water speed against time, in % of √(gH), with the 1 % tolerance.".into(),
    ));
    if m.max_speed >= 0.01 * vref
        && let Some(first) = history.iter().position(|h| h.max_speed >= 0.01 * vref)
    {
        let t_min = history[..first]
            .iter()
            .filter(|h| h.t >= 0.25)
            .min_by(|a, b| a.max_speed.total_cmp(&b.max_speed))
            .map(|h| (h.t, h.max_speed));
        r.notes.push(format!(
            "**The largest speed misses its tolerance.** It is sampled every {SAMPLE_EVERY} s: \
             after the start-up transient it falls to {} of √(gH) at t = {} s, then grows again and is \
             at or above 1 % of √(gH) from t = {} s on (peak {} % at t = {} s; rms speed at the \
             end {} %). See the speed figure.",
            t_min.map_or("—".into(), |(_, v)| format!("{} %", sig(100.0 * v / vref, 2))),
            t_min.map_or("—".into(), |(t, _)| sig(t, 3)),
            sig(history[first].t, 3),
            sig(100.0 * history.iter().map(|h| h.max_speed).fold(0.0, f64::max) / vref, 3),
            sig(
                history.iter().max_by(|a, b| a.max_speed.total_cmp(&b.max_speed)).map_or(f64::NAN, |h| h.t),
                3
            ),
            sig(100.0 * m.rms_speed / vref, 2),
        ));
    }
    r.runs.push(info);
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DVec2, DVec3};
    use terrasph_engine::MaterialId;

    fn p(id: u64, x: f64, y: f64, pressure: f64) -> ParticleState<DVec2> {
        ParticleState {
            id,
            material: MaterialId(0),
            x: DVec2::new(x, y),
            v: DVec2::new(0.0, 0.01 * id as f64),
            rho: 1000.0,
            p: pressure,
            x0: DVec2::new(x, y),
        }
    }

    #[test]
    fn measures_of_a_synthetic_state() {
        let tank = Tank { width: 1.0, fill_height: 1.0, rho0: 1000.0, g: 10.0, breadth: None };
        let dx = 0.5;
        // two bands: y in [0, 0.5) at 0.25 (z = 0.75) and [0.5, 1) at 0.75 (z = 0.25)
        let water = vec![
            p(0, 0.25, 0.25, 7500.0),
            p(1, 0.75, 0.25, 7700.0),
            p(2, 0.25, 0.75, 0.0),
            p(3, 0.75, 0.8, 0.0),
        ];
        let bands = pressure_bands(&water, &tank, dx, 0.1);
        assert_eq!(bands.len(), 2);
        assert!(bands[0].judged && bands[1].judged);
        let (e, z) = worst_band_error(&bands, &tank);
        // band 1: mean y 0.775, z 0.225, reference 2250 Pa, p 0 -> 0.225
        assert!((e - 0.225).abs() < 1e-12 && (z - 0.225).abs() < 1e-12, "{e} {z}");
        assert!((surface_spread(&water, &tank, dx) - 0.05).abs() < 1e-12);
        assert!((max_speed(&water) - 0.03).abs() < 1e-12);
        assert!(through_walls(&water, &tank).is_empty());
        assert_eq!(through_walls(&[p(9, 1.0, 0.5, 0.0)], &tank), vec![(9, vec![1.0, 0.5])]);
        assert_eq!(fastest_at(&water), vec![0.75, 0.8]);
    }

    #[test]
    fn in_3d_the_columns_are_dx_by_dx_and_z_is_a_wall_too() {
        let q = |id: u64, x: f64, y: f64, z: f64| ParticleState {
            id,
            material: MaterialId(0),
            x: DVec3::new(x, y, z),
            v: DVec3::ZERO,
            rho: 1000.0,
            p: 0.0,
            x0: DVec3::new(x, y, z),
        };
        let tank = Tank { width: 1.0, fill_height: 1.0, rho0: 1000.0, g: 10.0, breadth: Some(1.0) };
        // four columns 0.5 x 0.5; the tops 0.9, 0.8, 0.7 and 0.95
        let water =
            vec![q(0, 0.25, 0.9, 0.25), q(1, 0.75, 0.8, 0.25), q(2, 0.25, 0.7, 0.75), q(3, 0.75, 0.95, 0.75)];
        assert!((surface_spread(&water, &tank, 0.5) - 0.25).abs() < 1e-12);
        assert!(through_walls(&water, &tank).is_empty());
        assert_eq!(through_walls(&[q(7, 0.5, 0.5, 1.2)], &tank), vec![(7, vec![0.5, 0.5, 1.2])]);
        // the 2D tank ignores z
        let flat = Tank { breadth: None, ..tank };
        assert!(through_walls(&[q(7, 0.5, 0.5, 1.2)], &flat).is_empty());
    }
}
