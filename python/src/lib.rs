//! The native part of the `vorocosm` Python package (PyO3 + rust-numpy); the public API, with
//! its docstrings and argument handling, is `python/vorocosm/__init__.py`.
//!
//! Every function takes its points as a borrowed `(N, 3)` float64 C-contiguous array (no
//! copy), computes with the GIL released on a rayon pool (interruptible by Ctrl-C, see
//! [`run`]), and hands its results to numpy as owned arrays built from the `Vec`s of the
//! computation (`IntoPyArray`: no copy). Library errors become Python exceptions
//! ([`errors`]).

#![deny(unsafe_code)]

pub mod analytic;
pub mod catalog;
pub mod cells;
pub mod clustering;
pub mod common;
pub mod errors;
pub mod mesh;
pub mod run;
pub mod sections;
pub mod seeds;

use pyo3::prelude::*;

/// The extension module `vorocosm._vorocosm`.
#[pymodule]
fn _vorocosm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("DEFAULT_RNG_SEED", vorocosm::config::DEFAULT_RNG_SEED)?;
    m.add("STREAM_CHUNK", vorocosm::config::STREAM_CHUNK)?;
    m.add_function(wrap_pyfunction!(cells::_cells, m)?)?;
    m.add_function(wrap_pyfunction!(sections::_plane_sections, m)?)?;
    m.add_function(wrap_pyfunction!(sections::_sphere_sections, m)?)?;
    m.add_function(wrap_pyfunction!(mesh::_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(mesh::_write_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(seeds::_poisson, m)?)?;
    m.add_function(wrap_pyfunction!(seeds::_lattice, m)?)?;
    m.add_function(wrap_pyfunction!(analytic::_curve, m)?)?;
    m.add_function(wrap_pyfunction!(analytic::_curve_names, m)?)?;
    m.add_function(wrap_pyfunction!(analytic::_meijer_g, m)?)?;
    m.add_function(wrap_pyfunction!(analytic::_fit, m)?)?;
    m.add_function(wrap_pyfunction!(analytic::_fit_models, m)?)?;
    m.add_function(wrap_pyfunction!(analytic::_lf_nz, m)?)?;
    m.add_function(wrap_pyfunction!(analytic::_completeness, m)?)?;
    m.add_function(wrap_pyfunction!(catalog::_catalog, m)?)?;
    m.add_function(wrap_pyfunction!(catalog::_default_sample_seed, m)?)?;
    m.add_function(wrap_pyfunction!(clustering::_bin_edges, m)?)?;
    m.add_function(wrap_pyfunction!(clustering::_pair_counts, m)?)?;
    m.add_function(wrap_pyfunction!(clustering::_xi, m)?)?;
    Ok(())
}
