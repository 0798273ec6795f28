//! `lensing render`: runs a sequence with a progress bar, and says what it wrote and how
//! fast.

use std::io::IsTerminal;
use std::ops::Range;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use indicatif::{ProgressBar, ProgressStyle};

use lensing::Error;
use lensing::report::warnings;
use lensing::{Event, Progress, RunOptions, Summary, run};
use lensing::{Integrator, Scheme, TABLE_FROM_RAYS, TableBuild, TracerMode};
use lensing::{Overrides, Sequence};

use super::log_lines::LogLines;
use crate::{RenderArgs, Verbosity, set_threads};

/// Renders what `args` ask, printing as much as `verbosity` says.
pub fn run_render(args: RenderArgs, verbosity: Verbosity) -> Result<(), Error> {
    let overrides = Overrides {
        resolution: args.resolution,
        samples: args.samples,
        output: args.output,
        preview: args.preview,
        frames: args.frames,
    };
    // Before the load, whose checks already run on the worker pool.
    set_threads(args.threads, verbosity);
    let sequence = Sequence::load(&args.file, &overrides)?;
    let frames = sequence.frame_range(args.frames)?;
    let options = RunOptions {
        resume: args.resume,
        stop: Arc::new(AtomicBool::new(false)),
    };
    let stop = Arc::clone(&options.stop);
    // Ctrl-C, SIGTERM and SIGHUP stop the run alike. If no handler can be installed, they
    // simply end the process; no file is left half-written under its final name either way.
    let _ = ctrlc::set_handler(move || stop.store(true, Ordering::Relaxed));
    let bar = if verbosity == Verbosity::Quiet {
        ProgressBar::hidden()
    } else {
        progress_bar(frames.len() as u64)
    };
    if verbosity == Verbosity::Verbose {
        tell!("tracer: {}", describe_tracer(&sequence));
    }
    if verbosity > Verbosity::Quiet {
        note_part_names(&sequence, &frames);
        for warning in warnings(&sequence) {
            tell!("warning: {warning}");
        }
    }
    let (total, start) = (frames.len() as u64, frames.start);
    let mut finished = 0;
    let mut rate = String::new();
    // Where the bar is hidden for want of a terminal, lines for a log instead.
    let mut log = (verbosity > Verbosity::Quiet && !std::io::stderr().is_terminal())
        .then(LogLines::from_environment);
    let mut log_line = |finished: u64, steps: u64| {
        let line = log
            .as_mut()?
            .due(finished, total, steps as f64 / (total * BAR_STEPS) as f64);
        line.map(|line| tell!("{line}"))
    };
    let summary = run(&sequence, frames, &options, |event| match event {
        Event::Rows(rows) => {
            // Every frame before this one is done, rendered or skipped by --resume.
            finished = u64::from(rows.index - start);
            let part = BAR_STEPS * rows.done / rows.rows.max(1);
            bar.set_position(finished * BAR_STEPS + part);
            bar.set_message(format!(
                "frame {}/{total}: {}%{rate}",
                finished + 1,
                100 * rows.done / rows.rows.max(1)
            ));
            log_line(finished, finished * BAR_STEPS + part);
        }
        Event::Frame(p) => {
            finished = u64::from(p.done);
            rate = format!("  {:.2} Mrays/s", p.rays_per_second / 1e6);
            bar.set_position(finished * BAR_STEPS);
            bar.set_message(format!("{finished}/{total} frames{rate}"));
            if verbosity == Verbosity::Verbose {
                // Above the bar, which redraws below.
                bar.suspend(|| report_frame(&sequence, &p));
            }
            log_line(finished, finished * BAR_STEPS);
        }
    });
    bar.finish_and_clear();
    let summary = summary?;
    if verbosity > Verbosity::Quiet {
        report(&sequence, &summary);
    }
    Ok(())
}

/// Says which GIFs and videos a run of part of the frames writes under a name of their own.
fn note_part_names(sequence: &Sequence, frames: &Range<u32>) {
    for (output, part) in sequence.outputs().iter().zip(sequence.outputs_for(frames)) {
        if output != &part {
            tell!(
                "note: frames {}..{} are part of the sequence, so {} is written as {}",
                frames.start,
                frames.end,
                output.pattern(),
                part.pattern()
            );
        }
    }
}

/// Which back-end a render uses, in words: the sequence's `tracer` and, where rays are
/// integrated, how.
pub fn describe_tracer(sequence: &Sequence) -> String {
    let integrator = describe_integrator(sequence.integrator());
    match sequence.tracer() {
        TracerMode::Auto => format!(
            "auto: a ray table per observer radius and gravity strength where a table can \
             serve (outside the photon sphere; the rays of views of fewer than {TABLE_FROM_RAYS} \
             first-pass rays on the orbit legs directly), else integration ({integrator})"
        ),
        TracerMode::Integrate => format!("integrate every ray ({integrator})"),
        TracerMode::Table => {
            format!(
                "table: a ray table per observer radius and gravity strength (the rays of \
                 views of fewer than {TABLE_FROM_RAYS} first-pass rays on the orbit legs \
                 directly), refused where it cannot serve"
            )
        }
    }
}

/// The integrating back-end's scheme and step limit, in words.
fn describe_integrator(integrator: &Integrator) -> String {
    let scheme = match integrator.scheme() {
        Scheme::DormandPrince { tolerance } => {
            format!("adaptive Dormand–Prince 5(4), tolerance {tolerance:e}")
        }
        Scheme::Rk4 { step } => format!("fixed-step RK4, step {step} of the radius"),
    };
    format!("{scheme}, at most {} steps per ray", integrator.max_steps())
}

/// `--verbose`'s lines for a frame just rendered: its time, its rays per second and the
/// back-ends of its views, then the ray tables built for it (their time is part of the
/// frame's).
fn report_frame(sequence: &Sequence, progress: &Progress) {
    // The back-ends at the frame's own time (motion blur's instants lie close to it).
    let cache = sequence.tracer_cache();
    let mut backends: Vec<&str> = Vec::new();
    for view in &sequence.frame(progress.index).views {
        let backend = if !cache.uses_table(view.camera().position().length(), view.gravity()) {
            "integrate"
        } else if sequence.settings().first_pass_rays() < TABLE_FROM_RAYS {
            "orbit legs"
        } else {
            "table"
        };
        if !backends.contains(&backend) {
            backends.push(backend);
        }
    }
    tell!(
        "frame {}: {:.3} s, {:.2} Mrays/s ({})",
        progress.index,
        progress.seconds,
        progress.rays as f64 / progress.seconds / 1e6,
        backends.join(" and ")
    );
    if let Some(line) = describe_builds(&progress.tables) {
        tell!("  {line}");
    }
}

/// The ray tables of a frame in one line (motion blur's instants may share one).
fn describe_builds(builds: &[TableBuild]) -> Option<String> {
    let seconds: f64 = builds.iter().map(|b| b.seconds).sum();
    let span = |value: fn(&TableBuild) -> f64, show: fn(f64) -> String| {
        let least = builds.iter().map(value).fold(f64::INFINITY, f64::min);
        let greatest = builds.iter().map(value).fold(f64::NEG_INFINITY, f64::max);
        if least == greatest {
            show(least)
        } else {
            format!("{} to {}", show(least), show(greatest))
        }
    };
    let radius = span(|b| b.radius, |r| format!("{r:.4}"));
    // Gravity is mostly 0 or 1: as short as it can be, to three decimals.
    let gravity = span(
        |b| b.strength,
        |s| {
            let text = format!("{s:.3}");
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        },
    );
    match builds.len() {
        0 => None,
        1 => Some(format!(
            "built the ray table for r = {radius}, gravity {gravity} in {seconds:.3} s"
        )),
        n => Some(format!(
            "built {n} ray tables for r = {radius}, gravity {gravity} in {seconds:.3} s"
        )),
    }
}

/// A progress bar on standard error, hidden when that is not a terminal.
fn progress_bar(frames: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let style =
        ProgressStyle::with_template("{bar:32.cyan/blue} {msg}  elapsed {elapsed}  ETA {eta}")
            .expect("the template is valid");
    ProgressBar::new(frames * BAR_STEPS).with_style(style)
}

/// Steps of the progress bar per frame: it moves within a frame, as its rows are rendered.
const BAR_STEPS: u64 = 1000;

/// Most files `--resume` names as rendered again; the rest are counted.
const RENDERED_AGAIN_SHOWN: usize = 10;

/// The files a resumed run found but rendered again, and why.
fn report_rendered_again(files: &[(PathBuf, &str)]) {
    for (path, reason) in files.iter().take(RENDERED_AGAIN_SHOWN) {
        tell!("rendered again: {} {reason}", path.display());
    }
    if files.len() > RENDERED_AGAIN_SHOWN {
        tell!(
            "rendered again: {} more files",
            files.len() - RENDERED_AGAIN_SHOWN
        );
    }
}

/// The summary of a run: the files written, what `--resume` skipped or rendered again, the
/// frames' size, sampling and speed, and the rays that failed.
fn report(sequence: &Sequence, summary: &Summary) {
    for path in &summary.written {
        tell!("wrote {}", path.display());
    }
    let s = sequence.settings();
    if summary.skipped > 0 {
        tell!(
            "skipped {} frames whose files are complete and were rendered from these settings \
             (--resume)",
            summary.skipped
        );
    }
    report_rendered_again(&summary.rendered_again);
    if summary.frames == 0 {
        tell!("nothing left to render: every frame was complete");
        return;
    }
    tell!(
        "{} {} of {}x{} with {} samples per pixel in {:.2} s ({:.2} Mrays/s)",
        summary.frames,
        if summary.frames == 1 {
            "frame"
        } else {
            "frames"
        },
        s.width(),
        s.height(),
        s.sampling(),
        summary.seconds,
        summary.stats.rays as f64 / summary.seconds / 1e6
    );
    let stats = &summary.stats;
    if s.sampling().refinement().is_some() && stats.pixels > 0 {
        tell!(
            "adaptive sampling refined {} of {} pixels rendered ({:.2}%)",
            stats.refined,
            stats.pixels,
            100.0 * stats.refined as f64 / stats.pixels as f64
        );
    }
    if stats.faults() > 0 {
        tell!(
            "warning: {} rays hit the step limit and {} became non-finite; they are drawn black \
             (raise tracer max_steps or loosen the tolerance)",
            stats.step_limit,
            stats.non_finite
        );
    }
}
