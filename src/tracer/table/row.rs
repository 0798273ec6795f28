//! One row of the ray table: the orbit of a single ray in its plane, u = 1/r as a function
//! of the swept angle φ, from the orbit equation
//!
//! u'' + u = (3/2) s u²   (' = d/dφ),
//!
//! integrated with adaptive Dormand–Prince until the ray meets the horizon sphere (u = 1)
//! or escapes (u = 0), together with the dust column C(φ) = ∫ρ dl, whose rate is
//! dC/dφ = S(1/u)·sqrt(u'² + u²) (ρ = S(r)/r², dl = sqrt(u'² + u²)/u² dφ). The row keeps M
//! samples evenly spaced in t = φ/φ_end.

use crate::tracer::medium::dust_fade;
use crate::tracer::runge_kutta::dormand_prince;

/// Local error tolerance of the row integration.
const TOLERANCE: f64 = 1e-11;
/// Largest step in φ.
const MAX_STEP: f64 = 0.1;
/// Dust columns are kept to the tolerance relative to the column so far plus this much.
const COLUMN_SCALE: f64 = 1e-2;
/// Swept angle after which a row is cut off (only rays within ~1e-40 of the critical
/// angle wind this far).
const MAX_SWEEP: f64 = 200.0;

/// How a row's ray ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum RowEnd {
    /// Meets the horizon sphere at φ_end.
    Captured,
    /// Escapes; φ_end is the swept angle of its direction at infinity.
    Escaped,
}

/// A sampled orbit.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Row {
    /// Swept angle at the end.
    pub end_angle: f64,
    /// (cos, sin) of the end angle, interpolated across rows without trigonometry.
    pub end_direction: [f64; 2],
    /// How it ends.
    pub end: RowEnd,
    /// Dust column at the end (to infinity for escaping rays).
    pub end_column: f64,
    /// (u, u', C, dC/dφ) at t = j/(M-1), j = 0..M.
    pub samples: Vec<[f64; 4]>,
}

/// One accepted point of the integration.
#[derive(Clone, Copy, Debug)]
struct Point {
    phi: f64,
    y: [f64; 3],
    dy: [f64; 3],
}

/// d/dφ (u, u', C).
fn rate(strength: f64) -> impl Fn(&[f64; 3]) -> [f64; 3] {
    move |&[u, w, _]: &[f64; 3]| {
        let fade = if u > 0.0 { dust_fade(1.0 / u) } else { 1.0 };
        // sqrt of the sum of squares rather than hypot: 0 ≤ u ≤ 1 and |u'| stays far from
        // overflow, and libm's correctly rounded hypot is the costliest part of a build.
        [
            w,
            -u + 1.5 * strength * u * u,
            fade * (w * w + u * u).sqrt(),
        ]
    }
}

/// The orbit from u0 = 1/r0 with slope u0' = `slope` in strength `strength`, sampled at
/// `samples` points.
pub(super) fn integrate_row(u0: f64, slope: f64, strength: f64, samples: usize) -> Row {
    let f = rate(strength);
    let y0 = [u0, slope, 0.0];
    let mut points = vec![Point {
        phi: 0.0,
        y: y0,
        dy: f(&y0),
    }];
    // From infinity (u0 = 0) the first step is a small part of the sweep, ~b.
    let mut h = if u0 > 0.0 {
        0.01 * u0 / slope.abs().max(u0)
    } else {
        0.01 / slope.abs()
    }
    .min(MAX_STEP);
    loop {
        let last = *points.last().expect("starts with one point");
        let step = dormand_prince(&f, &last.y, &last.dy, h);
        let norm = |x: f64, y: f64| (x * x + y * y).sqrt();
        let scale = norm(last.y[0], last.y[1]);
        let orbit_error = norm(step.error[0], step.error[1]) / scale;
        let column_error = (step.error[2] / (last.y[2] + COLUMN_SCALE)).abs();
        let error = orbit_error.max(column_error) / TOLERANCE;
        let factor = if error > 0.0 {
            0.9 / error.powf(0.2)
        } else {
            5.0
        };
        if error > 1.0 {
            h *= factor.clamp(0.1, 0.9);
            continue;
        }
        let next = Point {
            phi: last.phi + h,
            y: step.state,
            dy: step.derivative,
        };
        let (u, end) = (next.y[0], next.phi > MAX_SWEEP);
        let (peak_angle, peak_u) = if last.y[1] > 0.0 && next.y[1] <= 0.0 {
            peak(&last, &next)
        } else {
            (next.phi, u)
        };
        if u >= 1.0 || u <= 0.0 || end || peak_u >= 1.0 {
            let target = if u <= 0.0 { 0.0 } else { 1.0 };
            let kind = if u <= 0.0 {
                RowEnd::Escaped
            } else {
                RowEnd::Captured
            };
            // Up to the peak, so that a grazing ray meets the sphere where it first does.
            let upto = if peak_u >= 1.0 { peak_angle } else { next.phi };
            let stop = if end {
                next
            } else {
                crossing(&last, &next, upto, target, &f)
            };
            points.push(stop);
            return resample(&points, kind, samples, strength);
        }
        points.push(next);
        h = (h * factor.clamp(0.2, 5.0)).min(MAX_STEP);
    }
}

/// dC/dφ of the dust column where the orbit has u and u' = `slope`, in strength
/// `strength`.
pub(super) fn column_rate(u: f64, slope: f64, strength: f64) -> f64 {
    rate(strength)(&[u, slope, 0.0])[2]
}

impl Row {
    /// The same orbit run backwards, its samples from the end to the start: u' changes
    /// sign, the column is counted from the other end, its rate stays.
    pub(super) fn reversed(&self) -> Row {
        let samples = self
            .samples
            .iter()
            .rev()
            .map(|&[u, slope, column, rate]| [u, -slope, self.end_column - column, rate])
            .collect();
        Row { samples, ..*self }
    }
}

/// Cubic Hermite interpolation of component `c` between two points at φ.
fn hermite(a: &Point, b: &Point, c: usize, phi: f64) -> f64 {
    let h = b.phi - a.phi;
    let s = (phi - a.phi) / h;
    let (s2, s3) = (s * s, s * s * s);
    (2.0 * s3 - 3.0 * s2 + 1.0) * a.y[c]
        + (s3 - 2.0 * s2 + s) * h * a.dy[c]
        + (-2.0 * s3 + 3.0 * s2) * b.y[c]
        + (s3 - s2) * h * b.dy[c]
}

/// The angle and value of the largest u between `a` and `b`, where u' (rising at `a`,
/// falling at `b`) crosses zero: a step can pass over the periapsis of a ray that grazes the
/// sphere u = 1 with both its ends outside.
fn peak(a: &Point, b: &Point) -> (f64, f64) {
    let (mut low, mut high) = (a.phi, b.phi);
    for _ in 0..50 {
        let mid = 0.5 * (low + high);
        if hermite(a, b, 1, mid) > 0.0 {
            low = mid;
        } else {
            high = mid;
        }
    }
    let phi = 0.5 * (low + high);
    (phi, hermite(a, b, 0, phi))
}

/// The point of the step from `a` to `b`, before the angle `upto`, where u = `target`, by
/// bisection on the Hermite curve.
fn crossing(
    a: &Point,
    b: &Point,
    upto: f64,
    target: f64,
    f: impl Fn(&[f64; 3]) -> [f64; 3],
) -> Point {
    let (mut low, mut high) = (a.phi, upto);
    for _ in 0..60 {
        let mid = 0.5 * (low + high);
        if (hermite(a, b, 0, mid) - target) * (a.y[0] - target) > 0.0 {
            low = mid;
        } else {
            high = mid;
        }
    }
    let phi = 0.5 * (low + high);
    let y = [target, hermite(a, b, 1, phi), hermite(a, b, 2, phi)];
    Point { phi, y, dy: f(&y) }
}

fn resample(points: &[Point], end: RowEnd, count: usize, strength: f64) -> Row {
    let last = points.last().expect("at least two points");
    let end_angle = last.phi;
    let mut samples = Vec::with_capacity(count);
    let mut segment = 0;
    for j in 0..count {
        let phi = end_angle * j as f64 / (count - 1) as f64;
        while segment + 2 < points.len() && points[segment + 1].phi < phi {
            segment += 1;
        }
        let (a, b) = (&points[segment], &points[segment + 1]);
        let value = |c| {
            if j == count - 1 {
                last.y[c]
            } else {
                hermite(a, b, c, phi)
            }
        };
        let (u, w) = (value(0), value(1));
        samples.push([u, w, value(2), column_rate(u, w, strength)]);
    }
    Row {
        end_angle,
        end_direction: [end_angle.cos(), end_angle.sin()],
        end,
        end_column: last.y[2],
        samples,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spacetime::exact::deflection_angle;

    #[test]
    fn flat_space_rows_are_straight_lines() {
        // A straight line at distance b from the hole, starting inwards at r0:
        // u = sin(φ + φ0)/b with sin φ0 = b/r0; it escapes after sweeping π - φ0.
        let (r0, b): (f64, f64) = (10.0, 4.0);
        let phi0 = (b / r0).asin();
        let slope = (1.0 / (b * b) - 1.0 / (r0 * r0)).sqrt();
        let row = integrate_row(1.0 / r0, slope, 0.0, 65);
        assert_eq!(row.end, RowEnd::Escaped);
        assert!((row.end_angle - (std::f64::consts::PI - phi0)).abs() < 1e-9);
        for (j, s) in row.samples.iter().enumerate() {
            let phi = row.end_angle * j as f64 / 64.0;
            let exact = (phi + phi0).sin() / b;
            assert!((s[0] - exact).abs() < 1e-6, "{j}");
        }
    }

    #[test]
    fn a_far_start_sweeps_pi_plus_darwin_s_deflection() {
        let (r0, b): (f64, f64) = (1e6, 4.0);
        let u0 = 1.0 / r0;
        let slope = (1.0 / (b * b) - u0 * u0 * (1.0 - u0)).sqrt();
        let row = integrate_row(u0, slope, 1.0, 129);
        let expected = std::f64::consts::PI + deflection_angle(b).unwrap() - (b * u0).asin();
        assert_eq!(row.end, RowEnd::Escaped);
        assert!(
            (row.end_angle - expected).abs() < 1e-8,
            "{} vs {expected}",
            row.end_angle
        );
    }

    #[test]
    fn rays_inside_the_critical_impact_parameter_are_captured() {
        let (r0, b): (f64, f64) = (20.0, 2.5);
        let u0 = 1.0 / r0;
        let slope = (1.0 / (b * b) - u0 * u0 * (1.0 - u0)).sqrt();
        let row = integrate_row(u0, slope, 1.0, 65);
        assert_eq!(row.end, RowEnd::Captured);
        assert!((row.samples[64][0] - 1.0).abs() < 1e-6);
    }
}
