//! A tiny anti-aliased rasteriser over an RGBA image: thick lines, dashed
//! lines and discs, each pixel covered by its distance to the shape.

use image::{Rgba, RgbaImage};

/// An RGBA colour.
pub type Colour = [u8; 4];

/// A drawing surface in pixel coordinates (y down).
pub struct Canvas {
    /// The pixels.
    pub image: RgbaImage,
}

impl Canvas {
    /// A canvas filled with `background`.
    #[must_use]
    pub fn new(width: u32, height: u32, background: Colour) -> Self {
        Self {
            image: RgbaImage::from_pixel(width, height, Rgba(background)),
        }
    }

    /// Blends `colour` into pixel (x, y) with coverage `alpha` in [0, 1].
    pub fn blend(&mut self, x: i64, y: i64, colour: Colour, alpha: f64) {
        if x < 0 || y < 0 || alpha <= 0.0 {
            return;
        }
        let (Ok(x), Ok(y)) = (u32::try_from(x), u32::try_from(y)) else {
            return;
        };
        if x >= self.image.width() || y >= self.image.height() {
            return;
        }
        let a = (alpha.min(1.0) * f64::from(colour[3]) / 255.0).clamp(0.0, 1.0);
        let p = self.image.get_pixel_mut(x, y);
        for (channel, &target) in p.0.iter_mut().zip(&colour).take(3) {
            let mixed = f64::from(*channel).mul_add(1.0 - a, f64::from(target) * a);
            #[expect(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                reason = "the value fits the narrower type here; the value is not negative here"
            )]
            {
                *channel = mixed.round().clamp(0.0, 255.0) as u8;
            }
        }
        p.0[3] = 255;
    }

    /// Fills the axis-aligned rectangle [x0, x1) × [y0, y1) exactly.
    pub fn fill_rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, colour: Colour) {
        for y in y0..y1 {
            for x in x0..x1 {
                self.blend(x, y, colour, 1.0);
            }
        }
    }

    /// A segment from a to b, `width` pixels wide.
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), width: f64, colour: Colour) {
        if !(a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite()) {
            return;
        }
        let half = width / 2.0;
        let pad = half + 1.0;
        #[expect(
            clippy::cast_possible_truncation,
            reason = "the value fits the narrower type here"
        )]
        let (x0, x1) = (
            (a.0.min(b.0) - pad).floor() as i64,
            (a.0.max(b.0) + pad).ceil() as i64,
        );
        #[expect(
            clippy::cast_possible_truncation,
            reason = "the value fits the narrower type here"
        )]
        let (y0, y1) = (
            (a.1.min(b.1) - pad).floor() as i64,
            (a.1.max(b.1) + pad).ceil() as i64,
        );
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        for y in y0.max(-1)..=y1.min(i64::from(self.image.height())) {
            for x in x0.max(-1)..=x1.min(i64::from(self.image.width())) {
                #[expect(
                    clippy::cast_precision_loss,
                    reason = "counts and indices stay far below 2^52"
                )]
                let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                let t = if len2 == 0.0 {
                    0.0
                } else {
                    (((px - a.0) * dx + (py - a.1) * dy) / len2).clamp(0.0, 1.0)
                };
                let (cx, cy) = (a.0 + t * dx - px, a.1 + t * dy - py);
                let d = (cx * cx + cy * cy).sqrt();
                self.blend(x, y, colour, half + 0.5 - d);
            }
        }
    }

    /// A dashed segment: `dash` pixels on, `gap` off.
    pub fn dashed_line(
        &mut self,
        a: (f64, f64),
        b: (f64, f64),
        width: f64,
        colour: Colour,
        dash: f64,
        gap: f64,
    ) {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = (dx * dx + dy * dy).sqrt();
        if len == 0.0 || !len.is_finite() {
            return;
        }
        let mut s = 0.0;
        while s < len {
            let e = (s + dash).min(len);
            self.line(
                (a.0 + dx * s / len, a.1 + dy * s / len),
                (a.0 + dx * e / len, a.1 + dy * e / len),
                width,
                colour,
            );
            s += dash + gap;
        }
    }

    /// A filled disc.
    pub fn disc(&mut self, c: (f64, f64), radius: f64, colour: Colour) {
        if !(c.0.is_finite() && c.1.is_finite()) {
            return;
        }
        #[expect(
            clippy::cast_possible_truncation,
            reason = "the value fits the narrower type here"
        )]
        let (x0, x1, y0, y1) = (
            (c.0 - radius - 1.0).floor() as i64,
            (c.0 + radius + 1.0).ceil() as i64,
            (c.1 - radius - 1.0).floor() as i64,
            (c.1 + radius + 1.0).ceil() as i64,
        );
        for y in y0..=y1 {
            for x in x0..=x1 {
                #[expect(
                    clippy::cast_precision_loss,
                    reason = "counts and indices stay far below 2^52"
                )]
                let d = ((x as f64 + 0.5 - c.0).powi(2) + (y as f64 + 0.5 - c.1).powi(2)).sqrt();
                self.blend(x, y, colour, radius + 0.5 - d);
            }
        }
    }

    /// A circle outline `width` pixels wide.
    pub fn circle(&mut self, c: (f64, f64), radius: f64, width: f64, colour: Colour) {
        if !(c.0.is_finite() && c.1.is_finite()) {
            return;
        }
        let r_out = radius + width / 2.0 + 1.0;
        #[expect(
            clippy::cast_possible_truncation,
            reason = "the value fits the narrower type here"
        )]
        let (x0, x1, y0, y1) = (
            (c.0 - r_out).floor() as i64,
            (c.0 + r_out).ceil() as i64,
            (c.1 - r_out).floor() as i64,
            (c.1 + r_out).ceil() as i64,
        );
        for y in y0..=y1 {
            for x in x0..=x1 {
                #[expect(
                    clippy::cast_precision_loss,
                    reason = "counts and indices stay far below 2^52"
                )]
                let d = ((x as f64 + 0.5 - c.0).powi(2) + (y as f64 + 0.5 - c.1).powi(2)).sqrt();
                self.blend(x, y, colour, width / 2.0 + 0.5 - (d - radius).abs());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_cover_the_pixels_they_should() {
        let mut c = Canvas::new(40, 40, [255, 255, 255, 255]);
        c.line((5.0, 5.0), (35.0, 5.0), 2.0, [0, 0, 255, 255]);
        assert_eq!(c.image.get_pixel(20, 4).0, [0, 0, 255, 255], "on the line");
        assert_eq!(
            c.image.get_pixel(20, 10).0,
            [255, 255, 255, 255],
            "off the line"
        );
        c.disc((20.0, 25.0), 5.0, [255, 0, 0, 255]);
        assert_eq!(c.image.get_pixel(20, 25).0, [255, 0, 0, 255]);
        assert_eq!(c.image.get_pixel(20, 32).0, [255, 255, 255, 255]);
        c.dashed_line((0.0, 38.0), (40.0, 38.0), 2.0, [0, 0, 0, 255], 4.0, 4.0);
        assert_eq!(c.image.get_pixel(1, 37).0[0], 0, "first dash");
        assert_eq!(c.image.get_pixel(6, 37).0[0], 255, "first gap");
    }
}
