//! The canvas backend of the core's renderer: a [`Painter`] over a 2D canvas
//! context. What is drawn, in which colour and order, is decided in
//! `formica_core::render`; this file only turns paths into canvas calls and
//! keeps the obstacle and field images as offscreen canvases.

use formica_core::render::{Align, Painter, PxRect, Rgba, Stroke};
use wasm_bindgen::{Clamped, JsCast};
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement, ImageData};

/// Why an offscreen canvas cannot be made. The browser's own error values
/// say nothing a reader could act on, so each step that fails is named.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CanvasError {
    /// Not in a page (a worker, say).
    #[error("no document")]
    NoDocument,
    /// `createElement("canvas")` refused.
    #[error("cannot create a canvas")]
    Create,
    /// The element made is not a canvas.
    #[error("not a canvas")]
    NotACanvas,
    /// The canvas gives no 2D context.
    #[error("no 2d context")]
    NoContext,
    /// The pixels do not make image data (a size that does not match).
    #[error("cannot make image data")]
    ImageData,
    /// The image data cannot be drawn.
    #[error("cannot draw the image")]
    Draw,
}

/// A CSS colour for `c`.
pub(crate) fn css(c: Rgba) -> String {
    let [r, g, b, _] = c.0;
    format!("rgba({r},{g},{b},{:.3})", c.alpha())
}

/// A new offscreen canvas of `width` × `height` holding `rgba`.
///
/// # Errors
/// Without a document, or when the browser refuses the canvas.
pub fn image_canvas(
    rgba: &[u8],
    width: u32,
    height: u32,
) -> Result<HtmlCanvasElement, CanvasError> {
    let document = web_sys::window()
        .and_then(|w| w.document())
        .ok_or(CanvasError::NoDocument)?;
    let canvas: HtmlCanvasElement = document
        .create_element("canvas")
        .map_err(|_| CanvasError::Create)?
        .dyn_into()
        .map_err(|_| CanvasError::NotACanvas)?;
    canvas.set_width(width);
    canvas.set_height(height);
    let ctx: CanvasRenderingContext2d = canvas
        .get_context("2d")
        .ok()
        .flatten()
        .and_then(|c| c.dyn_into().ok())
        .ok_or(CanvasError::NoContext)?;
    let data = ImageData::new_with_u8_clamped_array_and_sh(Clamped(rgba), width, height)
        .map_err(|_| CanvasError::ImageData)?;
    ctx.put_image_data(&data, 0.0, 0.0)
        .map_err(|_| CanvasError::Draw)?;
    Ok(canvas)
}

/// The field image uploaded once per generation.
#[derive(Default)]
pub struct FieldImage {
    canvas: Option<HtmlCanvasElement>,
    generation: u64,
}

/// A [`Painter`] on a canvas context.
pub struct CanvasPainter<'a> {
    /// The context drawn on.
    pub ctx: &'a CanvasRenderingContext2d,
    /// The world's obstacles, one pixel per bitmap pixel.
    pub obstacles: &'a HtmlCanvasElement,
    /// The field image cache.
    pub field: &'a mut FieldImage,
    /// The surface size, pixels.
    pub size: (f64, f64),
}

impl Painter for CanvasPainter<'_> {
    fn clear(&mut self, colour: Rgba) {
        self.ctx.set_fill_style_str(&css(colour));
        self.ctx.fill_rect(0.0, 0.0, self.size.0, self.size.1);
        self.ctx.set_line_cap("round");
        self.ctx.set_line_join("round");
    }

    fn obstacles(&mut self, d: PxRect) {
        self.ctx.set_image_smoothing_enabled(false);
        // Drawing a canvas onto a canvas only fails for a zero-sized source.
        let _ = self.ctx.draw_image_with_html_canvas_element_and_dw_and_dh(
            self.obstacles,
            d.x,
            d.y,
            d.w,
            d.h,
        );
    }

    fn image(&mut self, rgba: &[u8], width: usize, height: usize, d: PxRect, generation: u64) {
        let stale = self.field.canvas.is_none() || self.field.generation != generation;
        if stale {
            let (Ok(w), Ok(h)) = (u32::try_from(width), u32::try_from(height)) else {
                return;
            };
            self.field.canvas = image_canvas(rgba, w, h).ok();
            self.field.generation = generation;
        }
        if let Some(c) = &self.field.canvas {
            self.ctx.set_image_smoothing_enabled(true);
            let _ = self
                .ctx
                .draw_image_with_html_canvas_element_and_dw_and_dh(c, d.x, d.y, d.w, d.h);
        }
    }

    fn begin_path(&mut self) {
        self.ctx.begin_path();
    }

    fn move_to(&mut self, x: f64, y: f64) {
        self.ctx.move_to(x, y);
    }

    fn line_to(&mut self, x: f64, y: f64) {
        self.ctx.line_to(x, y);
    }

    fn close(&mut self) {
        self.ctx.close_path();
    }

    fn circle(&mut self, x: f64, y: f64, r: f64) {
        self.ctx.move_to(x + r, y);
        // arc fails only for a negative radius.
        let _ = self.ctx.arc(x, y, r.max(0.0), 0.0, core::f64::consts::TAU);
    }

    fn rect(&mut self, x: f64, y: f64, w: f64, h: f64) {
        self.ctx.rect(x, y, w, h);
    }

    fn stroke(&mut self, stroke: &Stroke) {
        let dash = js_sys::Array::new();
        if let Some([on, off]) = stroke.dash {
            dash.push(&on.into());
            dash.push(&off.into());
        }
        // set_line_dash only fails on non-finite entries, which these are not.
        let _ = self.ctx.set_line_dash(&dash);
        self.ctx.set_stroke_style_str(&css(stroke.colour));
        self.ctx.set_line_width(stroke.width);
        self.ctx.stroke();
    }

    fn fill(&mut self, colour: Rgba) {
        self.ctx.set_fill_style_str(&css(colour));
        self.ctx.fill();
    }

    fn text(&mut self, x: f64, y: f64, text: &str, size: f64, colour: Rgba, align: Align) {
        label(self.ctx, x, y, text, size, colour, align);
    }
}

/// Writes a label of `size` pixels on `ctx`, its baseline at `y`.
pub(crate) fn label(
    ctx: &CanvasRenderingContext2d,
    x: f64,
    y: f64,
    text: &str,
    size: f64,
    colour: Rgba,
    align: Align,
) {
    ctx.set_font(&format!("{size}px system-ui, sans-serif"));
    ctx.set_text_align(match align {
        Align::Left => "left",
        Align::Centre => "center",
    });
    ctx.set_fill_style_str(&css(colour));
    // fill_text fails only on non-finite coordinates: nothing is written then.
    let _ = ctx.fill_text(text, x, y);
}
