//! What two threads can give on this machine, apart from terrasph (issue "Speed against
//! accuracy", 2-thread speed-up): three probes, each printing one speed-up (two threads'
//! throughput over one thread's).
//!
//! ```text
//! cargo run --release --features examples --example thread_probe
//! ```
//!
//! 1. **Compute**: the same arithmetic on one thread and on two independent threads, once as
//!    one dependent chain (latency-bound) and once as eight chains (throughput-bound). Two
//!    real cores give 2.0 in both; two SMT siblings of one core give ≈ 2 on the first and
//!    ≈ 1.0–1.3 on the second.
//! 2. **Memory**: each thread streams (reads and writes) its own array, small (in cache) and
//!    large (128 MiB, memory-bound): the shared memory bandwidth caps the second.
//! 3. **Rayon after a serial gap**: a parallel loop of 12 000 / 100 000 elements of ≈ 45 ns
//!    each (≈ 0.5 / 4.5 ms on one thread, a 10k / 100k step's stage) on a 2-thread pool, after
//!    a serial gap of 0–500 µs during which the second worker may fall asleep, against the
//!    serial loop. What the wake-up costs shows as the speed-up lost after a long gap.

use rayon::prelude::*;
use std::hint::black_box;
use std::time::Instant;

/// One dependent multiply–add chain of `n` steps (latency-bound).
fn chain(n: u64) -> f64 {
    let mut x = 1.000001f64;
    for _ in 0..n {
        x = x * 0.9999999 + 1e-7;
    }
    x
}

/// Eight independent chains, `n` multiply–adds in all (throughput-bound).
fn wide(n: u64) -> f64 {
    let mut a = [1.0f64, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7];
    for _ in 0..n / 8 {
        for v in a.iter_mut() {
            *v = *v * 0.9999999 + 1e-7;
        }
    }
    a.iter().sum()
}

/// Read and write every element of `buf`, `reps` times.
fn stream(buf: &mut [f64], reps: usize) -> f64 {
    let mut s = 0.0;
    for _ in 0..reps {
        for v in buf.iter_mut() {
            *v = *v * 1.0000001 + 1.0;
            s += *v;
        }
    }
    s
}

/// Seconds for `f` on this thread.
fn one(f: impl Fn() -> f64) -> f64 {
    let t = Instant::now();
    black_box(f());
    t.elapsed().as_secs_f64()
}

/// Seconds for `f` run once on each of two threads at the same time.
fn two(f: impl Fn() -> f64 + Sync) -> f64 {
    let t = Instant::now();
    std::thread::scope(|s| {
        let h = s.spawn(|| black_box(f()));
        black_box(f());
        h.join().expect("probe thread");
    });
    t.elapsed().as_secs_f64()
}

/// Busy-wait `us` microseconds (the serial part of a step between two parallel loops).
fn spin(us: f64) {
    let t = Instant::now();
    while t.elapsed().as_secs_f64() < us * 1e-6 {}
}

/// ≈ 45 ns of arithmetic for element `i`.
fn work(i: usize) -> f64 {
    let mut x = i as f64 * 1e-3 + 1.0;
    for _ in 0..12 {
        x = (x * 1.0001 + 0.5).sqrt();
    }
    x
}

fn main() {
    let n = 400_000_000u64;
    for round in 0..3 {
        let (c1, c2) = (one(|| chain(n)), two(|| chain(n)));
        let (w1, w2) = (one(|| wide(n)), two(|| wide(n)));
        println!(
            "compute, round {round}: latency-bound speed-up {:.2} ({c1:.3} s / {c2:.3} s for twice the work), \
             throughput-bound {:.2} ({w1:.3} s / {w2:.3} s)",
            2.0 * c1 / c2,
            2.0 * w1 / w2
        );
    }
    for (label, bytes, reps) in [("in cache, 0.5 MiB", 1usize << 19, 4096usize), ("128 MiB", 1 << 27, 8)] {
        let len = bytes / 8;
        let mut a = vec![1.0f64; len];
        let mut b = vec![1.0f64; len];
        let s1 = {
            let t = Instant::now();
            black_box(stream(&mut a, reps));
            t.elapsed().as_secs_f64()
        };
        let t = Instant::now();
        std::thread::scope(|s| {
            s.spawn(|| black_box(stream(&mut a, reps)));
            black_box(stream(&mut b, reps));
        });
        let s2 = t.elapsed().as_secs_f64();
        println!(
            "memory, {label} per thread: speed-up {:.2} ({s1:.3} s / {s2:.3} s for twice the work)",
            2.0 * s1 / s2
        );
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().expect("a 2-thread pool");
    for elems in [12_000usize, 100_000] {
        for gap in [0.0, 20.0, 100.0, 500.0] {
            let reps = 400;
            let mut serial = 0.0;
            for _ in 0..reps {
                spin(gap);
                let t = Instant::now();
                black_box((0..elems).map(work).sum::<f64>());
                serial += t.elapsed().as_secs_f64();
            }
            let mut parallel = 0.0;
            pool.install(|| {
                for _ in 0..reps {
                    spin(gap);
                    let t = Instant::now();
                    black_box((0..elems).into_par_iter().with_min_len(1024).map(work).sum::<f64>());
                    parallel += t.elapsed().as_secs_f64();
                }
            });
            let (s, p) = (serial / reps as f64 * 1e6, parallel / reps as f64 * 1e6);
            println!(
                "rayon, {elems} elements after a {gap:.0} µs serial gap: one thread {s:.1} µs, two {p:.1} µs, speed-up {:.2}",
                s / p
            );
        }
    }
}
