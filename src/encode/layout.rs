//! Layouts: how the two films of a frame (a stereo camera's eyes, or a scene and its
//! comparison) become the images an output writes.

use std::borrow::Cow;

use glam::{Mat3, Vec3};
use serde::Deserialize;

use crate::render::{Beauty, Film, Passes};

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

/// A band between the two images of a side-by-side or over-under layout, so that dark
/// shapes at the seam (two shadows) do not merge into one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gutter {
    /// Its width in pixels, or `None` for [`Gutter::auto_width`] of the images' height.
    pub width: Option<u32>,
    /// Its linear RGB colour (alpha 1, every pass 0).
    pub colour: Vec3,
}

impl Gutter {
    /// The gutter a comparison gets unless its output says otherwise: the automatic width,
    /// mid grey (linear 0.18).
    pub const COMPARISON: Gutter = Gutter {
        width: None,
        colour: Vec3::splat(0.18),
    };

    /// The automatic width for images `height` pixels tall: a 40th of it rounded up to an
    /// even number, at least 2 (so that two views of even sides make an even side, which
    /// 4:2:0 video needs).
    pub fn auto_width(height: u32) -> u32 {
        (height / 40).max(2).next_multiple_of(2)
    }

    /// Its width in pixels between images `height` pixels tall.
    pub fn width_for(&self, height: u32) -> u32 {
        self.width.unwrap_or_else(|| Gutter::auto_width(height))
    }

    /// One pixel of it.
    fn pixel(&self) -> Beauty {
        Beauty {
            rgb: self.colour,
            alpha: 1.0,
        }
    }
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

/// The images of an output for one frame: one combined image, made anew (side by side or
/// over and under with `gutter` between them, if any), or with `Separate` and `MultiView`
/// the two films themselves, left then right.
pub fn arrange<'a>(
    left: &'a Film,
    right: &'a Film,
    layout: Layout,
    gutter: Option<Gutter>,
) -> Vec<Cow<'a, Film>> {
    let made = |film| vec![Cow::Owned(film)];
    // The band's width and its pixel (none wide without a gutter).
    let band = gutter.map_or((0, Beauty::default()), |g| {
        (g.width_for(left.height), g.pixel())
    });
    match layout {
        Layout::SideBySide => made(side_by_side(left, right, band)),
        Layout::CrossEye => made(side_by_side(right, left, band)),
        Layout::OverUnder => made(over_under(left, right, band)),
        Layout::Anaglyph => made(anaglyph(left, right)),
        Layout::Separate | Layout::MultiView => vec![Cow::Borrowed(left), Cow::Borrowed(right)],
    }
}

/// Rows of `a` and `b` side by side (`widths` wide) with `band` copies of `between`
/// between them; empty if either is.
fn rows_side_by_side<T: Copy>(
    (a, b): (&[T], &[T]),
    widths: (u32, u32),
    (band, between): (u32, T),
) -> Vec<T> {
    if a.is_empty() || b.is_empty() {
        return Vec::new();
    }
    let gap = vec![between; band as usize];
    a.chunks(widths.0 as usize)
        .zip(b.chunks(widths.1 as usize))
        .flat_map(|(row_a, row_b)| row_a.iter().chain(&gap).chain(row_b).copied())
        .collect()
}

/// `a`, then `gap` values `between`, then `b`; empty if either is.
fn stacked<T: Copy>(a: &[T], b: &[T], (gap, between): (usize, T)) -> Vec<T> {
    if a.is_empty() || b.is_empty() {
        return Vec::new();
    }
    let gap = std::iter::repeat_n(between, gap);
    a.iter()
        .copied()
        .chain(gap)
        .chain(b.iter().copied())
        .collect()
}

/// `a` and `b` next to each other, `band` pixels of `gutter` between them.
fn side_by_side(a: &Film, b: &Film, (band, gutter): (u32, Beauty)) -> Film {
    let widths = (a.width, b.width);
    Film {
        width: a.width + band + b.width,
        height: a.height,
        beauty: rows_side_by_side((&a.beauty, &b.beauty), widths, (band, gutter)),
        passes: rows_side_by_side((&a.passes, &b.passes), widths, (band, Passes::default())),
    }
}

/// `a` above `b`, `band` rows of `gutter` between them.
fn over_under(a: &Film, b: &Film, (band, gutter): (u32, Beauty)) -> Film {
    let gap = (band * a.width) as usize;
    Film {
        width: a.width,
        height: a.height + band + b.height,
        beauty: stacked(&a.beauty, &b.beauty, (gap, gutter)),
        passes: stacked(&a.passes, &b.passes, (gap, Passes::default())),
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
            arrange(&l, &r, layout, None)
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
        let parallel = side_by_side(&l, &r, (0, Beauty::default()));
        assert_eq!(parallel.pixel(0, 1).beauty.rgb, Vec3::X);
        assert_eq!(parallel.pixel(3, 1).beauty.rgb, Vec3::Y);
        let cross = arrange(&l, &r, Layout::CrossEye, None).remove(0);
        assert_eq!(cross.pixel(0, 0).beauty.rgb, Vec3::Y);
    }

    #[test]
    fn a_gutter_lies_between_the_images_in_its_colour_with_no_passes() {
        let mut l = film(4, 3, Vec3::X);
        let mut r = film(4, 3, Vec3::Y);
        l.passes = vec![Passes::default(); 12];
        r.passes = vec![Passes::default(); 12];
        l.passes[3].horizon_mask = 1.0;
        let gutter = Gutter {
            width: Some(2),
            colour: Vec3::new(0.2, 0.3, 0.4),
        };
        let wide = arrange(&l, &r, Layout::SideBySide, Some(gutter)).remove(0);
        assert_eq!((wide.width, wide.height), (10, 3));
        for y in 0..3 {
            for x in 0..10 {
                let expected = match x {
                    0..4 => Vec3::X,
                    4..6 => gutter.colour,
                    _ => Vec3::Y,
                };
                assert_eq!(wide.pixel(x, y).beauty.rgb, expected, "({x}, {y})");
                assert_eq!(wide.pixel(x, y).beauty.alpha, 1.0);
            }
        }
        assert_eq!(
            wide.pixel(3, 0).passes.horizon_mask,
            1.0,
            "the left's passes kept"
        );
        assert_eq!(wide.pixel(4, 0).passes, Passes::default());
        let tall = arrange(&l, &r, Layout::OverUnder, Some(gutter)).remove(0);
        assert_eq!((tall.width, tall.height), (4, 8));
        assert_eq!(tall.pixel(1, 2).beauty.rgb, Vec3::X);
        assert_eq!(tall.pixel(1, 3).beauty.rgb, gutter.colour);
        assert_eq!(tall.pixel(1, 4).beauty.rgb, gutter.colour);
        assert_eq!(tall.pixel(1, 5).beauty.rgb, Vec3::Y);
        let cross = arrange(&l, &r, Layout::CrossEye, Some(gutter)).remove(0);
        assert_eq!(cross.pixel(0, 0).beauty.rgb, Vec3::Y);
        assert_eq!(cross.pixel(5, 0).beauty.rgb, gutter.colour);
        // The automatic width: a 40th of the height, at least 2.
        assert_eq!(Gutter::auto_width(1080), 28);
        assert_eq!(Gutter::auto_width(30), 2);
        assert_eq!(Gutter::auto_width(720), 18);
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
