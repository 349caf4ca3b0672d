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

/// Build the simulation of a shipped scenario.
pub fn build(name: &str, sets: &[&str]) -> Simulation<DVec2> {
    scene_from_scenario(&load(name, sets)).unwrap().build().unwrap()
}

/// Run `f` on a rayon pool of `n` threads.
pub fn with_threads<T: Send>(n: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap().install(f)
}
