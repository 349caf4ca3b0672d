//! End-to-end tests of the `terrasph` binary: exit codes, error messages,
//! and the files a run writes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The shipped scenarios.
pub(crate) fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios")
}

fn hydrostatic() -> PathBuf {
    assets().join("hydrostatic.ron")
}

/// A fresh, empty folder under the system temp folder.
pub(crate) fn temp_dir(tag: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let nanos =
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    let dir = std::env::temp_dir().join(format!("terrasph-cli-{tag}-{}-{n}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the binary with `args` in a clean environment (no RUST_LOG, no
/// RUST_BACKTRACE), returning its output after checking it did not panic.
pub(crate) fn terrasph<I, S>(args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    let out = Command::new(env!("CARGO_BIN_EXE_terrasph"))
        .args(args)
        .env_remove("RUST_LOG")
        .env_remove("RUST_BACKTRACE")
        .env_remove("RAYON_NUM_THREADS")
        .output()
        .expect("cannot start the terrasph binary");
    let err = stderr(&out);
    assert!(!err.contains("panicked"), "stderr mentions a panic:\n{err}");
    assert!(!err.contains("RUST_BACKTRACE"), "stderr mentions RUST_BACKTRACE:\n{err}");
    out
}

pub(crate) fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

pub(crate) fn assert_exit(out: &Output, code: i32) {
    assert_eq!(out.status.code(), Some(code), "stdout:\n{}\nstderr:\n{}", stdout(out), stderr(out));
}

/// Writes `text` to `name` in a fresh temp folder.
fn scenario_file(tag: &str, name: &str, text: &str) -> PathBuf {
    let path = temp_dir(tag).join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// The hydrostatic scenario with `from` replaced by `to` (which must occur).
fn edited_hydrostatic(tag: &str, edits: &[(&str, &str)]) -> PathBuf {
    let mut text = std::fs::read_to_string(hydrostatic()).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "`{from}` not in hydrostatic.ron");
        text = text.replacen(from, to, 1);
    }
    scenario_file(tag, "scenario.ron", &text)
}

const MINIMAL: &str = r#"(
    version: 1,
    name: "column",
    resolution: (dx: 0.05),
    time: (end: 0.1),
    materials: { "water": Water(density: 1000.0, viscosty: 0.001) },
    bodies: [(material: "water", shape: Rectangle(min: (0.0, 0.0), max: (0.2, 0.4)))],
    walls: [(points: [(0.0, 0.5), (0.0, 0.0), (1.0, 0.0), (1.0, 0.5)])],
    output: (every: 0.05),
)
"#;

#[test]
fn help_and_version() {
    let out = terrasph(["--help"]);
    assert_exit(&out, 0);
    let help = stdout(&out);
    for part in ["run", "check", "Examples:", "terrasph run "] {
        assert!(help.contains(part), "help lacks `{part}`:\n{help}");
    }
    let out = terrasph(["--version"]);
    assert_exit(&out, 0);
    assert_eq!(stdout(&out).trim(), format!("terrasph {}", env!("CARGO_PKG_VERSION")));
}

#[test]
fn validate_help_lists_the_cases() {
    // The real validation runs take minutes; only the command line is tested here.
    let out = terrasph(["validate", "--help"]);
    assert_exit(&out, 0);
    let help = stdout(&out);
    for part in ["dam-break", "hydrostatic", "poiseuille", "--out", "validation/report", "report.md"] {
        assert!(help.contains(part), "validate help lacks `{part}`:\n{help}");
    }
    let out = terrasph(["validate", "no-such-case"]);
    assert_exit(&out, 2);
    assert!(stderr(&out).contains("no-such-case"), "{}", stderr(&out));
}

/// `terrasph validate` shows its progress on stderr (plain lines here: stderr is a pipe):
/// which case of how many with its measured time, each run's start (particles, end time) and
/// end (simulated time, steps). The shortest case, Poiseuille (three runs, about 12 s on one
/// thread in release), keeps the test to seconds.
#[test]
fn validate_shows_its_progress() {
    let dir = temp_dir("validate");
    let out = terrasph(["validate", "poiseuille", "--out", dir.to_str().unwrap()]);
    assert_exit(&out, 0);
    let err = stderr(&out);
    for part in [
        "case 1 of 1: poiseuille (about 12 s on the project's 2-core machine)",
        "[1/1 poiseuille] Morris, 20 across: 520 particles to t = 1 s",
        "[1/1 poiseuille] Morris, 20 across: done at t = 1.0000 s, 1894 steps",
        "[1/1 poiseuille] Morris, 40 across: done at t = 1.0000 s",
        "[1/1 poiseuille] poiseuille: pass in",
    ] {
        assert!(err.contains(part), "validate's stderr lacks `{part}`:\n{err}");
    }
    assert!(dir.join("report.md").is_file());
}

#[test]
fn bad_arguments_exit_2() {
    let out = terrasph(["run", "x.ron", "--threads", "0"]);
    assert_exit(&out, 2);
    assert!(stderr(&out).contains("--threads"), "{}", stderr(&out));
    let out = terrasph(["frobnicate"]);
    assert_exit(&out, 2);
}

#[test]
fn malformed_ron_names_file_and_line() {
    let path = scenario_file("syntax", "broken.ron", "(\n    version: 1,\n    name: \"x\" \"y\",\n)\n");
    let out = terrasph([Path::new("check"), &path]);
    assert_exit(&out, 2);
    let err = stderr(&out);
    assert!(err.starts_with("error: "), "{err}");
    assert!(err.contains(&format!("{}:3:", path.display())), "{err}");
}

#[test]
fn unknown_field_is_named_with_line_and_column() {
    let path = scenario_file("unknown", "typo.ron", MINIMAL);
    let out = terrasph([Path::new("run"), &path]);
    assert_exit(&out, 2);
    let err = stderr(&out);
    assert!(err.contains("`viscosty`"), "{err}");
    let place = format!("{}:6:", path.display());
    let at = err.find(&place).unwrap_or_else(|| panic!("no `{place}` in {err}"));
    let column: String = err[at + place.len()..].chars().take_while(char::is_ascii_digit).collect();
    assert!(!column.is_empty(), "no column after {place} in {err}");
}

#[test]
fn impossible_value_names_its_path() {
    let path = edited_hydrostatic("negative", &[("density: 1000.0", "density: -1000.0")]);
    let out = terrasph([Path::new("check"), &path]);
    assert_exit(&out, 2);
    let err = stderr(&out);
    assert!(err.starts_with(&format!("error: {}: 1 problem found", path.display())), "{err}");
    assert!(err.contains(&format!("{}: materials.water.density: ", path.display())), "{err}");
}

#[test]
fn every_problem_is_listed() {
    let path = edited_hydrostatic(
        "several",
        &[("density: 1000.0", "density: -1000.0"), ("dx: 0.02", "dx: -0.02"), ("end: 2.0", "end: -1.0")],
    );
    let out = terrasph([Path::new("run"), &path]);
    assert_exit(&out, 2);
    let err = stderr(&out);
    assert!(err.contains("3 problems found"), "{err}");
    for field in ["materials.water.density", "resolution.dx", "time.end"] {
        assert!(err.contains(&format!("{}: {field}: ", path.display())), "`{field}` missing:\n{err}");
    }
}

#[test]
fn missing_file() {
    let path = temp_dir("missing").join("nowhere.ron");
    for cmd in ["run", "check"] {
        let out = terrasph([Path::new(cmd), &path]);
        assert_exit(&out, 2);
        let err = stderr(&out);
        let expected = format!("error: cannot read scenario {}: No such file or directory", path.display());
        assert!(err.contains(&expected), "{err}");
    }
}

#[test]
fn unwritable_output_folder() {
    let tmp = temp_dir("unwritable");
    std::fs::write(tmp.join("file.txt"), "not a folder").unwrap();
    let out_dir = tmp.join("file.txt").join("out");
    let out = terrasph([Path::new("run"), &hydrostatic(), Path::new("--out"), &out_dir]);
    assert_exit(&out, 2);
    let err = stderr(&out);
    assert!(err.contains(&format!("error: cannot create output folder {}", out_dir.display())), "{err}");
}

#[test]
fn bad_override() {
    let out = terrasph([Path::new("check"), &hydrostatic(), Path::new("--set"), Path::new("time.edn=1")]);
    assert_exit(&out, 2);
    let err = stderr(&out);
    assert!(err.contains("error: --set time.edn=1: no field `edn` in `time`"), "{err}");
}

#[test]
fn shipped_scenarios_check() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(assets())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    assert!(files.len() >= 4, "{files:?}");
    for path in files {
        let out = terrasph([Path::new("check"), &path]);
        assert_exit(&out, 0);
        let line = stdout(&out);
        assert!(line.starts_with(&format!("{}: ok (", path.display())), "{line}");
        assert!(line.contains(" particles, h = ") && line.contains(" m/s for "), "{line}");
    }
}

/// Reads `frames.csv`: (vtu, csv) paths of every row.
fn frame_rows(dir: &Path) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(dir.join("frames.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("frame,step,t,vtu,csv"));
    lines
        .map(|l| {
            let cols: Vec<&str> = l.split(',').collect();
            assert_eq!(cols.len(), 5, "bad row `{l}`");
            cols[0].parse::<usize>().unwrap();
            cols[1].parse::<u64>().unwrap();
            assert!(cols[2].parse::<f64>().unwrap().is_finite());
            (cols[3].to_string(), cols[4].to_string())
        })
        .collect()
}

fn read_summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

#[test]
fn short_run_writes_everything() {
    let dir = temp_dir("run");
    let out = terrasph([
        Path::new("run"),
        &hydrostatic(),
        Path::new("--out"),
        &dir,
        Path::new("--set"),
        Path::new("time.end=0.02"),
        Path::new("--set"),
        Path::new("resolution.dx=0.05"),
        Path::new("--threads"),
        Path::new("1"),
    ]);
    assert_exit(&out, 0);
    let err = stderr(&out);
    assert!(err.contains("plugins: core, water"), "{err}");
    assert!(err.contains("c0 = ") && err.contains("B = "), "{err}");
    assert!(err.contains("hydrostatic: reached the end time"), "{err}");

    for file in ["series.pvd", "probes.csv", "vtu/frame_000000.vtu"] {
        assert!(dir.join(file).is_file(), "{file} missing");
    }
    assert!(frame_rows(&dir).len() >= 2);
    let csv = std::fs::read_to_string(dir.join("csv/frame_000000.csv")).unwrap();
    let second = csv.lines().nth(1).unwrap();
    assert!(second.starts_with("id,phase,x,y,vx,vy,rho,p"), "{second}");
    let scenario = std::fs::read_to_string(dir.join("scenario.ron")).unwrap();
    assert!(scenario.contains("end: 0.02"), "{scenario}");
    assert!(scenario.contains("dx: 0.05"), "{scenario}");

    let s = read_summary(&dir);
    let num = |k: &str| s[k].as_f64().unwrap_or_else(|| panic!("summary.{k} is not a number: {s}"));
    assert!(num("particles") > 100.0);
    assert!(num("steps") > 0.0);
    assert!(num("simulated_time") >= 0.02 && num("simulated_time") < 0.03);
    assert!(num("wall_time") > 0.0);
    assert!(num("particle_steps_per_second") > 0.0);
    assert_eq!(s["end_reason"], "EndTime");
    assert!((num("dx") - 0.05).abs() < 1e-12);
    assert!((num("h") - 0.065).abs() < 1e-12);
    for k in ["dt_min", "dt_max"] {
        let dt = s[k][0].as_f64().unwrap_or_else(|| panic!("summary.{k}: {s}"));
        assert!(dt > 0.0 && dt < 0.02, "{k} = {dt}");
    }
    assert_eq!(s["version"], env!("CARGO_PKG_VERSION"));
    let materials = s["materials"].as_array().unwrap();
    assert!(!materials.is_empty());
    for m in materials {
        assert!(m["c0"].as_f64().unwrap() > 0.0, "{m}");
        assert!(m["b"].as_f64().unwrap() > 0.0, "{m}");
    }
}

#[test]
fn unstable_run_fails_with_exit_1_and_keeps_frames() {
    let dir = temp_dir("unstable");
    let out = terrasph([
        Path::new("run"),
        &hydrostatic(),
        Path::new("--out"),
        &dir,
        Path::new("--set"),
        Path::new("time.end=0.5"),
        Path::new("--set"),
        Path::new("resolution.dx=0.05"),
        Path::new("--set"),
        Path::new("time.dt_fixed=0.01"),
        Path::new("--threads"),
        Path::new("1"),
    ]);
    assert_exit(&out, 1);
    let err = stderr(&out);
    let line =
        err.lines().find(|l| l.starts_with("error: ")).unwrap_or_else(|| panic!("no error line:\n{err}"));
    let rest = line.strip_prefix("error: step ").unwrap_or_else(|| panic!("no step number: {line}"));
    assert!(rest.starts_with(|c: char| c.is_ascii_digit()), "{line}");
    assert!(line.contains("Likely cause: "), "the watchdog names no cause: {line}");

    let s = read_summary(&dir);
    let failed = s["end_reason"]["Failed"].as_str().unwrap_or_else(|| panic!("end_reason: {s}"));
    assert!(failed.starts_with("step "), "{failed}");
    assert!(s["simulated_time"].as_f64().unwrap() < 0.5);

    let rows = frame_rows(&dir);
    assert!(rows.len() >= 2, "{rows:?}");
    for (vtu, csv) in rows {
        let (points, _) = terrasph_io::read_vtu_points(&dir.join(&vtu)).unwrap();
        assert!(!points.is_empty(), "{vtu} has no points");
        let (_, rows) = terrasph_io::read_csv_frame(&dir.join(&csv)).unwrap();
        assert_eq!(rows.len(), points.len(), "{csv}");
    }
}

#[test]
fn study_runs_a_small_grid_and_rejects_a_bad_one() {
    let out = terrasph(["study", "dam-break", "--grid", "h=1.3"]);
    assert_exit(&out, 2);
    assert!(
        stderr(&out)
            .contains("--grid h=1.3: unknown knob `h` (expected res, kernel, integrator, delta, cfl, skin)"),
        "{}",
        stderr(&out)
    );
    let dir = temp_dir("study");
    let d = dir.to_str().unwrap();
    let out = terrasph([
        "-q",
        "study",
        "dam-break",
        "--grid",
        "res=8,11",
        "--grid",
        "integrator=LeapFrog,Symplectic",
        "--out",
        d,
    ]);
    assert_exit(&out, 0);
    let md = std::fs::read_to_string(dir.join("study.md")).unwrap();
    // header, separator and four runs
    assert_eq!(md.lines().filter(|l| l.starts_with("| 8 |") || l.starts_with("| 11 |")).count(), 4, "{md}");
    assert!(md.contains("**integrator** Symplectic instead of LeapFrog"), "{md}");
    assert!(std::fs::read_to_string(dir.join("study.svg")).unwrap().starts_with("<svg"));
    assert_eq!(&std::fs::read(dir.join("study.png")).unwrap()[1..4], b"PNG");
}

#[test]
fn a_preset_is_applied_by_name() {
    let out = terrasph(["check", hydrostatic().to_str().unwrap(), "--preset", "fast"]);
    assert_exit(&out, 0);
    let out = terrasph(["check", hydrostatic().to_str().unwrap(), "--preset", "quick"]);
    assert_exit(&out, 2);
    assert!(stderr(&out).contains("quick"), "{}", stderr(&out));
}

#[test]
fn a_3d_scenario_checks_runs_and_draws_from_the_command_line() {
    let scene = assets().join("still_water_3d.ron");
    let out = terrasph([Path::new("check"), &scene]);
    assert_exit(&out, 0);
    assert!(stdout(&out).contains(": ok (3D, 18308 particles, h = 0.026 m"), "{}", stdout(&out));
    let dir = temp_dir("3d");
    let out = terrasph(
        ["run", &scene.display().to_string(), "--out", &dir.display().to_string(), "--png", "--view", "y"]
            .into_iter()
            .map(String::from)
            .chain(
                ["resolution.dx=0.05", "time.end=0.02", "output.every=0.01"]
                    .iter()
                    .flat_map(|s| ["--set".into(), s.to_string()]),
            ),
    );
    assert_exit(&out, 0);
    assert!(stderr(&out).contains("2684 particles (3D)"), "{}", stderr(&out));
    let csv = std::fs::read_to_string(dir.join("csv/frame_000002.csv")).unwrap();
    assert_eq!(csv.lines().nth(1), Some("id,phase,x,y,z,vx,vy,vz,rho,p"));
    assert_eq!(csv.lines().count(), 2 + 2684);
    assert!(dir.join("png/frame_000002.png").is_file(), "the --png sink drew the 3D frames");
    let (points, _) = terrasph_io::read_vtu_points(&dir.join("vtu/frame_000002.vtu")).unwrap();
    assert_eq!(points.len(), 2684);
    assert!(points.iter().any(|p| p[2] > 0.3), "the VTU points carry z");
}
