//! Runs that cannot be turned against the user's other files: a link planted where a run
//! keeps its own records is refused rather than written through, no output may be one of
//! the render's inputs, and no output may lie inside another's kept frames.

use crate::common::harness::{Scratch, lensing, orbit_shot};

/// Plants a symbolic link at `name` in `dir` to the file or folder `target`.
#[cfg(unix)]
fn plant(dir: &Scratch, name: &str, target: &str) {
    let link = dir.join(name);
    std::fs::create_dir_all(link.parent().unwrap()).unwrap();
    std::os::unix::fs::symlink(dir.join(target), &link).unwrap();
}

#[test]
#[cfg(unix)]
fn a_link_planted_at_a_runs_own_file_is_refused_and_its_target_untouched() {
    let cases = [
        (
            "Png(path: \"out/f.####.png\")",
            "out/.f.####.png.lock",
            &[][..],
        ),
        (
            "Png(path: \"out/f.####.png\")",
            "out/.f.####.png.manifest",
            &[],
        ),
        (
            "Png(path: \"out/f.####.png\")",
            "out/.f.####.png.frames-1-2.lock",
            &["--frames", "1..2"],
        ),
        ("Gif(path: \"out/a.gif\")", "out/.a.gif.frames", &[]),
        (
            "Gif(path: \"out/a.gif\")",
            "out/.a.gif.frames/frames.manifest",
            &[],
        ),
    ];
    for (outputs, planted, frames) in cases {
        let dir = Scratch::new("planted");
        orbit_shot(&dir, "shot", 3, (16, 12), outputs);
        std::fs::write(dir.join("precious.txt"), b"keep me").unwrap();
        std::fs::create_dir(dir.join("elsewhere")).unwrap();
        let is_folder = planted.ends_with(".frames");
        plant(
            &dir,
            planted,
            if is_folder {
                "elsewhere"
            } else {
                "precious.txt"
            },
        );
        for command in ["check", "render"] {
            let stderr = lensing([command, "shot.ron"])
                .args(frames)
                .dir(dir.path())
                .refused(2, "outputs[0].path");
            assert!(
                stderr.contains(planted) && stderr.contains("a symbolic link"),
                "{planted}: {stderr}"
            );
        }
        assert_eq!(std::fs::read(dir.join("precious.txt")).unwrap(), b"keep me");
        assert_eq!(std::fs::read_dir(dir.join("elsewhere")).unwrap().count(), 0);
        let link = std::fs::symlink_metadata(dir.join(planted)).unwrap();
        assert!(
            link.file_type().is_symlink(),
            "{planted}: the link was removed"
        );
        let rendered = std::fs::read_dir(dir.join("out"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|name| !name.starts_with('.'))
            .collect::<Vec<_>>();
        assert!(rendered.is_empty(), "{planted}: wrote {rendered:?}");
    }
}

#[test]
#[cfg(unix)]
fn an_output_folder_the_user_linked_is_followed() {
    let dir = Scratch::new("linked-output");
    orbit_shot(&dir, "shot", 2, (16, 12), "Gif(path: \"out/a.gif\")");
    std::fs::create_dir(dir.join("real")).unwrap();
    plant(&dir, "out", "real");
    lensing(["render", "shot.ron"]).dir(dir.path()).ok();
    assert!(dir.join("real/a.gif").is_file());
    assert!(!dir.join("real/.a.gif.frames").exists(), "kept frames left");
}
