//! What a traced ray yields: the ordered events from the camera outwards. No colours here.

use glam::DVec3;

/// How many disk-plane crossings a [`Path`] records: image orders 1 to 4. Later crossings
/// (rays winding twice round the photon sphere, whose images are too thin to see) are not
/// recorded; the path still ends properly.
pub const MAX_CROSSINGS: usize = 4;

/// Crossings of the disk plane farther than this from the hole are not recorded (rays
/// leaving almost parallel to the plane would meet it at absurd distances).
pub const FARTHEST_CROSSING: f64 = 1e9;

/// Which face of the disk plane y = 0 a ray meets, seen from the ray's side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Face {
    /// The ray comes from y > 0 (it sees the top, +y, face).
    Top,
    /// The ray comes from y < 0 (it sees the bottom face).
    Bottom,
}

/// One crossing of the disk plane y = 0, located accurately inside the integration step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiskCrossing {
    /// Where the ray meets the plane (y = 0).
    pub position: DVec3,
    /// The ray's unit tangent there, pointing away from the camera.
    pub direction: DVec3,
    /// The face the ray sees.
    pub face: Face,
    /// Image order: 1 for the ray's first crossing of the plane (the direct image), 2 for
    /// the second (the secondary image under the shadow), and so on.
    pub order: u8,
    /// Dust column ∫ρ dl between the previous event (or the camera) and this crossing.
    pub dust_before: f64,
}

/// How a traced ray ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Ending {
    /// The ray entered the horizon sphere r = 1.
    Horizon {
        /// Where it entered.
        position: DVec3,
    },
    /// The ray escaped to infinity.
    Escaped {
        /// The unit direction it escaped towards.
        direction: DVec3,
    },
    /// The integrator took its maximum number of steps without the ray ending: a fault.
    StepLimit,
    /// The state became NaN or infinite: a fault.
    NonFinite,
}

/// A traced ray: its disk-plane crossings in order from the camera, the dust column after
/// the last of them, and how it ended.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    crossings: [DiskCrossing; MAX_CROSSINGS],
    crossing_count: usize,
    /// Dust column between the last recorded event and the ending (to infinity when the
    /// ray escaped).
    pub dust_after: f64,
    /// How the ray ended.
    pub ending: Ending,
    /// Integration steps taken (0 for analytic back-ends).
    pub steps: u32,
    /// dΘ/dψ: how fast the angle Θ of the end (escape direction or horizon point) in the
    /// ray's plane, measured from the outward radial direction, turns per unit of the
    /// launch angle ψ in the observer's frame. With the tangential stretch sin Θ / sin ψ
    /// (the plane only turns about the radial axis) it gives the exact Jacobian of the lens
    /// map at this ray. Known to the table back-end; `None` from the integrator.
    pub end_stretch: Option<f64>,
}

const NO_CROSSING: DiskCrossing = DiskCrossing {
    position: DVec3::ZERO,
    direction: DVec3::ZERO,
    face: Face::Top,
    order: 0,
    dust_before: 0.0,
};

impl Path {
    /// An empty path that has not ended yet (ending is set by the tracer).
    pub(crate) fn new() -> Path {
        Path {
            crossings: [NO_CROSSING; MAX_CROSSINGS],
            crossing_count: 0,
            dust_after: 0.0,
            ending: Ending::StepLimit,
            steps: 0,
            end_stretch: None,
        }
    }

    /// The recorded disk-plane crossings, nearest the camera first.
    pub fn crossings(&self) -> &[DiskCrossing] {
        &self.crossings[..self.crossing_count]
    }

    /// Records a crossing if there is room; returns false once the path is full.
    pub(crate) fn push_crossing(&mut self, crossing: DiskCrossing) -> bool {
        if self.crossing_count == MAX_CROSSINGS {
            return false;
        }
        self.crossings[self.crossing_count] = crossing;
        self.crossing_count += 1;
        true
    }
}
