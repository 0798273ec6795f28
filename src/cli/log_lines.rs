//! Progress for a log file: where standard error is not a terminal (a batch job, a
//! redirect), the bar is hidden and a line is written instead every few seconds: frames
//! done, the share of the work, the rate and the time left.

use std::time::{Duration, Instant};

/// Seconds between lines unless `LENSING_LOG_EVERY` says otherwise.
const DEFAULT_EVERY: f64 = 5.0;

/// The longest interval taken (a day); a longer one is taken as this.
const LONGEST_EVERY: f64 = 86_400.0;

/// The environment variable that sets the seconds between lines.
pub const EVERY_VARIABLE: &str = "LENSING_LOG_EVERY";

/// Writes a progress line at most every `every`.
pub struct LogLines {
    started: Instant,
    next: Instant,
    every: Duration,
    /// The share of the work done before any was rendered (frames `--resume` skipped),
    /// left out of the rate.
    skipped: Option<f64>,
}

impl LogLines {
    /// Lines every `LENSING_LOG_EVERY` seconds (a positive number, at most a day), else
    /// every 5 s.
    pub fn from_environment() -> LogLines {
        let every = std::env::var(EVERY_VARIABLE)
            .ok()
            .and_then(|v| v.trim().parse::<f64>().ok())
            .filter(|s| s.is_finite() && *s > 0.0)
            .map_or(DEFAULT_EVERY, |s| s.min(LONGEST_EVERY));
        LogLines::every(Duration::from_secs_f64(every))
    }

    /// Lines at most every `every`, the first after `every`.
    fn every(every: Duration) -> LogLines {
        let started = Instant::now();
        LogLines {
            started,
            next: started.checked_add(every).unwrap_or(started),
            every,
            skipped: None,
        }
    }

    /// The line to write now, if one is due: `done` frames of `total` finished, and the
    /// share `fraction` of the whole run's work (frames and the rows of the one being
    /// rendered) done. The first call's share counts as skipped.
    pub fn due(&mut self, done: u64, total: u64, fraction: f64) -> Option<String> {
        let skipped = *self.skipped.get_or_insert(fraction);
        let now = Instant::now();
        if now < self.next {
            return None;
        }
        self.next = now.checked_add(self.every).unwrap_or(now);
        let seconds = (now - self.started).as_secs_f64();
        Some(line(done, total, (skipped, fraction), seconds))
    }
}

/// "progress: 12 of 120 frames (10.4%) in 14 s, 0.86 frames/s, about 2 min 6 s left": the
/// share `fraction` of `total` frames done, at the rate of what was rendered since the
/// share `skipped` was done.
fn line(done: u64, total: u64, (skipped, fraction): (f64, f64), seconds: f64) -> String {
    let fraction = fraction.clamp(0.0, 1.0);
    let rendered = fraction - skipped.clamp(0.0, fraction);
    let rate = if seconds > 0.0 {
        rendered * total as f64 / seconds
    } else {
        0.0
    };
    let left = if rendered > 0.0 {
        let seconds_left = seconds * (1.0 - fraction) / rendered;
        format!("about {} left", duration(seconds_left))
    } else {
        "time left not known yet".to_string()
    };
    format!(
        "progress: {done} of {total} frames ({:.1}%) in {}, {rate:.2} frames/s, {left}",
        100.0 * fraction,
        duration(seconds)
    )
}

/// `seconds` in words: "14 s", "2 min 6 s", "3 h 12 min".
fn duration(seconds: f64) -> String {
    let whole = seconds.round() as u64;
    match whole {
        0..60 => format!("{whole} s"),
        60..3600 => format!("{} min {} s", whole / 60, whole % 60),
        _ => format!("{} h {} min", whole / 3600, whole / 60 % 60),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_gives_the_frames_the_share_the_rate_and_the_time_left() {
        // A quarter of 120 frames in 60 s: 0.5 frames/s, 180 s left.
        assert_eq!(
            line(30, 120, (0.0, 0.25), 60.0),
            "progress: 30 of 120 frames (25.0%) in 1 min 0 s, 0.50 frames/s, about 3 min 0 s left"
        );
        assert!(line(0, 10, (0.0, 0.0), 3.0).ends_with("time left not known yet"));
        // Frames a resumed run skipped took no time: the rate is of those rendered.
        assert_eq!(
            line(90, 120, (0.5, 0.75), 60.0),
            "progress: 90 of 120 frames (75.0%) in 1 min 0 s, 0.50 frames/s, about 1 min 0 s left"
        );
        assert_eq!(duration(7_300.0), "2 h 1 min");
    }

    #[test]
    fn lines_come_no_more_often_than_asked() {
        let mut lines = LogLines::every(Duration::from_millis(50));
        assert!(
            lines.due(0, 4, 0.0).is_none(),
            "none before the first interval"
        );
        std::thread::sleep(Duration::from_millis(60));
        assert!(lines.due(1, 4, 0.25).is_some());
        assert!(lines.due(1, 4, 0.3).is_none(), "not again at once");
    }
}
