//! What a run of a sequence costs: the rays it traces (exactly on a grid, the least and
//! the most with adaptive sampling) and the rate this machine traces them at, from a quick
//! calibration render, for `check` to say how long a run will take before it starts.

use std::ops::Range;
use std::time::Instant;

use super::{MotionBlur, Sequence};
use crate::render::frame::blur_tracers;
use crate::render::{Sampling, Settings, View, extra_time_samples, level_in_stratum, render};
use crate::tracer::Tracer;

/// Pixels across the calibration render (its height keeps the frame's aspect).
const CALIBRATION_WIDTH: u32 = 256;

/// The rays a run traces: the least and the most.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RayCount {
    /// With no pixel refined (all of them on a grid).
    pub least: u64,
    /// With every pixel refined (all of them on a grid).
    pub most: u64,
}

impl Sequence {
    /// The rays a run of `frames` traces: per frame, each view's pixels times the rays per
    /// pixel (k² on a k×k grid; min² and, for a refined pixel, max² more with adaptive
    /// sampling). A frame that moves while a motion blur's shutter is open traces them in
    /// each stratum (a refined pixel fewer: [`level_in_stratum`]), plus at most, were every
    /// pixel to move, every pixel's extra time samples, plus one ray per pixel for the data
    /// passes of an output that writes them; a frame that does not move is traced once.
    pub fn rays(&self, frames: &Range<u32>) -> RayCount {
        let settings = self.settings();
        let pixels = u64::from(settings.width()) * u64::from(settings.height());
        let strata = self.motion_blur().map_or(1, MotionBlur::samples);
        // (least, most) rays per pixel of one of `strata` renders.
        let per_pixel = |strata: u32| match settings.sampling() {
            Sampling::Grid(k) => (u64::from(k * k), u64::from(k * k)),
            Sampling::Adaptive(a) => {
                let side = level_in_stratum(a.max, strata);
                let first = u64::from(a.min * a.min);
                (first, first + u64::from(side * side))
            }
        };
        let (least, most) = per_pixel(strata);
        let (still_least, still_most) = per_pixel(1);
        let views = self.view_set().count() as u64;
        let (renders, data, moving) = match self.motion_blur() {
            None => (1, 0, 0),
            Some(blur) => (
                u64::from(blur.samples()),
                u64::from(settings.passes()),
                u64::from(extra_time_samples(blur.samples())),
            ),
        };
        // Frames in which nothing moves while the shutter is open render once, as stills.
        let blurred = if self.motion_blur().is_some() {
            frames.clone().filter(|&i| self.moves_while_open(i)).count() as u64
        } else {
            0
        };
        let stills = u64::from(frames.end - frames.start) - blurred;
        let per_view = views * pixels;
        RayCount {
            least: per_view * (blurred * (renders * least + data) + stills * still_least),
            most: per_view * (blurred * (renders * most + data + moving) + stills * still_most),
        }
    }

    /// Rays per second this machine traces for frame 0 of this sequence: its first view
    /// rendered at [`CALIBRATION_WIDTH`] pixels across, one ray per pixel, with the
    /// back-end the sequence's own views get (a ray table it needs is built first, or the
    /// orbit legs are all integrated first, not timed); with motion blur, the back-end of
    /// frame 0's instants.
    pub fn calibrate(&self) -> f64 {
        let settings = self.settings();
        let height = (u64::from(settings.height()) * u64::from(CALIBRATION_WIDTH)
            / u64::from(settings.width()))
        .clamp(1, u64::from(CALIBRATION_WIDTH) * 4) as u32;
        let small = Settings::new(CALIBRATION_WIDTH, height, Sampling::Grid(1), false)
            .expect("a small grid-sampled image keeps every rule of the settings");
        let view = &self.frame(0).views[0];
        let tracer = self.calibration_tracer(view);
        if let Tracer::Legs(legs) = &tracer {
            legs.fill();
        }
        let started = Instant::now();
        let (_, stats) = render(view, &tracer, &small);
        stats.rays as f64 / started.elapsed().as_secs_f64().max(1e-9)
    }

    /// The back-end frame 0's first view, `view`, is rendered with: with motion blur, if
    /// it moves while the shutter is open and its instants were checked (a run of other
    /// frames leaves them unchecked), chosen for all its instants and its own time together,
    /// as its render chooses it.
    fn calibration_tracer(&self, view: &View) -> Tracer {
        let cache = self.tracer_cache();
        let blurred = self.motion_blur().is_some()
            && self.instants_were_checked(0)
            && self.moves_while_open(0);
        if !blurred {
            return view.tracer(&cache, self.settings());
        }
        let views: Vec<View> = self
            .exposure_times(0)
            .into_iter()
            .map(|time| self.frame_at(time).views[0].clone())
            .collect();
        blur_tracers(&views, view, &cache, self.settings()).1
    }
}
