//! Stereo layouts: how the films of the two eyes become the images an output writes.

use std::borrow::Cow;

use glam::{Mat3, Vec3};

use crate::render::{Film, PixelValue};

/// How the two eyes of a stereo camera are arranged.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum StereoLayout {
    /// Left eye on the left, for parallel viewing.
    #[default]
    SideBySide,
    /// Right eye on the left, for cross-eyed viewing.
    CrossEye,
    /// Left eye above the right.
    OverUnder,
    /// One red-cyan anaglyph.
    Anaglyph,
    /// Two images, named `left` and `right`.
    Separate,
}

/// Dubois's least-squares red-cyan anaglyph matrices (E. Dubois, "A projection method to
/// generate anaglyph stereo images", ICASSP 2001), applied to linear RGB: the anaglyph is
/// the colour that, seen through red/cyan filters, best matches each eye's image.
const DUBOIS_LEFT: [[f32; 3]; 3] = [
    [0.437, 0.449, 0.164],
    [-0.062, -0.062, -0.024],
    [-0.048, -0.050, -0.017],
];
/// See [`DUBOIS_LEFT`].
const DUBOIS_RIGHT: [[f32; 3]; 3] = [
    [-0.011, -0.032, -0.007],
    [0.377, 0.761, 0.009],
    [-0.026, -0.093, 1.234],
];

/// The images of an output for one frame: `(view name, film)`, the name `None` for a
/// single combined image; separate eyes are borrowed, combined images made anew.
pub fn arrange<'a>(
    left: &'a Film,
    right: &'a Film,
    layout: StereoLayout,
) -> Vec<(Option<&'static str>, Cow<'a, Film>)> {
    let made = |film| vec![(None, Cow::Owned(film))];
    match layout {
        StereoLayout::SideBySide => made(side_by_side(left, right)),
        StereoLayout::CrossEye => made(side_by_side(right, left)),
        StereoLayout::OverUnder => made(over_under(left, right)),
        StereoLayout::Anaglyph => made(anaglyph(left, right)),
        StereoLayout::Separate => vec![
            (Some("left"), Cow::Borrowed(left)),
            (Some("right"), Cow::Borrowed(right)),
        ],
    }
}

/// `a` and `b` next to each other.
fn side_by_side(a: &Film, b: &Film) -> Film {
    let pixels = a
        .pixels
        .chunks(a.width as usize)
        .zip(b.pixels.chunks(b.width as usize))
        .flat_map(|(row_a, row_b)| row_a.iter().chain(row_b).copied())
        .collect();
    Film {
        width: a.width + b.width,
        height: a.height,
        pixels,
    }
}

/// `a` above `b`.
fn over_under(a: &Film, b: &Film) -> Film {
    Film {
        width: a.width,
        height: a.height + b.height,
        pixels: a.pixels.iter().chain(&b.pixels).copied().collect(),
    }
}

/// The red-cyan anaglyph of the beauty images; the other passes are the left eye's.
fn anaglyph(left: &Film, right: &Film) -> Film {
    let to_left = Mat3::from_cols_array_2d(&DUBOIS_LEFT).transpose();
    let to_right = Mat3::from_cols_array_2d(&DUBOIS_RIGHT).transpose();
    let pixels = left
        .pixels
        .iter()
        .zip(&right.pixels)
        .map(|(l, r)| PixelValue {
            beauty: (to_left * l.beauty + to_right * r.beauty).max(Vec3::ZERO),
            ..*l
        })
        .collect();
    Film {
        width: left.width,
        height: left.height,
        pixels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn film(width: u32, height: u32, colour: Vec3) -> Film {
        let pixel = PixelValue {
            beauty: colour,
            ..PixelValue::default()
        };
        Film {
            width,
            height,
            pixels: vec![pixel; (width * height) as usize],
        }
    }

    #[test]
    fn layouts_have_the_right_dimensions() {
        let (l, r) = (film(4, 3, Vec3::X), film(4, 3, Vec3::Y));
        let size = |layout| {
            arrange(&l, &r, layout)
                .iter()
                .map(|(view, f)| (*view, f.width, f.height))
                .collect::<Vec<_>>()
        };
        assert_eq!(size(StereoLayout::SideBySide), [(None, 8, 3)]);
        assert_eq!(size(StereoLayout::CrossEye), [(None, 8, 3)]);
        assert_eq!(size(StereoLayout::OverUnder), [(None, 4, 6)]);
        assert_eq!(size(StereoLayout::Anaglyph), [(None, 4, 3)]);
        assert_eq!(
            size(StereoLayout::Separate),
            [(Some("left"), 4, 3), (Some("right"), 4, 3)]
        );
    }

    #[test]
    fn side_by_side_puts_the_left_eye_left_and_cross_eye_swaps() {
        let (l, r) = (film(2, 2, Vec3::X), film(2, 2, Vec3::Y));
        let parallel = side_by_side(&l, &r);
        assert_eq!(parallel.pixel(0, 1).beauty, Vec3::X);
        assert_eq!(parallel.pixel(3, 1).beauty, Vec3::Y);
        let (_, cross) = arrange(&l, &r, StereoLayout::CrossEye).remove(0);
        assert_eq!(cross.pixel(0, 0).beauty, Vec3::Y);
    }

    #[test]
    fn anaglyph_of_a_grey_image_stays_grey() {
        for level in [0.05, 0.5, 1.0] {
            let grey = Vec3::splat(level);
            let out = anaglyph(&film(1, 1, grey), &film(1, 1, grey));
            let c = out.pixels[0].beauty;
            assert!(
                (c - grey).abs().max_element() < 2e-3 * level,
                "{c} for {level}"
            );
        }
    }

    #[test]
    fn anaglyph_sends_the_left_eye_to_red_and_the_right_to_cyan() {
        let white = Vec3::ONE;
        let left_only = anaglyph(&film(1, 1, white), &film(1, 1, Vec3::ZERO)).pixels[0].beauty;
        let right_only = anaglyph(&film(1, 1, Vec3::ZERO), &film(1, 1, white)).pixels[0].beauty;
        assert!(left_only.x > 0.9 && left_only.y == 0.0 && left_only.z == 0.0);
        assert!(right_only.x == 0.0 && right_only.y > 0.9 && right_only.z > 0.9);
    }
}
