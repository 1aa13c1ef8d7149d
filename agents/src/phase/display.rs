//! A phase's progress on stderr, with rate and ETA.

use std::io::IsTerminal;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::PhaseConfig;

/// Seconds between progress lines when stderr is not a terminal (a log file, a pipe, CI).
const PROGRESS_LINE_S: f64 = 10.0;

/// A phase's progress on stderr: a bar on a terminal, else a line every [`PROGRESS_LINE_S`] seconds
/// (and one at the end), with rate and ETA either way. Silent unless `cfg.progress`.
pub(super) enum ProgressDisplay {
    Bar(ProgressBar),
    Lines { prefix: String, steps: u64, start: Instant, last: Instant, message: String },
    Off,
}

impl ProgressDisplay {
    pub(super) fn new(cfg: &PhaseConfig) -> Self {
        let prefix = format!("{} {} {}", cfg.label, cfg.task, cfg.phase);
        if !cfg.progress {
            return ProgressDisplay::Off;
        }
        if !std::io::stderr().is_terminal() {
            let now = Instant::now();
            return ProgressDisplay::Lines { prefix, steps: cfg.steps, start: now, last: now, message: String::new() };
        }
        let pb = ProgressBar::with_draw_target(Some(cfg.steps), ProgressDrawTarget::stderr_with_hz(4));
        pb.set_style(
            ProgressStyle::with_template(
                "{prefix:>22} [{bar:30}] {human_pos}/{human_len} steps {per_sec:>12} ETA {eta:>4} {msg}",
            )
            .expect("static template")
            .progress_chars("=> "),
        );
        pb.set_prefix(prefix);
        ProgressDisplay::Bar(pb)
    }

    pub(super) fn message(&mut self, m: String) {
        match self {
            ProgressDisplay::Bar(pb) => pb.set_message(m),
            ProgressDisplay::Lines { message, .. } => *message = m,
            ProgressDisplay::Off => {}
        }
    }

    /// `done` of the phase's steps are done.
    pub(super) fn update(&mut self, done: u64) {
        match self {
            ProgressDisplay::Bar(pb) => pb.set_position(done),
            ProgressDisplay::Lines { prefix, steps, start, last, message } => {
                if last.elapsed().as_secs_f64() >= PROGRESS_LINE_S || done == *steps {
                    *last = Instant::now();
                    let t = start.elapsed().as_secs_f64().max(1e-9);
                    let rate = done as f64 / t;
                    let eta = (*steps - done) as f64 / rate.max(1e-9);
                    eprintln!("{prefix}: {done}/{steps} steps, {rate:.0} steps/s, ETA {eta:.0} s {message}");
                }
            }
            ProgressDisplay::Off => {}
        }
    }

    pub(super) fn finish(self) {
        if let ProgressDisplay::Bar(pb) = self {
            pb.finish_and_clear();
        }
    }
}
