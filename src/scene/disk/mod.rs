//! The accretion disk: infinitely thin, in the plane y = 0, between an inner and an outer
//! radius. It shades the disk-plane crossings of a path that fall on it: as a cartoon
//! (solid, checker, image) or physically ([`blackbody`]). Every hit also gets the exact
//! shift factor g of its light, for the `disk.g` pass.

pub mod blackbody;

use std::sync::Arc;

use glam::Vec3;

use super::texture::Texture;
use crate::spacetime::disk_orbit::{CircularOrbit, Shifts, StaticObserver, axial_angular_momentum};
use crate::tracer::{DiskCrossing, Face};
use blackbody::Blackbody;

/// A checkerboard in radius and azimuth, with its own pair of colours on each face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Checker {
    /// Number of radial bands between the inner and outer radius.
    pub rings: u32,
    /// Number of azimuthal sectors around the disk.
    pub sectors: u32,
    /// The two colours of the top (+y) face.
    pub top: [Vec3; 2],
    /// The two colours of the bottom face.
    pub bottom: [Vec3; 2],
}

/// How the disk's surface looks.
#[derive(Clone, Debug)]
pub enum DiskShading {
    /// One colour everywhere.
    Solid(Vec3),
    /// A checkerboard in r and φ.
    Checker(Checker),
    /// An image: u = azimuth φ/2π, v = (r - inner)/(outer - inner).
    Texture(Arc<Texture>),
    /// A blackbody at T(r), seen shifted.
    Blackbody(Blackbody),
}

/// The disk.
#[derive(Clone, Debug)]
pub struct Disk {
    /// Inner radius (r_s).
    pub inner: f64,
    /// Outer radius (r_s).
    pub outer: f64,
    /// Opacity in [0, 1]: 1 hides what lies behind the disk.
    pub opacity: f32,
    /// The surface.
    pub shading: DiskShading,
}

/// Azimuth of a point in the disk plane, counter-clockwise seen from +y (the direction the
/// disk rotates), in [0, 2π): φ = atan2(-z, x), in single precision (plenty for shading)
/// by a polynomial approximation within 4e-7 rad.
pub fn azimuth(x: f64, z: f64) -> f32 {
    let phi = crate::approx::atan2(-z as f32, x as f32);
    let phi = if phi < 0.0 {
        phi + std::f32::consts::TAU
    } else {
        phi
    };
    // A tiny negative angle plus 2π rounds to 2π itself: that is 0.
    if phi >= std::f32::consts::TAU {
        0.0
    } else {
        phi
    }
}

/// Where a crossing meets the disk, and how its light is shifted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiskPoint {
    /// Radius (r_s).
    pub radius: f64,
    /// Azimuth φ in [0, 2π), see [`azimuth`].
    pub azimuth: f32,
    /// Observed temperature g·T of a blackbody disk (with its shift switches); 0 for
    /// other shadings.
    pub temperature: f32,
}

/// What the disk shows at a crossing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiskSample {
    /// Emitted linear radiance reaching the camera.
    pub colour: Vec3,
    /// Opacity.
    pub alpha: f32,
    /// Where, and how shifted.
    pub point: DiskPoint,
}

impl Disk {
    /// What the disk shows where `crossing` meets it, seen by `observer`, or `None` when
    /// the crossing misses the disk (outside its radii).
    pub fn shade(&self, crossing: &DiskCrossing, observer: StaticObserver) -> Option<DiskSample> {
        let p = crossing.position;
        let r = (p.x * p.x + p.z * p.z).sqrt();
        if !(r >= self.inner && r <= self.outer) {
            return None;
        }
        let phi = azimuth(p.x, p.z);
        let v = (r - self.inner) / (self.outer - self.inner);
        let mut point = DiskPoint {
            radius: r,
            azimuth: phi,
            temperature: 0.0,
        };
        let colour = match &self.shading {
            DiskShading::Solid(colour) => *colour,
            DiskShading::Checker(checker) => checker.colour(v, f64::from(phi), crossing.face),
            DiskShading::Texture(texture) => {
                texture.sample(phi / std::f32::consts::TAU, v as f32, 0.0)
            }
            DiskShading::Blackbody(blackbody) => {
                let light = EmittedLight::new(crossing, r, observer);
                let g = light.redshift_factor(blackbody.shifts);
                let observed = g * blackbody.profile.at(r, self.inner);
                point.temperature = observed as f32;
                blackbody.radiance(observed)
            }
        };
        Some(DiskSample {
            colour,
            alpha: self.opacity,
            point,
        })
    }
}

/// g = E_observed/E_emitted of the light `observer` receives through `crossing` from gas on
/// a circular orbit there (the physical shift, whatever a disk's shading shows); 0 inside
/// the photon sphere, where no orbit exists. For the `disk.g` pass.
pub fn exact_redshift(crossing: &DiskCrossing, observer: StaticObserver) -> f32 {
    let p = crossing.position;
    let r = (p.x * p.x + p.z * p.z).sqrt();
    EmittedLight::new(crossing, r, observer).redshift_factor(Shifts::EXACT) as f32
}

/// The light a crossing receives from the disk's gas: its orbit there and the photon's λ,
/// found once per hit. `None` where no circular orbit exists.
struct EmittedLight {
    source: Option<(CircularOrbit, f64)>,
    observer_radius: f64,
}

impl EmittedLight {
    fn new(crossing: &DiskCrossing, r: f64, observer: StaticObserver) -> EmittedLight {
        let orbit = CircularOrbit {
            radius: r,
            strength: observer.strength,
        };
        let source = orbit.exists().then(|| {
            let lambda =
                axial_angular_momentum(crossing.position, crossing.direction, observer.strength);
            (orbit, lambda)
        });
        EmittedLight {
            source,
            observer_radius: observer.radius,
        }
    }

    /// The shift factor g with the parts `shifts` asks for; 0 where no orbit exists.
    fn redshift_factor(&self, shifts: Shifts) -> f64 {
        self.source.map_or(0.0, |(orbit, lambda)| {
            orbit.redshift_factor(lambda, self.observer_radius, shifts)
        })
    }
}

impl Checker {
    /// The colour at fractional radius `v` in [0, 1] and azimuth `phi` on `face`.
    fn colour(&self, v: f64, phi: f64, face: Face) -> Vec3 {
        // v and phi are non-negative, so truncation is the floor (and cheaper).
        let ring = ((v * f64::from(self.rings)) as usize).min(self.rings as usize - 1);
        let sector = (phi / std::f64::consts::TAU * f64::from(self.sectors)) as usize;
        let parity = (ring + sector) % 2;
        match face {
            Face::Top => self.top[parity],
            Face::Bottom => self.bottom[parity],
        }
    }
}

#[cfg(test)]
mod tests;
