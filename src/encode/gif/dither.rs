//! Mapping a frame to palette indices: nearest colour, ordered dithering fixed in screen
//! space, or Floyd–Steinberg error diffusion.

use super::nearest::NearestColor;
use super::{BLACK, GifDither, Rgb};

/// Maps one frame to palette indices with the chosen dithering.
pub(super) fn map_frame(frame: &[u8], width: usize, palette: &[Rgb], dither: GifDither) -> Vec<u8> {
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
