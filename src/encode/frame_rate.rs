//! Frame rates as exact fractions: `24`, `23.976` (taken as the decimal fraction written,
//! 2997/125) or `(24000, 1001)` (NTSC's film rate, which no decimal equals). GIF delays,
//! videos and EXR `framesPerSecond` all use the exact fraction.

use std::fmt;

use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};

/// Frames per second as `numerator / denominator`, in lowest terms, both positive.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameRate {
    numerator: u32,
    denominator: u32,
}

/// The largest denominator a decimal rate is read with: six decimal places.
const MAX_DECIMAL_DENOMINATOR: u64 = 1_000_000;

impl FrameRate {
    /// `numerator / denominator` in lowest terms, or `None` when either is 0.
    pub fn new(numerator: u32, denominator: u32) -> Option<FrameRate> {
        if numerator == 0 || denominator == 0 {
            return None;
        }
        let g = gcd(u64::from(numerator), u64::from(denominator)) as u32;
        Some(FrameRate {
            numerator: numerator / g,
            denominator: denominator / g,
        })
    }

    /// A whole number of frames per second.
    pub fn whole(fps: u32) -> Option<FrameRate> {
        FrameRate::new(fps, 1)
    }

    /// The fraction a decimal `value` is written as: the simplest fraction with a
    /// denominator up to 10⁶ within 10⁻⁹ of it (relatively), found by continued fractions
    /// (`23.976` is 2997/125, `29.97` is 2997/100). `None` for a value that is not positive
    /// and finite, or has no such fraction fitting in 32 bits.
    pub fn from_decimal(value: f64) -> Option<FrameRate> {
        if !(value.is_finite() && value > 0.0) || value >= f64::from(u32::MAX) {
            return None;
        }
        // Convergents h/k of the continued fraction of `value`.
        let (mut h0, mut h1) = (0_u64, 1_u64);
        let (mut k0, mut k1) = (1_u64, 0_u64);
        let mut rest = value;
        loop {
            let a = rest.floor();
            let (h, k) = (a as u64 * h1 + h0, a as u64 * k1 + k0);
            if k > MAX_DECIMAL_DENOMINATOR || h > u64::from(u32::MAX) {
                return None;
            }
            if ((h as f64 / k as f64) - value).abs() <= 1e-9 * value {
                return FrameRate::new(h as u32, k as u32);
            }
            (h0, h1, k0, k1) = (h1, h, k1, k);
            let fraction = rest - a;
            if fraction <= 0.0 {
                return None;
            }
            rest = 1.0 / fraction;
        }
    }

    /// The numerator of the fraction in lowest terms.
    pub fn numerator(self) -> u32 {
        self.numerator
    }

    /// The denominator of the fraction in lowest terms.
    pub fn denominator(self) -> u32 {
        self.denominator
    }

    /// Frames per second as a float (for key times; writers use the fraction).
    pub fn as_f64(self) -> f64 {
        f64::from(self.numerator) / f64::from(self.denominator)
    }

    /// Whole centiseconds from the first frame to the start of frame `index`, rounded half
    /// up, computed exactly: round(100 · index · denominator / numerator).
    pub fn centiseconds_to(self, index: u64) -> u64 {
        let numerator = u64::from(self.numerator);
        (200 * index * u64::from(self.denominator) + numerator) / (2 * numerator)
    }

    /// The NTSC rate (N·1000/1001) that a decimal rate such as 23.976 or 29.97 stands in
    /// for, when this rate is within 0.01% of one without being it.
    pub fn nearby_ntsc(self) -> Option<FrameRate> {
        if self.denominator == 1001 {
            return None;
        }
        let whole = (self.as_f64() * 1.001).round();
        let ntsc = FrameRate::new(whole as u32 * 1000, 1001)?;
        ((ntsc.as_f64() / self.as_f64() - 1.0).abs() < 1e-4).then_some(ntsc)
    }
}

/// Greatest common divisor.
fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

impl fmt::Display for FrameRate {
    /// `24`, or `24000/1001` for a fraction.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.denominator == 1 {
            write!(f, "{}", self.numerator)
        } else {
            write!(f, "{}/{}", self.numerator, self.denominator)
        }
    }
}

impl<'de> Deserialize<'de> for FrameRate {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<FrameRate, D::Error> {
        deserializer.deserialize_any(FrameRateVisitor)
    }
}

/// Reads a number or a `(numerator, denominator)` pair.
struct FrameRateVisitor;

impl<'de> Visitor<'de> for FrameRateVisitor {
    type Value = FrameRate;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(
            "a positive number of frames per second (24, 23.976) or a fraction \
             (numerator, denominator) such as (24000, 1001)",
        )
    }

    fn visit_u64<E: de::Error>(self, value: u64) -> Result<FrameRate, E> {
        u32::try_from(value)
            .ok()
            .and_then(FrameRate::whole)
            .ok_or_else(|| E::invalid_value(de::Unexpected::Unsigned(value), &self))
    }

    fn visit_i64<E: de::Error>(self, value: i64) -> Result<FrameRate, E> {
        u64::try_from(value)
            .map_err(|_| E::invalid_value(de::Unexpected::Signed(value), &self))
            .and_then(|v| self.visit_u64(v))
    }

    fn visit_f64<E: de::Error>(self, value: f64) -> Result<FrameRate, E> {
        FrameRate::from_decimal(value)
            .ok_or_else(|| E::invalid_value(de::Unexpected::Float(value), &self))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<FrameRate, A::Error> {
        let numerator: u32 = seq
            .next_element()?
            .ok_or_else(|| de::Error::invalid_length(0, &self))?;
        let denominator: u32 = seq
            .next_element()?
            .ok_or_else(|| de::Error::invalid_length(1, &self))?;
        if seq.next_element::<de::IgnoredAny>()?.is_some() {
            return Err(de::Error::invalid_length(3, &self));
        }
        FrameRate::new(numerator, denominator).ok_or_else(|| {
            de::Error::custom(format!(
                "a frame rate's numerator and denominator must be positive, got \
                 ({numerator}, {denominator})"
            ))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_are_the_fractions_they_are_written_as() {
        let rate = |v| FrameRate::from_decimal(v).map(|r| (r.numerator, r.denominator));
        assert_eq!(rate(24.0), Some((24, 1)));
        assert_eq!(rate(23.976), Some((2997, 125)));
        assert_eq!(rate(29.97), Some((2997, 100)));
        assert_eq!(rate(12.5), Some((25, 2)));
        assert_eq!(rate(0.01), Some((1, 100)));
        assert_eq!(rate(0.0), None);
        assert_eq!(rate(-24.0), None);
        assert_eq!(rate(f64::NAN), None);
    }

    #[test]
    fn fractions_are_kept_in_lowest_terms() {
        let r = FrameRate::new(48000, 2002).unwrap();
        assert_eq!((r.numerator(), r.denominator()), (24000, 1001));
        assert_eq!(r.to_string(), "24000/1001");
        assert_eq!(FrameRate::whole(30).unwrap().to_string(), "30");
        assert_eq!(FrameRate::new(0, 1), None);
        assert_eq!(FrameRate::new(1, 0), None);
    }

    #[test]
    fn centiseconds_round_the_exact_time() {
        // 24000/1001 fps: frame i starts at i · 1001/24000 s.
        let ntsc = FrameRate::new(24000, 1001).unwrap();
        for i in [0_u64, 1, 2, 23, 24, 1000, 86_400] {
            let exact = 100.0 * i as f64 * 1001.0 / 24000.0;
            assert_eq!(ntsc.centiseconds_to(i), exact.round() as u64, "frame {i}");
        }
        // Halves round up: 8 fps, frame 1 starts at 12.5 cs.
        assert_eq!(FrameRate::whole(8).unwrap().centiseconds_to(1), 13);
    }

    #[test]
    fn decimal_stand_ins_for_ntsc_rates_are_recognised() {
        let near = |v| FrameRate::from_decimal(v).unwrap().nearby_ntsc();
        assert_eq!(near(23.976), FrameRate::new(24000, 1001));
        assert_eq!(near(29.97), FrameRate::new(30000, 1001));
        assert_eq!(near(59.94), FrameRate::new(60000, 1001));
        assert_eq!(near(24.0), None);
        assert_eq!(FrameRate::new(24000, 1001).unwrap().nearby_ntsc(), None);
    }

    #[test]
    fn numbers_and_pairs_parse_from_ron() {
        let parse = |text: &str| ron::from_str::<FrameRate>(text).map(|r| r.to_string());
        assert_eq!(parse("24").unwrap(), "24");
        assert_eq!(parse("23.976").unwrap(), "2997/125");
        assert_eq!(parse("(24000, 1001)").unwrap(), "24000/1001");
        assert!(parse("(24000, 0)").is_err());
        assert!(parse("(1, 2, 3)").is_err());
        assert!(parse("-3").is_err());
    }
}
