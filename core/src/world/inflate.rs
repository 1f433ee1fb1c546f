//! The obstacle grid inflated by a radius: a cell is blocked when an
//! obstacle pixel lies within the radius of its centre — where a body of that
//! radius centred there would touch an obstacle. Kept exact under painting by
//! counting, per cell, the obstacle pixels within reach. Version III's line of
//! sight and the navigation field both read it.

use alloc::vec::Vec;
use glam::DVec2;

use crate::base::limits::{Exceeded, Limit};
use crate::world::grid::ObstacleGrid;

/// An obstacle grid grown by a radius.
#[derive(Clone, Debug, PartialEq)]
pub struct InflatedGrid {
    /// Blocked cells, in the geometry of the base grid (outside counts as blocked).
    pub grid: ObstacleGrid,
    /// Per cell: obstacle pixels within reach of its centre.
    counts: Vec<u32>,
    /// The cells within reach of a pixel, as (column, row) offsets.
    offsets: Vec<(i32, i32)>,
    radius: f64,
}

impl InflatedGrid {
    /// `base` grown by `radius` metres.
    ///
    /// Each cell's count is summed row by row over the disc from prefix sums
    /// of the base rows: O(cells × disc rows) whatever the obstacles, where
    /// painting every obstacle pixel in turn would cost a whole disc per pixel.
    ///
    /// # Errors
    /// [`Limit::GrownRadiusPixels`] when `radius` is over that many pixels
    /// (or not a finite number ≥ 0): checked before anything is allocated.
    pub fn new(base: &ObstacleGrid, radius: f64) -> Result<Self, Exceeded> {
        let pixels = radius / base.meters_per_pixel();
        let bound = Limit::GrownRadiusPixels;
        if !(pixels >= 0.0 && pixels <= bound.max_f64()) {
            #[expect(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                reason = "saturating: the value is only reported"
            )]
            let value = if pixels.is_nan() {
                u64::MAX
            } else {
                pixels as u64
            };
            return Err(Exceeded {
                limit: bound,
                value: value.max(bound.max() + 1),
            });
        }
        let (w, h) = (base.width() as usize, base.height() as usize);
        let offsets = disc_offsets(pixels);
        let spans = row_spans(&offsets);
        // prefix[r * (w + 1) + c]: obstacle pixels of row r left of column c
        // (at most MAX_SIDE, so u16 holds it).
        let mut prefix = alloc::vec![0u16; (w + 1) * h];
        for (r, row) in base.cells().chunks_exact(w.max(1)).take(h).enumerate() {
            let out = &mut prefix[r * (w + 1)..(r + 1) * (w + 1)];
            for (c, &o) in row.iter().enumerate() {
                out[c + 1] = out[c] + u16::from(o);
            }
        }
        let mut counts = alloc::vec![0u32; w * h];
        let mut grid = ObstacleGrid::new(base.width(), base.height(), base.meters_per_pixel());
        for r in 0..h {
            for c in 0..w {
                let mut n = 0u32;
                for &(dr, half) in &spans {
                    let Some(rr) = r.checked_add_signed(dr as isize).filter(|&rr| rr < h) else {
                        continue;
                    };
                    let lo = c.saturating_sub(half);
                    let hi = (c + half + 1).min(w);
                    let row = &prefix[rr * (w + 1)..];
                    n += u32::from(row[hi] - row[lo]);
                }
                counts[r * w + c] = n;
                if n > 0 {
                    #[expect(
                        clippy::cast_possible_truncation,
                        reason = "cell indices fit u32 (bitmap sides are bounded)"
                    )]
                    grid.set(c as u32, r as u32, true);
                }
            }
        }
        Ok(Self {
            grid,
            counts,
            offsets,
            radius,
        })
    }

    /// The radius grown by, metres.
    #[must_use]
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Base pixel (`col`, `row`) became an obstacle (`true`) or free: the
    /// cells within reach follow. Call only on a real change.
    pub fn changed(&mut self, col: u32, row: u32, obstacle: bool) {
        let (w, h) = (i64::from(self.grid.width()), i64::from(self.grid.height()));
        for &(dc, dr) in &self.offsets {
            let (c, r) = (
                i64::from(col) + i64::from(dc),
                i64::from(row) + i64::from(dr),
            );
            if c < 0 || r < 0 || c >= w || r >= h {
                continue;
            }
            #[expect(
                clippy::cast_sign_loss,
                clippy::cast_possible_truncation,
                reason = "checked to lie inside the grid"
            )]
            let (c, r) = (c as u32, r as u32);
            let i = r as usize * self.grid.width() as usize + c as usize;
            if obstacle {
                self.counts[i] += 1;
            } else {
                self.counts[i] = self.counts[i].saturating_sub(1);
            }
            self.grid.set(c, r, self.counts[i] > 0);
        }
    }

    /// Whether the straight segment from `a` to `b` crosses no blocked cell
    /// (the cell of `a` itself excepted: a body resting against a wall still
    /// sees along it).
    #[must_use]
    pub fn sees(&self, a: DVec2, b: DVec2) -> bool {
        let d = b - a;
        let len = crate::base::math::length(d);
        if !(len.is_finite()) {
            return false;
        }
        if len < 1e-12 {
            return true;
        }
        let dir = d / len;
        // Step off a's own cell: start the cast at the edge of the cell it is in.
        let hit = self.grid.raycast(a, dir, len);
        if hit.hit && hit.distance == 0.0 {
            let s = self.grid.meters_per_pixel();
            let skip = (1.5 * s).min(len);
            let rest = self.grid.raycast(a + dir * skip, dir, len - skip);
            return !rest.hit;
        }
        !hit.hit
    }
}

/// What Version III and the navigation field know of free space: the grid
/// grown by the body radius, and for Version III by the radius plus its
/// hysteresis margin.
#[derive(Clone, Debug, PartialEq)]
pub struct FreeSpace {
    /// Grown by the body radius.
    pub body: InflatedGrid,
    /// Grown by the radius plus `tracking.v3_margin` (Version III only).
    pub margin: Option<InflatedGrid>,
}

impl FreeSpace {
    /// The free space `config`'s tracking mode needs, if any.
    ///
    /// # Errors
    /// A grown radius over [`Limit::GrownRadiusPixels`] (a validated
    /// configuration never has one).
    pub fn for_config(
        grid: &ObstacleGrid,
        config: &crate::base::config::Config,
    ) -> Result<Option<Self>, Exceeded> {
        use crate::base::config::TrackingMode;
        let r = config.robot.radius;
        Ok(match config.tracking.mode {
            TrackingMode::V3 => Some(Self {
                body: InflatedGrid::new(grid, r)?,
                margin: Some(InflatedGrid::new(grid, r + config.tracking.v3_margin)?),
            }),
            TrackingMode::Navigation => Some(Self {
                body: InflatedGrid::new(grid, r)?,
                margin: None,
            }),
            TrackingMode::Off | TrackingMode::V1 | TrackingMode::V2 => None,
        })
    }

    /// Whether this free space is what `config` asks for (same radii and mode).
    #[must_use]
    pub fn fits(
        this: Option<&Self>,
        grid: &ObstacleGrid,
        config: &crate::base::config::Config,
    ) -> bool {
        let Ok(wanted) =
            Self::for_config(&ObstacleGrid::new(1, 1, grid.meters_per_pixel()), config)
        else {
            return false;
        };
        match (this, wanted) {
            (None, None) => true,
            (Some(a), Some(b)) => {
                a.body.radius == b.body.radius
                    && a.margin.as_ref().map(InflatedGrid::radius)
                        == b.margin.as_ref().map(InflatedGrid::radius)
            }
            _ => false,
        }
    }

    /// Base pixel (`col`, `row`) changed.
    pub fn changed(&mut self, col: u32, row: u32, obstacle: bool) {
        self.body.changed(col, row, obstacle);
        if let Some(m) = &mut self.margin {
            m.changed(col, row, obstacle);
        }
    }

    /// Whether a body at `a` sees `b` along a corridor of its width (or,
    /// `wide`, of its width plus the margin).
    #[must_use]
    pub fn sees(&self, a: DVec2, b: DVec2, wide: bool) -> bool {
        match (&self.margin, wide) {
            (Some(m), true) => m.sees(a, b),
            _ => self.body.sees(a, b),
        }
    }
}

/// The disc of `offsets` row by row: for each row offset, the half-width of
/// its span of columns (each row of the disc is one span about 0, since the
/// test of [`disc_offsets`] grows with |column|).
fn row_spans(offsets: &[(i32, i32)]) -> Vec<(i32, usize)> {
    let mut spans: Vec<(i32, usize)> = Vec::new();
    for &(dc, dr) in offsets {
        let half = dc.unsigned_abs() as usize;
        match spans.iter_mut().find(|(r, _)| *r == dr) {
            Some((_, h)) => *h = (*h).max(half),
            None => spans.push((dr, half)),
        }
    }
    spans
}

/// Offsets of the cells whose centre lies within `r` pixels of some point of
/// the origin pixel (the square [−½, ½]²).
fn disc_offsets(r: f64) -> Vec<(i32, i32)> {
    #[expect(
        clippy::cast_possible_truncation,
        reason = "at most MAX_GROWN_RADIUS_PX, checked by the caller"
    )]
    let reach = crate::base::math::ceil(r + 0.5) as i32;
    let mut out = Vec::new();
    for dr in -reach..=reach {
        for dc in -reach..=reach {
            let gap = |d: i32| (f64::from(d.abs()) - 0.5).max(0.0);
            let (gx, gy) = (gap(dc), gap(dr));
            if gx * gx + gy * gy <= r * r {
                out.push((dc, dr));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pixel_grows_into_a_disc_and_shrinks_back_when_erased() {
        let mut base = ObstacleGrid::new(40, 40, 0.1);
        base.set(20, 20, true);
        let mut g = InflatedGrid::new(&base, 0.25).expect("a small radius");
        let blocked = |g: &InflatedGrid| g.grid.cells().iter().filter(|&&b| b).count();
        // Cells whose centre is within 2.5 px of the pixel's square: a rounded 5×5 block plus arms.
        let n = blocked(&g);
        assert!((25..=49).contains(&n), "{n} cells");
        assert!(g.grid.is_obstacle(22, 20) && !g.grid.is_obstacle(24, 20));
        // The same count as building from scratch, after painting and erasing.
        base.set(21, 20, true);
        g.changed(21, 20, true);
        assert_eq!(g, InflatedGrid::new(&base, 0.25).expect("a small radius"));
        base.set(21, 20, false);
        g.changed(21, 20, false);
        assert_eq!(g, InflatedGrid::new(&base, 0.25).expect("a small radius"));
    }

    #[test]
    fn line_of_sight_is_blocked_by_a_wall_grown_by_the_radius() {
        let mut base = ObstacleGrid::new(100, 100, 0.1);
        for row in 0..70 {
            base.set(50, row, true);
        }
        let g = InflatedGrid::new(&base, 0.3).expect("a small radius");
        // Across the wall: blocked; past its end (y < 3 m, rows ≥ 70) with room: clear.
        assert!(!g.sees(DVec2::new(2.0, 6.0), DVec2::new(8.0, 6.0)));
        assert!(g.sees(DVec2::new(2.0, 1.5), DVec2::new(8.0, 1.5)));
        // Grazing the wall's end closer than the radius: blocked.
        assert!(!g.sees(DVec2::new(2.0, 3.15), DVec2::new(8.0, 3.15)));
        assert!(g.sees(DVec2::new(1.0, 1.0), DVec2::new(1.0, 1.0)));
    }

    /// A body resting against a wall (its own cell blocked) sees away from
    /// it, but neither through a wall further on nor past the point it looks
    /// at.
    #[test]
    fn from_inside_a_wall_the_sight_starts_at_the_wall_and_ends_at_the_point() {
        let mut base = ObstacleGrid::new(100, 100, 0.1);
        let block = |base: &mut ObstacleGrid, x: f64, y: f64| {
            // Row 0 is the top: y = 10 m.
            #[expect(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                reason = "points inside the grid"
            )]
            let (col, row) = ((x * 10.0) as u32, 99 - (y * 10.0) as u32);
            base.set(col, row, true);
        };
        // A wall two pixels thick, x in [2.0, 2.2), every y.
        for row in 0..100 {
            base.set(20, row, true);
            base.set(21, row, true);
        }
        block(&mut base, 3.05, 5.05); // a post further on, at y = 5 m
        block(&mut base, 4.15, 7.05); // a post just past the point, at y = 7 m
        let g = InflatedGrid::new(&base, 0.0).expect("a small radius");
        assert_eq!(g.grid, base, "a radius of zero grows nothing");
        let at = |y: f64| DVec2::new(2.12, y);
        assert!(
            g.grid.is_obstacle_at(at(3.05)),
            "the body's own cell is in the wall"
        );
        // Away from the wall along a free row: seen.
        assert!(g.sees(at(3.05), DVec2::new(4.5, 3.05)));
        // The post at x = 3 m on the way: not seen, however close the point beyond.
        assert!(!g.sees(at(5.05), DVec2::new(4.0, 5.05)));
        assert!(!g.sees(at(5.05), DVec2::new(3.5, 5.05)));
        // The post at x = 4.1 m lies past the point at 4.05 m: seen.
        assert!(g.sees(at(7.05), DVec2::new(4.05, 7.05)));
        assert!(!g.sees(at(7.05), DVec2::new(4.5, 7.05)));
    }

    /// Only a segment shorter than 10⁻¹² m is taken as a point, seen
    /// wherever it ends; one exactly that long is cast like any other. From
    /// the bitmap's left edge, x = 0, to 10⁻¹² m past it, outside the world
    /// (a wall): not seen. The segment's length is √((10⁻¹²)²), which
    /// rounds back to 10⁻¹² exactly.
    #[test]
    fn a_segment_of_exactly_the_point_length_is_cast_not_taken_as_a_point() {
        let base = ObstacleGrid::new(20, 100, 0.1);
        let g = InflatedGrid::new(&base, 0.0).expect("a small radius");
        let a = DVec2::new(0.0, 5.0);
        let out = DVec2::new(-1e-12, 5.0);
        assert!(!g.grid.is_obstacle_at(a) && g.grid.is_obstacle_at(out));
        assert_eq!(crate::base::math::length(out - a), 1e-12);
        assert!(!g.sees(a, out));
        assert!(g.sees(a, DVec2::new(-0.5e-12, 5.0)), "shorter: a point");
    }

    /// A cell is blocked exactly when an obstacle pixel's square lies within
    /// the radius of its centre — checked cell by cell against every pixel,
    /// for radii on and off whole pixels, near the edges too, and kept so by
    /// painting and erasing in any order.
    #[test]
    fn a_cell_is_blocked_exactly_when_an_obstacle_lies_within_the_radius() {
        let mut base = ObstacleGrid::new(24, 16, 0.5);
        for (c, r) in [(0, 0), (5, 5), (6, 5), (23, 9), (12, 15), (17, 2)] {
            base.set(c, r, true);
        }
        let by_rule = |base: &ObstacleGrid, radius: f64| {
            let mut g = ObstacleGrid::new(24, 16, 0.5);
            for row in 0..16 {
                for col in 0..24 {
                    let centre = base.pixel_center(col, row);
                    let near = (0..16).any(|r| {
                        (0..24).any(|c| {
                            let lo = base.pixel_center(c, r) - DVec2::splat(0.25);
                            let gap = (centre - centre.clamp(lo, lo + DVec2::splat(0.5))).length();
                            base.is_obstacle(c.into(), r.into()) && gap <= radius
                        })
                    });
                    g.set(col, row, near);
                }
            }
            g
        };
        for radius in [0.0, 0.2, 0.5, 0.74, 1.0, 1.3] {
            let mut g = InflatedGrid::new(&base, radius).expect("a small radius");
            assert_eq!(g.radius(), radius);
            assert_eq!(g.grid, by_rule(&base, radius), "radius {radius}");
            let mut painted = base.clone();
            for (c, r, obstacle) in [
                (1, 1, true),
                (0, 0, false),
                (22, 14, true),
                (5, 5, false),
                (1, 1, false),
            ] {
                painted.set(c, r, obstacle);
                g.changed(c, r, obstacle);
                assert_eq!(
                    g.grid,
                    by_rule(&painted, radius),
                    "radius {radius} after ({c}, {r})"
                );
            }
        }
    }

    /// Built row by row from prefix sums, the grid holds the very counts that
    /// painting each obstacle pixel into an empty grid gives — so erasing
    /// later stays exact — on a crowded random grid, for radii from none to
    /// a few pixels, with discs cut by every edge.
    #[test]
    fn a_grid_built_by_rows_counts_what_painting_pixel_by_pixel_counts() {
        let mut rng = crate::base::rng::Rng::new(5);
        let mut base = ObstacleGrid::new(37, 23, 0.1);
        for r in 0..23 {
            for c in 0..37 {
                base.set(c, r, rng.uniform(0.0, 1.0) < 0.3);
            }
        }
        for radius in [0.0, 0.03, 0.17, 0.25, 0.32] {
            let built = InflatedGrid::new(&base, radius).expect("a small radius");
            let mut painted =
                InflatedGrid::new(&ObstacleGrid::new(37, 23, 0.1), radius).expect("a small radius");
            for r in 0..23 {
                for c in 0..37 {
                    if base.is_obstacle(c.into(), r.into()) {
                        painted.changed(c, r, true);
                    }
                }
            }
            assert_eq!(built, painted, "radius {radius}");
        }
    }

    /// A radius past the bound is refused before anything is allocated, by
    /// the bound's name; the bound itself is taken.
    #[test]
    fn a_radius_past_the_bound_is_refused_naming_it() {
        let base = ObstacleGrid::new(8, 8, 0.1);
        let at = InflatedGrid::new(&base, 3.2).expect("32 pixels, the bound");
        assert_eq!(at.radius(), 3.2);
        for radius in [3.21, 1e300, f64::INFINITY, f64::NAN, -0.1] {
            let e = InflatedGrid::new(&base, radius).expect_err("past the bound");
            assert_eq!(e.limit, Limit::GrownRadiusPixels, "{radius}");
            assert!(alloc::format!("{e}").contains("MAX_GROWN_RADIUS_PX"));
        }
    }

    #[test]
    fn the_free_space_follows_the_tracking_mode() {
        use crate::base::config::{Config, TrackingMode};
        let base = ObstacleGrid::new(10, 10, 0.1);
        let mut config = Config::default();
        config.robot.radius = 0.3;
        config.tracking.v3_margin = 0.2;
        for mode in [TrackingMode::Off, TrackingMode::V1, TrackingMode::V2] {
            config.tracking.mode = mode;
            assert_eq!(
                FreeSpace::for_config(&base, &config).expect("a small radius"),
                None
            );
            assert!(FreeSpace::fits(None, &base, &config));
        }
        config.tracking.mode = TrackingMode::Navigation;
        let nav = FreeSpace::for_config(&base, &config)
            .expect("a small radius")
            .expect("navigation");
        assert_eq!(
            (
                nav.body.radius(),
                nav.margin.as_ref().map(InflatedGrid::radius)
            ),
            (0.3, None)
        );
        assert!(FreeSpace::fits(Some(&nav), &base, &config));
        config.tracking.mode = TrackingMode::V3;
        let v3 = FreeSpace::for_config(&base, &config)
            .expect("a small radius")
            .expect("Version III");
        assert_eq!(v3.margin.as_ref().map(InflatedGrid::radius), Some(0.5));
        assert!(FreeSpace::fits(Some(&v3), &base, &config));
        assert!(
            !FreeSpace::fits(Some(&nav), &base, &config),
            "no margin where V3 needs one"
        );
        assert!(!FreeSpace::fits(None, &base, &config));
        config.robot.radius = 0.4;
        assert!(
            !FreeSpace::fits(Some(&v3), &base, &config),
            "another radius"
        );
        config.robot.radius = 0.3;
        config.tracking.v3_margin = 0.3;
        assert!(
            !FreeSpace::fits(Some(&v3), &base, &config),
            "another margin"
        );
        config.tracking.mode = TrackingMode::V2;
        assert!(!FreeSpace::fits(Some(&v3), &base, &config), "none wanted");
    }

    #[test]
    fn the_wide_corridor_is_the_margins_and_painting_reaches_both() {
        use crate::base::config::{Config, TrackingMode};
        let mut base = ObstacleGrid::new(100, 100, 0.1);
        let mut config = Config::default();
        config.robot.radius = 0.2;
        config.tracking.v3_margin = 0.3;
        config.tracking.mode = TrackingMode::V3;
        let mut free = FreeSpace::for_config(&base, &config)
            .expect("a small radius")
            .expect("Version III");
        // A pixel 0.4 m beside the segment: clear for the body, inside the margin.
        base.set(50, 45, true);
        free.changed(50, 45, true);
        let (a, b) = (DVec2::new(2.0, 4.95), DVec2::new(8.0, 4.95));
        assert!(free.sees(a, b, false));
        assert!(!free.sees(a, b, true));
        free.changed(50, 45, false);
        assert!(free.sees(a, b, true), "erased from the margin's grid too");
        let nav = FreeSpace {
            margin: None,
            ..free.clone()
        };
        assert!(
            nav.sees(a, b, true),
            "without a margin, wide is the body's corridor"
        );
    }
}
