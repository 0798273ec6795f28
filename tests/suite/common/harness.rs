//! The one test harness: the `lensing` binary run as a command builder (after ripgrep's
//! `TestCommand`), runs held after a frame, and the files and sequences tests start from.
//! Scratch folders and polling come from the library's test toolkit, `lensing::internals::testing`.

use std::ffi::OsStr;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};

use lensing::internals::render::{Film, render};
use lensing::internals::sequence::{Overrides, Sequence};
use lensing::internals::testing::{HOLD_AFTER_FRAME, HOLD_FILE, HOLD_LIMIT};
use lensing::with_causes;

pub use lensing::internals::testing::{Scratch, wait_until};

/// The `lensing` binary with arguments, run in the repository (where the example files
/// are) unless given another folder.
pub struct Lensing {
    command: Command,
    shown: String,
}

/// `lensing` with `args`, to be run.
pub fn lensing<S: AsRef<OsStr>>(args: impl IntoIterator<Item = S>) -> Lensing {
    let mut command = Command::new(env!("CARGO_BIN_EXE_lensing"));
    command.current_dir(env!("CARGO_MANIFEST_DIR"));
    Lensing {
        command,
        shown: "lensing".into(),
    }
    .args(args)
}

impl Lensing {
    /// Runs in `dir` instead of the repository.
    pub fn dir(mut self, dir: impl AsRef<Path>) -> Lensing {
        self.command.current_dir(dir);
        self
    }

    /// One more argument.
    pub fn arg(mut self, arg: impl AsRef<OsStr>) -> Lensing {
        let arg = arg.as_ref();
        self.shown.push(' ');
        self.shown.push_str(&arg.to_string_lossy());
        self.command.arg(arg);
        self
    }

    /// Runs with the environment variable `key` set to `value`.
    pub fn env(mut self, key: &str, value: impl AsRef<OsStr>) -> Lensing {
        self.command.env(key, value);
        self
    }

    /// More arguments.
    pub fn args<S: AsRef<OsStr>>(self, args: impl IntoIterator<Item = S>) -> Lensing {
        args.into_iter().fold(self, Lensing::arg)
    }

    /// Runs it to the end, whatever its exit status.
    pub fn output(mut self) -> Output {
        self.command.output().expect("the lensing binary runs")
    }

    /// Runs it, which must succeed; returns what it printed.
    pub fn ok(self) -> Output {
        let shown = self.shown.clone();
        let output = self.output();
        assert!(
            output.status.success(),
            "{shown} failed ({}):\n{}",
            output.status,
            String::from_utf8_lossy(&output.stderr)
        );
        output
    }

    /// Runs it, which must be refused with exit code `code` and a message on standard error
    /// containing `message`, without a panic; returns standard error.
    pub fn refused(self, code: i32, message: &str) -> String {
        let shown = self.shown.clone();
        let output = self.output();
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        assert_eq!(output.status.code(), Some(code), "{shown}:\n{stderr}");
        assert!(
            stderr.contains(message),
            "{shown}: no \"{message}\" in:\n{stderr}"
        );
        assert!(
            !stderr.contains("panicked") && !stderr.contains("internal error"),
            "{shown}:\n{stderr}"
        );
        stderr
    }

    /// Runs it, which must succeed, and returns the largest resident set it reached in
    /// bytes: the kernel's own account of the child, read when it is reaped (`wait4`).
    #[cfg(target_os = "linux")]
    pub fn peak_memory(mut self) -> u64 {
        // Reaped by `wait4` below, not by `Child::wait`, which would not give the usage.
        let pid = self
            .command
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("the lensing binary starts")
            .id() as libc::pid_t;
        let mut status = 0;
        // SAFETY: an all-zero `rusage` is a valid value of that plain C struct.
        let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
        // SAFETY: the pid is this process's own unreaped child, and both pointers are to
        // live locals for the duration of the call.
        let reaped = unsafe { libc::wait4(pid, &raw mut status, 0, &raw mut usage) };
        assert_eq!(reaped, pid, "{}: wait4", self.shown);
        assert!(
            libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
            "{} failed (wait status {status})",
            self.shown
        );
        // Linux gives ru_maxrss in kibibytes.
        usage.ru_maxrss as u64 * 1024
    }

    /// Starts it in the background, standard output discarded and standard error piped.
    pub fn spawn(mut self) -> Child {
        self.command
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the lensing binary starts")
    }

    /// Starts a render in the background and returns once it holds after frame `frame`
    /// (numbered from 0): that frame and those before it are rendered, their files written
    /// and recorded, and the run waits, the hold file `hold` in place, until the test
    /// releases, interrupts or kills it ([`lensing::internals::testing::HOLD_AFTER_FRAME`]). Fails the
    /// test if the run ends before it holds, or does not hold within the hook's limit.
    pub fn spawn_held(self, frame: u32, hold: PathBuf) -> Held {
        let shown = self.shown.clone();
        let mut child = self
            .env(HOLD_AFTER_FRAME, frame.to_string())
            .env(HOLD_FILE, &hold)
            .spawn();
        wait_until(
            &format!("{shown} holds after frame {frame}"),
            HOLD_LIMIT,
            || {
                if let Some(status) = child.try_wait().unwrap() {
                    let mut stderr = String::new();
                    let _ = child.stderr.take().unwrap().read_to_string(&mut stderr);
                    panic!(
                        "{shown} ended ({status}) before holding after frame {frame}:\n{stderr}"
                    );
                }
                hold.is_file()
            },
        );
        Held {
            child: Some(child),
            hold,
            shown,
        }
    }
}

/// A render held after a frame ([`Lensing::spawn_held`]); killed if dropped still running
/// (a test that failed before it let the render go).
pub struct Held {
    child: Option<Child>,
    hold: PathBuf,
    shown: String,
}

impl Held {
    /// The process id of the render.
    pub fn id(&self) -> u32 {
        self.child().id()
    }

    /// Whether the render is still running (it is, while held).
    pub fn is_running(&mut self) -> bool {
        self.child.as_mut().unwrap().try_wait().unwrap().is_none()
    }

    /// Lets the render go on to its end; returns what it printed, whatever its exit status.
    pub fn release(mut self) -> Output {
        std::fs::remove_file(&self.hold).expect("the hold file is there while the run holds");
        self.take().wait_with_output().unwrap()
    }

    /// Sends the render SIGINT (what Ctrl-C sends) while it holds, which stops it before the
    /// next frame; returns what it printed.
    #[cfg(unix)]
    pub fn interrupt(self) -> Output {
        self.signal("INT")
    }

    /// Sends the render the signal `name` (`INT`, `TERM`, `HUP`) while it holds, and
    /// waits for it to end.
    pub fn signal(mut self, name: &str) -> Output {
        let status = Command::new("kill")
            .args([&format!("-{name}"), &self.id().to_string()])
            .status()
            .expect("kill runs");
        assert!(
            status.success(),
            "kill -{name} {} ({})",
            self.id(),
            self.shown
        );
        self.take().wait_with_output().unwrap()
    }

    /// Kills the render (SIGKILL on Unix) while it holds, and waits for it to end.
    pub fn kill(mut self) {
        let mut child = self.take();
        child.kill().unwrap();
        child.wait().unwrap();
    }

    fn child(&self) -> &Child {
        self.child
            .as_ref()
            .expect("the render is there until it is let go")
    }

    fn take(&mut self) -> Child {
        self.child.take().expect("the render is let go once")
    }
}

impl Drop for Held {
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// Writes `name`.ron into `dir`: `frames` frames of `width`×`height` from a camera orbiting
/// at r = 12 above a disk with dust, traced by the integrator, two samples a pixel, writing
/// `outputs` (RON); returns its path. Small sizes make fast runs: a test that needs a run
/// to be still going holds it ([`Lensing::spawn_held`]) rather than making it slow.
pub fn orbit_shot(
    dir: &Scratch,
    name: &str,
    frames: u32,
    (width, height): (u32, u32),
    outputs: &str,
) -> PathBuf {
    dir.write(
        &format!("{name}.ron"),
        format!(
            "(frames: {frames}, resolution: ({width}, {height}), samples: 2,
              camera: (orbit: (radius: 12.0, inclination: 12.0)),
              scene: (disk: (inner: 3.0, outer: 9.0), dust: (strength: 0.05)),
              tracer: Integrate,
              outputs: [{outputs}])"
        ),
    )
}

/// The `.ron` files of the repository folder `folder`, sorted.
pub fn ron_files(folder: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join(folder);
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    files
}

/// The sequence of RON `text`, as if read from `test.ron`; it must be valid.
pub fn load(text: &str) -> Sequence {
    Sequence::from_ron(text, Path::new("test.ron"), &Overrides::default())
        .unwrap_or_else(|e| panic!("{}", with_causes(&e)))
}

/// View `view` of frame 0 of `sequence`, rendered.
pub fn render_view(sequence: &Sequence, view: usize) -> Film {
    let view = &sequence.frame(0).views[view];
    let tracer = view.tracer(&sequence.tracer_cache(), sequence.settings());
    render(view, &tracer, sequence.settings()).0
}
