//! The analytic curves, Meijer G, the fits of the paper's models, N(z) and the Malmquist
//! completeness, with the command line's checks and messages (`vorocosm curve`, `meijer-g`,
//! `fit`, `lf nz`, `lf completeness`).

use crate::errors::{to_py, to_py_in, value_error};
use crate::run::run;
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::collections::BTreeMap;
use vorocosm::analytic::curves::{curve_names, NamedCurve};
use vorocosm::analytic::MeijerG;
use vorocosm::cosmo::lf::{LfShape, LuminosityFunction};
use vorocosm::cosmo::{malmquist, nz, Cosmology};
use vorocosm::stats::fit::ALL_MODELS;
use vorocosm::stats::{fit_model, FitMethod, FitModel, FitOptions};

/// Points between two checks for Ctrl-C in the curve loops.
const CHECK_EVERY: usize = 256;

fn slice<'a>(a: &'a PyReadonlyArray1<'_, f64>, what: &str) -> PyResult<&'a [f64]> {
    a.as_slice()
        .map_err(|_| value_error(format!("{what} must be contiguous")))
}

/// A JSON value as a Python object (dicts, lists, floats, ints, strings, None).
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value as V;
    Ok(match v {
        V::Null => py.None().into_bound(py),
        V::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        V::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        V::String(s) => s.into_pyobject(py)?.into_any(),
        V::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(json_to_py(py, x)?)?;
            }
            l.into_any()
        }
        V::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// Names of the curves of `curve`.
#[pyfunction]
pub fn _curve_names() -> Vec<String> {
    curve_names()
}

/// Evaluates the named curve at every `x` (values, and `ln` of the values when asked).
#[pyfunction]
#[pyo3(signature = (name, x, params, ln))]
pub fn _curve<'py>(
    py: Python<'py>,
    name: &str,
    x: PyReadonlyArray1<'py, f64>,
    params: BTreeMap<String, f64>,
    ln: bool,
) -> PyResult<(Bound<'py, PyAny>, Option<Bound<'py, PyAny>>)> {
    let xs = slice(&x, "x")?;
    let curve = NamedCurve::new(name, &params).map_err(to_py)?;
    let curve = &curve;
    // The curve holds a boxed distribution that is not `Send`: evaluate it on this thread, with
    // the GIL held but Ctrl-C checked every few points (a slow Meijer-G curve stays interruptible).
    let mut vals = Vec::with_capacity(xs.len());
    let mut lns = Vec::with_capacity(if ln { xs.len() } else { 0 });
    for (i, &xi) in xs.iter().enumerate() {
        if i % CHECK_EVERY == CHECK_EVERY - 1 {
            py.check_signals()?;
        }
        let (v, l) = curve
            .eval_with_ln(xi)
            .map_err(|e| to_py_in(e, Some(&format!("curve {name} at x = {xi:?}"))))?;
        vals.push(v);
        if ln {
            lns.push(l);
        }
    }
    Ok((
        vals.into_pyarray(py).into_any(),
        ln.then(|| lns.into_pyarray(py).into_any()),
    ))
}

/// Meijer G^{m,n}_{p,q}(a; b | z) at every `z` (DLMF 16.17, mpmath's parameter order).
#[pyfunction]
#[pyo3(signature = (m, n, a, b, z))]
pub fn _meijer_g<'py>(
    py: Python<'py>,
    m: usize,
    n: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    z: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let zs = slice(&z, "z")?;
    let g = MeijerG::new(m, n, &a, &b).map_err(to_py)?;
    let out = run(py, Some(1), |cancel| {
        let mut out = Vec::with_capacity(zs.len());
        for (i, &zi) in zs.iter().enumerate() {
            if i % CHECK_EVERY == 0 {
                cancel.check()?;
            }
            match g.eval(zi) {
                Ok(v) => out.push(v),
                Err(e) => return Ok(Err((zi, e))),
            }
        }
        Ok(Ok(out))
    })?
    .map_err(|(zi, e)| to_py_in(e, Some(&format!("Meijer G at z = {zi}"))))?;
    Ok(out.into_pyarray(py).into_any())
}

/// The names of the fit models.
#[pyfunction]
pub fn _fit_models() -> Vec<&'static str> {
    ALL_MODELS.iter().map(|m| m.name()).collect()
}

/// Fits each model to `x` (as `vorocosm fit`: optional normalisation by the mean, histogram of
/// `bins` bins for χ², objective `method`).
#[pyfunction]
#[pyo3(signature = (x, models, method, bins, normalize))]
pub fn _fit<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    models: Vec<String>,
    method: &str,
    bins: usize,
    normalize: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    if bins == 0 || bins > 1_000_000 {
        return Err(value_error(format!(
            "bins must be between 1 and 1000000, got {bins}"
        )));
    }
    let method_v = FitMethod::parse(method).map_err(to_py)?;
    let models: Vec<FitModel> = models
        .iter()
        .map(|m| FitModel::parse(m))
        .collect::<Result<_, _>>()
        .map_err(to_py)?;
    if models.is_empty() {
        return Err(value_error("models: no model given"));
    }
    let mut v = slice(&x, "x")?.to_vec();
    let n = v.len();
    let mean = v.iter().sum::<f64>() / n as f64;
    match normalize {
        None => {}
        Some("mean") => {
            if mean.is_nan() || mean <= 0.0 {
                return Err(value_error(format!(
                    "normalize='mean': the sample mean is {mean}, not > 0"
                )));
            }
            v.iter_mut().for_each(|e| *e /= mean);
        }
        Some(o) => {
            return Err(value_error(format!(
                "normalize: unknown normalization '{o}' (only 'mean')"
            )))
        }
    }
    let opts = FitOptions {
        method: method_v,
        bins,
        ..Default::default()
    };
    let results = run(py, Some(1), |cancel| {
        let mut r = Vec::with_capacity(models.len());
        for &m in &models {
            cancel.check()?;
            r.push(fit_model(&v, m, &opts).map_err(|e| (m, e)));
        }
        Ok(r)
    })?;
    let d = PyDict::new(py);
    d.set_item("n", n)?;
    d.set_item("mean", mean)?;
    d.set_item("normalize", normalize)?;
    d.set_item("bins", bins)?;
    d.set_item("method", method)?;
    let out = PyDict::new(py);
    for r in results {
        let r = r.map_err(|(m, e)| to_py_in(e, Some(&format!("fitting {}", m.name()))))?;
        let j = serde_json::to_value(&r)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
        out.set_item(&r.model, json_to_py(py, &j)?)?;
    }
    d.set_item("models", out)?;
    Ok(d)
}

/// The luminosity function of `lf_nz` (the command line's `--lf` presets and overrides).
#[allow(clippy::too_many_arguments)]
fn build_lf(
    kind: &str,
    mstar: Option<f64>,
    alpha: Option<f64>,
    phistar: Option<f64>,
    c: Option<f64>,
    a: Option<f64>,
    k: Option<f64>,
    psistar: Option<f64>,
    msun: f64,
) -> PyResult<LuminosityFunction> {
    let not_for = |name: &str, v: Option<f64>, lf: &str| -> PyResult<()> {
        match v {
            Some(_) => Err(value_error(format!("{name} does not apply to lf='{lf}'"))),
            None => Ok(()),
        }
    };
    let mut lf = match kind {
        "schechter" => {
            for (n, v) in [("c", c), ("a", a), ("k", k), ("psistar", psistar)] {
                not_for(n, v, kind)?;
            }
            let mut lf = LuminosityFunction::schechter_2dfgrs();
            if let Some(al) = alpha {
                lf.shape = LfShape::Schechter { alpha: al };
            }
            if let Some(p) = phistar {
                lf.norm = p;
            }
            lf
        }
        "ml" => {
            for (n, v) in [("alpha", alpha), ("phistar", phistar), ("k", k)] {
                not_for(n, v, kind)?;
            }
            let mut lf = LuminosityFunction::mass_luminosity_2dfgrs();
            if let LfShape::MassLuminosity { a: a0, c: c0 } = lf.shape {
                lf.shape = LfShape::MassLuminosity {
                    a: a.unwrap_or(a0),
                    c: c.unwrap_or(c0),
                };
            }
            if let Some(p) = psistar {
                lf.norm = p;
            }
            lf
        }
        "gengamma" => {
            for (n, v) in [("alpha", alpha), ("phistar", phistar), ("a", a)] {
                not_for(n, v, kind)?;
            }
            let mut lf = LuminosityFunction::generalized_gamma_2dfgrs();
            if let LfShape::GeneralizedGamma { c: c0, k: k0 } = lf.shape {
                lf.shape = LfShape::GeneralizedGamma {
                    c: c.unwrap_or(c0),
                    k: k.unwrap_or(k0),
                };
            }
            if let Some(p) = psistar {
                lf.norm = p;
            }
            lf
        }
        other => {
            return Err(value_error(format!(
                "lf '{other}': expected schechter, ml or gengamma"
            )))
        }
    };
    if let Some(m) = mstar {
        lf.mstar = m;
    }
    lf.msun = msun;
    lf.validate().map_err(to_py)?;
    Ok(lf)
}

/// N(z) between two apparent magnitudes and its photometric maximum (`vorocosm lf nz`).
#[pyfunction]
#[pyo3(signature = (lf, mag_min, mag_max, h, msun, mstar, alpha, phistar, c, a, k, psistar, zmax, points))]
#[allow(clippy::too_many_arguments)]
pub fn _lf_nz<'py>(
    py: Python<'py>,
    lf: &str,
    mag_min: f64,
    mag_max: f64,
    h: f64,
    msun: f64,
    mstar: Option<f64>,
    alpha: Option<f64>,
    phistar: Option<f64>,
    c: Option<f64>,
    a: Option<f64>,
    k: Option<f64>,
    psistar: Option<f64>,
    zmax: f64,
    points: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let lfv = build_lf(lf, mstar, alpha, phistar, c, a, k, psistar, msun)?;
    let cosmo = Cosmology::euclidean(h).map_err(to_py)?;
    let p = nz::NzParams {
        lf: lfv,
        cosmo,
        mag_min,
        mag_max,
        z_max: zmax,
        points,
    };
    let r = run(py, Some(1), |_| nz::compute_nz(&p))?;
    let d = PyDict::new(py);
    let j = serde_json::to_value(lfv)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    d.set_item("lf", json_to_py(py, &j)?)?;
    d.set_item("h", h)?;
    d.set_item("mag_min", mag_min)?;
    d.set_item("mag_max", mag_max)?;
    d.set_item("flux_min", r.flux_min)?;
    d.set_item("flux_max", r.flux_max)?;
    d.set_item("flux_mid", r.flux_mid)?;
    d.set_item("z_pos_max_analytic", r.z_pos_max_analytic)?;
    d.set_item(
        "z_pos_max_analytic_at_flux_max",
        r.z_pos_max_analytic_at_flux_max,
    )?;
    d.set_item(
        "z_pos_max_analytic_at_flux_min",
        r.z_pos_max_analytic_at_flux_min,
    )?;
    d.set_item("z_pos_max_numeric", r.z_pos_max_numeric)?;
    d.set_item("n_max", r.n_max)?;
    d.set_item("z", r.z.into_pyarray(py))?;
    d.set_item("n", r.n.into_pyarray(py))?;
    Ok(d)
}

/// The Malmquist completeness ε(z) in percent (`vorocosm lf completeness`).
#[pyfunction]
#[pyo3(signature = (mag_limit, m_min, m_max, h, q0, zmax, points))]
#[allow(clippy::too_many_arguments)]
pub fn _completeness<'py>(
    py: Python<'py>,
    mag_limit: f64,
    m_min: f64,
    m_max: f64,
    h: f64,
    q0: Option<f64>,
    zmax: f64,
    points: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let cosmo = match q0 {
        Some(q) => Cosmology::mattig(h, q),
        None => Cosmology::euclidean(h),
    }
    .map_err(to_py)?;
    let r = run(py, Some(1), |_| {
        malmquist::completeness_curve(mag_limit, m_min, m_max, zmax, points, &cosmo)
    })?;
    let d = PyDict::new(py);
    d.set_item("z", r.z.into_pyarray(py))?;
    d.set_item("epsilon", r.epsilon.into_pyarray(py))?;
    d.set_item("z_complete", r.z_complete)?;
    d.set_item("z_empty", r.z_empty)?;
    Ok(d)
}
