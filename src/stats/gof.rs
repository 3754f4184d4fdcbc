//! Goodness of fit: the paper's χ² = Σ (T_i − O_i)²/T_i and the Kolmogorov–Smirnov distance.

use crate::analytic::Distribution1D;
use crate::{Error, Result};
use serde::Serialize;
use std::f64::consts::PI;

/// The paper's χ² of observed counts O_i against theoretical counts T_i.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChiSquare {
    /// Σ (T_i − O_i)²/T_i over the bins with T_i > 0 (+∞ if a bin has O_i > 0 but T_i = 0).
    pub chi2: f64,
    /// Number of bins that entered the sum.
    pub bins: usize,
}

/// χ² = Σ (T_i − O_i)²/T_i (the paper's definition; not divided by the degrees of freedom).
/// Bins with T_i = 0 and O_i = 0 are skipped.
pub fn chi_square(observed: &[f64], expected: &[f64]) -> Result<ChiSquare> {
    if observed.len() != expected.len() {
        return Err(Error::param(
            "bins",
            format!(
                "{} observed vs {} expected bins",
                observed.len(),
                expected.len()
            ),
        ));
    }
    let mut chi2 = 0.0;
    let mut bins = 0;
    for (&o, &t) in observed.iter().zip(expected) {
        if t > 0.0 {
            chi2 += (t - o) * (t - o) / t;
            bins += 1;
        } else if o > 0.0 {
            chi2 = f64::INFINITY;
            bins += 1;
        }
    }
    Ok(ChiSquare { chi2, bins })
}

/// Result of a one-sample Kolmogorov–Smirnov test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KsTest {
    /// d_max = sup_x |F_n(x) − F(x)|.
    pub d_max: f64,
    /// Asymptotic p-value Q_KS((√n + 0.12 + 0.11/√n) d_max) (Stephens' correction; accurate to
    /// a few per cent for n ≥ 5, better for large n).
    pub p_value: f64,
    /// Sample size.
    pub n: usize,
}

/// KS distance of a sample against a distribution's DF (both one-sided deviations at every jump).
pub fn ks_test<D: Distribution1D + ?Sized>(x: &[f64], d: &D) -> Result<KsTest> {
    ks_test_cdf(x, |v| d.cdf(v))
}

/// KS distance of a sample against a DF given as a closure.
pub fn ks_test_cdf<F: Fn(f64) -> f64>(x: &[f64], cdf: F) -> Result<KsTest> {
    if x.is_empty() {
        return Err(Error::param("data", "the sample is empty"));
    }
    if let Some(v) = x.iter().find(|v| !v.is_finite()) {
        return Err(Error::param("data", format!("the sample contains {v}")));
    }
    let mut s = x.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    let n = s.len() as f64;
    let mut d: f64 = 0.0;
    for (i, &v) in s.iter().enumerate() {
        let f = cdf(v);
        d = d.max(f - i as f64 / n).max((i + 1) as f64 / n - f);
    }
    let sn = n.sqrt();
    Ok(KsTest {
        d_max: d,
        p_value: kolmogorov_q((sn + 0.12 + 0.11 / sn) * d),
        n: s.len(),
    })
}

/// Q_KS(λ) = 2 Σ_{k≥1} (−1)^{k−1} e^{−2k²λ²} = P(K > λ) of the Kolmogorov distribution.
pub fn kolmogorov_q(lambda: f64) -> f64 {
    if lambda <= 0.0 {
        return 1.0;
    }
    if lambda < 1.18 {
        // P(K ≤ λ) = √(2π)/λ Σ_{k≥1} e^{−(2k−1)²π²/(8λ²)} (converges fast for small λ).
        let y = -PI * PI / (8.0 * lambda * lambda);
        let mut s = 0.0;
        for k in 1..=20 {
            let j = (2 * k - 1) as f64;
            s += (y * j * j).exp();
        }
        (1.0 - (2.0 * PI).sqrt() / lambda * s).clamp(0.0, 1.0)
    } else {
        let mut s = 0.0;
        for k in 1..=100 {
            let kf = k as f64;
            let t = (-2.0 * kf * kf * lambda * lambda).exp();
            s += if k % 2 == 1 { t } else { -t };
            if t < 1e-300 {
                break;
            }
        }
        (2.0 * s).clamp(0.0, 1.0)
    }
}
