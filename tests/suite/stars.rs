//! Stars through the lens: the total flux of each image of an isolated star, rendered at one
//! sample per pixel, against the catalogue flux times the exact magnification of a point
//! source from the lens equation (the orbit's closed form in elliptic integrals), for stars
//! around the Einstein ring, where the lens map folds.

use std::sync::Arc;

use glam::{DVec3, Vec3};
use lensing::internals::camera::Camera;
use lensing::internals::color::blackbody::blackbody_xyz;
use lensing::internals::color::srgb::luminance;
use lensing::internals::render::{Sampling, Settings, View, render};
use lensing::internals::scene::Scene;
use lensing::internals::scene::horizon::Horizon;
use lensing::internals::scene::sky::cube_map::CubeMap;
use lensing::internals::scene::sky::{Sky, SkyKind, Starfield};
use lensing::internals::scene::stars::{Catalogue, CatalogueStar, StarIndex, temperature_from_b_v};
use lensing::internals::spacetime::exact::shadow_angular_radius;
use lensing::internals::tracer::{Integrator, TracerCache, TracerMode};

use crate::common::orbit::{escape_angle, launch_angle_for, magnification};

/// Radiance × steradian of a magnitude-0 star at brightness 1 (FORMAT.md: 10⁻⁵).
const MAGNITUDE_ZERO_FLUX: f64 = 1e-5;

/// The colour index of the test star (about 6000 K).
const STAR_B_V: f32 = 0.6;

/// A black sky with one white magnitude-0 star towards the scene direction `s`.
fn one_star(s: DVec3) -> Scene {
    // The sky frame is the ICRS frame with (x, y, z) = (x_eq, z_eq, -y_eq).
    let icrs = DVec3::new(s.x, -s.z, s.y);
    let star = CatalogueStar {
        right_ascension: icrs.y.atan2(icrs.x),
        declination: icrs.z.asin(),
        magnitude: 0.0,
        b_v: STAR_B_V,
    };
    let index = StarIndex::build(&Catalogue::from_stars(vec![star]), 10.0, |_| Vec3::ONE);
    let glow = Arc::new(CubeMap::from_fn(|_| Vec3::ZERO));
    let stars = Starfield::of_index(Arc::new(index), 1.0, 0.0, glow).unwrap();
    Scene::new(Sky::new(SkyKind::Stars(stars)).unwrap()).with_horizon(Some(Horizon::Black))
}

/// The solid angle of pixel (x, y) of a pinhole camera: scale² / (1 + h² + v²)^(3/2), with
/// (h, v) its centre on the image plane at distance 1 and `scale` a pixel's side there.
fn pixel_solid_angle(camera: &Camera, x: u32, y: u32, size: u32) -> f64 {
    let scale = 2.0 * camera.tan_half_fov() / f64::from(size);
    let h = (f64::from(x) + 0.5 - 0.5 * f64::from(size)) * scale;
    let v = (0.5 * f64::from(size) - f64::from(y) - 0.5) * scale;
    scale * scale / (1.0 + h * h + v * v).powf(1.5)
}

#[test]
fn each_image_of_a_star_carries_its_exact_magnification_across_the_einstein_ring() {
    check_star_images(DVec3::ZERO, false);
}

#[test]
fn a_moving_cameras_star_images_carry_the_static_magnification_over_d_squared() {
    // Moving towards the hole and sideways: the images crowd forward, each by its own D, and
    // with the sky not shifted the flux of an image is F·μ/D² (the pixel's solid angle
    // grows by D² from the camera's frame to the static observer's).
    check_star_images(DVec3::new(0.3, 0.0, 0.4), false);
}

#[test]
fn a_shifted_star_image_is_brighter_by_its_blackbody_luminance_ratio() {
    // The same, with the sky shifted: each image's light is seen shifted by
    // g = D/sqrt(1 − 1/r), so its luminance grows by Y(g·T)/Y(T) on top.
    check_star_images(DVec3::new(0.3, 0.0, 0.4), true);
}

/// Renders stars behind the hole for a camera at r = 20 moving at `velocity` and checks the
/// luminous flux of each image against F·μ(ψ)/D², μ the static magnification of the image
/// at launch angle ψ and D = γ (1 + v·n) the Doppler factor of its direction n in the
/// static observer's frame; with the sky `shifted`, times the ratio of Planck's luminances
/// Y(g·T)/Y(T) at the image's shift g = D/sqrt(1 − 1/r).
fn check_star_images(velocity: DVec3, shifted: bool) {
    let r0 = 20.0;
    let position = DVec3::new(0.0, 0.0, -r0);
    let size = 240;
    let camera = Camera::look_at(position, DVec3::ZERO, DVec3::Y, 56.0)
        .unwrap()
        .moving_at(velocity)
        .unwrap();
    let gamma = 1.0 / (1.0 - velocity.length_squared()).sqrt();
    let radial = position.normalize();
    let critical = std::f64::consts::PI - shadow_angular_radius(r0).unwrap();
    let cache = TracerCache::new(TracerMode::Table, Integrator::default());
    let settings = Settings::new(size, size, Sampling::Grid(1), false).unwrap();
    let (mut images, mut report) = (Vec::new(), Vec::new());
    // Stars behind the hole at angles β from the axis, from near the caustic (tiny β,
    // images hugging the Einstein ring) outwards, at several position angles.
    for (k, beta_degrees) in [0.15, 0.25, 0.4, 0.7, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 9.5]
        .iter()
        .enumerate()
    {
        let (beta, chi) = (f64::to_radians(*beta_degrees), 0.7 + 1.3 * k as f64);
        let across = DVec3::new(chi.cos(), chi.sin(), 0.0);
        let source = (-radial * beta.cos() + across * beta.sin()).normalize();
        let scene = one_star(source);
        let sky = scene.sky().clone().with_shift(shifted);
        let scene = scene.with_sky(sky);
        let view = View::new(camera, scene, 1.0).unwrap();
        let (film, _) = render(&view, &view.tracer(&cache, &settings), &settings);
        // The primary image lies on the source's side of the hole, the secondary opposite
        // (sides taken in the static observer's frame, which aberration keeps apart).
        let mut flux = [0.0_f64; 2];
        for y in 0..size {
            for x in 0..size {
                let (traced, _) = camera.ray(f64::from(x) + 0.5, f64::from(y) + 0.5, size, size);
                let side = usize::from(traced.dot(across) < 0.0);
                let radiance = f64::from(luminance(film.pixel(x, y).beauty.rgb));
                flux[side] += radiance * pixel_solid_angle(&camera, x, y, size);
            }
        }
        // The source's polar angle from the outward radial direction, reached going round
        // either way.
        let theta_source = radial.dot(source).acos();
        for (image, target) in [theta_source, std::f64::consts::TAU - theta_source]
            .into_iter()
            .enumerate()
        {
            let psi = launch_angle_for(r0, target, critical - 1e-9);
            assert!((escape_angle(r0, psi).unwrap() - target).abs() < 1e-7);
            let side = if image == 0 { across } else { -across };
            let direction = psi.cos() * radial + psi.sin() * side;
            let doppler = gamma * (1.0 + velocity.dot(direction));
            let shift = doppler / (1.0 - 1.0 / r0).sqrt();
            let brightening = if shifted {
                let own = f64::from(temperature_from_b_v(STAR_B_V));
                blackbody_xyz(own * shift).y / blackbody_xyz(own).y
            } else {
                1.0
            };
            let expected =
                MAGNITUDE_ZERO_FLUX * magnification(r0, psi) * brightening / (doppler * doppler);
            let ratio = flux[image] / expected;
            let mu = magnification(r0, psi);
            images.push((ratio, mu));
            report.push(format!(
                "β {beta_degrees}° image {image}: flux ratio {ratio:.4} (μ {mu:.3}, D {doppler:.3})"
            ));
        }
    }
    let within = |ratio: f64| (ratio - 1.0).abs() <= 0.02;
    let good = images.iter().filter(|(ratio, _)| within(*ratio)).count();
    assert!(
        good * 10 >= images.len() * 9,
        "{good} of {} images within 2%:\n{}",
        images.len(),
        report.join("\n")
    );
    // The images that make the case, strongly magnified next to the Einstein ring, are all
    // within 2%, and there are many of them.
    let folded: Vec<f64> = images
        .iter()
        .filter(|(_, mu)| *mu >= 5.0)
        .map(|(ratio, _)| *ratio)
        .collect();
    assert!(
        folded.len() >= 10 && folded.iter().all(|r| within(*r)),
        "{} images with μ ≥ 5, of flux ratios {folded:?}:\n{}",
        folded.len(),
        report.join("\n")
    );
}
