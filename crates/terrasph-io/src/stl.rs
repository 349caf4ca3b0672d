//! Triangle meshes from STL files, binary or ASCII, read with the `stl_io` crate.

use std::path::Path;

use crate::error::OutputError;

/// A triangle: its three vertices `[x, y, z]` \[m, or the file's unit\].
pub type Triangle = [[f64; 3]; 3];

/// The triangles of the STL file at `path` (binary or ASCII), in file order.
///
/// # Errors
/// [`OutputError::Read`] when the file cannot be opened, [`OutputError::Parse`] when it is
/// not an STL file or holds no triangle.
pub fn read_stl(path: &Path) -> Result<Vec<Triangle>, OutputError> {
    let mut file =
        std::fs::File::open(path).map_err(|error| OutputError::Read { path: path.to_path_buf(), error })?;
    let mesh = stl_io::read_stl(&mut file).map_err(|e| OutputError::Parse {
        path: path.to_path_buf(),
        reason: format!("not an STL file (binary or ASCII): {e}"),
    })?;
    let v = |i: usize| mesh.vertices[i].0.map(f64::from);
    let triangles: Vec<Triangle> =
        mesh.faces.iter().map(|f| [v(f.vertices[0]), v(f.vertices[1]), v(f.vertices[2])]).collect();
    if triangles.is_empty() {
        return Err(OutputError::Parse {
            path: path.to_path_buf(),
            reason: "the STL file holds no triangle".into(),
        });
    }
    Ok(triangles)
}

/// Writes `triangles` as a binary STL file (single precision, as the format stores them; the
/// normals from the vertices' winding).
///
/// # Errors
/// The errors of [`crate::atomic_write`] when the file cannot be written.
pub fn write_stl(path: &Path, triangles: &[Triangle]) -> Result<(), OutputError> {
    let f32s = |p: [f64; 3]| p.map(|c| c as f32);
    let tris: Vec<stl_io::Triangle> = triangles
        .iter()
        .map(|t| {
            let (a, b, c) = (t[0], t[1], t[2]);
            let (u, w) = ([b[0] - a[0], b[1] - a[1], b[2] - a[2]], [c[0] - a[0], c[1] - a[1], c[2] - a[2]]);
            let n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt().max(f64::MIN_POSITIVE);
            stl_io::Triangle {
                normal: stl_io::Normal::new(f32s(n.map(|c| c / len))),
                vertices: [a, b, c].map(|p| stl_io::Vertex::new(f32s(p))),
            }
        })
        .collect();
    let mut bytes = Vec::new();
    stl_io::write_stl(&mut bytes, tris.iter()).map_err(|e| OutputError::Parse {
        path: path.to_path_buf(),
        reason: format!("cannot encode STL: {e}"),
    })?;
    crate::atomic_write(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_and_ascii_files_read_and_errors_name_the_file() {
        let dir = std::env::temp_dir().join(format!("terrasph-stl-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let tri: Triangle = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.5, 0.25]];
        let bin = dir.join("t.stl");
        write_stl(&bin, &[tri, [[0.0; 3], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]]).unwrap();
        let back = read_stl(&bin).unwrap();
        assert_eq!((back.len(), back[0]), (2, tri));
        let ascii = dir.join("a.stl");
        std::fs::write(
            &ascii,
            "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 0.5 0.25\n\
             endloop\nendfacet\nendsolid s\n",
        )
        .unwrap();
        assert_eq!(read_stl(&ascii).unwrap(), vec![tri]);
        let missing = read_stl(&dir.join("none.stl")).unwrap_err().to_string();
        assert!(missing.contains("none.stl"), "{missing}");
        std::fs::write(dir.join("junk.stl"), "solid nonsense\nthis is not a facet\n").unwrap();
        let junk = read_stl(&dir.join("junk.stl")).unwrap_err().to_string();
        assert!(junk.contains("junk.stl") && junk.contains("not an STL file"), "{junk}");
    }
}
