//! `vorocosm stereology`: the paper's V_p(2,3) check on *exact* plane sections.

use super::cells::{reported_cells, require_cells};
use super::common::{self, SeedDomainArgs};
use super::limits::{self, MemoryNeed};
use super::output::{self, StagedDir};
use super::progress::{self, Progress};
use anyhow::bail;
use std::path::PathBuf;
use vorocosm::cells::Order;
use vorocosm::io::table::TableFormat;
use vorocosm::reproduce::stereology::write_stereology_files_as;
use vorocosm::sections::plane::{random_triples, visit_section_numbers};
use vorocosm::stats::stereology::{analyze_section_areas, StereologyParams};

/// Seeds of the paper's run when no seed option is given.
pub const PAPER_SEEDS: usize = 300_000;

const EXAMPLES: &str = "\
Examples:
  vorocosm stereology                       # the paper's run: 300,000 seeds, amplify 1.2, 41 triples
  vorocosm stereology --poisson 1e5 --amplify 1.2 --triples 20 --out-dir out/st --summary
  vorocosm stereology --poisson 1e5 --periodic --all-polygons --bins 40
  vorocosm stereology --poisson 1e5 --amplify 1.2 --format ecsv --out-dir out/st   # astropy tables

Areas are in units of λ^{-2/3} (λ the seed density), radii r = √(A/π) in λ^{-1/3}. The output
folder appears only when the run has finished.";

/// The paper's stereology check (V_p(2,3) areas against F_A and the fitted models) on exact
/// sections. Defaults: 300,000 Poisson seeds, amplify 1.2 (of the volume, the paper's reading),
/// 41 random triples of perpendicular planes, interior polygons only.
#[derive(clap::Args, Debug)]
#[command(after_help = EXAMPLES)]
pub struct StereologyArgs {
    /// Seeds and domain [default when no seed option is given: --poisson 300000 --amplify 1.2,
    /// the paper's run; the summary records both].
    #[command(flatten)]
    pub sd: SeedDomainArgs,
    /// Random triples of mutually perpendicular planes.
    #[arg(long, value_name = "K", default_value_t = 41, value_parser = limits::count::<1>, allow_hyphen_values = true)]
    pub triples: usize,
    /// RNG seed of the planes.
    #[arg(long, value_name = "S", default_value_t = vorocosm::config::DEFAULT_RNG_SEED, value_parser = limits::rng_seed, allow_hyphen_values = true)]
    pub plane_seed: u64,
    /// Histogram bins of the χ² tables (at most 100000, and at most the number of polygons).
    #[arg(long, value_name = "N", default_value_t = 30, value_parser = limits::count::<2>, allow_hyphen_values = true)]
    pub bins: usize,
    /// Use every polygon of the reported cells (selection by seed position, unbiased) instead
    /// of the interior polygons only (the paper's choice, biased towards small polygons).
    #[arg(long)]
    pub all_polygons: bool,
    /// Output folder for the tables, PNG + SVG figures and summary.json.
    #[arg(long, value_name = "DIR", default_value = "out/stereology")]
    pub out_dir: PathBuf,
    /// Format of the tables: csv, ecsv or fits (ECSV and FITS carry the run's metadata).
    #[arg(long, value_name = "csv|ecsv|fits", default_value = "csv")]
    pub format: TableFormat,
    /// Print the JSON summary on stdout too.
    #[arg(long)]
    pub summary: bool,
}

/// Runs the sub-command.
pub fn run(mut a: StereologyArgs) -> anyhow::Result<()> {
    limits::at_most(
        "--bins",
        a.bins,
        limits::MAX_BINS,
        "a χ² table needs several polygons per bin",
    )?;
    // The paper's defaults when no seeds are given (recorded in the summary).
    let paper_defaults = a.sd.seeds.is_none() && a.sd.poisson.is_none() && a.sd.lattice.is_none();
    if paper_defaults {
        a.sd.poisson = Some(PAPER_SEEDS);
        if a.sd.amplify.is_none() && !a.sd.periodic {
            a.sd.amplify = Some(vorocosm::config::PAPER_AMPLIFY);
        }
    }
    let ins: Vec<(&str, &std::path::Path)> =
        a.sd.seeds
            .iter()
            .map(|p| ("--seeds", p.as_path()))
            .collect();
    output::check_distinct(&[("--out-dir", &a.out_dir)], &ins)?;
    // Memory: the tessellation, one chunk of sections and every area (~6 copies of 8 B during
    // the fits) of ≤ 2.06 n^{2/3} polygons per plane.
    let mut need: MemoryNeed = a.sd.memory_need()?;
    let n = a.sd.seed_count()? as f64;
    let polys = 3.0 * a.triples as f64 * 2.06 * n.powf(2.0 / 3.0);
    need.add(
        (polys * 48.0) as u128,
        format!("~{polys:.0} polygon areas of {} planes", 3 * a.triples),
    );
    common::check_memory(&need)?;
    let pool = common::pool()?;
    let progress = Progress::start();
    let dir = StagedDir::new(&a.out_dir)?;
    let j = pool.install(|| -> anyhow::Result<serde_json::Value> {
        let t = a.sd.tessellation(&progress)?;
        let n_cells = reported_cells(&t);
        require_cells(&t, n_cells)?;
        let inner = *t.inner().unwrap_or(&t.domain().bounds);
        // Seed density of the whole (possibly amplified) domain: areas in units of λ^{-2/3}.
        let lambda = t.len() as f64 / t.domain().volume();
        let unit = lambda.powf(2.0 / 3.0);
        let planes = random_triples(a.triples, &inner, a.plane_seed)?;
        let mut areas = Vec::new();
        let (mut sides_int, mut n_int, mut sides_all, mut n_all) = (0usize, 0usize, 0usize, 0usize);
        progress.phase(&format!("sections by {} planes", planes.len()), Some(n_cells));
        visit_section_numbers(&t, &planes, Order::Id, |metas| {
            progress.inc(1);
            for m in metas {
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
            bail!(
                "only {} polygons: use more seeds or planes",
                areas.len()
            );
        }
        if a.bins > areas.len() {
            bail!(
                "--bins {} exceeds the {} polygons: use fewer bins",
                a.bins,
                areas.len()
            );
        }
        let params = StereologyParams {
            bins: a.bins,
            ..Default::default()
        };
        progress.phase(&format!("fitting the models to {} areas", areas.len()), None);
        let s = analyze_section_areas(&areas, &params)?;
        progress.phase("writing tables and figures", None);
        let meta = common::metadata(&a.sd, &t)
            .with("triples", a.triples as u64)
            .with("plane_seed", a.plane_seed)
            .with("bins", a.bins as u64)
            .with(
                "selection",
                if a.all_polygons { "all polygons of reported cells" } else { "interior polygons" },
            )
            .with("area_unit", "lambda^(-2/3)");
        let files = write_stereology_files_as(dir.path(), &areas, &s, &params, a.format, &meta)?;
        let files: Vec<String> = files
            .iter()
            .filter_map(|f| f.file_name())
            .map(|f| a.out_dir.join(f).display().to_string())
            .collect();
        let j = serde_json::json!({
            "polygons": s.polygons,
            "ks_dmax_area": s.ks_dmax_area,
            "ks_pvalue_area": s.ks_pvalue_area,
            "models": s.models,
            "moments": s.moments,
            "bins": s.bins,
            "files": files,
            "selection": if a.all_polygons { "all polygons of reported cells" } else { "interior polygons" },
            "mean_sides_interior": if n_int > 0 { Some(sides_int as f64 / n_int as f64) } else { None },
            "mean_sides_all": if n_all > 0 { Some(sides_all as f64 / n_all as f64) } else { None },
            "planes": planes.len(),
            "triples": a.triples,
            "seeds": t.len(),
            "amplify": t.domain().amplify().map(|a| a.factor),
            "amplify_of": t.domain().amplify().map(|a| a.of.name()),
            "paper_defaults": paper_defaults,
            "density": lambda,
            "rng_seed": a.sd.seed,
            "plane_seed": a.plane_seed,
            "units": {
                "area": "lambda^(-2/3)", "radius": "lambda^(-1/3)",
                "density": format!("{}^-3", a.sd.length_unit),
            },
            "meta": common::metadata(&a.sd, &t).to_json(),
        });
        let text = serde_json::to_string_pretty(&j)?;
        std::fs::write(dir.path().join("summary.json"), &text)
            .map_err(|e| anyhow::anyhow!("writing summary.json: {e}"))?;
        Ok(j)
    })?;
    dir.commit()?;
    progress.finish();
    if paper_defaults && !a.summary {
        progress::warn(&format!(
            "ran the paper's defaults (--poisson {PAPER_SEEDS} --amplify {}); results in {}",
            vorocosm::config::PAPER_AMPLIFY,
            a.out_dir.display()
        ));
    }
    if a.summary {
        output::print_json(&j)?;
    }
    Ok(())
}
