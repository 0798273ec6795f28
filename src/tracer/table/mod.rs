//! The ray-table back-end. In spacetime strength s every ray lies in a plane through the
//! hole and follows an orbit u(φ) (u = 1/r) fixed, up to a rotation in that plane, by its
//! impact parameter b alone: an observer at any radius sits somewhere on it. The table
//! holds one leg of the orbit at each of a set of b, spaced logarithmically towards the
//! capture impact parameter b_c (the shadow's edge), where orbits wind many times: for
//! b > b_c from the periapsis out to infinity (the orbit is symmetric about it), for
//! b < b_c from the horizon sphere out to infinity. A ray of an observer at radius r_o is
//! then a few look-ups: its plane and b, where on its leg the observer sits (the swept
//! angle χ from the leg's inner end where u = 1/r_o), the swept angles where the plane
//! meets the disk plane, r and the dust column there, and the swept angle of the end (the
//! escape direction or the horizon point). One table serves every observer radius, so a
//! camera that moves (a dolly, a fly-by, a fall, motion blur's sub-frames, both eyes of a
//! rig) needs no table of its own. It yields the same [`Path`] events as the integrator,
//! so all shading is shared.

mod row;

use std::sync::OnceLock;

use glam::DVec3;
use rayon::prelude::*;

use super::path::{DiskCrossing, Ending, FARTHEST_CROSSING, Face, MAX_CROSSINGS, Path};
use crate::spacetime::exact::CRITICAL_IMPACT_PARAMETER;
use row::{GUIDE, Row, RowEnd, integrate_row};

/// Rows on each side of the capture impact parameter.
pub const ROWS_PER_SIDE: usize = 512;
/// Samples per row, evenly spaced in the fraction of the leg's total sweep.
pub const SAMPLES_PER_ROW: usize = 64;
/// Closest a row comes to the capture impact parameter, in the side's coordinate y.
const CRITICAL_GAP: f64 = 1e-10;
/// Closest a captured row comes to b = 0 (radial rays, whose plane is undefined), in y.
const RADIAL_GAP: f64 = 1e-7;

/// The rows on one side of b_c, at positions y in (0, 1): y = 1 − b_c/b for b > b_c and
/// y = 1 − b/b_c for b < b_c, both ≈ |b − b_c|/b_c near it. Row i sits where the mapping
/// w(y) = ln(y/y₀) + y/y₁ (+ ln(1/(1 − y)) for b > b_c) equals i·w(span)/(N - 1):
/// geometric spacing towards b_c, where orbits wind and change fastest, even spacing
/// between, and for b > b_c geometric spacing in b again far out, where observers up to
/// 10⁷ away see rays of b up to 10⁷; the changes are smooth (so that cubic interpolation
/// across rows keeps its order). y₀ = [`CRITICAL_GAP`], y₁ = [`KNEE`].
///
/// Each row is integrated the first time a ray needs it (by whichever thread needs it
/// first; every row is the same whoever makes it), so a render builds only the rows its
/// rays use, and they are built as the render goes, on every core.
#[derive(Clone, Debug)]
struct Side {
    rows: Vec<OnceLock<Row>>,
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
            rows: (0..ROWS_PER_SIDE).map(|_| OnceLock::new()).collect(),
            rows_per_unit: (ROWS_PER_SIDE - 1) as f64 / mapped(span, far),
            far,
            capture,
            strength,
        }
    }

    /// Row `i`, made now if no ray has needed it before.
    fn row(&self, i: usize) -> &Row {
        self.rows[i].get_or_init(|| {
            let y = unmapped(i as f64 / self.rows_per_unit, self.far);
            if self.far {
                RayTable::escaping_leg(self.capture / (1.0 - y), self.strength)
            } else {
                RayTable::captured_leg(self.capture * (1.0 - y), self.strength)
            }
        })
    }

    /// Makes every row not made yet, in parallel.
    fn fill(&self) {
        (0..ROWS_PER_SIDE).into_par_iter().for_each(|i| {
            self.row(i);
        });
    }

    /// The fractional row index of position `y` and the rows per unit of y there, given
    /// `ratio` = y/(1 − y) on the far side and y on the other (which the caller has at
    /// hand without a division): w(y) scaled, and dw/dy = 1/y + 1/y₁ (+ 1/(1 − y)) scaled.
    fn place(&self, y: f64, ratio: f64) -> (f64, f64) {
        let y = y.max(CRITICAL_GAP);
        let w = (ratio.max(CRITICAL_GAP) * (1.0 / CRITICAL_GAP)).ln() + y * (1.0 / KNEE);
        let position = (w * self.rows_per_unit).clamp(0.0, (ROWS_PER_SIDE - 1) as f64);
        let spread = if self.far { y * (1.0 - y) } else { y };
        (position, self.rows_per_unit * (1.0 / spread + 1.0 / KNEE))
    }
}

/// A precomputed table of the orbits of one gravity strength, serving observers at every
/// radius of [`RayTable::served_radii`].
#[derive(Clone, Debug)]
pub struct RayTable {
    strength: f64,
    /// b_c: rays of smaller impact parameter that head inwards meet the horizon sphere.
    capture: f64,
    /// Legs of b > b_c, from the periapsis out.
    escaping: Side,
    /// Legs of b < b_c, from the horizon sphere out.
    captured: Side,
}

/// The impact parameter below which rays meet the horizon sphere r = 1 in strength s: the
/// critical s·b_c while the photon sphere 3s/2 lies outside the sphere (s ≥ 2/3), else the
/// ray that grazes the sphere, 1/sqrt(1 - s).
pub fn capture_impact_parameter(strength: f64) -> f64 {
    if strength >= 2.0 / 3.0 {
        strength * CRITICAL_IMPACT_PARAMETER
    } else {
        1.0 / (1.0 - strength).sqrt()
    }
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

impl RayTable {
    /// The radii of the observers a table can serve in strength `strength`: beyond the
    /// horizon sphere and the photon sphere, with a margin of 0.1% (every outgoing ray must
    /// escape), and within 10⁷ (where the shadow is still many rows wide).
    pub fn served_radii(strength: f64) -> std::ops::Range<f64> {
        (1.5 * strength).max(1.0) * 1.001..FARTHEST_OBSERVER
    }

    /// Whether a table can serve an observer at radius `radius` in strength `strength`.
    pub fn serves(radius: f64, strength: f64) -> bool {
        let range = Self::served_radii(strength);
        radius > range.start && radius < range.end
    }

    /// The table of strength `strength`, its rows made as rays need them ([`Side`]).
    pub fn build(strength: f64) -> RayTable {
        let capture = capture_impact_parameter(strength);
        // The largest b an observer the table serves sees: r/sqrt(1 − s/r), at its
        // farthest radius, with a margin.
        let widest = 1.01 * FARTHEST_OBSERVER / (1.0 - strength / FARTHEST_OBSERVER).sqrt();
        RayTable {
            strength,
            capture,
            escaping: Side::new(1.0 - capture / widest, true, capture, strength),
            captured: Side::new(1.0 - RADIAL_GAP, false, capture, strength),
        }
    }

    /// Makes every row of the table not made yet, in parallel (what a render that needed
    /// them all would make as it went).
    pub fn fill(&self) {
        self.escaping.fill();
        self.captured.fill();
    }

    /// The leg of the orbit of impact parameter `b` > b_c from its periapsis out to
    /// infinity, kept as u·b ([`Row::scaled`]).
    fn escaping_leg(b: f64, strength: f64) -> Row {
        let row = integrate_row(periapsis(b, strength), 0.0, strength, SAMPLES_PER_ROW);
        debug_assert_eq!(row.end, RowEnd::Escaped, "b {b}");
        row.scaled(b).guided()
    }

    /// The leg of the orbit of impact parameter `b` < b_c from the horizon sphere out to
    /// infinity: the orbit integrated inwards from infinity (u = 0, u' = 1/b), reversed.
    fn captured_leg(b: f64, strength: f64) -> Row {
        let inwards = integrate_row(0.0, 1.0 / b, strength, SAMPLES_PER_ROW);
        debug_assert_eq!(inwards.end, RowEnd::Captured, "b {b}");
        inwards.reversed().guided()
    }

    /// The gravity strength the table was built for.
    pub fn strength(&self) -> f64 {
        self.strength
    }

    /// The path of the ray leaving `position` (a radius the table serves) in the unit
    /// local-frame direction `local`.
    pub fn trace(&self, position: DVec3, local: DVec3) -> Path {
        let radial = position.normalize();
        self.follow(radial, &self.start(position, local))
    }

    /// The paths of the rays leaving `position` in the unit local-frame directions
    /// `locals`, passed to `visit` in order. The same paths as [`RayTable::trace`], found
    /// in two stages over blocks of rays: first every ray's plane, row position and first
    /// disk-plane crossing, then every ray's look-ups. Each stage's rays are independent, so
    /// the processor overlaps their long chains of dependent operations (square root,
    /// log, division), which a single ray must wait out one after another.
    pub fn trace_each(&self, position: DVec3, locals: &[DVec3], mut visit: impl FnMut(&Path)) {
        let radial = position.normalize();
        let mut starts = [RayStart::default(); BLOCK];
        for block in locals.chunks(BLOCK) {
            for (start, &local) in starts.iter_mut().zip(block) {
                *start = self.start(position, local);
            }
            for start in &starts[..block.len()] {
                visit(&self.follow(radial, start));
            }
        }
    }

    /// The plane, impact parameter and row position of the ray leaving `position` in
    /// direction `local`. With ψ its angle from the outward radial direction, u₀ = 1/r₀
    /// and k = sqrt(1 − s u₀): b = sin ψ/(u₀ k), and the orbit's slope there is
    /// |u₀'| = u₀ k |cot ψ| (the local-frame angle converted to the coordinate one).
    fn start(&self, position: DVec3, local: DVec3) -> RayStart {
        let u0 = 1.0 / position.length();
        let radial = position * u0;
        let along = local.dot(radial);
        let tangential = local - along * radial;
        let sin = tangential.length();
        let per_sin = 1.0 / sin.max(1e-300);
        let across = if sin > 1e-12 {
            tangential * per_sin
        } else {
            radial.any_orthonormal_vector()
        };
        let scale = u0 * (1.0 - self.strength * u0).sqrt();
        let per_scale = 1.0 / scale;
        let b = sin * per_scale;
        let per_capture = 1.0 / self.capture;
        let captured = b <= self.capture;
        // (side, y, y/(1 − y) or y, dy/db)
        let (side, y, ratio, y_per_b) = if captured {
            let y = 1.0 - b * per_capture;
            (&self.captured, y, y, -per_capture)
        } else {
            let per_b = 1.0 / b;
            let share = self.capture * per_b;
            (
                &self.escaping,
                1.0 - share,
                b * per_capture - 1.0,
                share * per_b,
            )
        };
        let (x, density) = side.place(y, ratio);
        let rows_per_b = density * y_per_b;
        let base = (x as usize).min(ROWS_PER_SIDE - 2); // x ≥ 0: truncation is the floor
        let (first_crossing, towards_crossing) = first_plane_crossing(radial, across);
        RayStart {
            across,
            first_crossing,
            towards_crossing,
            captured,
            inward: along < 0.0,
            base,
            fraction: x - base as f64,
            u0,
            slope: scale * along.abs() * per_sin,
            // d(row position)/dψ = d(row position)/db · b cot ψ.
            rows_per_psi: rows_per_b * b * along * per_sin,
            // The factor d(row position)/dψ / |u₀'| without cot ψ, which cancels (finite
            // also where the ray is tangential and both vanish).
            rows_per_slope: rows_per_b * b * per_scale * along.signum(),
            // The legs of b > b_c hold u·b.
            leg_scale: if captured { 1.0 } else { b },
            leg_scale_per_row: if captured { 0.0 } else { 1.0 / rows_per_b },
        }
    }

    /// The path of the ray `start`, with `radial` the unit outward radial direction.
    fn follow(&self, radial: DVec3, start: &RayStart) -> Path {
        let across = start.across;
        let lookup = self.lookup(start);
        let leg = lookup.end_angle;
        let place = lookup.locate(start.u0, start.slope, start.captured, self.strength);
        let observer = place.chi;
        // The ray's swept angle ξ runs along the leg's signed angle χ = from + ξ: out from
        // the observer for an outward ray, in through χ = 0 for an inward one (past the
        // periapsis with |χ|, or ending on the horizon sphere at χ = 0).
        let from = if start.inward { -observer } else { observer };
        let meets_horizon = start.inward && start.captured;
        let to = if meets_horizon { 0.0 } else { leg };
        let sweep = to - from;
        let per_leg = 1.0 / leg;
        let mut path = Path::new();
        let signed_column = |chi: f64, column: f64| if chi < 0.0 { -column } else { column };
        let mut last_column = signed_column(from, place.rows.value[2]);
        let start_column = last_column;
        let (first, mut outward) = (start.first_crossing, start.towards_crossing);
        // `outward` turned a quarter turn forwards in the plane.
        let mut ahead = radial.cross(across).cross(outward);
        for k in 0..MAX_CROSSINGS {
            let xi = first + k as f64 * std::f64::consts::PI;
            if xi >= sweep {
                break;
            }
            let chi = from + xi;
            let [u, leg_slope, column] = lookup.at(chi.abs() * per_leg, self.strength);
            if u * FARTHEST_CROSSING <= 1.0 {
                break;
            }
            let slope = if chi < 0.0 { -leg_slope } else { leg_slope };
            let (direction, position) = plane_point(outward, ahead, u, slope);
            // The next crossing is half a turn further on.
            (outward, ahead) = (-outward, -ahead);
            let column = signed_column(chi, column);
            path.push_crossing(DiskCrossing {
                position: DVec3::new(position.x, 0.0, position.z),
                face: if direction.y < 0.0 {
                    Face::Top
                } else {
                    Face::Bottom
                },
                direction,
                order: k as u8 + 1,
                dust_before: column - last_column,
            });
            last_column = column;
        }
        let (sin_end, cos_end) = sweep.sin_cos();
        let end = (cos_end * radial + sin_end * across).normalize();
        let end_column = if meets_horizon {
            0.0
        } else {
            lookup.end_column
        };
        path.dust_after = end_column - last_column;
        debug_assert!(end_column - start_column >= -1e-9);
        path.end_stretch = Some(Self::end_stretch(start, &lookup, &place, meets_horizon));
        path.ending = if meets_horizon {
            Ending::Horizon { position: end }
        } else {
            Ending::Escaped { direction: end }
        };
        path
    }

    /// dΘ/dψ of the end's swept angle Θ = χ_end − from (see [`RayTable::follow`]). The
    /// leg's length L moves with b; the observer's place χ_o, where U(χ_o, b) = u₀, moves as
    /// dχ_o/dψ = (∂U/∂b)|_χ · (db/dψ)/|u₀'|, ∂U/∂b at fixed χ taken at the fraction
    /// t = χ/L of the leg: (∂U/∂b)|_t + |u₀'|·χ_o·(dL/db)/L.
    fn end_stretch(
        start: &RayStart,
        lookup: &Lookup<'_>,
        place: &Place,
        meets_horizon: bool,
    ) -> f64 {
        let (leg, observer) = (lookup.end_angle, place.chi);
        // Per row position: ∂U/∂x at fixed t, of u·S/S with S changing along the rows;
        // and dL/dx.
        let scaled_per_row = place.rows.across;
        let u_per_row = (scaled_per_row - start.u0 * start.leg_scale_per_row) / start.leg_scale;
        let leg_per_row = lookup.end_slope;
        let observer_per_psi =
            u_per_row * start.rows_per_slope + observer * leg_per_row / leg * start.rows_per_psi;
        let from_per_psi = if start.inward {
            -observer_per_psi
        } else {
            observer_per_psi
        };
        let to_per_psi = if meets_horizon {
            0.0
        } else {
            leg_per_row * start.rows_per_psi
        };
        to_per_psi - from_per_psi
    }

    /// The interpolated row of a ray.
    fn lookup(&self, start: &RayStart) -> Lookup<'_> {
        let side = if start.captured {
            &self.captured
        } else {
            &self.escaping
        };
        let (base, count) = (start.base, side.rows.len());
        let rows = neighbours(side, base);
        let weights = extended(base, count, catmull_rom(start.fraction));
        let slopes = extended(base, count, catmull_rom_slopes(start.fraction));
        let blend = |f: fn(&Row) -> f64| -> f64 { (0..4).map(|k| weights[k] * f(rows[k])).sum() };
        Lookup {
            end_angle: blend(|r| r.end_angle),
            end_slope: (0..4).map(|k| slopes[k] * rows[k].end_angle).sum(),
            end_column: blend(|r| r.end_column),
            rows,
            weights,
            slopes,
            scale: start.leg_scale,
        }
    }
}

/// Rays [`RayTable::trace_each`] takes through each stage together.
const BLOCK: usize = 32;

/// What the first stage of a look-up finds for one ray.
#[derive(Clone, Copy, Debug, Default)]
struct RayStart {
    /// Unit vector in the ray's plane, perpendicular to the radial direction, towards the
    /// ray's initial direction.
    across: DVec3,
    /// The swept angle of the ray's first crossing of the disk plane, and the unit vector
    /// towards it (see [`first_plane_crossing`]).
    first_crossing: f64,
    towards_crossing: DVec3,
    /// Whether the ray's impact parameter is below b_c.
    captured: bool,
    /// Whether the ray heads inwards (u rising).
    inward: bool,
    /// The row before the ray's b on its side, and its fractional distance beyond it.
    base: usize,
    fraction: f64,
    /// u₀ = 1/r₀ of the observer, and the orbit's |du/dφ| there.
    u0: f64,
    slope: f64,
    /// d(row position)/dψ at the ray.
    rows_per_psi: f64,
    /// d(row position)/dψ divided by |u₀'| (see [`RayTable::start`]).
    rows_per_slope: f64,
    /// S, the factor of u in the side's legs ([`Row::scaled`]): b, or 1 below b_c; and
    /// dS/d(row position).
    leg_scale: f64,
    leg_scale_per_row: f64,
}

/// Four neighbouring rows and their Catmull-Rom weights.
struct Lookup<'a> {
    /// The leg's total swept angle L.
    end_angle: f64,
    /// dL/d(row position).
    end_slope: f64,
    /// The dust column along the whole leg.
    end_column: f64,
    rows: [&'a Row; 4],
    weights: [f64; 4],
    /// The derivatives of the weights with respect to the row position.
    slopes: [f64; 4],
    /// The ray's S ([`RayStart::leg_scale`]): the blended legs hold u·S.
    scale: f64,
}

impl Lookup<'_> {
    /// (u, u', C) at fraction `t` of the leg: in each row a cubic Hermite curve between
    /// the samples around t (the same two in every row, as all rows have the same number of
    /// samples), with the derivatives u', -u + (3/2)s u² and the stored dC/dφ; the rows
    /// blended with the Catmull-Rom weights.
    #[inline]
    fn at(&self, t: f64, strength: f64) -> [f64; 3] {
        let [u, slope, column] = self.blend_at(t, strength).value;
        let unscale = 1.0 / self.scale;
        [u * unscale, slope * unscale, column]
    }

    /// The rows' (u·S, u'·S, C) at fraction `t` blended with the weights, and their u·S
    /// blended with the weights' slopes (∂(u·S)/∂(row position) at fixed t); a row's u'
    /// has the derivative S_row(−u + (3/2)s u²), u its own u·S_row over S_row.
    #[inline]
    fn blend_at(&self, t: f64, strength: f64) -> Blended {
        let last = SAMPLES_PER_ROW - 1;
        let x = t.clamp(0.0, 1.0) * last as f64;
        let j = (x as usize).min(last - 1);
        let basis = HermiteBasis::new(x - j as f64);
        let h_per_leg = 1.0 / last as f64;
        let mut out = Blended {
            value: [0.0; 3],
            across: 0.0,
        };
        for ((row, weight), slope) in self.rows.iter().zip(self.weights).zip(self.slopes) {
            let curvature = |u: f64| -u + 1.5 * strength * u * u * row.unscale;
            let (a, b) = (&row.samples[j], &row.samples[j + 1]);
            let h = row.end_angle * h_per_leg;
            let u = basis.blend(a[0], h * a[1], b[0], h * b[1]);
            out.value[0] += weight * u;
            out.value[1] +=
                weight * basis.blend(a[1], h * curvature(a[0]), b[1], h * curvature(b[0]));
            out.value[2] += weight * basis.blend(a[2], h * a[3], b[2], h * b[3]);
            out.across += slope * u;
        }
        out
    }

    /// (u·S, u'·S) at sample `j` of the blended leg.
    fn sample(&self, j: usize) -> [f64; 2] {
        let [w0, w1, w2, w3] = self.weights;
        let [r0, r1, r2, r3] = self.rows.map(|row| &row.samples[j]);
        [
            w0 * r0[0] + w1 * r1[0] + w2 * r2[0] + w3 * r3[0],
            w0 * r0[1] + w1 * r1[1] + w2 * r2[1] + w3 * r3[1],
        ]
    }

    /// The sample step that holds `u0` (u·S): the j with u(j) ≥ u0 > u(j + 1) on the
    /// blended leg, found from the guide of the row that weighs most ([`Row::guide`]) and
    /// checked on the blend.
    fn step_holding(&self, u0: f64) -> usize {
        let last = SAMPLES_PER_ROW - 1;
        let row = self.rows[1];
        let k = ((1.0 - u0 * row.per_first) * GUIDE as f64).clamp(0.0, GUIDE as f64);
        let mut low = usize::from(row.guide[k as usize]);
        while low + 1 < last && row.samples[low + 1][0] >= u0 {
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
    /// (χ as a function of u, with the slopes 1/u' at its ends), then one Newton step on
    /// the rows' curves. Within the first step from a periapsis, where u' vanishes and u
    /// alone would fix χ only to the square root of its error, the same on the orbit's
    /// slope there, `slope` (U'(χ) = −slope, with dU'/dχ = −u + (3/2)s u²). All in the
    /// legs' units, u·S. The Newton step is below the table's precision, so the rows'
    /// values where it started stand for those at χ.
    fn locate(&self, u0: f64, slope: f64, captured: bool, strength: f64) -> Place {
        let (u0, slope) = (u0 * self.scale, slope * self.scale);
        let step = self.end_angle / (SAMPLES_PER_ROW - 1) as f64;
        let per_leg = 1.0 / self.end_angle;
        let unscale = 1.0 / self.scale;
        let curvature = |u: f64| -u + 1.5 * strength * u * u * unscale;
        let [first, first_slope] = self.sample(0);
        if u0 >= first {
            return Place {
                chi: 0.0,
                rows: self.blend_at(0.0, strength),
            };
        }
        let [second, second_slope] = self.sample(1);
        if !captured && u0 > second {
            // The slope falls from 0 at the periapsis; its rate is the curvature.
            let ends = [
                (first_slope, curvature(first)),
                (second_slope, curvature(second)),
            ];
            let guess = inverse_hermite(ends, -slope, step);
            let rows = self.blend_at(guess * per_leg, strength);
            let [u, du, _] = rows.value;
            let bend = curvature(u);
            let newton = if bend < 0.0 { (du + slope) / bend } else { 0.0 };
            return Place {
                chi: (guess - newton).clamp(0.0, step),
                rows,
            };
        }
        let j = self.step_holding(u0);
        let ([above, above_slope], [below, below_slope]) = (self.sample(j), self.sample(j + 1));
        let least = j as f64 * step;
        let guess = least + inverse_hermite([(above, above_slope), (below, below_slope)], u0, step);
        let rows = self.blend_at(guess * per_leg, strength);
        let [u, du, _] = rows.value;
        let newton = if du < 0.0 { (u - u0) / du } else { 0.0 };
        Place {
            chi: (guess - newton).clamp(least, least + step),
            rows,
        }
    }
}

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
    // drop/(step·rate) at each end, with one division.
    let common = drop / (step * start_rate * end_rate);
    (basis.blend(0.0, common * end_rate, 1.0, common * start_rate) * step).clamp(0.0, step)
}

/// Where on its leg a ray's observer sits.
struct Place {
    /// The swept angle from the leg's inner end.
    chi: f64,
    /// The blended rows there ([`Lookup::blend_at`]).
    rows: Blended,
}

/// The rows' values at a point of the leg, blended ([`Lookup::blend_at`]).
struct Blended {
    /// (u·S, u'·S, C).
    value: [f64; 3],
    /// ∂(u·S)/∂(row position) at fixed fraction of the leg.
    across: f64,
}

/// The four rows around `base`, `base + 1` (the first and last repeated past the ends of
/// the side; see [`extended`]).
fn neighbours(side: &Side, base: usize) -> [&Row; 4] {
    let last = side.rows.len() - 1;
    let row = |k: usize| side.row((base + k).saturating_sub(1).min(last));
    [row(0), row(1), row(2), row(3)]
}

/// The weights of the [`neighbours`] of `base` among `count` rows: past either end of the
/// side the missing row is extrapolated linearly (2·first - second), so that linear
/// functions are still reproduced exactly there.
fn extended(base: usize, count: usize, mut weights: [f64; 4]) -> [f64; 4] {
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
fn catmull_rom(f: f64) -> [f64; 4] {
    let (f2, f3) = (f * f, f * f * f);
    [
        0.5 * (-f3 + 2.0 * f2 - f),
        0.5 * (3.0 * f3 - 5.0 * f2 + 2.0),
        0.5 * (-3.0 * f3 + 4.0 * f2 + f),
        0.5 * (f3 - f2),
    ]
}

/// The derivatives of the [`catmull_rom`] weights with respect to `f`.
fn catmull_rom_slopes(f: f64) -> [f64; 4] {
    let f2 = f * f;
    [
        0.5 * (-3.0 * f2 + 4.0 * f - 1.0),
        0.5 * (9.0 * f2 - 10.0 * f),
        0.5 * (-9.0 * f2 + 8.0 * f + 1.0),
        0.5 * (3.0 * f2 - 2.0 * f),
    ]
}

/// The cubic Hermite basis functions at parameter s ∈ [0, 1].
struct HermiteBasis([f64; 4]);

impl HermiteBasis {
    fn new(s: f64) -> HermiteBasis {
        let (s2, s3) = (s * s, s * s * s);
        HermiteBasis([
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        ])
    }

    /// The curve from `p0` to `p1` with end derivatives (per unit s) `m0`, `m1`.
    fn blend(&self, p0: f64, m0: f64, p1: f64, m1: f64) -> f64 {
        let [h00, h10, h01, h11] = self.0;
        h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1
    }
}

/// The first swept angle in (0, π] where the plane spanned by `radial` and `across` meets
/// y = 0, and the unit vector towards it: y(φ) ∝ a cos φ + b sin φ (a, b the y components)
/// vanishes where (cos φ, sin φ) = ±(b, -a)/|(a, b)|, the sign taken to make sin φ > 0; a
/// start on the plane (a = 0) meets it again at φ = π.
fn first_plane_crossing(radial: DVec3, across: DVec3) -> (f64, DVec3) {
    let (a, b) = (radial.y, across.y);
    let norm = (a * a + b * b).sqrt();
    if norm == 0.0 {
        // The ray lies in the disk plane: it never crosses it.
        return (f64::INFINITY, radial);
    }
    if a == 0.0 {
        return (std::f64::consts::PI, -radial);
    }
    let scale = -a.signum() / norm;
    let (cos, sin) = (scale * b, scale * -a);
    // Single precision is plenty for where along the sweep the crossing falls.
    (
        f64::from(crate::approx::atan2(sin as f32, cos as f32)),
        cos * radial + sin * across,
    )
}

/// The unit tangent and the position of the orbit where it points along the unit in-plane
/// vector `outward`, with u and u' there; `ahead` is `outward` turned a quarter turn
/// forwards in the plane. The tangent dr/dφ·outward + r·ahead = r²(-u'·outward + u·ahead)
/// has the direction (-u'·outward + u·ahead)/n, n = sqrt(u'² + u²), and r = 1/u: both from
/// the one reciprocal of u·n.
fn plane_point(outward: DVec3, ahead: DVec3, u: f64, slope: f64) -> (DVec3, DVec3) {
    let norm = (slope * slope + u * u).sqrt();
    let scale = 1.0 / (u * norm);
    let tangent = (-slope * outward + u * ahead) * (u * scale);
    (tangent, outward * (norm * scale))
}
