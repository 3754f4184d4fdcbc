//! Catalog figures (PNG and SVG): cone diagrams (RA vs redshift, polar), Hammer–Aitoff maps in
//! galactic coordinates (longitude increasing to the left), and N(z) histograms with a model
//! curve; and a real sample beside a mock.

use crate::catalogs::catalog::{CatalogParams, CatalogRow};
use crate::catalogs::survey::SurveyKind;
use crate::error::Result;
use crate::sections::sphere::hammer_aitoff;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

use super::plot_err;

type R = std::result::Result<(), String>;

fn s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Points of a cone diagram: (ra in degrees, redshift).
#[derive(Clone, Debug)]
pub struct ConeSet<'a> {
    /// Legend text.
    pub label: String,
    /// (ra°, z) pairs.
    pub pts: &'a [(f64, f64)],
    /// Colour.
    pub color: RGBColor,
}

fn draw_cone<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    sets: &[ConeSet],
    zmax: f64,
    title: &str,
) -> R {
    root.fill(&WHITE).map_err(s)?;
    let lim = zmax * 1.12;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(10)
        .build_cartesian_2d(-lim..lim, -lim..lim)
        .map_err(s)?;
    // Redshift circles and RA spokes (every 30°), labelled.
    let grey = RGBColor(170, 170, 170);
    let nring = 4;
    for i in 1..=nring {
        let r = zmax * i as f64 / nring as f64;
        let circle: Vec<(f64, f64)> = (0..=360)
            .map(|k| {
                let t = (k as f64).to_radians();
                (r * t.cos(), r * t.sin())
            })
            .collect();
        chart
            .draw_series(LineSeries::new(circle, grey.stroke_width(1)))
            .map_err(s)?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("z = {:.3}", r),
                (r * 0.1, r * 1.0),
                ("sans-serif", 13).into_font().color(&RGBColor(90, 90, 90)),
            )))
            .map_err(s)?;
    }
    for k in 0..12 {
        let t = (30.0 * k as f64).to_radians();
        chart
            .draw_series(LineSeries::new(
                vec![(0.0, 0.0), (zmax * t.cos(), zmax * t.sin())],
                grey.stroke_width(1),
            ))
            .map_err(s)?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{}°", 30 * k),
                (1.06 * zmax * t.cos() - 0.02 * zmax, 1.06 * zmax * t.sin()),
                ("sans-serif", 13).into_font(),
            )))
            .map_err(s)?;
    }
    for set in sets {
        let c = set.color;
        chart
            .draw_series(set.pts.iter().map(|&(ra, z)| {
                let t = ra.to_radians();
                Circle::new((z * t.cos(), z * t.sin()), 1, c.filled())
            }))
            .map_err(s)?
            .label(format!("{} ({} galaxies)", set.label, set.pts.len()))
            .legend(move |(x, y)| Circle::new((x + 8, y), 4, c.filled()));
    }
    super::draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 14).map_err(s)?;
    Ok(())
}

/// Draws a cone diagram (RA as the polar angle, redshift as the radius) to `stem.png` and
/// `stem.svg`.
///
/// # Errors
/// [`Error::Io`] if a file cannot be written.
pub fn plot_cone(stem: &Path, sets: &[ConeSet], zmax: f64, title: &str) -> Result<()> {
    plot_cones(stem, &[(title.to_string(), sets.to_vec())], zmax)
}

/// Cone diagrams side by side (one panel per entry: title and point sets), to `stem.png` and
/// `stem.svg`.
///
/// # Errors
/// [`Error::Io`] if a file cannot be written.
pub fn plot_cones(stem: &Path, panels: &[(String, Vec<ConeSet>)], zmax: f64) -> Result<()> {
    super::register_fonts();
    let (png, svg) = (stem.with_extension("png"), stem.with_extension("svg"));
    let n = panels.len().max(1);
    let size = (760 * n as u32, 760);
    let go = |root: DrawingArea<BitMapBackend, Shift>| -> R {
        for (a, (t, sets)) in root.split_evenly((1, n)).into_iter().zip(panels) {
            draw_cone(a, sets, zmax, t)?;
        }
        root.present().map_err(s)
    };
    go(BitMapBackend::new(&png, size).into_drawing_area()).map_err(|e| plot_err(&png, e))?;
    let go = |root: DrawingArea<SVGBackend, Shift>| -> R {
        for (a, (t, sets)) in root.split_evenly((1, n)).into_iter().zip(panels) {
            draw_cone(a, sets, zmax, t)?;
        }
        root.present().map_err(s)
    };
    go(SVGBackend::new(&svg, size).into_drawing_area()).map_err(|e| plot_err(&svg, e))?;
    Ok(())
}

/// Hammer–Aitoff coordinates with the longitude increasing to the left (astronomical maps):
/// l ∈ [0°, 360°) is shown as −(l wrapped to (−180°, 180°]).
pub fn hammer_aitoff_sky(l_deg: f64, b_deg: f64) -> (f64, f64) {
    let mut l = l_deg;
    if l > 180.0 {
        l -= 360.0;
    }
    hammer_aitoff(-l.to_radians(), b_deg.to_radians())
}

/// Points of a sky map: (l°, b°).
#[derive(Clone, Debug)]
pub struct SkySet<'a> {
    /// Legend text.
    pub label: String,
    /// (l°, b°) pairs.
    pub pts: &'a [(f64, f64)],
    /// Colour.
    pub color: RGBColor,
}

fn draw_sky<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, sets: &[SkySet], title: &str) -> R {
    root.fill(&WHITE).map_err(s)?;
    let x = 2.0 * std::f64::consts::SQRT_2 * 1.03;
    let y = std::f64::consts::SQRT_2 * 1.12;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(10)
        .build_cartesian_2d(-x..x, -y..y)
        .map_err(s)?;
    let grey = RGBColor(170, 170, 170);
    for b in (-60..=60).step_by(30) {
        let line: Vec<(f64, f64)> = (-180..=180)
            .map(|l| hammer_aitoff_sky(l as f64, b as f64))
            .collect();
        chart
            .draw_series(LineSeries::new(line, grey.stroke_width(1)))
            .map_err(s)?;
    }
    for l in (-180..=180).step_by(60) {
        let line: Vec<(f64, f64)> = (-90..=90)
            .map(|b| hammer_aitoff_sky(l as f64, b as f64))
            .collect();
        chart
            .draw_series(LineSeries::new(line, grey.stroke_width(1)))
            .map_err(s)?;
        if l > -180 && l < 180 {
            let (px, py) = hammer_aitoff_sky(l as f64, 0.0);
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{}°", (l + 360) % 360),
                    (px, py - 0.08),
                    ("sans-serif", 13).into_font(),
                )))
                .map_err(s)?;
        }
    }
    for set in sets {
        let c = set.color;
        chart
            .draw_series(
                set.pts
                    .iter()
                    .map(|&(l, b)| Circle::new(hammer_aitoff_sky(l, b), 1, c.filled())),
            )
            .map_err(s)?
            .label(format!("{} ({} galaxies)", set.label, set.pts.len()))
            .legend(move |(x, y)| Circle::new((x + 8, y), 4, c.filled()));
    }
    super::draw_legend(&mut chart, SeriesLabelPosition::LowerRight, 14).map_err(s)?;
    root.present().map_err(s)?;
    Ok(())
}

/// Draws a Hammer–Aitoff map in galactic coordinates to `stem.png` and `stem.svg`.
///
/// # Errors
/// [`Error::Io`] if a file cannot be written.
pub fn plot_sky(stem: &Path, sets: &[SkySet], title: &str) -> Result<()> {
    plot_skies(stem, &[(title.to_string(), sets.to_vec())])
}

/// Hammer–Aitoff maps stacked vertically (one panel per entry), to `stem.png` and `stem.svg`.
///
/// # Errors
/// [`Error::Io`] if a file cannot be written.
pub fn plot_skies(stem: &Path, panels: &[(String, Vec<SkySet>)]) -> Result<()> {
    super::register_fonts();
    let (png, svg) = (stem.with_extension("png"), stem.with_extension("svg"));
    let n = panels.len().max(1);
    let size = (1000, 540 * n as u32);
    let go = |root: DrawingArea<BitMapBackend, Shift>| -> R {
        for (a, (t, sets)) in root.split_evenly((n, 1)).into_iter().zip(panels) {
            draw_sky(a, sets, t)?;
        }
        root.present().map_err(s)
    };
    go(BitMapBackend::new(&png, size).into_drawing_area()).map_err(|e| plot_err(&png, e))?;
    let go = |root: DrawingArea<SVGBackend, Shift>| -> R {
        for (a, (t, sets)) in root.split_evenly((n, 1)).into_iter().zip(panels) {
            draw_sky(a, sets, t)?;
        }
        root.present().map_err(s)
    };
    go(SVGBackend::new(&svg, size).into_drawing_area()).map_err(|e| plot_err(&svg, e))?;
    Ok(())
}

/// A redshift histogram (step line with √N bars) for [`plot_nz_hist`].
#[derive(Clone, Debug)]
pub struct NzHist {
    /// Legend text.
    pub label: String,
    /// Counts per bin.
    pub counts: Vec<f64>,
    /// Colour.
    pub color: RGBColor,
}

/// A model curve (expected counts per bin at the bin centres) for [`plot_nz_hist`].
#[derive(Clone, Debug)]
pub struct NzModel {
    /// Legend text.
    pub label: String,
    /// Expected counts per bin.
    pub counts: Vec<f64>,
    /// Colour.
    pub color: RGBColor,
}

fn draw_nz<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    edges: &[f64],
    hs: &[NzHist],
    ms: &[NzModel],
    title: &str,
) -> R {
    root.fill(&WHITE).map_err(s)?;
    let ymax = hs
        .iter()
        .flat_map(|h| h.counts.iter().map(|&c| c + c.sqrt()))
        .chain(ms.iter().flat_map(|m| m.counts.iter().copied()))
        .fold(1.0f64, f64::max)
        * 1.1;
    let xmax = *edges.last().unwrap_or(&1.0);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..xmax, 0.0..ymax)
        .map_err(s)?;
    chart
        .configure_mesh()
        .x_desc("redshift z")
        .y_desc("galaxies per bin")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()
        .map_err(s)?;
    let centres: Vec<f64> = edges.windows(2).map(|e| 0.5 * (e[0] + e[1])).collect();
    for h in hs {
        let c = h.color;
        let mut steps = Vec::new();
        for (i, &v) in h.counts.iter().enumerate() {
            steps.push((edges[i], v));
            steps.push((edges[i + 1], v));
        }
        chart
            .draw_series(LineSeries::new(steps, c.stroke_width(2)))
            .map_err(s)?
            .label(h.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        chart
            .draw_series(centres.iter().zip(&h.counts).map(|(&x, &v)| {
                PathElement::new(
                    vec![(x, v - v.sqrt()), (x, v + v.sqrt())],
                    c.stroke_width(1),
                )
            }))
            .map_err(s)?;
    }
    for m in ms {
        let c = m.color;
        chart
            .draw_series(DashedLineSeries::new(
                centres.iter().copied().zip(m.counts.iter().copied()),
                7,
                4,
                c.stroke_width(2),
            ))
            .map_err(s)?
            .label(m.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 14).map_err(s)?;
    root.present().map_err(s)?;
    Ok(())
}

/// Draws redshift histograms with model curves to `stem.png` and `stem.svg`.
///
/// # Errors
/// [`Error::Io`] if a file cannot be written.
pub fn plot_nz_hist(
    stem: &Path,
    edges: &[f64],
    hs: &[NzHist],
    ms: &[NzModel],
    title: &str,
) -> Result<()> {
    super::register_fonts();
    let (png, svg) = (stem.with_extension("png"), stem.with_extension("svg"));
    draw_nz(
        BitMapBackend::new(&png, (900, 600)).into_drawing_area(),
        edges,
        hs,
        ms,
        title,
    )
    .map_err(|e| plot_err(&png, e))?;
    draw_nz(
        SVGBackend::new(&svg, (900, 600)).into_drawing_area(),
        edges,
        hs,
        ms,
        title,
    )
    .map_err(|e| plot_err(&svg, e))?;
    Ok(())
}

/// Histogram of `z` in `bins` equal bins on [0, zmax]: (edges, counts).
pub fn histogram(z: &[f64], bins: usize, zmax: f64) -> (Vec<f64>, Vec<f64>) {
    let edges: Vec<f64> = (0..=bins).map(|i| zmax * i as f64 / bins as f64).collect();
    let mut c = vec![0.0; bins];
    for &x in z {
        if x >= 0.0 && x <= zmax {
            c[((x / zmax * bins as f64) as usize).min(bins - 1)] += 1.0;
        }
    }
    (edges, c)
}

/// The expected counts per bin of a model density `n(z)` (any normalisation), scaled to
/// `total` galaxies on the bins (Simpson's rule on each bin).
pub fn model_counts<F: Fn(f64) -> f64>(edges: &[f64], total: f64, n: F) -> Vec<f64> {
    let raw: Vec<f64> = edges
        .windows(2)
        .map(|e| (e[1] - e[0]) / 6.0 * (n(e[0]) + 4.0 * n(0.5 * (e[0] + e[1])) + n(e[1])))
        .collect();
    let sum: f64 = raw.iter().sum();
    raw.iter()
        .map(|&r| if sum > 0.0 { r * total / sum } else { 0.0 })
        .collect()
}

/// The standard figures of a catalog in `dir`: `cone` (slice surveys and boxes), `sky`
/// (Hammer–Aitoff, galactic) and `nz` (histogram with the model: the photometric N(z) of the
/// band when there is photometry, else a homogeneous population ∝ D² dD/dz).
///
/// # Errors
/// [`Error::Io`] if a file cannot be written.
pub fn plot_catalog_figures(dir: &Path, rows: &[CatalogRow], cp: &CatalogParams) -> Result<()> {
    let zmax = rows
        .iter()
        .map(|r| r.redshift)
        .fold(0.0f64, f64::max)
        .max(1e-6);
    let name = cp.survey.kind.name();
    let red = RGBColor(200, 40, 40);
    let blue = RGBColor(30, 90, 200);
    if matches!(
        cp.survey.kind,
        SurveyKind::TwoDfgrs | SurveyKind::Cfa2 | SurveyKind::Box
    ) {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.dec.abs() <= 3.0)
            .map(|r| (r.ra, r.redshift))
            .collect();
        plot_cone(
            &dir.join("cone"),
            &[ConeSet {
                label: format!("mock {name}, |dec| ≤ 3°"),
                pts: &pts,
                color: red,
            }],
            zmax,
            &format!("Cone diagram: RA vs redshift ({name})"),
        )?;
    }
    let lb: Vec<(f64, f64)> = rows.iter().map(|r| (r.l, r.b)).collect();
    plot_sky(
        &dir.join("sky"),
        &[SkySet {
            label: format!("mock {name}"),
            pts: &lb,
            color: blue,
        }],
        &format!("Hammer–Aitoff, galactic (l, b): {name}"),
    )?;
    let z: Vec<f64> = rows.iter().map(|r| r.redshift).collect();
    let (edges, counts) = histogram(&z, 40, zmax);
    let model = match &cp.photometry {
        Some(p) => {
            let (f1, f2) = p.flux_range();
            let c = crate::cosmo::Cosmology::euclidean(cp.cosmology.h)?;
            let lf = p.lf;
            let mc = model_counts(&edges, z.len() as f64, |x| {
                crate::cosmo::nz::n_z_closed_form(&lf, x, f1, f2, &c).unwrap_or(0.0)
            });
            NzModel {
                label: "paper's N(z) for the band (eq. integrale_schechter)".into(),
                counts: mc,
                color: red,
            }
        }
        None => {
            let cs = &cp.cosmology;
            let h = 1e-6 * zmax.max(1e-3);
            let mc = model_counts(&edges, z.len() as f64, |x| {
                let d = cs.comoving_distance(x);
                let dd = (cs.comoving_distance(x + h) - cs.comoving_distance((x - h).max(0.0)))
                    / (x + h - (x - h).max(0.0));
                d * d * dd
            });
            NzModel {
                label: "homogeneous population (∝ D² dD/dz)".into(),
                counts: mc,
                color: red,
            }
        }
    };
    plot_nz_hist(
        &dir.join("nz"),
        &edges,
        &[NzHist {
            label: format!("mock {name} ({} galaxies)", z.len()),
            counts,
            color: BLACK,
        }],
        &[model],
        &format!("Redshift distribution: {name}"),
    )
}
