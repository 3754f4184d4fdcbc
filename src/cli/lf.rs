//! `vorocosm lf`: luminosity functions, N(z) and the photometric maximum, Malmquist
//! completeness, and a catalog's N(z) beside the models.
//!
//! ```text
//! vorocosm lf nz --lf schechter|ml|gengamma --mag-min M1 --mag-max M2
//!                [--h H] [--msun MSUN] [--mstar M] [--alpha A] [--phistar P]
//!                [--c C] [--a A] [--k K] [--psistar P] [--zmax Z] [--points N] [--out nz.csv]
//! vorocosm lf completeness --mag-limit ML [--m-min M] [--m-max M] [--h H] [--zmax Z] [--q0 Q]
//!                [--points N] [--out eps.csv]
//! vorocosm lf sample-nz [--data FILE] [--bins N] [--mag-bright M] [--mag-faint M]
//!                [--out-png FILE] [--out-svg FILE] [--out FILE]
//! vorocosm lf nz-figure --mag-min M1 --mag-max M2 [--lfs schechter,ml,gengamma] [--h H]
//!                [--zmax Z] [--points N] --out-png FILE --out-svg FILE
//! ```
//! Magnitudes of LF parameters and of the completeness range are M − 5 log10 h; Φ*, Ψ* are in
//! h³ Mpc⁻³; fluxes are in L_sun/Mpc².

use super::common::parse_number;
use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand, ValueEnum};
use serde_json::json;
use std::path::PathBuf;
use vorocosm::cosmo::lf::{LfShape, LuminosityFunction};
use vorocosm::cosmo::{malmquist, nz, sample, Cosmology};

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

#[derive(Args, Debug)]
struct FigureArgs {
    /// Brightest apparent magnitude of the band.
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    mag_min: f64,
    /// Faintest apparent magnitude of the band.
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    mag_max: f64,
    /// Preset LFs to draw (comma-separated: schechter, ml, gengamma).
    #[arg(long, default_value = "schechter,ml")]
    lfs: String,
    /// Dimensionless Hubble parameter (does not change the curves).
    #[arg(long, default_value_t = 1.0, value_parser = parse_number, allow_hyphen_values = true)]
    h: f64,
    /// Largest redshift of the grid.
    #[arg(long, default_value_t = 0.15, value_parser = parse_number, allow_hyphen_values = true)]
    zmax: f64,
    /// Number of grid points.
    #[arg(long, default_value_t = 300)]
    points: usize,
    /// PNG figure.
    #[arg(long)]
    out_png: PathBuf,
    /// SVG figure.
    #[arg(long)]
    out_svg: PathBuf,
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

#[derive(Args, Debug)]
struct NzArgs {
    /// Luminosity function.
    #[arg(long = "lf", value_enum)]
    lf: LfKind,
    /// Brightest apparent magnitude of the band.
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    mag_min: f64,
    /// Faintest apparent magnitude of the band.
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    mag_max: f64,
    /// Dimensionless Hubble parameter (H0 = 100 h); N(z) and z_pos-max do not depend on it.
    #[arg(long, default_value_t = 1.0, value_parser = parse_number, allow_hyphen_values = true)]
    h: f64,
    /// Absolute magnitude of the sun in the band.
    #[arg(long, default_value_t = 5.33, value_parser = parse_number, allow_hyphen_values = true)]
    msun: f64,
    /// M* − 5 log10 h.
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    mstar: Option<f64>,
    /// Schechter faint-end slope α.
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    alpha: Option<f64>,
    /// Schechter Φ* (h³ Mpc⁻³).
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    phistar: Option<f64>,
    /// Shape c (M–L and generalized gamma).
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    c: Option<f64>,
    /// M–L exponent a.
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    a: Option<f64>,
    /// Generalized-gamma shape k.
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    k: Option<f64>,
    /// Ψ* (h³ Mpc⁻³) of the M–L and generalized-gamma LFs.
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    psistar: Option<f64>,
    /// Largest redshift of the grid.
    #[arg(long, default_value_t = 0.3, value_parser = parse_number, allow_hyphen_values = true)]
    zmax: f64,
    /// Number of grid points in (0, zmax].
    #[arg(long, default_value_t = 300)]
    points: usize,
    /// CSV file for the curve (columns z,n).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct CompletenessArgs {
    /// Limiting apparent magnitude m_L of the catalog.
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    mag_limit: f64,
    /// Brightest absolute magnitude of the LF range (M − 5 log10 h).
    #[arg(long, default_value_t = -22.0, value_parser = parse_number, allow_hyphen_values = true)]
    m_min: f64,
    /// Faintest absolute magnitude of the LF range (M − 5 log10 h); −16 reproduces the paper's
    /// 2dFGRS z ≤ 0.0442 for m_L = 19.61.
    #[arg(long, default_value_t = -16.0, value_parser = parse_number, allow_hyphen_values = true)]
    m_max: f64,
    /// Dimensionless Hubble parameter (the completeness redshift does not depend on it).
    #[arg(long, default_value_t = 1.0, value_parser = parse_number, allow_hyphen_values = true)]
    h: f64,
    /// Use Mattig's Λ = 0 luminosity distance with this q0 instead of D = c z/H0.
    #[arg(long, value_parser = parse_number, allow_hyphen_values = true)]
    q0: Option<f64>,
    /// Largest redshift of the curve.
    #[arg(long, default_value_t = 0.3, value_parser = parse_number, allow_hyphen_values = true)]
    zmax: f64,
    /// Number of points of the curve.
    #[arg(long, default_value_t = 300)]
    points: usize,
    /// CSV file for the curve (columns z,epsilon; epsilon in percent).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct SampleArgs {
    /// FITS catalog with a `z` column (first BINTABLE extension).
    #[arg(long, default_value = "../shared/data/sdss-dr7-vollim.fits")]
    data: PathBuf,
    /// Number of redshift bins on [0, max z].
    #[arg(long, default_value_t = 50)]
    bins: usize,
    /// Bright apparent-magnitude limit of the flux-limited model (r band).
    #[arg(long, default_value_t = 14.5, value_parser = parse_number, allow_hyphen_values = true)]
    mag_bright: f64,
    /// Faint apparent-magnitude limit of the flux-limited model (SDSS main sample r ≤ 17.77).
    #[arg(long, default_value_t = sample::SDSS_MAIN_R_LIMIT, value_parser = parse_number, allow_hyphen_values = true)]
    mag_faint: f64,
    /// PNG figure.
    #[arg(long)]
    out_png: Option<PathBuf>,
    /// SVG figure.
    #[arg(long)]
    out_svg: Option<PathBuf>,
    /// CSV of the histogram and models (z_lo,z_hi,count,volume_model,flux_model).
    #[arg(long)]
    out: Option<PathBuf>,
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

fn run_figure(a: FigureArgs) -> Result<()> {
    let cosmo = Cosmology::euclidean(a.h)?;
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
            other => bail!("unknown LF '{other}' in --lfs (use schechter, ml, gengamma)"),
        };
        let r = nz::compute_nz(&nz::NzParams {
            lf,
            cosmo,
            mag_min: a.mag_min,
            mag_max: a.mag_max,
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
    let title = format!("N(z) for {} ≤ m ≤ {} (M_sun = 5.33)", a.mag_min, a.mag_max);
    vorocosm::plot::nz::plot_model_nz(&a.out_png, &a.out_svg, &curves, &title)?;
    println!(
        "{}",
        serde_json::to_string_pretty(
            &json!({"curves": summary, "out_png": a.out_png, "out_svg": a.out_svg})
        )?
    );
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
            for (n, v) in [("c", a.c), ("a", a.a), ("k", a.k), ("psistar", a.psistar)] {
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
            for (n, v) in [("alpha", a.alpha), ("phistar", a.phistar), ("k", a.k)] {
                not_for(n, v, "ml")?;
            }
            let mut lf = LuminosityFunction::mass_luminosity_2dfgrs();
            let LfShape::MassLuminosity { a: a0, c: c0 } = lf.shape else {
                unreachable!("preset is M–L")
            };
            lf.shape = LfShape::MassLuminosity {
                a: a.a.unwrap_or(a0),
                c: a.c.unwrap_or(c0),
            };
            if let Some(p) = a.psistar {
                lf.norm = p;
            }
            lf
        }
        LfKind::Gengamma => {
            for (n, v) in [("alpha", a.alpha), ("phistar", a.phistar), ("a", a.a)] {
                not_for(n, v, "gengamma")?;
            }
            let mut lf = LuminosityFunction::generalized_gamma_2dfgrs();
            let LfShape::GeneralizedGamma { c: c0, k: k0 } = lf.shape else {
                unreachable!("preset is generalized gamma")
            };
            lf.shape = LfShape::GeneralizedGamma {
                c: a.c.unwrap_or(c0),
                k: a.k.unwrap_or(k0),
            };
            if let Some(p) = a.psistar {
                lf.norm = p;
            }
            lf
        }
    };
    if let Some(m) = a.mstar {
        lf.mstar = m;
    }
    lf.msun = a.msun;
    lf.validate()?;
    Ok(lf)
}

fn run_nz(a: NzArgs) -> Result<()> {
    let lf = build_lf(&a)?;
    let cosmo = Cosmology::euclidean(a.h)?;
    let p = nz::NzParams {
        lf,
        cosmo,
        mag_min: a.mag_min,
        mag_max: a.mag_max,
        z_max: a.zmax,
        points: a.points,
    };
    let r = nz::compute_nz(&p)?;
    if let Some(path) = &a.out {
        let mut w =
            csv::Writer::from_path(path).with_context(|| format!("writing {}", path.display()))?;
        w.write_record(["z", "n"])?;
        for (z, n) in r.z.iter().zip(&r.n) {
            w.write_record([format!("{z:.10e}"), format!("{n:.10e}")])?;
        }
        w.flush()
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let out = json!({
        "lf": lf,
        "h": a.h,
        "mag_min": a.mag_min,
        "mag_max": a.mag_max,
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
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}

fn run_completeness(a: CompletenessArgs) -> Result<()> {
    let cosmo = match a.q0 {
        Some(q0) => Cosmology::mattig(a.h, q0)?,
        None => Cosmology::euclidean(a.h)?,
    };
    let r = malmquist::completeness_curve(a.mag_limit, a.m_min, a.m_max, a.zmax, a.points, &cosmo)?;
    if let Some(path) = &a.out {
        let mut w =
            csv::Writer::from_path(path).with_context(|| format!("writing {}", path.display()))?;
        w.write_record(["z", "epsilon"])?;
        for (z, e) in r.z.iter().zip(&r.epsilon) {
            w.write_record([format!("{z:.10e}"), format!("{e:.10e}")])?;
        }
        w.flush()
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let out = json!({
        "mag_limit": a.mag_limit,
        "m_min": a.m_min,
        "m_max": a.m_max,
        "h": a.h,
        "distance": cosmo.distance,
        "z_complete": r.z_complete,
        "z_empty": r.z_empty,
        "units": {"m_min": "M - 5 log10 h", "epsilon": "percent"},
        "out": a.out,
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}

fn run_sample(a: SampleArgs) -> Result<()> {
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
    if let (Some(png), Some(svg)) = (&a.out_png, &a.out_svg) {
        vorocosm::plot::nz::plot_sample_nz(
            png,
            svg,
            &s,
            "SDSS DR7 volume-limited sample: N(z) and models",
            &format!(
                "flux-limited model {} ≤ r ≤ {} (Schechter, Blanton+03)",
                a.mag_bright, a.mag_faint
            ),
        )?;
    } else if a.out_png.is_some() || a.out_svg.is_some() {
        bail!("give both --out-png and --out-svg");
    }
    if let Some(path) = &a.out {
        let mut w =
            csv::Writer::from_path(path).with_context(|| format!("writing {}", path.display()))?;
        w.write_record(["z_lo", "z_hi", "count", "volume_model", "flux_model"])?;
        for i in 0..s.counts.len() {
            w.write_record([
                format!("{:.6}", s.edges[i]),
                format!("{:.6}", s.edges[i + 1]),
                s.counts[i].to_string(),
                format!("{:.3}", s.volume_model[i]),
                format!("{:.3}", s.flux_model[i]),
            ])?;
        }
        w.flush()?;
    }
    let out = json!({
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
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
