//! Progress on stderr: one bar per run that appears only when the run has lasted
//! [`SHOW_AFTER`] and is not finished, follows every phase (cells, sections, mesh weld, writing
//! files, fits, figures), and is never drawn when stderr is not a terminal or with `--quiet`.
//! Warnings go through [`warn`] (suppressed by `--quiet`; a closed stderr is not an error).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::Duration;

/// A run shorter than this shows no progress.
pub const SHOW_AFTER: Duration = Duration::from_secs(2);

static QUIET: AtomicBool = AtomicBool::new(false);
static ACTIVE: Mutex<Option<ProgressBar>> = Mutex::new(None);

/// Sets `--quiet`.
pub fn set_quiet(q: bool) {
    QUIET.store(q, Ordering::SeqCst);
}

/// Whether `--quiet` was given.
pub fn quiet() -> bool {
    QUIET.load(Ordering::SeqCst)
}

/// Removes the bar from the terminal (before an error or a signal message is printed).
pub fn clear() {
    if let Some(b) = ACTIVE.lock().unwrap_or_else(|e| e.into_inner()).take() {
        b.finish_and_clear();
    }
}

/// Prints `warning: msg` on stderr unless `--quiet`.
pub fn warn(msg: &str) {
    if quiet() {
        return;
    }
    clear_line();
    let _ = writeln!(std::io::stderr(), "warning: {}", msg.replace('\n', " "));
}

fn clear_line() {
    if let Some(b) = ACTIVE.lock().unwrap_or_else(|e| e.into_inner()).as_ref() {
        b.suspend(|| {});
    }
}

/// The run's progress bar (hidden until [`SHOW_AFTER`]); pass it by reference.
pub struct Progress {
    bar: ProgressBar,
}

impl Progress {
    /// Starts the run's progress; a phase is set with [`Progress::phase`].
    pub fn start() -> Progress {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
        if !quiet() && std::io::stderr().is_terminal() {
            *ACTIVE.lock().unwrap_or_else(|e| e.into_inner()) = Some(bar.clone());
            let b = bar.clone();
            std::thread::spawn(move || {
                std::thread::sleep(SHOW_AFTER);
                if !b.is_finished() {
                    b.set_draw_target(ProgressDrawTarget::stderr());
                    b.enable_steady_tick(Duration::from_millis(200));
                }
            });
        }
        Progress { bar }
    }

    /// A new phase: `what` with `len` steps (a counted bar) or none (a spinner).
    pub fn phase(&self, what: &str, len: Option<u64>) {
        let tpl = if len.is_some() {
            "{spinner} {msg} {pos}/{len} [{elapsed_precise}, eta {eta}]"
        } else {
            "{spinner} {msg} [{elapsed_precise}]"
        };
        if let Ok(st) = ProgressStyle::with_template(tpl) {
            self.bar.set_style(st);
        }
        self.bar.set_position(0);
        self.bar.set_length(len.unwrap_or(0));
        self.bar.set_message(what.to_string());
    }

    /// Advances the counted phase.
    pub fn inc(&self, n: u64) {
        self.bar.inc(n);
    }

    /// Ends the run's progress.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
        let mut g = ACTIVE.lock().unwrap_or_else(|e| e.into_inner());
        *g = None;
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        // Cleared on every exit path, errors included.
        self.finish();
    }
}
