//! Standard scenes for measuring speed: `lensing bench` and the divan benchmarks render
//! these, so that figures from different machines and commits compare.

use std::path::Path;
use std::time::Instant;

use crate::color::tone::ToneTransform;
use crate::encode::png::beauty_srgb8;
use crate::render::{Adaptive, Sampling};
use crate::render::{Stats, render};
use crate::sequence::{Overrides, Sequence};
use crate::tracer::table::RayTable;
use crate::tracer::table::legs::OrbitLegs;
use crate::tracer::{Integrator, Scheme, TracerMode};

/// The default scene (`sequences/default.ron`), the original tracer's default view.
const DEFAULT_SCENE: &str = include_str!("../sequences/default.ron");

/// The physical disk (`sequences/blackbody.ron`), with bloom and a filmic curve.
const BLACKBODY_SCENE: &str = include_str!("../sequences/blackbody.ron");

/// The default scene at `width`×`height`, one sample per pixel, with the `tracer` back-end.
pub fn default_scene(width: u32, height: u32, tracer: TracerMode) -> Sequence {
    embedded(
        DEFAULT_SCENE,
        "sequences/default.ron",
        (width, height, Sampling::Grid(1)),
        tracer,
    )
}

/// The blackbody scene at `width`×`height`, one sample per pixel, with the `tracer`
/// back-end.
pub fn blackbody_scene(width: u32, height: u32, tracer: TracerMode) -> Sequence {
    embedded(
        BLACKBODY_SCENE,
        "sequences/blackbody.ron",
        (width, height, Sampling::Grid(1)),
        tracer,
    )
}

/// The embedded scene `text` (the file `name`) at `width`×`height` with `samples`, traced
/// by `tracer`.
fn embedded(
    text: &str,
    name: &str,
    (width, height, samples): (u32, u32, Sampling),
    tracer: TracerMode,
) -> Sequence {
    let overrides = Overrides {
        resolution: Some((width, height)),
        samples: Some(samples),
        ..Overrides::default()
    };
    Sequence::from_ron(text, Path::new(name), &overrides)
        .and_then(|sequence| sequence.with_tracer(tracer))
        .expect("the embedded scenes are valid with every back-end")
}

/// Renders frame 0 of `sequence` once (building any ray table first, outside the timing)
/// and returns the seconds the render took and its counts.
pub fn time_frame(sequence: &Sequence) -> (f64, Stats) {
    let view = &sequence.frame(0).views[0];
    let tracer = view.tracer(&sequence.tracer_cache(), sequence.settings());
    let started = Instant::now();
    let (_, stats) = render(view, &tracer, sequence.settings());
    (started.elapsed().as_secs_f64(), stats)
}

/// Renders frame 0 of `sequence` and returns the seconds its look took: bloom,
/// exposure and tone curve to 8-bit sRGB, as for a PNG (without the PNG encoding).
pub fn time_look(sequence: &Sequence) -> f64 {
    let spec = sequence.frame(0);
    let view = &spec.views[0];
    let tracer = view.tracer(&sequence.tracer_cache(), sequence.settings());
    let (film, _) = render(view, &tracer, sequence.settings());
    let films = [film];
    let started = Instant::now();
    let (shown, transform) = sequence.look().prepare(&films, spec.exposure);
    std::hint::black_box(beauty_srgb8(&shown[0], &transform));
    started.elapsed().as_secs_f64()
}

/// How a sampling of the default scene compares with a 16×16 reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quality {
    /// Median seconds to render the frame.
    pub seconds: f64,
    /// Mean absolute difference from the reference, in 8-bit sRGB levels over all channels.
    pub mean_error: f64,
    /// The 99th percentile of the absolute differences, in 8-bit levels.
    pub p99_error: u8,
    /// Pixels refined, for adaptive sampling.
    pub refined: u64,
}

/// The default scene at `width`×`height` with each of `samplings`, against the same
/// scene rendered with 16×16 samples per pixel, compared in 8-bit sRGB (exposure 0, clip,
/// as its PNG): the median of `runs` render times, and the errors.
pub fn quality(width: u32, height: u32, samplings: &[Sampling], runs: usize) -> Vec<Quality> {
    let scene = |samples| {
        embedded(
            DEFAULT_SCENE,
            "sequences/default.ron",
            (width, height, samples),
            TracerMode::Auto,
        )
    };
    let image = |sequence: &Sequence| {
        let view = &sequence.frame(0).views[0];
        let tracer = view.tracer(&sequence.tracer_cache(), sequence.settings());
        let (film, stats) = render(view, &tracer, sequence.settings());
        (beauty_srgb8(&film, &ToneTransform::exposure(0.0)), stats)
    };
    let (reference, _) = image(&scene(Sampling::Grid(16)));
    samplings
        .iter()
        .map(|&samples| {
            let sequence = scene(samples);
            let (picture, stats) = image(&sequence);
            let mut differences: Vec<u8> = picture
                .iter()
                .zip(&reference)
                .map(|(a, b)| a.abs_diff(*b))
                .collect();
            let total: u64 = differences.iter().map(|&d| u64::from(d)).sum();
            differences.sort_unstable();
            Quality {
                seconds: median(runs, || time_frame(&sequence).0),
                mean_error: total as f64 / differences.len() as f64,
                p99_error: differences[differences.len() * 99 / 100],
                refined: stats.refined,
            }
        })
        .collect()
}

/// Seconds to build the ray table of an observer at `radius` in full gravity from orbit
/// legs already made (what each further radius of a moving camera costs).
pub fn time_table_build(radius: f64) -> f64 {
    let legs = OrbitLegs::new(1.0);
    legs.fill();
    let started = Instant::now();
    let table = RayTable::from_legs(radius, &legs);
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

/// One measurement of `lensing bench`'s speed table.
#[derive(Clone, Copy, Debug)]
pub struct SpeedCase {
    /// What is measured, as the table names it.
    pub name: &'static str,
    measure: Measure,
}

/// What a [`SpeedCase`] times.
#[derive(Clone, Copy, Debug)]
enum Measure {
    /// Frame 0 of a standard scene at a size, with a back-end (and a Dormand–Prince
    /// tolerance for the integrating one), in at most `most_runs` runs.
    Frame {
        scene: fn(u32, u32, TracerMode) -> Sequence,
        size: (u32, u32),
        tracer: TracerMode,
        tolerance: Option<f64>,
        most_runs: usize,
    },
    /// The look of the blackbody scene at 1920×1080 ([`time_look`]).
    Look,
    /// A ray table's build at a radius from made legs ([`time_table_build`]).
    TableBuild(f64),
}

/// A row of the speed table: the median seconds of a [`SpeedCase`], and its rays per second
/// where it traces rays.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedRow {
    /// The case's name.
    pub name: &'static str,
    /// Median seconds.
    pub seconds: f64,
    /// Rays traced per second, for a frame.
    pub rays_per_second: Option<f64>,
}

/// The cases of `lensing bench`'s speed table, in its order: the default scene with the
/// table and with integration at three tolerances (those in at most 3 runs), the blackbody
/// scene, its look, and a ray table's build.
pub fn speed_cases() -> Vec<SpeedCase> {
    let frame = |name, scene, size, tracer, tolerance, most_runs| SpeedCase {
        name,
        measure: Measure::Frame {
            scene,
            size,
            tracer,
            tolerance,
            most_runs,
        },
    };
    let (default, blackbody): (fn(u32, u32, TracerMode) -> Sequence, _) =
        (default_scene, blackbody_scene);
    let (table, integrate, all) = (TracerMode::Table, TracerMode::Integrate, usize::MAX);
    vec![
        frame(
            "default scene 1024x786, table",
            default,
            (1024, 786),
            table,
            None,
            all,
        ),
        frame(
            "default scene 1920x1080, table",
            default,
            (1920, 1080),
            table,
            None,
            all,
        ),
        frame(
            "default scene 1024x786, integrate (tol 1e-7)",
            default,
            (1024, 786),
            integrate,
            Some(1e-7),
            3,
        ),
        frame(
            "default scene 1024x786, integrate (tol 1e-4)",
            default,
            (1024, 786),
            integrate,
            Some(1e-4),
            3,
        ),
        frame(
            "default scene 1024x786, integrate (tol 1e-3)",
            default,
            (1024, 786),
            integrate,
            Some(1e-3),
            3,
        ),
        frame(
            "blackbody scene 1920x1080, table",
            blackbody,
            (1920, 1080),
            table,
            None,
            all,
        ),
        SpeedCase {
            name: "blackbody 1920x1080: bloom + tone map to sRGB",
            measure: Measure::Look,
        },
        SpeedCase {
            name: "ray table build from its orbit legs (r = 20)",
            measure: Measure::TableBuild(20.0),
        },
    ]
}

impl SpeedCase {
    /// Measures the case: the median of `runs` runs (fewer where the case says so).
    pub fn measure(&self, runs: usize) -> SpeedRow {
        let (seconds, rays_per_second) = match self.measure {
            Measure::Frame {
                scene,
                size: (width, height),
                tracer,
                tolerance,
                most_runs,
            } => {
                let mut sequence = scene(width, height, tracer);
                if let Some(tolerance) = tolerance {
                    let scheme = Scheme::DormandPrince { tolerance };
                    let integrator = Integrator::new(scheme, sequence.integrator().max_steps())
                        .expect("the benchmark tolerances are valid");
                    sequence = sequence.with_integrator(integrator);
                }
                let mut rays = 0;
                let seconds = median(runs.min(most_runs), || {
                    let (seconds, stats) = time_frame(&sequence);
                    rays = stats.rays;
                    seconds
                });
                (seconds, Some(rays as f64 / seconds))
            }
            Measure::Look => {
                let scene = blackbody_scene(1920, 1080, TracerMode::Table);
                (median(runs, || time_look(&scene)), None)
            }
            Measure::TableBuild(radius) => (median(runs, || time_table_build(radius)), None),
        };
        SpeedRow {
            name: self.name,
            seconds,
            rays_per_second,
        }
    }
}

/// A whole-process row of `lensing bench`: `lensing render` of one of the frozen scenes of
/// `benches/scenes/`, timed from outside, start-up and the files written included.
#[derive(Clone, Copy, Debug)]
pub struct WholeProcessCase {
    /// What is measured, as the table names it.
    pub name: &'static str,
    /// The scene, relative to the repository.
    pub scene: &'static str,
    /// Further arguments of `lensing render`.
    pub args: &'static [&'static str],
    /// The name of the `--output` file (in a scratch folder).
    pub output: &'static str,
    /// The most runs it is measured in.
    pub most_runs: usize,
}

/// The whole-process rows of `lensing bench`: the first three measurements of the speed
/// work's targets (docs/PERFORMANCE.md), the long two in at most 3 runs.
pub fn whole_process_cases() -> Vec<WholeProcessCase> {
    vec![
        WholeProcessCase {
            name: "default.ron 1024x786, 1 sample",
            scene: "benches/scenes/default.ron",
            args: &["--resolution", "1024x786", "--samples", "1"],
            output: "default.png",
            most_runs: usize::MAX,
        },
        WholeProcessCase {
            name: "turntable_1080.ron (24 frames 1920x1080)",
            scene: "benches/scenes/turntable_1080.ron",
            args: &[],
            output: "turntable.####.png",
            most_runs: 3,
        },
        WholeProcessCase {
            name: "orbit.ron 640x360, 1 sample (120-frame GIF)",
            scene: "benches/scenes/orbit.ron",
            args: &["--resolution", "640x360", "--samples", "1"],
            output: "orbit.gif",
            most_runs: 3,
        },
    ]
}

/// The samplings `lensing bench`'s quality rows compare with 16×16, each with its name.
pub fn quality_samplings() -> Vec<(&'static str, Sampling)> {
    vec![
        ("1x1", Sampling::Grid(1)),
        (
            "adaptive (defaults)",
            Sampling::Adaptive(Adaptive::default()),
        ),
        ("4x4", Sampling::Grid(4)),
    ]
}
