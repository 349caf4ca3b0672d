//! The heat plugin over several ranks (ranks as threads, `ThreadComm`): it says so
//! (`SphPlugin::supports_ranks`) and carries its temperature to ghosts and migrants, so the
//! warm water sloshing in its tank is bit-identical to one process, temperatures included, and
//! a checkpoint of two ranks (the temperature in each share) resumes in one process bit for bit.

use std::sync::Arc;
use terrasph_engine::from_scenario::scene_from_scenario;
use terrasph_engine::ground::comm::{Comm, ThreadComm};
use terrasph_engine::plugin_sections::PluginSections;
use terrasph_engine::{Checkpoint, Simulation};

/// Warm water released from the left half of a tank (it sloshes, so particles cross the cut),
/// the left quarter hot.
fn build() -> Simulation<glam::DVec2> {
    let text = r#"(
    version: 1,
    name: "warm dam break",
    gravity: (0.0, -9.81),
    resolution: (dx: 0.02),
    time: (end: 1.0),
    materials: { "water": Water(density: 1000.0) },
    bodies: [(material: "water", shape: Rectangle(min: (0.0, 0.0), max: (0.4, 0.3)))],
    walls: [(name: "tank", points: [(0.0, 0.5), (0.0, 0.0), (0.8, 0.0), (0.8, 0.5)], model: Particles(layers: 3))],
    domain: (min: (-0.1, -0.1), max: (0.9, 0.7)),
    output: (every: 0.1),
    plugins: { "heat": (
        materials: { "water": (conductivity: 500.0, heat_capacity: 4180.0, initial: 293.15) },
        regions: [(min: (0.0, 0.0), max: (0.2, 0.3), temperature: 353.15)],
    ) },
)"#;
    let s = terrasph_scenario::parse_str(text, "warm_dam_break.ron").unwrap();
    let mut scene = scene_from_scenario(&s).unwrap();
    terrasph_heat::register(PluginSections::default()).apply(&s, &mut scene).unwrap();
    scene.build().unwrap()
}

/// Every owned particle's (id, position, velocity, temperature) as bits, sorted by id.
fn state(sim: &mut Simulation<glam::DVec2>) -> Vec<(u64, [u64; 5])> {
    let temps: std::collections::HashMap<u64, f64> =
        terrasph_heat::temperatures::<glam::DVec2>(&mut sim.world).into_iter().collect();
    let mut v: Vec<(u64, [u64; 5])> = sim
        .particles()
        .iter()
        .map(|p| (p.id, [p.x.x, p.x.y, p.v.x, p.v.y, temps[&p.id]].map(f64::to_bits)))
        .collect();
    v.sort_unstable_by_key(|r| r.0);
    v
}

fn one_thread<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(f)
}

/// Each of `ranks` thread ranks steps its decomposed copy `steps` times and gives
/// `finish(sim)`, in rank order.
fn on_ranks<T: Send>(
    ranks: usize,
    steps: u64,
    finish: impl Fn(&mut Simulation<glam::DVec2>) -> T + Sync,
) -> Vec<T> {
    std::thread::scope(|s| {
        let hs: Vec<_> = ThreadComm::group(ranks)
            .into_iter()
            .map(|c| {
                let finish = &finish;
                s.spawn(move || {
                    let mut sim = build();
                    sim.decompose(Comm(Arc::new(c))).unwrap();
                    one_thread(|| (0..steps).for_each(|_| sim.step().unwrap()));
                    finish(&mut sim)
                })
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

#[test]
fn warm_water_on_two_thread_ranks_is_bit_identical_to_one_process_with_its_temperatures() {
    let steps = 600;
    let mut one = build();
    one_thread(|| (0..steps).for_each(|_| one.step().unwrap()));
    let expected = state(&mut one);
    // water warmed or cooled by conduction (the walls carry 0 K and do not conduct)
    let between =
        expected.iter().map(|r| f64::from_bits(r.1[4])).filter(|&t| t > 293.16 && t < 353.14).count();
    assert!(between > 20, "heat has been conducted: {between} particles between the two temperatures");
    let mut got: Vec<(u64, [u64; 5])> = on_ranks(2, steps, state).into_iter().flatten().collect();
    got.sort_unstable_by_key(|r| r.0);
    assert_eq!(got.len(), expected.len(), "every particle owned once");
    let differ = got.iter().zip(&expected).filter(|(a, b)| a != b).count();
    assert_eq!(differ, 0, "particles whose state or temperature differs from one process");
    // a checkpoint of the two ranks at step 300, resumed in one process
    let shares = on_ranks(2, 300, |sim| sim.checkpoint(0).unwrap());
    let merged = Checkpoint::merge(shares).unwrap();
    let mut resumed = build();
    resumed.restore(&merged).unwrap();
    one_thread(|| (300..steps).for_each(|_| resumed.step().unwrap()));
    assert!(state(&mut resumed) == expected, "resumed from the two ranks' shares");
    eprintln!(
        "{} particles ({between} between 293.15 and 353.15 K) after {steps} steps: bit-identical",
        expected.len()
    );
}
