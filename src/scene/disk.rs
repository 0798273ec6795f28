//! The accretion disk: infinitely thin, in the plane y = 0, between an inner and an outer
//! radius. It shades the disk-plane crossings of a path that fall on it.

use std::sync::Arc;

use glam::Vec3;

use super::texture::Texture;
use crate::tracer::{DiskCrossing, Face};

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
/// disk rotates), in [0, 2π): φ = atan2(-z, x), in single precision (plenty for shading).
pub fn azimuth(x: f64, z: f64) -> f32 {
    let phi = (-z as f32).atan2(x as f32);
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

/// Where a crossing meets the disk: radius and azimuth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiskPoint {
    /// Radius (r_s).
    pub radius: f64,
    /// Azimuth φ in [0, 2π), see [`azimuth`].
    pub azimuth: f32,
}

impl Disk {
    /// Colour and opacity of the disk where `crossing` meets it, and where that is, or
    /// `None` when the crossing misses the disk (outside its radii).
    pub fn shade(&self, crossing: &DiskCrossing) -> Option<(Vec3, f32, DiskPoint)> {
        let p = crossing.position;
        let r = (p.x * p.x + p.z * p.z).sqrt();
        if !(r >= self.inner && r <= self.outer) {
            return None;
        }
        let phi = azimuth(p.x, p.z);
        let v = (r - self.inner) / (self.outer - self.inner);
        let colour = match &self.shading {
            DiskShading::Solid(colour) => *colour,
            DiskShading::Checker(checker) => checker.colour(v, f64::from(phi), crossing.face),
            DiskShading::Texture(texture) => {
                texture.sample(phi / std::f32::consts::TAU, v as f32, 0.0)
            }
        };
        let point = DiskPoint {
            radius: r,
            azimuth: phi,
        };
        Some((colour, self.opacity, point))
    }
}

impl Checker {
    /// The colour at fractional radius `v` in [0, 1] and azimuth `phi` on `face`.
    fn colour(&self, v: f64, phi: f64, face: Face) -> Vec3 {
        let ring = (v * f64::from(self.rings))
            .floor()
            .min(f64::from(self.rings) - 1.0);
        let sector = (phi / std::f64::consts::TAU * f64::from(self.sectors)).floor();
        let parity = (ring + sector).rem_euclid(2.0) as usize;
        match face {
            Face::Top => self.top[parity],
            Face::Bottom => self.bottom[parity],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn crossing(x: f64, z: f64, face: Face) -> DiskCrossing {
        DiskCrossing {
            position: DVec3::new(x, 0.0, z),
            direction: DVec3::NEG_Y,
            face,
            order: 1,
            dust_before: 0.0,
        }
    }

    fn checker_disk() -> Disk {
        Disk {
            inner: 2.0,
            outer: 10.0,
            opacity: 1.0,
            shading: DiskShading::Checker(Checker {
                rings: 4,
                sectors: 4,
                top: [Vec3::ONE, Vec3::Z],
                bottom: [Vec3::ONE, Vec3::Y],
            }),
        }
    }

    #[test]
    fn azimuth_turns_counter_clockwise_seen_from_above() {
        assert!(azimuth(1.0, 0.0).abs() < 1e-7);
        assert!((azimuth(0.0, -1.0) - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
        assert!((azimuth(0.0, 1.0) - 1.5 * std::f32::consts::PI).abs() < 1e-6);
    }

    #[test]
    fn crossings_outside_the_radii_miss_the_disk() {
        let disk = checker_disk();
        assert!(disk.shade(&crossing(1.9, 0.0, Face::Top)).is_none());
        assert!(disk.shade(&crossing(0.0, 10.1, Face::Top)).is_none());
        assert!(disk.shade(&crossing(2.0, 0.0, Face::Top)).is_some());
    }

    #[test]
    fn checker_alternates_and_faces_differ() {
        let disk = checker_disk();
        let at = |x, z, face| disk.shade(&crossing(x, z, face)).unwrap().0;
        // First ring, first sector (φ just above 0: z slightly negative).
        assert_eq!(at(2.5, -0.1, Face::Top), Vec3::ONE);
        assert_eq!(at(4.5, -0.1, Face::Top), Vec3::Z);
        assert_eq!(at(4.5, -0.1, Face::Bottom), Vec3::Y);
        // Next sector (φ just above 90°) flips the parity.
        assert_eq!(at(-0.1, -2.5, Face::Top), Vec3::Z);
    }
}
