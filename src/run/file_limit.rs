//! How many files a run may hold open at once. A run holds a lock file open for every
//! output for as long as it runs (two for a `--frames` part of a sequence of files) and
//! two pipes for every video's ffmpeg, so hundreds of outputs pass the usual soft limit of
//! 1024 open files. A run therefore raises its soft `RLIMIT_NOFILE` to the hard limit, as
//! many servers do, and `check` refuses a sequence whose run would need more than that.

use std::ops::Range;

use crate::encode::{Output, OutputKind};

/// Files a run holds open besides its outputs' (standard streams, the executable's
/// libraries, a texture or a frame being written, the probe of ffmpeg), with room to spare.
const RESERVED_FILES: u64 = 64;

/// The open files a run of `frames` (of `total`) of `outputs` needs at once.
pub(crate) fn files_needed(outputs: &[Output], frames: &Range<u32>, total: u32) -> u64 {
    let part = *frames != (0..total);
    let per_output = |output: &Output| -> u64 {
        match output.kind() {
            OutputKind::Video(_) => 1 + 2 * output.files(0).len() as u64,
            kind if part && !kind.is_sequence_wide() => 2,
            _ => 1,
        }
    };
    RESERVED_FILES + outputs.iter().map(per_output).sum::<u64>()
}

/// The most files this process can have open once [`raise_to_hard_limit`] has run: the
/// hard limit (on macOS at most `OPEN_MAX`, 10240); `None` where the system does not say.
pub(crate) fn most_files() -> Option<u64> {
    #[cfg(unix)]
    {
        use nix::sys::resource::{Resource, getrlimit};
        let (_, hard) = getrlimit(Resource::RLIMIT_NOFILE).ok()?;
        Some(capped(hard))
    }
    #[cfg(not(unix))]
    {
        None
    }
}

/// `hard` as far as a soft limit can be raised: on macOS no further than `OPEN_MAX`.
#[cfg(unix)]
fn capped(hard: u64) -> u64 {
    if cfg!(target_os = "macos") {
        hard.min(10_240)
    } else {
        hard
    }
}

/// Raises this process's soft limit of open files to [`most_files`]; where that is
/// refused the limit stays as it was (`check` has said what a run needs).
pub(crate) fn raise_to_hard_limit() {
    #[cfg(unix)]
    {
        use nix::sys::resource::{Resource, getrlimit, setrlimit};
        if let Ok((soft, hard)) = getrlimit(Resource::RLIMIT_NOFILE)
            && soft < capped(hard)
        {
            let _ = setrlimit(Resource::RLIMIT_NOFILE, capped(hard), hard);
        }
    }
}
