//! The last step to 8-bit and 16-bit outputs: display values in [0, 1] (after
//! [`super::tone`]) through the sRGB transfer curve. Linear outputs (EXR) bypass it.

use std::sync::OnceLock;

use glam::Vec3;

use super::srgb::{encode_srgb8, linear_to_srgb};
use crate::hash::mix;

/// For each 8-bit code k > 0, the smallest linear value [`encode_srgb8`] maps to k or more,
/// found once by bisection over the f32 values in [0, 1] (the encoding is monotonic), so
/// that [`fast_srgb8`] reproduces it exactly with a few comparisons instead of a power.
fn thresholds() -> &'static [f32; 255] {
    static THRESHOLDS: OnceLock<[f32; 255]> = OnceLock::new();
    THRESHOLDS.get_or_init(|| {
        std::array::from_fn(|k| {
            let code = k as u8 + 1;
            let (mut low, mut high) = (0_u32, 1.0_f32.to_bits());
            while low < high {
                let mid = low + (high - low) / 2;
                if encode_srgb8(f32::from_bits(mid)) >= code {
                    high = mid;
                } else {
                    low = mid + 1;
                }
            }
            f32::from_bits(low)
        })
    })
}

/// [`encode_srgb8`] by a binary search of [`thresholds`]; NaN gives 0.
fn searched_srgb8(v: f32) -> u8 {
    if v.is_nan() {
        return 0;
    }
    thresholds().partition_point(|&t| t <= v) as u8
}

/// The smallest value whose code is not 0: every value below 2^-13 encodes to 0
/// (12.92 · 255 · 2^-13 ≈ 0.40).
const FIRST_BUCKET: f32 = 1.0 / 8192.0;
/// Bits of an f32 below those that name its bucket: a bucket is the values sharing an
/// exponent and the first 7 bits of the mantissa, within 1/128 of each other relatively,
/// over which the 8-bit code rises by less than one, so that it holds at most one threshold.
const BUCKET_SHIFT: u32 = 16;
/// The buckets from [`FIRST_BUCKET`] up to 1.
const BUCKETS: usize = ((1.0_f32.to_bits() - FIRST_BUCKET.to_bits()) >> BUCKET_SHIFT) as usize;

/// For each bucket of values from [`FIRST_BUCKET`] up to 1, the code of its smallest value
/// and the threshold within it where the code rises by one (infinity if it does not).
fn buckets() -> &'static [(f32, u8); BUCKETS] {
    static BUCKETS_TABLE: OnceLock<[(f32, u8); BUCKETS]> = OnceLock::new();
    BUCKETS_TABLE.get_or_init(|| {
        let thresholds = thresholds();
        std::array::from_fn(|bucket| {
            let low = FIRST_BUCKET.to_bits() + ((bucket as u32) << BUCKET_SHIFT);
            let high = f32::from_bits(low + (1 << BUCKET_SHIFT));
            let base = searched_srgb8(f32::from_bits(low));
            let next = thresholds.get(usize::from(base)).copied();
            let threshold = next.filter(|&t| t < high).unwrap_or(f32::INFINITY);
            (threshold, base)
        })
    })
}

/// [`encode_srgb8`] by one look-up in [`buckets`] and one comparison; NaN gives 0.
#[inline]
fn fast_srgb8(v: f32) -> u8 {
    if v.is_nan() || v < FIRST_BUCKET {
        return 0;
    }
    if v >= 1.0 {
        return 255;
    }
    let bucket = ((v.to_bits() - FIRST_BUCKET.to_bits()) >> BUCKET_SHIFT) as usize;
    let (threshold, base) = buckets()[bucket];
    base + u8::from(v >= threshold)
}

/// A linear display value (clamped to [0, 1]) as 8-bit sRGB.
pub fn srgb8(v: Vec3) -> [u8; 3] {
    [fast_srgb8(v.x), fast_srgb8(v.y), fast_srgb8(v.z)]
}

/// A linear display value `v` as 8-bit sRGB with `noise` (in codes, each in (−1, 1)) added
/// to each channel's sRGB value before it is rounded: dithered, so that a smooth gradient
/// darker or shallower than a code a few pixels wide shows as fine grain, not bands.
pub fn srgb8_dithered(v: Vec3, noise: [f32; 3]) -> [u8; 3] {
    let code = |c: f32, n: f32| {
        // Black and white stay as they are: no grain in the shadow or a clipped highlight.
        if c.is_nan() || c <= 0.0 {
            return 0;
        }
        if c >= 1.0 {
            return 255;
        }
        (linear_to_srgb(c) * 255.0 + n).round().clamp(0.0, 255.0) as u8
    };
    [
        code(v.x, noise[0]),
        code(v.y, noise[1]),
        code(v.z, noise[2]),
    ]
}

/// The dither noise of pixel (`x`, `y`) of frame `frame`, per channel: a triangular
/// distribution over (−1, 1) codes (the sum of two uniform values in (−½, ½)), which makes
/// the rounding's error independent of the signal. Chosen by a hash of the pixel and the
/// frame, so that every run of the frame gives the same bytes.
pub fn dither_noise(frame: u32, x: u32, y: u32) -> [f32; 3] {
    let z = mix((u64::from(frame) << 42) ^ (u64::from(y) << 21) ^ u64::from(x) ^ 0xd1b5_4a32);
    // Six 10-bit uniform values, two per channel.
    let uniform = |k: u32| (((z >> (10 * k)) & 0x3ff) as f32 + 0.5) / 1024.0;
    std::array::from_fn(|c| uniform(2 * c as u32) + uniform(2 * c as u32 + 1) - 1.0)
}

/// A linear display value (clamped to [0, 1]) as 16-bit sRGB.
pub fn srgb16(v: Vec3) -> [u16; 3] {
    [v.x, v.y, v.z].map(|c| (linear_to_srgb(c) * 65535.0).round() as u16)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dithered_codes_average_to_the_exact_level_where_rounding_bands() {
        // A display value whose sRGB level is 10.3 codes: rounded, always 10.
        let v = crate::color::srgb::srgb_to_linear(10.3 / 255.0);
        assert_eq!(srgb8(Vec3::splat(v)), [10; 3]);
        let (mut sum, mut elevens, n) = (0.0, 0, 200 * 100);
        for y in 0..100 {
            for x in 0..200 {
                let [r, g, b] = srgb8_dithered(Vec3::splat(v), dither_noise(3, x, y));
                for code in [r, g, b] {
                    assert!((9..=12).contains(&code), "{code}");
                    sum += f64::from(code);
                    elevens += u32::from(code == 11);
                }
            }
        }
        let mean = sum / f64::from(3 * n);
        assert!((mean - 10.3).abs() < 0.02, "{mean}");
        assert!(
            elevens > 3 * n / 5,
            "most of the grain is 10 and 11: {elevens}"
        );
        // Other frames, other grain; the same frame, the same.
        assert_eq!(dither_noise(3, 5, 7), dither_noise(3, 5, 7));
        assert_ne!(dither_noise(3, 5, 7), dither_noise(4, 5, 7));
        // Black and white stay black and white.
        for noise in [[-0.99; 3], [0.99; 3]] {
            assert_eq!(srgb8_dithered(Vec3::ZERO, noise), [0; 3]);
            assert_eq!(srgb8_dithered(Vec3::splat(2.0), noise), [255; 3]);
        }
    }

    #[test]
    fn half_is_188_and_the_ends_clamp() {
        assert_eq!(srgb8(Vec3::splat(0.5)), [188, 188, 188]);
        assert_eq!(srgb8(Vec3::new(4.0, 0.0, -1.0)), [255, 0, 0]);
        assert_eq!(srgb16(Vec3::new(4.0, 0.0, 0.5)), [65535, 0, 48192]);
    }

    #[test]
    fn each_bucket_holds_at_most_one_threshold() {
        let first = FIRST_BUCKET.to_bits();
        for t in thresholds() {
            let bucket = t
                .to_bits()
                .checked_sub(first)
                .expect("no threshold below 2^-13");
            let (threshold, _) = buckets()[(bucket >> BUCKET_SHIFT) as usize];
            assert_eq!(threshold, *t);
        }
        assert_eq!(encode_srgb8(f32::from_bits(first - 1)), 0);
    }

    #[test]
    fn the_threshold_search_and_the_buckets_equal_the_direct_encoding() {
        let mut v = 0.0_f32;
        while v < 1.01 {
            assert_eq!(searched_srgb8(v), encode_srgb8(v), "{v}");
            assert_eq!(fast_srgb8(v), encode_srgb8(v), "{v}");
            v = f32::from_bits(v.to_bits() + 997);
        }
        for bits in 0..=1.0_f32.to_bits() >> 6 {
            let v = f32::from_bits(bits << 6);
            assert_eq!(fast_srgb8(v), encode_srgb8(v), "{v}");
        }
        for t in thresholds() {
            for x in [
                *t,
                f32::from_bits(t.to_bits() - 1),
                f32::from_bits(t.to_bits() + 1),
            ] {
                assert_eq!(fast_srgb8(x), encode_srgb8(x), "{x}");
            }
        }
        assert_eq!(fast_srgb8(f32::NAN), 0);
        assert_eq!(fast_srgb8(-3.0), 0);
    }
}
