//! The outputs: their kinds, file names and stereo layouts.

use std::path::{Path, PathBuf};

use super::{Context, Result};
use crate::encode::exr::{ExrCompression, ExrPass, ExrPrecision, ExrSettings};
use crate::encode::gif::{GifDither, GifPalette, GifSettings};
use crate::encode::naming::FileNames;
use crate::encode::stereo::StereoLayout;
use crate::encode::{Output, OutputKind, PngCompression};
use crate::sequence::schema::*;

/// What two views a frame has, if it has two.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pair {
    /// One view.
    None,
    /// A stereo camera's two eyes.
    Stereo,
    /// The scene and its comparison scene, seen by the same camera.
    Comparison,
}

/// The outputs: at least one, each with a path of the right extension.
pub fn outputs(
    ctx: &Context,
    configs: &[OutputConfig],
    frames: u32,
    fps: f64,
    pair: Pair,
) -> Result<Vec<Output>> {
    let stereo = pair != Pair::None;
    ctx.require(
        !configs.is_empty(),
        "outputs",
        "must list at least one output",
    )?;
    let outputs: Vec<Output> = configs
        .iter()
        .enumerate()
        .map(|(i, config)| output(ctx, config, &format!("outputs[{i}]"), (frames, fps), pair))
        .collect::<Result<_>>()?;
    for (i, output) in outputs.iter().enumerate() {
        let first = output.files(0, stereo)[0].clone();
        if let Some(j) = outputs[..i]
            .iter()
            .position(|o| o.files(0, stereo).contains(&first))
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
/// can be created (tried with a probe file, removed at once). Missing folders below it are
/// created when the first file is written.
pub fn check_writable(ctx: &Context, outputs: &[Output]) -> Result<()> {
    for (i, output) in outputs.iter().enumerate() {
        let file = &output.files(0, false)[0];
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
    (frames, fps): (u32, f64),
    pair: Pair,
) -> Result<Output> {
    let (path, extension, layout, start_number) = match config {
        OutputConfig::Png {
            path,
            layout,
            start_number,
            ..
        } => (path, "png", layout, *start_number),
        OutputConfig::Gif { path, layout, .. } => (path, "gif", layout, 0),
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
        pair != Pair::None || layout.is_none(),
        &format!("{field}.layout"),
        "a layout needs two views: a stereo camera (camera.stereo) or a comparison (compare)",
    )?;
    ctx.require(
        pair != Pair::Comparison || *layout != Some(StereoLayoutConfig::Anaglyph),
        &format!("{field}.layout"),
        "an anaglyph needs a stereo camera; a comparison is shown SideBySide, OverUnder, \
         CrossEye (swapped) or Separate",
    )?;
    let is_gif = matches!(config, OutputConfig::Gif { .. });
    ctx.require(
        !(is_gif && path.contains('#')),
        &format!("{field}.path"),
        "a GIF is one file for the whole sequence, so its path takes no # frame number",
    )?;
    ctx.require(
        start_number.checked_add(frames - 1).is_some(),
        &format!("{field}.start_number"),
        format!(
            "{start_number} + {} frames overflows the frame numbers",
            frames
        ),
    )?;
    let kind = match config {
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
                compression: match compression {
                    PngCompressionConfig::Fast => PngCompression::Fast,
                    PngCompressionConfig::Default => PngCompression::Default,
                    PngCompressionConfig::Best => PngCompression::Best,
                },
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
            dither: match dither {
                GifDitherConfig::FloydSteinberg => GifDither::FloydSteinberg,
                GifDitherConfig::Ordered => GifDither::Ordered,
                GifDitherConfig::None => GifDither::None,
            },
            palette: match palette {
                GifPaletteConfig::Global => GifPalette::Global,
                GifPaletteConfig::PerFrame => GifPalette::PerFrame,
            },
        }),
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
            OutputKind::Exr(exr_settings(*precision, *compression, passes))
        }
    };
    Ok(Output {
        kind,
        names: FileNames::new(
            path,
            frames > 1 && !matches!(config, OutputConfig::Gif { .. }),
        ),
        start_number,
        layout: match layout.unwrap_or_default() {
            StereoLayoutConfig::SideBySide => StereoLayout::SideBySide,
            StereoLayoutConfig::CrossEye => StereoLayout::CrossEye,
            StereoLayoutConfig::OverUnder => StereoLayout::OverUnder,
            StereoLayoutConfig::Anaglyph => StereoLayout::Anaglyph,
            StereoLayoutConfig::Separate => StereoLayout::Separate,
        },
        path: PathBuf::from(path),
    })
}

fn exr_settings(
    precision: ExrPrecisionConfig,
    compression: ExrCompressionConfig,
    passes: &[ExrPassConfig],
) -> ExrSettings {
    ExrSettings {
        precision: match precision {
            ExrPrecisionConfig::Half => ExrPrecision::Half,
            ExrPrecisionConfig::Float => ExrPrecision::Float,
        },
        compression: match compression {
            ExrCompressionConfig::None => ExrCompression::None,
            ExrCompressionConfig::Zip => ExrCompression::Zip,
            ExrCompressionConfig::Piz => ExrCompression::Piz,
            ExrCompressionConfig::Dwaa => ExrCompression::Dwaa,
        },
        passes: passes
            .iter()
            .map(|p| match p {
                ExrPassConfig::Beauty => ExrPass::Beauty,
                ExrPassConfig::Emission => ExrPass::Emission,
                ExrPassConfig::Disk => ExrPass::Disk,
                ExrPassConfig::Sky => ExrPass::Sky,
                ExrPassConfig::Horizon => ExrPass::Horizon,
            })
            .collect(),
    }
}
