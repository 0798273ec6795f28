//! What each file of an output was rendered from, so that `--resume` skips only what is
//! complete and current: a hidden text file beside the output (`.NAME.manifest`) with a
//! line per file written, `SETTINGS CONTENTS NAME` (two 16-digit hex fingerprints and the
//! file's path), the last line of a name being the one that counts.
//!
//! SETTINGS is the fingerprint of everything the file was rendered from (the program's
//! version, the frame's settings, cameras and animated parameters, the output's own
//! settings: [`crate::sequence::Sequence::frame_fingerprint`]); CONTENTS that of the file's
//! bytes once written. A line is appended as each file is finished, so a killed run leaves
//! the record of every file it finished; a torn last line is ignored.

use std::collections::HashMap;
use std::fs::File;
use std::io::{self, BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use crate::encode::atomic::write_atomically;
use crate::fingerprint::Fingerprint;

/// The records of one output's files.
#[derive(Debug)]
pub struct Manifest {
    path: PathBuf,
    records: HashMap<PathBuf, Record>,
    /// Open for appending, once the first record is added.
    appending: Option<File>,
}

/// What one file was rendered from, and what it held.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Record {
    settings: u64,
    contents: u64,
}

/// Whether a file on disk is the one a frame's settings would render.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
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
}

impl Verdict {
    /// Why a file with this verdict is rendered again, in words; `None` if it is complete
    /// or was never there.
    pub fn reason(self) -> Option<&'static str> {
        match self {
            Verdict::Complete | Verdict::Missing => None,
            Verdict::Unrecorded => Some("has no record of how it was rendered"),
            Verdict::OtherSettings => Some("was rendered with other settings"),
            Verdict::Changed => Some("changed or was truncated after it was written"),
        }
    }
}

impl Manifest {
    /// The records in the file at `path` (none if it does not exist). With `compact`, the
    /// file is rewritten (atomically) with only the last record of each file that still
    /// exists, so that it does not grow with every run.
    pub fn open(path: PathBuf, compact: bool) -> io::Result<Manifest> {
        let records = match File::open(&path) {
            Ok(file) => read_records(BufReader::new(file))?,
            Err(e) if e.kind() == io::ErrorKind::NotFound => HashMap::new(),
            Err(e) => return Err(e),
        };
        let mut manifest = Manifest {
            path,
            records,
            appending: None,
        };
        if compact && !manifest.records.is_empty() {
            manifest.records.retain(|file, _| file.is_file());
            manifest.rewrite()?;
        }
        Ok(manifest)
    }

    /// Whether `file` is complete for a frame whose settings fingerprint is `settings`.
    /// Reads the whole file to compare its contents with the record.
    pub fn verdict(&self, file: &Path, settings: u64) -> Verdict {
        if !file.is_file() {
            return Verdict::Missing;
        }
        let Some(record) = self.records.get(file) else {
            return Verdict::Unrecorded;
        };
        if record.settings != settings {
            return Verdict::OtherSettings;
        }
        match Fingerprint::of_file(file) {
            Ok(contents) if contents == record.contents => Verdict::Complete,
            _ => Verdict::Changed,
        }
    }

    /// Records that `file`, just written, was rendered from `settings`: fingerprints its
    /// contents and appends the line.
    pub fn record(&mut self, file: &Path, settings: u64) -> io::Result<()> {
        let record = Record {
            settings,
            contents: Fingerprint::of_file(file)?,
        };
        if self.appending.is_none() {
            if let Some(folder) = self.path.parent().filter(|p| !p.as_os_str().is_empty()) {
                std::fs::create_dir_all(folder)?;
            }
            let file = File::options().create(true).append(true).open(&self.path)?;
            self.appending = Some(file);
        }
        if let (Some(out), Some(line)) = (&mut self.appending, line(file, record)) {
            out.write_all(line.as_bytes())?;
        }
        self.records.insert(file.to_path_buf(), record);
        Ok(())
    }

    /// Writes the file anew with one line per record.
    fn rewrite(&self) -> io::Result<()> {
        let mut records: Vec<(&PathBuf, &Record)> = self.records.iter().collect();
        records.sort();
        let text: String = records
            .into_iter()
            .filter_map(|(file, record)| line(file, *record))
            .collect();
        write_atomically(&self.path, |out| out.write_all(text.as_bytes()))
    }
}

/// The manifest line of `record` for `file`; `None` for a name that a line cannot hold
/// (one with a line break), which is then never skipped.
fn line(file: &Path, record: Record) -> Option<String> {
    let name = file.to_str().filter(|name| !name.contains(['\n', '\r']))?;
    Some(format!(
        "{:016x} {:016x} {name}\n",
        record.settings, record.contents
    ))
}

/// The records of a manifest's lines, the last of each name winning; lines that do not
/// parse (a torn last line) are left out.
fn read_records(reader: impl BufRead) -> io::Result<HashMap<PathBuf, Record>> {
    let mut records = HashMap::new();
    for line in reader.split(b'\n') {
        let line = line?;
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
            records.insert(PathBuf::from(name), Record { settings, contents });
        }
    }
    Ok(records)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scratch::Scratch;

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
        assert!(text.ends_with(&format!("{}\n", frame.display())), "{text}");
    }
}
