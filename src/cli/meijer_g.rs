//! `vorocosm meijer-g --order M,N --upper A1,A2,... --lower B1,B2,... --at Z[,Z...]`: prints
//! `[{"z": ..., "value": ...}]` (DLMF §16.17 / mpmath `meijerg` parameter order).

use super::common::parse_list;
use super::output;
use anyhow::{anyhow, Context};
use clap::Args;
use serde::Serialize;
use vorocosm::analytic::MeijerG;

/// One output point (keys in this order).
#[derive(Serialize)]
struct Point {
    z: f64,
    value: f64,
}

const EXAMPLES: &str = "\
Examples:
  vorocosm meijer-g --order 1,0 --lower 0 --at 1            # G^{1,0}_{0,1}(z | ; 0) = e^{-z}
  vorocosm meijer-g --order 3,0 --lower 0,1/3,2/3 --at 0.5,2
  vorocosm meijer-g --order 1,1 --upper 1 --lower 1 --at 1  # 1/(1+z) · z

G^{m,n}_{p,q}(z | a_1..a_p; b_1..b_q): p and q are the lengths of --upper and --lower.";

/// Arguments of `vorocosm meijer-g`.
#[derive(Args, Debug)]
#[command(after_help = EXAMPLES)]
pub struct MeijerGArgs {
    /// M,N: the first M lower parameters enter Γ(b_j − s), the first N upper parameters
    /// Γ(1 − a_j + s).
    #[arg(long, value_name = "M,N")]
    order: String,
    /// Upper parameters a_1, …, a_p (comma-separated; fractions accepted; empty for p = 0).
    #[arg(
        long,
        value_name = "A1,...",
        allow_hyphen_values = true,
        default_value = ""
    )]
    upper: String,
    /// Lower parameters b_1, …, b_q.
    #[arg(
        long,
        value_name = "B1,...",
        allow_hyphen_values = true,
        default_value = ""
    )]
    lower: String,
    /// Arguments z ≥ 0, comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    at: String,
}

/// Runs the sub-command.
pub fn run(args: MeijerGArgs) -> anyhow::Result<()> {
    let (m, n) = args
        .order
        .split_once(',')
        .and_then(|(m, n)| {
            Some((
                m.trim().parse::<usize>().ok()?,
                n.trim().parse::<usize>().ok()?,
            ))
        })
        .ok_or_else(|| {
            anyhow!(
                "--order '{}': expected two whole numbers M,N",
                super::limits::clip(&args.order)
            )
        })?;
    let a = parse_list(&args.upper).map_err(|e| anyhow!("--upper: {e}"))?;
    let b = parse_list(&args.lower).map_err(|e| anyhow!("--lower: {e}"))?;
    let zs = parse_list(&args.at).map_err(|e| anyhow!("--at: {e}"))?;
    if zs.is_empty() {
        return Err(anyhow!("--at: no points given"));
    }
    let g = MeijerG::new(m, n, &a, &b)?;
    let mut out = Vec::with_capacity(zs.len());
    for &z in &zs {
        let v = g
            .eval(z)
            .with_context(|| format!("Meijer G at z = {z:?}"))?;
        out.push(Point { z, value: v });
    }
    output::print_json(&out)
}
