//! Outputs that would destroy what a render needs: no output may write over one of the
//! render's inputs (its RON file and every texture it names), compared by resolved path
//! and by device and inode, and none may lie inside another output's kept-frames folder
//! (`.NAME.frames/`), which is removed once that output is written.

use std::ops::Range;
use std::path::{Path, PathBuf};

use super::{Context, Result};
use crate::encode::naming::{FileNames, normalised_path};
use crate::encode::{Output, own_files};

/// One input of a render, as found on disk.
struct Input<'a> {
    /// As the render names it.
    path: &'a Path,
    /// The names it is reached by, absolute: resolved through every link, and with only
    /// its folder resolved (a link at its own name, which an output's rename would replace,
    /// is a name of it too).
    names: [PathBuf; 2],
    /// Its device and inode.
    identity: (u64, u64),
    /// Whether it has other hard links (else no other name in a folder is the same file).
    linked: bool,
}

/// Checks that no file a run of `frames` writes is one of `inputs` (the RON file first,
/// then its textures): a path resolved to the same file, or another hard link to it.
pub(crate) fn check_no_input_overwritten(
    ctx: &Context,
    outputs: &[Output],
    frames: &Range<u32>,
    inputs: &[PathBuf],
) -> Result<()> {
    let cwd = std::env::current_dir().unwrap_or_default();
    let found: Vec<Input> = inputs.iter().filter_map(|p| input(p)).collect();
    for (i, output) in outputs.iter().enumerate() {
        for (names, numbers) in output.file_sets(frames) {
            let folder = normalised_path(&names.folder(), &cwd);
            let normalised = names.normalised(&cwd);
            for input in &found {
                let same_path = input.names.iter().any(|name| {
                    let in_folder = name.parent() == Some(folder.as_path())
                        && name
                            .file_name()
                            .and_then(|file| names.number_of_name(file, &numbers))
                            .is_some();
                    // A frame number in a folder's name (`seq/####/t.png`).
                    in_folder || normalised.number_of_file(name, &numbers).is_some()
                });
                let same_file = same_path || is_among(&names, &numbers, input);
                if same_file {
                    let what = if input.path == inputs[0] {
                        "the RON file being rendered"
                    } else {
                        "a texture this render reads"
                    };
                    return Err(ctx.invalid(
                        &format!("outputs[{i}].path"),
                        format!(
                            "would write over {}, which is {what}; an output may not be one \
                             of its render's inputs: render to another path",
                            input.path.display()
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The input at `path`, if it is there.
fn input(path: &Path) -> Option<Input<'_>> {
    let real = path.canonicalize().ok()?;
    let folder = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.canonicalize().ok()?,
        _ => std::env::current_dir().ok()?.canonicalize().ok()?,
    };
    let as_named = folder.join(path.file_name()?);
    let (identity, names) = identity(&real)?;
    Some(Input {
        path,
        identity,
        linked: names > 1,
        names: [real, as_named],
    })
}

/// The device and inode of the file at `path` (through links), with its number of hard
/// links; `(0, 0)` and 1 where the system does not tell.
fn identity(path: &Path) -> Option<((u64, u64), u64)> {
    let metadata = std::fs::metadata(path).ok()?;
    #[cfg(unix)]
    let names = std::os::unix::fs::MetadataExt::nlink(&metadata);
    #[cfg(not(unix))]
    let names = 1;
    Some((own_files::identity(&metadata), names))
}

/// Whether one of the existing files of `names` for `numbers` is `input` by another name
/// than those compared: a hard link to it (looked for only where it has one), or, where the
/// frame number is in a folder's name and those folders may be links, a file through them
/// (each frame's file looked up).
fn is_among(names: &FileNames, numbers: &Range<u32>, input: &Input) -> bool {
    if cfg!(not(unix)) {
        return false;
    }
    let same = |path: &Path| identity(path).is_some_and(|(id, _)| id == input.identity);
    if names.numbers_folders() {
        numbers
            .clone()
            .any(|number| same(&names.file(number, None)))
    } else if input.linked {
        names.existing(numbers).iter().any(|(path, _)| same(path))
    } else {
        false
    }
}

/// Checks that no file of a run's `outputs` lies inside the kept-frames folder of a GIF or
/// a video of the sequence (`sequence_outputs`), under its own name or that of a run of
/// these `frames`, comparing the folders made absolute and resolved.
pub(crate) fn check_none_in_kept_frames(
    ctx: &Context,
    outputs: &[Output],
    frames: &Range<u32>,
    sequence_outputs: &[Output],
) -> Result<()> {
    let cwd = std::env::current_dir().unwrap_or_default();
    let kept: Vec<(usize, PathBuf, PathBuf)> = outputs
        .iter()
        .zip(sequence_outputs)
        .enumerate()
        .filter(|(_, (output, _))| output.kind().is_sequence_wide())
        .flat_map(|(j, (part, whole))| [(j, part), (j, whole)])
        .map(|(j, output)| {
            let folder = output.sidecar("frames");
            (j, normalised_path(&folder, &cwd), folder)
        })
        .collect();
    for (i, output) in outputs.iter().enumerate() {
        for (names, _) in output.file_sets(frames) {
            let folder = normalised_path(&names.folder(), &cwd);
            let inside = kept.iter().find(|(_, real, _)| folder.starts_with(real));
            if let Some((j, _, kept)) = inside {
                return Err(ctx.invalid(
                    &format!("outputs[{i}].path"),
                    format!(
                        "lies inside {}, the folder where outputs[{j}] keeps its frames while \
                         it is made, which is removed once it is written: render to another \
                         path",
                        kept.display()
                    ),
                ));
            }
        }
    }
    Ok(())
}
