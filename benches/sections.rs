//! Criterion bench of plane sections: the paper's stereology run — 300,000 Poisson seeds with
//! the amplify guard 1.2 and 41 random triples of perpendicular planes (123 planes) — measured
//! as the ratio of (cells + sections) to cells alone, both in the same run on the same seeds.
//!
//! `cargo bench --bench sections` runs the paper's size (heavy: do it on an idle machine);
//! `VOROCOSM_BENCH_SEEDS=N` sets another seed count. Groups: `sections/cells_only/<N>` and
//! `sections/cells_plus_sections/<N>`; the ratio of their times is the figure of merit
//! (target ≤ 1.3). A one-shot ratio is also printed on stderr before the criterion runs.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use std::time::Instant;
use vorocosm::prelude::*;
use vorocosm::sections::plane::{
    random_triples, section_cell_into, with_scratch, CellSections, Plane,
};

fn setup(n: usize) -> (Tessellation, Vec<Plane>) {
    let inner = Domain::cube(1.0);
    let d = inner
        .with_amplify(vorocosm::cells::Amplify::side(1.2))
        .unwrap();
    let s = SeedSet::poisson(n, &d.bounds, 7).unwrap();
    let t = Tessellation::new(s, d).unwrap();
    let planes = random_triples(41, &inner.bounds, 11).unwrap();
    (t, planes)
}

fn cells_only(t: &Tessellation) -> f64 {
    let mut v = 0.0;
    t.visit(
        &Selection::All,
        Order::Spatial,
        |c| c.volume,
        |x| {
            v += x;
            Ok(())
        },
    )
    .unwrap();
    v
}

fn cells_plus_sections(t: &Tessellation, planes: &[Plane]) -> (f64, f64) {
    let mut v = 0.0;
    let mut a = 0.0;
    t.visit(
        &Selection::All,
        Order::Spatial,
        |c| {
            let mut out = CellSections::default();
            with_scratch(|s| section_cell_into(t, c, planes, s, &mut out)).unwrap();
            (c.volume, out.meta.iter().map(|p| p.area).sum::<f64>())
        },
        |(x, y)| {
            v += x;
            a += y;
            Ok(())
        },
    )
    .unwrap();
    (v, a)
}

fn bench(c: &mut Criterion) {
    let n: usize = std::env::var("VOROCOSM_BENCH_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300_000);
    let (t, planes) = setup(n);
    let t0 = Instant::now();
    black_box(cells_only(&t));
    let a = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    black_box(cells_plus_sections(&t, &planes));
    let b = t1.elapsed().as_secs_f64();
    eprintln!("sections bench, one shot: {n} seeds, {} planes: cells {a:.3} s, cells+sections {b:.3} s, ratio {:.3}", planes.len(), b / a);
    let mut g = c.benchmark_group("sections");
    g.sample_size(10);
    g.bench_with_input(BenchmarkId::new("cells_only", n), &n, |bch, _| {
        bch.iter(|| black_box(cells_only(&t)))
    });
    g.bench_with_input(BenchmarkId::new("cells_plus_sections", n), &n, |bch, _| {
        bch.iter(|| black_box(cells_plus_sections(&t, &planes)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
