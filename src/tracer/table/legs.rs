//! The orbits of one gravity strength, from which the ray table of any observer is made.
//! In spacetime strength s every ray lies in a plane through the hole and follows an orbit
//! u(φ) (u = 1/r) fixed, up to a rotation in that plane, by its impact parameter b alone:
//! an observer at any radius sits somewhere on it. [`OrbitLegs`] holds one leg of the orbit
//! at each of a set of b, spaced logarithmically towards the capture impact parameter b_c
//! (the shadow's edge), where orbits wind many times: for b > b_c from the periapsis out to
//! infinity (the orbit is symmetric about it), for b < b_c from the horizon sphere out to
//! infinity. A row of an observer's table ([`OrbitLegs::observer_row`]) is then read off a
//! leg, from where the observer sits on it (the swept angle χ from the leg's inner end
//! where u = 1/r_o), instead of being integrated: one set of legs serves every observer
//! radius, and an observer's table is a few milliseconds of look-ups.

use std::sync::OnceLock;

use rayon::prelude::*;

use super::capture_impact_parameter;
use super::interpolate::{HermiteBasis, catmull_rom, catmull_rom_slopes, extended};
use super::row::{Row, RowEnd, column_rate, integrate_row};
use crate::spacetime::exact::CRITICAL_IMPACT_PARAMETER;

mod trace;

/// Legs on each side of the capture impact parameter.
const LEGS_PER_SIDE: usize = 512;
/// Samples per leg, evenly spaced in the fraction of the leg's total sweep.
const SAMPLES_PER_LEG: usize = 64;
/// Closest a leg comes to the capture impact parameter, in the side's coordinate y.
const CRITICAL_GAP: f64 = 1e-10;
/// Closest a captured leg comes to b = 0 (radial rays), in y.
const RADIAL_GAP: f64 = 1e-7;

/// The legs on one side of b_c, at positions y in (0, 1): y = 1 − b_c/b for b > b_c and
/// y = 1 − b/b_c for b < b_c, both ≈ |b − b_c|/b_c near it. Row i sits where the mapping
/// w(y) = ln(y/y₀) + y/y₁ (+ ln(1/(1 − y)) for b > b_c) equals i·w(span)/(N - 1):
/// geometric spacing towards b_c, where orbits wind and change fastest, even spacing
/// between, and for b > b_c geometric spacing in b again far out, where observers up to
/// 10⁷ away see rays of b up to 10⁷; the changes are smooth (so that cubic interpolation
/// across rows keeps its order). y₀ = [`CRITICAL_GAP`], y₁ = [`KNEE`].
///
/// Each leg is integrated the first time an observer's row needs it (by whichever thread
/// needs it first; every leg is the same whoever makes it), so only the legs some
/// observer's rays use are ever made.
#[derive(Clone, Debug)]
struct Side {
    rows: Vec<OnceLock<Leg>>,
    /// (N - 1)/w(span): rows per unit of the mapped coordinate (the last row is at w(span)).
    rows_per_unit: f64,
    /// Whether the side's b lie beyond b_c: legs from the periapsis, and the mapping's far
    /// term.
    far: bool,
    /// b_c and the gravity strength, for making rows.
    capture: f64,
    strength: f64,
}

/// Where the row spacing turns from geometric to even (in y).
const KNEE: f64 = 0.05;

/// The mapping w(y) of row positions (see [`Side`]), with the far term when `far`.
fn mapped(y: f64, far: bool) -> f64 {
    let y = y.max(CRITICAL_GAP);
    // One logarithm: ln(y/y₀) − ln(1 − y) = ln(y/(y₀(1 − y))).
    let ratio = if far { y / (1.0 - y) } else { y };
    (ratio * (1.0 / CRITICAL_GAP)).ln() + y * (1.0 / KNEE)
}

/// The inverse of [`mapped`], by bisection; never nearer b_c than [`CRITICAL_GAP`].
fn unmapped(w: f64, far: bool) -> f64 {
    let (mut low, mut high) = (CRITICAL_GAP, 1.0);
    for _ in 0..100 {
        let middle = 0.5 * (low + high);
        if mapped(middle, far) < w {
            low = middle;
        } else {
            high = middle;
        }
    }
    low
}

impl Side {
    /// The side of the legs beyond b_c when `far`, else of those below it, in strength
    /// `strength`, its last row at `span`; no row made yet.
    fn new(span: f64, far: bool, capture: f64, strength: f64) -> Side {
        Side {
            rows: (0..LEGS_PER_SIDE).map(|_| OnceLock::new()).collect(),
            rows_per_unit: (LEGS_PER_SIDE - 1) as f64 / mapped(span, far),
            far,
            capture,
            strength,
        }
    }

    /// Row `i`, made now if no ray has needed it before.
    fn row(&self, i: usize) -> &Leg {
        self.rows[i].get_or_init(|| {
            let y = unmapped(i as f64 / self.rows_per_unit, self.far);
            if self.far {
                OrbitLegs::escaping_leg(self.capture / (1.0 - y), self.strength)
            } else {
                OrbitLegs::captured_leg(self.capture * (1.0 - y), self.strength)
            }
        })
    }

    /// Makes every row not made yet, in parallel.
    fn fill(&self) {
        (0..LEGS_PER_SIDE).into_par_iter().for_each(|i| {
            self.row(i);
        });
    }

    /// The fractional row index of position `y` and the rows per unit of y there, given
    /// `ratio` = y/(1 − y) on the far side and y on the other (which the caller has at
    /// hand without a division): w(y) scaled, and dw/dy = 1/y + 1/y₁ (+ 1/(1 − y)) scaled.
    fn place(&self, y: f64, ratio: f64) -> (f64, f64) {
        let y = y.max(CRITICAL_GAP);
        let w = (ratio.max(CRITICAL_GAP) * (1.0 / CRITICAL_GAP)).ln() + y * (1.0 / KNEE);
        let position = (w * self.rows_per_unit).clamp(0.0, (LEGS_PER_SIDE - 1) as f64);
        let spread = if self.far { y * (1.0 - y) } else { y };
        (position, self.rows_per_unit * (1.0 / spread + 1.0 / KNEE))
    }
}

/// The legs of the orbits of one gravity strength, serving observers at every radius a
/// ray table serves ([`super::RayTable::served_radii`]).
#[derive(Clone, Debug)]
pub struct OrbitLegs {
    strength: f64,
    /// b_c: rays of smaller impact parameter that head inwards meet the horizon sphere.
    capture: f64,
    /// Legs of b > b_c, from the periapsis out.
    escaping: Side,
    /// Legs of b < b_c, from the horizon sphere out.
    captured: Side,
}

/// The farthest observer radius a table serves.
const FARTHEST_OBSERVER: f64 = 1e7;

/// The periapsis u_t = 1/r_min of the orbit of impact parameter `b` > b_c in strength s:
/// the smallest positive root of 1/b² − u² + s u³, from Darwin's closed form of the
/// closest approach (P = (2b'/√3)·cos(arccos(−b_c/b')/3) in units of s, b' = b/s), then
/// polished by Newton's method.
fn periapsis(b: f64, strength: f64) -> f64 {
    let mut u = if strength == 0.0 {
        1.0 / b
    } else {
        let scaled = b / strength;
        let cosine = (-CRITICAL_IMPACT_PARAMETER / scaled).clamp(-1.0, 1.0);
        let closest = 2.0 * scaled / 3f64.sqrt() * (cosine.acos() / 3.0).cos();
        1.0 / (strength * closest)
    };
    for _ in 0..3 {
        let f = 1.0 / (b * b) - u * u + strength * u * u * u;
        let df = -2.0 * u + 3.0 * strength * u * u;
        if df != 0.0 {
            u -= f / df;
        }
    }
    u
}

impl OrbitLegs {
    /// The legs of strength `strength`, each made when an observer's row first needs it
    /// ([`Side`]).
    pub fn new(strength: f64) -> OrbitLegs {
        let capture = capture_impact_parameter(strength);
        // The largest b an observer the table serves sees: r/sqrt(1 − s/r), at its
        // farthest radius, with a margin.
        let widest = 1.01 * FARTHEST_OBSERVER / (1.0 - strength / FARTHEST_OBSERVER).sqrt();
        OrbitLegs {
            strength,
            capture,
            escaping: Side::new(1.0 - capture / widest, true, capture, strength),
            captured: Side::new(1.0 - RADIAL_GAP, false, capture, strength),
        }
    }

    /// Makes every leg not made yet, in parallel.
    pub fn fill(&self) {
        self.escaping.fill();
        self.captured.fill();
    }

    /// The leg of the orbit of impact parameter `b` > b_c from its periapsis out to
    /// infinity, kept as u·b ([`Leg`]).
    fn escaping_leg(b: f64, strength: f64) -> Leg {
        let row = integrate_row(periapsis(b, strength), 0.0, strength, SAMPLES_PER_LEG);
        debug_assert_eq!(row.end, RowEnd::Escaped, "b {b}");
        Leg::new(row, b)
    }

    /// The leg of the orbit of impact parameter `b` < b_c from the horizon sphere out to
    /// infinity: the orbit integrated inwards from infinity (u = 0, u' = 1/b), reversed.
    fn captured_leg(b: f64, strength: f64) -> Leg {
        let inwards = integrate_row(0.0, 1.0 / b, strength, SAMPLES_PER_LEG);
        debug_assert_eq!(inwards.end, RowEnd::Captured, "b {b}");
        Leg::new(inwards.reversed(), 1.0)
    }

    /// The gravity strength of the orbits.
    pub fn strength(&self) -> f64 {
        self.strength
    }

    /// The row of the ray table of an observer at u₀ = 1/r₀ ([`super::RayTable`]) for
    /// the ray leaving at angle `psi` from the outward radial direction: u, u', the dust
    /// column from the observer and its rate at `samples` points evenly spaced along the
    /// ray's sweep, read off the leg of its impact parameter. With k = sqrt(1 − s u₀):
    /// b = sin ψ/(u₀ k) and |u₀'| = u₀ k |cot ψ|. The ray's swept angle ξ runs along the
    /// leg's signed angle χ = from + ξ: out from the observer's place for an outward ray,
    /// in through χ = 0 for an inward one (past the periapsis with |χ|, or ending on the
    /// horizon sphere at χ = 0).
    pub(super) fn observer_row(&self, u0: f64, psi: f64, samples: usize) -> Row {
        let (sin, along) = psi.sin_cos();
        let scale = u0 * (1.0 - self.strength * u0).sqrt();
        let b = sin / scale;
        let captured = b <= self.capture;
        let (side, y, ratio) = if captured {
            let y = 1.0 - b / self.capture;
            (&self.captured, y, y)
        } else {
            (
                &self.escaping,
                1.0 - self.capture / b,
                b / self.capture - 1.0,
            )
        };
        let (x, _) = side.place(y, ratio);
        let base = (x as usize).min(LEGS_PER_SIDE - 2); // x ≥ 0: truncation is the floor
        let lookup = Lookup::new(side, base, x - base as f64, if captured { 1.0 } else { b });
        let observer = lookup
            .locate(
                (u0, scale * along.abs() / sin),
                captured,
                self.strength,
                ROW_NEWTON_STEPS,
            )
            .chi;
        let from = if along < 0.0 { -observer } else { observer };
        let meets_horizon = along < 0.0 && captured;
        let sweep = if meets_horizon { 0.0 } else { lookup.end_angle } - from;
        // The column along the leg from its inner end, signed with χ.
        let signed_column = |chi: f64| {
            let column = lookup.at(chi.abs() / lookup.end_angle, self.strength)[2];
            if chi < 0.0 { -column } else { column }
        };
        let start_column = signed_column(from);
        let points: Vec<[f64; 4]> = (0..samples)
            .map(|j| {
                let chi = from + sweep * j as f64 / (samples - 1) as f64;
                let [u, leg_slope, column] = lookup.at(chi.abs() / lookup.end_angle, self.strength);
                // An inward ray reaching χ = 0 (the horizon sphere) comes from χ < 0.
                let behind = chi < 0.0 || (chi == 0.0 && meets_horizon);
                let slope = if behind { -leg_slope } else { leg_slope };
                let column = if behind { -column } else { column } - start_column;
                [u, slope, column, column_rate(u, slope, self.strength)]
            })
            .collect();
        Row {
            end_angle: sweep,
            end_direction: [sweep.cos(), sweep.sin()],
            end: if meets_horizon {
                RowEnd::Captured
            } else {
                RowEnd::Escaped
            },
            end_column: points[samples - 1][2],
            samples: points,
        }
    }
}

/// One leg: its orbit's samples with u and u' multiplied by a scale S, b for the legs of
/// b > b_c (far out u·b is cos of the swept angle from the periapsis whatever b is, so
/// that interpolation across legs keeps its precision relative to u as u falls), 1 below;
/// and a guide to where a value of u lies on it.
#[derive(Clone, Debug)]
struct Leg {
    row: Row,
    /// 1/S.
    unscale: f64,
    /// For k = 0..=[`GUIDE`], the last sample j with u(j) ≥ u(0)·(1 − k/GUIDE), where a
    /// search for a value of u starts (u falls along a leg).
    guide: [u8; GUIDE + 1],
    /// 1/u(0).
    per_first: f64,
    /// The swept angle between samples, L/([`SAMPLES_PER_LEG`] − 1).
    step: f64,
}

/// Steps of a leg's [`Leg::guide`].
const GUIDE: usize = 64;

impl Leg {
    /// The leg of `row` (u falling from its first sample, at most 256 samples), kept as
    /// u·`scale`.
    fn new(mut row: Row, scale: f64) -> Leg {
        for sample in &mut row.samples {
            sample[0] *= scale;
            sample[1] *= scale;
        }
        let first = row.samples[0][0];
        let mut guide = [0; GUIDE + 1];
        let mut j = 0;
        for (k, entry) in guide.iter_mut().enumerate() {
            let value = first * (1.0 - k as f64 / GUIDE as f64);
            while j + 1 < row.samples.len() && row.samples[j + 1][0] >= value {
                j += 1;
            }
            *entry = j as u8;
        }
        Leg {
            step: row.end_angle / (SAMPLES_PER_LEG - 1) as f64,
            row,
            unscale: 1.0 / scale,
            guide,
            per_first: 1.0 / first,
        }
    }
}

/// Four neighbouring legs and their Catmull-Rom weights.
struct Lookup<'a> {
    /// The leg's total swept angle L.
    end_angle: f64,
    /// dL/d(leg position).
    end_slope: f64,
    /// The dust column along the whole leg.
    end_column: f64,
    legs: [&'a Leg; 4],
    weights: [f64; 4],
    /// The weights of the legs' rates u' in the blended leg's: w_k·L_k/L. The blend is
    /// taken at a fixed fraction t of each leg, χ_k = t·L_k, so d/dχ of the blend is
    /// Σ w_k (L_k/L) u'_k, which differs from Σ w_k u'_k where the legs' lengths differ
    /// (most near b = 0, where L_k shrinks as b and u'_k grows as 1/b).
    rate_weights: [f64; 4],
    /// The derivatives of the weights with respect to the leg position.
    slopes: [f64; 4],
    /// The ray's S ([`Leg`]): the blended legs hold u·S.
    scale: f64,
}

impl<'a> Lookup<'a> {
    /// The legs around fractional leg position `base` + `fraction` of `side`, for a ray
    /// whose legs hold u·`scale`.
    fn new(side: &'a Side, base: usize, fraction: f64, scale: f64) -> Lookup<'a> {
        let last = side.rows.len() - 1;
        let leg = |k: usize| side.row((base + k).saturating_sub(1).min(last));
        let legs = [leg(0), leg(1), leg(2), leg(3)];
        let weights = extended(base, side.rows.len(), catmull_rom(fraction));
        let slopes = extended(base, side.rows.len(), catmull_rom_slopes(fraction));
        let end_angle: f64 = (0..4).map(|k| weights[k] * legs[k].row.end_angle).sum();
        let per_end = 1.0 / end_angle;
        Lookup {
            end_angle,
            end_slope: (0..4).map(|k| slopes[k] * legs[k].row.end_angle).sum(),
            end_column: (0..4).map(|k| weights[k] * legs[k].row.end_column).sum(),
            legs,
            weights,
            rate_weights: std::array::from_fn(|k| weights[k] * legs[k].row.end_angle * per_end),
            slopes,
            scale,
        }
    }

    /// (u, u', C) at fraction `t` of the leg: in each leg a cubic Hermite curve between
    /// the samples around t (the same two in every leg, as all have the same number of
    /// samples), with the derivatives u', S(−u + (3/2)s u²) (u its own u·S over S) and
    /// the stored dC/dφ; the legs blended with the Catmull-Rom weights (their rates u'
    /// with [`Lookup::rate_weights`]).
    fn at(&self, t: f64, strength: f64) -> [f64; 3] {
        let [u, slope, column] = self.blend_at(t, strength).value;
        let unscale = 1.0 / self.scale;
        [u * unscale, slope * unscale, column]
    }

    /// The legs' (u·S, u'·S, C) at fraction `t` blended with the weights ([`Lookup::at`]),
    /// and their u·S blended with the weights' slopes: ∂(u·S)/∂(leg position) at fixed t.
    fn blend_at(&self, t: f64, strength: f64) -> Blended {
        let last = SAMPLES_PER_LEG - 1;
        let x = t.clamp(0.0, 1.0) * last as f64;
        let j = (x as usize).min(last - 1);
        let basis = HermiteBasis::new(x - j as f64);
        let mut out = Blended {
            value: [0.0; 3],
            across: 0.0,
        };
        for (k, leg) in self.legs.iter().enumerate() {
            let curvature = |u: f64| -u + 1.5 * strength * u * u * leg.unscale;
            let (a, b) = (&leg.row.samples[j], &leg.row.samples[j + 1]);
            let h = leg.step;
            let u = basis.blend(a[0], h * a[1], b[0], h * b[1]);
            let (weight, rate_weight, slope) =
                (self.weights[k], self.rate_weights[k], self.slopes[k]);
            out.value[0] += weight * u;
            out.value[1] +=
                rate_weight * basis.blend(a[1], h * curvature(a[0]), b[1], h * curvature(b[0]));
            out.value[2] += weight * basis.blend(a[2], h * a[3], b[2], h * b[3]);
            out.across += slope * u;
        }
        out
    }

    /// (u·S, u'·S) at sample `j` of the blended leg.
    fn sample(&self, j: usize) -> [f64; 2] {
        let mut out = [0.0; 2];
        for (k, leg) in self.legs.iter().enumerate() {
            out[0] += self.weights[k] * leg.row.samples[j][0];
            out[1] += self.rate_weights[k] * leg.row.samples[j][1];
        }
        out
    }

    /// The sample step that holds `u0` (u·S): the j with u(j) ≥ u0 > u(j + 1) on the
    /// blended leg, found from the guide of the leg that weighs most ([`Leg::guide`]) and
    /// checked on the blend.
    fn step_holding(&self, u0: f64) -> usize {
        let last = SAMPLES_PER_LEG - 1;
        let leg = self.legs[1];
        let k = ((1.0 - u0 * leg.per_first) * GUIDE as f64).clamp(0.0, GUIDE as f64);
        let mut low = usize::from(leg.guide[k as usize]);
        while low + 1 < last && leg.row.samples[low + 1][0] >= u0 {
            low += 1;
        }
        while low > 0 && self.sample(low)[0] < u0 {
            low -= 1;
        }
        while low + 1 < last && self.sample(low + 1)[0] >= u0 {
            low += 1;
        }
        low
    }

    /// The observer's place on the leg: the swept angle χ from the leg's inner end where
    /// u = `u0`, on a leg along which u falls from its inner end to 0. In the sample step
    /// that holds it, a first guess from the inverse of the step's cubic Hermite curve
    /// (χ as a function of u, with the slopes 1/u' at its ends), then `newton_steps` steps
    /// of Newton's method on the legs' curves. Within the first step from a periapsis,
    /// where u' vanishes and u alone would fix χ only to the square root of its error, the
    /// same on the orbit's slope there, `slope` (U'(χ) = −slope, with
    /// dU'/dχ = −u + (3/2)s u²). All in the legs' units, u·S. The place keeps the legs'
    /// blend where the last step started: the step is below the legs' precision, so those
    /// values stand for the ones at χ.
    fn locate(
        &self,
        (u0, slope): (f64, f64),
        captured: bool,
        strength: f64,
        newton_steps: usize,
    ) -> Place {
        let (u0, slope) = (u0 * self.scale, slope * self.scale);
        let step = self.end_angle / (SAMPLES_PER_LEG - 1) as f64;
        let per_leg = 1.0 / self.end_angle;
        let unscale = 1.0 / self.scale;
        let curvature = |u: f64| -u + 1.5 * strength * u * u * unscale;
        let newton = |mut chi: f64, (least, most): (f64, f64), change: &dyn Fn([f64; 3]) -> f64| {
            let mut legs = self.blend_at(chi * per_leg, strength);
            for k in 0..newton_steps {
                if k > 0 {
                    legs = self.blend_at(chi * per_leg, strength);
                }
                chi = (chi - change(legs.value)).clamp(least, most);
            }
            Place { chi, legs }
        };
        let [first, first_slope] = self.sample(0);
        let [second, second_slope] = self.sample(1);
        // Near a periapsis the slope, not u, says how near: u there is flat to within the
        // legs' precision.
        if !captured && slope < -second_slope {
            // The slope falls from 0 at the periapsis; its rate is the curvature.
            let ends = [
                (first_slope, curvature(first)),
                (second_slope, curvature(second)),
            ];
            let guess = inverse_hermite(ends, -slope, step);
            return newton(guess, (0.0, step), &|[u, du, _]| {
                let bend = curvature(u);
                if bend < 0.0 { (du + slope) / bend } else { 0.0 }
            });
        }
        if u0 >= first {
            return Place {
                chi: 0.0,
                legs: self.blend_at(0.0, strength),
            };
        }
        let j = self.step_holding(u0);
        let ([above, above_slope], [below, below_slope]) = (self.sample(j), self.sample(j + 1));
        let least = j as f64 * step;
        let guess = least + inverse_hermite([(above, above_slope), (below, below_slope)], u0, step);
        newton(guess, (least, least + step), &|[u, du, _]| {
            if du < 0.0 { (u - u0) / du } else { 0.0 }
        })
    }
}

/// Where on its leg a ray's observer sits ([`Lookup::locate`]).
struct Place {
    /// The swept angle from the leg's inner end.
    chi: f64,
    /// The legs' blend where the last Newton step started.
    legs: Blended,
}

/// The legs' values at a point of a leg, blended ([`Lookup::blend_at`]).
struct Blended {
    /// (u·S, u'·S, C).
    value: [f64; 3],
    /// ∂(u·S)/∂(leg position) at fixed fraction of the leg.
    across: f64,
}

/// Newton steps [`Lookup::locate`] takes from its first guess when a table's row is read off
/// the legs (once per row, so precision comes before cost).
const ROW_NEWTON_STEPS: usize = 2;

/// Where in a step of length `step` a falling curve takes the value `target`, from the
/// curve's values and rates at the step's two ends, `ends`: the cubic Hermite curve of the
/// step's fraction as a function of the value, whose slopes are the reciprocal rates;
/// linear where a rate does not fall.
fn inverse_hermite(ends: [(f64, f64); 2], target: f64, step: f64) -> f64 {
    let [(start, start_rate), (end, end_rate)] = ends;
    let drop = end - start;
    let s = ((target - start) / drop).clamp(0.0, 1.0);
    if start_rate >= 0.0 || end_rate >= 0.0 {
        return s * step;
    }
    let basis = HermiteBasis::new(s);
    let per_unit = drop / step;
    (basis.blend(0.0, per_unit / start_rate, 1.0, per_unit / end_rate) * step).clamp(0.0, step)
}
