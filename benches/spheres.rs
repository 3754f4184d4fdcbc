//! Criterion bench of sphere sections and exact lattices, each against a baseline doing the same
//! work in the same run:
//!
//! * `spheres/cells_only/<N>` vs `spheres/cells_plus_spheres/<N>`: N Poisson seeds in the unit
//!   cube, every cell built (the visit users run), then sectioned by 8 spheres of radius 0.05 to
//!   0.4 (exact topology: filters, then expansions near ties). The ratio is the cost of the
//!   sphere sections on top of the cells.
//! * `spheres/lattice_degenerate/fcc6` : the same 8-sphere set on the exact FCC lattice (K = 6),
//!   spheres through its vertices and tangent to faces (every decision near a tie), vs
//!   `spheres/lattice_generic/fcc6` with the spheres moved off the degeneracies.
//! * `lattice/frame/fcc12` vs `lattice/identity/fcc12`: every cell of the FCC lattice K = 12 in a
//!   unit box (frame unit 1/48: every output mapped by the similarity) vs in a box of side 48
//!   (the frame is the identity: the same cells, no mapping).
//!
//! `cargo bench --bench spheres`; `VOROCOSM_BENCH_SEEDS=N` (default 30,000).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use vorocosm::prelude::*;
use vorocosm::sections::sphere::{sphere_cell_all, Sphere};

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

fn cells_plus_spheres(t: &Tessellation, spheres: &[Sphere]) -> f64 {
    let mut om = 0.0;
    t.visit(
        &Selection::All,
        Order::Spatial,
        |c| {
            sphere_cell_all(t, c, spheres)
                .unwrap()
                .iter()
                .map(|r| r.solid_angle)
                .sum::<f64>()
        },
        |x| {
            om += x;
            Ok(())
        },
    )
    .unwrap();
    om
}

fn spheres_in_unit_box(shift: f64) -> Vec<Sphere> {
    // Centres and radii on the FCC K = 6 lattice's special points (seeds, vertices, face
    // centres) when `shift` is 0.
    let h = 1.0 / 6.0;
    [
        ([3.25 * h, 3.25 * h, 3.25 * h], 0.5 * h),
        ([3.0 * h, 3.0 * h, 3.0 * h], 0.05),
        ([3.25 * h, 3.25 * h, 3.25 * h], h),
        ([2.5 * h, 3.0 * h, 3.0 * h], 0.1),
        ([0.5, 0.5, 0.5], 0.4),
        ([0.4, 0.6, 0.5], 0.25),
        ([0.3, 0.3, 0.7], 0.2),
        ([0.5, 0.45, 0.55], 0.3),
    ]
    .iter()
    .map(|&(c, r)| Sphere::new([c[0] + shift, c[1] + 0.7 * shift, c[2]], r).unwrap())
    .collect()
}

fn bench(c: &mut Criterion) {
    let n: usize = std::env::var("VOROCOSM_BENCH_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(30_000);
    let d = Domain::cube(1.0);
    let t = Tessellation::new(SeedSet::poisson(n, &d.bounds, 7).unwrap(), d).unwrap();
    let sph = spheres_in_unit_box(0.0);
    let mut g = c.benchmark_group("spheres");
    g.sample_size(10);
    g.bench_function(BenchmarkId::new("cells_only", n), |b| {
        b.iter(|| black_box(cells_only(&t)))
    });
    g.bench_function(BenchmarkId::new("cells_plus_spheres", n), |b| {
        b.iter(|| black_box(cells_plus_spheres(&t, &sph)))
    });
    let lat = Tessellation::lattice(Lattice::Fcc, 6, d).unwrap();
    let off = spheres_in_unit_box(1e-3);
    g.bench_function(BenchmarkId::new("lattice_degenerate", "fcc6"), |b| {
        b.iter(|| black_box(cells_plus_spheres(&lat, &sph)))
    });
    g.bench_function(BenchmarkId::new("lattice_generic", "fcc6"), |b| {
        b.iter(|| black_box(cells_plus_spheres(&lat, &off)))
    });
    g.finish();
    let mut g = c.benchmark_group("lattice");
    g.sample_size(10);
    let framed = Tessellation::lattice(Lattice::Fcc, 12, Domain::cube(1.0)).unwrap();
    let ident = Tessellation::lattice(Lattice::Fcc, 12, Domain::cube(48.0)).unwrap();
    assert!(!framed.frame().is_identity() && ident.frame().is_identity());
    g.bench_function(BenchmarkId::new("frame", "fcc12"), |b| {
        b.iter(|| black_box(cells_only(&framed)))
    });
    g.bench_function(BenchmarkId::new("identity", "fcc12"), |b| {
        b.iter(|| black_box(cells_only(&ident)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
