//! Sequence files: the RON format ([`schema`]), parsing with readable errors ([`parse`]),
//! and validation into what the renderer needs ([`build`]). A still is a sequence of one
//! frame.

pub mod build;
pub mod parse;
pub mod schema;

use std::path::{Path, PathBuf};

use crate::camera::Camera;
use crate::encode::Output;
use crate::error::Error;
use crate::render::{Frame, Settings};
use crate::scene::Scene;
use crate::tracer::Integrator;
use build::Context;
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
    /// Image size and sampling.
    pub settings: Settings,
    /// The observer's camera.
    pub camera: Camera,
    /// Gravity strength s in [0, 1].
    pub gravity: f64,
    /// Exposure of 8-bit outputs in stops.
    pub exposure: f32,
    /// What there is to see.
    pub scene: Scene,
    /// How rays are traced.
    pub integrator: Integrator,
    /// The files to write.
    pub outputs: Vec<Output>,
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
    /// resolved against `file`'s folder).
    pub fn from_ron(text: &str, file: &Path, overrides: &Overrides) -> Result<Sequence, Error> {
        let mut config = parse::parse(text, file)?;
        apply(&mut config, overrides, file)?;
        let ctx = Context { file };
        Ok(Sequence {
            file: file.to_path_buf(),
            settings: build::settings(&ctx, &config)?,
            camera: build::camera(&ctx, &config.camera)?,
            gravity: config.scene.gravity,
            exposure: config.scene.exposure,
            scene: build::scene(&ctx, &config.scene)?,
            integrator: build::integrator(&ctx, &config.tracer)?,
            outputs: build::outputs(&ctx, &config.outputs)?,
        })
    }

    /// The frame to render.
    pub fn frame(&self) -> Frame<'_> {
        Frame {
            camera: self.camera,
            scene: &self.scene,
            gravity: self.gravity,
            integrator: self.integrator,
        }
    }
}

fn apply(config: &mut SequenceFile, overrides: &Overrides, file: &Path) -> Result<(), Error> {
    if let Some(resolution) = overrides.resolution {
        config.resolution = resolution;
    }
    if let Some(samples) = overrides.samples {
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
        let OutputConfig::Png { path, .. } = &mut config.outputs[0];
        *path = output.to_string_lossy().into_owned();
    }
    if overrides.preview {
        let (width, height) = config.resolution;
        config.resolution = ((width / 4).max(16), (height / 4).max(16));
        config.samples = 1;
        for output in &mut config.outputs {
            let OutputConfig::Png { path, .. } = output;
            *path = preview_name(path);
        }
    }
    Ok(())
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
