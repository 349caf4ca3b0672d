//! The Verlet skin of the neighbour grid (`numerics.neighbour_skin`): the reused grid still
//! finds every pair within 2h, results are bit-identical for 1 and 2 threads and across a
//! checkpoint, and differ from a rebuild every step only by summation order.

use crate::common;

use glam::DVec2;
use terrasph::engine::checkpoint::Checkpoint;
use terrasph::engine::*;

/// The coarse dam break (L/dx = 20) with skin `s`.
fn dam_break(s: f64, steps: u64) -> Simulation<DVec2> {
    let skin = format!("numerics.neighbour_skin={s}");
    let max = format!("time.max_steps={steps}");
    common::build("dam_break.ron", &["resolution.dx=0.0073", &skin, &max])
}

type State = Vec<(u64, [u64; 2], [u64; 2], u64)>;

fn state(sim: &mut Simulation<DVec2>) -> State {
    sim.particles()
        .iter()
        .map(|p| {
            (p.id, [p.x.x.to_bits(), p.x.y.to_bits()], [p.v.x.to_bits(), p.v.y.to_bits()], p.rho.to_bits())
        })
        .collect()
}

fn skin_counts(sim: &Simulation<DVec2>) -> (u64, u64) {
    let skin = &sim.world.resource::<ParticleCache<DVec2>>().skin;
    (skin.rebuilds, skin.uses)
}

#[test]
fn the_reused_grid_finds_every_pair_within_the_support() {
    let mut sim = dam_break(0.3, 400);
    let h = sim.world.resource::<SimConfig<DVec2>>().h;
    let mut checked_reuse = 0;
    for _ in 0..400 {
        sim.step().unwrap();
        let (rebuilds, uses) = skin_counts(&sim);
        if rebuilds == uses || uses % 20 != 0 {
            continue;
        }
        // the cache holds the current positions in the order of the last build
        let cache = sim.world.resource::<ParticleCache<DVec2>>();
        let s2 = 4.0 * h * h;
        for i in (0..cache.len()).step_by(7) {
            let mut found = Vec::new();
            cache.grid.for_each_candidate(i, |j| {
                if (cache.pos[i] - cache.pos[j]).length_squared() < s2 {
                    found.push(j);
                }
            });
            found.sort_unstable();
            let brute: Vec<usize> =
                (0..cache.len()).filter(|&j| (cache.pos[i] - cache.pos[j]).length_squared() < s2).collect();
            assert_eq!(found, brute, "particle {} at step {uses}", cache.id[i]);
        }
        checked_reuse += 1;
    }
    let (rebuilds, uses) = skin_counts(&sim);
    assert!(checked_reuse >= 5, "only {checked_reuse} checks on a reused grid");
    assert!(rebuilds < uses / 2, "skin 0.3 rebuilt {rebuilds} times in {uses} steps");
}

#[test]
fn one_and_two_threads_give_the_same_bits_with_a_skin() {
    let run = |threads| {
        common::with_threads(threads, || {
            let mut sim = dam_break(0.2, 300);
            sim.run(|_| true).unwrap();
            (state(&mut sim), skin_counts(&sim))
        })
    };
    let (a, ca) = run(1);
    let (b, cb) = run(2);
    assert!(ca.0 < ca.1, "the grid was never reused: {ca:?}");
    assert_eq!(ca, cb);
    assert!(a == b, "1 and 2 threads differ with skin 0.2");
}

#[test]
fn a_resumed_run_keeps_the_neighbour_order() {
    let mut straight = dam_break(0.2, 300);
    straight.run(|_| true).unwrap();
    // Interrupt at step 150 (the grid of that moment is a reused one), restore into a fresh
    // simulation from the file's bytes, continue.
    let mut first = dam_break(0.2, 300);
    for _ in 0..150 {
        first.step().unwrap();
    }
    let (rebuilds, uses) = skin_counts(&first);
    assert!(rebuilds < uses);
    let bytes = first.checkpoint(7).unwrap().to_bytes();
    let ckpt = Checkpoint::<DVec2>::from_bytes(&bytes).unwrap();
    assert!(ckpt.neighbour_reference.is_some(), "the checkpoint holds the grid's reference");
    let mut resumed = dam_break(0.2, 300);
    resumed.restore(&ckpt).unwrap();
    resumed.run(|_| true).unwrap();
    assert_eq!(resumed.clock().step, 300);
    assert!(state(&mut resumed) == state(&mut straight), "the resumed run differs from the straight one");
}

/// With a skin only the order of the neighbour sums changes: after 300 steps (a third of
/// the surge, t ≈ 0.07 s) positions agree with a rebuild every step to round-off amplified
/// by the flow. The bound 1e-12 m is 1.4e-10 dx (measured: 3e-16 m); printed.
#[test]
fn a_skin_changes_only_the_summation_order() {
    let mut exact = dam_break(0.0, 300);
    exact.run(|_| true).unwrap();
    let (rebuilds, uses) = skin_counts(&exact);
    assert_eq!(rebuilds, uses, "no skin: a build every step");
    let a = exact.particles();
    for s in [0.1, 0.3] {
        let mut sim = dam_break(s, 300);
        sim.run(|_| true).unwrap();
        let b = sim.particles();
        let dx_max = a.iter().zip(&b).map(|(p, q)| (p.x - q.x).length()).fold(0.0, f64::max);
        println!(
            "skin {s}: largest position difference {dx_max:e} m after 300 steps, {:?}",
            skin_counts(&sim)
        );
        assert!(dx_max < 1e-12, "skin {s}: positions differ by {dx_max:e} m");
        assert!(
            dx_max > 0.0 || s == 0.0,
            "skin {s}: identical bits, so the order did not change: suspicious"
        );
    }
}

/// A periodic column narrower than 2.5 enlarged supports (`upward_seepage.ron`, 5 cm wide, at
/// the coarse dx = 7.14 mm of `seepage.rs`: h = 9.3 mm, room for s ≤ 0.077) runs with the skin
/// it can hold instead of refusing to build with the grid's "period too short".
#[test]
fn a_narrow_periodic_scene_gets_the_skin_it_can_hold() {
    let mut sim = common::build(
        "upward_seepage.ron",
        &["resolution.dx=0.00714", "numerics.neighbour_skin=0.1", "time.max_steps=5"],
    );
    let config = sim.world.resource::<SimConfig<DVec2>>();
    let (s, h) = (config.neighbour_skin, config.h);
    let width = config.periodic[0].expect("a periodic x axis").length();
    assert!(s > 0.07 && s < 0.1, "skin {s}");
    // the largest that fits: 5 cells of (1 + s)·h across the period
    assert!(width >= 5.0 * (1.0 + s) * h, "skin {s} does not fit {width} m");
    sim.run(|_| true).unwrap();
    assert_eq!(sim.clock().step, 5);
}

/// A checkpoint taken right before a step at which the lists are rebuilt: the resumed run
/// must rebuild there too (from the positions, not from the checkpoint's reference), and a
/// checkpoint in the middle of a kept list must keep it.
#[test]
fn a_run_resumed_right_before_a_rebuild_rebuilds_as_the_straight_one() {
    let mut straight = dam_break(0.2, 300);
    let mut rebuilt_at = Vec::new();
    for step in 1..=300 {
        let before = skin_counts(&straight).0;
        straight.step().unwrap();
        if skin_counts(&straight).0 > before {
            rebuilt_at.push(step);
        }
    }
    let before_rebuild = rebuilt_at.iter().copied().find(|&s| s > 150).unwrap() - 1;
    let kept = (150..300).find(|s| !rebuilt_at.contains(s) && !rebuilt_at.contains(&(s + 1))).unwrap();
    for k in [before_rebuild, kept] {
        let mut first = dam_break(0.2, 300);
        (0..k).for_each(|_| first.step().unwrap());
        let ckpt = Checkpoint::<DVec2>::from_bytes(&first.checkpoint(7).unwrap().to_bytes()).unwrap();
        let mut resumed = dam_break(0.2, 300);
        resumed.restore(&ckpt).unwrap();
        resumed.run(|_| true).unwrap();
        assert!(
            state(&mut resumed) == state(&mut straight),
            "resumed after step {k} (rebuilds at {rebuilt_at:?}): differs"
        );
    }
}
