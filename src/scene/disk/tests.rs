//! Unit tests of `scene::disk`.

use super::*;
use glam::DVec3;

fn crossing(x: f64, z: f64, face: Face) -> DiskCrossing {
    DiskCrossing {
        position: DVec3::new(x, 0.0, z),
        direction: DVec3::NEG_Y,
        face,
        order: 1,
        dust_before: 0.0,
    }
}

const FAR: StaticObserver = StaticObserver {
    radius: 1e9,
    strength: 1.0,
};

fn checker_disk() -> Disk {
    Disk {
        inner: 2.0,
        outer: 10.0,
        opacity: 1.0,
        shading: DiskShading::Checker(Checker {
            rings: 4,
            sectors: 4,
            top: [Vec3::ONE, Vec3::Z],
            bottom: [Vec3::ONE, Vec3::Y],
        }),
    }
}

#[test]
fn azimuth_turns_counter_clockwise_seen_from_above() {
    assert!(azimuth(1.0, 0.0).abs() < 1e-7);
    assert!((azimuth(0.0, -1.0) - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
    assert!((azimuth(0.0, 1.0) - 1.5 * std::f32::consts::PI).abs() < 1e-6);
}

#[test]
fn crossings_outside_the_radii_miss_the_disk() {
    let disk = checker_disk();
    assert!(disk.shade(&crossing(1.9, 0.0, Face::Top), FAR).is_none());
    assert!(disk.shade(&crossing(0.0, 10.1, Face::Top), FAR).is_none());
    assert!(disk.shade(&crossing(2.0, 0.0, Face::Top), FAR).is_some());
}

#[test]
fn checker_alternates_and_faces_differ() {
    let disk = checker_disk();
    let at = |x, z, face| disk.shade(&crossing(x, z, face), FAR).unwrap().colour;
    // First ring, first sector (φ just above 0: z slightly negative).
    assert_eq!(at(2.5, -0.1, Face::Top), Vec3::ONE);
    assert_eq!(at(4.5, -0.1, Face::Top), Vec3::Z);
    assert_eq!(at(4.5, -0.1, Face::Bottom), Vec3::Y);
    // Next sector (φ just above 90°) flips the parity.
    assert_eq!(at(-0.1, -2.5, Face::Top), Vec3::Z);
}

#[test]
fn face_on_light_from_the_isco_seen_from_far_away_has_one_plus_z_root_two() {
    // Light leaving the ISCO straight up (λ = 0), traced from above: 1 + z = √2.
    let disk = checker_disk();
    let at = crossing(3.0, 0.0, Face::Top);
    let sample = disk.shade(&at, FAR).unwrap();
    assert!((1.0 / exact_redshift(&at, FAR) - 2.0_f32.sqrt()).abs() < 1e-6);
    assert_eq!(sample.point.temperature, 0.0);
}

#[test]
fn shift_switches_leave_only_the_parts_asked_for() {
    let shading = |doppler, gravitational| {
        DiskShading::Blackbody(Blackbody::new(
            blackbody::TemperatureProfile::PowerLaw { inner: 1e4 },
            Shifts {
                doppler,
                gravitational,
            },
            false,
            1.0,
        ))
    };
    // Light leaving r = 4 along the disk's motion (λ = b = 4), seen from r_obs = 50.
    let at = DiskCrossing {
        position: DVec3::new(4.0, 0.0, 0.0),
        direction: DVec3::Z,
        face: Face::Top,
        order: 1,
        dust_before: 0.0,
    };
    let observer = StaticObserver {
        radius: 50.0,
        strength: 1.0,
    };
    let temperature = |doppler, gravitational| {
        let disk = Disk {
            shading: shading(doppler, gravitational),
            ..checker_disk()
        };
        let inner = disk.inner;
        let sample = disk.shade(&at, observer).unwrap();
        f64::from(sample.point.temperature) / (1e4 * (4.0 / inner).powf(-0.75))
    };
    let lambda = 4.0 / (1.0 - 1.0 / 4.0_f64).sqrt();
    let (v, omega) = (1.0 / 6.0_f64.sqrt(), 1.0 / 128.0_f64.sqrt());
    let doppler = (1.0 - omega * lambda) / (1.0 - v * v).sqrt();
    let gravitational = ((1.0 - 1.0 / 50.0) / (1.0 - 1.0 / 4.0_f64)).sqrt();
    let close = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-6;
    assert!(close(temperature(false, false), 1.0));
    assert!(close(temperature(true, false), 1.0 / doppler));
    assert!(close(temperature(false, true), 1.0 / gravitational));
    assert!(close(
        temperature(true, true),
        1.0 / (doppler * gravitational)
    ));
    assert!(
        temperature(true, true) > 1.0,
        "light moving with the gas is blueshifted"
    );
}

#[test]
fn blackbody_hits_report_the_observed_temperature() {
    let disk = Disk {
        inner: 3.0,
        outer: 10.0,
        opacity: 1.0,
        shading: DiskShading::Blackbody(Blackbody::new(
            blackbody::TemperatureProfile::PowerLaw { inner: 1e4 },
            Shifts::EXACT,
            false,
            1.0,
        )),
    };
    let sample = disk.shade(&crossing(3.0, 0.0, Face::Top), FAR).unwrap();
    let expected = 1e4 / 2.0_f32.sqrt();
    assert!((sample.point.temperature / expected - 1.0).abs() < 1e-6);
    assert!(sample.colour.max_element() > 0.0);
}
