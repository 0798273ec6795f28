//! The RON file format, as plain serde types. Every struct rejects unknown fields; every
//! field with a default may be left out. docs/FORMAT.md documents each field; keep the two
//! in step. Angles are in degrees, lengths in Schwarzschild radii, colours linear RGB.

use serde::Deserialize;

use super::camera_path::Direction;
use super::keys::{Ease, Interpolation};
use crate::color::tone::ToneMap;
use crate::encode::exr::{ExrCompression, ExrPass, ExrPrecision};
use crate::encode::gif::{GifDither, GifPalette};
use crate::encode::layout::Layout;
use crate::encode::{FrameRate, PngCompression};
use crate::render::{Adaptive, Sampling};
use crate::scene::disk::blackbody::TemperatureProfile;
use crate::tracer::{Integrator, Scheme, TracerMode};

/// A vector or a point: `(x, y, z)`.
pub(crate) type Vector = [f64; 3];
/// A linear RGB colour: `(r, g, b)`.
pub(crate) type Colour = [f32; 3];

/// The whole file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct SequenceFile {
    /// Number of frames (1 for a still). Give this or `duration`.
    pub frames: Option<u32>,
    /// Length in seconds; frames = round(duration · fps). Give this or `frames`.
    pub duration: Option<f64>,
    /// Frames per second: a number, or an exact fraction `(numerator, denominator)`.
    #[serde(default = "default_fps")]
    pub fps: FrameRate,
    /// Image size `(width, height)` in pixels.
    #[serde(default = "default_resolution")]
    pub resolution: (u32, u32),
    /// Samples per pixel: k for k×k, or adaptive.
    #[serde(default = "default_samples")]
    pub samples: SamplesConfig,
    /// The camera.
    #[serde(default)]
    pub camera: CameraConfig,
    /// What there is to see.
    #[serde(default)]
    pub scene: SceneConfig,
    /// A second scene, seen by the same camera and shown beside the first (see the
    /// outputs' `layout`): for comparisons such as two temperature profiles.
    #[serde(default)]
    pub compare: Option<SceneConfig>,
    /// Animated scene parameters.
    #[serde(default)]
    pub animate: AnimateConfig,
    /// Which tracer back-end renders the rays.
    #[serde(default)]
    pub tracer: TracerMode,
    /// Settings of the integrating back-end (used by `Integrate`, and by `Auto` where the
    /// table cannot serve).
    #[serde(default)]
    pub integrator: IntegratorConfig,
    /// How 8-bit outputs show the linear film.
    #[serde(default)]
    pub display: DisplayConfig,
    /// Motion blur of the frames of a sequence (stills ignore it).
    #[serde(default)]
    pub motion_blur: Option<MotionBlurConfig>,
    /// The files to write.
    pub outputs: Vec<OutputConfig>,
}

/// Motion blur: each pixel the mean of time samples of its own while the shutter is
/// open.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct MotionBlurConfig {
    /// Fraction of the frame interval the shutter is open, in (0, 1] (0.5: a 180° shutter),
    /// centred on the frame's time.
    #[serde(default = "default_shutter")]
    pub shutter: f64,
    /// Sub-frames per frame.
    #[serde(default = "default_blur_samples")]
    pub samples: u32,
}

fn default_shutter() -> f64 {
    0.5
}

fn default_blur_samples() -> u32 {
    8
}

fn default_fps() -> FrameRate {
    FrameRate::whole(24).expect("24 is a positive whole rate")
}

fn default_resolution() -> (u32, u32) {
    (640, 480)
}

fn default_samples() -> SamplesConfig {
    SamplesConfig::Grid(1)
}

/// Samples per pixel: `k` (k×k in every pixel) or `Adaptive(min: …, max: …, threshold: …)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum SamplesConfig {
    /// k×k samples in every pixel.
    Grid(u32),
    /// A first pass of min×min, refined to max×max where the picture needs it.
    Adaptive(AdaptiveConfig),
}

impl From<Sampling> for SamplesConfig {
    /// The file's words for `sampling` (for overrides, which replace the file's value).
    fn from(sampling: Sampling) -> SamplesConfig {
        match sampling {
            Sampling::Grid(k) => SamplesConfig::Grid(k),
            Sampling::Adaptive(Adaptive {
                min,
                max,
                threshold,
            }) => SamplesConfig::Adaptive(AdaptiveConfig::Adaptive {
                min,
                max,
                threshold,
            }),
        }
    }
}

impl<'de> Deserialize<'de> for SamplesConfig {
    /// A whole number, or an [`AdaptiveConfig`] by its name. (Read from the RON text of the
    /// value: serde's untagged enums lose the names of variants and take `Adaptive()` for an
    /// empty list.)
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let raw = Box::<ron::value::RawValue>::deserialize(deserializer)?;
        if let Ok(k) = raw.get_ron().trim().parse::<u32>() {
            return Ok(SamplesConfig::Grid(k));
        }
        raw.into_rust::<AdaptiveConfig>()
            .map(SamplesConfig::Adaptive)
            .map_err(|error| {
                let within = if raw.get_ron().trim().starts_with("Adaptive") {
                    format!(" ({})", error.code)
                } else {
                    String::new()
                };
                serde::de::Error::custom(format!(
                    "expected samples: a whole number k (k×k per pixel) or \
                     Adaptive(min: …, max: …, threshold: …){within}"
                ))
            })
    }
}

/// Adaptive sampling, every field optional.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) enum AdaptiveConfig {
    /// `Adaptive(min: 1, max: 8, threshold: 0.01)`.
    Adaptive {
        /// k of the first pass's k×k samples in every pixel.
        #[serde(default = "default_adaptive_min")]
        min: u32,
        /// k of the k×k samples of a refined pixel.
        #[serde(default = "default_adaptive_max")]
        max: u32,
        /// Relative change of linear luminance between neighbouring samples above which a
        /// pixel is refined.
        #[serde(default = "default_adaptive_threshold")]
        threshold: f32,
    },
}

impl Default for AdaptiveConfig {
    fn default() -> AdaptiveConfig {
        AdaptiveConfig::Adaptive {
            min: default_adaptive_min(),
            max: default_adaptive_max(),
            threshold: default_adaptive_threshold(),
        }
    }
}

fn default_adaptive_min() -> u32 {
    1
}

fn default_adaptive_max() -> u32 {
    8
}

fn default_adaptive_threshold() -> f32 {
    0.01
}

/// A static observer's pinhole camera, possibly moving.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct CameraConfig {
    /// Where the observer is, where no key or generator sets it.
    #[serde(default = "default_position")]
    pub position: PositionConfig,
    /// The point at the image centre, where no key or generator sets it.
    #[serde(default)]
    pub look_at: Vector,
    /// Which way is up in the image, where no key or generator sets it.
    #[serde(default = "default_up")]
    pub up: Vector,
    /// Vertical field of view in degrees, where no key sets it.
    #[serde(default = "default_fov")]
    pub fov: f64,
    /// Default interpolation of each camera track.
    #[serde(default)]
    pub interpolation: CameraInterpolation,
    /// Keyframes, each setting any of position, look-at, up and field of view.
    #[serde(default)]
    pub keys: Vec<CameraKey>,
    /// An adiabatic orbit on an inclined great circle: sets position, look-at and up at
    /// every frame.
    pub orbit: Option<OrbitConfig>,
    /// A turntable: a circle at constant elevation; sets position and up at every frame.
    pub turntable: Option<TurntableConfig>,
    /// A dolly towards (or away from) the hole: sets the position.
    pub dolly: Option<DollyConfig>,
    /// A stereo rig: two eyes instead of one camera.
    pub stereo: Option<StereoConfig>,
    /// How the observer moves relative to the static observer at its place.
    #[serde(default)]
    pub motion: MotionConfig,
    /// The motion of a second camera on the same path, shown beside the first.
    pub compare_motion: Option<MotionConfig>,
}

/// How the camera's observer moves (`camera.motion`).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) enum MotionConfig {
    /// Held at rest at every frame.
    #[default]
    Adiabatic,
    /// On the circular geodesic orbit through each frame's position, along the path's
    /// motion across the radial direction.
    CircularOrbit {
        /// The direction of motion where the path has none across the radial direction.
        #[serde(default)]
        direction: Option<Vector>,
    },
    /// Falling radially from rest at infinity.
    FreeFall,
    /// A constant velocity in scene axes relative to the static observer.
    Velocity {
        /// x component.
        #[serde(default)]
        x: f64,
        /// y component.
        #[serde(default)]
        y: f64,
        /// z component.
        #[serde(default)]
        z: f64,
    },
}

/// A position: Cartesian `(x, y, z)`, or `Spherical(r, polar, azimuth)` around the hole
/// (degrees; polar from +y, azimuth counter-clockwise from +x seen from +y).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(
    untagged,
    expecting = "expected a position: (x, y, z) or Spherical(r: …, polar: …, azimuth: …)"
)]
pub(crate) enum PositionConfig {
    /// `(x, y, z)`.
    Cartesian(Vector),
    /// `Spherical(r: …, polar: …, azimuth: …)`.
    Spherical(SphericalConfig),
}

/// Spherical coordinates around the hole.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) enum SphericalConfig {
    /// r in r_s, polar angle from +y and azimuth in degrees.
    Spherical {
        /// Distance from the hole.
        r: f64,
        /// Angle from +y in degrees (90 is the disk plane).
        polar: f64,
        /// Angle in the disk plane from +x, counter-clockwise seen from +y, in degrees.
        azimuth: f64,
    },
}

impl Default for CameraConfig {
    fn default() -> CameraConfig {
        CameraConfig {
            position: default_position(),
            look_at: [0.0; 3],
            up: default_up(),
            fov: default_fov(),
            interpolation: CameraInterpolation::default(),
            keys: Vec::new(),
            orbit: None,
            turntable: None,
            dolly: None,
            stereo: None,
            motion: MotionConfig::Adiabatic,
            compare_motion: None,
        }
    }
}

fn default_position() -> PositionConfig {
    PositionConfig::Cartesian([0.0, 1.0, -20.0])
}

/// One camera keyframe.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct CameraKey {
    /// Frame number, from 0 (give this or `time`).
    pub frame: Option<f64>,
    /// Time in seconds (give this or `frame`).
    pub time: Option<f64>,
    /// Observer position.
    pub position: Option<PositionConfig>,
    /// Point at the image centre.
    pub look_at: Option<Vector>,
    /// Image up direction.
    pub up: Option<Vector>,
    /// Vertical field of view in degrees (interpolated in log space).
    pub fov: Option<f64>,
    /// How the properties this key sets move on to their next keys (default: the track's).
    pub interpolation: Option<Interpolation>,
    /// Easing of those segments.
    #[serde(default)]
    pub ease: Ease,
}

/// Default interpolation of each camera track.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct CameraInterpolation {
    /// Of the position.
    pub position: Interpolation,
    /// Of the look-at point.
    pub look_at: Interpolation,
    /// Of the up vector.
    pub up: Interpolation,
    /// Of the field of view.
    pub fov: Interpolation,
}

impl Default for CameraInterpolation {
    fn default() -> CameraInterpolation {
        CameraInterpolation {
            position: Interpolation::Smooth,
            look_at: Interpolation::Smooth,
            up: Interpolation::Smooth,
            fov: Interpolation::Smooth,
        }
    }
}

/// The adiabatic orbit: static observers photographed at successive points of a circle
/// around the hole, looking at it.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct OrbitConfig {
    /// Radius of the circle.
    pub radius: f64,
    /// Tilt of the circle to the disk plane in degrees; the camera starts at the highest
    /// point, this far above the disk.
    #[serde(default)]
    pub inclination: f64,
    /// Azimuth of the starting point in degrees (counter-clockwise from +x seen from +y).
    #[serde(default = "default_start_azimuth")]
    pub start_azimuth: f64,
    /// Turns over the whole sequence.
    #[serde(default = "default_turns")]
    pub turns: f64,
    /// Which way round.
    #[serde(default)]
    pub direction: Direction,
}

/// The turntable: static observers on a circle of constant elevation above the disk plane,
/// looking at the hole (or at the `look_at` keys), image up towards +y.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct TurntableConfig {
    /// Radius of the circle.
    pub radius: f64,
    /// Degrees above the disk plane (negative below), |elevation| < 90.
    #[serde(default = "default_elevation")]
    pub elevation: f64,
    /// Azimuth of the first frame in degrees (counter-clockwise from +x seen from +y).
    #[serde(default = "default_start_azimuth")]
    pub start_azimuth: f64,
    /// Turns over the whole sequence.
    #[serde(default = "default_turns")]
    pub turns: f64,
    /// Which way round.
    #[serde(default)]
    pub direction: Direction,
}

fn default_elevation() -> f64 {
    15.0
}

fn default_start_azimuth() -> f64 {
    90.0
}

fn default_turns() -> f64 {
    1.0
}

/// A move along the line of sight from the hole through the camera's position, from one
/// radius to another.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct DollyConfig {
    /// Radius at the start.
    pub from: f64,
    /// Radius at the end.
    pub to: f64,
    /// First frame of the move (default 0).
    #[serde(default)]
    pub start: f64,
    /// Last frame of the move (default: the last frame).
    pub end: Option<f64>,
    /// Timing of the move.
    #[serde(default)]
    pub ease: Ease,
}

/// Two static observers side by side instead of one camera.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct StereoConfig {
    /// Distance between the eyes along the camera's right axis, in r_s.
    pub baseline: f64,
    /// Distance at which the eyes' (parallel, shifted) frustums converge; default: the
    /// distance from the camera to the hole at each frame.
    pub convergence: Option<f64>,
}

fn default_up() -> Vector {
    [0.0, 1.0, 0.0]
}

fn default_fov() -> f64 {
    60.0
}

/// The scene.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct SceneConfig {
    /// Gravity strength s in [0, 1]: 0 flat space, 1 Schwarzschild.
    pub gravity: f64,
    /// Exposure of 8-bit outputs in stops (EV).
    pub exposure: f32,
    /// The background at infinity.
    pub sky: SkyConfig,
    /// Rotation of the sky about x, y, z in degrees, applied in that order.
    pub sky_rotation: [f32; 3],
    /// The horizon sphere; `None` leaves it transparent.
    pub horizon: Option<HorizonConfig>,
    /// The accretion disk; `None` (or left out) for no disk.
    pub disk: Option<DiskConfig>,
    /// The dust; `None` (or left out) for no dust.
    pub dust: Option<DustConfig>,
    /// Whether the sky's light is seen shifted as the camera receives it.
    pub sky_shift: bool,
}

impl Default for SceneConfig {
    fn default() -> SceneConfig {
        SceneConfig {
            gravity: 1.0,
            exposure: 0.0,
            sky: SkyConfig::default(),
            sky_rotation: [0.0; 3],
            horizon: Some(HorizonConfig::Black),
            disk: None,
            dust: None,
            sky_shift: true,
        }
    }
}

/// The sky.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) enum SkyConfig {
    /// The Hipparcos star sky with a Milky Way glow.
    Stars {
        /// Star flux multiplier.
        #[serde(default = "one")]
        brightness: f32,
        /// Peak radiance of the Milky Way glow (0 to switch it off).
        #[serde(default = "default_milky_way")]
        milky_way: f32,
        /// Stars fainter than this Hipparcos magnitude are left out (at most 10).
        #[serde(default = "default_magnitude_limit")]
        magnitude_limit: f32,
    },
    /// An equirectangular panorama (PNG, JPEG or Radiance HDR), relative to the RON file.
    Image {
        /// The image file.
        path: String,
        /// Radiance multiplier.
        #[serde(default = "one")]
        brightness: f32,
    },
    /// A latitude/longitude grid.
    Grid(GridConfig),
    /// Plain black: the sky switched off.
    Black,
}

impl Default for SkyConfig {
    fn default() -> SkyConfig {
        SkyConfig::Stars {
            brightness: 1.0,
            milky_way: default_milky_way(),
            magnitude_limit: default_magnitude_limit(),
        }
    }
}

fn one() -> f32 {
    1.0
}

fn default_milky_way() -> f32 {
    0.04
}

fn default_magnitude_limit() -> f32 {
    8.0
}

/// A latitude/longitude grid (sky or horizon). Fields left out take the defaults of where
/// the grid is used (see [`GridConfig::SKY`] and [`GridConfig::HORIZON`]).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct GridConfig {
    /// Degrees between lines.
    pub spacing: Option<f32>,
    /// Line width in degrees.
    pub width: Option<f32>,
    /// Colour between the lines.
    pub background: Option<Colour>,
    /// Colour of the lines.
    pub lines: Option<Colour>,
}

/// A grid with every field given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct GridStyle {
    /// Degrees between lines.
    pub spacing: f32,
    /// Line width in degrees.
    pub width: f32,
    /// Colour between the lines.
    pub background: Colour,
    /// Colour of the lines.
    pub lines: Colour,
}

impl GridConfig {
    /// Defaults of the sky grid.
    pub(crate) const SKY: GridStyle = GridStyle {
        spacing: 10.0,
        width: 0.4,
        background: [0.02, 0.03, 0.08],
        lines: [0.9, 0.9, 0.9],
    };
    /// Defaults of the horizon grid.
    pub(crate) const HORIZON: GridStyle = GridStyle {
        spacing: 15.0,
        width: 1.5,
        background: [0.0, 0.0, 0.0],
        lines: [0.9, 0.35, 0.1],
    };

    /// This grid with `defaults` filled in where fields were left out.
    pub(crate) fn with_defaults(&self, defaults: GridStyle) -> GridStyle {
        GridStyle {
            spacing: self.spacing.unwrap_or(defaults.spacing),
            width: self.width.unwrap_or(defaults.width),
            background: self.background.unwrap_or(defaults.background),
            lines: self.lines.unwrap_or(defaults.lines),
        }
    }
}

/// The horizon sphere.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) enum HorizonConfig {
    /// Black.
    Black,
    /// A latitude/longitude grid (poles along ±y).
    Grid(GridConfig),
}

/// The accretion disk.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct DiskConfig {
    /// Inner radius.
    #[serde(default = "default_disk_inner")]
    pub inner: f64,
    /// Outer radius.
    #[serde(default = "default_disk_outer")]
    pub outer: f64,
    /// Opacity in [0, 1].
    #[serde(default = "default_opacity")]
    pub opacity: f32,
    /// How its surface looks.
    #[serde(default)]
    pub shading: DiskShadingConfig,
}

fn default_disk_inner() -> f64 {
    3.0
}

fn default_disk_outer() -> f64 {
    12.0
}

fn default_opacity() -> f32 {
    1.0
}

/// The disk's surface.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) enum DiskShadingConfig {
    /// One colour.
    Solid {
        /// The colour.
        colour: Colour,
    },
    /// A checkerboard in r and φ, with its own colours on each face.
    Checker {
        /// Radial bands.
        #[serde(default = "default_rings")]
        rings: u32,
        /// Azimuthal sectors.
        #[serde(default = "default_sectors")]
        sectors: u32,
        /// The two colours of the top (+y) face.
        #[serde(default = "default_top")]
        top: (Colour, Colour),
        /// The two colours of the bottom face.
        #[serde(default = "default_bottom")]
        bottom: (Colour, Colour),
    },
    /// An image, relative to the RON file: u = azimuth, v = radius (inner at the top row).
    Image {
        /// The image file.
        path: String,
    },
    /// A blackbody at T(r), seen at g·T with the exact Doppler and gravitational shift.
    Blackbody {
        /// T(r).
        #[serde(default)]
        temperature: TemperatureProfile,
        /// Apply the Doppler part of the shift.
        #[serde(default = "yes")]
        doppler: bool,
        /// Apply the gravitational part of the shift.
        #[serde(default = "yes")]
        gravitational: bool,
        /// Show colour only, at unit luminance (intensity ignored).
        #[serde(default)]
        colour_only: bool,
        /// Luminance of an unshifted blackbody at the profile's scale temperature.
        #[serde(default = "default_disk_brightness")]
        brightness: f32,
    },
}

fn yes() -> bool {
    true
}

fn default_disk_brightness() -> f32 {
    1.0
}

impl Default for DiskShadingConfig {
    fn default() -> DiskShadingConfig {
        DiskShadingConfig::Checker {
            rings: default_rings(),
            sectors: default_sectors(),
            top: default_top(),
            bottom: default_bottom(),
        }
    }
}

fn default_rings() -> u32 {
    6
}

fn default_sectors() -> u32 {
    24
}

fn default_top() -> (Colour, Colour) {
    ([1.0, 1.0, 1.0], [0.05, 0.15, 0.8])
}

fn default_bottom() -> (Colour, Colour) {
    ([1.0, 1.0, 1.0], [0.05, 0.6, 0.1])
}

/// The dust.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct DustConfig {
    /// Optical depth per unit column (≥ 0).
    #[serde(default = "default_dust_strength")]
    pub strength: f32,
    /// Source colour.
    #[serde(default = "default_dust_colour")]
    pub colour: Colour,
}

fn default_dust_strength() -> f32 {
    0.02
}

fn default_dust_colour() -> Colour {
    [1.0, 0.75, 0.5]
}

/// Animated scene parameters: keys and the gravity toggle.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct AnimateConfig {
    /// Default interpolation of each scene track.
    pub interpolation: SceneInterpolation,
    /// Keyframes, each setting any of the parameters.
    pub keys: Vec<SceneKey>,
    /// Gravity switched on and off (sets the gravity of every frame).
    pub gravity_toggle: Option<GravityToggleConfig>,
}

/// One keyframe of scene parameters; each value replaces the scene's at that frame.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct SceneKey {
    /// Frame number, from 0 (give this or `time`).
    pub frame: Option<f64>,
    /// Time in seconds (give this or `frame`).
    pub time: Option<f64>,
    /// Gravity strength in [0, 1].
    pub gravity: Option<f64>,
    /// Disk inner radius.
    pub disk_inner: Option<f64>,
    /// Disk outer radius.
    pub disk_outer: Option<f64>,
    /// Dust strength.
    pub dust_strength: Option<f64>,
    /// Exposure in stops.
    pub exposure: Option<f64>,
    /// Sky rotation about x, y, z in degrees.
    pub sky_rotation: Option<[f64; 3]>,
    /// How the parameters this key sets move on to their next keys (default: the track's).
    pub interpolation: Option<Interpolation>,
    /// Easing of those segments.
    pub ease: Ease,
}

/// Default interpolation of each scene track.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct SceneInterpolation {
    /// Of the gravity strength.
    pub gravity: Interpolation,
    /// Of the disk inner radius.
    pub disk_inner: Interpolation,
    /// Of the disk outer radius.
    pub disk_outer: Interpolation,
    /// Of the dust strength.
    pub dust_strength: Interpolation,
    /// Of the exposure.
    pub exposure: Interpolation,
    /// Of the sky rotation.
    pub sky_rotation: Interpolation,
}

impl Default for SceneInterpolation {
    fn default() -> SceneInterpolation {
        SceneInterpolation {
            gravity: Interpolation::Linear,
            disk_inner: Interpolation::Linear,
            disk_outer: Interpolation::Linear,
            dust_strength: Interpolation::Linear,
            exposure: Interpolation::Linear,
            sky_rotation: Interpolation::Linear,
        }
    }
}

/// Gravity on for `on` frames, off (flat space) for `off` frames, repeated from frame 0;
/// with `morph` > 0 each switch is a smooth ease over that many frames instead of a cut.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct GravityToggleConfig {
    /// Frames with gravity on, per cycle.
    pub on: u32,
    /// Frames with gravity off, per cycle.
    pub off: u32,
    /// Frames of each smooth transition (0: switch instantly).
    #[serde(default)]
    pub morph: u32,
}

/// How PNG and GIF outputs show the linear film (EXR keeps it as rendered). A field left out
/// takes the default of the scene: a `Blackbody` disk's display (metered, filmic, more
/// saturated) or the cartoon one (fixed exposure, clipped); a field given always wins.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct DisplayConfig {
    /// Meter the exposure: this percentile (0–100) of each frame's luminance becomes 1,
    /// before `scene.exposure`; `None` written out: `scene.exposure` alone. Left out: 99.5
    /// for a blackbody disk, `None` otherwise.
    // Three cases on purpose: left out, written as `None`, written as a number.
    #[allow(clippy::option_option)]
    #[serde(deserialize_with = "present")]
    pub auto_exposure: Option<Option<f32>>,
    /// The tone curve. Left out: `Filmic` for a blackbody disk, `Clip` otherwise.
    pub tone_map: Option<ToneMap>,
    /// Saturation: 0 grey, 1 unchanged, above 1 more colourful. Left out: 1.5 for a
    /// blackbody disk, 1 otherwise.
    pub saturation: Option<f32>,
    /// The glow of bright light.
    pub bloom: BloomConfig,
}

/// A field that is there, whatever its value (`None` included): `Some` of it. (A field left
/// out is `None` through `#[serde(default)]`.)
fn present<'de, D, T>(deserializer: D) -> Result<Option<T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Deserialize<'de>,
{
    T::deserialize(deserializer).map(Some)
}

/// Bloom.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) enum BloomConfig {
    /// On, with the default strength and radius, for a blackbody disk; off otherwise.
    #[default]
    Auto,
    /// Off.
    Off,
    /// On.
    On {
        /// Fraction of the light spread into the glow, in [0, 1].
        #[serde(default = "default_bloom_strength")]
        strength: f32,
        /// Standard deviation of the widest part of the glow, as a fraction of the
        /// image height.
        #[serde(default = "default_bloom_radius")]
        radius: f32,
    },
}

/// The default bloom strength.
pub(crate) fn default_bloom_strength() -> f32 {
    0.1
}

/// The default bloom radius.
pub(crate) fn default_bloom_radius() -> f32 {
    0.05
}

/// A file (or numbered sequence of files) to write.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) enum OutputConfig {
    /// 8-bit or 16-bit sRGB PNG: one file for a still, numbered files for a sequence.
    Png {
        /// Where to write it, relative to the working directory. A run of `#` is replaced by
        /// the zero-padded frame number; multi-frame sequences without one get `.####`
        /// before the extension.
        path: String,
        /// Deflate effort.
        #[serde(default)]
        compression: PngCompression,
        /// 8 or 16 bits per channel.
        #[serde(default = "default_bit_depth")]
        bit_depth: u8,
        /// Dither 8-bit samples before they are rounded (against banding in dark skies).
        #[serde(default)]
        dither: bool,
        /// Number written for frame 0.
        #[serde(default = "default_start_number")]
        start_number: u32,
        /// How the two images of a frame are arranged (a stereo camera or a comparison
        /// only; default side by side).
        layout: Option<Layout>,
        /// The band between the two images side by side or over and under (default: a
        /// comparison's, none for a stereo pair).
        gutter: Option<GutterConfig>,
    },
    /// An animated GIF of the whole sequence.
    Gif {
        /// Where to write it.
        path: String,
        /// How often to repeat: `None`/left out loops forever.
        #[serde(default)]
        loop_count: Option<u16>,
        /// Dithering down to the palette.
        #[serde(default)]
        dither: GifDither,
        /// One palette for all frames, or one per frame.
        #[serde(default)]
        palette: GifPalette,
        /// How the two images of a frame are arranged (a stereo camera or a comparison
        /// only; default side by side).
        layout: Option<Layout>,
        /// The band between the two images side by side or over and under (default: a
        /// comparison's, none for a stereo pair).
        gutter: Option<GutterConfig>,
    },
    /// An H.264 video in MP4 of the whole sequence, encoded by the ffmpeg program.
    Mp4 {
        /// Where to write it.
        path: String,
        /// Constant quality on libx264's CRF scale, 0 (best) to 51; default 18.
        quality: Option<u8>,
        /// Dither the 8-bit frames before they are rounded (against banding).
        #[serde(default)]
        dither: bool,
        /// How the two images of a frame are arranged (a stereo camera or a comparison
        /// only; default side by side).
        layout: Option<Layout>,
        /// The band between the two images side by side or over and under (default: a
        /// comparison's, none for a stereo pair).
        gutter: Option<GutterConfig>,
    },
    /// A VP9 video in WebM of the whole sequence, encoded by the ffmpeg program.
    Webm {
        /// Where to write it.
        path: String,
        /// Constant quality on libvpx-vp9's CRF scale, 0 (best) to 63; default 31.
        quality: Option<u8>,
        /// Dither the 8-bit frames before they are rounded (against banding).
        #[serde(default)]
        dither: bool,
        /// How the two images of a frame are arranged (a stereo camera or a comparison
        /// only; default side by side).
        layout: Option<Layout>,
        /// The band between the two images side by side or over and under (default: a
        /// comparison's, none for a stereo pair).
        gutter: Option<GutterConfig>,
    },
    /// OpenEXR: linear scene-referred values with render passes.
    Exr {
        /// Where to write it, numbered like PNG sequences.
        path: String,
        /// Sample precision of colour channels.
        #[serde(default)]
        precision: ExrPrecision,
        /// Compression.
        #[serde(default)]
        compression: ExrCompression,
        /// Which groups of channels to write (default: all).
        #[serde(default = "all_passes")]
        passes: Vec<ExrPass>,
        /// Number written for frame 0.
        #[serde(default = "default_start_number")]
        start_number: u32,
        /// How the two images of a frame are arranged (a stereo camera or a comparison
        /// only; default side by side).
        layout: Option<Layout>,
        /// The band between the two images side by side or over and under (default: a
        /// comparison's, none for a stereo pair).
        gutter: Option<GutterConfig>,
    },
}

impl OutputConfig {
    /// This output written to `path`: where the path's extension (`png`, `gif`, `mp4`,
    /// `webm`, `exr`, in any case) names another kind, an output of that kind with its
    /// defaults, keeping the layout, the gutter and the number of frame 0; else this kind
    /// at `path` (a path of no kind's extension is refused later, as in the file).
    pub(crate) fn written_to(&self, path: &str) -> OutputConfig {
        let (layout, gutter, start_number) = match self {
            OutputConfig::Png {
                layout,
                gutter,
                start_number,
                ..
            }
            | OutputConfig::Exr {
                layout,
                gutter,
                start_number,
                ..
            } => (*layout, *gutter, *start_number),
            OutputConfig::Gif { layout, gutter, .. }
            | OutputConfig::Mp4 { layout, gutter, .. }
            | OutputConfig::Webm { layout, gutter, .. } => {
                (*layout, *gutter, default_start_number())
            }
        };
        let extension = std::path::Path::new(path)
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let path = path.to_string();
        let switched = match (extension.as_deref(), self) {
            (Some("png"), OutputConfig::Png { .. })
            | (Some("gif"), OutputConfig::Gif { .. })
            | (Some("mp4"), OutputConfig::Mp4 { .. })
            | (Some("webm"), OutputConfig::Webm { .. })
            | (Some("exr"), OutputConfig::Exr { .. }) => None,
            (Some("png"), _) => Some(OutputConfig::Png {
                path: path.clone(),
                compression: PngCompression::default(),
                bit_depth: default_bit_depth(),
                dither: false,
                start_number,
                layout,
                gutter,
            }),
            (Some("gif"), _) => Some(OutputConfig::Gif {
                path: path.clone(),
                loop_count: None,
                dither: GifDither::default(),
                palette: GifPalette::default(),
                layout,
                gutter,
            }),
            (Some("mp4"), _) => Some(OutputConfig::Mp4 {
                path: path.clone(),
                quality: None,
                dither: false,
                layout,
                gutter,
            }),
            (Some("webm"), _) => Some(OutputConfig::Webm {
                path: path.clone(),
                quality: None,
                dither: false,
                layout,
                gutter,
            }),
            (Some("exr"), _) => Some(OutputConfig::Exr {
                path: path.clone(),
                precision: ExrPrecision::default(),
                compression: ExrCompression::default(),
                passes: all_passes(),
                start_number,
                layout,
                gutter,
            }),
            _ => None,
        };
        switched.unwrap_or_else(|| {
            let mut same = self.clone();
            *same.path_mut() = path;
            same
        })
    }

    /// Where it writes.
    pub(crate) fn path_mut(&mut self) -> &mut String {
        match self {
            OutputConfig::Png { path, .. }
            | OutputConfig::Gif { path, .. }
            | OutputConfig::Mp4 { path, .. }
            | OutputConfig::Webm { path, .. }
            | OutputConfig::Exr { path, .. } => path,
        }
    }
}

/// A band between the two images of a layout.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub(crate) struct GutterConfig {
    /// Width in pixels (0: none); left out, a 40th of the image height, at least 2.
    pub width: Option<u32>,
    /// Linear RGB colour; default mid grey (0.18).
    #[serde(default = "gutter_grey")]
    pub colour: Colour,
}

fn gutter_grey() -> Colour {
    [0.18; 3]
}

fn default_bit_depth() -> u8 {
    8
}

fn default_start_number() -> u32 {
    1
}

fn all_passes() -> Vec<ExrPass> {
    ExrPass::ALL.to_vec()
}

/// The integrating back-end's settings (the field `integrator`), see
/// [`Integrator::new`] for their rules.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct IntegratorConfig {
    /// How to integrate.
    pub scheme: Scheme,
    /// Step attempts after which a ray is given up as a fault.
    pub max_steps: u32,
}

impl Default for IntegratorConfig {
    fn default() -> IntegratorConfig {
        let integrator = Integrator::default();
        IntegratorConfig {
            scheme: integrator.scheme(),
            max_steps: integrator.max_steps(),
        }
    }
}
