//! Criterion bench of the pixel-lattice method against the exact engine, on the same seeds.
//!
//! Groups (the target: labelling 400³ lattice points with 10⁵ seeds in ≤ 10 s on two
//! cores):
//! * `lattice/label3d/<P>_<N>`: the streaming 3D scan (labels and 6-neighbour face flags) of
//!   the whole `P³` lattice, N Poisson seeds in the unit cube;
//! * `lattice/label_points/{tiles,grid_per_point,rstar_per_point}`: the same 64³ block of
//!   lattice points labelled by tiles (the method used), by a one-point query of the same
//!   labeller, and by an `rstar` R-tree nearest-neighbour query (the baseline);
//! * `lattice/cuts/<P>_3planes` against `exact/sections/3planes`: three axis-plane cuts on the
//!   lattice against the exact sections of the same planes (which compute every cell).
//!
//! `VOROCOSM_BENCH_PIXELS` (default 400) and `VOROCOSM_BENCH_SEEDS` (default 100000) change the
//! size. A one-shot wall-clock and CPU time of the 3D scan is printed to stderr first.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Instant;
use vorocosm::lattice::compare::{exact_sections, lattice_cuts};
use vorocosm::lattice::label::TileScratch;
use vorocosm::lattice::{IndexBox, Labeller, LatticeSpec, Neighbourhood, PixelGrid, VolumeScan};
use vorocosm::prelude::*;
use vorocosm::sections::plane::Plane;

fn env(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Process CPU seconds (user + system) from /proc/self/stat (Linux; 0 elsewhere).
fn cpu_seconds() -> f64 {
    let Ok(s) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    let Some(rest) = s.rsplit(')').next() else {
        return 0.0;
    };
    let f: Vec<&str> = rest.split_whitespace().collect();
    let t = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    (t(11) + t(12)) / 100.0
}

fn scan(l: &Labeller, spec: &LatticeSpec) -> u64 {
    let s = VolumeScan {
        labeller: l,
        spec,
        range: IndexBox::all(spec),
        neighbourhood: Neighbourhood::Six,
    };
    let mut faces = 0u64;
    s.run(|ly| {
        faces += ly.face.iter().map(|&x| x as u64).sum::<u64>();
        Ok(())
    })
    .unwrap();
    faces
}

fn bench(c: &mut Criterion) {
    let p = env("VOROCOSM_BENCH_PIXELS", 400);
    let n = env("VOROCOSM_BENCH_SEEDS", 100_000);
    let d = Domain::cube(1.0);
    let seeds = SeedSet::poisson(n, &d.bounds, 7).unwrap();
    let xyz = seeds.xyz.clone();
    let t = Tessellation::new(seeds, d).unwrap();
    let l = Labeller::from_tessellation(&t).unwrap();
    let spec = LatticeSpec::new(d.bounds, p, PixelGrid::Nodes).unwrap();

    let (w0, c0) = (Instant::now(), cpu_seconds());
    let faces = scan(&l, &spec);
    eprintln!(
        "one-shot 3D scan of {p}^3 points, {n} seeds, {} threads: {:.2} s wall, {:.2} s CPU, {faces} face pixels",
        rayon::current_num_threads(),
        w0.elapsed().as_secs_f64(),
        cpu_seconds() - c0
    );

    let mut g = c.benchmark_group("lattice/label3d");
    g.sample_size(10);
    g.bench_function(format!("{p}_{n}"), |b| {
        b.iter(|| black_box(scan(&l, &spec)))
    });
    g.finish();

    // The same 64³ block of points, three ways.
    let m = 64.min(p);
    let pts: Vec<[f64; 3]> = (0..m)
        .flat_map(|i| (0..m).flat_map(move |j| (0..m).map(move |k| (i, j, k))))
        .map(|(i, j, k)| spec.point(i, j, k))
        .collect();
    let tree = rstar::RTree::bulk_load(
        xyz.iter()
            .enumerate()
            .map(|(i, q)| rstar::primitives::GeomWithData::new(*q, i as u32))
            .collect(),
    );
    let mut g = c.benchmark_group("lattice/label_points");
    g.sample_size(10);
    g.bench_function("tiles", |b| {
        b.iter(|| {
            let block = IndexBox {
                lo: [0; 3],
                hi: [m; 3],
            };
            let s = VolumeScan {
                labeller: &l,
                spec: &spec,
                range: block,
                neighbourhood: Neighbourhood::Six,
            };
            let mut sum = 0u64;
            s.run(|ly| {
                sum += ly.labels.iter().map(|&x| x as u64).sum::<u64>();
                Ok(())
            })
            .unwrap();
            black_box(sum)
        })
    });
    g.bench_function("grid_per_point", |b| {
        b.iter(|| {
            let mut sc = TileScratch::default();
            let mut sum = 0u64;
            for x in &pts {
                l.tile_candidates(&Aabb::new(*x, *x), &mut sc);
                sum += l.label_with(x, &mut sc) as u64;
            }
            black_box(sum)
        })
    });
    g.bench_function("rstar_per_point", |b| {
        b.iter(|| {
            let mut sum = 0u64;
            for x in &pts {
                sum += tree
                    .nearest_neighbor(*x)
                    .map(|q| q.data as u64)
                    .unwrap_or(0);
            }
            black_box(sum)
        })
    });
    g.finish();

    let planes: Vec<Plane> = (0..3)
        .map(|a| Plane::axis(a, spec.coord(a, p / 2)).unwrap())
        .collect();
    let mut g = c.benchmark_group("lattice/cuts");
    g.sample_size(10);
    g.bench_function(format!("{p}_3planes"), |b| {
        b.iter(|| black_box(lattice_cuts(&l, &spec, &planes).unwrap().pixels_labelled))
    });
    g.finish();
    let mut g = c.benchmark_group("exact/sections");
    g.sample_size(10);
    g.bench_function("3planes", |b| {
        b.iter(|| black_box(exact_sections(&t, &planes).unwrap().polygons.len()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
