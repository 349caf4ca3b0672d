//! Integration tests of the terrasph binary (run, check, resume, render, study).
//!
//! One integration-test binary for the crate (one module per former test file): the
//! engine is compiled and optimised once for all of them, not once per file.

mod checkpoint;
mod cli;
mod mpi;
mod pictures;
