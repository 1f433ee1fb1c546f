//! A display list for GPU backends: a [`Painter`] that turns the scene's
//! paths into shapes — discs, boxes, round-capped segments and
//! triangles, each with its own fill, outline and dash — so that a backend
//! draws every run of shapes between two images or labels with one
//! call (a swarm's bodies are one run, its links another).
//!
//! Where this differs from a 2D canvas, by design:
//! - an outline is folded into the disc or box it outlines, so a body's
//!   outline is drawn with its body and the next body may cover it, where
//!   the canvas strokes every outline after every fill;
//! - overlapping shapes of one path blend one over the other, where the
//!   canvas composites a path once;
//! - a filled polygon is a fan from its first point (every polygon the
//!   scene fills — the clearance cone — is star-shaped from it);
//! - a box's outline is never dashed.

use alloc::string::String;
use alloc::vec::Vec;
use core::ops::Range;

use super::{Align, Painter, PxRect, Rgba, Stroke};

/// What one [`Shape`] is; a shader branches on it.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeKind {
    /// A disc of [`Shape::radius`] about [`Shape::a`].
    Disc = 0,
    /// An axis-aligned box from [`Shape::a`] (top left) to [`Shape::b`].
    Box = 1,
    /// A segment from [`Shape::a`] to [`Shape::b`], round-capped.
    Segment = 2,
    /// The triangle [`Shape::a`], [`Shape::b`], [`Shape::c`].
    Triangle = 3,
}

/// One shape in pixels (y down): 14 four-byte words without
/// padding, so a backend hands a slice of them to the GPU as they are.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Shape {
    /// A [`ShapeKind`] as its number.
    pub kind: u32,
    /// The first point: a disc's centre, a box's top-left corner, a segment's start.
    pub a: [f32; 2],
    /// The second point: a box's bottom-right corner, a segment's end.
    pub b: [f32; 2],
    /// A triangle's third point.
    pub c: [f32; 2],
    /// A disc's radius.
    pub radius: f32,
    /// The outline's (or a segment's) width; 0 for none.
    pub line: f32,
    /// Dash and gap lengths along the outline, or zeros for a solid one.
    pub dash: [f32; 2],
    /// How far along its path the outline starts, so a dashed polyline's
    /// dashes run on across its segments.
    pub dash_offset: f32,
    /// Fill colour, straight RGBA; transparent for none.
    pub fill: [u8; 4],
    /// Outline colour, straight RGBA.
    pub stroke: [u8; 4],
}

/// Four-byte words per [`Shape`].
pub const SHAPE_WORDS: usize = core::mem::size_of::<Shape>() / 4;

/// Pixels drawn beyond a shape's edge (its outline's half width added), for
/// the edge's smoothing over a pixel.
pub const EDGE_PX: f32 = 1.0;

impl Shape {
    /// The square on screen that holds the shape and its smoothed edge:
    /// its top-left corner and its side, pixels. A backend that draws shapes
    /// as point sprites draws this square.
    #[must_use]
    pub fn bounds(&self) -> ([f32; 2], f32) {
        let pad = 0.5 * self.line + EDGE_PX;
        let (lo, hi) = match self.kind {
            k if k == ShapeKind::Disc as u32 => {
                let e = self.radius + pad;
                (
                    [self.a[0] - e, self.a[1] - e],
                    [self.a[0] + e, self.a[1] + e],
                )
            }
            k if k == ShapeKind::Triangle as u32 => (
                [
                    self.a[0].min(self.b[0]).min(self.c[0]) - pad,
                    self.a[1].min(self.b[1]).min(self.c[1]) - pad,
                ],
                [
                    self.a[0].max(self.b[0]).max(self.c[0]) + pad,
                    self.a[1].max(self.b[1]).max(self.c[1]) + pad,
                ],
            ),
            _ => (
                [
                    self.a[0].min(self.b[0]) - pad,
                    self.a[1].min(self.b[1]) - pad,
                ],
                [
                    self.a[0].max(self.b[0]) + pad,
                    self.a[1].max(self.b[1]) + pad,
                ],
            ),
        };
        let side = (hi[0] - lo[0]).max(hi[1] - lo[1]);
        (lo, side)
    }
}

/// One step of a frame, in drawing order.
#[derive(Clone, Debug, PartialEq)]
pub enum Op {
    /// Fill the surface.
    Clear(Rgba),
    /// The world's obstacle pixels over `dest`, unsmoothed.
    Obstacles(PxRect),
    /// The last image handed to the list ([`DisplayList::image_pixels`]) over `dest`, smoothed.
    Image {
        /// Where.
        dest: PxRect,
        /// Its pixels across.
        width: usize,
        /// Its pixels down.
        height: usize,
        /// Changes whenever its pixels do.
        generation: u64,
    },
    /// These shapes of [`DisplayList::shapes`], in order.
    Shapes(Range<usize>),
    /// A label (its baseline at `y`).
    Text {
        /// Where.
        x: f64,
        /// Its baseline.
        y: f64,
        /// What it says.
        text: String,
        /// Its size, pixels.
        size: f64,
        /// Its colour.
        colour: Rgba,
        /// How it sits on (`x`, `y`).
        align: Align,
    },
}

/// One sub-path of the open path.
#[derive(Clone, Debug)]
enum Sub {
    /// A circle, and the disc its fill made, if it was filled.
    Circle {
        c: [f32; 2],
        r: f32,
        filled: Option<usize>,
    },
    /// A rectangle by its corners, and the box its fill made.
    Rect {
        lo: [f32; 2],
        hi: [f32; 2],
        filled: Option<usize>,
    },
    /// Points of [`DisplayList::points`] joined by segments.
    Poly { points: Range<usize>, closed: bool },
}

/// A frame as shapes and steps, rebuilt by each [`super::scene::draw`]
/// over it; its buffers are kept from frame to frame.
#[derive(Clone, Debug, Default)]
pub struct DisplayList {
    ops: Vec<Op>,
    shapes: Vec<Shape>,
    image: Vec<u8>,
    image_generation: Option<u64>,
    path: Vec<Sub>,
    points: Vec<[f32; 2]>,
    /// The sub-path a `line_to` extends.
    open: Option<usize>,
}

/// `v` as an `f32`, for pixel coordinates.
#[expect(
    clippy::cast_possible_truncation,
    reason = "pixel coordinates, drawn in f32"
)]
fn px(v: f64) -> f32 {
    v as f32
}

fn finite(p: [f32; 2]) -> bool {
    p[0].is_finite() && p[1].is_finite()
}

impl DisplayList {
    /// An empty list.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Forgets the last frame (keeping its memory and the last image).
    pub fn begin(&mut self) {
        self.ops.clear();
        self.shapes.clear();
        self.clear_path();
    }

    /// The frame's steps, in order.
    #[must_use]
    pub fn ops(&self) -> &[Op] {
        &self.ops
    }

    /// Every shape of the frame; [`Op::Shapes`] says which to draw when.
    #[must_use]
    pub fn shapes(&self) -> &[Shape] {
        &self.shapes
    }

    /// The pixels of the image of `generation`, if it is the last one drawn.
    #[must_use]
    pub fn image_pixels(&self, generation: u64) -> Option<&[u8]> {
        (self.image_generation == Some(generation)).then_some(self.image.as_slice())
    }

    fn clear_path(&mut self) {
        self.path.clear();
        self.points.clear();
        self.open = None;
    }

    /// Adds `shape`, extending the last run of shapes when it is the last step.
    fn push(&mut self, shape: Shape) -> usize {
        let k = self.shapes.len();
        self.shapes.push(shape);
        match self.ops.last_mut() {
            Some(Op::Shapes(run)) if run.end == k => run.end = k + 1,
            _ => self.ops.push(Op::Shapes(k..k + 1)),
        }
        k
    }

    /// The polygon's points, ready to fill or stroke.
    fn poly(&self, points: &Range<usize>) -> &[[f32; 2]] {
        &self.points[points.clone()]
    }
}

/// The outline fields of a shape stroked with `s`.
fn outline(shape: &mut Shape, s: &Stroke) {
    shape.line = px(s.width);
    shape.stroke = s.colour.0;
    shape.dash = s.dash.map_or([0.0, 0.0], |[on, off]| [px(on), px(off)]);
}

impl Painter for DisplayList {
    fn clear(&mut self, colour: Rgba) {
        self.clear_path();
        self.ops.push(Op::Clear(colour));
    }

    fn obstacles(&mut self, dest: PxRect) {
        self.ops.push(Op::Obstacles(dest));
    }

    fn image(&mut self, rgba: &[u8], width: usize, height: usize, dest: PxRect, generation: u64) {
        if self.image_generation != Some(generation) {
            self.image.clear();
            self.image.extend_from_slice(rgba);
            self.image_generation = Some(generation);
        }
        self.ops.push(Op::Image {
            dest,
            width,
            height,
            generation,
        });
    }

    fn begin_path(&mut self) {
        self.clear_path();
    }

    fn move_to(&mut self, x: f64, y: f64) {
        let k = self.points.len();
        self.points.push([px(x), px(y)]);
        self.open = Some(self.path.len());
        self.path.push(Sub::Poly {
            points: k..k + 1,
            closed: false,
        });
    }

    fn line_to(&mut self, x: f64, y: f64) {
        // As on a canvas, a line with nowhere to start from starts there.
        let Some(Sub::Poly { points, .. }) = self.open.and_then(|k| self.path.get_mut(k)) else {
            self.move_to(x, y);
            return;
        };
        points.end += 1;
        self.points.push([px(x), px(y)]);
    }

    fn close(&mut self) {
        if let Some(Sub::Poly { closed, .. }) = self.open.and_then(|k| self.path.get_mut(k)) {
            *closed = true;
        }
        self.open = None;
    }

    fn circle(&mut self, x: f64, y: f64, r: f64) {
        self.open = None;
        self.path.push(Sub::Circle {
            c: [px(x), px(y)],
            r: px(r.max(0.0)),
            filled: None,
        });
    }

    fn rect(&mut self, x: f64, y: f64, w: f64, h: f64) {
        self.open = None;
        let (x0, x1) = (x.min(x + w), x.max(x + w));
        let (y0, y1) = (y.min(y + h), y.max(y + h));
        self.path.push(Sub::Rect {
            lo: [px(x0), px(y0)],
            hi: [px(x1), px(y1)],
            filled: None,
        });
    }

    fn stroke(&mut self, s: &Stroke) {
        if !(s.width > 0.0 && s.width.is_finite()) || s.colour.0[3] == 0 {
            return;
        }
        let mut path = core::mem::take(&mut self.path);
        for sub in &mut path {
            match sub {
                Sub::Circle { c, r, filled } => {
                    // The outline of a disc just filled goes on that disc.
                    if let Some(k) = filled.filter(|&k| self.shapes[k].line == 0.0) {
                        outline(&mut self.shapes[k], s);
                    } else if finite(*c) && r.is_finite() {
                        let mut d = Shape {
                            kind: ShapeKind::Disc as u32,
                            a: *c,
                            radius: *r,
                            ..Shape::default()
                        };
                        outline(&mut d, s);
                        self.push(d);
                    }
                }
                Sub::Rect { lo, hi, filled } => {
                    if let Some(k) = filled.filter(|&k| self.shapes[k].line == 0.0) {
                        outline(&mut self.shapes[k], s);
                    } else if finite(*lo) && finite(*hi) {
                        let mut b = Shape {
                            kind: ShapeKind::Box as u32,
                            a: *lo,
                            b: *hi,
                            ..Shape::default()
                        };
                        outline(&mut b, s);
                        self.push(b);
                    }
                }
                Sub::Poly { points, closed } => {
                    let pts = self.poly(points).to_vec();
                    let closing = (*closed && pts.len() > 2).then(|| [pts[pts.len() - 1], pts[0]]);
                    let mut along = 0.0f32;
                    for [a, b] in pts.windows(2).map(|w| [w[0], w[1]]).chain(closing) {
                        if !(finite(a) && finite(b)) {
                            continue;
                        }
                        let mut seg = Shape {
                            kind: ShapeKind::Segment as u32,
                            a,
                            b,
                            dash_offset: along,
                            ..Shape::default()
                        };
                        outline(&mut seg, s);
                        self.push(seg);
                        along += libm::hypotf(b[0] - a[0], b[1] - a[1]);
                    }
                }
            }
        }
        self.path = path;
    }

    fn fill(&mut self, colour: Rgba) {
        if colour.0[3] == 0 {
            return;
        }
        let mut path = core::mem::take(&mut self.path);
        for sub in &mut path {
            match sub {
                Sub::Circle { c, r, filled } => {
                    if finite(*c) && r.is_finite() {
                        *filled = Some(self.push(Shape {
                            kind: ShapeKind::Disc as u32,
                            a: *c,
                            radius: *r,
                            fill: colour.0,
                            ..Shape::default()
                        }));
                    }
                }
                Sub::Rect { lo, hi, filled } => {
                    if finite(*lo) && finite(*hi) {
                        *filled = Some(self.push(Shape {
                            kind: ShapeKind::Box as u32,
                            a: *lo,
                            b: *hi,
                            fill: colour.0,
                            ..Shape::default()
                        }));
                    }
                }
                Sub::Poly { points, .. } => {
                    let pts = self.poly(points).to_vec();
                    let Some((&first, rest)) = pts.split_first() else {
                        continue;
                    };
                    for w in rest.windows(2) {
                        if finite(first) && finite(w[0]) && finite(w[1]) {
                            self.push(Shape {
                                kind: ShapeKind::Triangle as u32,
                                a: first,
                                b: w[0],
                                c: w[1],
                                fill: colour.0,
                                ..Shape::default()
                            });
                        }
                    }
                }
            }
        }
        self.path = path;
    }

    fn text(&mut self, x: f64, y: f64, text: &str, size: f64, colour: Rgba, align: Align) {
        self.ops.push(Op::Text {
            x,
            y,
            text: text.into(),
            size,
            colour,
            align,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observe::render::scene::{self, Scene};
    use crate::observe::render::{layer, style, Camera};
    use crate::observe::view::BodyKind;
    use crate::observe::view::View;
    use glam::DVec2;

    /// The runs of shapes in `list`, as (first, count).
    fn runs(list: &DisplayList) -> Vec<(usize, usize)> {
        list.ops()
            .iter()
            .filter_map(|op| match op {
                Op::Shapes(r) => Some((r.start, r.len())),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn a_shape_s_square_holds_it_and_its_smoothed_edge() {
        let disc = Shape {
            kind: ShapeKind::Disc as u32,
            a: [10.0, 20.0],
            radius: 3.0,
            line: 2.0,
            ..Shape::default()
        };
        assert_eq!(
            disc.bounds(),
            ([5.0, 15.0], 10.0),
            "3 + 1 (half the outline) + 1"
        );
        let seg = Shape {
            kind: ShapeKind::Segment as u32,
            a: [10.0, 0.0],
            b: [0.0, 4.0],
            line: 2.0,
            ..Shape::default()
        };
        assert_eq!(seg.bounds(), ([-2.0, -2.0], 14.0), "the longer side");
        let tri = Shape {
            kind: ShapeKind::Triangle as u32,
            a: [0.0, 0.0],
            b: [4.0, 0.0],
            c: [2.0, -6.0],
            ..Shape::default()
        };
        assert_eq!(tri.bounds(), ([-1.0, -7.0], 8.0));
    }

    #[test]
    fn a_shape_is_fourteen_words_without_padding() {
        assert_eq!(SHAPE_WORDS, 14);
        assert_eq!(core::mem::size_of::<Shape>(), 56);
    }

    #[test]
    fn a_filled_and_outlined_path_of_circles_is_one_run_of_outlined_discs() {
        let mut l = DisplayList::new();
        l.begin();
        l.begin_path();
        l.circle(10.0, 20.0, 3.0);
        l.circle(30.0, 40.0, 3.0);
        l.fill(style::ROBOT);
        l.stroke(&Stroke::solid(style::INK, 1.0));
        assert_eq!(runs(&l), [(0, 2)]);
        let d = l.shapes()[1];
        assert_eq!(d.kind, ShapeKind::Disc as u32);
        assert_eq!((d.a, d.radius, d.line), ([30.0, 40.0], 3.0, 1.0));
        assert_eq!((d.fill, d.stroke), (style::ROBOT.0, style::INK.0));
        // A second stroke of the same path is drawn over, not folded in.
        l.stroke(&Stroke::solid(style::SELECTION, 2.0));
        assert_eq!(runs(&l), [(0, 4)]);
        assert_eq!(l.shapes()[3].fill, [0; 4], "an outline alone has no fill");
    }

    #[test]
    fn a_polyline_is_segments_whose_dashes_run_on() {
        let mut l = DisplayList::new();
        l.begin_path();
        l.move_to(0.0, 0.0);
        l.line_to(3.0, 4.0);
        l.line_to(3.0, 10.0);
        l.stroke(&Stroke::dashed(style::TRACK_LOG, 1.5));
        let s = l.shapes();
        assert_eq!(s.len(), 2);
        assert_eq!(
            (s[0].a, s[0].b, s[0].dash_offset),
            ([0.0, 0.0], [3.0, 4.0], 0.0)
        );
        assert_eq!(
            (s[1].a, s[1].b, s[1].dash_offset),
            ([3.0, 4.0], [3.0, 10.0], 5.0)
        );
        assert_eq!(s[1].dash, [6.0, 4.5], "four widths on, three off");
        // A closed triangle strokes its closing side; filled, it is one triangle.
        l.begin();
        l.begin_path();
        l.move_to(0.0, 0.0);
        l.line_to(4.0, 0.0);
        l.line_to(0.0, 3.0);
        l.close();
        l.fill(style::CONE);
        l.stroke(&Stroke::solid(style::CONE_EDGE, 1.0));
        let kinds: Vec<u32> = l.shapes().iter().map(|s| s.kind).collect();
        assert_eq!(kinds, [3, 2, 2, 2]);
        assert_eq!(l.shapes()[3].b, [0.0, 0.0], "back to the start");
    }

    #[test]
    fn images_and_labels_split_the_runs_and_an_image_is_copied_once() {
        let mut l = DisplayList::new();
        let r = PxRect {
            x: 0.0,
            y: 0.0,
            w: 4.0,
            h: 2.0,
        };
        l.begin_path();
        l.rect(1.0, 1.0, 2.0, -1.0);
        l.fill(style::ROBOT);
        l.image(&[9; 8], 2, 1, r, 7);
        l.text(1.0, 2.0, "5 m", 12.0, style::INK, Align::Left);
        l.begin_path();
        l.rect(0.0, 0.0, 1.0, 1.0);
        l.fill(style::ROBOT);
        assert_eq!(runs(&l), [(0, 1), (1, 1)]);
        assert_eq!(
            l.shapes()[0].a,
            [1.0, 0.0],
            "a negative height is turned round"
        );
        assert_eq!(l.image_pixels(7), Some(&[9u8; 8][..]));
        assert_eq!(l.image_pixels(6), None);
        // The same generation again is not copied again (its pixels are the same).
        l.image(&[1; 8], 2, 1, r, 7);
        assert_eq!(l.image_pixels(7), Some(&[9u8; 8][..]));
    }

    #[test]
    fn nothing_unseeable_or_unplaceable_is_listed() {
        let mut l = DisplayList::new();
        l.begin_path();
        l.circle(f64::NAN, 0.0, 2.0);
        l.circle(1.0, 1.0, 2.0);
        l.fill(style::ROBOT.with_alpha(0.0));
        l.fill(style::ROBOT);
        l.stroke(&Stroke::solid(style::INK, 0.0));
        l.stroke(&Stroke::solid(style::INK, f64::INFINITY));
        assert_eq!(l.shapes().len(), 1);
        assert_eq!(l.shapes()[0].line, 0.0);
        // A line with no start starts where it is.
        l.begin_path();
        l.line_to(2.0, 2.0);
        l.line_to(3.0, 2.0);
        l.stroke(&Stroke::solid(style::INK, 1.0));
        assert_eq!(l.shapes()[1].a, [2.0, 2.0]);
    }

    /// A swarm of `n` robots on a line, one view.
    fn swarm(n: usize) -> View {
        let mut v = View {
            radius: 0.25,
            ..View::default()
        };
        for b in 0..=n {
            #[expect(clippy::cast_precision_loss, reason = "small test counts")]
            let c = [0.5 + (b % 100) as f32 * 0.5, 0.5 + (b / 100) as f32 * 0.5];
            v.center.extend(c);
            v.control.extend(c);
            v.cap.extend(c);
            v.heading.push(0.0);
            v.body_kind.push(if b == 0 {
                BodyKind::Leader
            } else {
                BodyKind::Holonomic
            } as u32);
            v.group.push(0);
            v.repulsion.extend([0.0, 0.0]);
            v.tracking.push(0);
        }
        v
    }

    #[test]
    fn a_swarm_s_bodies_and_its_leader_are_one_run() {
        let v = swarm(1000);
        for scale in [40.0, 4.0] {
            let scene = Scene {
                view: &v,
                camera: Camera::fit(DVec2::new(60.0, 40.0), 60.0 * scale, 40.0 * scale),
                layers: layer::LINKS | layer::TRAILS,
                trails: None,
                goal: None,
                groups: &[],
                inspection: None,
                field: None,
                drag_target: None,
                ui_scale: 1.0,
            };
            let mut l = DisplayList::new();
            l.begin();
            scene::draw(&mut l, &scene);
            assert!(matches!(l.ops()[..2], [Op::Clear(_), Op::Obstacles(_)]));
            assert_eq!(runs(&l), [(0, 1001)], "at {scale} px/m");
            let kind = l.shapes()[0].kind;
            let want = if scale > 10.0 {
                ShapeKind::Disc
            } else {
                ShapeKind::Box
            };
            assert_eq!(kind, want as u32, "small bodies are boxes");
            assert!(l.shapes()[..1000].iter().all(|s| s.fill == style::ROBOT.0));
            assert_eq!(l.shapes()[1000].fill, style::LEADER.0, "the leader last");
        }
    }
}
