//! Renders one view of a frame: traces k×k samples per pixel, shades them, and averages
//! them into a [`Film`]; [`look`] prepares films for 8-bit outputs ([`bloom`], tone
//! transform).
//!
//! The view is rendered in chunks of rows, each in two parallel passes. The first traces every
//! sample row the chunk needs (its own rows and one beyond each side, rows already traced
//! for the previous chunk being kept) and composites what lies in front of each path's end.
//! The second estimates each sample's pixel footprint on the sky (or horizon) from its
//! neighbours' end directions, shades the ends over those footprints, and averages each
//! pixel's samples, written in place into the film. Rows are independent, so the result does
//! not depend on the number of threads. Each sample row's rays are traced together
//! ([`Tracer::trace_each`]), which the table back-end turns into speed.

pub mod bloom;
mod film;
pub(crate) mod frame;
mod instants;
pub mod look;
mod pixel;
mod refine;
mod samples;
mod time_samples;

pub(crate) use film::Blend;
pub use film::{Beauty, Film, Passes, PixelData, PixelValue};
pub use frame::{RenderedFrame, RowProgress, render_frame};
pub use instants::Instants;
pub(crate) use time_samples::{Spread, extra_time_samples};

use std::sync::atomic::{AtomicBool, Ordering};

use glam::{DVec2, Vec2};
use rayon::prelude::*;

use crate::camera::Camera;
use crate::rules::{Checked, in_range, require};
use crate::scene::texture::equirect_uv;
use crate::scene::{End, FrontShading, Scene};
use crate::tracer::{Ending, Path, Tracer, TracerCache};
use pixel::Shading;
use refine::{Refinement, refine as refine_pixels};
use samples::{LensMap, Sample, SampleGrid, Tracing};

/// Sample rows per chunk (about; chunks hold whole pixel rows).
const CHUNK_SAMPLE_ROWS: u32 = 64;

/// One view of a frame: a camera, what it sees, and the gravity the light moves in.
#[derive(Clone, Debug)]
pub struct View {
    camera: Camera,
    scene: Scene,
    gravity: f64,
}

impl View {
    /// The least and greatest gravity strength.
    pub const GRAVITY: (f64, f64) = (0.0, 1.0);

    /// `scene` seen by `camera` with gravity of strength `gravity` from 0 (flat space) to
    /// 1 (the Schwarzschild metric).
    pub fn new(camera: Camera, scene: Scene, gravity: f64) -> Checked<View> {
        View::check_gravity(gravity, "gravity")?;
        Ok(View {
            camera,
            scene,
            gravity,
        })
    }

    /// The rule of a gravity strength, given as `field`.
    pub fn check_gravity(gravity: f64, field: &str) -> Checked<()> {
        in_range(gravity, View::GRAVITY, field)
    }

    /// The observer's camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// What is there to see.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Gravity strength s in [0, 1].
    pub fn gravity(&self) -> f64 {
        self.gravity
    }

    /// The back-end `cache` chooses for this view's observer, rendered with `settings`.
    pub fn tracer(&self, cache: &TracerCache, settings: &Settings) -> Tracer {
        let rays = settings.first_pass_rays();
        cache.for_observer(self.camera.position(), self.gravity, rays)
    }
}

/// How many samples each pixel gets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sampling {
    /// k×k samples on a regular grid in every pixel.
    Grid(u32),
    /// A first pass of `min`×`min` samples per pixel, then `max`×`max` where it matters.
    Adaptive(Adaptive),
}

/// The settings of adaptive sampling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptive {
    /// k of the first pass's k×k samples in every pixel.
    pub min: u32,
    /// k of the k×k samples of a refined pixel.
    pub max: u32,
    /// Relative change of linear luminance between neighbouring samples above which a
    /// pixel is refined.
    pub threshold: f32,
}

impl Default for Adaptive {
    fn default() -> Adaptive {
        Adaptive {
            min: 1,
            max: 8,
            threshold: 0.01,
        }
    }
}

/// Largest k of k×k samples per pixel.
pub const MAX_SAMPLES: u32 = 16;

impl Sampling {
    /// Its rules: every k from 1 to [`MAX_SAMPLES`], an adaptive `min` at most its `max`,
    /// a threshold not negative. Errors of an adaptive sampling name `min`, `max` or
    /// `threshold`; a grid's name the sampling itself.
    pub fn check(&self) -> Checked<()> {
        let k = |k: u32, field: &str| {
            require(
                (1..=MAX_SAMPLES).contains(&k),
                field,
                format_args!("must be between 1 and {MAX_SAMPLES}, got {k}"),
            )
        };
        match *self {
            Sampling::Grid(samples) => k(samples, ""),
            Sampling::Adaptive(Adaptive {
                min,
                max,
                threshold,
            }) => {
                k(min, "min")?;
                k(max, "max")?;
                require(
                    min <= max,
                    "min",
                    format_args!("must be at most max ({max}), got {min}"),
                )?;
                require(
                    threshold.is_finite() && threshold >= 0.0,
                    "threshold",
                    format_args!("must be a number of at least 0, got {threshold}"),
                )
            }
        }
    }

    /// k of the k×k samples every pixel gets first.
    pub fn first_pass(&self) -> u32 {
        match *self {
            Sampling::Grid(k) => k,
            Sampling::Adaptive(adaptive) => adaptive.min,
        }
    }

    /// The refinement, if sampling is adaptive.
    pub fn refinement(&self) -> Option<Adaptive> {
        match *self {
            Sampling::Grid(_) => None,
            Sampling::Adaptive(adaptive) => Some(adaptive),
        }
    }
}

impl std::fmt::Display for Sampling {
    /// As `lensing check` and `render` say it: "2x2", or "adaptive 1x1 to 8x8 (threshold
    /// 0.01)".
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Sampling::Grid(k) => write!(f, "{k}x{k}"),
            Sampling::Adaptive(Adaptive {
                min,
                max,
                threshold,
            }) => write!(
                f,
                "adaptive {min}x{min} to {max}x{max} (threshold {threshold})"
            ),
        }
    }
}

/// Image size and sampling, built by [`Settings::new`], which checks their rules.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    width: u32,
    height: u32,
    sampling: Sampling,
    passes: bool,
}

/// Largest image side.
pub const MAX_SIDE: u32 = 16_384;

impl Settings {
    /// Images of `width` × `height` pixels (each side from 1 to [`MAX_SIDE`]) with
    /// `sampling` (see [`Sampling::check`]), rendering the passes (sky, disk, dust and
    /// horizon emission, disk and sky data) besides the beauty image when `passes` (only EXR
    /// outputs use them). Errors name `resolution` or `samples`.
    pub fn new(width: u32, height: u32, sampling: Sampling, passes: bool) -> Checked<Settings> {
        Settings::check_size(width, height, "resolution")?;
        sampling.check().map_err(|e| e.under("samples"))?;
        Ok(Settings {
            width,
            height,
            sampling,
            passes,
        })
    }

    /// The rule of an image size, given as `field`.
    pub fn check_size(width: u32, height: u32, field: &str) -> Checked<()> {
        require(
            (1..=MAX_SIDE).contains(&width) && (1..=MAX_SIDE).contains(&height),
            field,
            format_args!("width and height must be between 1 and {MAX_SIDE}, got {width}x{height}"),
        )
    }

    /// The same settings, rendering the passes besides the beauty image or not.
    #[must_use]
    pub fn with_passes(self, passes: bool) -> Settings {
        Settings { passes, ..self }
    }

    /// The same settings with another sampling, under the same rules.
    pub fn with_sampling(&self, sampling: Sampling) -> Checked<Settings> {
        Settings::new(self.width, self.height, sampling, self.passes)
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Samples per pixel.
    pub fn sampling(&self) -> Sampling {
        self.sampling
    }

    /// Rays the first pass traces: a k×k grid in every pixel.
    pub fn first_pass_rays(&self) -> u64 {
        let k = u64::from(self.sampling.first_pass());
        u64::from(self.width) * u64::from(self.height) * k * k
    }

    /// Whether the passes besides the beauty image are rendered.
    pub fn passes(&self) -> bool {
        self.passes
    }
}

/// Counts from a render.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Rays traced (including the apron rows bands share).
    pub rays: u64,
    /// Integration steps over all rays.
    pub steps: u64,
    /// Rays given up at the step limit (shaded black).
    pub step_limit: u64,
    /// Rays whose state became NaN or infinite (shaded black).
    pub non_finite: u64,
    /// Pixels rendered (of every view, and every stratum of motion blur).
    pub pixels: u64,
    /// Of those, pixels refined by adaptive sampling.
    pub refined: u64,
}

impl Stats {
    /// Counts one traced ray.
    fn count(&mut self, path: &Path) {
        self.rays += 1;
        self.steps += u64::from(path.steps);
        match path.ending {
            Ending::StepLimit => self.step_limit += 1,
            Ending::NonFinite => self.non_finite += 1,
            _ => {}
        }
    }

    /// Adds another render's counts.
    pub fn add(&mut self, other: &Stats) {
        self.rays += other.rays;
        self.steps += other.steps;
        self.step_limit += other.step_limit;
        self.non_finite += other.non_finite;
        self.pixels += other.pixels;
        self.refined += other.refined;
    }

    /// Rays that ended in a numerical fault.
    pub fn faults(&self) -> u64 {
        self.step_limit + self.non_finite
    }
}

/// The most memory the traced samples of one view's render hold at once, in bytes: the
/// window of sample rows a chunk of pixel rows needs (its rows, `k` sample rows each, and
/// one above and below), each `width·k` samples, and as many spare rows kept for reuse.
/// It grows with the samples per pixel, k².
pub fn sample_window_bytes(settings: &Settings) -> u64 {
    let k = u64::from(settings.sampling.first_pass());
    let rows_per_chunk = (u64::from(CHUNK_SAMPLE_ROWS) / k).max(1);
    let rows = rows_per_chunk * k + 2;
    2 * rows * u64::from(settings.width) * k * std::mem::size_of::<samples::Sample>() as u64
}

/// Renders one view, its rays traced by `tracer`.
pub fn render(view: &View, tracer: &Tracer, settings: &Settings) -> (Film, Stats) {
    render_unless_stopped(view, tracer, settings, &AtomicBool::new(false))
        .expect("a flag nobody sets never stops the render")
}

/// Renders one view, giving up between chunks of rows (returning `None`) once `stop` is
/// set.
pub fn render_unless_stopped(
    view: &View,
    tracer: &Tracer,
    settings: &Settings,
    stop: &AtomicBool,
) -> Option<(Film, Stats)> {
    render_reporting(view, tracer, settings, stop, &mut |_| {})
}

/// [`render_unless_stopped`], calling `rows_done` with the number of pixel rows finished
/// after each chunk of rows.
pub(crate) fn render_reporting(
    view: &View,
    tracer: &Tracer,
    settings: &Settings,
    stop: &AtomicBool,
    rows_done: &mut dyn FnMut(u32),
) -> Option<(Film, Stats)> {
    let mut film = Film::blank(settings.width, settings.height, settings.passes);
    let stats = render_into(
        view,
        tracer,
        settings,
        (&mut film, Blend::Replace),
        stop,
        rows_done,
    )?;
    Some((film, stats))
}

/// Renders one view into `film` (of the settings' size, with passes when they are
/// rendered), each pixel put there as `blend` says, pixel row by pixel row as they are
/// finished; otherwise as [`render_reporting`].
pub(crate) fn render_into(
    view: &View,
    tracer: &Tracer,
    settings: &Settings,
    (film, blend): (&mut Film, Blend),
    stop: &AtomicBool,
    rows_done: &mut dyn FnMut(u32),
) -> Option<Stats> {
    let target = Target {
        film,
        blend,
        spread: None,
        spare_rows: &mut Vec::new(),
    };
    render_moments_into(
        &Moments::one(view, tracer),
        settings,
        target,
        stop,
        rows_done,
    )
}

/// Where a render's pixels go: into `film` as `blend` says, each pixel's luminance added
/// to its `spread` when given (one per pixel, row by row), and the rows of traced samples
/// taken from and left in `spare_rows`, so that the renders of one frame reuse one set of
/// rows.
struct Target<'a> {
    /// The film, of the settings' size, with passes when they are rendered.
    film: &'a mut Film,
    /// How pixels go into it.
    blend: Blend,
    /// Each pixel's range over a blurred frame's strata, when kept.
    spread: Option<&'a mut [Spread]>,
    /// Sample rows of earlier renders, for reuse.
    spare_rows: &'a mut Vec<Vec<Sample>>,
}

/// The views of one render, one per instant, with their back-ends, and which instant each
/// pixel is seen at: one stratum of a motion-blurred frame's shutter, or a single instant.
pub(crate) struct Moments<'a> {
    /// The view at each instant.
    pub views: &'a [View],
    /// The back-end of each instant's view.
    pub tracers: &'a [Tracer],
    /// How pixels pick an instant; as many as `views`.
    pub instants: Instants,
    /// The time samples per pixel of the frame this render is a stratum of (1 for a render
    /// at one instant): a refined pixel's sub-samples are shared among them, each stratum
    /// taking fewer at offsets of its own.
    pub strata: u32,
    /// The pixels rendered (row by row), every one when `None`; the others are left as
    /// they are in the film.
    pub pixels: Option<&'a [bool]>,
    /// Where in its cell of the k×k grid every first-pass sample lies, in [0, 1)²: ½, ½
    /// puts it in the middle.
    pub offset: DVec2,
}

impl<'a> Moments<'a> {
    /// `view` at a single instant, traced by `tracer`.
    pub(crate) fn one(view: &'a View, tracer: &'a Tracer) -> Moments<'a> {
        Moments {
            views: std::slice::from_ref(view),
            tracers: std::slice::from_ref(tracer),
            instants: Instants::ONE,
            strata: 1,
            pixels: None,
            offset: DVec2::splat(0.5),
        }
    }
}

/// [`render_into`] with each pixel seen at its own instant of `moments`, into `target`.
/// Motion blur's strata are added into one film this way, so a frame holds one film
/// whatever its time samples.
fn render_moments_into(
    moments: &Moments,
    settings: &Settings,
    target: Target,
    stop: &AtomicBool,
    rows_done: &mut dyn FnMut(u32),
) -> Option<Stats> {
    let Target {
        film,
        blend,
        mut spread,
        spare_rows,
    } = target;
    assert!(
        moments.views.len() == moments.instants.count()
            && moments.tracers.len() == moments.instants.count(),
        "a view and a back-end for every instant"
    );
    let k = settings.sampling.first_pass();
    let rows_per_chunk = (CHUNK_SAMPLE_ROWS / k).max(1);
    let mut window = SampleWindow::new(moments, settings, blend);
    window.spare = std::mem::take(spare_rows);
    let width = settings.width as usize;
    for start in (0..settings.height).step_by(rows_per_chunk as usize) {
        if stop.load(Ordering::Relaxed) {
            *spare_rows = window.into_rows();
            return None;
        }
        let end = (start + rows_per_chunk).min(settings.height);
        let first = (start * k).saturating_sub(1);
        let last = (end * k + 1).min(settings.height * k);
        window.cover(first..last);
        let pixels = start as usize * width..end as usize * width;
        let chunk_passes = film.has_passes().then(|| &mut film.passes[pixels.clone()]);
        let chunk_spread = spread.as_deref_mut().map(|s| &mut s[pixels.clone()]);
        window.fill(start, &mut film.beauty[pixels], chunk_passes, chunk_spread);
        rows_done(end);
    }
    window.stats.pixels += moments.pixels.map_or(
        u64::from(settings.width) * u64::from(settings.height),
        |pixels| pixels.iter().filter(|&&p| p).count() as u64,
    );
    let stats = window.stats;
    *spare_rows = window.into_rows();
    Some(stats)
}

/// What one instant of a render needs: its view, the tracing of its rays, the shading and
/// refinement of its pixels.
struct Moment<'a> {
    view: &'a View,
    tracing: Tracing<'a>,
    shading: Shading<'a>,
    refinement: Option<Refinement>,
}

impl<'a> Moment<'a> {
    /// `view` at one instant, traced by `tracer`, rendered with `settings`, its ends'
    /// footprints from the exact lens map wherever it is known when `exact_footprints`.
    fn new(
        view: &'a View,
        tracer: &'a Tracer,
        settings: &'a Settings,
        exact_footprints: bool,
    ) -> Moment<'a> {
        let (width, height) = (settings.width, settings.height);
        let pixel_angle = view.camera.pixel_angle(height);
        let radius = view.camera.position().length();
        Moment {
            view,
            tracing: Tracing::new(view, tracer, settings),
            shading: Shading {
                scene: &view.scene,
                lens: LensMap::new(&view.camera, width, height),
                per_pixel: settings.sampling.first_pass(),
                pixel_angle: pixel_angle as f32,
                stars_once: false,
                static_sky_shift: view
                    .scene
                    .sky()
                    .is_shifted()
                    .then(|| crate::spacetime::static_blueshift(radius, view.gravity) as f32),
                exact_footprints,
            },
            refinement: settings.sampling.refinement().map(|adaptive| {
                // A moving camera's pixels span up to D times their angle in the static
                // observer's frame, where the shadow's edge is found.
                let widest = pixel_angle * view.camera.boost().largest_doppler();
                Refinement::new(adaptive, radius, view.gravity, widest)
            }),
        }
    }
}

/// k of the k×k sub-samples a pixel refined to `level` gets in each of `strata` renders:
/// `level` itself for one; in a stratum of motion blur's n, ⌈level/√n⌉ (at least 1), so
/// that its strata together hold about as many as a still's refined pixel, each at offsets
/// of its own ([`Instants::offset`]).
pub(crate) fn level_in_stratum(level: u32, strata: u32) -> u32 {
    if strata == 1 {
        return level;
    }
    let per = f64::from(level) / f64::from(strata).sqrt();
    (per.ceil() as u32).clamp(1, level)
}

/// The indices of `instant` (each item's instant) ordered by instant, in their own order
/// within one: the items of one instant together, for tracing them together.
fn by_instant(instant: &[usize]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..instant.len()).collect();
    order.sort_by_key(|&i| instant[i]);
    order
}

/// The traced sample rows a chunk of pixel rows needs.
struct SampleWindow<'a> {
    settings: &'a Settings,
    /// Each instant's view, tracing and shading.
    moments: Vec<Moment<'a>>,
    /// Which instant each pixel is seen at.
    instants: Instants,
    /// The strata of the frame's shutter ([`Moments::strata`]).
    strata: u32,
    /// The pixels rendered ([`Moments::pixels`]).
    pixels: Option<&'a [bool]>,
    /// Where first-pass samples lie in their cells ([`Moments::offset`]).
    offset: DVec2,
    /// How pixels go into the film.
    blend: Blend,
    /// The sample row of `rows[0]`.
    first_row: u32,
    /// Traced sample rows, each `width·k` samples.
    rows: Vec<Vec<Sample>>,
    /// Rows traced for earlier chunks, kept for reuse.
    spare: Vec<Vec<Sample>>,
    stats: Stats,
}

impl SampleGrid for SampleWindow<'_> {
    fn at(&self, column: i64, row: i64) -> Option<&Sample> {
        let width = i64::from(self.sample_width());
        let index = row - i64::from(self.first_row);
        if column < 0 || column >= width || index < 0 {
            return None;
        }
        let sample = self.rows.get(index as usize)?.get(column as usize)?;
        (sample.kind != Sample::LEFT_OUT_KIND).then_some(sample)
    }

    fn point(&self, column: i64, row: i64) -> DVec2 {
        (DVec2::new(column as f64, row as f64) + self.offset) / f64::from(self.k())
    }
}

impl<'a> SampleWindow<'a> {
    fn new(moments: &Moments<'a>, settings: &'a Settings, blend: Blend) -> SampleWindow<'a> {
        // Where neighbouring pixels are seen at other instants, their ends tell of the
        // motion between them as much as of a footprint.
        let exact_footprints = moments.views.len() > 1;
        SampleWindow {
            settings,
            moments: moments
                .views
                .iter()
                .zip(moments.tracers)
                .map(|(view, tracer)| Moment::new(view, tracer, settings, exact_footprints))
                .collect(),
            instants: moments.instants,
            strata: moments.strata,
            pixels: moments.pixels,
            offset: moments.offset,
            blend,
            first_row: 0,
            rows: Vec::new(),
            spare: Vec::new(),
            stats: Stats::default(),
        }
    }

    fn k(&self) -> u32 {
        self.settings.sampling.first_pass()
    }

    fn sample_width(&self) -> u32 {
        self.settings.width * self.k()
    }

    /// All its rows of samples, for another render to reuse.
    fn into_rows(mut self) -> Vec<Vec<Sample>> {
        self.spare.append(&mut self.rows);
        self.spare
    }

    /// The instant pixel (`x`, `y`) is seen at.
    fn moment(&self, x: u32, y: u32) -> &Moment<'a> {
        &self.moments[self.instants.of_pixel(x, y)]
    }

    /// Makes the window hold exactly the sample rows `needed`, keeping rows it already
    /// has and tracing the others in parallel.
    fn cover(&mut self, needed: std::ops::Range<u32>) {
        let kept_from = needed.start.saturating_sub(self.first_row) as usize;
        let mut rows: Vec<Vec<Sample>> = self.rows.split_off(kept_from.min(self.rows.len()));
        // Rows no longer needed are reused rather than freed: fresh memory for every chunk
        // costs a page fault per page.
        self.spare.append(&mut self.rows);
        let have_until = (self.first_row as usize + kept_from + rows.len()) as u32;
        let from = have_until.max(needed.start);
        let buffers: Vec<Vec<Sample>> = (from..needed.end)
            .map(|_| self.spare.pop().unwrap_or_default())
            .collect();
        let traced: Vec<(Vec<Sample>, Stats)> = (from..needed.end)
            .into_par_iter()
            .zip(buffers)
            .map(|(row, buffer)| self.trace_row(row, buffer))
            .collect();
        for (row, stats) in traced {
            self.stats.add(&stats);
            rows.push(row);
        }
        self.first_row = needed.start;
        self.rows = rows;
    }

    /// Traces sample row `row` into `samples` (emptied first).
    fn trace_row(&self, row: u32, mut samples: Vec<Sample>) -> (Vec<Sample>, Stats) {
        let k = self.k();
        let point = |column: u32| self.point(i64::from(column), i64::from(row));
        // Only the columns of the pixels rendered, if not all are.
        let columns: Option<Vec<u32>> = self.pixels.map(|_| {
            (0..self.sample_width())
                .filter(|&column| self.renders(column / k, row / k))
                .collect()
        });
        let points: Vec<DVec2> = match &columns {
            None => (0..self.sample_width()).map(point).collect(),
            Some(columns) => columns.iter().map(|&column| point(column)).collect(),
        };
        let mut stats = Stats::default();
        samples.clear();
        if let [moment] = self.moments.as_slice() {
            moment.tracing.trace(&points, &mut samples, &mut stats);
        } else {
            self.trace_by_instant(&points, &mut samples, &mut stats);
        }
        if let Some(columns) = columns {
            // The pixels left out hold a sample no grid gives out.
            let traced = std::mem::take(&mut samples);
            samples.resize(self.sample_width() as usize, Sample::LEFT_OUT);
            for (column, sample) in columns.into_iter().zip(traced) {
                samples[column as usize] = sample;
            }
        }
        (samples, stats)
    }

    /// Whether pixel (`x`, `y`) is rendered ([`Moments::pixels`]).
    fn renders(&self, x: u32, y: u32) -> bool {
        self.pixels
            .is_none_or(|pixels| pixels[(y * self.settings.width + x) as usize])
    }

    /// Traces the rays through `points` as [`Tracing::trace`] does, each at the instant of
    /// its pixel: those of one instant together, their samples put back in the order of
    /// `points`.
    fn trace_by_instant(&self, points: &[DVec2], out: &mut Vec<Sample>, stats: &mut Stats) {
        let instant: Vec<usize> = points.iter().map(|&p| self.instants.of_point(p)).collect();
        let order = by_instant(&instant);
        let mut traced = Vec::with_capacity(points.len());
        let mut group = Vec::new();
        for same in order.chunk_by(|&a, &b| instant[a] == instant[b]) {
            group.clear();
            group.extend(same.iter().map(|&i| points[i]));
            self.moments[instant[same[0]]]
                .tracing
                .trace(&group, &mut traced, stats);
        }
        let mut place = vec![0; points.len()];
        for (at, &i) in order.iter().enumerate() {
            place[i] = at;
        }
        out.extend(place.iter().map(|&at| traced[at]));
    }

    /// Fills the pixel rows from `first_pixel_row` on, in parallel: their beauty into `beauty`
    /// and, when given, their passes into `passes` (both row by row).
    fn fill(
        &mut self,
        first_pixel_row: u32,
        beauty: &mut [Beauty],
        passes: Option<&mut [Passes]>,
        spread: Option<&mut [Spread]>,
    ) {
        let width = self.settings.width as usize;
        let rows = beauty.len() / width;
        let passes_rows: Vec<Option<&mut [Passes]>> = match passes {
            Some(passes) => passes.chunks_mut(width).map(Some).collect(),
            None => (0..rows).map(|_| None).collect(),
        };
        let spread_rows: Vec<Option<&mut [Spread]>> = match spread {
            Some(spread) => spread.chunks_mut(width).map(Some).collect(),
            None => (0..rows).map(|_| None).collect(),
        };
        let this = &*self;
        let stats: Vec<Stats> = beauty
            .par_chunks_mut(width)
            .zip(passes_rows)
            .zip(spread_rows)
            .enumerate()
            .map(|(i, ((beauty_row, passes_row), spread_row))| {
                this.fill_row(
                    first_pixel_row + i as u32,
                    beauty_row,
                    passes_row,
                    spread_row,
                )
            })
            .collect();
        for row in &stats {
            self.stats.add(row);
        }
    }

    /// Fills pixel row `y`: its beauty, and its passes when given, put there as the
    /// window's blend says, each pixel's luminance added to its `spread` when given;
    /// refines the pixels that need it when sampling is adaptive (their first pass not put
    /// into the film).
    fn fill_row(
        &self,
        y: u32,
        beauty: &mut [Beauty],
        mut passes: Option<&mut [Passes]>,
        mut spread: Option<&mut [Spread]>,
    ) -> Stats {
        let k = self.k();
        let mut refine = Vec::new();
        let mut refined_data = Vec::new();
        for (x, b) in (0..).zip(beauty.iter_mut()) {
            if !self.renders(x, y) {
                continue;
            }
            let at = (i64::from(x * k), i64::from(y * k));
            let moment = self.moment(x, y);
            let pixel = moment.shading.pixel(self, at, k);
            let data = self.pixel_data(x, y);
            if let Some(level) = moment
                .refinement
                .as_ref()
                .and_then(|r| r.level(self, at, k))
            {
                refine.push((x, self.stratum_level(level)));
                refined_data.push(data);
                continue;
            }
            let pass = passes.as_deref_mut().map(|p| &mut p[x as usize]);
            self.blend.put(&pixel, data, b, pass);
            if let Some(spread) = spread.as_deref_mut() {
                spread[x as usize].add(&pixel.beauty);
            }
        }
        if refine.is_empty() {
            return Stats::default();
        }
        let (values, stats) = self.refine(&refine, y);
        for ((&(x, _), pixel), data) in refine.iter().zip(values).zip(refined_data) {
            let pass = passes.as_deref_mut().map(|p| &mut p[x as usize]);
            self.blend.put(&pixel, data, &mut beauty[x as usize], pass);
            if let Some(spread) = spread.as_deref_mut() {
                spread[x as usize].add(&pixel.beauty);
            }
        }
        stats
    }

    /// k of the k×k sub-samples a pixel refined to `level` gets in this render
    /// ([`level_in_stratum`]).
    fn stratum_level(&self, level: u32) -> u32 {
        level_in_stratum(level, self.strata)
    }

    /// Where the sub-sample grid of refined pixel (`x`, `y`) starts, as a fraction of a
    /// sub-sample: its middle at one instant, a place of the pixel's and the stratum's own
    /// in a stratum of motion blur.
    fn refine_offset(&self, x: u32, y: u32) -> DVec2 {
        if self.strata == 1 {
            DVec2::splat(0.5)
        } else {
            self.instants.offset(x, y)
        }
    }

    /// The refined values of the pixels (column, k) of pixel row `y` in `pixels`, in their
    /// order: those seen at one instant traced together.
    fn refine(&self, pixels: &[(u32, u32)], y: u32) -> (Vec<PixelValue>, Stats) {
        let offsets: Vec<DVec2> = pixels
            .iter()
            .map(|&(x, _)| self.refine_offset(x, y))
            .collect();
        if let [moment] = self.moments.as_slice() {
            return refine_pixels(&moment.tracing, &moment.shading, pixels, &offsets, y);
        }
        let mut values = vec![PixelValue::default(); pixels.len()];
        let mut stats = Stats::default();
        let instant: Vec<usize> = pixels
            .iter()
            .map(|&(x, _)| self.instants.of_pixel(x, y))
            .collect();
        let order = by_instant(&instant);
        for same in order.chunk_by(|&a, &b| instant[a] == instant[b]) {
            let moment = &self.moments[instant[same[0]]];
            let group: Vec<(u32, u32)> = same.iter().map(|&i| pixels[i]).collect();
            let group_offsets: Vec<DVec2> = same.iter().map(|&i| offsets[i]).collect();
            let (refined, counts) =
                refine_pixels(&moment.tracing, &moment.shading, &group, &group_offsets, y);
            stats.add(&counts);
            for (&i, value) in same.iter().zip(refined) {
                values[i] = value;
            }
        }
        (values, stats)
    }

    /// The data passes of pixel (`x`, `y`): those of its representative sample (the one
    /// nearest the pixel centre), when passes are rendered.
    fn pixel_data(&self, x: u32, y: u32) -> PixelData {
        if !self.settings.passes {
            return PixelData::default();
        }
        let k = self.k();
        let centre = self
            .at(i64::from(x * k + k / 2), i64::from(y * k + k / 2))
            .expect("the window holds the chunk's rows");
        pixel_data(&centre.front, &self.moment(x, y).view.scene)
    }
}

/// The data passes of one sample. Sky coordinates are taken in the sky's own (rotated)
/// frame, so that they index the panorama the sky shows.
fn pixel_data(front: &FrontShading, scene: &Scene) -> PixelData {
    let mut data = PixelData::default();
    if let Some(hit) = front.first_disk_hit {
        data.disk_radius = hit.radius;
        data.disk_azimuth = hit.azimuth;
        data.disk_order = f32::from(hit.order);
        data.disk_redshift = hit.redshift;
        data.disk_temperature = hit.temperature;
    }
    if let End::Sky(direction) = front.end {
        let (u, v) = equirect_uv(scene.sky().rotation().transpose() * direction);
        data.sky_uv = Vec2::new(u, 1.0 - v);
        data.sky_direction = direction;
    }
    data
}
