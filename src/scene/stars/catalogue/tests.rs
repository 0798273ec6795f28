//! Unit tests of `scene::stars::catalogue`.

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
fn encode(magic: &[u8; 4], version: u32, count: u32, records: &[(f32, f32, i16, i16)]) -> Vec<u8> {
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
