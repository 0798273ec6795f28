//! Moving observers (`camera.motion`) against special relativity written out here on its
//! own: aberration of the sky directions, the Doppler factor at each pixel, the disk's shift
//! D × the static g of PHYSICS.md, the shadow as the static Synge cone seen through the
//! aberration, and the sky's shift D/sqrt(1 − 1/r).

use std::path::Path;

use glam::DVec3;
use lensing::internals::camera::Camera;
use lensing::internals::render::Film;
use lensing::internals::sequence::report::{At, SequenceReport, SkyShift};
use lensing::internals::sequence::{CameraMotion, Overrides, Sequence};

use crate::blackbody::{lambda_at_camera, one_plus_z};
use crate::common::exr::exr_channels;
use crate::common::harness::{Scratch, lensing, load, render_view};

/// What a camera moving at `velocity` sees along its own direction `moving`: the static
/// observer's direction of the same light and the Doppler factor D, from the angle θ′ to the
/// direction of motion: cos θ = (cos θ′ − v)/(1 − v cos θ′), in the plane of v and n′, and
/// D = 1/(γ (1 − v cos θ′)).
fn aberrate(moving: DVec3, velocity: DVec3) -> (DVec3, f64) {
    let speed = velocity.length();
    let axis = velocity / speed;
    let cos_moving = moving.dot(axis);
    let cos_static = (cos_moving - speed) / (1.0 - speed * cos_moving);
    let across = (moving - cos_moving * axis).normalize();
    let sin_static = (1.0 - cos_static * cos_static).sqrt();
    let gamma = 1.0 / (1.0 - speed * speed).sqrt();
    (
        cos_static * axis + sin_static * across,
        1.0 / (gamma * (1.0 - speed * cos_moving)),
    )
}

/// The camera's own direction through the centre of pixel (`x`, `y`) of `film`.
fn pixel_direction(camera: &Camera, film: &Film, x: u32, y: u32) -> DVec3 {
    let (w, h) = (film.width, film.height);
    camera.local_direction(f64::from(x) + 0.5, f64::from(y) + 0.5, w, h)
}

/// The channels `names` of the EXR at `path`, decoded by the exr crate, row by row.
fn channels_named(path: &std::path::Path, names: &[&str]) -> Vec<Vec<f32>> {
    let channels = exr_channels(path);
    names
        .iter()
        .map(|name| {
            channels
                .iter()
                .find(|(n, _)| n == name)
                .unwrap_or_else(|| panic!("the EXR has no channel {name}"))
                .1
                .clone()
        })
        .collect()
}

#[test]
fn in_flat_space_a_moving_camera_sees_the_sky_crowd_forward_by_the_aberration_formula() {
    let dir = Scratch::new("aberration");
    let ron = "(resolution: (64, 48), samples: 1,
        camera: (position: (0.0, 0.0, -20.0), fov: 100.0, motion: Velocity(x: 0.6)),
        scene: (gravity: 0.0, sky: Black),
        outputs: [Exr(path: \"out/sky.exr\", precision: Float, passes: [Sky])])";
    let file = dir.write("moving.ron", ron);
    lensing(["render"]).arg(&file).dir(dir.path()).ok();
    let sky = channels_named(
        &dir.join("out/sky.exr"),
        &["skydir.x", "skydir.y", "skydir.z"],
    );
    let sequence = load(ron);
    let camera = *sequence.frame(0).views[0].camera();
    let velocity = DVec3::new(0.6, 0.0, 0.0);
    let (mut checked, mut widest_turn) = (0, 0.0_f64);
    for y in 0..48 {
        for x in 0..64 {
            let i = (y * 64 + x) as usize;
            let seen = DVec3::new(sky[0][i].into(), sky[1][i].into(), sky[2][i].into());
            if seen == DVec3::ZERO {
                continue; // the horizon ball
            }
            let moving = camera.local_direction(f64::from(x) + 0.5, f64::from(y) + 0.5, 64, 48);
            let (expected, _) = aberrate(moving, velocity);
            assert!(
                (seen - expected).length() < 2e-6,
                "({x}, {y}): {seen} vs {expected}"
            );
            widest_turn = widest_turn.max(moving.angle_between(seen));
            checked += 1;
        }
    }
    assert!(checked > 3000, "only {checked} sky pixels");
    // A pixel at right angles to the motion (the camera's right is -x) sees the sky behind
    // it, cos θ = -0.6: 36.9° further back.
    assert!(widest_turn > 0.5, "{widest_turn}");
}

#[test]
fn in_flat_space_the_disks_shift_is_the_doppler_factor_of_each_pixel() {
    let ron = "(resolution: (80, 60), samples: 1,
        camera: (position: Spherical(r: 14.0, polar: 60.0, azimuth: 90.0), fov: 70.0,
            motion: Velocity(x: 0.6, y: -0.1, z: 0.2)),
        scene: (gravity: 0.0, sky: Black, disk: (inner: 2.0, outer: 12.0, shading: Blackbody())),
        outputs: [Exr(path: \"x.exr\")])";
    let sequence = load(ron);
    let camera = *sequence.frame(0).views[0].camera();
    let film = render_view(&sequence, 0);
    let velocity = DVec3::new(0.6, -0.1, 0.2);
    let (mut checked, mut least, mut most) = (0, f64::INFINITY, 0.0_f64);
    for y in 0..film.height {
        for x in 0..film.width {
            let data = film.pixel(x, y).passes.data;
            if data.disk_order != 1.0 {
                continue;
            }
            // In flat space the gas does not orbit: the static observer sees g = 1.
            let (_, doppler) = aberrate(pixel_direction(&camera, &film, x, y), velocity);
            let seen = f64::from(data.disk_redshift);
            assert!(
                (seen - doppler).abs() < 1e-5,
                "({x}, {y}): {seen} vs D {doppler}"
            );
            (least, most) = (least.min(doppler), most.max(doppler));
            checked += 1;
        }
    }
    assert!(checked > 1000, "only {checked} disk pixels");
    assert!(least < 0.9 && most > 1.2, "D from {least} to {most}");
}

#[test]
fn an_orbiting_cameras_disk_shift_is_its_doppler_factor_times_the_static_g() {
    // A still on the circular orbit at r = 8 moving along +x, 0.267 c (1/sqrt(14)).
    let ron = "(resolution: (90, 50), samples: 1,
        camera: (position: Spherical(r: 8.0, polar: 80.0, azimuth: 90.0), fov: 80.0,
            motion: CircularOrbit(direction: (1.0, 0.0, 0.0))),
        scene: (sky: Black, disk: (inner: 3.0, outer: 12.0, shading: Blackbody())),
        outputs: [Exr(path: \"x.exr\")])";
    let sequence = load(ron);
    let camera = *sequence.frame(0).views[0].camera();
    let velocity = camera.boost().velocity();
    assert!((velocity.length() - 1.0 / 14f64.sqrt()).abs() < 1e-12);
    assert!(velocity.normalize().dot(DVec3::X) > 0.99);
    let film = render_view(&sequence, 0);
    let r_obs = camera.position().length();
    let mut checked = 0;
    for y in 0..film.height {
        for x in 0..film.width {
            let data = film.pixel(x, y).passes.data;
            if data.disk_order != 1.0 {
                continue;
            }
            let (traced, doppler) = aberrate(pixel_direction(&camera, &film, x, y), velocity);
            let lambda = lambda_at_camera(camera.position(), traced);
            let g = 1.0 / one_plus_z(f64::from(data.disk_radius), lambda, r_obs);
            let seen = f64::from(data.disk_redshift);
            let expected = doppler * g;
            assert!(
                (seen - expected).abs() < 3e-5 * expected,
                "({x}, {y}): g {seen} vs D·g {expected} (D {doppler})"
            );
            checked += 1;
        }
    }
    assert!(checked > 1000, "only {checked} disk pixels");
}

/// The circle on the moving camera's sky that the static observer's shadow cone (half-angle
/// `alpha` about the inward direction `inward`) becomes: its two points in the plane of the
/// velocity and the cone's axis, carried into the camera's frame (the inverse aberration is
/// the aberration of -v), are ends of a diameter. Centre direction and angular radius.
fn moving_shadow(inward: DVec3, alpha: f64, velocity: DVec3) -> (DVec3, f64) {
    let normal = inward.cross(velocity);
    let side = if normal.length() < 1e-12 {
        inward.any_orthonormal_vector()
    } else {
        normal.normalize().cross(inward)
    };
    let edge = |sign: f64| {
        let n = alpha.cos() * inward + sign * alpha.sin() * side;
        aberrate(n, -velocity).0
    };
    let (a, b) = (edge(1.0), edge(-1.0));
    ((a + b).normalize(), 0.5 * a.angle_between(b))
}

#[test]
fn a_moving_observers_shadow_is_the_static_cone_pushed_through_the_aberration() {
    // An orbiting camera (moving across the view: the shadow moves off-centre, towards the
    // motion) and a falling one (moving along the view: the shadow stays centred and shrinks).
    let cases = [
        (
            "Spherical(r: 10.0, polar: 90.0, azimuth: 90.0)",
            "CircularOrbit(direction: (1.0, 0.0, 0.0))",
            60.0,
        ),
        (
            "Spherical(r: 3.0, polar: 70.0, azimuth: 30.0)",
            "FreeFall",
            70.0,
        ),
    ];
    for (position, motion, fov) in cases {
        let ron = format!(
            "(resolution: (160, 160), samples: 1,
              camera: (position: {position}, fov: {fov}, motion: {motion}),
              scene: (sky: Black, horizon: Black),
              outputs: [Png(path: \"x.png\")])"
        );
        let sequence = load(&ron);
        let camera = *sequence.frame(0).views[0].camera();
        let film = render_view(&sequence, 0);
        let r = camera.position().length();
        // Synge: sin α = (3√3/2) sqrt(1 − 1/r)/r about the inward direction.
        let alpha = (1.5 * 3f64.sqrt() * (1.0 - 1.0 / r).sqrt() / r).asin();
        let inward = -camera.position() / r;
        let (centre, radius) = moving_shadow(inward, alpha, camera.boost().velocity());
        let pixel = camera.pixel_angle(160);
        let margin = 1.5 * pixel;
        let (mut inside, mut outside) = (0, 0);
        for y in 0..160 {
            for x in 0..160 {
                let angle = pixel_direction(&camera, &film, x, y).angle_between(centre);
                let alpha_seen = film.pixel(x, y).beauty.alpha;
                if angle < radius - margin {
                    assert_eq!(
                        alpha_seen, 1.0,
                        "{motion}: ({x}, {y}) should be in the shadow"
                    );
                    inside += 1;
                } else if angle > radius + margin {
                    assert_eq!(alpha_seen, 0.0, "{motion}: ({x}, {y}) should see the sky");
                    outside += 1;
                }
            }
        }
        assert!(
            inside > 2000 && outside > 2000,
            "{motion}: {inside} in, {outside} out"
        );
        let off_centre = centre.angle_between(camera.forward()) / pixel;
        let shrunk = (alpha - radius) / pixel;
        if motion == "FreeFall" {
            // Seen ahead, the shadow shrinks: 45° becomes 24.2° at r = 3.
            assert!(off_centre < 0.01 && shrunk > 30.0, "{off_centre} {shrunk}");
        } else {
            assert!(
                off_centre > 15.0,
                "the shadow is only {off_centre} pixels off-centre"
            );
        }
    }
}

/// Writes a uniform white PNG (sRGB 255, linear 1) in `dir` and returns its path.
fn white_png(dir: &Scratch) -> String {
    let path = dir.join("white.png");
    image::RgbImage::from_pixel(16, 8, image::Rgb([255, 255, 255]))
        .save(&path)
        .unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn the_sky_is_blueshifted_by_the_well_and_doppler_shifted_by_the_cameras_fall() {
    let dir = Scratch::new("sky-shift");
    let white = white_png(&dir);
    let shot = |motion: &str, shift: bool| {
        load(&format!(
            "(resolution: (40, 30), samples: 1,
              camera: (position: (0.0, 0.0, -2.0), look_at: (0.0, 0.0, -5.0), fov: 60.0,
                  motion: {motion}),
              scene: (sky: Image(path: {white:?}), sky_shift: {shift}),
              outputs: [Png(path: \"x.png\")])"
        ))
    };
    // A static observer at r = 2: light from infinity gains 1/sqrt(1 − 1/2) = √2, a
    // bolometric brightening of 4.
    let film = render_view(&shot("Adiabatic", true), 0);
    for p in film.pixels() {
        assert!(
            (p.beauty.rgb - 4.0).abs().max_element() < 1e-3,
            "{}",
            p.beauty.rgb
        );
    }
    // Switched off, the sky is as from far away.
    let film = render_view(&shot("Adiabatic", false), 0);
    assert!(
        film.pixels()
            .all(|p| (p.beauty.rgb - 1.0).abs().max_element() < 1e-5)
    );
    // Falling at v = 1/√2 and looking out: D/sqrt(1 − 1/r) at each pixel, and the check
    // value 1/(1 + v) = 0.586 straight out.
    let sequence = shot("FreeFall", true);
    let camera = *sequence.frame(0).views[0].camera();
    let film = render_view(&sequence, 0);
    let velocity = DVec3::new(0.0, 0.0, 0.5f64.sqrt());
    for y in 0..30 {
        for x in 0..40 {
            let (_, doppler) = aberrate(pixel_direction(&camera, &film, x, y), velocity);
            let shift = doppler * 2f64.sqrt();
            let seen = f64::from(film.pixel(x, y).beauty.rgb.y);
            assert!(
                (seen - shift.powi(4)).abs() < 1e-4,
                "({x}, {y}): {seen} vs {}",
                shift.powi(4)
            );
        }
    }
    let ahead = camera.ray(20.0, 15.0, 40, 30).1 * 2f64.sqrt();
    assert!((ahead - 1.0 / (1.0 + 0.5f64.sqrt())).abs() < 1e-12);
    assert!((ahead - 0.586).abs() < 1e-3);
}

#[test]
fn compare_motion_shows_the_adiabatic_camera_beside_the_moving_one() {
    let moving = "(resolution: (48, 32), samples: 1,
        camera: (fov: 70.0, turntable: (radius: 8.0, elevation: 10.0), MOTION),
        frames: 4,
        scene: (disk: (inner: 3.0, outer: 7.0)),
        outputs: [Png(path: \"x.####.png\")])";
    let both = load(&moving.replace(
        "MOTION",
        "motion: CircularOrbit(), compare_motion: Adiabatic",
    ));
    let alone = load(&moving.replace("MOTION", "motion: Adiabatic"));
    let orbiting = load(&moving.replace("MOTION", "motion: CircularOrbit()"));
    let frame = both.frame(2);
    assert_eq!(frame.views.len(), 2);
    // The first view is the moving camera's, the second the adiabatic one's: each renders
    // as its own sequence does.
    let first = render_view(&both, 0);
    assert_eq!(first.beauty, render_view(&orbiting, 0).beauty);
    assert_eq!(render_view(&both, 1).beauty, render_view(&alone, 0).beauty);
    assert_ne!(first.beauty, render_view(&alone, 0).beauty);
    // The turntable moves across r̂ at every frame: the orbit speed, along the motion.
    for index in 0..4 {
        let camera = *both.frame(index).views[0].camera();
        let speed = camera.boost().velocity().length();
        assert!(
            (speed - 1.0 / 14f64.sqrt()).abs() < 1e-12,
            "frame {index}: {speed}"
        );
        assert!(camera.boost().velocity().dot(camera.position()).abs() < 1e-9);
        assert!(both.frame(index).views[1].camera().boost().is_static());
    }
}

#[test]
fn the_report_gives_the_free_falls_speed_and_the_static_shift_along_the_path() {
    // sequences/free_fall.ron: a dolly from r = 30 to r = 2 over 90 frames, falling freely
    // (v = 1/sqrt(r)) beside a static observer (the comparison).
    let sequence =
        Sequence::load(Path::new("sequences/free_fall.ron"), &Overrides::default()).unwrap();
    let report = SequenceReport::new(&sequence, None).unwrap();
    let [fall, resting] = report.motions[..] else {
        panic!("{:?}", report.motions)
    };
    assert_eq!(fall.motion, CameraMotion::FreeFall);
    let at = |at: At| (at.value, at.frame);
    let near = |(value, frame): (f64, u32), (expected, expected_frame): (f64, u32)| {
        (value - expected).abs() < 1e-9 && frame == expected_frame
    };
    assert!(
        near(at(fall.speed.least), (1.0 / 30f64.sqrt(), 0)),
        "{fall:?}"
    );
    assert!(
        near(at(fall.speed.greatest), (1.0 / 2f64.sqrt(), 89)),
        "{fall:?}"
    );
    assert!(resting.comparison && resting.motion == CameraMotion::Adiabatic);
    // 1/sqrt(1 − 1/r) at r = 30 and r = 2.
    let SkyShift::On { static_shift } = report.sky_shift else {
        panic!("{:?}", report.sky_shift)
    };
    let shift = |r: f64| 1.0 / (1.0 - 1.0 / r).sqrt();
    assert!(
        near(at(static_shift.least), (shift(30.0), 0)),
        "{static_shift:?}"
    );
    assert!(
        near(at(static_shift.greatest), (shift(2.0), 89)),
        "{static_shift:?}"
    );
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
}

#[test]
fn an_orbiting_camera_moves_along_the_orbit_at_every_frame_and_instant() {
    // Three turns in four frames with motion blur: every instant's velocity is the
    // circle's tangent the way it turns (not the chord between frames, nor nothing before
    // the first frame and after the last).
    let sequence = load(
        "(frames: 4, resolution: (16, 12), samples: 1,
          motion_blur: (shutter: 0.75, samples: 3),
          camera: (orbit: (radius: 8.0, inclination: 20.0, turns: 3.0), motion: CircularOrbit()),
          outputs: [Png(path: \"x.####.png\")])",
    );
    // The orbit's plane, from two of its points a quarter turn apart.
    let (a, b) = (sequence.frame_at(0.0), sequence.frame_at(1.0 / 3.0));
    let normal = a.views[0]
        .camera()
        .position()
        .cross(b.views[0].camera().position());
    assert!(normal.y > 0.0, "counter-clockwise seen from +y");
    let mut checked = 0;
    for index in 0..4 {
        for time in sequence.exposure_times(index) {
            let camera = *sequence.frame_at(time).views[0].camera();
            let v = camera.boost().velocity();
            assert!(
                (v.length() - 1.0 / 14f64.sqrt()).abs() < 1e-9,
                "{time}: {v}"
            );
            assert!(v.dot(camera.position()).abs() < 1e-6, "{time}: across r̂");
            assert!(
                v.dot(normal).abs() < 1e-6 * normal.length(),
                "{time}: in the plane"
            );
            // Counter-clockwise seen from +y, like the orbit.
            assert!(
                camera.position().cross(v).dot(normal) > 0.0,
                "{time}: the way it turns"
            );
            checked += 1;
        }
    }
    let per = sequence.motion_blur().unwrap().instants_per_stratum();
    assert_eq!(checked, 4 * 3 * per);
}

#[test]
fn both_stereo_eyes_move_with_the_rigs_centre() {
    let sequence = load(
        "(resolution: (16, 12), samples: 1,
          camera: (position: (0.0, 0.0, -6.0), stereo: (baseline: 0.5),
              motion: CircularOrbit(direction: (0.0, 1.0, 0.0))),
          outputs: [Png(path: \"x.png\", layout: SideBySide)])",
    );
    let frame = sequence.frame(0);
    let [left, right] = [frame.views[0].camera(), frame.views[1].camera()];
    assert!((left.position() - right.position()).length() > 0.4);
    // The orbit through the rig's centre at r = 6, moving along +y: 1/sqrt(10).
    let expected = DVec3::new(0.0, 0.1f64.sqrt(), 0.0);
    assert!((left.boost().velocity() - expected).length() < 1e-12);
    assert_eq!(left.boost(), right.boost());
}

#[test]
fn a_compare_scene_with_compare_motion_is_seen_by_the_second_observer_in_its_own_gravity() {
    let sequence = load(
        "(resolution: (16, 12), samples: 1,
          camera: (position: (0.0, 0.0, -6.0), motion: Velocity(x: 0.2),
              compare_motion: CircularOrbit(direction: (1.0, 0.0, 0.0))),
          scene: (gravity: 1.0),
          compare: (gravity: 0.5, sky: Black),
          outputs: [Png(path: \"x.png\")])",
    );
    let frame = sequence.frame(0);
    let (first, second) = (&frame.views[0], &frame.views[1]);
    assert_eq!(first.camera().boost().velocity(), DVec3::new(0.2, 0.0, 0.0));
    // sqrt(s/(2(r − s))) in the comparison's gravity 0.5: sqrt(0.5/11).
    let speed = second.camera().boost().velocity().length();
    assert!((speed - (0.5f64 / 11.0).sqrt()).abs() < 1e-12, "{speed}");
    assert!(matches!(
        second.scene().sky().kind(),
        lensing::internals::scene::sky::SkyKind::Black
    ));
    assert_eq!(second.gravity(), 0.5);
}
