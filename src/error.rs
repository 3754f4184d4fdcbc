//! The crate's error type.
//!
//! Every fallible library function returns [`Result`]. Variants carry the context a user needs to
//! fix the input (which seed, which value, which file and line). The command line prints the
//! message on one line and exits with code 2.

use std::path::PathBuf;

/// Errors of the vorocosm library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A coordinate is NaN or infinite.
    #[error("seed {index}: coordinate {value} is not a finite number")]
    InvalidCoordinate {
        /// Index of the seed (0-based, input order).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A coordinate is finite but outside the range the exact predicates support.
    #[error("seed {index}: coordinate {value} is outside the supported range (|x| must be 0 or within [1e-40, 1e50])")]
    CoordinateRange {
        /// Index of the seed.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// Two seeds have identical coordinates.
    #[error("seeds {first} and {second} are identical ({x}, {y}, {z}); remove duplicates")]
    DuplicateSeed {
        /// Smaller index.
        first: usize,
        /// Larger index.
        second: usize,
        /// Coordinates.
        x: f64,
        /// Coordinates.
        y: f64,
        /// Coordinates.
        z: f64,
    },
    /// A seed lies outside the domain.
    #[error("seed {index} at ({x}, {y}, {z}) lies outside the domain {domain}")]
    SeedOutsideDomain {
        /// Index of the seed.
        index: usize,
        /// Coordinates.
        x: f64,
        /// Coordinates.
        y: f64,
        /// Coordinates.
        z: f64,
        /// Human-readable domain.
        domain: String,
    },
    /// Too few seeds for a tessellation.
    #[error("need at least {needed} seeds, got {got}")]
    TooFewSeeds {
        /// Minimum number.
        needed: usize,
        /// Number given.
        got: usize,
    },
    /// The domain is empty, inverted or not finite.
    #[error("degenerate domain: {0}")]
    DegenerateDomain(String),
    /// A parameter is outside its allowed range.
    #[error("invalid parameter {name}: {msg}")]
    InvalidParameter {
        /// Parameter name as the user spells it.
        name: String,
        /// What is wrong.
        msg: String,
    },
    /// An input file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// File path.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// A file is malformed.
    #[error("{}{}: {msg}", path.display(), line_suffix(*line))]
    Format {
        /// File path.
        path: PathBuf,
        /// 1-based line (0 when unknown).
        line: usize,
        /// What is wrong.
        msg: String,
    },
    /// A required column is missing from a table.
    #[error("{}: missing column '{name}' (found: {found})", path.display())]
    MissingColumn {
        /// File path.
        path: PathBuf,
        /// Column name.
        name: String,
        /// Columns present.
        found: String,
    },
    /// An exact tie the symbolic perturbation cannot break (only in tiny periodic boxes where a
    /// cell touches several images of its own seed or of one other seed degenerately).
    #[error("seed {seed}: exactly degenerate configuration between periodic images of the same seeds that the symbolic perturbation cannot resolve; use more seeds per period (a larger box) or walls")]
    UnresolvedDegeneracy {
        /// The seed whose cell could not be decided.
        seed: usize,
    },
    /// A numerical procedure failed to reach its stated accuracy.
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// Two options name the same file (two outputs, or an output and an input).
    #[error("{first} and {second} {msg}: {}", path.display())]
    PathConflict {
        /// The first option (as the user spells it, e.g. `--out`).
        first: String,
        /// The second option.
        second: String,
        /// The path.
        path: PathBuf,
        /// What is wrong ("name the same output file", ...).
        msg: String,
    },
    /// An internal invariant was violated (a bug: please report it with the input).
    #[error("internal error: {0}")]
    Internal(String),
}

impl Error {
    /// Shorthand for [`Error::InvalidParameter`].
    pub fn param(name: impl Into<String>, msg: impl Into<String>) -> Self {
        Error::InvalidParameter {
            name: name.into(),
            msg: msg.into(),
        }
    }
}

impl Error {
    /// Whether this is a write to a closed pipe (e.g. `vorocosm ... | head`): a command line
    /// should end quietly on it rather than report an error.
    pub fn is_broken_pipe(&self) -> bool {
        matches!(self, Error::Io { source, .. } if source.kind() == std::io::ErrorKind::BrokenPipe)
    }
}

/// `:line` for a known line, nothing for 0 (unknown).
fn line_suffix(line: usize) -> String {
    if line == 0 {
        String::new()
    } else {
        format!(":{line}")
    }
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, Error>;
