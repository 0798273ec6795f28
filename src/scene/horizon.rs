//! The event horizon sphere r = 1: opaque, black or painted with a latitude/longitude grid
//! (in the scene frame, poles along ±y) so its lensed image can be seen.

use glam::Vec3;

use super::footprint::Footprint;
use super::grid::LatLongGrid;

/// How the horizon looks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Horizon {
    /// Black.
    Black,
    /// A latitude/longitude grid.
    Grid(LatLongGrid),
}

impl Horizon {
    /// Radiance of the horizon at the unit point `point` (r = 1) over `footprint`.
    pub fn radiance(&self, point: Vec3, footprint: &Footprint) -> Vec3 {
        match self {
            Horizon::Black => Vec3::ZERO,
            Horizon::Grid(grid) => grid.colour(point, footprint),
        }
    }
}
