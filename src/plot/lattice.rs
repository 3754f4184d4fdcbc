//! Figures of the lattice validation: error against pixels (log–log), the area histograms of
//! both methods with f_A, and one cut drawn both ways side by side. Each as PNG and SVG.

use super::register_fonts;
use crate::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

use super::COLORS;

use super::plot_err;

/// A figure drawable on any backend.
trait Figure {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String>;
}

fn both<F: Figure>(stem: &Path, size: (u32, u32), fig: &F) -> Result<Vec<PathBuf>> {
    register_fonts();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        fig.draw(&root).map_err(|e| plot_err(&png, e))?;
    }
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        fig.draw(&root).map_err(|e| plot_err(&svg, e))?;
    }
    Ok(vec![png, svg])
}

/// A named series of (pixels, error) points, with an optional fitted power law `(order, coef)`
/// drawn as a dashed line `coef·x^{−order}`.
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorSeries {
    /// Legend label.
    pub label: String,
    /// Points.
    pub points: Vec<(f64, f64)>,
    /// Fitted `(order, coefficient)`.
    pub fit: Option<(f64, f64)>,
}

struct Conv<'a>(&'a [ErrorSeries], &'a str);

impl Figure for Conv<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let pts = self
            .0
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.1 > 0.0);
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, 0.0f64, f64::MAX, 0.0f64);
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if x1 <= 0.0 {
            return Err("no positive points".into());
        }
        let mut chart = ChartBuilder::on(root)
            .margin(14)
            .x_label_area_size(50)
            .y_label_area_size(80)
            // x in log10 on a linear axis, so that the labels can be the pixel values.
            .build_cartesian_2d(
                (x0 / 1.2).log10()..(x1 * 1.2).log10(),
                (y0 / 2.0..y1 * 2.0).log_scale(),
            )
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("pixels per axis")
            .y_desc(self.1)
            .x_labels(8)
            .x_label_formatter(&|v| format!("{:.0}", 10f64.powf(*v)))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .label_style(("sans-serif", 17))
            .draw()
            .map_err(|e| e.to_string())?;
        for (k, s) in self.0.iter().enumerate() {
            let c = COLORS[k % COLORS.len()];
            let p: Vec<(f64, f64)> = s
                .points
                .iter()
                .filter(|p| p.1 > 0.0)
                .map(|&(x, y)| (x.log10(), y))
                .collect();
            chart
                .draw_series(LineSeries::new(p.clone(), c.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(s.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
            chart
                .draw_series(p.iter().map(|&q| Circle::new(q, 4, c.filled())))
                .map_err(|e| e.to_string())?;
            if let Some((order, coef)) = s.fit {
                let xs: Vec<f64> = (0..=40)
                    .map(|i| x0 * (x1 / x0).powf(i as f64 / 40.0))
                    .collect();
                // Dashes: every other segment.
                for w in xs.windows(2).step_by(2) {
                    let seg: Vec<(f64, f64)> = w
                        .iter()
                        .map(|&x| (x.log10(), coef * x.powf(-order)))
                        .collect();
                    chart
                        .draw_series(LineSeries::new(seg, c.stroke_width(1)))
                        .map_err(|e| e.to_string())?;
                }
            }
        }
        super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 16)
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
        Ok(())
    }
}

/// Writes `stem.png` and `stem.svg`: errors against pixels on log–log axes, fitted power laws
/// dashed.
pub fn plot_convergence(stem: &Path, series: &[ErrorSeries], ylabel: &str) -> Result<Vec<PathBuf>> {
    let c = Conv(series, ylabel);
    both(stem, (900, 640), &c)
}

/// Two area samples (λ^{−2/3}) as step histograms over common bins, with a model density.
#[derive(Clone, Debug)]
pub struct TwoHistograms<'a> {
    /// (label, sample) pairs.
    pub samples: [(&'a str, &'a [f64]); 2],
    /// Model density points (x, f(x)) and its label.
    pub model: (&'a str, Vec<(f64, f64)>),
    /// Bins.
    pub bins: usize,
    /// Upper end of the range.
    pub xmax: f64,
    /// x-axis label.
    pub xlabel: &'a str,
}

impl Figure for TwoHistograms<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let w = self.xmax / self.bins as f64;
        let dens: Vec<Vec<f64>> = self
            .samples
            .iter()
            .map(|(_, s)| {
                let mut c = vec![0.0; self.bins];
                for &x in s.iter() {
                    let b = (x / w) as usize;
                    if b < self.bins {
                        c[b] += 1.0;
                    }
                }
                let n = s.len().max(1) as f64;
                c.iter().map(|v| v / (n * w)).collect()
            })
            .collect();
        let ymax = dens
            .iter()
            .flatten()
            .copied()
            .chain(self.model.1.iter().map(|p| p.1))
            .fold(0.0f64, f64::max)
            * 1.1;
        let mut chart = ChartBuilder::on(root)
            .margin(14)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..self.xmax, 0.0..ymax)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(self.xlabel)
            .y_desc("frequency density")
            .label_style(("sans-serif", 17))
            .draw()
            .map_err(|e| e.to_string())?;
        for (k, ((label, s), d)) in self.samples.iter().zip(&dens).enumerate() {
            let c = COLORS[k % COLORS.len()];
            let mut steps = vec![(0.0, 0.0)];
            for (i, &v) in d.iter().enumerate() {
                steps.push((i as f64 * w, v));
                steps.push(((i + 1) as f64 * w, v));
            }
            chart
                .draw_series(LineSeries::new(steps, c.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(format!("{label} ({} polygons)", s.len()))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        chart
            .draw_series(LineSeries::new(self.model.1.clone(), BLACK.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(self.model.0)
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
        super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 16)
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
        Ok(())
    }
}

/// Writes `stem.png` and `stem.svg`: two area histograms with the model density.
pub fn plot_two_histograms(stem: &Path, h: &TwoHistograms<'_>) -> Result<Vec<PathBuf>> {
    both(stem, (900, 640), h)
}

/// One cut drawn both ways: the exact polygons (in-plane coordinates, filled by cell) and the
/// lattice pixels (filled by label, face pixels dark), over the window `[u0,u1]×[v0,v1]`.
#[derive(Clone, Debug)]
pub struct CutFigure {
    /// Exact polygons: (cell, in-plane vertices).
    pub polygons: Vec<(u32, Vec<(f64, f64)>)>,
    /// Pixels: (in-plane centre, label, face).
    pub pixels: Vec<((f64, f64), u32, bool)>,
    /// Pixel size.
    pub delta: f64,
    /// Window.
    pub window: [f64; 4],
    /// Panel captions.
    pub captions: [String; 2],
}

fn cell_color(c: u32) -> RGBColor {
    let h = (c as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40;
    let f = |s: u64| 150 + ((h >> s) & 0x5f) as u8;
    RGBColor(f(0), f(8), f(16))
}

impl Figure for CutFigure {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let [u0, u1, v0, v1] = self.window;
        let panels = root.split_evenly((1, 2));
        for (k, area) in panels.iter().enumerate() {
            let mut chart = ChartBuilder::on(area)
                .caption(&self.captions[k], ("sans-serif", 20))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(55)
                .build_cartesian_2d(u0..u1, v0..v1)
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .disable_mesh()
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(|e| e.to_string())?;
            if k == 0 {
                for (c, poly) in &self.polygons {
                    chart
                        .draw_series(std::iter::once(Polygon::new(
                            poly.clone(),
                            cell_color(*c).filled(),
                        )))
                        .map_err(|e| e.to_string())?;
                    let mut ring = poly.clone();
                    if let Some(&f) = poly.first() {
                        ring.push(f);
                    }
                    chart
                        .draw_series(LineSeries::new(ring, BLACK.stroke_width(1)))
                        .map_err(|e| e.to_string())?;
                }
            } else {
                let h = 0.5 * self.delta;
                chart
                    .draw_series(self.pixels.iter().map(|&((u, v), c, face)| {
                        let col = if face {
                            RGBColor(30, 30, 30)
                        } else {
                            cell_color(c)
                        };
                        Rectangle::new([(u - h, v - h), (u + h, v + h)], col.filled())
                    }))
                    .map_err(|e| e.to_string())?;
            }
        }
        root.present().map_err(|e| e.to_string())?;
        Ok(())
    }
}

/// Writes `stem.png` and `stem.svg`: the cut drawn both ways, side by side.
pub fn plot_cut(stem: &Path, f: &CutFigure) -> Result<Vec<PathBuf>> {
    both(stem, (1400, 700), f)
}
