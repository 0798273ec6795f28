//! Runs that meet each other or earlier runs' files: a second render of the same outputs is
//! refused while the first runs, a `--frames` part never replaces a sequence-wide file,
//! `--resume` skips only files that are complete and rendered from the current settings,
//! and an interrupted render says exactly what it kept.

use std::path::Path;

use crate::common::harness::{Scratch, lensing, orbit_shot};
use crate::common::media::gif_frames;

/// What the lock file at `lock` says of its holder; it is written when the run starts.
fn holder_of(lock: &Path) -> String {
    std::fs::read_to_string(lock).unwrap_or_else(|e| panic!("{}: {e}", lock.display()))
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

#[test]
fn a_second_render_of_the_same_outputs_is_refused_naming_the_first() {
    let dir = Scratch::new("locked");
    orbit_shot(&dir, "slow", 6, (16, 12), "Png(path: \"out/f.####.png\")");
    let first = lensing(["render", "slow.ron"])
        .dir(dir.path())
        .spawn_held(0, dir.join("hold"));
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
    first.kill();
    // The system released the lock with the process: a render may start again, and one
    // that ends removes its lock file.
    lensing(["render", "slow.ron", "--resolution", "8x6"])
        .dir(dir.path())
        .ok();
    assert!(!dir.join("out/.f.####.png.lock").exists());
}

#[test]
fn renders_of_different_ranges_run_side_by_side_but_not_beside_a_whole_one() {
    let dir = Scratch::new("ranges");
    orbit_shot(&dir, "shot", 12, (16, 12), "Png(path: \"out/f.####.png\")");
    let mut part = lensing(["render", "shot.ron", "--frames", "0..10"])
        .dir(dir.path())
        .spawn_held(0, dir.join("hold"));
    let holder = holder_of(&dir.join("out/.f.####.png.frames-0-10.lock"));
    assert!(
        holder.starts_with(&format!("pid {} ", part.id())),
        "{holder}"
    );
    // Another range renders while the first holds, part-way.
    lensing(["render", "shot.ron", "--frames", "10..12"])
        .dir(dir.path())
        .ok();
    assert!(part.is_running(), "the first range's render ended early");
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
    // Let go, the first range finishes, and its lock file goes with it; the output's
    // shared one stays.
    let finished = part.release();
    assert!(
        finished.status.success(),
        "{}",
        String::from_utf8_lossy(&finished.stderr)
    );
    assert!(dir.join("out/f.0010.png").is_file() && dir.join("out/f.0012.png").is_file());
    assert!(!dir.join("out/.f.####.png.frames-0-10.lock").exists());
    assert!(!dir.join("out/.f.####.png.frames-10-12.lock").exists());
    assert!(dir.join("out/.f.####.png.lock").exists());
}

#[test]
fn a_part_of_the_frames_never_replaces_the_whole_gif_and_resume_completes_it() {
    let dir = Scratch::new("gif-part");
    orbit_shot(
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
    orbit_shot(&fresh, "loop", 6, (32, 24), "Gif(path: \"out/loop.gif\")");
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
    orbit_shot(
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
    orbit_shot(&whole, "loop", 6, (32, 24), outputs);
    lensing(["render", "loop.ron"]).dir(whole.path()).ok();
    let dir = Scratch::new("interrupt-gif");
    orbit_shot(&dir, "loop", 6, (32, 24), outputs);
    // Ctrl-C once frames 0 and 1 are done: the run stops before frame 2.
    let output = lensing(["render", "loop.ron"])
        .dir(dir.path())
        .spawn_held(1, dir.join("hold"))
        .interrupt();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert_eq!(pngs_in(&dir.join("out")), 2, "frames 0 and 1 kept");
    for words in [
        "interrupted after 2 finished frames: their 2 files are kept",
        "not written yet: out/loop.gif (a GIF or a video needs every frame; the frames \
         rendered for it are kept in out/.loop.gif.frames, so --resume continues it)",
    ] {
        assert!(stderr.contains(words), "no \"{words}\" in:\n{stderr}");
    }
    assert!(!dir.join("out/loop.gif").exists());
    let kept_frames = pngs_in(&dir.join("out/.loop.gif.frames"));
    assert_eq!(kept_frames, 2, "a kept image for every finished frame");
    // --resume renders only the rest, and the GIF is the very GIF of an uninterrupted run.
    let resumed = lensing(["render", "loop.ron", "--resume"])
        .dir(dir.path())
        .ok();
    let said = String::from_utf8_lossy(&resumed.stderr);
    assert!(
        said.contains("skipped 2 frames") && said.contains("4 frames of 32x24"),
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
    orbit_shot(&dir, "shot", 3, (16, 12), "Png(path: \"out/f.####.png\")");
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
#[cfg(unix)]
fn a_device_or_fifo_at_a_final_name_is_refused_before_the_first_frame() {
    let dir = Scratch::new("special-name");
    orbit_shot(&dir, "shot", 3, (16, 12), "Png(path: \"out/f.####.png\")");
    std::fs::create_dir_all(dir.join("out")).unwrap();
    // A link to a device, and a named pipe made by the system's mkfifo.
    std::os::unix::fs::symlink("/dev/null", dir.join("out/f.0002.png")).unwrap();
    let made = std::process::Command::new("mkfifo")
        .arg(dir.join("out/f.0003.png"))
        .status()
        .expect("mkfifo runs");
    assert!(made.success(), "mkfifo failed");
    for command in ["check", "render"] {
        let stderr = lensing([command, "shot.ron"])
            .dir(dir.path())
            .refused(2, "outputs[0].path");
        assert!(
            stderr.contains("would write the file out/f.0002.png, which is an existing device"),
            "{stderr}"
        );
    }
    std::fs::remove_file(dir.join("out/f.0002.png")).unwrap();
    let stderr = lensing(["check", "shot.ron"])
        .dir(dir.path())
        .refused(2, "outputs[0].path");
    assert!(
        stderr
            .contains("out/f.0003.png, which is an existing FIFO (named pipe), not a regular file"),
        "{stderr}"
    );
    assert!(!dir.join("out/f.0001.png").exists(), "a frame was rendered");
    let pipe = std::fs::symlink_metadata(dir.join("out/f.0003.png")).unwrap();
    assert!(!pipe.is_file(), "the named pipe was replaced");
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

/// The names in `folder` that end in `suffix`, sorted.
fn names_ending(folder: &Path, suffix: &str) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(folder)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(suffix))
        .collect();
    names.sort();
    names
}

#[test]
fn a_later_run_removes_the_partial_files_and_range_locks_killed_runs_left() {
    let dir = Scratch::new("leftovers");
    orbit_shot(
        &dir,
        "shot",
        4,
        (16, 12),
        "Png(path: \"out/f.####.png\"), Gif(path: \"out/a.gif\")",
    );
    // A --frames run killed while it runs leaves its range lock.
    lensing(["render", "shot.ron", "--frames", "0..2"])
        .dir(dir.path())
        .spawn_held(0, dir.join("hold"))
        .kill();
    assert_eq!(
        names_ending(&dir.join("out"), "-2.lock"),
        [".f.####.png.frames-0-2.lock"]
    );
    // What killed runs leave while writing: frames' temporary files, a manifest's, a
    // GIF's, and a kept frame's; and one litter file that is not a temporary name.
    let id = "0000000100000000";
    for name in [
        format!(".f.0002.png.{id}.partial"),
        format!(".f.0004.png.{id}.partial"),
        format!("..f.####.png.manifest.{id}.partial"),
        format!(".a.gif.{id}.partial"),
        format!(".a.gif.frames/.0000000003.0.png.{id}.partial"),
        ".f.0004.png.partial".into(),
    ] {
        let path = dir.join("out").join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, b"half").unwrap();
    }
    // A range run removes the partial files of its own frames only, and the range locks
    // no run holds.
    lensing(["render", "shot.ron", "--frames", "1..2"])
        .dir(dir.path())
        .ok();
    assert!(names_ending(&dir.join("out"), "-2.lock").is_empty());
    assert_eq!(
        names_ending(&dir.join("out"), ".partial"),
        [
            format!("..f.####.png.manifest.{id}.partial"),
            format!(".a.gif.{id}.partial"),
            format!(".f.0004.png.{id}.partial"),
            ".f.0004.png.partial".into(),
        ]
    );
    // A run of every frame removes all of its outputs' partial files and the range lock
    // no run holds; the file that is not a temporary name stays.
    lensing(["render", "shot.ron"]).dir(dir.path()).ok();
    assert_eq!(
        names_ending(&dir.join("out"), ".partial"),
        [".f.0004.png.partial"]
    );
    assert!(names_ending(&dir.join("out"), "-2.lock").is_empty());
    assert!(!dir.join("out/.a.gif.frames").exists());
}

/// A one-frame sequence of `outputs` PNG outputs, `out/o0.png` to `out/oN.png`, in `dir`.
fn many_outputs(dir: &Scratch, outputs: usize) {
    let list: Vec<String> = (0..outputs)
        .map(|i| format!("Png(path: \"out/o{i}.png\")"))
        .collect();
    dir.write(
        "many.ron",
        format!(
            "(frames: 1, resolution: (8, 6), samples: 1, outputs: [{}])",
            list.join(", ")
        ),
    );
}

/// `lensing COMMAND many.ron` in `dir` under the shell's `ulimit` arguments `limit`.
#[cfg(unix)]
fn under_ulimit(dir: &Scratch, limit: &str, command: &str) -> std::process::Output {
    std::process::Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit {limit} && exec \"$0\" {command} many.ron"))
        .arg(env!("CARGO_BIN_EXE_lensing"))
        .current_dir(dir.path())
        .output()
        .unwrap()
}

#[test]
#[cfg(unix)]
fn many_outputs_render_under_a_low_soft_limit_and_check_refuses_what_cannot_fit() {
    let dir = Scratch::new("many-outputs");
    many_outputs(&dir, 600);
    // A soft limit of 256 open files, the hard one as the system has it (at least the
    // run's needs on any usual system): the run raises its soft limit.
    let rendered = under_ulimit(&dir, "-S -n 256", "render");
    let stderr = String::from_utf8_lossy(&rendered.stderr);
    assert!(rendered.status.success(), "{stderr}");
    assert_eq!(pngs_in(&dir.join("out")), 600);
    // A hard limit of 300: no run of 600 outputs can hold its locks; check says so, and
    // render refuses before writing anything.
    std::fs::remove_dir_all(dir.join("out")).unwrap();
    for command in ["check", "render"] {
        let refused = under_ulimit(&dir, "-n 300", command);
        let stderr = String::from_utf8_lossy(&refused.stderr);
        assert_eq!(refused.status.code(), Some(2), "{command}: {stderr}");
        assert!(
            stderr.contains(
                "a run of these 600 outputs holds up to 664 files open at once, more than the 300"
            ),
            "{command}: {stderr}"
        );
    }
    assert!(!dir.join("out").exists(), "something was written");
}

#[test]
fn a_run_whose_output_folder_is_removed_stops_at_the_next_frame() {
    let dir = Scratch::new("folder-removed");
    orbit_shot(
        &dir,
        "shot",
        6,
        (16, 12),
        "Png(path: \"out/f.####.png\"), Gif(path: \"out/a.gif\")",
    );
    let held = lensing(["render", "shot.ron"])
        .dir(dir.path())
        .spawn_held(1, dir.join("hold"));
    assert!(dir.join("out/f.0002.png").is_file(), "frame 1 written");
    std::fs::remove_dir_all(dir.join("out")).unwrap();
    let output = held.release();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("out: cannot write: this output folder was removed or replaced"),
        "{stderr}"
    );
    assert!(
        !dir.join("out").exists(),
        "frames went on into a re-created folder"
    );
}

#[test]
fn a_frame_that_cannot_be_written_while_the_next_renders_stops_the_run_naming_its_file() {
    let dir = Scratch::new("in-flight-error");
    orbit_shot(
        &dir,
        "shot",
        6,
        (16, 12),
        "Png(path: \"out/f.####.png\"), Gif(path: \"out/a.gif\")",
    );
    let held = lensing(["render", "shot.ron"])
        .dir(dir.path())
        .spawn_held(0, dir.join("hold"));
    // Frame 1 renders while the run holds after frame 0; a folder in the place of its file
    // makes writing it fail, with frame 2 rendering by then.
    std::fs::create_dir_all(dir.join("out/f.0002.png/in-the-way")).unwrap();
    let output = held.release();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("out/f.0002.png: cannot write"), "{stderr}");
    let mut names: Vec<String> = std::fs::read_dir(dir.join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| !name.starts_with('.'))
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["f.0001.png", "f.0002.png"],
        "frame 0 and the folder"
    );
    assert!(dir.join("out/f.0002.png").is_dir());
    let kept = dir.join("out/.a.gif.frames");
    let partial = |folder: &Path| {
        std::fs::read_dir(folder).unwrap().any(|e| {
            e.unwrap()
                .file_name()
                .to_string_lossy()
                .ends_with(".partial")
        })
    };
    assert!(!partial(&dir.join("out")), "a temporary file was left");
    assert!(!partial(&kept), "a temporary kept frame was left");
    assert_eq!(pngs_in(&kept), 1, "frame 0 kept for the GIF, and only it");
}

#[test]
fn resume_keeps_exr_frames_whose_film_is_the_same_when_only_the_display_changed() {
    let dir = Scratch::new("resume-display");
    let shot = |display: &str, outputs: &str| {
        dir.write(
            "shot.ron",
            format!(
                "(frames: 3, resolution: (24, 18), samples: 1,
                  camera: (orbit: (radius: 12.0)),
                  scene: ({display}),
                  display: (tone_map: Filmic),
                  outputs: [{outputs}])"
            ),
        );
    };
    let exr = "Exr(path: \"out/f.####.exr\")";
    shot("exposure: 0.0", exr);
    lensing(["render", "shot.ron"]).dir(dir.path()).ok();
    let resume = || {
        let out = lensing(["render", "shot.ron", "--resume"])
            .dir(dir.path())
            .ok();
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    // EXR frames hold the linear film, which the exposure does not change: all three are
    // kept.
    shot("exposure: 1.5", exr);
    let said = resume();
    assert!(said.contains("skipped 3 frames"), "{said}");
    assert!(said.contains("nothing left to render"), "{said}");
    // A PNG shows the film through the display: changing it renders the PNG again.
    let both = format!("{exr}, Png(path: \"out/f.####.png\")");
    shot("exposure: 1.5", &both);
    lensing(["render", "shot.ron", "--resume"])
        .dir(dir.path())
        .ok();
    shot("exposure: 0.5", &both);
    let said = resume();
    assert!(said.contains("rendered again: out/f.0001.png"), "{said}");
    assert!(!said.contains("rendered again: out/f.0001.exr"), "{said}");
    assert!(said.contains("3 frames of 24x18"), "{said}");
}
