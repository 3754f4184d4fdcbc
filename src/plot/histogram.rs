//! Histograms (step diagrams, as in the paper's figures) with model curves, and empirical
//! distribution functions against a model DF; each figure is written as PNG and SVG.

use super::register_fonts;
use crate::{Error, Result};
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

const COLORS: [RGBColor; 6] = [
    RGBColor(200, 30, 30),
    RGBColor(30, 90, 200),
    RGBColor(20, 150, 60),
    RGBColor(150, 60, 170),
    RGBColor(230, 130, 0),
    RGBColor(0, 150, 160),
];

fn plot_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(format!("plotting failed: {e}")),
    }
}

fn finite_max(v: impl Iterator<Item = f64>) -> f64 {
    v.filter(|x| x.is_finite()).fold(0.0, f64::max)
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
    let ymax = finite_max(
        dens.iter()
            .copied()
            .chain(curves.iter().flat_map(|c| c.points.iter().map(|p| p.1))),
    )
    .max(1e-300)
        * 1.1;
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 24))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(lo..hi, 0.0..ymax)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc("frequency density")
        .label_style(("sans-serif", 16))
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
        .label(format!("sample ({} values)", h.n))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    for (k, c) in curves.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        let pts: Vec<(f64, f64)> = c
            .points
            .iter()
            .copied()
            .filter(|p| p.1.is_finite())
            .map(|(x, y)| (x, y.min(ymax)))
            .collect();
        chart
            .draw_series(LineSeries::new(pts, color.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(c.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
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
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 24))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..xmax, 0.0..1.02)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc("distribution function")
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(
            empirical
                .iter()
                .map(|&(x, y)| Circle::new((x, y), 3, BLACK.stroke_width(1))),
        )
        .map_err(|e| e.to_string())?
        .label("sample")
        .legend(|(x, y)| Circle::new((x + 10, y), 3, BLACK.stroke_width(1)));
    for (k, c) in curves.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        chart
            .draw_series(LineSeries::new(c.points.clone(), color.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(c.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .position(SeriesLabelPosition::LowerRight)
        .draw()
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

/// Writes `stem.png` and `stem.svg`: an empirical DF (points) against model DFs (lines).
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
