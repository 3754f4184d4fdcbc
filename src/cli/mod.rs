//! Sub-commands of `vorocosm`. Each parses its arguments (clap derive), calls one library
//! function and writes outputs through `vorocosm::io`. Errors print one line on stderr and exit
//! with code 2.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

pub mod common;
pub mod curve;
pub mod fit;
pub mod meijer_g;

/// Exact Voronoi geometry for the large-scale structure of the universe.
#[derive(Parser, Debug)]
#[command(name = "vorocosm", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    // Sub-commands are registered here, one line each; implementations live in sibling files.
    /// Evaluate a named analytic curve of the paper (PDF, DF or SF) at points.
    Curve(curve::CurveArgs),
    /// Evaluate the Meijer G-function G^{m,n}_{p,q}(z | a; b) for real parameters.
    MeijerG(meijer_g::MeijerGArgs),
    /// Fit the paper's one-parameter models to a CSV column (χ², KS d_max).
    Fit(fit::FitArgs),
}

/// Parses the command line, runs the sub-command and maps errors to exit code 2.
pub fn run() -> ExitCode {
    let cli = Cli::parse();
    let result: anyhow::Result<()> = match cli.command {
        Command::Curve(a) => curve::run(a),
        Command::MeijerG(a) => meijer_g::run(a),
        Command::Fit(a) => fit::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            common::report_error(&e);
            ExitCode::from(2)
        }
    }
}
