//! Laying wall particles along 2D polylines (segments at any angle).

use glam::DVec2;
use std::collections::HashMap;

/// Which side of each segment of `polyline` the fluid is on: +1 left of the walking
/// direction, −1 right. Decided by the majority of `body_points` within `reach` of the
/// segment; when none is that near, by the majority of all body points; left when there
/// are none.
pub fn fluid_sides(polyline: &[DVec2], body_points: &[DVec2], reach: f64) -> Vec<f64> {
    polyline
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let t = (b - a).normalize();
            let n = DVec2::new(-t.y, t.x);
            let len = (b - a).length();
            let count = |near: bool| {
                let (mut left, mut right) = (0usize, 0usize);
                for &x in body_points {
                    let s = (x - a).dot(t);
                    let d = (x - a).dot(n);
                    if !near || (s >= -reach && s <= len + reach && d.abs() <= reach) {
                        if d > 0.0 {
                            left += 1;
                        } else if d < 0.0 {
                            right += 1;
                        }
                    }
                }
                (left, right)
            };
            let (mut left, mut right) = count(true);
            if left + right == 0 {
                (left, right) = count(false);
            }
            if right > left { -1.0 } else { 1.0 }
        })
        .collect()
}

/// Wall particles for one polyline: `layers` rows at (l + ½)·dx behind each segment (away
/// from the fluid), dx apart along it, extended around the joints so corners are filled;
/// particles that fall on the fluid side of another segment, or within dx/2 of one
/// already laid, are dropped. Deterministic order. Each particle comes with the unit normal
/// of its segment pointing into the fluid and its depth behind the wall line \[m\].
pub fn wall_particles_with_normals(
    polyline: &[DVec2],
    sides: &[f64],
    dx: f64,
    layers: u32,
) -> Vec<(DVec2, DVec2, f64)> {
    let nseg = polyline.len().saturating_sub(1);
    let mut candidates = Vec::new();
    for s in 0..nseg {
        let (a, b) = (polyline[s], polyline[s + 1]);
        let len = (b - a).length();
        let t = (b - a) / len;
        let n_fluid = DVec2::new(-t.y, t.x) * sides[s];
        let ext = layers as f64 * dx;
        let ext_a = if s > 0 { ext } else { 0.0 };
        let ext_b = if s + 1 < nseg { ext } else { 0.0 };
        let k0 = (-ext_a / dx).floor() as i64;
        let k1 = ((len + ext_b) / dx).ceil() as i64;
        for l in 0..layers {
            for k in k0..k1 {
                let along = (k as f64 + 0.5) * dx;
                if along < -ext_a || along > len + ext_b {
                    continue;
                }
                let depth = (l as f64 + 0.5) * dx;
                candidates.push((a + t * along - n_fluid * depth, n_fluid, depth));
            }
        }
    }
    // Drop candidates that an extension pushed into the fluid next to another segment
    // (a concave joint): on its fluid side, within the span, closer than the wall thickness.
    let thickness = (layers as f64 + 0.5) * dx;
    let inside_fluid = |x: DVec2| {
        (0..nseg).any(|s| {
            let (a, b) = (polyline[s], polyline[s + 1]);
            let len = (b - a).length();
            let t = (b - a) / len;
            let n_fluid = DVec2::new(-t.y, t.x) * sides[s];
            let along = (x - a).dot(t);
            let d = (x - a).dot(n_fluid);
            along > 0.0 && along < len && d > 1e-9 * dx && d < thickness
        })
    };
    let mut grid: HashMap<(i64, i64), Vec<DVec2>> = HashMap::new();
    let mut out = Vec::new();
    let min_d2 = 0.25 * dx * dx;
    for (x, n, depth) in candidates {
        if inside_fluid(x) {
            continue;
        }
        let c = ((x.x / dx).floor() as i64, (x.y / dx).floor() as i64);
        let near = (-1..=1).any(|i| {
            (-1..=1).any(|j| {
                grid.get(&(c.0 + i, c.1 + j))
                    .is_some_and(|v| v.iter().any(|y| (*y - x).length_squared() < min_d2))
            })
        });
        if !near {
            grid.entry(c).or_default().push(x);
            out.push((x, n, depth));
        }
    }
    out
}

/// [`wall_particles_with_normals`] without the normals.
pub fn wall_particles(polyline: &[DVec2], sides: &[f64], dx: f64, layers: u32) -> Vec<DVec2> {
    wall_particles_with_normals(polyline, sides, dx, layers).into_iter().map(|p| p.0).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_walls_fill_the_corners_without_duplicates() {
        let dx = 0.1;
        let poly = [DVec2::new(0.0, 1.0), DVec2::new(0.0, 0.0), DVec2::new(2.0, 0.0), DVec2::new(2.0, 1.0)];
        let fluid = [DVec2::new(0.5, 0.5)];
        let sides = fluid_sides(&poly, &fluid, 1.0);
        let pts = wall_particles(&poly, &sides, dx, 3);
        // bottom: (20 + 2·3) × 3, sides: 10 × 3 each
        assert_eq!(pts.len(), 26 * 3 + 2 * 10 * 3);
        for p in &pts {
            assert!(p.x < 0.0 || p.x > 2.0 || p.y < 0.0, "wall particle {p:?} inside the tank");
        }
        for (i, p) in pts.iter().enumerate() {
            for q in &pts[i + 1..] {
                assert!((*p - *q).length() > 0.5 * dx);
            }
        }
    }

    #[test]
    fn side_follows_the_fluid() {
        let poly = [DVec2::new(0.0, 0.0), DVec2::new(1.0, 0.0)];
        assert_eq!(fluid_sides(&poly, &[DVec2::new(0.5, 0.1)], 0.5), vec![1.0]);
        assert_eq!(fluid_sides(&poly, &[DVec2::new(0.5, -0.1)], 0.5), vec![-1.0]);
    }
}
