//! The renderer's output: picture size, colours of known particles at known pixels, the
//! colour bar, PNG and GIF files, and a CSV frame read back.

use terrasph_io::{Field, FieldData, Frame};
use terrasph_render::{
    ColourBy, GifWriter, Layout, RenderOptions, colour_map, phase_colour, read_frame_csv, render, write_png,
};

/// Water at (0, 0), soil at (1, 0), a wall particle at (0.5, 1); pressure 0, 5, 10 Pa.
fn frame() -> Frame {
    Frame {
        index: 4,
        step: 77,
        time: 0.125,
        dim: 2,
        ids: vec![0, 1, 2],
        phase: vec![0, 1, 2],
        phase_names: vec!["water".into(), "soil".into(), "wall".into()],
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 1.0, 0.0]],
        fields: vec![
            Field::new("pressure", "Pa", FieldData::Scalar(vec![0.0, 5.0, 10.0])),
            Field::new(
                "velocity",
                "m/s",
                FieldData::Vector(vec![[3.0, 4.0, 0.0], [0.0, 0.0, 0.0], [0.0, 2.5, 0.0]]),
            ),
        ],
    }
}

fn opts(colour_by: ColourBy) -> RenderOptions {
    RenderOptions {
        width: 800,
        view: Some(([-0.5, -0.5], [1.5, 1.5])),
        particle_radius: Some(0.1),
        colour_by,
        ..RenderOptions::default()
    }
}

fn pixel_of(layout: &Layout, x: f64, y: f64) -> (u32, u32) {
    let (px, py) = layout.to_pixel(x, y);
    (px.floor() as u32, py.floor() as u32)
}

#[test]
fn size_follows_width_and_view() {
    let f = frame();
    let o = opts(ColourBy::Phase);
    let img = render(&f, &o).unwrap();
    // 800 px wide: 8 px margins and a 120 px side column leave a 664 px plot for 2 m, so
    // 332 px/m; the 2 m tall view is 664 px, plus 26 px for the time and 8 px below.
    assert_eq!((img.width, img.height), (800, 698));
    assert_eq!(img.pixels.len(), 800 * 698);
    let layout = Layout::new(&f, &o).unwrap();
    assert!((layout.scale - 332.0).abs() < 1e-9);
    assert!((layout.radius_px - 33.2).abs() < 1e-9);
    assert_eq!(pixel_of(&layout, -0.5, 1.5), (8, 26));
}

#[test]
fn particles_are_coloured_by_phase() {
    let f = frame();
    let o = opts(ColourBy::Phase);
    let img = render(&f, &o).unwrap();
    let layout = Layout::new(&f, &o).unwrap();
    for (k, (x, y)) in [(0.0, 0.0), (1.0, 0.0), (0.5, 1.0)].into_iter().enumerate() {
        let want = phase_colour(&f.phase_names[k], k);
        let (px, py) = pixel_of(&layout, x, y);
        assert_eq!(img.get(px, py), Some(want), "particle {k} centre");
        // 30 px from the centre is still inside the 33.2 px disc; 36 px is outside.
        assert_eq!(img.get(px + 30, py), Some(want), "particle {k} inside");
        assert_eq!(img.get(px + 36, py), Some([255, 255, 255]), "particle {k} outside");
    }
    assert_eq!(phase_colour("water", 0), [40, 110, 220]);
    // Between the particles: background.
    let (px, py) = pixel_of(&layout, 0.5, 0.0);
    assert_eq!(img.get(px, py), Some([255, 255, 255]));
    // The time is written in black in the band above the plot.
    let black = (0..26)
        .flat_map(|y| (0..200).map(move |x| (x, y)))
        .filter(|&(x, y)| img.get(x, y) == Some([0, 0, 0]));
    assert!(black.count() > 100);
    // The legend swatches, in phase order, right of the plot.
    for k in 0..3 {
        let swatch =
            img.get(layout.plot_x as u32 + layout.plot_w as u32 + 22, layout.plot_y as u32 + 10 + 18 * k);
        assert_eq!(swatch, Some(phase_colour(&f.phase_names[k as usize], k as usize)));
    }
}

#[test]
fn particles_are_coloured_by_field_with_a_colour_bar() {
    let f = frame();
    let o = opts(ColourBy::Field("pressure".into()));
    let img = render(&f, &o).unwrap();
    let layout = Layout::new(&f, &o).unwrap();
    for (k, (x, y)) in [(0.0, 0.0), (1.0, 0.0), (0.5, 1.0)].into_iter().enumerate() {
        let (px, py) = pixel_of(&layout, x, y);
        assert_eq!(img.get(px, py), Some(colour_map(k as f64 / 2.0)), "particle {k}");
    }
    let (x0, y0, x1, y1) = terrasph_render::render::colour_bar_rect(&layout);
    let mid = ((x0 + x1) / 2) as u32;
    assert_eq!(img.get(mid, y0 as u32), Some(colour_map(1.0)));
    assert_eq!(img.get(mid, (y1 - 1) as u32), Some(colour_map(0.0)));
    // A fixed range: 10 Pa at the top of [0, 20] is the middle colour.
    let o = RenderOptions { range: Some((0.0, 20.0)), ..o };
    let img = render(&f, &o).unwrap();
    let (px, py) = pixel_of(&layout, 0.5, 1.0);
    assert_eq!(img.get(px, py), Some(colour_map(0.5)));
    // A vector field colours by magnitude: 5, 0, 2.5 m/s.
    let img = render(&f, &opts(ColourBy::Field("velocity".into()))).unwrap();
    let (px, py) = pixel_of(&layout, 0.5, 1.0);
    assert_eq!(img.get(px, py), Some(colour_map(0.5)));
}

#[test]
fn bad_requests_are_errors_not_panics() {
    let f = frame();
    let e = render(&f, &opts(ColourBy::Field("temperature".into()))).unwrap_err();
    assert_eq!(e.to_string(), "the frame has no field \"temperature\" (it has: pressure, velocity)");
    let e = render(&Frame { dim: 2, ..Frame::default() }, &RenderOptions::default()).unwrap_err();
    assert_eq!(e.to_string(), "the frame has no particles");
    let e = render(&f, &RenderOptions { width: 10, ..RenderOptions::default() }).unwrap_err();
    assert_eq!(e.to_string(), "render options: width 10 px is too small (at least 152 px)");
}

#[test]
fn png_and_gif_files() {
    let dir = std::env::temp_dir().join(format!("terrasph-render-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = frame();
    let o = opts(ColourBy::Phase);
    let img = render(&f, &o).unwrap();
    let path = dir.join("a.png");
    write_png(&path, &img).unwrap();
    // Decode the file and compare with the picture.
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (800, 698));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(&buf[..info.buffer_size()], &img.rgb_bytes()[..]);

    let gif_path = dir.join("a.gif");
    let mut gif = GifWriter::create(&gif_path, img.width, img.height, 0.1).unwrap();
    gif.push(&img).unwrap();
    gif.push(&img).unwrap();
    gif.finish().unwrap();
    let bytes = std::fs::read(&gif_path).unwrap();
    assert_eq!(&bytes[..6], b"GIF89a");
    assert_eq!(u16::from_le_bytes([bytes[6], bytes[7]]), 800);
    assert_eq!(u16::from_le_bytes([bytes[8], bytes[9]]), 698);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_saved_csv_frame_renders_like_the_frame() {
    let dir = std::env::temp_dir().join(format!("terrasph-render-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = frame();
    let path = dir.join("frame_000004.csv");
    terrasph_io::write_csv_frame(&path, &f).unwrap();
    let back = read_frame_csv(&path).unwrap();
    assert_eq!((back.index, back.step, back.time), (4, 77, 0.125));
    assert_eq!(back.positions, f.positions);
    assert_eq!(back.phase_names, f.phase_names);
    assert_eq!(back.field("pressure"), f.field("pressure"));
    assert_eq!(back.field("velocity"), f.field("velocity"));
    for c in [ColourBy::Phase, ColourBy::Field("pressure".into())] {
        assert_eq!(render(&back, &opts(c.clone())).unwrap(), render(&f, &opts(c)).unwrap());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
