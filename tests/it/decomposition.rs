//! Decomposed runs (the MPI issue): ranks as threads ([`ThreadComm`]) give every particle the
//! state of the run in one process bit for bit, with the energy budget equal up to
//! round-off; what is not supported yet is refused by name.

use crate::common;
use glam::{DVec2, DVec3};
use std::sync::Arc;
use terrasph::engine::decompose::DecomposeError;
use terrasph::engine::ground::comm::{Comm, ThreadComm};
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
    let one = |comm: Option<ThreadComm>| {
        let mut sim = build();
        if let Some(c) = comm {
            sim.decompose(Comm(Arc::new(c))).unwrap();
        }
        common::with_threads(1, || {
            for _ in 0..steps {
                sim.step().unwrap_or_else(|e| panic!("{e}"));
            }
        });
        let energy = sim.world.resource::<terrasph::engine::services::energy::EnergyBudget>().total();
        let halo = sim.world.get_resource::<Halo<V>>();
        let (rebuilds, ghosts, records, migrated) =
            halo.map_or((0, 0, 0, 0), |h| (h.rebuilds, h.ghost_count(), h.records_sent, h.migrated));
        let steps = sim.clock().step;
        Outcome { bits: bits(&mut sim), energy, rebuilds, ghosts, records, migrated, steps }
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

#[test]
fn a_scene_with_what_ranks_do_not_exchange_yet_is_refused_by_name() {
    let comm = || Comm(Arc::new(ThreadComm::group(1).remove(0)));
    let mut jet = common::build("jet_dry.ron", &["resolution.dx=0.01", "probes=[]"]);
    assert_eq!(jet.decompose(comm()), Err(DecomposeError::Plugin("inflow")));
    assert_eq!(
        DecomposeError::Plugin("inflow").to_string(),
        "the scene needs the `inflow` plugin, which a run over several ranks does not support yet (supported: core, water, walls, soil, seepage, hold)"
    );
    let mut probes = common::build("dam_break.ron", &["resolution.dx=0.0073"]);
    assert_eq!(probes.decompose(comm()), Err(DecomposeError::Unsupported("probes")));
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
            sim.attach_output_plan(plan).unwrap();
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

#[test]
fn a_decomposed_run_writes_the_frames_of_one_process_byte_for_byte() {
    let tmp = std::env::temp_dir().join(format!("terrasph-decomposed-frames-{}", std::process::id()));
    let (a, b) = (tmp.join("one"), tmp.join("two"));
    let _ = std::fs::remove_dir_all(&tmp);
    run_with_output(&a, 0, 0.05, 0.01);
    run_with_output(&b, 2, 0.05, 0.01);
    let mut compared = 0;
    for sub in ["csv", "vtu"] {
        let mut names: Vec<_> =
            std::fs::read_dir(a.join(sub)).unwrap().map(|e| e.unwrap().file_name()).collect();
        names.sort();
        assert_eq!(names.len(), 6, "frames 0 to 5 in {sub}");
        for n in &names {
            let (x, y) =
                (std::fs::read(a.join(sub).join(n)).unwrap(), std::fs::read(b.join(sub).join(n)).unwrap());
            assert!(x == y, "{sub}/{n:?} differs between one process and two ranks");
            compared += 1;
        }
    }
    let energy = |d: &std::path::Path| std::fs::read_to_string(d.join("energy.csv")).unwrap();
    let (ea, eb) = (energy(&a), energy(&b));
    assert_eq!(ea.lines().count(), eb.lines().count(), "energy.csv rows");
    eprintln!("{compared} frame files identical; energy.csv identical: {}", ea == eb);
    std::fs::remove_dir_all(&tmp).unwrap();
}
