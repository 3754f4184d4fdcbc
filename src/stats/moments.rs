//! Sample moments.

use crate::analytic::Moments;
use crate::{Error, Result};

/// Mean, variance (population convention, μ₂ = Σ(x − x̄)²/n, as moments of the sample
/// distribution compared with the model's), skewness and kurtoses of a sample. Two-pass
/// (centred) sums, so no cancellation for samples with a large mean.
pub fn sample_moments(x: &[f64]) -> Result<Moments> {
    if x.is_empty() {
        return Err(Error::param("data", "the sample is empty"));
    }
    if let Some(v) = x.iter().find(|v| !v.is_finite()) {
        return Err(Error::param("data", format!("the sample contains {v}")));
    }
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let (mut s2, mut s3, mut s4) = (0.0, 0.0, 0.0);
    for &v in x {
        let d = v - mean;
        let d2 = d * d;
        s2 += d2;
        s3 += d2 * d;
        s4 += d2 * d2;
    }
    Ok(Moments::from_central(mean, s2 / n, s3 / n, s4 / n))
}

/// The unbiased sample variance Σ(x − x̄)²/(n − 1).
pub fn sample_variance_unbiased(x: &[f64]) -> Result<f64> {
    if x.len() < 2 {
        return Err(Error::param(
            "data",
            "need at least 2 values for a variance",
        ));
    }
    let m = sample_moments(x)?;
    Ok(m.variance * x.len() as f64 / (x.len() - 1) as f64)
}
