//! Child programs (ffmpeg, ffprobe) run so that they cannot hang a render: every write to
//! a child's input and every wait for it to finish gives up once the child has made no
//! progress for [`timeout`] (`LENSING_FFMPEG_TIMEOUT` seconds, 60 by default), and stops
//! at once when the run is asked to stop (Ctrl-C, SIGTERM, SIGHUP). A child that gives up
//! or is stopped is killed by its owner.

use std::io::{self, Read, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, ExitStatus, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, sync_channel};
use std::time::{Duration, Instant};

/// The environment variable that sets [`timeout`], in whole seconds.
pub(crate) const TIMEOUT_VARIABLE: &str = "LENSING_FFMPEG_TIMEOUT";

/// How long a child may go without progress when the variable is not set.
const DEFAULT_TIMEOUT: Duration = Duration::from_secs(60);

/// How often a wait looks at the child and at the stop flag.
const TICK: Duration = Duration::from_millis(20);

/// How long a child program may go without progress (reading its input, writing its file,
/// exiting) before it is taken to hang: `LENSING_FFMPEG_TIMEOUT` seconds, or 60; a value
/// that is not a whole number of seconds from 1 is an error, in words.
pub(crate) fn timeout() -> Result<Duration, String> {
    timeout_of(std::env::var_os(TIMEOUT_VARIABLE).as_deref())
}

/// The timeout the variable's `value` sets.
fn timeout_of(value: Option<&std::ffi::OsStr>) -> Result<Duration, String> {
    let Some(value) = value else {
        return Ok(DEFAULT_TIMEOUT);
    };
    value
        .to_str()
        .and_then(|text| text.trim().parse::<u64>().ok())
        .filter(|&seconds| seconds >= 1)
        .map(Duration::from_secs)
        .ok_or_else(|| {
            format!(
                "the environment variable {TIMEOUT_VARIABLE} must be a whole number of \
                 seconds from 1, got {:?}",
                value.to_string_lossy()
            )
        })
}

/// The error of a child `program` that made no progress for `limit` while doing `what`.
pub(crate) fn hung(program: &str, what: &str, limit: Duration) -> io::Error {
    io::Error::new(
        io::ErrorKind::TimedOut,
        format!(
            "{program} {what} for {} s and was stopped (a longer wait is set with \
             {TIMEOUT_VARIABLE}=SECONDS)",
            limit.as_secs()
        ),
    )
}

/// The error of a run asked to stop while a child was working.
pub(crate) fn stopped() -> io::Error {
    io::Error::new(io::ErrorKind::Interrupted, "the run was asked to stop")
}

/// What a finished child printed and how it ended.
pub(crate) struct Finished {
    pub(crate) status: ExitStatus,
    pub(crate) stdout: Vec<u8>,
    pub(crate) stderr: String,
}

/// Runs `command` (its input empty) to its end, killing it if it has not ended within
/// `limit` or once `stop` is set.
pub(crate) fn run_bounded(
    command: &mut Command,
    limit: Duration,
    stop: &AtomicBool,
) -> io::Result<Finished> {
    let program = command.get_program().to_string_lossy().into_owned();
    let mut child = command
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()?;
    let stdout = collect(child.stdout.take());
    let stderr = collect(child.stderr.take());
    let status = wait_bounded(&mut child, limit, stop, || false);
    if status.is_err() {
        let _ = child.kill();
        let _ = child.wait();
    }
    let status = status.map_err(|e| match e.kind() {
        io::ErrorKind::TimedOut => hung(&program, "did not answer", limit),
        _ => e,
    })?;
    Ok(Finished {
        status,
        stdout: stdout.within(limit),
        stderr: String::from_utf8_lossy(&stderr.within(limit)).into_owned(),
    })
}

/// All that a child writes to one of its pipes, read by a thread of its own.
pub(crate) struct Collected(Receiver<Vec<u8>>);

impl Collected {
    /// What was read, once the pipe has closed, waiting at most `limit` for that (a
    /// program's own child may hold the pipe open after it exits).
    pub(crate) fn within(self, limit: Duration) -> Vec<u8> {
        self.0.recv_timeout(limit).unwrap_or_default()
    }
}

/// Reads all of `pipe`, a child's output, on a thread of its own.
pub(crate) fn collect(pipe: Option<impl Read + Send + 'static>) -> Collected {
    let (sender, receiver) = sync_channel(1);
    std::thread::spawn(move || {
        let mut bytes = Vec::new();
        if let Some(mut pipe) = pipe {
            let _ = pipe.read_to_end(&mut bytes);
        }
        let _ = sender.send(bytes);
    });
    Collected(receiver)
}

/// Waits for `child` to exit; gives up with a `TimedOut` error once `progressed` (asked at
/// every tick) has not said yes for `limit`, and with an `Interrupted` one when `stop` is
/// set. The child is left running when it gives up.
pub(crate) fn wait_bounded(
    child: &mut Child,
    limit: Duration,
    stop: &AtomicBool,
    mut progressed: impl FnMut() -> bool,
) -> io::Result<ExitStatus> {
    let mut last_progress = Instant::now();
    loop {
        if let Some(status) = child.try_wait()? {
            return Ok(status);
        }
        if stop.load(Ordering::Relaxed) {
            return Err(stopped());
        }
        if progressed() {
            last_progress = Instant::now();
        } else if last_progress.elapsed() >= limit {
            return Err(io::Error::from(io::ErrorKind::TimedOut));
        }
        std::thread::sleep(TICK);
    }
}

/// A child's input, written by a thread of its own so that a write never blocks the run:
/// a write gives up once the child has taken nothing of it for `limit`, or when `stop` is
/// set. Dropping it closes the input (once the thread has written what it was given).
pub(crate) struct BoundedInput {
    /// Hands the thread what to write; dropped to close the input.
    sender: Option<SyncSender<Vec<u8>>>,
    /// The thread's answer to each write.
    results: Receiver<io::Result<()>>,
    /// Bytes the child has taken so far, counted by the thread.
    taken: Arc<AtomicU64>,
    limit: Duration,
    stop: Arc<AtomicBool>,
}

/// How many bytes the thread writes at a time, so that progress is seen within a frame.
const CHUNK: usize = 64 << 10;

impl BoundedInput {
    /// `pipe`, written with these bounds.
    pub(crate) fn new(pipe: ChildStdin, limit: Duration, stop: Arc<AtomicBool>) -> BoundedInput {
        let (sender, writes) = sync_channel::<Vec<u8>>(0);
        let (answers, results) = sync_channel(1);
        let taken = Arc::new(AtomicU64::new(0));
        let counted = Arc::clone(&taken);
        std::thread::spawn(move || {
            let mut pipe = pipe;
            for bytes in writes {
                let result = bytes.chunks(CHUNK).try_for_each(|chunk| {
                    pipe.write_all(chunk)?;
                    counted.fetch_add(chunk.len() as u64, Ordering::Relaxed);
                    Ok(())
                });
                let failed = result.is_err();
                if answers.send(result).is_err() || failed {
                    break;
                }
            }
        });
        BoundedInput {
            sender: Some(sender),
            results,
            taken,
            limit,
            stop,
        }
    }

    /// Writes all of `bytes`; a `TimedOut` error if the child took nothing for the limit,
    /// an `Interrupted` one if the run was asked to stop, or the pipe's own error.
    pub(crate) fn write_all(&mut self, bytes: Vec<u8>) -> io::Result<()> {
        let gone = || io::Error::from(io::ErrorKind::BrokenPipe);
        let sender = self.sender.as_ref().ok_or_else(gone)?;
        sender.send(bytes).map_err(|_| gone())?;
        let mut last_progress = Instant::now();
        let mut taken = self.taken.load(Ordering::Relaxed);
        loop {
            match self.results.recv_timeout(TICK) {
                Ok(result) => return result,
                Err(RecvTimeoutError::Disconnected) => return Err(gone()),
                Err(RecvTimeoutError::Timeout) => {}
            }
            if self.stop.load(Ordering::Relaxed) {
                return Err(stopped());
            }
            let now = self.taken.load(Ordering::Relaxed);
            if now != taken {
                (taken, last_progress) = (now, Instant::now());
            } else if last_progress.elapsed() >= self.limit {
                // The thread stays blocked until the child is killed; it then ends.
                self.sender = None;
                return Err(io::Error::from(io::ErrorKind::TimedOut));
            }
        }
    }
}

/// The size of the file at `path` (0 if it cannot be read).
pub(crate) fn size_of(path: &Path) -> u64 {
    std::fs::metadata(path).map_or(0, |m| m.len())
}

/// The size and modification time of the file at `path`, to watch a child write it: one
/// or the other changes as long as it writes (moving data within the file, as ffmpeg's
/// `+faststart` does at the end, changes only the time).
pub(crate) fn written_state(path: &Path) -> Option<(u64, std::time::SystemTime)> {
    let metadata = std::fs::metadata(path).ok()?;
    Some((metadata.len(), metadata.modified().ok()?))
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    #[test]
    fn a_child_that_never_ends_is_killed_after_the_limit() {
        let started = Instant::now();
        let mut command = Command::new("sleep");
        command.arg("30");
        let never = AtomicBool::new(false);
        let error = run_bounded(&mut command, Duration::from_millis(200), &never)
            .err()
            .expect("gives up");
        assert_eq!(error.kind(), io::ErrorKind::TimedOut);
        assert!(
            error.to_string().contains("sleep did not answer"),
            "{error}"
        );
        assert!(started.elapsed() < Duration::from_secs(10));
    }

    #[test]
    fn a_child_that_stops_reading_fails_a_write_and_a_stop_ends_it_at_once() {
        let spawn = || {
            Command::new("sleep")
                .arg("30")
                .stdin(Stdio::piped())
                .spawn()
                .unwrap()
        };
        let big = vec![0_u8; 1 << 20];
        let mut child = spawn();
        let stop = Arc::new(AtomicBool::new(false));
        let pipe = child.stdin.take().unwrap();
        let mut input = BoundedInput::new(pipe, Duration::from_millis(200), stop);
        let error = input.write_all(big.clone()).unwrap_err();
        assert_eq!(error.kind(), io::ErrorKind::TimedOut);
        child.kill().unwrap();
        child.wait().unwrap();

        let mut child = spawn();
        let stop = Arc::new(AtomicBool::new(true));
        let pipe = child.stdin.take().unwrap();
        let mut input = BoundedInput::new(pipe, Duration::from_secs(600), stop);
        let error = input.write_all(big).unwrap_err();
        assert_eq!(error.kind(), io::ErrorKind::Interrupted);
        child.kill().unwrap();
        child.wait().unwrap();
    }

    #[test]
    fn the_timeout_is_whole_seconds_from_one_or_refused_in_words() {
        use std::ffi::OsStr;
        assert_eq!(timeout_of(None), Ok(DEFAULT_TIMEOUT));
        assert_eq!(
            timeout_of(Some(OsStr::new("5"))),
            Ok(Duration::from_secs(5))
        );
        for bad in ["0", "-3", "1.5", "soon", ""] {
            let error = timeout_of(Some(OsStr::new(bad))).unwrap_err();
            assert!(error.contains(TIMEOUT_VARIABLE), "{bad}: {error}");
        }
    }
}
