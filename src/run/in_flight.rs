//! Frames in flight: a thread of the run renders the next frame while the run writes the
//! one before it, so that writing a frame (deflate, EXR compression, a GIF's or a video's
//! kept frames, the read-back of each file for the manifest) overlaps rendering and no core
//! waits for it. The run asks for a frame only once it holds the one before, so at most one
//! frame is rendered while another is written: one frame's films more than rendering alone.
//!
//! Everything else stays with the run, on its own thread, in frame order: the writers, the
//! manifests, the progress events (the row events of a frame are passed on when the run
//! waits for that frame, after the frame before it is reported) and the test hold.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::Scope;
use std::time::Instant;

use crate::render::frame::{RenderedFrame, render_frame_reporting};
use crate::render::{Film, RowProgress};
use crate::sequence::Sequence;
use crate::tracer::{TableBuild, TracerCache};

/// A frame the render thread is done with.
pub(super) struct Rendered {
    /// The frame (numbered from 0).
    pub(super) index: u32,
    /// `None` if the run was stopped, or the frame breaks a rule of its instants
    /// ([`render_frame_reporting`]).
    pub(super) frame: Option<RenderedFrame>,
    /// When its render began.
    pub(super) started: Instant,
    /// The ray tables built for it.
    pub(super) tables: Vec<TableBuild>,
}

/// What the render thread tells the run.
enum Message {
    /// How far the frame being rendered has got.
    Rows(RowProgress),
    /// A frame done.
    Done(Rendered),
}

/// A frame to render, and the films of a frame written already to render it into.
type Job = (u32, Vec<Film>);

/// The run's end of the render thread. Dropping it halts the frame being rendered (between
/// chunks of rows) and lets the thread end; the scope it was started in waits for that.
pub(super) struct Renderer<'a> {
    jobs: Option<Sender<Job>>,
    messages: Receiver<Message>,
    halt: &'a AtomicBool,
}

impl<'a> Renderer<'a> {
    /// Starts the render thread in `scope`: it renders the frames of `sequence` it is asked
    /// for with the back-ends of `cache`, giving up once `stop` (the run's) or `halt` (the
    /// renderer's own, set when it is dropped) is set.
    pub(super) fn start<'scope>(
        scope: &'scope Scope<'scope, 'a>,
        sequence: &'a Sequence,
        cache: &'a TracerCache,
        stop: &'a AtomicBool,
        halt: &'a AtomicBool,
    ) -> Renderer<'a> {
        let (jobs, asked) = channel();
        let (told, messages) = channel();
        scope.spawn(move || {
            for job in asked {
                let done = render_one(sequence, job, cache, (stop, halt), &told);
                if told.send(Message::Done(done)).is_err() {
                    return;
                }
            }
        });
        Renderer {
            jobs: Some(jobs),
            messages,
            halt,
        }
    }

    /// Asks for frame `index`, to be rendered into the memory of `spare` (the films of a
    /// frame written already, or none); the thread starts it at once if it is idle.
    pub(super) fn render(&self, index: u32, spare: Vec<Film>) {
        if let Some(jobs) = &self.jobs {
            // The thread only ends once the jobs are closed, or by a panic, which
            // `receive` passes on.
            let _ = jobs.send((index, spare));
        }
    }

    /// Waits for the frame asked for, calling `progress` with its rows' progress first.
    pub(super) fn receive(&self, progress: &mut dyn FnMut(RowProgress)) -> Rendered {
        loop {
            let message = self.messages.recv();
            match message.expect("the render thread panicked (its message is above)") {
                Message::Rows(rows) => progress(rows),
                Message::Done(done) => return done,
            }
        }
    }
}

impl Drop for Renderer<'_> {
    fn drop(&mut self) {
        self.halt.store(true, Ordering::Relaxed);
        self.jobs = None;
    }
}

/// Renders frame `index` on the render thread into the memory of the films `spare`,
/// telling `told` its rows' progress; gives up
/// once either flag of `stops` (the run's stop, the renderer's halt) is set. The run's stop
/// is copied into the halt before the frame and after every chunk of rows, which is where
/// the render looks at it.
fn render_one(
    sequence: &Sequence,
    (index, spare): Job,
    cache: &TracerCache,
    (stop, halt): (&AtomicBool, &AtomicBool),
    told: &Sender<Message>,
) -> Rendered {
    let relay = || {
        if stop.load(Ordering::Relaxed) {
            halt.store(true, Ordering::Relaxed);
        }
    };
    let started = Instant::now();
    relay();
    let rows = &mut |rows| {
        relay();
        let _ = told.send(Message::Rows(rows));
    };
    let frame = render_frame_reporting(sequence, index, cache, halt, rows, spare);
    Rendered {
        index,
        frame,
        started,
        tables: cache.take_builds(),
    }
}
