//! `vorocosm meijer-g --m M --n N --a A1,A2,... --b B1,B2,... --at Z[,Z...]`: prints
//! `[{"z": ..., "value": ...}]` (DLMF §16.17 / mpmath `meijerg` parameter order).

use super::common::parse_list;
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

/// Arguments of `vorocosm meijer-g`.
#[derive(Args, Debug)]
pub struct MeijerGArgs {
    /// m: the first m of the b's enter Γ(b_j − s).
    #[arg(long)]
    m: usize,
    /// n: the first n of the a's enter Γ(1 − a_j + s).
    #[arg(long)]
    n: usize,
    /// a_1, …, a_p (comma-separated; fractions accepted; empty or omitted for p = 0).
    #[arg(long, allow_hyphen_values = true, default_value = "")]
    a: String,
    /// b_1, …, b_q.
    #[arg(long, allow_hyphen_values = true, default_value = "")]
    b: String,
    /// Arguments z ≥ 0, comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    at: String,
}

/// Runs the sub-command.
pub fn run(args: MeijerGArgs) -> anyhow::Result<()> {
    let a = parse_list(&args.a).map_err(|e| anyhow!("--a: {e}"))?;
    let b = parse_list(&args.b).map_err(|e| anyhow!("--b: {e}"))?;
    let zs = parse_list(&args.at).map_err(|e| anyhow!("--at: {e}"))?;
    if zs.is_empty() {
        return Err(anyhow!("--at: no points given"));
    }
    let g = MeijerG::new(args.m, args.n, &a, &b)?;
    let mut out = Vec::with_capacity(zs.len());
    for &z in &zs {
        let v = g.eval(z).with_context(|| format!("Meijer G at z = {z}"))?;
        out.push(Point { z, value: v });
    }
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
