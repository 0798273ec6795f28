//! The geometry of the dust medium: its density profile, which the tracer integrates into
//! columns ∫ρ dl along each ray. How the dust looks (strength, colour) is the scene's business.

use crate::spacetime::exact::PHOTON_SPHERE_RADIUS;

/// Radius beyond which the dust density is the plain r⁻² law; between the photon sphere and
/// here it fades smoothly to zero.
pub const DUST_FADE_OUTER_RADIUS: f64 = 3.0;

/// The fade S(r) of the dust: a smoothstep from 0 at the photon sphere r = 3/2 to 1 at r = 3.
pub fn dust_fade(r: f64) -> f64 {
    let t = ((r - PHOTON_SPHERE_RADIUS) / (DUST_FADE_OUTER_RADIUS - PHOTON_SPHERE_RADIUS))
        .clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Dust density ρ(r) = S(r) / r², so the medium fades out towards the photon sphere.
pub fn dust_density(r: f64) -> f64 {
    dust_fade(r) / (r * r)
}

/// Dust column ∫ρ dl from `position` to infinity along the straight line with unit
/// direction `direction`, valid beyond the fade region: ∫ dl / r² = θ / d, where d is the
/// line's distance from the hole and θ the angle between the position and the direction.
pub fn straight_column_to_infinity(position: glam::DVec3, direction: glam::DVec3) -> f64 {
    let along = position.dot(direction);
    let distance = position.cross(direction).length();
    let angle = distance.atan2(along);
    if distance > 1e-12 * position.length() {
        angle / distance
    } else {
        1.0 / along
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn density_vanishes_inside_the_photon_sphere_and_follows_r_minus_two_outside() {
        assert_eq!(dust_density(1.2), 0.0);
        assert_eq!(dust_density(1.5), 0.0);
        assert_eq!(dust_density(7.0), 1.0 / 49.0);
        let mid = dust_density(2.25) * 2.25 * 2.25;
        assert!((mid - 0.5).abs() < 1e-12);
    }

    #[test]
    fn radial_column_is_one_over_r_and_tangent_column_is_pi_over_two_r() {
        let p = DVec3::new(0.0, 0.0, 10.0);
        assert!((straight_column_to_infinity(p, DVec3::Z) - 0.1).abs() < 1e-15);
        let tangent = straight_column_to_infinity(p, DVec3::X);
        assert!((tangent - std::f64::consts::FRAC_PI_2 / 10.0).abs() < 1e-15);
    }

    #[test]
    fn column_matches_numerical_quadrature() {
        let p = DVec3::new(4.0, 1.0, 6.0);
        let d = DVec3::new(0.2, -0.1, 1.0).normalize();
        let (mut sum, dl) = (0.0, 1e-3);
        for i in 0..20_000_000 {
            let x = p + d * ((i as f64 + 0.5) * dl);
            sum += dl / x.length_squared();
        }
        // Tail beyond 20000 units: ≈ 1/20000.
        let expected = sum + 1.0 / 20_000.0;
        assert!((straight_column_to_infinity(p, d) - expected).abs() < 1e-6);
    }
}
