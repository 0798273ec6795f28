//! Renders the frames of a sequence through the one shared tracer and feeds every output:
//! PNG and EXR files as each frame completes, GIFs once all their frames are in.

use std::borrow::Cow;
use std::ops::Range;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use crate::color::tone::DisplayTransform;
use crate::encode::png::beauty_srgb8;
use crate::encode::stereo::arrange;
use crate::encode::{Output, OutputKind, gif};
use crate::error::Error;
use crate::render::{Film, Stats, render_unless_stopped};
use crate::sequence::Sequence;

/// How far a run has got, reported after every frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Frames finished so far.
    pub done: u32,
    /// Frames to render in all.
    pub total: u32,
    /// Rays traced per second so far.
    pub rays_per_second: f64,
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
struct GifView {
    /// The eye's name for separate files, else `None`.
    name: Option<&'static str>,
    width: u32,
    height: u32,
    /// 8-bit sRGB frames.
    frames: Vec<Vec<u8>>,
}

/// The GIF frames gathered for one output.
struct GifFrames {
    output: usize,
    views: Vec<GifView>,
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
    let two_views = sequence.has_two_views();
    sequence
        .outputs
        .iter()
        .flat_map(|output| output.files(index, two_views))
        .all(|file| file.is_file())
}

/// Whether all of an output's files for frame 0 exist (for a GIF: the whole GIF).
fn written_already(sequence: &Sequence, output: &Output) -> bool {
    output
        .files(0, sequence.has_two_views())
        .iter()
        .all(|file| file.is_file())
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
    let total = frames.len() as u32;
    let tracers = sequence.tracers();
    for index in frames {
        if options.resume && frame_is_done(sequence, index) {
            summary.skipped += 1;
            continue;
        }
        let spec = sequence.frame(index)?;
        let mut films = Vec::with_capacity(spec.view_count());
        for view in 0..spec.view_count() {
            let rendered = render_unless_stopped(
                &spec.frame(view, &tracers),
                &sequence.settings,
                &options.stop,
            );
            let Some((film, stats)) = rendered else {
                return Err(Error::Interrupted {
                    frames: summary.frames,
                });
            };
            summary.stats.add(&stats);
            films.push(film);
        }
        let raw: Vec<Cow<Film>> = films.iter().map(Cow::Borrowed).collect();
        // Bloom and metering only for outputs that show them.
        let (display, transform) = if sequence.outputs.iter().any(Output::is_display_referred) {
            sequence.post.prepare(&films, spec.exposure)
        } else {
            (raw.clone(), DisplayTransform::exposure(spec.exposure))
        };
        for (number, output) in sequence.outputs.iter().enumerate() {
            let shown = if output.is_display_referred() {
                &display
            } else {
                &raw
            };
            let images = images_for(output, shown);
            match output.kind {
                OutputKind::Gif(_) if options.resume && written_already(sequence, output) => {}
                OutputKind::Gif(_) => gather_gif(&mut gifs, number, &images, &transform),
                _ => {
                    let files = output.files(index, films.len() == 2);
                    for ((_, film), path) in images.iter().zip(files) {
                        output.write_image(film, &transform, &path)?;
                        summary.written.push(path);
                    }
                }
            }
        }
        summary.frames += 1;
        progress(Progress {
            done: summary.frames + summary.skipped,
            total,
            rays_per_second: summary.stats.rays as f64 / started.elapsed().as_secs_f64(),
        });
    }
    for gathered in gifs {
        write_gif(&sequence.outputs[gathered.output], gathered, &mut summary)?;
    }
    summary.seconds = started.elapsed().as_secs_f64();
    Ok(summary)
}

/// The images an output writes for one frame: the single film, or the eyes arranged.
fn images_for<'a>(
    output: &Output,
    films: &'a [Cow<'a, Film>],
) -> Vec<(Option<&'static str>, Cow<'a, Film>)> {
    match films {
        [left, right] => arrange(left, right, output.layout),
        _ => vec![(None, Cow::Borrowed(films[0].as_ref()))],
    }
}

fn gather_gif(
    gifs: &mut Vec<GifFrames>,
    output: usize,
    images: &[(Option<&'static str>, Cow<Film>)],
    transform: &DisplayTransform,
) {
    if !gifs.iter().any(|g| g.output == output) {
        let views = images
            .iter()
            .map(|(name, film)| GifView {
                name: *name,
                width: film.width,
                height: film.height,
                frames: Vec::new(),
            })
            .collect();
        gifs.push(GifFrames { output, views });
    }
    let gathered = gifs
        .iter_mut()
        .find(|g| g.output == output)
        .expect("just added");
    for (view, (_, film)) in gathered.views.iter_mut().zip(images) {
        view.frames.push(beauty_srgb8(film, transform));
    }
}

fn write_gif(output: &Output, gathered: GifFrames, summary: &mut Summary) -> Result<(), Error> {
    let OutputKind::Gif(settings) = &output.kind else {
        return Ok(());
    };
    for view in gathered.views {
        let path = output.names.file(0, view.name);
        gif::write_gif(&view.frames, view.width, view.height, settings, &path).map_err(
            |source| Error::Write {
                path: path.clone(),
                source,
            },
        )?;
        summary.written.push(path);
    }
    Ok(())
}
