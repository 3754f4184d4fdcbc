//! The paper's experiments as functions of a configuration; `vorocosm reproduce` runs them and
//! writes `report.md`, `summary.json` and tables to an output directory.
//!
//! Implemented so far: the exact engine's invariants, the lattice polyhedra, and the
//! Poisson–Voronoi cell statistics against their exact values. Each later experiment of the paper
//! is added here as its engine lands; the report lists those not yet available.
//!
//! `summary.json` is versioned ([`SUMMARY_FORMAT_VERSION`]) and has named fields only: a reader
//! checks `format` and `format_version`, then reads what it needs by name.

pub mod catalogs;

pub mod lattice;

use crate::cells::stats::CellStats;
use crate::cells::validate::validate_tessellation;
use crate::cells::{Domain, Order, Selection, Tessellation};
use crate::error::{Error, Result};
use crate::geom::Aabb;
use crate::seeds::{Lattice, SeedSet};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

pub mod stereology;

/// Version of the layout of `summary.json` (incremented when a field changes meaning or goes).
pub const SUMMARY_FORMAT_VERSION: u32 = 1;

/// Configuration of `vorocosm reproduce` (every field has the embedded default).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReproduceConfig {
    /// RNG seed of every random process.
    pub seed: u64,
    /// Seeds of the invariant checks (walls and periodic).
    pub validate_seeds: usize,
    /// Seeds of the Poisson statistics run (periodic unit-density box).
    pub statistics_seeds: usize,
    /// Batches for the batch-means standard errors.
    pub batches: usize,
    /// Lattice cells per side for the lattice checks (a power of two keeps the lattice exact).
    pub lattice_per_side: usize,
    /// Seeds of the exported face-mesh example (walls, unit cube).
    pub mesh_seeds: usize,
    /// Seeds of the plane-section run (amplify guard 1.2 as in the paper).
    pub section_seeds: usize,
    /// Random triples of perpendicular planes (the paper uses 41).
    pub section_triples: usize,
    /// The lattice-method experiments (`reproduce::lattice`).
    pub lattice: lattice::LatticeConfig,
}

/// A sample statistic beside the model's.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct SampleModel {
    /// From the sample.
    pub sample: f64,
    /// From the model.
    pub model: f64,
}

/// The stereology result of the section run (areas in units of λ^{-2/3}).
#[derive(Clone, Debug, Serialize)]
pub struct StereologyOutcome {
    /// Interior polygons analysed.
    pub polygons: usize,
    /// KS d_max of the areas against the paper's F_A.
    pub ks_dmax_area: f64,
    /// Its asymptotic p-value.
    pub ks_pvalue_area: f64,
    /// Mean area, sample and F_A.
    pub mean_area: SampleModel,
    /// Variance of the area, sample and F_A.
    pub var_area: SampleModel,
    /// The χ² table: one row per model (parameters by name).
    pub models: Vec<crate::stats::stereology::ModelRow>,
}

/// A pass/fail check with its description.
#[derive(Clone, Debug, Serialize)]
pub struct CheckRow {
    /// What was run.
    pub run: String,
    /// Whether it passed.
    pub pass: bool,
    /// The measured result.
    pub result: String,
}

/// One exported mesh.
#[derive(Clone, Debug, Serialize)]
pub struct MeshRow {
    /// File name (in the output folder).
    pub file: String,
    /// Points.
    pub points: usize,
    /// Faces.
    pub faces: usize,
    /// Cells.
    pub cells: usize,
}

/// Throughput of the statistics run.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Throughput {
    /// Cells per second (wall clock).
    pub cells_per_second: f64,
    /// Worker threads.
    pub threads: usize,
}

impl ReproduceConfig {
    /// Checks every field (before anything is computed or written).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        let max = u32::MAX as usize;
        let range = |name: &str, v: usize, lo: usize, hi: usize, why: &str| -> Result<()> {
            if v < lo || v > hi {
                return Err(Error::param(
                    name,
                    format!("{v} is outside {lo} ..= {hi} ({why})"),
                ));
            }
            Ok(())
        };
        range(
            "validate_seeds",
            self.validate_seeds,
            10,
            max,
            "seeds of the invariant checks",
        )?;
        range(
            "statistics_seeds",
            self.statistics_seeds,
            1000,
            max,
            "seeds of the statistics run",
        )?;
        range(
            "batches",
            self.batches,
            2,
            (self.statistics_seeds / 100).max(2),
            "batch means need at least 100 cells per batch for a standard error",
        )?;
        let k = self.lattice_per_side;
        range("lattice_per_side", k, 1, 1024, "a lattice of 4K³ seeds")?;
        range(
            "mesh_seeds",
            self.mesh_seeds,
            2,
            10_000_000,
            "seeds of the exported meshes",
        )?;
        range(
            "section_seeds",
            self.section_seeds,
            100,
            max,
            "seeds of the section run",
        )?;
        range(
            "section_triples",
            self.section_triples,
            1,
            100_000,
            "random triples of planes",
        )?;
        Ok(())
    }

    /// The largest number of seeds one experiment holds at a time, and the cells of the meshes
    /// (for the caller's memory estimate).
    pub fn peak_seeds(&self) -> (usize, usize) {
        let lattice = self.lattice_per_side.saturating_pow(3).saturating_mul(4);
        let seeds = [
            self.validate_seeds,
            self.statistics_seeds,
            lattice,
            self.mesh_seeds,
            self.section_seeds,
        ]
        .into_iter()
        .max()
        .unwrap_or(0);
        (seeds, self.mesh_seeds)
    }
}

impl Default for ReproduceConfig {
    fn default() -> Self {
        ReproduceConfig {
            seed: crate::config::DEFAULT_RNG_SEED,
            validate_seeds: 3000,
            statistics_seeds: 200_000,
            batches: 20,
            lattice_per_side: 8,
            mesh_seeds: 300,
            section_seeds: 30_000,
            section_triples: 41,
            lattice: Default::default(),
        }
    }
}

/// One row of the statistics table: a sample mean with its standard error beside the exact
/// Poisson–Voronoi value.
#[derive(Clone, Debug, Serialize)]
pub struct StatRow {
    /// Quantity.
    pub name: String,
    /// Sample value.
    pub value: f64,
    /// Batch-means standard error.
    pub stderr: f64,
    /// Exact (or literature) value.
    pub expected: f64,
    /// Source of the expected value.
    pub source: String,
    /// (value − expected) / stderr; `None` for an exact check (no standard error).
    pub z: Option<f64>,
}

fn z_score(value: f64, expected: f64, stderr: f64) -> Option<f64> {
    (stderr > 0.0 && stderr.is_finite()).then(|| (value - expected) / stderr)
}

/// One band of the photometric-maximum table.
#[derive(Clone, Debug, Serialize)]
pub struct PhotometryRow {
    /// Luminosity function.
    pub lf: String,
    /// Bright apparent magnitude of the band (bJ).
    pub mag_bright: f64,
    /// Faint apparent magnitude of the band (bJ).
    pub mag_faint: f64,
    /// Faint-end flux limit (L_sun/Mpc²).
    pub flux_min: f64,
    /// Bright-end flux limit (L_sun/Mpc²).
    pub flux_max: f64,
    /// Numeric maximum of N(z) between the two fluxes.
    pub z_numeric: f64,
    /// Analytic z_pos-max at the band's central flux.
    pub z_analytic_mid: f64,
    /// Analytic z_pos-max at the bright flux.
    pub z_analytic_at_flux_max: f64,
    /// Analytic z_pos-max at the faint flux.
    pub z_analytic_at_flux_min: f64,
}

fn photometry() -> Result<Vec<PhotometryRow>> {
    use crate::cosmo::lf::LuminosityFunction;
    use crate::cosmo::nz::{compute_nz, NzParams};
    use crate::cosmo::photometry::Cosmology;
    let mut rows = Vec::new();
    let lfs = [
        ("Schechter", LuminosityFunction::schechter_2dfgrs()),
        (
            "mass-luminosity",
            LuminosityFunction::mass_luminosity_2dfgrs(),
        ),
        (
            "generalized gamma",
            LuminosityFunction::generalized_gamma_2dfgrs(),
        ),
    ];
    for (name, lf) in lfs {
        for band in [(15.27, 15.65), (16.77, 18.40), (15.02, 15.31)] {
            let r = compute_nz(&NzParams {
                lf,
                cosmo: Cosmology::euclidean(crate::cosmo::photometry::H_PAPER)?,
                mag_min: band.0,
                mag_max: band.1,
                z_max: 0.3,
                points: 300,
            })?;
            rows.push(PhotometryRow {
                lf: name.into(),
                mag_bright: band.0,
                mag_faint: band.1,
                flux_min: r.flux_min,
                flux_max: r.flux_max,
                z_numeric: r.z_pos_max_numeric,
                z_analytic_mid: r.z_pos_max_analytic,
                z_analytic_at_flux_max: r.z_pos_max_analytic_at_flux_max,
                z_analytic_at_flux_min: r.z_pos_max_analytic_at_flux_min,
            });
        }
    }
    Ok(rows)
}

fn sections(cfg: &ReproduceConfig, out_dir: &Path) -> Result<(Vec<StatRow>, StereologyOutcome)> {
    use crate::sections::plane::{random_triples, section_planes};
    use crate::sections::sphere::{section_spheres, Sphere};
    let inner = Domain::cube(1.0);
    // The paper's guard: amplify multiplies the volume.
    let outer = inner.with_amplify(crate::cells::Amplify::volume(crate::config::PAPER_AMPLIFY))?;
    let s = SeedSet::poisson(cfg.section_seeds, &outer.bounds, cfg.seed)?;
    let t = Tessellation::new(s, outer)?;
    let planes = random_triples(cfg.section_triples, &inner.bounds, cfg.seed)?;
    let polys = section_planes(&t, &planes)?;
    // Stereology on the interior polygons (the paper's selection), areas in λ^{-2/3}.
    let lambda = t.len() as f64 / t.domain().volume();
    let unit = lambda.powf(2.0 / 3.0);
    let areas: Vec<f64> = polys
        .iter()
        .filter(|p| !p.boundary)
        .map(|p| p.area * unit)
        .collect();
    let sdir = out_dir.join("stereology");
    let params = crate::stats::stereology::StereologyParams::default();
    let st = crate::stats::stereology::analyze_section_areas(&areas, &params)?;
    stereology::write_stereology_files(&sdir, &areas, &st, &params)?;
    let a = &st.moments.area;
    let stereo = StereologyOutcome {
        polygons: st.polygons,
        ks_dmax_area: st.ks_dmax_area,
        ks_pvalue_area: st.ks_pvalue_area,
        mean_area: SampleModel {
            sample: a.sample.mean,
            model: a.model.mean,
        },
        var_area: SampleModel {
            sample: a.sample.variance,
            model: a.model.variance,
        },
        models: st.models.clone(),
    };
    // Mean number of sides of all sections of inner-seed cells, batch means over planes (the
    // interior-only subset is biased towards small polygons, see docs/sections.md).
    let np = planes.len();
    let mut sides = vec![(0.0f64, 0.0f64); np];
    for p in &polys {
        sides[p.plane].0 += p.n_sides as f64;
        sides[p.plane].1 += 1.0;
    }
    let per: Vec<f64> = sides
        .iter()
        .filter(|x| x.1 > 0.0)
        .map(|x| x.0 / x.1)
        .collect();
    let tot_s: f64 = sides.iter().map(|x| x.0).sum();
    let tot_n: f64 = sides.iter().map(|x| x.1).sum();
    let mean = tot_s / tot_n;
    let m = per.iter().sum::<f64>() / per.len() as f64;
    let se = (per.iter().map(|x| (x - m).powi(2)).sum::<f64>()
        / ((per.len() - 1) * per.len()) as f64)
        .sqrt();
    let mut rows = vec![StatRow {
        name: format!(
            "mean sides of V_p(2,3) polygons ({} polygons, {} planes)",
            tot_n, np
        ),
        value: mean,
        stderr: se,
        expected: 6.0,
        source: "6 exactly (Euler relation for plane sections)".into(),
        z: z_score(mean, 6.0, se),
    }];
    // A sphere inside the inner box: its regions tile it.
    let sp = Sphere::new([0.5, 0.5, 0.5], 0.4)?;
    let regions = section_spheres(&t, &[sp])?;
    let omega: f64 = regions.iter().map(|r| r.solid_angle).sum();
    rows.push(StatRow {
        name: format!(
            "Σ solid angles of V_s(2,3) regions ({} regions, R = 0.4)",
            regions.len()
        ),
        value: omega,
        stderr: 0.0,
        expected: 4.0 * std::f64::consts::PI,
        source: "4π (exact check: no standard error)".into(),
        z: None,
    });
    Ok((rows, stereo))
}

fn meshes(cfg: &ReproduceConfig, out_dir: &Path) -> Result<Vec<MeshRow>> {
    use crate::io::mesh::{build_mesh, write_mesh, MeshFormat, MeshSelection};
    let d = Domain::cube(1.0);
    let s = SeedSet::poisson(cfg.mesh_seeds, &d.bounds, cfg.seed)?;
    let t = Tessellation::new(s, d)?;
    let mut out = Vec::new();
    for (faces_only, name, fmt) in [
        (false, "cells.vtu", MeshFormat::Vtu),
        (true, "faces.ply", MeshFormat::PlyBinary),
    ] {
        let m = build_mesh(&t, &MeshSelection::All, faces_only)?;
        let p = out_dir.join(name);
        write_mesh(&p, &m, fmt)?;
        out.push(MeshRow {
            file: name.to_string(),
            points: m.points.len(),
            faces: m.n_faces(),
            cells: m.cells.len(),
        });
        if faces_only {
            let png = out_dir.join("faces.png");
            // The cells' traces on the box walls: an exact picture (no interior face can be
            // drawn over a nearer one); the caption is in the report.
            crate::plot::faces::render_mesh_png(
                &png,
                &m,
                &crate::plot::faces::View {
                    walls_only: true,
                    ..Default::default()
                },
                None,
            )?;
        }
    }
    Ok(out)
}

/// Everything `reproduce` measured (serialized as `summary.json`).
#[derive(Clone, Debug, Serialize)]
pub struct ReproduceReport {
    /// Always `vorocosm-reproduce-summary`.
    pub format: String,
    /// [`SUMMARY_FORMAT_VERSION`].
    pub format_version: u32,
    /// The vorocosm version that wrote it.
    pub vorocosm_version: String,
    /// The configuration used.
    pub config: ReproduceConfig,
    /// Invariant checks.
    pub invariants: Vec<CheckRow>,
    /// Lattice checks.
    pub lattices: Vec<CheckRow>,
    /// Poisson statistics.
    pub statistics: Vec<StatRow>,
    /// Throughput of the statistics run.
    pub throughput: Throughput,
    /// The photometric maximum of the paper's bJ bands (2dFGRS parameter sets).
    pub photometry: Vec<PhotometryRow>,
    /// The exported face meshes.
    pub meshes: Vec<MeshRow>,
    /// Exact plane and sphere sections.
    pub sections: Vec<StatRow>,
    /// The paper's stereology check on the exact sections.
    pub stereology: Option<StereologyOutcome>,
    /// Mock catalogs and survey simulations (tables zvalori, rc3catalog; SDSS real vs mock).
    pub catalogs: Option<catalogs::CatalogsOutcome>,
    /// The paper's lattice method against the exact engine.
    pub lattice: Option<lattice::LatticeOutcome>,
    /// Experiments of the paper not yet available in this build.
    pub not_yet: Vec<String>,
}

fn invariants(cfg: &ReproduceConfig) -> Result<Vec<CheckRow>> {
    let mut out = Vec::new();
    for periodic in [false, true] {
        let b = Aabb::new([0.0; 3], [1.0, 1.5, 0.75]);
        let d = if periodic {
            Domain::periodic(b.lo, b.hi)
        } else {
            Domain::walls(b.lo, b.hi)
        };
        let s = SeedSet::poisson(cfg.validate_seeds, &d.bounds, cfg.seed)?;
        let t = Tessellation::new(s, d)?;
        let r = validate_tessellation(&t)?;
        let rel = (r.volume_sum - r.domain_volume).abs() / r.domain_volume;
        out.push(CheckRow {
            run: format!("Poisson {} seeds, {}", cfg.validate_seeds, if periodic { "periodic" } else { "walls" }),
            pass: true,
            result: format!(
                "pass: Σ volumes rel. error {rel:.1e}; {} twin faces (max area rel. diff {:.1e}); {} vertex keys each in exactly its generators' cells; Euler and closure for every cell",
                r.twin_faces, r.max_twin_area_rel_diff, r.vertex_keys
            ),
        });
    }
    Ok(out)
}

fn lattices(cfg: &ReproduceConfig) -> Result<Vec<CheckRow>> {
    let k = cfg.lattice_per_side;
    let mut out = Vec::new();
    for (kind, expect, walls) in [
        (Lattice::Sc, (6usize, 8usize, 12usize), false),
        (Lattice::Sc, (6, 8, 12), true),
        (Lattice::Bcc, (14, 24, 36), false),
        (Lattice::Fcc, (12, 14, 24), false),
    ] {
        let d = if walls {
            Domain::cube(1.0)
        } else {
            Domain::periodic([0.0; 3], [1.0; 3])
        };
        let t = Tessellation::lattice(kind, k, d)?;
        let n = t.len();
        validate_tessellation(&t)?;
        let mut bad = 0usize;
        for c in t.cells() {
            let c = c?;
            if (c.n_faces(), c.n_vertices(), c.n_edges) != expect {
                bad += 1;
            }
        }
        let name = format!(
            "{kind:?} K={k} ({}), {n} cells",
            if walls { "walls" } else { "periodic" }
        );
        let res = if bad == 0 {
            format!("pass: every cell has F,V,E = {expect:?}")
        } else {
            format!("FAIL: {bad} cells differ from F,V,E = {expect:?}")
        };
        out.push(CheckRow {
            run: name,
            pass: bad == 0,
            result: res,
        });
    }
    Ok(out)
}

fn statistics(cfg: &ReproduceConfig) -> Result<(Vec<StatRow>, Throughput)> {
    let n = cfg.statistics_seeds;
    if n < 1000 || cfg.batches < 2 {
        return Err(Error::param(
            "statistics_seeds",
            "need at least 1000 seeds and 2 batches",
        ));
    }
    let side = (n as f64).cbrt();
    let d = Domain::periodic([0.0; 3], [side; 3]);
    let s = SeedSet::poisson(n, &d.bounds, cfg.seed)?;
    let t = Tessellation::new(s, d)?.with_progress(true);
    let nb = cfg.batches;
    let per = n.div_ceil(nb);
    let mut batches: Vec<CellStats> = vec![CellStats::default(); nb];
    let mut all = CellStats::default();
    let mut i = 0usize;
    let start = Instant::now();
    t.visit_numbers(&Selection::All, Order::Id, |c| {
        all.add(&c);
        batches[(i / per).min(nb - 1)].add(&c);
        i += 1;
        Ok(())
    })?;
    let secs = start.elapsed().as_secs_f64();
    let pi2 = std::f64::consts::PI.powi(2);
    let sums: Vec<_> = batches.iter().map(|b| b.summary()).collect();
    let tot = all.summary();
    let se = |f: &dyn Fn(&crate::cells::stats::CellSummary) -> f64| {
        let v: Vec<f64> = sums.iter().map(f).collect();
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64;
        (var / v.len() as f64).sqrt()
    };
    let mut rows = Vec::new();
    let mut push = |name: &str, value: f64, stderr: f64, expected: f64, source: &str| {
        rows.push(StatRow {
            name: name.into(),
            value,
            stderr,
            expected,
            source: source.into(),
            z: z_score(value, expected, stderr),
        });
    };
    push(
        "mean faces",
        tot.mean_faces,
        se(&|s| s.mean_faces),
        2.0 + 48.0 * pi2 / 35.0,
        "2 + 48π²/35 (Meijering 1953)",
    );
    push(
        "mean vertices",
        tot.mean_vertices,
        se(&|s| s.mean_vertices),
        96.0 * pi2 / 35.0,
        "96π²/35",
    );
    push(
        "mean edges",
        tot.mean_edges,
        se(&|s| s.mean_edges),
        144.0 * pi2 / 35.0,
        "144π²/35",
    );
    push(
        "variance of volume / mean volume",
        tot.var_volume_normalized,
        se(&|s| s.var_volume_normalized),
        0.1790,
        "≈0.1790 (Gilbert 1962 integral; the brief's value)",
    );
    push(
        "mean volume × density",
        tot.mean_volume,
        se(&|s| s.mean_volume),
        1.0,
        "1 (periodic box, exact)",
    );
    Ok((
        rows,
        Throughput {
            cells_per_second: n as f64 / secs,
            threads: rayon::current_num_threads(),
        },
    ))
}

fn fmt_z(z: Option<f64>) -> String {
    match z {
        Some(z) => format!("{z:+.2}"),
        None => "— (exact)".into(),
    }
}

/// Runs every available experiment and writes `report.md` and `summary.json` into `out_dir`.
///
/// # Errors
/// Invalid configuration, an invariant violation, or an I/O error.
///
/// `on_phase` is told the name of each experiment as it starts (for progress displays).
pub fn run_reproduce(
    cfg: &ReproduceConfig,
    out_dir: &Path,
    on_phase: &dyn Fn(&str),
) -> Result<ReproduceReport> {
    cfg.validate()?;
    std::fs::create_dir_all(out_dir).map_err(|e| Error::Io {
        path: out_dir.to_path_buf(),
        source: e,
    })?;
    on_phase("invariant checks");
    let inv = invariants(cfg)?;
    on_phase("lattices");
    let lat = lattices(cfg)?;
    on_phase("Poisson–Voronoi statistics");
    let (stats, thr) = statistics(cfg)?;
    on_phase("photometry");
    let phot = photometry()?;
    on_phase("face meshes");
    let mesh = meshes(cfg, out_dir)?;
    on_phase("sections and stereology");
    let (sect, stereo) = sections(cfg, out_dir)?;
    on_phase("mock galaxy catalogs");
    let cats = catalogs::run_catalogs(
        cfg.seed,
        out_dir,
        Some(Path::new("../shared/data/sdss-dr7-vollim.fits")),
    )?;
    on_phase("the paper's lattice method");
    let lattice_outcome = lattice::run_lattice(&cfg.lattice, cfg.seed, out_dir)?;
    on_phase("writing the report");
    let not_yet = vec!["correlation function".to_string()];
    let rep = ReproduceReport {
        format: "vorocosm-reproduce-summary".into(),
        format_version: SUMMARY_FORMAT_VERSION,
        vorocosm_version: env!("CARGO_PKG_VERSION").into(),
        config: cfg.clone(),
        invariants: inv,
        lattices: lat,
        statistics: stats,
        throughput: thr,
        photometry: phot,
        meshes: mesh,
        sections: sect,
        stereology: Some(stereo),
        catalogs: Some(cats),
        lattice: Some(lattice_outcome),
        not_yet,
    };
    let mut md = String::new();
    let _ = writeln!(md, "# vorocosm reproduce\n");
    let _ = writeln!(
        md,
        "vorocosm {} — RNG seed {}\n",
        env!("CARGO_PKG_VERSION"),
        cfg.seed
    );
    let _ = writeln!(
        md,
        "## Exact engine invariants\n\n| run | result |\n|---|---|"
    );
    for r in &rep.invariants {
        let _ = writeln!(md, "| {} | {} |", r.run, r.result);
    }
    let _ = writeln!(md, "\n## Lattices\n\n| lattice | result |\n|---|---|");
    for r in &rep.lattices {
        let _ = writeln!(md, "| {} | {} |", r.run, r.result);
    }
    let _ = writeln!(
        md,
        "\n## Poisson–Voronoi cells ({} periodic seeds, unit density)\n\n| quantity | measured | std. error | expected | z | source |\n|---|---|---|---|---|---|",
        cfg.statistics_seeds
    );
    for r in &rep.statistics {
        let _ = writeln!(
            md,
            "| {} | {:.5} | {:.5} | {:.5} | {} | {} |",
            r.name,
            r.value,
            r.stderr,
            r.expected,
            fmt_z(r.z),
            r.source
        );
    }
    let _ = writeln!(
        md,
        "\nThroughput: {:.0} cells/s on {} threads (wall clock, this run).\n",
        rep.throughput.cells_per_second, rep.throughput.threads
    );
    let _ = writeln!(
        md,
        "## Exact sections ({} seeds, amplify {}, {} triples of perpendicular planes)\n\n| quantity | measured | std. error | expected | z | source |\n|---|---|---|---|---|---|",
        cfg.section_seeds,
        crate::config::PAPER_AMPLIFY,
        cfg.section_triples
    );
    for r in &rep.sections {
        let _ = writeln!(
            md,
            "| {} | {:.10} | {:.5} | {:.10} | {} | {} |",
            r.name,
            r.value,
            r.stderr,
            r.expected,
            fmt_z(r.z),
            r.source
        );
    }
    if let Some(st) = &rep.stereology {
        let _ = writeln!(
            md,
            "\n### Stereology on the exact sections ({} interior polygons, areas in λ^(-2/3))\n\nKS d_max of the areas against the paper's F_A: **{:.4}** (the paper reports 0.039 for 100,168 polygons of its pixel lattice). Mean area {:.4} (F_A: {:.4}), variance {:.4} (F_A: {:.4}). Tables and figures: `stereology/`.\n\n| model | variable | fitted parameters | χ² | d_max |\n|---|---|---|---|---|",
            st.polygons, st.ks_dmax_area, st.mean_area.sample, st.mean_area.model, st.var_area.sample, st.var_area.model
        );
        for m in &st.models {
            let p: Vec<String> = m
                .parameters
                .iter()
                .map(|(k, v)| format!("{k} = {v:.4}"))
                .collect();
            let _ = writeln!(
                md,
                "| {} | {} | {} | {:.1} | {:.4} |",
                m.model,
                m.variable,
                p.join(", "),
                m.chi2,
                m.d_max
            );
        }
    }
    let _ = writeln!(md);
    let _ = writeln!(
        md,
        "## Photometric maximum (2dFGRS parameter sets, h = 0.623, Euclidean)\n\n| LF | bJ band | flux range (L☉/Mpc²) | z max numeric | z_pos-max analytic (mid) | analytic bounds |\n|---|---|---|---|---|---|"
    );
    for r in &rep.photometry {
        let _ = writeln!(
            md,
            "| {} | {:.2}–{:.2} | {:.1}–{:.1} | {:.6} | {:.6} | {:.6}–{:.6} |",
            r.lf,
            r.mag_bright,
            r.mag_faint,
            r.flux_min,
            r.flux_max,
            r.z_numeric,
            r.z_analytic_mid,
            r.z_analytic_at_flux_max,
            r.z_analytic_at_flux_min
        );
    }
    let _ = writeln!(
        md,
        "\n## Face meshes ({} Poisson seeds, unit cube)\n\n| file | points | faces | cells |\n|---|---|---|---|",
        cfg.mesh_seeds
    );
    for m in &rep.meshes {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} |",
            m.file, m.points, m.faces, m.cells
        );
    }
    let _ = writeln!(
        md,
        "\n`faces.png`: the Voronoi cells' traces on the three visible walls of the unit cube (the wall faces of `faces.ply`, one colour per cell).\n"
    );
    if let Some(c) = &rep.catalogs {
        let _ = writeln!(md, "{}", c.markdown);
    }
    if let Some(l) = &rep.lattice {
        let _ = writeln!(md, "{}", lattice::report_md(l));
    }
    let _ = writeln!(md, "## Not yet available\n");
    for s in &rep.not_yet {
        let _ = writeln!(md, "- {s}");
    }
    let write = |name: &str, text: &str| {
        let p = out_dir.join(name);
        std::fs::write(&p, text).map_err(|e| Error::Io { path: p, source: e })
    };
    write("report.md", &md)?;
    let js = serde_json::to_string_pretty(&rep).map_err(|e| Error::Internal(e.to_string()))?;
    write("summary.json", &js)?;
    Ok(rep)
}
