//! formica-headless: runs Formica scenarios without a screen — the metrics of a
//! run, its trajectory as CSV, and figures in the thesis' own style — for
//! tests, figures, batch runs and parameter sweeps. The `formica` binary is its command line.

pub mod arena;
pub mod bench;
pub mod class;
pub mod cli;
pub mod csv;
pub mod figure;
pub mod gif;
pub mod lesson;
pub mod offline;
pub mod output;
pub mod runner;
pub mod serve;
pub mod settings;
pub mod sweep;
pub mod terminal;

// The metrics live in the core, where the page checks a lesson's challenges
// live from the same numbers `formica run --json` writes.
pub use formica_core::{clearance, metrics};
