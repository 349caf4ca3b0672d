//! Decomposed runs (the MPI issue): ranks as threads ([`ThreadComm`]) give every particle the
//! state of the run in one process bit for bit, with the energy budget equal up to
//! round-off; what is not supported yet is refused by name.

use crate::common;
use glam::{DVec2, DVec3};
use std::sync::Arc;
use terrasph::engine::checkpoint::Checkpoint;
use terrasph::engine::decompose::DecomposeError;
use terrasph::engine::ground::cache::ParticleCache;
use terrasph::engine::ground::comm::{Comm, Communicator, ThreadComm};
use terrasph::engine::services::domains::Domains;
use terrasph::engine::services::halo::Halo;
use terrasph::engine::{SceneDimension, Simulation};

/// What a run leaves to compare: each particle's (id, state bits), the energy budget's total
/// and, for a decomposed run, rank 0's list rebuilds, its ghosts and the records it sent, and
/// the particles every rank handed to another.
struct Outcome {
    bits: Vec<(u64, Vec<u64>)>,
    energy: f64,
    rebuilds: u64,
    ghosts: usize,
    records: u64,
    migrated: u64,
    steps: u64,
}

fn bits<V: terrasph::core::Vector>(sim: &mut Simulation<V>) -> Vec<(u64, Vec<u64>)> {
    sim.gather_particles()
        .iter()
        .map(|p| {
            let mut w: Vec<u64> =
                (0..V::DIM).flat_map(|a| [p.x.get(a), p.v.get(a)]).map(f64::to_bits).collect();
            w.extend([p.rho.to_bits(), p.p.to_bits()]);
            (p.id, w)
        })
        .collect()
}

/// `build()` run for `steps` steps on `ranks` thread ranks (0: one process, no decomposition),
/// each rank on a rayon pool of one thread.
fn run<V: SceneDimension + terrasph::core::Vector>(
    build: impl Fn() -> Simulation<V> + Sync,
    ranks: usize,
    steps: u64,
) -> Outcome {
    run_shares(|_| build(), ranks, steps)
}

/// [`run`], each rank built by `build(Some((rank, ranks)))` (one process: `build(None)`).
fn run_shares<V: SceneDimension + terrasph::core::Vector>(
    build: impl Fn(Option<(usize, usize)>) -> Simulation<V> + Sync,
    ranks: usize,
    steps: u64,
) -> Outcome {
    let one = |comm: Option<ThreadComm>| {
        let mut sim = build(comm.as_ref().map(|c| (c.rank(), c.size())));
        let comm_given = comm.is_some();
        if let Some(c) = comm {
            sim.decompose(Comm(Arc::new(c))).unwrap();
        }
        common::with_threads(1, || {
            for _ in 0..steps {
                sim.step().unwrap_or_else(|e| panic!("{e}"));
            }
        });
        let energy = sim.world.resource::<terrasph::engine::services::energy::EnergyBudget>().total();
        sim.gather_rank_loads();
        let halo = sim.world.get_resource::<Halo<V>>();
        let (rebuilds, ghosts, records, migrated) =
            halo.map_or((0, 0, 0, 0), |h| (h.rebuilds, h.ghost_count(), h.records_sent, h.migrated));
        let steps = sim.clock().step;
        let loads: Vec<usize> = sim
            .world
            .get_resource::<Halo<V>>()
            .map_or(Vec::new(), |h| h.loads.iter().map(|l| l.owned).collect());
        let bits = bits(&mut sim);
        if comm_given {
            // every rank's load, gathered: each particle owned by one rank
            assert_eq!(loads.iter().sum::<usize>(), bits.len(), "the ranks' loads: {loads:?}");
        }
        Outcome { bits, energy, rebuilds, ghosts, records, migrated, steps }
    };
    if ranks == 0 {
        return one(None);
    }
    let mut out: Vec<Outcome> = std::thread::scope(|s| {
        let hs: Vec<_> = ThreadComm::group(ranks).into_iter().map(|c| s.spawn(|| one(Some(c)))).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for o in &out[1..] {
        assert_eq!(o.bits, out[0].bits, "every rank gathers the same particles");
        assert_eq!(o.energy.to_bits(), out[0].energy.to_bits(), "every rank holds the same budget");
    }
    let migrated = out.iter().map(|o| o.migrated).sum();
    let mut first = out.swap_remove(0);
    first.migrated = migrated;
    first
}

/// Compares a decomposed run with the one-process run; returns the budget's relative
/// difference.
fn same_as_one_process(name: &str, one: &Outcome, split: &Outcome) -> f64 {
    assert_eq!(split.steps, one.steps);
    assert_eq!(split.bits.len(), one.bits.len(), "{name}: particle count");
    let differ = one.bits.iter().zip(&split.bits).filter(|(a, b)| a != b).count();
    assert_eq!(differ, 0, "{name}: {differ} particles differ from the run in one process");
    let rel = ((split.energy - one.energy) / one.energy).abs();
    eprintln!(
        "{name}: {} particles bit-identical after {} steps; rank 0: {} list rebuilds, {} ghosts, {} records sent; {} particles handed on by all ranks; energy budget differs by {rel:.2e} of its total",
        one.bits.len(),
        one.steps,
        split.rebuilds,
        split.ghosts,
        split.records,
        split.migrated
    );
    rel
}

fn dam_break(sets: &'static [&'static str]) -> impl Fn() -> Simulation<DVec2> + Sync {
    move || {
        let mut all = vec!["resolution.dx=0.0073", "probes=[]"];
        all.extend_from_slice(sets);
        common::build("dam_break.ron", &all)
    }
}

#[test]
fn a_dam_break_on_two_and_three_thread_ranks_is_bit_identical_to_one_process() {
    let steps = 1000;
    let one = run(dam_break(&[]), 0, steps);
    for ranks in [2, 3] {
        let split = run(dam_break(&[]), ranks, steps);
        assert!(split.rebuilds > 2 && split.ghosts > 0 && split.migrated > 0, "the halo was exercised");
        let rel = same_as_one_process(&format!("dam break, {ranks} ranks"), &one, &split);
        assert!(rel < 1e-12, "energy budget {rel:e} of its total");
    }
    // without a skin the lists are rebuilt (and the ghosts re-chosen) every step
    let one = run(dam_break(&["numerics.neighbour_skin=0"]), 0, 60);
    let split = run(dam_break(&["numerics.neighbour_skin=0"]), 2, 60);
    assert_eq!(split.rebuilds, 60);
    same_as_one_process("dam break, no skin, 2 ranks", &one, &split);
}

#[test]
fn the_symplectic_integrator_on_two_thread_ranks_is_bit_identical_to_one_process() {
    let sets: &'static [&'static str] = &["numerics.integrator=Symplectic"];
    let one = run(dam_break(sets), 0, 150);
    let split = run(dam_break(sets), 2, 150);
    same_as_one_process("dam break, symplectic, 2 ranks", &one, &split);
}

#[test]
fn a_3d_dam_break_on_two_thread_ranks_is_bit_identical_to_one_process() {
    let build = || {
        let s = common::load("dam_break_3d.ron", &["resolution.dx=0.04", "probes=[]"]);
        terrasph::engine::from_scenario::scene3_from_scenario(&s).unwrap().build().unwrap()
    };
    let one = run::<DVec3>(build, 0, 40);
    let split = run::<DVec3>(build, 2, 40);
    same_as_one_process("3D dam break, 2 ranks", &one, &split);
}

/// The axes of rank 0's bisection after `build()` is decomposed over `ranks` thread ranks
/// (no step).
fn cut_axes<V: SceneDimension + terrasph::core::Vector>(
    build: impl Fn() -> Simulation<V> + Sync,
    ranks: usize,
) -> Vec<usize> {
    let axes: Vec<Vec<usize>> = std::thread::scope(|s| {
        let hs: Vec<_> = ThreadComm::group(ranks)
            .into_iter()
            .map(|c| {
                s.spawn(|| {
                    let mut sim = build();
                    sim.decompose(Comm(Arc::new(c))).unwrap();
                    sim.domains().unwrap().axes()
                })
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert!(axes.iter().all(|a| a == &axes[0]), "every rank cuts alike: {axes:?}");
    axes[0].clone()
}

/// Four ranks cut the tank into blocks (recursive bisection: across x, then a half across
/// y), so ghosts come from the ranks beside, above and diagonally across a corner; every
/// particle is one process's, bit for bit.
#[test]
fn a_dam_break_on_four_thread_ranks_in_blocks_is_bit_identical_to_one_process() {
    let axes = cut_axes(dam_break(&[]), 4);
    assert!(axes[0] == 0 && axes[1..].contains(&1), "blocks: across x, then across y: {axes:?}");
    let steps = 400;
    let one = run(dam_break(&[]), 0, steps);
    let split = run(dam_break(&[]), 4, steps);
    assert!(split.migrated > 0, "particles crossed a cut");
    let rel = same_as_one_process("dam break, 4 ranks in blocks", &one, &split);
    assert!(rel < 1e-12, "energy budget {rel:e} of its total");
}

/// The same in 3D: four ranks of the 3D dam break cut across two axes.
#[test]
fn a_3d_dam_break_on_four_thread_ranks_in_blocks_is_bit_identical_to_one_process() {
    let build = || {
        let s = common::load("dam_break_3d.ron", &["resolution.dx=0.04", "probes=[]"]);
        terrasph::engine::from_scenario::scene3_from_scenario(&s).unwrap().build().unwrap()
    };
    let axes = cut_axes::<DVec3>(build, 4);
    assert!(axes[1..].iter().any(|&a| a != axes[0]), "blocks, not slabs: {axes:?}");
    let one = run::<DVec3>(build, 0, 40);
    let split = run::<DVec3>(build, 4, 40);
    same_as_one_process("3D dam break, 4 ranks in blocks", &one, &split);
}

/// The soil's state (its stress and plastic strain) goes with each particle: the column
/// collapse of dry soil, which yields and flows, is the same on two ranks.
#[test]
fn a_column_collapse_on_two_thread_ranks_is_bit_identical_to_one_process() {
    let build = || common::build("column_collapse.ron", &["resolution.dx=0.01"]);
    let one = run(build, 0, 2000);
    let split = run(build, 2, 2000);
    let rel = same_as_one_process("column collapse, 2 ranks", &one, &split);
    assert!(split.migrated > 0, "particles crossed the cut");
    assert!(rel < 1e-12, "energy budget {rel:e} of its total");
}

/// Saturated soil: two phases superimposed, coupled by the pore pressure and the Darcy drag,
/// on a floor of held particles (the `Held` marker travels with them).
#[test]
fn a_saturated_column_on_two_thread_ranks_is_bit_identical_to_one_process() {
    let build = || common::build("saturated_column.ron", &[]);
    let one = run(build, 0, 300);
    let split = run(build, 2, 300);
    let rel = same_as_one_process("saturated column, 2 ranks", &one, &split);
    assert!(split.ghosts > 0);
    assert!(rel < 1e-12, "energy budget {rel:e} of its total");
}

/// Each rank built as its share of the scene (`Scene::build_rank`: only the particles of its
/// box spawned, so its memory holds its share and not the whole scene) runs as one process,
/// bit for bit: walls fixed and moving, soil, saturated soil on held particles, a nozzle, the
/// water–soil interface, a periodic channel, 2D and 3D, two to four ranks. Right after the build each rank holds
/// only its own particles, together every particle once; and a share decomposed as another
/// rank is refused.
#[test]
fn ranks_that_build_only_their_share_run_as_one_process() {
    type Scenes2 = [(&'static str, &'static [&'static str], u64, &'static [usize]); 9];
    let scenes: Scenes2 = [
        ("dam_break.ron", &["resolution.dx=0.0073", "probes=[]"], 300, &[2, 3, 4]),
        ("dam_break_gate.ron", &[], 300, &[2]),
        ("paddle.ron", &[], 300, &[2]),
        ("column_collapse.ron", &["resolution.dx=0.01"], 500, &[2]),
        ("saturated_column.ron", &[], 200, &[2]),
        ("jet_saturated.ron", &["resolution.dx=0.01"], 400, &[2]),
        ("water_on_sand.ron", &[], 300, &[2]),
        // periodic along the flow: the share's cut on wrapped positions
        ("poiseuille.ron", &[], 300, &[2, 3]),
        // the density by summation (a confined flow: no free surface to thin the sums), its
        // sums refreshed at the ghosts
        ("poiseuille.ron", &["numerics.density=Summation"], 300, &[2]),
    ];
    for (file, sets, steps, ranks) in scenes {
        let scene =
            || terrasph::engine::from_scenario::scene_from_scenario(&common::load(file, sets)).unwrap();
        let one = run(|| scene().build().unwrap(), 0, steps);
        for &n in ranks {
            let held: Vec<usize> = (0..n).map(|r| scene().build_rank(r, n).unwrap().owned_count()).collect();
            let total = scene().build().unwrap().owned_count();
            assert_eq!(held.iter().sum::<usize>(), total, "{file}, {n} ranks: every particle once: {held:?}");
            assert!(held.iter().all(|&k| k < total), "{file}, {n} ranks: each a share: {held:?}");
            let split = run_shares(
                |share| match share {
                    Some((r, n)) => scene().build_rank(r, n).unwrap(),
                    None => scene().build().unwrap(),
                },
                n,
                steps,
            );
            let rel = same_as_one_process(&format!("{file}, {n} ranks, built as shares"), &one, &split);
            assert!(rel < 1e-12, "{file}: energy budget {rel:e} of its total");
        }
    }
    let scene3 = || {
        let s = common::load("dam_break_3d.ron", &["resolution.dx=0.04", "probes=[]"]);
        terrasph::engine::from_scenario::scene3_from_scenario(&s).unwrap()
    };
    // a particle wall that moves through the cut: its particles spawned by their owner
    let one = run(|| piston_scene().build().unwrap(), 0, 400);
    let split = run_shares(
        |share| match share {
            Some((r, n)) => piston_scene().build_rank(r, n).unwrap(),
            None => piston_scene().build().unwrap(),
        },
        2,
        400,
    );
    assert!(split.migrated > 0, "the piston's particles crossed the cut");
    same_as_one_process("piston, 2 ranks, built as shares", &one, &split);
    let one = run::<DVec3>(|| scene3().build().unwrap(), 0, 40);
    for n in [2, 4] {
        let split = run_shares::<DVec3>(
            |share| match share {
                Some((r, n)) => scene3().build_rank(r, n).unwrap(),
                None => scene3().build().unwrap(),
            },
            n,
            40,
        );
        same_as_one_process(&format!("3D dam break, {n} ranks, built as shares"), &one, &split);
    }
    // a share is decomposed as the rank it was built for
    let mut wrong = scene3().build_rank(1, 2).unwrap();
    let c = ThreadComm::group(1).remove(0);
    assert_eq!(
        wrong.decompose(Comm(Arc::new(c))).unwrap_err().to_string(),
        "the simulation was built as rank 1's share of 2, but is decomposed as rank 0 of 1: build it with Scene::build_rank(0, 1)"
    );
}

#[test]
fn a_scene_with_what_ranks_do_not_exchange_yet_is_refused_by_name() {
    let comm = || Comm(Arc::new(ThreadComm::group(1).remove(0)));
    /// A plugin of the user's, whose state the ranks would not know to exchange.
    #[derive(Debug)]
    struct Tracer;
    impl terrasph::engine::ground::plugin::SphPlugin<DVec2> for Tracer {
        fn name(&self) -> &'static str {
            "tracer"
        }
        fn build(&self, _: &mut bevy_ecs::world::World, _: &mut bevy_ecs::schedule::Schedule) {}
    }
    let s = common::load("dam_break.ron", &["resolution.dx=0.0073"]);
    let mut scene = terrasph::engine::from_scenario::scene_from_scenario(&s).unwrap();
    scene.add_plugin(Tracer);
    let mut traced = scene.build().unwrap();
    assert_eq!(traced.decompose(comm()), Err(DecomposeError::Plugin("tracer")));
    assert_eq!(
        DecomposeError::Plugin("tracer").to_string(),
        "the scene needs the `tracer` plugin, which a run over several ranks does not support yet (supported: core, water, walls, soil, seepage, hold, inflow, interface, and a plugin whose `SphPlugin::supports_ranks` says so)"
    );
    let mut twice = common::build("dam_break.ron", &["resolution.dx=0.0073", "probes=[]"]);
    twice.decompose(comm()).unwrap();
    assert_eq!(twice.decompose(comm()), Err(DecomposeError::TooLate("it is decomposed already")));
}

/// Runs the coarse dam break to `end` with frames every `every` into `dir` on `ranks` thread
/// ranks (0: one process); rank 0 writes.
fn run_with_output(dir: &std::path::Path, ranks: usize, end: f64, every: f64) {
    let sets = [
        "resolution.dx=0.0073".to_string(),
        "probes=[]".to_string(),
        format!("time.end={end}"),
        format!("output.every={every}"),
    ];
    let build = || {
        let s: Vec<&str> = sets.iter().map(String::as_str).collect();
        common::build("dam_break.ron", &s)
    };
    let plan = terrasph::engine::OutputPlan { every, probe_every: every };
    let formats = terrasph::io::Formats { vtu: true, csv: true };
    let one = |comm: Option<ThreadComm>| {
        let mut sim = build();
        let rank = comm.as_ref().map_or(0, terrasph::engine::ground::comm::Communicator::rank);
        if let Some(c) = comm {
            sim.decompose(Comm(Arc::new(c))).unwrap();
        }
        if rank == 0 {
            sim.attach_output(terrasph::io::OutputDir::create(dir, formats).unwrap(), plan).unwrap();
        } else {
            sim.attach_rank_output(dir, plan).unwrap();
        }
        common::with_threads(1, || sim.run(|_| true).unwrap());
    };
    if ranks == 0 {
        one(None);
    } else {
        std::thread::scope(|s| {
            for c in ThreadComm::group(ranks) {
                s.spawn(|| one(Some(c)));
            }
        });
    }
}

/// A frame's particles read back from a `.vtu` or from the pieces of a `.pvtu`, each
/// particle's row (its id, position and every array's values, as bits) sorted by id.
fn frame_rows(path: &std::path::Path) -> (Vec<(String, usize)>, Vec<Vec<u64>>) {
    let (points, arrays) = terrasph::io::read_frame_points(path).unwrap();
    let names = arrays.iter().map(|a| (a.0.clone(), a.1)).collect();
    let id = arrays.iter().find(|a| a.0 == "id").expect("an id array");
    let mut rows: Vec<Vec<u64>> = (0..points.len())
        .map(|i| {
            let mut r = vec![id.2[i] as u64];
            r.extend(points[i].iter().map(|x| x.to_bits()));
            for (_, k, v) in &arrays {
                r.extend(v[i * k..(i + 1) * k].iter().map(|x| x.to_bits()));
            }
            r
        })
        .collect();
    rows.sort_unstable_by_key(|r| r[0]);
    (names, rows)
}

#[test]
fn a_decomposed_run_writes_one_piece_per_rank_and_the_csv_of_one_process_byte_for_byte() {
    let tmp = std::env::temp_dir().join(format!("terrasph-decomposed-frames-{}", std::process::id()));
    let (a, b) = (tmp.join("one"), tmp.join("two"));
    let _ = std::fs::remove_dir_all(&tmp);
    run_with_output(&a, 0, 0.05, 0.01);
    run_with_output(&b, 2, 0.05, 0.01);
    let names = |d: &std::path::Path| {
        let mut n: Vec<String> =
            std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
        n.sort();
        n
    };
    let csv = names(&a.join("csv"));
    assert_eq!(csv.len(), 6, "frames 0 to 5");
    assert_eq!(names(&b.join("csv")), csv);
    for n in &csv {
        let read = |d: &std::path::Path| std::fs::read(d.join("csv").join(n)).unwrap();
        assert!(read(&a) == read(&b), "csv/{n} differs between one process and two ranks");
    }
    // one process: frame_N.vtu; two ranks: frame_N.pvtu over frame_N_r0.vtu and frame_N_r1.vtu
    let pieces: Vec<String> = (0..6)
        .flat_map(|i| {
            [format!("frame_{i:06}.pvtu"), format!("frame_{i:06}_r0.vtu"), format!("frame_{i:06}_r1.vtu")]
        })
        .collect();
    let mut want = pieces.clone();
    want.sort();
    assert_eq!(names(&b.join("vtu")), want);
    let mut particles = Vec::new();
    for i in 0..6 {
        let (na, ra) = frame_rows(&a.join(format!("vtu/frame_{i:06}.vtu")));
        let (nb, rb) = frame_rows(&b.join(format!("vtu/frame_{i:06}.pvtu")));
        assert_eq!(na, nb, "frame {i}: the arrays");
        assert!(ra == rb, "frame {i}: the particles of the pieces differ from one process's");
        let (_, r0) = frame_rows(&b.join(format!("vtu/frame_{i:06}_r0.vtu")));
        let (_, r1) = frame_rows(&b.join(format!("vtu/frame_{i:06}_r1.vtu")));
        assert!(!r0.is_empty() && !r1.is_empty(), "frame {i}: each rank writes its own particles");
        particles.push((r0.len(), r1.len()));
    }
    let pvd = |d: &std::path::Path| terrasph::io::read_pvd(&d.join("series.pvd")).unwrap();
    let (pa, pb) = (pvd(&a), pvd(&b));
    assert_eq!(pa.len(), 6);
    for ((ta, fa), (tb, fb)) in pa.iter().zip(&pb) {
        assert_eq!(ta.to_bits(), tb.to_bits());
        assert_eq!(fb, &fa.replace(".vtu", ".pvtu"), "series.pvd lists the .pvtu");
    }
    let energy = |d: &std::path::Path| std::fs::read_to_string(d.join("energy.csv")).unwrap();
    let (ea, eb) = (energy(&a), energy(&b));
    assert_eq!(ea.lines().count(), eb.lines().count(), "energy.csv rows");
    eprintln!(
        "6 frames: csv identical, pieces (rank 0, rank 1) {particles:?} equal one process's vtu; energy.csv identical: {}",
        ea == eb
    );
    std::fs::remove_dir_all(&tmp).unwrap();
}

/// A rank that cannot write its piece of a frame stops every rank at that frame with an
/// error naming the rank and its reason; the frames written before stay listed, and the frame
/// is not (no `.pvtu` over a missing piece).
#[test]
fn a_rank_that_cannot_write_its_piece_stops_every_rank_and_keeps_the_frames_written() {
    let dir = std::env::temp_dir().join(format!("terrasph-decomposed-piece-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    // a folder where rank 1's piece of frame 2 would go: its write cannot be renamed into place
    let blocked = dir.join("vtu/frame_000002_r1.vtu");
    std::fs::create_dir_all(blocked.join("x")).unwrap();
    let plan = terrasph::engine::OutputPlan { every: 0.01, probe_every: 0.01 };
    let one = |c: ThreadComm| {
        let mut sim = common::build("dam_break.ron", &["resolution.dx=0.0073", "probes=[]", "time.end=0.05"]);
        let rank = terrasph::engine::ground::comm::Communicator::rank(&c);
        sim.decompose(Comm(Arc::new(c))).unwrap();
        if rank == 0 {
            let formats = terrasph::io::Formats { vtu: true, csv: true };
            sim.attach_output(terrasph::io::OutputDir::create(&dir, formats).unwrap(), plan).unwrap();
        } else {
            sim.attach_rank_output(&dir, plan).unwrap();
        }
        let r = common::with_threads(1, || sim.run(|_| true));
        (rank, r.map_err(|e| e.to_string()), sim.clock().step)
    };
    let ends: Vec<_> = std::thread::scope(|s| {
        let hs: Vec<_> = ThreadComm::group(2).into_iter().map(|c| s.spawn(|| one(c))).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(ends[0].2, ends[1].2, "both ranks stop at the same step");
    let zero = ends[0].1.as_ref().expect_err("rank 0 fails");
    let one_ = ends[1].1.as_ref().expect_err("rank 1 fails");
    assert!(
        zero.contains(&format!(
            "rank 1 could not write its piece of the frame: cannot write {}: ",
            blocked.display()
        )),
        "rank 0: {zero}"
    );
    assert!(one_.contains(&format!("cannot write {}", blocked.display())), "rank 1: {one_}");
    let index = std::fs::read_to_string(dir.join("frames.csv")).unwrap();
    let listed: Vec<&str> = index.lines().skip(1).map(|l| l.split(',').nth(3).unwrap()).collect();
    // frames 0 and 1 kept; frame 2 not listed; the state at the failure written after it as
    // the last frame (as in one process, `Simulation::run`)
    assert_eq!(
        listed,
        ["vtu/frame_000000.pvtu", "vtu/frame_000001.pvtu", "vtu/frame_000003.pvtu"],
        "frames 0, 1 and the last"
    );
    for f in &listed {
        let (points, _) = terrasph::io::read_pvtu_points(&dir.join(f)).unwrap();
        assert!(!points.is_empty());
    }
    assert!(!dir.join("vtu/frame_000002.pvtu").exists(), "no .pvtu over a missing piece");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Rank 0's probe rows of `build()` stepped `steps` times with the probes sampled every
/// `every` s, on `ranks` thread ranks (0: one process); every rank's rows are checked to be
/// rank 0's. Also the axis of the first cut (None in one process).
fn probe_rows(
    build: impl Fn() -> Simulation<DVec2> + Sync,
    ranks: usize,
    steps: u64,
    every: f64,
) -> (Vec<Vec<f64>>, Option<usize>) {
    let one = |comm: Option<ThreadComm>| {
        let mut sim = build();
        if let Some(c) = comm {
            sim.decompose(Comm(Arc::new(c))).unwrap();
        }
        sim.record_probes(every);
        common::with_threads(1, || (0..steps).for_each(|_| sim.step().unwrap_or_else(|e| panic!("{e}"))));
        (
            sim.probe_history().to_vec(),
            sim.world.get_resource::<Halo<DVec2>>().map(|h| h.domains.cuts[0].axis),
        )
    };
    if ranks == 0 {
        return one(None);
    }
    let all: Vec<(Vec<Vec<f64>>, Option<usize>)> = std::thread::scope(|s| {
        let hs: Vec<_> = ThreadComm::group(ranks).into_iter().map(|c| s.spawn(|| one(Some(c)))).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let bits = |rows: &Vec<Vec<f64>>| -> Vec<Vec<u64>> {
        rows.iter().map(|r| r.iter().map(|v| v.to_bits()).collect()).collect()
    };
    for (rows, _) in &all[1..] {
        assert_eq!(bits(rows), bits(&all[0].0), "every rank gets rank 0's probe rows");
    }
    all.into_iter().next().unwrap()
}

/// Compares probe rows column by column: the columns in `sums` (sums over particles, added
/// rank by rank) within `tol` of the column's largest magnitude, every other column bit for
/// bit. Returns the largest relative difference of the sums.
fn same_probes(name: &str, one: &[Vec<f64>], split: &[Vec<f64>], sums: &[usize], tol: f64) -> f64 {
    assert_eq!(one.len(), split.len(), "{name}: probe rows");
    assert!(one.len() > 5, "{name}: rows sampled");
    let mut worst: f64 = 0.0;
    for c in 0..one[0].len() {
        let scale = one.iter().map(|r| r[c].abs()).fold(0.0, f64::max);
        for (k, (a, b)) in one.iter().zip(split).enumerate() {
            if sums.contains(&c) {
                let rel = if scale > 0.0 { (a[c] - b[c]).abs() / scale } else { (a[c] - b[c]).abs() };
                assert!(
                    rel <= tol,
                    "{name}: row {k}, column {c}: {} against {} ({rel:e} of the column)",
                    b[c],
                    a[c]
                );
                worst = worst.max(rel);
            } else {
                assert_eq!(
                    a[c].to_bits(),
                    b[c].to_bits(),
                    "{name}: row {k}, column {c}: {} against {}",
                    b[c],
                    a[c]
                );
            }
        }
    }
    eprintln!(
        "{name}: {} rows of {} columns; sums within {worst:.2e} of their column, the rest bit for bit",
        one.len(),
        one[0].len()
    );
    worst
}

const DAM_BREAK_PROBES: &str = "probes: [
    Front(name: \"front\", origin: 0.0),
    WaterLevel(name: \"h_kernel\", x: 0.073),
    WaterLevel(name: \"h_top\", x: 0.2, method: Top),
    WaterLevel(name: \"h_wire\", x: 0.3, method: Immersed(from: 0.0)),
    Pressure(name: \"p_left\", at: (0.05, 0.02)),
    Pressure(name: \"p_right\", at: (0.45, 0.01)),
    Velocity(name: \"u\", at: (0.2, 0.01)),
    WallForce(name: \"tank\", wall: \"tank\"),
    MaxSpeed(name: \"vmax\"),
    PhaseEnergy(name: \"energy\"),
],";

/// Probes read the same values on several ranks: values at a point and along a gauge line
/// are evaluated by the rank that owns the point (its cache holds every particle within a
/// support of it, in one process's order), extremes over every rank, sums rank by rank.
#[test]
fn probes_on_two_and_three_thread_ranks_read_the_values_of_one_process() {
    let build = || {
        let s = common::load_with_probes("dam_break.ron", DAM_BREAK_PROBES, &["resolution.dx=0.0073"]);
        terrasph::engine::from_scenario::scene_from_scenario(&s).unwrap().build().unwrap()
    };
    let (one, _) = probe_rows(build, 0, 2500, 0.005);
    // columns: t, front, 3 levels, 2 pressures, u (2), tank (2), vmax (2), energy (5)
    assert_eq!(one[0].len(), 18);
    let sums = [9, 10, 13, 14, 15, 16, 17];
    for ranks in [2, 3] {
        let (split, axis) = probe_rows(build, ranks, 2500, 0.005);
        assert_eq!(axis, Some(0), "the tank is cut across x");
        same_probes(&format!("dam break probes, {ranks} ranks"), &one, &split, &sums, 1e-12);
    }
    let last = one.last().unwrap();
    assert!(last[1] > 0.5, "the surge reached the far wall: {last:?}");
    assert!(
        [2, 3, 4, 5, 6, 7].iter().all(|&c| last[c] > 0.0),
        "the gauges and pressures read water: {last:?}"
    );
}

/// A tall scene is cut across the vertical, so a gauge line crosses the cut: each of its
/// samples comes from the rank owning it; a crater probe's surface (a maximum by column) is
/// one process's, its masses sums.
#[test]
fn gauge_lines_across_the_cut_and_crater_probes_read_the_values_of_one_process() {
    let probes = "probes=[WaterLevel(name: \"h_kernel\", x: 0.025), \
        WaterLevel(name: \"h_wire\", x: 0.01, method: Immersed(from: 0.0)), \
        Pressure(name: \"p_low\", at: (0.025, 0.02)), Pressure(name: \"p_high\", at: (0.025, 0.08)), \
        Crater(name: \"crater\", x: 0.025, half_width: 0.02)]";
    let build = || common::build("saturated_column.ron", &[probes]);
    let (one, _) = probe_rows(build, 0, 200, 0.0005);
    let (split, axis) = probe_rows(build, 2, 200, 0.0005);
    assert_eq!(axis, Some(1), "the column is cut across the vertical, and so are the gauge lines");
    // t, 2 levels, 2 pressures, crater depth, width, eroded, lifted
    same_probes("saturated column probes, 2 ranks", &one, &split, &[7, 8], 1e-12);
    let last = one.last().unwrap();
    assert!(
        (last[1] - 0.1).abs() < 0.01 && (last[2] - 0.1).abs() < 0.01,
        "the levels read the surface: {last:?}"
    );
}

/// The soil of a collapsing column flows across the cut: the crater probe over its corner
/// reads one process's depth and width.
#[test]
fn a_crater_probe_on_a_collapsing_column_reads_the_values_of_one_process() {
    let build = || {
        common::build(
            "column_collapse.ron",
            &[
                "resolution.dx=0.01",
                "probes=[Crater(name: \"c\", x: 0.18, half_width: 0.05), MaxSpeed(name: \"v\")]",
            ],
        )
    };
    let (one, _) = probe_rows(build, 0, 2000, 0.01);
    let (split, _) = probe_rows(build, 2, 2000, 0.01);
    same_probes("column collapse crater, 2 ranks", &one, &split, &[3, 4], 1e-12);
    let last = one.last().unwrap();
    assert!(last[1] > 0.02 && last[3] > 0.0, "the corner of the column slid away: {last:?}");
}

/// Each rank's share of a checkpoint after `k` steps of `build()` on `ranks` thread ranks,
/// through its bytes, in rank order, with the ranks' boxes.
fn shares_after(
    build: &(impl Fn() -> Simulation<DVec2> + Sync),
    ranks: usize,
    k: u64,
) -> (Vec<Checkpoint<DVec2>>, Domains) {
    let one = |c: ThreadComm| {
        let mut sim = build();
        sim.decompose(Comm(Arc::new(c))).unwrap();
        common::with_threads(1, || (0..k).for_each(|_| sim.step().unwrap()));
        let share = Checkpoint::<DVec2>::from_bytes(&sim.checkpoint(7).unwrap().to_bytes()).unwrap();
        (share, sim.world.resource::<Halo<DVec2>>().domains.clone())
    };
    let all: Vec<_> = std::thread::scope(|s| {
        let hs: Vec<_> = ThreadComm::group(ranks).into_iter().map(|c| s.spawn(move || one(c))).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let domains = all[0].1.clone();
    (all.into_iter().map(|a| a.0).collect(), domains)
}

/// `build()` restored from `ckpt` and stepped to `total` on `ranks` thread ranks (0: one
/// process), cut into `domains` when given; every particle's state bits.
fn resumed_bits(
    build: &(impl Fn() -> Simulation<DVec2> + Sync),
    ckpt: &Checkpoint<DVec2>,
    ranks: usize,
    domains: Option<Domains>,
    total: u64,
) -> Vec<(u64, Vec<u64>)> {
    let one = |c: Option<ThreadComm>| {
        let mut sim = build();
        sim.restore(ckpt).unwrap();
        if let Some(c) = c {
            sim.decompose_into(Comm(Arc::new(c)), domains.clone()).unwrap();
        }
        common::with_threads(1, || (ckpt.clock.step..total).for_each(|_| sim.step().unwrap()));
        bits(&mut sim)
    };
    if ranks == 0 {
        return one(None);
    }
    let all: Vec<_> = std::thread::scope(|s| {
        let hs: Vec<_> = ThreadComm::group(ranks).into_iter().map(|c| s.spawn(|| one(Some(c)))).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    all.into_iter().next().unwrap()
}

/// A checkpoint of two ranks (each its share, merged) resumes bit for bit in one process,
/// on two ranks with the same boxes and on three: taken right before a list rebuild and in
/// the middle of a kept list (the resumed ranks cut where the particles stood at the last
/// rebuild, and keep the ghosts of then).
#[test]
fn a_checkpoint_of_two_ranks_resumes_bit_for_bit_on_one_two_and_three() {
    let build = dam_break(&[]);
    let total = 400;
    let mut straight = build();
    let mut rebuilt_at = Vec::new();
    common::with_threads(1, || {
        for step in 1..=total {
            let before = straight.world.resource::<ParticleCache<DVec2>>().skin.rebuilds;
            straight.step().unwrap();
            if straight.world.resource::<ParticleCache<DVec2>>().skin.rebuilds > before {
                rebuilt_at.push(step);
            }
        }
    });
    let expected = bits(&mut straight);
    let before_rebuild = rebuilt_at.iter().copied().find(|&s| s > 150).unwrap() - 1;
    let kept = (150..total).find(|s| !rebuilt_at.contains(s) && !rebuilt_at.contains(&(s + 1))).unwrap();
    for k in [before_rebuild, kept] {
        let (shares, domains) = shares_after(&build, 2, k);
        assert!(shares.iter().all(|s| !s.particles.is_empty() && s.neighbour_reference.is_some()));
        let merged = Checkpoint::merge(shares).unwrap();
        assert_eq!(merged.particles.len(), expected.len(), "the shares hold every particle once");
        for (ranks, cut) in [(0, None), (2, Some(domains.clone())), (3, None)] {
            let got = resumed_bits(&build, &merged, ranks, cut, total);
            let differ = got.iter().zip(&expected).filter(|(a, b)| a != b).count();
            assert_eq!(
                differ, 0,
                "checkpoint after step {k} (rebuilds at {rebuilt_at:?}) resumed on {ranks} ranks"
            );
        }
        eprintln!(
            "checkpoint of 2 ranks after step {k}: resumed in one process, on 2 and 3 ranks, bit-identical at step {total}"
        );
    }
}

/// Water born in a nozzle whose exit the cut crosses: every rank advances the emitter alike
/// and spawns the particles born in its box, with one process's ids; the outlets' removals,
/// the releases from the buffer and the nozzle's work are added over the ranks in id order.
/// Dry and saturated sand; the probes (crater, largest speed, energy by phase) too, and a
/// checkpoint of two ranks resumed on three.
#[test]
fn a_jet_on_two_thread_ranks_is_bit_identical_to_one_process() {
    for file in ["jet_dry.ron", "jet_saturated.ron"] {
        let build = || common::build(file, &["resolution.dx=0.01"]);
        let one = run(build, 0, 800);
        let split = run(build, 2, 800);
        assert!(one.bits.len() > 1010, "{file}: the nozzle emitted ({} particles)", one.bits.len());
        let rel = same_as_one_process(&format!("{file}, 2 ranks"), &one, &split);
        assert!(rel < 1e-12, "{file}: energy budget {rel:e} of its total");
        let (rows, _) = probe_rows(build, 0, 800, 0.0002);
        let (split_rows, axis) = probe_rows(build, 2, 800, 0.0002);
        assert_eq!(axis, Some(0), "{file}: cut across x, through the nozzle at x = 0.25 m");
        // t, crater (depth, width, eroded, lifted), vmax (2), energy (5)
        same_probes(&format!("{file} probes, 2 ranks"), &rows, &split_rows, &[3, 4, 7, 8, 9, 10, 11], 1e-12);
    }
    let build = || common::build("jet_dry.ron", &["resolution.dx=0.01"]);
    let (shares, _) = shares_after(&build, 2, 500);
    let merged = Checkpoint::merge(shares).unwrap();
    assert!(merged.inflow.as_ref().is_some_and(|f| !f.buffer.is_empty()), "the nozzle's buffer is in it");
    let straight = run(build, 0, 800);
    let resumed = resumed_bits(&build, &merged, 3, None, 800);
    assert!(resumed == straight.bits, "a checkpoint of the jet on 2 ranks resumed on 3");
}

/// Water pushed by a particle piston, which runs through the cut of two ranks.
fn piston_scene() -> terrasph::engine::Scene<DVec2> {
    let ron = r#"(
    version: 1,
    name: "piston",
    resolution: (dx: 0.01),
    time: (end: 1.0),
    materials: { "water": Water(density: 1000.0, alpha: 0.05) },
    bodies: [(material: "water", shape: Rectangle(min: (0.0, 0.0), max: (0.4, 0.2)))],
    walls: [
        (name: "tank", points: [(-0.1, 0.0), (0.4, 0.0), (0.4, 0.35)], model: Particles(layers: 3, no_slip: false)),
        (name: "piston", points: [(0.0, 0.0), (0.0, 0.35)], model: Particles(layers: 3, no_slip: false),
         motion: Translate(velocity: (1.5, 0.0), start: 0.0)),
    ],
    output: (every: 0.1),
)"#;
    let s = terrasph::scenario::load_str(ron, "piston.ron", &[]).unwrap_or_else(|e| panic!("{e}"));
    terrasph::engine::from_scenario::scene_from_scenario(&s).unwrap()
}

/// Moving walls: a rising repulsive gate (the gated dam break), a turning repulsive paddle,
/// and a particle piston pushed through the cut (its wall particles handed from rank to
/// rank with their motion); the walls' work enters every rank's budget summed over the ranks.
#[test]
fn moving_walls_on_two_thread_ranks_are_bit_identical_to_one_process() {
    let piston = || piston_scene().build().unwrap();
    let one = run(piston, 0, 1000);
    let split = run(piston, 2, 1000);
    assert!(split.migrated > 40, "the piston's particles crossed the cut ({} handed on)", split.migrated);
    let rel = same_as_one_process("piston through the cut, 2 ranks", &one, &split);
    assert!(rel < 1e-12, "energy budget {rel:e} of its total");
    for file in ["dam_break_gate.ron", "paddle.ron"] {
        let build = || common::build(file, &[]);
        let one = run(build, 0, 600);
        let split = run(build, 2, 600);
        let rel = same_as_one_process(&format!("{file}, 2 ranks"), &one, &split);
        assert!(rel < 1e-12, "{file}: energy budget {rel:e} of its total");
    }
}

/// Water on an impermeable sand bed, still water over a clay layer and a submerged slope: the
/// water–soil interface's pair pass (the soil side at the water's pressure extrapolated to
/// it) over two ranks.
#[test]
fn the_water_soil_interface_on_two_thread_ranks_is_bit_identical_to_one_process() {
    for (file, steps) in [("water_on_sand.ron", 600), ("submerged_slope.ron", 300)] {
        let build = || common::build(file, &[]);
        let one = run(build, 0, steps);
        let split = run(build, 2, steps);
        let rel = same_as_one_process(&format!("{file}, 2 ranks"), &one, &split);
        assert!(rel < 1e-12, "{file}: energy budget {rel:e} of its total");
    }
    // water over the whole layer, so the interface crosses the cut (its extrapolated pressure
    // sent to the ghosts: a halo of one support)
    let build = || crate::interface::still_water_on_soil(0.02, 1.0, 0.6);
    let one = run(build, 0, 300);
    let split = run(build, 2, 300);
    let rel = same_as_one_process("still water on a clay layer, 2 ranks", &one, &split);
    assert!(rel < 1e-12, "still water on clay: energy budget {rel:e} of its total");
}

/// Re-cutting the boxes by measured cost moves particles between ranks and changes no
/// answer: with a threshold of 0 every check re-cuts (any difference in the ranks' compute
/// times), and the dam break on two ranks is still one process's, bit for bit.
#[test]
fn re_cutting_the_boxes_by_cost_leaves_the_answers_unchanged() {
    let build = dam_break(&[]);
    let one = run(&build, 0, 1000);
    let threads = |c: ThreadComm| {
        let mut sim = build();
        sim.decompose(Comm(Arc::new(c))).unwrap();
        sim.set_rebalance(Some(terrasph::engine::services::halo::Rebalance { threshold: 0.0, every: 1 }));
        common::with_threads(1, || (0..1000).for_each(|_| sim.step().unwrap()));
        let (recuts, migrated) = {
            let h = sim.world.resource::<Halo<DVec2>>();
            (h.recuts, h.migrated)
        };
        (bits(&mut sim), recuts, migrated)
    };
    let all: Vec<_> = std::thread::scope(|s| {
        let hs: Vec<_> = ThreadComm::group(2).into_iter().map(|c| s.spawn(|| threads(c))).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let (got, recuts, _) = &all[0];
    let migrated: u64 = all.iter().map(|a| a.2).sum();
    eprintln!("2 ranks re-cut {recuts} times by cost, {migrated} particles handed on");
    assert!(*recuts > 0, "the boxes were re-cut");
    assert!(got == &one.bits, "re-cut by cost, the dam break differs from one process");
}

/// A plugin of the user's that says it runs over ranks is decomposed; one that keeps a
/// per-particle value in checkpoints without carrying it to the other ranks is refused,
/// naming the value.
#[test]
fn a_plugin_that_says_it_runs_over_ranks_is_decomposed_unless_a_value_it_keeps_is_not_carried() {
    use terrasph::engine::services::checkpoint_fields::{CheckpointField, add_checkpoint_field};
    let comm = || Comm(Arc::new(ThreadComm::group(1).remove(0)));
    #[derive(Debug)]
    struct Tracer {
        carried: bool,
    }
    impl terrasph::engine::ground::plugin::SphPlugin<DVec2> for Tracer {
        fn name(&self) -> &'static str {
            "tracer"
        }
        fn build(&self, world: &mut bevy_ecs::world::World, _: &mut bevy_ecs::schedule::Schedule) {
            let field = CheckpointField { name: "tracer.dye", read: |_, _| Some(0.0), write: |_, _, _| {} };
            add_checkpoint_field(world, field);
            if self.carried {
                terrasph::engine::services::halo_record::add_halo_field(world, field);
            }
        }
        fn supports_ranks(&self) -> bool {
            true
        }
    }
    for carried in [true, false] {
        let s = common::load("dam_break.ron", &["resolution.dx=0.0073", "probes=[]"]);
        let mut scene = terrasph::engine::from_scenario::scene_from_scenario(&s).unwrap();
        scene.add_plugin(Tracer { carried });
        let mut sim = scene.build().unwrap();
        let got = sim.decompose(comm());
        if carried {
            assert_eq!(got, Ok(()));
        } else {
            assert_eq!(got, Err(DecomposeError::NotCarried("tracer.dye")));
            assert_eq!(
                DecomposeError::NotCarried("tracer.dye").to_string(),
                "the plugin value `tracer.dye` is kept in checkpoints but not carried to the other ranks: its plugin should register it with `halo_record::add_halo_field` too"
            );
        }
    }
}
