//! The RON file format, as plain serde types. Every struct rejects unknown fields; every
//! field with a default may be left out. docs/FORMAT.md documents each field; keep the two
//! in step. Angles are in degrees, lengths in Schwarzschild radii, colours linear RGB.

use serde::Deserialize;

/// A vector or a point: `(x, y, z)`.
pub type Vector = [f64; 3];
/// A linear RGB colour: `(r, g, b)`.
pub type Colour = [f32; 3];

/// The whole file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SequenceFile {
    /// Image size `(width, height)` in pixels.
    #[serde(default = "default_resolution")]
    pub resolution: (u32, u32),
    /// k: k×k samples per pixel.
    #[serde(default = "default_samples")]
    pub samples: u32,
    /// The camera.
    pub camera: CameraConfig,
    /// What there is to see.
    #[serde(default)]
    pub scene: SceneConfig,
    /// How rays are traced.
    #[serde(default)]
    pub tracer: TracerConfig,
    /// The files to write.
    pub outputs: Vec<OutputConfig>,
}

fn default_resolution() -> (u32, u32) {
    (640, 480)
}

fn default_samples() -> u32 {
    1
}

/// A static observer's pinhole camera.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CameraConfig {
    /// Where the observer is (Cartesian, r_s units, y up).
    pub position: Vector,
    /// The point at the image centre.
    #[serde(default)]
    pub look_at: Vector,
    /// Which way is up in the image.
    #[serde(default = "default_up")]
    pub up: Vector,
    /// Vertical field of view in degrees.
    #[serde(default = "default_fov")]
    pub fov: f64,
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
pub struct SceneConfig {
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
        }
    }
}

/// The sky.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum SkyConfig {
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
pub struct GridConfig {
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
pub struct GridDefaults {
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
    pub const SKY: GridDefaults = GridDefaults {
        spacing: 10.0,
        width: 0.4,
        background: [0.02, 0.03, 0.08],
        lines: [0.9, 0.9, 0.9],
    };
    /// Defaults of the horizon grid.
    pub const HORIZON: GridDefaults = GridDefaults {
        spacing: 15.0,
        width: 1.5,
        background: [0.0, 0.0, 0.0],
        lines: [0.9, 0.35, 0.1],
    };

    /// This grid with `defaults` filled in where fields were left out.
    pub fn with_defaults(&self, defaults: GridDefaults) -> GridDefaults {
        GridDefaults {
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
pub enum HorizonConfig {
    /// Black.
    Black,
    /// A latitude/longitude grid (poles along ±y).
    Grid(GridConfig),
}

/// The accretion disk.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DiskConfig {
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
pub enum DiskShadingConfig {
    /// One colour.
    Solid(Colour),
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
pub struct DustConfig {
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

/// How rays are traced.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum TracerConfig {
    /// Integrate each ray's geodesic.
    Integrate {
        /// The integration scheme.
        #[serde(default)]
        scheme: SchemeConfig,
        /// Step attempts before a ray is given up (and counted as a fault).
        #[serde(default = "default_max_steps")]
        max_steps: u32,
    },
}

impl Default for TracerConfig {
    fn default() -> TracerConfig {
        TracerConfig::Integrate {
            scheme: SchemeConfig::default(),
            max_steps: default_max_steps(),
        }
    }
}

fn default_max_steps() -> u32 {
    20_000
}

/// The integration scheme.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum SchemeConfig {
    /// Adaptive Dormand–Prince 5(4) with a relative local tolerance.
    DormandPrince {
        /// Allowed local error per step, relative to radius and speed.
        #[serde(default = "default_tolerance")]
        tolerance: f64,
    },
    /// Fixed-step classical RK4, the step a fraction of the current radius.
    Rk4 {
        /// Step as a fraction of the radius.
        #[serde(default = "default_rk4_step")]
        step: f64,
    },
}

impl Default for SchemeConfig {
    fn default() -> SchemeConfig {
        SchemeConfig::DormandPrince {
            tolerance: default_tolerance(),
        }
    }
}

fn default_tolerance() -> f64 {
    1e-7
}

fn default_rk4_step() -> f64 {
    0.02
}

/// A file to write.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum OutputConfig {
    /// An 8-bit sRGB PNG still.
    Png {
        /// Where to write it, relative to the working directory.
        path: String,
        /// Deflate effort.
        #[serde(default)]
        compression: PngCompressionConfig,
    },
}

/// Deflate effort of PNG outputs.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum PngCompressionConfig {
    /// Quickest, larger files.
    Fast,
    /// Balanced.
    #[default]
    Default,
    /// Smallest, slowest.
    Best,
}
