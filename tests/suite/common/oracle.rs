//! Runs the Python test oracles in `tests/oracles/`: decoders this project did not write
//! (Pillow for GIF, the OpenEXR bindings for EXR). When the Python modules are missing the
//! calling test is skipped, unless `LENSING_REQUIRE_ORACLES=1`, when it fails.

use std::path::Path;
use std::process::Command;

/// Runs `tests/oracles/<script>` with `args`; returns its standard output, or `None` when
/// the oracle's Python modules (`modules`, e.g. `["PIL"]`) are unavailable and oracles are
/// not required. Panics with the script's output if it fails.
pub fn run_oracle(script: &str, modules: &[&str], args: &[&str]) -> Option<String> {
    if !modules_available(modules) {
        let required = std::env::var("LENSING_REQUIRE_ORACLES").is_ok_and(|v| v == "1");
        assert!(
            !required,
            "LENSING_REQUIRE_ORACLES=1 but python3 cannot import {modules:?}"
        );
        say_skipped(modules);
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

/// Tells the person running the tests, past the test harness's output capture (which only
/// takes `print!` and `eprint!`), which test skipped its oracle check and how to enable it.
fn say_skipped(modules: &[&str]) {
    use std::io::Write;
    let test = std::thread::current()
        .name()
        .unwrap_or("a test")
        .to_string();
    let message = format!(
        "SKIPPED oracle check in {test}: python3 cannot import {modules:?} \
         (pip install pillow numpy OpenEXR)\n"
    );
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
