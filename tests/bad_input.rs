//! Every file in tests/bad_inputs/ is refused: exit code 2, a message on standard error with
//! the words its first line names (`// expect: words; more words`), no panic, and nothing
//! written. The cases cover syntax, types, unknown names, each validation rule, and missing
//! or unreadable files.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::cli::{lensing, refusal};

fn cases() -> Vec<PathBuf> {
    common::cli::ron_files("tests/bad_inputs")
}

/// The words a case's message must contain, from its first line.
fn expected_words(file: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(file).unwrap();
    let first = text.lines().next().unwrap_or_default();
    let words = first
        .strip_prefix("// expect:")
        .unwrap_or_else(|| panic!("{} has no expect line", file.display()));
    words.split(';').map(|w| w.trim().to_string()).collect()
}

fn empty_folder(name: &str) -> PathBuf {
    common::cli::scratch("bad", name)
}

#[test]
fn every_bad_input_is_refused_clearly_and_writes_nothing() {
    let cases = cases();
    assert!(cases.len() >= 25, "only {} cases", cases.len());
    for file in cases {
        let name = file.file_stem().unwrap().to_string_lossy().into_owned();
        let cwd = empty_folder(&name);
        for command in ["render", "check"] {
            let result = Command::new(env!("CARGO_BIN_EXE_lensing"))
                .args([command, file.to_str().unwrap()])
                .current_dir(&cwd)
                .output()
                .unwrap();
            let stderr = String::from_utf8_lossy(&result.stderr);
            assert_eq!(
                result.status.code(),
                Some(2),
                "{name} ({command}): {stderr}"
            );
            for word in expected_words(&file) {
                assert!(
                    stderr.contains(&word),
                    "{name} ({command}): no \"{word}\" in:\n{stderr}"
                );
            }
            assert!(
                !stderr.contains("panicked") && !stderr.contains("internal error"),
                "{name}: {stderr}"
            );
            assert!(
                stderr.contains(&*file.to_string_lossy()),
                "{name}: the file is not named: {stderr}"
            );
        }
        let left: Vec<_> = std::fs::read_dir(&cwd).unwrap().collect();
        assert!(left.is_empty(), "{name} wrote {left:?}");
        std::fs::remove_dir_all(cwd).unwrap();
    }
}

#[test]
fn a_missing_sequence_file_is_refused() {
    let result = lensing(&["render", "no/such/file.ron"]);
    let stderr = refusal(&result);
    assert!(
        stderr.contains("no/such/file.ron") && stderr.contains("cannot read"),
        "{stderr}"
    );
}

#[test]
fn bad_flags_are_usage_errors() {
    for args in [
        &["render", "sequences/default.ron", "--resolution", "64"][..],
        &["render", "sequences/default.ron", "--samples", "0"],
        &["render", "sequences/default.ron", "--frames", "5..5"],
        &["render", "sequences/default.ron", "--threads", "0"],
        &["paint"],
    ] {
        let result = lensing(args);
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}
