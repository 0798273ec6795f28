//! Renders the frames of a sequence through the one shared tracer and drives every output's
//! writer (begin, add each frame, finish), holding a lock on the outputs
//! ([`lock`]) and recording what each file was rendered from ([`manifest`]).

pub(crate) mod file_limit;
mod folders;
mod in_flight;
mod kept;
mod leftovers;
mod lock;
mod manifest;
mod output_writer;

pub use output_writer::OutputWriter;

use std::borrow::Cow;
use std::ops::Range;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, OnceLock};
use std::time::{Instant, SystemTime};

use crate::color::tone::ToneTransform;
use crate::encode::layout::arrange;
use crate::encode::video::ENCODER_THREADS;
use crate::encode::writer::{FrameImages, Writer, srgb8_images};
use crate::encode::{Output, OutputKind};
use crate::error::{Error, write_error};
use crate::fingerprint::Fingerprint;
use crate::render::{Film, RenderedFrame, RowProgress, Stats};
use crate::sequence::{FrameFingerprint, Sequence};
use crate::tracer::TableBuild;
use in_flight::{Rendered, Renderer};
use kept::KeptFrames;
use lock::lock_outputs;
use manifest::{Manifest, Verdict};

/// How far a run has got, reported after every frame rendered.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    /// Frames finished (rendered or skipped) so far.
    pub done: u32,
    /// Rays traced per second so far.
    pub rays_per_second: f64,
    /// The frame just rendered (numbered from 0).
    pub index: u32,
    /// Wall-clock seconds from the start of that frame's render until its files were
    /// written (the frame before was being written as it began to render).
    pub seconds: f64,
    /// Rays traced for that frame.
    pub rays: u64,
    /// The ray tables built for that frame.
    pub tables: Vec<TableBuild>,
}

/// What a run reports as it goes: rows finished within a frame (after every chunk of
/// rows, so that the first frame of a long render shows its progress), and each frame
/// finished.
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    /// How far the frame being rendered has got.
    Rows(RowProgress),
    /// A frame rendered, its files written.
    Frame(Progress),
}

/// What a run did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    /// Frames rendered.
    pub frames: u32,
    /// Frames skipped because their files were complete and current (`--resume`).
    pub skipped: u32,
    /// Files a resumed run found but rendered again, each with the reason in words
    /// (such as "has no record of how it was rendered").
    pub rendered_again: Vec<(PathBuf, &'static str)>,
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
    /// Skip frames whose files are complete and were rendered from the current settings, as
    /// their outputs' manifests record them (hidden files beside the outputs).
    pub resume: bool,
    /// Set (by a Ctrl-C handler) to stop: the frame in progress is discarded.
    pub stop: Arc<AtomicBool>,
}

/// One output of a run, with its writer and its record of what it wrote.
struct Target<'a> {
    output: &'a Output,
    /// `None` for a GIF or a video that a resumed run found complete.
    writer: Option<Box<dyn Writer + 'a>>,
    manifest: Manifest,
    /// The frames kept while a GIF or a video is made ([`kept`]); `None` for other outputs
    /// and for one that is complete.
    kept: Option<KeptFrames>,
    /// The settings fingerprint of a GIF or a video (all the run's frames); unused for
    /// outputs of a file a frame.
    whole: u64,
}

/// The fingerprint of this program: its version and its executable's size and modification
/// time (looked up once), so that a rebuilt program does not take the files of the old one
/// as current.
fn program_fingerprint() -> Fingerprint {
    static EXECUTABLE: OnceLock<Option<(u64, SystemTime)>> = OnceLock::new();
    let executable = EXECUTABLE.get_or_init(|| {
        let metadata = std::fs::metadata(std::env::current_exe().ok()?).ok()?;
        Some((metadata.len(), metadata.modified().ok()?))
    });
    Fingerprint::default()
        .debug(&env!("CARGO_PKG_VERSION"))
        .debug(executable)
}

/// The fingerprint of the program and of `output`'s own settings (its kind's settings,
/// layout and frame numbers, and for a video ffmpeg's thread count, but not its path,
/// which may be written in other ways).
fn output_fingerprint(output: &Output) -> Fingerprint {
    let threads = matches!(output.kind(), OutputKind::Video(_)).then_some(ENCODER_THREADS);
    program_fingerprint()
        .debug(output.kind())
        .debug(&output.layout())
        .debug(&output.gutter())
        .debug(&output.start_number())
        .debug(&threads)
}

/// The settings fingerprint of `output`'s files of a frame whose
/// [`Sequence::frame_fingerprint`] is `frame`: the one that covers the look and exposure
/// for an output that shows them, the film's alone for one that does not (EXR).
fn frame_settings(output: &Output, frame: FrameFingerprint) -> u64 {
    let frame = if output.is_display_referred() {
        frame.shown
    } else {
        frame.linear
    };
    output_fingerprint(output).debug(&frame).value()
}

/// The settings fingerprint of a GIF or a video of `frames`.
fn whole_settings(sequence: &Sequence, output: &Output, frames: &Range<u32>) -> u64 {
    frames
        .clone()
        .fold(output_fingerprint(output).debug(frames), |hash, index| {
            hash.debug(&sequence.frame_fingerprint(index).shown)
        })
        .value()
}

/// Whether all `files` are complete for `settings`; the reasons of those that are there
/// but are not go into `again`.
fn all_complete(
    manifest: &Manifest,
    files: &[PathBuf],
    settings: u64,
    again: &mut Vec<(PathBuf, &'static str)>,
) -> bool {
    let mut complete = true;
    for file in files {
        let verdict = manifest.verdict(file, settings);
        if let Some(reason) = verdict.reason() {
            again.push((file.clone(), reason));
        }
        complete &= verdict == Verdict::Complete;
    }
    complete
}

/// Starts the targets of a run of `frames`: reads (and for a run of every frame compacts)
/// each output's manifest and, resuming, leaves out the writers of GIFs and videos that
/// are complete.
fn targets<'a>(
    sequence: &Sequence,
    outputs: &'a [Output],
    frames: &Range<u32>,
    options: &RunOptions,
    summary: &mut Summary,
) -> Result<Vec<Target<'a>>, Error> {
    let whole_run = *frames == (0..sequence.frames());
    outputs
        .iter()
        .map(|output| {
            let path = output.sidecar("manifest");
            let manifest = Manifest::open(path.clone(), whole_run).map_err(write_error(&path))?;
            let sequence_wide = output.kind().is_sequence_wide();
            let whole = if sequence_wide {
                whole_settings(sequence, output, frames)
            } else {
                0
            };
            let done = options.resume
                && sequence_wide
                && all_complete(
                    &manifest,
                    &output.files(0),
                    whole,
                    &mut summary.rendered_again,
                );
            let mut writer = (!done).then(|| output.begin(&options.stop));
            let kept = match writer.as_mut().and_then(|w| w.as_srgb8()) {
                Some(_) => Some(
                    KeptFrames::open(output, true)
                        .map_err(write_error(&output.sidecar("frames")))?,
                ),
                None => None,
            };
            Ok(Target {
                output,
                writer,
                manifest,
                kept,
                whole,
            })
        })
        .collect()
}

/// Whether a resumed run may skip frame `index` (whose [`Sequence::frame_fingerprint`] is
/// `frame`): every GIF and video is complete already or holds the frame among its kept
/// frames, and every file of the frame is complete and current. The reasons of files found
/// but not current go into `again`.
fn frame_is_done(
    targets: &[Target],
    (index, frame): (u32, FrameFingerprint),
    again: &mut Vec<(PathBuf, &'static str)>,
) -> bool {
    let mut done = true;
    for target in targets {
        let settings = || frame_settings(target.output, frame);
        if target.output.kind().is_sequence_wide() {
            let images = target.output.files(0).len();
            done &= target.writer.is_none()
                || target
                    .kept
                    .as_ref()
                    .is_some_and(|kept| kept.holds(index, images, settings()));
        } else {
            let settings = settings();
            done &= all_complete(
                &target.manifest,
                &target.output.files(index),
                settings,
                again,
            );
        }
    }
    done
}

/// Adds frame `index`, which a resumed run skips, to the GIFs and videos being made, from
/// their kept frames.
fn add_kept_frame(targets: &mut [Target], index: u32) -> Result<(), Error> {
    for target in targets {
        let (Some(writer), Some(kept)) = (&mut target.writer, &target.kept) else {
            continue;
        };
        let images = kept
            .load(index, target.output.files(0).len())
            .map_err(write_error(kept.folder()))?;
        if let Some(display) = writer.as_srgb8() {
            display.add_images(images)?;
        }
    }
    Ok(())
}

/// Adds a rendered frame to `target`: a GIF or a video keeps its 8-bit images before it
/// takes them; other outputs write their files, which are recorded in the manifest.
fn add_rendered_frame(
    target: &mut Target,
    frame: &FrameImages,
    settings: u64,
) -> Result<Vec<PathBuf>, Error> {
    let Some(writer) = &mut target.writer else {
        return Ok(Vec::new());
    };
    if let (Some(kept), Some(display)) = (&mut target.kept, writer.as_srgb8()) {
        let images = srgb8_images(frame, target.output.dithers());
        kept.keep(frame.index, &images, settings)
            .map_err(write_error(kept.folder()))?;
        display.add_images(images)?;
        return Ok(Vec::new());
    }
    let written = writer.add_frame(frame)?;
    record(target, &written, settings)?;
    Ok(written)
}

/// Records `files`, just written by `target`, in its manifest.
fn record(target: &mut Target, files: &[PathBuf], settings: u64) -> Result<(), Error> {
    for file in files {
        target
            .manifest
            .record(file, settings)
            .map_err(write_error(&target.output.sidecar("manifest")))?;
    }
    Ok(())
}

/// Renders `frames` of `sequence` into its outputs (a GIF or video of part of the frames
/// named for them, [`Sequence::outputs_for`]), calling `progress` within each frame and
/// after it ([`Event`]). Each frame is written while the next one renders ([`in_flight`]).
/// Holds the outputs' locks while it runs, and records every file it writes in its output's
/// manifest. For tests only, the environment variable `LENSING_TEST_HOLD_AFTER_FRAME` holds
/// the run after a frame ([`crate::testing::HOLD_AFTER_FRAME`]).
pub fn run(
    sequence: &Sequence,
    frames: Range<u32>,
    options: &RunOptions,
    mut progress: impl FnMut(Event),
) -> Result<Summary, Error> {
    let checked = sequence.check_outputs_writable_unless_stopped(&frames, &options.stop);
    if checked.is_err() && stopped(options) {
        return Err(interrupted(&Summary::default(), &[]));
    }
    checked?;
    let outputs = sequence.outputs_for(&frames);
    file_limit::raise_to_hard_limit();
    let _locks = lock_outputs(sequence.file(), &outputs, &frames, sequence.frames())?;
    leftovers::remove_partials(&outputs, &frames, frames == (0..sequence.frames()));
    let started = Instant::now();
    let mut summary = Summary::default();
    let targets = targets(sequence, &outputs, &frames, options, &mut summary)?;
    let mut run = Run {
        sequence,
        options,
        targets,
        summary,
        folders: folders::OutputFolders::watch(&outputs),
        display_referred: outputs.iter().any(Output::is_display_referred),
        started,
    };
    let cache = sequence.tracer_cache();
    let halt = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let renderer = Renderer::start(scope, sequence, &cache, &options.stop, &halt);
        run.frames(&frames, &renderer, &mut progress)
    })?;
    run.finish()
}

/// A run under way: what it writes into, and what it has done.
struct Run<'a> {
    sequence: &'a Sequence,
    options: &'a RunOptions,
    targets: Vec<Target<'a>>,
    summary: Summary,
    folders: folders::OutputFolders,
    /// Whether any output shows display values (and so needs the look).
    display_referred: bool,
    started: Instant,
}

impl Run<'_> {
    /// Renders and writes `frames` in order, each written while `renderer` renders the
    /// next, and adds the kept frames of those a resumed run skips.
    fn frames(
        &mut self,
        frames: &Range<u32>,
        renderer: &Renderer,
        progress: &mut impl FnMut(Event),
    ) -> Result<(), Error> {
        let mut next = self.next_to_render(frames.start..frames.end)?;
        self.add_skipped(frames.start..next.map_or(frames.end, |(index, _)| index))?;
        if let Some((index, _)) = next {
            renderer.render(index, Vec::new());
        }
        // The films of the frame written last, for the one after the next to render into.
        let mut spare = Vec::new();
        while let Some((index, fingerprint)) = next {
            let Rendered {
                index: came,
                frame,
                started,
                tables,
            } = renderer.receive(&mut |rows| progress(Event::Rows(rows)));
            debug_assert_eq!(came, index, "frames come back in order");
            // A frame that was finished after a stop (while the one before was written, or
            // the run held) is discarded like one the stop cut short.
            let Some(frame) = frame.filter(|_| !stopped(self.options)) else {
                return Err(interrupted(&self.summary, &self.targets));
            };
            // The folders may have gone while the frame was rendered.
            self.folders.check()?;
            next = self.next_to_render(index + 1..frames.end)?;
            if let Some((later, _)) = next {
                renderer.render(later, std::mem::take(&mut spare));
            }
            self.write(&frame, (index, fingerprint))?;
            self.report(&frame, index, (started, tables), progress);
            spare = frame.into_films();
            self.add_skipped(index + 1..next.map_or(frames.end, |(later, _)| later))?;
        }
        Ok(())
    }

    /// The first frame of `frames` to render, with its [`Sequence::frame_fingerprint`]:
    /// the first one unless the run resumes, else the first whose files are not all
    /// complete and current. Looks at the output folders before each frame.
    fn next_to_render(
        &mut self,
        frames: Range<u32>,
    ) -> Result<Option<(u32, FrameFingerprint)>, Error> {
        for index in frames {
            self.folders.check()?;
            let fingerprint = self.sequence.frame_fingerprint(index);
            let again = &mut self.summary.rendered_again;
            if !(self.options.resume && frame_is_done(&self.targets, (index, fingerprint), again)) {
                return Ok(Some((index, fingerprint)));
            }
        }
        Ok(None)
    }

    /// Adds `frames`, which a resumed run skips, to the GIFs and videos being made.
    fn add_skipped(&mut self, frames: Range<u32>) -> Result<(), Error> {
        for index in frames {
            add_kept_frame(&mut self.targets, index)?;
            self.summary.skipped += 1;
        }
        Ok(())
    }

    /// Writes `frame` (frame `index`, whose [`Sequence::frame_fingerprint`] is
    /// `fingerprint`) into every output and records its files.
    fn write(
        &mut self,
        frame: &RenderedFrame,
        (index, fingerprint): (u32, FrameFingerprint),
    ) -> Result<(), Error> {
        self.summary.stats.add(frame.stats());
        let films = frame.films();
        let raw: Vec<Cow<Film>> = films.iter().map(Cow::Borrowed).collect();
        // Bloom and metering only for outputs that show them.
        let (display, transform) = if self.display_referred {
            self.sequence.look().prepare(films, frame.exposure())
        } else {
            (raw.clone(), ToneTransform::exposure(frame.exposure()))
        };
        for target in &mut self.targets {
            let shown = if target.output.is_display_referred() {
                &display
            } else {
                &raw
            };
            let images = images_for(target.output, shown);
            let images = FrameImages {
                index,
                images: &images,
                transform: &transform,
                cameras: frame.cameras(),
            };
            let settings = frame_settings(target.output, fingerprint);
            match add_rendered_frame(target, &images, settings) {
                Ok(written) => self.summary.written.extend(written),
                Err(_) if stopped(self.options) => {
                    return Err(interrupted(&self.summary, &self.targets));
                }
                Err(error) => return Err(error),
            }
        }
        self.summary.frames += 1;
        Ok(())
    }

    /// Reports `frame` (frame `index`), just written, with when its render began and the
    /// ray tables built for it, and for tests holds there if asked.
    fn report(
        &self,
        frame: &RenderedFrame,
        index: u32,
        (started, tables): (Instant, Vec<TableBuild>),
        progress: &mut impl FnMut(Event),
    ) {
        let summary = &self.summary;
        progress(Event::Frame(Progress {
            done: summary.frames + summary.skipped,
            rays_per_second: summary.stats.rays as f64 / self.started.elapsed().as_secs_f64(),
            index,
            seconds: started.elapsed().as_secs_f64(),
            rays: frame.stats().rays,
            tables,
        }));
        crate::testing::hold_after_frame(index, &self.options.stop);
    }

    /// Completes the GIFs and videos once every frame is in, records them, and removes
    /// their kept frames.
    fn finish(mut self) -> Result<Summary, Error> {
        self.folders.check()?;
        let (options, summary, targets) = (self.options, &mut self.summary, &mut self.targets);
        for i in 0..targets.len() {
            // What a stop while this output is finished leaves unwritten: it and those after it.
            let if_stopped = interrupted(summary, targets);
            let target = &mut targets[i];
            if let Some(writer) = target.writer.take() {
                let written = match writer.finish() {
                    Ok(written) => written,
                    Err(_) if stopped(options) => return Err(if_stopped),
                    Err(error) => return Err(error),
                };
                let whole = target.whole;
                record(target, &written, whole)?;
                summary.written.extend(written);
            }
            if let Some(kept) = target.kept.take() {
                let folder = kept.folder().to_path_buf();
                kept.remove().map_err(write_error(&folder))?;
            }
        }
        self.summary.seconds = self.started.elapsed().as_secs_f64();
        Ok(self.summary)
    }
}

/// Whether the run has been asked to stop (Ctrl-C, SIGTERM, SIGHUP).
fn stopped(options: &RunOptions) -> bool {
    options.stop.load(std::sync::atomic::Ordering::Relaxed)
}

/// The error of a run stopped after `summary`'s frames: which files it kept, and which GIFs
/// and videos it has not written yet (their frames are kept for a resumed run).
fn interrupted(summary: &Summary, targets: &[Target]) -> Error {
    let unfinished = || {
        targets
            .iter()
            .filter(|t| t.writer.is_some() && t.output.kind().is_sequence_wide())
    };
    Error::Interrupted {
        frames: summary.frames,
        files_kept: summary.written.len(),
        not_written: unfinished().flat_map(|t| t.output.files(0)).collect(),
        frames_kept_in: unfinished()
            .filter_map(|t| t.kept.as_ref())
            .map(|kept| kept.folder().to_path_buf())
            .filter(|folder| folder.is_dir())
            .collect(),
    }
}

/// The images an output writes for one frame: the single film, or the two arranged by the
/// output's layout.
pub(super) fn images_for<'a>(output: &Output, films: &'a [Cow<'a, Film>]) -> Vec<Cow<'a, Film>> {
    match films {
        [left, right] => arrange(left, right, output.layout(), output.gutter()),
        _ => vec![Cow::Borrowed(films[0].as_ref())],
    }
}
