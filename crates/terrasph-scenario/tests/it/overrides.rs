//! `--set PATH=VALUE` overrides.

use crate::common::*;
use terrasph_scenario::*;

fn set(s: &mut Scenario, o: &str) -> Result<(), String> {
    apply_override(s, o).map_err(|e| e.to_string())
}

fn water(s: &Scenario) -> &Water {
    match s.material("water") {
        Some(Material::Water(w)) => w,
        _ => panic!("no water"),
    }
}

#[test]
fn time_end() {
    let mut s = minimal();
    set(&mut s, "time.end=0.5").unwrap();
    assert_eq!(s.time.end, 0.5);
    // Everything else is untouched.
    let mut expect = minimal();
    expect.time.end = 0.5;
    assert_eq!(s, expect);
    // Integers are fine for floats; whitespace around `=` too.
    set(&mut s, " time.end = 2 ").unwrap();
    assert_eq!(s.time.end, 2.0);
}

#[test]
fn field_inside_an_enum_variant_with_or_without_its_name() {
    let mut s = minimal();
    set(&mut s, "materials.water.viscosity=0.5").unwrap();
    assert_eq!(water(&s).viscosity, 0.5);
    set(&mut s, "materials.water.Water.viscosity=0.25").unwrap();
    assert_eq!(water(&s).viscosity, 0.25);
    set(&mut s, "walls.0.model.Particles.layers=4").unwrap();
    set(&mut s, "walls[0].model.no_slip=false").unwrap();
    assert_eq!(s.walls[0].model, WallModel::Particles { layers: 4, no_slip: false });
    set(&mut s, "bodies.0.shape.max=(0.3, 0.5)").unwrap();
    set(&mut s, "bodies.0.shape.Rectangle.min.y=0.1").unwrap();
    assert_eq!(s.bodies[0].shape, Shape::Rectangle { min: (0.0, 0.1), max: (0.3, 0.5) });
    set(&mut s, "probes.1.x=0.8").unwrap();
    assert_eq!(
        s.probes[1],
        Probe::WaterLevel { name: "h_right".into(), x: 0.8, z: None, method: LevelMethod::Top }
    );
}

#[test]
fn whole_values_and_variants() {
    let mut s = minimal();
    set(&mut s, "bodies.0.velocity=(1.0, -2.0)").unwrap();
    assert_eq!(s.bodies[0].velocity, (1.0, -2.0).into());
    set(&mut s, "gravity.y=-10").unwrap();
    set(&mut s, "gravity.0=0.5").unwrap();
    assert_eq!(s.gravity, (0.5, -10.0).into());
    set(&mut s, "numerics.kernel=WendlandC2").unwrap();
    assert_eq!(s.numerics.kernel, KernelKind::WendlandC2);
    set(&mut s, "materials.water.sound_speed=Fixed(1480.0)").unwrap();
    assert_eq!(water(&s).sound_speed, SoundSpeed::Fixed(1480.0));
    set(&mut s, "materials.water.sound_speed.Fixed=40").unwrap();
    assert_eq!(water(&s).sound_speed, SoundSpeed::Fixed(40.0));
    set(&mut s, "materials.water.sound_speed=Auto").unwrap();
    assert_eq!(water(&s).sound_speed, SoundSpeed::Auto);
    set(&mut s, "walls.0.model=Repulsive(strength: 50.0)").unwrap();
    assert_eq!(s.walls[0].model, WallModel::Repulsive { strength: Some(50.0) });
    set(&mut s, "walls.0.model.Repulsive=(strength: 60.0)").unwrap();
    assert_eq!(s.walls[0].model, WallModel::Repulsive { strength: Some(60.0) });
    set(&mut s, "walls.0.model=Particles()").unwrap();
    assert_eq!(s.walls[0].model, WallModel::default());
    set(&mut s, r#"name="dam break""#).unwrap();
    assert_eq!(s.name, "dam break");
    // A bare word for a text field is taken as text.
    set(&mut s, "name=dam_break_2").unwrap();
    assert_eq!(s.name, "dam_break_2");
    set(&mut s, "probes.3.wall=box").unwrap();
    set(&mut s, "output.vtu=false").unwrap();
    assert!(!s.output.vtu);
}

#[test]
fn adding_map_entries_and_list_elements() {
    let mut s = minimal();
    set(
        &mut s,
        r#"materials.sand=Soil(density: 1800.0, youngs_modulus: 1e6, poisson_ratio: 0.3, friction_angle: 30.0)"#,
    )
    .unwrap();
    assert!(matches!(s.material("sand"), Some(Material::Soil(x)) if x.friction_angle == 30.0));
    set(&mut s, r#"bodies.1=(material: "sand", shape: Rectangle(min: (0.5, 0.0), max: (0.7, 0.1)))"#)
        .unwrap();
    assert_eq!(s.bodies.len(), 2);
    assert_eq!(s.bodies[1].material, "sand");
    set(&mut s, r#"probes[4]=Velocity(name: "v", at: (0.5, 0.05))"#).unwrap();
    assert_eq!(s.probes.len(), 5);
    // water and a soil without seepage: the walls must be repulsive (the interface)
    set(&mut s, "walls.0.model=Repulsive()").unwrap();
    assert_eq!(validate(&s), Ok(()));
    // Only the next index appends; an entry must be given whole.
    assert_eq!(
        set(&mut s, "probes.9=Velocity(name: \"w\", at: (0.5, 0.05))").unwrap_err(),
        "--set probes.9=Velocity(name: \"w\", at: (0.5, 0.05)): index 9 is out of range: `probes` has 5 element(s)"
    );
    assert_eq!(
        set(&mut s, "materials.clay.density=1").unwrap_err(),
        "--set materials.clay.density=1: no entry `clay` in `materials` (entries: sand, water)"
    );
    assert!(
        set(&mut s, "materials.clay=1").unwrap_err().starts_with("--set materials.clay=1: cannot use `1`")
    );
}

#[test]
fn setting_absent_options() {
    let mut s = minimal();
    assert_eq!(s.time.dt_fixed, None);
    set(&mut s, "time.dt_fixed=1e-5").unwrap();
    assert_eq!(s.time.dt_fixed, Some(1e-5));
    set(&mut s, "time.max_steps=100").unwrap();
    assert_eq!(s.time.max_steps, Some(100));
    set(&mut s, "materials.water.typical_speed=2.5").unwrap();
    assert_eq!(water(&s).typical_speed, Some(2.5));
    set(&mut s, "periodic.x=(0.0, 1.0)").unwrap();
    assert_eq!(s.periodic.x, Some((0.0, 1.0)));
    set(&mut s, "domain=(min: (-1, -1), max: (2, 2))").unwrap();
    assert_eq!(s.domain, Some(Domain { min: (-1.0, -1.0).into(), max: (2.0, 2.0).into() }));
    // Once set, its parts can be set.
    set(&mut s, "domain.max.x=3").unwrap();
    assert_eq!(s.domain.as_ref().unwrap().max, (3.0, 2.0).into());
    // Explicit Some and None work too.
    set(&mut s, "time.dt_max=Some(0.01)").unwrap();
    assert_eq!(s.time.dt_max, Some(0.01));
    set(&mut s, "time.dt_max=None").unwrap();
    assert_eq!(s.time.dt_max, None);
}

#[test]
fn bad_path_error_texts() {
    let mut s = minimal();
    let before = s.clone();
    assert_eq!(
        set(&mut s, "time.edn=0.5").unwrap_err(),
        "--set time.edn=0.5: no field `edn` in `time` (fields: end, cfl, dt_max, dt_fixed, max_steps)"
    );
    assert_eq!(
        set(&mut s, "tme.end=0.5").unwrap_err(),
        "--set tme.end=0.5: no field `tme` in the scenario (fields: version, name, description, \
         gravity, resolution, time, numerics, materials, bodies, walls, periodic, domain, output, probes, \
         seepage_cell, inflows, outlets)"
    );
    assert_eq!(
        set(&mut s, "materials.water.viscosty=1").unwrap_err(),
        "--set materials.water.viscosty=1: no field `viscosty` in `materials.water` (Water) \
         (fields: density, viscosity, viscosity_model, sound_speed, typical_speed, tait_gamma, \
         cavitation_pressure, alpha, beta)"
    );
    assert_eq!(
        set(&mut s, "materials.sand.density=1").unwrap_err(),
        "--set materials.sand.density=1: no entry `sand` in `materials` (entries: water)"
    );
    assert_eq!(
        set(&mut s, "bodies.3.velocity=(0, 0)").unwrap_err(),
        "--set bodies.3.velocity=(0, 0): index 3 is out of range: `bodies` has 1 element(s)"
    );
    assert_eq!(
        set(&mut s, "bodies.first.velocity=(0, 0)").unwrap_err(),
        "--set bodies.first.velocity=(0, 0): `bodies` is a list; expected an index (0 to 0), got `first`"
    );
    assert_eq!(
        set(&mut s, "gravity.z=1").unwrap_err(),
        "--set gravity.z=1: `gravity` is a pair; expected 0 or 1 (or x or y), got `z`"
    );
    assert_eq!(
        set(&mut s, "time.end.value=1").unwrap_err(),
        "--set time.end.value=1: `time.end` is the value `1.0`; it has no field `value` \
         (to replace it, use --set 'time.end=VALUE')"
    );
    assert_eq!(
        set(&mut s, "domain.min=(0, 0)").unwrap_err(),
        "--set domain.min=(0, 0): `domain` is not set (None); set it whole, e.g. --set 'domain=...'"
    );
    assert_eq!(
        set(&mut s, "time.end").unwrap_err(),
        "--set time.end: expected PATH=VALUE, e.g. --set time.end=2.0 (no `=` found)"
    );
    assert_eq!(set(&mut s, "time.end=").unwrap_err(), "--set time.end=: no value after `=` for `time.end`");
    assert_eq!(set(&mut s, "=1").unwrap_err(), "--set =1: empty path before `=`");
    assert_eq!(
        set(&mut s, "time..end=1").unwrap_err(),
        "--set time..end=1: empty component in path `time..end`"
    );
    assert_eq!(s, before, "failed overrides leave the scenario unchanged");
}

#[test]
fn bad_value_error_texts() {
    let mut s = minimal();
    assert_eq!(
        set(&mut s, "time.end=abc").unwrap_err(),
        "--set time.end=abc: cannot use `abc` for `time.end`: Expected float"
    );
    assert_eq!(
        set(&mut s, "time.end=(1.0").unwrap_err(),
        "--set time.end=(1.0: `(1.0` is not valid RON: expected `,` or `)` but the text ended"
    );
    assert_eq!(
        set(&mut s, "time.max_steps=1.5").unwrap_err(),
        "--set time.max_steps=1.5: cannot use `1.5` for `time.max_steps`: Expected comma (stopped at `.5`)"
    );
    assert_eq!(
        set(&mut s, "numerics.kernel=Gauss").unwrap_err(),
        "--set numerics.kernel=Gauss: cannot use `Gauss` for `numerics.kernel`: Unexpected variant \
         named `Gauss` in enum `KernelKind`, expected either `CubicSpline` or `WendlandC2` instead"
    );
    assert_eq!(
        set(&mut s, "bodies.0.velocity=1.0").unwrap_err(),
        "--set bodies.0.velocity=1.0: cannot use `1.0` for `bodies.0.velocity`: Expected opening `(`"
    );
    assert_eq!(s, minimal());
}

#[test]
fn overrides_in_order_then_validation_by_load() {
    let s = apply_overrides(minimal(), &["time.end=3".into(), "time.end=4".into()]).unwrap();
    assert_eq!(s.time.end, 4.0);
    let err = apply_overrides(minimal(), &["time.end=3".into(), "x=1".into()]).unwrap_err();
    assert!(matches!(err, ScenarioError::Override { ref set, .. } if set == "x=1"));
}

#[test]
fn non_finite_values_are_kept_by_overrides() {
    let text = minimal_text().replace("viscosity: 1.0e-3", "viscosity: NaN");
    let mut s = parse_str(&text, "x").unwrap();
    set(&mut s, "time.end=0.5").unwrap();
    assert!(water(&s).viscosity.is_nan());
    set(&mut s, "materials.water.density=inf").unwrap();
    assert_eq!(water(&s).density, f64::INFINITY);
}
