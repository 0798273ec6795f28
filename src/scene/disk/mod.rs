//! The accretion disk: infinitely thin, in the plane y = 0, between an inner and an outer
//! radius. It shades the disk-plane crossings of a path that fall on it: as a cartoon
//! (solid, checker, image) or physically ([`blackbody`]). Every hit also gets the exact
//! shift factor g of its light, for the `disk.shift` pass.
//!
//! Checker and image shadings are filtered over the pixel's footprint on the disk (how its
//! coordinates change from one sample to the next), so that far and grazing parts of the
//! disk show their average instead of moiré: the checker is box-filtered analytically, the
//! image read from its mip levels along the footprint's long axis.

pub mod blackbody;

use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::texture::Texture;
use crate::rules::{Checked, Invalid, colour, in_range, require};
use crate::spacetime::disk_orbit::{CircularOrbit, Shifts, StaticObserver, axial_angular_momentum};
use crate::spacetime::exact::PHOTON_SPHERE_RADIUS;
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

/// The disk, built by [`Disk::new`], which checks its rules.
#[derive(Clone, Debug)]
pub struct Disk {
    inner: f64,
    outer: f64,
    opacity: f32,
    shading: DiskShading,
}

impl Disk {
    /// A disk from `inner` to `outer` (r_s) of `opacity` in [0, 1] (1 hides what lies
    /// behind it) with the surface `shading`. The rules: a positive inner radius below the
    /// outer one; colours finite and not negative; a checker of at least one ring and one
    /// sector; a blackbody disk's gas on circular orbits, outside the photon sphere. Errors
    /// name the field as the RON file's `disk` section does (`outer`, `shading.rings`).
    pub fn new(inner: f64, outer: f64, opacity: f32, shading: DiskShading) -> Checked<Disk> {
        require(
            inner.is_finite() && inner > 0.0,
            "inner",
            format_args!("must be a positive number, got {inner}"),
        )?;
        require(
            outer.is_finite() && outer > inner,
            "outer",
            format_args!("must be greater than inner ({inner}), got {outer}"),
        )?;
        in_range(f64::from(opacity), (0.0, 1.0), "opacity")?;
        check_shading(&shading).map_err(|e| e.under("shading"))?;
        if let (DiskShading::Blackbody(_), Some(rule)) = (&shading, blackbody_inner_problem(inner))
        {
            return Err(Invalid::new("inner", rule));
        }
        Ok(Disk {
            inner,
            outer,
            opacity,
            shading,
        })
    }

    /// The same disk between other radii, under the same rules (for animated radii).
    pub fn with_radii(&self, inner: f64, outer: f64) -> Checked<Disk> {
        Disk::new(inner, outer, self.opacity, self.shading.clone())
    }

    /// Inner radius (r_s).
    pub fn inner(&self) -> f64 {
        self.inner
    }

    /// Outer radius (r_s).
    pub fn outer(&self) -> f64 {
        self.outer
    }

    /// Opacity in [0, 1]: 1 hides what lies behind the disk.
    pub fn opacity(&self) -> f32 {
        self.opacity
    }

    /// The surface.
    pub fn shading(&self) -> &DiskShading {
        &self.shading
    }
}

/// The rules of a disk's surface (a blackbody's were checked when it was built).
fn check_shading(shading: &DiskShading) -> Checked<()> {
    match shading {
        DiskShading::Solid(c) => colour(*c, "colour").map(drop),
        DiskShading::Checker(checker) => checker.check(),
        DiskShading::Texture(_) | DiskShading::Blackbody(_) => Ok(()),
    }
}

/// A blackbody disk's gas must be on circular orbits: outside the photon sphere. The rule
/// broken by an inner radius `inner`, if it breaks it.
fn blackbody_inner_problem(inner: f64) -> Option<String> {
    (inner.is_nan() || inner <= PHOTON_SPHERE_RADIUS).then(|| {
        format!(
            "a blackbody disk must lie outside the photon sphere r = {PHOTON_SPHERE_RADIUS}, \
             where circular orbits end; got an inner radius of {inner}"
        )
    })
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
    /// Its light.
    pub light: DiskLight,
    /// Opacity.
    pub alpha: f32,
    /// Where, and how shifted.
    pub point: DiskPoint,
}

/// The light of a disk hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DiskLight {
    /// Linear radiance reaching the camera, the same whatever the pixel's footprint (solid
    /// and blackbody shadings).
    Emitted(Vec3),
    /// A point of a checker or image shading, whose colour is filtered over the pixel's
    /// footprint once it is known ([`Disk::textured_colour`]).
    Textured(DiskCoordinates),
}

/// A point of the disk's surface, as its textures see it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiskCoordinates {
    /// Fractional radius (r - inner)/(outer - inner), in [0, 1].
    pub v: f32,
    /// Azimuth φ in [0, 2π), see [`azimuth`].
    pub azimuth: f32,
    /// The face seen.
    pub face: Face,
}

/// How the disk coordinates (v, φ) change from one sample to the next, across (`dx`) and
/// down (`dy`) the image.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DiskFootprint {
    /// (dv, dφ) per sample to the right.
    pub dx: Vec2,
    /// (dv, dφ) per sample downwards.
    pub dy: Vec2,
}

impl Disk {
    /// What the disk shows where `crossing` meets it, seen by a camera at `observer` whose
    /// own motion shifts the light of this ray by the Doppler factor `doppler` (1 for a
    /// static camera), or `None` when the crossing misses the disk (outside its radii).
    pub fn shade(
        &self,
        crossing: &DiskCrossing,
        observer: StaticObserver,
        doppler: f64,
    ) -> Option<DiskSample> {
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
        let light = match &self.shading {
            DiskShading::Solid(colour) => DiskLight::Emitted(*colour),
            DiskShading::Checker(_) | DiskShading::Texture(_) => {
                DiskLight::Textured(DiskCoordinates {
                    v: v as f32,
                    azimuth: phi,
                    face: crossing.face,
                })
            }
            DiskShading::Blackbody(blackbody) => {
                let light = EmittedLight::new(crossing, r, observer);
                let g = doppler * light.redshift_factor(blackbody.shifts());
                let observed = g * blackbody.profile().at(r, self.inner);
                point.temperature = observed as f32;
                DiskLight::Emitted(blackbody.radiance(observed))
            }
        };
        Some(DiskSample {
            light,
            alpha: self.opacity,
            point,
        })
    }

    /// The mean colour of a checker or image shading on `face`: what its textured hits show
    /// from far enough away; black for other shadings.
    pub fn mean_textured_colour(&self, face: Face) -> Vec3 {
        match &self.shading {
            DiskShading::Checker(checker) => {
                let [even, odd] = match face {
                    Face::Top => checker.top,
                    Face::Bottom => checker.bottom,
                };
                0.5 * (even + odd)
            }
            DiskShading::Texture(texture) => texture.mean(),
            DiskShading::Solid(_) | DiskShading::Blackbody(_) => Vec3::ZERO,
        }
    }

    /// The colour of a checker or image shading at `at`, filtered over `footprint`;
    /// black for other shadings.
    pub fn textured_colour(&self, at: DiskCoordinates, footprint: &DiskFootprint) -> Vec3 {
        let tau = std::f32::consts::TAU;
        match &self.shading {
            DiskShading::Checker(checker) => checker.filtered(at, footprint),
            DiskShading::Texture(texture) => {
                let uv = |d: Vec2| Vec2::new(d.y / tau, d.x);
                texture.sample_footprint(
                    Vec2::new(at.azimuth / tau, at.v),
                    uv(footprint.dx),
                    uv(footprint.dy),
                )
            }
            DiskShading::Solid(_) | DiskShading::Blackbody(_) => Vec3::ZERO,
        }
    }
}

/// g = E_observed/E_emitted of the light a camera at `observer` receives through `crossing`
/// from gas on a circular orbit there (the physical shift, whatever a disk's shading shows):
/// the static observer's g times the Doppler factor `doppler` of the camera's own motion
/// along the ray (a static observer's g becomes D·g). 0 inside the photon
/// sphere, where no orbit exists. For the `disk.shift` pass.
pub fn exact_redshift(crossing: &DiskCrossing, observer: StaticObserver, doppler: f64) -> f32 {
    let p = crossing.position;
    let r = (p.x * p.x + p.z * p.z).sqrt();
    (doppler * EmittedLight::new(crossing, r, observer).redshift_factor(Shifts::EXACT)) as f32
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
    /// Its rules: at least one ring and one sector, colours finite and not negative.
    fn check(&self) -> Checked<()> {
        require(
            self.rings >= 1,
            "rings",
            format_args!("must be at least 1, got {}", self.rings),
        )?;
        require(
            self.sectors >= 1,
            "sectors",
            format_args!("must be at least 1, got {}", self.sectors),
        )?;
        for c in self.top {
            colour(c, "top")?;
        }
        for c in self.bottom {
            colour(c, "bottom")?;
        }
        Ok(())
    }

    /// The mean colour over `footprint` around `at` (the parallelogram spanned by its
    /// steps, centred on `at`), found analytically. With the square waves s(x) = ±1 for
    /// even/odd ⌊x⌋ in the ring coordinate x = v·rings and the sector coordinate
    /// y = φ/2π·sectors, the checker is the first colour where s(x)s(y) = 1 and the second
    /// where it is -1. Over the parallelogram each coordinate is spread as the sum of two
    /// uniform steps (a trapezoid), and the mean of s over that spread is exact
    /// ([`square_wave_mean`]); the mean of s(x)s(y) is taken as the product of the two,
    /// which is exact wherever only one of them changes sign within the footprint (along
    /// the checker's edges), and close at its corners.
    fn filtered(&self, at: DiskCoordinates, footprint: &DiskFootprint) -> Vec3 {
        let (rings, sectors) = (f64::from(self.rings), f64::from(self.sectors));
        let per_sector = sectors / std::f64::consts::TAU;
        let ring = |d: glam::Vec2| f64::from(d.x) * rings;
        let sector = |d: glam::Vec2| f64::from(d.y) * per_sector;
        // The last ring includes the outer edge itself.
        let x = (f64::from(at.v) * rings).min(rings - 0.5);
        let y = f64::from(at.azimuth) * per_sector;
        let parity = square_wave_mean(x, ring(footprint.dx), ring(footprint.dy))
            * square_wave_mean(y, sector(footprint.dx), sector(footprint.dy));
        let [even, odd] = match at.face {
            Face::Top => self.top,
            Face::Bottom => self.bottom,
        };
        let parity = parity as f32;
        even * (0.5 + 0.5 * parity) + odd * (0.5 - 0.5 * parity)
    }
}

/// Widths below which [`square_wave_mean`] takes a box or a point instead of a difference
/// (differences of the integrals lose their accuracy there).
const SMALL: f64 = 1e-4;

/// An even number added to coordinates before truncating them, so that truncation is the
/// floor (coordinates here are never below -1000) without a call to libm's `floor`, and the
/// parity of the cells is kept.
const OFFSET: f64 = 2000.0;

/// ⌊x⌋ + [`OFFSET`], for x > -1000.
fn cell(x: f64) -> i64 {
    (x + OFFSET) as i64
}

/// The mean of the square wave s(x) = 1 for even ⌊x⌋, -1 for odd, over x = `at` + a·p + b·q
/// with p, q uniform in [-1/2, 1/2]: a trapezoid of widths |a| and |b|. Within one cell it
/// is s(`at`); otherwise, with S₂ the second integral of s, the second difference
///
/// [S₂(c + h) - S₂(c + l) - S₂(c - l) + S₂(c - h)] / (|a||b|),  h = (|a| + |b|)/2, l = (|a| - |b|)/2,
///
/// which becomes a box mean (first difference of the triangle wave S₁ over |a|) where |b| is
/// too small for it.
fn square_wave_mean(at: f64, a: f64, b: f64) -> f64 {
    let (wide, narrow) = if a.abs() >= b.abs() {
        (a.abs(), b.abs())
    } else {
        (b.abs(), a.abs())
    };
    let h = 0.5 * (wide + narrow);
    let first = cell(at - h);
    if first == cell(at + h) {
        // The parity of the integer, not f64's `%`, which is a call to libm's fmod.
        return if first & 1 == 0 { 1.0 } else { -1.0 };
    }
    let mean = if narrow < SMALL {
        (first_integral(at + 0.5 * wide) - first_integral(at - 0.5 * wide)) / wide
    } else {
        let l = 0.5 * (wide - narrow);
        (second_integral(at + h) - second_integral(at + l) - second_integral(at - l)
            + second_integral(at - h))
            / (wide * narrow)
    };
    mean.clamp(-1.0, 1.0)
}

/// S₁(x) = ∫₀ˣ s: the triangle wave 1 - |x mod 2 - 1|.
fn first_integral(x: f64) -> f64 {
    let t = x + OFFSET;
    let t = t - 2.0 * (((t * 0.5) as i64) as f64);
    1.0 - (t - 1.0).abs()
}

/// S₂(x) = ∫₀ˣ S₁: one per period of 2 (S₁'s mean is 1/2) plus t²/2 over the first half of
/// the period and 1/2 + 2(t - 1) - (t² - 1)/2 over the second, t = x mod 2 (up to a
/// constant, which the differences cancel).
fn second_integral(x: f64) -> f64 {
    let shifted = x + OFFSET;
    let periods = ((shifted * 0.5) as i64) as f64;
    let t = shifted - 2.0 * periods;
    let within = if t < 1.0 {
        0.5 * t * t
    } else {
        0.5 + 2.0 * (t - 1.0) - 0.5 * (t * t - 1.0)
    };
    periods + within
}

#[cfg(test)]
mod tests;
