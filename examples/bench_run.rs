//! Run the benchmark dam break at a chosen size and report speed and peak memory.
//!
//! ```text
//! cargo run --release --features examples --example bench_run -- --particles 1000000 --steps 20 --threads 2
//! ```
//!
//! Options: `--particles N` water particles wanted (default 100 000), `--steps N` measured
//! steps (default 20), `--threads N` (default 1), `--warmup N` steps before timing (default
//! 0), `--plain` step the plain-vector version instead of the ECS one, `--stages` also print
//! the wall time of each stage (ECS: one schedule per stage; plain: timers around the passes).
//! Peak memory is `VmHWM` of /proc/self/status: the whole process, scene building included
//! (with `--plain` also the ECS world the vectors are taken from: it is dropped before
//! stepping, but the allocator keeps much of that memory, so the plain figures are not the
//! plain version's own footprint).
//!
//! `--throughput [--sizes N1,N2,..] [--thread-counts T1,T2,..]` prints each stage's
//! throughput, particles × steps / stage seconds (the stage markers' `StageTimes`, as in
//! `summary.json: stage_seconds`), and the whole step's, for every size and thread count
//! (defaults 10 000, 100 000, 1 000 000 and 1, 2): the table of `benches/README.md`. Each
//! size runs `--warmup` steps (default 0 → 5 here) and then `--steps` steps (default: enough
//! for about 2 × 10⁷ particle-steps, 5 to 2 000).
//!
//! `--compare [--rounds R]` measures ratios on a shared, noisy machine: it holds the ECS
//! simulation and the plain one side by side (they stay bit-identical, so every block of
//! steps is the same work for both) and times blocks of about 1 s of ECS 1 thread, plain
//! 1 thread, ECS 2 threads, plain 2 threads, in rotating order, R rounds. It reports the
//! median and the best block of each. Blocks are gated (`common::Gate`): a block during which
//! other processes took more than 5 % of the CPU (from /proc/stat) is waited out and redone,
//! within `--wait` seconds (default 300) of waiting in all.

#[path = "../benches/common/mod.rs"]
mod common;
#[allow(dead_code)]
#[path = "../benches/plain/mod.rs"]
mod plain;

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::SingleThreadedExecutor;
use glam::DVec2;
use std::time::{Duration, Instant};
use terrasph::engine::{cache, integrate, pair_forces, walls, water};

#[derive(Debug)]
struct Args {
    particles: usize,
    steps: usize,
    threads: usize,
    warmup: usize,
    plain: bool,
    stages: bool,
    compare: bool,
    rounds: usize,
    wait: u64,
    throughput: bool,
    steps_given: bool,
    warmup_given: bool,
    sizes: Vec<usize>,
    thread_counts: Vec<usize>,
}

fn parse() -> Args {
    let mut a = Args {
        particles: 100_000,
        steps: 20,
        threads: 1,
        warmup: 0,
        plain: false,
        stages: false,
        compare: false,
        rounds: 8,
        wait: 300,
        throughput: false,
        steps_given: false,
        warmup_given: false,
        sizes: vec![10_000, 100_000, 1_000_000],
        thread_counts: vec![1, 2],
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut num = |name: &str| -> usize {
            it.next()
                .and_then(|v| v.replace('_', "").parse().ok())
                .unwrap_or_else(|| panic!("{name} needs a whole number"))
        };
        let list = |v: Option<String>, name: &str| -> Vec<usize> {
            v.and_then(|v| {
                v.split(',').map(|x| x.trim().replace('_', "").parse().ok()).collect::<Option<Vec<usize>>>()
            })
            .filter(|l| !l.is_empty())
            .unwrap_or_else(|| panic!("{name} needs a comma-separated list of whole numbers"))
        };
        match flag.as_str() {
            "--particles" => a.particles = num("--particles"),
            "--steps" => {
                a.steps = num("--steps");
                a.steps_given = true
            }
            "--threads" => a.threads = num("--threads"),
            "--warmup" => {
                a.warmup = num("--warmup");
                a.warmup_given = true
            }
            "--throughput" => a.throughput = true,
            "--sizes" => a.sizes = list(it.next(), "--sizes"),
            "--thread-counts" => a.thread_counts = list(it.next(), "--thread-counts"),
            "--plain" => a.plain = true,
            "--stages" => a.stages = true,
            "--compare" => a.compare = true,
            "--rounds" => a.rounds = num("--rounds"),
            "--wait" => a.wait = num("--wait") as u64,
            "-h" | "--help" => {
                println!(
                    "bench_run [--particles N] [--steps N] [--threads N] [--warmup N] [--plain] [--stages] \
                     [--compare [--rounds N] [--wait SECONDS]] \
                     [--throughput [--sizes N1,N2] [--thread-counts T1,T2]]"
                );
                std::process::exit(0);
            }
            other => panic!("unknown option {other}"),
        }
    }
    a
}

/// A `/proc/self/status` field in bytes.
fn status_bytes(field: &str) -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with(field))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Interleaved ECS / plain × 1 / 2 threads blocks (see the module doc).
fn compare(args: &Args) {
    let dx = common::dx_for(args.particles);
    let scene = common::dam_break(dx);
    let mut sim = scene.clone().build().expect("scene");
    let mut plain = plain::PlainSim::from_sim(&mut scene.build().expect("scene"));
    let n = sim.particle_count();
    let pools = [common::pool(1), common::pool(2)];
    for _ in 0..args.warmup {
        pools[1].install(|| {
            sim.step().expect("step");
            plain.step().expect("step");
        });
    }
    // About 1 s a block on one thread (≈ 0.6 µs a particle-step).
    let block = ((1.0 / (0.6e-6 * n as f64)).round() as usize).max(1);
    const NAMES: [&str; 4] = ["ecs/1t", "plain/1t", "ecs/2t", "plain/2t"];
    let mut ns: [Vec<f64>; 4] = Default::default();
    let mut gate = common::Gate::new(Duration::from_secs(args.wait));
    for round in 0..args.rounds {
        for slot in 0..4 {
            let v = (slot + round) % 4;
            let pool = &pools[v / 2];
            let d = gate.measure(|| {
                pool.install(|| {
                    for _ in 0..block {
                        if v % 2 == 0 { sim.step().expect("step") } else { plain.step().expect("step") }
                    }
                })
            });
            ns[v].push(d.as_secs_f64() * 1e9 / (block * n) as f64);
        }
        // Redone blocks step one version more than the other: bring them level again.
        while sim.clock().step < plain.step {
            pools[1].install(|| sim.step().expect("step"));
        }
        while plain.step < sim.clock().step {
            pools[1].install(|| plain.step().expect("step"));
        }
    }
    assert_eq!(sim.clock().step, plain.step, "ECS and plain took the same steps");
    println!(
        "compare: {n} particles, {} rounds of {block} steps per block, after {} warm-up steps",
        args.rounds, args.warmup
    );
    println!("  gate: {}", gate.summary());
    println!("  {:<10} {:>14} {:>14}", "", "median ns/ps", "best ns/ps");
    let mut med = [0.0; 4];
    let mut best = [0.0; 4];
    for v in 0..4 {
        best[v] = ns[v].iter().copied().fold(f64::INFINITY, f64::min);
        med[v] = median(&mut ns[v].clone());
        println!("  {:<10} {:>14.1} {:>14.1}", NAMES[v], med[v], best[v]);
    }
    // Ratios within a round pair blocks run close together in time, so slow drifts of the
    // machine's load cancel; the median over rounds is reported with the spread.
    let paired = |a: usize, b: usize| {
        let mut r: Vec<f64> = ns[a].iter().zip(&ns[b]).map(|(x, y)| x / y).collect();
        let m = median(&mut r);
        (m, r[0], r[r.len() - 1])
    };
    for (label, a, b) in [
        ("ECS/plain time, 1 thread: ", 0, 1),
        ("ECS/plain time, 2 threads:", 2, 3),
        ("2-thread speed-up, ECS:   ", 0, 2),
        ("2-thread speed-up, plain: ", 1, 3),
    ] {
        let (m, lo, hi) = paired(a, b);
        println!(
            "  {label} paired median {m:.3} (rounds {lo:.3}..{hi:.3}); medians {:.3}, best {:.3}",
            med[a] / med[b],
            best[a] / best[b]
        );
    }
}

/// Per-stage throughput (see the module doc): one row per size and thread count.
fn throughput(args: &Args) {
    use terrasph::engine::profile::{STAGES, StageTimes};
    println!(
        "per-stage throughput, particles x steps / stage seconds [million particles/s] \
         (dam_break_bench physics; stage times from the stage markers)"
    );
    let header: Vec<String> = STAGES.iter().map(|s| format!("{s:>11}")).collect();
    println!(
        "{:>10} {:>7} {:>6} {} {:>11} {:>9}",
        "particles",
        "threads",
        "steps",
        header.join(" "),
        "whole step",
        "others %"
    );
    for &size in &args.sizes {
        let dx = common::dx_for(size);
        let scene = common::dam_break(dx);
        for &threads in &args.thread_counts {
            let pool = common::pool(threads);
            let mut sim = scene.clone().build().expect("scene");
            let n = sim.particle_count();
            let steps = if args.steps_given {
                args.steps
            } else {
                (2e7 / n as f64).ceil().clamp(5.0, 2000.0) as usize
            };
            let warmup = if args.warmup_given { args.warmup } else { 5 };
            pool.install(|| {
                for _ in 0..warmup {
                    sim.step().expect("step");
                }
            });
            sim.world.resource_mut::<StageTimes>().seconds = [0.0; 6];
            let c1 = common::cpu_ticks();
            let t0 = Instant::now();
            pool.install(|| {
                for _ in 0..steps {
                    sim.step().expect("step");
                }
            });
            let wall = t0.elapsed().as_secs_f64();
            let others = common::others_share(c1, common::cpu_ticks());
            let ps = (n * steps) as f64;
            let secs = sim.world.resource::<StageTimes>().seconds;
            let cols: Vec<String> = secs
                .iter()
                .map(|&t| {
                    // an empty stage costs only its two markers: well under 0.1 % of the step
                    if t > 1e-3 * wall { format!("{:>11.2}", ps / t / 1e6) } else { format!("{:>11}", "-") }
                })
                .collect();
            println!(
                "{n:>10} {threads:>7} {steps:>6} {} {:>11.3} {:>9.1}",
                cols.join(" "),
                ps / wall / 1e6,
                100.0 * others
            );
        }
    }
    println!(
        "('-': under 0.1 % of the wall time, the stage has no system in this scene; 'whole step' is particle-steps/s over the wall time)"
    );
}

/// The ECS schedule split into one schedule per stage, to time them one by one.
fn stage_schedules() -> Vec<(&'static str, Schedule)> {
    let one = |f: fn(&mut Schedule)| {
        let mut s = Schedule::default();
        s.set_executor(SingleThreadedExecutor::default());
        f(&mut s);
        s
    };
    vec![
        ("cache (build_cache)", one(|s| _ = s.add_systems(cache::build_cache::<DVec2>))),
        ("state (water_state)", one(|s| _ = s.add_systems(water::state::water_state::<DVec2>))),
        (
            "walls (extrapolate)",
            one(|s| _ = s.add_systems(walls::particles::extrapolate_wall_state::<DVec2>)),
        ),
        ("pairs (pair_forces)", one(|s| _ = s.add_systems(pair_forces::pair_forces::<DVec2>))),
        ("write_back", one(|s| _ = s.add_systems(cache::write_back::<DVec2>))),
        ("dt (choose_time_step)", one(|s| _ = s.add_systems(integrate::choose_time_step::<DVec2>))),
        (
            "integrate (leapfrog, clock, watchdog)",
            one(|s| {
                _ = s.add_systems(
                    (integrate::leapfrog::<DVec2>, integrate::advance_clock, integrate::watchdog::<DVec2>)
                        .chain(),
                )
            }),
        ),
    ]
}

fn print_stages(rows: &[(&str, Duration)], particles: usize, steps: usize) {
    let total: Duration = rows.iter().map(|r| r.1).sum();
    println!("stages ({steps} steps):");
    for (name, d) in rows {
        println!(
            "  {name:<40} {:>9.3} ms/step {:>8.1} ns/particle {:>5.1} %",
            d.as_secs_f64() * 1e3 / steps as f64,
            d.as_secs_f64() * 1e9 / (steps * particles) as f64,
            100.0 * d.as_secs_f64() / total.as_secs_f64()
        );
    }
}

fn main() {
    let args = parse();
    if args.compare {
        compare(&args);
        return;
    }
    if args.throughput {
        throughput(&args);
        return;
    }
    let pool = common::pool(args.threads);
    let dx = common::dx_for(args.particles);
    let t0 = Instant::now();
    let scene = common::dam_break(dx);
    let water_particles = scene.particles.len();
    let mut sim = scene.build().expect("scene");
    let particles = sim.particle_count();
    // With --plain only the vectors stay: the simulation they came from is dropped.
    let (mut sim, mut plain) = if args.plain {
        let p = plain::PlainSim::from_sim(&mut sim);
        drop(sim);
        (None, Some(p))
    } else {
        (Some(sim), None)
    };
    let build = t0.elapsed();
    let rss_built = status_bytes("VmRSS:").unwrap_or(0);
    if let (true, Some(sim)) = (args.stages, sim.as_ref()) {
        let names: Vec<String> = sim
            .system_names()
            .iter()
            .map(|n| n.split('<').next().unwrap_or(n).rsplit("::").next().unwrap_or(n).to_string())
            .collect();
        println!("ECS schedule:       {}", names.join(", "));
    }
    let mut stages = if args.stages && !args.plain { stage_schedules() } else { Vec::new() };
    let mut stage_times = vec![Duration::ZERO; stages.len()];
    let mut step = |timed: bool| {
        pool.install(|| match (plain.as_mut(), sim.as_mut()) {
            (Some(p), _) if timed && args.stages => p.step_timed().expect("step"),
            (Some(p), _) => p.step().expect("step"),
            (None, Some(sim)) if timed && args.stages => {
                for (k, (_, s)) in stages.iter_mut().enumerate() {
                    let t = Instant::now();
                    s.run(&mut sim.world);
                    stage_times[k] += t.elapsed();
                }
                let status = sim.world.resource::<terrasph::engine::RunStatus>();
                assert_eq!(*status, terrasph::engine::RunStatus::Running, "run failed");
            }
            (None, Some(sim)) => sim.step().expect("step"),
            (None, None) => unreachable!(),
        })
    };
    for _ in 0..args.warmup {
        step(false);
    }
    let c1 = common::cpu_ticks();
    let t1 = Instant::now();
    for _ in 0..args.steps {
        step(true);
    }
    let wall = t1.elapsed().as_secs_f64();
    let others = common::others_share(c1, common::cpu_ticks());
    let peak = status_bytes("VmHWM:").unwrap_or(0);
    let rss_end = status_bytes("VmRSS:").unwrap_or(0);
    println!("version:            {}", if args.plain { "plain vectors" } else { "ECS" });
    println!(
        "particles:          {particles} ({water_particles} water, {} wall)",
        particles - water_particles
    );
    println!("dx:                 {dx:.6} m");
    println!("threads:            {}", args.threads);
    println!("build:              {:.3} s", build.as_secs_f64());
    println!("warm-up steps:      {}", args.warmup);
    println!("steps:              {}", args.steps);
    println!("wall time:          {wall:.3} s ({:.3} ms/step)", wall * 1e3 / args.steps as f64);
    println!("particle-steps/s:   {:.4e}", (particles * args.steps) as f64 / wall);
    println!("ns/particle-step:   {:.1}", wall * 1e9 / (particles * args.steps) as f64);
    println!("others' CPU share:  {:.1} % (other processes during the steps)", 100.0 * others);
    println!("RSS after build:    {:.1} MiB", rss_built as f64 / 1048576.0);
    println!(
        "RSS at the end:     {:.1} MiB ({:.0} B/particle)",
        rss_end as f64 / 1048576.0,
        rss_end as f64 / particles as f64
    );
    println!("peak RSS (VmHWM):   {:.1} MiB", peak as f64 / 1048576.0);
    println!("peak RSS/particle:  {:.0} B", peak as f64 / particles as f64);
    if args.stages {
        let rows: Vec<(&str, Duration)> = match &plain {
            Some(p) => {
                let t = p.times;
                vec![
                    ("cache: sort (grid.sort)", t.sort),
                    ("cache: fill (gathers, lut, boundary)", t.cache),
                    ("state (water_state_pass)", t.state),
                    ("walls (extrapolate_pass)", t.walls),
                    ("pairs (pair_forces_pass)", t.pairs),
                    ("write_back", t.write_back),
                    ("dt (time_step)", t.dt),
                    ("integrate (leapfrog, clock, watchdog)", t.integrate),
                ]
            }
            None => stages.iter().map(|s| s.0).zip(stage_times.iter().copied()).collect(),
        };
        print_stages(&rows, particles, args.steps);
    }
}
