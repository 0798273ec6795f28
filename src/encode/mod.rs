//! Writes rendered films to files: PNG stills and sequences, animated GIFs, OpenEXR
//! sequences with render passes; the layouts of frames with two images; frame-numbered
//! names. Every file is written atomically. Nothing here knows any physics.

pub(crate) mod atomic;
pub mod exr;
pub mod gif;
pub mod layout;
pub(crate) mod naming;
pub mod png;

use std::path::PathBuf;

pub use png::PngCompression;

use crate::color::tone::DisplayTransform;
use crate::error::Error;
use crate::render::Film;
use exr::ExrSettings;
use gif::GifSettings;
use layout::Layout;
use naming::FileNames;

/// What kind of file an output is.
#[derive(Clone, Debug, PartialEq)]
pub enum OutputKind {
    /// sRGB PNG, 8 or 16 bits per channel, one file per frame.
    Png {
        /// Deflate effort.
        compression: PngCompression,
        /// 16 bits per channel instead of 8.
        sixteen_bit: bool,
    },
    /// One animated GIF of all frames.
    Gif(GifSettings),
    /// Linear OpenEXR with passes, one file per frame.
    Exr(ExrSettings),
}

/// One output of a sequence.
#[derive(Clone, Debug, PartialEq)]
pub struct Output {
    kind: OutputKind,
    names: FileNames,
    start_number: u32,
    layout: Layout,
    images: &'static [Option<&'static str>],
}

impl Output {
    /// The output of `kind` at `path` (a run of `#` marks the frame number) for a sequence
    /// of `frames` frames with `views` images each (1, or 2 arranged by `layout`), numbering
    /// frame 0 as `start_number`.
    pub(crate) fn new(
        kind: OutputKind,
        path: &str,
        frames: u32,
        views: usize,
        start_number: u32,
        layout: Layout,
    ) -> Output {
        let one_file = matches!(kind, OutputKind::Gif(_));
        let images: &'static [Option<&'static str>] = if views == 2 && layout == Layout::Separate {
            &[Some("left"), Some("right")]
        } else {
            &[None]
        };
        Output {
            names: FileNames::new(path, frames > 1 && !one_file),
            kind,
            start_number,
            layout,
            images,
        }
    }

    /// What kind of file it is.
    pub fn kind(&self) -> &OutputKind {
        &self.kind
    }

    /// How the two images of a frame (a stereo camera's eyes, or a scene and its
    /// comparison) are arranged.
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// The files this output writes for frame `index`, one per image of its layout (every
    /// frame of a GIF goes into the same file).
    pub fn files(&self, index: u32) -> Vec<PathBuf> {
        let number = match self.kind {
            OutputKind::Gif(_) => 0,
            _ => self.start_number.saturating_add(index),
        };
        self.images
            .iter()
            .map(|image| self.names.file(number, *image))
            .collect()
    }

    /// The number of frame 0's files.
    pub fn start_number(&self) -> u32 {
        self.start_number
    }

    /// The file names as printf patterns (`shot.%04d.png`), one per image of its layout,
    /// for numbered outputs (what ffmpeg's image-sequence input reads); empty for a single
    /// file.
    pub fn printf_patterns(&self) -> Vec<String> {
        self.images
            .iter()
            .filter_map(|image| self.names.printf_pattern(*image))
            .collect()
    }

    /// Whether the output shows display values (8-bit or 16-bit sRGB) rather than the
    /// linear film.
    pub fn is_display_referred(&self) -> bool {
        !matches!(self.kind, OutputKind::Exr(_))
    }

    /// Writes one image of a frame-by-frame output (PNG or EXR) to `path`, atomically,
    /// through `transform` for PNG. GIF frames are gathered by the caller instead.
    pub fn write_image(
        &self,
        film: &Film,
        transform: &DisplayTransform,
        path: &std::path::Path,
    ) -> Result<(), Error> {
        let result = match &self.kind {
            OutputKind::Png {
                compression,
                sixteen_bit,
            } => png::write_png(film, transform, *compression, *sixteen_bit, path),
            OutputKind::Exr(settings) => exr::write_exr(film, settings, path),
            OutputKind::Gif(_) => Ok(()),
        };
        result.map_err(|source| Error::Write {
            path: path.to_path_buf(),
            source,
        })
    }
}
