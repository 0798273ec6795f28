//! The display transform for 8-bit outputs: exposure, then clipping, then the sRGB transfer
//! curve. Linear outputs (EXR) bypass it.

use glam::Vec3;

use super::srgb::{encode_srgb8, linear_to_srgb};

/// Linear scale of an exposure of `ev` stops: 2^ev.
pub fn exposure_scale(ev: f32) -> f32 {
    ev.exp2()
}

/// A linear radiance as display 8-bit sRGB at exposure scale `scale`.
pub fn display_srgb8(radiance: Vec3, scale: f32) -> [u8; 3] {
    let v = radiance * scale;
    [encode_srgb8(v.x), encode_srgb8(v.y), encode_srgb8(v.z)]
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
}
