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
    /// Which tracer back-end renders the rays.
    pub tracer: TracerMode,
    /// The integrating back-end's settings.
    pub integrator: Integrator,
    /// The files to write.
    pub outputs: Vec<Output>,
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
}

impl FrameSpec {
    /// The renderer's input for view `view` (0, or 0 and 1 for stereo), with the tracer
    /// back-end `tracers` choose for that observer.
    pub fn frame(&self, view: usize, tracers: &Tracers) -> Frame<'_> {
        let camera = self.views[view];
        Frame {
            camera,
            scene: &self.scene,
            gravity: self.gravity,
            tracer: tracers.for_observer(camera.position, self.gravity),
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
        let sequence = Sequence {
            file: file.to_path_buf(),
            frames,
            fps,
            settings: build::settings(&ctx, &config)?,
            camera: build::camera_path(&ctx, &config.camera, frames, fps)?,
            stereo,
            scene: build::scene(&ctx, &config.scene)?,
            animation: build::scene_tracks(&ctx, &config.animate, &config.scene, frames, fps)?,
            tracer: build::tracer_mode(config.tracer),
            integrator: build::integrator(&ctx, &config.integrator)?,
            outputs: build::outputs(&ctx, &config.outputs, frames, fps, stereo.is_some())?,
        };
        let views = if sequence.stereo.is_some() { 2 } else { 1 };
        build::check_memory(&ctx, &sequence.settings, frames, views, &sequence.outputs)?;
        for index in 0..frames {
            sequence.checked_frame(&ctx, index)?;
        }
        Ok(sequence)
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
        build::check_params(ctx, &params, self.scene.disk.is_some(), &place)?;
        if self.tracer == TracerMode::Table {
            build::check_table_serves(ctx, &views, params.gravity, &place)?;
        }
        Ok(FrameSpec {
            index,
            views,
            scene: self.scene_at(&params),
            gravity: params.gravity,
            exposure: params.exposure as f32,
        })
    }

    /// The scene with the animated parameters applied.
    fn scene_at(&self, params: &SceneParams) -> Scene {
        let mut scene = self.scene.clone();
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
