//! Writing frames a program renders itself: each into one output of its sequence, shown as
//! a run shows it (the look for 8-bit outputs, the linear film for EXR, stereo layouts),
//! without a run's locks, manifest or resuming.

use std::borrow::Cow;
use std::path::PathBuf;
use std::sync::Arc;

use super::images_for;
use crate::color::tone::ToneTransform;
use crate::encode::Output;
use crate::encode::writer::{FrameImages, Writer};
use crate::error::Error;
use crate::render::{Film, RenderedFrame};
use crate::sequence::Sequence;

/// Writes frames from [`render_frame`](crate::render::render_frame) into one output of their
/// sequence. Files are written atomically, as a run writes them; a GIF or a video is
/// written by [`OutputWriter::finish`], once every frame is in.
pub struct OutputWriter<'a> {
    sequence: &'a Sequence,
    output: &'a Output,
    writer: Box<dyn Writer + 'a>,
}

impl<'a> OutputWriter<'a> {
    /// A writer of `output`, one of `sequence`'s outputs (or one of
    /// [`Sequence::outputs_for`] a part of its frames).
    pub fn new(sequence: &'a Sequence, output: &'a Output) -> OutputWriter<'a> {
        OutputWriter {
            sequence,
            output,
            writer: output.begin(&Arc::default()),
        }
    }

    /// Adds frame `index`, rendered as `frame`; returns the files it completed (a PNG or an
    /// EXR frame's, none for a GIF or a video).
    pub fn add(&mut self, index: u32, frame: &RenderedFrame) -> Result<Vec<PathBuf>, Error> {
        let films = frame.films();
        let (shown, transform) = if self.output.is_display_referred() {
            self.sequence.look().prepare(films, frame.exposure())
        } else {
            let raw: Vec<Cow<Film>> = films.iter().map(Cow::Borrowed).collect();
            (raw, ToneTransform::exposure(frame.exposure()))
        };
        let images = images_for(self.output, &shown);
        self.writer.add_frame(&FrameImages {
            index,
            images: &images,
            transform: &transform,
            cameras: frame.cameras(),
        })
    }

    /// Completes the output once every frame is in; returns the files it completed.
    pub fn finish(self) -> Result<Vec<PathBuf>, Error> {
        self.writer.finish()
    }
}
