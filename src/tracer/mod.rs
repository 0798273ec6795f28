//! Traces light backwards along null geodesics and reports what each ray meets as a
//! [`Path`] of events: disk-plane crossings, dust columns, and how the ray ended. The tracer
//! knows nothing of colours; the scene shades paths.

pub mod integrate;
pub mod medium;
pub mod path;

pub use integrate::{Integrator, Scheme};
pub use path::{DiskCrossing, Ending, Face, MAX_CROSSINGS, Path};
