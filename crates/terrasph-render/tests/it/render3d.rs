//! 3D frames: the view axis (which particle covers which, where each lands), depth shading,
//! slices, the layout in picture coordinates, the errors, and a 3D CSV frame read back.

use terrasph_io::{Field, FieldData, Frame};
use terrasph_render::projection::{FAR_SHADE, shade};
use terrasph_render::{
    ColourBy, Layout, RenderOptions, Slice, ViewAxis, phase_colour, read_frame_csv, render,
};

const WHITE: [u8; 3] = [255, 255, 255];

fn water() -> [u8; 3] {
    phase_colour("water", 0)
}

fn soil() -> [u8; 3] {
    phase_colour("soil", 1)
}

/// Water (id 0) at (0, 0, 0) and soil (id 1) at (0, 0, 0.5): one above the other along z,
/// the soil nearer to a viewer looking along z. `soil_first` lists the soil first in the
/// frame, so that the drawing order cannot come from the frame order.
fn stacked(soil_first: bool) -> Frame {
    let mut f = Frame {
        time: 0.25,
        dim: 3,
        ids: vec![0, 1],
        phase: vec![0, 1],
        phase_names: vec!["water".into(), "soil".into()],
        positions: vec![[0.0, 0.0, 0.0], [0.0, 0.0, 0.5]],
        fields: vec![Field::new("pressure", "Pa", FieldData::Scalar(vec![1.0, 2.0]))],
        ..Frame::default()
    };
    if soil_first {
        f.ids.reverse();
        f.phase.reverse();
        f.positions.reverse();
        if let FieldData::Scalar(v) = &mut f.fields[0].data {
            v.reverse();
        }
    }
    f
}

fn opts(view_axis: ViewAxis, slice: Option<Slice>) -> RenderOptions {
    RenderOptions {
        view: Some(([-0.5, -0.5], [1.0, 1.0])),
        particle_radius: Some(0.1),
        view_axis,
        slice,
        ..RenderOptions::default()
    }
}

/// The colour at the picture point (right, up) \[m\].
fn colour_at(f: &Frame, o: &RenderOptions, right: f64, up: f64) -> [u8; 3] {
    let img = render(f, o).unwrap();
    let (px, py) = Layout::new(f, o).unwrap().to_pixel(right, up);
    img.get(px.floor() as u32, py.floor() as u32).unwrap()
}

#[test]
fn along_z_the_nearer_particle_covers_the_farther() {
    for soil_first in [false, true] {
        let f = stacked(soil_first);
        // The soil (z = 0.5) is the nearest: drawn last, unshaded.
        assert_eq!(colour_at(&f, &opts(ViewAxis::Z, None), 0.0, 0.0), soil(), "soil first: {soil_first}");
    }
}

#[test]
fn along_x_and_y_both_particles_show_with_z_up() {
    let f = stacked(false);
    // Along x the picture is (y, z): water at (0, 0), soil at (0, 0.5); both at depth 0.
    let o = opts(ViewAxis::X, None);
    assert_eq!(colour_at(&f, &o, 0.0, 0.0), water());
    assert_eq!(colour_at(&f, &o, 0.0, 0.5), soil());
    assert_eq!(colour_at(&f, &o, 0.0, 0.25), WHITE);
    // Along y the picture is (x, z): the same places.
    let o = opts(ViewAxis::Y, None);
    assert_eq!(colour_at(&f, &o, 0.0, 0.0), water());
    assert_eq!(colour_at(&f, &o, 0.0, 0.5), soil());
    // The soil is above the water: a smaller row.
    let layout = Layout::new(&f, &o).unwrap();
    assert!(layout.to_pixel(0.0, 0.5).1 < layout.to_pixel(0.0, 0.0).1);
}

#[test]
fn depth_darkens_the_farther_particles() {
    // Three water particles side by side in x, at z = 0 (farthest), 0.25 and 0.5 (nearest).
    let f = Frame {
        dim: 3,
        ids: vec![0, 1, 2],
        phase: vec![0, 0, 0],
        phase_names: vec!["water".into()],
        positions: vec![[0.0, 0.0, 0.0], [0.4, 0.0, 0.25], [0.8, 0.0, 0.5]],
        ..Frame::default()
    };
    let o = opts(ViewAxis::Z, None);
    let (far, mid, near) =
        (colour_at(&f, &o, 0.0, 0.0), colour_at(&f, &o, 0.4, 0.0), colour_at(&f, &o, 0.8, 0.0));
    assert_eq!(near, water());
    assert_eq!(far, shade(water(), FAR_SHADE));
    // 0.55 × (40, 110, 220) = (22, 60.5, 121), rounded.
    assert_eq!(far, [22, 61, 121]);
    // Halfway in depth: 1 − 0.45 / 2 = 0.775 of the colour (to the rounding of 0.5).
    for k in 0..3 {
        assert!(far[k] < mid[k] && mid[k] < near[k], "channel {k}: {far:?} {mid:?} {near:?}");
        assert!((mid[k] as f64 - 0.775 * near[k] as f64).abs() <= 0.5 + 1e-9, "channel {k}: {mid:?}");
    }
    // Along y the depth is y, the same for all three: nothing is shaded.
    let o = RenderOptions { view: Some(([-0.5, -0.5], [1.0, 1.0])), ..opts(ViewAxis::Y, None) };
    assert_eq!(colour_at(&f, &o, 0.0, 0.0), water());
}

#[test]
fn a_slice_keeps_only_its_particles() {
    let f = stacked(false);
    // Around the soil: only the soil, unshaded; the legend lists only the soil.
    let o = opts(ViewAxis::Z, Some(Slice { centre: 0.5, thickness: 0.1 }));
    assert_eq!(colour_at(&f, &o, 0.0, 0.0), soil());
    let img = render(&f, &o).unwrap();
    let layout = Layout::new(&f, &o).unwrap();
    let (sx, sy) = (layout.plot_x as u32 + layout.plot_w as u32 + 22, layout.plot_y as u32 + 10);
    assert_eq!(img.get(sx, sy), Some(soil()));
    assert_eq!(img.get(sx, sy + 18), Some(WHITE));
    // Around the water: the water shows, unshaded, where the soil covered it.
    let o = opts(ViewAxis::Z, Some(Slice { centre: 0.0, thickness: 0.1 }));
    assert_eq!(colour_at(&f, &o, 0.0, 0.0), water());
    // Along x a slice across x = 0 keeps both.
    let o = opts(ViewAxis::X, Some(Slice { centre: 0.0, thickness: 0.01 }));
    assert_eq!(colour_at(&f, &o, 0.0, 0.5), soil());
    // The automatic colour range is that of the particles drawn: one value, the low end.
    let o = RenderOptions {
        colour_by: ColourBy::Field("pressure".into()),
        ..opts(ViewAxis::Z, Some(Slice { centre: 0.5, thickness: 0.1 }))
    };
    let values = terrasph_render::render::drawn_field_values(&f, &o, "pressure").unwrap();
    assert_eq!(values, vec![2.0]);
    assert_eq!(colour_at(&f, &o, 0.0, 0.0), terrasph_render::colour_map(0.0));
}

#[test]
fn the_layout_uses_picture_coordinates() {
    // x from 0 to 1, y from 0 to 3, z from 0 to 2.
    let f = Frame {
        dim: 3,
        ids: vec![0, 1],
        phase: vec![0, 0],
        phase_names: vec!["water".into()],
        positions: vec![[0.0, 0.0, 0.0], [1.0, 3.0, 2.0]],
        ..Frame::default()
    };
    let o = RenderOptions { particle_radius: Some(0.05), view_axis: ViewAxis::Y, ..RenderOptions::default() };
    let l = Layout::new(&f, &o).unwrap();
    // Along y: x right, z up; grown by two radii.
    assert_eq!((l.view_min, l.view_max), ([-0.1, -0.1], [1.1, 2.1]));
    let o = RenderOptions { view_axis: ViewAxis::X, ..o };
    let l = Layout::new(&f, &o).unwrap();
    assert_eq!((l.view_min, l.view_max), ([-0.1, -0.1], [3.1, 2.1]));
    // The automatic radius in 3D: half of ∛(1 × 3 × 2 / 2) = ∛3 / 2 m.
    let o = RenderOptions { view_axis: ViewAxis::Z, particle_radius: None, ..RenderOptions::default() };
    let l = Layout::new(&f, &o).unwrap();
    let r = 0.5 * 3f64.cbrt();
    assert!((l.view_min[0] + 2.0 * r).abs() < 1e-12, "{:?}", l.view_min);
}

#[test]
fn a_3d_picture_names_its_view_and_a_2d_one_does_not() {
    // Black pixels right of the time (which ends at 8 + 2 × 71 = 150 px for "t = 0.2500 s").
    let black_right_of_time = |f: &Frame, o: &RenderOptions| {
        let img = render(f, o).unwrap();
        (0..26u32)
            .flat_map(|y| (160..800u32).map(move |x| (x, y)))
            .filter(|&(x, y)| img.get(x, y) == Some([0; 3]))
            .count()
    };
    let f = stacked(false);
    assert!(black_right_of_time(&f, &opts(ViewAxis::Y, Some(Slice { centre: 0.0, thickness: 0.1 }))) > 100);
    let flat = Frame { dim: 2, positions: vec![[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]], ..stacked(false) };
    assert_eq!(black_right_of_time(&flat, &opts(ViewAxis::Z, None)), 0);
}

#[test]
fn requests_for_3d_views_are_clear_errors() {
    let flat = Frame { dim: 2, positions: vec![[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]], ..stacked(false) };
    let e = render(&flat, &opts(ViewAxis::Y, None)).unwrap_err();
    assert_eq!(e.to_string(), "the frame is 2D: --view y needs a 3D frame");
    let e = Layout::new(&flat, &opts(ViewAxis::X, None)).unwrap_err();
    assert_eq!(e.to_string(), "the frame is 2D: --view x needs a 3D frame");
    let e = render(&flat, &opts(ViewAxis::Z, Some(Slice { centre: 0.0, thickness: 0.1 }))).unwrap_err();
    assert_eq!(e.to_string(), "the frame is 2D: --slice needs a 3D frame");
    let f = stacked(false);
    let e = render(&f, &opts(ViewAxis::Z, Some(Slice { centre: 2.0, thickness: 0.1 }))).unwrap_err();
    assert_eq!(
        e.to_string(),
        "the slice z = 2 ± 0.05 m holds no particle (the particles are at z = 0 to 0.5 m)"
    );
    let e = render(&f, &opts(ViewAxis::Z, Some(Slice { centre: 0.0, thickness: 0.0 }))).unwrap_err();
    assert_eq!(
        e.to_string(),
        "render options: slice centre 0 m and thickness 0 m must be finite and the thickness positive"
    );
    let e = render(&f, &opts(ViewAxis::Z, Some(Slice { centre: f64::NAN, thickness: 0.1 }))).unwrap_err();
    assert_eq!(
        e.to_string(),
        "render options: slice centre NaN m and thickness 0.1 m must be finite and the thickness positive"
    );
}

#[test]
fn a_saved_3d_csv_frame_reads_back() {
    let dir = std::env::temp_dir().join(format!("terrasph-render-csv3d-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = Frame {
        index: 2,
        step: 10,
        time: 0.5,
        dim: 3,
        ids: vec![0, 1],
        phase: vec![0, 1],
        phase_names: vec!["water".into(), "soil".into()],
        positions: vec![[0.0, 0.25, 0.5], [1.0, -0.125, 0.75]],
        fields: vec![
            Field::new("velocity", "m/s", FieldData::Vector(vec![[1.0, 2.0, 3.0], [0.0, 0.0, -4.0]])),
            Field::new("density", "kg/m^3", FieldData::Scalar(vec![1000.0, 1800.0])),
            Field::new("pressure", "Pa", FieldData::Scalar(vec![5.0, 6.0])),
        ],
    };
    let path = dir.join("frame_000002.csv");
    terrasph_io::write_csv_frame(&path, &f).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().nth(1), Some("id,phase,x,y,z,vx,vy,vz,rho,p"));
    let back = read_frame_csv(&path).unwrap();
    assert_eq!((back.index, back.step, back.time, back.dim), (2, 10, 0.5, 3));
    assert_eq!(back.positions, f.positions);
    assert_eq!(back.field("velocity"), f.field("velocity"));
    assert_eq!(back.field("density"), f.field("density"));
    assert_eq!(back.field("pressure"), f.field("pressure"));
    let o = RenderOptions { view_axis: ViewAxis::X, ..RenderOptions::default() };
    assert_eq!(render(&back, &o).unwrap(), render(&f, &o).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
}
