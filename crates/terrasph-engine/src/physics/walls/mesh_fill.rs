//! Laying wall particles along a closed triangle mesh (a 3D wall from an STL file) by signed
//! distance, as GenCase fills its solids: every lattice point on the wall's side of the surface
//! (outside a container's surface, inside an obstacle's) within `layers` dx of it, with the
//! unit normal towards its nearest surface point and its distance as the depth. Edges and
//! corners are filled without gaps or overlaps, unlike layers laid along each face's normal.

use glam::DVec3;
use std::collections::HashMap;

/// Which side of the closed surface the wall particles fill.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FillSide {
    /// Outside: the mesh is a container, the fluid inside it.
    Outside,
    /// Inside: the mesh is an obstacle, the fluid around it.
    Inside,
}

/// The point of triangle `(a, b, c)` nearest to `p` (Ericson, *Real-Time Collision
/// Detection*, 2005, §5.1.5, by Voronoi regions).
pub fn closest_point_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Whether the ray `o + t d` (t > 0) crosses triangle `(a, b, c)` (Möller & Trumbore 1997).
fn ray_hits(o: DVec3, d: DVec3, [a, b, c]: [DVec3; 3]) -> bool {
    let (e1, e2) = (b - a, c - a);
    let q = d.cross(e2);
    let det = e1.dot(q);
    if det.abs() < 1e-300 {
        return false;
    }
    let s = o - a;
    let u = s.dot(q) / det;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let r = s.cross(e1);
    let v = d.dot(r) / det;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    e2.dot(r) / det > 0.0
}

/// Whether `p` lies inside the closed surface: an odd number of crossings along a ray whose
/// direction is no lattice or face direction (so that it meets no edge of an axis-aligned
/// mesh from a lattice point).
pub fn inside(p: DVec3, triangles: &[[DVec3; 3]]) -> bool {
    let d = DVec3::new(1.0, 0.001 * std::f64::consts::SQRT_2, 0.001 * 3f64.sqrt()).normalize();
    triangles.iter().filter(|t| ray_hits(p, d, **t)).count() % 2 == 1
}

/// Wall particles of a closed mesh: the points `anchor + (i + ½) dx` (any integer i on each
/// axis) on `side` of the surface within `layers`·dx of it, each with the unit normal from it
/// towards its nearest surface point (into the fluid) and that distance \[m\]. Order: z, then
/// y, then x ascending.
pub fn mesh_wall_particles(
    triangles: &[[DVec3; 3]],
    side: FillSide,
    anchor: DVec3,
    dx: f64,
    layers: u32,
) -> Vec<(DVec3, DVec3, f64)> {
    let reach = f64::from(layers) * dx;
    let cell = |x: f64, a: usize| ((x - anchor[a]) / dx - 0.5).floor() as i64;
    let centre = |k: [i64; 3]| anchor + (DVec3::new(k[0] as f64, k[1] as f64, k[2] as f64) + 0.5) * dx;
    // the nearest surface point of every lattice point within reach of some triangle
    let mut nearest: HashMap<[i64; 3], (f64, DVec3)> = HashMap::new();
    for &[a, b, c] in triangles {
        let (lo, hi) = (a.min(b).min(c) - reach, a.max(b).max(c) + reach);
        let (k0, k1): ([i64; 3], [i64; 3]) =
            (std::array::from_fn(|i| cell(lo[i], i)), std::array::from_fn(|i| cell(hi[i], i) + 1));
        for kz in k0[2]..=k1[2] {
            for ky in k0[1]..=k1[1] {
                for kx in k0[0]..=k1[0] {
                    let k = [kx, ky, kz];
                    let p = centre(k);
                    let q = closest_point_on_triangle(p, a, b, c);
                    let d = (q - p).length();
                    if d <= reach {
                        let e = nearest.entry(k).or_insert((f64::INFINITY, q));
                        if d < e.0 {
                            *e = (d, q);
                        }
                    }
                }
            }
        }
    }
    let mut keys: Vec<[i64; 3]> = nearest.keys().copied().collect();
    keys.sort_by_key(|k| [k[2], k[1], k[0]]);
    keys.into_iter()
        .filter_map(|k| {
            let (d, q) = nearest[&k];
            let p = centre(k);
            let wanted = match side {
                FillSide::Outside => !inside(p, triangles),
                FillSide::Inside => inside(p, triangles),
            };
            // a point on the surface itself has no normal: it belongs to neither side
            (wanted && d > 1e-9 * dx).then(|| (p, (q - p) / d, d))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::walls::box_shell::box_wall_particles;

    /// The 12 triangles of the box `[lo, hi]` (their winding is not used).
    pub(crate) fn box_mesh(lo: DVec3, hi: DVec3) -> Vec<[DVec3; 3]> {
        let v = |i: usize| DVec3::new([lo.x, hi.x][i & 1], [lo.y, hi.y][(i >> 1) & 1], [lo.z, hi.z][i >> 2]);
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        quads.iter().flat_map(|q| [[v(q[0]), v(q[1]), v(q[2])], [v(q[0]), v(q[2]), v(q[3])]]).collect()
    }

    #[test]
    fn nearest_points_and_insideness() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        let near = |p: DVec3, q: DVec3| (closest_point_on_triangle(p, a, b, c) - q).length() < 1e-15;
        assert!(near(DVec3::new(0.2, 0.2, 1.0), DVec3::new(0.2, 0.2, 0.0)), "face");
        assert!(near(DVec3::new(-1.0, -1.0, 0.0), a), "vertex");
        assert!(near(DVec3::new(1.0, 1.0, 0.0), DVec3::new(0.5, 0.5, 0.0)), "edge");
        let cube = box_mesh(DVec3::ZERO, DVec3::ONE);
        assert!(inside(DVec3::splat(0.5), &cube) && inside(DVec3::new(0.05, 0.95, 0.5), &cube));
        assert!(!inside(DVec3::new(1.05, 0.5, 0.5), &cube) && !inside(DVec3::new(-0.5, -0.5, -0.5), &cube));
    }

    #[test]
    fn a_box_mesh_as_a_container_gives_the_box_walls_within_its_reach() {
        let (lo, hi, dx, layers) = (DVec3::ZERO, DVec3::new(0.3, 0.2, 0.4), 0.1, 3);
        let mesh = mesh_wall_particles(&box_mesh(lo, hi), FillSide::Outside, lo, dx, layers);
        let shell: Vec<_> = box_wall_particles(lo, hi, [(false, false); 3], dx, layers)
            .into_iter()
            .filter(|p| p.2 <= 3.0 * dx)
            .collect();
        assert_eq!(mesh.len(), shell.len());
        for (m, s) in mesh.iter().zip(&shell) {
            assert!((m.0 - s.0).length() < 1e-12 && (m.1 - s.1).length() < 1e-9 && (m.2 - s.2).abs() < 1e-12);
        }
    }

    #[test]
    fn an_obstacle_is_filled_inside_to_the_depth_of_its_layers() {
        let (lo, hi, dx) = (DVec3::ZERO, DVec3::splat(0.8), 0.1);
        let pts = mesh_wall_particles(&box_mesh(lo, hi), FillSide::Inside, lo, dx, 2);
        // the 8³ cells inside less the 4³ deeper than two layers
        assert_eq!(pts.len(), 8 * 8 * 8 - 4 * 4 * 4);
        assert!(pts.iter().all(|(p, n, d)| inside(*p, &box_mesh(lo, hi)) && *d <= 0.2 && {
            let q = *p + *n * *d;
            (0..3).any(|a| q[a].abs() < 1e-12 || (q[a] - 0.8).abs() < 1e-12)
        }));
    }
}
