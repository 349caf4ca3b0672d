//! Round-trip and robustness tests of the output writers.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use terrasph_io::{
    CsvSeries, Field, FieldData, Formats, Frame, OutputDir, OutputError, atomic_write, read_csv_frame,
    read_pvd, read_vtu_points, write_json,
};

/// A fresh, unique, empty folder under the system temp dir.
pub(crate) fn scratch(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().as_nanos();
    let dir = std::env::temp_dir().join(format!(
        "terrasph-io-{name}-{}-{nanos}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// A 2D frame of 5 particles with awkward numbers.
pub(crate) fn frame_2d(index: usize, time: f64, stress: bool) -> Frame {
    let n = 5;
    let x = |i: usize, k: f64| (i as f64 + 0.1) * k / 3.0;
    let mut fields = vec![
        Field::new(
            "velocity",
            "m/s",
            FieldData::Vector((0..n).map(|i| [x(i, -1.7), x(i, 1e-9), 0.0]).collect()),
        ),
        Field::new("density", "kg/m^3", FieldData::Scalar((0..n).map(|i| 1000.0 + x(i, 0.37)).collect())),
        Field::new("pressure", "Pa", FieldData::Scalar((0..n).map(|i| x(i, 1.234e5) - 1e-300).collect())),
    ];
    if stress {
        fields.push(Field::new(
            "stress",
            "Pa",
            FieldData::SymTensor(
                (0..n).map(|i| [x(i, 1.0), x(i, 2.0), x(i, 3.0), x(i, 4.0), x(i, 5.0), x(i, 6.0)]).collect(),
            ),
        ));
    }
    Frame {
        index,
        step: 34 * index as u64,
        time,
        dim: 2,
        ids: (0..n as u64).map(|i| 100 + i).collect(),
        phase: vec![0, 0, 1, 2, 0],
        phase_names: vec!["water".into(), "soil".into(), "wall".into()],
        positions: (0..n).map(|i| [x(i, 0.01), x(i, 0.02) + 1e-17, 0.0]).collect(),
        fields,
    }
}

pub(crate) fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn vtu_round_trip_is_bit_exact() {
    let dir = scratch("vtu");
    let mut out = OutputDir::create(&dir, Formats::default()).unwrap();
    let f = frame_2d(12, 0.12, true);
    out.write_frame(&f).unwrap();

    let (points, arrays) = read_vtu_points(&dir.join("vtu/frame_000012.vtu")).unwrap();
    assert_eq!(points.len(), 5);
    for (p, q) in points.iter().zip(&f.positions) {
        assert_eq!(bits(p), bits(q));
    }
    let names: Vec<&str> = arrays.iter().map(|a| a.0.as_str()).collect();
    assert_eq!(names, ["id", "phase", "velocity", "density", "pressure", "stress"]);
    let comps: Vec<usize> = arrays.iter().map(|a| a.1).collect();
    assert_eq!(comps, [1, 1, 3, 1, 1, 6]);
    let ids: Vec<f64> = f.ids.iter().map(|&i| i as f64).collect();
    assert_eq!(arrays[0].2, ids);
    assert_eq!(arrays[1].2, [0.0, 0.0, 1.0, 2.0, 0.0]);
    for (field, (_, _, values)) in f.fields.iter().zip(&arrays[2..]) {
        let expected: Vec<f64> = match &field.data {
            FieldData::Scalar(v) => v.clone(),
            FieldData::Vector(v) => v.iter().flatten().copied().collect(),
            FieldData::SymTensor(v) => v.iter().flatten().copied().collect(),
            FieldData::Int(v) => v.iter().map(|&i| i as f64).collect(),
        };
        assert_eq!(bits(values), bits(&expected), "field {}", field.name);
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// Parses `key="value"` out of one tag.
fn attr<'a>(tag: &'a str, key: &str) -> &'a str {
    let start = tag.find(&format!(" {key}=\"")).unwrap() + key.len() + 3;
    &tag[start..start + tag[start..].find('"').unwrap()]
}

#[test]
fn vtu_is_well_formed() {
    let dir = scratch("wellformed");
    let mut out = OutputDir::create(&dir, Formats { vtu: true, csv: false }).unwrap();
    let f = frame_2d(3, 1.5, true);
    out.write_frame(&f).unwrap();
    let bytes = fs::read(dir.join("vtu/frame_000003.vtu")).unwrap();
    let marker = b"<AppendedData encoding=\"raw\">";
    let app = bytes.windows(marker.len()).position(|w| w == marker).unwrap();
    let xml = std::str::from_utf8(&bytes[..app]).unwrap();

    assert!(xml.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\""));
    assert!(xml.contains("byte_order=\"LittleEndian\""));
    assert!(xml.contains("header_type=\"UInt64\""));
    assert!(xml.contains("<Piece NumberOfPoints=\"5\" NumberOfCells=\"5\">"));
    for tag in ["UnstructuredGrid", "Piece", "Points", "Cells", "PointData", "FieldData"] {
        assert_eq!(xml.matches(&format!("<{tag}")).count(), 1, "{tag}");
        assert_eq!(xml.matches(&format!("</{tag}>")).count(), 1, "{tag}");
    }
    assert!(bytes.ends_with(b"\n  </AppendedData>\n</VTKFile>\n"));

    // Offsets: the blocks follow each other without gaps, and each block's
    // UInt64 byte count matches its declared type and size.
    let data_start =
        app + marker.len() + bytes[app + marker.len()..].iter().position(|&b| b == b'_').unwrap() + 1;
    let data_end = bytes.len() - b"\n  </AppendedData>\n</VTKFile>\n".len();
    let data = &bytes[data_start..data_end];
    let mut expected_offset = 0usize;
    let tags: Vec<&str> = xml.split("<DataArray").skip(1).collect();
    let appended: Vec<&str> = tags.iter().copied().filter(|t| t.contains("format=\"appended\"")).collect();
    assert_eq!(appended.len(), 4 + 2 + 4); // points, 3 cell arrays, id, phase, 4 fields
    for tag in appended {
        let offset: usize = attr(tag, "offset").parse().unwrap();
        assert_eq!(offset, expected_offset, "{tag}");
        let size = match attr(tag, "type") {
            "Float64" | "Int64" => 8,
            "Int32" => 4,
            "UInt8" => 1,
            t => panic!("unexpected type {t}"),
        };
        let comps: usize = attr(tag, "NumberOfComponents").parse().unwrap();
        let len = u64::from_le_bytes(data[offset..offset + 8].try_into().unwrap()) as usize;
        assert_eq!(len, 5 * comps * size, "{tag}");
        expected_offset = offset + 8 + len;
    }
    assert_eq!(expected_offset, data.len());
    // Cells: connectivity 0..n, offsets 1..=n, types all VTK_VERTEX.
    let types_tag = tags.iter().find(|t| t.contains("Name=\"types\"")).unwrap();
    let off: usize = attr(types_tag, "offset").parse().unwrap();
    assert_eq!(&data[off + 8..off + 13], &[1u8; 5]);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn csv_header_names_and_values() {
    let dir = scratch("csv");
    let mut out = OutputDir::create(&dir, Formats { vtu: false, csv: true }).unwrap();
    let plain = frame_2d(0, 0.0, false);
    out.write_frame(&plain).unwrap();
    let (header, rows) = read_csv_frame(&dir.join("csv/frame_000000.csv")).unwrap();
    assert_eq!(header.join(","), "id,phase,x,y,vx,vy,rho,p");
    assert_eq!(rows.len(), 5);

    let f = frame_2d(12, 0.12, true);
    out.write_frame(&f).unwrap();
    let path = dir.join("csv/frame_000012.csv");
    let text = fs::read_to_string(&path).unwrap();
    let first = text.lines().next().unwrap();
    assert_eq!(
        first,
        "# terrasph frame 12, step 408, t = 0.1200000 s; units: id [-], phase [name], x [m], y [m], \
         vx [m/s], vy [m/s], rho [kg/m^3], p [Pa], sxx [Pa], syy [Pa], szz [Pa], sxy [Pa]"
    );
    let (header, rows) = read_csv_frame(&path).unwrap();
    assert_eq!(header.join(","), "id,phase,x,y,vx,vy,rho,p,sxx,syy,szz,sxy");
    let phases: Vec<&str> = rows.iter().map(|r| r[1].as_str()).collect();
    assert_eq!(phases, ["water", "water", "soil", "wall", "water"]);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row[0].parse::<u64>().unwrap(), f.ids[i]);
        let nums: Vec<f64> = row[2..].iter().map(|s| s.parse().unwrap()).collect();
        let (FieldData::Vector(v), FieldData::Scalar(rho), FieldData::Scalar(p), FieldData::SymTensor(s)) =
            (&f.fields[0].data, &f.fields[1].data, &f.fields[2].data, &f.fields[3].data)
        else {
            unreachable!()
        };
        let p0 = f.positions[i];
        let expected = [p0[0], p0[1], v[i][0], v[i][1], rho[i], p[i], s[i][0], s[i][1], s[i][2], s[i][3]];
        assert_eq!(bits(&nums), bits(&expected), "row {i}");
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn csv_columns_in_3d_and_custom_names() {
    let dir = scratch("csv3d");
    let mut f = frame_2d(1, 2.0, true);
    f.dim = 3;
    f.fields.push(Field::new("accel", "m/s^2", FieldData::Vector(vec![[1.0, 2.0, 3.0]; 5])));
    f.fields.push(Field::new("strain", "", FieldData::SymTensor(vec![[0.5; 6]; 5])));
    f.fields.push(Field::new("neighbours", "", FieldData::Int(vec![7; 5])));
    let mut out = OutputDir::create(&dir, Formats::default()).unwrap();
    out.write_frame(&f).unwrap();
    let (header, rows) = read_csv_frame(&dir.join("csv/frame_000001.csv")).unwrap();
    assert_eq!(
        header.join(","),
        "id,phase,x,y,z,vx,vy,vz,rho,p,sxx,syy,szz,sxy,syz,sxz,accel_x,accel_y,accel_z,\
         strain_xx,strain_yy,strain_zz,strain_xy,strain_yz,strain_xz,neighbours"
    );
    assert_eq!(rows[0].last().unwrap(), "7");
    let (_, arrays) = read_vtu_points(&dir.join("vtu/frame_000001.vtu")).unwrap();
    let nb = arrays.iter().find(|a| a.0 == "neighbours").unwrap();
    assert_eq!((nb.1, nb.2.clone()), (1, vec![7.0; 5]));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn series_pvd_and_frames_csv_list_all_frames() {
    let dir = scratch("series");
    let mut out = OutputDir::create(&dir, Formats::default()).unwrap();
    let times = [0.0, 0.1, 0.2 + 1e-12, 1.0 / 3.0];
    for (i, &t) in times.iter().enumerate() {
        out.write_frame(&frame_2d(i, t, false)).unwrap();
    }
    assert_eq!(out.frame_count(), 4);
    let pvd = read_pvd(&dir.join("series.pvd")).unwrap();
    assert_eq!(pvd.len(), 4);
    for (i, (t, file)) in pvd.iter().enumerate() {
        assert_eq!(t.to_bits(), times[i].to_bits());
        assert_eq!(file, &format!("vtu/frame_{i:06}.vtu"));
        assert!(dir.join(file).is_file());
    }
    let (header, rows) = read_csv_frame(&dir.join("frames.csv")).unwrap();
    assert_eq!(header.join(","), "frame,step,t,vtu,csv");
    assert_eq!(rows.len(), 4);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row[0], i.to_string());
        assert_eq!(row[1], (34 * i).to_string());
        assert_eq!(row[2].parse::<f64>().unwrap().to_bits(), times[i].to_bits());
        assert_eq!(row[3], format!("vtu/frame_{i:06}.vtu"));
        assert_eq!(row[4], format!("csv/frame_{i:06}.csv"));
    }
    // No temporary files are left behind.
    for sub in [".", "vtu", "csv"] {
        for e in fs::read_dir(dir.join(sub)).unwrap() {
            let name = e.unwrap().file_name().into_string().unwrap();
            assert!(!name.ends_with(".tmp"), "{name}");
        }
    }
    fs::remove_dir_all(&dir).unwrap();
}

fn assert_mentions(err: &OutputError, path: &Path) {
    let msg = err.to_string();
    assert!(msg.contains(&path.display().to_string()), "{msg}");
}

#[test]
fn unwritable_folder_is_an_error_naming_the_path() {
    let dir = scratch("unwritable");
    let file = dir.join("regular-file");
    fs::write(&file, b"x").unwrap();
    let bad = file.join("sub");
    let err = OutputDir::create(&bad, Formats::default()).unwrap_err();
    assert!(matches!(err, OutputError::CreateDir { .. }), "{err:?}");
    assert!(err.to_string().starts_with("cannot create output folder "), "{err}");
    assert_mentions(&err, &bad);

    let target = bad.join("summary.json");
    let err = write_json(&target, &serde_json::json!({"a": 1})).unwrap_err();
    assert!(err.to_string().starts_with("cannot write "), "{err}");
    assert_mentions(&err, &target);

    let err = CsvSeries::create(&target, &[("t", "s")]).unwrap_err();
    assert_mentions(&err, &file);

    let err = read_vtu_points(&bad).unwrap_err();
    assert_mentions(&err, &bad);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn inconsistent_frame_is_rejected_without_files() {
    let dir = scratch("invalid");
    let mut out = OutputDir::create(&dir, Formats::default()).unwrap();
    let mut f = frame_2d(0, 0.0, false);
    f.fields[1].data = FieldData::Scalar(vec![1.0; 4]);
    let err = out.write_frame(&f).unwrap_err();
    assert!(err.to_string().contains("\"density\" has 4 values"), "{err}");
    let mut g = frame_2d(0, 0.0, false);
    g.phase[2] = 9;
    assert!(out.write_frame(&g).is_err());
    let mut h = frame_2d(0, 0.0, false);
    h.fields.push(Field::new("rho", "kg/m^3", FieldData::Scalar(vec![0.0; 5])));
    assert!(out.write_frame(&h).unwrap_err().to_string().contains("\"rho\""));
    assert!(!dir.join("frames.csv").exists());
    assert_eq!(out.frame_count(), 0);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn create_clears_old_run_but_nothing_else() {
    let dir = scratch("rerun");
    {
        let mut out = OutputDir::create(&dir, Formats::default()).unwrap();
        for i in 0..3 {
            out.write_frame(&frame_2d(i, i as f64, false)).unwrap();
        }
    }
    fs::write(dir.join("notes.txt"), b"keep me").unwrap();
    fs::write(dir.join("vtu/my_mesh.vtu"), b"keep me too").unwrap();
    fs::write(dir.join("vtu/frame_000099.vtu.tmp"), b"stale").unwrap();

    let mut out = OutputDir::create(&dir, Formats::default()).unwrap();
    assert!(!dir.join("frames.csv").exists());
    assert!(!dir.join("series.pvd").exists());
    for i in 0..3 {
        assert!(!dir.join(format!("vtu/frame_{i:06}.vtu")).exists());
        assert!(!dir.join(format!("csv/frame_{i:06}.csv")).exists());
    }
    assert!(!dir.join("vtu/frame_000099.vtu.tmp").exists());
    assert_eq!(fs::read(dir.join("notes.txt")).unwrap(), b"keep me");
    assert_eq!(fs::read(dir.join("vtu/my_mesh.vtu")).unwrap(), b"keep me too");
    assert!(dir.join("csv").is_dir());

    out.write_frame(&frame_2d(0, 5.0, false)).unwrap();
    assert_eq!(read_pvd(&dir.join("series.pvd")).unwrap(), [(5.0, "vtu/frame_000000.vtu".to_string())]);
    assert_eq!(read_csv_frame(&dir.join("frames.csv")).unwrap().1.len(), 1);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn csv_series_writes_units_header_and_rows() {
    let dir = scratch("probe");
    let path = dir.join("probes/gauge.csv");
    {
        let mut s = CsvSeries::create(&path, &[("t", "s"), ("h", "m"), ("n", "")]).unwrap();
        s.push(&[0.0, 0.25, 3.0]).unwrap();
        s.flush().unwrap();
        let text = fs::read_to_string(&path).unwrap();
        assert_eq!(text, "# units: t [s], h [m], n [-]\nt,h,n\n0,0.25,3\n");
        assert!(s.push(&[1.0]).is_err());
        s.push(&[0.1, 1.0 / 3.0, 1e-30]).unwrap();
        assert_eq!(s.rows(), 2);
    } // drop flushes
    let (header, rows) = read_csv_frame(&path).unwrap();
    assert_eq!(header, ["t", "h", "n"]);
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[1][1].parse::<f64>().unwrap().to_bits(), (1.0f64 / 3.0).to_bits());
    assert_eq!(rows[1][2].parse::<f64>().unwrap(), 1e-30);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn atomic_write_and_json() {
    let dir = scratch("atomic");
    let p = dir.join("a.bin");
    atomic_write(&p, b"first").unwrap();
    atomic_write(&p, b"second").unwrap();
    assert_eq!(fs::read(&p).unwrap(), b"second");
    assert!(!dir.join("a.bin.tmp").exists());

    let j = dir.join("summary.json");
    write_json(&j, &serde_json::json!({"steps": 10, "t_end": 0.5})).unwrap();
    let v: serde_json::Value = serde_json::from_str(&fs::read_to_string(&j).unwrap()).unwrap();
    assert_eq!(v["steps"], 10);
    assert!(fs::read_to_string(&j).unwrap().contains("\n  \"steps\""));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn empty_frame_is_written_and_read() {
    let dir = scratch("empty");
    let mut out = OutputDir::create(&dir, Formats::default()).unwrap();
    let f = Frame {
        dim: 3,
        phase_names: vec!["water".into()],
        fields: vec![Field::new("velocity", "m/s", FieldData::Vector(vec![]))],
        ..Frame::default()
    };
    out.write_frame(&f).unwrap();
    let (points, arrays) = read_vtu_points(&dir.join("vtu/frame_000000.vtu")).unwrap();
    assert!(points.is_empty());
    assert_eq!(arrays.len(), 3);
    let (header, rows) = read_csv_frame(&dir.join("csv/frame_000000.csv")).unwrap();
    assert_eq!(header.join(","), "id,phase,x,y,z,vx,vy,vz");
    assert!(rows.is_empty());
    fs::remove_dir_all(&dir).unwrap();
}
