//! Distance from robots to the nearest obstacle pixel, fast enough to ask
//! every robot at every step: an exact Euclidean distance transform of the
//! grid (Felzenszwalb & Huttenlocher) bounds the answer, and only robots that
//! could beat the current minimum get an exact pixel-by-pixel check.

use alloc::vec;
use alloc::vec::Vec;

use crate::base::math;
use crate::world::grid::ObstacleGrid;
use crate::DVec2;

/// Squared distances, in pixels², from each pixel centre to the nearest
/// obstacle pixel centre, counting the ring of pixels outside the bitmap.
#[derive(Clone, Debug)]
pub struct DistanceField {
    width: usize,
    height: usize,
    squared: Vec<f64>,
}

/// One-dimensional squared distance transform of `f` (lower envelope of parabolas).
fn transform_1d(f: &[f64], out: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    let mut k = 0;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    #[expect(
        clippy::cast_precision_loss,
        reason = "counts and indices stay far below 2^52"
    )]
    for q in 1..n {
        let qf = q as f64;
        // z[0] = −∞ and every s is finite, so k never drops below 0.
        let mut s;
        loop {
            let p = v[k] as f64;
            s = ((f[q] + qf * qf) - (f[v[k]] + p * p)) / (2.0 * qf - 2.0 * p);
            if s <= z[k] {
                k -= 1;
            } else {
                break;
            }
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    k = 0;
    #[expect(
        clippy::cast_precision_loss,
        reason = "counts and indices stay far below 2^52"
    )]
    for (q, o) in out.iter_mut().enumerate() {
        let qf = q as f64;
        while z[k + 1] < qf {
            k += 1;
        }
        let d = qf - v[k] as f64;
        *o = d * d + f[v[k]];
    }
}

impl DistanceField {
    /// The field of `grid`, padded by one obstacle pixel on every side.
    #[must_use]
    pub fn new(grid: &ObstacleGrid) -> Self {
        let (w, h) = (grid.width() as usize + 2, grid.height() as usize + 2);
        let big = 1e20;
        let mut g = vec![big; w * h];
        for row in 0..h {
            for col in 0..w {
                #[expect(
                    clippy::cast_possible_wrap,
                    reason = "the value stays far below the signed maximum"
                )]
                if grid.is_obstacle(col as i64 - 1, row as i64 - 1) {
                    g[row * w + col] = 0.0;
                }
            }
        }
        let n = w.max(h);
        let (mut f, mut out, mut v, mut z) = (
            vec![0.0; n],
            vec![0.0; n],
            vec![0usize; n],
            vec![0.0; n + 1],
        );
        for col in 0..w {
            for row in 0..h {
                f[row] = g[row * w + col];
            }
            transform_1d(&f[..h], &mut out[..h], &mut v, &mut z);
            for row in 0..h {
                g[row * w + col] = out[row];
            }
        }
        for row in 0..h {
            f[..w].copy_from_slice(&g[row * w..(row + 1) * w]);
            transform_1d(&f[..w], &mut out[..w], &mut v, &mut z);
            g[row * w..(row + 1) * w].copy_from_slice(&out[..w]);
        }
        Self {
            width: w,
            height: h,
            squared: g,
        }
    }

    /// Distance in pixels from the centre of pixel (col, row) to the nearest obstacle pixel centre.
    #[must_use]
    pub fn pixels(&self, col: i64, row: i64) -> f64 {
        let (c, r) = (col + 1, row + 1);
        #[expect(
            clippy::cast_possible_wrap,
            reason = "the value stays far below the signed maximum"
        )]
        if c < 0 || r < 0 || c >= self.width as i64 || r >= self.height as i64 {
            return 0.0;
        }
        #[expect(
            clippy::cast_sign_loss,
            clippy::cast_possible_truncation,
            reason = "the value is not negative here; the value fits the narrower type here"
        )]
        let i = r as usize * self.width + c as usize;
        math::sqrt(self.squared[i])
    }
}

/// Tracks the smallest disc–obstacle clearance seen.
#[derive(Clone, Debug)]
pub struct ClearanceMeter {
    field: DistanceField,
    /// Smallest clearance so far, metres (negative: overlapping).
    pub min: f64,
}

impl ClearanceMeter {
    /// A meter for `grid`.
    #[must_use]
    pub fn new(grid: &ObstacleGrid) -> Self {
        Self {
            field: DistanceField::new(grid),
            min: f64::INFINITY,
        }
    }

    /// Takes a disc of `radius` at `center` into account.
    pub fn observe(&mut self, grid: &ObstacleGrid, center: DVec2, radius: f64) {
        let s = grid.meters_per_pixel();
        let (col, row) = grid.pixel_at(center);
        let between_centres = self.field.pixels(col, row) * s;
        // The point is within √2/2 px of its pixel centre and the obstacle square
        // reaches √2/2 px beyond its own centre: a safe lower bound.
        let lower = between_centres - core::f64::consts::SQRT_2 * s - radius;
        if lower >= self.min {
            return;
        }
        let search = between_centres + core::f64::consts::SQRT_2 * s;
        let exact = grid.nearest_obstacle(center, search).unwrap_or(search);
        self.min = self.min.min(exact - radius);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_matches_brute_force() {
        let mut g = ObstacleGrid::new(23, 17, 0.1);
        for (c, r) in [(5, 5), (6, 5), (15, 10), (2, 14), (20, 1)] {
            g.set(c, r, true);
        }
        let f = DistanceField::new(&g);
        for row in 0..17i64 {
            for col in 0..23i64 {
                let mut best = f64::INFINITY;
                for r in -1..=17i64 {
                    for c in -1..=23i64 {
                        if g.is_obstacle(c, r) {
                            #[expect(
                                clippy::cast_precision_loss,
                                reason = "counts and indices stay far below 2^52"
                            )]
                            let d = (((c - col).pow(2) + (r - row).pow(2)) as f64).sqrt();
                            best = best.min(d);
                        }
                    }
                }
                assert!(
                    (f.pixels(col, row) - best).abs() < 1e-9,
                    "({col}, {row}): {} vs {best}",
                    f.pixels(col, row)
                );
            }
        }
    }

    #[test]
    fn meter_finds_the_exact_minimum() {
        let mut g = ObstacleGrid::new(100, 100, 0.1);
        for r in 0..100 {
            g.set(70, r, true); // face at x = 7.0
        }
        let mut m = ClearanceMeter::new(&g);
        m.observe(&g, DVec2::new(5.0, 5.0), 0.25);
        m.observe(&g, DVec2::new(6.0, 5.0), 0.25);
        m.observe(&g, DVec2::new(3.0, 5.0), 0.25);
        assert!((m.min - 0.75).abs() < 1e-9, "{}", m.min);
    }
}
