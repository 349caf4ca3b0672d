//! Each numerical preset (`fast`, `balanced`, `accurate`) runs the coarse dam break (L/dx = 14,
//! to T = 2.6) and the coarse column collapse (dx = 10 mm, H₀/dx = 10, to t = 0.4 s: the
//! collapse's flow, about 4 √(H₀/g), not the rest of the shipped 1 s, when it lies still)
//! to the end. The spacing is set after the preset, so only its knobs are exercised.

use crate::common;

use terrasph::scenario::Preset;

#[test]
fn each_preset_runs_the_coarse_dam_break_and_column_collapse_to_the_end() {
    let ts = (2.0 * 9.81 / 0.146_f64).sqrt();
    for p in Preset::ALL {
        let preset = format!("numerics.preset={p:?}");
        let t_end = format!("time.end={}", 2.6 / ts);
        let mut dam = common::build("dam_break.ron", &[&preset, "resolution.dx=0.0104", &t_end]);
        let end = dam.run(|_| true).unwrap_or_else(|e| panic!("{p}: dam break: {e}"));
        assert_eq!(end, terrasph::engine::EndReason::EndTime, "{p}");
        let mut column =
            common::build("column_collapse.ron", &[&preset, "resolution.dx=0.01", "time.end=0.4"]);
        let end = column.run(|_| true).unwrap_or_else(|e| panic!("{p}: column collapse: {e}"));
        assert_eq!(end, terrasph::engine::EndReason::EndTime, "{p}");
        assert!(
            (column.clock().time - 0.4).abs() < 1e-9,
            "{p}: column collapse ended at {}",
            column.clock().time
        );
        eprintln!("{p}: dam break {} steps, column collapse {} steps", dam.clock().step, column.clock().step);
    }
}
