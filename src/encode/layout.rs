//! Layouts: how the two films of a frame (a stereo camera's eyes, or a scene and its
//! comparison) become the images an output writes.

use std::borrow::Cow;

use glam::{Mat3, Vec3};
use serde::Deserialize;

use crate::render::{Beauty, Film};

/// How the two images of a frame are arranged (the RON field `layout` of an output). "Left"
/// is a stereo camera's left eye, or the scene of a comparison; "right" the other.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum Layout {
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
    /// One multi-view OpenEXR file holding both eyes (EXR outputs of a stereo camera only).
    MultiView,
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

/// The images of an output for one frame: one combined image, made anew, or with
/// `Separate` and `MultiView` the two films themselves, left then right.
pub fn arrange<'a>(left: &'a Film, right: &'a Film, layout: Layout) -> Vec<Cow<'a, Film>> {
    let made = |film| vec![Cow::Owned(film)];
    match layout {
        Layout::SideBySide => made(side_by_side(left, right)),
        Layout::CrossEye => made(side_by_side(right, left)),
        Layout::OverUnder => made(over_under(left, right)),
        Layout::Anaglyph => made(anaglyph(left, right)),
        Layout::Separate | Layout::MultiView => vec![Cow::Borrowed(left), Cow::Borrowed(right)],
    }
}

/// Rows of `a` and `b` side by side (both `width_a`, `width_b` wide); empty if either is.
fn rows_side_by_side<T: Copy>(a: &[T], width_a: u32, b: &[T], width_b: u32) -> Vec<T> {
    if a.is_empty() || b.is_empty() {
        return Vec::new();
    }
    a.chunks(width_a as usize)
        .zip(b.chunks(width_b as usize))
        .flat_map(|(row_a, row_b)| row_a.iter().chain(row_b).copied())
        .collect()
}

/// `a` then `b`; empty if either is.
fn stacked<T: Copy>(a: &[T], b: &[T]) -> Vec<T> {
    if a.is_empty() || b.is_empty() {
        return Vec::new();
    }
    a.iter().chain(b).copied().collect()
}

/// `a` and `b` next to each other.
fn side_by_side(a: &Film, b: &Film) -> Film {
    Film {
        width: a.width + b.width,
        height: a.height,
        beauty: rows_side_by_side(&a.beauty, a.width, &b.beauty, b.width),
        passes: rows_side_by_side(&a.passes, a.width, &b.passes, b.width),
    }
}

/// `a` above `b`.
fn over_under(a: &Film, b: &Film) -> Film {
    Film {
        width: a.width,
        height: a.height + b.height,
        beauty: stacked(&a.beauty, &b.beauty),
        passes: stacked(&a.passes, &b.passes),
    }
}

/// The red-cyan anaglyph of the beauty images; the passes are the left eye's.
fn anaglyph(left: &Film, right: &Film) -> Film {
    let to_left = Mat3::from_cols_array_2d(&DUBOIS_LEFT).transpose();
    let to_right = Mat3::from_cols_array_2d(&DUBOIS_RIGHT).transpose();
    let beauty = left
        .beauty
        .iter()
        .zip(&right.beauty)
        .map(|(l, r)| Beauty {
            rgb: (to_left * l.rgb + to_right * r.rgb).max(Vec3::ZERO),
            alpha: l.alpha,
        })
        .collect();
    Film {
        width: left.width,
        height: left.height,
        beauty,
        passes: left.passes.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn film(width: u32, height: u32, colour: Vec3) -> Film {
        let pixel = Beauty {
            rgb: colour,
            alpha: 1.0,
        };
        Film {
            width,
            height,
            beauty: vec![pixel; (width * height) as usize],
            passes: Vec::new(),
        }
    }

    #[test]
    fn layouts_have_the_right_dimensions() {
        let (l, r) = (film(4, 3, Vec3::X), film(4, 3, Vec3::Y));
        let size = |layout| {
            arrange(&l, &r, layout)
                .iter()
                .map(|f| (f.width, f.height))
                .collect::<Vec<_>>()
        };
        assert_eq!(size(Layout::SideBySide), [(8, 3)]);
        assert_eq!(size(Layout::CrossEye), [(8, 3)]);
        assert_eq!(size(Layout::OverUnder), [(4, 6)]);
        assert_eq!(size(Layout::Anaglyph), [(4, 3)]);
        assert_eq!(size(Layout::Separate), [(4, 3), (4, 3)]);
    }

    #[test]
    fn side_by_side_puts_the_left_eye_left_and_cross_eye_swaps() {
        let (l, r) = (film(2, 2, Vec3::X), film(2, 2, Vec3::Y));
        let parallel = side_by_side(&l, &r);
        assert_eq!(parallel.pixel(0, 1).beauty.rgb, Vec3::X);
        assert_eq!(parallel.pixel(3, 1).beauty.rgb, Vec3::Y);
        let cross = arrange(&l, &r, Layout::CrossEye).remove(0);
        assert_eq!(cross.pixel(0, 0).beauty.rgb, Vec3::Y);
    }

    #[test]
    fn anaglyph_of_a_grey_image_stays_grey() {
        for level in [0.05, 0.5, 1.0] {
            let grey = Vec3::splat(level);
            let out = anaglyph(&film(1, 1, grey), &film(1, 1, grey));
            let c = out.beauty[0].rgb;
            assert!(
                (c - grey).abs().max_element() < 2e-3 * level,
                "{c} for {level}"
            );
        }
    }

    #[test]
    fn anaglyph_sends_the_left_eye_to_red_and_the_right_to_cyan() {
        let white = Vec3::ONE;
        let left_only = anaglyph(&film(1, 1, white), &film(1, 1, Vec3::ZERO)).beauty[0].rgb;
        let right_only = anaglyph(&film(1, 1, Vec3::ZERO), &film(1, 1, white)).beauty[0].rgb;
        assert!(left_only.x > 0.9 && left_only.y == 0.0 && left_only.z == 0.0);
        assert!(right_only.x == 0.0 && right_only.y > 0.9 && right_only.z > 0.9);
    }
}
