//! A pixel from its samples: each sample's textured disk hits shaded over their footprint on
//! the disk and its end over its footprint on the sky (or horizon), and the samples
//! averaged. Footprints the samples do not carry are estimated from their neighbours in the
//! grid: the same image of the disk (order and face) or the same kind of end.

use glam::{Vec2, Vec3};

use super::film::PixelValue;
use super::samples::{LensMap, Sample, SampleGrid};
use crate::scene::disk::DiskFootprint;
use crate::scene::footprint::Footprint;
use crate::scene::{End, Scene, TexturedHit};

/// How to shade the samples of one grid.
#[derive(Clone, Copy)]
pub(super) struct Shading<'a> {
    pub scene: &'a Scene,
    /// The exact footprints of the ends, where the samples carry them.
    pub lens: LensMap,
    /// Samples per pixel along each axis of the grid.
    pub per_pixel: u32,
    /// The angle of one pixel in the camera's frame, for ends whose neighbours say nothing of
    /// their footprint.
    pub pixel_angle: f32,
    /// Whether the sky's point stars are shaded once for the whole pixel, at the sample
    /// nearest its centre that sees the sky, and weighted by the share of the pixel that
    /// sees it (refined pixels: the same reconstruction of a star as in every other pixel,
    /// and one star search instead of one per sub-sample), rather than at every sample.
    pub stars_once: bool,
    /// The shift 1/sqrt(1 − s/r) of light from infinity reaching the static observer at the
    /// camera, when the sky is seen shifted; each sample's is this times its Doppler factor.
    pub static_sky_shift: Option<f32>,
    /// Whether the exact lens map gives every end's footprint it can, not only in the
    /// fold zone: where neighbouring pixels are seen at other instants (motion blur), their
    /// ends would add the motion between them to the footprint.
    pub exact_footprints: bool,
}

impl Shading<'_> {
    /// The mean of the `side`×`side` samples of `grid` from (`column`, `row`) on: the
    /// beauty and the emission passes (the data passes are left empty).
    #[inline]
    pub(super) fn pixel(
        &self,
        grid: &impl SampleGrid,
        (column, row): (i64, i64),
        side: u32,
    ) -> PixelValue {
        let mut sum = PixelValue::default();
        for j in 0..i64::from(side) {
            for i in 0..i64::from(side) {
                let at = (column + i, row + j);
                let sample = grid
                    .at(at.0, at.1)
                    .expect("the grid holds the pixel's samples");
                self.add_sample(&mut sum, grid, sample, at);
            }
        }
        let weight = 1.0 / (side * side) as f32;
        if self.stars_once {
            let stars = self.pixel_stars(grid, (column, row), side);
            sum.beauty.rgb += stars;
            sum.passes.sky += stars;
        }
        sum.beauty.rgb *= weight;
        sum.beauty.alpha *= weight;
        let passes = &mut sum.passes;
        passes.sky *= weight;
        passes.disk *= weight;
        passes.dust *= weight;
        passes.horizon *= weight;
        passes.horizon_mask *= weight;
        sum
    }

    /// Adds the sample at grid position `at` to `sum`.
    fn add_sample(
        &self,
        sum: &mut PixelValue,
        grid: &impl SampleGrid,
        sample: &Sample,
        at: (i64, i64),
    ) {
        let scene = self.scene;
        let front = &sample.front;
        let mut disk = front.disk;
        if let Some(surface) = &scene.disk() {
            for hit in front.textured_hits() {
                let footprint = disk_footprint(grid, hit, at);
                disk += surface.textured_colour(hit.at(), &footprint) * hit.weight;
            }
        }
        let end_light = if front.transmittance > 0.0 && scene.end_shows_light(front.end) {
            let shift = self.sky_shift(sample);
            let light = if !self.stars_once {
                scene.shade_end(front.end, &self.footprint(grid, sample, at), shift)
            } else if scene.background_needs_footprint(front.end) {
                scene.shade_end_background(front.end, &self.footprint(grid, sample, at), shift)
            } else {
                let point = Footprint::isotropic(Vec3::Y, 0.0);
                scene.shade_end_background(front.end, &point, shift)
            };
            light * front.transmittance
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
        passes.disk += disk;
        passes.dust += front.dust;
        sum.beauty.rgb += disk + front.dust + end_light;
        sum.beauty.alpha += if scene.end_is_opaque(front.end) {
            1.0
        } else {
            1.0 - front.transmittance
        };
    }

    /// The footprint of the end of `sample` at grid position `at`: exact from the lens map
    /// where the sample carries it, else estimated from its neighbours.
    fn footprint(&self, grid: &impl SampleGrid, sample: &Sample, at: (i64, i64)) -> Footprint {
        self.lens
            .footprint(grid.point(at.0, at.1), sample, self.exact_footprints)
            .unwrap_or_else(|| self.estimated_footprint(grid, sample, at))
    }

    /// The point stars of the `side`×`side` samples from (`column`, `row`), summed as if
    /// each sample had them: the stars at the sample nearest the block's centre that sees
    /// the sky, times the sum of the transmittances to the sky of all the samples.
    fn pixel_stars(&self, grid: &impl SampleGrid, (column, row): (i64, i64), side: u32) -> Vec3 {
        let side = i64::from(side);
        let mut seen = 0.0;
        let mut nearest: Option<(i64, (i64, i64))> = None;
        for j in 0..side {
            for i in 0..side {
                let at = (column + i, row + j);
                let Some(sample) = grid.at(at.0, at.1) else {
                    continue;
                };
                if !matches!(sample.front.end, End::Sky(_)) || sample.front.transmittance == 0.0 {
                    continue;
                }
                seen += sample.front.transmittance;
                let distance = (2 * i + 1 - side).pow(2) + (2 * j + 1 - side).pow(2);
                if nearest.is_none_or(|(d, _)| distance < d) {
                    nearest = Some((distance, at));
                }
            }
        }
        let Some((_, at)) = nearest else {
            return Vec3::ZERO;
        };
        let sample = grid.at(at.0, at.1).expect("found above");
        let End::Sky(direction) = sample.front.end else {
            return Vec3::ZERO;
        };
        let footprint = self.footprint(grid, sample, at);
        let shift = self.sky_shift(sample);
        self.scene.sky().point_stars(direction, &footprint, shift) * seen
    }

    /// The shift of the sky's light along `sample`'s ray: D/sqrt(1 − s/r) with D its
    /// Doppler factor, or 1 when the sky is not seen shifted.
    fn sky_shift(&self, sample: &Sample) -> f32 {
        self.static_sky_shift
            .map_or(1.0, |shift| shift * sample.doppler)
    }

    /// The change of the end direction per pixel across and down the image, from the
    /// neighbouring samples that end on the same kind of thing (forward differences, else
    /// backward); where only one direction is known the other is taken perpendicular to it,
    /// and where neither is, the camera's own pixel size (times the sample's Doppler factor:
    /// aberration scales every small angle by D).
    fn estimated_footprint(
        &self,
        grid: &impl SampleGrid,
        sample: &Sample,
        at: (i64, i64),
    ) -> Footprint {
        let (end, doppler) = (sample.front.end, sample.doppler);
        let Some(here) = end_point(end) else {
            return Footprint::isotropic(Vec3::Y, 0.0);
        };
        let same_kind = |c: i64, r: i64| {
            grid.at(c, r)
                .filter(|s| std::mem::discriminant(&s.front.end) == std::mem::discriminant(&end))
                .and_then(|s| end_point(s.front.end))
        };
        let per_pixel = self.per_pixel as f32;
        let dx = difference(at, (1, 0), same_kind).map(|(next, sign)| (next - here) * sign);
        let dy = difference(at, (0, 1), same_kind).map(|(next, sign)| (next - here) * sign);
        match (dx, dy) {
            (Some(dx), Some(dy)) => Footprint {
                dx: dx * per_pixel,
                dy: dy * per_pixel,
                lens: None,
            },
            (Some(dx), None) => Footprint {
                dx: dx * per_pixel,
                dy: here.cross(dx) * per_pixel,
                lens: None,
            },
            (None, Some(dy)) => Footprint {
                dx: dy.cross(here) * per_pixel,
                dy: dy * per_pixel,
                lens: None,
            },
            (None, None) => Footprint::isotropic(here, self.pixel_angle * doppler),
        }
    }
}

/// The value of `of` at the neighbour one `step` ahead of `at`, with sign 1, else at the
/// neighbour one step behind, with sign -1: what a forward (else backward) difference needs.
fn difference<T>(
    at: (i64, i64),
    step: (i64, i64),
    of: impl Fn(i64, i64) -> Option<T>,
) -> Option<(T, f32)> {
    of(at.0 + step.0, at.1 + step.1)
        .map(|next| (next, 1.0))
        .or_else(|| of(at.0 - step.0, at.1 - step.1).map(|previous| (previous, -1.0)))
}

/// How the disk coordinates of `hit` change from sample to sample around `at`, from the
/// neighbours that see the same image of the disk (the same order and face). Where only one
/// direction is known it stands for both; where neither is, the hit is point-sampled.
fn disk_footprint(grid: &impl SampleGrid, hit: &TexturedHit, at: (i64, i64)) -> DiskFootprint {
    let coordinates = |h: &TexturedHit| Vec2::new(h.v, h.azimuth);
    let here = coordinates(hit);
    let same_image = |c: i64, r: i64| {
        grid.at(c, r)
            .and_then(|s| s.front.textured_hit(hit.order))
            .filter(|h| h.face == hit.face)
            .map(coordinates)
    };
    let step = |(next, sign): (Vec2, f32)| {
        let d = next - here;
        // Azimuths wrap at 2π.
        let tau = std::f32::consts::TAU;
        Vec2::new(d.x, d.y - tau * (d.y / tau).round()) * sign
    };
    let dx = difference(at, (1, 0), same_image).map(step);
    let dy = difference(at, (0, 1), same_image).map(step);
    match (dx, dy) {
        (Some(dx), Some(dy)) => DiskFootprint { dx, dy },
        (Some(d), None) | (None, Some(d)) => DiskFootprint { dx: d, dy: d },
        (None, None) => DiskFootprint::default(),
    }
}

fn end_point(end: End) -> Option<Vec3> {
    match end {
        End::Sky(d) | End::Horizon(d) => Some(d),
        End::Fault => None,
    }
}
