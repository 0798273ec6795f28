//! MP4 and WebM outputs end to end: encoded by ffmpeg, read back with ffprobe (codec, frame
//! count, exact rate, duration, size, pixel format) and decoded by ffmpeg to compare with the
//! PNG of the same frame.

use std::path::Path;

use crate::common::harness::{Scratch, lensing, orbit_shot};
use crate::common::media::{probe, value};
use crate::common::oracle::run_tool;

/// Five frames of a turntable at NTSC's film rate, 41×25 (odd on both sides), as MP4 at
/// CRF 0, WebM at its default quality and a PNG sequence.
const SHOT: &str = "(
    frames: 5,
    fps: (24000, 1001),
    resolution: (41, 25),
    samples: 1,
    camera: (turntable: (radius: 12.0, elevation: 8.0, turns: 0.25)),
    outputs: [
        Mp4(path: \"out/shot.mp4\", quality: 0),
        Webm(path: \"out/shot.webm\"),
        Png(path: \"out/shot.png\"),
    ],
)";

/// Whether ffmpeg is installed (when it is not, the check is skipped and says so, or fails
/// when oracles are required).
fn ffmpeg_installed() -> bool {
    run_tool("ffmpeg", &["-hide_banner", "-version"]).is_some()
}

/// Mean absolute difference per channel between frame `index` of `video`, decoded by
/// ffmpeg, and the PNG `png` (the video's padding left out).
fn mean_difference(dir: &Scratch, video: &Path, index: u32, png: &Path) -> Option<f64> {
    let decoded = dir.join(format!("decoded{index}.png"));
    let select = format!("select=eq(n\\,{index})");
    run_tool(
        "ffmpeg",
        &[
            "-v",
            "error",
            "-y",
            "-i",
            video.to_str().unwrap(),
            "-vf",
            &select,
            "-frames:v",
            "1",
            decoded.to_str().unwrap(),
        ],
    )?;
    let decoded = image::open(&decoded).unwrap().to_rgb8();
    let expected = image::open(png).unwrap().to_rgb8();
    assert_eq!(decoded.dimensions(), (42, 26), "padded to even sides");
    let mut total = 0.0;
    for (x, y, pixel) in expected.enumerate_pixels() {
        let got = decoded.get_pixel(x, y);
        for c in 0..3 {
            total += (f64::from(got[c]) - f64::from(pixel[c])).abs();
        }
    }
    // The padding is black.
    for y in 0..26 {
        assert!(decoded.get_pixel(41, y).0.iter().all(|&v| v <= 2), "column");
    }
    for x in 0..42 {
        assert!(decoded.get_pixel(x, 25).0.iter().all(|&v| v <= 2), "row");
    }
    Some(total / f64::from(expected.width() * expected.height() * 3))
}

#[test]
fn videos_read_back_in_ffprobe_with_the_exact_rate_frames_and_size() {
    if !ffmpeg_installed() {
        return;
    }
    let dir = Scratch::new("video");
    let file = dir.write("shot.ron", SHOT);
    lensing(["render"]).arg(&file).dir(dir.path()).ok();
    for (name, codec) in [("shot.mp4", "h264"), ("shot.webm", "vp9")] {
        let Some(fields) = probe(&dir.join("out").join(name)) else {
            return;
        };
        assert_eq!(value(&fields, "codec_name"), codec, "{name}");
        assert_eq!(value(&fields, "width"), "42", "{name}: 41 padded to even");
        assert_eq!(value(&fields, "height"), "26", "{name}: 25 padded to even");
        assert_eq!(value(&fields, "pix_fmt"), "yuv420p", "{name}");
        assert_eq!(value(&fields, "r_frame_rate"), "24000/1001", "{name}");
        assert_eq!(value(&fields, "nb_read_frames"), "5", "{name}");
        let duration: f64 = value(&fields, "duration").parse().unwrap();
        let exact = 5.0 * 1001.0 / 24000.0;
        assert!(
            (duration - exact).abs() < 0.002,
            "{name}: {duration} s, not {exact} s"
        );
    }
    // Frame 3 of the video is the PNG of frame 3 (shot.0004.png), not its neighbour's.
    let video = dir.join("out/shot.mp4");
    let png = |number: u32| dir.join(format!("out/shot.{number:04}.png"));
    let Some(same) = mean_difference(&dir, &video, 3, &png(4)) else {
        return;
    };
    let other = mean_difference(&dir, &video, 3, &png(3)).unwrap();
    assert!(
        same < 1.0,
        "CRF 0 differs from the PNG by {same} on average"
    );
    assert!(
        other > 3.0 * same,
        "the neighbouring frame is as close ({other} against {same}): frames misaligned?"
    );
}

#[test]
fn a_separate_stereo_layout_writes_a_video_per_eye() {
    if !ffmpeg_installed() {
        return;
    }
    let dir = Scratch::new("video-stereo");
    let file = dir.write(
        "pair.ron",
        "(frames: 3, resolution: (32, 24), samples: 1,
          camera: (stereo: (baseline: 0.4)),
          outputs: [Mp4(path: \"out/pair.mp4\", layout: Separate),
                    Mp4(path: \"out/wide.mp4\")])",
    );
    lensing(["render"]).arg(&file).dir(dir.path()).ok();
    for (name, width) in [
        ("pair.left.mp4", "32"),
        ("pair.right.mp4", "32"),
        ("wide.mp4", "64"),
    ] {
        assert!(dir.join("out").join(name).is_file(), "{name} written");
        let Some(fields) = probe(&dir.join("out").join(name)) else {
            return;
        };
        assert_eq!(value(&fields, "width"), width, "{name}");
        assert_eq!(value(&fields, "nb_read_frames"), "3", "{name}");
    }
}

#[test]
fn without_ffmpeg_check_and_render_refuse_before_rendering() {
    let dir = Scratch::new("no-ffmpeg");
    let file = dir.write("shot.ron", SHOT);
    let empty = dir.join("empty-path");
    std::fs::create_dir(&empty).unwrap();
    for command in ["check", "render"] {
        let stderr = lensing([command])
            .arg(&file)
            .dir(dir.path())
            .env("PATH", &empty)
            .refused(2, "outputs[0]");
        assert!(stderr.contains("needs the ffmpeg program"), "{stderr}");
        assert!(stderr.contains("apt install ffmpeg"), "{stderr}");
    }
    assert!(!dir.join("out").exists(), "nothing was written");
}

#[test]
fn check_prints_the_encoded_size_and_the_exact_rate() {
    if !ffmpeg_installed() {
        return;
    }
    let dir = Scratch::new("video-check");
    let file = dir.write("shot.ron", SHOT);
    let out = lensing(["check"]).arg(&file).dir(dir.path()).ok();
    let stdout = String::from_utf8_lossy(&out.stdout);
    for expected in [
        "frames: 5 at 24000/1001 fps",
        "libx264 at CRF 0, yuv420p, 42x26, one black column and row added",
        "libvpx-vp9 at CRF 31",
        "output: out/shot.mp4",
        "-framerate 24000/1001",
    ] {
        assert!(stdout.contains(expected), "no \"{expected}\" in:\n{stdout}");
    }
}

#[cfg(unix)]
#[test]
fn ctrl_c_during_a_video_leaves_no_video_and_resume_finishes_it() {
    if !ffmpeg_installed() {
        return;
    }
    let outputs = "Mp4(path: \"out/slow.mp4\"), Png(path: \"out/f.png\")";
    let whole = Scratch::new("video-uninterrupted");
    orbit_shot(&whole, "slow", 5, (32, 24), outputs);
    lensing(["render", "slow.ron"]).dir(whole.path()).ok();
    let dir = Scratch::new("video-interrupt");
    let file = orbit_shot(&dir, "slow", 5, (32, 24), outputs);
    // Ctrl-C once frames 0 and 1 are done: the run stops before frame 2.
    let output = lensing(["render"])
        .arg(&file)
        .dir(dir.path())
        .spawn_held(1, dir.join("hold"))
        .interrupt();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    let out = dir.join("out");
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let (records, frames): (Vec<&String>, Vec<&String>) =
        names.iter().partition(|n| n.starts_with('.'));
    assert_eq!(frames, ["f.0001.png", "f.0002.png"], "the finished frames");
    assert!(
        records.iter().all(|n| [".lock", ".manifest", ".frames"]
            .iter()
            .any(|end| n.ends_with(end))),
        "besides them, only the run's lock, manifest and kept frames: {records:?}"
    );
    assert!(
        stderr.contains("the frames rendered for it are kept in out/.slow.mp4.frames"),
        "{stderr}"
    );
    // --resume finishes the video from the kept frames and the rest: the very video of an
    // uninterrupted run.
    let resumed = lensing(["render", "--resume"])
        .arg(&file)
        .dir(dir.path())
        .ok();
    let said = String::from_utf8_lossy(&resumed.stderr);
    assert!(said.contains("skipped 2 frames"), "{said}");
    let fields = probe(&out.join("slow.mp4")).expect("ffprobe reads the video");
    assert_eq!(value(&fields, "nb_read_frames"), "5");
    assert!(
        std::fs::read(out.join("slow.mp4")).unwrap()
            == std::fs::read(whole.join("out/slow.mp4")).unwrap(),
        "the resumed video differs from an uninterrupted one"
    );
    assert!(
        !out.join(".slow.mp4.frames").exists(),
        "kept frames left behind"
    );
}

#[test]
fn the_same_frames_make_the_same_video_bytes() {
    if !ffmpeg_installed() {
        return;
    }
    let [first, second] = ["video-bytes-1", "video-bytes-2"].map(|name| {
        let dir = Scratch::new(name);
        let file = dir.write("shot.ron", SHOT);
        lensing(["render"]).arg(&file).dir(dir.path()).ok();
        dir
    });
    for name in ["shot.mp4", "shot.webm"] {
        let read = |dir: &Scratch| std::fs::read(dir.join("out").join(name)).unwrap();
        assert!(
            read(&first) == read(&second),
            "{name} differs between two renders of the same file"
        );
    }
}

#[test]
fn a_dithered_video_carries_the_grain_of_the_dithered_png_of_each_frame() {
    if !ffmpeg_installed() {
        return;
    }
    // The shot, once with its MP4 and PNG dithered and once not.
    let render = |name: &str, dither: bool| {
        let dir = Scratch::new(name);
        let shot = SHOT
            .replace(
                "Mp4(path: \"out/shot.mp4\", quality: 0)",
                &format!("Mp4(path: \"out/shot.mp4\", quality: 0, dither: {dither})"),
            )
            .replace(
                "Png(path: \"out/shot.png\")",
                &format!("Png(path: \"out/shot.png\", dither: {dither})"),
            );
        assert!(shot.contains("dither"), "the shot has the outputs replaced");
        let file = dir.write("shot.ron", shot);
        lensing(["render"]).arg(&file).dir(dir.path()).ok();
        dir
    };
    let (grain, plain) = (render("video-dither", true), render("video-plain", false));
    let bytes = |dir: &Scratch, name: &str| std::fs::read(dir.join("out").join(name)).unwrap();
    assert_ne!(bytes(&grain, "shot.mp4"), bytes(&plain, "shot.mp4"));
    assert_ne!(
        bytes(&grain, "shot.0004.png"),
        bytes(&plain, "shot.0004.png")
    );
    // Frame 3 of the dithered video is the dithered PNG of frame 3, within a code on average,
    // as the undithered video is its PNG (above): the same grain went into both.
    let video = grain.join("out/shot.mp4");
    let Some(same) = mean_difference(&grain, &video, 3, &grain.join("out/shot.0004.png")) else {
        return;
    };
    assert!(same < 1.0, "CRF 0 differs from the dithered PNG by {same}");
}
