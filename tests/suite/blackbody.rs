//! The physical disk end to end: the shift g of every rendered disk pixel against the exact
//! formula for emitters on circular orbits, with the photon's λ = L_y/E taken at the camera (where it starts,
//! from the pixel's direction alone, independently of the traced path); the observed
//! temperature against an independent Novikov–Thorne profile; EXR passes linear and
//! unclipped while 8-bit outputs go through the filmic curve; the side-by-side comparison.

use glam::DVec3;
use lensing::internals::color::tone::{ToneMap, ToneTransform};
use lensing::internals::encode::png::beauty_srgb8;
use lensing::internals::sequence::report::SequenceReport;
use lensing::internals::sequence::{Overrides, Sequence};

use crate::common::exr::expected_exr_json;
use crate::common::harness::{Scratch, lensing, load, render_view};
use crate::common::oracle::run_oracle;

/// 1 + z of light from a circular orbit at `r` with λ = L_y/E, for a static observer at
/// `r_obs`: u^t (1 - Ω λ) sqrt(1 - 1/r_obs).
pub(crate) fn one_plus_z(r: f64, lambda: f64, r_obs: f64) -> f64 {
    let omega = 1.0 / (2.0 * r.powi(3)).sqrt();
    let u_t = 1.0 / (1.0 - 1.5 / r).sqrt();
    u_t * (1.0 - omega * lambda) * (1.0 - 1.0 / r_obs).sqrt()
}

/// λ = L_y/E of the light a static camera at `position` receives from local direction
/// `local` (unit, in the camera's frame, whose axes are the Cartesian ones): the light
/// travels along -`local` with local momentum E/sqrt(1 - 1/r), so L/E = position × (-local)
/// / sqrt(1 - 1/r).
pub(crate) fn lambda_at_camera(position: DVec3, local: DVec3) -> f64 {
    let r = position.length();
    position.cross(-local).y / (1.0 - 1.0 / r).sqrt()
}

/// Novikov–Thorne T(r)/T_peak from Page & Thorne's flux, written out here on its own.
fn novikov_thorne_relative_temperature(r: f64) -> f64 {
    let flux = |x: f64| {
        let (a, b, c) = (3f64.sqrt(), 6f64.sqrt(), x.sqrt());
        let torque = c - b + 0.5 * a * ((c + a) * (b - a) / ((c - a) * (b + a))).ln();
        torque / ((x - 3.0) * x.powf(2.5))
    };
    (flux(2.0 * r) / flux(9.550928)).powf(0.25)
}

const EDGE_ON: &str = "(
    tracer: TRACER,
    resolution: (120, 40),
    camera: (position: Spherical(r: 30.0, polar: 85.0, azimuth: 270.0), fov: 28.0),
    scene: (sky: Black, disk: (inner: 3.0, outer: 12.0,
        shading: Blackbody(temperature: NovikovThorne(peak: 8000.0)))),
    outputs: [Exr(path: \"x.exr\")],
)";

#[test]
fn every_disk_pixel_is_shifted_by_the_exact_formula_and_the_approaching_side_is_blue() {
    for tracer in ["Table", "Integrate"] {
        edge_on_shifts(&EDGE_ON.replace("TRACER", tracer));
    }
}

fn edge_on_shifts(ron: &str) {
    let sequence = load(ron);
    let camera = *sequence.frame(0).views[0].camera();
    let film = render_view(&sequence, 0);
    let (width, height) = (film.width, film.height);
    let r_obs = camera.position().length();
    let (mut checked, mut max_approaching, mut max_receding) = (0, 0.0_f64, 0.0_f64);
    for y in 0..height {
        for x in 0..width {
            let data = film.pixel(x, y).passes.data;
            if data.disk_order != 1.0 {
                continue;
            }
            let local =
                camera.local_direction(f64::from(x) + 0.5, f64::from(y) + 0.5, width, height);
            let lambda = lambda_at_camera(camera.position(), local);
            let r = f64::from(data.disk_radius);
            let g = 1.0 / one_plus_z(r, lambda, r_obs);
            let seen = f64::from(data.disk_redshift);
            assert!((seen - g).abs() < 2e-5 * g, "({x}, {y}): g {seen} vs {g}");
            let temperature = g * 8000.0 * novikov_thorne_relative_temperature(r);
            let seen_t = f64::from(data.disk_temperature);
            assert!((seen_t - temperature).abs() < 1e-3 * temperature.max(1.0));
            if lambda > 0.0 {
                max_approaching = max_approaching.max(g);
            } else {
                max_receding = max_receding.max(g);
            }
            checked += 1;
        }
    }
    assert!(checked > 300, "only {checked} disk pixels");
    // Light from the side turning towards the camera arrives blueshifted, from the other
    // side always redshifted (1 - Ωλ > 1 there).
    assert!(max_approaching > 1.15, "{max_approaching}");
    assert!(max_receding < 1.0, "{max_receding}");
    // Seen from +z, the disk's near side moves towards the camera on the image's left.
    let mean_g = |columns: std::ops::Range<u32>| {
        let values: Vec<f32> = columns
            .flat_map(|x| (0..height).map(move |y| (x, y)))
            .map(|(x, y)| film.pixel(x, y).passes.data)
            .filter(|d| d.disk_order == 1.0)
            .map(|d| d.disk_redshift)
            .collect();
        values.iter().sum::<f32>() / values.len() as f32
    };
    assert!(mean_g(0..width / 3) > 1.0 && mean_g(2 * width / 3..width) < 0.9);
}

#[test]
fn the_isco_seen_face_on_from_far_away_has_one_plus_z_of_root_two() {
    let sequence = load(
        "(resolution: (64, 64),
          camera: (position: (0.0, 2000.0, 0.0), up: (0.0, 0.0, 1.0), fov: 0.2),
          scene: (sky: Black, disk: (inner: 3.0, outer: 3.4, shading: Blackbody())),
          outputs: [Exr(path: \"x.exr\")])",
    );
    let film = render_view(&sequence, 0);
    let r_obs = 2000.0_f64;
    let mut innermost = (f64::INFINITY, 0.0);
    for p in film.pixels().filter(|p| p.passes.data.disk_order == 1.0) {
        let r = f64::from(p.passes.data.disk_radius);
        let z = 1.0 / f64::from(p.passes.data.disk_redshift);
        // λ = 0 for every ray of a camera on the axis: 1 + z = sqrt(1 - 1/r_obs)/sqrt(1 - 3/2r).
        let expected = (1.0 - 1.0 / r_obs).sqrt() / (1.0 - 1.5 / r).sqrt();
        assert!(
            (z - expected).abs() < 1e-5,
            "r {r}: 1 + z = {z} vs {expected}"
        );
        if r < innermost.0 {
            innermost = (r, z);
        }
    }
    assert!(innermost.0 < 3.01, "{innermost:?}");
    assert!((innermost.1 - 2f64.sqrt()).abs() < 3e-3, "{innermost:?}");
}

/// Writes `ron` as `scene.ron` in `dir`, renders it with `lensing render` there, and loads it.
fn render_file(dir: &Scratch, ron: &str) -> Sequence {
    let file = dir.write("scene.ron", ron);
    lensing(["render", "scene.ron"]).dir(dir.path()).ok();
    Sequence::load(&file, &Overrides::default()).unwrap()
}

#[test]
fn exr_keeps_the_linear_unclipped_film_while_png_is_tone_mapped() {
    let dir = Scratch::new("exr");
    let ron = "(
        resolution: (40, 24),
        camera: (position: Spherical(r: 25.0, polar: 80.0, azimuth: 270.0), fov: 40.0),
        scene: (sky: Black, disk: (inner: 3.0, outer: 10.0,
            shading: Blackbody(temperature: PowerLaw(inner: 12000.0), brightness: 30.0))),
        display: (tone_map: Filmic, bloom: Off, auto_exposure: None, saturation: 1.0),
        outputs: [
            Exr(path: \"out/frame.exr\", precision: Float, passes: [Beauty, Disk]),
            Png(path: \"out/frame.png\"),
        ],
    )";
    let sequence = render_file(&dir, ron);
    let film = render_view(&sequence, 0);
    assert!(film.beauty.iter().any(|b| b.rgb.max_element() > 5.0));
    let names = [
        "A",
        "B",
        "G",
        "R",
        "disk.azimuth",
        "disk.order",
        "disk.radius",
        "disk.shift",
        "disk.temperature",
    ];
    let json = dir.join("expected.json");
    std::fs::write(&json, expected_exr_json(&film, &names, true)).unwrap();
    let exr = dir.join("out/frame.exr");
    let args = [exr.to_str().unwrap(), json.to_str().unwrap()];
    if let Some(out) = run_oracle("check_exr.py", &["numpy", "OpenEXR"], &args) {
        assert!(out.contains("ok"), "{out}");
    }

    // The PNG shows the film through the filmic curve (Narkowicz's fit, then the sRGB
    // curve), computed here on its own: not the clipped film.
    let png = image::open(dir.join("out/frame.png")).unwrap().to_rgb8();
    let expected: Vec<u8> = film
        .beauty
        .iter()
        .flat_map(|b| b.rgb.to_array())
        .map(|c| srgb8(filmic(f64::from(c))))
        .collect();
    let off_by_more_than_one = png
        .as_raw()
        .iter()
        .zip(&expected)
        .filter(|(a, b)| a.abs_diff(**b) > 1)
        .count();
    assert_eq!(off_by_more_than_one, 0);
    assert_ne!(
        png.as_raw(),
        &beauty_srgb8(&film, &ToneTransform::exposure(0.0))
    );
}

/// Narkowicz's ACES fit, clamped to [0, 1].
fn filmic(x: f64) -> f64 {
    (x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0)
}

/// The sRGB transfer curve (IEC 61966-2-1) to 8 bits.
fn srgb8(v: f64) -> u8 {
    let encoded = if v <= 0.0031308 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (encoded * 255.0).round() as u8
}

#[test]
fn a_comparison_shows_both_scenes_side_by_side_through_one_camera() {
    let dir = Scratch::new("compare");
    let ron = "(
        resolution: (32, 20),
        camera: (position: Spherical(r: 20.0, polar: 82.0, azimuth: 270.0), fov: 45.0),
        scene: (sky: Black, disk: (inner: 3.0, outer: 10.0,
            shading: Blackbody(temperature: PowerLaw(inner: 9000.0)))),
        compare: (sky: Black, disk: (inner: 3.0, outer: 10.0,
            shading: Blackbody(temperature: NovikovThorne(peak: 9000.0)))),
        display: (bloom: Off, auto_exposure: None, tone_map: Clip, saturation: 1.0),
        outputs: [Png(path: \"out/pair.png\")],
    )";
    let sequence = render_file(&dir, ron);
    let transform = ToneTransform::exposure(0.0);
    let left = beauty_srgb8(&render_view(&sequence, 0), &transform);
    let right = beauty_srgb8(&render_view(&sequence, 1), &transform);
    assert_ne!(left, right);
    // Side by side with a comparison's gutter between them: 2 pixels (a 40th of 20, at
    // least 2).
    let png = image::open(dir.join("out/pair.png")).unwrap().to_rgb8();
    assert_eq!(png.dimensions(), (66, 20));
    for y in 0..20 {
        let row = &png.as_raw()[y * 66 * 3..(y + 1) * 66 * 3];
        assert_eq!(
            &row[..32 * 3],
            &left[y * 32 * 3..(y + 1) * 32 * 3],
            "row {y}"
        );
        assert_eq!(
            &row[34 * 3..],
            &right[y * 32 * 3..(y + 1) * 32 * 3],
            "row {y}"
        );
    }
}

/// The share of a PNG's pixels with a channel at 255.
fn clipped_share(file: &std::path::Path) -> f64 {
    let image = image::open(file).unwrap().to_rgb8();
    let clipped = image.pixels().filter(|p| p.0.contains(&255)).count();
    clipped as f64 / f64::from(image.width() * image.height())
}

#[test]
fn a_blackbody_disk_without_display_settings_is_metered_and_filmic() {
    let dir = Scratch::new("blackbody-display");
    let scene = "resolution: (160, 90), camera: (position: (0.0, 1.5, -18.0)),
                 scene: (disk: (shading: Blackbody()))";
    let shot = |name: &str, display: &str| {
        let file = dir.write(
            &format!("{name}.ron"),
            format!("({scene}, {display} outputs: [Png(path: \"{name}.png\")])"),
        );
        let sequence = Sequence::load(&file, &Overrides::default()).unwrap();
        let look = SequenceReport::new(&sequence, None).unwrap().look;
        lensing(["render"]).arg(&file).dir(dir.path()).ok();
        (look, clipped_share(&dir.join(format!("{name}.png"))))
    };
    // FORMAT.md's defaults for a blackbody disk: metered at 99.5, saturation 1.5, filmic.
    let (default, default_clipped) = shot("default", "");
    assert_eq!(
        (default.auto_exposure, default.saturation, default.tone_map),
        (Some(99.5), 1.5, ToneMap::Filmic),
        "{default:?}"
    );
    // The cartoon display (fixed exposure, clipping) burns out the hot inner disk.
    let old = "display: (auto_exposure: None, tone_map: Clip, saturation: 1.0),";
    let (plain, plain_clipped) = shot("plain", old);
    assert_eq!(
        (plain.auto_exposure, plain.tone_map),
        (None, ToneMap::Clip),
        "{plain:?}"
    );
    assert!(
        plain_clipped > 0.01,
        "the premise: clipping burns {plain_clipped}"
    );
    assert!(
        default_clipped < 0.002,
        "{default_clipped} of the default blackbody picture is clipped"
    );
    // A field given wins; the others keep the blackbody defaults.
    let (mixed, _) = shot("mixed", "display: (tone_map: Clip),");
    assert_eq!(
        (mixed.auto_exposure, mixed.saturation, mixed.tone_map),
        (Some(99.5), 1.5, ToneMap::Clip),
        "{mixed:?}"
    );
}
