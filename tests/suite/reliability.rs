//! Output that can be trusted: an interrupted render resumes to the very bytes of an
//! uninterrupted one, Ctrl-C stops cleanly, and no mangled input makes the loader or the
//! frame evaluation panic.

use std::panic::AssertUnwindSafe;
use std::path::Path;

use lensing::Sampling;
use lensing::internals::render::render;
use lensing::internals::sequence::{Overrides, Sequence};
use lensing::internals::tracer::{Integrator, TracerCache, TracerMode};

use crate::common::harness::{Scratch, lensing, orbit_shot};

/// Four frames written as PNG and EXR into the folder `out` of `dir`.
fn shot(dir: &Scratch, out: &str) -> std::path::PathBuf {
    let outputs = format!("Png(path: \"{out}/f.####.png\"), Exr(path: \"{out}/f.####.exr\")");
    orbit_shot(dir, out, 4, (48, 36), &outputs)
}

/// The files of a folder, sorted, with their bytes.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    files.sort();
    files
}

/// The finished output files of `files`: the run's hidden lock, manifest and temporary
/// files left out.
fn visible(files: Vec<(String, Vec<u8>)>) -> Vec<(String, Vec<u8>)> {
    files
        .into_iter()
        .filter(|(n, _)| !n.starts_with('.'))
        .collect()
}

/// The names of `files`.
fn names(files: &[(String, Vec<u8>)]) -> Vec<&str> {
    files.iter().map(|(name, _)| name.as_str()).collect()
}

#[test]
fn a_killed_render_resumes_to_the_same_bytes_as_an_uninterrupted_one() {
    let dir = Scratch::new("resume");
    let whole = shot(&dir, "whole");
    lensing(["render"]).arg(&whole).dir(dir.path()).ok();
    let resumed = shot(&dir, "resumed");
    lensing(["render"])
        .arg(&resumed)
        .dir(dir.path())
        .spawn_held(1, dir.join("hold"))
        .kill();
    // Killed after frames 0 and 1: their files are there, and nothing of frames 2 and 3.
    let out = dir.join("resumed");
    assert_eq!(
        names(&visible(contents(&out))),
        ["f.0001.exr", "f.0001.png", "f.0002.exr", "f.0002.png"]
    );
    // What a kill in the middle of writing frame 2 would leave besides: its temporary file.
    std::fs::write(
        out.join(".f.0003.png.0000000100000000.partial"),
        b"half a PNG",
    )
    .unwrap();
    let result = lensing(["render"])
        .arg(&resumed)
        .arg("--resume")
        .dir(dir.path())
        .ok();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("skipped 2 frames"), "{stderr}");
    let (a, b) = (
        visible(contents(&dir.join("whole"))),
        visible(contents(&out)),
    );
    assert_eq!(a.len(), 8);
    assert!(
        a == b,
        "the resumed render differs from the uninterrupted one"
    );
}

#[cfg(unix)]
#[test]
fn ctrl_c_sigterm_and_sighup_stop_cleanly_keeping_finished_frames() {
    for signal in ["INT", "TERM", "HUP"] {
        stops_cleanly_at(signal);
    }
}

/// A render sent `signal` after its first frame stops as at Ctrl-C.
#[cfg(unix)]
fn stops_cleanly_at(signal: &str) {
    let dir = Scratch::new("interrupt");
    let file = shot(&dir, "out");
    let output = lensing(["render"])
        .arg(&file)
        .dir(dir.path())
        .spawn_held(0, dir.join("hold"))
        .signal(signal);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("interrupted after 1 finished frames: their 2 files are kept")
            && stderr.contains("--resume"),
        "{stderr}"
    );
    let files = contents(&dir.join("out"));
    assert_eq!(
        names(&visible(files.clone())),
        ["f.0001.exr", "f.0001.png"],
        "frame 0's files, and only those"
    );
    assert!(
        files.iter().all(|(name, _)| !name.ends_with(".partial")),
        "temporary files left: {:?}",
        names(&files)
    );
    let (_, png) = &files.iter().find(|(name, _)| name == "f.0001.png").unwrap();
    image::load_from_memory(png).expect("the kept frame decodes");
}

/// A tiny deterministic generator (64-bit LCG).
struct Random(u64);

impl Random {
    fn below(&mut self, n: usize) -> usize {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 33) as usize) % n.max(1)
    }
}

/// `text` with one random edit: a character replaced, deleted or duplicated, or a short
/// span of RON punctuation, digits or names inserted.
fn mutate(text: &str, random: &mut Random) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    let at = random.below(chars.len());
    let alphabet: Vec<char> = "(),:[]\"-.0123456789eE#NaNinf Spherical frame keys Some None 1e308"
        .chars()
        .collect();
    match random.below(4) {
        0 => chars[at] = alphabet[random.below(alphabet.len())],
        1 => {
            chars.remove(at);
        }
        2 => {
            let c = chars[at];
            chars.insert(at, c);
        }
        _ => {
            for _ in 0..=random.below(4) {
                chars.insert(at, alphabet[random.below(alphabet.len())]);
            }
        }
    }
    chars.into_iter().collect()
}

#[test]
fn mangled_sequence_files_never_make_the_loader_or_a_frame_panic() {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("sequences");
    let mut random = Random(0x1e25);
    let mut loaded = 0;
    // One set of back-ends per tracer mode and integrator, shared by the files asking for
    // them: a ray table depends only on the observer's radius and gravity, so the many
    // files keeping the camera where it was build it once.
    let mut caches: Vec<((TracerMode, Integrator), TracerCache)> = Vec::new();
    for entry in std::fs::read_dir(examples).unwrap() {
        let path = entry.unwrap().path();
        let original = std::fs::read_to_string(&path).unwrap();
        for _ in 0..60 {
            let mut text = original.clone();
            for _ in 0..=random.below(3) {
                text = mutate(&text, &mut random);
            }
            let outcome = std::panic::catch_unwind(AssertUnwindSafe(|| {
                let overrides = Overrides {
                    resolution: Some((8, 6)),
                    samples: Some(Sampling::Grid(1)),
                    ..Overrides::default()
                };
                let Ok(sequence) = Sequence::from_ron(&text, &path, &overrides) else {
                    return false;
                };
                let spec = sequence.frame(sequence.frames() - 1);
                let settings = sequence.settings().with_passes(true);
                let key = (sequence.tracer(), *sequence.integrator());
                if !caches.iter().any(|(k, _)| *k == key) {
                    caches.push((key, sequence.tracer_cache()));
                }
                let (_, cache) = caches.iter().find(|(k, _)| *k == key).unwrap();
                let view = &spec.views[0];
                render(view, &view.tracer(cache, &settings), &settings);
                true
            }));
            match outcome {
                Ok(true) => loaded += 1,
                Ok(false) => {}
                Err(payload) => {
                    let message = payload.downcast_ref::<String>().map_or("", String::as_str);
                    panic!(
                        "panicked ({message}) on this text of {}:\n{text}",
                        path.display()
                    )
                }
            }
        }
    }
    assert!(
        loaded > 20,
        "only {loaded} mutated files were valid: the test exercises too little"
    );
}

/// The files of `folder` and their bytes, the run's hidden files left out.
fn finished_files(folder: &Path) -> Vec<(String, Vec<u8>)> {
    visible(contents(folder))
}

#[test]
fn every_frames_range_and_every_resume_writes_the_bytes_of_a_whole_render() {
    // An orbit traced through ray tables, every EXR pass written: the tables' radius must
    // not depend on which frame a run starts at.
    let dir = Scratch::new("ranges-identical");
    let shot = |out: &str| {
        dir.write(
            &format!("{out}.ron"),
            format!(
                "(frames: 30, resolution: (40, 30), samples: 1,
                  camera: (orbit: (radius: 11.0, inclination: 17.0, turns: 0.6)),
                  scene: (disk: (inner: 3.0, outer: 9.0)),
                  outputs: [Exr(path: \"{out}/f.####.exr\", precision: Float),
                            Png(path: \"{out}/f.####.png\")])"
            ),
        )
    };
    lensing(["render"]).arg(shot("whole")).dir(dir.path()).ok();
    let parts = shot("parts");
    for range in ["14..30", "0..14"] {
        lensing(["render"])
            .arg(&parts)
            .args(["--frames", range])
            .dir(dir.path())
            .ok();
    }
    let resumed = shot("resumed");
    lensing(["render"])
        .arg(&resumed)
        .dir(dir.path())
        .spawn_held(4, dir.join("hold"))
        .kill();
    lensing(["render"])
        .arg(&resumed)
        .arg("--resume")
        .dir(dir.path())
        .ok();
    let whole = finished_files(&dir.join("whole"));
    assert_eq!(whole.len(), 60);
    for other in ["parts", "resumed"] {
        let files = finished_files(&dir.join(other));
        assert_eq!(names(&files), names(&whole), "{other}");
        for ((name, a), (_, b)) in whole.iter().zip(&files) {
            assert!(a == b, "{other}/{name} differs from the whole render's");
        }
    }
}
