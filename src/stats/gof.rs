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

/// Upper-tail probability of the paper's χ² with `dof` degrees of freedom,
/// Q(dof/2, χ²/2) (the regularized upper incomplete gamma of [`crate::analytic::special`]);
/// `None` without a degree of freedom. With T_i < 5 in some bins the χ² law is only
/// approximate (the paper's tables use such bins too).
pub fn chi_square_p_value(chi2: f64, dof: usize) -> Option<f64> {
    if dof == 0 || chi2.is_nan() {
        return None;
    }
    if chi2 == f64::INFINITY {
        return Some(0.0);
    }
    Some(crate::analytic::special::gamma_q(
        dof as f64 / 2.0,
        chi2.max(0.0) / 2.0,
    ))
}

/// Result of a one-sample Anderson–Darling test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AndersonDarling {
    /// A² = −n − (1/n) Σ (2i − 1) [ln F(x_(i)) + ln(1 − F(x_(n+1−i)))].
    pub a2: f64,
    /// P(A² ≥ observed) for a fully specified distribution (Marsaglia & Marsaglia 2004,
    /// `adinf` + `errfix`, accurate to ~1e-6). With a fitted parameter the true p-value is
    /// smaller: this one is conservative.
    pub p_value: f64,
    /// Sample size.
    pub n: usize,
}

/// Anderson–Darling test of a sample against a distribution (tails through `ln_sf`, so far
/// tails keep their weight instead of rounding to ln 0).
///
/// # Errors
/// An empty sample or a non-finite value.
pub fn anderson_darling<D: Distribution1D + ?Sized>(x: &[f64], d: &D) -> Result<AndersonDarling> {
    if x.is_empty() {
        return Err(Error::param("data", "the sample is empty"));
    }
    if let Some(v) = x.iter().find(|v| !v.is_finite()) {
        return Err(Error::param("data", format!("the sample contains {v}")));
    }
    let mut s = x.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    let n = s.len();
    let nf = n as f64;
    let ln_cdf = |v: f64| {
        let c = d.cdf(v);
        if c > 0.5 {
            (-d.sf(v)).ln_1p()
        } else {
            c.ln()
        }
    };
    let mut acc = 0.0;
    for i in 0..n {
        let w = (2 * i + 1) as f64;
        acc += w * (ln_cdf(s[i]) + d.ln_sf(s[n - 1 - i]));
    }
    let a2 = -nf - acc / nf;
    let p = if a2.is_finite() {
        (1.0 - ad_cdf(n, a2)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    Ok(AndersonDarling { a2, p_value: p, n })
}

/// P(A² < z) for n uniform variates (Marsaglia & Marsaglia 2004).
fn ad_cdf(n: usize, z: f64) -> f64 {
    let v = ad_inf(z);
    v + ad_errfix(n as f64, v)
}

/// The limiting distribution of A² (n → ∞).
fn ad_inf(z: f64) -> f64 {
    if z <= 0.0 {
        return 0.0;
    }
    if z < 2.0 {
        (-1.2337141 / z).exp() / z.sqrt()
            * (2.00012
                + (0.247105 - (0.0649821 - (0.0347962 - (0.011672 - 0.00168691 * z) * z) * z) * z)
                    * z)
    } else {
        (-(1.0776
            - (2.30695 - (0.43424 - (0.082433 - (0.008056 - 0.0003146 * z) * z) * z) * z) * z)
            .exp())
        .exp()
    }
}

/// The finite-n correction of [`ad_inf`].
fn ad_errfix(n: f64, x: f64) -> f64 {
    if x > 0.8 {
        return (-130.2137
            + (745.2337 - (1705.091 - (1950.646 - (1116.360 - 255.7844 * x) * x) * x) * x) * x)
            / n;
    }
    let c = 0.01265 + 0.1757 / n;
    if x < c {
        let t = x / c;
        let t = t.sqrt() * (1.0 - t) * (49.0 * t - 102.0);
        return t * (0.0037 / (n * n) + 0.00078 / n + 0.00006);
    }
    let t = (x - c) / (0.8 - c);
    let t = -0.00022633 + (6.54034 - (14.6538 - (14.458 - (8.259 - 1.91864 * t) * t) * t) * t) * t;
    t * (0.04213 / n + 0.01365 / (n * n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analytic::Exponential;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn anderson_darling_p_values_of_the_true_model_are_uniform() {
        // For samples of the tested distribution the p-values are U(0, 1): their own KS
        // distance against the uniform DF must be small (400 samples: d < 0.08 at the 5 %
        // level is 0.068), for small n (the errfix correction) and large n.
        let d = Exponential::new(1.0).unwrap();
        for &(n, seed) in &[(10usize, 1u64), (200, 2)] {
            let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
            let ps: Vec<f64> = (0..400)
                .map(|_| {
                    let x: Vec<f64> = (0..n).map(|_| -(1.0 - rng.random::<f64>()).ln()).collect();
                    anderson_darling(&x, &d).unwrap().p_value
                })
                .collect();
            let ks = ks_test_cdf(&ps, |p| p.clamp(0.0, 1.0)).unwrap();
            assert!(ks.d_max < 0.08, "n = {n}: d = {}", ks.d_max);
        }
    }

    #[test]
    fn anderson_darling_rejects_a_wrong_model_and_knows_its_critical_value() {
        // A² = 2.492 is the 5 % critical value of the fully specified case (n → ∞).
        assert!((1.0 - ad_inf(2.492) - 0.05).abs() < 1e-3);
        assert!((1.0 - ad_inf(3.857) - 0.01).abs() < 5e-4);
        let x: Vec<f64> = (1..=500).map(|i| i as f64 / 250.0).collect();
        let r = anderson_darling(&x, &Exponential::new(1.0).unwrap()).unwrap();
        // The approximation is accurate to ~1e-6 in absolute terms, also in the far tail.
        assert!(r.a2 > 20.0 && r.p_value < 1e-5, "{r:?}");
    }

    #[test]
    fn chi_square_p_values() {
        // χ² = dof has p ≈ 0.44 for dof = 10 (Q(5, 5) = 0.4405).
        assert!((chi_square_p_value(10.0, 10).unwrap() - 0.440_493).abs() < 1e-5);
        assert_eq!(chi_square_p_value(f64::INFINITY, 3), Some(0.0));
        assert_eq!(chi_square_p_value(1.0, 0), None);
    }
}
