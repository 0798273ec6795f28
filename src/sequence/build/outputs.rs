//! The outputs: their kinds, file names and the layouts of frames with two images.

use std::path::Path;

use super::{Context, Result};
use crate::encode::exr::ExrSettings;
use crate::encode::gif::GifSettings;
use crate::encode::layout::Layout;
use crate::encode::video::{VideoCodec, VideoSettings, find_ffmpeg};
use crate::encode::{FrameRate, Output, OutputKind};
use crate::sequence::ViewSet;
use crate::sequence::schema::OutputConfig;

/// The outputs: at least one, each with a path of the right extension, no two writing the
/// same files.
pub fn outputs(
    ctx: &Context,
    configs: &[OutputConfig],
    frames: u32,
    fps: FrameRate,
    views: &ViewSet,
) -> Result<Vec<Output>> {
    ctx.require(
        !configs.is_empty(),
        "outputs",
        "must list at least one output",
    )?;
    let outputs: Vec<Output> = configs
        .iter()
        .enumerate()
        .map(|(i, config)| output(ctx, config, &format!("outputs[{i}]"), (frames, fps), views))
        .collect::<Result<_>>()?;
    for (i, output) in outputs.iter().enumerate() {
        let first = output.files(0)[0].clone();
        if let Some(j) = outputs[..i]
            .iter()
            .position(|o| o.files(0).contains(&first))
        {
            return Err(ctx.invalid(
                &format!("outputs[{i}].path"),
                format!(
                    "writes the same files as outputs[{j}] ({})",
                    first.display()
                ),
            ));
        }
    }
    Ok(outputs)
}

/// Checks, before anything is rendered and without creating anything, that every output
/// can be written: the nearest existing folder on its path must be a folder in which a file
/// can be created (tried with a probe file, removed at once), and a video needs ffmpeg with
/// its encoder. Missing folders below it are created when the first file is written.
pub fn check_writable(ctx: &Context, outputs: &[Output]) -> Result<()> {
    for (i, output) in outputs.iter().enumerate() {
        if let OutputKind::Video(settings) = output.kind() {
            find_ffmpeg(settings.codec).map_err(|rule| {
                ctx.invalid(&format!("outputs[{i}]"), format!("this video {rule}"))
            })?;
        }
        let file = &output.files(0)[0];
        let folder = file
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let existing = folder
            .ancestors()
            .find(|p| p.exists())
            .unwrap_or(Path::new("."));
        let probe = existing.join(format!(".lensing-write-probe-{}", std::process::id()));
        let result = std::fs::write(&probe, b"").and_then(|()| std::fs::remove_file(&probe));
        if let Err(e) = result {
            return Err(ctx.invalid(
                &format!("outputs[{i}].path"),
                format!(
                    "cannot write into the folder {} ({}): {e}",
                    folder.display(),
                    existing.display()
                ),
            ));
        }
    }
    Ok(())
}

fn output(
    ctx: &Context,
    config: &OutputConfig,
    field: &str,
    (frames, fps): (u32, FrameRate),
    views: &ViewSet,
) -> Result<Output> {
    let (path, extension, layout, start_number) = match config {
        OutputConfig::Png {
            path,
            layout,
            start_number,
            ..
        } => (path, "png", layout, *start_number),
        OutputConfig::Gif { path, layout, .. } => (path, "gif", layout, 0),
        OutputConfig::Mp4 { path, layout, .. } => (path, "mp4", layout, 0),
        OutputConfig::Webm { path, layout, .. } => (path, "webm", layout, 0),
        OutputConfig::Exr {
            path,
            layout,
            start_number,
            ..
        } => (path, "exr", layout, *start_number),
    };
    let extension_ok = Path::new(path)
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case(extension));
    ctx.require(
        extension_ok,
        &format!("{field}.path"),
        format!("this output's path must end in .{extension}, got \"{path}\""),
    )?;
    ctx.require(
        views.count() == 2 || layout.is_none(),
        &format!("{field}.layout"),
        "a layout needs two views: a stereo camera (camera.stereo) or a comparison (compare)",
    )?;
    ctx.require(
        !matches!(views, ViewSet::Comparison(_)) || *layout != Some(Layout::Anaglyph),
        &format!("{field}.layout"),
        "an anaglyph needs a stereo camera; a comparison is shown SideBySide, OverUnder, \
         CrossEye (swapped) or Separate",
    )?;
    let kind = kind(ctx, config, field, fps)?;
    ctx.require(
        *layout != Some(Layout::MultiView)
            || (matches!(kind, OutputKind::Exr(_)) && matches!(views, ViewSet::Stereo(_))),
        &format!("{field}.layout"),
        "MultiView is a stereo pair in one OpenEXR file: it needs an Exr output and a stereo \
         camera (camera.stereo)",
    )?;
    ctx.require(
        !(kind.is_sequence_wide() && path.contains('#')),
        &format!("{field}.path"),
        "a GIF or a video is one file for the whole sequence, so its path takes no # frame \
         number",
    )?;
    ctx.require(
        start_number.checked_add(frames - 1).is_some(),
        &format!("{field}.start_number"),
        format!("{start_number} + {frames} frames overflows the frame numbers"),
    )?;
    Ok(Output::new(
        kind,
        path,
        frames,
        views.count(),
        start_number,
        layout.unwrap_or_default(),
    ))
}

/// What kind of file an output is, with its settings checked.
fn kind(ctx: &Context, config: &OutputConfig, field: &str, fps: FrameRate) -> Result<OutputKind> {
    Ok(match config {
        OutputConfig::Png {
            compression,
            bit_depth,
            ..
        } => {
            ctx.require(
                matches!(bit_depth, 8 | 16),
                &format!("{field}.bit_depth"),
                format!("must be 8 or 16, got {bit_depth}"),
            )?;
            OutputKind::Png {
                compression: *compression,
                sixteen_bit: *bit_depth == 16,
            }
        }
        OutputConfig::Gif {
            loop_count,
            dither,
            palette,
            ..
        } => OutputKind::Gif(GifSettings {
            fps,
            loop_count: *loop_count,
            dither: *dither,
            palette: *palette,
        }),
        OutputConfig::Mp4 { quality, .. } => video(ctx, VideoCodec::H264, *quality, field, fps)?,
        OutputConfig::Webm { quality, .. } => video(ctx, VideoCodec::Vp9, *quality, field, fps)?,
        OutputConfig::Exr {
            precision,
            compression,
            passes,
            ..
        } => {
            ctx.require(
                !passes.is_empty(),
                &format!("{field}.passes"),
                "must list at least one pass",
            )?;
            OutputKind::Exr(ExrSettings {
                precision: *precision,
                compression: *compression,
                passes: passes.clone(),
                fps,
            })
        }
    })
}

/// A video output's settings, its quality checked against the codec's scale.
fn video(
    ctx: &Context,
    codec: VideoCodec,
    quality: Option<u8>,
    field: &str,
    fps: FrameRate,
) -> Result<OutputKind> {
    let quality = quality.unwrap_or(codec.default_quality());
    ctx.require(
        quality <= codec.worst_quality(),
        &format!("{field}.quality"),
        format!(
            "is {}'s constant-quality scale (CRF), 0 (best) to {} (worst), got {quality}",
            codec.encoder(),
            codec.worst_quality()
        ),
    )?;
    Ok(OutputKind::Video(VideoSettings {
        codec,
        quality,
        fps,
    }))
}
