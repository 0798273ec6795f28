//! The star field of the default sky: the Hipparcos catalogue, the
//! photometric conversions that turn catalogue entries into light, and a
//! spatial index for the small-cone queries made per pixel sample.
//!
//! Everything here is in the ICRS equatorial frame: x towards RA 0 on the
//! celestial equator, z towards the north celestial pole.

mod catalogue;
mod index;
mod table;

pub use catalogue::{Catalogue, CatalogueError, CatalogueStar};
pub use index::{IndexedStar, StarIndex};

use glam::DVec3;

/// Bluest B-V accepted by [`temperature_from_b_v`]; bluer values are clamped.
const B_V_MIN: f32 = -0.4;
/// Reddest B-V accepted by [`temperature_from_b_v`]; redder values are clamped.
const B_V_MAX: f32 = 2.0;

/// Unit vector of the equatorial coordinates `right_ascension` and
/// `declination` (radians): (cos δ cos α, cos δ sin α, sin δ).
pub fn equatorial_direction(right_ascension: f64, declination: f64) -> DVec3 {
    let (sin_ra, cos_ra) = right_ascension.sin_cos();
    let (sin_dec, cos_dec) = declination.sin_cos();
    DVec3::new(cos_dec * cos_ra, cos_dec * sin_ra, sin_dec)
}

/// Effective temperature in kelvin of a star of colour index `b_v`, by the
/// black-body fit of Ballesteros (2012):
/// T = 4600 K · (1 / (0.92 (B−V) + 1.7) + 1 / (0.92 (B−V) + 0.62)).
///
/// B-V is clamped to [-0.4, 2.0] first, the range where the fit is sensible.
pub fn temperature_from_b_v(b_v: f32) -> f32 {
    let b_v = b_v.clamp(B_V_MIN, B_V_MAX);
    4600.0 * (1.0 / (0.92 * b_v + 1.7) + 1.0 / (0.92 * b_v + 0.62))
}

/// Flux of a star of magnitude `magnitude` relative to a star of magnitude
/// zero: 10^(-0.4 m).
pub fn relative_flux(magnitude: f32) -> f32 {
    10.0_f32.powf(-0.4 * magnitude)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

    fn assert_close(actual: DVec3, expected: DVec3) {
        assert!(
            (actual - expected).length() < 1e-12,
            "{actual} != {expected}"
        );
    }

    #[test]
    fn equatorial_direction_follows_icrs_axes() {
        assert_close(equatorial_direction(0.0, 0.0), DVec3::X);
        assert_close(equatorial_direction(FRAC_PI_2, 0.0), DVec3::Y);
        assert_close(equatorial_direction(1.234, FRAC_PI_2), DVec3::Z);
        assert_close(equatorial_direction(0.5, -FRAC_PI_2), DVec3::NEG_Z);
        let half = FRAC_PI_4.cos();
        assert_close(
            equatorial_direction(FRAC_PI_4, FRAC_PI_4),
            DVec3::new(half * half, half * half, half),
        );
    }

    #[test]
    fn equatorial_directions_are_unit_vectors() {
        for step in 0..100 {
            let t = f64::from(step);
            let direction = equatorial_direction(t * 0.37, (t * 0.11).sin() * FRAC_PI_2);
            assert!((direction.length() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn sun_colour_gives_solar_temperature() {
        // The Sun: B-V 0.65, effective temperature 5772 K (IAU 2015 B3).
        let temperature = temperature_from_b_v(0.65);
        assert!((temperature - 5800.0).abs() < 150.0, "{temperature}");
    }

    #[test]
    fn zero_colour_gives_vega_like_temperature() {
        let temperature = temperature_from_b_v(0.0);
        assert!((temperature - 10_000.0).abs() < 500.0, "{temperature}");
    }

    #[test]
    fn temperature_decreases_with_b_v_and_is_clamped() {
        let mut previous = f32::INFINITY;
        for step in 0..=48 {
            let b_v = -0.4 + 0.05 * step as f32;
            let temperature = temperature_from_b_v(b_v);
            assert!(temperature < previous, "not decreasing at B-V {b_v}");
            previous = temperature;
        }
        assert_eq!(temperature_from_b_v(-3.0), temperature_from_b_v(B_V_MIN));
        assert_eq!(temperature_from_b_v(5.0), temperature_from_b_v(B_V_MAX));
    }

    #[test]
    fn flux_follows_the_magnitude_scale() {
        assert_eq!(relative_flux(0.0), 1.0);
        // Five magnitudes are a factor of 100 by definition (Pogson).
        assert!((relative_flux(5.0) - 0.01).abs() < 1e-8);
        assert!((relative_flux(-2.5) - 10.0).abs() < 1e-5);
        assert!((relative_flux(1.0) / relative_flux(2.0) - 100f32.powf(0.2)).abs() < 1e-5);
    }
}
