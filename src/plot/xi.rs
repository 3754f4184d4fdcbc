//! Log–log plots of correlation functions ξ(r) with error bars and power-law fits (PNG + SVG).

use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One ξ(r) series.
#[derive(Clone, Debug)]
pub struct XiSeries {
    /// Legend text.
    pub label: String,
    /// Separations (e.g. ravg).
    pub r: Vec<f64>,
    /// ξ values (bins with ξ ≤ 0 are not drawn on a log axis).
    pub xi: Vec<f64>,
    /// 1σ errors (NaN: no bar).
    pub sigma: Vec<f64>,
}

/// A power law ξ = (r/r0)^(−γ) drawn over `[rlo, rhi]`.
#[derive(Clone, Debug)]
pub struct PowerLawLine {
    /// Legend text.
    pub label: String,
    /// r0 (length unit).
    pub r0: f64,
    /// γ.
    pub gamma: f64,
    /// Range drawn.
    pub range: (f64, f64),
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    series: &[XiSeries],
    lines: &[PowerLawLine],
    xlabel: &str,
) -> std::result::Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (mut xlo, mut xhi, mut ylo, mut yhi) = (f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64);
    for s in series {
        for i in 0..s.r.len() {
            if s.xi[i] > 0.0 && s.r[i] > 0.0 {
                xlo = xlo.min(s.r[i]);
                xhi = xhi.max(s.r[i]);
                let e = if s.sigma[i].is_finite() {
                    s.sigma[i]
                } else {
                    0.0
                };
                yhi = yhi.max(s.xi[i] + e);
                let lo = s.xi[i] - e;
                ylo = ylo.min(if lo > 0.0 { lo } else { s.xi[i] * 0.5 });
            }
        }
    }
    if !(xlo.is_finite() && xhi > 0.0 && ylo.is_finite() && yhi > 0.0) {
        (xlo, xhi, ylo, yhi) = (0.1, 10.0, 0.01, 10.0);
    }
    let (xlo, xhi) = (xlo / 1.3, xhi * 1.3);
    let (ylo, yhi) = (ylo / 2.0, yhi * 2.0);
    let mut chart = ChartBuilder::on(&root)
        .margin(14)
        .x_label_area_size(46)
        .y_label_area_size(64)
        .build_cartesian_2d((xlo..xhi).log_scale(), (ylo..yhi).log_scale())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc("ξ")
        .x_label_formatter(&|v| format!("{v}"))
        .y_label_formatter(&|v| format!("{v}"))
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(|e| e.to_string())?;
    let palette = [
        RGBColor(20, 20, 20),
        RGBColor(200, 40, 40),
        RGBColor(30, 90, 200),
        RGBColor(20, 140, 60),
    ];
    for (k, s) in series.iter().enumerate() {
        let col = palette[k % palette.len()];
        let pts: Vec<(f64, f64)> = (0..s.r.len())
            .filter(|&i| s.xi[i] > 0.0 && s.r[i] > 0.0)
            .map(|i| (s.r[i], s.xi[i]))
            .collect();
        chart
            .draw_series(
                pts.iter()
                    .map(|&(x, y)| Circle::new((x, y), 4, col.filled())),
            )
            .map_err(|e| e.to_string())?
            .label(s.label.clone())
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, col.filled()));
        // Error bars (a bar reaching below 0 is drawn down to the bottom of the axis).
        chart
            .draw_series(
                (0..s.r.len())
                    .filter(|&i| s.xi[i] > 0.0 && s.sigma[i].is_finite())
                    .map(|i| {
                        let lo = s.xi[i] - s.sigma[i];
                        let lo = if lo > ylo { lo } else { ylo };
                        PathElement::new(
                            vec![(s.r[i], lo), (s.r[i], s.xi[i] + s.sigma[i])],
                            col.stroke_width(1),
                        )
                    }),
            )
            .map_err(|e| e.to_string())?;
    }
    for (k, l) in lines.iter().enumerate() {
        let col = palette[(k + 1) % palette.len()];
        let n = 50;
        let pts: Vec<(f64, f64)> = (0..=n)
            .map(|i| {
                let r = l.range.0 * (l.range.1 / l.range.0).powf(i as f64 / n as f64);
                (r, (r / l.r0).powf(-l.gamma))
            })
            .collect();
        chart
            .draw_series(DashedLineSeries::new(pts, 8, 5, col.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(l.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
    }
    super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 14)
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws ξ(r) series (points with error bars) and power-law lines on log–log axes to a PNG and
/// an SVG file.
///
/// # Errors
/// [`crate::Error::Io`] if a file cannot be written.
pub fn plot_xi(
    png: &Path,
    svg: &Path,
    series: &[XiSeries],
    lines: &[PowerLawLine],
    xlabel: &str,
) -> Result<()> {
    super::register_fonts();
    let size = (900, 650);
    draw(
        BitMapBackend::new(png, size).into_drawing_area(),
        series,
        lines,
        xlabel,
    )
    .map_err(|e| super::plot_err(png, e))?;
    draw(
        SVGBackend::new(svg, size).into_drawing_area(),
        series,
        lines,
        xlabel,
    )
    .map_err(|e| super::plot_err(svg, e))?;
    Ok(())
}
