//! The engine's integration tests, one binary (see the workspace's `tests/it/main.rs`).

mod layers;
mod outside_model;
