//! Adaptive refinement: which pixels of a first pass need more samples, and those samples.
//!
//! A pixel is refined where the picture is discontinuous or holds what a first pass can
//! miss: where its samples or the samples around it (its 3×3 neighbourhood at one sample
//! per pixel) differ in what they show (sky, horizon, the disk's image order or face), where
//! the smooth part of the shading (disk, dust, textures at their mean) bends by more than
//! the threshold from sample to sample, and where it lies within [`EDGE_BAND`] pixels of the
//! shadow's edge, where the photon ring and
//! the thin images of order two and more lie, which the tracer knows from each ray's angle
//! to the critical one. Stars never trigger it: they are filtered over each footprint.
//! A refined pixel is traced again on a regular grid of `max`×`max` sub-samples (half as
//! many along each axis where only the shading bends), all the pixels of a row together, so
//! that the table back-end traces them in blocks.

use glam::DVec2;

use super::film::PixelValue;
use super::pixel::Shading;
use super::samples::{Block, Sample, SampleGrid, Tracing, shadow_edge};
use super::{Adaptive, Stats};

/// Pixels either side of the shadow's edge that are refined.
const EDGE_BAND: f64 = 2.0;

/// Linear luminance added to the local level before comparing changes with the threshold,
/// so that changes among near-black samples, which the display cannot show, refine nothing.
const DARK: f32 = 2e-3;

/// Which pixels of one view's first pass are refined.
pub(super) struct Refinement {
    pub adaptive: Adaptive,
    /// The range of cos ψ (ψ the launch angle from the outward radial direction) within
    /// [`EDGE_BAND`] pixels of the shadow's edge, if the view has one.
    edge_cosines: Option<(f32, f32)>,
}

impl Refinement {
    /// The refinement `adaptive` asks for, for an observer at `radius` in gravity
    /// `strength` whose pixels subtend `pixel_angle`.
    pub(super) fn new(
        adaptive: Adaptive,
        radius: f64,
        strength: f64,
        pixel_angle: f64,
    ) -> Refinement {
        let band = EDGE_BAND * pixel_angle;
        let edge_cosines = shadow_edge(radius, strength).map(|edge| {
            let pi = std::f64::consts::PI;
            (
                (edge + band).min(pi).cos() as f32,
                (edge - band).max(0.0).cos() as f32,
            )
        });
        Refinement {
            adaptive,
            edge_cosines,
        }
    }

    /// How finely the pixel whose first-pass samples are the `k`×`k` block of `grid` from
    /// (`column`, `row`) is refined, if at all: k of its k×k sub-samples. Silhouettes and
    /// the shadow's edge get `max`; a bend of the smooth shading half as many along each
    /// axis (it has no edge to resolve). Samples are compared with the pixel's own and with
    /// those across its edges, not its corners.
    pub(super) fn level(
        &self,
        grid: &impl SampleGrid,
        (column, row): (i64, i64),
        k: u32,
    ) -> Option<u32> {
        let k = i64::from(k);
        let first = grid
            .at(column, row)
            .expect("the grid holds the pixel's samples");
        let kind = first.kind;
        let near_edge = |sample: &Sample| {
            self.edge_cosines
                .is_some_and(|(low, high)| (low..=high).contains(&sample.radial_cosine))
        };
        if k == 1 {
            return self.level_of_one(grid, (column, row), first, near_edge(first));
        }
        let inside = |i: i64| (0..k).contains(&i);
        let mut bends = false;
        for j in -1..=k {
            for i in -1..=k {
                if !inside(i) && !inside(j) {
                    continue;
                }
                let Some(sample) = grid.at(column + i, row + j) else {
                    continue;
                };
                let own = inside(i) && inside(j);
                if sample.kind != kind || (own && near_edge(sample)) {
                    return Some(self.adaptive.max);
                }
                bends |= own && self.curves(grid, column + i, row + j);
            }
        }
        let coarser = (self.adaptive.max / 2).max(self.adaptive.min + 1);
        bends.then_some(coarser.min(self.adaptive.max))
    }

    /// [`Refinement::level`] of a pixel with the one first-pass sample `here` at
    /// (`column`, `row`), `near_edge` of the shadow or not: the same rules, with each
    /// neighbour looked up once.
    fn level_of_one(
        &self,
        grid: &impl SampleGrid,
        (column, row): (i64, i64),
        here: &Sample,
        near_edge: bool,
    ) -> Option<u32> {
        let [left, right, up, down] =
            [(-1, 0), (1, 0), (0, -1), (0, 1)].map(|(i, j)| grid.at(column + i, row + j));
        let differs = [left, right, up, down]
            .iter()
            .flatten()
            .any(|s| s.kind != here.kind);
        if differs || near_edge {
            return Some(self.adaptive.max);
        }
        let bends = |before: Option<&Sample>, after: Option<&Sample>| match (before, after) {
            (Some(before), Some(after)) => self.bend(before.smooth, here.smooth, after.smooth),
            _ => false,
        };
        let coarser = (self.adaptive.max / 2).max(self.adaptive.min + 1);
        (bends(left, right) || bends(up, down)).then_some(coarser.min(self.adaptive.max))
    }

    /// Whether the smooth luminances `before`, `here`, `after` of three samples in a row
    /// bend by more than the threshold allows: half their second difference against the
    /// threshold times their mean level.
    fn bend(&self, before: f32, here: f32, after: f32) -> bool {
        let (before, here, after) = (before.max(0.0), here.max(0.0), after.max(0.0));
        let bend = 0.5 * (before + after - 2.0 * here).abs();
        let local = (before + here + after) / 3.0;
        bend > self.adaptive.threshold * (local + DARK)
    }

    /// Whether the smooth shading bends at sample (`column`, `row`) by more than the
    /// threshold allows, along either axis: half the second difference of the luminance
    /// with its neighbours, |L₋ + L₊ − 2L|/2, against the threshold times the local level.
    /// A sample at a pixel's centre is exact for shading that changes linearly across the
    /// pixel; what it misses grows with the bend.
    fn curves(&self, grid: &impl SampleGrid, column: i64, row: i64) -> bool {
        let level = |c: i64, r: i64| grid.at(c, r).map(|s| s.smooth);
        let Some(here) = level(column, row) else {
            return false;
        };
        [(1, 0), (0, 1)].into_iter().any(|(dx, dy)| {
            match (level(column - dx, row - dy), level(column + dx, row + dy)) {
                (Some(before), Some(after)) => self.bend(before, here, after),
                _ => false,
            }
        })
    }
}

/// The pixels of pixel row `y` listed with their levels in `pixels` (column, k), each from
/// its k² sub-samples, all traced together; their values (data passes empty) and the
/// tracing counts. Each pixel's k×k grid starts at its `offsets` (in [0, 1)² of a
/// sub-sample: ½ puts the samples in the middles of k×k equal cells).
pub(super) fn refine(
    tracing: &Tracing,
    shading: &Shading,
    pixels: &[(u32, u32)],
    offsets: &[DVec2],
    y: u32,
) -> (Vec<PixelValue>, Stats) {
    let points: Vec<DVec2> = pixels
        .iter()
        .zip(offsets)
        .flat_map(|(&(x, m), &offset)| {
            let corner = DVec2::new(f64::from(x), f64::from(y));
            (0..m * m).map(move |n| {
                let cell = DVec2::new(f64::from(n % m), f64::from(n / m));
                corner + (cell + offset) / f64::from(m)
            })
        })
        .collect();
    let mut stats = Stats::default();
    let mut samples = Vec::with_capacity(points.len());
    tracing.trace(&points, &mut samples, &mut stats);
    stats.refined += pixels.len() as u64;
    let mut rest = samples.as_slice();
    let values = pixels
        .iter()
        .zip(offsets)
        .map(|(&(x, m), &offset)| {
            let side = m as usize;
            let (block, later) = rest.split_at(side * side);
            rest = later;
            // Block::point puts sample i at corner + (i + ½)/m.
            let shift = (offset - 0.5) / f64::from(m);
            let block = Block {
                samples: block,
                side,
                corner: DVec2::new(f64::from(x), f64::from(y)) + shift,
            };
            let shading = Shading {
                per_pixel: m,
                stars_once: true,
                ..*shading
            };
            shading.pixel(&block, (0, 0), m)
        })
        .collect();
    (values, stats)
}
