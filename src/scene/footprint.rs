//! The footprint of one pixel on the sphere of directions a sample ends on (the sky, or the
//! horizon sphere): how the end direction changes per pixel step across the image. The
//! renderer estimates it from neighbouring samples; the sky filters stars and textures with
//! it and the grids antialias their lines with it.

use glam::Vec3;

/// Changes of a unit direction per one-pixel step to the right (`dx`) and down (`dy`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// Change of the direction per pixel to the right.
    pub dx: Vec3,
    /// Change of the direction per pixel downwards.
    pub dy: Vec3,
}

impl Footprint {
    /// A footprint of `angle` radians per pixel along two directions orthogonal to `d`
    /// (used where no neighbouring sample gives a better estimate).
    pub fn isotropic(d: Vec3, angle: f32) -> Footprint {
        let (e1, e2) = d.any_orthonormal_pair();
        Footprint {
            dx: e1 * angle,
            dy: e2 * angle,
        }
    }

    /// The largest angular size of the footprint: |dx| + |dy| bounds the extent of the
    /// parallelogram it spans.
    pub fn extent(&self) -> f32 {
        self.dx.length() + self.dy.length()
    }
}
