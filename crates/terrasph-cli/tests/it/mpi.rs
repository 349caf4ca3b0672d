//! `mpirun -n 2 terrasph run …` (the `mpi` feature, the MPI issue): two ranks (four in blocks
//! for the dam break) write the
//! CSV frames of one process byte for byte and its VTU frames as one piece per rank (a
//! `.pvtu` over them) holding the same particles bit for bit (water and walls in 2D and 3D,
//! dry and saturated soil, the heat plugin), and its probe series (bit for bit but the sums
//! over particles). Needs Open
//! MPI (`.ci/run` installs it; README, "Runs over MPI"); without the feature only the refusal
//! of a launch under MPI is tested.

#[cfg(feature = "mpi")]
use super::cli::terrasph;
use super::cli::{assert_exit, assets, stderr, temp_dir};
#[cfg(feature = "mpi")]
use std::path::Path;
use std::process::Command;
#[cfg(feature = "mpi")]
use std::process::Output;

/// The scene arguments of a short run of `file` with `sets`.
fn scene(file: &str, sets: &[&str]) -> Vec<String> {
    let mut a = vec![assets().join(file).display().to_string()];
    for s in sets {
        a.extend(["--set".to_string(), s.to_string()]);
    }
    a
}

/// `mpirun -n <ranks> terrasph <args>` as CI runs it in a container.
#[cfg(feature = "mpi")]
fn mpirun(ranks: usize, args: &[String]) -> Output {
    let out = Command::new("mpirun")
        .args(["--allow-run-as-root", "--oversubscribe", "-n", &ranks.to_string()])
        .arg(env!("CARGO_BIN_EXE_terrasph"))
        .args(args)
        .env("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
        .env_remove("RUST_LOG")
        .env_remove("RAYON_NUM_THREADS")
        .output()
        .expect("cannot start mpirun (install Open MPI: README, \"Runs over MPI\")");
    assert!(!stderr(&out).contains("panicked"), "a rank panicked:\n{}", stderr(&out));
    out
}

/// A VTU frame's particles (from a `.vtu`, or the pieces a `.pvtu` lists), each as its row
/// of bits (id, position, every array's values), sorted by id.
#[cfg(feature = "mpi")]
fn vtu_rows(path: &Path) -> Vec<Vec<u64>> {
    let (points, arrays) = terrasph_io::read_frame_points(path).unwrap();
    let id = &arrays.iter().find(|a| a.0 == "id").expect("an id array").2;
    let mut rows: Vec<Vec<u64>> = (0..points.len())
        .map(|i| {
            let mut r: Vec<u64> = points[i].iter().map(|x| x.to_bits()).collect();
            r.insert(0, id[i] as u64);
            arrays.iter().for_each(|(_, k, v)| r.extend(v[i * k..(i + 1) * k].iter().map(|x| x.to_bits())));
            r
        })
        .collect();
    rows.sort_unstable_by_key(|r| r[0]);
    rows
}

/// Every frame of the one-process run `a` is in `b`: each `csv/` file with the same bytes,
/// and each `vtu/frame_N.vtu` either with the same bytes or, where `b` ran over ranks, as a
/// `frame_N.pvtu` whose pieces hold the same particles bit for bit. How many frame files.
#[cfg(feature = "mpi")]
fn same_frames(a: &Path, b: &Path) -> usize {
    let mut n = 0;
    for sub in ["csv", "vtu"] {
        let mut names: Vec<_> =
            std::fs::read_dir(a.join(sub)).unwrap().map(|e| e.unwrap().file_name()).collect();
        names.sort();
        for f in names {
            let x = std::fs::read(a.join(sub).join(&f)).unwrap();
            let pvtu = b.join(sub).join(&f).with_extension("pvtu");
            if sub == "vtu" && !b.join(sub).join(&f).exists() && pvtu.is_file() {
                assert!(
                    vtu_rows(&a.join(sub).join(&f)) == vtu_rows(&pvtu),
                    "{pvtu:?}: the ranks' pieces differ from one process's {f:?}"
                );
            } else {
                let y = std::fs::read(b.join(sub).join(&f));
                assert!(y.is_ok_and(|y| y == x), "{sub}/{f:?} differs between one process and two ranks");
            }
            n += 1;
        }
    }
    n
}

/// `probes.csv` of `a` and `b`: the same header and rows, every column bit for bit but the
/// columns named in `sums` (sums over particles, added rank by rank), within 1e-12 of the
/// column's largest magnitude; how many rows.
#[cfg(feature = "mpi")]
fn same_probes(a: &Path, b: &Path, sums: &[&str]) -> usize {
    let read = |d: &Path| std::fs::read_to_string(d.join("probes.csv")).unwrap();
    let (x, y) = (read(a), read(b));
    let (mut xl, mut yl) =
        (x.lines().filter(|l| !l.starts_with('#')), y.lines().filter(|l| !l.starts_with('#')));
    let header = xl.next().unwrap();
    assert_eq!(yl.next(), Some(header), "probes.csv header");
    let cols: Vec<&str> = header.split(',').collect();
    let rows = |l: &mut dyn Iterator<Item = &str>| -> Vec<Vec<f64>> {
        l.map(|r| r.split(',').map(|v| v.parse().unwrap()).collect()).collect()
    };
    let (rx, ry) = (rows(&mut xl), rows(&mut yl));
    assert_eq!(rx.len(), ry.len(), "probes.csv rows");
    for (c, name) in cols.iter().enumerate() {
        let scale = rx.iter().map(|r: &Vec<f64>| r[c].abs()).fold(0.0, f64::max);
        for (r1, r2) in rx.iter().zip(&ry) {
            if sums.contains(name) {
                assert!((r1[c] - r2[c]).abs() <= 1e-12 * scale, "{name}: {} against {}", r2[c], r1[c]);
            } else {
                assert_eq!(r1[c].to_bits(), r2[c].to_bits(), "{name}: {} against {}", r2[c], r1[c]);
            }
        }
    }
    rx.len()
}

/// Runs `args` in one process and on `ranks` ranks; returns how many frame files are the
/// same. With `sums` (the probes' sum columns) the probe series must agree too.
#[cfg(feature = "mpi")]
fn one_and_ranks(ranks: usize, tag: &str, args: &[String], sums: Option<&[&str]>) -> usize {
    let dir = temp_dir(tag);
    let (one, two) = (dir.join("one"), dir.join("two"));
    let with_out = |d: &Path| {
        let mut a = vec!["run".to_string()];
        a.extend_from_slice(args);
        a.extend(["--out".into(), d.display().to_string(), "--threads".into(), "1".into(), "-q".into()]);
        a
    };
    assert_exit(&terrasph(with_out(&one)), 0);
    assert_exit(&mpirun(ranks, &with_out(&two)), 0);
    let n = same_frames(&one, &two);
    if let Some(sums) = sums {
        assert!(same_probes(&one, &two, sums) > 10, "probe rows compared");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(two.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["ranks"], ranks);
    // every rank's load: its particles, a compute time and (on Linux) its peak memory
    let loads = summary["halo"]["by_rank"].as_array().unwrap();
    assert_eq!(loads.len(), ranks);
    assert!(
        loads.iter().all(|l| l["compute_seconds"].as_f64().unwrap() > 0.0
            && l["owned"].as_u64().unwrap() > 0
            && l["peak_bytes"].as_u64().is_some_and(|b| b > 0)),
        "{loads:?}"
    );
    let steps = |d: &Path| {
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
        s["steps"].as_u64().unwrap()
    };
    assert_eq!(steps(&one), steps(&two));
    std::fs::remove_dir_all(&dir).unwrap();
    n
}

#[cfg(feature = "mpi")]
#[test]
fn two_and_four_ranks_write_the_dam_breaks_frames_and_probes_of_one_process() {
    let d2 = scene("dam_break.ron", &["resolution.dx=0.0073", "time.end=0.1"]);
    let sums: &[&str] = &["tank_fx", "tank_fy"];
    assert_eq!(one_and_ranks(2, "mpi-2d", &d2, Some(sums)), 22, "frames 0 to 10, CSV and VTU");
    // four ranks cut the tank into blocks (recursive bisection), with ghosts across corners
    assert_eq!(one_and_ranks(4, "mpi-2d-4", &d2, Some(sums)), 22, "4 ranks: frames 0 to 10, CSV and VTU");
    let d3 = scene("dam_break_3d.ron", &["resolution.dx=0.04", "time.end=0.05", "output.every=0.025"]);
    let sums: &[&str] = &["tank_fx", "tank_fy", "tank_fz"];
    assert_eq!(one_and_ranks(2, "mpi-3d", &d3, Some(sums)), 6, "frames 0 to 2, CSV and VTU");
}

#[cfg(feature = "mpi")]
#[test]
fn two_ranks_write_the_frames_of_dry_and_saturated_soil_of_one_process_byte_for_byte() {
    let soil = scene("column_collapse.ron", &["resolution.dx=0.01", "time.end=0.1", "output.every=0.025"]);
    assert_eq!(one_and_ranks(2, "mpi-soil", &soil, None), 10, "frames 0 to 4, CSV and VTU");
    let saturated = scene("saturated_column.ron", &["time.end=0.1", "output.every=0.05"]);
    assert_eq!(one_and_ranks(2, "mpi-saturated", &saturated, None), 6, "frames 0 to 2, CSV and VTU");
}

/// The jet on saturated sand (its nozzle's exit on the cut: water born on both ranks) and
/// the dam break under a rising gate: frames byte for byte, probes bit for bit but the sums.
#[cfg(feature = "mpi")]
#[test]
fn two_ranks_write_the_frames_of_the_jet_and_the_gated_dam_break_of_one_process() {
    let jet = scene("jet_saturated.ron", &["resolution.dx=0.01", "time.end=0.01", "output.every=0.005"]);
    let sums: &[&str] = &[
        "crater_eroded",
        "crater_lifted",
        "energy_water_kinetic",
        "energy_water_potential",
        "energy_soil_kinetic",
        "energy_soil_potential",
        "energy_brought_in",
    ];
    assert_eq!(one_and_ranks(2, "mpi-jet", &jet, Some(sums)), 6, "frames 0 to 2, CSV and VTU");
    let gate = scene("dam_break_gate.ron", &["time.end=0.05", "output.every=0.025"]);
    assert_eq!(one_and_ranks(2, "mpi-gate", &gate, None), 6, "frames 0 to 2, CSV and VTU");
}

/// The heat plugin (from outside the engine; it says it runs over ranks and carries its
/// temperature to ghosts and migrants): warm water in the still tank, its frames (the
/// temperature a column of each) those of one process.
#[cfg(feature = "mpi")]
#[test]
fn two_ranks_write_the_frames_of_warm_water_with_the_heat_plugin_of_one_process() {
    let dir = temp_dir("mpi-heat");
    let text = std::fs::read_to_string(assets().join("hydrostatic.ron")).unwrap();
    let end = text.rfind(')').unwrap();
    let heat = r#"plugins: { "heat": (materials: { "water": (conductivity: 500.0, heat_capacity: 4180.0, initial: 293.15) }, regions: [(min: (0.0, 0.0), max: (0.5, 1.0), temperature: 353.15)]) },"#;
    let file = dir.join("heated.ron");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(&file, format!("{}{heat}\n{}", &text[..end], &text[end..])).unwrap();
    let args = vec![
        file.display().to_string(),
        "--set".into(),
        "time.end=0.1".into(),
        "--set".into(),
        "output.every=0.05".into(),
    ];
    assert_eq!(one_and_ranks(2, "mpi-heat-run", &args, None), 6, "frames 0 to 2, CSV and VTU");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A run on two ranks writes its checkpoints as one share per rank and a manifest; resumed
/// from its newest (the finished run's last checkpoint, so the frames after it are written
/// again) on two ranks, on three and in one process, it writes the frames of the
/// uninterrupted run in one process byte for byte. A missing share is refused with its name.
#[cfg(feature = "mpi")]
#[test]
fn a_checkpoint_of_two_ranks_resumes_on_two_three_and_one_with_the_same_frames() {
    let dir = temp_dir("mpi-ckpt");
    let args = |out: &Path| {
        let mut a = vec!["run".to_string()];
        a.extend(scene("dam_break.ron", &["resolution.dx=0.0073", "time.end=0.1"]));
        a.extend(["--checkpoint-every", "0.04", "--threads", "1", "-q", "--out"].map(String::from));
        a.push(out.display().to_string());
        a
    };
    let resume = |out: &Path| -> Vec<String> {
        ["run", "--resume", &out.display().to_string(), "--threads", "1", "-q"].map(String::from).to_vec()
    };
    let one = dir.join("one");
    assert_exit(&terrasph(args(&one)), 0);
    let two = dir.join("two");
    assert_exit(&mpirun(2, &args(&two)), 0);
    let manifests: Vec<String> = std::fs::read_dir(two.join("checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".ranks.ron"))
        .collect();
    assert_eq!(manifests.len(), 2, "two checkpoints kept, each with its manifest: {manifests:?}");
    assert_eq!(same_frames(&one, &two), 22);
    // copies of the finished run without its last frames, which the resumed runs must write
    // again (the newest checkpoint is at t = 0.08 s, before frames 9 and 10)
    let copy = |to: &str| {
        let d = dir.join(to);
        assert!(Command::new("cp").arg("-r").arg(&two).arg(&d).status().unwrap().success());
        for f in [
            "csv/frame_000009.csv",
            "csv/frame_000010.csv",
            "vtu/frame_000009.pvtu",
            "vtu/frame_000010.pvtu",
            "vtu/frame_000009_r0.vtu",
            "vtu/frame_000010_r1.vtu",
        ] {
            std::fs::remove_file(d.join(f)).unwrap();
        }
        d
    };
    let (on2, on3, on1, broken) = (copy("on2"), copy("on3"), copy("on1"), copy("broken"));
    assert_exit(&mpirun(2, &resume(&on2)), 0);
    assert_eq!(same_frames(&one, &on2), 22, "resumed on 2 ranks");
    assert_exit(&mpirun(3, &resume(&on3)), 0);
    assert_eq!(same_frames(&one, &on3), 22, "resumed on 3 ranks");
    assert_exit(&terrasph(resume(&on1)), 0);
    assert_eq!(same_frames(&one, &on1), 22, "resumed in one process");
    let newest = broken.join("checkpoints").join("checkpoint_000000000828.rank1.bin");
    std::fs::remove_file(&newest).unwrap();
    let out = mpirun(2, &resume(&broken));
    assert_exit(&out, 2);
    assert!(
        stderr(&out).contains(&format!("error: cannot read checkpoint {}", newest.display())),
        "{}",
        stderr(&out)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Without the `mpi` feature a launch as one of several ranks is refused (it would run the
/// whole scene once per rank into the same folder).
#[cfg(not(feature = "mpi"))]
#[test]
fn a_terrasph_without_mpi_refuses_a_launch_as_one_of_several_ranks() {
    let dir = temp_dir("no-mpi");
    let out = Command::new(env!("CARGO_BIN_EXE_terrasph"))
        .arg("run")
        .args(scene("hydrostatic.ron", &["time.end=0.01"]))
        .args(["--out", &dir.join("out").display().to_string()])
        .env("OMPI_COMM_WORLD_SIZE", "2")
        .output()
        .unwrap();
    assert_exit(&out, 2);
    assert!(
        stderr(&out).contains("launched as one of 2 MPI ranks, but this terrasph was built without MPI: build it with `cargo build --release -p terrasph-cli --features mpi`"),
        "{}",
        stderr(&out)
    );
    assert!(!dir.join("out").exists(), "nothing written");
    // the other commands run in one process only, with or without the feature
    let check = Command::new(env!("CARGO_BIN_EXE_terrasph"))
        .arg("check")
        .args(scene("hydrostatic.ron", &[]))
        .env("OMPI_COMM_WORLD_SIZE", "2")
        .output()
        .unwrap();
    assert_exit(&check, 2);
    assert!(
        stderr(&check)
            .contains("launched as one of 2 MPI ranks: only `terrasph run` runs over several ranks"),
        "{}",
        stderr(&check)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
