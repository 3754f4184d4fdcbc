//! `vorocosm stereology`: the paper's V_p(2,3) check on *exact* plane sections.

use super::common::SeedDomainArgs;
use anyhow::{bail, Context};
use std::path::PathBuf;
use vorocosm::cells::Order;
use vorocosm::sections::plane::{random_triples, visit_sections_flat};
use vorocosm::stats::stereology::{analyze_section_areas, StereologyParams};

/// The paper's stereology check (V_p(2,3) areas against F_A and the fitted models) on exact
/// sections. Defaults: 300,000 Poisson seeds, amplify 1.2 (of the volume, the paper's reading),
/// 41 random triples of perpendicular planes, interior polygons only.
#[derive(clap::Args, Debug)]
pub struct StereologyArgs {
    #[command(flatten)]
    pub sd: SeedDomainArgs,
    /// Random triples of mutually perpendicular planes.
    #[arg(long, value_name = "K", default_value_t = 41)]
    pub triples: usize,
    /// RNG seed of the planes.
    #[arg(long, value_name = "S", default_value_t = vorocosm::config::DEFAULT_RNG_SEED)]
    pub plane_seed: u64,
    /// Histogram bins of the χ² tables.
    #[arg(long, value_name = "N", default_value_t = 30)]
    pub bins: usize,
    /// Use every polygon of the reported cells (selection by seed position, unbiased) instead
    /// of the interior polygons only (the paper's choice, biased towards small polygons).
    #[arg(long)]
    pub all_polygons: bool,
    /// Output directory for CSV tables and PNG+SVG histograms.
    #[arg(long, value_name = "DIR", default_value = "out/stereology")]
    pub out: PathBuf,
}

/// Runs the sub-command.
pub fn run(mut a: StereologyArgs) -> anyhow::Result<()> {
    if a.triples == 0 {
        bail!("--triples must be at least 1");
    }
    if a.bins < 2 {
        bail!("--bins must be at least 2");
    }
    // The paper's defaults when no seeds are given.
    if a.sd.seeds.is_none() && a.sd.poisson.is_none() && a.sd.lattice.is_none() {
        a.sd.poisson = Some(300_000);
        if a.sd.amplify.is_none() && !a.sd.periodic {
            a.sd.amplify = Some(vorocosm::config::PAPER_AMPLIFY);
        }
    }
    let pool = a.sd.pool()?;
    pool.install(|| -> anyhow::Result<()> {
        let t = a.sd.tessellation()?;
        let inner = *t.inner().unwrap_or(&t.domain().bounds);
        // Seed density of the whole (possibly amplified) domain: areas in units of λ^{-2/3}.
        let lambda = t.len() as f64 / t.domain().volume();
        let unit = lambda.powf(2.0 / 3.0);
        let planes = random_triples(a.triples, &inner, a.plane_seed)?;
        let mut areas = Vec::new();
        let (mut sides_int, mut n_int, mut sides_all, mut n_all) = (0usize, 0usize, 0usize, 0usize);
        visit_sections_flat(&t, &planes, Order::Id, |cs| {
            for m in &cs.meta {
                sides_all += m.n_sides;
                n_all += 1;
                if !m.boundary {
                    sides_int += m.n_sides;
                    n_int += 1;
                }
                if a.all_polygons || !m.boundary {
                    areas.push(m.area * unit);
                }
            }
            Ok(())
        })?;
        if areas.len() < 2 {
            bail!("only {} polygons: use more seeds or planes", areas.len());
        }
        std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
        let params = StereologyParams {
            bins: a.bins,
            ..Default::default()
        };
        let s = analyze_section_areas(&areas, &params, Some(&a.out))?;
        let j = serde_json::json!({
            "polygons": s.polygons,
            "ks_dmax_area": s.ks_dmax_area,
            "ks_pvalue_area": s.ks_pvalue_area,
            "models": s.models,
            "moments": s.moments,
            "bins": s.bins,
            "files": s.files,
            "selection": if a.all_polygons { "all polygons of reported cells" } else { "interior polygons" },
            "mean_sides_interior": sides_int as f64 / n_int.max(1) as f64,
            "mean_sides_all": sides_all as f64 / n_all.max(1) as f64,
            "planes": planes.len(),
            "seeds": t.len(),
            "amplify": t.domain().amplify().map(|a| a.factor),
            "amplify_of": t.domain().amplify().map(|a| a.of.name()),
            "density": lambda,
            "rng_seed": a.sd.seed,
            "plane_seed": a.plane_seed,
        });
        let text = serde_json::to_string_pretty(&j)?;
        std::fs::write(a.out.join("summary.json"), &text).context("writing summary.json")?;
        println!("{text}");
        Ok(())
    })
}
