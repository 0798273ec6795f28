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
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    /// ∫ₐᵇ f by composite 5-point Gauss–Legendre on `panels` equal panels; nodes and
    /// weights from their closed forms: ±⅓√(5 ∓ 2√(10/7)), (322 ± 13√70)/900, 0 ↦ 128/225.
    fn gauss_legendre(f: impl Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
        let inner = (5.0 - 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
        let outer = (5.0 + 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
        let w_inner = (322.0 + 13.0 * 70.0f64.sqrt()) / 900.0;
        let w_outer = (322.0 - 13.0 * 70.0f64.sqrt()) / 900.0;
        let rule = [
            (0.0, 128.0 / 225.0),
            (inner, w_inner),
            (-inner, w_inner),
            (outer, w_outer),
            (-outer, w_outer),
        ];
        let h = (b - a) / panels as f64;
        (0..panels)
            .map(|i| {
                let mid = a + (i as f64 + 0.5) * h;
                rule.iter()
                    .map(|(x, w)| w * f(mid + 0.5 * h * x))
                    .sum::<f64>()
                    * 0.5
                    * h
            })
            .sum()
    }

    /// F(φ | m) as the quadrature ∫₀^φ dθ / √(1 − m sin²θ).
    fn elliptic_f_by_quadrature(phi: f64, m: f64) -> f64 {
        gauss_legendre(|t| 1.0 / (1.0 - m * t.sin().powi(2)).sqrt(), 0.0, phi, 400)
    }

    /// K(m) = π / (2 AGM(1, √(1 − m))), Gauss's arithmetic–geometric mean.
    fn elliptic_k_by_agm(m: f64) -> f64 {
        let (mut a, mut g) = (1.0f64, (1.0 - m).sqrt());
        for _ in 0..40 {
            (a, g) = (0.5 * (a + g), (a * g).sqrt());
        }
        PI / (2.0 * a)
    }

    /// Deflection from the orbit equation (du/dφ)² = 1/b² − u² + u³ (u = 1/r):
    /// δ = 2∫₀^{u₀} du/√(1/b² − u² + u³) − π with u₀ = 1/P. Substituting u = u₀(1 − t²)
    /// removes the turning-point singularity: the integrand becomes 2√u₀ / √H with
    /// H = (u + u₀) − (u² + u·u₀ + u₀²), smooth on t ∈ [0, 1].
    fn deflection_by_quadrature(b: f64) -> f64 {
        let u0 = 1.0 / closest_approach(b).unwrap();
        let integrand = |t: f64| {
            let u = u0 * (1.0 - t * t);
            let h = (u + u0) - (u * u + u * u0 + u0 * u0);
            2.0 * u0.sqrt() / h.sqrt()
        };
        2.0 * gauss_legendre(integrand, 0.0, 1.0, 2000) - PI
    }

    #[test]
    fn constants_are_the_textbook_values() {
        assert_eq!(CRITICAL_IMPACT_PARAMETER, 1.5 * 3f64.sqrt());
        assert!((CRITICAL_IMPACT_PARAMETER - 6.75f64.sqrt()).abs() <= f64::EPSILON);
        // b² = r³/(r − 1) has its minimum b_c² = 27/4 at the photon sphere.
        let b2 = |r: f64| r.powi(3) / (r - 1.0);
        let r = PHOTON_SPHERE_RADIUS;
        assert_eq!(b2(r), 6.75);
        assert!((b2(r) - CRITICAL_IMPACT_PARAMETER.powi(2)).abs() < 1e-14);
        assert!(b2(r - 1e-4) > b2(r) && b2(r + 1e-4) > b2(r));
        // Circular orbits of massive particles have L² = r²/(2r − 3); stable ones need
        // dL²/dr = 2r(r − 3)/(2r − 3)² ≥ 0, which first holds at the ISCO.
        let l2 = |r: f64| r * r / (2.0 * r - 3.0);
        let r = ISCO_RADIUS;
        assert!(l2(r - 1e-4) > l2(r) && l2(r + 1e-4) > l2(r));
    }

    #[test]
    fn elliptic_k_special_values() {
        assert!((elliptic_k(0.0) - FRAC_PI_2).abs() <= 2.0 * f64::EPSILON);
        assert!((elliptic_k(0.5) - 1.854074677301372).abs() <= 2.0 * f64::EPSILON);
        assert_eq!(elliptic_k(1.0), f64::INFINITY);
        assert!(elliptic_k(1.5).is_nan());
        assert!(elliptic_k(f64::NAN).is_nan());
    }

    #[test]
    fn elliptic_k_matches_the_arithmetic_geometric_mean() {
        for m in [
            -10.0,
            -1.0,
            -0.1,
            0.1,
            0.3,
            0.5,
            0.7,
            0.9,
            0.99,
            0.999_999,
            1.0 - 1e-12,
        ] {
            let (k, agm) = (elliptic_k(m), elliptic_k_by_agm(m));
            assert!((k - agm).abs() < 4e-16 * agm, "m = {m}: {k} vs {agm}");
        }
    }

    #[test]
    fn elliptic_f_limits() {
        for m in [-2.0, 0.0, 0.3, 0.5, 0.9, 0.999] {
            // The float π/2 falls short of π/2 by ~6e-17, and F' = 1/√(1 − m) there.
            let (f, k) = (elliptic_f(FRAC_PI_2, m), elliptic_k(m));
            let tolerance = 4e-16 * k + 1e-16 / (1.0 - m).sqrt();
            assert!((f - k).abs() < tolerance, "F(π/2|{m}) = {f}, K = {k}");
        }
        for phi in [0.0, 0.1, 0.5, 1.0, 1.5, FRAC_PI_2] {
            assert!((elliptic_f(phi, 0.0) - phi).abs() < 4e-16 * phi.max(1.0));
            assert_eq!(elliptic_f(-phi, 0.4), -elliptic_f(phi, 0.4));
            // F(φ | 1) = artanh(sin φ) = ln tan(φ/2 + π/4).
            if phi < FRAC_PI_2 {
                let exact = phi.sin().atanh();
                assert!((elliptic_f(phi, 1.0) - exact).abs() < 1e-15 * exact.max(1.0));
            }
        }
    }

    #[test]
    fn elliptic_f_matches_quadrature() {
        // mpmath.ellipf(0.5, 0.3) at 30 digits: 0.506140211962355292...
        let f = elliptic_f(0.5, 0.3);
        assert!(
            (f - 0.506_140_211_962_355_3).abs() < 1e-15,
            "F(0.5|0.3) = {f}"
        );
        for (phi, m) in [(0.5, 0.3), (0.2, 0.9), (1.0, 0.5), (1.3, 0.99), (1.5, -3.0)] {
            let (f, quad) = (elliptic_f(phi, m), elliptic_f_by_quadrature(phi, m));
            assert!(
                (f - quad).abs() < 1e-14,
                "F({phi}|{m}) = {f}, quadrature {quad}"
            );
        }
    }

    #[test]
    fn closest_approach_is_the_turning_point() {
        for b in [2.6, 2.7, 3.0, 4.0, 10.0, 100.0, 1e6] {
            let p = closest_approach(b).unwrap();
            assert!(p > PHOTON_SPHERE_RADIUS);
            // 1/b² = (1 − 1/P)/P², i.e. b²(P − 1) = P³.
            assert!(
                (b * b * (p - 1.0) - p.powi(3)).abs() < 1e-14 * p.powi(3),
                "b = {b}"
            );
        }
        // Near b_c: b² − b_c² ≈ 9(P − 3/2)², so P − 3/2 ≈ √(3/2 · (b/b_c − 1)).
        let just_above = CRITICAL_IMPACT_PARAMETER * (1.0 + 1e-10);
        let eps = (just_above - CRITICAL_IMPACT_PARAMETER) / CRITICAL_IMPACT_PARAMETER;
        let rise = closest_approach(just_above).unwrap() - PHOTON_SPHERE_RADIUS;
        assert!(
            (rise / (1.5 * eps).sqrt() - 1.0).abs() < 1e-4,
            "P − 3/2 = {rise:e}"
        );
        // Large b: P = b − 1/2 − 3/(8b) + O(b⁻²).
        assert!((closest_approach(1e4).unwrap() - (1e4 - 0.5 - 3.0 / 8e4)).abs() < 1e-7);
        for b in [CRITICAL_IMPACT_PARAMETER, 2.0, 0.0, -3.0, f64::NAN] {
            assert_eq!(closest_approach(b), None);
        }
    }

    #[test]
    fn deflection_reference_table() {
        for (b, reference) in [(3.0, 1.71938831), (4.0, 0.85873002), (10.0, 0.23613600)] {
            let d = deflection_angle(b).unwrap();
            assert!((d - reference).abs() < 1e-8, "b = {b}: {d} vs {reference}");
        }
    }

    #[test]
    fn deflection_matches_orbit_quadrature() {
        for b in [2.7, 3.0, 4.0, 10.0, 30.0, 300.0] {
            let (d, quad) = (deflection_angle(b).unwrap(), deflection_by_quadrature(b));
            assert!((d - quad).abs() < 1e-12, "b = {b}: {d} vs {quad}");
        }
    }

    #[test]
    fn deflection_weak_field_series() {
        let series = |b: f64| 2.0 / b + 15.0 * PI / (16.0 * b * b) + 16.0 / (3.0 * b.powi(3));
        // The first omitted term is (3465π/64)(M/b)⁴ = 3465π/(1024 b⁴), Keeton & Petters 2005.
        let fourth = 3465.0 * PI / 1024.0;
        for b in [100.0, 1e3, 1e4, 1e6] {
            let residual = deflection_angle(b).unwrap() - series(b);
            let tolerance = 2.0 * fourth / b.powi(4) + 8.0 * f64::EPSILON * PI;
            assert!(residual.abs() < tolerance, "b = {b}: residual {residual:e}");
        }
        let residual = deflection_angle(100.0).unwrap() - series(100.0);
        assert!(
            (residual * 1e8 / fourth - 1.0).abs() < 0.05,
            "b⁴·residual = {}",
            residual * 1e8
        );
    }

    #[test]
    fn deflection_strong_field_limit() {
        // Bozza 2002: δ ≈ −ln(b/b_c − 1) + ln(216(7 − 4√3)) − π.
        let constant = (216.0 * (7.0 - 4.0 * 3f64.sqrt())).ln() - PI;
        let gap = |eps: f64| {
            let b = CRITICAL_IMPACT_PARAMETER * (1.0 + eps);
            let eps = (b - CRITICAL_IMPACT_PARAMETER) / CRITICAL_IMPACT_PARAMETER; // as rounded
            (deflection_angle(b).unwrap() - (-eps.ln() + constant)).abs()
        };
        assert!(gap(1e-6) < 1e-3, "gap {}", gap(1e-6));
        assert!(gap(1e-9) < gap(1e-6) && gap(1e-6) < gap(1e-3));
    }

    #[test]
    fn deflection_is_positive_and_decreasing() {
        let bs = [2.6, 2.7, 3.0, 5.0, 10.0, 1e2, 1e3, 1e5, 1e6];
        let ds: Vec<f64> = bs.iter().map(|&b| deflection_angle(b).unwrap()).collect();
        assert!(ds.windows(2).all(|w| w[0] > w[1]) && ds[ds.len() - 1] > 0.0);
        for b in [
            CRITICAL_IMPACT_PARAMETER,
            1.0,
            -5.0,
            f64::NAN,
            f64::INFINITY,
        ] {
            assert_eq!(deflection_angle(b), None);
        }
    }

    #[test]
    fn shadow_reference_table() {
        let table = [
            (2.0, 66.71627),
            (3.0, 45.0),
            (5.0, 27.69456),
            (10.0, 14.26903),
            (20.0, 7.27400),
            (100.0, 1.481291),
        ];
        for (r, degrees) in table {
            let alpha = shadow_angular_radius(r).unwrap().to_degrees();
            assert!(
                (alpha - degrees).abs() < 1e-5,
                "r = {r}: {alpha}° vs {degrees}°"
            );
        }
    }

    #[test]
    fn shadow_branches_and_domain() {
        let at_photon_sphere = shadow_angular_radius(PHOTON_SPHERE_RADIUS).unwrap();
        assert!((at_photon_sphere - FRAC_PI_2).abs() < 1e-7);
        let inside = [1.49, 1.3, 1.1, 1.01, 1.0 + 1e-9];
        let alphas: Vec<f64> = inside
            .iter()
            .map(|&r| shadow_angular_radius(r).unwrap())
            .collect();
        assert!(
            alphas
                .windows(2)
                .all(|w| FRAC_PI_2 < w[0] && w[0] < w[1] && w[1] < PI)
        );
        assert!(PI - alphas[alphas.len() - 1] < 1e-3);
        assert_eq!(shadow_angular_radius(f64::INFINITY), Some(0.0));
        for r in [1.0, 0.5, -2.0, f64::NAN] {
            assert_eq!(shadow_angular_radius(r), None);
        }
    }

    #[test]
    fn shadow_edge_has_the_critical_impact_parameter() {
        for r in [1.05, 1.3, 1.5, 2.0, 3.0, 10.0, 1e3] {
            let b = impact_parameter(r, shadow_angular_radius(r).unwrap());
            assert!(
                (b - CRITICAL_IMPACT_PARAMETER).abs() < 1e-12,
                "r = {r}: b = {b}"
            );
        }
    }

    #[test]
    fn impact_parameter_of_radial_and_distant_rays() {
        assert_eq!(impact_parameter(5.0, 0.0), 0.0);
        // A tangential ray at r: b = r/√(1 − 1/r); at r = 3/2 that is b_c.
        assert!((impact_parameter(1.5, FRAC_PI_2) - CRITICAL_IMPACT_PARAMETER).abs() < 1e-15);
        let (r, psi) = (1e8, 1e-7);
        assert!((impact_parameter(r, psi) / (r * psi.sin()) - 1.0).abs() < 1e-8);
    }

    #[test]
    fn strength_scales_the_hole() {
        for r in [1.2, 2.0, 7.0] {
            assert_eq!(
                shadow_angular_radius_for_strength(r, 1.0),
                shadow_angular_radius(r)
            );
            assert_eq!(shadow_angular_radius_for_strength(r, 0.0), None);
            assert_eq!(impact_parameter_for_strength(r, 0.4, 0.0), r * 0.4f64.sin());
            for s in [0.25, 0.5, 0.8] {
                // A hole of radius s looks, from radius r, like the unit hole from r/s.
                let scaled = shadow_angular_radius(r / s).unwrap();
                let alpha = shadow_angular_radius_for_strength(r, s).unwrap();
                assert!((alpha - scaled).abs() < 1e-14, "r = {r}, s = {s}");
                let b = impact_parameter_for_strength(r, 0.4, s);
                assert!((b - s * impact_parameter(r / s, 0.4)).abs() < 1e-14 * b);
            }
        }
        assert_eq!(shadow_angular_radius_for_strength(0.5, 0.5), None);
        assert_eq!(shadow_angular_radius_for_strength(5.0, -0.1), None);
    }
}
