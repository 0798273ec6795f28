//! `lensing check`: validates a file and prints its [`SequenceReport`] in words.

use std::path::Path;

use lensing::Error;
use lensing::ToneMap;
use lensing::report::{
    CameraExtent, Extent, Files, LookReport, MemoryNeed, MotionReport, OneFile, OutputReport,
    RangeFiles, RayCount, SequenceReport, SkyShift, Timing, VideoReport, Views,
};
use lensing::{CameraMotion, FrameRange, Output, Overrides, Sequence};

use super::render::describe_tracer;
use crate::Verbosity;

/// Checks `file` (and that a run of `frames` could write its files) and prints what it
/// would render, unless quiet.
pub fn run_check(
    file: &Path,
    frames: Option<FrameRange>,
    verbosity: Verbosity,
) -> Result<(), Error> {
    let overrides = Overrides {
        frames,
        ..Overrides::default()
    };
    let sequence = Sequence::load(file, &overrides)?;
    let range = sequence.frame_range(frames)?;
    sequence.check_outputs_writable(&range)?;
    if verbosity == Verbosity::Quiet {
        return Ok(());
    }
    let report = SequenceReport::new(&sequence, frames)?;
    say!("{}: valid", file.display());
    print_timing(&report.timing);
    let (width, height) = report.resolution;
    say!(
        "  resolution: {width}x{height}, {} samples per pixel",
        report.sampling
    );
    if let Some(blur) = report.motion_blur {
        say!(
            "  motion blur: {} time samples per pixel ({} where the picture moves) over {} of \
             each frame interval (a {}° shutter), each pixel's own, among {} instants",
            blur.samples(),
            blur.samples() + blur.extra_samples(),
            blur.shutter(),
            blur.shutter() * 360.0,
            blur.samples() * blur.instants_per_stratum()
        );
    }
    print_work(&report.rays, sequence.calibrate());
    print_memory(&report.memory);
    print_camera(&report);
    if sequence.outputs().iter().any(Output::is_display_referred) {
        print_look(&report.look);
    } else {
        say!("  display: none (EXR outputs are the linear film; `display` changes none of them)");
    }
    for output in &report.outputs {
        print_output(output);
    }
    for warning in &report.warnings {
        say!("  warning: {warning}");
    }
    if verbosity == Verbosity::Verbose {
        say!("  tracer: {}", describe_tracer(&sequence));
    }
    Ok(())
}

/// The rays a run traces and how long that takes at `rays_per_second`, this machine's rate
/// from a quick calibration.
fn print_work(rays: &RayCount, rays_per_second: f64) {
    let time = |rays: u64| duration(rays as f64 / rays_per_second);
    let (count, time) = if rays.least == rays.most {
        (
            format!("{} rays", count(rays.least)),
            format!("about {}", time(rays.least)),
        )
    } else {
        (
            format!(
                "{} to {} rays (no pixel to every pixel refined)",
                count(rays.least),
                count(rays.most)
            ),
            format!("about {} to {}", time(rays.least), time(rays.most)),
        )
    };
    say!(
        "  work: {count}; {time} on this machine ({:.2} Mrays/s in a quick calibration on \
         frame 0)",
        rays_per_second / 1e6
    );
}

/// The memory a run holds at once, and the most it may.
fn print_memory(memory: &MemoryNeed) {
    say!(
        "  memory: at most about {} at once ({} of it traced samples); the limit is {}",
        bytes(memory.bytes),
        bytes(memory.samples),
        bytes(memory.limit)
    );
}

/// `n` bytes in MB or GB (decimal), to three figures.
fn bytes(n: u64) -> String {
    let n = n as f64;
    if n >= 1e9 {
        format!("{:.2} GB", n / 1e9)
    } else {
        format!("{:.0} MB", (n / 1e6).max(1.0))
    }
}

/// `n` in words of thousands, millions, billions and trillions, to three figures.
fn count(n: u64) -> String {
    let n = n as f64;
    match n {
        n if n >= 1e12 => format!("{:.3} trillion", n / 1e12),
        n if n >= 1e9 => format!("{:.3} billion", n / 1e9),
        n if n >= 1e6 => format!("{:.3} million", n / 1e6),
        n => format!("{n:.0}"),
    }
}

/// `seconds` in seconds, minutes, hours or days.
fn duration(seconds: f64) -> String {
    match seconds {
        s if s >= 2.0 * 86_400.0 => format!("{:.1} days", s / 86_400.0),
        s if s >= 2.0 * 3600.0 => format!("{:.1} hours", s / 3600.0),
        s if s >= 120.0 => format!("{:.0} minutes", s / 60.0),
        s if s >= 1.0 => format!("{s:.0} s"),
        s => format!("{s:.2} s"),
    }
}

/// The frame count and exact rate, and a note when a decimal rate stands in for an NTSC one.
fn print_timing(timing: &Timing) {
    let fps = timing.fps;
    let decimal = if fps.denominator() == 1 {
        String::new()
    } else {
        format!(", {:.3} fps", fps.as_f64())
    };
    say!(
        "  frames: {} at {fps} fps ({:.2} s{decimal})",
        timing.frames,
        timing.seconds
    );
    if let Some(ntsc) = timing.ntsc {
        say!(
            "  note: fps {} is exactly {fps}; the NTSC rate it resembles is ({}, {})",
            fps.as_f64(),
            ntsc.numerator(),
            ntsc.denominator()
        );
    }
}

/// The camera path in a few lines: where it starts and ends, its extent, the range of the
/// field of view, the second view, the motions, the gravity strengths and the sky's shift.
fn print_camera(report: &SequenceReport) {
    let camera = &report.camera;
    if camera.last_frame == 0 {
        say!("  camera: at {:.3}", camera.start);
    } else {
        say!(
            "  camera: from {:.3} (frame 0) to {:.3} (frame {})",
            camera.start,
            camera.end,
            camera.last_frame
        );
    }
    print_path_extent(camera);
    let fov = camera.field_of_view;
    say!(
        "  field of view: {:.2} to {:.2} degrees",
        fov.least,
        fov.greatest
    );
    match report.views {
        Views::Stereo { baseline } => say!("  stereo: baseline {baseline} r_s"),
        Views::Comparison => say!("  comparison: a second view beside the first"),
        Views::One => {}
    }
    for motion in &report.motions {
        print_motion(motion);
    }
    say!(
        "  gravity: {} to {}",
        report.gravity.least,
        report.gravity.greatest
    );
    match report.sky_shift {
        SkyShift::NoLight => {}
        SkyShift::Off => say!("  sky shift: off (the sky as seen from far away, at rest)"),
        SkyShift::On { static_shift } => say!(
            "  sky shift: on, {:.4} (frame {}) to {:.4} (frame {}) as a static observer there sees it, times each ray's Doppler factor",
            static_shift.least.value,
            static_shift.least.frame,
            static_shift.greatest.value,
            static_shift.greatest.frame
        ),
    }
}

/// The radius and elevation from least to greatest with their frames, and the azimuth swept.
fn print_path_extent(camera: &CameraExtent) {
    let (radius, elevation) = (camera.radius, camera.elevation);
    say!(
        "  radius: {:.3} (frame {}) to {:.3} (frame {})",
        radius.least.value,
        radius.least.frame,
        radius.greatest.value,
        radius.greatest.frame
    );
    say!(
        "  elevation above the disk plane: {:.2}° (frame {}) to {:.2}° (frame {})",
        elevation.least.value,
        elevation.least.frame,
        elevation.greatest.value,
        elevation.greatest.frame
    );
    let sense = if camera.azimuth_swept >= 0.0 {
        "counter-clockwise"
    } else {
        "clockwise"
    };
    say!(
        "  azimuth swept: {:.2}° {sense} seen from +y, from frame 0 to frame {}",
        camera.azimuth_swept.abs(),
        camera.last_frame
    );
}

/// How one observer moves: the kind of motion and the range of its speed.
fn print_motion(motion: &MotionReport) {
    let label = if motion.comparison {
        "comparison's motion"
    } else {
        "motion"
    };
    let kind = match motion.motion {
        CameraMotion::Adiabatic => {
            say!("  {label}: adiabatic (a static observer at every frame)");
            return;
        }
        CameraMotion::CircularOrbit { .. } => "circular geodesic orbit",
        CameraMotion::FreeFall => "free fall from rest at infinity",
        CameraMotion::Velocity(_) => "constant velocity",
    };
    let Extent { least, greatest } = motion.speed;
    say!(
        "  {label}: {kind}, speed {} c (frame {}) to {} c (frame {}) past the static observer",
        speed_text(least.value),
        least.frame,
        speed_text(greatest.value),
        greatest.frame
    );
}

/// A speed in units of c to three decimals, or as many more as keep it below 1 (a fall to
/// just outside the horizon is at 0.99995 c, not 1.000 c).
fn speed_text(speed: f64) -> String {
    (3..=12)
        .map(|decimals| format!("{speed:.decimals$}"))
        .find(|text| !text.starts_with('1'))
        .unwrap_or_else(|| format!("{speed}"))
}

/// How PNG and GIF outputs show the film, in one line.
fn print_look(look: &LookReport) {
    let tone = match look.tone_map {
        ToneMap::Clip => "clip".to_string(),
        ToneMap::Reinhard { white } => format!("Reinhard (white {white})"),
        ToneMap::Filmic => "filmic".to_string(),
    };
    let exposure = match look.auto_exposure {
        Some(percentile) => format!("metered at the {percentile}th percentile"),
        None => "fixed exposure".to_string(),
    };
    let bloom = match look.bloom {
        Some(b) => format!("bloom {} within {} of the height", b.strength(), b.radius()),
        None => "no bloom".to_string(),
    };
    say!(
        "  display: {exposure}, saturation {}, {tone} tone curve, {bloom}",
        look.saturation
    );
}

/// One output: a GIF's real rate, the ffmpeg commands of a PNG sequence, a video's
/// encoding, its files, and those of the asked frames.
fn print_output(output: &OutputReport) {
    if let Some(rate) = output.gif_rate {
        say!(
            "  note: GIF delays are whole hundredths of a second, at least 2: this one \
             plays at {:.2} fps, not {} fps",
            rate.plays_at,
            rate.fps
        );
    }
    for command in &output.ffmpeg {
        say!("  video: {command}");
    }
    if let Some(video) = output.video {
        print_video(video);
    }
    for Files { first, last } in &output.files {
        if first == last {
            say!("  output: {}", first.display());
        } else {
            say!("  output: {} … {}", first.display(), last.display());
        }
    }
    if let Some(range) = &output.range {
        print_range_files(range, output.one_file);
    }
}

/// A video output's codec, quality and picture size, padded to even sides.
fn print_video(video: VideoReport) {
    let ((width, height), (padded_width, padded_height)) = (video.size, video.padded);
    let padding = match (padded_width > width, padded_height > height) {
        (false, false) => "",
        (true, false) => ", one black column added to make the width even",
        (false, true) => ", one black row added to make the height even",
        (true, true) => ", one black column and row added to make the sides even",
    };
    say!(
        "  video: {} at CRF {}, yuv420p, {padded_width}x{padded_height}{padding}",
        video.encoder,
        video.crf
    );
}

/// `check --frames`: the files that the asked frames write.
fn print_range_files(range: &RangeFiles, one_file: Option<OneFile>) {
    let count = range.frames.len();
    let frames = if count == 1 {
        format!("frame {} writes", range.frames.start)
    } else {
        format!("frames {}..{} write", range.frames.start, range.frames.end)
    };
    for Files { first, last } in &range.files {
        if let Some(one_file) = one_file {
            let of = if count == 1 {
                "that frame".to_string()
            } else {
                format!("those {count} frames")
            };
            let kind = match one_file {
                OneFile::Gif => "GIF",
                OneFile::Video => "video",
            };
            say!("  {frames} {}, one {kind} of {of}", first.display());
        } else if first == last {
            say!("  {frames} {}", first.display());
        } else {
            say!("  {frames} {} … {}", first.display(), last.display());
        }
    }
}
