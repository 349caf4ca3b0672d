//! Validation case 11 (3D) coarse: the dam break against a box of Kleefsman et al. (2005) at
//! dx = 0.1 m to 0.5 s (the full case: `terrasph validate dam-break-obstacle`, dx = 2 cm, 2 s;
//! figures in validation/README.md). At 5 rows of water the surge is far slower than the
//! experiment's, so this run checks the case's pipeline, not its figures: the scenario with its
//! STL block builds and runs clean, the gauges see the water in the order the experiment does,
//! and the water reaches the block's face.

use terrasph_validation::dam_break_obstacle::{ARRIVAL_LEVEL, arrival, experiment, peak, simulate, spec};

#[test]
fn the_kleefsman_dam_break_reaches_the_gauges_in_order_and_hits_the_block() {
    // 1.3 m of water (13 whole columns at 0.1 m) instead of 1.228 m, so that the last column
    // stands dx/2 from the tank's end wall; 3.22 m is no whole number of dx (the box wall's
    // rows are spread over it)
    // and the `Top` gauges: at dx = 0.1 m the front is thinner than h = 0.13 m, which the
    // scene's kernel gauges read as no water (docs/scenario-reference.md)
    let mut sets = vec!["bodies.0.shape.min=(1.92, 0.0, 0.0)".to_string()];
    sets.extend((0..4).map(|k| format!("probes.{k}.method=Top")));
    let (model, info) = simulate(&spec(0.1, 0.5, &sets), &mut |_| {}).unwrap();
    eprintln!("{} particles, {} steps", info.particles, info.steps);
    let exp = experiment().unwrap();
    let at = |s: &[(f64, f64)]| arrival(s, ARRIVAL_LEVEL);
    let (h3, h2) = (at(&model.heights[2]).unwrap(), at(&model.heights[1]).unwrap());
    let (e3, e2) = (at(&exp.heights[2]).unwrap(), at(&exp.heights[1]).unwrap());
    eprintln!("arrivals: H3 {h3:.3} s (experiment {e3:.3}), H2 {h2:.3} s (experiment {e2:.3})");
    assert!(h3 < h2 && e3 < e2, "H3 (1.488 m) before H2 (0.992 m)");
    assert!(at(&model.heights[0]).is_none(), "nothing behind the block yet (H1, experiment: 0.9 s)");
    // the reservoir drains at H4 (2.638 m)
    let h4 = &model.heights[3];
    assert!(h4.last().unwrap().1 < h4[0].1 - 0.05, "{:?} -> {:?}", h4[0], h4.last());
    let (t, p) = peak(&model.p1, (0.0, 0.5)).unwrap();
    eprintln!("P1 reaches {p:.0} Pa at {t:.3} s");
    assert!(p > 1000.0 * 9.81 * 0.05, "the water loads the block's face: {p:.0} Pa");
}
