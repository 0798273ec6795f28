//! The integrating back-end: null geodesics as the Cartesian "magic potential" ODE
//!
//! x'' = -(3/2) s h² x / |x|⁵,  h = |x × x'| (conserved)
//!
//! (PHYSICS.md), integrated in f64 with adaptive Dormand–Prince 5(4) or classical RK4. The
//! state also carries the dust column ∫ρ dl. Disk-plane crossings and the horizon entry are
//! located inside the step by a safeguarded Newton iteration on a fresh partial step, so
//! events are as accurate as the integrator itself.

use glam::DVec3;

use super::medium::{dust_density, straight_column_to_infinity};
use super::path::{DiskCrossing, Ending, Face, Path};
use super::runge_kutta::{self, OdeState};
use crate::spacetime::HORIZON_RADIUS;

/// Rays escape once they are moving outwards beyond this radius (or beyond
/// [`ESCAPE_RADIUS_FACTOR`] times the camera's radius, whichever is larger); the remaining
/// small deflection is added analytically.
pub const ESCAPE_RADIUS_MIN: f64 = 1000.0;
/// See [`ESCAPE_RADIUS_MIN`].
pub const ESCAPE_RADIUS_FACTOR: f64 = 10.0;

/// The integration scheme and its accuracy setting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scheme {
    /// Adaptive, error-controlled Dormand–Prince 5(4). `tolerance` is the allowed local error
    /// per step, relative to the radius (positions) and the speed (velocities).
    DormandPrince { tolerance: f64 },
    /// Classical fourth-order Runge–Kutta without error control, with a step of `step`
    /// times the current radius (so steps are small near the hole and large far away).
    Rk4 { step: f64 },
}

impl Default for Scheme {
    fn default() -> Scheme {
        Scheme::DormandPrince { tolerance: 1e-7 }
    }
}

/// The integrating tracer: a scheme and a step limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Integrator {
    /// How to integrate.
    pub scheme: Scheme,
    /// Step attempts after which a ray is given up as a [`Ending::StepLimit`] fault.
    pub max_steps: u32,
}

impl Default for Integrator {
    fn default() -> Integrator {
        Integrator {
            scheme: Scheme::default(),
            max_steps: 20_000,
        }
    }
}

/// The ODE state: position, velocity (the tangent; its length is not physical) and the dust
/// column accumulated so far.
#[derive(Clone, Copy, Debug)]
pub struct State {
    /// Position x.
    pub x: DVec3,
    /// Tangent x'.
    pub v: DVec3,
    /// ∫ρ dl so far.
    pub column: f64,
}

impl OdeState for State {
    fn zero() -> State {
        State {
            x: DVec3::ZERO,
            v: DVec3::ZERO,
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
    /// The field for a ray starting with tangent `v` at `x` in spacetime strength `strength`.
    pub fn new(x: DVec3, v: DVec3, strength: f64) -> Field {
        Field {
            coefficient: 1.5 * strength * x.cross(v).length_squared(),
        }
    }

    /// d/dλ (x, v, column) = (v, -(3/2) s h² x / r⁵, ρ(r)·|v|).
    pub fn derivative(&self, s: &State) -> State {
        let r2 = s.x.length_squared();
        let r = r2.sqrt();
        State {
            x: s.v,
            v: s.x * (-self.coefficient / (r2 * r2 * r)),
            column: dust_density(r) * s.v.length(),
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

/// An event function g(state) with its derivative dg/dλ; the event happens where g = 0.
type EventFn = fn(&State) -> (f64, f64);

fn disk_plane(s: &State) -> (f64, f64) {
    (s.x.y, s.v.y)
}

fn horizon_sphere(s: &State) -> (f64, f64) {
    (
        s.x.length_squared() - HORIZON_RADIUS * HORIZON_RADIUS,
        2.0 * s.x.dot(s.v),
    )
}

/// True when y moves from one side of the plane onto (or past) the other.
fn crosses_plane(y0: f64, y1: f64) -> bool {
    (y0 > 0.0 && y1 <= 0.0) || (y0 < 0.0 && y1 >= 0.0)
}

/// The largest step allowed from `s`, as a parameter interval: a quarter of the radius when
/// moving inwards (so no step jumps past the hole or crosses the plane twice), the whole
/// radius when moving outwards, and when approaching the horizon sphere half the distance
/// to it (at least 2% of the radius), so a step cannot cut through its edge.
fn max_step(s: &State) -> f64 {
    let r = s.radius();
    let speed = s.v.length();
    if s.x.dot(s.v) > 0.0 {
        return r / speed;
    }
    let to_horizon = (0.5 * (r - HORIZON_RADIUS)).max(0.02 * r);
    (0.25 * r).min(to_horizon) / speed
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
    /// zero, given that it changes sign over the step: Newton iteration on fresh partial steps from
    /// `start`, kept inside a shrinking bracket (bisection when Newton leaves it). Returns the
    /// parameter offset of the event from `start` and the state there.
    fn locate(
        &self,
        field: &Field,
        start: &State,
        k1: &State,
        (h, end): (f64, &State),
        event: EventFn,
    ) -> (f64, State) {
        let (g_start, _) = event(start);
        let (g_end, _) = event(end);
        let (mut low, mut high) = (0.0, h);
        let mut tau = h * g_start / (g_start - g_end);
        let scale = 1e-13 * (1.0 + start.x.length_squared());
        for _ in 0..12 {
            let state = self.step(field, start, k1, tau).state;
            let (g, dg) = event(&state);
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
        let field = Field::new(origin, direction, strength);
        let escape_radius = ESCAPE_RADIUS_MIN.max(ESCAPE_RADIUS_FACTOR * origin.length());
        let mut path = Path::new();
        let mut state = State {
            x: origin,
            v: direction,
            column: 0.0,
        };
        let mut k1 = field.derivative(&state);
        let mut h = self.initial_step(&state);
        let mut column_at_last_event = 0.0;
        let mut order = 0u8;
        while path.steps < self.max_steps {
            path.steps += 1;
            let h_try = h.min(max_step(&state));
            let step = self.step(&field, &state, &k1, h_try);
            if step.error > 1.0 {
                h = self.next_step(&state, h_try, step.error);
                continue;
            }
            if !step.state.is_finite() {
                path.ending = Ending::NonFinite;
                return path;
            }
            let plane = crosses_plane(state.x.y, step.state.x.y);
            if step.state.radius() < HORIZON_RADIUS {
                let (tau_entry, entry) =
                    self.locate(&field, &state, &k1, (h_try, &step.state), horizon_sphere);
                if plane {
                    let (tau_plane, crossing) =
                        self.locate(&field, &state, &k1, (h_try, &step.state), disk_plane);
                    if tau_plane < tau_entry {
                        order = order.saturating_add(1);
                        record(&mut path, &crossing, order, &mut column_at_last_event);
                    }
                }
                path.dust_after = entry.column - column_at_last_event;
                path.ending = Ending::Horizon {
                    position: entry.x.normalize() * HORIZON_RADIUS,
                };
                return path;
            }
            if plane {
                let (_, crossing) =
                    self.locate(&field, &state, &k1, (h_try, &step.state), disk_plane);
                order = order.saturating_add(1);
                record(&mut path, &crossing, order, &mut column_at_last_event);
            }
            h = self.next_step(&step.state, h_try, step.error);
            state = step.state;
            k1 = step.derivative;
            if state.radius() > escape_radius && state.x.dot(state.v) > 0.0 {
                escape(&mut path, &state, strength, (order, column_at_last_event));
                return path;
            }
        }
        path.ending = Ending::StepLimit;
        path.dust_after = state.column - column_at_last_event;
        path
    }
}

/// Adds a located disk-plane crossing to the path.
fn record(path: &mut Path, at: &State, order: u8, column_at_last_event: &mut f64) {
    let face = if at.v.y < 0.0 {
        Face::Top
    } else {
        Face::Bottom
    };
    let recorded = path.push_crossing(DiskCrossing {
        position: DVec3::new(at.x.x, 0.0, at.x.z),
        direction: at.v.normalize(),
        face,
        order,
        dust_before: at.column - *column_at_last_event,
    });
    if recorded {
        *column_at_last_event = at.column;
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
fn escape(path: &mut Path, s: &State, strength: f64, (order, column_at_last_event): (u8, f64)) {
    let unit = s.v.normalize();
    let r = s.radius();
    let along = s.x.dot(unit);
    let offset = s.x - along * unit;
    let d = offset.length();
    let mut direction = unit;
    if d > 0.0 && strength > 0.0 {
        let c = along / r;
        let delta = strength * d * d * d * (2.0 + c) / (2.0 * r.powi(4) * (1.0 + c) * (1.0 + c));
        direction = (unit * delta.cos() - offset / d * delta.sin()).normalize();
    }
    let since_last_event = s.column - column_at_last_event;
    let tail = straight_column_to_infinity(s.x, direction);
    path.dust_after = since_last_event + tail;
    let to_plane = -s.x.y / direction.y;
    if to_plane > 0.0 {
        let at = s.x + direction * to_plane;
        let beyond = straight_column_to_infinity(at, direction);
        let recorded = path.push_crossing(DiskCrossing {
            position: DVec3::new(at.x, 0.0, at.z),
            direction,
            face: if direction.y < 0.0 {
                Face::Top
            } else {
                Face::Bottom
            },
            order: order.saturating_add(1),
            dust_before: since_last_event + tail - beyond,
        });
        if recorded {
            path.dust_after = beyond;
        }
    }
    path.ending = Ending::Escaped { direction };
}
