//! Sequence files: the RON format ([`schema`]), parsing with readable errors ([`parse`]),
//! and validation into what the renderer needs ([`build`]). A still is a sequence of one
//! frame.

pub mod animation;
pub mod build;
pub mod camera_path;
pub mod keys;
pub mod parse;
pub mod schema;

use std::path::{Path, PathBuf};

use glam::DVec3;

use crate::camera::{Camera, StereoRig};
use crate::encode::Output;
use crate::error::Error;
use crate::render::post::Post;
use crate::render::{Frame, Settings};
use crate::scene::Scene;
use crate::scene::sky::Sky;
use crate::tracer::{Integrator, TracerMode, Tracers};
use animation::{SceneParams, SceneTracks};
use build::Context;
use camera_path::CameraPath;
use schema::{OutputConfig, SequenceFile};

/// Command-line changes applied to a file before it is validated.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// Replaces `resolution`.
    pub resolution: Option<(u32, u32)>,
    /// Replaces `samples`.
    pub samples: Option<u32>,
    /// Replaces the path of the (single) output.
    pub output: Option<PathBuf>,
    /// Small and fast: a quarter of the resolution, one sample per pixel, and outputs
    /// renamed `name.preview.ext` so they never overwrite a full render.
    pub preview: bool,
}

/// A validated sequence, ready to render.
#[derive(Clone, Debug)]
pub struct Sequence {
    /// The RON file it came from.
    pub file: PathBuf,
    /// Number of frames.
    pub frames: u32,
    /// Frames per second.
    pub fps: f64,
    /// Image size and sampling (of each eye).
    pub settings: Settings,
    /// The camera's motion.
    pub camera: CameraPath,
    /// Two eyes instead of one camera, if set.
    pub stereo: Option<StereoRig>,
    /// The scene, before the animated parameters of a frame are applied.
    pub scene: Scene,
    /// The animated scene parameters.
    pub animation: SceneTracks,
    /// A second scene seen by the same camera, shown beside the first.
    pub comparison: Option<Comparison>,
    /// Which tracer back-end renders the rays.
    pub tracer: TracerMode,
    /// The integrating back-end's settings.
    pub integrator: Integrator,
    /// How 8-bit outputs show the film.
    pub post: Post,
    /// The files to write.
    pub outputs: Vec<Output>,
}

/// The comparison scene of a sequence: its own objects and, where `animate` does not set
/// them, its own parameters.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// The scene, before the animated parameters of a frame are applied.
    pub scene: Scene,
    /// Its animated parameters: the sequence's keys, over its own defaults.
    pub animation: SceneTracks,
}

/// Everything one frame needs.
#[derive(Clone, Debug)]
pub struct FrameSpec {
    /// The frame's index, from 0.
    pub index: u32,
    /// One camera, or the left and right eyes.
    pub views: Vec<Camera>,
    /// The scene with this frame's parameters.
    pub scene: Scene,
    /// Gravity strength.
    pub gravity: f64,
    /// Exposure of 8-bit outputs in stops.
    pub exposure: f32,
    /// The comparison scene with this frame's parameters, and its gravity strength.
    pub comparison: Option<(Scene, f64)>,
}

impl FrameSpec {
    /// How many images the frame has: two for a stereo camera or a comparison, else one.
    pub fn view_count(&self) -> usize {
        if self.comparison.is_some() {
            2
        } else {
            self.views.len()
        }
    }

    /// The renderer's input for view `view` (below [`FrameSpec::view_count`]: the eyes
    /// of a stereo camera, or the scene and its comparison), with the tracer back-end
    /// `tracers` choose for that observer.
    pub fn frame(&self, view: usize, tracers: &Tracers) -> Frame<'_> {
        let (camera, scene, gravity) = match &self.comparison {
            // One camera sees both scenes.
            Some((scene, gravity)) if view == 1 => (self.views[0], scene, *gravity),
            _ => (self.views[view], &self.scene, self.gravity),
        };
        Frame {
            camera,
            scene,
            gravity,
            tracer: tracers.for_observer(camera.position, gravity),
        }
    }
}

impl Sequence {
    /// Reads, parses and validates the RON file at `path`, with `overrides` applied.
    pub fn load(path: &Path, overrides: &Overrides) -> Result<Sequence, Error> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Sequence::from_ron(&text, path, overrides)
    }

    /// Parses and validates RON `text` as if read from `file` (relative texture paths are
    /// resolved against `file`'s folder). Every frame is evaluated and checked.
    pub fn from_ron(text: &str, file: &Path, overrides: &Overrides) -> Result<Sequence, Error> {
        let mut config = parse::parse(text, file)?;
        apply(&mut config, overrides, file)?;
        let ctx = Context { file };
        let (frames, fps) = build::timing(&ctx, &config)?;
        let stereo = build::stereo(&ctx, &config.camera)?;
        let scene = build::scene(&ctx, &config.scene)?;
        let comparison = comparison(&ctx, &config, frames, fps, stereo.is_some())?;
        let pair = match (&stereo, &comparison) {
            (Some(_), _) => build::Pair::Stereo,
            (None, Some(_)) => build::Pair::Comparison,
            (None, None) => build::Pair::None,
        };
        let post = build::post(&ctx, &config.display, &scene, comparison.as_ref())?;
        let sequence = Sequence {
            file: file.to_path_buf(),
            frames,
            fps,
            settings: build::settings(&ctx, &config)?,
            camera: build::camera_path(&ctx, &config.camera, frames, fps)?,
            stereo,
            scene,
            animation: build::scene_tracks(&ctx, &config.animate, &config.scene, frames, fps)?,
            comparison,
            tracer: build::tracer_mode(config.tracer),
            integrator: build::integrator(&ctx, &config.integrator)?,
            post,
            outputs: build::outputs(&ctx, &config.outputs, frames, fps, pair)?,
        };
        let views = if sequence.has_two_views() { 2 } else { 1 };
        build::check_memory(
            &ctx,
            &sequence.settings,
            frames,
            views,
            &sequence.outputs,
            &sequence.post,
        )?;
        for index in 0..frames {
            sequence.checked_frame(&ctx, index)?;
        }
        Ok(sequence)
    }

    /// Whether every frame has two images (a stereo camera or a comparison), which the
    /// outputs arrange by their layout.
    pub fn has_two_views(&self) -> bool {
        self.stereo.is_some() || self.comparison.is_some()
    }

    /// Checks, without creating anything, that every output can be written.
    pub fn check_outputs_writable(&self) -> Result<(), Error> {
        build::check_writable(&Context { file: &self.file }, &self.outputs)
    }

    /// The tracer back-ends of a run of this sequence.
    pub fn tracers(&self) -> Tracers {
        Tracers::new(self.tracer, self.integrator)
    }

    /// Frame `index` (which must be below [`Sequence::frames`]).
    pub fn frame(&self, index: u32) -> Result<FrameSpec, Error> {
        self.checked_frame(&Context { file: &self.file }, index)
    }

    fn checked_frame(&self, ctx: &Context, index: u32) -> Result<FrameSpec, Error> {
        let place = format!("at frame {index}");
        let at = f64::from(index);
        let views = build::views(ctx, &self.camera.at(at), self.stereo.as_ref(), &place)?;
        let params = self.animation.at(at);
        build::check_params(ctx, &params, self.scene.disk.as_ref(), &place)?;
        if self.tracer == TracerMode::Table {
            build::check_table_serves(ctx, &views, params.gravity, &place)?;
        }
        let comparison = match &self.comparison {
            Some(comparison) => {
                let params = comparison.animation.at(at);
                let place = format!("{place}, in the comparison scene");
                build::check_params(ctx, &params, comparison.scene.disk.as_ref(), &place)?;
                if self.tracer == TracerMode::Table {
                    build::check_table_serves(ctx, &views, params.gravity, &place)?;
                }
                Some((scene_at(&comparison.scene, &params), params.gravity))
            }
            None => None,
        };
        Ok(FrameSpec {
            index,
            views,
            scene: scene_at(&self.scene, &params),
            gravity: params.gravity,
            exposure: params.exposure as f32,
            comparison,
        })
    }
}

/// The comparison scene and its tracks; refused together with a stereo camera.
fn comparison(
    ctx: &Context,
    config: &SequenceFile,
    frames: u32,
    fps: f64,
    stereo: bool,
) -> Result<Option<Comparison>, Error> {
    let Some(compare) = &config.compare else {
        return Ok(None);
    };
    ctx.require(
        !stereo,
        "compare",
        "a comparison cannot be combined with a stereo camera (camera.stereo): both need \
         the two images of each frame",
    )?;
    ctx.require(
        compare.exposure == 0.0 || compare.exposure == config.scene.exposure,
        "compare.exposure",
        format!(
            "both scenes are shown at scene.exposure ({}); leave compare.exposure out, got {}",
            config.scene.exposure, compare.exposure
        ),
    )?;
    let scene = build::scene(ctx, compare).map_err(|e| e.in_field("scene", "compare"))?;
    Ok(Some(Comparison {
        scene,
        animation: build::scene_tracks(ctx, &config.animate, compare, frames, fps)?,
    }))
}

/// `base` with the animated parameters applied.
fn scene_at(base: &Scene, params: &SceneParams) -> Scene {
    let mut scene = base.clone();
    if let Some(disk) = &mut scene.disk {
        disk.inner = params.disk_inner;
        disk.outer = params.disk_outer;
    }
    if let Some(dust) = &mut scene.dust {
        dust.strength = params.dust_strength as f32;
    }
    scene.sky.rotation =
        Sky::rotation_from_degrees(DVec3::from_array(params.sky_rotation).as_vec3());
    scene
}

fn apply(config: &mut SequenceFile, overrides: &Overrides, file: &Path) -> Result<(), Error> {
    let flag = |field: &str, rule: String| Error::Invalid {
        file: file.to_path_buf(),
        field: field.into(),
        rule,
    };
    if let Some((width, height)) = overrides.resolution {
        let max = build::MAX_SIDE;
        if !(1..=max).contains(&width) || !(1..=max).contains(&height) {
            let rule =
                format!("width and height must be between 1 and {max}, got {width}x{height}");
            return Err(flag("--resolution", rule));
        }
        config.resolution = (width, height);
    }
    if let Some(samples) = overrides.samples {
        if !(1..=build::MAX_SAMPLES).contains(&samples) {
            let rule = format!(
                "must be between 1 and {}, got {samples}",
                build::MAX_SAMPLES
            );
            return Err(flag("--samples", rule));
        }
        config.samples = samples;
    }
    if let Some(output) = &overrides.output {
        if config.outputs.len() != 1 {
            return Err(Error::Invalid {
                file: file.to_path_buf(),
                field: "outputs".into(),
                rule: format!(
                    "--output needs exactly one output in the file, found {}",
                    config.outputs.len()
                ),
            });
        }
        *output_path(&mut config.outputs[0]) = output.to_string_lossy().into_owned();
    }
    if overrides.preview {
        let (width, height) = config.resolution;
        let smaller = |side: u32| (side / 4).max(16).min(side);
        config.resolution = (smaller(width), smaller(height));
        config.samples = 1;
        for output in &mut config.outputs {
            let path = output_path(output);
            *path = preview_name(path);
        }
    }
    Ok(())
}

fn output_path(output: &mut OutputConfig) -> &mut String {
    match output {
        OutputConfig::Png { path, .. }
        | OutputConfig::Gif { path, .. }
        | OutputConfig::Exr { path, .. } => path,
    }
}

/// `dir/name.ext` → `dir/name.preview.ext`.
fn preview_name(path: &str) -> String {
    let p = Path::new(path);
    let stem = p
        .file_stem()
        .map(|s| s.to_string_lossy())
        .unwrap_or_default();
    let name = match p.extension() {
        Some(ext) => format!("{stem}.preview.{}", ext.to_string_lossy()),
        None => format!("{stem}.preview"),
    };
    p.with_file_name(name).to_string_lossy().into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preview_names_keep_folder_and_extension() {
        assert_eq!(
            preview_name("output/default.png"),
            "output/default.preview.png"
        );
        assert_eq!(preview_name("a.png"), "a.preview.png");
    }
}
