//! Histograms with the paper's conventions: `bins` equal-width bins spanning the sample's
//! [min, max] (the last bin closed), frequencies compared with the theoretical counts
//! T_i = n·[DF(x_{i+1}) − DF(x_i)] (or, as an option, n·Δx·f(x_mid)).

use crate::analytic::Distribution1D;
use crate::{Error, Result};
use serde::Serialize;

/// How the theoretical frequency T_i of a bin is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ExpectedRule {
    /// T_i = n·(DF(hi) − DF(lo)) (exact probability of the bin; default).
    #[default]
    Integral,
    /// T_i = n·Δx·f(center) (the midpoint rule).
    Midpoint,
}

/// A histogram of a sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Histogram {
    /// Bin edges (bins + 1 values, increasing).
    pub edges: Vec<f64>,
    /// Counts per bin.
    pub counts: Vec<u64>,
    /// Sample size n (values outside the edges are not counted but n includes them).
    pub n: usize,
}

impl Histogram {
    /// `bins` equal bins over the sample's [min, max] (the paper's convention).
    pub fn from_sample(x: &[f64], bins: usize) -> Result<Self> {
        check(x, bins)?;
        let lo = x.iter().fold(f64::INFINITY, |a, &b| a.min(b));
        let hi = x.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b));
        let hi = if hi > lo { hi } else { lo + 1.0 };
        Histogram::with_range(x, bins, lo, hi)
    }

    /// `bins` equal bins over [lo, hi]; values outside are ignored (but counted in n).
    pub fn with_range(x: &[f64], bins: usize, lo: f64, hi: f64) -> Result<Self> {
        check(x, bins)?;
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return Err(Error::param(
                "range",
                format!("invalid histogram range [{lo}, {hi}]"),
            ));
        }
        let w = (hi - lo) / bins as f64;
        let edges: Vec<f64> = (0..=bins)
            .map(|i| if i == bins { hi } else { lo + w * i as f64 })
            .collect();
        let mut counts = vec![0u64; bins];
        for &v in x {
            if v < lo || v > hi {
                continue;
            }
            let mut i = ((v - lo) / w) as usize;
            if i >= bins {
                i = bins - 1;
            }
            // Guard rounding at the edges.
            while i > 0 && v < edges[i] {
                i -= 1;
            }
            while i + 1 < bins && v >= edges[i + 1] {
                i += 1;
            }
            counts[i] += 1;
        }
        Ok(Histogram {
            edges,
            counts,
            n: x.len(),
        })
    }

    /// Number of bins.
    pub fn bins(&self) -> usize {
        self.counts.len()
    }

    /// Bin centers.
    pub fn centers(&self) -> Vec<f64> {
        self.edges.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect()
    }

    /// Bin widths.
    pub fn widths(&self) -> Vec<f64> {
        self.edges.windows(2).map(|w| w[1] - w[0]).collect()
    }

    /// Frequency densities count/(n Δx), comparable with a PDF.
    pub fn densities(&self) -> Vec<f64> {
        let n = self.n as f64;
        self.counts
            .iter()
            .zip(self.widths())
            .map(|(&c, w)| c as f64 / (n * w))
            .collect()
    }

    /// Observed counts as f64.
    pub fn observed(&self) -> Vec<f64> {
        self.counts.iter().map(|&c| c as f64).collect()
    }

    /// Theoretical counts T_i of a distribution.
    pub fn expected<D: Distribution1D + ?Sized>(&self, d: &D, rule: ExpectedRule) -> Vec<f64> {
        let n = self.n as f64;
        match rule {
            ExpectedRule::Integral => self
                .edges
                .windows(2)
                .map(|w| n * bin_probability(d, w[0], w[1]))
                .collect(),
            ExpectedRule::Midpoint => self
                .edges
                .windows(2)
                .map(|w| n * (w[1] - w[0]) * d.pdf(0.5 * (w[0] + w[1])))
                .collect(),
        }
    }
}

/// P(lo < X ≤ hi), from the DF below the median and from the SF above (no cancellation).
pub fn bin_probability<D: Distribution1D + ?Sized>(d: &D, lo: f64, hi: f64) -> f64 {
    let c_lo = d.cdf(lo);
    if c_lo < 0.5 {
        (d.cdf(hi) - c_lo).max(0.0)
    } else {
        (d.sf(lo) - d.sf(hi)).max(0.0)
    }
}

fn check(x: &[f64], bins: usize) -> Result<()> {
    if x.is_empty() {
        return Err(Error::param("data", "the sample is empty"));
    }
    if bins == 0 {
        return Err(Error::param("bins", "must be ≥ 1"));
    }
    if let Some(v) = x.iter().find(|v| !v.is_finite()) {
        return Err(Error::param("data", format!("the sample contains {v}")));
    }
    Ok(())
}
