//! `vorocosm reproduce`: run the paper's experiments on the embedded default configuration.

use anyhow::Context;
use std::path::PathBuf;
use vorocosm::reproduce::{run_reproduce, ReproduceConfig};

/// Run every available experiment of the paper and write a report.
#[derive(clap::Args, Debug)]
pub struct ReproduceArgs {
    /// Configuration (JSON) overriding the embedded defaults field by field.
    #[arg(long, value_name = "FILE.json")]
    pub config: Option<PathBuf>,
    /// Output directory for report.md, summary.json and tables.
    #[arg(long, value_name = "DIR", default_value = "out/reproduce")]
    pub out: PathBuf,
    /// Print the embedded default configuration and exit.
    #[arg(long)]
    pub print_config: bool,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "T")]
    pub threads: Option<usize>,
}

/// Runs the sub-command.
pub fn run(a: ReproduceArgs) -> anyhow::Result<()> {
    let cfg: ReproduceConfig = match &a.config {
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            serde_json::from_str(&text).with_context(|| format!("parsing {}", p.display()))?
        }
        None => ReproduceConfig::default(),
    };
    if a.print_config {
        println!("{}", serde_json::to_string_pretty(&cfg)?);
        return Ok(());
    }
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = a.threads {
        anyhow::ensure!(t > 0, "--threads must be at least 1");
        b = b.num_threads(t);
    }
    let pool = b.build()?;
    let rep = pool.install(|| run_reproduce(&cfg, &a.out))?;
    let md = std::fs::read_to_string(a.out.join("report.md"))?;
    println!("{md}");
    eprintln!(
        "wrote {} and {} ({} statistics rows)",
        a.out.join("report.md").display(),
        a.out.join("summary.json").display(),
        rep.statistics.len()
    );
    Ok(())
}
