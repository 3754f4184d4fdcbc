//! The paper's experiments as functions of a configuration; `vorocosm reproduce` runs them and
//! writes `report.md`, `summary.json` and tables to an output directory.
//!
//! Implemented so far: the exact engine's invariants, the lattice polyhedra, and the
//! Poisson–Voronoi cell statistics against their exact values. Each later experiment of the paper
//! is added here as its engine lands; the report lists those not yet available.

pub mod catalogs;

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
}

/// The stereology result of the section run (areas in units of λ^{-2/3}).
#[derive(Clone, Debug, Serialize)]
pub struct StereologyOutcome {
    /// Interior polygons analysed.
    pub polygons: usize,
    /// KS d_max of the areas against the paper's F_A.
    pub ks_dmax_area: f64,
    /// Sample mean area and the F_A model's.
    pub mean_area: (f64, f64),
    /// Sample variance of the area and the model's.
    pub var_area: (f64, f64),
    /// Fitted models: (model, variable, parameters, χ², d_max).
    pub models: Vec<(String, String, String, f64, f64)>,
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
    /// (value − expected) / stderr.
    pub z: f64,
}

/// One band of the photometric-maximum table.
#[derive(Clone, Debug, Serialize)]
pub struct PhotometryRow {
    /// Luminosity function.
    pub lf: String,
    /// Band (bJ magnitudes).
    pub band: (f64, f64),
    /// Flux limits (L_sun/Mpc²).
    pub flux: (f64, f64),
    /// Numeric maximum of N(z) between the two fluxes.
    pub z_numeric: f64,
    /// Analytic z_pos-max at the band's central flux.
    pub z_analytic_mid: f64,
    /// Analytic bounds (at the bright and faint flux).
    pub z_analytic_bounds: (f64, f64),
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
                band,
                flux: (r.flux_min, r.flux_max),
                z_numeric: r.z_pos_max_numeric,
                z_analytic_mid: r.z_pos_max_analytic,
                z_analytic_bounds: (
                    r.z_pos_max_analytic_at_flux_max,
                    r.z_pos_max_analytic_at_flux_min,
                ),
            });
        }
    }
    Ok(rows)
}

fn sections(cfg: &ReproduceConfig, out_dir: &Path) -> Result<(Vec<StatRow>, StereologyOutcome)> {
    use crate::sections::plane::{random_triples, section_planes};
    use crate::sections::sphere::{section_spheres, Sphere};
    let inner = Domain::cube(1.0);
    let outer = inner.amplified(crate::config::PAPER_AMPLIFY)?;
    let s = SeedSet::poisson(cfg.section_seeds, &outer.bounds, cfg.seed)?;
    let t = Tessellation::new(s, outer)?.with_inner(inner.bounds)?;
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
    std::fs::create_dir_all(&sdir).map_err(|e| Error::Io {
        path: sdir.clone(),
        source: e,
    })?;
    let st =
        crate::stats::stereology::analyze_section_areas(&areas, &Default::default(), Some(&sdir))?;
    let js = serde_json::to_value(&st).map_err(|e| Error::Internal(e.to_string()))?;
    let a = &st.moments.area;
    let models = js["models"]
        .as_array()
        .map(|v| {
            v.iter()
                .map(|m| {
                    (
                        m["model"].as_str().unwrap_or("?").to_string(),
                        m["variable"].as_str().unwrap_or("?").to_string(),
                        m["parameters"].to_string(),
                        m["chi2"].as_f64().unwrap_or(f64::NAN),
                        m["d_max"].as_f64().unwrap_or(f64::NAN),
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    let stereo = StereologyOutcome {
        polygons: st.polygons,
        ks_dmax_area: st.ks_dmax_area,
        mean_area: (a.sample.mean, a.model.mean),
        var_area: (a.sample.variance, a.model.variance),
        models,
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
        z: (mean - 6.0) / se,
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
        source: "4π".into(),
        z: 0.0,
    });
    Ok((rows, stereo))
}

fn meshes(cfg: &ReproduceConfig, out_dir: &Path) -> Result<Vec<(String, usize, usize, usize)>> {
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
        out.push((name.to_string(), m.points.len(), m.n_faces(), m.cells.len()));
        if faces_only {
            let png = out_dir.join("faces.png");
            crate::plot::faces::render_mesh_png(
                &png,
                &m,
                &crate::plot::faces::View::default(),
                Some("Voronoi faces (exact, welded)"),
            )?;
        }
    }
    Ok(out)
}

/// Everything `reproduce` measured.
#[derive(Clone, Debug, Serialize)]
pub struct ReproduceReport {
    /// The configuration used.
    pub config: ReproduceConfig,
    /// Invariant checks: name → description of the result.
    pub invariants: Vec<(String, String)>,
    /// Lattice checks.
    pub lattices: Vec<(String, String)>,
    /// Poisson statistics.
    pub statistics: Vec<StatRow>,
    /// Cells per second of the statistics run, and threads.
    pub throughput: (f64, usize),
    /// The photometric maximum of the paper's bJ bands (2dFGRS parameter sets).
    pub photometry: Vec<PhotometryRow>,
    /// The exported face meshes: (file, points, faces, cells).
    pub meshes: Vec<(String, usize, usize, usize)>,
    /// Exact plane and sphere sections.
    pub sections: Vec<StatRow>,
    /// The paper's stereology check on the exact sections.
    pub stereology: Option<StereologyOutcome>,
    /// Mock catalogs and survey simulations (tables zvalori, rc3catalog; SDSS real vs mock).
    pub catalogs: Option<catalogs::CatalogsOutcome>,
    /// Experiments of the paper not yet available in this build.
    pub not_yet: Vec<String>,
}

fn invariants(cfg: &ReproduceConfig) -> Result<Vec<(String, String)>> {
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
        out.push((
            format!("Poisson {} seeds, {}", cfg.validate_seeds, if periodic { "periodic" } else { "walls" }),
            format!(
                "pass: Σ volumes rel. error {rel:.1e}; {} twin faces (max area rel. diff {:.1e}); {} vertex keys each in exactly its generators' cells; Euler and closure for every cell",
                r.twin_faces, r.max_twin_area_rel_diff, r.vertex_keys
            ),
        ));
    }
    Ok(out)
}

fn lattices(cfg: &ReproduceConfig) -> Result<Vec<(String, String)>> {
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
        out.push((name, res));
    }
    Ok(out)
}

fn statistics(cfg: &ReproduceConfig) -> Result<(Vec<StatRow>, (f64, usize))> {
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
            z: (value - expected) / stderr,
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
    Ok((rows, (n as f64 / secs, rayon::current_num_threads())))
}

/// Runs every available experiment and writes `report.md` and `summary.json` into `out_dir`.
///
/// # Errors
/// Invalid configuration, an invariant violation, or an I/O error.
pub fn run_reproduce(cfg: &ReproduceConfig, out_dir: &Path) -> Result<ReproduceReport> {
    std::fs::create_dir_all(out_dir).map_err(|e| Error::Io {
        path: out_dir.to_path_buf(),
        source: e,
    })?;
    let inv = invariants(cfg)?;
    let lat = lattices(cfg)?;
    let (stats, thr) = statistics(cfg)?;
    let phot = photometry()?;
    let mesh = meshes(cfg, out_dir)?;
    let (sect, stereo) = sections(cfg, out_dir)?;
    let cats = catalogs::run_catalogs(
        cfg.seed,
        out_dir,
        Some(Path::new("../shared/data/sdss-dr7-vollim.fits")),
    )?;
    let not_yet = vec!["correlation function, the paper's lattice method".to_string()];
    let rep = ReproduceReport {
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
    for (a, b) in &rep.invariants {
        let _ = writeln!(md, "| {a} | {b} |");
    }
    let _ = writeln!(md, "\n## Lattices\n\n| lattice | result |\n|---|---|");
    for (a, b) in &rep.lattices {
        let _ = writeln!(md, "| {a} | {b} |");
    }
    let _ = writeln!(
        md,
        "\n## Poisson–Voronoi cells ({} periodic seeds, unit density)\n\n| quantity | measured | std. error | expected | z | source |\n|---|---|---|---|---|---|",
        cfg.statistics_seeds
    );
    for r in &rep.statistics {
        let _ = writeln!(
            md,
            "| {} | {:.5} | {:.5} | {:.5} | {:+.2} | {} |",
            r.name, r.value, r.stderr, r.expected, r.z, r.source
        );
    }
    let _ = writeln!(
        md,
        "\nThroughput: {:.0} cells/s on {} threads (wall clock, this run).\n",
        rep.throughput.0, rep.throughput.1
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
            "| {} | {:.10} | {:.5} | {:.10} | {:+.2} | {} |",
            r.name, r.value, r.stderr, r.expected, r.z, r.source
        );
    }
    if let Some(st) = &rep.stereology {
        let _ = writeln!(
            md,
            "\n### Stereology on the exact sections ({} interior polygons, areas in λ^(-2/3))\n\nKS d_max of the areas against the paper's F_A: **{:.4}** (the paper reports 0.039 for 100,168 polygons of its pixel lattice). Mean area {:.4} (F_A: {:.4}), variance {:.4} (F_A: {:.4}). Tables and figures: `stereology/`.\n\n| model | variable | fitted parameters | χ² | d_max |\n|---|---|---|---|---|",
            st.polygons, st.ks_dmax_area, st.mean_area.0, st.mean_area.1, st.var_area.0, st.var_area.1
        );
        for (m, v, p, c, d) in &st.models {
            let _ = writeln!(md, "| {m} | {v} | {p} | {c:.1} | {d:.4} |");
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
            r.band.0,
            r.band.1,
            r.flux.0,
            r.flux.1,
            r.z_numeric,
            r.z_analytic_mid,
            r.z_analytic_bounds.0,
            r.z_analytic_bounds.1
        );
    }
    let _ = writeln!(
        md,
        "\n## Face meshes ({} Poisson seeds, unit cube)\n\n| file | points | faces | cells |\n|---|---|---|---|",
        cfg.mesh_seeds
    );
    for (f, p, n, c) in &rep.meshes {
        let _ = writeln!(md, "| {f} | {p} | {n} | {c} |");
    }
    let _ = writeln!(md, "\nRendered: `faces.png`.\n");
    if let Some(c) = &rep.catalogs {
        let _ = writeln!(md, "{}", c.markdown);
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
