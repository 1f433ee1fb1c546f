//! Drawing one frame on a 2D canvas in the thesis' colours, one path per
//! style (never one per robot): obstacles, tracks, links, rays, repulsion,
//! then the bodies on top.

use formica_core::formation::LinkClass;
use formica_core::sim::Simulation;
use formica_core::view::{BodyKind, LinkState, View};
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement};

/// Overlay bits of [`crate::Formica::draw`].
pub mod overlay {
    /// Formation links.
    pub const LINKS: u32 = 1;
    /// Sensor rays.
    pub const RAYS: u32 = 2;
    /// Repulsion vectors.
    pub const REPULSION: u32 = 4;
    /// Robot tracks.
    pub const TRAILS: u32 = 8;
    /// The leader's track log.
    pub const TRACK_LOG: u32 = 16;
}

/// Maps world metres to canvas pixels (y up in the world, down on the canvas).
#[derive(Clone, Copy)]
pub struct Frame {
    /// Pixels per metre.
    pub scale: f64,
    /// Canvas height in pixels.
    pub height: f64,
}

impl Frame {
    fn x(self, x: f32) -> f64 {
        f64::from(x) * self.scale
    }
    fn y(self, y: f32) -> f64 {
        self.height - f64::from(y) * self.scale
    }
}

/// Robot trails for drawing: every body's recent path.
#[derive(Default)]
pub struct Trails {
    paths: Vec<Vec<[f32; 2]>>,
}

/// Points kept per trail before the oldest half is dropped.
const TRAIL_CAP: usize = 4000;
/// Bodies up to which every body keeps a trail (beyond, the leader alone):
/// trails cost memory per body and a swarm's would cover the world.
const TRAIL_BODIES: usize = 500;
/// A new trail point every this many metres.
const TRAIL_SPACING: f32 = 0.1;

impl Trails {
    /// Forgets every trail.
    pub fn clear(&mut self) {
        self.paths.clear();
    }

    /// Adds the bodies' current centres (leader first) where they moved far enough.
    #[expect(
        clippy::cast_possible_truncation,
        reason = "the value fits the narrower type here"
    )]
    pub fn record(&mut self, sim: &Simulation) {
        // A swarm of more than TRAIL_BODIES bodies keeps only the leader's trail.
        let bodies = sim.robot_count() + 1;
        let kept = if bodies > TRAIL_BODIES { 1 } else { bodies };
        let centres = core::iter::once(sim.leader().position)
            .chain(sim.robots().map(|r| r.body.center()))
            .take(kept);
        self.paths.resize_with(kept, Vec::new);
        for (path, c) in self.paths.iter_mut().zip(centres) {
            let p = [c.x as f32, c.y as f32];
            let far = path
                .last()
                .is_none_or(|q| (p[0] - q[0]).hypot(p[1] - q[1]) >= TRAIL_SPACING);
            if far {
                if path.len() >= TRAIL_CAP {
                    path.drain(..TRAIL_CAP / 2);
                }
                path.push(p);
            }
        }
    }
}

fn polyline(ctx: &CanvasRenderingContext2d, f: Frame, points: impl Iterator<Item = [f32; 2]>) {
    let mut first = true;
    for p in points {
        if first {
            ctx.move_to(f.x(p[0]), f.y(p[1]));
            first = false;
        } else {
            ctx.line_to(f.x(p[0]), f.y(p[1]));
        }
    }
}

fn stroke(ctx: &CanvasRenderingContext2d, colour: &str, width: f64, dashed: bool) {
    let dash = js_sys::Array::new();
    if dashed {
        dash.push(&(width * 4.0).into());
        dash.push(&(width * 3.0).into());
    }
    // set_line_dash only fails on non-finite entries, which these are not.
    let _ = ctx.set_line_dash(&dash);
    ctx.set_stroke_style_str(colour);
    ctx.set_line_width(width);
    ctx.stroke();
}

/// Everything one frame needs besides the view.
pub struct Scene<'a> {
    /// The canvas context.
    pub ctx: &'a CanvasRenderingContext2d,
    /// World to canvas.
    pub frame: Frame,
    /// Obstacles, one pixel per bitmap pixel.
    pub obstacles: &'a HtmlCanvasElement,
    /// Canvas size in pixels.
    pub size: (f64, f64),
    /// Goal circle (centre x, y, radius), metres.
    pub goal: Option<[f64; 3]>,
    /// CSS colours of the hierarchy groups.
    pub groups: &'a [String],
}

/// Draws a frame.
pub fn draw(scene: &Scene<'_>, view: &View, trails: &Trails, overlays: u32) {
    let Scene {
        ctx,
        frame: f,
        obstacles,
        size,
        goal,
        groups,
    } = *scene;
    ctx.set_fill_style_str("#ffffff");
    ctx.fill_rect(0.0, 0.0, size.0, size.1);
    ctx.set_image_smoothing_enabled(false);
    // Drawing a canvas onto a canvas only fails for a zero-sized source.
    let _ =
        ctx.draw_image_with_html_canvas_element_and_dw_and_dh(obstacles, 0.0, 0.0, size.0, size.1);
    ctx.set_line_cap("round");
    let r = f64::from(view.radius) * f.scale;
    let line = (r / 4.0).clamp(1.0, 3.0);
    if let Some([x, y, radius]) = goal {
        ctx.begin_path();
        #[expect(
            clippy::cast_possible_truncation,
            reason = "the value fits the narrower type here"
        )]
        let _ = ctx.arc(
            f.x(x as f32),
            f.y(y as f32),
            radius * f.scale,
            0.0,
            core::f64::consts::TAU,
        );
        stroke(ctx, "rgba(20,170,40,0.8)", 2.0, true);
    }
    if overlays & overlay::TRAILS != 0 {
        for (b, path) in trails.paths.iter().enumerate() {
            ctx.begin_path();
            polyline(ctx, f, path.iter().copied());
            stroke(
                ctx,
                if b == 0 {
                    "rgba(220,20,20,0.6)"
                } else {
                    "rgba(60,60,60,0.45)"
                },
                1.0,
                false,
            );
        }
    }
    if overlays & overlay::TRACK_LOG != 0 && !view.track.is_empty() {
        ctx.begin_path();
        polyline(ctx, f, view.track.chunks_exact(2).map(|p| [p[0], p[1]]));
        stroke(ctx, "rgba(220,20,20,0.9)", 1.5, true);
    }
    if overlays & overlay::RAYS != 0 {
        for hit in [0u32, 1] {
            ctx.begin_path();
            for (k, &h) in view.ray_hit.iter().enumerate() {
                if h == hit {
                    let s = &view.ray_segment[4 * k..4 * k + 4];
                    ctx.move_to(f.x(s[0]), f.y(s[1]));
                    ctx.line_to(f.x(s[2]), f.y(s[3]));
                }
            }
            stroke(
                ctx,
                if hit == 1 {
                    "rgba(255,120,0,0.9)"
                } else {
                    "rgba(150,150,150,0.5)"
                },
                1.0,
                false,
            );
        }
    }
    if overlays & overlay::LINKS != 0 {
        draw_links(ctx, f, view, line);
    }
    if overlays & overlay::REPULSION != 0 {
        ctx.begin_path();
        for b in 0..view.bodies() {
            let (x, y) = (view.center[2 * b], view.center[2 * b + 1]);
            let (fx, fy) = (view.repulsion[2 * b], view.repulsion[2 * b + 1]);
            let len = fx.hypot(fy);
            if len > 1e-6 {
                // 0.4 m per newton, at most 4 m: long enough to see beyond the
                // body, short enough not to cross the world.
                let k = (0.4 * len).min(4.0) / len;
                ctx.move_to(f.x(x), f.y(y));
                ctx.line_to(f.x(x + fx * k), f.y(y + fy * k));
            }
        }
        stroke(ctx, "rgba(200,0,200,0.9)", 2.0, false);
    }
    draw_bodies(ctx, f, view, r, groups);
}

/// Whether a link of this class (and going to a CAP or not) is drawn in a style.
type LinkFilter = fn(u32, bool) -> bool;

fn draw_links(ctx: &CanvasRenderingContext2d, f: Frame, view: &View, width: f64) {
    let n = view.link_state.len();
    #[expect(
        clippy::cast_precision_loss,
        reason = "counts and indices stay far below 2^52"
    )]
    let alpha = (0.8 * (60.0 / n.max(1) as f64).sqrt()).clamp(0.2, 0.8);
    let styles: [(&str, LinkFilter); 4] = [
        ("30,60,220", |class, _| {
            class == LinkClass::VehicleVehicle as u32
        }),
        ("220,20,20", |class, cap| {
            class == LinkClass::VehicleLeader as u32 && !cap
        }),
        ("160,0,120", |class, _| {
            class == LinkClass::GroupLeader as u32 || class == LinkClass::GroupVehicle as u32
        }),
        ("235,190,0", |class, cap| {
            class == LinkClass::VehicleLeader as u32 && cap
        }),
    ];
    for (rgb, belongs) in styles {
        for broken in [false, true] {
            ctx.begin_path();
            let mut any = false;
            for k in 0..n {
                let state = view.link_state[k];
                if state == LinkState::OutOfRange as u32
                    || (state == LinkState::Broken as u32) != broken
                {
                    continue;
                }
                let (a, b) = (
                    view.link_ends[2 * k] as usize,
                    view.link_ends[2 * k + 1] as usize,
                );
                let to_cap = b == 0 && view.tracking[a] == 1;
                if !belongs(view.link_class[k], to_cap) {
                    continue;
                }
                let (bx, by) = if to_cap {
                    (view.cap[2 * a], view.cap[2 * a + 1])
                } else {
                    (view.control[2 * b], view.control[2 * b + 1])
                };
                ctx.move_to(f.x(view.control[2 * a]), f.y(view.control[2 * a + 1]));
                ctx.line_to(f.x(bx), f.y(by));
                any = true;
            }
            if any {
                let a = if rgb == "235,190,0" { 0.95 } else { alpha };
                stroke(ctx, &format!("rgba({rgb},{a})"), width, broken);
            }
        }
    }
}

fn disc_path(ctx: &CanvasRenderingContext2d, x: f64, y: f64, r: f64) {
    ctx.move_to(x + r, y);
    // arc fails only for a negative radius.
    let _ = ctx.arc(x, y, r.max(0.0), 0.0, core::f64::consts::TAU);
}

/// Below this radius in canvas pixels a body is drawn as a plain square.
const SMALL_BODY_PX: f64 = 3.0;

fn draw_bodies(ctx: &CanvasRenderingContext2d, f: Frame, view: &View, r: f64, groups: &[String]) {
    let _ = ctx.set_line_dash(&js_sys::Array::new());
    // Never smaller than a pixel and a half, so every robot shows.
    let r = if r < SMALL_BODY_PX {
        r.max(1.5)
    } else {
        r.max(2.5)
    };
    // One path per fill: plain holonomic robots, each hierarchy group in its colour, differential ones.
    let mut fills: Vec<(BodyKind, u32, &str)> = vec![
        (BodyKind::Holonomic, 0, "#14aa28"),
        (BodyKind::Differential, 0, "#1e3cdc"),
    ];
    #[expect(
        clippy::cast_possible_truncation,
        reason = "the value fits the narrower type here"
    )]
    fills.extend(
        groups
            .iter()
            .enumerate()
            .map(|(g, c)| (BodyKind::Holonomic, g as u32 + 1, c.as_str())),
    );
    // Bodies a few pixels across (a swarm seen whole) are filled squares with
    // no outline: an outline would cover them, and squares are far cheaper
    // than arcs for the canvas to fill.
    let small = r < SMALL_BODY_PX;
    for (kind, group, fill) in fills {
        ctx.begin_path();
        for b in 1..view.bodies() {
            let in_group = kind == BodyKind::Differential || view.group[b] == group;
            if view.body_kind[b] == kind as u32 && in_group {
                let (x, y) = (f.x(view.center[2 * b]), f.y(view.center[2 * b + 1]));
                if small {
                    ctx.rect(x - r, y - r, 2.0 * r, 2.0 * r);
                } else {
                    disc_path(ctx, x, y, r);
                }
            }
        }
        ctx.set_fill_style_str(fill);
        ctx.fill();
        if !small {
            stroke(ctx, "#000000", 1.0, false);
        }
    }
    // Differential robots: the wheel axis across the body and the holonomic point.
    ctx.begin_path();
    let mut hp = Vec::new();
    for b in 1..view.bodies() {
        if view.body_kind[b] != BodyKind::Differential as u32 {
            continue;
        }
        let (x, y) = (f.x(view.center[2 * b]), f.y(view.center[2 * b + 1]));
        let h = f64::from(view.heading[b]);
        // Perpendicular to the heading, in canvas coordinates (y down).
        let (ax, ay) = (-h.sin(), -h.cos());
        ctx.move_to(x - ax * r * 1.2, y - ay * r * 1.2);
        ctx.line_to(x + ax * r * 1.2, y + ay * r * 1.2);
        hp.push((f.x(view.control[2 * b]), f.y(view.control[2 * b + 1])));
    }
    stroke(ctx, "#000000", (r / 3.0).max(1.5), false);
    if !hp.is_empty() {
        ctx.begin_path();
        for (x, y) in hp {
            disc_path(ctx, x, y, (r / 3.0).max(1.5));
        }
        ctx.set_fill_style_str("#ebbe00");
        ctx.fill();
    }
    if view.bodies() > 0 {
        let (x, y) = (f.x(view.center[0]), f.y(view.center[1]));
        ctx.begin_path();
        disc_path(ctx, x, y, r * 1.15);
        let virtual_leader = view.body_kind[0] == BodyKind::VirtualLeader as u32;
        ctx.set_fill_style_str(if virtual_leader { "#ffffff" } else { "#dc1414" });
        ctx.fill();
        stroke(
            ctx,
            if virtual_leader { "#dc1414" } else { "#000000" },
            if virtual_leader { 2.0 } else { 1.0 },
            false,
        );
    }
}
