//! Long work is visible before it is done, and set-up costs what it examines: a run
//! reports its progress within a frame, `check` says how many rays a run traces and how
//! long that takes here, and a run of a few frames of a long sequence with motion blur
//! checks only those frames' motion-blur instants.

use lensing::{Event, Overrides, RunOptions, Sequence, render_frame, run};

use crate::common::harness::{Scratch, lensing};

/// The events of a run of the RON `text`'s first frame, its output in `dir`.
fn events_of(dir: &Scratch, text: &str) -> Vec<Event> {
    let file = dir.write("events.ron", text);
    let sequence = Sequence::load(&file, &Overrides::default()).unwrap();
    let mut events = Vec::new();
    let options = RunOptions::default();
    run(&sequence, 0..1, &options, |event| events.push(event)).unwrap();
    events
}

#[test]
fn progress_is_reported_within_a_frame_for_every_band_of_rows() {
    let dir = Scratch::new("row-progress");
    let out = dir.join("out");
    // (extra fields, rows the frame traces): one view of 200 rows; a stereo pair; motion
    // blur's 3 strata of a camera that moves and its 9 rounds of extra time samples, plus
    // the centre render of the data passes, EXR written; and a blurred frame in which
    // nothing moves, rendered once.
    let cases = [
        ("", "Png", 200),
        (
            "camera: (orbit: (radius: 12.0), stereo: (baseline: 0.5, convergence: 12.0)),",
            "Png",
            400,
        ),
        (
            "motion_blur: (shutter: 0.5, samples: 3), camera: (orbit: (radius: 12.0)),",
            "Exr",
            (3 + 9 + 1) * 200,
        ),
        ("motion_blur: (shutter: 0.5, samples: 3),", "Exr", 200),
    ];
    for (extra, kind, rows) in cases {
        let ext = kind.to_lowercase();
        let text = format!(
            "(frames: 2, resolution: (24, 200), samples: 1, {extra}
              outputs: [{kind}(path: \"{}/f.####.{ext}\")])",
            out.display()
        );
        let events = events_of(&dir, &text);
        let (last, within) = events.split_last().expect("events");
        assert!(matches!(last, Event::Frame(p) if p.index == 0), "{last:?}");
        let done: Vec<u64> = within
            .iter()
            .map(|event| match event {
                Event::Rows(r) if r.index == 0 && r.rows == rows => r.done,
                other => panic!("{extra}: {other:?}"),
            })
            .collect();
        assert!(done.len() >= 4, "{extra}: only {} row events", done.len());
        assert!(done.windows(2).all(|w| w[0] < w[1]), "{extra}: {done:?}");
        assert_eq!(done.last(), Some(&rows), "{extra}");
    }
}

#[test]
fn frames_in_flight_report_in_order_each_once_its_file_is_written() {
    let dir = Scratch::new("event-order");
    let out = dir.join("out");
    let file = dir.write(
        "order.ron",
        format!(
            "(frames: 4, resolution: (24, 100), samples: 1, camera: (orbit: (radius: 12.0)),
              outputs: [Png(path: \"{}/f.####.png\")])",
            out.display()
        ),
    );
    let sequence = Sequence::load(&file, &Overrides::default()).unwrap();
    let mut frame = 0;
    run(
        &sequence,
        0..4,
        &RunOptions::default(),
        |event| match event {
            Event::Rows(rows) => assert_eq!(rows.index, frame, "rows of another frame"),
            Event::Frame(p) => {
                assert_eq!((p.index, p.done), (frame, frame + 1));
                let written = out.join(format!("f.{:04}.png", frame + 1));
                assert!(
                    written.is_file(),
                    "frame {frame} reported before it was written"
                );
                frame += 1;
            }
        },
    )
    .unwrap();
    assert_eq!(frame, 4);
}

/// The rays a render of `text`'s first frame traced, and what the sequence says it traces.
fn rays_of(dir: &Scratch, text: &str) -> (u64, lensing::report::RayCount) {
    let file = dir.write("rays.ron", text);
    let sequence = Sequence::load(&file, &Overrides::default()).unwrap();
    let cache = sequence.tracer_cache();
    let stop = std::sync::atomic::AtomicBool::new(false);
    let frame = render_frame(&sequence, 0, &cache, &stop).expect("rendered");
    (frame.stats().rays, sequence.rays(&(0..1)))
}

#[test]
fn the_rays_a_run_traces_are_those_the_sequence_counts() {
    let dir = Scratch::new("ray-count");
    // A 3×3 grid of a stereo pair with motion blur's 4 strata and the centre render of
    // the data passes: at least 2 × 30×20 × (4 × 9 + 1) rays, and for each pixel that
    // moves 3 × 4 extra time samples of a ray each, at most every pixel's.
    let grid = "(frames: 2, resolution: (30, 20), samples: 3,
                 motion_blur: (shutter: 0.5, samples: 4),
                 camera: (orbit: (radius: 12.0), stereo: (baseline: 0.5, convergence: 12.0)),
                 scene: (disk: (inner: 3.0, outer: 9.0)),
                 outputs: [Exr(path: \"out/f.####.exr\")])";
    let (traced, counted) = rays_of(&dir, grid);
    assert_eq!(counted.least, 2 * 30 * 20 * (4 * 9 + 1));
    assert_eq!(counted.most, counted.least + 2 * 30 * 20 * 12);
    let extra = traced - counted.least;
    assert!(
        extra > 0 && traced < counted.most,
        "{traced} of {counted:?}"
    );
    assert_eq!(extra % 12, 0, "12 time samples a moving pixel: {extra}");
    // Nothing moves in a still camera's frame: it is rendered once, as a still.
    let still = "(frames: 2, resolution: (30, 20), samples: 3,
                  motion_blur: (shutter: 0.5, samples: 4),
                  outputs: [Exr(path: \"out/s.####.exr\")])";
    let (traced, _) = rays_of(&dir, still);
    assert_eq!(traced, 30 * 20 * 9);
    // Adaptive sampling traces between its first pass and every pixel refined.
    let adaptive = "(frames: 1, resolution: (60, 40), samples: Adaptive(min: 1, max: 4),
                     outputs: [Png(path: \"out/a.png\")])";
    let (traced, counted) = rays_of(&dir, adaptive);
    assert_eq!((counted.least, counted.most), (2400, 2400 * 17));
    assert!(
        counted.least < traced && traced < counted.most,
        "{traced} {counted:?}"
    );
}

#[test]
fn check_says_how_many_rays_a_run_traces_and_how_long_it_takes_here() {
    let dir = Scratch::new("check-work");
    dir.write(
        "shot.ron",
        "(frames: 10, resolution: (40, 30), samples: 2, outputs: [Png(path: \"out/f.####.png\")])",
    );
    let output = lensing(["check", "shot.ron"]).dir(dir.path()).ok();
    let stdout = String::from_utf8_lossy(&output.stdout);
    // 10 frames × 40×30 pixels × 4 rays.
    let line = stdout
        .lines()
        .find(|line| line.trim_start().starts_with("work: "))
        .unwrap_or_else(|| panic!("no work line in:\n{stdout}"));
    assert!(line.contains("work: 48000 rays; about "), "{line}");
    assert!(
        line.contains("Mrays/s in a quick calibration on frame 0"),
        "{line}"
    );
    let output = lensing(["check", "shot.ron", "--frames", "2..5"])
        .dir(dir.path())
        .ok();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("work: 14400 rays;"), "{stdout}");
}

/// A 12-frame sequence with motion blur whose camera dives through the hole between frames
/// 8 and 9: every frame is outside the horizon at its own time, but instants of frame 8
/// are not.
fn diving_shot(dir: &Scratch) -> std::path::PathBuf {
    dir.write(
        "dive.ron",
        "(frames: 12, resolution: (16, 12), samples: 1, motion_blur: (shutter: 1.0, samples: 8),
          camera: (interpolation: (position: Linear), look_at: (1.0, 0.0, 0.0), keys: [
              (frame: 0, position: (0.0, 0.0, -10.0)),
              (frame: 8, position: (0.0, 0.0, -1.5)),
              (frame: 9, position: (0.0, 0.0, 1.5)),
              (frame: 11, position: (0.0, 0.0, 10.0))]),
          outputs: [Png(path: \"out/f.####.png\")])",
    )
}

#[test]
fn a_run_of_some_frames_checks_the_instants_of_those_frames_only() {
    let dir = Scratch::new("instants-checked");
    let file = diving_shot(&dir);
    for command in [
        &["check", "dive.ron"][..],
        &["render", "dive.ron", "--frames", "7..10"],
    ] {
        lensing(command)
            .dir(dir.path())
            .refused(2, "camera: at frame 8 (its instant at");
    }
    assert!(!dir.join("out").exists(), "a refused run wrote something");
    lensing(["check", "dive.ron", "--frames", "0..3"])
        .dir(dir.path())
        .ok();
    lensing(["render", "dive.ron", "--frames", "0..3"])
        .dir(dir.path())
        .ok();
    assert!(dir.join("out/f.0003.png").is_file());
    // Loaded for frames 0..3, frame 8's instants are checked when it is asked for: it
    // is refused, not rendered and never a panic.
    let overrides = Overrides {
        frames: lensing::FrameRange::new(0..3),
        ..Overrides::default()
    };
    let sequence = Sequence::load(&file, &overrides).unwrap();
    assert!(sequence.check_frames(&(8..9)).is_err());
    let stop = std::sync::atomic::AtomicBool::new(false);
    let cache = sequence.tracer_cache();
    assert!(render_frame(&sequence, 8, &cache, &stop).is_none());
    assert!(render_frame(&sequence, 2, &cache, &stop).is_some());
}

#[cfg(target_os = "linux")]
#[test]
fn motion_blur_adds_its_strata_into_one_film_whatever_their_number() {
    // All passes written, so the film is at its largest (108 bytes a pixel). Holding a film
    // per stratum, 8 strata would need 7 more films than one does.
    let dir = Scratch::new("blur-memory");
    let (width, height) = (480_u64, 270_u64);
    let film =
        width * height * std::mem::size_of::<lensing::internals::render::PixelValue>() as u64;
    let peak = |samples: u32| {
        let file = dir.write(
            &format!("blur{samples}.ron"),
            format!(
                "(frames: 2, resolution: ({width}, {height}), samples: 1,
                  motion_blur: (shutter: 0.5, samples: {samples}),
                  camera: (orbit: (radius: 12.0, turns: 0.5)),
                  outputs: [Exr(path: \"{}/b{samples}.####.exr\", precision: Float,
                      passes: [Beauty, Emission, Disk, Sky, Horizon])])",
                dir.join("out").display()
            ),
        );
        lensing(["render", "--frames", "0"])
            .arg(&file)
            .peak_memory()
    };
    let (one, eight) = (peak(1), peak(8));
    // The premise: the kernel gave a peak, and the one-stratum run holds a whole film.
    assert!(
        one > film,
        "1 stratum peaked at {one} bytes, less than its film of {film}"
    );
    assert!(
        eight < one + film + film / 2,
        "8 strata peaked at {eight} bytes against {one} for 1 (a film is {film})"
    );
}
