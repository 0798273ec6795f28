//! MP4 and WebM outputs end to end: encoded by ffmpeg, read back with ffprobe (codec, frame
//! count, exact rate, duration, size, pixel format) and decoded by ffmpeg to compare with the
//! PNG of the same frame.

use std::path::Path;

use crate::common::harness::{Scratch, lensing};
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

/// ffprobe's `key=value` lines for the video stream of `file`, frames counted by decoding.
fn probe(file: &Path) -> Option<Vec<(String, String)>> {
    let out = run_tool(
        "ffprobe",
        &[
            "-v",
            "error",
            "-count_frames",
            "-select_streams",
            "v:0",
            "-show_entries",
            "stream=codec_name,width,height,pix_fmt,r_frame_rate,nb_read_frames:format=duration",
            "-of",
            "default=noprint_wrappers=1",
            file.to_str().unwrap(),
        ],
    )?;
    Some(
        out.lines()
            .filter_map(|line| line.split_once('='))
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect(),
    )
}

fn value<'a>(fields: &'a [(String, String)], key: &str) -> &'a str {
    fields.iter().find(|(k, _)| k == key).map_or_else(
        || panic!("ffprobe gave no {key}: {fields:?}"),
        |(_, v)| v.as_str(),
    )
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
    let dir = Scratch::new("video-interrupt");
    let file = dir.write(
        "slow.ron",
        "(frames: 40, resolution: (160, 120), samples: 2,
          camera: (turntable: (radius: 12.0, elevation: 12.0)),
          scene: (disk: (inner: 3.0, outer: 9.0), dust: (strength: 0.05)),
          tracer: Integrate,
          outputs: [Mp4(path: \"out/slow.mp4\"), Png(path: \"out/f.png\")])",
    );
    let child = lensing(["render"])
        .arg(&file)
        .args(["--threads", "1"])
        .dir(dir.path())
        .spawn();
    let out = dir.join("out");
    let started = std::time::Instant::now();
    let pngs = || {
        std::fs::read_dir(&out).map_or(0, |entries| {
            entries
                .filter(|e| is_finished_png(&e.as_ref().unwrap().file_name()))
                .count()
        })
    };
    while pngs() < 2 {
        assert!(
            started.elapsed().as_secs() < 120,
            "no frames after two minutes"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let pid = child.id().to_string();
    std::process::Command::new("kill")
        .args(["-INT", &pid])
        .status()
        .unwrap();
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(pngs() < 40, "the premise: the render was still running");
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    let names: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    let is_record = |n: &std::ffi::OsString| {
        let n = n.to_string_lossy();
        n.starts_with('.')
            && (n.ends_with(".lock") || n.ends_with(".manifest") || n.ends_with(".frames"))
    };
    assert!(
        names.iter().all(|n| is_finished_png(n) || is_record(n)),
        "only finished PNG frames (and the run's lock, manifest and kept frames) are left: \
         {names:?}"
    );
    assert!(
        stderr.contains("the frames rendered for it are kept in out/.slow.mp4.frames"),
        "{stderr}"
    );
    // --resume finishes the video from the kept frames and the rest.
    let resumed = lensing(["render", "--resume"])
        .arg(&file)
        .dir(dir.path())
        .ok();
    let said = String::from_utf8_lossy(&resumed.stderr);
    assert!(said.contains("skipped"), "{said}");
    let fields = probe(&out.join("slow.mp4")).expect("ffprobe reads the video");
    assert_eq!(value(&fields, "nb_read_frames"), "40");
    assert!(
        !out.join(".slow.mp4.frames").exists(),
        "kept frames left behind"
    );
}

/// A finished PNG frame, not a hidden temporary file.
fn is_finished_png(name: &std::ffi::OsStr) -> bool {
    let name = Path::new(name);
    name.extension().is_some_and(|e| e == "png") && !name.to_string_lossy().starts_with('.')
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
