//! Seeing a 3D frame: the view axis, an optional slice, painter's order and depth shading.
//!
//! A picture is an orthographic view along one of the coordinate axes. Its horizontal
//! (right) and vertical (up) axes are
//!
//! | view axis | right | up | viewer on the side of | nearest particle |
//! |---|---|---|---|---|
//! | z (default) | x | y | +z | largest z |
//! | y | x | z | −y | smallest y |
//! | x | y | z | +x | largest x |
//!
//! so that every picture is right-handed and not mirrored (right × up points at the viewer),
//! along z it is the 2D picture (x right, y up, gravity −y in 2D scenes), and along x or y
//! z is up (gravity −z, as 3D scenes usually have it).
//!
//! Particles are drawn far to near (painter's order) so that near ones cover far ones; at
//! equal depth the larger id is drawn last, on top. Without a slice each colour is darkened
//! with depth by a factor linear in depth over the frame's depth range, from
//! [`NEAR_SHADE`] (1.0) for the nearest particle to [`FAR_SHADE`] (0.55) for the farthest.
//! A [`Slice`] keeps only the particles with |coordinate − centre| ≤ thickness / 2 along the
//! view axis (a particle on a face is kept) and draws them unshaded (a slice is thin: its
//! colours are the true ones).
//!
//! 2D frames are drawn as they always were: (x, y) in frame order, unshaded; a view axis
//! other than z or a slice on a 2D frame is an error.

use std::fmt;
use std::str::FromStr;

use crate::colour::Rgb;
use crate::error::RenderError;
use crate::render::format_value;
use terrasph_io::Frame;

/// Shading factor of the nearest particle of a 3D frame.
pub const NEAR_SHADE: f64 = 1.0;
/// Shading factor of the farthest particle of a 3D frame.
pub const FAR_SHADE: f64 = 0.55;

/// The axis a picture looks along (see the [module docs](self) for the picture's axes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ViewAxis {
    /// Along x: y to the right, z up, seen from +x.
    X,
    /// Along y: x to the right, z up, seen from −y.
    Y,
    /// Along z: x to the right, y up, seen from +z (the 2D picture).
    #[default]
    Z,
}

impl ViewAxis {
    /// The coordinate index of the axis (x 0, y 1, z 2).
    pub fn index(self) -> usize {
        match self {
            ViewAxis::X => 0,
            ViewAxis::Y => 1,
            ViewAxis::Z => 2,
        }
    }

    /// `x`, `y` or `z`.
    pub fn name(self) -> &'static str {
        ["x", "y", "z"][self.index()]
    }

    /// The coordinate indices shown to the right and up.
    pub fn picture_axes(self) -> (usize, usize) {
        match self {
            ViewAxis::X => (1, 2),
            ViewAxis::Y => (0, 2),
            ViewAxis::Z => (0, 1),
        }
    }

    /// The point `p` in picture coordinates (right, up) \[m\].
    pub fn project(self, p: &[f64; 3]) -> [f64; 2] {
        let (r, u) = self.picture_axes();
        [p[r], p[u]]
    }

    /// How far `p` is from the viewer along the view axis, up to a constant \[m\]: larger is
    /// farther (−z along z, y along y, −x along x).
    pub fn depth(self, p: &[f64; 3]) -> f64 {
        match self {
            ViewAxis::Y => p[1],
            a => -p[a.index()],
        }
    }
}

impl fmt::Display for ViewAxis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ViewAxis {
    type Err = String;

    /// `x`, `y` or `z` (either case).
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "x" => Ok(ViewAxis::X),
            "y" => Ok(ViewAxis::Y),
            "z" => Ok(ViewAxis::Z),
            _ => Err(format!("`{s}` is not a view axis: x, y or z")),
        }
    }
}

/// A slab across the view axis: the particles with |coordinate − centre| ≤ thickness / 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slice {
    /// Middle of the slab along the view axis \[m\].
    pub centre: f64,
    /// Full thickness of the slab \[m\], positive.
    pub thickness: f64,
}

impl Slice {
    /// Whether the coordinate `c` \[m\] (along the view axis) is in the slab; a particle on a
    /// face is in it (to 10⁻⁹ of the thickness, so that a layer of particles exactly on a
    /// face is not lost to rounding).
    pub fn contains(&self, c: f64) -> bool {
        (c - self.centre).abs() <= 0.5 * self.thickness * (1.0 + 2e-9)
    }

    /// `z = 0.1 ± 0.01 m` for the view axis z.
    pub fn describe(&self, axis: ViewAxis) -> String {
        format!("{axis} = {} ± {} m", format_value(self.centre), format_value(0.5 * self.thickness))
    }
}

/// One particle as drawn: its index in the frame, picture coordinates and shading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projected {
    /// Index of the particle in the frame.
    pub index: usize,
    /// Picture coordinates (right, up) \[m\].
    pub pos: [f64; 2],
    /// Distance from the viewer up to a constant \[m\] (0 in 2D).
    pub depth: f64,
    /// Colour factor, [`FAR_SHADE`] to [`NEAR_SHADE`] (1 in 2D and in a slice).
    pub shade: f64,
}

/// Whether frames of `dim` dimensions can be seen along `axis` (within `slice`): the slice
/// finite with a positive thickness, and a 2D frame only along z without a slice. What
/// [`project`] checks first; a caller can check before it has a frame.
pub fn check_view(dim: usize, axis: ViewAxis, slice: Option<Slice>) -> Result<(), RenderError> {
    if let Some(s) = slice
        && !(s.centre.is_finite() && s.thickness.is_finite() && s.thickness > 0.0)
    {
        return Err(RenderError::Options(format!(
            "slice centre {} m and thickness {} m must be finite and the thickness positive",
            s.centre, s.thickness
        )));
    }
    if dim != 3 {
        if axis != ViewAxis::Z {
            return Err(RenderError::Needs3d(format!("--view {axis}")));
        }
        if slice.is_some() {
            return Err(RenderError::Needs3d("--slice".into()));
        }
    }
    Ok(())
}

/// The particles of `frame` to draw along `axis` (within `slice`, if any), in drawing order.
pub fn project(frame: &Frame, axis: ViewAxis, slice: Option<Slice>) -> Result<Vec<Projected>, RenderError> {
    check_view(frame.dim, axis, slice)?;
    if frame.dim != 3 {
        let flat =
            |(index, p): (usize, &[f64; 3])| Projected { index, pos: [p[0], p[1]], depth: 0.0, shade: 1.0 };
        return Ok(frame.positions.iter().enumerate().map(flat).collect());
    }
    let a = axis.index();
    let mut drawn: Vec<Projected> = frame
        .positions
        .iter()
        .enumerate()
        .filter(|(_, p)| slice.is_none_or(|s| s.contains(p[a])))
        .map(|(index, p)| Projected { index, pos: axis.project(p), depth: axis.depth(p), shade: 1.0 })
        .collect();
    if drawn.is_empty()
        && let Some(s) = slice
    {
        let (lo, hi) = crate::render::value_range(&frame.positions.iter().map(|p| p[a]).collect::<Vec<_>>());
        return Err(RenderError::EmptySlice {
            slice: s.describe(axis),
            range: format!("{axis} = {} to {} m", format_value(lo), format_value(hi)),
        });
    }
    // Far to near; at equal depth by id, so the larger id is drawn last.
    drawn.sort_by(|p, q| q.depth.total_cmp(&p.depth).then(frame.ids[p.index].cmp(&frame.ids[q.index])));
    if slice.is_none() {
        let depths: Vec<f64> = drawn.iter().map(|p| p.depth).collect();
        let (near, far) = crate::render::value_range(&depths);
        if far > near {
            for p in &mut drawn {
                let s = ((p.depth - near) / (far - near)).clamp(0.0, 1.0);
                p.shade = NEAR_SHADE + s * (FAR_SHADE - NEAR_SHADE);
            }
        }
    }
    Ok(drawn)
}

/// `c` darkened by the factor `shade` (1 leaves it as it is).
pub fn shade(c: Rgb, shade: f64) -> Rgb {
    c.map(|v| (v as f64 * shade).round().clamp(0.0, 255.0) as u8)
}

/// The view written beside the time in a picture of a 3D frame: `view along y (x right,
/// z up)` and `, slice y = 0.1 ± 0.01 m`.
pub fn view_label(axis: ViewAxis, slice: Option<Slice>) -> String {
    let (r, u) = axis.picture_axes();
    let names = ["x", "y", "z"];
    let mut label = format!("view along {axis} ({} right, {} up)", names[r], names[u]);
    if let Some(s) = slice {
        label.push_str(&format!(", slice {}", s.describe(axis)));
    }
    label
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picture_axes_are_right_handed() {
        // right × up points at the viewer: the depth falls towards the viewer.
        for axis in [ViewAxis::X, ViewAxis::Y, ViewAxis::Z] {
            let (r, u) = axis.picture_axes();
            let (mut er, mut eu) = ([0.0; 3], [0.0; 3]);
            er[r] = 1.0;
            eu[u] = 1.0;
            let toward =
                [er[1] * eu[2] - er[2] * eu[1], er[2] * eu[0] - er[0] * eu[2], er[0] * eu[1] - er[1] * eu[0]];
            assert!(axis.depth(&toward) < 0.0, "{axis}");
            assert_eq!(axis.depth(&er), 0.0);
        }
        assert_eq!(ViewAxis::Y.project(&[1.0, 2.0, 3.0]), [1.0, 3.0]);
        assert_eq!(ViewAxis::X.project(&[1.0, 2.0, 3.0]), [2.0, 3.0]);
        assert_eq!("Y".parse::<ViewAxis>(), Ok(ViewAxis::Y));
        assert_eq!("w".parse::<ViewAxis>().unwrap_err(), "`w` is not a view axis: x, y or z");
    }

    #[test]
    fn shading_and_labels() {
        assert_eq!(shade([200, 100, 0], 1.0), [200, 100, 0]);
        assert_eq!(shade([200, 100, 0], 0.55), [110, 55, 0]);
        let s = Slice { centre: 0.1, thickness: 0.02 };
        assert!(s.contains(0.11) && s.contains(0.09) && !s.contains(0.111));
        assert_eq!(view_label(ViewAxis::Y, Some(s)), "view along y (x right, z up), slice y = 0.1 ± 0.01 m");
        assert_eq!(view_label(ViewAxis::Z, None), "view along z (x right, y up)");
    }
}
