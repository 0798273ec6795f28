//! What each file of an output was rendered from, so that `--resume` skips only what is
//! complete and current: a hidden text file beside the output (`.NAME.manifest`) with a
//! line per file written, `SETTINGS CONTENTS NAME` (two 16-digit hex fingerprints and the
//! file's name; the files are in the manifest's folder), the last line of a name being the
//! one that counts, so that the output's path may be written another way
//! (`./out/f.png`) and still find its records.
//!
//! SETTINGS is the fingerprint of everything the file was rendered from (the program,
//! the frame's settings, cameras and animated parameters, the output's own settings:
//! [`crate::sequence::Sequence::frame_fingerprint`]); CONTENTS that of the file's
//! bytes once written. A line is appended as each file is finished, so a killed run leaves
//! the record of every file it finished; a torn last line is ignored.

use std::collections::HashMap;
use std::ffi::{OsStr, OsString};
use std::fs::File;
use std::io::{self, BufRead, BufReader, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use crate::encode::atomic::write_atomically;
use crate::encode::own_files;
use crate::fingerprint::Fingerprint;

/// The records of one output's files.
#[derive(Debug)]
pub(super) struct Manifest {
    path: PathBuf,
    /// By file name.
    records: HashMap<OsString, Record>,
}

/// What one file was rendered from, and what it held.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Record {
    settings: u64,
    contents: u64,
}

/// Whether a file on disk is the one a frame's settings would render.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Verdict {
    /// Recorded with these settings and unchanged since: it may be skipped.
    Complete,
    /// Not there: it is simply rendered.
    Missing,
    /// There, but with no record of how it was rendered (an older run, or a file put there).
    Unrecorded,
    /// Rendered from other settings.
    OtherSettings,
    /// Changed since it was written (truncated, edited or replaced).
    Changed,
    /// Empty: recorded, but nothing is in it now.
    Empty,
}

impl Verdict {
    /// Why a file with this verdict is rendered again, in words; `None` if it is complete
    /// or was never there.
    pub(super) fn reason(self) -> Option<&'static str> {
        match self {
            Verdict::Complete | Verdict::Missing => None,
            Verdict::Unrecorded => Some("has no record of how it was rendered"),
            Verdict::OtherSettings => Some("was rendered with other settings"),
            Verdict::Changed => Some("changed or was truncated after it was written"),
            Verdict::Empty => Some("is empty"),
        }
    }
}

impl Manifest {
    /// The records in the file at `path` (none if it does not exist). With `compact`, the
    /// file is rewritten (atomically) with only the last record of each file that still
    /// exists, so that it does not grow with every run; a file that holds nothing else (one
    /// line for each such record) is left as it is.
    pub(super) fn open(path: PathBuf, compact: bool) -> io::Result<Manifest> {
        let (records, lines) = match own_files::open_to_read(&path) {
            Ok(file) => read_records(BufReader::new(file))?,
            Err(e) if e.kind() == io::ErrorKind::NotFound => (HashMap::new(), 0),
            Err(e) => return Err(e),
        };
        let mut manifest = Manifest { path, records };
        if compact && !manifest.records.is_empty() {
            let folder = manifest.folder();
            manifest
                .records
                .retain(|name, _| folder.join(name).is_file());
            if lines != manifest.records.len() {
                manifest.rewrite()?;
            }
        }
        Ok(manifest)
    }

    /// The folder of the manifest and its files.
    fn folder(&self) -> PathBuf {
        self.path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
    }

    /// Whether `file` (in the manifest's folder) is complete for a frame whose settings
    /// fingerprint is `settings`. Reads the whole file to compare its contents with the
    /// record.
    pub(super) fn verdict(&self, file: &Path, settings: u64) -> Verdict {
        if !file.is_file() {
            return Verdict::Missing;
        }
        let Some(record) = file.file_name().and_then(|name| self.records.get(name)) else {
            return Verdict::Unrecorded;
        };
        if record.settings != settings {
            return Verdict::OtherSettings;
        }
        if std::fs::metadata(file).is_ok_and(|m| m.len() == 0) {
            return Verdict::Empty;
        }
        match Fingerprint::of_file(file) {
            Ok(contents) if contents == record.contents => Verdict::Complete,
            _ => Verdict::Changed,
        }
    }

    /// Records that `file` (in the manifest's folder), just written, was rendered from
    /// `settings`: fingerprints its contents and appends the line.
    pub(super) fn record(&mut self, file: &Path, settings: u64) -> io::Result<()> {
        let Some(name) = file.file_name() else {
            return Ok(());
        };
        let record = Record {
            settings,
            contents: Fingerprint::of_file(file)?,
        };
        // Opened for each record and closed after it, so that a run of many outputs does
        // not hold a file open for each manifest.
        if let Some(line) = line(name, record) {
            self.open_for_appending()?.write_all(line.as_bytes())?;
        }
        self.records.insert(name.to_os_string(), record);
        Ok(())
    }

    /// The manifest file opened to append to, its folder made if need be, and a line break
    /// written first if a killed run left its last line torn.
    fn open_for_appending(&self) -> io::Result<File> {
        std::fs::create_dir_all(self.folder())?;
        let mut file = own_files::open(
            &self.path,
            File::options().create(true).read(true).append(true),
        )?;
        let length = file.metadata()?.len();
        if length > 0 {
            let mut last = [0];
            file.seek(SeekFrom::Start(length - 1))?;
            file.read_exact(&mut last)?;
            if last != *b"\n" {
                file.write_all(b"\n")?;
            }
        }
        Ok(file)
    }

    /// Writes the file anew with one line per record.
    fn rewrite(&self) -> io::Result<()> {
        let mut records: Vec<(&OsString, &Record)> = self.records.iter().collect();
        records.sort();
        let text: String = records
            .into_iter()
            .filter_map(|(file, record)| line(file, *record))
            .collect();
        write_atomically(&self.path, |out| out.write_all(text.as_bytes()))
    }
}

/// The manifest line of `record` for the file `name`; `None` for a name that a line cannot
/// hold (one with a line break, or not UTF-8), which is then never skipped.
fn line(name: &OsStr, record: Record) -> Option<String> {
    let name = name.to_str().filter(|name| !name.contains(['\n', '\r']))?;
    Some(format!(
        "{:016x} {:016x} {name}\n",
        record.settings, record.contents
    ))
}

/// The records of a manifest's lines, the last of each name winning, and the number of
/// lines; lines that do not parse (a torn last line) are left out.
fn read_records(reader: impl BufRead) -> io::Result<(HashMap<OsString, Record>, usize)> {
    let mut records = HashMap::new();
    let mut lines = 0;
    for line in reader.split(b'\n') {
        let line = line?;
        lines += 1;
        let Ok(line) = std::str::from_utf8(&line) else {
            continue;
        };
        let mut parts = line.splitn(3, ' ');
        let (Some(settings), Some(contents), Some(name)) =
            (parts.next(), parts.next(), parts.next())
        else {
            continue;
        };
        let hex = |text: &str| {
            (text.len() == 16)
                .then(|| u64::from_str_radix(text, 16).ok())
                .flatten()
        };
        if let (Some(settings), Some(contents)) = (hex(settings), hex(contents))
            && !name.is_empty()
        {
            records.insert(OsString::from(name), Record { settings, contents });
        }
    }
    Ok((records, lines))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::Scratch;

    #[test]
    fn a_file_is_complete_only_with_its_settings_and_its_bytes() {
        let dir = Scratch::new("manifest");
        let frame = dir.join("f.0001.png");
        let other = dir.join("f.0002.png");
        let path = dir.join(".f.####.png.manifest");
        let mut manifest = Manifest::open(path.clone(), true).unwrap();
        assert_eq!(manifest.verdict(&frame, 7), Verdict::Missing);
        std::fs::write(&frame, b"frame one").unwrap();
        assert_eq!(manifest.verdict(&frame, 7), Verdict::Unrecorded);
        manifest.record(&frame, 7).unwrap();
        std::fs::write(&other, b"frame two").unwrap();
        manifest.record(&other, 8).unwrap();
        // Read back from the file, as a later run does.
        let reread = Manifest::open(path.clone(), false).unwrap();
        assert_eq!(reread.verdict(&frame, 7), Verdict::Complete);
        assert_eq!(reread.verdict(&frame, 9), Verdict::OtherSettings);
        assert_eq!(reread.verdict(&other, 8), Verdict::Complete);
        std::fs::write(&frame, b"frame on").unwrap();
        assert_eq!(reread.verdict(&frame, 7), Verdict::Changed);
        // A torn line is ignored; the last record of a name wins; compacting drops files
        // that are gone.
        std::fs::write(&frame, b"frame one again").unwrap();
        let mut manifest = Manifest::open(path.clone(), false).unwrap();
        manifest.record(&frame, 10).unwrap();
        std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap()
            .write_all(b"0123")
            .unwrap();
        std::fs::remove_file(&other).unwrap();
        let compacted = Manifest::open(path.clone(), true).unwrap();
        assert_eq!(compacted.verdict(&frame, 10), Verdict::Complete);
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text.lines().count(), 1, "{text}");
        assert!(text.ends_with(" f.0001.png\n"), "{text}");
        // A record appended after a torn line is kept.
        std::fs::write(&path, b"0123").unwrap();
        let mut manifest = Manifest::open(path.clone(), false).unwrap();
        manifest.record(&frame, 11).unwrap();
        let reread = Manifest::open(path.clone(), false).unwrap();
        assert_eq!(reread.verdict(&frame, 11), Verdict::Complete);
    }

    /// A manifest with one line for each file that exists is not rewritten when a run
    /// opens it to compact it (a rewrite would sort its lines); one with more is.
    #[test]
    fn compacting_leaves_a_compact_manifest_as_it_is() {
        let dir = Scratch::new("manifest-compact");
        let path = dir.join(".f.####.png.manifest");
        let mut manifest = Manifest::open(path.clone(), true).unwrap();
        for (name, settings) in [("f.0002.png", 2), ("f.0001.png", 1)] {
            std::fs::write(dir.join(name), name).unwrap();
            manifest.record(&dir.join(name), settings).unwrap();
        }
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.find("f.0002").unwrap() < text.find("f.0001").unwrap());
        let reopened = Manifest::open(path.clone(), true).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), text);
        assert_eq!(
            reopened.verdict(&dir.join("f.0001.png"), 1),
            Verdict::Complete
        );
        let mut manifest = reopened;
        manifest.record(&dir.join("f.0001.png"), 3).unwrap();
        Manifest::open(path.clone(), true).unwrap();
        let compacted = std::fs::read_to_string(&path).unwrap();
        assert_eq!(compacted.lines().count(), 2, "{compacted}");
        assert!(compacted.find("f.0001").unwrap() < compacted.find("f.0002").unwrap());
    }
}
