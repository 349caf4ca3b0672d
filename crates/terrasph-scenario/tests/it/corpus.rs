//! The fuzzing regression corpus: every file in `tests/it/corpus/` (inputs the fuzzer found
//! crashing, once fixed, and the seeds of the campaign) goes through the fuzz case
//! (`tests/it/fuzz_case/mod.rs`, the code `fuzz/` runs) without a panic.

use crate::fuzz_case;

#[test]
fn every_corpus_input_loads_without_a_panic() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus");
    let mut names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    names.sort();
    assert!(!names.is_empty(), "no corpus in {}", dir.display());
    for path in &names {
        let bytes = std::fs::read(path).unwrap();
        let outcome = std::panic::catch_unwind(|| fuzz_case::run(&bytes));
        assert!(outcome.is_ok(), "{} panicked", path.display());
    }
}

#[test]
fn overrides_ride_in_set_comment_lines() {
    let text = "(\n//set time.end=0.5\n  // not one\n//set resolution.dx=0.1\n)";
    assert_eq!(fuzz_case::overrides_of(text), vec!["time.end=0.5", "resolution.dx=0.1"]);
}
