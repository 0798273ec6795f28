//! The `lensing` command line.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, CommandFactory, Parser, Subcommand};

use lensing::with_causes;

/// Prints a line to standard output (see [`output::write`]: a closed pipe, as in
/// `lensing check f | head`, is ignored, any other failure makes the command fail). Results
/// go here: what `check` and `bench` find.
macro_rules! say {
    ($($arg:tt)*) => {{
        crate::output::write(format!("{}\n", format_args!($($arg)*)).as_bytes());
    }};
}

/// Prints a line to standard error, ignoring a closed pipe like [`say!`]. Messages about a
/// run go here (the files written, timings), beside the progress bar, so that standard
/// output keeps only results.
macro_rules! tell {
    ($($arg:tt)*) => {{
        use std::io::Write;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

mod cli;
mod output;

use lensing::FrameRange;
use lensing::{Adaptive, Sampling};

/// Renders a Schwarzschild black hole by tracing light backwards along null geodesics.
#[derive(Parser)]
#[command(name = "lensing", version, about, long_about = None)]
struct Cli {
    /// Print errors only: no progress bar or summary, and nothing from `check` when the file
    /// is valid.
    #[arg(long, short, global = true, conflicts_with = "verbose")]
    quiet: bool,
    /// Print more: the tracer back-end, each ray table built with its time, and each frame's
    /// time and rays per second.
    #[arg(long, short, global = true)]
    verbose: bool,
    #[command(subcommand)]
    command: Command,
}

/// How much a command prints besides its errors, which are always printed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Verbosity {
    /// Errors only.
    Quiet,
    /// Progress, the summary of a render, what `check` finds.
    Normal,
    /// Also the tracer's choices and each frame's timing.
    Verbose,
}

#[derive(Subcommand)]
enum Command {
    /// Render what a RON sequence file describes into its outputs.
    Render(RenderArgs),
    /// Validate a RON sequence file and print what it would render, without rendering.
    Check {
        /// The RON sequence file.
        file: PathBuf,
        /// Also print which files these frames (numbered from 0, as `render --frames` takes
        /// them) write: A..B is A to B-1, A..=B includes B, a single number one frame.
        #[arg(long, value_name = "RANGE", value_parser = clap::value_parser!(FrameRange))]
        frames: Option<FrameRange>,
    },
    /// Render fixed standard scenes and print the speed of each tracer back-end on this
    /// machine (medians of several runs).
    Bench {
        /// Runs per measurement.
        #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u16).range(1..))]
        runs: u16,
        /// Worker threads (default: one per core).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
        threads: Option<u16>,
        /// Image size of the quality rows (1x1, adaptive and 4x4 samples against 16x16).
        #[arg(long, value_name = "WIDTHxHEIGHT", default_value = "320x240", value_parser = parse_quality_size)]
        quality: (u32, u32),
    },
    /// Write a completion script for SHELL to standard output, e.g.
    /// `lensing completions bash > ~/.local/share/bash-completion/completions/lensing`.
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
}

#[derive(Args)]
struct RenderArgs {
    /// The RON sequence file (see docs/FORMAT.md).
    file: PathBuf,
    /// Image size, replacing the file's `resolution`, e.g. 1920x1080.
    #[arg(long, value_name = "WIDTHxHEIGHT", value_parser = parse_resolution)]
    resolution: Option<(u32, u32)>,
    /// Samples per pixel, replacing the file's `samples`: K for K×K, or `adaptive` for
    /// adaptive sampling with its default settings.
    #[arg(long, value_name = "K|adaptive", value_parser = parse_samples)]
    samples: Option<Sampling>,
    /// Write to PATH instead of the file's output (which must be the only one); another
    /// kind's extension (.png, .gif, .mp4, .webm, .exr) switches the output to that kind.
    #[arg(long, value_name = "PATH")]
    output: Option<PathBuf>,
    /// Worker threads (default: one per core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    /// Render small and fast: a quarter of the resolution, one sample per pixel, written
    /// beside the real outputs as NAME.preview.EXT.
    #[arg(long)]
    preview: bool,
    /// Render only these frames (numbered from 0): A..B is A to B-1, A..=B includes B,
    /// a single number one frame. Files are the same as in a full render.
    #[arg(long, value_name = "RANGE", value_parser = clap::value_parser!(FrameRange))]
    frames: Option<FrameRange>,
    /// Continue an interrupted render: skip the frames whose files are complete and were
    /// rendered from the current settings (as the outputs' manifests record them), render
    /// the rest, and say which files were there but rendered again, and why.
    #[arg(long)]
    resume: bool,
}

fn parse_samples(text: &str) -> Result<Sampling, String> {
    if text.eq_ignore_ascii_case("adaptive") {
        return Ok(Sampling::Adaptive(Adaptive::default()));
    }
    text.trim()
        .parse()
        .map(Sampling::Grid)
        .map_err(|_| format!("expected a whole number K (K×K samples) or adaptive, got \"{text}\""))
}

fn parse_resolution(text: &str) -> Result<(u32, u32), String> {
    let rule = || format!("expected WIDTHxHEIGHT such as 1920x1080, got \"{text}\"");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(rule)?;
    let w = w.trim().parse().map_err(|_| rule())?;
    let h = h.trim().parse().map_err(|_| rule())?;
    Ok((w, h))
}

/// Largest side of `bench --quality`'s images: its reference takes 16×16 samples a pixel.
const MAX_QUALITY_SIDE: u32 = 4096;

fn parse_quality_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = parse_resolution(text)?;
    let sides = 1..=MAX_QUALITY_SIDE;
    if sides.contains(&w) && sides.contains(&h) {
        Ok((w, h))
    } else {
        Err(format!(
            "width and height must be between 1 and {MAX_QUALITY_SIDE}, got {w}x{h}"
        ))
    }
}

fn main() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        tell!("lensing: internal error (a bug, please report it): {info}");
    }));
    let cli = Cli::parse();
    let verbosity = match (cli.quiet, cli.verbose) {
        // clap finds the conflict only when both flags are given to the same (sub)command.
        (true, true) => Cli::command()
            .error(
                clap::error::ErrorKind::ArgumentConflict,
                "the argument '--quiet' cannot be used with '--verbose'",
            )
            .exit(),
        (true, false) => Verbosity::Quiet,
        (false, true) => Verbosity::Verbose,
        (false, false) => Verbosity::Normal,
    };
    let result = match cli.command {
        Command::Render(args) => cli::render::run_render(args, verbosity),
        Command::Check { file, frames } => cli::check::run_check(&file, frames, verbosity),
        Command::Bench {
            runs,
            threads,
            quality,
        } => {
            set_threads(threads, verbosity);
            cli::bench::run_bench(usize::from(runs), quality);
            Ok(())
        }
        Command::Completions { shell } => {
            print_completions(shell);
            Ok(())
        }
    };
    match result {
        Ok(()) => output::status(),
        Err(error) => {
            // Never a panic on a standard error that is gone (a closed terminal's SIGHUP).
            tell!("error: {}", with_causes(&error));
            ExitCode::from(error.exit_code() as u8)
        }
    }
}

/// `lensing completions SHELL`: the completion script on standard output.
fn print_completions(shell: clap_complete::Shell) {
    // Into memory first: the generator panics on a failed write, as to a closed pipe.
    let mut script = Vec::new();
    clap_complete::generate(shell, &mut Cli::command(), "lensing", &mut script);
    output::write(&script);
}

/// Starts the worker pool with `threads` threads if given, at most
/// [`MAX_THREADS_PER_CORE`] × the cores: more only cost memory and switching, so a larger
/// number is lowered to that with a warning (unless quiet).
fn set_threads(threads: Option<u16>, verbosity: Verbosity) {
    if let Some(threads) = threads {
        let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
        let threads = clamp_threads(usize::from(threads), cores, |asked, limit| {
            if verbosity > Verbosity::Quiet {
                tell!(
                    "warning: --threads {asked} is more than {MAX_THREADS_PER_CORE}× the \
                     {cores} cores of this machine; using {limit} threads"
                );
            }
        });
        // Only fails if a pool already exists, which cannot happen this early.
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global();
    }
}

/// Most worker threads per core `--threads` may ask for.
const MAX_THREADS_PER_CORE: usize = 4;

/// `asked` threads, at most [`MAX_THREADS_PER_CORE`] × `cores`; `warn(asked, limit)` is
/// called when that lowers it.
fn clamp_threads(asked: usize, cores: usize, warn: impl FnOnce(usize, usize)) -> usize {
    let limit = MAX_THREADS_PER_CORE * cores.max(1);
    if asked > limit {
        warn(asked, limit);
        limit
    } else {
        asked
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolutions_parse_and_bad_ones_are_refused() {
        assert_eq!(parse_resolution("1920x1080"), Ok((1920, 1080)));
        assert_eq!(parse_resolution("64X48"), Ok((64, 48)));
        assert!(parse_resolution("1920").is_err());
        assert!(parse_resolution("axb").is_err());
    }

    #[test]
    fn quality_sizes_need_pixels_and_at_most_the_largest_side() {
        assert_eq!(parse_quality_size("320x240"), Ok((320, 240)));
        assert_eq!(parse_quality_size("4096x1"), Ok((4096, 1)));
        for bad in ["0x0", "320x0", "4097x10", "20000x20000"] {
            assert!(parse_quality_size(bad).is_err(), "{bad} was accepted");
        }
    }

    #[test]
    fn threads_are_clamped_to_four_per_core_with_a_warning() {
        let mut warned = None;
        assert_eq!(clamp_threads(10_000, 2, |a, l| warned = Some((a, l))), 8);
        assert_eq!(warned, Some((10_000, 8)));
        for (asked, cores) in [(8, 2), (1, 1), (3, 0)] {
            let expected = asked.min(4 * cores.max(1));
            let clamped = clamp_threads(asked, cores, |_, _| panic!("no warning for {asked}"));
            assert_eq!(clamped, expected);
        }
    }
}
