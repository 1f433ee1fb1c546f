//! The page's tools and overlays as typed enums at the wasm boundary: the
//! page passes `Tool.Obstacle`, never a string the module must parse.

use formica_core::render::layer;
use formica_core::session::Brush;
use wasm_bindgen::prelude::*;

/// What a pointer on the world does.
#[wasm_bindgen]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tool {
    /// Drags the leader.
    Drive = 0,
    /// Paints obstacles.
    Obstacle = 1,
    /// Erases obstacles.
    Erase = 2,
    /// Moves the leader.
    Leader = 3,
    /// Places a holonomic robot.
    Robot = 4,
    /// Places a differential-drive robot.
    Differential = 5,
    /// Removes robots.
    Remove = 6,
    /// Selects a robot for the inspector.
    Inspect = 7,
}

impl Tool {
    /// The core brush this tool paints with, if it paints.
    #[must_use]
    pub fn brush(self) -> Option<Brush> {
        match self {
            Self::Drive | Self::Inspect => None,
            Self::Obstacle => Some(Brush::Obstacle),
            Self::Erase => Some(Brush::Erase),
            Self::Leader => Some(Brush::Leader),
            Self::Robot => Some(Brush::Robot),
            Self::Differential => Some(Brush::Differential),
            Self::Remove => Some(Brush::Remove),
        }
    }
}

/// What the world view shows besides the bodies; [`crate::Formica::draw`]
/// takes a sum of these.
#[wasm_bindgen]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Overlay {
    /// Formation links.
    Links = 1,
    /// Sensor rays.
    Rays = 2,
    /// Repulsion vectors.
    Repulsion = 4,
    /// Robot trails.
    Trails = 8,
    /// The leader's track log.
    TrackLog = 16,
    /// The potential a robot would feel, coloured, with contours.
    Potential = 32,
    /// The force a robot would feel, as arrows.
    Forces = 64,
    /// A metre scale bar.
    ScaleBar = 128,
}

// The page's overlay bits are the core's layer bits.
const _: () = {
    assert!(Overlay::Links as u32 == layer::LINKS);
    assert!(Overlay::Rays as u32 == layer::RAYS);
    assert!(Overlay::Repulsion as u32 == layer::REPULSION);
    assert!(Overlay::Trails as u32 == layer::TRAILS);
    assert!(Overlay::TrackLog as u32 == layer::TRACK_LOG);
    assert!(Overlay::Potential as u32 == layer::POTENTIAL);
    assert!(Overlay::Forces as u32 == layer::FORCES);
    assert!(Overlay::ScaleBar as u32 == layer::SCALE_BAR);
};
