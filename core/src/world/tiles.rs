//! What makes a range reading cheap, precomputed from the obstacle grid: the
//! number of obstacle pixels in each square tile of side at least half the
//! sensors' reach (body radius + range). A body whose own tile and the two
//! rings of tiles round it hold no obstacle — and lie inside the bitmap, since
//! outside counts as obstacle —
//! cannot see one with any ray, so its readings are known without casting:
//! every ray misses at the range, exactly as the ray cast would report.
//! Painting a pixel updates one count; the map is rebuilt only when the reach
//! or the grid's size changes.

use alloc::vec::Vec;
use glam::DVec2;

use crate::base::math;
use crate::world::grid::ObstacleGrid;

/// Tiles of reach/SPAN, so a body looks SPAN tiles each way: smaller tiles
/// hug the obstacles closer and leave fewer bodies to cast rays.
const SPAN: u32 = 2;

/// Obstacle pixels per tile.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObstacleTiles {
    /// Tile side in pixels.
    tile: u32,
    cols: u32,
    rows: u32,
    /// Per tile, row-major from the top: obstacle pixels, plus one for a tile
    /// that reaches past the bitmap's edge (outside counts as obstacle).
    counts: Vec<u32>,
    /// Per tile: whether it and every tile within SPAN of it exist and are empty.
    clear: Vec<bool>,
    meters_per_pixel: f64,
    width_px: u32,
    height_px: u32,
}

impl ObstacleTiles {
    /// The tiles of `grid` for bodies whose rays reach `reach` metres from their centre.
    #[must_use]
    pub fn new(grid: &ObstacleGrid, reach: f64) -> Self {
        let s = grid.meters_per_pixel();
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "a positive tile size, bounded below"
        )]
        let tile = (math::ceil(reach / (f64::from(SPAN) * s)) as u32)
            .clamp(1, grid.width().max(grid.height()).max(1));
        let cols = grid.width().div_ceil(tile);
        let rows = grid.height().div_ceil(tile);
        let mut t = Self {
            tile,
            cols,
            rows,
            counts: alloc::vec![0; cols as usize * rows as usize],
            clear: alloc::vec![false; cols as usize * rows as usize],
            meters_per_pixel: s,
            width_px: grid.width(),
            height_px: grid.height(),
        };
        for row in 0..grid.height() {
            for col in 0..grid.width() {
                if grid.is_obstacle(i64::from(col), i64::from(row)) {
                    let i = t.index(col, row);
                    t.counts[i] += 1;
                }
            }
        }
        // A tile cut by the right or bottom edge holds outside pixels: obstacle.
        for r in 0..rows {
            for c in 0..cols {
                if (c + 1) * tile > grid.width() || (r + 1) * tile > grid.height() {
                    t.counts[(r * cols + c) as usize] += 1;
                }
            }
        }
        for r in 0..rows {
            for c in 0..cols {
                t.refresh(c, r);
            }
        }
        t
    }

    /// Recomputes whether tile (c, r)'s neighbourhood is clear.
    fn refresh(&mut self, c: u32, r: u32) {
        let inside = c >= SPAN && r >= SPAN && c + SPAN < self.cols && r + SPAN < self.rows;
        self.clear[(r * self.cols + c) as usize] = inside
            && (r - SPAN..=r + SPAN).all(|r| {
                (c - SPAN..=c + SPAN).all(|c| self.counts[(r * self.cols + c) as usize] == 0)
            });
    }

    fn index(&self, col: u32, row: u32) -> usize {
        (row / self.tile * self.cols + col / self.tile) as usize
    }

    /// Records that bitmap pixel (col, row) became an obstacle or free (off the bitmap: ignored).
    pub fn changed(&mut self, col: u32, row: u32, obstacle: bool) {
        // By pixel, not by tile: a tile the edge cuts holds outside pixels,
        // already counted as one obstacle, which no paint may take back.
        if col >= self.width_px || row >= self.height_px {
            return;
        }
        let i = self.index(col, row);
        let was_empty = self.counts[i] == 0;
        if obstacle {
            self.counts[i] += 1;
        } else {
            self.counts[i] = self.counts[i].saturating_sub(1);
        }
        if was_empty != (self.counts[i] == 0) {
            let (tc, tr) = (col / self.tile, row / self.tile);
            for r in tr.saturating_sub(SPAN)..=(tr + SPAN).min(self.rows - 1) {
                for c in tc.saturating_sub(SPAN)..=(tc + SPAN).min(self.cols - 1) {
                    self.refresh(c, r);
                }
            }
        }
    }

    /// Whether no obstacle (nor the outside) touches the box spanned by `a`
    /// and `b`: then a ray from `a` to `b` cannot hit anything, since every
    /// pixel it crosses lies in that box.
    #[must_use]
    pub fn box_clear(&self, a: DVec2, b: DVec2) -> bool {
        if !(a.is_finite() && b.is_finite()) || self.counts.is_empty() {
            return false;
        }
        let s = self.meters_per_pixel;
        let tile = f64::from(self.tile);
        let h = f64::from(self.height_px);
        let (lo, hi) = (a.min(b), a.max(b));
        let c0 = math::floor(math::floor(lo.x / s) / tile);
        let c1 = math::floor(math::floor(hi.x / s) / tile);
        // Rows grow downwards: the top of the box is the lower row.
        let r0 = math::floor((h - 1.0 - math::floor(hi.y / s)) / tile);
        let r1 = math::floor((h - 1.0 - math::floor(lo.y / s)) / tile);
        if c0 < 0.0 || r0 < 0.0 || c1 >= f64::from(self.cols) || r1 >= f64::from(self.rows) {
            return false;
        }
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "checked inside the tile grid above"
        )]
        let (c0, c1, r0, r1) = (c0 as u32, c1 as u32, r0 as u32, r1 as u32);
        (r0..=r1).all(|r| (c0..=c1).all(|c| self.counts[(r * self.cols + c) as usize] == 0))
    }

    /// Whether no obstacle (nor the outside) lies within the reach of a body at `center`.
    #[must_use]
    pub fn clear_around(&self, center: DVec2) -> bool {
        if !center.is_finite() || self.counts.is_empty() {
            return false;
        }
        let s = self.meters_per_pixel;
        let col = math::floor(center.x / s);
        let row = f64::from(self.height_px) - 1.0 - math::floor(center.y / s);
        let tile = f64::from(self.tile);
        let (tc, tr) = (math::floor(col / tile), math::floor(row / tile));
        if tc < 0.0 || tr < 0.0 || tc >= f64::from(self.cols) || tr >= f64::from(self.rows) {
            return false;
        }
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "checked inside the tile grid above"
        )]
        let (tc, tr) = (tc as u32, tr as u32);
        self.clear[(tr * self.cols + tc) as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Painting and erasing after the tiles were built leaves them equal to
    /// tiles built afresh from the painted grid.
    #[test]
    fn painted_tiles_equal_fresh_ones() {
        let mut grid = crate::world::fixtures::scattered(600, 400, 8, 4);
        let reach = 4.25;
        let mut tiles = ObstacleTiles::new(&grid, reach);
        let before = tiles.clone();
        for (c, r, on) in [(300, 200, true), (301, 200, true), (30, 30, false)] {
            let was = grid.is_obstacle(c.into(), r.into());
            grid.set(c, r, on);
            if was != on {
                tiles.changed(c, r, on);
            }
        }
        assert_ne!(tiles, before, "the paint changed the tiles");
        assert_eq!(tiles, ObstacleTiles::new(&grid, reach));
    }

    /// In a bitmap of whole tiles (6 × 6 of 22 pixels, none cut by an edge)
    /// and no obstacle, a point is clear only if its whole reach lies inside
    /// the bitmap, whose outside counts as obstacle.
    #[test]
    fn without_cut_tiles_the_edge_is_still_a_wall() {
        let grid = ObstacleGrid::new(132, 132, 0.1);
        let reach = 4.25;
        let tiles = ObstacleTiles::new(&grid, reach);
        assert_eq!(
            (tiles.tile, tiles.cols, tiles.rows),
            (22, 6, 6),
            "the test's premise"
        );
        let mut clear = 0;
        for i in 0..66 {
            for j in 0..66 {
                let p = DVec2::new(0.1 + 0.2 * f64::from(i), 0.1 + 0.2 * f64::from(j));
                if tiles.clear_around(p) {
                    clear += 1;
                    let inside =
                        p.x >= reach && p.y >= reach && p.x + reach <= 13.2 && p.y + reach <= 13.2;
                    assert!(inside, "{p} is clear but its rays leave the bitmap");
                }
            }
        }
        // Tiles 2 and 3 each way: 4.4 m square, 22 × 22 points.
        assert_eq!(clear, 22 * 22);
    }

    /// Painting or erasing a pixel anywhere — at each corner, on the edges,
    /// in the first tiles — leaves the tiles what building them afresh gives;
    /// a pixel off the bitmap changes nothing, even one in a tile the edge
    /// cuts, whose outside already counts as an obstacle.
    #[test]
    fn painting_anywhere_keeps_the_tiles_current_and_off_the_bitmap_nothing() {
        let (w, h) = (150, 120);
        let mut grid = ObstacleGrid::new(w, h, 0.1);
        let reach = 4.25;
        let mut tiles = ObstacleTiles::new(&grid, reach);
        // The corners, the edges, the first tiles, and the last whole ones (a
        // tile the edge cuts is never empty, so painting in it changes little).
        let spots = [
            (25, 100),
            (120, 30),
            (120, 70),
            (0, 0),
            (w - 1, h - 1),
            (w - 1, 0),
            (0, h - 1),
            (25, 30),
            (70, 1),
            (1, 60),
        ];
        for on in [true, false] {
            for &(c, r) in &spots {
                grid.set(c, r, on);
                tiles.changed(c, r, on);
                assert_eq!(
                    tiles,
                    ObstacleTiles::new(&grid, reach),
                    "({c}, {r}) set to {on}"
                );
            }
        }
        let before = tiles.clone();
        // 7 × 6 tiles of 22 pixels: columns 150–153 and rows 120–131 are off
        // the bitmap in the cut tiles, and from 154 and 132 past every tile.
        for on in [false, true] {
            for (c, r) in [
                (w, 0),
                (w + 3, h - 1),
                (0, h),
                (w, h + 11),
                (w + 30, 0),
                (0, h + 30),
            ] {
                tiles.changed(c, r, on);
                assert_eq!(tiles, before, "({c}, {r}) is off the bitmap");
            }
        }
    }

    /// A box with an end that is not a number, or one that reaches past any
    /// edge of the bitmap (whose outside counts as obstacle), holds nothing
    /// for sure — even in a bitmap of whole tiles with no obstacle.
    #[test]
    fn a_box_off_the_bitmap_or_with_an_end_not_a_number_is_not_clear() {
        let grid = ObstacleGrid::new(264, 264, 0.1);
        let tiles = ObstacleTiles::new(&grid, 4.25);
        assert_eq!((tiles.tile, tiles.cols), (22, 12), "the test's premise");
        let centre = DVec2::splat(13.2);
        assert!(
            tiles.box_clear(centre, centre + DVec2::ONE),
            "the test's premise"
        );
        for bad in [DVec2::new(f64::NAN, 15.0), DVec2::new(15.0, f64::INFINITY)] {
            assert!(!tiles.box_clear(centre, bad), "{bad}");
            assert!(!tiles.box_clear(bad, centre), "{bad}");
        }
        for past in [(-0.5, 13.2), (13.2, -0.5), (26.9, 13.2), (13.2, 26.9)] {
            let past = DVec2::from(past);
            assert!(!tiles.box_clear(centre, past), "to {past}");
        }
    }

    /// An obstacle one metre away across a tile border is within reach: not clear.
    #[test]
    fn an_obstacle_in_the_next_tile_is_seen() {
        let mut grid = ObstacleGrid::new(400, 400, 0.1);
        let reach = 4.25; // tiles of 22 pixels
        grid.set(220, 200, true); // first pixel column of tile 10 (x = 22.0 m)
        let tiles = ObstacleTiles::new(&grid, reach);
        let beside = DVec2::new(18.3, 20.05); // in tile 8, 3.7 m from the obstacle
        assert!(!tiles.clear_around(beside));
        assert!(tiles.clear_around(DVec2::new(8.0, 8.0)), "far from it");
        assert!(
            !tiles.clear_around(DVec2::new(2.0, 20.0)),
            "near the bitmap's edge"
        );
    }

    /// The tiles of a small world, by brute force: whether tile (tc, tr)
    /// lies wholly inside the bitmap and holds no obstacle pixel.
    fn empty_tile(grid: &ObstacleGrid, tile: i64, tc: i64, tr: i64) -> bool {
        let (w, h) = (i64::from(grid.width()), i64::from(grid.height()));
        tc >= 0
            && tr >= 0
            && (tc + 1) * tile <= w
            && (tr + 1) * tile <= h
            && (tr * tile..(tr + 1) * tile)
                .all(|r| (tc * tile..(tc + 1) * tile).all(|c| !grid.is_obstacle(c, r)))
    }

    /// `clear_around` and `box_clear` are exactly what their documentation
    /// says (not only safe): checked against every tile by brute force, on a
    /// world whose last column and row of tiles are cut by its edges, before
    /// and after painting.
    #[test]
    fn clear_tiles_and_boxes_are_exactly_the_empty_ones() {
        let mut grid = ObstacleGrid::new(90, 70, 0.1);
        for (c, r) in [(10, 10), (45, 30), (46, 30), (70, 60), (5, 65), (88, 2)] {
            grid.set(c, r, true);
        }
        let mut tiles = ObstacleTiles::new(&grid, 0.8);
        assert_eq!(
            (tiles.tile, tiles.cols, tiles.rows),
            (4, 23, 18),
            "0.8 m / (2 · 0.1 m) = 4 pixels"
        );
        let check = |tiles: &ObstacleTiles, grid: &ObstacleGrid| {
            let tile = i64::from(tiles.tile);
            let mut clear = 0;
            for i in -3..95 {
                for j in -3..75 {
                    let p = DVec2::new(0.1 * f64::from(i) + 0.05, 0.1 * f64::from(j) + 0.05);
                    let (col, row) = grid.pixel_at(p);
                    let (tc, tr) = (col.div_euclid(tile), row.div_euclid(tile));
                    let want = col >= 0
                        && row >= 0
                        && (tr - 2..=tr + 2)
                            .all(|r| (tc - 2..=tc + 2).all(|c| empty_tile(grid, tile, c, r)));
                    assert_eq!(tiles.clear_around(p), want, "around {p}");
                    clear += usize::from(want);
                    // A box from p to a point 0.7 m up and 0.3 m left.
                    let q = p + DVec2::new(-0.3, 0.7);
                    let (qc, qr) = grid.pixel_at(q);
                    let (qc, qr) = (qc.div_euclid(tile), qr.div_euclid(tile));
                    let want = col >= 0
                        && row >= 0
                        && grid.pixel_at(q).0 >= 0
                        && grid.pixel_at(q).1 >= 0
                        && (qr.min(tr)..=qr.max(tr)).all(|r| {
                            (qc.min(tc)..=qc.max(tc)).all(|c| empty_tile(grid, tile, c, r))
                        });
                    assert_eq!(tiles.box_clear(p, q), want, "box {p}–{q}");
                }
            }
            clear
        };
        let before = check(&tiles, &grid);
        assert!(before > 500, "{before} clear points");
        for (c, r, on) in [
            (40, 40, true),
            (45, 30, false),
            (46, 30, false),
            (89, 69, true),
            (10, 10, false),
        ] {
            grid.set(c, r, on);
            tiles.changed(c, r, on);
            check(&tiles, &grid);
        }
        tiles.changed(90, 0, true);
        tiles.changed(0, 70, true);
        check(&tiles, &grid);
        assert!(!tiles.clear_around(DVec2::NAN) && !tiles.box_clear(DVec2::ZERO, DVec2::INFINITY));
        assert!(!ObstacleTiles::default().clear_around(DVec2::ONE));
    }
}
