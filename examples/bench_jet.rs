//! The jet benchmark: `jet_saturated.ron` (the paper's Fig. 3, saturated soil, jet at 25 m/s)
//! over a fixed window of simulated time, at the paper's resolution (dx = 5 mm, 4000
//! particles per phase) or at 4× the particles (dx = 2.5 mm).
//!
//! ```text
//! cargo run --release --features examples --example bench_jet -- --threads 2            # paper's resolution
//! cargo run --release --features examples --example bench_jet -- --threads 2 --scale 4  # 4x the particles
//! ```
//!
//! Options: `--scale 1|4` (default 1), `--threads N` (default 1), `--from T` simulated time
//! run before the window, untimed (default 0.01 s: the jet has reached the soil), `--window T`
//! the timed window (default 0.02 s). Prints the particles at the start and end of the window,
//! the steps, the wall time and particle-steps per second (the sum over the timed steps of
//! the particles each step ran on, over the wall time).

use std::time::Instant;

use glam::DVec2;
use terrasph::engine::ParticleCache;
use terrasph::engine::from_scenario::scene_from_scenario;

fn main() {
    let (mut scale, mut threads, mut from, mut window) = (1usize, 1usize, 0.01f64, 0.02f64);
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = |name: &str| it.next().unwrap_or_else(|| panic!("{name} needs a value"));
        match flag.as_str() {
            "--scale" => scale = value("--scale").parse().expect("--scale 1 or 4"),
            "--threads" => threads = value("--threads").parse().expect("--threads N"),
            "--from" => from = value("--from").parse().expect("--from T (s)"),
            "--window" => window = value("--window").parse().expect("--window T (s)"),
            "-h" | "--help" => {
                println!("bench_jet [--scale 1|4] [--threads N] [--from T] [--window T]");
                return;
            }
            other => panic!("unknown option {other} (try --help)"),
        }
    }
    assert!(scale == 1 || scale == 4, "--scale must be 1 or 4");
    let dx = if scale == 1 { 0.005 } else { 0.0025 };
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/jet_saturated.ron");
    let sets = vec![
        format!("resolution.dx={dx}"),
        format!("time.end={}", from + window),
        "output.every=10.0".to_string(),
    ];
    let scenario = terrasph::scenario::load(&path, &sets).unwrap_or_else(|e| panic!("{e}"));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
    pool.install(|| {
        let mut sim =
            scene_from_scenario(&scenario).and_then(|s| s.build()).unwrap_or_else(|e| panic!("{e}"));
        while sim.clock().time < from * (1.0 - 1e-12) {
            sim.step().unwrap_or_else(|e| panic!("{e}"));
        }
        let (n0, step0) = (sim.particles().len(), sim.clock().step);
        let mut particle_steps = 0u64;
        let start = Instant::now();
        while sim.finished().is_none() {
            sim.step().unwrap_or_else(|e| panic!("{e}"));
            // the particles the step ran on (its neighbour cache)
            particle_steps += sim.world.resource::<ParticleCache<DVec2>>().len() as u64;
        }
        let wall = start.elapsed().as_secs_f64();
        let steps = sim.clock().step - step0;
        println!(
            "jet_saturated dx = {dx} m, {threads} thread(s), window {from}..{} s: particles {n0} -> {}, \
             {steps} steps, wall time {wall:.2} s, {:.3e} particle-steps/s",
            from + window,
            sim.particles().len(),
            particle_steps as f64 / wall
        );
    });
}
