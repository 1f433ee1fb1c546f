//! The obstacle grid inflated by a radius: a cell is blocked when an
//! obstacle pixel lies within the radius of its centre — where a body of that
//! radius centred there would touch an obstacle. Kept exact under painting by
//! counting, per cell, the obstacle pixels within reach. Version III's line of
//! sight and the navigation field both read it.

use alloc::vec::Vec;
use glam::DVec2;

use crate::grid::ObstacleGrid;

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
    #[must_use]
    pub fn new(base: &ObstacleGrid, radius: f64) -> Self {
        let (w, h) = (base.width(), base.height());
        let mut g = Self {
            grid: ObstacleGrid::new(w, h, base.meters_per_pixel()),
            counts: alloc::vec![0; w as usize * h as usize],
            offsets: disc_offsets(radius / base.meters_per_pixel()),
            radius,
        };
        for (i, &o) in base.cells().iter().enumerate() {
            if o {
                #[expect(
                    clippy::cast_possible_truncation,
                    reason = "cell indices fit u32 (bitmap sides are bounded)"
                )]
                let (col, row) = ((i % w as usize) as u32, (i / w as usize) as u32);
                g.changed(col, row, true);
            }
        }
        g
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
        let len = crate::math::length(d);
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
    #[must_use]
    pub fn for_config(grid: &ObstacleGrid, config: &crate::config::Config) -> Option<Self> {
        use crate::config::TrackingMode;
        let r = config.robot.radius;
        match config.tracking.mode {
            TrackingMode::V3 => Some(Self {
                body: InflatedGrid::new(grid, r),
                margin: Some(InflatedGrid::new(grid, r + config.tracking.v3_margin)),
            }),
            TrackingMode::Navigation => Some(Self {
                body: InflatedGrid::new(grid, r),
                margin: None,
            }),
            TrackingMode::Off | TrackingMode::V1 | TrackingMode::V2 => None,
        }
    }

    /// Whether this free space is what `config` asks for (same radii and mode).
    #[must_use]
    pub fn fits(this: Option<&Self>, grid: &ObstacleGrid, config: &crate::config::Config) -> bool {
        let wanted = Self::for_config(&ObstacleGrid::new(1, 1, grid.meters_per_pixel()), config);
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

/// Offsets of the cells whose centre lies within `r` pixels of some point of
/// the origin pixel (the square [−½, ½]²).
fn disc_offsets(r: f64) -> Vec<(i32, i32)> {
    #[expect(
        clippy::cast_possible_truncation,
        reason = "a radius of a few hundred pixels at most"
    )]
    let reach = crate::math::ceil(r + 0.5) as i32;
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
        let mut g = InflatedGrid::new(&base, 0.25);
        let blocked = |g: &InflatedGrid| g.grid.cells().iter().filter(|&&b| b).count();
        // Cells whose centre is within 2.5 px of the pixel's square: a rounded 5×5 block plus arms.
        let n = blocked(&g);
        assert!((25..=49).contains(&n), "{n} cells");
        assert!(g.grid.is_obstacle(22, 20) && !g.grid.is_obstacle(24, 20));
        // The same count as building from scratch, after painting and erasing.
        base.set(21, 20, true);
        g.changed(21, 20, true);
        assert_eq!(g, InflatedGrid::new(&base, 0.25));
        base.set(21, 20, false);
        g.changed(21, 20, false);
        assert_eq!(g, InflatedGrid::new(&base, 0.25));
    }

    #[test]
    fn line_of_sight_is_blocked_by_a_wall_grown_by_the_radius() {
        let mut base = ObstacleGrid::new(100, 100, 0.1);
        for row in 0..70 {
            base.set(50, row, true);
        }
        let g = InflatedGrid::new(&base, 0.3);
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
        let g = InflatedGrid::new(&base, 0.0);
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
            let mut g = InflatedGrid::new(&base, radius);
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

    #[test]
    fn the_free_space_follows_the_tracking_mode() {
        use crate::config::{Config, TrackingMode};
        let base = ObstacleGrid::new(10, 10, 0.1);
        let mut config = Config::default();
        config.robot.radius = 0.3;
        config.tracking.v3_margin = 0.2;
        for mode in [TrackingMode::Off, TrackingMode::V1, TrackingMode::V2] {
            config.tracking.mode = mode;
            assert_eq!(FreeSpace::for_config(&base, &config), None);
            assert!(FreeSpace::fits(None, &base, &config));
        }
        config.tracking.mode = TrackingMode::Navigation;
        let nav = FreeSpace::for_config(&base, &config).expect("navigation");
        assert_eq!(
            (
                nav.body.radius(),
                nav.margin.as_ref().map(InflatedGrid::radius)
            ),
            (0.3, None)
        );
        assert!(FreeSpace::fits(Some(&nav), &base, &config));
        config.tracking.mode = TrackingMode::V3;
        let v3 = FreeSpace::for_config(&base, &config).expect("Version III");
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
        use crate::config::{Config, TrackingMode};
        let mut base = ObstacleGrid::new(100, 100, 0.1);
        let mut config = Config::default();
        config.robot.radius = 0.2;
        config.tracking.v3_margin = 0.3;
        config.tracking.mode = TrackingMode::V3;
        let mut free = FreeSpace::for_config(&base, &config).expect("Version III");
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
