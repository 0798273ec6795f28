//! The outputs' folders, watched while a run goes: a folder removed (or replaced) during a
//! run stops it at the next frame with a clear error, rather than rendering every frame
//! into re-created folders while the records of what was written are lost.

use std::io;
use std::path::{Path, PathBuf};

use crate::encode::{Output, own_files};
use crate::error::{Error, write_error};

/// The folders of a run's outputs, as they were when it started.
pub(super) struct OutputFolders {
    folders: Vec<(PathBuf, Option<Identity>)>,
}

/// What tells one folder from another of the same name: its device and inode.
type Identity = (u64, u64);

impl OutputFolders {
    /// The folders of `outputs` (where their records are), which exist once the run holds
    /// their locks.
    pub(super) fn watch(outputs: &[Output]) -> OutputFolders {
        let mut folders: Vec<(PathBuf, Option<Identity>)> = Vec::new();
        for output in outputs {
            let manifest = output.sidecar("manifest");
            let folder = match manifest.parent() {
                Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
                _ => PathBuf::from("."),
            };
            if folders.iter().all(|(known, _)| *known != folder) {
                let identity = identity(&folder);
                folders.push((folder, identity));
            }
        }
        OutputFolders { folders }
    }

    /// An error if a folder is gone or is another folder now.
    pub(super) fn check(&self) -> Result<(), Error> {
        for (folder, was) in &self.folders {
            if was.is_some() && identity(folder) != *was {
                return Err(write_error(folder)(io::Error::new(
                    io::ErrorKind::NotFound,
                    "this output folder was removed or replaced while the render ran; the \
                     render stops here rather than render the rest for nothing (what it \
                     wrote there went with the folder)",
                )));
            }
        }
        Ok(())
    }
}

/// The identity of the folder at `path`, if it is there: its device and inode, or where the
/// system does not tell them, only that it is there.
fn identity(path: &Path) -> Option<Identity> {
    let metadata = std::fs::metadata(path).ok()?;
    Some(own_files::identity(&metadata))
}
