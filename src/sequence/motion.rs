//! How the camera's observer moves relative to the static observer at its place, frame by
//! frame (the RON `camera.motion`): held at rest (the adiabatic camera), on a circular
//! geodesic orbit, falling freely from rest at infinity, or at a given velocity. The
//! velocity is what the static observer measures (with r_s = s for gravity strength s; in
//! units of M = s/2 these are the textbook v = sqrt(M/(r − 2M)) and sqrt(2M/r)):
//!
//! - circular geodesic orbit: v = sqrt(s / (2 (r − s))), across the radial direction, for
//!   r > 1.5 s (unstable below 3 s);
//! - radial free fall from rest at infinity: v = sqrt(s / r), inwards.

use glam::DVec3;

/// How the camera's observer moves.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum CameraMotion {
    /// At rest at every frame: a string of static observers along the path.
    #[default]
    Adiabatic,
    /// On the circular geodesic through the camera's position whose plane holds the radial
    /// direction and the path's motion across it, or `direction` (projected across the
    /// radial direction) where the path has none.
    CircularOrbit {
        /// The direction of motion where the path gives none.
        direction: Option<DVec3>,
    },
    /// Falling radially from rest at infinity.
    FreeFall,
    /// A constant velocity in scene axes, |v| < 1.
    Velocity(DVec3),
}

/// Why a camera cannot move as asked at some frame.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MotionError {
    /// The camera is inside the photon sphere, where no circular orbit exists.
    #[error(
        "a circular orbit exists only outside the photon sphere, r > {} (1.5 × gravity {}); \
         the camera is at r = {}",
        short(*limit),
        short(*strength),
        short(*radius)
    )]
    NoOrbitHere {
        /// The camera's radius.
        radius: f64,
        /// The gravity strength s.
        strength: f64,
        /// 1.5 s.
        limit: f64,
    },
    /// Neither the path nor `direction` gives a direction across the radial one.
    #[error(
        "a circular orbit needs a direction of motion across the radial direction, and the \
         camera path moves along none here (a still, or a pure dolly){}; give one with \
         CircularOrbit(direction: (x, y, z))",
        radial_given(given.as_ref())
    )]
    NoOrbitDirection {
        /// The `direction` given, along the radial direction, if one was.
        given: Option<DVec3>,
    },
}

/// `x` to six decimals at most, without trailing zeros (1.2999999999999998 is 1.3).
fn short(x: f64) -> String {
    let text = format!("{x:.6}");
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Below this fraction of the radius per frame, a path's motion across the radial direction
/// counts as none (a dolly's is rounding error).
const NO_MOTION: f64 = 1e-9;

impl CameraMotion {
    /// The observer's velocity relative to the static observer at `position`, in gravity
    /// `strength`, where the camera path moves by `path_motion` per frame.
    pub fn velocity(
        &self,
        position: DVec3,
        path_motion: DVec3,
        strength: f64,
    ) -> Result<DVec3, MotionError> {
        let radius = position.length();
        let outward = position / radius;
        match *self {
            CameraMotion::Adiabatic => Ok(DVec3::ZERO),
            CameraMotion::Velocity(velocity) => Ok(velocity),
            CameraMotion::FreeFall => Ok(-(strength / radius).sqrt() * outward),
            CameraMotion::CircularOrbit { direction } => {
                let limit = 1.5 * strength;
                if radius <= limit {
                    return Err(MotionError::NoOrbitHere {
                        radius,
                        strength,
                        limit,
                    });
                }
                let speed = circular_orbit_speed(radius, strength);
                if speed == 0.0 {
                    // Flat space: an orbit is at rest, whichever way it would go.
                    return Ok(DVec3::ZERO);
                }
                let across = orbit_direction(outward, radius, path_motion, direction)?;
                Ok(speed * across)
            }
        }
    }
}

/// The speed of the circular geodesic orbit at `radius` in gravity `strength` that the static
/// observer there measures: sqrt(s / (2 (r − s))).
pub fn circular_orbit_speed(radius: f64, strength: f64) -> f64 {
    (strength / (2.0 * (radius - strength))).sqrt()
}

/// The unit direction of a circular orbit through `radius`·`outward`: the path's motion
/// across `outward`, else `given` across it.
fn orbit_direction(
    outward: DVec3,
    radius: f64,
    path_motion: DVec3,
    given: Option<DVec3>,
) -> Result<DVec3, MotionError> {
    let across = |d: DVec3| d - d.dot(outward) * outward;
    let moving = across(path_motion);
    if moving.length() > NO_MOTION * radius {
        return Ok(moving.normalize());
    }
    let Some(given) = given else {
        return Err(MotionError::NoOrbitDirection { given: None });
    };
    let projected = across(given);
    if projected.length() <= 1e-9 * given.length() {
        return Err(MotionError::NoOrbitDirection { given: Some(given) });
    }
    Ok(projected.normalize())
}

/// What [`MotionError::NoOrbitDirection`] says of a `direction` given along r̂.
fn radial_given(given: Option<&DVec3>) -> String {
    given.map_or_else(String::new, |d| {
        format!(
            ", and the direction given, ({}, {}, {}), is along the radial direction",
            d.x, d.y, d.z
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orbit_speeds_follow_the_static_observers_formula() {
        // v = 1/sqrt(2(r − 1)) at full gravity: 1/sqrt(10) at r = 6, 1/2 at r = 3.
        assert!((circular_orbit_speed(6.0, 1.0) - 0.1_f64.sqrt()).abs() < 1e-15);
        assert!((circular_orbit_speed(3.0, 1.0) - 0.5).abs() < 1e-15);
        // Light speed at the photon sphere, and at rest in flat space.
        assert!((circular_orbit_speed(1.5, 1.0) - 1.0).abs() < 1e-15);
        assert_eq!(circular_orbit_speed(4.0, 0.0), 0.0);
    }

    #[test]
    fn a_circular_orbit_moves_across_the_radius_along_the_paths_motion() {
        let position = DVec3::new(0.0, 0.0, -8.0);
        let orbit = CameraMotion::CircularOrbit { direction: None };
        // A path moving partly outwards: only its motion across r̂ counts.
        let v = orbit
            .velocity(position, DVec3::new(0.3, 0.0, -0.4), 1.0)
            .unwrap();
        let expected = (1.0 / 14.0_f64).sqrt() * DVec3::X;
        assert!((v - expected).length() < 1e-15, "{v}");
    }

    #[test]
    fn a_still_orbit_takes_the_direction_given_across_the_radius_or_is_refused() {
        let position = DVec3::new(6.0, 0.0, 0.0);
        let given = CameraMotion::CircularOrbit {
            direction: Some(DVec3::new(1.0, 0.0, 2.0)),
        };
        let v = given.velocity(position, DVec3::ZERO, 1.0).unwrap();
        assert!((v - 0.1_f64.sqrt() * DVec3::Z).length() < 1e-15);
        // A pure dolly has no motion across r̂ either.
        let dolly = given.velocity(position, DVec3::new(-0.2, 0.0, 0.0), 1.0);
        assert!((dolly.unwrap() - v).length() < 1e-15);
        let none = CameraMotion::CircularOrbit { direction: None };
        assert!(matches!(
            none.velocity(position, DVec3::ZERO, 1.0),
            Err(MotionError::NoOrbitDirection { .. })
        ));
        // In flat space the orbit is at rest and needs no direction.
        assert_eq!(none.velocity(position, DVec3::ZERO, 0.0), Ok(DVec3::ZERO));
        let radial = CameraMotion::CircularOrbit {
            direction: Some(DVec3::X),
        };
        let error = radial.velocity(position, DVec3::ZERO, 1.0).unwrap_err();
        assert!(
            error.to_string().contains("along the radial direction"),
            "{error}"
        );
    }

    #[test]
    fn circular_orbits_are_refused_inside_the_photon_sphere_of_the_frames_gravity() {
        let orbit = CameraMotion::CircularOrbit { direction: None };
        let position = DVec3::new(0.0, 0.0, 1.4);
        assert!(matches!(
            orbit.velocity(position, DVec3::X, 1.0),
            Err(MotionError::NoOrbitHere { .. })
        ));
        // At half gravity the photon sphere is at 0.75.
        let v = orbit.velocity(position, DVec3::X, 0.5).unwrap();
        assert!((v.length() - circular_orbit_speed(1.4, 0.5)).abs() < 1e-15);
    }

    #[test]
    fn free_fall_from_infinity_falls_inwards_at_the_escape_speed() {
        let position = DVec3::new(0.0, 3.0, 4.0);
        let v = CameraMotion::FreeFall
            .velocity(position, DVec3::ZERO, 1.0)
            .unwrap();
        // v = 1/sqrt(r) = 1/sqrt(5), towards the hole.
        assert!((v - (-position / 5.0) / 5.0_f64.sqrt()).length() < 1e-15);
        let flat = CameraMotion::FreeFall.velocity(position, DVec3::ZERO, 0.0);
        assert_eq!(flat.unwrap(), DVec3::ZERO);
    }
}
