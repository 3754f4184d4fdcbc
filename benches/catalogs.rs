//! Criterion bench of the mock-catalog path (`vorocosm catalog`: galaxies on the exact faces,
//! sky coordinates, CSV rows through `io::table::TableWriter`) against the cells-only baseline
//! doing what `vorocosm cells --faces` does (every cell built, its face rows encoded in the
//! parallel map and written in id order through the same `TableWriter`), on the same seeds in
//! the same run. Both write to /dev/null (a device is written in place: no disk).
//!
//! `cargo bench --bench catalogs`: 10^5 Poisson seeds (walls), 10^6 galaxies (fixed total and
//! density modes), one thread (as the table in `docs/catalogs.md`; `CATALOGS_BENCH_THREADS`
//! overrides). Groups `catalogs/<what>/1e5_cells`; the ratio to the baseline is the issue's
//! target (≤ 1.5).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use vorocosm::catalogs::catalog::{
    catalog_columns, encode_catalog_row, visit_catalog_with, CatalogParams,
};
use vorocosm::catalogs::sample::{Amount, SampleParams, Structure};
use vorocosm::catalogs::{SkyCosmology, Survey, SurveyKind};
use vorocosm::io::cell_table::{encode_faces, face_columns};
use vorocosm::io::table::{Metadata, TableFormat, TableWriter};
use vorocosm::prelude::*;

fn tess(n: usize) -> Tessellation {
    let d = Domain::cube(100.0);
    Tessellation::new(SeedSet::poisson(n, &d.bounds, 7).unwrap(), d).unwrap()
}

fn cells_faces(t: &Tessellation) -> u64 {
    let meta = Metadata::default();
    let mut w = TableWriter::create(
        "/dev/null",
        Some(TableFormat::Csv),
        &face_columns(&meta),
        &meta,
    )
    .unwrap();
    let proto = w.encoder();
    let mut n = 0u64;
    t.visit(
        &Selection::All,
        Order::Id,
        |c| {
            let mut e = proto.clone();
            encode_faces(&mut e, c, None);
            e
        },
        |mut e| {
            n += e.rows();
            w.write_encoded(&mut e)
        },
    )
    .unwrap();
    w.finish().unwrap();
    n
}

fn catalog(t: &Tessellation, amount: Amount) -> u64 {
    let c = SkyCosmology::euclidean(1.0).unwrap();
    let b = t.domain().bounds;
    let cp = CatalogParams {
        sample: SampleParams {
            on: Structure::Faces,
            amount,
            thick: 0.0,
            walls: false,
            seed: 1,
            ..SampleParams::default()
        },
        survey: Survey::preset(SurveyKind::Box, b.center(), b, None, 0.0, &c).unwrap(),
        cosmology: c,
        photometry: None,
        radio: None,
    };
    let cols = catalog_columns("Mpc/h", Structure::Faces);
    // The CLI's writer (io::table), on /dev/null (a device is written in place).
    let meta = Metadata::default();
    let mut w = TableWriter::create("/dev/null", Some(TableFormat::Csv), &cols, &meta).unwrap();
    let proto = w.encoder();
    let mut n = 0u64;
    visit_catalog_with(
        t,
        &Selection::All,
        &cp,
        |rows| {
            let mut e = proto.clone();
            for r in rows {
                encode_catalog_row(&mut e, r, Structure::Faces, None);
            }
            e
        },
        |rows, mut e| {
            n += rows.len() as u64;
            w.write_encoded(&mut e)
        },
    )
    .unwrap();
    w.finish().unwrap();
    n
}

fn bench(c: &mut Criterion) {
    let threads = std::env::var("CATALOGS_BENCH_THREADS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let t = tess(100_000);
    let mut g = c.benchmark_group("catalogs");
    g.sample_size(10);
    g.throughput(Throughput::Elements(100_000));
    g.bench_function("cells_faces_baseline/1e5_cells", |b| {
        b.iter(|| black_box(pool.install(|| cells_faces(&t))))
    });
    g.bench_function("faces_total_1e6/1e5_cells", |b| {
        b.iter(|| black_box(pool.install(|| catalog(&t, Amount::Total(1_000_000)))))
    });
    // ~10^6 galaxies: the faces of 10^5 Poisson cells in a 100³ box have area ≈ 1.325e6.
    g.bench_function("faces_density_1e6/1e5_cells", |b| {
        b.iter(|| black_box(pool.install(|| catalog(&t, Amount::Density(0.755)))))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
