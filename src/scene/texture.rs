//! Image textures: equirectangular sky panoramas and the accretion disk's image.
//!
//! A [`Texture`] holds linear-light Rec.709 RGB in `f32` together with a mip
//! pyramid, and is sampled with trilinear filtering. The horizontal coordinate
//! `u` wraps (it is an azimuth or a longitude); the vertical coordinate `v` is
//! clamped to the edge texels.

use std::fmt;
use std::io::ErrorKind;
use std::path::{Path, PathBuf};

use glam::Vec3;
use image::{ColorType, DynamicImage, ImageError, ImageReader, Limits};

use crate::color::srgb::srgb_to_linear;

/// Largest accepted width or height of a decoded image, in pixels.
const MAX_DIMENSION: u32 = 32_768;

/// Largest accepted size of the decoder's pixel buffer, in bytes (1 GiB).
const MAX_DECODE_BYTES: u64 = 1 << 30;

/// Why a texture could not be loaded or built.
///
/// Every variant of a failed [`Texture::load`] names the file. The underlying
/// cause, where there is one, is available through
/// [`std::error::Error::source`] rather than repeated in the message.
#[derive(Debug, thiserror::Error)]
pub enum TextureError {
    /// The file does not exist or could not be read.
    #[error("cannot read texture file {}", path.display())]
    Io {
        /// The file that was being loaded.
        path: PathBuf,
        /// What the operating system reported.
        #[source]
        source: std::io::Error,
    },
    /// The file is not an image in a supported format (PNG, JPEG, Radiance
    /// HDR), or it is corrupt or truncated.
    #[error("texture file {} is not a valid PNG, JPEG or Radiance HDR image", path.display())]
    Decode {
        /// The file that was being loaded.
        path: PathBuf,
        /// What the decoder reported.
        #[source]
        source: ImageError,
    },
    /// The image exceeds the decoding limits: 32768 pixels in width or height,
    /// or 1 GiB of decoded pixel data.
    #[error(
        "texture file {} is too large{}: the limit is {MAX_DIMENSION}×{MAX_DIMENSION} pixels \
         and {} MiB of decoded data",
        path.display(),
        describe_dimensions(*dimensions),
        MAX_DECODE_BYTES >> 20
    )]
    TooLarge {
        /// The file that was being loaded.
        path: PathBuf,
        /// The image's width and height, if its header could be read.
        dimensions: Option<(u32, u32)>,
    },
    /// The image decoded to zero pixels.
    #[error("texture file {} holds an empty image", path.display())]
    Empty {
        /// The file that was being loaded.
        path: PathBuf,
    },
    /// [`Texture::from_linear_rgb`] was given a zero size, or a pixel count
    /// that does not match the size.
    #[error("a {width}×{height} texture needs width × height > 0 pixels, but {len} were given")]
    InvalidSize {
        /// The requested width.
        width: u32,
        /// The requested height.
        height: u32,
        /// The number of pixels supplied.
        len: usize,
    },
}

/// Formats optional image dimensions for [`TextureError::TooLarge`].
fn describe_dimensions(dimensions: Option<(u32, u32)>) -> String {
    dimensions.map_or_else(String::new, |(width, height)| {
        format!(" ({width}×{height} pixels)")
    })
}

/// A linear-light RGB image with a mip pyramid, sampled with wrapping `u` and
/// clamped `v`.
#[derive(Clone)]
pub struct Texture {
    /// Level 0 is the full-resolution image; each following level halves the
    /// previous one, down to 1×1.
    levels: Vec<Level>,
}

/// One level of the mip pyramid: row-major texels, top row first.
#[derive(Clone)]
struct Level {
    width: u32,
    height: u32,
    texels: Vec<Vec3>,
}

impl fmt::Debug for Texture {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Texture")
            .field("width", &self.width())
            .field("height", &self.height())
            .field("mip_levels", &self.levels.len())
            .finish()
    }
}

impl Texture {
    /// Loads a PNG, JPEG or Radiance HDR image from `path`.
    ///
    /// The format is recognised from the file's content, falling back to its
    /// extension. 8-bit and 16-bit images are taken to be sRGB-encoded and are
    /// converted to linear light with the sRGB transfer function; HDR images
    /// are already linear and are kept as they are. Grey images become grey
    /// RGB. Any alpha channel is dropped (not composited).
    ///
    /// Images wider or taller than 32768 pixels, or whose decoded pixel data
    /// would exceed 1 GiB, are rejected with [`TextureError::TooLarge`] before
    /// their pixels are allocated. The texture itself then takes about
    /// 16 bytes per pixel (12 for the `f32` RGB, a third more for the mips).
    pub fn load(path: &Path) -> Result<Texture, TextureError> {
        let image = decode(path)?;
        let (width, height) = (image.width(), image.height());
        if width == 0 || height == 0 {
            return Err(TextureError::Empty {
                path: path.to_owned(),
            });
        }
        let texels = linear_texels(image);
        Ok(Texture::with_mips(Level {
            width,
            height,
            texels,
        }))
    }

    /// Builds a texture from linear-light RGB pixels, row-major with the top
    /// row first; `pixels.len()` must equal `width * height`, and both must be
    /// non-zero.
    pub fn from_linear_rgb(
        width: u32,
        height: u32,
        pixels: Vec<Vec3>,
    ) -> Result<Texture, TextureError> {
        let expected = (width as usize).checked_mul(height as usize);
        if width == 0 || height == 0 || expected != Some(pixels.len()) {
            return Err(TextureError::InvalidSize {
                width,
                height,
                len: pixels.len(),
            });
        }
        Ok(Texture::with_mips(Level {
            width,
            height,
            texels: pixels,
        }))
    }

    /// Width of the full-resolution image, in texels.
    pub fn width(&self) -> u32 {
        self.levels[0].width
    }

    /// Height of the full-resolution image, in texels.
    pub fn height(&self) -> u32 {
        self.levels[0].height
    }

    /// Samples the texture at `(u, v)` with trilinear filtering.
    ///
    /// `u` wraps with period 1 and `v` is clamped to the edge; `(0, 0)` is the
    /// top-left corner and texel `i` is centred at `(i + 0.5) / width`.
    /// `footprint` is the size of the sample's footprint as a fraction of the
    /// texture's width (1.0 = the whole width). The mip level is
    /// `log2(footprint * width)`, clamped to the available levels; the two
    /// nearest levels are sampled bilinearly and blended. A footprint of at
    /// most one texel, zero, negative or NaN gives plain bilinear filtering of
    /// the full-resolution image.
    ///
    /// Returns black if `u` or `v` is NaN or infinite.
    pub fn sample(&self, u: f32, v: f32, footprint: f32) -> Vec3 {
        if !(u.is_finite() && v.is_finite()) {
            return Vec3::ZERO;
        }
        let top = (self.levels.len() - 1) as f32;
        // `f32::max` ignores a NaN operand, so NaN footprints land on level 0.
        let lambda = (footprint * self.width() as f32).log2().max(0.0).min(top);
        let coarse_weight = lambda.fract();
        let level = lambda as usize;
        let fine = self.levels[level].bilinear(u, v);
        if coarse_weight == 0.0 {
            fine
        } else {
            let coarse = self.levels[level + 1].bilinear(u, v);
            fine.lerp(coarse, coarse_weight)
        }
    }

    /// Builds the mip pyramid above `base`.
    fn with_mips(base: Level) -> Texture {
        let mut levels = vec![base];
        while let Some(next) = levels.last().and_then(Level::halved) {
            levels.push(next);
        }
        Texture { levels }
    }
}

impl Level {
    fn texel(&self, x: usize, y: usize) -> Vec3 {
        self.texels[y * self.width as usize + x]
    }

    /// Bilinear sample with `u` wrapping and `v` clamped; both must be finite.
    fn bilinear(&self, u: f32, v: f32) -> Vec3 {
        let (x0, x1, fx) = wrapped_taps(u, self.width);
        let (y0, y1, fy) = clamped_taps(v, self.height);
        let upper = self.texel(x0, y0).lerp(self.texel(x1, y0), fx);
        let lower = self.texel(x0, y1).lerp(self.texel(x1, y1), fx);
        upper.lerp(lower, fy)
    }

    /// The next mip level: half the size in each dimension (rounded down, at
    /// least 1), or `None` once the level is 1×1.
    ///
    /// Each output texel is the area-weighted mean of the source texels it
    /// covers: a 2×2 box for even sizes, a slightly wider box for odd ones, so
    /// the image's mean is preserved exactly (up to rounding) at every size.
    fn halved(&self) -> Option<Level> {
        if self.width == 1 && self.height == 1 {
            return None;
        }
        let columns = halving_weights(self.width);
        let rows = halving_weights(self.height);
        let texels = rows
            .iter()
            .flat_map(|row| columns.iter().map(move |column| self.box_mean(row, column)))
            .collect();
        Some(Level {
            width: columns.len() as u32,
            height: rows.len() as u32,
            texels,
        })
    }

    /// Weighted sum of the texels in the outer product of `rows` and `columns`.
    fn box_mean(&self, rows: &[(usize, f32)], columns: &[(usize, f32)]) -> Vec3 {
        rows.iter()
            .flat_map(|&(y, wy)| columns.iter().map(move |&(x, wx)| (x, y, wx * wy)))
            .map(|(x, y, weight)| self.texel(x, y) * weight)
            .sum()
    }
}

/// The two texel columns around `u` (wrapping) and the weight of the second.
fn wrapped_taps(u: f32, size: u32) -> (usize, usize, f32) {
    let x = u.rem_euclid(1.0) * size as f32 - 0.5;
    let left = x.floor();
    let x0 = (left as i64).rem_euclid(i64::from(size)) as usize;
    let x1 = (x0 + 1) % size as usize;
    (x0, x1, x - left)
}

/// The two texel rows around `v` (clamped to the edge) and the weight of the
/// second.
fn clamped_taps(v: f32, size: u32) -> (usize, usize, f32) {
    let last = size as usize - 1;
    let y = (v * size as f32 - 0.5).clamp(0.0, last as f32);
    let top = y.floor();
    let y0 = top as usize;
    (y0, (y0 + 1).min(last), y - top)
}

/// For each texel of a row of `size` texels halved (rounded down, at least
/// 1), the source texels it covers and their area weights, which sum to 1.
///
/// Lengths are counted in units of 1/`halved` source texels so that every
/// boundary is an integer and the weights are exact ratios.
fn halving_weights(size: u32) -> Vec<Vec<(usize, f32)>> {
    let size = u64::from(size);
    let halved = (size / 2).max(1);
    (0..halved)
        .map(|i| {
            let (start, end) = (i * size, (i + 1) * size);
            (start / halved..end.div_ceil(halved))
                .map(|j| {
                    let overlap = end.min((j + 1) * halved) - start.max(j * halved);
                    (j as usize, overlap as f32 / size as f32)
                })
                .collect()
        })
        .collect()
}

/// Decodes the image at `path` within the decoding limits.
fn decode(path: &Path) -> Result<DynamicImage, TextureError> {
    let mut reader = ImageReader::open(path)
        .and_then(ImageReader::with_guessed_format)
        .map_err(|source| TextureError::Io {
            path: path.to_owned(),
            source,
        })?;
    reader.limits(decode_limits(Some(MAX_DIMENSION)));
    reader.decode().map_err(|error| classify(path, error))
}

/// The decoding limits, with the given maximum width and height.
fn decode_limits(max_dimension: Option<u32>) -> Limits {
    let mut limits = Limits::default();
    limits.max_image_width = max_dimension;
    limits.max_image_height = max_dimension;
    limits.max_alloc = Some(MAX_DECODE_BYTES);
    limits
}

/// Turns a decoder error into a [`TextureError`] for `path`.
///
/// A truncated file shows up as an unexpected end of file; it counts as a
/// corrupt image, not as a failure to read.
fn classify(path: &Path, error: ImageError) -> TextureError {
    let path_buf = path.to_owned();
    match error {
        ImageError::Limits(_) => TextureError::TooLarge {
            path: path_buf,
            dimensions: probe_dimensions(path),
        },
        ImageError::IoError(source) if source.kind() != ErrorKind::UnexpectedEof => {
            TextureError::Io {
                path: path_buf,
                source,
            }
        }
        source => TextureError::Decode {
            path: path_buf,
            source,
        },
    }
}

/// Reads an image's dimensions from its header alone, without the size limits
/// (the allocation limit still applies).
fn probe_dimensions(path: &Path) -> Option<(u32, u32)> {
    let mut reader = ImageReader::open(path).ok()?.with_guessed_format().ok()?;
    reader.limits(decode_limits(None));
    reader.into_dimensions().ok()
}

/// Converts a decoded image to linear-light RGB texels, dropping any alpha.
fn linear_texels(image: DynamicImage) -> Vec<Vec3> {
    match image.color() {
        ColorType::Rgb32F | ColorType::Rgba32F => image
            .into_rgb32f()
            .pixels()
            .map(|pixel| Vec3::from_array(pixel.0))
            .collect(),
        ColorType::L16 | ColorType::La16 | ColorType::Rgb16 | ColorType::Rgba16 => image
            .into_rgb16()
            .pixels()
            .map(|pixel| Vec3::from_array(pixel.0.map(|c| srgb_to_linear(f32::from(c) / 65535.0))))
            .collect(),
        _ => {
            let table: [f32; 256] = std::array::from_fn(|c| srgb_to_linear(c as f32 / 255.0));
            image
                .into_rgb8()
                .pixels()
                .map(|pixel| Vec3::from_array(pixel.0.map(|c| table[usize::from(c)])))
                .collect()
        }
    }
}

/// Texture coordinates of `direction` in an equirectangular panorama.
///
/// Longitude is `atan2(-x, z)`: 0 towards +z, +π/2 towards −x; it maps to
/// `u = 0.5 + longitude / 2π`, so +z lands at the panorama's centre, −x at
/// `u = 0.75`, +x at `u = 0.25` and −z at the seam (`u` = 0 or 1).
/// `v = acos(y) / π` runs from 0 at +y (the top) to 1 at −y. `direction`
/// should be of unit length; it is not normalised here, but `y` is clamped to
/// [−1, 1].
pub fn equirect_uv(direction: Vec3) -> (f32, f32) {
    let longitude = (-direction.x).atan2(direction.z);
    let u = 0.5 + longitude / std::f32::consts::TAU;
    let v = direction.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI;
    (u, v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::codecs::hdr::HdrEncoder;
    use image::codecs::png::PngEncoder;
    use image::{ExtendedColorType, ImageBuffer, ImageEncoder, Rgb, RgbImage};
    use std::fs;

    /// A fresh, empty folder for one test's files, removed when dropped.
    struct ScratchDir(PathBuf);

    impl ScratchDir {
        fn new(test: &str) -> ScratchDir {
            let name = format!("lensing-texture-{}-{test}", std::process::id());
            let dir = std::env::temp_dir().join(name);
            let _ = fs::remove_dir_all(&dir);
            fs::create_dir_all(&dir).unwrap();
            ScratchDir(dir)
        }

        fn file(&self, name: &str) -> PathBuf {
            self.0.join(name)
        }
    }

    impl Drop for ScratchDir {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    fn assert_close(actual: Vec3, expected: Vec3, tolerance: f32) {
        assert!(
            (actual - expected).abs().max_element() <= tolerance,
            "{actual} is not within {tolerance} of {expected}"
        );
    }

    fn grey(value: f32) -> Vec3 {
        Vec3::splat(value)
    }

    /// A deterministic pseudo-random texture (a small LCG), values in [0, 1).
    fn noise(width: u32, height: u32) -> Texture {
        let mut state = 0x2545_f491_u32;
        let mut next = || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 8) as f32 / (1 << 24) as f32
        };
        let pixels = (0..width * height)
            .map(|_| Vec3::new(next(), next(), next()))
            .collect();
        Texture::from_linear_rgb(width, height, pixels).unwrap()
    }

    fn checkerboard(size: u32) -> Texture {
        let pixels = (0..size * size)
            .map(|i| grey(((i % size + i / size) % 2) as f32))
            .collect();
        Texture::from_linear_rgb(size, size, pixels).unwrap()
    }

    fn mean(level: &Level) -> Vec3 {
        level.texels.iter().copied().sum::<Vec3>() / level.texels.len() as f32
    }

    /// CRC-32 as used by PNG chunks (reflected polynomial 0xEDB88320).
    fn crc32(bytes: &[u8]) -> u32 {
        let mut crc = !0_u32;
        for &byte in bytes {
            crc ^= u32::from(byte);
            for _ in 0..8 {
                crc = if crc & 1 == 1 {
                    (crc >> 1) ^ 0xEDB8_8320
                } else {
                    crc >> 1
                };
            }
        }
        !crc
    }

    fn png_bytes(width: u32, height: u32, rgb: &[u8]) -> Vec<u8> {
        let mut bytes = Vec::new();
        PngEncoder::new(&mut bytes)
            .write_image(rgb, width, height, ExtendedColorType::Rgb8)
            .unwrap();
        bytes
    }

    /// A valid 1×1 PNG whose IHDR (with a correct CRC) claims another size.
    fn png_claiming(width: u32, height: u32) -> Vec<u8> {
        let mut bytes = png_bytes(1, 1, &[1, 2, 3]);
        // Signature (8), IHDR length (4), "IHDR" (4), then width and height.
        assert_eq!(&bytes[12..16], b"IHDR");
        let stored_crc = u32::from_be_bytes(bytes[29..33].try_into().unwrap());
        assert_eq!(
            crc32(&bytes[12..29]),
            stored_crc,
            "CRC-32 helper disagrees with the encoder"
        );
        bytes[16..20].copy_from_slice(&width.to_be_bytes());
        bytes[20..24].copy_from_slice(&height.to_be_bytes());
        let crc = crc32(&bytes[12..29]);
        bytes[29..33].copy_from_slice(&crc.to_be_bytes());
        bytes
    }

    #[test]
    fn constant_texture_samples_to_the_constant_everywhere() {
        let colour = Vec3::new(0.2, 1.5, 7.0);
        let texture = Texture::from_linear_rgb(7, 5, vec![colour; 35]).unwrap();
        for u in [-3.7, -0.01, 0.0, 0.3, 0.999, 1.0, 12.25] {
            for v in [-1.0, 0.0, 0.1, 0.5, 1.0, 2.0] {
                for footprint in [0.0, 1e-3, 0.05, 0.3, 1.0, 100.0, f32::NAN, -1.0] {
                    assert_close(texture.sample(u, v, footprint), colour, 1e-5);
                }
            }
        }
    }

    #[test]
    fn bilinear_blends_linearly_between_texel_centres() {
        let (a, b) = (Vec3::new(1.0, 0.0, 2.0), Vec3::new(0.0, 4.0, 6.0));
        let texture = Texture::from_linear_rgb(2, 1, vec![a, b]).unwrap();
        // Texel centres are at u = 0.25 and 0.75.
        assert_close(texture.sample(0.25, 0.5, 0.0), a, 1e-6);
        assert_close(texture.sample(0.75, 0.5, 0.0), b, 1e-6);
        assert_close(texture.sample(0.375, 0.5, 0.0), a * 0.75 + b * 0.25, 1e-6);
        assert_close(texture.sample(0.5, 0.5, 0.0), (a + b) * 0.5, 1e-6);
        assert_close(texture.sample(0.625, 0.5, 0.0), a * 0.25 + b * 0.75, 1e-6);
    }

    #[test]
    fn u_wraps_across_the_seam() {
        let (a, b) = (grey(1.0), grey(3.0));
        let texture = Texture::from_linear_rgb(2, 1, vec![a, b]).unwrap();
        let average = (a + b) * 0.5;
        assert_close(texture.sample(0.0, 0.5, 0.0), average, 1e-6);
        assert_close(texture.sample(1.0, 0.5, 0.0), average, 1e-6);
        assert_close(texture.sample(-2.0, 0.5, 0.0), average, 1e-6);
        // A quarter texel past the seam, on either side.
        assert_close(texture.sample(0.125, 0.5, 0.0), a * 0.75 + b * 0.25, 1e-6);
        assert_close(texture.sample(-0.125, 0.5, 0.0), a * 0.25 + b * 0.75, 1e-6);
        assert_close(texture.sample(1.25, 0.5, 0.0), a, 1e-6);
    }

    #[test]
    fn v_clamps_to_the_edge() {
        let (top, bottom) = (grey(2.0), grey(10.0));
        let texture = Texture::from_linear_rgb(1, 2, vec![top, bottom]).unwrap();
        for v in [-5.0, -0.1, 0.0, 0.25] {
            assert_close(texture.sample(0.5, v, 0.0), top, 1e-6);
        }
        for v in [0.75, 1.0, 1.5, 40.0] {
            assert_close(texture.sample(0.5, v, 0.0), bottom, 1e-6);
        }
        assert_close(texture.sample(0.5, 0.5, 0.0), grey(6.0), 1e-6);
    }

    #[test]
    fn mip_levels_preserve_the_mean_for_power_of_two_sizes() {
        let texture = noise(16, 8);
        let sizes: Vec<_> = texture.levels.iter().map(|l| (l.width, l.height)).collect();
        assert_eq!(sizes, [(16, 8), (8, 4), (4, 2), (2, 1), (1, 1)]);
        let base = mean(&texture.levels[0]);
        for level in &texture.levels {
            assert_close(mean(level), base, 1e-5);
        }
    }

    #[test]
    fn mip_levels_of_odd_sizes_shrink_to_one_texel_and_keep_the_mean() {
        let texture = noise(5, 3);
        let sizes: Vec<_> = texture.levels.iter().map(|l| (l.width, l.height)).collect();
        assert_eq!(sizes, [(5, 3), (2, 1), (1, 1)]);
        let base = mean(&texture.levels[0]);
        for level in &texture.levels {
            assert_close(mean(level), base, 1e-5);
        }
        assert_eq!(
            Texture::from_linear_rgb(1, 1, vec![grey(1.0)])
                .unwrap()
                .levels
                .len(),
            1
        );
    }

    #[test]
    fn large_footprint_on_a_checkerboard_gives_its_mean() {
        let texture = checkerboard(64);
        for footprint in [1.0, 0.5, 10.0, f32::INFINITY] {
            assert_close(texture.sample(0.3, 0.7, footprint), grey(0.5), 1e-5);
        }
    }

    #[test]
    fn footprint_of_one_texel_or_less_is_bilinear_at_full_resolution() {
        let texture = checkerboard(64);
        // Texel (0, 0) is black and texel (1, 0) is white.
        let (black_u, white_u, v) = (0.5 / 64.0, 1.5 / 64.0, 0.5 / 64.0);
        for footprint in [1.0 / 64.0, 1e-4, 0.0, -1.0, f32::NAN] {
            assert_close(texture.sample(black_u, v, footprint), grey(0.0), 1e-6);
            assert_close(texture.sample(white_u, v, footprint), grey(1.0), 1e-6);
        }
    }

    #[test]
    fn footprint_between_levels_blends_them() {
        // Level 0 is 1 at a white texel centre; every level-1 texel is 0.5.
        let texture = checkerboard(64);
        let footprint = std::f32::consts::SQRT_2 / 64.0; // λ = 0.5
        assert_close(
            texture.sample(1.5 / 64.0, 0.5 / 64.0, footprint),
            grey(0.75),
            1e-5,
        );
    }

    #[test]
    fn non_finite_coordinates_give_black() {
        let texture = Texture::from_linear_rgb(1, 1, vec![grey(1.0)]).unwrap();
        for (u, v) in [
            (f32::NAN, 0.5),
            (0.5, f32::NAN),
            (f32::INFINITY, 0.5),
            (0.5, f32::NEG_INFINITY),
        ] {
            assert_eq!(texture.sample(u, v, 0.0), Vec3::ZERO);
        }
    }

    #[test]
    fn from_linear_rgb_rejects_bad_sizes() {
        for (width, height, len) in [(0, 1, 0), (1, 0, 0), (2, 2, 3), (2, 2, 5)] {
            let error = Texture::from_linear_rgb(width, height, vec![Vec3::ZERO; len]).unwrap_err();
            assert!(
                matches!(error, TextureError::InvalidSize { .. }),
                "{error:?}"
            );
        }
    }

    #[test]
    fn equirect_uv_of_the_axes() {
        let cases = [
            (Vec3::Z, (0.5, 0.5)),
            (Vec3::NEG_X, (0.75, 0.5)),
            (Vec3::X, (0.25, 0.5)),
            (Vec3::Y, (0.5, 0.0)),
            (Vec3::NEG_Y, (0.5, 1.0)),
        ];
        for (direction, (u, v)) in cases {
            let (actual_u, actual_v) = equirect_uv(direction);
            assert!((actual_v - v).abs() < 1e-6, "v of {direction}: {actual_v}");
            // At the poles longitude is arbitrary; elsewhere it must match.
            if direction.y == 0.0 {
                assert!((actual_u - u).abs() < 1e-6, "u of {direction}: {actual_u}");
            }
        }
        // −z is on the seam, u = 0 or 1 (the same column once u wraps).
        let (u, v) = equirect_uv(Vec3::NEG_Z);
        assert!(u.abs() < 1e-6 || (u - 1.0).abs() < 1e-6, "u of -z: {u}");
        assert!((v - 0.5).abs() < 1e-6);
        // A slightly over-long vector still gives a valid v.
        assert_eq!(equirect_uv(Vec3::new(0.0, 1.000_001, 0.0)).1, 0.0);
    }

    #[test]
    fn loads_an_8_bit_png_as_linear_light() {
        let dir = ScratchDir::new("png8");
        let path = dir.file("grey.png");
        let rgb = [188, 188, 188, 0, 255, 10];
        RgbImage::from_raw(2, 1, rgb.to_vec())
            .unwrap()
            .save(&path)
            .unwrap();
        let texture = Texture::load(&path).unwrap();
        assert_eq!((texture.width(), texture.height()), (2, 1));
        // sRGB 188 is linear 0.50289 (the exact EOTF; 0.5 is sRGB 187.5).
        assert_close(texture.levels[0].texels[0], grey(0.502_886), 1e-5);
        assert_close(texture.levels[0].texels[0], grey(0.5), 3e-3);
        assert_close(
            texture.levels[0].texels[1],
            Vec3::new(0.0, 1.0, 0.003_035_27),
            1e-6,
        );
    }

    #[test]
    fn loads_a_16_bit_png_and_drops_alpha() {
        let dir = ScratchDir::new("png16");
        let path = dir.file("grey16.png");
        let rgba: Vec<u16> = vec![32_768, 65_535, 0, 1_000];
        ImageBuffer::<image::Rgba<u16>, _>::from_raw(1, 1, rgba)
            .unwrap()
            .save(&path)
            .unwrap();
        let texel = Texture::load(&path).unwrap().levels[0].texels[0];
        // 32768/65535 = 0.500008 encodes linear 0.214052.
        assert_close(texel, Vec3::new(0.214_052, 1.0, 0.0), 1e-5);
    }

    #[test]
    fn loads_a_radiance_hdr_without_conversion() {
        let dir = ScratchDir::new("hdr");
        let path = dir.file("sky.hdr");
        let pixels = [
            Rgb([3.5, 0.25, 1.0]),
            Rgb([0.125, 0.5, 0.0]),
            Rgb([40.0, 40.0, 40.0]),
        ];
        let file = fs::File::create(&path).unwrap();
        HdrEncoder::new(std::io::BufWriter::new(file))
            .encode(&pixels, 3, 1)
            .unwrap();
        let texture = Texture::load(&path).unwrap();
        for (texel, pixel) in texture.levels[0].texels.iter().zip(&pixels) {
            let expected = Vec3::from_array(pixel.0);
            // RGBE keeps 8 mantissa bits relative to the largest channel.
            assert_close(*texel, expected, expected.max_element() / 128.0);
        }
    }

    #[test]
    fn missing_file_is_an_io_error_naming_the_path() {
        let dir = ScratchDir::new("missing");
        let path = dir.file("nowhere.png");
        let error = Texture::load(&path).unwrap_err();
        match &error {
            TextureError::Io {
                path: named,
                source,
            } => {
                assert_eq!(named, &path);
                assert_eq!(source.kind(), ErrorKind::NotFound);
            }
            other => panic!("expected an io error, got {other:?}"),
        }
        assert!(error.to_string().contains("nowhere.png"), "{error}");
    }

    #[test]
    fn truncated_png_is_a_decode_error_naming_the_path() {
        let dir = ScratchDir::new("truncated");
        let path = dir.file("cut.png");
        let rgb: Vec<u8> = (0..32 * 32 * 3).map(|i| (i * 7 % 251) as u8).collect();
        let bytes = png_bytes(32, 32, &rgb);
        fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
        let error = Texture::load(&path).unwrap_err();
        assert!(
            matches!(&error, TextureError::Decode { path: p, .. } if p == &path),
            "{error:?}"
        );
        assert!(error.to_string().contains("cut.png"), "{error}");
    }

    #[test]
    fn text_file_named_png_is_a_decode_error_naming_the_path() {
        let dir = ScratchDir::new("text");
        let path = dir.file("notes.png");
        fs::write(&path, "these are not the pixels you are looking for\n").unwrap();
        let error = Texture::load(&path).unwrap_err();
        assert!(
            matches!(&error, TextureError::Decode { path: p, .. } if p == &path),
            "{error:?}"
        );
        assert!(error.to_string().contains("notes.png"), "{error}");
    }

    #[test]
    fn oversized_png_is_rejected_with_its_dimensions() {
        let dir = ScratchDir::new("huge");
        let path = dir.file("huge.png");
        fs::write(&path, png_claiming(40_000, 40_000)).unwrap();
        let error = Texture::load(&path).unwrap_err();
        match &error {
            TextureError::TooLarge {
                path: named,
                dimensions,
            } => {
                assert_eq!(named, &path);
                assert_eq!(*dimensions, Some((40_000, 40_000)));
            }
            other => panic!("expected a too-large error, got {other:?}"),
        }
        let message = error.to_string();
        assert!(
            message.contains("huge.png") && message.contains("40000×40000"),
            "{message}"
        );
    }

    #[test]
    fn png_over_the_allocation_limit_is_rejected_before_decoding() {
        // 20000×20000 RGB8 is 1.2 GB: within the dimension limit, over 1 GiB.
        let dir = ScratchDir::new("heavy");
        let path = dir.file("heavy.png");
        fs::write(&path, png_claiming(20_000, 20_000)).unwrap();
        let error = Texture::load(&path).unwrap_err();
        assert!(
            matches!(
                error,
                TextureError::TooLarge {
                    dimensions: Some((20_000, 20_000)),
                    ..
                }
            ),
            "{error:?}"
        );
    }

    #[test]
    fn image_without_pixels_is_an_empty_error() {
        let dir = ScratchDir::new("empty");
        let path = dir.file("nothing.hdr");
        fs::write(&path, "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 0 +X 4\n").unwrap();
        let error = Texture::load(&path).unwrap_err();
        assert!(
            matches!(&error, TextureError::Empty { path: p } if p == &path),
            "{error:?}"
        );
    }

    #[test]
    fn loads_a_jpeg_as_linear_light() {
        let dir = ScratchDir::new("jpeg");
        let path = dir.file("grey.jpg");
        RgbImage::from_pixel(16, 16, Rgb([188, 188, 188]))
            .save(&path)
            .unwrap();
        let texture = Texture::load(&path).unwrap();
        // JPEG is lossy: allow a couple of code values either side of 188.
        assert_close(texture.sample(0.5, 0.5, 0.0), grey(0.502_886), 0.01);
    }
}
