//! Facts about Schwarzschild spacetime that do not depend on any picture: the static
//! observer's local frame and what an observer moving past it sees instead (aberration and
//! Doppler factor), exact closed-form results (deflection, shadow size), the disk's
//! circular orbits and the shift of their light, the Novikov–Thorne disk, and the
//! gravity-strength convention.
//!
//! Units: Schwarzschild radius r_s = 1, c = 1. A gravity strength s in [0, 1] scales the
//! bending of light: it is the spacetime of a hole with Schwarzschild radius s (s = 0 is flat
//! space, s = 1 the full hole). The opaque event-horizon sphere of the scene stays at r = 1
//! whatever s is, so switching gravity off shows the flat-space view of a black ball.

pub mod aberration;
pub mod disk_orbit;
pub mod exact;
pub mod thin_disk;

use glam::DVec3;

/// Radius of the event horizon in units of r_s.
pub const HORIZON_RADIUS: f64 = 1.0;

/// Converts a direction measured in a static observer's local orthonormal frame into the
/// initial tangent of the Cartesian "magic potential" geodesic:
///
/// tan ψ_loc = sqrt(1 - s/r) · tan ψ_c, i.e. direction ∝ sqrt(1 - s/r)·a·r̂ + t
///
/// where `local = a·r̂ + t` with t ⊥ r̂. The result is a unit vector. `position` must lie
/// outside r = s (the caller validates the observer's radius).
pub fn coordinate_direction(position: DVec3, local: DVec3, strength: f64) -> DVec3 {
    let radius = position.length();
    let radial_unit = position / radius;
    let radial = local.dot(radial_unit);
    let tangential = local - radial * radial_unit;
    let lapse = (1.0 - strength / radius).max(0.0).sqrt();
    (lapse * radial * radial_unit + tangential).normalize()
}

/// The shift 1/sqrt(1 − s/r) of light from infinity reaching a static observer at `radius`
/// in gravity `strength` (the blueshift of falling into the well: the static observer's
/// clock runs slow by sqrt(1 − s/r)); `radius`
/// must lie outside r = s.
pub fn static_blueshift(radius: f64, strength: f64) -> f64 {
    1.0 / (1.0 - strength / radius).sqrt()
}

/// The impact parameter b = L/E of the Cartesian geodesic that starts at `position` with
/// tangent `velocity`, from the first integral (u')² + u²(1 - s·u) = 1/b² of the orbit
/// equation: 1/b² = (|v|² - s·h²/r³) / h² with h = |x × v|.
pub fn impact_parameter_of(position: DVec3, velocity: DVec3, strength: f64) -> f64 {
    let h2 = position.cross(velocity).length_squared();
    (h2 / speed_at_infinity_squared(position, velocity, strength)).sqrt()
}

/// v_∞² = |v|² - s·h²/r³ with h = |x × v|: the conserved "energy" of the Cartesian
/// geodesic through `position` with tangent `velocity`, its squared speed far from the
/// hole (so that L/E = (x × v)/v_∞ and b = h/v_∞).
pub fn speed_at_infinity_squared(position: DVec3, velocity: DVec3, strength: f64) -> f64 {
    let h2 = position.cross(velocity).length_squared();
    let r = position.length();
    velocity.length_squared() - strength * h2 / (r * r * r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radial_directions_stay_radial_and_tangential_stay_tangential() {
        let p = DVec3::new(3.0, 4.0, 0.0);
        let out = coordinate_direction(p, p.normalize(), 1.0);
        assert!((out - p.normalize()).length() < 1e-15);
        let t = DVec3::new(-4.0, 3.0, 0.0).normalize();
        assert!((coordinate_direction(p, t, 1.0) - t).length() < 1e-15);
    }

    #[test]
    fn launch_direction_reproduces_the_static_observer_impact_parameter() {
        // b = r sin ψ_loc / sqrt(1 - 1/r), independent of the Cartesian picture.
        for &(r, psi) in &[(2.0_f64, 0.3_f64), (5.0, 1.2), (20.0, 2.5), (3.0, 1.5)] {
            let position = DVec3::new(0.0, 0.0, -r);
            let outward = DVec3::new(0.0, 0.0, -1.0);
            let side = DVec3::X;
            let local = psi.cos() * outward + psi.sin() * side;
            let v = coordinate_direction(position, local, 1.0);
            let b = impact_parameter_of(position, v, 1.0);
            let expected = r * psi.sin() / (1.0 - 1.0 / r).sqrt();
            assert!(
                (b - expected).abs() < 1e-12 * expected,
                "r={r} psi={psi}: {b} vs {expected}"
            );
        }
    }

    #[test]
    fn flat_space_changes_nothing() {
        let p = DVec3::new(1.5, -2.0, 7.0);
        let d = DVec3::new(0.3, 0.9, -0.1).normalize();
        assert!((coordinate_direction(p, d, 0.0) - d).length() < 1e-15);
    }
}
