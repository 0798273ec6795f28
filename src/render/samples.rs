//! Samples: rays traced through points of the image plane and shaded as far as each can be
//! on its own (everything in front of the path's end, the end's exact footprint where the
//! tracer knows the lens map there), and the grids that hold them.

use glam::{DVec2, DVec3};

use super::{Stats, View};
use crate::scene::footprint::Footprint;
use crate::scene::{End, FrontShading};
use crate::spacetime::disk_orbit::StaticObserver;
use crate::spacetime::exact::{PHOTON_SPHERE_RADIUS, shadow_angular_radius_for_strength};
use crate::tracer::{Ending, Path, Tracer};

/// One traced sample.
#[derive(Clone, Copy, Debug)]
pub(super) struct Sample {
    /// Everything in front of the path's end, composited.
    pub front: FrontShading,
    /// The footprint of a pixel on the sphere the path ends on, from the exact lens map at
    /// this ray; `None` where the tracer does not know it (the integrator), and the
    /// neighbouring samples give an estimate instead.
    pub end_footprint: Option<Footprint>,
    /// Angle between the ray and the shadow's edge (the critical angle), in radians;
    /// infinite where there is no photon sphere to wind round.
    pub edge_distance: f32,
    /// The luminance of what lies in front of the end, textures at their mean
    /// ([`FrontShading::smooth_luminance`]).
    pub smooth: f32,
}

/// A grid of samples, addressed by sample column and row.
pub(super) trait SampleGrid {
    /// The sample at (`column`, `row`), if the grid holds it.
    fn at(&self, column: i64, row: i64) -> Option<&Sample>;
}

/// A square block of samples, row by row: the sub-samples of one refined pixel.
pub(super) struct Block<'a> {
    pub samples: &'a [Sample],
    pub side: usize,
}

impl SampleGrid for Block<'_> {
    fn at(&self, column: i64, row: i64) -> Option<&Sample> {
        let side = self.side as i64;
        if !(0..side).contains(&column) || !(0..side).contains(&row) {
            return None;
        }
        self.samples.get((row * side + column) as usize)
    }
}

/// What tracing the samples of one view needs.
pub(super) struct Tracing<'a> {
    view: &'a View,
    tracer: &'a Tracer,
    width: u32,
    height: u32,
    passes: bool,
    observer: StaticObserver,
    /// The launch angle ψ of the shadow's edge, from the outward radial direction.
    edge: Option<f64>,
}

impl<'a> Tracing<'a> {
    pub fn new(view: &'a View, tracer: &'a Tracer, width: u32, height: u32, passes: bool) -> Self {
        let radius = view.camera.position.length();
        let strength = view.gravity;
        // Rays wind round the photon sphere only where it lies outside the opaque sphere.
        let winds = strength * PHOTON_SPHERE_RADIUS > 1.0;
        let edge = shadow_angular_radius_for_strength(radius, strength)
            .filter(|_| winds)
            .map(|alpha| std::f64::consts::PI - alpha);
        Tracing {
            view,
            tracer,
            width,
            height,
            passes,
            observer: StaticObserver { radius, strength },
            edge,
        }
    }

    /// Traces the rays through the image-plane `points` (in pixels from the top-left
    /// corner) together, appending their samples to `out` in order.
    pub fn trace(&self, points: &[DVec2], out: &mut Vec<Sample>, stats: &mut Stats) {
        let camera = &self.view.camera;
        let (width, height) = (self.width, self.height);
        let locals: Vec<DVec3> = points
            .iter()
            .map(|p| camera.local_direction(p.x, p.y, width, height))
            .collect();
        let position = camera.position;
        let radial = position.normalize();
        let scene = &self.view.scene;
        let mut index = 0;
        self.tracer
            .trace_each(position, &locals, self.view.gravity, |path| {
                stats.count(path);
                let (point, local) = (points[index], locals[index]);
                index += 1;
                let end_footprint = path.end_stretch.and_then(|stretch| {
                    let (dx, dy) = camera.direction_derivatives(point.x, point.y, width, height);
                    end_point(path).map(|end| lens_footprint(radial, local, end, stretch, dx, dy))
                });
                let edge_distance = self.edge.map_or(f32::INFINITY, |edge| {
                    (radial.dot(local).clamp(-1.0, 1.0).acos() - edge).abs() as f32
                });
                let front = scene.shade_front(path, self.observer, self.passes);
                out.push(Sample {
                    smooth: front.smooth_luminance(scene.disk.as_ref()),
                    front,
                    end_footprint,
                    edge_distance,
                });
            });
    }
}

/// The unit direction of a path's end (escape direction or horizon point), if it ended.
fn end_point(path: &Path) -> Option<DVec3> {
    match path.ending {
        Ending::Escaped { direction } => Some(direction),
        Ending::Horizon { position } => Some(position.normalize()),
        Ending::StepLimit | Ending::NonFinite => None,
    }
}

/// The footprint of a pixel at the end of a ray, through the exact lens map there. The ray
/// leaves in the unit local direction `local` at the angle ψ from the outward `radial`
/// direction and ends along `end`, at the angle Θ in the same plane; `dx`, `dy` are the
/// changes of the launch direction per pixel. A spherically symmetric lens only turns the
/// plane about the radial axis, so a change δ of the launch direction becomes
///
/// Θ'(ψ) (e_ψ·δ) e_Θ + (sin Θ / sin ψ) (n·δ) n,
///
/// with n the plane's normal and e_ψ, e_Θ the in-plane directions of increasing angle at
/// the two ends (Θ' = `stretch`). The sign of sin Θ carries the image's parity.
fn lens_footprint(
    radial: DVec3,
    local: DVec3,
    end: DVec3,
    stretch: f64,
    dx: DVec3,
    dy: DVec3,
) -> Footprint {
    let tangential = local - local.dot(radial) * radial;
    let sin_psi = tangential.length();
    let across = if sin_psi > 1e-9 {
        tangential / sin_psi
    } else {
        radial.any_orthonormal_vector()
    };
    let normal = radial.cross(across);
    let sideways = if sin_psi > 1e-9 {
        end.dot(across) / sin_psi
    } else {
        stretch
    };
    let (along_launch, along_end) = (normal.cross(local), normal.cross(end));
    let map = |d: DVec3| {
        (stretch * along_launch.dot(d) * along_end + sideways * normal.dot(d) * normal).as_vec3()
    };
    Footprint {
        dx: map(dx),
        dy: map(dy),
    }
}

/// The kind of what a sample shows, for finding where the picture is discontinuous: how its
/// path ends (unless what lies in front hides it), and the image order and face of its first
/// visible disk hit.
pub(super) fn signature(sample: &Sample) -> (u8, u8, bool) {
    let end = match sample.front.end {
        _ if sample.front.transmittance == 0.0 => 3,
        End::Sky(_) => 0,
        End::Horizon(_) => 1,
        End::Fault => 2,
    };
    match sample.front.first_disk_hit {
        Some(hit) => (end, hit.order, hit.face == crate::tracer::Face::Top),
        None => (end, 0, false),
    }
}
