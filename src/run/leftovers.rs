//! What killed runs leave beside the outputs: temporary files (`.NAME.PPPPPPPPNNNNNNNN.partial`,
//! see [`crate::encode::atomic`]) and the range locks of `--frames` runs. A run holding
//! its outputs' locks removes those no live run can be using: the partial files of the
//! files it writes (no other run writes them while it holds their locks), and, for an
//! output it holds whole (every frame, or a GIF or a video), the partial files of its
//! manifest and kept frames. Range locks no run holds are removed by [`super::lock`].

use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use crate::encode::Output;

/// Removes the partial files that earlier runs left of the files a run of `frames` writes
/// for `outputs`, and, where `whole_run` or for a GIF or a video, of the outputs' own
/// records. What cannot be removed is left: it is only litter.
pub(super) fn remove_partials(outputs: &[Output], frames: &Range<u32>, whole_run: bool) {
    // Each folder listed once: a sequence may have hundreds of outputs in one.
    let mut listed: HashMap<PathBuf, Vec<(PathBuf, PathBuf)>> = HashMap::new();
    let mut partials = |folder: &Path| -> Vec<(PathBuf, PathBuf)> {
        listed
            .entry(folder.to_path_buf())
            .or_insert_with(|| partials_in(folder))
            .clone()
    };
    for output in outputs {
        for (names, numbers) in output.file_sets(frames) {
            let folder = names.folder();
            for (partial, name) in partials(&folder) {
                if names.number_of_file(&folder.join(name), &numbers).is_some() {
                    let _ = std::fs::remove_file(partial);
                }
            }
        }
        if whole_run || output.kind().is_sequence_wide() {
            let manifest = output.sidecar("manifest");
            let folder = manifest
                .parent()
                .map_or_else(PathBuf::new, Path::to_path_buf);
            for (partial, name) in partials(&folder) {
                if Some(name.as_os_str()) == manifest.file_name() {
                    let _ = std::fs::remove_file(partial);
                }
            }
            for (partial, _) in partials_in(&output.sidecar("frames")) {
                let _ = std::fs::remove_file(partial);
            }
        }
    }
}

/// The partial files in `folder` (`.` for an empty path), each with the name of the file
/// it was to become.
fn partials_in(folder: &Path) -> Vec<(PathBuf, PathBuf)> {
    let listed = if folder.as_os_str().is_empty() {
        Path::new(".")
    } else {
        folder
    };
    let Ok(entries) = std::fs::read_dir(listed) else {
        return Vec::new();
    };
    entries
        .filter_map(|entry| {
            let name = entry.ok()?.file_name();
            let final_name = final_name_of(name.to_str()?)?;
            Some((folder.join(&name), PathBuf::from(final_name)))
        })
        .collect()
}

/// The name a temporary file named `name` was to become, if `name` is one.
fn final_name_of(name: &str) -> Option<&str> {
    let inner = name.strip_prefix('.')?.strip_suffix(".partial")?;
    let (final_name, id) = inner.rsplit_once('.')?;
    let is_id = id.len() == 16 && id.bytes().all(|b| b.is_ascii_hexdigit());
    (is_id && !final_name.is_empty()).then_some(final_name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::encode::atomic::temporary_path;

    #[test]
    fn a_temporary_name_gives_back_the_name_it_was_made_for() {
        for name in ["f.0001.png", ".f.####.png.manifest", "a.mp4"] {
            let temporary = temporary_path(Path::new(name));
            let temporary = temporary.to_str().unwrap();
            assert_eq!(final_name_of(temporary), Some(name));
        }
        assert_eq!(final_name_of(".f.0001.png.partial"), None);
        assert_eq!(final_name_of("f.0001.png.0000000100000000.partial"), None);
        assert_eq!(final_name_of(".f.0001.png.00000001000000zz.partial"), None);
    }
}
