//! One correlation-function analysis: DD (and DR, RR), ξ with its errors, and the power-law
//! fit — what `vorocosm corr` and the experiments run.

use super::estimators::{estimate_xi, Correlation, Estimator, XiInputs};
use super::fit::{fit_power_law, PowerLawFit};
use super::paircount::{count_pairs_auto, count_pairs_cross, CountParams, PairCounts};
use super::points::{Boundary, Points};
use super::Bins;
use crate::error::{Error, Result};
use std::time::Instant;

/// What to compute.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Analysis {
    /// Separation bins.
    pub bins: Bins,
    /// Estimator.
    pub estimator: Estimator,
    /// Open or periodic.
    pub boundary: Boundary,
    /// Number of jackknife regions (1: none; labels must be attached to the catalogues).
    pub jackknife: usize,
    /// Power-law fit range `[rlo, rhi]`, if any.
    pub fit: Option<(f64, f64)>,
    /// Column refinement of the pair counter.
    pub refine: usize,
}

/// The result of an analysis.
#[derive(Clone, Debug)]
pub struct XiResult {
    /// DD (or D1D2 for a cross-correlation).
    pub dd: PairCounts,
    /// DR (Landy–Szalay only).
    pub dr: Option<PairCounts>,
    /// RR (None: analytic RR of the periodic box).
    pub rr: Option<PairCounts>,
    /// ξ and its errors.
    pub xi: Correlation,
    /// Separation of each bin used for plots and fits: ravg of DD where it has pairs, else the
    /// nominal bin centre.
    pub r: Vec<f64>,
    /// The fit, or why it could not be made.
    pub fit: Option<std::result::Result<PowerLawFit, String>>,
    /// Seconds spent on DD, DR, RR.
    pub seconds: [f64; 3],
}

/// Runs DD, DR and RR as needed and estimates ξ.
///
/// Without randoms the boundary must be periodic (analytic RR, natural estimator). A
/// cross-correlation (`data2`) uses the natural estimator `D1D2/RR − 1`.
///
/// # Errors
/// As the pair counts and [`estimate_xi`]; [`Error::InvalidParameter`] for Landy–Szalay
/// without randoms or a cross-correlation with Landy–Szalay.
pub fn correlate(
    data: &Points,
    data2: Option<&Points>,
    randoms: Option<&Points>,
    a: &Analysis,
) -> Result<XiResult> {
    let params = CountParams {
        ravg: true,
        refine: a.refine,
        nregions: a.jackknife,
    };
    let box_volume = a.boundary.periods().map(|p| p[0] * p[1] * p[2]);
    if randoms.is_none() && box_volume.is_none() {
        return Err(Error::param(
            "randoms",
            "an open (non-periodic) catalogue needs randoms (--randoms FILE or --random-factor K)",
        ));
    }
    if data2.is_some() && a.estimator == Estimator::LandySzalay {
        return Err(Error::param(
            "estimator",
            "cross-correlations use the natural estimator D1D2/RR − 1 (give --estimator natural)",
        ));
    }
    let t = Instant::now();
    let dd = match data2 {
        None => count_pairs_auto(data, &a.bins, &a.boundary, &params)?,
        Some(d2) => count_pairs_cross(data, d2, &a.bins, &a.boundary, &params)?,
    };
    let t_dd = t.elapsed().as_secs_f64();
    let (mut dr, mut rr, mut t_dr, mut t_rr) = (None, None, 0.0, 0.0);
    if let Some(r) = randoms {
        if a.estimator == Estimator::LandySzalay {
            let t = Instant::now();
            dr = Some(count_pairs_cross(data, r, &a.bins, &a.boundary, &params)?);
            t_dr = t.elapsed().as_secs_f64();
        }
        let t = Instant::now();
        rr = Some(count_pairs_auto(r, &a.bins, &a.boundary, &params)?);
        t_rr = t.elapsed().as_secs_f64();
    }
    let xi = match data2 {
        None => estimate_xi(
            &XiInputs {
                data,
                dd: &dd,
                randoms: randoms.zip(rr.as_ref()).map(|(r, rr)| (r, dr.as_ref(), rr)),
                box_volume,
            },
            a.estimator,
        )?,
        Some(d2) => cross_natural(data, d2, &dd, randoms.zip(rr.as_ref()), box_volume)?,
    };
    let nb = a.bins.nbins();
    let r: Vec<f64> = (0..nb)
        .map(|b| {
            if dd.npairs[b] > 0 {
                dd.ravg(b)
            } else {
                a.bins.centre(b)
            }
        })
        .collect();
    let fit = a.fit.map(|(lo, hi)| {
        fit_power_law(
            &r,
            &xi.xi,
            &xi.sigma,
            &xi.covariance,
            xi.samples.len(),
            lo,
            hi,
        )
        .map_err(|e| e.to_string())
    });
    Ok(XiResult {
        dd,
        dr,
        rr,
        xi,
        r,
        fit,
        seconds: [t_dd, t_dr, t_rr],
    })
}

/// ξ₁₂ = D1D2/(Σw₁Σw₂) / RR_n − 1, with jackknife samples when the counts carry regions.
fn cross_natural(
    d1: &Points,
    d2: &Points,
    dd: &PairCounts,
    randoms: Option<(&Points, &PairCounts)>,
    box_volume: Option<f64>,
) -> Result<Correlation> {
    let nb = dd.bins.nbins();
    let sums = |p: &Points, ex: Option<usize>| -> (f64, f64) {
        let mut s = (0.0, 0.0);
        for i in 0..p.len() {
            if ex.is_some_and(|k| p.region.as_ref().is_some_and(|r| r[i] as usize == k)) {
                continue;
            }
            let w = p.weight(i);
            s.0 += w;
            s.1 += w * w;
        }
        s
    };
    let compute = |ex: Option<usize>| -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let norm = sums(d1, ex).0 * sums(d2, ex).0;
        let ddn: Vec<f64> = (0..nb)
            .map(|b| ex.map_or(dd.weighted_count(b), |k| dd.weighted_count_without(b, k)) / norm)
            .collect();
        let rrn: Vec<f64> = match randoms {
            Some((r, rr)) => {
                let (s1, s2) = sums(r, ex);
                (0..nb)
                    .map(|b| {
                        let mut v =
                            ex.map_or(rr.weighted_count(b), |k| rr.weighted_count_without(b, k));
                        if b == 0 && rr.bins.rmin() <= 0.0 {
                            v -= s2;
                        }
                        v / (s1 * s1 - s2)
                    })
                    .collect()
            }
            None => (0..nb)
                .map(|b| dd.bins.shell_volume(b) / box_volume.unwrap_or(f64::NAN))
                .collect(),
        };
        let xi = (0..nb)
            .map(|b| {
                if rrn[b] > 0.0 {
                    ddn[b] / rrn[b] - 1.0
                } else {
                    f64::NAN
                }
            })
            .collect();
        (xi, ddn, rrn)
    };
    let (xi, ddn, rrn) = compute(None);
    let mut samples = Vec::new();
    let (sigma, covariance, kind) = if dd.nregions > 1 {
        for k in 0..dd.nregions {
            samples.push(compute(Some(k)).0);
        }
        let c = super::estimators::jackknife_covariance(&samples);
        let s = (0..nb).map(|b| c[b * nb + b].max(0.0).sqrt()).collect();
        (s, c, "jackknife")
    } else {
        let s = (0..nb)
            .map(|b| {
                let n = dd.npairs[b] as f64;
                if n > 0.0 {
                    (1.0 + xi[b]).abs() / n.sqrt()
                } else {
                    f64::NAN
                }
            })
            .collect();
        (s, Vec::new(), "poisson")
    };
    Ok(Correlation {
        xi,
        dd: ddn,
        dr: Vec::new(),
        rr: rrn,
        sigma,
        covariance,
        samples,
        estimator: Estimator::Natural,
        error_kind: kind.to_string(),
    })
}
