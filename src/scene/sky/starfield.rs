//! The real star sky: Hipparcos stars rendered as point sources through the lens map, plus
//! the Milky Way glow.
//!
//! A star of flux F seen through a pixel whose footprint on the sky has Jacobian J (radians
//! of sky per pixel) contributes radiance F · K(J⁻¹ Δθ) / |det J|, where Δθ is the star's
//! offset from the sample's direction and K a pixel reconstruction kernel. This is the exact
//! image of a point source: its magnification μ = Ω_pixel / |det J| is built in, so stars
//! brighten along the Einstein ring and stay points instead of smearing into texture blobs.
//! K is the separable quadratic B-spline, whose integer shifts sum to one: a star's summed
//! flux in the image does not depend on where it falls between pixel centres, so moving
//! stars do not twinkle.
//!
//! Near a fold of the lens map (an Einstein ring) J changes too fast across the kernel for
//! that: its tangential part passes through zero. There the footprint carries the lens map
//! itself ([`LensFrame`]), and each of the star's images on either sheet of the fold is put
//! where the lens map puts it (exactly in azimuth about the lens axis, to first order in the
//! end angle Θ) with the magnification of the image itself, μ = sin ψ / (|sin θ★| Θ'), θ★ the
//! star's angle from the axis: F·μ·K(q)/Ω_pixel, which stays finite across the fold and
//! sums to F·μ over the image.

use std::sync::{Arc, Mutex, PoisonError};

use glam::{Vec2, Vec3};

use super::cube_map::CubeMap;
use crate::approx::atan2;
use crate::color::blackbody::blackbody_table;
use crate::rules::{Checked, in_range};
use crate::scene::footprint::{Footprint, LensFrame};
use crate::scene::stars::{IndexedStar, StarIndex};

/// Half-width of the reconstruction kernel's square support, in pixels.
const KERNEL_RADIUS: f32 = 1.5;
/// Largest sky cone searched per sample (radians), bounding the cost where the footprint
/// explodes (next to the shadow, where a pixel sees much of the sky).
const MAX_SEARCH_RADIUS: f32 = 0.1;
/// Flux (radiance × steradian) of a magnitude-0 star at `brightness` 1.
pub(super) const MAGNITUDE_ZERO_FLUX: f32 = 1e-5;

/// The star sky. Directions here are in the sky frame: the ICRS equatorial frame mapped to
/// (x, y, z) = (x_eq, z_eq, -y_eq), so the celestial north pole is +y.
#[derive(Clone, Debug)]
pub struct Starfield {
    index: Arc<StarIndex>,
    brightness: f32,
    milky_way: f32,
    glow: Arc<CubeMap>,
}

/// The faintest stars of the embedded catalogue.
pub(super) const CATALOGUE_MAGNITUDE_LIMIT: f32 = 10.0;

/// Largest star brightness and Milky Way radiance.
const MAX_BRIGHTNESS: f64 = 1e6;

/// The rules of a star sky's brightness and Milky Way radiance.
fn check_brightness(brightness: f32, milky_way: f32) -> Checked<()> {
    in_range(f64::from(brightness), (0.0, MAX_BRIGHTNESS), "brightness")?;
    in_range(f64::from(milky_way), (0.0, MAX_BRIGHTNESS), "milky_way")
}

/// The stars of the embedded catalogue brighter than `magnitude_limit`, indexed with the
/// blackbody colour of each star's temperature (as the format's star sky has them). Each
/// limit's index is made once per process, on first use, and kept and shared after that:
/// a program that loads many files, or the same one again, builds each part of it once
/// (a part when a query first needs it, see [`StarIndex`]).
pub fn catalogue_index(magnitude_limit: f32) -> Arc<StarIndex> {
    static INDEXES: Mutex<Vec<(u32, Arc<StarIndex>)>> = Mutex::new(Vec::new());
    let mut indexes = INDEXES.lock().unwrap_or_else(PoisonError::into_inner);
    let key = magnitude_limit.to_bits();
    if let Some((_, index)) = indexes.iter().find(|(limit, _)| *limit == key) {
        return Arc::clone(index);
    }
    let index = Arc::new(StarIndex::embedded(magnitude_limit, |t| {
        blackbody_table().colour(f64::from(t))
    }));
    indexes.push((key, Arc::clone(&index)));
    index
}

/// Sky frame → ICRS.
fn to_icrs(d: Vec3) -> Vec3 {
    Vec3::new(d.x, -d.z, d.y)
}

/// The quadratic B-spline: 3/4 - t² for |t| ≤ 1/2, (3/2 - |t|)²/2 for |t| ≤ 3/2, else 0.
/// Written as the sum of truncated powers (3/2 - |t|)₊²/2 - 3(1/2 - |t|)₊²/2, without
/// branches: which piece a star's offset falls in is unpredictable from one to the next.
fn quadratic_b_spline(t: f32) -> f32 {
    let t = t.abs();
    let (outer, inner) = ((1.5 - t).max(0.0), (0.5 - t).max(0.0));
    0.5 * outer * outer - 1.5 * inner * inner
}

/// The reconstruction kernel K(q) = B(q_x)·B(q_y), with q in pixels.
fn kernel(q: Vec2) -> f32 {
    quadratic_b_spline(q.x) * quadratic_b_spline(q.y)
}

impl Starfield {
    /// The real sky: the embedded catalogue's stars down to `magnitude_limit` (from -2 to
    /// 10, the embedded catalogue's faintest) at `brightness`, and the Milky Way glow at peak
    /// radiance `milky_way`. See [`Starfield::of_index`] for the rules of the two.
    pub fn new(brightness: f32, milky_way: f32, magnitude_limit: f32) -> Checked<Starfield> {
        let limits = (-2.0, f64::from(CATALOGUE_MAGNITUDE_LIMIT));
        check_brightness(brightness, milky_way)?;
        in_range(f64::from(magnitude_limit), limits, "magnitude_limit")?;
        let (index, glow) = (
            catalogue_index(magnitude_limit),
            super::milky_way::glow_map(),
        );
        Starfield::of_index(index, brightness, milky_way, glow)
    }

    /// A sky of the stars of `index` (in the ICRS frame), whose flux is multiplied by
    /// `brightness` (a magnitude-m star has flux brightness · 10^(-0.4 m) · 1e-5), and of the
    /// glow `glow` (tabulated in the ICRS frame at peak radiance 1) at peak radiance
    /// `milky_way` (0 switches it off). Both from 0 to 1e6.
    pub fn of_index(
        index: Arc<StarIndex>,
        brightness: f32,
        milky_way: f32,
        glow: Arc<CubeMap>,
    ) -> Checked<Starfield> {
        check_brightness(brightness, milky_way)?;
        Ok(Starfield {
            index,
            brightness,
            milky_way,
            glow,
        })
    }

    /// The same sky with the Milky Way glow at peak radiance `milky_way`, under the same
    /// rules.
    pub fn with_milky_way(&self, milky_way: f32) -> Checked<Starfield> {
        let glow = Arc::clone(&self.glow);
        Starfield::of_index(Arc::clone(&self.index), self.brightness, milky_way, glow)
    }

    /// The stars, indexed in the ICRS frame.
    pub fn index(&self) -> &StarIndex {
        &self.index
    }

    /// The stars' flux multiplier.
    pub fn brightness(&self) -> f32 {
        self.brightness
    }

    /// Peak radiance of the Milky Way glow.
    pub fn milky_way(&self) -> f32 {
        self.milky_way
    }

    /// Radiance towards the sky-frame direction `d` over the pixel footprint, its light
    /// shifted by `shift` (see [`crate::scene::sky::Sky::radiance`]).
    pub fn radiance(&self, d: Vec3, footprint: &Footprint, shift: f32) -> Vec3 {
        self.background(d, shift) + self.point_stars(d, footprint, shift)
    }

    /// The Milky Way glow towards the sky-frame direction `d`, shifted by `shift`: its
    /// bolometric intensity scales as shift⁴, its colour is kept.
    pub fn background(&self, d: Vec3, shift: f32) -> Vec3 {
        if self.milky_way > 0.0 {
            self.glow.sample(to_icrs(d)) * (self.milky_way * super::bolometric(shift))
        } else {
            Vec3::ZERO
        }
    }

    /// The light of the point stars towards the sky-frame direction `d` over the pixel
    /// footprint, shifted by `shift`.
    pub fn point_stars(&self, d: Vec3, footprint: &Footprint, shift: f32) -> Vec3 {
        let icrs = to_icrs(d);
        let shifted = StarShift(shift);
        match &footprint.lens {
            Some(lens) => self.stars_through(icrs, footprint, lens, shifted),
            None => self.stars(icrs, to_icrs(footprint.dx), to_icrs(footprint.dy), shifted),
        }
    }

    /// The images of the stars near `d` (ICRS) that fall on the sample's pixel, each placed
    /// and weighted by the lens map `lens` (in the sky frame).
    fn stars_through(
        &self,
        d: Vec3,
        footprint: &Footprint,
        lens: &LensFrame,
        shift: StarShift,
    ) -> Vec3 {
        let radial = to_icrs(lens.radial);
        let across = to_icrs(lens.across);
        let normal = radial.cross(across);
        let reach = std::f32::consts::SQRT_2 * KERNEL_RADIUS * footprint.extent();
        let [[p00, p01], [p10, p11]] = lens.pixels_per_radian;
        let per_pixel_area = (p00 * p11 - p01 * p10).abs();
        let tau = std::f32::consts::TAU;
        let wrap = |angle: f32| angle - tau * (angle / tau).round();
        let (sin_launch, cos_launch) = lens.launch_angle.sin_cos();
        let mut sum = Vec3::ZERO;
        self.index.query(d, reach.min(MAX_SEARCH_RADIUS), |star| {
            let s = star.direction;
            let (along, sideways) = (s.dot(across), s.dot(normal));
            // sin θ★ and θ★ of the star's angle from the axis, and its azimuth about it.
            let sin_polar = (along * along + sideways * sideways).sqrt();
            let polar = atan2(sin_polar, s.dot(radial));
            let azimuth = atan2(sideways, along);
            // In the sample's plane the star is at Θ = θ★ on the launch side, or 2π − θ★
            // on the far side with the plane turned half a turn further.
            for (theta, turn) in [
                (polar, azimuth),
                (tau - polar, wrap(azimuth - std::f32::consts::PI)),
            ] {
                let launch = wrap(theta - lens.end_angle) / lens.stretch;
                let out = sin_launch * turn;
                let q = Vec2::new(p00 * launch + p01 * out, p10 * launch + p11 * out);
                let weight = kernel(q);
                if weight > 0.0 {
                    // sin(ψ + δψ), δψ within the kernel's reach: to first order.
                    let sin_psi = sin_launch + cos_launch * launch;
                    let magnification = sin_psi.abs() / (sin_polar.max(1e-6) * lens.stretch.abs());
                    sum += shift.colour(star) * (star.flux * weight * magnification);
                }
            }
        });
        sum * (self.brightness * MAGNITUDE_ZERO_FLUX * per_pixel_area)
    }

    /// The point-source sum over stars near `d` (ICRS), with `dx`, `dy` the footprint.
    fn stars(&self, d: Vec3, dx: Vec3, dy: Vec3, shift: StarShift) -> Vec3 {
        let (e1, e2) = d.any_orthonormal_pair();
        // J = [[a, b], [c, e]]: sky offsets (along e1, e2) per pixel step (across, down), in
        // f64: vectorised f32 code here ran into subnormal numbers in spare SIMD lanes.
        let (f1, f2) = (e1.as_dvec3(), e2.as_dvec3());
        let (dx, dy) = (dx.as_dvec3(), dy.as_dvec3());
        let (a, b, c, e) = (f1.dot(dx), f1.dot(dy), f2.dot(dx), f2.dot(dy));
        let dot = |u: Vec3, v: Vec3| f64::from(u.dot(v));
        let largest_squared = largest_squared_singular_value(a, b, c, e);
        if largest_squared.is_nan() || largest_squared <= 0.0 {
            return Vec3::ZERO;
        }
        // Bound the magnification where J is (numerically) singular.
        let det = (a * e - b * c).abs().max(1e-4 * largest_squared);
        let inverse_det = 1.0 / det;
        let reach = std::f64::consts::SQRT_2 * f64::from(KERNEL_RADIUS) * largest_squared.sqrt();
        let radius = (reach as f32).min(MAX_SEARCH_RADIUS);
        let mut sum = Vec3::ZERO;
        self.index.query(d, radius, |star| {
            let (u, v) = (dot(e1, star.direction), dot(e2, star.direction));
            // q = J⁻¹ (u, v), in pixels.
            let q = Vec2::new(
                ((e * u - b * v) * inverse_det) as f32,
                ((a * v - c * u) * inverse_det) as f32,
            );
            let weight = kernel(q);
            if weight > 0.0 {
                sum += shift.colour(star) * (star.flux * weight);
            }
        });
        sum * (self.brightness * MAGNITUDE_ZERO_FLUX * inverse_det as f32)
    }
}

/// How a star's light is seen shifted by a factor g (E_seen/E_sent): a blackbody at T is
/// seen as a blackbody at g·T (I_ν/ν³ is invariant along the ray), so its colour is the
/// blackbody colour of g·T and its brightness grows by Y(g·T)/Y(T), the ratio of the two
/// blackbodies' luminances (bolometrically that would be g⁴).
#[derive(Clone, Copy)]
struct StarShift(f32);

impl StarShift {
    /// The colour times relative brightness of `star`'s light, seen shifted. (ln g is
    /// taken here, per star seen, rather than per sample: most samples see no star.)
    #[inline]
    fn colour(self, star: &IndexedStar) -> Vec3 {
        if self.0 == 1.0 {
            return star.colour;
        }
        let table = blackbody_table();
        let own = f64::from(star.ln_temperature);
        let seen = own + f64::from(self.0.ln());
        let brightening = (table.ln_luminance_of_ln(seen) - table.ln_luminance_of_ln(own)).exp();
        table.colour_of_ln(seen) * brightening as f32
    }
}

/// The square of the largest singular value of the 2×2 matrix [[a, b], [c, e]]: the
/// largest eigenvalue of JᵀJ.
fn largest_squared_singular_value(a: f64, b: f64, c: f64, e: f64) -> f64 {
    let (p, q) = (a * a + c * c, b * b + e * e);
    let r = a * b + c * e;
    let half_trace = 0.5 * (p + q);
    let spread = (0.25 * (p - q) * (p - q) + r * r).sqrt();
    half_trace + spread
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::stars::Catalogue;

    #[test]
    fn each_limits_catalogue_index_is_built_once_and_holds_the_stars_below_it() {
        let (first, again) = (catalogue_index(7.25), catalogue_index(7.25));
        assert!(Arc::ptr_eq(&first, &again), "built twice");
        let fainter = catalogue_index(7.5);
        assert!(!Arc::ptr_eq(&first, &fainter));
        let below = |limit: f32| {
            Catalogue::embedded()
                .stars()
                .iter()
                .filter(|star| star.magnitude < limit)
                .count()
        };
        assert_eq!(first.len(), below(7.25));
        assert_eq!(fainter.len(), below(7.5));
        assert!(fainter.len() > first.len());
    }

    #[test]
    fn the_b_spline_has_its_pieces() {
        for i in -200..=200 {
            let t = i as f32 * 0.01;
            let a = t.abs();
            let piece = if a <= 0.5 {
                0.75 - a * a
            } else if a < 1.5 {
                0.5 * (1.5 - a) * (1.5 - a)
            } else {
                0.0
            };
            assert!((quadratic_b_spline(t) - piece).abs() < 1e-6, "{t}");
        }
    }

    #[test]
    fn kernel_integrates_to_one_and_its_integer_shifts_sum_to_one() {
        let (n, h) = (300, 2.0 * KERNEL_RADIUS / 300.0);
        let mut integral = 0.0;
        for i in 0..n {
            for j in 0..n {
                let x = -KERNEL_RADIUS + (i as f32 + 0.5) * h;
                let y = -KERNEL_RADIUS + (j as f32 + 0.5) * h;
                integral += kernel(Vec2::new(x, y)) * h * h;
            }
        }
        assert!((integral - 1.0).abs() < 1e-3, "{integral}");
        for offset in [Vec2::ZERO, Vec2::new(0.3, -0.45), Vec2::new(0.5, 0.5)] {
            let mut sum = 0.0;
            for i in -3..=3 {
                for j in -3..=3 {
                    sum += kernel(Vec2::new(i as f32, j as f32) - offset);
                }
            }
            assert!((sum - 1.0).abs() < 1e-6, "{sum}");
        }
    }

    #[test]
    fn singular_values_of_diagonal_and_rotated_matrices() {
        assert!((largest_squared_singular_value(3.0, 0.0, 0.0, -2.0) - 9.0).abs() < 1e-6);
        // A rotation by 30° times diag(2, 0.5): the largest singular value stays 2.
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let value = largest_squared_singular_value(2.0 * c, -0.5 * s, 2.0 * s, 0.5 * c);
        assert!((value - 4.0).abs() < 1e-5, "{value}");
    }

    /// The flux a star delivers to an image, summed over the pixels around it, is its flux
    /// times the magnification Ω_pixel/|det J|, whatever the footprint's shape.
    #[test]
    fn summed_star_flux_is_conserved_under_any_footprint() {
        let catalogue = Catalogue::embedded();
        let index = Arc::new(StarIndex::build(catalogue, 2.0, |_| Vec3::ONE));
        let sirius: IndexedStar = {
            let mut brightest = None::<IndexedStar>;
            index.query(Vec3::new(-0.19, 0.94, -0.29).normalize(), 0.1, |s| {
                if brightest.is_none_or(|b| s.flux > b.flux) {
                    brightest = Some(*s);
                }
            });
            brightest.expect("Sirius lies near RA 101°, Dec -17°")
        };
        let sky = Starfield {
            index,
            brightness: 1.0,
            milky_way: 0.0,
            glow: Arc::new(CubeMap::from_fn(|_| Vec3::ZERO)),
        };
        let (e1, e2) = sirius.direction.any_orthonormal_pair();
        for (dx, dy) in [(e1 * 1e-4, e2 * 1e-4), (e1 * 3e-4 + e2 * 1e-4, e2 * 0.5e-4)] {
            let mut total = 0.0;
            for i in -4..=4 {
                for j in -4..=4 {
                    let (x, y) = (i as f32 + 0.3, j as f32 - 0.4);
                    let d = (sirius.direction + dx * x + dy * y).normalize();
                    total += sky.stars(d, dx, dy, StarShift(1.0)).x;
                }
            }
            // Σ radiance over pixels × |det J| (sky solid angle per pixel) = flux.
            let det = (dx.dot(e1) * dy.dot(e2) - dx.dot(e2) * dy.dot(e1)).abs();
            let flux = total * det / MAGNITUDE_ZERO_FLUX;
            assert!(
                (flux - sirius.flux).abs() < 0.02 * sirius.flux,
                "{flux} vs {}",
                sirius.flux
            );
        }
    }

    #[test]
    fn a_shifted_star_is_seen_as_the_blackbody_of_its_shifted_temperature() {
        use crate::color::blackbody::{blackbody_colour, blackbody_xyz};
        use crate::color::srgb::luminance;
        let own = 5000.0;
        let star = IndexedStar {
            direction: Vec3::Z,
            flux: 1.0,
            colour: blackbody_table().colour(own),
            ln_temperature: (own as f32).ln(),
        };
        assert_eq!(StarShift(1.0).colour(&star), star.colour);
        for g in [0.5, 0.8, 1.3, 2.5] {
            let seen = StarShift(g).colour(&star);
            // Brighter by the ratio of the blackbodies' luminances, from Planck's law.
            let ratio = blackbody_xyz(own * f64::from(g)).y / blackbody_xyz(own).y;
            let brightness = f64::from(luminance(seen));
            assert!(
                (brightness / ratio - 1.0).abs() < 2e-3,
                "g {g}: {brightness} vs {ratio}"
            );
            // Coloured as the blackbody at g·T.
            let colour = blackbody_colour(own * f64::from(g)).as_vec3();
            let unit = seen / luminance(seen);
            assert!(
                (unit - colour).abs().max_element() < 3e-3,
                "g {g}: {unit} vs {colour}"
            );
        }
    }

    #[test]
    fn the_milky_way_keeps_its_colour_and_brightens_as_the_fourth_power_of_the_shift() {
        let sky = Starfield {
            index: Arc::new(StarIndex::build(
                &Catalogue::from_stars(Vec::new()),
                2.0,
                |_| Vec3::ONE,
            )),
            brightness: 1.0,
            milky_way: 0.5,
            glow: Arc::new(CubeMap::from_fn(|_| Vec3::new(0.2, 0.3, 0.4))),
        };
        let unshifted = sky.background(Vec3::X, 1.0);
        assert!((unshifted - Vec3::new(0.1, 0.15, 0.2)).length() < 1e-6);
        let shifted = sky.background(Vec3::X, 1.5);
        assert!((shifted - unshifted * 5.0625).length() < 1e-5, "{shifted}");
    }
}
