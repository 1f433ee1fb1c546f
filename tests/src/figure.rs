//! Figures as PNG in the page's own style: the core's renderer
//! (`formica_core::render`) decides what is drawn and in which colours;
//! this file is its `tiny-skia` backend, an anti-aliased rasteriser over a
//! pixmap. Labels (the scale bar's) are drawn in a small built-in pixel font
//! of the few characters they use.

use formica_core::grid::ObstacleGrid;
use formica_core::render::scene::{self, Scene};
use formica_core::render::{layer, Align, Camera, Painter, PxRect, Rgba, Stroke};
use formica_core::sim::Simulation;
use formica_core::view::View;
use tiny_skia::{
    FillRule, FilterQuality, IntSize, LineCap, LineJoin, Paint, PathBuilder, Pixmap, PixmapPaint,
    StrokeDash, Transform,
};

use crate::runner::Trajectory;

/// What to draw besides the world, the robots, their tracks and links.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FigureOptions {
    /// Sensor rays of every body.
    pub rays: bool,
}

/// Figure pixels per bitmap pixel: the long side near 1200 pixels.
fn zoom(width: u32, height: u32) -> f64 {
    (1200.0 / f64::from(width.max(height).max(1))).clamp(1.0, 16.0)
}

/// A premultiplied pixmap of straight RGBA pixels.
fn pixmap_of(rgba: &[u8], width: u32, height: u32) -> Option<Pixmap> {
    let mut data = Vec::with_capacity(rgba.len());
    for p in rgba.chunks_exact(4) {
        let c = tiny_skia::ColorU8::from_rgba(p[0], p[1], p[2], p[3]).premultiply();
        data.extend_from_slice(&[c.red(), c.green(), c.blue(), c.alpha()]);
    }
    Pixmap::from_vec(data, IntSize::from_wh(width, height)?)
}

/// The obstacle pixels as an image: black, transparent elsewhere.
fn obstacle_pixmap(grid: &ObstacleGrid) -> Option<Pixmap> {
    let rgba: Vec<u8> = grid
        .cells()
        .iter()
        .flat_map(|&o| if o { [0, 0, 0, 255] } else { [0, 0, 0, 0] })
        .collect();
    pixmap_of(&rgba, grid.width(), grid.height())
}

fn colour(c: Rgba) -> tiny_skia::Color {
    let [r, g, b, a] = c.0;
    tiny_skia::Color::from_rgba8(r, g, b, a)
}

fn paint(c: Rgba) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(colour(c));
    p.anti_alias = true;
    p
}

/// The `tiny-skia` [`Painter`].
struct SkiaPainter {
    pixmap: Pixmap,
    obstacles: Option<Pixmap>,
    path: PathBuilder,
}

impl SkiaPainter {
    fn draw_scaled(&mut self, image: &Pixmap, dest: PxRect, quality: FilterQuality) {
        #[expect(clippy::cast_possible_truncation, reason = "pixel geometry in f32")]
        let t = Transform::from_row(
            (dest.w / f64::from(image.width())) as f32,
            0.0,
            0.0,
            (dest.h / f64::from(image.height())) as f32,
            dest.x as f32,
            dest.y as f32,
        );
        let p = PixmapPaint {
            quality,
            ..PixmapPaint::default()
        };
        self.pixmap.draw_pixmap(0, 0, image.as_ref(), &p, t, None);
    }
}

#[expect(clippy::cast_possible_truncation, reason = "tiny-skia draws in f32")]
impl Painter for SkiaPainter {
    fn clear(&mut self, c: Rgba) {
        self.pixmap.fill(colour(c));
    }

    fn obstacles(&mut self, dest: PxRect) {
        if let Some(o) = self.obstacles.take() {
            self.draw_scaled(&o, dest, FilterQuality::Nearest);
            self.obstacles = Some(o);
        }
    }

    fn image(&mut self, rgba: &[u8], width: usize, height: usize, dest: PxRect, _gen: u64) {
        let (Ok(w), Ok(h)) = (u32::try_from(width), u32::try_from(height)) else {
            return;
        };
        if let Some(image) = pixmap_of(rgba, w, h) {
            self.draw_scaled(&image, dest, FilterQuality::Bilinear);
        }
    }

    fn begin_path(&mut self) {
        self.path = PathBuilder::new();
    }

    fn move_to(&mut self, x: f64, y: f64) {
        self.path.move_to(x as f32, y as f32);
    }

    fn line_to(&mut self, x: f64, y: f64) {
        self.path.line_to(x as f32, y as f32);
    }

    fn close(&mut self) {
        self.path.close();
    }

    fn circle(&mut self, x: f64, y: f64, r: f64) {
        self.path.push_circle(x as f32, y as f32, r as f32);
    }

    fn rect(&mut self, x: f64, y: f64, w: f64, h: f64) {
        if let Some(r) = tiny_skia::Rect::from_xywh(x as f32, y as f32, w as f32, h as f32) {
            self.path.push_rect(r);
        }
    }

    fn stroke(&mut self, s: &Stroke) {
        let Some(path) = self.path.clone().finish() else {
            return;
        };
        let stroke = tiny_skia::Stroke {
            width: s.width as f32,
            line_cap: LineCap::Round,
            line_join: LineJoin::Round,
            dash: s
                .dash
                .and_then(|[on, off]| StrokeDash::new(vec![on as f32, off as f32], 0.0)),
            ..tiny_skia::Stroke::default()
        };
        self.pixmap.stroke_path(
            &path,
            &paint(s.colour),
            &stroke,
            Transform::identity(),
            None,
        );
    }

    fn fill(&mut self, c: Rgba) {
        if let Some(path) = self.path.clone().finish() {
            self.pixmap.fill_path(
                &path,
                &paint(c),
                FillRule::Winding,
                Transform::identity(),
                None,
            );
        }
    }

    fn text(&mut self, x: f64, y: f64, text: &str, size: f64, c: Rgba, align: Align) {
        // Glyphs of 5 × 7 cells, a cell `size / 9` pixels (at least one).
        let cell = (size / 9.0).max(1.0).round();
        #[expect(clippy::cast_precision_loss, reason = "a short label")]
        let width = text.chars().count() as f64 * 6.0 * cell;
        let left = match align {
            Align::Left => x,
            Align::Centre => x - width / 2.0,
        };
        let top = y - 7.0 * cell;
        self.path = PathBuilder::new();
        for (k, ch) in text.chars().enumerate() {
            #[expect(clippy::cast_precision_loss, reason = "a short label")]
            let gx = left + k as f64 * 6.0 * cell;
            for (row, bits) in (0u8..).zip(glyph(ch)) {
                for col in 0u8..5 {
                    if bits & (0b10000 >> col) != 0 {
                        let (cx, cy) = (f64::from(col), f64::from(row));
                        self.rect(gx + cx * cell, top + cy * cell, cell, cell);
                    }
                }
            }
        }
        self.fill(c);
    }
}

/// Rows of a 5 × 7 glyph, the top row first, the leftmost cell the high bit;
/// blank for a character the labels never use.
fn glyph(c: char) -> [u8; 7] {
    match c {
        '0' => [0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e],
        '1' => [0x04, 0x0c, 0x04, 0x04, 0x04, 0x04, 0x0e],
        '2' => [0x0e, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1f],
        '3' => [0x1f, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0e],
        '4' => [0x02, 0x06, 0x0a, 0x12, 0x1f, 0x02, 0x02],
        '5' => [0x1f, 0x10, 0x1e, 0x01, 0x01, 0x11, 0x0e],
        '6' => [0x06, 0x08, 0x10, 0x1e, 0x11, 0x11, 0x0e],
        '7' => [0x1f, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0e, 0x11, 0x11, 0x0e, 0x11, 0x11, 0x0e],
        '9' => [0x0e, 0x11, 0x11, 0x0f, 0x01, 0x02, 0x0c],
        '.' => [0, 0, 0, 0, 0, 0x0c, 0x0c],
        'm' => [0, 0, 0x1a, 0x15, 0x15, 0x15, 0x15],
        'c' => [0, 0, 0x0e, 0x10, 0x10, 0x11, 0x0e],
        _ => [0; 7],
    }
}

/// Draws `sim`'s current state over the tracks of `trajectory`, the long
/// side near 1200 pixels.
#[must_use]
pub fn render(
    sim: &Simulation,
    trajectory: &Trajectory,
    options: FigureOptions,
) -> image::RgbaImage {
    let grid = sim.grid();
    let z = zoom(grid.width(), grid.height());
    // Every frame of the run, skipping sub-pixel steps (the line is the same).
    let min_step = 1.5 / (z / grid.meters_per_pixel());
    #[expect(clippy::cast_possible_truncation, reason = "paths are drawn in f32")]
    let paths: Vec<Vec<[f32; 2]>> = (0..trajectory.bodies)
        .map(|b| {
            let mut path: Vec<[f32; 2]> = Vec::new();
            let mut last: Option<(f64, f64)> = None;
            for (x, y) in trajectory.path(b) {
                if last.is_none_or(|(lx, ly)| (x - lx).hypot(y - ly) >= min_step) {
                    path.push([x as f32, y as f32]);
                    last = Some((x, y));
                }
            }
            path
        })
        .collect();
    let mut layers = layer::LINKS | layer::TRAILS | layer::SCALE_BAR;
    if options.rays {
        layers |= layer::RAYS;
    }
    frame(sim, &paths, z, layers)
}

/// Draws `sim` now over `trails` (leader first) at `z` image pixels per
/// bitmap pixel, with the scene `layers` of `formica_core::render::layer`.
#[must_use]
pub fn frame(sim: &Simulation, trails: &[Vec<[f32; 2]>], z: f64, layers: u32) -> image::RgbaImage {
    let grid = sim.grid();
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "a figure's side is a small positive number of pixels"
    )]
    let (w, h) = (
        (f64::from(grid.width()) * z).round().max(1.0) as u32,
        (f64::from(grid.height()) * z).round().max(1.0) as u32,
    );
    let Some(pixmap) = Pixmap::new(w, h) else {
        return image::RgbaImage::new(w, h);
    };
    let mut painter = SkiaPainter {
        pixmap,
        obstacles: obstacle_pixmap(grid),
        path: PathBuilder::new(),
    };
    let mut view = View::default();
    view.fill(sim);
    let groups = scene::group_colours(sim.config());
    let goal = scene::goal_of(sim.config());
    let scene = Scene {
        view: &view,
        camera: Camera::fit(grid.size(), f64::from(w), f64::from(h)),
        layers,
        trails: Some(trails),
        goal,
        groups: &groups,
        inspection: None,
        field: None,
        drag_target: None,
        ui_scale: 1.0,
    };
    scene::draw(&mut painter, &scene);
    let mut out = Vec::with_capacity(painter.pixmap.data().len());
    for p in painter.pixmap.pixels() {
        let c = p.demultiply();
        out.extend_from_slice(&[c.red(), c.green(), c.blue(), c.alpha()]);
    }
    image::RgbaImage::from_raw(w, h, out).unwrap_or_else(|| image::RgbaImage::new(w, h))
}
