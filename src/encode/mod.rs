//! Writes rendered films to files: PNG stills and sequences, animated GIFs, MP4 and WebM
//! videos (through ffmpeg), OpenEXR sequences with render passes; the layouts of frames
//! with two images; frame-numbered names; one writer per output. Every file is written
//! atomically. Nothing here knows any physics.

pub(crate) mod atomic;
pub mod exr;
pub mod frame_rate;
pub mod gif;
pub mod layout;
pub(crate) mod naming;
pub(crate) mod own_files;
pub mod png;
pub(crate) mod supervise;
pub mod video;
pub mod writer;

use std::ops::Range;
use std::path::PathBuf;

pub use frame_rate::FrameRate;
pub use png::PngCompression;

use exr::ExrSettings;
use gif::GifSettings;
use layout::{Gutter, Layout};
use naming::FileNames;
use video::VideoSettings;

/// What kind of file an output is.
#[derive(Clone, Debug, PartialEq)]
pub enum OutputKind {
    /// sRGB PNG, 8 or 16 bits per channel, one file per frame.
    Png {
        /// Deflate effort.
        compression: PngCompression,
        /// 16 bits per channel instead of 8.
        sixteen_bit: bool,
        /// Whether 8-bit samples are dithered.
        dither: bool,
    },
    /// One animated GIF of all frames.
    Gif(GifSettings),
    /// Linear OpenEXR with passes, one file per frame.
    Exr(ExrSettings),
    /// One MP4 or WebM video of all frames, encoded by ffmpeg.
    Video(VideoSettings),
}

impl OutputKind {
    /// Whether one file holds every frame (GIF, video) rather than one file a frame.
    pub fn is_sequence_wide(&self) -> bool {
        matches!(self, OutputKind::Gif(_) | OutputKind::Video(_))
    }
}

/// One output of a sequence.
#[derive(Clone, Debug, PartialEq)]
pub struct Output {
    kind: OutputKind,
    names: FileNames,
    start_number: u32,
    layout: Layout,
    gutter: Option<Gutter>,
    two_views: bool,
    images: &'static [Option<&'static str>],
}

impl Output {
    /// The output of `kind` at `path` (a run of `#` marks the frame number) for a sequence
    /// of `frames` frames with `views` images each (1, or 2 arranged by `layout`, `gutter`
    /// between them if any), numbering frame 0 as `start_number`.
    pub(crate) fn new(
        kind: OutputKind,
        path: &str,
        frames: u32,
        views: usize,
        start_number: u32,
        (layout, gutter): (Layout, Option<Gutter>),
    ) -> Output {
        let one_file = kind.is_sequence_wide();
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
            gutter: gutter.filter(|_| views == 2),
            two_views: views == 2,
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

    /// The band between its two images, if its layout has one.
    pub fn gutter(&self) -> Option<Gutter> {
        self.gutter
    }

    /// The files this output writes for frame `index`, one per image of its layout (every
    /// frame of a GIF or a video goes into the same file).
    pub fn files(&self, index: u32) -> Vec<PathBuf> {
        let number = self.number(index);
        self.images
            .iter()
            .map(|image| self.names.file(number, *image))
            .collect()
    }

    /// This output for a run of only `range` of the sequence's `frames`: a GIF or video of
    /// a part is not the whole, so it is named `NAME.frames-A-B.EXT` (frames A to B − 1);
    /// outputs of a file a frame stay as they are.
    #[must_use]
    pub fn for_frames(&self, range: &Range<u32>, frames: u32) -> Output {
        if !self.kind.is_sequence_wide() || *range == (0..frames) {
            return self.clone();
        }
        let extra = format!(".frames-{}-{}", range.start, range.end);
        Output {
            names: self.names.with_stem_suffix(&extra),
            ..self.clone()
        }
    }

    /// The output's file names with the frame number as a run of `#`
    /// (`out/shot.####.png`), or its one file's name.
    pub fn pattern(&self) -> String {
        self.names.pattern()
    }

    /// A hidden file beside the output's files for a run's own records (`lock`,
    /// `manifest`): `.NAME.SUFFIX`, NAME the output's file name as written.
    pub fn sidecar(&self, suffix: &str) -> PathBuf {
        self.names.sidecar(suffix)
    }

    /// The file names of each image of a frame, with the file numbers of `frames` (all
    /// frames of a GIF or video go into one file, number 0).
    pub(crate) fn file_sets(&self, frames: &Range<u32>) -> Vec<(FileNames, Range<u32>)> {
        let numbers = if self.kind.is_sequence_wide() {
            0..1
        } else {
            self.number(frames.start)..self.number(frames.end - 1) + 1
        };
        self.images
            .iter()
            .map(|image| (self.names.of_image(*image), numbers.clone()))
            .collect()
    }

    /// The number in the names of frame `index`'s files (0 for one file of every frame).
    pub fn number(&self, index: u32) -> u32 {
        if self.kind.is_sequence_wide() {
            0
        } else {
            self.start_number.saturating_add(index)
        }
    }

    /// The size of each image it writes, for views of `width`×`height`: two views side by
    /// side are twice as wide, over and under twice as tall, and a gutter between them
    /// adds its width.
    pub fn image_size(&self, width: u32, height: u32) -> (u32, u32) {
        let band = self.gutter.map_or(0, |g| g.width_for(height));
        match self.layout {
            Layout::SideBySide | Layout::CrossEye if self.two_views => (2 * width + band, height),
            Layout::OverUnder if self.two_views => (width, 2 * height + band),
            _ => (width, height),
        }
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

    /// Whether its 8-bit images are dithered before they are rounded (PNG, video).
    pub fn dithers(&self) -> bool {
        match &self.kind {
            OutputKind::Png { dither, .. } => *dither,
            OutputKind::Video(settings) => settings.dither,
            _ => false,
        }
    }

    /// Whether the output shows display values (8-bit or 16-bit sRGB) rather than the
    /// linear film.
    pub fn is_display_referred(&self) -> bool {
        !matches!(self.kind, OutputKind::Exr(_))
    }
}
