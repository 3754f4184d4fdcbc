//! Self-describing tables: `cargo run --release --example tables -- OUTDIR [SEEDS_FILE]`.
//!
//! Writes the cells and faces tables of 200 Poisson seeds in [0,2]×[0,1]² (or of the seeds in
//! SEEDS_FILE, any format `io::points::read_points` reads, in the unit cube) as CSV, ECSV and
//! FITS with full metadata (length unit "Mpc/h"), and the metadata as `meta.json`. The Python
//! test `tests/python/test_tables.py` reads them with astropy.

use vorocosm::io::cell_table::{cell_columns, encode_cell, encode_faces, face_columns};
use vorocosm::io::points::{read_points, PointColumns};
use vorocosm::io::table::{Metadata, TableWriter};
use vorocosm::prelude::*;

fn main() -> vorocosm::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let Some(out) = args.get(1).map(std::path::PathBuf::from) else {
        eprintln!("usage: tables OUTDIR [SEEDS_FILE]");
        std::process::exit(2);
    };
    std::fs::create_dir_all(&out).map_err(|e| Error::Io {
        path: out.clone(),
        source: e,
    })?;
    let (t, ids, meta) = match args.get(2) {
        Some(f) => {
            let p = read_points(f, &PointColumns::default())?;
            let d = Domain::cube(1.0);
            let meta = Metadata::new()
                .domain(&d)
                .length_unit(p.units[0].clone().unwrap_or_default())
                .with("seeds_file", f.as_str());
            let meta = match &p.id_column {
                Some(c) => meta.with("id_column", c.as_str()),
                None => meta,
            };
            (Tessellation::new(p.seeds, d)?, p.ids, meta)
        }
        None => {
            let d = Domain::walls([0.0; 3], [2.0, 1.0, 1.0]);
            let meta = Metadata::new()
                .domain(&d)
                .rng_seed(42)
                .amplify(None)
                .length_unit("Mpc/h")
                .with("note", "example tables: 200 Poisson seeds");
            (
                Tessellation::new(SeedSet::poisson(200, &d.bounds, 42)?, d)?,
                None,
                meta,
            )
        }
    };
    let ids = ids.as_deref();
    for ext in ["csv", "ecsv", "fits"] {
        let mut cw = TableWriter::create(
            out.join(format!("cells.{ext}")),
            None,
            &cell_columns(&meta),
            &meta,
        )?;
        let mut fw = TableWriter::create(
            out.join(format!("faces.{ext}")),
            None,
            &face_columns(&meta),
            &meta,
        )?;
        for c in t.cells() {
            let c = c?;
            encode_cell(cw.row()?, &c, ids);
            encode_faces(fw.row()?, &c, ids);
        }
        cw.finish()?;
        fw.finish()?;
    }
    let json = serde_json::json!({ "cells": t.len(), "meta": meta.to_json() });
    vorocosm::io::output::write_atomic(out.join("meta.json"), |f| {
        use std::io::Write;
        writeln!(f, "{json:#}").map_err(|e| f.io_error(e))
    })?;
    Ok(())
}
