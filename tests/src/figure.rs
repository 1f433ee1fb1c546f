//! Figures in the thesis' own style: obstacles black, robots and their tracks,
//! vehicle–vehicle links blue, vehicle–leader links red, broken links dashed,
//! the link to the current attraction point (CAP) yellow, sensor rays optional.

use formica_core::config::parse_hex_color;
use formica_core::formation::LinkClass;
use formica_core::sim::Simulation;
use formica_core::view::{BodyKind, LinkState, View};
use formica_core::DVec2;

use crate::raster::{Canvas, Colour};
use crate::runner::Trajectory;

const WHITE: Colour = [255, 255, 255, 255];
const BLACK: Colour = [0, 0, 0, 255];
const RED: Colour = [220, 20, 20, 255];
const GREEN: Colour = [20, 170, 40, 255];
const BLUE: Colour = [30, 60, 220, 255];
const YELLOW: Colour = [235, 190, 0, 255];
const TRACK: Colour = [60, 60, 60, 150];
const LEADER_TRACK: Colour = [220, 20, 20, 170];
const RAY: Colour = [150, 150, 150, 160];
const RAY_HIT: Colour = [255, 120, 0, 220];
const GOAL: Colour = [20, 170, 40, 200];
const LEVEL2: Colour = [160, 0, 120, 255];

/// What to draw besides the world and the robots.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FigureOptions {
    /// Sensor rays of every body.
    pub rays: bool,
}

/// Maps world metres to figure pixels.
struct Frame {
    scale: f64,
    height: f64,
}

impl Frame {
    fn px(&self, p: DVec2) -> (f64, f64) {
        (p.x * self.scale, self.height - p.y * self.scale)
    }

    fn pxf(&self, x: f32, y: f32) -> (f64, f64) {
        self.px(DVec2::new(f64::from(x), f64::from(y)))
    }
}

/// Figure pixels per bitmap pixel: the long side near 1200 pixels.
fn zoom(width: u32, height: u32) -> f64 {
    (1200.0 / f64::from(width.max(height).max(1))).clamp(1.0, 16.0)
}

/// Draws `sim`'s current state over the tracks of `trajectory`.
#[must_use]
pub fn render(
    sim: &Simulation,
    trajectory: &Trajectory,
    options: FigureOptions,
) -> image::RgbaImage {
    let grid = sim.grid();
    let z = zoom(grid.width(), grid.height());
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "the value fits the narrower type here; the value is not negative here"
    )]
    let (w, h) = (
        (f64::from(grid.width()) * z).round() as u32,
        (f64::from(grid.height()) * z).round() as u32,
    );
    let mut canvas = Canvas::new(w, h, WHITE);
    let frame = Frame {
        scale: z / grid.meters_per_pixel(),
        height: f64::from(h),
    };
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_precision_loss,
        reason = "the value fits the narrower type here; counts and indices stay far below 2^52"
    )]
    let edge = |i: usize| (i as f64 * z).round() as i64;
    let gw = grid.width() as usize;
    for (i, &obstacle) in grid.cells().iter().enumerate() {
        if obstacle {
            let (col, row) = (i % gw, i / gw);
            canvas.fill_rect(edge(col), edge(row), edge(col + 1), edge(row + 1), BLACK);
        }
    }
    if let Some(goal) = &sim.config().goal {
        let c = frame.px(DVec2::new(goal.center[0], goal.center[1]));
        canvas.circle(c, goal.radius * frame.scale, 2.0, GOAL);
    }
    let mut view = View::default();
    view.fill(sim);
    let body_px = f64::from(view.radius) * frame.scale;
    let line_w = (body_px / 4.0).clamp(1.0, 3.0);
    for body in 0..trajectory.bodies {
        let colour = if body == 0 { LEADER_TRACK } else { TRACK };
        let mut last: Option<(f64, f64)> = None;
        for (x, y) in trajectory.path(body) {
            let p = frame.px(DVec2::new(x, y));
            if let Some(q) = last {
                // Skip sub-pixel steps: the line is the same, and drawing is faster.
                if (p.0 - q.0).hypot(p.1 - q.1) < 1.5 {
                    continue;
                }
                canvas.line(q, p, 1.0, colour);
            }
            last = Some(p);
        }
    }
    if options.rays {
        for (ray, hit) in view.ray_hit.iter().enumerate() {
            let s = &view.ray_segment[ray * 4..ray * 4 + 4];
            let colour = if *hit == 1 { RAY_HIT } else { RAY };
            canvas.line(frame.pxf(s[0], s[1]), frame.pxf(s[2], s[3]), 1.0, colour);
        }
    }
    draw_links(&mut canvas, &frame, &view, line_w);
    let groups: Vec<[u8; 3]> = sim.config().hierarchy.as_ref().map_or_else(Vec::new, |h| {
        h.groups
            .iter()
            .filter_map(|g| parse_hex_color(g).ok())
            .collect()
    });
    draw_bodies(&mut canvas, &frame, &view, body_px, &groups);
    canvas.image
}

fn draw_links(canvas: &mut Canvas, frame: &Frame, view: &View, width: f64) {
    // Hundreds of links would paint the formation solid: fade them as they multiply.
    #[allow(
        clippy::cast_precision_loss,
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss
    )]
    let alpha =
        (200.0 * (60.0 / view.link_state.len().max(1) as f64).sqrt()).clamp(50.0, 200.0) as u8;
    for (k, ends) in view.link_ends.chunks_exact(2).enumerate() {
        let state = view.link_state[k];
        if state == LinkState::OutOfRange as u32 {
            continue;
        }
        let (a, b) = (ends[0] as usize, ends[1] as usize);
        let class = view.link_class[k];
        let pa = frame.pxf(view.control[2 * a], view.control[2 * a + 1]);
        let (pb, colour) =
            if class == LinkClass::VehicleLeader as u32 && b == 0 && view.tracking[a] == 1 {
                (frame.pxf(view.cap[2 * a], view.cap[2 * a + 1]), YELLOW)
            } else {
                let colour = match class {
                    c if c == LinkClass::VehicleVehicle as u32 => BLUE,
                    c if c == LinkClass::VehicleLeader as u32 => RED,
                    _ => LEVEL2,
                };
                (
                    frame.pxf(view.control[2 * b], view.control[2 * b + 1]),
                    colour,
                )
            };
        let colour = [colour[0], colour[1], colour[2], alpha];
        if state == LinkState::Broken as u32 {
            canvas.dashed_line(pa, pb, width, colour, 6.0 * width, 4.0 * width);
        } else {
            canvas.line(pa, pb, width, colour);
        }
    }
}

fn draw_bodies(canvas: &mut Canvas, frame: &Frame, view: &View, r: f64, groups: &[[u8; 3]]) {
    // Leader last, on top.
    for b in (1..view.bodies()).chain(core::iter::once(0)) {
        let c = frame.pxf(view.center[2 * b], view.center[2 * b + 1]);
        let kind = view.body_kind[b];
        if kind == BodyKind::Differential as u32 {
            let heading = f64::from(view.heading[b]);
            // Wheel axis across the body, perpendicular to the heading.
            let axis = (-heading.sin(), -heading.cos());
            canvas.disc(c, r + 1.0, BLACK);
            canvas.disc(c, r, BLUE);
            let half = r * 1.15;
            canvas.line(
                (c.0 - axis.0 * half, c.1 - axis.1 * half),
                (c.0 + axis.0 * half, c.1 + axis.1 * half),
                (r / 3.0).max(1.5),
                BLACK,
            );
            let hp = frame.pxf(view.control[2 * b], view.control[2 * b + 1]);
            canvas.disc(hp, (r / 3.0).max(1.5), YELLOW);
        } else {
            // Robots of a hierarchy group wear its colour, as in the bitmap.
            let fill = match (b, view.group[b] as usize) {
                (0, _) => RED,
                (_, 0) => GREEN,
                (_, g) => groups.get(g - 1).map_or(GREEN, |c| [c[0], c[1], c[2], 255]),
            };
            canvas.disc(c, r + 1.0, BLACK);
            if kind == BodyKind::VirtualLeader as u32 {
                canvas.disc(c, r, WHITE);
                canvas.circle(c, r * 0.6, 2.0, RED);
            } else {
                canvas.disc(c, r, fill);
            }
        }
    }
}
