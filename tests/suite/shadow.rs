//! The shadow's size measured in rendered images against Synge's exact formula.

use std::sync::Arc;

use glam::{DVec3, Vec3};
use lensing::internals::camera::Camera;
use lensing::internals::render::{Sampling, Settings, View, render};
use lensing::internals::scene::Scene;
use lensing::internals::scene::grid::LatLongGrid;
use lensing::internals::scene::horizon::Horizon;
use lensing::internals::scene::sky::{Sky, SkyKind};
use lensing::internals::spacetime::exact::shadow_angular_radius;
use lensing::internals::tracer::table::RayTable;
use lensing::internals::tracer::{Integrator, Tracer};

/// A uniformly white sky (a grid whose lines and background are both white) around a black
/// horizon: by surface-brightness conservation the lensed sky stays uniformly white, so the
/// only dark pixels are the shadow.
fn white_sky_scene() -> Scene {
    let white = LatLongGrid::new(10.0, 1.0, Vec3::ONE, Vec3::ONE).unwrap();
    Scene::new(Sky::new(SkyKind::Grid(white)).unwrap()).with_horizon(Some(Horizon::Black))
}

/// Width in pixels of the dark chord along the central row of a `size`×`size` image of
/// vertical field `fov` (partially covered pixels count by their coverage). Only that row
/// is rendered, as an image one pixel tall whose field is one pixel of the square image's:
/// its pixels see what the central row's pixels see.
fn shadow_chord(r: f64, fov: f64, size: u32, gravity: f64, table: bool) -> f64 {
    let scene = white_sky_scene();
    let row_fov = 2.0
        * ((0.5 * fov).to_radians().tan() / f64::from(size))
            .atan()
            .to_degrees();
    let camera = Camera::look_at(DVec3::new(0.0, 0.0, -r), DVec3::ZERO, DVec3::Y, row_fov).unwrap();
    let view = View::new(camera, scene, gravity).unwrap();
    let tracer = if table {
        Tracer::Table(Arc::new(RayTable::build(r, gravity)))
    } else {
        Tracer::Integrate(Integrator::default())
    };
    let settings = Settings::new(size, 1, Sampling::Grid(2), false).unwrap();
    let (film, _) = render(&view, &tracer, &settings);
    (0..size)
        .map(|x| 1.0 - f64::from(film.pixel(x, 0).beauty.rgb.x))
        .sum()
}

#[test]
fn shadow_diameter_matches_synge_within_a_pixel() {
    // Odd sizes put the centre of the middle row exactly on the optical axis.
    for (r, fov) in [(2.0, 160.0_f64), (5.0, 70.0), (10.0, 35.0), (20.0, 18.0)] {
        let size = 201;
        let alpha = shadow_angular_radius(r).unwrap();
        let pixels_per_tan = 0.5 * f64::from(size) / (0.5 * fov).to_radians().tan();
        let expected = 2.0 * alpha.tan() * pixels_per_tan;
        for table in [false, true] {
            let measured = shadow_chord(r, fov, size, 1.0, table);
            assert!(
                (measured - expected).abs() < 1.0,
                "r = {r}, table {table}: shadow chord {measured:.2} px, Synge says {expected:.2} px"
            );
        }
    }
}

#[test]
fn flat_space_shows_the_horizon_ball_at_its_geometric_size() {
    let (r, fov, size) = (5.0, 40.0_f64, 201);
    let measured = shadow_chord(r, fov, size, 0.0, false);
    // A ball of radius 1 seen from distance r subtends sin α = 1/r.
    let alpha = (1.0 / r).asin();
    let expected = 2.0 * alpha.tan() * 0.5 * f64::from(size) / (0.5 * fov).to_radians().tan();
    assert!(
        (measured - expected).abs() < 1.0,
        "{measured} vs {expected}"
    );
}
