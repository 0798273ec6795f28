//! A pinhole camera carried by an observer, static or moving past the static observer at its
//! place. Pixel directions are taken in the observer's own frame, whose axes are aligned with
//! the Cartesian ones; a moving observer's are turned into the static observer's by the
//! aberration of its [`Boost`], and the tracer converts those into geodesic tangents (see
//! [`crate::spacetime::coordinate_direction`]).
//! A stereo rig makes two such cameras, side by side with parallel axes and shifted
//! (off-axis) frustums.

use glam::{DVec2, DVec3};

use crate::rules::{Checked, in_range, require};
use crate::spacetime::aberration::Boost;

/// Why a camera cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CameraError {
    /// The look-at point equals the position.
    #[error("look_at must differ from position")]
    LookAtIsPosition,
    /// The up vector is zero or parallel to the viewing direction.
    #[error("up must not be zero or parallel to the viewing direction")]
    DegenerateUp,
    /// The field of view is outside [`Camera::FIELDS_OF_VIEW`].
    #[error("fov must be between 0.001 and 179 degrees, got {0}")]
    FieldOfView(f64),
}

/// An observer within rounding error of the disk plane (such as one placed at a polar
/// angle of exactly 90°, whose y comes out as 1e-16·r) is put on it, so that its rays do not
/// meet the plane at their very start and the picture does not flip with the sign of a
/// rounding error.
fn onto_disk_plane_if_within_rounding(position: DVec3) -> DVec3 {
    if position.y.abs() <= 1e-12 * position.length() {
        DVec3::new(position.x, 0.0, position.z)
    } else {
        position
    }
}

/// A stereo rig: two eyes `baseline` apart along the camera's right axis, their frustums
/// converging at `convergence` (by default the camera's distance from the hole), built by
/// [`StereoRig::new`], which checks their rules.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoRig {
    baseline: f64,
    convergence: Option<f64>,
}

impl StereoRig {
    /// Eyes `baseline` r_s apart (more than 0, less than 10), converging at the distance
    /// `convergence` of zero parallax (at least the baseline), or `None` for the distance to
    /// the hole at each frame.
    pub fn new(baseline: f64, convergence: Option<f64>) -> Checked<StereoRig> {
        require(
            baseline.is_finite() && baseline > 0.0 && baseline < 10.0,
            "baseline",
            format_args!("must be between 0 and 10 r_s, got {baseline}"),
        )?;
        if let Some(c) = convergence {
            require(
                c.is_finite() && c >= baseline,
                "convergence",
                format_args!("must be at least the baseline ({baseline}), got {c}"),
            )?;
        }
        Ok(StereoRig {
            baseline,
            convergence,
        })
    }

    /// Distance between the eyes in r_s.
    pub fn baseline(&self) -> f64 {
        self.baseline
    }

    /// Distance of zero parallax; `None` for the distance to the hole at each frame.
    pub fn convergence(&self) -> Option<f64> {
        self.convergence
    }
}

/// A pinhole camera: position, orthonormal basis and vertical field of view, built by
/// [`Camera::look_at`], which checks its rules.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    position: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    tan_half_fov: f64,
    shift: DVec2,
    boost: Boost,
}

impl Camera {
    /// The least and greatest vertical field of view, in degrees.
    pub const FIELDS_OF_VIEW: (f64, f64) = (1e-3, 179.0);

    /// The rule of a vertical field of view in degrees, given as `field`.
    pub fn check_fov(fov_degrees: f64, field: &str) -> Checked<()> {
        in_range(fov_degrees, Camera::FIELDS_OF_VIEW, field)
    }

    /// Where the observer is.
    pub fn position(&self) -> DVec3 {
        self.position
    }

    /// Unit viewing direction.
    pub fn forward(&self) -> DVec3 {
        self.forward
    }

    /// Unit right vector of the image (forward × up).
    pub fn right(&self) -> DVec3 {
        self.right
    }

    /// Unit up vector of the image, orthogonal to forward and right.
    pub fn up(&self) -> DVec3 {
        self.up
    }

    /// tan(fov/2) of the vertical field of view.
    pub fn tan_half_fov(&self) -> f64 {
        self.tan_half_fov
    }

    /// Off-axis shift of the image window, in units of the image plane at distance 1
    /// (tangent units): (0, 0) for an ordinary camera.
    pub fn shift(&self) -> DVec2 {
        self.shift
    }

    /// The observer's motion relative to the static observer at its position
    /// ([`Boost::STATIC`] for a static camera).
    pub fn boost(&self) -> Boost {
        self.boost
    }

    /// A camera at `position` looking at `look_at`, with `up` giving the image's vertical
    /// (it need not be orthogonal to the view) and a vertical field of view in degrees.
    pub fn look_at(
        position: DVec3,
        look_at: DVec3,
        up: DVec3,
        fov_degrees: f64,
    ) -> Result<Camera, CameraError> {
        if Camera::check_fov(fov_degrees, "fov").is_err() {
            return Err(CameraError::FieldOfView(fov_degrees));
        }
        let view = look_at - position;
        if view.length() <= 1e-12 * (1.0 + position.length()) {
            return Err(CameraError::LookAtIsPosition);
        }
        let forward = view.normalize();
        let side = forward.cross(up);
        if up.length() == 0.0 || side.length() <= 1e-9 * up.length() {
            return Err(CameraError::DegenerateUp);
        }
        let right = side.normalize();
        Ok(Camera {
            position: onto_disk_plane_if_within_rounding(position),
            forward,
            right,
            up: right.cross(forward),
            tan_half_fov: (fov_degrees.to_radians() * 0.5).tan(),
            shift: DVec2::ZERO,
            boost: Boost::STATIC,
        })
    }

    /// This camera carried by an observer moving at `velocity` (|velocity| < 1, in scene
    /// axes) relative to the static observer at its position: its axes stay the moving
    /// observer's, so `look_at` stays at the image centre. See [`Boost::new`] for the
    /// rules of `velocity`.
    pub fn moving_at(self, velocity: DVec3) -> Checked<Camera> {
        Ok(Camera {
            boost: Boost::new(velocity)?,
            ..self
        })
    }

    /// The same camera with its image window shifted off axis by `shift`, in units of the
    /// image plane at distance 1 (as a stereo eye's is).
    #[must_use]
    pub fn with_shift(self, shift: DVec2) -> Camera {
        Camera { shift, ..self }
    }

    /// The left and right eyes of a stereo rig on this camera: observers (moving as it does) at
    /// ∓ baseline/2 along the right axis, with parallel axes and image windows shifted
    /// towards each other so that their frustums converge at distance `convergence`
    /// (objects there have zero parallax).
    pub fn stereo_eyes(&self, baseline: f64, convergence: f64) -> [Camera; 2] {
        let half = 0.5 * baseline;
        let eye = |side: f64| Camera {
            position: onto_disk_plane_if_within_rounding(self.position + side * half * self.right),
            shift: self.shift + DVec2::new(-side * half / convergence, 0.0),
            ..*self
        };
        [eye(-1.0), eye(1.0)]
    }

    /// The unit direction, in the camera's own frame, through the image-plane point
    /// (`x`, `y`) of a `width`×`height` image, in pixel units from the top-left corner
    /// (pixel centres at i + 0.5). Pixels are square.
    pub fn local_direction(&self, x: f64, y: f64, width: u32, height: u32) -> DVec3 {
        let scale = 2.0 * self.tan_half_fov / f64::from(height);
        let horizontal = (x - 0.5 * f64::from(width)) * scale + self.shift.x;
        let vertical = (0.5 * f64::from(height) - y) * scale + self.shift.y;
        (self.forward + horizontal * self.right + vertical * self.up).normalize()
    }

    /// The static observer's unit direction of the ray through the image-plane point
    /// (`x`, `y`) (see [`Camera::local_direction`]), and the Doppler factor D of the camera's
    /// motion along it (1 for a static camera).
    #[inline]
    pub fn ray(&self, x: f64, y: f64, width: u32, height: u32) -> (DVec3, f64) {
        self.boost.apply(self.local_direction(x, y, width, height))
    }

    /// The angle subtended by one pixel at the image centre, in radians.
    pub fn pixel_angle(&self, height: u32) -> f64 {
        2.0 * self.tan_half_fov / f64::from(height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn default_camera() -> Camera {
        Camera::look_at(
            DVec3::new(0.0, 1.0, -20.0),
            DVec3::ZERO,
            DVec3::new(0.2, 1.0, 0.0),
            60.0,
        )
        .unwrap()
    }

    #[test]
    fn basis_is_orthonormal_and_right_handed() {
        let c = default_camera();
        for v in [c.forward, c.right, c.up] {
            assert!((v.length() - 1.0).abs() < 1e-12);
        }
        assert!(c.forward.dot(c.right).abs() < 1e-12);
        assert!(c.forward.dot(c.up).abs() < 1e-12);
        assert!((c.right.cross(c.up) - (-c.forward)).length() < 1e-12);
    }

    #[test]
    fn image_centre_looks_forward_and_edges_span_the_field_of_view() {
        let c = default_camera();
        let centre = c.local_direction(320.0, 240.0, 640, 480);
        assert!((centre - c.forward).length() < 1e-12);
        let top = c.local_direction(320.0, 0.0, 640, 480);
        let angle = top.dot(c.forward).acos().to_degrees();
        assert!((angle - 30.0).abs() < 1e-9);
        assert!(top.dot(c.up) > 0.0);
        let left = c.local_direction(0.0, 240.0, 640, 480);
        assert!(left.dot(c.right) < 0.0);
    }

    #[test]
    fn stereo_eyes_sit_a_baseline_apart_along_the_right_axis_and_converge() {
        let c = default_camera();
        let [left, right] = c.stereo_eyes(0.4, 20.0);
        let separation = right.position - left.position;
        assert!((separation - 0.4 * c.right).length() < 1e-12);
        assert!(((left.position + right.position) * 0.5 - c.position).length() < 1e-12);
        assert_eq!((left.forward, right.forward), (c.forward, c.forward));
        // The point 20 ahead of the rig's centre lies at both images' centres.
        let target = c.position + 20.0 * c.forward;
        for eye in [left, right] {
            let d = eye.local_direction(320.0, 240.0, 640, 480);
            let to_target = (target - eye.position).normalize();
            assert!((d - to_target).length() < 1e-12);
        }
    }

    #[test]
    fn degenerate_cameras_are_rejected() {
        let p = DVec3::new(0.0, 0.0, -10.0);
        assert_eq!(
            Camera::look_at(p, p, DVec3::Y, 60.0),
            Err(CameraError::LookAtIsPosition)
        );
        assert_eq!(
            Camera::look_at(p, DVec3::ZERO, DVec3::Z, 60.0),
            Err(CameraError::DegenerateUp)
        );
        assert_eq!(
            Camera::look_at(p, DVec3::ZERO, DVec3::Y, 180.0),
            Err(CameraError::FieldOfView(180.0))
        );
    }
}
