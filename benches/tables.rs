//! Criterion bench of the table writers: rows per second of the cells and faces tables encoded
//! in CSV, ECSV and FITS, against the earlier `write!("{}")` CSV rows (the baseline, in the same
//! run), all into memory (no disk). The cells are computed once beforehand: this measures the
//! writer alone, which must stay far faster than the cell builder (~10^6 cells/s/core after the
//! engine work).
//!
//! `cargo bench --bench tables`. Groups: `io/cell_rows/<format>` and `io/face_rows/<format>`,
//! throughput in rows (elements) per second.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use std::io::Write;
use vorocosm::io::cell_table::{cell_columns, encode_cell, encode_faces, face_columns};
use vorocosm::io::table::{Metadata, TableFormat, TableWriter};
use vorocosm::prelude::*;

fn cells(n: usize) -> Vec<Cell> {
    let side = (n as f64).cbrt();
    let d = Domain::walls([0.0; 3], [side; 3]);
    let t = Tessellation::new(SeedSet::poisson(n, &d.bounds, 7).unwrap(), d).unwrap();
    t.cells().map(|c| c.unwrap()).collect()
}

fn legacy_cell(w: &mut Vec<u8>, c: &Cell) {
    writeln!(
        w,
        "{},{},{},{},{},{},{},{},{}",
        c.id,
        c.seed[0],
        c.seed[1],
        c.seed[2],
        c.volume,
        c.area,
        c.n_faces(),
        c.n_vertices(),
        c.n_edges
    )
    .unwrap();
}

fn legacy_faces(w: &mut Vec<u8>, c: &Cell) {
    for (i, f) in c.faces.iter().enumerate() {
        writeln!(
            w,
            "{},{},{},{},{},{},{}",
            c.id,
            f.neighbor,
            f.area,
            c.face_vertices(i).len(),
            f.normal[0],
            f.normal[1],
            f.normal[2]
        )
        .unwrap();
    }
}

fn bench(c: &mut Criterion) {
    let cs = cells(20_000);
    let nfaces: usize = cs.iter().map(|c| c.n_faces()).sum();
    let m = Metadata::default();
    // A writer to /dev/null provides encoders of each format; only the encoding is timed.
    let enc_of = |fmt: TableFormat, faces: bool| {
        let cols = if faces {
            face_columns(&m)
        } else {
            cell_columns(&m)
        };
        let path = if fmt == TableFormat::Fits {
            std::env::temp_dir().join(format!("vorocosm-bench-{}.fits", std::process::id()))
        } else {
            "/dev/null".into()
        };
        TableWriter::create(path, Some(fmt), &cols, &m)
            .unwrap()
            .encoder()
    };
    let mut g = c.benchmark_group("io/cell_rows");
    g.throughput(Throughput::Elements(cs.len() as u64));
    g.bench_function("legacy_fmt_csv", |b| {
        b.iter(|| {
            let mut w = Vec::with_capacity(cs.len() * 128);
            for c in &cs {
                legacy_cell(&mut w, c);
            }
            black_box(w.len())
        })
    });
    for fmt in [TableFormat::Csv, TableFormat::Ecsv, TableFormat::Fits] {
        let proto = enc_of(fmt, false);
        g.bench_function(format!("{fmt:?}").to_lowercase(), |b| {
            b.iter(|| {
                let mut e = proto.clone();
                for c in &cs {
                    encode_cell(&mut e, c, None);
                }
                black_box(e.len())
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("io/face_rows");
    g.throughput(Throughput::Elements(nfaces as u64));
    g.bench_function("legacy_fmt_csv", |b| {
        b.iter(|| {
            let mut w = Vec::with_capacity(nfaces * 128);
            for c in &cs {
                legacy_faces(&mut w, c);
            }
            black_box(w.len())
        })
    });
    for fmt in [TableFormat::Csv, TableFormat::Fits] {
        let proto = enc_of(fmt, true);
        g.bench_function(format!("{fmt:?}").to_lowercase(), |b| {
            b.iter(|| {
                let mut e = proto.clone();
                for c in &cs {
                    encode_faces(&mut e, c, None);
                }
                black_box(e.len())
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
