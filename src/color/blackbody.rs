//! Blackbody (Planckian) colour: Planck's law integrated against the CIE 1931 2°
//! colour matching functions, converted to linear sRGB, plus a precomputed table.

use std::sync::OnceLock;

use glam::{DVec3, Vec3};

use crate::color::srgb::LUMINANCE_WEIGHTS;

/// Planck constant h in J·s (CODATA 2018, exact).
pub const PLANCK_H: f64 = 6.626_070_15e-34;
/// Speed of light in vacuum c in m/s (exact).
pub const SPEED_OF_LIGHT: f64 = 299_792_458.0;
/// Boltzmann constant k in J/K (CODATA 2018, exact).
pub const BOLTZMANN_K: f64 = 1.380_649e-23;

/// Above this value of `hc/(λkT)`, `1/(e^x − 1)` equals `e^−x` to `f64` precision.
const WIEN_CUTOFF: f64 = 40.0;

/// CIE 1931 2° colour matching functions at 5 nm steps, 360–830 nm (compile-time data).
const CIE1931_CSV: &str = include_str!("../../data/cie1931_2deg_5nm.csv");

/// XYZ → linear sRGB (Rec.709 primaries, D65 white), one row per output channel.
const XYZ_TO_SRGB: [DVec3; 3] = [
    DVec3::new(3.2406, -1.5372, -0.4986),
    DVec3::new(-0.9689, 1.8758, 0.0415),
    DVec3::new(0.0557, -0.2040, 1.0570),
];

/// One row of the colour matching function table.
struct CmfSample {
    wavelength_m: f64,
    /// (x̄, ȳ, z̄) at this wavelength.
    xyz_bar: DVec3,
}

/// Parses one data line `wavelength_nm,xbar,ybar,zbar`.
fn parse_cmf_line(line: &str) -> Result<CmfSample, String> {
    let fields = line
        .split(',')
        .map(|f| f.trim().parse::<f64>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| format!("bad number in line {line:?}: {e}"))?;
    match fields[..] {
        [nm, x, y, z] => Ok(CmfSample {
            wavelength_m: nm * 1e-9,
            xyz_bar: DVec3::new(x, y, z),
        }),
        _ => Err(format!("expected 4 fields in line {line:?}")),
    }
}

/// Parses the CSV, skipping blank lines, `#` comments and the column-name header.
fn parse_cmf(text: &str) -> Result<Vec<CmfSample>, String> {
    let samples = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .filter(|l| !l.starts_with(|c: char| c.is_ascii_alphabetic()))
        .map(parse_cmf_line)
        .collect::<Result<Vec<_>, _>>()?;
    let increasing = samples
        .windows(2)
        .all(|w| w[1].wavelength_m > w[0].wavelength_m);
    if samples.len() < 2 || !increasing {
        return Err("need at least two rows with increasing wavelength".into());
    }
    Ok(samples)
}

/// The embedded colour matching functions, parsed on first use.
fn cmf() -> &'static [CmfSample] {
    static CMF: OnceLock<Vec<CmfSample>> = OnceLock::new();
    CMF.get_or_init(|| {
        parse_cmf(CIE1931_CSV).expect("embedded data/cie1931_2deg_5nm.csv is malformed")
    })
}

/// Planck's law: spectral radiance B_λ(T) = 2hc²λ⁻⁵ / (exp(hc/(λkT)) − 1),
/// in W·sr⁻¹·m⁻³ (per metre of wavelength).
///
/// Returns 0 for non-positive (or NaN) wavelength or temperature. Safe at very low
/// temperatures: where `hc/(λkT)` exceeds 40 the equivalent Wien form `2hc²λ⁻⁵ e^(−x)`
/// is used, which underflows gracefully to 0 instead of overflowing; below that,
/// `exp_m1` keeps full precision in the Rayleigh–Jeans regime.
pub fn planck_spectral_radiance(wavelength_m: f64, temperature_k: f64) -> f64 {
    let valid = wavelength_m > 0.0 && temperature_k > 0.0;
    if !valid {
        return 0.0;
    }
    let x = PLANCK_H * SPEED_OF_LIGHT / (wavelength_m * BOLTZMANN_K * temperature_k);
    let prefactor = 2.0 * PLANCK_H * SPEED_OF_LIGHT * SPEED_OF_LIGHT / wavelength_m.powi(5);
    if x > WIEN_CUTOFF {
        prefactor * (-x).exp()
    } else {
        prefactor / x.exp_m1()
    }
}

/// CIE 1931 XYZ of a blackbody at `temperature_k`:
/// `∫ B_λ(T) · (x̄, ȳ, z̄)(λ) dλ` over 360–830 nm.
///
/// Integrated with the trapezoid rule on the table's 5 nm grid, λ in metres, so the
/// result is in W·sr⁻¹·m⁻² weighted by the (dimensionless) matching functions; no
/// 683 lm/W factor is applied. Zero for non-positive temperatures.
pub fn blackbody_xyz(temperature_k: f64) -> DVec3 {
    let table = cmf();
    let integrand =
        |s: &CmfSample| s.xyz_bar * planck_spectral_radiance(s.wavelength_m, temperature_k);
    table
        .iter()
        .zip(&table[1..])
        .map(|(a, b)| (integrand(a) + integrand(b)) * (0.5 * (b.wavelength_m - a.wavelength_m)))
        .sum()
}

/// Converts CIE XYZ to linear sRGB (Rec.709 primaries, D65 white) with the standard
/// matrix `[3.2406 −1.5372 −0.4986; −0.9689 1.8758 0.0415; 0.0557 −0.2040 1.0570]`.
/// No clipping: out-of-gamut colours have negative components.
pub fn xyz_to_linear_srgb(xyz: DVec3) -> DVec3 {
    DVec3::new(
        XYZ_TO_SRGB[0].dot(xyz),
        XYZ_TO_SRGB[1].dot(xyz),
        XYZ_TO_SRGB[2].dot(xyz),
    )
}

/// CIE xy chromaticity `(X/(X+Y+Z), Y/(X+Y+Z))`. NaN if `X+Y+Z` is zero.
pub fn chromaticity(xyz: DVec3) -> (f64, f64) {
    let sum = xyz.element_sum();
    (xyz.x / sum, xyz.y / sum)
}

/// Out-of-gamut rule for a linear-sRGB colour of unit Rec.709 luminance: moves it
/// toward white (1, 1, 1) along the line joining them by the smallest amount that
/// makes every channel non-negative, i.e. `w + t·(rgb − w)` with the largest
/// `t ∈ [0, 1]`. Luminance is unchanged because both endpoints have luminance 1.
fn desaturate_to_gamut(rgb: DVec3) -> DVec3 {
    let t = rgb
        .to_array()
        .into_iter()
        .filter(|&c| c < 0.0)
        .map(|c| 1.0 / (1.0 - c))
        .fold(1.0, f64::min);
    // The max only removes rounding residue (~1e-16) on the channel that hit zero.
    (DVec3::ONE + t * (rgb - DVec3::ONE)).max(DVec3::ZERO)
}

/// Unit-luminance, in-gamut linear sRGB for a colour given as XYZ (any positive scale).
///
/// Scales the linear-sRGB colour to Rec.709 luminance exactly 1 (this differs from
/// scaling to XYZ `Y = 1` by < 4e-5, the rounding of the matrix), then applies the
/// out-of-gamut rule. Black if the colour has no positive luminance.
fn unit_luminance_colour(xyz: DVec3) -> DVec3 {
    let rgb = xyz_to_linear_srgb(xyz);
    let luminance = rgb.dot(LUMINANCE_WEIGHTS);
    if luminance.is_nan() || luminance <= 0.0 {
        return DVec3::ZERO;
    }
    desaturate_to_gamut(rgb / luminance)
}

/// Linear-sRGB colour of a blackbody at unit luminance, computed directly (no table).
///
/// The colour is scaled to Rec.709 luminance `0.2126 R + 0.7152 G + 0.0722 B = 1`.
/// Out-of-gamut rule (instead of clipping channels): low temperatures give negative
/// components (blue < 0 below about 1900 K); the colour is then desaturated toward the
/// equal-luminance D65 white (1, 1, 1) by the smallest amount that makes every channel
/// ≥ 0: `rgb' = w + t·(rgb − w)` with the largest `t ∈ [0, 1]` such that `rgb' ≥ 0`.
/// This keeps luminance and hue direction and leaves in-gamut colours untouched.
///
/// Returns black for temperatures with no representable luminance (T ≤ 0, or below
/// roughly 25 K where the visible spectrum underflows `f64`).
pub fn blackbody_colour(temperature_k: f64) -> DVec3 {
    unit_luminance_colour(blackbody_xyz(temperature_k))
}

/// Precomputed blackbody colours and luminances, sampled uniformly in ln T.
///
/// Holds [`BlackbodyTable::LEN`] nodes from [`BlackbodyTable::MIN_TEMPERATURE_K`] to
/// [`BlackbodyTable::MAX_TEMPERATURE_K`]. Each node stores the unit-luminance colour of
/// [`blackbody_colour`] (as `f32`) and ln of the absolute luminance `Y(T)` of
/// [`blackbody_xyz`]. Obtain the shared instance with [`blackbody_table`].
pub struct BlackbodyTable {
    ln_t_min: f64,
    ln_t_step: f64,
    colours: Vec<Vec3>,
    ln_luminance: Vec<f64>,
}

impl BlackbodyTable {
    /// Temperature of the first node, in kelvin.
    pub const MIN_TEMPERATURE_K: f64 = 100.0;
    /// Temperature of the last node, in kelvin.
    pub const MAX_TEMPERATURE_K: f64 = 1.0e6;
    /// Number of nodes.
    pub const LEN: usize = 1000;

    /// Integrates every node.
    fn build() -> Self {
        let ln_t_min = Self::MIN_TEMPERATURE_K.ln();
        let ln_t_step = (Self::MAX_TEMPERATURE_K.ln() - ln_t_min) / (Self::LEN - 1) as f64;
        let xyz: Vec<DVec3> = (0..Self::LEN)
            .map(|i| blackbody_xyz((ln_t_min + i as f64 * ln_t_step).exp()))
            .collect();
        Self {
            ln_t_min,
            ln_t_step,
            colours: xyz
                .iter()
                .map(|&c| unit_luminance_colour(c).as_vec3())
                .collect(),
            ln_luminance: xyz.iter().map(|c| c.y.ln()).collect(),
        }
    }

    /// Fractional node index of a temperature (NaN for NaN or negative input).
    fn position(&self, temperature_k: f64) -> f64 {
        (temperature_k.ln() - self.ln_t_min) / self.ln_t_step
    }

    /// Unit-luminance linear-sRGB colour at `temperature_k` (see [`blackbody_colour`]
    /// for the normalisation and the out-of-gamut rule).
    ///
    /// Linear interpolation in ln T between nodes; clamped to the end colours outside
    /// 100 K – 1e6 K (non-positive or NaN temperatures give the 100 K colour). Since
    /// luminance is linear in RGB, interpolated colours also have unit luminance.
    /// Measured error against [`blackbody_colour`]: < 3e-5 per channel in smooth
    /// stretches, up to 1.3e-3 near 1900 K where the gamut rule has a kink (blue hits 0).
    pub fn colour(&self, temperature_k: f64) -> Vec3 {
        let last = (Self::LEN - 1) as f64;
        // `max` maps NaN to 0.
        let u = self.position(temperature_k).max(0.0).min(last);
        let i = (u as usize).min(Self::LEN - 2);
        let frac = (u - i as f64) as f32;
        self.colours[i].lerp(self.colours[i + 1], frac)
    }

    /// Absolute luminance `Y(T)` of [`blackbody_xyz`] (same units), interpolated.
    ///
    /// `ln Y` is interpolated with a 3-point (quadratic) Lagrange stencil in ln T around
    /// the nearest node; linear interpolation would err by ~2e-3 near 100 K where
    /// `ln Y ≈ −a/T` curves strongly. Outside 100 K – 1e6 K the end stencil is
    /// extrapolated: above 1e6 K this follows the Rayleigh–Jeans `Y ∝ T` closely; below
    /// 100 K it decreases monotonically toward 0 but falls off more slowly than the
    /// true Wien tail (an over-estimate, intended only for slightly out-of-range use).
    /// Returns 0 for non-positive or NaN temperatures; the temperature must be finite.
    pub fn luminance(&self, temperature_k: f64) -> f64 {
        if temperature_k.is_nan() || temperature_k <= 0.0 {
            return 0.0;
        }
        let u = self.position(temperature_k);
        let centre = u.round().clamp(1.0, (Self::LEN - 2) as f64) as usize;
        let s = u - centre as f64;
        let [a, b, c] = [centre - 1, centre, centre + 1].map(|i| self.ln_luminance[i]);
        (b + 0.5 * s * (c - a) + 0.5 * s * s * (c - 2.0 * b + a)).exp()
    }
}

/// The shared [`BlackbodyTable`], built on first use (about 95 000 Planck evaluations).
pub fn blackbody_table() -> &'static BlackbodyTable {
    static TABLE: OnceLock<BlackbodyTable> = OnceLock::new();
    TABLE.get_or_init(BlackbodyTable::build)
}

#[cfg(test)]
mod tests {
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
    }
}
