//! One fuzz case: the code the coverage-guided fuzzer (`fuzz/`, cargo-afl) runs on every
//! input, shared with the regression corpus test (`tests/it/corpus.rs`) so a kept crasher
//! replays exactly what crashed.
//!
//! An input is scenario text; each line that starts with `//set ` (a RON comment, so the
//! text still parses) also gives a `--set` override, applied in order. The case checks
//! that loading never panics and that what it returns keeps its promises:
//! - a parse error names the source and a line:column;
//! - an override error names the override;
//! - a validation error lists at least one problem, each with a dotted path and a rule;
//! - a scenario that loads validates again, serialises to RON that parses back, and, when
//!   it is small (estimated at most [`FILL_LIMIT`] particles), fills its bodies with at most
//!   the validator's particle limit.
#![allow(dead_code)]

use terrasph_scenario::{
    MAX_PARTICLES, ScenarioError, apply_override, fill_shape, load_str, parse_str, polyline_length,
    shape_area, to_ron_string, validate,
};

/// Bodies are filled only when the scenario's estimate is at most this many particles
/// (keeps one case below a few milliseconds).
pub const FILL_LIMIT: f64 = 20_000.0;

/// The label inputs are loaded under.
const SOURCE: &str = "fuzz.ron";

/// The `--set` overrides an input carries: every line starting with `//set `.
pub fn overrides_of(text: &str) -> Vec<String> {
    text.lines().filter_map(|l| l.strip_prefix("//set ")).map(|s| s.trim_end().to_string()).collect()
}

/// Runs one input; panics (with the reason) where a promise is broken.
pub fn run(bytes: &[u8]) {
    let text = String::from_utf8_lossy(bytes);
    let sets = overrides_of(&text);
    if let Err(e) = parse_str(&text, SOURCE) {
        let msg = e.to_string();
        assert!(msg.starts_with("fuzz.ron:"), "a parse error without its position: {msg}");
    }
    // Each override alone on the parsed text: an error leaves the scenario as it was.
    if let Ok(parsed) = parse_str(&text, SOURCE) {
        for set in &sets {
            let mut s = parsed.clone();
            if let Err(e) = apply_override(&mut s, set) {
                assert!(e.to_string().starts_with("--set "), "an override error without its name: {e}");
                assert_eq!(
                    to_ron_string(&s),
                    to_ron_string(&parsed),
                    "a failed --set {set} changed the scenario"
                );
            }
        }
    }
    match load_str(&text, SOURCE, &sets) {
        Ok(s) => {
            assert!(validate(&s).is_ok(), "a loaded scenario does not validate again");
            let back = to_ron_string(&s);
            if let Err(e) = parse_str(&back, "copy.ron") {
                panic!("a loaded scenario does not read back: {e}\n{back}");
            }
            let dx = s.resolution.dx;
            let mut estimate = 0.0;
            for b in &s.bodies {
                estimate += shape_area(&b.shape) / (dx * dx);
            }
            for w in &s.walls {
                estimate += polyline_length(&w.points) / dx;
            }
            if estimate <= FILL_LIMIT {
                let filled: usize = s.bodies.iter().map(|b| fill_shape(&b.shape, dx).len()).sum();
                assert!((filled as f64) <= MAX_PARTICLES, "{filled} particles filled");
            }
        }
        Err(ScenarioError::Invalid { problems, .. }) => {
            assert!(!problems.is_empty(), "invalid without a problem");
            for p in &problems {
                assert!(!p.path.is_empty() && !p.rule.is_empty(), "a problem without a path or rule: {p:?}");
            }
        }
        Err(_) => {}
    }
}
