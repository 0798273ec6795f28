//! More time samples where the picture moves. A motion-blurred frame's strata each see a
//! pixel once, so a pixel a sharp edge sweeps across takes one of only strata + 1 values,
//! and a wide blur shows them as steps. While the strata are rendered each pixel's range of
//! luminance over them is kept ([`Spread`]); a pixel whose range exceeds [`MOVING`] of its
//! middle then gets [`EXTRA_PER_STRATUM`] times as many time samples again. They are traced
//! in rounds, one per equal part of the open shutter: in each, every moving pixel is seen
//! once, at an instant of that part chosen by a hash (as in a stratum), with one ray at a
//! place in its cell that the round's pixels share (so that neighbouring moving pixels give
//! each other's footprints, as in any render). The pixel's value is the mean of all its
//! time samples. A still scene has no spread and gets none.

use std::sync::atomic::AtomicBool;

use glam::DVec2;

use super::film::{Beauty, Blend, Film, PixelData, PixelValue};
use super::samples::Sample;
use super::{Instants, Moments, Sampling, Settings, Stats, Target, View, render_moments_into};
use crate::color::srgb::luminance;
use crate::tracer::Tracer;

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

/// The most rays the extra time samples of a frame with `strata` time samples per pixel
/// add to each pixel of a view (where every pixel moves).
pub(crate) fn extra_rays_per_pixel(strata: u32) -> u64 {
    u64::from(strata * EXTRA_PER_STRATUM)
}

/// Gives every pixel of `film` whose `spread` over the frame's `strata` moves
/// [`EXTRA_PER_STRATUM`]·`strata` more time samples at the instants of `views` (the
/// frame's, across its open shutter, traced by `tracers`), and makes it the mean of all its
/// samples, reusing the sample rows `spare_rows`; the tracing counts, or `None` once
/// `stop` is set.
pub(super) fn add_time_samples(
    (views, tracers): (&[View], &[Tracer]),
    settings: &Settings,
    (frame, strata): (u32, u32),
    spread: &[Spread],
    (film, spare_rows): (&mut Film, &mut Vec<Vec<Sample>>),
    stop: &AtomicBool,
) -> Option<Stats> {
    let moving: Vec<bool> = spread.iter().map(Spread::moves).collect();
    if !moving.contains(&true) {
        return Some(Stats::default());
    }
    let rounds = strata * EXTRA_PER_STRATUM;
    let all = (strata + rounds) as f32;
    // The film holds the mean of the strata: weigh it as their share.
    let keep = Blend::Scale(strata as f32 / all);
    for index in (0..moving.len()).filter(|&i| moving[i]) {
        let passes = film.passes.get_mut(index);
        keep.put(
            &PixelValue::default(),
            PixelData::default(),
            &mut film.beauty[index],
            passes,
        );
    }
    let one = settings
        .with_sampling(Sampling::Grid(1))
        .expect("one sample per pixel keeps every rule of the settings");
    let mut stats = Stats::default();
    let count = views.len();
    for round in 0..rounds {
        let range = count * round as usize / rounds as usize
            ..count * (round as usize + 1) / rounds as usize;
        let moments = Moments {
            views: &views[range.clone()],
            tracers: &tracers[range.clone()],
            // Strata are numbered from 0; the rounds after them.
            instants: Instants::of_stratum(frame, strata + round, range.len() as u32),
            strata: 1,
            pixels: Some(&moving),
            offset: round_offset(round, rounds),
        };
        let target = Target {
            film: &mut *film,
            blend: Blend::Add(1.0 / all),
            spread: None,
            spare_rows: &mut *spare_rows,
        };
        stats.add(&render_moments_into(
            &moments,
            &one,
            target,
            stop,
            &mut |_| {},
        )?);
    }
    Some(stats)
}

/// Where in its pixel round `round` of `rounds` traces each moving pixel's ray: the rounds'
/// places spread evenly over the pixel (a Kronecker sequence: x stratified, y stepped by the
/// golden ratio's fraction).
fn round_offset(round: u32, rounds: u32) -> DVec2 {
    let golden = 0.618_033_988_749_894_9;
    let x = (f64::from(round) + 0.5) / f64::from(rounds);
    let y = (0.5 + f64::from(round) * golden).fract();
    DVec2::new(x, y)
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
        let places: Vec<DVec2> = (0..rounds).map(|r| round_offset(r, rounds)).collect();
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
    }
}
