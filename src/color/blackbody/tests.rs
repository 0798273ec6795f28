//! Unit tests of `color::blackbody`.

use super::*;
use crate::color::srgb::luminance;

/// Stefan–Boltzmann constant σ in W·m⁻²·K⁻⁴ (CODATA 2018).
const STEFAN_BOLTZMANN: f64 = 5.670_374_419e-8;
/// Wien displacement constant b in m·K (CODATA 2018).
const WIEN_B: f64 = 2.897_771_955e-3;

fn assert_chromaticity(temperature_k: f64, expected: (f64, f64), tol: f64) {
    let (x, y) = chromaticity(blackbody_xyz(temperature_k));
    let ok = (x - expected.0).abs() < tol && (y - expected.1).abs() < tol;
    assert!(
        ok,
        "{temperature_k} K: got ({x:.5}, {y:.5}), want {expected:?}"
    );
}

#[test]
fn cmf_table_parses() {
    let table = cmf();
    assert_eq!(table.len(), 95);
    assert!((table[0].wavelength_m - 360e-9).abs() < 1e-15);
    assert!((table[94].wavelength_m - 830e-9).abs() < 1e-15);
    // ȳ peaks at 1 at 555 nm.
    assert!((table[39].wavelength_m - 555e-9).abs() < 1e-15);
    assert!((table[39].xyz_bar.y - 1.0).abs() < 1e-9);
}

#[test]
fn cmf_parser_rejects_bad_data() {
    assert!(parse_cmf("# only a comment\n").is_err());
    assert!(parse_cmf("400,1,2\n405,1,2,3\n").is_err());
    assert!(parse_cmf("400,1,2,x\n405,1,2,3\n").is_err());
    assert!(parse_cmf("405,1,2,3\n400,1,2,3\n").is_err());
    assert_eq!(
        parse_cmf("# c\nwl,x,y,z\n400,1,2,3\n405,1,2,3\n")
            .unwrap()
            .len(),
        2
    );
}

#[test]
fn chromaticity_illuminant_a_2856k() {
    assert_chromaticity(2856.0, (0.4475, 0.4074), 1e-3);
}

#[test]
fn chromaticity_6500k() {
    assert_chromaticity(6500.0, (0.3135, 0.3236), 1e-3);
}

#[test]
fn chromaticity_1000k() {
    assert_chromaticity(1000.0, (0.6528, 0.3445), 1e-3);
}

/// π ∫ B_λ dλ over all wavelengths must equal σT⁴.
#[test]
fn planck_integrates_to_stefan_boltzmann() {
    let temperature_k = 5000.0;
    let (ln_lo, ln_hi, n) = (1e-8f64.ln(), 1e-2f64.ln(), 20_000);
    let h = (ln_hi - ln_lo) / n as f64;
    // Trapezoid in ln λ: dλ = λ d(ln λ); the integrand vanishes at both ends.
    let total: f64 = (1..n)
        .map(|i| (ln_lo + i as f64 * h).exp())
        .map(|l| planck_spectral_radiance(l, temperature_k) * l * h)
        .sum();
    let expected = STEFAN_BOLTZMANN * temperature_k.powi(4);
    let rel = (std::f64::consts::PI * total - expected).abs() / expected;
    assert!(rel < 1e-6, "relative error {rel}");
}

/// The spectral peak sits at λ = b / T.
#[test]
fn planck_peak_follows_wien_displacement() {
    for temperature_k in [300.0, 5000.0, 30_000.0] {
        let peak = WIEN_B / temperature_k;
        let at = |l: f64| planck_spectral_radiance(l, temperature_k);
        assert!(at(peak) > at(peak * 1.001) && at(peak) > at(peak * 0.999));
    }
}

#[test]
fn planck_is_safe_at_extremes() {
    assert_eq!(planck_spectral_radiance(500e-9, 0.0), 0.0);
    assert_eq!(planck_spectral_radiance(0.0, 5000.0), 0.0);
    assert_eq!(planck_spectral_radiance(500e-9, f64::NAN), 0.0);
    assert_eq!(planck_spectral_radiance(360e-9, 1.0), 0.0);
    for temperature_k in [5.0, 20.0, 50.0, 100.0, 1e6, 1e9] {
        let b = planck_spectral_radiance(360e-9, temperature_k);
        assert!(b.is_finite() && b >= 0.0, "{temperature_k} K gave {b}");
    }
    // The Wien branch is continuous with the exact form at the cutoff.
    let t_cut = PLANCK_H * SPEED_OF_LIGHT / (500e-9 * BOLTZMANN_K * WIEN_CUTOFF);
    let below = planck_spectral_radiance(500e-9, t_cut * (1.0 + 1e-12));
    let above = planck_spectral_radiance(500e-9, t_cut * (1.0 - 1e-12));
    assert!((below - above).abs() / below < 1e-9);
}

/// The D65 white point (XYZ 0.95047, 1, 1.08883) maps to RGB (1, 1, 1).
#[test]
fn d65_white_maps_to_unit_rgb() {
    let rgb = xyz_to_linear_srgb(DVec3::new(0.950_47, 1.0, 1.088_83));
    assert!((rgb - DVec3::ONE).abs().max_element() < 1e-3, "{rgb}");
}

/// Blue is negative below about 1900 K and positive above it.
#[test]
fn raw_blue_goes_negative_near_1900k() {
    assert!(xyz_to_linear_srgb(blackbody_xyz(1700.0)).z < 0.0);
    assert!(xyz_to_linear_srgb(blackbody_xyz(2100.0)).z > 0.0);
}

#[test]
fn gamut_rule_desaturates_minimally_toward_white() {
    let raw = xyz_to_linear_srgb(blackbody_xyz(1000.0));
    let raw = raw / raw.dot(LUMINANCE_WEIGHTS);
    assert!(raw.min_element() < 0.0);
    let fixed = blackbody_colour(1000.0);
    // Non-negative, with the offending channel exactly at zero (smallest move).
    assert!(fixed.min_element() >= 0.0 && fixed.min_element() < 1e-12);
    assert!((fixed.dot(LUMINANCE_WEIGHTS) - 1.0).abs() < 1e-12);
    // On the segment from white to the raw colour: fixed − w = t (raw − w).
    let t = (fixed - DVec3::ONE).x / (raw - DVec3::ONE).x;
    assert!(t > 0.0 && t < 1.0);
    let residual = (DVec3::ONE + t * (raw - DVec3::ONE) - fixed)
        .abs()
        .max_element();
    assert!(residual < 1e-12);
}

#[test]
fn gamut_rule_leaves_in_gamut_colours_alone() {
    let raw = xyz_to_linear_srgb(blackbody_xyz(6500.0));
    let raw = raw / raw.dot(LUMINANCE_WEIGHTS);
    assert!(raw.min_element() > 0.0);
    assert!((blackbody_colour(6500.0) - raw).abs().max_element() < 1e-15);
}

#[test]
fn colour_is_black_without_luminance() {
    assert_eq!(blackbody_colour(0.0), DVec3::ZERO);
    assert_eq!(blackbody_colour(10.0), DVec3::ZERO);
}

/// Temperatures between table nodes (node midpoints and quarter points), spread
/// over the whole table.
fn off_node_temperatures() -> impl Iterator<Item = f64> {
    let table = blackbody_table();
    (0..200).map(move |k| {
        let offset = if k % 2 == 0 { 0.5 } else { 0.25 };
        let u = (k * 5) as f64 + offset;
        (table.ln_t_min + u * table.ln_t_step).exp()
    })
}

#[test]
fn table_matches_direct_integration() {
    let table = blackbody_table();
    let (mut max_rel_y, mut max_colour) = (0.0f64, 0.0f64);
    for temperature_k in off_node_temperatures() {
        let direct_y = blackbody_xyz(temperature_k).y;
        let rel_y = (table.luminance(temperature_k) - direct_y).abs() / direct_y;
        let direct_colour = blackbody_colour(temperature_k);
        let diff = (table.colour(temperature_k).as_dvec3() - direct_colour).abs();
        max_rel_y = max_rel_y.max(rel_y);
        max_colour = max_colour.max(diff.max_element());
    }
    println!("max relative luminance error {max_rel_y:.3e}, max colour error {max_colour:.3e}");
    assert!(max_rel_y < 1e-3, "luminance relative error {max_rel_y}");
    assert!(max_colour < 2e-3, "colour channel error {max_colour}");
}

/// Dense sweep (20 points per node interval) so the colour kinks where a channel
/// reaches zero under the gamut rule (e.g. blue near 1900 K) are sampled too.
#[test]
fn table_matches_direct_on_dense_sweep() {
    let table = blackbody_table();
    let n = 20_000;
    let (lo, hi) = (
        BlackbodyTable::MIN_TEMPERATURE_K,
        BlackbodyTable::MAX_TEMPERATURE_K,
    );
    let (mut max_rel_y, mut max_colour) = (0.0f64, 0.0f64);
    for i in 0..=n {
        let temperature_k = lo * (hi / lo).powf(i as f64 / n as f64);
        let direct_y = blackbody_xyz(temperature_k).y;
        let rel_y = (table.luminance(temperature_k) - direct_y).abs() / direct_y;
        let diff = table.colour(temperature_k).as_dvec3() - blackbody_colour(temperature_k);
        max_rel_y = max_rel_y.max(rel_y);
        max_colour = max_colour.max(diff.abs().max_element());
    }
    println!(
        "dense: max relative luminance error {max_rel_y:.3e}, max colour error {max_colour:.3e}"
    );
    assert!(max_rel_y < 1e-3, "luminance relative error {max_rel_y}");
    assert!(max_colour < 2e-3, "colour channel error {max_colour}");
}

#[test]
fn table_colours_non_negative_with_unit_luminance() {
    let table = blackbody_table();
    let n = 20_000;
    let (lo, hi) = (
        BlackbodyTable::MIN_TEMPERATURE_K,
        BlackbodyTable::MAX_TEMPERATURE_K,
    );
    for i in 0..=n {
        let temperature_k = lo * (hi / lo).powf(i as f64 / n as f64);
        let c = table.colour(temperature_k);
        assert!(c.min_element() >= 0.0, "{temperature_k} K: {c}");
        assert!((luminance(c) - 1.0).abs() < 1e-5, "{temperature_k} K: {c}");
    }
}

#[test]
fn table_6500k_is_near_white() {
    let c = blackbody_table().colour(6500.0);
    assert!((c - Vec3::ONE).abs().max_element() < 0.1, "{c}");
}

#[test]
fn table_matches_direct_at_ends_and_2856k() {
    let table = blackbody_table();
    for t in [
        BlackbodyTable::MIN_TEMPERATURE_K,
        2856.0,
        BlackbodyTable::MAX_TEMPERATURE_K,
    ] {
        let direct_y = blackbody_xyz(t).y;
        assert!((table.luminance(t) - direct_y).abs() / direct_y < 1e-3);
        let diff = table.colour(t).as_dvec3() - blackbody_colour(t);
        assert!(diff.abs().max_element() < 2e-3);
    }
}

#[test]
fn table_out_of_range_behaviour() {
    let table = blackbody_table();
    assert_eq!(table.colour(50.0), table.colour(100.0));
    assert_eq!(table.colour(0.0), table.colour(100.0));
    assert_eq!(table.colour(f64::NAN), table.colour(100.0));
    assert_eq!(table.colour(2e6), table.colour(1e6));
    assert_eq!(table.luminance(0.0), 0.0);
    assert_eq!(table.luminance(f64::NAN), 0.0);
    // Below range: positive, decreasing toward 0, and not below the true value.
    let (y50, y80, y100) = (
        table.luminance(50.0),
        table.luminance(80.0),
        table.luminance(100.0),
    );
    assert!(0.0 < y50 && y50 < y80 && y80 < y100);
    assert!(y80 >= blackbody_xyz(80.0).y);
    // Luminance rises with temperature throughout.
    let ys: Vec<f64> = (0..=400)
        .map(|i| table.luminance(100.0 * 10f64.powf(i as f64 / 100.0)))
        .collect();
    assert!(ys.windows(2).all(|w| w[1] > w[0]));
    // Above range: the Rayleigh–Jeans limit, against Planck's law itself.
    for t in [2e6, 6e7, 1e9] {
        let ratio = table.luminance(t) / blackbody_xyz(t).y;
        assert!((ratio - 1.0).abs() < 2e-3, "{t} K: {ratio}");
    }
}

/// The embedded nodes are those the integration gives, bit for bit. With
/// `LENSING_WRITE_BLACKBODY_TABLE=1` the test first writes them (after a change of the
/// integration or of the matching functions).
#[test]
fn the_embedded_table_is_the_integrated_one() {
    let bytes = BlackbodyTable::build().to_bytes();
    if std::env::var_os("LENSING_WRITE_BLACKBODY_TABLE").is_some() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/blackbody_table.bin");
        std::fs::write(path, &bytes).expect("data/blackbody_table.bin is writable");
    } else {
        assert!(
            bytes == EMBEDDED_TABLE,
            "data/blackbody_table.bin is not what the integration gives: rerun this test \
             with LENSING_WRITE_BLACKBODY_TABLE=1 and rebuild"
        );
    }
    let embedded = BlackbodyTable::embedded();
    assert_eq!(embedded.to_bytes(), bytes);
    assert_eq!(
        (embedded.ln_t_min, embedded.ln_t_step),
        BlackbodyTable::grid()
    );
}
