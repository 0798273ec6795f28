//! The `lensing` command line.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Args, Parser, Subcommand};

use lensing::error::Error;
use lensing::render::render;
use lensing::sequence::{Overrides, Sequence};

/// Renders a Schwarzschild black hole by tracing light backwards along null geodesics.
#[derive(Parser)]
#[command(name = "lensing", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render what a RON sequence file describes into its outputs.
    Render(RenderArgs),
    /// Validate a RON sequence file and print what it would render, without rendering.
    Check {
        /// The RON sequence file.
        file: PathBuf,
    },
}

#[derive(Args)]
struct RenderArgs {
    /// The RON sequence file (see docs/FORMAT.md).
    file: PathBuf,
    /// Image size, replacing the file's `resolution`, e.g. 1920x1080.
    #[arg(long, value_name = "WIDTHxHEIGHT", value_parser = parse_resolution)]
    resolution: Option<(u32, u32)>,
    /// K×K samples per pixel, replacing the file's `samples`.
    #[arg(long, value_name = "K")]
    samples: Option<u32>,
    /// Write to PATH instead of the file's output (which must be the only one).
    #[arg(long, value_name = "PATH")]
    output: Option<PathBuf>,
    /// Worker threads (default: one per core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    /// Render small and fast: a quarter of the resolution, one sample per pixel, written
    /// beside the real outputs as NAME.preview.EXT.
    #[arg(long)]
    preview: bool,
}

fn parse_resolution(text: &str) -> Result<(u32, u32), String> {
    let rule = || format!("expected WIDTHxHEIGHT such as 1920x1080, got \"{text}\"");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(rule)?;
    let w = w.trim().parse().map_err(|_| rule())?;
    let h = h.trim().parse().map_err(|_| rule())?;
    Ok((w, h))
}

fn main() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        eprintln!("lensing: internal error (a bug, please report it): {info}");
    }));
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => run_render(args),
        Command::Check { file } => run_check(file),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::from(error.exit_code() as u8)
        }
    }
}

fn run_render(args: RenderArgs) -> Result<(), Error> {
    let overrides = Overrides {
        resolution: args.resolution,
        samples: args.samples,
        output: args.output,
        preview: args.preview,
    };
    let sequence = Sequence::load(&args.file, &overrides)?;
    if let Some(threads) = args.threads {
        // Only fails if a pool already exists, which cannot happen this early.
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(usize::from(threads))
            .build_global();
    }
    let started = Instant::now();
    let (film, stats) = render(&sequence.frame(), &sequence.settings);
    let seconds = started.elapsed().as_secs_f64();
    for output in &sequence.outputs {
        output.write(&film, sequence.exposure)?;
        eprintln!("wrote {}", output.path().display());
    }
    let s = &sequence.settings;
    eprintln!(
        "{}x{} with {}x{} samples per pixel in {seconds:.2} s ({:.2} Mrays/s)",
        s.width,
        s.height,
        s.samples,
        s.samples,
        stats.rays as f64 / seconds / 1e6
    );
    if stats.faults() > 0 {
        eprintln!(
            "warning: {} rays hit the step limit and {} became non-finite; they are drawn black \
             (raise tracer max_steps or loosen the tolerance)",
            stats.step_limit, stats.non_finite
        );
    }
    Ok(())
}

fn run_check(file: PathBuf) -> Result<(), Error> {
    let sequence = Sequence::load(&file, &Overrides::default())?;
    let s = &sequence.settings;
    let c = &sequence.camera;
    println!("{}: valid", file.display());
    println!("  frames: 1 (still)");
    println!(
        "  resolution: {}x{}, {}x{} samples per pixel",
        s.width, s.height, s.samples, s.samples
    );
    println!(
        "  camera: at r = {:.4}, looking along {:.3}, vertical fov {:.2} degrees",
        c.position.length(),
        c.forward,
        2.0 * c.tan_half_fov.atan().to_degrees()
    );
    println!("  gravity: {}", sequence.gravity);
    for output in &sequence.outputs {
        println!("  output: {}", output.path().display());
    }
    Ok(())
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
}
