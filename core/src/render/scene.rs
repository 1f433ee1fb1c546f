//! What a frame shows and in which order — field, obstacles, goal, trails,
//! track log, rays, links, repulsion, force arrows, bodies, the inspected
//! robot, the drag target, the scale bar — each layer one path per style, in
//! the colours of [`super::style`], through any [`Painter`].

use alloc::vec::Vec;
use glam::DVec2;

use super::camera::Camera;
use super::style::{self, Rgba, Stroke};
use super::{layer, Align, Painter, PxRect};
use crate::field::Field;
use crate::formation::LinkClass;
use crate::inspect::Inspection;
use crate::view::{BodyKind, LinkState, View};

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

/// Contour levels drawn over the potential.
pub const CONTOUR_LEVELS: usize = 8;

impl FieldLayer {
    /// The drawable form of `field`.
    #[must_use]
    pub fn new(field: Field, generation: u64) -> Self {
        Self {
            rgba: field.colours(),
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
}

/// The goal circle of `config` (centre, radius in metres), for [`Scene::goal`].
#[must_use]
pub fn goal_of(config: &crate::config::Config) -> Option<(DVec2, f64)> {
    config
        .goal
        .as_ref()
        .map(|g| (DVec2::new(g.center[0], g.center[1]), g.radius))
}

/// The colours of `config`'s hierarchy groups, for [`Scene::groups`].
#[must_use]
pub fn group_colours(config: &crate::config::Config) -> Vec<Rgba> {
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
/// Pixels of arrow per f_max of force in the inspector.
pub const ARROW_PX_PER_FMAX: f64 = 70.0;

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
        draw_inspection(p, cam, i, radius_px);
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
        draw_scale_bar(p, cam);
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
        p.stroke(&Stroke::solid(Rgba([255, 255, 255, 170]), 1.0));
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
    let stride = (crate::math::ceil(28.0 / cell_px) as usize).max(1);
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
            let shown = 0.8 * spacing * crate::math::sqrt(len.min(field.f_max) / field.f_max);
            arrow(p, cam.to_px(field.point(c, r)), px_vector(f / len) * shown);
        }
    }
    p.stroke(&Stroke::solid(Rgba([20, 20, 20, 200]), 1.2));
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
        let u = DVec2::new(crate::math::cos(h), -crate::math::sin(h));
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

fn draw_inspection(p: &mut dyn Painter, cam: &Camera, i: &Inspection, radius_px: f64) {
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
        let base = crate::math::atan2(axis.y, axis.x);
        let half = cl.half_angle.min(core::f64::consts::PI);
        p.begin_path();
        p.move_to(q.x, q.y);
        let steps = 32;
        for k in 0..=steps {
            let a = base - half + 2.0 * half * f64::from(k) / f64::from(steps);
            p.line_to(
                q.x + cone_px * crate::math::cos(a),
                q.y + cone_px * crate::math::sin(a),
            );
        }
        p.close();
        p.fill(Rgba([20, 170, 40, 40]));
        p.stroke(&Stroke::solid(Rgba([20, 140, 40, 160]), 1.0));
        let verdict = if cl.leader_clear {
            Rgba::rgb(20, 150, 40)
        } else {
            Rgba::rgb(200, 30, 30)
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
    // Forces as arrows from the control point, all on one scale.
    let scale = ARROW_PX_PER_FMAX / i.f_max.max(1e-9);
    let shown = |f: DVec2| {
        let v = px_vector(f) * scale;
        let cap = 3.0 * ARROW_PX_PER_FMAX;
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
    let mut unit = libm::pow(10.0, libm::floor(libm::log10(target)));
    for m in [5.0, 2.0, 1.0] {
        if m * unit <= target {
            unit *= m;
            return unit;
        }
    }
    unit
}

fn draw_scale_bar(p: &mut dyn Painter, cam: &Camera) {
    let metres = scale_bar_metres(cam.scale, 140.0);
    let len = metres * cam.scale;
    let (x, y) = (12.0, cam.height - 12.0);
    p.begin_path();
    p.rect(x - 4.0, y - 24.0, len + 8.0, 30.0);
    p.fill(Rgba([255, 255, 255, 200]));
    p.begin_path();
    segment(p, DVec2::new(x, y), DVec2::new(x + len, y));
    segment(p, DVec2::new(x, y - 5.0), DVec2::new(x, y));
    segment(p, DVec2::new(x + len, y - 5.0), DVec2::new(x + len, y));
    p.stroke(&Stroke::solid(style::SCALE, 2.0));
    let label = if metres >= 1.0 {
        alloc::format!("{metres} m")
    } else {
        alloc::format!("{} cm", metres * 100.0)
    };
    p.text(
        x + len / 2.0,
        y - 8.0,
        &label,
        12.0,
        style::SCALE,
        Align::Centre,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_bar_is_a_round_length_that_fits() {
        assert_eq!(scale_bar_metres(10.0, 140.0), 10.0);
        assert_eq!(scale_bar_metres(20.0, 140.0), 5.0);
        assert_eq!(scale_bar_metres(60.0, 140.0), 2.0);
        assert_eq!(scale_bar_metres(100.0, 140.0), 1.0);
        assert!((scale_bar_metres(1000.0, 140.0) - 0.1).abs() < 1e-12);
        assert_eq!(scale_bar_metres(0.0, 140.0), 1.0);
    }
}
