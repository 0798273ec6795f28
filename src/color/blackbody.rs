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

/// The nodes of [`BlackbodyTable`] as [`BlackbodyTable::build`] integrates them from the
/// colour matching functions, made ahead of time so that a render does not integrate them
/// when it starts (the test `the_embedded_table_is_the_integrated_one` checks them, and
/// with `LENSING_WRITE_BLACKBODY_TABLE=1` writes them).
const EMBEDDED_TABLE: &[u8] = include_bytes!("../../data/blackbody_table.bin");
/// Bytes of one node of [`EMBEDDED_TABLE`]: three f32 of colour, one f64 of ln Y.
const NODE_LEN: usize = 20;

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

    /// Integrates every node (about 95 000 Planck evaluations).
    #[cfg(test)]
    fn build() -> Self {
        let (ln_t_min, ln_t_step) = Self::grid();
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

    /// ln T of the first node and the step in ln T between nodes.
    fn grid() -> (f64, f64) {
        let ln_t_min = Self::MIN_TEMPERATURE_K.ln();
        let ln_t_step = (Self::MAX_TEMPERATURE_K.ln() - ln_t_min) / (Self::LEN - 1) as f64;
        (ln_t_min, ln_t_step)
    }

    /// The table of [`BlackbodyTable::build`], read from its bytes embedded in the program
    /// ([`EMBEDDED_TABLE`]; a test checks that they are what the integration gives).
    fn embedded() -> Self {
        let (ln_t_min, ln_t_step) = Self::grid();
        let node = |i: usize| &EMBEDDED_TABLE[i * NODE_LEN..(i + 1) * NODE_LEN];
        let f32_at = |i: usize, at: usize| f32::from_le_bytes(array_at(node(i), at));
        Self {
            ln_t_min,
            ln_t_step,
            colours: (0..Self::LEN)
                .map(|i| Vec3::new(f32_at(i, 0), f32_at(i, 4), f32_at(i, 8)))
                .collect(),
            ln_luminance: (0..Self::LEN)
                .map(|i| f64::from_le_bytes(array_at(node(i), 12)))
                .collect(),
        }
    }

    /// The table as [`BlackbodyTable::embedded`] reads it: for each node, its colour's
    /// three f32 and its ln Y as f64, little-endian.
    #[cfg(test)]
    fn to_bytes(&self) -> Vec<u8> {
        let mut bytes = Vec::with_capacity(Self::LEN * NODE_LEN);
        for (colour, ln_luminance) in self.colours.iter().zip(&self.ln_luminance) {
            for channel in colour.to_array() {
                bytes.extend_from_slice(&channel.to_le_bytes());
            }
            bytes.extend_from_slice(&ln_luminance.to_le_bytes());
        }
        bytes
    }

    /// Fractional node index of the temperature whose natural logarithm is `ln_t` (NaN for
    /// NaN).
    fn position(&self, ln_t: f64) -> f64 {
        (ln_t - self.ln_t_min) / self.ln_t_step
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
        self.colour_of_ln(temperature_k.ln())
    }

    /// [`BlackbodyTable::colour`] of the temperature whose natural logarithm is `ln_t`
    /// (for callers that scale temperatures by adding logarithms).
    pub fn colour_of_ln(&self, ln_t: f64) -> Vec3 {
        let last = (Self::LEN - 1) as f64;
        // `max` maps NaN to 0.
        let u = self.position(ln_t).max(0.0).min(last);
        let i = (u as usize).min(Self::LEN - 2);
        let frac = (u - i as f64) as f32;
        self.colours[i].lerp(self.colours[i + 1], frac)
    }

    /// Absolute luminance `Y(T)` of [`blackbody_xyz`] (same units), interpolated.
    ///
    /// `ln Y` is interpolated with a 3-point (quadratic) Lagrange stencil in ln T around
    /// the nearest node; linear interpolation would err by ~2e-3 near 100 K where
    /// `ln Y ≈ −a/T` curves strongly. Above 1e6 K it follows the approach to the
    /// Rayleigh–Jeans limit, `Y = a·T − b`, from the last two nodes (a shifted star or disk
    /// can be seen that hot by a camera moving at nearly c). Below 100 K the end stencil is extrapolated: it decreases
    /// monotonically toward 0 but falls off more slowly than the true Wien tail (an
    /// over-estimate, intended only for slightly out-of-range use).
    /// Returns 0 for non-positive or NaN temperatures; the temperature must be finite.
    pub fn luminance(&self, temperature_k: f64) -> f64 {
        if temperature_k.is_nan() || temperature_k <= 0.0 {
            return 0.0;
        }
        self.ln_luminance_of_ln(temperature_k.ln()).exp()
    }

    /// ln of [`BlackbodyTable::luminance`] of the temperature whose natural logarithm is the
    /// finite `ln_t`.
    pub fn ln_luminance_of_ln(&self, ln_t: f64) -> f64 {
        let u = self.position(ln_t);
        let last = Self::LEN - 1;
        if u > last as f64 {
            // Towards Rayleigh–Jeans: Y = a·T − b (from Planck's x = hc/λkT → 0 expansion,
            // to O(1/T)), through the last two nodes.
            let node = |i: usize| {
                let t = (self.ln_t_min + i as f64 * self.ln_t_step).exp();
                (t, self.ln_luminance[i].exp())
            };
            let ((t1, y1), (t2, y2)) = (node(last - 1), node(last));
            let slope = (y2 - y1) / (t2 - t1);
            return (y2 + slope * (ln_t.exp() - t2)).ln();
        }
        let centre = u.round().clamp(1.0, (Self::LEN - 2) as f64) as usize;
        let s = u - centre as f64;
        let [a, b, c] = [centre - 1, centre, centre + 1].map(|i| self.ln_luminance[i]);
        b + 0.5 * s * (c - a) + 0.5 * s * s * (c - 2.0 * b + a)
    }
}

/// The shared [`BlackbodyTable`], read on first use from the nodes embedded in the program.
pub fn blackbody_table() -> &'static BlackbodyTable {
    static TABLE: OnceLock<BlackbodyTable> = OnceLock::new();
    TABLE.get_or_init(BlackbodyTable::embedded)
}

/// The `N` bytes at `offset` of a slice long enough.
fn array_at<const N: usize>(bytes: &[u8], offset: usize) -> [u8; N] {
    let mut array = [0; N];
    array.copy_from_slice(&bytes[offset..offset + N]);
    array
}

#[cfg(test)]
mod tests;
