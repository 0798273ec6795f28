//! What an observer moving past the static observer sees: the aberration of every viewing
//! direction and the Doppler factor of the light along it (special relativity's aberration
//! and Doppler formulas, applied in the static observer's local frame, where spacetime is
//! flat to first order).
//!
//! The observer moves with velocity v (|v| < 1, measured by the static observer beside it,
//! γ = 1/sqrt(1 − v²)). A ray leaving its camera in the unit direction n′ (its own frame) is
//! the photon that arrived moving along −n′, with momentum p′ = −E′ n′. In the static frame
//! its momentum along v is p∥ = γ (p′∥ + v E′), across v unchanged, and its energy
//! E = γ E′ (1 − v·n′), so the static observer's direction of the ray is
//!
//! ```text
//! n = D (n′ + (κ (v·n′) − γ) v),   D = E′/E = 1/(γ (1 − v·n′)),   κ = γ²/(1 + γ),
//! ```
//!
//! (κ v = (γ − 1) v̂ / |v|, which stays finite at rest). Seen from the direction of motion,
//! cos θ = (cos θ′ − |v|)/(1 − |v| cos θ′): the sky crowds forward. D multiplies the energy
//! of every photon the moving camera receives, over what the static observer receives along
//! the same ray; ahead it is sqrt((1 + |v|)/(1 − |v|)).

use crate::rules::{Checked, finite_vector, require};
use glam::DVec3;

/// The change from a moving observer's viewing directions to the static observer's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Boost {
    /// The observer's velocity relative to the static observer, in scene axes.
    velocity: DVec3,
    /// γ = 1/sqrt(1 − v²).
    gamma: f64,
    /// κ = γ²/(1 + γ) = (γ − 1)/v².
    kappa: f64,
}

impl Boost {
    /// The static observer itself: directions unchanged, D = 1.
    pub const STATIC: Boost = Boost {
        velocity: DVec3::ZERO,
        gamma: 1.0,
        kappa: 0.5,
    };

    /// The boost of an observer moving at `velocity` past the static observer: finite
    /// numbers, in units of c, slower than light (|v| < 1).
    pub fn new(velocity: DVec3) -> Checked<Boost> {
        Boost::check_velocity(velocity, "velocity")?;
        let gamma = 1.0 / (1.0 - velocity.length_squared()).sqrt();
        Ok(Boost {
            velocity,
            gamma,
            kappa: gamma * gamma / (1.0 + gamma),
        })
    }

    /// The rule of an observer's velocity, given as `field`: finite, slower than light.
    pub fn check_velocity(velocity: DVec3, field: &str) -> Checked<()> {
        finite_vector(velocity, field)?;
        let speed = velocity.length();
        require(
            speed < 1.0,
            field,
            format_args!(
                "a speed below light's (|v| < 1, in units of c) is needed, got |v| = {speed}"
            ),
        )
    }

    /// The observer's velocity relative to the static observer.
    pub fn velocity(&self) -> DVec3 {
        self.velocity
    }

    /// Whether this is the static observer's (no motion).
    pub fn is_static(&self) -> bool {
        self.velocity == DVec3::ZERO
    }

    /// The static observer's unit direction of the ray that leaves the moving camera along
    /// the unit `moving` direction, and the ray's Doppler factor D = E_moving/E_static.
    #[inline]
    pub fn apply(&self, moving: DVec3) -> (DVec3, f64) {
        if self.is_static() {
            return (moving, 1.0);
        }
        let along = self.velocity.dot(moving);
        let doppler = 1.0 / (self.gamma * (1.0 - along));
        let direction = doppler * (moving + (self.kappa * along - self.gamma) * self.velocity);
        (direction, doppler)
    }

    /// How the static direction `static_direction` (= [`Boost::apply`] of `moving`, with
    /// Doppler factor `doppler`) changes when `moving` changes by `step` (perpendicular to
    /// it): the derivative of n = D (n′ + (κ v·n′ − γ) v), with dD = D² γ (v·δ),
    ///
    /// dn = D γ (v·δ) n + D (δ + κ (v·δ) v).
    ///
    /// Aberration is conformal: steps are turned and scaled by D, whatever their direction.
    #[inline]
    pub fn step(&self, static_direction: DVec3, doppler: f64, step: DVec3) -> DVec3 {
        let along = self.velocity.dot(step);
        doppler
            * (self.gamma * along * static_direction + step + self.kappa * along * self.velocity)
    }

    /// The most a pixel's angle grows from the moving camera's frame to the static
    /// observer's: D ahead, sqrt((1 + |v|)/(1 − |v|)).
    pub fn largest_doppler(&self) -> f64 {
        let speed = self.velocity.length();
        ((1.0 + speed) / (1.0 - speed)).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unit directions spread over the sphere.
    fn directions() -> impl Iterator<Item = DVec3> {
        (0..200).map(|i| {
            let t = f64::from(i);
            let z = 1.0 - 2.0 * (t + 0.5) / 200.0;
            let phi = t * 2.399_963_229_728_653;
            let s = (1.0 - z * z).sqrt();
            DVec3::new(s * phi.cos(), s * phi.sin(), z)
        })
    }

    #[test]
    fn angles_from_the_direction_of_motion_follow_the_aberration_formula() {
        let speed = 0.6;
        let axis = DVec3::new(1.0, 2.0, -0.5).normalize();
        let boost = Boost::new(speed * axis).unwrap();
        for moving in directions() {
            let (n, doppler) = boost.apply(moving);
            assert!((n.length() - 1.0).abs() < 1e-12);
            let cos_moving = moving.dot(axis);
            let cos_static = (cos_moving - speed) / (1.0 - speed * cos_moving);
            assert!((n.dot(axis) - cos_static).abs() < 1e-12);
            // The plane through the axis is kept: n lies in the plane of axis and n′.
            assert!(n.dot(axis.cross(moving)).abs() < 1e-12);
            let gamma = 1.0 / (1.0 - speed * speed).sqrt();
            assert!((doppler - 1.0 / (gamma * (1.0 - speed * cos_moving))).abs() < 1e-12);
        }
    }

    #[test]
    fn ahead_the_doppler_factor_is_the_relativistic_one_and_rest_changes_nothing() {
        let boost = Boost::new(DVec3::new(0.0, 0.0, 0.8)).unwrap();
        let (n, doppler) = boost.apply(DVec3::Z);
        assert!((n - DVec3::Z).length() < 1e-12);
        assert!((doppler - 3.0).abs() < 1e-12);
        assert!((boost.largest_doppler() - 3.0).abs() < 1e-12);
        for moving in directions() {
            assert_eq!(Boost::STATIC.apply(moving), (moving, 1.0));
            assert_eq!(
                Boost::new(DVec3::ZERO).unwrap().apply(moving),
                (moving, 1.0)
            );
        }
    }

    #[test]
    fn steps_are_the_derivative_of_the_map() {
        let boost = Boost::new(DVec3::new(0.3, -0.5, 0.2)).unwrap();
        for moving in directions() {
            let (n, doppler) = boost.apply(moving);
            let (e1, e2) = moving.any_orthonormal_pair();
            for e in [e1, e2] {
                let h = 1e-6;
                let ahead = boost.apply((moving + h * e).normalize()).0;
                let behind = boost.apply((moving - h * e).normalize()).0;
                let numeric = (ahead - behind) / (2.0 * h);
                let exact = boost.step(n, doppler, e);
                assert!((numeric - exact).length() < 1e-6, "{numeric} {exact}");
                // Conformal: every step is scaled by D.
                assert!((exact.length() - doppler).abs() < 1e-9);
            }
        }
    }
}
