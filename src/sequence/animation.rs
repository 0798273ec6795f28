//! Animated scene parameters: gravity strength, disk radii, dust strength, exposure and sky
//! rotation, each a keyframe track (or constant), and the gravity-toggle generator.

use super::camera_path::constant;
use super::keys::{Ease, Interpolation, Key, Track};

/// The animatable scene parameters at one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneParams {
    /// Gravity strength in [0, 1].
    pub gravity: f64,
    /// Disk inner radius.
    pub disk_inner: f64,
    /// Disk outer radius.
    pub disk_outer: f64,
    /// Dust strength.
    pub dust_strength: f64,
    /// Exposure in stops.
    pub exposure: f64,
    /// Sky rotation about x, y, z in degrees.
    pub sky_rotation: [f64; 3],
}

impl SceneParams {
    /// The same with the exposure 0: what the film depends on (the exposure only shows it).
    #[must_use]
    pub fn unexposed(self) -> SceneParams {
        SceneParams {
            exposure: 0.0,
            ..self
        }
    }
}

/// One track per parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneTracks {
    /// Gravity strength.
    pub gravity: Track<1>,
    /// Disk inner radius.
    pub disk_inner: Track<1>,
    /// Disk outer radius.
    pub disk_outer: Track<1>,
    /// Dust strength.
    pub dust_strength: Track<1>,
    /// Exposure.
    pub exposure: Track<1>,
    /// Sky rotation.
    pub sky_rotation: Track<3>,
}

impl SceneTracks {
    /// The parameters at `frame`.
    pub fn at(&self, frame: f64) -> SceneParams {
        SceneParams {
            gravity: self.gravity.at(frame)[0],
            disk_inner: self.disk_inner.at(frame)[0],
            disk_outer: self.disk_outer.at(frame)[0],
            dust_strength: self.dust_strength.at(frame)[0],
            exposure: self.exposure.at(frame)[0],
            sky_rotation: self.sky_rotation.at(frame),
        }
    }
}

/// Gravity on for `on` frames and off for `off` frames, repeated from frame 0 to cover
/// `frames` frames; with `morph` > 0 frames, each switch eases smoothly (in and out) over
/// `morph` frames starting where the cut would be. `on` or `off` of 0 is gravity always off
/// or always on.
pub fn gravity_toggle(on: u32, off: u32, morph: u32, frames: u32) -> Track<1> {
    match (on, off) {
        (0, _) => return constant([0.0]),
        (_, 0) => return constant([1.0]),
        _ => {}
    }
    let (interpolation, ease) = if morph == 0 {
        (Interpolation::Step, Ease::None)
    } else {
        (Interpolation::Linear, Ease::InOut)
    };
    let key = |frame: u64, value: f64| Key {
        frame: frame as f64,
        value: [value],
        interpolation,
        ease,
    };
    let (on, off, morph) = (u64::from(on), u64::from(off), u64::from(morph));
    let mut keys = Vec::new();
    let mut start = 0;
    while start < u64::from(frames) {
        keys.push(key(start, 1.0));
        if morph > 0 {
            keys.push(key(start + on, 1.0));
        }
        keys.push(key(start + on + morph, 0.0));
        if morph > 0 {
            keys.push(key(start + on + morph + off, 0.0));
        }
        start += on + off + 2 * morph;
    }
    Track::new(keys)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hard_toggle_switches_on_the_right_frames() {
        let track = gravity_toggle(3, 2, 0, 12);
        let values: Vec<f64> = (0..12).map(|f| track.at(f64::from(f))[0]).collect();
        assert_eq!(
            values,
            [1.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0]
        );
    }

    #[test]
    fn zero_frames_on_or_off_mean_always_off_or_always_on() {
        let off = gravity_toggle(0, 3, 0, 10);
        let on = gravity_toggle(3, 0, 2, 10);
        for f in 0..10 {
            assert_eq!(off.at(f64::from(f)), [0.0]);
            assert_eq!(on.at(f64::from(f)), [1.0]);
        }
    }

    #[test]
    fn morphing_toggle_holds_then_eases_between_flat_and_curved() {
        let track = gravity_toggle(4, 4, 4, 40);
        let at = |f: u32| track.at(f64::from(f))[0];
        assert_eq!((at(0), at(4)), (1.0, 1.0));
        assert!((at(6) - 0.5).abs() < 1e-12, "halfway through the morph");
        assert!(at(5) > at(6) && at(6) > at(7));
        assert_eq!((at(8), at(12)), (0.0, 0.0));
        assert!((at(14) - 0.5).abs() < 1e-12);
        assert_eq!(at(16), 1.0, "the next cycle starts on");
    }
}
