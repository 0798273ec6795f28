//! Renders the frames of a sequence through the one shared tracer and feeds every output:
//! PNG and EXR files as each frame completes, GIFs once all their frames are in.

use std::borrow::Cow;
use std::ops::Range;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use crate::color::tone::DisplayTransform;
use crate::encode::layout::arrange;
use crate::encode::png::beauty_srgb8;
use crate::encode::{Output, OutputKind, gif};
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

/// The GIF frames gathered for one image of an output's layout.
struct GifImage {
    width: u32,
    height: u32,
    /// 8-bit sRGB frames.
    frames: Vec<Vec<u8>>,
}

/// The GIF frames gathered for one output.
struct GifFrames {
    output: usize,
    images: Vec<GifImage>,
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
/// is a complete one. A GIF holds every frame, so while a GIF output is not yet written no
/// frame counts as done.
pub fn frame_is_done(sequence: &Sequence, index: u32) -> bool {
    sequence
        .outputs()
        .iter()
        .flat_map(|output| output.files(index))
        .all(|file| file.is_file())
}

/// Whether all of an output's files for frame 0 exist (for a GIF: the whole GIF).
fn written_already(output: &Output) -> bool {
    output.files(0).iter().all(|file| file.is_file())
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
    let mut gifs: Vec<GifFrames> = Vec::new();
    let cache = sequence.tracer_cache();
    let outputs = sequence.outputs();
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
        for (number, output) in outputs.iter().enumerate() {
            let shown = if output.is_display_referred() {
                &display
            } else {
                &raw
            };
            let images = images_for(output, shown);
            debug_assert_eq!(
                images.len(),
                output.files(index).len(),
                "the layout and the output's file names agree on the images of a frame"
            );
            match output.kind() {
                OutputKind::Gif(_) if options.resume && written_already(output) => {}
                OutputKind::Gif(_) => gather_gif(&mut gifs, number, &images, &transform),
                _ => {
                    let files = output.files(index);
                    for (film, path) in images.iter().zip(files) {
                        output.write_image(film, &transform, &path)?;
                        summary.written.push(path);
                    }
                }
            }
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
    for gathered in gifs {
        write_gif(&outputs[gathered.output], gathered, &mut summary)?;
    }
    summary.seconds = started.elapsed().as_secs_f64();
    Ok(summary)
}

/// One frame rendered: a film per view, and what showing them needs.
#[derive(Clone, Debug)]
pub struct RenderedFrame {
    /// A film per view (one, or the two of a stereo camera or a comparison).
    pub films: Vec<Film>,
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

fn gather_gif(
    gifs: &mut Vec<GifFrames>,
    output: usize,
    images: &[Cow<Film>],
    transform: &DisplayTransform,
) {
    if !gifs.iter().any(|g| g.output == output) {
        let gathered = images
            .iter()
            .map(|film| GifImage {
                width: film.width,
                height: film.height,
                frames: Vec::new(),
            })
            .collect();
        gifs.push(GifFrames {
            output,
            images: gathered,
        });
    }
    let gathered = gifs
        .iter_mut()
        .find(|g| g.output == output)
        .expect("just added");
    for (image, film) in gathered.images.iter_mut().zip(images) {
        image.frames.push(beauty_srgb8(film, transform));
    }
}

fn write_gif(output: &Output, gathered: GifFrames, summary: &mut Summary) -> Result<(), Error> {
    let OutputKind::Gif(settings) = output.kind() else {
        return Ok(());
    };
    for (image, path) in gathered.images.into_iter().zip(output.files(0)) {
        gif::write_gif(&image.frames, image.width, image.height, settings, &path).map_err(
            |source| Error::Write {
                path: path.clone(),
                source,
            },
        )?;
        summary.written.push(path);
    }
    Ok(())
}
