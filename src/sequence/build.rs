//! Validates a parsed [`SequenceFile`] and builds what the renderer uses from it. Every
//! rule names its field, so errors read `file: scene.disk.inner: must be …, got …`.

use std::fmt::Display;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{DVec3, Vec3};

use super::schema::*;
use crate::camera::Camera;
use crate::color::blackbody::blackbody_table;
use crate::encode::{Output, PngCompression};
use crate::error::Error;
use crate::render::Settings;
use crate::scene::Scene;
use crate::scene::disk::{Checker, Disk, DiskShading};
use crate::scene::dust::Dust;
use crate::scene::grid::LatLongGrid;
use crate::scene::horizon::Horizon;
use crate::scene::sky::{Sky, SkyKind, Starfield};
use crate::scene::stars::{Catalogue, StarIndex};
use crate::scene::texture::Texture;
use crate::spacetime::HORIZON_RADIUS;
use crate::tracer::{Integrator, Scheme};

/// Largest image side accepted.
pub const MAX_SIDE: u32 = 16_384;
/// Largest k of k×k supersampling accepted.
pub const MAX_SAMPLES: u32 = 16;
/// The faintest stars in the embedded catalogue.
const CATALOGUE_MAGNITUDE_LIMIT: f32 = 10.0;

/// The file being built: for error messages and relative paths.
pub struct Context<'a> {
    /// The RON file.
    pub file: &'a Path,
}

type Result<T> = std::result::Result<T, Error>;

impl Context<'_> {
    fn invalid(&self, field: &str, rule: impl Display) -> Error {
        Error::Invalid {
            file: self.file.to_path_buf(),
            field: field.to_string(),
            rule: rule.to_string(),
        }
    }

    fn require(&self, ok: bool, field: &str, rule: impl Display) -> Result<()> {
        if ok {
            Ok(())
        } else {
            Err(self.invalid(field, rule))
        }
    }

    /// `x` must be finite and within [low, high].
    fn in_range(&self, x: f64, low: f64, high: f64, field: &str) -> Result<()> {
        self.require(
            x.is_finite() && x >= low && x <= high,
            field,
            format!("must be between {low} and {high}, got {x}"),
        )
    }

    fn finite_vector(&self, v: Vector, field: &str) -> Result<DVec3> {
        let v = DVec3::from_array(v);
        self.require(
            v.is_finite(),
            field,
            format!("must be finite numbers, got {v}"),
        )?;
        Ok(v)
    }

    fn colour(&self, c: Colour, field: &str) -> Result<Vec3> {
        let v = Vec3::from_array(c);
        self.require(
            v.is_finite() && v.min_element() >= 0.0,
            field,
            format!("must be finite and not negative, got {v}"),
        )?;
        Ok(v)
    }

    /// A path in the RON file, resolved against the RON file's folder.
    fn input_path(&self, path: &str) -> PathBuf {
        let folder = self.file.parent().unwrap_or(Path::new(""));
        folder.join(path)
    }

    fn texture(&self, path: &str, field: &str) -> Result<Arc<Texture>> {
        Texture::load(&self.input_path(path))
            .map(Arc::new)
            .map_err(|e| self.invalid(field, format!("{e}{}", cause(&e))))
    }
}

/// ": <cause>" for an error with a source, so messages say why as well as what.
fn cause(error: &dyn std::error::Error) -> String {
    error.source().map(|s| format!(": {s}")).unwrap_or_default()
}

/// Image size and sampling.
pub fn settings(ctx: &Context, file: &SequenceFile) -> Result<Settings> {
    let (width, height) = file.resolution;
    let side_rule =
        format!("width and height must be between 1 and {MAX_SIDE}, got {width}x{height}");
    ctx.require((1..=MAX_SIDE).contains(&width), "resolution", &side_rule)?;
    ctx.require((1..=MAX_SIDE).contains(&height), "resolution", &side_rule)?;
    ctx.require(
        (1..=MAX_SAMPLES).contains(&file.samples),
        "samples",
        format!("must be between 1 and {MAX_SAMPLES}, got {}", file.samples),
    )?;
    Ok(Settings {
        width,
        height,
        samples: file.samples,
    })
}

/// The camera, which must be outside the horizon and not degenerate.
pub fn camera(ctx: &Context, config: &CameraConfig) -> Result<Camera> {
    let position = ctx.finite_vector(config.position, "camera.position")?;
    ctx.require(
        position.length() > HORIZON_RADIUS,
        "camera.position",
        format!(
            "the observer must be outside the horizon (r > 1), got r = {}",
            position.length()
        ),
    )?;
    let look_at = ctx.finite_vector(config.look_at, "camera.look_at")?;
    let up = ctx.finite_vector(config.up, "camera.up")?;
    ctx.in_range(config.fov, 0.0, 180.0, "camera.fov")?;
    Camera::look_at(position, look_at, up, config.fov).map_err(|e| ctx.invalid("camera", e))
}

/// The tracer.
pub fn integrator(ctx: &Context, config: &TracerConfig) -> Result<Integrator> {
    let TracerConfig::Integrate { scheme, max_steps } = config;
    ctx.require(
        *max_steps >= 1,
        "tracer.max_steps",
        format!("must be at least 1, got {max_steps}"),
    )?;
    let scheme = match *scheme {
        SchemeConfig::DormandPrince { tolerance } => {
            ctx.in_range(tolerance, 1e-14, 1e-2, "tracer.scheme.tolerance")?;
            Scheme::DormandPrince { tolerance }
        }
        SchemeConfig::Rk4 { step } => {
            ctx.in_range(step, 1e-5, 0.5, "tracer.scheme.step")?;
            Scheme::Rk4 { step }
        }
    };
    Ok(Integrator {
        scheme,
        max_steps: *max_steps,
    })
}

/// The scene objects.
pub fn scene(ctx: &Context, config: &SceneConfig) -> Result<Scene> {
    ctx.in_range(config.gravity, 0.0, 1.0, "scene.gravity")?;
    ctx.in_range(f64::from(config.exposure), -30.0, 30.0, "scene.exposure")?;
    let rotation = Vec3::from_array(config.sky_rotation);
    ctx.require(
        rotation.is_finite(),
        "scene.sky_rotation",
        format!("must be finite numbers, got {rotation}"),
    )?;
    let mut sky = Sky::new(sky(ctx, &config.sky)?);
    sky.rotation = Sky::rotation_from_degrees(rotation);
    let horizon = match &config.horizon {
        None => None,
        Some(HorizonConfig::Black) => Some(Horizon::Black),
        Some(HorizonConfig::Grid(grid)) => Some(Horizon::Grid(lat_long_grid(
            ctx,
            grid.with_defaults(GridConfig::HORIZON),
            "scene.horizon",
        )?)),
    };
    let disk = config.disk.as_ref().map(|d| disk(ctx, d)).transpose()?;
    let dust = config.dust.as_ref().map(|d| dust(ctx, d)).transpose()?;
    Ok(Scene {
        sky,
        horizon,
        disk,
        dust,
    })
}

fn sky(ctx: &Context, config: &SkyConfig) -> Result<SkyKind> {
    Ok(match config {
        SkyConfig::Black => SkyKind::Black,
        SkyConfig::Stars {
            brightness,
            milky_way,
            magnitude_limit,
        } => {
            ctx.in_range(f64::from(*brightness), 0.0, 1e6, "scene.sky.brightness")?;
            ctx.in_range(f64::from(*milky_way), 0.0, 1e6, "scene.sky.milky_way")?;
            let limit = f64::from(CATALOGUE_MAGNITUDE_LIMIT);
            ctx.in_range(
                f64::from(*magnitude_limit),
                -2.0,
                limit,
                "scene.sky.magnitude_limit",
            )?;
            let table = blackbody_table();
            let index = StarIndex::build(Catalogue::embedded(), *magnitude_limit, |t| {
                table.colour(f64::from(t))
            });
            SkyKind::Stars(Starfield {
                index: Arc::new(index),
                brightness: *brightness,
                milky_way: *milky_way,
            })
        }
        SkyConfig::Image { path, brightness } => {
            ctx.in_range(f64::from(*brightness), 0.0, 1e6, "scene.sky.brightness")?;
            SkyKind::Panorama {
                texture: ctx.texture(path, "scene.sky.path")?,
                brightness: *brightness,
            }
        }
        SkyConfig::Grid(grid) => SkyKind::Grid(lat_long_grid(
            ctx,
            grid.with_defaults(GridConfig::SKY),
            "scene.sky",
        )?),
    })
}

fn lat_long_grid(ctx: &Context, grid: GridDefaults, field: &str) -> Result<LatLongGrid> {
    ctx.in_range(
        f64::from(grid.spacing),
        0.1,
        90.0,
        &format!("{field}.spacing"),
    )?;
    ctx.require(
        grid.width > 0.0 && grid.width < grid.spacing,
        &format!("{field}.width"),
        format!(
            "must be positive and less than the spacing ({}), got {}",
            grid.spacing, grid.width
        ),
    )?;
    Ok(LatLongGrid {
        spacing: grid.spacing,
        width: grid.width,
        background: ctx.colour(grid.background, &format!("{field}.background"))?,
        lines: ctx.colour(grid.lines, &format!("{field}.lines"))?,
    })
}

fn disk(ctx: &Context, config: &DiskConfig) -> Result<Disk> {
    ctx.require(
        config.inner.is_finite() && config.inner > 0.0,
        "scene.disk.inner",
        format!("must be a positive number, got {}", config.inner),
    )?;
    ctx.require(
        config.outer.is_finite() && config.outer > config.inner,
        "scene.disk.outer",
        format!(
            "must be greater than inner ({}), got {}",
            config.inner, config.outer
        ),
    )?;
    ctx.in_range(f64::from(config.opacity), 0.0, 1.0, "scene.disk.opacity")?;
    let shading = match &config.shading {
        DiskShadingConfig::Solid(colour) => {
            DiskShading::Solid(ctx.colour(*colour, "scene.disk.shading")?)
        }
        DiskShadingConfig::Checker {
            rings,
            sectors,
            top,
            bottom,
        } => {
            ctx.require(
                *rings >= 1,
                "scene.disk.shading.rings",
                format!("must be at least 1, got {rings}"),
            )?;
            ctx.require(
                *sectors >= 1,
                "scene.disk.shading.sectors",
                format!("must be at least 1, got {sectors}"),
            )?;
            DiskShading::Checker(Checker {
                rings: *rings,
                sectors: *sectors,
                top: [
                    ctx.colour(top.0, "scene.disk.shading.top")?,
                    ctx.colour(top.1, "scene.disk.shading.top")?,
                ],
                bottom: [
                    ctx.colour(bottom.0, "scene.disk.shading.bottom")?,
                    ctx.colour(bottom.1, "scene.disk.shading.bottom")?,
                ],
            })
        }
        DiskShadingConfig::Image { path } => {
            DiskShading::Texture(ctx.texture(path, "scene.disk.shading.path")?)
        }
    };
    Ok(Disk {
        inner: config.inner,
        outer: config.outer,
        opacity: config.opacity,
        shading,
    })
}

fn dust(ctx: &Context, config: &DustConfig) -> Result<Dust> {
    ctx.in_range(f64::from(config.strength), 0.0, 1e6, "scene.dust.strength")?;
    Ok(Dust {
        strength: config.strength,
        colour: ctx.colour(config.colour, "scene.dust.colour")?,
    })
}

/// The outputs: at least one, each with a path of the right extension.
pub fn outputs(ctx: &Context, configs: &[OutputConfig]) -> Result<Vec<Output>> {
    ctx.require(
        !configs.is_empty(),
        "outputs",
        "must list at least one output",
    )?;
    configs
        .iter()
        .enumerate()
        .map(|(i, config)| output(ctx, config, &format!("outputs[{i}]")))
        .collect()
}

fn output(ctx: &Context, config: &OutputConfig, field: &str) -> Result<Output> {
    let OutputConfig::Png { path, compression } = config;
    let extension_ok = Path::new(path)
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    ctx.require(
        extension_ok,
        &format!("{field}.path"),
        format!("a Png output must end in .png, got \"{path}\""),
    )?;
    let compression = match compression {
        PngCompressionConfig::Fast => PngCompression::Fast,
        PngCompressionConfig::Default => PngCompression::Default,
        PngCompressionConfig::Best => PngCompression::Best,
    };
    Ok(Output::Png {
        path: PathBuf::from(path),
        compression,
    })
}
