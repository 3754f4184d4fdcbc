//! The correlation-function experiments of `docs/clustering.md` at full size (the same code as
//! the `reproduce` phase, `vorocosm::reproduce::clustering`, with a configuration).
//!
//! `cargo run --release --example clustering_experiments -- OUT_DIR [CONFIG.json]`
//!
//! CONFIG is a `ClusteringConfig` as JSON (missing fields take the defaults), e.g.
//! `{"structures": {"realisations": 20}, "vertex_seeds": 100000, "sdss_random_factor": 3}`.
//! Writes OUT_DIR/clustering/ (tables, figures), prints the report section and the JSON outcome.

use std::path::Path;
use vorocosm::reproduce::clustering::{report_md, run_clustering, ClusteringConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = args
        .get(1)
        .ok_or("usage: clustering_experiments OUT_DIR [CONFIG.json]")?;
    let cfg: ClusteringConfig = match args.get(2) {
        Some(p) => serde_json::from_str(&std::fs::read_to_string(p)?)?,
        None => ClusteringConfig::default(),
    };
    cfg.validate()?;
    let o = run_clustering(
        &cfg,
        vorocosm::config::DEFAULT_RNG_SEED,
        Path::new(out),
        Some(Path::new("../shared/data/sdss-dr7-vollim.fits")),
    )?;
    println!("{}", report_md(&o));
    println!("{}", serde_json::to_string_pretty(&o)?);
    Ok(())
}
