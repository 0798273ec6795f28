//! More time samples where the picture moves. A motion-blurred frame's strata each see a
//! pixel once, so a pixel a sharp edge sweeps across takes one of only strata + 1 values,
//! and a wide blur shows them as steps. While the strata are rendered each pixel's range of
//! luminance over them is kept ([`Spread`]); a pixel whose range exceeds [`MOVING`] of its
//! middle then gets [`EXTRA_PER_STRATUM`] times as many time samples again ([`Rounds`]).
//! They are traced in rounds, one per equal part of the open shutter: in each, every
//! moving pixel is seen once, at an instant of that part chosen by a hash (as in a
//! stratum), with one ray at a place in its cell that the round's pixels share (so that
//! neighbouring moving pixels give each other's footprints, as in any render). The pixel's
//! value is the mean of all its time samples. A still scene has no spread and gets none.

use glam::DVec2;

use super::Instants;
use super::film::{Beauty, Blend, Film, PixelData, PixelValue};
use crate::color::srgb::luminance;
/// The spread of a pixel's luminance over the strata, as a fraction of its middle, above
/// which it gets more time samples.
const MOVING: f32 = 0.5;

/// Linear luminance added to a pixel's middle before comparing its spread with [`MOVING`],
/// so that changes among near-black values, which no display shows, add nothing.
const DARK: f32 = 2e-3;

/// Extra time samples a moving pixel gets, per stratum of the frame.
const EXTRA_PER_STRATUM: u32 = 3;

/// The range of a pixel's linear luminance over the strata rendered so far, in 4 bytes:
/// each end the high half of its `f32` (8 bits of mantissa, a relative step of 0.4%, far
/// finer than [`MOVING`]), whose order is the values' for values not below 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Spread {
    low: u16,
    high: u16,
}

impl Default for Spread {
    /// The range of no values.
    fn default() -> Spread {
        Spread {
            low: u16::MAX,
            high: 0,
        }
    }
}

impl Spread {
    /// Widens the range to hold the luminance of `beauty` (negative or NaN counted as 0).
    pub(crate) fn add(&mut self, beauty: &Beauty) {
        let level = luminance(beauty.rgb).max(0.0);
        let half = (level.to_bits() >> 16) as u16;
        self.low = self.low.min(half);
        self.high = self.high.max(half);
    }

    /// Whether the range exceeds [`MOVING`] of its middle (plus [`DARK`]).
    fn moves(&self) -> bool {
        if self.low > self.high {
            return false;
        }
        let value = |half: u16| f32::from_bits(u32::from(half) << 16);
        let (low, high) = (value(self.low), value(self.high));
        high - low > MOVING * (0.5 * (low + high) + DARK)
    }
}

/// The extra time samples (one ray each) a moving pixel of a frame with `strata` time
/// samples per pixel gets.
pub(crate) fn extra_time_samples(strata: u32) -> u32 {
    strata * EXTRA_PER_STRATUM
}

/// The rounds of extra time samples of a blurred frame.
pub(super) struct Rounds {
    frame: u32,
    strata: u32,
    /// The instants of the open shutter, a whole number per round.
    instants: usize,
}

/// One round: which of the shutter's instants it sees, how its pixels pick among them,
/// and where in its cell each pixel's ray lies.
pub(super) struct Round {
    pub range: std::ops::Range<usize>,
    pub instants: Instants,
    pub offset: DVec2,
}

impl Rounds {
    /// The rounds of frame `frame`, blurred with `strata` time samples per pixel over
    /// `instants` instants (a multiple of the rounds: [`crate::sequence::MotionBlur`]).
    pub(super) fn new(frame: u32, strata: u32, instants: usize) -> Rounds {
        Rounds {
            frame,
            strata,
            instants,
        }
    }

    /// How many there are: [`EXTRA_PER_STRATUM`] per stratum.
    pub(super) fn count(&self) -> u32 {
        extra_time_samples(self.strata)
    }

    /// The pixels of `spread` (one per pixel of a view, over the strata) that move, if any.
    pub(super) fn moving(spread: &[Spread]) -> Option<Vec<bool>> {
        let moving: Vec<bool> = spread.iter().map(Spread::moves).collect();
        moving.contains(&true).then_some(moving)
    }

    /// Weighs the `moving` pixels of `film` (the mean of the strata) as the strata's share
    /// of all their time samples, before the rounds are added with [`Rounds::weight`].
    pub(super) fn weigh_strata(&self, film: &mut Film, moving: &[bool]) {
        let keep = Blend::Scale(self.strata as f32 / self.all());
        for index in (0..moving.len()).filter(|&i| moving[i]) {
            let passes = film.passes.get_mut(index);
            let beauty = &mut film.beauty[index];
            keep.put(&PixelValue::default(), PixelData::default(), beauty, passes);
        }
    }

    /// The weight each round's sample of a moving pixel is added with.
    pub(super) fn weight(&self) -> f32 {
        1.0 / self.all()
    }

    /// Every time sample of a moving pixel: the strata's and the rounds'.
    fn all(&self) -> f32 {
        (self.strata + self.count()) as f32
    }

    /// Round `round`: the `round`-th equal part of the instants, its pixels' picks hashed
    /// as a stratum's (numbered after the strata), its place in the cell from a
    /// low-discrepancy sequence ([`round_offset`]).
    pub(super) fn round(&self, round: u32) -> Round {
        let per = self.instants / self.count() as usize;
        let start = per * round as usize;
        Round {
            range: start..start + per,
            instants: Instants::of_stratum(self.frame, self.strata + round, per as u32),
            offset: round_offset(round),
        }
    }
}

/// Where in its pixel round `round` traces each moving pixel's ray: the R₂ sequence (steps
/// of the fractions of 1/g and 1/g², g the plastic number's root of g³ = g + 1), which
/// spreads the rounds' places evenly over the pixel and, unlike a stratified x, does not
/// move them across the pixel as the rounds move through the shutter.
fn round_offset(round: u32) -> DVec2 {
    let (a, b) = (0.754_877_666_246_692_7, 0.569_840_290_998_053_2);
    let r = f64::from(round);
    DVec2::new((0.5 + r * a).fract(), (0.5 + r * b).fract())
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn beauty(level: f32) -> Beauty {
        Beauty {
            rgb: Vec3::splat(level),
            alpha: 1.0,
        }
    }

    #[test]
    fn a_pixel_moves_when_its_strata_differ_by_more_than_half_their_middle() {
        let spread = |levels: &[f32]| {
            let mut s = Spread::default();
            for &l in levels {
                s.add(&beauty(l));
            }
            s
        };
        assert!(!spread(&[0.5, 0.5, 0.5]).moves());
        assert!(!spread(&[0.5, 0.6, 0.45]).moves());
        // A range of more than half the middle: 0.4 against 0.5·0.5.
        assert!(spread(&[0.3, 0.7]).moves());
        assert!(!spread(&[0.4, 0.6]).moves(), "0.2 against 0.25");
        assert!(spread(&[0.1, 0.9, 0.5]).moves());
        assert!(spread(&[0.0, 0.9]).moves());
        // Near black, differences no display shows move nothing.
        assert!(!spread(&[0.0, 1e-4]).moves());
        assert!(!Spread::default().moves(), "no strata, no spread");
    }

    #[test]
    fn the_rounds_places_spread_over_the_pixel() {
        let rounds = 24;
        let places: Vec<DVec2> = (0..rounds).map(round_offset).collect();
        for p in &places {
            assert!(
                (0.0..1.0).contains(&p.x) && (0.0..1.0).contains(&p.y),
                "{p}"
            );
        }
        // Every quarter of the pixel holds some.
        for (qx, qy) in [(0.0, 0.0), (0.5, 0.0), (0.0, 0.5), (0.5, 0.5)] {
            let inside = places
                .iter()
                .filter(|p| p.x >= qx && p.x < qx + 0.5 && p.y >= qy && p.y < qy + 0.5)
                .count();
            assert!((4..=8).contains(&inside), "{qx} {qy}: {inside}");
        }
        // Neither coordinate follows the round (and so the time) across the pixel: the
        // first and second halves of the rounds each cover both halves of the pixel.
        for half in [&places[..12], &places[12..]] {
            for coordinate in [|p: &DVec2| p.x, |p: &DVec2| p.y] {
                let left = half.iter().filter(|p| coordinate(p) < 0.5).count();
                assert!((4..=8).contains(&left), "{left} of 12");
            }
        }
    }

    #[test]
    fn the_rounds_split_the_shutters_instants_evenly() {
        let rounds = Rounds::new(3, 8, 288);
        assert_eq!(rounds.count(), 24);
        let mut next = 0;
        for r in 0..24 {
            let round = rounds.round(r);
            assert_eq!(round.range, next..next + 12, "{r}");
            assert_eq!(round.instants.count(), 12);
            next = round.range.end;
        }
        assert_eq!(next, 288);
        // The strata's share and the rounds' add up to one.
        let total = rounds.weight() * 24.0 + 8.0 / rounds.all();
        assert!((total - 1.0).abs() < 1e-6, "{total}");
    }
}
