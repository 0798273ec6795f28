//! Animated GIF output: 8-bit sRGB frames reduced to 256-colour palettes and LZW-encoded.
//!
//! Palettes come from `quantette`'s low-level API: Wu's method on a 64×64×64 histogram
//! fitted to the samples' range, refined by seeded k-means, both in Oklab; pure black is
//! always in the palette. Pixels are then mapped to the nearest palette colour by exact
//! Euclidean distance in 8-bit sRGB (through a lazily built 64³ grid of candidate lists),
//! with the chosen [`GifDither`]: sRGB mapping scored as well as Oklab mapping against
//! CIELAB on black-hole-like frames, and integer sRGB makes the exact search simple and
//! fast. Frames are quantised and compressed in parallel, each on its own, so the output
//! depends only on the input: the same frames always give the same bytes.

use std::borrow::Cow;
use std::io::{self, Write};
use std::path::Path;

use gif::{Encoder, EncodingError, Frame, Repeat};
use rayon::prelude::*;
use serde::Deserialize;

use super::FrameRate;
use super::atomic::write_atomically;
use dither::map_frame;
use palette::{
    FRAME_KMEANS_SAMPLES, GLOBAL_KMEANS_SAMPLES, MAX_PALETTE_SAMPLES, build_palette, sample_colours,
};

mod dither;
mod nearest;
mod palette;

/// How to dither the 8-bit frames down to the palette.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum GifDither {
    /// Floyd–Steinberg error diffusion, serpentine (rows alternate direction), diffusing the
    /// whole error. Smoothest gradients in a still, but the pattern depends on everything up
    /// and to the left, so it shimmers between frames of an animation.
    FloydSteinberg,
    /// A threshold pattern fixed in screen space (interleaved gradient noise), so unchanged
    /// areas dither identically in every frame and the pattern never crawls. The default.
    #[default]
    Ordered,
    /// Nearest palette colour, no dithering: exact, but smooth gradients band.
    None,
}

/// Where the palette comes from.
///
/// Either way a palette is at most 255 colours found by Wu's method on a 64×64×64
/// histogram fitted to the sampled colours' range, refined by k-means with a fixed seed,
/// plus pure black, which a black-hole picture is mostly made of. Both run in Oklab rather
/// than sRGB: Oklab's lightness spreads dark colours apart, so clustering spends
/// proportionally more entries on the dark sky; on a synthetic black-hole frame (CIELAB
/// ΔE, a third metric) Oklab palettes gave a quarter of the error of sRGB ones in the dark
/// gradients (0.07 against 0.33) with twice as many distinct dark levels, and both kept the
/// star colours exactly.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum GifPalette {
    /// One palette for the whole animation (the global colour table), from samples of every
    /// frame: colours stay put from frame to frame, so nothing flickers. Recommended.
    #[default]
    Global,
    /// A palette per frame (local colour tables), each from its own frame: better colours
    /// when frames differ a lot, but a colour may shift slightly between frames.
    PerFrame,
}

/// How [`write_gif`] encodes an animation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GifSettings {
    /// Frames per second. GIF delays are whole centiseconds, so they are spread: frame i
    /// waits round(100(i + 1)/fps) − round(100 i/fps), which keeps every delay within one
    /// centisecond of 100/fps and the sum of n frames' delays at round(100 n/fps); each is
    /// at least 2 (players show shorter ones as 10) and at most 65535 ([`frame_delays`]).
    pub fps: FrameRate,
    /// `None` loops forever; `Some(n)` plays the animation `n` extra times after the first
    /// (the NETSCAPE2.0 loop count, as `gif::Repeat::Finite`), so `Some(0)` plays it once.
    pub loop_count: Option<u16>,
    /// How frames are dithered to the palette.
    pub dither: GifDither,
    /// Where the palette comes from.
    pub palette: GifPalette,
}

/// An 8-bit sRGB colour.
type Rgb = [u8; 3];

/// Pure black: always in the palette, and black pixels are never dithered.
const BLACK: Rgb = [0, 0, 0];

/// Writes the frames (each `width*height*3` bytes of 8-bit sRGB, row-major, top row first) as
/// an animated GIF, atomically.
///
/// Returns an [`io::ErrorKind::InvalidInput`] error, before touching the file system, when
/// there are no frames, a frame has the wrong length, or a side is 0 or above 65535.
pub fn write_gif(
    frames: &[Vec<u8>],
    width: u32,
    height: u32,
    settings: &GifSettings,
    path: &Path,
) -> io::Result<()> {
    let canvas = validate(frames, width, height)?;
    let delays = frame_delays(settings.fps, frames.len());
    let (global_table, encoded) = quantise_frames(frames, canvas, &delays, settings)?;
    let repeat = settings.loop_count.map_or(Repeat::Infinite, Repeat::Finite);
    write_atomically(path, |writer| {
        write_stream(writer, canvas, &global_table, repeat, &encoded).map_err(into_io)
    })
}

/// The logical screen size.
#[derive(Clone, Copy, Debug)]
struct Canvas {
    /// Width in pixels.
    width: u16,
    /// Height in pixels.
    height: u16,
}

/// Checks the frames and size, returning the GIF screen size.
fn validate(frames: &[Vec<u8>], width: u32, height: u32) -> io::Result<Canvas> {
    if frames.is_empty() {
        return Err(invalid("a GIF needs at least one frame".into()));
    }
    let canvas = match (u16::try_from(width), u16::try_from(height)) {
        (Ok(w), Ok(h)) if w > 0 && h > 0 => Canvas {
            width: w,
            height: h,
        },
        _ => {
            return Err(invalid(format!(
                "a GIF is 1 to 65535 pixels on each side, not {width}×{height}"
            )));
        }
    };
    let expected = usize::from(canvas.width) * usize::from(canvas.height) * 3;
    if let Some((i, frame)) = frames.iter().enumerate().find(|(_, f)| f.len() != expected) {
        return Err(invalid(format!(
            "GIF frame {i} has {} bytes, but {width}×{height} RGB needs {expected}",
            frame.len()
        )));
    }
    Ok(canvas)
}

/// The delays in centiseconds of `count` frames at `fps`: frame i waits
/// round(100(i + 1)/fps) − round(100 i/fps) (computed exactly from the fraction), at least 2
/// and at most 65535.
pub fn frame_delays(fps: FrameRate, count: usize) -> Vec<u16> {
    let elapsed = |i: usize| fps.centiseconds_to(i as u64);
    // Clamped into u16's range first, so the cast is exact.
    (0..count)
        .map(|i| (elapsed(i + 1) - elapsed(i)).clamp(2, 65535) as u16)
        .collect()
}

/// The frame rate a GIF of `count` frames at `fps` really plays at, its delays being whole
/// centiseconds of at least 2.
pub fn playing_rate(fps: FrameRate, count: usize) -> f64 {
    let total: u64 = frame_delays(fps, count).iter().map(|&d| u64::from(d)).sum();
    100.0 * count as f64 / total.max(1) as f64
}

/// An [`io::ErrorKind::InvalidInput`] error.
fn invalid(message: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, message)
}

/// Quantises and LZW-compresses every frame (in parallel), returning the global colour
/// table (empty with per-frame palettes) and the encoded frames in order.
fn quantise_frames(
    frames: &[Vec<u8>],
    canvas: Canvas,
    delays: &[u16],
    settings: &GifSettings,
) -> io::Result<(Vec<u8>, Vec<Frame<'static>>)> {
    let width = usize::from(canvas.width);
    let frame_of = |i: usize, indices, palette| lzw_frame(canvas, delays[i], indices, palette);
    match settings.palette {
        GifPalette::Global => {
            let samples = sample_colours(frames, MAX_PALETTE_SAMPLES);
            let palette = build_palette(&samples, GLOBAL_KMEANS_SAMPLES)?;
            let encoded = frames
                .par_iter()
                .enumerate()
                .map(|(i, f)| frame_of(i, map_frame(f, width, &palette, settings.dither), None))
                .collect();
            Ok((palette.concat(), encoded))
        }
        GifPalette::PerFrame => {
            let encoded = frames
                .par_iter()
                .enumerate()
                .map(|(i, f)| {
                    let own = std::slice::from_ref(f);
                    let samples = sample_colours(own, MAX_PALETTE_SAMPLES);
                    let palette = build_palette(&samples, FRAME_KMEANS_SAMPLES)?;
                    let indices = map_frame(f, width, &palette, settings.dither);
                    Ok(frame_of(i, indices, Some(palette.concat())))
                })
                .collect::<io::Result<_>>()?;
            Ok((Vec::new(), encoded))
        }
    }
}

/// A full-screen GIF frame of palette `indices`, LZW-compressed, with an optional local
/// colour table.
fn lzw_frame(
    canvas: Canvas,
    delay: u16,
    indices: Vec<u8>,
    palette: Option<Vec<u8>>,
) -> Frame<'static> {
    let mut frame = Frame {
        delay,
        width: canvas.width,
        height: canvas.height,
        palette,
        buffer: Cow::Owned(indices),
        ..Frame::default()
    };
    frame.make_lzw_pre_encoded();
    frame
}

/// Writes the header, global colour table, loop extension, frames and trailer.
fn write_stream(
    writer: impl Write,
    canvas: Canvas,
    global_table: &[u8],
    repeat: Repeat,
    frames: &[Frame<'_>],
) -> Result<(), EncodingError> {
    let mut encoder = Encoder::new(writer, canvas.width, canvas.height, global_table)?;
    encoder.set_repeat(repeat)?;
    for frame in frames {
        encoder.write_lzw_pre_encoded_frame(frame)?;
    }
    encoder.into_inner().map(drop)
}

/// The gif crate's error as an I/O error, keeping I/O errors as they are.
fn into_io(error: EncodingError) -> io::Error {
    match error {
        EncodingError::Io(error) => error,
        other => io::Error::other(other),
    }
}

#[cfg(test)]
mod tests;
