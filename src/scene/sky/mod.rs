//! The sky: what a ray that escapes to infinity sees. Every kind of sky is painted on the
//! sphere of directions in its own "sky frame", which the scene's sky rotation turns.

pub mod cube_map;
mod glow_model;
pub mod milky_way;
mod starfield;

pub use starfield::{Starfield, catalogue_index};

use std::sync::Arc;

use glam::{Mat3, Vec3};

use super::footprint::Footprint;
use super::grid::LatLongGrid;
use super::texture::{Texture, equirect_uv};
use crate::rules::{Checked, in_range, require};

/// What the sky shows.
#[derive(Clone, Debug)]
pub enum SkyKind {
    /// Nothing: a black background (the sky switched off).
    Black,
    /// The real sky: Hipparcos stars and a Milky Way glow.
    Stars(Starfield),
    /// An equirectangular panorama (u = longitude, v = colatitude), times `brightness`.
    Panorama {
        /// The image.
        texture: Arc<Texture>,
        /// Radiance multiplier.
        brightness: f32,
    },
    /// A latitude/longitude grid, for seeing the distortion.
    Grid(LatLongGrid),
}

/// The sky with its orientation, built by [`Sky::new`], which checks its rules.
#[derive(Clone, Debug)]
pub struct Sky {
    kind: SkyKind,
    rotation: Mat3,
    /// The rotation from the scene frame to the sky frame, none for an unturned sky (which
    /// then costs no rotations per sample).
    unturning: Option<Mat3>,
    shifted: bool,
}

/// Largest radiance multiplier of a panorama.
const MAX_BRIGHTNESS: f64 = 1e6;

impl Sky {
    /// An unrotated sky, seen as from far away (not shifted). A panorama's brightness must
    /// be from 0 to 1e6 (star skies and grids check their rules when they are built).
    pub fn new(kind: SkyKind) -> Checked<Sky> {
        if let SkyKind::Panorama { brightness, .. } = kind {
            in_range(f64::from(brightness), (0.0, MAX_BRIGHTNESS), "brightness")?;
        }
        Ok(Sky {
            kind,
            rotation: Mat3::IDENTITY,
            unturning: None,
            shifted: false,
        })
    }

    /// The same sky turned from its frame into the scene's by rotations about x, y and z
    /// by `angles` in degrees (finite numbers), applied in that order.
    pub fn rotated(&self, angles: Vec3) -> Checked<Sky> {
        require(
            angles.is_finite(),
            "rotation",
            format_args!("must be finite numbers, got {angles}"),
        )?;
        let rotation = Sky::rotation_from_degrees(angles);
        Ok(Sky {
            rotation,
            unturning: (rotation != Mat3::IDENTITY).then(|| rotation.transpose()),
            ..self.clone()
        })
    }

    /// The same sky, its light seen shifted as the camera receives it when `shifted`
    /// (blueshifted falling into the hole's field, Doppler shifted by the camera's
    /// motion), rather than as from far away by a camera at rest: see [`Sky::radiance`].
    #[must_use]
    pub fn with_shift(self, shifted: bool) -> Sky {
        Sky { shifted, ..self }
    }

    /// The same sky, turned and shifted as it is, showing `kind` instead (under the rules
    /// of [`Sky::new`]).
    pub fn with_kind(&self, kind: SkyKind) -> Checked<Sky> {
        Ok(Sky {
            rotation: self.rotation,
            unturning: self.unturning,
            shifted: self.shifted,
            ..Sky::new(kind)?
        })
    }

    /// What it shows.
    pub fn kind(&self) -> &SkyKind {
        &self.kind
    }

    /// Rotation from the sky frame to the scene frame.
    pub fn rotation(&self) -> Mat3 {
        self.rotation
    }

    /// Whether its light is seen shifted as the camera receives it.
    pub fn is_shifted(&self) -> bool {
        self.shifted
    }

    /// Rotation from the sky frame to the scene frame for rotations about x, y and z by the
    /// given angles in degrees, applied in that order.
    fn rotation_from_degrees(angles: Vec3) -> Mat3 {
        let r = angles * (std::f32::consts::PI / 180.0);
        Mat3::from_rotation_z(r.z) * Mat3::from_rotation_y(r.y) * Mat3::from_rotation_x(r.x)
    }

    /// Linear radiance seen towards the unit scene-frame `direction` over `footprint`, its
    /// light shifted by the factor `shift` = E_seen/E_sent (1: as from far away at rest).
    ///
    /// Light from the sky keeps I_ν/ν³ along the ray, so a blackbody at T is seen as a
    /// blackbody at shift·T: stars take the colour and luminance of their shifted
    /// temperature, and the total (bolometric) intensity of any light grows as shift⁴, which
    /// is how the Milky Way glow and `Image` panoramas (which have no spectrum) are scaled,
    /// colour kept. Grid skies are diagrams, not light: never shifted. The footprint already
    /// holds any change of solid angle (it is built from the traced directions).
    #[inline]
    pub fn radiance(&self, direction: Vec3, footprint: &Footprint, shift: f32) -> Vec3 {
        self.light(direction, footprint, SkyLight::All, shift)
    }

    /// [`Sky::radiance`] without the point stars (the Milky Way, panoramas and grids).
    #[inline]
    pub fn background(&self, direction: Vec3, footprint: &Footprint, shift: f32) -> Vec3 {
        self.light(direction, footprint, SkyLight::Background, shift)
    }

    /// Only the point stars of [`Sky::radiance`] (nothing but for a star sky).
    #[inline]
    pub fn point_stars(&self, direction: Vec3, footprint: &Footprint, shift: f32) -> Vec3 {
        self.light(direction, footprint, SkyLight::PointStars, shift)
    }

    #[inline]
    fn light(&self, direction: Vec3, footprint: &Footprint, part: SkyLight, shift: f32) -> Vec3 {
        if let SkyKind::Black = self.kind {
            return Vec3::ZERO;
        }
        let (d, local) = match self.unturning {
            None => (direction, *footprint),
            Some(to_sky) => (
                to_sky * direction,
                Footprint {
                    dx: to_sky * footprint.dx,
                    dy: to_sky * footprint.dy,
                    lens: footprint.lens.map(|lens| lens.rotated(to_sky)),
                },
            ),
        };
        match (&self.kind, part) {
            (SkyKind::Stars(stars), SkyLight::All) => stars.radiance(d, &local, shift),
            (SkyKind::Stars(stars), SkyLight::Background) => stars.background(d, shift),
            (SkyKind::Stars(stars), SkyLight::PointStars) => stars.point_stars(d, &local, shift),
            // Only star skies have point stars, and a black sky has nothing at all.
            (SkyKind::Black, _) | (_, SkyLight::PointStars) => Vec3::ZERO,
            (
                SkyKind::Panorama {
                    texture,
                    brightness,
                },
                _,
            ) => {
                let (u, v) = equirect_uv(d);
                let width = local.dx.length().max(local.dy.length());
                texture.sample(u, v, width / std::f32::consts::TAU)
                    * (*brightness * bolometric(shift))
            }
            (SkyKind::Grid(grid), _) => grid.colour(d, &local),
        }
    }
}

/// How much brighter light of no particular spectrum is seen when shifted by `shift`: its
/// bolometric intensity ratio shift⁴ (I_ν/ν³ is invariant, so ∫I_ν dν scales as shift⁴).
#[inline]
pub fn bolometric(shift: f32) -> f32 {
    let square = shift * shift;
    square * square
}

/// Which part of the sky's light.
#[derive(Clone, Copy)]
enum SkyLight {
    All,
    Background,
    PointStars,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_turned_sky_shows_at_a_turned_direction_what_the_unturned_one_shows() {
        let stars = || SkyKind::Stars(Starfield::new(1.0, 0.04, 7.0).unwrap());
        let plain = Sky::new(stars()).unwrap();
        let angles = Vec3::new(20.0, -35.0, 50.0);
        let turned = Sky::new(stars()).unwrap().rotated(angles).unwrap();
        let rotation = turned.rotation();
        let mut lit_by_stars = 0;
        for i in 0..4000 {
            // Directions spread over the sphere (a golden-angle spiral), footprints 0.3°.
            let z = 1.0 - 2.0 * (i as f32 + 0.5) / 4000.0;
            let phi = i as f32 * 2.399_963;
            let s = (1.0 - z * z).sqrt();
            let d = Vec3::new(s * phi.cos(), s * phi.sin(), z);
            let footprint = Footprint::isotropic(d, 0.005);
            let seen = plain.radiance(d, &footprint, 1.0);
            let moved = Footprint {
                dx: rotation * footprint.dx,
                dy: rotation * footprint.dy,
                lens: None,
            };
            let turned_seen = turned.radiance(rotation * d, &moved, 1.0);
            // f32 rotations move a direction by about 1e-7 rad, a star within a footprint of
            // 0.005 rad by 2e-5 of a pixel: its weight by about 1e-4, more in its faint tail
            // (where 1e-8 is a ten-thousandth of a star's peak here).
            assert!(
                (seen - turned_seen).length() <= 1e-3 * seen.length() + 1e-8,
                "{d}: {seen} vs {turned_seen}"
            );
            lit_by_stars += usize::from(plain.point_stars(d, &footprint, 1.0) != Vec3::ZERO);
        }
        assert!(lit_by_stars > 40, "{lit_by_stars} directions saw stars");
    }
}
