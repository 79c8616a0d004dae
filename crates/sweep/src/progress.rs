//! Progress of grid runs on standard error: an indicatif bar (designs done, designs/s, ETA) on a
//! terminal, a few plain lines otherwise, nothing with `--quiet`. `csea sweep`, `csea optimize
//! --sweep` and `reproduce`'s grids all show this one.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use crate::execute::Progress;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Progress on a terminal.
struct Bar(ProgressBar);

impl Progress for Bar {
    fn begin(&self, total: u64, done: u64) {
        self.0.set_length(total);
        self.0.set_position(done);
        self.0.reset_eta();
    }
    fn advance(&self, n: u64) {
        self.0.inc(n);
    }
    fn assembling(&self) {
        self.0.set_message("writing results");
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.0.finish_and_clear();
    }
}

/// Progress without a terminal: start, each quarter, assembling.
struct Lines {
    what: &'static str,
    total: AtomicU64,
    done: AtomicU64,
    next_quarter: AtomicU64,
    start: Mutex<Option<Instant>>,
}

impl Progress for Lines {
    fn begin(&self, total: u64, done: u64) {
        self.total.store(total, Ordering::Relaxed);
        self.done.store(done, Ordering::Relaxed);
        self.next_quarter.store(1, Ordering::Relaxed);
        *self.start.lock().unwrap_or_else(|e| e.into_inner()) = Some(Instant::now());
        eprintln!("{}: {total} designs, {done} from checkpoints", self.what);
    }
    fn advance(&self, n: u64) {
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        let total = self.total.load(Ordering::Relaxed).max(1);
        let quarter = done * 4 / total;
        let q = self.next_quarter.load(Ordering::Relaxed).max(1);
        if quarter >= q
            && quarter < 4
            && self
                .next_quarter
                .compare_exchange(q, quarter + 1, Ordering::Relaxed, Ordering::Relaxed)
                .is_ok()
        {
            let start = *self.start.lock().unwrap_or_else(|e| e.into_inner());
            let secs = start.map_or(0.0, |s| s.elapsed().as_secs_f64());
            eprintln!(
                "{}: {done}/{total} designs ({}%), {secs:.1} s",
                self.what,
                done * 100 / total
            );
        }
    }
    fn assembling(&self) {
        eprintln!("{}: writing results", self.what);
    }
}

/// The progress display for a run named `what` (`sweep`, `optimize`).
pub fn progress(what: &'static str, quiet: bool) -> Box<dyn Progress> {
    if quiet {
        return Box::new(crate::NoProgress);
    }
    if std::io::stderr().is_terminal() {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
        let template = "{bar:40} {pos}/{len} designs  {per_sec}  ETA {eta}  {msg}";
        bar.set_style(
            ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        return Box::new(Bar(bar));
    }
    Box::new(Lines {
        what,
        total: AtomicU64::new(0),
        done: AtomicU64::new(0),
        next_quarter: AtomicU64::new(1),
        start: Mutex::new(None),
    })
}
