//! The obstacle detection layer (sec. 3.1, 4.3): rays cast from the robot's
//! boundary at fixed bearings, and the repulsion each reading makes (eq. 3.3).

use alloc::vec::Vec;
use glam::DVec2;

use crate::base::math;
use crate::world::grid::ObstacleGrid;

/// A reading closer than this is taken as this close: eq. 3.3 diverges at 0,
/// and the force clamp bounds the result anyway. It is also the smallest
/// `d_l` a configuration may have, so a clamped reading never lies beyond
/// `d_l`, where the excess 1/d − 1/d_l would change sign.
pub const MIN_READING: f64 = crate::base::config::MIN_D_L;

/// One sensor's reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    /// Where the ray starts, on the robot's boundary.
    pub origin: DVec2,
    /// Unit direction of the ray.
    pub dir: DVec2,
    /// Distance to the obstacle, or the range when nothing was seen.
    pub distance: f64,
    /// Whether an obstacle was seen.
    pub hit: bool,
}

/// Sensor bearings (radians, relative to heading), range, and repulsion η, d_l.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorRing {
    /// Bearings in radians.
    pub bearings: Vec<f64>,
    /// Range in metres.
    pub range: f64,
    /// Repulsion scale η.
    pub eta: f64,
    /// Repulsion range d_l.
    pub d_l: f64,
}

impl SensorRing {
    /// Reads every sensor of a body at `center` with `radius` and `heading`, into `out`.
    pub fn read(
        &self,
        grid: &ObstacleGrid,
        center: DVec2,
        radius: f64,
        heading: f64,
        out: &mut Vec<Reading>,
    ) {
        out.clear();
        for &bearing in &self.bearings {
            let dir = math::unit(heading + bearing);
            let origin = center + radius * dir;
            let hit = grid.raycast(origin, dir, self.range);
            out.push(Reading {
                origin,
                dir,
                distance: hit.distance,
                hit: hit.hit,
            });
        }
    }

    /// Repulsion of one reading (eq. 3.3), pointing back along the ray.
    #[must_use]
    pub fn repulsion(&self, reading: &Reading) -> DVec2 {
        self.repulsion_of(reading.distance, reading.hit, reading.dir)
    }

    /// Repulsion of a ray along unit `dir` that read `distance` (eq. 3.3).
    #[must_use]
    pub fn repulsion_of(&self, distance: f64, hit: bool, dir: DVec2) -> DVec2 {
        if !hit || distance > self.d_l {
            return DVec2::ZERO;
        }
        let d = distance.max(MIN_READING);
        let magnitude = self.eta * (1.0 / d - 1.0 / self.d_l) / (d * d);
        -dir * magnitude
    }

    /// Total repulsion F_rep (eq. 3.1) of a body at `center` with `radius`
    /// and `heading`: [`Self::read`] then [`Self::total_repulsion`], the
    /// same sums in the same order, without keeping the readings.
    #[must_use]
    pub fn repulsion_at(
        &self,
        grid: &ObstacleGrid,
        center: DVec2,
        radius: f64,
        heading: f64,
    ) -> DVec2 {
        self.bearings
            .iter()
            .map(|&bearing| {
                let dir = math::unit(heading + bearing);
                let hit = grid.raycast(center + radius * dir, dir, self.range);
                self.repulsion_of(hit.distance, hit.hit, dir)
            })
            .fold(DVec2::ZERO, |a, b| a + b)
    }

    /// Total repulsion F_rep of a set of readings (eq. 3.1).
    #[must_use]
    pub fn total_repulsion(&self, readings: &[Reading]) -> DVec2 {
        readings
            .iter()
            .map(|r| self.repulsion(r))
            .fold(DVec2::ZERO, |a, b| a + b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring() -> SensorRing {
        SensorRing {
            bearings: [-135.0f64, -90.0, -45.0, 0.0, 45.0, 90.0, 135.0, 180.0]
                .iter()
                .map(|d| math::radians(*d))
                .collect(),
            range: 4.0,
            eta: 40.0,
            d_l: 2.0,
        }
    }

    fn wall_at_x(x_col: u32) -> ObstacleGrid {
        let mut g = ObstacleGrid::new(100, 100, 0.1);
        for row in 0..100 {
            g.set(x_col, row, true);
        }
        g
    }

    #[test]
    fn wall_ahead_pushes_back_with_eq_3_3_magnitude() {
        let g = wall_at_x(60); // face at x = 6.0
        let s = ring();
        let mut out = Vec::new();
        s.read(&g, DVec2::new(4.75, 5.0), 0.25, 0.0, &mut out);
        let ahead = out[3];
        assert!(ahead.hit && (ahead.distance - 1.0).abs() < 1e-9);
        let f = s.repulsion(&ahead);
        // η (1/d − 1/d_l) / d² = 40 (1 − 0.5) / 1 = 20, pointing to −x.
        assert!((f - DVec2::new(-20.0, 0.0)).length() < 1e-9, "{f}");
        let total = s.total_repulsion(&out);
        assert!(
            total.x < -20.0 && total.y.abs() < 1e-9,
            "diagonal sensors add, symmetric in y: {total}"
        );
    }

    #[test]
    fn nothing_within_d_l_means_no_repulsion() {
        let g = wall_at_x(60);
        let s = ring();
        let mut out = Vec::new();
        s.read(&g, DVec2::new(3.0, 5.0), 0.25, 0.0, &mut out);
        assert!(out[3].hit, "the wall is within range 4");
        assert_eq!(s.total_repulsion(&out), DVec2::ZERO, "but beyond d_l");
    }

    #[test]
    fn zero_reading_gives_a_finite_force() {
        let g = wall_at_x(60);
        let s = ring();
        let mut out = Vec::new();
        s.read(&g, DVec2::new(6.05, 5.0), 0.25, 0.0, &mut out);
        let total = s.total_repulsion(&out);
        assert!(total.is_finite(), "robot inside the wall: {total}");
        assert!(out
            .iter()
            .all(|r| r.distance == 0.0 || r.distance.is_finite()));
    }

    #[test]
    fn each_ray_starts_on_the_boundary_at_its_bearing_from_the_heading() {
        let g = ObstacleGrid::new(100, 100, 0.1);
        let s = ring();
        let mut out = alloc::vec![Reading {
            origin: DVec2::ZERO,
            dir: DVec2::X,
            distance: 9.0,
            hit: true
        }];
        let heading = math::radians(90.0);
        s.read(&g, DVec2::new(5.0, 5.0), 0.25, heading, &mut out);
        assert_eq!(out.len(), s.bearings.len(), "the old readings are gone");
        for (r, &bearing) in out.iter().zip(&s.bearings) {
            let dir = DVec2::new((heading + bearing).cos(), (heading + bearing).sin());
            assert!((r.dir - dir).length() < 1e-15, "{} vs {dir}", r.dir);
            assert!((r.origin - (DVec2::new(5.0, 5.0) + 0.25 * dir)).length() < 1e-15);
            assert_eq!(
                (r.distance, r.hit),
                (4.0, false),
                "the world's edge is 4.75 m away or more"
            );
        }
        // Ahead (bearing 0) now points up the world.
        assert!((out[3].dir - DVec2::Y).length() < 1e-15);
    }

    #[test]
    fn a_miss_never_pushes_and_a_touch_pushes_as_at_the_minimum_reading() {
        let s = SensorRing {
            range: 1.0,
            ..ring()
        };
        // A sensor shorter than d_l: its miss reads 1 m, inside d_l, and still does not push.
        assert_eq!(s.repulsion_of(1.0, false, DVec2::X), DVec2::ZERO);
        assert_eq!(
            s.repulsion_of(2.0, true, DVec2::X),
            DVec2::ZERO,
            "zero at d_l itself"
        );
        assert_eq!(s.repulsion_of(2.5, true, DVec2::X), DVec2::ZERO);
        // η (1/d − 1/d_l) / d² at d = 0.5: 40 · 1.5 / 0.25 = 240, back along the ray.
        assert_eq!(s.repulsion_of(0.5, true, DVec2::Y), DVec2::new(0.0, -240.0));
        let touch = s.repulsion_of(0.0, true, DVec2::X);
        let at_min = 40.0 * (1.0 / MIN_READING - 0.5) / (MIN_READING * MIN_READING);
        assert_eq!(touch, DVec2::new(-at_min, 0.0));
    }

    /// Wherever the tiles say "clear", casting every ray finds nothing — in a
    /// field of random obstacles, painted and erased after the map was built.
    #[test]
    fn clear_tiles_mean_every_ray_misses() {
        let mut grid = crate::world::fixtures::scattered(600, 400, 8, 4);
        let ring = SensorRing {
            bearings: (0..16)
                .map(|k| math::radians(22.5 * f64::from(k)))
                .collect(),
            range: 4.0,
            eta: 40.0,
            d_l: 2.0,
        };
        let radius = 0.25;
        let mut tiles = crate::world::tiles::ObstacleTiles::new(&grid, radius + ring.range);
        for (c, r, on) in [(300, 200, true), (301, 200, true), (30, 30, false)] {
            let was = grid.is_obstacle(c.into(), r.into());
            grid.set(c, r, on);
            if was != on {
                tiles.changed(c, r, on);
            }
        }
        let mut clear = 0;
        let mut readings = Vec::new();
        // Every point of a 0.2 m lattice over the world, heading varied.
        for i in 0..300 {
            for j in 0..200 {
                let p = DVec2::new(0.1 + 0.2 * f64::from(i), 0.1 + 0.2 * f64::from(j));
                ring.read(&grid, p, radius, f64::from(i + j) * 0.01, &mut readings);
                if tiles.clear_around(p) {
                    clear += 1;
                    assert!(
                        readings.iter().all(|r| !r.hit && r.distance == ring.range),
                        "a ray hit at {p}"
                    );
                }
            }
        }
        assert!(clear > 100, "the test sees clear tiles: {clear}");
    }
}
