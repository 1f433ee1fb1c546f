//! The world layer: the arena the robots move in — the bitmap convention and
//! its obstacle grid, the tiles that make sensing cheap, the grid grown by a
//! robot's radius, the neighbour cells over points and the navigation field.
//! It imports only `base`.

pub mod arena;
pub mod bitmap;
pub mod buckets;
pub mod cells;
#[cfg(test)]
pub(crate) mod fixtures;
pub mod grid;
pub mod inflate;
pub mod navigation;
pub mod swarm;
pub mod tiles;
