//! Sequences end to end: generators and keys evaluated through the RON format, stereo rigs,
//! and the files of GIF, PNG and EXR outputs read back by decoders this project did not write
//! (the image crate's PNG decoder, Pillow, the OpenEXR library's Python bindings).

use std::path::{Path, PathBuf};

use glam::DVec3;
use lensing::internals::sequence::report::{OutputReport, SequenceReport};
use lensing::internals::sequence::{Overrides, Sequence};

use crate::common::exr::expected_exr_json;
use crate::common::harness::{Scratch, lensing, load, render_view};
use crate::common::oracle::run_oracle;

#[test]
fn every_orbit_frame_is_at_the_radius_and_looks_at_the_hole() {
    let s = load(
        "(frames: 40, camera: (fov: 50.0, orbit: (radius: 10.0, inclination: 25.0, turns: 2.0)),
          outputs: [Png(path: \"x.png\")])",
    );
    let positions: Vec<DVec3> = (0..40)
        .map(|i| {
            let camera = *s.frame(i).views[0].camera();
            assert!((camera.position().length() - 10.0).abs() < 1e-9);
            assert!((camera.forward() + camera.position().normalize()).length() < 1e-9);
            camera.position()
        })
        .collect();
    // Seamless: the step from the last frame back to the first is an ordinary step.
    let step = (positions[1] - positions[0]).length();
    assert!(((positions[0] - positions[39]).length() - step).abs() < 1e-9);
    assert!(
        (positions[0] - positions[20]).length() < 1e-9,
        "two turns: frame 20 is frame 0"
    );
}

#[test]
fn the_gravity_toggle_switches_on_the_right_frames() {
    let s = load(
        "(frames: 10, camera: (position: (0.0, 1.0, -20.0)),
          animate: (gravity_toggle: (on: 2, off: 3)), outputs: [Png(path: \"x.png\")])",
    );
    let gravity: Vec<f64> = (0..10).map(|i| s.frame(i).views[0].gravity()).collect();
    assert_eq!(gravity, [1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
}

#[test]
fn keys_are_hit_exactly_and_spherical_keys_keep_the_radius() {
    let s = load(
        "(frames: 30, fps: 10.0, camera: (
            keys: [
                (frame: 0, position: Spherical(r: 10.0, polar: 80.0, azimuth: 0.0), fov: 80.0),
                (time: 1.0, position: Spherical(r: 10.0, polar: 60.0, azimuth: 150.0)),
                (frame: 29, position: Spherical(r: 10.0, polar: 85.0, azimuth: 300.0), fov: 5.0, interpolation: Step),
            ]),
          outputs: [Png(path: \"x.png\")])",
    );
    let at = |i| *s.frame(i).views[0].camera();
    let expected = lensing::internals::sequence::camera_path::from_spherical(10.0, 60.0, 150.0);
    assert!(
        (at(10).position() - expected).length() < 1e-9,
        "the key at 1 s is frame 10"
    );
    for i in 0..30 {
        assert!((at(i).position().length() - 10.0).abs() < 1e-9);
    }
    let fov = |i| 2.0 * at(i).tan_half_fov().atan().to_degrees();
    assert!((fov(0) - 80.0).abs() < 1e-9 && (fov(29) - 5.0).abs() < 1e-9);
}

#[test]
fn the_field_of_view_is_interpolated_in_log_space() {
    let s = load(
        "(frames: 11, camera: (interpolation: (fov: Linear),
            keys: [(frame: 0, fov: 80.0), (frame: 10, fov: 5.0)]),
          outputs: [Png(path: \"x.png\")])",
    );
    let fov = |i| {
        2.0 * s.frame(i).views[0]
            .camera()
            .tan_half_fov()
            .atan()
            .to_degrees()
    };
    // Halfway the geometric mean, and every frame the same zoom ratio.
    assert!(
        (fov(5) - (80.0_f64 * 5.0).sqrt()).abs() < 1e-9,
        "{}",
        fov(5)
    );
    let ratio = fov(1) / fov(0);
    for i in 1..10 {
        assert!((fov(i + 1) / fov(i) - ratio).abs() < 1e-9);
    }
}

#[test]
fn a_path_that_would_cross_the_horizon_is_refused_naming_the_frame() {
    let error = Sequence::from_ron(
        "(frames: 11, camera: (interpolation: (position: Linear), keys: [
            (frame: 0, position: (0.0, 0.5, -10.0), look_at: (5.0, 0.0, 0.0)),
            (frame: 10, position: (0.0, 0.5, 10.0))]),
          outputs: [Png(path: \"x.png\")])",
        Path::new("path.ron"),
        &Overrides::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        error.contains("at frame 5") && error.contains("outside the horizon"),
        "{error}"
    );
}

#[test]
fn stereo_eyes_are_a_baseline_apart_along_the_right_axis() {
    let s = load(
        "(camera: (position: (0.0, 1.0, -16.0), up: (0.2, 1.0, 0.0), stereo: (baseline: 0.6)),
          outputs: [Png(path: \"x.png\")])",
    );
    let frame = s.frame(0);
    let [left, right] = [frame.views[0].camera(), frame.views[1].camera()];
    let separation = right.position() - left.position();
    assert!((separation.length() - 0.6).abs() < 1e-12);
    assert!(separation.normalize().dot(left.right()) > 1.0 - 1e-12);
    assert_eq!(left.forward(), right.forward(), "parallel axes");
}

#[test]
fn stereo_layouts_have_the_right_dimensions_on_disk() {
    let dir = Scratch::new("layouts");
    let file = dir.write(
        "pair.ron",
        format!(
            "(resolution: (40, 30), camera: (position: (0.0, 1.0, -16.0), stereo: (baseline: 0.5)),
              scene: (disk: (inner: 3.0, outer: 9.0)),
              outputs: [
                Png(path: {:?}, layout: SideBySide), Png(path: {:?}, layout: OverUnder),
                Png(path: {:?}, layout: Anaglyph), Png(path: {:?}, layout: Separate)])",
            dir.join("sbs.png"),
            dir.join("ou.png"),
            dir.join("ana.png"),
            dir.join("sep.png")
        ),
    );
    lensing(["render"]).arg(&file).ok();
    let size = |name: &str| {
        let image = image::open(dir.join(name)).unwrap();
        (image.width(), image.height())
    };
    assert_eq!(size("sbs.png"), (80, 30));
    assert_eq!(size("ou.png"), (40, 60));
    assert_eq!(size("ana.png"), (40, 30));
    assert_eq!(size("sep.left.png"), (40, 30));
    assert_eq!(size("sep.right.png"), (40, 30));
}

#[test]
fn gif_reads_back_in_pillow_with_its_frames_delay_and_loop() {
    let dir = Scratch::new("gif");
    let gif = dir.join("spin.gif");
    let file = dir.write(
        "spin.ron",
        format!(
            "(frames: 5, fps: 20.0, resolution: (36, 24),
              camera: (orbit: (radius: 12.0, inclination: 10.0)),
              scene: (disk: (inner: 3.0, outer: 9.0)),
              outputs: [Gif(path: {gif:?}, dither: Ordered)])"
        ),
    );
    lensing(["render"]).arg(&file).ok();
    let args = [gif.to_str().unwrap(), "36", "24", "5", "50", "0"];
    if let Some(out) = run_oracle("check_gif.py", &["PIL"], &args) {
        assert!(out.contains("ok"), "{out}");
    }
}

#[test]
fn a_16_bit_png_reads_back_in_pillow_as_the_8_bit_png_of_the_same_frame() {
    let dir = Scratch::new("png16");
    let (sixteen, eight) = (dir.join("deep.png"), dir.join("plain.png"));
    let file = dir.write(
        "deep.ron",
        format!(
            "(resolution: (48, 36), camera: (position: (0.0, 1.0, -20.0), fov: 50.0),
              scene: (disk: (inner: 3.0, outer: 12.0)),
              outputs: [Png(path: {sixteen:?}, bit_depth: 16), Png(path: {eight:?})])"
        ),
    );
    lensing(["render"]).arg(&file).ok();
    let args = [sixteen.to_str().unwrap(), eight.to_str().unwrap()];
    if let Some(out) = run_oracle("check_png16.py", &["PIL"], &args) {
        assert!(out.contains("ok"), "{out}");
    }
}

#[test]
fn pngs_of_every_compression_deflated_in_bands_read_back_in_zlib_and_pillow_alike() {
    // 400×300 is 361 KB of rows at 8 bits, several bands of the parallel deflate.
    let dir = Scratch::new("png_bands");
    let names = ["fast.png", "default.png", "best.png"];
    let outputs: Vec<String> = names
        .iter()
        .zip(["Fast", "Default", "Best"])
        .map(|(name, compression)| {
            format!(
                "Png(path: {:?}, compression: {compression})",
                dir.join(name)
            )
        })
        .collect();
    let file = dir.write(
        "bands.ron",
        format!(
            "(resolution: (400, 300), samples: 1, camera: (position: (0.0, 1.0, -20.0), fov: 50.0),
              scene: (sky: Stars(), disk: (inner: 3.0, outer: 12.0), dust: (strength: 0.03)),
              outputs: [{}])",
            outputs.join(", ")
        ),
    );
    lensing(["render"]).arg(&file).ok();
    let paths: Vec<String> = names
        .iter()
        .map(|n| dir.join(n).to_string_lossy().into_owned())
        .collect();
    let mut args = vec!["20000"];
    args.extend(paths.iter().map(String::as_str));
    if let Some(out) = run_oracle("check_png_stream.py", &["PIL"], &args) {
        assert!(out.contains("ok"), "{out}");
    }
}

/// The numbered files of a PNG and an EXR sequence.
fn sequence_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "png" || e == "exr"))
        .collect();
    files.sort();
    files
}

#[test]
fn a_frame_range_renders_the_same_bytes_as_those_frames_of_a_full_render() {
    let dir = Scratch::new("range");
    let ron = |out: &Path| {
        format!(
            "(frames: 6, resolution: (32, 24),
              camera: (keys: [(frame: 0, position: Spherical(r: 14.0, polar: 80.0, azimuth: 80.0)),
                              (frame: 5, position: Spherical(r: 12.0, polar: 84.0, azimuth: 100.0))]),
              scene: (disk: (inner: 3.0, outer: 9.0), dust: (strength: 0.05)),
              outputs: [Png(path: {:?}), Exr(path: {:?})])",
            out.join("f.####.png"),
            out.join("f.####.exr")
        )
    };
    let (full, part) = (dir.join("full"), dir.join("part"));
    for (out, frames) in [(&full, None), (&part, Some("2..5"))] {
        let file = dir.join(format!(
            "{}.ron",
            out.file_name().unwrap().to_string_lossy()
        ));
        std::fs::write(&file, ron(out)).unwrap();
        let mut command = lensing(["render"]).arg(&file);
        if let Some(range) = frames {
            command = command.args(["--frames", range]);
        }
        command.ok();
    }
    let full_files = sequence_files(&full);
    let part_files = sequence_files(&part);
    assert_eq!(full_files.len(), 12);
    assert_eq!(part_files.len(), 6);
    for file in &part_files {
        let name = file.file_name().unwrap();
        assert!(
            ["f.0003", "f.0004", "f.0005"]
                .iter()
                .any(|n| name.to_string_lossy().starts_with(n))
        );
        assert_eq!(
            std::fs::read(file).unwrap(),
            std::fs::read(full.join(name)).unwrap(),
            "{name:?}"
        );
    }
}

#[test]
fn exr_reads_back_in_openexr_with_every_pass_equal_to_the_film() {
    use lensing::internals::encode::exr::{
        ExrCompression, ExrPass, ExrPrecision, ExrSettings, FrameAttributes, channel_names,
        write_exr,
    };
    let s = load(
        "(resolution: (24, 16), samples: 2, camera: (position: (0.0, 2.0, -9.0), fov: 70.0),
          scene: (horizon: Grid(), disk: (inner: 3.0, outer: 8.0), dust: (strength: 0.1)),
          outputs: [Exr(path: \"x.exr\")])",
    );
    let film = render_view(&s, 0);
    let dir = Scratch::new("exr");
    let file = dir.join("frame.exr");
    let passes = ExrPass::ALL.to_vec();
    let settings = ExrSettings {
        precision: ExrPrecision::Half,
        compression: ExrCompression::Piz,
        passes: passes.clone(),
        ..ExrSettings::default()
    };
    let attributes = FrameAttributes {
        index: 0,
        number: 1,
        camera: None,
    };
    write_exr(&[&film], &settings, &attributes, &file).unwrap();
    let names = channel_names(&passes);
    assert_eq!(names.len(), 27);
    let expected = expected_exr_json(&film, &names, false);
    let json = dir.join("expected.json");
    std::fs::write(&json, expected).unwrap();
    let args = [file.to_str().unwrap(), json.to_str().unwrap()];
    if let Some(out) = run_oracle("check_exr.py", &["numpy", "OpenEXR"], &args) {
        assert!(out.contains("ok"), "{out}");
    }
    // The film actually saw what the passes describe.
    assert!(film.pixels().any(|p| p.passes.data.disk_order == 1.0));
    assert!(film.pixels().any(|p| p.passes.horizon_mask > 0.0));
}

#[test]
fn a_frame_range_past_the_end_is_refused() {
    let stderr =
        lensing(["render", "sequences/orbit.ron", "--frames", "110..130"]).refused(2, "0 to 119");
    assert!(stderr.contains("--frames"), "{stderr}");
}

#[test]
fn one_and_two_threads_render_the_same_bytes() {
    let dir = Scratch::new("threads");
    let file = dir.write(
        "t.ron",
        format!(
            "(frames: 2, resolution: (40, 30), samples: Adaptive(min: 2, max: 6),
              motion_blur: (samples: 2),
              camera: (orbit: (radius: 12.0, inclination: 12.0)),
              scene: (disk: (inner: 3.0, outer: 9.0), dust: (strength: 0.05)),
              outputs: [Png(path: {:?}), Exr(path: {:?})])",
            dir.join("t.####.png"),
            dir.join("t.####.exr")
        ),
    );
    let mut runs = Vec::new();
    for threads in ["1", "2"] {
        lensing(["render"])
            .arg(&file)
            .args(["--threads", threads])
            .ok();
        runs.push(
            sequence_files(dir.path())
                .iter()
                .map(|f| std::fs::read(f).unwrap())
                .collect::<Vec<_>>(),
        );
    }
    assert_eq!(runs[0].len(), 4);
    assert!(
        runs[0] == runs[1],
        "the files differ between 1 and 2 threads"
    );
}

#[test]
fn the_report_lists_the_files_a_stereo_sequence_writes_and_their_video_commands() {
    let s = load(
        "(frames: 3, camera: (stereo: (baseline: 0.3)),
          outputs: [Png(path: \"out/s.png\", layout: Separate), Gif(path: \"out/a.gif\", layout: Separate)])",
    );
    let report = SequenceReport::new(&s, None).unwrap();
    let [png, gif] = &report.outputs[..] else {
        panic!("{:?}", report.outputs)
    };
    // Frames 0 to 2 are files 1 to 3 (the default start_number), each eye's name before
    // the number; a GIF is one file per eye.
    let files = |output: &OutputReport| -> Vec<(String, String)> {
        let shown = |p: &Path| p.display().to_string();
        output
            .files
            .iter()
            .map(|f| (shown(&f.first), shown(&f.last)))
            .collect()
    };
    let pair = |a: &str, b: &str| (a.to_string(), b.to_string());
    assert_eq!(
        files(png),
        [
            pair("out/s.left.0001.png", "out/s.left.0003.png"),
            pair("out/s.right.0001.png", "out/s.right.0003.png")
        ]
    );
    assert_eq!(
        files(gif),
        [
            pair("out/a.left.gif", "out/a.left.gif"),
            pair("out/a.right.gif", "out/a.right.gif")
        ]
    );
    let commands: Vec<(String, u32, &str)> = png
        .ffmpeg
        .iter()
        .map(|c| (c.fps.to_string(), c.start_number, c.input.as_str()))
        .collect();
    assert_eq!(
        commands,
        [
            ("24".to_string(), 1, "out/s.left.%04d.png"),
            ("24".to_string(), 1, "out/s.right.%04d.png")
        ]
    );
    assert!(gif.ffmpeg.is_empty());
}

#[test]
fn exr_passes_mean_what_the_format_docs_say() {
    let s = load(
        "(resolution: (32, 24), samples: 1, camera: (position: (0.0, 2.0, -9.0), fov: 70.0),
          scene: (sky_rotation: (0.0, 30.0, 0.0), horizon: Grid(), disk: (inner: 3.0, outer: 8.0), dust: (strength: 0.1)),
          outputs: [Exr(path: \"x.exr\")])",
    );
    let film = render_view(&s, 0);
    let to_sky = glam::Mat3::from_rotation_y(-30f32.to_radians());
    assert!(film.has_passes());
    for pixel in film.pixels() {
        let p = &pixel.passes;
        let sum = p.sky + p.disk + p.dust + p.horizon;
        assert!((pixel.beauty.rgb - sum).length() < 1e-5 * (1.0 + sum.length()));
        let d = p.data.sky_direction;
        if d != glam::Vec3::ZERO {
            // u from the panorama's left (+z at its centre, -x at u = 0.75), v from its bottom.
            let local = to_sky * d;
            let u = 0.5 + (-local.x).atan2(local.z) / std::f32::consts::TAU;
            let v = 1.0 - local.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI;
            let du = (p.data.sky_uv.x - u).abs();
            assert!(du.min(1.0 - du) < 1e-5 && (p.data.sky_uv.y - v).abs() < 1e-5);
        }
        if p.data.disk_order > 0.0 {
            assert!(p.data.disk_radius >= 3.0 && p.data.disk_radius <= 8.0);
            assert!((0.0..std::f32::consts::TAU).contains(&p.data.disk_azimuth));
        }
    }
}

#[test]
fn what_the_benchmarks_change_is_checked_like_the_file() {
    use lensing::internals::tracer::{Integrator, Scheme, TracerMode};
    use lensing::{Adaptive, Sampling};
    let inside = load(
        "(camera: (position: (0.0, 0.0, -1.3), look_at: (1.0, 0.0, 0.0)),
          outputs: [Png(path: \"x.png\")])",
    );
    let error = inside.clone().with_tracer(TracerMode::Table).unwrap_err();
    let error = error.to_string();
    assert!(
        error.contains("tracer") && error.contains("photon sphere"),
        "{error}"
    );
    let loose = Integrator::new(Scheme::DormandPrince { tolerance: 1.0 }, 20_000);
    assert_eq!(loose.unwrap_err().field, "scheme.tolerance");
    let upside_down = Sampling::Adaptive(Adaptive {
        min: 4,
        max: 2,
        threshold: 0.01,
    });
    let error = inside.clone().with_samples(upside_down).unwrap_err();
    assert!(error.to_string().contains("samples.min"), "{error}");
    // What is valid is taken.
    let four = inside.with_samples(Sampling::Grid(4)).unwrap();
    assert_eq!(four.settings().sampling(), Sampling::Grid(4));
}

#[test]
fn a_turntable_circles_at_constant_elevation_looking_at_the_hole_and_loops() {
    let s = load(
        "(frames: 48, camera: (fov: 40.0,
            turntable: (radius: 15.0, elevation: 20.0, start_azimuth: 90.0, turns: 1.0, direction: Clockwise)),
          outputs: [Png(path: \"x.png\")])",
    );
    let cameras: Vec<_> = (0..48).map(|i| *s.frame(i).views[0].camera()).collect();
    for camera in &cameras {
        let p = camera.position();
        assert!((p.length() - 15.0).abs() < 1e-9);
        assert!((p.y / p.length() - 20f64.to_radians().sin()).abs() < 1e-12);
        assert!(
            (camera.forward() + p.normalize()).length() < 1e-9,
            "looks at the hole"
        );
        assert!(
            camera.up().y > 0.0 && camera.right().y.abs() < 1e-12,
            "image up towards +y"
        );
    }
    // Starts above azimuth 90 (−z), goes clockwise seen from +y, and frame 48 would be
    // frame 0: the last step back to the start is an ordinary step.
    assert!(
        (cameras[0].position()
            - DVec3::new(
                0.0,
                15.0 * 20f64.to_radians().sin(),
                -15.0 * 20f64.to_radians().cos()
            ))
        .length()
            < 1e-9
    );
    let step = (cameras[1].position() - cameras[0].position()).length();
    assert!(((cameras[47].position() - cameras[0].position()).length() - step).abs() < 1e-9);
    assert!(
        cameras[1].position().x > 0.0,
        "clockwise seen from +y, from −z, goes towards +x"
    );
    // A look_at key moves the aim; position keys are refused.
    let aimed = load(
        "(frames: 4, camera: (turntable: (radius: 15.0), keys: [(frame: 0, look_at: (2.0, 0.0, 0.0))]),
          outputs: [Png(path: \"x.png\")])",
    );
    let camera = *aimed.frame(2).views[0].camera();
    let to_aim = (DVec3::new(2.0, 0.0, 0.0) - camera.position()).normalize();
    assert!((camera.forward() - to_aim).length() < 1e-9);
    let error = Sequence::from_ron(
        "(frames: 4, camera: (turntable: (radius: 15.0), keys: [(frame: 0, position: (0.0, 0.0, -9.0))]),
          outputs: [Png(path: \"x.png\")])",
        Path::new("t.ron"),
        &Overrides::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        error.contains("camera.turntable") && error.contains("position"),
        "{error}"
    );
}

#[test]
fn the_report_gives_the_real_extent_of_an_inclined_orbit() {
    // sequences/orbit.ron: 120 frames of one turn at r = 10, inclined 10° to the disk.
    let s = Sequence::load(Path::new("sequences/orbit.ron"), &Overrides::default()).unwrap();
    let camera = SequenceReport::new(&s, None).unwrap().camera;
    // The great circle passes below the disk half a turn after its highest point.
    let (least, greatest) = (camera.elevation.least, camera.elevation.greatest);
    assert!(
        (least.value + 10.0).abs() < 1e-9 && least.frame == 60,
        "{least:?}"
    );
    assert!(
        (greatest.value - 10.0).abs() < 1e-9 && greatest.frame == 0,
        "{greatest:?}"
    );
    let (near, far) = (camera.radius.least, camera.radius.greatest);
    assert!((near.value - 10.0).abs() < 1e-9 && (far.value - 10.0).abs() < 1e-9);
    // Counter-clockwise, 3° short of a full turn along the circle.
    assert!(
        camera.azimuth_swept > 356.0 && camera.azimuth_swept < 357.0,
        "{}",
        camera.azimuth_swept
    );
}

/// The width, height and RGB rows of the PNG at `path`, read with the png crate.
fn png_rgb(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut pixels).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
    pixels.truncate(info.buffer_size());
    (info.width, info.height, pixels)
}

#[test]
fn a_comparison_has_a_grey_gutter_between_its_images_and_a_stereo_pair_none() {
    let dir = Scratch::new("gutter");
    let render = |name: &str, extra: &str, output: &str| {
        let file = dir.write(
            &format!("{name}.ron"),
            format!(
                "(resolution: (16, 12), samples: 1, {extra}
                  outputs: [Png(path: \"{}/{name}.png\"{output})])",
                dir.path().display()
            ),
        );
        lensing(["--quiet", "render"]).arg(&file).ok();
        png_rgb(&dir.join(format!("{name}.png")))
    };
    let compare = "compare: (sky: Black), camera: (position: (0.0, 1.0, -15.0)),";
    // A comparison: two 16-pixel images and the automatic gutter, a 40th of the height but
    // at least 2, in linear 0.18 grey: sRGB 118 (0.18 is 0.4614 on the sRGB curve).
    let (width, height, rgb) = render("compare", compare, "");
    assert_eq!((width, height), (34, 12));
    let at = |x: u32, y: u32| &rgb[((y * width + x) * 3) as usize..][..3];
    for y in 0..height {
        for x in [16, 17] {
            assert_eq!(at(x, y), [118, 118, 118], "({x}, {y})");
        }
    }
    assert_ne!(at(15, 6), [118, 118, 118]);
    // Its own width and colour, over and under.
    let own = ", layout: OverUnder, gutter: (width: 3, colour: (1.0, 0.0, 0.0))";
    let (width, height, rgb) = render("own", compare, own);
    assert_eq!((width, height), (16, 27));
    for x in 0..width {
        for y in 12..15 {
            assert_eq!(&rgb[((y * width + x) * 3) as usize..][..3], [255, 0, 0]);
        }
    }
    // None at width 0, and none by default for a stereo pair, whose viewers need the images
    // to abut.
    let (width, _, _) = render("none", compare, ", gutter: (width: 0)");
    assert_eq!(width, 32);
    let stereo = "camera: (position: (0.0, 1.0, -15.0), stereo: (baseline: 0.5)),";
    let (width, _, _) = render("stereo", stereo, "");
    assert_eq!(width, 32);
}

#[test]
fn a_dithered_png_differs_from_the_rounded_one_by_a_code_at_most_and_keeps_its_mean() {
    let dir = Scratch::new("dither");
    let render = |name: &str, dither: bool| {
        let file = dir.write(
            &format!("{name}.ron"),
            format!(
                "(resolution: (96, 72), samples: 1, camera: (position: (0.0, 1.0, -15.0)),
                  scene: (sky: Black, dust: (strength: 0.03)),
                  outputs: [Png(path: \"{}/{name}.png\", dither: {dither})])",
                dir.path().display()
            ),
        );
        lensing(["--quiet", "render"]).arg(&file).ok();
        png_rgb(&dir.join(format!("{name}.png")))
    };
    let (width, height, plain) = render("plain", false);
    let (_, _, grain) = render("grain", true);
    assert_eq!(plain.len(), (width * height * 3) as usize);
    let mut changed = 0;
    for (&p, &g) in plain.iter().zip(&grain) {
        assert!(p.abs_diff(g) <= 1, "{p} against {g}");
        if p == 0 {
            assert_eq!(g, 0, "black stays black");
        }
        changed += usize::from(p != g);
    }
    // The dim dust glow bands when rounded; dithered, a good share of its codes move.
    assert!(changed > plain.len() / 10, "{changed} of {}", plain.len());
    let mean = |bytes: &[u8]| bytes.iter().map(|&b| f64::from(b)).sum::<f64>() / bytes.len() as f64;
    assert!(
        (mean(&plain) - mean(&grain)).abs() < 0.05,
        "{} {}",
        mean(&plain),
        mean(&grain)
    );
    // The same bytes again: the grain is a hash of the pixel and the frame.
    let (_, _, again) = render("again", true);
    assert_eq!(grain, again);
}
