//! File names of outputs: a run of `#` in a path is the zero-padded frame number
//! (`shot.####.exr` → `shot.0001.exr`), as compositing tools expect; the two images of a
//! frame written as separate files (the `Separate` layout) put their name before the number
//! (`shot.left.0001.exr`).

use std::path::PathBuf;

/// Frame-number padding of multi-frame outputs whose path has no `#`.
pub const DEFAULT_PADDING: usize = 4;

/// How an output path turns into file names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FileNames {
    /// Everything before the frame number (or before the extension when not numbered).
    prefix: String,
    /// Digits of the frame number; 0 when the output is a single file.
    padding: usize,
    /// Everything after the frame number (the extension, with its dot).
    suffix: String,
}

impl FileNames {
    /// Names for `path`. A run of `#` marks the frame number; without one, a multi-frame
    /// output gets `.####` before the extension and a single frame keeps `path` as it is.
    pub fn new(path: &str, multi_frame: bool) -> FileNames {
        if let Some(start) = path.find('#') {
            let run = path[start..].chars().take_while(|&c| c == '#').count();
            return FileNames {
                prefix: path[..start].to_string(),
                padding: run,
                suffix: path[start + run..].to_string(),
            };
        }
        let (stem, extension) = split_extension(path);
        if multi_frame {
            FileNames {
                prefix: format!("{stem}."),
                padding: DEFAULT_PADDING,
                suffix: extension.to_string(),
            }
        } else {
            FileNames {
                prefix: stem.to_string(),
                padding: 0,
                suffix: extension.to_string(),
            }
        }
    }

    /// The file for frame number `number`, of image `view` (`left`, `right`) where the two
    /// images of a frame go to separate files.
    pub fn file(&self, number: u32, view: Option<&str>) -> PathBuf {
        let (prefix, suffix, width) = (&self.prefix, &self.suffix, self.padding);
        PathBuf::from(match (view, width) {
            (None, 0) => format!("{prefix}{suffix}"),
            (None, _) => format!("{prefix}{number:0width$}{suffix}"),
            (Some(view), 0) => format!("{prefix}.{view}{suffix}"),
            (Some(view), _) => format!("{prefix}{view}.{number:0width$}{suffix}"),
        })
    }

    /// The names as a printf pattern with the frame number as `%0Nd` (what ffmpeg's image
    /// sequence input reads), for numbered outputs; `None` for a single file.
    pub fn printf_pattern(&self, view: Option<&str>) -> Option<String> {
        let (prefix, suffix, width) = (&self.prefix, &self.suffix, self.padding);
        (width > 0).then(|| match view {
            None => format!("{prefix}%0{width}d{suffix}"),
            Some(view) => format!("{prefix}{view}.%0{width}d{suffix}"),
        })
    }
}

/// ("dir/name", ".ext") of a path; the extension is empty when there is none.
fn split_extension(path: &str) -> (&str, &str) {
    let name_start = path.rfind('/').map_or(0, |i| i + 1);
    match path[name_start..].rfind('.') {
        Some(dot) if dot > 0 => path.split_at(name_start + dot),
        _ => (path, ""),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printf_patterns_name_the_same_files_and_single_files_have_none() {
        let names = FileNames::new("out/shot.####.png", true);
        for view in [None, Some("left")] {
            let pattern = names.printf_pattern(view).unwrap();
            assert_eq!(pattern.matches("%04d").count(), 1, "{pattern}");
            let named = PathBuf::from(pattern.replace("%04d", "0042"));
            assert_eq!(named, names.file(42, view));
        }
        assert!(
            FileNames::new("still.png", false)
                .printf_pattern(None)
                .is_none()
        );
    }

    #[test]
    fn hashes_become_the_padded_frame_number() {
        let names = FileNames::new("out/shot.####.exr", true);
        assert_eq!(names.file(7, None), PathBuf::from("out/shot.0007.exr"));
        assert_eq!(names.file(12345, None), PathBuf::from("out/shot.12345.exr"));
        let names = FileNames::new("out/shot_##.png", false);
        assert_eq!(names.file(3, None), PathBuf::from("out/shot_03.png"));
    }

    #[test]
    fn sequences_without_hashes_are_numbered_before_the_extension() {
        let names = FileNames::new("out/orbit.png", true);
        assert_eq!(names.file(1, None), PathBuf::from("out/orbit.0001.png"));
        assert_eq!(
            names.file(1, Some("left")),
            PathBuf::from("out/orbit.left.0001.png")
        );
    }

    #[test]
    fn stills_keep_their_name_and_eyes_go_before_the_extension() {
        let names = FileNames::new("out/pair.png", false);
        assert_eq!(names.file(1, None), PathBuf::from("out/pair.png"));
        assert_eq!(
            names.file(1, Some("right")),
            PathBuf::from("out/pair.right.png")
        );
        let names = FileNames::new("out.v2/noext", false);
        assert_eq!(
            names.file(1, Some("left")),
            PathBuf::from("out.v2/noext.left")
        );
    }
}
