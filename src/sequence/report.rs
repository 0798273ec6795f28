//! What a sequence will render, as plain data: the facts `lensing check` prints (its timing,
//! the camera's extent with the frames where it is reached, how the observer moves and how
//! fast, the sky's shift, the look, the files each output writes, the video commands) and
//! the warnings about things that are allowed but probably not meant. [`SequenceReport`]
//! computes them from a [`Sequence`]; the command line only turns them into words.

use std::fmt;
use std::ops::Range;
use std::path::PathBuf;

use glam::DVec3;

pub use super::MemoryNeed;
use super::camera_path::to_spherical;
pub use super::cost::RayCount;
use super::{CameraMotion, FrameRange, MotionBlur, Sequence, ViewSet};
use crate::color::tone::ToneMap;
use crate::encode::gif::playing_rate;
use crate::encode::video::{find_ffprobe, padded_size};
use crate::encode::{FrameRate, Output, OutputKind};
use crate::error::Error;
use crate::render::bloom::Bloom;
use crate::render::look::Look;
use crate::render::{Sampling, View};
use crate::scene::sky::SkyKind;
use crate::spacetime::static_blueshift;

/// Everything `lensing check` says of a sequence.
#[derive(Clone, Debug, PartialEq)]
pub struct SequenceReport {
    /// How many frames, how fast, how long.
    pub timing: Timing,
    /// Width and height of each view in pixels.
    pub resolution: (u32, u32),
    /// Samples per pixel.
    pub sampling: Sampling,
    /// The motion blur, if the sequence has it.
    pub motion_blur: Option<MotionBlur>,
    /// Where the camera goes.
    pub camera: CameraExtent,
    /// Whether each frame has a second view, and which.
    pub views: Views,
    /// How the observer moves: the camera's, then a comparison's second observer.
    pub motions: Vec<MotionReport>,
    /// The gravity strengths seen, least and greatest.
    pub gravity: Span,
    /// Whether the sky is seen shifted, and by how much.
    pub sky_shift: SkyShift,
    /// How 8-bit outputs show the film.
    pub look: LookReport,
    /// What each output writes, in the file's order.
    pub outputs: Vec<OutputReport>,
    /// The rays a run of the frames reported traces.
    pub rays: RayCount,
    /// The memory a run of the frames reported holds at once, and the most it may.
    pub memory: MemoryNeed,
    /// Things allowed but probably not meant.
    pub warnings: Vec<Warning>,
}

/// The frame count and the rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Number of frames.
    pub frames: u32,
    /// The exact frame rate.
    pub fps: FrameRate,
    /// The sequence's length, frames / fps.
    pub seconds: f64,
    /// The NTSC rate N·1000/1001 that a decimal `fps` such as 29.97 resembles without being
    /// it ([`FrameRate::nearby_ntsc`]).
    pub ntsc: Option<FrameRate>,
}

/// A quantity at one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct At {
    /// Its value.
    pub value: f64,
    /// The frame, counted from 0.
    pub frame: u32,
}

/// The least and greatest of a quantity over the frames, each at the first frame where it
/// occurs (values equal but for rounding, within 1e-9 relative, count as the same).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extent {
    /// The least value.
    pub least: At,
    /// The greatest value.
    pub greatest: At,
}

/// The least and greatest of a quantity over the frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span {
    /// The least value.
    pub least: f64,
    /// The greatest value.
    pub greatest: f64,
}

/// The camera path's real extent (of the rig's centre for a stereo camera).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraExtent {
    /// The position at frame 0.
    pub start: DVec3,
    /// The position at the last frame.
    pub end: DVec3,
    /// The last frame.
    pub last_frame: u32,
    /// Distance from the hole, in r_s.
    pub radius: Extent,
    /// Elevation above the disk plane in degrees (negative below it).
    pub elevation: Extent,
    /// The azimuth swept round the hole from frame 0 to the last, in degrees,
    /// counter-clockwise seen from +y (negative: clockwise), unwrapped frame to frame.
    pub azimuth_swept: f64,
    /// The vertical field of view in degrees (of the main view).
    pub field_of_view: Span,
}

/// What each frame shows besides the main view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Views {
    /// One view.
    One,
    /// A stereo pair whose eyes are `baseline` r_s apart.
    Stereo {
        /// The distance between the eyes.
        baseline: f64,
    },
    /// A second view beside the first: another scene or another observer's motion.
    Comparison,
}

/// How one observer moves, and how fast past the static observer at its place.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionReport {
    /// Whether this is a comparison's second observer (else the camera's).
    pub comparison: bool,
    /// The kind of motion.
    pub motion: CameraMotion,
    /// Its speed in units of c over the frames.
    pub speed: Extent,
}

/// How the sky is seen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SkyShift {
    /// The sky is black or a grid: there is no light to shift.
    NoLight,
    /// As from far away, at rest (`scene.sky_shift: false`).
    Off,
    /// Shifted by the well and the motion: `static_shift` is the shift 1/sqrt(1 − s/r) a
    /// static observer on the path sees (of the first view: the main camera or the left
    /// eye), which each ray's Doppler factor multiplies.
    On {
        /// The static observer's shift over the frames.
        static_shift: Extent,
    },
}

/// How 8-bit outputs show the film.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LookReport {
    /// The metering percentile, or `None` for a fixed exposure.
    pub auto_exposure: Option<f32>,
    /// Saturation (1 unchanged).
    pub saturation: f32,
    /// The tone curve.
    pub tone_map: ToneMap,
    /// Bloom, if on.
    pub bloom: Option<Bloom>,
}

/// The files one output writes, and how.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputReport {
    /// The path as written, frame numbers as a run of `#`.
    pub pattern: String,
    /// For a GIF or a video, which: one file holds every frame.
    pub one_file: Option<OneFile>,
    /// Each image's files (one image, or a stereo pair's two with the `Separate` layout).
    pub files: Vec<Files>,
    /// For a GIF that cannot play at its rate, the rate it plays at.
    pub gif_rate: Option<GifRate>,
    /// For a video, how it is encoded.
    pub video: Option<VideoReport>,
    /// For a numbered PNG sequence, the ffmpeg command that makes a video of each image's
    /// files.
    pub ffmpeg: Vec<FfmpegCommand>,
    /// The files of the asked frames, if a range was asked for.
    pub range: Option<RangeFiles>,
}

/// Which kind of one file for every frame an output is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OneFile {
    /// An animated GIF.
    Gif,
    /// An MP4 or WebM video.
    Video,
}

/// The first and last file of a run of frames (the same file for a still, a GIF or a
/// video).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Files {
    /// The first frame's file.
    pub first: PathBuf,
    /// The last frame's file.
    pub last: PathBuf,
}

/// The files a range of frames writes (numbered from the output's `start_number`, while
/// frames count from 0; a GIF or a video of part of the frames is named for them).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RangeFiles {
    /// The frames.
    pub frames: Range<u32>,
    /// Each image's files.
    pub files: Vec<Files>,
}

/// A GIF whose delays, whole hundredths of a second of at least 2, make it play at another
/// rate than its frames'.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GifRate {
    /// The sequence's rate.
    pub fps: FrameRate,
    /// The rate it plays at.
    pub plays_at: f64,
}

/// A video output's encoding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VideoReport {
    /// ffmpeg's name of the encoder.
    pub encoder: &'static str,
    /// Constant quality on the encoder's CRF scale.
    pub crf: u8,
    /// The size of each picture as rendered (both views, for a layout that joins them).
    pub size: (u32, u32),
    /// The size encoded: `size` padded to even sides with black, as yuv420p needs.
    pub padded: (u32, u32),
}

/// The ffmpeg command that turns a numbered PNG sequence into an H.264 video.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FfmpegCommand {
    /// The sequence's exact rate.
    pub fps: FrameRate,
    /// The number of the first file.
    pub start_number: u32,
    /// The files as a printf pattern (`out/shot.%04d.png`).
    pub input: String,
    /// The video to write (`out/shot.mp4`).
    pub output: String,
}

/// The quality ffmpeg commands ask of libx264 (visually lossless for most pictures).
pub const FFMPEG_CRF: u8 = 18;

impl fmt::Display for FfmpegCommand {
    /// The command line.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "ffmpeg -framerate {} -start_number {} -i {} -vf pad=ceil(iw/2)*2:ceil(ih/2)*2 \
             -c:v libx264 -pix_fmt yuv420p -crf {FFMPEG_CRF} {}",
            self.fps, self.start_number, self.input, self.output
        )
    }
}

/// Something a sequence file allows but probably does not mean.
#[derive(Clone, Debug, PartialEq)]
pub enum Warning {
    /// A `FreeFall` observer on a camera path that moves outwards somewhere: the observer
    /// is drawn falling inwards there all the same.
    FreeFallOutwards {
        /// The field that sets the motion: `camera.motion` or `camera.compare_motion`.
        field: &'static str,
        /// The stretches of frames (first, last) over which the path's radius grows.
        stretches: Vec<(u32, u32)>,
    },
    /// Videos are written but ffprobe is not on PATH: each finished video is checked only
    /// by its container's signature and its size, not read back.
    VideosNotReadBack,
}

/// Most stretches of frames a warning names; the rest are counted.
const STRETCHES_NAMED: usize = 4;

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Warning::FreeFallOutwards { field, stretches } => {
                let mut named: Vec<String> = stretches
                    .iter()
                    .take(STRETCHES_NAMED)
                    .map(|(first, last)| format!("from frame {first} to frame {last}"))
                    .collect();
                if stretches.len() > STRETCHES_NAMED {
                    named.push(format!("{} more times", stretches.len() - STRETCHES_NAMED));
                }
                let stretches = match named.split_last() {
                    Some((last, rest)) if !rest.is_empty() => {
                        format!("{} and {last}", rest.join(", "))
                    }
                    _ => named.concat(),
                };
                write!(
                    f,
                    "{field} is FreeFall, a fall inwards from rest at infinity, but the camera \
                     path moves outwards {stretches}; the observer is drawn falling inwards \
                     there all the same (a fall's path only comes in, as a dolly towards the \
                     hole does)"
                )
            }
            Warning::VideosNotReadBack => write!(
                f,
                "ffprobe is not on PATH, so each video written is checked only by its \
                 container's signature and its size, not read back (frames, size); install \
                 ffprobe (it comes with ffmpeg) for the full check"
            ),
        }
    }
}

impl SequenceReport {
    /// The report of `sequence`, with the files the frames `range` write if a range is
    /// given (refused past the sequence's end, as [`Sequence::frame_range`] refuses it).
    pub fn new(sequence: &Sequence, range: Option<FrameRange>) -> Result<SequenceReport, Error> {
        let range = match range {
            Some(asked) => Some(sequence.frame_range(Some(asked))?),
            None => None,
        };
        let frames = sequence.frames();
        let samples = FrameSamples::of(sequence);
        let (width, height) = resolution(sequence);
        let fps = sequence.fps();
        Ok(SequenceReport {
            timing: Timing {
                frames,
                fps,
                seconds: f64::from(frames) / fps.as_f64(),
                ntsc: fps.nearby_ntsc(),
            },
            resolution: (width, height),
            sampling: sampling(sequence),
            motion_blur: sequence.motion_blur().copied(),
            camera: camera_extent(sequence, &samples),
            views: match sequence.view_set() {
                ViewSet::One => Views::One,
                ViewSet::Stereo(rig) => Views::Stereo {
                    baseline: rig.baseline(),
                },
                ViewSet::Comparison(_) => Views::Comparison,
            },
            motions: motions(sequence)
                .into_iter()
                .enumerate()
                .map(|(view, (_, motion))| MotionReport {
                    comparison: view == 1,
                    motion,
                    speed: Extent::of(samples.speeds.iter().map(|speeds| speeds[view])),
                })
                .collect(),
            gravity: Span::of(samples.gravity.iter().copied()),
            sky_shift: match sky_of(&sequence.frame(0).views[0]) {
                None => SkyShift::NoLight,
                Some(false) => SkyShift::Off,
                Some(true) => SkyShift::On {
                    static_shift: Extent::of(samples.static_shift.iter().copied()),
                },
            },
            look: look_report(sequence.look()),
            outputs: sequence
                .outputs()
                .iter()
                .map(|output| output_report(sequence, output, range.as_ref()))
                .collect(),
            rays: sequence.rays(&range.clone().unwrap_or(0..sequence.frames())),
            memory: sequence.memory_needed(
                range
                    .as_ref()
                    .map_or(sequence.frames(), |r| r.end - r.start),
            ),
            warnings: warnings(sequence),
        })
    }
}

/// The warnings about `sequence`: things it allows but probably does not mean.
pub fn warnings(sequence: &Sequence) -> Vec<Warning> {
    let mut warnings = free_fall_warnings(sequence);
    let videos = sequence
        .outputs()
        .iter()
        .any(|output| matches!(output.kind(), OutputKind::Video(_)));
    if videos && find_ffprobe().is_none() {
        warnings.push(Warning::VideosNotReadBack);
    }
    warnings
}

/// The warnings of `FreeFall` observers on paths that move outwards.
fn free_fall_warnings(sequence: &Sequence) -> Vec<Warning> {
    let radii: Vec<f64> = (0..sequence.frames())
        .map(|i| sequence.camera_path().at(f64::from(i)).position.length())
        .collect();
    let stretches = outward_stretches(&radii);
    if stretches.is_empty() {
        return Vec::new();
    }
    let mut fields: Vec<&'static str> = motions(sequence)
        .into_iter()
        .filter(|(_, motion)| *motion == CameraMotion::FreeFall)
        .map(|(field, _)| field)
        .collect();
    fields.dedup();
    fields
        .into_iter()
        .map(|field| Warning::FreeFallOutwards {
            field,
            stretches: stretches.clone(),
        })
        .collect()
}

/// The stretches (first frame, last frame) over which `radii`, one per frame, grow from
/// each frame to the next by more than rounding.
fn outward_stretches(radii: &[f64]) -> Vec<(u32, u32)> {
    let mut stretches: Vec<(u32, u32)> = Vec::new();
    for (frame, pair) in (0..).zip(radii.windows(2)) {
        if !below(pair[0], pair[1]) {
            continue;
        }
        match stretches.last_mut() {
            Some((_, last)) if *last == frame => *last = frame + 1,
            _ => stretches.push((frame, frame + 1)),
        }
    }
    stretches
}

/// The observers whose motion the report gives, each with the field that sets its motion:
/// the camera's, and a comparison's second one (whose motion is the camera's where
/// `camera.compare_motion` does not set it).
fn motions(sequence: &Sequence) -> Vec<(&'static str, CameraMotion)> {
    let mut motions = vec![("camera.motion", sequence.motion())];
    if let ViewSet::Comparison(comparison) = sequence.view_set() {
        let field = if comparison.own_motion {
            "camera.compare_motion"
        } else {
            "camera.motion"
        };
        motions.push((field, comparison.motion));
    }
    motions
}

/// What the report reads of every frame, each frame evaluated once.
struct FrameSamples {
    /// The camera path's spherical position (r, polar°, azimuth°) at each frame (of the
    /// rig's centre).
    spherical: Vec<[f64; 3]>,
    /// The main view's field of view in degrees.
    fov: Vec<f64>,
    /// The main view's gravity strength.
    gravity: Vec<f64>,
    /// Each view's observer speed, for the observers of [`motions`].
    speeds: Vec<Vec<f64>>,
    /// The static observer's shift at the first view's camera.
    static_shift: Vec<f64>,
}

impl FrameSamples {
    fn of(sequence: &Sequence) -> FrameSamples {
        let observers = motions(sequence).len();
        let mut samples = FrameSamples {
            spherical: Vec::new(),
            fov: Vec::new(),
            gravity: Vec::new(),
            speeds: Vec::new(),
            static_shift: Vec::new(),
        };
        for index in 0..sequence.frames() {
            let pose = sequence.camera_path().at(f64::from(index));
            samples.spherical.push(to_spherical(pose.position));
            let frame = sequence.frame(index);
            let main = &frame.views[0];
            samples.fov.push(fov_degrees(main));
            samples.gravity.push(gravity(main));
            samples
                .speeds
                .push(frame.views[..observers].iter().map(speed).collect());
            samples
                .static_shift
                .push(static_blueshift(position(main).length(), gravity(main)));
        }
        samples
    }
}

/// Where the camera path goes: its ends, its radius and elevation with the frames where
/// they are least and greatest, the azimuth it sweeps, and the field of view's range.
fn camera_extent(sequence: &Sequence, samples: &FrameSamples) -> CameraExtent {
    let last_frame = sequence.frames() - 1;
    let path = sequence.camera_path();
    let spherical = &samples.spherical;
    // Each step's change of azimuth taken the short way round, so a path through ±180°
    // sweeps on rather than jumping back.
    let azimuth_swept = spherical
        .windows(2)
        .map(|pair| {
            let step = pair[1][2] - pair[0][2];
            step - 360.0 * (step / 360.0).round()
        })
        .sum();
    CameraExtent {
        start: path.at(0.0).position,
        end: path.at(f64::from(last_frame)).position,
        last_frame,
        radius: Extent::of(spherical.iter().map(|&[r, _, _]| r)),
        elevation: Extent::of(spherical.iter().map(|&[_, polar, _]| 90.0 - polar)),
        azimuth_swept,
        field_of_view: Span::of(samples.fov.iter().copied()),
    }
}

/// What `output` writes, over the whole sequence and over `range` if given.
fn output_report(sequence: &Sequence, output: &Output, range: Option<&Range<u32>>) -> OutputReport {
    let frames = sequence.frames();
    let one_file = match output.kind() {
        OutputKind::Gif(_) => Some(OneFile::Gif),
        OutputKind::Video(_) => Some(OneFile::Video),
        OutputKind::Png { .. } | OutputKind::Exr(_) => None,
    };
    let gif_rate = match output.kind() {
        OutputKind::Gif(gif) => {
            let plays_at = playing_rate(gif.fps, frames as usize);
            let fps = gif.fps.as_f64();
            ((plays_at - fps).abs() > 1e-6 * fps && fps > 50.0).then_some(GifRate {
                fps: gif.fps,
                plays_at,
            })
        }
        _ => None,
    };
    let video = match output.kind() {
        OutputKind::Video(video) => {
            let (width, height) = resolution(sequence);
            let size = output.image_size(width, height);
            Some(VideoReport {
                encoder: video.codec.encoder(),
                crf: video.quality,
                size,
                padded: padded_size(size.0, size.1),
            })
        }
        _ => None,
    };
    let ffmpeg = match output.kind() {
        OutputKind::Png { .. } if frames > 1 => output
            .printf_patterns()
            .into_iter()
            .map(|input| ffmpeg_command(input, output.start_number(), sequence.fps()))
            .collect(),
        _ => Vec::new(),
    };
    OutputReport {
        pattern: output.pattern(),
        one_file,
        files: files(output, &(0..frames)),
        gif_rate,
        video,
        ffmpeg,
        range: range.map(|range| RangeFiles {
            frames: range.clone(),
            files: files(&output.for_frames(range, frames), range),
        }),
    }
}

/// The first and last files of each image of `output` that `frames` (not empty) write.
fn files(output: &Output, frames: &Range<u32>) -> Vec<Files> {
    let first = output.files(frames.start);
    let last = output.files(frames.end - 1);
    first
        .into_iter()
        .zip(last)
        .map(|(first, last)| Files { first, last })
        .collect()
}

/// The ffmpeg command for the PNG files `input` (a printf pattern) numbered from
/// `start_number`: the video is named after the files' stem (`out/shot.%04d.png` →
/// `out/shot.mp4`, `out/%04d.png` → `out/video.mp4`).
fn ffmpeg_command(input: String, start_number: u32, fps: FrameRate) -> FfmpegCommand {
    let stem = input.split('%').next().unwrap_or_default();
    let stem = stem.trim_end_matches(['.', '_', '-']);
    let video = if stem.is_empty() || stem.ends_with('/') {
        format!("{stem}video")
    } else {
        stem.to_string()
    };
    FfmpegCommand {
        fps,
        start_number,
        output: format!("{video}.mp4"),
        input,
    }
}

/// Whether `a` is below `b` by more than rounding (1e-9 relative).
fn below(a: f64, b: f64) -> bool {
    a < b - 1e-9 * b.abs().max(1.0)
}

impl Extent {
    /// The extent of one value per frame, from frame 0 (NaN for no values).
    fn of(mut values: impl Iterator<Item = f64>) -> Extent {
        let first = values.next().unwrap_or(f64::NAN);
        let mut extent = Extent {
            least: At {
                value: first,
                frame: 0,
            },
            greatest: At {
                value: first,
                frame: 0,
            },
        };
        for (frame, value) in (1..).zip(values) {
            if below(value, extent.least.value) {
                extent.least = At { value, frame };
            }
            if below(extent.greatest.value, value) {
                extent.greatest = At { value, frame };
            }
        }
        extent
    }
}

impl Span {
    /// The least and greatest of `values`.
    fn of(values: impl Iterator<Item = f64>) -> Span {
        values.fold(
            Span {
                least: f64::INFINITY,
                greatest: f64::NEG_INFINITY,
            },
            |span, value| Span {
                least: span.least.min(value),
                greatest: span.greatest.max(value),
            },
        )
    }
}

// What the report reads of the sequence's settings and of a frame's views, in one place.

fn resolution(sequence: &Sequence) -> (u32, u32) {
    (sequence.settings().width(), sequence.settings().height())
}

fn sampling(sequence: &Sequence) -> Sampling {
    sequence.settings().sampling()
}

fn position(view: &View) -> DVec3 {
    view.camera().position()
}

fn fov_degrees(view: &View) -> f64 {
    2.0 * view.camera().tan_half_fov().atan().to_degrees()
}

fn gravity(view: &View) -> f64 {
    view.gravity()
}

/// The observer's speed past the static observer at its place, in units of c.
fn speed(view: &View) -> f64 {
    view.camera().boost().velocity().length()
}

/// Whether the view's sky is seen shifted; `None` for a sky with no light to shift (black,
/// or the grid).
fn sky_of(view: &View) -> Option<bool> {
    let sky = &view.scene().sky();
    (!matches!(sky.kind(), SkyKind::Black | SkyKind::Grid(_))).then_some(sky.is_shifted())
}

fn look_report(look: &Look) -> LookReport {
    LookReport {
        auto_exposure: look.auto_exposure(),
        saturation: look.saturation(),
        tone_map: look.tone_map(),
        bloom: look.bloom(),
    }
}

#[cfg(test)]
mod tests;
