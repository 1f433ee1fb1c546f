//! The arena a run takes place in: the obstacle grid and what is derived from
//! it — the sensor tiles and, for Version III and navigation, the free space
//! (the grid grown by a robot's radius) — kept current together by `paint`.
//! The step reads it and never changes it; only painting does.

use crate::base::config::Config;
use crate::base::limits::Exceeded;
use crate::world::grid::ObstacleGrid;
use crate::world::inflate::FreeSpace;
use crate::world::tiles::ObstacleTiles;

/// The obstacle grid with its derived sensor tiles and free space.
#[derive(Clone, Debug, PartialEq)]
pub struct Arena {
    grid: ObstacleGrid,
    /// Derived from the grid for rays that reach `reach` metres.
    tiles: ObstacleTiles,
    /// The reach the tiles were built for.
    reach: f64,
    /// Derived from the grid when the tracking mode needs it.
    free: Option<FreeSpace>,
}

impl Arena {
    /// The arena of `grid` for sensors reaching `reach` metres from a body's
    /// centre, with the free space `config`'s tracking mode needs.
    ///
    /// # Errors
    /// A grown radius over its bound (a validated configuration has none).
    pub fn new(grid: ObstacleGrid, reach: f64, config: &Config) -> Result<Self, Exceeded> {
        let free = FreeSpace::for_config(&grid, config)?;
        let tiles = ObstacleTiles::new(&grid, reach);
        Ok(Self::from_parts(grid, tiles, reach, free))
    }

    /// An arena of given parts: `tiles` should be those of `grid` for
    /// `reach`, or empty tiles, which know nothing and let every ray be cast
    /// (the plain sensor pass a benchmark compares against).
    #[must_use]
    pub fn from_parts(
        grid: ObstacleGrid,
        tiles: ObstacleTiles,
        reach: f64,
        free: Option<FreeSpace>,
    ) -> Self {
        Self {
            grid,
            tiles,
            reach,
            free,
        }
    }

    /// The obstacle grid.
    #[must_use]
    pub fn grid(&self) -> &ObstacleGrid {
        &self.grid
    }

    /// The sensor tiles derived from the grid.
    #[must_use]
    pub fn tiles(&self) -> &ObstacleTiles {
        &self.tiles
    }

    /// The free space of Version III and navigation, if the mode uses it.
    #[must_use]
    pub fn free(&self) -> Option<&FreeSpace> {
        self.free.as_ref()
    }

    /// Marks or clears obstacle pixel (col, row) and keeps the tiles and the
    /// free space current; outside the bitmap is ignored. Whether anything
    /// changed.
    pub fn paint(&mut self, col: u32, row: u32, obstacle: bool) -> bool {
        if col >= self.grid.width()
            || row >= self.grid.height()
            || self.grid.is_obstacle(col.into(), row.into()) == obstacle
        {
            return false;
        }
        self.grid.set(col, row, obstacle);
        self.tiles.changed(col, row, obstacle);
        if let Some(f) = &mut self.free {
            f.changed(col, row, obstacle);
        }
        true
    }

    /// What new parameters need of the arena, worked out without changing
    /// it: new tiles when the sensors' reach changed, new free space when the
    /// tracking mode or the radius needs another. Apply it with
    /// [`Self::apply`] once nothing else can fail.
    ///
    /// # Errors
    /// A grown radius over its bound.
    pub fn rework(&self, reach: f64, config: &Config) -> Result<Rework, Exceeded> {
        let free = if FreeSpace::fits(self.free.as_ref(), &self.grid, config) {
            FreeRework::Keep
        } else {
            FreeRework::Replace(FreeSpace::for_config(&self.grid, config)?)
        };
        #[expect(clippy::float_cmp, reason = "the same derivation gives the same bits")]
        let retile = reach != self.reach;
        Ok(Rework {
            reach: retile.then_some(reach),
            free,
        })
    }

    /// Applies a [`Rework`]; whether the free space was replaced.
    pub fn apply(&mut self, rework: Rework) -> bool {
        if let Some(reach) = rework.reach {
            self.tiles = ObstacleTiles::new(&self.grid, reach);
            self.reach = reach;
        }
        match rework.free {
            FreeRework::Replace(free) => {
                self.free = free;
                true
            }
            FreeRework::Keep => false,
        }
    }
}

/// What new parameters change in an [`Arena`] (see [`Arena::rework`]).
#[derive(Debug)]
pub struct Rework {
    /// The new sensors' reach, when it changed.
    reach: Option<f64>,
    /// The free space, kept or replaced.
    free: FreeRework,
}

/// Whether new parameters keep the free space or replace it (with none, when
/// the new mode needs none).
#[derive(Debug)]
enum FreeRework {
    Keep,
    Replace(Option<FreeSpace>),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn painting_keeps_every_derived_part_current_and_ignores_no_ops() {
        let mut c = Config::default();
        c.tracking.mode = crate::base::config::TrackingMode::Navigation;
        let grid = ObstacleGrid::new(60, 40, 0.1);
        let mut arena = Arena::new(grid.clone(), 1.0, &c).expect("a small radius");
        assert!(arena.free().is_some(), "navigation grows the grid");
        assert!(arena.paint(10, 10, true));
        assert!(!arena.paint(10, 10, true), "already an obstacle");
        assert!(!arena.paint(60, 10, true), "off the bitmap");
        let mut want = grid;
        want.set(10, 10, true);
        assert_eq!(arena, Arena::new(want, 1.0, &c).expect("a small radius"));
    }

    #[test]
    fn a_rework_changes_only_what_the_new_parameters_need() {
        let c = Config::default();
        let mut arena = Arena::new(ObstacleGrid::new(60, 40, 0.1), 1.0, &c).expect("valid");
        let same = arena.rework(1.0, &c).expect("valid");
        assert!(!arena.apply(same));
        let mut nav = c.clone();
        nav.tracking.mode = crate::base::config::TrackingMode::Navigation;
        let before = arena.clone();
        let rework = arena.rework(2.0, &nav).expect("valid");
        assert_eq!(arena, before, "working it out changes nothing");
        assert!(arena.apply(rework), "navigation needs free space");
        assert_eq!(
            arena,
            Arena::new(ObstacleGrid::new(60, 40, 0.1), 2.0, &nav).expect("valid")
        );
    }
}
