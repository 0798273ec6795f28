//! Unit tests of `scene::stars::index`.

use std::f64::consts::TAU;

use glam::DVec3;

use super::*;
use crate::scene::stars::{CatalogueStar, equatorial_direction};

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

#[test]
fn the_chord_series_matches_the_sine_on_both_sides_of_its_switch() {
    for radius in [1e-6, 1e-3, 0.05, 0.0999, 0.1, 0.5, 3.0] {
        let exact = (2.0 * (radius / 2.0_f64).sin()).powi(2);
        let relative = (chord_squared(radius) - exact).abs() / exact;
        assert!(relative < 1e-14, "{radius}: {relative}");
    }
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
        found.push(key(star.direction, star.flux));
    });
    found.sort_unstable();
    found
}

/// Each catalogue star's direction in f64, its key and its magnitude, computed once.
fn exact_stars() -> &'static [(DVec3, [u32; 4], f32)] {
    static STARS: std::sync::OnceLock<Vec<(DVec3, [u32; 4], f32)>> = std::sync::OnceLock::new();
    STARS.get_or_init(|| {
        Catalogue::embedded()
            .stars()
            .iter()
            .map(|star| {
                let exact = equatorial_direction(star.right_ascension, star.declination);
                let star_key = key(exact.as_vec3(), relative_flux(star.magnitude));
                (exact, star_key, star.magnitude)
            })
            .collect()
    })
}

/// Brute force over the catalogue in f64: stars certainly inside the
/// cone, and the number of stars too close to its rim to call.
fn brute_force(direction: Vec3, radius: f32, limit: f32) -> (Vec<[u32; 4]>, Vec<[u32; 4]>) {
    let axis = DVec3::from(direction).normalize();
    // Stars more than twice the rim's tolerance beyond the radius are outside: their dot
    // product with the axis tells, without the angle.
    let beyond = (f64::from(radius) + 2.0 * RIM_TOLERANCE).min(PI).cos();
    let mut inside = Vec::new();
    let mut on_rim = Vec::new();
    for &(exact, star_key, magnitude) in exact_stars() {
        if magnitude >= limit || axis.dot(exact) < beyond {
            continue;
        }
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

/// Queries just inside the reach of the near lists are answered from one
/// cell's list, those just beyond it cell by cell: both must find the same.
#[test]
fn queries_on_both_sides_of_the_near_reach_match_brute_force() {
    let index = full_index();
    let mut random = Random(0xace);
    for _ in 0..100 {
        let z = 2.0 * random.next() - 1.0;
        let direction = equatorial_direction(TAU * random.next(), z.asin()).as_vec3();
        for radius in [NEAR_REACH - 2.0 * MARGIN, NEAR_REACH - MARGIN, NEAR_REACH] {
            assert_matches_brute_force(&index, direction, radius, 10.0);
        }
    }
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
fn queries_at_cube_faces_edges_and_corners_match_brute_force() {
    let index = full_index();
    let steps = [-1.0, 0.0, 1.0];
    for x in steps {
        for y in steps {
            for z in steps {
                let direction = Vec3::new(x, y, z);
                if direction == Vec3::ZERO {
                    continue;
                }
                for radius in [0.001, 0.02, 0.3] {
                    assert_matches_brute_force(&index, direction, radius, 10.0);
                }
            }
        }
    }
}

#[test]
fn empty_index_visits_nothing() {
    let index = StarIndex::build(Catalogue::embedded(), -2.0, temperature_colour);
    index.query(Vec3::X, 4.0, |star| panic!("visited {star:?}"));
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
    let (mut cells, mut stars, mut near, queries) = (0, 0, 0, 10_000);
    for _ in 0..queries {
        let direction =
            equatorial_direction(TAU * random.next(), (2.0 * random.next() - 1.0).asin());
        let cone = Cone::new(direction.as_vec3(), radius).unwrap();
        let (low, high) = grid_box(cone.axis, cone.reach);
        cells += (0..3)
            .map(|axis| high[axis] - low[axis] + 1)
            .product::<usize>();
        index.runs(&cone, |run| stars += run.len());
        let (block, cell) = block_and_cell(grid_coordinates(cone.axis));
        near += index.near_lists(block).cells(cell..cell + 1).len();
    }
    let per_query = |n: usize| n as f64 / queries as f64;
    let (cells, stars, near) = (per_query(cells), per_query(stars), per_query(near));
    println!(
        "0.05° query: {cells:.2} cells, {stars:.2} candidate stars by cells, {near:.2} by near list"
    );
    assert!(cells < 6.0 && stars < 6.0, "{cells} cells, {stars} stars");
    assert!(near < 30.0, "{near} stars in the near list");
}

#[test]
fn the_embedded_table_is_the_table_of_the_embedded_catalogue() {
    let stars: Vec<table::Star> = Catalogue::embedded()
        .stars()
        .iter()
        .map(|star| {
            (
                star.right_ascension,
                star.declination,
                star.magnitude,
                star.b_v,
            )
        })
        .collect();
    assert!(EMBEDDED_TABLE == table::encode(&stars).as_slice());
    let table = StarIndex::embedded(10.0, temperature_colour).table;
    assert!(matches!(table, Cow::Borrowed(_)));
}

/// The star of a catalogue as an index stores it, computed directly.
fn expected_star(star: &CatalogueStar) -> IndexedStar {
    let temperature = temperature_from_b_v(star.b_v);
    IndexedStar {
        direction: equatorial_direction(star.right_ascension, star.declination).as_vec3(),
        flux: relative_flux(star.magnitude),
        colour: temperature_colour(temperature),
        ln_temperature: temperature.ln(),
    }
}

/// Each block's lists, built when first queried, are those of the whole grid filed at
/// once: every star under its cell, sorted by cell (x-major over the grid) and then in
/// the catalogue's order, and every star again under each cell whose box widened by the
/// near reach holds it, in that same order; so queries visit the same stars in the same
/// order whichever blocks were built before.
#[test]
fn lists_built_block_by_block_are_those_of_the_whole_grid() {
    use std::collections::HashMap;
    let limit = 8.0;
    let index = StarIndex::embedded(limit, temperature_colour);
    let mut filed: Vec<(usize, IndexedStar)> = Catalogue::embedded()
        .stars()
        .iter()
        .filter(|star| star.magnitude < limit)
        .map(|star| {
            let star = expected_star(star);
            (cell_number(grid_coordinates(star.direction)), star)
        })
        .collect();
    filed.sort_by_key(|&(cell, _)| cell);
    let (mut home, mut near) = (HashMap::new(), HashMap::new());
    for &(cell, star) in &filed {
        home.entry(cell).or_insert_with(Vec::new).push(star);
        let (low, high) = near_box(star.direction);
        for x in low[0]..=high[0] {
            for y in low[1]..=high[1] {
                for z in low[2]..=high[2] {
                    near.entry(cell_number([x, y, z]))
                        .or_insert_with(Vec::new)
                        .push(star);
                }
            }
        }
    }
    let none = Vec::new();
    for block in 0..BLOCK_COUNT {
        let [x0, y0, z0] = block_origin(block);
        let (home_lists, near_lists) = (index.home_lists(block), index.near_lists(block));
        let (width, depth) = (BLOCK_WIDTH, CELLS_PER_AXIS);
        for (x, y, z) in
            (0..BLOCK_CELLS).map(|c| (c / (width * depth), c / depth % width, c % depth))
        {
            let [x, y, z] = [x0 + x, y0 + y, z0 + z];
            let (_, cell) = block_and_cell([x, y, z]);
            let global = cell_number([x, y, z]);
            let expected = |lists: &HashMap<usize, Vec<IndexedStar>>| {
                lists.get(&global).unwrap_or(&none).clone()
            };
            assert_eq!(
                home_lists.cells(cell..cell + 1),
                expected(&home),
                "{x} {y} {z}"
            );
            assert_eq!(
                near_lists.cells(cell..cell + 1),
                expected(&near),
                "{x} {y} {z}"
            );
        }
    }
    assert_eq!(index.len(), filed.len());
}
