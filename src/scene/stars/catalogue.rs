//! The embedded star catalogue: every Hipparcos 2 star (ESA, I/311,
//! van Leeuwen 2007) brighter than Hp 10, derived by
//! `tools/make_star_catalogue.py`, whose docstring documents the format.

use std::sync::OnceLock;

use thiserror::Error;

/// The derived catalogue file, embedded at build time.
const EMBEDDED: &[u8] = include_bytes!("../../../data/hipparcos_hp10.bin");

/// The file's first four bytes.
const MAGIC: &[u8; 4] = b"LSTR";
/// The only format version understood.
const FORMAT_VERSION: u32 = 1;
/// Bytes of the header: magic, version, star count.
const HEADER_LEN: usize = 12;
/// Bytes of one star record: f32 RA, f32 Dec, i16 Hp·1000, i16 (B-V)·1000.
const RECORD_LEN: usize = 12;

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
fn parse_record(record: &[u8]) -> Option<CatalogueStar> {
    let right_ascension = f64::from(f32::from_le_bytes(array_at(record, 0)));
    let declination = f64::from(f32::from_le_bytes(array_at(record, 4)));
    let valid =
        right_ascension.is_finite() && declination.abs() <= std::f64::consts::FRAC_PI_2 + 1e-6;
    valid.then(|| CatalogueStar {
        right_ascension,
        declination,
        magnitude: millis(array_at(record, 8)),
        b_v: millis(array_at(record, 10)),
    })
}

/// A value stored as a little-endian i16 count of thousandths.
fn millis(bytes: [u8; 2]) -> f32 {
    f32::from(i16::from_le_bytes(bytes)) / 1000.0
}

/// The little-endian u32 at `offset`.
fn u32_at(bytes: &[u8], offset: usize) -> u32 {
    u32::from_le_bytes(array_at(bytes, offset))
}

/// The `N` bytes at `offset`; callers pass slices whose length is checked.
fn array_at<const N: usize>(bytes: &[u8], offset: usize) -> [u8; N] {
    let mut array = [0; N];
    array.copy_from_slice(&bytes[offset..offset + N]);
    array
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A star's catalogue position in degrees, and its magnitude.
    fn degrees(star: &CatalogueStar) -> (f64, f64, f32) {
        (
            star.right_ascension.to_degrees(),
            star.declination.to_degrees(),
            star.magnitude,
        )
    }

    /// Stars sorted from brightest to faintest.
    fn by_brightness() -> Vec<CatalogueStar> {
        let mut stars = Catalogue::embedded().stars().to_vec();
        stars.sort_by(|a, b| a.magnitude.total_cmp(&b.magnitude));
        stars
    }

    /// Catalogue bytes with the given header fields and records.
    fn encode(
        magic: &[u8; 4],
        version: u32,
        count: u32,
        records: &[(f32, f32, i16, i16)],
    ) -> Vec<u8> {
        let mut bytes = Vec::new();
        bytes.extend_from_slice(magic);
        bytes.extend_from_slice(&version.to_le_bytes());
        bytes.extend_from_slice(&count.to_le_bytes());
        for &(ra, dec, magnitude, b_v) in records {
            bytes.extend_from_slice(&ra.to_le_bytes());
            bytes.extend_from_slice(&dec.to_le_bytes());
            bytes.extend_from_slice(&magnitude.to_le_bytes());
            bytes.extend_from_slice(&b_v.to_le_bytes());
        }
        bytes
    }

    const TWO_STARS: [(f32, f32, i16, i16); 2] = [(1.5, -0.25, -1088, 9), (6.0, 1.0, 9999, -400)];

    #[test]
    fn embedded_catalogue_holds_the_stars_brighter_than_hp_10() {
        let stars = Catalogue::embedded().stars();
        assert!(
            (100_000..=110_000).contains(&stars.len()),
            "{}",
            stars.len()
        );
        assert!(stars.iter().all(|star| star.magnitude < 10.0));
        assert!(
            stars
                .iter()
                .all(|star| (0.0..std::f64::consts::TAU).contains(&star.right_ascension))
        );
    }

    #[test]
    fn sirius_is_the_brightest_star() {
        let (ra, dec, magnitude) = degrees(&by_brightness()[0]);
        assert!((ra - 101.287).abs() < 0.01, "RA {ra}");
        assert!((dec + 16.716).abs() < 0.01, "Dec {dec}");
        assert!((magnitude + 1.088).abs() < 0.002, "Hp {magnitude}");
    }

    #[test]
    fn canopus_is_the_second_brightest_star() {
        let (ra, dec, _) = degrees(&by_brightness()[1]);
        assert!((ra - 95.988).abs() < 0.01, "RA {ra}");
        assert!((dec + 52.696).abs() < 0.01, "Dec {dec}");
    }

    #[test]
    fn vega_is_at_its_place() {
        let vega = Catalogue::embedded()
            .stars()
            .iter()
            .map(degrees)
            .find(|&(ra, dec, _)| (ra - 279.235).abs() < 0.01 && (dec - 38.784).abs() < 0.01);
        let (_, _, magnitude) = vega.expect("a star at Vega's position");
        assert!((magnitude - 0.09).abs() < 0.01, "Hp {magnitude}");
    }

    #[test]
    fn parse_decodes_records() {
        let catalogue = Catalogue::parse(&encode(MAGIC, 1, 2, &TWO_STARS)).unwrap();
        let expected = CatalogueStar {
            right_ascension: 1.5,
            declination: -0.25,
            magnitude: -1.088,
            b_v: 0.009,
        };
        assert_eq!(catalogue.stars()[0], expected);
        assert_eq!(catalogue.stars()[1].magnitude, 9.999);
        assert_eq!(catalogue.stars()[1].b_v, -0.4);
        assert!(
            Catalogue::parse(&encode(MAGIC, 1, 0, &[]))
                .unwrap()
                .stars()
                .is_empty()
        );
    }

    #[test]
    fn parse_rejects_truncated_data() {
        let bytes = encode(MAGIC, 1, 2, &TWO_STARS);
        for length in [0, 3, 11] {
            assert_eq!(
                Catalogue::parse(&bytes[..length]).unwrap_err(),
                CatalogueError::MissingHeader(length)
            );
        }
        for length in [12, 23, 24, 35] {
            let error = Catalogue::parse(&bytes[..length]).unwrap_err();
            assert_eq!(
                error,
                CatalogueError::WrongLength {
                    expected: 36,
                    actual: length
                }
            );
        }
        let truncated_embedded = &EMBEDDED[..EMBEDDED.len() - 1];
        assert!(matches!(
            Catalogue::parse(truncated_embedded),
            Err(CatalogueError::WrongLength { .. })
        ));
    }

    #[test]
    fn parse_rejects_trailing_bytes_and_huge_counts() {
        let mut bytes = encode(MAGIC, 1, 2, &TWO_STARS);
        bytes.push(0);
        assert!(matches!(
            Catalogue::parse(&bytes),
            Err(CatalogueError::WrongLength { .. })
        ));
        let huge = encode(MAGIC, 1, u32::MAX, &TWO_STARS);
        assert!(matches!(
            Catalogue::parse(&huge),
            Err(CatalogueError::WrongLength { .. })
        ));
    }

    #[test]
    fn parse_rejects_wrong_magic_and_version() {
        let bad_magic = encode(b"LSTX", 1, 2, &TWO_STARS);
        assert_eq!(
            Catalogue::parse(&bad_magic).unwrap_err(),
            CatalogueError::BadMagic
        );
        let mut embedded = EMBEDDED.to_vec();
        embedded[0] = b'l';
        assert_eq!(
            Catalogue::parse(&embedded).unwrap_err(),
            CatalogueError::BadMagic
        );
        let bad_version = encode(MAGIC, 2, 2, &TWO_STARS);
        assert_eq!(
            Catalogue::parse(&bad_version).unwrap_err(),
            CatalogueError::UnsupportedVersion(2)
        );
    }

    #[test]
    fn parse_rejects_invalid_positions() {
        for (ra, dec) in [
            (f32::NAN, 0.0),
            (0.0, f32::NAN),
            (f32::INFINITY, 0.0),
            (0.0, 2.0),
        ] {
            let bytes = encode(MAGIC, 1, 2, &[TWO_STARS[0], (ra, dec, 0, 0)]);
            assert_eq!(
                Catalogue::parse(&bytes).unwrap_err(),
                CatalogueError::InvalidPosition(1)
            );
        }
    }
}
