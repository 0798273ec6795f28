//! A cube map: a function of direction tabulated on the six faces of a cube, looked up
//! without trigonometry (the largest component picks the face, two divisions the point on
//! it) and blended bilinearly within a face. For smooth functions such as the Milky Way
//! glow, which are expensive to evaluate per sample.

use std::borrow::Cow;

use glam::Vec3;

use super::glow_model::{SIZE, tabulate};

/// A tabulated function of direction.
#[derive(Clone, Debug)]
pub struct CubeMap {
    /// Six faces of SIZE × SIZE texels, face-major, row by row, each three little-endian
    /// f32: tabulated at run time, or made at build time and read in place.
    texels: Cow<'static, [u8]>,
}

/// Bytes of one texel.
const TEXEL_LEN: usize = 12;

/// The face of a direction and its coordinates on it, both in [-1, 1].
fn face_coordinates(d: Vec3) -> (usize, f32, f32) {
    let a = d.abs();
    if a.x >= a.y && a.x >= a.z {
        let face = usize::from(d.x <= 0.0);
        (face, d.y / a.x, d.z / a.x)
    } else if a.y >= a.z {
        let face = 2 + usize::from(d.y <= 0.0);
        (face, d.x / a.y, d.z / a.y)
    } else {
        let face = 4 + usize::from(d.z <= 0.0);
        (face, d.x / a.z, d.y / a.z)
    }
}

impl CubeMap {
    /// Tabulates `f` at the centres of the texels.
    pub fn from_fn(f: impl Fn(Vec3) -> Vec3) -> CubeMap {
        CubeMap {
            texels: Cow::Owned(tabulate(f)),
        }
    }

    /// The map whose texels are `bytes` (as the build script tabulates them: six faces of
    /// 128 × 128 texels, face-major, row by row, each three little-endian f32).
    ///
    /// # Panics
    /// If `bytes` has not the length of six faces of texels.
    pub fn from_bytes(bytes: &'static [u8]) -> CubeMap {
        assert_eq!(
            bytes.len(),
            6 * SIZE * SIZE * TEXEL_LEN,
            "not a cube map's texels"
        );
        CubeMap {
            texels: Cow::Borrowed(bytes),
        }
    }

    /// The texel number `k`.
    #[inline]
    fn texel(texels: &[u8], k: usize) -> Vec3 {
        let bytes = &texels[k * TEXEL_LEN..(k + 1) * TEXEL_LEN];
        let channel =
            |i: usize| f32::from_le_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
        Vec3::new(channel(0), channel(4), channel(8))
    }

    /// The value towards `d` (any length but zero), blended bilinearly within its face;
    /// within half a texel of a face's edge the last two texels are extrapolated linearly.
    #[inline]
    pub fn sample(&self, d: Vec3) -> Vec3 {
        let (face, s, t) = face_coordinates(d);
        if !(s.is_finite() && t.is_finite()) {
            return Vec3::ZERO;
        }
        let position = |c: f32| (c + 1.0) * 0.5 * SIZE as f32 - 0.5;
        let (x, y) = (position(s), position(t));
        // Truncating the clamped, non-negative value is the floor.
        let base = |p: f32| (p.max(0.0) as usize).min(SIZE - 2);
        let (x0, y0) = (base(x), base(y));
        let (fx, fy) = (x - x0 as f32, y - y0 as f32);
        let texels: &[u8] = &self.texels;
        let at = |i: usize, j: usize| CubeMap::texel(texels, face * SIZE * SIZE + j * SIZE + i);
        let top = at(x0, y0).lerp(at(x0 + 1, y0), fx);
        let bottom = at(x0, y0 + 1).lerp(at(x0 + 1, y0 + 1), fx);
        top.lerp(bottom, fy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faces_and_directions_invert_each_other() {
        for d in [
            Vec3::X,
            -Vec3::Y,
            Vec3::new(0.3, -0.5, 0.8),
            Vec3::new(-0.9, 0.1, -0.2),
        ] {
            let d = d.normalize();
            let (face, s, t) = face_coordinates(d);
            assert!(
                (super::super::glow_model::direction(face, s, t) - d).length() < 1e-6,
                "{d}"
            );
        }
    }

    #[test]
    fn a_smooth_function_is_reproduced_closely_everywhere() {
        let f = |d: Vec3| Vec3::new(d.x * d.x, 0.5 + 0.5 * d.y, (d.z * 3.0).sin());
        let map = CubeMap::from_fn(f);
        for i in 0..2000 {
            let z = 1.0 - 2.0 * (i as f32 + 0.5) / 2000.0;
            let phi = i as f32 * 2.399_963;
            let s = (1.0 - z * z).sqrt();
            let d = Vec3::new(s * phi.cos(), s * phi.sin(), z);
            assert!((map.sample(d) - f(d)).abs().max_element() < 2e-3, "{d}");
        }
    }
}
