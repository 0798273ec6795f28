//! The ray-table back-end against the integrating one: the same events for the same rays,
//! and the same pictures.

use std::path::Path;

use glam::DVec3;
use lensing::internals::benchmark::default_scene;
use lensing::internals::color::tone::ToneTransform;
use lensing::internals::encode::png::beauty_srgb8;
use lensing::internals::sequence::{Overrides, Sequence};
use lensing::internals::spacetime::{coordinate_direction, impact_parameter_of};
use lensing::internals::tracer::table::legs::OrbitLegs;
use lensing::internals::tracer::table::{RayTable, capture_impact_parameter};
use lensing::internals::tracer::{Ending, Integrator, Path as RayPath, Scheme, TracerMode};

use crate::common::harness::render_view;

/// Directions spread evenly over the sphere (a golden-angle spiral).
fn directions(n: usize) -> impl Iterator<Item = DVec3> {
    (0..n).map(move |i| {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
        let phi = i as f64 * 2.399963229728653;
        let s = (1.0 - z * z).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    })
}

/// The renderer traces rays in blocks; every block, the last partial one too, must give the
/// paths of rays traced one by one.
#[test]
fn tracing_rays_together_gives_the_paths_of_rays_traced_one_by_one() {
    let table = RayTable::build(20.0, 1.0);
    let position = DVec3::new(0.3, 1.0, -20.0).normalize() * 20.0;
    let locals: Vec<DVec3> = directions(1001).collect();
    let mut together = Vec::new();
    table.trace_each(position, &locals, |path| together.push(path.clone()));
    assert_eq!(together.len(), locals.len());
    for (local, path) in locals.iter().zip(&together) {
        assert_eq!(*path, table.trace(position, *local), "{local}");
    }
    // The same for rays traced on the orbit legs directly.
    let legs = OrbitLegs::new(1.0);
    let mut together = Vec::new();
    legs.trace_each(position, &locals, |path| together.push(path.clone()));
    assert_eq!(together.len(), locals.len());
    for (local, path) in locals.iter().zip(&together) {
        assert_eq!(*path, legs.trace(position, *local), "{local}");
    }
}

/// A way of tracing the ray leaving a position in a local-frame direction.
type Trace<'a> = &'a dyn Fn(DVec3, DVec3) -> RayPath;

#[test]
fn table_and_integrator_agree_on_escape_directions_disk_radii_and_capture() {
    for (r, strength) in [(20.0, 1.0), (4.0, 1.0), (10.0, 0.5), (8.0, 0.0)] {
        let table = RayTable::build(r, strength);
        let legs = OrbitLegs::new(strength);
        agrees_with_the_integrator(r, strength, &|p, l| table.trace(p, l));
        agrees_with_the_integrator(r, strength, &|p, l| legs.trace(p, l));
    }
}

/// `trace` and the integrator agree on the escape directions, the disk crossings and
/// capture of rays in every direction from radius `r` in gravity `strength`.
fn agrees_with_the_integrator(r: f64, strength: f64, trace: Trace) {
    let integrator = Integrator::new(Scheme::DormandPrince { tolerance: 1e-10 }, 100_000).unwrap();
    {
        let position = DVec3::new(0.3, 1.0, -r).normalize() * r;
        let b_capture = capture_impact_parameter(strength);
        let (mut directions_checked, mut radii_checked) = (0, 0);
        for local in directions(4000) {
            let v = coordinate_direction(position, local, strength);
            let b = impact_parameter_of(position, v, strength);
            if (b - b_capture).abs() <= 1e-3 * b_capture {
                continue; // the shadow's edge
            }
            let integrated = integrator.trace(position, v, strength);
            let looked_up = trace(position, local);
            match (integrated.ending, looked_up.ending) {
                (Ending::Escaped { direction: a }, Ending::Escaped { direction: b }) => {
                    assert!(a.angle_between(b) < 1e-4, "r {r} s {strength}: {a} vs {b}");
                    directions_checked += 1;
                }
                (Ending::Horizon { position: a }, Ending::Horizon { position: b }) => {
                    assert!(a.angle_between(b) < 1e-3, "r {r} s {strength}: {a} vs {b}");
                }
                (x, y) => panic!("r {r} s {strength}, b = {b}: {x:?} vs {y:?}"),
            }
            assert_eq!(
                integrated.crossings().len(),
                looked_up.crossings().len(),
                "r {r} s {strength} b {b}: {:?} vs {:?}",
                integrated.crossings(),
                looked_up.crossings()
            );
            for (a, b) in integrated.crossings().iter().zip(looked_up.crossings()) {
                assert_eq!((a.order, a.face), (b.order, b.face));
                let (ra, rb) = (a.position.length(), b.position.length());
                if ra < 100.0 {
                    assert!(
                        (ra - rb).abs() < 1e-4 * ra,
                        "r {r} s {strength}: {ra} vs {rb}"
                    );
                    assert!(
                        (a.dust_before - b.dust_before).abs() < 1e-4 * (1.0 + a.dust_before),
                        "dust {} vs {} at r {ra}",
                        a.dust_before,
                        b.dust_before
                    );
                    radii_checked += 1;
                }
            }
        }
        assert!(
            directions_checked > 1000 && radii_checked > 500,
            "{directions_checked} {radii_checked}"
        );
    }
}

/// The default scene at 320×240, one sample per pixel, traced by `tracer`, in 8-bit sRGB.
fn default_scene_bytes(tracer: TracerMode) -> Vec<u8> {
    let s = default_scene(320, 240, tracer);
    let film = render_view(&s, 0);
    beauty_srgb8(&film, &ToneTransform::exposure(s.frame(0).exposure))
}

#[test]
fn the_default_scene_looks_the_same_with_both_back_ends() {
    let table = default_scene_bytes(TracerMode::Table);
    let integrated = default_scene_bytes(TracerMode::Integrate);
    let pixels = table.len() / 3;
    let close = table
        .chunks(3)
        .zip(integrated.chunks(3))
        .filter(|(a, b)| a.iter().zip(*b).all(|(x, y)| x.abs_diff(*y) <= 2))
        .count();
    assert!(
        close as f64 >= 0.99 * pixels as f64,
        "{close} of {pixels} pixels within 2/255"
    );
}

#[test]
fn auto_falls_back_to_integration_inside_the_photon_sphere_and_table_refuses() {
    let inside = "(camera: (position: (0.0, 0.0, -1.3), look_at: (1.0, 0.0, 0.0)), outputs: [Png(path: \"x.png\")])";
    let auto = Sequence::from_ron(inside, Path::new("a.ron"), &Overrides::default()).unwrap();
    assert!(!auto.tracer_cache().uses_table(1.3, 1.0));
    let table = inside.replace("outputs:", "tracer: Table, outputs:");
    let error = Sequence::from_ron(&table, Path::new("t.ron"), &Overrides::default())
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("tracer") && error.contains("photon sphere"),
        "{error}"
    );
}

#[test]
fn a_camera_in_the_disk_plane_sees_the_same_with_both_back_ends() {
    // Both back-ends on the same rays from exactly y = 0: no crossing at the camera itself,
    // none at all for rays lying in the plane.
    let integrator = Integrator::default();
    for strength in [1.0, 0.0] {
        let position = DVec3::new(3.0, 0.0, -9.5);
        let table = RayTable::build(position.length(), strength);
        for local in directions(2000) {
            let a = integrator.trace(
                position,
                coordinate_direction(position, local, strength),
                strength,
            );
            let b = table.trace(position, local);
            let orders = |p: &lensing::internals::tracer::Path| {
                p.crossings().iter().map(|c| c.order).collect::<Vec<_>>()
            };
            assert_eq!(orders(&a), orders(&b), "s {strength}, {local}");
            for c in a.crossings() {
                assert!(
                    (c.position - position).length() > 1e-6,
                    "a crossing at the camera: {c:?}"
                );
            }
        }
        let in_plane = DVec3::new(0.6, 0.0, 0.8);
        assert!(table.trace(position, in_plane).crossings().is_empty());
    }
}

#[test]
fn in_weak_gravity_rays_grazing_the_horizon_ball_meet_it_where_a_straight_line_would() {
    // In flat space the horizon sphere is met where the straight line first reaches r = 1.
    let position = DVec3::new(0.0, 0.0, -3.0);
    let table = RayTable::build(3.0, 0.0);
    let integrator = Integrator::default();
    let edge = (1.0_f64 / 3.0).asin();
    for k in 1..200 {
        // From well inside the ball's edge to a hair inside it.
        let angle = edge * (1.0 - (-(k as f64) * 0.08).exp());
        let local = DVec3::new(angle.sin(), 0.0, angle.cos());
        let along = position.dot(local);
        let t = -along - (along * along - position.length_squared() + 1.0).sqrt();
        let exact = (position + local * t).normalize();
        for (name, ending) in [
            ("table", table.trace(position, local).ending),
            ("integrator", integrator.trace(position, local, 0.0).ending),
        ] {
            let Ending::Horizon { position: hit } = ending else {
                panic!("{name}: angle {angle} (edge {edge}) should hit the ball: {ending:?}");
            };
            assert!(
                hit.angle_between(exact) < 2e-3,
                "{name}: {hit} vs {exact} at {angle}"
            );
        }
    }
}

/// The table's dΘ/dψ of each path, which the exact footprints of stars rest on, against the
/// derivative of the swept angle from the orbit's closed form in elliptic integrals.
#[test]
fn the_tables_end_stretch_is_the_derivative_of_the_escape_angle() {
    let legs = OrbitLegs::new(1.0);
    for r0 in [3.0, 20.0, 300.0] {
        let table = RayTable::from_legs(r0, &legs);
        stretch_is_the_derivative_of_the_escape_angle(r0, &|p, l| table.trace(p, l));
        stretch_is_the_derivative_of_the_escape_angle(r0, &|p, l| legs.trace(p, l));
    }
}

/// `trace`'s dΘ/dψ of rays from radius `r0` in full gravity against the derivative of the
/// exact swept angle.
fn stretch_is_the_derivative_of_the_escape_angle(r0: f64, trace: Trace) {
    use crate::common::orbit::escape_angle;
    let position = DVec3::new(0.0, 0.0, -r0);
    let radial = position.normalize();
    let critical = std::f64::consts::PI
        - lensing::internals::spacetime::exact::shadow_angular_radius(r0).unwrap();
    let mut slopes = Vec::new();
    let even = [0.07, 0.28, 0.52, 0.8, 0.97].map(|f| f * critical);
    // Outward rays of b near b_c, whose legs wind round the photon sphere before they
    // reach the observer: Θ is a difference of two large angles there.
    let capture = capture_impact_parameter(1.0);
    let outward_capture = (capture * (1.0 - 1.0 / r0).sqrt() / r0).asin();
    let near_capture: Vec<f64> = [-1e-2, -1e-3, -1e-4, 1e-4, 1e-3, 1e-2]
        .into_iter()
        .map(|d| outward_capture + d)
        .filter(|&psi| psi > 1e-3)
        .collect();
    let (mut near_known, mut near_unknown) = (0, 0);
    for psi in even
        .into_iter()
        .chain([critical - 0.02, critical - 0.003])
        .chain(near_capture.iter().copied())
    {
        let local = (radial * psi.cos() + DVec3::X * psi.sin()).normalize();
        let path = trace(position, local);
        let is_near = near_capture.contains(&psi);
        // The legs leave the stretch unknown (for the renderer to estimate from the
        // neighbouring samples) very near b_c; everywhere else it is known.
        let Some(stretch) = path.end_stretch else {
            assert!(is_near, "r {r0} ψ {psi}: no stretch");
            near_unknown += 1;
            continue;
        };
        near_known += usize::from(is_near);
        let h = 1e-5;
        let exact =
            (escape_angle(r0, psi + h).unwrap() - escape_angle(r0, psi - h).unwrap()) / (2.0 * h);
        assert!(
            (stretch - exact).abs() < 2e-3 * exact.abs(),
            "r {r0} ψ {psi}: {stretch} vs {exact}"
        );
        slopes.push(exact);
    }
    // What was checked: from nearly straight rays (dΘ/dψ near 1) to rays grazing the photon
    // sphere, where the stretch diverges.
    let least = slopes.iter().copied().fold(f64::INFINITY, f64::min);
    let most = slopes.iter().copied().fold(0.0, f64::max);
    assert!(least < 1.3 && most > 100.0, "dΘ/dψ checked: {slopes:?}");
    assert!(
        near_known >= 2 && near_known + near_unknown == near_capture.len(),
        "r {r0}: {near_known} of the rays near b_c checked"
    );
}

/// The escape direction `trace` gives the ray leaving `position` at angle `psi` from the
/// outward radial direction, towards +x.
fn escape(trace: Trace, position: DVec3, psi: f64) -> DVec3 {
    let local = position.normalize() * psi.cos() + DVec3::X * psi.sin();
    match trace(position, local).ending {
        Ending::Escaped { direction } => direction,
        other => panic!("r {} ψ {psi}: {other:?}", position.length()),
    }
}

/// One set of orbit legs serves observers at every radius: from just outside the photon
/// sphere to far away, the escape directions of the tables made from it are within 1e-5 rad
/// of the exact swept angle (the orbit's closed form in elliptic integrals) and of the
/// integrator, for rays from straight out to within 1e-4 of the shadow's angular radius
/// from its edge.
#[test]
fn tables_from_one_set_of_legs_serve_every_radius_to_within_1e_5_rad() {
    use crate::common::orbit::escape_angle;
    use lensing::internals::spacetime::exact::shadow_angular_radius;
    let legs = OrbitLegs::new(1.0);
    let integrator =
        Integrator::new(Scheme::DormandPrince { tolerance: 1e-11 }, 1_000_000).unwrap();
    let mut checked = 0;
    for r0 in [1.6, 2.0, 3.0, 6.0, 20.0, 100.0, 1000.0, 1e5] {
        let table = RayTable::from_legs(r0, &legs);
        let position = DVec3::new(0.0, 0.0, -r0);
        let shadow = shadow_angular_radius(r0).unwrap();
        let critical = std::f64::consts::PI - shadow;
        let even = (1..1000).map(|i| critical * f64::from(i) / 1000.0);
        let near = (1..=40).map(|i| critical - shadow * 10f64.powf(-f64::from(i) / 10.0));
        // Tangential rays: the observer at or near its orbit's periapsis.
        let tangential =
            (-500..500).map(|i| std::f64::consts::FRAC_PI_2 + 2e-5 * (f64::from(i) + 0.5));
        let per_table = |p, l| table.trace(p, l);
        let on_legs = |p, l| legs.trace(p, l);
        let rays = even.chain(near).chain(tangential).enumerate();
        for ((i, psi), trace) in rays.flat_map(|ray| [(ray, &per_table as Trace), (ray, &on_legs)])
        {
            let found = escape(trace, position, psi);
            // The closed form loses precision far out: the integrator stands in there.
            if r0 <= 1000.0 {
                let theta = escape_angle(r0, psi).unwrap();
                let exact = position.normalize() * theta.cos() + DVec3::X * theta.sin();
                let error = found.angle_between(exact);
                assert!(
                    error <= 1e-5,
                    "r {r0} ψ {psi}: {error:e} rad from the exact"
                );
                checked += 1;
            }
            if i % 10 == 0 || r0 > 1000.0 {
                let local = position.normalize() * psi.cos() + DVec3::X * psi.sin();
                let v = coordinate_direction(position, local, 1.0);
                let Ending::Escaped { direction } = integrator.trace(position, v, 1.0).ending
                else {
                    panic!("r {r0} ψ {psi}: the integrated ray escapes");
                };
                let error = found.angle_between(direction);
                assert!(
                    error <= 1e-5,
                    "r {r0} ψ {psi}: {error:e} rad from the integrator"
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 30000, "{checked}");
}

/// Calls `check` for rays within 1e-6 to 1e-3 rad of the radial axis (of straight in if
/// `inward`, else of straight out) from radii 3, 20 and 1000 in full gravity, with the
/// radius, ψ, the integrator's path and the path of a table of that radius and then of the
/// orbit legs; returns how many paths were checked.
fn along_the_axis(inward: bool, check: impl Fn(f64, f64, &RayPath, &RayPath)) -> usize {
    let legs = OrbitLegs::new(1.0);
    let integrator =
        Integrator::new(Scheme::DormandPrince { tolerance: 1e-11 }, 1_000_000).unwrap();
    let mut checked = 0;
    for r0 in [3.0, 20.0, 1000.0] {
        let table = RayTable::from_legs(r0, &legs);
        let position = DVec3::new(0.0, 0.0, -r0);
        for gap in (0..=30).map(|i| 1e-6 * 10f64.powf(f64::from(i) / 10.0)) {
            let psi = if inward {
                std::f64::consts::PI - gap
            } else {
                gap
            };
            let local = position.normalize() * psi.cos() + DVec3::X * psi.sin();
            let v = coordinate_direction(position, local, 1.0);
            let integrated = integrator.trace(position, v, 1.0);
            for path in [table.trace(position, local), legs.trace(position, local)] {
                check(r0, psi, &integrated, &path);
                checked += 1;
            }
        }
    }
    checked
}

/// The dust column of `path` is the integrator's (of `integrated`) within 1e-4.
fn gathers_the_integrators_dust(r0: f64, psi: f64, integrated: &RayPath, path: &RayPath) {
    let (dust, reference) = (path.dust_after, integrated.dust_after);
    assert!(
        (dust - reference).abs() <= 1e-4 * reference,
        "r {r0} ψ {psi}: dust column {dust} against the integrator's {reference}"
    );
}

/// Near the radial axis, where an orbit's leg is short and its slope steep (b → 0), the
/// tables and the legs still place the observer right: rays within 1e-6 to 1e-3 rad of
/// straight out escape within 1% of their small swept angle of the exact one (and 1e-5 rad),
/// and their dust columns are the integrator's, at radii from 3 to 1000.
#[test]
fn rays_along_the_radial_axis_escape_and_gather_dust_as_the_integrator_says() {
    use crate::common::orbit::escape_angle;
    let checked = along_the_axis(false, |r0, psi, integrated, path| {
        let theta = escape_angle(r0, psi).unwrap();
        let radial = DVec3::new(0.0, 0.0, -1.0);
        let exact = radial * theta.cos() + DVec3::X * theta.sin();
        let Ending::Escaped { direction } = path.ending else {
            panic!("r {r0} ψ {psi}: {:?}", path.ending);
        };
        let error = direction.angle_between(exact);
        assert!(
            error <= 1e-5 && error <= 1e-2 * theta,
            "r {r0} ψ {psi}: {error:e} rad from the exact angle {theta:e}"
        );
        gathers_the_integrators_dust(r0, psi, integrated, path);
    });
    assert_eq!(checked, 3 * 31 * 2);
}

/// The same along the inward axis: rays within 1e-6 to 1e-3 rad of straight in meet the
/// horizon sphere where the integrator says, within 1e-3 of the small angle they sweep
/// round the hole, and gather its dust column. (A table's rows spaced geometrically up to
/// the axis, as they were where the shadow is narrow, made that angle 0.8% short at r = 20
/// and 1.5% at r = 1000: the linear extension past the last row held the secant of a
/// growing spacing.)
#[test]
fn rays_straight_in_meet_the_horizon_where_the_integrator_says() {
    let checked = along_the_axis(true, |r0, psi, integrated, path| {
        let Ending::Horizon { position: expected } = integrated.ending else {
            panic!("r {r0} ψ {psi}: the integrated ray falls in");
        };
        // The angle the ray sweeps round the hole, which the bound is relative to, and
        // angles by their chords (`angle_between` resolves only about 1.5e-8 rad).
        let chord = |a: DVec3, b: DVec3| (a.normalize() - b.normalize()).length();
        let swept = chord(expected, DVec3::new(0.0, 0.0, -r0));
        let Ending::Horizon { position: found } = path.ending else {
            panic!("r {r0} ψ {psi}: {:?}", path.ending);
        };
        let error = chord(found, expected);
        assert!(
            error <= 1e-3 * swept + 1e-12,
            "r {r0} ψ {psi}: {error:e} rad from the integrator's, of {swept:e} swept"
        );
        gathers_the_integrators_dust(r0, psi, integrated, path);
    });
    assert_eq!(checked, 3 * 31 * 2);
}
