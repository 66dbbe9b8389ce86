//! The `savgs` orchestrator as a library: the command line's building
//! blocks, so that the integration tests drive exactly what a user runs.
//!
//! - [`paths`]: the shipped config, run directories, run ids.
//! - [`analysis`]: summary.json from a run's time series.
//! - [`plot`]: PNG + SVG figures; [`figures`]: the paper's figures.

pub mod analysis;
pub mod figures;
pub mod paths;
pub mod plot;
pub mod report;
