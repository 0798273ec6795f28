//! One writer per output, all of the same shape: [`Output::begin`] starts it, each frame's
//! images are added in order with [`Writer::add_frame`], and [`Writer::finish`] completes
//! it. PNG and EXR write a file per image as each frame comes; a GIF gathers its frames and
//! encodes them at the end; a video streams them into ffmpeg. A GIF or a video also takes a
//! frame as the 8-bit images it encodes ([`Writer::as_srgb8`]), so that frames an
//! interrupted run kept need not be rendered again. A writer dropped before it finishes (an
//! error, an interruption) leaves no partial file behind.

use std::borrow::Cow;
use std::io;
use std::path::{Path, PathBuf};

use super::exr::FrameAttributes;
use super::layout::Layout;
use super::png::beauty_srgb8_dithered;
use super::video::{VideoEncoder, VideoSettings, find_ffmpeg};
use super::{Output, OutputKind, PngCompression, exr, gif, png};
use crate::camera::Camera;
use crate::color::tone::ToneTransform;
use crate::error::{Error, write_error};
use crate::render::Film;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// The images of one frame for one output.
pub struct FrameImages<'a> {
    /// The frame's index in the sequence, from 0.
    pub index: u32,
    /// One film per image of the output's layout, in the order of [`Output::files`].
    pub images: &'a [Cow<'a, Film>],
    /// How display-referred outputs show the films.
    pub transform: &'a ToneTransform,
    /// The camera of each view of the frame (one, or a stereo pair's or a comparison's
    /// two), at the frame's own time.
    pub cameras: &'a [Camera],
}

/// One image of a frame as a GIF or a video encodes it: 8-bit sRGB, row-major RGB.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Srgb8Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height × 3` bytes.
    pub rgb: Vec<u8>,
}

impl Srgb8Image {
    /// The beauty pass of `film` shown through `transform`.
    pub fn of(film: &Film, transform: &ToneTransform, dither: Option<u32>) -> Srgb8Image {
        Srgb8Image {
            width: film.width,
            height: film.height,
            rgb: beauty_srgb8_dithered(film, transform, dither),
        }
    }
}

/// Writes one output's files, frame by frame.
pub trait Writer {
    /// Takes the next frame; returns the files completed by it.
    fn add_frame(&mut self, frame: &FrameImages) -> Result<Vec<PathBuf>, Error>;

    /// Completes the output once every frame is in; returns the files completed.
    fn finish(self: Box<Self>) -> Result<Vec<PathBuf>, Error>;

    /// This writer as one that takes frames as 8-bit images, if it is one (a GIF or a
    /// video, which encode nothing else); PNG and EXR are not.
    fn as_srgb8(&mut self) -> Option<&mut dyn Srgb8Writer> {
        None
    }
}

/// A writer of 8-bit images: a GIF or a video.
pub trait Srgb8Writer {
    /// Takes the next frame as one image per image of the output's layout.
    fn add_images(&mut self, images: Vec<Srgb8Image>) -> Result<(), Error>;
}

/// The images of `frame` as 8-bit images, dithered when `dither`.
pub fn srgb8_images(frame: &FrameImages, dither: bool) -> Vec<Srgb8Image> {
    let noise = dither.then_some(frame.index);
    frame
        .images
        .iter()
        .map(|film| Srgb8Image::of(film, frame.transform, noise))
        .collect()
}

impl Output {
    /// A writer for this output; `stop` set (Ctrl-C, SIGTERM, SIGHUP) ends what a video's
    /// ffmpeg is doing.
    pub fn begin(&self, stop: &Arc<AtomicBool>) -> Box<dyn Writer + '_> {
        match self.kind() {
            OutputKind::Png {
                compression,
                sixteen_bit,
                dither,
            } => Box::new(PngWriter {
                output: self,
                compression: *compression,
                sixteen_bit: *sixteen_bit,
                dither: *dither,
            }),
            OutputKind::Exr(settings) => Box::new(ExrWriter {
                output: self,
                settings,
            }),
            OutputKind::Gif(settings) => Box::new(GifWriter {
                output: self,
                settings,
                images: Vec::new(),
            }),
            OutputKind::Video(settings) => Box::new(VideoWriter {
                output: self,
                settings,
                encoders: Vec::new(),
                stop: Arc::clone(stop),
            }),
        }
    }
}

/// Writes each image of `frame` to its own file of `output` with `write`.
fn write_each(
    output: &Output,
    frame: &FrameImages,
    mut write: impl FnMut(&Film, &Path) -> io::Result<()>,
) -> Result<Vec<PathBuf>, Error> {
    let files = output.files(frame.index);
    debug_assert_eq!(files.len(), frame.images.len(), "an image per file");
    for (film, path) in frame.images.iter().zip(&files) {
        write(film, path).map_err(write_error(path))?;
    }
    Ok(files)
}

/// PNG: a file per image of every frame.
struct PngWriter<'a> {
    output: &'a Output,
    compression: PngCompression,
    sixteen_bit: bool,
    dither: bool,
}

impl Writer for PngWriter<'_> {
    fn add_frame(&mut self, frame: &FrameImages) -> Result<Vec<PathBuf>, Error> {
        write_each(self.output, frame, |film, path| {
            let dither = self.dither.then_some(frame.index);
            png::write_png(
                film,
                frame.transform,
                (self.compression, self.sixteen_bit, dither),
                path,
            )
        })
    }

    fn finish(self: Box<Self>) -> Result<Vec<PathBuf>, Error> {
        Ok(Vec::new())
    }
}

/// EXR: a file per image of every frame, or one multi-view file of both eyes.
struct ExrWriter<'a> {
    output: &'a Output,
    settings: &'a exr::ExrSettings,
}

impl ExrWriter<'_> {
    /// The attributes of the file of image `image` of `frame`: the camera of the view it
    /// shows (a multi-view file's default view is the left eye), none for a combined image.
    fn attributes(&self, frame: &FrameImages, image: usize) -> FrameAttributes {
        let film = &frame.images[image];
        let shows_one_view = frame.cameras.len() == 1
            || matches!(self.output.layout(), Layout::Separate | Layout::MultiView);
        FrameAttributes {
            index: frame.index,
            number: self.output.number(frame.index),
            camera: shows_one_view.then(|| (frame.cameras[image], film.width, film.height)),
        }
    }
}

impl Writer for ExrWriter<'_> {
    fn add_frame(&mut self, frame: &FrameImages) -> Result<Vec<PathBuf>, Error> {
        if self.output.layout() == Layout::MultiView {
            let files = self.output.files(frame.index);
            let views: Vec<&Film> = frame.images.iter().map(AsRef::as_ref).collect();
            exr::write_exr(&views, self.settings, &self.attributes(frame, 0), &files[0])
                .map_err(write_error(&files[0]))?;
            return Ok(files);
        }
        let mut image = 0;
        write_each(self.output, frame, |film, path| {
            let attributes = self.attributes(frame, image);
            image += 1;
            exr::write_exr(&[film], self.settings, &attributes, path)
        })
    }

    fn finish(self: Box<Self>) -> Result<Vec<PathBuf>, Error> {
        Ok(Vec::new())
    }
}

/// A GIF per image of the layout, encoded once every frame is in.
struct GifWriter<'a> {
    output: &'a Output,
    settings: &'a gif::GifSettings,
    /// Per image of the layout, its frames so far.
    images: Vec<GifFrames>,
}

/// The frames of one GIF so far.
struct GifFrames {
    width: u32,
    height: u32,
    /// 8-bit sRGB, row-major.
    frames: Vec<Vec<u8>>,
}

impl Writer for GifWriter<'_> {
    fn add_frame(&mut self, frame: &FrameImages) -> Result<Vec<PathBuf>, Error> {
        // A GIF dithers to its palette itself.
        self.add_images(srgb8_images(frame, false))?;
        Ok(Vec::new())
    }

    fn finish(self: Box<Self>) -> Result<Vec<PathBuf>, Error> {
        let files = self.output.files(0);
        for (gif, path) in self.images.iter().zip(&files) {
            gif::write_gif(&gif.frames, gif.width, gif.height, self.settings, path)
                .map_err(write_error(path))?;
        }
        Ok(files)
    }

    fn as_srgb8(&mut self) -> Option<&mut dyn Srgb8Writer> {
        Some(self)
    }
}

impl Srgb8Writer for GifWriter<'_> {
    fn add_images(&mut self, images: Vec<Srgb8Image>) -> Result<(), Error> {
        if self.images.is_empty() {
            self.images = images
                .iter()
                .map(|image| GifFrames {
                    width: image.width,
                    height: image.height,
                    frames: Vec::new(),
                })
                .collect();
        }
        for (gif, image) in self.images.iter_mut().zip(images) {
            gif.frames.push(image.rgb);
        }
        Ok(())
    }
}

/// A video per image of the layout, streamed into ffmpeg as frames come.
struct VideoWriter<'a> {
    output: &'a Output,
    settings: &'a VideoSettings,
    /// One per image, started with the first frame (which sets the size).
    encoders: Vec<VideoEncoder>,
    /// Set when the run is asked to stop.
    stop: Arc<AtomicBool>,
}

impl Writer for VideoWriter<'_> {
    fn add_frame(&mut self, frame: &FrameImages) -> Result<Vec<PathBuf>, Error> {
        self.add_images(srgb8_images(frame, self.settings.dither))?;
        Ok(Vec::new())
    }

    fn as_srgb8(&mut self) -> Option<&mut dyn Srgb8Writer> {
        Some(self)
    }

    fn finish(self: Box<Self>) -> Result<Vec<PathBuf>, Error> {
        let files = self.output.files(0);
        let mut written = Vec::new();
        for (encoder, path) in self.encoders.into_iter().zip(&files) {
            written.push(encoder.finish().map_err(write_error(path))?);
        }
        Ok(written)
    }
}

impl Srgb8Writer for VideoWriter<'_> {
    fn add_images(&mut self, images: Vec<Srgb8Image>) -> Result<(), Error> {
        let files = self.output.files(0);
        if self.encoders.is_empty() {
            let program =
                find_ffmpeg(self.settings.codec, &self.stop).map_err(|message| Error::Write {
                    path: files[0].clone(),
                    source: io::Error::new(io::ErrorKind::NotFound, message),
                })?;
            for (image, path) in images.iter().zip(&files) {
                let size = (image.width, image.height);
                let encoder = VideoEncoder::start(
                    &program,
                    path,
                    size,
                    self.settings,
                    Arc::clone(&self.stop),
                )
                .map_err(write_error(path))?;
                self.encoders.push(encoder);
            }
        }
        for ((encoder, image), path) in self.encoders.iter_mut().zip(&images).zip(&files) {
            encoder.push(&image.rgb).map_err(write_error(path))?;
        }
        Ok(())
    }
}
