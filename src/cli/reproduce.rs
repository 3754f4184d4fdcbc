//! `vorocosm reproduce`: run the paper's experiments on the embedded default configuration.

use super::common;
use super::limits::{self, MemoryNeed};
use super::output::{self, StagedDir};
use super::progress::Progress;
use anyhow::Context;
use std::path::{Path, PathBuf};
use vorocosm::reproduce::{run_reproduce, ReproduceConfig};

const EXAMPLES: &str = "\
Examples:
  vorocosm reproduce
  vorocosm reproduce --print-config > my.json   # edit, then:
  vorocosm reproduce --config my.json --out-dir out/run2 --summary

Prints report.md on stdout (summary.json instead with --summary). The output folder appears
only when every experiment has finished; an existing folder keeps its other files.";

/// Run every available experiment of the paper and write a report.
#[derive(clap::Args, Debug)]
#[command(after_help = EXAMPLES)]
pub struct ReproduceArgs {
    /// Configuration (a JSON object) overriding the embedded defaults field by field; every
    /// field is checked before anything runs.
    #[arg(long, value_name = "FILE.json")]
    pub config: Option<PathBuf>,
    /// Output folder for report.md, summary.json, tables, meshes and figures.
    #[arg(long, value_name = "DIR", default_value = "out/reproduce")]
    pub out_dir: PathBuf,
    /// Print the configuration (the embedded defaults, or --config merged into them) and exit.
    #[arg(long)]
    pub print_config: bool,
    /// Print summary.json on stdout instead of the report.
    #[arg(long)]
    pub summary: bool,
}

/// Reads and checks a configuration file.
fn read_config(p: &Path) -> anyhow::Result<ReproduceConfig> {
    let bytes = std::fs::read(p).with_context(|| format!("reading {}", p.display()))?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        anyhow::anyhow!(
            "{}: not a UTF-8 text file (byte {}): expected a JSON object",
            p.display(),
            e.valid_up_to()
        )
    })?;
    let v: serde_json::Value =
        serde_json::from_str(text).with_context(|| format!("parsing {}", p.display()))?;
    if !v.is_object() {
        anyhow::bail!(
            "{}: expected a JSON object of configuration fields (see --print-config), found {}",
            p.display(),
            match v {
                serde_json::Value::Array(_) => "an array",
                serde_json::Value::String(_) => "a string",
                serde_json::Value::Number(_) => "a number",
                serde_json::Value::Bool(_) => "a boolean",
                _ => "null",
            }
        );
    }
    serde_json::from_value(v).with_context(|| format!("{}", p.display()))
}

/// Runs the sub-command.
pub fn run(a: ReproduceArgs) -> anyhow::Result<()> {
    let cfg: ReproduceConfig = match &a.config {
        Some(p) => read_config(p)?,
        None => ReproduceConfig::default(),
    };
    let cfg_name = a
        .config
        .as_ref()
        .map(|p| p.display().to_string())
        .unwrap_or_else(|| "the configuration".into());
    cfg.validate().with_context(|| cfg_name.clone())?;
    if a.print_config {
        return output::print_json(&cfg);
    }
    let (seeds, mesh_cells) = cfg.peak_seeds();
    let mut need = MemoryNeed::default();
    need.add(
        seeds as u128 * limits::BYTES_PER_SEED as u128,
        format!("{seeds} seeds at ~{} B each", limits::BYTES_PER_SEED),
    );
    need.add(
        mesh_cells as u128 * 3000,
        format!("a mesh of {mesh_cells} cells"),
    );
    common::check_memory(&need)?;
    if let Some(p) = &a.config {
        if output::check_distinct(&[("--out-dir", &a.out_dir)], &[("--config", p)]).is_err() {
            anyhow::bail!("--out-dir {} is the --config file", a.out_dir.display());
        }
    }
    let pool = common::pool()?;
    let progress = Progress::start();
    let dir = StagedDir::new(&a.out_dir)?;
    let rep =
        pool.install(|| run_reproduce(&cfg, dir.path(), &|phase| progress.phase(phase, None)))?;
    let md = std::fs::read_to_string(dir.path().join("report.md")).context("reading report.md")?;
    let js =
        std::fs::read_to_string(dir.path().join("summary.json")).context("reading summary.json")?;
    dir.commit()?;
    progress.finish();
    output::print_text(if a.summary { &js } else { &md })?;
    if !super::progress::quiet() {
        use std::io::Write;
        let _ = writeln!(
            std::io::stderr(),
            "wrote {} and {} ({} statistics rows)",
            a.out_dir.join("report.md").display(),
            a.out_dir.join("summary.json").display(),
            rep.statistics.len()
        );
    }
    Ok(())
}
