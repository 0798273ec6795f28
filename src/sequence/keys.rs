//! Keyframe tracks: values at key frames, interpolated in between.
//!
//! Each key says how to go on to the next key: hold (step), straight (linear), or smooth
//! (a monotone cubic Hermite spline), with optional easing of the segment. Smooth uses
//! Fritsch–Butland tangents: the curve is continuous in value and velocity (C¹) and never
//! overshoots the keys, so a path between two keys outside the horizon does not swing
//! through the hole. Values are tuples of components interpolated independently; callers
//! choose the space (e.g. log field of view, spherical coordinates).

use serde::Deserialize;

/// How a track moves from one key to the next.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum Interpolation {
    /// Hold the key's value until the next key.
    Step,
    /// A straight line to the next key.
    Linear,
    /// A monotone cubic Hermite curve through the keys (C¹, no overshoot).
    #[default]
    Smooth,
}

/// Easing of a segment's timing.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum Ease {
    /// Uniform timing.
    #[default]
    None,
    /// Start slowly: s².
    In,
    /// End slowly: 1 - (1 - s)².
    Out,
    /// Start and end slowly: 3s² - 2s³.
    InOut,
}

impl Ease {
    /// The eased segment parameter for `s` in [0, 1].
    pub fn apply(self, s: f64) -> f64 {
        match self {
            Ease::None => s,
            Ease::In => s * s,
            Ease::Out => 1.0 - (1.0 - s) * (1.0 - s),
            Ease::InOut => s * s * (3.0 - 2.0 * s),
        }
    }
}

/// One key of a track with `N` components.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Key<const N: usize> {
    /// Frame number (may be fractional when given in seconds).
    pub frame: f64,
    /// The value.
    pub value: [f64; N],
    /// How to move on to the next key.
    pub interpolation: Interpolation,
    /// Timing of the segment to the next key.
    pub ease: Ease,
}

/// Keys sorted by frame. Before the first key the track holds its first value, after the
/// last key its last value.
#[derive(Clone, Debug, PartialEq)]
pub struct Track<const N: usize> {
    keys: Vec<Key<N>>,
}

impl<const N: usize> Track<N> {
    /// A track through `keys`, which must be non-empty and have strictly increasing frames
    /// (the caller validates, naming the keys).
    pub fn new(keys: Vec<Key<N>>) -> Track<N> {
        debug_assert!(!keys.is_empty());
        debug_assert!(keys.windows(2).all(|w| w[0].frame < w[1].frame));
        Track { keys }
    }

    /// The keys.
    pub fn keys(&self) -> &[Key<N>] {
        &self.keys
    }

    /// The value at `frame`.
    pub fn at(&self, frame: f64) -> [f64; N] {
        let keys = &self.keys;
        let last = keys.len() - 1;
        if frame <= keys[0].frame {
            return keys[0].value;
        }
        if frame >= keys[last].frame {
            return keys[last].value;
        }
        let i = keys.partition_point(|k| k.frame <= frame) - 1;
        let (a, b) = (&keys[i], &keys[i + 1]);
        let span = b.frame - a.frame;
        let s = a.ease.apply((frame - a.frame) / span);
        match a.interpolation {
            Interpolation::Step => a.value,
            Interpolation::Linear => {
                std::array::from_fn(|c| a.value[c] + s * (b.value[c] - a.value[c]))
            }
            Interpolation::Smooth => std::array::from_fn(|c| {
                let (m0, m1) = (self.tangent(i, c), self.tangent(i + 1, c));
                hermite(a.value[c], b.value[c], m0 * span, m1 * span, s)
            }),
        }
    }

    /// Slope of component `c` on the segment from key `i` to key `i + 1`.
    fn secant(&self, i: usize, c: usize) -> f64 {
        let (a, b) = (&self.keys[i], &self.keys[i + 1]);
        (b.value[c] - a.value[c]) / (b.frame - a.frame)
    }

    /// Fritsch–Butland tangent of component `c` at key `i`: zero at local extrema, a
    /// weighted harmonic mean of the neighbouring secants elsewhere, one-sided at the ends.
    fn tangent(&self, i: usize, c: usize) -> f64 {
        let last = self.keys.len() - 1;
        if last == 0 {
            return 0.0;
        }
        if i == 0 {
            return self.secant(0, c);
        }
        if i == last {
            return self.secant(last - 1, c);
        }
        let (before, after) = (self.secant(i - 1, c), self.secant(i, c));
        if before * after <= 0.0 {
            return 0.0;
        }
        let h0 = self.keys[i].frame - self.keys[i - 1].frame;
        let h1 = self.keys[i + 1].frame - self.keys[i].frame;
        let (w0, w1) = (2.0 * h1 + h0, h1 + 2.0 * h0);
        (w0 + w1) / (w0 / before + w1 / after)
    }
}

/// The cubic Hermite basis: value at s ∈ [0, 1] between p0 and p1 with end derivatives
/// (with respect to s) m0 and m1.
fn hermite(p0: f64, p1: f64, m0: f64, m1: f64, s: f64) -> f64 {
    let s2 = s * s;
    let s3 = s2 * s;
    (2.0 * s3 - 3.0 * s2 + 1.0) * p0
        + (s3 - 2.0 * s2 + s) * m0
        + (-2.0 * s3 + 3.0 * s2) * p1
        + (s3 - s2) * m1
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(frame: f64, value: f64, interpolation: Interpolation) -> Key<1> {
        Key {
            frame,
            value: [value],
            interpolation,
            ease: Ease::None,
        }
    }

    fn track(points: &[(f64, f64)], interpolation: Interpolation) -> Track<1> {
        Track::new(
            points
                .iter()
                .map(|&(f, v)| key(f, v, interpolation))
                .collect(),
        )
    }

    #[test]
    fn keys_are_hit_exactly_and_ends_hold() {
        for mode in [
            Interpolation::Step,
            Interpolation::Linear,
            Interpolation::Smooth,
        ] {
            let t = track(&[(0.0, 1.0), (10.0, 5.0), (25.0, -2.0), (30.0, 0.5)], mode);
            for k in t.keys() {
                assert_eq!(t.at(k.frame), k.value);
            }
            assert_eq!(t.at(-5.0), [1.0]);
            assert_eq!(t.at(99.0), [0.5]);
        }
    }

    #[test]
    fn step_holds_until_the_next_key() {
        let t = track(&[(0.0, 1.0), (10.0, 5.0)], Interpolation::Step);
        assert_eq!(t.at(9.999), [1.0]);
        assert_eq!(t.at(10.0), [5.0]);
    }

    #[test]
    fn linear_is_a_straight_line_and_easing_changes_only_timing() {
        let t = track(&[(0.0, 0.0), (10.0, 5.0)], Interpolation::Linear);
        assert!((t.at(2.5)[0] - 1.25).abs() < 1e-12);
        let mut eased = t.clone();
        eased.keys[0].ease = Ease::InOut;
        assert!((eased.at(5.0)[0] - 2.5).abs() < 1e-12);
        assert!(eased.at(1.0)[0] < t.at(1.0)[0]);
    }

    #[test]
    fn smooth_is_continuous_in_value_and_velocity() {
        let t = track(
            &[
                (0.0, 0.0),
                (7.0, 3.0),
                (12.0, 4.0),
                (20.0, 10.0),
                (31.0, 11.0),
            ],
            Interpolation::Smooth,
        );
        let h = 1e-6;
        for k in &t.keys()[1..4] {
            let f = k.frame;
            let left = (t.at(f)[0] - t.at(f - h)[0]) / h;
            let right = (t.at(f + h)[0] - t.at(f)[0]) / h;
            assert!((t.at(f - h)[0] - t.at(f + h)[0]).abs() < 1e-4);
            assert!(
                (left - right).abs() < 1e-4 * (1.0 + left.abs()),
                "{left} vs {right} at {f}"
            );
        }
    }

    #[test]
    fn smooth_never_overshoots_the_keys() {
        let t = track(
            &[
                (0.0, 10.0),
                (1.0, 10.0),
                (2.0, 2.0),
                (10.0, 1.5),
                (11.0, 20.0),
            ],
            Interpolation::Smooth,
        );
        for i in 0..=1100 {
            let f = f64::from(i) * 0.01;
            let k = t.keys().partition_point(|k| k.frame <= f).clamp(1, 4);
            let (a, b) = (t.keys()[k - 1].value[0], t.keys()[k].value[0]);
            let v = t.at(f)[0];
            assert!(v >= a.min(b) - 1e-9 && v <= a.max(b) + 1e-9, "{v} at {f}");
        }
    }

    #[test]
    fn easing_curves_start_at_zero_and_end_at_one() {
        for ease in [Ease::None, Ease::In, Ease::Out, Ease::InOut] {
            assert_eq!(ease.apply(0.0), 0.0);
            assert_eq!(ease.apply(1.0), 1.0);
        }
    }
}
