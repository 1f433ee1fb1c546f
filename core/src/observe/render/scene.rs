//! What a frame shows and in which order — field, obstacles, goal, trails,
//! track log, rays, links, repulsion, force arrows, bodies, the inspected
//! robot, the drag target, the scale bar — each layer one path per style, in
//! the colours of [`super::style`], through any [`Painter`].

use alloc::vec::Vec;
use glam::DVec2;

use super::camera::Camera;
use super::style::{self, Rgba, Stroke};
use super::{layer, Align, Painter, PxRect};
use crate::model::formation::LinkClass;
use crate::observe::field::Field;
use crate::observe::inspect::Inspection;
use crate::observe::view::{BodyKind, LinkState, View};

/// A field ready to draw: its colours and contour lines, computed once.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FieldLayer {
    /// The sampled field.
    pub field: Field,
    /// Its colour map, top row first.
    pub rgba: Vec<u8>,
    /// Contour segments, metres.
    pub contours: Vec<[f64; 4]>,
    /// Changes whenever the field does (for backends that cache the image).
    pub generation: u64,
}

/// The potential of `field` as an RGBA image in the field colour map
/// ([`style::field_colour`] over [`Field::range`]), top row first as images
/// go; cells inside obstacles (no value) transparent.
#[must_use]
pub fn field_image(field: &Field) -> Vec<u8> {
    let mut out = alloc::vec![0u8; field.cols * field.rows * 4];
    let Some((lo, hi)) = field.range() else {
        return out;
    };
    for r in 0..field.rows {
        for c in 0..field.cols {
            let v = field.potential[r * field.cols + c];
            if !v.is_finite() {
                continue;
            }
            let at = ((field.rows - 1 - r) * field.cols + c) * 4;
            out[at..at + 4].copy_from_slice(&style::field_colour((v - lo) / (hi - lo)).0);
        }
    }
    out
}

/// Contour levels drawn over the potential.
pub const CONTOUR_LEVELS: usize = 8;

impl FieldLayer {
    /// The drawable form of `field`.
    #[must_use]
    pub fn new(field: Field, generation: u64) -> Self {
        Self {
            rgba: field_image(&field),
            contours: field.contours(CONTOUR_LEVELS),
            field,
            generation,
        }
    }
}

/// Everything one frame needs.
#[derive(Clone, Copy)]
pub struct Scene<'a> {
    /// The bodies, links and rays.
    pub view: &'a View,
    /// World to pixels.
    pub camera: Camera,
    /// A sum of [`layer`] bits.
    pub layers: u32,
    /// Recent paths, leader first (drawn with [`layer::TRAILS`]); see
    /// [`super::trails::Trails::paths`].
    pub trails: Option<&'a [Vec<[f32; 2]>]>,
    /// The goal circle: centre and radius, metres.
    pub goal: Option<(DVec2, f64)>,
    /// The colour of each hierarchy group.
    pub groups: &'a [Rgba],
    /// The inspected robot.
    pub inspection: Option<&'a Inspection>,
    /// The sampled fields (drawn with [`layer::POTENTIAL`] and [`layer::FORCES`]).
    pub field: Option<&'a FieldLayer>,
    /// Where the operator drags the leader to.
    pub drag_target: Option<DVec2>,
    /// Surface pixels per CSS pixel (the page's device pixel ratio; 1 for
    /// an image): the scale bar's words and the inspector's arrows are
    /// sized in CSS pixels, so a phone's dense canvas draws them as large
    /// as a desktop's.
    pub ui_scale: f64,
}

/// The goal circle of `config` (centre, radius in metres), for [`Scene::goal`].
#[must_use]
pub fn goal_of(config: &crate::base::config::Config) -> Option<(DVec2, f64)> {
    config
        .goal
        .as_ref()
        .map(|g| (DVec2::new(g.center[0], g.center[1]), g.radius))
}

/// The colours of `config`'s hierarchy groups, for [`Scene::groups`].
#[must_use]
pub fn group_colours(config: &crate::base::config::Config) -> Vec<Rgba> {
    config
        .group_colours()
        .into_iter()
        .map(|[r, g, b]| Rgba::rgb(r, g, b))
        .collect()
}

/// A body is never drawn smaller than this radius, pixels.
pub const MIN_BODY_PX: f64 = 2.0;
/// Below this radius in pixels a body is a filled square: an outline would
/// cover it, and squares are far cheaper than arcs.
pub const SMALL_BODY_PX: f64 = 3.0;
/// The inspector's arrow for a round force is at least this long, pixels.
pub const ARROW_PX: f64 = 70.0;

/// The inspector's force scale: an arrow `px` pixels long is `newtons`.
///
/// `newtons` is the round 1, 2 or 5 × 10^k N at or above the largest term,
/// so the longest arrow is 40–100 % of `px` and the scale changes in steps
/// (a readable legend, no flicker); `px` grows with the body so that the
/// longest arrow always reaches past the disc when zoomed in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArrowScale {
    /// Force of an arrow `px` long, N.
    pub newtons: f64,
    /// Its length, pixels.
    pub px: f64,
}

impl ArrowScale {
    /// The scale for `i` drawn with bodies `radius_px` surface pixels in
    /// radius, `ui` surface pixels a CSS pixel ([`Scene::ui_scale`]).
    #[must_use]
    pub fn of(i: &Inspection, radius_px: f64, ui: f64) -> Self {
        let ui = usable_ui_scale(ui);
        let largest = [
            i.attraction,
            i.links_total,
            i.repulsion,
            i.dissipation,
            i.noise,
            i.total,
            i.clamped,
        ]
        .iter()
        .map(|f| f.length())
        .filter(|l| l.is_finite())
        .fold(0.0, f64::max);
        Self {
            newtons: round_up_125(largest),
            px: (ARROW_PX * ui).max(2.5 * radius_px + 30.0 * ui),
        }
    }

    /// Pixels per newton.
    #[must_use]
    pub fn px_per_newton(&self) -> f64 {
        self.px / self.newtons
    }
}

/// The smallest 1, 2 or 5 × 10^k at or above `x` (1 for nothing to show).
fn round_up_125(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let unit = crate::base::math::pow(10.0, crate::base::math::floor(crate::base::math::log10(x)));
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * unit)
        .find(|&v| v >= x * (1.0 - 1e-12))
        .unwrap_or(10.0 * unit)
}

/// Draws `scene` on `p`.
pub fn draw(p: &mut dyn Painter, scene: &Scene<'_>) {
    let cam = &scene.camera;
    let view = scene.view;
    let on = |bit: u32| scene.layers & bit != 0;
    p.clear(style::PAPER);
    if let (true, Some(f)) = (on(layer::POTENTIAL), scene.field) {
        draw_potential(p, cam, f);
    }
    let world_top_left = cam.to_px(DVec2::new(0.0, cam.world.y));
    p.obstacles(PxRect {
        x: world_top_left.x,
        y: world_top_left.y,
        w: cam.world.x * cam.scale,
        h: cam.world.y * cam.scale,
    });
    let radius_px = f64::from(view.radius) * cam.scale;
    let line = (radius_px / 4.0).clamp(1.0, 3.0);
    if let Some((c, r)) = scene.goal {
        p.begin_path();
        let c = cam.to_px(c);
        p.circle(c.x, c.y, r * cam.scale);
        p.stroke(&Stroke::dashed(style::GOAL, 2.0));
    }
    if let (true, Some(t)) = (on(layer::TRAILS), scene.trails) {
        for (b, path) in t.iter().enumerate() {
            p.begin_path();
            polyline(p, cam, path.iter().copied());
            let colour = if b == 0 {
                style::LEADER_TRAIL
            } else {
                style::TRAIL
            };
            p.stroke(&Stroke::solid(colour, 1.0));
        }
    }
    if on(layer::TRACK_LOG) && !view.track.is_empty() {
        p.begin_path();
        polyline(p, cam, view.track.chunks_exact(2).map(|q| [q[0], q[1]]));
        p.stroke(&Stroke::dashed(style::TRACK_LOG, 1.5));
    }
    if on(layer::RAYS) {
        draw_rays(p, cam, view);
    }
    if on(layer::LINKS) {
        draw_links(p, cam, view, line);
    }
    if on(layer::REPULSION) {
        draw_repulsion(p, cam, view);
    }
    if let (true, Some(f)) = (on(layer::FORCES), scene.field) {
        draw_force_field(p, cam, &f.field);
    }
    draw_bodies(p, cam, view, radius_px, scene.groups);
    if let Some(i) = scene.inspection {
        draw_inspection(p, cam, i, radius_px, ui_scale(scene));
    }
    if let Some(t) = scene.drag_target {
        let c = cam.to_px(t);
        p.begin_path();
        p.circle(c.x, c.y, 7.0);
        p.move_to(c.x - 11.0, c.y);
        p.line_to(c.x - 3.0, c.y);
        p.move_to(c.x + 3.0, c.y);
        p.line_to(c.x + 11.0, c.y);
        p.move_to(c.x, c.y - 11.0);
        p.line_to(c.x, c.y - 3.0);
        p.move_to(c.x, c.y + 3.0);
        p.line_to(c.x, c.y + 11.0);
        p.stroke(&Stroke::solid(style::SELECTION, 2.0));
    }
    if on(layer::SCALE_BAR) {
        draw_scale_bar(p, cam, ui_scale(scene));
    }
}

/// The scene's [`Scene::ui_scale`], made usable.
fn ui_scale(scene: &Scene<'_>) -> f64 {
    usable_ui_scale(scene.ui_scale)
}

/// A surface's pixels per CSS pixel within reason; 1 where `ui` is no
/// usable number (a canvas not yet laid out).
fn usable_ui_scale(ui: f64) -> f64 {
    if ui.is_finite() && ui > 0.0 {
        ui.clamp(0.25, 8.0)
    } else {
        1.0
    }
}

fn polyline(p: &mut dyn Painter, cam: &Camera, points: impl Iterator<Item = [f32; 2]>) {
    let mut first = true;
    for q in points {
        let q = cam.to_px_f32(q[0], q[1]);
        if first {
            p.move_to(q.x, q.y);
            first = false;
        } else {
            p.line_to(q.x, q.y);
        }
    }
}

fn segment(p: &mut dyn Painter, a: DVec2, b: DVec2) {
    p.move_to(a.x, a.y);
    p.line_to(b.x, b.y);
}

/// An arrow from `from` along `v` (pixels), with a head a quarter of its length (at most 9 px).
fn arrow(p: &mut dyn Painter, from: DVec2, v: DVec2) {
    let len = v.length();
    if !(len > 0.5 && len.is_finite()) {
        return;
    }
    let tip = from + v;
    let u = v / len;
    let n = DVec2::new(-u.y, u.x);
    let head = (len / 4.0).min(9.0);
    segment(p, from, tip);
    segment(p, tip, tip - u * head + n * head * 0.5);
    segment(p, tip, tip - u * head - n * head * 0.5);
}

/// Pixels on screen of a world vector (y flips).
fn px_vector(v: DVec2) -> DVec2 {
    DVec2::new(v.x, -v.y)
}

fn draw_potential(p: &mut dyn Painter, cam: &Camera, f: &FieldLayer) {
    let field = &f.field;
    #[expect(clippy::cast_precision_loss, reason = "sample counts are small")]
    let size = DVec2::new(field.cols as f64, field.rows as f64) * field.cell;
    let top_left = cam.to_px(DVec2::new(field.min.x, field.min.y + size.y));
    p.image(
        &f.rgba,
        field.cols,
        field.rows,
        PxRect {
            x: top_left.x,
            y: top_left.y,
            w: size.x * cam.scale,
            h: size.y * cam.scale,
        },
        f.generation,
    );
    if !f.contours.is_empty() {
        p.begin_path();
        for s in &f.contours {
            segment(
                p,
                cam.to_px(DVec2::new(s[0], s[1])),
                cam.to_px(DVec2::new(s[2], s[3])),
            );
        }
        p.stroke(&Stroke::solid(style::CONTOUR, 1.0));
    }
}

fn draw_force_field(p: &mut dyn Painter, cam: &Camera, field: &Field) {
    // Arrows at least 28 px apart, whatever the sampling.
    let cell_px = field.cell * cam.scale;
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "a small positive stride"
    )]
    let stride = (crate::base::math::ceil(28.0 / cell_px) as usize).max(1);
    #[expect(clippy::cast_precision_loss, reason = "a small stride")]
    let spacing = cell_px * stride as f64;
    if field.f_max.is_nan() || field.f_max <= 0.0 {
        return;
    }
    p.begin_path();
    for r in (stride / 2..field.rows).step_by(stride) {
        for c in (stride / 2..field.cols).step_by(stride) {
            let f = field.force[r * field.cols + c];
            let len = f.length();
            if !(len > 0.0 && len.is_finite()) {
                continue;
            }
            // The force a robot would get (clamped to f_max), its length by the
            // square root of the strength: weak pulls stay visible beside the
            // wall's steep push.
            let shown = 0.8 * spacing * crate::base::math::sqrt(len.min(field.f_max) / field.f_max);
            arrow(p, cam.to_px(field.point(c, r)), px_vector(f / len) * shown);
        }
    }
    p.stroke(&Stroke::solid(style::FIELD_ARROW, 1.2));
}

fn draw_rays(p: &mut dyn Painter, cam: &Camera, view: &View) {
    for hit in [0u32, 1] {
        p.begin_path();
        for (k, &h) in view.ray_hit.iter().enumerate() {
            if h == hit {
                let s = &view.ray_segment[4 * k..4 * k + 4];
                segment(p, cam.to_px_f32(s[0], s[1]), cam.to_px_f32(s[2], s[3]));
            }
        }
        let colour = if hit == 1 { style::RAY_HIT } else { style::RAY };
        p.stroke(&Stroke::solid(colour, 1.0));
    }
}

/// The link class of a view's `u32` code.
fn link_class(code: u32) -> LinkClass {
    match code {
        0 => LinkClass::VehicleLeader,
        1 => LinkClass::VehicleVehicle,
        2 => LinkClass::GroupLeader,
        _ => LinkClass::GroupVehicle,
    }
}

fn draw_links(p: &mut dyn Painter, cam: &Camera, view: &View, width: f64) {
    let n = view.link_state.len();
    let alpha = style::link_alpha(n);
    // One path per colour and state; the link to an attraction point stays strong.
    let colours = [
        style::LINK_VEHICLE,
        style::LINK_LEADER,
        style::LINK_LEVEL2,
        style::ATTRACTION,
    ];
    for colour in colours {
        for broken in [false, true] {
            p.begin_path();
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
                if style::link_colour(link_class(view.link_class[k]), to_cap) != colour {
                    continue;
                }
                let end = if to_cap {
                    cam.to_px_f32(view.cap[2 * a], view.cap[2 * a + 1])
                } else {
                    cam.to_px_f32(view.control[2 * b], view.control[2 * b + 1])
                };
                segment(
                    p,
                    cam.to_px_f32(view.control[2 * a], view.control[2 * a + 1]),
                    end,
                );
                any = true;
            }
            if any {
                let a = if colour == style::ATTRACTION {
                    0.95
                } else {
                    alpha
                };
                let c = colour.with_alpha(a);
                p.stroke(&if broken {
                    Stroke::dashed(c, width)
                } else {
                    Stroke::solid(c, width)
                });
            }
        }
    }
}

fn draw_repulsion(p: &mut dyn Painter, cam: &Camera, view: &View) {
    p.begin_path();
    for b in 0..view.bodies() {
        let c = DVec2::new(
            f64::from(view.center[2 * b]),
            f64::from(view.center[2 * b + 1]),
        );
        let f = DVec2::new(
            f64::from(view.repulsion[2 * b]),
            f64::from(view.repulsion[2 * b + 1]),
        );
        let len = f.length();
        if len > 1e-6 {
            // 0.4 m per newton, at most 4 m: long enough to see beyond the
            // body, short enough not to cross the world.
            let k = (0.4 * len).min(4.0) / len;
            segment(p, cam.to_px(c), cam.to_px(c + f * k));
        }
    }
    p.stroke(&Stroke::solid(style::REPULSION, 2.0));
}

fn draw_bodies(p: &mut dyn Painter, cam: &Camera, view: &View, r: f64, groups: &[Rgba]) {
    let r = r.max(MIN_BODY_PX);
    let small = r < SMALL_BODY_PX;
    let centre = |b: usize| cam.to_px_f32(view.center[2 * b], view.center[2 * b + 1]);
    // One path per fill: plain holonomic robots, each hierarchy group in its
    // colour, differential ones.
    let mut fills: Vec<(BodyKind, u32, Rgba)> = alloc::vec![
        (BodyKind::Holonomic, 0, style::ROBOT),
        (BodyKind::Differential, 0, style::DIFFERENTIAL),
    ];
    #[expect(clippy::cast_possible_truncation, reason = "at most 254 groups")]
    fills.extend(
        groups
            .iter()
            .enumerate()
            .map(|(g, c)| (BodyKind::Holonomic, g as u32 + 1, *c)),
    );
    for (kind, group, fill) in fills {
        p.begin_path();
        let mut any = false;
        for b in 1..view.bodies() {
            let in_group = kind == BodyKind::Differential || view.group[b] == group;
            if view.body_kind[b] == kind as u32 && in_group {
                let c = centre(b);
                if small {
                    p.rect(c.x - r, c.y - r, 2.0 * r, 2.0 * r);
                } else {
                    p.circle(c.x, c.y, r);
                }
                any = true;
            }
        }
        if any {
            p.fill(fill);
            if !small {
                p.stroke(&Stroke::solid(style::INK, 1.0));
            }
        }
    }
    // Differential robots: a heading tick from the centre at every zoom, and
    // the holonomic point where the body is big enough to show it.
    p.begin_path();
    let mut any = false;
    for b in 1..view.bodies() {
        if view.body_kind[b] != BodyKind::Differential as u32 {
            continue;
        }
        let c = centre(b);
        let h = f64::from(view.heading[b]);
        let u = DVec2::new(crate::base::math::cos(h), -crate::base::math::sin(h));
        segment(p, c, c + u * (r * 1.6).max(5.0));
        any = true;
    }
    if any {
        p.stroke(&Stroke::solid(style::INK, (r / 3.0).clamp(1.0, 2.5)));
        if !small {
            p.begin_path();
            for b in 1..view.bodies() {
                if view.body_kind[b] == BodyKind::Differential as u32 {
                    let hp = cam.to_px_f32(view.control[2 * b], view.control[2 * b + 1]);
                    p.circle(hp.x, hp.y, (r / 3.0).max(1.5));
                }
            }
            p.fill(style::ATTRACTION);
        }
    }
    if view.bodies() > 0 {
        let c = centre(0);
        let virtual_leader = view.body_kind[0] == BodyKind::VirtualLeader as u32;
        p.begin_path();
        p.circle(c.x, c.y, (r * 1.15).max(3.0));
        p.fill(if virtual_leader {
            style::PAPER
        } else {
            style::LEADER
        });
        p.stroke(&Stroke::solid(
            if virtual_leader {
                style::LEADER
            } else {
                style::INK
            },
            if virtual_leader { 2.0 } else { 1.0 },
        ));
    }
}

/// The clearance cone's radius on screen, pixels (less on a small surface).
const CONE_PX: f64 = 110.0;

fn draw_inspection(p: &mut dyn Painter, cam: &Camera, i: &Inspection, radius_px: f64, ui: f64) {
    let cone_px = CONE_PX.min(0.2 * cam.width.min(cam.height));
    let q = cam.to_px(i.control);
    let c = cam.to_px(i.center);
    // Its rays and what each read.
    for hit in [false, true] {
        p.begin_path();
        for r in i.readings.iter().filter(|r| r.hit == hit) {
            segment(
                p,
                cam.to_px(r.origin),
                cam.to_px(r.origin + r.dir * r.distance),
            );
        }
        p.stroke(&if hit {
            Stroke::solid(style::RAY_HIT, 2.0)
        } else {
            Stroke::solid(style::RAY.with_alpha(0.9), 1.0)
        });
    }
    // The clearance cone of eq. 3.5 around F̂_rep, and the direction it tested.
    if let Some(cl) = &i.clearance {
        let axis = px_vector(cl.axis);
        let base = crate::base::math::atan2(axis.y, axis.x);
        let half = cl.half_angle.min(core::f64::consts::PI);
        p.begin_path();
        p.move_to(q.x, q.y);
        let steps = 32;
        for k in 0..=steps {
            let a = base - half + 2.0 * half * f64::from(k) / f64::from(steps);
            p.line_to(
                q.x + cone_px * crate::base::math::cos(a),
                q.y + cone_px * crate::base::math::sin(a),
            );
        }
        p.close();
        p.fill(style::CONE);
        p.stroke(&Stroke::solid(style::CONE_EDGE, 1.0));
        let verdict = if cl.leader_clear {
            style::CLEAR
        } else {
            style::BLOCKED
        };
        p.begin_path();
        segment(p, q, q + px_vector(cl.to_leader) * cone_px * 1.2);
        p.stroke(&Stroke::dashed(verdict, 2.0));
    }
    // The attraction point it follows.
    let ap = cam.to_px(i.attraction_point);
    p.begin_path();
    segment(p, q, ap);
    p.stroke(&Stroke::dashed(style::ATTRACTION, 1.5));
    p.begin_path();
    p.circle(ap.x, ap.y, 6.0);
    p.stroke(&Stroke::solid(style::ATTRACTION, 3.0));
    // Forces as arrows from the control point, all on one round scale,
    // drawn over the body on a paper-coloured halo so that they read over
    // the disc and the links under it.
    let arrows = ArrowScale::of(i, radius_px, ui);
    let scale = arrows.px_per_newton();
    // A single link may pull harder than every term's sum: cut it short.
    let cap = 1.5 * arrows.px;
    let shown = |f: DVec2| {
        let v = px_vector(f) * scale;
        if v.length() > cap {
            v * (cap / v.length())
        } else {
            v
        }
    };
    p.begin_path();
    for l in &i.links {
        arrow(p, q, shown(l.force));
    }
    p.stroke(&Stroke::solid(style::force::LINKS.with_alpha(0.45), 1.0));
    let terms = [
        (i.attraction, style::force::ATTRACTION, 2.5),
        (i.links_total, style::force::LINKS, 2.5),
        (i.repulsion, style::force::REPULSION, 2.5),
        (i.dissipation, style::force::DISSIPATION, 2.5),
        (i.noise, style::force::NOISE, 2.0),
        (i.total, style::force::TOTAL, 2.0),
        (i.clamped, style::force::CLAMPED, 3.5),
    ];
    p.begin_path();
    for (f, _, _) in terms {
        arrow(p, q, shown(f));
    }
    p.stroke(&Stroke::solid(style::PAPER.with_alpha(0.85), 6.0));
    for (f, colour, width) in terms {
        p.begin_path();
        arrow(p, q, shown(f));
        p.stroke(&Stroke::solid(colour, width));
    }
    // The selection ring.
    p.begin_path();
    p.circle(c.x, c.y, radius_px.max(MIN_BODY_PX) + 5.0);
    p.stroke(&Stroke::solid(style::SELECTION, 2.5));
}

/// The bar's length: 1, 2 or 5 × 10^k metres, the longest that fits in `px` pixels.
#[must_use]
pub fn scale_bar_metres(scale: f64, px: f64) -> f64 {
    let target = px / scale;
    if !(target.is_finite() && target > 0.0) {
        return 1.0;
    }
    let mut unit = crate::base::math::pow(
        10.0,
        crate::base::math::floor(crate::base::math::log10(target)),
    );
    for m in [5.0, 2.0, 1.0] {
        if m * unit <= target {
            unit *= m;
            return unit;
        }
    }
    unit
}

fn draw_scale_bar(p: &mut dyn Painter, cam: &Camera, ui: f64) {
    let metres = scale_bar_metres(cam.scale, 140.0 * ui);
    let len = metres * cam.scale;
    let (x, y) = (12.0 * ui, cam.height - 12.0 * ui);
    p.begin_path();
    p.rect(x - 4.0 * ui, y - 24.0 * ui, len + 8.0 * ui, 30.0 * ui);
    p.fill(style::LABEL_BACKDROP);
    p.begin_path();
    segment(p, DVec2::new(x, y), DVec2::new(x + len, y));
    segment(p, DVec2::new(x, y - 5.0 * ui), DVec2::new(x, y));
    segment(p, DVec2::new(x + len, y - 5.0 * ui), DVec2::new(x + len, y));
    p.stroke(&Stroke::solid(style::SCALE, 2.0 * ui));
    let label = if metres >= 1.0 {
        alloc::format!("{metres} m")
    } else {
        alloc::format!("{} cm", metres * 100.0)
    };
    p.text(
        x + len / 2.0,
        y - 8.0 * ui,
        &label,
        12.0 * ui,
        style::SCALE,
        Align::Centre,
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::sensors::Reading;
    use crate::observe::inspect::{Clearance, LinkForce};
    use alloc::string::{String, ToString};
    use alloc::vec;

    #[test]
    fn the_scale_bar_is_a_round_length_that_fits() {
        assert_eq!(scale_bar_metres(10.0, 140.0), 10.0);
        assert_eq!(scale_bar_metres(20.0, 140.0), 5.0);
        assert_eq!(scale_bar_metres(60.0, 140.0), 2.0);
        assert_eq!(scale_bar_metres(100.0, 140.0), 1.0);
        assert!((scale_bar_metres(1000.0, 140.0) - 0.1).abs() < 1e-12);
        assert_eq!(scale_bar_metres(0.0, 140.0), 1.0);
        assert_eq!(
            scale_bar_metres(7.0, 140.0),
            20.0,
            "a bar that fits exactly"
        );
        assert_eq!(scale_bar_metres(10.0, 0.0), 1.0, "no room: a metre");
    }

    /// A number rounded to a millionth, so that hand-worked coordinates
    /// compare exactly with drawn ones.
    fn q(x: f64) -> f64 {
        crate::base::math::round(x * 1e6) / 1e6
    }

    /// One call on the painter.
    #[derive(Clone, Debug, PartialEq)]
    enum Op {
        Clear(Rgba),
        Obstacles([f64; 4]),
        Image {
            bytes: usize,
            width: usize,
            height: usize,
            dest: [f64; 4],
            generation: u64,
        },
        Begin,
        Move(f64, f64),
        Line(f64, f64),
        Close,
        Circle(f64, f64, f64),
        Rect(f64, f64, f64, f64),
        Stroke(Stroke),
        Fill(Rgba),
        Text(f64, f64, String, f64, Rgba, Align),
    }

    /// A painter that writes down every call, its numbers rounded by [`q`].
    #[derive(Default)]
    struct Recorder(Vec<Op>);

    impl Recorder {
        /// The calls, less the paths begun and never used (one per style
        /// that had nothing to draw).
        fn ops(&self) -> Vec<Op> {
            let unused = |k: usize| {
                self.0[k] == Op::Begin && matches!(self.0.get(k + 1), None | Some(Op::Begin))
            };
            (0..self.0.len())
                .filter(|&k| !unused(k))
                .map(|k| self.0[k].clone())
                .collect()
        }
    }

    fn rect4(r: PxRect) -> [f64; 4] {
        [q(r.x), q(r.y), q(r.w), q(r.h)]
    }

    impl Painter for Recorder {
        fn clear(&mut self, colour: Rgba) {
            self.0.push(Op::Clear(colour));
        }
        fn obstacles(&mut self, dest: PxRect) {
            self.0.push(Op::Obstacles(rect4(dest)));
        }
        fn image(
            &mut self,
            rgba: &[u8],
            width: usize,
            height: usize,
            dest: PxRect,
            generation: u64,
        ) {
            self.0.push(Op::Image {
                bytes: rgba.len(),
                width,
                height,
                dest: rect4(dest),
                generation,
            });
        }
        fn begin_path(&mut self) {
            self.0.push(Op::Begin);
        }
        fn move_to(&mut self, x: f64, y: f64) {
            self.0.push(Op::Move(q(x), q(y)));
        }
        fn line_to(&mut self, x: f64, y: f64) {
            self.0.push(Op::Line(q(x), q(y)));
        }
        fn close(&mut self) {
            self.0.push(Op::Close);
        }
        fn circle(&mut self, x: f64, y: f64, r: f64) {
            self.0.push(Op::Circle(q(x), q(y), q(r)));
        }
        fn rect(&mut self, x: f64, y: f64, w: f64, h: f64) {
            self.0.push(Op::Rect(q(x), q(y), q(w), q(h)));
        }
        fn stroke(&mut self, stroke: &Stroke) {
            self.0.push(Op::Stroke(Stroke {
                width: q(stroke.width),
                dash: stroke.dash.map(|[a, b]| [q(a), q(b)]),
                ..*stroke
            }));
        }
        fn fill(&mut self, colour: Rgba) {
            self.0.push(Op::Fill(colour));
        }
        fn text(&mut self, x: f64, y: f64, text: &str, size: f64, colour: Rgba, align: Align) {
            self.0.push(Op::Text(
                q(x),
                q(y),
                text.to_string(),
                q(size),
                colour,
                align,
            ));
        }
    }

    /// 10 px a metre on a 640 × 440 px surface, the 60 × 40 m world's
    /// top-left corner at pixel (20, 20): no coordinate is its own image.
    fn camera() -> Camera {
        Camera {
            scale: 10.0,
            top_left: DVec2::new(-2.0, 42.0),
            width: 640.0,
            height: 440.0,
            world: DVec2::new(60.0, 40.0),
        }
    }

    /// Where [`camera`] puts world point (`x`, `y`), worked from its definition.
    fn px(x: f64, y: f64) -> (f64, f64) {
        (q((x + 2.0) * 10.0), q((42.0 - y) * 10.0))
    }

    fn seg(a: (f64, f64), b: (f64, f64)) -> [Op; 2] {
        [Op::Move(a.0, a.1), Op::Line(b.0, b.1)]
    }

    /// An arrow's three segments: the shaft to `tip`, then the head's two
    /// barbs (left of the shaft first, as the painter receives them).
    fn arrow_ops(from: (f64, f64), tip: (f64, f64), barbs: [(f64, f64); 2]) -> Vec<Op> {
        [seg(from, tip), seg(tip, barbs[0]), seg(tip, barbs[1])].concat()
    }

    /// What every frame starts with: the paper, then the obstacles over the world.
    fn frame() -> Vec<Op> {
        vec![
            Op::Clear(style::PAPER),
            Op::Obstacles([20.0, 20.0, 600.0, 400.0]),
        ]
    }

    /// A view of `bodies` (kind, centre), radius 0.625 m (6.25 px), each
    /// control and attraction point on its centre: no group, no repulsion,
    /// no link, no ray.
    fn view(bodies: &[(BodyKind, [f32; 2])]) -> View {
        let mut v = View {
            radius: 0.625,
            ..View::default()
        };
        for &(kind, c) in bodies {
            v.center.extend(c);
            v.control.extend(c);
            v.cap.extend(c);
            v.heading.push(0.0);
            v.body_kind.push(kind as u32);
            v.group.push(0);
            v.repulsion.extend([0.0, 0.0]);
            v.tracking.push(0);
        }
        v
    }

    fn scene(view: &View, layers: u32) -> Scene<'_> {
        Scene {
            view,
            camera: camera(),
            layers,
            trails: None,
            goal: None,
            groups: &[],
            inspection: None,
            field: None,
            drag_target: None,
            ui_scale: 1.0,
        }
    }

    fn drawn(scene: &Scene<'_>) -> Vec<Op> {
        let mut r = Recorder::default();
        draw(&mut r, scene);
        r.ops()
    }

    /// What layer `bit` adds between the obstacles and the bodies: the frame
    /// drawn with it, less the same frame drawn without any layer.
    fn layer(scene: &Scene<'_>, bit: u32) -> Vec<Op> {
        let with = drawn(&Scene {
            layers: bit,
            ..*scene
        });
        let without = drawn(&Scene {
            layers: 0,
            ..*scene
        });
        let tail = without.len() - 2;
        assert_eq!(with[..2], without[..2], "the frame's start");
        assert_eq!(with[with.len() - tail..], without[2..], "the bodies, last");
        with[2..with.len() - tail].to_vec()
    }

    const LEADER_AT: [f32; 2] = [10.0, 20.0];

    /// The leader at [`LEADER_AT`] (pixel (120, 220)) as the last thing
    /// drawn: a red disc outlined in ink.
    fn leader_ops() -> [Op; 4] {
        leader_drawn_as(style::LEADER, Stroke::solid(style::INK, 1.0))
    }

    fn leader_drawn_as(fill: Rgba, outline: Stroke) -> [Op; 4] {
        [
            Op::Begin,
            Op::Circle(120.0, 220.0, 7.1875),
            Op::Fill(fill),
            Op::Stroke(outline),
        ]
    }

    #[test]
    fn an_empty_view_is_the_paper_and_the_obstacles() {
        let v = view(&[]);
        assert_eq!(drawn(&scene(&v, 0)), frame());
        // Every layer but the scale bar on, nothing to show: only the rays'
        // and the repulsion's paths are stroked, empty.
        let all = drawn(&scene(&v, layer::ALL & !layer::SCALE_BAR));
        let empty = |colour, width| [Op::Begin, Op::Stroke(Stroke::solid(colour, width))];
        let expected = [
            frame(),
            empty(style::RAY, 1.0).to_vec(),
            empty(style::RAY_HIT, 1.0).to_vec(),
            empty(style::REPULSION, 2.0).to_vec(),
        ]
        .concat();
        assert_eq!(all, expected);
    }

    #[test]
    fn bodies_are_filled_by_kind_and_group_and_the_leader_comes_last() {
        let mut v = view(&[
            (BodyKind::Leader, LEADER_AT),
            (BodyKind::Holonomic, [20.0, 20.0]),
            (BodyKind::Holonomic, [30.0, 10.0]),
            (BodyKind::Differential, [40.0, 30.0]),
        ]);
        v.group = vec![0, 0, 1, 1];
        v.heading[3] = core::f32::consts::FRAC_PI_2;
        v.control[6] = 40.5;
        let group = Rgba::rgb(1, 2, 3);
        let outline = Op::Stroke(Stroke::solid(style::INK, 1.0));
        let expected = [
            frame(),
            vec![
                Op::Begin,
                Op::Circle(220.0, 220.0, 6.25),
                Op::Fill(style::ROBOT),
                outline.clone(),
                // A differential robot in a group is still drawn as differential.
                Op::Begin,
                Op::Circle(420.0, 120.0, 6.25),
                Op::Fill(style::DIFFERENTIAL),
                outline.clone(),
                Op::Begin,
                Op::Circle(320.0, 320.0, 6.25),
                Op::Fill(group),
                outline.clone(),
                // Heading north: the tick points up the screen, 1.6 r long.
                Op::Begin,
                Op::Move(420.0, 120.0),
                Op::Line(420.0, 110.0),
                Op::Stroke(Stroke::solid(style::INK, q(6.25 / 3.0))),
                // The holonomic point, half a metre ahead.
                Op::Begin,
                Op::Circle(425.0, 120.0, q(6.25 / 3.0)),
                Op::Fill(style::ATTRACTION),
            ],
            leader_ops().to_vec(),
        ]
        .concat();
        let groups = [group];
        let mut s = scene(&v, 0);
        s.groups = &groups;
        assert_eq!(drawn(&s), expected);
        // A virtual leader is a ring, not a disc.
        let mut ring = v.clone();
        ring.body_kind[0] = BodyKind::VirtualLeader as u32;
        let ops = drawn(&Scene { view: &ring, ..s });
        assert_eq!(
            ops[ops.len() - 4..],
            leader_drawn_as(style::PAPER, Stroke::solid(style::LEADER, 2.0))
        );
    }

    #[test]
    fn small_bodies_are_squares_without_outlines_and_three_pixels_is_not_small() {
        let mut v = view(&[
            (BodyKind::Leader, LEADER_AT),
            (BodyKind::Holonomic, [20.0, 20.0]),
            (BodyKind::Differential, [40.0, 30.0]),
        ]);
        v.radius = 0.125; // 1.25 px, drawn at the 2 px minimum
        v.heading[2] = core::f32::consts::FRAC_PI_2;
        v.control[4] = 40.5;
        let expected = [
            frame(),
            vec![
                Op::Begin,
                Op::Rect(218.0, 218.0, 4.0, 4.0),
                Op::Fill(style::ROBOT),
                Op::Begin,
                Op::Rect(418.0, 118.0, 4.0, 4.0),
                Op::Fill(style::DIFFERENTIAL),
                // The tick at its 5 px minimum, its width at the 1 px minimum;
                // no holonomic point.
                Op::Begin,
                Op::Move(420.0, 120.0),
                Op::Line(420.0, 115.0),
                Op::Stroke(Stroke::solid(style::INK, 1.0)),
                Op::Begin,
                Op::Circle(120.0, 220.0, 3.0),
                Op::Fill(style::LEADER),
                Op::Stroke(Stroke::solid(style::INK, 1.0)),
            ],
        ]
        .concat();
        assert_eq!(drawn(&scene(&v, 0)), expected);
        // 2.5 px: a square 5 px wide.
        v.radius = 0.25;
        assert!(drawn(&scene(&v, 0)).contains(&Op::Rect(217.5, 217.5, 5.0, 5.0)));
        // At 12 px a metre a 0.25 m body is exactly SMALL_BODY_PX: a disc.
        let mut s = scene(&v, 0);
        s.camera.scale = 12.0;
        let ops = drawn(&s);
        assert!(!ops.iter().any(|o| matches!(o, Op::Rect(..))), "{ops:?}");
        assert!(ops.contains(&Op::Circle(264.0, 264.0, 3.0)), "{ops:?}");
    }

    #[test]
    fn links_are_drawn_by_class_and_state_and_tracking_links_end_at_the_attraction_point() {
        let mut v = view(&[
            (BodyKind::Leader, LEADER_AT),
            (BodyKind::Holonomic, [20.0, 20.0]),
            (BodyKind::Holonomic, [21.0, 10.0]),
            (BodyKind::Holonomic, [30.0, 30.0]),
        ]);
        v.tracking[3] = 1;
        v.cap[6..8].copy_from_slice(&[25.0, 27.0]);
        let (active, broken, out) = (
            LinkState::Active as u32,
            LinkState::Broken as u32,
            LinkState::OutOfRange as u32,
        );
        // (a, b, class, state)
        let links = [
            (1, 0, 0, active),
            (1, 2, 1, active),
            (2, 1, 1, broken),
            (3, 0, 0, active), // robot 3 tracks: to its attraction point
            (2, 0, 0, out),
            (1, 3, 2, active),
            (3, 1, 3, broken),
            (3, 2, 1, active), // tracking, but not a leader link
        ];
        for (a, b, class, state) in links {
            v.link_ends.extend([a, b]);
            v.link_class.push(class);
            v.link_state.push(state);
        }
        let (r0, r1, r2, r3, cap) = (
            (120.0, 220.0),
            (220.0, 220.0),
            (230.0, 320.0),
            (320.0, 120.0),
            (270.0, 150.0),
        );
        // Robot 2 off robot 1's column and the CAP off the diagonal: a y
        // read from the next x's slot shows.
        assert_eq!(r0, px(10.0, 20.0));
        // Eight links: the 0.8 opacity cap, 204 of 255; 6.25 px bodies: a
        // quarter of that wide.
        let w = 1.5625;
        let solid = |c: [u8; 3], a: u8| Op::Stroke(Stroke::solid(Rgba([c[0], c[1], c[2], a]), w));
        let dashed = |c: [u8; 3], a: u8| Op::Stroke(Stroke::dashed(Rgba([c[0], c[1], c[2], a]), w));
        let (blue, red, purple, yellow) =
            ([30, 60, 220], [220, 20, 20], [160, 0, 120], [235, 190, 0]);
        let expected = [
            vec![Op::Begin],
            seg(r1, r2).to_vec(),
            seg(r3, r2).to_vec(),
            vec![solid(blue, 204), Op::Begin],
            seg(r2, r1).to_vec(),
            vec![dashed(blue, 204), Op::Begin],
            seg(r1, r0).to_vec(),
            vec![solid(red, 204), Op::Begin],
            seg(r1, r3).to_vec(),
            vec![solid(purple, 204), Op::Begin],
            seg(r3, r1).to_vec(),
            vec![dashed(purple, 204), Op::Begin],
            seg(r3, cap).to_vec(),
            vec![solid(yellow, 242)],
        ]
        .concat();
        assert_eq!(layer(&scene(&v, 0), layer::LINKS), expected);
    }

    #[test]
    fn rays_are_two_paths_those_that_saw_nothing_and_those_that_hit() {
        let mut v = view(&[]);
        v.ray_segment = vec![
            20.0, 20.0, 22.0, 20.0, 20.0, 20.0, 20.0, 21.0, 20.0, 20.0, 18.0, 20.0,
        ];
        v.ray_hit = vec![0, 1, 0];
        let c = px(20.0, 20.0);
        let expected = [
            vec![Op::Begin],
            seg(c, px(22.0, 20.0)).to_vec(),
            seg(c, px(18.0, 20.0)).to_vec(),
            vec![Op::Stroke(Stroke::solid(style::RAY, 1.0)), Op::Begin],
            seg(c, px(20.0, 21.0)).to_vec(),
            vec![Op::Stroke(Stroke::solid(style::RAY_HIT, 1.0))],
        ]
        .concat();
        assert_eq!(drawn(&scene(&v, layer::RAYS)), [frame(), expected].concat());
    }

    #[test]
    fn repulsion_is_drawn_at_0_4_m_a_newton_up_to_4_m() {
        let mut v = view(&[
            (BodyKind::Leader, LEADER_AT),
            (BodyKind::Holonomic, [20.0, 20.0]),
            (BodyKind::Holonomic, [20.0, 10.0]),
            (BodyKind::Holonomic, [30.0, 30.0]),
            (BodyKind::Holonomic, [30.0, 20.0]),
        ]);
        // Robot 4's push is an f32 pair (0x1.c1392ep-21, 0x1.25fcd8p-21)
        // whose length in f64 is exactly the threshold, 10⁻⁶ N.
        let (tx, ty) = (f32::from_bits(0x3560_9c97), f32::from_bits(0x3512_fe6c));
        assert_eq!(DVec2::new(f64::from(tx), f64::from(ty)).length(), 1e-6);
        v.repulsion = vec![0.0, -1.0, 3.0, 4.0, 30.0, 40.0, 1e-7, 0.0, tx, ty];
        let expected = [
            vec![Op::Begin],
            seg(px(10.0, 20.0), px(10.0, 19.6)).to_vec(),
            // 5 N: 2 m along it.
            seg(px(20.0, 20.0), px(21.2, 21.6)).to_vec(),
            // 50 N: capped at 4 m.
            seg(px(20.0, 10.0), px(22.4, 13.2)).to_vec(),
            // Robots 3 and 4 are pushed too weakly to draw: at most 10⁻⁶ N.
            vec![Op::Stroke(Stroke::solid(style::REPULSION, 2.0))],
        ]
        .concat();
        assert_eq!(layer(&scene(&v, 0), layer::REPULSION), expected);
    }

    #[test]
    fn trails_and_the_track_log_are_polylines_and_an_empty_log_draws_nothing() {
        let mut v = view(&[]);
        let trails = vec![
            vec![[10.0, 20.0], [11.0, 20.0], [12.0, 21.0]],
            vec![[20.0, 20.0], [20.0, 19.0]],
        ];
        let mut s = scene(&v, layer::TRAILS);
        s.trails = Some(&trails);
        let expected = [
            Op::Begin,
            Op::Move(120.0, 220.0),
            Op::Line(130.0, 220.0),
            Op::Line(140.0, 210.0),
            Op::Stroke(Stroke::solid(style::LEADER_TRAIL, 1.0)),
            Op::Begin,
            Op::Move(220.0, 220.0),
            Op::Line(220.0, 230.0),
            Op::Stroke(Stroke::solid(style::TRAIL, 1.0)),
        ];
        assert_eq!(drawn(&s), [frame(), expected.to_vec()].concat());
        assert_eq!(drawn(&scene(&v, layer::TRACK_LOG)), frame(), "no log yet");
        v.track = vec![10.0, 20.0, 15.0, 25.0, 20.0, 20.0];
        let expected = [
            Op::Begin,
            Op::Move(120.0, 220.0),
            Op::Line(170.0, 170.0),
            Op::Line(220.0, 220.0),
            Op::Stroke(Stroke::dashed(style::TRACK_LOG, 1.5)),
        ];
        assert_eq!(
            drawn(&scene(&v, layer::TRACK_LOG)),
            [frame(), expected.to_vec()].concat()
        );
    }

    #[test]
    fn the_goal_and_the_drag_target_are_drawn_whatever_the_layers() {
        let v = view(&[]);
        let mut s = scene(&v, 0);
        s.goal = Some((DVec2::new(30.0, 20.0), 2.0));
        s.drag_target = Some(DVec2::new(30.0, 20.0));
        let expected = [
            frame(),
            vec![
                Op::Begin,
                Op::Circle(320.0, 220.0, 20.0),
                Op::Stroke(Stroke::dashed(style::GOAL, 2.0)),
                // A ring of 7 px and four ticks from 3 to 11 px off its centre.
                Op::Begin,
                Op::Circle(320.0, 220.0, 7.0),
            ],
            seg((309.0, 220.0), (317.0, 220.0)).to_vec(),
            seg((323.0, 220.0), (331.0, 220.0)).to_vec(),
            seg((320.0, 209.0), (320.0, 217.0)).to_vec(),
            seg((320.0, 223.0), (320.0, 231.0)).to_vec(),
            vec![Op::Stroke(Stroke::solid(style::SELECTION, 2.0))],
        ]
        .concat();
        assert_eq!(drawn(&s), expected);
    }

    /// A 7 × 7 force field of 0.75 m cells (7.5 px): arrows every fourth
    /// cell (30 px), from the third; pushes at three of the four sampled
    /// cells and at one cell between them, which is not drawn.
    fn force_field(f_max: f64) -> FieldLayer {
        let mut force = vec![DVec2::ZERO; 49];
        force[2 * 7 + 2] = DVec2::new(4.0, 0.0);
        force[2 * 7 + 6] = DVec2::new(0.0, 1.0);
        force[6 * 7 + 2] = DVec2::new(100.0, 0.0);
        force[7 + 4] = DVec2::new(0.0, 3.0);
        FieldLayer {
            field: Field {
                cols: 7,
                rows: 7,
                min: DVec2::ZERO,
                cell: 0.75,
                potential: vec![0.0; 49],
                force,
                f_max,
            },
            ..FieldLayer::default()
        }
    }

    #[test]
    fn force_arrows_grow_with_the_square_root_of_the_force_up_to_f_max() {
        let v = view(&[]);
        let field = force_field(4.0);
        let mut s = scene(&v, layer::FORCES);
        s.field = Some(&field);
        // Cell (2, 2) at (1.875, 1.875) m: f_max, 0.8 of the spacing (24 px),
        // its head a quarter of that.
        let a = arrow_ops(
            (38.75, 401.25),
            (62.75, 401.25),
            [(56.75, 404.25), (56.75, 398.25)],
        );
        // Cell (6, 2): a quarter of f_max, half as long, pointing up the screen.
        let b = arrow_ops(
            (68.75, 401.25),
            (68.75, 389.25),
            [(70.25, 392.25), (67.25, 392.25)],
        );
        // Cell (2, 6): 25 f_max, drawn as f_max.
        let c = arrow_ops(
            (38.75, 371.25),
            (62.75, 371.25),
            [(56.75, 374.25), (56.75, 368.25)],
        );
        let expected = [
            frame(),
            vec![Op::Begin],
            a,
            b,
            c,
            vec![Op::Stroke(Stroke::solid(style::FIELD_ARROW, 1.2))],
        ]
        .concat();
        assert_eq!(drawn(&s), expected);
        for f_max in [f64::NAN, 0.0, -1.0] {
            let field = force_field(f_max);
            let s = Scene {
                field: Some(&field),
                ..s
            };
            assert_eq!(drawn(&s), frame(), "no arrows for f_max = {f_max}");
        }
    }

    #[test]
    fn the_potential_is_an_image_under_the_obstacles_with_its_contours() {
        let v = view(&[]);
        let field = FieldLayer {
            field: Field {
                cols: 3,
                rows: 2,
                min: DVec2::new(1.0, 2.0),
                cell: 2.0,
                potential: vec![0.0; 6],
                force: vec![DVec2::ZERO; 6],
                f_max: 1.0,
            },
            rgba: vec![0; 24],
            contours: vec![[1.0, 2.0, 3.0, 4.0], [5.0, 6.0, 7.0, 8.0]],
            generation: 7,
        };
        let mut s = scene(&v, layer::POTENTIAL);
        s.field = Some(&field);
        let expected = [
            vec![
                Op::Clear(style::PAPER),
                // 6 × 4 m from (1, 2) m: its top-left corner is (1, 6) m.
                Op::Image {
                    bytes: 24,
                    width: 3,
                    height: 2,
                    dest: [30.0, 360.0, 60.0, 40.0],
                    generation: 7,
                },
                Op::Begin,
            ],
            seg(px(1.0, 2.0), px(3.0, 4.0)).to_vec(),
            seg(px(5.0, 6.0), px(7.0, 8.0)).to_vec(),
            vec![
                Op::Stroke(Stroke::solid(style::CONTOUR, 1.0)),
                Op::Obstacles([20.0, 20.0, 600.0, 400.0]),
            ],
        ]
        .concat();
        assert_eq!(drawn(&s), expected);
        // Without contours, the image alone.
        let bare = FieldLayer {
            contours: Vec::new(),
            ..field.clone()
        };
        s.field = Some(&bare);
        assert_eq!(
            drawn(&s)[..3],
            [expected[0].clone(), expected[1].clone(), frame()[1].clone()]
        );
    }

    #[test]
    fn a_field_layer_holds_its_colours_and_contours() {
        let field = Field {
            cols: 3,
            rows: 3,
            min: DVec2::ZERO,
            cell: 1.0,
            potential: (0..9).map(f64::from).collect(),
            force: vec![DVec2::ZERO; 9],
            f_max: 1.0,
        };
        let l = FieldLayer::new(field.clone(), 5);
        assert_eq!(l.generation, 5);
        assert_eq!(l.rgba, field_image(&field));
        assert_eq!(l.rgba.len(), 36);
        assert!(!l.contours.is_empty());
        assert_eq!(l.contours, field.contours(CONTOUR_LEVELS));
        assert_eq!(l.field, field);
    }

    #[test]
    fn the_goal_and_the_group_colours_come_from_the_config() {
        use crate::base::config::{Config, GoalConfig, HierarchyConfig};
        let mut config = Config::default();
        assert_eq!(goal_of(&config), None);
        assert!(group_colours(&config).is_empty());
        config.goal = Some(GoalConfig {
            center: [3.0, 4.0],
            radius: 2.5,
        });
        config.hierarchy = Some(HierarchyConfig {
            groups: vec!["#010203".into(), "#ff8000".into()],
            ..HierarchyConfig::default()
        });
        assert_eq!(goal_of(&config), Some((DVec2::new(3.0, 4.0), 2.5)));
        assert_eq!(
            group_colours(&config),
            [Rgba::rgb(1, 2, 3), Rgba::rgb(255, 128, 0)]
        );
    }

    #[test]
    fn the_scale_bar_sits_bottom_left_with_its_length_in_words() {
        let v = view(&[]);
        let mut s = scene(&v, layer::SCALE_BAR);
        // 10 px a metre: 14 m fit in 140 px, so 10 m, 100 px.
        let expected = [
            frame(),
            vec![
                Op::Begin,
                Op::Rect(8.0, 404.0, 108.0, 30.0),
                Op::Fill(style::LABEL_BACKDROP),
                Op::Begin,
            ],
            seg((12.0, 428.0), (112.0, 428.0)).to_vec(),
            seg((12.0, 423.0), (12.0, 428.0)).to_vec(),
            seg((112.0, 423.0), (112.0, 428.0)).to_vec(),
            vec![
                Op::Stroke(Stroke::solid(style::SCALE, 2.0)),
                Op::Text(
                    62.0,
                    420.0,
                    "10 m".into(),
                    12.0,
                    style::SCALE,
                    Align::Centre,
                ),
            ],
        ]
        .concat();
        assert_eq!(drawn(&s), expected);
        let label = |s: &Scene<'_>| match drawn(s).last() {
            Some(Op::Text(_, _, t, ..)) => t.clone(),
            other => panic!("no label: {other:?}"),
        };
        s.camera.scale = 100.0;
        assert_eq!(label(&s), "1 m");
        s.camera.scale = 200.0;
        assert_eq!(label(&s), "50 cm");
        // Two surface pixels a CSS pixel (a phone): words and bar twice as
        // large, in the corner twice as far in — 28 m fit in 280 px, so 20 m.
        s.camera.scale = 10.0;
        s.ui_scale = 2.0;
        let ops = drawn(&s);
        assert!(ops.contains(&Op::Rect(16.0, 368.0, 216.0, 60.0)), "{ops:?}");
        assert_eq!(
            ops.last(),
            Some(&Op::Text(
                124.0,
                400.0,
                "20 m".into(),
                24.0,
                style::SCALE,
                Align::Centre
            ))
        );
    }

    fn inspection() -> Inspection {
        let reading = |dir: DVec2, distance: f64, hit: bool| Reading {
            origin: DVec2::new(20.0, 20.0),
            dir,
            distance,
            hit,
        };
        Inspection {
            robot: 1,
            center: DVec2::new(20.0, 20.0),
            control: DVec2::new(20.5, 20.0),
            speed: 0.0,
            leader_distance: 10.0,
            attraction_point: DVec2::new(25.0, 25.0),
            tracking: false,
            link_class: LinkClass::VehicleLeader,
            attraction: DVec2::new(2.0, 0.0),
            links: vec![LinkForce {
                other: 0,
                force: DVec2::new(0.0, 2.0),
            }],
            dropped_links: 0,
            links_total: DVec2::new(0.0, -1.0),
            repulsion: DVec2::new(-1.0, 0.0),
            dissipation: DVec2::new(10.0, 0.0),
            noise: DVec2::new(0.001, 0.0),
            total: DVec2::new(0.0, 1.0),
            clamped: DVec2::new(0.5, 0.0),
            f_max: 2.0,
            readings: vec![
                reading(DVec2::X, 2.0, false),
                reading(DVec2::Y, 1.5, true),
                reading(-DVec2::X, 3.0, false),
            ],
            clearance: Some(Clearance {
                axis: DVec2::X,
                xi_max: 0.0,
                half_angle: core::f64::consts::FRAC_PI_2,
                to_leader: DVec2::Y,
                leader_clear: false,
            }),
        }
    }

    /// The inspector's drawing of `i` over an empty view, and the clearance
    /// cone's arc (the points between its apex and its close) apart.
    fn inspected(i: &Inspection) -> (Vec<Op>, Vec<(f64, f64)>) {
        inspected_with_radius(i, 0.625)
    }

    /// [`inspected`] with bodies `radius` metres in radius (10 px a metre).
    fn inspected_with_radius(i: &Inspection, radius: f32) -> (Vec<Op>, Vec<(f64, f64)>) {
        let mut v = view(&[]);
        v.radius = radius;
        let mut s = scene(&v, 0);
        s.inspection = Some(i);
        let mut ops = drawn(&s);
        let mut arc = Vec::new();
        if let Some(close) = ops.iter().position(|o| *o == Op::Close) {
            let start = ops[..close]
                .iter()
                .rposition(|o| matches!(o, Op::Move(..)))
                .expect("the cone's apex");
            arc = ops
                .drain(start + 1..close)
                .map(|o| match o {
                    Op::Line(x, y) => (x, y),
                    other => panic!("not a line: {other:?}"),
                })
                .collect();
        }
        (ops, arc)
    }

    #[test]
    fn the_inspector_draws_rays_cone_attraction_point_forces_and_ring() {
        let (ops, arc) = inspected(&inspection());
        let (c, q0) = ((220.0, 220.0), (225.0, 220.0));
        let solid = |colour, width| Op::Stroke(Stroke::solid(colour, width));
        // Forces at 7 px a newton: the largest term, the dissipation's
        // 10 N, is a round 10 N drawn 70 px long. Heads a quarter of the
        // shaft, up to 9 px.
        let expected = [
            frame(),
            vec![Op::Begin],
            seg(c, (240.0, 220.0)).to_vec(),
            seg(c, (190.0, 220.0)).to_vec(),
            vec![solid(Rgba([150, 150, 150, 230]), 1.0), Op::Begin],
            seg(c, (220.0, 205.0)).to_vec(),
            vec![
                solid(style::RAY_HIT, 2.0),
                Op::Begin,
                Op::Move(225.0, 220.0),
                Op::Close,
                Op::Fill(style::CONE),
                solid(style::CONE_EDGE, 1.0),
                Op::Begin,
            ],
            // Not clear: the direction to the leader in red, 1.2 cones long.
            seg(q0, (225.0, 114.4)).to_vec(),
            vec![Op::Stroke(Stroke::dashed(style::BLOCKED, 2.0)), Op::Begin],
            seg(q0, (270.0, 170.0)).to_vec(),
            vec![
                Op::Stroke(Stroke::dashed(style::ATTRACTION, 1.5)),
                Op::Begin,
                Op::Circle(270.0, 170.0, 6.0),
                solid(style::ATTRACTION, 3.0),
                Op::Begin,
            ],
            arrow_ops(q0, (225.0, 206.0), [(226.75, 209.5), (223.25, 209.5)]),
            vec![solid(Rgba([30, 60, 220, 115]), 1.0), Op::Begin],
        ]
        .concat();
        // The terms: first all on a paper halo, then each in its colour.
        let terms = [
            arrow_ops(q0, (239.0, 220.0), [(235.5, 221.75), (235.5, 218.25)]),
            arrow_ops(q0, (225.0, 227.0), [(224.125, 225.25), (225.875, 225.25)]),
            arrow_ops(q0, (218.0, 220.0), [(219.75, 219.125), (219.75, 220.875)]),
            arrow_ops(q0, (295.0, 220.0), [(286.0, 224.5), (286.0, 215.5)]),
            // The noise is under half a pixel: no arrow.
            vec![],
            arrow_ops(q0, (225.0, 213.0), [(225.875, 214.75), (224.125, 214.75)]),
            arrow_ops(
                q0,
                (228.5, 220.0),
                [(227.625, 220.4375), (227.625, 219.5625)],
            ),
        ];
        let colours = [
            solid(style::force::ATTRACTION, 2.5),
            solid(style::force::LINKS, 2.5),
            solid(style::force::REPULSION, 2.5),
            solid(style::force::DISSIPATION, 2.5),
            solid(style::force::NOISE, 2.0),
            solid(style::force::TOTAL, 2.0),
            solid(style::force::CLAMPED, 3.5),
        ];
        let mut expected = expected;
        expected.extend(terms.concat());
        expected.extend([solid(style::PAPER.with_alpha(0.85), 6.0)]);
        for (arrow, colour) in terms.into_iter().zip(colours) {
            expected.push(Op::Begin);
            expected.extend(arrow);
            expected.push(colour);
        }
        expected.extend([
            Op::Begin,
            Op::Circle(220.0, 220.0, 11.25),
            solid(style::SELECTION, 2.5),
        ]);
        assert_eq!(ops, expected);
        // The cone: 33 points 88 px out (a fifth of the 440 px height, under
        // 110), from straight up the screen through the axis to straight down.
        assert_eq!(arc.len(), 33);
        assert_eq!(arc[0], (225.0, 132.0));
        assert_eq!(arc[16], (313.0, 220.0));
        assert_eq!(arc[32], (225.0, 308.0));
        for &(x, y) in &arc {
            assert!((crate::base::math::hypot(x - 225.0, y - 220.0) - 88.0).abs() < 1e-5);
        }
    }

    #[test]
    fn the_arrow_scale_is_round_readable_and_clears_the_body() {
        let mut i = inspection();
        // The largest term is the 10 N dissipation: 70 px for 10 N.
        let at = |i: &Inspection, r| ArrowScale::of(i, r, 1.0);
        assert_eq!(
            at(&i, 6.25),
            ArrowScale {
                newtons: 10.0,
                px: 70.0
            }
        );
        // Round up in 1, 2, 5 steps: the longest arrow is 40-100 % of px.
        for (largest, round) in [
            (0.3, 0.5),
            (1.2, 2.0),
            (2.0, 2.0),
            (4.99, 5.0),
            (5.01, 10.0),
            (0.011, 0.02),
        ] {
            i.dissipation = DVec2::new(largest, 0.0);
            i.attraction = DVec2::ZERO;
            i.links_total = DVec2::ZERO;
            i.repulsion = DVec2::ZERO;
            i.total = DVec2::ZERO;
            i.clamped = DVec2::ZERO;
            let s = at(&i, 6.25);
            assert!(
                (s.newtons - round).abs() < 1e-12,
                "{largest} N rounds to {}",
                s.newtons
            );
            let longest = largest * s.px_per_newton();
            assert!(
                (28.0..=70.0 + 1e-9).contains(&longest),
                "{largest} N: {longest} px"
            );
        }
        // Forces of a hundredth of f_max are as long as forces of f_max: the
        // scale follows the forces, and the panel says what it is.
        i.dissipation = DVec2::new(0.02, 0.0);
        assert!(0.02 * at(&i, 6.25).px_per_newton() >= 28.0);
        // Zoomed in on a 40 px body, the longest arrow still reaches past it.
        for r in [20.0, 40.0, 120.0] {
            let s = at(&i, r);
            assert!(0.4 * s.px > r + 10.0, "{r} px body, {} px arrow", s.px);
        }
        // A phone's canvas of two surface pixels a CSS pixel: twice as long.
        assert_eq!(ArrowScale::of(&i, 6.25, 2.0).px, 140.0);
        // Nothing to show: a newton, not a division by zero.
        let zero = Inspection {
            attraction: DVec2::ZERO,
            links_total: DVec2::ZERO,
            repulsion: DVec2::ZERO,
            dissipation: DVec2::ZERO,
            noise: DVec2::ZERO,
            total: DVec2::ZERO,
            clamped: DVec2::ZERO,
            ..inspection()
        };
        assert_eq!(at(&zero, 6.25).newtons, 1.0);
    }

    #[test]
    fn the_inspector_s_verdict_colour_and_cone_follow_the_clearance() {
        let mut i = inspection();
        let clear = Op::Stroke(Stroke::dashed(style::CLEAR, 2.0));
        assert!(!inspected(&i).0.contains(&clear));
        if let Some(cl) = &mut i.clearance {
            cl.leader_clear = true;
            cl.half_angle = 4.0; // beyond π: the whole circle
        }
        let (ops, arc) = inspected(&i);
        assert!(ops.contains(&clear));
        assert_eq!(arc[0], (137.0, 220.0));
        assert_eq!(arc[32], (137.0, 220.0));
        i.clearance = None;
        let (ops, arc) = inspected(&i);
        assert!(arc.is_empty() && !ops.contains(&Op::Close));
        // An arrow of exactly half a pixel is not drawn either: bodies of
        // 20 px make the round 10 N 80 px long, 8 px a newton.
        i.noise = DVec2::new(0.0625, 0.0);
        let noise = Op::Stroke(Stroke::solid(style::force::NOISE, 2.0));
        let ops = inspected_with_radius(&i, 2.0).0;
        let at = ops
            .iter()
            .position(|o| *o == noise)
            .expect("the noise path");
        assert_eq!(ops[at - 1], Op::Begin, "{ops:?}");
    }

    #[test]
    fn every_layer_stays_off_unless_its_bit_is_set() {
        let mut v = view(&[
            (BodyKind::Leader, LEADER_AT),
            (BodyKind::Holonomic, [20.0, 20.0]),
        ]);
        v.repulsion = vec![0.0, 0.0, 3.0, 4.0];
        v.link_ends = vec![1, 0];
        v.link_class = vec![0];
        v.link_state = vec![LinkState::Active as u32];
        v.ray_segment = vec![20.0, 20.0, 22.0, 20.0];
        v.ray_hit = vec![1];
        v.track = vec![10.0, 20.0, 15.0, 25.0];
        let trails = vec![vec![[10.0, 20.0], [11.0, 20.0]]];
        let field = force_field(4.0);
        let mut s = scene(&v, 0);
        s.trails = Some(&trails);
        s.field = Some(&field);
        let bodies = [
            vec![
                Op::Begin,
                Op::Circle(220.0, 220.0, 6.25),
                Op::Fill(style::ROBOT),
                Op::Stroke(Stroke::solid(style::INK, 1.0)),
            ],
            leader_ops().to_vec(),
        ]
        .concat();
        // The field has no colours (an empty image) but is drawn as one when on.
        assert_eq!(drawn(&s), [frame(), bodies.clone()].concat());
        let bits = [
            layer::LINKS,
            layer::RAYS,
            layer::REPULSION,
            layer::TRAILS,
            layer::TRACK_LOG,
            layer::POTENTIAL,
            layer::FORCES,
            layer::SCALE_BAR,
        ];
        let mut sizes = Vec::new();
        for bit in bits {
            let ops = drawn(&Scene { layers: bit, ..s });
            assert!(
                ops.len() > frame().len() + bodies.len(),
                "layer {bit} draws"
            );
            sizes.push(ops.len());
        }
        let all = drawn(&Scene {
            layers: layer::ALL,
            ..s
        });
        let base = frame().len() + bodies.len();
        assert_eq!(
            all.len() - base,
            sizes.iter().map(|n| n - base).sum::<usize>(),
            "all the layers are each layer once"
        );
    }

    #[test]
    fn colours_flip_rows_to_image_order_and_map_the_range_to_zero_one() {
        let f = Field {
            cols: 2,
            rows: 3,
            potential: vec![1.0, 2.0, 3.0, f64::NAN, 5.0, 6.0],
            ..Field::default()
        };
        // Range: 1 to the 90th percentile of [1, 2, 3, 5, 6], index 3: 5.
        assert_eq!(f.range(), Some((1.0, 5.0)));
        let rgba = field_image(&f);
        for r in 0..3 {
            for c in 0..2 {
                let v = f.potential[r * 2 + c];
                // Image rows run from the top: the field's row r is image row 2 − r.
                let at = ((2 - r) * 2 + c) * 4;
                let want = if v.is_nan() {
                    [0; 4]
                } else {
                    style::field_colour((v - 1.0) / 4.0).0
                };
                assert_eq!(rgba[at..at + 4], want, "sample ({c}, {r}) = {v}");
            }
        }
    }
}
