//! sRGB transfer curves (IEC 61966-2-1), 8-bit encoding and Rec.709 luminance.

use glam::{DVec3, Vec3};

/// Rec.709 / sRGB luminance weights of linear (R, G, B): `Y = 0.2126 R + 0.7152 G + 0.0722 B`.
pub const LUMINANCE_WEIGHTS: DVec3 = DVec3::new(0.2126, 0.7152, 0.0722);

/// Linear value at which the encoding curve switches from the linear segment to the power law.
const LINEAR_BREAK: f32 = 0.003_130_8;
/// Encoded value at which the decoding curve switches from the linear segment to the power law.
const ENCODED_BREAK: f32 = 0.040_45;
/// Slope of the linear segment near black.
const LINEAR_SLOPE: f32 = 12.92;

/// Clamps to `[0, 1]`, mapping NaN to 0.
fn clamp_unit(v: f32) -> f32 {
    if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) }
}

/// Encodes a linear-light value with the sRGB transfer curve (IEC 61966-2-1).
///
/// The input is clamped to `[0, 1]` first (NaN maps to 0), so the result is in `[0, 1]`.
/// Uses `12.92 v` for `v ≤ 0.0031308` and `1.055 v^(1/2.4) − 0.055` above.
///
/// The standard's two pieces do not quite meet: just above the breakpoint the power law
/// lies about 3e-8 below the end of the linear segment. To keep the curve monotonic the
/// power-law piece is floored at that end value, which only affects the few `f32` inputs
/// within ~2e-9 above the breakpoint (by less than 3e-8).
pub fn linear_to_srgb(v: f32) -> f32 {
    let v = clamp_unit(v);
    if v <= LINEAR_BREAK {
        LINEAR_SLOPE * v
    } else {
        let power = 1.055 * v.powf(1.0 / 2.4) - 0.055;
        power.max(LINEAR_SLOPE * LINEAR_BREAK)
    }
}

/// Decodes an sRGB-encoded value to linear light (inverse of [`linear_to_srgb`]).
///
/// The input is clamped to `[0, 1]` first (NaN maps to 0). Uses `v / 12.92` for
/// `v ≤ 0.04045` and `((v + 0.055) / 1.055)^2.4` above; these pieces are monotonic
/// as specified (the power law starts slightly above the linear segment's end).
pub fn srgb_to_linear(v: f32) -> f32 {
    let v = clamp_unit(v);
    if v <= ENCODED_BREAK {
        v / LINEAR_SLOPE
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// Encodes a linear-light value to an 8-bit sRGB code: [`linear_to_srgb`], scaled by 255
/// and rounded to the nearest integer. Values ≤ 0 and NaN give 0, values ≥ 1 give 255.
pub fn encode_srgb8(v: f32) -> u8 {
    // The curve's output is within [0, 1], so the rounded product fits in a u8.
    (linear_to_srgb(v) * 255.0).round() as u8
}

/// Rec.709 luminance of a linear sRGB colour (see [`LUMINANCE_WEIGHTS`]).
pub fn luminance(rgb: Vec3) -> f32 {
    rgb.dot(LUMINANCE_WEIGHTS.as_vec3())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Published reference values of the sRGB curve at mid-grey.
    #[test]
    fn reference_values() {
        assert!((linear_to_srgb(0.5) - 0.735_357).abs() < 1e-5);
        assert!((srgb_to_linear(0.5) - 0.214_041).abs() < 1e-5);
        assert_eq!(linear_to_srgb(0.0), 0.0);
        assert!((linear_to_srgb(1.0) - 1.0).abs() < 1e-6);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-6);
        // Linear segment.
        assert!((linear_to_srgb(0.001) - 0.012_92).abs() < 1e-7);
        assert!((srgb_to_linear(0.02) - 0.02 / 12.92).abs() < 1e-9);
    }

    #[test]
    fn clamps_out_of_range_and_nan() {
        assert_eq!(linear_to_srgb(-1.0), 0.0);
        assert_eq!(linear_to_srgb(f32::NAN), 0.0);
        assert!((linear_to_srgb(7.0) - 1.0).abs() < 1e-6);
        assert!((linear_to_srgb(f32::INFINITY) - 1.0).abs() < 1e-6);
        assert_eq!(srgb_to_linear(-1.0), 0.0);
        assert_eq!(srgb_to_linear(f32::NAN), 0.0);
        assert!((srgb_to_linear(3.0) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn round_trip() {
        for i in 0..=100_000 {
            let v = i as f32 / 100_000.0;
            let back = srgb_to_linear(linear_to_srgb(v));
            assert!((back - v).abs() <= 1e-7 + 1e-5 * v, "v={v} back={back}");
            let e = linear_to_srgb(srgb_to_linear(v));
            assert!((e - v).abs() <= 1e-6, "v={v} e={e}");
        }
    }

    /// Checks `f` is non-decreasing on a dense grid plus every `f32` within ±4096 ulps
    /// of `knot` (where the pieces of the curve join).
    fn assert_monotonic(f: fn(f32) -> f32, knot: f32) {
        let grid = (0..=1_000_000).map(|i| i as f32 / 1_000_000.0);
        let knot_bits = knot.to_bits();
        let near_knot = (knot_bits - 4096..=knot_bits + 4096).map(f32::from_bits);
        for inputs in [grid.collect::<Vec<_>>(), near_knot.collect()] {
            for pair in inputs.windows(2) {
                let (a, b) = (f(pair[0]), f(pair[1]));
                assert!(
                    b >= a,
                    "not monotonic at {} -> {}: {a} > {b}",
                    pair[0],
                    pair[1]
                );
            }
        }
    }

    #[test]
    fn monotonic() {
        assert_monotonic(linear_to_srgb, LINEAR_BREAK);
        assert_monotonic(srgb_to_linear, ENCODED_BREAK);
    }

    #[test]
    fn encode_8bit() {
        assert_eq!(encode_srgb8(0.0), 0);
        assert_eq!(encode_srgb8(1.0), 255);
        assert_eq!(encode_srgb8(0.5), 188);
        assert_eq!(encode_srgb8(f32::NAN), 0);
        assert_eq!(encode_srgb8(-0.5), 0);
        assert_eq!(encode_srgb8(2.0), 255);
    }

    /// Decoding each 8-bit code and re-encoding it must return the same code.
    #[test]
    fn encode_inverts_decode_of_every_code() {
        for code in 0..=255u8 {
            let linear = srgb_to_linear(f32::from(code) / 255.0);
            assert_eq!(encode_srgb8(linear), code);
        }
    }

    #[test]
    fn luminance_weights() {
        assert!((luminance(Vec3::ONE) - 1.0).abs() < 1e-6);
        assert!((luminance(Vec3::X) - 0.2126).abs() < 1e-7);
        assert!((luminance(Vec3::Y) - 0.7152).abs() < 1e-7);
        assert!((luminance(Vec3::Z) - 0.0722).abs() < 1e-7);
    }
}
