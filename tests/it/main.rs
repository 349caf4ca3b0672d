//! Integration tests of terrasph: physics, scenarios and embedding through the facade.
//!
//! One integration-test binary for the crate (one module per former test file): the
//! engine is compiled and optimised once for all of them, not once per file.

mod bevy_app;
mod build_props;
mod common;
mod dam_break;
mod decomposition;
mod embedding;
mod engine;
mod extremes;
mod hydrostatic;
mod inflow;
mod integrators;
mod interface;
mod jet;
mod list_rows;
mod moving_walls;
mod neighbour_skin;
mod obstacle_3d;
mod poiseuille;
mod presets;
mod probes_3d;
mod rotating_wall;
mod seepage;
mod soil;
mod soil_3d;
mod three_d;
mod wall_rows;
mod walls_3d;
mod watchdog;
