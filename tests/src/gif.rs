//! `formica run --gif`: the run as an animated GIF for slides — a frame every
//! k steps drawn by the same renderer as the figures, played in real time,
//! bounded in frames and in size. Frames use one fixed palette built from the
//! drawing style (each colour of `formica_core::render::style` blended with
//! white in steps, and greys), so the leader stays red in every frame: a
//! per-frame quantiser would trade its few red pixels for shades of the
//! large white and grey areas.

use std::collections::HashMap;
use std::io::Write;

use formica_core::render::style;
use formica_core::render::trails::Trails;
use formica_core::render::{layer, Rgba};
use formica_core::sim::Simulation;
use gif::{Encoder, Frame, Repeat};

/// Why a GIF cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum GifError {
    /// A frame wider or taller than GIF's 65 535 pixels.
    #[error("GIF: the frame is too large")]
    FrameTooLarge,
    /// The encoder failed (the output refused a write, say).
    #[error("GIF: {0}")]
    Encode(#[from] gif::EncodingError),
    /// The end of the file could not be flushed.
    #[error("GIF: {0}")]
    Flush(#[from] std::io::Error),
}

/// The most frames a GIF holds: beyond, `--gif-every` is raised.
pub const MAX_FRAMES: u64 = 300;
/// The longest side of a frame, pixels.
pub const MAX_SIDE: u32 = 640;

/// The GIF being written: frames are encoded as they come, so memory holds one.
pub struct GifWriter<W: Write> {
    encoder: Encoder<W>,
    every: u64,
    zoom: f64,
    /// Hundredths of a second per frame.
    delay: u16,
    trails: Trails,
    frames: u64,
    palette: Vec<[u8; 3]>,
    nearest: HashMap<[u8; 3], u8>,
}

/// The steps between frames for a run of `steps`: `asked` if given (at least
/// 1), raised so the GIF has at most [`MAX_FRAMES`] frames.
#[must_use]
pub fn frame_interval(steps: u64, asked: Option<u64>) -> u64 {
    let least = steps.div_ceil(MAX_FRAMES).max(1);
    asked.unwrap_or(least).max(least)
}

/// The 256 colours of every frame: the style's colours, each blended with
/// white in 15 steps, then greys.
fn palette() -> Vec<[u8; 3]> {
    let keys: [Rgba; 14] = [
        style::LEADER,
        style::ROBOT,
        style::DIFFERENTIAL,
        style::ATTRACTION,
        style::LINK_LEVEL2,
        style::RAY_HIT,
        style::REPULSION,
        style::SELECTION,
        style::force::DISSIPATION,
        style::field_colour(0.0),
        style::field_colour(0.25),
        style::field_colour(0.5),
        style::field_colour(0.75),
        style::field_colour(1.0),
    ];
    let mut out = Vec::with_capacity(256);
    for key in keys {
        for k in 0..15u16 {
            let mix = |c: u8| {
                let v = (u16::from(c) * (15 - k) + 255 * k) / 15;
                u8::try_from(v).unwrap_or(u8::MAX)
            };
            out.push([mix(key.0[0]), mix(key.0[1]), mix(key.0[2])]);
        }
    }
    while out.len() < 256 {
        let grey = 255 - (out.len() - 210) * 255 / 45;
        let g = u8::try_from(grey).unwrap_or(0);
        out.push([g, g, g]);
    }
    out
}

impl<W: Write> GifWriter<W> {
    /// A writer of frames every `every` steps of `sim`'s run, into `out`.
    ///
    /// # Errors
    /// When the encoder cannot start.
    pub fn new(out: W, sim: &Simulation, every: u64) -> Result<Self, GifError> {
        let grid = sim.grid();
        let long = f64::from(grid.width().max(grid.height()).max(1));
        let zoom = (f64::from(MAX_SIDE) / long).min(4.0);
        let probe = crate::figure::frame(sim, &[], zoom, 0);
        let (Ok(w), Ok(h)) = (u16::try_from(probe.width()), u16::try_from(probe.height())) else {
            return Err(GifError::FrameTooLarge);
        };
        // Real time: the steps between frames, in hundredths of a second (GIF's unit).
        #[expect(
            clippy::cast_precision_loss,
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "a frame delay of a few hundred milliseconds"
        )]
        let delay = ((every as f64 * sim.config().dt * 100.0).round() as u16).clamp(2, 1000);
        let palette = palette();
        let flat: Vec<u8> = palette.iter().flatten().copied().collect();
        let mut encoder = Encoder::new(out, w, h, &flat)?;
        encoder.set_repeat(Repeat::Infinite)?;
        Ok(Self {
            encoder,
            every,
            zoom,
            delay,
            trails: Trails::default(),
            frames: 0,
            palette,
            nearest: HashMap::new(),
        })
    }

    /// Ends the GIF: its trailer written and the output flushed, so a full
    /// disk is an error here rather than a silently cut file.
    ///
    /// # Errors
    /// The output cannot take the end of the file.
    pub fn finish(self) -> Result<(), GifError> {
        let mut out = self.encoder.into_inner()?;
        Ok(out.flush()?)
    }

    /// The palette index nearest `c` (cached: a frame has few distinct colours).
    fn index_of(&mut self, c: [u8; 3]) -> u8 {
        if let Some(&i) = self.nearest.get(&c) {
            return i;
        }
        let d = |p: &[u8; 3]| {
            (0..3)
                .map(|k| (i32::from(p[k]) - i32::from(c[k])).pow(2))
                .sum::<i32>()
        };
        let best = (0..self.palette.len())
            .min_by_key(|&i| d(&self.palette[i]))
            .and_then(|i| u8::try_from(i).ok())
            .unwrap_or(0);
        self.nearest.insert(c, best);
        best
    }

    /// Takes the state after a step: every `every` steps (and the first) a frame.
    ///
    /// # Errors
    /// When the encoder fails.
    pub fn observe(&mut self, sim: &Simulation) -> Result<(), GifError> {
        self.trails.record(sim);
        if sim.step_count() % self.every != 0 {
            return Ok(());
        }
        let image = crate::figure::frame(
            sim,
            self.trails.paths(),
            self.zoom,
            layer::LINKS | layer::TRAILS | layer::SCALE_BAR,
        );
        let (Ok(width), Ok(height)) = (u16::try_from(image.width()), u16::try_from(image.height()))
        else {
            return Err(GifError::FrameTooLarge);
        };
        let indices: Vec<u8> = image
            .pixels()
            .map(|p| self.index_of([p.0[0], p.0[1], p.0[2]]))
            .collect();
        let frame = Frame {
            delay: self.delay,
            width,
            height,
            buffer: std::borrow::Cow::Owned(indices),
            ..Frame::default()
        };
        self.encoder.write_frame(&frame)?;
        self.frames += 1;
        Ok(())
    }

    /// Frames written.
    #[must_use]
    pub fn frames(&self) -> u64 {
        self.frames
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_bounded_whatever_is_asked() {
        assert_eq!(frame_interval(3000, None), 10);
        assert_eq!(frame_interval(3000, Some(50)), 50);
        assert_eq!(
            frame_interval(3000, Some(1)),
            10,
            "raised to stay within MAX_FRAMES"
        );
        assert_eq!(frame_interval(100, None), 1);
        assert_eq!(frame_interval(0, Some(0)), 1);
    }
}
