//! File names of outputs: a run of `#` in a path is the zero-padded frame number
//! (`shot.####.exr` → `shot.0001.exr`), as compositing tools expect; the two images of a
//! frame written as separate files (the `Separate` layout) put their name before the number
//! (`shot.left.0001.exr`).

use std::path::{Component, Path, PathBuf};

/// Frame-number padding of multi-frame outputs whose path has no `#`.
pub(crate) const DEFAULT_PADDING: usize = 4;

/// How an output path turns into file names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct FileNames {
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
    pub(crate) fn new(path: &str, multi_frame: bool) -> FileNames {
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
    pub(crate) fn file(&self, number: u32, view: Option<&str>) -> PathBuf {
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
    pub(crate) fn printf_pattern(&self, view: Option<&str>) -> Option<String> {
        let (prefix, suffix, width) = (&self.prefix, &self.suffix, self.padding);
        (width > 0).then(|| match view {
            None => format!("{prefix}%0{width}d{suffix}"),
            Some(view) => format!("{prefix}{view}.%0{width}d{suffix}"),
        })
    }
}

impl FileNames {
    /// The names as written in a file, with the frame number as a run of `#`
    /// (`out/shot.####.png`), or the one name of a single file.
    pub(crate) fn pattern(&self) -> String {
        format!("{}{}{}", self.prefix, "#".repeat(self.padding), self.suffix)
    }

    /// A hidden file beside the files, for a run's own records: `.NAME.SUFFIX` in their
    /// folder, NAME being the last part of [`FileNames::pattern`].
    pub(crate) fn sidecar(&self, suffix: &str) -> PathBuf {
        let pattern = PathBuf::from(self.pattern());
        let name = pattern
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        pattern.with_file_name(format!(".{name}.{suffix}"))
    }

    /// The names of one image of a layout whose two images go to separate files (`view`
    /// `left` or `right`, as [`FileNames::file`] names them); these names for `None`.
    pub(crate) fn of_image(&self, view: Option<&str>) -> FileNames {
        let prefix = match (view, self.padding) {
            (None, _) => self.prefix.clone(),
            (Some(view), 0) => format!("{}.{view}", self.prefix),
            (Some(view), _) => format!("{}{view}.", self.prefix),
        };
        FileNames {
            prefix,
            ..self.clone()
        }
    }

    /// The names with `extra` after the stem: `out/orbit.gif` with `.frames-10-12` is
    /// `out/orbit.frames-10-12.gif`.
    pub(crate) fn with_stem_suffix(&self, extra: &str) -> FileNames {
        FileNames {
            prefix: format!("{}{extra}", self.prefix),
            ..self.clone()
        }
    }

    /// The length in bytes of the file name (the last path component) of frame number
    /// `number`: the longest of numbers up to it.
    pub(crate) fn name_length(&self, number: u32) -> usize {
        self.file(number, None)
            .file_name()
            .map_or(0, std::ffi::OsStr::len)
    }

    /// A file that both these names for frame numbers `numbers` and `other` for
    /// `other_numbers` would write, if there is one. Single files are compared whole;
    /// numbered ones when their names around the number are the same.
    pub(crate) fn shared_file(
        &self,
        numbers: &std::ops::Range<u32>,
        other: &FileNames,
        other_numbers: &std::ops::Range<u32>,
    ) -> Option<PathBuf> {
        match (self.padding, other.padding) {
            (0, 0) => (self.pattern() == other.pattern()).then(|| self.file(0, None)),
            (0, _) => other
                .number_of(&self.pattern(), other_numbers)
                .map(|n| other.file(n, None)),
            (_, 0) => self
                .number_of(&other.pattern(), numbers)
                .map(|n| self.file(n, None)),
            (a, b) => {
                if (&self.prefix, &self.suffix) != (&other.prefix, &other.suffix) {
                    return None;
                }
                // Numbers written alike with both paddings: all of them when the paddings
                // agree, else those with at least the wider padding's digits.
                let alike_from = if a == b {
                    0
                } else {
                    10_u32.saturating_pow((a.max(b) - 1) as u32)
                };
                let from = numbers.start.max(other_numbers.start).max(alike_from);
                (from < numbers.end.min(other_numbers.end)).then(|| self.file(from, None))
            }
        }
    }

    /// These names with the folder made absolute (from `cwd`), without `.` and `..`
    /// components or doubled separators, and with the part of it that exists resolved
    /// through symbolic links, so that `out/b.png`, `./out/b.png`, `out/x/../b.png` and
    /// `link/b.png` (a link to `out`) compare equal. Only the folder part of the prefix
    /// changes: a `#` in `cwd` is not taken for a frame number.
    pub(crate) fn normalised(&self, cwd: &Path) -> FileNames {
        let (folder, start) = match self.prefix.rfind('/') {
            Some(slash) => (&self.prefix[..=slash], &self.prefix[slash + 1..]),
            None => ("", self.prefix.as_str()),
        };
        let folder = resolved(&lexically_clean(&cwd.join(folder)));
        FileNames {
            prefix: format!("{}/{start}", folder.to_string_lossy().trim_end_matches('/')),
            ..self.clone()
        }
    }

    /// The first of these files for frame numbers `numbers` that exists and is not a regular
    /// file (a folder, a device, a FIFO or a socket, seen through any link), with what it is:
    /// found by listing the folder they are in once, not by looking up every name.
    pub(crate) fn existing_non_file(
        &self,
        numbers: &std::ops::Range<u32>,
    ) -> Option<(PathBuf, &'static str)> {
        self.existing(numbers)
            .into_iter()
            .find_map(|(path, kind)| Some((path, non_file_kind(kind)?)))
    }

    /// These files for frame numbers `numbers` that exist, in order, each with its type
    /// seen through any link: found by listing the folder they are in once, not by looking
    /// up every name.
    pub(crate) fn existing(
        &self,
        numbers: &std::ops::Range<u32>,
    ) -> Vec<(PathBuf, std::fs::FileType)> {
        let pattern = PathBuf::from(self.pattern());
        let parent = pattern.parent().filter(|p| !p.as_os_str().is_empty());
        let Ok(entries) = std::fs::read_dir(parent.unwrap_or(Path::new("."))) else {
            return Vec::new();
        };
        let mut found: Vec<(u32, PathBuf, std::fs::FileType)> = entries
            .filter_map(|entry| {
                let entry = entry.ok()?;
                let path = parent.map_or_else(
                    || PathBuf::from(entry.file_name()),
                    |p| p.join(entry.file_name()),
                );
                let number = self.number_of_file(&path, numbers)?;
                let mut kind = entry.file_type().ok()?;
                if kind.is_symlink() {
                    kind = std::fs::metadata(&path).ok()?.file_type();
                }
                Some((number, path, kind))
            })
            .collect();
        found.sort_by_key(|(number, _, _)| *number);
        found
            .into_iter()
            .map(|(_, path, kind)| (path, kind))
            .collect()
    }

    /// The frame number in `numbers` whose file is `path` (0 for a single file), if
    /// `path` is one of these files, as written (compare normalised names with a resolved
    /// path).
    pub(crate) fn number_of_file(
        &self,
        path: &Path,
        numbers: &std::ops::Range<u32>,
    ) -> Option<u32> {
        if self.padding == 0 {
            (path == self.file(0, None)).then_some(0)
        } else {
            self.number_of(path.to_str()?, numbers)
        }
    }

    /// The frame number in `numbers` whose file has the name (last component) `name`, if
    /// one has; `None` also where the frame number is in a folder's name.
    pub(crate) fn number_of_name(
        &self,
        name: &std::ffi::OsStr,
        numbers: &std::ops::Range<u32>,
    ) -> Option<u32> {
        let name = name.to_str()?;
        let start = self.prefix.rsplit('/').next().unwrap_or_default();
        if self.numbers_folders() {
            return None;
        }
        let names = FileNames {
            prefix: start.to_string(),
            ..self.clone()
        };
        names.number_of_file(Path::new(name), numbers)
    }

    /// Whether the frame number is in a folder's name (`seq/####/t.png`).
    pub(crate) fn numbers_folders(&self) -> bool {
        self.suffix.contains('/')
    }

    /// The folder of these files, as written (absolute for [`FileNames::normalised`] names).
    pub(crate) fn folder(&self) -> PathBuf {
        let pattern = PathBuf::from(self.pattern());
        pattern
            .parent()
            .map_or_else(PathBuf::new, Path::to_path_buf)
    }

    /// The frame number in `numbers` whose file is `name`, if `name` is one of these.
    fn number_of(&self, name: &str, numbers: &std::ops::Range<u32>) -> Option<u32> {
        let digits = name
            .strip_prefix(&self.prefix)?
            .strip_suffix(&self.suffix)?;
        let number: u32 = digits.parse().ok()?;
        let written = format!("{number:0width$}", width = self.padding);
        (written == digits && numbers.contains(&number)).then_some(number)
    }
}

/// `path` made absolute (from `cwd`), without `.` and `..` components, and with the part
/// of it that exists resolved through symbolic links: a path to compare with others.
pub(crate) fn normalised_path(path: &Path, cwd: &Path) -> PathBuf {
    resolved(&lexically_clean(&cwd.join(path)))
}

/// `path` without `.` components, and with each `..` taking away the component before it.
fn lexically_clean(path: &Path) -> PathBuf {
    let mut clean = PathBuf::new();
    for part in path.components() {
        match part {
            Component::CurDir => {}
            Component::ParentDir => {
                clean.pop();
            }
            other => clean.push(other),
        }
    }
    clean
}

/// `path` with its longest existing ancestor resolved through symbolic links (the rest,
/// not yet made, kept as it is).
fn resolved(path: &Path) -> PathBuf {
    let mut rest = Vec::new();
    let mut existing = path;
    loop {
        if let Ok(real) = existing.canonicalize() {
            return rest.iter().rev().fold(real, |path, part| path.join(part));
        }
        match (existing.parent(), existing.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name);
                existing = parent;
            }
            _ => return path.to_path_buf(),
        }
    }
}

/// Why `path` cannot name the files of an output of `frames` frames numbered from
/// `start_number`, if it cannot (the run of `#` is checked, so a path without one passes):
///
/// - a still (one frame) is one file, so its path takes no `#`;
/// - the run of `#` must have at least as many as the largest number has digits, or the
///   names would stop being padded and sort out of order (`x.9.png` after `x.10.png`).
///
/// `start_number + frames` must not overflow (checked before).
pub(crate) fn numbering_rule(path: &str, frames: u32, start_number: u32) -> Option<String> {
    let start = path.find('#')?;
    let run = path[start..].chars().take_while(|&c| c == '#').count();
    let (before, after) = (&path[..start], &path[start + run..]);
    if frames == 1 {
        let numbered = format!("{before}{start_number:0run$}{after}");
        let plain = format!("{}{after}", before.trim_end_matches(['.', '_', '-']));
        let name = plain.rsplit('/').next().unwrap_or_default();
        let fix = if name.is_empty() || name.starts_with('.') {
            format!("name it without # (or \"{numbered}\" to keep a number)")
        } else {
            format!("name it without # (\"{plain}\", or \"{numbered}\" to keep a number)")
        };
        return Some(format!(
            "a still (frames: 1) is one file, so its path takes no # frame number; {fix}, or \
             give it more frames; got \"{path}\""
        ));
    }
    let last = start_number + (frames - 1);
    let digits = last.to_string().len();
    (run < digits).then(|| {
        let padded = format!("{before}{}{after}", "#".repeat(digits));
        format!(
            "{frames} frames numbered from {start_number} to {last} need at least {digits} #s, \
             so that their names sort in order (\"{padded}\"), got \"{path}\""
        )
    })
}

/// ("dir/name", ".ext") of a path; the extension is empty when there is none.
fn split_extension(path: &str) -> (&str, &str) {
    let name_start = path.rfind('/').map_or(0, |i| i + 1);
    match path[name_start..].rfind('.') {
        Some(dot) if dot > 0 => path.split_at(name_start + dot),
        _ => (path, ""),
    }
}

/// What a file of type `kind` is, in words, unless it is a regular file.
pub(crate) fn non_file_kind(kind: std::fs::FileType) -> Option<&'static str> {
    if kind.is_file() {
        return None;
    }
    if kind.is_dir() {
        return Some("folder");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_block_device() || kind.is_char_device() {
            return Some("device");
        }
        if kind.is_fifo() {
            return Some("FIFO (named pipe)");
        }
        if kind.is_socket() {
            return Some("socket");
        }
    }
    Some("special file")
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
    fn shared_files_are_found_across_numbers_paddings_and_single_files() {
        let a = FileNames::new("out/a.####.png", true);
        let shared =
            |x: &FileNames, r: std::ops::Range<u32>, y: &FileNames, s| x.shared_file(&r, y, &s);
        // start_number 1 and 2 over 10 frames share 2..=10.
        assert_eq!(
            shared(&a, 1..11, &a, 2..12),
            Some(PathBuf::from("out/a.0002.png"))
        );
        assert_eq!(shared(&a, 1..11, &a, 11..21), None);
        // Padding 4 and 5 agree only from 10000 on.
        let five = FileNames::new("out/a.#####.png", true);
        assert_eq!(
            shared(&a, 1..20_000, &five, 1..20_000),
            Some(PathBuf::from("out/a.10000.png"))
        );
        assert_eq!(shared(&a, 1..9_000, &five, 1..9_000), None);
        // A still named like one of the frames.
        let still = FileNames::new("out/a.0007.png", false);
        assert_eq!(
            shared(&still, 0..1, &a, 1..11),
            Some(PathBuf::from("out/a.0007.png"))
        );
        assert_eq!(shared(&a, 8..11, &still, 0..1), None);
        let other = FileNames::new("out/b.png", false);
        assert_eq!(shared(&other, 0..1, &still, 0..1), None);
        assert_eq!(
            shared(&other, 0..1, &other, 0..1),
            Some(PathBuf::from("out/b.png"))
        );
    }

    #[test]
    fn an_images_names_are_the_files_of_that_image() {
        for names in [
            FileNames::new("out/s.####.png", true),
            FileNames::new("p.png", false),
        ] {
            for view in [None, Some("left"), Some("right")] {
                assert_eq!(names.of_image(view).file(12, None), names.file(12, view));
            }
        }
    }

    #[test]
    fn sidecars_and_subsets_keep_the_folder() {
        let names = FileNames::new("out/shot.####.png", true);
        assert_eq!(
            names.sidecar("lock"),
            PathBuf::from("out/.shot.####.png.lock")
        );
        let gif = FileNames::new("out/orbit.gif", false);
        assert_eq!(
            gif.with_stem_suffix(".frames-10-12").file(0, None),
            PathBuf::from("out/orbit.frames-10-12.gif")
        );
        assert_eq!(names.name_length(12345), "shot.12345.png".len());
        assert_eq!(
            names.of_image(Some("right")).name_length(12345),
            "shot.right.12345.png".len()
        );
    }

    #[test]
    fn normalised_names_compare_equal_however_the_path_is_written() {
        let cwd = Path::new("/projects/shot");
        let a = FileNames::new("out/b.png", false).normalised(cwd);
        let b = FileNames::new("./out//b.png", false).normalised(cwd);
        let c = FileNames::new("/projects/shot/out/./b.png", false).normalised(cwd);
        assert_eq!(a, b);
        assert_eq!(a, c);
        assert_eq!(a.file(0, None), PathBuf::from("/projects/shot/out/b.png"));
        let numbered = FileNames::new("./out/f.####.png", true).normalised(cwd);
        assert_eq!(
            numbered.file(3, None),
            PathBuf::from("/projects/shot/out/f.0003.png")
        );
        // `..` is resolved, and so are symbolic links in the part that exists.
        let up = FileNames::new("out/x/../b.png", false).normalised(cwd);
        assert_eq!(up, a);
        #[cfg(unix)]
        {
            let dir = crate::testing::Scratch::new("normalised-link");
            std::fs::create_dir(dir.join("real")).unwrap();
            std::os::unix::fs::symlink(dir.join("real"), dir.join("link")).unwrap();
            let real = FileNames::new("real/new/c.png", false).normalised(dir.path());
            let link = FileNames::new("link/new/c.png", false).normalised(dir.path());
            assert_eq!(real, link);
        }
        // A `#` in the current folder stays in the folder.
        let hashed = FileNames::new("####.png", true).normalised(Path::new("/home/C#/x"));
        assert_eq!(hashed.file(5, None), PathBuf::from("/home/C#/x/0005.png"));
        let still = FileNames::new("a.0005.png", false).normalised(Path::new("/home/C#/x"));
        assert_eq!(still.file(0, None), PathBuf::from("/home/C#/x/a.0005.png"));
        assert_eq!(
            hashed.shared_file(&(1..10), &still, &(0..1)),
            None,
            "different names"
        );
        let seq = FileNames::new("a.####.png", true).normalised(Path::new("/home/C#/x"));
        assert_eq!(
            seq.shared_file(&(1..10), &still, &(0..1)),
            Some(PathBuf::from("/home/C#/x/a.0005.png"))
        );
    }

    #[test]
    fn a_run_of_hashes_must_hold_the_largest_frame_number() {
        // 9 frames from 1 fit one digit; a tenth is number 10, which needs two.
        assert_eq!(numbering_rule("out/x.#.png", 9, 1), None);
        assert_eq!(numbering_rule("out/x.#.png", 10, 0), None);
        let rule = numbering_rule("out/x.#.png", 10, 1).unwrap();
        assert!(
            rule.contains("10 frames numbered from 1 to 10 need at least 2 #s"),
            "{rule}"
        );
        assert!(rule.contains("(\"out/x.##.png\")"), "{rule}");
        let rule = numbering_rule("f_##.exr", 120, 1).unwrap();
        assert!(rule.contains("120 frames numbered from 1 to 120 need at least 3 #s"));
        // With a start number, the largest number is start + frames − 1.
        assert_eq!(numbering_rule("s.####.exr", 24, 1001), None);
        assert!(numbering_rule("s.####.exr", 9000, 1001).is_some());
        assert_eq!(numbering_rule("s.####.exr", 8999, 1001), None);
        // Without a run of #, the default padding is not this rule's business.
        assert_eq!(numbering_rule("out/x.png", 100_000, 1), None);
        // Whatever the numbers, names that fit the padding sort as the numbers do.
        for (run, frames, start) in [(1, 9, 1), (2, 100, 0), (3, 999, 1), (4, 24, 1001)] {
            let path = format!("x.{}.png", "#".repeat(run));
            assert_eq!(numbering_rule(&path, frames, start), None);
            let names = FileNames::new(&path, true);
            let files: Vec<PathBuf> = (start..start + frames)
                .map(|n| names.file(n, None))
                .collect();
            assert!(files.is_sorted(), "{path}, {frames} frames from {start}");
        }
    }

    #[test]
    fn a_still_takes_no_hashes_and_is_told_its_names() {
        let rule = numbering_rule("out/x.##.png", 1, 1).unwrap();
        assert!(
            rule.starts_with("a still (frames: 1) is one file"),
            "{rule}"
        );
        assert!(
            rule.contains(
                "name it without # (\"out/x.png\", or \"out/x.01.png\" to keep a number)"
            ),
            "{rule}"
        );
        let rule = numbering_rule("out/####.exr", 1, 1001).unwrap();
        assert!(
            rule.contains("name it without # (or \"out/1001.exr\" to keep a number)"),
            "{rule}"
        );
        assert_eq!(numbering_rule("out/still.png", 1, 1), None);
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
