//! The obstacle grid: one cell per bitmap pixel, the world frame of worlds/README.md
//! (x right, y up, origin at the lower-left corner), ray casting for the range
//! sensors, and exact disc–pixel tests for collisions and clearance.

use alloc::vec;
use alloc::vec::Vec;
use glam::DVec2;

use crate::base::math;

/// Obstacle pixels of a world. Outside the bitmap counts as obstacle: the arena is bounded.
#[derive(Clone, Debug, PartialEq)]
pub struct ObstacleGrid {
    width: u32,
    height: u32,
    meters_per_pixel: f64,
    cells: Vec<bool>,
}

/// What a ray saw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayHit {
    /// Distance from the ray's origin to the first obstacle, at most the range.
    pub distance: f64,
    /// Whether an obstacle was met within range.
    pub hit: bool,
}

impl ObstacleGrid {
    /// An empty grid of `width × height` pixels of `meters_per_pixel` metres.
    #[must_use]
    pub fn new(width: u32, height: u32, meters_per_pixel: f64) -> Self {
        let cells = vec![false; width as usize * height as usize];
        Self {
            width,
            height,
            meters_per_pixel,
            cells,
        }
    }

    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Metres per pixel.
    #[must_use]
    pub fn meters_per_pixel(&self) -> f64 {
        self.meters_per_pixel
    }

    /// World size in metres.
    #[must_use]
    pub fn size(&self) -> DVec2 {
        DVec2::new(f64::from(self.width), f64::from(self.height)) * self.meters_per_pixel
    }

    /// Row-major cells, row 0 at the top of the image, `true` for obstacle.
    #[must_use]
    pub fn cells(&self) -> &[bool] {
        &self.cells
    }

    /// Whether pixel (col, row) is an obstacle; outside the bitmap is.
    #[must_use]
    pub fn is_obstacle(&self, col: i64, row: i64) -> bool {
        if col < 0 || row < 0 || col >= i64::from(self.width) || row >= i64::from(self.height) {
            return true;
        }
        #[expect(
            clippy::cast_sign_loss,
            clippy::cast_possible_truncation,
            reason = "the value is not negative here; the value fits the narrower type here"
        )]
        let index = row as usize * self.width as usize + col as usize;
        self.cells[index]
    }

    /// Marks or clears pixel (col, row); outside the bitmap is ignored.
    pub fn set(&mut self, col: u32, row: u32, obstacle: bool) {
        if col < self.width && row < self.height {
            self.cells[row as usize * self.width as usize + col as usize] = obstacle;
        }
    }

    /// Centre of pixel (col, row) in world metres.
    #[must_use]
    pub fn pixel_center(&self, col: u32, row: u32) -> DVec2 {
        let s = self.meters_per_pixel;
        DVec2::new(
            (f64::from(col) + 0.5) * s,
            (f64::from(self.height) - f64::from(row) - 0.5) * s,
        )
    }

    /// The pixel holding world point `p`, as (col, row), possibly outside the bitmap.
    #[must_use]
    pub fn pixel_at(&self, p: DVec2) -> (i64, i64) {
        let s = self.meters_per_pixel;
        #[expect(
            clippy::cast_possible_truncation,
            reason = "the value fits the narrower type here"
        )]
        let col = math::floor(p.x / s) as i64;
        #[expect(
            clippy::cast_possible_truncation,
            reason = "the value fits the narrower type here"
        )]
        let row = i64::from(self.height) - 1 - math::floor(p.y / s) as i64;
        (col, row)
    }

    /// Whether world point `p` lies in an obstacle pixel (or outside the world).
    #[must_use]
    pub fn is_obstacle_at(&self, p: DVec2) -> bool {
        if !p.is_finite() {
            return true;
        }
        let (col, row) = self.pixel_at(p);
        self.is_obstacle(col, row)
    }

    /// Casts a ray from `origin` along unit `dir` up to `range` metres through
    /// the grid (Amanatides & Woo's DDA) and returns the distance to the first
    /// obstacle pixel. A ray starting inside an obstacle reads 0; an obstacle
    /// whose edge lies exactly at `range` is met. A ray through a pixel's
    /// corner exactly crosses the horizontal edge first: it enters the pixel
    /// above or below before the one beside.
    #[must_use]
    pub fn raycast(&self, origin: DVec2, dir: DVec2, range: f64) -> RayHit {
        let miss = RayHit {
            distance: range,
            hit: false,
        };
        if !origin.is_finite() || !dir.is_finite() {
            return RayHit {
                distance: 0.0,
                hit: true,
            };
        }
        let s = self.meters_per_pixel;
        // Grid coordinates with y growing upwards: gx = x/s, gy = y/s.
        let g = origin / s;
        let mut ix = math::floor(g.x);
        let mut iy = math::floor(g.y);
        let h = f64::from(self.height);
        let obstacle = |ix: f64, iy: f64| {
            #[expect(
                clippy::cast_possible_truncation,
                reason = "the value fits the narrower type here"
            )]
            let (col, row) = (ix as i64, (h - 1.0 - iy) as i64);
            self.is_obstacle(col, row)
        };
        if obstacle(ix, iy) {
            return RayHit {
                distance: 0.0,
                hit: true,
            };
        }
        let step_x = if dir.x > 0.0 { 1.0 } else { -1.0 };
        let step_y = if dir.y > 0.0 { 1.0 } else { -1.0 };
        // Distance (in metres along the ray) to the next vertical / horizontal cell edge.
        let next_edge = |i: f64, gc: f64, d: f64, step: f64| {
            if d == 0.0 {
                f64::INFINITY
            } else {
                let edge = if step > 0.0 { i + 1.0 } else { i };
                (edge - gc) * s / d
            }
        };
        let mut t_x = next_edge(ix, g.x, dir.x, step_x);
        let mut t_y = next_edge(iy, g.y, dir.y, step_y);
        let dt_x = if dir.x == 0.0 {
            f64::INFINITY
        } else {
            s / math::abs(dir.x)
        };
        let dt_y = if dir.y == 0.0 {
            f64::INFINITY
        } else {
            s / math::abs(dir.y)
        };
        loop {
            let t = if t_x < t_y {
                ix += step_x;
                let t = t_x;
                t_x += dt_x;
                t
            } else {
                iy += step_y;
                let t = t_y;
                t_y += dt_y;
                t
            };
            if t > range {
                return miss;
            }
            if obstacle(ix, iy) {
                return RayHit {
                    distance: t.max(0.0),
                    hit: true,
                };
            }
        }
    }

    /// Distance from `p` to the nearest point of obstacle pixel (col, row).
    fn distance_to_pixel(&self, p: DVec2, col: i64, row: i64) -> f64 {
        let s = self.meters_per_pixel;
        #[expect(
            clippy::cast_precision_loss,
            reason = "counts and indices stay far below 2^52"
        )]
        let (x0, y0) = (
            col as f64 * s,
            (f64::from(self.height) - 1.0 - row as f64) * s,
        );
        let dx = (x0 - p.x).max(p.x - (x0 + s)).max(0.0);
        let dy = (y0 - p.y).max(p.y - (y0 + s)).max(0.0);
        math::sqrt(dx * dx + dy * dy)
    }

    /// Distance from `p` to the nearest obstacle pixel within `search` metres,
    /// or `None` if there is none that close. Outside the bitmap counts.
    #[must_use]
    pub fn nearest_obstacle(&self, p: DVec2, search: f64) -> Option<f64> {
        if !p.is_finite() {
            return Some(0.0);
        }
        let (c0, r0) = self.pixel_at(p - DVec2::splat(search));
        let (c1, r1) = self.pixel_at(p + DVec2::splat(search));
        // Clamp the window to one pixel beyond the bitmap: further outside adds nothing nearer.
        let (c0, c1) = (c0.max(-1), c1.min(i64::from(self.width)));
        let (r_top, r_bottom) = (r1.max(-1), r0.min(i64::from(self.height)));
        let mut best: Option<f64> = None;
        for row in r_top..=r_bottom {
            for col in c0..=c1 {
                if self.is_obstacle(col, row) {
                    let d = self.distance_to_pixel(p, col, row);
                    if d <= search && best.is_none_or(|b| d < b) {
                        best = Some(d);
                    }
                }
            }
        }
        best
    }

    /// Whether a disc of `radius` at `center` overlaps any obstacle pixel.
    #[must_use]
    pub fn disc_touches_obstacle(&self, center: DVec2, radius: f64) -> bool {
        self.nearest_obstacle(center, radius).is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walled() -> ObstacleGrid {
        // 20 × 10 pixels of 0.5 m; a wall in column 15.
        let mut g = ObstacleGrid::new(20, 10, 0.5);
        for row in 0..10 {
            g.set(15, row, true);
        }
        g
    }

    #[test]
    fn pixel_centres_follow_the_world_frame() {
        let g = walled();
        assert_eq!(
            g.pixel_center(0, 9),
            DVec2::new(0.25, 0.25),
            "bottom-left pixel"
        );
        assert_eq!(
            g.pixel_center(0, 0),
            DVec2::new(0.25, 4.75),
            "row 0 is the top"
        );
        assert_eq!(g.pixel_at(DVec2::new(0.25, 4.75)), (0, 0));
    }

    #[test]
    fn ray_measures_distance_to_wall_in_any_direction() {
        let g = walled();
        let hit = g.raycast(DVec2::new(2.0, 2.6), DVec2::X, 10.0);
        assert!(hit.hit);
        assert!(
            (hit.distance - 5.5).abs() < 1e-12,
            "wall face at x = 7.5: {}",
            hit.distance
        );
        // Diagonal: reaches x = 7.5 after 5.5 / cos 45°.
        let d = DVec2::new(1.0, 1.0).normalize();
        let hit = g.raycast(DVec2::new(2.0, 0.1), d, 20.0);
        assert!(hit.hit && hit.distance < 5.5 * core::f64::consts::SQRT_2 + 1e-9);
        // Out of range: a miss at the range.
        let miss = g.raycast(DVec2::new(2.0, 2.6), DVec2::X, 3.0);
        assert_eq!(
            miss,
            RayHit {
                distance: 3.0,
                hit: false
            }
        );
        // Leftwards the bitmap edge is a wall at x = 0.
        let edge = g.raycast(DVec2::new(2.0, 2.6), -DVec2::X, 10.0);
        assert!(edge.hit && (edge.distance - 2.0).abs() < 1e-12);
    }

    #[test]
    fn ray_from_inside_an_obstacle_reads_zero() {
        let g = walled();
        let hit = g.raycast(DVec2::new(7.7, 2.0), DVec2::X, 4.0);
        assert_eq!(
            hit,
            RayHit {
                distance: 0.0,
                hit: true
            }
        );
    }

    #[test]
    fn disc_contact_and_nearest_obstacle_are_exact() {
        let g = walled();
        assert!(!g.disc_touches_obstacle(DVec2::new(7.0, 2.0), 0.49));
        assert!(g.disc_touches_obstacle(DVec2::new(7.0, 2.0), 0.51));
        let d = g.nearest_obstacle(DVec2::new(6.0, 2.0), 3.0);
        assert!(d.is_some_and(|d| (d - 1.5).abs() < 1e-12));
        assert_eq!(g.nearest_obstacle(DVec2::new(3.0, 2.5), 1.0), None);
    }

    /// 30 × 20 pixels of 0.25 m, about one in six an obstacle (a fixed pattern).
    fn scattered() -> ObstacleGrid {
        let mut g = ObstacleGrid::new(30, 20, 0.25);
        let mut x = 99_u32;
        for row in 0..20 {
            for col in 0..30 {
                x = x.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                if (x >> 16) % 6 == 0 {
                    g.set(col, row, true);
                }
            }
        }
        g
    }

    #[test]
    fn a_ray_stops_where_a_fine_march_along_it_first_enters_an_obstacle() {
        let g = scattered();
        let mut rng = crate::base::rng::Rng::new(4);
        let step = 1e-3;
        let mut hits = 0;
        for k in 0..400 {
            let origin = DVec2::new(rng.uniform(0.0, 7.5), rng.uniform(0.0, 5.0));
            if g.is_obstacle_at(origin) {
                continue;
            }
            // Every fifth ray along an axis or a diagonal, the rest at random.
            let angle = if k % 5 == 0 {
                f64::from(k / 5 % 8) * core::f64::consts::FRAC_PI_4
            } else {
                rng.uniform(-4.0, 4.0)
            };
            let dir = DVec2::new(angle.cos(), angle.sin());
            let range = rng.uniform(0.3, 6.0);
            let hit = g.raycast(origin, dir, range);
            let entered = (0..=6000)
                .map(|i| f64::from(i) * step)
                .take_while(|&t| t <= range)
                .find(|&t| g.is_obstacle_at(origin + dir * t));
            match entered {
                Some(t) => {
                    hits += 1;
                    assert!(hit.hit, "{origin} along {angle}: obstacle at {t}, not seen");
                    assert!(
                        hit.distance <= t + 1e-9 && hit.distance > t - step - 1e-9,
                        "{origin} along {angle}: {} vs {t}",
                        hit.distance
                    );
                }
                None => assert!(
                    !hit.hit && hit.distance == range || hit.hit && hit.distance > range - step,
                    "{origin} along {angle}: {hit:?} where the march found nothing"
                ),
            }
        }
        assert!(hits > 150, "most rays hit something: {hits}");
    }

    #[test]
    fn the_nearest_obstacle_is_the_closest_pixel_by_brute_force() {
        let g = scattered();
        let s = g.meters_per_pixel();
        let mut rng = crate::base::rng::Rng::new(8);
        for _ in 0..300 {
            let p = DVec2::new(rng.uniform(-0.5, 8.0), rng.uniform(-0.5, 5.5));
            let search = rng.uniform(0.05, 1.5);
            // Every obstacle pixel, and the ring of pixels just outside the bitmap.
            let mut best = f64::INFINITY;
            for row in -1..=20 {
                for col in -1..=30 {
                    if g.is_obstacle(col, row) {
                        #[expect(clippy::cast_precision_loss, reason = "small indices")]
                        let lo = DVec2::new(col as f64 * s, (19 - row) as f64 * s);
                        let d = (p - p.clamp(lo, lo + DVec2::splat(s))).length();
                        best = best.min(d);
                    }
                }
            }
            let want = (best <= search).then_some(best);
            let got = g.nearest_obstacle(p, search);
            match (got, want) {
                (Some(a), Some(b)) => assert!((a - b).abs() < 1e-12, "{p}: {a} vs {b}"),
                (a, b) => assert_eq!(a, b, "{p} within {search}"),
            }
            assert_eq!(g.disc_touches_obstacle(p, search), want.is_some());
        }
        assert_eq!(g.nearest_obstacle(DVec2::NAN, 1.0), Some(0.0));
    }

    #[test]
    fn setting_a_pixel_off_the_bitmap_changes_nothing_and_does_not_wrap() {
        let mut grid = ObstacleGrid::new(4, 3, 0.1);
        // One past the last column would be row 1's first pixel, one past
        // the last row past the end: both ignored.
        grid.set(4, 0, true);
        grid.set(0, 3, true);
        grid.set(u32::MAX, u32::MAX, true);
        for row in 0..3 {
            for col in 0..4 {
                assert!(!grid.is_obstacle(col, row), "({col}, {row})");
            }
        }
        grid.set(3, 2, true);
        assert!(grid.is_obstacle(3, 2), "the last pixel is on the bitmap");
    }

    #[test]
    fn a_ray_with_a_non_finite_origin_or_direction_reads_a_hit_at_zero() {
        let grid = ObstacleGrid::new(40, 40, 0.1);
        let (fine, east) = (DVec2::new(2.0, 2.0), DVec2::new(1.0, 0.0));
        let clear = grid.raycast(fine, east, 1.0);
        assert!(!clear.hit, "an empty grid lets a good ray through");
        for (origin, dir) in [
            (DVec2::new(f64::NAN, 2.0), east),
            (fine, DVec2::new(f64::INFINITY, 0.0)),
            (DVec2::splat(f64::NAN), DVec2::splat(f64::NAN)),
        ] {
            let hit = grid.raycast(origin, dir, 1.0);
            assert!(
                hit.hit && hit.distance == 0.0,
                "{origin} along {dir}: {hit:?}"
            );
        }
    }

    /// An obstacle at exactly the range is met: at 0.5 m a pixel the DDA's
    /// steps are exact, and from (0.5, 2.25) m along +x the face of column 9
    /// is 9 · 0.5 − 0.5 = 4 m away.
    #[test]
    fn an_obstacle_at_exactly_the_range_is_met() {
        let mut g = ObstacleGrid::new(20, 10, 0.5);
        for row in 0..10 {
            g.set(9, row, true);
        }
        let (origin, dir) = (DVec2::new(0.5, 2.25), DVec2::X);
        let met = RayHit {
            distance: 4.0,
            hit: true,
        };
        assert_eq!(g.raycast(origin, dir, 4.0), met);
        assert_eq!(g.raycast(origin, dir, 8.0), met);
        let short = RayHit {
            distance: 3.75,
            hit: false,
        };
        assert_eq!(g.raycast(origin, dir, 3.75), short);
    }

    /// A ray at 45° from a pixel's centre runs through pixel corners exactly
    /// (both axes' edges at the same distance, 0.25 √2 m at 0.5 m a pixel):
    /// it crosses into the pixel above first, so an obstacle there is met at
    /// the corner and one beside the corner is passed.
    #[test]
    fn through_a_corner_the_ray_enters_the_pixel_above_first() {
        let origin = DVec2::new(0.25, 0.25);
        let dir = DVec2::splat(core::f64::consts::FRAC_1_SQRT_2);
        // Pixel (0, 0) is the bottom-left one: row 9 of ten.
        let mut above = ObstacleGrid::new(10, 10, 0.5);
        above.set(0, 8, true);
        let hit = above.raycast(origin, dir, 2.0);
        assert!(
            hit.hit && (hit.distance - 0.25 * 2f64.sqrt()).abs() < 1e-12,
            "{hit:?}"
        );
        let mut beside = ObstacleGrid::new(10, 10, 0.5);
        beside.set(1, 9, true);
        let miss = RayHit {
            distance: 2.0,
            hit: false,
        };
        assert_eq!(beside.raycast(origin, dir, 2.0), miss);
    }
}
