//! A scene built in code, without a RON file: a checkered disk around the hole under a
//! latitude/longitude sky, seen from 15 r_s. Every constructor checks its rules, so a
//! broken value is refused with the field and the rule, as a file's would be.
//!
//!     cargo run --release --example scene_in_code

use lensing::glam::{DVec3, Vec3};
use lensing::{
    Camera, Checker, Disk, DiskShading, Horizon, LatLongGrid, Sampling, Scene, Settings, Sky,
    SkyKind, TracerCache, TracerMode, View, render,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let checker = Checker {
        rings: 6,
        sectors: 24,
        top: [Vec3::new(1.0, 0.9, 0.7), Vec3::new(0.6, 0.2, 0.1)],
        bottom: [Vec3::new(0.3, 0.9, 0.4), Vec3::new(0.1, 0.3, 0.1)],
    };
    let disk = Disk::new(3.0, 12.0, 1.0, DiskShading::Checker(checker))?;
    let grid = LatLongGrid::new(15.0, 1.0, Vec3::splat(0.05), Vec3::splat(0.6))?;
    let scene = Scene::new(Sky::new(SkyKind::Grid(grid))?)
        .with_horizon(Some(Horizon::Black))
        .with_disk(Some(disk));
    let camera = Camera::look_at(DVec3::new(0.0, 1.5, -15.0), DVec3::ZERO, DVec3::Y, 50.0)?;
    let view = View::new(camera, scene, 1.0)?;
    let settings = Settings::new(200, 150, Sampling::Grid(1), false)?;
    let cache = TracerCache::new(TracerMode::Auto, lensing::Integrator::default());
    let (film, stats) = render(&view, &view.tracer(&cache, &settings), &settings);
    let dark = film
        .beauty
        .iter()
        .filter(|b| b.rgb.max_element() < 1e-3)
        .count();
    println!(
        "{} rays; {:.1}% of the image is the black shadow",
        stats.rays,
        100.0 * dark as f64 / film.beauty.len() as f64
    );
    // A disk whose inner edge lies beyond its outer one is refused, naming the field.
    let broken = Disk::new(12.0, 3.0, 1.0, DiskShading::Solid(Vec3::ONE));
    println!("refused: {}", broken.unwrap_err());
    Ok(())
}
