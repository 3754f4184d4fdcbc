//! The files of the stereology experiment (`vorocosm stereology`, `vorocosm reproduce`): tables
//! (CSV, ECSV or FITS through [`crate::io::table::TableWriter`], with the run's metadata and
//! column units) and PNG + SVG figures of a [`StereologySummary`]. The statistics themselves are
//! computed by [`crate::stats::stereology`], which writes nothing.
//!
//! Files (`.csv` by default; `.ecsv`/`.fits` for the other formats): `moments`, `chi2`,
//! `hist_normalized_area.{csv,png,svg}`, `hist_normalized_radius.{csv,png,svg}`,
//! `hist_area.{csv,png,svg}`, `df_area.{csv,png,svg}`.

use crate::analytic::stereology::Model;
use crate::analytic::{Distribution1D, SectionArea};
use crate::io::table::{Column, Dtype, Metadata, RowEncoder, TableFormat, TableWriter};
use crate::plot::histogram::{plot_df, plot_histogram, Bars, Series};
use crate::stats::fit::FitModel;
use crate::stats::histogram::Histogram;
use crate::stats::stereology::{StereologyMoments, StereologyParams, StereologySummary};
use crate::{Error, Result};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Writes the tables (CSV, no metadata header) and figures of `s` (computed from `areas`, in
/// units of λ^{-2/3}) into the folder `dir` (created if missing) and returns the files written.
/// [`write_stereology_files_as`] chooses the table format and the metadata.
///
/// # Errors
/// [`Error::Io`] naming the file that could not be written.
pub fn write_stereology_files(
    dir: &Path,
    areas: &[f64],
    s: &StereologySummary,
    params: &StereologyParams,
) -> Result<Vec<PathBuf>> {
    write_stereology_files_as(dir, areas, s, params, TableFormat::Csv, &Metadata::new())
}

/// [`write_stereology_files`] with the tables in `format` (CSV, ECSV or FITS; the extension
/// follows the format) and `meta` (the run's metadata: ECSV/FITS headers).
///
/// # Errors
/// [`Error::Io`] naming the file that could not be written.
pub fn write_stereology_files_as(
    dir: &Path,
    areas: &[f64],
    s: &StereologySummary,
    params: &StereologyParams,
    format: TableFormat,
    meta: &Metadata,
) -> Result<Vec<PathBuf>> {
    let tables = Tables { dir, format, meta };
    let mean_area = s.moments.area.sample.mean;
    let norm_area: Vec<f64> = areas.iter().map(|a| a / mean_area).collect();
    let radii: Vec<f64> = areas.iter().map(|a| (a / PI).sqrt()).collect();
    let mean_r = s.moments.radius.sample.mean;
    let norm_radii: Vec<f64> = radii.iter().map(|r| r / mean_r).collect();
    write_outputs(
        &tables,
        areas,
        &norm_area,
        &norm_radii,
        &s.moments,
        &s.models,
        &s.fitted,
        params,
    )
}

/// Where and how the tables of one run are written.
struct Tables<'a> {
    dir: &'a Path,
    format: TableFormat,
    meta: &'a Metadata,
}

impl Tables<'_> {
    /// Writes the table `stem` (extension from the format) of `n` rows, `row(enc, i)` encoding
    /// row `i`, and returns its path.
    fn write(
        &self,
        stem: &str,
        cols: &[Column],
        n: usize,
        mut row: impl FnMut(&mut RowEncoder, usize),
    ) -> Result<PathBuf> {
        let path = self.dir.join(format!("{stem}.{}", self.format.extension()));
        let mut w = TableWriter::create(&path, Some(self.format), cols, self.meta)?;
        for i in 0..n {
            row(w.row()?, i);
        }
        w.finish()?;
        Ok(path)
    }
}

/// A float column (`unit` empty: dimensionless).
fn fcol(name: &str, unit: &str, d: &str) -> Column {
    let c = Column::new(name, Dtype::F64).description(d);
    if unit.is_empty() {
        c
    } else {
        c.unit(Some(unit.to_string()))
    }
}

#[allow(clippy::too_many_arguments)]
fn write_outputs(
    tables: &Tables,
    areas: &[f64],
    norm_area: &[f64],
    norm_radii: &[f64],
    moments: &StereologyMoments,
    rows: &[crate::stats::stereology::ModelRow],
    fitted: &[(FitModel, f64)],
    params: &StereologyParams,
) -> Result<Vec<PathBuf>> {
    let dir = tables.dir;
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
            mrows.push((q, s, a, b));
        }
    }
    files.push(tables.write(
        "moments",
        &[
            Column::new("quantity", Dtype::Str(17)).description(
                "area, normalized_area, radius or normalized_radius (lambda^-2/3 units)",
            ),
            Column::new("statistic", Dtype::Str(16)).description("moment"),
            fcol("sample", "", "the sections' value"),
            fcol("model", "", "the Poisson-Voronoi model's value (f_A)"),
        ],
        mrows.len(),
        |e, i| {
            let (q, st, a, b) = mrows[i];
            e.str(q).str(st).f64(a).f64(b).end_row();
        },
    )?);

    // χ² table.
    let w = |f: fn(&crate::stats::stereology::ModelRow) -> &str| {
        rows.iter().map(|r| f(r).len()).max().unwrap_or(1).max(1) as u16
    };
    let wp = rows
        .iter()
        .filter_map(|r| r.parameters.keys().next().map(|k| k.len()))
        .max()
        .unwrap_or(1)
        .max(1) as u16;
    files.push(
        tables.write(
            "chi2",
            &[
                Column::new("model", Dtype::Str(w(|r| &r.model))).description("fitted model"),
                Column::new("variable", Dtype::Str(w(|r| &r.variable)))
                    .description("the sample fitted (normalized area or radius)"),
                Column::new("method", Dtype::Str(w(|r| &r.method))).description("fit method"),
                Column::new("parameter", Dtype::Str(wp))
                    .description("the model's first parameter (in name order)"),
                fcol("value", "", "its fitted value"),
                fcol("chi2", "", "chi-squared of the histogram against the model"),
                Column::new("bins", Dtype::I64).description("histogram bins"),
                fcol("d_max", "", "Kolmogorov-Smirnov distance"),
            ],
            rows.len(),
            |e, i| {
                let r = &rows[i];
                // The first parameter in name order (c before d for kiang).
                let (pname, pval) = r
                    .parameters
                    .iter()
                    .next()
                    .map(|(k, v)| (k.as_str(), *v))
                    .unwrap_or(("", f64::NAN));
                e.str(&r.model)
                    .str(&r.variable)
                    .str(&r.method)
                    .str(pname)
                    .f64(pval)
                    .f64(r.chi2)
                    .i64(r.bins as i64)
                    .f64(r.d_max)
                    .end_row();
            },
        )?,
    );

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
        tables,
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
        tables,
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
        tables,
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
        drows.push([s[i], e, fa.cdf(s[i])]);
        i += step;
    }
    files.push(tables.write(
        "df_area",
        &[
            fcol("area", "", "section area (lambda^-2/3 units)"),
            fcol("empirical_df", "", "empirical distribution function"),
            fcol("model_df", "", "F_A of the Poisson-Voronoi model"),
        ],
        drows.len(),
        |e, i| {
            let [a, b, c] = drows[i];
            e.f64(a).f64(b).f64(c).end_row();
        },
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
    tables: &Tables,
    stem: &str,
    xlabel: &str,
    h: &Histogram,
    curves: &[(String, Box<dyn Distribution1D>)],
) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let centers = h.centers();
    let dens = h.densities();
    let mut cols = vec![
        fcol("lo", "", "bin lower edge"),
        fcol("hi", "", "bin upper edge"),
        fcol("center", "", "bin centre"),
        Column::new("count", Dtype::I64).description("sections in the bin"),
        fcol("density", "", "histogram density (count / (n width))"),
    ];
    for (name, _) in curves {
        cols.push(fcol(
            name.split_whitespace().next().unwrap_or("model"),
            "",
            &format!("model density {name} at the bin centre"),
        ));
    }
    files.push(tables.write(stem, &cols, h.bins(), |e, i| {
        e.f64(h.edges[i])
            .f64(h.edges[i + 1])
            .f64(centers[i])
            .i64(h.counts[i] as i64)
            .f64(dens[i]);
        for (_, d) in curves {
            e.f64(d.pdf(centers[i]));
        }
        e.end_row();
    })?);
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
        &tables.dir.join(stem),
        "",
        xlabel,
        bars,
        &series,
    )?);
    Ok(files)
}
