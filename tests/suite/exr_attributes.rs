//! The standard attributes of EXR frames (rate, time code, camera matrices, `lensing/*`) and
//! multi-view stereo files, read back by the OpenEXR bindings and oiiotool and checked
//! against the camera's geometry computed here.

use glam::{DVec3, DVec4};

use crate::common::harness::{Scratch, lensing};
use crate::common::oracle::{run_oracle, run_tool};

/// The attributes `exr_header.py` prints, by name.
struct Header(Vec<(String, Vec<String>)>);

impl Header {
    fn read(file: &std::path::Path) -> Option<Header> {
        let out = run_oracle("exr_header.py", &["OpenEXR"], &[file.to_str().unwrap()])?;
        Some(Header(
            out.lines()
                .map(|line| {
                    let mut words = line.split_whitespace().map(str::to_string);
                    (words.next().unwrap_or_default(), words.collect())
                })
                .collect(),
        ))
    }

    fn words(&self, name: &str) -> &[String] {
        self.0
            .iter()
            .find(|(n, _)| n == name)
            .map_or_else(|| panic!("no {name} attribute"), |(_, w)| w.as_slice())
    }

    fn numbers(&self, name: &str) -> Vec<f64> {
        self.words(name)
            .iter()
            .map(|w| w.parse().unwrap())
            .collect()
    }

    fn has(&self, name: &str) -> bool {
        self.0.iter().any(|(n, _)| n == name)
    }
}

/// `point` through the row-vector matrix `m` (16 values, row by row), divided by w.
fn transform(m: &[f64], point: DVec3) -> DVec3 {
    let p = DVec4::new(point.x, point.y, point.z, 1.0);
    let column = |c: usize| p.x * m[c] + p.y * m[4 + c] + p.z * m[8 + c] + p.w * m[12 + c];
    DVec3::new(column(0), column(1), column(2)) / column(3)
}

#[test]
fn exr_frames_record_rate_time_code_and_the_pinhole_camera() {
    let dir = Scratch::new("exr-attributes");
    let file = dir.write(
        "shot.ron",
        "(frames: 3, fps: (30000, 1001), resolution: (48, 27), samples: 1,
          camera: (position: (3.0, 4.0, -12.0), fov: 50.0),
          outputs: [Exr(path: \"out/f.####.exr\", start_number: 1001, passes: [Beauty]),
                    Exr(path: \"out/wide.####.exr\", passes: [Beauty])])",
    );
    lensing(["render"]).arg(&file).dir(dir.path()).ok();
    let last = dir.join("out/f.1003.exr");
    let Some(header) = Header::read(&last) else {
        return;
    };
    assert_eq!(header.words("fps"), ["30000", "1001"]);
    // Frame index 2 at a nominal 30 fps: 00:00:00:02, non-drop.
    assert_eq!(header.numbers("timecode"), [0.0, 0.0, 0.0, 2.0, 0.0]);
    assert_eq!(header.numbers("frame"), [1003.0]);
    let position = DVec3::new(3.0, 4.0, -12.0);
    let recorded = header.numbers("position");
    assert!((DVec3::from_slice(&recorded) - position).length() < 1e-5);
    assert!((header.numbers("fov")[0] - 50.0).abs() < 1e-4);

    // The camera looks at the hole with +y up: build its axes here.
    let forward = -position.normalize();
    let right = forward.cross(DVec3::Y).normalize();
    let up = right.cross(forward);
    let to_camera = header.numbers("world_to_camera");
    let close = |a: DVec3, b: DVec3| (a - b).length() < 1e-4 * (1.0 + b.length());
    assert!(close(transform(&to_camera, position), DVec3::ZERO));
    let distance = position.length();
    assert!(close(
        transform(&to_camera, DVec3::ZERO),
        DVec3::new(0.0, 0.0, -distance)
    ));
    assert!(close(transform(&to_camera, position + up), DVec3::Y));
    assert!(close(transform(&to_camera, position + right), DVec3::X));

    // worldToNDC: the hole at the centre, the top and right edges of the window at ±1.
    let to_ndc = header.numbers("world_to_ndc");
    let tan = 25.0_f64.to_radians().tan();
    let aspect = 48.0 / 27.0;
    let ndc = |p: DVec3| transform(&to_ndc, p).truncate();
    assert!(ndc(DVec3::ZERO).length() < 1e-5);
    let top = position + 5.0 * (forward + tan * up);
    assert!((ndc(top) - glam::DVec2::new(0.0, 1.0)).length() < 1e-4);
    let corner = position + 2.0 * (forward - tan * aspect * right - tan * up);
    assert!((ndc(corner) - glam::DVec2::new(-1.0, -1.0)).length() < 1e-4);
    assert!(!header.has("views"), "a single view is not multi-view");

    // The time code counts from the sequence's first frame whatever the file numbers.
    let first = Header::read(&dir.join("out/wide.0001.exr")).unwrap();
    assert_eq!(first.numbers("timecode"), [0.0; 5]);
    assert_eq!(first.numbers("frame"), [1.0]);

    // oiiotool, a reader nobody here wrote, sees the same rate and time code.
    if let Some(info) = run_tool("oiiotool", &["--info", "-v", last.to_str().unwrap()]) {
        for expected in ["framesPerSecond: 30000/1001", "00:00:00:02", "worldToNDC"] {
            assert!(info.contains(expected), "no {expected} in:\n{info}");
        }
    }
}

#[test]
fn a_multi_view_exr_holds_both_eyes_with_the_right_one_prefixed() {
    let dir = Scratch::new("exr-multiview");
    let file = dir.write(
        "pair.ron",
        "(resolution: (24, 16), samples: 1,
          camera: (position: (0.0, 2.0, -15.0), stereo: (baseline: 0.5)),
          scene: (disk: (inner: 3.0, outer: 9.0)),
          outputs: [Exr(path: \"out/both.exr\", layout: MultiView, passes: [Beauty, Disk]),
                    Exr(path: \"out/eye.exr\", layout: Separate, passes: [Beauty, Disk])])",
    );
    lensing(["render"]).arg(&file).dir(dir.path()).ok();
    let both = dir.join("out/both.exr");
    let Some(header) = Header::read(&both) else {
        return;
    };
    assert_eq!(header.words("views"), ["left", "right"]);
    let channels = header.words("channels");
    for name in [
        "R",
        "A",
        "disk.radius",
        "right.R",
        "right.A",
        "right.disk.radius",
    ] {
        assert!(
            channels.iter().any(|c| c == name),
            "no {name} in {channels:?}"
        );
    }
    assert_eq!(channels.len(), 2 * 9, "{channels:?}");
    // The default view's camera is the left eye's: half the baseline to the camera's left.
    let left = Header::read(&dir.join("out/eye.left.exr")).unwrap();
    assert_eq!(header.numbers("position"), left.numbers("position"));
    let x = header.numbers("position")[0];
    assert!((x - 0.25).abs() < 1e-6, "left eye at x = {x}");
    // Each view holds exactly that eye's image.
    let (both, left, right) = (
        both.to_str().unwrap(),
        dir.join("out/eye.left.exr"),
        dir.join("out/eye.right.exr"),
    );
    for (prefix, eye) in [("", &left), ("right.", &right)] {
        let out = run_oracle(
            "same_channels.py",
            &["numpy", "OpenEXR"],
            &[both, prefix, eye.to_str().unwrap()],
        )
        .unwrap();
        assert!(out.contains("ok"), "{out}");
    }
    if let Some(info) = run_tool("oiiotool", &["--info", "-v", both]) {
        for expected in ["multiView", "right.disk.radius", "18 channel"] {
            assert!(info.contains(expected), "no {expected} in:\n{info}");
        }
    }
}

#[test]
fn the_sky_stmap_relenses_a_plate_with_the_oiiotool_command_of_the_format_docs() {
    // The sky is a smooth panorama; the same plate warped through sky.u/sky.v by the
    // documented command, times the sky's transmittance 1 − A and its blueshift's fourth
    // power, must give the sky pass: oiiotool is the oracle here.
    let dir = Scratch::new("stmap");
    let at = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let pattern = "fill:topleft=0.9,0.2,0.1:topright=0.1,0.8,0.3:bottomleft=0.2,0.3,0.9:bottomright=0.9,0.9,0.8";
    let Some(_) = run_tool(
        "oiiotool",
        &[
            "--pattern",
            pattern,
            "256x128",
            "3",
            "-d",
            "uint8",
            "-o",
            &at("plate.png"),
        ],
    ) else {
        return;
    };
    let file = dir.write(
        "shot.ron",
        "(resolution: (64, 48), samples: 1, camera: (position: (0.0, 1.0, -15.0)),
          scene: (sky: Image(path: \"plate.png\"), disk: (inner: 3.0, outer: 9.0),
                  dust: (strength: 0.05)),
          outputs: [Exr(path: \"shot.exr\", precision: Float)])",
    );
    lensing(["--quiet", "render"])
        .arg(&file)
        .dir(dir.path())
        .ok();
    // The blueshift of light from infinity at the static observer: 1/sqrt(1 − 1/r), and
    // radiance goes as its fourth power.
    let r = (1.0_f64 + 15.0 * 15.0).sqrt();
    let shift4 = format!("{:.6}", 1.0 / (1.0 - 1.0 / r).powi(2));
    let (plate, shot) = (at("plate.png"), at("shot.exr"));
    let relensed = at("relensed.exr");
    let command: Vec<&str> = vec![
        &plate,
        "--colorconvert",
        "sRGB",
        "linear",
        &shot,
        "--ch",
        "sky.u,sky.v",
        "--st_warp:flip_t=1:filter=lanczos3",
        "--cut",
        "64x48+0+0",
        "--mulc",
        &shift4,
        &shot,
        "--ch",
        "A",
        "--mulc",
        "-1",
        "--addc",
        "1",
        "--ch",
        "0,0,0",
        "--mul",
        "-o",
        &relensed,
    ];
    run_tool("oiiotool", &command).expect("oiiotool ran above");
    let sky = at("sky.exr");
    run_tool(
        "oiiotool",
        &[&shot, "--ch", "R=sky.R,G=sky.G,B=sky.B", "-o", &sky],
    );
    // Within 0.02 everywhere but the photon ring, where a pixel spans much of the plate and
    // the renderer's filtering and the warp's differ.
    let diff = run_tool(
        "oiiotool",
        &[
            &relensed,
            &sky,
            "--fail",
            "0.02",
            "--failpercent",
            "3",
            "--diff",
        ],
    )
    .expect("oiiotool ran above");
    let mean: f64 = diff
        .lines()
        .find_map(|l| l.trim().strip_prefix("Mean error = "))
        .unwrap_or_else(|| panic!("no mean error in {diff}"))
        .parse()
        .unwrap();
    assert!(mean < 0.005, "{diff}");
}
