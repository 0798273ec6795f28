//! A frame of a sequence rendered: each of its views into a film, motion blur's
//! sub-frames averaged.

use std::sync::atomic::AtomicBool;

use super::{Blend, Film, Sampling, Settings, Stats, View, render_into};
use crate::camera::Camera;
use crate::sequence::{FrameSpec, Sequence};
use crate::tracer::TracerCache;

/// One frame rendered: a film per view, and what showing them needs.
#[derive(Clone, Debug)]
pub struct RenderedFrame {
    films: Vec<Film>,
    cameras: Vec<Camera>,
    exposure: f32,
    stats: Stats,
}

impl RenderedFrame {
    /// A film per view (one, or the two of a stereo camera or a comparison).
    pub fn films(&self) -> &[Film] {
        &self.films
    }

    /// The camera of each view, at the frame's own time.
    pub fn cameras(&self) -> &[Camera] {
        &self.cameras
    }

    /// Exposure of 8-bit outputs in stops, at the frame's own time.
    pub fn exposure(&self) -> f32 {
        self.exposure
    }

    /// Counts over its renders.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// Its films, for a later frame to render into ([`render_frame_reporting`]).
    pub(crate) fn into_films(self) -> Vec<Film> {
        self.films
    }
}

/// The pixel rows a render of frame `index` traces: the image's height for each view, at
/// each of motion blur's sub-frames and once more for the data passes.
fn rows_of_frame(sequence: &Sequence, index: u32) -> u64 {
    let views = sequence.view_set().count() as u64;
    let renders = if sequence.motion_blur().is_none() {
        1
    } else {
        let data = u64::from(sequence.settings().passes());
        sequence.exposure_times(index).len() as u64 + data
    };
    views * renders * u64::from(sequence.settings().height())
}

/// Renders frame `index` of `sequence` with the back-ends of `cache`, or gives up once
/// `stop` is set. Without motion blur each view is rendered at the frame's time; with it,
/// each view is the mean of its renders at the sub-frame times
/// ([`Sequence::exposure_times`]), and its data passes (disk coordinates, sky directions)
/// come from a ray through each pixel's centre at the frame's own time. `None` also for a
/// frame whose sub-frames were not checked when the sequence was loaded
/// ([`crate::Overrides::frames`]) and break a rule ([`Sequence::check_frames`] says which).
pub fn render_frame(
    sequence: &Sequence,
    index: u32,
    cache: &TracerCache,
    stop: &AtomicBool,
) -> Option<RenderedFrame> {
    render_frame_reporting(sequence, index, cache, stop, &mut |_| {}, Vec::new())
}

/// How far the render of a frame has got: pixel rows finished of all the rows its views
/// (and motion blur's sub-frames) need.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RowProgress {
    /// The frame (numbered from 0).
    pub index: u32,
    /// Rows finished so far.
    pub done: u64,
    /// Rows the frame needs in all.
    pub rows: u64,
}

/// [`render_frame`], calling `progress` after every chunk of rows rendered, and rendering
/// into the memory of `spare` (the films of a frame written already) where it can.
pub(crate) fn render_frame_reporting(
    sequence: &Sequence,
    index: u32,
    cache: &TracerCache,
    stop: &AtomicBool,
    progress: &mut dyn FnMut(RowProgress),
    mut spare: Vec<Film>,
) -> Option<RenderedFrame> {
    let unchecked = sequence.motion_blur().is_some() && !sequence.sub_frames_were_checked(index);
    if unchecked && sequence.check_frames(&(index..index + 1)).is_err() {
        return None;
    }
    let settings = sequence.settings();
    let own = sequence.frame(index);
    let mut stats = Stats::default();
    let mut rows = RowProgress {
        index,
        done: 0,
        rows: rows_of_frame(sequence, index),
    };
    let mut render = |view: &View, settings: &Settings, into: (&mut Film, Blend)| {
        let before = rows.done;
        let counts = render_into(
            view,
            // The back-end of the sequence's own settings, also for the data passes'
            // one-sample render: one frame's renders all trace alike.
            &view.tracer(cache, sequence.settings()),
            settings,
            into,
            stop,
            &mut |done| {
                rows.done = before + u64::from(done);
                progress(rows);
            },
        )?;
        stats.add(&counts);
        Some(())
    };
    let mut blank = || {
        let (width, height) = (settings.width(), settings.height());
        Film::blank_reusing(spare.pop(), width, height, settings.passes())
    };
    let films = if sequence.motion_blur().is_none() {
        own.views
            .iter()
            .map(|view| {
                let mut film = blank();
                render(view, settings, (&mut film, Blend::Replace))?;
                Some(film)
            })
            .collect::<Option<Vec<Film>>>()?
    } else {
        let times = sequence.exposure_times(index);
        let weight = 1.0 / times.len() as f32;
        let centre = settings
            .with_sampling(Sampling::Grid(1))
            .expect("one sample per pixel keeps every rule of the settings");
        (0..own.views.len())
            .map(|v| {
                // Each sub-frame is added into the one film as it is rendered, and only
                // its camera and scene are held: memory does not grow with the sub-frames.
                let mut film = blank();
                for &time in &times {
                    let frame: FrameSpec = sequence.frame_at(time);
                    render(&frame.views[v], settings, (&mut film, Blend::Add(weight)))?;
                }
                if settings.passes() {
                    render(&own.views[v], &centre, (&mut film, Blend::Data))?;
                }
                Some(film)
            })
            .collect::<Option<Vec<Film>>>()?
    };
    Some(RenderedFrame {
        films,
        cameras: own.views.iter().map(|view| *view.camera()).collect(),
        exposure: own.exposure,
        stats,
    })
}
