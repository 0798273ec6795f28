//! Standard output for results: a reader that stops early (a closed pipe, as in
//! `lensing check f | head`) is not an error, but a failed write (a full disk, `> /dev/full`)
//! is: the command then says so and exits 1 instead of leaving a cut text behind exit 0.

use std::io::{self, Write};
use std::process::ExitCode;
use std::sync::Mutex;

/// The first write to standard output that failed, other than to a closed pipe.
static FAILED: Mutex<Option<String>> = Mutex::new(None);

/// Writes `bytes` to standard output and flushes them; a failure other than a closed pipe is
/// kept for [`status`], and nothing more is written after it.
pub fn write(bytes: &[u8]) {
    let mut failed = FAILED
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if failed.is_some() {
        return;
    }
    let mut stdout = io::stdout().lock();
    if let Err(error) = stdout.write_all(bytes).and_then(|()| stdout.flush())
        && error.kind() != io::ErrorKind::BrokenPipe
    {
        *failed = Some(error.to_string());
    }
}

/// The exit status of a command that otherwise succeeded: 1, with a message on standard
/// error, if a write to standard output failed.
pub fn status() -> ExitCode {
    let failed = FAILED
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    match failed.as_deref() {
        None => ExitCode::SUCCESS,
        Some(error) => {
            tell!("error: cannot write to standard output: {error}");
            ExitCode::FAILURE
        }
    }
}
