//! Image textures: equirectangular sky panoramas and the accretion disk's image.
//!
//! A [`Texture`] holds linear-light Rec.709 RGB in `f32` together with a mip
//! pyramid, and is sampled with trilinear filtering. The horizontal coordinate
//! `u` wraps (it is an azimuth or a longitude); the vertical coordinate `v` is
//! clamped to the edge texels.

use std::fmt;
use std::io::ErrorKind;
use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};
use image::{ColorType, DynamicImage, ImageDecoder, ImageError, ImageReader, Limits};

use crate::color::srgb::srgb_to_linear;

/// Largest accepted width or height of a decoded image, in pixels.
const MAX_DIMENSION: u32 = 32_768;

/// Largest accepted size of the decoder's pixel buffer, in bytes (1 GiB).
const MAX_DECODE_BYTES: u64 = 1 << 30;

/// Largest accepted memory of one texture while it is built, in bytes (2 GiB): the
/// decoder's buffer, the RGB conversion, the `f32` copy and the mip levels, at their peak
/// (see [`memory_estimate`]).
pub const MAX_TEXTURE_BYTES: u64 = 2 << 30;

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
    /// The image's header declares more pixels than fit in [`MAX_TEXTURE_BYTES`] once the
    /// texture and its derived buffers are built. Found from the header, before any pixel
    /// is decoded.
    #[error(
        "texture file {} ({width}×{height} pixels, {colour}) would need about {} of memory \
         with its decoded pixels, float copy and mip levels; the limit is {} a texture",
        path.display(),
        describe_bytes(*bytes),
        describe_bytes(MAX_TEXTURE_BYTES)
    )]
    TooMuchMemory {
        /// The file that was being loaded.
        path: PathBuf,
        /// The image's width.
        width: u32,
        /// The image's height.
        height: u32,
        /// The image's pixel format as decoded, e.g. "8-bit grey".
        colour: &'static str,
        /// The estimated peak memory of building the texture, in bytes.
        bytes: u64,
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

/// A number of bytes in GiB (or MiB below 1 GiB), with one decimal.
fn describe_bytes(bytes: u64) -> String {
    if bytes >= 1 << 30 {
        format!("{:.1} GiB", bytes as f64 / f64::from(1u32 << 30))
    } else {
        format!("{:.1} MiB", bytes as f64 / f64::from(1u32 << 20))
    }
}

/// Most taps [`Texture::sample_footprint`] takes along a long footprint.
pub const MAX_TAPS: usize = 8;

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
    /// Only regular files are read: a FIFO or a device is a [`TextureError::Io`]
    /// error, found before the file is opened.
    /// Images wider or taller than 32768 pixels, or whose decoded pixel data
    /// would exceed 1 GiB, are rejected with [`TextureError::TooLarge`], and
    /// images whose texture would take more than [`MAX_TEXTURE_BYTES`] while
    /// it is built (see [`memory_estimate`]) with
    /// [`TextureError::TooMuchMemory`], all before their pixels are allocated.
    /// The texture itself then takes about 16 bytes per pixel (12 for the
    /// `f32` RGB, a third more for the mips).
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

    /// The mean colour of the whole image (its coarsest mip level).
    pub fn mean(&self) -> Vec3 {
        self.levels[self.levels.len() - 1].texels[0]
    }

    /// Samples the texture over the footprint spanned by the steps `a` and `b` (in texture
    /// coordinates) around `uv`: up to [`MAX_TAPS`] trilinear taps spread along the
    /// footprint's long axis, each from the mip level of the footprint's short axis (or of
    /// the long axis shared among the taps, whichever is coarser). A round footprint is one
    /// trilinear tap; a long thin one, as on a disk seen at a grazing angle, keeps its
    /// detail across and is averaged along. Wrapping and clamping as in [`Texture::sample`].
    pub fn sample_footprint(&self, uv: Vec2, a: Vec2, b: Vec2) -> Vec3 {
        let texels = Vec2::new(self.width() as f32, self.height() as f32);
        let (a_length, b_length) = ((a * texels).length(), (b * texels).length());
        let (major, major_length, minor_length) = if a_length >= b_length {
            (a, a_length, b_length)
        } else {
            (b, b_length, a_length)
        };
        let taps = if minor_length > 0.0 {
            (major_length / minor_length)
                .ceil()
                .clamp(1.0, MAX_TAPS as f32) as usize
        } else {
            MAX_TAPS
        };
        let per_tap = minor_length.max(major_length / taps as f32);
        let footprint = per_tap / self.width() as f32;
        let step = 1.0 / taps as f32;
        let sum: Vec3 = (0..taps)
            .map(|i| {
                let at = uv + major * ((i as f32 + 0.5) * step - 0.5);
                self.sample(at.x, at.y, footprint)
            })
            .sum();
        sum * step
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
        // Exactly sized (a collected `flat_map` would grow by doubling, up to twice the
        // memory `memory_estimate` counts).
        let mut texels = Vec::with_capacity(rows.len() * columns.len());
        texels.extend(
            rows.iter()
                .flat_map(|row| columns.iter().map(move |column| self.box_mean(row, column))),
        );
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

/// Decodes the image at `path` within the decoding and memory limits, which are checked
/// against its header before any pixel is decoded.
fn decode(path: &Path) -> Result<DynamicImage, TextureError> {
    let io_error = |source| TextureError::Io {
        path: path.to_owned(),
        source,
    };
    crate::input::require_regular_file(path).map_err(io_error)?;
    let mut reader = ImageReader::open(path)
        .and_then(ImageReader::with_guessed_format)
        .map_err(io_error)?;
    reader.limits(decode_limits(Some(MAX_DIMENSION)));
    let decoder = reader
        .into_decoder()
        .map_err(|error| classify(path, error))?;
    let (width, height) = decoder.dimensions();
    let colour = decoder.color_type();
    let bytes = memory_estimate(width, height, colour);
    if bytes > MAX_TEXTURE_BYTES {
        return Err(TextureError::TooMuchMemory {
            path: path.to_owned(),
            width,
            height,
            colour: describe_colour(colour),
            bytes,
        });
    }
    if decoder.total_bytes() > MAX_DECODE_BYTES {
        return Err(TextureError::TooLarge {
            path: path.to_owned(),
            dimensions: Some((width, height)),
        });
    }
    DynamicImage::from_decoder(decoder).map_err(|error| classify(path, error))
}

/// The peak memory, in bytes, of building a texture from a `width`×`height` image that
/// decodes as `colour`: the largest of the three stages [`Texture::load`] goes through,
///
/// 1. the decoder's buffer and its conversion to RGB of the same depth (8-bit, 16-bit or
///    `f32`; none when it already is),
/// 2. that RGB buffer and the `f32` RGB copy of level 0 (12 bytes a pixel),
/// 3. the `f32` level 0 and every mip level above it (about a third more).
///
/// For 8-bit images that is 16 bytes a pixel, for 16-bit ones 18, for HDR ones 24.
pub fn memory_estimate(width: u32, height: u32, colour: ColorType) -> u64 {
    const TEXEL: u64 = 12;
    let pixels = u64::from(width) * u64::from(height);
    let decoded = u64::from(colour.bytes_per_pixel());
    let rgb_type = match colour {
        ColorType::Rgb32F | ColorType::Rgba32F => ColorType::Rgb32F,
        ColorType::L16 | ColorType::La16 | ColorType::Rgb16 | ColorType::Rgba16 => ColorType::Rgb16,
        _ => ColorType::Rgb8,
    };
    let rgb = u64::from(rgb_type.bytes_per_pixel());
    // Converting to RGB keeps the decoded buffer until the copy is made; an RGB image is
    // taken over as it is.
    let conversion = if rgb_type == colour {
        pixels * decoded
    } else {
        pixels * (decoded + rgb)
    };
    let copy = pixels * (rgb + TEXEL);
    let mips = TEXEL * mip_texels(width, height);
    conversion.max(copy).max(mips)
}

/// Texels of a `width`×`height` level and every mip level above it, as
/// [`Level::halved`] makes them.
fn mip_texels(width: u32, height: u32) -> u64 {
    let (mut width, mut height) = (u64::from(width.max(1)), u64::from(height.max(1)));
    let mut total = width * height;
    while width > 1 || height > 1 {
        width = (width / 2).max(1);
        height = (height / 2).max(1);
        total += width * height;
    }
    total
}

/// A decoder's pixel format in words.
fn describe_colour(colour: ColorType) -> &'static str {
    match colour {
        ColorType::L8 => "8-bit grey",
        ColorType::La8 => "8-bit grey and alpha",
        ColorType::Rgb8 => "8-bit RGB",
        ColorType::Rgba8 => "8-bit RGBA",
        ColorType::L16 => "16-bit grey",
        ColorType::La16 => "16-bit grey and alpha",
        ColorType::Rgb16 => "16-bit RGB",
        ColorType::Rgba16 => "16-bit RGBA",
        ColorType::Rgb32F => "32-bit float RGB",
        ColorType::Rgba32F => "32-bit float RGBA",
        _ => "an unusual pixel format",
    }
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
mod tests;
