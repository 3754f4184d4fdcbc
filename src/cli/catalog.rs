//! `vorocosm catalog`: mock galaxy catalogs on the exact faces, edges or vertices, seen by an
//! observer through a survey geometry and a photometric selection.

use super::common::{NumList, SeedDomainArgs};
use anyhow::{bail, Context};
use std::path::PathBuf;
use std::time::Instant;
use vorocosm::catalogs::catalog::{
    catalog_columns, collect_catalog, encode_catalog_row, visit_catalog_with, CatalogParams,
    CatalogRow, RedshiftAcc,
};
use vorocosm::catalogs::mags::{Photometry, Route, DEFAULT_ABS_MAX, DEFAULT_ABS_MIN};
use vorocosm::catalogs::real::{cell_on_boundary, read_columns};
use vorocosm::catalogs::sample::{mix, Amount, SampleParams, Structure, MIN_PIECE_CELLS};
use vorocosm::catalogs::survey::{Survey, SurveyKind};
use vorocosm::cells::{Order, Selection};
use vorocosm::cosmo::LuminosityFunction;
use vorocosm::io::table::{Column, Dtype, Metadata, TableFormat, TableWriter};

/// Mock galaxy catalogs on the Voronoi structure.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  vorocosm catalog --poisson 20000 --side 500 --galaxies 200000 --out mock.csv --summary
  vorocosm catalog --poisson 137998 --side 1583 --survey 2dfgrs --density 0.02 \\
      --lf schechter --mag-max 19.45 --out 2df.ecsv --plot-dir plots
  vorocosm catalog --poisson 5000 --side 200 --on edges --thick 0.8 --density 1 --out e.fits
  vorocosm catalog --seeds ../shared/data/sdss-dr7-vollim.fits --sky ra,dec,z \\
      --survey sdss --volumes sdss-cells.csv --summary")]
pub struct CatalogArgs {
    #[command(flatten)]
    pub sd: SeedDomainArgs,
    /// Survey geometry: box (the analysis box), 2dfgrs (two 75°×3° slices), cfa2 (130°×6°,
    /// m ≤ 16.5), rc3 (all sky minus the Zone of Avoidance), sdss (the DR7 footprint of
    /// --footprint).
    #[arg(long, value_name = "NAME", default_value = "box")]
    pub survey: String,
    /// Observer position (default: the centre of the box); must lie in the box.
    #[arg(long, value_name = "x,y,z", allow_hyphen_values = true)]
    pub observer: Option<NumList>,
    /// Structure carrying the galaxies.
    #[arg(long, value_name = "faces|edges|vertices", default_value = "faces")]
    pub on: String,
    /// Mean galaxies per unit area (faces), length (edges) or per vertex.
    #[arg(
        long,
        value_name = "D",
        conflicts_with = "galaxies",
        allow_hyphen_values = true
    )]
    pub density: Option<f64>,
    /// Exactly N galaxies on the structure of the reported cells (multinomial), before the
    /// survey and photometric cuts. (Neither --density nor --galaxies: only --volumes.)
    #[arg(long, value_name = "N", value_parser = super::limits::count_u64::<0>, allow_hyphen_values = true)]
    pub galaxies: Option<u64>,
    /// Thick structures: Gaussian offset σ (length unit) across faces / around edges and
    /// vertices.
    #[arg(
        long,
        value_name = "SIGMA",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub thick: f64,
    /// Also sample the faces (edges, vertices) lying on the box walls.
    #[arg(long)]
    pub walls: bool,
    /// Luminosity function for the photometric selection: schechter, ml or gengamma (the
    /// paper's 2dFGRS parameters).
    #[arg(long, value_name = "schechter|ml|gengamma")]
    pub lf: Option<String>,
    /// Brightest apparent magnitude kept (default 0). Also `--mag-bright`, the spelling of
    /// `vorocosm lf`.
    #[arg(
        long,
        value_name = "M",
        visible_alias = "mag-bright",
        allow_hyphen_values = true
    )]
    pub mag_min: Option<f64>,
    /// Faintest apparent magnitude kept (default: the survey's limit: 2dfgrs 19.45, cfa2 16.5,
    /// rc3 15.5; required otherwise). Also `--mag-faint`.
    #[arg(
        long,
        value_name = "M",
        visible_alias = "mag-faint",
        allow_hyphen_values = true
    )]
    pub mag_max: Option<f64>,
    /// Brightest absolute magnitude M − 5 log10 h of the drawn luminosities. Also
    /// `--abs-mag-bright` (the spelling of `vorocosm lf`).
    #[arg(
        long,
        value_name = "M",
        default_value_t = DEFAULT_ABS_MIN,
        visible_alias = "abs-mag-bright",
        allow_hyphen_values = true
    )]
    pub abs_min: f64,
    /// Faintest absolute magnitude M − 5 log10 h of the drawn luminosities. Also
    /// `--abs-mag-faint`.
    #[arg(
        long,
        value_name = "M",
        default_value_t = DEFAULT_ABS_MAX,
        visible_alias = "abs-mag-faint",
        allow_hyphen_values = true
    )]
    pub abs_max: f64,
    /// Photometric route: physical (luminosity per galaxy, flux cut) or paper (N(z) extraction,
    /// needs --target).
    #[arg(long, value_name = "physical|paper", default_value = "physical")]
    pub select: String,
    /// Galaxies to keep on average with --select paper.
    #[arg(long, value_name = "N")]
    pub target: Option<usize>,
    /// Largest redshift of the survey (default: 2dfgrs 0.2, cfa2 0.05, rc3 0.14).
    #[arg(long, value_name = "Z")]
    pub zmax: Option<f64>,
    /// RC3: half-width of the Zone of Avoidance in galactic latitude (degrees; 0 = none).
    #[arg(long, value_name = "DEG", default_value_t = 10.0)]
    pub zoa: f64,
    /// RC3: the paper's latitude weighting N_i = M ΔΩ_i in bands of this width (degrees).
    #[arg(long, value_name = "DEG")]
    pub lat_bands: Option<f64>,
    /// Keep only the radio sources: each galaxy with probability p_rs (the paper: 0.09).
    #[arg(long, value_name = "P")]
    pub radio: Option<f64>,
    /// Real catalog whose ra/dec/z give the sdss footprint (columns ra, dec, z).
    #[arg(
        long,
        value_name = "FILE",
        default_value = "../shared/data/sdss-dr7-vollim.fits"
    )]
    pub footprint: PathBuf,
    /// RNG seed of the sampling (default: derived from --seed).
    #[arg(long, value_name = "S")]
    pub sample_seed: Option<u64>,
    /// Catalog table (.csv, .ecsv or .fits; see --format).
    #[arg(long, value_name = "catalog.csv")]
    pub out: Option<PathBuf>,
    /// Table format of --out and --volumes: csv, ecsv or fits [default: from the extension].
    #[arg(long, value_name = "csv|ecsv|fits")]
    pub format: Option<TableFormat>,
    /// Per-cell table of the seeds (real galaxies): id, x, y, z, volume, boundary flag
    /// (.csv, .ecsv or .fits).
    #[arg(long, value_name = "cells.csv")]
    pub volumes: Option<PathBuf>,
    /// Write figures (cone diagram, Hammer–Aitoff map, N(z)) as PNG and SVG here.
    #[arg(long, value_name = "DIR")]
    pub plot_dir: Option<PathBuf>,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    pub summary: bool,
}

fn lf_named(s: &str) -> anyhow::Result<LuminosityFunction> {
    Ok(match s.trim().to_ascii_lowercase().as_str() {
        "schechter" => LuminosityFunction::schechter_2dfgrs(),
        "ml" | "mass-luminosity" => LuminosityFunction::mass_luminosity_2dfgrs(),
        "gengamma" | "generalized-gamma" => LuminosityFunction::generalized_gamma_2dfgrs(),
        o => bail!("unknown luminosity function '{o}' (expected schechter, ml or gengamma)"),
    })
}

/// Runs the sub-command.
pub fn run(a: CatalogArgs) -> anyhow::Result<()> {
    let pool = super::common::pool()?;
    let threads = pool.current_num_threads();
    pool.install(|| run_in_pool(a, threads))
}

/// Bytes one galaxy takes while it is held (its sampled record, its catalogue row and its
/// encoded text row, with vector growth slack).
const BYTES_PER_GALAXY_HELD: u64 = 2
    * (std::mem::size_of::<vorocosm::catalogs::sample::Galaxy>()
        + 2 * std::mem::size_of::<CatalogRow>()
        + 128) as u64;

/// [`SampleParams::max_in_memory`] and [`SampleParams::cache_bytes`] for this run, from the
/// memory left after the tessellation's `need`: a quarter of it (at most the library's
/// default) for a fixed-total run's first-pass cache, the rest over the bytes of a held
/// galaxy. An in-memory route holds the whole catalogue once; a streaming run holds one cell's
/// galaxies per worker thread plus a piece of up to [`MIN_PIECE_CELLS`] cells' rows waiting to
/// be written. No limit detected: the library's defaults.
fn galaxies_in_memory(
    need: &super::limits::MemoryNeed,
    in_memory: bool,
    threads: usize,
) -> (u64, u64) {
    let Some(lim) = super::limits::memory_limit(super::global().max_memory) else {
        return (
            vorocosm::catalogs::sample::DEFAULT_MAX_IN_MEMORY,
            vorocosm::catalogs::sample::FIXED_TOTAL_CACHE_BYTES as u64,
        );
    };
    let free = lim.bytes.saturating_sub(need.total());
    let cache = (free / 4).min(vorocosm::catalogs::sample::FIXED_TOTAL_CACHE_BYTES as u64);
    let held = if in_memory {
        1
    } else {
        (MIN_PIECE_CELLS + threads) as u64
    };
    let galaxies = ((free - cache) / (BYTES_PER_GALAXY_HELD * held)).clamp(1, u32::MAX as u64);
    (galaxies, cache)
}

/// The run's metadata (io Metadata: version, command, RNG seed, domain, amplify, length unit)
/// with the catalog's own keys, for the table headers and the summary.
fn catalog_meta(
    a: &CatalogArgs,
    t: &vorocosm::cells::Tessellation,
    cp: &CatalogParams,
    id_column: Option<&str>,
) -> Metadata {
    let mut m = super::common::metadata(&a.sd, t)
        .rng_seed(a.sd.seed)
        .with("seeds", seeds_desc(&a.sd))
        .with("sample_seed", cp.sample.seed)
        .with("cosmology", cp.cosmology.describe())
        .with("survey", cp.survey.kind.name())
        .with("observer", cp.survey.observer)
        .with("structure", cp.sample.on.name())
        .with("amount", format!("{:?}", cp.sample.amount))
        .with("thick", cp.sample.thick)
        .with(
            "photometry",
            cp.photometry
                .map(|p| serde_json::to_string(&p).unwrap_or_default())
                .unwrap_or_else(|| "none".into()),
        )
        .with(
            "frame",
            "box axes = equatorial (ICRS): +x ra=0 dec=0, +z north celestial pole",
        );
    if let Some(c) = id_column {
        m = m.with("id_column", c);
    }
    m
}

fn seeds_desc(sd: &SeedDomainArgs) -> String {
    if let Some(p) = &sd.seeds {
        format!(
            "file {}{}",
            p.display(),
            sd.sky
                .as_ref()
                .map(|s| format!(" (sky {s})"))
                .unwrap_or_default()
        )
    } else if let Some(n) = sd.poisson {
        format!("poisson {n}")
    } else if let Some(l) = sd.lattice {
        format!("lattice {l:?} per side {:?}", sd.per_side)
    } else {
        "none".into()
    }
}

fn run_in_pool(a: CatalogArgs, threads: usize) -> anyhow::Result<()> {
    let start = Instant::now();
    let kind: SurveyKind = a.survey.parse().map_err(anyhow::Error::msg)?;
    let on: Structure = a.on.parse().map_err(anyhow::Error::msg)?;
    let route: Route = a.select.parse().map_err(anyhow::Error::msg)?;
    // Validate everything before any file is created.
    if a.out.is_none() && a.volumes.is_none() && !a.summary && a.plot_dir.is_none() {
        bail!("nothing to do: give --out, --volumes, --plot-dir or --summary");
    }
    for p in [&a.out, &a.volumes].into_iter().flatten() {
        TableFormat::resolve(p, super::output::table_format(p, a.format))?;
    }
    if !(a.thick.is_finite() && a.thick >= 0.0) {
        bail!("--thick must be ≥ 0, got {}", a.thick);
    }
    if let Some(d) = a.density {
        if !(d.is_finite() && d > 0.0) {
            bail!("--density must be positive, got {d}");
        }
    }
    let amount = match (a.density, a.galaxies) {
        (Some(d), _) => Amount::Density(d),
        (None, Some(n)) => Amount::Total(n),
        (None, None) if a.volumes.is_some() => Amount::Total(0),
        (None, None) => bail!("give --density D or --galaxies N"),
    };
    let cosmology = a.sd.sky_cosmology()?;
    let unit = if cosmology.h == 1.0 { "Mpc/h" } else { "Mpc" };
    let photometry = match &a.lf {
        Some(name) => {
            let mag_max = a
                .mag_max
                .or(kind.default_mag_max())
                .context("--lf needs --mag-max M (this survey has no default limit)")?;
            let p = Photometry {
                lf: lf_named(name)?,
                abs_min: a.abs_min,
                abs_max: a.abs_max,
                mag_min: a.mag_min.unwrap_or(0.0),
                mag_max,
                route,
            };
            p.validate()?;
            Some(p)
        }
        None => {
            if a.mag_min.is_some() || a.mag_max.is_some() {
                bail!("--mag-min/--mag-max need --lf");
            }
            None
        }
    };
    if route == Route::Paper && photometry.is_none() {
        bail!("--select paper needs --lf");
    }
    if route == Route::Paper && a.target.is_none() {
        bail!("--select paper needs --target N");
    }
    if a.lat_bands.is_some() && kind != SurveyKind::Rc3 {
        bail!("--lat-bands applies to --survey rc3");
    }
    let need = a.sd.memory_need()?;
    super::common::check_memory(&need)?;
    let in_memory = (route == Route::Paper && photometry.is_some()) || a.lat_bands.is_some();
    let (max_in_memory, cache_bytes) = galaxies_in_memory(&need, in_memory, threads);
    let progress = super::progress::Progress::start();
    let (t, ids, id_column) = a.sd.tessellation_with_ids(&progress)?;
    let ids = ids.as_deref();
    let bounds = t.inner().copied().unwrap_or(t.domain().bounds);
    let observer = match &a.observer {
        Some(NumList(v)) if v.len() == 3 => [v[0], v[1], v[2]],
        Some(NumList(v)) => bail!("--observer needs 3 numbers x,y,z, got {}", v.len()),
        None if a.sd.sky.is_some() => [0.0; 3],
        None => bounds.center(),
    };
    let survey = if kind == SurveyKind::Sdss {
        let ft = read_columns(&a.footprint, &["ra", "dec", "z"]).with_context(|| {
            format!("reading the sdss footprint from {}", a.footprint.display())
        })?;
        Survey::sdss(observer, bounds, &ft[0], &ft[1], &ft[2], &cosmology)?
    } else {
        Survey::preset(kind, observer, bounds, a.zmax, a.zoa, &cosmology)?
    };
    let sample = SampleParams {
        on,
        amount,
        thick: a.thick,
        walls: a.walls,
        seed: a
            .sample_seed
            .unwrap_or_else(|| mix(&[a.sd.seed, 0x0063_6174_616c_6f67])),
        max_in_memory,
        cache_bytes,
    };
    let cp = CatalogParams {
        sample,
        survey,
        cosmology,
        photometry,
        radio: a.radio,
    };
    cp.validate()?;
    // Lengths: the --length-unit the user declared, else the cosmology's (Mpc/h for h = 1).
    let meta = catalog_meta(&a, &t, &cp, id_column.as_deref());
    let meta = if a.sd.length_unit == vorocosm::io::table::DEFAULT_LENGTH_UNIT {
        meta.length_unit(unit)
    } else {
        meta
    };
    let cols = catalog_columns(&meta.unit_length(), cp.sample.on);
    let mut writer = match &a.out {
        Some(p) => Some(TableWriter::create(
            p,
            super::output::table_format(p, a.format),
            &cols,
            &meta,
        )?),
        None => None,
    };
    let mut kept: Vec<CatalogRow> = Vec::new();
    // Streaming summary range: the survey's depth, else the farthest corner of the box.
    let r_cap = if cp.survey.r_max.is_finite() {
        cp.survey.r_max
    } else {
        let b = &cp.survey.bounds;
        (0..3)
            .map(|k| {
                (observer[k] - b.lo[k])
                    .abs()
                    .max((b.hi[k] - observer[k]).abs())
                    .powi(2)
            })
            .sum::<f64>()
            .sqrt()
    };
    let z_cap = cp.cosmology.redshift(r_cap).unwrap_or(1.0) * (1.0 + 1e-9);
    let mut zacc = RedshiftAcc::new(z_cap, 40);
    let stats = if in_memory {
        let (rows, st) = collect_catalog(&t, &cp, a.target, a.lat_bands)?;
        if let Some(w) = writer.as_mut() {
            for r in &rows {
                encode_catalog_row(w.row()?, r, on, ids);
            }
        }
        kept = rows;
        st
    } else {
        // Streaming: memory independent of the number of galaxies unless figures need them.
        // Rows are formatted in parallel (post step), written in seed-id order.
        let keep_rows = a.plot_dir.is_some();
        let proto = writer.as_ref().map(|w| w.encoder());
        visit_catalog_with(
            &t,
            &Selection::All,
            &cp,
            |rows| {
                proto.as_ref().map(|p| {
                    let mut e = p.clone();
                    for r in rows {
                        encode_catalog_row(&mut e, r, on, ids);
                    }
                    e
                })
            },
            |rows, enc| {
                if let (Some(w), Some(mut e)) = (writer.as_mut(), enc) {
                    w.write_encoded(&mut e)?;
                }
                for r in rows {
                    zacc.add(r.redshift);
                }
                if keep_rows {
                    kept.extend_from_slice(rows);
                }
                Ok(())
            },
        )?
    };
    // Real galaxies: the per-cell table with survey-boundary flags.
    let mut flagged = 0u64;
    let mut n_cells = 0u64;
    let mut vol_writer = match &a.volumes {
        Some(p) => {
            let l = meta.unit_length();
            let vcols = vec![
                Column::new("id", Dtype::I64)
                    .description("seed (galaxy) id: input row, or the input's id column"),
                Column::new("x", Dtype::F64).unit(l.clone()).description("seed x"),
                Column::new("y", Dtype::F64).unit(l.clone()).description("seed y"),
                Column::new("z", Dtype::F64).unit(l).description("seed z"),
                Column::new("volume", Dtype::F64)
                    .unit(meta.unit_volume())
                    .description("Voronoi volume"),
                Column::new("faces", Dtype::I64).description("number of faces"),
                Column::new("boundary", Dtype::I64).description(
                    "1: the cell touches a wall or has a vertex outside the survey footprint or distance range",
                ),
            ];
            Some(TableWriter::create(
                p,
                super::output::table_format(p, a.format),
                &vcols,
                &meta,
            )?)
        }
        None => None,
    };
    if let Some(w) = vol_writer.as_mut() {
        let sv = &cp.survey;
        t.visit(
            &Selection::All,
            Order::Id,
            |c| (c.id, c.seed, c.volume, c.n_faces(), cell_on_boundary(c, sv)),
            |(id, seed, volume, faces, b)| {
                n_cells += 1;
                flagged += b as u64;
                let id = ids.map_or(i64::from(id), |v| v[id as usize]);
                w.row()?
                    .i64(id)
                    .f64(seed[0])
                    .f64(seed[1])
                    .f64(seed[2])
                    .f64(volume)
                    .i64(faces as i64)
                    .i64(i64::from(b))
                    .end_row();
                Ok(())
            },
        )?;
    }
    if let Some(w) = writer {
        w.finish()?;
    }
    if let Some(w) = vol_writer {
        w.finish()?;
    }
    if let Some(dir) = &a.plot_dir {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        vorocosm::plot::catalog::plot_catalog_figures(dir, &kept, &cp)?;
    }
    if in_memory {
        for r in &kept {
            zacc.add(r.redshift);
        }
    }
    if a.summary {
        let rs = zacc.summary();
        let j = serde_json::json!({
            "survey": cp.survey.kind.name(),
            "structure": cp.sample.on.name(),
            "cells": stats.sample.cells,
            "elements": stats.sample.elements,
            "total_measure": stats.sample.total_measure,
            "galaxies_sampled": stats.sample.galaxies,
            "in_footprint": stats.in_footprint,
            "kept": stats.kept,
            "solid_angle_sr": cp.survey.solid_angle(),
            "r_min": cp.survey.r_min,
            "r_max": if cp.survey.r_max.is_finite() { serde_json::json!(cp.survey.r_max) } else { serde_json::Value::Null },
            "redshifts": rs,
            "volume_cells": n_cells,
            "volume_cells_on_boundary": flagged,
            "cosmology": cp.cosmology.describe(),
            "seed": a.sd.seed,
            "sample_seed": cp.sample.seed,
            "threads": threads,
            "seconds": start.elapsed().as_secs_f64(),
            "version": env!("CARGO_PKG_VERSION"),
            "meta": meta.to_json(),
        });
        super::output::print_json(&j)?;
    }
    Ok(())
}
