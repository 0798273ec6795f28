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
//! The cells are grouped in blocks, columns of 8 × 8 cells along the whole
//! grid in z, and a block's lists are built when a query first needs them,
//! from the block's part of the star table ([`super::table`]), which holds
//! every star's direction already sorted by block and cell: a render builds
//! only the blocks its rays see, in parallel on the threads that trace them.
//! Within a block, cells are numbered x-major (then y, then z) and stars are
//! stored sorted by cell, with offsets over its cells, so the cells of the
//! box sharing x and y, a run along z, are one contiguous slice of stars.
//!
//! The renderer's queries are tiny (a pixel's footprint on the sky), so every
//! cell also lists, in a second copy of the stars, those within
//! [`NEAR_REACH`] of its box: a query whose box reaches no further is
//! answered from the one cell holding its axis, a single slice, without
//! waiting for its radius to choose cells or looping over runs of them.

use std::borrow::Cow;
use std::f64::consts::PI;
use std::fmt;
use std::ops::Range;
use std::sync::{Arc, OnceLock};

use glam::Vec3;

use super::table::{
    self, BLOCK_CELLS, BLOCK_COUNT, BLOCK_WIDTH, BLOCKS_PER_AXIS, CELLS_PER_AXIS, ENTRY_LEN,
    HEADER_LEN, array_at, block_and_cell,
};
use super::{Catalogue, relative_flux, temperature_from_b_v};

/// The star table of the embedded catalogue, made by the build script.
const EMBEDDED_TABLE: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/star_table.bin"));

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

/// The colour of a temperature in kelvin, as an index stores it with each star.
type ColourOf = Arc<dyn Fn(f32) -> Vec3 + Send + Sync>;

/// Stars brighter than a magnitude limit, indexed for cone queries.
#[derive(Clone)]
pub struct StarIndex {
    /// The star table ([`super::table`]) of all the catalogue's stars.
    table: Cow<'static, [u8]>,
    /// Stars of this magnitude or fainter are left out.
    magnitude_limit: f32,
    /// The colour stored with a star of a temperature.
    colour_of: ColourOf,
    /// Each block's lists, built on first use.
    blocks: Box<[Block]>,
}

/// A block's lists of stars: those in each cell, and those near each cell.
#[derive(Clone, Default)]
struct Block {
    home: OnceLock<CellLists>,
    near: OnceLock<CellLists>,
}

/// Stars listed cell by cell for the cells of a block.
#[derive(Clone)]
struct CellLists {
    /// The stars, sorted by cell.
    stars: Vec<IndexedStar>,
    /// The stars of cell `c` are `stars[starts[c]..starts[c + 1]]`.
    starts: Vec<u32>,
}

/// A star of the table.
#[derive(Clone, Copy)]
struct Entry {
    /// Its place in the table.
    position: usize,
    /// Unit vector towards it.
    direction: Vec3,
    /// Its magnitude.
    magnitude: f32,
    /// Its colour index B−V.
    b_v: f32,
    /// The grid coordinates of its cell.
    cell: [usize; 3],
}

impl fmt::Debug for StarIndex {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("StarIndex")
            .field("magnitude_limit", &self.magnitude_limit)
            .field("stars", &self.len())
            .finish_non_exhaustive()
    }
}

impl StarIndex {
    /// Indexes the stars of `catalogue` with magnitude below
    /// `magnitude_limit`; `colour_of` maps a temperature in kelvin to the
    /// linear RGB colour stored with each star.
    pub fn build(
        catalogue: &Catalogue,
        magnitude_limit: f32,
        colour_of: impl Fn(f32) -> Vec3 + Send + Sync + 'static,
    ) -> StarIndex {
        let stars: Vec<table::Star> = catalogue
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
        StarIndex::of_table(
            Cow::Owned(table::encode(&stars)),
            magnitude_limit,
            colour_of,
        )
    }

    /// [`StarIndex::build`] of the embedded catalogue ([`Catalogue::embedded`]), from its
    /// star table made at build time: nothing is computed before a query needs it.
    pub fn embedded(
        magnitude_limit: f32,
        colour_of: impl Fn(f32) -> Vec3 + Send + Sync + 'static,
    ) -> StarIndex {
        StarIndex::of_table(Cow::Borrowed(EMBEDDED_TABLE), magnitude_limit, colour_of)
    }

    fn of_table(
        table: Cow<'static, [u8]>,
        magnitude_limit: f32,
        colour_of: impl Fn(f32) -> Vec3 + Send + Sync + 'static,
    ) -> StarIndex {
        StarIndex {
            table,
            magnitude_limit,
            colour_of: Arc::new(colour_of),
            blocks: (0..BLOCK_COUNT).map(|_| Block::default()).collect(),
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
            let (block, cell) = block_and_cell(grid_coordinates(cone.axis));
            let near = self.blocks[block]
                .near
                .get_or_init(|| self.near_lists(block));
            for star in near.cells(cell..cell + 1) {
                if cone.contains(star.direction) {
                    visit(star);
                }
            }
            return;
        }
        self.runs(cone, |stars| {
            for star in stars {
                if cone.contains(star.direction) {
                    visit(star);
                }
            }
        });
    }

    /// Calls `visit` with the stars of the runs of consecutive cells along z that together
    /// cover the box around `cone`, column by column (x-major). The block of a stretch of
    /// columns along y is looked up once for all of them.
    fn runs(&self, cone: &Cone, mut visit: impl FnMut(&[IndexedStar])) {
        let ([low_x, low_y, low_z], [high_x, high_y, high_z]) = grid_box(cone.axis, cone.reach);
        let run = high_z - low_z + 1;
        for x in low_x..=high_x {
            let mut y = low_y;
            while y <= high_y {
                let (block, first) = block_and_cell([x, y, low_z]);
                let home = self.home_lists(block);
                let last = high_y.min((y / BLOCK_WIDTH + 1) * BLOCK_WIDTH - 1);
                for start in (first..).step_by(CELLS_PER_AXIS).take(last - y + 1) {
                    visit(home.cells(start..start + run));
                }
                y = last + 1;
            }
        }
    }

    /// Number of stars in the index.
    pub fn len(&self) -> usize {
        (0..BLOCK_COUNT)
            .map(|block| self.entries(block).count())
            .sum()
    }

    /// Whether the index holds no star.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The lists of the stars in each cell of `block`, built on first use.
    fn home_lists(&self, block: usize) -> &CellLists {
        self.blocks[block].home.get_or_init(|| {
            let filed = self.entries(block).map(|entry| {
                let (_, cell) = block_and_cell(entry.cell);
                (cell, self.indexed_star(&entry))
            });
            CellLists::sorted(filed.collect())
        })
    }

    /// The lists of the stars within [`NEAR_REACH`] of each cell of `block` (the stars
    /// of the blocks around it whose reach meets it), each cell's stars in the order of
    /// their own cells (x-major) and, within one, of the catalogue.
    fn near_lists(&self, block: usize) -> CellLists {
        let low = block_origin(block);
        let high = [
            low[0] + BLOCK_WIDTH - 1,
            low[1] + BLOCK_WIDTH - 1,
            CELLS_PER_AXIS - 1,
        ];
        let mut filed = Vec::new();
        for entry in self.near_candidates(block, low, high) {
            let star = self.indexed_star(&entry);
            let (star_low, star_high) = near_box(entry.direction);
            let [from, to] = [star_low, star_high].map(|corner| {
                std::array::from_fn::<usize, 3, _>(|axis| corner[axis].clamp(low[axis], high[axis]))
            });
            for x in from[0]..=to[0] {
                for y in from[1]..=to[1] {
                    for z in from[2]..=to[2] {
                        filed.push((block_and_cell([x, y, z]).1, star));
                    }
                }
            }
        }
        CellLists::sorted(filed)
    }

    /// The stars of the blocks around `block` (itself included) whose near box meets the
    /// cells from `low` to `high` (those of `block`), sorted by their own cell over the
    /// whole grid and, within one, in the catalogue's order (the table's).
    fn near_candidates(&self, block: usize, low: [usize; 3], high: [usize; 3]) -> Vec<Entry> {
        let mut candidates: Vec<Entry> = neighbours(block)
            .flat_map(|other| self.entries(other))
            .filter(|entry| {
                let (star_low, star_high) = near_box(entry.direction);
                (0..3).all(|axis| star_low[axis] <= high[axis] && star_high[axis] >= low[axis])
            })
            .collect();
        candidates.sort_unstable_by_key(|entry| (cell_number(entry.cell), entry.position));
        candidates
    }

    /// The stars of `block` in the table below the magnitude limit, in table order.
    fn entries(&self, block: usize) -> impl Iterator<Item = Entry> + '_ {
        let start = |block: usize| u32::from_le_bytes(array_at(&self.table, 4 * block)) as usize;
        (start(block)..start(block + 1))
            .map(|position| self.entry(position))
            .filter(|entry| entry.magnitude < self.magnitude_limit)
    }

    /// The table's entry at `position`.
    fn entry(&self, position: usize) -> Entry {
        let offset = HEADER_LEN + ENTRY_LEN * position;
        let value = |i: usize| f32::from_le_bytes(array_at(&self.table, offset + 4 * i));
        let direction = Vec3::new(value(0), value(1), value(2));
        Entry {
            position,
            direction,
            magnitude: value(3),
            b_v: value(4),
            cell: grid_coordinates(direction),
        }
    }

    /// The renderer's view of a table star.
    fn indexed_star(&self, entry: &Entry) -> IndexedStar {
        let temperature = temperature_from_b_v(entry.b_v);
        IndexedStar {
            direction: entry.direction,
            flux: relative_flux(entry.magnitude),
            colour: (self.colour_of)(temperature),
            ln_temperature: temperature.ln(),
        }
    }
}

impl CellLists {
    /// The stars of `filed` (each with the cell of the block it is filed under) sorted by
    /// cell, keeping their order within a cell, and the offsets of all the block's cells,
    /// by counting sort.
    fn sorted(filed: Vec<(usize, IndexedStar)>) -> CellLists {
        let mut starts = vec![0_u32; BLOCK_CELLS + 1];
        for &(cell, _) in &filed {
            starts[cell + 1] += 1;
        }
        for cell in 0..BLOCK_CELLS {
            starts[cell + 1] += starts[cell];
        }
        let mut next = starts.clone();
        let mut sorted: Vec<IndexedStar> = filed.iter().map(|&(_, star)| star).collect();
        for (cell, star) in filed {
            sorted[next[cell] as usize] = star;
            next[cell] += 1;
        }
        CellLists {
            stars: sorted,
            starts,
        }
    }

    /// The stars of a run of consecutive cells.
    #[inline]
    fn cells(&self, cells: Range<usize>) -> &[IndexedStar] {
        &self.stars[self.starts[cells.start] as usize..self.starts[cells.end] as usize]
    }
}

/// Grid coordinates of the cell holding `point` ([`table::grid_coordinates`]).
#[inline]
fn grid_coordinates(point: Vec3) -> [usize; 3] {
    table::grid_coordinates(point.to_array())
}

/// The number of the cell at grid coordinates `[x, y, z]` over the whole grid, x-major.
fn cell_number([x, y, z]: [usize; 3]) -> usize {
    (x * CELLS_PER_AXIS + y) * CELLS_PER_AXIS + z
}

/// Grid coordinates of the first cell of `block`.
fn block_origin(block: usize) -> [usize; 3] {
    let n = BLOCKS_PER_AXIS;
    [block / n * BLOCK_WIDTH, block % n * BLOCK_WIDTH, 0]
}

/// The blocks next to `block` (sharing a side or a corner) and itself, x-major.
fn neighbours(block: usize) -> impl Iterator<Item = usize> {
    let n = BLOCKS_PER_AXIS;
    let (x, y) = (block / n, block % n);
    let around = move |c: usize| c.saturating_sub(1)..(c + 2).min(n);
    around(x).flat_map(move |x| around(y).map(move |y| x * n + y))
}

/// Grid coordinates of the lowest and the highest cell whose boxes widened by
/// [`NEAR_REACH`] hold `point`: those of the points within that reach of it, axis by axis
/// (widened by [`MARGIN`] against rounding). Grid coordinates are monotonic, so a query
/// axis within the reach of a star lies in one of these cells.
fn near_box(point: Vec3) -> ([usize; 3], [usize; 3]) {
    grid_box(point, NEAR_REACH + MARGIN)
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
}

#[cfg(test)]
mod tests;
