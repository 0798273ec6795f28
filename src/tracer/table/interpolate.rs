//! Interpolation shared by the ray table and the orbit legs it is made from: Catmull-Rom
//! weights across rows, and the cubic Hermite basis along them.

/// The Catmull-Rom weights of the four rows around `base`, `base + 1` among `count` rows: past either end of the
/// side the missing row is extrapolated linearly (2·first - second), so that linear
/// functions are still reproduced exactly there.
pub(super) fn extended(base: usize, count: usize, mut weights: [f64; 4]) -> [f64; 4] {
    if base == 0 {
        // row(-1) = 2·row(0) - row(1)
        weights = [
            0.0,
            weights[1] + 2.0 * weights[0],
            weights[2] - weights[0],
            weights[3],
        ];
    }
    if base + 2 == count {
        // row(last + 1) = 2·row(last) - row(last - 1)
        weights = [
            weights[0],
            weights[1] - weights[3],
            weights[2] + 2.0 * weights[3],
            0.0,
        ];
    }
    weights
}

/// Catmull-Rom weights of the four points around fraction `f` between the middle two.
pub(super) fn catmull_rom(f: f64) -> [f64; 4] {
    let (f2, f3) = (f * f, f * f * f);
    [
        0.5 * (-f3 + 2.0 * f2 - f),
        0.5 * (3.0 * f3 - 5.0 * f2 + 2.0),
        0.5 * (-3.0 * f3 + 4.0 * f2 + f),
        0.5 * (f3 - f2),
    ]
}

/// The derivatives of the [`catmull_rom`] weights with respect to `f`.
pub(super) fn catmull_rom_slopes(f: f64) -> [f64; 4] {
    let f2 = f * f;
    [
        0.5 * (-3.0 * f2 + 4.0 * f - 1.0),
        0.5 * (9.0 * f2 - 10.0 * f),
        0.5 * (-9.0 * f2 + 8.0 * f + 1.0),
        0.5 * (3.0 * f2 - 2.0 * f),
    ]
}

/// The cubic Hermite basis functions at parameter s ∈ [0, 1].
pub(super) struct HermiteBasis([f64; 4]);

impl HermiteBasis {
    pub(super) fn new(s: f64) -> HermiteBasis {
        let (s2, s3) = (s * s, s * s * s);
        HermiteBasis([
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        ])
    }

    /// The curve from `p0` to `p1` with end derivatives (per unit s) `m0`, `m1`.
    pub(super) fn blend(&self, p0: f64, m0: f64, p1: f64, m1: f64) -> f64 {
        let [h00, h10, h01, h11] = self.0;
        h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1
    }
}
