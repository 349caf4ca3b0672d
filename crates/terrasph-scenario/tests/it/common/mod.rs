//! Shared helpers for the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use terrasph_scenario::{Problem, Scenario, parse_str, validate};

/// Path of a file under `tests/data`.
pub fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests").join("data").join(name)
}

/// Text of the shipped example.
pub fn minimal_text() -> String {
    std::fs::read_to_string(data("minimal.ron")).expect("minimal.ron is readable")
}

/// The shipped example, parsed.
pub fn minimal() -> Scenario {
    parse_str(&minimal_text(), "minimal.ron").expect("minimal.ron parses")
}

/// A soil material definition in RON, valid.
pub const SAND: &str = r#"Soil(
    density: 1850.0, youngs_modulus: 5.0e6, poisson_ratio: 0.3,
    cohesion: 0.0, friction_angle: 30.0, dilatancy_angle: 0.0,
)"#;

/// The example with a soil material `sand` added and a soil body, its walls repulsive
/// (particle walls are refused with water and a soil without seepage: the interface).
pub fn with_sand() -> Scenario {
    let text = minimal_text()
        .replace(r#"    materials: {"#, &format!("    materials: {{\n        \"sand\": {SAND},"));
    let mut s = parse_str(&text, "with_sand.ron").expect("with sand parses");
    s.bodies.push(terrasph_scenario::Body {
        material: "sand".into(),
        shape: terrasph_scenario::Shape::Rectangle { min: (0.5, 0.0), max: (0.7, 0.1) },
        velocity: Default::default(),
        hydrostatic: true,
        held: false,
    });
    for w in &mut s.walls {
        w.model = terrasph_scenario::WallModel::Repulsive { strength: None };
    }
    assert_eq!(validate(&s), Ok(()));
    s
}

/// The problems of `s` after `edit`, or an empty list when it validates.
pub fn problems_after(mut s: Scenario, edit: impl FnOnce(&mut Scenario)) -> Vec<Problem> {
    edit(&mut s);
    validate(&s).err().unwrap_or_default()
}

/// Asserts that exactly one problem is reported, at `path`, and returns its
/// message.
#[track_caller]
pub fn single(problems: &[Problem], path: &str) -> String {
    assert_eq!(problems.len(), 1, "expected one problem at {path}, got {problems:#?}");
    assert_eq!(problems[0].path, path, "{problems:#?}");
    problems[0].message.clone()
}

/// Asserts that some problem is at `path` and returns its message.
#[track_caller]
pub fn some_at(problems: &[Problem], path: &str) -> String {
    problems
        .iter()
        .find(|p| p.path == path)
        .unwrap_or_else(|| panic!("no problem at {path}: {problems:#?}"))
        .message
        .clone()
}
