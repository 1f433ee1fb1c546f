//! The small worlds of the core's unit tests, in one place (test builds
//! only): robots placed by hand or on a lattice, and worlds of decimetre
//! pixels, open or with what a test paints into their grid.

use alloc::vec::Vec;
use glam::DVec2;

use crate::base::config::RobotKind;
use crate::world::bitmap::{Placement, World};
use crate::world::grid::ObstacleGrid;

/// A robot of `kind` at (x, y), in `group` if any.
pub(crate) fn robot(x: f64, y: f64, kind: RobotKind, group: Option<u8>) -> Placement {
    Placement {
        position: DVec2::new(x, y),
        kind,
        group,
        pixel: (0, 0),
    }
}

/// A holonomic robot at `position`, in no group.
pub(crate) fn holonomic(position: DVec2) -> Placement {
    robot(position.x, position.y, RobotKind::Holonomic, None)
}

/// `n` holonomic robots on a square lattice of `spacing` metres from
/// `origin`, `per_row` to a row.
pub(crate) fn lattice(n: usize, per_row: usize, spacing: f64, origin: DVec2) -> Vec<Placement> {
    #[expect(clippy::cast_precision_loss, reason = "test lattices are small")]
    (0..n)
        .map(|i| {
            let (col, row) = ((i % per_row) as f64, (i / per_row) as f64);
            holonomic(DVec2::new(
                origin.x + spacing * col,
                origin.y + spacing * row,
            ))
        })
        .collect()
}

/// `grid` with the leader at `leader` and `robots`.
pub(crate) fn world(grid: ObstacleGrid, leader: DVec2, robots: Vec<Placement>) -> World {
    World {
        grid,
        leader,
        robots,
    }
}

/// An obstacle-free grid of `cols` × `rows` decimetre cells with the leader
/// at `leader` and a holonomic robot, in no group, at each of `robots`.
pub(crate) fn open(cols: u32, rows: u32, leader: DVec2, robots: &[DVec2]) -> World {
    world(
        ObstacleGrid::new(cols, rows, 0.1),
        leader,
        robots.iter().map(|&p| holonomic(p)).collect(),
    )
}

/// A `cols` × `rows` grid of decimetre pixels with `count` obstacle pixels
/// drawn by the seeded generator from its top-left quarter (`seed` picks them).
pub(crate) fn scattered(cols: u32, rows: u32, count: usize, seed: u64) -> ObstacleGrid {
    let mut grid = ObstacleGrid::new(cols, rows, 0.1);
    let mut rng = crate::base::rng::Rng::new(seed);
    for _ in 0..count {
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "test pixels within the grid"
        )]
        let (c, r) = (
            rng.uniform(0.0, f64::from(cols / 2)) as u32,
            rng.uniform(0.0, f64::from(rows / 2)) as u32,
        );
        grid.set(c, r, true);
    }
    grid
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lattice_fills_rows_from_its_origin() {
        let l = lattice(5, 2, 0.5, DVec2::new(1.0, 2.0));
        let at: Vec<DVec2> = l.iter().map(|p| p.position).collect();
        assert_eq!(
            at,
            [
                DVec2::new(1.0, 2.0),
                DVec2::new(1.5, 2.0),
                DVec2::new(1.0, 2.5),
                DVec2::new(1.5, 2.5),
                DVec2::new(1.0, 3.0)
            ]
        );
        assert!(l
            .iter()
            .all(|p| p.kind == RobotKind::Holonomic && p.group.is_none()));
        let w = open(30, 20, DVec2::new(1.0, 1.0), &[DVec2::new(2.0, 1.5)]);
        assert_eq!(
            (w.grid.width(), w.grid.height(), w.grid.meters_per_pixel()),
            (30, 20, 0.1)
        );
        assert_eq!(w.robots, [holonomic(DVec2::new(2.0, 1.5))]);
    }
}
