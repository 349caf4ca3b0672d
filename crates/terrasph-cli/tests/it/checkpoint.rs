//! Checkpoints and resume, end to end through the `terrasph` binary: a run stopped by
//! SIGINT or killed by SIGKILL and resumed gives the same bytes as an uninterrupted run
//! (frames, probes, energy), also across thread counts; broken checkpoints are refused
//! with a clear message.
//!
//! Cases: water, dry soil and saturated soil (`CASES`); to add one, add a line there.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios")
}

fn temp_dir(tag: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("terrasph-ckpt-{tag}-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn command(args: &[String]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_terrasph"));
    c.args(args).env_remove("RUST_LOG").env_remove("RUST_BACKTRACE").env_remove("RAYON_NUM_THREADS");
    c
}

fn terrasph(args: &[String]) -> Output {
    let out = command(args).output().expect("cannot start terrasph");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "panic:\n{err}");
    out
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn assert_exit(out: &Output, code: i32) {
    assert_eq!(out.status.code(), Some(code), "stderr:\n{}", stderr(out));
}

/// A scenario of `assets/`, the overrides, and the checkpoint interval.
struct Case {
    name: &'static str,
    file: &'static str,
    sets: &'static [&'static str],
    every: &'static str,
}

/// Water, dry soil and saturated soil (soil and water coupled by the seepage plugin: the
/// drag and pore-pressure passes and the held floor are in the resumed state too).
const CASES: &[Case] = &[
    Case {
        name: "water",
        file: "hydrostatic.ron",
        sets: &["resolution.dx=0.05", "time.end=0.4", "output.every=0.05"],
        every: "0.02",
    },
    Case {
        name: "dry_soil",
        file: "soil_at_rest.ron",
        sets: &["resolution.dx=0.02", "time.end=0.25", "output.every=0.05"],
        every: "0.02",
    },
    Case {
        name: "water_3d",
        file: "still_water_3d.ron",
        sets: &["resolution.dx=0.05", "time.end=0.2", "output.every=0.05"],
        every: "0.02",
    },
    Case {
        name: "saturated_soil",
        file: "saturated_column.ron",
        sets: &["time.end=0.1", "output.every=0.025"],
        every: "0.02",
    },
];

fn run_args(case: &Case, out: &Path, threads: u32) -> Vec<String> {
    let mut a = vec!["run".to_string(), assets().join(case.file).display().to_string()];
    for s in case.sets {
        a.push("--set".into());
        a.push(s.to_string());
    }
    a.extend(["--out".into(), out.display().to_string(), "--threads".into(), threads.to_string()]);
    a.extend(["--checkpoint-every".into(), case.every.into(), "-q".into()]);
    a
}

fn resume_args(out: &Path, threads: u32) -> Vec<String> {
    ["run", "--resume", &out.display().to_string(), "--threads", &threads.to_string(), "-q"]
        .map(String::from)
        .to_vec()
}

/// Every output file that must be identical: frames, the indexes, the time series.
fn output_files(dir: &Path) -> Vec<String> {
    let mut files = vec!["frames.csv".to_string(), "series.pvd".into(), "energy.csv".into()];
    if dir.join("probes.csv").is_file() {
        files.push("probes.csv".into());
    }
    for sub in ["csv", "vtu"] {
        let mut names: Vec<String> = std::fs::read_dir(dir.join(sub))
            .unwrap()
            .map(|e| format!("{sub}/{}", e.unwrap().file_name().to_string_lossy()))
            .collect();
        names.sort();
        files.extend(names);
    }
    files
}

fn assert_same_outputs(reference: &Path, resumed: &Path) {
    let files = output_files(reference);
    assert_eq!(files, output_files(resumed), "different sets of files");
    assert!(files.iter().filter(|f| f.starts_with("vtu/")).count() >= 3, "{files:?}");
    for f in &files {
        let a = std::fs::read(reference.join(f)).unwrap();
        let b = std::fs::read(resumed.join(f)).unwrap();
        assert!(a == b, "{f} differs between the uninterrupted and the resumed run");
    }
}

/// The folder of a killed run is readable: every frame `frames.csv` lists is whole.
fn assert_readable(dir: &Path) {
    let text = std::fs::read_to_string(dir.join("frames.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("frame,step,t,vtu,csv"));
    for l in lines {
        let cols: Vec<&str> = l.split(',').collect();
        assert_eq!(cols.len(), 5, "bad row `{l}`");
        let (points, _) = terrasph_io::read_vtu_points(&dir.join(cols[3])).unwrap();
        let (_, rows) = terrasph_io::read_csv_frame(&dir.join(cols[4])).unwrap();
        assert_eq!(points.len(), rows.len());
    }
    assert!(!terrasph_engine::CheckpointDir::new(dir).list().is_empty());
}

/// Starts a run, waits for its first checkpoint, then stops it with `signal`
/// ("INT" or "KILL") while it is still running. Returns its exit status and stderr.
fn start_and_stop(case: &Case, dir: &Path, signal: &str) -> (Option<i32>, String) {
    let mut child = command(&run_args(case, dir, 1)).stderr(Stdio::piped()).spawn().unwrap();
    let checkpoints = terrasph_engine::CheckpointDir::new(dir);
    let start = Instant::now();
    while checkpoints.list().is_empty() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "{}: the run ended before its first checkpoint",
            case.name
        );
        assert!(start.elapsed() < Duration::from_secs(120), "no checkpoint after 120 s");
        std::thread::sleep(Duration::from_millis(2));
    }
    assert!(child.try_wait().unwrap().is_none(), "{}: the run ended too early to be stopped", case.name);
    if signal == "KILL" {
        child.kill().unwrap();
    } else {
        let ok = Command::new("kill").args([format!("-{signal}"), child.id().to_string()]).status().unwrap();
        assert!(ok.success());
    }
    let out = child.wait_with_output().unwrap();
    (out.status.code(), stderr(&out))
}

fn reference(case: &Case) -> PathBuf {
    let dir = temp_dir(&format!("{}-ref", case.name));
    assert_exit(&terrasph(&run_args(case, &dir, 1)), 0);
    dir
}

#[test]
fn sigint_stops_with_a_checkpoint_and_resume_gives_the_same_bits() {
    for case in CASES {
        let reference = reference(case);
        let dir = temp_dir(&format!("{}-int", case.name));
        let (code, err) = start_and_stop(case, &dir, "INT");
        assert_eq!(code, Some(130), "{err}");
        assert!(err.contains("error: interrupted at step "), "{err}");
        assert!(err.contains("checkpoint written to ") && err.contains("terrasph run --resume "), "{err}");
        let summary = std::fs::read_to_string(dir.join("summary.json")).unwrap();
        assert!(summary.contains("\"end_reason\": \"Interrupted\""), "{summary}");
        // resumed on 2 threads: also the 1-vs-2-thread determinism
        let out = terrasph(&resume_args(&dir, 2));
        assert_exit(&out, 0);
        assert_same_outputs(&reference, &dir);
    }
}

#[test]
fn sigkill_leaves_a_resumable_folder_and_resume_gives_the_same_bits() {
    for case in CASES {
        let reference = reference(case);
        let dir = temp_dir(&format!("{}-kill", case.name));
        let (code, _) = start_and_stop(case, &dir, "KILL");
        assert_eq!(code, None, "killed by a signal");
        assert_readable(&dir);
        let out = terrasph(&resume_args(&dir, 2));
        assert_exit(&out, 0);
        assert_same_outputs(&reference, &dir);
    }
}

#[test]
fn broken_checkpoints_are_refused_with_the_reason() {
    let case = &CASES[0];
    let dir = temp_dir("broken");
    let mut args = run_args(case, &dir, 1);
    let end = args.iter().position(|a| a == "time.end=0.4").unwrap();
    args[end] = "time.end=0.05".into();
    assert_exit(&terrasph(&args), 0);
    let ckpts = terrasph_engine::CheckpointDir::new(&dir);
    let list = ckpts.list();
    assert_eq!(list.len(), 2, "two checkpoints kept: {list:?}");
    let newest = list[1].1.clone();
    let bytes = std::fs::read(&newest).unwrap();

    std::fs::write(&newest, &bytes[..bytes.len() / 2]).unwrap();
    let out = terrasph(&resume_args(&dir, 1));
    assert_exit(&out, 2);
    let expected = format!("error: checkpoint {} is unusable: the file is truncated", newest.display());
    assert!(stderr(&out).contains(&expected), "{}", stderr(&out));

    let mut flipped = bytes.clone();
    flipped[100] ^= 0x10;
    std::fs::write(&newest, &flipped).unwrap();
    let out = terrasph(&resume_args(&dir, 1));
    assert_exit(&out, 2);
    assert!(stderr(&out).contains("the checksum does not match (the file is corrupt)"), "{}", stderr(&out));

    std::fs::write(&newest, b"hello").unwrap();
    let out = terrasph(&resume_args(&dir, 1));
    assert_exit(&out, 2);
    assert!(stderr(&out).contains("the file is truncated (5 bytes"), "{}", stderr(&out));

    std::fs::write(&newest, &bytes).unwrap();
    let scenario = dir.join("scenario.ron");
    let text = std::fs::read_to_string(&scenario).unwrap();
    std::fs::write(&scenario, format!("// edited\n{text}")).unwrap();
    let out = terrasph(&resume_args(&dir, 1));
    assert_exit(&out, 2);
    assert!(
        stderr(&out).contains("does not match the scene: ") && stderr(&out).contains("changed since"),
        "{}",
        stderr(&out)
    );

    for (_, f) in ckpts.list() {
        std::fs::remove_file(f).unwrap();
    }
    let out = terrasph(&resume_args(&dir, 1));
    assert_exit(&out, 2);
    assert!(
        stderr(&out).contains(&format!("error: no checkpoint in {}", ckpts.path().display())),
        "{}",
        stderr(&out)
    );

    let out = terrasph(&resume_args(&temp_dir("empty"), 1));
    assert_exit(&out, 2);
    assert!(stderr(&out).contains("is not the output folder of a run"), "{}", stderr(&out));

    // --resume takes the scenario from the folder: a scenario file alongside is refused
    let out = terrasph(&["run".into(), "x.ron".into(), "--resume".into(), dir.display().to_string()]);
    assert_exit(&out, 2);
    let out = terrasph(&["run".into(), "x.ron".into(), "--checkpoint-every".into(), "0".into()]);
    assert_exit(&out, 2);
    assert!(stderr(&out).contains("not a positive number of seconds"), "{}", stderr(&out));
}
