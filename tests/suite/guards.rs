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
fn a_hard_link_planted_at_a_runs_own_file_is_refused_and_its_file_untouched() {
    let dir = Scratch::new("planted-hard-link");
    orbit_shot(&dir, "shot", 2, (16, 12), "Png(path: \"out/f.####.png\")");
    std::fs::write(dir.join("precious.txt"), b"keep me").unwrap();
    std::fs::create_dir(dir.join("out")).unwrap();
    std::fs::hard_link(dir.join("precious.txt"), dir.join("out/.f.####.png.lock")).unwrap();
    for command in ["check", "render"] {
        lensing([command, "shot.ron"])
            .dir(dir.path())
            .refused(2, "out/.f.####.png.lock, where there is a hard link");
    }
    assert_eq!(std::fs::read(dir.join("precious.txt")).unwrap(), b"keep me");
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

/// Writes `shot.ron` into `dir`: 2 frames of 16×12 (1 if `outputs` has no `#`) with a disk, `disk` added to the
/// disk's fields, writing `outputs`.
fn textured_shot(dir: &Scratch, disk: &str, outputs: &str) {
    let frames = if outputs.contains('#') { 2 } else { 1 };
    dir.write(
        "shot.ron",
        format!(
            "(frames: {frames}, resolution: (16, 12), samples: 1,
              camera: (orbit: (radius: 12.0, inclination: 12.0)),
              scene: (disk: (inner: 3.0, outer: 9.0{disk})),
              outputs: [{outputs}])"
        ),
    );
}

/// A small PNG texture at `name` in `dir`.
fn texture(dir: &Scratch, name: &str) -> Vec<u8> {
    let image = image::RgbImage::from_fn(8, 4, |x, y| image::Rgb([x as u8 * 30, y as u8 * 60, 90]));
    let path = dir.join(name);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    image.save(&path).unwrap();
    std::fs::read(&path).unwrap()
}

#[test]
fn an_output_that_is_an_input_of_its_render_is_refused() {
    // (texture, RON file, output, what it is): a texture among a PNG sequence's files
    // (named another way), the RON file itself (named as a PNG), and a texture reached
    // through a link to its folder.
    let mut cases = vec![
        (
            "f.0002.png",
            "shot.ron",
            "./out/../f.####.png",
            "a texture this render reads",
        ),
        (
            "tex.png",
            "self.png",
            "self.png",
            "the RON file being rendered",
        ),
        // A frame number in a folder's name.
        (
            "seq/0001/t.png",
            "shot.ron",
            "seq/####/t.png",
            "a texture this render reads",
        ),
    ];
    if cfg!(unix) {
        cases.push((
            "real/t.png",
            "shot.ron",
            "linked/t.png",
            "a texture this render reads",
        ));
    }
    for (texture_name, file, output, what) in cases {
        let dir = Scratch::new("input-output");
        let before = texture(&dir, texture_name);
        #[cfg(unix)]
        {
            std::fs::create_dir_all(dir.join("real")).unwrap();
            std::os::unix::fs::symlink(dir.join("real"), dir.join("linked")).unwrap();
        }
        let disk = format!(", shading: Image(path: \"{texture_name}\")");
        textured_shot(&dir, &disk, &format!("Png(path: \"{output}\")"));
        std::fs::rename(dir.join("shot.ron"), dir.join(file)).unwrap();
        let before_ron = std::fs::read(dir.join(file)).unwrap();
        for command in ["check", "render"] {
            let stderr = lensing([command, file])
                .dir(dir.path())
                .refused(2, "outputs[0].path: would write over");
            assert!(stderr.contains(what), "{output}: {stderr}");
        }
        assert_eq!(std::fs::read(dir.join(texture_name)).unwrap(), before);
        assert_eq!(std::fs::read(dir.join(file)).unwrap(), before_ron);
    }
}

#[test]
#[cfg(unix)]
fn an_output_whose_name_is_a_link_to_a_texture_is_refused() {
    // The texture is named `out/f.0002.png`, a link to `tex/t.png`: rendering would replace
    // the link with the frame, which later renders would read as their texture.
    let dir = Scratch::new("linked-input-name");
    let before = texture(&dir, "tex/t.png");
    std::fs::create_dir(dir.join("out")).unwrap();
    std::os::unix::fs::symlink(dir.join("tex/t.png"), dir.join("out/f.0002.png")).unwrap();
    textured_shot(
        &dir,
        ", shading: Image(path: \"out/f.0002.png\")",
        "Png(path: \"out/f.####.png\")",
    );
    lensing(["render", "shot.ron"]).dir(dir.path()).refused(
        2,
        "would write over out/f.0002.png, which is a texture this render reads",
    );
    assert_eq!(std::fs::read(dir.join("tex/t.png")).unwrap(), before);
    let link = std::fs::symlink_metadata(dir.join("out/f.0002.png")).unwrap();
    assert!(link.file_type().is_symlink(), "the link was replaced");
}

#[test]
#[cfg(unix)]
fn an_output_under_a_frame_numbered_folder_that_is_a_link_to_a_texture_is_refused() {
    let dir = Scratch::new("linked-numbered-folder");
    let before = texture(&dir, "elsewhere/t.png");
    std::fs::create_dir(dir.join("seq")).unwrap();
    std::os::unix::fs::symlink(dir.join("elsewhere"), dir.join("seq/0002")).unwrap();
    textured_shot(
        &dir,
        ", shading: Image(path: \"seq/0002/t.png\")",
        "Png(path: \"seq/####/t.png\")",
    );
    lensing(["render", "shot.ron"]).dir(dir.path()).refused(
        2,
        "would write over seq/0002/t.png, which is a texture this render reads",
    );
    assert_eq!(std::fs::read(dir.join("elsewhere/t.png")).unwrap(), before);
}

#[test]
#[cfg(unix)]
fn an_output_that_is_a_hard_link_to_an_input_is_refused() {
    let dir = Scratch::new("hard-link-input");
    let before = texture(&dir, "tex/t.png");
    std::fs::create_dir(dir.join("out")).unwrap();
    std::fs::hard_link(dir.join("tex/t.png"), dir.join("out/f.0001.png")).unwrap();
    textured_shot(
        &dir,
        ", shading: Image(path: \"tex/t.png\")",
        "Png(path: \"out/f.####.png\")",
    );
    lensing(["render", "shot.ron"]).dir(dir.path()).refused(
        2,
        "would write over tex/t.png, which is a texture this render reads",
    );
    assert_eq!(std::fs::read(dir.join("tex/t.png")).unwrap(), before);
}

#[test]
fn an_output_inside_another_outputs_kept_frames_is_refused() {
    let dir = Scratch::new("inside-kept");
    orbit_shot(
        &dir,
        "shot",
        2,
        (16, 12),
        "Gif(path: \"o/a.gif\"), Png(path: \"o/.a.gif.frames/still.####.png\")",
    );
    // A run of every frame, and a run of a part (whose GIF is named for its frames, but
    // whose PNG files would still lie in the whole GIF's folder).
    for (command, frames) in [
        ("check", &[][..]),
        ("render", &[]),
        ("render", &["--frames", "0..1"]),
    ] {
        let stderr = lensing([command, "shot.ron"])
            .args(frames)
            .dir(dir.path())
            .refused(2, "outputs[1].path: lies inside o/.a.gif.frames");
        assert!(
            stderr.contains("where outputs[0] keeps its frames"),
            "{stderr}"
        );
    }
    assert!(!dir.join("o").exists(), "something was written");
}

#[test]
#[cfg(unix)]
fn paths_that_are_not_utf8_are_written_where_said_or_refused_never_rewritten() {
    use std::ffi::OsStr;
    use std::os::unix::ffi::OsStrExt;
    let dir = Scratch::new("non-utf8");
    // A folder named in Latin-1 ("café"), not UTF-8: the render runs in it and reads its
    // texture from it.
    let folder = dir.join(OsStr::from_bytes(b"caf\xe9"));
    std::fs::create_dir(&folder).unwrap();
    let image = image::RgbImage::from_pixel(8, 4, image::Rgb([200, 100, 50]));
    image.save(folder.join("t.png")).unwrap();
    let shot = "(frames: 1, resolution: (16, 12), samples: 1,
                  scene: (disk: (inner: 3.0, outer: 9.0, shading: Image(path: \"t.png\"))),
                  outputs: [Png(path: \"out/still.png\")])";
    std::fs::write(folder.join("shot.ron"), shot).unwrap();
    lensing(["render", "shot.ron"]).dir(&folder).ok();
    assert!(
        folder.join("out/still.png").is_file(),
        "not written where said"
    );
    // The texture, reached from the non-UTF-8 folder, is still known as an input.
    std::fs::write(
        folder.join("over.ron"),
        shot.replace("out/still.png", "t.png"),
    )
    .unwrap();
    lensing(["render", "over.ron"])
        .dir(&folder)
        .refused(2, "which is a texture this render reads");
    // An --output that is not UTF-8 is refused, not written under another name.
    let stderr = lensing(["render", "shot.ron", "--output"])
        .arg(OsStr::from_bytes(b"out/\xff.png"))
        .dir(&folder)
        .refused(2, "--output: the path out/\u{fffd}.png is not valid UTF-8");
    assert!(stderr.contains("shot.ron"), "{stderr}");
    let written: Vec<_> = std::fs::read_dir(folder.join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|name| !name.as_bytes().starts_with(b"."))
        .collect();
    assert_eq!(written, [OsStr::new("still.png")], "{written:?}");
}
