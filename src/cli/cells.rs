//! `vorocosm cells`: compute the Voronoi cells, write tables, print a summary.

use super::common::{self, SeedDomainArgs};
use super::output::{self, OutFile};
use super::progress::Progress;
use anyhow::bail;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;
use vorocosm::cells::stats::{CellNumbers, CellStats};
use vorocosm::cells::{Order, Selection, Tessellation};

const EXAMPLES: &str = "\
Examples:
  vorocosm cells --poisson 1e5 --side 100 --length-unit Mpc/h --summary
  vorocosm cells --seeds seeds.csv --box 0,0,0,50,50,50 --periodic --out cells.csv --faces faces.csv
  vorocosm cells --lattice bcc --per-side 16 --periodic --out - | head

Units: x,y,z in the length unit L; volume L³; area L². Tables are written complete or not at all.";

/// Compute exact Voronoi cells.
#[derive(clap::Args, Debug)]
#[command(after_help = EXAMPLES)]
pub struct CellsArgs {
    #[command(flatten)]
    pub sd: SeedDomainArgs,
    /// Cells table (id,x,y,z,volume,area,faces,vertices,edges), `-` for stdout.
    #[arg(long, value_name = "cells.csv")]
    pub out: Option<PathBuf>,
    /// Faces table (cell,neighbor,area,vertices,nx,ny,nz; neighbor < 0 is a wall), `-` for
    /// stdout.
    #[arg(long, value_name = "faces.csv")]
    pub faces: Option<PathBuf>,
    /// Print a JSON summary (statistics and run metadata) on stdout.
    #[arg(long)]
    pub summary: bool,
}

/// Number of cells the visit will report.
pub fn reported_cells(t: &Tessellation) -> u64 {
    match t.inner() {
        None => t.len() as u64,
        Some(_) => (0..t.len() as u32).filter(|&i| t.is_reported(i)).count() as u64,
    }
}

/// Refuses an analysis box that holds no seed (the amplify guard with too few seeds).
///
/// # Errors
/// No cell is reported.
pub fn require_cells(t: &Tessellation, n: u64) -> anyhow::Result<()> {
    if n == 0 {
        match t.inner() {
            Some(b) => bail!(
                "no seed lies in the analysis box ({:?} .. {:?}): with --amplify the {} seeds fill the enlarged box; use more seeds or a smaller factor",
                b.lo,
                b.hi,
                t.len()
            ),
            None => bail!("no cell to report"),
        }
    }
    Ok(())
}

/// Runs the sub-command.
pub fn run(a: CellsArgs) -> anyhow::Result<()> {
    let mut outs = Vec::new();
    if let Some(p) = &a.out {
        outs.push(("--out", p.as_path()));
    }
    if let Some(p) = &a.faces {
        outs.push(("--faces", p.as_path()));
    }
    if a.summary {
        outs.push(("--summary", std::path::Path::new("-")));
    }
    if outs.is_empty() {
        bail!("nothing to write: give --out FILE, --faces FILE or --summary");
    }
    let ins: Vec<(&str, &std::path::Path)> =
        a.sd.seeds
            .iter()
            .map(|p| ("--seeds", p.as_path()))
            .collect();
    output::check_distinct(&outs, &ins)?;
    common::check_memory(&a.sd.memory_need()?)?;
    let pool = common::pool()?;
    let threads = pool.current_num_threads();
    let progress = Progress::start();
    pool.install(|| -> anyhow::Result<()> {
        let t = a.sd.tessellation(&progress)?;
        let n_cells = reported_cells(&t);
        require_cells(&t, n_cells)?;
        let start = Instant::now();
        let mut stats = CellStats::default();
        let mut cw = a.out.as_deref().map(OutFile::create).transpose()?;
        let mut fw = a.faces.as_deref().map(OutFile::create).transpose()?;
        if let Some(w) = cw.as_mut() {
            writeln!(w, "{}", vorocosm::io::csv::CELLS_HEADER)?;
        }
        if let Some(w) = fw.as_mut() {
            writeln!(w, "{}", vorocosm::io::csv::FACES_HEADER)?;
        }
        progress.phase("cells", Some(n_cells));
        if cw.is_none() && fw.is_none() {
            t.visit_numbers(&Selection::All, Order::Spatial, |n| {
                stats.add(&n);
                progress.inc(1);
                Ok(())
            })?;
        } else {
            // Rows are formatted in parallel (in the map), written in id order (in the sink).
            let (want_c, want_f) = (cw.is_some(), fw.is_some());
            let mut io_err: Option<std::io::Error> = None;
            t.visit(
                &Selection::All,
                Order::Id,
                |c| {
                    let mut row = Vec::new();
                    let mut frows = Vec::new();
                    if want_c {
                        let _ = vorocosm::io::csv::write_cell_row(&mut row, c);
                    }
                    if want_f {
                        let _ = vorocosm::io::csv::write_face_rows(&mut frows, c);
                    }
                    (CellNumbers::from(c), row, frows)
                },
                |(n, row, frows)| {
                    stats.add(&n);
                    progress.inc(1);
                    if io_err.is_some() {
                        return Ok(());
                    }
                    let r = (|| -> std::io::Result<()> {
                        if let Some(w) = cw.as_mut() {
                            w.write_all(&row)?;
                        }
                        if let Some(w) = fw.as_mut() {
                            w.write_all(&frows)?;
                        }
                        Ok(())
                    })();
                    if let Err(e) = r {
                        io_err = Some(e);
                        // Stop the visit: nothing more can be written.
                        return Err(vorocosm::Error::Internal("write failed".into()));
                    }
                    Ok(())
                },
            )
            .or_else(|e| if io_err.is_some() { Ok(()) } else { Err(e) })?;
            if let Some(e) = io_err {
                return Err(e.into());
            }
            progress.phase("writing the tables", None);
            output::finish_all(cw.into_iter().chain(fw).collect())?;
        }
        let seconds = start.elapsed().as_secs_f64();
        if a.summary {
            let s = stats.summary();
            let box_volume = match t.inner() {
                Some(b) => b.volume(),
                None => t.domain().volume(),
            };
            let (exact, sos, unresolved) = vorocosm::geom::predicates::exact_path_counters();
            let u = &a.sd.length_unit;
            let j = serde_json::json!({
                "cells": s.cells,
                "box_volume": box_volume,
                "volume_sum": s.volume_sum,
                "mean_volume": s.mean_volume,
                "var_volume": s.var_volume,
                "var_volume_normalized": s.var_volume_normalized,
                "mean_faces": s.mean_faces,
                "var_faces": s.var_faces,
                "mean_vertices": s.mean_vertices,
                "mean_edges": s.mean_edges,
                "mean_area": s.mean_area,
                "wall_cells": s.wall_cells,
                "seeds": t.len(),
                "periodic": t.domain().periodic,
                "amplify": a.sd.amplify,
                "amplify_of": a.sd.amplify.map(|_| a.sd.amplify_of.name()),
                "rng_seed": a.sd.seed,
                "seconds": seconds,
                "threads": threads,
                "exact_evaluations": exact,
                "ties_broken": sos,
                "unresolved_ties": unresolved,
                "version": env!("CARGO_PKG_VERSION"),
                "units": {
                    "box_volume": format!("{u}^3"), "volume_sum": format!("{u}^3"),
                    "mean_volume": format!("{u}^3"), "var_volume": format!("{u}^6"),
                    "mean_area": format!("{u}^2"), "seconds": "s",
                },
                "meta": common::metadata(&a.sd, &t).to_json(),
            });
            progress.finish();
            output::print_json(&j)?;
        }
        Ok(())
    })
}
