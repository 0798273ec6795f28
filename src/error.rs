//! The errors a user can meet, each naming the file, the place and the rule broken.
//!
//! One convention for causes in the crate's error types: a message says what went wrong, and
//! an underlying error (an operating system's or a decoder's) is its
//! [`std::error::Error::source`], not repeated in the message. [`with_causes`] writes the
//! whole chain, as the command line prints it, and is also how a rule of
//! [`Error::Invalid`], which is a sentence for the user, says why (a texture that cannot be
//! read, a folder that cannot be written).

use std::path::PathBuf;

/// Everything that can go wrong loading, rendering or writing.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read.
    #[error("{}: cannot read", path.display())]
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
    /// The run was interrupted (Ctrl-C): the files of its finished frames are kept; a GIF or
    /// a video it had not finished is not written, but the frames rendered for it are kept
    /// for a resumed run.
    #[error("{}", describe_interruption(*frames, *files_kept, not_written, frames_kept_in))]
    Interrupted {
        /// Frames finished before the interruption.
        frames: u32,
        /// Files written (and kept) before it.
        files_kept: usize,
        /// The GIFs and videos that were not written, since they need every frame.
        not_written: Vec<PathBuf>,
        /// The folders that keep their frames.
        frames_kept_in: Vec<PathBuf>,
    },
    /// An output file could not be written.
    #[error("{}: cannot write", path.display())]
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
    pub(crate) fn in_field(self, from: &str, to: &str) -> Error {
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

/// `error`'s message followed by those of its causes, each after ": ". A cause whose text
/// the message already ends with is not repeated (some libraries' errors, such as the image
/// decoder's, end their own message with their source's).
pub fn with_causes(error: &dyn std::error::Error) -> String {
    let mut message = error.to_string();
    let mut cause = error.source();
    while let Some(error) = cause {
        let text = error.to_string();
        if !message.ends_with(&text) {
            message.push_str(": ");
            message.push_str(&text);
        }
        cause = error.source();
    }
    message
}

/// The [`Error::Write`] of writing `path`, for `map_err`.
pub fn write_error(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    |source| Error::Write {
        path: path.to_path_buf(),
        source,
    }
}

/// What an interrupted run kept and what it did not, in words.
fn describe_interruption(
    frames: u32,
    files_kept: usize,
    not_written: &[PathBuf],
    frames_kept_in: &[PathBuf],
) -> String {
    let kept = match files_kept {
        0 => "no file was written".to_string(),
        1 => "their 1 file is kept".to_string(),
        n => format!("their {n} files are kept"),
    };
    let lost = if not_written.is_empty() {
        String::new()
    } else {
        let names = |paths: &[PathBuf]| -> String {
            let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
            names.join(", ")
        };
        let it = if not_written.len() == 1 { "it" } else { "them" };
        let kept = if frames_kept_in.is_empty() {
            String::new()
        } else {
            format!(
                "; the frames rendered for {it} are kept in {}, so --resume continues {it}",
                names(frames_kept_in)
            )
        };
        format!(
            "; not written yet: {} (a GIF or a video needs every frame{kept})",
            names(not_written)
        )
    };
    format!(
        "interrupted after {frames} finished frames: {kept}{lost}; any frame in progress was \
         discarded (render again with --resume to continue)"
    )
}
