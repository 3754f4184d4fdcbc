//! `vorocosm fit --data FILE.csv --column COL [--normalize mean] [--models LIST] [--bins N]`:
//! prints, per model, the fitted parameters, χ², d_max and the bin count as JSON.

use anyhow::{anyhow, Context};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;
use vorocosm::io::table::read_csv_column;
use vorocosm::stats::{fit_model, FitMethod, FitModel, FitOptions, FitResult};

/// Arguments of `vorocosm fit`.
#[derive(Args, Debug)]
pub struct FitArgs {
    /// CSV file with a header row.
    #[arg(long)]
    data: PathBuf,
    /// Column to fit.
    #[arg(long)]
    column: String,
    /// Normalization before fitting: `mean` divides by the sample mean.
    #[arg(long)]
    normalize: Option<String>,
    /// Models, comma-separated: kiang, kiang-d, fn, exp, pvt-radius, npvt-radius, pvt-area.
    #[arg(long, default_value = "kiang,fn,exp")]
    models: String,
    /// Histogram bins for χ².
    #[arg(long, default_value_t = 30)]
    bins: usize,
    /// Fit objective: ml (maximum likelihood), lsq (least squares on the histogram) or chi2.
    #[arg(long, default_value = "ml")]
    method: String,
}

/// The JSON printed by `vorocosm fit`.
#[derive(Serialize)]
struct FitOutput {
    data: String,
    column: String,
    /// Number of values read.
    n: usize,
    /// Mean of the column before normalization.
    mean: f64,
    normalize: Option<String>,
    bins: usize,
    method: String,
    models: Vec<FitResult>,
}

/// Runs the sub-command.
pub fn run(args: FitArgs) -> anyhow::Result<()> {
    if args.bins == 0 || args.bins > 1_000_000 {
        return Err(anyhow!(
            "--bins must be between 1 and 1000000, got {}",
            args.bins
        ));
    }
    let method = FitMethod::parse(&args.method)?;
    let models: Vec<FitModel> = args
        .models
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(FitModel::parse)
        .collect::<Result<_, _>>()?;
    if models.is_empty() {
        return Err(anyhow!("--models: no model given"));
    }
    let mut x = read_csv_column(&args.data, &args.column).with_context(|| {
        format!(
            "reading column '{}' of {}",
            args.column,
            args.data.display()
        )
    })?;
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    match args.normalize.as_deref() {
        None => {}
        Some("mean") => {
            if mean.is_nan() || mean <= 0.0 {
                return Err(anyhow!(
                    "--normalize mean: the column mean is {mean}, not > 0"
                ));
            }
            x.iter_mut().for_each(|v| *v /= mean);
        }
        Some(o) => {
            return Err(anyhow!(
                "--normalize: unknown normalization '{o}' (only 'mean')"
            ))
        }
    }
    let opts = FitOptions {
        method,
        bins: args.bins,
        ..Default::default()
    };
    let mut results = Vec::new();
    for m in models {
        results.push(fit_model(&x, m, &opts).with_context(|| format!("fitting {}", m.name()))?);
    }
    let out = FitOutput {
        data: args.data.display().to_string(),
        column: args.column,
        n,
        mean,
        normalize: args.normalize,
        bins: args.bins,
        method: args.method,
        models: results,
    };
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
