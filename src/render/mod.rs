//! Renders one view of a frame: traces k×k samples per pixel, shades them, and averages
//! them into a [`Film`]; [`display`] prepares films for 8-bit outputs ([`bloom`], tone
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
pub mod display;
mod film;

pub use film::{Beauty, Film, Passes, PixelData, PixelValue};

use std::sync::atomic::{AtomicBool, Ordering};

use glam::{DVec3, Vec2, Vec3};
use rayon::prelude::*;

use crate::camera::Camera;
use crate::scene::footprint::Footprint;
use crate::scene::texture::equirect_uv;
use crate::scene::{End, FrontShading, Scene};
use crate::spacetime::disk_orbit::StaticObserver;
use crate::tracer::{Ending, Path, Tracer, TracerCache};

/// Sample rows per chunk (about; chunks hold whole pixel rows).
const CHUNK_SAMPLE_ROWS: u32 = 64;

/// One view of a frame: a camera, what it sees, and the gravity the light moves in.
#[derive(Clone, Debug)]
pub struct View {
    /// The observer's camera.
    pub camera: Camera,
    /// What is there to see.
    pub scene: Scene,
    /// Gravity strength s in [0, 1].
    pub gravity: f64,
}

impl View {
    /// The back-end `cache` chooses for this view's observer.
    pub fn tracer(&self, cache: &TracerCache) -> Tracer {
        cache.for_observer(self.camera.position, self.gravity)
    }
}

/// Image size and sampling.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Settings {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// k: each pixel gets k×k samples on a regular (stratified) grid.
    pub samples: u32,
    /// Whether to render the passes (sky, disk, dust and horizon emission, disk and sky
    /// data) besides the beauty image; only EXR outputs use them.
    pub passes: bool,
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
    }

    /// Rays that ended in a numerical fault.
    pub fn faults(&self) -> u64 {
        self.step_limit + self.non_finite
    }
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
    let k = settings.samples;
    let rows_per_chunk = (CHUNK_SAMPLE_ROWS / k).max(1);
    let mut window = SampleWindow::new(view, tracer, settings);
    let width = settings.width as usize;
    let count = width * settings.height as usize;
    let mut beauty = vec![Beauty::default(); count];
    let mut passes = vec![Passes::default(); if settings.passes { count } else { 0 }];
    for start in (0..settings.height).step_by(rows_per_chunk as usize) {
        if stop.load(Ordering::Relaxed) {
            return None;
        }
        let end = (start + rows_per_chunk).min(settings.height);
        let first = (start * k).saturating_sub(1);
        let last = (end * k + 1).min(settings.height * k);
        window.cover(first..last);
        let pixels = start as usize * width..end as usize * width;
        let chunk_passes = settings.passes.then(|| &mut passes[pixels.clone()]);
        window.fill(start, &mut beauty[pixels], chunk_passes);
    }
    let film = Film {
        width: settings.width,
        height: settings.height,
        beauty,
        passes,
    };
    Some((film, window.stats))
}

/// The traced sample rows a chunk of pixel rows needs.
struct SampleWindow<'a> {
    view: &'a View,
    tracer: &'a Tracer,
    settings: &'a Settings,
    /// The sample row of `rows[0]`.
    first_row: u32,
    /// Traced sample rows, each `width·k` samples.
    rows: Vec<Vec<FrontShading>>,
    /// Rows traced for earlier chunks, kept for reuse.
    spare: Vec<Vec<FrontShading>>,
    stats: Stats,
}

impl<'a> SampleWindow<'a> {
    fn new(view: &'a View, tracer: &'a Tracer, settings: &'a Settings) -> SampleWindow<'a> {
        SampleWindow {
            view,
            tracer,
            settings,
            first_row: 0,
            rows: Vec::new(),
            spare: Vec::new(),
            stats: Stats::default(),
        }
    }

    fn sample_width(&self) -> u32 {
        self.settings.width * self.settings.samples
    }

    /// Makes the window hold exactly the sample rows `needed`, keeping rows it already
    /// has and tracing the others in parallel.
    fn cover(&mut self, needed: std::ops::Range<u32>) {
        let kept_from = needed.start.saturating_sub(self.first_row) as usize;
        let mut rows: Vec<Vec<FrontShading>> = self.rows.split_off(kept_from.min(self.rows.len()));
        // Rows no longer needed are reused rather than freed: fresh memory for every chunk
        // costs a page fault per page.
        self.spare.append(&mut self.rows);
        let have_until = (self.first_row as usize + kept_from + rows.len()) as u32;
        let from = have_until.max(needed.start);
        let buffers: Vec<Vec<FrontShading>> = (from..needed.end)
            .map(|_| self.spare.pop().unwrap_or_default())
            .collect();
        let traced: Vec<(Vec<FrontShading>, Stats)> = (from..needed.end)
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

    /// Traces sample row `row` into `samples` (emptied first) and shades what lies in front
    /// of each sample's end.
    fn trace_row(&self, row: u32, mut samples: Vec<FrontShading>) -> (Vec<FrontShading>, Stats) {
        let k = f64::from(self.settings.samples);
        let camera = &self.view.camera;
        let (width, height) = (self.settings.width, self.settings.height);
        let y = (f64::from(row) + 0.5) / k;
        let locals: Vec<DVec3> = (0..self.sample_width())
            .map(|column| camera.local_direction((f64::from(column) + 0.5) / k, y, width, height))
            .collect();
        let observer = self.observer();
        let mut stats = Stats::default();
        samples.clear();
        let scene = &self.view.scene;
        self.tracer
            .trace_each(camera.position, &locals, self.view.gravity, |path| {
                stats.count(path);
                samples.push(scene.shade_front(path, observer, self.settings.passes));
            });
        (samples, stats)
    }

    /// The camera as a static observer.
    fn observer(&self) -> StaticObserver {
        StaticObserver {
            radius: self.view.camera.position.length(),
            strength: self.view.gravity,
        }
    }

    fn record(&self, column: i64, row: i64) -> Option<&FrontShading> {
        let width = i64::from(self.sample_width());
        let index = row - i64::from(self.first_row);
        if column < 0 || column >= width || index < 0 {
            return None;
        }
        self.rows.get(index as usize)?.get(column as usize)
    }

    /// Fills the pixel rows from `first_pixel_row` on, in parallel: their beauty into `beauty`
    /// and, when given, their passes into `passes` (both row by row).
    fn fill(&self, first_pixel_row: u32, beauty: &mut [Beauty], passes: Option<&mut [Passes]>) {
        let width = self.settings.width as usize;
        let passes_rows: Vec<Option<&mut [Passes]>> = match passes {
            Some(passes) => passes.chunks_mut(width).map(Some).collect(),
            None => beauty.chunks(width).map(|_| None).collect(),
        };
        beauty
            .par_chunks_mut(width)
            .zip(passes_rows)
            .enumerate()
            .for_each(|(i, (beauty_row, passes_row))| {
                self.fill_row(first_pixel_row + i as u32, beauty_row, passes_row);
            });
    }

    /// Fills pixel row `y`: its beauty, and its passes when given.
    fn fill_row(&self, y: u32, beauty: &mut [Beauty], mut passes: Option<&mut [Passes]>) {
        for (x, b) in (0..).zip(beauty) {
            let pixel = self.pixel(x, y);
            *b = pixel.beauty;
            if let Some(passes) = passes.as_deref_mut() {
                passes[x as usize] = pixel.passes;
            }
        }
    }

    /// The averaged samples of pixel (`x`, `y`), with the data of its representative
    /// sample (the one nearest the pixel centre).
    fn pixel(&self, x: u32, y: u32) -> PixelValue {
        let k = self.settings.samples;
        let mut sum = PixelValue::default();
        for j in 0..k {
            for i in 0..k {
                let (column, row) = (i64::from(x * k + i), i64::from(y * k + j));
                let front = self
                    .record(column, row)
                    .expect("the window holds the chunk's rows");
                self.add_sample(&mut sum, front, (column, row));
            }
        }
        let weight = 1.0 / (k * k) as f32;
        sum.beauty.rgb *= weight;
        sum.beauty.alpha *= weight;
        let passes = &mut sum.passes;
        passes.sky *= weight;
        passes.disk *= weight;
        passes.dust *= weight;
        passes.horizon *= weight;
        passes.horizon_mask *= weight;
        if self.settings.passes {
            let centre = (i64::from(x * k + k / 2), i64::from(y * k + k / 2));
            let representative = self
                .record(centre.0, centre.1)
                .expect("the window holds the chunk's rows");
            passes.data = pixel_data(representative, &self.view.scene);
        }
        sum
    }

    /// Adds the sample at sample-grid `at` to `sum`: what lies in front of its end, and its
    /// end shaded over its footprint (estimated only when the end is seen and shows
    /// something that needs it).
    fn add_sample(&self, sum: &mut PixelValue, front: &FrontShading, at: (i64, i64)) {
        let scene = &self.view.scene;
        let end_light = if front.transmittance > 0.0 && scene.end_shows_light(front.end) {
            let footprint = self.footprint(front.end, at.0, at.1);
            scene.shade_end(front.end, &footprint) * front.transmittance
        } else {
            Vec3::ZERO
        };
        let passes = &mut sum.passes;
        match front.end {
            End::Sky(_) => passes.sky += end_light,
            End::Horizon(_) => {
                passes.horizon += end_light;
                passes.horizon_mask += 1.0;
            }
            End::Fault => {}
        }
        passes.disk += front.disk;
        passes.dust += front.dust;
        sum.beauty.rgb += front.disk + front.dust + end_light;
        sum.beauty.alpha += if scene.end_is_opaque(front.end) {
            1.0
        } else {
            1.0 - front.transmittance
        };
    }

    /// The change of the end direction per pixel across and down the image, from the
    /// neighbouring samples that end on the same kind of thing (forward differences, else
    /// backward); where only one direction is known the other is taken perpendicular to it,
    /// and where neither is, the camera's own pixel size.
    fn footprint(&self, end: End, column: i64, row: i64) -> Footprint {
        let Some(here) = end_point(end) else {
            return Footprint::isotropic(Vec3::Y, 0.0);
        };
        let per_pixel = self.settings.samples as f32;
        let dx = self.difference(end, here, column, row, 1, 0);
        let dy = self.difference(end, here, column, row, 0, 1);
        match (dx, dy) {
            (Some(dx), Some(dy)) => Footprint {
                dx: dx * per_pixel,
                dy: dy * per_pixel,
            },
            (Some(dx), None) => Footprint {
                dx: dx * per_pixel,
                dy: here.cross(dx) * per_pixel,
            },
            (None, Some(dy)) => Footprint {
                dx: dy.cross(here) * per_pixel,
                dy: dy * per_pixel,
            },
            (None, None) => Footprint::isotropic(
                here,
                self.view.camera.pixel_angle(self.settings.height) as f32,
            ),
        }
    }

    /// here(next) - here along (`step_x`, `step_y`), or the backward difference.
    fn difference(
        &self,
        end: End,
        here: Vec3,
        column: i64,
        row: i64,
        step_x: i64,
        step_y: i64,
    ) -> Option<Vec3> {
        let same_kind = |c: i64, r: i64| {
            self.record(c, r)
                .filter(|f| std::mem::discriminant(&f.end) == std::mem::discriminant(&end))
                .and_then(|f| end_point(f.end))
        };
        if let Some(next) = same_kind(column + step_x, row + step_y) {
            return Some(next - here);
        }
        same_kind(column - step_x, row - step_y).map(|previous| here - previous)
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
        let (u, v) = equirect_uv(scene.sky.rotation.transpose() * direction);
        data.sky_uv = Vec2::new(u, 1.0 - v);
        data.sky_direction = direction;
    }
    data
}

fn end_point(end: End) -> Option<Vec3> {
    match end {
        End::Sky(d) | End::Horizon(d) => Some(d),
        End::Fault => None,
    }
}
