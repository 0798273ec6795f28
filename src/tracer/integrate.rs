//! The integrating back-end: null geodesics as the Cartesian "magic potential" ODE
//!
//! x'' = -(3/2) s h² x / |x|⁵,  h = |x × x'| (conserved)
//!
//! This is the Schwarzschild photon orbit equation, with u = 1/r and φ the angle in the
//! ray's plane, in units where the hole's r_s is the gravity strength s:
//!
//! d²u/dφ² + u = (3/2) s u²
//!
//! the φ-derivative of its first integral (du/dφ)² + u²(1 − s u) = 1/b², b the impact
//! parameter (with the mass M = s/2: Misner, Thorne & Wheeler, *Gravitation* (1973), §25.6;
//! Chandrasekhar, *The Mathematical Theory of Black Holes* (1983), §20). Read as the Binet
//! equation of a Newtonian orbit, it is the path of a particle in the central acceleration
//! above, h being its conserved angular momentum per mass: the form used by the original
//! Python tracer, starless by Riccardo Antonelli (<https://github.com/rantonels/starless>),
//! and explained in its write-up "How to draw a black hole". The parameter along the path
//! is not time; only the path's shape is physical.
//!
//! It is integrated in f64 with adaptive Dormand–Prince 5(4) or classical RK4. The
//! force is central, so each ray stays in the plane through the hole spanned by its start
//! and its tangent; the ODE is integrated in that plane's coordinates (4 components instead
//! of 6) and events are mapped back to space. The state also carries the dust column
//! ∫ρ dl. Disk-plane crossings and the horizon entry are located inside the step by a
//! safeguarded Newton iteration on a fresh partial step, so events are as accurate as the
//! integrator itself.

use crate::rules::{Checked, in_range, require};
use glam::{DVec2, DVec3};
use serde::Deserialize;

use super::medium::{dust_fade, straight_column_to_infinity};
use super::path::{DiskCrossing, Ending, FARTHEST_CROSSING, Face, Path};
use super::runge_kutta::{self, OdeState};
use crate::spacetime::HORIZON_RADIUS;

/// Rays escape once they are moving outwards beyond this radius (or beyond
/// [`ESCAPE_RADIUS_FACTOR`] times the camera's radius, whichever is larger); the remaining
/// small deflection is added analytically.
pub const ESCAPE_RADIUS_MIN: f64 = 200.0;
/// See [`ESCAPE_RADIUS_MIN`].
pub const ESCAPE_RADIUS_FACTOR: f64 = 5.0;

/// The integration scheme and its accuracy setting (the RON field `integrator.scheme`).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum Scheme {
    /// Adaptive, error-controlled Dormand–Prince 5(4).
    DormandPrince {
        /// The allowed local error per step, relative to the radius (positions) and the
        /// speed (velocities).
        #[serde(default = "default_tolerance")]
        tolerance: f64,
    },
    /// Classical fourth-order Runge–Kutta without error control (steps are small near the
    /// hole and large far away).
    Rk4 {
        /// The step as a fraction of the current radius.
        #[serde(default = "default_rk4_step")]
        step: f64,
    },
}

fn default_tolerance() -> f64 {
    1e-7
}

fn default_rk4_step() -> f64 {
    0.02
}

impl Default for Scheme {
    fn default() -> Scheme {
        Scheme::DormandPrince {
            tolerance: default_tolerance(),
        }
    }
}

/// The integrating tracer: a scheme and a step limit (the RON field `integrator`), built by
/// [`Integrator::new`], which checks their rules.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Integrator {
    scheme: Scheme,
    max_steps: u32,
}

impl Integrator {
    /// Integration by `scheme` (a Dormand–Prince tolerance from 1e-14 to 1e-2, or an RK4
    /// step from 1e-5 to 0.5 of the radius), giving a ray up as a [`Ending::StepLimit`]
    /// fault after `max_steps` step attempts (at least 1).
    pub fn new(scheme: Scheme, max_steps: u32) -> Checked<Integrator> {
        require(
            max_steps >= 1,
            "max_steps",
            format_args!("must be at least 1, got {max_steps}"),
        )?;
        match scheme {
            Scheme::DormandPrince { tolerance } => {
                in_range(tolerance, (1e-14, 1e-2), "scheme.tolerance")?;
            }
            Scheme::Rk4 { step } => in_range(step, (1e-5, 0.5), "scheme.step")?,
        }
        Ok(Integrator { scheme, max_steps })
    }

    /// How to integrate.
    pub fn scheme(&self) -> Scheme {
        self.scheme
    }

    /// Step attempts after which a ray is given up.
    pub fn max_steps(&self) -> u32 {
        self.max_steps
    }
}

impl Default for Integrator {
    fn default() -> Integrator {
        Integrator {
            scheme: Scheme::default(),
            max_steps: 20_000,
        }
    }
}

/// The plane a ray moves in: orthonormal axes through the hole, the first towards the ray's
/// start, the second along the tangential part of its direction.
#[derive(Clone, Copy, Debug)]
struct Plane {
    e1: DVec3,
    e2: DVec3,
}

impl Plane {
    fn new(origin: DVec3, direction: DVec3) -> Plane {
        let e1 = origin.normalize();
        // Through the plane's normal rather than by subtracting the radial part of the
        // direction: for a far start that subtraction cancels almost all digits, and the
        // angular momentum r·(v·e2) would lose them.
        let e2 = match origin.cross(direction).try_normalize() {
            Some(normal) => normal.cross(e1),
            None => e1.any_orthonormal_vector(),
        };
        Plane { e1, e2 }
    }

    /// Plane coordinates of a vector lying in the plane.
    fn coordinates(&self, v: DVec3) -> DVec2 {
        DVec2::new(v.dot(self.e1), v.dot(self.e2))
    }

    /// The point (or vector) with plane coordinates `p`.
    fn space(&self, p: DVec2) -> DVec3 {
        p.x * self.e1 + p.y * self.e2
    }

    /// The space y component as a linear function of plane coordinates: y = height·p.
    fn height(&self) -> DVec2 {
        DVec2::new(self.e1.y, self.e2.y)
    }
}

/// The ODE state in the ray's plane: position, velocity (the tangent; its length is not
/// physical) and the dust column accumulated so far.
#[derive(Clone, Copy, Debug)]
pub struct State {
    /// Position x.
    pub x: DVec2,
    /// Tangent x'.
    pub v: DVec2,
    /// ∫ρ dl so far.
    pub column: f64,
}

impl OdeState for State {
    fn zero() -> State {
        State {
            x: DVec2::ZERO,
            v: DVec2::ZERO,
            column: 0.0,
        }
    }

    fn plus(&self, h: f64, terms: &[(f64, &State)]) -> State {
        let mut out = *self;
        for &(c, k) in terms {
            out.x += (h * c) * k.x;
            out.v += (h * c) * k.v;
            out.column += h * c * k.column;
        }
        out
    }
}

impl State {
    fn radius(&self) -> f64 {
        self.x.length()
    }

    fn is_finite(&self) -> bool {
        self.x.is_finite() && self.v.is_finite()
    }
}

/// The right-hand side of the ODE for one ray.
#[derive(Clone, Copy, Debug)]
pub struct Field {
    /// (3/2)·s·h²
    coefficient: f64,
}

impl Field {
    /// The field for a ray with plane coordinates `x`, tangent `v` in strength `strength`.
    fn new(x: DVec2, v: DVec2, strength: f64) -> Field {
        let h = x.perp_dot(v);
        Field {
            coefficient: 1.5 * strength * h * h,
        }
    }

    /// d/dλ (x, v, column) = (v, -(3/2) s h² x / r⁵, ρ(r)·|v|), ρ = S(r)/r².
    fn derivative(&self, s: &State) -> State {
        let r2 = s.x.length_squared();
        let r = r2.sqrt();
        let inverse_r2 = 1.0 / r2;
        let inverse_r5 = inverse_r2 * inverse_r2 * (r * inverse_r2);
        State {
            x: s.v,
            v: s.x * (-self.coefficient * inverse_r5),
            column: dust_fade(r) * inverse_r2 * s.v.length(),
        }
    }
}

/// Dust columns are kept to the tolerance relative to the column so far plus this much.
const COLUMN_SCALE: f64 = 1e-2;

/// One step of a scheme with its error norm (≤ 1 meets the tolerance; 0 for RK4).
struct Step {
    state: State,
    derivative: State,
    error: f64,
}

fn dormand_prince(field: &Field, y: &State, k1: &State, h: f64, tolerance: f64) -> Step {
    let step = runge_kutta::dormand_prince(|s| field.derivative(s), y, k1, h);
    let e = step.error;
    let position_error = e.x.length_squared() / y.x.length_squared();
    let velocity_error = e.v.length_squared() / y.v.length_squared();
    let column_error = (e.column / (y.column + COLUMN_SCALE)).powi(2);
    Step {
        state: step.state,
        derivative: step.derivative,
        error: position_error.max(velocity_error).max(column_error).sqrt() / tolerance,
    }
}

fn runge_kutta4(field: &Field, y: &State, k1: &State, h: f64) -> Step {
    let step = runge_kutta::runge_kutta4(|s| field.derivative(s), y, k1, h);
    Step {
        state: step.state,
        derivative: step.derivative,
        error: 0.0,
    }
}

/// Where an event happens: g(state) = 0, with g's derivative dg/dλ.
#[derive(Clone, Copy, Debug)]
enum Event {
    /// The disk plane y = height·x = 0.
    DiskPlane(DVec2),
    /// The horizon sphere |x| = 1.
    Horizon,
}

impl Event {
    fn at(&self, s: &State) -> (f64, f64) {
        match *self {
            Event::DiskPlane(height) => (height.dot(s.x), height.dot(s.v)),
            Event::Horizon => (
                s.x.length_squared() - HORIZON_RADIUS * HORIZON_RADIUS,
                2.0 * s.x.dot(s.v),
            ),
        }
    }
}

/// True when y moves from one side of the plane onto (or past) the other.
fn crosses_plane(y0: f64, y1: f64) -> bool {
    (y0 > 0.0 && y1 <= 0.0) || (y0 < 0.0 && y1 >= 0.0)
}

/// The largest step allowed from `s`, as a parameter interval: a quarter of the radius when
/// moving inwards (so no step jumps past the hole or crosses the plane twice), the whole
/// radius when moving outwards, and when approaching the horizon sphere half the distance
/// to it (at least 0.5% of the radius), so a step cannot cut through its edge by more than
/// a few millionths of r.
fn max_step(s: &State) -> f64 {
    let r = s.radius();
    let speed = s.v.length();
    if s.x.dot(s.v) > 0.0 {
        return r / speed;
    }
    let to_horizon = (0.5 * (r - HORIZON_RADIUS)).max(0.005 * r);
    (0.25 * r).min(to_horizon) / speed
}

/// A ray being traced: its plane, its field, and the path so far.
struct Ray {
    plane: Plane,
    path: Path,
    column_at_last_event: f64,
    order: u8,
}

impl Ray {
    /// Adds a located disk-plane crossing to the path.
    fn record(&mut self, at: &State) {
        let position = self.plane.space(at.x);
        let direction = self.plane.space(at.v).normalize();
        self.order = self.order.saturating_add(1);
        let recorded = self.path.push_crossing(DiskCrossing {
            position: DVec3::new(position.x, 0.0, position.z),
            direction,
            face: face(direction),
            order: self.order,
            dust_before: at.column - self.column_at_last_event,
        });
        if recorded {
            self.column_at_last_event = at.column;
        }
    }
}

/// The face a ray travelling along `direction` sees.
fn face(direction: DVec3) -> Face {
    if direction.y < 0.0 {
        Face::Top
    } else {
        Face::Bottom
    }
}

impl Integrator {
    /// One step of the configured scheme.
    fn step(&self, field: &Field, y: &State, k1: &State, h: f64) -> Step {
        match self.scheme {
            Scheme::DormandPrince { tolerance } => dormand_prince(field, y, k1, h, tolerance),
            Scheme::Rk4 { .. } => runge_kutta4(field, y, k1, h),
        }
    }

    /// The step to try first from `s`.
    fn initial_step(&self, s: &State) -> f64 {
        let r_over_speed = s.radius() / s.v.length();
        match self.scheme {
            Scheme::DormandPrince { .. } => 0.05 * r_over_speed,
            Scheme::Rk4 { step } => step * r_over_speed,
        }
    }

    /// The step to try after a step of size `h` with error norm `error`.
    fn next_step(&self, s: &State, h: f64, error: f64) -> f64 {
        match self.scheme {
            Scheme::DormandPrince { .. } => {
                // The classic controller uses error^(-1/5); error^(-1/4) (two square roots)
                // is much cheaper and only slightly more cautious when steps grow.
                let factor = if error > 0.0 {
                    0.9 / error.sqrt().sqrt()
                } else {
                    5.0
                };
                h * factor.clamp(0.2, 5.0)
            }
            Scheme::Rk4 { step } => step * s.radius() / s.v.length(),
        }
    }

    /// Finds the state inside the step of size `h` from `start` to `end` where `event` is
    /// zero, given that it changes sign over the step: Newton iteration on fresh partial
    /// steps from `start`, kept inside a shrinking bracket (bisection when Newton leaves it).
    /// Returns the parameter offset of the event from `start` and the state there.
    fn locate(
        &self,
        field: &Field,
        (start, k1): (&State, &State),
        (h, end): (f64, &State),
        event: Event,
    ) -> (f64, State) {
        let (g_start, _) = event.at(start);
        let (g_end, _) = event.at(end);
        let (mut low, mut high) = (0.0, h);
        let mut tau = h * g_start / (g_start - g_end);
        let scale = 1e-13 * (1.0 + start.x.length_squared());
        for _ in 0..12 {
            let state = self.step(field, start, k1, tau).state;
            let (g, dg) = event.at(&state);
            if g.abs() <= scale {
                return (tau, state);
            }
            if (g > 0.0) == (g_start > 0.0) {
                low = tau;
            } else {
                high = tau;
            }
            let newton = tau - g / dg;
            tau = if newton > low && newton < high {
                newton
            } else {
                0.5 * (low + high)
            };
        }
        (tau, self.step(field, start, k1, tau).state)
    }

    /// Traces the ray starting at `origin` with Cartesian tangent `direction` (see
    /// [`crate::spacetime::coordinate_direction`]) in spacetime strength `strength`.
    pub fn trace(&self, origin: DVec3, direction: DVec3, strength: f64) -> Path {
        let plane = Plane::new(origin, direction);
        let mut state = State {
            // Exactly (r, 0): e1 is along the origin. Rounding here would put a camera in
            // the disk plane a hair off it, and half its rays would cross it at once.
            x: DVec2::new(origin.length(), 0.0),
            v: plane.coordinates(direction),
            column: 0.0,
        };
        let field = Field::new(state.x, state.v, strength);
        let mut ray = Ray {
            plane,
            path: Path::new(),
            column_at_last_event: 0.0,
            order: 0,
        };
        let disk = Event::DiskPlane(plane.height());
        let escape_radius = ESCAPE_RADIUS_MIN.max(ESCAPE_RADIUS_FACTOR * origin.length());
        let mut k1 = field.derivative(&state);
        let mut h = self.initial_step(&state);
        while ray.path.steps < self.max_steps {
            ray.path.steps += 1;
            let h_try = h.min(max_step(&state));
            let step = self.step(&field, &state, &k1, h_try);
            if step.error > 1.0 {
                h = self.next_step(&state, h_try, step.error);
                continue;
            }
            if !step.state.is_finite() {
                ray.path.ending = Ending::NonFinite;
                return ray.path;
            }
            let span = (h_try, &step.state);
            let plane_crossed = crosses_plane(disk.at(&state).0, disk.at(&step.state).0);
            if step.state.x.length_squared() < HORIZON_RADIUS * HORIZON_RADIUS {
                let (tau_entry, entry) = self.locate(&field, (&state, &k1), span, Event::Horizon);
                if plane_crossed {
                    let (tau_plane, crossing) = self.locate(&field, (&state, &k1), span, disk);
                    if tau_plane < tau_entry {
                        ray.record(&crossing);
                    }
                }
                ray.path.dust_after = entry.column - ray.column_at_last_event;
                ray.path.ending = Ending::Horizon {
                    position: plane.space(entry.x).normalize() * HORIZON_RADIUS,
                };
                return ray.path;
            }
            if plane_crossed {
                let (_, crossing) = self.locate(&field, (&state, &k1), span, disk);
                ray.record(&crossing);
            }
            h = self.next_step(&step.state, h_try, step.error);
            state = step.state;
            k1 = step.derivative;
            if state.x.length_squared() > escape_radius * escape_radius
                && state.x.dot(state.v) > 0.0
            {
                escape(&mut ray, &state, strength);
                return ray.path;
            }
        }
        ray.path.ending = Ending::StepLimit;
        ray.path.dust_after = state.column - ray.column_at_last_event;
        ray.path
    }
}

/// Ends an outgoing ray far from the hole: its direction at infinity is its current one
/// bent by the remaining deflection, which a first-order (Born) integral of the force along
/// the straight continuation gives in closed form:
///
/// δ = s d³ (2 + c) / (2 r⁴ (1 + c)²),  d = |x × v̂|, c = x·v̂ / r,
///
/// towards the hole. A last crossing of the disk plane on the straight way out, and the dust
/// column to infinity, are added the same way.
fn escape(ray: &mut Ray, s: &State, strength: f64) {
    let (x, unit) = (ray.plane.space(s.x), ray.plane.space(s.v).normalize());
    let r = x.length();
    let along = x.dot(unit);
    let offset = x - along * unit;
    let d = offset.length();
    let mut direction = unit;
    if d > 0.0 && strength > 0.0 {
        let c = along / r;
        let delta = strength * d * d * d * (2.0 + c) / (2.0 * r.powi(4) * (1.0 + c) * (1.0 + c));
        direction = (unit * delta.cos() - offset / d * delta.sin()).normalize();
    }
    let since_last_event = s.column - ray.column_at_last_event;
    let tail = straight_column_to_infinity(x, direction);
    ray.path.dust_after = since_last_event + tail;
    let to_plane = -x.y / direction.y;
    let at = x + direction * to_plane;
    if to_plane > 0.0 && at.length() < FARTHEST_CROSSING {
        let beyond = straight_column_to_infinity(at, direction);
        let recorded = ray.path.push_crossing(DiskCrossing {
            position: DVec3::new(at.x, 0.0, at.z),
            direction,
            face: face(direction),
            order: ray.order.saturating_add(1),
            dust_before: since_last_event + tail - beyond,
        });
        if recorded {
            ray.path.dust_after = beyond;
        }
    }
    ray.path.ending = Ending::Escaped { direction };
}
