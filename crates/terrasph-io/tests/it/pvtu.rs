//! A decomposed run's VTU frame: one piece per rank and a `.pvtu` over them.

use std::fs;

use super::output::{bits, frame_2d, scratch};
use terrasph_io::{
    Field, FieldData, Formats, Frame, OutputDir, OutputError, PieceDir, read_csv_frame, read_pvd,
    read_pvtu_points, read_vtu_points, write_csv_frame, write_vtu,
};

/// Particles `range` of `f`, as one rank's piece.
fn part(f: &Frame, range: std::ops::Range<usize>) -> Frame {
    let fields = f
        .fields
        .iter()
        .map(|x| {
            let data = match &x.data {
                FieldData::Scalar(v) => FieldData::Scalar(v[range.clone()].to_vec()),
                FieldData::Vector(v) => FieldData::Vector(v[range.clone()].to_vec()),
                FieldData::SymTensor(v) => FieldData::SymTensor(v[range.clone()].to_vec()),
                FieldData::Int(v) => FieldData::Int(v[range.clone()].to_vec()),
            };
            Field::new(x.name.clone(), x.unit.clone(), data)
        })
        .collect();
    Frame {
        ids: f.ids[range.clone()].to_vec(),
        phase: f.phase[range.clone()].to_vec(),
        positions: f.positions[range].to_vec(),
        fields,
        phase_names: f.phase_names.clone(),
        ..*f
    }
}

/// Two pieces and the `.pvtu` read back as the whole frame bit for bit (pieces in rank
/// order); the CSV frame is the whole one; `series.pvd` and `frames.csv` list the `.pvtu`.
#[test]
fn a_parallel_frame_reads_back_as_the_whole_frame_and_is_listed() {
    let dir = scratch("pvtu");
    let mut out = OutputDir::create(&dir, Formats::default()).unwrap();
    let whole = frame_2d(3, 0.3, true);
    let (p0, p1) = (part(&whole, 0..2), part(&whole, 2..5));
    out.pieces().write(&p0, 0).unwrap();
    PieceDir::new(&dir).write(&p1, 1).unwrap();
    out.write_parallel_frame(&p0, 2, Some(&whole)).unwrap();

    write_vtu(&dir.join("whole.vtu"), &whole).unwrap();
    let (pw, aw) = read_vtu_points(&dir.join("whole.vtu")).unwrap();
    let (pp, ap) = read_pvtu_points(&dir.join("vtu/frame_000003.pvtu")).unwrap();
    assert_eq!(
        pw.iter().map(|p| bits(p)).collect::<Vec<_>>(),
        pp.iter().map(|p| bits(p)).collect::<Vec<_>>()
    );
    assert_eq!(aw.len(), ap.len());
    for (w, p) in aw.iter().zip(&ap) {
        assert_eq!((&w.0, w.1), (&p.0, p.1));
        assert_eq!(bits(&w.2), bits(&p.2), "array {}", w.0);
    }
    let xml = fs::read_to_string(dir.join("vtu/frame_000003.pvtu")).unwrap();
    for want in [
        "<VTKFile type=\"PUnstructuredGrid\"",
        "<PDataArray type=\"Int64\" Name=\"id\" NumberOfComponents=\"1\"/>",
        "<PDataArray type=\"Float64\" Name=\"stress\" NumberOfComponents=\"6\"/>",
        "<Piece Source=\"frame_000003_r0.vtu\"/>\n    <Piece Source=\"frame_000003_r1.vtu\"/>",
    ] {
        assert!(xml.contains(want), "{want} not in\n{xml}");
    }
    write_csv_frame(&dir.join("whole.csv"), &whole).unwrap();
    assert_eq!(fs::read(dir.join("csv/frame_000003.csv")).unwrap(), fs::read(dir.join("whole.csv")).unwrap());
    assert_eq!(read_pvd(&dir.join("series.pvd")).unwrap(), [(0.3, "vtu/frame_000003.pvtu".to_string())]);
    let (_, rows) = read_csv_frame(&dir.join("frames.csv")).unwrap();
    assert_eq!(rows, [["3", "102", "0.3", "vtu/frame_000003.pvtu", "csv/frame_000003.csv"]]);
    fs::remove_dir_all(&dir).unwrap();
}

/// Without the gathered frame a CSV frame cannot be written: an error, nothing listed. A
/// resume refuses a listed `.pvtu` whose piece is gone, naming both; a new run clears the
/// `.pvtu`s and pieces of the old one.
#[test]
fn a_parallel_frame_without_its_parts_is_refused_and_a_new_run_clears_them() {
    let dir = scratch("pvtu-missing");
    let mut out = OutputDir::create(&dir, Formats::default()).unwrap();
    let whole = frame_2d(0, 0.0, false);
    let (p0, p1) = (part(&whole, 0..3), part(&whole, 3..5));
    out.pieces().write(&p0, 0).unwrap();
    out.pieces().write(&p1, 1).unwrap();
    let e = out.write_parallel_frame(&p0, 2, None).unwrap_err();
    assert!(matches!(e, OutputError::Invalid { .. }), "{e}");
    assert!(e.to_string().contains("needs every rank's particles"), "{e}");
    assert!(!dir.join("frames.csv").exists(), "nothing listed");
    out.write_parallel_frame(&p0, 2, Some(&whole)).unwrap();

    let piece = dir.join("vtu/frame_000000_r1.vtu");
    fs::remove_file(&piece).unwrap();
    let e = OutputDir::resume(&dir, Formats::default(), 1).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "cannot parse {}: frame 0 lists vtu/frame_000000.pvtu, whose piece {} is missing",
            dir.join("frames.csv").display(),
            piece.display()
        )
    );
    OutputDir::create(&dir, Formats::default()).unwrap();
    for f in ["vtu/frame_000000.pvtu", "vtu/frame_000000_r0.vtu", "csv/frame_000000.csv"] {
        assert!(!dir.join(f).exists(), "{f} cleared");
    }
    fs::remove_dir_all(&dir).unwrap();
}
