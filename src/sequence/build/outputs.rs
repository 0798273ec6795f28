//! The outputs: their kinds, file names and the layouts of frames with two images.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use super::overwrites::{check_no_input_overwritten, check_none_in_kept_frames};
use super::{Context, Result};
use crate::encode::atomic::{MAX_NAME_BYTES, MAX_PATH_BYTES, TEMPORARY_EXTRA_BYTES};
use crate::encode::exr::ExrSettings;
use crate::encode::gif::GifSettings;
use crate::encode::layout::{Gutter, Layout};
use crate::encode::naming::{FileNames, numbering_rule};
use crate::encode::own_files::unexpected_at;
use crate::encode::video::{VideoCodec, VideoSettings, find_ffmpeg};
use crate::encode::{FrameRate, Output, OutputKind};
use crate::render::MAX_SIDE;
use crate::run::file_limit::{files_needed, most_files};
use crate::sequence::ViewSet;
use crate::sequence::schema::{GutterConfig, OutputConfig};

/// The outputs: at least one, each with a path of the right extension (that no two write
/// the same files is checked with the names of a run, in [`check_writable`]).
pub(crate) fn outputs(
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
    configs
        .iter()
        .enumerate()
        .map(|(i, config)| output(ctx, config, &format!("outputs[{i}]"), (frames, fps), views))
        .collect()
}

/// Checks, before anything is rendered and without creating anything, that every file a
/// run of `frames` (of `total`) writes for `outputs` (the sequence's `sequence_outputs`, a
/// GIF or a video of part of the frames named for them) can be written ([`check_names`]), that none is one of
/// the render's `inputs` (the RON file, then its textures) nor lies inside another output's
/// kept frames ([`super::overwrites`]), and that every output's folder can take files: the nearest existing folder on its path must be a folder in which a file
/// can be created (tried with a probe file, removed at once). A video needs ffmpeg with its
/// encoder (its probe ends when `stop` is set). Missing folders below it are created when the first file is written.
pub(crate) fn check_writable(
    ctx: &Context,
    (outputs, sequence_outputs): (&[Output], &[Output]),
    (frames, total): (&Range<u32>, u32),
    inputs: &[PathBuf],
    stop: &AtomicBool,
) -> Result<()> {
    check_names(ctx, outputs, frames, total)?;
    check_no_input_overwritten(ctx, outputs, frames, inputs)?;
    check_none_in_kept_frames(ctx, outputs, frames, sequence_outputs)?;
    let needed = files_needed(outputs, frames, total);
    if let Some(most) = most_files() {
        ctx.require(
            needed <= most,
            "outputs",
            format!(
                "a run of these {} outputs holds up to {needed} files open at once, more \
                 than the {most} this system allows a process (its hard limit of open \
                 files, RLIMIT_NOFILE, which `ulimit -Hn` shows): write fewer outputs, or \
                 have the limit raised",
                outputs.len()
            ),
        )?;
    }
    let mut probed: Vec<PathBuf> = Vec::new();
    for (i, output) in outputs.iter().enumerate() {
        if let OutputKind::Video(settings) = output.kind() {
            find_ffmpeg(settings.codec, stop).map_err(|rule| {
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
        // Each folder once: a sequence may have hundreds of outputs in one.
        if probed.iter().any(|done| done == existing) {
            continue;
        }
        probed.push(existing.to_path_buf());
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

/// The hidden files a run of `frames` of `total` keeps beside an output (see `run::lock`
/// and `run::manifest`), each with the bytes its temporary name adds to its name while it
/// is written (none for lock files, which are never renamed).
fn sidecars(output: &Output, frames: &Range<u32>, total: u32) -> Vec<(PathBuf, usize)> {
    let mut files = vec![
        (output.sidecar("lock"), 0),
        (output.sidecar("manifest"), TEMPORARY_EXTRA_BYTES),
    ];
    if !output.kind().is_sequence_wide() && *frames != (0..total) {
        let range = format!("frames-{}-{}.lock", frames.start, frames.end);
        files.push((output.sidecar(&range), 0));
    }
    files
}

/// The longest path among the files a run of `frames` writes for `output` in `names` with
/// the file numbers `numbers`, and the bytes a temporary name adds to it: its files, and
/// for a GIF or a video the frames kept while it is made (in `.NAME.frames/`).
fn longest_path(output: &Output, names: &FileNames, numbers: &Range<u32>) -> usize {
    let file = names.file(numbers.end - 1, None).as_os_str().len() + TEMPORARY_EXTRA_BYTES;
    let kept = output.kind().is_sequence_wide().then(|| {
        let kept = output.sidecar("frames").join("0000000000.0.png");
        kept.as_os_str().len() + TEMPORARY_EXTRA_BYTES
    });
    file.max(kept.unwrap_or(0))
}

/// Checks every name a run of `frames` writes, over all its frames at once (ranges of
/// frame numbers, never lists of files): no file name so long that its temporary name is
/// longer than file systems take, no final name that is an existing folder or other
/// non-regular file (a device, a FIFO, a socket), and no file
/// (nor the run's hidden lock and manifest files) written by two outputs, comparing the
/// paths made absolute and without `.` components.
fn check_names(ctx: &Context, outputs: &[Output], frames: &Range<u32>, total: u32) -> Result<()> {
    let cwd = std::env::current_dir().unwrap_or_default();
    let mut seen: Vec<(usize, FileNames, Range<u32>)> = Vec::new();
    let mut locks: Vec<FileNames> = Vec::new();
    for (i, output) in outputs.iter().enumerate() {
        let field = format!("outputs[{i}].path");
        for (names, numbers) in output.file_sets(frames) {
            let longest = names.name_length(numbers.end - 1);
            ctx.require(
                longest + TEMPORARY_EXTRA_BYTES <= MAX_NAME_BYTES,
                &field,
                format!(
                    "makes file names of up to {longest} bytes, and their temporary names \
                     while they are written add {TEMPORARY_EXTRA_BYTES}: more than the \
                     {MAX_NAME_BYTES} bytes file systems take; shorten the name"
                ),
            )?;
            let path_bytes = longest_path(output, &names, &numbers);
            ctx.require(
                path_bytes <= MAX_PATH_BYTES,
                &field,
                format!(
                    "makes paths of up to {path_bytes} bytes (with the temporary names files \
                     are written under): more than the {MAX_PATH_BYTES} bytes this system \
                     takes; shorten the path"
                ),
            )?;
            if let Some((path, what)) = names.existing_non_file(&numbers) {
                let not_a_file = if what == "folder" {
                    String::new()
                } else {
                    ", not a regular file: lensing writes only regular files".into()
                };
                return Err(ctx.invalid(
                    &field,
                    format!(
                        "would write the file {}, which is an existing {what}{not_a_file}",
                        path.display()
                    ),
                ));
            }
            let normalised = names.normalised(&cwd);
            for (j, other, other_numbers) in &seen {
                if let Some(file) = normalised.shared_file(&numbers, other, other_numbers) {
                    return Err(ctx.invalid(
                        &field,
                        format!("writes the same files as outputs[{j}] ({})", file.display()),
                    ));
                }
            }
            seen.push((i, normalised, numbers));
        }
        check_own_files(ctx, output, &field, frames, total)?;
        let lock =
            FileNames::new(&output.sidecar("lock").to_string_lossy(), false).normalised(&cwd);
        if let Some(j) = locks.iter().position(|other| *other == lock) {
            return Err(ctx.invalid(
                &field,
                format!(
                    "is the same path as outputs[{j}]'s ({}), so they would share the run's \
                     lock and manifest files; give each output its own path",
                    output.pattern()
                ),
            ));
        }
        locks.push(lock);
    }
    Ok(())
}

/// Checks the names of the files and folder a run of `frames` (of `total`) keeps of its own
/// beside `output` (lock and manifest files, kept frames): short enough for file systems
/// and the system's paths, and with nothing but what the run makes at them (a planted link
/// is refused, never written through).
fn check_own_files(
    ctx: &Context,
    output: &Output,
    field: &str,
    frames: &Range<u32>,
    total: u32,
) -> Result<()> {
    for (sidecar, extra) in sidecars(output, frames, total) {
        let name = sidecar.file_name().map_or(0, std::ffi::OsStr::len);
        ctx.require(
            name + extra <= MAX_NAME_BYTES,
            field,
            format!(
                "is too long: the run's record file {} would have a name (with its \
                 temporary name while it is written) longer than the {MAX_NAME_BYTES} \
                 bytes file systems take; shorten the name",
                sidecar.display()
            ),
        )?;
        if let Some(what) = unexpected_at(&sidecar, false) {
            return Err(ctx.invalid(field, own_name_taken(&sidecar, &what)));
        }
        let path = sidecar.as_os_str().len() + extra;
        ctx.require(
            path <= MAX_PATH_BYTES,
            field,
            format!(
                "is too long: the run's record file beside it would have a path of {path} \
                 bytes (with its temporary name while it is written), more than the \
                 {MAX_PATH_BYTES} bytes this system takes; shorten the path"
            ),
        )?;
    }
    if output.kind().is_sequence_wide() {
        let kept = output.sidecar("frames");
        let taken = unexpected_at(&kept, true)
            .map(|what| (kept.clone(), what))
            .or_else(|| {
                let manifest = kept.join("frames.manifest");
                unexpected_at(&manifest, false).map(|what| (manifest, what))
            });
        if let Some((path, what)) = taken {
            return Err(ctx.invalid(field, own_name_taken(&path, &what)));
        }
    }
    Ok(())
}

/// The rule broken when `what` (a link, a folder…) stands at the name `path` of one of the
/// run's own files or folders.
fn own_name_taken(path: &Path, what: &str) -> String {
    format!(
        "the run keeps its own records at {}, where there is {what}; lensing does not write \
         through it: remove it, or render to another path",
        path.display()
    )
}

/// The gutter of an output whose file gives `config` with `layout`: by default a
/// comparison's in outputs `shown` through `display` (not EXR, whose beauty is the sum of
/// its passes), none for a stereo pair; a width of 0 is none. Refused for one view, and for
/// the layouts that lay no images side by side or over and under; its width and colour
/// checked.
fn gutter_of(
    ctx: &Context,
    (config, layout, shown): (Option<GutterConfig>, Layout, bool),
    views: &ViewSet,
    field: &str,
) -> Result<Option<Gutter>> {
    let field = format!("{field}.gutter");
    let Some(config) = config else {
        let default = shown && matches!(views, ViewSet::Comparison(_)) && lays_side_by_side(layout);
        return Ok(default.then_some(Gutter::COMPARISON));
    };
    ctx.require(
        views.count() == 2,
        &field,
        "a gutter lies between two images: it needs a stereo camera (camera.stereo) or a \
         comparison (compare or camera.compare_motion)",
    )?;
    ctx.require(
        lays_side_by_side(layout),
        &field,
        format!(
            "a gutter lies between images side by side or over and under \
             (SideBySide, CrossEye, OverUnder); {layout:?} has none"
        ),
    )?;
    if let Some(width) = config.width {
        ctx.require(
            width <= MAX_SIDE,
            &format!("{field}.width"),
            format!("must be at most {MAX_SIDE} pixels, got {width}"),
        )?;
    }
    ctx.require(
        config.colour.iter().all(|c| c.is_finite() && *c >= 0.0),
        &format!("{field}.colour"),
        format!(
            "must be three finite numbers of at least 0 (linear RGB), got {:?}",
            config.colour
        ),
    )?;
    Ok((config.width != Some(0)).then_some(Gutter {
        width: config.width,
        colour: glam::Vec3::from_array(config.colour),
    }))
}

/// Whether `layout` puts the two images side by side or over and under.
fn lays_side_by_side(layout: Layout) -> bool {
    matches!(
        layout,
        Layout::SideBySide | Layout::CrossEye | Layout::OverUnder
    )
}

/// The fields every kind of output has: its path, the extension its kind takes, its layout
/// and gutter, and the number of frame 0 (0 for a GIF or a video, which take none).
fn common_fields(
    config: &OutputConfig,
) -> (
    &String,
    &'static str,
    (&Option<Layout>, &Option<GutterConfig>),
    u32,
) {
    match config {
        OutputConfig::Png {
            path,
            layout,
            gutter,
            start_number,
            ..
        } => (path, "png", (layout, gutter), *start_number),
        OutputConfig::Gif {
            path,
            layout,
            gutter,
            ..
        } => (path, "gif", (layout, gutter), 0),
        OutputConfig::Mp4 {
            path,
            layout,
            gutter,
            ..
        } => (path, "mp4", (layout, gutter), 0),
        OutputConfig::Webm {
            path,
            layout,
            gutter,
            ..
        } => (path, "webm", (layout, gutter), 0),
        OutputConfig::Exr {
            path,
            layout,
            gutter,
            start_number,
            ..
        } => (path, "exr", (layout, gutter), *start_number),
    }
}

fn output(
    ctx: &Context,
    config: &OutputConfig,
    field: &str,
    (frames, fps): (u32, FrameRate),
    views: &ViewSet,
) -> Result<Output> {
    let (path, extension, (layout, gutter), start_number) = common_fields(config);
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
        "a layout needs two views: a stereo camera (camera.stereo) or a comparison (compare or \
         camera.compare_motion)",
    )?;
    ctx.require(
        !matches!(views, ViewSet::Comparison(_)) || *layout != Some(Layout::Anaglyph),
        &format!("{field}.layout"),
        "an anaglyph needs a stereo camera; a comparison is shown SideBySide, OverUnder, \
         CrossEye (swapped) or Separate",
    )?;
    let kind = kind(ctx, config, field, fps)?;
    let shown = !matches!(kind, OutputKind::Exr(_));
    let gutter = gutter_of(
        ctx,
        (*gutter, layout.unwrap_or_default(), shown),
        views,
        field,
    )?;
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
    let number_runs = path
        .split(|c| c != '#')
        .filter(|run| !run.is_empty())
        .count();
    ctx.require(
        number_runs <= 1,
        &format!("{field}.path"),
        format!(
            "has {number_runs} runs of #, but one run marks the frame number (shot.####.png); \
             a second would be left in the names as it is, got \"{path}\""
        ),
    )?;
    ctx.require(
        start_number.checked_add(frames).is_some(),
        &format!("{field}.start_number"),
        format!("{start_number} + {frames} frames overflows the frame numbers"),
    )?;
    if let Some(rule) = numbering_rule(path, frames, start_number) {
        return Err(ctx.invalid(&format!("{field}.path"), rule));
    }
    Ok(Output::new(
        kind,
        path,
        frames,
        views.count(),
        start_number,
        (layout.unwrap_or_default(), gutter),
    ))
}

/// What kind of file an output is, with its settings checked.
fn kind(ctx: &Context, config: &OutputConfig, field: &str, fps: FrameRate) -> Result<OutputKind> {
    Ok(match config {
        OutputConfig::Png {
            compression,
            bit_depth,
            dither,
            ..
        } => {
            ctx.require(
                matches!(bit_depth, 8 | 16),
                &format!("{field}.bit_depth"),
                format!("must be 8 or 16, got {bit_depth}"),
            )?;
            ctx.require(
                !(*dither && *bit_depth == 16),
                &format!("{field}.dither"),
                "dithers 8-bit samples; 16-bit ones have no banding to hide",
            )?;
            OutputKind::Png {
                compression: *compression,
                sixteen_bit: *bit_depth == 16,
                dither: *dither,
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
        OutputConfig::Mp4 {
            quality, dither, ..
        } => video(ctx, (VideoCodec::H264, *quality, *dither), field, fps)?,
        OutputConfig::Webm {
            quality, dither, ..
        } => video(ctx, (VideoCodec::Vp9, *quality, *dither), field, fps)?,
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

/// A video output's settings (codec, quality, dither), its quality checked against the
/// codec's scale.
fn video(
    ctx: &Context,
    (codec, quality, dither): (VideoCodec, Option<u8>, bool),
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
        dither,
    }))
}
