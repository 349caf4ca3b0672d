//! Crater and erosion measurements for the water-jet excavation (Bui et al. 2007, Fig. 3;
//! VALIDATION case 9), the largest speed and the energy by phase: plain functions on plain
//! data, called by the probes (`probes.rs`).
//!
//! Definitions (x along axis 0, up along axis 1, spacing dx):
//! - **columns**: the vertical strips |x − x_k| ≤ dx/2 centred on x_k = x_c + k dx,
//!   |k| ≤ ⌊w/dx⌋, across the band |x − x_c| ≤ w;
//! - **bed particle**: a soil particle with at least [`BED_NEIGHBOURS`] (3) other soil
//!   particles within 1.5 dx (on the square lattice an interior particle has 8, one on a flat
//!   surface 5, a corner 3; splashed grains flying alone, in pairs or in threes fewer);
//! - **initial surface** s⁰_k: the highest initial position of a soil particle in column k,
//!   plus dx/2, taken once from the scene's soil when the run is built ([`InitialSoil`]:
//!   soil that later leaves through an outlet still defines it); **surface** s_k: the highest
//!   bed particle in column k now, + dx/2 (the soil's initial bottom, lowest y⁰ − dx/2, when
//!   none is left: dug to the floor);
//! - **crater depth** \[m\]: max_k (s⁰_k − s_k) over the band;
//! - **crater width** \[m\]: x_last − x_first + dx over the columns lowered by more than
//!   [`CRATER_THRESHOLD_DX`] dx (0 when none is);
//! - **eroded mass** \[kg/m in 2D\]: the soil mass displaced by more than
//!   [`ERODED_DISPLACEMENT_DX`] dx from its initial position (anywhere in the scene), plus the
//!   soil mass no longer in the scene (removed by an outlet);
//! - **lifted mass** \[kg/m\]: the soil mass whose centre lies above the initial surface of the
//!   column it is in now (the splash and the rim; columns of the whole soil, spacing dx).
//!
//! In 3D (x, z across, y up) the same rules on columns dx × dx: column (i, k) holds the
//! particles with |x − (x_c + i dx)| ≤ dx/2 and |z − (z_c + k dx)| ≤ dx/2, the band is the
//! disc of radius w about the line (x_c, z_c) (the columns with i² + k² ≤ (w/dx)²), the
//! bed rule counts neighbours within 1.5 dx in 3D (on the cubic lattice an interior particle
//! has 18, one on a flat surface 13), the width is the extent along x of the lowered columns
//! (x_last − x_first + dx over every k: the crater's diameter across x) and the masses are in kg.

use std::collections::HashMap;
use terrasph_core::Vector;

/// Least number of soil neighbours within 1.5 dx of a bed particle.
pub const BED_NEIGHBOURS: usize = 3;
/// A column counts towards the crater width when its surface is lowered by more than this
/// many spacings.
pub const CRATER_THRESHOLD_DX: f64 = 2.0;
/// A soil particle counts as eroded when it moved farther than this many spacings.
pub const ERODED_DISPLACEMENT_DX: f64 = 2.0;

/// One soil particle: where it is, where it started, its mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoilPoint<V: Vector> {
    /// Position now \[m\].
    pub x: V,
    /// Initial (or emission) position \[m\].
    pub x0: V,
    /// Mass \[kg, kg/m in 2D\].
    pub mass: f64,
}

/// What [`measure_crater`] finds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CraterMeasure {
    /// Largest lowering of the surface in the band \[m\].
    pub depth: f64,
    /// Extent along x of the columns lowered by more than [`CRATER_THRESHOLD_DX`] dx \[m\].
    pub width: f64,
    /// Soil mass displaced by more than [`ERODED_DISPLACEMENT_DX`] dx \[kg/m\].
    pub eroded: f64,
    /// Soil mass above the initial surface \[kg/m\].
    pub lifted: f64,
}

/// A column's index: (i, k) with x ≈ x_c + i dx and, in 3D, z ≈ z_c + k dx (k = 0 in 2D).
type Column = (i64, i64);

fn column<V: Vector>(p: V, x_c: f64, z_c: f64, dx: f64) -> Column {
    let k = if V::DIM == 3 { ((p.get(2) - z_c) / dx).round() as i64 } else { 0 };
    (((p.get(0) - x_c) / dx).round() as i64, k)
}

/// The soil's initial surface by column, its initial bottom and its mass, the reference the
/// crater is measured against. Taken once, from the initial soil, so that it does not change
/// when soil is removed by an outlet.
#[derive(Clone, Debug, PartialEq)]
pub struct InitialSoil {
    /// Abscissa of column 0 (the crater line) \[m\].
    x_c: f64,
    /// z of column 0 in 3D (unused in 2D) \[m\].
    z_c: f64,
    /// Column spacing \[m\].
    dx: f64,
    /// s⁰ by column \[m\].
    top: HashMap<Column, f64>,
    /// Lowest initial y − dx/2 of the soil \[m\] (the surface of a column dug to the floor).
    bottom: f64,
    /// Highest s⁰ \[m\] (the initial surface outside the soil's columns).
    highest: f64,
    /// Initial soil mass \[kg, kg/m in 2D\].
    mass: f64,
    /// Whether the soil is 3D (columns dx × dx).
    three_d: bool,
}

impl InitialSoil {
    /// The reference of the soil whose (initial position, mass) are `soil`, in columns of
    /// width `dx` centred on x_c + i dx (and z_c + k dx in 3D; `z_c` is unused in 2D). With no
    /// soil every column is unknown and the crater depth is NaN.
    pub fn new<V: Vector>(soil: impl IntoIterator<Item = (V, f64)>, x_c: f64, z_c: f64, dx: f64) -> Self {
        let (mut top, mut bottom, mut mass) = (HashMap::new(), f64::INFINITY, 0.0);
        for (p, m) in soil {
            mass += m;
            let s = top.entry(column(p, x_c, z_c, dx)).or_insert(f64::NEG_INFINITY);
            *s = f64::max(*s, p.get(1) + 0.5 * dx);
            bottom = bottom.min(p.get(1) - 0.5 * dx);
        }
        let highest = top.values().copied().fold(f64::NEG_INFINITY, f64::max);
        InitialSoil { x_c, z_c, dx, top, bottom, highest, mass, three_d: V::DIM == 3 }
    }
}

/// Crater depth and width under the line x = `x_c` (in 3D the line (x_c, z_c); `z_c` is
/// unused in 2D) over the band of half-width `half_width` (in 3D the disc of that radius),
/// eroded and lifted soil mass (definitions in the module doc), the initial surface taken
/// from the soil's own initial positions. `soil` holds every soil particle of the scene.
/// NaN depth and zero width when no column of the band held soil.
pub fn measure_crater<V: Vector>(
    soil: &[SoilPoint<V>],
    x_c: f64,
    z_c: f64,
    half_width: f64,
    dx: f64,
) -> CraterMeasure {
    let initial = InitialSoil::new(soil.iter().map(|p| (p.x0, p.mass)), x_c, z_c, dx);
    measure_crater_from(soil, &initial, half_width)
}

/// [`measure_crater`] against a stored initial surface (its line and spacing), so that soil
/// removed since the start still counts as dug out.
pub fn measure_crater_from<V: Vector>(
    soil: &[SoilPoint<V>],
    initial: &InitialSoil,
    half_width: f64,
) -> CraterMeasure {
    CraterPart::of(soil, |_| true, initial, half_width).finish(initial, half_width)
}

/// What the soil particles `counted` contribute to a [`measure_crater_from`]: in a
/// decomposed run each rank counts the particles it owns (its ghosts of the others' only
/// make up the neighbours of the bed rule), and the parts of all ranks are [merged](
/// CraterPart::merge) before they are [finished](CraterPart::finish). Surfaces combine by
/// their maximum, so depth and width are those of one process bit for bit; the masses are
/// sums, added rank by rank.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CraterPart {
    /// The highest counted bed particle + dx/2 by column of the band \[m\].
    pub surface: HashMap<(i64, i64), f64>,
    /// Counted soil mass \[kg, kg/m in 2D\].
    pub present: f64,
    /// Counted soil mass displaced by more than [`ERODED_DISPLACEMENT_DX`] dx \[kg/m\].
    pub displaced: f64,
    /// Counted soil mass above the initial surface of its column \[kg/m\].
    pub lifted: f64,
}

impl CraterPart {
    /// The part of the particles `counted(i)` of `soil`; every other point of `soil` serves
    /// only as a neighbour in the bed rule.
    pub fn of<V: Vector>(
        soil: &[SoilPoint<V>],
        counted: impl Fn(usize) -> bool,
        initial: &InitialSoil,
        half_width: f64,
    ) -> CraterPart {
        let three_d = V::DIM == 3;
        let (x, y, z) = (|p: V| p.get(0), |p: V| p.get(1), |p: V| if three_d { p.get(2) } else { 0.0 });
        let (x_c, z_c, dx) = (initial.x_c, initial.z_c, initial.dx);
        let (k_max, r2) = band(half_width, dx);
        let in_band = |(i, k): Column| i.abs() <= k_max && (!three_d || (i * i + k * k) as f64 <= r2);
        // Bed particles in the band: a hash of the soil near it, cells 1.5 dx wide.
        let reach = 1.5 * dx;
        let band = (k_max as f64 + 0.5) * dx;
        let cell = |p: V| {
            let c = |v: f64| (v / reach).floor() as i64;
            (c(x(p)), c(y(p)), c(z(p)))
        };
        let mut cells: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
        for (i, p) in soil.iter().enumerate() {
            if (x(p.x) - x_c).abs() <= band + reach && (!three_d || (z(p.x) - z_c).abs() <= band + reach) {
                cells.entry(cell(p.x)).or_default().push(i);
            }
        }
        let across = if three_d { 1 } else { 0 };
        let is_bed = |i: usize| {
            let (cx, cy, cz) = cell(soil[i].x);
            let mut n = 0;
            for gx in cx - 1..=cx + 1 {
                for gy in cy - 1..=cy + 1 {
                    for gz in cz - across..=cz + across {
                        for &j in cells.get(&(gx, gy, gz)).map_or(&[][..], |v| v.as_slice()) {
                            if j != i && (soil[j].x - soil[i].x).length_squared() <= reach * reach {
                                n += 1;
                            }
                        }
                    }
                }
            }
            n >= BED_NEIGHBOURS
        };
        let col = |p: V| column(p, x_c, z_c, dx);
        let mut part = CraterPart::default();
        for (i, p) in soil.iter().enumerate() {
            let k = col(p.x);
            if counted(i) && in_band(k) && is_bed(i) {
                let top = part.surface.entry(k).or_insert(f64::NEG_INFINITY);
                *top = top.max(y(p.x) + 0.5 * dx);
            }
        }
        let counted_soil = || soil.iter().enumerate().filter(|&(i, _)| counted(i)).map(|(_, p)| p);
        part.present = counted_soil().map(|p| p.mass).sum();
        for p in counted_soil() {
            if (p.x - p.x0).length() > ERODED_DISPLACEMENT_DX * dx {
                part.displaced += p.mass;
            }
            let initial = initial.top.get(&col(p.x)).copied().unwrap_or(initial.highest);
            if y(p.x) > initial {
                part.lifted += p.mass;
            }
        }
        part
    }

    /// Adds `other`'s particles to this part's (surfaces by their maximum, masses summed).
    pub fn merge(&mut self, other: &CraterPart) {
        for (&k, &top) in &other.surface {
            let s = self.surface.entry(k).or_insert(f64::NEG_INFINITY);
            *s = s.max(top);
        }
        self.present += other.present;
        self.displaced += other.displaced;
        self.lifted += other.lifted;
    }

    /// The measure, from the part of every soil particle of the scene (definitions in the
    /// module doc).
    pub fn finish(&self, initial: &InitialSoil, half_width: f64) -> CraterMeasure {
        let dx = initial.dx;
        let (k_max, r2) = band(half_width, dx);
        // The band's columns: |i| ≤ w/dx in 2D; i² + k² ≤ (w/dx)² in 3D (the disc of radius w).
        let three_d = initial.three_d;
        let band_columns: Vec<Column> = if three_d {
            (-k_max..=k_max)
                .flat_map(|k| (-k_max..=k_max).map(move |i| (i, k)))
                .filter(|&(i, k)| (i * i + k * k) as f64 <= r2)
                .collect()
        } else {
            (-k_max..=k_max).map(|i| (i, 0)).collect()
        };
        // depth: the largest lowering; width: the extent along x of the columns lowered by more
        // than the threshold
        let (mut depth, mut first, mut last) = (f64::NEG_INFINITY, i64::MAX, i64::MIN);
        for k in band_columns {
            let Some(&s0) = initial.top.get(&k) else { continue };
            let now = self.surface.get(&k).copied().unwrap_or(initial.bottom);
            let lowering = s0 - now;
            depth = depth.max(lowering);
            if lowering > CRATER_THRESHOLD_DX * dx {
                first = first.min(k.0);
                last = last.max(k.0);
            }
        }
        let width = if first <= last { (last - first + 1) as f64 * dx } else { 0.0 };
        // soil no longer in the scene (removed by an outlet) was eroded too; a difference
        // below 1e-9 of the soil's mass (far below one particle's) is the round-off of the
        // two sums (over several ranks they are added in another order), not soil removed
        let removed = initial.mass - self.present;
        let removed = if removed > 1e-9 * initial.mass { removed } else { 0.0 };
        let eroded = removed + self.displaced;
        CraterMeasure {
            depth: if depth.is_finite() { depth } else { f64::NAN },
            width,
            eroded,
            lifted: self.lifted,
        }
    }

    /// The part as numbers, for the exchange between ranks: present, displaced, lifted, then
    /// (i, k, surface) by column.
    pub fn to_words(&self) -> Vec<f64> {
        let mut w = vec![self.present, self.displaced, self.lifted];
        for (&(i, k), &top) in &self.surface {
            w.extend([i as f64, k as f64, top]);
        }
        w
    }

    /// The part [`CraterPart::to_words`] wrote.
    pub fn from_words(w: &[f64]) -> CraterPart {
        let surface = w
            .get(3..)
            .unwrap_or_default()
            .chunks_exact(3)
            .map(|c| ((c[0] as i64, c[1] as i64), c[2]))
            .collect();
        CraterPart { surface, present: w[0], displaced: w[1], lifted: w[2] }
    }
}

/// The band's reach in columns, ⌊w/dx⌋, and (w/dx)² for the disc of 3D.
fn band(half_width: f64, dx: f64) -> (i64, f64) {
    ((half_width / dx + 1e-9).floor() as i64, (half_width / dx + 1e-9).powi(2))
}

/// Kinetic energy Σ ½ m |v|² and potential energy −Σ m g·(x − x₀) of a set of particles
/// \[J, J/m in 2D\], given (mass, x, x₀, v) of each; the work done by gravity is the negative
/// of the potential.
pub fn kinetic_and_potential<V: Vector>(particles: impl Iterator<Item = (f64, V, V, V)>, g: V) -> (f64, f64) {
    particles
        .fold((0.0, 0.0), |(k, p), (m, x, x0, v)| (k + 0.5 * m * v.length_squared(), p - m * g.dot(x - x0)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    const DX: f64 = 0.01;

    /// A soil layer 0.2 m wide (x from 0 to 0.2), 0.1 m deep, on the lattice (i + ½) dx, with
    /// unit-mass particles, every particle at rest where it started.
    fn layer() -> Vec<SoilPoint<DVec2>> {
        let mut v = Vec::new();
        for i in 0..20 {
            for j in 0..10 {
                let p = DVec2::new((i as f64 + 0.5) * DX, (j as f64 + 0.5) * DX);
                v.push(SoilPoint { x: p, x0: p, mass: 1.0 });
            }
        }
        v
    }

    #[test]
    fn an_untouched_layer_has_no_crater() {
        let m = measure_crater(&layer(), 0.105, 0.0, 0.05, DX);
        assert_eq!(m, CraterMeasure { depth: 0.0, width: 0.0, eroded: 0.0, lifted: 0.0 });
    }

    #[test]
    fn a_dug_hole_gives_its_depth_width_and_the_moved_mass() {
        // Remove the top 4 rows of the 3 columns around x = 0.105 (a hole 0.04 m deep, 0.03 m
        // wide) and put those 12 particles on the surface to the right (a rim, lifted).
        let mut soil = layer();
        let mut rim = 0;
        for p in soil.iter_mut() {
            let (i, j) = ((p.x.x / DX) as i64, (p.x.y / DX) as i64);
            if (9..=11).contains(&i) && j >= 6 {
                p.x = DVec2::new((16.5 + (rim % 3) as f64) * DX, (10.5 + (rim / 3) as f64) * DX);
                rim += 1;
            }
        }
        assert_eq!(rim, 12);
        let m = measure_crater(&soil, 0.105, 0.0, 0.05, DX);
        assert!((m.depth - 0.04).abs() < 1e-12, "{m:?}");
        // columns 9, 10, 11 lowered by 4 dx > 2 dx: 3 columns wide
        assert!((m.width - 0.03).abs() < 1e-12, "{m:?}");
        // every moved particle went farther than 2 dx; all of them lie above the surface
        assert_eq!(m.eroded, 12.0);
        assert_eq!(m.lifted, 12.0);
    }

    #[test]
    fn splashed_grains_above_the_crater_do_not_fill_it() {
        // A hole 0.05 m deep under the line; two grains fly high above it.
        let mut soil = layer();
        let mut flying = 0;
        for p in soil.iter_mut() {
            let (i, j) = ((p.x.x / DX) as i64, (p.x.y / DX) as i64);
            if i == 10 && j >= 5 {
                if flying < 2 {
                    p.x = DVec2::new(0.105 + 0.3 * DX * flying as f64, 0.3);
                    flying += 1;
                } else {
                    p.x = DVec2::new(0.5, 0.05 + 0.01 * j as f64); // far away (still soil)
                }
            }
        }
        let m = measure_crater(&soil, 0.105, 0.0, 0.0, DX);
        // the highest particle in the column is a grain at 0.3 m; the bed surface is 0.05 m
        assert!((m.depth - 0.05).abs() < 1e-12, "{m:?}");
        assert!((m.width - DX).abs() < 1e-12, "{m:?}");
    }

    #[test]
    fn a_column_dug_to_the_floor_measures_the_whole_layer() {
        let soil: Vec<_> = layer().into_iter().filter(|p| ((p.x.x / DX) as i64) != 10).collect();
        let m = measure_crater(&soil, 0.105, 0.0, 0.0, DX);
        // no soil left in the column and none that started there: its initial surface is
        // unknown too, so it does not count
        assert!(m.depth.is_nan(), "{m:?}");
        // the same column against the initial surface stored before its soil was removed
        // (through an outlet): dug to the floor, the whole layer
        let initial = InitialSoil::new(layer().into_iter().map(|p| (p.x0, p.mass)), 0.105, 0.0, DX);
        let m = measure_crater_from(&soil, &initial, 0.0);
        assert!((m.depth - 0.1).abs() < 1e-12, "{m:?}");
        assert!((m.width - DX).abs() < 1e-12, "{m:?}");
        // all the soil removed: every column of the band is dug to the floor
        let m = measure_crater_from::<DVec2>(&[], &initial, 0.05);
        assert!((m.depth - 0.1).abs() < 1e-12, "{m:?}");
        assert!((m.width - 0.11).abs() < 1e-12, "{m:?}");
        // and all of its 200 unit masses count as eroded
        assert_eq!((m.eroded, m.lifted), (200.0, 0.0));
        let mut soil = layer();
        for p in soil.iter_mut().filter(|p| ((p.x.x / DX) as i64) == 10) {
            p.x.x += 0.5; // moved away: the initial surface is known, the column is empty
        }
        let m = measure_crater(&soil, 0.105, 0.0, 0.0, DX);
        assert!((m.depth - 0.1).abs() < 1e-12, "{m:?}");
        assert_eq!(m.eroded, 10.0);
    }

    #[test]
    fn a_disc_shaped_hole_in_a_3d_layer_gives_its_depth_and_diameter() {
        use glam::DVec3;
        // a layer 0.2 × 0.1 × 0.2 m on the lattice (i + ½) dx; remove the top 3 layers of the
        // columns within 2 dx of (0.105, 0.105) (13 columns, 5 across x) and throw 2 grains
        // high above the hole (they do not fill it)
        let (c, r) = (0.105, 2.0 * DX);
        let mut soil = Vec::new();
        let mut flying = 0;
        for i in 0..20 {
            for j in 0..10 {
                for k in 0..20 {
                    let x0 = DVec3::new((i as f64 + 0.5) * DX, (j as f64 + 0.5) * DX, (k as f64 + 0.5) * DX);
                    let (a, b) = (x0.x - c, x0.z - c);
                    let mut x = x0;
                    if j >= 7 && a * a + b * b <= r * r * (1.0 + 1e-9) {
                        x = if flying < 2 {
                            DVec3::new(c, 0.4, c + 0.3 * DX * flying as f64)
                        } else {
                            x0 + DVec3::X
                        };
                        flying += 1;
                    }
                    soil.push(SoilPoint { x, x0, mass: 1.0 });
                }
            }
        }
        assert_eq!(flying, 39, "13 columns 3 deep");
        let m = measure_crater(&soil, c, c, 0.05, DX);
        assert!((m.depth - 0.03).abs() < 1e-12, "{m:?}");
        assert!((m.width - 0.05).abs() < 1e-12, "{m:?}");
        assert_eq!((m.eroded, m.lifted), (39.0, 2.0));
        // a line 4 dx from the hole's centre along z with a band of radius 2 dx reaches the
        // hole only in its column (0, −2): (0.105, 0.125), 0 dx along x
        let m = measure_crater(&soil, c, c + 4.0 * DX, 2.0 * DX, DX);
        assert!((m.depth - 0.03).abs() < 1e-12 && (m.width - DX).abs() < 1e-12, "{m:?}");
        // about (c + 2 dx, c + 2 dx) with radius dx: the square |i|, |k| ≤ 1 would hold the
        // hole's column (c + dx, c + dx) at (−1, −1), the disc does not (2 dx² > dx²)
        let m = measure_crater(&soil, c + 2.0 * DX, c + 2.0 * DX, DX, DX);
        assert_eq!((m.depth, m.width), (0.0, 0.0), "{m:?}");
    }

    #[test]
    fn kinetic_and_potential_energy_of_a_falling_pair() {
        // m = 2 kg at 3 m/s, 0.5 m below its start; m = 1 kg at rest 1 m above its start
        let g = DVec2::new(0.0, -9.81);
        let set = [
            (2.0, DVec2::new(0.0, -0.5), DVec2::ZERO, DVec2::new(0.0, -3.0)),
            (1.0, DVec2::new(0.0, 1.0), DVec2::ZERO, DVec2::ZERO),
        ];
        let (k, p) = kinetic_and_potential(set.into_iter(), g);
        assert!((k - 9.0).abs() < 1e-12);
        assert!((p - (-2.0 * 9.81 * 0.5 + 9.81)).abs() < 1e-12);
    }
}
