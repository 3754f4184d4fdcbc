//! Sub-commands of `vorocosm`. Each parses its arguments (clap derive), calls one library
//! function and writes outputs through `vorocosm::io`. Errors print one line on stderr and exit
//! with code 2.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

pub mod catalog;
pub mod cells;
pub mod common;
pub mod curve;
pub mod fit;
pub mod lf;
pub mod meijer_g;
pub mod mesh;
pub mod reproduce;
pub mod section;
pub mod stereology;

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
    /// Compute exact Voronoi cells: tables and a JSON summary.
    Cells(cells::CellsArgs),
    /// Mock galaxy catalogs on the exact faces, edges or vertices, through survey geometries.
    Catalog(Box<catalog::CatalogArgs>),
    /// Run the paper's experiments (embedded default configuration) and write a report.
    Reproduce(reproduce::ReproduceArgs),
    /// Luminosity functions, N(z), the photometric maximum and Malmquist completeness.
    Lf(lf::LfArgs),
    /// Exact face meshes for ParaView and other viewers (VTK, VTU, PLY, OBJ).
    Mesh(mesh::MeshArgs),
    /// Exact sections of the cells by planes (V_p(2,3)) or spheres (V_s(2,3)).
    Section(section::SectionArgs),
    /// The paper's stereology check on exact sections: areas against F_A and fitted models.
    Stereology(stereology::StereologyArgs),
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
        Command::Cells(a) => cells::run(a),
        Command::Catalog(a) => catalog::run(*a),
        Command::Reproduce(a) => reproduce::run(a),
        Command::Lf(a) => lf::run(a),
        Command::Mesh(a) => mesh::run(a),
        Command::Section(a) => section::run(a),
        Command::Stereology(a) => stereology::run(a),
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
