//! terrasph-render: pictures of particle frames.
//!
//! [`render()`] draws a [`terrasph_io::Frame`] as discs seen along z, coloured by phase (with
//! a legend) or by a field (viridis, with a colour bar), with the simulated time written
//! in a small built-in bitmap font. A 3D frame can be seen along x, y or z
//! ([`RenderOptions::view_axis`]; along x: y right, z up; along y: x right, z up; along z:
//! x right, y up), drawn far to near and darkened with depth (×1 nearest to ×0.55
//! farthest), or cut to a [`Slice`] across the view axis ([`projection`] has the details).
//! [`write_png`] saves a picture, [`GifWriter`] collects pictures into an animated GIF, and
//! [`read_frame_csv`] reads a saved CSV frame (2D or 3D) back so pictures can be made after
//! a run (`terrasph render OUT_DIR`). [`XyPlot`] draws the XY plots of
//! the validation and study reports (linear or log₁₀ axes, lines, markers, legend).
//!
//! ```
//! use terrasph_io::{Field, FieldData, Frame};
//! use terrasph_render::{ColourBy, RenderOptions, render};
//!
//! let frame = Frame {
//!     dim: 2,
//!     ids: vec![0, 1],
//!     phase: vec![0, 0],
//!     phase_names: vec!["water".into()],
//!     positions: vec![[0.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
//!     fields: vec![Field::new("pressure", "Pa", FieldData::Scalar(vec![0.0, 10.0]))],
//!     ..Frame::default()
//! };
//! let opts = RenderOptions { colour_by: ColourBy::Field("pressure".into()), ..RenderOptions::default() };
//! let image = render(&frame, &opts).unwrap();
//! assert_eq!(image.width, 800);
//! let png = terrasph_render::png_bytes(&image).unwrap();
//! assert_eq!(&png[1..4], b"PNG");
//! ```
#![deny(missing_docs)]

pub mod colour;
pub mod csv_input;
pub mod encode;
pub mod error;
pub mod font;
pub mod image;
pub mod plot;
pub mod projection;
pub mod render;

pub use colour::{Rgb, colour_map, phase_colour};
pub use csv_input::read_frame_csv;
pub use encode::{GifWriter, png_bytes, write_png};
pub use error::RenderError;
pub use image::Image;
pub use plot::{Axis, LegendCorner, MarkerShape, PlotSeries, SeriesStyle, XyPlot};
pub use projection::{Slice, ViewAxis};
pub use render::{ColourBy, Layout, RenderOptions, render};
