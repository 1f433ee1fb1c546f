//! The base layer: what every other layer speaks — deterministic numbers
//! (`math`, `rng`, `hash`), the scenario's schema (`config`, with its
//! control tables in `controls`, and a unit and a sentence for each key in
//! `help`), the languages messages are written in (`lang`), the bounds on
//! every input (`limits`), the typed build errors (`error`) and per-robot
//! loops split over every core with the bits of one (`blocks`). It imports
//! nothing of the crate's.

pub(crate) mod blocks;
pub mod config;
pub mod controls;
pub mod error;
pub mod hash;
pub mod help;
pub mod lang;
pub mod limits;
pub mod math;
pub mod rng;
