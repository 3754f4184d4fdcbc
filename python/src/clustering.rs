//! Two-point correlation functions: exact pair counts and ξ estimators (`vorocosm corr`), on
//! numpy catalogues.
//!
//! The catalogues are copied once into the library's structure-of-arrays [`Points`] (the pair
//! kernel reads x, y, z as separate columns); results are owned numpy arrays. A pair count
//! cannot be cut short: Ctrl-C is honoured when the count in flight (DD, DR or RR) ends.

use crate::common::put;
use crate::errors::value_error;
use crate::run::run;
use numpy::{
    IntoPyArray, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vorocosm::clustering::catalogue::{xi_of_catalogue, Catalogue, Randoms, XiRequest};
use vorocosm::clustering::{
    count_pairs_auto, count_pairs_cross, Bins, Boundary, CountParams, Estimator, PairCounts,
    Points, PAIRCOUNT_REFINE,
};

/// An `(N, 3)` float64 array (C-contiguous, as the Python layer passes it) and optional weights
/// as the library's catalogue.
fn catalogue(
    what: &str,
    p: &PyReadonlyArray2<'_, f64>,
    w: Option<&PyReadonlyArray1<'_, f64>>,
) -> PyResult<Points> {
    let shape = p.shape();
    if shape[1] != 3 {
        return Err(value_error(format!(
            "{what} must be an (N, 3) array, got shape ({}, {})",
            shape[0], shape[1]
        )));
    }
    let flat = p
        .as_slice()
        .map_err(|_| value_error(format!("{what} must be C-contiguous")))?;
    let n = shape[0];
    let (mut x, mut y, mut z) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for (i, r) in flat.chunks_exact(3).enumerate() {
        for (k, v) in r.iter().enumerate() {
            if !v.is_finite() {
                return Err(value_error(format!(
                    "{what}: row {i}: column '{}' is {v}",
                    ["x", "y", "z"][k]
                )));
            }
        }
        x.push(r[0]);
        y.push(r[1]);
        z.push(r[2]);
    }
    let w = match w {
        None => None,
        Some(w) => {
            let w = w
                .as_slice()
                .map_err(|_| value_error(format!("the weights of {what} must be contiguous")))?;
            if w.len() != n {
                return Err(value_error(format!(
                    "the weights of {what} have {} entries for {n} points",
                    w.len()
                )));
            }
            if let Some((i, v)) = w
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
            {
                return Err(value_error(format!(
                    "{what}: row {i}: weight is negative or not finite ({v})"
                )));
            }
            Some(w.to_vec())
        }
    };
    Points::new(x, y, z, w).map_err(crate::errors::to_py)
}

/// The boundary of `box` / `periodic` (the command line's `--box`/`--side` and `--periodic`).
fn boundary(bx: Option<([f64; 3], [f64; 3])>, periodic: bool) -> PyResult<Boundary> {
    match (periodic, bx) {
        (true, Some((lo, hi))) => Ok(Boundary::Periodic { lo, hi }),
        (true, None) => Err(value_error(
            "periodic=True needs the box: box=L or box=(lo, hi)",
        )),
        (false, _) => Ok(Boundary::Open),
    }
}

/// The `rmax ≤ L/2` rule of periodic counts (the command line's message, without its `--`).
fn check_half_period(bins: &Bins, b: &Boundary) -> PyResult<()> {
    if let Boundary::Periodic { lo, hi } = b {
        for k in 0..3 {
            if bins.rmax() > 0.5 * (hi[k] - lo[k]) {
                return Err(value_error(format!(
                    "rmax {} exceeds half the period {} (the minimum image is ambiguous beyond L/2)",
                    bins.rmax(),
                    hi[k] - lo[k]
                )));
            }
        }
    }
    Ok(())
}

/// The Corrfunc-style columns of a pair count (`rmin rmax ravg npairs weightavg`) plus the
/// weighted counts.
fn put_counts(d: &Bound<'_, PyDict>, prefix: &str, c: &PairCounts) -> PyResult<()> {
    let nb = c.bins.nbins();
    if prefix.is_empty() {
        put(d, "rmin", (0..nb).map(|b| c.bins.lo(b)).collect::<Vec<_>>())?;
        put(d, "rmax", (0..nb).map(|b| c.bins.hi(b)).collect::<Vec<_>>())?;
        put(d, "ravg", (0..nb).map(|b| c.ravg(b)).collect::<Vec<_>>())?;
        put(d, "npairs", c.npairs.clone())?;
        put(
            d,
            "weightavg",
            (0..nb).map(|b| c.weightavg(b)).collect::<Vec<_>>(),
        )?;
    }
    put(
        d,
        &format!("{prefix}weighted_npairs"),
        (0..nb).map(|b| c.weighted_count(b)).collect::<Vec<_>>(),
    )?;
    Ok(())
}

/// Bin edges of `Bins::linear` / `Bins::log` (the command line's `--rmin --rmax --nbins
/// [--log]`), so that Python and the command line count in the same bins.
#[pyfunction]
#[pyo3(signature = (rmin, rmax, nbins, log))]
pub fn _bin_edges<'py>(
    py: Python<'py>,
    rmin: f64,
    rmax: f64,
    nbins: usize,
    log: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let b = if log {
        Bins::log(rmin, rmax, nbins)
    } else {
        Bins::linear(rmin, rmax, nbins)
    }
    .map_err(crate::errors::to_py)?;
    let d = PyDict::new(py);
    put(&d, "edges", b.edges().to_vec())?;
    d.as_any().get_item("edges")
}

/// Pair counts DD (one catalogue) or D1D2 (two), Corrfunc's conventions (ordered pairs,
/// `[rmin, rmax)` on r²).
#[pyfunction]
#[pyo3(signature = (p1, p2, edges, w1, w2, bx, periodic, ravg, threads))]
#[allow(clippy::too_many_arguments)]
pub fn _pair_counts<'py>(
    py: Python<'py>,
    p1: PyReadonlyArray2<'py, f64>,
    p2: Option<PyReadonlyArray2<'py, f64>>,
    edges: Vec<f64>,
    w1: Option<PyReadonlyArray1<'py, f64>>,
    w2: Option<PyReadonlyArray1<'py, f64>>,
    bx: Option<([f64; 3], [f64; 3])>,
    periodic: bool,
    ravg: bool,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let bins = Bins::from_edges(edges).map_err(crate::errors::to_py)?;
    let b = boundary(bx, periodic)?;
    let d1 = catalogue("points", &p1, w1.as_ref())?;
    let d2 = match &p2 {
        Some(p) => Some(catalogue("points2", p, w2.as_ref())?),
        None => None,
    };
    let params = CountParams {
        ravg,
        refine: PAIRCOUNT_REFINE,
        nregions: 1,
    };
    check_half_period(&bins, &b)?;
    let c = run(py, threads, |_| match &d2 {
        None => count_pairs_auto(&d1, &bins, &b, &params),
        Some(d2) => count_pairs_cross(&d1, d2, &bins, &b, &params),
    })?;
    let d = PyDict::new(py);
    put_counts(&d, "", &c)?;
    d.set_item("autocorr", c.autocorr)?;
    d.set_item("weighted", c.weighted)?;
    Ok(d)
}

/// ξ(r) of a catalogue (`vorocosm corr`, through the same library entry point
/// [`xi_of_catalogue`]): DD, DR, RR as needed, the natural or Landy–Szalay estimator, jackknife
/// errors and the power-law fit. `sky`: the arrays' columns are ra, dec (degrees) and redshift
/// (the command line's `--sky`).
#[pyfunction]
#[pyo3(signature = (data, edges, data2, randoms, w, w2, wr, bx, periodic, estimator, random_factor, seed, jackknife, fit, threads, sky=false))]
#[allow(clippy::too_many_arguments)]
pub fn _xi<'py>(
    py: Python<'py>,
    data: PyReadonlyArray2<'py, f64>,
    edges: Vec<f64>,
    data2: Option<PyReadonlyArray2<'py, f64>>,
    randoms: Option<PyReadonlyArray2<'py, f64>>,
    w: Option<PyReadonlyArray1<'py, f64>>,
    w2: Option<PyReadonlyArray1<'py, f64>>,
    wr: Option<PyReadonlyArray1<'py, f64>>,
    bx: Option<([f64; 3], [f64; 3])>,
    periodic: bool,
    estimator: Option<String>,
    random_factor: Option<f64>,
    seed: u64,
    jackknife: usize,
    fit: Option<(f64, f64)>,
    threads: Option<usize>,
    sky: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let bins = Bins::from_edges(edges).map_err(crate::errors::to_py)?;
    // As a catalogue: Cartesian x, y, z, or with `sky` ra, dec, z.
    let cat = |what: &str,
               p: &PyReadonlyArray2<'py, f64>,
               w: Option<&PyReadonlyArray1<'py, f64>>|
     -> PyResult<Catalogue> {
        let pts = catalogue(what, p, w)?;
        if sky {
            Catalogue::from_sky(pts.x, pts.y, pts.z, pts.w)
                .map_err(|e| value_error(format!("{what}: {e}")))
        } else {
            Ok(Catalogue::cartesian(pts))
        }
    };
    if sky && periodic {
        return Err(value_error("periodic does not apply to sky catalogues"));
    }
    let data = cat("data", &data, w.as_ref())?;
    let data2 = match &data2 {
        Some(p) => Some(cat("data2", p, w2.as_ref())?),
        None => None,
    };
    let randoms = match (&randoms, random_factor) {
        (Some(_), Some(_)) => return Err(value_error("give randoms or random_factor, not both")),
        (Some(p), None) => Randoms::Given(cat("randoms", p, wr.as_ref())?),
        (None, Some(k)) => Randoms::Factor(k),
        (None, None) => Randoms::None,
    };
    if let Some((lo, hi)) = fit {
        if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
            return Err(value_error("fit needs (rmin, rmax) with rmin < rmax"));
        }
    }
    if jackknife == 0 {
        return Err(value_error("jackknife needs at least 1 region"));
    }
    let estimator: Option<Estimator> = estimator
        .map(|s| s.parse().map_err(value_error))
        .transpose()?;
    let b = boundary(bx, periodic)?;
    check_half_period(&bins, &b)?;
    let req = XiRequest {
        bins: bins.clone(),
        bx,
        periodic,
        estimator,
        jackknife,
        fit,
        seed,
    };
    let out = run(py, threads, |_| xi_of_catalogue(data, data2, randoms, &req))?;
    let (res, estimator, n_randoms, (s1, s2)) =
        (&out.result, out.estimator, out.n_randoms, out.weight_sums);
    let d = PyDict::new(py);
    put_counts(&d, "", &res.dd)?;
    let nb = bins.nbins();
    put(&d, "r", res.r.clone())?;
    put(&d, "xi", res.xi.xi.clone())?;
    put(&d, "sigma_xi", res.xi.sigma.clone())?;
    put(
        &d,
        "DD",
        (0..nb)
            .map(|i| res.dd.weighted_count(i))
            .collect::<Vec<_>>(),
    )?;
    if let Some(dr) = &res.dr {
        put(
            &d,
            "DR",
            (0..nb).map(|i| dr.weighted_count(i)).collect::<Vec<_>>(),
        )?;
    }
    // RR without randoms: the analytic expectation N(N−1) V_shell / V (the command line's).
    let norm = s1 * s1 - s2;
    let rr: Vec<f64> = match &res.rr {
        Some(rr) => (0..nb).map(|i| rr.weighted_count(i)).collect(),
        None => res.xi.rr.iter().map(|v| v * norm).collect(),
    };
    put(&d, "RR", rr)?;
    if !res.xi.covariance.is_empty() {
        let cov = res
            .xi
            .covariance
            .clone()
            .into_pyarray(py)
            .reshape([nb, nb])?;
        d.set_item("covariance", cov)?;
    }
    d.set_item(
        "estimator",
        match estimator {
            Estimator::Natural => "natural",
            Estimator::LandySzalay => "ls",
        },
    )?;
    d.set_item("error_kind", res.xi.error_kind.clone())?;
    d.set_item("jackknife", jackknife)?;
    d.set_item("n_randoms", n_randoms)?;
    d.set_item("seconds", (res.seconds[0], res.seconds[1], res.seconds[2]))?;
    match &res.fit {
        Some(Ok(f)) => {
            let j = serde_json::to_value(f)
                .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
            d.set_item("fit", crate::analytic::json_to_py(py, &j)?)?;
        }
        _ => d.set_item("fit", py.None())?,
    }
    Ok(d)
}
