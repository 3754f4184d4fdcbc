//! Seed generators: the command line's `--poisson N --seed S` and `--lattice KIND --per-side K`
//! point sets, so that Python and the command line tessellate the same seeds.

use crate::common::{put3, DomainArgs};
use crate::errors::to_py;
use crate::run::run;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vorocosm::seeds::{Lattice, SeedSet};

/// `n` uniform points in the domain the seeds fill (the amplified box under a guard), from the
/// PCG64 stream of `seed` (identical to `vorocosm cells --poisson N --seed S`).
#[pyfunction]
#[pyo3(signature = (n, lo, hi, periodic, amplify, seed))]
pub fn _poisson<'py>(
    py: Python<'py>,
    n: usize,
    lo: [f64; 3],
    hi: [f64; 3],
    periodic: bool,
    amplify: Option<(f64, String)>,
    seed: u64,
) -> PyResult<Bound<'py, PyAny>> {
    let dom = DomainArgs::from_py(lo, hi, periodic, amplify)?;
    let s = run(py, Some(1), |_| {
        let d = dom.domain()?;
        SeedSet::poisson(n, &d.bounds, seed)
    })?;
    one_array(py, s)
}

/// A lattice of `k` cells per side in the domain the seeds fill (as `--lattice KIND
/// --per-side K`).
#[pyfunction]
#[pyo3(signature = (kind, k, lo, hi, periodic, amplify))]
pub fn _lattice<'py>(
    py: Python<'py>,
    kind: &str,
    k: usize,
    lo: [f64; 3],
    hi: [f64; 3],
    periodic: bool,
    amplify: Option<(f64, String)>,
) -> PyResult<Bound<'py, PyAny>> {
    let kind: Lattice = kind
        .parse()
        .map_err(|e: String| pyo3::exceptions::PyValueError::new_err(e))?;
    let dom = DomainArgs::from_py(lo, hi, periodic, amplify)?;
    let d = dom.domain().map_err(to_py)?;
    let s = run(py, Some(1), |_| SeedSet::lattice(kind, k, &d.bounds))?;
    one_array(py, s)
}

fn one_array(py: Python<'_>, s: SeedSet) -> PyResult<Bound<'_, PyAny>> {
    let d = PyDict::new(py);
    put3(&d, "points", s.xyz)?;
    d.as_any().get_item("points")
}
