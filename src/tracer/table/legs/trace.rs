//! Rays traced directly on the orbit legs, for an observer at any radius, with no table of
//! the observer's own: a ray's plane and impact parameter b pick its legs, the observer is
//! located on them (where u = 1/r_o), and the disk-plane crossings and the end are read
//! off the legs from there. A ray costs a fifth more than in a table made for its radius
//! (the locating, and the end direction's sine and cosine), but nothing is made per
//! radius, which is what pays for small pictures whose camera moves, and for samples at
//! times of their own within a shutter.

use glam::DVec3;

use super::super::{first_plane_crossing, in_blocks, plane_point};
use super::{Lookup, OrbitLegs, Side};
use crate::tracer::path::{DiskCrossing, Ending, FARTHEST_CROSSING, Face, MAX_CROSSINGS, Path};

/// What the first stage of tracing finds for one ray.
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
    /// The leg before the ray's b on its side, and its fractional distance beyond it.
    base: usize,
    fraction: f64,
    /// u₀ = 1/r₀ of the observer, and the orbit's |du/dφ| there.
    u0: f64,
    slope: f64,
    /// d(leg position)/dψ at the ray.
    legs_per_psi: f64,
    /// d(leg position)/dψ divided by |u₀'| (see [`OrbitLegs::start`]).
    legs_per_slope: f64,
    /// S, the factor of u in the side's legs: b, or 1 below b_c; and dS/d(leg position).
    leg_scale: f64,
    leg_scale_per_leg: f64,
    /// Whether dΘ/dψ is worked out ([`end_stretch`]): not for outward rays within
    /// [`STRETCH_GAP`] of b_c.
    stretch_known: bool,
}

/// Newton steps that place the observer on its legs ([`Lookup::locate`]): what is left
/// after one is far below the legs' precision.
const RAY_NEWTON_STEPS: usize = 1;

/// How near b_c (in the side's y = |b − b_c|/b approximately) an outward ray's dΘ/dψ is
/// left unknown. Θ = L − χ_o there is the difference of the leg's length and the observer's
/// place, and their rates with ψ both grow as 1/y and cancel: at r = 20 the difference is
/// off by 18% at y ≈ 4·10⁻⁵ and by 0.3% at 4·10⁻⁴, at r = 3 by 0.3% at 10⁻⁴. The
/// renderer then estimates the stretch from the neighbouring samples, as for integrated
/// rays; the band is far narrower than a pixel of the small views traced on the legs.
const STRETCH_GAP: f64 = 1e-3;

impl OrbitLegs {
    /// The path of the ray leaving `position` (at a radius a ray table serves,
    /// [`super::super::RayTable::serves`]) in the unit local-frame direction `local`.
    pub fn trace(&self, position: DVec3, local: DVec3) -> Path {
        let radial = position.normalize();
        self.follow(radial, &self.start(position, local))
    }

    /// The paths of the rays leaving `position` in the unit local-frame directions
    /// `locals`, passed to `visit` in order: the same paths as [`OrbitLegs::trace`], in two
    /// stages over blocks of rays (as [`super::super::RayTable::trace_each`] does).
    pub fn trace_each(&self, position: DVec3, locals: &[DVec3], visit: impl FnMut(&Path)) {
        let radial = position.normalize();
        in_blocks(
            locals,
            |local| self.start(position, local),
            |start| self.follow(radial, start),
            visit,
        );
    }

    /// The plane, impact parameter and leg position of the ray leaving `position` in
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
        let inward = along < 0.0;
        let (x, density) = side.place(y, ratio);
        let legs_per_b = density * y_per_b;
        let base = (x as usize).min(side.rows.len() - 2); // x ≥ 0: truncation is the floor
        let (first_crossing, towards_crossing) = first_plane_crossing(radial, across);
        RayStart {
            across,
            first_crossing,
            towards_crossing,
            captured,
            inward,
            base,
            fraction: x - base as f64,
            u0,
            slope: scale * along.abs() * per_sin,
            // d(leg position)/dψ = d(leg position)/db · b cot ψ.
            legs_per_psi: legs_per_b * b * along * per_sin,
            // The factor d(leg position)/dψ / |u₀'| without cot ψ, which cancels (finite
            // also where the ray is tangential and both vanish).
            legs_per_slope: legs_per_b * b * per_scale * if inward { -1.0 } else { 1.0 },
            leg_scale: if captured { 1.0 } else { b },
            leg_scale_per_leg: if captured { 0.0 } else { 1.0 / legs_per_b },
            stretch_known: inward || y >= STRETCH_GAP,
        }
    }

    /// The side of the legs of the ray `start`.
    fn side_of(&self, start: &RayStart) -> &Side {
        if start.captured {
            &self.captured
        } else {
            &self.escaping
        }
    }

    /// The path of the ray `start`, with `radial` the unit outward radial direction.
    fn follow(&self, radial: DVec3, start: &RayStart) -> Path {
        let across = start.across;
        let lookup = Lookup::new(
            self.side_of(start),
            start.base,
            start.fraction,
            start.leg_scale,
        );
        let leg = lookup.end_angle;
        let per_leg = 1.0 / leg;
        let place = lookup.locate(
            (start.u0, start.slope),
            start.captured,
            self.strength,
            RAY_NEWTON_STEPS,
        );
        let (observer, at_observer) = (place.chi, place.legs);
        // The ray's swept angle ξ runs along the leg's signed angle χ = from + ξ: out from
        // the observer for an outward ray, in through χ = 0 for an inward one (past the
        // periapsis with |χ|, or ending on the horizon sphere at χ = 0).
        let from = if start.inward { -observer } else { observer };
        let meets_horizon = start.inward && start.captured;
        let sweep = if meets_horizon { 0.0 } else { leg } - from;
        let signed = |chi: f64, column: f64| if chi < 0.0 { -column } else { column };
        let mut last_column = signed(from, at_observer.value[2]);
        let mut path = Path::new();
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
            let column = signed(chi, column);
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
        // ∂U/∂x of U = (u·S)/S, at u = u₀.
        let u_per_leg = (at_observer.across - start.u0 * start.leg_scale_per_leg) / start.leg_scale;
        path.end_stretch = start
            .stretch_known
            .then(|| end_stretch(start, &lookup, observer, u_per_leg, meets_horizon));
        path.ending = if meets_horizon {
            Ending::Horizon { position: end }
        } else {
            Ending::Escaped { direction: end }
        };
        path
    }
}

/// dΘ/dψ of the end's swept angle Θ = χ_end − from (see [`OrbitLegs::follow`]), with the
/// observer's place χ_o = `observer` and ∂U/∂x there at fixed fraction of the leg,
/// `u_per_leg` (x the leg position). The leg's length L moves with b; χ_o, where
/// U(χ_o, b) = u₀, moves as dχ_o/dψ = (∂U/∂b)|_χ · (db/dψ)/|u₀'|, ∂U/∂b at fixed χ taken at
/// the fraction t = χ/L of the leg: (∂U/∂b)|_t + |u₀'|·χ_o·(dL/db)/L.
fn end_stretch(
    start: &RayStart,
    lookup: &Lookup<'_>,
    observer: f64,
    u_per_leg: f64,
    meets_horizon: bool,
) -> f64 {
    let (leg, leg_per_leg) = (lookup.end_angle, lookup.end_slope);
    let observer_per_psi =
        u_per_leg * start.legs_per_slope + observer * leg_per_leg / leg * start.legs_per_psi;
    let from_per_psi = if start.inward {
        -observer_per_psi
    } else {
        observer_per_psi
    };
    let to_per_psi = if meets_horizon {
        0.0
    } else {
        leg_per_leg * start.legs_per_psi
    };
    to_per_psi - from_per_psi
}
