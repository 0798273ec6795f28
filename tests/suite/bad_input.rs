//! Every file in tests/bad_inputs/ is refused: exit code 2, a message on standard error with
//! the words its first line names (`// expect: words; more words`), no panic, and nothing
//! written. The cases cover syntax, types, unknown names, each validation rule, and missing
//! or unreadable files.

use std::path::{Path, PathBuf};

use crate::common::harness::{Scratch, lensing, ron_files};

fn cases() -> Vec<PathBuf> {
    ron_files("tests/bad_inputs")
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

#[test]
fn every_bad_input_is_refused_clearly_and_writes_nothing() {
    let cases = cases();
    assert!(cases.len() >= 25, "only {} cases", cases.len());
    for file in cases {
        let name = file.file_stem().unwrap().to_string_lossy().into_owned();
        let cwd = Scratch::new(&name);
        for command in ["render", "check"] {
            let stderr = lensing([command])
                .arg(&file)
                .dir(cwd.path())
                .refused(2, &file.to_string_lossy());
            for word in expected_words(&file) {
                assert!(
                    stderr.contains(&word),
                    "{name} ({command}): no \"{word}\" in:\n{stderr}"
                );
            }
        }
        let left: Vec<_> = std::fs::read_dir(cwd.path()).unwrap().collect();
        assert!(left.is_empty(), "{name} wrote {left:?}");
    }
}

#[test]
fn a_missing_sequence_file_is_refused() {
    let stderr = lensing(["render", "no/such/file.ron"]).refused(2, "no/such/file.ron");
    assert!(stderr.contains("cannot read"), "{stderr}");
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
        // clap's usage errors, and ours, start with "error:".
        lensing(args).refused(2, "error:");
    }
}
