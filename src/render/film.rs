//! The film: linear, scene-referred float values per pixel, with the beauty image and the
//! emission of each kind of object kept apart (render passes).

use glam::Vec3;

/// One pixel of the film: the average over its samples.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PixelValue {
    /// Total linear radiance (the sum of the passes below).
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
