//! Pictures: `terrasph render OUT_DIR` (PNG per saved frame plus an animated GIF) and the
//! `--png` option of `terrasph run` (a PNG per frame as it is written).

use std::io::Write as _;
use std::path::{Path, PathBuf};

use terrasph_engine::Simulation;
use terrasph_render::render as draw;
use terrasph_render::{ColourBy, GifWriter, RenderOptions, Slice, ViewAxis, read_frame_csv, write_png};

use crate::cli::{RenderArgs, Verbosity};
use crate::error::CliError;

/// `phase` → by phase, anything else → that field.
pub fn colour_by(name: &str) -> ColourBy {
    if name == "phase" { ColourBy::Phase } else { ColourBy::Field(name.to_string()) }
}

/// `frame_000012.png` for frame 12.
fn png_name(index: usize) -> String {
    format!("frame_{index:06}.png")
}

fn create_png_dir(dir: &Path) -> Result<PathBuf, CliError> {
    let png = dir.join("png");
    std::fs::create_dir_all(&png)
        .map_err(|e| CliError::bad_input(anyhow::anyhow!("cannot create {}: {e}", png.display())))?;
    Ok(png)
}

/// Make the run draw every frame it writes into `dir/png/`, seen along `view_axis` (within
/// `slice`). The view is fixed by the first frame (the scene's bounding box with its walls);
/// field colours use each frame's range.
pub fn attach_png_sink<V: terrasph_engine::Vector>(
    sim: &mut Simulation<V>,
    dir: &Path,
    field: &str,
    dx: f64,
    view_axis: ViewAxis,
    slice: Option<Slice>,
) -> Result<(), CliError> {
    // A 3D view of a 2D run is refused before the first frame.
    terrasph_render::projection::check_view(V::DIM, view_axis, slice).map_err(CliError::bad_input)?;
    let png_dir = create_png_dir(dir)?;
    let mut opts = RenderOptions {
        colour_by: colour_by(field),
        particle_radius: Some(0.5 * dx),
        view_axis,
        slice,
        ..RenderOptions::default()
    };
    terrasph_engine::output_hooks::add_frame_sink(&mut sim.world, move |frame| {
        let path = png_dir.join(png_name(frame.index));
        let invalid = |reason: String| terrasph_io::OutputError::Invalid { path: path.clone(), reason };
        if opts.view.is_none() {
            let layout = terrasph_render::Layout::new(frame, &opts).map_err(|e| invalid(e.to_string()))?;
            opts.view = Some((layout.view_min, layout.view_max));
        }
        let image = draw(frame, &opts).map_err(|e| invalid(e.to_string()))?;
        write_png(&path, &image).map_err(|e| invalid(e.to_string()))
    });
    Ok(())
}

/// The saved CSV frames of `dir`, in frame order.
fn csv_frames(dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    let csv = dir.join("csv");
    let entries = std::fs::read_dir(&csv).map_err(|e| {
        CliError::bad_input(anyhow::anyhow!(
            "cannot read {}: {e} (render needs the CSV frames of a run: output.csv = true)",
            csv.display()
        ))
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("frame_") && n.ends_with(".csv"))
        })
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(CliError::bad_input(anyhow::anyhow!("no frame_*.csv files in {}", csv.display())));
    }
    Ok(files)
}

/// Runs `terrasph render`: every saved frame as PNG, then the animated GIF. One view for all
/// frames (the union of their bounding boxes) and, for a field, one colour range (from the
/// lowest 1st to the highest 99th percentile over the frames, of the particles drawn), seen
/// along `--view`, within `--slice`.
pub fn render(args: &RenderArgs, verbosity: Verbosity) -> Result<(), CliError> {
    let files = csv_frames(&args.dir)?;
    let frames = files
        .iter()
        .map(|f| read_frame_csv(f))
        .collect::<Result<Vec<_>, _>>()
        .map_err(CliError::bad_input)?;
    let dx = terrasph_scenario::load(&args.dir.join("scenario.ron"), &[]).ok().map(|s| s.resolution.dx);
    let mut opts = RenderOptions {
        width: args.width,
        colour_by: colour_by(&args.colour_by),
        particle_radius: dx.map(|d| 0.5 * d),
        view_axis: args.view,
        slice: args.slice,
        ..RenderOptions::default()
    };
    // One view and one colour range for the whole run.
    let mut view: Option<([f64; 2], [f64; 2])> = None;
    let mut range: Option<(f64, f64)> = None;
    for (f, file) in frames.iter().zip(&files) {
        let l = terrasph_render::Layout::new(f, &opts)
            .map_err(|e| CliError::bad_input(anyhow::anyhow!("{}: {e}", file.display())))?;
        view = Some(match view {
            None => (l.view_min, l.view_max),
            Some((lo, hi)) => (
                [lo[0].min(l.view_min[0]), lo[1].min(l.view_min[1])],
                [hi[0].max(l.view_max[0]), hi[1].max(l.view_max[1])],
            ),
        });
        if let ColourBy::Field(name) = &opts.colour_by {
            let v =
                terrasph_render::render::drawn_field_values(f, &opts, name).map_err(CliError::bad_input)?;
            let (lo, hi) = terrasph_render::render::robust_range(&v);
            range = Some(range.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))));
        }
    }
    opts.view = view;
    opts.range = range;
    let png_dir = create_png_dir(&args.dir)?;
    let mut gif: Option<GifWriter> = None;
    for f in &frames {
        let image = draw(f, &opts).map_err(CliError::bad_input)?;
        write_png(&png_dir.join(png_name(f.index)), &image).map_err(CliError::bad_input)?;
        if !args.no_gif {
            if gif.is_none() {
                let path = args.dir.join("animation.gif");
                gif = Some(
                    GifWriter::create(&path, image.width, image.height, args.gif_delay)
                        .map_err(CliError::bad_input)?,
                );
            }
            if let Some(g) = gif.as_mut() {
                g.push(&image).map_err(CliError::bad_input)?;
            }
        }
    }
    if let Some(g) = gif {
        g.finish().map_err(CliError::bad_input)?;
    }
    if !verbosity.quiet {
        let gif_note = if args.no_gif {
            String::new()
        } else {
            format!(" and {}", args.dir.join("animation.gif").display())
        };
        let _ = writeln!(std::io::stderr(), "{} pictures in {}{gif_note}", frames.len(), png_dir.display());
    }
    Ok(())
}
