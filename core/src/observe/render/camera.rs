//! The camera: which part of the world a drawing shows and at what scale —
//! world metres (y up) to pixels (y down) and back, with zoom about a point
//! and pan kept within reach of the world.

use glam::DVec2;

/// How far in a camera may zoom, as a multiple of the whole-world scale.
pub const MAX_ZOOM: f64 = 64.0;

/// World metres to pixels of a `width` × `height` pixel surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Pixels per metre.
    pub scale: f64,
    /// The world point at the surface's top-left corner.
    pub top_left: DVec2,
    /// Surface width in pixels.
    pub width: f64,
    /// Surface height in pixels.
    pub height: f64,
    /// The world's size in metres (the pan bounds).
    pub world: DVec2,
}

impl Camera {
    /// The whole `world` (metres) on a `width` × `height` pixel surface, as
    /// large as fits, centred.
    #[must_use]
    pub fn fit(world: DVec2, width: f64, height: f64) -> Self {
        let scale = fit_scale(world, width, height);
        let mut c = Self {
            scale,
            top_left: DVec2::new(0.0, world.y),
            width,
            height,
            world,
        };
        c.centre_on(world / 2.0);
        c
    }

    /// Pixel position of world point `p`.
    #[must_use]
    pub fn to_px(&self, p: DVec2) -> DVec2 {
        DVec2::new(
            (p.x - self.top_left.x) * self.scale,
            (self.top_left.y - p.y) * self.scale,
        )
    }

    /// Pixel position of world point (`x`, `y`) given in `f32`.
    #[must_use]
    pub fn to_px_f32(&self, x: f32, y: f32) -> DVec2 {
        self.to_px(DVec2::new(f64::from(x), f64::from(y)))
    }

    /// World point at pixel `px`.
    #[must_use]
    pub fn to_world(&self, px: DVec2) -> DVec2 {
        DVec2::new(
            self.top_left.x + px.x / self.scale,
            self.top_left.y - px.y / self.scale,
        )
    }

    /// How many times closer than the whole-world view.
    #[must_use]
    pub fn zoom(&self) -> f64 {
        self.scale / fit_scale(self.world, self.width, self.height)
    }

    /// Zooms by `factor` keeping the world point under pixel `px` where it is;
    /// the zoom stays between the whole world and [`MAX_ZOOM`] times closer.
    pub fn zoom_at(&mut self, px: DVec2, factor: f64) {
        if !(factor.is_finite() && factor > 0.0 && px.is_finite()) {
            return;
        }
        let fit = fit_scale(self.world, self.width, self.height);
        let anchor = self.to_world(px);
        self.scale = (self.scale * factor).clamp(fit, fit * MAX_ZOOM);
        self.top_left = DVec2::new(anchor.x - px.x / self.scale, anchor.y + px.y / self.scale);
        self.keep_in_view();
    }

    /// Moves the view by `delta` pixels (dragging the world along).
    pub fn pan_px(&mut self, delta: DVec2) {
        if !delta.is_finite() {
            return;
        }
        self.top_left += DVec2::new(-delta.x, delta.y) / self.scale;
        self.keep_in_view();
    }

    /// Puts world point `p` at the surface's centre (as far as the bounds allow).
    pub fn centre_on(&mut self, p: DVec2) {
        let half = DVec2::new(self.width, -self.height) / (2.0 * self.scale);
        self.top_left = p - half;
        self.keep_in_view();
    }

    /// The visible world rectangle: (min corner, max corner) in metres.
    #[must_use]
    pub fn visible(&self) -> (DVec2, DVec2) {
        let a = self.to_world(DVec2::ZERO);
        let b = self.to_world(DVec2::new(self.width, self.height));
        (a.min(b), a.max(b))
    }

    /// Keeps the world on the surface: along an axis where the world is
    /// smaller than the view it is centred, else no edge of the view may pass
    /// the world's edge.
    fn keep_in_view(&mut self) {
        let view = DVec2::new(self.width, self.height) / self.scale;
        let clamp_axis = |start: f64, view: f64, world: f64| {
            if view >= world {
                (world - view) / 2.0
            } else {
                start.clamp(0.0, world - view)
            }
        };
        let left = clamp_axis(self.top_left.x, view.x, self.world.x);
        // The top edge's distance below the world's top.
        let down = clamp_axis(self.world.y - self.top_left.y, view.y, self.world.y);
        self.top_left = DVec2::new(left, self.world.y - down);
    }
}

/// The scale at which the whole world just fits.
fn fit_scale(world: DVec2, width: f64, height: f64) -> f64 {
    let s = (width / world.x).min(height / world.y);
    if s.is_finite() && s > 0.0 {
        s
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DVec2, b: DVec2) -> bool {
        (a - b).length() < 1e-9
    }

    #[test]
    fn a_fitted_camera_maps_the_world_corners_to_the_surface_corners() {
        let c = Camera::fit(DVec2::new(60.0, 40.0), 600.0, 400.0);
        assert!(close(c.to_px(DVec2::new(0.0, 40.0)), DVec2::ZERO));
        assert!(close(
            c.to_px(DVec2::new(60.0, 0.0)),
            DVec2::new(600.0, 400.0)
        ));
        let p = DVec2::new(12.5, 31.0);
        assert!(close(c.to_world(c.to_px(p)), p));
        assert!((c.zoom() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn zoom_keeps_the_point_under_the_cursor_and_stays_in_bounds() {
        let mut c = Camera::fit(DVec2::new(60.0, 40.0), 600.0, 400.0);
        let cursor = DVec2::new(150.0, 100.0);
        let before = c.to_world(cursor);
        c.zoom_at(cursor, 4.0);
        assert!((c.zoom() - 4.0).abs() < 1e-12);
        assert!(close(c.to_world(cursor), before));
        // Far out is the whole world, far in stops at MAX_ZOOM.
        c.zoom_at(cursor, 1e-3);
        assert!((c.zoom() - 1.0).abs() < 1e-12);
        c.zoom_at(cursor, 1e6);
        assert!((c.zoom() - MAX_ZOOM).abs() < 1e-9);
        // Bad input changes nothing.
        let kept = c;
        c.zoom_at(cursor, f64::NAN);
        c.pan_px(DVec2::new(f64::INFINITY, 0.0));
        assert_eq!(c, kept);
    }

    #[test]
    fn pan_moves_the_world_with_the_pointer_and_stops_at_its_edges() {
        let mut c = Camera::fit(DVec2::new(60.0, 40.0), 600.0, 400.0);
        c.zoom_at(DVec2::new(300.0, 200.0), 2.0);
        let p = DVec2::new(30.0, 20.0);
        let before = c.to_px(p);
        c.pan_px(DVec2::new(50.0, -20.0));
        assert!(close(c.to_px(p), before + DVec2::new(50.0, -20.0)));
        c.pan_px(DVec2::new(1e6, 1e6));
        let (lo, hi) = c.visible();
        assert!(lo.x >= -1e-9 && lo.y >= -1e-9 && hi.x <= 60.0 + 1e-9 && hi.y <= 40.0 + 1e-9);
        // Dragged right and down as far as it goes: the world's top-left corner shows.
        assert!(close(lo, DVec2::new(0.0, 20.0)) && close(hi, DVec2::new(30.0, 40.0)));
    }

    #[test]
    fn a_world_narrower_than_the_surface_is_centred() {
        let c = Camera::fit(DVec2::new(10.0, 40.0), 600.0, 400.0);
        assert!((c.scale - 10.0).abs() < 1e-12);
        let left = c.to_px(DVec2::new(0.0, 40.0));
        assert!((left.x - 250.0).abs() < 1e-9 && left.y.abs() < 1e-9);
    }

    #[test]
    fn centring_shows_the_point_mid_surface_and_a_degenerate_world_still_draws() {
        let mut c = Camera::fit(DVec2::new(60.0, 40.0), 600.0, 400.0);
        assert_eq!(c.visible(), (DVec2::ZERO, DVec2::new(60.0, 40.0)));
        c.zoom_at(DVec2::ZERO, 3.0);
        c.centre_on(DVec2::new(25.0, 15.0));
        assert!(close(
            c.to_px(DVec2::new(25.0, 15.0)),
            DVec2::new(300.0, 200.0)
        ));
        assert_eq!(c.to_px_f32(2.5, 4.0), c.to_px(DVec2::new(2.5, 4.0)));
        // Near an edge the view stops at it instead.
        c.centre_on(DVec2::new(1.0, 39.0));
        assert!(close(c.visible().0, DVec2::new(0.0, 40.0 - 40.0 / 3.0)));
        let kept = c;
        c.zoom_at(DVec2::new(10.0, 10.0), 0.0);
        c.zoom_at(DVec2::new(10.0, 10.0), -2.0);
        c.zoom_at(DVec2::new(f64::NAN, 10.0), 2.0);
        assert_eq!(
            c, kept,
            "a zoom by nothing, backwards or about no point changes nothing"
        );
        let flat = Camera::fit(DVec2::new(0.0, 0.0), 600.0, 400.0);
        assert_eq!(flat.scale, 1.0, "no world to fit: one pixel a metre");
    }

    #[test]
    fn a_wide_world_fits_its_width_and_pans_stop_at_the_far_edges_too() {
        // 100 × 10 m on 600 × 400 px: the width decides (6 px a metre), and
        // the 60 px tall world sits mid-height.
        let c = Camera::fit(DVec2::new(100.0, 10.0), 600.0, 400.0);
        assert!((c.scale - 6.0).abs() < 1e-12);
        assert!(close(
            c.to_px(DVec2::new(0.0, 10.0)),
            DVec2::new(0.0, 170.0)
        ));
        // Dragged left and up as far as it goes: the bottom-right corner shows.
        let mut c = Camera::fit(DVec2::new(60.0, 40.0), 600.0, 400.0);
        c.zoom_at(DVec2::new(300.0, 200.0), 2.0);
        c.pan_px(DVec2::new(-1e6, -1e6));
        let (lo, hi) = c.visible();
        assert!(close(lo, DVec2::new(30.0, 0.0)) && close(hi, DVec2::new(60.0, 20.0)));
        // A surface of no width: one pixel a metre, not none.
        assert_eq!(Camera::fit(DVec2::new(60.0, 40.0), 0.0, 400.0).scale, 1.0);
    }

    /// Where the fallback scale leaves the world overflowing the surface,
    /// the fitted camera is centred on the world's middle. A surface of no
    /// width at one pixel a metre is a view 0 m wide and 400 m tall: across,
    /// the view sits at the middle, x = 60 / 2 = 30 m; up, the 40 m world is
    /// centred in it, so the top edge is (400 − 40) / 2 = 180 m above the
    /// world's top, at y = 220 m.
    #[test]
    fn a_fitted_camera_that_cannot_show_the_whole_world_shows_its_middle() {
        let c = Camera::fit(DVec2::new(60.0, 40.0), 0.0, 400.0);
        assert_eq!(c.top_left, DVec2::new(30.0, 220.0));
    }
}
