//! The footprint of one pixel on the sphere of directions a sample ends on (the sky, or the
//! horizon sphere): how the end direction changes per pixel step across the image. The
//! renderer finds it from the exact lens map where the tracer knows it, else from
//! neighbouring samples; the sky filters stars and textures with it and the grids antialias
//! their lines with it. Near a fold of the lens map (an Einstein ring), where a linear
//! footprint cannot say where a star's images lie, it also carries the lens map itself.

use glam::Vec3;

/// Changes of a unit direction per one-pixel step to the right (`dx`) and down (`dy`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// Change of the direction per pixel to the right.
    pub dx: Vec3,
    /// Change of the direction per pixel downwards.
    pub dy: Vec3,
    /// The lens map around the sample, where it folds nearby.
    pub lens: Option<LensFrame>,
}

/// The lens map around a sample near a fold, in the terms of the spherically symmetric
/// lens: a ray leaves the camera in a plane through the lens axis (`radial`) at the launch
/// angle ψ from it, and ends in the same plane at the angle Θ(ψ); turning the plane about the
/// axis turns both alike. With it a point source's images are found exactly in azimuth and
/// to first order in Θ, on both sheets of the fold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LensFrame {
    /// The lens axis: the unit outward radial direction at the observer.
    pub radial: Vec3,
    /// The unit vector of the ray's plane perpendicular to `radial`, on the launch side.
    pub across: Vec3,
    /// Θ, the end's angle in the plane from `radial` towards `across`.
    pub end_angle: f32,
    /// ψ, the launch angle.
    pub launch_angle: f32,
    /// dΘ/dψ.
    pub stretch: f32,
    /// Pixels per radian of the launch direction, as (across, down) for a turn (δψ, sin ψ·δχ)
    /// of it in the plane and out of it: the inverse of the camera's pixel Jacobian, row by
    /// row.
    pub pixels_per_radian: [[f32; 2]; 2],
}

impl LensFrame {
    /// The same frame with its directions turned by `rotation`.
    #[must_use]
    pub fn rotated(&self, rotation: glam::Mat3) -> LensFrame {
        LensFrame {
            radial: rotation * self.radial,
            across: rotation * self.across,
            ..*self
        }
    }
}

impl Footprint {
    /// A footprint of `angle` radians per pixel along two directions orthogonal to `d`
    /// (used where no neighbouring sample gives a better estimate).
    pub fn isotropic(d: Vec3, angle: f32) -> Footprint {
        let (e1, e2) = d.any_orthonormal_pair();
        Footprint {
            dx: e1 * angle,
            dy: e2 * angle,
            lens: None,
        }
    }

    /// The largest angular size of the footprint: |dx| + |dy| bounds the extent of the
    /// parallelogram it spans.
    pub fn extent(&self) -> f32 {
        self.dx.length() + self.dy.length()
    }
}
