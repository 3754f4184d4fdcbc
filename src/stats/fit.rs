//! One-parameter fits of the paper's models: maximum likelihood, least squares on the histogram
//! Σ (T_i − O_i)², or minimum of the paper's χ².
//!
//! | model | parameter | distribution |
//! |---|---|---|
//! | `kiang` | c | H(x; c) |
//! | `kiang-d` | d | H(x; d), c = 2d |
//! | `fn` | d | FN(x; d) |
//! | `exp` | b | p(x) = e^{−x/b}/b |
//! | `pvt-radius` | b | f(x, b) (PVT section radius) |
//! | `npvt-radius` | b | f(x, b)_NPVTK |
//! | `pvt-area` | s | f_A(A/s)/s (s = 1: areas in units of λ^{−2/3}) |
//!
//! The parameter is optimized on a logarithmic scale: a grid scan of ±1 e-fold around the
//! moment estimate (moved while the minimum sits at its edge), then Brent's method (relative
//! precision 1e-9).

use super::gof::{anderson_darling, chi_square, chi_square_p_value, ks_test};
use super::histogram::{ExpectedRule, Histogram};
use super::moments::sample_moments;
use crate::analytic::solve::minimize_scan;
use crate::analytic::special::ln_gamma;
use crate::analytic::stereology::{Model, SectionArea, SectionRadius};
use crate::analytic::{Distribution1D, Exponential, FerencNeda, Kiang};
use crate::{Error, Result};
use serde::Serialize;
use std::collections::BTreeMap;

/// A one-parameter model of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FitModel {
    /// Kiang H(x; c).
    Kiang,
    /// Kiang H(x; d) with c = 2d.
    KiangD,
    /// Ferenc–Neda FN(x; d).
    FerencNeda,
    /// Exponential with mean b.
    Exponential,
    /// PVT section radius f(x, b).
    PvtRadius,
    /// NPVT section radius f(x, b)_NPVTK.
    NpvtRadius,
    /// PVT section area with scale s.
    PvtArea,
}

/// All models, in the order of [`FitModel::name`].
pub const ALL_MODELS: [FitModel; 7] = [
    FitModel::Kiang,
    FitModel::KiangD,
    FitModel::FerencNeda,
    FitModel::Exponential,
    FitModel::PvtRadius,
    FitModel::NpvtRadius,
    FitModel::PvtArea,
];

impl FitModel {
    /// Command-line name.
    pub fn name(self) -> &'static str {
        match self {
            FitModel::Kiang => "kiang",
            FitModel::KiangD => "kiang-d",
            FitModel::FerencNeda => "fn",
            FitModel::Exponential => "exp",
            FitModel::PvtRadius => "pvt-radius",
            FitModel::NpvtRadius => "npvt-radius",
            FitModel::PvtArea => "pvt-area",
        }
    }

    /// Parses a command-line name.
    pub fn parse(s: &str) -> Result<Self> {
        let t = s.trim().to_ascii_lowercase();
        ALL_MODELS
            .iter()
            .copied()
            .find(|m| m.name() == t)
            .ok_or_else(|| {
                Error::param(
                    "models",
                    format!(
                        "unknown model '{s}' (known: {})",
                        ALL_MODELS
                            .iter()
                            .map(|m| m.name())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })
    }

    /// Name of the fitted parameter.
    pub fn parameter(self) -> &'static str {
        match self {
            FitModel::Kiang => "c",
            FitModel::KiangD | FitModel::FerencNeda => "d",
            FitModel::Exponential | FitModel::PvtRadius | FitModel::NpvtRadius => "b",
            FitModel::PvtArea => "s",
        }
    }

    /// The distribution with parameter value θ.
    pub fn distribution(self, theta: f64) -> Result<Box<dyn Distribution1D>> {
        Ok(match self {
            FitModel::Kiang => Box::new(Kiang::new(theta)?),
            FitModel::KiangD => Box::new(Kiang::from_dimension(theta)?),
            FitModel::FerencNeda => Box::new(FerencNeda::new(theta)?),
            FitModel::Exponential => Box::new(Exponential::new(theta)?),
            FitModel::PvtRadius => Box::new(SectionRadius::pvt(theta)?),
            FitModel::NpvtRadius => Box::new(SectionRadius::npvt(theta)?),
            FitModel::PvtArea => Box::new(SectionArea::with_scale(Model::Pvt, theta)?),
        })
    }

    /// (shape k, rate κ) when the model is a gamma distribution k ln κ + (k−1) ln x − κx −
    /// ln Γ(k) (Kiang, Ferenc–Neda, exponential): the likelihood then depends on the sample only
    /// through Σx and Σ ln x.
    fn gamma_shape_rate(self, theta: f64) -> Option<(f64, f64)> {
        match self {
            FitModel::Kiang => Some((theta, theta)),
            FitModel::KiangD => Some((2.0 * theta, 2.0 * theta)),
            FitModel::FerencNeda => {
                let k = (3.0 * theta + 1.0) / 2.0;
                Some((k, k))
            }
            FitModel::Exponential => Some((1.0, 1.0 / theta)),
            _ => None,
        }
    }

    /// Moment estimate of θ from the sample mean and squared coefficient of variation.
    pub fn initial_guess(self, mean: f64, cv2: f64) -> f64 {
        let g = match self {
            FitModel::Kiang => 1.0 / cv2,
            FitModel::KiangD => 0.5 / cv2,
            FitModel::FerencNeda => (2.0 / cv2 - 1.0) / 3.0,
            FitModel::Exponential => mean,
            FitModel::PvtRadius => mean * SectionRadius::unit_mean_b(Model::Pvt),
            FitModel::NpvtRadius => mean * SectionRadius::unit_mean_b(Model::Npvt),
            FitModel::PvtArea => mean / SectionArea::pvt().mean(),
        };
        if g.is_finite() && g > 0.0 {
            g
        } else {
            1.0
        }
    }
}

/// Objective of a fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum FitMethod {
    /// Maximum likelihood on the individual values.
    #[default]
    MaxLikelihood,
    /// Least squares Σ (T_i − O_i)² on the histogram.
    LeastSquares,
    /// Minimum of the paper's χ² = Σ (T_i − O_i)²/T_i on the histogram.
    MinChiSquare,
}

impl FitMethod {
    /// Parses `ml`, `lsq` or `chi2`.
    pub fn parse(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "ml" | "max-likelihood" => Ok(FitMethod::MaxLikelihood),
            "lsq" | "least-squares" => Ok(FitMethod::LeastSquares),
            "chi2" | "min-chi2" => Ok(FitMethod::MinChiSquare),
            _ => Err(Error::param(
                "method",
                format!("unknown fit method '{s}' (ml, lsq, chi2)"),
            )),
        }
    }
}

/// Options of [`fit_model`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FitOptions {
    /// Objective.
    pub method: FitMethod,
    /// Number of histogram bins (the paper uses 30–40).
    pub bins: usize,
    /// How the theoretical frequencies are computed.
    pub rule: ExpectedRule,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            method: FitMethod::MaxLikelihood,
            bins: 30,
            rule: ExpectedRule::Integral,
        }
    }
}

/// Result of a fit (or of the evaluation of a model with given parameters).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitResult {
    /// Model name.
    pub model: String,
    /// Fitted parameters.
    pub parameters: BTreeMap<String, f64>,
    /// Objective used (`fixed` when the parameter was given).
    pub method: String,
    /// The paper's χ² on the histogram.
    pub chi2: f64,
    /// Number of bins in χ².
    pub bins: usize,
    /// Degrees of freedom of χ²: bins − 1 − fitted parameters.
    pub chi2_dof: usize,
    /// P(χ²_dof ≥ χ²) (`None` without a degree of freedom; 0 for an infinite χ²).
    pub chi2_p_value: Option<f64>,
    /// Kolmogorov–Smirnov d_max of the sample against the fitted DF.
    pub d_max: f64,
    /// Asymptotic KS p-value (conservative for a fitted parameter).
    pub ks_p_value: f64,
    /// Anderson–Darling A² against the fitted DF (weights the tails).
    pub ad_a2: f64,
    /// Anderson–Darling p-value of the fully specified case (conservative for a fitted
    /// parameter).
    pub ad_p_value: f64,
    /// Log-likelihood Σ ln f(x_i).
    pub ln_likelihood: f64,
    /// Sample size.
    pub n: usize,
}

fn ln_likelihood(d: &dyn Distribution1D, x: &[f64]) -> f64 {
    let mut s = 0.0;
    for &v in x {
        s += d.ln_pdf(v);
    }
    if s.is_nan() {
        f64::NEG_INFINITY
    } else {
        s
    }
}

fn check_data(x: &[f64]) -> Result<()> {
    if x.is_empty() {
        return Err(Error::param("data", "the sample is empty"));
    }
    if let Some(v) = x.iter().find(|v| !v.is_finite() || **v < 0.0) {
        return Err(Error::param(
            "data",
            format!("the models are defined for x ≥ 0; the sample contains {v}"),
        ));
    }
    Ok(())
}

/// Fits one model to a sample.
pub fn fit_model(x: &[f64], model: FitModel, opts: &FitOptions) -> Result<FitResult> {
    check_data(x)?;
    // Moments of the sample scaled by a power of two near its largest value (exact), so that
    // values near 1e-300 (variance below the smallest double) or 1e300 (squares overflow)
    // keep their relative spread.
    let top = x.iter().fold(0.0f64, |a, &b| a.max(b));
    let scale = if top > 0.0 {
        2f64.powi(top.log2().floor() as i32)
    } else {
        1.0
    };
    let scaled: Vec<f64> = x.iter().map(|v| v / scale).collect();
    let ms = sample_moments(&scaled)?;
    if ms.variance.is_nan() || ms.variance <= 0.0 {
        return Err(Error::param(
            "data",
            "the sample has zero variance: nothing to fit",
        ));
    }
    let mean = ms.mean * scale;
    let cv2 = ms.variance / (ms.mean * ms.mean);
    let hist = Histogram::from_sample(x, opts.bins)?;
    let obs = hist.observed();
    let n = x.len() as f64;
    let sum_x: f64 = x.iter().sum();
    let sum_ln_x: f64 = x.iter().map(|v| v.ln()).sum();
    let objective = |u: f64| -> f64 {
        let theta = u.exp();
        if opts.method == FitMethod::MaxLikelihood {
            if let Some((k, rate)) = model.gamma_shape_rate(theta) {
                // −ln L from the sufficient statistics (O(1) per evaluation).
                let ll = n * (k * rate.ln() - ln_gamma(k)) + (k - 1.0) * sum_ln_x - rate * sum_x;
                return if ll.is_nan() { f64::INFINITY } else { -ll };
            }
        }
        let d = match model.distribution(theta) {
            Ok(d) => d,
            Err(_) => return f64::INFINITY,
        };
        let v = match opts.method {
            FitMethod::MaxLikelihood => -ln_likelihood(d.as_ref(), x),
            FitMethod::LeastSquares => {
                let t = hist.expected(d.as_ref(), opts.rule);
                t.iter().zip(&obs).map(|(a, b)| (a - b) * (a - b)).sum()
            }
            FitMethod::MinChiSquare => {
                let t = hist.expected(d.as_ref(), opts.rule);
                chi_square(&obs, &t)
                    .map(|c| c.chi2)
                    .unwrap_or(f64::INFINITY)
            }
        };
        if v.is_nan() {
            f64::INFINITY
        } else {
            v
        }
    };
    // Scan ±1 e-fold around the moment estimate; move the window while the minimum is at
    // its edge (up to ±8 e-folds).
    let mut u0 = model.initial_guess(mean, cv2).ln();
    let (mut u, mut fu) = (u0, f64::INFINITY);
    for _ in 0..8 {
        let (lo, hi) = (u0 - 1.0, u0 + 1.0);
        let r = minimize_scan(&objective, lo, hi, 21, 1e-9);
        u = r.0;
        fu = r.1;
        if !fu.is_finite() || (u - lo).abs() > 0.05 && (hi - u).abs() > 0.05 {
            break;
        }
        u0 = u;
    }
    if !fu.is_finite() {
        return Err(Error::Numerical(format!(
            "fit of {} failed: the objective is infinite for every {} (values outside the support?)",
            model.name(),
            model.parameter()
        )));
    }
    let mut r = evaluate_model(x, model, u.exp(), opts)?;
    r.chi2_dof = r.bins.saturating_sub(2);
    r.chi2_p_value = chi_square_p_value(r.chi2, r.chi2_dof);
    r.method = match opts.method {
        FitMethod::MaxLikelihood => "ml",
        FitMethod::LeastSquares => "lsq",
        FitMethod::MinChiSquare => "chi2",
    }
    .to_string();
    Ok(r)
}

/// χ², d_max and likelihood of a model with a given parameter value.
pub fn evaluate_model(
    x: &[f64],
    model: FitModel,
    theta: f64,
    opts: &FitOptions,
) -> Result<FitResult> {
    check_data(x)?;
    let d = model.distribution(theta)?;
    let hist = Histogram::from_sample(x, opts.bins)?;
    let chi = chi_square(&hist.observed(), &hist.expected(d.as_ref(), opts.rule))?;
    let ks = ks_test(x, d.as_ref())?;
    let ad = anderson_darling(x, d.as_ref())?;
    let dof = chi.bins.saturating_sub(1);
    let mut parameters = BTreeMap::new();
    parameters.insert(model.parameter().to_string(), theta);
    if model == FitModel::Kiang {
        parameters.insert("d".into(), theta / 2.0);
    }
    if model == FitModel::KiangD {
        parameters.insert("c".into(), 2.0 * theta);
    }
    Ok(FitResult {
        model: model.name().to_string(),
        parameters,
        method: "fixed".into(),
        chi2: chi.chi2,
        bins: chi.bins,
        chi2_dof: dof,
        chi2_p_value: chi_square_p_value(chi.chi2, dof),
        d_max: ks.d_max,
        ks_p_value: ks.p_value,
        ad_a2: ad.a2,
        ad_p_value: ad.p_value,
        ln_likelihood: ln_likelihood(d.as_ref(), x),
        n: x.len(),
    })
}
