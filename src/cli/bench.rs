//! `lensing bench`: the speed table of the benchmark cases (`lensing::internals::benchmark`) and its quality rows.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use lensing::internals::benchmark::{
    WholeProcessCase, median, quality, quality_samplings, speed_cases, whole_process_cases,
};

/// Measures every case with `runs` runs and prints a row as each is done, then the
/// whole-process rows and the quality rows at `width`×`height`.
pub fn run_bench(runs: usize, (width, height): (u32, u32)) {
    say!(
        "lensing bench: medians of {runs} runs on {} threads, 1 sample per pixel",
        rayon::current_num_threads()
    );
    for case in speed_cases() {
        let row = case.measure(runs);
        let (name, seconds) = (row.name, row.seconds);
        if let Some(rate) = row.rays_per_second {
            say!("  {name:46} {seconds:8.3} s  {:7.2} Mrays/s", rate / 1e6);
        } else {
            say!("  {name:46} {seconds:8.3} s");
        }
    }
    print_whole_process(runs);
    let (names, samplings): (Vec<&str>, Vec<_>) = quality_samplings().into_iter().unzip();
    let pixels = f64::from(width) * f64::from(height);
    say!("  quality of the default scene at {width}x{height} against 16x16 (8-bit levels):");
    for (name, q) in names.iter().zip(quality(width, height, &samplings, runs)) {
        let refined = if q.refined > 0 {
            format!("  {:.2}% refined", 100.0 * q.refined as f64 / pixels)
        } else {
            String::new()
        };
        say!(
            "    {name:44} {:8.3} s  mean {:.3}  p99 {}{refined}",
            q.seconds,
            q.mean_error,
            q.p99_error
        );
    }
}

/// The whole-process rows: each case rendered by this executable in a scratch folder, in
/// `runs` runs (at most the case's), its median wall time printed; a case whose scene is
/// not in the current folder's `benches/scenes/` is said to be skipped.
fn print_whole_process(runs: usize) {
    say!("  whole process (lensing render of benches/scenes/, start-up and files included):");
    let scratch = std::env::temp_dir().join(format!("lensing-bench-{}", std::process::id()));
    for case in whole_process_cases() {
        let name = case.name;
        if !Path::new(case.scene).is_file() {
            say!(
                "    {name:44} skipped: no {} here (run lensing bench in the repository)",
                case.scene
            );
            continue;
        }
        match time_whole_process(&case, runs, &scratch) {
            Ok(seconds) => say!("    {name:44} {seconds:8.3} s"),
            Err(why) => say!("    {name:44} failed: {why}"),
        }
    }
    let _ = std::fs::remove_dir_all(&scratch);
}

/// The median wall time of `runs` runs (at most the case's) of `case`, its output written
/// in `scratch`, with as many threads as this process's pool; or why a run failed.
fn time_whole_process(case: &WholeProcessCase, runs: usize, scratch: &Path) -> Result<f64, String> {
    let program = std::env::current_exe().map_err(|e| e.to_string())?;
    std::fs::create_dir_all(scratch).map_err(|e| format!("{}: {e}", scratch.display()))?;
    let threads = rayon::current_num_threads().to_string();
    let mut failure = None;
    let seconds = median(runs.min(case.most_runs), || {
        let started = Instant::now();
        let status = Command::new(&program)
            .args(["--quiet", "render", case.scene])
            .args(case.args)
            .arg("--output")
            .arg(scratch.join(case.output))
            .args(["--threads", &threads])
            .status();
        match status {
            Ok(status) if status.success() => {}
            Ok(status) => failure = Some(format!("lensing render exited with {status}")),
            Err(e) => failure = Some(e.to_string()),
        }
        started.elapsed().as_secs_f64()
    });
    failure.map_or(Ok(seconds), Err)
}
