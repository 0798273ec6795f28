//! A spatial index of stars answering "which stars lie within this small
//! cone?", asked once per pixel sample.
//!
//! Stars are unit vectors, so they lie in the cube [-1, 1]³, which is cut
//! into a uniform grid of cubic cells; each star is filed under the cell
//! holding its point. A cone of angular radius r around the unit axis a
//! holds exactly the stars s with |s − a| ≤ 2 sin(r/2) ≤ r, all of which lie
//! in the axis-aligned box [a − r, a + r]: a query tests the stars of the
//! cells overlapping that box, found without trigonometry by scaling and
//! truncating its corners.
//!
//! Cells are numbered x-major (then y, then z) and stars are stored sorted
//! by cell, with offsets over all cells, so the cells of the box sharing x
//! and y, a run along z, are one contiguous slice of stars. Only cells near
//! the sphere hold stars; each other cell costs one offset.
//!
//! The renderer's queries are tiny (a pixel's footprint on the sky), so every
//! cell also lists, in a second copy of the stars, those within
//! [`NEAR_REACH`] of its box: a query whose box reaches no further is
//! answered from the one cell holding its axis, a single slice, without
//! waiting for its radius to choose cells or looping over runs of them.

use std::f64::consts::PI;
use std::ops::Range;

use glam::Vec3;

use super::{Catalogue, CatalogueStar, equatorial_direction, relative_flux, temperature_from_b_v};

/// Cells along each axis of the grid, each 1/48 wide: a cone of radius
/// 0.05° has a few candidate stars in the near list of its cell, or in
/// the one to four runs of cells it meets (see the
/// `tiny_queries_touch_few_cells_and_stars` test), and each of the two
/// offset arrays (cells, near lists) takes 3.5 MB.
const CELLS_PER_AXIS: usize = 96;
/// Total number of cells.
const CELL_COUNT: usize = CELLS_PER_AXIS * CELLS_PER_AXIS * CELLS_PER_AXIS;
/// Cells per unit of length.
const CELLS_PER_UNIT: f32 = CELLS_PER_AXIS as f32 / 2.0;
/// Grid coordinate of the last cell along an axis.
const LAST_CELL: f32 = (CELLS_PER_AXIS - 1) as f32;
/// Half-width of the box beyond which a query is answered cell by cell
/// rather than from the lists of nearby stars (about 0.6°). A renderer's
/// query reaches about 2.1 pixels: at 1080p with a 60° field, 0.0023; at
/// 640×360 with 70°, 0.008 where the sky is not magnified, so that next to
/// the shadow such small renders often take the cell-by-cell path.
const NEAR_REACH: f32 = 0.01;
/// Length by which a query's box exceeds the radius, so that f32 rounding
/// of the box and of the chord test never hides a star on a cone's rim.
const MARGIN: f32 = 1e-5;

/// A star as the renderer needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IndexedStar {
    /// Unit vector towards the star, in the equatorial frame.
    pub direction: Vec3,
    /// Flux relative to a star of magnitude zero.
    pub flux: f32,
    /// Linear RGB colour of the star's temperature, as the index's builder chose it. A
    /// shifted sky shows the blackbody colour of the shifted temperature instead
    /// ([`crate::scene::sky::Sky::radiance`]), so for a sky that may be shifted this should
    /// be the blackbody colour too (as the format's star sky has it).
    pub colour: Vec3,
    /// ln of the star's effective temperature in kelvin (from its B−V), which a shift of
    /// its light adds ln g to.
    pub ln_temperature: f32,
}

/// Stars brighter than a magnitude limit, indexed for cone queries.
#[derive(Debug, Clone)]
pub struct StarIndex {
    /// The stars, sorted by cell.
    stars: Vec<IndexedStar>,
    /// The stars of cell `c` are `stars[cell_starts[c]..cell_starts[c + 1]]`.
    cell_starts: Vec<u32>,
    /// The stars within [`NEAR_REACH`] of each cell's box, cell by cell.
    near_stars: Vec<IndexedStar>,
    /// The stars near cell `c` are `near_stars[near_starts[c]..near_starts[c + 1]]`.
    near_starts: Vec<u32>,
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
        let stars: Vec<IndexedStar> = catalogue
            .stars()
            .iter()
            .filter(|star| star.magnitude < magnitude_limit)
            .map(|star| indexed_star(star, &colour_of))
            .collect();
        let filed: Vec<(usize, IndexedStar)> = stars
            .iter()
            .map(|&star| (cell_of(star.direction), star))
            .collect();
        let (stars, cell_starts) = sorted_by_cell(&filed);
        let near: Vec<(usize, IndexedStar)> = stars
            .iter()
            .flat_map(|&star| near_cells(star.direction).map(move |cell| (cell, star)))
            .collect();
        let (near_stars, near_starts) = sorted_by_cell(&near);
        StarIndex {
            stars,
            cell_starts,
            near_stars,
            near_starts,
        }
    }

    /// Calls `visit` for every star whose angular distance to `direction` is
    /// at most `radius` (radians), in no particular order.
    ///
    /// `direction` need not be normalised. A zero or non-finite direction,
    /// or a negative or NaN radius, visits nothing; radii beyond π act as π.
    #[inline]
    pub fn query(&self, direction: Vec3, radius: f32, visit: impl FnMut(&IndexedStar)) {
        if let Some(cone) = Cone::new(direction, radius) {
            self.search(&cone, visit);
        }
    }

    /// Calls `visit` for every star within `cone`.
    ///
    /// Kept out of line: inlined into the renderer's star shading, it changed
    /// how the compiler vectorised that code, whose unused SIMD lanes then
    /// produced subnormal numbers and tripled its cost.
    #[inline(never)]
    fn search(&self, cone: &Cone, mut visit: impl FnMut(&IndexedStar)) {
        if cone.reach <= NEAR_REACH {
            let cell = cell_of(cone.axis);
            let near = self.near_starts[cell] as usize..self.near_starts[cell + 1] as usize;
            for star in &self.near_stars[near] {
                if cone.contains(star.direction) {
                    visit(star);
                }
            }
            return;
        }
        cone.cell_runs(|cells| {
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

    /// The stars of a run of consecutive cells.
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
        ln_temperature: temperature_from_b_v(star.b_v).ln(),
    }
}

/// The stars of `filed` (each with the cell it is filed under) sorted by
/// cell, keeping their order within a cell, and the CSR offsets of all cells,
/// by counting sort.
fn sorted_by_cell(filed: &[(usize, IndexedStar)]) -> (Vec<IndexedStar>, Vec<u32>) {
    let mut starts = vec![0_u32; CELL_COUNT + 1];
    for &(cell, _) in filed {
        starts[cell] += 1;
    }
    // Running sums: `starts[c]` becomes the end of cell `c`.
    let mut end = 0;
    for start in &mut starts {
        end += *start;
        *start = end;
    }
    // Filling each cell backwards from its end moves `starts[c]` to its
    // start; every slot of the copy is overwritten.
    let mut sorted: Vec<IndexedStar> = filed.iter().map(|&(_, star)| star).collect();
    for &(cell, star) in filed.iter().rev() {
        starts[cell] -= 1;
        sorted[starts[cell] as usize] = star;
    }
    (sorted, starts)
}

/// The cells whose boxes widened by [`NEAR_REACH`] hold `point`: those of
/// the points within that reach of it, axis by axis (widened by [`MARGIN`]
/// against rounding). Grid coordinates are monotonic, so a query axis within
/// the reach of a star lies in one of these cells.
fn near_cells(point: Vec3) -> impl Iterator<Item = usize> {
    let ([low_x, low_y, low_z], [high_x, high_y, high_z]) = grid_box(point, NEAR_REACH + MARGIN);
    (low_x..=high_x).flat_map(move |x| {
        (low_y..=high_y).flat_map(move |y| (low_z..=high_z).map(move |z| cell_number([x, y, z])))
    })
}

/// The number of the cell holding `point`.
fn cell_of(point: Vec3) -> usize {
    cell_number(grid_coordinates(point))
}

/// The number of the cell at grid coordinates `[x, y, z]`, x-major.
fn cell_number([x, y, z]: [usize; 3]) -> usize {
    (x * CELLS_PER_AXIS + y) * CELLS_PER_AXIS + z
}

/// Grid coordinates of the cell holding `point`; points outside the cube
/// fall in its boundary cells.
///
/// Every step rounds monotonically, so a point lying between two others
/// never falls outside the cells between theirs.
#[inline]
fn grid_coordinates(point: Vec3) -> [usize; 3] {
    let scaled = ((point + 1.0) * CELLS_PER_UNIT).clamp(Vec3::ZERO, Vec3::splat(LAST_CELL));
    // Truncating the clamped, non-negative value is a floor; going through
    // u32 is cheaper than a saturating conversion to usize.
    scaled.to_array().map(|t| t as u32 as usize)
}

/// (2 sin(r/2))², the squared chord of an arc of `radius` radians: by its Taylor series
/// r² - r⁴/12 + r⁶/360 - r⁸/20160 for the small cones of per-sample queries (the next term,
/// below 3e-17 for r < 0.1, is far under f32 resolution), else by the sine.
fn chord_squared(radius: f64) -> f64 {
    if radius < 0.1 {
        let r2 = radius * radius;
        r2 * (1.0 - r2 * (1.0 / 12.0 - r2 * (1.0 / 360.0 - r2 * (1.0 / 20160.0))))
    } else {
        (2.0 * (radius / 2.0).sin()).powi(2)
    }
}

/// Grid coordinates of the lowest and the highest cell of the box of
/// half-width `reach` around `centre`.
fn grid_box(centre: Vec3, reach: f32) -> ([usize; 3], [usize; 3]) {
    (
        grid_coordinates(centre - reach),
        grid_coordinates(centre + reach),
    )
}

/// A query cone with what cell selection needs to know about it.
#[derive(Debug, Clone, Copy)]
struct Cone {
    /// Unit axis.
    axis: Vec3,
    /// Squared chord length of the radius, (2 sin(r/2))².
    chord_squared: f32,
    /// Half-width of the box around the axis holding the cone: the radius,
    /// which is at least the chord, plus MARGIN.
    reach: f32,
}

impl Cone {
    /// The cone of half-angle `radius` around `direction`, if both are valid.
    #[inline]
    fn new(direction: Vec3, radius: f32) -> Option<Cone> {
        let axis = direction.try_normalize()?;
        if radius.is_nan() || radius < 0.0 {
            return None;
        }
        let radius = f64::from(radius).min(PI);
        Some(Cone {
            axis,
            chord_squared: chord_squared(radius) as f32,
            reach: radius as f32 + MARGIN,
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

    /// Calls `visit` with runs of consecutive cells, each along z, that
    /// together cover the box around the cone.
    fn cell_runs(&self, mut visit: impl FnMut(Range<usize>)) {
        let ([low_x, low_y, low_z], [high_x, high_y, high_z]) = grid_box(self.axis, self.reach);
        for x in low_x..=high_x {
            for y in low_y..=high_y {
                let column = cell_number([x, y, 0]);
                visit(column + low_z..column + high_z + 1);
            }
        }
    }
}

#[cfg(test)]
mod tests;
