//! Renders a frame: traces k×k samples per pixel in parallel bands of rows, shades them, and
//! averages them into a [`Film`].
//!
//! A band is rendered in two passes. The first traces every sample of its rows (plus one
//! row above and below) and composites what lies in front of each path's end. The second
//! estimates each sample's pixel footprint on the sky (or horizon) from its neighbours'
//! end directions, shades the ends over those footprints, and averages the samples. Bands
//! are independent and collected in order, so the result does not depend on the number of
//! threads.

mod film;

pub use film::{Film, PixelData, PixelValue};

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use crate::camera::Camera;
use crate::scene::footprint::Footprint;
use crate::scene::texture::equirect_uv;
use crate::scene::{End, FrontShading, Scene};
use crate::spacetime::coordinate_direction;
use crate::tracer::{Ending, Integrator};

/// Sample rows per band (about; bands hold whole pixel rows).
const BAND_SAMPLE_ROWS: u32 = 32;

/// One frame's worth of inputs.
#[derive(Clone, Copy, Debug)]
pub struct Frame<'a> {
    /// The observer's camera.
    pub camera: Camera,
    /// What is there to see.
    pub scene: &'a Scene,
    /// Gravity strength s in [0, 1].
    pub gravity: f64,
    /// The tracer.
    pub integrator: Integrator,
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
    fn add(&mut self, other: &Stats) {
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

/// Renders one frame.
pub fn render(frame: &Frame, settings: &Settings) -> (Film, Stats) {
    let rows_per_band = (BAND_SAMPLE_ROWS / settings.samples).max(1);
    let bands: Vec<(u32, u32)> = (0..settings.height)
        .step_by(rows_per_band as usize)
        .map(|start| (start, (start + rows_per_band).min(settings.height)))
        .collect();
    let results: Vec<(Vec<PixelValue>, Stats)> = bands
        .par_iter()
        .map(|&(start, end)| Band::new(frame, settings, start, end).render())
        .collect();
    let mut pixels = Vec::with_capacity(settings.width as usize * settings.height as usize);
    let mut stats = Stats::default();
    for (band_pixels, band_stats) in results {
        pixels.extend(band_pixels);
        stats.add(&band_stats);
    }
    let film = Film {
        width: settings.width,
        height: settings.height,
        pixels,
    };
    (film, stats)
}

/// A band of pixel rows and the traced samples it needs.
struct Band<'a> {
    frame: &'a Frame<'a>,
    settings: &'a Settings,
    /// Pixel rows [start, end).
    start: u32,
    end: u32,
    /// First traced sample row (one above the band, if any).
    first_sample_row: u32,
    /// Traced sample rows.
    records: Vec<FrontShading>,
    stats: Stats,
}

impl<'a> Band<'a> {
    fn new(frame: &'a Frame<'a>, settings: &'a Settings, start: u32, end: u32) -> Band<'a> {
        Band {
            frame,
            settings,
            start,
            end,
            first_sample_row: (start * settings.samples).saturating_sub(1),
            records: Vec::new(),
            stats: Stats::default(),
        }
    }

    fn sample_width(&self) -> u32 {
        self.settings.width * self.settings.samples
    }

    fn render(mut self) -> (Vec<PixelValue>, Stats) {
        let k = self.settings.samples;
        let last_sample_row = (self.end * k + 1).min(self.settings.height * k);
        for row in self.first_sample_row..last_sample_row {
            for column in 0..self.sample_width() {
                let record = self.trace(column, row);
                self.records.push(record);
            }
        }
        let mut pixels =
            Vec::with_capacity(((self.end - self.start) * self.settings.width) as usize);
        for y in self.start..self.end {
            for x in 0..self.settings.width {
                pixels.push(self.pixel(x, y));
            }
        }
        (pixels, self.stats)
    }

    /// Traces the sample at sample-grid `column`, `row` and shades what lies in front of its end.
    fn trace(&mut self, column: u32, row: u32) -> FrontShading {
        let k = f64::from(self.settings.samples);
        let camera = &self.frame.camera;
        let local = camera.local_direction(
            (f64::from(column) + 0.5) / k,
            (f64::from(row) + 0.5) / k,
            self.settings.width,
            self.settings.height,
        );
        let direction = coordinate_direction(camera.position, local, self.frame.gravity);
        let path = self
            .frame
            .integrator
            .trace(camera.position, direction, self.frame.gravity);
        self.stats.rays += 1;
        self.stats.steps += u64::from(path.steps);
        match path.ending {
            Ending::StepLimit => self.stats.step_limit += 1,
            Ending::NonFinite => self.stats.non_finite += 1,
            _ => {}
        }
        self.frame.scene.shade_front(&path)
    }

    fn record(&self, column: i64, row: i64) -> Option<&FrontShading> {
        let width = i64::from(self.sample_width());
        let first = i64::from(self.first_sample_row);
        if column < 0 || column >= width || row < first {
            return None;
        }
        self.records.get(((row - first) * width + column) as usize)
    }

    /// The averaged samples of pixel (`x`, `y`), with the data of its representative
    /// sample (the one nearest the pixel centre).
    fn pixel(&self, x: u32, y: u32) -> PixelValue {
        let k = self.settings.samples;
        let mut sum = PixelValue::default();
        for j in 0..k {
            for i in 0..k {
                let (column, row) = (i64::from(x * k + i), i64::from(y * k + j));
                let front = self.record(column, row).expect("band holds its own rows");
                let footprint = self.footprint(front.end, column, row);
                self.add_sample(&mut sum, front, &footprint);
            }
        }
        let centre = (i64::from(x * k + k / 2), i64::from(y * k + k / 2));
        let representative = self.record(centre.0, centre.1).expect("band holds its own rows");
        let weight = 1.0 / (k * k) as f32;
        PixelValue {
            beauty: sum.beauty * weight,
            alpha: sum.alpha * weight,
            sky: sum.sky * weight,
            disk: sum.disk * weight,
            dust: sum.dust * weight,
            horizon: sum.horizon * weight,
            horizon_mask: sum.horizon_mask * weight,
            data: pixel_data(representative, self.frame.scene),
        }
    }

    fn add_sample(&self, sum: &mut PixelValue, front: &FrontShading, footprint: &Footprint) {
        let scene = self.frame.scene;
        let end_light = if front.transmittance > 0.0 {
            scene.shade_end(front.end, footprint) * front.transmittance
        } else {
            Vec3::ZERO
        };
        match front.end {
            End::Sky(_) => sum.sky += end_light,
            End::Horizon(_) => {
                sum.horizon += end_light;
                sum.horizon_mask += 1.0;
            }
            End::Fault => {}
        }
        sum.disk += front.disk;
        sum.dust += front.dust;
        sum.beauty += front.disk + front.dust + end_light;
        sum.alpha += if scene.end_is_opaque(front.end) {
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
                self.frame.camera.pixel_angle(self.settings.height) as f32,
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
