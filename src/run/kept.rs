//! The frames of a GIF or a video, kept on disk while it is being made, so that an
//! interrupted render resumes it instead of rendering every frame again: a hidden folder
//! beside the output (`.NAME.frames/`) with each frame's 8-bit images as PNG files
//! (`0000000012.0.png`, the frame's index and the image's place in the layout) and a
//! manifest of what each was rendered from. The folder is removed once the output is
//! written.

use std::io;
use std::path::{Path, PathBuf};

use image::ImageReader;

use super::manifest::{Manifest, Verdict};
use crate::encode::atomic::write_atomically;
use crate::encode::png::{Deflate, RgbImage, file as png_file};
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
            return Err(own_files::unexpected(&folder, &what));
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
            let png = RgbImage {
                width: image.width,
                height: image.height,
                sixteen_bit: false,
                samples: &image.rgb,
            };
            write_atomically(&file, |out| png_file::write(out, &png, Deflate::Fast))?;
            self.manifest.record(&file, settings)?;
        }
        Ok(())
    }

    /// Removes the kept frames, their manifest and temporary files, and then the folder
    /// if nothing else is in it, once the output is written. A file of another name found
    /// there is left, with the folder.
    pub(super) fn remove(self) -> io::Result<()> {
        let entries = match std::fs::read_dir(&self.folder) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
            listed => listed?,
        };
        for entry in entries {
            let name = entry?.file_name();
            if name.to_str().is_some_and(is_kept_name) {
                std::fs::remove_file(self.folder.join(name))?;
            }
        }
        match std::fs::remove_dir(&self.folder) {
            // Some systems (NFS servers among them) say "exists" for a folder not empty.
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::DirectoryNotEmpty | io::ErrorKind::AlreadyExists
                ) =>
            {
                Ok(())
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
            done => done,
        }
    }
}

/// Whether `name` is one a kept-frames folder holds: a frame's image
/// (`0000000012.0.png`), the manifest, or a temporary file of either.
fn is_kept_name(name: &str) -> bool {
    let name = name
        .strip_prefix('.')
        .and_then(|n| n.strip_suffix(".partial"))
        .and_then(|n| n.rsplit_once('.'))
        .map_or(name, |(final_name, _)| final_name);
    let image = name.strip_suffix(".png").and_then(|n| n.split_once('.'));
    let is_image = image.is_some_and(|(index, place)| {
        index.len() == 10
            && index.bytes().all(|b| b.is_ascii_digit())
            && !place.is_empty()
            && place.bytes().all(|b| b.is_ascii_digit())
    });
    is_image || name == "frames.manifest"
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
            (Layout::Separate, None),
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

    #[test]
    fn removing_kept_frames_leaves_a_file_of_another_name_and_its_folder() {
        for (name, kept) in [
            ("0000000012.0.png", true),
            ("0000000012.1.png", true),
            ("frames.manifest", true),
            (".0000000003.0.png.0000000100000000.partial", true),
            (".frames.manifest.0000000100000000.partial", true),
            ("still.0001.png", false),
            ("12.0.png", false),
            ("0000000012.png", false),
        ] {
            assert_eq!(is_kept_name(name), kept, "{name}");
        }
        let dir = Scratch::new("kept-stranger");
        let folder = dir.join(".a.gif.frames");
        std::fs::create_dir(&folder).unwrap();
        std::fs::write(folder.join("0000000000.0.png"), b"frame").unwrap();
        std::fs::write(folder.join("still.0001.png"), b"the user's").unwrap();
        let kept = KeptFrames {
            manifest: Manifest::open(folder.join("frames.manifest"), false).unwrap(),
            folder: folder.clone(),
        };
        kept.remove().unwrap();
        assert!(!folder.join("0000000000.0.png").exists());
        assert_eq!(
            std::fs::read(folder.join("still.0001.png")).unwrap(),
            b"the user's"
        );
    }
}
