//! Criterion bench of the cell builder, with the Rust crate `meshless_voronoi` (the same
//! clipping family of algorithm, with arbitrary-precision fallbacks) measured on the same seeds
//! in the same run as the baseline.
//!
//! `cargo bench --bench cells` runs 10^5 seeds; `VOROCOSM_BENCH_LARGE=1` adds 10^6.
//! Groups: `cells/build_cells/<seeds>_<domain>_<threads>t`, baseline `cells/meshless_voronoi/...`.
//! Throughput is reported in cells (elements) per second; divide by the thread count for cells
//! per CPU-second.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use vorocosm::cells::stats::CellStats;
use vorocosm::prelude::*;

fn seeds(kind: &str, n: usize, side: f64) -> SeedSet {
    let b = Aabb::new([0.0; 3], [side; 3]);
    match kind {
        "clustered" => {
            SeedSet::clustered(n, n / 20, 0.3 * side / (n as f64 / 20.0).cbrt(), &b, 7).unwrap()
        }
        _ => SeedSet::poisson(n, &b, 7).unwrap(),
    }
}

fn run_vorocosm(s: &SeedSet, periodic: bool, side: f64) -> f64 {
    let d = if periodic {
        Domain::periodic([0.0; 3], [side; 3])
    } else {
        Domain::walls([0.0; 3], [side; 3])
    };
    let t = Tessellation::new(s.clone(), d).unwrap();
    let mut st = CellStats::default();
    t.visit_numbers(&Selection::All, Order::Spatial, |c| {
        st.add(&c);
        Ok(())
    })
    .unwrap();
    st.summary().volume_sum
}

fn run_meshless(s: &SeedSet, periodic: bool, side: f64) -> f64 {
    let g: Vec<glam::DVec3> = s
        .xyz
        .iter()
        .map(|p| glam::DVec3::new(p[0], p[1], p[2]))
        .collect();
    let v = meshless_voronoi::Voronoi::build(
        &g,
        glam::DVec3::ZERO,
        glam::DVec3::splat(side),
        meshless_voronoi::Dimensionality::ThreeD,
        periodic,
    );
    v.cells().iter().map(|c| c.volume()).sum()
}

fn bench(c: &mut Criterion) {
    let mut sizes = vec![100_000usize];
    if std::env::var("VOROCOSM_BENCH_LARGE").is_ok() {
        sizes.push(1_000_000);
    }
    let mut g = c.benchmark_group("cells");
    g.sample_size(10);
    for &n in &sizes {
        let side = (n as f64).cbrt();
        for kind in ["poisson", "clustered"] {
            let s = seeds(kind, n, side);
            for periodic in [false, true] {
                for threads in [1usize, 2] {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(threads)
                        .build()
                        .unwrap();
                    let label = format!(
                        "{kind}_{n}_{}_{threads}t",
                        if periodic { "periodic" } else { "walls" }
                    );
                    g.throughput(Throughput::Elements(n as u64));
                    g.bench_with_input(BenchmarkId::new("build_cells", &label), &s, |b, s| {
                        b.iter(|| pool.install(|| black_box(run_vorocosm(s, periodic, side))))
                    });
                    if kind == "poisson" {
                        g.bench_with_input(
                            BenchmarkId::new("meshless_voronoi", &label),
                            &s,
                            |b, s| {
                                b.iter(|| {
                                    pool.install(|| black_box(run_meshless(s, periodic, side)))
                                })
                            },
                        );
                    }
                }
            }
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
