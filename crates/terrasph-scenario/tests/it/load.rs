//! Loading files: parse errors, read errors, the shipped example, and the
//! report of validation problems.

use crate::common::*;
use terrasph_scenario::*;

#[test]
fn minimal_example_parses_and_validates() {
    let s = load(&data("minimal.ron"), &[]).expect("minimal.ron loads");
    assert_eq!(s.version, 1);
    assert_eq!(s.name, "minimal");
    assert_eq!(s.resolution.dx, 0.01);
    assert_eq!(s.time.dt_max, Some(0.001));
    assert_eq!(s.bodies.len(), 1);
    assert_eq!(s.walls[0].name, "box");
    assert_eq!(s.walls[0].model, WallModel::Particles { layers: 3, no_slip: true });
    match s.material("water") {
        Some(Material::Water(w)) => {
            assert_eq!(w.density, 1000.0);
            assert_eq!(w.viscosity, 1.0e-3);
            assert_eq!(w.sound_speed, SoundSpeed::Auto);
        }
        other => panic!("expected water, got {other:?}"),
    }
    assert_eq!(fill_shape(&s.bodies[0].shape, s.resolution.dx).len(), 20 * 40);
}

#[test]
fn defaults_apply_when_fields_are_left_out() {
    let text = r#"(
        version: 1,
        name: "bare",
        resolution: (dx: 0.1),
        time: (end: 1.0),
        materials: { "w": Water(density: 1000.0), "s": Soil(density: 1800.0,
            youngs_modulus: 1e6, poisson_ratio: 0.3, friction_angle: 30.0) },
        bodies: [(material: "w", shape: Rectangle(min: (0.0, 0.0), max: (1.0, 1.0)))],
        walls: [(points: [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0)], model: Particles())],
        output: (every: 0.1),
    )"#;
    let s = load_str(text, "bare.ron", &[]).expect("loads");
    assert_eq!(s.description, "");
    assert_eq!(s.gravity, (0.0, -9.81).into());
    assert_eq!(s.resolution.h_over_dx, 1.3);
    assert_eq!(s.time.cfl, 0.25);
    assert_eq!((s.time.dt_max, s.time.dt_fixed, s.time.max_steps), (None, None, None));
    assert_eq!(s.numerics.kernel, KernelKind::CubicSpline);
    assert_eq!(s.numerics.density, DensityMode::Continuity);
    assert_eq!(s.periodic, Periodic::default());
    assert_eq!(s.domain, None);
    assert!(s.probes.is_empty());
    assert!(s.output.vtu && s.output.csv);
    let b = &s.bodies[0];
    assert_eq!(b.velocity, (0.0, 0.0).into());
    assert!(b.hydrostatic);
    assert_eq!(s.walls[0].model, WallModel::Particles { layers: 3, no_slip: true });
    assert_eq!(s.walls[0].friction_angle, 0.0);
    let Some(Material::Water(w)) = s.material("w") else { panic!() };
    assert_eq!(w.viscosity, 0.0);
    assert_eq!(w.viscosity_model, ViscosityModel::Newtonian);
    assert_eq!(w.sound_speed, SoundSpeed::Auto);
    assert_eq!(w.typical_speed, None);
    assert_eq!((w.tait_gamma, w.alpha, w.beta), (7.0, 0.01, 0.0));
    let Some(Material::Soil(soil)) = s.material("s") else { panic!() };
    assert_eq!((soil.cohesion, soil.dilatancy_angle), (0.0, 0.0));
    assert_eq!(soil.yield_criterion, YieldCriterion::MohrCoulomb);
    assert_eq!((soil.alpha, soil.beta, soil.artificial_stress), (1.0, 1.0, 0.0));
    assert_eq!((soil.bulk_modulus, soil.k0, soil.porosity, soil.permeability), (None, None, None, None));
    assert!((soil.k0() - 0.5).abs() < 1e-12);
    assert!((soil.bulk_modulus() - 1e6 / 1.2).abs() < 1e-6);
    assert_eq!(soil.viscosity_switch, ViscositySwitch::Balsara);
    assert_eq!(soil.compaction_limit, Some(0.05));
    // the paper's model: the compaction limit off, by `None` in the file or by an override
    let off = text.replace("friction_angle: 30.0)", "friction_angle: 30.0, compaction_limit: None)");
    let s = load_str(&off, "bare.ron", &[]).expect("loads");
    let Some(Material::Soil(soil)) = s.material("s") else { panic!() };
    assert_eq!(soil.compaction_limit, None);
    let s = load_str(text, "bare.ron", &["materials.s.compaction_limit=None".to_string()]).expect("loads");
    let Some(Material::Soil(soil)) = s.material("s") else { panic!() };
    assert_eq!(soil.compaction_limit, None);
}

#[test]
fn optional_values_need_no_some_and_enable_line_is_accepted() {
    let text = minimal_text().replace("dt_max: 0.001", "dt_max: Some(0.002)");
    assert_eq!(parse_str(&text, "x").unwrap().time.dt_max, Some(0.002));
    let text = format!("#![enable(implicit_some)]\n{}", minimal_text());
    assert_eq!(parse_str(&text, "x").unwrap().time.dt_max, Some(0.001));
    let text = minimal_text().replace("sound_speed: Auto", "sound_speed: Fixed(30.0)");
    let s = parse_str(&text, "x").unwrap();
    let Some(Material::Water(w)) = s.material("water") else { panic!() };
    assert_eq!(w.sound_speed, SoundSpeed::Fixed(30.0));
}

#[test]
fn malformed_file_reports_line_and_column() {
    // Drop the comma after `version: 1` (line 12 of the example).
    let text = minimal_text().replace("version: 1,", "version: 1");
    let err = parse_str(&text, "assets/x.ron").unwrap_err();
    assert_eq!(err.to_string(), "assets/x.ron:13:5: Expected comma");
    match err {
        ScenarioError::Parse { line, column, .. } => assert_eq!((line, column), (13, 5)),
        other => panic!("{other:?}"),
    }
}

#[test]
fn unknown_field_names_the_field_and_the_place() {
    let text = minimal_text().replace("viscosity: 1.0e-3", "viscosty: 1.0e-3");
    let err = parse_str(&text, "assets/x.ron").unwrap_err();
    assert_eq!(
        err.to_string(),
        "assets/x.ron:38:21: Unexpected field named `viscosty` in `Water`, expected one of \
         `density`, `viscosity`, `viscosity_model`, `sound_speed`, `typical_speed`, \
         `tait_gamma`, `cavitation_pressure`, `alpha`, or `beta` instead"
    );
}

#[test]
fn wrong_type_and_missing_field_and_unknown_variant() {
    let text = minimal_text().replace("end: 1.0", "end: \"one\"");
    assert_eq!(parse_str(&text, "x.ron").unwrap_err().to_string(), "x.ron:23:14: Expected float");
    let text = minimal_text().replace("dx: 0.01,", "");
    assert_eq!(
        parse_str(&text, "x.ron").unwrap_err().to_string(),
        "x.ron:20:5: Unexpected missing field named `dx` in `Resolution`"
    );
    let text = minimal_text().replace("kernel: CubicSpline", "kernel: Cubic");
    assert_eq!(
        parse_str(&text, "x.ron").unwrap_err().to_string(),
        "x.ron:31:22: Unexpected variant named `Cubic` in enum `KernelKind`, expected either \
         `CubicSpline` or `WendlandC2` instead"
    );
}

#[test]
fn missing_file() {
    let err = load(std::path::Path::new("/x/y.ron"), &[]).unwrap_err();
    assert_eq!(err.to_string(), "cannot read scenario /x/y.ron: No such file or directory (os error 2)");
    assert!(matches!(err, ScenarioError::Read { .. }));
}

#[test]
fn negative_density_exact_message() {
    let text = minimal_text().replace("density: 1000.0", "density: -1000.0");
    let err = load_str(&text, "tank.ron", &[]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "tank.ron: 1 problem found\n\
         tank.ron: materials.water.density: density must be positive, got -1000 kg/m³"
    );
    let ScenarioError::Invalid { problems, .. } = err else { panic!() };
    assert_eq!(problems[0].rule, "density > 0");
}

#[test]
fn poisson_half_exact_message() {
    let mut s = with_sand();
    let Some(Material::Soil(soil)) = s.materials.get_mut("sand") else { panic!() };
    soil.poisson_ratio = 0.5;
    let p = validate(&s).unwrap_err();
    assert_eq!(single(&p, "materials.sand.poisson_ratio"), "Poisson ratio must be in [0, 0.5), got 0.5");
    assert_eq!(p[0].to_string(), "materials.sand.poisson_ratio: Poisson ratio must be in [0, 0.5), got 0.5");
}

#[test]
fn body_outside_walls_exact_message() {
    let p = problems_after(minimal(), |s| {
        s.bodies[0].shape = Shape::Rectangle { min: (0.9, 0.0), max: (1.2, 0.4) }
    });
    assert_eq!(
        single(&p, "bodies[0].shape"),
        "body lies outside the walls: its bounding box (0.9, 0)–(1.2, 0.4) m is not within \
         the walls' bounding box (-0.005, -0.005)–(1.005, 0.605) m"
    );
    assert_eq!(p[0].rule, "inside walls");
    // open at the top: a column taller than the walls is fine under gravity along −y
    let p = problems_after(minimal(), |s| {
        s.bodies[0].shape = Shape::Rectangle { min: (0.1, 0.0), max: (0.3, 0.9) }
    });
    assert!(p.iter().all(|p| p.rule != "inside walls"), "{p:?}");
}

#[test]
fn all_problems_are_listed_at_once() {
    let text = minimal_text()
        .replace("dx: 0.01", "dx: -0.01")
        .replace("end: 1.0", "end: 0.0")
        .replace("material: \"water\"", "material: \"watr\"");
    let err = load_str(&text, "three.ron", &[]).unwrap_err();
    let ScenarioError::Invalid { source_name, problems } = &err else { panic!("{err}") };
    assert_eq!(source_name, "three.ron");
    assert_eq!(problems.len(), 3, "{problems:#?}");
    assert_eq!(
        err.to_string(),
        "three.ron: 3 problems found\n\
         three.ron: resolution.dx: particle spacing dx must be positive, got -0.01 m\n\
         three.ron: time.end: end time must be positive, got 0 s\n\
         three.ron: bodies[0].material: unknown material `watr`; known materials: water"
    );
}

#[test]
fn overrides_are_applied_before_validation() {
    let path = data("minimal.ron");
    let s = load(&path, &["time.end=0.5".into(), "resolution.dx=0.02".into()]).unwrap();
    assert_eq!((s.time.end, s.resolution.dx), (0.5, 0.02));
    // An override can make a valid file invalid ...
    let err = load(&path, &["time.end=-1".into()]).unwrap_err();
    assert!(err.to_string().ends_with("time.end: end time must be positive, got -1 s"), "{err}");
    // ... and an invalid one valid.
    let text = minimal_text().replace("end: 1.0", "end: -1.0");
    assert!(load_str(&text, "x", &[]).is_err());
    assert_eq!(load_str(&text, "x", &["time.end=2".into()]).unwrap().time.end, 2.0);
    // A bad override is reported as such.
    let err = load(&path, &["time.edn=0.5".into()]).unwrap_err();
    assert!(matches!(err, ScenarioError::Override { .. }));
}

#[test]
fn to_ron_string_round_trips() {
    let s = with_sand();
    let text = to_ron_string(&s);
    assert_eq!(parse_str(&text, "copy.ron").unwrap(), s);
    // Every field is written, so the copy records the resolved set-up.
    for field in ["h_over_dx", "dt_fixed", "max_steps", "tait_gamma", "yield_criterion", "k0"] {
        assert!(text.contains(field), "{field} missing from\n{text}");
    }
    // Also through a file, with load.
    let dir = std::env::temp_dir().join(format!("terrasph-scenario-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("copy.ron");
    std::fs::write(&file, &text).unwrap();
    assert_eq!(load(&file, &[]).unwrap(), s);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn non_finite_values_survive_the_round_trip_and_are_reported() {
    let text = minimal_text().replace("viscosity: 1.0e-3", "viscosity: NaN");
    let s = parse_str(&text, "x").unwrap();
    let back = parse_str(&to_ron_string(&s), "x").unwrap();
    let Some(Material::Water(w)) = back.material("water") else { panic!() };
    assert!(w.viscosity.is_nan());
    let p = validate(&s).unwrap_err();
    assert_eq!(single(&p, "materials.water.viscosity"), "viscosity must be a finite number, got NaN");
}
