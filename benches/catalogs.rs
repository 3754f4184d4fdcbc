//! Criterion bench of the mock-catalog path (`vorocosm catalog`: galaxies on the exact faces,
//! sky coordinates, CSV rows) against the cells-only baseline doing the face work of
//! `vorocosm cells --faces` (every cell built, its face rows formatted), on the same seeds in
//! the same run. Output bytes go to `std::io::sink()` (no disk).
//!
//! `cargo bench --bench catalogs`: 10^5 Poisson seeds (walls), 10^6 galaxies (fixed total and
//! density modes). Groups `catalogs/<what>/1e5_cells`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use std::io::Write;
use vorocosm::catalogs::catalog::{
    catalog_columns, catalog_values, visit_catalog_with, CatalogParams,
};
use vorocosm::catalogs::output::{Format, TableWriter, Value};
use vorocosm::catalogs::sample::{Amount, SampleParams, Structure};
use vorocosm::catalogs::{SkyCosmology, Survey, SurveyKind};
use vorocosm::prelude::*;

fn tess(n: usize) -> Tessellation {
    let d = Domain::cube(100.0);
    Tessellation::new(SeedSet::poisson(n, &d.bounds, 7).unwrap(), d).unwrap()
}

fn cells_faces(t: &Tessellation) -> u64 {
    let mut sink = std::io::sink();
    let mut n = 0u64;
    t.visit(
        &Selection::All,
        Order::Id,
        |c| {
            let mut v = Vec::new();
            let _ = vorocosm::io::csv::write_face_rows(&mut v, c);
            v
        },
        |v| {
            n += v.len() as u64;
            sink.write_all(&v)
                .map_err(|e| Error::Internal(e.to_string()))
        },
    )
    .unwrap();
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
        },
        survey: Survey::preset(SurveyKind::Box, b.center(), b, None, 0.0, &c).unwrap(),
        cosmology: c,
        photometry: None,
        radio: None,
    };
    let _cols = catalog_columns("Mpc/h", Structure::Faces);
    let mut sink = std::io::sink();
    let mut n = 0u64;
    visit_catalog_with(
        t,
        &Selection::All,
        &cp,
        |rows| {
            let vals: Vec<Vec<Value>> = rows
                .iter()
                .map(|r| catalog_values(r, Structure::Faces))
                .collect();
            TableWriter::encode_rows(Format::Csv, vals.iter().map(|v| v.as_slice()))
        },
        |rows, bytes| {
            n += rows.len() as u64;
            sink.write_all(&bytes)
                .map_err(|e| Error::Internal(e.to_string()))
        },
    )
    .unwrap();
    n
}

fn bench(c: &mut Criterion) {
    let t = tess(100_000);
    let mut g = c.benchmark_group("catalogs");
    g.sample_size(10);
    g.throughput(Throughput::Elements(100_000));
    g.bench_function("cells_faces_baseline/1e5_cells", |b| {
        b.iter(|| black_box(cells_faces(&t)))
    });
    g.bench_function("faces_total_1e6/1e5_cells", |b| {
        b.iter(|| black_box(catalog(&t, Amount::Total(1_000_000))))
    });
    // ~10^6 galaxies: the faces of 10^5 Poisson cells in a 100³ box have area ≈ 1.325e6.
    g.bench_function("faces_density_1e6/1e5_cells", |b| {
        b.iter(|| black_box(catalog(&t, Amount::Density(0.755))))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
