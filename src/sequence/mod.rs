//! Sequence files: the RON format ([`schema`]), parsing with readable errors, and validation
//! into a [`Sequence`], the sealed model the renderer reads. A still is a sequence of one
//! frame.
//!
//! A [`Sequence`] is checked once, when it is built: every frame of it is evaluated and
//! checked then, so [`Sequence::frame`] cannot fail afterwards. What the benchmarks change
//! after loading (tracer, integrator, samples) goes through the `with_*` methods, which
//! check again what they change.

pub mod animation;
pub(crate) mod build;
pub mod camera_path;
pub mod cost;
pub mod frame_range;
pub mod keys;
pub mod motion;
pub(crate) mod parse;
pub mod report;
pub(crate) mod schema;

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use glam::DVec3;

use crate::camera::{Camera, CameraError, StereoRig};
use crate::encode::{FrameRate, Output};
use crate::error::Error;
use crate::fingerprint::Fingerprint;
use crate::render::look::Look;
use crate::render::{Sampling, Settings, View};
use crate::rules::{Checked, Invalid};
use crate::scene::Scene;
use crate::tracer::{Integrator, TracerCache, TracerMode};
use animation::{SceneParams, SceneTracks};
use build::Context;
pub use build::MemoryNeed;
use camera_path::{CameraPath, CameraPose};
pub use frame_range::FrameRange;
pub use motion::CameraMotion;
use motion::MotionError;
use schema::{SamplesConfig, SceneConfig, SequenceFile};

/// Command-line changes applied to a file before it is validated.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// Replaces `resolution`.
    pub resolution: Option<(u32, u32)>,
    /// Replaces `samples`.
    pub samples: Option<Sampling>,
    /// Replaces the path of the (single) output.
    pub output: Option<PathBuf>,
    /// Small and fast: a quarter of the resolution, one sample per pixel, and outputs
    /// renamed `name.preview.ext` so they never overwrite a full render.
    pub preview: bool,
    /// The frames a run renders (`--frames`): with motion blur, only their instants are
    /// checked when the file is loaded (every frame is checked at its own time), so that
    /// setting up a run of a few frames of a long sequence takes time for those frames.
    pub frames: Option<FrameRange>,
}

/// What each frame shows: one view, or two that the outputs arrange by their layouts.
#[derive(Clone, Debug)]
pub enum ViewSet {
    /// One camera seeing the scene.
    One,
    /// The two eyes of a stereo camera, seeing the scene.
    Stereo(StereoRig),
    /// The scene and a comparison scene, seen by the same camera.
    Comparison(Box<Comparison>),
}

impl ViewSet {
    /// How many images each frame has: 1 or 2.
    pub fn count(&self) -> usize {
        match self {
            ViewSet::One => 1,
            ViewSet::Stereo(_) | ViewSet::Comparison(_) => 2,
        }
    }
}

/// The comparison of a sequence: a second scene (its own objects and, where `animate` does
/// not set them, its own parameters), or the same scene, seen from the same camera path by
/// an observer moving in its own way.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// The scene, before the animated parameters of a frame are applied.
    pub scene: Scene,
    /// Its animated parameters: the sequence's keys, over its own defaults.
    pub animation: SceneTracks,
    /// How its camera's observer moves.
    pub motion: CameraMotion,
    /// Whether `camera.compare_motion` set that motion (rather than `camera.motion`).
    pub own_motion: bool,
    /// Whether it has a scene of its own (`compare`), rather than the main scene.
    pub own_scene: bool,
}

/// Motion blur: each frame is the mean of `samples` time samples per pixel across the
/// `shutter` fraction of the frame interval, centred on the frame's own time. The open
/// shutter is cut into `samples` equal strata and each stratum into instants
/// ([`MotionBlur::instants_per_stratum`]); every pixel is seen once in each stratum, at an
/// instant of it chosen by a hash of the pixel, the frame and the stratum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionBlur {
    shutter: f64,
    samples: u32,
}

/// Most time samples per pixel of motion blur.
pub const MAX_BLUR_SAMPLES: u32 = 64;

/// Instants an open shutter is cut into (at least): the times a blurred frame's pixels are
/// seen at. A blur across 256 pixels moves a pixel from one instant to the next.
pub const SHUTTER_INSTANTS: u32 = 256;

/// What the instants of a stratum are a multiple of, so that the rounds of extra time
/// samples (three per stratum) split the shutter's instants evenly too.
const INSTANTS_STEP: u32 = 12;

impl MotionBlur {
    /// Motion blur with the shutter open for the fraction `shutter` of the frame interval
    /// (more than 0, at most 1), and `samples` time samples per pixel (1 to
    /// [`MAX_BLUR_SAMPLES`]).
    pub fn new(shutter: f64, samples: u32) -> Checked<MotionBlur> {
        crate::rules::require(
            shutter.is_finite() && shutter > 0.0 && shutter <= 1.0,
            "shutter",
            format_args!(
                "must be more than 0 and at most 1 (the fraction of the frame interval the \
                 shutter is open), got {shutter}"
            ),
        )?;
        crate::rules::require(
            (1..=MAX_BLUR_SAMPLES).contains(&samples),
            "samples",
            format_args!("must be between 1 and {MAX_BLUR_SAMPLES}, got {samples}"),
        )?;
        Ok(MotionBlur { shutter, samples })
    }

    /// Fraction of the frame interval the shutter is open, in (0, 1].
    pub fn shutter(&self) -> f64 {
        self.shutter
    }

    /// Time samples per pixel: the strata of the open shutter.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// The extra time samples a pixel that moves gets (three per stratum).
    pub fn extra_samples(&self) -> u32 {
        crate::render::extra_time_samples(self.samples)
    }

    /// Instants per stratum: [`SHUTTER_INSTANTS`] shared among the strata, rounded up to a
    /// multiple of 12 (36 for 8 samples).
    pub fn instants_per_stratum(&self) -> u32 {
        SHUTTER_INSTANTS.div_ceil(self.samples * INSTANTS_STEP) * INSTANTS_STEP
    }

    /// The instants of frame `index`, in frames, stratum by stratum: the middles of the
    /// `n` equal parts of the open shutter, index + shutter·((j + ½)/n − ½), with n the
    /// strata times [`MotionBlur::instants_per_stratum`].
    pub fn times(&self, index: u32) -> Vec<f64> {
        let n = self.samples * self.instants_per_stratum();
        (0..n)
            .map(|j| {
                let middle = (f64::from(j) + 0.5) / f64::from(n);
                f64::from(index) + self.shutter * (middle - 0.5)
            })
            .collect()
    }
}

/// What a frame's files depend on ([`Sequence::frame_fingerprint`]): `shown` for outputs
/// that show the film through `display`, `linear` for those that write it as it is (EXR).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FrameFingerprint {
    /// With the look and the exposure.
    pub shown: u64,
    /// Of the film alone.
    pub linear: u64,
}

/// A validated sequence, ready to render. Built only by [`Sequence::load`] and
/// [`Sequence::from_ron`], changed only through the `with_*` methods, so every value in it
/// has been checked.
#[derive(Clone, Debug)]
pub struct Sequence {
    file: PathBuf,
    frames: u32,
    fps: FrameRate,
    settings: Settings,
    motion_blur: Option<MotionBlur>,
    camera: CameraPath,
    motion: CameraMotion,
    view_set: ViewSet,
    scene: Scene,
    animation: SceneTracks,
    tracer: TracerMode,
    integrator: Integrator,
    look: Look,
    outputs: Vec<Output>,
    /// The files the render reads: the RON file, then every texture it names.
    inputs: Vec<PathBuf>,
    /// The frames whose motion blur instants were checked when the file was loaded.
    instants_checked: Range<u32>,
    /// What every frame depends on beyond its camera and animated parameters.
    fingerprint: Fingerprint,
}

/// Everything one frame needs.
#[derive(Clone, Debug)]
pub struct FrameSpec {
    /// Its views, as many as [`ViewSet::count`]: the eyes of a stereo camera, or the scene and
    /// its comparison.
    pub views: Vec<View>,
    /// Exposure of 8-bit outputs in stops.
    pub exposure: f32,
}

impl Sequence {
    /// Reads, parses and validates the RON file at `path`, with `overrides` applied. Only a
    /// regular file is read: a FIFO or a device is refused before it is opened.
    pub fn load(path: &Path, overrides: &Overrides) -> Result<Sequence, Error> {
        let text = crate::input::require_regular_file(path)
            .and_then(|()| std::fs::read_to_string(path))
            .map_err(|source| Error::Read {
                path: path.to_path_buf(),
                source,
            })?;
        Sequence::from_ron(&text, path, overrides)
    }

    /// Parses and validates RON `text` as if read from `file` (relative texture paths are
    /// resolved against `file`'s folder). Every frame is evaluated and checked (with motion
    /// blur, the instants of the frames of [`Overrides::frames`], or of all).
    pub fn from_ron(text: &str, file: &Path, overrides: &Overrides) -> Result<Sequence, Error> {
        let mut config = parse::parse(text, file)?;
        apply(&mut config, overrides, file)?;
        let ctx = Context::new(file);
        let (frames, fps) = build::timing(&ctx, &config)?;
        let stereo = build::stereo(&ctx, &config.camera)?;
        let scene = build::scene(&ctx, &config.scene)?;
        let motion = build::motion(&ctx, config.camera.motion, "camera.motion")?;
        let animation =
            build::scene_tracks(&ctx, &config.animate, &config.scene, frames, fps.as_f64())?;
        let comparison = comparison(
            &ctx,
            &config,
            (&scene, &animation, motion),
            frames,
            fps.as_f64(),
            stereo.is_some(),
        )?;
        let look = build::look(&ctx, &config.display, &scene, comparison.as_ref())?;
        let view_set = match (stereo, comparison) {
            (Some(rig), _) => ViewSet::Stereo(rig),
            (None, Some(comparison)) => ViewSet::Comparison(Box::new(comparison)),
            (None, None) => ViewSet::One,
        };
        let sequence = Sequence {
            file: file.to_path_buf(),
            frames,
            fps,
            settings: build::settings(&ctx, &config)?,
            motion_blur: build::motion_blur(&ctx, &config, frames)?,
            camera: build::camera_path(&ctx, &config.camera, frames, fps.as_f64())?,
            motion,
            scene,
            animation,
            tracer: config.tracer,
            integrator: build::integrator(&ctx, &config.integrator)?,
            look,
            outputs: build::outputs(&ctx, &config.outputs, frames, fps, &view_set)?,
            view_set,
            instants_checked: overrides.frames.map_or(0..frames, |asked| {
                asked.start().min(frames)..asked.end().min(frames)
            }),
            inputs: std::iter::once(file.to_path_buf())
                .chain(ctx.textures())
                .collect(),
            fingerprint: static_fingerprint(&config, &ctx.textures()),
        };
        sequence.checked()
    }

    /// This sequence, traced by the back-end `tracer` (with `Table`, checked to serve every
    /// view of every frame).
    pub fn with_tracer(mut self, tracer: TracerMode) -> Result<Sequence, Error> {
        self.tracer = tracer;
        if tracer == TracerMode::Table {
            let ctx = self.context();
            for index in 0..self.frames {
                for (time, place) in self.checked_times(index, self.instants_were_checked(index)) {
                    for (i, view) in self.frame_at(time).views.iter().enumerate() {
                        build::check_table_serves(&ctx, view, &self.place_of_view(&place, i))?;
                    }
                }
            }
        }
        Ok(self)
    }

    /// This sequence, integrating with `integrator`.
    #[must_use]
    pub fn with_integrator(mut self, integrator: Integrator) -> Sequence {
        self.integrator = integrator;
        self
    }

    /// This sequence with the sampling `samples` (checked).
    pub fn with_samples(mut self, samples: Sampling) -> Result<Sequence, Error> {
        let settings = self.settings.with_sampling(samples);
        self.settings = self.context().checked(settings, "")?;
        Ok(self)
    }

    /// The RON file it came from.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// Number of frames.
    pub fn frames(&self) -> u32 {
        self.frames
    }

    /// Frames per second.
    pub fn fps(&self) -> FrameRate {
        self.fps
    }

    /// Image size and sampling (of each view).
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The motion blur, for a sequence that has it (never for a still).
    pub fn motion_blur(&self) -> Option<&MotionBlur> {
        self.motion_blur.as_ref()
    }

    /// The times (in frames) whose pictures make up frame `index`: the instants of its open
    /// shutter with motion blur ([`MotionBlur::times`]), else its own time.
    pub fn exposure_times(&self, index: u32) -> Vec<f64> {
        match &self.motion_blur {
            Some(blur) => blur.times(index),
            None => vec![f64::from(index)],
        }
    }

    /// How the camera's observer moves (a comparison's second camera has its own, in
    /// [`Comparison`]).
    pub fn motion(&self) -> CameraMotion {
        self.motion
    }

    /// The camera's motion (of the rig's centre, for a stereo camera).
    pub fn camera_path(&self) -> &CameraPath {
        &self.camera
    }

    /// What each frame shows: one view or two.
    pub fn view_set(&self) -> &ViewSet {
        &self.view_set
    }

    /// Which tracer back-end renders the rays.
    pub fn tracer(&self) -> TracerMode {
        self.tracer
    }

    /// The integrating back-end's settings.
    pub fn integrator(&self) -> &Integrator {
        &self.integrator
    }

    /// How 8-bit outputs show the film.
    pub fn look(&self) -> &Look {
        &self.look
    }

    /// The files to write.
    pub fn outputs(&self) -> &[Output] {
        &self.outputs
    }

    /// The frames a run renders: `asked`, or every frame without it. A range past the
    /// sequence's last frame is refused, naming the file and `--frames` (the flag that asks
    /// for a range).
    pub fn frame_range(&self, asked: Option<FrameRange>) -> Result<Range<u32>, Error> {
        let frames = asked.map_or(0..self.frames, |asked| asked.range());
        self.context().require(
            frames.end <= self.frames,
            "--frames",
            format!(
                "the sequence has frames 0 to {}, got {}..{}",
                self.frames - 1,
                frames.start,
                frames.end
            ),
        )?;
        Ok(frames)
    }

    /// Checks that `frames` is a part of this sequence (at least one frame, and none past
    /// its end) and, with motion blur, that their instants keep the file's rules where
    /// loading did not check them ([`Overrides::frames`]).
    pub fn check_frames(&self, frames: &Range<u32>) -> Result<(), Error> {
        match FrameRange::new(frames.clone()) {
            Some(asked) => self.frame_range(Some(asked)).map(drop)?,
            None => {
                return Err(self.context().invalid(
                    "--frames",
                    format!("the frame range {}..{} is empty", frames.start, frames.end),
                ));
            }
        }
        let checked = &self.instants_checked;
        if self.motion_blur.is_some()
            && !(checked.start <= frames.start && frames.end <= checked.end)
        {
            self.check_each(frames.clone(), true)?;
        }
        Ok(())
    }

    /// Whether the instants of frame `index` were checked when the file was loaded.
    pub(crate) fn instants_were_checked(&self, index: u32) -> bool {
        self.instants_checked.contains(&index)
    }

    /// The outputs of a run of `frames`: a GIF or a video of part of the sequence is named
    /// for its frames ([`Output::for_frames`]), every other output is as written.
    pub fn outputs_for(&self, frames: &Range<u32>) -> Vec<Output> {
        self.outputs
            .iter()
            .map(|output| output.for_frames(frames, self.frames))
            .collect()
    }

    /// Checks, without creating anything, that every file of a run of `frames` can be
    /// written, and that what the run holds in memory (its GIFs hold every frame of it)
    /// fits.
    pub fn check_outputs_writable(&self, frames: &Range<u32>) -> Result<(), Error> {
        self.check_outputs_writable_unless_stopped(frames, &AtomicBool::new(false))
    }

    /// [`Sequence::check_outputs_writable`], whose probe of ffmpeg ends when `stop` is set.
    pub(crate) fn check_outputs_writable_unless_stopped(
        &self,
        frames: &Range<u32>,
        stop: &AtomicBool,
    ) -> Result<(), Error> {
        self.check_frames(frames)?;
        self.check_memory(&self.context(), frames.len() as u32)?;
        build::check_writable(
            &self.context(),
            (&self.outputs_for(frames), &self.outputs),
            (frames, self.frames),
            &self.inputs,
            stop,
        )
    }

    /// The tracer back-ends of a run of this sequence.
    pub fn tracer_cache(&self) -> TracerCache {
        TracerCache::new(self.tracer, self.integrator)
    }

    /// Frame `index`, which must be below [`Sequence::frames`], at its own time.
    pub fn frame(&self, index: u32) -> FrameSpec {
        self.frame_at(f64::from(index))
    }

    /// The frame at `time` (in frames), which must be a frame's own time or one of the
    /// [`Sequence::exposure_times`] of a frame whose instants were checked: when the
    /// sequence was built (all frames, or those of [`Overrides::frames`]) or by
    /// [`Sequence::check_frames`].
    pub fn frame_at(&self, time: f64) -> FrameSpec {
        let cameras = self
            .cameras(time)
            .expect("every frame's camera was checked when the sequence was built");
        self.frame_with(cameras, time)
            .expect("every frame's camera motion was checked when the sequence was built")
    }

    /// Whether anything changes while frame `index`'s shutter is open: with motion blur,
    /// whether some instant's cameras (their places, turns, fields of view and motions) or
    /// animated parameters (but the exposure, which only 8-bit outputs show) differ from
    /// the frame's own. A frame where nothing does is its own motion blur.
    pub fn moves_while_open(&self, index: u32) -> bool {
        let Some(blur) = &self.motion_blur else {
            return false;
        };
        // The exposure changes only how 8-bit outputs show the film.
        let params = |animation: &SceneTracks, time: f64| animation.at(time).unexposed();
        // An instant that breaks a rule (of a frame not checked yet) counts as a change.
        let seen = |time: f64| {
            let cameras = self.cameras(time).ok()?;
            let frame = self.frame_with(cameras, time).ok()?;
            let cameras: Vec<Camera> = frame.views.iter().map(|v| *v.camera()).collect();
            let compared = match &self.view_set {
                ViewSet::Comparison(comparison) => Some(params(&comparison.animation, time)),
                _ => None,
            };
            Some((cameras, params(&self.animation, time), compared))
        };
        let own = seen(f64::from(index));
        own.is_none() || blur.times(index).into_iter().any(|time| seen(time) != own)
    }

    /// The fingerprints of everything frame `index` depends on in the file: its settings but
    /// its camera path and animation, the contents of the texture files read, and the
    /// frame's own cameras and animated parameters at each time it is seen (every instant
    /// with motion blur); for outputs that show the film through `display` (8-bit and 16-bit
    /// ones) its look and exposure too. With the same program, two frames with the same
    /// fingerprint render to the same films and show them alike.
    pub fn frame_fingerprint(&self, index: u32) -> FrameFingerprint {
        let mut linear = self
            .fingerprint
            .debug(&self.settings)
            .debug(&self.tracer)
            .debug(&self.integrator)
            .debug(&self.motion_blur);
        // The scenes' fixed exposures are in the animated parameters below.
        let mut shown = linear.debug(&self.look);
        let mut times = vec![f64::from(index)];
        times.extend(self.exposure_times(index));
        for time in times {
            // The cameras as they move (a motion changes every picture).
            let cameras: Vec<Camera> = self
                .frame_at(time)
                .views
                .iter()
                .map(|v| *v.camera())
                .collect();
            let mut params = vec![self.animation.at(time)];
            if let ViewSet::Comparison(comparison) = &self.view_set {
                params.push(comparison.animation.at(time));
            }
            shown = shown.debug(&cameras).debug(&params);
            let params: Vec<SceneParams> = params.into_iter().map(SceneParams::unexposed).collect();
            linear = linear.debug(&cameras).debug(&params);
        }
        FrameFingerprint {
            shown: shown.value(),
            linear: linear.value(),
        }
    }

    fn context(&self) -> Context<'_> {
        Context::new(&self.file)
    }

    /// This sequence, after checking what the renderer needs of all its frames together
    /// (memory, for a run of one frame: the least any run holds; a run of more checks again,
    /// see [`Sequence::check_outputs_writable`]) and of each frame.
    fn checked(self) -> Result<Sequence, Error> {
        self.check_memory(&self.context(), 1)?;
        let (before, checked, after) = (
            0..self.instants_checked.start,
            self.instants_checked.clone(),
            self.instants_checked.end..self.frames,
        );
        self.check_each(before, false)?;
        self.check_each(checked, true)?;
        self.check_each(after, false)?;
        Ok(self)
    }

    /// Checks each frame of `frames` at its own time and, with `instants`, at its instants
    /// (in parallel, the error being that of the first frame that breaks a rule).
    fn check_each(&self, frames: Range<u32>, instants: bool) -> Result<(), Error> {
        use rayon::prelude::*;
        let check = |index: u32| {
            let ctx = self.context();
            self.checked_times(index, instants)
                .into_iter()
                .try_for_each(|(time, place)| self.check_frame(&ctx, time, &place))
        };
        match frames
            .into_par_iter()
            .find_first(|&index| check(index).is_err())
        {
            Some(index) => check(index),
            None => Ok(()),
        }
    }

    /// Checks that a run of `frames` frames fits in memory ([`build::check_memory`]).
    fn check_memory(&self, ctx: &Context, frames: u32) -> Result<(), Error> {
        build::check_memory(
            ctx,
            &self.settings,
            frames,
            (self.view_set.count() as u32, self.motion_blur.is_some()),
            &self.outputs,
            &self.look,
        )
    }

    /// The memory a run of `frames` frames holds at once, and the most it may.
    pub fn memory_needed(&self, frames: u32) -> MemoryNeed {
        build::memory_needed(
            &self.settings,
            frames,
            (self.view_set.count() as u32, self.motion_blur.is_some()),
            &self.outputs,
            &self.look,
        )
    }

    /// The times frame `index` is seen at, each with its name in messages: its own time, and
    /// with motion blur and `instants` every instant's.
    fn checked_times(&self, index: u32, instants: bool) -> Vec<(f64, Place)> {
        let mut times = vec![(f64::from(index), Place::Frame(index))];
        if instants && self.motion_blur.is_some() {
            times.extend(
                self.exposure_times(index)
                    .into_iter()
                    .map(|time| (time, Place::Instant(index, time))),
            );
        }
        times
    }

    /// Checks the frame at `time`, named `place` in messages: its cameras can be built and
    /// are outside the horizon, its animated parameters are consistent, and the table
    /// serves it if it must.
    fn check_frame(&self, ctx: &Context, time: f64, place: &Place) -> Result<(), Error> {
        let cameras = self
            .cameras(time)
            .map_err(|e| ctx.invalid("camera", format!("{place}: {e}")))?;
        build::check_outside_horizon(ctx, &cameras, place)?;
        let frame = self.frame_with(cameras, time).map_err(|(view, problem)| {
            let place = self.place_of_view(place, view);
            match problem {
                FrameProblem::Motion(e) => {
                    ctx.invalid(self.motion_field(view), format!("{place}: {e}"))
                }
                FrameProblem::Scene(e) => {
                    let e = e.under(self.scene_field(view));
                    ctx.invalid("animate.keys", format!("{place}: {e}"))
                }
            }
        })?;
        if self.tracer == TracerMode::Table {
            for (i, view) in frame.views.iter().enumerate() {
                build::check_table_serves(ctx, view, &self.place_of_view(place, i))?;
            }
        }
        Ok(())
    }

    /// The section of the file that describes the scene of view `view`.
    fn scene_field(&self, view: usize) -> &'static str {
        match &self.view_set {
            ViewSet::Comparison(comparison) if view == 1 && comparison.own_scene => "compare",
            _ => "scene",
        }
    }

    /// `place` (a frame) in messages about view `view` of it.
    fn place_of_view(&self, place: &Place, view: usize) -> String {
        match &self.view_set {
            ViewSet::Comparison(comparison) if view == 1 && comparison.own_scene => {
                format!("{place}, in the comparison scene")
            }
            ViewSet::Comparison(_) if view == 1 => {
                format!("{place}, for the compare_motion observer")
            }
            _ => place.to_string(),
        }
    }

    /// The camera, or the stereo eyes, at `time`.
    fn cameras(&self, time: f64) -> Result<Vec<Camera>, CameraError> {
        let pose: CameraPose = self.camera.at(time);
        let camera = Camera::look_at(pose.position, pose.look_at, pose.up, pose.fov)?;
        Ok(match &self.view_set {
            ViewSet::Stereo(rig) => {
                let convergence = rig.convergence().unwrap_or_else(|| pose.position.length());
                camera.stereo_eyes(rig.baseline(), convergence).to_vec()
            }
            ViewSet::One | ViewSet::Comparison(_) => vec![camera],
        })
    }

    /// The frame at `time` seen by `cameras` (before their motion), or the index of the view
    /// that cannot be as asked, and why: its camera cannot move so, or its animated
    /// parameters break a rule of the scene.
    fn frame_with(
        &self,
        cameras: Vec<Camera>,
        time: f64,
    ) -> Result<FrameSpec, (usize, FrameProblem)> {
        let params = self.animation.at(time);
        // The rig's centre: both stereo eyes move with it.
        let centre = self.camera.at(time).position;
        let path_motion = self.camera.motion_at(time, f64::from(self.frames - 1));
        let view = |camera: Camera, base: &Scene, params: &SceneParams, motion: &CameraMotion| {
            let velocity = motion
                .velocity(centre, path_motion, params.gravity)
                .map_err(FrameProblem::Motion)?;
            let scene = scene_at(base, params).map_err(FrameProblem::Scene)?;
            let camera = camera
                .moving_at(velocity)
                .expect("a camera motion's velocity is slower than light");
            View::new(camera, scene, params.gravity).map_err(FrameProblem::Scene)
        };
        let views = match &self.view_set {
            ViewSet::One | ViewSet::Stereo(_) => cameras
                .into_iter()
                .map(|camera| view(camera, &self.scene, &params, &self.motion))
                .collect::<Result<Vec<View>, FrameProblem>>()
                .map_err(|e| (0, e))?,
            ViewSet::Comparison(comparison) => vec![
                view(cameras[0], &self.scene, &params, &self.motion).map_err(|e| (0, e))?,
                view(
                    cameras[0],
                    &comparison.scene,
                    &comparison.animation.at(time),
                    &comparison.motion,
                )
                .map_err(|e| (1, e))?,
            ],
        };
        Ok(FrameSpec {
            views,
            exposure: params.exposure as f32,
        })
    }

    /// The field that sets the motion of view `view`'s camera.
    fn motion_field(&self, view: usize) -> &'static str {
        match &self.view_set {
            ViewSet::Comparison(comparison) if view == 1 && comparison.own_motion => {
                "camera.compare_motion"
            }
            _ => "camera.motion",
        }
    }
}

/// The fingerprint of what all frames share beyond what a [`Sequence`] keeps itself (its
/// settings, tracer, display, and per frame the cameras and animated parameters): the
/// file's scenes as written (texture paths as the file gives them) and the contents of each
/// texture file.
fn static_fingerprint(config: &SequenceFile, textures: &[PathBuf]) -> Fingerprint {
    // The exposure only shows the film: [`Sequence::frame_fingerprint`] adds it for the
    // outputs that show it.
    let unexposed = |scene: &SceneConfig| SceneConfig {
        exposure: 0.0,
        ..scene.clone()
    };
    let hash = Fingerprint::default()
        .debug(&unexposed(&config.scene))
        .debug(&config.compare.as_ref().map(unexposed));
    textures.iter().fold(hash, |hash, texture| {
        hash.debug(&Fingerprint::of_file(texture).ok())
    })
}

/// The comparison scene and its tracks, with the motion of its camera (the main camera's
/// `motion` where `camera.compare_motion` does not set it); a comparison of motions alone
/// (`camera.compare_motion` without `compare`) sees the main scene (`main`: the scene, its
/// tracks and its camera's motion). Refused together with a stereo camera.
fn comparison(
    ctx: &Context,
    config: &SequenceFile,
    main: (&Scene, &SceneTracks, CameraMotion),
    frames: u32,
    fps: f64,
    stereo: bool,
) -> Result<Option<Comparison>, Error> {
    let own_motion = config.camera.compare_motion.is_some();
    if config.compare.is_none() && !own_motion {
        return Ok(None);
    }
    ctx.require(
        !stereo,
        if config.compare.is_some() {
            "compare"
        } else {
            "camera.compare_motion"
        },
        "a comparison cannot be combined with a stereo camera (camera.stereo): both need \
         the two images of each frame",
    )?;
    let motion = match config.camera.compare_motion {
        Some(motion) => build::motion(ctx, motion, "camera.compare_motion")?,
        None => main.2,
    };
    let Some(compare) = &config.compare else {
        return Ok(Some(Comparison {
            scene: main.0.clone(),
            animation: main.1.clone(),
            motion,
            own_motion,
            own_scene: false,
        }));
    };
    ctx.require(
        compare.exposure == 0.0 || compare.exposure == config.scene.exposure,
        "compare.exposure",
        format!(
            "both scenes are shown at scene.exposure ({}); leave compare.exposure out, got {}",
            config.scene.exposure, compare.exposure
        ),
    )?;
    let scene = build::scene(ctx, compare).map_err(|e| e.in_field("scene", "compare"))?;
    Ok(Some(Comparison {
        scene,
        animation: build::scene_tracks(ctx, &config.animate, compare, frames, fps)?,
        motion,
        own_motion,
        own_scene: true,
    }))
}

/// `base` with the animated parameters applied, under the rules of each object.
fn scene_at(base: &Scene, params: &SceneParams) -> Checked<Scene> {
    let disk = base
        .disk()
        .map(|disk| disk.with_radii(params.disk_inner, params.disk_outer))
        .transpose()
        .map_err(|e| e.under("disk"))?;
    let dust = base
        .dust()
        .map(|dust| dust.with_strength(params.dust_strength as f32))
        .transpose()
        .map_err(|e| e.under("dust"))?;
    let rotation = DVec3::from_array(params.sky_rotation).as_vec3();
    let sky = base
        .sky()
        .rotated(rotation)
        .map_err(|e| Invalid::new("sky_rotation", e.rule))?;
    Ok(base.clone().with_sky(sky).with_disk(disk).with_dust(dust))
}

/// A frame, or one of motion blur's instants, as messages name it.
#[derive(Clone, Copy, Debug)]
enum Place {
    /// A frame at its own time.
    Frame(u32),
    /// A frame's instant at a time.
    Instant(u32, f64),
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Place::Frame(index) => write!(f, "at frame {index}"),
            Place::Instant(index, time) => {
                write!(f, "at frame {index} (its instant at {time:.4})")
            }
        }
    }
}

/// Why a frame cannot be as its file asks.
#[derive(Debug)]
enum FrameProblem {
    /// The camera cannot move as asked.
    Motion(MotionError),
    /// The animated parameters break a rule of the scene (its field relative to the scene).
    Scene(Invalid),
}

fn apply(config: &mut SequenceFile, overrides: &Overrides, file: &Path) -> Result<(), Error> {
    let ctx = Context::new(file);
    if let Some((width, height)) = overrides.resolution {
        ctx.checked(Settings::check_size(width, height, "--resolution"), "")?;
        config.resolution = (width, height);
    }
    if let Some(samples) = overrides.samples {
        ctx.checked(samples.check(), "--samples")?;
        config.samples = samples.into();
    }
    if let Some(output) = &overrides.output {
        ctx.require(
            config.outputs.len() == 1,
            "outputs",
            format!(
                "--output needs exactly one output in the file, found {}",
                config.outputs.len()
            ),
        )?;
        // Never rewritten: a name that is not UTF-8 cannot be written into the run's
        // records (manifests, lock files) as it is, so it is refused.
        let Some(output) = output.to_str() else {
            return Err(ctx.invalid(
                "--output",
                format!(
                    "the path {} is not valid UTF-8 (shown with � for the bytes that are \
                     not); lensing names every file it writes in UTF-8, so give a path in \
                     UTF-8",
                    output.display()
                ),
            ));
        };
        config.outputs[0] = config.outputs[0].written_to(output);
    }
    if overrides.preview {
        let (width, height) = config.resolution;
        let smaller = |side: u32| (side / 4).max(16).min(side);
        config.resolution = (smaller(width), smaller(height));
        config.samples = SamplesConfig::Grid(1);
        for output in &mut config.outputs {
            let path = output.path_mut();
            *path = preview_name(path);
        }
    }
    Ok(())
}

/// `dir/name.ext` → `dir/name.preview.ext`.
fn preview_name(path: &str) -> String {
    let p = Path::new(path);
    let stem = p
        .file_stem()
        .map(|s| s.to_string_lossy())
        .unwrap_or_default();
    let name = match p.extension() {
        Some(ext) => format!("{stem}.preview.{}", ext.to_string_lossy()),
        None => format!("{stem}.preview"),
    };
    p.with_file_name(name).to_string_lossy().into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preview_names_keep_folder_and_extension() {
        assert_eq!(
            preview_name("output/default.png"),
            "output/default.preview.png"
        );
        assert_eq!(preview_name("a.png"), "a.preview.png");
    }

    #[test]
    fn a_frames_fingerprint_changes_with_the_cameras_motion() {
        let with = |motion: &str| {
            let text = format!(
                "(camera: (position: (0.0, 0.0, -10.0), motion: {motion}), \
                 outputs: [Png(path: \"x.png\")])"
            );
            Sequence::from_ron(&text, Path::new("m.ron"), &Overrides::default())
                .unwrap()
                .frame_fingerprint(0)
        };
        let resting = with("Adiabatic");
        assert_eq!(resting, with("Velocity()"));
        assert_ne!(resting, with("Velocity(x: 0.1)"));
        assert_ne!(with("Velocity(x: 0.1)"), with("Velocity(x: 0.2)"));
        assert_ne!(resting, with("FreeFall"));
    }

    #[test]
    fn a_run_of_more_than_one_frame_needs_the_film_of_the_frame_in_flight() {
        let text = "(frames: 3, resolution: (40, 30), samples: 1, \
                    camera: (orbit: (radius: 12.0)), outputs: [Png(path: \"f.####.png\")])";
        let sequence = Sequence::from_ron(text, Path::new("m.ron"), &Overrides::default()).unwrap();
        let film = 40 * 30 * std::mem::size_of::<crate::render::PixelValue>() as u64;
        let (one, two) = (sequence.memory_needed(1), sequence.memory_needed(2));
        // One manifest record more, and the film of the frame rendered while one is written.
        assert_eq!(two.bytes - one.bytes, film + build::MANIFEST_RECORD_BYTES);
        assert_eq!(
            sequence.memory_needed(3).bytes - two.bytes,
            build::MANIFEST_RECORD_BYTES
        );
    }
}
