//! `vorocosm curve NAME --at X[,X...] [--param NAME=VALUE ...]`: prints
//! `[{"x": ..., "value": ...}, ...]`.

use super::common::{parse_list, parse_number};
use super::output;
use anyhow::{anyhow, Context};
use clap::Args;
use serde::Serialize;
use std::collections::BTreeMap;
use vorocosm::analytic::curves::{curve_names, NamedCurve};

const EXAMPLES: &str = "\
Examples:
  vorocosm curve --list
  vorocosm curve kiang-pdf --param c=3.31 --at 0.5,1,2
  vorocosm curve pvt-section-area-sf --at 10,20 --ln

Prints [{\"x\": …, \"value\": …}] on stdout. x is in the curve's own units (normalized
volumes, areas in λ^{-2/3}, radii in λ^{-1/3}: see docs/analytic.md).";

/// Arguments of `vorocosm curve`.
#[derive(Args, Debug)]
#[command(after_help = EXAMPLES)]
pub struct CurveArgs {
    /// Curve name, e.g. kiang-pdf, fn-sf, pvt-section-area-df (see --list).
    #[arg(required_unless_present = "list")]
    name: Option<String>,
    /// Points, comma-separated (fractions like 7/3 accepted).
    #[arg(long, allow_hyphen_values = true, required_unless_present = "list")]
    at: Option<String>,
    /// A parameter NAME=VALUE (repeatable, or comma-separated: c=2,rho=1).
    #[arg(long = "param", allow_hyphen_values = true)]
    params: Vec<String>,
    /// Also print "ln_value" (finite where the value underflows, e.g. far survival tails).
    #[arg(long)]
    ln: bool,
    /// List the curve names and exit.
    #[arg(long)]
    list: bool,
}

/// One output point (keys in this order).
#[derive(Serialize)]
struct Point {
    x: f64,
    value: f64,
    /// Present with --ln (null where the logarithm is −∞).
    #[serde(skip_serializing_if = "Option::is_none")]
    ln_value: Option<Option<f64>>,
}

/// Parses `NAME=VALUE` items (each may hold several comma-separated pairs).
fn parse_params(items: &[String]) -> anyhow::Result<BTreeMap<String, f64>> {
    let mut out = BTreeMap::new();
    for item in items {
        for pair in item.split(',').filter(|s| !s.trim().is_empty()) {
            let (k, v) = pair
                .split_once('=')
                .ok_or_else(|| anyhow!("--param '{pair}': expected NAME=VALUE"))?;
            let k = k.trim().to_string();
            let v = parse_number(v).map_err(|e| anyhow!("--param {k}: {e}"))?;
            if out.insert(k.clone(), v).is_some() {
                return Err(anyhow!("--param {k} given twice"));
            }
        }
    }
    Ok(out)
}

/// Runs the sub-command.
pub fn run(args: CurveArgs) -> anyhow::Result<()> {
    if args.list {
        return output::print_json(&curve_names());
    }
    let name = args.name.unwrap_or_default();
    let xs = parse_list(args.at.as_deref().unwrap_or("")).map_err(|e| anyhow!("--at: {e}"))?;
    if xs.is_empty() {
        return Err(anyhow!("--at: no points given"));
    }
    let params = parse_params(&args.params)?;
    let curve = NamedCurve::new(&name, &params)?;
    let mut out = Vec::with_capacity(xs.len());
    for &x in &xs {
        let (value, ln) = curve
            .eval_with_ln(x)
            .with_context(|| format!("curve {name} at x = {x:?}"))?;
        out.push(Point {
            x,
            value,
            ln_value: if args.ln {
                Some(ln.is_finite().then_some(ln))
            } else {
                None
            },
        });
    }
    output::print_json(&out)
}
