//! The library core of the paper's V_p(2,3) stereology check: given the areas of the polygons cut
//! from a Poisson–Voronoi tessellation by planes (in units of λ^{−2/3}, λ the seed density), it
//! reports what the `vorocosm stereology` command prints and writes:
//!
//! * moments of the areas, the normalized areas A/⟨A⟩, the radii r = √(A/π) and the normalized
//!   radii, each beside the model's (f_A, f(r) of the PVT stereology);
//! * the Kolmogorov–Smirnov d_max of the areas against F_A (the paper: 0.039 for 100,168
//!   polygons of its pixel lattice);
//! * the χ² tables of the paper: Kiang, exponential and Ferenc–Neda fits to the normalized areas
//!   (Table tablev23), f(x, b) (and f(x, b)_NPVTK) fits to the normalized radii (Table
//!   tablechisquare), and the parameter-free f_A on the areas;
//! * with an output directory: CSV tables and PNG + SVG histograms with the fitted curves.

use super::fit::{evaluate_model, fit_model, FitMethod, FitModel, FitOptions, FitResult};
use super::gof::ks_test;
use super::histogram::{ExpectedRule, Histogram};
use super::moments::sample_moments;
use crate::analytic::stereology::{section_area_moments, section_radius_moments, Model};
use crate::analytic::{Distribution1D, Moments, SectionArea};
use crate::plot::histogram::{plot_df, plot_histogram, Bars, Series};
use crate::{Error, Result};
use serde::Serialize;
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Options of [`analyze_section_areas`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StereologyParams {
    /// Bins of the histograms and χ² tables (the paper uses 30 and 40).
    pub bins: usize,
    /// Fit objective.
    pub method: FitMethod,
    /// Theoretical frequencies rule.
    pub rule: ExpectedRule,
}

impl Default for StereologyParams {
    fn default() -> Self {
        StereologyParams {
            bins: 30,
            method: FitMethod::MaxLikelihood,
            rule: ExpectedRule::Integral,
        }
    }
}

/// A statistic of the sample beside the model's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MomentsComparison {
    /// Moments of the sample.
    pub sample: Moments,
    /// Moments of the model.
    pub model: Moments,
}

/// The four moment tables.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StereologyMoments {
    /// Areas A (λ^{−2/3}) against f_A.
    pub area: MomentsComparison,
    /// A/⟨A⟩ against f_A scaled to mean 1.
    pub normalized_area: MomentsComparison,
    /// r = √(A/π) against f(r).
    pub radius: MomentsComparison,
    /// r/⟨r⟩ against f(x, b) with mean 1 (b = 2.0514).
    pub normalized_radius: MomentsComparison,
}

/// One row of the χ² tables.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelRow {
    /// Model name (as in `vorocosm fit`).
    pub model: String,
    /// The variable the model is compared with: `normalized_area`, `normalized_radius`, `area`.
    pub variable: String,
    /// Parameters (fitted, or fixed for `pvt-area`).
    pub parameters: BTreeMap<String, f64>,
    /// `ml`, `lsq`, `chi2` or `fixed`.
    pub method: String,
    /// The paper's χ².
    pub chi2: f64,
    /// Bins in χ².
    pub bins: usize,
    /// KS distance against the model's DF.
    pub d_max: f64,
}

impl ModelRow {
    fn new(r: FitResult, variable: &str) -> Self {
        ModelRow {
            model: r.model,
            variable: variable.into(),
            parameters: r.parameters,
            method: r.method,
            chi2: r.chi2,
            bins: r.bins,
            d_max: r.d_max,
        }
    }
}

/// What the stereology command reports (serialized as its JSON summary).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StereologySummary {
    /// Number of polygons.
    pub polygons: usize,
    /// KS d_max of the areas against F_A.
    pub ks_dmax_area: f64,
    /// Its asymptotic p-value.
    pub ks_pvalue_area: f64,
    /// Moments of the sample beside the model's.
    pub moments: StereologyMoments,
    /// χ² table rows.
    pub models: Vec<ModelRow>,
    /// Bins used.
    pub bins: usize,
    /// Files written (empty without an output directory).
    pub files: Vec<String>,
}

/// Analyzes a sample of section areas (units of λ^{−2/3}); writes tables and figures to
/// `out_dir` when given.
pub fn analyze_section_areas(
    areas: &[f64],
    params: &StereologyParams,
    out_dir: Option<&Path>,
) -> Result<StereologySummary> {
    if areas.len() < 2 {
        return Err(Error::param(
            "areas",
            format!("need at least 2 polygon areas, got {}", areas.len()),
        ));
    }
    if let Some(a) = areas.iter().find(|a| !a.is_finite() || **a <= 0.0) {
        return Err(Error::param(
            "areas",
            format!("areas must be finite and > 0, got {a}"),
        ));
    }
    let fa = SectionArea::pvt();
    let area_m = sample_moments(areas)?;
    let norm_area: Vec<f64> = areas.iter().map(|a| a / area_m.mean).collect();
    let radii: Vec<f64> = areas.iter().map(|a| (a / PI).sqrt()).collect();
    let radius_m = sample_moments(&radii)?;
    let norm_radii: Vec<f64> = radii.iter().map(|r| r / radius_m.mean).collect();

    let model_area = section_area_moments(Model::Pvt);
    let model_radius = section_radius_moments(Model::Pvt);
    let moments = StereologyMoments {
        area: MomentsComparison {
            sample: area_m,
            model: model_area,
        },
        normalized_area: MomentsComparison {
            sample: sample_moments(&norm_area)?,
            model: model_area.scaled(1.0 / model_area.mean),
        },
        radius: MomentsComparison {
            sample: radius_m,
            model: model_radius,
        },
        normalized_radius: MomentsComparison {
            sample: sample_moments(&norm_radii)?,
            model: model_radius.scaled(1.0 / model_radius.mean),
        },
    };

    let ks = ks_test(areas, &fa)?;
    let opts = FitOptions {
        method: params.method,
        bins: params.bins,
        rule: params.rule,
    };
    let mut rows = Vec::new();
    let mut fitted = Vec::new();
    for (model, var, data) in [
        (FitModel::Kiang, "normalized_area", &norm_area),
        (FitModel::Exponential, "normalized_area", &norm_area),
        (FitModel::FerencNeda, "normalized_area", &norm_area),
        (FitModel::PvtRadius, "normalized_radius", &norm_radii),
        (FitModel::NpvtRadius, "normalized_radius", &norm_radii),
    ] {
        let r = fit_model(data, model, &opts)?;
        fitted.push((model, r.parameters[model.parameter()]));
        rows.push(ModelRow::new(r, var));
    }
    rows.push(ModelRow::new(
        evaluate_model(areas, FitModel::PvtArea, 1.0, &opts)?,
        "area",
    ));

    let mut files = Vec::new();
    if let Some(dir) = out_dir {
        files = write_outputs(
            dir,
            areas,
            &norm_area,
            &norm_radii,
            &moments,
            &rows,
            &fitted,
            params,
        )?;
    }
    Ok(StereologySummary {
        polygons: areas.len(),
        ks_dmax_area: ks.d_max,
        ks_pvalue_area: ks.p_value,
        moments,
        models: rows,
        bins: params.bins,
        files: files.iter().map(|p| p.display().to_string()).collect(),
    })
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    }
}

fn write_csv(path: &Path, header: &[&str], rows: &[Vec<String>]) -> Result<PathBuf> {
    let mut w = csv::Writer::from_path(path).map_err(|e| io_err(path, e))?;
    w.write_record(header).map_err(|e| io_err(path, e))?;
    for r in rows {
        w.write_record(r).map_err(|e| io_err(path, e))?;
    }
    w.flush().map_err(|e| io_err(path, e))?;
    Ok(path.to_path_buf())
}

fn g(v: f64) -> String {
    format!("{v:.10e}")
}

#[allow(clippy::too_many_arguments)]
fn write_outputs(
    dir: &Path,
    areas: &[f64],
    norm_area: &[f64],
    norm_radii: &[f64],
    moments: &StereologyMoments,
    rows: &[ModelRow],
    fitted: &[(FitModel, f64)],
    params: &StereologyParams,
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Io {
        path: dir.to_path_buf(),
        source: e,
    })?;
    let mut files = Vec::new();

    // Moments.
    let mut mrows = Vec::new();
    for (q, c) in [
        ("area", &moments.area),
        ("normalized_area", &moments.normalized_area),
        ("radius", &moments.radius),
        ("normalized_radius", &moments.normalized_radius),
    ] {
        for (s, a, b) in [
            ("mean", c.sample.mean, c.model.mean),
            ("variance", c.sample.variance, c.model.variance),
            ("skewness", c.sample.skewness, c.model.skewness),
            (
                "kurtosis_excess",
                c.sample.kurtosis_excess,
                c.model.kurtosis_excess,
            ),
            (
                "kurtosis_pearson",
                c.sample.kurtosis_pearson,
                c.model.kurtosis_pearson,
            ),
        ] {
            mrows.push(vec![q.to_string(), s.to_string(), g(a), g(b)]);
        }
    }
    files.push(write_csv(
        &dir.join("moments.csv"),
        &["quantity", "statistic", "sample", "model"],
        &mrows,
    )?);

    // χ² table.
    let crow: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            // The first parameter in name order (c before d for kiang).
            let (pname, pval) = r
                .parameters
                .iter()
                .next()
                .map(|(k, v)| (k.clone(), *v))
                .unwrap_or_default();
            vec![
                r.model.clone(),
                r.variable.clone(),
                r.method.clone(),
                pname,
                g(pval),
                g(r.chi2),
                r.bins.to_string(),
                g(r.d_max),
            ]
        })
        .collect();
    files.push(write_csv(
        &dir.join("chi2.csv"),
        &[
            "model",
            "variable",
            "method",
            "parameter",
            "value",
            "chi2",
            "bins",
            "d_max",
        ],
        &crow,
    )?);

    let param = |m: FitModel| fitted.iter().find(|(x, _)| *x == m).map(|x| x.1);

    // Normalized areas.
    let h = Histogram::from_sample(norm_area, params.bins)?;
    let mut curves: Vec<(String, Box<dyn Distribution1D>)> = Vec::new();
    for m in [FitModel::Kiang, FitModel::Exponential, FitModel::FerencNeda] {
        if let Some(p) = param(m) {
            curves.push((
                format!("{} {}={:.4}", m.name(), m.parameter(), p),
                m.distribution(p)?,
            ));
        }
    }
    let unit_area = SectionArea::with_scale(Model::Pvt, 1.0 / SectionArea::pvt().mean())?;
    curves.push(("f_A (mean 1)".into(), Box::new(unit_area)));
    files.extend(write_hist(
        dir,
        "hist_normalized_area",
        "normalized area A/<A>",
        &h,
        &curves,
    )?);

    // Normalized radii.
    let h = Histogram::from_sample(norm_radii, params.bins)?;
    let mut curves: Vec<(String, Box<dyn Distribution1D>)> = Vec::new();
    for m in [FitModel::PvtRadius, FitModel::NpvtRadius] {
        if let Some(p) = param(m) {
            curves.push((format!("{} b={:.4}", m.name(), p), m.distribution(p)?));
        }
    }
    files.extend(write_hist(
        dir,
        "hist_normalized_radius",
        "normalized radius r/<r>",
        &h,
        &curves,
    )?);

    // Areas against f_A, and the DF comparison.
    let h = Histogram::from_sample(areas, params.bins)?;
    let fa: Vec<(String, Box<dyn Distribution1D>)> =
        vec![("f_A".into(), Box::new(SectionArea::pvt()))];
    files.extend(write_hist(
        dir,
        "hist_area",
        "area A (units of lambda^-2/3)",
        &h,
        &fa,
    )?);

    let mut s = areas.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    let n = s.len();
    let step = (n / 2000).max(1);
    let fa = SectionArea::pvt();
    let mut emp = Vec::new();
    let mut drows = Vec::new();
    let mut i = 0;
    while i < n {
        let e = (i + 1) as f64 / n as f64;
        emp.push((s[i], e));
        drows.push(vec![g(s[i]), g(e), g(fa.cdf(s[i]))]);
        i += step;
    }
    files.push(write_csv(
        &dir.join("df_area.csv"),
        &["area", "empirical_df", "model_df"],
        &drows,
    )?);
    let xmax = s[n - 1];
    let model: Vec<(f64, f64)> = (0..=400)
        .map(|k| {
            let x = xmax * k as f64 / 400.0;
            (x, fa.cdf(x))
        })
        .collect();
    let stem = dir.join("df_area");
    files.extend(plot_df(
        &stem,
        "Distribution of section areas",
        "area A (units of lambda^-2/3)",
        &emp,
        &[Series {
            label: "F_A".into(),
            points: model,
        }],
    )?);
    Ok(files)
}

fn write_hist(
    dir: &Path,
    stem: &str,
    xlabel: &str,
    h: &Histogram,
    curves: &[(String, Box<dyn Distribution1D>)],
) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let centers = h.centers();
    let dens = h.densities();
    let mut header: Vec<String> = ["lo", "hi", "center", "count", "density"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for (name, _) in curves {
        header.push(
            name.split_whitespace()
                .next()
                .unwrap_or("model")
                .to_string(),
        );
    }
    let mut rows = Vec::new();
    for i in 0..h.bins() {
        let mut r = vec![
            g(h.edges[i]),
            g(h.edges[i + 1]),
            g(centers[i]),
            h.counts[i].to_string(),
            g(dens[i]),
        ];
        for (_, d) in curves {
            r.push(g(d.pdf(centers[i])));
        }
        rows.push(r);
    }
    let hdr: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    files.push(write_csv(&dir.join(format!("{stem}.csv")), &hdr, &rows)?);
    let (lo, hi) = (h.edges[0], h.edges[h.bins()]);
    let series: Vec<Series> = curves
        .iter()
        .map(|(name, d)| Series {
            label: name.clone(),
            points: (0..=300)
                .map(|k| {
                    let x = lo + (hi - lo) * k as f64 / 300.0;
                    (x, d.pdf(x))
                })
                .collect(),
        })
        .collect();
    let bars = Bars {
        edges: &h.edges,
        densities: &dens,
        n: h.n,
    };
    files.extend(plot_histogram(
        &dir.join(stem),
        &format!("{} polygons", h.n),
        xlabel,
        bars,
        &series,
    )?);
    Ok(files)
}
