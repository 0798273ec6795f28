//! Samples: rays traced through points of the image plane and shaded as far as each can be
//! on its own (everything in front of the path's end, the end's exact footprint where the
//! tracer knows the lens map there), and the grids that hold them.

use glam::{DVec2, DVec3, Vec2, Vec3};

use super::{Settings, Stats, View};
use crate::camera::Camera;
use crate::scene::footprint::{Footprint, LensFrame};
use crate::scene::{End, FrontShading};
use crate::spacetime::aberration::Boost;
use crate::spacetime::disk_orbit::StaticObserver;
use crate::spacetime::exact::{PHOTON_SPHERE_RADIUS, shadow_angular_radius_for_strength};
use crate::tracer::Tracer;

/// One traced sample.
#[derive(Clone, Copy, Debug)]
pub(super) struct Sample {
    /// Everything in front of the path's end, composited.
    pub front: FrontShading,
    /// dΘ/dψ of the path's end ([`crate::tracer::Path::end_stretch`]), from which the shading finds the
    /// exact footprint of the end where it is seen; NaN where the tracer does not know it
    /// (the integrator), and the neighbouring samples give an estimate instead.
    pub end_stretch: f32,
    /// cos ψ: the cosine of the ray's angle to the outward radial direction (in the static
    /// observer's frame), which says how near the shadow's edge it is.
    pub radial_cosine: f32,
    /// The Doppler factor D of the camera's motion along the ray (1 for a static camera):
    /// what it multiplies the energy of the light the static observer would receive by.
    pub doppler: f32,
    /// The luminance of what lies in front of the end, textures at their mean
    /// ([`FrontShading::smooth_luminance`]); only found for adaptive sampling.
    pub smooth: f32,
    /// What kind of thing the sample shows (see [`kind_of`]): samples that differ in it
    /// lie on either side of a silhouette.
    pub kind: u8,
}

impl Sample {
    /// The kind of a sample a render leaves out ([`Sample::LEFT_OUT`]).
    pub(super) const LEFT_OUT_KIND: u8 = u8::MAX;

    /// What a render that traces only some pixels holds at the others: no grid gives it out.
    pub(super) const LEFT_OUT: Sample = Sample {
        front: FrontShading::NOTHING,
        end_stretch: f32::NAN,
        radial_cosine: 0.0,
        doppler: 1.0,
        smooth: 0.0,
        kind: Sample::LEFT_OUT_KIND,
    };
}

/// A grid of samples, addressed by sample column and row.
pub(super) trait SampleGrid {
    /// The sample at (`column`, `row`), if the grid holds it.
    fn at(&self, column: i64, row: i64) -> Option<&Sample>;

    /// The image-plane point (pixels from the top-left corner) of sample (`column`, `row`).
    fn point(&self, column: i64, row: i64) -> DVec2;
}

/// A square block of samples, row by row: the `side`×`side` sub-samples of one refined
/// pixel whose top-left corner is `corner`.
pub(super) struct Block<'a> {
    pub samples: &'a [Sample],
    pub side: usize,
    pub corner: DVec2,
}

impl SampleGrid for Block<'_> {
    fn at(&self, column: i64, row: i64) -> Option<&Sample> {
        let side = self.side as i64;
        if !(0..side).contains(&column) || !(0..side).contains(&row) {
            return None;
        }
        self.samples.get((row * side + column) as usize)
    }

    fn point(&self, column: i64, row: i64) -> DVec2 {
        let spacing = 1.0 / self.side as f64;
        self.corner + (DVec2::new(column as f64, row as f64) + 0.5) * spacing
    }
}

/// What tracing the samples of one view needs.
pub(super) struct Tracing<'a> {
    view: &'a View,
    tracer: &'a Tracer,
    width: u32,
    height: u32,
    passes: bool,
    adaptive: bool,
    observer: StaticObserver,
}

impl<'a> Tracing<'a> {
    pub(super) fn new(view: &'a View, tracer: &'a Tracer, settings: &Settings) -> Self {
        let radius = view.camera.position().length();
        Tracing {
            view,
            tracer,
            width: settings.width,
            height: settings.height,
            passes: settings.passes,
            adaptive: settings.sampling.refinement().is_some(),
            observer: StaticObserver {
                radius,
                strength: view.gravity,
            },
        }
    }

    /// Traces the rays through the image-plane `points` (in pixels from the top-left
    /// corner) together, appending their samples to `out` in order.
    pub(super) fn trace(&self, points: &[DVec2], out: &mut Vec<Sample>, stats: &mut Stats) {
        let camera = &self.view.camera;
        let (width, height) = (self.width, self.height);
        let (directions, dopplers): (Vec<DVec3>, Vec<f64>) = points
            .iter()
            .map(|p| camera.ray(p.x, p.y, width, height))
            .unzip();
        let position = camera.position();
        let radial = position.normalize();
        let scene = &self.view.scene;
        let mut index = 0;
        self.tracer
            .trace_each(position, &directions, self.view.gravity, |path| {
                stats.count(path);
                let (direction, doppler) = (directions[index], dopplers[index]);
                index += 1;
                let front = scene.shade_front(path, self.observer, doppler, self.passes);
                out.push(Sample {
                    kind: kind_of(&front),
                    smooth: if self.adaptive {
                        front.smooth_luminance(scene.disk())
                    } else {
                        0.0
                    },
                    front,
                    end_stretch: path.end_stretch.map_or(f32::NAN, |s| s as f32),
                    radial_cosine: radial.dot(direction) as f32,
                    doppler: doppler as f32,
                });
            });
    }
}

/// Where the shadow's edge lies for an observer at `radius` in gravity `strength`: the
/// launch angle ψ_c of the critical rays from the outward radial direction, where rays wind
/// round the photon sphere (only where it lies outside the opaque sphere r = 1).
pub(super) fn shadow_edge(radius: f64, strength: f64) -> Option<f64> {
    let winds = strength * PHOTON_SPHERE_RADIUS > 1.0;
    shadow_angular_radius_for_strength(radius, strength)
        .filter(|_| winds)
        .map(|alpha| std::f64::consts::PI - alpha)
}

/// |sin Θ| below which a sample's footprint comes from the exact lens map and carries its
/// [`LensFrame`]: within the fold zone of an Einstein ring (Θ a multiple of π), where the
/// lens map's tangential stretch sin Θ / sin ψ changes so fast across a pixel that a linear
/// footprint, estimated or exact, misplaces and mis-weighs a star's images. (Elsewhere the
/// neighbours' estimate and the exact map agree to a fraction of a percent.)
const FOLD_ZONE: f32 = 0.1;

/// The exact lens map at the samples of one view, which gives the footprint of a pixel at
/// the end of a sample's ray. The ray leaves the camera in the local direction n̂, at the
/// angle ψ from the outward radial direction r̂, and ends along ê at the angle Θ in the same
/// plane. A spherically symmetric lens only turns the plane about the radial axis, so a
/// change δ of the launch direction becomes
///
/// Θ'(ψ) (e_ψ·δ) e_Θ + (sin Θ / sin ψ) (m̂·δ) m̂,
///
/// with m̂ = r̂ × n̂ / sin ψ the plane's normal and e_ψ = m̂ × n̂, e_Θ = m̂ × ê the in-plane
/// directions of growing angle at the two ends; δ ⊥ n̂ gives e_ψ·δ = -(r̂·δ)/sin ψ. The
/// sign of sin Θ carries the image's parity. Θ' is the sample's `end_stretch`; δ per pixel
/// is the derivative of [`Camera::local_direction`]: with w = forward + h·right + v·up and
/// n̂ = w/|w|, ∂n̂/∂x = (scale/|w|)(right - n̂ (n̂·right)) and ∂n̂/∂y = -(scale/|w|)(up -
/// n̂ (n̂·up)), in single precision, which is plenty for a footprint. For a moving camera
/// n̂ and δ are those of its own frame, carried into the static observer's by the aberration
/// and its derivative ([`Boost::step`]), so the footprint is built from the traced
/// directions and carries aberration's change of solid angle.
#[derive(Clone, Copy, Debug)]
pub(super) struct LensMap {
    forward: Vec3,
    right: Vec3,
    up: Vec3,
    /// Image-plane units per pixel.
    scale: f32,
    /// Where pixel (0, 0)'s corner lies on the image plane.
    origin: Vec2,
    radial: Vec3,
    /// The camera's motion.
    boost: Boost,
}

impl LensMap {
    /// The map of `camera`'s samples in an image of `width`×`height` pixels.
    pub(super) fn new(camera: &Camera, width: u32, height: u32) -> LensMap {
        let scale = 2.0 * camera.tan_half_fov() / f64::from(height);
        let origin = DVec2::new(
            -0.5 * f64::from(width) * scale + camera.shift().x,
            0.5 * f64::from(height) * scale + camera.shift().y,
        );
        LensMap {
            forward: camera.forward().as_vec3(),
            right: camera.right().as_vec3(),
            up: camera.up().as_vec3(),
            scale: scale as f32,
            origin: origin.as_vec2(),
            radial: camera.position().normalize().as_vec3(),
            boost: camera.boost(),
        }
    }

    /// The camera-frame direction `local` and its pixel steps `dx`, `dy` in the static
    /// observer's frame.
    fn boosted(&self, local: Vec3, dx: Vec3, dy: Vec3) -> (Vec3, Vec3, Vec3) {
        if self.boost.is_static() {
            return (local, dx, dy);
        }
        let (n, doppler) = self.boost.apply(local.as_dvec3());
        let step = |d: Vec3| self.boost.step(n, doppler, d.as_dvec3()).as_vec3();
        (n.as_vec3(), step(dx), step(dy))
    }

    /// The footprint of a pixel at the end of the ray of `sample`, traced through the
    /// image-plane `point`, with its [`LensFrame`]: within the fold zone only, where the
    /// neighbours' estimate fails, unless `everywhere`; `None` elsewhere and where the
    /// sample does not carry the map.
    pub(super) fn footprint(
        &self,
        point: DVec2,
        sample: &Sample,
        everywhere: bool,
    ) -> Option<Footprint> {
        if sample.end_stretch.is_nan() {
            return None;
        }
        let end = match sample.front.end {
            End::Sky(d) | End::Horizon(d) => d,
            End::Fault => return None,
        };
        // Away from the folds the neighbours' estimate is as good and much cheaper:
        // |sin Θ| = |ê × r̂| from one dot product.
        let axial = end.dot(self.radial);
        if !everywhere && 1.0 - axial * axial > FOLD_ZONE * FOLD_ZONE {
            return None;
        }
        let point = point.as_vec2();
        let (h, v) = (
            self.origin.x + point.x * self.scale,
            self.origin.y - point.y * self.scale,
        );
        let w = self.forward + h * self.right + v * self.up;
        let per_length = 1.0 / w.length();
        let local = w * per_length;
        let per = self.scale * per_length;
        let dx = (self.right - local * local.dot(self.right)) * per;
        let dy = (self.up - local * local.dot(self.up)) * -per;
        let (local, dx, dy) = self.boosted(local, dx, dy);
        let radial = self.radial;
        let cos_psi = radial.dot(local);
        let sin_psi = (1.0 - cos_psi * cos_psi).max(0.0).sqrt();
        let stretch = sample.end_stretch;
        if sin_psi < 1e-6 {
            // Along the radial axis the map is a uniform stretch.
            return Some(Footprint {
                dx: dx * stretch,
                dy: dy * stretch,
                lens: None,
            });
        }
        let per_sin = 1.0 / sin_psi;
        let across = (local - cos_psi * radial) * per_sin;
        let normal = radial.cross(across);
        let sin_theta = end.dot(across);
        let along_end = normal.cross(end);
        let (radial_scale, sideways) = (-stretch * per_sin, sin_theta * per_sin);
        let map = |d: Vec3| {
            along_end * (radial_scale * radial.dot(d)) + normal * (sideways * normal.dot(d))
        };
        // The camera's pixel steps as turns (δψ, sin ψ δχ) of the launch direction:
        // δψ = e_ψ·δ = -(r̂·δ)/sin ψ, sin ψ δχ = m̂·δ.
        let turn = |d: Vec3| [-radial.dot(d) * per_sin, normal.dot(d)];
        let ([a, c], [b, e]) = (turn(dx), turn(dy));
        let per_det = 1.0 / (a * e - b * c);
        let lens = LensFrame {
            radial,
            across,
            end_angle: crate::approx::atan2(sin_theta, axial),
            launch_angle: crate::approx::atan2(sin_psi, cos_psi),
            stretch,
            pixels_per_radian: [[e * per_det, -b * per_det], [-c * per_det, a * per_det]],
        };
        Some(Footprint {
            dx: map(dx),
            dy: map(dy),
            lens: Some(lens),
        })
    }
}

/// The kind of what a sample shows, for finding where the picture is discontinuous, in
/// one byte: how its path ends (unless what lies in front hides it), and the image order and
/// face of its first visible disk hit.
fn kind_of(front: &FrontShading) -> u8 {
    let end = match front.end {
        _ if front.transmittance == 0.0 => 3,
        End::Sky(_) => 0,
        End::Horizon(_) => 1,
        End::Fault => 2,
    };
    let disk = front.first_disk_hit.map_or(0, |hit| {
        (hit.order.min(15) << 1) | u8::from(hit.face == crate::tracer::Face::Top)
    });
    (disk << 2) | end
}
