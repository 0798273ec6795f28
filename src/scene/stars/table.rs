//! The star table: a catalogue's stars with their directions, grouped by the blocks of
//! cells of the star index's grid, as bytes. The index builds a block's cell lists from
//! its part of the table when a query first reaches it, without trigonometry.
//!
//! The build script makes the embedded catalogue's table with this same code, so that a
//! render starts with it ready-made; that is why this file uses nothing but `std`.
//!
//! Layout (little-endian): `BLOCK_COUNT + 1` u32 offsets, the stars of block `b` being
//! entries `starts[b]..starts[b + 1]`; then the entries of [`ENTRY_LEN`] bytes: f32 x, y,
//! z of the unit direction (ICRS), f32 magnitude, f32 B−V. Within a block the entries are
//! sorted by cell, x-major, and within a cell keep the catalogue's order.

/// Cells along each axis of the grid over the cube [-1, 1]³.
pub(super) const CELLS_PER_AXIS: usize = 96;
/// Cells along x and along y of a block, the unit the index builds lazily: a block is
/// a column of 8 × 8 × 96 cells, the whole grid along z, so that a query's runs of cells
/// along z never cross from one block into another.
pub(super) const BLOCK_WIDTH: usize = 8;
/// Blocks along x and along y.
pub(super) const BLOCKS_PER_AXIS: usize = CELLS_PER_AXIS / BLOCK_WIDTH;
/// Total number of blocks.
pub(super) const BLOCK_COUNT: usize = BLOCKS_PER_AXIS * BLOCKS_PER_AXIS;
/// Cells in one block.
pub(super) const BLOCK_CELLS: usize = BLOCK_WIDTH * BLOCK_WIDTH * CELLS_PER_AXIS;
/// Bytes of the table's header of block offsets.
pub(super) const HEADER_LEN: usize = 4 * (BLOCK_COUNT + 1);
/// Bytes of one entry.
pub(super) const ENTRY_LEN: usize = 20;
/// Bytes of one record of the `LSTR` catalogue format: f32 RA, f32 Dec, i16 Hp·1000,
/// i16 (B−V)·1000.
pub(super) const RECORD_LEN: usize = 12;
/// Cells per unit of length.
const CELLS_PER_UNIT: f32 = CELLS_PER_AXIS as f32 / 2.0;
/// Grid coordinate of the last cell along an axis.
const LAST_CELL: f32 = (CELLS_PER_AXIS - 1) as f32;

/// A catalogue star as the table takes it: right ascension and declination in radians,
/// magnitude and B−V.
pub(super) type Star = (f64, f64, f32, f32);

/// Decodes one `LSTR` record (whose length the caller checked) into its right ascension,
/// declination, magnitude and B−V.
pub(super) fn record(bytes: &[u8]) -> Star {
    let f32_at = |offset: usize| f32::from_le_bytes(array_at(bytes, offset));
    let millis = |offset: usize| f32::from(i16::from_le_bytes(array_at(bytes, offset))) / 1000.0;
    (
        f64::from(f32_at(0)),
        f64::from(f32_at(4)),
        millis(8),
        millis(10),
    )
}

/// The `N` bytes at `offset` of a slice long enough.
pub(super) fn array_at<const N: usize>(bytes: &[u8], offset: usize) -> [u8; N] {
    let mut array = [0; N];
    array.copy_from_slice(&bytes[offset..offset + N]);
    array
}

/// Unit vector (in f32) of the equatorial coordinates (radians):
/// (cos δ cos α, cos δ sin α, sin δ), computed in f64.
pub(super) fn direction(right_ascension: f64, declination: f64) -> [f32; 3] {
    let (sin_ra, cos_ra) = right_ascension.sin_cos();
    let (sin_dec, cos_dec) = declination.sin_cos();
    [cos_dec * cos_ra, cos_dec * sin_ra, sin_dec].map(|c| c as f32)
}

/// Grid coordinates of the cell holding `point`; points outside the cube fall in its
/// boundary cells, NaN in the first.
///
/// Every step rounds monotonically, so a point lying between two others never falls
/// outside the cells between theirs.
#[inline]
pub(super) fn grid_coordinates(point: [f32; 3]) -> [usize; 3] {
    point.map(|c| {
        let t = (c + 1.0) * CELLS_PER_UNIT;
        let t = if t > 0.0 { t } else { 0.0 };
        let t = if t < LAST_CELL { t } else { LAST_CELL };
        // Truncating the clamped, non-negative value is a floor; going through u32 is
        // cheaper than a saturating conversion to usize.
        t as u32 as usize
    })
}

/// The block holding the cell at grid coordinates `[x, y, z]` and the cell's number
/// within it, both x-major.
#[inline]
pub(super) fn block_and_cell([x, y, z]: [usize; 3]) -> (usize, usize) {
    let n = BLOCK_WIDTH;
    let block = (x / n) * BLOCKS_PER_AXIS + y / n;
    (block, ((x % n) * n + y % n) * CELLS_PER_AXIS + z)
}

/// The table of `stars`.
pub(super) fn encode(stars: &[Star]) -> Vec<u8> {
    let mut filed: Vec<(usize, [f32; 3], f32, f32)> = stars
        .iter()
        .map(|&(right_ascension, declination, magnitude, b_v)| {
            let point = direction(right_ascension, declination);
            let (block, cell) = block_and_cell(grid_coordinates(point));
            (block * BLOCK_CELLS + cell, point, magnitude, b_v)
        })
        .collect();
    // A stable sort: a cell's stars keep the catalogue's order.
    filed.sort_by_key(|&(key, ..)| key);
    let mut starts = vec![0_u32; BLOCK_COUNT + 1];
    for &(key, ..) in &filed {
        starts[key / BLOCK_CELLS + 1] += 1;
    }
    for block in 0..BLOCK_COUNT {
        starts[block + 1] += starts[block];
    }
    let mut bytes = Vec::with_capacity(HEADER_LEN + ENTRY_LEN * filed.len());
    for start in starts {
        bytes.extend_from_slice(&start.to_le_bytes());
    }
    for (_, [x, y, z], magnitude, b_v) in filed {
        for value in [x, y, z, magnitude, b_v] {
            bytes.extend_from_slice(&value.to_le_bytes());
        }
    }
    bytes
}
