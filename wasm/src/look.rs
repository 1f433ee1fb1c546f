//! How the page looks at the world: the camera (zoom and pan), the selected
//! robot and its inspector readout, the sampled fields, the drag target —
//! and the draw call that hands all of it to the core's renderer through
//! the canvas painter.

use formica_core::bitmap::PixelClass;
use formica_core::cells::CellList;
use formica_core::render::scene::{self, FieldLayer, Scene};
use formica_core::render::style::force;
use formica_core::render::{layer, Camera, Painter, Rgba};
use formica_core::sim::Simulation;
use formica_core::DVec2;
use serde::Serialize;
use wasm_bindgen::prelude::*;
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement};

use crate::draw::{CanvasPainter, FieldImage};
use crate::webgl::GlRenderer;
use crate::{js_err, Formica};

/// The leader moves this far (metres) before the fields are sampled again.
const FIELD_LEADER_STEP: f64 = 0.25;
/// Samples across the visible world.
const FIELD_SAMPLES_ACROSS: f64 = 120.0;
/// A click selects a robot whose edge is within this many pixels.
const PICK_PX: f64 = 8.0;

/// What the fields were sampled for: stale when any of it changes.
#[derive(Clone, Copy, Debug, PartialEq)]
struct FieldKey {
    leader: DVec2,
    visible: (DVec2, DVec2),
    world: u64,
}

/// The page's way of looking at the world.
#[derive(Default)]
pub struct Look {
    /// World to canvas pixels (set at the first draw).
    camera: Option<Camera>,
    /// The inspected robot.
    selected: Option<usize>,
    field: Option<FieldLayer>,
    field_key: Option<FieldKey>,
    field_image: FieldImage,
    /// Changes whenever the world does (obstacles painted, a restart).
    world: u64,
    drag_target: Option<DVec2>,
    /// A body's radius on screen at the last draw, pixels: the inspector's
    /// arrow scale depends on it.
    radius_px: f64,
    /// Canvas pixels per CSS pixel at the last draw.
    ui_scale: f64,
    /// For minimum-separation searches.
    pub cells: CellList,
}

impl Look {
    /// The world changed (painted, restarted): fields are stale.
    pub fn world_changed(&mut self) {
        self.world += 1;
    }

    /// The inspected follower, if one is.
    pub fn inspected(&self) -> Option<usize> {
        self.selected
    }

    /// Forgets a selection the world no longer has.
    pub fn deselect_missing(&mut self, sim: &Simulation) {
        if self.selected.is_some_and(|i| i >= sim.robot_count()) {
            self.selected = None;
        }
    }

    /// The camera for a `width` × `height` canvas over `world`: kept, but
    /// refitted when the canvas or the world changed size (keeping the zoom
    /// and the centre).
    fn camera_for(&mut self, world: DVec2, width: f64, height: f64) -> Camera {
        let fresh = Camera::fit(world, width, height);
        let cam = match self.camera {
            Some(c) if c.width == width && c.height == height && c.world == world => c,
            Some(c) if c.world == world => {
                let (lo, hi) = c.visible();
                let mut n = fresh;
                n.zoom_at(DVec2::new(width, height) / 2.0, c.zoom());
                n.centre_on((lo + hi) / 2.0);
                n
            }
            _ => fresh,
        };
        self.camera = Some(cam);
        cam
    }

    fn field_for(&mut self, sim: &Simulation, cam: &Camera) -> &FieldLayer {
        let key = FieldKey {
            leader: sim.leader().position,
            visible: cam.visible(),
            world: self.world,
        };
        let stale = self.field_key.is_none_or(|k| {
            k.world != key.world
                || k.visible != key.visible
                || (k.leader - key.leader).length() >= FIELD_LEADER_STEP
        });
        if stale || self.field.is_none() {
            let (lo, hi) = key.visible;
            let (lo, hi) = (lo.max(DVec2::ZERO), hi.min(sim.grid().size()));
            let cell = ((hi.x - lo.x) / FIELD_SAMPLES_ACROSS).max(sim.grid().meters_per_pixel());
            let generation = next_generation();
            self.field = Some(FieldLayer::new(sim.field(lo, hi, cell), generation));
            self.field_key = Some(key);
        }
        self.field.get_or_insert_with(FieldLayer::default)
    }
}

/// One force term in the inspector's panel.
#[derive(Serialize)]
struct TermJs {
    name: &'static str,
    colour: String,
    x: f64,
    y: f64,
    magnitude: f64,
}

/// The inspector's panel data.
#[derive(Serialize)]
#[expect(
    clippy::struct_excessive_bools,
    reason = "a plain object for the page: each flag is a separate fact it shows"
)]
#[serde(rename_all = "camelCase")]
struct InspectionJs {
    robot: usize,
    kind: &'static str,
    tracking: bool,
    speed: f64,
    leader_distance: f64,
    f_max: f64,
    clamped: bool,
    terms: Vec<TermJs>,
    links: usize,
    dropped_links: usize,
    repulsion_felt: bool,
    xi_max: f64,
    cone_half_angle_deg: f64,
    leader_clear: bool,
    readings: Vec<(f64, bool)>,
    /// An arrow of `arrow_px` pixels on the world is `arrow_newtons`.
    arrow_newtons: f64,
    arrow_px: f64,
}

fn hex(c: Rgba) -> String {
    let [r, g, b, _] = c.0;
    format!("#{r:02x}{g:02x}{b:02x}")
}

#[wasm_bindgen]
impl Formica {
    /// Zooms the view by `factor` about canvas pixel (`px`, `py`).
    #[wasm_bindgen(js_name = zoomAt)]
    pub fn zoom_at(&mut self, px: f64, py: f64, factor: f64) {
        if let Some(c) = &mut self.look.camera {
            c.zoom_at(DVec2::new(px, py), factor);
        }
    }

    /// Pans the view by (`dx`, `dy`) canvas pixels.
    #[wasm_bindgen(js_name = panBy)]
    pub fn pan_by(&mut self, dx: f64, dy: f64) {
        if let Some(c) = &mut self.look.camera {
            c.pan_px(DVec2::new(dx, dy));
        }
    }

    /// Back to the whole world.
    #[wasm_bindgen(js_name = resetView)]
    pub fn reset_view(&mut self) {
        self.look.camera = None;
    }

    /// How many times closer than the whole world the view is.
    #[must_use]
    pub fn zoom(&self) -> f64 {
        self.look.camera.map_or(1.0, |c| c.zoom())
    }

    /// The world point (metres) at canvas pixel (`px`, `py`): `[x, y]`.
    #[wasm_bindgen(js_name = toWorld)]
    #[must_use]
    pub fn to_world(&self, px: f64, py: f64) -> Vec<f64> {
        let c = self.camera_now();
        let p = c.to_world(DVec2::new(px, py));
        vec![p.x, p.y]
    }

    /// The canvas pixel of world point (`x`, `y`): `[px, py]`.
    #[wasm_bindgen(js_name = toCanvas)]
    #[must_use]
    pub fn to_canvas(&self, x: f64, y: f64) -> Vec<f64> {
        let p = self.camera_now().to_px(DVec2::new(x, y));
        vec![p.x, p.y]
    }

    fn camera_now(&self) -> Camera {
        self.look.camera.unwrap_or_else(|| {
            let size = self.session.sim().grid().size();
            Camera::fit(size, size.x, size.y)
        })
    }

    /// Selects the robot under world point (`x`, `y`) for the inspector, or
    /// none when no robot is there; returns its index or −1.
    #[wasm_bindgen(js_name = selectAt)]
    pub fn select_at(&mut self, x: f64, y: f64) -> i32 {
        let reach = PICK_PX / self.camera_now().scale;
        self.look.selected = self.session.sim().robot_at(DVec2::new(x, y), reach);
        self.selected()
    }

    /// Selects robot `i` (−1 or out of range: none).
    pub fn select(&mut self, i: i32) {
        self.look.selected = usize::try_from(i)
            .ok()
            .filter(|&i| i < self.session.sim().robot_count());
    }

    /// The selected robot, or −1.
    #[must_use]
    pub fn selected(&self) -> i32 {
        self.look
            .selected
            .and_then(|i| i32::try_from(i).ok())
            .unwrap_or(-1)
    }

    /// The inspector's account of the selected robot as a plain object, or `null`.
    ///
    /// # Errors
    /// Never in practice.
    pub fn inspection(&self) -> Result<JsValue, JsError> {
        let Some(i) = self
            .look
            .selected
            .and_then(|i| self.session.sim().inspect(i))
        else {
            return Ok(JsValue::NULL);
        };
        let term = |name, colour, v: DVec2| TermJs {
            name,
            colour: hex(colour),
            x: v.x,
            y: v.y,
            magnitude: v.length(),
        };
        let kind = match self.session.sim().robot(i.robot).kind() {
            formica_core::config::RobotKind::Holonomic => "holonomic",
            formica_core::config::RobotKind::Differential => "differential",
        };
        let arrows = scene::ArrowScale::of(&i, self.look.radius_px, self.look.ui_scale);
        let out = InspectionJs {
            robot: i.robot,
            kind,
            tracking: i.tracking,
            speed: i.speed,
            leader_distance: i.leader_distance,
            f_max: i.f_max,
            clamped: i.total.length() > i.f_max,
            terms: vec![
                term(
                    if i.tracking {
                        "attraction to its point on the track"
                    } else {
                        "attraction to the leader"
                    },
                    force::ATTRACTION,
                    i.attraction,
                ),
                term("vehicle links (sum)", force::LINKS, i.links_total),
                term("obstacle repulsion", force::REPULSION, i.repulsion),
                term("dissipation −κq̇", force::DISSIPATION, i.dissipation),
                term("random force", force::NOISE, i.noise),
                term("total", force::TOTAL, i.total),
                term(
                    "control force (clamped to f_max)",
                    force::CLAMPED,
                    i.clamped,
                ),
            ],
            links: i.links.len(),
            dropped_links: i.dropped_links,
            repulsion_felt: i.clearance.is_some(),
            xi_max: self.session.config().tracking.xi_max1,
            cone_half_angle_deg: i.clearance.map_or(180.0, |c| c.half_angle.to_degrees()),
            leader_clear: i.clearance.is_none_or(|c| c.leader_clear),
            readings: i.readings.iter().map(|r| (r.distance, r.hit)).collect(),
            arrow_newtons: arrows.newtons,
            arrow_px: arrows.px,
        };
        out.serialize(&serde_wasm_bindgen::Serializer::json_compatible())
            .map_err(js_err)
    }

    /// Marks where the operator drags the leader to (metres).
    #[wasm_bindgen(js_name = setDragTarget)]
    pub fn set_drag_target(&mut self, x: f64, y: f64) {
        let p = DVec2::new(x, y);
        self.look.drag_target = p.is_finite().then_some(p);
    }

    /// Removes the drag target marker.
    #[wasm_bindgen(js_name = clearDragTarget)]
    pub fn clear_drag_target(&mut self) {
        self.look.drag_target = None;
    }

    /// The obstacles as one byte a bitmap pixel (255 for an obstacle),
    /// top row first, with the bitmap's width and height.
    fn obstacle_mask(&self) -> (Vec<u8>, usize, usize) {
        let map = self.session.map();
        let mask = map
            .codes()
            .iter()
            .map(|&code| {
                if code == PixelClass::Obstacle.code() {
                    255
                } else {
                    0
                }
            })
            .collect();
        (mask, map.width() as usize, map.height() as usize)
    }

    fn obstacle_canvas(&mut self) -> Result<HtmlCanvasElement, JsError> {
        if let Some((generation, c)) = &self.obstacles {
            if *generation == self.obstacles_generation {
                return Ok(c.clone());
            }
        }
        let (mask, width, height) = self.obstacle_mask();
        let rgba: Vec<u8> = mask.iter().flat_map(|&a| [0, 0, 0, a]).collect();
        #[expect(clippy::cast_possible_truncation, reason = "a bitmap's sides fit u32")]
        let canvas =
            crate::draw::image_canvas(&rgba, width as u32, height as u32).map_err(js_err)?;
        self.obstacles = Some((self.obstacles_generation, canvas.clone()));
        Ok(canvas)
    }

    /// Hands the scene of a `size`-pixel surface `css_width` CSS pixels wide
    /// to `painter`.
    fn paint_scene(
        &mut self,
        painter: &mut dyn Painter,
        size: (f64, f64),
        css_width: f64,
        overlays: u32,
    ) {
        let rays = overlays & layer::RAYS != 0;
        if rays != self.view_options.rays {
            // A swarm's rays are many: the view lists them only while they are drawn.
            self.view_options.rays = rays;
            self.view.fill_with(self.session.sim(), self.view_options);
        }
        let sim = self.session.sim();
        let camera = self.look.camera_for(sim.grid().size(), size.0, size.1);
        let goal = scene::goal_of(sim.config());
        let groups = scene::group_colours(sim.config());
        let inspection = self.look.selected.and_then(|i| sim.inspect(i));
        let wants_field = overlays & (layer::POTENTIAL | layer::FORCES) != 0;
        if wants_field {
            self.look.field_for(sim, &camera);
        }
        let look = &mut self.look;
        look.radius_px = f64::from(self.view.radius) * camera.scale;
        // The canvas's own density, not the window's: 1 before it is laid out.
        look.ui_scale = if css_width > 0.0 {
            size.0 / css_width
        } else {
            1.0
        };
        let scene = Scene {
            view: &self.view,
            camera,
            layers: overlays,
            trails: Some(self.trails.paths()),
            goal,
            groups: &groups,
            inspection: inspection.as_ref(),
            field: if wants_field {
                look.field.as_ref()
            } else {
                None
            },
            drag_target: look.drag_target,
            ui_scale: look.ui_scale,
        };
        scene::draw(painter, &scene);
    }

    /// Draws the scene on `ctx`, scaled to its canvas; `overlays` is a sum of
    /// [`crate::Overlay`] values.
    ///
    /// # Errors
    /// When the page offers no canvas to draw the world with.
    pub fn draw(&mut self, ctx: &CanvasRenderingContext2d, overlays: u32) -> Result<(), JsError> {
        let obstacles = self.obstacle_canvas()?;
        let (size, css_width) = surface(ctx)?;
        let mut field = core::mem::take(&mut self.look.field_image);
        let mut painter = CanvasPainter {
            ctx,
            obstacles: &obstacles,
            field: &mut field,
            size,
        };
        self.paint_scene(&mut painter, size, css_width, overlays);
        self.look.field_image = field;
        Ok(())
    }

    /// Draws the scene with WebGL2 on `gl`'s canvas, sized to the 2D canvas
    /// of `labels` laid over it, which gets the labels.
    ///
    /// # Errors
    /// When the GL context is lost, or the world is larger than the GPU's
    /// textures: the page then draws with the 2D canvas.
    #[wasm_bindgen(js_name = drawGl)]
    pub fn draw_gl(
        &mut self,
        gl: &mut GlRenderer,
        labels: &CanvasRenderingContext2d,
        overlays: u32,
    ) -> Result<(), JsError> {
        let (size, css_width) = surface(labels)?;
        gl.fit(size);
        if gl.wants_obstacles(self.obstacles_generation) {
            let (mask, width, height) = self.obstacle_mask();
            gl.upload_obstacles(&mask, width, height, self.obstacles_generation)
                .map_err(js_err)?;
        }
        let mut list = core::mem::take(&mut gl.list);
        list.begin();
        self.paint_scene(&mut list, size, css_width, overlays);
        gl.list = list;
        gl.render(size, labels).map_err(js_err)
    }
}

/// A canvas context's surface: its pixels, and its width in CSS pixels.
fn surface(ctx: &CanvasRenderingContext2d) -> Result<((f64, f64), f64), JsError> {
    let canvas = ctx
        .canvas()
        .ok_or_else(|| JsError::new("the context has no canvas"))?;
    let size = (f64::from(canvas.width()), f64::from(canvas.height()));
    Ok((size, f64::from(canvas.client_width())))
}

/// A number no other image of this page had: obstacle and field images are
/// keyed by it, so a renderer that moves to another run never shows the old
/// run's pixels.
pub fn next_generation() -> u64 {
    use core::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(1);
    NEXT.fetch_add(1, Ordering::Relaxed)
}
