//! Sub-commands of `vorocosm`. Each parses its arguments (clap derive), calls one library
//! function and writes outputs through [`output`] (staged files, stdout). The conventions every
//! sub-command follows (flags, outputs, exit statuses) are in `docs/cli.md`.
//!
//! Exit statuses: 0 success; 2 an error (bad input, a limit, an I/O error: one line on stderr);
//! 101 an internal error (a bug: one line on stderr); 130 / 143 / 129 interrupted by SIGINT /
//! SIGTERM / SIGHUP; 141 stdout closed by its reader. Every status but 0 leaves no unfinished
//! output behind.

use clap::{Parser, Subcommand};
use std::io::Write;
use std::process::ExitCode;
use std::sync::OnceLock;

pub mod catalog;
pub mod cells;
pub mod common;
pub mod corr;
pub mod curve;
pub mod fit;
pub mod lattice;
pub mod lf;
pub mod limits;
pub mod meijer_g;
pub mod mesh;
pub mod output;
pub mod progress;
pub mod reproduce;
pub mod section;
pub mod stereology;

/// Exact Voronoi geometry for the large-scale structure of the universe.
#[derive(Parser, Debug)]
#[command(name = "vorocosm", version, about, long_about = None, after_help = TOP_EXAMPLES)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
    #[command(flatten)]
    global: GlobalArgs,
}

const TOP_EXAMPLES: &str = "\
Examples:
  vorocosm cells --poisson 1e5 --side 100 --length-unit Mpc/h --summary
  vorocosm section --poisson 1e5 --triples 5 --out sections.csv
  vorocosm reproduce --out-dir out/reproduce

Exit status: 0 success, 2 error (one line on stderr), 101 internal error, 130/143 interrupted
(SIGINT/SIGTERM), 141 stdout closed by its reader. See docs/cli.md.";

/// Options every sub-command accepts (before or after its name).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct GlobalArgs {
    /// Worker threads [default: all cores; at most 4 × cores].
    #[arg(long, value_name = "T", global = true, value_parser = limits::count::<1>, allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// Memory a run may use, e.g. 8G or 512M (powers of 1024) [default: the available memory:
    /// MemAvailable, the cgroup limit and ulimit -v, whichever is smallest]. A run that needs
    /// more is refused before it allocates.
    #[arg(long, value_name = "SIZE", global = true, value_parser = limits::size)]
    pub max_memory: Option<u64>,
    /// No progress bar and no warnings on stderr (errors are still printed).
    #[arg(long, short = 'q', global = true)]
    pub quiet: bool,
}

static GLOBAL: OnceLock<GlobalArgs> = OnceLock::new();

/// The global options of this run.
pub fn global() -> GlobalArgs {
    GLOBAL.get().cloned().unwrap_or_default()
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
    /// The paper's pixel-lattice method and its error against the exact cells.
    Lattice(lattice::LatticeArgs),
    /// Exact sections of the cells by planes (V_p(2,3)) or spheres (V_s(2,3)).
    Section(section::SectionArgs),
    /// The paper's stereology check on exact sections: areas against F_A and fitted models.
    Stereology(stereology::StereologyArgs),
    /// Evaluate a named analytic curve of the paper (PDF, DF or SF) at points.
    Curve(curve::CurveArgs),
    /// Evaluate the Meijer G-function G^{m,n}_{p,q}(z | a; b) for real parameters.
    MeijerG(meijer_g::MeijerGArgs),
    /// Fit the paper's one-parameter models to a CSV column (χ², KS, Anderson–Darling).
    Fit(fit::FitArgs),
    /// Two-point correlation functions with exact pair counts (Corrfunc-compatible columns).
    Corr(corr::CorrArgs),
}

/// Prints a clap error as one line (help and version go to stdout, checked).
fn clap_exit(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            let text = e.render().to_string();
            return match output::print_text(text.trim_end()) {
                Ok(()) => ExitCode::SUCCESS,
                Err(err) => finish_error(&err),
            };
        }
        _ => {}
    }
    let sub = std::env::args()
        .skip(1)
        .find(|a| !a.starts_with('-'))
        .filter(|a| {
            Cli::command_names().iter().any(|n| n == a) && e.kind() != ErrorKind::InvalidSubcommand
        });
    let hint = match sub {
        Some(s) => format!("see 'vorocosm {s} --help'"),
        None => "see 'vorocosm --help'".to_string(),
    };
    let msg = if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
        "a sub-command is required".to_string()
    } else {
        let text = e.render().to_string();
        let first: Vec<&str> = text
            .lines()
            .take_while(|l| !l.trim().is_empty())
            .map(str::trim)
            .collect();
        first.join(" ")
    };
    let msg = msg.strip_prefix("error: ").unwrap_or(&msg).to_string();
    common::print_error_line(&format!("{msg} ({hint})"));
    ExitCode::from(2)
}

impl Cli {
    fn command_names() -> Vec<String> {
        use clap::CommandFactory;
        Cli::command()
            .get_subcommands()
            .map(|c| c.get_name().to_string())
            .collect()
    }
}

/// Maps a failed run to its exit status, printing one line unless stdout was closed.
fn finish_error(e: &anyhow::Error) -> ExitCode {
    output::remove_unfinished();
    progress::clear();
    if output::stdout_closed() || output::note_broken_pipe(e) {
        return ExitCode::from(141);
    }
    common::report_error(e);
    ExitCode::from(2)
}

/// Removes unfinished outputs and exits with 128 + signal on SIGINT, SIGTERM and SIGHUP; turns a
/// panic into one line (and the clean-up).
fn install_handlers() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    if let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) {
        std::thread::spawn(move || {
            if let Some(sig) = signals.forever().next() {
                output::remove_unfinished();
                progress::clear();
                let name = match sig {
                    SIGINT => "SIGINT",
                    SIGTERM => "SIGTERM",
                    _ => "SIGHUP",
                };
                let _ = writeln!(
                    std::io::stderr(),
                    "interrupted by {name}: unfinished outputs removed"
                );
                std::process::exit(128 + sig);
            }
        });
    }
    static PANICKED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
    std::panic::set_hook(Box::new(|info| {
        output::remove_unfinished();
        progress::clear();
        if PANICKED.swap(true, std::sync::atomic::Ordering::SeqCst) {
            return;
        }
        let what = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "panic".into());
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        common::print_error_line(&format!(
            "internal error (a bug: please report it with the command line): {what}{at}"
        ));
    }));
}

/// Parses the command line, runs the sub-command and maps the outcome to the exit status.
pub fn run() -> ExitCode {
    install_handlers();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => return clap_exit(e),
    };
    progress::set_quiet(cli.global.quiet);
    let _ = GLOBAL.set(cli.global.clone());
    let result: anyhow::Result<()> = match cli.command {
        Command::Cells(a) => cells::run(a),
        Command::Catalog(a) => catalog::run(*a),
        Command::Reproduce(a) => reproduce::run(a),
        Command::Lf(a) => lf::run(a),
        Command::Mesh(a) => mesh::run(a),
        Command::Lattice(a) => lattice::run(a),
        Command::Section(a) => section::run(a),
        Command::Stereology(a) => stereology::run(a),
        Command::Curve(a) => curve::run(a),
        Command::MeijerG(a) => meijer_g::run(a),
        Command::Fit(a) => fit::run(a),
        Command::Corr(a) => corr::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => finish_error(&e),
    }
}
