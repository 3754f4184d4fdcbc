//! The paper's survey simulations: the 2dFGRS slice (table zvalori), the RC3 all-sky catalog
//! with and without the Zone of Avoidance (table rc3catalog), and the SDSS DR7 volume-limited
//! sample beside a mock with the same footprint and N(z).

use crate::catalogs::catalog::{
    apply_latitude_bands, apply_paper_route, apply_physical_route, apply_radio, apply_zoa,
    collect_catalog_in, redshift_summary, CatalogParams, CatalogRow, RedshiftSummary,
};
use crate::catalogs::mags::{Photometry, Route};
use crate::catalogs::real::read_columns;
use crate::catalogs::sample::{mix, visit_galaxies, Amount, SampleParams, Structure};
use crate::catalogs::sky::{sky_from_cartesian, SkyCosmology};
use crate::catalogs::survey::{
    seeds_for_void_diameter, Survey, SurveyKind, DV_OBS_MPC_H, PAPER_2DFGRS_SEEDS,
    PAPER_2DFGRS_SIDE_KM_S,
};
use crate::cells::{Domain, Selection, Tessellation};
use crate::cosmo::LuminosityFunction;
use crate::error::Result;
use crate::geom::Aabb;
use crate::plot::catalog::{
    histogram, model_counts, plot_cones, plot_nz_hist, plot_skies, ConeSet, NzHist, NzModel, SkySet,
};
use crate::seeds::SeedSet;
use plotters::style::RGBColor;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// One row of a redshift table: ours or printed.
#[derive(Clone, Debug, Serialize)]
pub struct ZRow {
    /// Column name.
    pub name: String,
    /// The numbers.
    pub z: RedshiftSummary,
}

/// What the catalog experiments measured.
#[derive(Clone, Debug, Serialize)]
pub struct CatalogsOutcome {
    /// Seeds from ⟨DV_obs⟩ for the paper's amplified 2dFGRS box.
    pub seeds_from_dv: usize,
    /// The paper's printed seed count.
    pub seeds_paper: usize,
    /// Side of the inner box (Mpc/h).
    pub side: f64,
    /// Table zvalori: printed columns and ours.
    pub zvalori: Vec<ZRow>,
    /// The analytic N(z) maximum of the 2dFGRS band (Schechter, numeric).
    pub z_pos_max_analytic: f64,
    /// Mean redshift of the band's analytic N(z) on [0, 0.2].
    pub z_ave_analytic: f64,
    /// Table rc3catalog: printed columns and ours.
    pub rc3catalog: Vec<ZRow>,
    /// SDSS DR7: real and mock (`None` when the data file is absent).
    pub sdss: Option<Vec<ZRow>>,
    /// Seconds.
    pub seconds: f64,
    /// The report section (markdown).
    pub markdown: String,
}

fn printed(name: &str, e: usize, a: f64, b: f64, c: f64, d: f64) -> ZRow {
    ZRow {
        name: name.into(),
        z: RedshiftSummary {
            elements: e,
            z_min: a,
            z_pos_max: b,
            z_ave: c,
            z_max: d,
        },
    }
}

fn ours(name: &str, rows: &[CatalogRow]) -> ZRow {
    let z: Vec<f64> = rows.iter().map(|r| r.redshift).collect();
    ZRow {
        name: name.into(),
        z: redshift_summary(&z, 40),
    }
}

/// The seeds whose cells can reach the survey: seeds within `margin` of it (see the docs of
/// [`run_catalogs`] for the margin).
fn near_survey(t: &Tessellation, s: &Survey, margin: f64) -> Selection {
    Selection::Ids(
        (0..t.len() as u32)
            .filter(|&i| t.is_reported(i) && s.may_meet(&t.seed(i), margin))
            .collect(),
    )
}

fn table_md(md: &mut String, rows: &[ZRow]) {
    let _ = writeln!(
        md,
        "| | {} |",
        rows.iter()
            .map(|r| r.name.as_str())
            .collect::<Vec<_>>()
            .join(" | ")
    );
    let _ = writeln!(md, "|---|{}", "---|".repeat(rows.len()));
    let f = |g: &dyn Fn(&RedshiftSummary) -> String| {
        rows.iter().map(|r| g(&r.z)).collect::<Vec<_>>().join(" | ")
    };
    let _ = writeln!(md, "| elements | {} |", f(&|z| z.elements.to_string()));
    let _ = writeln!(md, "| z_min | {} |", f(&|z| format!("{:.3e}", z.z_min)));
    let _ = writeln!(
        md,
        "| z_pos-max | {} |",
        f(&|z| format!("{:.4}", z.z_pos_max))
    );
    let _ = writeln!(md, "| z_ave | {} |", f(&|z| format!("{:.4}", z.z_ave)));
    let _ = writeln!(md, "| z_max | {} |", f(&|z| format!("{:.4}", z.z_max)));
}

/// Runs the catalog experiments (seconds) and writes their figures under `out_dir/catalogs/`.
///
/// * One Poisson tessellation of the paper's 2dFGRS box: side 131,908 km/s = 1,319.08 Mpc/h,
///   amplify 1.2, seeds from ⟨DV_obs⟩ = 36.46 Mpc/h ([`seeds_for_void_diameter`] on the
///   amplified volume), observer at the centre.
/// * Only the cells whose seeds lie within 4 mean seed spacings of a survey are computed:
///   a face farther than that from its cell's seed would need an empty ball of radius > 2
///   spacings around a vertex, of probability < exp(−(4π/3)·8) ≈ 3e-15 per vertex.
/// * zvalori: the two 75° × 3° slices to z = 0.2, the paper's route (N(z) of the Schechter
///   2dFGRS LF for bJ ∈ [10, 19.45], target 62,559 = the 2dFGRS count) and the physical route.
/// * rc3catalog: all sky to z = 0.14, bT ≤ 15.5, paper's route with target 4,326, then the
///   latitude weighting N_i = M ΔΩ_i in 6° bands (no ZOA), and the ZOA version |b| ≥ 10°.
/// * SDSS DR7: the real sample's footprint and redshift range; a mock on a Poisson box (seeds
///   from ⟨DV_obs⟩) thinned to the real N(z) bin by bin.
///
/// # Errors
/// Errors of the tessellation, sampling, or writing figures.
pub fn run_catalogs(
    seed: u64,
    out_dir: &Path,
    sdss_path: Option<&Path>,
) -> Result<CatalogsOutcome> {
    let start = Instant::now();
    let dir = out_dir.join("catalogs");
    std::fs::create_dir_all(&dir).map_err(|e| crate::error::Error::Io {
        path: dir.clone(),
        source: e,
    })?;
    let side = PAPER_2DFGRS_SIDE_KM_S / 100.0;
    let amplify = crate::config::PAPER_AMPLIFY;
    let inner = Aabb::new([0.0; 3], [side; 3]);
    let base = Domain::walls(inner.lo, inner.hi);
    let dom = base.amplified(amplify)?;
    let n_seeds = seeds_for_void_diameter(dom.bounds.volume(), DV_OBS_MPC_H)?;
    let seeds = SeedSet::poisson(n_seeds, &dom.bounds, seed)?;
    let t = Tessellation::new(seeds, dom)?.with_inner(inner)?;
    let spacing = (dom.bounds.volume() / n_seeds as f64).cbrt();
    let margin = 4.0 * spacing;
    let euclid = SkyCosmology::euclidean(1.0)?;
    let obs = inner.center();
    let lf = LuminosityFunction::schechter_2dfgrs();
    let sp = |density: f64, tag: u64| SampleParams {
        on: Structure::Faces,
        amount: Amount::Density(density),
        thick: 0.0,
        walls: false,
        seed: mix(&[seed, tag]),
        ..SampleParams::default()
    };
    let phot = |m_max: f64, route: Route| Photometry {
        lf,
        abs_min: -24.0,
        abs_max: -12.0,
        mag_min: 10.0,
        mag_max: m_max,
        route,
    };
    // --- 2dFGRS slices (zvalori) ---
    let s2 = Survey::preset(SurveyKind::TwoDfgrs, obs, inner, Some(0.2), 0.0, &euclid)?;
    let sel2 = near_survey(&t, &s2, margin);
    let cp = CatalogParams {
        sample: sp(0.4, 1),
        survey: s2.clone(),
        cosmology: euclid.clone(),
        photometry: None,
        radio: None,
    };
    let (cand2, _) = collect_catalog_in(&t, &sel2, &cp, None, None)?;
    let paper2 = apply_paper_route(&cand2, &phot(19.45, Route::Paper), 62_559, &euclid)?;
    let phys2 = apply_physical_route(&cand2, &phot(19.45, Route::Physical), &euclid)?;
    let zpm = crate::cosmo::nz::z_pos_max_numeric(
        &lf,
        crate::cosmo::photometry::flux_from_apparent(19.45, lf.msun),
        crate::cosmo::photometry::flux_from_apparent(10.0, lf.msun),
        0.3,
        600,
        &crate::cosmo::Cosmology::euclidean(1.0)?,
    )?;
    let zave_analytic = {
        let (f1, f2) = phot(19.45, Route::Paper).flux_range();
        let c1 = crate::cosmo::Cosmology::euclidean(1.0)?;
        let n = |z: f64| crate::cosmo::nz::n_z_closed_form(&lf, z, f1, f2, &c1).unwrap_or(0.0);
        let tol = crate::analytic::quad::QuadTol::new(0.0, 1e-10);
        let a = crate::analytic::quad::integrate(|z| z * n(z), 0.0, 0.2, tol)?.value;
        let b = crate::analytic::quad::integrate(n, 0.0, 0.2, tol)?.value;
        a / b
    };
    let zvalori = vec![
        printed("2dFGRS (printed)", 62_559, 0.001, 0.029, 0.051, 0.2),
        printed(
            "paper's simulation (printed)",
            62_563,
            0.011,
            0.042,
            0.058,
            0.2,
        ),
        ours("ours, paper's route", &paper2),
        ours("ours, physical route", &phys2),
    ];
    // Figures: cone diagrams and N(z) of both routes against the analytic curves.
    let pts = |rows: &[CatalogRow]| -> Vec<(f64, f64)> {
        rows.iter().map(|r| (r.ra, r.redshift)).collect()
    };
    let (pp, pf) = (pts(&paper2), pts(&phys2));
    let red = RGBColor(200, 40, 40);
    let blue = RGBColor(30, 90, 200);
    plot_cones(
        &dir.join("2dfgrs_cone"),
        &[
            (
                "2dFGRS slices, paper's route".into(),
                vec![ConeSet {
                    label: "mock".into(),
                    pts: &pp,
                    color: red,
                }],
            ),
            (
                "2dFGRS slices, physical route".into(),
                vec![ConeSet {
                    label: "mock".into(),
                    pts: &pf,
                    color: blue,
                }],
            ),
        ],
        0.2,
    )?;
    let (f1, f2) = phot(19.45, Route::Paper).flux_range();
    let c1 = crate::cosmo::Cosmology::euclidean(1.0)?;
    let paper_nz = |z: f64| crate::cosmo::nz::n_z_closed_form(&lf, z, f1, f2, &c1).unwrap_or(0.0);
    // The physical route draws M − 5 log10 h in [−24, −12]: its model is N(z) with that window.
    let window_nz = |z: f64| {
        if z <= 0.0 {
            return 0.0;
        }
        let mu = 5.0 * (z * euclid.hubble_distance()).log10() + 25.0;
        let a = (10.0 - mu).max(-24.0);
        let b = (19.45 - mu).min(-12.0);
        if a < b {
            z * z * lf.density_between_magnitudes(a, b).unwrap_or(0.0)
        } else {
            0.0
        }
    };
    for (name, rows, model, label) in [
        (
            "2dfgrs_nz_paper",
            &paper2,
            &paper_nz as &dyn Fn(f64) -> f64,
            "paper's N(z), bJ ∈ [10, 19.45]",
        ),
        (
            "2dfgrs_nz_physical",
            &phys2,
            &window_nz as &dyn Fn(f64) -> f64,
            "N(z) with the LF window M − 5 log h ∈ [−24, −12]",
        ),
    ] {
        let z: Vec<f64> = rows.iter().map(|r| r.redshift).collect();
        let (edges, counts) = histogram(&z, 40, 0.2);
        let mc = model_counts(&edges, z.len() as f64, model);
        let mp = model_counts(&edges, z.len() as f64, paper_nz);
        let mut models = vec![NzModel {
            label: label.into(),
            counts: mc,
            color: red,
        }];
        if name.ends_with("physical") {
            models.push(NzModel {
                label: "paper's N(z) (all luminosities)".into(),
                counts: mp,
                color: blue,
            });
        }
        plot_nz_hist(
            &dir.join(name),
            &edges,
            &[NzHist {
                label: format!("mock ({} galaxies)", z.len()),
                counts,
                color: plotters::style::BLACK,
            }],
            &models,
            &format!(
                "2dFGRS slices: N(z), {}",
                if name.ends_with("paper") {
                    "paper's route"
                } else {
                    "physical route"
                }
            ),
        )?;
    }
    // --- RC3 (rc3catalog) ---
    let s3 = Survey::preset(SurveyKind::Rc3, obs, inner, Some(0.14), 0.0, &euclid)?;
    let sel3 = near_survey(&t, &s3, margin);
    let cp3 = CatalogParams {
        sample: sp(0.002, 2),
        survey: s3,
        cosmology: euclid.clone(),
        photometry: None,
        radio: None,
    };
    let (cand3, _) = collect_catalog_in(&t, &sel3, &cp3, None, None)?;
    let sel_rc3 = apply_paper_route(&cand3, &phot(15.5, Route::Paper), 4_326, &euclid)?;
    let noz = apply_latitude_bands(&sel_rc3, 6.0, 0.0)?;
    let zoa = apply_zoa(&sel_rc3, 10.0);
    let radio = apply_radio(&noz, 0.09);
    let rc3catalog = vec![
        printed("RC3 (printed)", 3_316, 5.7e-7, 5.6e-3, 1.52e-2, 9.4e-2),
        printed(
            "paper's no-ZOA simulation (printed)",
            4_326,
            8.9e-3,
            8.9e-2,
            7.96e-2,
            0.14,
        ),
        ours("ours, no ZOA (6° bands, N_i = M ΔΩ_i)", &noz),
        ours("ours, ZOA |b| < 10°", &zoa),
        ours("ours, radio subset p_rs = 0.09", &radio),
    ];
    let lb = |rows: &[CatalogRow]| -> Vec<(f64, f64)> { rows.iter().map(|r| (r.l, r.b)).collect() };
    let (a, b, c) = (lb(&noz), lb(&zoa), lb(&radio));
    plot_skies(
        &dir.join("rc3_sky"),
        &[
            (
                "RC3 mock without the Zone of Avoidance".into(),
                vec![SkySet {
                    label: "mock".into(),
                    pts: &a,
                    color: blue,
                }],
            ),
            (
                "RC3 mock with the Zone of Avoidance |b| < 10°".into(),
                vec![SkySet {
                    label: "mock".into(),
                    pts: &b,
                    color: red,
                }],
            ),
            (
                "radio sources, p_rs = 0.09".into(),
                vec![SkySet {
                    label: "mock".into(),
                    pts: &c,
                    color: RGBColor(20, 140, 60),
                }],
            ),
        ],
    )?;
    // --- SDSS DR7 real vs mock ---
    let sdss = match sdss_path.filter(|p| p.exists()) {
        Some(p) => Some(sdss_vs_mock(p, seed, &dir)?),
        None => None,
    };
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## Mock catalogs and survey simulations\n\nOne Poisson tessellation of the paper's 2dFGRS box (side {:.2} Mpc/h, amplify {amplify}): **{n_seeds}** seeds from ⟨DV_obs⟩ = {DV_OBS_MPC_H} Mpc/h (mean cell volume = (π/6) DV³ over the amplified box; the paper prints N_s = {PAPER_2DFGRS_SEEDS}, see docs/catalogs.md). Galaxies on the exact faces, observer at the centre, Euclidean z = H0 D/c.\n\n### Table zvalori (75° × 3° slices)\n",
        side
    );
    table_md(&mut md, &zvalori);
    let _ = writeln!(md, "\nAnalytic N(z) of the band: maximum at z = {zpm:.4}, mean on [0, 0.2] {zave_analytic:.4}. Figures: `catalogs/2dfgrs_cone.png`, `catalogs/2dfgrs_nz_paper.png`, `catalogs/2dfgrs_nz_physical.png`.\n\n### Table rc3catalog (all sky, bT ≤ 15.5, z ≤ 0.14)\n");
    table_md(&mut md, &rc3catalog);
    let _ = writeln!(
        md,
        "\nFigure: `catalogs/rc3_sky.png` (Hammer–Aitoff, galactic).\n"
    );
    if let Some(rows) = &sdss {
        let _ = writeln!(
            md,
            "### SDSS DR7 volume-limited sample beside a mock with its footprint and N(z)\n"
        );
        table_md(&mut md, rows);
        let _ = writeln!(md, "\nFigures: `catalogs/sdss_sky.png`, `catalogs/sdss_cone.png`, `catalogs/sdss_nz.png`.\n");
    } else {
        let _ = writeln!(
            md,
            "SDSS DR7 comparison skipped: the data file is absent.\n"
        );
    }
    let seconds = start.elapsed().as_secs_f64();
    let _ = writeln!(md, "({seconds:.1} s)\n");
    Ok(CatalogsOutcome {
        seeds_from_dv: n_seeds,
        seeds_paper: PAPER_2DFGRS_SEEDS,
        side,
        zvalori,
        z_pos_max_analytic: zpm,
        z_ave_analytic: zave_analytic,
        rc3catalog,
        sdss,
        seconds,
        markdown: md,
    })
}

fn sdss_vs_mock(path: &Path, seed: u64, dir: &Path) -> Result<Vec<ZRow>> {
    let cols = read_columns(path, &["ra", "dec", "z"])?;
    let (ra, dec, z) = (&cols[0][..], &cols[1][..], &cols[2][..]);
    let euclid = SkyCosmology::euclidean(1.0)?;
    // A box around the observer holding the sample's sphere.
    let zmax = z.iter().copied().fold(0.0, f64::max);
    let r = euclid.comoving_distance(zmax) * 1.02;
    let inner = Aabb::new([-r; 3], [r; 3]);
    let obs = [0.0; 3];
    let survey = Survey::sdss(obs, inner, ra, dec, z, &euclid)?;
    let dom = Domain::walls(inner.lo, inner.hi).amplified(crate::config::PAPER_AMPLIFY)?;
    let n = seeds_for_void_diameter(dom.bounds.volume(), DV_OBS_MPC_H)?;
    let t = Tessellation::new(SeedSet::poisson(n, &dom.bounds, seed ^ 0x5d55)?, dom)?
        .with_inner(inner)?;
    let spacing = (dom.bounds.volume() / n as f64).cbrt();
    let sel = near_survey(&t, &survey, 4.0 * spacing);
    // Candidates on the faces, then per-redshift-bin thinning to the real histogram.
    let sp = SampleParams {
        on: Structure::Faces,
        amount: Amount::Density(0.12),
        thick: 0.0,
        walls: false,
        seed: mix(&[seed, 3]),
        ..SampleParams::default()
    };
    let mut cand: Vec<(f64, f64, f64, f64, u64)> = Vec::new();
    visit_galaxies(
        &t,
        &sel,
        &sp,
        |c, r| survey.may_meet(c, r),
        |gs| {
            for g in gs {
                if survey.contains(&g.pos) {
                    let s = sky_from_cartesian(&g.pos, &obs);
                    let key = mix(&[g.key, g.index as u64]);
                    cand.push((s.ra, s.dec, euclid.redshift(s.distance)?, s.distance, key));
                }
            }
            Ok(())
        },
    )?;
    let bins = 40;
    let (edges, real_counts) = histogram(z, bins, zmax);
    let bin = |x: f64| ((x / zmax * bins as f64) as usize).min(bins - 1);
    let mut by_bin: Vec<Vec<usize>> = vec![Vec::new(); bins];
    for (i, c) in cand.iter().enumerate() {
        if c.2 <= zmax {
            by_bin[bin(c.2)].push(i);
        }
    }
    let mut mock = Vec::new();
    let mut short = 0usize;
    for (b, idx) in by_bin.iter_mut().enumerate() {
        idx.sort_by_key(|&i| (cand[i].4, i));
        let want = real_counts[b] as usize;
        short += want.saturating_sub(idx.len());
        mock.extend(idx.iter().take(want).map(|&i| cand[i]));
    }
    let zr: Vec<f64> = z.to_vec();
    let zm: Vec<f64> = mock.iter().map(|c| c.2).collect();
    let (_, mock_counts) = histogram(&zm, bins, zmax);
    let to_lb = |a: f64, d: f64| crate::catalogs::sky::galactic_from_icrs(a, d);
    let real_lb: Vec<(f64, f64)> = ra.iter().zip(dec).map(|(&a, &d)| to_lb(a, d)).collect();
    let mock_lb: Vec<(f64, f64)> = mock.iter().map(|c| to_lb(c.0, c.1)).collect();
    let green = RGBColor(20, 140, 60);
    let red = RGBColor(200, 40, 40);
    plot_skies(
        &dir.join("sdss_sky"),
        &[
            (
                "SDSS DR7 volume-limited sample".into(),
                vec![SkySet {
                    label: "real".into(),
                    pts: &real_lb,
                    color: green,
                }],
            ),
            (
                "mock on Voronoi faces, same footprint and N(z)".into(),
                vec![SkySet {
                    label: "mock".into(),
                    pts: &mock_lb,
                    color: red,
                }],
            ),
        ],
    )?;
    let slab = |a: f64, d: f64| (25.0..=35.0).contains(&d) && (110.0..=260.0).contains(&a);
    let real_cone: Vec<(f64, f64)> = ra
        .iter()
        .zip(dec)
        .zip(z)
        .filter(|((&a, &d), _)| slab(a, d))
        .map(|((&a, _), &zz)| (a, zz))
        .collect();
    let mock_cone: Vec<(f64, f64)> = mock
        .iter()
        .filter(|c| slab(c.0, c.1))
        .map(|c| (c.0, c.2))
        .collect();
    plot_cones(
        &dir.join("sdss_cone"),
        &[
            (
                "SDSS DR7, 25° ≤ dec ≤ 35°".into(),
                vec![ConeSet {
                    label: "real".into(),
                    pts: &real_cone,
                    color: green,
                }],
            ),
            (
                "mock, 25° ≤ dec ≤ 35°".into(),
                vec![ConeSet {
                    label: "mock".into(),
                    pts: &mock_cone,
                    color: red,
                }],
            ),
        ],
        zmax,
    )?;
    plot_nz_hist(
        &dir.join("sdss_nz"),
        &edges,
        &[
            NzHist {
                label: format!("SDSS DR7 ({} galaxies)", zr.len()),
                counts: real_counts.clone(),
                color: green,
            },
            NzHist {
                label: format!("mock ({} galaxies, {short} short)", zm.len()),
                counts: mock_counts,
                color: red,
            },
        ],
        &[NzModel {
            label: "homogeneous, ∝ z² (scaled)".into(),
            counts: model_counts(&edges, zr.len() as f64, |x| x * x),
            color: RGBColor(30, 90, 200),
        }],
        "SDSS DR7 volume-limited: N(z), real and mock",
    )?;
    Ok(vec![
        ZRow {
            name: "SDSS DR7 (real)".into(),
            z: redshift_summary(&zr, 40),
        },
        ZRow {
            name: "mock".into(),
            z: redshift_summary(&zm, 40),
        },
    ])
}
