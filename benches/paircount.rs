//! Pair-count benchmarks with a same-run baseline: the grid counter against the brute-force
//! O(N²) count on the same small catalogue, and the grid counter on 10⁵ points (periodic and
//! open, with and without ravg). The Corrfunc comparison (the bar) is
//! `scripts/corrfunc_compare.sh`.
//!
//! `cargo bench --bench paircount`

use criterion::{criterion_group, criterion_main, Criterion};
use rand::{RngExt, SeedableRng};
use std::hint::black_box;
use vorocosm::clustering::{
    count_pairs_auto, count_pairs_brute, Bins, Boundary, CountParams, Points,
};

fn create_random_points(n: usize, side: f64, seed: u64) -> Points {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let mut p = Vec::with_capacity(n);
    for _ in 0..n {
        p.push([
            rng.random::<f64>() * side,
            rng.random::<f64>() * side,
            rng.random::<f64>() * side,
        ]);
    }
    Points::from_xyz(&p).unwrap()
}

fn bench(c: &mut Criterion) {
    let bins = Bins::log(0.1, 20.0, 10).unwrap();
    // Same density as the Corrfunc comparison (10⁶ points in L = 100 scaled down).
    let small = create_random_points(4000, 100.0 * (4000f64 / 1e6).cbrt(), 1);
    let side_small = 100.0 * (4000f64 / 1e6).cbrt();
    let bins_small = Bins::log(0.1, side_small / 2.0, 10).unwrap();
    let mut g = c.benchmark_group("paircount/baseline");
    g.sample_size(10);
    for (name, b) in [
        ("open", Boundary::Open),
        ("periodic", Boundary::periodic_cube(side_small)),
    ] {
        g.bench_function(format!("grid/{name}_4e3"), |be| {
            be.iter(|| {
                count_pairs_auto(black_box(&small), &bins_small, &b, &CountParams::default())
                    .unwrap()
            })
        });
        g.bench_function(format!("brute/{name}_4e3"), |be| {
            be.iter(|| count_pairs_brute(black_box(&small), None, &bins_small, &b).unwrap())
        });
    }
    g.finish();
    let big = create_random_points(100_000, 100.0, 2);
    let mut g = c.benchmark_group("paircount/grid");
    g.sample_size(10);
    for (name, b) in [
        ("periodic", Boundary::periodic_cube(100.0)),
        ("open", Boundary::Open),
    ] {
        for ravg in [false, true] {
            let p = CountParams {
                ravg,
                ..CountParams::default()
            };
            g.bench_function(
                format!("{name}_1e5{}", if ravg { "_ravg" } else { "" }),
                |be| be.iter(|| count_pairs_auto(black_box(&big), &bins, &b, &p).unwrap()),
            );
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
