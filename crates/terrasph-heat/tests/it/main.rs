//! Integration tests of the heat plugin.
//!
//! One integration-test binary for the crate (one module per former test file): the
//! engine is compiled and optimised once for all of them, not once per file.

mod conduction;
mod ranks;
mod scenario;
