//! `vorocosm cells`: compute the Voronoi cells, write tables, print a summary.

use super::common::{self, SeedDomainArgs};
use super::output;
use super::progress::Progress;
use anyhow::bail;
use rayon::prelude::*;
use std::path::PathBuf;
use std::time::Instant;
use vorocosm::cells::stats::{CellNumbers, CellStats};
use vorocosm::cells::{Order, Selection, Tessellation};
use vorocosm::geom::Vec3;
use vorocosm::io::cell_table::{
    cell_columns, encode_cell_numbers, encode_face_rows, face_columns, push_face_rows, FaceRow,
};
use vorocosm::io::table::{RowEncoder, TableFormat, TableWriter};

const EXAMPLES: &str = "\
Examples:
  vorocosm cells --poisson 1e5 --side 100 --length-unit Mpc/h --summary
  vorocosm cells --seeds seeds.csv --box 0,0,0,50,50,50 --periodic --out cells.csv --faces faces.csv
  vorocosm cells --lattice bcc --per-side 16 --periodic --out - | head
  vorocosm cells --seeds gals.fits --columns px,py,pz --id-column objid --side 500 --out cells.ecsv

Tables: CSV (one header row), ECSV (astropy: units, dtypes and the run's metadata in a YAML
header) or FITS BINTABLE, by extension or --format. Ids are the input's (--id-column, a column
named id, or voro++'s first column), else seed rows.
Rows are in increasing seed id order. The cells table holds the summary's numbers (the same bits
with or without --faces; volume and area agree with the face rows to rounding, ~1e-15 relative).
Units: x,y,z in the length unit L; volume L³; area L². Tables are written complete or not at all.";

/// Compute exact Voronoi cells.
#[derive(clap::Args, Debug)]
#[command(after_help = EXAMPLES)]
pub struct CellsArgs {
    #[command(flatten)]
    pub sd: SeedDomainArgs,
    /// Cells table (id,x,y,z,volume,area,faces,vertices,edges): .csv, .ecsv or .fits; `-` for
    /// stdout (CSV).
    #[arg(long, value_name = "cells.csv")]
    pub out: Option<PathBuf>,
    /// Faces table (cell,neighbor,area,vertices,nx,ny,nz; neighbor < 0 is a wall): .csv, .ecsv
    /// or .fits; `-` for stdout (CSV).
    #[arg(long, value_name = "faces.csv")]
    pub faces: Option<PathBuf>,
    /// Table format of --out and --faces: csv, ecsv or fits [default: from the extension].
    #[arg(long, value_name = "csv|ecsv|fits")]
    pub format: Option<TableFormat>,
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

/// A bound on the heap bytes of a cell's encoded rows (the window budget of the id-order visit):
/// the buffer starts with room for one row (25 bytes per column), the face rows reserve 128
/// bytes per row, and it grows by doubling.
fn encoder_bytes(e: &RowEncoder) -> usize {
    let rows = usize::try_from(e.rows()).unwrap_or(usize::MAX);
    (2 * e.len()).max(rows.saturating_mul(128)).max(512)
}

/// Cells per batch of face rows encoded in parallel by [`RowBatch`], and per encoder (one
/// parallel task) in such a batch.
const FACE_BATCH: usize = 1024;
const FACE_BATCH_TASK: usize = 64;
/// The same for the cells table: a row is ~15 times smaller than a cell's face rows, so its
/// tasks take 8 times as many cells, 8 tasks a batch (a batch's 48-byte rows, 192 kB, stay in
/// the L2 cache until they are encoded).
const CELL_BATCH: usize = 4 * 1024;
const CELL_BATCH_TASK: usize = 512;

/// The rows of cells in the visit order, kept in binary form (`T`), encoded a batch of cells
/// ([`FACE_BATCH`], [`CELL_BATCH`]) at a time in parallel on the run's pool and written in order. For the faces table the
/// encoding then runs apart from the clipping and the finish (on `S` they share the caches
/// badly: the clipping's cache misses rise ~10× next to the finish and the encoder), and a
/// window holds the binary rows (48 bytes a face) instead of ~92 bytes of text; for the cells
/// table the encoding no longer runs on one thread while the others wait.
struct RowBatch<'a, T, E> {
    proto: RowEncoder,
    ids: Option<&'a [i64]>,
    cells: Vec<T>,
    /// Cells per batch and per parallel task.
    cap: usize,
    task: usize,
    encode: E,
}

impl<'a, T: Sync, E: Fn(&mut RowEncoder, &T, Option<&[i64]>) + Sync> RowBatch<'a, T, E> {
    fn new(
        proto: RowEncoder,
        ids: Option<&'a [i64]>,
        (cap, task): (usize, usize),
        encode: E,
    ) -> Self {
        RowBatch {
            proto,
            ids,
            cells: Vec::with_capacity(cap),
            cap,
            task,
            encode,
        }
    }

    /// Adds the next cell's rows; a full batch is encoded and written.
    fn push(&mut self, w: &mut TableWriter, rows: T) -> vorocosm::Result<()> {
        self.cells.push(rows);
        if self.cells.len() >= self.cap {
            self.flush(w)?;
        }
        Ok(())
    }

    /// Encodes and writes the pending rows, in order.
    fn flush(&mut self, w: &mut TableWriter) -> vorocosm::Result<()> {
        let (proto, ids, encode) = (&self.proto, self.ids, &self.encode);
        let encoded: Vec<RowEncoder> = self
            .cells
            .par_chunks(self.task)
            .map(|chunk| {
                let mut e = proto.clone();
                for c in chunk {
                    encode(&mut e, c, ids);
                }
                e
            })
            .collect();
        self.cells.clear();
        for mut e in encoded {
            w.write_encoded(&mut e)?;
        }
        Ok(())
    }
}

/// Runs the sub-command.
pub fn run(a: CellsArgs) -> anyhow::Result<()> {
    output::check_run_outputs(
        &[("--out", a.out.as_deref()), ("--faces", a.faces.as_deref())],
        a.summary,
        a.sd.seeds.as_deref(),
        "--out FILE, --faces FILE or --summary",
    )?;
    common::check_memory(&a.sd.memory_need()?)?;
    let pool = common::pool()?;
    let threads = pool.current_num_threads();
    let progress = Progress::start();
    pool.install(|| -> anyhow::Result<()> {
        let (t, ids, id_column) = a.sd.tessellation_with_ids(&progress)?;
        let ids = ids.as_deref();
        let n_cells = reported_cells(&t);
        require_cells(&t, n_cells)?;
        let mut meta = common::metadata(&a.sd, &t);
        if let Some(c) = &id_column {
            meta = meta.with("id_column", c.as_str());
        }
        let start = Instant::now();
        let mut stats = CellStats::default();
        let mut cw = a
            .out
            .as_deref()
            .map(|p| {
                TableWriter::create(
                    p,
                    super::output::table_format(p, a.format),
                    &cell_columns(&meta),
                    &meta,
                )
            })
            .transpose()?;
        let mut fw = a
            .faces
            .as_deref()
            .map(|p| {
                TableWriter::create(
                    p,
                    super::output::table_format(p, a.format),
                    &face_columns(&meta),
                    &meta,
                )
            })
            .transpose()?;
        progress.phase("cells", Some(n_cells));
        if cw.is_none() && fw.is_none() {
            t.visit_numbers(&Selection::All, Order::Spatial, |n| {
                stats.add(&n);
                progress.inc(1);
                Ok(())
            })?;
        } else {
            if let (Some(w), None) = (cw.as_mut(), fw.as_ref()) {
                // The cells table alone: the summary's numbers, no full cell, encoded and
                // written in id order.
                let mut batch = RowBatch::new(
                    w.encoder(),
                    ids,
                    (CELL_BATCH, CELL_BATCH_TASK),
                    |e: &mut RowEncoder, (id, seed, n): &(u32, Vec3, CellNumbers), ids| {
                        encode_cell_numbers(e, *id, seed, n, ids)
                    },
                );
                t.visit_seed_numbers(&Selection::All, Order::Id, |id, seed, n| {
                    stats.add(n);
                    progress.inc(1);
                    batch.push(w, (id, *seed, *n))
                })?;
                batch.flush(w)?;
            } else if let Some(fwr) = fw.as_mut() {
                // Faces, alone or with the cells table or the summary: the finish keeps each
                // cell's face rows in binary form (48 bytes a face), the sink encodes them in
                // parallel batches and writes them in id order. With the cells table or the
                // summary the numbers are the summary's, from the same clipping.
                let numbers = cw.is_some() || a.summary;
                let cproto = cw.as_ref().map(|w| w.encoder());
                let mut batch = RowBatch::new(
                    fwr.encoder(),
                    ids,
                    (FACE_BATCH, FACE_BATCH_TASK),
                    |e: &mut RowEncoder, (id, rows): &(u32, Vec<FaceRow>), ids| {
                        encode_face_rows(e, *id, rows, ids)
                    },
                );
                let rows_of = |c: &vorocosm::cells::Cell| {
                    let mut v = Vec::with_capacity(c.faces.len());
                    push_face_rows(&mut v, c);
                    (c.id, v)
                };
                let rows_bytes = |r: &(u32, Vec<FaceRow>)| r.1.capacity() * size_of::<FaceRow>();
                if numbers {
                    t.visit_faces_with_numbers_sized(
                        &Selection::All,
                        Order::Id,
                        |n, c| {
                            let ce = cproto.as_ref().map(|p| {
                                let mut e = p.clone();
                                encode_cell_numbers(&mut e, c.id, &c.seed, n, ids);
                                e
                            });
                            (*n, ce, rows_of(c))
                        },
                        |(_, ce, r)| ce.as_ref().map_or(0, encoder_bytes) + rows_bytes(r),
                        |(n, ce, r)| {
                            stats.add(&n);
                            progress.inc(1);
                            if let (Some(w), Some(mut e)) = (cw.as_mut(), ce) {
                                w.write_encoded(&mut e)?;
                            }
                            batch.push(fwr, r)
                        },
                    )?;
                } else {
                    t.visit_faces_sized(&Selection::All, Order::Id, rows_of, rows_bytes, |r| {
                        progress.inc(1);
                        batch.push(fwr, r)
                    })?;
                }
                batch.flush(fwr)?;
            }
            progress.phase("writing the tables", None);
            output::finish_tables(cw.into_iter().chain(fw).collect())?;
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
                "meta": meta.to_json(),
            });
            progress.finish();
            output::print_json(&j)?;
        }
        Ok(())
    })
}
