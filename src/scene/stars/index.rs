//! A spatial index of stars answering "which stars lie within this small
//! cone?", asked once per pixel sample.
//!
//! The sphere is cut into an "igloo" grid: declination bands of equal height
//! (0.5°), each band split into right-ascension cells of equal width, their
//! number proportional to the cosine of the band's central declination, so
//! that cells are roughly square and of roughly equal area. Cells of a band
//! are numbered consecutively and bands follow each other from south to
//! north; stars are stored sorted by cell, so any run of cells within a band
//! is one contiguous slice of stars.

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::ops::Range;

use glam::{DVec3, Vec3};

use super::{Catalogue, CatalogueStar, equatorial_direction, relative_flux, temperature_from_b_v};

/// Number of declination bands, each π / BAND_COUNT (0.5°) high.
const BAND_COUNT: usize = 360;
/// Height of a band in radians.
const BAND_HEIGHT: f64 = PI / BAND_COUNT as f64;
/// Angle (radians) by which cell selection over-reaches, so that rounding
/// of f32 directions never hides a star lying on a cone's rim.
const MARGIN: f64 = 1e-5;

/// A star as the renderer needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IndexedStar {
    /// Unit vector towards the star, in the equatorial frame.
    pub direction: Vec3,
    /// Flux relative to a star of magnitude zero.
    pub flux: f32,
    /// Linear RGB colour of the star's temperature.
    pub colour: Vec3,
}

/// Stars brighter than a magnitude limit, indexed for cone queries.
#[derive(Debug, Clone)]
pub struct StarIndex {
    grid: Grid,
    /// The stars, sorted by cell.
    stars: Vec<IndexedStar>,
    /// The stars of cell `c` are `stars[cell_starts[c]..cell_starts[c + 1]]`.
    cell_starts: Vec<u32>,
}

impl StarIndex {
    /// Indexes the stars of `catalogue` with magnitude below
    /// `magnitude_limit`; `colour_of` maps a temperature in kelvin to the
    /// linear RGB colour stored with each star.
    pub fn build(
        catalogue: &Catalogue,
        magnitude_limit: f32,
        colour_of: impl Fn(f32) -> Vec3,
    ) -> StarIndex {
        let grid = Grid::new();
        let mut placed: Vec<(usize, IndexedStar)> = catalogue
            .stars()
            .iter()
            .filter(|star| star.magnitude < magnitude_limit)
            .map(|star| (grid.cell_of(star), indexed_star(star, &colour_of)))
            .collect();
        placed.sort_by_key(|&(cell, _)| cell);
        let cell_starts = cell_starts(grid.cell_count(), placed.iter().map(|&(cell, _)| cell));
        let stars = placed.into_iter().map(|(_, star)| star).collect();
        StarIndex {
            grid,
            stars,
            cell_starts,
        }
    }

    /// Calls `visit` for every star whose angular distance to `direction` is
    /// at most `radius` (radians), in no particular order.
    ///
    /// `direction` need not be normalised. A zero or non-finite direction,
    /// or a negative or NaN radius, visits nothing; radii beyond π act as π.
    pub fn query(&self, direction: Vec3, radius: f32, mut visit: impl FnMut(&IndexedStar)) {
        let Some(cone) = Cone::new(direction, radius) else {
            return;
        };
        self.candidate_cells(&cone, |cells| {
            for star in &self.stars[self.star_range(cells)] {
                if cone.contains(star.direction) {
                    visit(star);
                }
            }
        });
    }

    /// Number of stars in the index.
    pub fn len(&self) -> usize {
        self.stars.len()
    }

    /// Whether the index holds no star.
    pub fn is_empty(&self) -> bool {
        self.stars.is_empty()
    }

    /// Calls `visit` with runs of cells that together cover `cone`.
    fn candidate_cells(&self, cone: &Cone, mut visit: impl FnMut(Range<usize>)) {
        let first_band = Grid::band_of(cone.declination - cone.reach);
        let last_band = Grid::band_of(cone.declination + cone.reach);
        let half_width = cone.right_ascension_half_width();
        for band in first_band..=last_band {
            match half_width {
                None => visit(self.grid.band_cells(band)),
                Some(width) => self.grid.cells_between(
                    band,
                    cone.right_ascension - width,
                    cone.right_ascension + width,
                    &mut visit,
                ),
            }
        }
    }

    /// The stars of a run of cells.
    fn star_range(&self, cells: Range<usize>) -> Range<usize> {
        self.cell_starts[cells.start] as usize..self.cell_starts[cells.end] as usize
    }
}

/// The renderer's view of a catalogue star.
fn indexed_star(star: &CatalogueStar, colour_of: &impl Fn(f32) -> Vec3) -> IndexedStar {
    IndexedStar {
        direction: equatorial_direction(star.right_ascension, star.declination).as_vec3(),
        flux: relative_flux(star.magnitude),
        colour: colour_of(temperature_from_b_v(star.b_v)),
    }
}

/// CSR offsets of `cell_count` cells, from the cell of every star in
/// storage order (which is sorted by cell).
fn cell_starts(cell_count: usize, cells: impl Iterator<Item = usize>) -> Vec<u32> {
    let mut starts = vec![0_u32; cell_count + 1];
    for cell in cells {
        starts[cell + 1] += 1;
    }
    for cell in 0..cell_count {
        starts[cell + 1] += starts[cell];
    }
    starts
}

/// The igloo grid: which cells make up each band.
#[derive(Debug, Clone)]
struct Grid {
    /// Band `b` holds cells `band_starts[b]..band_starts[b + 1]`.
    band_starts: Vec<u32>,
}

impl Grid {
    /// The grid of BAND_COUNT bands with roughly square cells.
    fn new() -> Grid {
        let mut band_starts = vec![0_u32];
        for band in 0..BAND_COUNT {
            let central_declination = -FRAC_PI_2 + (band as f64 + 0.5) * BAND_HEIGHT;
            let cells = (TAU * central_declination.cos() / BAND_HEIGHT)
                .round()
                .max(1.0) as u32;
            band_starts.push(band_starts[band] + cells);
        }
        Grid { band_starts }
    }

    /// Total number of cells.
    fn cell_count(&self) -> usize {
        self.band_starts[BAND_COUNT] as usize
    }

    /// The band holding `declination`; declinations beyond the poles fall
    /// in the polar bands.
    fn band_of(declination: f64) -> usize {
        let band = ((declination + FRAC_PI_2) / BAND_HEIGHT).floor();
        band.clamp(0.0, (BAND_COUNT - 1) as f64) as usize
    }

    /// All cells of `band`.
    fn band_cells(&self, band: usize) -> Range<usize> {
        self.band_starts[band] as usize..self.band_starts[band + 1] as usize
    }

    /// The cell holding a catalogue star.
    fn cell_of(&self, star: &CatalogueStar) -> usize {
        let band = Grid::band_of(star.declination);
        let cells = self.band_cells(band);
        let column = Grid::column_of(cells.len(), star.right_ascension);
        cells.start + column.rem_euclid(cells.len() as i64) as usize
    }

    /// Column, before wrapping, of `right_ascension` in a band of `cells` cells.
    fn column_of(cells: usize, right_ascension: f64) -> i64 {
        (right_ascension * cells as f64 / TAU).floor() as i64
    }

    /// Calls `visit` with the (at most two) runs of cells of `band` covering
    /// right ascensions `low..=high`, wrapping around 2π.
    fn cells_between(
        &self,
        band: usize,
        low: f64,
        high: f64,
        visit: &mut impl FnMut(Range<usize>),
    ) {
        let cells = self.band_cells(band);
        let count = cells.len();
        let first = Grid::column_of(count, low);
        let span = (Grid::column_of(count, high) - first + 1) as usize;
        if span >= count {
            return visit(cells);
        }
        let start = first.rem_euclid(count as i64) as usize;
        let end = start + span;
        if end <= count {
            visit(cells.start + start..cells.start + end);
        } else {
            visit(cells.start + start..cells.end);
            visit(cells.start..cells.start + end - count);
        }
    }
}

/// A query cone with what cell selection needs to know about it.
#[derive(Debug, Clone, Copy)]
struct Cone {
    /// Unit axis.
    axis: Vec3,
    /// Squared chord length of the radius, (2 sin(r/2))².
    chord_squared: f32,
    /// Right ascension of the axis, radians in (-π, π].
    right_ascension: f64,
    /// Declination of the axis, radians.
    declination: f64,
    /// Radius plus MARGIN, for cell selection.
    reach: f64,
}

impl Cone {
    /// The cone of half-angle `radius` around `direction`, if both are valid.
    fn new(direction: Vec3, radius: f32) -> Option<Cone> {
        let axis = direction.try_normalize()?;
        if radius.is_nan() || radius < 0.0 {
            return None;
        }
        let radius = f64::from(radius).min(PI);
        let exact = DVec3::from(direction);
        Some(Cone {
            axis,
            chord_squared: (2.0 * (radius / 2.0).sin()).powi(2) as f32,
            right_ascension: exact.y.atan2(exact.x),
            declination: exact.z.atan2(exact.x.hypot(exact.y)),
            reach: radius + MARGIN,
        })
    }

    /// Whether the unit vector `direction` lies within the cone.
    ///
    /// For unit vectors |a − b|² = 2 − 2 a·b, so this is the test
    /// a·b ≥ cos r; in this form it keeps its precision in f32 for the
    /// smallest cones, below about 0.02°, where 1 − cos r is less than the
    /// f32 resolution near 1 and a dot-product test would be wrong.
    fn contains(&self, direction: Vec3) -> bool {
        (direction - self.axis).length_squared() <= self.chord_squared
    }

    /// Half-width in right ascension of the cone (with margin), or `None`
    /// when the cone reaches a pole and whole bands must be scanned.
    ///
    /// A cap of radius r around declination δ that does not contain a pole
    /// spans right ascensions within asin(sin r / cos δ) of its centre.
    fn right_ascension_half_width(&self) -> Option<f64> {
        if self.declination.abs() + self.reach >= FRAC_PI_2 {
            return None;
        }
        let sine = self.reach.sin() / self.declination.cos();
        (sine < 1.0).then(|| sine.asin() + MARGIN)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stars within this angle (radians) of a cone's rim are
    /// ambiguous in f32: either answer is right there.
    const RIM_TOLERANCE: f64 = 1e-6;

    /// A tiny deterministic generator (64-bit LCG), uniform in [0, 1).
    struct Random(u64);

    impl Random {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1_u64 << 53) as f64
        }
    }

    /// Colour that encodes the temperature, to check what is stored.
    fn temperature_colour(temperature: f32) -> Vec3 {
        Vec3::new(temperature, 1.0, 2.0)
    }

    fn full_index() -> StarIndex {
        StarIndex::build(Catalogue::embedded(), 10.0, temperature_colour)
    }

    /// A star's identity: the bits of its direction and flux.
    fn key(direction: Vec3, flux: f32) -> [u32; 4] {
        [direction.x, direction.y, direction.z, flux].map(f32::to_bits)
    }

    /// Angle between two vectors, accurate at all angles.
    fn angle(a: DVec3, b: DVec3) -> f64 {
        a.cross(b).length().atan2(a.dot(b))
    }

    fn queried(index: &StarIndex, direction: Vec3, radius: f32) -> Vec<[u32; 4]> {
        let mut found = Vec::new();
        index.query(direction, radius, |star| {
            found.push(key(star.direction, star.flux))
        });
        found.sort_unstable();
        found
    }

    /// Brute force over the catalogue in f64: stars certainly inside the
    /// cone, and the number of stars too close to its rim to call.
    fn brute_force(direction: Vec3, radius: f32, limit: f32) -> (Vec<[u32; 4]>, Vec<[u32; 4]>) {
        let axis = DVec3::from(direction).normalize();
        let mut inside = Vec::new();
        let mut on_rim = Vec::new();
        for star in Catalogue::embedded()
            .stars()
            .iter()
            .filter(|star| star.magnitude < limit)
        {
            let exact = equatorial_direction(star.right_ascension, star.declination);
            let star_key = key(exact.as_vec3(), relative_flux(star.magnitude));
            let distance = angle(axis, exact) - f64::from(radius);
            if distance.abs() <= RIM_TOLERANCE {
                on_rim.push(star_key);
            } else if distance < 0.0 {
                inside.push(star_key);
            }
        }
        inside.sort_unstable();
        (inside, on_rim)
    }

    /// Asserts that a query finds the brute-force stars; returns their number.
    fn assert_matches_brute_force(
        index: &StarIndex,
        direction: Vec3,
        radius: f32,
        limit: f32,
    ) -> usize {
        let (inside, on_rim) = brute_force(direction, radius, limit);
        let found: Vec<_> = queried(index, direction, radius)
            .into_iter()
            .filter(|star| !on_rim.contains(star))
            .collect();
        assert_eq!(found, inside, "direction {direction}, radius {radius}");
        inside.len()
    }

    fn direction_of(right_ascension_degrees: f64, declination_degrees: f64) -> Vec3 {
        equatorial_direction(
            right_ascension_degrees.to_radians(),
            declination_degrees.to_radians(),
        )
        .as_vec3()
    }

    /// Directions and radii: random, and at the poles and around RA 0.
    fn test_cones() -> Vec<(Vec3, f32)> {
        let mut random = Random(0x5eed);
        let mut cones = Vec::new();
        for _ in 0..300 {
            let z = 2.0 * random.next() - 1.0;
            let right_ascension = TAU * random.next();
            let radius = 0.001 + 0.059 * random.next();
            let direction = equatorial_direction(right_ascension, z.asin());
            cones.push((direction.as_vec3(), radius as f32));
        }
        for radius in [0.001, 0.003, 0.02, 0.06] {
            for declination in [-90.0, -89.9, -89.0, 0.0, 45.0, 89.0, 89.9, 90.0] {
                for right_ascension in [0.0, 0.01, 0.5, 359.5, 359.99, 180.0] {
                    cones.push((direction_of(right_ascension, declination), radius));
                }
            }
            cones.push((Vec3::Z, radius));
            cones.push((Vec3::NEG_Z, radius));
        }
        cones
    }

    #[test]
    fn queries_match_brute_force() {
        let index = full_index();
        let found: usize = test_cones()
            .into_iter()
            .map(|(direction, radius)| assert_matches_brute_force(&index, direction, radius, 10.0))
            .sum();
        // Not a vacuous comparison: about 8,500 stars per steradian.
        assert!(found > 1000, "{found}");
    }

    #[test]
    fn queries_around_bright_stars_match_brute_force() {
        let index = StarIndex::build(Catalogue::embedded(), 6.0, temperature_colour);
        assert_eq!(
            index.len(),
            Catalogue::embedded()
                .stars()
                .iter()
                .filter(|star| star.magnitude < 6.0)
                .count()
        );
        for (direction, radius) in test_cones().into_iter().step_by(7) {
            assert_matches_brute_force(&index, direction, radius * 10.0, 6.0);
        }
        assert_matches_brute_force(&index, direction_of(10.0, 20.0), 1.5, 6.0);
    }

    #[test]
    fn index_keeps_stars_below_the_limit() {
        let catalogue = Catalogue::embedded();
        assert_eq!(full_index().len(), catalogue.stars().len());
        assert!(StarIndex::build(catalogue, -2.0, temperature_colour).is_empty());
        assert!(!full_index().is_empty());
    }

    #[test]
    fn sirius_is_stored_with_its_flux_and_colour() {
        let sirius = Catalogue::embedded()
            .stars()
            .iter()
            .min_by(|a, b| a.magnitude.total_cmp(&b.magnitude))
            .unwrap();
        let direction = equatorial_direction(sirius.right_ascension, sirius.declination).as_vec3();
        let mut found = Vec::new();
        full_index().query(direction, 1e-4, |star| found.push(*star));
        assert_eq!(found.len(), 1);
        assert!(
            (found[0].flux - 10f32.powf(0.4 * 1.088)).abs() < 1e-4,
            "{}",
            found[0].flux
        );
        assert_eq!(
            found[0].colour,
            temperature_colour(temperature_from_b_v(0.009))
        );
        assert!((found[0].direction.length() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn degenerate_queries_visit_nothing_or_behave() {
        let index = full_index();
        let direction = direction_of(101.287, -16.716);
        for (direction, radius) in [
            (direction, -0.01),
            (direction, f32::NAN),
            (Vec3::ZERO, 0.01),
            (Vec3::NAN, 0.01),
        ] {
            index.query(direction, radius, |_| {
                panic!("visited a star for {direction} {radius}")
            });
        }
        assert_eq!(
            queried(&index, direction * 3.0, 0.02),
            queried(&index, direction, 0.02)
        );
        let mut count = 0;
        index.query(Vec3::X, 4.0, |_| count += 1);
        assert_eq!(count, index.len());
    }

    #[test]
    fn tiny_queries_touch_few_cells_and_stars() {
        let index = full_index();
        let radius = 0.05_f32.to_radians();
        let mut random = Random(7);
        let (mut cells, mut stars, queries) = (0, 0, 10_000);
        for _ in 0..queries {
            let direction =
                equatorial_direction(TAU * random.next(), (2.0 * random.next() - 1.0).asin());
            let cone = Cone::new(direction.as_vec3(), radius).unwrap();
            index.candidate_cells(&cone, |run| {
                cells += run.len();
                stars += index.star_range(run).len();
            });
        }
        let (cells, stars) = (cells as f64 / queries as f64, stars as f64 / queries as f64);
        println!("0.05° query: {cells:.2} cells, {stars:.2} candidate stars on average");
        assert!(cells < 6.0 && stars < 6.0, "{cells} cells, {stars} stars");
    }
}
