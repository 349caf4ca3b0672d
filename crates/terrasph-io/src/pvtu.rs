//! Parallel VTU (`.pvtu`): one frame of a decomposed run as one piece per rank.
//!
//! Each rank writes the particles it owns as an ordinary `.vtu` ([`PieceDir::write`],
//! `vtu/frame_000012_r1.vtu` for rank 1), and rank 0, once every piece is written, the
//! `vtu/frame_000012.pvtu` that lists them (a `PUnstructuredGrid` with the pieces' point
//! arrays, their names, types and components, and one `<Piece Source=…>` per rank).
//! ParaView opens the `.pvtu` (or `series.pvd`, which lists it) as one data set.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use crate::vtu::{attr, point_arrays, push_time_value, read_vtu_points, tags, xml_attr};
use crate::{FieldData, Frame, OutputError, atomic_write};

/// The file name (in `vtu/`) of rank `rank`'s piece of frame `index`.
pub fn piece_file(index: usize, rank: usize) -> String {
    format!("frame_{index:06}_r{rank}.vtu")
}

/// The `vtu/` folder of a run's output, into which one rank of a decomposed run writes its
/// piece of each frame ([`crate::OutputDir::write_parallel_frame`] writes the `.pvtu` on
/// rank 0).
#[derive(Debug, Clone)]
pub struct PieceDir {
    vtu: PathBuf,
}

impl PieceDir {
    /// The pieces of the output folder `root` (they go to `root/vtu/`, created if missing).
    pub fn new(root: &Path) -> PieceDir {
        PieceDir { vtu: root.join("vtu") }
    }

    /// The path of rank `rank`'s piece of frame `index`.
    pub fn path(&self, index: usize, rank: usize) -> PathBuf {
        self.vtu.join(piece_file(index, rank))
    }

    /// Writes `frame` (this rank's particles) as rank `rank`'s piece of frame `frame.index`,
    /// atomically.
    pub fn write(&self, frame: &Frame, rank: usize) -> Result<(), OutputError> {
        fs::create_dir_all(&self.vtu)
            .map_err(|error| OutputError::CreateDir { path: self.vtu.clone(), error })?;
        crate::write_vtu(&self.path(frame.index, rank), frame)
    }
}

/// Writes the `.pvtu` at `path` (atomically) over the pieces `sources` (file names relative
/// to the `.pvtu`'s folder); `frame` is one of the pieces (any rank's: they have the same
/// arrays), for the array names, types and components and the frame's time.
pub fn write_pvtu(path: &Path, frame: &Frame, sources: &[String]) -> Result<(), OutputError> {
    let mut xml = String::from("<?xml version=\"1.0\"?>\n");
    xml.push_str("<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n");
    let _ = writeln!(
        xml,
        "  <!-- terrasph frame {}, step {}, one piece per rank ({} ranks) -->",
        frame.index,
        frame.step,
        sources.len()
    );
    xml.push_str("  <PUnstructuredGrid GhostLevel=\"0\">\n");
    push_time_value(&mut xml, frame.time);
    let vectors = match frame.field("velocity") {
        Some(f) if matches!(f.data, FieldData::Vector(_)) => " Vectors=\"velocity\"",
        _ => "",
    };
    let _ = writeln!(xml, "    <PPointData{vectors}>");
    for (name, ty, comps) in point_arrays(frame) {
        let _ = writeln!(
            xml,
            "      <PDataArray type=\"{ty}\" Name=\"{}\" NumberOfComponents=\"{comps}\"/>",
            xml_attr(name)
        );
    }
    xml.push_str("    </PPointData>\n");
    xml.push_str("    <PPoints>\n      <PDataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\"/>\n    </PPoints>\n");
    for s in sources {
        let _ = writeln!(xml, "    <Piece Source=\"{}\"/>", xml_attr(s));
    }
    xml.push_str("  </PUnstructuredGrid>\n</VTKFile>\n");
    atomic_write(path, xml.as_bytes())
}

/// The pieces a `.pvtu` lists, as paths (relative to the `.pvtu`'s folder resolved).
pub fn pvtu_pieces(path: &Path) -> Result<Vec<PathBuf>, OutputError> {
    let text =
        fs::read_to_string(path).map_err(|error| OutputError::Read { path: path.to_path_buf(), error })?;
    let parse = |reason: String| OutputError::Parse { path: path.to_path_buf(), reason };
    let tags = tags(&text);
    match tags.iter().find(|t| t.0 == "VTKFile").and_then(|t| attr(t.1, "type")) {
        Some(t) if t == "PUnstructuredGrid" => {}
        t => return Err(parse(format!("VTKFile type is {t:?}, expected \"PUnstructuredGrid\""))),
    }
    let folder = path.parent().unwrap_or(Path::new("."));
    let pieces: Vec<PathBuf> = tags
        .iter()
        .filter(|t| t.0 == "Piece")
        .map(|t| {
            attr(t.1, "Source").map(|s| folder.join(s)).ok_or_else(|| parse("a Piece without Source".into()))
        })
        .collect::<Result<_, _>>()?;
    if pieces.is_empty() {
        return Err(parse("no <Piece> element".into()));
    }
    Ok(pieces)
}

/// Reads a `.pvtu` written by [`write_pvtu`]: the points and point arrays of its pieces,
/// one after the other in piece order (each as [`read_vtu_points`] returns them).
#[allow(clippy::type_complexity)]
pub fn read_pvtu_points(path: &Path) -> Result<(Vec<[f64; 3]>, Vec<(String, usize, Vec<f64>)>), OutputError> {
    let mut points = Vec::new();
    let mut arrays: Vec<(String, usize, Vec<f64>)> = Vec::new();
    for (k, piece) in pvtu_pieces(path)?.iter().enumerate() {
        let (p, a) = read_vtu_points(piece)?;
        points.extend(p);
        if k == 0 {
            arrays = a;
            continue;
        }
        let names =
            |v: &[(String, usize, Vec<f64>)]| v.iter().map(|x| (x.0.clone(), x.1)).collect::<Vec<_>>();
        if names(&a) != names(&arrays) {
            return Err(OutputError::Parse {
                path: piece.clone(),
                reason: format!("its arrays differ from those of the first piece of {}", path.display()),
            });
        }
        for (into, (_, _, values)) in arrays.iter_mut().zip(a) {
            into.2.extend(values);
        }
    }
    Ok((points, arrays))
}

/// Reads a VTU frame back whichever way it was written: a `.pvtu` with [`read_pvtu_points`],
/// anything else with [`read_vtu_points`].
#[allow(clippy::type_complexity)]
pub fn read_frame_points(
    path: &Path,
) -> Result<(Vec<[f64; 3]>, Vec<(String, usize, Vec<f64>)>), OutputError> {
    if path.extension().is_some_and(|e| e == "pvtu") { read_pvtu_points(path) } else { read_vtu_points(path) }
}
