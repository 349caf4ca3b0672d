//! Fuzz target: scenario text with `//set` override lines through `load_str`, `--set` and
//! validation (the case is `crates/terrasph-scenario/tests/it/fuzz_case/mod.rs`, also run on
//! the regression corpus by `cargo test -p terrasph-scenario --test corpus`).
//!
//! Build and run (fuzz/README.md): `cargo afl build --release`, then
//! `cargo afl fuzz -i seeds -o out -x ron.dict target/release/scenario`.

#[path = "../../crates/terrasph-scenario/tests/it/fuzz_case/mod.rs"]
mod fuzz_case;

fn main() {
    afl::fuzz!(|data: &[u8]| {
        fuzz_case::run(data);
    });
}
