//! The exact nearest palette colour of an 8-bit sRGB colour, found fast.

use super::Rgb;

/// Values per side of a cell of the nearest-colour search: 4, so the cube is 64³ cells. On
/// dark frames a 4³ cell has about 15 candidates where an 8³ one has 40.
const CELL_BITS: u32 = 2;

/// Cells along each axis of the sRGB cube.
const CELLS_PER_AXIS: usize = 256 >> CELL_BITS;

/// Bits of the colour hash that pick a slot of [`NearestColor`]'s cache of recent answers.
const RECENT_BITS: u32 = 12;

/// Exact nearest palette colour by Euclidean distance in 8-bit sRGB. The cube is cut into
/// 64³ cells; the first query in a cell lists the palette entries that could be nearest to
/// any colour inside it (those whose distance to the cell's box is at most the smallest
/// farthest-corner distance of any entry), and later queries search only that list. Ties
/// go to the lowest index. A small direct-mapped cache of recent answers catches the
/// colours that repeat (the black sky above all); like the cells it only remembers what
/// the search would compute, so answers never depend on the order of queries.
pub(super) struct NearestColor<'a> {
    /// The palette, at most 256 entries.
    pub(super) palette: &'a [Rgb],
    /// Per cell, the range of its candidates in `candidates`, once built.
    cells: Vec<Option<(u32, u32)>>,
    /// All cells' candidate lists, back to back.
    candidates: Vec<u8>,
    /// Recent answers, by a hash of the colour.
    recent: Vec<Option<(Rgb, u8)>>,
}

impl<'a> NearestColor<'a> {
    /// A search over `palette` with no cells built yet.
    pub(super) fn new(palette: &'a [Rgb]) -> Self {
        Self {
            palette,
            cells: vec![None; CELLS_PER_AXIS.pow(3)],
            candidates: Vec::new(),
            recent: vec![None; 1 << RECENT_BITS],
        }
    }

    /// The index of the palette colour nearest to `colour`.
    pub(super) fn index(&mut self, colour: Rgb) -> u8 {
        let hash = u32::from_le_bytes([colour[0], colour[1], colour[2], 0]);
        let slot = (hash.wrapping_mul(0x9e37_79b1) >> (32 - RECENT_BITS)) as usize;
        match self.recent[slot] {
            Some((seen, index)) if seen == colour => index,
            _ => {
                let index = self.search(colour);
                self.recent[slot] = Some((colour, index));
                index
            }
        }
    }

    /// The index of the palette colour nearest to `colour`, from its cell's candidates.
    fn search(&mut self, colour: Rgb) -> u8 {
        let cell = cell_index(colour);
        let (start, end) = match self.cells[cell] {
            Some(range) => range,
            None => self.build_cell(cell, colour),
        };
        let mut best = (u32::MAX, 0);
        for &i in &self.candidates[start as usize..end as usize] {
            let d = distance2(colour, self.palette[usize::from(i)]);
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }

    /// Lists the candidates of `cell`, which holds `colour`, and returns their range.
    fn build_cell(&mut self, cell: usize, colour: Rgb) -> (u32, u32) {
        let low = colour.map(|c| c >> CELL_BITS << CELL_BITS);
        let high = low.map(|c| c | ((1 << CELL_BITS) - 1));
        let bounds: Vec<(u32, u32)> = self
            .palette
            .iter()
            .map(|&p| box_distances2(p, low, high))
            .collect();
        let limit = bounds.iter().map(|b| b.1).min().unwrap_or(0);
        let start = self.candidates.len();
        self.candidates.extend(
            (0..=u8::MAX)
                .zip(&bounds)
                .filter(|(_, b)| b.0 <= limit)
                .map(|(i, _)| i),
        );
        // At most 64³ cells of at most 256 candidates each: 2²⁶ fits in u32.
        let range = (start as u32, self.candidates.len() as u32);
        self.cells[cell] = Some(range);
        range
    }
}

/// The cell of the nearest-colour search that holds `colour`.
fn cell_index(colour: Rgb) -> usize {
    colour.iter().fold(0, |cell, &c| {
        cell * CELLS_PER_AXIS + usize::from(c >> CELL_BITS)
    })
}

/// Squared Euclidean distance between two colours.
pub(super) fn distance2(a: Rgb, b: Rgb) -> u32 {
    a.iter()
        .zip(&b)
        .map(|(&x, &y)| u32::from(x.abs_diff(y)).pow(2))
        .sum()
}

/// The squared distances from `p` to the nearest and to the farthest point of the box
/// `low..=high`.
fn box_distances2(p: Rgb, low: Rgb, high: Rgb) -> (u32, u32) {
    let mut near = 0;
    let mut far = 0;
    for ((&c, &lo), &hi) in p.iter().zip(&low).zip(&high) {
        near += u32::from(c.abs_diff(c.clamp(lo, hi))).pow(2);
        far += u32::from(c.abs_diff(lo).max(c.abs_diff(hi))).pow(2);
    }
    (near, far)
}
