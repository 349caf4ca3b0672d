//! `terrasph study`: a case run over a grid of numerical knobs, each setting's error against
//! the converged solution set beside its cost.
//!
//! A [`Grid`] lists values per knob (resolution, kernel, integrator, density diffusion δ,
//! CFL); every combination is one [`Point`]. The case's observable (a short vector: the
//! dam-break front at T = 1, 1.5, 2, 2.5; the still-water pressure at two probes; the
//! Poiseuille speed at y = L/4, L/2, 3L/4; the column-collapse run-out and height at the wall)
//! is measured at the end of each run. The **converged solution** is the mean of the
//! observable over the runs at the finest resolution of the grid (all other knobs averaged, so
//! that no setting is favoured); a point's **error** is the mean relative distance of its
//! observable to it. SPH runs ahead of the dam-break experiments, so cruder, more dissipative
//! settings could look better against them: the distance to the experiment (or the analytic
//! solution) is reported beside the error, never instead of it. The **convergence order** of
//! each knob setting is the self-convergence order from three successive resolutions in a
//! constant ratio r, p = ln(|o₁ − o₂| / |o₂ − o₃|) / ln r, which needs no reference.
//!
//! [`run`] writes `study.md`, `study.json`, `study.png` (drawn by `terrasph-render`: error
//! against wall time on log₁₀ axes, one marker per setting, the Pareto front dashed and its
//! points ringed) and the same plot as `study.svg`.
//!
//! The module is split as the study runs: [`StudyCase`] (the cases and what they measure),
//! [`Grid`] (the knob values and their combinations), [`run`] (one simulation per setting),
//! the analysis of the runs ([`rel_distance`], [`pareto_front`],
//! [`self_convergence_order`]) and the report ([`Study::to_markdown`], [`Study::plot`]).

mod analysis;
mod case;
mod grid;
mod report;
mod runs;

pub use analysis::{Order, pareto_front, rel_distance, self_convergence_order};
pub use case::{COLUMN_H0, COLUMN_L0, STUDY_T_END, StudyCase, UnknownStudyCase};
pub use grid::{Grid, GridError, INTEGRATORS, KERNELS, Setting};
pub use runs::{Point, Study, run};
