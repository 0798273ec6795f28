//! Adaptive refinement: which pixels of a first pass need more samples, and those samples.
//!
//! A pixel is refined where the picture is discontinuous or holds what a first pass can
//! miss: where its samples or the samples around it (its 3×3 neighbourhood at one sample
//! per pixel) differ in what they show (sky, horizon, the disk's image order or face), and
//! where it lies within [`EDGE_BAND`] pixels of the shadow's edge, where the photon ring and
//! the thin images of order two and more lie, which the tracer knows from each ray's angle
//! to the critical one. Stars never trigger it: they are filtered over each footprint.
//! A refined pixel is traced again on a regular grid of `max`×`max` sub-samples, all the
//! pixels of a row together, so that the table back-end traces them in blocks.

use glam::DVec2;

use super::film::PixelValue;
use super::pixel::Shading;
use super::samples::{Block, Sample, SampleGrid, Tracing, shadow_edge, signature};
use super::{Adaptive, Stats};

/// Pixels either side of the shadow's edge that are refined.
const EDGE_BAND: f64 = 3.0;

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
    pub fn new(adaptive: Adaptive, radius: f64, strength: f64, pixel_angle: f64) -> Refinement {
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

    /// Whether the pixel whose first-pass samples are the `k`×`k` block of `grid` from
    /// (`column`, `row`) needs refining.
    pub fn needs(&self, grid: &impl SampleGrid, (column, row): (i64, i64), k: u32) -> bool {
        let k = i64::from(k);
        let first = grid
            .at(column, row)
            .expect("the grid holds the pixel's samples");
        let kind = signature(first);
        let threshold = self.adaptive.threshold;
        let near_edge = |sample: &Sample| {
            self.edge_cosines
                .is_some_and(|(low, high)| (low..=high).contains(&sample.radial_cosine))
        };
        let level = |sample: &Sample| sample.smooth.max(0.0);
        for j in -1..=k {
            for i in -1..=k {
                let Some(sample) = grid.at(column + i, row + j) else {
                    continue;
                };
                let own = (0..k).contains(&i) && (0..k).contains(&j);
                let (here, there) = (level(first), level(sample));
                let varies = (here - there).abs() > threshold * (0.5 * (here + there) + DARK);
                if signature(sample) != kind || varies || (own && near_edge(sample)) {
                    return true;
                }
            }
        }
        false
    }
}

/// The pixels `columns` of pixel row `y`, each from `adaptive.max`² sub-samples traced
/// together; their values (data passes empty) and the tracing counts.
pub(super) fn refine(
    tracing: &Tracing,
    shading: &Shading,
    columns: &[u32],
    y: u32,
    adaptive: &Adaptive,
) -> (Vec<PixelValue>, Stats) {
    let m = adaptive.max;
    let points: Vec<DVec2> = columns
        .iter()
        .flat_map(|&x| {
            (0..m * m).map(move |n| {
                let (i, j) = (n % m, n / m);
                let offset = |k: u32| (f64::from(k) + 0.5) / f64::from(m);
                DVec2::new(f64::from(x) + offset(i), f64::from(y) + offset(j))
            })
        })
        .collect();
    let mut stats = Stats::default();
    let mut samples = Vec::with_capacity(points.len());
    tracing.trace(&points, &mut samples, &mut stats);
    stats.refined += columns.len() as u64;
    let shading = Shading {
        per_pixel: m,
        ..*shading
    };
    let side = m as usize;
    let values = samples
        .chunks(side * side)
        .zip(columns)
        .map(|(block, &x)| {
            let block = Block {
                samples: block,
                side,
                corner: DVec2::new(f64::from(x), f64::from(y)),
            };
            shading.pixel(&block, (0, 0), m)
        })
        .collect();
    (values, stats)
}
