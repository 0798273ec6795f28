//! The files and folders a run keeps of its own beside the outputs (locks, manifests, the
//! kept frames of a GIF or a video): never opened through a symbolic link, never written
//! through a device, FIFO or socket or into a file with other hard links, and refused with
//! a clear error when something other than what the run makes stands at their name. A link planted at such a name cannot
//! turn the run's writes against a file elsewhere. Links the user made to the outputs'
//! folders are followed as usual: only the last component of these paths is guarded.

use std::fs::{File, OpenOptions};
use std::io;
use std::path::Path;

use super::naming::non_file_kind;

/// Opens the run's own file `path` with `options`, without following a link at its name
/// and without waiting on a FIFO; refuses anything but a regular file.
pub(crate) fn open(path: &Path, options: &mut OpenOptions) -> io::Result<File> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK);
    }
    let file = options.open(path).map_err(|e| explained(path, e))?;
    let metadata = file.metadata()?;
    if !metadata.is_file() {
        return Err(unexpected(path, &describe(metadata.file_type())));
    }
    if has_other_names(&metadata) {
        return Err(unexpected(path, HARD_LINK));
    }
    Ok(file)
}

/// What a file with other names is, in words: one of the run's own files never has any.
const HARD_LINK: &str = "a hard link to a file that has other names";

/// Whether the file of `metadata` has other hard links than the one opened.
fn has_other_names(metadata: &std::fs::Metadata) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        metadata.nlink() > 1
    }
    #[cfg(not(unix))]
    {
        let _ = metadata;
        false
    }
}

/// Opens the run's own file `path` to read, if it is there.
pub(crate) fn open_to_read(path: &Path) -> io::Result<File> {
    open(path, File::options().read(true))
}

/// Makes the run's own folder `path` (and the output's folders it is in, following links
/// there), or finds it made by an earlier run; refuses a link, a file or anything else at
/// its name.
pub(crate) fn create_folder(path: &Path) -> io::Result<()> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)?;
    }
    match std::fs::create_dir(path) {
        Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
            let kind = std::fs::symlink_metadata(path)?.file_type();
            if kind.is_dir() {
                Ok(())
            } else {
                Err(unexpected(path, &describe(kind)))
            }
        }
        made => made,
    }
}

/// What stands at the run's own name `path` that the run would not write (a link, a
/// folder, a device…), if anything: for `check`, which refuses it before a run does.
pub(crate) fn unexpected_at(path: &Path, folder: bool) -> Option<String> {
    let metadata = std::fs::symlink_metadata(path).ok()?;
    let kind = metadata.file_type();
    let expected = if folder {
        kind.is_dir()
    } else {
        kind.is_file()
    };
    if !expected {
        return Some(describe(kind));
    }
    (!folder && has_other_names(&metadata)).then(|| HARD_LINK.to_string())
}

/// The error for a `what` found at the run's own name `path`.
pub(crate) fn unexpected(path: &Path, what: &str) -> io::Error {
    io::Error::new(
        io::ErrorKind::AlreadyExists,
        format!(
            "{} is {what}, where this run keeps a file of its own; lensing does not write \
             through it: remove it, or render to another path",
            path.display()
        ),
    )
}

/// The error of opening `path`, explained when it failed because a link is at its name.
fn explained(path: &Path, error: io::Error) -> io::Error {
    let is_link = std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink());
    if is_link {
        unexpected(path, "a symbolic link")
    } else {
        error
    }
}

/// What a file of type `kind` is, in words with an article.
fn describe(kind: std::fs::FileType) -> String {
    if kind.is_symlink() {
        return "a symbolic link".into();
    }
    non_file_kind(kind).map_or_else(|| "a file".into(), |name| format!("a {name}"))
}

/// The device and inode of the file of `metadata`, which tell it from another of the same
/// name; `(0, 0)` where the system does not tell them (every file then looks the same).
pub(crate) fn identity(metadata: &std::fs::Metadata) -> (u64, u64) {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        (metadata.dev(), metadata.ino())
    }
    #[cfg(not(unix))]
    {
        let _ = metadata;
        (0, 0)
    }
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;
    use crate::testing::Scratch;
    use std::io::Write;
    use std::os::unix::fs::symlink;

    #[test]
    fn a_planted_link_is_refused_and_its_target_untouched() {
        let dir = Scratch::new("own-link");
        let target = dir.join("precious.txt");
        std::fs::write(&target, b"keep me").unwrap();
        let lock = dir.join(".a.png.lock");
        symlink(&target, &lock).unwrap();
        let error = open(&lock, File::options().write(true).create(true)).unwrap_err();
        assert!(error.to_string().contains("is a symbolic link"), "{error}");
        assert!(open_to_read(&lock).is_err());
        assert_eq!(std::fs::read(&target).unwrap(), b"keep me");
        assert_eq!(
            unexpected_at(&lock, false).as_deref(),
            Some("a symbolic link")
        );
    }

    #[test]
    fn a_planted_hard_link_is_refused_and_its_file_untouched() {
        let dir = Scratch::new("own-hard-link");
        let precious = dir.join("precious.txt");
        std::fs::write(&precious, b"keep me").unwrap();
        let lock = dir.join(".a.png.lock");
        std::fs::hard_link(&precious, &lock).unwrap();
        let error = open(&lock, File::options().write(true).create(true)).unwrap_err();
        assert!(error.to_string().contains("a hard link"), "{error}");
        assert_eq!(unexpected_at(&lock, false).as_deref(), Some(HARD_LINK));
        assert_eq!(std::fs::read(&precious).unwrap(), b"keep me");
    }

    #[test]
    fn a_fifo_or_folder_is_refused_without_waiting() {
        let dir = Scratch::new("own-fifo");
        let fifo = dir.join(".a.png.manifest");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        assert!(made.unwrap().success(), "mkfifo makes the FIFO");
        let error = open_to_read(&fifo).unwrap_err();
        assert!(error.to_string().contains("is a FIFO"), "{error}");
        let folder = dir.join(".b.png.lock");
        std::fs::create_dir(&folder).unwrap();
        assert!(open(&folder, File::options().read(true).write(true)).is_err());
        assert_eq!(unexpected_at(&folder, false).as_deref(), Some("a folder"));
        assert_eq!(unexpected_at(&folder, true), None);
    }

    #[test]
    fn a_regular_file_opens_and_a_folder_is_made_once_but_never_through_a_link() {
        let dir = Scratch::new("own-ok");
        let file = dir.join(".a.png.lock");
        let mut opened = open(&file, File::options().write(true).create(true)).unwrap();
        opened.write_all(b"pid").unwrap();
        assert_eq!(std::fs::read(&file).unwrap(), b"pid");
        let kept = dir.join(".a.gif.frames");
        create_folder(&kept).unwrap();
        create_folder(&kept).unwrap();
        let elsewhere = dir.join("elsewhere");
        std::fs::create_dir(&elsewhere).unwrap();
        let linked = dir.join(".b.gif.frames");
        symlink(&elsewhere, &linked).unwrap();
        let error = create_folder(&linked).unwrap_err();
        assert!(error.to_string().contains("is a symbolic link"), "{error}");
        assert_eq!(
            unexpected_at(&linked, true).as_deref(),
            Some("a symbolic link")
        );
    }
}
