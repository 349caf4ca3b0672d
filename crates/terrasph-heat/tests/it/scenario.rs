//! The heat plugin used from a scenario file: the `plugins: { "heat": ... }` section, its
//! errors with dotted paths, and the `temperature` field in the written frames.

use terrasph_engine::from_scenario::scene_from_scenario;
use terrasph_engine::plugin_sections::PluginSections;

fn scenario(heat: &str) -> terrasph_scenario::Scenario {
    let text = format!(
        r#"(
    version: 1,
    name: "warm water",
    gravity: (0.0, 0.0),
    resolution: (dx: 0.05),
    time: (end: 0.01),
    materials: {{ "water": Water(density: 1000.0, sound_speed: Fixed(10.0)) }},
    bodies: [(material: "water", shape: Rectangle(min: (0.0, 0.0), max: (0.5, 0.25)))],
    walls: [(name: "floor", points: [(0.0, 0.0), (0.5, 0.0)], model: Particles(layers: 3))],
    output: (every: 0.005),
    plugins: {{ "heat": {heat} }},
)"#
    );
    terrasph_scenario::parse_str(&text, "warm.ron").unwrap()
}

fn sections() -> PluginSections {
    terrasph_heat::register(PluginSections::default())
}

#[test]
fn a_scenario_section_adds_the_plugin_and_the_output_field() {
    let s = scenario(
        r#"(materials: { "water": (conductivity: 0.6, heat_capacity: 4180.0, initial: 293.15) },
            regions: [(min: (0.0, 0.0), max: (0.25, 0.25), temperature: 353.15)])"#,
    );
    let mut scene = scene_from_scenario(&s).unwrap();
    sections().apply(&s, &mut scene).unwrap();
    let mut sim = scene.build().unwrap();
    assert_eq!(sim.plugins, ["core", "water", "walls", "heat"]);
    let dir = std::env::temp_dir().join(format!("terrasph-heat-scenario-{}", std::process::id()));
    let out = terrasph_io::OutputDir::create(&dir, terrasph_io::Formats::default()).unwrap();
    sim.attach_output(out, terrasph_engine::OutputPlan { every: 0.005, probe_every: 0.005 }).unwrap();
    sim.run(|_| true).unwrap();
    let csv = std::fs::read_to_string(dir.join("csv/frame_000000.csv")).unwrap();
    let header: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(header.last(), Some(&"temperature"));
    assert!(csv.lines().next().unwrap().contains("temperature [K]"));
    // The hot half at 353.15 K, the rest at 293.15 K; wall particles (no thermal
    // properties) carry 0 K and do not conduct.
    let temps: Vec<f64> =
        csv.lines().skip(2).map(|l| l.rsplit(',').next().unwrap().parse().unwrap()).collect();
    assert_eq!(temps.iter().filter(|&&t| t == 353.15).count(), 5 * 5);
    assert_eq!(temps.iter().filter(|&&t| t == 293.15).count(), 5 * 5);
    let vtu = String::from_utf8_lossy(&std::fs::read(dir.join("vtu/frame_000001.vtu")).unwrap()).into_owned();
    assert!(vtu.contains("Name=\"temperature\""), "the VTU frame has a temperature array");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn section_problems_have_dotted_paths() {
    let s = scenario(
        r#"(materials: { "sand": (conductivity: -1.0, heat_capacity: 800.0, initial: 293.0) },
            regions: [(min: (1.0, 0.0), max: (0.0, 1.0), temperature: 300.0)])"#,
    );
    let mut scene = scene_from_scenario(&s).unwrap();
    let err = sections().apply(&s, &mut scene).unwrap_err();
    assert_eq!(
        err.problems,
        [
            "plugins.heat.materials.sand.conductivity: must be zero or positive [W/(m K)]",
            "plugins.heat.regions[0]: max must exceed min on every axis",
            "plugins.heat.materials.sand: no material named \"sand\" in the scenario (it has: water)",
        ]
    );
    let s = scenario(r#"(materials: {}, colour: 3)"#);
    let err = sections().apply(&s, &mut scene).unwrap_err();
    assert_eq!(err.problems.len(), 1);
    assert!(
        err.problems[0].starts_with("plugins.heat: Unexpected field named `colour`"),
        "{}",
        err.problems[0]
    );
    let mut s = scenario("(materials: {})");
    let v = s.plugins.remove("heat").unwrap();
    s.plugins.insert("cooling".into(), v);
    let err = sections().apply(&s, &mut scene).unwrap_err();
    assert_eq!(err.to_string(), "plugins.cooling: no plugin reads this section (known: heat)");
}
