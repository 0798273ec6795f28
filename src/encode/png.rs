//! PNG images: 8-bit or 16-bit sRGB through the display transform.

use std::io;
use std::path::Path;

use image::ImageEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};

use super::atomic::write_atomically;
use crate::color::display::{display_srgb8, display_srgb16, exposure_scale};
use crate::render::Film;

/// How hard the PNG encoder compresses: a trade of file size against time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PngCompression {
    /// Fast deflate with the Sub filter: quickest, files about twice as large.
    Fast,
    /// Balanced deflate with adaptive filtering.
    #[default]
    Default,
    /// Strongest deflate with adaptive filtering: smallest, slowest.
    Best,
}

/// The film's beauty pass as 8-bit sRGB, row by row: exposure `ev` stops, clipped.
pub fn beauty_srgb8(film: &Film, ev: f32) -> Vec<u8> {
    let scale = exposure_scale(ev);
    film.beauty
        .iter()
        .flat_map(|p| display_srgb8(p.rgb, scale))
        .collect()
}

/// The film's beauty pass as 16-bit sRGB samples, big-endian as PNG stores them.
fn beauty_srgb16_be(film: &Film, ev: f32) -> Vec<u8> {
    let scale = exposure_scale(ev);
    film.beauty
        .iter()
        .flat_map(|p| display_srgb16(p.rgb, scale))
        .flat_map(u16::to_be_bytes)
        .collect()
}

/// Writes the film's beauty pass to `path` as an 8-bit (or 16-bit) sRGB PNG, atomically.
pub fn write_png(
    film: &Film,
    ev: f32,
    compression: PngCompression,
    sixteen_bit: bool,
    path: &Path,
) -> io::Result<()> {
    let (bytes, colour) = if sixteen_bit {
        (beauty_srgb16_be(film, ev), image::ExtendedColorType::Rgb16)
    } else {
        (beauty_srgb8(film, ev), image::ExtendedColorType::Rgb8)
    };
    let (level, filter) = match compression {
        PngCompression::Fast => (CompressionType::Fast, FilterType::Sub),
        PngCompression::Default => (CompressionType::Default, FilterType::Adaptive),
        PngCompression::Best => (CompressionType::Best, FilterType::Adaptive),
    };
    write_atomically(path, |writer| {
        PngEncoder::new_with_quality(writer, level, filter)
            .write_image(&bytes, film.width, film.height, colour)
            .map_err(io::Error::other)
    })
}
