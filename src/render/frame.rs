//! A frame of a sequence rendered: each of its views into a film, with motion blur the
//! mean of its time samples.

use std::sync::atomic::AtomicBool;

use super::samples::Sample;
use super::time_samples::Rounds;
use super::{
    Blend, Film, Instants, Moments, Sampling, Settings, Spread, Stats, Target, View,
    extra_time_samples, render_moments_into,
};
use crate::camera::Camera;
use crate::sequence::{FrameSpec, MotionBlur, Sequence};
use crate::tracer::{Tracer, TracerCache};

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

/// The pixel rows a render of a frame blurred by `blur` (if it moves) traces: the image's
/// height for each view, once per stratum of motion blur and per round of its extra time
/// samples (rows whose pixels do not move are passed over), and once more for the data
/// passes.
fn rows_of_frame(sequence: &Sequence, blur: Option<&MotionBlur>) -> u64 {
    let views = sequence.view_set().count() as u64;
    let renders = match blur {
        None => 1,
        Some(blur) => {
            u64::from(blur.samples())
                + u64::from(extra_time_samples(blur.samples()))
                + u64::from(sequence.settings().passes())
        }
    };
    views * renders * u64::from(sequence.settings().height())
}

/// Renders frame `index` of `sequence` with the back-ends of `cache`, or gives up once
/// `stop` is set. Without motion blur each view is rendered at the frame's time; with it,
/// each view is the mean of a render per stratum of the open shutter, in which each pixel
/// is seen at its own instant of the stratum ([`crate::sequence::MotionBlur`],
/// [`Sequence::exposure_times`]), and its data passes (disk coordinates, sky directions)
/// come from a ray through each pixel's centre at the frame's own time. `None` also for a
/// frame whose instants were not checked when the sequence was loaded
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
/// (and motion blur's time samples) need.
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
    let unchecked = sequence.motion_blur().is_some() && !sequence.instants_were_checked(index);
    if unchecked && sequence.check_frames(&(index..index + 1)).is_err() {
        return None;
    }
    let settings = sequence.settings();
    let own = sequence.frame(index);
    // A frame that nothing changes in while the shutter is open is its own blur.
    let blur = sequence
        .motion_blur()
        .filter(|_| sequence.moves_while_open(index));
    let mut renders = Renders {
        settings,
        stop,
        progress,
        rows: RowProgress {
            index,
            done: 0,
            rows: rows_of_frame(sequence, blur),
        },
        stats: Stats::default(),
        spare_rows: Vec::new(),
    };
    let mut blank = || {
        let (width, height) = (settings.width(), settings.height());
        Film::blank_reusing(spare.pop(), width, height, settings.passes())
    };
    let films = match blur {
        None => own
            .views
            .iter()
            .map(|view| {
                let mut film = blank();
                let tracer = view.tracer(cache, settings);
                let moments = Moments::one(view, &tracer);
                renders.render(&moments, settings, (&mut film, Blend::Replace), None)?;
                Some(film)
            })
            .collect::<Option<Vec<Film>>>()?,
        Some(blur) => {
            let instants: Vec<FrameSpec> = sequence
                .exposure_times(index)
                .into_iter()
                .map(|time| sequence.frame_at(time))
                .collect();
            (0..own.views.len())
                .map(|v| {
                    let views: Vec<View> = instants.iter().map(|f| f.views[v].clone()).collect();
                    let mut film = blank();
                    let blurred = Blurred {
                        blur,
                        index,
                        views: &views,
                        own: &own.views[v],
                    };
                    renders.blurred(&blurred, cache, &mut film)?;
                    Some(film)
                })
                .collect::<Option<Vec<Film>>>()?
        }
    };
    Some(RenderedFrame {
        films,
        cameras: own.views.iter().map(|view| *view.camera()).collect(),
        exposure: own.exposure,
        stats: renders.stats,
    })
}

/// One view of a motion-blurred frame: the blur, the frame's number, the view at each
/// instant of its open shutter, and at the frame's own time.
struct Blurred<'a> {
    blur: &'a MotionBlur,
    index: u32,
    views: &'a [View],
    own: &'a View,
}

/// The renders of one frame: their settings, the flag that stops them, the progress they
/// report, their counts, and the sample rows they share.
struct Renders<'a, 'p> {
    settings: &'a Settings,
    stop: &'a AtomicBool,
    progress: &'p mut dyn FnMut(RowProgress),
    rows: RowProgress,
    stats: Stats,
    spare_rows: Vec<Vec<Sample>>,
}

impl Renders<'_, '_> {
    /// Gives the pixels of a blurred view's `film` that moved over its strata (`spread`)
    /// their extra time samples ([`Rounds`]), traced by `tracers` (one per instant); when
    /// none moved, reports the rounds' rows as done.
    fn add_time_samples(
        &mut self,
        view: &Blurred,
        tracers: &[Tracer],
        spread: &[Spread],
        film: &mut Film,
    ) -> Option<()> {
        let rounds = Rounds::new(view.index, view.blur.samples(), view.views.len());
        let Some(moving) = Rounds::moving(spread) else {
            self.rows.done += u64::from(rounds.count()) * u64::from(self.settings.height());
            (self.progress)(self.rows);
            return Some(());
        };
        rounds.weigh_strata(film, &moving);
        let one = self
            .settings
            .with_sampling(Sampling::Grid(1))
            .expect("one sample per pixel keeps every rule of the settings");
        for r in 0..rounds.count() {
            let round = rounds.round(r);
            let moments = Moments {
                views: &view.views[round.range.clone()],
                tracers: &tracers[round.range],
                instants: round.instants,
                strata: 1,
                pixels: Some(&moving),
                offset: round.offset,
            };
            self.render(
                &moments,
                &one,
                (&mut *film, Blend::Add(rounds.weight())),
                None,
            )?;
        }
        Some(())
    }

    /// Renders `moments` with `settings` into the film, put there by the blend, each
    /// pixel's luminance added to `spread` when given; `None` once stopped.
    fn render(
        &mut self,
        moments: &Moments,
        settings: &Settings,
        (film, blend): (&mut Film, Blend),
        spread: Option<&mut [Spread]>,
    ) -> Option<()> {
        let target = Target {
            film,
            blend,
            spread,
            spare_rows: &mut self.spare_rows,
        };
        let before = self.rows.done;
        let (rows, progress) = (&mut self.rows, &mut *self.progress);
        let counts = render_moments_into(moments, settings, target, self.stop, &mut |done| {
            rows.done = before + u64::from(done);
            progress(*rows);
        })?;
        self.stats.add(&counts);
        Some(())
    }

    /// Renders a view of a blurred frame into `film`: its strata added in one by one, each
    /// pixel seen at an instant of its own in each; more time samples for the pixels that
    /// move; and its data passes from a render at the frame's own time.
    fn blurred(&mut self, view: &Blurred, cache: &TracerCache, film: &mut Film) -> Option<()> {
        let (blur, settings) = (view.blur, self.settings);
        let (tracers, own_tracer) = blur_tracers(view.views, view.own, cache, settings);
        let weight = 1.0 / blur.samples() as f32;
        let mut spread = vec![Spread::default(); film.beauty.len()];
        for (stratum, range) in strata(blur) {
            let moments = Moments {
                views: &view.views[range.clone()],
                tracers: &tracers[range.clone()],
                instants: Instants::of_stratum(view.index, stratum, range.len() as u32),
                strata: blur.samples(),
                pixels: None,
                offset: glam::DVec2::splat(0.5),
            };
            let into = (&mut *film, Blend::Add(weight));
            self.render(&moments, settings, into, Some(&mut spread))?;
        }
        self.add_time_samples(view, &tracers, &spread, film)?;
        if settings.passes() {
            let centre = settings
                .with_sampling(Sampling::Grid(1))
                .expect("one sample per pixel keeps every rule of the settings");
            let moments = Moments::one(view.own, &own_tracer);
            self.render(&moments, &centre, (film, Blend::Data), None)?;
        }
        Some(())
    }
}

/// The strata of `blur`'s open shutter: each one's number and the range of its instants
/// among [`crate::sequence::MotionBlur::times`].
fn strata(blur: &MotionBlur) -> impl Iterator<Item = (u32, std::ops::Range<usize>)> {
    let per = blur.instants_per_stratum() as usize;
    (0..blur.samples()).map(move |stratum| {
        let start = stratum as usize * per;
        (stratum, start..start + per)
    })
}

/// The back-ends of a blurred frame's view at each instant (`views`), and of the same view
/// at the frame's own time (`own`, for the data passes), chosen with the sequence's
/// `settings` for all of them together, so that one frame's renders all trace alike
/// ([`TracerCache::for_observers`]).
pub(crate) fn blur_tracers(
    views: &[View],
    own: &View,
    cache: &TracerCache,
    settings: &Settings,
) -> (Vec<Tracer>, Tracer) {
    let observers: Vec<(glam::DVec3, f64)> = views
        .iter()
        .chain(std::iter::once(own))
        .map(|view| (view.camera().position(), view.gravity()))
        .collect();
    let mut tracers = cache.for_observers(&observers, settings.first_pass_rays());
    let own = tracers.pop().expect("one back-end per observer");
    (tracers, own)
}
