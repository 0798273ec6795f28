//! A misbehaving ffmpeg cannot hang a render or be trusted blindly: a fake `ffmpeg` script
//! on PATH that hangs its encoders probe, stops reading its input, never exits, or exits 0
//! after writing garbage or nothing. Each run ends within the timeout
//! (`LENSING_FFMPEG_TIMEOUT`) or at Ctrl-C, with a clear error, no video under the final
//! name, no partial file and no ffmpeg left running.

#![cfg(unix)]

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::common::harness::{Scratch, lensing, orbit_shot, wait_until};

/// The fake ffmpeg: it answers the encoders probe as a real one does (unless told to hang
/// there) and then behaves as `$FAKE_FFMPEG` says, writing its process id to `$FAKE_PID`.
const FAKE: &str = r#"#!/bin/sh
PATH=/usr/bin:/bin:$PATH
echo $$ > "$FAKE_PID"
case "$*" in
  *-encoders*)
    [ "$FAKE_FFMPEG" = probe-hangs ] && exec sleep 600
    echo " V....D libx264              libx264 H.264"
    echo " V....D libvpx-vp9           libvpx VP9"
    exit 0 ;;
esac
for last; do :; done
case "$FAKE_FFMPEG" in
  stops-reading) trap '' INT TERM HUP; exec sleep 600 ;;
  never-exits) cat > /dev/null; exec sleep 600 ;;
  garbage) cat > /dev/null; echo "not a video" > "$last"; exit 0 ;;
  nothing) cat > /dev/null; exit 0 ;;
  real) exec "$REAL_FFMPEG" "$@" ;;
esac
exit 3
"#;

/// A folder `bin` in `dir` holding the fake ffmpeg, and nothing else: with only it on
/// PATH there is no ffprobe.
fn fake_bin(dir: &Scratch) -> PathBuf {
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let ffmpeg = bin.join("ffmpeg");
    std::fs::write(&ffmpeg, FAKE).unwrap();
    std::fs::set_permissions(&ffmpeg, std::fs::Permissions::from_mode(0o755)).unwrap();
    bin
}

/// PATH with `bin` first, then the system's folders when `with_system` (where a real
/// ffprobe may be).
fn path_with(bin: &Path, with_system: bool) -> std::ffi::OsString {
    let mut folders = vec![bin.to_path_buf()];
    if with_system {
        folders.extend(std::env::split_paths(
            &std::env::var_os("PATH").unwrap_or_default(),
        ));
    }
    std::env::join_paths(folders).unwrap()
}

/// A two-frame MP4 shot of 200×150 (one frame is more than a pipe holds) in `dir`.
fn video_shot(dir: &Scratch) -> PathBuf {
    orbit_shot(dir, "shot", 2, (200, 150), "Mp4(path: \"out/a.mp4\")")
}

/// `lensing COMMAND shot.ron` with the fake ffmpeg in `mode` and a timeout of `timeout`
/// seconds.
fn with_fake(
    dir: &Scratch,
    command: &str,
    mode: &str,
    timeout: u32,
) -> crate::common::harness::Lensing {
    let bin = fake_bin(dir);
    lensing([command, "shot.ron"])
        .dir(dir.path())
        .env("PATH", path_with(&bin, false))
        .env("FAKE_FFMPEG", mode)
        .env("FAKE_PID", dir.join("ffmpeg.pid"))
        .env("LENSING_FFMPEG_TIMEOUT", timeout.to_string())
}

/// Whether the last fake ffmpeg started in `dir` is still running.
fn fake_running(dir: &Scratch) -> bool {
    let pid = std::fs::read_to_string(dir.join("ffmpeg.pid")).expect("the fake ffmpeg ran");
    Path::new(&format!("/proc/{}", pid.trim())).exists()
}

/// Neither `out/a.mp4` nor any partial file beside it.
fn assert_nothing_written(dir: &Scratch) {
    assert!(
        !dir.join("out/a.mp4").exists(),
        "a video under the final name"
    );
    let left: Vec<String> = std::fs::read_dir(dir.join("out"))
        .map(|entries| {
            entries
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .filter(|name| name.ends_with(".partial"))
                .collect()
        })
        .unwrap_or_default();
    assert!(left.is_empty(), "partial files left: {left:?}");
}

/// The program `name` in the system's PATH (not the fake's), if it is there; where it is
/// not, says so in the test output, and fails the test when the oracles are required.
fn system_program(name: &str) -> Option<PathBuf> {
    let found = std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default())
        .map(|folder| folder.join(name))
        .find(|path| path.is_file());
    if found.is_none() {
        eprintln!("SKIPPED the part of this test that needs {name}: it is not on PATH");
        assert!(
            std::env::var_os("LENSING_REQUIRE_ORACLES").is_none(),
            "{name} is required"
        );
    }
    found
}

/// Sends the running render `child` the signal `name` and waits for it to end, which must
/// be within 20 s; returns what it printed.
fn signal_and_wait(mut child: std::process::Child, name: &str) -> std::process::Output {
    let sent = std::process::Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let started = Instant::now();
    wait_until(
        &format!("the render ends after SIG{name}"),
        Duration::from_secs(20),
        || child.try_wait().unwrap().is_some(),
    );
    assert!(started.elapsed() < Duration::from_secs(20));
    child.wait_with_output().unwrap()
}

#[test]
fn an_encoders_probe_that_hangs_is_given_up_on_in_check_and_render() {
    let dir = Scratch::new("ffmpeg-probe-hangs");
    video_shot(&dir);
    for command in ["check", "render"] {
        let started = Instant::now();
        let stderr = with_fake(&dir, command, "probe-hangs", 1)
            .refused(2, "outputs[0]: this video cannot run");
        assert!(stderr.contains("did not answer for 1 s"), "{stderr}");
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "took {:?}",
            started.elapsed()
        );
        assert!(!fake_running(&dir), "the probe was left running");
    }
    assert!(!dir.join("out").exists(), "a frame was rendered");
}

#[test]
fn sigterm_during_a_hanging_encoders_probe_stops_the_render_at_once() {
    let dir = Scratch::new("ffmpeg-probe-sigterm");
    video_shot(&dir);
    let child = with_fake(&dir, "render", "probe-hangs", 600).spawn();
    let pid_file = dir.join("ffmpeg.pid");
    wait_until("the probe runs", Duration::from_secs(30), || {
        pid_file.exists()
    });
    std::thread::sleep(Duration::from_millis(200));
    let output = signal_and_wait(child, "TERM");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("interrupted after 0 finished frames"),
        "{stderr}"
    );
    assert!(!fake_running(&dir), "the probe was left running");
}

#[test]
fn an_ffmpeg_that_stops_reading_or_never_exits_is_stopped_after_the_timeout() {
    for (mode, said) in [
        (
            "stops-reading",
            "ffmpeg stopped taking the frames sent to it (after 0 of them) for 1 s",
        ),
        (
            "never-exits",
            "ffmpeg did not finish the video after its last frame for 1 s",
        ),
    ] {
        let dir = Scratch::new("ffmpeg-hangs");
        video_shot(&dir);
        let started = Instant::now();
        let stderr = with_fake(&dir, "render", mode, 1).refused(1, said);
        assert!(stderr.contains("out/a.mp4"), "{stderr}");
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "{mode}: {:?}",
            started.elapsed()
        );
        assert!(!fake_running(&dir), "{mode}: ffmpeg left running");
        assert_nothing_written(&dir);
    }
}

#[test]
fn ctrl_c_ends_a_render_whose_ffmpeg_stopped_reading_and_ignores_signals() {
    let dir = Scratch::new("ffmpeg-ctrl-c");
    video_shot(&dir);
    let child = with_fake(&dir, "render", "stops-reading", 600).spawn();
    // Frame 0 is kept before it is sent; sending it then blocks on the full pipe.
    let kept = dir.join("out/.a.mp4.frames/0000000000.0.png");
    wait_until(
        "frame 0 is kept and being sent",
        Duration::from_secs(60),
        || kept.exists(),
    );
    std::thread::sleep(Duration::from_millis(300));
    let output = signal_and_wait(child, "INT");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("interrupted") && stderr.contains("--resume"),
        "{stderr}"
    );
    assert!(!fake_running(&dir), "ffmpeg left running");
    assert_nothing_written(&dir);
    assert!(kept.exists(), "the kept frame is there for --resume");
}

#[test]
fn an_ffmpeg_that_exits_0_with_garbage_or_nothing_is_not_trusted() {
    let system_ffprobe = system_program("ffprobe").is_some();
    for (mode, with_system) in [("garbage", false), ("nothing", false), ("garbage", true)] {
        if with_system && !system_ffprobe {
            continue;
        }
        let dir = Scratch::new("ffmpeg-garbage");
        video_shot(&dir);
        let bin = fake_bin(&dir);
        let said = if with_system {
            "ffprobe cannot read what it wrote"
        } else {
            "is not MP4 video"
        };
        let stderr = with_fake(&dir, "render", mode, 5)
            .env("PATH", path_with(&bin, with_system))
            .refused(1, said);
        assert!(stderr.contains("ffmpeg said it finished"), "{stderr}");
        assert_nothing_written(&dir);
        let manifest = std::fs::read_to_string(dir.join("out/.a.mp4.manifest")).unwrap_or_default();
        assert!(
            !manifest.contains("a.mp4"),
            "recorded as complete: {manifest}"
        );
    }
}

#[test]
fn without_ffprobe_a_good_video_is_written_and_the_partial_check_is_said() {
    let Some(real) = system_program("ffmpeg") else {
        return;
    };
    let dir = Scratch::new("ffmpeg-no-ffprobe");
    video_shot(&dir);
    let output = with_fake(&dir, "render", "real", 60)
        .env("REAL_FFMPEG", &real)
        .ok();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("ffprobe is not on PATH"), "{stderr}");
    assert!(stderr.contains("wrote out/a.mp4"), "{stderr}");
    let start = std::fs::read(dir.join("out/a.mp4")).unwrap();
    assert_eq!(&start[4..8], b"ftyp");
}
