//! `vorocosm lf`: luminosity functions, N(z) and the photometric maximum, Malmquist
//! completeness, and a catalog's N(z) beside the models.
//!
//! Magnitude flags form one family: `--mag-*` are apparent magnitudes (`--mag-bright`,
//! `--mag-faint`, `--mag-limit`), `--abs-mag-*` absolute magnitudes M − 5 log10 h
//! (`--abs-mag-bright`, `--abs-mag-faint`, `--abs-mag-star`, `--abs-mag-sun`). Φ*, Ψ* are in
//! h³ Mpc⁻³; fluxes in L_sun/Mpc².

use super::common::{self, parse_number};
use super::limits::{self, MAX_CURVE_POINTS};
use super::output::{self, OutFile};
use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand, ValueEnum};
use serde_json::json;
use std::io::Write;
use std::path::{Path, PathBuf};
use vorocosm::cosmo::lf::{LfShape, LuminosityFunction};
use vorocosm::cosmo::{malmquist, nz, sample, Cosmology};

/// Largest magnitude (apparent or absolute) accepted: |m| ≤ 100 (the Sun is −26.7, the
/// faintest detected galaxies ≈ 31).
pub const MAX_ABS_MAGNITUDE: f64 = 100.0;

/// Parses a magnitude (finite, |m| ≤ [`MAX_ABS_MAGNITUDE`]).
fn magnitude(s: &str) -> std::result::Result<f64, String> {
    let v = parse_number(s)?;
    if v.abs() > MAX_ABS_MAGNITUDE {
        return Err(format!(
            "{v:e} is not a magnitude (|m| ≤ {MAX_ABS_MAGNITUDE})"
        ));
    }
    Ok(v)
}

/// Parses a positive finite number.
fn positive(s: &str) -> std::result::Result<f64, String> {
    let v = parse_number(s)?;
    if v <= 0.0 {
        return Err(format!("must be > 0, got {v:?}"));
    }
    Ok(v)
}

/// Arguments of `vorocosm lf`.
#[derive(Args, Debug)]
pub struct LfArgs {
    #[command(subcommand)]
    cmd: LfCommand,
}

#[derive(Subcommand, Debug)]
enum LfCommand {
    /// N(z) between two apparent magnitudes (fluxes) and its photometric maximum.
    Nz(NzArgs),
    /// Malmquist completeness ε(z) for a limiting magnitude and an absolute-magnitude range.
    Completeness(CompletenessArgs),
    /// Redshift histogram of a FITS catalog beside the volume- and flux-limited models.
    SampleNz(SampleArgs),
    /// Figure of the N(z) of the paper's preset LFs for one band (PNG and SVG).
    NzFigure(FigureArgs),
}

const FIGURE_EXAMPLES: &str = "\
Examples:
  vorocosm lf nz-figure --mag-bright 15.27 --mag-faint 15.65 --figure nz.png
  vorocosm lf nz-figure --mag-bright 16.77 --mag-faint 18.40 --lfs schechter,ml,gengamma --figure nz.png --summary

Writes FILE.png and FILE.svg (the same figure). N(z) in galaxies sr⁻¹ per unit z.";

#[derive(Args, Debug)]
#[command(after_help = FIGURE_EXAMPLES)]
struct FigureArgs {
    /// Brightest apparent magnitude of the band.
    #[arg(long, value_parser = magnitude, allow_hyphen_values = true)]
    mag_bright: f64,
    /// Faintest apparent magnitude of the band.
    #[arg(long, value_parser = magnitude, allow_hyphen_values = true)]
    mag_faint: f64,
    /// Preset LFs to draw (comma-separated: schechter, ml, gengamma).
    #[arg(long, default_value = "schechter,ml")]
    lfs: String,
    /// Dimensionless Hubble parameter h (H0 = 100 h km/s/Mpc; does not change the curves).
    #[arg(long, default_value_t = 1.0, value_parser = positive, allow_hyphen_values = true)]
    hubble_h: f64,
    /// Largest redshift of the grid.
    #[arg(long, default_value_t = 0.15, value_parser = positive, allow_hyphen_values = true)]
    zmax: f64,
    /// Number of grid points (at most 100000).
    #[arg(long, default_value_t = 300, value_parser = limits::count::<3>, allow_hyphen_values = true)]
    points: usize,
    /// The figure: FILE.png, with FILE.svg written beside it.
    #[arg(long, value_name = "FILE.png")]
    figure: PathBuf,
    /// Print a JSON summary (maxima of the curves, run metadata) on stdout.
    #[arg(long)]
    summary: bool,
}

#[derive(ValueEnum, Clone, Copy, Debug)]
enum LfKind {
    /// Schechter (M*, α, Φ*); default 2dFGRS −19.79, −1.19, 1.59e-2.
    Schechter,
    /// Mass–luminosity (M*, a, c, Ψ*); default 2dFGRS −19, 1.3, 0.1, 0.4.
    Ml,
    /// Generalized gamma (M*, c, k, Ψ*); default −19, 0.1, 1/1.3, 0.4 (equals the M–L default).
    Gengamma,
}

const NZ_EXAMPLES: &str = "\
Examples:
  vorocosm lf nz --lf schechter --mag-bright 15.27 --mag-faint 15.65 --summary
  vorocosm lf nz --lf ml --mag-bright 16.77 --mag-faint 18.40 --shape-c 0.1 --out nz.csv
  vorocosm lf nz --lf gengamma --mag-bright 15 --mag-faint 16 --out - | head

Units: z dimensionless; n in galaxies sr⁻¹ per unit z; fluxes L_sun/Mpc²; M* as M* − 5 log10 h;
Φ*, Ψ* in h³ Mpc⁻³.";

#[derive(Args, Debug)]
#[command(after_help = NZ_EXAMPLES)]
struct NzArgs {
    /// Luminosity function.
    #[arg(long = "lf", value_enum)]
    lf: LfKind,
    /// Brightest apparent magnitude of the band.
    #[arg(long, value_parser = magnitude, allow_hyphen_values = true)]
    mag_bright: f64,
    /// Faintest apparent magnitude of the band.
    #[arg(long, value_parser = magnitude, allow_hyphen_values = true)]
    mag_faint: f64,
    /// Dimensionless Hubble parameter h (H0 = 100 h); N(z) and z_pos-max do not depend on it.
    #[arg(long, default_value_t = 1.0, value_parser = positive, allow_hyphen_values = true)]
    hubble_h: f64,
    /// Absolute magnitude of the sun in the band.
    #[arg(long, default_value_t = 5.33, value_parser = magnitude, allow_hyphen_values = true)]
    abs_mag_sun: f64,
    /// M* − 5 log10 h [default: the preset's].
    #[arg(long, value_parser = magnitude, allow_hyphen_values = true)]
    abs_mag_star: Option<f64>,
    /// Schechter faint-end slope α [default: −1.19].
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    alpha: Option<f64>,
    /// Schechter Φ* in h³ Mpc⁻³ [default: 1.59e-2].
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    phistar: Option<f64>,
    /// Shape c of the M–L and generalized-gamma LFs [default: 0.1].
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    shape_c: Option<f64>,
    /// Exponent a of the M–L LF [default: 1.3].
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    exponent_a: Option<f64>,
    /// Shape k of the generalized-gamma LF [default: 1/1.3].
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    shape_k: Option<f64>,
    /// Ψ* in h³ Mpc⁻³ of the M–L and generalized-gamma LFs [default: 0.4].
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    psistar: Option<f64>,
    /// Largest redshift of the grid.
    #[arg(long, default_value_t = 0.3, value_parser = positive, allow_hyphen_values = true)]
    zmax: f64,
    /// Number of grid points in (0, zmax] (at most 100000).
    #[arg(long, default_value_t = 300, value_parser = limits::count::<3>, allow_hyphen_values = true)]
    points: usize,
    /// CSV file for the curve (columns z,n); `-` for stdout.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print a JSON summary (photometric maxima, fluxes, run metadata) on stdout.
    #[arg(long)]
    summary: bool,
}

const COMPLETENESS_EXAMPLES: &str = "\
Examples:
  vorocosm lf completeness --mag-limit 19.61 --summary
  vorocosm lf completeness --mag-limit 17.77 --abs-mag-bright -23 --abs-mag-faint -18 --q0 0.5 --out eps.csv

Units: ε in percent; absolute magnitudes as M − 5 log10 h.";

#[derive(Args, Debug)]
#[command(after_help = COMPLETENESS_EXAMPLES)]
struct CompletenessArgs {
    /// Limiting apparent magnitude m_L of the catalog.
    #[arg(long, value_parser = magnitude, allow_hyphen_values = true)]
    mag_limit: f64,
    /// Brightest absolute magnitude of the LF range (M − 5 log10 h).
    #[arg(long, default_value_t = -22.0, value_parser = magnitude, allow_hyphen_values = true)]
    abs_mag_bright: f64,
    /// Faintest absolute magnitude of the LF range (M − 5 log10 h); −16 reproduces the paper's
    /// 2dFGRS z ≤ 0.0442 for m_L = 19.61.
    #[arg(long, default_value_t = -16.0, value_parser = magnitude, allow_hyphen_values = true)]
    abs_mag_faint: f64,
    /// Dimensionless Hubble parameter h (the completeness redshift does not depend on it).
    #[arg(long, default_value_t = 1.0, value_parser = positive, allow_hyphen_values = true)]
    hubble_h: f64,
    /// Use Mattig's Λ = 0 luminosity distance with this q0 instead of D = c z/H0.
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    q0: Option<f64>,
    /// Largest redshift of the curve.
    #[arg(long, default_value_t = 0.3, value_parser = positive, allow_hyphen_values = true)]
    zmax: f64,
    /// Number of points of the curve (at most 100000).
    #[arg(long, default_value_t = 300, value_parser = limits::count::<3>, allow_hyphen_values = true)]
    points: usize,
    /// CSV file for the curve (columns z,epsilon; epsilon in percent); `-` for stdout.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print a JSON summary (z_complete, z_empty, run metadata) on stdout.
    #[arg(long)]
    summary: bool,
}

const SAMPLE_EXAMPLES: &str = "\
Examples:
  vorocosm lf sample-nz --summary
  vorocosm lf sample-nz --data catalog.fits --bins 40 --figure sdss_nz.png --out sdss_nz.csv

The catalog is a FITS BINTABLE with a z column (the SDSS DR7 volume-limited sample by default).";

#[derive(Args, Debug)]
#[command(after_help = SAMPLE_EXAMPLES)]
struct SampleArgs {
    /// FITS catalog with a `z` column (first BINTABLE extension).
    #[arg(long, default_value = "../shared/data/sdss-dr7-vollim.fits")]
    data: PathBuf,
    /// Number of redshift bins on [0, max z] (at most 100000).
    #[arg(long, default_value_t = 50, value_parser = limits::count::<1>, allow_hyphen_values = true)]
    bins: usize,
    /// Bright apparent-magnitude limit of the flux-limited model (r band).
    #[arg(long, default_value_t = 14.5, value_parser = magnitude, allow_hyphen_values = true)]
    mag_bright: f64,
    /// Faint apparent-magnitude limit of the flux-limited model (SDSS main sample r ≤ 17.77).
    #[arg(long, default_value_t = sample::SDSS_MAIN_R_LIMIT, value_parser = magnitude, allow_hyphen_values = true)]
    mag_faint: f64,
    /// The figure: FILE.png, with FILE.svg written beside it.
    #[arg(long, value_name = "FILE.png")]
    figure: Option<PathBuf>,
    /// CSV of the histogram and models (z_lo,z_hi,count,volume_model,flux_model); `-` for
    /// stdout.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print a JSON summary (sample statistics, peaks, run metadata) on stdout.
    #[arg(long)]
    summary: bool,
}

/// Runs `vorocosm lf`.
pub fn run(args: LfArgs) -> Result<()> {
    match args.cmd {
        LfCommand::Nz(a) => run_nz(a),
        LfCommand::Completeness(a) => run_completeness(a),
        LfCommand::SampleNz(a) => run_sample(a),
        LfCommand::NzFigure(a) => run_figure(a),
    }
}

/// The PNG and SVG paths of `--figure FILE.png` (the SVG beside it).
fn figure_paths(p: &Path) -> Result<(PathBuf, PathBuf)> {
    match p.extension().and_then(|e| e.to_str()) {
        Some("png") | Some("svg") => Ok((p.with_extension("png"), p.with_extension("svg"))),
        _ => bail!(
            "--figure {}: name the PNG (FILE.png; FILE.svg is written beside it)",
            p.display()
        ),
    }
}

/// Refuses a run with nothing to write.
fn require_output(outs: &[(&str, &Path)], what: &str) -> Result<()> {
    if outs.is_empty() {
        bail!("nothing to write: give {what}");
    }
    Ok(())
}

/// Writes a CSV table of f64 columns (rows in `format`) to `path` (`-` = stdout), staged.
/// The one place the lf tables are written: to be replaced by the io table writer.
fn write_table(
    path: &Path,
    header: &[&str],
    rows: impl Iterator<Item = Vec<String>>,
) -> Result<()> {
    let mut w = OutFile::create(path)?;
    writeln!(w, "{}", header.join(","))?;
    for r in rows {
        writeln!(w, "{}", r.join(","))?;
    }
    w.finish()
}

fn run_figure(a: FigureArgs) -> Result<()> {
    limits::at_most(
        "--points",
        a.points,
        MAX_CURVE_POINTS,
        "a curve needs no more",
    )?;
    let (png, svg) = figure_paths(&a.figure)?;
    let mut outs = vec![
        ("--figure", png.as_path()),
        ("--figure (SVG)", svg.as_path()),
    ];
    if a.summary {
        outs.push(("--summary", Path::new("-")));
    }
    output::check_distinct(&outs, &[])?;
    let cosmo = Cosmology::euclidean(a.hubble_h)?;
    let mut curves = Vec::new();
    let mut summary = Vec::new();
    for name in a.lfs.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (lf, label) = match name {
            "schechter" => (LuminosityFunction::schechter_2dfgrs(), "Schechter 2dFGRS"),
            "ml" => (LuminosityFunction::mass_luminosity_2dfgrs(), "M–L 2dFGRS"),
            "gengamma" => (
                LuminosityFunction::generalized_gamma_2dfgrs(),
                "generalized gamma (k = 1/a)",
            ),
            other => bail!(
                "unknown LF '{}' in --lfs (use schechter, ml, gengamma)",
                limits::clip(other)
            ),
        };
        let r = nz::compute_nz(&nz::NzParams {
            lf,
            cosmo,
            mag_min: a.mag_bright,
            mag_max: a.mag_faint,
            z_max: a.zmax,
            points: a.points,
        })?;
        summary.push(json!({"lf": name, "z_pos_max_numeric": r.z_pos_max_numeric, "z_pos_max_analytic": r.z_pos_max_analytic}));
        curves.push(vorocosm::plot::nz::ModelCurve {
            label: label.to_string(),
            z: r.z,
            n: r.n,
            z_max: r.z_pos_max_numeric,
        });
    }
    if curves.is_empty() {
        bail!("--lfs is empty");
    }
    output::write_via_path(&png, |p| {
        output::write_via_path(&svg, |q| {
            vorocosm::plot::nz::plot_model_nz(p, q, &curves, "")?;
            Ok(())
        })
    })?;
    if a.summary {
        output::print_json(&json!({
            "curves": summary, "figure_png": png, "figure_svg": svg,
            "units": {"n": "galaxies per steradian per unit z"},
            "meta": common::run_meta(),
        }))?;
    }
    Ok(())
}

fn build_lf(a: &NzArgs) -> Result<LuminosityFunction> {
    let not_for = |name: &str, v: Option<f64>, lf: &str| -> Result<()> {
        if v.is_some() {
            bail!("--{name} does not apply to --lf {lf}");
        }
        Ok(())
    };
    let mut lf = match a.lf {
        LfKind::Schechter => {
            for (n, v) in [
                ("shape-c", a.shape_c),
                ("exponent-a", a.exponent_a),
                ("shape-k", a.shape_k),
                ("psistar", a.psistar),
            ] {
                not_for(n, v, "schechter")?;
            }
            let mut lf = LuminosityFunction::schechter_2dfgrs();
            if let Some(al) = a.alpha {
                lf.shape = LfShape::Schechter { alpha: al };
            }
            if let Some(p) = a.phistar {
                lf.norm = p;
            }
            lf
        }
        LfKind::Ml => {
            for (n, v) in [
                ("alpha", a.alpha),
                ("phistar", a.phistar),
                ("shape-k", a.shape_k),
            ] {
                not_for(n, v, "ml")?;
            }
            let mut lf = LuminosityFunction::mass_luminosity_2dfgrs();
            let LfShape::MassLuminosity { a: a0, c: c0 } = lf.shape else {
                unreachable!("preset is M–L")
            };
            lf.shape = LfShape::MassLuminosity {
                a: a.exponent_a.unwrap_or(a0),
                c: a.shape_c.unwrap_or(c0),
            };
            if let Some(p) = a.psistar {
                lf.norm = p;
            }
            lf
        }
        LfKind::Gengamma => {
            for (n, v) in [
                ("alpha", a.alpha),
                ("phistar", a.phistar),
                ("exponent-a", a.exponent_a),
            ] {
                not_for(n, v, "gengamma")?;
            }
            let mut lf = LuminosityFunction::generalized_gamma_2dfgrs();
            let LfShape::GeneralizedGamma { c: c0, k: k0 } = lf.shape else {
                unreachable!("preset is generalized gamma")
            };
            lf.shape = LfShape::GeneralizedGamma {
                c: a.shape_c.unwrap_or(c0),
                k: a.shape_k.unwrap_or(k0),
            };
            if let Some(p) = a.psistar {
                lf.norm = p;
            }
            lf
        }
    };
    if let Some(m) = a.abs_mag_star {
        lf.mstar = m;
    }
    lf.msun = a.abs_mag_sun;
    lf.validate()?;
    Ok(lf)
}

/// The checks shared by the curve commands: bounded points, something to write, distinct paths.
fn check_curve_outputs(points: usize, out: Option<&Path>, summary: bool) -> Result<()> {
    limits::at_most(
        "--points",
        points,
        MAX_CURVE_POINTS,
        "a curve needs no more",
    )?;
    let mut outs = Vec::new();
    if let Some(p) = out {
        outs.push(("--out", p));
    }
    if summary {
        outs.push(("--summary", Path::new("-")));
    }
    require_output(&outs, "--out FILE (the curve), --out - or --summary")?;
    output::check_distinct(&outs, &[])
}

fn run_nz(a: NzArgs) -> Result<()> {
    check_curve_outputs(a.points, a.out.as_deref(), a.summary)?;
    let lf = build_lf(&a)?;
    let cosmo = Cosmology::euclidean(a.hubble_h)?;
    let p = nz::NzParams {
        lf,
        cosmo,
        mag_min: a.mag_bright,
        mag_max: a.mag_faint,
        z_max: a.zmax,
        points: a.points,
    };
    let r = nz::compute_nz(&p)?;
    if let Some(path) = &a.out {
        write_table(
            path,
            &["z", "n"],
            r.z.iter()
                .zip(&r.n)
                .map(|(z, n)| vec![format!("{z:.10e}"), format!("{n:.10e}")]),
        )?;
    }
    if a.summary {
        output::print_json(&json!({
            "lf": lf,
            "hubble_h": a.hubble_h,
            "mag_bright": a.mag_bright,
            "mag_faint": a.mag_faint,
            "flux_min": r.flux_min,
            "flux_max": r.flux_max,
            "flux_mid": r.flux_mid,
            "z_pos_max_analytic": r.z_pos_max_analytic,
            "z_pos_max_analytic_at_flux_max": r.z_pos_max_analytic_at_flux_max,
            "z_pos_max_analytic_at_flux_min": r.z_pos_max_analytic_at_flux_min,
            "z_pos_max_numeric": r.z_pos_max_numeric,
            "n_max": r.n_max,
            "units": {"flux": "L_sun/Mpc^2", "n": "galaxies per steradian per unit z", "mstar": "M* - 5 log10 h", "norm": "h^3 Mpc^-3"},
            "zmax": a.zmax,
            "points": a.points,
            "out": a.out,
            "meta": common::run_meta(),
        }))?;
    }
    Ok(())
}

fn run_completeness(a: CompletenessArgs) -> Result<()> {
    check_curve_outputs(a.points, a.out.as_deref(), a.summary)?;
    let cosmo = match a.q0 {
        Some(q0) => Cosmology::mattig(a.hubble_h, q0)?,
        None => Cosmology::euclidean(a.hubble_h)?,
    };
    let r = malmquist::completeness_curve(
        a.mag_limit,
        a.abs_mag_bright,
        a.abs_mag_faint,
        a.zmax,
        a.points,
        &cosmo,
    )?;
    for (name, z) in [("z_complete", r.z_complete), ("z_empty", r.z_empty)] {
        if !z.is_finite() {
            bail!(
                "{name} is not finite for --mag-limit {} and the range {} .. {}: no finite redshift reaches it",
                a.mag_limit,
                a.abs_mag_bright,
                a.abs_mag_faint
            );
        }
    }
    if r.epsilon.iter().any(|e| !e.is_finite()) {
        bail!("the completeness is not finite on the grid (check --zmax and the magnitudes)");
    }
    if let Some(path) = &a.out {
        write_table(
            path,
            &["z", "epsilon"],
            r.z.iter()
                .zip(&r.epsilon)
                .map(|(z, e)| vec![format!("{z:.10e}"), format!("{e:.10e}")]),
        )?;
    }
    if a.summary {
        output::print_json(&json!({
            "mag_limit": a.mag_limit,
            "abs_mag_bright": a.abs_mag_bright,
            "abs_mag_faint": a.abs_mag_faint,
            "hubble_h": a.hubble_h,
            "distance": cosmo.distance,
            "z_complete": r.z_complete,
            "z_empty": r.z_empty,
            "units": {"abs_mag_bright": "M - 5 log10 h", "epsilon": "percent"},
            "out": a.out,
            "meta": common::run_meta(),
        }))?;
    }
    Ok(())
}

fn run_sample(a: SampleArgs) -> Result<()> {
    limits::at_most(
        "--bins",
        a.bins,
        limits::MAX_BINS,
        "a histogram needs no more",
    )?;
    let figs = a.figure.as_deref().map(figure_paths).transpose()?;
    let mut outs = Vec::new();
    if let Some((png, svg)) = &figs {
        outs.push(("--figure", png.as_path()));
        outs.push(("--figure (SVG)", svg.as_path()));
    }
    if let Some(p) = &a.out {
        outs.push(("--out", p.as_path()));
    }
    if a.summary {
        outs.push(("--summary", Path::new("-")));
    }
    require_output(&outs, "--figure FILE.png, --out FILE, --out - or --summary")?;
    output::check_distinct(&outs, &[("--data", a.data.as_path())])?;
    let t = vorocosm::io::fits::read_bintable(&a.data)
        .with_context(|| format!("reading the catalog {} (set --data)", a.data.display()))?;
    let z = t.scalar_column("z")?;
    let lf = sample::schechter_sdss_r_blanton2003();
    let s = sample::compare_sample_nz(
        &z,
        a.bins,
        &lf,
        a.mag_bright,
        a.mag_faint,
        &Cosmology::euclidean(1.0)?,
    )?;
    if let Some((png, svg)) = &figs {
        let label = format!(
            "flux-limited model {} ≤ r ≤ {} (Schechter, Blanton+03)",
            a.mag_bright, a.mag_faint
        );
        output::write_via_path(png, |p| {
            output::write_via_path(svg, |q| {
                vorocosm::plot::nz::plot_sample_nz(
                    p,
                    q,
                    &s,
                    "SDSS DR7 volume-limited sample",
                    &label,
                )?;
                Ok(())
            })
        })?;
    }
    if let Some(path) = &a.out {
        write_table(
            path,
            &["z_lo", "z_hi", "count", "volume_model", "flux_model"],
            (0..s.counts.len()).map(|i| {
                vec![
                    format!("{:.6}", s.edges[i]),
                    format!("{:.6}", s.edges[i + 1]),
                    s.counts[i].to_string(),
                    format!("{:.3}", s.volume_model[i]),
                    format!("{:.3}", s.flux_model[i]),
                ]
            }),
        )?;
    }
    if a.summary {
        output::print_json(&json!({
            "data": a.data,
            "n": s.n,
            "z_min": s.z_min,
            "z_max": s.z_max,
            "z_mean": s.z_mean,
            "bins": a.bins,
            "z_peak_data": s.z_peak_data,
            "z_peak_flux_model": s.z_peak_flux_model,
            "flux_model_lf": lf,
            "note": "a volume-limited sample is not flux-limited: the comparison with the flux-limited model is qualitative",
            "meta": common::run_meta(),
        }))?;
    }
    Ok(())
}
