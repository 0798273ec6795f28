//! The command line end to end: the example files, outputs read back by the `image` crate's
//! PNG decoder, and errors for bad input.

use std::path::{Path, PathBuf};

use lensing::internals::sequence::{Overrides, Sequence};

use crate::common::harness::{Scratch, lensing, ron_files};
use crate::common::media::{gif_frames, probe, value};
use crate::common::oracle::run_tool;

fn example_files() -> Vec<PathBuf> {
    ron_files("sequences")
}

#[test]
fn every_example_file_parses_and_validates() {
    let files = example_files();
    assert!(files.len() >= 2);
    for file in files {
        if let Err(e) = Sequence::load(&file, &Overrides::default()) {
            panic!("{}: {e}", file.display());
        }
    }
}

#[test]
fn every_measurement_scene_parses_and_validates() {
    let files = ron_files("benches/scenes");
    assert_eq!(files.len(), 7, "{files:?}");
    for file in files {
        if let Err(e) = Sequence::load(&file, &Overrides::default()) {
            panic!("{}: {e}", file.display());
        }
    }
}

/// Every file below `dir`, recursively, but the hidden lock and manifest files of a render.
fn files_below(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let hidden = path
            .file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with('.'));
        if path.is_dir() {
            files.extend(files_below(&path));
        } else if !hidden {
            files.push(path);
        }
    }
    files
}

/// Whether the example `file` writes a video, which needs ffmpeg.
fn writes_video(file: &Path) -> bool {
    let text = std::fs::read_to_string(file).unwrap();
    text.contains("Mp4(") || text.contains("Webm(")
}

/// Decodes a written file with a decoder this project did not write; returns its size.
fn decoded_size(path: &Path) -> (u32, u32) {
    match path.extension().and_then(|e| e.to_str()) {
        Some("mp4" | "webm") => {
            let fields = probe(path).expect("ffprobe is installed where ffmpeg is");
            let number = |key| value(&fields, key).parse().expect("a number");
            (number("width"), number("height"))
        }
        Some("png") => {
            let image = image::open(path).expect("the PNG decodes");
            (image.width(), image.height())
        }
        Some("gif") => {
            let file = std::fs::File::open(path).unwrap();
            let decoder = gif::DecodeOptions::new()
                .read_info(file)
                .expect("the GIF decodes");
            (u32::from(decoder.width()), u32::from(decoder.height()))
        }
        Some("exr") => {
            let meta = exr::meta::MetaData::read_from_file(path, true).expect("the EXR decodes");
            let size = meta.headers[0].layer_size;
            (size.0 as u32, size.1 as u32)
        }
        other => panic!("unexpected output {other:?} at {}", path.display()),
    }
}

/// The number of frames in the GIF or the video at `path`, as the gif crate or ffprobe
/// decodes them.
fn decoded_frames(path: &Path) -> usize {
    if path.extension().is_some_and(|e| e == "gif") {
        return gif_frames(path);
    }
    let fields = probe(path).expect("ffprobe is installed where ffmpeg is");
    value(&fields, "nb_read_frames")
        .parse()
        .expect("a frame count")
}

#[test]
fn every_example_renders_small_into_readable_files() {
    let files = example_files();
    assert!(files.len() >= 2);
    for file in files {
        let stem = file.file_stem().unwrap().to_string_lossy().into_owned();
        if writes_video(&file) && run_tool("ffmpeg", &["-hide_banner", "-version"]).is_none() {
            continue;
        }
        // Its first two frames (a still's one): a GIF or a video of part of the frames is
        // written under its own name, NAME.frames-0-2.EXT (FORMAT.md, on --frames).
        let sequence = Sequence::load(&file, &Overrides::default()).unwrap();
        let frames = 0..sequence.frames().min(2);
        let dir = Scratch::new(&format!("example-{stem}"));
        lensing(["render"])
            .arg(&file)
            .args(["--resolution", "32x24", "--samples", "1"])
            .arg("--frames")
            .arg(format!("0..{}", frames.end))
            .dir(dir.path())
            .ok();
        let mut expected: Vec<PathBuf> = Vec::new();
        for output in sequence.outputs_for(&frames) {
            if output.kind().is_sequence_wide() {
                expected.extend(output.files(0));
            } else {
                expected.extend(frames.clone().flat_map(|index| output.files(index)));
            }
        }
        let mut expected: Vec<PathBuf> = expected.iter().map(|f| dir.join(f)).collect();
        let mut written = files_below(dir.path());
        expected.sort();
        written.sort();
        assert_eq!(written, expected, "{stem}: the files written");
        for path in written {
            let (w, h) = decoded_size(&path);
            // One view, two side by side, or a comparison's two with its 2-pixel gutter.
            assert!(
                (w, h) == (32, 24) || (w, h) == (64, 24) || (w, h) == (66, 24),
                "{}: {w}x{h}",
                path.display()
            );
            let name = path.file_name().unwrap().to_string_lossy();
            if ["gif", "mp4", "webm"].iter().any(|e| name.ends_with(e)) {
                assert_eq!(decoded_frames(&path), frames.len(), "{}", path.display());
                if sequence.frames() > 2 {
                    assert!(name.contains(".frames-0-2."), "{}", path.display());
                }
            }
        }
    }
}

#[test]
fn preview_renders_small_beside_the_real_output() {
    let dir = Scratch::new("preview");
    let out = dir.join("shot.png");
    lensing(["render", "sequences/gridded.ron", "--resolution", "160x120"])
        .arg("--output")
        .arg(&out)
        .arg("--preview")
        .ok();
    assert!(!out.exists());
    let image = image::open(dir.join("shot.preview.png")).unwrap();
    assert_eq!((image.width(), image.height()), (40, 30));
}

#[test]
fn a_misspelt_field_is_refused_with_exit_code_2_and_nothing_is_written() {
    let dir = Scratch::new("bad");
    let out = dir.join("never.png");
    let file = dir.write(
        "bad.ron",
        format!(
            "(camera: (position: (0.0, 0.0, -10.0), fovv: 40.0), outputs: [Png(path: {out:?})])"
        ),
    );
    let stderr = lensing(["render"])
        .arg(&file)
        .refused(2, "did you mean `fov`?");
    assert!(stderr.contains("bad.ron:1:"), "{stderr}");
    assert!(!out.exists());
}

#[test]
fn an_observer_inside_the_horizon_is_refused() {
    let dir = Scratch::new("inside");
    let file = dir.write(
        "inside.ron",
        "(camera: (position: (0.0, 0.5, 0.0), look_at: (0.0, 0.0, 1.0)), outputs: [Png(path: \"x.png\")])",
    );
    let stderr = lensing(["check"])
        .arg(&file)
        .refused(2, "outside the horizon");
    assert!(stderr.contains("camera.position"), "{stderr}");
}

#[test]
fn check_describes_the_default_scene() {
    let result = lensing(["check", "sequences/default.ron"]).ok();
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(
        stdout.contains("valid") && stdout.contains("1024x768"),
        "{stdout}"
    );
}

#[test]
fn check_shows_that_a_blackbody_disk_turns_bloom_on() {
    let result = lensing(["check", "sequences/blackbody.ron"]).ok();
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(
        stdout.contains("filmic") && stdout.contains("bloom 0.1"),
        "{stdout}"
    );
    let result = lensing(["check", "sequences/default.ron"]).ok();
    assert!(String::from_utf8_lossy(&result.stdout).contains("no bloom"));
}

/// Writes a uniform 8-bit PNG of `rgb` at `path` with the image crate.
fn uniform_png(path: &Path, rgb: [u8; 3]) {
    image::RgbImage::from_pixel(16, 8, image::Rgb(rgb))
        .save(path)
        .unwrap();
}

#[test]
fn image_sky_and_image_disk_render_from_files_beside_the_ron_file() {
    let dir = Scratch::new("textures");
    uniform_png(&dir.join("sky.png"), [200, 0, 0]);
    uniform_png(&dir.join("disk.png"), [0, 200, 0]);
    let out = dir.join("out.png");
    let ron = format!(
        "(resolution: (64, 48), camera: (position: (0.0, 3.0, -12.0)),
          scene: (sky_shift: false, sky: Image(path: \"sky.png\"), disk: (inner: 3.0, outer: 8.0, shading: Image(path: \"disk.png\"))),
          tracer: Integrate, integrator: (scheme: Rk4(step: 0.02)),
          outputs: [Png(path: {:?}, compression: Fast)])",
        out.to_str().unwrap()
    );
    let file = dir.write("shot.ron", ron);
    lensing(["render"]).arg(&file).ok();
    let image = image::open(&out).unwrap().to_rgb8();
    // A uniform sky stays uniform under lensing (surface brightness is conserved).
    assert_eq!(image.get_pixel(0, 0).0, [200, 0, 0]);
    let greens = image.pixels().filter(|p| p.0 == [0, 200, 0]).count();
    assert!(greens > 100, "only {greens} disk pixels");
}

#[test]
fn a_missing_texture_is_refused_naming_the_field_and_the_file() {
    let dir = Scratch::new("missing");
    let file = dir.write(
        "shot.ron",
        "(camera: (position: (0.0, 1.0, -10.0)), scene: (sky: Image(path: \"nowhere.hdr\")), outputs: [Png(path: \"x.png\")])",
    );
    let stderr = lensing(["render"]).arg(&file).refused(2, "nowhere.hdr");
    assert!(stderr.contains("scene.sky.path"), "{stderr}");
}

#[test]
fn check_says_at_what_rate_a_gif_above_50_fps_really_plays() {
    let dir = Scratch::new("gif-rate");
    let file = dir.write(
        "fast.ron",
        "(frames: 10, fps: 60.0, outputs: [Gif(path: \"out/fast.gif\")])",
    );
    let result = lensing(["check"]).arg(&file).ok();
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(
        stdout.contains("plays at 50.00 fps, not 60 fps"),
        "{stdout}"
    );
    let file = dir.write(
        "normal.ron",
        "(frames: 10, fps: 24.0, outputs: [Gif(path: \"out/normal.gif\")])",
    );
    let result = lensing(["check"]).arg(&file).ok();
    assert!(!String::from_utf8_lossy(&result.stdout).contains("plays at"));
}

/// A two-frame sequence at 32x24 writing a numbered PNG sequence into `dir`.
fn tiny_sequence(dir: &Scratch) -> PathBuf {
    dir.write(
        "tiny.ron",
        format!(
            "(frames: 2, resolution: (64, 48), samples: 1,
              camera: (orbit: (radius: 12.0, inclination: 10.0)),
              scene: (disk: (inner: 3.0, outer: 9.0)),
              outputs: [Png(path: {:?})])",
            dir.join("t.####.png")
        ),
    )
}

#[test]
fn quiet_prints_nothing_on_a_successful_render() {
    let dir = Scratch::new("quiet");
    let file = tiny_sequence(&dir);
    let result = lensing(["render", "--quiet"]).arg(&file).ok();
    assert!(result.stdout.is_empty() && result.stderr.is_empty());
    assert!(dir.join("t.0001.png").is_file() && dir.join("t.0002.png").is_file());
    // Without it, the summary names the files written.
    let result = lensing(["render"]).arg(&file).ok();
    assert!(String::from_utf8_lossy(&result.stderr).contains("wrote "));
}

#[test]
fn quiet_check_prints_nothing_for_a_valid_file_and_still_refuses_a_bad_one() {
    let result = lensing(["check", "sequences/default.ron", "-q"]).ok();
    assert!(result.stdout.is_empty() && result.stderr.is_empty());
    let dir = Scratch::new("quiet-bad");
    let file = dir.write("bad.ron", "(frames: 0, outputs: [Png(path: \"x.png\")])");
    lensing(["--quiet", "check"])
        .arg(&file)
        .refused(2, "frames");
}

#[test]
fn verbose_prints_the_tracer_each_table_built_and_each_frame() {
    let dir = Scratch::new("verbose");
    let file = tiny_sequence(&dir);
    let result = lensing(["render", "--verbose"]).arg(&file).ok();
    let stderr = String::from_utf8_lossy(&result.stderr);
    for expected in [
        "tracer: auto",
        "Dormand–Prince",
        "built the ray table for r = 12.0000, gravity 1 in ",
        "frame 0: ",
        "frame 1: ",
        "Mrays/s (table)",
    ] {
        assert!(stderr.contains(expected), "no {expected} in:\n{stderr}");
    }
    // An orbit keeps its radius: one table serves both frames.
    assert_eq!(stderr.matches("built the ray table").count(), 1, "{stderr}");
    // A view of fewer rays than a table pays for is traced on the orbit legs, no table made.
    let result = lensing(["render", "--verbose", "--resolution", "32x24"])
        .arg(&file)
        .ok();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("Mrays/s (orbit legs)"), "{stderr}");
    assert!(!stderr.contains("built the ray table"), "{stderr}");
}

#[test]
fn quiet_and_verbose_together_are_a_usage_error() {
    lensing(["render", "sequences/default.ron", "--quiet", "--verbose"])
        .refused(2, "cannot be used with");
    lensing(["--verbose", "check", "sequences/default.ron", "--quiet"])
        .refused(2, "cannot be used with");
}

#[test]
fn check_frames_names_the_files_a_range_writes_from_the_start_number() {
    let dir = Scratch::new("check-frames");
    let file = dir.write(
        "shot.ron",
        "(frames: 20, outputs: [Png(path: \"out/shot.####.png\", start_number: 1),
                                Exr(path: \"out/pass_###.exr\", start_number: 100),
                                Gif(path: \"out/shot.gif\")])",
    );
    let result = lensing(["check"])
        .arg(&file)
        .args(["--frames", "10..12"])
        .ok();
    let stdout = String::from_utf8_lossy(&result.stdout);
    for expected in [
        "frames 10..12 write out/shot.0011.png … out/shot.0012.png",
        "frames 10..12 write out/pass_110.exr … out/pass_111.exr",
        "frames 10..12 write out/shot.frames-10-12.gif, one GIF of those 2 frames",
    ] {
        assert!(stdout.contains(expected), "no {expected} in:\n{stdout}");
    }
    let result = lensing(["check"]).arg(&file).args(["--frames", "19"]).ok();
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(
        stdout.contains("frame 19 writes out/shot.0020.png\n"),
        "{stdout}"
    );
    let stderr = lensing(["check"])
        .arg(&file)
        .args(["--frames", "15..=20"])
        .refused(2, "the sequence has frames 0 to 19, got 15..21");
    assert!(stderr.contains("--frames"), "{stderr}");
}

#[test]
fn completions_write_a_script_for_each_shell_and_refuse_an_unknown_one() {
    let result = lensing(["completions", "bash"]).ok();
    let script = String::from_utf8_lossy(&result.stdout);
    for word in ["render", "check", "--resume", "completions"] {
        assert!(script.contains(word), "no {word} in the bash script");
    }
    // Fish spells long options `-l resume`.
    for shell in ["zsh", "fish", "elvish", "powershell"] {
        let result = lensing(["completions", shell]).ok();
        assert!(
            String::from_utf8_lossy(&result.stdout).contains("resume"),
            "{shell}"
        );
    }
    lensing(["completions", "tcsh"]).refused(2, "invalid value 'tcsh'");
}

#[test]
fn a_free_fall_on_a_path_that_climbs_is_warned_of_and_still_renders() {
    let dir = Scratch::new("free-fall-climbs");
    let file = dir.write(
        "climb.ron",
        "(frames: 3, resolution: (8, 6), samples: 1, scene: (sky: Black),
          camera: (position: (0.0, 0.0, -5.0), dolly: (from: 5.0, to: 9.0), motion: FreeFall),
          outputs: [Png(path: \"out/c.####.png\")])",
    );
    let warning = "warning: camera.motion is FreeFall, a fall inwards from rest at infinity, \
                   but the camera path moves outwards from frame 0 to frame 2;";
    let check = lensing(["check"]).arg(&file).dir(dir.path()).ok();
    let stdout = String::from_utf8_lossy(&check.stdout);
    assert!(stdout.contains(&format!("\n  {warning}")), "{stdout}");
    let render = lensing(["render"]).arg(&file).dir(dir.path()).ok();
    let stderr = String::from_utf8_lossy(&render.stderr);
    assert!(stderr.contains(warning), "{stderr}");
    for number in 1..=3 {
        assert!(dir.join(format!("out/c.{number:04}.png")).is_file());
    }
    let quiet = lensing(["check", "-q"]).arg(&file).dir(dir.path()).ok();
    assert!(quiet.stdout.is_empty() && quiet.stderr.is_empty());
}

/// `command` run with its standard output to `stdout`; its exit code and standard error.
fn with_stdout(command: &[&str], stdout: std::process::Stdio) -> (Option<i32>, String) {
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_lensing"))
        .args(command)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(stdout)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    (output.status.code(), stderr)
}

#[test]
#[cfg(target_os = "linux")]
fn a_failed_write_to_standard_output_fails_the_command() {
    for command in [
        &["check", "sequences/default.ron"][..],
        &["completions", "zsh"][..],
    ] {
        let full = std::fs::File::create("/dev/full").expect("/dev/full exists on Linux");
        let (code, stderr) = with_stdout(command, full.into());
        assert_eq!(code, Some(1), "{command:?}: {stderr}");
        assert!(
            stderr.contains("cannot write to standard output") && stderr.contains("space"),
            "{command:?}: {stderr}"
        );
    }
}

#[test]
fn a_reader_that_stops_early_is_not_an_error() {
    // A pipe whose reading end is closed before anything is written: as `| head -0`.
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_lensing"))
        .args(["completions", "bash"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");
}

/// The threads of a render held after its first frame (Linux: its /proc task entries).
#[cfg(target_os = "linux")]
fn threads_of_render(dir: &Scratch, threads: u32) -> usize {
    let file = tiny_sequence(dir);
    let held = lensing(["render", "--threads", &threads.to_string()])
        .arg(&file)
        .spawn_held(0, dir.join(format!("hold{threads}")));
    let count = std::fs::read_dir(format!("/proc/{}/task", held.id()))
        .expect("the held render's tasks")
        .count();
    held.release();
    count
}

#[cfg(target_os = "linux")]
#[test]
fn threads_sets_the_worker_pool_before_the_file_is_checked() {
    // The file's checks run on the worker pool: were it started before `--threads` is
    // read, every render would have one worker per core whatever it asked.
    let dir = Scratch::new("threads");
    let (one, eight) = (threads_of_render(&dir, 1), threads_of_render(&dir, 8));
    assert_eq!(
        eight - one,
        7,
        "{one} threads with --threads 1, {eight} with --threads 8"
    );
}

#[test]
fn bench_times_the_speed_targets_as_whole_processes() {
    let output = lensing(["bench", "--runs", "1", "--quality", "32x24"]).ok();
    let stdout = String::from_utf8_lossy(&output.stdout);
    for name in [
        "default.ron 1024x786, 1 sample",
        "turntable_1080.ron (24 frames 1920x1080)",
        "orbit.ron 640x360, 1 sample (120-frame GIF)",
    ] {
        let line = stdout
            .lines()
            .find(|line| line.contains(name))
            .unwrap_or_else(|| panic!("no row {name} in:\n{stdout}"));
        let seconds: f64 = line[line.find(name).unwrap() + name.len()..]
            .trim()
            .trim_end_matches(" s")
            .parse()
            .unwrap_or_else(|_| panic!("no time in {line:?}"));
        assert!(seconds > 0.0, "{line}");
    }
}

#[test]
fn a_render_logging_to_a_file_writes_a_progress_line_every_few_seconds() {
    let dir = Scratch::new("log-lines");
    let file = dir.write(
        "shot.ron",
        "(frames: 6, resolution: (96, 72), samples: 4,
          camera: (orbit: (radius: 12.0)),
          outputs: [Png(path: \"out/f.####.png\")])",
    );
    // Standard error is a pipe here, as in a batch job's log: no bar, lines instead.
    let log = |extra: &[&str]| {
        let output = lensing(["render"])
            .args(extra.iter().copied())
            .arg(&file)
            .dir(dir.path())
            .env("LENSING_LOG_EVERY", "0.02")
            .ok();
        String::from_utf8_lossy(&output.stderr).into_owned()
    };
    let stderr = log(&[]);
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("progress: "))
        .collect();
    assert!(lines.len() >= 2, "{stderr}");
    for line in &lines {
        assert!(line.contains(" of 6 frames ("), "{line}");
        assert!(line.contains(" frames/s, "), "{line}");
        assert!(
            line.ends_with(" left") || line.ends_with("not known yet"),
            "{line}"
        );
    }
    assert!(
        !stderr.contains('\r'),
        "no bar drawn into the log: {stderr:?}"
    );
    // --quiet writes none.
    std::fs::remove_dir_all(dir.join("out")).unwrap();
    assert!(!log(&["--quiet"]).contains("progress: "));
}

#[test]
fn output_switches_to_the_kind_its_extension_names() {
    let dir = Scratch::new("output-kind");
    let file = dir.write(
        "shot.ron",
        "(frames: 2, resolution: (20, 16), samples: 1, camera: (orbit: (radius: 12.0)),
          outputs: [Png(path: \"out/f.####.png\", start_number: 7)])",
    );
    // A PNG sequence written as EXR frames, numbered from the file's start_number.
    lensing(["--quiet", "render", "--output", "out/e.####.exr"])
        .arg(&file)
        .dir(dir.path())
        .ok();
    for n in [7, 8] {
        let exr = std::fs::read(dir.join(format!("out/e.{n:04}.exr"))).unwrap();
        assert_eq!(
            &exr[..4],
            [0x76, 0x2f, 0x31, 0x01],
            "OpenEXR's magic number"
        );
    }
    // And back to PNG under another name, with the same case rules as the file's.
    lensing(["--quiet", "render", "--output", "out/p.####.PNG"])
        .arg(&file)
        .dir(dir.path())
        .ok();
    let png = std::fs::read(dir.join("out/p.0007.PNG")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // A path of no kind's extension keeps the kind, which refuses it.
    lensing(["render", "--output", "out/x.jpg"])
        .arg(&file)
        .dir(dir.path())
        .refused(2, "this output's path must end in .png");
    // A numbered path for a GIF, which is one file, is refused as in the file.
    lensing(["render", "--output", "out/g.####.gif"])
        .arg(&file)
        .dir(dir.path())
        .refused(2, "takes no # frame number");
}
