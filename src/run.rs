//! Renders the frames of a sequence through the one shared tracer and drives every output's
//! writer (begin, add each frame, finish).

use std::borrow::Cow;
use std::ops::Range;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use crate::camera::Camera;
use crate::color::tone::DisplayTransform;
use crate::encode::Output;
use crate::encode::layout::arrange;
use crate::encode::writer::{FrameImages, Writer};
use crate::error::Error;
use crate::render::{Film, Sampling, Settings, Stats, View, render_unless_stopped};
use crate::sequence::{FrameSpec, Sequence};
use crate::tracer::{TableBuild, TracerCache};

/// How far a run has got, reported after every frame rendered.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    /// Frames finished (rendered or skipped) so far.
    pub done: u32,
    /// Rays traced per second so far.
    pub rays_per_second: f64,
    /// The frame just rendered (numbered from 0).
    pub index: u32,
    /// Wall-clock seconds that frame took, its files written.
    pub seconds: f64,
    /// Rays traced for that frame.
    pub rays: u64,
    /// The ray tables built for that frame.
    pub tables: Vec<TableBuild>,
}

/// What a run did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    /// Frames rendered.
    pub frames: u32,
    /// Frames skipped because their files existed (`--resume`).
    pub skipped: u32,
    /// Counts over all frames.
    pub stats: Stats,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Files written.
    pub written: Vec<PathBuf>,
}

/// How a run goes about its frames.
#[derive(Debug, Default)]
pub struct RunOptions {
    /// Skip frames whose files all exist already (see [`frame_is_done`]).
    pub resume: bool,
    /// Set (by a Ctrl-C handler) to stop: the frame in progress is discarded.
    pub stop: Arc<AtomicBool>,
}

/// Whether every file of frame `index` already exists, so that a resumed run may skip it.
/// Files are written under temporary names and renamed when complete, so an existing file
/// is a complete one. A GIF or a video holds every frame, so while one is not yet written no
/// frame counts as done.
pub fn frame_is_done(sequence: &Sequence, index: u32) -> bool {
    sequence
        .outputs()
        .iter()
        .flat_map(|output| output.files(index))
        .all(|file| file.is_file())
}

/// Whether a resumed run leaves `output` as it is: a GIF or video that is already written.
/// (Files a frame are skipped frame by frame instead.)
fn written_already(output: &Output, options: &RunOptions) -> bool {
    options.resume
        && output.kind().is_sequence_wide()
        && output.files(0).iter().all(|file| file.is_file())
}

/// Renders `frames` of `sequence` into its outputs, calling `progress` after each frame.
pub fn run(
    sequence: &Sequence,
    frames: Range<u32>,
    options: &RunOptions,
    mut progress: impl FnMut(Progress),
) -> Result<Summary, Error> {
    sequence.check_outputs_writable()?;
    let started = Instant::now();
    let mut summary = Summary::default();
    let cache = sequence.tracer_cache();
    let outputs = sequence.outputs();
    let mut writers: Vec<Option<Box<dyn Writer>>> = outputs
        .iter()
        .map(|output| (!written_already(output, options)).then(|| output.begin()))
        .collect();
    for index in frames {
        if options.resume && frame_is_done(sequence, index) {
            summary.skipped += 1;
            continue;
        }
        let frame_started = Instant::now();
        let Some(frame) = render_frame(sequence, index, &cache, &options.stop) else {
            return Err(Error::Interrupted {
                frames: summary.frames,
            });
        };
        summary.stats.add(&frame.stats);
        let films = frame.films;
        let raw: Vec<Cow<Film>> = films.iter().map(Cow::Borrowed).collect();
        // Bloom and metering only for outputs that show them.
        let (display, transform) = if outputs.iter().any(Output::is_display_referred) {
            sequence.display().prepare(&films, frame.exposure)
        } else {
            (raw.clone(), DisplayTransform::exposure(frame.exposure))
        };
        for (output, writer) in outputs.iter().zip(&mut writers) {
            let Some(writer) = writer else { continue };
            let shown = if output.is_display_referred() {
                &display
            } else {
                &raw
            };
            let images = images_for(output, shown);
            let written = writer.add_frame(&FrameImages {
                index,
                images: &images,
                transform: &transform,
                cameras: &frame.cameras,
            })?;
            summary.written.extend(written);
        }
        summary.frames += 1;
        progress(Progress {
            done: summary.frames + summary.skipped,
            rays_per_second: summary.stats.rays as f64 / started.elapsed().as_secs_f64(),
            index,
            seconds: frame_started.elapsed().as_secs_f64(),
            rays: frame.stats.rays,
            tables: cache.take_builds(),
        });
    }
    for writer in writers.into_iter().flatten() {
        summary.written.extend(writer.finish()?);
    }
    summary.seconds = started.elapsed().as_secs_f64();
    Ok(summary)
}

/// One frame rendered: a film per view, and what showing them needs.
#[derive(Clone, Debug)]
pub struct RenderedFrame {
    /// A film per view (one, or the two of a stereo camera or a comparison).
    pub films: Vec<Film>,
    /// The camera of each view, at the frame's own time.
    pub cameras: Vec<Camera>,
    /// Exposure of 8-bit outputs in stops, at the frame's own time.
    pub exposure: f32,
    /// Counts over its renders.
    pub stats: Stats,
}

/// Renders frame `index` of `sequence` with the back-ends of `cache`, or gives up once
/// `stop` is set. Without motion blur each view is rendered at the frame's time; with it,
/// each view is the mean of its renders at the sub-frame times
/// ([`Sequence::exposure_times`]), and its data passes (disk coordinates, sky directions)
/// come from a ray through each pixel's centre at the frame's own time.
pub fn render_frame(
    sequence: &Sequence,
    index: u32,
    cache: &TracerCache,
    stop: &AtomicBool,
) -> Option<RenderedFrame> {
    let settings = sequence.settings();
    let own = sequence.frame(index);
    let mut stats = Stats::default();
    let mut render = |view: &View, settings: &Settings| {
        let (film, counts) = render_unless_stopped(view, &view.tracer(cache), settings, stop)?;
        stats.add(&counts);
        Some(film)
    };
    let films = if sequence.motion_blur().is_none() {
        own.views
            .iter()
            .map(|view| render(view, settings))
            .collect::<Option<Vec<Film>>>()?
    } else {
        let sub_frames: Vec<FrameSpec> = sequence
            .exposure_times(index)
            .into_iter()
            .map(|time| sequence.frame_at(time))
            .collect();
        let centre = Settings {
            sampling: Sampling::Grid(1),
            ..*settings
        };
        (0..own.views.len())
            .map(|v| {
                let films = sub_frames
                    .iter()
                    .map(|frame| render(&frame.views[v], settings))
                    .collect::<Option<Vec<Film>>>()?;
                let data = if settings.passes {
                    Some(render(&own.views[v], &centre)?)
                } else {
                    None
                };
                Some(Film::mean(&films, data.as_ref()))
            })
            .collect::<Option<Vec<Film>>>()?
    };
    Some(RenderedFrame {
        films,
        cameras: own.views.iter().map(|view| view.camera).collect(),
        exposure: own.exposure,
        stats,
    })
}

/// The images an output writes for one frame: the single film, or the two arranged by the
/// output's layout.
fn images_for<'a>(output: &Output, films: &'a [Cow<'a, Film>]) -> Vec<Cow<'a, Film>> {
    match films {
        [left, right] => arrange(left, right, output.layout()),
        _ => vec![Cow::Borrowed(films[0].as_ref())],
    }
}
