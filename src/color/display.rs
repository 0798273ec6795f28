//! The display transform for 8-bit outputs: exposure, then clipping, then the sRGB transfer
//! curve. Linear outputs (EXR) bypass it.

use std::sync::OnceLock;

use glam::Vec3;

use super::srgb::{encode_srgb8, linear_to_srgb};

/// Linear scale of an exposure of `ev` stops: 2^ev.
pub fn exposure_scale(ev: f32) -> f32 {
    ev.exp2()
}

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
fn fast_srgb8(v: f32) -> u8 {
    if v.is_nan() {
        return 0;
    }
    thresholds().partition_point(|&t| t <= v) as u8
}

/// A linear radiance as display 8-bit sRGB at exposure scale `scale`.
pub fn display_srgb8(radiance: Vec3, scale: f32) -> [u8; 3] {
    let v = radiance * scale;
    [fast_srgb8(v.x), fast_srgb8(v.y), fast_srgb8(v.z)]
}

/// A linear radiance as display 16-bit sRGB at exposure scale `scale`.
pub fn display_srgb16(radiance: Vec3, scale: f32) -> [u16; 3] {
    let v = radiance * scale;
    [v.x, v.y, v.z].map(|c| (linear_to_srgb(c) * 65535.0).round() as u16)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_stop_doubles_and_white_clips() {
        assert_eq!(exposure_scale(1.0), 2.0);
        assert_eq!(display_srgb8(Vec3::splat(0.25), 2.0), [188, 188, 188]);
        assert_eq!(display_srgb8(Vec3::new(4.0, 0.0, -1.0), 1.0), [255, 0, 0]);
        assert_eq!(
            display_srgb16(Vec3::new(4.0, 0.0, 0.25), 2.0),
            [65535, 0, 48192]
        );
    }

    #[test]
    fn the_threshold_search_equals_the_direct_encoding() {
        let mut v = 0.0_f32;
        while v < 1.01 {
            assert_eq!(fast_srgb8(v), encode_srgb8(v), "{v}");
            v = f32::from_bits(v.to_bits() + 997);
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
