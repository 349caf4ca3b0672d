//! Triangle meshes of 3D walls (`WallSurface::Mesh`): read from their STL file, scaled and
//! moved; whether they are closed; their bounds and area.

use std::collections::HashMap;
use std::path::Path;

use super::solids::Point3;

/// A triangle's three vertices, m.
pub type Triangle3 = [Point3; 3];

/// The triangles of the STL file `file`, each vertex `scale · v + offset` \[m\].
///
/// # Errors
/// The file's read or parse error as text (it names the file).
pub fn load_mesh(file: &Path, scale: f64, offset: Point3) -> Result<Vec<Triangle3>, String> {
    let raw = terrasph_io::read_stl(file).map_err(|e| e.to_string())?;
    Ok(raw.into_iter().map(|t| t.map(|v| std::array::from_fn(|a| scale * v[a] + offset[a]))).collect())
}

/// An edge that does not belong to exactly two triangles (with the count of those it belongs
/// to), or `None` when the mesh is closed. Vertices are matched exactly, as STL writers repeat
/// them.
pub fn open_edge(triangles: &[Triangle3]) -> Option<(Point3, Point3, usize)> {
    let key = |p: Point3| p.map(f64::to_bits);
    let mut count: HashMap<([u64; 3], [u64; 3]), (usize, Point3, Point3)> = HashMap::new();
    for t in triangles {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            let (ka, kb) = (key(a), key(b));
            let k = if ka <= kb { (ka, kb) } else { (kb, ka) };
            count.entry(k).or_insert((0, a, b)).0 += 1;
        }
    }
    let mut open: Vec<_> = count.into_iter().filter(|(_, (n, ..))| *n != 2).collect();
    open.sort_by_key(|(k, _)| *k);
    open.first().map(|(_, (n, a, b))| (*a, *b, *n))
}

/// The bounding box `(min, max)` of the triangles, m.
pub fn mesh_bounds(triangles: &[Triangle3]) -> (Point3, Point3) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in triangles.iter().flatten() {
        for a in 0..3 {
            lo[a] = lo[a].min(v[a]);
            hi[a] = hi[a].max(v[a]);
        }
    }
    (lo, hi)
}

/// The total area of the triangles, m².
pub fn mesh_area(triangles: &[Triangle3]) -> f64 {
    triangles
        .iter()
        .map(|[a, b, c]| {
            let (u, w) = ([b[0] - a[0], b[1] - a[1], b[2] - a[2]], [c[0] - a[0], c[1] - a[1], c[2] - a[2]]);
            let n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
            0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closed tetrahedron.
    fn tetra() -> Vec<Triangle3> {
        let (o, x, y, z) = ([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
        vec![[o, y, x], [o, x, z], [o, z, y], [x, y, z]]
    }

    #[test]
    fn a_tetrahedron_is_closed_and_measured() {
        assert_eq!(open_edge(&tetra()), None);
        let mut cut = tetra();
        cut.pop();
        let (a, b, n) = open_edge(&cut).unwrap();
        assert_eq!(n, 1);
        assert!(a != b);
        assert_eq!(mesh_bounds(&tetra()), ([0.0; 3], [1.0; 3]));
        assert!((mesh_area(&tetra()) - (1.5 + 0.75f64.sqrt())).abs() < 1e-12);
    }
}
