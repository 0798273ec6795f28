//! The embedded star catalogue: every Hipparcos 2 star (ESA, I/311,
//! van Leeuwen 2007) brighter than Hp 10, derived by
//! `tools/make_star_catalogue.py`, whose docstring documents the format.

use std::sync::OnceLock;

use thiserror::Error;

use super::table::{RECORD_LEN, array_at, record};

/// The derived catalogue file, embedded at build time.
const EMBEDDED: &[u8] = include_bytes!("../../../data/hipparcos_hp10.bin");

/// The file's first four bytes.
const MAGIC: &[u8; 4] = b"LSTR";
/// The only format version understood.
const FORMAT_VERSION: u32 = 1;
/// Bytes of the header: magic, version, star count.
const HEADER_LEN: usize = 12;

/// One catalogue star.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CatalogueStar {
    /// Right ascension in radians (ICRS, epoch J1991.25).
    pub right_ascension: f64,
    /// Declination in radians (ICRS, epoch J1991.25).
    pub declination: f64,
    /// Hipparcos magnitude Hp.
    pub magnitude: f32,
    /// Colour index B-V in magnitudes.
    pub b_v: f32,
}

/// A list of stars, sorted by Hipparcos number.
#[derive(Debug, Clone)]
pub struct Catalogue {
    stars: Vec<CatalogueStar>,
}

/// Why bytes are not a valid star catalogue.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum CatalogueError {
    /// Fewer bytes than the 12-byte header.
    #[error("star catalogue has {0} bytes, shorter than its 12-byte header")]
    MissingHeader(usize),
    /// The file does not start with `LSTR`.
    #[error("star catalogue does not start with the magic bytes \"LSTR\"")]
    BadMagic,
    /// A format version other than 1.
    #[error("star catalogue has format version {0}, only version 1 is supported")]
    UnsupportedVersion(u32),
    /// The length disagrees with the star count of the header.
    #[error("star catalogue has {actual} bytes but its header announces {expected}")]
    WrongLength {
        /// Bytes implied by the header's star count.
        expected: u64,
        /// Bytes present.
        actual: usize,
    },
    /// A record with a non-finite or out-of-range position.
    #[error("star record {0} has an invalid position")]
    InvalidPosition(usize),
}

impl Catalogue {
    /// The Hipparcos stars brighter than Hp 10 embedded in the program,
    /// parsed on first use.
    pub fn embedded() -> &'static Catalogue {
        static CATALOGUE: OnceLock<Catalogue> = OnceLock::new();
        CATALOGUE.get_or_init(|| {
            Catalogue::parse(EMBEDDED)
                .expect("the embedded data/hipparcos_hp10.bin is a valid star catalogue")
        })
    }

    /// A catalogue of the given stars (for skies of one's own, such as a single star).
    pub fn from_stars(stars: Vec<CatalogueStar>) -> Catalogue {
        Catalogue { stars }
    }

    /// Parses a catalogue in the `LSTR` version 1 format.
    pub fn parse(bytes: &[u8]) -> Result<Catalogue, CatalogueError> {
        let stars = records(bytes)?
            .chunks_exact(RECORD_LEN)
            .enumerate()
            .map(|(index, record)| {
                parse_record(record).ok_or(CatalogueError::InvalidPosition(index))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Catalogue { stars })
    }

    /// All stars, sorted by Hipparcos number.
    pub fn stars(&self) -> &[CatalogueStar] {
        &self.stars
    }
}

/// Checks magic, version and total length; returns the bytes of the records.
fn records(bytes: &[u8]) -> Result<&[u8], CatalogueError> {
    let header = bytes
        .get(..HEADER_LEN)
        .ok_or(CatalogueError::MissingHeader(bytes.len()))?;
    if &header[..4] != MAGIC {
        return Err(CatalogueError::BadMagic);
    }
    let version = u32_at(header, 4);
    if version != FORMAT_VERSION {
        return Err(CatalogueError::UnsupportedVersion(version));
    }
    let count = u64::from(u32_at(header, 8));
    let expected = HEADER_LEN as u64 + count * RECORD_LEN as u64;
    if bytes.len() as u64 != expected {
        return Err(CatalogueError::WrongLength {
            expected,
            actual: bytes.len(),
        });
    }
    Ok(&bytes[HEADER_LEN..])
}

/// Decodes one 12-byte record, or `None` if its position is invalid.
fn parse_record(bytes: &[u8]) -> Option<CatalogueStar> {
    let (right_ascension, declination, magnitude, b_v) = record(bytes);
    let valid =
        right_ascension.is_finite() && declination.abs() <= std::f64::consts::FRAC_PI_2 + 1e-6;
    valid.then_some(CatalogueStar {
        right_ascension,
        declination,
        magnitude,
        b_v,
    })
}

/// The little-endian u32 at `offset`.
fn u32_at(bytes: &[u8], offset: usize) -> u32 {
    u32::from_le_bytes(array_at(bytes, offset))
}

#[cfg(test)]
mod tests;
