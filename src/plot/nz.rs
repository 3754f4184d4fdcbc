//! N(z) figures: a catalog's redshift histogram (with √N error bars) beside model curves, and
//! model N(z) curves with their maxima (PNG and SVG). No title unless one is given: captions
//! belong to the document that shows the figure.

use crate::cosmo::sample::SampleNz;
use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

use super::plot_err;

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    s: &SampleNz,
    title: &str,
    flux_label: &str,
) -> std::result::Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let centres: Vec<f64> = s.edges.windows(2).map(|e| 0.5 * (e[0] + e[1])).collect();
    let ymax = s
        .counts
        .iter()
        .map(|&c| c as f64 + (c as f64).sqrt())
        .chain(s.volume_model.iter().copied())
        .chain(s.flux_model.iter().copied())
        .fold(0.0f64, f64::max)
        * 1.08;
    let xmax = *s.edges.last().unwrap_or(&1.0);
    let mut b = ChartBuilder::on(&root);
    if !title.is_empty() {
        b.caption(title, ("sans-serif", 22));
    }
    let mut chart = b
        .margin(14)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..xmax, 0.0..ymax.max(1.0))
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("redshift z")
        .y_desc("galaxies per bin")
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(|e| e.to_string())?;
    // Data: step histogram with √N error bars.
    let mut steps = Vec::with_capacity(2 * s.counts.len());
    for (i, &c) in s.counts.iter().enumerate() {
        steps.push((s.edges[i], c as f64));
        steps.push((s.edges[i + 1], c as f64));
    }
    chart
        .draw_series(LineSeries::new(steps, BLACK.stroke_width(1)))
        .map_err(|e| e.to_string())?
        .label(format!("SDSS DR7 volume-limited sample ({} galaxies)", s.n))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    chart
        .draw_series(centres.iter().zip(&s.counts).map(|(&x, &c)| {
            // √N error bar (plotters' ErrorBar needs a feature this crate does not enable).
            let e = (c as f64).sqrt();
            PathElement::new(
                vec![(x, c as f64 - e), (x, c as f64 + e)],
                BLACK.stroke_width(1),
            )
        }))
        .map_err(|e| e.to_string())?;
    let blue = RGBColor(30, 90, 200);
    chart
        .draw_series(LineSeries::new(
            centres.iter().copied().zip(s.volume_model.iter().copied()),
            blue.stroke_width(2),
        ))
        .map_err(|e| e.to_string())?
        .label("homogeneous volume-limited model (∝ z² dz)")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], blue.stroke_width(2)));
    let red = RGBColor(200, 40, 40);
    chart
        .draw_series(DashedLineSeries::new(
            centres.iter().copied().zip(s.flux_model.iter().copied()),
            6,
            4,
            red.stroke_width(2),
        ))
        .map_err(|e| e.to_string())?
        .label(flux_label.to_string())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red.stroke_width(2)));
    super::draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 17)
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws the redshift histogram of a sample with its two model curves (both scaled to the
/// sample's total) to a PNG and an SVG file.
///
/// # Errors
/// [`Error::Io`] if a file cannot be written.
pub fn plot_sample_nz(
    png: &Path,
    svg: &Path,
    s: &SampleNz,
    title: &str,
    flux_label: &str,
) -> Result<()> {
    super::register_fonts();
    let size = (900, 600);
    draw(
        BitMapBackend::new(png, size).into_drawing_area(),
        s,
        title,
        flux_label,
    )
    .map_err(|e| plot_err(png, e))?;
    draw(
        SVGBackend::new(svg, size).into_drawing_area(),
        s,
        title,
        flux_label,
    )
    .map_err(|e| plot_err(svg, e))?;
    Ok(())
}

/// One model N(z) curve with its photometric maximum, for [`plot_model_nz`].
#[derive(Debug, Clone)]
pub struct ModelCurve {
    /// Legend text.
    pub label: String,
    /// Redshifts.
    pub z: Vec<f64>,
    /// N(z) (galaxies sr⁻¹ per unit z).
    pub n: Vec<f64>,
    /// Position of the maximum (drawn as a vertical dotted line).
    pub z_max: f64,
}

fn draw_models<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    curves: &[ModelCurve],
    title: &str,
) -> std::result::Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let xmax = curves
        .iter()
        .flat_map(|c| c.z.iter().copied())
        .fold(0.0f64, f64::max);
    let ymax = curves
        .iter()
        .flat_map(|c| c.n.iter().copied())
        .fold(0.0f64, f64::max)
        * 1.08;
    let mut b = ChartBuilder::on(&root);
    if !title.is_empty() {
        b.caption(title, ("sans-serif", 22));
    }
    let mut chart = b
        .margin(14)
        .x_label_area_size(42)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..xmax.max(1e-6), 0.0..ymax.max(1e-300))
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("redshift z")
        .y_desc("N(z)  [galaxies sr⁻¹ per unit z]")
        .y_label_formatter(&|v| format!("{v:.2e}"))
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(|e| e.to_string())?;
    let palette = [
        RGBColor(200, 40, 40),
        RGBColor(30, 90, 200),
        RGBColor(20, 140, 60),
        RGBColor(120, 60, 160),
    ];
    for (i, c) in curves.iter().enumerate() {
        let col = palette[i % palette.len()];
        chart
            .draw_series(LineSeries::new(
                c.z.iter().copied().zip(c.n.iter().copied()),
                col.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(format!("{} (max at z = {:.4})", c.label, c.z_max))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
        chart
            .draw_series(DashedLineSeries::new(
                vec![(c.z_max, 0.0), (c.z_max, ymax)],
                3,
                4,
                col.stroke_width(1),
            ))
            .map_err(|e| e.to_string())?;
    }
    super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 17)
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws model N(z) curves with their maxima to a PNG and an SVG file.
///
/// # Errors
/// [`Error::Io`] if a file cannot be written.
pub fn plot_model_nz(png: &Path, svg: &Path, curves: &[ModelCurve], title: &str) -> Result<()> {
    super::register_fonts();
    let size = (900, 600);
    draw_models(
        BitMapBackend::new(png, size).into_drawing_area(),
        curves,
        title,
    )
    .map_err(|e| plot_err(png, e))?;
    draw_models(
        SVGBackend::new(svg, size).into_drawing_area(),
        curves,
        title,
    )
    .map_err(|e| plot_err(svg, e))?;
    Ok(())
}
