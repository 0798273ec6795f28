//! Validates a parsed [`SequenceFile`] and builds what the renderer uses from it. Every
//! rule names its field, so errors read `file: scene.disk.inner: must be …, got …`.

use std::fmt::Display;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{DVec3, Vec3};

use super::animation::{SceneParams, SceneTracks, gravity_toggle};
use super::camera_path::{
    CameraPath, CameraPose, Orbit, PositionTrack, Sense, constant, dolly, from_spherical,
};
use super::keys::{Ease, Interpolation, Key, Track};
use super::schema::*;
use crate::camera::{Camera, StereoRig};
use crate::color::blackbody::blackbody_table;
use crate::encode::exr::{ExrCompression, ExrPass, ExrPrecision, ExrSettings};
use crate::encode::gif::{GifDither, GifPalette, GifSettings};
use crate::encode::naming::FileNames;
use crate::encode::stereo::StereoLayout;
use crate::encode::{Output, OutputKind, PngCompression};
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
/// Largest frame count accepted.
pub const MAX_FRAMES: u32 = 1_000_000;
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

/// Frame count and rate.
pub fn timing(ctx: &Context, file: &SequenceFile) -> Result<(u32, f64)> {
    ctx.in_range(file.fps, 0.01, 1000.0, "fps")?;
    let frames = match (file.frames, file.duration) {
        (Some(_), Some(_)) => {
            return Err(ctx.invalid("duration", "give either frames or duration, not both"));
        }
        (Some(frames), None) => frames,
        (None, Some(duration)) => {
            ctx.in_range(duration, 0.0, 1e6, "duration")?;
            (duration * file.fps).round() as u32
        }
        (None, None) => 1,
    };
    ctx.require(
        (1..=MAX_FRAMES).contains(&frames),
        if file.frames.is_some() {
            "frames"
        } else {
            "duration"
        },
        format!("the sequence must have between 1 and {MAX_FRAMES} frames, got {frames}"),
    )?;
    Ok((frames, file.fps))
}

/// The frame of a key given by `frame` or `time` (seconds).
fn key_frame(
    ctx: &Context,
    frame: Option<f64>,
    time: Option<f64>,
    fps: f64,
    field: &str,
) -> Result<f64> {
    let frame = match (frame, time) {
        (Some(f), None) => f,
        (None, Some(t)) => t * fps,
        _ => return Err(ctx.invalid(field, "a key needs exactly one of frame or time")),
    };
    ctx.require(
        frame.is_finite() && frame.abs() <= 1e7,
        field,
        format!("the key's frame must be a finite number, got {frame}"),
    )?;
    Ok(frame)
}

/// Keys of one property, gathered from the keys that set it: (frame, value, interpolation,
/// ease, field). Sorted by frame; two keys on the same frame are an error.
fn track_from<const N: usize>(
    ctx: &Context,
    mut keys: Vec<(Key<N>, String)>,
    property: &str,
) -> Result<Option<Track<N>>> {
    keys.sort_by(|a, b| a.0.frame.total_cmp(&b.0.frame));
    for pair in keys.windows(2) {
        ctx.require(
            pair[0].0.frame != pair[1].0.frame,
            &pair[1].1,
            format!(
                "another key already sets {property} at frame {}",
                pair[0].0.frame
            ),
        )?;
    }
    Ok((!keys.is_empty()).then(|| Track::new(keys.into_iter().map(|(k, _)| k).collect())))
}

fn key<const N: usize>(
    frame: f64,
    value: [f64; N],
    interpolation: Interpolation,
    ease: Ease,
) -> Key<N> {
    Key {
        frame,
        value,
        interpolation,
        ease,
    }
}

fn spherical_array(ctx: &Context, p: &SphericalConfig, field: &str) -> Result<[f64; 3]> {
    let SphericalConfig::Spherical { r, polar, azimuth } = *p;
    let v = DVec3::new(r, polar, azimuth);
    ctx.require(v.is_finite() && r > 0.0, field, format!("r must be positive and all numbers finite, got r = {r}, polar = {polar}, azimuth = {azimuth}"))?;
    Ok([r, polar, azimuth])
}

fn position_value(ctx: &Context, p: &PositionConfig, field: &str) -> Result<DVec3> {
    match p {
        PositionConfig::Cartesian(v) => ctx.finite_vector(*v, field),
        PositionConfig::Spherical(s) => {
            let [r, polar, azimuth] = spherical_array(ctx, s, field)?;
            Ok(from_spherical(r, polar, azimuth))
        }
    }
}

/// The position track from the keys that set a position.
fn position_track(ctx: &Context, config: &CameraConfig, fps: f64) -> Result<Option<PositionTrack>> {
    let mut cartesian = Vec::new();
    let mut spherical = Vec::new();
    for (i, k) in config.keys.iter().enumerate() {
        let field = format!("camera.keys[{i}].position");
        let Some(position) = &k.position else {
            continue;
        };
        let frame = key_frame(ctx, k.frame, k.time, fps, &format!("camera.keys[{i}]"))?;
        let interpolation = k.interpolation.unwrap_or(config.interpolation.position);
        match position {
            PositionConfig::Cartesian(v) => {
                let v = ctx.finite_vector(*v, &field)?;
                cartesian.push((key(frame, v.to_array(), interpolation, k.ease), field));
            }
            PositionConfig::Spherical(s) => {
                let v = spherical_array(ctx, s, &field)?;
                spherical.push((key(frame, v, interpolation, k.ease), field));
            }
        }
    }
    if !cartesian.is_empty() && !spherical.is_empty() {
        return Err(ctx.invalid(
            &spherical[0].1,
            "position keys must all be Cartesian or all Spherical (a track is interpolated in one kind of coordinates)",
        ));
    }
    Ok(match track_from(ctx, cartesian, "position")? {
        Some(track) => Some(PositionTrack::Cartesian(track)),
        None => track_from(ctx, spherical, "position")?.map(PositionTrack::Spherical),
    })
}

/// A vector track (look-at or up) from the keys that set it.
fn vector_track(
    ctx: &Context,
    config: &CameraConfig,
    fps: f64,
    property: &str,
    get: impl Fn(&CameraKey) -> Option<Vector>,
    default: Interpolation,
) -> Result<Option<Track<3>>> {
    let mut keys = Vec::new();
    for (i, k) in config.keys.iter().enumerate() {
        let Some(v) = get(k) else { continue };
        let field = format!("camera.keys[{i}].{property}");
        let v = ctx.finite_vector(v, &field)?;
        let frame = key_frame(ctx, k.frame, k.time, fps, &format!("camera.keys[{i}]"))?;
        keys.push((
            key(
                frame,
                v.to_array(),
                k.interpolation.unwrap_or(default),
                k.ease,
            ),
            field,
        ));
    }
    track_from(ctx, keys, property)
}

fn fov_track(ctx: &Context, config: &CameraConfig, fps: f64) -> Result<Track<1>> {
    ctx.in_range(config.fov, 1e-3, 179.0, "camera.fov")?;
    let mut keys = Vec::new();
    for (i, k) in config.keys.iter().enumerate() {
        let Some(fov) = k.fov else { continue };
        let field = format!("camera.keys[{i}].fov");
        ctx.in_range(fov, 1e-3, 179.0, &field)?;
        let frame = key_frame(ctx, k.frame, k.time, fps, &format!("camera.keys[{i}]"))?;
        let interpolation = k.interpolation.unwrap_or(config.interpolation.fov);
        keys.push((key(frame, [fov.ln()], interpolation, k.ease), field));
    }
    Ok(track_from(ctx, keys, "fov")?.unwrap_or_else(|| constant([config.fov.ln()])))
}

/// The camera's tracks: keys, generators (orbit, dolly) and base values.
pub fn camera_path(
    ctx: &Context,
    config: &CameraConfig,
    frames: u32,
    fps: f64,
) -> Result<CameraPath> {
    let base_position = position_value(ctx, &config.position, "camera.position")?;
    let base_look_at = ctx.finite_vector(config.look_at, "camera.look_at")?;
    let base_up = ctx.finite_vector(config.up, "camera.up")?;
    let mut position = position_track(ctx, config, fps)?;
    let mut look_at = vector_track(
        ctx,
        config,
        fps,
        "look_at",
        |k| k.look_at,
        config.interpolation.look_at,
    )?;
    let mut up = vector_track(ctx, config, fps, "up", |k| k.up, config.interpolation.up)?;
    if let Some(orbit) = &config.orbit {
        let conflicts = [
            ("position", position.is_some()),
            ("look_at", look_at.is_some()),
            ("up", up.is_some()),
        ];
        if let Some((name, _)) = conflicts.iter().find(|(_, keyed)| *keyed) {
            return Err(ctx.invalid(
                "camera.orbit",
                format!("an orbit sets the {name} of every frame, so no key may set it"),
            ));
        }
        let (p, l, u) = orbit_generator(ctx, orbit)?.tracks(frames);
        (position, look_at, up) = (Some(p), Some(l), Some(u));
    }
    if let Some(d) = &config.dolly {
        ctx.require(
            position.is_none(),
            "camera.dolly",
            "a dolly sets the position, so neither keys nor an orbit may set it",
        )?;
        ctx.require(
            d.from.is_finite() && d.from > 1.0,
            "camera.dolly.from",
            format!("must be outside the horizon (> 1), got {}", d.from),
        )?;
        ctx.require(
            d.to.is_finite() && d.to > 1.0,
            "camera.dolly.to",
            format!("must be outside the horizon (> 1), got {}", d.to),
        )?;
        let end = d.end.unwrap_or(f64::from(frames - 1));
        ctx.require(
            d.start.is_finite() && end.is_finite() && end > d.start,
            "camera.dolly.end",
            format!("must come after start ({}), got {end}", d.start),
        )?;
        position = Some(dolly(base_position, d.from, d.to, (d.start, end), d.ease));
    }
    if position.is_none() {
        let r = base_position.length();
        ctx.require(
            r > HORIZON_RADIUS,
            "camera.position",
            format!("the observer must be outside the horizon (r > 1), got r = {r}"),
        )?;
    }
    Ok(CameraPath {
        position: position
            .unwrap_or_else(|| PositionTrack::Cartesian(constant(base_position.to_array()))),
        look_at: look_at.unwrap_or_else(|| constant(base_look_at.to_array())),
        up: up.unwrap_or_else(|| constant(base_up.to_array())),
        log_fov: fov_track(ctx, config, fps)?,
    })
}

fn orbit_generator(ctx: &Context, o: &OrbitConfig) -> Result<Orbit> {
    ctx.require(
        o.radius.is_finite() && o.radius > 1.0,
        "camera.orbit.radius",
        format!("must be outside the horizon (> 1), got {}", o.radius),
    )?;
    ctx.in_range(o.inclination, -90.0, 90.0, "camera.orbit.inclination")?;
    ctx.in_range(o.start_azimuth, -1e6, 1e6, "camera.orbit.start_azimuth")?;
    ctx.in_range(o.turns, -1e6, 1e6, "camera.orbit.turns")?;
    Ok(Orbit {
        radius: o.radius,
        inclination: o.inclination,
        start_azimuth: o.start_azimuth,
        turns: o.turns,
        sense: match o.direction {
            Direction::CounterClockwise => Sense::CounterClockwise,
            Direction::Clockwise => Sense::Clockwise,
        },
    })
}

/// The stereo rig, if any.
pub fn stereo(ctx: &Context, config: &CameraConfig) -> Result<Option<StereoRig>> {
    let Some(s) = &config.stereo else {
        return Ok(None);
    };
    ctx.require(
        s.baseline.is_finite() && s.baseline > 0.0 && s.baseline < 10.0,
        "camera.stereo.baseline",
        format!("must be between 0 and 10 r_s, got {}", s.baseline),
    )?;
    if let Some(c) = s.convergence {
        ctx.require(
            c.is_finite() && c > 0.0,
            "camera.stereo.convergence",
            format!("must be a positive distance, got {c}"),
        )?;
    }
    Ok(Some(StereoRig {
        baseline: s.baseline,
        convergence: s.convergence,
    }))
}

/// The camera (or the two eyes) at one pose, which must be outside the horizon and not
/// degenerate. `place` names the frame in messages.
pub fn views(
    ctx: &Context,
    pose: &CameraPose,
    stereo: Option<&StereoRig>,
    place: &str,
) -> Result<Vec<Camera>> {
    let camera = Camera::look_at(pose.position, pose.look_at, pose.up, pose.fov)
        .map_err(|e| ctx.invalid("camera", format!("{place}: {e}")))?;
    let views = match stereo {
        None => vec![camera],
        Some(rig) => {
            let convergence = rig.convergence.unwrap_or_else(|| pose.position.length());
            camera.stereo_eyes(rig.baseline, convergence).to_vec()
        }
    };
    for view in &views {
        let r = view.position.length();
        ctx.require(
            r > HORIZON_RADIUS,
            "camera",
            format!("{place}: the observer must be outside the horizon (r > 1), got r = {r}"),
        )?;
    }
    Ok(views)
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

/// One scalar scene parameter's keys, each checked by `check`.
struct ScalarParameter<'a> {
    name: &'a str,
    get: fn(&SceneKey) -> Option<f64>,
    base: f64,
    interpolation: Interpolation,
    low: f64,
    high: f64,
}

fn scalar_track(
    ctx: &Context,
    animate: &AnimateConfig,
    fps: f64,
    p: &ScalarParameter,
) -> Result<Track<1>> {
    let mut keys = Vec::new();
    for (i, k) in animate.keys.iter().enumerate() {
        let Some(value) = (p.get)(k) else { continue };
        let field = format!("animate.keys[{i}].{}", p.name);
        ctx.in_range(value, p.low, p.high, &field)?;
        let frame = key_frame(ctx, k.frame, k.time, fps, &format!("animate.keys[{i}]"))?;
        keys.push((
            key(
                frame,
                [value],
                k.interpolation.unwrap_or(p.interpolation),
                k.ease,
            ),
            field,
        ));
    }
    Ok(track_from(ctx, keys, p.name)?.unwrap_or_else(|| constant([p.base])))
}

fn sky_rotation_track(
    ctx: &Context,
    animate: &AnimateConfig,
    fps: f64,
    base: [f32; 3],
) -> Result<Track<3>> {
    let mut keys = Vec::new();
    for (i, k) in animate.keys.iter().enumerate() {
        let Some(angles) = k.sky_rotation else {
            continue;
        };
        let field = format!("animate.keys[{i}].sky_rotation");
        let v = ctx.finite_vector(angles, &field)?;
        let frame = key_frame(ctx, k.frame, k.time, fps, &format!("animate.keys[{i}]"))?;
        let interpolation = k
            .interpolation
            .unwrap_or(animate.interpolation.sky_rotation);
        keys.push((key(frame, v.to_array(), interpolation, k.ease), field));
    }
    Ok(track_from(ctx, keys, "sky_rotation")?.unwrap_or_else(|| constant(base.map(f64::from))))
}

/// The tracks of the animated scene parameters, from the scene's values and the keys.
pub fn scene_tracks(
    ctx: &Context,
    animate: &AnimateConfig,
    scene: &SceneConfig,
    frames: u32,
    fps: f64,
) -> Result<SceneTracks> {
    let modes = &animate.interpolation;
    let disk = scene.disk.as_ref();
    let keyed =
        |get: fn(&SceneKey) -> Option<f64>| animate.keys.iter().position(|k| get(k).is_some());
    if disk.is_none()
        && let Some(i) = keyed(|k| k.disk_inner.or(k.disk_outer))
    {
        return Err(ctx.invalid(
            &format!("animate.keys[{i}]"),
            "keys disk radii, but the scene has no disk",
        ));
    }
    if scene.dust.is_none()
        && let Some(i) = keyed(|k| k.dust_strength)
    {
        return Err(ctx.invalid(
            &format!("animate.keys[{i}].dust_strength"),
            "keys the dust, but the scene has no dust",
        ));
    }
    let parameter = |name, get, base, interpolation, (low, high)| ScalarParameter {
        name,
        get,
        base,
        interpolation,
        low,
        high,
    };
    let mut gravity = scalar_track(
        ctx,
        animate,
        fps,
        &parameter(
            "gravity",
            |k| k.gravity,
            scene.gravity,
            modes.gravity,
            (0.0, 1.0),
        ),
    )?;
    if let Some(toggle) = &animate.gravity_toggle {
        if let Some(i) = keyed(|k| k.gravity) {
            return Err(ctx.invalid(
                &format!("animate.keys[{i}].gravity"),
                "the gravity toggle sets the gravity of every frame, so no key may set it",
            ));
        }
        ctx.require(
            toggle.on + toggle.off > 0,
            "animate.gravity_toggle",
            "on + off must be at least one frame",
        )?;
        gravity = gravity_toggle(toggle.on, toggle.off, toggle.morph, frames);
    }
    let radii = (1e-3, 1e6);
    Ok(SceneTracks {
        gravity,
        disk_inner: scalar_track(
            ctx,
            animate,
            fps,
            &parameter(
                "disk_inner",
                |k| k.disk_inner,
                disk.map_or(0.0, |d| d.inner),
                modes.disk_inner,
                radii,
            ),
        )?,
        disk_outer: scalar_track(
            ctx,
            animate,
            fps,
            &parameter(
                "disk_outer",
                |k| k.disk_outer,
                disk.map_or(0.0, |d| d.outer),
                modes.disk_outer,
                radii,
            ),
        )?,
        dust_strength: scalar_track(
            ctx,
            animate,
            fps,
            &parameter(
                "dust_strength",
                |k| k.dust_strength,
                scene.dust.as_ref().map_or(0.0, |d| f64::from(d.strength)),
                modes.dust_strength,
                (0.0, 1e6),
            ),
        )?,
        exposure: scalar_track(
            ctx,
            animate,
            fps,
            &parameter(
                "exposure",
                |k| k.exposure,
                f64::from(scene.exposure),
                modes.exposure,
                (-30.0, 30.0),
            ),
        )?,
        sky_rotation: sky_rotation_track(ctx, animate, fps, scene.sky_rotation)?,
    })
}

/// Checks the animated parameters at one frame (keys are checked one by one, but
/// interpolation can still bring the disk's inner radius past its outer one).
pub fn check_params(
    ctx: &Context,
    params: &SceneParams,
    has_disk: bool,
    place: &str,
) -> Result<()> {
    if has_disk {
        ctx.require(
            params.disk_inner < params.disk_outer,
            "animate.keys",
            format!(
                "{place}: the disk's inner radius ({}) must stay below its outer radius ({})",
                params.disk_inner, params.disk_outer
            ),
        )?;
    }
    Ok(())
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
pub fn outputs(
    ctx: &Context,
    configs: &[OutputConfig],
    frames: u32,
    fps: f64,
    stereo: bool,
) -> Result<Vec<Output>> {
    ctx.require(
        !configs.is_empty(),
        "outputs",
        "must list at least one output",
    )?;
    configs
        .iter()
        .enumerate()
        .map(|(i, config)| output(ctx, config, &format!("outputs[{i}]"), (frames, fps), stereo))
        .collect()
}

fn output(
    ctx: &Context,
    config: &OutputConfig,
    field: &str,
    (frames, fps): (u32, f64),
    stereo: bool,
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
        stereo || layout.is_none(),
        &format!("{field}.layout"),
        "a stereo layout needs a stereo camera (camera.stereo)",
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
