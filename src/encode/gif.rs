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
use quantette::PaletteSize;
use quantette::color_space::{oklab_to_srgb8, srgb8_to_oklab};
use quantette::deps::palette::{Oklab, Srgb, cast};
use quantette::kmeans::{Kmeans, KmeansOptions};
use quantette::wu::{BinnerF32x3, WuF32x3};
use rayon::prelude::*;

use super::atomic::write_atomically;

/// How to dither the 8-bit frames down to the palette.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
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
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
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
    /// Frames per second. The frame delay is `round(100 / fps)` centiseconds, at least 2
    /// (browsers play shorter delays as 10) and at most 65535.
    pub fps: f64,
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

/// At most this many pixels are sampled to build a palette (over all frames for
/// [`GifPalette::Global`], per frame for [`GifPalette::PerFrame`]).
const MAX_PALETTE_SAMPLES: usize = 2_000_000;

/// Colours quantette finds; black makes the 256th.
const QUANTISED_COLOURS: u8 = 255;

/// k-means draws this many samples (with replacement) from the palette samples of the whole
/// animation: quantette's default. Wu's palette is already close; on synthetic black-hole
/// frames anything from 2¹⁵ to 2²⁰ samples gave the same error to 3%.
const GLOBAL_KMEANS_SAMPLES: u32 = 262_144;

/// k-means samples per frame for per-frame palettes: fewer, as there are many palettes.
const FRAME_KMEANS_SAMPLES: u32 = 65_536;

/// The fixed seed of k-means' sampling, so palettes are reproducible.
const KMEANS_SEED: u64 = 0x6c65_6e73; // "lens"

/// Writes the frames (each `width*height*3` bytes of 8-bit sRGB, row-major, top row first) as
/// an animated GIF, atomically.
///
/// Returns an [`io::ErrorKind::InvalidInput`] error, before touching the file system, when
/// there are no frames, a frame has the wrong length, a side is 0 or above 65535, or `fps` is
/// not a positive finite number.
pub fn write_gif(
    frames: &[Vec<u8>],
    width: u32,
    height: u32,
    settings: &GifSettings,
    path: &Path,
) -> io::Result<()> {
    let canvas = validate(frames, width, height)?;
    let delay = frame_delay(settings.fps)?;
    let (global_table, encoded) = quantise_frames(frames, canvas, delay, settings)?;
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

/// The frame delay in centiseconds for `fps`.
fn frame_delay(fps: f64) -> io::Result<u16> {
    if !(fps.is_finite() && fps > 0.0) {
        return Err(invalid(format!(
            "GIF fps must be a positive number, not {fps}"
        )));
    }
    // Clamped into u16's range first, so the cast is exact.
    Ok((100.0 / fps).round().clamp(2.0, 65535.0) as u16)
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
    delay: u16,
    settings: &GifSettings,
) -> io::Result<(Vec<u8>, Vec<Frame<'static>>)> {
    let width = usize::from(canvas.width);
    let frame_of = |indices, palette| lzw_frame(canvas, delay, indices, palette);
    match settings.palette {
        GifPalette::Global => {
            let samples = sample_colours(frames, MAX_PALETTE_SAMPLES);
            let palette = build_palette(&samples, GLOBAL_KMEANS_SAMPLES)?;
            let encoded = frames
                .par_iter()
                .map(|f| frame_of(map_frame(f, width, &palette, settings.dither), None))
                .collect();
            Ok((palette.concat(), encoded))
        }
        GifPalette::PerFrame => {
            let encoded = frames
                .par_iter()
                .map(|f| {
                    let own = std::slice::from_ref(f);
                    let samples = sample_colours(own, MAX_PALETTE_SAMPLES);
                    let palette = build_palette(&samples, FRAME_KMEANS_SAMPLES)?;
                    let indices = map_frame(f, width, &palette, settings.dither);
                    Ok(frame_of(indices, Some(palette.concat())))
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

/// Non-black pixels sampled from every frame: pixel `i` of frame `f` is taken when
/// `i ≡ f (mod stride)`, the stride keeping the total at most `cap`. Successive frames take
/// successive residues, so over an animation even a one-pixel star that never moves is seen.
/// Black is left out because it is added to every palette anyway.
fn sample_colours(frames: &[Vec<u8>], cap: usize) -> Vec<Srgb<u8>> {
    let pixels: usize = frames.iter().map(|f| f.len() / 3).sum();
    let stride = pixels.div_ceil(cap.max(1)).max(1);
    frames
        .iter()
        .enumerate()
        .flat_map(|(f, frame)| frame.chunks_exact(3).skip(f % stride).step_by(stride))
        .filter(|p| *p != BLACK)
        .map(|p| Srgb::new(p[0], p[1], p[2]))
        .collect()
}

/// The palette for `samples`: pure black plus at most 255 colours from Wu's method (64³
/// histogram fitted to the samples' Oklab range) refined by k-means drawing
/// `kmeans_samples` samples with a fixed seed, in Oklab. Sorted and without duplicates, so
/// black is entry 0.
fn build_palette(samples: &[Srgb<u8>], kmeans_samples: u32) -> io::Result<Vec<Rgb>> {
    let mut palette = vec![BLACK];
    if !samples.is_empty() {
        let oklab = srgb8_to_oklab(samples);
        let binner = BinnerF32x3::<64, 64, 64>::new(component_ranges(&oklab));
        let seeds = WuF32x3::run_slice(&oklab, binner)
            .map_err(io::Error::other)?
            .palette(PaletteSize::from_u8_clamped(QUANTISED_COLOURS));
        let options = KmeansOptions::new()
            .sampling_factor(f32::INFINITY)
            .max_samples(kmeans_samples)
            .seed(KMEANS_SEED);
        let refined = Kmeans::run_slice(&oklab, seeds, options)
            .map_err(io::Error::other)?
            .into_palette();
        let srgb = oklab_to_srgb8(&refined);
        palette.extend(srgb.iter().map(|c| [c.red, c.green, c.blue]));
    }
    palette.sort_unstable();
    palette.dedup();
    Ok(palette)
}

/// The smallest and largest value of each Oklab component, widened where all values are
/// equal so the histogram's bins stay finite.
fn component_ranges(colours: &[Oklab]) -> [(f32, f32); 3] {
    let arrays: &[[f32; 3]] = cast::into_array_slice(colours);
    let mut ranges = [(f32::INFINITY, f32::NEG_INFINITY); 3];
    for colour in arrays {
        for (range, &value) in ranges.iter_mut().zip(colour) {
            *range = (range.0.min(value), range.1.max(value));
        }
    }
    ranges.map(|(low, high)| (low, high.max(low + 1e-3)))
}

/// Maps one frame to palette indices with the chosen dithering.
fn map_frame(frame: &[u8], width: usize, palette: &[Rgb], dither: GifDither) -> Vec<u8> {
    let mut nearest = NearestColor::new(palette);
    match dither {
        GifDither::None => frame
            .chunks_exact(3)
            .map(|p| nearest.index([p[0], p[1], p[2]]))
            .collect(),
        GifDither::Ordered => ordered_dither(frame, width, &mut nearest),
        GifDither::FloydSteinberg => floyd_steinberg(frame, width, &mut nearest),
    }
}

/// Values per side of a cell of the nearest-colour search: 4, so the cube is 64³ cells. On
/// dark frames a 4³ cell has about 15 candidates where an 8³ one has 40.
const CELL_BITS: u32 = 2;

/// Cells along each axis of the sRGB cube.
const CELLS_PER_AXIS: usize = 256 >> CELL_BITS;

/// Bits of the colour hash that pick a slot of [`NearestColor`]'s cache of recent answers.
const RECENT_BITS: u32 = 12;

/// Exact nearest palette colour by Euclidean distance in 8-bit sRGB. The cube is cut into
/// 64³ cells; the first query in a cell lists the palette entries that could be nearest to
/// any colour inside it (those whose distance to the cell's box is at most the smallest
/// farthest-corner distance of any entry), and later queries search only that list. Ties
/// go to the lowest index. A small direct-mapped cache of recent answers catches the
/// colours that repeat (the black sky above all); like the cells it only remembers what
/// the search would compute, so answers never depend on the order of queries.
struct NearestColor<'a> {
    /// The palette, at most 256 entries.
    palette: &'a [Rgb],
    /// Per cell, the range of its candidates in `candidates`, once built.
    cells: Vec<Option<(u32, u32)>>,
    /// All cells' candidate lists, back to back.
    candidates: Vec<u8>,
    /// Recent answers, by a hash of the colour.
    recent: Vec<Option<(Rgb, u8)>>,
}

impl<'a> NearestColor<'a> {
    /// A search over `palette` with no cells built yet.
    fn new(palette: &'a [Rgb]) -> Self {
        Self {
            palette,
            cells: vec![None; CELLS_PER_AXIS.pow(3)],
            candidates: Vec::new(),
            recent: vec![None; 1 << RECENT_BITS],
        }
    }

    /// The index of the palette colour nearest to `colour`.
    fn index(&mut self, colour: Rgb) -> u8 {
        let hash = u32::from_le_bytes([colour[0], colour[1], colour[2], 0]);
        let slot = (hash.wrapping_mul(0x9e37_79b1) >> (32 - RECENT_BITS)) as usize;
        match self.recent[slot] {
            Some((seen, index)) if seen == colour => index,
            _ => {
                let index = self.search(colour);
                self.recent[slot] = Some((colour, index));
                index
            }
        }
    }

    /// The index of the palette colour nearest to `colour`, from its cell's candidates.
    fn search(&mut self, colour: Rgb) -> u8 {
        let cell = cell_index(colour);
        let (start, end) = match self.cells[cell] {
            Some(range) => range,
            None => self.build_cell(cell, colour),
        };
        let mut best = (u32::MAX, 0);
        for &i in &self.candidates[start as usize..end as usize] {
            let d = distance2(colour, self.palette[usize::from(i)]);
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }

    /// Lists the candidates of `cell`, which holds `colour`, and returns their range.
    fn build_cell(&mut self, cell: usize, colour: Rgb) -> (u32, u32) {
        let low = colour.map(|c| c >> CELL_BITS << CELL_BITS);
        let high = low.map(|c| c | ((1 << CELL_BITS) - 1));
        let bounds: Vec<(u32, u32)> = self
            .palette
            .iter()
            .map(|&p| box_distances2(p, low, high))
            .collect();
        let limit = bounds.iter().map(|b| b.1).min().unwrap_or(0);
        let start = self.candidates.len();
        self.candidates.extend(
            (0..=u8::MAX)
                .zip(&bounds)
                .filter(|(_, b)| b.0 <= limit)
                .map(|(i, _)| i),
        );
        // At most 64³ cells of at most 256 candidates each: 2²⁶ fits in u32.
        let range = (start as u32, self.candidates.len() as u32);
        self.cells[cell] = Some(range);
        range
    }
}

/// The cell of the nearest-colour search that holds `colour`.
fn cell_index(colour: Rgb) -> usize {
    colour.iter().fold(0, |cell, &c| {
        cell * CELLS_PER_AXIS + usize::from(c >> CELL_BITS)
    })
}

/// Squared Euclidean distance between two colours.
fn distance2(a: Rgb, b: Rgb) -> u32 {
    a.iter()
        .zip(&b)
        .map(|(&x, &y)| u32::from(x.abs_diff(y)).pow(2))
        .sum()
}

/// The squared distances from `p` to the nearest and to the farthest point of the box
/// `low..=high`.
fn box_distances2(p: Rgb, low: Rgb, high: Rgb) -> (u32, u32) {
    let mut near = 0;
    let mut far = 0;
    for ((&c, &lo), &hi) in p.iter().zip(&low).zip(&high) {
        near += u32::from(c.abs_diff(c.clamp(lo, hi))).pow(2);
        far += u32::from(c.abs_diff(lo).max(c.abs_diff(hi))).pow(2);
    }
    (near, far)
}

/// Ordered dithering with a threshold fixed in screen space. A pixel whose colour `p` is not
/// in the palette lies between its nearest palette colour `a` and a partner `b`: the colour
/// nearest to `a + k·(p − a)` for the first of `k` = 2, 4, 8 that leaves `a`'s cell, i.e.
/// the next colour in the direction of the error. With `t` the fraction of the way from `a`
/// to `b` that `p` projects to, the pixel takes `b` where the interleaved gradient noise `n`
/// is below `t`, else `a`. On a 1-D ramp this is nearest-colour mapping of
/// `p + (n − ½)·spacing`, with the local spacing and its direction read off the palette
/// itself (up to `n → 1 − n`); a flat area's mean is `p`'s projection onto the segment `a`–`b`, never farther
/// from `p` than `a` is. Colours in the palette (black included) and errors too small to
/// reach a partner are not dithered, and unchanged pixels keep their index between frames.
fn ordered_dither(frame: &[u8], width: usize, nearest: &mut NearestColor<'_>) -> Vec<u8> {
    frame
        .chunks_exact(3)
        .enumerate()
        .map(|(i, p)| {
            let colour = [p[0], p[1], p[2]];
            let base = nearest.index(colour);
            match partner(nearest, base, colour) {
                Some((other, t)) if interleaved_gradient_noise(i % width, i / width) < t => other,
                _ => base,
            }
        })
        .collect()
}

/// The ordered-dithering partner of `colour`, whose nearest palette entry is `base`, and
/// the fraction of the way towards it that `colour` projects to (`0..=1`); `None` when
/// `colour` is in the palette or no partner is found.
fn partner(nearest: &mut NearestColor<'_>, base: u8, colour: Rgb) -> Option<(u8, f32)> {
    let from = nearest.palette[usize::from(base)].map(f32::from);
    let error = [0, 1, 2].map(|k| f32::from(colour[k]) - from[k]);
    if error == [0.0; 3] {
        return None;
    }
    let other = [2.0, 4.0, 8.0].into_iter().find_map(|reach: f32| {
        let probe = [0, 1, 2].map(|k| (from[k] + reach * error[k]).round().clamp(0.0, 255.0));
        Some(nearest.index(probe.map(|c| c as u8))).filter(|&i| i != base)
    })?;
    let to = nearest.palette[usize::from(other)].map(f32::from);
    let step = [0, 1, 2].map(|k| to[k] - from[k]);
    let along: f32 = (0..3).map(|k| error[k] * step[k]).sum();
    let length2: f32 = step.iter().map(|s| s * s).sum();
    Some((other, (along / length2).clamp(0.0, 1.0)))
}

/// Interleaved gradient noise (Jimenez 2014) at pixel `(x, y)`: a threshold in `[0, 1)`
/// fixed in screen space, `fract(52.9829189 · fract(0.06711056 x + 0.00583715 y))`.
fn interleaved_gradient_noise(x: usize, y: usize) -> f32 {
    let inner = (0.06711056 * x as f64 + 0.00583715 * y as f64).fract();
    (52.9829189 * inner).fract() as f32
}

/// Floyd–Steinberg error diffusion, serpentine: even rows run left to right, odd rows right
/// to left, and each pixel's whole error goes 7/16 ahead, 3/16 behind-below, 5/16 below and
/// 1/16 ahead-below. The wanted colour (pixel plus incoming error) is clamped to the cube
/// and rounded for the lookup; the error is measured from the clamped value. Pure-black
/// pixels stay black and swallow incoming error, so black areas get no speckles.
fn floyd_steinberg(frame: &[u8], width: usize, nearest: &mut NearestColor<'_>) -> Vec<u8> {
    let black = nearest.index(BLACK);
    let mut indices = vec![0; frame.len() / 3];
    let mut errors = ErrorRows::new(width);
    let rows = frame
        .chunks_exact(3 * width)
        .zip(indices.chunks_exact_mut(width));
    for (y, (pixels, row)) in rows.enumerate() {
        let forward = y % 2 == 0;
        for step in 0..width {
            let x = if forward { step } else { width - 1 - step };
            let colour = [pixels[3 * x], pixels[3 * x + 1], pixels[3 * x + 2]];
            row[x] = if colour == BLACK {
                black
            } else {
                let wanted = errors.wanted(x, colour);
                let index = nearest.index(wanted.map(|c| c.round() as u8));
                let chosen = nearest.palette[usize::from(index)].map(f32::from);
                errors.diffuse(x, forward, [0, 1, 2].map(|k| wanted[k] - chosen[k]));
                index
            };
        }
        errors.next_row();
    }
    indices
}

/// Diffused error for the current and the next row, with one guard slot at each end, so
/// pixel `x` is slot `x + 1`.
struct ErrorRows {
    /// Error arriving at this row's pixels.
    this: Vec<[f32; 3]>,
    /// Error arriving at the next row's pixels.
    next: Vec<[f32; 3]>,
}

impl ErrorRows {
    /// Zero error for rows of `width` pixels.
    fn new(width: usize) -> Self {
        Self {
            this: vec![[0.0; 3]; width + 2],
            next: vec![[0.0; 3]; width + 2],
        }
    }

    /// Pixel `x`'s colour plus its incoming error, clamped to `0..=255`.
    fn wanted(&self, x: usize, colour: Rgb) -> [f32; 3] {
        let error = self.this[x + 1];
        [0, 1, 2].map(|k| (f32::from(colour[k]) + error[k]).clamp(0.0, 255.0))
    }

    /// Spreads pixel `x`'s `error` to its neighbours ahead and below.
    fn diffuse(&mut self, x: usize, forward: bool, error: [f32; 3]) {
        let (behind, here, ahead) = if forward {
            (x, x + 1, x + 2)
        } else {
            (x + 2, x + 1, x)
        };
        let spread = |slot: &mut [f32; 3], weight: f32| {
            for (s, e) in slot.iter_mut().zip(error) {
                *s += weight * e;
            }
        };
        spread(&mut self.this[ahead], 7.0 / 16.0);
        spread(&mut self.next[behind], 3.0 / 16.0);
        spread(&mut self.next[here], 5.0 / 16.0);
        spread(&mut self.next[ahead], 1.0 / 16.0);
    }

    /// Moves on to the next row.
    fn next_row(&mut self) {
        std::mem::swap(&mut self.this, &mut self.next);
        self.next.fill([0.0; 3]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;
    use std::path::PathBuf;

    /// A fresh, empty scratch folder for one test.
    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lensing-gif-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// 12.5 fps (8 cs per frame), looping forever.
    fn settings(dither: GifDither, palette: GifPalette) -> GifSettings {
        GifSettings {
            fps: 12.5,
            loop_count: None,
            dither,
            palette,
        }
    }

    /// One frame as the gif crate's decoder sees it.
    struct Decoded {
        /// Frame delay, centiseconds.
        delay: u16,
        /// RGB expanded by the decoder itself.
        rgb: Vec<Rgb>,
        /// The raw palette indices.
        indices: Vec<u8>,
        /// Whether the frame has its own colour table.
        local_palette: bool,
    }

    /// Decodes `path` with the gif crate's decoder: screen size, repeat and frames.
    fn decode(path: &Path) -> ((u16, u16), Repeat, Vec<Decoded>) {
        let open = |output| {
            let mut options = gif::DecodeOptions::new();
            options.set_color_output(output);
            options.read_info(fs::File::open(path).unwrap()).unwrap()
        };
        let mut rgba = open(gif::ColorOutput::RGBA);
        let mut indexed = open(gif::ColorOutput::Indexed);
        let mut frames = Vec::new();
        while let Some(frame) = rgba.read_next_frame().unwrap() {
            let rgb = frame
                .buffer
                .chunks_exact(4)
                .map(|p| [p[0], p[1], p[2]])
                .collect();
            let delay = frame.delay;
            let raw = indexed.read_next_frame().unwrap().unwrap();
            frames.push(Decoded {
                delay,
                rgb,
                indices: raw.buffer.to_vec(),
                local_palette: raw.palette.is_some(),
            });
        }
        ((rgba.width(), rgba.height()), rgba.repeat(), frames)
    }

    /// `width × height` pixels of `colour_at(x, y)` as an RGB frame.
    fn image(width: u32, height: u32, colour_at: impl Fn(u32, u32) -> Rgb) -> Vec<u8> {
        (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .flat_map(|(x, y)| colour_at(x, y))
            .collect()
    }

    /// An RGB frame's pixels.
    fn pixels(frame: &[u8]) -> Vec<Rgb> {
        frame.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect()
    }

    /// Mean of a set of colours, per channel.
    fn mean(colours: impl Iterator<Item = Rgb>) -> [f64; 3] {
        let (mut sum, mut n) = ([0.0; 3], 0.0);
        for c in colours {
            for k in 0..3 {
                sum[k] += f64::from(c[k]);
            }
            n += 1.0;
        }
        sum.map(|s| s / n)
    }

    /// Euclidean distance from a mean colour to the true one.
    fn error(a: [f64; 3], truth: Rgb) -> f64 {
        (0..3)
            .map(|k| (a[k] - f64::from(truth[k])).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// Three 64×48 frames: a distinct solid colour above a black band.
    fn solid_frames() -> Vec<Vec<u8>> {
        [[200, 30, 40], [20, 180, 90], [250, 250, 120]]
            .iter()
            .map(|&c| image(64, 48, |_, y| if y < 30 { c } else { BLACK }))
            .collect()
    }

    #[test]
    fn solid_colours_decode_exactly_with_every_dither() {
        let dir = scratch("solid");
        let frames = solid_frames();
        for dither in [
            GifDither::None,
            GifDither::Ordered,
            GifDither::FloydSteinberg,
        ] {
            let path = dir.join(format!("{dither:?}.gif"));
            write_gif(
                &frames,
                64,
                48,
                &settings(dither, GifPalette::Global),
                &path,
            )
            .unwrap();
            let (size, repeat, decoded) = decode(&path);
            assert_eq!(size, (64, 48));
            assert_eq!(repeat, Repeat::Infinite);
            assert_eq!(decoded.len(), 3);
            for (frame, source) in decoded.iter().zip(&frames) {
                assert_eq!(frame.delay, 8, "round(100 / 12.5)");
                assert!(!frame.local_palette);
                assert_eq!(frame.rgb, pixels(source), "{dither:?}");
            }
        }
        fs::remove_dir_all(dir).unwrap();
    }

    /// A star's pixel and colour.
    type Star = ((u32, u32), Rgb);

    /// 256×32: a dark grey ramp 0..=40 left to right over a black bottom band, with a few
    /// isolated stars.
    fn dark_gradient_with_stars() -> (Vec<u8>, Vec<Star>) {
        let stars = vec![
            ((17, 5), [255, 255, 255]),
            ((90, 12), [255, 200, 150]),
            ((201, 3), [255, 255, 255]),
            ((240, 20), [255, 200, 150]),
        ];
        let frame = image(256, 32, |x, y| {
            match stars.iter().find(|(at, _)| *at == (x, y)) {
                Some((_, colour)) => *colour,
                None if y >= 24 => BLACK,
                None => [(x * 40 / 255) as u8; 3],
            }
        });
        (frame, stars)
    }

    #[test]
    fn dark_gradient_keeps_bright_stars_and_pure_black() {
        let dir = scratch("gradient");
        let path = dir.join("g.gif");
        let (frame, stars) = dark_gradient_with_stars();
        let frames = vec![frame.clone(), frame.clone()];
        write_gif(
            &frames,
            256,
            32,
            &settings(GifDither::None, GifPalette::Global),
            &path,
        )
        .unwrap();
        let (_, _, decoded) = decode(&path);
        let source = pixels(&frame);
        for out in &decoded {
            for ((x, y), colour) in &stars {
                let got = out.rgb[(y * 256 + x) as usize];
                let worst = (0..3).map(|k| got[k].abs_diff(colour[k])).max().unwrap();
                assert!(worst <= 12, "star {colour:?} came out {got:?}");
            }
            for (got, want) in out.rgb.iter().zip(&source) {
                if *want == BLACK {
                    assert_eq!(*got, BLACK);
                } else if want[0] <= 40 {
                    let worst = (0..3).map(|k| got[k].abs_diff(want[k])).max().unwrap();
                    assert!(worst <= 2, "ramp {want:?} came out {got:?}");
                }
            }
        }
        fs::remove_dir_all(dir).unwrap();
    }

    /// 96×64 of a smooth colourful field (far more than 256 colours) over black, with stars.
    fn busy_frame(star: Option<(u32, u32)>) -> Vec<u8> {
        image(96, 64, |x, y| {
            if Some((x, y)) == star {
                [255, 255, 255]
            } else if x < 8 {
                BLACK
            } else {
                [
                    (x * 255 / 95) as u8,
                    (y * 255 / 63) as u8,
                    ((x + y) * 80 / 158) as u8,
                ]
            }
        })
    }

    #[test]
    fn ordered_dither_is_fixed_in_screen_space() {
        let dir = scratch("ordered");
        let path = dir.join("o.gif");
        let frames = vec![
            busy_frame(None),
            busy_frame(None),
            busy_frame(Some((50, 30))),
        ];
        write_gif(
            &frames,
            96,
            64,
            &settings(GifDither::Ordered, GifPalette::Global),
            &path,
        )
        .unwrap();
        let (_, _, decoded) = decode(&path);
        assert_eq!(
            decoded[0].indices, decoded[1].indices,
            "identical frames differ"
        );
        let changed: Vec<usize> = (0..decoded[0].indices.len())
            .filter(|&i| decoded[0].indices[i] != decoded[2].indices[i])
            .collect();
        assert_eq!(
            changed,
            [30 * 96 + 50],
            "one new star moved other pixels' dither"
        );
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn ordered_dither_keeps_a_flat_area_mean_between_palette_entries() {
        let palette = [
            BLACK,
            [64, 64, 64],
            [128, 128, 128],
            [192, 192, 192],
            [255; 3],
        ];
        for truth in [[100, 100, 100], [150, 140, 135], [30, 35, 20]] {
            let frame = image(64, 64, |_, _| truth);
            let shown = |dither| {
                let indices = map_frame(&frame, 64, &palette, dither);
                mean(indices.iter().map(|&i| palette[usize::from(i)]))
            };
            let nearest = error(shown(GifDither::None), truth);
            let ordered = error(shown(GifDither::Ordered), truth);
            let diffused = error(shown(GifDither::FloydSteinberg), truth);
            assert!(
                ordered < 0.5 * nearest,
                "{truth:?}: ordered {ordered} vs nearest {nearest}"
            );
            assert!(
                diffused < 0.5 * nearest,
                "{truth:?}: diffused {diffused} vs {nearest}"
            );
        }
    }

    /// 128×64: a slow dark two-way gradient (thousands of colours, values up to 60) above a
    /// bright colourful field that takes most of the palette.
    fn dark_gradient_over_colour() -> Vec<u8> {
        image(128, 64, |x, y| {
            if y < 32 {
                let (r, b) = (x * 60 / 127, y * 60 / 31);
                [r, (r + b) / 3, b].map(|v| v as u8)
            } else {
                [(x * 2) as u8, ((y - 32) * 8) as u8, ((x + y) % 256) as u8]
            }
        })
    }

    #[test]
    fn dithering_keeps_local_means_of_a_dark_gradient_better_than_nearest_colour() {
        let dir = scratch("dither-mean");
        let frame = dark_gradient_over_colour();
        let source = pixels(&frame);
        // Mean error of the 8×8 blocks' mean colours over the dark half.
        let block_error = |dither| {
            let path = dir.join(format!("{dither:?}.gif"));
            write_gif(
                std::slice::from_ref(&frame),
                128,
                64,
                &settings(dither, GifPalette::Global),
                &path,
            )
            .unwrap();
            let shown = decode(&path).2.remove(0).rgb;
            let mut total = 0.0;
            for (bx, by) in (0..16).flat_map(|bx| (0..4).map(move |by| (bx, by))) {
                let block = (0..64).map(|i| (by * 8 + i / 8) * 128 + bx * 8 + i % 8);
                let want = mean(block.clone().map(|i| source[i]));
                let got = mean(block.map(|i| shown[i]));
                total += (0..3)
                    .map(|k| (want[k] - got[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
            }
            total / 64.0
        };
        let nearest = block_error(GifDither::None);
        let ordered = block_error(GifDither::Ordered);
        let diffused = block_error(GifDither::FloydSteinberg);
        assert!(
            ordered < 0.8 * nearest,
            "ordered {ordered} against nearest {nearest}"
        );
        assert!(
            diffused < 0.8 * nearest,
            "diffused {diffused} against nearest {nearest}"
        );
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn per_frame_palettes_are_local_colour_tables() {
        let dir = scratch("local");
        let path = dir.join("l.gif");
        let frames = solid_frames();
        for dither in [
            GifDither::None,
            GifDither::Ordered,
            GifDither::FloydSteinberg,
        ] {
            write_gif(
                &frames,
                64,
                48,
                &settings(dither, GifPalette::PerFrame),
                &path,
            )
            .unwrap();
            let (_, _, decoded) = decode(&path);
            assert_eq!(decoded.len(), 3);
            for (frame, source) in decoded.iter().zip(&frames) {
                assert!(frame.local_palette);
                assert_eq!(frame.rgb, pixels(source));
            }
        }
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn bad_input_is_rejected_and_writes_nothing() {
        let dir = scratch("bad");
        let path = dir.join("bad.gif");
        let good = settings(GifDither::Ordered, GifPalette::Global);
        let frame = vec![0u8; 4 * 3 * 3];
        let slow = GifSettings { fps: 0.0, ..good };
        let nan = GifSettings {
            fps: f64::NAN,
            ..good
        };
        let cases: [(&[Vec<u8>], u32, u32, &GifSettings); 6] = [
            (&[], 4, 3, &good),
            (&[frame.clone(), vec![0; 35]], 4, 3, &good),
            (std::slice::from_ref(&frame), 0, 3, &good),
            (&[vec![0; 70_000 * 3]], 70_000, 1, &good),
            (std::slice::from_ref(&frame), 4, 3, &slow),
            (std::slice::from_ref(&frame), 4, 3, &nan),
        ];
        for (frames, width, height, settings) in cases {
            let err = write_gif(frames, width, height, settings, &path).unwrap_err();
            assert_eq!(err.kind(), io::ErrorKind::InvalidInput, "{err}");
        }
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 0);
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn delay_and_loop_count_follow_the_settings() {
        let dir = scratch("timing");
        let path = dir.join("t.gif");
        let frames = solid_frames();
        for (fps, loop_count, delay, repeat) in [
            (60.0, Some(3), 2, Repeat::Finite(3)),
            (500.0, Some(0), 2, Repeat::Finite(0)),
            (3.0, None, 33, Repeat::Infinite),
        ] {
            let settings = GifSettings {
                fps,
                loop_count,
                ..settings(GifDither::None, GifPalette::Global)
            };
            write_gif(&frames, 64, 48, &settings, &path).unwrap();
            let (_, got_repeat, decoded) = decode(&path);
            assert_eq!(got_repeat, repeat);
            assert!(decoded.iter().all(|f| f.delay == delay), "{fps} fps");
        }
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn the_same_frames_give_the_same_bytes() {
        let dir = scratch("determinism");
        let frames: Vec<Vec<u8>> = (0..4).map(|i| busy_frame(Some((20 + i, 10)))).collect();
        for palette in [GifPalette::Global, GifPalette::PerFrame] {
            for dither in [
                GifDither::None,
                GifDither::Ordered,
                GifDither::FloydSteinberg,
            ] {
                let bytes = |name: &str| {
                    let path = dir.join(name);
                    write_gif(&frames, 96, 64, &settings(dither, palette), &path).unwrap();
                    fs::read(path).unwrap()
                };
                assert_eq!(bytes("a.gif"), bytes("b.gif"), "{palette:?} {dither:?}");
            }
        }
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn nearest_colour_search_agrees_with_brute_force() {
        let frame = busy_frame(Some((3, 3)));
        let palette = build_palette(&sample_colours(&[frame], 1000), 4096).unwrap();
        let mut nearest = NearestColor::new(&palette);
        let mut state = 12345u32;
        for _ in 0..20_000 {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let colour = [state >> 8, state >> 16, state >> 24].map(|v| v as u8);
            let got = palette[usize::from(nearest.index(colour))];
            let best = palette.iter().map(|&p| distance2(colour, p)).min().unwrap();
            assert_eq!(distance2(colour, got), best, "{colour:?}");
        }
    }
}
