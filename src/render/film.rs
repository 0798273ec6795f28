//! The film: linear, scene-referred float values per pixel, with the beauty image, the
//! emission of each kind of object kept apart, and data passes for compositing.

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
    /// Equirectangular coordinates of the escape direction (u from the panorama's left edge,
    /// v from its bottom edge, both in [0, 1]); (0, 0) where the ray did not escape.
    pub sky_uv: Vec2,
    /// Unit escape direction in scene coordinates; zero where the ray did not escape.
    pub sky_direction: Vec3,
}

/// One pixel of the film: the average over its samples, plus its data.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PixelValue {
    /// Total linear radiance (the sum of the four emission passes below).
    pub beauty: Vec3,
    /// Coverage by everything in front of the sky background: 1 - transmittance to the sky
    /// (1 where the horizon or the disk hides the sky, 0 where the sky is seen unobstructed).
    pub alpha: f32,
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

/// A rendered frame in linear float.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Pixels, row by row from the top-left.
    pub pixels: Vec<PixelValue>,
}

impl Film {
    /// The pixel at column `x`, row `y`.
    pub fn pixel(&self, x: u32, y: u32) -> &PixelValue {
        &self.pixels[y as usize * self.width as usize + x as usize]
    }
}
