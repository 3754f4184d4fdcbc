//! The correlation-function experiments of `vorocosm reproduce` (a small version of
//! `docs/clustering.md`): ξ(r), γ and r_G of galaxies on thin faces, Gaussian-thick faces
//! (the paper's σ = 0.8 Mpc, 12 seeds, 96.24 Mpc), edges and vertices over a few realisations,
//! the vertex pair correlation of a large tessellation, and the SDSS DR7 volume-limited ξ(s)
//! when the data file is present (said to be skipped when it is absent).

use crate::catalogs::sample::Structure;
use crate::clustering::experiments::{sdss_xi, SdssConfig};
use crate::clustering::voronoi::{
    lattice_vs_exact_xi, structure_xi, vertex_pair_correlation, LatticeXiRow, StructureXiConfig,
};
use crate::error::{Error, Result};
use crate::plot::xi::{plot_xi, PowerLawLine, XiSeries};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// Configuration of the correlation experiments.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ClusteringConfig {
    /// The structure experiments (thin/thick faces, edges, vertices of the paper's box).
    pub structures: StructureXiConfig,
    /// Seeds of the vertex pair-correlation run (unit density, periodic).
    pub vertex_seeds: usize,
    /// Largest separation of the vertex pair correlation (mean seed spacings).
    pub vertex_rmax: f64,
    /// Linear bins of the vertex pair correlation.
    pub vertex_bins: usize,
    /// Randoms per galaxy of the SDSS run.
    pub sdss_random_factor: f64,
    /// Pixel values of the lattice-method comparison (face pixels against exact faces, same
    /// seeds; empty: skipped).
    pub lattice_pixels: Vec<usize>,
}

impl Default for ClusteringConfig {
    fn default() -> Self {
        ClusteringConfig {
            structures: StructureXiConfig {
                realisations: 5,
                ..StructureXiConfig::default()
            },
            vertex_seeds: 20_000,
            vertex_rmax: 3.0,
            vertex_bins: 30,
            sdss_random_factor: 1.0,
            lattice_pixels: vec![60, 120],
        }
    }
}

impl ClusteringConfig {
    /// Checks every field (before anything is computed).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        let c = &self.structures;
        let bad = |name: &str, why: String| Err(Error::param(name, why));
        if !(c.seeds >= 2 && c.seeds <= 10_000_000) {
            return bad(
                "clustering.structures.seeds",
                format!("{} is outside 2 ..= 1e7", c.seeds),
            );
        }
        if !(c.side.is_finite() && c.side > 0.0) {
            return bad(
                "clustering.structures.side",
                format!("{} must be > 0", c.side),
            );
        }
        if !(c.galaxies >= 100 && c.galaxies <= 100_000_000) {
            return bad(
                "clustering.structures.galaxies",
                format!("{} is outside 100 ..= 1e8", c.galaxies),
            );
        }
        if !(c.sigma.is_finite() && c.sigma >= 0.0) {
            return bad(
                "clustering.structures.sigma",
                format!("{} must be ≥ 0", c.sigma),
            );
        }
        if !(1..=10_000).contains(&c.realisations) {
            return bad(
                "clustering.structures.realisations",
                format!("{} is outside 1 ..= 10000", c.realisations),
            );
        }
        crate::clustering::Bins::log(c.bins.0, c.bins.1, c.bins.2)?;
        if 2.0 * c.bins.1 > c.side {
            return bad(
                "clustering.structures.bins",
                format!("rmax {} exceeds half the box side {}", c.bins.1, c.side),
            );
        }
        if !(c.fit.0 > 0.0 && c.fit.0 < c.fit.1) {
            return bad(
                "clustering.structures.fit",
                format!("[{}, {}] is not a range", c.fit.0, c.fit.1),
            );
        }
        if !(2..=8).contains(&c.jackknife_per_axis) {
            return bad(
                "clustering.structures.jackknife_per_axis",
                format!("{} is outside 2 ..= 8", c.jackknife_per_axis),
            );
        }
        if !(100..=10_000_000).contains(&self.vertex_seeds) {
            return bad(
                "clustering.vertex_seeds",
                format!("{} is outside 100 ..= 1e7", self.vertex_seeds),
            );
        }
        if !(self.vertex_rmax > 0.0 && 2.0 * self.vertex_rmax <= (self.vertex_seeds as f64).cbrt())
        {
            return bad(
                "clustering.vertex_rmax",
                format!(
                    "{} must be in (0, half the box side {}]",
                    self.vertex_rmax,
                    0.5 * (self.vertex_seeds as f64).cbrt()
                ),
            );
        }
        if !(1..=1000).contains(&self.vertex_bins) {
            return bad(
                "clustering.vertex_bins",
                format!("{} is outside 1 ..= 1000", self.vertex_bins),
            );
        }
        if !(self.sdss_random_factor.is_finite()
            && self.sdss_random_factor >= 0.1
            && self.sdss_random_factor <= 100.0)
        {
            return bad(
                "clustering.sdss_random_factor",
                format!("{} is outside 0.1 ..= 100", self.sdss_random_factor),
            );
        }
        if let Some(&p) = self
            .lattice_pixels
            .iter()
            .find(|&&p| !(4..=2000).contains(&p))
        {
            return bad(
                "clustering.lattice_pixels",
                format!("{p} is outside 4 ..= 2000"),
            );
        }
        Ok(())
    }
}

/// One row of the structure table.
#[derive(Clone, Debug, Serialize)]
pub struct StructureRow {
    /// What the galaxies were placed on.
    pub structure: String,
    /// Mean and scatter of γ over the realisations.
    pub gamma: (f64, f64),
    /// Mean and scatter of r_G (Mpc).
    pub r_g: (f64, f64),
    /// Realisations fitted / run.
    pub fitted: (usize, usize),
    /// γ (mean, sd), r_G (mean, sd) over the second fit range.
    pub outer: ((f64, f64), (f64, f64)),
    /// Mean bin separations (Mpc).
    pub r: Vec<f64>,
    /// Mean ξ over the realisations.
    pub xi_mean: Vec<f64>,
    /// Scatter of ξ over the realisations.
    pub xi_sd: Vec<f64>,
}

/// The SDSS ξ(s) result.
#[derive(Clone, Debug, Serialize)]
pub struct SdssRow {
    /// Galaxies and randoms.
    pub n_data: usize,
    /// Randoms.
    pub n_randoms: usize,
    /// Bin separations (ravg of DD, Mpc/h).
    pub s: Vec<f64>,
    /// ξ(s) (Landy–Szalay).
    pub xi: Vec<f64>,
    /// Jackknife σ.
    pub sigma: Vec<f64>,
    /// The GLS fit (s0, γ, χ², dof) or why it failed.
    pub fit: std::result::Result<(f64, f64, f64, usize), String>,
    /// Seconds of DD, DR, RR.
    pub seconds: [f64; 3],
}

/// Everything the correlation experiments measured.
#[derive(Clone, Debug, Serialize)]
pub struct ClusteringOutcome {
    /// The configuration.
    pub config: ClusteringConfig,
    /// Thin faces, thick faces, edges, vertices.
    pub structures: Vec<StructureRow>,
    /// The paper's thick-face values (γ, r_G in Mpc).
    pub paper: (f64, f64),
    /// Vertex pair correlation: r (seed spacings), ξ, Poisson σ.
    pub vertex_xi: (Vec<f64>, Vec<f64>, Vec<f64>),
    /// Vertices of that run.
    pub vertex_count: usize,
    /// ξ of face-pixel galaxies against exact-face galaxies, per pixel value.
    pub lattice: Vec<LatticeXiRow>,
    /// The SDSS result, or why it was skipped.
    pub sdss: std::result::Result<SdssRow, String>,
    /// Seconds of the whole phase.
    pub seconds: f64,
    /// Files written (relative to the output folder).
    pub files: Vec<String>,
}

fn io_err(p: &Path, e: std::io::Error) -> Error {
    Error::Io {
        path: p.to_path_buf(),
        source: e,
    }
}

/// Runs the correlation experiments and writes `clustering/` (tables and figures).
///
/// # Errors
/// From the engine, the sampler, the pair counts and the writers; an SDSS file that exists
/// but cannot be read.
pub fn run_clustering(
    cfg: &ClusteringConfig,
    seed: u64,
    out_dir: &Path,
    sdss_path: Option<&Path>,
) -> Result<ClusteringOutcome> {
    let start = Instant::now();
    let dir = out_dir.join("clustering");
    std::fs::create_dir_all(&dir).map_err(|e| io_err(&dir, e))?;
    let mut sc = cfg.structures.clone();
    sc.seed = seed;
    let kinds = [
        (Structure::Faces, 0.0, "thin faces".to_string()),
        (
            Structure::Faces,
            sc.sigma,
            format!("thick faces (σ = {} Mpc)", sc.sigma),
        ),
        (Structure::Edges, 0.0, "edges".to_string()),
        (
            Structure::Vertices,
            sc.sigma,
            format!("vertices (σ = {} Mpc)", sc.sigma),
        ),
    ];
    let mut rows = Vec::new();
    for (on, thick, label) in kinds {
        let s = structure_xi(&sc, on, thick, &label)?;
        rows.push(StructureRow {
            structure: label,
            gamma: (s.stats.gamma_mean, s.stats.gamma_sd),
            r_g: (s.stats.r0_mean, s.stats.r0_sd),
            fitted: (s.stats.fits.len(), sc.realisations),
            outer: (
                (s.outer.gamma_mean, s.outer.gamma_sd),
                (s.outer.r0_mean, s.outer.r0_sd),
            ),
            r: s.r,
            xi_mean: s.xi_mean,
            xi_sd: s.xi_sd,
        });
    }
    let mut files = Vec::new();
    // Table of the mean curves.
    let mut csv = String::from("# ξ(r) of galaxies on Voronoi structures, mean and scatter over realisations (vorocosm reproduce)\nstructure,r_mpc,xi_mean,xi_sd\n");
    for r in &rows {
        for b in 0..r.r.len() {
            let _ = writeln!(
                csv,
                "\"{}\",{},{},{}",
                r.structure, r.r[b], r.xi_mean[b], r.xi_sd[b]
            );
        }
    }
    let p = dir.join("structures_xi.csv");
    std::fs::write(&p, csv).map_err(|e| io_err(&p, e))?;
    files.push("clustering/structures_xi.csv".into());
    let series: Vec<XiSeries> = rows
        .iter()
        .map(|r| XiSeries {
            label: format!(
                "{}: over [{}, {}] Mpc γ = {:.2} ± {:.2}, r_G = {:.2} ± {:.2} Mpc",
                r.structure,
                sc.fit_outer.0,
                sc.fit_outer.1,
                r.outer.0 .0,
                r.outer.0 .1,
                r.outer.1 .0,
                r.outer.1 .1
            ),
            r: r.r.clone(),
            xi: r.xi_mean.clone(),
            sigma: r.xi_sd.clone(),
        })
        .collect();
    let paper = (
        crate::config::CLUSTERING_PAPER_GAMMA,
        crate::config::CLUSTERING_PAPER_R_G_MPC,
    );
    let lines = [PowerLawLine {
        label: format!("paper, thick faces: γ = {}, r_G = {} Mpc", paper.0, paper.1),
        r0: paper.1,
        gamma: paper.0,
        range: sc.fit_outer,
    }];
    plot_xi(
        &dir.join("structures_xi.png"),
        &dir.join("structures_xi.svg"),
        &series,
        &lines,
        "r (Mpc)",
    )?;
    files.push("clustering/structures_xi.png".into());
    // Vertex pair correlation.
    let (vr, vxi, vsig, nv) =
        vertex_pair_correlation(cfg.vertex_seeds, cfg.vertex_rmax, cfg.vertex_bins, seed)?;
    let mut csv = String::from("# pair correlation of the vertices of a Poisson–Voronoi tessellation (unit seed density; r in seed spacings)\nr,xi,sigma_poisson\n");
    for b in 0..vr.len() {
        let _ = writeln!(csv, "{},{},{}", vr[b], vxi[b], vsig[b]);
    }
    let p = dir.join("vertex_xi.csv");
    std::fs::write(&p, csv).map_err(|e| io_err(&p, e))?;
    files.push("clustering/vertex_xi.csv".into());
    // The lattice method's face pixels against the exact faces.
    let lattice = lattice_vs_exact_xi(&sc, &cfg.lattice_pixels)?;
    if !lattice.is_empty() {
        let mut csv = String::from("# xi of face-pixel galaxies (lattice method) and exact-face galaxies, same seeds (vorocosm reproduce)\npixels,delta_mpc,r_mpc,xi_lattice,xi_exact,rel_diff_mean,rel_diff_sd\n");
        for l in &lattice {
            for b in 0..l.r.len() {
                let _ = writeln!(
                    csv,
                    "{},{},{},{},{},{},{}",
                    l.pixels,
                    l.delta,
                    l.r[b],
                    l.xi_lattice[b],
                    l.xi_exact[b],
                    l.rel_diff[b],
                    l.rel_diff_sd[b]
                );
            }
        }
        let p = dir.join("lattice_xi.csv");
        std::fs::write(&p, csv).map_err(|e| io_err(&p, e))?;
        files.push("clustering/lattice_xi.csv".into());
    }
    // SDSS.
    let sdss = match sdss_path {
        Some(path) if path.is_file() => {
            let mut c = SdssConfig::standard()?;
            c.random_factor = cfg.sdss_random_factor;
            c.seed = seed;
            let s = sdss_xi(path, &c)?;
            let res = &s.result;
            let fit = match &res.fit {
                Some(Ok(f)) => Ok((f.r0, f.gamma, f.chi2, f.dof)),
                Some(Err(e)) => Err(e.clone()),
                None => Err("no fit".into()),
            };
            let series = [XiSeries {
                label: format!("SDSS DR7 volume-limited, {} galaxies (LS)", s.n_data),
                r: res.r.clone(),
                xi: res.xi.xi.clone(),
                sigma: res.xi.sigma.clone(),
            }];
            let lines: Vec<PowerLawLine> = match &fit {
                Ok((r0, g, _, _)) => vec![PowerLawLine {
                    label: format!("GLS fit: s0 = {r0:.2} Mpc/h, γ = {g:.2}"),
                    r0: *r0,
                    gamma: *g,
                    range: c.fit,
                }],
                Err(_) => Vec::new(),
            };
            plot_xi(
                &dir.join("sdss_xi.png"),
                &dir.join("sdss_xi.svg"),
                &series,
                &lines,
                "s (Mpc/h)",
            )?;
            files.push("clustering/sdss_xi.png".into());
            Ok(SdssRow {
                n_data: s.n_data,
                n_randoms: s.n_randoms,
                s: res.r.clone(),
                xi: res.xi.xi.clone(),
                sigma: res.xi.sigma.clone(),
                fit,
                seconds: res.seconds,
            })
        }
        Some(path) => Err(format!(
            "skipped: {} is absent (give the SDSS DR7 volume-limited FITS file there)",
            path.display()
        )),
        None => Err("skipped: no SDSS file configured".into()),
    };
    Ok(ClusteringOutcome {
        config: cfg.clone(),
        structures: rows,
        paper,
        vertex_xi: (vr, vxi, vsig),
        vertex_count: nv,
        lattice,
        sdss,
        seconds: start.elapsed().as_secs_f64(),
        files,
    })
}

/// The report section of the correlation experiments.
pub fn report_md(o: &ClusteringOutcome) -> String {
    let mut md = String::new();
    let c = &o.config.structures;
    let _ = writeln!(
        md,
        "## Correlation functions\n\n{} Poisson seeds in a periodic box of side {} Mpc, {} galaxies per realisation, {} realisations; natural estimator with the analytic RR, {}³ jackknife regions, GLS power-law fits over [{}, {}] Mpc and [{}, {}] Mpc. The paper (thick faces, σ = 0.8 Mpc): γ = {}, r_G = {} Mpc. Figure `clustering/structures_xi.png`, table `clustering/structures_xi.csv`. {:.1} s.\n\n| galaxies on | γ (mean ± sd), first range | r_G Mpc (mean ± sd) | fitted | γ, second range | r_G Mpc, second range |\n|---|---|---|---|---|---|",
        c.seeds,
        c.side,
        c.galaxies,
        c.realisations,
        c.jackknife_per_axis,
        c.fit.0,
        c.fit.1,
        c.fit_outer.0,
        c.fit_outer.1,
        o.paper.0,
        o.paper.1,
        o.seconds
    );
    // A correlation length far outside the fitted range means the curve is not a power law
    // there (vertices on the first range): say so instead of printing the extrapolation
    // (summary.json keeps the fitted numbers).
    let rg = |(m, sd): (f64, f64), hi: f64| {
        if m.is_finite() && m <= 10.0 * hi {
            format!("{m:.3} ± {sd:.3}")
        } else {
            "not a power law here".to_string()
        }
    };
    for r in &o.structures {
        let _ = writeln!(
            md,
            "| {} | {:.3} ± {:.3} | {} | {}/{} | {:.3} ± {:.3} | {} |",
            r.structure,
            r.gamma.0,
            r.gamma.1,
            rg(r.r_g, c.fit.1),
            r.fitted.0,
            r.fitted.1,
            r.outer.0 .0,
            r.outer.0 .1,
            rg(r.outer.1, c.fit_outer.1)
        );
    }
    if !o.lattice.is_empty() {
        let _ = writeln!(
            md,
            "\nThe lattice method's galaxies (face pixels, 6-neighbourhood, voxel centres; {} of them drawn per realisation) against the same number on the exact faces, same seeds (table `clustering/lattice_xi.csv`):\n\n| pixels | δ (Mpc) | face pixels | γ lattice (second range) | γ exact | r_G lattice (Mpc) | r_G exact | ξ_lat/ξ_exact − 1, first bin | same, at r ≈ r_G |\n|---|---|---|---|---|---|---|---|---|",
            c.galaxies
        );
        for l in &o.lattice {
            let near =
                l.r.iter()
                    .enumerate()
                    .min_by(|a, b| {
                        (a.1 - l.exact.r0_mean)
                            .abs()
                            .total_cmp(&(b.1 - l.exact.r0_mean).abs())
                    })
                    .map_or(0, |(i, _)| i);
            let _ = writeln!(
                md,
                "| {} | {:.3} | {:.0} | {:.3} ± {:.3} | {:.3} ± {:.3} | {:.2} ± {:.2} | {:.2} ± {:.2} | {:+.3} ± {:.3} | {:+.3} ± {:.3} |",
                l.pixels,
                l.delta,
                l.face_pixels,
                l.lattice_outer.gamma_mean,
                l.lattice_outer.gamma_sd,
                l.exact_outer.gamma_mean,
                l.exact_outer.gamma_sd,
                l.lattice_outer.r0_mean,
                l.lattice_outer.r0_sd,
                l.exact_outer.r0_mean,
                l.exact_outer.r0_sd,
                l.rel_diff.first().copied().unwrap_or(f64::NAN),
                l.rel_diff_sd.first().copied().unwrap_or(f64::NAN),
                l.rel_diff[near],
                l.rel_diff_sd[near]
            );
        }
    }
    let (vr, vxi, _) = &o.vertex_xi;
    let _ = writeln!(
        md,
        "\nVertex pair correlation ({} vertices of {} seeds, r in mean seed spacings): {}. Table `clustering/vertex_xi.csv`.\n",
        o.vertex_count,
        o.config.vertex_seeds,
        vr.iter()
            .zip(vxi)
            .step_by(3)
            .map(|(r, x)| format!("ξ({r:.2}) = {x:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    match &o.sdss {
        Ok(s) => {
            let _ = writeln!(
                md,
                "SDSS DR7 volume-limited ξ(s): {} galaxies, {} randoms (shuffled), Landy–Szalay, 25 sky jackknife regions; DD/DR/RR {:.1}/{:.1}/{:.1} s. {} Figure `clustering/sdss_xi.png`.\n",
                s.n_data,
                s.n_randoms,
                s.seconds[0],
                s.seconds[1],
                s.seconds[2],
                match &s.fit {
                    Ok((r0, g, chi2, dof)) => format!(
                        "GLS fit over [2, 20] Mpc/h: s0 = {r0:.2} Mpc/h, γ = {g:.3} (χ² = {chi2:.1} for {dof} dof)."
                    ),
                    Err(e) => format!("fit failed: {e}."),
                }
            );
        }
        Err(why) => {
            let _ = writeln!(md, "SDSS DR7 ξ(s): {why}.\n");
        }
    }
    md
}
