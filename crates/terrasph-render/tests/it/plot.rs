//! The XY plot: image size, a marker's colour at its data point, a log axis placing a decade
//! where it should, the frame and background, and the PNG written and read back.

use terrasph_render::colour::{BLACK, WHITE};
use terrasph_render::{LegendCorner, MarkerShape, XyPlot, png_bytes, write_png};

const BLUE: [u8; 3] = [0, 114, 178];
const ORANGE: [u8; 3] = [213, 94, 0];

fn plot() -> XyPlot {
    let mut p = XyPlot::new("Study: error against cost", "wall time [s]", "log₁₀ error [-]");
    p.x.log = true;
    p.y.log = true;
    p.x.range = Some((0.1, 100.0));
    p.y.range = Some((1e-3, 1.0));
    p.legend = LegendCorner::BottomRight;
    p.line("Pareto front", vec![(0.2, 0.5), (10.0, 0.01)], [136, 136, 136], true);
    p.markers("setting A", vec![(1.0, 0.1)], BLUE, MarkerShape::Circle, 8.0);
    p.markers("setting B", vec![(10.0, 0.01)], ORANGE, MarkerShape::Triangle, 8.0);
    p
}

#[test]
fn markers_land_on_their_data_points() {
    let p = plot();
    let img = p.render();
    assert_eq!((img.width, img.height), (1200, 800));
    // x = 1 is one decade of three from the left, y = 0.1 two thirds up from 10⁻³.
    let (l, t, r, b) = p.area();
    let (x, y) = p.to_pixel(1.0, 0.1).unwrap();
    assert!((x - (l as f64 + (r - l) as f64 / 3.0)).abs() < 1e-9, "{x}");
    assert!((y - (b as f64 - 2.0 * (b - t) as f64 / 3.0)).abs() < 1e-9, "{y}");
    assert_eq!(img.get(x as u32, y as u32), Some(BLUE));
    let (x, y) = p.to_pixel(10.0, 0.01).unwrap();
    // the triangle's centre, a little below its centroid
    assert_eq!(img.get(x as u32, (y + 2.0) as u32), Some(ORANGE));
    // background, frame
    assert_eq!(img.get(1, 1), Some(WHITE));
    assert_eq!(img.get(((l + r) / 2) as u32, b as u32), Some(BLACK));
    // non-positive values cannot go on a log axis
    assert_eq!(p.to_pixel(0.0, 0.1), None);
}

#[test]
fn png_is_written_and_reads_back() {
    let img = plot().render();
    let bytes = png_bytes(&img).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    let dir = std::env::temp_dir().join(format!("terrasph-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("plot.png");
    write_png(&path, &img).unwrap();
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (1200, 800));
    let p = plot();
    let (x, y) = p.to_pixel(1.0, 0.1).unwrap();
    let k = 3 * (y as usize * 1200 + x as usize);
    assert_eq!(&buf[k..k + 3], &BLUE);
    std::fs::remove_dir_all(&dir).unwrap();
}
