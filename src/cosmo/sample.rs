//! The redshift distribution of a real catalog beside the models: histogram of z, the N(z) of
//! a flux-limited survey (photometric maximum) and the z² law of a volume-limited one.
//!
//! A volume-limited sample keeps every galaxy brighter than a fixed absolute magnitude out to
//! its z_max, so its N(z) grows like the volume of the shells (∝ z² dz in the Euclidean
//! regime) up to z_max, with no photometric maximum; a flux-limited sample has the maximum of
//! [`crate::cosmo::nz`]. Comparing a volume-limited sample with the flux-limited model is
//! therefore qualitative only.

use super::counts::count_in_flux_interval;
use super::lf::{LfShape, LuminosityFunction};
use super::photometry::{flux_from_apparent, Cosmology};
use crate::error::{Error, Result};
use serde::Serialize;

/// Schechter LF of the SDSS main sample in the ^{0.1}r band (Blanton et al. 2003, ApJ 592,
/// 819): M* − 5 log10 h = −20.44, α = −1.05, Φ* = 1.49e-2 h³ Mpc⁻³, with M_sun(^{0.1}r) = 4.76.
/// Not a parameter set of the paper; used for the qualitative SDSS figure.
pub fn schechter_sdss_r_blanton2003() -> LuminosityFunction {
    LuminosityFunction {
        shape: LfShape::Schechter { alpha: -1.05 },
        mstar: -20.44,
        norm: 1.49e-2,
        msun: 4.76,
    }
}

/// Apparent magnitude limit of the SDSS main galaxy sample (r, Petrosian; mag).
pub const SDSS_MAIN_R_LIMIT: f64 = 17.77;

/// Counts of `z` in `bins` equal bins on [z_lo, z_hi] (upper edge inclusive); values outside
/// are ignored. Returns (bin edges, counts).
///
/// # Errors
/// [`Error::InvalidParameter`] if bins = 0 or z_lo ≥ z_hi.
///
/// # Examples
/// ```
/// let (e, c) = vorocosm::cosmo::sample::histogram_z(&[0.01, 0.02, 0.1], 2, 0.0, 0.1).unwrap();
/// assert_eq!(c, vec![2, 1]);
/// assert_eq!(e.len(), 3);
/// ```
pub fn histogram_z(z: &[f64], bins: usize, z_lo: f64, z_hi: f64) -> Result<(Vec<f64>, Vec<u64>)> {
    if bins == 0 || z_lo.is_nan() || z_hi.is_nan() || z_lo >= z_hi {
        return Err(Error::param(
            "bins",
            format!("need bins > 0 and z_lo < z_hi, got {bins}, [{z_lo}, {z_hi}]"),
        ));
    }
    let w = (z_hi - z_lo) / bins as f64;
    let edges: Vec<f64> = (0..=bins).map(|i| z_lo + w * i as f64).collect();
    let mut counts = vec![0u64; bins];
    for &x in z {
        if x.is_finite() && x >= z_lo && x <= z_hi {
            let i = (((x - z_lo) / w) as usize).min(bins - 1);
            counts[i] += 1;
        }
    }
    Ok((edges, counts))
}

/// Expected counts per bin of a homogeneous volume-limited sample (Euclidean shells,
/// ∝ z_{i+1}³ − z_i³), scaled to `total` galaxies.
pub fn volume_limited_model(edges: &[f64], total: f64) -> Vec<f64> {
    let w: Vec<f64> = edges
        .windows(2)
        .map(|e| e[1].powi(3) - e[0].powi(3))
        .collect();
    let s: f64 = w.iter().sum();
    w.iter().map(|x| total * x / s).collect()
}

/// Expected counts per bin of a flux-limited sample m_bright ≤ m ≤ m_faint with luminosity
/// function `lf` (∫ N(z) dz over each bin), scaled to `total` galaxies.
///
/// # Errors
/// As [`count_in_flux_interval`].
pub fn flux_limited_model(
    lf: &LuminosityFunction,
    m_bright: f64,
    m_faint: f64,
    edges: &[f64],
    total: f64,
    cosmo: &Cosmology,
) -> Result<Vec<f64>> {
    let f_min = flux_from_apparent(m_faint, lf.msun);
    let f_max = flux_from_apparent(m_bright, lf.msun);
    let w = edges
        .windows(2)
        .map(|e| count_in_flux_interval(lf, f_min, f_max, e[0], e[1], cosmo))
        .collect::<Result<Vec<_>>>()?;
    let s: f64 = w.iter().sum();
    if s.is_nan() || s <= 0.0 {
        return Err(Error::Numerical(
            "the flux-limited model predicts no galaxies".into(),
        ));
    }
    Ok(w.iter().map(|x| total * x / s).collect())
}

/// Summary of a redshift sample beside its models (what `vorocosm lf sample-nz` prints).
#[derive(Debug, Clone, Serialize)]
pub struct SampleNz {
    /// Number of redshifts read.
    pub n: usize,
    /// Smallest and largest z.
    pub z_min: f64,
    /// Largest z.
    pub z_max: f64,
    /// Mean z.
    pub z_mean: f64,
    /// Bin edges.
    pub edges: Vec<f64>,
    /// Counts per bin.
    pub counts: Vec<u64>,
    /// Volume-limited (z²) model, same total.
    pub volume_model: Vec<f64>,
    /// Flux-limited model, same total.
    pub flux_model: Vec<f64>,
    /// Centre of the fullest bin of the data.
    pub z_peak_data: f64,
    /// Centre of the fullest bin of the flux-limited model.
    pub z_peak_flux_model: f64,
}

/// Histogram of `z` on [0, max z] in `bins` bins, with the volume-limited model and the
/// flux-limited model of `lf` for m_bright ≤ m ≤ m_faint.
///
/// # Errors
/// [`Error::InvalidParameter`] for an empty sample; errors of the models propagate.
pub fn compare_sample_nz(
    z: &[f64],
    bins: usize,
    lf: &LuminosityFunction,
    m_bright: f64,
    m_faint: f64,
    cosmo: &Cosmology,
) -> Result<SampleNz> {
    let good: Vec<f64> = z
        .iter()
        .copied()
        .filter(|x| x.is_finite() && *x > 0.0)
        .collect();
    if good.is_empty() {
        return Err(Error::param(
            "z",
            "no positive finite redshift in the sample",
        ));
    }
    let z_min = good.iter().copied().fold(f64::INFINITY, f64::min);
    let z_max = good.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let z_mean = good.iter().sum::<f64>() / good.len() as f64;
    let (edges, counts) = histogram_z(&good, bins, 0.0, z_max)?;
    let total = counts.iter().sum::<u64>() as f64;
    let volume_model = volume_limited_model(&edges, total);
    let flux_model = flux_limited_model(lf, m_bright, m_faint, &edges, total, cosmo)?;
    let centre = |i: usize| 0.5 * (edges[i] + edges[i + 1]);
    let argmax_u = (0..counts.len()).max_by_key(|&i| counts[i]).unwrap_or(0);
    let argmax_f = (0..flux_model.len())
        .max_by(|&a, &b| flux_model[a].total_cmp(&flux_model[b]))
        .unwrap_or(0);
    Ok(SampleNz {
        n: good.len(),
        z_min,
        z_max,
        z_mean,
        z_peak_data: centre(argmax_u),
        z_peak_flux_model: centre(argmax_f),
        edges,
        counts,
        volume_model,
        flux_model,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_points_in_a_ball_follow_the_volume_model() {
        // Radii of points uniform in a ball: r = R u^{1/3} for u uniform (deterministic grid).
        let n = 30_000;
        let z: Vec<f64> = (0..n)
            .map(|i| 0.1 * ((i as f64 + 0.5) / n as f64).cbrt())
            .collect();
        let (e, c) = histogram_z(&z, 10, 0.0, 0.1).unwrap();
        let m = volume_limited_model(&e, n as f64);
        for (a, b) in c.iter().zip(&m) {
            assert!((*a as f64 - b).abs() <= 1.0, "{a} {b}");
        }
    }
}
