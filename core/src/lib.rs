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

pub mod bitmap;
pub mod body;
pub mod cells;
pub mod config;
pub mod error;
pub mod field;
pub mod formation;
pub mod grid;
pub mod hash;
pub mod history;
pub mod inflate;
pub mod inspect;
pub mod leader;
pub mod limits;
pub mod math;
pub mod measure;
pub mod navigation;
pub mod pairs;
pub mod params;
pub mod potential;
pub mod render;
pub mod rng;
pub mod scratch;
pub mod sensors;
pub mod session;
pub mod share;
pub mod sim;
pub mod state;
pub mod step;
pub mod swarm;
pub mod tiles;
pub mod tracklog;
pub mod view;

#[cfg(feature = "std")]
pub mod capped;
#[cfg(feature = "std")]
pub mod scenario;

pub use glam::DVec2;

impl core::error::Error for bitmap::WorldError {}
impl core::error::Error for config::ConfigError {}
