//! The frames of a GIF or a video, kept on disk while it is being made, so that an
//! interrupted render resumes it instead of rendering every frame again: a hidden folder
//! beside the output (`.NAME.frames/`) with each frame's 8-bit images as PNG files
//! (`0000000012.0.png`, the frame's index and the image's place in the layout) and a
//! manifest of what each was rendered from. The folder is removed once the output is
//! written.

use std::io;
use std::path::{Path, PathBuf};

use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ExtendedColorType, ImageEncoder, ImageReader};

use super::manifest::{Manifest, Verdict};
use crate::encode::atomic::write_atomically;
use crate::encode::writer::Srgb8Image;
use crate::encode::{Output, own_files};

/// The kept frames of one GIF or video.
#[derive(Debug)]
pub(super) struct KeptFrames {
    folder: PathBuf,
    manifest: Manifest,
}

impl KeptFrames {
    /// The kept frames of `output`, if any are there; with `compact` their manifest is
    /// rewritten with only the files still there. Refuses a link or anything but a folder
    /// at the folder's name.
    pub(super) fn open(output: &Output, compact: bool) -> io::Result<KeptFrames> {
        let folder = output.sidecar("frames");
        if let Some(what) = own_files::unexpected_at(&folder, true) {
            return Err(own_files::unexpected(&folder, what));
        }
        let manifest = Manifest::open(folder.join("frames.manifest"), compact)?;
        Ok(KeptFrames { folder, manifest })
    }

    /// The folder the frames are kept in.
    pub(super) fn folder(&self) -> &Path {
        &self.folder
    }

    /// The file of image `image` of frame `index`.
    fn file(&self, index: u32, image: usize) -> PathBuf {
        self.folder.join(format!("{index:010}.{image}.png"))
    }

    /// Whether all `images` images of frame `index` are kept, complete and rendered from
    /// `settings`.
    pub(super) fn holds(&self, index: u32, images: usize, settings: u64) -> bool {
        (0..images).all(|image| {
            self.manifest.verdict(&self.file(index, image), settings) == Verdict::Complete
        })
    }

    /// The kept images of frame `index`, `images` of them.
    pub(super) fn load(&self, index: u32, images: usize) -> io::Result<Vec<Srgb8Image>> {
        (0..images)
            .map(|image| {
                let rgb = ImageReader::open(self.file(index, image))?
                    .with_guessed_format()?
                    .decode()
                    .map_err(io::Error::other)?
                    .into_rgb8();
                Ok(Srgb8Image {
                    width: rgb.width(),
                    height: rgb.height(),
                    rgb: rgb.into_raw(),
                })
            })
            .collect()
    }

    /// Keeps the images of frame `index`, rendered from `settings`.
    pub(super) fn keep(
        &mut self,
        index: u32,
        images: &[Srgb8Image],
        settings: u64,
    ) -> io::Result<()> {
        own_files::create_folder(&self.folder)?;
        for (place, image) in images.iter().enumerate() {
            let file = self.file(index, place);
            write_atomically(&file, |out| {
                PngEncoder::new_with_quality(out, CompressionType::Fast, FilterType::Adaptive)
                    .write_image(
                        &image.rgb,
                        image.width,
                        image.height,
                        ExtendedColorType::Rgb8,
                    )
                    .map_err(io::Error::other)
            })?;
            self.manifest.record(&file, settings)?;
        }
        Ok(())
    }

    /// Removes the folder and everything in it, once the output is written.
    pub(super) fn remove(self) -> io::Result<()> {
        match std::fs::remove_dir_all(&self.folder) {
            Err(e) if e.kind() != io::ErrorKind::NotFound => Err(e),
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::encode::gif::{GifDither, GifPalette, GifSettings};
    use crate::encode::layout::Layout;
    use crate::encode::{FrameRate, OutputKind};
    use crate::testing::Scratch;

    #[test]
    fn kept_images_come_back_exactly_and_only_with_their_settings() {
        let dir = Scratch::new("kept");
        let path = dir.join("out/loop.gif");
        let settings = GifSettings {
            fps: FrameRate::new(24, 1).unwrap(),
            loop_count: None,
            dither: GifDither::default(),
            palette: GifPalette::default(),
        };
        let output = Output::new(
            OutputKind::Gif(settings),
            &path.to_string_lossy(),
            3,
            2,
            0,
            Layout::Separate,
        );
        let image = |seed: u8| Srgb8Image {
            width: 5,
            height: 3,
            rgb: (0..45)
                .map(|i| seed.wrapping_mul(31).wrapping_add(i * 7))
                .collect(),
        };
        let mut kept = KeptFrames::open(&output, true).unwrap();
        assert!(!kept.holds(1, 2, 9));
        kept.keep(1, &[image(1), image(2)], 9).unwrap();
        assert_eq!(kept.folder(), dir.join("out/.loop.gif.frames"));
        let reopened = KeptFrames::open(&output, true).unwrap();
        assert!(reopened.holds(1, 2, 9));
        assert!(!reopened.holds(1, 2, 10), "other settings");
        assert!(!reopened.holds(0, 2, 9), "another frame");
        assert_eq!(reopened.load(1, 2).unwrap(), vec![image(1), image(2)]);
        reopened.remove().unwrap();
        assert!(!dir.join("out/.loop.gif.frames").exists());
    }
}
