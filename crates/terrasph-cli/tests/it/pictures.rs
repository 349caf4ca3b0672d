//! `terrasph run --png` and `terrasph render`: the pictures a run makes, checked by decoding
//! them (size, the colour of the water and the wall where they are).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn hydrostatic() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/hydrostatic.ron")
}

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("terrasph-pictures-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn terrasph(args: &[&std::ffi::OsStr]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_terrasph"))
        .args(args)
        .env_remove("RUST_LOG")
        .env_remove("RAYON_NUM_THREADS")
        .output()
        .expect("cannot start the terrasph binary");
    assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
    out
}

fn assert_ok(out: &Output) {
    assert_eq!(out.status.code(), Some(0), "stderr:\n{}", String::from_utf8_lossy(&out.stderr));
}

/// Width, height and RGB bytes of a PNG file.
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

fn pixel(img: &(u32, u32, Vec<u8>), x: u32, y: u32) -> [u8; 3] {
    let k = 3 * (y * img.0 + x) as usize;
    [img.2[k], img.2[k + 1], img.2[k + 2]]
}

#[test]
fn run_with_png_then_render() {
    let dir = temp_dir("run");
    let s = |x: &str| std::ffi::OsString::from(x);
    let out = terrasph(&[
        &s("run"),
        hydrostatic().as_os_str(),
        &s("--out"),
        dir.as_os_str(),
        &s("--set"),
        &s("time.end=0.1"),
        &s("--set"),
        &s("resolution.dx=0.05"),
        &s("--threads"),
        &s("1"),
        &s("--png"),
        &s("-q"),
    ]);
    assert_ok(&out);
    // Frames at t = 0 and 0.1 s, both drawn.
    let first = decode(&dir.join("png/frame_000000.png"));
    assert!(dir.join("png/frame_000001.png").is_file());
    // The view is the particles' bounding box grown by two radii (r = dx / 2 = 0.025 m),
    // 664 px across an 800 px picture; check the pixel at a water and a wall particle.
    let csv = std::fs::read_to_string(dir.join("csv/frame_000000.csv")).unwrap();
    let rows: Vec<Vec<String>> =
        csv.lines().skip(2).map(|l| l.split(',').map(str::to_string).collect()).collect();
    let xy = |r: &Vec<String>| (r[2].parse::<f64>().unwrap(), r[3].parse::<f64>().unwrap());
    let (mut lo, mut hi) = ((f64::INFINITY, f64::INFINITY), (f64::NEG_INFINITY, f64::NEG_INFINITY));
    for r in &rows {
        let (x, y) = xy(r);
        lo = (lo.0.min(x), lo.1.min(y));
        hi = (hi.0.max(x), hi.1.max(y));
    }
    assert_eq!(first.0, 800);
    let (x0, y_top) = (lo.0 - 0.05, hi.1 + 0.05);
    let scale = (664.0 / (hi.0 - lo.0 + 0.1)).min(1166.0 / (hi.1 - lo.1 + 0.1));
    assert_eq!(first.1, 26 + ((hi.1 - lo.1 + 0.1) * scale).round() as u32 + 8);
    let at = |x: f64, y: f64| ((8.0 + (x - x0) * scale) as u32, (26.0 + (y_top - y) * scale) as u32);
    let water = rows.iter().find(|r| r[1] == "water").unwrap();
    let wall = rows.iter().find(|r| r[1] == "wall").unwrap();
    let (px, py) = {
        let (x, y) = xy(water);
        at(x, y)
    };
    assert_eq!(pixel(&first, px, py), [40, 110, 220]);
    let (px, py) = {
        let (x, y) = xy(wall);
        at(x, y)
    };
    assert_eq!(pixel(&first, px, py), [110, 110, 110]);
    // Above the water (y = 1.25 m, inside the tank): background.
    let (px, py) = at(0.5, 1.25);
    assert_eq!(pixel(&first, px, py), [255, 255, 255]);

    // Afterwards, by pressure, with the GIF.
    let out = terrasph(&[
        &s("render"),
        dir.as_os_str(),
        &s("--colour-by"),
        &s("pressure"),
        &s("--width"),
        &s("400"),
    ]);
    assert_ok(&out);
    let again = decode(&dir.join("png/frame_000000.png"));
    assert_eq!(again.0, 400);
    let gif = std::fs::read(dir.join("animation.gif")).unwrap();
    assert_eq!(&gif[..6], b"GIF89a");
    assert_eq!(u16::from_le_bytes([gif[6], gif[7]]) as u32, again.0);
    assert_eq!(u16::from_le_bytes([gif[8], gif[9]]) as u32, again.1);
    // The hydrostatic pressure grows downwards: at t = 0.1 s (frame 1; frame 0 is written
    // before the first pressure evaluation, p = 0) the bottom of the water is brighter.
    let later = decode(&dir.join("png/frame_000001.png"));
    let scale = (264.0 / (hi.0 - lo.0 + 0.1)).min(1166.0 / (hi.1 - lo.1 + 0.1));
    let at = |x: f64, y: f64| ((8.0 + (x - x0) * scale) as u32, (26.0 + (y_top - y) * scale) as u32);
    let (bx, by) = at(0.525, 0.075);
    let (tx, ty) = at(0.525, 0.975);
    let bright = |c: [u8; 3]| c.iter().map(|&v| v as u32).sum::<u32>();
    let (b, t) = (pixel(&later, bx, by), pixel(&later, tx, ty));
    assert!(bright(b) > bright(t) + 100, "bottom {b:?} at ({bx}, {by}), top {t:?} at ({tx}, {ty})");

    // A field that is not there is a clear error, exit 2.
    let out = terrasph(&[&s("render"), dir.as_os_str(), &s("--colour-by"), &s("temperature")]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("the frame has no field \"temperature\" (it has: velocity, density, pressure)"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Water (id 0) at (0, 0, 0) under soil (id 1) at (0, 0, 0.5), and water (id 2) at
/// (1, 1, 0.25), halfway in depth along z.
fn frame_3d() -> terrasph_io::Frame {
    terrasph_io::Frame {
        time: 0.5,
        dim: 3,
        ids: vec![0, 1, 2],
        phase: vec![0, 1, 0],
        phase_names: vec!["water".into(), "soil".into()],
        positions: vec![[0.0, 0.0, 0.0], [0.0, 0.0, 0.5], [1.0, 1.0, 0.25]],
        ..terrasph_io::Frame::default()
    }
}

/// The colour of the picture `png` at the picture point (right, up) \[m\] for `opts`.
fn colour_at(png: &Path, opts: &terrasph_render::RenderOptions, right: f64, up: f64) -> [u8; 3] {
    let layout = terrasph_render::Layout::new(&frame_3d(), opts).unwrap();
    let (x, y) = layout.to_pixel(right, up);
    pixel(&decode(png), x as u32, y as u32)
}

#[test]
fn render_sees_a_3d_run_along_an_axis_and_in_a_slice() {
    use terrasph_render::{RenderOptions, Slice, ViewAxis};
    let dir = temp_dir("3d");
    std::fs::create_dir_all(dir.join("csv")).unwrap();
    terrasph_io::write_csv_frame(&dir.join("csv/frame_000000.csv"), &frame_3d()).unwrap();
    let s = |x: &str| std::ffi::OsString::from(x);
    let png = dir.join("png/frame_000000.png");
    let (water, soil) = ([40, 110, 220], [185, 125, 60]);

    // Along z (the default): the soil covers the water below it; the water halfway in depth
    // is darker than the nearest particle's colour would be.
    assert_ok(&terrasph(&[&s("render"), dir.as_os_str(), &s("--no-gif"), &s("-q")]));
    let opts = RenderOptions::default();
    assert_eq!(colour_at(&png, &opts, 0.0, 0.0), soil);
    let mid = colour_at(&png, &opts, 1.0, 1.0);
    assert!((0..3).all(|k| mid[k] < water[k]), "{mid:?}");

    // Along x within x = 0 ± 0.05 m: (y, z) with z up, both particles, unshaded.
    assert_ok(&terrasph(&[
        &s("render"),
        dir.as_os_str(),
        &s("--view"),
        &s("x"),
        &s("--slice"),
        &s("0:0.1"),
        &s("--no-gif"),
        &s("-q"),
    ]));
    let opts = RenderOptions {
        view_axis: ViewAxis::X,
        slice: Some(Slice { centre: 0.0, thickness: 0.1 }),
        ..RenderOptions::default()
    };
    assert_eq!(colour_at(&png, &opts, 0.0, 0.0), water);
    assert_eq!(colour_at(&png, &opts, 0.0, 0.5), soil);

    // An empty slice names the frame, the slice and where the particles are; bad slices and
    // axes are refused by the parser; all exit 2.
    let fails = |args: &[&str], want: &str| {
        let mut all = vec![s("render"), dir.clone().into_os_string()];
        all.extend(args.iter().map(|a| s(a)));
        let out = terrasph(&all.iter().map(|a| a.as_os_str()).collect::<Vec<_>>());
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want), "{args:?}: {err}");
    };
    fails(
        &["--slice", "5:0.1"],
        "frame_000000.csv: the slice z = 5 ± 0.05 m holds no particle (the particles are at z = 0 to 0.5 m)",
    );
    fails(&["--slice", "0:0"], "the slice thickness 0 m must be positive");
    fails(&["--slice", "-1:-0.5"], "the slice thickness -0.5 m must be positive");
    fails(&["--slice", "0:inf"], "the slice thickness inf is not a finite number of metres");
    fails(&["--slice", "nan:1"], "the slice centre NaN is not a finite number of metres");
    fails(&["--slice", "0.1"], "`0.1` is not CENTRE:THICKNESS in metres (e.g. 0.1:0.02)");
    fails(&["--view", "w"], "`w` is not a view axis: x, y or z");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn run_png_refuses_a_3d_view_of_a_2d_run() {
    let dir = temp_dir("view2d");
    let s = |x: &str| std::ffi::OsString::from(x);
    let out = terrasph(&[
        &s("run"),
        hydrostatic().as_os_str(),
        &s("--out"),
        dir.as_os_str(),
        &s("--set"),
        &s("resolution.dx=0.05"),
        &s("--threads"),
        &s("1"),
        &s("--png"),
        &s("--view"),
        &s("y"),
        &s("-q"),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("the frame is 2D: --view y needs a 3D frame"), "{err}");
    assert!(!dir.join("png/frame_000000.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_resumed_run_draws_its_frames_with_png() {
    // a run with checkpoints and no pictures, then `--resume --png`: the frames written after
    // the checkpoint are drawn (before, --png was silently ignored on resume)
    let dir = temp_dir("resume-png");
    let s = |x: &str| std::ffi::OsString::from(x);
    let run = terrasph(&[
        &s("run"),
        hydrostatic().as_os_str(),
        &s("--out"),
        dir.as_os_str(),
        &s("--set"),
        &s("time.end=0.1"),
        &s("--set"),
        &s("resolution.dx=0.05"),
        &s("--set"),
        &s("output.every=0.05"),
        &s("--checkpoint-every"),
        &s("0.05"),
        &s("-q"),
    ]);
    assert_ok(&run);
    assert!(!dir.join("png").exists());
    let resumed = terrasph(&[&s("run"), &s("--resume"), dir.as_os_str(), &s("--png"), &s("-q")]);
    assert_ok(&resumed);
    let drawn: Vec<_> = std::fs::read_dir(dir.join("png")).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(!drawn.is_empty() && drawn.iter().all(|n| n != "frame_000000.png"), "{drawn:?}");
}
