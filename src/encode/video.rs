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
use std::io::{self, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use super::FrameRate;
use super::atomic::temporary_path;
use super::supervise::{self, BoundedInput};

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

    /// ffprobe's name for the codec.
    fn probe_name(self) -> &'static str {
        match self {
            VideoCodec::H264 => "h264",
            VideoCodec::Vp9 => "vp9",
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
    /// Whether the 8-bit frames are dithered before they are rounded.
    pub dither: bool,
}

/// The ffmpeg program on PATH, if it has `codec`'s encoder; otherwise a sentence saying
/// what is missing and how to install it. The probe of its encoders is bounded by
/// [`supervise::timeout`] and ends when `stop` is set.
pub fn find_ffmpeg(codec: VideoCodec, stop: &AtomicBool) -> Result<PathBuf, String> {
    let install = "install ffmpeg with the system's package manager (apt install ffmpeg, dnf \
                   install ffmpeg, brew install ffmpeg, winget install ffmpeg) or from \
                   ffmpeg.org, and make sure it is on PATH";
    let program = program_on_path("ffmpeg")
        .ok_or_else(|| format!("needs the ffmpeg program, which is not on PATH: {install}"))?;
    let limit = supervise::timeout().map_err(|e| format!("cannot be encoded: {e}"))?;
    let listing = supervise::run_bounded(
        Command::new(&program).args(["-hide_banner", "-encoders"]),
        limit,
        stop,
    )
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

/// The ffprobe program on PATH, which reads every finished video back; without it a
/// video is checked only by its container's signature and its size.
pub fn find_ffprobe() -> Option<PathBuf> {
    program_on_path("ffprobe")
}

/// How many threads ffmpeg's encoders use, whatever the machine: x264 and VP9 make other
/// bytes at another thread count, so a video resumed or assembled elsewhere would differ.
/// It is part of a video's fingerprint in the manifest.
pub const ENCODER_THREADS: u32 = 4;

/// One video being encoded by an ffmpeg process, supervised ([`supervise`]): a write that
/// ffmpeg does not take, or a finish it does not reach, for the timeout is an error, and
/// so is a stop of the run.
pub struct VideoEncoder {
    /// The ffmpeg process, until it has finished.
    child: Option<Child>,
    /// Its standard input, fed the frames.
    stdin: Option<BoundedInput>,
    /// Collects what ffmpeg says on its standard error, for error messages.
    stderr: Option<supervise::Collected>,
    /// The finished video's name.
    path: PathBuf,
    /// Where ffmpeg writes it.
    temporary: PathBuf,
    /// The pictures' size.
    width: u32,
    height: u32,
    /// Frames sent.
    frames: u64,
    codec: VideoCodec,
    /// How long ffmpeg may go without progress.
    limit: Duration,
    /// Set when the run is asked to stop.
    stop: Arc<AtomicBool>,
}

impl VideoEncoder {
    /// Starts ffmpeg (`program`) encoding `width`×`height` frames into `path`, creating
    /// its folder; `stop` set (Ctrl-C, SIGTERM, SIGHUP) ends it.
    pub fn start(
        program: &Path,
        path: &Path,
        (width, height): (u32, u32),
        settings: &VideoSettings,
        stop: Arc<AtomicBool>,
    ) -> io::Result<VideoEncoder> {
        let limit = supervise::timeout().map_err(io::Error::other)?;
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
        let mut command = ffmpeg_command(program, padded_size(width, height), settings);
        command
            .arg(&temporary)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let mut child = command.spawn().inspect_err(|_| {
            let _ = fs::remove_file(&temporary);
        })?;
        let stderr = Some(supervise::collect(child.stderr.take()));
        let stdin = child
            .stdin
            .take()
            .map(|pipe| BoundedInput::new(pipe, limit, Arc::clone(&stop)));
        Ok(VideoEncoder {
            child: Some(child),
            stdin,
            stderr,
            path: path.to_path_buf(),
            temporary,
            width,
            height,
            frames: 0,
            codec: settings.codec,
            limit,
            stop,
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
        match stdin.write_all(frame.into_owned()) {
            Ok(()) => {
                self.frames += 1;
                Ok(())
            }
            Err(e) if e.kind() == io::ErrorKind::TimedOut => Err(supervise::hung(
                "ffmpeg",
                &format!(
                    "stopped taking the frames sent to it (after {} of them)",
                    self.frames
                ),
                self.limit,
            )),
            Err(e) if e.kind() == io::ErrorKind::Interrupted => Err(e),
            // ffmpeg stopped reading: its own message says why.
            Err(error) => Err(self.failure().unwrap_or(error)),
        }
    }

    /// Ends the stream, waits for ffmpeg to finish the file, reads it back, and renames it
    /// into place.
    pub fn finish(mut self) -> io::Result<PathBuf> {
        if let Some(error) = self.failure() {
            return Err(error);
        }
        check_video(
            &self.temporary,
            self.codec,
            (padded_size(self.width, self.height), self.frames),
            (self.limit, &self.stop),
        )?;
        File::open(&self.temporary)?.sync_all()?;
        fs::rename(&self.temporary, &self.path)?;
        Ok(self.path.clone())
    }

    /// Closes ffmpeg's input, waits for it to exit (while it keeps writing its file, up to
    /// the timeout after it stops), and returns an error with its message unless it
    /// succeeded.
    fn failure(&mut self) -> Option<io::Error> {
        drop(self.stdin.take());
        let mut child = self.child.take()?;
        let temporary = self.temporary.clone();
        let mut written = supervise::written_state(&temporary);
        let status = supervise::wait_bounded(&mut child, self.limit, &self.stop, || {
            let now = supervise::written_state(&temporary);
            std::mem::replace(&mut written, now) != now
        });
        if status.is_err() {
            let _ = child.kill();
            let _ = child.wait();
        }
        // What a killed ffmpeg said is not waited for: only its message after an exit.
        let wait = if status.is_ok() {
            self.limit
        } else {
            Duration::ZERO
        };
        let said = self
            .stderr
            .take()
            .map(|said| String::from_utf8_lossy(&said.within(wait)).into_owned())
            .unwrap_or_default();
        match status {
            Ok(status) if status.success() => None,
            Ok(status) => Some(io::Error::other(format!(
                "ffmpeg failed ({status}): {}",
                said.trim()
            ))),
            Err(e) if e.kind() == io::ErrorKind::TimedOut => Some(supervise::hung(
                "ffmpeg",
                "did not finish the video after its last frame",
                self.limit,
            )),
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

/// The ffmpeg command that encodes raw RGB frames of `(width, height)` from its standard
/// input with `settings`, its output file to be added.
fn ffmpeg_command(
    program: &Path,
    (width, height): (u32, u32),
    settings: &VideoSettings,
) -> Command {
    let fps = settings.fps;
    let mut command = Command::new(program);
    command
        .args(["-hide_banner", "-loglevel", "error", "-y"])
        .args(["-f", "rawvideo", "-pixel_format", "rgb24"])
        .args(["-video_size", &format!("{width}x{height}")])
        .args([
            "-framerate",
            &format!("{}/{}", fps.numerator(), fps.denominator()),
        ])
        .args(["-i", "pipe:0"])
        .args(["-vf", "scale=out_color_matrix=bt709:out_range=tv"])
        .args(settings.codec.arguments(settings.quality))
        .args(["-threads", &ENCODER_THREADS.to_string()])
        .args(["-pix_fmt", "yuv420p"])
        .args(["-color_range", "tv", "-colorspace", "bt709"])
        .args(["-color_primaries", "bt709", "-color_trc", "bt709"])
        // No random container IDs or encoder tags: the same frames give the same bytes.
        .args(["-fflags", "+bitexact"])
        .args(["-f", settings.codec.extension()]);
    command
}

/// The slowest rate ffprobe is given to read a video back at, in bytes per second.
const PROBE_BYTES_PER_SECOND: u64 = 20 << 20;

/// Checks the video ffmpeg says it wrote at `path`: read back by ffprobe (its codec, its
/// size and its number of frames) where ffprobe is on PATH, else by its container's
/// signature and a size above zero.
fn check_video(
    path: &Path,
    codec: VideoCodec,
    ((width, height), frames): ((u32, u32), u64),
    (limit, stop): (Duration, &AtomicBool),
) -> io::Result<()> {
    let Some(ffprobe) = find_ffprobe() else {
        return check_signature(path, codec);
    };
    let mut command = Command::new(ffprobe);
    command
        .args(["-v", "error", "-select_streams", "v:0", "-count_packets"])
        .args([
            "-show_entries",
            "stream=codec_name,width,height,nb_read_packets",
        ])
        .args(["-of", "default=noprint_wrappers=1"])
        .arg(path);
    // Counting the packets reads the whole file: more time for a larger one.
    let reading = Duration::from_secs(supervise::size_of(path) / PROBE_BYTES_PER_SECOND);
    let probed = supervise::run_bounded(&mut command, limit + reading, stop)?;
    let text = String::from_utf8_lossy(&probed.stdout);
    let field = |key: &str| {
        text.lines()
            .find_map(|line| line.strip_prefix(key)?.strip_prefix('='))
            .unwrap_or("none")
            .trim()
            .to_string()
    };
    let expected = [
        codec.probe_name().to_string(),
        width.to_string(),
        height.to_string(),
        frames.to_string(),
    ];
    let found = [
        field("codec_name"),
        field("width"),
        field("height"),
        field("nb_read_packets"),
    ];
    if probed.status.success() && found == expected {
        return Ok(());
    }
    let said = probed.stderr.trim();
    let message = if probed.status.success() && said.is_empty() {
        format!(
            "ffmpeg said it finished, but ffprobe reads {} frames of {} {}×{} in what it \
             wrote, where {frames} frames of {} {width}×{height} were sent",
            found[3], found[0], found[1], found[2], expected[0]
        )
    } else {
        format!("ffmpeg said it finished, but ffprobe cannot read what it wrote: {said}")
    };
    Err(io::Error::new(io::ErrorKind::InvalidData, message))
}

/// Checks that the file at `path` begins as `codec`'s container does and is not empty.
fn check_signature(path: &Path, codec: VideoCodec) -> io::Result<()> {
    let mut start = [0_u8; 8];
    let read = File::open(path)?.read(&mut start)?;
    let signed = match codec {
        VideoCodec::H264 => read == 8 && &start[4..8] == b"ftyp",
        VideoCodec::Vp9 => read >= 4 && start[..4] == [0x1A, 0x45, 0xDF, 0xA3],
    };
    if signed {
        Ok(())
    } else {
        Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!(
                "ffmpeg said it finished, but what it wrote ({} bytes) is not {} video",
                supervise::size_of(path),
                codec.extension().to_uppercase()
            ),
        ))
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
