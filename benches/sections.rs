//! Criterion bench of plane sections: the paper's stereology run — Poisson seeds at unit
//! density in a cube with the amplify guard 1.2 (of the volume, as `section --amplify 1.2`) and
//! 41 random triples of perpendicular planes (123 planes) through the inner box — and one
//! plane, each against what the CLI's denominators run on the same seeds in the same run: the
//! fast path (`visit_numbers`, what `cells --summary` runs) and the cells table's numbers
//! (`visit_seed_numbers` in id order, what `cells --out` runs since session 7; the full cell of
//! `visit` is no longer on that path).
//!
//! `cargo bench --bench sections` runs 100,000 seeds; `VOROCOSM_BENCH_SEEDS=300000` the paper's
//! size (heavy: do it on an idle machine). Groups: `sections/summary/<N>`,
//! `sections/out_numbers/<N>`, `sections/triples_41/<N>`, `sections/one_plane/<N>`. Figures of
//! merit: triples_41 / summary ≤ 1.3 and one_plane / out_numbers ≤ 0.1. One-shot ratios are
//! also printed on stderr before the criterion runs.
//!
//! The seeds and the neighbour grid are built once, outside every timing (the CLI's runs include
//! them: a fixed cost that weighs most in the one-plane run). The sections' pre-clip radius
//! bounds (`cells/reach.rs`) are computed once per tessellation, on its first section visit: the
//! one-shot `one_plane` time includes them, the criterion iterations do not.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use std::time::Instant;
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

fn out_numbers(t: &Tessellation) -> f64 {
    let mut v = 0.0;
    t.visit_seed_numbers(&Selection::All, Order::Id, |id, seed, c| {
        // The row's id and seed, unencoded (`cells --out` also encodes and writes the rows).
        black_box((id, seed));
        v += c.volume;
        Ok(())
    })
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
        black_box(out_numbers(&t));
    });
    // First: this visit also computes the tessellation's pre-clip bounds.
    let o = time(|| {
        black_box(sections(&t, &one));
    });
    let b = time(|| {
        black_box(sections(&t, &planes));
    });
    eprintln!(
        "sections bench, one shot: {n} seeds: summary {a:.3} s, cells-table numbers {f:.3} s, {} planes {b:.3} s (/summary {:.3}), one plane (with the pre-clip bounds) {o:.3} s (/cells-table numbers {:.3})",
        planes.len(),
        b / a,
        o / f
    );
    let mut g = c.benchmark_group("sections");
    g.sample_size(10);
    g.bench_with_input(BenchmarkId::new("summary", n), &n, |bch, _| {
        bch.iter(|| black_box(summary(&t)))
    });
    g.bench_with_input(BenchmarkId::new("out_numbers", n), &n, |bch, _| {
        bch.iter(|| black_box(out_numbers(&t)))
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
