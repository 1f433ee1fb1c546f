//! The bitmap convention of worlds/README.md: an RGBA image becomes obstacle pixels,
//! one leader and the robots. Colour matching is tolerant: a pixel belongs to
//! the nearest class colour within a threshold; a blob of touching pixels of
//! one class is one robot, placed at the blob's centroid.

use alloc::format;
use alloc::string::String;
use alloc::vec;
use alloc::vec::Vec;
use glam::DVec2;

use crate::base::config::RobotKind;
use crate::base::lang::{Explain, Lang};
use crate::base::math;
use crate::world::grid::ObstacleGrid;

/// Largest bitmap side accepted, in pixels (see [`crate::base::limits`]).
pub use crate::base::limits::MAX_SIDE;

/// Squared RGB distance within which a pixel takes a class colour.
const MATCH_DISTANCE_SQ: i32 = 110 * 110;
/// Every channel at or below this is obstacle black, whatever else matches.
const DARK: u8 = 70;

/// What a pixel means.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PixelClass {
    /// Free space.
    Free,
    /// Obstacle (black).
    Obstacle,
    /// The leader (red).
    Leader,
    /// A holonomic robot (green), or one of `[robot] kind`.
    Robot,
    /// A differential-drive robot (blue).
    Differential,
    /// A robot of hierarchy group `n` (extra colours named in the scenario).
    Group(u8),
}

/// A robot found in the bitmap.
#[derive(Clone, Debug, PartialEq)]
pub struct Placement {
    /// Centre in world metres.
    pub position: DVec2,
    /// Locomotion.
    pub kind: RobotKind,
    /// Hierarchy group, if painted in a group colour.
    pub group: Option<u8>,
    /// First pixel of the blob in scan order (col, row), for error messages.
    pub pixel: (u32, u32),
}

/// A decoded world: obstacles, the leader, the robots.
#[derive(Clone, Debug, PartialEq)]
pub struct World {
    /// Obstacle pixels.
    pub grid: ObstacleGrid,
    /// Leader start in metres.
    pub leader: DVec2,
    /// Followers in scan order of their first pixel.
    pub robots: Vec<Placement>,
}

/// Why a bitmap is not a world.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum WorldError {
    /// Zero-sized or too large.
    BadSize {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
    },
    /// The buffer does not hold width × height RGBA pixels.
    BadBuffer,
    /// No red pixel.
    NoLeader,
    /// More than one red blob.
    SeveralLeaders {
        /// First pixel of the first two blobs.
        pixels: [(u32, u32); 2],
    },
    /// More robots painted than a world may hold (counting stops at one
    /// over the limit, so the value is a lower bound).
    Limit(crate::base::limits::Exceeded),
    /// A robot's disc overlaps an obstacle.
    RobotInObstacle {
        /// First pixel of the robot's blob.
        pixel: (u32, u32),
        /// The robot's centre in the world frame, centimetres (whole, so the error stays `Eq`).
        at_cm: (i64, i64),
    },
}

impl core::fmt::Display for WorldError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.explain(Lang::En))
    }
}

impl Explain for WorldError {
    fn explain(&self, lang: Lang) -> String {
        match (self, lang) {
            (Self::BadSize { width, height }, Lang::En) => format!(
                "bitmap is {width}×{height} pixels; each side must be 1..={MAX_SIDE} (MAX_SIDE)"
            ),
            (Self::BadSize { width, height }, Lang::Pt) => format!(
                "o bitmap tem {width}×{height} píxeis; cada lado tem de ter de 1 a {MAX_SIDE} (MAX_SIDE)"
            ),
            (Self::Limit(e), _) => {
                let (what, max, name) = (e.limit.what_in(lang), e.limit.max(), e.limit.name());
                match lang {
                    Lang::En => {
                        format!("the bitmap paints more {what} than the limit of {max} ({name})")
                    }
                    Lang::Pt => {
                        format!("o bitmap pinta mais {what} do que o limite de {max} ({name})")
                    }
                }
            }
            (Self::BadBuffer, Lang::En) => "pixel buffer does not match the bitmap size".into(),
            (Self::BadBuffer, Lang::Pt) => {
                "os píxeis recebidos não correspondem ao tamanho do bitmap".into()
            }
            (Self::NoLeader, Lang::En) => "no leader: paint one red pixel (255, 0, 0)".into(),
            (Self::NoLeader, Lang::Pt) => {
                "não há líder: pinte um píxel vermelho (255, 0, 0)".into()
            }
            (Self::SeveralLeaders { pixels: [a, b] }, Lang::En) => format!(
                "more than one leader: red blobs at pixel ({}, {}) and ({}, {}); keep one",
                a.0, a.1, b.0, b.1
            ),
            (Self::SeveralLeaders { pixels: [a, b] }, Lang::Pt) => format!(
                "mais do que um líder: manchas vermelhas no píxel ({}, {}) e ({}, {}); deixe uma",
                a.0, a.1, b.0, b.1
            ),
            (Self::RobotInObstacle { pixel, at_cm }, _) => {
                #[expect(clippy::cast_precision_loss, reason = "centimetres of a bounded world")]
                let (x, y) = (at_cm.0 as f64 / 100.0, at_cm.1 as f64 / 100.0);
                let (x, y) = (
                    lang.decimal(format!("{x:.2}")),
                    lang.decimal(format!("{y:.2}")),
                );
                match lang {
                    Lang::En => format!(
                        "the robot at ({x} m, {y} m) — pixel ({}, {}) of the bitmap — is inside an obstacle",
                        pixel.0, pixel.1
                    ),
                    Lang::Pt => format!(
                        "o robô em ({x} m; {y} m) — píxel ({}, {}) do bitmap — está dentro de um obstáculo",
                        pixel.0, pixel.1
                    ),
                }
            }
        }
    }
}

/// The palette: class colours, the three robot colours plus any group colours.
#[derive(Clone, Debug, PartialEq)]
pub struct Palette {
    groups: Vec<[u8; 3]>,
}

impl Palette {
    /// The thesis' colours plus one extra colour per hierarchy group.
    #[must_use]
    pub fn new(groups: Vec<[u8; 3]>) -> Self {
        Self { groups }
    }

    /// The class of one RGBA pixel.
    #[must_use]
    pub fn classify(&self, rgba: [u8; 4]) -> PixelClass {
        let [r, g, b, a] = rgba;
        if a < 128 {
            return PixelClass::Free;
        }
        if r <= DARK && g <= DARK && b <= DARK {
            return PixelClass::Obstacle;
        }
        let mut best = (MATCH_DISTANCE_SQ, PixelClass::Free);
        let mut consider = |colour: [u8; 3], class: PixelClass| {
            let d = dist_sq([r, g, b], colour);
            if d < best.0 {
                best = (d, class);
            }
        };
        consider([255, 255, 255], PixelClass::Free);
        consider([255, 0, 0], PixelClass::Leader);
        consider([0, 255, 0], PixelClass::Robot);
        consider([0, 0, 255], PixelClass::Differential);
        for (i, colour) in self.groups.iter().enumerate() {
            #[expect(
                clippy::cast_possible_truncation,
                reason = "the value fits the narrower type here"
            )]
            consider(*colour, PixelClass::Group(i as u8));
        }
        best.1
    }
}

fn dist_sq(a: [u8; 3], b: [u8; 3]) -> i32 {
    a.iter()
        .zip(b)
        .map(|(&x, y)| (i32::from(x) - i32::from(y)).pow(2))
        .sum()
}

/// The world as the bitmap convention sees it: one class per pixel, row 0 at
/// the top. This is what an editor paints and what a share link carries.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ClassMap {
    width: u32,
    height: u32,
    classes: Vec<PixelClass>,
}

impl PixelClass {
    /// A compact code: 0 free, 1 obstacle, 2 leader, 3 robot, 4 differential, 5 + g group g.
    #[must_use]
    pub fn code(self) -> u8 {
        match self {
            Self::Free => 0,
            Self::Obstacle => 1,
            Self::Leader => 2,
            Self::Robot => 3,
            Self::Differential => 4,
            Self::Group(g) => 5u8.saturating_add(g),
        }
    }

    /// The class of a code; unknown codes are `None`.
    #[must_use]
    pub fn from_code(code: u8) -> Option<Self> {
        Some(match code {
            0 => Self::Free,
            1 => Self::Obstacle,
            2 => Self::Leader,
            3 => Self::Robot,
            4 => Self::Differential,
            g => Self::Group(g - 5),
        })
    }
}

fn check_size(width: u32, height: u32) -> Result<usize, WorldError> {
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
        return Err(WorldError::BadSize { width, height });
    }
    Ok(width as usize * height as usize)
}

impl ClassMap {
    /// An all-free map.
    ///
    /// # Errors
    /// A side of 0 or above [`MAX_SIDE`].
    pub fn new(width: u32, height: u32) -> Result<Self, WorldError> {
        let n = check_size(width, height)?;
        Ok(Self {
            width,
            height,
            classes: vec![PixelClass::Free; n],
        })
    }

    /// Classifies an RGBA8 buffer.
    ///
    /// # Errors
    /// Bad size or a buffer that does not match it.
    pub fn from_rgba(
        width: u32,
        height: u32,
        rgba: &[u8],
        palette: &Palette,
    ) -> Result<Self, WorldError> {
        let n = check_size(width, height)?;
        if rgba.len() != n * 4 {
            return Err(WorldError::BadBuffer);
        }
        let classes = rgba
            .chunks_exact(4)
            .map(|px| palette.classify([px[0], px[1], px[2], px[3]]))
            .collect();
        Ok(Self {
            width,
            height,
            classes,
        })
    }

    /// A map from class codes (see [`PixelClass::code`]).
    ///
    /// # Errors
    /// Bad size, or a code count that does not match it.
    pub fn from_codes(width: u32, height: u32, codes: &[u8]) -> Result<Self, WorldError> {
        let n = check_size(width, height)?;
        if codes.len() != n {
            return Err(WorldError::BadBuffer);
        }
        let classes = codes
            .iter()
            .map(|&c| PixelClass::from_code(c).unwrap_or(PixelClass::Free))
            .collect();
        Ok(Self {
            width,
            height,
            classes,
        })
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

    /// The world hash: FNV-1a 64 of the width and height (`u32`,
    /// little-endian) and then every pixel's class code, row by row — one
    /// number that tells two worlds apart, painted strokes included.
    #[must_use]
    pub fn world_hash(&self) -> u64 {
        let mut h = crate::base::hash::Fnv1a64::new();
        h.write(&self.width.to_le_bytes());
        h.write(&self.height.to_le_bytes());
        for c in &self.classes {
            h.write(&[c.code()]);
        }
        h.finish()
    }

    /// Class codes, row-major.
    #[must_use]
    pub fn codes(&self) -> Vec<u8> {
        self.classes.iter().map(|c| c.code()).collect()
    }

    /// The class at (col, row); outside is free.
    #[must_use]
    pub fn get(&self, col: u32, row: u32) -> PixelClass {
        if col < self.width && row < self.height {
            self.classes[row as usize * self.width as usize + col as usize]
        } else {
            PixelClass::Free
        }
    }

    /// Sets (col, row); outside is ignored.
    pub fn set(&mut self, col: u32, row: u32, class: PixelClass) {
        if col < self.width && row < self.height {
            self.classes[row as usize * self.width as usize + col as usize] = class;
        }
    }

    /// Paints a disc of `radius` pixels centred on pixel (col, row).
    /// Returns the pixels changed, as (col, row).
    pub fn paint_disc(
        &mut self,
        col: f64,
        row: f64,
        radius: f64,
        class: PixelClass,
    ) -> Vec<(u32, u32)> {
        let mut changed = Vec::new();
        if !(col.is_finite() && row.is_finite() && radius.is_finite()) {
            return changed;
        }
        let r = radius.max(0.5);
        #[expect(
            clippy::cast_possible_truncation,
            reason = "the value fits the narrower type here"
        )]
        let (c0, c1, r0, r1) = (
            crate::base::math::floor(col - r) as i64,
            crate::base::math::floor(col + r) as i64,
            crate::base::math::floor(row - r) as i64,
            crate::base::math::floor(row + r) as i64,
        );
        #[expect(
            clippy::cast_possible_truncation,
            reason = "the value fits the narrower type here"
        )]
        let home = (
            crate::base::math::floor(col) as i64,
            crate::base::math::floor(row) as i64,
        );
        for y in r0.max(0)..=r1.min(i64::from(self.height) - 1) {
            for x in c0.max(0)..=c1.min(i64::from(self.width) - 1) {
                #[expect(
                    clippy::cast_precision_loss,
                    reason = "counts and indices stay far below 2^52"
                )]
                let (dx, dy) = (x as f64 + 0.5 - col, y as f64 + 0.5 - row);
                #[expect(
                    clippy::cast_sign_loss,
                    clippy::cast_possible_truncation,
                    reason = "the value is not negative here; the value fits the narrower type here"
                )]
                let (cx, cy) = (x as u32, y as u32);
                // The pixel under the centre is always painted, however small the disc.
                let inside = dx * dx + dy * dy <= r * r || (x, y) == home;
                if inside && self.get(cx, cy) != class {
                    self.set(cx, cy, class);
                    changed.push((cx, cy));
                }
            }
        }
        changed
    }

    /// Canonical RGBA8 of the map: the class colours, group colours from `groups`.
    #[must_use]
    pub fn to_rgba(&self, groups: &[[u8; 3]]) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.classes.len() * 4);
        for c in &self.classes {
            let [r, g, b] = match c {
                PixelClass::Free => [255, 255, 255],
                PixelClass::Obstacle => [0, 0, 0],
                PixelClass::Leader => [255, 0, 0],
                PixelClass::Robot => [0, 255, 0],
                PixelClass::Differential => [0, 0, 255],
                PixelClass::Group(g) => groups.get(usize::from(*g)).copied().unwrap_or([0, 255, 0]),
            };
            out.extend_from_slice(&[r, g, b, 255]);
        }
        out
    }

    /// The world of this map: obstacles, the one leader, the robots.
    ///
    /// # Errors
    /// No leader, several leaders, a robot overlapping an obstacle.
    pub fn world(
        &self,
        meters_per_pixel: f64,
        robot_kind: RobotKind,
        radius: f64,
    ) -> Result<World, WorldError> {
        let (width, height) = (self.width, self.height);
        let classes = &self.classes;
        let mut grid = ObstacleGrid::new(width, height, meters_per_pixel);
        for (i, class) in classes.iter().enumerate() {
            if *class == PixelClass::Obstacle {
                #[expect(
                    clippy::cast_possible_truncation,
                    reason = "the value fits the narrower type here"
                )]
                grid.set(
                    (i % width as usize) as u32,
                    (i / width as usize) as u32,
                    true,
                );
            }
        }
        let blobs = blobs(width, height, classes)?;
        let mut leaders = blobs.iter().filter(|b| b.class == PixelClass::Leader);
        let leader = leaders.next().ok_or(WorldError::NoLeader)?;
        if let Some(second) = leaders.next() {
            return Err(WorldError::SeveralLeaders {
                pixels: [leader.first, second.first],
            });
        }
        let s = meters_per_pixel;
        let to_world = |b: &Blob| {
            DVec2::new(
                (b.mean_col + 0.5) * s,
                f64::from(height) * s - (b.mean_row + 0.5) * s,
            )
        };
        let leader_position = to_world(leader);
        let mut robots = Vec::new();
        for blob in &blobs {
            let (kind, group) = match blob.class {
                PixelClass::Robot => (robot_kind, None),
                PixelClass::Differential => (RobotKind::Differential, None),
                PixelClass::Group(g) => (robot_kind, Some(g)),
                _ => continue,
            };
            let position = to_world(blob);
            if grid.disc_touches_obstacle(position, radius) {
                #[expect(
                    clippy::cast_possible_truncation,
                    reason = "centimetres of a bounded world"
                )]
                let at_cm = (
                    math::floor(position.x * 100.0 + 0.5) as i64,
                    math::floor(position.y * 100.0 + 0.5) as i64,
                );
                return Err(WorldError::RobotInObstacle {
                    pixel: blob.first,
                    at_cm,
                });
            }
            robots.push(Placement {
                position,
                kind,
                group,
                pixel: blob.first,
            });
        }
        Ok(World {
            grid,
            leader: leader_position,
            robots,
        })
    }
}

/// Decodes an RGBA8 buffer (row 0 at the top) into a world.
///
/// `robot_kind` is the kind of green robots; group robots take it too.
/// `radius` is the robots' radius, used to reject robots painted inside an obstacle.
///
/// # Errors
/// See [`WorldError`].
pub fn world_from_rgba(
    width: u32,
    height: u32,
    rgba: &[u8],
    meters_per_pixel: f64,
    palette: &Palette,
    robot_kind: RobotKind,
    radius: f64,
) -> Result<World, WorldError> {
    ClassMap::from_rgba(width, height, rgba, palette)?.world(meters_per_pixel, robot_kind, radius)
}

struct Blob {
    class: PixelClass,
    first: (u32, u32),
    mean_col: f64,
    mean_row: f64,
}

/// 8-connected blobs of the non-free, non-obstacle classes, in scan order.
/// The blobs of `classes`, refusing more robots than a world may hold as
/// soon as one too many is found (a bitmap of 4096² pixels can hold millions).
fn blobs(width: u32, height: u32, classes: &[PixelClass]) -> Result<Vec<Blob>, WorldError> {
    let (w, h) = (width as usize, height as usize);
    let mut seen = vec![false; classes.len()];
    let mut out = Vec::new();
    let mut stack = Vec::new();
    let mut robots = 0usize;
    for start in 0..classes.len() {
        let class = classes[start];
        if seen[start] || matches!(class, PixelClass::Free | PixelClass::Obstacle) {
            continue;
        }
        seen[start] = true;
        stack.push(start);
        let (mut sum_c, mut sum_r, mut count) = (0.0, 0.0, 0.0);
        while let Some(i) = stack.pop() {
            let (c, r) = (i % w, i / w);
            #[expect(
                clippy::cast_precision_loss,
                reason = "counts and indices stay far below 2^52"
            )]
            {
                sum_c += c as f64;
                sum_r += r as f64;
            }
            count += 1.0;
            for dr in [-1i64, 0, 1] {
                for dc in [-1i64, 0, 1] {
                    #[expect(
                        clippy::cast_possible_wrap,
                        reason = "the value stays far below the signed maximum"
                    )]
                    let (nc, nr) = (c as i64 + dc, r as i64 + dr);
                    #[expect(
                        clippy::cast_possible_wrap,
                        reason = "the value stays far below the signed maximum"
                    )]
                    if nc < 0 || nr < 0 || nc >= w as i64 || nr >= h as i64 {
                        continue;
                    }
                    #[expect(
                        clippy::cast_sign_loss,
                        clippy::cast_possible_truncation,
                        reason = "the value is not negative here; the value fits the narrower type here"
                    )]
                    let j = nr as usize * w + nc as usize;
                    if !seen[j] && classes[j] == class {
                        seen[j] = true;
                        stack.push(j);
                    }
                }
            }
        }
        #[expect(
            clippy::cast_possible_truncation,
            reason = "the value fits the narrower type here"
        )]
        let first = ((start % w) as u32, (start / w) as u32);
        out.push(Blob {
            class,
            first,
            mean_col: sum_c / count,
            mean_row: sum_r / count,
        });
        if class != PixelClass::Leader {
            robots += 1;
            crate::base::limits::Limit::Robots
                .check_count(robots)
                .map_err(WorldError::Limit)?;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::format;
    use alloc::string::ToString;

    fn image(width: u32, height: u32, paint: &[((u32, u32), [u8; 3])]) -> Vec<u8> {
        let mut px = vec![255u8; (width * height * 4) as usize];
        for &((c, r), [red, g, b]) in paint {
            let i = ((r * width + c) * 4) as usize;
            px[i..i + 4].copy_from_slice(&[red, g, b, 255]);
        }
        px
    }

    #[test]
    fn colours_classify_tolerantly() {
        let p = Palette::new(vec![[255, 128, 0]]);
        assert_eq!(p.classify([10, 20, 30, 255]), PixelClass::Obstacle);
        assert_eq!(p.classify([230, 30, 20, 255]), PixelClass::Leader);
        assert_eq!(p.classify([20, 200, 40, 255]), PixelClass::Robot);
        assert_eq!(p.classify([30, 30, 220, 255]), PixelClass::Differential);
        assert_eq!(p.classify([250, 140, 10, 255]), PixelClass::Group(0));
        assert_eq!(p.classify([240, 240, 240, 255]), PixelClass::Free);
        assert_eq!(p.classify([128, 128, 128, 255]), PixelClass::Free);
        assert_eq!(
            p.classify([0, 0, 0, 0]),
            PixelClass::Free,
            "transparent is free"
        );
    }

    #[test]
    fn blobs_become_one_robot_at_their_centroid() {
        let px = image(
            10,
            10,
            &[
                ((1, 1), [255, 0, 0]),
                ((5, 5), [0, 255, 0]),
                ((6, 5), [0, 255, 0]),
                ((8, 2), [0, 0, 255]),
            ],
        );
        let w = world_from_rgba(
            10,
            10,
            &px,
            1.0,
            &Palette::new(vec![]),
            RobotKind::Holonomic,
            0.25,
        )
        .expect("valid");
        assert_eq!(w.leader, DVec2::new(1.5, 8.5));
        assert_eq!(w.robots.len(), 2);
        assert_eq!(
            w.robots[0].kind,
            RobotKind::Differential,
            "scan order: row 2 first"
        );
        assert_eq!(w.robots[1].position, DVec2::new(6.0, 4.5));
    }

    #[test]
    fn missing_or_double_leader_and_robot_in_obstacle_are_errors() {
        let pal = Palette::new(vec![]);
        let none = image(4, 4, &[((1, 1), [0, 255, 0])]);
        assert_eq!(
            world_from_rgba(4, 4, &none, 1.0, &pal, RobotKind::Holonomic, 0.25),
            Err(WorldError::NoLeader)
        );
        let two = image(4, 4, &[((0, 0), [255, 0, 0]), ((3, 3), [255, 0, 0])]);
        assert!(matches!(
            world_from_rgba(4, 4, &two, 1.0, &pal, RobotKind::Holonomic, 0.25),
            Err(WorldError::SeveralLeaders { .. })
        ));
        let inside = image(
            6,
            6,
            &[
                ((0, 0), [255, 0, 0]),
                ((3, 3), [0, 255, 0]),
                ((4, 3), [0, 0, 0]),
            ],
        );
        assert_eq!(
            world_from_rgba(6, 6, &inside, 1.0, &pal, RobotKind::Holonomic, 0.6),
            Err(WorldError::RobotInObstacle {
                pixel: (3, 3),
                at_cm: (350, 250)
            })
        );
        assert!(matches!(
            world_from_rgba(0, 4, &[], 1.0, &pal, RobotKind::Holonomic, 0.25),
            Err(WorldError::BadSize { .. })
        ));
        assert_eq!(
            world_from_rgba(2, 2, &[0; 3], 1.0, &pal, RobotKind::Holonomic, 0.25),
            Err(WorldError::BadBuffer)
        );
    }

    #[test]
    fn every_error_names_what_is_wrong_in_words() {
        let cases = [
            (
                WorldError::BadSize { width: 0, height: 7 },
                format!("bitmap is 0×7 pixels; each side must be 1..={MAX_SIDE} (MAX_SIDE)"),
            ),
            (
                WorldError::BadBuffer,
                "pixel buffer does not match the bitmap size".into(),
            ),
            (
                WorldError::NoLeader,
                "no leader: paint one red pixel (255, 0, 0)".into(),
            ),
            (
                WorldError::SeveralLeaders { pixels: [(1, 2), (30, 4)] },
                "more than one leader: red blobs at pixel (1, 2) and (30, 4); keep one".into(),
            ),
            (
                WorldError::RobotInObstacle { pixel: (5, 6), at_cm: (1234, -50) },
                "the robot at (12.34 m, -0.50 m) — pixel (5, 6) of the bitmap — is inside an obstacle"
                    .into(),
            ),
        ];
        for (error, words) in cases {
            assert_eq!(error.to_string(), words);
        }
    }

    #[test]
    fn classification_thresholds_are_strict_where_documented() {
        let p = Palette::new(vec![]);
        // Opaque from alpha 128 on.
        assert_eq!(p.classify([0, 0, 0, 127]), PixelClass::Free);
        assert_eq!(p.classify([0, 0, 0, 128]), PixelClass::Obstacle);
        // Black up to DARK in every channel.
        assert_eq!(p.classify([DARK, DARK, DARK, 255]), PixelClass::Obstacle);
        assert_eq!(p.classify([DARK + 1, DARK, DARK, 255]), PixelClass::Free);
        // A colour exactly MATCH_DISTANCE_SQ from red is not red (110² = 66² + 88²).
        assert_eq!(p.classify([255, 66, 88, 255]), PixelClass::Free);
        assert_eq!(p.classify([255, 66, 87, 255]), PixelClass::Leader);
        // Between two class colours at the same distance the first listed wins.
        let tie = Palette::new(vec![[255, 0, 0]]);
        assert_eq!(tie.classify([250, 5, 0, 255]), PixelClass::Leader);
    }

    #[test]
    fn every_code_reads_back_as_itself() {
        for code in 0..=u8::MAX {
            let class = PixelClass::from_code(code).expect("every code is a class");
            assert_eq!(class.code(), code);
        }
        assert_eq!(PixelClass::from_code(7), Some(PixelClass::Group(2)));
    }

    #[test]
    fn sides_run_from_one_to_max_side() {
        for (w, h) in [(1, 1), (MAX_SIDE, 1), (1, MAX_SIDE)] {
            let map = ClassMap::new(w, h).expect("within bounds");
            assert_eq!((map.width(), map.height()), (w, h));
        }
        for (w, h) in [(0, 1), (1, 0), (MAX_SIDE + 1, 1), (1, MAX_SIDE + 1)] {
            assert_eq!(
                ClassMap::new(w, h),
                Err(WorldError::BadSize {
                    width: w,
                    height: h
                })
            );
        }
    }

    #[test]
    fn outside_the_map_reads_free_and_ignores_writes() {
        let mut map = ClassMap::from_codes(3, 2, &[1; 6]).expect("3 × 2");
        for (c, r) in [(3, 0), (0, 2), (5, 0), (0, 5), (3, 2), (u32::MAX, 1)] {
            assert_eq!(map.get(c, r), PixelClass::Free, "({c}, {r})");
            map.set(c, r, PixelClass::Leader);
        }
        assert_eq!(map.codes(), [1; 6]);
        map.set(2, 1, PixelClass::Robot);
        assert_eq!(map.get(2, 1), PixelClass::Robot);
        assert_eq!(map.codes(), [1, 1, 1, 1, 1, 3]);
    }

    /// The pixels a disc paints, by the rule itself over the whole map:
    /// centres within max(r, ½) pixel of (col, row), and the pixel under it.
    fn disc_by_rule(map: &ClassMap, col: f64, row: f64, radius: f64) -> Vec<(u32, u32)> {
        let r = radius.max(0.5);
        let mut out = Vec::new();
        for y in 0..map.height() {
            for x in 0..map.width() {
                let (dx, dy) = (f64::from(x) + 0.5 - col, f64::from(y) + 0.5 - row);
                let home = f64::from(x) == col.floor() && f64::from(y) == row.floor();
                if dx * dx + dy * dy <= r * r || home {
                    out.push((x, y));
                }
            }
        }
        out
    }

    #[test]
    fn a_disc_paints_the_pixels_within_its_radius_and_the_one_under_it() {
        for (col, row, radius) in [
            (5.5, 4.5, 2.0),
            (5.2, 4.9, 2.7),
            (0.3, 0.2, 3.0),
            (11.8, 8.9, 2.2),
            (-1.5, 4.0, 2.6),
            (6.7, 3.1, 0.1),
            (3.0, 3.0, 0.5),
            (9.6, 1.3, 1.49),
        ] {
            let mut map = ClassMap::new(12, 9).expect("12 × 9");
            map.set(0, 0, PixelClass::Obstacle); // already painted: not reported
            let want: Vec<_> = disc_by_rule(&map, col, row, radius)
                .into_iter()
                .filter(|&p| p != (0, 0))
                .collect();
            let changed = map.paint_disc(col, row, radius, PixelClass::Obstacle);
            assert_eq!(changed, want, "disc at ({col}, {row}), radius {radius}");
            for y in 0..9 {
                for x in 0..12 {
                    let painted = (x, y) == (0, 0) || want.contains(&(x, y));
                    assert_eq!(map.get(x, y) == PixelClass::Obstacle, painted, "({x}, {y})");
                }
            }
        }
        let mut map = ClassMap::new(4, 4).expect("4 × 4");
        for bad in [
            (f64::NAN, 1.0, 1.0),
            (1.0, f64::INFINITY, 1.0),
            (1.0, 1.0, f64::NAN),
        ] {
            assert!(map
                .paint_disc(bad.0, bad.1, bad.2, PixelClass::Robot)
                .is_empty());
        }
        assert_eq!(map.codes(), [0; 16]);
    }

    #[test]
    fn the_canonical_image_has_each_class_colour() {
        let codes = [0, 1, 2, 3, 4, 5, 6];
        let map = ClassMap::from_codes(7, 1, &codes).expect("7 × 1");
        let rgba = map.to_rgba(&[[255, 128, 0]]);
        let want: Vec<u8> = [
            [255, 255, 255],
            [0, 0, 0],
            [255, 0, 0],
            [0, 255, 0],
            [0, 0, 255],
            [255, 128, 0],
            [0, 255, 0], // a group without a colour is drawn green
        ]
        .iter()
        .flat_map(|&[r, g, b]| [r, g, b, 255])
        .collect();
        assert_eq!(rgba, want);
    }

    #[test]
    fn a_group_colour_makes_a_robot_of_that_group() {
        let px = image(6, 4, &[((0, 0), [255, 0, 0]), ((3, 2), [255, 128, 0])]);
        let pal = Palette::new(vec![[0, 128, 255], [255, 128, 0]]);
        let w =
            world_from_rgba(6, 4, &px, 1.0, &pal, RobotKind::Differential, 0.25).expect("valid");
        assert_eq!(w.robots.len(), 1);
        assert_eq!(w.robots[0].group, Some(1));
        assert_eq!(w.robots[0].kind, RobotKind::Differential);
        assert_eq!(w.robots[0].pixel, (3, 2));
    }

    /// Blobs joined only through neighbours up, left or on a diagonal, and
    /// through the first row and column: each one robot at its centroid.
    #[test]
    fn blobs_join_through_all_eight_neighbours() {
        let green = [0, 255, 0];
        let shapes: [&[(u32, u32)]; 4] = [
            &[(3, 0), (2, 1), (1, 2), (0, 3)], // a rising diagonal from the top row to the first column
            &[(0, 0), (1, 1), (2, 0)],         // a V on the top row
            &[(4, 1), (4, 2), (5, 2), (6, 2), (6, 1)], // a U, its right arm reached upwards
            &[(1, 5), (0, 6), (1, 7)],         // a < on the first column
        ];
        for shape in shapes {
            let mut paint: Vec<_> = shape.iter().map(|&p| (p, green)).collect();
            paint.push(((7, 7), [255, 0, 0]));
            let px = image(8, 8, &paint);
            let w = world_from_rgba(
                8,
                8,
                &px,
                1.0,
                &Palette::new(vec![]),
                RobotKind::Holonomic,
                0.1,
            )
            .expect("valid");
            assert_eq!(w.robots.len(), 1, "{shape:?} is one blob");
            #[expect(clippy::cast_precision_loss, reason = "a few pixels")]
            let n = shape.len() as f64;
            let col = shape.iter().map(|p| f64::from(p.0)).sum::<f64>() / n;
            let row = shape.iter().map(|p| f64::from(p.1)).sum::<f64>() / n;
            assert_eq!(w.robots[0].position, DVec2::new(col + 0.5, 8.0 - row - 0.5));
            let first = shape.iter().min_by_key(|p| (p.1, p.0)).expect("pixels");
            assert_eq!(w.robots[0].pixel, *first, "the first pixel in scan order");
        }
    }

    #[test]
    fn one_robot_over_the_limit_is_refused_and_the_leader_is_not_counted() {
        // Robots on every other pixel of every other row (each its own
        // blob), the leader in the last pixel.
        let max = crate::base::limits::MAX_ROBOTS;
        let side = 2832_u32;
        let robot_pixels = (0..side)
            .step_by(2)
            .flat_map(|r| (0..side).step_by(2).map(move |c| (r * side + c) as usize));
        let map_with = |robots: usize| {
            let mut codes = vec![0u8; (side * side) as usize];
            for i in robot_pixels.clone().take(robots) {
                codes[i] = 3;
            }
            let last = codes.len() - 1;
            codes[last] = 2;
            ClassMap::from_codes(side, side, &codes).expect("a map")
        };
        let at_limit = map_with(max).world(1.0, RobotKind::Holonomic, 0.1);
        assert_eq!(at_limit.map(|w| w.robots.len()), Ok(max));
        match map_with(max + 1).world(1.0, RobotKind::Holonomic, 0.1) {
            Err(WorldError::Limit(e)) => assert_eq!(e.limit, crate::base::limits::Limit::Robots),
            other => panic!("not refused: {:?}", other.map(|w| w.robots.len())),
        }
    }
}
