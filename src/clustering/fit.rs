//! Power-law fit `log10 ξ = a + b log10 r` by generalised least squares: `r_G = 10^(−a/b)`
//! (the correlation length r₀ when ξ = (r/r₀)^(−γ)), `γ = −b`.
//!
//! The covariance of `log10 ξ` is the covariance of ξ (jackknife, or diagonal Poisson)
//! propagated to first order, `C_ab / (ξ_a ξ_b ln²10)`. With a jackknife covariance from K
//! samples the inverse is scaled by Hartlap's factor `(K − p − 2)/(K − 1)` (p bins used);
//! the fit needs K > p + 2. Errors on r_G and γ follow from the parameter covariance
//! `(Xᵀ C⁻¹ X)⁻¹` by linear propagation.

use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// The result of a power-law fit.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PowerLawFit {
    /// Intercept a of log10 ξ = a + b log10 r.
    pub a: f64,
    /// Slope b.
    pub b: f64,
    /// Parameter covariance `[[σ_aa, σ_ab], [σ_ab, σ_bb]]`.
    pub cov: [[f64; 2]; 2],
    /// γ = −b.
    pub gamma: f64,
    /// 1σ error of γ.
    pub gamma_err: f64,
    /// r_G = 10^(−a/b) (length unit of r).
    pub r0: f64,
    /// 1σ error of r_G.
    pub r0_err: f64,
    /// χ² of the fit.
    pub chi2: f64,
    /// Degrees of freedom (bins used − 2).
    pub dof: usize,
    /// Bins used (those in the range with ξ > 0 and a finite error).
    pub bins_used: Vec<usize>,
    /// `"jackknife"` (full covariance, Hartlap-corrected) or `"diagonal"`.
    pub covariance_kind: String,
}

/// Fits a power law to `xi(r)` over bins whose `r` lies in `[rlo, rhi]`.
///
/// `cov` is the covariance of ξ (row-major nbins × nbins) or empty; `sigma` the 1σ errors
/// (used when `cov` is empty); `nsamples` the number of jackknife samples behind `cov`.
///
/// # Errors
/// [`Error::InvalidParameter`] if fewer than 3 usable bins lie in the range, if the range is
/// empty, or if the jackknife has too few samples for the bins used;
/// [`Error::Numerical`] if the covariance is singular.
///
/// # Examples
/// ```
/// use vorocosm::clustering::fit::fit_power_law;
/// let r = [1.0, 2.0, 4.0, 8.0];
/// let xi: Vec<f64> = r.iter().map(|&r: &f64| (r / 5.0f64).powf(-1.8)).collect();
/// let sigma: Vec<f64> = xi.iter().map(|x| 0.05 * x).collect();
/// let f = fit_power_law(&r, &xi, &sigma, &[], 0, 0.5, 10.0).unwrap();
/// assert!((f.gamma - 1.8).abs() < 1e-12 && (f.r0 - 5.0).abs() < 1e-12);
/// ```
#[allow(clippy::too_many_arguments)]
pub fn fit_power_law(
    r: &[f64],
    xi: &[f64],
    sigma: &[f64],
    cov: &[f64],
    nsamples: usize,
    rlo: f64,
    rhi: f64,
) -> Result<PowerLawFit> {
    if rlo.partial_cmp(&rhi) != Some(std::cmp::Ordering::Less) {
        return Err(Error::param("fit", format!("empty range [{rlo}, {rhi}]")));
    }
    let nb = xi.len();
    let full = !cov.is_empty();
    let used: Vec<usize> = (0..nb)
        .filter(|&b| {
            r[b] >= rlo
                && r[b] <= rhi
                && xi[b] > 0.0
                && xi[b].is_finite()
                && if full {
                    cov[b * nb + b] > 0.0 && cov[b * nb + b].is_finite()
                } else {
                    sigma[b] > 0.0 && sigma[b].is_finite()
                }
        })
        .collect();
    let p = used.len();
    if p < 3 {
        return Err(Error::param(
            "fit",
            format!(
                "only {p} bins with ξ > 0 and a finite error lie in [{rlo}, {rhi}]; need at least 3"
            ),
        ));
    }
    if full && nsamples < p + 3 {
        return Err(Error::param(
            "fit",
            format!(
                "{nsamples} jackknife samples cannot constrain a {p}-bin covariance (need > {}); use more regions or fewer bins",
                p + 2
            ),
        ));
    }
    let ln10 = std::f64::consts::LN_10;
    let y = DVector::from_iterator(p, used.iter().map(|&b| xi[b].log10()));
    let x = DMatrix::from_fn(p, 2, |i, j| if j == 0 { 1.0 } else { r[used[i]].log10() });
    let c = DMatrix::from_fn(p, p, |i, j| {
        let (a, b) = (used[i], used[j]);
        let cab = if full {
            cov[a * nb + b]
        } else if i == j {
            sigma[a] * sigma[a]
        } else {
            0.0
        };
        cab / (xi[a] * xi[b] * ln10 * ln10)
    });
    let mut cinv = c
        .try_inverse()
        .ok_or_else(|| Error::Numerical("the covariance of log ξ is singular".into()))?;
    if full {
        cinv *= (nsamples as f64 - p as f64 - 2.0) / (nsamples as f64 - 1.0);
    }
    let xtc = x.transpose() * &cinv;
    let fisher = &xtc * &x;
    let pcov = fisher
        .try_inverse()
        .ok_or_else(|| Error::Numerical("the fit's normal matrix is singular".into()))?;
    let beta = &pcov * (&xtc * &y);
    let (a, b) = (beta[0], beta[1]);
    let res = &y - &x * &beta;
    let chi2 = (res.transpose() * &cinv * &res)[(0, 0)];
    let cov2 = [[pcov[(0, 0)], pcov[(0, 1)]], [pcov[(1, 0)], pcov[(1, 1)]]];
    // r0 = 10^(−a/b): d ln r0 = −ln10 (da/b − a db/b²).
    let r0 = 10f64.powf(-a / b);
    let (ga, gb) = (-1.0 / b, a / (b * b));
    let var_log10 = ga * ga * cov2[0][0] + 2.0 * ga * gb * cov2[0][1] + gb * gb * cov2[1][1];
    let r0_err = r0 * ln10 * var_log10.max(0.0).sqrt();
    Ok(PowerLawFit {
        a,
        b,
        cov: cov2,
        gamma: -b,
        gamma_err: cov2[1][1].max(0.0).sqrt(),
        r0,
        r0_err,
        chi2,
        dof: p - 2,
        bins_used: used,
        covariance_kind: if full { "jackknife" } else { "diagonal" }.to_string(),
    })
}
