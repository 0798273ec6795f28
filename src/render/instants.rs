//! Which instant of a motion-blurred render each pixel is seen at: one of the instants of
//! a stratum of the open shutter, chosen by a hash of the pixel, the frame and the stratum.
//! Neighbouring pixels are seen at unrelated instants, so a moving edge blurs into a ramp
//! with fine noise rather than into copies of itself; and the choice depends on nothing
//! else, so every `--frames` range, resume and thread count renders the same bytes.

use glam::DVec2;

use crate::hash::mix;

/// The instants of one render and how its pixels pick among them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Instants {
    /// Mixed from the frame and the stratum.
    seed: u64,
    /// How many instants there are to pick from.
    count: u32,
}

impl Instants {
    /// A render at one instant (no motion blur).
    pub const ONE: Instants = Instants { seed: 0, count: 1 };

    /// The `count` instants of stratum `stratum` of frame `frame`'s open shutter.
    pub fn of_stratum(frame: u32, stratum: u32, count: u32) -> Instants {
        Instants {
            seed: mix((u64::from(frame) << 32) | u64::from(stratum)),
            count: count.max(1),
        }
    }

    /// How many instants the render has.
    pub fn count(&self) -> usize {
        self.count as usize
    }

    /// The instant (from 0) the pixel at column `x`, row `y` is seen at.
    pub fn of_pixel(&self, x: u32, y: u32) -> usize {
        if self.count == 1 {
            return 0;
        }
        let hash = mix(self.seed ^ ((u64::from(y) << 32) | u64::from(x)));
        // The high 32 bits scaled to the count: as even as a modulo, without its bias.
        (((hash >> 32) * u64::from(self.count)) >> 32) as usize
    }

    /// Where in its cell each sub-sample of refined pixel (`x`, `y`) lies in this render, in
    /// [0, 1)²: a place of the pixel's and the stratum's own, so that the strata of a
    /// blurred frame sample the pixel at different places.
    pub fn offset(&self, x: u32, y: u32) -> DVec2 {
        let hash = mix(!self.seed ^ ((u64::from(x) << 32) | u64::from(y)));
        DVec2::new(unit(hash >> 32), unit(hash & 0xffff_ffff))
    }

    /// The instant of the pixel that holds the image-plane `point` (pixels from the
    /// top-left corner).
    pub fn of_point(&self, point: DVec2) -> usize {
        self.of_pixel(point.x as u32, point.y as u32)
    }
}

/// The 32 low bits of `bits` as a fraction in [0, 1).
fn unit(bits: u64) -> f64 {
    (bits & 0xffff_ffff) as f64 / 4_294_967_296.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_instant_is_every_pixels() {
        assert_eq!(Instants::ONE.of_pixel(7, 3), 0);
        assert_eq!(Instants::of_stratum(4, 2, 1).of_pixel(100, 9), 0);
    }

    #[test]
    fn pixels_pick_every_instant_about_evenly_and_unlike_their_neighbours() {
        let count = 32;
        let instants = Instants::of_stratum(30, 5, count);
        let (width, height) = (320, 180);
        let mut seen = vec![0_u32; count as usize];
        let mut same_as_left = 0;
        for y in 0..height {
            for x in 0..width {
                let here = instants.of_pixel(x, y);
                seen[here] += 1;
                same_as_left += u32::from(x > 0 && instants.of_pixel(x - 1, y) == here);
            }
        }
        let mean = f64::from(width * height) / f64::from(count);
        for (instant, &n) in seen.iter().enumerate() {
            // 1,800 a bin: five standard deviations are about 210.
            assert!((f64::from(n) - mean).abs() < 0.12 * mean, "{instant}: {n}");
        }
        // Neighbours share an instant about once in `count`.
        let pairs = f64::from((width - 1) * height);
        let share = f64::from(same_as_left) / pairs;
        assert!((share - 1.0 / f64::from(count)).abs() < 0.01, "{share}");
    }

    #[test]
    fn offsets_lie_in_the_cell_and_differ_between_strata() {
        let a = Instants::of_stratum(3, 0, 32);
        let b = Instants::of_stratum(3, 1, 32);
        let mut differ = 0;
        for x in 0..200 {
            let (p, q) = (a.offset(x, 5), b.offset(x, 5));
            for c in [p.x, p.y, q.x, q.y] {
                assert!((0.0..1.0).contains(&c), "{c}");
            }
            differ += usize::from((p - q).length() > 1e-3);
        }
        assert!(differ > 190, "{differ}");
    }

    #[test]
    fn frames_and_strata_pick_differently() {
        let a = Instants::of_stratum(30, 5, 32);
        let b = Instants::of_stratum(31, 5, 32);
        let c = Instants::of_stratum(30, 6, 32);
        let differ = |other: &Instants| {
            (0..1000)
                .filter(|&x| a.of_pixel(x, 7) != other.of_pixel(x, 7))
                .count()
        };
        assert!(differ(&b) > 900, "{}", differ(&b));
        assert!(differ(&c) > 900, "{}", differ(&c));
        assert_eq!(a.of_point(DVec2::new(12.75, 7.25)), a.of_pixel(12, 7));
    }
}
