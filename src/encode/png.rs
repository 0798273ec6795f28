//! PNG images: 8-bit or 16-bit sRGB through a frame's display transform.

use std::io;
use std::path::Path;

use glam::Vec3;
use rayon::prelude::*;
use serde::Deserialize;

use super::atomic::write_atomically;
use crate::color::quantize::{dither_noise, srgb8, srgb8_dithered, srgb16};
use crate::color::tone::ToneTransform;
use crate::render::Film;
pub(crate) use file::{Deflate, RgbImage};

pub(crate) mod file;

/// How hard the PNG encoder compresses: a trade of file size against time.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum PngCompression {
    /// Fast deflate with the Sub filter: quickest, files about twice as large.
    Fast,
    /// Balanced deflate with adaptive filtering.
    #[default]
    Default,
    /// Strongest deflate with adaptive filtering: smallest, slowest.
    Best,
}

/// The film's beauty pass through `transform` as 8-bit sRGB, row by row.
pub fn beauty_srgb8(film: &Film, transform: &ToneTransform) -> Vec<u8> {
    beauty_bytes::<3>(film, |_, rgb| srgb8(transform.apply(rgb)))
}

/// [`beauty_srgb8`], dithered with the noise of frame `frame` when given
/// ([`dither_noise`]).
pub fn beauty_srgb8_dithered(
    film: &Film,
    transform: &ToneTransform,
    frame: Option<u32>,
) -> Vec<u8> {
    let Some(frame) = frame else {
        return beauty_srgb8(film, transform);
    };
    beauty_bytes::<3>(film, |(x, y), rgb| {
        srgb8_dithered(transform.apply(rgb), dither_noise(frame, x, y))
    })
}

/// The film's beauty pass through `transform` as 16-bit sRGB samples, big-endian as PNG
/// stores them.
fn beauty_srgb16_be(film: &Film, transform: &ToneTransform) -> Vec<u8> {
    beauty_bytes::<6>(film, |_, rgb| {
        let [r, g, b] = srgb16(transform.apply(rgb)).map(u16::to_be_bytes);
        [r[0], r[1], g[0], g[1], b[0], b[1]]
    })
}

/// The film's beauty pass as `N` bytes a pixel from `encode` (of the pixel's column and row
/// and its colour), row by row, each row converted in parallel straight into its place.
fn beauty_bytes<const N: usize>(
    film: &Film,
    encode: impl Fn((u32, u32), Vec3) -> [u8; N] + Sync,
) -> Vec<u8> {
    let width = (film.width as usize).max(1);
    let mut bytes = vec![0; film.beauty.len() * N];
    bytes
        .par_chunks_mut(width * N)
        .zip(film.beauty.par_chunks(width))
        .enumerate()
        .for_each(|(y, (row, pixels))| {
            for (x, (out, pixel)) in (0..).zip(row.chunks_exact_mut(N).zip(pixels)) {
                out.copy_from_slice(&encode((x, y as u32), pixel.rgb));
            }
        });
    bytes
}

/// Writes the film's beauty pass through `transform` to `path` as an 8-bit (or 16-bit)
/// sRGB PNG, atomically; an 8-bit one dithered with the noise of frame `dither` if given.
pub fn write_png(
    film: &Film,
    transform: &ToneTransform,
    (compression, sixteen_bit, dither): (PngCompression, bool, Option<u32>),
    path: &Path,
) -> io::Result<()> {
    let samples = if sixteen_bit {
        beauty_srgb16_be(film, transform)
    } else {
        beauty_srgb8_dithered(film, transform, dither)
    };
    let deflate = match compression {
        PngCompression::Fast => Deflate::Fast,
        PngCompression::Default => Deflate::Level(6),
        PngCompression::Best => Deflate::Level(9),
    };
    let image = RgbImage {
        width: film.width,
        height: film.height,
        sixteen_bit,
        samples: &samples,
    };
    write_atomically(path, |out| file::write(out, &image, deflate))
}
