//! Runs the test oracles: the Python scripts in `tests/oracles/` (Pillow for GIF, the
//! OpenEXR bindings for EXR) and programs such as ffprobe and oiiotool, decoders this
//! project did not write. When one is missing the calling test's check is skipped, and says
//! so, unless `LENSING_REQUIRE_ORACLES=1`, when it fails.

use std::path::Path;
use std::process::Command;

/// Runs `tests/oracles/<script>` with `args`; returns its standard output, or `None` when
/// the oracle's Python modules (`modules`, e.g. `["PIL"]`) are unavailable and oracles are
/// not required. Panics with the script's output if it fails.
pub fn run_oracle(script: &str, modules: &[&str], args: &[&str]) -> Option<String> {
    if !modules_available(modules) {
        skip(&format!(
            "python3 cannot import {modules:?} (pip install pillow numpy OpenEXR)"
        ));
        return None;
    }
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/oracles")
        .join(script);
    let output = Command::new("python3")
        .arg(&path)
        .args(args)
        .output()
        .expect("python3 runs");
    assert!(
        output.status.success(),
        "oracle {script} failed:\n{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    Some(String::from_utf8_lossy(&output.stdout).into_owned())
}

/// Runs the program `program` with `args` (`ffprobe`, `oiiotool`); returns its standard
/// output, or `None` when it is not installed and oracles are not required. Panics with its
/// output if it fails.
pub fn run_tool(program: &str, args: &[&str]) -> Option<String> {
    let output = match Command::new(program).args(args).output() {
        Ok(output) => output,
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => {
            skip(&format!("{program} is not installed"));
            return None;
        }
        Err(error) => panic!("{program} does not run: {error}"),
    };
    assert!(
        output.status.success(),
        "{program} {args:?} failed:\n{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    Some(String::from_utf8_lossy(&output.stdout).into_owned())
}

/// Skips an oracle check because `why`: fails when oracles are required, and otherwise tells
/// the person running the tests, past the test harness's output capture (which only takes
/// `print!` and `eprint!`), which test skipped its check.
fn skip(why: &str) {
    use std::io::Write;
    let required = std::env::var("LENSING_REQUIRE_ORACLES").is_ok_and(|v| v == "1");
    assert!(!required, "LENSING_REQUIRE_ORACLES=1 but {why}");
    let test = std::thread::current()
        .name()
        .unwrap_or("a test")
        .to_string();
    let message = format!("SKIPPED oracle check in {test}: {why}\n");
    // Best effort: a closed stderr must not fail the test.
    let _ = std::io::stderr().write_all(message.as_bytes());
}

fn modules_available(modules: &[&str]) -> bool {
    let imports = modules
        .iter()
        .map(|m| format!("import {m}"))
        .collect::<Vec<_>>()
        .join("; ");
    Command::new("python3")
        .args(["-c", &imports])
        .output()
        .is_ok_and(|o| o.status.success())
}
