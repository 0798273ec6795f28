//! The film: linear, scene-referred float values per pixel: the beauty image, and when
//! asked for, render passes (the emission of each kind of object, and data for compositing).

use glam::{Vec2, Vec3};

/// Data about what a pixel sees, taken from its representative sample (the sample nearest
/// the pixel centre), not averaged: averages of azimuths or sky coordinates across an edge
/// would be meaningless. Zero where the sample does not see the thing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PixelData {
    /// Radius of the first visible disk hit (r_s); 0 for none.
    pub disk_radius: f32,
    /// Azimuth φ of that hit in radians, [0, 2π), counter-clockwise seen from +y; 0 for none.
    pub disk_azimuth: f32,
    /// Image order of that hit (1 direct, 2 secondary, …); 0 for none.
    pub disk_order: f32,
    /// Shift factor g = E_observed/E_emitted of that hit's light, for gas on circular
    /// orbits; 0 for none (or no orbit there).
    pub disk_redshift: f32,
    /// Observed temperature g·T of that hit on a blackbody disk, in kelvin; 0 otherwise.
    pub disk_temperature: f32,
    /// Equirectangular coordinates of the escape direction (u from the panorama's left edge,
    /// v from its bottom edge, both in [0, 1]); (0, 0) where the ray did not escape.
    pub sky_uv: Vec2,
    /// Unit escape direction in scene coordinates; zero where the ray did not escape.
    pub sky_direction: Vec3,
}

/// The beauty image at one pixel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Beauty {
    /// Total linear radiance (the sum of the four emission passes).
    pub rgb: Vec3,
    /// Coverage by everything in front of the sky background: 1 - transmittance to the sky
    /// (1 where the horizon or the disk hides the sky, 0 where the sky is seen unobstructed).
    pub alpha: f32,
}

/// The render passes at one pixel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Passes {
    /// Light from the sky.
    pub sky: Vec3,
    /// Light from the disk.
    pub disk: Vec3,
    /// Light from the dust.
    pub dust: Vec3,
    /// Light from the horizon.
    pub horizon: Vec3,
    /// Fraction of the pixel's samples that fell into the horizon.
    pub horizon_mask: f32,
    /// What the representative sample sees.
    pub data: PixelData,
}

/// Everything the film knows about one pixel (passes zero when not rendered).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PixelValue {
    /// The beauty image.
    pub beauty: Beauty,
    /// The render passes.
    pub passes: Passes,
}

/// A rendered view in linear float.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The beauty image, row by row from the top-left.
    pub beauty: Vec<Beauty>,
    /// The passes, row by row; empty when the frame was rendered without them.
    pub passes: Vec<Passes>,
}

impl Film {
    /// A film of `width` × `height` pixels, every value zero, with room for the passes
    /// when `passes`.
    pub fn blank(width: u32, height: u32, passes: bool) -> Film {
        let count = width as usize * height as usize;
        Film {
            width,
            height,
            beauty: vec![Beauty::default(); count],
            passes: vec![Passes::default(); if passes { count } else { 0 }],
        }
    }

    /// [`Film::blank`], reusing the memory of `spare` (a film no longer needed) when it has
    /// that size and room for the same passes: every value set to zero, no new pages.
    pub fn blank_reusing(spare: Option<Film>, width: u32, height: u32, passes: bool) -> Film {
        let count = width as usize * height as usize;
        match spare {
            Some(mut film)
                if (film.width, film.height) == (width, height)
                    && film.passes.len() == if passes { count } else { 0 } =>
            {
                film.beauty.fill(Beauty::default());
                film.passes.fill(Passes::default());
                film
            }
            _ => Film::blank(width, height, passes),
        }
    }

    /// Whether the film holds render passes.
    pub fn has_passes(&self) -> bool {
        !self.passes.is_empty()
    }

    /// Everything about the pixel at row-major `index`.
    pub fn pixel_at(&self, index: usize) -> PixelValue {
        PixelValue {
            beauty: self.beauty[index],
            passes: self.passes.get(index).copied().unwrap_or_default(),
        }
    }

    /// Everything about the pixel at column `x`, row `y`.
    pub fn pixel(&self, x: u32, y: u32) -> PixelValue {
        self.pixel_at(y as usize * self.width as usize + x as usize)
    }

    /// Every pixel, row by row.
    pub fn pixels(&self) -> impl Iterator<Item = PixelValue> + '_ {
        (0..self.beauty.len()).map(|i| self.pixel_at(i))
    }
}

/// How a render's pixels go into the film it is given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Blend {
    /// Every value replaced (a frame without motion blur).
    Replace,
    /// The beauty and the emission passes added, times the weight; the data passes left
    /// as they are (one of motion blur's strata, its weight 1/strata).
    Add(f32),
    /// Only the data passes replaced (motion blur's render through each pixel's centre at
    /// the frame's own time).
    Data,
    /// The beauty and the emission passes there multiplied by the factor, the pixel given
    /// ignored (a moving pixel's strata weighed against its further time samples).
    Scale(f32),
}

impl Blend {
    /// Puts `pixel`, with the data passes `data`, into the film's `beauty` and, when the
    /// film has them, `passes` of one pixel.
    pub(crate) fn put(
        self,
        pixel: &PixelValue,
        data: PixelData,
        beauty: &mut Beauty,
        passes: Option<&mut Passes>,
    ) {
        match self {
            Blend::Replace => {
                *beauty = pixel.beauty;
                if let Some(passes) = passes {
                    *passes = Passes {
                        data,
                        ..pixel.passes
                    };
                }
            }
            Blend::Add(weight) => {
                beauty.rgb += pixel.beauty.rgb * weight;
                beauty.alpha += pixel.beauty.alpha * weight;
                if let Some(sum) = passes {
                    let p = &pixel.passes;
                    sum.sky += p.sky * weight;
                    sum.disk += p.disk * weight;
                    sum.dust += p.dust * weight;
                    sum.horizon += p.horizon * weight;
                    sum.horizon_mask += p.horizon_mask * weight;
                }
            }
            Blend::Data => {
                if let Some(passes) = passes {
                    passes.data = data;
                }
            }
            Blend::Scale(factor) => {
                beauty.rgb *= factor;
                beauty.alpha *= factor;
                if let Some(p) = passes {
                    p.sky *= factor;
                    p.disk *= factor;
                    p.dust *= factor;
                    p.horizon *= factor;
                    p.horizon_mask *= factor;
                }
            }
        }
    }
}
