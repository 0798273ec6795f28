//! Unit tests of `spacetime::exact`.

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
