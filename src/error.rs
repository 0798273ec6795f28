//! The errors a user can meet, each naming the file, the place and the rule broken.

use std::path::PathBuf;

/// Everything that can go wrong loading, rendering or writing.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The RON text does not parse, or does not fit the format.
    #[error("{}:{line}:{column}: {message}\n{excerpt}", file.display())]
    Syntax {
        /// The RON file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What was wrong and what was expected.
        message: String,
        /// The offending line with a caret under the column.
        excerpt: String,
    },
    /// A value breaks a rule.
    #[error("{}: {field}: {rule}", file.display())]
    Invalid {
        /// The RON file.
        file: PathBuf,
        /// Where in the file, e.g. `scene.disk.inner`.
        field: String,
        /// The rule and the offending value.
        rule: String,
    },
    /// The run was interrupted (Ctrl-C); finished frames are kept.
    #[error(
        "interrupted after {frames} finished frames, which are kept; the frame in progress was \
         discarded (render again with --resume to continue)"
    )]
    Interrupted {
        /// Frames finished before the interruption.
        frames: u32,
    },
    /// An output file could not be written.
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        /// The output file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

impl Error {
    /// The same error, with a field under `from` (such as `scene.disk.inner`) renamed to lie
    /// under `to` (`compare.disk.inner`): for parts of a file checked by the same code.
    pub fn in_field(self, from: &str, to: &str) -> Error {
        match self {
            Error::Invalid { file, field, rule } => {
                let field = match field.strip_prefix(from) {
                    Some(rest) if rest.is_empty() || rest.starts_with('.') => format!("{to}{rest}"),
                    _ => field,
                };
                Error::Invalid { file, field, rule }
            }
            other => other,
        }
    }

    /// The process exit code for this error: 2 for bad input, 1 for a failure while running.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Read { .. } | Error::Syntax { .. } | Error::Invalid { .. } => 2,
            Error::Write { .. } | Error::Interrupted { .. } => 1,
        }
    }
}
