//! Runs that meet each other or earlier runs' files: a second render of the same outputs is
//! refused while the first runs, a `--frames` part never replaces a sequence-wide file,
//! `--resume` skips only files that are complete and rendered from the current settings,
//! and an interrupted render says exactly what it kept.

use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::time::{Duration, Instant};

use crate::common::harness::{Scratch, lensing};

/// Waits at most `limit` for `ready`, polling; fails the test, saying `what`, if it never is.
fn wait_until(what: &str, limit: Duration, mut ready: impl FnMut() -> bool) {
    let started = Instant::now();
    while !ready() {
        assert!(
            started.elapsed() < limit,
            "gave up after {limit:?} waiting until {what}"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Writes a sequence of `frames` integrated frames of `width`×`height` into `dir` with the
/// outputs `outputs` (RON), returning its path.
fn sequence(
    dir: &Scratch,
    name: &str,
    frames: u32,
    (width, height): (u32, u32),
    outputs: &str,
) -> PathBuf {
    dir.write(
        &format!("{name}.ron"),
        format!(
            "(frames: {frames}, resolution: ({width}, {height}), samples: 2,
              camera: (orbit: (radius: 12.0, inclination: 12.0)),
              scene: (disk: (inner: 3.0, outer: 9.0), dust: (strength: 0.05)),
              tracer: Integrate,
              outputs: [{outputs}])"
        ),
    )
}

/// Kills `child` (a render this test started) and waits for it.
fn stop(mut child: Child) {
    let _ = child.kill();
    child.wait().unwrap();
}

/// What a lock file says once its holder has written it.
fn holder_of(lock: &Path) -> String {
    let mut text = String::new();
    wait_until(
        "the lock file names its holder",
        Duration::from_secs(60),
        || {
            text = std::fs::read_to_string(lock).unwrap_or_default();
            text.starts_with("pid ")
        },
    );
    text
}

/// The number of PNG files in `folder`.
fn pngs_in(folder: &Path) -> usize {
    std::fs::read_dir(folder)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "png")
        })
        .count()
}

/// The number of frames of the GIF at `path`, as the gif crate decodes it.
fn gif_frames(path: &Path) -> usize {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut decoder = gif::DecodeOptions::new()
        .read_info(file)
        .expect("the GIF decodes");
    let mut count = 0;
    while decoder
        .read_next_frame()
        .expect("its frames decode")
        .is_some()
    {
        count += 1;
    }
    count
}

#[test]
fn a_second_render_of_the_same_outputs_is_refused_naming_the_first() {
    let dir = Scratch::new("locked");
    sequence(
        &dir,
        "slow",
        40,
        (160, 120),
        "Png(path: \"out/f.####.png\")",
    );
    let first = lensing(["render", "--threads", "1", "slow.ron"])
        .dir(dir.path())
        .spawn();
    let pid = first.id();
    let holder = holder_of(&dir.join("out/.f.####.png.lock"));
    assert!(
        holder.starts_with(&format!("pid {pid} on host ")),
        "{holder}"
    );
    for args in [
        &["render", "slow.ron"][..],
        &["render", "slow.ron", "--frames", "3..5"],
    ] {
        let stderr = lensing(args).dir(dir.path()).refused(2, "outputs[0].path");
        for words in [
            "out/f.####.png is being rendered by another run",
            &format!("pid {pid} on host"),
            "out/.f.####.png.lock",
        ] {
            assert!(stderr.contains(words), "no \"{words}\" in:\n{stderr}");
        }
    }
    stop(first);
    // The system released the lock with the process: a render may start again, and one
    // that ends removes its lock file.
    lensing(["render", "slow.ron", "--resolution", "16x12"])
        .dir(dir.path())
        .ok();
    assert!(!dir.join("out/.f.####.png.lock").exists());
}

#[test]
fn renders_of_different_ranges_run_side_by_side_but_not_beside_a_whole_one() {
    let dir = Scratch::new("ranges");
    sequence(
        &dir,
        "shot",
        12,
        (160, 120),
        "Png(path: \"out/f.####.png\")",
    );
    let part = lensing(["render", "--threads", "1", "shot.ron", "--frames", "0..10"])
        .dir(dir.path())
        .spawn();
    let holder = holder_of(&dir.join("out/.f.####.png.frames-0-10.lock"));
    assert!(
        holder.starts_with(&format!("pid {} ", part.id())),
        "{holder}"
    );
    // Another range renders while the first still runs.
    lensing(["render", "shot.ron", "--frames", "10..12"])
        .dir(dir.path())
        .ok();
    let mut part = part;
    assert!(
        part.try_wait().unwrap().is_none(),
        "the first range finished before the second: nothing ran side by side"
    );
    // An overlapping range is refused, naming the run that holds it.
    let stderr = lensing(["render", "shot.ron", "--frames", "8..12"])
        .dir(dir.path())
        .refused(2, "being rendered by another run");
    assert!(
        stderr.contains("an overlapping --frames run: pid")
            && stderr.contains(".f.####.png.frames-0-10.lock"),
        "{stderr}"
    );
    let stderr = lensing(["render", "shot.ron"])
        .dir(dir.path())
        .refused(2, "being rendered by another run");
    assert!(
        stderr.contains("--frames runs") && stderr.contains(&format!("pid {}", part.id())),
        "{stderr}"
    );
    stop(part);
    // A range's lock file goes with its render; the output's shared one stays.
    assert!(!dir.join("out/.f.####.png.frames-10-12.lock").exists());
    assert!(dir.join("out/.f.####.png.lock").exists());
}

#[test]
fn a_part_of_the_frames_never_replaces_the_whole_gif_and_resume_completes_it() {
    let dir = Scratch::new("gif-part");
    sequence(
        &dir,
        "loop",
        6,
        (32, 24),
        "Gif(path: \"out/loop.gif\"), Png(path: \"out/f.####.png\")",
    );
    lensing(["render", "loop.ron"]).dir(dir.path()).ok();
    let whole = std::fs::read(dir.join("out/loop.gif")).unwrap();
    assert_eq!(gif_frames(&dir.join("out/loop.gif")), 6);
    let part = lensing(["render", "loop.ron", "--frames", "2..4"])
        .dir(dir.path())
        .ok();
    let said = String::from_utf8_lossy(&part.stderr);
    assert!(
        said.contains("out/loop.gif is written as out/loop.frames-2-4.gif"),
        "{said}"
    );
    assert_eq!(std::fs::read(dir.join("out/loop.gif")).unwrap(), whole);
    assert_eq!(gif_frames(&dir.join("out/loop.frames-2-4.gif")), 2);
    // check --frames names the same file.
    let check = lensing(["check", "loop.ron", "--frames", "2..4"])
        .dir(dir.path())
        .ok();
    let listed = String::from_utf8_lossy(&check.stdout);
    assert!(
        listed.contains("frames 2..4 write out/loop.frames-2-4.gif"),
        "{listed}"
    );

    // The case: a part, then --resume, must end with the whole GIF.
    let fresh = Scratch::new("gif-part-resume");
    sequence(&fresh, "loop", 6, (32, 24), "Gif(path: \"out/loop.gif\")");
    lensing(["render", "loop.ron", "--frames", "0..5"])
        .dir(fresh.path())
        .ok();
    assert!(!fresh.join("out/loop.gif").exists());
    lensing(["render", "loop.ron", "--resume"])
        .dir(fresh.path())
        .ok();
    assert_eq!(gif_frames(&fresh.join("out/loop.gif")), 6);
    assert_eq!(std::fs::read(fresh.join("out/loop.gif")).unwrap(), whole);
    // And once it is complete, a resumed render keeps it and renders nothing.
    let again = lensing(["render", "loop.ron", "--resume"])
        .dir(fresh.path())
        .ok();
    let said = String::from_utf8_lossy(&again.stderr);
    assert!(said.contains("skipped 6 frames"), "{said}");
}

#[test]
fn resume_renders_again_what_is_truncated_empty_unrecorded_or_from_other_settings() {
    let dir = Scratch::new("resume-checks");
    sequence(
        &dir,
        "shot",
        4,
        (32, 24),
        "Png(path: \"out/f.####.png\"), Exr(path: \"out/f.####.exr\")",
    );
    lensing(["render", "shot.ron"]).dir(dir.path()).ok();
    let file = |n: u32, ext: &str| dir.join(format!("out/f.{n:04}.{ext}"));
    let original: Vec<Vec<u8>> = (1..=4)
        .map(|n| std::fs::read(file(n, "png")).unwrap())
        .collect();
    let exr = std::fs::read(file(3, "exr")).unwrap();
    // Frame 1 truncated, frame 2 emptied, frame 3's EXR cut short; frame 4 untouched.
    std::fs::write(file(1, "png"), &original[0][..original[0].len() / 2]).unwrap();
    std::fs::write(file(2, "png"), b"").unwrap();
    std::fs::write(file(3, "exr"), &exr[..100]).unwrap();
    let resumed = lensing(["render", "shot.ron", "--resume"])
        .dir(dir.path())
        .ok();
    let said = String::from_utf8_lossy(&resumed.stderr);
    for words in [
        "skipped 1 frames",
        "rendered again: out/f.0001.png changed or was truncated",
        "rendered again: out/f.0002.png is empty",
        "rendered again: out/f.0003.exr changed or was truncated",
        "3 frames of 32x24",
    ] {
        assert!(said.contains(words), "no \"{words}\" in:\n{said}");
    }
    for n in 1..=4 {
        assert_eq!(
            std::fs::read(file(n, "png")).unwrap(),
            original[n as usize - 1]
        );
    }
    assert_eq!(std::fs::read(file(3, "exr")).unwrap(), exr);
    // The same outputs named another way (./out//f.####.png) find their records.
    let respelled = dir.write(
        "respelled.ron",
        std::fs::read_to_string(dir.join("shot.ron"))
            .unwrap()
            .replace("\"out/", "\"./out//"),
    );
    let same = lensing(["render", "--resume"])
        .arg(&respelled)
        .dir(dir.path())
        .ok();
    let said = String::from_utf8_lossy(&same.stderr);
    assert!(
        said.contains("skipped 4 frames") && said.contains("nothing left to render"),
        "{said}"
    );
    // Other settings: every frame again.
    let other = lensing(["render", "shot.ron", "--resume", "--resolution", "16x12"])
        .dir(dir.path())
        .ok();
    let said = String::from_utf8_lossy(&other.stderr);
    assert!(
        said.contains("out/f.0001.png was rendered with other settings"),
        "{said}"
    );
    assert!(
        said.contains("4 frames of 16x12") && !said.contains("skipped"),
        "{said}"
    );
    assert_eq!(image::open(file(4, "png")).unwrap().width(), 16);
    // Files with no record (the manifest deleted): rendered again too.
    std::fs::remove_file(dir.join("out/.f.####.png.manifest")).unwrap();
    let unrecorded = lensing(["render", "shot.ron", "--resume", "--resolution", "16x12"])
        .dir(dir.path())
        .ok();
    let said = String::from_utf8_lossy(&unrecorded.stderr);
    assert!(
        said.contains("out/f.0002.png has no record of how it was rendered"),
        "{said}"
    );
    assert!(said.contains("4 frames of 16x12"), "{said}");
}

#[cfg(unix)]
#[test]
fn ctrl_c_with_a_gif_keeps_its_frames_and_resume_finishes_the_same_gif() {
    let outputs = "Gif(path: \"out/loop.gif\"), Png(path: \"out/f.####.png\")";
    let whole = Scratch::new("interrupt-gif-whole");
    sequence(&whole, "loop", 16, (120, 90), outputs);
    lensing(["render", "loop.ron"]).dir(whole.path()).ok();
    let dir = Scratch::new("interrupt-gif");
    sequence(&dir, "loop", 16, (120, 90), outputs);
    let child = lensing(["render", "--threads", "1", "loop.ron"])
        .dir(dir.path())
        .spawn();
    let png = dir.join("out/f.0001.png");
    wait_until(
        "the first frame is written",
        Duration::from_secs(60),
        || png.is_file(),
    );
    Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    let kept = pngs_in(&dir.join("out"));
    assert!((1..16).contains(&kept), "{kept} frames kept");
    for words in [
        if kept == 1 {
            "interrupted after 1 finished frames: their 1 file is kept".to_string()
        } else {
            format!("interrupted after {kept} finished frames: their {kept} files are kept")
        },
        "not written yet: out/loop.gif (a GIF or a video needs every frame; the frames \
         rendered for it are kept in out/.loop.gif.frames, so --resume continues it)"
            .to_string(),
    ] {
        assert!(stderr.contains(&words), "no \"{words}\" in:\n{stderr}");
    }
    assert!(!dir.join("out/loop.gif").exists());
    let kept_frames = pngs_in(&dir.join("out/.loop.gif.frames"));
    assert_eq!(kept_frames, kept, "a kept image for every finished frame");
    // --resume renders only the rest, and the GIF is the very GIF of an uninterrupted run.
    let resumed = lensing(["render", "loop.ron", "--resume"])
        .dir(dir.path())
        .ok();
    let said = String::from_utf8_lossy(&resumed.stderr);
    assert!(
        said.contains(&format!("skipped {kept} frames"))
            && said.contains(&format!(
                "{} {} of 120x90",
                16 - kept,
                if kept == 15 { "frame" } else { "frames" }
            )),
        "{said}"
    );
    assert_eq!(
        std::fs::read(dir.join("out/loop.gif")).unwrap(),
        std::fs::read(whole.join("out/loop.gif")).unwrap(),
        "the resumed GIF differs from an uninterrupted one"
    );
    assert!(
        !dir.join("out/.loop.gif.frames").exists(),
        "kept frames left behind"
    );
}

#[test]
fn a_final_name_that_is_a_folder_is_refused_before_the_first_frame() {
    let dir = Scratch::new("folder-name");
    sequence(&dir, "shot", 3, (16, 12), "Png(path: \"out/f.####.png\")");
    std::fs::create_dir_all(dir.join("out/f.0003.png")).unwrap();
    for command in ["check", "render"] {
        let stderr = lensing([command, "shot.ron"])
            .dir(dir.path())
            .refused(2, "outputs[0].path");
        assert!(
            stderr.contains("would write the file out/f.0003.png, which is an existing folder"),
            "{stderr}"
        );
    }
    assert!(!dir.join("out/f.0001.png").exists(), "a frame was rendered");
}

#[test]
fn resume_renders_again_when_a_texture_changes_even_with_its_size_and_time_kept() {
    let dir = Scratch::new("resume-texture");
    let texture = dir.join("sky.png");
    let write_sky = |colour: [u8; 3]| {
        image::RgbImage::from_pixel(16, 8, image::Rgb(colour))
            .save(&texture)
            .unwrap();
    };
    write_sky([200, 40, 40]);
    dir.write(
        "shot.ron",
        "(frames: 2, resolution: (16, 12), samples: 1,
          scene: (sky: Image(path: \"sky.png\")),
          outputs: [Png(path: \"out/f.####.png\")])",
    );
    lensing(["render", "shot.ron"]).dir(dir.path()).ok();
    let first = std::fs::read(dir.join("out/f.0001.png")).unwrap();
    // Another colour, the same size on disk and the same modification time.
    let (size, time) = {
        let meta = std::fs::metadata(&texture).unwrap();
        (meta.len(), meta.modified().unwrap())
    };
    write_sky([40, 40, 200]);
    assert_eq!(std::fs::metadata(&texture).unwrap().len(), size);
    std::fs::File::options()
        .write(true)
        .open(&texture)
        .unwrap()
        .set_modified(time)
        .unwrap();
    let resumed = lensing(["render", "shot.ron", "--resume"])
        .dir(dir.path())
        .ok();
    let said = String::from_utf8_lossy(&resumed.stderr);
    assert!(
        said.contains("out/f.0001.png was rendered with other settings")
            && said.contains("2 frames of"),
        "{said}"
    );
    assert_ne!(std::fs::read(dir.join("out/f.0001.png")).unwrap(), first);
}
