//! MP4 (H.264) and WebM (VP9) videos, encoded by the ffmpeg program on PATH: the
//! ecosystem's encoder, fed raw 8-bit sRGB frames on its standard input as they are
//! rendered.
//!
//! Frames are converted to 4:2:0 YUV with the BT.709 matrix in limited range, and the file
//! is tagged BT.709 (primaries, transfer and matrix), the convention of HD delivery and what
//! players assume. 4:2:0 needs even sides, so a frame of odd width or height gets one black
//! column on the right or one black row at the bottom. The video is written under a
//! temporary name and renamed once ffmpeg has finished it, so an interrupted render never
//! leaves a truncated video under the final name.

use std::borrow::Cow;
use std::fs::{self, File};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::thread::JoinHandle;

use super::FrameRate;
use super::atomic::temporary_path;

/// The video codecs, each in its usual container.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VideoCodec {
    /// H.264 (libx264) in MP4, with the index at the front (`+faststart`) for streaming.
    H264,
    /// VP9 (libvpx-vp9) in WebM, in constant-quality mode.
    Vp9,
}

impl VideoCodec {
    /// ffmpeg's name for the encoder.
    pub fn encoder(self) -> &'static str {
        match self {
            VideoCodec::H264 => "libx264",
            VideoCodec::Vp9 => "libvpx-vp9",
        }
    }

    /// The file extension (and ffmpeg's container name).
    pub fn extension(self) -> &'static str {
        match self {
            VideoCodec::H264 => "mp4",
            VideoCodec::Vp9 => "webm",
        }
    }

    /// The highest (worst) value of the encoder's constant-quality scale (CRF); 0 is best.
    pub fn worst_quality(self) -> u8 {
        match self {
            VideoCodec::H264 => 51,
            VideoCodec::Vp9 => 63,
        }
    }

    /// The default quality: CRF 18 for H.264 (visually close to lossless), CRF 31 for VP9
    /// (the encoder's makers' suggestion for HD).
    pub fn default_quality(self) -> u8 {
        match self {
            VideoCodec::H264 => 18,
            VideoCodec::Vp9 => 31,
        }
    }

    /// ffmpeg's arguments for the encoder at constant quality `quality`.
    fn arguments(self, quality: u8) -> Vec<String> {
        let quality = quality.to_string();
        let arguments: &[&str] = match self {
            VideoCodec::H264 => &[
                "-c:v",
                "libx264",
                "-preset",
                "medium",
                "-crf",
                &quality,
                "-movflags",
                "+faststart",
            ],
            VideoCodec::Vp9 => &[
                "-c:v",
                "libvpx-vp9",
                "-crf",
                &quality,
                "-b:v",
                "0",
                "-row-mt",
                "1",
            ],
        };
        arguments.iter().map(|a| (*a).to_string()).collect()
    }
}

/// How a video output is encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VideoSettings {
    /// Codec and container.
    pub codec: VideoCodec,
    /// Constant quality on the encoder's own CRF scale: lower is better and larger.
    pub quality: u8,
    /// The exact frame rate.
    pub fps: FrameRate,
}

/// The ffmpeg program on PATH, if it has `codec`'s encoder; otherwise a sentence saying
/// what is missing and how to install it.
pub fn find_ffmpeg(codec: VideoCodec) -> Result<PathBuf, String> {
    let install = "install ffmpeg with the system's package manager (apt install ffmpeg, dnf \
                   install ffmpeg, brew install ffmpeg, winget install ffmpeg) or from \
                   ffmpeg.org, and make sure it is on PATH";
    let program = program_on_path("ffmpeg")
        .ok_or_else(|| format!("needs the ffmpeg program, which is not on PATH: {install}"))?;
    let listing = Command::new(&program)
        .args(["-hide_banner", "-encoders"])
        .stdin(Stdio::null())
        .stderr(Stdio::null())
        .output()
        .map_err(|e| format!("cannot run {}: {e}", program.display()))?;
    let listing = String::from_utf8_lossy(&listing.stdout);
    let has_encoder = listing
        .lines()
        .any(|line| line.split_whitespace().nth(1) == Some(codec.encoder()));
    if has_encoder {
        Ok(program)
    } else {
        Err(format!(
            "{} has no {} encoder; {install} (a build with {} included)",
            program.display(),
            codec.encoder(),
            codec.encoder()
        ))
    }
}

/// The first executable file called `name` in the folders of PATH.
fn program_on_path(name: &str) -> Option<PathBuf> {
    let file = if cfg!(windows) {
        format!("{name}.exe")
    } else {
        name.to_string()
    };
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .map(|folder| folder.join(&file))
        .find(|candidate| candidate.is_file())
}

/// The sides of a video of a `width`×`height` picture: each rounded up to even.
pub fn padded_size(width: u32, height: u32) -> (u32, u32) {
    (width + width % 2, height + height % 2)
}

/// The 8-bit RGB picture `rgb` (`width`×`height`) with one black column on the right and
/// one black row at the bottom where a side is odd.
fn padded(rgb: &[u8], width: u32, height: u32) -> Cow<'_, [u8]> {
    let (padded_width, padded_height) = padded_size(width, height);
    if (padded_width, padded_height) == (width, height) {
        return Cow::Borrowed(rgb);
    }
    let row = width as usize * 3;
    let padded_row = padded_width as usize * 3;
    let mut out = vec![0; padded_row * padded_height as usize];
    for (source, target) in rgb.chunks_exact(row).zip(out.chunks_exact_mut(padded_row)) {
        target[..row].copy_from_slice(source);
    }
    Cow::Owned(out)
}

/// One video being encoded by an ffmpeg process.
pub struct VideoEncoder {
    /// The ffmpeg process, until it has finished.
    child: Option<Child>,
    /// Its standard input, fed the frames.
    stdin: Option<ChildStdin>,
    /// Collects what ffmpeg says on its standard error, for error messages.
    stderr: Option<JoinHandle<String>>,
    /// The finished video's name.
    path: PathBuf,
    /// Where ffmpeg writes it.
    temporary: PathBuf,
    /// The pictures' size.
    width: u32,
    height: u32,
}

impl VideoEncoder {
    /// Starts ffmpeg (`program`) encoding `width`×`height` frames into `path`, creating
    /// its folder.
    pub fn start(
        program: &Path,
        path: &Path,
        (width, height): (u32, u32),
        settings: &VideoSettings,
    ) -> io::Result<VideoEncoder> {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            fs::create_dir_all(parent)?;
        }
        let temporary = temporary_path(path);
        // Made here, new, so that ffmpeg writes into a regular file of this run's and never
        // through a link planted at the name.
        File::options()
            .write(true)
            .create_new(true)
            .open(&temporary)?;
        let (padded_width, padded_height) = padded_size(width, height);
        let fps = settings.fps;
        let mut command = Command::new(program);
        command
            .args(["-hide_banner", "-loglevel", "error", "-y"])
            .args(["-f", "rawvideo", "-pixel_format", "rgb24"])
            .args(["-video_size", &format!("{padded_width}x{padded_height}")])
            .args([
                "-framerate",
                &format!("{}/{}", fps.numerator(), fps.denominator()),
            ])
            .args(["-i", "pipe:0"])
            .args(["-vf", "scale=out_color_matrix=bt709:out_range=tv"])
            .args(settings.codec.arguments(settings.quality))
            .args(["-pix_fmt", "yuv420p"])
            .args(["-color_range", "tv", "-colorspace", "bt709"])
            .args(["-color_primaries", "bt709", "-color_trc", "bt709"])
            // No random container IDs or encoder tags: the same frames give the same bytes.
            .args(["-fflags", "+bitexact"])
            .args(["-f", settings.codec.extension()])
            .arg(&temporary)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let mut child = command.spawn().inspect_err(|_| {
            let _ = fs::remove_file(&temporary);
        })?;
        let stdin = child.stdin.take();
        let stderr = child.stderr.take().map(|mut pipe| {
            std::thread::spawn(move || {
                let mut text = String::new();
                let _ = pipe.read_to_string(&mut text);
                text
            })
        });
        Ok(VideoEncoder {
            child: Some(child),
            stdin,
            stderr,
            path: path.to_path_buf(),
            temporary,
            width,
            height,
        })
    }

    /// Sends one 8-bit sRGB frame (row-major, top row first) of the encoder's size.
    pub fn push(&mut self, rgb: &[u8]) -> io::Result<()> {
        let expected = self.width as usize * self.height as usize * 3;
        if rgb.len() != expected {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "a video frame of {}×{} needs {expected} bytes, got {}",
                    self.width,
                    self.height,
                    rgb.len()
                ),
            ));
        }
        let frame = padded(rgb, self.width, self.height);
        let stdin = self.stdin.as_mut().expect("open until finished");
        if let Err(error) = stdin.write_all(&frame) {
            // ffmpeg stopped reading: its own message says why.
            return Err(self.failure().unwrap_or(error));
        }
        Ok(())
    }

    /// Ends the stream, waits for ffmpeg to finish the file, and renames it into place.
    pub fn finish(mut self) -> io::Result<PathBuf> {
        drop(self.stdin.take());
        if let Some(error) = self.failure() {
            return Err(error);
        }
        File::open(&self.temporary)?.sync_all()?;
        fs::rename(&self.temporary, &self.path)?;
        Ok(self.path.clone())
    }

    /// Waits for ffmpeg to exit and returns an error with its message unless it succeeded.
    fn failure(&mut self) -> Option<io::Error> {
        drop(self.stdin.take());
        let status = self.child.take()?.wait();
        let said = self
            .stderr
            .take()
            .and_then(|handle| handle.join().ok())
            .unwrap_or_default();
        match status {
            Ok(status) if status.success() => None,
            Ok(status) => Some(io::Error::other(format!(
                "ffmpeg failed ({status}): {}",
                said.trim()
            ))),
            Err(error) => Some(error),
        }
    }
}

impl Drop for VideoEncoder {
    /// An encoder dropped before it finished (an error or an interruption) stops ffmpeg and
    /// removes the partial file.
    fn drop(&mut self) {
        drop(self.stdin.take());
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
        if self.temporary.exists() {
            let _ = fs::remove_file(&self.temporary);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn odd_sides_get_one_black_row_or_column() {
        assert_eq!(padded_size(120, 67), (120, 68));
        assert_eq!(padded_size(3, 2), (4, 2));
        assert_eq!(padded_size(4, 2), (4, 2));
        // 3×1 of white becomes 4×2: white, white, white, black / all black.
        let white = vec![255; 3 * 3];
        let out = padded(&white, 3, 1);
        let pixels: Vec<u8> = out.chunks(3).map(|p| p[0]).collect();
        assert_eq!(pixels, [255, 255, 255, 0, 0, 0, 0, 0]);
        let even = vec![7; 4 * 2 * 3];
        assert!(matches!(padded(&even, 4, 2), Cow::Borrowed(_)));
    }

    #[test]
    fn qualities_stay_on_each_encoders_scale() {
        for codec in [VideoCodec::H264, VideoCodec::Vp9] {
            assert!(codec.default_quality() < codec.worst_quality());
            let arguments = codec.arguments(codec.default_quality());
            assert!(arguments.contains(&codec.encoder().to_string()));
        }
    }
}
