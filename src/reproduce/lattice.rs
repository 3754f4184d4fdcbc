//! The lattice-method experiments of `vorocosm reproduce` (a small version of
//! `docs/lattice-validation.md`): the convergence of plane-cut areas with pixels, the area
//! distributions of both methods against F_A, the paper's χ² tables both ways, and one cut
//! drawn both ways.

use crate::analytic::{Distribution1D, SectionArea};
use crate::cells::{Amplify, Domain, Tessellation};
use crate::error::{Error, Result};
use crate::lattice::compare::{
    compare_cuts, exact_sections, fit_power, lattice_cuts, PlaneComparison,
};
use crate::lattice::cut::PlaneLattice;
use crate::lattice::{Labeller, LatticeSpec, PixelGrid};
use crate::plot::lattice::{
    plot_convergence, plot_cut, plot_two_histograms, CutFigure, ErrorSeries, TwoHistograms,
};
use crate::sections::plane::{random_triples, section_planes, Plane};
use crate::seeds::SeedSet;
use crate::stats::stereology::{analyze_section_areas, StereologyParams};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// Configuration of the lattice experiments.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LatticeConfig {
    /// Seeds of the convergence and distribution run (in the paper's guard, volume × 1.2).
    pub seeds: usize,
    /// Random triples of planes of that run.
    pub triples: usize,
    /// Pixel values of the convergence run (at least two).
    pub pixels: Vec<usize>,
    /// Pixels of the paper's tables (the paper's figures use 400 and 600).
    pub table_pixels: usize,
    /// Independent seed sets per table (the paper's χ² come from one sample each).
    pub table_reps: usize,
}

impl Default for LatticeConfig {
    fn default() -> Self {
        LatticeConfig {
            seeds: 20_000,
            triples: 2,
            pixels: vec![50, 100, 200, 400, 800],
            table_pixels: 600,
            table_reps: 3,
        }
    }
}

/// One row of the convergence table.
#[derive(Clone, Debug, Serialize)]
pub struct ConvergenceRow {
    /// Pixels per axis.
    pub pixels: usize,
    /// Mean |ΔA| over the mean exact area.
    pub mean_abs_over_mean: f64,
    /// Median |relative error|.
    pub median_abs_rel: f64,
    /// RMS relative error (dominated by slivers).
    pub rms_rel: f64,
    /// Missed polygons.
    pub missed: usize,
    /// Split polygons.
    pub split: usize,
    /// KS of the lattice's areas (λ^{−2/3}) against F_A.
    pub ks_fa: f64,
    /// Two-sample KS lattice against exact (normalised areas).
    pub ks_lattice_exact: f64,
    /// Seconds of the lattice cuts.
    pub lattice_seconds: f64,
}

/// One row of a paper table, both ways.
#[derive(Clone, Debug, Serialize)]
pub struct TableRow {
    /// Table label.
    pub table: String,
    /// Model (as in `vorocosm fit`) and its variable.
    pub model: String,
    /// The paper's parameter and χ².
    pub printed: String,
    /// Exact: mean parameter, mean χ², sd of χ² over the repetitions.
    pub exact: (f64, f64, f64),
    /// Lattice: the same.
    pub lattice: (f64, f64, f64),
    /// Mean polygons per repetition, exact and lattice.
    pub polygons: (f64, f64),
}

/// Everything the lattice experiments measured.
#[derive(Clone, Debug, Serialize)]
pub struct LatticeOutcome {
    /// The configuration.
    pub config: LatticeConfig,
    /// Convergence rows.
    pub convergence: Vec<ConvergenceRow>,
    /// Fitted order of `mean_abs_over_mean` (error ∝ pixels^−order).
    pub order: Option<f64>,
    /// The comparison at the largest pixel value (distribution level).
    pub at_largest: serde_json::Value,
    /// Exact sections' seconds of the same run.
    pub exact_seconds: f64,
    /// The paper's tables both ways.
    pub tables: Vec<TableRow>,
    /// Files written.
    pub files: Vec<String>,
}

fn guarded_tess(n: usize, seed: u64) -> Result<Tessellation> {
    let d = Domain::cube(1.0).with_amplify(Amplify::volume(crate::config::PAPER_AMPLIFY))?;
    Tessellation::new(SeedSet::poisson(n, &d.bounds, seed)?, d)
}

/// A paper table: name, seeds, bins, and (model, variable, printed values) rows.
type PaperTable = (
    &'static str,
    usize,
    usize,
    Vec<(&'static str, &'static str, &'static str)>,
);

fn table_runs(cfg: &LatticeConfig, seed: u64) -> Result<Vec<TableRow>> {
    // The paper's tables: one cut through the middle of the cube (k = pixels/2), seeds in the
    // volume × 1.2 guard; tablev23: 8,517 seeds, 40 bins; tablechisquare: 15,000 seeds, 30 bins.
    let printed: [PaperTable; 2] = [
        (
            "tablev23",
            8517,
            40,
            vec![
                ("kiang", "normalized_area", "c = 2.07, χ² = 114.41"),
                ("exp", "normalized_area", "χ² = 85.38"),
            ],
        ),
        (
            "tablechisquare",
            15000,
            30,
            vec![
                (
                    "kiang",
                    "normalized_area",
                    "c = 5.8, χ² = 250.8 (variable not stated)",
                ),
                ("fn", "normalized_area", "d = 3.53, χ² = 250.8"),
                ("pvt-radius", "normalized_radius", "b = 2.0514, χ² = 127"),
            ],
        ),
    ];
    let mut rows = Vec::new();
    for (name, n, bins, models) in printed {
        let spec = LatticeSpec::new(Domain::cube(1.0).bounds, cfg.table_pixels, PixelGrid::Nodes)?;
        let plane = vec![Plane::axis(2, spec.coord(2, cfg.table_pixels / 2))?];
        // The paper's tables are χ² tables: fit by minimum χ².
        let params = StereologyParams {
            bins,
            method: crate::stats::fit::FitMethod::MinChiSquare,
            ..Default::default()
        };
        let mut acc: Vec<[Vec<f64>; 4]> = vec![Default::default(); models.len()];
        let mut np = (0.0, 0.0);
        for rep in 0..cfg.table_reps {
            let t = guarded_tess(n, seed.wrapping_add(1000 + rep as u64))?;
            let l = Labeller::from_tessellation(&t)?;
            let ex = exact_sections(&t, &plane)?;
            let c = compare_cuts(&t, &spec, &ex, &lattice_cuts(&l, &spec, &plane)?)?;
            np.0 += c.exact_areas.len() as f64 / cfg.table_reps as f64;
            np.1 += c.lattice_areas.len() as f64 / cfg.table_reps as f64;
            let se = analyze_section_areas(&c.exact_areas, &params)?;
            let sl = analyze_section_areas(&c.lattice_areas, &params)?;
            for (k, (m, var, _)) in models.iter().enumerate() {
                for (w, s) in [(0, &se), (2, &sl)] {
                    let r = s
                        .models
                        .iter()
                        .find(|r| r.model == *m && r.variable == *var)
                        .ok_or_else(|| Error::Internal(format!("no {m} row")))?;
                    acc[k][w].push(*r.parameters.values().next().unwrap_or(&f64::NAN));
                    acc[k][w + 1].push(r.chi2);
                }
            }
        }
        let ms = |v: &[f64]| {
            let m = v.iter().sum::<f64>() / v.len() as f64;
            let sd = if v.len() > 1 {
                (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
            } else {
                f64::NAN
            };
            (m, sd)
        };
        for (k, (m, var, pr)) in models.iter().enumerate() {
            let (pe, _) = ms(&acc[k][0]);
            let (ce, sde) = ms(&acc[k][1]);
            let (pl, _) = ms(&acc[k][2]);
            let (cl, sdl) = ms(&acc[k][3]);
            rows.push(TableRow {
                table: format!("{name} ({n} seeds, {bins} bins)"),
                model: format!("{m} on {var}"),
                printed: pr.to_string(),
                exact: (pe, ce, sde),
                lattice: (pl, cl, sdl),
                polygons: np,
            });
        }
    }
    Ok(rows)
}

fn cut_figure(t: &Tessellation, l: &Labeller, out: &Path) -> Result<Vec<String>> {
    let spec = LatticeSpec::new(Domain::cube(1.0).bounds, 251, PixelGrid::Nodes)?;
    let pl = Plane::axis(2, spec.coord(2, 125))?;
    let win = [0.35, 0.55, 0.35, 0.55];
    let inside = |u: f64, v: f64| {
        u >= win[0] - 0.05 && u <= win[1] + 0.05 && v >= win[2] - 0.05 && v <= win[3] + 0.05
    };
    let polys = section_planes(t, &[pl])?;
    let polygons: Vec<(u32, Vec<(f64, f64)>)> = polys
        .iter()
        .map(|p| {
            (
                p.cell,
                p.vertices.iter().map(|v| (v[0], v[1])).collect::<Vec<_>>(),
            )
        })
        .filter(|(_, v)| v.iter().any(|&(u, w)| inside(u, w)))
        .map(|(c, v)| {
            // Clip loosely to the window for drawing.
            (
                c,
                v.into_iter()
                    .map(|(u, w)| (u.clamp(win[0], win[1]), w.clamp(win[2], win[3])))
                    .collect(),
            )
        })
        .collect();
    let lat = PlaneLattice::new(&pl, &spec)?;
    let labels = lat.label(l);
    let face = lat.face_pixels(&labels);
    let mut pixels = Vec::new();
    for a in 0..lat.n[0] {
        for b in 0..lat.n[1] {
            let p = lat.point(a, b);
            if p[0] >= win[0] && p[0] <= win[1] && p[1] >= win[2] && p[1] <= win[3] {
                let k = a * lat.n[1] + b;
                pixels.push(((p[0], p[1]), labels[k], face[k]));
            }
        }
    }
    let f = CutFigure {
        polygons,
        pixels,
        delta: spec.min_delta(),
        window: win,
        captions: [
            "exact sections (z = 0.5)".into(),
            "lattice, 251³ pixels (face pixels dark)".into(),
        ],
    };
    Ok(plot_cut(&out.join("lattice_cut"), &f)?
        .into_iter()
        .map(|p| p.display().to_string())
        .collect())
}

/// Runs the lattice experiments and writes their CSV tables and figures into `out_dir`.
///
/// # Errors
/// An invalid configuration, an error of the engine or of a file.
pub fn run_lattice(cfg: &LatticeConfig, seed: u64, out_dir: &Path) -> Result<LatticeOutcome> {
    if cfg.pixels.len() < 2 || cfg.seeds < 100 || cfg.triples == 0 || cfg.table_reps == 0 {
        return Err(Error::param(
            "lattice",
            "needs two pixel values, at least 100 seeds, one triple and one table repetition",
        ));
    }
    let dir = out_dir.join("lattice");
    std::fs::create_dir_all(&dir).map_err(|e| Error::Io {
        path: dir.clone(),
        source: e,
    })?;
    let t = guarded_tess(cfg.seeds, seed)?;
    let l = Labeller::from_tessellation(&t)?;
    let mut planes = random_triples(cfg.triples, &Domain::cube(1.0).bounds, seed)?;
    planes.push(Plane::axis(2, 0.5)?);
    let ex = exact_sections(&t, &planes)?;
    let mut conv = Vec::new();
    let mut last: Option<PlaneComparison> = None;
    for &p in &cfg.pixels {
        let spec = LatticeSpec::new(Domain::cube(1.0).bounds, p, PixelGrid::Nodes)?;
        let c = compare_cuts(&t, &spec, &ex, &lattice_cuts(&l, &spec, &planes)?)?;
        conv.push(ConvergenceRow {
            pixels: p,
            mean_abs_over_mean: c.errors.mean_abs_over_mean,
            median_abs_rel: c.errors.median_abs_rel,
            rms_rel: c.errors.rms_rel,
            missed: c.distribution.missed,
            split: c.distribution.split,
            ks_fa: c.distribution.lattice.ks_fa,
            ks_lattice_exact: c.distribution.ks_lattice_exact,
            lattice_seconds: c.lattice_seconds,
        });
        last = Some(c);
    }
    let last = last.ok_or_else(|| Error::Internal("no lattice run".into()))?;
    let pts = |f: fn(&ConvergenceRow) -> f64| -> Vec<(f64, f64)> {
        conv.iter().map(|r| (r.pixels as f64, f(r))).collect()
    };
    let fit_mean = fit_power(&pts(|r| r.mean_abs_over_mean));
    let fit_med = fit_power(&pts(|r| r.median_abs_rel));
    let mut files: Vec<String> = Vec::new();
    let series = vec![
        ErrorSeries {
            label: format!(
                "mean |ΔA| / ⟨A⟩ (order {:.2})",
                fit_mean.map(|f| -f.0).unwrap_or(f64::NAN)
            ),
            points: pts(|r| r.mean_abs_over_mean),
            fit: fit_mean.map(|(s, c)| (-s, c)),
        },
        ErrorSeries {
            label: format!(
                "median |ΔA/A| (order {:.2})",
                fit_med.map(|f| -f.0).unwrap_or(f64::NAN)
            ),
            points: pts(|r| r.median_abs_rel),
            fit: fit_med.map(|(s, c)| (-s, c)),
        },
        ErrorSeries {
            label: "RMS ΔA/A (slivers)".into(),
            points: pts(|r| r.rms_rel),
            fit: None,
        },
    ];
    files.extend(
        plot_convergence(&dir.join("lattice_convergence"), &series, "area error")?
            .iter()
            .map(|p| p.display().to_string()),
    );
    let fa = SectionArea::pvt();
    let model: Vec<(f64, f64)> = (0..=300)
        .map(|k| {
            let x = 3.0 * k as f64 / 300.0;
            (x, fa.pdf(x))
        })
        .collect();
    let lab = format!("lattice, {}³", cfg.pixels[cfg.pixels.len() - 1]);
    files.extend(
        plot_two_histograms(
            &dir.join("lattice_histograms"),
            &TwoHistograms {
                samples: [
                    ("exact", &last.exact_areas),
                    (lab.as_str(), &last.lattice_areas),
                ],
                model: ("f_A (paper, PVT stereology)", model),
                bins: 40,
                xmax: 3.0,
                xlabel: "section area A (λ^-2/3)",
            },
        )?
        .iter()
        .map(|p| p.display().to_string()),
    );
    files.extend(cut_figure(&t, &l, &dir)?);
    let tables = table_runs(cfg, seed)?;
    let mut csv = String::from("pixels,mean_abs_over_mean,median_abs_rel,rms_rel,missed,split,ks_fa,ks_lattice_exact,lattice_seconds\n");
    for r in &conv {
        let _ = writeln!(
            csv,
            "{},{:.6e},{:.6e},{:.6e},{},{},{:.6},{:.6},{:.4}",
            r.pixels,
            r.mean_abs_over_mean,
            r.median_abs_rel,
            r.rms_rel,
            r.missed,
            r.split,
            r.ks_fa,
            r.ks_lattice_exact,
            r.lattice_seconds
        );
    }
    let p = dir.join("convergence.csv");
    std::fs::write(&p, csv).map_err(|e| Error::Io {
        path: p.clone(),
        source: e,
    })?;
    files.push(p.display().to_string());
    Ok(LatticeOutcome {
        config: cfg.clone(),
        order: fit_mean.map(|f| -f.0),
        at_largest: serde_json::to_value(&last).map_err(|e| Error::Internal(e.to_string()))?,
        exact_seconds: ex.seconds,
        convergence: conv,
        tables,
        files,
    })
}

/// The markdown section of the report.
pub fn report_md(o: &LatticeOutcome) -> String {
    let mut md = String::new();
    let c = &o.config;
    let _ = writeln!(
        md,
        "## The paper's lattice method against the exact sections\n\n{} Poisson seeds in the paper's guard (volume × 1.2), {} random triples of planes and the plane z = 0.5; the same seeds and planes both ways. Exact sections: {:.2} s. Fitted order of the typical area error (mean |ΔA| / ⟨A⟩ ∝ pixels^−order): **{:.2}**. Figures: `lattice/lattice_convergence.png`, `lattice/lattice_histograms.png`, `lattice/lattice_cut.png`.\n\n| pixels | mean abs/⟨A⟩ | median abs rel | RMS rel | missed | split | KS lattice vs F_A | KS lattice vs exact | lattice s |\n|---|---|---|---|---|---|---|---|---|",
        c.seeds,
        c.triples,
        o.exact_seconds,
        o.order.unwrap_or(f64::NAN)
    );
    for r in &o.convergence {
        let _ = writeln!(
            md,
            "| {} | {:.2e} | {:.2e} | {:.2e} | {} | {} | {:.4} | {:.4} | {:.2} |",
            r.pixels,
            r.mean_abs_over_mean,
            r.median_abs_rel,
            r.rms_rel,
            r.missed,
            r.split,
            r.ks_fa,
            r.ks_lattice_exact,
            r.lattice_seconds
        );
    }
    let d = &o.at_largest["distribution"];
    let _ = writeln!(
        md,
        "\nExact interior polygons: KS against F_A {:.4} (rescaled to F_A's mean: {:.4}); lattice at {} pixels: {:.4} ({:.4}). Mean area exact {:.4}, lattice {:.4} (F_A: 0.8243); variance of A/⟨A⟩ exact {:.4}, lattice {:.4}.\n",
        d["exact"]["ks_fa"].as_f64().unwrap_or(f64::NAN),
        d["exact"]["ks_fa_rescaled"].as_f64().unwrap_or(f64::NAN),
        o.at_largest["pixels"],
        d["lattice"]["ks_fa"].as_f64().unwrap_or(f64::NAN),
        d["lattice"]["ks_fa_rescaled"].as_f64().unwrap_or(f64::NAN),
        d["exact"]["mean"].as_f64().unwrap_or(f64::NAN),
        d["lattice"]["mean"].as_f64().unwrap_or(f64::NAN),
        d["exact"]["variance_normalised"].as_f64().unwrap_or(f64::NAN),
        d["lattice"]["variance_normalised"].as_f64().unwrap_or(f64::NAN),
    );
    let _ = writeln!(
        md,
        "### The paper's χ² tables both ways (one mid-plane cut, volume × 1.2 guard, {} pixels, {} seed sets)\n\n| table | model | printed | exact: parameter, χ² (sd) | lattice: parameter, χ² (sd) | polygons exact / lattice |\n|---|---|---|---|---|---|",
        c.table_pixels, c.table_reps
    );
    for r in &o.tables {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.3}, {:.1} ({:.1}) | {:.3}, {:.1} ({:.1}) | {:.0} / {:.0} |",
            r.table,
            r.model,
            r.printed,
            r.exact.0,
            r.exact.1,
            r.exact.2,
            r.lattice.0,
            r.lattice.1,
            r.lattice.2,
            r.polygons.0,
            r.polygons.1
        );
    }
    md
}
