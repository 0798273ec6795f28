//! An independent reference for the tracer: the orbit equation integrated in the swept
//! angle φ, u'' + u = (3/2) s u² with u = 1/r, by a plain fine-step RK4. This is a different
//! formulation (a scalar ODE in φ) from the tracer's Cartesian one.

/// Where a photon is after sweeping each requested angle, or how it ended before.
#[derive(Debug, Clone, PartialEq)]
pub enum OrbitPoint {
    /// Radius reached at that swept angle.
    Radius(f64),
    /// Fell into r < 1 before reaching that angle.
    Captured,
    /// Escaped (r → ∞) before reaching that angle.
    Escaped,
}

/// Radii at the swept angles `angles` (increasing, radians) of a photon starting at radius
/// `r0` with impact parameter `b`, moving inwards, in gravity strength `s`.
pub fn orbit_radii(r0: f64, b: f64, s: f64, angles: &[f64]) -> Vec<OrbitPoint> {
    let u0 = 1.0 / r0;
    let slope2 = 1.0 / (b * b) - u0 * u0 * (1.0 - s * u0);
    assert!(slope2 >= 0.0, "no such photon at r0 = {r0} with b = {b}");
    let mut state = (u0, slope2.sqrt());
    let rhs = |(u, w): (f64, f64)| (w, -u + 1.5 * s * u * u);
    let h: f64 = 2e-5;
    let mut phi: f64 = 0.0;
    let mut out = Vec::new();
    for &target in angles {
        while phi < target {
            let step = h.min(target - phi);
            let k1 = rhs(state);
            let k2 = rhs((state.0 + 0.5 * step * k1.0, state.1 + 0.5 * step * k1.1));
            let k3 = rhs((state.0 + 0.5 * step * k2.0, state.1 + 0.5 * step * k2.1));
            let k4 = rhs((state.0 + step * k3.0, state.1 + step * k3.1));
            state.0 += step / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            state.1 += step / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            phi += step;
            if state.0 >= 1.0 {
                out.resize(angles.len(), OrbitPoint::Captured);
                return out;
            }
            if state.0 <= 0.0 {
                out.resize(angles.len(), OrbitPoint::Escaped);
                return out;
            }
        }
        out.push(OrbitPoint::Radius(1.0 / state.0));
    }
    out
}
