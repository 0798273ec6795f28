//! The report's numbers against what the file's parameters give by formula: a turntable's
//! radius, elevation and swept azimuth, the free fall's speed sqrt(s/r), the circular
//! orbit's sqrt(s/(2(r − s))), the static observer's shift 1/sqrt(1 − s/r), frame numbers
//! from `start_number`, and the frames where a path climbs.

use std::path::{Path, PathBuf};

use super::*;
use crate::sequence::Overrides;

fn sequence(text: &str) -> Sequence {
    Sequence::from_ron(text, Path::new("report.ron"), &Overrides::default()).unwrap()
}

fn report(text: &str) -> SequenceReport {
    SequenceReport::new(&sequence(text), None).unwrap()
}

fn report_of_frames(text: &str, frames: &str) -> SequenceReport {
    SequenceReport::new(&sequence(text), Some(frames.parse().unwrap())).unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1.0)
}

#[track_caller]
fn assert_at(at: At, value: f64, frame: u32) {
    assert!(
        close(at.value, value) && at.frame == frame,
        "{at:?}, expected {value} at frame {frame}"
    );
}

#[test]
fn a_turntables_extent_is_its_radius_elevation_and_share_of_the_turns() {
    // 10 frames of half a turn clockwise: frame 10 would be 180° on, so frame 9 is 162°.
    let (radius, elevation, start, turns, frames) = (12.0, 20.0_f64, 30.0_f64, 0.5, 10);
    let r = report(&format!(
        "(frames: {frames}, scene: (sky: Black),
          camera: (turntable: (radius: {radius}, elevation: {elevation}, start_azimuth: {start},
                               turns: {turns}, direction: Clockwise)),
          outputs: [Png(path: \"t.png\")])"
    ));
    let camera = r.camera;
    let swept = -360.0 * turns * f64::from(frames - 1) / f64::from(frames);
    assert!(
        close(camera.azimuth_swept, swept),
        "{}",
        camera.azimuth_swept
    );
    assert_at(camera.radius.least, radius, 0);
    assert_at(camera.radius.greatest, radius, 0);
    assert_at(camera.elevation.least, elevation, 0);
    assert_at(camera.elevation.greatest, elevation, 0);
    // Spherical to Cartesian with y up and the azimuth counter-clockwise from +x seen from +y.
    let (e, a) = (elevation.to_radians(), start.to_radians());
    let expected = radius * DVec3::new(e.cos() * a.cos(), e.sin(), -e.cos() * a.sin());
    assert!(
        (camera.start - expected).length() < 1e-9,
        "{}",
        camera.start
    );
    let a = (start + swept).to_radians();
    let expected = radius * DVec3::new(e.cos() * a.cos(), e.sin(), -e.cos() * a.sin());
    assert!((camera.end - expected).length() < 1e-9, "{}", camera.end);
    assert_eq!(camera.last_frame, frames - 1);
}

#[test]
fn an_inclined_orbit_reaches_its_lowest_point_half_a_turn_on() {
    let r = report(
        "(frames: 120, scene: (sky: Black), camera: (orbit: (radius: 10.0, inclination: 10.0)),
          outputs: [Png(path: \"o.png\")])",
    );
    assert_at(r.camera.elevation.greatest, 10.0, 0);
    assert_at(r.camera.elevation.least, -10.0, 60);
    // The last frame is 3° short of a full turn along the tilted circle, at
    // atan2(sin θ, cos θ cos i) from the start's azimuth seen from +y.
    let (theta, tilt) = (std::f64::consts::TAU * 119.0 / 120.0, 10.0_f64.to_radians());
    let short = theta.sin().atan2(theta.cos() * tilt.cos()).to_degrees();
    let swept = r.camera.azimuth_swept;
    assert!(close(swept, 360.0 + short), "{swept}");
}

#[test]
fn a_free_fall_goes_at_sqrt_of_one_over_r_and_the_static_shift_follows_the_radius() {
    let r = report(
        "(frames: 30, camera: (position: (0.0, 0.0, -30.0), dolly: (from: 30.0, to: 2.0),
                               motion: FreeFall, compare_motion: Adiabatic),
          outputs: [Png(path: \"f.png\", layout: SideBySide)])",
    );
    let [fall, resting] = r.motions[..] else {
        panic!("{:?}", r.motions)
    };
    assert_eq!(
        (fall.comparison, fall.motion),
        (false, CameraMotion::FreeFall)
    );
    assert_at(fall.speed.least, (1.0 / 30.0_f64).sqrt(), 0);
    assert_at(fall.speed.greatest, (1.0 / 2.0_f64).sqrt(), 29);
    assert_eq!(resting.motion, CameraMotion::Adiabatic);
    assert!(resting.comparison);
    assert_eq!(
        (resting.speed.least.value, resting.speed.greatest.value),
        (0.0, 0.0)
    );
    let SkyShift::On { static_shift } = r.sky_shift else {
        panic!("{:?}", r.sky_shift)
    };
    let shift = |r: f64| 1.0 / (1.0 - 1.0 / r).sqrt();
    assert_at(static_shift.least, shift(30.0), 0);
    assert_at(static_shift.greatest, shift(2.0), 29);
    assert_eq!(r.views, Views::Comparison);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}

#[test]
fn a_circular_orbit_goes_at_its_orbital_speed_in_the_gravity_given() {
    // Half gravity: s = 0.5, v = sqrt(s / (2 (r − s))).
    let r = report(
        "(frames: 4, scene: (sky: Black), camera: (orbit: (radius: 6.0), motion: CircularOrbit()),
          animate: (keys: [(frame: 0, gravity: 0.5)]),
          outputs: [Png(path: \"c.png\")])",
    );
    let speed = (0.5_f64 / (2.0 * (6.0 - 0.5))).sqrt();
    assert_at(r.motions[0].speed.least, speed, 0);
    assert_at(r.motions[0].speed.greatest, speed, 0);
    assert_eq!(
        (r.gravity.least, r.gravity.greatest),
        (0.5, 0.5),
        "{:?}",
        r.gravity
    );
}

#[test]
fn the_sky_shift_is_off_or_has_no_light_to_shift() {
    let off = report("(scene: (sky_shift: false), outputs: [Png(path: \"s.png\")])");
    assert_eq!(off.sky_shift, SkyShift::Off);
    let black = report("(scene: (sky: Black), outputs: [Png(path: \"s.png\")])");
    assert_eq!(black.sky_shift, SkyShift::NoLight);
}

#[test]
fn the_timing_is_exact_and_names_the_ntsc_rate_a_decimal_resembles() {
    let r =
        report("(frames: 150, fps: 29.97, scene: (sky: Black), outputs: [Png(path: \"n.png\")])");
    assert_eq!(r.timing.frames, 150);
    assert_eq!(
        (r.timing.fps.numerator(), r.timing.fps.denominator()),
        (2997, 100)
    );
    assert!(close(r.timing.seconds, 150.0 * 100.0 / 2997.0));
    let ntsc = r.timing.ntsc.unwrap();
    assert_eq!((ntsc.numerator(), ntsc.denominator()), (30000, 1001));
    let exact = report(
        "(frames: 2, fps: (30000, 1001), scene: (sky: Black), outputs: [Png(path: \"n.png\")])",
    );
    assert_eq!(exact.timing.ntsc, None);
}

fn paths(files: &[Files]) -> Vec<(PathBuf, PathBuf)> {
    files
        .iter()
        .map(|f| (f.first.clone(), f.last.clone()))
        .collect()
}

fn pair(first: String, last: String) -> (PathBuf, PathBuf) {
    (PathBuf::from(first), PathBuf::from(last))
}

#[test]
fn the_files_of_a_range_are_numbered_from_each_outputs_start_number() {
    let text = "(frames: 20, scene: (sky: Black),
                 outputs: [Png(path: \"out/shot.####.png\", start_number: 1),
                           Exr(path: \"out/pass_###.exr\", start_number: 100),
                           Gif(path: \"out/shot.gif\")])";
    let (start, end) = (10, 12);
    let r = report_of_frames(text, &format!("{start}..{end}"));
    let [png, exr, gif] = &r.outputs[..] else {
        panic!("{:?}", r.outputs)
    };
    // Frame f is file number start_number + f, with as many digits as the path has #s.
    let png_name = |frame: u32| format!("out/shot.{:04}.png", 1 + frame);
    let exr_name = |frame: u32| format!("out/pass_{:03}.exr", 100 + frame);
    assert_eq!(paths(&png.files), [pair(png_name(0), png_name(19))]);
    let range = png.range.as_ref().unwrap();
    assert_eq!(range.frames, start..end);
    assert_eq!(
        paths(&range.files),
        [pair(png_name(start), png_name(end - 1))]
    );
    let range = exr.range.as_ref().unwrap();
    assert_eq!(
        paths(&range.files),
        [pair(exr_name(start), exr_name(end - 1))]
    );
    // A GIF of part of the frames is one file named for them.
    assert_eq!(gif.one_file, Some(OneFile::Gif));
    let part = format!("out/shot.frames-{start}-{end}.gif");
    assert_eq!(
        paths(&gif.range.as_ref().unwrap().files),
        [pair(part.clone(), part)]
    );
    // The whole sequence writes the GIF under its own name, and no range was asked of this one.
    let whole = report(text);
    let name = "out/shot.gif".to_string();
    assert_eq!(paths(&whole.outputs[2].files), [pair(name.clone(), name)]);
    assert!(whole.outputs.iter().all(|o| o.range.is_none()));
}

#[test]
fn a_range_past_the_last_frame_is_refused_naming_the_flag() {
    let s = sequence("(frames: 20, scene: (sky: Black), outputs: [Png(path: \"x.png\")])");
    let error = SequenceReport::new(&s, Some("15..=20".parse().unwrap())).unwrap_err();
    let Error::Invalid { file, field, rule } = &error else {
        panic!("{error}")
    };
    assert_eq!(
        (file.as_path(), field.as_str()),
        (Path::new("report.ron"), "--frames")
    );
    assert_eq!(rule, "the sequence has frames 0 to 19, got 15..21");
    assert_eq!(s.frame_range(Some("19".parse().unwrap())).unwrap(), 19..20);
    assert_eq!(s.frame_range(None).unwrap(), 0..20);
}

#[test]
fn a_png_sequence_gets_an_ffmpeg_command_per_image_and_a_still_none() {
    let r = report(
        "(frames: 3, scene: (sky: Black), camera: (stereo: (baseline: 0.3)),
          outputs: [Png(path: \"out/s.png\", layout: Separate, start_number: 7),
                    Png(path: \"out/still.png\")])",
    );
    assert_eq!(r.views, Views::Stereo { baseline: 0.3 });
    let inputs: Vec<&str> = r.outputs[0]
        .ffmpeg
        .iter()
        .map(|c| c.input.as_str())
        .collect();
    assert_eq!(inputs, ["out/s.left.%04d.png", "out/s.right.%04d.png"]);
    let command = &r.outputs[0].ffmpeg[0];
    assert_eq!(command.start_number, 7);
    assert_eq!(command.output, "out/s.left.mp4");
    assert_eq!(
        command.to_string(),
        "ffmpeg -framerate 24 -start_number 7 -i out/s.left.%04d.png \
         -vf pad=ceil(iw/2)*2:ceil(ih/2)*2 -c:v libx264 -pix_fmt yuv420p -crf 18 out/s.left.mp4"
    );
    let files = paths(&r.outputs[0].files);
    assert_eq!(
        files,
        [
            pair("out/s.left.0007.png".into(), "out/s.left.0009.png".into()),
            pair("out/s.right.0007.png".into(), "out/s.right.0009.png".into())
        ]
    );
    let still = report("(scene: (sky: Black), outputs: [Png(path: \"out/still.png\")])");
    assert!(still.outputs[0].ffmpeg.is_empty());
    // Files with no stem before the number make `video.mp4` in their folder.
    let bare = report("(frames: 2, scene: (sky: Black), outputs: [Png(path: \"out/####.png\")])");
    assert_eq!(bare.outputs[0].ffmpeg[0].output, "out/video.mp4");
}

#[test]
fn a_video_is_padded_to_even_sides_and_a_fast_gif_plays_at_its_delays_rate() {
    let r = report(
        "(frames: 5, fps: 60, resolution: (41, 25), scene: (sky: Black),
          outputs: [Mp4(path: \"v.mp4\", quality: 0), Gif(path: \"g.gif\")])",
    );
    let video = r.outputs[0].video.unwrap();
    assert_eq!(
        (video.encoder, video.crf, video.size, video.padded),
        ("libx264", 0, (41, 25), (42, 26))
    );
    // Delays of 100/60 cs round to 2 each (the least): 5 frames in 10 cs, 50 fps.
    let rate = r.outputs[1].gif_rate.unwrap();
    assert!(close(rate.plays_at, 50.0), "{rate:?}");
    let slow = report("(frames: 5, fps: 24, scene: (sky: Black), outputs: [Gif(path: \"g.gif\")])");
    assert_eq!(slow.outputs[0].gif_rate, None);
}

#[test]
fn a_free_fall_on_a_path_that_climbs_is_warned_of_with_the_frames_it_climbs() {
    // Keys at r = 10, 20, 5, 8: out over frames 0–3, in over 3–6, out over 6–9.
    let text = |motion: &str| {
        format!(
            "(frames: 10, scene: (sky: Black),
              camera: (motion: {motion}, keys: [
                  (frame: 0, position: Spherical(r: 10.0, polar: 80.0, azimuth: 0.0), interpolation: Linear),
                  (frame: 3, position: Spherical(r: 20.0, polar: 80.0, azimuth: 0.0), interpolation: Linear),
                  (frame: 6, position: Spherical(r: 5.0, polar: 80.0, azimuth: 0.0), interpolation: Linear),
                  (frame: 9, position: Spherical(r: 8.0, polar: 80.0, azimuth: 0.0), interpolation: Linear)]),
              outputs: [Png(path: \"w.png\")])"
        )
    };
    let warned = report(&text("FreeFall"));
    let expected = Warning::FreeFallOutwards {
        field: "camera.motion",
        stretches: vec![(0, 3), (6, 9)],
    };
    assert_eq!(warnings(&sequence(&text("FreeFall"))), warned.warnings);
    assert_eq!(warned.warnings, [expected]);
    let words = warned.warnings[0].to_string();
    assert!(
        words.contains("from frame 0 to frame 3 and from frame 6 to frame 9"),
        "{words}"
    );
    assert!(report(&text("Adiabatic")).warnings.is_empty());
}

#[test]
fn a_free_falling_comparison_observer_is_warned_of_by_its_own_field() {
    let r = report(
        "(frames: 3, scene: (sky: Black),
          camera: (position: (0.0, 0.0, -5.0), dolly: (from: 5.0, to: 9.0), compare_motion: FreeFall),
          outputs: [Png(path: \"w.png\", layout: SideBySide)])",
    );
    assert_eq!(
        r.warnings,
        [Warning::FreeFallOutwards {
            field: "camera.compare_motion",
            stretches: vec![(0, 2)],
        }]
    );
    // A path that only comes in, or holds its radius, is no climb.
    assert!(
        report(
            "(frames: 3, scene: (sky: Black),
              camera: (position: (0.0, 0.0, -9.0), dolly: (from: 9.0, to: 5.0), motion: FreeFall),
              outputs: [Png(path: \"w.png\")])"
        )
        .warnings
        .is_empty()
    );
    assert!(outward_stretches(&[10.0, 10.0 + 1e-12, 10.0]).is_empty());
}

#[test]
fn stretches_past_the_fourth_are_counted() {
    let warning = Warning::FreeFallOutwards {
        field: "camera.motion",
        stretches: (0..6).map(|i| (2 * i, 2 * i + 1)).collect(),
    };
    let words = warning.to_string();
    assert!(
        words.contains(
            "from frame 0 to frame 1, from frame 2 to frame 3, from frame 4 to frame 5, \
             from frame 6 to frame 7 and 2 more times;"
        ),
        "{words}"
    );
}
