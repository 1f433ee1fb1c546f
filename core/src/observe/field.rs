//! The fields a robot would feel, sampled on a grid of points over a window
//! of the world: the potential (its link to the leader — at the geodesic
//! distance of the navigation field in that mode — plus obstacle repulsion)
//! for a colour map with contour lines, and the force for a vector field. The robot is a probe — holonomic, heading 0, following the
//! leader itself, with the formation's sensor ring — so the picture shows the
//! landscape one follower moves in, local minima included.
//!
//! Repulsion is a force per ray (eq. 3.3); the potential it derives from is,
//! per ray that reads d < d_l, U(d) = η/2 · (1/d − 1/d_l)² (eq. 3.2), whose derivative
//! along the ray is eq. 3.3's magnitude. Points inside an obstacle have no value.

use alloc::vec::Vec;
use glam::DVec2;

use crate::base::math;
use crate::model::formation::LinkClass;
use crate::model::sensors::MIN_READING;
use crate::step::sim::Simulation;

/// Most sample points along a side: bounds the work to 200 × 200 probes.
pub const MAX_SIDE: usize = 200;

/// A field sampled at the centres of `cols` × `rows` cells covering a window.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Field {
    /// Samples across.
    pub cols: usize,
    /// Samples up.
    pub rows: usize,
    /// The window's lower-left corner, metres.
    pub min: DVec2,
    /// One cell's side, metres.
    pub cell: f64,
    /// Potential per sample, row by row from the bottom (NaN inside an obstacle).
    pub potential: Vec<f64>,
    /// Force per sample (x, y), before any clamp (zero inside an obstacle).
    pub force: Vec<DVec2>,
    /// The robots' force clamp f_max, newtons.
    pub f_max: f64,
}

impl Field {
    /// Centre of sample (`c`, `r`).
    #[must_use]
    #[expect(clippy::cast_precision_loss, reason = "sample indices are small")]
    pub fn point(&self, c: usize, r: usize) -> DVec2 {
        self.min + DVec2::new(c as f64 + 0.5, r as f64 + 0.5) * self.cell
    }

    /// The potential's colour range: the lowest value and a high quantile
    /// (the 90th), so the steep walls by obstacles do not wash out the rest.
    #[must_use]
    pub fn range(&self) -> Option<(f64, f64)> {
        let mut finite: Vec<f64> = self
            .potential
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .collect();
        if finite.is_empty() {
            return None;
        }
        finite.sort_by(f64::total_cmp);
        let lo = finite[0];
        let hi = finite[(finite.len() - 1) * 9 / 10];
        Some((lo, if hi > lo { hi } else { lo + 1.0 }))
    }

    /// Contour lines of the potential at `levels` values evenly spaced over
    /// [`Self::range`], by marching squares: segments (x0, y0, x1, y1) in metres.
    #[must_use]
    pub fn contours(&self, levels: usize) -> Vec<[f64; 4]> {
        let mut out = Vec::new();
        let Some((lo, hi)) = self.range() else {
            return out;
        };
        if self.cols < 2 || self.rows < 2 {
            return out;
        }
        let at = |c: usize, r: usize| self.potential[r * self.cols + c];
        for l in 1..=levels {
            #[expect(clippy::cast_precision_loss, reason = "level counts are small")]
            let level = lo + (hi - lo) * l as f64 / (levels + 1) as f64;
            for r in 0..self.rows - 1 {
                for c in 0..self.cols - 1 {
                    // Corners counter-clockwise from the lower left.
                    let corners = [(c, r), (c + 1, r), (c + 1, r + 1), (c, r + 1)];
                    let values = corners.map(|(c, r)| at(c, r));
                    if values.iter().any(|v| !v.is_finite()) {
                        continue;
                    }
                    let mut crossings = [DVec2::ZERO; 4];
                    let mut n = 0;
                    for e in 0..4 {
                        let (a, b) = (values[e], values[(e + 1) % 4]);
                        if (a < level) != (b < level) {
                            let t = (level - a) / (b - a);
                            let (pa, pb) = (
                                self.point(corners[e].0, corners[e].1),
                                self.point(corners[(e + 1) % 4].0, corners[(e + 1) % 4].1),
                            );
                            crossings[n] = pa + (pb - pa) * t;
                            n += 1;
                        }
                    }
                    // Two crossings make one segment; four (a saddle) make two.
                    for pair in crossings[..n].chunks_exact(2) {
                        out.push([pair[0].x, pair[0].y, pair[1].x, pair[1].y]);
                    }
                }
            }
        }
        out
    }
}

impl Simulation {
    /// The fields over the window [`min`, `max`] (metres), sampled on cells of
    /// about `cell` metres (more when the window would need more than
    /// [`MAX_SIDE`] samples along a side).
    #[must_use]
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        clippy::cast_precision_loss,
        reason = "sample counts are small and positive"
    )]
    pub fn field(&self, min: DVec2, max: DVec2, cell: f64) -> Field {
        let size = (max - min).max(DVec2::splat(1e-6));
        let cell = if cell.is_finite() && cell > 0.0 {
            cell.max(size.x / MAX_SIDE as f64)
                .max(size.y / MAX_SIDE as f64)
        } else {
            size.x.max(size.y) / MAX_SIDE as f64
        };
        let cols = (math::ceil(size.x / cell) as usize).clamp(1, MAX_SIDE);
        let rows = (math::ceil(size.y / cell) as usize).clamp(1, MAX_SIDE);
        let mut field = Field {
            cols,
            rows,
            min,
            cell,
            potential: Vec::with_capacity(cols * rows),
            force: Vec::with_capacity(cols * rows),
            f_max: self.config().robot.f_max,
        };
        let leader = self.leader().position;
        let link = self.topology().potential(LinkClass::VehicleLeader);
        let ring = &self.params().robot_ring;
        let radius = self.config().robot.radius;
        for r in 0..rows {
            for c in 0..cols {
                let p = field.point(c, r);
                if self.grid().is_obstacle_at(p) {
                    field.potential.push(f64::NAN);
                    field.force.push(DVec2::ZERO);
                    continue;
                }
                // In navigation mode the link acts along the geodesic field.
                let pull = match (self.free_space(), &self.state().navigator) {
                    (Some(free), Some(nav)) => nav.pull(&free.body, p, leader),
                    _ => None,
                };
                let (mut u, mut f) = if let Some(pull) = pull {
                    (
                        link.energy(pull.distance),
                        link.force(pull.distance) * pull.towards,
                    )
                } else {
                    let (dist, dir) = crate::step::stages::direction(p, leader);
                    (link.energy(dist), -(link.force(dist) * dir))
                };
                if !self.tiles().clear_around(p) {
                    for &bearing in &ring.bearings {
                        let ray = math::unit(bearing);
                        let hit = self.grid().raycast(p + radius * ray, ray, ring.range);
                        if hit.hit && hit.distance <= ring.d_l {
                            let d = hit.distance.max(MIN_READING);
                            let excess = 1.0 / d - 1.0 / ring.d_l;
                            u += 0.5 * ring.eta * excess * excess;
                        }
                        f += ring.repulsion_of(hit.distance, hit.hit, ray);
                    }
                }
                field.potential.push(u);
                field.force.push(f);
            }
        }
        field
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::config::{Config, RobotKind};
    use crate::world::bitmap::{Placement, World};
    use crate::world::grid::ObstacleGrid;

    /// A 20 × 10 m world with a wall from x = 15 to 16 m and the leader at (5, 5).
    fn sim() -> Simulation {
        sim_with(&Config::default())
    }

    fn sim_with(config: &Config) -> Simulation {
        let mut grid = ObstacleGrid::new(200, 100, 0.1);
        for row in 0..100 {
            for col in 150..160 {
                grid.set(col, row, true);
            }
        }
        let world = World {
            grid,
            leader: DVec2::new(5.0, 5.0),
            robots: alloc::vec![Placement {
                position: DVec2::new(3.0, 3.0),
                kind: RobotKind::Holonomic,
                group: None,
                pixel: (30, 70),
            }],
        };
        Simulation::new(config, world).expect("valid")
    }

    #[test]
    fn the_potential_is_lowest_near_the_leader_and_rises_at_the_wall() {
        let s = sim();
        let f = s.field(DVec2::ZERO, DVec2::new(20.0, 10.0), 0.5);
        assert_eq!((f.cols, f.rows), (40, 20));
        let (lo, hi) = f.range().expect("values");
        assert!(hi > lo);
        // The minimum sits at the leader's distance d0 or closer, not by the wall.
        let best = (0..f.potential.len())
            .filter(|&k| f.potential[k].is_finite())
            .min_by(|&a, &b| f.potential[a].total_cmp(&f.potential[b]))
            .expect("a finite sample");
        let at = f.point(best % f.cols, best / f.cols);
        let d0 = s.topology().potential(LinkClass::VehicleLeader).d0;
        assert!(
            (at - DVec2::new(5.0, 5.0)).length() <= d0 + f.cell,
            "minimum at {at}"
        );
        // Inside the wall there is no value; just before it the repulsion adds to it.
        let col_wall = 30; // 15 m / 0.5 m: the first sample inside the wall
        assert!(f.potential[5 * f.cols + col_wall].is_nan());
        let near = f.potential[10 * f.cols + col_wall - 1];
        let without_wall = s
            .topology()
            .potential(LinkClass::VehicleLeader)
            .energy((f.point(col_wall - 1, 10) - DVec2::new(5.0, 5.0)).length());
        assert!(
            near > without_wall,
            "the wall adds repulsion: {near} vs {without_wall}"
        );
        // By the wall the force pushes away from it (−x).
        assert!(f.force[10 * f.cols + col_wall - 1].x < 0.0);
    }

    #[test]
    fn the_force_is_minus_the_gradient_of_the_potential() {
        let s = sim();
        let f = s.field(DVec2::new(6.0, 2.0), DVec2::new(14.0, 8.0), 0.05);
        // Central differences at interior samples away from ray-count jumps.
        let mut checked = 0;
        for r in (5..f.rows - 5).step_by(17) {
            for c in (5..f.cols - 5).step_by(13) {
                let u = |c: usize, r: usize| f.potential[r * f.cols + c];
                let grad = DVec2::new(
                    (u(c + 1, r) - u(c - 1, r)) / (2.0 * f.cell),
                    (u(c, r + 1) - u(c, r - 1)) / (2.0 * f.cell),
                );
                let force = f.force[r * f.cols + c];
                let scale = force.length().max(grad.length()).max(1e-9);
                if (force + grad).length() / scale < 0.05 {
                    checked += 1;
                }
            }
        }
        assert!(checked >= 6, "force ≈ −∇U at most samples ({checked})");
    }

    #[test]
    fn contours_cross_the_window_and_obstacle_cells_have_no_value() {
        let s = sim();
        let f = s.field(DVec2::ZERO, DVec2::new(20.0, 10.0), 0.25);
        let lines = f.contours(6);
        assert!(lines.len() > 20, "{} segments", lines.len());
        for l in &lines {
            assert!(l.iter().all(|v| v.is_finite()));
        }
        // Obstacle cells have no value (the colour map leaves them clear).
        assert!(f.potential.iter().any(|v| v.is_nan()));
    }

    #[test]
    fn samples_sit_at_cell_centres_and_far_from_walls_hold_the_leader_link_alone() {
        let probe = Field {
            min: DVec2::new(1.0, 2.0),
            cell: 0.5,
            ..Field::default()
        };
        assert_eq!(probe.point(0, 0), DVec2::new(1.25, 2.25));
        assert_eq!(probe.point(3, 1), DVec2::new(2.75, 2.75));
        let s = sim();
        let leader = DVec2::new(5.0, 5.0);
        let link = s.topology().potential(LinkClass::VehicleLeader);
        let f = s.field(DVec2::new(3.0, 3.0), DVec2::new(12.0, 7.0), 1.0);
        assert_eq!((f.cols, f.rows, f.cell), (9, 4, 1.0));
        // The wall (x ≥ 15 m) and the world's edges are 3.5 m or more from
        // every sample, beyond d_l = 2 m from the robot's rim: each holds the
        // leader link's energy and force at its own centre.
        for r in 0..f.rows {
            for c in 0..f.cols {
                #[expect(clippy::cast_precision_loss, reason = "small indices")]
                let p = DVec2::new(c as f64 + 3.5, r as f64 + 3.5);
                let (d, dir) = crate::step::stages::direction(p, leader);
                let k = r * f.cols + c;
                assert_eq!(f.potential[k], link.energy(d), "({c}, {r})");
                assert_eq!(f.force[k], -(link.force(d) * dir), "({c}, {r})");
            }
        }
    }

    #[test]
    fn the_colour_range_runs_from_the_lowest_value_to_the_ninetieth_percentile() {
        let with = |potential: &[f64]| Field {
            potential: potential.to_vec(),
            ..Field::default()
        };
        // Five finite values: the 90th percentile is the fourth, index (5 − 1) · 9 / 10 = 3.
        assert_eq!(
            with(&[7.0, 3.0, f64::NAN, 5.0, 1.0, 9.0]).range(),
            Some((1.0, 7.0))
        );
        assert_eq!(with(&[4.0, 1.0]).range(), Some((1.0, 2.0)), "index 0: flat");
        // A flat field spans one unit above its value.
        assert_eq!(with(&[2.0, 2.0, 2.0]).range(), Some((2.0, 3.0)));
        assert_eq!(with(&[f64::NAN, f64::INFINITY]).range(), None);
        assert_eq!(with(&[]).range(), None);
    }

    #[test]
    fn contours_cross_each_edge_where_the_level_falls_by_linear_interpolation() {
        // Corners counter-clockwise from the lower left: 1, 11, 9, 5 at the
        // centres (0.5, 0.5), (1.5, 0.5), (1.5, 1.5), (0.5, 1.5).
        let f = Field {
            cols: 2,
            rows: 2,
            cell: 1.0,
            potential: alloc::vec![1.0, 11.0, 5.0, 9.0],
            ..Field::default()
        };
        // Range 1 to 9 (index 2 of the four sorted); one level halfway: 5.
        assert_eq!(f.range(), Some((1.0, 9.0)));
        // The bottom edge crosses 5 at 0.4 of the way from 1 to 11; the left
        // edge at its top corner, which is exactly 5 (not below the level).
        let lines = f.contours(1);
        assert_eq!(lines.len(), 1, "{lines:?}");
        let want = [0.9, 0.5, 0.5, 1.5];
        for (got, want) in lines[0].iter().zip(want) {
            assert!((got - want).abs() < 1e-12, "{:?} vs {want:?}", lines[0]);
        }
        // Three levels, 3, 5 and 7: the bottom edge crosses each, at 0.2, 0.4
        // and 0.6; the left edge meets 3 halfway; 7 also crosses the top edge,
        // from 9 down to 5, halfway.
        let lines = f.contours(3);
        let want = [
            [0.7, 0.5, 0.5, 1.0],
            [0.9, 0.5, 0.5, 1.5],
            [1.1, 0.5, 1.0, 1.5],
        ];
        assert_eq!(lines.len(), 3, "{lines:?}");
        for (got, want) in lines.iter().zip(want) {
            for (g, w) in got.iter().zip(want) {
                assert!((g - w).abs() < 1e-12, "{got:?} vs {want:?}");
            }
        }
        // A corner exactly at the level counts as above it: with 5, 11, 9, 1
        // counter-clockwise and the level 5, only the top edge (9 to 1,
        // halfway) and the left edge (1 up to the corner at 5) cross.
        let f = Field {
            potential: alloc::vec![5.0, 11.0, 1.0, 9.0],
            ..f
        };
        assert_eq!(f.range(), Some((1.0, 9.0)));
        assert_eq!(f.contours(1), [[1.0, 1.5, 0.5, 0.5]]);
    }

    #[test]
    fn by_the_wall_each_ray_adds_its_repulsion_potential_and_force() {
        let s = sim();
        // One sample, at (13.75, 5.05): 1.25 m from the wall at x = 15 m.
        let f = s.field(DVec2::new(13.5, 4.8), DVec2::new(14.0, 5.3), 0.5);
        assert_eq!((f.cols, f.rows), (1, 1));
        let p = DVec2::new(13.75, 5.05);
        let ring = &s.params().robot_ring;
        let radius = s.config().robot.radius;
        let link = s.topology().potential(LinkClass::VehicleLeader);
        let (d, dir) = crate::step::stages::direction(p, DVec2::new(5.0, 5.0));
        let (mut u, mut force) = (link.energy(d), -(link.force(d) * dir));
        let mut rays_felt = 0;
        // Each ray from the robot's rim meets the wall's plane x = 15 m
        // (the world's edges are beyond the sensors' reach from here).
        for &bearing in &ring.bearings {
            let ray = DVec2::new(bearing.cos(), bearing.sin());
            if ray.x <= 1e-9 {
                continue;
            }
            let d = (15.0 - (p.x + radius * ray.x)) / ray.x;
            if d <= ring.d_l {
                let excess = 1.0 / d - 1.0 / ring.d_l;
                u += 0.5 * ring.eta * excess * excess;
                force -= ray * ring.eta * excess / (d * d);
                rays_felt += 1;
            }
        }
        assert!(rays_felt >= 2, "the test needs rays that feel the wall");
        assert!(
            (f.potential[0] - u).abs() < 1e-9 * u.abs(),
            "{} vs {u}",
            f.potential[0]
        );
        assert!(
            (f.force[0] - force).length() < 1e-9 * force.length(),
            "{} vs {force}",
            f.force[0]
        );
    }

    #[test]
    fn an_unusable_cell_size_samples_the_window_two_hundred_times_along_its_longer_side() {
        let s = sim();
        for cell in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let f = s.field(DVec2::ZERO, DVec2::new(20.0, 10.0), cell);
            assert_eq!((f.cols, f.rows, f.cell), (200, 100, 0.1), "cell {cell}");
        }
        // A usable one is kept, unless the window would need more than 200 samples a side.
        let f = s.field(DVec2::ZERO, DVec2::new(20.0, 10.0), 2.0);
        assert_eq!((f.cols, f.rows, f.cell), (10, 5, 2.0));
        let f = s.field(DVec2::ZERO, DVec2::new(20.0, 10.0), 0.01);
        assert_eq!((f.cols, f.rows, f.cell), (200, 100, 0.1));
    }

    #[test]
    fn in_navigation_mode_the_leader_link_acts_at_the_geodesic_distance_along_the_descent() {
        let mut config = Config::default();
        config.tracking.mode = crate::base::config::TrackingMode::Navigation;
        let s = sim_with(&config);
        let (free, nav) = (
            s.free_space().expect("navigation mode has free space"),
            s.state().navigator.as_ref().expect("and a navigator"),
        );
        let leader = DVec2::new(5.0, 5.0);
        let link = s.topology().potential(LinkClass::VehicleLeader);
        let f = s.field(DVec2::new(3.0, 3.0), DVec2::new(12.0, 7.0), 1.0);
        let mut pulled = 0;
        for r in 0..f.rows {
            for c in 0..f.cols {
                let p = f.point(c, r);
                let Some(pull) = nav.pull(&free.body, p, leader) else {
                    continue;
                };
                let k = r * f.cols + c;
                assert_eq!(f.potential[k], link.energy(pull.distance), "({c}, {r})");
                assert_eq!(
                    f.force[k],
                    link.force(pull.distance) * pull.towards,
                    "({c}, {r})"
                );
                pulled += 1;
            }
        }
        assert!(
            pulled > 30,
            "most samples are pulled by the field: {pulled}"
        );
    }
}
