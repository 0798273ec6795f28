//! RON text → [`SequenceFile`], with errors that show where and what was expected.

use std::path::Path;

use ron::error::SpannedError;
use ron::extensions::Extensions;

use serde::de::DeserializeOwned;

use super::schema::SequenceFile;
use crate::error::Error;
use crate::tracer::TracerMode;

/// Parses RON `text` read from `file`. `Some(...)` may be written without the `Some`.
pub(crate) fn parse(text: &str, file: &Path) -> Result<SequenceFile, Error> {
    ron::Options::default()
        .with_default_extension(Extensions::IMPLICIT_SOME | Extensions::UNWRAP_VARIANT_NEWTYPES)
        .from_str(text)
        .map_err(|e| syntax_error(text, file, &e))
}

fn syntax_error(text: &str, file: &Path, error: &SpannedError) -> Error {
    let position = error.span.start;
    let (line, column) = (position.line.max(1), position.col.max(1));
    let mut message = describe(&error.code);
    if matches!(error.code, ron::Error::ExpectedComma)
        && let Some(name) = variant_before_parenthesis(text, line, column)
    {
        message = format!("{message}; `{name}` takes no settings in parentheses here");
        if is_variant_of::<TracerMode>(&name) {
            message += " (the integrator's settings are the top-level field \
                        `integrator: (scheme: …, max_steps: …)`)";
        }
    }
    Error::Syntax {
        file: file.to_path_buf(),
        line,
        column,
        message,
        excerpt: excerpt(text, line, column),
    }
}

/// Whether `name` is a unit variant of `T` as the format writes it.
fn is_variant_of<T: DeserializeOwned>(name: &str) -> bool {
    ron::from_str::<T>(name).is_ok()
}

/// The name just before a `(` at `line`, `column` (1-based), as in `Integrate(`, where the
/// format expects a bare unit variant.
fn variant_before_parenthesis(text: &str, line: usize, column: usize) -> Option<String> {
    let chars: Vec<char> = text.lines().nth(line - 1)?.chars().collect();
    if chars.get(column - 1) != Some(&'(') {
        return None;
    }
    let name: String = chars[..column - 1]
        .iter()
        .rev()
        .take_while(|c| c.is_ascii_alphanumeric() || **c == '_')
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect();
    (!name.is_empty()).then_some(name)
}

/// The message for a RON error, with a suggestion for misspelt names.
fn describe(code: &ron::Error) -> String {
    match code {
        ron::Error::NoSuchStructField {
            expected, found, ..
        } => unknown_name("field", found, expected),
        ron::Error::NoSuchEnumVariant {
            expected, found, ..
        } => unknown_name("variant", found, expected),
        ron::Error::MissingStructField { field, .. } => {
            format!("missing field `{field}`")
        }
        other => other.to_string(),
    }
}

fn unknown_name(kind: &str, found: &str, expected: &[&str]) -> String {
    let suggestion = closest(found, expected)
        .map(|best| format!("; did you mean `{best}`?"))
        .unwrap_or_default();
    format!(
        "unknown {kind} `{found}`{suggestion} (expected one of: {})",
        expected.join(", ")
    )
}

/// The expected name nearest to `found` by edit distance, if it is near enough to be a typo.
fn closest<'a>(found: &str, expected: &[&'a str]) -> Option<&'a str> {
    expected
        .iter()
        .map(|&name| (edit_distance(found, name), name))
        .filter(|&(distance, name)| distance <= (name.len() / 3).max(2))
        .min()
        .map(|(_, name)| name)
}

/// Levenshtein distance between two strings (by chars).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut current = vec![i + 1];
        for (j, &cb) in b.iter().enumerate() {
            let substitution = previous[j] + usize::from(ca != cb);
            current.push(substitution.min(previous[j + 1] + 1).min(current[j] + 1));
        }
        previous = current;
    }
    previous[b.len()]
}

/// The 1-based `line` of `text` with a caret under `column`.
fn excerpt(text: &str, line: usize, column: usize) -> String {
    let source = text.lines().nth(line - 1).unwrap_or("");
    let caret_at: usize = source.chars().take(column - 1).map(|_| 1).sum();
    format!("  {source}\n  {}^", " ".repeat(caret_at))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_counts_insertions_deletions_and_substitutions() {
        assert_eq!(edit_distance("fov", "fov"), 0);
        assert_eq!(edit_distance("fovv", "fov"), 1);
        assert_eq!(edit_distance("lookat", "look_at"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn misspelt_fields_get_a_suggestion() {
        let text = "(camera: (position: (0.0, 0.0, -10.0), fovv: 40.0), outputs: [])";
        let error = parse(text, Path::new("x.ron")).unwrap_err().to_string();
        assert!(error.contains("x.ron:1:"), "{error}");
        assert!(
            error.contains("unknown field `fovv`; did you mean `fov`?"),
            "{error}"
        );
    }

    #[test]
    fn a_malformed_position_says_what_a_position_looks_like() {
        let text =
            "(camera: (position: Spherical(r: 10.0, polr: 80.0, azimuth: 0.0)), outputs: [])";
        let error = parse(text, Path::new("p.ron")).unwrap_err().to_string();
        assert!(
            error.contains("expected a position: (x, y, z) or Spherical("),
            "{error}"
        );
    }

    #[test]
    fn settings_given_to_a_unit_variant_get_a_hint() {
        let text = "(tracer: Integrate(scheme: Rk4(step: 0.01)), outputs: [])";
        let error = parse(text, Path::new("old.ron")).unwrap_err().to_string();
        assert!(
            error.contains("`Integrate` takes no settings") && error.contains("integrator:"),
            "{error}"
        );
    }

    #[test]
    fn syntax_errors_point_at_the_line_and_column() {
        let text = "(\n  resolution: (64, 48),\n  samples: 2,,\n)";
        let Error::Syntax { line, excerpt, .. } = parse(text, Path::new("y.ron")).unwrap_err()
        else {
            panic!("expected a syntax error");
        };
        assert_eq!(line, 3);
        assert!(
            excerpt.contains("samples: 2,,") && excerpt.contains('^'),
            "{excerpt}"
        );
    }
}
