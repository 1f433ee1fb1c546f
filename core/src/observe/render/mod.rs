//! Drawing a frame, in the core and behind a backend trait (as rapier keeps
//! its debug renderer): [`scene::draw`] decides what is drawn, in which
//! colour and order, from a [`crate::observe::view::View`] and a [`camera::Camera`];
//! a [`Painter`] — the page's canvas, the harness's PNG rasteriser — only
//! fills and strokes paths in pixels. So every drawing of Formica shares one
//! palette ([`style`]) and one set of rules.

pub mod camera;
pub mod scene;
pub mod shapes;
pub mod style;
pub mod trails;

pub use camera::Camera;
pub use style::{Rgba, Stroke};

/// A rectangle in pixels: left, top, width, height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PxRect {
    /// Left edge.
    pub x: f64,
    /// Top edge.
    pub y: f64,
    /// Width.
    pub w: f64,
    /// Height.
    pub h: f64,
}

/// Where a label sits relative to its point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    /// The point is the label's left end.
    Left,
    /// The point is the label's middle.
    Centre,
}

/// A drawing surface that fills and strokes paths in pixel coordinates
/// (y down). One path is open at a time: [`Painter::begin_path`], then
/// segments and shapes, then [`Painter::stroke`] and/or [`Painter::fill`].
/// A backend may batch as it likes; the scene already groups its shapes by
/// style, so one path holds every shape of one style.
pub trait Painter {
    /// Fills the whole surface.
    fn clear(&mut self, colour: Rgba);
    /// Draws the world's obstacle pixels (one per bitmap pixel, black,
    /// transparent elsewhere), scaled to `dest` without smoothing.
    fn obstacles(&mut self, dest: PxRect);
    /// Draws an RGBA image of `width` × `height` (top row first) scaled to
    /// `dest`, smoothed. `generation` changes whenever the pixels do, so a
    /// backend may keep an uploaded copy.
    fn image(&mut self, rgba: &[u8], width: usize, height: usize, dest: PxRect, generation: u64);
    /// Starts a new, empty path.
    fn begin_path(&mut self);
    /// Starts a sub-path at (`x`, `y`).
    fn move_to(&mut self, x: f64, y: f64);
    /// Extends the sub-path with a segment to (`x`, `y`).
    fn line_to(&mut self, x: f64, y: f64);
    /// Closes the sub-path.
    fn close(&mut self);
    /// Adds a circle as its own sub-path.
    fn circle(&mut self, x: f64, y: f64, r: f64);
    /// Adds a rectangle as its own sub-path.
    fn rect(&mut self, x: f64, y: f64, w: f64, h: f64);
    /// Strokes the path.
    fn stroke(&mut self, stroke: &Stroke);
    /// Fills the path (non-zero winding).
    fn fill(&mut self, colour: Rgba);
    /// Writes a short label of `size` pixels at (`x`, `y`) (its baseline).
    /// A backend without text may draw nothing.
    fn text(&mut self, x: f64, y: f64, text: &str, size: f64, colour: Rgba, align: Align);
}

/// What a scene draws besides the world and the bodies: a sum of these bits.
pub mod layer {
    /// Formation links.
    pub const LINKS: u32 = 1;
    /// Sensor rays.
    pub const RAYS: u32 = 2;
    /// Repulsion vectors.
    pub const REPULSION: u32 = 4;
    /// Robot trails.
    pub const TRAILS: u32 = 8;
    /// The leader's track log.
    pub const TRACK_LOG: u32 = 16;
    /// The potential field as a colour map with contour lines.
    pub const POTENTIAL: u32 = 32;
    /// The force field as arrows.
    pub const FORCES: u32 = 64;
    /// A metre scale bar.
    pub const SCALE_BAR: u32 = 128;
    /// Every bit above.
    pub const ALL: u32 = 255;
}
