//! Validation: every rule a scenario must satisfy before the engine uses it.
//!
//! [`validate`] checks everything and reports every problem at once, each
//! with the dotted path of the offending value.

use std::collections::BTreeMap;

use crate::error::Problem;
use crate::geometry::{
    Point, lattice_count, points_bounds, polygon_self_intersection, polygon_signed_area, polyline_length,
    shape_area, shape_bounds, visit_lattice,
};
use crate::material::{Material, Soil, SoundSpeed, Water, implied_poisson_ratio};
use crate::schema::{SCHEMA_VERSION, Scenario, Shape, WallModel, WallMotion};

/// The largest number of particles (bodies plus walls) a scenario may
/// create.
pub const MAX_PARTICLES: f64 = 50_000_000.0;

/// The largest number of vertices of a body polygon.
pub const MAX_POLYGON_POINTS: usize = 10_000;

/// Largest number of lattice cells scanned to decide whether a polygon body
/// holds at least one particle; beyond it, `area / dx² >= 1` decides.
const MAX_SCAN_CELLS: f64 = 4.0e6;

/// Checks every validation rule and returns every problem found, in schema
/// order; `Ok(())` when there is none.
///
/// # Errors
/// The list of [`Problem`]s, never empty.
pub fn validate(s: &Scenario) -> Result<(), Vec<Problem>> {
    let mut c = Checker::default();
    c.check(s);
    if c.problems.is_empty() { Ok(()) } else { Err(c.problems) }
}

#[derive(Default)]
pub(crate) struct Checker {
    problems: Vec<Problem>,
}

/// A number for messages: plain for ordinary magnitudes, scientific for
/// very large or small ones.
pub(crate) fn num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e9).contains(&a) {
        // Shortest representation that round-trips, without exponent.
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// A computed number for messages, rounded to 6 significant digits so that
/// round-off does not show (`0.052`, not `0.052000000000000005`).
pub(crate) fn approx(v: f64) -> String {
    match format!("{v:.5e}").parse::<f64>() {
        Ok(r) => num(r),
        Err(_) => num(v),
    }
}

pub(crate) fn pt(p: Point) -> String {
    format!("({}, {})", num(p.0), num(p.1))
}

pub(crate) fn bbox_text((lo, hi): (Point, Point)) -> String {
    format!("{}–{}", pt(lo), pt(hi))
}

/// `n` with thin groups of three digits: `50 000 000`.
pub(crate) fn count_text(n: f64) -> String {
    if !(n.is_finite() && n < 1e15) {
        return format!("{n:.1e}");
    }
    let digits = format!("{}", n.round() as u64);
    let mut out = String::new();
    for (k, ch) in digits.chars().enumerate() {
        if k > 0 && (digits.len() - k) % 3 == 0 {
            out.push(' ');
        }
        out.push(ch);
    }
    out
}

pub(crate) fn finite_point(p: Point) -> bool {
    p.0.is_finite() && p.1.is_finite()
}

pub(crate) fn shape_is_finite(shape: &Shape) -> bool {
    match shape {
        Shape::Rectangle { min, max } => finite_point(*min) && finite_point(*max),
        Shape::Polygon { points } => points.iter().all(|p| finite_point(*p)),
    }
}

pub(crate) fn grow((lo, hi): (Point, Point), by: f64) -> (Point, Point) {
    ((lo.0 - by, lo.1 - by), (hi.0 + by, hi.1 + by))
}

pub(crate) fn union(a: (Point, Point), b: (Point, Point)) -> (Point, Point) {
    ((a.0.0.min(b.0.0), a.0.1.min(b.0.1)), (a.1.0.max(b.1.0), a.1.1.max(b.1.1)))
}

fn contains((lo, hi): (Point, Point), (ilo, ihi): (Point, Point)) -> bool {
    ilo.0 >= lo.0 && ilo.1 >= lo.1 && ihi.0 <= hi.0 && ihi.1 <= hi.1
}

pub(crate) fn contains_point((lo, hi): (Point, Point), p: Point) -> bool {
    p.0 >= lo.0 && p.0 <= hi.0 && p.1 >= lo.1 && p.1 <= hi.1
}

impl Checker {
    pub(crate) fn push(&mut self, path: impl Into<String>, rule: &str, message: impl Into<String>) {
        self.problems.push(Problem::new(path, rule, message));
    }

    /// Reports a non-finite `v`; returns whether `v` is finite.
    pub(crate) fn finite(&mut self, path: &str, what: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.push(path, "finite", format!("{what} must be a finite number, got {v}"));
            false
        }
    }

    /// Reports a point with a non-finite coordinate; returns whether both
    /// coordinates are finite.
    pub(crate) fn point(&mut self, path: &str, what: &str, p: Point) -> bool {
        if finite_point(p) {
            true
        } else {
            self.push(path, "finite", format!("{what} must have finite coordinates, got ({}, {})", p.0, p.1));
            false
        }
    }

    pub(crate) fn positive(&mut self, path: &str, what: &str, v: f64, unit: &str) -> bool {
        if !self.finite(path, what, v) {
            return false;
        }
        if v > 0.0 {
            return true;
        }
        self.push(
            path,
            &format!("{} > 0", last_key(path)),
            format!("{what} must be positive, got {}{}", num(v), unit_suffix(unit)),
        );
        false
    }

    pub(crate) fn non_negative(&mut self, path: &str, what: &str, v: f64, unit: &str) -> bool {
        if !self.finite(path, what, v) {
            return false;
        }
        if v >= 0.0 {
            return true;
        }
        self.push(
            path,
            &format!("{} >= 0", last_key(path)),
            format!("{what} must not be negative, got {}{}", num(v), unit_suffix(unit)),
        );
        false
    }

    /// `v` in an interval; `lo_open` / `hi_open` exclude the bounds.
    #[allow(clippy::too_many_arguments)]
    fn in_range(
        &mut self,
        path: &str,
        what: &str,
        v: f64,
        (lo, lo_open): (f64, bool),
        (hi, hi_open): (f64, bool),
        unit: &str,
    ) -> bool {
        if !self.finite(path, what, v) {
            return false;
        }
        let above = if lo_open { v > lo } else { v >= lo };
        let below = if hi_open { v < hi } else { v <= hi };
        if above && below {
            return true;
        }
        let interval = format!(
            "{}{}, {}{}",
            if lo_open { "(" } else { "[" },
            num(lo),
            num(hi),
            if hi_open { ")" } else { "]" }
        );
        self.push(
            path,
            &format!("{} in {interval}", last_key(path)),
            format!("{what} must be in {interval}{}, got {}{}", unit_suffix(unit), num(v), unit_suffix(unit)),
        );
        false
    }

    fn check(&mut self, s: &Scenario) {
        if s.version != SCHEMA_VERSION {
            self.push(
                "version",
                "version == 1",
                format!(
                    "unsupported scenario version {}; this program reads version {SCHEMA_VERSION}",
                    s.version
                ),
            );
        }
        self.point("gravity", "gravity", s.gravity);
        if let Some(cell) = &s.seepage_cell
            && self.point("seepage_cell.hydraulic_gradient", "hydraulic gradient", cell.hydraulic_gradient)
            && (s.periodic.x.is_none() || s.periodic.y.is_none())
        {
            self.push(
                "seepage_cell",
                "periodic x and y",
                "a seepage cell needs periodic.x and periodic.y (its mean pressure gradient replaces \
                 the pressure difference a periodic domain cannot hold)",
            );
        }

        // Resolution; later rules that need dx run only when it is valid.
        let dx_ok = self.positive("resolution.dx", "particle spacing dx", s.resolution.dx, "m");
        let h_ok = self.in_range(
            "resolution.h_over_dx",
            "h_over_dx",
            s.resolution.h_over_dx,
            (1.0, false),
            (3.0, false),
            "",
        );
        let dx = dx_ok.then_some(s.resolution.dx);

        // Time.
        self.positive("time.end", "end time", s.time.end, "s");
        self.in_range("time.cfl", "CFL number", s.time.cfl, (0.0, true), (1.0, false), "");
        if let Some(v) = s.time.dt_max {
            self.positive("time.dt_max", "maximum time step dt_max", v, "s");
        }
        if let Some(v) = s.time.dt_fixed {
            self.positive("time.dt_fixed", "fixed time step dt_fixed", v, "s");
        }
        if s.time.max_steps == Some(0) {
            self.push("time.max_steps", "max_steps >= 1", "max_steps must be at least 1, got 0");
        }

        // Materials.
        for (name, m) in &s.materials {
            let base = format!("materials.{name}");
            match m {
                Material::Water(w) => self.water(&base, w),
                Material::Soil(soil) => self.soil(&base, soil),
            }
        }

        // Bodies.
        if s.bodies.is_empty() {
            self.push("bodies", "at least one body", "at least one body is needed to create particles");
        }
        let wall_box = self.walls_box(s, dx);
        for (i, b) in s.bodies.iter().enumerate() {
            let base = format!("bodies[{i}]");
            if !s.materials.contains_key(&b.material) {
                let known: Vec<&str> = s.materials.keys().map(String::as_str).collect();
                let known = if known.is_empty() {
                    "no material is defined".to_string()
                } else {
                    format!("known materials: {}", known.join(", "))
                };
                self.push(
                    format!("{base}.material"),
                    "material exists",
                    format!("unknown material `{}`; {known}", b.material),
                );
            }
            self.point(&format!("{base}.velocity"), "velocity", b.velocity);
            let shape_path = format!("{base}.shape");
            if self.shape(&shape_path, &b.shape) {
                if let Some(dx) = dx {
                    self.body_size(&shape_path, &b.shape, dx);
                }
                let bb = shape_bounds(&b.shape);
                // Containers are open at the top: a body may stand higher than the walls on
                // the side gravity points away from.
                let open_top = |(lo, hi): (Point, Point)| {
                    let mut hi = hi;
                    if s.gravity.1 < 0.0 {
                        hi.1 = f64::INFINITY;
                    }
                    (lo, hi)
                };
                if let Some(walls) = wall_box
                    && !contains(open_top(walls), bb)
                {
                    self.push(
                        &shape_path,
                        "inside walls",
                        format!(
                            "body lies outside the walls: its bounding box {} m is not within \
                             the walls' bounding box {} m",
                            bbox_text(bb),
                            bbox_text(walls)
                        ),
                    );
                }
                if let Some(d) = &s.domain
                    && finite_point(d.min)
                    && finite_point(d.max)
                    && !contains((d.min, d.max), bb)
                {
                    self.push(
                        &shape_path,
                        "inside domain",
                        format!(
                            "body lies outside the domain: its bounding box {} m is not within \
                             the domain {} m",
                            bbox_text(bb),
                            bbox_text((d.min, d.max))
                        ),
                    );
                }
            }
        }

        // Walls.
        self.walls(s);

        // Periodic axes.
        let four_h = (dx_ok && h_ok).then_some(4.0 * s.resolution.h_over_dx * s.resolution.dx);
        for (axis, range) in [("x", s.periodic.x), ("y", s.periodic.y)] {
            let Some((lo, hi)) = range else { continue };
            let path = format!("periodic.{axis}");
            if !self.point(&path, &format!("periodic range along {axis}"), (lo, hi)) {
                continue;
            }
            if hi <= lo {
                self.push(
                    &path,
                    "max > min",
                    format!(
                        "periodic range along {axis} must be (min, max) with max > min, got ({}, {})",
                        num(lo),
                        num(hi)
                    ),
                );
            } else if let Some(four_h) = four_h
                && hi - lo < four_h
            {
                self.push(
                    &path,
                    "period >= 4 h",
                    format!(
                        "the period along {axis}, {} m, is shorter than 4 h = 4 × h_over_dx × dx = {} m",
                        approx(hi - lo),
                        approx(four_h)
                    ),
                );
            }
        }

        // Domain.
        if let Some(d) = &s.domain {
            let a = self.point("domain.min", "domain min", d.min);
            let b = self.point("domain.max", "domain max", d.max);
            if a && b && !(d.max.0 > d.min.0 && d.max.1 > d.min.1) {
                self.push(
                    "domain",
                    "max > min",
                    format!("domain max {} must be greater than min {} on both axes", pt(d.max), pt(d.min)),
                );
            }
        }

        // Output.
        let delta = s.numerics.density_diffusion;
        if !(delta.is_finite() && (0.0..=1.0).contains(&delta)) {
            self.push(
                "numerics.density_diffusion",
                "0 <= density_diffusion <= 1",
                format!("density diffusion must be in [0, 1], got {delta}"),
            );
        }
        let skin = s.numerics.neighbour_skin;
        if !(skin.is_finite() && (0.0..=1.0).contains(&skin)) {
            self.push(
                "numerics.neighbour_skin",
                "0 <= neighbour_skin <= 1",
                format!("the neighbour skin must be in [0, 1] (a fraction of the support 2h), got {skin}"),
            );
        }
        self.positive("output.every", "output interval", s.output.every, "s");
        if let Some(v) = s.output.probe_every {
            self.positive("output.probe_every", "probe interval", v, "s");
        }

        // Probes.
        self.probes(s, wall_box);

        // Inflows and outlets.
        crate::validate_inflow::check(self, s, dx, wall_box);

        // Particle count.
        if let Some(dx) = dx {
            self.particle_count(s, dx);
        }
    }

    fn water(&mut self, base: &str, w: &Water) {
        self.positive(&format!("{base}.density"), "density", w.density, "kg/m³");
        self.non_negative(&format!("{base}.viscosity"), "viscosity", w.viscosity, "Pa s");
        if let SoundSpeed::Fixed(c) = w.sound_speed {
            self.positive(&format!("{base}.sound_speed"), "speed of sound", c, "m/s");
        }
        if let Some(v) = w.typical_speed {
            self.positive(&format!("{base}.typical_speed"), "typical speed", v, "m/s");
        }
        let path = format!("{base}.tait_gamma");
        if self.finite(&path, "Tait exponent", w.tait_gamma) && w.tait_gamma < 1.0 {
            self.push(
                &path,
                "tait_gamma >= 1",
                format!("Tait exponent tait_gamma must be at least 1, got {}", num(w.tait_gamma)),
            );
        }
        if let Some(pc) = w.cavitation_pressure {
            let path = format!("{base}.cavitation_pressure");
            if self.finite(&path, "cavitation pressure", pc) && pc > 0.0 {
                self.push(
                    &path,
                    "cavitation_pressure <= 0",
                    format!(
                        "cavitation pressure must be a tension (a gauge pressure at most 0 Pa; about -1e5 Pa for water under the atmosphere), got {} Pa",
                        num(pc)
                    ),
                );
            }
        }
        self.non_negative(&format!("{base}.alpha"), "artificial viscosity alpha", w.alpha, "");
        self.non_negative(&format!("{base}.beta"), "artificial viscosity beta", w.beta, "");
    }

    fn soil(&mut self, base: &str, s: &Soil) {
        self.positive(&format!("{base}.density"), "density", s.density, "kg/m³");
        let e_ok =
            self.positive(&format!("{base}.youngs_modulus"), "Young's modulus", s.youngs_modulus, "Pa");
        self.in_range(
            &format!("{base}.poisson_ratio"),
            "Poisson ratio",
            s.poisson_ratio,
            (0.0, false),
            (0.5, true),
            "",
        );
        self.non_negative(&format!("{base}.cohesion"), "cohesion", s.cohesion, "Pa");
        let phi_ok = self.in_range(
            &format!("{base}.friction_angle"),
            "friction angle",
            s.friction_angle,
            (0.0, false),
            (90.0, true),
            "°",
        );
        let path = format!("{base}.dilatancy_angle");
        if self.finite(&path, "dilatancy angle", s.dilatancy_angle) {
            let upper = if phi_ok { s.friction_angle } else { 90.0 };
            if !(s.dilatancy_angle >= 0.0 && s.dilatancy_angle <= upper) {
                let bound =
                    if phi_ok { format!("the friction angle {}°", num(upper)) } else { "90°".to_string() };
                self.push(
                    &path,
                    "0 <= dilatancy_angle <= friction_angle",
                    format!(
                        "dilatancy angle must be between 0° and {bound}, got {}°",
                        num(s.dilatancy_angle)
                    ),
                );
            } else if s.dilatancy_angle > 0.0
                && s.yield_criterion == crate::material::YieldCriterion::MohrCoulomb
            {
                self.push(
                    &path,
                    "dilatancy needs yield_criterion: DruckerPrager",
                    format!(
                        "a dilatancy angle of {}° needs yield_criterion: DruckerPrager (the Mohr–Coulomb \
                         return is non-dilatant, ψ = 0)",
                        num(s.dilatancy_angle)
                    ),
                );
            }
        }
        if let Some(k) = s.bulk_modulus {
            let path = format!("{base}.bulk_modulus");
            if self.positive(&path, "bulk modulus", k, "Pa") && e_ok {
                let nu = implied_poisson_ratio(k, s.youngs_modulus);
                if !(0.0..0.5).contains(&nu) {
                    self.push(
                        &path,
                        "implied Poisson ratio in [0, 0.5)",
                        format!(
                            "bulk modulus K = {} Pa with Young's modulus E = {} Pa implies a \
                             Poisson ratio (3K − E)/(6K) = {}, which must be in [0, 0.5)",
                            num(k),
                            num(s.youngs_modulus),
                            approx((nu * 1e4).round() / 1e4)
                        ),
                    );
                }
            }
        }
        self.non_negative(&format!("{base}.alpha"), "artificial viscosity alpha", s.alpha, "");
        self.non_negative(&format!("{base}.beta"), "artificial viscosity beta", s.beta, "");
        self.in_range(
            &format!("{base}.artificial_stress"),
            "artificial stress coefficient",
            s.artificial_stress,
            (0.0, false),
            (1.0, false),
            "",
        );
        if let Some(k0) = s.k0 {
            self.positive(&format!("{base}.k0"), "earth pressure coefficient k0", k0, "");
        }
        if let Some(n) = s.porosity {
            self.in_range(&format!("{base}.porosity"), "porosity", n, (0.0, true), (1.0, true), "");
        }
        if let Some(k) = s.permeability {
            self.positive(&format!("{base}.permeability"), "permeability", k, "m/s");
        }
        match (s.porosity, s.permeability) {
            (Some(_), None) => self.push(
                format!("{base}.permeability"),
                "permeability with porosity",
                "permeability is required when porosity is given (seepage needs both)",
            ),
            (None, Some(_)) => self.push(
                format!("{base}.porosity"),
                "porosity with permeability",
                "porosity is required when permeability is given (seepage needs both)",
            ),
            _ => {}
        }
    }

    /// Checks a shape's own rules; returns whether it is well formed.
    fn shape(&mut self, path: &str, shape: &Shape) -> bool {
        match shape {
            Shape::Rectangle { min, max } => {
                let a = self.point(&format!("{path}.min"), "rectangle min", *min);
                let b = self.point(&format!("{path}.max"), "rectangle max", *max);
                if !(a && b) {
                    return false;
                }
                if max.0 > min.0 && max.1 > min.1 {
                    return true;
                }
                self.push(
                    path,
                    "max > min",
                    format!("rectangle max {} must be greater than min {} on both axes", pt(*max), pt(*min)),
                );
                false
            }
            Shape::Polygon { points } => {
                let n = points.len();
                if n < 3 {
                    self.push(
                        format!("{path}.points"),
                        "polygon has >= 3 points",
                        format!("a polygon needs at least 3 points, got {n}"),
                    );
                    return false;
                }
                if n > MAX_POLYGON_POINTS {
                    self.push(
                        format!("{path}.points"),
                        "polygon has <= 10 000 points",
                        format!(
                            "a polygon may have at most {} points, got {}",
                            count_text(MAX_POLYGON_POINTS as f64),
                            count_text(n as f64)
                        ),
                    );
                    return false;
                }
                let mut ok = true;
                for (k, p) in points.iter().enumerate() {
                    ok &= self.point(&format!("{path}.points[{k}]"), "polygon point", *p);
                }
                if !ok {
                    return false;
                }
                if points[n - 1] == points[0] {
                    self.push(
                        format!("{path}.points[{}]", n - 1),
                        "first point not repeated",
                        "the last point repeats the first; polygons close automatically, \
                         remove the last point",
                    );
                    return false;
                }
                for k in 1..n {
                    if points[k] == points[k - 1] {
                        self.push(
                            format!("{path}.points[{k}]"),
                            "distinct consecutive points",
                            format!("point {} repeats the previous point (zero-length edge)", pt(points[k])),
                        );
                        ok = false;
                    }
                }
                if !ok {
                    return false;
                }
                let area = polygon_signed_area(points).abs();
                let (lo, hi) = shape_bounds(shape);
                let scale = (hi.0 - lo.0).max(hi.1 - lo.1);
                let crossing = polygon_self_intersection(points);
                let tiny = area.is_nan() || area <= 1e-12 * scale * scale;
                if all_collinear(points) || (tiny && crossing.is_none()) {
                    self.push(path, "non-zero area", "polygon has zero area (its points are collinear)");
                    return false;
                }
                if let Some((i, j)) = crossing {
                    let edge = |k: usize| format!("{}–{}", pt(points[k]), pt(points[(k + 1) % n]));
                    self.push(
                        path,
                        "not self-intersecting",
                        format!("polygon intersects itself: edge {} meets edge {}", edge(i), edge(j)),
                    );
                    return false;
                }
                true
            }
        }
    }

    /// A well-formed body must hold at least one particle and have no side
    /// shorter than `dx`.
    fn body_size(&mut self, path: &str, shape: &Shape, dx: f64) {
        let (lo, hi) = shape_bounds(shape);
        let (w, h) = (hi.0 - lo.0, hi.1 - lo.1);
        // A side of exactly dx (to round-off) holds one row of particles.
        let min_side = dx * (1.0 - 1e-9);
        let too_small = if w < min_side || h < min_side {
            true
        } else {
            let cells = lattice_count(w, dx) * lattice_count(h, dx);
            if cells <= MAX_SCAN_CELLS {
                let mut any = false;
                visit_lattice(shape, dx, &mut |_| {
                    any = true;
                    false
                });
                !any
            } else {
                shape_area(shape) / (dx * dx) < 1.0
            }
        };
        if too_small {
            self.push(
                path,
                "body holds particles",
                format!(
                    "body is smaller than the particle spacing dx = {} m (its bounding box is \
                     {} m × {} m and holds no lattice point)",
                    num(dx),
                    approx(w),
                    approx(h)
                ),
            );
        }
    }

    /// The walls' bounding box grown by dx/2, if there are walls with finite
    /// points.
    fn walls_box(&self, s: &Scenario, dx: Option<f64>) -> Option<(Point, Point)> {
        let pts: Vec<Point> = s.walls.iter().flat_map(|w| w.points.iter().copied()).collect();
        if pts.is_empty() || !pts.iter().all(|p| finite_point(*p)) {
            return None;
        }
        let bb = points_bounds(&pts)?;
        Some(grow(bb, 0.5 * dx.unwrap_or(0.0)))
    }

    fn walls(&mut self, s: &Scenario) {
        // Seepage (water and a soil with porosity and permeability): wall particles take one
        // pressure, extrapolated from every fluid particle around them (Adami et al. 2012), so
        // next to a wall the pore pressure would be mixed with the soil's effective stress.
        let seepage = s.materials.values().any(|m| matches!(m, Material::Water(_)))
            && s.materials.values().any(|m| matches!(m, Material::Soil(so) if so.porosity.is_some()));
        let mut names: BTreeMap<&str, usize> = BTreeMap::new();
        for (i, w) in s.walls.iter().enumerate() {
            let base = format!("walls[{i}]");
            if seepage && matches!(w.model, WallModel::Particles { .. }) {
                self.push(
                    format!("{base}.model"),
                    "no particle walls with seepage",
                    "particle walls mirror one pressure for water and soil alike, which mixes the pore \
                     pressure with the effective stress in a scene with seepage; use \
                     model: Repulsive() (Eq. 43) or held bodies of both phases",
                );
            }
            if !w.name.is_empty() {
                if let Some(first) = names.get(w.name.as_str()) {
                    self.push(
                        format!("{base}.name"),
                        "unique wall names",
                        format!("wall name `{}` is already used by walls[{first}]", w.name),
                    );
                } else {
                    names.insert(&w.name, i);
                }
            }
            if w.points.len() < 2 {
                self.push(
                    format!("{base}.points"),
                    "wall has >= 2 points",
                    format!("a wall needs at least 2 points, got {}", w.points.len()),
                );
            }
            let mut finite = true;
            for (k, p) in w.points.iter().enumerate() {
                finite &= self.point(&format!("{base}.points[{k}]"), "wall point", *p);
            }
            if finite {
                for k in 1..w.points.len() {
                    if w.points[k] == w.points[k - 1] {
                        self.push(
                            format!("{base}.points[{k}]"),
                            "no zero-length segment",
                            format!(
                                "point {} repeats the previous point (zero-length segment)",
                                pt(w.points[k])
                            ),
                        );
                    }
                }
            }
            self.in_range(
                &format!("{base}.friction_angle"),
                "wall friction angle",
                w.friction_angle,
                (0.0, false),
                (90.0, true),
                "°",
            );
            match &w.model {
                WallModel::Particles { layers, .. } => {
                    if !(1..=8).contains(layers) {
                        self.push(
                            format!("{base}.model.layers"),
                            "1 <= layers <= 8",
                            format!("wall particle layers must be between 1 and 8, got {layers}"),
                        );
                    }
                }
                WallModel::Repulsive { strength } => {
                    if let Some(d) = strength {
                        self.positive(&format!("{base}.model.strength"), "repulsive strength", *d, "m²/s²");
                    }
                }
            }
            if let Some(m) = &w.motion {
                self.wall_motion(&format!("{base}.motion"), m);
            }
        }
    }

    /// A wall's motion: finite velocity and times, start ≥ 0, stop > start; a path of at
    /// least two waypoints with strictly increasing times and finite displacements.
    fn wall_motion(&mut self, base: &str, m: &WallMotion) {
        match m {
            WallMotion::Translate { velocity, start, stop } => {
                self.point(&format!("{base}.velocity"), "wall velocity", *velocity);
                self.non_negative(&format!("{base}.start"), "motion start", *start, "s");
                if let Some(stop) = stop
                    && self.finite(&format!("{base}.stop"), "motion stop", *stop)
                    && *stop <= *start
                {
                    self.push(
                        format!("{base}.stop"),
                        "stop > start",
                        format!("the motion stops at {stop} s, not after it starts ({start} s)"),
                    );
                }
            }
            WallMotion::Path { points } => {
                if points.len() < 2 {
                    self.push(
                        format!("{base}.points"),
                        "path has >= 2 waypoints",
                        format!("a path needs at least 2 waypoints (t, (dx, dy)), got {}", points.len()),
                    );
                }
                for (k, (t, d)) in points.iter().enumerate() {
                    let at = format!("{base}.points[{k}]");
                    let ok = self.finite(&at, "waypoint time", *t);
                    self.point(&at, "waypoint displacement", *d);
                    if ok && k > 0 && points[k - 1].0.is_finite() && *t <= points[k - 1].0 {
                        self.push(
                            at,
                            "waypoint times increase",
                            format!(
                                "waypoint time {t} s is not after the previous one ({} s)",
                                points[k - 1].0
                            ),
                        );
                    }
                }
            }
        }
    }

    fn probes(&mut self, s: &Scenario, wall_box: Option<(Point, Point)>) {
        // Where probes may be: the domain, else the walls' box, else the
        // bodies' box grown by 10 %.
        let region = match &s.domain {
            Some(d) if finite_point(d.min) && finite_point(d.max) => Some(((d.min, d.max), "the domain")),
            Some(_) => None,
            None => match wall_box {
                Some(b) => Some((b, "the walls' bounding box")),
                None => {
                    let boxes: Vec<(Point, Point)> = s
                        .bodies
                        .iter()
                        .filter(|b| shape_is_finite(&b.shape))
                        .map(|b| shape_bounds(&b.shape))
                        .collect();
                    boxes.into_iter().reduce(union).map(|bb| {
                        let size = (bb.1.0 - bb.0.0).max(bb.1.1 - bb.0.1);
                        (grow(bb, 0.1 * size), "the bodies' bounding box grown by 10 %")
                    })
                }
            },
        };
        let mut names: BTreeMap<&str, usize> = BTreeMap::new();
        for (i, p) in s.probes.iter().enumerate() {
            let base = format!("probes[{i}]");
            let name = p.name();
            if name.trim().is_empty() {
                self.push(format!("{base}.name"), "non-empty probe name", "probe name must not be empty");
            } else if let Some(first) = names.get(name) {
                self.push(
                    format!("{base}.name"),
                    "unique probe names",
                    format!("probe name `{name}` is already used by probes[{first}]"),
                );
            } else {
                names.insert(name, i);
            }
            use crate::schema::Probe::*;
            match p {
                Pressure { at, .. } | Velocity { at, .. } => {
                    let path = format!("{base}.at");
                    if self.point(&path, "probe point", *at)
                        && let Some((bb, what)) = region
                        && !contains_point(bb, *at)
                    {
                        self.push(
                            &path,
                            "probe inside domain",
                            format!("probe point {} m lies outside {what} {} m", pt(*at), bbox_text(bb)),
                        );
                    }
                }
                WaterLevel { x, .. } => self.probe_x(&format!("{base}.x"), "probe line x", *x, region),
                Front { origin, .. } => {
                    self.probe_x(&format!("{base}.origin"), "front origin", *origin, region);
                }
                Crater { x, half_width, .. } => {
                    self.probe_x(&format!("{base}.x"), "crater line x", *x, region);
                    self.positive(&format!("{base}.half_width"), "crater band half-width", *half_width, "m");
                }
                MaxSpeed { .. } | PhaseEnergy { .. } => {}
                WallForce { wall, .. } => {
                    if s.wall(wall).is_none() {
                        let named: Vec<&str> =
                            s.walls.iter().filter(|w| !w.name.is_empty()).map(|w| w.name.as_str()).collect();
                        let known = if named.is_empty() {
                            "no wall has a name (give one with name: \"...\")".to_string()
                        } else {
                            format!("named walls: {}", named.join(", "))
                        };
                        self.push(
                            format!("{base}.wall"),
                            "wall exists",
                            format!("no wall named `{wall}`; {known}"),
                        );
                    }
                }
            }
        }
    }

    fn probe_x(&mut self, path: &str, what: &str, x: f64, region: Option<((Point, Point), &str)>) {
        if self.finite(path, what, x)
            && let Some((bb, name)) = region
            && !(x >= bb.0.0 && x <= bb.1.0)
        {
            self.push(
                path,
                "probe inside domain",
                format!(
                    "{what} {} m lies outside {name}, x from {} to {} m",
                    num(x),
                    num(bb.0.0),
                    num(bb.1.0)
                ),
            );
        }
    }

    fn particle_count(&mut self, s: &Scenario, dx: f64) {
        let mut total = 0.0;
        for b in &s.bodies {
            if shape_is_finite(&b.shape) {
                total += shape_area(&b.shape) / (dx * dx);
            }
        }
        for w in &s.walls {
            if !w.points.iter().all(|p| finite_point(*p)) {
                continue;
            }
            let along = polyline_length(&w.points) / dx + 1.0;
            total += match w.model {
                WallModel::Particles { layers, .. } => along * f64::from(layers),
                WallModel::Repulsive { .. } => along,
            };
        }
        if total > MAX_PARTICLES {
            self.push(
                "resolution.dx",
                "particles <= 50 000 000",
                format!(
                    "would create {} particles; the limit is {} (increase dx or make the bodies smaller)",
                    count_text(total),
                    count_text(MAX_PARTICLES)
                ),
            );
        }
    }
}

/// Whether all points lie on one line (to round-off).
fn all_collinear(points: &[Point]) -> bool {
    let Some(&o) = points.first() else {
        return true;
    };
    let far = points.iter().copied().fold(o, |best, p| {
        let d = |q: Point| (q.0 - o.0).hypot(q.1 - o.1);
        if d(p) > d(best) { p } else { best }
    });
    let (ux, uy) = (far.0 - o.0, far.1 - o.1);
    let len = ux.hypot(uy);
    if len == 0.0 {
        return true;
    }
    points.iter().all(|p| {
        let cross = ux * (p.1 - o.1) - uy * (p.0 - o.0);
        (cross / len).abs() <= 1e-9 * len
    })
}

fn last_key(path: &str) -> &str {
    path.rsplit('.').next().unwrap_or(path)
}

fn unit_suffix(unit: &str) -> String {
    match unit {
        "" => String::new(),
        "°" => "°".to_string(),
        u => format!(" {u}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_for_messages() {
        assert_eq!(num(-1000.0), "-1000");
        assert_eq!(num(0.5), "0.5");
        assert_eq!(num(0.0), "0");
        assert_eq!(num(2e11), "2e11");
        assert_eq!(num(1e-7), "1e-7");
        assert_eq!(num(f64::NAN), "NaN");
        assert_eq!(count_text(50_000_000.0), "50 000 000");
        assert_eq!(count_text(1234.0), "1 234");
        assert_eq!(count_text(999.0), "999");
    }
}
