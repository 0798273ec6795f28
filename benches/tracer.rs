//! Per-ray costs of the tracer back-ends and the shading pieces, table build time, and a
//! whole 1920×1080 frame. Run with `cargo bench --bench tracer`.

use std::hint::black_box;
use std::sync::Arc;

use divan::Bencher;
use glam::{DVec3, Vec3};
use lensing::internals::benchmark::default_scene;
use lensing::internals::render::{View, render};
use lensing::internals::scene::footprint::Footprint;
use lensing::internals::scene::sky::cube_map::CubeMap;
use lensing::internals::scene::sky::{SkyKind, milky_way};
use lensing::internals::scene::stars::{Catalogue, StarIndex, equatorial_direction};
use lensing::internals::tracer::table::RayTable;
use lensing::internals::tracer::{Integrator, Scheme, Tracer, TracerMode};

fn main() {
    divan::main();
}

/// The default camera's position and 4096 local directions across its view.
fn default_rays() -> (DVec3, Vec<DVec3>) {
    let sequence = default_scene(64, 64, TracerMode::Table);
    let camera = *sequence.frame(0).views[0].camera();
    let rays = (0..4096)
        .map(|i| camera.local_direction(f64::from(i % 64) + 0.5, f64::from(i / 64) + 0.5, 64, 64))
        .collect();
    (camera.position(), rays)
}

/// Per-ray cost of the table back-end: rays traced one by one, and together as the renderer
/// traces them (in blocks whose stages the processor overlaps).
#[divan::bench(args = ["one by one", "together"], sample_count = 20)]
fn trace_table(bencher: Bencher, how: &str) {
    let (position, rays) = default_rays();
    let tracer = Tracer::Table(Arc::new(RayTable::build(position.length(), 1.0)));
    bencher.counter(rays.len()).bench(|| {
        if how == "together" {
            tracer.trace_each(position, &rays, 1.0, |path| {
                black_box(path);
            });
        } else {
            for &local in &rays {
                black_box(tracer.trace(position, local, 1.0));
            }
        }
    });
}

/// Per-ray cost of the integrating back-end at tolerances 1e-7 (the default), 1e-4 and 1e-3
/// (still some 500 times more accurate than the original tracer's fixed-step scheme).
#[divan::bench(args = [1e-7, 1e-4, 1e-3], sample_count = 5)]
fn trace_integrate(bencher: Bencher, tolerance: f64) {
    let (position, rays) = default_rays();
    let scheme = Scheme::DormandPrince { tolerance };
    let max_steps = Integrator::default().max_steps();
    let tracer = Tracer::Integrate(Integrator::new(scheme, max_steps).unwrap());
    bencher.counter(rays.len()).bench(|| {
        for &local in &rays {
            black_box(tracer.trace(position, local, 1.0));
        }
    });
}

#[divan::bench(sample_count = 10)]
fn build_table() -> RayTable {
    RayTable::build(20.0, 1.0)
}

/// Stars and Milky Way per sample, unshifted (shift 1) and shifted as the default camera at
/// r ≈ 20 sees them (1/sqrt(1 − 1/20)).
#[divan::bench(args = [1.0, 1.026], sample_count = 20)]
fn shade_sky_stars(bencher: Bencher, shift: f32) {
    let sequence = default_scene(64, 64, TracerMode::Table);
    let scene = sequence.frame(0).views.remove(0).scene().clone();
    let directions: Vec<Vec3> = (0..4096)
        .map(|i| Vec3::new((i as f32 * 0.37).sin(), (i as f32 * 0.11).cos(), 1.0).normalize())
        .collect();
    bencher.counter(directions.len()).bench(|| {
        for &d in &directions {
            let footprint = Footprint::isotropic(d, 1e-3);
            black_box(scene.sky().radiance(d, &footprint, shift));
        }
    });
}

/// The default scene's whole frame, and the same with parts of its sky switched off, to
/// show what each part costs.
#[divan::bench(args = ["stars", "stars without the Milky Way", "black sky"], sample_count = 5)]
fn frame_1920x1080_table(bencher: Bencher, sky: &str) {
    let sequence = default_scene(1920, 1080, TracerMode::Table);
    let view = sequence.frame(0).views.remove(0);
    let kind = match (view.scene().sky().kind(), sky) {
        (SkyKind::Stars(stars), "stars without the Milky Way") => {
            SkyKind::Stars(stars.with_milky_way(0.0).unwrap())
        }
        (_, "black sky") => SkyKind::Black,
        (kind, _) => kind.clone(),
    };
    let sky = view.scene().sky().with_kind(kind).unwrap();
    let scene = view.scene().clone().with_sky(sky);
    let view = View::new(*view.camera(), scene, view.gravity()).unwrap();
    let tracer = view.tracer(&sequence.tracer_cache(), sequence.settings());
    bencher.bench(|| black_box(render(&view, &tracer, sequence.settings())));
}
/// Sample radius of the star-index benchmarks (radians), about the renderer's.
const STAR_QUERY_RADIUS: f32 = 2e-3;

/// A 512×512 raster of directions across a 60° field centred on the Galactic centre, in
/// raster order, like a renderer's samples.
fn coherent_star_queries() -> Vec<Vec3> {
    let centre = equatorial_direction(266.4_f64.to_radians(), (-28.9_f64).to_radians());
    let right = DVec3::Z.cross(centre).normalize();
    let up = centre.cross(right);
    let half_width = 30.0_f64.to_radians().tan();
    (0..512 * 512)
        .map(|i| {
            let u = (f64::from(i % 512) + 0.5) / 256.0 - 1.0;
            let v = (f64::from(i / 512) + 0.5) / 256.0 - 1.0;
            (centre + (right * u + up * v) * half_width)
                .normalize()
                .as_vec3()
        })
        .collect()
}

/// 512² directions uniform over the sphere, from a fixed 64-bit LCG.
fn random_star_queries() -> Vec<Vec3> {
    let mut state = 0x5eed_u64;
    let mut uniform = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1_u64 << 53) as f64
    };
    (0..512 * 512)
        .map(|_| {
            let z = 2.0 * uniform() - 1.0;
            equatorial_direction(std::f64::consts::TAU * uniform(), f64::asin(z)).as_vec3()
        })
        .collect()
}

/// Per-query cost of the star index, by magnitude limit and query pattern.
#[divan::bench(consts = [8, 10], args = ["coherent", "random"], sample_count = 15)]
fn star_index_query<const LIMIT: i32>(bencher: Bencher, pattern: &str) {
    let index = StarIndex::build(Catalogue::embedded(), LIMIT as f32, Vec3::splat);
    let directions = match pattern {
        "coherent" => coherent_star_queries(),
        _ => random_star_queries(),
    };
    bencher.counter(directions.len()).bench(|| {
        let mut flux = 0.0;
        for &direction in &directions {
            // black_box: the renderer's radius varies per sample, so keep it from being hoisted.
            index.query(direction, black_box(STAR_QUERY_RADIUS), |star| {
                flux += star.flux;
            });
        }
        black_box(flux)
    });
}

/// Build time of the star index.
#[divan::bench(consts = [8, 10], sample_count = 15)]
fn star_index_build<const LIMIT: i32>() -> StarIndex {
    StarIndex::build(Catalogue::embedded(), LIMIT as f32, Vec3::splat)
}

/// A 1920×1080 image with a bright disk-like band and a dim background.
fn bloom_input() -> lensing::internals::render::bloom::Image {
    let (width, height) = (1920, 1080);
    let pixels = (0..width * height)
        .map(|i| {
            let (x, y) = ((i % width) as f32, (i / width) as f32);
            let band = (-((y - 540.0 - 0.1 * (x - 960.0)) / 40.0).powi(2)).exp();
            Vec3::new(20.0, 15.0, 10.0) * band + Vec3::splat(0.01)
        })
        .collect();
    lensing::internals::render::bloom::Image {
        width,
        height,
        pixels,
    }
}

#[divan::bench(sample_count = 10)]
fn bloom_1920x1080(bencher: Bencher) {
    let image = bloom_input();
    let bloom = lensing::internals::render::bloom::Bloom::new(0.1, 0.05).unwrap();
    bencher.bench(|| black_box(bloom.apply(&image)));
}

#[divan::bench(sample_count = 10)]
fn tone_map_srgb8_1920x1080(bencher: Bencher) {
    use lensing::internals::color::tone::{ToneMap, ToneTransform};
    use lensing::internals::encode::png::beauty_srgb8;
    use lensing::internals::render::{Beauty, Film};
    let image = bloom_input();
    let film = Film {
        width: image.width as u32,
        height: image.height as u32,
        beauty: image
            .pixels
            .iter()
            .map(|&rgb| Beauty { rgb, alpha: 1.0 })
            .collect(),
        passes: Vec::new(),
    };
    let transform = ToneTransform {
        scale: 0.5,
        saturation: 1.2,
        tone_map: ToneMap::Filmic,
    };
    bencher.bench(|| black_box(beauty_srgb8(&film, &transform)));
}

/// The Milky Way's cube map, looked up along a raster of directions as the renderer does.
#[divan::bench(sample_count = 20)]
fn milky_way_cube_map(bencher: Bencher) {
    let map = CubeMap::from_fn(milky_way::glow);
    let directions = coherent_star_queries();
    bencher.counter(directions.len()).bench(|| {
        for &d in &directions {
            black_box(map.sample(d));
        }
    });
}
