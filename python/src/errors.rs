//! `vorocosm::Error` → Python exceptions, variant by variant.
//!
//! | library error | Python exception |
//! |---|---|
//! | bad input: NaN/inf, out-of-range or duplicate seeds, seeds outside the box, too few seeds, a degenerate box, an invalid parameter, a malformed file, a missing column, two paths naming one file, an unresolvable periodic degeneracy | `ValueError` |
//! | a file that cannot be read or written | `OSError` (the errno subclass, e.g. `FileNotFoundError`, with `filename`) |
//! | a numerical procedure that did not reach its stated accuracy (as `scipy.optimize` does) | `RuntimeError` |
//! | an internal invariant violated (a bug: the message starts with `internal error:`) | `RuntimeError` |
//!
//! The message is the library's, i.e. the text the command line prints after `error: ` for the
//! same input (for `OSError`, Python's own `[Errno N] strerror: 'path'` form is kept so that
//! `errno`, `strerror` and `filename` are set as in any Python I/O error).

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::PyErr;
use vorocosm::Error;

/// The Python exception of a library error.
pub fn to_py(e: Error) -> PyErr {
    to_py_in(e, None)
}

/// As [`to_py`], the message prefixed by `context: ` (as the command line's, e.g.
/// `curve kiang-pdf at x = -1: …`); file errors keep Python's `OSError` form.
pub fn to_py_in(e: Error, context: Option<&str>) -> PyErr {
    let msg = one_line(&match context {
        Some(c) => format!("{c}: {e}"),
        None => e.to_string(),
    });
    match e {
        Error::InvalidCoordinate { .. }
        | Error::CoordinateRange { .. }
        | Error::DuplicateSeed { .. }
        | Error::SeedOutsideDomain { .. }
        | Error::TooFewSeeds { .. }
        | Error::DegenerateDomain(_)
        | Error::InvalidParameter { .. }
        | Error::Format { .. }
        | Error::MissingColumn { .. }
        | Error::UnresolvedDegeneracy { .. }
        | Error::PathConflict { .. } => PyValueError::new_err(msg),
        Error::Io { path, source } => match source.raw_os_error() {
            Some(errno) => {
                // `OSError(errno, strerror, filename)` picks the errno subclass.
                let text = source.to_string();
                let strerror = match text.rfind(" (os error ") {
                    Some(i) => text[..i].to_string(),
                    None => text,
                };
                PyOSError::new_err((errno, strerror, path.display().to_string()))
            }
            None => PyOSError::new_err(msg),
        },
        Error::Numerical(_) | Error::Internal(_) => PyRuntimeError::new_err(msg),
    }
}

/// Longest error line the command line prints, `error: ` included (its `MAX_ERROR_LINE`).
const MAX_ERROR_LINE: usize = 300;

/// The message as the command line prints it after `error: `: one line (line breaks become
/// spaces), cut with `…` so that `error: ` + message is at most [`MAX_ERROR_LINE`] characters
/// (long inputs echoed by a message, e.g. a subnormal coordinate written out in full).
pub fn one_line(msg: &str) -> String {
    const PREFIX: usize = "error: ".len();
    let one: String = msg
        .chars()
        .map(|c| if c == '\n' || c == '\r' { ' ' } else { c })
        .collect();
    if one.chars().count() + PREFIX > MAX_ERROR_LINE {
        one.chars()
            .take(MAX_ERROR_LINE - 1 - PREFIX)
            .collect::<String>()
            + "…"
    } else {
        one
    }
}

/// A `ValueError` with this message (argument checks of the binding itself).
pub fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}
