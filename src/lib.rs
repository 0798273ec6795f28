//! `lensing` renders what a camera near a Schwarzschild black hole sees, by tracing light
//! backwards along null geodesics: the lensed star sky, the shadow and its photon ring, a
//! thin accretion disk, a gridded event horizon and glowing dust.
//!
//! # The front door
//! Everything at this crate's root is its API, the way the `lensing` command line uses it:
//! - load a RON file ([`Sequence::load`]) or a string ([`Sequence::from_ron`]), with
//!   command-line [`Overrides`];
//! - walk its frames ([`Sequence::frame`]: the [`View`]s of each, a camera and the
//!   [`Scene`] it sees);
//! - render one frame to a [`Film`] per view with every pass, cancellably ([`render_frame`]),
//!   or one view ([`render`]);
//! - write frames into the sequence's outputs ([`OutputWriter`]);
//! - run a whole sequence with progress and cancellation ([`run`]);
//! - say what a sequence would render, as `lensing check` does, as data
//!   ([`report::SequenceReport`]), and parse a `--frames` range ([`FrameRange`]).
//!
//! A scene can also be built in code, without a file: every object ([`Disk`], [`Sky`],
//! [`Settings`], [`Camera`], …) is built by a constructor that checks its rules and says
//! which one a value breaks ([`Invalid`]). The `examples/` folder shows each of these in a
//! few lines.
//!
//! # What is stable
//! The items re-exported here. [`internals`] (hidden from these docs) exposes the modules
//! themselves for the project's own tests, benchmarks and `lensing bench`; it is not an
//! API and changes without notice.
//!
//! Data flows one way: a RON file is parsed and validated once into a sealed [`Sequence`];
//! each frame gives one or two [`View`]s; the tracer turns each pixel sample into a path of
//! events; the scene shades paths into linear radiance; the renderer collects samples into
//! a [`Film`]; the encoders write files; a run drives a sequence's frames through all of it.

#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![warn(unreachable_pub)]

mod approx;
mod benchmark;
mod camera;
mod color;
mod encode;
mod error;
mod fingerprint;
mod hash;
mod input;
mod render;
mod rules;
mod run;
mod scene;
mod sequence;
mod spacetime;
mod testing;
mod tracer;

/// The vector types of the API (positions, directions, colours).
pub use glam;

pub use camera::{Camera, CameraError, StereoRig};
pub use color::tone::ToneMap;
pub use encode::{FrameRate, Output, OutputKind};
pub use error::{Error, with_causes};
pub use render::bloom::Bloom;
pub use render::look::Look;
pub use render::{
    Adaptive, Beauty, Film, Passes, PixelData, PixelValue, RenderedFrame, RowProgress, Sampling,
    Settings, Stats, View, render, render_frame, render_unless_stopped,
};
pub use rules::{Checked, Invalid};
pub use run::{Event, OutputWriter, Progress, RunOptions, Summary, run};
pub use scene::Scene;
pub use scene::disk::blackbody::{Blackbody, TemperatureProfile};
pub use scene::disk::{Checker, Disk, DiskShading};
pub use scene::dust::Dust;
pub use scene::grid::LatLongGrid;
pub use scene::horizon::Horizon;
pub use scene::sky::{Sky, SkyKind, Starfield};
pub use scene::texture::{Texture, TextureError};
pub use sequence::frame_range::{FrameRange, FrameRangeError};
pub use sequence::{
    CameraMotion, FrameFingerprint, FrameSpec, MotionBlur, Overrides, Sequence, ViewSet,
};
pub use spacetime::disk_orbit::Shifts;
pub use tracer::{
    Integrator, Scheme, TABLE_FROM_RAYS, TableBuild, Tracer, TracerCache, TracerMode,
};

/// What `lensing check` says of a sequence, as data: [`report::SequenceReport`].
pub mod report {
    pub use crate::sequence::report::*;
}

/// The crate's modules as they are inside, for its own tests, benchmarks and
/// `lensing bench`. Unstable: not an API, and changed without notice.
#[doc(hidden)]
pub mod internals {
    #[allow(missing_docs)]
    pub mod benchmark {
        pub use crate::benchmark::*;
    }
    #[allow(missing_docs)]
    pub mod camera {
        pub use crate::camera::*;
    }
    #[allow(missing_docs)]
    pub mod color {
        pub use crate::color::*;
    }
    #[allow(missing_docs)]
    pub mod encode {
        pub use crate::encode::*;
    }
    #[allow(missing_docs)]
    pub mod error {
        pub use crate::error::*;
    }
    #[allow(missing_docs)]
    pub mod render {
        pub use crate::render::*;
    }
    #[allow(missing_docs)]
    pub mod run {
        pub use crate::run::*;
    }
    #[allow(missing_docs)]
    pub mod scene {
        pub use crate::scene::*;
    }
    #[allow(missing_docs)]
    pub mod sequence {
        pub use crate::sequence::*;
    }
    #[allow(missing_docs)]
    pub mod spacetime {
        pub use crate::spacetime::*;
    }
    #[allow(missing_docs)]
    pub mod tracer {
        pub use crate::tracer::*;
    }
    /// The test toolkit: scratch folders, polling that fails loudly, the hold hook.
    pub mod testing {
        pub use crate::testing::*;
    }
}
