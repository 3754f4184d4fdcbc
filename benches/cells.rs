//! Criterion bench of the cell builder, with the Rust crate `meshless_voronoi` (the same
//! clipping family of algorithm, with arbitrary-precision fallbacks) measured on the same seeds
//! in the same run as the baseline.
//!
//! `cargo bench --bench cells` runs 10^5 seeds; `VOROCOSM_BENCH_LARGE=1` adds 10^6.
//! Groups: `cells/build_cells/<seeds>_<domain>_<threads>t` (the summary fast path),
//! `cells/full_cells/...` (the full `Cell`, what per-cell tables, faces, sections and meshes
//! use), baseline `cells/meshless_voronoi/...`; seeds `poisson`, `clustered` (Thomas process),
//! `tight` (99 % of the seeds in a box 10⁻⁶ of the side: the neighbour search must follow the
//! local density) and `sdss` (the SDSS DR7 sample, 120,606 galaxies; skipped with a message when
//! `../shared/data/sdss-dr7-vollim.fits` is absent).
//! Group `clustered_search` (function `bench_clustered`): clustered and real-catalogue seeds
//! beside uniform seeds of the same count, one thread.
//! Throughput is reported in cells (elements) per second; divide by the thread count for cells
//! per CPU-second.
//!
//! Group `cells_out` (one tessellation of 10^5 Poisson seeds per domain, one thread, built
//! outside the timing): the summary fast path (`summary`, the same-run baseline), the full
//! `Cell` in id order (`visit`) and what `vorocosm cells --out` / `--faces` do per cell —
//! `out`: the summary's numbers in id order (windows computed in grid order), each CSV row
//! encoded and written to `/dev/null`; `faces`: the full cell in id order, its face rows
//! encoded in the visit's map and written in id order. The ratios `out/summary` and
//! `visit/summary` are issue 11's measure of the per-cell paths (goal: within ~1.3×).

#[path = "../tests/oracles/mod.rs"]
mod oracles;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use vorocosm::cells::stats::{CellNumbers, CellStats};
use vorocosm::io::cell_table::{cell_columns, encode_cell_numbers, encode_faces, face_columns};
use vorocosm::io::table::{Metadata, TableFormat, TableWriter};
use vorocosm::prelude::*;

mod common;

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
    summary_of(&Tessellation::new(s.clone(), d).unwrap())
}

fn summary_of(t: &Tessellation) -> f64 {
    let mut st = CellStats::default();
    t.visit_numbers(&Selection::All, Order::Spatial, |c| {
        st.add(&c);
        Ok(())
    })
    .unwrap();
    st.summary().volume_sum
}

fn full_of(t: &Tessellation) -> f64 {
    let mut st = CellStats::default();
    t.visit(
        &Selection::All,
        Order::Spatial,
        |c: &Cell| CellNumbers::from(c),
        |c| {
            st.add(&c);
            Ok(())
        },
    )
    .unwrap();
    st.summary().volume_sum
}

/// What `vorocosm cells --out` does (`faces = false`): the summary's numbers in id order
/// (`visit_seed_numbers`, windows computed in grid order), their CSV rows encoded and written to
/// `/dev/null`; or `--faces` (`faces = true`): the full cells in id order with their face rows.
/// Returns the number of rows.
fn out_of(t: &Tessellation, faces: bool) -> u64 {
    let meta = Metadata::new();
    let cols = if faces {
        face_columns(&meta)
    } else {
        cell_columns(&meta)
    };
    let mut w = TableWriter::create("/dev/null", Some(TableFormat::Csv), &cols, &meta).unwrap();
    if faces {
        let proto = w.encoder();
        t.visit(
            &Selection::All,
            Order::Id,
            |c: &Cell| {
                let mut e = proto.clone();
                encode_faces(&mut e, c, None);
                e
            },
            |mut e| w.write_encoded(&mut e),
        )
        .unwrap();
    } else {
        t.visit_seed_numbers(&Selection::All, Order::Id, |id, p, n| {
            encode_cell_numbers(w.row()?, id, p, n, None);
            Ok(())
        })
        .unwrap();
    }
    w.finish().unwrap()
}

/// The full cells in id order (what `cells --out` visits), numbers only.
fn full_id_of(t: &Tessellation) -> f64 {
    let mut st = CellStats::default();
    t.visit(
        &Selection::All,
        Order::Id,
        |c: &Cell| CellNumbers::from(c),
        |c| {
            st.add(&c);
            Ok(())
        },
    )
    .unwrap();
    st.summary().volume_sum
}

/// Issue 11's same-run comparison of the full path against the summary (see the module doc).
fn bench_out(c: &mut Criterion) {
    let n = 100_000usize;
    let side = (n as f64).cbrt();
    let s = seeds("poisson", n, side);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("cells_out");
    g.sample_size(10);
    g.throughput(Throughput::Elements(n as u64));
    for periodic in [false, true] {
        let d = if periodic {
            Domain::periodic([0.0; 3], [side; 3])
        } else {
            Domain::walls([0.0; 3], [side; 3])
        };
        let t = Tessellation::new(s.clone(), d).unwrap();
        let label = format!(
            "poisson_{n}_{}_1t",
            if periodic { "periodic" } else { "walls" }
        );
        g.bench_function(BenchmarkId::new("summary", &label), |b| {
            b.iter(|| pool.install(|| black_box(summary_of(&t))))
        });
        g.bench_function(BenchmarkId::new("visit", &label), |b| {
            b.iter(|| pool.install(|| black_box(full_id_of(&t))))
        });
        g.bench_function(BenchmarkId::new("out", &label), |b| {
            b.iter(|| pool.install(|| black_box(out_of(&t, false))))
        });
        g.bench_function(BenchmarkId::new("faces", &label), |b| {
            b.iter(|| pool.install(|| black_box(out_of(&t, true))))
        });
    }
    g.finish();
}

/// Summary and full-cell rows of a fixed seed set (tessellation built once, outside the timing).
fn bench_fixed(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    pool: &rayon::ThreadPool,
    label: &str,
    s: SeedSet,
    d: Domain,
) {
    let n = s.len();
    let t = Tessellation::new(s, d).unwrap();
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function(BenchmarkId::new("build_cells", label), |b| {
        b.iter(|| pool.install(|| black_box(summary_of(&t))))
    });
    g.bench_function(BenchmarkId::new("full_cells", label), |b| {
        b.iter(|| pool.install(|| black_box(full_of(&t))))
    });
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
                        // The full cell, same treatment as `build_cells` (grid built inside).
                        let d = if periodic {
                            Domain::periodic([0.0; 3], [side; 3])
                        } else {
                            Domain::walls([0.0; 3], [side; 3])
                        };
                        g.bench_with_input(BenchmarkId::new("full_cells", &label), &s, |b, s| {
                            b.iter(|| {
                                pool.install(|| {
                                    black_box(full_of(&Tessellation::new(s.clone(), d).unwrap()))
                                })
                            })
                        });
                    }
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
    // Clustered extremes, one thread: time per cell against the uniform rows above.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let (s, d) = common::tight_cluster(20_000, 3);
    bench_fixed(&mut g, &pool, "tight_20000_walls_1t", s, d);
    for periodic in [false, true] {
        if let Some((s, d)) = common::sdss(periodic) {
            let label = format!("sdss_{}_1t", if periodic { "periodic" } else { "walls" });
            bench_fixed(&mut g, &pool, &label, s, d);
        }
    }
    g.finish();
}

/// The side test of clipping, three ways, on the same 4096 random (vertex, plane) queries:
/// ours (vertex built once, filtered test per plane, exact fallback when uncertain),
/// `geogram_predicates::side4_3d` (filtered, per call from five points), and robust's adaptive
/// `insphere` × `orient3d` (per call).
fn bench_predicates(c: &mut Criterion) {
    use oracles::insphere_sign;
    use rand::{RngExt, SeedableRng};
    use vorocosm::geom::predicates::{side_filtered, FPlane, FVertex, PlaneSrc};
    let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
    let mut pt = || {
        [
            rng.random::<f64>(),
            rng.random::<f64>(),
            rng.random::<f64>(),
        ]
    };
    let q: Vec<[[f64; 3]; 5]> = (0..4096).map(|_| [pt(), pt(), pt(), pt(), pt()]).collect();
    let per = [1.0; 3];
    let bis = |q: [f64; 3]| PlaneSrc::Bisector { q, shift: [0; 3] };
    let pre: Vec<(FVertex, FPlane)> = q
        .iter()
        .map(|x| {
            let f: Vec<FPlane> = (1..5)
                .map(|i| FPlane::new(&bis(x[i]), &x[0], &per))
                .collect();
            (FVertex::new(&f[0], &f[1], &f[2]), f[3])
        })
        .collect();
    let mut g = c.benchmark_group("predicates/side_4096");
    g.throughput(Throughput::Elements(q.len() as u64));
    g.bench_function("vorocosm_filtered_cached_vertex", |b| {
        b.iter(|| {
            pre.iter()
                .map(|(v, f)| side_filtered(v, f).unwrap_or(0) as i64)
                .sum::<i64>()
        })
    });
    g.bench_function("vorocosm_build_plane_and_vertex_then_test", |b| {
        b.iter(|| {
            q.iter()
                .map(|x| {
                    let f: Vec<FPlane> = (1..5)
                        .map(|i| FPlane::new(&bis(x[i]), &x[0], &per))
                        .collect();
                    side_filtered(&FVertex::new(&f[0], &f[1], &f[2]), &f[3]).unwrap_or(0) as i64
                })
                .sum::<i64>()
        })
    });
    g.bench_function("geogram_side4_3d", |b| {
        b.iter(|| {
            q.iter()
                .map(|x| geogram_predicates::side4_3d(&x[0], &x[1], &x[2], &x[3], &x[4]) as i64)
                .sum::<i64>()
        })
    });
    g.bench_function("robust_insphere_orient3d", |b| {
        b.iter(|| {
            q.iter()
                .map(|x| insphere_sign(x[0], x[1], x[2], x[3], x[4]) as i64)
                .sum::<i64>()
        })
    });
    g.finish();
}

/// Clustered and real-catalogue seeds against uniform seeds of the same count, one thread, in
/// the same run (`cargo bench --bench cells -- clustered_search`): time per cell of the
/// neighbour search that adapts to local density. Rows `clustered_search/<path>/<label>` with
/// path `summary` (fast path) or `full` (the full `Cell`); labels `tight_<n>` (99 % of the seeds
/// in a box 10⁻⁶ of the side, walls), `thomas_<n>_<domain>` (Thomas process: n/20 parents,
/// σ = 0.3 parent spacings), `sdss_<domain>` (the SDSS DR7 sample in its bounding box),
/// `sdss_cube_<domain>` (the same padded to a cube) and their baselines
/// `uniform_<n>_<domain>` (Poisson seeds in a box of side n^(1/3)). The tessellation is built
/// outside the timing. `VOROCOSM_BENCH_LARGE=1` adds the tight cluster at 10^5.
fn bench_clustered(c: &mut Criterion) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("clustered_search");
    g.sample_size(10);
    let uniform = |n: usize, periodic: bool| {
        let side = (n as f64).cbrt();
        let d = if periodic {
            Domain::periodic([0.0; 3], [side; 3])
        } else {
            Domain::walls([0.0; 3], [side; 3])
        };
        (SeedSet::poisson(n, &d.bounds, 7).unwrap(), d)
    };
    let mut rows: Vec<(String, SeedSet, Domain)> = Vec::new();
    let mut tight = vec![20_000usize];
    if std::env::var("VOROCOSM_BENCH_LARGE").is_ok() {
        tight.push(100_000);
    }
    for n in tight {
        let (s, d) = common::tight_cluster(n, 3);
        rows.push((format!("tight_{n}"), s, d));
        let (s, d) = uniform(n, false);
        rows.push((format!("uniform_{n}_walls"), s, d));
    }
    for periodic in [false, true] {
        let dom = if periodic { "periodic" } else { "walls" };
        let n = 100_000usize;
        let (s, d) = uniform(n, periodic);
        let thomas = SeedSet::clustered(
            n,
            n / 20,
            0.3 * (n as f64).cbrt() / (n as f64 / 20.0).cbrt(),
            &d.bounds,
            7,
        )
        .unwrap();
        rows.push((format!("thomas_{n}_{dom}"), thomas, d));
        rows.push((format!("uniform_{n}_{dom}"), s, d));
        if let Some((s, d)) = common::sdss(periodic) {
            let m = s.len();
            rows.push((format!("sdss_{dom}"), s, d));
            if let Some((s, d)) = common::sdss_cube(periodic) {
                rows.push((format!("sdss_cube_{dom}"), s, d));
            }
            let (s, d) = uniform(m, periodic);
            rows.push((format!("uniform_{m}_{dom}"), s, d));
        }
    }
    for (label, s, d) in rows {
        let n = s.len();
        let t = Tessellation::new(s, d).unwrap();
        g.throughput(Throughput::Elements(n as u64));
        g.bench_function(BenchmarkId::new("summary", &label), |b| {
            b.iter(|| pool.install(|| black_box(summary_of(&t))))
        });
        g.bench_function(BenchmarkId::new("full", &label), |b| {
            b.iter(|| pool.install(|| black_box(full_of(&t))))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_predicates, bench_out, bench, bench_clustered);
criterion_main!(benches);
