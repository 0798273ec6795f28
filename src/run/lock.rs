//! One run at a time per output: an advisory lock on a hidden file beside each output's
//! files (`.NAME.lock`), which the kernel releases when the process ends however it ends.
//!
//! A run of every frame holds the output's lock exclusively. A run of part of the frames
//! (`--frames`) of an output with a file per frame holds it shared, together with an
//! exclusive lock on `.NAME.frames-A-B.lock` of its own range, so that the tasks of a job
//! array, each rendering its own range, run side by side while a second run of the whole
//! output, or of the same range, is refused. The holder of an exclusive lock writes
//! `pid P on host H since T` into its lock file; the message of a refused run quotes it,
//! and removes the file when it lets go. A run that takes a lock then checks that the file
//! it locked is still the one of that name (not one removed meanwhile), and else tries
//! again, so that two runs never hold locks on two files of the same name. Shared locks
//! leave their file, which other runs may hold too; a killed run leaves its file, which
//! the kernel has unlocked.

use std::fs::{File, TryLockError};
use std::io::{self, Read, Seek, Write};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use crate::encode::{Output, own_files};
use crate::error::{Error, write_error};

/// The locks a run holds on its outputs, released when dropped.
#[derive(Debug)]
pub(super) struct OutputLocks {
    _locks: Vec<Lock>,
}

/// One lock held on a lock file.
#[derive(Debug)]
struct Lock {
    file: File,
    path: PathBuf,
    mode: Mode,
}

impl Drop for Lock {
    /// Removes an exclusive lock's file before the lock is let go (when the file closes),
    /// so that a run that opened it meanwhile finds it gone and tries again.
    fn drop(&mut self) {
        if self.mode == Mode::Exclusive && is_the_file_at(&self.file, &self.path) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// Whether `file` is the file now at `path` (the same device and inode); where that
/// cannot be told, it is taken to be.
fn is_the_file_at(file: &File, path: &Path) -> bool {
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(open), Ok(named)) => own_files::identity(&open) == own_files::identity(&named),
        _ => false,
    }
}

/// How many times a lock is tried when the file locked turns out to have been removed.
const LOCK_ATTEMPTS: usize = 5;

/// Locks every output of a run of `frames` of a sequence of `total` frames, read from
/// `file`; refuses, naming the run that holds a lock, if any output is being rendered.
/// Creates the outputs' folders when missing.
pub(super) fn lock_outputs(
    file: &Path,
    outputs: &[Output],
    frames: &Range<u32>,
    total: u32,
) -> Result<OutputLocks, Error> {
    let mut files = Vec::new();
    for (i, output) in outputs.iter().enumerate() {
        let refuse = |holder: String| Error::Invalid {
            file: file.to_path_buf(),
            field: format!("outputs[{i}].path"),
            rule: format!(
                "{} is being rendered by another run ({holder}); wait for it to finish or \
                 render to another path",
                output.pattern()
            ),
        };
        let whole = output.sidecar("lock");
        let part_of_frames = !output.kind().is_sequence_wide() && *frames != (0..total);
        if part_of_frames {
            let range = output.sidecar(&format!("frames-{}-{}.lock", frames.start, frames.end));
            files.push(lock(&whole, Mode::Shared).map_err(|e| lock_error(&whole, e, &refuse))?);
            files.push(lock_range(&range).map_err(|e| lock_error(&range, e, &refuse))?);
            if let Some(other) = overlapping_range_held(&whole, frames) {
                return Err(refuse(format!(
                    "an overlapping --frames run: {}",
                    holder(&other)
                )));
            }
            remove_stale_range_locks(&whole, Some(&range));
        } else {
            let locked = lock(&whole, Mode::Exclusive).map_err(|e| match e {
                Failure::Held => refuse(holders_of_parts(&whole).unwrap_or_else(|| holder(&whole))),
                other @ Failure::Io(_) => lock_error(&whole, other, &refuse),
            })?;
            remove_stale_range_locks(&whole, None);
            files.push(locked);
        }
    }
    Ok(OutputLocks { _locks: files })
}

/// How a lock is held.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    Shared,
    Exclusive,
}

/// Why a lock was not taken.
enum Failure {
    /// Another process holds it.
    Held,
    /// The lock file could not be made or opened.
    Io(io::Error),
}

/// The error for `failure` to lock `path`.
fn lock_error(path: &Path, failure: Failure, refuse: &impl Fn(String) -> Error) -> Error {
    match failure {
        Failure::Held => refuse(holder(path)),
        Failure::Io(source) => write_error(path)(source),
    }
}

/// Opens (creating it and its folder if need be) and locks `path` without waiting; an
/// exclusive holder records itself in the file.
fn lock(path: &Path, mode: Mode) -> Result<Lock, Failure> {
    if let Some(folder) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(folder).map_err(Failure::Io)?;
    }
    for _ in 0..LOCK_ATTEMPTS {
        let mut file = open_and_lock(path, mode)?;
        if is_the_file_at(&file, path) {
            if mode == Mode::Exclusive {
                record_holder(&mut file).map_err(Failure::Io)?;
            }
            return Ok(Lock {
                file,
                path: path.to_path_buf(),
                mode,
            });
        }
    }
    Err(Failure::Held)
}

/// Opens (creating it if need be) and locks the file at `path` without waiting.
fn open_and_lock(path: &Path, mode: Mode) -> Result<File, Failure> {
    let file = own_files::open(
        path,
        File::options()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false),
    )
    .map_err(Failure::Io)?;
    let taken = match mode {
        Mode::Shared => file.try_lock_shared(),
        Mode::Exclusive => file.try_lock(),
    };
    match taken {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => return Err(Failure::Held),
        Err(TryLockError::Error(e)) => return Err(Failure::Io(e)),
    }
    Ok(file)
}

/// Writes this process's id, host and start time into its lock file.
fn record_holder(file: &mut File) -> io::Result<()> {
    file.set_len(0)?;
    file.rewind()?;
    let text = format!(
        "pid {} on host {} since {}\n",
        std::process::id(),
        host_name(),
        utc_now()
    );
    file.write_all(text.as_bytes())?;
    file.flush()
}

/// What the lock file at `path` says of its holder.
fn holder(path: &Path) -> String {
    let mut text = String::new();
    let said = own_files::open_to_read(path).and_then(|mut f| f.read_to_string(&mut text));
    match said.ok().map(|_| text.trim()).filter(|t| !t.is_empty()) {
        Some(text) => format!("{text}; lock file {}", path.display()),
        None => format!("lock file {}", path.display()),
    }
}

/// Takes the exclusive lock of a run's own range, trying a second time a moment later if
/// it is held: another run's check for overlapping ranges holds it for an instant.
fn lock_range(range: &Path) -> Result<Lock, Failure> {
    match lock(range, Mode::Exclusive) {
        Err(Failure::Held) => {
            std::thread::sleep(std::time::Duration::from_millis(50));
            lock(range, Mode::Exclusive)
        }
        taken => taken,
    }
}

/// Whether `lock` is held by another process (a shared probe, let go at once).
fn is_held(lock: &Path) -> bool {
    own_files::open_to_read(lock)
        .is_ok_and(|f| matches!(f.try_lock_shared(), Err(TryLockError::WouldBlock)))
}

/// The range locks beside the output lock `whole` (`.NAME.frames-A-B.lock`), with the
/// frames each names, sorted.
fn range_locks(whole: &Path) -> Vec<(Range<u32>, PathBuf)> {
    let Some(stem) = whole
        .file_name()
        .and_then(|n| n.to_str())
        .and_then(|n| n.strip_suffix(".lock"))
    else {
        return Vec::new();
    };
    let folder = whole
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let prefix = format!("{stem}.frames-");
    let mut locks: Vec<(Range<u32>, PathBuf)> = std::fs::read_dir(folder)
        .into_iter()
        .flatten()
        .filter_map(|entry| {
            let path = entry.ok()?.path();
            let name = path.file_name()?.to_str()?;
            let (start, end) = name
                .strip_prefix(&prefix)?
                .strip_suffix(".lock")?
                .split_once('-')?;
            Some((start.parse().ok()?..end.parse().ok()?, path))
        })
        .collect();
    locks.sort_by_key(|(range, _)| (range.start, range.end));
    locks
}

/// A range lock beside `whole` of frames that overlap `frames` (but are not `frames`
/// itself), held by another run, if there is one.
fn overlapping_range_held(whole: &Path, frames: &Range<u32>) -> Option<PathBuf> {
    range_locks(whole)
        .into_iter()
        .filter(|(range, _)| {
            range != frames && range.start < frames.end && frames.start < range.end
        })
        .map(|(_, path)| path)
        .find(|path| is_held(path))
}

/// Removes the range locks beside the output lock `whole` that no run holds, left by
/// killed `--frames` runs, but for `own` (the caller's). Each is removed while this run
/// holds it exclusively and only if it is still the file of that name, as a lock's own
/// file is ([`Lock`]'s drop): a run that opened it meanwhile finds, once it holds it, that
/// it is no longer the file of that name, and tries again. A file that cannot be opened as
/// one of the run's own (another user's, a planted link) is left.
fn remove_stale_range_locks(whole: &Path, own: Option<&Path>) {
    for (_, path) in range_locks(whole) {
        if Some(path.as_path()) == own {
            continue;
        }
        let Ok(file) = own_files::open(&path, File::options().read(true).write(true)) else {
            continue;
        };
        if file.try_lock().is_ok() && is_the_file_at(&file, &path) {
            let _ = std::fs::remove_file(&path);
        }
    }
}

/// The runs of part of the frames that hold their range locks beside the lock `whole`, if
/// any do: who they are, for the message of a run of every frame they keep out.
fn holders_of_parts(whole: &Path) -> Option<String> {
    let holders: Vec<String> = range_locks(whole)
        .into_iter()
        .filter(|(_, path)| is_held(path))
        .map(|(_, path)| holder(&path))
        .collect();
    (!holders.is_empty()).then(|| format!("--frames runs: {}", holders.join("; ")))
}

/// This machine's name, as the kernel knows it.
fn host_name() -> String {
    ["/proc/sys/kernel/hostname", "/etc/hostname"]
        .iter()
        .find_map(|path| std::fs::read_to_string(path).ok())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|name| name.trim().to_string())
        .filter(|name| !name.is_empty())
        .unwrap_or_else(|| "unknown".to_string())
}

/// The time now as `YYYY-MM-DD HH:MM:SS UTC`.
fn utc_now() -> String {
    let seconds = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (days, second_of_day) = (seconds / 86_400, seconds % 86_400);
    let (year, month, day) = civil_date(days);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02} UTC",
        second_of_day / 3600,
        second_of_day / 60 % 60,
        second_of_day % 60
    )
}

/// The proleptic Gregorian date `days` after 1970-01-01 (the "civil from days" algorithm
/// of H. Hinnant's date algorithms, in 400-year eras of 146097 days).
fn civil_date(days: u64) -> (u64, u64, u64) {
    let z = days + 719_468;
    let era = z / 146_097;
    let day_of_era = z % 146_097;
    let year_of_era =
        (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let shifted_month = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * shifted_month + 2) / 5 + 1;
    let month = if shifted_month < 10 {
        shifted_month + 3
    } else {
        shifted_month - 9
    };
    let year = year_of_era + era * 400 + u64::from(month <= 2);
    (year, month, day)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::Scratch;

    #[test]
    fn civil_dates_match_known_days() {
        assert_eq!(civil_date(0), (1970, 1, 1));
        assert_eq!(civil_date(59), (1970, 3, 1));
        assert_eq!(civil_date(10_957), (2000, 1, 1));
        assert_eq!(civil_date(11_016), (2000, 2, 29));
        assert_eq!(civil_date(20_805), (2026, 12, 18));
    }

    #[test]
    fn an_exclusive_lock_keeps_out_every_other_and_a_shared_one_only_exclusive_ones() {
        let dir = Scratch::new("locks");
        let path = dir.join("out/.a.png.lock");
        let held = lock(&path, Mode::Exclusive).unwrap_or_else(|_| panic!("first lock"));
        assert!(matches!(lock(&path, Mode::Exclusive), Err(Failure::Held)));
        assert!(matches!(lock(&path, Mode::Shared), Err(Failure::Held)));
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.starts_with(&format!("pid {} on host ", std::process::id())),
            "{text}"
        );
        drop(held);
        assert!(!path.exists(), "an exclusive lock's file goes with it");
        let shared = lock(&path, Mode::Shared).unwrap_or_else(|_| panic!("shared"));
        assert!(lock(&path, Mode::Shared).is_ok(), "shared locks share");
        assert!(matches!(lock(&path, Mode::Exclusive), Err(Failure::Held)));
        drop(shared);
        assert!(path.exists(), "a shared lock leaves its file");
    }

    #[cfg(unix)]
    #[test]
    fn a_file_removed_after_it_was_opened_is_not_the_one_of_its_name() {
        let dir = Scratch::new("lock-identity");
        let path = dir.join(".a.png.lock");
        std::fs::write(&path, b"").unwrap();
        let opened = File::open(&path).unwrap();
        assert!(is_the_file_at(&opened, &path));
        std::fs::remove_file(&path).unwrap();
        assert!(!is_the_file_at(&opened, &path), "removed");
        std::fs::write(&path, b"").unwrap();
        assert!(
            !is_the_file_at(&opened, &path),
            "another file of the same name"
        );
    }
}
