//! Explicit Runge–Kutta steps shared by the tracer's integrators: adaptive Dormand–Prince
//! 5(4) (Dormand & Prince 1980) and classical RK4, generic over the ODE's state.

/// A state vector of an ODE: something that can be combined linearly.
pub trait OdeState: Copy {
    /// The zero vector.
    fn zero() -> Self;
    /// self + h·Σ cᵢ·kᵢ
    #[must_use]
    fn plus(&self, h: f64, terms: &[(f64, &Self)]) -> Self;
}

/// The result of one step.
pub struct Step<S> {
    /// The state after the step (fifth order for Dormand–Prince).
    pub state: S,
    /// The derivative at the new state (reused as the next step's first stage).
    pub derivative: S,
    /// Dormand–Prince: the embedded estimate of the local error (fifth minus fourth order);
    /// RK4: zero.
    pub error: S,
}

const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Fifth- minus fourth-order weights: the embedded error estimate.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// One Dormand–Prince 5(4) step of size `h` from `y`, whose derivative is `k1`.
pub fn dormand_prince<S: OdeState>(f: impl Fn(&S) -> S, y: &S, k1: &S, h: f64) -> Step<S> {
    let k2 = f(&y.plus(h, &[(A21, k1)]));
    let k3 = f(&y.plus(h, &[(A31, k1), (A32, &k2)]));
    let k4 = f(&y.plus(h, &[(A41, k1), (A42, &k2), (A43, &k3)]));
    let k5 = f(&y.plus(h, &[(A51, k1), (A52, &k2), (A53, &k3), (A54, &k4)]));
    let k6 = f(&y.plus(
        h,
        &[(A61, k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
    ));
    let state = y.plus(h, &[(B1, k1), (B3, &k3), (B4, &k4), (B5, &k5), (B6, &k6)]);
    let k7 = f(&state);
    let error = S::zero().plus(
        h,
        &[
            (E1, k1),
            (E3, &k3),
            (E4, &k4),
            (E5, &k5),
            (E6, &k6),
            (E7, &k7),
        ],
    );
    Step {
        state,
        derivative: k7,
        error,
    }
}

/// One classical fourth-order Runge–Kutta step of size `h` from `y`, whose derivative is `k1`.
pub fn runge_kutta4<S: OdeState>(f: impl Fn(&S) -> S, y: &S, k1: &S, h: f64) -> Step<S> {
    let k2 = f(&y.plus(h, &[(0.5, k1)]));
    let k3 = f(&y.plus(h, &[(0.5, &k2)]));
    let k4 = f(&y.plus(h, &[(1.0, &k3)]));
    let state = y.plus(
        h,
        &[
            (1.0 / 6.0, k1),
            (1.0 / 3.0, &k2),
            (1.0 / 3.0, &k3),
            (1.0 / 6.0, &k4),
        ],
    );
    Step {
        derivative: f(&state),
        state,
        error: S::zero(),
    }
}

impl<const N: usize> OdeState for [f64; N] {
    fn zero() -> Self {
        [0.0; N]
    }

    fn plus(&self, h: f64, terms: &[(f64, &Self)]) -> Self {
        let mut out = *self;
        for &(c, k) in terms {
            for (o, v) in out.iter_mut().zip(k) {
                *o += h * c * v;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = y from y(0) = 1: both schemes approach e with their orders.
    #[test]
    fn exponential_growth_converges_at_fifth_and_fourth_order() {
        let f = |y: &[f64; 1]| *y;
        let solve = |steps: u32, dp: bool| {
            let h = 1.0 / f64::from(steps);
            let mut y = [1.0];
            for _ in 0..steps {
                let k1 = f(&y);
                y = if dp {
                    dormand_prince(f, &y, &k1, h).state
                } else {
                    runge_kutta4(f, &y, &k1, h).state
                };
            }
            (y[0] - std::f64::consts::E).abs()
        };
        let dp_ratio = solve(10, true) / solve(20, true);
        let rk_ratio = solve(10, false) / solve(20, false);
        assert!(dp_ratio > 28.0 && dp_ratio < 40.0, "{dp_ratio}");
        assert!(rk_ratio > 14.0 && rk_ratio < 20.0, "{rk_ratio}");
    }
}
