//! Criterion bench of plane sections: the paper's stereology run — Poisson seeds at unit
//! density in a cube with the amplify guard 1.2 (of the volume, as `section --amplify 1.2`) and
//! 41 random triples of perpendicular planes (123 planes) through the inner box — and one
//! plane, each against the fast path (`visit_numbers`, what `cells --summary` runs) on the same
//! seeds in the same run, and against the full per-cell path (`visit`, what `cells --out` runs).
//!
//! `cargo bench --bench sections` runs 100,000 seeds; `VOROCOSM_BENCH_SEEDS=300000` the paper's
//! size (heavy: do it on an idle machine). Groups: `sections/summary/<N>`,
//! `sections/full_cells/<N>`, `sections/triples_41/<N>`, `sections/one_plane/<N>`. Figures of
//! merit: triples_41 / summary ≤ 1.3 and one_plane / full_cells ≤ 0.1. One-shot ratios are also
//! printed on stderr before the criterion runs.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use std::time::Instant;
use vorocosm::cells::stats::CellNumbers;
use vorocosm::prelude::*;
use vorocosm::sections::plane::{random_triples, visit_sections_flat, Plane};

fn setup(n: usize) -> (Tessellation, Vec<Plane>) {
    // Unit density in the inner cube, as `section --poisson N --side N^(1/3) --amplify 1.2`.
    let inner = Domain::cube((n as f64).cbrt());
    let d = inner
        .with_amplify(vorocosm::cells::Amplify::volume(1.2))
        .unwrap();
    let s = SeedSet::poisson(n, &d.bounds, 7).unwrap();
    let t = Tessellation::new(s, d).unwrap();
    let planes = random_triples(41, &inner.bounds, 11).unwrap();
    (t, planes)
}

fn summary(t: &Tessellation) -> f64 {
    let mut v = 0.0;
    t.visit_numbers(&Selection::All, Order::Spatial, |c| {
        v += c.volume;
        Ok(())
    })
    .unwrap();
    v
}

fn full_cells(t: &Tessellation) -> f64 {
    let mut v = 0.0;
    t.visit(
        &Selection::All,
        Order::Spatial,
        |c: &Cell| CellNumbers::from(c),
        |c| {
            v += c.volume;
            Ok(())
        },
    )
    .unwrap();
    v
}

fn sections(t: &Tessellation, planes: &[Plane]) -> f64 {
    let mut a = 0.0;
    visit_sections_flat(t, planes, Order::Spatial, |c| {
        a += c.meta.iter().map(|p| p.area).sum::<f64>();
        Ok(())
    })
    .unwrap();
    a
}

fn time(f: impl FnOnce()) -> f64 {
    let t0 = Instant::now();
    f();
    t0.elapsed().as_secs_f64()
}

fn bench(c: &mut Criterion) {
    let n: usize = std::env::var("VOROCOSM_BENCH_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let (t, planes) = setup(n);
    let one = [Plane::axis(2, 0.5 * (n as f64).cbrt()).unwrap()];
    let a = time(|| {
        black_box(summary(&t));
    });
    let f = time(|| {
        black_box(full_cells(&t));
    });
    let b = time(|| {
        black_box(sections(&t, &planes));
    });
    let o = time(|| {
        black_box(sections(&t, &one));
    });
    eprintln!(
        "sections bench, one shot: {n} seeds: summary {a:.3} s, full cells {f:.3} s, {} planes {b:.3} s (/summary {:.3}), one plane {o:.3} s (/full cells {:.3})",
        planes.len(),
        b / a,
        o / f
    );
    let mut g = c.benchmark_group("sections");
    g.sample_size(10);
    g.bench_with_input(BenchmarkId::new("summary", n), &n, |bch, _| {
        bch.iter(|| black_box(summary(&t)))
    });
    g.bench_with_input(BenchmarkId::new("full_cells", n), &n, |bch, _| {
        bch.iter(|| black_box(full_cells(&t)))
    });
    g.bench_with_input(BenchmarkId::new("triples_41", n), &n, |bch, _| {
        bch.iter(|| black_box(sections(&t, &planes)))
    });
    g.bench_with_input(BenchmarkId::new("one_plane", n), &n, |bch, _| {
        bch.iter(|| black_box(sections(&t, &one)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
