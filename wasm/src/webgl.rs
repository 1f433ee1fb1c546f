//! The WebGL2 backend of the core's renderer: it draws a frame's
//! [`DisplayList`] with one call per run of shapes (a swarm's bodies are
//! one call of point sprites), the obstacles and the sampled field as
//! textures, and its labels on the 2D canvas laid over it. The 2D canvas painter
//! (`draw.rs`) stays the fallback and the figures' look.

use formica_core::render::shapes::{DisplayList, Op, Shape, ShapeKind, EDGE_PX, SHAPE_WORDS};
use formica_core::render::{PxRect, Rgba};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{
    CanvasRenderingContext2d, HtmlCanvasElement, WebGl2RenderingContext as Gl, WebGlBuffer,
    WebGlProgram, WebGlShader, WebGlTexture, WebGlUniformLocation, WebGlVertexArrayObject,
};

/// Why WebGL2 cannot draw here; the page then draws with the 2D canvas.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum GlError {
    /// The browser offers no WebGL2 context (none at all, or blocked).
    #[error("this browser offers no WebGL2 context")]
    NoContext,
    /// The context was lost (the GPU reset, too many contexts).
    #[error("the WebGL2 context was lost")]
    Lost,
    /// A shader did not compile or link: the driver's words follow.
    #[error("a WebGL2 shader failed: {0}")]
    Shader(String),
    /// A buffer, texture or vertex array could not be made.
    #[error("WebGL2 could not make a {0}")]
    Resource(&'static str),
    /// The world's bitmap is larger than the GPU's textures.
    #[error("the world is {width} × {height} pixels, more than this GPU's {limit}-pixel textures")]
    TooLarge {
        /// The bitmap's width.
        width: usize,
        /// The bitmap's height.
        height: usize,
        /// `MAX_TEXTURE_SIZE`.
        limit: usize,
    },
}

/// The shapes' vertex shader. A shape is drawn as a point sprite over its
/// square (`Shape::bounds`, the same sums), or, too big for a sprite or
/// with its centre off the surface (where a point would be clipped), as two
/// triangles from six copies of it (a segment's turned along it).
/// SwiftShader, the browsers' software GL, draws an instanced call one
/// instance at a time (2.2 s for 100 000 quads here, against 45 ms as
/// points), so nothing here is instanced.
const SHAPE_VS: &str = r"#version 300 es
precision highp float;
layout(location = 0) in uint i_kind;
layout(location = 1) in vec2 i_a;
layout(location = 2) in vec2 i_b;
layout(location = 3) in vec2 i_c;
layout(location = 4) in vec4 i_size;
layout(location = 5) in float i_offset;
layout(location = 6) in vec4 i_fill;
layout(location = 7) in vec4 i_stroke;
uniform vec2 u_size;
uniform bool u_points;
// The quad's corners (0 top left, 1 top right, 2 bottom left, 3 bottom
// right) of its two triangles' six vertices.
const int CORNERS[6] = int[6](0, 1, 2, 2, 1, 3);
out vec2 v_p;
flat out vec2 v_origin;
flat out float v_side;
flat out uint v_kind;
flat out vec2 v_a;
flat out vec2 v_b;
flat out vec2 v_c;
flat out vec4 v_size;
flat out float v_offset;
flat out vec4 v_fill;
flat out vec4 v_stroke;
void main() {
  float pad = 0.5 * i_size.y + EDGE_PX;
  vec2 lo;
  vec2 hi;
  if (i_kind == 0u) {
    lo = i_a - (i_size.x + pad);
    hi = i_a + (i_size.x + pad);
  } else if (i_kind == 3u) {
    lo = min(min(i_a, i_b), i_c) - pad;
    hi = max(max(i_a, i_b), i_c) + pad;
  } else {
    lo = min(i_a, i_b) - pad;
    hi = max(i_a, i_b) + pad;
  }
  float side = max(hi.x - lo.x, hi.y - lo.y);
  vec2 p;
  if (u_points) {
    p = lo + 0.5 * side;
    gl_PointSize = side;
  } else {
    int c = CORNERS[gl_VertexID % 6];
    vec2 corner = vec2(float(c & 1), float(c >> 1));
    if (i_kind == 2u) {
      vec2 d = i_b - i_a;
      float l = length(d);
      vec2 u = l > 0.0 ? d / l : vec2(1.0, 0.0);
      vec2 n = vec2(-u.y, u.x);
      p = i_a - u * pad + u * (l + 2.0 * pad) * corner.x + n * pad * (2.0 * corner.y - 1.0);
    } else {
      p = mix(lo, hi, corner);
    }
  }
  v_p = p;
  v_origin = lo;
  v_side = side;
  v_kind = i_kind;
  v_a = i_a;
  v_b = i_b;
  v_c = i_c;
  v_size = i_size;
  v_offset = i_offset;
  v_fill = i_fill;
  v_stroke = i_stroke;
  gl_Position = vec4(p.x / u_size.x * 2.0 - 1.0, 1.0 - p.y / u_size.y * 2.0, 0.0, 1.0);
}
";

/// The shapes' fragment shader: signed distances to the fill's edge and the
/// outline's centre, smoothed over a pixel, the outline over the fill,
/// premultiplied.
const SHAPE_FS: &str = r"#version 300 es
precision highp float;
uniform bool u_points;
in vec2 v_p;
flat in vec2 v_origin;
flat in float v_side;
flat in uint v_kind;
flat in vec2 v_a;
flat in vec2 v_b;
flat in vec2 v_c;
flat in vec4 v_size;
flat in float v_offset;
flat in vec4 v_fill;
flat in vec4 v_stroke;
out vec4 o;
const float TAU = 6.28318530718;
// Distance from the outline at `s` along it and `across` off its centre
// line: solid, or dashes with round ends.
float line_distance(float s, float across) {
  float on = v_size.z;
  float period = on + v_size.w;
  float along = 0.0;
  if (on > 0.0 && period > 0.0) {
    float m = mod(s, period);
    along = m < on ? 0.0 : min(m - on, period - m);
  }
  return length(vec2(along, across)) - 0.5 * v_size.y;
}
float edge(vec2 p, vec2 a, vec2 b, float turn) {
  vec2 d = b - a;
  return turn * (d.x * (p.y - a.y) - d.y * (p.x - a.x)) / max(length(d), 1e-6);
}
void main() {
  vec2 p = u_points ? v_origin + gl_PointCoord * v_side : v_p;
  float fill_d = 1e9;
  float line_d = 1e9;
  if (v_kind == 0u) {
    vec2 q = p - v_a;
    fill_d = length(q) - v_size.x;
    float s = mod(atan(q.y, q.x) + TAU, TAU) * v_size.x;
    line_d = line_distance(s + v_offset, fill_d);
  } else if (v_kind == 1u) {
    vec2 c = 0.5 * (v_a + v_b);
    vec2 q = abs(p - c) - 0.5 * (v_b - v_a);
    fill_d = length(max(q, 0.0)) + min(max(q.x, q.y), 0.0);
    line_d = abs(fill_d) - 0.5 * v_size.y;
  } else if (v_kind == 2u) {
    vec2 d = v_b - v_a;
    float l = length(d);
    vec2 u = l > 0.0 ? d / l : vec2(1.0, 0.0);
    vec2 q = p - v_a;
    float t = dot(q, u);
    float across = u.x * q.y - u.y * q.x;
    float beyond = max(max(-t, t - l), 0.0);
    float dashed = line_distance(clamp(t, 0.0, l) + v_offset, across) + 0.5 * v_size.y;
    line_d = max(length(vec2(beyond, across)), dashed) - 0.5 * v_size.y;
  } else {
    vec2 ab = v_b - v_a;
    vec2 ac = v_c - v_a;
    float turn = ab.x * ac.y - ab.y * ac.x < 0.0 ? 1.0 : -1.0;
    fill_d = max(max(edge(p, v_a, v_b, turn), edge(p, v_b, v_c, turn)), edge(p, v_c, v_a, turn));
  }
  float fa = v_fill.a * clamp(0.5 - fill_d, 0.0, 1.0);
  float sa = v_size.y > 0.0 ? v_stroke.a * clamp(0.5 - line_d, 0.0, 1.0) : 0.0;
  float a = sa + fa * (1.0 - sa);
  if (a <= 0.0) discard;
  o = vec4(v_stroke.rgb * sa + v_fill.rgb * fa * (1.0 - sa), a);
}
";

/// The images' vertex shader: one quad over `u_rect` (x, y, w, h in pixels).
const IMAGE_VS: &str = r"#version 300 es
precision highp float;
uniform vec2 u_size;
uniform vec4 u_rect;
out vec2 v_uv;
void main() {
  vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1));
  vec2 p = u_rect.xy + corner * u_rect.zw;
  v_uv = corner;
  gl_Position = vec4(p.x / u_size.x * 2.0 - 1.0, 1.0 - p.y / u_size.y * 2.0, 0.0, 1.0);
}
";

/// The images' fragment shader: an RGBA image, or the obstacle mask (its
/// red channel) as black.
const IMAGE_FS: &str = r"#version 300 es
precision highp float;
uniform sampler2D u_image;
uniform bool u_mask;
in vec2 v_uv;
out vec4 o;
void main() {
  vec4 c = texture(u_image, v_uv);
  o = u_mask ? vec4(0.0, 0.0, 0.0, c.r) : vec4(c.rgb * c.a, c.a);
}
";

/// The largest point sprite drawn, pixels: bigger shapes are two triangles.
const MAX_POINT_PX: f32 = 64.0;

/// A vertex buffer of shapes, its attribute layout and the bytes it holds.
struct Vertices {
    vao: WebGlVertexArrayObject,
    buffer: WebGlBuffer,
    capacity: usize,
}

impl Vertices {
    /// A buffer of shapes laid out for the shapes' program.
    fn new(gl: &Gl) -> Result<Self, GlError> {
        let vao = gl
            .create_vertex_array()
            .ok_or(GlError::Resource("vertex array"))?;
        let buffer = gl.create_buffer().ok_or(GlError::Resource("buffer"))?;
        gl.bind_vertex_array(Some(&vao));
        gl.bind_buffer(Gl::ARRAY_BUFFER, Some(&buffer));
        for (at, n, ty, normalised, offset) in ATTRIBUTES {
            gl.enable_vertex_attrib_array(at);
            if ty == Gl::UNSIGNED_INT {
                gl.vertex_attrib_i_pointer_with_i32(at, n, ty, STRIDE, offset);
            } else {
                gl.vertex_attrib_pointer_with_i32(at, n, ty, normalised, STRIDE, offset);
            }
        }
        gl.bind_vertex_array(None);
        Ok(Self {
            vao,
            buffer,
            capacity: 0,
        })
    }

    /// Sends `shapes` to the GPU, growing the buffer by doubling.
    fn upload(&mut self, gl: &Gl, shapes: &[Shape]) -> Result<(), GlError> {
        let bytes: &[u8] = bytemuck::cast_slice(shapes);
        gl.bind_buffer(Gl::ARRAY_BUFFER, Some(&self.buffer));
        if bytes.len() > self.capacity {
            let grown = bytes.len().next_power_of_two();
            let size = i32::try_from(grown).map_err(|_| GlError::Resource("buffer that large"))?;
            gl.buffer_data_with_i32(Gl::ARRAY_BUFFER, size, Gl::STREAM_DRAW);
            self.capacity = grown;
        }
        gl.buffer_sub_data_with_i32_and_u8_array(Gl::ARRAY_BUFFER, 0, bytes);
        Ok(())
    }
}

/// A texture and the generation of the pixels it holds.
struct Uploaded {
    texture: WebGlTexture,
    generation: Option<u64>,
}

/// A WebGL2 surface for the core's scenes. Made once per canvas by the page;
/// [`crate::Formica::draw_gl`] draws on it.
#[wasm_bindgen]
pub struct GlRenderer {
    canvas: HtmlCanvasElement,
    gl: Gl,
    shapes: WebGlProgram,
    shapes_size: Option<WebGlUniformLocation>,
    shapes_points: Option<WebGlUniformLocation>,
    image: WebGlProgram,
    image_size: Option<WebGlUniformLocation>,
    image_rect: Option<WebGlUniformLocation>,
    image_mask: Option<WebGlUniformLocation>,
    /// Every shape of the frame, one vertex each, drawn as point sprites.
    points: Vertices,
    /// Six copies of each shape drawn as two triangles.
    quads: Vertices,
    empty_vao: WebGlVertexArrayObject,
    /// The shapes of the frame drawn as triangles, six copies each.
    quad_shapes: Vec<Shape>,
    /// Whether each shape of the frame is drawn as a point sprite.
    as_point: Vec<bool>,
    /// The largest point sprite drawn, pixels (the GPU's limit, at most [`MAX_POINT_PX`]).
    max_point: f32,
    obstacles: Uploaded,
    field: Uploaded,
    max_texture: usize,
    pub(crate) list: DisplayList,
}

fn compile(gl: &Gl, kind: u32, source: &str) -> Result<WebGlShader, GlError> {
    let shader = gl.create_shader(kind).ok_or(GlError::Resource("shader"))?;
    gl.shader_source(&shader, source);
    gl.compile_shader(&shader);
    if gl
        .get_shader_parameter(&shader, Gl::COMPILE_STATUS)
        .as_bool()
        .unwrap_or(false)
    {
        Ok(shader)
    } else {
        Err(GlError::Shader(
            gl.get_shader_info_log(&shader).unwrap_or_default(),
        ))
    }
}

fn program(gl: &Gl, vs: &str, fs: &str) -> Result<WebGlProgram, GlError> {
    let p = gl.create_program().ok_or(GlError::Resource("program"))?;
    gl.attach_shader(&p, &compile(gl, Gl::VERTEX_SHADER, vs)?);
    gl.attach_shader(&p, &compile(gl, Gl::FRAGMENT_SHADER, fs)?);
    gl.link_program(&p);
    if gl
        .get_program_parameter(&p, Gl::LINK_STATUS)
        .as_bool()
        .unwrap_or(false)
    {
        Ok(p)
    } else {
        Err(GlError::Shader(
            gl.get_program_info_log(&p).unwrap_or_default(),
        ))
    }
}

fn texture(gl: &Gl, filter: u32) -> Result<WebGlTexture, GlError> {
    let t = gl.create_texture().ok_or(GlError::Resource("texture"))?;
    gl.bind_texture(Gl::TEXTURE_2D, Some(&t));
    #[expect(clippy::cast_possible_wrap, reason = "GL enum values fit i32")]
    for (name, value) in [
        (Gl::TEXTURE_MIN_FILTER, filter as i32),
        (Gl::TEXTURE_MAG_FILTER, filter as i32),
        (Gl::TEXTURE_WRAP_S, Gl::CLAMP_TO_EDGE as i32),
        (Gl::TEXTURE_WRAP_T, Gl::CLAMP_TO_EDGE as i32),
    ] {
        gl.tex_parameteri(Gl::TEXTURE_2D, name, value);
    }
    Ok(t)
}

/// Bytes from one shape to the next in a vertex buffer.
const STRIDE: i32 = 56;
const _: () = assert!(STRIDE as usize == SHAPE_WORDS * 4);

/// The shapes' attributes: location, components, type, normalised, byte offset.
const ATTRIBUTES: [(u32, i32, u32, bool, i32); 8] = [
    (0, 1, Gl::UNSIGNED_INT, false, 0),
    (1, 2, Gl::FLOAT, false, 4),
    (2, 2, Gl::FLOAT, false, 12),
    (3, 2, Gl::FLOAT, false, 20),
    (4, 4, Gl::FLOAT, false, 28),
    (5, 1, Gl::FLOAT, false, 44),
    (6, 4, Gl::UNSIGNED_BYTE, true, 48),
    (7, 4, Gl::UNSIGNED_BYTE, true, 52),
];

#[wasm_bindgen]
impl GlRenderer {
    /// A renderer on `canvas`'s WebGL2 context.
    ///
    /// # Errors
    /// Without WebGL2 (the page then draws with the 2D canvas), or when its
    /// shaders fail.
    #[wasm_bindgen(constructor)]
    pub fn new(canvas: &HtmlCanvasElement) -> Result<GlRenderer, JsError> {
        Self::make(canvas).map_err(|e| JsError::new(&e.to_string()))
    }

    /// Whether the context was lost (the page then falls back to the 2D canvas).
    #[wasm_bindgen(js_name = isLost)]
    #[must_use]
    pub fn is_lost(&self) -> bool {
        self.gl.is_context_lost()
    }

    /// The GPU's renderer as the browser names it (its unmasked name where
    /// the browser tells it): the page reads a software renderer from it.
    #[must_use]
    pub fn name(&self) -> String {
        /// `WEBGL_debug_renderer_info`'s `UNMASKED_RENDERER_WEBGL`.
        const UNMASKED_RENDERER: u32 = 0x9246;
        let unmasked = self
            .gl
            .get_extension("WEBGL_debug_renderer_info")
            .ok()
            .flatten()
            .and_then(|_| self.gl.get_parameter(UNMASKED_RENDERER).ok())
            .and_then(|v| v.as_string());
        unmasked
            .or_else(|| {
                self.gl
                    .get_parameter(Gl::RENDERER)
                    .ok()
                    .and_then(|v| v.as_string())
            })
            .unwrap_or_default()
    }
}

impl GlRenderer {
    fn make(canvas: &HtmlCanvasElement) -> Result<Self, GlError> {
        let options = js_sys::Object::new();
        // A canvas the page can read back (tests, screenshots) and that
        // blends with premultiplied colours, as the shaders write them.
        for (key, value) in [
            ("antialias", false),
            ("premultipliedAlpha", true),
            ("preserveDrawingBuffer", true),
            ("alpha", false),
        ] {
            js_sys::Reflect::set(&options, &key.into(), &value.into())
                .map_err(|_| GlError::NoContext)?;
        }
        let gl: Gl = canvas
            .get_context_with_context_options("webgl2", &options)
            .ok()
            .flatten()
            .and_then(|c| c.dyn_into().ok())
            .ok_or(GlError::NoContext)?;
        let vs = SHAPE_VS.replacen(
            "precision highp float;",
            &format!("precision highp float;\nconst float EDGE_PX = {EDGE_PX:?};"),
            1,
        );
        let shapes = program(&gl, &vs, SHAPE_FS)?;
        let image = program(&gl, IMAGE_VS, IMAGE_FS)?;
        let empty_vao = gl
            .create_vertex_array()
            .ok_or(GlError::Resource("vertex array"))?;
        let points = Vertices::new(&gl)?;
        let quads = Vertices::new(&gl)?;
        let max_point = gl
            .get_parameter(Gl::ALIASED_POINT_SIZE_RANGE)
            .ok()
            .and_then(|v| js_sys::Float32Array::new(&v).to_vec().get(1).copied())
            .map_or(1.0, |m| m.min(MAX_POINT_PX));
        let max_texture = gl
            .get_parameter(Gl::MAX_TEXTURE_SIZE)
            .ok()
            .and_then(|v| v.as_f64())
            .map_or(2048, |v| {
                #[expect(
                    clippy::cast_possible_truncation,
                    clippy::cast_sign_loss,
                    reason = "a texture size, a few thousand"
                )]
                let n = v as usize;
                n
            });
        Ok(Self {
            shapes_size: gl.get_uniform_location(&shapes, "u_size"),
            shapes_points: gl.get_uniform_location(&shapes, "u_points"),
            image_size: gl.get_uniform_location(&image, "u_size"),
            image_rect: gl.get_uniform_location(&image, "u_rect"),
            image_mask: gl.get_uniform_location(&image, "u_mask"),
            obstacles: Uploaded {
                texture: texture(&gl, Gl::NEAREST)?,
                generation: None,
            },
            field: Uploaded {
                texture: texture(&gl, Gl::LINEAR)?,
                generation: None,
            },
            canvas: canvas.clone(),
            gl,
            shapes,
            image,
            points,
            quads,
            empty_vao,
            quad_shapes: Vec::new(),
            as_point: Vec::new(),
            max_point,
            max_texture,
            list: DisplayList::new(),
        })
    }

    /// Sizes the GL canvas to `size` pixels (the 2D canvas over it).
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "a canvas is a few thousand pixels"
    )]
    pub(crate) fn fit(&self, size: (f64, f64)) {
        let (w, h) = (size.0 as u32, size.1 as u32);
        if self.canvas.width() != w || self.canvas.height() != h {
            self.canvas.set_width(w);
            self.canvas.set_height(h);
        }
    }

    /// Whether the obstacle mask of `generation` still needs uploading.
    pub(crate) fn wants_obstacles(&self, generation: u64) -> bool {
        self.obstacles.generation != Some(generation)
    }

    /// Uploads the world's obstacle mask (one byte a bitmap pixel, 255 for an obstacle).
    pub(crate) fn upload_obstacles(
        &mut self,
        mask: &[u8],
        width: usize,
        height: usize,
        generation: u64,
    ) -> Result<(), GlError> {
        if width > self.max_texture || height > self.max_texture {
            return Err(GlError::TooLarge {
                width,
                height,
                limit: self.max_texture,
            });
        }
        let gl = &self.gl;
        gl.bind_texture(Gl::TEXTURE_2D, Some(&self.obstacles.texture));
        gl.pixel_storei(Gl::UNPACK_ALIGNMENT, 1);
        upload(gl, Gl::R8, Gl::RED, width, height, mask)?;
        self.obstacles.generation = Some(generation);
        Ok(())
    }

    /// Draws the display list on the GL canvas of `size` pixels, and its
    /// labels on `labels` (the 2D canvas over it, cleared first).
    pub(crate) fn render(
        &mut self,
        size: (f64, f64),
        labels: &CanvasRenderingContext2d,
    ) -> Result<(), GlError> {
        if self.gl.is_context_lost() {
            return Err(GlError::Lost);
        }
        labels.clear_rect(0.0, 0.0, size.0, size.1);
        self.sort_shapes(size)?;
        let gl = &self.gl;
        #[expect(
            clippy::cast_possible_truncation,
            reason = "a canvas is a few thousand pixels"
        )]
        let (w, h) = (size.0 as f32, size.1 as f32);
        #[expect(
            clippy::cast_possible_truncation,
            reason = "a canvas is a few thousand pixels"
        )]
        gl.viewport(0, 0, size.0 as i32, size.1 as i32);
        gl.enable(Gl::BLEND);
        gl.blend_func(Gl::ONE, Gl::ONE_MINUS_SRC_ALPHA);
        for op in self.list.ops() {
            match op {
                Op::Clear(c) => {
                    let [r, g, b, a] = unit(*c);
                    gl.clear_color(r * a, g * a, b * a, a);
                    gl.clear(Gl::COLOR_BUFFER_BIT);
                }
                Op::Obstacles(dest) => {
                    if self.obstacles.generation.is_some() {
                        self.draw_image(&self.obstacles.texture, *dest, true, (w, h));
                    }
                }
                Op::Image {
                    dest,
                    width,
                    height,
                    generation,
                } => {
                    if self.field.generation != Some(*generation) {
                        if let Some(px) = self.list.image_pixels(*generation) {
                            if *width > self.max_texture || *height > self.max_texture {
                                continue;
                            }
                            gl.bind_texture(Gl::TEXTURE_2D, Some(&self.field.texture));
                            gl.pixel_storei(Gl::UNPACK_ALIGNMENT, 1);
                            upload(gl, Gl::RGBA8, Gl::RGBA, *width, *height, px)?;
                        }
                        self.field.generation = Some(*generation);
                    }
                    self.draw_image(&self.field.texture, *dest, false, (w, h));
                }
                Op::Shapes(run) => self.draw_shapes(run.clone(), (w, h)),
                Op::Text {
                    x,
                    y,
                    text,
                    size,
                    colour,
                    align,
                } => crate::draw::label(labels, *x, *y, text, *size, *colour, *align),
            }
        }
        Ok(())
    }

    /// Sends the frame's shapes to the GPU: every one as a vertex, and six
    /// copies of each that is no point sprite.
    #[expect(
        clippy::cast_possible_truncation,
        reason = "a canvas is a few thousand pixels"
    )]
    fn sort_shapes(&mut self, size: (f64, f64)) -> Result<(), GlError> {
        let (w, h) = (size.0 as f32, size.1 as f32);
        let shapes = self.list.shapes();
        self.as_point.clear();
        self.quad_shapes.clear();
        for s in shapes {
            let (lo, side) = s.bounds();
            let (cx, cy) = (lo[0] + 0.5 * side, lo[1] + 0.5 * side);
            let point =
                side <= self.max_point && (0.0..=w).contains(&cx) && (0.0..=h).contains(&cy);
            self.as_point.push(point);
            if !point {
                self.quad_shapes.extend([*s; 6]);
            }
        }
        self.points.upload(&self.gl, shapes)?;
        self.quads.upload(&self.gl, &self.quad_shapes)
    }

    /// Draws the shapes of `run`: each stretch of point sprites in one call,
    /// each stretch of the others in another.
    fn draw_shapes(&self, run: core::ops::Range<usize>, size: (f32, f32)) {
        let gl = &self.gl;
        gl.use_program(Some(&self.shapes));
        gl.uniform2f(self.shapes_size.as_ref(), size.0, size.1);
        // The quads drawn before this run.
        let mut quad = self.as_point[..run.start].iter().filter(|p| !**p).count();
        let mut k = run.start;
        while k < run.end {
            let point = self.as_point[k];
            let end = (k..run.end)
                .find(|&j| self.as_point[j] != point)
                .unwrap_or(run.end);
            let (Ok(first), Ok(count)) = (i32::try_from(k), i32::try_from(end - k)) else {
                return;
            };
            gl.uniform1i(self.shapes_points.as_ref(), i32::from(point));
            if point {
                gl.bind_vertex_array(Some(&self.points.vao));
                gl.draw_arrays(Gl::POINTS, first, count);
            } else {
                let (Ok(first), Some(count)) = (i32::try_from(6 * quad), count.checked_mul(6))
                else {
                    return;
                };
                gl.bind_vertex_array(Some(&self.quads.vao));
                gl.draw_arrays(Gl::TRIANGLES, first, count);
                quad += end - k;
            }
            k = end;
        }
        gl.bind_vertex_array(None);
    }

    fn draw_image(&self, t: &WebGlTexture, d: PxRect, mask: bool, size: (f32, f32)) {
        let gl = &self.gl;
        gl.use_program(Some(&self.image));
        gl.bind_vertex_array(Some(&self.empty_vao));
        gl.active_texture(Gl::TEXTURE0);
        gl.bind_texture(Gl::TEXTURE_2D, Some(t));
        gl.uniform2f(self.image_size.as_ref(), size.0, size.1);
        #[expect(clippy::cast_possible_truncation, reason = "pixels")]
        gl.uniform4f(
            self.image_rect.as_ref(),
            d.x as f32,
            d.y as f32,
            d.w as f32,
            d.h as f32,
        );
        gl.uniform1i(self.image_mask.as_ref(), i32::from(mask));
        gl.draw_arrays(Gl::TRIANGLE_STRIP, 0, 4);
        gl.bind_vertex_array(None);
    }
}

/// `c` as four numbers in [0, 1].
fn unit(c: Rgba) -> [f32; 4] {
    c.0.map(|v| f32::from(v) / 255.0)
}

/// Uploads `pixels` into the bound texture.
fn upload(
    gl: &Gl,
    internal: u32,
    format: u32,
    width: usize,
    height: usize,
    pixels: &[u8],
) -> Result<(), GlError> {
    let (Ok(w), Ok(h)) = (i32::try_from(width), i32::try_from(height)) else {
        return Err(GlError::Resource("texture of that size"));
    };
    #[expect(clippy::cast_possible_wrap, reason = "GL enum values fit i32")]
    gl.tex_image_2d_with_i32_and_i32_and_i32_and_format_and_type_and_opt_u8_array(
        Gl::TEXTURE_2D,
        0,
        internal as i32,
        w,
        h,
        0,
        format,
        Gl::UNSIGNED_BYTE,
        Some(pixels),
    )
    .map_err(|_| GlError::Resource("texture of that size"))
}

/// The kinds the shaders know, checked against the core's numbering.
const _: () = {
    assert!(ShapeKind::Disc as u32 == 0);
    assert!(ShapeKind::Box as u32 == 1);
    assert!(ShapeKind::Segment as u32 == 2);
    assert!(ShapeKind::Triangle as u32 == 3);
};
