//! Drawing a [`Frame`]: particles as discs seen along z (x to the right, y up) or, for a 3D
//! frame, along any axis with depth shading or as a slice ([`crate::projection`]), coloured
//! by phase (with a legend) or by a field (with a colour bar), and the simulated time as text.

use crate::colour::{BLACK, GREY, Rgb, WHITE, colour_map, phase_colour};
use crate::error::RenderError;
use crate::font::text_width;
use crate::image::{Image, line_height};
use crate::projection::{Projected, Slice, ViewAxis, project, shade, view_label};
use terrasph_io::{FieldData, Frame};

/// What sets a particle's colour.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ColourBy {
    /// Its phase (water, soil, wall, …).
    Phase,
    /// A field of the frame by name (`pressure`, `density`, `velocity`, …): scalars as they
    /// are, vectors by their magnitude.
    Field(String),
}

/// How to draw a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Picture width \[px\]; the height follows from the view's aspect ratio.
    pub width: u32,
    /// Largest picture height \[px\] (tall scenes are scaled down to fit).
    pub max_height: u32,
    /// Colouring.
    pub colour_by: ColourBy,
    /// Field values mapped to the ends of the colour bar; None: the 1st to 99th percentile
    /// ([`robust_range`]) of the particles drawn.
    pub range: Option<(f64, f64)>,
    /// Region shown in picture coordinates, (right_min, up_min) to (right_max, up_max) \[m\]
    /// ((x, y) along z; [`ViewAxis::picture_axes`]); None: the bounding box of the particles
    /// drawn, grown by two particle radii.
    pub view: Option<([f64; 2], [f64; 2])>,
    /// Disc radius \[m\]; None: half the typical spacing of the particles drawn,
    /// √(bounding-box area / N) in 2D, ∛(bounding-box volume / N) in 3D (√ of the projected
    /// area if the volume is zero).
    pub particle_radius: Option<f64>,
    /// The axis a 3D frame is seen along (2D frames: only [`ViewAxis::Z`]).
    pub view_axis: ViewAxis,
    /// Draw only the particles of this slab across the view axis (3D frames only).
    pub slice: Option<Slice>,
}

impl Default for RenderOptions {
    /// 800 px wide (at most 1200 px high), coloured by phase, automatic view and radius, seen
    /// along z, no slice.
    fn default() -> Self {
        RenderOptions {
            width: 800,
            max_height: 1200,
            colour_by: ColourBy::Phase,
            range: None,
            view: None,
            particle_radius: None,
            view_axis: ViewAxis::Z,
            slice: None,
        }
    }
}

/// Space above the plot for the time \[px\].
const TOP: i64 = 26;
/// Space left of and below the plot \[px\].
const MARGIN: i64 = 8;
/// Space right of the plot for the colour bar or the legend \[px\].
const SIDE: i64 = 120;

/// Where the world lands in the picture: the mapping from metres to pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// Picture width \[px\].
    pub width: u32,
    /// Picture height \[px\].
    pub height: u32,
    /// Region shown, lower-left corner in picture coordinates (right, up) \[m\].
    pub view_min: [f64; 2],
    /// Region shown, upper-right corner in picture coordinates (right, up) \[m\].
    pub view_max: [f64; 2],
    /// Pixels per metre.
    pub scale: f64,
    /// Disc radius \[px\], at least 1 px (smaller dots alias into moiré patterns).
    pub radius_px: f64,
    /// Left edge of the plot \[px\].
    pub plot_x: i64,
    /// Top edge of the plot \[px\].
    pub plot_y: i64,
    /// Plot width \[px\].
    pub plot_w: i64,
    /// Plot height \[px\].
    pub plot_h: i64,
}

impl Layout {
    /// The picture point (column, row, fractional) of the point (right, up) \[m\] in picture
    /// coordinates: (x, y) along z ([`ViewAxis::project`]).
    pub fn to_pixel(&self, x: f64, y: f64) -> (f64, f64) {
        (
            self.plot_x as f64 + (x - self.view_min[0]) * self.scale,
            self.plot_y as f64 + (self.view_max[1] - y) * self.scale,
        )
    }

    /// The layout for `frame` under `opts` (for the particles [`project`] keeps).
    pub fn new(frame: &Frame, opts: &RenderOptions) -> Result<Layout, RenderError> {
        if frame.is_empty() {
            return Err(RenderError::Empty);
        }
        let drawn = project(frame, opts.view_axis, opts.slice)?;
        Layout::for_particles(frame, &drawn, opts)
    }

    /// The layout for the particles `drawn` of `frame`.
    fn for_particles(
        frame: &Frame,
        drawn: &[Projected],
        opts: &RenderOptions,
    ) -> Result<Layout, RenderError> {
        if opts.width < (SIDE + 2 * MARGIN + 16) as u32 {
            return Err(RenderError::Options(format!(
                "width {} px is too small (at least {} px)",
                opts.width,
                SIDE + 2 * MARGIN + 16
            )));
        }
        let (lo, hi) = bounding_box(drawn);
        let spacing = {
            let n = drawn.len() as f64;
            let area = ((hi[0] - lo[0]) * (hi[1] - lo[1])).max(0.0);
            let (near, far) = value_range(&drawn.iter().map(|p| p.depth).collect::<Vec<_>>());
            let volume = area * (far - near);
            let s = if frame.dim == 3 && volume > 0.0 { (volume / n).cbrt() } else { (area / n).sqrt() };
            if s > 0.0 { s } else { (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1.0) / 100.0 }
        };
        let radius = opts.particle_radius.unwrap_or(0.5 * spacing);
        if !(radius.is_finite() && radius > 0.0) {
            return Err(RenderError::Options(format!("particle radius {radius} m must be positive")));
        }
        let (view_min, view_max) = opts.view.unwrap_or_else(|| {
            let m = 2.0 * radius;
            ([lo[0] - m, lo[1] - m], [hi[0] + m, hi[1] + m])
        });
        let (vw, vh) = (view_max[0] - view_min[0], view_max[1] - view_min[1]);
        if !(vw > 0.0 && vh > 0.0 && vw.is_finite() && vh.is_finite()) {
            return Err(RenderError::Options(format!("empty view {view_min:?} to {view_max:?}")));
        }
        let plot_w = opts.width as i64 - 2 * MARGIN - SIDE;
        let max_plot_h = (opts.max_height as i64 - TOP - MARGIN).max(16);
        let scale = (plot_w as f64 / vw).min(max_plot_h as f64 / vh);
        let plot_w = (vw * scale).round() as i64;
        let plot_h = (vh * scale).round().max(1.0) as i64;
        let height = (TOP + plot_h + MARGIN).max(TOP + 150);
        Ok(Layout {
            width: opts.width,
            height: height as u32,
            view_min,
            view_max,
            scale,
            radius_px: (radius * scale).max(1.0),
            plot_x: MARGIN,
            plot_y: TOP,
            plot_w,
            plot_h,
        })
    }
}

/// Lower-left and upper-right corners of the particles in picture coordinates (right, up)
/// \[m\].
pub fn bounding_box(drawn: &[Projected]) -> ([f64; 2], [f64; 2]) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in drawn {
        for a in 0..2 {
            lo[a] = lo[a].min(p.pos[a]);
            hi[a] = hi[a].max(p.pos[a]);
        }
    }
    (lo, hi)
}

/// The per-particle values of `name` used for colouring (vectors by magnitude).
pub fn field_values(frame: &Frame, name: &str) -> Result<Vec<f64>, RenderError> {
    let Some(f) = frame.field(name) else {
        let available: Vec<&str> = frame.fields.iter().map(|f| f.name.as_str()).collect();
        return Err(RenderError::NoSuchField { name: name.into(), available: available.join(", ") });
    };
    Ok(match &f.data {
        FieldData::Scalar(v) => v.clone(),
        FieldData::Int(v) => v.iter().map(|&i| i as f64).collect(),
        FieldData::Vector(v) => {
            v.iter().map(|a| (0..frame.dim).map(|k| a[k] * a[k]).sum::<f64>().sqrt()).collect()
        }
        FieldData::SymTensor(_) => return Err(RenderError::TensorField(name.into())),
    })
}

/// Smallest and largest finite value (0, 1 if there is none).
pub fn value_range(values: &[f64]) -> (f64, f64) {
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
    if lo <= hi { (lo, hi) } else { (0.0, 1.0) }
}

/// The 1st to 99th percentile of the finite values (nearest rank; 0, 1 if there is none):
/// the automatic colour range, so that a few spikes (e.g. at wall particles) do not flatten
/// the colours of everything else.
pub fn robust_range(values: &[f64]) -> (f64, f64) {
    let mut v: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if v.is_empty() {
        return (0.0, 1.0);
    }
    v.sort_by(f64::total_cmp);
    let last = (v.len() - 1) as f64;
    (v[(0.01 * last).floor() as usize], v[(0.99 * last).ceil() as usize])
}

/// A number for a label: four significant digits, scientific outside 10⁻² ≤ |v| < 10⁵.
pub fn format_value(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-2..1e5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).clamp(0, 5) as usize;
        let s = format!("{v:.digits$}");
        if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
    } else {
        format!("{v:.3e}")
    }
}

/// Where the colour bar is (columns x0..x1, rows y0..y1) in a picture of `layout`.
pub fn colour_bar_rect(layout: &Layout) -> (i64, i64, i64, i64) {
    let x0 = layout.plot_x + layout.plot_w + 16;
    let y0 = layout.plot_y + 22;
    let h = (layout.height as i64 - y0 - 22).clamp(40, 300);
    (x0, y0, x0 + 20, y0 + h)
}

/// The values of `name` of the particles drawn, in frame order: what the automatic colour
/// range ([`robust_range`]) is taken over.
pub fn drawn_field_values(frame: &Frame, opts: &RenderOptions, name: &str) -> Result<Vec<f64>, RenderError> {
    let values = field_values(frame, name)?;
    let mut drawn: Vec<usize> = project(frame, opts.view_axis, opts.slice)?.iter().map(|p| p.index).collect();
    drawn.sort_unstable();
    Ok(drawn.into_iter().map(|i| values[i]).collect())
}

/// Draw `frame` into a new picture.
pub fn render(frame: &Frame, opts: &RenderOptions) -> Result<Image, RenderError> {
    if frame.is_empty() {
        return Err(RenderError::Empty);
    }
    let drawn = project(frame, opts.view_axis, opts.slice)?;
    let layout = Layout::for_particles(frame, &drawn, opts)?;
    let mut img = Image::new(layout.width, layout.height, WHITE);
    // Colours per particle, and the colour bar's range.
    let (colours, (lo, hi)): (Vec<Rgb>, (f64, f64)) = match &opts.colour_by {
        ColourBy::Phase => (
            frame.phase.iter().map(|&p| phase_colour(&frame.phase_names[p as usize], p as usize)).collect(),
            (0.0, 1.0),
        ),
        ColourBy::Field(name) => {
            let values = field_values(frame, name)?;
            let (lo, hi) = opts
                .range
                .unwrap_or_else(|| robust_range(&drawn.iter().map(|p| values[p.index]).collect::<Vec<_>>()));
            let span = if hi > lo { hi - lo } else { 1.0 };
            (values.iter().map(|v| colour_map((v - lo) / span)).collect(), (lo, hi))
        }
    };
    // Particles far to near, clipped to the plot.
    let mut plot = Image::new(layout.plot_w as u32, layout.plot_h as u32, WHITE);
    for p in &drawn {
        let (px, py) = layout.to_pixel(p.pos[0], p.pos[1]);
        let c = shade(colours[p.index], p.shade);
        plot.disc(px - layout.plot_x as f64, py - layout.plot_y as f64, layout.radius_px, c);
    }
    for y in 0..plot.height {
        for x in 0..plot.width {
            if let Some(c) = plot.get(x, y) {
                img.put(layout.plot_x + x as i64, layout.plot_y + y as i64, c);
            }
        }
    }
    img.stroke_rect(
        layout.plot_x - 1,
        layout.plot_y - 1,
        layout.plot_x + layout.plot_w + 1,
        layout.plot_y + layout.plot_h + 1,
        GREY,
    );
    // The time, and for a 3D frame the view (the short form if the long one does not fit).
    let time = format!("t = {} s", format_time(frame.time));
    img.text(MARGIN, 6, &time, 2, BLACK);
    if frame.dim == 3 {
        let x = MARGIN + 2 * text_width(&time) as i64 + 12;
        let long = view_label(opts.view_axis, opts.slice);
        let room = layout.width as i64 - MARGIN - x;
        let label = if text_width(&long) as i64 <= room { long } else { short_view_label(opts) };
        img.text(x, 10, &label, 1, BLACK);
    }
    // Colour bar or legend.
    let side_x = layout.plot_x + layout.plot_w + 16;
    match &opts.colour_by {
        ColourBy::Phase => {
            let mut y = layout.plot_y + 4;
            let mut seen = vec![false; frame.phase_names.len()];
            for p in &drawn {
                seen[frame.phase[p.index] as usize] = true;
            }
            for (k, name) in frame.phase_names.iter().enumerate().filter(|(k, _)| seen[*k]) {
                img.fill_rect(side_x, y, side_x + 12, y + 12, phase_colour(name, k));
                img.text(side_x + 18, y + 3, name, 1, BLACK);
                y += 18;
            }
        }
        ColourBy::Field(name) => {
            let unit = frame.field(name).map_or("", |f| f.unit.as_str());
            let title =
                if unit.is_empty() || unit == "-" { name.clone() } else { format!("{name} [{unit}]") };
            let title_x = (layout.width as i64 - MARGIN - text_width(&title) as i64).min(side_x);
            img.text(title_x.max(0), layout.plot_y + 4, &title, 1, BLACK);
            let (x0, y0, x1, y1) = colour_bar_rect(&layout);
            for y in y0..y1 {
                let s = 1.0 - (y - y0) as f64 / ((y1 - y0 - 1).max(1)) as f64;
                img.fill_rect(x0, y, x1, y + 1, colour_map(s));
            }
            img.stroke_rect(x0 - 1, y0 - 1, x1 + 1, y1 + 1, BLACK);
            img.text(x1 + 5, y0, &format_value(hi), 1, BLACK);
            img.text(x1 + 5, y1 - line_height(1), &format_value(lo), 1, BLACK);
        }
    }
    Ok(img)
}

/// `along y, slice y = 0.1 ± 0.01 m`: the view label for narrow pictures.
fn short_view_label(opts: &RenderOptions) -> String {
    match opts.slice {
        Some(s) => format!("along {}, slice {}", opts.view_axis, s.describe(opts.view_axis)),
        None => format!("along {}", opts.view_axis),
    }
}

/// The simulated time for the label: 4 decimals, scientific below 10⁻⁴ s.
fn format_time(t: f64) -> String {
    if t == 0.0 || t.abs() >= 1e-4 { format!("{t:.4}") } else { format!("{t:.3e}") }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels() {
        assert_eq!(format_value(1234.5678), "1235");
        assert_eq!(format_value(0.5), "0.5");
        assert_eq!(format_value(-12.25), "-12.25");
        assert_eq!(format_value(2.5e6), "2.500e6");
        assert_eq!(format_time(0.25), "0.2500");
        let mut v: Vec<f64> = (0..=200).map(f64::from).collect();
        v.push(1e9);
        v.push(f64::NAN);
        // 202 finite values (ranks 0..=201): ranks floor(2.01) = 2 and ceil(198.99) = 199.
        assert_eq!(robust_range(&v), (2.0, 199.0));
        assert_eq!(robust_range(&[]), (0.0, 1.0));
    }
}
