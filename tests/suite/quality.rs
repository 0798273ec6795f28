//! Image quality at speed: adaptive sampling against a supersampled reference rendered here,
//! and motion blur against its definition (a static scene blurred is the still; a uniform
//! turntable blurred is the mean of its sub-frame stills).

use std::sync::atomic::AtomicBool;

use lensing::internals::benchmark::quality;
use lensing::internals::render::{Film, render};
use lensing::internals::sequence::Sequence;
use lensing::render_frame;
use lensing::{Adaptive, Sampling};

use crate::common::harness::load;

#[test]
fn adaptive_sampling_comes_close_to_a_supersampled_reference_at_a_fraction_of_its_rays() {
    // The default scene at 160×120 against its 16×16-sample reference, in 8-bit sRGB.
    let adaptive = Sampling::Adaptive(Adaptive::default());
    let [one, refined] = quality(160, 120, &[Sampling::Grid(1), adaptive], 1)[..] else {
        panic!("a comparison for each sampling");
    };
    assert!(
        refined.mean_error < 0.4 * one.mean_error
            && f64::from(refined.p99_error) < 0.4 * f64::from(one.p99_error),
        "1x1: mean {:.3}, p99 {}; adaptive: mean {:.3}, p99 {}",
        one.mean_error,
        one.p99_error,
        refined.mean_error,
        refined.p99_error
    );
}

/// The sequence of `ron` with `motion_blur` added.
fn blurred(ron: &str, motion_blur: &str) -> (Sequence, Sequence) {
    let still = load(ron);
    let with_blur = load(&ron.replacen('(', &format!("(motion_blur: {motion_blur}, "), 1));
    (still, with_blur)
}

/// Frame `index` of `sequence` as `run` renders it, one film per view.
fn frame(sequence: &Sequence, index: u32) -> Vec<Film> {
    render_frame(
        sequence,
        index,
        &sequence.tracer_cache(),
        &AtomicBool::new(false),
    )
    .unwrap()
    .films()
    .to_vec()
}

/// The largest difference between the beauty of two films.
fn largest_difference(a: &Film, b: &Film) -> f32 {
    a.beauty
        .iter()
        .zip(&b.beauty)
        .map(|(a, b)| {
            (a.rgb - b.rgb)
                .abs()
                .max_element()
                .max((a.alpha - b.alpha).abs())
        })
        .fold(0.0, f32::max)
}

#[test]
fn motion_blur_of_a_static_scene_is_the_still() {
    let ron = "(frames: 3, resolution: (48, 36), camera: (position: (0.0, 2.0, -15.0)),
        scene: (disk: (inner: 3.0, outer: 9.0), dust: (strength: 0.05)),
        outputs: [Png(path: \"x.png\")])";
    let (still, with_blur) = blurred(ron, "(shutter: 0.5, samples: 4)");
    assert!(with_blur.motion_blur().is_some());
    let (a, b) = (&frame(&still, 1)[0], &frame(&with_blur, 1)[0]);
    assert!(
        largest_difference(a, b) < 1e-6,
        "{}",
        largest_difference(a, b)
    );
}

#[test]
fn motion_blur_of_a_turntable_is_the_mean_of_its_sub_frame_stills() {
    let ron = "(frames: 12, resolution: (48, 36),
        camera: (orbit: (radius: 14.0, inclination: 8.0)),
        scene: (disk: (inner: 3.0, outer: 9.0)),
        outputs: [Png(path: \"x.png\")])";
    let (shutter, samples) = (0.6, 5);
    let (still, with_blur) = blurred(ron, &format!("(shutter: {shutter}, samples: {samples})"));
    let index = 4;
    // The sub-frames by the documented rule: index + shutter·((i + ½)/samples − ½).
    let sub_frames: Vec<Film> = (0..samples)
        .map(|i| {
            let time =
                f64::from(index) + shutter * ((f64::from(i) + 0.5) / f64::from(samples) - 0.5);
            let view = &still.frame_at(time).views[0];
            render(
                view,
                &view.tracer(&still.tracer_cache(), still.settings()),
                still.settings(),
            )
            .0
        })
        .collect();
    let blurred_frame = &frame(&with_blur, index)[0];
    let mut largest = 0.0_f32;
    for (p, pixel) in blurred_frame.beauty.iter().enumerate() {
        let n = sub_frames.len() as f32;
        let rgb = sub_frames
            .iter()
            .map(|f| f.beauty[p].rgb)
            .sum::<glam::Vec3>()
            / n;
        let alpha = sub_frames.iter().map(|f| f.beauty[p].alpha).sum::<f32>() / n;
        largest = largest
            .max((rgb - pixel.rgb).abs().max_element())
            .max((alpha - pixel.alpha).abs());
    }
    assert!(largest < 1e-5, "{largest}");
    // And it is not the still of its own time: the camera moved while the shutter was open.
    assert!(largest_difference(&frame(&still, index)[0], blurred_frame) > 0.01);
}

#[test]
fn a_still_ignores_motion_blur() {
    let ron = "(resolution: (8, 6), outputs: [Png(path: \"x.png\")])";
    let (_, with_blur) = blurred(ron, "(shutter: 0.5, samples: 8)");
    assert!(with_blur.motion_blur().is_none());
}
