//! `vorocosm cells`: compute the Voronoi cells, write tables, print a summary.

use super::common::SeedDomainArgs;
use anyhow::Context;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;
use vorocosm::cells::stats::{CellNumbers, CellStats};
use vorocosm::cells::{Order, Selection};

/// Compute exact Voronoi cells.
#[derive(clap::Args, Debug)]
pub struct CellsArgs {
    #[command(flatten)]
    pub sd: SeedDomainArgs,
    /// Cells table (id,x,y,z,volume,area,faces,vertices,edges).
    #[arg(long, value_name = "cells.csv")]
    pub out: Option<PathBuf>,
    /// Faces table (cell,neighbor,area,vertices,nx,ny,nz); neighbor < 0 is a wall.
    #[arg(long, value_name = "faces.csv")]
    pub faces: Option<PathBuf>,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    pub summary: bool,
}

fn create(p: &PathBuf) -> anyhow::Result<std::io::BufWriter<std::fs::File>> {
    let f = std::fs::File::create(p).with_context(|| format!("creating {}", p.display()))?;
    Ok(std::io::BufWriter::new(f))
}

/// Runs the sub-command.
pub fn run(a: CellsArgs) -> anyhow::Result<()> {
    let pool = a.sd.pool()?;
    let threads = pool.current_num_threads();
    pool.install(|| -> anyhow::Result<()> {
        let t = a.sd.tessellation()?;
        let start = Instant::now();
        let mut stats = CellStats::default();
        let mut cw = a.out.as_ref().map(create).transpose()?;
        let mut fw = a.faces.as_ref().map(create).transpose()?;
        if let Some(w) = cw.as_mut() {
            writeln!(w, "{}", vorocosm::io::csv::CELLS_HEADER)?;
        }
        if let Some(w) = fw.as_mut() {
            writeln!(w, "{}", vorocosm::io::csv::FACES_HEADER)?;
        }
        if cw.is_none() && fw.is_none() {
            t.visit_numbers(&Selection::All, Order::Spatial, |n| {
                stats.add(&n);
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
                        io_err.get_or_insert(e);
                    }
                    Ok(())
                },
            )?;
            if let Some(e) = io_err {
                return Err(e).context("writing the tables");
            }
            if let Some(mut w) = cw {
                w.flush().context("writing the cells table")?;
            }
            if let Some(mut w) = fw {
                w.flush().context("writing the faces table")?;
            }
        }
        let seconds = start.elapsed().as_secs_f64();
        if a.summary {
            let s = stats.summary();
            let box_volume = match t.inner() {
                Some(b) => b.volume(),
                None => t.domain().volume(),
            };
            let (exact, sos, unresolved) = vorocosm::geom::predicates::exact_path_counters();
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
            });
            println!("{}", serde_json::to_string_pretty(&j)?);
        }
        Ok(())
    })
}
