//! Exact closed-form Schwarzschild results that the tests and the renderer check against.
//!
//! Units: Schwarzschild radius r_s = 2M = 1, c = G = 1. Radii are areal (Schwarzschild)
//! radii, impact parameters are b = L/E, angles are in radians.
//!
//! * Carlson's symmetric elliptic integral R_F and, from it, the Legendre integrals K(m) and
//!   F(φ | m) (parameter m = k²);
//! * Darwin's exact light deflection angle as a function of the impact parameter b;
//! * Synge's angular radius of the shadow seen by a static observer, and the impact
//!   parameter of a ray seen by a static observer at a given local angle.
//!
//! The shadow and impact-parameter functions come in a `_for_strength` form as well: a
//! gravity strength s ∈ [0, 1] is the spacetime of a hole of Schwarzschild radius s, so
//! b_c → s·b_c and 1 − 1/r → 1 − s/r (s = 0 is flat space).

use std::f64::consts::PI;

/// Critical impact parameter b_c = 3√3/2 (= 3√3·M): rays with b < b_c fall into the hole,
/// rays with b > b_c escape; b = b_c winds onto the photon sphere.
pub const CRITICAL_IMPACT_PARAMETER: f64 = 2.598076211353316;

/// Photon sphere radius r_ph = 3/2 (= 3M), the radius of the unstable circular photon orbits,
/// where b² = r³/(r − 1) is smallest.
pub const PHOTON_SPHERE_RADIUS: f64 = 1.5;

/// Radius of the innermost stable circular orbit of massive particles, r_isco = 3 (= 6M).
pub const ISCO_RADIUS: f64 = 3.0;

/// Carlson's tolerance r: the relative truncation error of the fifth-order series that ends
/// the duplication is of order r, so r = ε gives full double precision.
const RF_TOLERANCE: f64 = f64::EPSILON;

/// Carlson's symmetric elliptic integral of the first kind,
///
/// R_F(x, y, z) = ½ ∫₀^∞ dt / √((t + x)(t + y)(t + z)),
///
/// by the duplication algorithm of Carlson (1995), "Numerical computation of real or complex
/// elliptic integrals", eqs. (2.2)–(2.4). With λ = √x√y + √x√z + √y√z, each step maps
/// (x, y, z, A) → ((x + λ)/4, (y + λ)/4, (z + λ)/4, (A + λ)/4), which leaves R_F unchanged
/// (duplication theorem R_F(x, y, z) = 2 R_F(x + λ, y + λ, z + λ), and R_F is homogeneous of
/// degree −½). It stops at the first n with 4⁻ⁿQ < |Aₙ|, where A₀ = (x + y + z)/3 and
/// Q = (3r)^(−1/6) · max{|A₀ − x|, |A₀ − y|, |A₀ − z|}; then with
/// X = (A₀ − x)/(4ⁿAₙ), Y = (A₀ − y)/(4ⁿAₙ), Z = −X − Y, E₂ = XY − Z², E₃ = XYZ:
///
/// R_F = Aₙ^(−½) · (1 − E₂/10 + E₃/14 + E₂²/24 − 3E₂E₃/44).
///
/// Needs finite x, y, z ≥ 0 with at most one of them zero; returns +∞ when two are zero (the
/// integral diverges) and NaN for negative or non-finite arguments.
fn carlson_rf(x: f64, y: f64, z: f64) -> f64 {
    let start = [x, y, z];
    if start.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
        return f64::NAN;
    }
    if start.iter().filter(|v| **v == 0.0).count() > 1 {
        return f64::INFINITY;
    }
    let a0 = (x + y + z) / 3.0;
    let spread = start.iter().map(|v| (a0 - v).abs()).fold(0.0, f64::max);
    let q = (3.0 * RF_TOLERANCE).powf(-1.0 / 6.0) * spread;
    let [mut xn, mut yn, mut zn] = start;
    let mut an = a0;
    let mut scale = 1.0; // 4⁻ⁿ
    while scale * q >= an.abs() {
        let (sx, sy, sz) = (xn.sqrt(), yn.sqrt(), zn.sqrt());
        let lambda = sx * sy + sx * sz + sy * sz;
        xn = 0.25 * (xn + lambda);
        yn = 0.25 * (yn + lambda);
        zn = 0.25 * (zn + lambda);
        an = 0.25 * (an + lambda);
        scale *= 0.25;
    }
    let big_x = (a0 - x) * scale / an;
    let big_y = (a0 - y) * scale / an;
    let big_z = -big_x - big_y;
    let e2 = big_x * big_y - big_z * big_z;
    let e3 = big_x * big_y * big_z;
    (1.0 - e2 / 10.0 + e3 / 14.0 + e2 * e2 / 24.0 - 3.0 * e2 * e3 / 44.0) / an.sqrt()
}

/// Complete elliptic integral of the first kind in the parameter m = k²,
///
/// K(m) = ∫₀^{π/2} dθ / √(1 − m sin²θ) = R_F(0, 1 − m, 1).
///
/// Defined for m < 1 (including negative m); K(1) = +∞ and m > 1 gives NaN.
pub fn elliptic_k(m: f64) -> f64 {
    carlson_rf(0.0, 1.0 - m, 1.0)
}

/// Incomplete elliptic integral of the first kind in the parameter m = k²,
///
/// F(φ | m) = ∫₀^φ dθ / √(1 − m sin²θ) = sin φ · R_F(cos²φ, 1 − m sin²φ, 1),
///
/// for |φ| ≤ π/2 (F is odd in φ) and m sin²φ ≤ 1; F(π/2 | m) = K(m). The middle argument
/// is evaluated as cos²φ + (1 − m) sin²φ, free of cancellation as m sin²φ → 1.
pub fn elliptic_f(phi: f64, m: f64) -> f64 {
    let (sin, cos) = phi.sin_cos();
    let (sin2, cos2) = (sin * sin, cos * cos);
    sin * carlson_rf(cos2, cos2 + (1.0 - m) * sin2, 1.0)
}

/// Radius of closest approach P of a light ray with impact parameter b > b_c.
///
/// The turning point of 1/b² = (1 − 1/r)/r² is the largest root of r³ − b²r + b² = 0,
/// which by the trigonometric solution of the cubic is
///
/// P = (2b/√3) · cos(⅓ arccos(−b_c/b)),
///
/// decreasing from b − ½ + O(1/b) for large b to P = 3/2 at b = b_c. The angle is evaluated
/// as arccos(−b_c/b) = π − 2 arcsin √((b − b_c)/(2b)), which keeps full precision as
/// b → b_c (where arccos near −1 would amplify the rounding of b_c/b). `None` for b ≤ b_c
/// (the ray is captured) or NaN.
pub fn closest_approach(b: f64) -> Option<f64> {
    if b.is_nan() || b <= CRITICAL_IMPACT_PARAMETER {
        return None;
    }
    let half_gap = (b - CRITICAL_IMPACT_PARAMETER) / (2.0 * b);
    let angle = PI - 2.0 * half_gap.sqrt().asin();
    Some(2.0 * b / 3f64.sqrt() * (angle / 3.0).cos())
}

/// Darwin's exact deflection angle of a light ray with impact parameter b > b_c (1959):
///
/// Q = √((P − 1)(P + 3)),  m = (Q − P + 3)/(2Q),  sin²ζ = (Q − P + 1)/(Q − P + 3),
///
/// δ(b) = 4 √(P/Q) · [K(m) − F(ζ | m)] − π,
///
/// with P the closest approach ([`closest_approach`]). Q − P is evaluated as
/// (Q² − P²)/(Q + P) = (2P − 3)/(Q + P), which stays accurate for large b. Weak field:
/// δ ≈ 2/b + 15π/(16b²) + 16/(3b³); near b_c it diverges like −ln(b/b_c − 1).
/// `None` for b ≤ b_c or non-finite b.
pub fn deflection_angle(b: f64) -> Option<f64> {
    if !b.is_finite() {
        return None;
    }
    let p = closest_approach(b)?;
    let q = ((p - 1.0) * (p + 3.0)).sqrt();
    let q_minus_p = (2.0 * p - 3.0) / (q + p);
    let m = (q_minus_p + 3.0) / (2.0 * q);
    let zeta = ((q_minus_p + 1.0) / (q_minus_p + 3.0)).sqrt().asin();
    Some(4.0 * (p / q).sqrt() * (elliptic_k(m) - elliptic_f(zeta, m)) - PI)
}

/// Angular radius α of the shadow seen by a static observer at radius r (Synge 1966):
///
/// sin α = (b_c / r) · √(1 − 1/r),
///
/// measured from the direction to the hole; α = 90° at the photon sphere r = 3/2 and α > 90°
/// (the obtuse branch) inside it. `None` for r ≤ 1 or NaN.
pub fn shadow_angular_radius(r: f64) -> Option<f64> {
    shadow_angular_radius_for_strength(r, 1.0)
}

/// [`shadow_angular_radius`] for gravity strength s: the hole of Schwarzschild radius s,
///
/// sin α = (s·b_c / r) · √(1 − s/r),
///
/// obtuse for r < (3/2)·s. `None` for s ≤ 0 (flat space has no shadow), r ≤ s, or NaN.
pub fn shadow_angular_radius_for_strength(r: f64, s: f64) -> Option<f64> {
    if !(s > 0.0 && r > s) {
        return None;
    }
    let sin_alpha = (s * CRITICAL_IMPACT_PARAMETER / r) * (1.0 - s / r).sqrt();
    let alpha = sin_alpha.min(1.0).asin();
    Some(if r < s * PHOTON_SPHERE_RADIUS {
        PI - alpha
    } else {
        alpha
    })
}

/// Impact parameter of a ray that a static observer at radius r sees at the local angle
/// ψ_loc from the outward radial direction:
///
/// b = r sin ψ_loc / √(1 − 1/r).
///
/// Needs r > 1 (NaN inside the horizon, +∞ on it).
pub fn impact_parameter(r: f64, psi_local: f64) -> f64 {
    impact_parameter_for_strength(r, psi_local, 1.0)
}

/// [`impact_parameter`] for gravity strength s (a hole of Schwarzschild radius s):
///
/// b = r sin ψ_loc / √(1 − s/r),
///
/// which is the flat-space b = r sin ψ_loc for s = 0. Needs r > s.
pub fn impact_parameter_for_strength(r: f64, psi_local: f64, s: f64) -> f64 {
    r * psi_local.sin() / (1.0 - s / r).sqrt()
}

#[cfg(test)]
mod tests;
