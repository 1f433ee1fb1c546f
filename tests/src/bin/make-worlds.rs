//! Draws the bitmaps of `worlds/` from their descriptions here, so each world
//! can be read as code and regenerated: `cargo run -p formica-headless --bin make-worlds -- worlds`.
//! Coordinates are in metres in the world frame (x right, y up); 0.1 m per
//! pixel but where a world says otherwise (the 100 000-robot swarm's 0.25 m).

use std::path::{Path, PathBuf};

const MPP: f64 = 0.1;

/// Why a world's bitmap is not written.
#[derive(Debug, thiserror::Error)]
enum MakeError {
    /// The pixels do not fill the picture (a bug in a world's drawing).
    #[error("{}: the pixels do not match the size", .0.display())]
    Size(PathBuf),
    /// An indexed world has more colours than a palette holds.
    #[error("{}: more than 256 colours for an indexed PNG", .0.display())]
    Palette(PathBuf),
    /// The image cannot be encoded or saved.
    #[error("{}: {source}", .path.display())]
    Save {
        /// The bitmap.
        path: PathBuf,
        /// The image library's words.
        source: image::ImageError,
    },
}

struct World {
    w: u32,
    h: u32,
    px: Vec<u8>,
    /// Metres a pixel.
    mpp: f64,
}

impl World {
    fn new(width_m: f64, height_m: f64) -> Self {
        Self::with_mpp(width_m, height_m, MPP)
    }

    /// A world of `mpp` metres a pixel.
    fn with_mpp(width_m: f64, height_m: f64, mpp: f64) -> Self {
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "the value fits the narrower type here; the value is not negative here"
        )]
        let (w, h) = (
            (width_m / mpp).round() as u32,
            (height_m / mpp).round() as u32,
        );
        Self {
            w,
            h,
            px: vec![255; (w * h * 4) as usize],
            mpp,
        }
    }

    fn put(&mut self, col: i64, row: i64, c: [u8; 3]) {
        if col >= 0 && row >= 0 && col < i64::from(self.w) && row < i64::from(self.h) {
            #[expect(
                clippy::cast_sign_loss,
                clippy::cast_possible_truncation,
                reason = "the value is not negative here; the value fits the narrower type here"
            )]
            let i = ((row as u32 * self.w + col as u32) * 4) as usize;
            self.px[i..i + 3].copy_from_slice(&c);
        }
    }

    /// (col, row) of world point (x, y).
    #[expect(
        clippy::cast_possible_truncation,
        reason = "the value fits the narrower type here"
    )]
    fn pixel(&self, x: f64, y: f64) -> (i64, i64) {
        (
            (x / self.mpp).floor() as i64,
            i64::from(self.h) - 1 - (y / self.mpp).floor() as i64,
        )
    }

    /// An obstacle rectangle [x0, x1] × [y0, y1] in metres.
    fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64) {
        let (c0, r1) = self.pixel(x0, y0);
        let (c1, r0) = self.pixel(x1 - 1e-9, y1 - 1e-9);
        for r in r0..=r1 {
            for c in c0..=c1 {
                self.put(c, r, [0, 0, 0]);
            }
        }
    }

    /// An obstacle disc.
    fn disc(&mut self, cx: f64, cy: f64, radius: f64) {
        let (c0, r1) = self.pixel(cx - radius, cy - radius);
        let (c1, r0) = self.pixel(cx + radius, cy + radius);
        for r in r0..=r1 {
            for c in c0..=c1 {
                #[expect(
                    clippy::cast_precision_loss,
                    reason = "counts and indices stay far below 2^52"
                )]
                let (x, y) = (
                    (c as f64 + 0.5) * self.mpp,
                    (f64::from(self.h) - r as f64 - 0.5) * self.mpp,
                );
                if (x - cx).hypot(y - cy) <= radius {
                    self.put(c, r, [0, 0, 0]);
                }
            }
        }
    }

    /// One robot pixel of colour `c` at (x, y).
    fn body(&mut self, x: f64, y: f64, c: [u8; 3]) {
        let (col, row) = self.pixel(x, y);
        self.put(col, row, c);
    }

    fn leader(&mut self, x: f64, y: f64) {
        self.body(x, y, [255, 0, 0]);
    }

    fn robot(&mut self, x: f64, y: f64) {
        self.body(x, y, [0, 255, 0]);
    }

    fn differential(&mut self, x: f64, y: f64) {
        self.body(x, y, [0, 0, 255]);
    }

    /// `n` robots on a jittered grid of `spacing` around (cx, cy), skipping the centre.
    fn cloud(&mut self, cx: f64, cy: f64, n: usize, spacing: f64, colour: [u8; 3]) {
        #[expect(
            clippy::cast_precision_loss,
            clippy::cast_possible_truncation,
            reason = "robot counts of a few thousand"
        )]
        let side = (n as f64).sqrt().ceil() as i64 + 1;
        let mut placed = 0;
        let mut k: u64 = 12345;
        'outer: for j in 0..side {
            for i in 0..side {
                #[expect(
                    clippy::cast_precision_loss,
                    reason = "counts and indices stay far below 2^52"
                )]
                let (gx, gy) = (
                    (i as f64 - (side - 1) as f64 / 2.0) * spacing,
                    (j as f64 - (side - 1) as f64 / 2.0) * spacing,
                );
                if gx.abs() < spacing / 2.0 && gy.abs() < spacing / 2.0 {
                    continue;
                }
                // A fixed pseudo-random jitter, so the start is not a perfect lattice.
                k = k
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                #[expect(
                    clippy::cast_precision_loss,
                    reason = "counts and indices stay far below 2^52"
                )]
                let jx = ((k >> 33) % 1000) as f64 / 1000.0 - 0.5;
                #[expect(
                    clippy::cast_precision_loss,
                    reason = "counts and indices stay far below 2^52"
                )]
                let jy = ((k >> 13) % 1000) as f64 / 1000.0 - 0.5;
                self.body(
                    cx + gx + 0.3 * spacing * jx,
                    cy + gy + 0.3 * spacing * jy,
                    colour,
                );
                placed += 1;
                if placed == n {
                    break 'outer;
                }
            }
        }
    }

    /// Writes the world as an indexed PNG: one byte a pixel and a palette
    /// of its colours (a large world's file shrinks tenfold; it decodes to
    /// the same pixels).
    fn save_indexed(&self, dir: &Path, name: &str) -> Result<(), MakeError> {
        let path = dir.join(name);
        let mut palette: Vec<[u8; 3]> = Vec::new();
        let mut indices = Vec::with_capacity(self.px.len() / 4);
        for p in self.px.chunks_exact(4) {
            let c = [p[0], p[1], p[2]];
            let k = palette.iter().position(|&q| q == c).unwrap_or_else(|| {
                palette.push(c);
                palette.len() - 1
            });
            let Ok(k) = u8::try_from(k) else {
                return Err(MakeError::Palette(path));
            };
            indices.push(k);
        }
        let save = |path: &Path| -> Result<(), png::EncodingError> {
            let file = std::io::BufWriter::new(std::fs::File::create(path)?);
            let mut enc = png::Encoder::new(file, self.w, self.h);
            enc.set_color(png::ColorType::Indexed);
            enc.set_depth(png::BitDepth::Eight);
            enc.set_palette(palette.concat());
            enc.set_compression(png::Compression::High);
            enc.write_header()?.write_image_data(&indices)
        };
        save(&path).map_err(|e| MakeError::Save {
            path: path.clone(),
            source: image::ImageError::IoError(std::io::Error::other(e)),
        })?;
        println!("wrote {}", path.display());
        Ok(())
    }

    fn save(&self, dir: &Path, name: &str) -> Result<(), MakeError> {
        let path = dir.join(name);
        let Some(img) = image::RgbaImage::from_raw(self.w, self.h, self.px.clone()) else {
            return Err(MakeError::Size(path));
        };
        img.save(&path).map_err(|source| MakeError::Save {
            path: path.clone(),
            source,
        })?;
        println!("wrote {}", path.display());
        Ok(())
    }
}

const GREEN: [u8; 3] = [0, 255, 0];
const BLUE: [u8; 3] = [0, 0, 255];

fn main() -> std::process::ExitCode {
    let dir = std::env::args().nth(1).unwrap_or_else(|| "worlds".into());
    match make(Path::new(&dir)) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(2)
        }
    }
}

#[expect(
    clippy::too_many_lines,
    reason = "one block per world, read top to bottom"
)]
fn make(dir: &Path) -> Result<(), MakeError> {
    // Test 1 / Fig. 5.1: equilibria of 3, 4, 5 and 16 robots.
    for (n, size) in [(3usize, 30.0), (4, 30.0), (5, 30.0), (16, 40.0)] {
        let name = format!("free-{n}.png");
        swarm(
            dir,
            &name,
            (size, size),
            (size / 2.0, size / 2.0),
            n,
            3.0,
            GREEN,
        )?;
    }
    // Fig. 5.2: 45 robots.
    swarm(
        dir,
        "free-45.png",
        (50.0, 50.0),
        (25.0, 25.0),
        45,
        3.5,
        GREEN,
    )?;
    // Test 2 / Fig. 5.3: 24 robots and the leader.
    swarm(
        dir,
        "free-24.png",
        (40.0, 40.0),
        (20.0, 20.0),
        24,
        2.6,
        GREEN,
    )?;
    // Test 3 / Fig. 5.4: 7 robots that settle and then follow a moving leader.
    swarm(dir, "free-7.png", (60.0, 40.0), (15.0, 20.0), 7, 4.0, GREEN)?;
    // Test 4 / Fig. 5.5: two robots and a static leader, no dissipation.
    let mut w = World::new(30.0, 30.0);
    w.leader(15.0, 15.0);
    w.robot(9.0, 16.0);
    w.robot(19.0, 8.0);
    w.save(dir, "three-body.png")?;
    // Test 5 / Fig. 5.6: 22 robots and the leader.
    swarm(
        dir,
        "free-22.png",
        (50.0, 50.0),
        (25.0, 25.0),
        22,
        3.0,
        GREEN,
    )?;
    // Test 6 / Fig. 5.7: four groups of seven around the operator's leader.
    let mut w = World::new(60.0, 60.0);
    w.leader(30.0, 30.0);
    for (k, (cx, cy)) in [(20.0, 40.0), (40.0, 40.0), (20.0, 20.0), (40.0, 20.0)]
        .into_iter()
        .enumerate()
    {
        let colour = [[255, 128, 0], [128, 0, 255], [0, 190, 190], [255, 0, 255]][k];
        // The group leader first (scan order: topmost pixel), then six members.
        w.body(cx, cy + 3.0, colour);
        for m in 0..6 {
            let a = f64::from(m) * std::f64::consts::PI / 3.0;
            w.body(cx + 2.0 * a.cos(), cy + 2.0 * a.sin() - 0.5, colour);
        }
    }
    w.save(dir, "hierarchy.png")?;
    // Test 7a / Fig. 5.8: 20 differential robots.
    swarm(
        dir,
        "diff-20.png",
        (50.0, 50.0),
        (25.0, 25.0),
        20,
        4.0,
        BLUE,
    )?;
    // Test 7b / Fig. 5.9: 6 differential robots following.
    swarm(dir, "diff-6.png", (60.0, 40.0), (12.0, 20.0), 6, 3.5, BLUE)?;
    // Tests 8, 9 / Figs. 5.10, 5.11, 5.13: an obstacle field.
    let mut w = field(80.0, 50.0);
    w.leader(8.0, 25.0);
    for (x, y) in [(4.0, 21.0), (4.0, 29.0), (2.0, 25.0), (6.0, 17.0)] {
        w.robot(x, y);
    }
    w.save(dir, "field.png")?;
    let mut w = field(80.0, 50.0);
    w.leader(8.0, 25.0);
    w.robot(3.0, 25.0);
    w.save(dir, "field-1.png")?;
    // Test 9 (arena 40 m): differential robots among obstacles.
    let mut w = World::new(40.0, 40.0);
    border(&mut w);
    w.disc(18.0, 14.0, 2.5);
    w.rect(24.0, 24.0, 27.0, 32.0);
    w.disc(12.0, 28.0, 2.0);
    w.leader(5.0, 8.0);
    for (x, y) in [(2.5, 4.0), (2.5, 12.0), (6.0, 3.0), (7.0, 12.5), (2.0, 8.0)] {
        w.differential(x, y);
    }
    w.save(dir, "field-diff.png")?;
    // Tests 8, 11 / Figs. 5.12, 5.18: the U trap, its mouth towards the robots.
    // The robots start in the cup; the leader hurries round it to the goal behind.
    trap_world(
        dir,
        "u-trap.png",
        &[(33.0, 25.0), (35.0, 22.5), (35.0, 27.5), (30.0, 26.0)],
        GREEN,
    )?;
    trap_world(
        dir,
        "u-trap-diff.png",
        &[(33.0, 25.0), (35.0, 22.5), (35.0, 27.5)],
        BLUE,
    )?;
    // Test 10 / Fig. 5.17: an L-shaped wall; the robot sits in its inner corner
    // while the leader goes over the wall and away sideways down its far side.
    let mut w = World::new(60.0, 40.0);
    border(&mut w);
    w.rect(30.0, 8.0, 31.0, 32.0);
    w.rect(16.0, 8.0, 31.0, 9.0);
    w.leader(36.0, 24.0);
    w.robot(27.0, 12.0);
    w.save(dir, "l-wall.png")?;
    // The Swarm preset: 10 000 robots a metre apart, an obstacle field to the east.
    let mut w = World::new(200.0, 130.0);
    border(&mut w);
    swarm_obstacles(&mut w, 1.0);
    w.leader(118.0, 65.0);
    w.cloud(60.0, 65.0, 10_000, 1.0, GREEN);
    w.save(dir, "swarm.png")?;
    swarm_100k(dir)?;
    trap_worlds(dir)
}

/// The Swarm preset's obstacle field east of the robots, its places and
/// sizes times `scale`: discs and boxes in turn.
fn swarm_obstacles(w: &mut World, scale: f64) {
    for (k, (x, y, r)) in [
        (140.0, 40.0, 5.0),
        (150.0, 85.0, 6.0),
        (168.0, 60.0, 4.0),
        (182.0, 30.0, 5.0),
        (185.0, 100.0, 4.5),
    ]
    .into_iter()
    .enumerate()
    {
        let (x, y, r) = (x * scale, y * scale, r * scale);
        if k % 2 == 0 {
            w.disc(x, y, r);
        } else {
            w.rect(x - r, y - r, x + r, y + r);
        }
    }
}

/// The 100 000-robot swarm: the Swarm preset three times as wide, in
/// pixels of a quarter metre (so its bitmap stays within every GPU's
/// textures, 2 400 × 1 560 pixels).
fn swarm_100k(dir: &Path) -> Result<(), MakeError> {
    let mut w = World::with_mpp(600.0, 390.0, 0.25);
    border(&mut w);
    swarm_obstacles(&mut w, 3.0);
    w.leader(354.0, 195.0);
    w.cloud(180.0, 195.0, 100_000, 1.0, GREEN);
    w.save_indexed(dir, "swarm-100k.png")
}

/// The trap worlds of the tracking study: Fig. 5.17 as the thesis tells it,
/// Version II's cycle in a bottle, a dead-end corridor, and the U and L walls
/// approached from their other sides.
fn trap_worlds(dir: &Path) -> Result<(), MakeError> {
    // Test 10 as Fig. 5.17 tells it: the L wall of l-wall.png, taller, with
    // the robot and the leader on the same side; the leader goes up that
    // side, over the wall and away down the far side, past the foot.
    let mut w = World::new(60.0, 40.0);
    border(&mut w);
    w.rect(30.0, 8.0, 31.0, 35.0);
    w.rect(16.0, 8.0, 31.0, 9.0);
    w.leader(24.0, 20.0);
    w.robot(17.0, 11.0);
    w.save(dir, "l-wall-near.png")?;
    // Version II's cycle: a bottle — a 12 × 16 m chamber whose only way out
    // is a neck 3 m wide and 4 m long on its left; robots inside.
    let mut w = World::new(80.0, 50.0);
    border(&mut w);
    bottle(&mut w);
    w.leader(34.0, 25.0);
    for (x, y) in [(40.0, 25.0), (39.0, 21.0), (39.0, 29.0)] {
        w.robot(x, y);
    }
    w.save(dir, "bottle.png")?;
    // The same bottle with one robot: Version II's cycle without a crowd at the neck.
    let mut w = World::new(80.0, 50.0);
    border(&mut w);
    bottle(&mut w);
    w.leader(34.0, 25.0);
    w.robot(40.0, 25.0);
    w.save(dir, "bottle-1.png")?;
    // A corridor 6 m wide and 25 m long, closed at its east end; robots at
    // the dead end, the leader leaves by the open west end.
    let mut w = World::new(80.0, 50.0);
    border(&mut w);
    w.rect(20.0, 19.0, 46.0, 20.0);
    w.rect(20.0, 26.0, 46.0, 27.0);
    w.rect(45.0, 19.0, 46.0, 27.0);
    w.leader(30.0, 23.0);
    for (x, y) in [(41.0, 23.0), (38.0, 21.5), (38.0, 24.5)] {
        w.robot(x, y);
    }
    w.save(dir, "dead-end.png")?;
    // The U trap approached from its back: robots behind the closed side, the
    // leader leaves round it to the mouth's side.
    let mut w = World::new(80.0, 50.0);
    border(&mut w);
    u_trap(&mut w);
    w.leader(50.0, 25.0);
    for (x, y) in [(46.0, 25.0), (48.0, 21.0), (48.0, 29.0)] {
        w.robot(x, y);
    }
    w.save(dir, "u-back.png")?;
    // The L wall approached from its outer side: robots east of the
    // vertical wall, the leader leaves round the foot into the inner corner.
    let mut w = World::new(60.0, 40.0);
    border(&mut w);
    w.rect(30.0, 8.0, 31.0, 32.0);
    w.rect(16.0, 8.0, 31.0, 9.0);
    w.leader(38.0, 24.0);
    for (x, y) in [(34.0, 20.0), (36.0, 17.0)] {
        w.robot(x, y);
    }
    w.save(dir, "l-wall-outer.png")
}

/// A chamber [30, 43] × [17, 33] m with 1 m walls and a neck on its left:
/// the opening at y 23.5–26.5, its sides running out to x = 26.
fn bottle(w: &mut World) {
    w.rect(30.0, 17.0, 43.0, 18.0);
    w.rect(30.0, 32.0, 43.0, 33.0);
    w.rect(42.0, 17.0, 43.0, 33.0);
    w.rect(30.0, 17.0, 31.0, 23.5);
    w.rect(30.0, 26.5, 31.0, 33.0);
    w.rect(26.0, 22.5, 31.0, 23.5);
    w.rect(26.0, 26.5, 31.0, 27.5);
}

/// A world with no obstacle: the leader and `n` robots of `colour` round it.
fn swarm(
    dir: &Path,
    name: &str,
    size: (f64, f64),
    leader: (f64, f64),
    n: usize,
    spacing: f64,
    colour: [u8; 3],
) -> Result<(), MakeError> {
    let mut w = World::new(size.0, size.1);
    w.leader(leader.0, leader.1);
    w.cloud(leader.0, leader.1, n, spacing, colour);
    w.save(dir, name)
}

/// The U trap with robots of `colour` in the cup and the leader at its mouth.
fn trap_world(
    dir: &Path,
    name: &str,
    robots: &[(f64, f64)],
    colour: [u8; 3],
) -> Result<(), MakeError> {
    let mut w = World::new(80.0, 50.0);
    border(&mut w);
    u_trap(&mut w);
    w.leader(21.0, 25.0);
    for &(x, y) in robots {
        w.body(x, y, colour);
    }
    w.save(dir, name)
}

/// A one-pixel wall around the world.
fn border(w: &mut World) {
    let (wm, hm) = (f64::from(w.w) * w.mpp, f64::from(w.h) * w.mpp);
    w.rect(0.0, 0.0, wm, 0.2);
    w.rect(0.0, hm - 0.2, wm, hm);
    w.rect(0.0, 0.0, 0.2, hm);
    w.rect(wm - 0.2, 0.0, wm, hm);
}

/// The obstacle field of Figs. 5.10–5.11: discs and blocks between start and goal.
fn field(wm: f64, hm: f64) -> World {
    let mut w = World::new(wm, hm);
    border(&mut w);
    w.disc(24.0, 30.0, 3.0);
    w.rect(22.0, 10.0, 26.0, 18.0);
    w.disc(40.0, 20.0, 3.5);
    w.rect(38.0, 32.0, 44.0, 36.0);
    w.disc(55.0, 30.0, 2.5);
    w.rect(54.0, 10.0, 57.0, 19.0);
    w
}

/// A U-shaped cup with its mouth to the left: arms at y 19–20 and 30–31, back at x 39–40.
fn u_trap(w: &mut World) {
    w.rect(26.0, 19.0, 40.0, 20.0);
    w.rect(26.0, 30.0, 40.0, 31.0);
    w.rect(39.0, 19.0, 40.0, 31.0);
}
