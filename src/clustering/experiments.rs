//! The paper's correlation experiments, as functions of a configuration.
//!
//! * [`sdss_xi`] — the SDSS DR7 volume-limited sample's redshift-space ξ(s) with
//!   Landy–Szalay, its weights, randoms with the same footprint and N(z) (directions and
//!   redshifts shuffled from the data), jackknife errors over equal-count sky regions and a
//!   power-law fit.
//! * [`power_law_over_realisations`] — γ and r_G as mean ± scatter over independent
//!   realisations of a mock (the paper's thick-face galaxies: 12 seeds in a 96.24 Mpc box,
//!   σ = 0.8 Mpc, paper: γ = 2.04, r_G = 5.08 Mpc; the vertex catalogue; the 2dFGRS-like
//!   extended analysis over [40, 200] Mpc/h). The mock generator is a closure, so the
//!   catalogs branch's face sampler plugs in directly.

use super::analysis::{correlate, Analysis, XiResult};
use super::bins::Bins;
use super::estimators::Estimator;
use super::points::{Boundary, Points};
use super::randoms::{distance_euclid_mpc_h, random_shuffled, Sky, SkyRegions};
use crate::error::{Error, Result};
use std::path::Path;

/// Configuration of [`sdss_xi`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SdssConfig {
    /// Randoms per galaxy.
    pub random_factor: f64,
    /// Separation bins (Mpc/h).
    pub bins: Bins,
    /// Jackknife regions: declination bands × ra segments.
    pub jackknife: (usize, usize),
    /// Power-law fit range (Mpc/h).
    pub fit: (f64, f64),
    /// RNG seed of the randoms.
    pub seed: u64,
}

impl SdssConfig {
    /// The default configuration: 3 randoms per galaxy, 10 log bins 0.5 … 50 Mpc/h,
    /// 5 × 5 jackknife regions, fit over [2, 20] Mpc/h.
    ///
    /// # Errors
    /// None in practice (the bins are valid); kept fallible because [`Bins::log`] is.
    pub fn standard() -> Result<SdssConfig> {
        Ok(SdssConfig {
            random_factor: 3.0,
            bins: Bins::log(0.5, 50.0, 10)?,
            jackknife: (5, 5),
            fit: (2.0, 20.0),
            seed: crate::config::DEFAULT_RNG_SEED,
        })
    }
}

/// The SDSS result.
#[derive(Clone, Debug)]
pub struct SdssXi {
    /// Galaxies used.
    pub n_data: usize,
    /// Randoms used.
    pub n_randoms: usize,
    /// Counts, ξ(s), errors and fit.
    pub result: XiResult,
}

/// Reads the sample's `ra`, `dec`, `z`, `weight` columns (FITS or any table the io layer reads)
/// as sky coordinates with the paper's Euclidean distances D = c z / H0 (Mpc/h).
///
/// # Errors
/// [`Error::Io`], [`Error::Format`], [`Error::MissingColumn`] from the reader;
/// [`Error::InvalidParameter`] for an empty table or negative weights.
pub fn read_sky_catalog(path: &Path, weight: Option<&str>) -> Result<(Sky, Option<Vec<f64>>)> {
    let t = crate::io::table::read_table(path, &crate::io::table::ReadOptions::default())?;
    let ra = t.f64_column("ra")?;
    let dec = t.f64_column("dec")?;
    let z = t.f64_column("z")?;
    if ra.is_empty() {
        return Err(Error::param(
            "catalog",
            format!("{} is empty", path.display()),
        ));
    }
    let w = weight.map(|c| t.f64_column(c)).transpose()?;
    let sky = Sky {
        ra,
        dec,
        dist: z.iter().map(|&z| distance_euclid_mpc_h(z)).collect(),
    };
    Ok((sky, w))
}

/// The SDSS DR7 volume-limited ξ(s) (Landy–Szalay, weights, shuffled randoms, sky jackknife,
/// power-law fit).
///
/// # Errors
/// As [`read_sky_catalog`] and [`correlate`].
pub fn sdss_xi(path: &Path, cfg: &SdssConfig) -> Result<SdssXi> {
    let (sky, w) = read_sky_catalog(path, Some("weight"))?;
    let n = ((sky.len() as f64) * cfg.random_factor).round() as usize;
    let (rsky, rw) = random_shuffled(&sky, w.as_deref(), n, cfg.seed)?;
    let regions = SkyRegions::new(&rsky, cfg.jackknife.0, cfg.jackknife.1, ra_origin(&rsky))?;
    let data = sky.to_points(w)?.with_regions(regions.labels(&sky))?;
    let rand = rsky.to_points(rw)?.with_regions(regions.labels(&rsky))?;
    let analysis = Analysis {
        bins: cfg.bins.clone(),
        estimator: Estimator::LandySzalay,
        boundary: Boundary::Open,
        jackknife: regions.len(),
        fit: Some(cfg.fit),
        refine: super::PAIRCOUNT_REFINE,
    };
    let result = correlate(&data, None, Some(&rand), &analysis)?;
    Ok(SdssXi {
        n_data: data.len(),
        n_randoms: rand.len(),
        result,
    })
}

/// An ra origin in the middle of the largest gap of a catalogue's ra values.
pub fn ra_origin(s: &Sky) -> f64 {
    let mut ra: Vec<f64> = s.ra.iter().map(|a| a.rem_euclid(360.0)).collect();
    ra.sort_by(f64::total_cmp);
    if ra.is_empty() {
        return 0.0;
    }
    let mut best = (ra[0] + 360.0 - ra[ra.len() - 1], ra[ra.len() - 1]);
    for w in ra.windows(2) {
        if w[1] - w[0] > best.0 {
            best = (w[1] - w[0], w[0]);
        }
    }
    (best.1 + 0.5 * best.0).rem_euclid(360.0)
}

/// γ and r_G over realisations: mean, sample standard deviation and the individual fits.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RealisationStats {
    /// Mean γ.
    pub gamma_mean: f64,
    /// Scatter (sample standard deviation) of γ.
    pub gamma_sd: f64,
    /// Mean r_G.
    pub r0_mean: f64,
    /// Scatter of r_G.
    pub r0_sd: f64,
    /// (seed, γ, r_G) of each successful fit.
    pub fits: Vec<(u64, f64, f64)>,
    /// Seeds whose fit failed, with the reason.
    pub failed: Vec<(u64, String)>,
}

/// Runs `analysis` (which must carry a fit range) on `make(seed)` for every seed and collects
/// γ and r_G. For a periodic mock without randoms the analytic RR is used.
///
/// # Errors
/// Whatever `make` or the pair counts return; [`Error::InvalidParameter`] without a fit range
/// or when no realisation could be fitted.
pub fn power_law_over_realisations<F>(
    make: F,
    seeds: &[u64],
    analysis: &Analysis,
) -> Result<RealisationStats>
where
    F: Fn(u64) -> Result<(Points, Option<Points>)>,
{
    if analysis.fit.is_none() {
        return Err(Error::param("fit", "the analysis needs a fit range"));
    }
    let mut fits = Vec::new();
    let mut failed = Vec::new();
    for &s in seeds {
        let (data, randoms) = make(s)?;
        let r = correlate(&data, None, randoms.as_ref(), analysis)?;
        match r.fit {
            Some(Ok(f)) => fits.push((s, f.gamma, f.r0)),
            Some(Err(e)) => failed.push((s, e)),
            None => failed.push((s, "no fit".into())),
        }
    }
    if fits.is_empty() {
        return Err(Error::param("fit", "no realisation could be fitted"));
    }
    let stat = |k: usize| -> (f64, f64) {
        let v: Vec<f64> = fits
            .iter()
            .map(|f| if k == 0 { f.1 } else { f.2 })
            .collect();
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let var = if v.len() > 1 {
            v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len() - 1) as f64
        } else {
            f64::NAN
        };
        (m, var.sqrt())
    };
    let (gm, gs) = stat(0);
    let (rm, rs) = stat(1);
    Ok(RealisationStats {
        gamma_mean: gm,
        gamma_sd: gs,
        r0_mean: rm,
        r0_sd: rs,
        fits,
        failed,
    })
}
