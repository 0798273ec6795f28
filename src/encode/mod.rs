//! Writes rendered films to files: PNG stills and sequences, animated GIFs, OpenEXR
//! sequences with render passes; stereo layouts; frame-numbered names. Every file is written
//! atomically. Nothing here knows any physics.

pub mod atomic;
pub mod exr;
pub mod gif;
pub mod naming;
pub mod png;
pub mod stereo;

use std::path::PathBuf;

pub use png::PngCompression;

use crate::color::tone::DisplayTransform;
use crate::error::Error;
use crate::render::Film;
use exr::ExrSettings;
use gif::GifSettings;
use naming::FileNames;
use stereo::StereoLayout;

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
    /// What kind of file.
    pub kind: OutputKind,
    /// The path as written in the sequence file.
    pub path: PathBuf,
    /// How frame numbers become file names.
    pub names: FileNames,
    /// The number written for frame 0.
    pub start_number: u32,
    /// How the two images of a frame (a stereo camera's eyes, or a scene and its
    /// comparison) are arranged.
    pub layout: StereoLayout,
}

impl Output {
    /// The names of the images this output writes per frame: one, or with two views
    /// and the `Separate` layout the two eyes'.
    pub fn views(&self, two_views: bool) -> &'static [Option<&'static str>] {
        if two_views && self.layout == StereoLayout::Separate {
            &[Some("left"), Some("right")]
        } else {
            &[None]
        }
    }

    /// The files this output writes for frame `index` (every frame of a GIF goes into the
    /// same file).
    pub fn files(&self, index: u32, two_views: bool) -> Vec<PathBuf> {
        let number = match self.kind {
            OutputKind::Gif(_) => 0,
            _ => self.start_number.saturating_add(index),
        };
        self.views(two_views)
            .iter()
            .map(|view| self.names.file(number, *view))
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
