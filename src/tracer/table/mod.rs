//! The ray-table back-end. For a static observer at radius r_o in spacetime strength s, every
//! ray lies in a plane through the hole and is fixed, up to a rotation of that plane, by its
//! angle ψ to the outward radial direction. The table holds the orbit u(φ) of rays at a set
//! of angles ψ, spaced logarithmically towards the critical angle ψ_c (the shadow's edge),
//! where orbits wind many times; a pixel is then a few look-ups: the plane of its ray, the
//! swept angles where that plane meets the disk plane, r and the dust column there, and the
//! swept angle of the end (the escape direction or the horizon point). It yields the same
//! [`Path`] events as the integrator, so all shading is shared.
//!
//! A table's rows are not integrated: they are read off the legs of the orbits of its
//! gravity strength ([`legs::OrbitLegs`]), which serve observers at every radius, so a
//! camera that moves (a dolly, a fly-by, a fall, motion blur's instants, both eyes of a
//! rig) makes a table per radius in a few milliseconds of look-ups.

mod interpolate;
pub mod legs;
mod row;

use glam::DVec3;
use rayon::prelude::*;

use super::path::{DiskCrossing, Ending, FARTHEST_CROSSING, Face, MAX_CROSSINGS, Path};
use crate::spacetime::exact::CRITICAL_IMPACT_PARAMETER;
use interpolate::{HermiteBasis, catmull_rom, catmull_rom_slopes, extended};
use legs::OrbitLegs;
use row::Row;

/// Rows on each side of the critical angle.
pub const ROWS_PER_SIDE: usize = 512;
/// Samples per row, evenly spaced in the fraction of the row's total sweep.
pub const SAMPLES_PER_ROW: usize = 64;
/// Closest a row comes to the critical angle (radians).
const CRITICAL_GAP: f64 = 1e-10;
/// Closest a row comes to the radial directions (radians), where the plane is undefined.
const RADIAL_GAP: f64 = 1e-7;

/// The rows on one side of the critical angle. Row i sits at the distance δ from it where
/// the mapping w(δ) = ln(δ/δ₀) + δ/δ₁ equals i·w(span)/(N - 1): geometric spacing towards the
/// critical angle, where orbits wind and change fastest, and even spacing far from it, with
/// a smooth change between (so that cubic interpolation across rows keeps its order).
/// δ₀ = [`CRITICAL_GAP`], δ₁ = [`knee`] of the side's span: the rows towards the radial
/// axis are evenly spaced also where the side is narrow (the shadow of a far observer), so
/// that the linear extension past the last row holds the linear change of a ray's swept
/// angle with its distance from the axis.
#[derive(Clone, Debug)]
struct Side {
    rows: Vec<Row>,
    /// (N - 1)/w(span): rows per unit of the mapped coordinate (the last row is at w(span)).
    rows_per_unit: f64,
    /// 1/δ₁.
    per_knee: f64,
}

/// Where the row spacing turns from geometric to even (radians from the critical angle),
/// at most: a tenth of a narrower side's span.
const KNEE: f64 = 0.2;

/// δ₁ of a side of span `span` (see [`Side`]).
fn knee(span: f64) -> f64 {
    KNEE.min(0.1 * span)
}

/// The mapping w(δ) of row positions (see [`Side`]), with 1/δ₁ = `per_knee`.
fn mapped(delta: f64, per_knee: f64) -> f64 {
    let delta = delta.max(CRITICAL_GAP);
    (delta * (1.0 / CRITICAL_GAP)).ln() + delta * per_knee
}

/// The inverse of [`mapped`], by Newton's method from the log-dominated side; never nearer
/// the critical angle than [`CRITICAL_GAP`].
fn unmapped(w: f64, per_knee: f64) -> f64 {
    if w <= mapped(CRITICAL_GAP, per_knee) {
        return CRITICAL_GAP;
    }
    let mut delta = (CRITICAL_GAP * w.exp()).min(w / per_knee);
    for _ in 0..60 {
        let step = (mapped(delta, per_knee) - w) / (1.0 / delta + per_knee);
        delta = (delta - step).max(0.5 * delta);
        if step.abs() <= 1e-15 * delta {
            break;
        }
    }
    delta
}

impl Side {
    /// Fractional row index of distance `delta` from the critical angle.
    fn position(&self, delta: f64) -> f64 {
        (mapped(delta, self.per_knee) * self.rows_per_unit).clamp(0.0, (ROWS_PER_SIDE - 1) as f64)
    }

    /// Rows per radian at distance `delta` from the critical angle: the derivative of
    /// [`Side::position`], dw/dδ = 1/δ + 1/δ₁ scaled.
    fn density(&self, delta: f64) -> f64 {
        self.rows_per_unit * (1.0 / delta.max(CRITICAL_GAP) + self.per_knee)
    }
}

/// A precomputed table of rays for one observer radius and gravity strength.
#[derive(Clone, Debug)]
pub struct RayTable {
    radius: f64,
    strength: f64,
    /// ψ_c: rays at larger angles from the outward radial direction fall in.
    critical: f64,
    /// Rows with ψ < ψ_c.
    escaping: Side,
    /// Rows with ψ > ψ_c.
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

impl RayTable {
    /// The radii of the observers a table can serve in strength `strength`: beyond the
    /// horizon sphere and the photon sphere, with a margin of 0.1% (every outgoing ray must
    /// escape), and within 10⁷ (where the shadow is still many rows wide).
    pub fn served_radii(strength: f64) -> std::ops::Range<f64> {
        (1.5 * strength).max(1.0) * 1.001..1e7
    }

    /// Whether a table can serve an observer at radius `radius` in strength `strength`.
    pub fn serves(radius: f64, strength: f64) -> bool {
        let range = Self::served_radii(strength);
        radius > range.start && radius < range.end
    }

    /// Builds the table for an observer at `radius` in strength `strength`, with orbit
    /// legs of its own. The caller checks [`RayTable::serves`].
    pub fn build(radius: f64, strength: f64) -> RayTable {
        RayTable::from_legs(radius, &OrbitLegs::new(strength))
    }

    /// Builds the table for an observer at `radius` from `legs` (rows in parallel), in the
    /// legs' gravity strength. The caller checks [`RayTable::serves`].
    pub fn from_legs(radius: f64, legs: &OrbitLegs) -> RayTable {
        let strength = legs.strength();
        let sin_critical =
            capture_impact_parameter(strength) * (1.0 - strength / radius).sqrt() / radius;
        let pi = std::f64::consts::PI;
        let critical = pi - sin_critical.min(1.0).asin();
        let side = |span: f64, sign: f64| {
            let per_knee = 1.0 / knee(span);
            let extent = mapped(span, per_knee);
            let rows = (0..ROWS_PER_SIDE)
                .into_par_iter()
                .map(|i| {
                    let w = extent * i as f64 / (ROWS_PER_SIDE - 1) as f64;
                    let psi = critical + sign * unmapped(w, per_knee);
                    legs.observer_row(1.0 / radius, psi, SAMPLES_PER_ROW)
                })
                .collect();
            Side {
                rows,
                rows_per_unit: (ROWS_PER_SIDE - 1) as f64 / extent,
                per_knee,
            }
        };
        RayTable {
            radius,
            strength,
            critical,
            escaping: side(critical - RADIAL_GAP, -1.0),
            // The captured side spans only the shadow's angular radius π - ψ_c, which is tiny
            // far from the hole: keep its radial gap small against it.
            captured: side(pi - critical - RADIAL_GAP.min(1e-4 * (pi - critical)), 1.0),
        }
    }

    /// The observer radius the table was built for.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The gravity strength the table was built for.
    pub fn strength(&self) -> f64 {
        self.strength
    }

    /// The path of the ray leaving `position` (at the table's radius) in the unit
    /// local-frame direction `local`.
    pub fn trace(&self, position: DVec3, local: DVec3) -> Path {
        let radial = position.normalize();
        self.follow(radial, &self.start(radial, local))
    }

    /// The paths of the rays leaving `position` in the unit local-frame directions
    /// `locals`, passed to `visit` in order. The same paths as [`RayTable::trace`], found
    /// in two stages over blocks of rays: first every ray's plane, row position and first
    /// disk-plane crossing, then every ray's look-ups. Each stage's rays are independent, so
    /// the processor overlaps their long chains of dependent operations (square root, atan2,
    /// log), which a single ray must wait out one after another.
    pub fn trace_each(&self, position: DVec3, locals: &[DVec3], visit: impl FnMut(&Path)) {
        let radial = position.normalize();
        in_blocks(
            locals,
            |local| self.start(radial, local),
            |start| self.follow(radial, start),
            visit,
        );
    }

    /// The plane and row position of the ray leaving in direction `local`, where the unit
    /// outward radial direction is `radial`.
    fn start(&self, radial: DVec3, local: DVec3) -> RayStart {
        let along = local.dot(radial);
        let tangential = local - along * radial;
        let sin = tangential.length();
        let across = if sin > 1e-12 {
            tangential * (1.0 / sin)
        } else {
            radial.any_orthonormal_vector()
        };
        let psi = sin.atan2(along);
        let (side, delta, captured) = if psi < self.critical {
            (&self.escaping, self.critical - psi, false)
        } else {
            (&self.captured, psi - self.critical, true)
        };
        let x = side.position(delta);
        // δ falls as ψ grows on the escaping side and rises on the captured one.
        let rows_per_psi = if captured { 1.0 } else { -1.0 } * side.density(delta);
        let base = (x as usize).min(ROWS_PER_SIDE - 2); // x ≥ 0: truncation is the floor
        let (first_crossing, towards_crossing) = first_plane_crossing(radial, across);
        RayStart {
            across,
            first_crossing,
            towards_crossing,
            captured,
            base,
            fraction: x - base as f64,
            rows_per_psi,
        }
    }

    /// The path of the ray `start`, with `radial` as in [`RayTable::start`].
    fn follow(&self, radial: DVec3, start: &RayStart) -> Path {
        let across = start.across;
        let lookup = self.lookup(start);
        let mut path = Path::new();
        let mut last_column = 0.0;
        let (first, mut outward) = (start.first_crossing, start.towards_crossing);
        // `outward` turned a quarter turn forwards in the plane.
        let mut ahead = radial.cross(across).cross(outward);
        let per_sweep = 1.0 / lookup.end_angle;
        for k in 0..MAX_CROSSINGS {
            let phi = first + k as f64 * std::f64::consts::PI;
            if phi >= lookup.end_angle {
                break;
            }
            let [u, slope, column] = lookup.at(phi * per_sweep, self.strength);
            if u * FARTHEST_CROSSING <= 1.0 {
                break;
            }
            let (direction, position) = plane_point(outward, ahead, u, slope);
            // The next crossing is half a turn further on.
            (outward, ahead) = (-outward, -ahead);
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
        let [cos_end, sin_end] = lookup.end_direction;
        let end = (cos_end * radial + sin_end * across).normalize();
        path.dust_after = lookup.end_column - last_column;
        path.end_stretch = Some(lookup.end_slope * start.rows_per_psi);
        path.ending = if lookup.captured {
            Ending::Horizon { position: end }
        } else {
            Ending::Escaped { direction: end }
        };
        path
    }

    /// The interpolated row of a ray.
    fn lookup(&self, start: &RayStart) -> Lookup<'_> {
        let side = if start.captured {
            &self.captured
        } else {
            &self.escaping
        };
        let (base, count) = (start.base, side.rows.len());
        let rows = neighbours(&side.rows, base);
        let weights = extended(base, count, catmull_rom(start.fraction));
        let slopes = extended(base, count, catmull_rom_slopes(start.fraction));
        let blend = |f: fn(&Row) -> f64| -> f64 { (0..4).map(|k| weights[k] * f(rows[k])).sum() };
        let end_angle = blend(|r| r.end_angle);
        let per_end = 1.0 / end_angle;
        Lookup {
            end_angle,
            end_slope: (0..4).map(|k| slopes[k] * rows[k].end_angle).sum(),
            end_direction: [blend(|r| r.end_direction[0]), blend(|r| r.end_direction[1])],
            end_column: blend(|r| r.end_column),
            captured: start.captured,
            rows,
            weights,
            rate_weights: std::array::from_fn(|k| weights[k] * rows[k].end_angle * per_end),
        }
    }
}

/// Rays [`RayTable::trace_each`] takes through each stage together.
const BLOCK: usize = 32;

/// The paths of the rays in the local-frame directions `locals`, passed to `visit` in
/// order, traced in blocks of [`BLOCK`] rays in two stages: `start` of every ray of a block
/// first, then `follow` of each.
fn in_blocks<S: Copy + Default>(
    locals: &[DVec3],
    start: impl Fn(DVec3) -> S,
    follow: impl Fn(&S) -> Path,
    mut visit: impl FnMut(&Path),
) {
    let mut starts = [S::default(); BLOCK];
    for block in locals.chunks(BLOCK) {
        for (slot, &local) in starts.iter_mut().zip(block) {
            *slot = start(local);
        }
        for slot in &starts[..block.len()] {
            visit(&follow(slot));
        }
    }
}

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
    /// Whether the ray lies on the captured side of the critical angle.
    captured: bool,
    /// The row before the ray's angle on its side, and its fractional distance beyond it.
    base: usize,
    fraction: f64,
    /// d(row position)/dψ at the ray.
    rows_per_psi: f64,
}

/// Four neighbouring rows and their Catmull-Rom weights.
struct Lookup<'a> {
    end_angle: f64,
    /// d(end angle)/d(row position).
    end_slope: f64,
    /// (cos, sin) of the end angle, blended (not of unit length).
    end_direction: [f64; 2],
    end_column: f64,
    captured: bool,
    rows: [&'a Row; 4],
    weights: [f64; 4],
    /// The weights of the rows' rates u' in the blended row's: w_k·L_k/L (the blend is
    /// taken at a fixed fraction of each row's sweep L_k; see the orbit legs' look-up).
    rate_weights: [f64; 4],
}

impl Lookup<'_> {
    /// (u, u', C) at fraction `t` of the sweep: in each row a cubic Hermite curve between
    /// the samples around t (the same two in every row, as all rows have the same number of
    /// samples), with the derivatives u', -u + (3/2)s u² and the stored dC/dφ; the rows
    /// blended with the Catmull-Rom weights.
    fn at(&self, t: f64, strength: f64) -> [f64; 3] {
        let last = SAMPLES_PER_ROW - 1;
        let x = t.clamp(0.0, 1.0) * last as f64;
        let j = (x as usize).min(last - 1);
        let basis = HermiteBasis::new(x - j as f64);
        let curvature = |u: f64| -u + 1.5 * strength * u * u;
        let mut out = [0.0; 3];
        for (k, row) in self.rows.iter().enumerate() {
            let (a, b) = (row.samples[j], row.samples[j + 1]);
            let h = row.end_angle * (1.0 / last as f64);
            let (weight, rate_weight) = (self.weights[k], self.rate_weights[k]);
            out[0] += weight * basis.blend(a[0], h * a[1], b[0], h * b[1]);
            out[1] +=
                rate_weight * basis.blend(a[1], h * curvature(a[0]), b[1], h * curvature(b[0]));
            out[2] += weight * basis.blend(a[2], h * a[3], b[2], h * b[3]);
        }
        out
    }
}

/// The four rows around `base`, `base + 1` (the first and last repeated past the ends of
/// the side; see [`extended`]).
fn neighbours(rows: &[Row], base: usize) -> [&Row; 4] {
    let last = rows.len() - 1;
    let row = |k: usize| &rows[(base + k).saturating_sub(1).min(last)];
    [row(0), row(1), row(2), row(3)]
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
