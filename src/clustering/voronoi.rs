//! ξ(r) of mock galaxies on the exact Poisson–Voronoi structure: the paper's thick-face
//! experiment (12 seeds in a 96.24 Mpc box, σ = 0.8 Mpc; paper: γ = 2.04, r_G = 5.08 Mpc) and
//! its companions on thin faces, edges and vertices, as mean ± scatter over realisations; and the
//! pair correlation of the vertices of a large tessellation (the damped oscillation of Okabe et
//! al., Fig. 5.4.11).
//!
//! Every realisation is one Poisson seed set in a **periodic** cube (so that RR is analytic and
//! no guard is needed; the paper used walls with an amplify guard) and one galaxy sample from
//! [`crate::catalogs::sample`], wrapped into the box. Jackknife regions are `k³` sub-cubes.

use super::analysis::{Analysis, XiResult};
use super::bins::Bins;
use super::estimators::Estimator;
use super::experiments::{power_law_over_realisations_with, RealisationStats};
use super::fit::fit_power_law;
use super::points::{Boundary, Points};
use super::randoms::box_regions;
use crate::catalogs::sample::{sample_galaxies, Amount, Galaxy, SampleParams, Structure};
use crate::cells::{Domain, Tessellation};
use crate::error::Result;
use crate::seeds::SeedSet;
use serde::{Deserialize, Serialize};

/// Configuration of the structure experiments ([`structure_xi`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StructureXiConfig {
    /// Poisson seeds per realisation (the paper: 12).
    pub seeds: usize,
    /// Side of the periodic box (Mpc; the paper: 96.24).
    pub side: f64,
    /// Galaxies per realisation (the paper does not print its n*).
    pub galaxies: u64,
    /// Gaussian thickness σ of the thick faces (Mpc; the paper: 0.8).
    pub sigma: f64,
    /// Independent realisations.
    pub realisations: usize,
    /// Smallest and largest separation and number of log bins (Mpc).
    pub bins: (f64, f64, usize),
    /// Power-law fit range (Mpc).
    pub fit: (f64, f64),
    /// A second fit range (Mpc), refitted on the same counts: by default [5, 16], from where
    /// ξ ≈ 1 to the upper end of the paper's local analysis.
    pub fit_outer: (f64, f64),
    /// Jackknife sub-cubes per axis (k³ regions).
    pub jackknife_per_axis: usize,
    /// RNG seed of the first realisation (then +1, +2, …).
    pub seed: u64,
}

impl Default for StructureXiConfig {
    fn default() -> Self {
        StructureXiConfig {
            seeds: crate::config::CLUSTERING_PAPER_SEEDS,
            side: crate::config::CLUSTERING_PAPER_SIDE_MPC,
            galaxies: 20_000,
            sigma: crate::config::CLUSTERING_PAPER_SIGMA_MPC,
            realisations: 20,
            bins: (0.5, 20.0, 12),
            fit: (1.0, 16.0),
            fit_outer: (5.0, 16.0),
            jackknife_per_axis: 3,
            seed: crate::config::DEFAULT_RNG_SEED,
        }
    }
}

/// One structure's result over the realisations.
#[derive(Clone, Debug, Serialize)]
pub struct StructureXi {
    /// What the galaxies were placed on, e.g. "thick faces (σ = 0.8)".
    pub label: String,
    /// γ and r_G statistics and the individual fits.
    pub stats: RealisationStats,
    /// The same over the second fit range ([`StructureXiConfig::fit_outer`]): mean and sd
    /// of γ, mean and sd of r_G, fits made.
    pub outer: FitSummary,
    /// Bin separations (mean ravg over the realisations).
    pub r: Vec<f64>,
    /// Mean ξ over the realisations.
    pub xi_mean: Vec<f64>,
    /// Scatter (sample sd) of ξ over the realisations.
    pub xi_sd: Vec<f64>,
}

/// A realisation's tessellation: `seeds` Poisson seeds in the periodic cube `[0, side]³`.
///
/// # Errors
/// From the seed generator and the engine.
pub fn periodic_tessellation(seeds: usize, side: f64, seed: u64) -> Result<Tessellation> {
    let d = Domain::periodic([0.0; 3], [side; 3]);
    Tessellation::new(SeedSet::poisson(seeds, &d.bounds, seed)?, d)
}

/// Galaxy positions wrapped into the periodic cube `[0, side)³`.
///
/// # Errors
/// [`crate::error::Error::InvalidParameter`] for an empty sample.
pub fn wrapped_points(g: &[Galaxy], side: f64) -> Result<Points> {
    let wrap = |v: f64| {
        let w = v.rem_euclid(side);
        if w >= side {
            0.0
        } else {
            w
        }
    };
    Points::new(
        g.iter().map(|g| wrap(g.pos[0])).collect(),
        g.iter().map(|g| wrap(g.pos[1])).collect(),
        g.iter().map(|g| wrap(g.pos[2])).collect(),
        None,
    )
}

/// The analysis of [`structure_xi`]: natural estimator with the analytic RR of the periodic
/// box, k³ jackknife, the configured fit.
///
/// # Errors
/// Bad bins.
pub fn structure_analysis(cfg: &StructureXiConfig) -> Result<Analysis> {
    Ok(Analysis {
        bins: Bins::log(cfg.bins.0, cfg.bins.1, cfg.bins.2)?,
        estimator: Estimator::Natural,
        boundary: Boundary::periodic_cube(cfg.side),
        jackknife: cfg.jackknife_per_axis.pow(3),
        fit: Some(cfg.fit),
        refine: crate::config::PAIRCOUNT_REFINE,
    })
}

/// Galaxies of one realisation as a catalogue with jackknife labels.
///
/// # Errors
/// From the engine and the sampler.
pub fn structure_points(
    cfg: &StructureXiConfig,
    on: Structure,
    thick: f64,
    seed: u64,
) -> Result<Points> {
    let t = periodic_tessellation(cfg.seeds, cfg.side, seed)?;
    let g = sample_galaxies(
        &t,
        &SampleParams {
            on,
            amount: Amount::Total(cfg.galaxies),
            thick,
            walls: false,
            seed: seed ^ 0x005e_ed0f_6a1a,
            ..SampleParams::default()
        },
    )?;
    let p = wrapped_points(&g, cfg.side)?;
    let k = cfg.jackknife_per_axis;
    let labels = box_regions(&p, [0.0; 3], [cfg.side; 3], [k, k, k]);
    p.with_regions(labels)
}

/// ξ(r), γ and r_G of galaxies on `on` (thickness `thick`) over `cfg.realisations`
/// realisations (seeds `cfg.seed`, `cfg.seed + 1`, …).
///
/// # Errors
/// From the engine, the sampler and the pair counts; no realisation fitted.
pub fn structure_xi(
    cfg: &StructureXiConfig,
    on: Structure,
    thick: f64,
    label: &str,
) -> Result<StructureXi> {
    let analysis = structure_analysis(cfg)?;
    let seeds: Vec<u64> = (0..cfg.realisations as u64).map(|k| cfg.seed + k).collect();
    let (stats, results) = power_law_over_realisations_with(
        |s| Ok((structure_points(cfg, on, thick, s)?, None)),
        &seeds,
        &analysis,
    )?;
    let (r, xi_mean, xi_sd) = mean_curve(&results);
    Ok(StructureXi {
        label: label.to_string(),
        stats,
        outer: refit(&results, cfg.fit_outer),
        r,
        xi_mean,
        xi_sd,
    })
}

/// Mean and scatter of γ and r_G over several fits.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FitSummary {
    /// Mean γ.
    pub gamma_mean: f64,
    /// Sample sd of γ (NaN for one fit).
    pub gamma_sd: f64,
    /// Mean r_G.
    pub r0_mean: f64,
    /// Sample sd of r_G.
    pub r0_sd: f64,
    /// Fits made.
    pub fitted: usize,
}

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let sd = if v.len() > 1 {
        (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        f64::NAN
    };
    (m, sd)
}

/// Summary of a list of (γ, r_G) fits.
pub fn summarise_fits(fits: &[(f64, f64)]) -> FitSummary {
    let g: Vec<f64> = fits.iter().map(|f| f.0).collect();
    let r: Vec<f64> = fits.iter().map(|f| f.1).collect();
    let (gm, gs) = mean_sd(&g);
    let (rm, rs) = mean_sd(&r);
    FitSummary {
        gamma_mean: gm,
        gamma_sd: gs,
        r0_mean: rm,
        r0_sd: rs,
        fitted: fits.len(),
    }
}

/// Refits every result over `range` (same ξ, errors and jackknife covariance).
pub fn refit(results: &[XiResult], range: (f64, f64)) -> FitSummary {
    let fits: Vec<(f64, f64)> = results
        .iter()
        .filter_map(|x| {
            fit_power_law(
                &x.r,
                &x.xi.xi,
                &x.xi.sigma,
                &x.xi.covariance,
                x.xi.samples.len(),
                range.0,
                range.1,
            )
            .ok()
            .map(|f| (f.gamma, f.r0))
        })
        .collect();
    summarise_fits(&fits)
}

/// Mean separation, mean ξ and its scatter bin by bin over several results.
pub fn mean_curve(results: &[XiResult]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let nb = results.first().map_or(0, |r| r.xi.xi.len());
    let n = results.len() as f64;
    let mut r = vec![0.0; nb];
    let mut m = vec![0.0; nb];
    let mut sd = vec![f64::NAN; nb];
    for b in 0..nb {
        r[b] = results.iter().map(|x| x.r[b]).sum::<f64>() / n;
        m[b] = results.iter().map(|x| x.xi.xi[b]).sum::<f64>() / n;
        if results.len() > 1 {
            let v = results
                .iter()
                .map(|x| (x.xi.xi[b] - m[b]).powi(2))
                .sum::<f64>()
                / (n - 1.0);
            sd[b] = v.sqrt();
        }
    }
    (r, m, sd)
}

/// r (bin ravg), ξ, Poisson σ per bin, and the number of points.
pub type PairCorrelation = (Vec<f64>, Vec<f64>, Vec<f64>, usize);

/// The pair correlation ξ(r) of the vertices of one Poisson–Voronoi tessellation of `seeds`
/// seeds at unit density (periodic cube of side `seeds^(1/3)`, so r is in units of the mean
/// seed spacing λ^{−1/3}), on `nbins` linear bins from half a bin width to `rmax`; each vertex
/// counted once. Returns (r, ξ, Poisson σ, number of vertices).
///
/// # Errors
/// From the engine, the sampler and the pair counts.
pub fn vertex_pair_correlation(
    seeds: usize,
    rmax: f64,
    nbins: usize,
    seed: u64,
) -> Result<PairCorrelation> {
    let side = (seeds as f64).cbrt();
    let t = periodic_tessellation(seeds, side, seed)?;
    // Poisson(20) galaxies per vertex (P(no galaxy) = 2e-9), then one per vertex: the
    // vertices themselves.
    let mut g = sample_galaxies(
        &t,
        &SampleParams {
            on: Structure::Vertices,
            amount: Amount::Density(20.0),
            thick: 0.0,
            walls: false,
            seed,
            ..SampleParams::default()
        },
    )?;
    g.sort_by_key(|g| g.key);
    g.dedup_by_key(|g| g.key);
    let p = wrapped_points(&g, side)?;
    let a = Analysis {
        bins: Bins::linear(rmax / nbins as f64 * 0.5, rmax, nbins)?,
        estimator: Estimator::Natural,
        boundary: Boundary::periodic_cube(side),
        jackknife: 1,
        fit: None,
        refine: crate::config::PAIRCOUNT_REFINE,
    };
    let res = super::analysis::correlate(&p, None, None, &a)?;
    Ok((
        res.r.clone(),
        res.xi.xi.clone(),
        res.xi.sigma.clone(),
        p.len(),
    ))
}

/// One pixel resolution of the lattice-against-exact comparison ([`lattice_vs_exact_xi`]).
#[derive(Clone, Debug, Serialize)]
pub struct LatticeXiRow {
    /// Lattice points per axis (voxel centres, δ = side/pixels).
    pub pixels: usize,
    /// δ (Mpc).
    pub delta: f64,
    /// Mean number of face pixels per realisation (all of them, before the subsample).
    pub face_pixels: f64,
    /// Fits of the face-pixel galaxies over the main range.
    pub lattice: FitSummary,
    /// Fits of the exact thin-face galaxies (same seeds, same number) over the main range.
    pub exact: FitSummary,
    /// The same two over the second range ([`StructureXiConfig::fit_outer`]).
    pub lattice_outer: FitSummary,
    /// Exact, second range.
    pub exact_outer: FitSummary,
    /// Bin separations (Mpc).
    pub r: Vec<f64>,
    /// Mean ξ of the face-pixel galaxies.
    pub xi_lattice: Vec<f64>,
    /// Mean ξ of the exact-face galaxies.
    pub xi_exact: Vec<f64>,
    /// Mean over realisations of ξ_lattice/ξ_exact − 1 per bin (same seeds: paired).
    pub rel_diff: Vec<f64>,
    /// Its scatter over realisations.
    pub rel_diff_sd: Vec<f64>,
}

/// ξ of galaxies placed by the paper's lattice method (face pixels: lattice points with a
/// differently labelled 6-neighbour, on a `pixels³` voxel-centre lattice over the periodic box)
/// against galaxies on the exact faces, on the same seeds, for each value of `pixels`. Each
/// realisation draws `cfg.galaxies` of its face pixels (a deterministic hash subsample, as the
/// paper picks galaxies among its face pixels) and as many uniform points on the exact faces.
///
/// The lattice scan does not wrap its neighbourhood across the periodic seam, so a face lying
/// within δ/2 of the seam and nearly parallel to it is not marked there (a small loss).
///
/// # Errors
/// From the engine, the lattice, the sampler and the pair counts.
pub fn lattice_vs_exact_xi(cfg: &StructureXiConfig, pixels: &[usize]) -> Result<Vec<LatticeXiRow>> {
    use crate::lattice::faces::scan_volume;
    use crate::lattice::{Labeller, LatticeSpec, Neighbourhood, PixelGrid};
    let analysis = structure_analysis(cfg)?;
    let k = cfg.jackknife_per_axis;
    let mut rows = Vec::new();
    for &px in pixels {
        let mut lat_res = Vec::new();
        let mut ex_res = Vec::new();
        let mut nface = 0.0;
        let mut delta = 0.0;
        for q in 0..cfg.realisations as u64 {
            let s = cfg.seed + q;
            let t = periodic_tessellation(cfg.seeds, cfg.side, s)?;
            let l = Labeller::from_tessellation(&t)?;
            let spec = LatticeSpec::new(t.domain().bounds, px, PixelGrid::Centres)?;
            delta = spec.min_delta();
            let mut pos: Vec<(u64, [f64; 3])> = Vec::new();
            let mut sink = |f: &crate::lattice::cut::FacePixel, _d: Option<f64>| -> Result<()> {
                let key = (f.index[0] as u64) << 42 | (f.index[1] as u64) << 21 | f.index[2] as u64;
                pos.push((splitmix(key ^ s.wrapping_mul(0x9E37_79B9_7F4A_7C15)), f.pos));
                Ok(())
            };
            scan_volume(&t, &l, &spec, Neighbourhood::Six, false, Some(&mut sink))?;
            nface += pos.len() as f64;
            pos.sort_unstable_by_key(|p| p.0);
            pos.truncate(cfg.galaxies as usize);
            let p = Points::new(
                pos.iter().map(|p| p.1[0]).collect(),
                pos.iter().map(|p| p.1[1]).collect(),
                pos.iter().map(|p| p.1[2]).collect(),
                None,
            )?;
            let labels = box_regions(&p, [0.0; 3], [cfg.side; 3], [k, k, k]);
            let p = p.with_regions(labels)?;
            let mut ecfg = cfg.clone();
            ecfg.galaxies = p.len() as u64;
            let e = structure_points(&ecfg, Structure::Faces, 0.0, s)?;
            lat_res.push(super::analysis::correlate(&p, None, None, &analysis)?);
            ex_res.push(super::analysis::correlate(&e, None, None, &analysis)?);
        }
        let n = cfg.realisations as f64;
        let fits = |rs: &[XiResult]| -> FitSummary {
            let f: Vec<(f64, f64)> = rs
                .iter()
                .filter_map(|x| x.fit.as_ref().and_then(|f| f.as_ref().ok()))
                .map(|f| (f.gamma, f.r0))
                .collect();
            summarise_fits(&f)
        };
        let (r, xl, _) = mean_curve(&lat_res);
        let (_, xe, _) = mean_curve(&ex_res);
        let nb = r.len();
        let mut rd = vec![0.0; nb];
        let mut rds = vec![f64::NAN; nb];
        for b in 0..nb {
            let v: Vec<f64> = lat_res
                .iter()
                .zip(&ex_res)
                .map(|(a, e)| a.xi.xi[b] / e.xi.xi[b] - 1.0)
                .collect();
            let (m, sd) = mean_sd(&v);
            rd[b] = m;
            rds[b] = sd;
        }
        rows.push(LatticeXiRow {
            pixels: px,
            delta,
            face_pixels: nface / n,
            lattice: fits(&lat_res),
            exact: fits(&ex_res),
            lattice_outer: refit(&lat_res, cfg.fit_outer),
            exact_outer: refit(&ex_res, cfg.fit_outer),
            r,
            xi_lattice: xl,
            xi_exact: xe,
            rel_diff: rd,
            rel_diff_sd: rds,
        });
    }
    Ok(rows)
}

/// SplitMix64 finaliser (a deterministic hash for subsampling).
fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
