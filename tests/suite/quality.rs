//! Image quality at speed: adaptive sampling against a supersampled reference rendered here,
//! and motion blur against its definition (a static scene blurred is the still; a blurred
//! turntable's pixels are the means of the stills at their own instants) and against a blur
//! of many more time samples.

use std::sync::atomic::AtomicBool;

use lensing::internals::benchmark::quality;
use lensing::internals::color::srgb::luminance;
use lensing::internals::render::{Beauty, Film, Instants, render};
use lensing::internals::sequence::Sequence;
use lensing::render_frame;
use lensing::{Adaptive, Sampling};

use crate::common::harness::{Scratch, lensing, load};
use crate::common::oracle::run_oracle;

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
    assert!(!with_blur.moves_while_open(1), "nothing moves");
    let (a, b) = (&frame(&still, 1)[0], &frame(&with_blur, 1)[0]);
    assert!(
        largest_difference(a, b) < 1e-6,
        "{}",
        largest_difference(a, b)
    );
}

#[test]
fn motion_blur_of_a_turntable_is_the_mean_of_the_stills_at_each_pixels_instants() {
    // Nothing here is shaded over a footprint (a black sky, a disk of one colour, dust) and
    // a pixel has one sample: a pixel seen at an instant is the still's pixel then.
    let ron = "(frames: 12, resolution: (48, 36), samples: 1,
        camera: (orbit: (radius: 14.0, inclination: 8.0)),
        scene: (sky: Black, disk: (inner: 3.0, outer: 9.0,
            shading: Solid(colour: (1.0, 0.6, 0.2))), dust: (strength: 0.05)),
        outputs: [Png(path: \"x.png\")])";
    let (shutter, samples) = (0.6, 5_u32);
    let (still, with_blur) = blurred(ron, &format!("(shutter: {shutter}, samples: {samples})"));
    let index = 4;
    let blur = with_blur.motion_blur().expect("the sequence is blurred");
    assert!(with_blur.moves_while_open(index));
    // The instants by the documented rule: index + shutter·((j + ½)/n − ½), n of them.
    let per = blur.instants_per_stratum();
    let n = samples * per;
    assert!(n >= 256, "{n}");
    let times = with_blur.exposure_times(index);
    assert_eq!(times.len(), n as usize);
    for (j, &time) in times.iter().enumerate() {
        let rule = f64::from(index) + shutter * ((j as f64 + 0.5) / f64::from(n) - 0.5);
        assert!((time - rule).abs() < 1e-12, "{j}: {time} against {rule}");
    }
    let stills: Vec<Film> = times
        .iter()
        .map(|&time| {
            let view = &still.frame_at(time).views[0];
            let tracer = view.tracer(&still.tracer_cache(), still.settings());
            render(view, &tracer, still.settings()).0
        })
        .collect();
    let rendered = render_frame(
        &with_blur,
        index,
        &with_blur.tracer_cache(),
        &AtomicBool::new(false),
    )
    .expect("the frame renders");
    let blurred_frame = &rendered.films()[0];
    let (width, height) = (blurred_frame.width, blurred_frame.height);
    // The range of each pixel's luminance over its strata, kept at the high 16 bits of each
    // f32 (as documented), says whether it moves: by more than half its middle (+ 0.002).
    let kept = |l: f32| f32::from_bits(l.max(0.0).to_bits() & 0xffff_0000);
    let (mut exact, mut lit, mut moving) = (0, 0, 0);
    for y in 0..height {
        for x in 0..width {
            let p = (y * width + x) as usize;
            let seen: Vec<Beauty> = (0..samples)
                .map(|s| {
                    let instant = Instants::of_stratum(index, s, per).of_pixel(x, y);
                    stills[(s * per) as usize + instant].beauty[p]
                })
                .collect();
            let levels: Vec<f32> = seen.iter().map(|b| kept(luminance(b.rgb))).collect();
            let (low, high) = levels
                .iter()
                .fold((f32::MAX, 0.0_f32), |(l, h), &v| (l.min(v), h.max(v)));
            let pixel = blurred_frame.beauty[p];
            if high - low > 0.5 * (0.5 * (low + high) + 0.002) {
                // More time samples: within what the pixel and its neighbours show while
                // the shutter is open.
                moving += 1;
                let mut least = glam::Vec3::splat(f32::MAX);
                let mut most = glam::Vec3::ZERO;
                for film in &stills {
                    for (i, j) in (-1..=1).flat_map(|j| (-1..=1).map(move |i| (i, j))) {
                        let (c, r) = (x as i32 + i, y as i32 + j);
                        if c >= 0 && r >= 0 && c < width as i32 && r < height as i32 {
                            let rgb = film.beauty[(r as u32 * width + c as u32) as usize].rgb;
                            least = least.min(rgb);
                            most = most.max(rgb);
                        }
                    }
                }
                assert!(
                    pixel.rgb.cmpge(least - 1e-4).all() && pixel.rgb.cmple(most + 1e-4).all(),
                    "({x}, {y}): {} outside {least}..{most}",
                    pixel.rgb
                );
                continue;
            }
            let mean = seen.iter().map(|b| b.rgb).sum::<glam::Vec3>() / samples as f32;
            let alpha = seen.iter().map(|b| b.alpha).sum::<f32>() / samples as f32;
            let off = (mean - pixel.rgb)
                .abs()
                .max_element()
                .max((alpha - pixel.alpha).abs());
            assert!(off < 1e-5, "({x}, {y}): {} against {mean}", pixel.rgb);
            exact += 1;
            lit += usize::from(luminance(mean) > 1e-3);
        }
    }
    // The premises: both kinds of pixel are there, and the exact ones are not all black.
    assert!(
        exact > 200 && lit > 100 && moving > 50,
        "{exact} {lit} {moving}"
    );
    // The rays: a stratum's per pixel, then 3·5 extra time samples of one ray each for
    // every moving pixel.
    let strata_rays = u64::from(samples * width * height);
    assert_eq!(rendered.stats().rays, strata_rays + moving * 15);
    // And it is not the still of its own time: the camera moved while the shutter was open.
    assert!(largest_difference(&frame(&still, index)[0], blurred_frame) > 0.01);
}

#[test]
fn the_fly_by_blurs_into_ramps_close_to_a_blur_of_64_time_samples() {
    // tests/scenes/flyby.ron is sequences/flyby.ron as it was before each pixel had times
    // of its own; frame 30 is its fastest, a 42-pixel blur, which 8 shared times left as 8
    // flat steps.
    let dir = Scratch::new("flyby-blur");
    let scene = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/flyby.ron"),
    )
    .unwrap();
    let shipped = "motion_blur: (shutter: 0.5, samples: 8),";
    assert!(scene.contains(shipped), "the scene blurs as shipped");
    let render = |name: &str, blur: &str| {
        let outputs = scene.find("outputs: [").expect("the scene has outputs");
        let text = format!(
            "{}outputs: [Png(path: \"{}/{name}.####.png\")])\n",
            &scene[..outputs].replace(shipped, blur),
            dir.path().display()
        );
        let file = dir.write(&format!("{name}.ron"), text);
        lensing(["--quiet", "render", "--frames", "30"])
            .arg(&file)
            .ok();
        let png = dir.join(format!("{name}.0031.png"));
        assert!(png.exists(), "{} was written", png.display());
        png.to_string_lossy().into_owned()
    };
    let frame = render("frame", shipped);
    let reference = render("reference", "motion_blur: (shutter: 0.5, samples: 64),");
    let unblurred = render("unblurred", "");
    let Some(out) = run_oracle("blur_steps.py", &["PIL"], &[&frame, &reference, &unblurred]) else {
        return;
    };
    let figure = |name: &str| -> f64 {
        let field = out
            .split_whitespace()
            .find_map(|f| f.strip_prefix(&format!("{name}=")))
            .unwrap_or_else(|| panic!("no {name} in {out}"));
        field.parse().unwrap()
    };
    assert!(
        figure("changed") > 2000.0,
        "the shutter changes the frame: {out}"
    );
    assert!(figure("flat") <= 0.03, "{out}");
    assert!(figure("changed_mean") <= 3.0, "{out}");
    assert!(figure("frame_mean") <= 0.5, "{out}");
}

#[test]
fn a_still_ignores_motion_blur() {
    let ron = "(resolution: (8, 6), outputs: [Png(path: \"x.png\")])";
    let (_, with_blur) = blurred(ron, "(shutter: 0.5, samples: 8)");
    assert!(with_blur.motion_blur().is_none());
}
