//! The camera: its tracks (from keys and generators), the stereo rig, and the views of
//! one frame.

use std::fmt;

use glam::DVec3;

use super::tracks::{KeyTimes, track};
use super::{Context, Result};
use crate::camera::{Camera, StereoRig};
use crate::render::View;
use crate::sequence::camera_path::{
    CameraPath, Orbit, PositionTrack, constant, dolly, from_spherical, turntable,
};
use crate::sequence::motion::CameraMotion;
use crate::sequence::schema::{
    CameraConfig, CameraKey, DollyConfig, MotionConfig, OrbitConfig, PositionConfig,
    SphericalConfig, TurntableConfig, Vector,
};
use crate::spacetime::HORIZON_RADIUS;
use crate::spacetime::aberration::Boost;
use crate::tracer::table::RayTable;

/// The camera motion `config` describes, in field `field`: a `Velocity` must be finite and
/// slower than light, a `CircularOrbit`'s direction finite and not zero.
pub(crate) fn motion(ctx: &Context, config: MotionConfig, field: &str) -> Result<CameraMotion> {
    Ok(match config {
        MotionConfig::Adiabatic => CameraMotion::Adiabatic,
        MotionConfig::FreeFall => CameraMotion::FreeFall,
        MotionConfig::CircularOrbit { direction } => {
            let field = format!("{field}.CircularOrbit.direction");
            let direction = direction
                .map(|d| ctx.finite_vector(d, &field))
                .transpose()?;
            if let Some(d) = direction {
                ctx.require(d != DVec3::ZERO, &field, "must not be zero")?;
            }
            CameraMotion::CircularOrbit { direction }
        }
        MotionConfig::Velocity { x, y, z } => {
            let field = format!("{field}.Velocity");
            let velocity = DVec3::new(x, y, z);
            ctx.checked(Boost::check_velocity(velocity, &field), "")?;
            CameraMotion::Velocity(velocity)
        }
    })
}

/// Whether a key sets any camera property.
fn sets_anything(k: &CameraKey) -> bool {
    k.position.is_some() || k.look_at.is_some() || k.up.is_some() || k.fov.is_some()
}

fn spherical_array(ctx: &Context, p: &SphericalConfig, field: &str) -> Result<[f64; 3]> {
    let SphericalConfig::Spherical { r, polar, azimuth } = *p;
    ctx.require(
        DVec3::new(r, polar, azimuth).is_finite() && r > 0.0,
        field,
        format!("r must be positive and all numbers finite, got r = {r}, polar = {polar}, azimuth = {azimuth}"),
    )?;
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

/// The position track from the keys that set a position: all Cartesian or all spherical.
fn position_track(
    ctx: &Context,
    config: &CameraConfig,
    times: &KeyTimes,
) -> Result<Option<PositionTrack>> {
    let is_spherical = |p: &PositionConfig| matches!(p, PositionConfig::Spherical(_));
    let mut positions = config.keys.iter().filter_map(|k| k.position.as_ref());
    let spherical = positions.next().is_some_and(is_spherical);
    if positions.any(|p| is_spherical(p) != spherical) {
        return Err(ctx.invalid(
            "camera.keys",
            "position keys must all be Cartesian or all Spherical (a track is interpolated in one kind of coordinates)",
        ));
    }
    let track = track(
        ctx,
        &config.keys,
        times,
        "position",
        config.interpolation.position,
        |k| k.position,
        |p, field| match p {
            PositionConfig::Cartesian(v) => Ok(ctx.finite_vector(v, field)?.to_array()),
            PositionConfig::Spherical(s) => spherical_array(ctx, &s, field),
        },
    )?;
    Ok(track.map(|t| {
        if spherical {
            PositionTrack::Spherical(t)
        } else {
            PositionTrack::Cartesian(t)
        }
    }))
}

/// The camera's tracks: keys, generators (orbit, dolly) and base values.
pub(crate) fn camera_path(
    ctx: &Context,
    config: &CameraConfig,
    frames: u32,
    fps: f64,
) -> Result<CameraPath> {
    let times = KeyTimes::new(ctx, &config.keys, fps, "camera.keys", sets_anything)?;
    let base_position = position_value(ctx, &config.position, "camera.position")?;
    let base_look_at = ctx.finite_vector(config.look_at, "camera.look_at")?;
    let base_up = ctx.finite_vector(config.up, "camera.up")?;
    let vector = |v: Vector, field: &str| Ok(ctx.finite_vector(v, field)?.to_array());
    let modes = &config.interpolation;
    let mut position = position_track(ctx, config, &times)?;
    let mut look_at = track(
        ctx,
        &config.keys,
        &times,
        "look_at",
        modes.look_at,
        |k| k.look_at,
        vector,
    )?;
    let mut up = track(ctx, &config.keys, &times, "up", modes.up, |k| k.up, vector)?;
    if let Some(orbit) = &config.orbit {
        let keyed = [
            ("position", position.is_some()),
            ("look_at", look_at.is_some()),
            ("up", up.is_some()),
        ];
        if let Some((name, _)) = keyed.iter().find(|(_, keyed)| *keyed) {
            return Err(ctx.invalid(
                "camera.orbit",
                format!("an orbit sets the {name} of every frame, so no key may set it"),
            ));
        }
        let (p, l, u) = orbit_generator(ctx, orbit)?.tracks(frames);
        (position, look_at, up) = (Some(p), Some(l), Some(u));
    }
    if let Some(turntable) = &config.turntable {
        ctx.require(
            config.orbit.is_none(),
            "camera.turntable",
            "a turntable and an orbit both set the camera's path: give one",
        )?;
        let keyed = [("position", position.is_some()), ("up", up.is_some())];
        if let Some((name, _)) = keyed.iter().find(|(_, keyed)| *keyed) {
            return Err(ctx.invalid(
                "camera.turntable",
                format!("a turntable sets the {name} of every frame, so no key may set it"),
            ));
        }
        position = Some(turntable_track(ctx, turntable, frames)?);
        up = Some(constant([0.0, 1.0, 0.0]));
    }
    if let Some(d) = &config.dolly {
        ctx.require(
            position.is_none(),
            "camera.dolly",
            "a dolly sets the position, so neither keys nor an orbit nor a turntable may set it",
        )?;
        position = Some(dolly_track(ctx, d, base_position, frames)?);
    }
    if position.is_none() {
        let r = base_position.length();
        ctx.require(
            r > HORIZON_RADIUS,
            "camera.position",
            format!("the observer must be outside the horizon (r > 1), got r = {r}"),
        )?;
    }
    ctx.checked(Camera::check_fov(config.fov, "camera.fov"), "")?;
    let log_fov = track(
        ctx,
        &config.keys,
        &times,
        "fov",
        modes.fov,
        |k| k.fov,
        |fov, field| {
            ctx.checked(Camera::check_fov(fov, field), "")?;
            Ok([fov.ln()])
        },
    )?;
    Ok(CameraPath {
        position: position
            .unwrap_or_else(|| PositionTrack::Cartesian(constant(base_position.to_array()))),
        look_at: look_at.unwrap_or_else(|| constant(base_look_at.to_array())),
        up: up.unwrap_or_else(|| constant(base_up.to_array())),
        log_fov: log_fov.unwrap_or_else(|| constant([config.fov.ln()])),
    })
}

fn dolly_track(
    ctx: &Context,
    d: &DollyConfig,
    through: DVec3,
    frames: u32,
) -> Result<PositionTrack> {
    for (value, field) in [(d.from, "camera.dolly.from"), (d.to, "camera.dolly.to")] {
        ctx.require(
            value.is_finite() && value > HORIZON_RADIUS,
            field,
            format!("must be outside the horizon (> 1), got {value}"),
        )?;
    }
    ctx.require(through.length() > 0.0, "camera.position", "a dolly moves along the line from the hole through the camera's position, which must not be the hole itself")?;
    ctx.require(
        frames > 1 || d.end.is_some(),
        "camera.dolly",
        "a dolly needs a sequence of at least two frames (or an explicit end)",
    )?;
    let end = d.end.unwrap_or(f64::from(frames - 1));
    ctx.require(
        d.start.is_finite() && end.is_finite() && end > d.start,
        "camera.dolly.end",
        format!("must come after start ({}), got {end}", d.start),
    )?;
    Ok(dolly(through, d.from, d.to, (d.start, end), d.ease))
}

fn turntable_track(ctx: &Context, t: &TurntableConfig, frames: u32) -> Result<PositionTrack> {
    ctx.require(
        t.radius.is_finite() && t.radius > HORIZON_RADIUS,
        "camera.turntable.radius",
        format!("must be outside the horizon (> 1), got {}", t.radius),
    )?;
    ctx.require(
        t.elevation.is_finite() && t.elevation.abs() < 90.0,
        "camera.turntable.elevation",
        format!(
            "must be between -90 and 90 degrees, not at a pole (where the image's up, +y, is \
             along the view), got {}",
            t.elevation
        ),
    )?;
    ctx.in_range(t.start_azimuth, -1e6, 1e6, "camera.turntable.start_azimuth")?;
    ctx.in_range(t.turns, -1e6, 1e6, "camera.turntable.turns")?;
    Ok(turntable(
        t.radius,
        t.elevation,
        t.start_azimuth,
        t.turns,
        t.direction,
        frames,
    ))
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
        direction: o.direction,
    })
}

/// The stereo rig, if any.
pub(crate) fn stereo(ctx: &Context, config: &CameraConfig) -> Result<Option<StereoRig>> {
    let Some(s) = &config.stereo else {
        return Ok(None);
    };
    let rig = StereoRig::new(s.baseline, s.convergence);
    ctx.checked(rig, "camera.stereo").map(Some)
}

/// Every camera of a frame must be outside the horizon. `place` names the frame in
/// messages, which are made only for a camera that breaks the rule (every frame of a long
/// sequence is checked).
pub(crate) fn check_outside_horizon(
    ctx: &Context,
    cameras: &[Camera],
    place: &dyn fmt::Display,
) -> Result<()> {
    for camera in cameras {
        let r = camera.position().length();
        if r <= HORIZON_RADIUS {
            return Err(ctx.invalid(
                "camera",
                format!("{place}: the observer must be outside the horizon (r > 1), got r = {r}"),
            ));
        }
    }
    Ok(())
}

/// With `tracer: Table`, every view of a frame must be one the table can serve.
pub(crate) fn check_table_serves(
    ctx: &Context,
    view: &View,
    place: &dyn fmt::Display,
) -> Result<()> {
    let (r, gravity) = (view.camera().position().length(), view.gravity());
    if RayTable::serves(r, gravity) {
        return Ok(());
    }
    Err(ctx.invalid(
        "tracer",
        format!(
            "{place}: the ray table serves observers with {} < r < {} in gravity {gravity} \
             (outside the horizon and the photon sphere), got r = {r}; use Auto or Integrate",
            RayTable::served_radii(gravity).start,
            RayTable::served_radii(gravity).end
        ),
    ))
}
