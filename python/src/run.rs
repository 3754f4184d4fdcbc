//! Running a computation outside the GIL, on a rayon pool, interruptible by Ctrl-C.
//!
//! The work runs on a scoped helper thread inside the pool (`ThreadPool::install`); the calling
//! (Python) thread releases the GIL and waits, waking every [`POLL`] to run Python's signal
//! handlers (`PyErr_CheckSignals`, which only acts on the main thread). When a handler raises
//! (Ctrl-C → `KeyboardInterrupt`), the [`Cancel`] flag is set; every streaming sink of the work
//! checks it once per cell, so the computation stops after the chunk of cells in flight
//! (`vorocosm::config::STREAM_CHUNK` cells, milliseconds), drops everything it built, and the
//! handler's exception is raised. Nothing is left running.

use crate::errors::to_py;
use pyo3::exceptions::{PyRuntimeError, PyRuntimeWarning, PyValueError};
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;
use vorocosm::Error;

/// How often the waiting Python thread runs the signal handlers.
const POLL: Duration = Duration::from_millis(20);

/// The message of the error a cancelled computation returns (never shown to the user: the
/// signal handler's exception is raised instead).
const INTERRUPTED: &str = "interrupted";

/// Cancellation flag shared between the waiting Python thread and the computation.
#[derive(Debug, Default)]
pub struct Cancel(AtomicBool);

impl Cancel {
    /// `Err` once cancellation was requested: call it in every sink (once per cell).
    #[inline]
    pub fn check(&self) -> vorocosm::Result<()> {
        if self.0.load(Ordering::Relaxed) {
            Err(Error::Internal(INTERRUPTED.into()))
        } else {
            Ok(())
        }
    }

    fn set(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// Completion flag of the helper thread (set on drop, so also when the work panics).
#[derive(Default)]
struct Done {
    flag: Mutex<bool>,
    cv: Condvar,
}

impl Done {
    /// Waits up to `d`; true when the work has finished.
    fn wait(&self, d: Duration) -> bool {
        let g = self.flag.lock().unwrap_or_else(|p| p.into_inner());
        let (g, _) = self
            .cv
            .wait_timeout_while(g, d, |done| !*done)
            .unwrap_or_else(|p| p.into_inner());
        *g
    }
}

struct DoneGuard<'a>(&'a Done);

impl Drop for DoneGuard<'_> {
    fn drop(&mut self) {
        *self.0.flag.lock().unwrap_or_else(|p| p.into_inner()) = true;
        self.0.cv.notify_all();
    }
}

/// Rayon pools by thread count (`None`: rayon's default, all cores or `RAYON_NUM_THREADS`),
/// built once and reused: their threads keep their per-thread scratch between calls.
static POOLS: Mutex<Vec<(Option<usize>, Arc<rayon::ThreadPool>)>> = Mutex::new(Vec::new());

/// The pool for `threads` (at least 1; more than 4 × the cores is capped, with a warning, as
/// the command line's `--threads` is).
fn pool(py: Python<'_>, threads: Option<usize>) -> PyResult<Arc<rayon::ThreadPool>> {
    let mut threads = threads;
    if let Some(t) = threads {
        if t == 0 {
            return Err(PyValueError::new_err("threads must be at least 1, got 0"));
        }
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        if t > 4 * cores {
            PyErr::warn(
                py,
                &py.get_type::<PyRuntimeWarning>(),
                &std::ffi::CString::new(format!(
                    "threads = {t} is more than 4 x the {cores} cores: using {}",
                    4 * cores
                ))
                .unwrap_or_default(),
                1,
            )?;
            threads = Some(4 * cores);
        }
    }
    let mut pools = POOLS.lock().unwrap_or_else(|p| p.into_inner());
    if let Some((_, p)) = pools.iter().find(|(k, _)| *k == threads) {
        return Ok(p.clone());
    }
    let mut b = rayon::ThreadPoolBuilder::new().thread_name(|i| format!("vorocosm-{i}"));
    if let Some(t) = threads {
        b = b.num_threads(t);
    }
    let p = Arc::new(
        b.build()
            .map_err(|e| PyRuntimeError::new_err(format!("creating the thread pool: {e}")))?,
    );
    pools.push((threads, p.clone()));
    Ok(p)
}

/// Runs `work` on the pool for `threads` with the GIL released, honouring Ctrl-C (see the
/// module docs). Library errors become Python exceptions ([`to_py`]); a panic (a bug) becomes a
/// `RuntimeError`, never a crash of the interpreter.
pub fn run<T, W>(py: Python<'_>, threads: Option<usize>, work: W) -> PyResult<T>
where
    T: Send,
    W: FnOnce(&Cancel) -> vorocosm::Result<T> + Send,
{
    let pool = pool(py, threads)?;
    let cancel = Cancel::default();
    let done = Done::default();
    std::thread::scope(|s| {
        let h = s.spawn(|| {
            let _g = DoneGuard(&done);
            pool.install(|| work(&cancel))
        });
        let mut interrupt: Option<PyErr> = None;
        while !py.detach(|| done.wait(POLL)) {
            if let Err(e) = py.check_signals() {
                cancel.set();
                interrupt = Some(e);
                break;
            }
        }
        let r = py.detach(|| h.join());
        if let Some(e) = interrupt {
            return Err(e);
        }
        match r {
            Ok(Ok(v)) => Ok(v),
            Ok(Err(e)) => Err(to_py(e)),
            Err(panic) => {
                let what = panic
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "unknown panic".into());
                Err(PyRuntimeError::new_err(format!(
                    "internal error: {what} (please report it with the input)"
                )))
            }
        }
    })
}
