//! The Milky Way glow's model and the directions of the cube map's texels that tabulate it.
//! The build script tabulates the glow with this same code (see `build.rs`), so that a
//! render starts with its cube map ready-made; that is why this file uses nothing of the
//! crate (only `glam`).

use glam::{Mat3, Vec3};

/// Texels of each face of the cube map along one side.
pub(super) const SIZE: usize = 128;

/// Rows: galactic x (towards the centre), y (l = 90°), z (north galactic pole) in ICRS.
const ICRS_TO_GALACTIC: [[f32; 3]; 3] = [
    [-0.054_875_56, -0.873_437_1, -0.483_835],
    [0.494_109_43, -0.444_829_63, 0.746_982_2],
    [-0.867_666_1, -0.198_076_37, 0.455_983_8],
];

/// Colour of the disk of the Milky Way (linear RGB, unit-ish luminance).
const DISK_COLOUR: Vec3 = Vec3::new(1.0, 0.93, 0.84);
/// Colour of the bulge.
const BULGE_COLOUR: Vec3 = Vec3::new(1.0, 0.84, 0.64);

/// Galactic longitude and latitude (degrees; longitude in (-180, 180]) of an ICRS direction.
pub fn galactic_coordinates(icrs: Vec3) -> (f32, f32) {
    let m = Mat3::from_cols_array_2d(&ICRS_TO_GALACTIC).transpose();
    let g = m * icrs;
    (
        g.y.atan2(g.x).to_degrees(),
        g.z.clamp(-1.0, 1.0).asin().to_degrees(),
    )
}

/// Radiance of the glow towards the ICRS direction `icrs`, for a peak brightness of 1.
pub fn glow(icrs: Vec3) -> Vec3 {
    let (l, b) = galactic_coordinates(icrs);
    let gauss = |x: f32, width: f32| (-0.5 * (x / width) * (x / width)).exp();
    let along = 0.3 + 0.7 * gauss(l, 60.0);
    let band = gauss(b, 5.0 + 3.0 * (1.0 - gauss(l, 60.0)));
    let rift = 1.0 - 0.55 * gauss(b - 0.8, 1.4) * gauss(l - 20.0, 45.0);
    let bulge = 0.8 * gauss(l, 11.0) * gauss(b, 8.0);
    (DISK_COLOUR * (along * band * rift) + BULGE_COLOUR * bulge) * 0.5
}

/// The direction at coordinates (s, t), both in [-1, 1], of `face` (+x, -x, +y, -y, +z,
/// -z): the inverse of the cube map's choice of face and point.
pub(super) fn direction(face: usize, s: f32, t: f32) -> Vec3 {
    let sign = if face.is_multiple_of(2) { 1.0 } else { -1.0 };
    match face / 2 {
        0 => Vec3::new(sign, s, t),
        1 => Vec3::new(s, sign, t),
        _ => Vec3::new(s, t, sign),
    }
    .normalize()
}

/// The direction of the centre of texel `k` (face-major, then row by row).
pub(super) fn texel_direction(k: usize) -> Vec3 {
    let coordinate = |i: usize| (i as f32 + 0.5) / SIZE as f32 * 2.0 - 1.0;
    let (face, rest) = (k / (SIZE * SIZE), k % (SIZE * SIZE));
    direction(face, coordinate(rest % SIZE), coordinate(rest / SIZE))
}

/// The bytes of a cube map of `f`: each texel's value as three little-endian f32.
pub(super) fn tabulate(f: impl Fn(Vec3) -> Vec3) -> Vec<u8> {
    (0..6 * SIZE * SIZE)
        .flat_map(|k| f(texel_direction(k)).to_array())
        .flat_map(f32::to_le_bytes)
        .collect()
}
