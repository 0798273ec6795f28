//! The scene: sky, event horizon, accretion disk and dust. Each object shades the path
//! events it owns, and a path is composited front to back (camera outwards):
//!
//! L = Σ Tᵢ·Eᵢ,  T ← T·(1 - αᵢ) after each event,
//!
//! with the sky or the horizon last. Shading happens in two steps: [`Scene::shade_front`]
//! composites everything in front of the path's end, except the colour of textured disk
//! hits, which it keeps as [`TexturedHit`]s with their weights; then, once the renderer knows
//! the footprints, [`Disk::textured_colour`](disk::Disk::textured_colour) shades those hits
//! over their footprint on the disk and [`Scene::shade_end`] the end (sky or horizon) over
//! its footprint on the sky. The weights do not depend on colours (the disk's opacity is
//! uniform), so the composite comes out the same as shading front to back in one go.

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
use crate::tracer::{Ending, Face, MAX_CROSSINGS, Path};
use disk::{Disk, DiskCoordinates, DiskLight};
use dust::Dust;
use footprint::Footprint;
use horizon::Horizon;
use sky::Sky;

/// Transmittance below which the rest of a path is hidden.
const OPAQUE: f32 = 1e-5;

/// Everything a frame shows. Objects that are `None` are switched off. Each object checks
/// its own rules when it is built; a scene adds none.
#[derive(Clone, Debug)]
pub struct Scene {
    sky: Sky,
    horizon: Option<Horizon>,
    disk: Option<Disk>,
    dust: Option<Dust>,
}

impl Scene {
    /// The `sky` alone: no horizon (rays that fall in are transparent), disk or dust.
    pub fn new(sky: Sky) -> Scene {
        Scene {
            sky,
            horizon: None,
            disk: None,
            dust: None,
        }
    }

    /// The same scene with another sky.
    #[must_use]
    pub fn with_sky(self, sky: Sky) -> Scene {
        Scene { sky, ..self }
    }

    /// The same scene with the horizon sphere `horizon`; `None` leaves rays that fall in
    /// transparent (no light, alpha 0).
    #[must_use]
    pub fn with_horizon(self, horizon: Option<Horizon>) -> Scene {
        Scene { horizon, ..self }
    }

    /// The same scene with the accretion disk `disk`, or none.
    #[must_use]
    pub fn with_disk(self, disk: Option<Disk>) -> Scene {
        Scene { disk, ..self }
    }

    /// The same scene with the dust `dust`, or none.
    #[must_use]
    pub fn with_dust(self, dust: Option<Dust>) -> Scene {
        Scene { dust, ..self }
    }

    /// The background at infinity.
    pub fn sky(&self) -> &Sky {
        &self.sky
    }

    /// The horizon sphere, if it is drawn.
    pub fn horizon(&self) -> Option<&Horizon> {
        self.horizon.as_ref()
    }

    /// The accretion disk, if there is one.
    pub fn disk(&self) -> Option<&Disk> {
        self.disk.as_ref()
    }

    /// The dust, if there is any.
    pub fn dust(&self) -> Option<&Dust> {
        self.dust.as_ref()
    }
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
    /// The face seen.
    pub face: Face,
    /// Observed temperature g·T of a blackbody disk, 0 for other shadings.
    pub temperature: f32,
    /// Shift factor g of its light (0 where no circular orbit exists); only found when
    /// [`Scene::shade_front`] is asked for data, else 0.
    pub redshift: f32,
}

/// A textured disk hit of a path, to be shaded over its footprint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TexturedHit {
    /// Fractional radius on the disk, see [`DiskCoordinates`].
    pub v: f32,
    /// Azimuth on the disk, see [`DiskCoordinates`].
    pub azimuth: f32,
    /// Its share of the sample's light: opacity × the transmittance in front of it.
    pub weight: f32,
    /// Image order of the crossing, which identifies the image the hit belongs to.
    pub order: u8,
    /// The face seen.
    pub face: Face,
}

impl TexturedHit {
    /// Where on the disk.
    pub fn at(&self) -> DiskCoordinates {
        DiskCoordinates {
            v: self.v,
            azimuth: self.azimuth,
            face: self.face,
        }
    }
}

/// The composited light in front of a path's end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontShading {
    /// Light from the disk reaching the camera, but for its textured hits.
    pub disk: Vec3,
    /// The textured disk hits, nearest first (`textured_count` of them).
    pub textured: [TexturedHit; MAX_CROSSINGS],
    /// How many of `textured` are hits.
    pub textured_count: u8,
    /// Light from the dust reaching the camera.
    pub dust: Vec3,
    /// Transmittance from the camera to the end.
    pub transmittance: f32,
    /// Where the path ends.
    pub end: End,
    /// The first visible disk hit, if any.
    pub first_disk_hit: Option<DiskHit>,
}

const NO_TEXTURED_HIT: TexturedHit = TexturedHit {
    v: 0.0,
    azimuth: 0.0,
    weight: 0.0,
    order: 0,
    face: Face::Top,
};

impl FrontShading {
    /// Nothing seen: no light, a path that ends in a fault (a sample a render leaves out).
    pub const NOTHING: FrontShading = FrontShading {
        disk: Vec3::ZERO,
        textured: [NO_TEXTURED_HIT; MAX_CROSSINGS],
        textured_count: 0,
        dust: Vec3::ZERO,
        transmittance: 1.0,
        end: End::Fault,
        first_disk_hit: None,
    };

    /// The textured disk hits.
    pub fn textured_hits(&self) -> &[TexturedHit] {
        &self.textured[..usize::from(self.textured_count)]
    }

    /// The linear luminance of what lies in front of the end, its textured hits taken at
    /// their texture's mean colour (filtering takes care of their detail): what shows
    /// whether shading varies smoothly from sample to sample.
    pub fn smooth_luminance(&self, disk: Option<&Disk>) -> f32 {
        let textured: Vec3 = disk.map_or(Vec3::ZERO, |disk| {
            self.textured_hits()
                .iter()
                .map(|hit| disk.mean_textured_colour(hit.face) * hit.weight)
                .sum()
        });
        crate::color::srgb::luminance(self.disk + self.dust + textured)
    }

    /// The textured hit of image order `order`, if the path has one.
    pub fn textured_hit(&self, order: u8) -> Option<&TexturedHit> {
        self.textured_hits().iter().find(|h| h.order == order)
    }
}

impl Scene {
    /// Composites the disk and dust along `path`, front to back, up to its end, as a camera
    /// at `observer` receives them, its own motion shifting the light of this path by the
    /// Doppler factor `doppler` (1 for a static camera); `for_passes`, also the shift factor
    /// of the first disk hit (for the data passes). Stretches of dust with no disk hit between
    /// them are composited as one (e^(-a)·e^(-b) = e^(-(a+b))). Once the transmittance
    /// falls below 1e-5 it is 0 and nothing further along is seen.
    pub fn shade_front(
        &self,
        path: &Path,
        observer: StaticObserver,
        doppler: f64,
        for_passes: bool,
    ) -> FrontShading {
        let mut out = FrontShading {
            disk: Vec3::ZERO,
            textured: [NO_TEXTURED_HIT; MAX_CROSSINGS],
            textured_count: 0,
            dust: Vec3::ZERO,
            transmittance: 1.0,
            end: end_of(path),
            first_disk_hit: None,
        };
        let mut column = 0.0;
        for crossing in path.crossings() {
            column += crossing.dust_before;
            let Some(disk) = &self.disk else { continue };
            let Some(sample) = disk.shade(crossing, observer, doppler) else {
                continue;
            };
            self.add_dust(&mut out, std::mem::take(&mut column));
            if hidden_beyond(&mut out) {
                return out;
            }
            let weight = sample.alpha * out.transmittance;
            match sample.light {
                DiskLight::Emitted(colour) => out.disk += colour * weight,
                DiskLight::Textured(at) => {
                    out.textured[usize::from(out.textured_count)] = TexturedHit {
                        v: at.v,
                        azimuth: at.azimuth,
                        weight,
                        order: crossing.order,
                        face: at.face,
                    };
                    out.textured_count += 1;
                }
            }
            out.transmittance *= 1.0 - sample.alpha;
            out.first_disk_hit.get_or_insert_with(|| DiskHit {
                radius: sample.point.radius as f32,
                azimuth: sample.point.azimuth,
                order: crossing.order,
                face: crossing.face,
                temperature: sample.point.temperature,
                redshift: if for_passes {
                    disk::exact_redshift(crossing, observer, doppler)
                } else {
                    0.0
                },
            });
            if hidden_beyond(&mut out) {
                return out;
            }
        }
        self.add_dust(&mut out, column + path.dust_after);
        hidden_beyond(&mut out);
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
    /// the sky or the horizon over `footprint`, the sky's light shifted by `sky_shift`
    /// (see [`Sky::radiance`]; the horizon's grid is a diagram, never shifted).
    #[inline]
    pub fn shade_end(&self, end: End, footprint: &Footprint, sky_shift: f32) -> Vec3 {
        match end {
            End::Sky(direction) => self.sky.radiance(direction, footprint, sky_shift),
            End::Horizon(point) => match &self.horizon {
                Some(horizon) => horizon.radiance(point, footprint),
                None => Vec3::ZERO,
            },
            End::Fault => Vec3::ZERO,
        }
    }

    /// [`Scene::shade_end`] without the sky's point stars.
    #[inline]
    pub fn shade_end_background(&self, end: End, footprint: &Footprint, sky_shift: f32) -> Vec3 {
        match end {
            End::Sky(direction) => self.sky.background(direction, footprint, sky_shift),
            _ => self.shade_end(end, footprint, sky_shift),
        }
    }

    /// Whether [`Scene::shade_end_background`] looks at its footprint (a star sky's
    /// background, the Milky Way, does not).
    pub fn background_needs_footprint(&self, end: End) -> bool {
        !matches!(
            (end, &self.sky.kind()),
            (End::Sky(_), sky::SkyKind::Stars(_) | sky::SkyKind::Black)
        )
    }

    /// Whether the end can send light (a black sky or horizon cannot), so that shading it
    /// is worth its footprint.
    pub fn end_shows_light(&self, end: End) -> bool {
        match end {
            End::Sky(_) => !matches!(self.sky.kind(), sky::SkyKind::Black),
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

/// Whether what lies beyond this point of the path is hidden (transmittance below
/// [`OPAQUE`]), making the transmittance exactly 0 if so.
fn hidden_beyond(out: &mut FrontShading) -> bool {
    let hidden = out.transmittance < OPAQUE;
    if hidden {
        out.transmittance = 0.0;
    }
    hidden
}

fn end_of(path: &Path) -> End {
    match path.ending {
        Ending::Escaped { direction } => End::Sky(direction.as_vec3()),
        Ending::Horizon { position } => End::Horizon(position.normalize().as_vec3()),
        Ending::StepLimit | Ending::NonFinite => End::Fault,
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::*;
    use crate::tracer::{DiskCrossing, Face};

    /// A path from far away straight through the disk plane at radius `r`, with dust
    /// columns `before` the crossing and `after` it, escaping.
    fn path_through(r: f64, before: f64, after: f64) -> Path {
        let mut path = Path::new();
        path.push_crossing(DiskCrossing {
            position: DVec3::new(r, 0.0, 0.0),
            direction: DVec3::NEG_Y,
            face: Face::Top,
            order: 1,
            dust_before: before,
        });
        path.dust_after = after;
        path.ending = Ending::Escaped {
            direction: DVec3::NEG_Y,
        };
        path
    }

    fn dusty_scene(strength: f32) -> Scene {
        let disk = Disk::new(2.0, 10.0, 1.0, disk::DiskShading::Solid(Vec3::ONE));
        let dust = Dust::new(strength, Vec3::new(1.0, 0.5, 0.25));
        Scene::new(Sky::new(sky::SkyKind::Black).unwrap())
            .with_disk(Some(disk.unwrap()))
            .with_dust(Some(dust.unwrap()))
    }

    const OBSERVER: StaticObserver = StaticObserver {
        radius: 1e6,
        strength: 1.0,
    };

    #[test]
    fn dust_composites_to_the_exact_sum_over_its_column_whether_the_disk_is_missed_or_hit() {
        let scene = dusty_scene(0.5);
        // Missed (r = 20 lies outside the disk): one stretch of the whole column.
        let missed = scene.shade_front(&path_through(20.0, 0.3, 0.5), OBSERVER, 1.0, false);
        let t = (-0.5_f32 * 0.8).exp();
        assert!((missed.transmittance - t).abs() < 1e-6);
        assert!((missed.dust - Vec3::new(1.0, 0.5, 0.25) * (1.0 - t)).length() < 1e-6);
        // Hit: the dust in front of the opaque disk, and nothing behind it.
        let hit = scene.shade_front(&path_through(5.0, 0.3, 0.5), OBSERVER, 1.0, false);
        let t = (-0.5_f32 * 0.3).exp();
        assert_eq!(hit.transmittance, 0.0);
        assert!((hit.dust - Vec3::new(1.0, 0.5, 0.25) * (1.0 - t)).length() < 1e-6);
        assert!((hit.disk - Vec3::ONE * t).length() < 1e-6);
    }

    #[test]
    fn dust_thick_enough_hides_everything_beyond_it() {
        let scene = dusty_scene(1.0);
        // τ = 20 in front of the disk: the disk is not seen, and not reported as seen.
        let front = scene.shade_front(&path_through(5.0, 20.0, 0.0), OBSERVER, 1.0, false);
        assert_eq!(front.transmittance, 0.0);
        assert_eq!(front.disk, Vec3::ZERO);
        assert!(front.first_disk_hit.is_none());
        // Opaque by the dust alone, with the disk missed.
        let front = scene.shade_front(&path_through(20.0, 10.0, 10.0), OBSERVER, 1.0, false);
        assert_eq!(front.transmittance, 0.0);
    }
}
