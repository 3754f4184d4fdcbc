//! Histograms (step diagrams, as in the paper's figures) with Poisson error bars and model
//! curves, and empirical distribution functions (step lines) against model DFs; each figure is
//! written as PNG and SVG. Curves after the first are dashed, each with its own pattern, so
//! coincident fits stay distinguishable. A figure has no title unless one is given: captions
//! belong to the document that shows it.

use super::register_fonts;
use crate::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// A labelled curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points (x, y).
    pub points: Vec<(f64, f64)>,
}

/// Figure size in pixels.
const SIZE: (u32, u32) = (900, 640);

use super::COLORS;

use super::plot_err;

fn finite_max(v: impl Iterator<Item = f64>) -> f64 {
    v.filter(|x| x.is_finite()).fold(0.0, f64::max)
}

/// Dash pattern (dash, gap) of curve `k`: the first solid, the others dashed.
fn dashes(k: usize) -> Option<(u32, u32)> {
    match k {
        0 => None,
        1 => Some((10, 6)),
        2 => Some((4, 4)),
        3 => Some((14, 4)),
        _ => Some((2 + 2 * (k as u32 % 4), 5)),
    }
}

/// Draws one curve, solid or dashed, and its legend entry.
fn draw_curve<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    k: usize,
    label: &str,
    pts: Vec<(f64, f64)>,
) -> std::result::Result<(), String> {
    let color = COLORS[k % COLORS.len()];
    let style = color.stroke_width(3);
    let anno = match dashes(k) {
        None => chart
            .draw_series(LineSeries::new(pts, style))
            .map_err(|e| e.to_string())?,
        Some((d, g)) => chart
            .draw_series(DashedLineSeries::new(pts, d, g, style))
            .map_err(|e| e.to_string())?,
    };
    let dash = dashes(k);
    anno.label(label.to_string()).legend(move |(x, y)| {
        // The legend sample shows the dash pattern: one segment, or two with a gap.
        let (a, b) = match dash {
            None => ((x, x + 28), (x + 28, x + 28)),
            Some(_) => ((x, x + 10), (x + 16, x + 28)),
        };
        EmptyElement::at((x, y))
            + PathElement::new(vec![(a.0 - x, 0), (a.1 - x, 0)], style)
            + PathElement::new(vec![(b.0 - x, 0), (b.1 - x, 0)], style)
    });
    Ok(())
}

/// A histogram to draw: bin edges and frequency densities (count/(nΔx)).
#[derive(Debug, Clone, Copy)]
pub struct Bars<'a> {
    /// Bin edges (one more than the densities).
    pub edges: &'a [f64],
    /// Frequency densities per bin.
    pub densities: &'a [f64],
    /// Sample size (for the legend).
    pub n: usize,
}

fn draw_histogram<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    xlabel: &str,
    h: Bars<'_>,
    curves: &[Series],
) -> std::result::Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    if h.edges.len() != h.densities.len() + 1 || h.densities.is_empty() {
        return Err("histogram needs n + 1 edges for n > 0 bins".into());
    }
    let dens = h.densities;
    let (lo, hi) = (h.edges[0], h.edges[h.edges.len() - 1]);
    // Poisson error of each bin: √count, as a density √count/(nΔx).
    let err: Vec<f64> = dens
        .iter()
        .enumerate()
        .map(|(i, &d)| {
            let w = h.edges[i + 1] - h.edges[i];
            let nw = h.n as f64 * w;
            let count = (d * nw).round();
            if nw > 0.0 {
                count.sqrt() / nw
            } else {
                0.0
            }
        })
        .collect();
    let ymax = finite_max(
        dens.iter()
            .zip(&err)
            .map(|(d, e)| d + e)
            .chain(curves.iter().flat_map(|c| c.points.iter().map(|p| p.1))),
    )
    .max(1e-300)
        * 1.1;
    let mut b = ChartBuilder::on(root);
    if !title.is_empty() {
        b.caption(title, ("sans-serif", 24));
    }
    let mut chart = b
        .margin(16)
        .x_label_area_size(56)
        .y_label_area_size(76)
        .build_cartesian_2d(lo..hi, 0.0..ymax)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc("frequency density")
        .label_style(("sans-serif", 19))
        .axis_desc_style(("sans-serif", 21))
        .y_label_formatter(&|v| format!("{v:.2}"))
        .draw()
        .map_err(|e| e.to_string())?;
    // Step diagram.
    let mut steps = vec![(lo, 0.0)];
    for (i, &d) in dens.iter().enumerate() {
        steps.push((h.edges[i], d));
        steps.push((h.edges[i + 1], d));
    }
    steps.push((hi, 0.0));
    chart
        .draw_series(LineSeries::new(steps, BLACK.stroke_width(2)))
        .map_err(|e| e.to_string())?
        .label(format!("sample ({} values, ±√N)", h.n))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 28, y)], BLACK.stroke_width(2)));
    // Poisson error bars at the bin centres.
    chart
        .draw_series(
            dens.iter()
                .zip(&err)
                .enumerate()
                .filter(|(_, (_, e))| **e > 0.0)
                .map(|(i, (&d, &e))| {
                    let x = 0.5 * (h.edges[i] + h.edges[i + 1]);
                    PathElement::new(vec![(x, d - e), (x, d + e)], BLACK.stroke_width(1))
                }),
        )
        .map_err(|e| e.to_string())?;
    for (k, c) in curves.iter().enumerate() {
        let pts: Vec<(f64, f64)> = c
            .points
            .iter()
            .copied()
            .filter(|p| p.1.is_finite())
            .map(|(x, y)| (x, y.min(ymax)))
            .collect();
        draw_curve(&mut chart, k, &c.label, pts)?;
    }
    super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 18)
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

fn draw_df<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    xlabel: &str,
    empirical: &[(f64, f64)],
    curves: &[Series],
) -> std::result::Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let xmax = finite_max(
        empirical
            .iter()
            .map(|p| p.0)
            .chain(curves.iter().flat_map(|c| c.points.iter().map(|p| p.0))),
    )
    .max(1e-300);
    let mut b = ChartBuilder::on(root);
    if !title.is_empty() {
        b.caption(title, ("sans-serif", 24));
    }
    let mut chart = b
        .margin(16)
        .x_label_area_size(56)
        .y_label_area_size(76)
        .build_cartesian_2d(0.0..xmax, 0.0..1.02)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc("distribution function")
        .label_style(("sans-serif", 19))
        .axis_desc_style(("sans-serif", 21))
        .draw()
        .map_err(|e| e.to_string())?;
    // The empirical DF as a step line (a jump of 1/n at each value).
    let mut steps = Vec::with_capacity(2 * empirical.len() + 1);
    let mut last = 0.0;
    for &(x, y) in empirical {
        steps.push((x, last));
        steps.push((x, y));
        last = y;
    }
    chart
        .draw_series(LineSeries::new(steps, BLACK.stroke_width(2)))
        .map_err(|e| e.to_string())?
        .label("sample")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 28, y)], BLACK.stroke_width(2)));
    for (k, c) in curves.iter().enumerate() {
        draw_curve(&mut chart, k + 1, &c.label, c.points.clone())?;
    }
    super::draw_legend(&mut chart, SeriesLabelPosition::LowerRight, 18)
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Writes `stem.png` and `stem.svg`: the histogram as a step diagram of frequency densities
/// with the curves (densities) over it.
pub fn plot_histogram(
    stem: &Path,
    title: &str,
    xlabel: &str,
    h: Bars<'_>,
    curves: &[Series],
) -> Result<Vec<PathBuf>> {
    register_fonts();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    {
        let root = BitMapBackend::new(&png, SIZE).into_drawing_area();
        draw_histogram(&root, title, xlabel, h, curves).map_err(|e| plot_err(&png, e))?;
    }
    {
        let root = SVGBackend::new(&svg, SIZE).into_drawing_area();
        draw_histogram(&root, title, xlabel, h, curves).map_err(|e| plot_err(&svg, e))?;
    }
    Ok(vec![png, svg])
}

/// Writes `stem.png` and `stem.svg`: an empirical DF (a step line) against model DFs.
pub fn plot_df(
    stem: &Path,
    title: &str,
    xlabel: &str,
    empirical: &[(f64, f64)],
    curves: &[Series],
) -> Result<Vec<PathBuf>> {
    register_fonts();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    {
        let root = BitMapBackend::new(&png, SIZE).into_drawing_area();
        draw_df(&root, title, xlabel, empirical, curves).map_err(|e| plot_err(&png, e))?;
    }
    {
        let root = SVGBackend::new(&svg, SIZE).into_drawing_area();
        draw_df(&root, title, xlabel, empirical, curves).map_err(|e| plot_err(&svg, e))?;
    }
    Ok(vec![png, svg])
}
