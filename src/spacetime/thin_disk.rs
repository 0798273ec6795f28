//! The Novikov–Thorne (Page–Thorne) thin accretion disk around a Schwarzschild hole: the
//! flux it radiates from each face, with zero torque at the ISCO (Novikov & Thorne 1973;
//! Page & Thorne 1974, ApJ 191, 499).
//!
//! Here the formulas use the mass as the unit, x = r/M (so x = 2r in units of r_s, and the
//! ISCO is x = 6). Page & Thorne's flux, F = Ṁ f / (4π r) with
//! f = -Ω' (E - ΩL)⁻² ∫ (E - ΩL) L' dx from the ISCO, becomes for Schwarzschild
//!
//! ```text
//! F(x) = (3Ṁ / 8π) · [√x - √6 + (√3/2) ln((√x + √3)(√6 - √3) / ((√x - √3)(√6 + √3)))]
//!                  / ((x - 3) x^(5/2))
//! ```

use std::f64::consts::PI;

/// The ISCO in units of M.
pub const ISCO_X: f64 = 6.0;

/// Where [`flux`] peaks, in units of M (found by golden-section search: 9.550928,
/// r = 4.775464 r_s).
pub const PEAK_X: f64 = 9.550_928_057_545_836;

/// Flux per unit accretion rate Ṁ radiated by one face at x = r/M (M = 1, c = G = 1);
/// zero at and inside the ISCO.
pub fn flux(x: f64) -> f64 {
    if x.is_nan() || x <= ISCO_X {
        return 0.0;
    }
    let (s3, s6, sx) = (3.0_f64.sqrt(), 6.0_f64.sqrt(), x.sqrt());
    let log = ((sx + s3) * (s6 - s3) / ((sx - s3) * (s6 + s3))).ln();
    let torque = sx - s6 + 0.5 * s3 * log;
    // Just outside the ISCO the two terms of the torque cancel to rounding error.
    (3.0 / (8.0 * PI) * torque / ((x - 3.0) * x.powf(2.5))).max(0.0)
}

/// The effective temperature at `r` (in r_s) relative to its maximum (at x = [`PEAK_X`]):
/// T/T_peak = (F(x)/F(x_peak))^(1/4), zero at and inside the ISCO r = 3.
pub fn relative_temperature(r: f64) -> f64 {
    (flux(2.0 * r) / flux(PEAK_X)).powf(0.25)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Specific energy of a circular orbit, (1 - 2/x)/sqrt(1 - 3/x) in units of M.
    fn specific_energy(x: f64) -> f64 {
        (1.0 - 2.0 / x) / (1.0 - 3.0 / x).sqrt()
    }

    #[test]
    fn vanishes_at_the_isco_and_is_positive_beyond() {
        assert_eq!(flux(ISCO_X), 0.0);
        assert_eq!(flux(4.0), 0.0);
        assert!(flux(6.0 + 1e-9) >= 0.0 && flux(6.0 + 1e-9) < 1e-12);
        assert!(flux(7.0) > 0.0 && flux(1e6) > 0.0);
        assert_eq!(relative_temperature(3.0), 0.0);
    }

    #[test]
    fn peaks_at_4_775464_schwarzschild_radii() {
        // Where the flux's slope changes sign, found by bisection on a central difference.
        let slope = |x: f64| flux(x + 1e-6) - flux(x - 1e-6);
        let (mut low, mut high) = (7.0, 14.0);
        for _ in 0..60 {
            let mid = 0.5 * (low + high);
            if slope(mid) > 0.0 {
                low = mid;
            } else {
                high = mid;
            }
        }
        let r_peak = 0.25 * (low + high);
        assert!((r_peak - 4.775464).abs() < 1e-6, "{r_peak}");
        assert!((PEAK_X - 2.0 * r_peak).abs() < 1e-6);
        assert!((relative_temperature(PEAK_X / 2.0) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn luminosity_at_infinity_is_the_binding_energy_of_the_isco() {
        // L∞/Ṁ = ∫ 4π x F(x) E(x) dx from the ISCO (both faces), which must equal the
        // efficiency 1 - E_isco = 1 - sqrt(8/9). Midpoint rule in t = x^(-1/2).
        let n = 200_000;
        let t_max = ISCO_X.powf(-0.5);
        let h = t_max / n as f64;
        let luminosity: f64 = (0..n)
            .map(|i| {
                let t = (i as f64 + 0.5) * h;
                let x = t.powi(-2);
                4.0 * PI * x * flux(x) * specific_energy(x) * 2.0 * t.powi(-3) * h
            })
            .sum();
        let efficiency = 1.0 - (8.0_f64 / 9.0).sqrt();
        assert!(
            (luminosity - efficiency).abs() < 1e-6 * efficiency,
            "{luminosity} vs {efficiency}"
        );
    }

    #[test]
    fn far_out_it_follows_the_newtonian_r_to_the_minus_3() {
        // F → 3Ṁ/(8π x³) for x ≫ 6 (the torque factor tends to 1 - sqrt(6/x) corrections).
        let x: f64 = 1e8;
        let newtonian = 3.0 / (8.0 * PI * x.powi(3));
        assert!((flux(x) / newtonian - 1.0).abs() < 1e-3);
    }
}
