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

/// The swept angle Θ at which a ray launched by a static observer at `r0` at the local angle
/// `psi` from the outward radial direction escapes to infinity (u = 1/r reaches 0), in full
/// gravity, from the orbit equation integrated in φ by fine-step RK4 with u0' = -u0 √(1 - u0)
/// cot ψ; `None` if it falls in.
pub fn escape_angle(r0: f64, psi: f64) -> Option<f64> {
    let u0 = 1.0 / r0;
    let mut state = (u0, -u0 * (1.0 - u0).sqrt() * psi.cos() / psi.sin());
    let rhs = |(u, w): (f64, f64)| (w, -u + 1.5 * u * u);
    let h: f64 = 1e-4;
    let mut phi = 0.0;
    loop {
        let k1 = rhs(state);
        let k2 = rhs((state.0 + 0.5 * h * k1.0, state.1 + 0.5 * h * k1.1));
        let k3 = rhs((state.0 + 0.5 * h * k2.0, state.1 + 0.5 * h * k2.1));
        let k4 = rhs((state.0 + h * k3.0, state.1 + h * k3.1));
        let next = (
            state.0 + h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
            state.1 + h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
        );
        if next.0 >= 1.0 || phi > 100.0 {
            return None;
        }
        if next.0 <= 0.0 {
            // u is nearly linear in φ as it reaches 0: interpolate the crossing.
            return Some(phi + h * state.0 / (state.0 - next.0));
        }
        state = next;
        phi += h;
    }
}

/// The launch angle ψ in (0, `psi_max`) at which [`escape_angle`] is `theta`, by bisection
/// (Θ grows with ψ on the escaping side of the critical angle).
pub fn launch_angle_for(r0: f64, theta: f64, psi_max: f64) -> f64 {
    let (mut low, mut high) = (1e-9, psi_max);
    for _ in 0..60 {
        let mid = 0.5 * (low + high);
        match escape_angle(r0, mid) {
            Some(angle) if angle < theta => low = mid,
            _ => high = mid,
        }
    }
    0.5 * (low + high)
}

/// The magnification of the image of a point source at infinity that a static observer at
/// `r0` sees at the launch angle `psi`: the ratio of solid angles sin ψ / (|sin Θ| dΘ/dψ)
/// (the plane of the ray turns with its azimuth unchanged), dΘ/dψ by a central difference.
pub fn magnification(r0: f64, psi: f64) -> f64 {
    let h = 1e-6;
    let theta = escape_angle(r0, psi).expect("the image's ray escapes");
    let slope =
        (escape_angle(r0, psi + h).unwrap() - escape_angle(r0, psi - h).unwrap()) / (2.0 * h);
    psi.sin() / (theta.sin().abs() * slope)
}
