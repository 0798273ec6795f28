//! Validates a parsed [`SequenceFile`] and builds what the renderer uses from it. Every
//! rule names its field, so errors read `file: scene.disk.inner: must be …, got …`.

mod camera;
mod look;
mod outputs;
mod overwrites;
mod scene;
mod tracks;

pub(crate) use camera::{camera_path, check_outside_horizon, check_table_serves, motion, stereo};
pub(crate) use look::look;
pub(crate) use outputs::{check_writable, outputs};
pub(crate) use scene::{integrator, scene};
pub(crate) use tracks::scene_tracks;

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::DVec3;

use super::schema::{AdaptiveConfig, SamplesConfig, SequenceFile, Vector};
use crate::encode::layout::Layout;
use crate::encode::{FrameRate, Output, OutputKind};
use crate::error::{Error, with_causes};
use crate::render::look::Look;
use crate::render::{Adaptive, PixelValue, Sampling, Settings, sample_window_bytes};
use crate::rules::{self, Checked};
use crate::scene::texture::Texture;
use crate::sequence::MotionBlur;

/// Largest frame count accepted.
pub(crate) const MAX_FRAMES: u32 = 1_000_000;
/// Most memory a render may plan to use for its films, in bytes.
pub(crate) const MAX_FILM_BYTES: u64 = 8 << 30;

/// Memory of one file's record in a run's manifest, its name included (a generous bound).
pub(crate) const MANIFEST_RECORD_BYTES: u64 = 400;

/// The file being built: for error messages and relative paths, and the texture files it
/// reads (for fingerprints).
pub(crate) struct Context<'a> {
    /// The RON file.
    pub file: &'a Path,
    /// The texture files read so far.
    textures: std::cell::RefCell<Vec<PathBuf>>,
}

pub(super) type Result<T> = std::result::Result<T, Error>;

impl<'a> Context<'a> {
    /// A context for building from `file`.
    pub(crate) fn new(file: &'a Path) -> Context<'a> {
        Context {
            file,
            textures: std::cell::RefCell::default(),
        }
    }

    /// The texture files read so far.
    pub(crate) fn textures(&self) -> Vec<PathBuf> {
        self.textures.borrow().clone()
    }

    pub(super) fn invalid(&self, field: &str, rule: impl fmt::Display) -> Error {
        Error::Invalid {
            file: self.file.to_path_buf(),
            field: field.to_string(),
            rule: rule.to_string(),
        }
    }

    /// The value `result` holds, or its error with its field put under `prefix`, as an
    /// error of this file.
    pub(super) fn checked<T>(&self, result: Checked<T>, prefix: &str) -> Result<T> {
        result.map_err(|e| {
            let e = e.under(prefix);
            self.invalid(&e.field, e.rule)
        })
    }

    /// The value `result` holds, or its error's rule as broken at `field`: for a rule of a
    /// constructor whose argument the file names otherwise.
    pub(super) fn checked_as<T>(&self, result: Checked<T>, field: &str) -> Result<T> {
        result.map_err(|e| self.invalid(field, e.rule))
    }

    pub(super) fn require(&self, ok: bool, field: &str, rule: impl fmt::Display) -> Result<()> {
        self.checked(rules::require(ok, field, rule), "")
    }

    /// `x` must be finite and within [low, high].
    pub(super) fn in_range(&self, x: f64, low: f64, high: f64, field: &str) -> Result<()> {
        self.checked(rules::in_range(x, (low, high), field), "")
    }

    pub(super) fn finite_vector(&self, v: Vector, field: &str) -> Result<DVec3> {
        self.checked(rules::finite_vector(DVec3::from_array(v), field), "")
    }

    /// A path in the RON file, resolved against the RON file's folder.
    fn input_path(&self, path: &str) -> PathBuf {
        let folder = self.file.parent().unwrap_or(Path::new(""));
        folder.join(path)
    }

    pub(super) fn texture(&self, path: &str, field: &str) -> Result<Arc<Texture>> {
        let path = self.input_path(path);
        self.textures.borrow_mut().push(path.clone());
        Texture::load(&path)
            .map(Arc::new)
            .map_err(|e| self.invalid(field, with_causes(&e)))
    }
}

/// Image size and sampling.
pub(crate) fn settings(ctx: &Context, file: &SequenceFile) -> Result<Settings> {
    let (width, height) = file.resolution;
    let passes = file.outputs.iter().any(writes_passes);
    ctx.checked(
        Settings::new(width, height, sampling(file.samples), passes),
        "",
    )
}

/// The sampling `samples:` describes (its rules are checked with the settings, see
/// [`Sampling::check`]).
pub(crate) fn sampling(config: SamplesConfig) -> Sampling {
    match config {
        SamplesConfig::Grid(samples) => Sampling::Grid(samples),
        SamplesConfig::Adaptive(AdaptiveConfig::Adaptive {
            min,
            max,
            threshold,
        }) => Sampling::Adaptive(Adaptive {
            min,
            max,
            threshold,
        }),
    }
}

/// Whether an output writes render passes besides the beauty image.
fn writes_passes(output: &super::schema::OutputConfig) -> bool {
    use super::schema::OutputConfig;
    use crate::encode::exr::ExrPass;
    matches!(output, OutputConfig::Exr { passes, .. } if passes.iter().any(|p| *p != ExrPass::Beauty))
}

/// The motion blur, for a sequence of `frames` frames: `None` for a still or without it.
pub(crate) fn motion_blur(
    ctx: &Context,
    file: &SequenceFile,
    frames: u32,
) -> Result<Option<MotionBlur>> {
    let Some(blur) = file.motion_blur else {
        return Ok(None);
    };
    let blur = ctx.checked(MotionBlur::new(blur.shutter, blur.samples), "motion_blur")?;
    Ok((frames > 1).then_some(blur))
}

/// Frame count and rate.
pub(crate) fn timing(ctx: &Context, file: &SequenceFile) -> Result<(u32, FrameRate)> {
    ctx.in_range(file.fps.as_f64(), 0.01, 1000.0, "fps")?;
    let frames = match (file.frames, file.duration) {
        (Some(_), Some(_)) => {
            return Err(ctx.invalid("duration", "give either frames or duration, not both"));
        }
        (Some(frames), None) => frames,
        (None, Some(duration)) => {
            ctx.in_range(duration, 0.0, 1e6, "duration")?;
            (duration * file.fps.as_f64()).round() as u32
        }
        (None, None) => 1,
    };
    ctx.require(
        (1..=MAX_FRAMES).contains(&frames),
        if file.frames.is_some() {
            "frames"
        } else {
            "duration"
        },
        format!("the sequence must have between 1 and {MAX_FRAMES} frames, got {frames}"),
    )?;
    Ok((frames, file.fps))
}

/// The memory a run holds at once, as [`memory_needed`] estimates it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MemoryNeed {
    /// Bytes in all.
    pub bytes: u64,
    /// Of those, the window of traced samples.
    pub samples: u64,
    /// The most a run may need ([`MAX_FILM_BYTES`]).
    pub limit: u64,
}

/// What a run of `frames` frames holds at once: per view the film and its arranged copy,
/// bloom's working images, the window of traced samples (which grows with the samples per
/// pixel), every frame of every GIF (8-bit RGB per pixel), and the manifest's record of
/// every file ([`MANIFEST_RECORD_BYTES`] each). With more than one frame, the next frame's
/// film per view too: it is rendered while the one before is written. Motion blur (`views`
/// is the number of views and whether they are blurred) adds its strata into the one film
/// as they are rendered, keeping 5 bytes a pixel for each pixel's range over them and
/// whether it moves. The frames
/// kept while a GIF or a video is made are on disk and read back one frame at a time, so
/// they need no more than the frames themselves.
pub(crate) fn memory_needed(
    settings: &Settings,
    frames: u32,
    (views, blurred): (u32, bool),
    outputs: &[Output],
    look: &Look,
) -> MemoryNeed {
    let view_pixels = u64::from(settings.width()) * u64::from(settings.height());
    let pixels = view_pixels * u64::from(views);
    // A blurred view keeps the range of each pixel over its strata while it is rendered,
    // and then whether it moves.
    let spread = if blurred { view_pixels * 5 } else { 0 };
    let bloom_images = if look.bloom().is_some() { 6 } else { 0 };
    let in_flight = u64::from(frames > 1);
    let films = pixels * (2 + in_flight) * std::mem::size_of::<PixelValue>() as u64
        + pixels * bloom_images * std::mem::size_of::<glam::Vec3>() as u64;
    // Every frame of a GIF, its images arranged (a gutter too), at a byte a channel.
    let gif_frame_bytes: u64 = outputs
        .iter()
        .filter(|o| matches!(o.kind(), OutputKind::Gif(_)))
        .map(|o| {
            let (width, height) = o.image_size(settings.width(), settings.height());
            let images = if views == 2 && o.layout() == Layout::Separate {
                2
            } else {
                1
            };
            u64::from(width) * u64::from(height) * 3 * images
        })
        .sum();
    let files: u64 = outputs
        .iter()
        .map(|o| o.files(0).len() as u64 * u64::from(frames))
        .sum();
    // A gutter widens an output's arranged copy of the films.
    let gutters = outputs
        .iter()
        .map(|o| {
            let (width, height) = o.image_size(settings.width(), settings.height());
            (u64::from(width) * u64::from(height)).saturating_sub(pixels)
        })
        .max()
        .unwrap_or(0)
        * std::mem::size_of::<PixelValue>() as u64;
    let samples = sample_window_bytes(settings);
    MemoryNeed {
        bytes: films
            + gutters
            + spread
            + samples
            + gif_frame_bytes * u64::from(frames)
            + files * MANIFEST_RECORD_BYTES,
        samples,
        limit: MAX_FILM_BYTES,
    }
}

/// Checks that what a run of `frames` frames holds at once ([`memory_needed`]) fits in
/// [`MAX_FILM_BYTES`].
pub(crate) fn check_memory(
    ctx: &Context,
    settings: &Settings,
    frames: u32,
    views: (u32, bool),
    outputs: &[Output],
    look: &Look,
) -> Result<()> {
    let need = memory_needed(settings, frames, views, outputs, look);
    ctx.require(
        need.bytes <= need.limit,
        "resolution",
        format!(
            "{}x{} with {} samples per pixel would need about {:.1} GB of memory for its \
             images ({:.1} GB of it for the traced samples), more than the {} GB allowed; \
             lower the resolution or the samples (or the GIF's frame count)",
            settings.width(),
            settings.height(),
            settings.sampling(),
            need.bytes as f64 / 1e9,
            need.samples as f64 / 1e9,
            need.limit >> 30
        ),
    )
}
