//! Correlation-function estimators (natural, Landy–Szalay, analytic RR of a periodic box) and
//! jackknife covariances.
//!
//! # Normalisation
//! Pair counts are weighted (Σ w_i w_j; the plain counts without weights) and ordered, as
//! [`PairCounts`] holds them. They are divided by the number of ordered pairs of the
//! catalogues: `(Σw)² − Σw²` for an auto-count (the self-pairs that [`PairCounts`] puts in the
//! first bin when `rmin = 0` are removed first), `Σw₁·Σw₂` for a cross-count. The analytic
//! RR of a periodic box of volume V is the shell volume over V.
//!
//! * natural (Peebles–Hauser): `ξ = DD/RR − 1`;
//! * Landy–Szalay: `ξ = (DD − 2DR + RR)/RR`.
//!
//! # Jackknife
//! With K regions, sample k drops every pair with a point in region k (from DD, DR and RR and
//! from the normalisations), and the covariance is `(K−1)/K Σ_k (ξ_k − ξ̄)(ξ_k − ξ̄)ᵀ`.

use super::paircount::PairCounts;
use super::points::Points;
use crate::error::{Error, Result};

/// Which estimator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Estimator {
    /// ξ = DD/RR − 1.
    Natural,
    /// ξ = (DD − 2DR + RR)/RR.
    LandySzalay,
}

impl std::str::FromStr for Estimator {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "natural" | "ph" | "peebles-hauser" => Ok(Estimator::Natural),
            "ls" | "landy-szalay" | "landyszalay" => Ok(Estimator::LandySzalay),
            _ => Err(format!("unknown estimator '{s}' (expected natural or ls)")),
        }
    }
}

/// The counts an estimator needs.
#[derive(Clone, Copy, Debug)]
pub struct XiInputs<'a> {
    /// The data catalogue.
    pub data: &'a Points,
    /// DD (auto-count of the data).
    pub dd: &'a PairCounts,
    /// The randoms and their counts DR (data × randoms) and RR, or `None` for the analytic RR
    /// of a periodic box.
    pub randoms: Option<(&'a Points, Option<&'a PairCounts>, &'a PairCounts)>,
    /// Volume of the periodic box, for the analytic RR.
    pub box_volume: Option<f64>,
}

/// A correlation function with its normalised counts and errors.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Correlation {
    /// ξ per bin (NaN where RR = 0).
    pub xi: Vec<f64>,
    /// Normalised DD per bin.
    pub dd: Vec<f64>,
    /// Normalised DR per bin (empty without randoms or for the natural estimator).
    pub dr: Vec<f64>,
    /// Normalised RR per bin.
    pub rr: Vec<f64>,
    /// 1σ errors: jackknife when regions were used, else the Poisson estimate
    /// `(1 + ξ)/√(DD_pairs/2)` for an auto-count.
    pub sigma: Vec<f64>,
    /// Jackknife covariance (nbins × nbins, row-major), empty without regions.
    pub covariance: Vec<f64>,
    /// ξ of each jackknife sample.
    pub samples: Vec<Vec<f64>>,
    /// The estimator used.
    pub estimator: Estimator,
    /// `"jackknife"` or `"poisson"`.
    pub error_kind: String,
}

/// ξ, DD, DR, RR (normalised) of one sample.
type Parts = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

/// Σw and Σw² of a catalogue, optionally without the points of one region.
fn sums(p: &Points, exclude: Option<usize>) -> (f64, f64) {
    match exclude {
        None => p.weight_sums(),
        Some(k) => {
            let r = p.region.as_deref().unwrap_or(&[]);
            let mut s = (0.0, 0.0);
            for i in 0..p.len() {
                if r.get(i).is_some_and(|&v| v as usize == k) {
                    continue;
                }
                let w = p.weight(i);
                s.0 += w;
                s.1 += w * w;
            }
            s
        }
    }
}

/// Normalised auto-counts (self-pairs removed).
fn norm_auto(c: &PairCounts, p: &Points, exclude: Option<usize>) -> Vec<f64> {
    let (s1, s2) = sums(p, exclude);
    let norm = s1 * s1 - s2;
    (0..c.bins.nbins())
        .map(|b| {
            let mut v = match exclude {
                None => c.weighted_count(b),
                Some(k) => c.weighted_count_without(b, k),
            };
            if b == 0 && c.autocorr && c.bins.rmin() <= 0.0 {
                v -= s2;
            }
            v / norm
        })
        .collect()
}

fn norm_cross(c: &PairCounts, p1: &Points, p2: &Points, exclude: Option<usize>) -> Vec<f64> {
    let norm = sums(p1, exclude).0 * sums(p2, exclude).0;
    (0..c.bins.nbins())
        .map(|b| {
            let v = match exclude {
                None => c.weighted_count(b),
                Some(k) => c.weighted_count_without(b, k),
            };
            v / norm
        })
        .collect()
}

fn xi_of(est: Estimator, dd: &[f64], dr: &[f64], rr: &[f64]) -> Vec<f64> {
    (0..dd.len())
        .map(|b| {
            if rr[b] <= 0.0 {
                return f64::NAN;
            }
            match est {
                Estimator::Natural => dd[b] / rr[b] - 1.0,
                Estimator::LandySzalay => (dd[b] - 2.0 * dr[b] + rr[b]) / rr[b],
            }
        })
        .collect()
}

/// Computes ξ with the chosen estimator, and its jackknife covariance when the counts carry
/// regions.
///
/// # Errors
/// [`Error::InvalidParameter`] when Landy–Szalay lacks DR or randoms, when neither randoms
/// nor a box volume are given, or when the counts' bins differ.
pub fn estimate_xi(inp: &XiInputs<'_>, est: Estimator) -> Result<Correlation> {
    let nb = inp.dd.bins.nbins();
    let jk = inp.dd.nregions;
    let compute = |exclude: Option<usize>| -> Result<Parts> {
        let dd = norm_auto(inp.dd, inp.data, exclude);
        let (dr, rr) = match inp.randoms {
            Some((rand, dr, rr)) => {
                if rr.bins != inp.dd.bins {
                    return Err(Error::param("bins", "DD and RR use different bins"));
                }
                let rrn = norm_auto(rr, rand, exclude);
                let drn = match (est, dr) {
                    (Estimator::LandySzalay, Some(dr)) => norm_cross(dr, inp.data, rand, exclude),
                    (Estimator::LandySzalay, None) => {
                        return Err(Error::param(
                            "estimator",
                            "Landy–Szalay needs the DR counts",
                        ))
                    }
                    (Estimator::Natural, _) => vec![0.0; nb],
                };
                (drn, rrn)
            }
            None => {
                let v = inp.box_volume.ok_or_else(|| {
                    Error::param(
                        "randoms",
                        "give randoms, or a periodic box for the analytic RR",
                    )
                })?;
                if est == Estimator::LandySzalay {
                    return Err(Error::param(
                        "estimator",
                        "Landy–Szalay needs randoms (use natural with the analytic RR of a periodic box)",
                    ));
                }
                let rr = (0..nb).map(|b| inp.dd.bins.shell_volume(b) / v).collect();
                (vec![0.0; nb], rr)
            }
        };
        let xi = xi_of(est, &dd, &dr, &rr);
        Ok((xi, dd, dr, rr))
    };
    let (xi, dd, dr, rr) = compute(None)?;
    let mut samples = Vec::new();
    let mut covariance = Vec::new();
    let sigma;
    let error_kind;
    if jk > 1 {
        if let Some((_, dr, rr)) = inp.randoms {
            if rr.nregions != jk || dr.is_some_and(|d| d.nregions != jk) {
                return Err(Error::param(
                    "jackknife",
                    "DD, DR and RR must be counted with the same regions",
                ));
            }
        }
        for k in 0..jk {
            samples.push(compute(Some(k))?.0);
        }
        covariance = jackknife_covariance(&samples);
        sigma = (0..nb)
            .map(|b| covariance[b * nb + b].max(0.0).sqrt())
            .collect();
        error_kind = "jackknife".to_string();
    } else {
        sigma = (0..nb)
            .map(|b| {
                let pairs = inp.dd.npairs[b] as f64 / if inp.dd.autocorr { 2.0 } else { 1.0 };
                if pairs > 0.0 {
                    (1.0 + xi[b]).abs() / pairs.sqrt()
                } else {
                    f64::NAN
                }
            })
            .collect();
        error_kind = "poisson".to_string();
    }
    Ok(Correlation {
        xi,
        dd,
        dr: if est == Estimator::LandySzalay {
            dr
        } else {
            Vec::new()
        },
        rr,
        sigma,
        covariance,
        samples,
        estimator: est,
        error_kind,
    })
}

/// The jackknife covariance `(K−1)/K Σ_k (x_k − x̄)(x_k − x̄)ᵀ` of K samples (row-major).
/// Components that are NaN in any sample give NaN entries.
pub fn jackknife_covariance(samples: &[Vec<f64>]) -> Vec<f64> {
    let k = samples.len();
    if k == 0 {
        return Vec::new();
    }
    let n = samples[0].len();
    let mean: Vec<f64> = (0..n)
        .map(|b| samples.iter().map(|s| s[b]).sum::<f64>() / k as f64)
        .collect();
    let f = (k as f64 - 1.0) / k as f64;
    let mut c = vec![0.0; n * n];
    for a in 0..n {
        for b in 0..n {
            c[a * n + b] = f * samples
                .iter()
                .map(|s| (s[a] - mean[a]) * (s[b] - mean[b]))
                .sum::<f64>();
        }
    }
    c
}
