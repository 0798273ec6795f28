//! Light from the thin disk's circular orbits: the orbit's kinematics and the exact shift
//! of the photons it sends to a static observer (the standard result for emitters on
//! circular equatorial orbits, as in Cunningham 1975, ApJ 202, 788).
//!
//! In a spacetime of strength s (a hole of Schwarzschild radius s, mass M = s/2), gas on a
//! circular geodesic at radius r has Ω = sqrt(s / (2r³)) and u^t = 1/sqrt(1 - 3s/(2r)). A
//! photon with λ = L_y/E reaches a static observer at r_obs with
//!
//! ```text
//! 1 + z = u^t · (1 - Ω λ) · sqrt(1 - s/r_obs),    g = 1/(1 + z).
//! ```
//!
//! The factor splits exactly into a Doppler part and a gravitational part,
//!
//! ```text
//! 1 + z = [γ (1 - Ω λ)] · [sqrt(1 - s/r_obs) / sqrt(1 - s/r)],
//! ```
//!
//! where γ = 1/sqrt(1 - v²) and v = sqrt(s / (2(r - s))) is the gas speed measured by a
//! static observer beside it (γ / sqrt(1 - s/r) = u^t): the first bracket is the energy
//! the gas sees over the energy a static observer at r sees (Ω λ = v cos θ there), the
//! second that static observer's energy over the camera's. [`Shifts`] switches each off
//! for teaching pictures.

use glam::DVec3;

use super::speed_at_infinity_squared;

/// Which parts of the shift apply.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shifts {
    /// The Doppler part γ(1 - Ωλ), from the gas's orbital motion (beaming, transverse
    /// time dilation).
    pub doppler: bool,
    /// The gravitational part sqrt(1 - s/r_obs)/sqrt(1 - s/r), from climbing out of the
    /// well to the camera.
    pub gravitational: bool,
}

impl Shifts {
    /// Both parts: the physical shift.
    pub const EXACT: Shifts = Shifts {
        doppler: true,
        gravitational: true,
    };
}

/// Where the light is received: a static observer (the camera).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticObserver {
    /// Distance from the hole (r_s).
    pub radius: f64,
    /// Gravity strength s of the spacetime.
    pub strength: f64,
}

/// A circular geodesic orbit in the disk plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CircularOrbit {
    /// Radius (r_s).
    pub radius: f64,
    /// Gravity strength s (the hole's Schwarzschild radius).
    pub strength: f64,
}

impl CircularOrbit {
    /// Whether a circular orbit of light-speed-limited matter exists here: outside the
    /// photon sphere r = 3s/2 (and anywhere in flat space).
    pub fn exists(&self) -> bool {
        self.radius > 1.5 * self.strength && self.radius.is_finite()
    }

    /// Ω = dφ/dt = sqrt(s / (2r³)).
    pub fn angular_velocity(&self) -> f64 {
        (self.strength / (2.0 * self.radius.powi(3))).sqrt()
    }

    /// u^t = dt/dτ = 1/sqrt(1 - 3s/(2r)).
    pub fn time_dilation(&self) -> f64 {
        1.0 / (1.0 - 1.5 * self.strength / self.radius).sqrt()
    }

    /// The gas speed measured by a static observer at the orbit: v = sqrt(s / (2(r - s))).
    pub fn local_speed(&self) -> f64 {
        (self.strength / (2.0 * (self.radius - self.strength))).sqrt()
    }

    /// Energy the gas measures over the energy a static observer beside it measures, for a
    /// photon with `lambda` = L_y/E: γ(1 - Ωλ).
    pub fn doppler_factor(&self, lambda: f64) -> f64 {
        let v = self.local_speed();
        (1.0 - self.angular_velocity() * lambda) / (1.0 - v * v).sqrt()
    }

    /// g = E_observed / E_emitted of a photon with `lambda` = L_y/E sent to a static
    /// observer at `observer_radius`, with the parts `shifts` asks for. NaN where the
    /// orbit does not exist.
    pub fn redshift_factor(&self, lambda: f64, observer_radius: f64, shifts: Shifts) -> f64 {
        if !self.exists() {
            return f64::NAN;
        }
        let s = self.strength;
        let mut one_plus_z = 1.0;
        if shifts.doppler {
            one_plus_z *= self.doppler_factor(lambda);
        }
        if shifts.gravitational {
            one_plus_z *= ((1.0 - s / observer_radius) / (1.0 - s / self.radius)).sqrt();
        }
        1.0 / one_plus_z
    }
}

/// λ = L_y/E, the photon's angular momentum about the disk axis (+y) per unit energy,
/// from a point of its traced path: `position` and the unit Cartesian tangent
/// `traced_direction` pointing away from the camera (the light itself travels the other
/// way). Positive when the light moves the way the disk turns.
///
/// In the Cartesian picture L/E = (x × v)/v_∞ with v_∞² = |v|² - s·h²/r³ the first
/// integral of the orbit equation (so |L/E| = b), and the light's v is -`traced_direction`.
pub fn axial_angular_momentum(position: DVec3, traced_direction: DVec3, strength: f64) -> f64 {
    let v = traced_direction.normalize();
    let v_inf_squared = speed_at_infinity_squared(position, v, strength);
    -position.cross(v).y / v_inf_squared.max(f64::MIN_POSITIVE).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isco_has_half_light_speed_and_the_textbook_energy() {
        let isco = CircularOrbit {
            radius: 3.0,
            strength: 1.0,
        };
        assert!((isco.local_speed() - 0.5).abs() < 1e-15);
        // Specific energy E = (1 - 1/r) u^t = sqrt(8/9) at the ISCO.
        let energy = (1.0 - 1.0 / 3.0) * isco.time_dilation();
        assert!((energy - (8.0_f64 / 9.0).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn the_split_factors_multiply_to_the_combined_formula() {
        for &(r, lambda, r_obs) in &[(3.0_f64, 2.0, 50.0_f64), (6.5, -4.0, 10.0), (2.0, 0.5, 3.0)] {
            let orbit = CircularOrbit {
                radius: r,
                strength: 1.0,
            };
            let combined = orbit.time_dilation()
                * (1.0 - orbit.angular_velocity() * lambda)
                * (1.0 - 1.0 / r_obs).sqrt();
            let g = orbit.redshift_factor(lambda, r_obs, Shifts::EXACT);
            assert!((1.0 / g - combined).abs() < 1e-13 * combined);
        }
    }

    #[test]
    fn a_radial_photon_has_only_the_time_dilation_and_well() {
        let orbit = CircularOrbit {
            radius: 4.0,
            strength: 1.0,
        };
        let g = orbit.redshift_factor(0.0, 1e12, Shifts::EXACT);
        assert!((g - (1.0 - 1.5 / 4.0_f64).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn flat_space_has_no_shift() {
        let orbit = CircularOrbit {
            radius: 4.0,
            strength: 0.0,
        };
        assert_eq!(orbit.redshift_factor(3.0, 20.0, Shifts::EXACT), 1.0);
    }

    #[test]
    fn orbits_inside_the_photon_sphere_do_not_exist() {
        let orbit = CircularOrbit {
            radius: 1.4,
            strength: 1.0,
        };
        assert!(orbit.redshift_factor(0.0, 10.0, Shifts::EXACT).is_nan());
    }

    #[test]
    fn lambda_is_the_impact_parameter_for_light_in_the_disk_plane() {
        // Light moving along -z at x = 1 turns the way the disk does (counter-clockwise
        // seen from +y), so the traced direction +z gives λ = +b in flat space.
        let lambda = axial_angular_momentum(DVec3::new(1.0, 0.0, 5.0), DVec3::Z, 0.0);
        assert!((lambda - 1.0).abs() < 1e-15);
        // Tilting the direction 60° out of the plane keeps b = 1 and halves L_y.
        let d = DVec3::new(0.0, 3.0_f64.sqrt() / 2.0, 0.5);
        let lambda = axial_angular_momentum(DVec3::X, d, 0.0);
        assert!((lambda - 0.5).abs() < 1e-15, "{lambda}");
    }
}
