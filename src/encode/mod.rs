//! Writes rendered films to files. Nothing here knows any physics.

pub mod atomic;
pub mod png;

use std::path::PathBuf;

use crate::error::Error;
use crate::render::Film;
pub use png::PngCompression;

/// One file a render writes.
#[derive(Clone, Debug, PartialEq)]
pub enum Output {
    /// An 8-bit sRGB PNG of the beauty pass.
    Png {
        /// Destination.
        path: PathBuf,
        /// Deflate effort.
        compression: PngCompression,
    },
}

impl Output {
    /// Where the output goes.
    pub fn path(&self) -> &std::path::Path {
        match self {
            Output::Png { path, .. } => path,
        }
    }

    /// Writes `film` (exposure `ev` stops for 8-bit formats), atomically.
    pub fn write(&self, film: &Film, ev: f32) -> Result<(), Error> {
        match self {
            Output::Png { path, compression } => png::write_png(film, ev, *compression, path),
        }
        .map_err(|source| Error::Write {
            path: self.path().to_path_buf(),
            source,
        })
    }
}
