//! Shared helpers for the integration tests: load a shipped scenario with overrides and
//! build its simulation.
#![allow(dead_code)]

use glam::DVec2;
use terrasph::engine::{Simulation, from_scenario::scene_from_scenario};
use terrasph::scenario as sc;

/// Path of a shipped scenario.
pub fn asset(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios").join(name)
}

/// Load a shipped scenario with `--set`-style overrides.
pub fn load(name: &str, sets: &[&str]) -> sc::Scenario {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    sc::load(&asset(name), &sets).unwrap_or_else(|e| panic!("{e}"))
}

/// Load a shipped scenario with its `probes: [...]` list replaced by `probes` (the RON text
/// of the list, `probes: [...],`) and `--set`-style overrides.
pub fn load_with_probes(name: &str, probes: &str, sets: &[&str]) -> sc::Scenario {
    let text = std::fs::read_to_string(asset(name)).unwrap();
    let start = text.find("probes: [").unwrap_or_else(|| panic!("{name} has no probes"));
    let end = start + text[start..].find("],").unwrap() + 2;
    let text = format!("{}{probes}{}", &text[..start], &text[end..]);
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    sc::load_str(&text, name, &sets).unwrap_or_else(|e| panic!("{e}"))
}

/// Build the simulation of a shipped scenario.
pub fn build(name: &str, sets: &[&str]) -> Simulation<DVec2> {
    scene_from_scenario(&load(name, sets)).unwrap().build().unwrap()
}

/// Run `f` on a rayon pool of `n` threads.
pub fn with_threads<T: Send>(n: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap().install(f)
}

/// The coarse still water of validation case 1 (`hydrostatic.ron` at dx = 0.04 m, to t = 2 s)
/// with `integrator`, measured, and its step count. Run once per test process and integrator:
/// `hydrostatic::` and `integrators::` check the same leap-frog run, so it is computed once
/// and shared (about a quarter of a minute saved per test command).
pub fn coarse_still_water(integrator: &str) -> (terrasph_validation::hydrostatic::Measures, u64) {
    use std::sync::{Mutex, OnceLock};
    type Runs =
        Mutex<Vec<(String, std::sync::Arc<OnceLock<(terrasph_validation::hydrostatic::Measures, u64)>>)>>;
    static RUNS: OnceLock<Runs> = OnceLock::new();
    let cell = {
        let mut runs = RUNS.get_or_init(Default::default).lock().unwrap();
        match runs.iter().find(|(name, _)| name == integrator) {
            Some((_, cell)) => cell.clone(),
            None => {
                let cell = std::sync::Arc::new(OnceLock::new());
                runs.push((integrator.to_string(), cell.clone()));
                cell
            }
        }
    };
    cell.get_or_init(|| {
        let set = format!("numerics.integrator={integrator}");
        let mut sim = build("hydrostatic.ron", &["resolution.dx=0.04", "time.end=2.0", &set]);
        sim.run(|_| true).unwrap();
        let m = terrasph_validation::hydrostatic::measure(
            &mut sim,
            &terrasph_validation::hydrostatic::Tank::CASE_1,
        );
        (m, sim.clock().step)
    })
    .clone()
}

/// Position, velocity, density and pressure of every particle as bits, by id: what a
/// bit-for-bit comparison of two runs compares.
pub fn state_bits(sim: &mut Simulation<DVec2>) -> Vec<(u64, [u64; 6])> {
    sim.particles()
        .iter()
        .map(|p| (p.id, [p.x.x, p.x.y, p.v.x, p.v.y, p.rho, p.p].map(f64::to_bits)))
        .collect()
}

/// The 12 triangles of the box `[lo, hi]` (for STL wall tests).
pub fn box_triangles(lo: [f64; 3], hi: [f64; 3]) -> Vec<terrasph_io::Triangle> {
    let v = |i: usize| [[lo[0], hi[0]][i & 1], [lo[1], hi[1]][(i >> 1) & 1], [lo[2], hi[2]][i >> 2]];
    let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    quads.iter().flat_map(|q| [[v(q[0]), v(q[1]), v(q[2])], [v(q[0]), v(q[2]), v(q[3])]]).collect()
}
