//! The palette of a GIF: pure black plus up to 255 colours found by Wu's method and refined
//! by seeded k-means, both in Oklab, from samples of the frames.

use std::io;

use quantette::PaletteSize;
use quantette::color_space::{oklab_to_srgb8, srgb8_to_oklab};
use quantette::deps::palette::{Oklab, Srgb, cast};
use quantette::kmeans::{Kmeans, KmeansOptions};
use quantette::wu::{BinnerF32x3, WuF32x3};

use super::{BLACK, Rgb};

/// At most this many pixels are sampled to build a palette (over all frames for
/// [`GifPalette::Global`], per frame for [`GifPalette::PerFrame`]).
pub(super) const MAX_PALETTE_SAMPLES: usize = 2_000_000;

/// Colours quantette finds; black makes the 256th.
const QUANTISED_COLOURS: u8 = 255;

/// k-means draws this many samples (with replacement) from the palette samples of the whole
/// animation: quantette's default. Wu's palette is already close; on synthetic black-hole
/// frames anything from 2¹⁵ to 2²⁰ samples gave the same error to 3%.
pub(super) const GLOBAL_KMEANS_SAMPLES: u32 = 262_144;

/// k-means samples per frame for per-frame palettes: fewer, as there are many palettes.
pub(super) const FRAME_KMEANS_SAMPLES: u32 = 65_536;

/// The fixed seed of k-means' sampling, so palettes are reproducible.
const KMEANS_SEED: u64 = 0x6c65_6e73; // "lens"

/// Non-black pixels sampled from every frame: pixel `i` of frame `f` is taken when
/// `i ≡ f (mod stride)`, the stride keeping the total at most `cap`. Successive frames take
/// successive residues, so over an animation even a one-pixel star that never moves is seen.
/// Black is left out because it is added to every palette anyway.
pub(super) fn sample_colours(frames: &[Vec<u8>], cap: usize) -> Vec<Srgb<u8>> {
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
pub(super) fn build_palette(samples: &[Srgb<u8>], kmeans_samples: u32) -> io::Result<Vec<Rgb>> {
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
