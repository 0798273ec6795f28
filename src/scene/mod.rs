//! The scene: sky, event horizon, accretion disk and dust. Each object shades the path
//! events it owns, and a path is composited front to back (camera outwards):
//!
//! L = Σ Tᵢ·Eᵢ,  T ← T·(1 - αᵢ) after each event,
//!
//! with the sky or the horizon last. Shading happens in two steps: [`Scene::shade_front`]
//! composites everything in front of the path's end, and [`Scene::shade_end`] shades the end
//! (sky or horizon) over the pixel footprint, which the renderer estimates from neighbours.

pub mod disk;
pub mod dust;
pub mod footprint;
pub mod grid;
pub mod horizon;
pub mod sky;
pub mod stars;
pub mod texture;

use glam::Vec3;

use crate::spacetime::disk_orbit::StaticObserver;
use crate::tracer::{Ending, Path};
use disk::Disk;
use dust::Dust;
use footprint::Footprint;
use horizon::Horizon;
use sky::Sky;

/// Transmittance below which the rest of a path is hidden.
const OPAQUE: f32 = 1e-5;

/// Everything a frame shows. Objects that are `None` are switched off.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The background at infinity.
    pub sky: Sky,
    /// The horizon sphere; `None` leaves rays that fall in transparent (no light, alpha 0).
    pub horizon: Option<Horizon>,
    /// The accretion disk.
    pub disk: Option<Disk>,
    /// The dust.
    pub dust: Option<Dust>,
}

/// Where a path ends, for shading and for footprints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum End {
    /// Escaped towards this unit direction.
    Sky(Vec3),
    /// Fell into the horizon at this unit point.
    Horizon(Vec3),
    /// A numerical fault (step limit, NaN): shaded opaque black and counted.
    Fault,
}

/// What the first disk hit of a path was.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiskHit {
    /// Radius of the hit (r_s).
    pub radius: f32,
    /// Azimuth φ in [0, 2π), counter-clockwise seen from +y.
    pub azimuth: f32,
    /// Image order: 1 for the direct image, 2 for the secondary, …
    pub order: u8,
    /// Observed temperature g·T of a blackbody disk, 0 for other shadings.
    pub temperature: f32,
    /// Shift factor g of its light (0 where no circular orbit exists); only found when
    /// [`Scene::shade_front`] is asked for data, else 0.
    pub redshift: f32,
}

/// The composited light in front of a path's end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontShading {
    /// Light from the disk reaching the camera.
    pub disk: Vec3,
    /// Light from the dust reaching the camera.
    pub dust: Vec3,
    /// Transmittance from the camera to the end.
    pub transmittance: f32,
    /// Where the path ends.
    pub end: End,
    /// The first visible disk hit, if any.
    pub first_disk_hit: Option<DiskHit>,
}

impl Scene {
    /// Composites the disk and dust along `path`, front to back, up to its end, as
    /// `observer` (the camera) receives them; with `data`, also the shift factor of the
    /// first disk hit (for the data passes). Stretches of dust with no disk hit between
    /// them are composited as one (e^(-a)·e^(-b) = e^(-(a+b))).
    pub fn shade_front(&self, path: &Path, observer: StaticObserver, data: bool) -> FrontShading {
        let mut out = FrontShading {
            disk: Vec3::ZERO,
            dust: Vec3::ZERO,
            transmittance: 1.0,
            end: end_of(path),
            first_disk_hit: None,
        };
        let mut column = 0.0;
        for crossing in path.crossings() {
            column += crossing.dust_before;
            let Some(disk) = &self.disk else { continue };
            let Some(sample) = disk.shade(crossing, observer) else {
                continue;
            };
            self.add_dust(&mut out, std::mem::take(&mut column));
            out.disk += sample.colour * (sample.alpha * out.transmittance);
            out.transmittance *= 1.0 - sample.alpha;
            out.first_disk_hit.get_or_insert_with(|| DiskHit {
                radius: sample.point.radius as f32,
                azimuth: sample.point.azimuth,
                order: crossing.order,
                temperature: sample.point.temperature,
                redshift: if data {
                    disk::exact_redshift(crossing, observer)
                } else {
                    0.0
                },
            });
            if out.transmittance < OPAQUE {
                out.transmittance = 0.0;
                return out;
            }
        }
        self.add_dust(&mut out, column + path.dust_after);
        out
    }

    fn add_dust(&self, out: &mut FrontShading, column: f64) {
        if let Some(dust) = &self.dust {
            let (emission, transmittance) = dust.stretch(column);
            out.dust += emission * out.transmittance;
            out.transmittance *= transmittance;
        }
    }

    /// Radiance of the path's end (before weighting by the transmittance in front of it):
    /// the sky or the horizon over `footprint`.
    #[inline]
    pub fn shade_end(&self, end: End, footprint: &Footprint) -> Vec3 {
        match end {
            End::Sky(direction) => self.sky.radiance(direction, footprint),
            End::Horizon(point) => match &self.horizon {
                Some(horizon) => horizon.radiance(point, footprint),
                None => Vec3::ZERO,
            },
            End::Fault => Vec3::ZERO,
        }
    }

    /// Whether the end can send light (a black sky or horizon cannot), so that shading it
    /// is worth its footprint.
    pub fn end_shows_light(&self, end: End) -> bool {
        match end {
            End::Sky(_) => !matches!(self.sky.kind, sky::SkyKind::Black),
            End::Horizon(_) => matches!(self.horizon, Some(Horizon::Grid(_))),
            End::Fault => false,
        }
    }

    /// Whether the end is opaque (everything but the sky background and a switched-off
    /// horizon is).
    pub fn end_is_opaque(&self, end: End) -> bool {
        match end {
            End::Sky(_) => false,
            End::Horizon(_) => self.horizon.is_some(),
            End::Fault => true,
        }
    }
}

fn end_of(path: &Path) -> End {
    match path.ending {
        Ending::Escaped { direction } => End::Sky(direction.as_vec3()),
        Ending::Horizon { position } => End::Horizon(position.normalize().as_vec3()),
        Ending::StepLimit | Ending::NonFinite => End::Fault,
    }
}
