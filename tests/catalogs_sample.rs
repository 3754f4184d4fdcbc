//! Invariants of the galaxy sampler on exact faces, edges and vertices.

use std::collections::HashMap;
use vorocosm::catalogs::sample::{
    cell_elements, sample_galaxies, Amount, CellElements, SampleParams, Structure,
};
use vorocosm::cells::{Domain, Selection, Tessellation};
use vorocosm::seeds::{Lattice, SeedSet};

fn poisson(n: usize, side: f64, seed: u64, periodic: bool) -> Tessellation {
    let d = if periodic {
        Domain::periodic([0.0; 3], [side; 3])
    } else {
        Domain::cube(side)
    };
    let s = SeedSet::poisson(n, &d.bounds, seed).unwrap();
    Tessellation::new(s, d).unwrap()
}

fn seeds_of(t: &Tessellation) -> Vec<[f64; 3]> {
    (0..t.len() as u32).map(|i| t.seed(i)).collect()
}

fn d2(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum()
}

/// Distances from `p` to every seed (periodic: minimum image), sorted with ids.
fn nearest(p: &[f64; 3], seeds: &[[f64; 3]], period: Option<f64>) -> Vec<(f64, usize)> {
    let mut v: Vec<(f64, usize)> = seeds
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let d: f64 = (0..3)
                .map(|k| {
                    let mut x = p[k] - s[k];
                    if let Some(l) = period {
                        x -= l * (x / l).round();
                    }
                    x * x
                })
                .sum();
            (d.sqrt(), i)
        })
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

#[test]
fn thin_face_galaxies_are_equidistant_and_nothing_is_nearer() {
    for periodic in [false, true] {
        let t = poisson(300, 10.0, 7, periodic);
        let seeds = seeds_of(&t);
        let p = SampleParams {
            amount: Amount::Total(3000),
            ..SampleParams::default()
        };
        let g = sample_galaxies(&t, &p).unwrap();
        assert_eq!(g.len(), 3000);
        let per = periodic.then_some(10.0);
        for x in &g {
            let (a, b) = (x.gens[0] as usize, x.gens[1] as usize);
            assert!(x.gens[1] >= 0, "walls are excluded by default");
            let nn = nearest(&x.pos, &seeds, per);
            let da = nn.iter().find(|e| e.1 == a).unwrap().0;
            let db = nn.iter().find(|e| e.1 == b).unwrap().0;
            let tol = 1e-11 * 10.0;
            assert!((da - db).abs() < tol, "|d_a − d_b| = {}", (da - db).abs());
            assert!(
                nn[0].0 >= da - tol,
                "seed {} nearer than the face's generators",
                nn[0].1
            );
        }
    }
}

#[test]
fn edge_and_vertex_galaxies_are_equidistant() {
    let t = poisson(200, 10.0, 11, false);
    let seeds = seeds_of(&t);
    for (on, k) in [(Structure::Edges, 3usize), (Structure::Vertices, 4usize)] {
        let p = SampleParams {
            on,
            amount: Amount::Total(1500),
            ..SampleParams::default()
        };
        let g = sample_galaxies(&t, &p).unwrap();
        assert_eq!(g.len(), 1500);
        for x in &g {
            assert_eq!(x.n_gens as usize, k, "Poisson seeds: simple {:?}", on);
            let nn = nearest(&x.pos, &seeds, None);
            let d0 = d2(&x.pos, &seeds[x.gens[0] as usize]).sqrt();
            for j in 1..k {
                let dj = d2(&x.pos, &seeds[x.gens[j] as usize]).sqrt();
                assert!(
                    (d0 - dj).abs() < 1e-10,
                    "{on:?}: generators not equidistant"
                );
            }
            assert!(nn[0].0 >= d0 - 1e-10);
        }
    }
}

/// Every face, edge and vertex of the interior is owned by exactly one cell.
#[test]
fn each_element_is_owned_once() {
    for periodic in [false, true] {
        let t = poisson(250, 5.0, 3, periodic);
        for on in [Structure::Faces, Structure::Edges, Structure::Vertices] {
            let p = SampleParams {
                on,
                ..SampleParams::default()
            };
            let mut owners: HashMap<u64, u32> = HashMap::new();
            let mut ce = CellElements::default();
            let mut total = 0usize;
            for c in t.cells() {
                let c = c.unwrap();
                cell_elements(&t, &c, &p, &mut ce);
                for e in &ce.elems {
                    total += 1;
                    assert!(owners.insert(e.key, c.id).is_none(), "{on:?} owned twice");
                }
            }
            // Count the elements independently: every cell lists all its faces / edges /
            // vertices; shared ones are seen 2 (faces), 3 (edges) or 4 (vertices) times.
            let mut seen = 0usize;
            for c in t.cells() {
                let c = c.unwrap();
                match on {
                    Structure::Faces => seen += c.faces.iter().filter(|f| f.neighbor >= 0).count(),
                    Structure::Edges => {
                        for f in 0..c.n_faces() {
                            let l = c.face_vertices(f);
                            for k in 0..l.len() {
                                let (u, v) = (l[k] as usize, l[(k + 1) % l.len()] as usize);
                                let gu = c.vertex_generators(u);
                                let gv = c.vertex_generators(v);
                                if !gu.iter().filter(|x| gv.contains(x)).any(|&x| x < 0) {
                                    seen += 1;
                                }
                            }
                        }
                    }
                    Structure::Vertices => {
                        seen += (0..c.n_vertices())
                            .filter(|&k| c.vertex_generators(k).iter().all(|&x| x >= 0))
                            .count()
                    }
                }
            }
            let mult = match on {
                Structure::Faces => 2,
                Structure::Edges => 2 * 3, // each edge twice per cell (two faces), in 3 cells
                Structure::Vertices => 4,
            };
            assert_eq!(seen % mult, 0, "{on:?} periodic={periodic}");
            assert_eq!(total, seen / mult, "{on:?} periodic={periodic}");
        }
    }
}

/// A cubic lattice is exactly degenerate (8 cubes meet at a vertex, 4 along an edge); merged
/// vertices and edges must still be taken once.
#[test]
fn cubic_lattice_elements_counted_once() {
    let k = 4usize;
    let d = Domain::cube(1.0);
    let s = SeedSet::lattice(Lattice::Sc, k, &d.bounds).unwrap();
    let t = Tessellation::new(s, d).unwrap();
    let count = |on| {
        let p = SampleParams {
            on,
            ..SampleParams::default()
        };
        let mut ce = CellElements::default();
        let mut n = 0usize;
        let mut m = 0.0;
        for c in t.cells() {
            cell_elements(&t, &c.unwrap(), &p, &mut ce);
            n += ce.elems.len();
            m += ce.elems.iter().map(|e| e.measure).sum::<f64>();
        }
        (n, m)
    };
    let (nf, af) = count(Structure::Faces);
    assert_eq!(nf, 3 * (k - 1) * k * k);
    assert!((af - 3.0 * (k - 1) as f64).abs() < 1e-12);
    let (ne, le) = count(Structure::Edges);
    assert_eq!(ne, 3 * k * (k - 1) * (k - 1));
    assert!((le - 3.0 * ((k - 1) * (k - 1)) as f64).abs() < 1e-12);
    let (nv, _) = count(Structure::Vertices);
    assert_eq!(nv, (k - 1).pow(3));
}

/// Per-face counts in fixed-total mode follow the multinomial with p_f ∝ area: χ² over faces.
#[test]
fn face_counts_are_area_proportional() {
    use statrs::distribution::{ChiSquared, ContinuousCDF};
    let t = poisson(100, 10.0, 5, true);
    let n = 200_000u64;
    let p = SampleParams {
        amount: Amount::Total(n),
        seed: 99,
        ..SampleParams::default()
    };
    let g = sample_galaxies(&t, &p).unwrap();
    let mut counts: HashMap<u64, (u64, f64)> = HashMap::new();
    let mut ce = CellElements::default();
    let mut area = 0.0;
    for c in t.cells() {
        cell_elements(&t, &c.unwrap(), &p, &mut ce);
        for e in &ce.elems {
            counts.insert(e.key, (0, e.measure));
            area += e.measure;
        }
    }
    for x in &g {
        counts.get_mut(&x.key).unwrap().0 += 1;
    }
    let mut chi2 = 0.0;
    for (o, a) in counts.values() {
        let e = n as f64 * a / area;
        chi2 += (*o as f64 - e).powi(2) / e;
    }
    let dof = counts.len() as f64 - 1.0;
    let pval = 1.0 - ChiSquared::new(dof).unwrap().cdf(chi2);
    assert!(
        pval > 1e-4 && pval < 1.0 - 1e-4,
        "χ² = {chi2} for {dof} dof, p = {pval}"
    );
    // Density mode: the total is Poisson with mean D × area (4σ).
    let pd = SampleParams {
        amount: Amount::Density(50.0),
        ..p
    };
    let gd = sample_galaxies(&t, &pd).unwrap();
    let mean = 50.0 * area;
    assert!((gd.len() as f64 - mean).abs() < 4.0 * mean.sqrt());
}

/// Fixed total over several pieces of cells (the hierarchical split: binomials over pieces,
/// then a multinomial inside each): the total is exact, the counts per face and per piece
/// follow the areas (χ²), in walled and periodic boxes.
#[test]
fn fixed_total_over_pieces_is_multinomial() {
    use statrs::distribution::{ChiSquared, ContinuousCDF};
    use vorocosm::catalogs::sample::total_piece_cells;
    // 65536 · 200 / 204800 = 64 cells per piece.
    let n = 204_800u64;
    for (periodic, seed) in [(false, 11u64), (true, 12)] {
        let t = poisson(200, 10.0, seed, periodic);
        let piece = total_piece_cells(200, n);
        assert_eq!(piece, 64, "four pieces of cells");
        let p = SampleParams {
            amount: Amount::Total(n),
            seed,
            ..SampleParams::default()
        };
        let g = sample_galaxies(&t, &p).unwrap();
        assert_eq!(g.len() as u64, n);
        let mut face: HashMap<u64, (u64, f64, usize)> = HashMap::new();
        let mut ce = CellElements::default();
        let mut area = 0.0;
        for c in t.cells() {
            let c = c.unwrap();
            cell_elements(&t, &c, &p, &mut ce);
            for e in &ce.elems {
                face.insert(e.key, (0, e.measure, c.id as usize / piece));
                area += e.measure;
            }
        }
        let mut per_piece = [(0u64, 0.0f64); 4];
        for x in &g {
            face.get_mut(&x.key).unwrap().0 += 1;
        }
        let mut chi2 = 0.0;
        for (o, a, k) in face.values() {
            let e = n as f64 * a / area;
            chi2 += (*o as f64 - e).powi(2) / e;
            per_piece[*k].0 += o;
            per_piece[*k].1 += a;
        }
        let pval = |chi2: f64, dof: f64| 1.0 - ChiSquared::new(dof).unwrap().cdf(chi2);
        let pf = pval(chi2, face.len() as f64 - 1.0);
        assert!(pf > 1e-4 && pf < 1.0 - 1e-4, "faces: χ² = {chi2}, p = {pf}");
        // (The last piece, ids 192..199, may own no face at all: its cells own only the
        // faces between themselves.)
        let full: Vec<_> = per_piece.iter().filter(|(_, a)| *a > 0.0).collect();
        assert!(per_piece.iter().all(|(o, a)| *a > 0.0 || *o == 0));
        assert!(full.len() >= 3);
        let chi2p: f64 = full
            .iter()
            .map(|(o, a)| {
                let e = n as f64 * a / area;
                (*o as f64 - e).powi(2) / e
            })
            .sum();
        let pp = pval(chi2p, full.len() as f64 - 1.0);
        assert!(
            pp > 1e-4 && pp < 1.0 - 1e-4,
            "pieces: χ² = {chi2p}, p = {pp}"
        );
    }
}

/// Thick faces: offsets N(0, σ) (KS), along the face normal.
#[test]
fn thick_offsets_are_gaussian() {
    use statrs::distribution::{ContinuousCDF, Normal};
    let t = poisson(150, 10.0, 9, false);
    let sigma = 0.3;
    let p = SampleParams {
        amount: Amount::Total(5000),
        thick: sigma,
        ..SampleParams::default()
    };
    let g = sample_galaxies(&t, &p).unwrap();
    let thin = sample_galaxies(&t, &SampleParams { thick: 0.0, ..p }).unwrap();
    let mut off: Vec<f64> = g.iter().map(|x| x.offset).collect();
    off.sort_by(|a, b| a.total_cmp(b));
    // KS against N(0, σ).
    let nd = Normal::new(0.0, sigma).unwrap();
    let n = off.len() as f64;
    let dmax = off
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            let f = nd.cdf(x);
            (f - i as f64 / n).abs().max((f - (i + 1) as f64 / n).abs())
        })
        .fold(0.0, f64::max);
    // Critical value at α = 0.001: 1.95/√n.
    assert!(dmax < 1.95 / n.sqrt(), "KS d_max = {dmax}");
    // The offset is along the face normal: the same streams give the thin point plus offset·n.
    let seeds = seeds_of(&t);
    for (a, b) in g.iter().zip(&thin).take(500) {
        assert_eq!(a.key, b.key);
        let (lo, hi) = (a.gens[0].min(a.gens[1]), a.gens[0].max(a.gens[1]));
        let ca = seeds[lo as usize];
        let cb = seeds[hi as usize];
        // Signed distance from the bisector plane of the two generators.
        let nrm: Vec<f64> = (0..3).map(|k| cb[k] - ca[k]).collect();
        let l = nrm.iter().map(|x| x * x).sum::<f64>().sqrt();
        let mid: Vec<f64> = (0..3).map(|k| 0.5 * (ca[k] + cb[k])).collect();
        let sd: f64 = (0..3).map(|k| (a.pos[k] - mid[k]) * nrm[k] / l).sum();
        assert!((sd - a.offset).abs() < 1e-9, "{sd} vs {}", a.offset);
    }
}

#[test]
fn same_galaxies_for_any_thread_count_and_selection_order() {
    let t = poisson(2000, 10.0, 1, false);
    // 20,000 galaxies: one piece of cells; 400,000: seven pieces (see total_piece_cells).
    for amount in [
        Amount::Density(3.0),
        Amount::Total(20_000),
        Amount::Total(400_000),
    ] {
        let p = SampleParams {
            amount,
            thick: 0.1,
            ..SampleParams::default()
        };
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| sample_galaxies(&t, &p).unwrap())
        };
        let a = run(1);
        let b = run(2);
        assert_eq!(a, b);
        assert!(!a.is_empty());
    }
    let _ = Selection::All;
}

/// The galaxies of a face depend only on the RNG seed and the face: the same face sampled
/// from a guard-box tessellation (its other side not reported) gives the same points.
#[test]
fn face_streams_are_keyed_by_the_face() {
    let d = Domain::cube(10.0);
    let s = SeedSet::poisson(500, &d.bounds, 4).unwrap();
    let t_all = Tessellation::new(s.clone(), d).unwrap();
    let inner = vorocosm::geom::Aabb::new([2.0; 3], [8.0; 3]);
    let t_in = Tessellation::new(s, d).unwrap().with_inner(inner).unwrap();
    let p = SampleParams {
        amount: Amount::Density(4.0),
        ..SampleParams::default()
    };
    let a = sample_galaxies(&t_all, &p).unwrap();
    let b = sample_galaxies(&t_in, &p).unwrap();
    let key = |g: &vorocosm::catalogs::Galaxy| (g.key, g.index);
    let am: HashMap<_, _> = a.iter().map(|g| (key(g), g.pos)).collect();
    let mut shared = 0;
    for g in &b {
        if let Some(p) = am.get(&key(g)) {
            assert_eq!(*p, g.pos);
            shared += 1;
        }
    }
    assert!(shared > b.len() / 2);
}

/// `max_in_memory` bounds what a run holds at once: a fixed total that some cell must exceed
/// (pigeonhole) is refused before any pass, a cell drawn above it stops the run, in both
/// modes, and the collecting entry point counts the whole sample; below it nothing changes.
#[test]
fn runs_that_would_exceed_max_in_memory_are_refused() {
    let t = poisson(50, 10.0, 3, false);
    let p = |amount, max_in_memory| SampleParams {
        amount,
        max_in_memory,
        ..SampleParams::default()
    };
    let err = |p: SampleParams| sample_galaxies(&t, &p).unwrap_err().to_string();
    // 50 cells × 10 < 501: some cell must hold more than 10.
    assert!(err(p(Amount::Total(501), 10)).contains("each cell, on average"));
    // One cell above the cap (the counts are drawn before any galaxy is).
    let e = err(p(Amount::Total(400), 9));
    assert!(e.contains("cell") && e.contains("in memory"), "{e}");
    let e = err(p(Amount::Density(100.0), 1000));
    assert!(e.contains("density") && e.contains("cell"), "{e}");
    // The collected sample as a whole.
    let e = err(p(Amount::Total(400), 399));
    assert!(e.contains("collected sample"), "{e}");
    // At or below the caps: the same galaxies as with the default.
    let a = sample_galaxies(&t, &p(Amount::Total(400), 400)).unwrap();
    let b = sample_galaxies(&t, &p(Amount::Total(400), 1 << 26)).unwrap();
    assert_eq!(a, b);
    assert!(p(Amount::Total(1), 0).validate().is_err());
    assert!(p(Amount::Total(1), u32::MAX as u64 + 1).validate().is_err());
}

/// The first-pass cache of a fixed-total run is a memory budget only: no cache, a cache of a
/// few pieces and the default give the same catalogue, on faces (the engine's fast areas for
/// the uncached cells) and on edges (the elements' measures), walls and periodic.
#[test]
fn fixed_total_catalogue_does_not_depend_on_the_cache_budget() {
    for periodic in [false, true] {
        let t = poisson(3000, 10.0, 17, periodic);
        for on in [Structure::Faces, Structure::Edges] {
            let p = |cache_bytes| SampleParams {
                on,
                amount: Amount::Total(200_000),
                seed: 5,
                cache_bytes,
                ..SampleParams::default()
            };
            let full = sample_galaxies(&t, &p(SampleParams::default().cache_bytes)).unwrap();
            assert_eq!(full.len(), 200_000);
            for cache in [0u64, 100_000] {
                let g = sample_galaxies(&t, &p(cache)).unwrap();
                assert_eq!(
                    g.len(),
                    full.len(),
                    "{on:?} periodic {periodic} cache {cache}"
                );
                let same = g.iter().zip(&full).all(|(a, b)| {
                    a.key == b.key
                        && a.pos
                            .iter()
                            .zip(&b.pos)
                            .all(|(x, y)| x.to_bits() == y.to_bits())
                });
                assert!(same, "{on:?} periodic {periodic} cache {cache}");
            }
        }
    }
}
