//! The machine's ceilings for a roofline-style reading of the pair pass (issue "Speed",
//! `benches/README.md`): memory bandwidth (STREAM triad), floating-point throughput
//! (independent multiply–adds) and the divider (independent `f64` divisions and square roots),
//! on one thread and on two.
//!
//! ```text
//! cargo run --release --features examples --example ceilings
//! ```
//!
//! - **Triad**: a\[i\] = b\[i\] + s·c\[i\] over three arrays of 2²³ f64 (64 MiB each), counted as
//!   STREAM counts it, 24 bytes per element (the write-allocate read of a\[i\] is not counted).
//! - **Flops**: sixteen independent chains x = x·a + b, two flops per step, as the compiler emits
//!   them for the default target (SSE2, no FMA).
//! - **Divider**: sixteen independent chains x = 1/(x + 1), and x = √(x + 1): the time per
//!   division (square root) when nothing waits on it, the throughput of the unit.
//!
//! Each figure is the best of five runs (the host is shared; the best is the least disturbed).

use rayon::prelude::*;
use std::hint::black_box;
use std::time::Instant;

/// Best of five timings of `f` \[s\].
fn best(mut f: impl FnMut()) -> f64 {
    (0..5)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Independent chains per probe: enough that no step waits on the one before.
const CHAINS: f64 = 16.0;

/// [`CHAINS`] independent chains of `steps` steps each of `op`.
fn chains(steps: u64, op: impl Fn(f64) -> f64) -> f64 {
    let mut x = [0.1f64, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.15, 0.25, 0.35, 0.45, 0.55, 0.65, 0.75, 0.85];
    for _ in 0..steps {
        for v in x.iter_mut() {
            *v = op(*v);
        }
    }
    x.iter().sum()
}

/// Seconds for `f` on `threads` threads at once (each runs all of `f`).
fn on(threads: usize, f: impl Fn() -> f64 + Sync) -> f64 {
    best(|| {
        std::thread::scope(|s| {
            for _ in 1..threads {
                s.spawn(|| black_box(f()));
            }
            black_box(f());
        })
    })
}

fn main() {
    let n = 1usize << 23;
    let (mut a, b, c) = (vec![0.0f64; n], vec![1.0f64; n], vec![2.0f64; n]);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a thread pool");
        let t = pool.install(|| {
            best(|| {
                a.par_iter_mut()
                    .with_min_len(n / threads)
                    .zip(b.par_iter().zip(c.par_iter()))
                    .for_each(|(a, (b, c))| *a = b + 3.0 * c);
                black_box(&a);
            })
        });
        println!("triad, {threads} thread(s): {:.1} GB/s", 24.0 * n as f64 / t / 1e9);
    }
    let steps = 50_000_000u64;
    for threads in [1usize, 2] {
        let t = on(threads, || chains(steps, |x| x * 0.9999999 + 1e-7));
        let flops = 2.0 * CHAINS * steps as f64 * threads as f64;
        println!("multiply-add, {threads} thread(s): {:.2} Gflop/s", flops / t / 1e9);
    }
    let steps = 10_000_000u64;
    for threads in [1usize, 2] {
        let t = on(threads, || chains(steps, |x| 1.0 / (x + 1.0)));
        println!(
            "division, {threads} thread(s): {:.2} ns each per thread",
            t / (CHAINS * steps as f64) * 1e9
        );
        let t = on(threads, || chains(steps, |x| (x + 1.0).sqrt()));
        println!(
            "square root, {threads} thread(s): {:.2} ns each per thread",
            t / (CHAINS * steps as f64) * 1e9
        );
    }
}
