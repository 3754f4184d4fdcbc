//! `vorocosm fit --data FILE.csv --column COL [--normalize mean] [--models LIST] [--bins N]`:
//! prints, per model, the fitted parameters, χ², d_max and the bin count as JSON.

use super::limits;
use super::output;
use super::progress;
use anyhow::{anyhow, Context};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;
use vorocosm::io::table::read_csv_column;
use vorocosm::stats::{fit_model, FitMethod, FitModel, FitOptions, FitResult};

const EXAMPLES: &str = "\
Examples:
  vorocosm fit --data cells.csv --column volume --normalize mean
  vorocosm fit --data sections.csv --column area --models pvt-area,exp --bins 40 --method chi2

Prints one JSON object: per model the fitted parameter, χ² (with its degrees of freedom and
p-value), KS d_max and Anderson–Darling A² with their p-values (conservative for a fitted
parameter). The paper's models kiang, fn have mean 1: normalize volumes with --normalize mean.";

/// Arguments of `vorocosm fit`.
#[derive(Args, Debug)]
#[command(after_help = EXAMPLES)]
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
    /// Histogram bins for χ² (at most 100000).
    #[arg(long, default_value_t = 30, value_parser = limits::count::<1>, allow_hyphen_values = true)]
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
    limits::at_most(
        "--bins",
        args.bins,
        limits::MAX_BINS,
        "a histogram needs no more",
    )?;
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
    if args.normalize.is_none() && !(0.1..=10.0).contains(&mean) {
        let unit_mean: Vec<&str> = models
            .iter()
            .filter(|m| matches!(m, FitModel::Kiang | FitModel::KiangD | FitModel::FerencNeda))
            .map(|m| m.name())
            .collect();
        if !unit_mean.is_empty() {
            progress::warn(&format!(
                "the sample mean is {mean:e} but {} describe values of mean 1: give --normalize mean",
                unit_mean.join(", ")
            ));
        }
    }
    let mut results = Vec::new();
    for m in models {
        let r = fit_model(&x, m, &opts).with_context(|| format!("fitting {}", m.name()))?;
        if !r.chi2.is_finite() {
            progress::warn(&format!(
                "{}: χ² is infinite (chi2 null in the JSON, p-value 0): values fall where the model has no probability{}",
                r.model,
                if args.normalize.is_none() { "; are the data normalized (--normalize mean)?" } else { "" }
            ));
        }
        results.push(r);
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
    output::print_json(&out)
}
