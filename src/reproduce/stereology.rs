//! The files of the stereology experiment (`vorocosm stereology`, `vorocosm reproduce`): CSV
//! tables and PNG + SVG figures of a [`StereologySummary`]. The statistics themselves are
//! computed by [`crate::stats::stereology`], which writes nothing.
//!
//! Files: `moments.csv`, `chi2.csv`, `hist_normalized_area.{csv,png,svg}`,
//! `hist_normalized_radius.{csv,png,svg}`, `hist_area.{csv,png,svg}`, `df_area.{csv,png,svg}`.

use crate::analytic::stereology::Model;
use crate::analytic::{Distribution1D, SectionArea};
use crate::plot::histogram::{plot_df, plot_histogram, Bars, Series};
use crate::stats::fit::FitModel;
use crate::stats::histogram::Histogram;
use crate::stats::stereology::{StereologyMoments, StereologyParams, StereologySummary};
use crate::{Error, Result};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Writes the tables and figures of `s` (computed from `areas`, in units of λ^{-2/3}) into the
/// folder `dir` (created if missing) and returns the files written.
///
/// # Errors
/// [`Error::Io`] naming the file that could not be written.
pub fn write_stereology_files(
    dir: &Path,
    areas: &[f64],
    s: &StereologySummary,
    params: &StereologyParams,
) -> Result<Vec<PathBuf>> {
    let mean_area = s.moments.area.sample.mean;
    let norm_area: Vec<f64> = areas.iter().map(|a| a / mean_area).collect();
    let radii: Vec<f64> = areas.iter().map(|a| (a / PI).sqrt()).collect();
    let mean_r = s.moments.radius.sample.mean;
    let norm_radii: Vec<f64> = radii.iter().map(|r| r / mean_r).collect();
    write_outputs(
        dir,
        areas,
        &norm_area,
        &norm_radii,
        &s.moments,
        &s.models,
        &s.fitted,
        params,
    )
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
    rows: &[crate::stats::stereology::ModelRow],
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
        "normalized area A / mean(A)",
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
        "normalized radius r / mean(r)",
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
        "section area A  [λ⁻²ᐟ³]",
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
        "",
        "section area A  [λ⁻²ᐟ³]",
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
    files.extend(plot_histogram(&dir.join(stem), "", xlabel, bars, &series)?);
    Ok(files)
}
