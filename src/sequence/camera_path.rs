//! The camera's motion: one keyframe track per property (position, look-at, up, field of
//! view), filled from the file's keys or from a generator (orbit, dolly), each interpolated
//! on its own. Positions keyed in spherical coordinates are interpolated in spherical
//! coordinates (a path between two points at r = 10 stays at r = 10); the field of view in
//! log space (zooms feel uniform).

use glam::DVec3;
use serde::Deserialize;

use super::keys::{Ease, Interpolation, Key, Track};

/// Where the camera is and how it is aimed at one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraPose {
    /// Observer position.
    pub position: DVec3,
    /// Point at the image centre.
    pub look_at: DVec3,
    /// Image up direction.
    pub up: DVec3,
    /// Vertical field of view in degrees.
    pub fov: f64,
}

/// A position track, in the coordinates its keys were given in.
#[derive(Clone, Debug, PartialEq)]
pub enum PositionTrack {
    /// (x, y, z).
    Cartesian(Track<3>),
    /// (r, polar°, azimuth°).
    Spherical(Track<3>),
    /// An orbit's circle, exact at every time: between frames (motion blur's instants)
    /// and before the first and after the last.
    Orbit {
        /// The circle.
        orbit: Orbit,
        /// The sequence's frames, which one turn's share spans.
        frames: u32,
    },
}

impl PositionTrack {
    /// The position at `frame`.
    pub fn at(&self, frame: f64) -> DVec3 {
        match self {
            PositionTrack::Cartesian(track) => DVec3::from_array(track.at(frame)),
            PositionTrack::Spherical(track) => {
                let [r, polar, azimuth] = track.at(frame);
                from_spherical(r, polar, azimuth)
            }
            PositionTrack::Orbit { orbit, frames } => orbit.position(frame, *frames),
        }
    }
}

/// Cartesian position of spherical coordinates around the hole (degrees): polar angle from
/// +y, azimuth counter-clockwise from +x seen from +y (the disk's φ).
pub fn from_spherical(r: f64, polar_degrees: f64, azimuth_degrees: f64) -> DVec3 {
    let (sin_p, cos_p) = polar_degrees.to_radians().sin_cos();
    let (sin_a, cos_a) = azimuth_degrees.to_radians().sin_cos();
    r * DVec3::new(sin_p * cos_a, cos_p, -sin_p * sin_a)
}

/// Spherical coordinates (r, polar°, azimuth°) of a Cartesian position.
pub fn to_spherical(p: DVec3) -> [f64; 3] {
    let r = p.length();
    let polar = (p.y / r).clamp(-1.0, 1.0).acos().to_degrees();
    let azimuth = (-p.z).atan2(p.x).to_degrees();
    [r, polar, azimuth]
}

/// The camera's tracks.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraPath {
    /// Position.
    pub position: PositionTrack,
    /// Look-at point.
    pub look_at: Track<3>,
    /// Up vector.
    pub up: Track<3>,
    /// ln(field of view in degrees).
    pub log_fov: Track<1>,
}

impl CameraPath {
    /// The pose at `frame`.
    pub fn at(&self, frame: f64) -> CameraPose {
        CameraPose {
            position: self.position.at(frame),
            look_at: DVec3::from_array(self.look_at.at(frame)),
            up: DVec3::from_array(self.up.at(frame)),
            fov: self.log_fov.at(frame)[0].exp(),
        }
    }

    /// How the position moves at `frame`, in r_s per frame, for a sequence whose frames end
    /// at `last_frame`: a central difference over a thousandth of a frame. Where the path
    /// stops for an instant (a smooth path turning back at a key) it is the motion over the
    /// half frame after, else the half frame before; where the path holds still (before its
    /// first key or after its last, as motion blur's instants may see it), the motion at
    /// the nearest frame of the sequence. Zero for a path that never moves there.
    pub fn motion_at(&self, frame: f64, last_frame: f64) -> DVec3 {
        const HALF_STEP: f64 = 5e-4;
        let scale = 1e-12 * (1.0 + self.position.at(frame).length());
        let over =
            |from: f64, to: f64| (self.position.at(to) - self.position.at(from)) / (to - from);
        let moving = |at: f64| {
            [
                over(at - HALF_STEP, at + HALF_STEP),
                over(at, at + 0.5),
                over(at - 0.5, at),
            ]
            .into_iter()
            .find(|motion| motion.length() > scale)
        };
        moving(frame)
            .or_else(|| moving(frame.clamp(0.0, last_frame)))
            .unwrap_or(DVec3::ZERO)
    }
}

/// One held key: a constant track.
pub fn constant<const N: usize>(value: [f64; N]) -> Track<N> {
    Track::new(vec![Key {
        frame: 0.0,
        value,
        interpolation: Interpolation::Step,
        ease: Ease::None,
    }])
}

/// Which way round an orbit goes (the RON field `direction` of an orbit).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum Direction {
    /// Counter-clockwise seen from +y: with the disk's rotation.
    #[default]
    CounterClockwise,
    /// Clockwise seen from +y.
    Clockwise,
}

/// An adiabatic orbit: a circle of `radius` around the hole, tilted by `inclination` degrees
/// to the disk plane, starting at its highest point above azimuth `start_azimuth` degrees,
/// making `turns` turns over `frames` frames so that frame `frames` would repeat frame 0
/// (a seamless loop never shows the same frame twice).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    /// Radius of the circle.
    pub radius: f64,
    /// Tilt of the circle to the disk plane, degrees.
    pub inclination: f64,
    /// Azimuth of the starting point, degrees.
    pub start_azimuth: f64,
    /// Turns over the sequence.
    pub turns: f64,
    /// Which way round.
    pub direction: Direction,
}

impl Orbit {
    /// The unit vectors spanning the orbit's plane: towards the start, and the direction of
    /// travel there (horizontal).
    fn basis(&self) -> (DVec3, DVec3) {
        let start = from_spherical(1.0, 90.0 - self.inclination, self.start_azimuth);
        let ahead = match self.direction {
            Direction::CounterClockwise => self.start_azimuth + 90.0,
            Direction::Clockwise => self.start_azimuth - 90.0,
        };
        (start, from_spherical(1.0, 90.0, ahead))
    }

    /// The camera position at `frame` of a sequence of `frames` frames.
    pub fn position(&self, frame: f64, frames: u32) -> DVec3 {
        let angle = std::f64::consts::TAU * self.turns * frame / f64::from(frames);
        let (start, ahead) = self.basis();
        self.radius * (angle.cos() * start + angle.sin() * ahead)
    }

    /// The orbit plane's normal on the +y side: the camera's up vector, so the image's
    /// horizon follows the orbit.
    pub fn normal(&self) -> DVec3 {
        let (start, ahead) = self.basis();
        let n = start.cross(ahead).normalize();
        if n.y < 0.0 { -n } else { n }
    }

    /// The circle as the position track, the look-at fixed on the hole, up along the normal.
    pub fn tracks(&self, frames: u32) -> (PositionTrack, Track<3>, Track<3>) {
        (
            PositionTrack::Orbit {
                orbit: *self,
                frames,
            },
            constant([0.0; 3]),
            constant(self.normal().to_array()),
        )
    }
}

/// The position track of a turntable: radius `radius`, `elevation` degrees above the disk
/// plane, the azimuth going `turns` times round from `start_azimuth` over `frames` frames
/// (linearly, so frame `frames` would repeat frame 0: a seamless loop), and on at the same
/// rate for a frame before the first and after the last (motion blur's instants there).
pub fn turntable(
    radius: f64,
    elevation: f64,
    start_azimuth: f64,
    turns: f64,
    direction: Direction,
    frames: u32,
) -> PositionTrack {
    let sign = match direction {
        Direction::CounterClockwise => 1.0,
        Direction::Clockwise => -1.0,
    };
    let key = |frame: f64, azimuth: f64| Key {
        frame,
        value: [radius, 90.0 - elevation, azimuth],
        interpolation: Interpolation::Linear,
        ease: Ease::None,
    };
    let frames = f64::from(frames.max(1));
    let per_frame = sign * 360.0 * turns / frames;
    PositionTrack::Spherical(Track::new(vec![
        key(-1.0, start_azimuth - per_frame),
        key(frames + 1.0, start_azimuth + per_frame * (frames + 1.0)),
    ]))
}

/// A dolly along the line from the hole through `through`, from radius `from` at frame
/// `start` to radius `to` at frame `end`.
pub fn dolly(
    through: DVec3,
    from: f64,
    to: f64,
    (start, end): (f64, f64),
    ease: Ease,
) -> PositionTrack {
    let [_, polar, azimuth] = to_spherical(through);
    let key = |frame, r| Key {
        frame,
        value: [r, polar, azimuth],
        interpolation: Interpolation::Linear,
        ease,
    };
    PositionTrack::Spherical(Track::new(vec![key(start, from), key(end, to)]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn orbit(inclination: f64, direction: Direction) -> Orbit {
        Orbit {
            radius: 10.0,
            inclination,
            start_azimuth: -90.0,
            turns: 1.0,
            direction,
        }
    }

    #[test]
    fn spherical_coordinates_round_trip_and_follow_the_disk_azimuth() {
        let p = from_spherical(10.0, 90.0, 90.0);
        assert!((p - DVec3::new(0.0, 0.0, -10.0)).length() < 1e-12);
        let q = DVec3::new(1.0, 2.0, -3.0);
        let [r, polar, azimuth] = to_spherical(q);
        assert!((from_spherical(r, polar, azimuth) - q).length() < 1e-12);
    }

    #[test]
    fn every_orbit_frame_is_at_the_radius_and_the_loop_is_seamless() {
        for direction in [Direction::CounterClockwise, Direction::Clockwise] {
            let o = orbit(20.0, direction);
            let frames = 48;
            for f in 0..frames {
                let p = o.position(f64::from(f), frames);
                assert!((p.length() - 10.0).abs() < 1e-12);
                assert!(p.dot(o.normal()).abs() < 1e-9, "stays in its plane");
            }
            let first = o.position(0.0, frames);
            let last = o.position(f64::from(frames - 1), frames);
            let next = o.position(f64::from(frames), frames);
            assert!(
                (next - first).length() < 1e-9,
                "frame N would repeat frame 0"
            );
            assert!(
                (last - first).length() > 1.0,
                "the last frame is not a copy of the first"
            );
            let step = (o.position(1.0, frames) - first).length();
            assert!(
                ((first - last).length() - step).abs() < 1e-9,
                "even spacing across the seam"
            );
        }
    }

    #[test]
    fn orbit_starts_at_its_highest_point_and_turns_the_requested_way() {
        let o = orbit(30.0, Direction::CounterClockwise);
        let start = o.position(0.0, 100);
        assert!((start.y - 10.0 * 30f64.to_radians().sin()).abs() < 1e-12);
        let [_, _, a0] = to_spherical(start);
        let [_, _, a1] = to_spherical(o.position(1.0, 100));
        assert!(a1 > a0);
        let cw = orbit(30.0, Direction::Clockwise);
        let [_, _, b1] = to_spherical(cw.position(1.0, 100));
        assert!(b1 < a0);
    }

    fn path_of(position: PositionTrack) -> CameraPath {
        CameraPath {
            position,
            look_at: constant([0.0; 3]),
            up: constant([0.0, 1.0, 0.0]),
            log_fov: constant([60f64.ln()]),
        }
    }

    #[test]
    fn an_orbit_moves_along_its_circle_between_frames_and_past_both_ends() {
        // Three turns in four frames: each frame 270° on, and the motion still the circle's
        // tangent, not the chord between frames.
        let o = Orbit {
            turns: 3.0,
            ..orbit(15.0, Direction::CounterClockwise)
        };
        let path = path_of(o.tracks(4).0);
        for time in [-0.3, 0.0, 0.5, 1.7, 3.0, 3.4] {
            let p = path.at(time).position;
            assert!((p.length() - 10.0).abs() < 1e-12, "{time}: on the circle");
            let motion = path.motion_at(time, 3.0);
            // The tangent: across r̂, in the orbit's plane, the way it turns, 2π·r·3/4 per frame.
            assert!(motion.dot(p).abs() < 1e-6 * motion.length() * 10.0);
            assert!(motion.dot(o.normal()).abs() < 1e-6 * motion.length());
            let speed = std::f64::consts::TAU * 10.0 * 3.0 / 4.0;
            assert!((motion.length() / speed - 1.0).abs() < 1e-6, "{time}");
            assert!(p.cross(motion).dot(o.normal()) > 0.0, "counter-clockwise");
        }
    }

    #[test]
    fn a_turntable_goes_on_turning_for_a_frame_past_both_ends() {
        let track = turntable(12.0, 10.0, 90.0, 1.0, Direction::CounterClockwise, 24);
        let path = path_of(track);
        let step = |t: f64| to_spherical(path.at(t).position)[2];
        for t in [-0.4, 0.0, 23.0, 23.4] {
            let azimuth_rate = (step(t + 0.1) - step(t - 0.1)) / 0.2;
            assert!((azimuth_rate - 15.0).abs() < 1e-9, "{t}: {azimuth_rate}");
        }
    }

    #[test]
    fn a_path_that_stops_or_holds_still_moves_off_the_way_it_goes() {
        let key = |frame, azimuth| Key {
            frame,
            value: [10.0, 90.0, azimuth],
            interpolation: Interpolation::Smooth,
            ease: Ease::None,
        };
        // Out to azimuth 120 at frame 4 and back: it stops there for an instant.
        let track = PositionTrack::Spherical(Track::new(vec![
            key(0.0, 90.0),
            key(4.0, 120.0),
            key(8.0, 90.0),
        ]));
        let path = path_of(track);
        let turning_back = path.motion_at(4.0, 8.0);
        let after = path.at(4.5).position - path.at(4.0).position;
        assert!(turning_back.length() > 0.1 && turning_back.dot(after) > 0.0);
        // Before the first key the path holds still: it moves off the way it goes at frame 0.
        let before = path.motion_at(-0.25, 8.0);
        assert!(before.length() > 0.1);
        assert!(before.angle_between(path.motion_at(0.0, 8.0)) < 0.05);
        // Long before, only the nearest frame of the sequence says.
        let long_before = path.motion_at(-3.0, 8.0);
        assert!(long_before.angle_between(path.motion_at(0.0, 8.0)) < 1e-9);
        // A path that never moves has no motion.
        let still = path_of(PositionTrack::Cartesian(constant([0.0, 0.0, -10.0])));
        assert_eq!(still.motion_at(0.0, 0.0), DVec3::ZERO);
    }

    #[test]
    fn spherical_tracks_keep_the_radius_between_keys() {
        let key = |frame, azimuth| Key {
            frame,
            value: [10.0, 80.0, azimuth],
            interpolation: Interpolation::Smooth,
            ease: Ease::None,
        };
        let track = PositionTrack::Spherical(Track::new(vec![key(0.0, 0.0), key(10.0, 170.0)]));
        for i in 0..=20 {
            assert!((track.at(f64::from(i) * 0.5).length() - 10.0).abs() < 1e-12);
        }
    }

    #[test]
    fn log_space_fov_gives_uniform_zoom_ratios() {
        let key = |frame: f64, fov: f64| Key {
            frame,
            value: [fov.ln()],
            interpolation: Interpolation::Linear,
            ease: Ease::None,
        };
        let track = Track::new(vec![key(0.0, 80.0), key(10.0, 5.0)]);
        let fov = |f: f64| track.at(f)[0].exp();
        let ratio = fov(1.0) / fov(0.0);
        for f in 1..10 {
            let r = fov(f64::from(f) + 1.0) / fov(f64::from(f));
            assert!((r - ratio).abs() < 1e-12);
        }
        assert!((fov(5.0) - 20.0).abs() < 1e-9, "the geometric mean halfway");
    }

    #[test]
    fn dolly_moves_along_the_line_of_sight() {
        let track = dolly(
            DVec3::new(3.0, 4.0, 0.0),
            30.0,
            10.0,
            (0.0, 20.0),
            Ease::None,
        );
        let p = track.at(10.0);
        assert!((p.length() - 20.0).abs() < 1e-12);
        assert!((p.normalize() - DVec3::new(0.6, 0.8, 0.0)).length() < 1e-12);
    }
}
