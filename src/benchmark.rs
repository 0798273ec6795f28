//! Standard scenes for measuring speed: `lensing bench` and the divan benchmarks render
//! these, so that figures from different machines and commits compare.

use std::path::Path;
use std::time::Instant;

use crate::render::{Stats, render};
use crate::sequence::{Overrides, Sequence};
use crate::tracer::TracerMode;
use crate::tracer::table::RayTable;

/// The default scene (`sequences/default.ron`), the original tracer's default view.
const DEFAULT_SCENE: &str = include_str!("../sequences/default.ron");

/// The default scene at `width`×`height`, one sample per pixel, with the `tracer` back-end.
pub fn default_scene(width: u32, height: u32, tracer: TracerMode) -> Sequence {
    let overrides = Overrides {
        resolution: Some((width, height)),
        samples: Some(1),
        ..Overrides::default()
    };
    let mut sequence = Sequence::from_ron(
        DEFAULT_SCENE,
        Path::new("sequences/default.ron"),
        &overrides,
    )
    .expect("the embedded default scene is valid");
    sequence.tracer = tracer;
    sequence
}

/// Renders frame 0 of `sequence` once (building any ray table first, outside the timing)
/// and returns the seconds the render took and its counts.
pub fn time_frame(sequence: &Sequence) -> (f64, Stats) {
    let tracers = sequence.tracers();
    let spec = sequence.frame(0).expect("benchmark scenes are valid");
    let frame = spec.frame(0, &tracers);
    let started = Instant::now();
    let (_, stats) = render(&frame, &sequence.settings);
    (started.elapsed().as_secs_f64(), stats)
}

/// Seconds to build the ray table of an observer at `radius` in full gravity.
pub fn time_table_build(radius: f64) -> f64 {
    let started = Instant::now();
    let table = RayTable::build(radius, 1.0);
    let seconds = started.elapsed().as_secs_f64();
    drop(table);
    seconds
}

/// The median of `runs` measurements of `measure`.
pub fn median(runs: usize, mut measure: impl FnMut() -> f64) -> f64 {
    let mut times: Vec<f64> = (0..runs.max(1)).map(|_| measure()).collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}
