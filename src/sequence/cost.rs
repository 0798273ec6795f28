//! What a run of a sequence costs: the rays it traces (exactly on a grid, the least and
//! the most with adaptive sampling) and the rate this machine traces them at, from a quick
//! calibration render, for `check` to say how long a run will take before it starts.

use std::ops::Range;
use std::time::Instant;

use super::Sequence;
use crate::render::{Sampling, Settings, render};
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
    /// sampling), at each of motion blur's sub-frames, plus one ray per pixel for the data
    /// passes of a blurred frame that writes them.
    pub fn rays(&self, frames: &Range<u32>) -> RayCount {
        let settings = self.settings();
        let pixels = u64::from(settings.width()) * u64::from(settings.height());
        let (least, most) = match settings.sampling() {
            Sampling::Grid(k) => (u64::from(k * k), u64::from(k * k)),
            Sampling::Adaptive(a) => (
                u64::from(a.min * a.min),
                u64::from(a.min * a.min + a.max * a.max),
            ),
        };
        let views = self.view_set().count() as u64;
        let mut count = RayCount { least: 0, most: 0 };
        for index in frames.clone() {
            let (renders, data) = match self.motion_blur() {
                None => (1, 0),
                Some(_) => (
                    self.exposure_times(index).len() as u64,
                    u64::from(settings.passes()),
                ),
            };
            count.least += views * pixels * (renders * least + data);
            count.most += views * pixels * (renders * most + data);
        }
        count
    }

    /// Rays per second this machine traces for frame 0 of this sequence: its first view
    /// rendered at [`CALIBRATION_WIDTH`] pixels across, one ray per pixel, with the
    /// back-end the sequence's own views get (a ray table it needs is built first, or the
    /// orbit legs are all integrated first, not timed).
    pub fn calibrate(&self) -> f64 {
        let settings = self.settings();
        let height = (u64::from(settings.height()) * u64::from(CALIBRATION_WIDTH)
            / u64::from(settings.width()))
        .clamp(1, u64::from(CALIBRATION_WIDTH) * 4) as u32;
        let small = Settings::new(CALIBRATION_WIDTH, height, Sampling::Grid(1), false)
            .expect("a small grid-sampled image keeps every rule of the settings");
        let view = &self.frame(0).views[0];
        let tracer = view.tracer(&self.tracer_cache(), settings);
        if let Tracer::Legs(legs) = &tracer {
            legs.fill();
        }
        let started = Instant::now();
        let (_, stats) = render(view, &tracer, &small);
        stats.rays as f64 / started.elapsed().as_secs_f64().max(1e-9)
    }
}
