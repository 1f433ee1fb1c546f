//! formica-core: the whole formation model of the thesis "Non-Holonomic Robot
//! Formations with Obstacle Compliant Geometry" (IST, 2008) — interaction
//! potentials, range sensors and obstacle repulsion, the leader, non-holonomic
//! robots through their holonomic point, the track log, link breaking and
//! hierarchical groups — as `no_std` + `alloc` Rust with no platform code.
//!
//! ```
//! use formica_core::{bitmap, config::Config, sim::Simulation};
//! // A 40 × 40 px world, 0.5 m per pixel: a leader and two robots, no obstacles.
//! let mut rgba = vec![255u8; 40 * 40 * 4];
//! for (i, colour) in [(20 * 40 + 20, [255, 0, 0]), (10 * 40 + 10, [0, 255, 0]), (30 * 40 + 12, [0, 255, 0])] {
//!     rgba[i * 4..i * 4 + 3].copy_from_slice(&colour);
//! }
//! let mut config = Config::default();
//! config.meters_per_pixel = 0.5;
//! let world = bitmap::world_from_rgba(40, 40, &rgba, 0.5, &bitmap::Palette::new(vec![]), config.robot.kind, config.robot.radius)?;
//! let mut sim = Simulation::new(&config, world)?;
//! sim.run(100);
//! assert_eq!(sim.robots().len(), 2);
//! # Ok::<(), Box<dyn core::error::Error>>(())
//! ```

#![no_std]
#![cfg_attr(docsrs, feature(doc_cfg))]

extern crate alloc;
#[cfg(feature = "std")]
extern crate std;

// The layers, bottom to top: each imports only those before it in this list
// (checked by `tests/layers.rs`).
pub mod base;
pub mod exchange;
pub mod model;
pub mod observe;
pub mod step;
pub mod world;

// Every module at the root as well, for users: `formica_core::config::Config`
// reads better than its layer's path. The crate itself names the layer.
pub use base::{config, controls, error, hash, help, lang, limits, math, rng};
#[cfg(feature = "std")]
pub use exchange::{capped, lesson, scenario};
pub use exchange::{session, share, snapshot};
pub use model::{body, control, formation, leader, potential, safety, sensors, tracklog};
pub use observe::{clearance, field, history, inspect, measure, metrics, render, view};
pub use step::{comms, control as controller, pairs, params, readout, scratch, sim, state};
pub use world::{bitmap, cells, grid, inflate, navigation, swarm, tiles};

pub use glam::DVec2;

impl core::error::Error for bitmap::WorldError {}
impl core::error::Error for config::ConfigError {}
