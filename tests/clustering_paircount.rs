//! Pair counts against the brute-force O(N²) count: exact integers (and Σ w), open and periodic
//! boxes, weighted and not, auto and cross, 1/2/3 threads, points at bin-edge distances.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use vorocosm::clustering::{
    count_pairs_auto, count_pairs_brute, count_pairs_cross, Bins, Boundary, CountParams,
    PairCounts, Points,
};

fn random_points(n: usize, side: f64, seed: u64, weights: bool) -> Points {
    let mut rng = Pcg64::seed_from_u64(seed);
    let c = || (0..n).map(|_| 0.0).collect::<Vec<f64>>();
    let (mut x, mut y, mut z) = (c(), c(), c());
    for i in 0..n {
        x[i] = rng.random::<f64>() * side;
        y[i] = rng.random::<f64>() * side;
        z[i] = rng.random::<f64>() * side;
    }
    let w = weights.then(|| (0..n).map(|_| 0.25 + rng.random::<f64>()).collect());
    Points::new(x, y, z, w).unwrap()
}

/// A clustered set (points in small blobs) so that small bins are populated.
fn clustered_points(n: usize, side: f64, seed: u64) -> Points {
    let mut rng = Pcg64::seed_from_u64(seed);
    let centres: Vec<[f64; 3]> = (0..8)
        .map(|_| {
            [
                rng.random::<f64>() * side,
                rng.random::<f64>() * side,
                rng.random::<f64>() * side,
            ]
        })
        .collect();
    let mut p = Vec::with_capacity(n);
    for i in 0..n {
        let c = centres[i % centres.len()];
        let mut q = [0.0; 3];
        for k in 0..3 {
            q[k] = (c[k] + (rng.random::<f64>() - 0.5) * 0.1 * side).rem_euclid(side);
        }
        p.push(q);
    }
    Points::from_xyz(&p).unwrap()
}

fn assert_same(a: &PairCounts, b: &PairCounts, what: &str) {
    assert_eq!(a.npairs, b.npairs, "{what}: npairs");
    for k in 0..a.npairs.len() {
        let (x, y) = (a.wsum[k], b.wsum[k]);
        assert!(
            (x - y).abs() <= 1e-12 * x.abs().max(1.0),
            "{what}: wsum bin {k}: {x} vs {y}"
        );
        let (x, y) = (a.rsum[k], b.rsum[k]);
        assert!(
            (x - y).abs() <= 1e-12 * x.abs().max(1.0),
            "{what}: rsum bin {k}: {x} vs {y}"
        );
    }
}

fn params() -> CountParams {
    CountParams::default()
}

fn pool(t: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(t)
        .build()
        .unwrap()
}

#[test]
fn auto_and_cross_equal_brute_force_open_and_periodic() {
    let side = 10.0;
    for (seed, weighted) in [(1u64, false), (2, true)] {
        let a = random_points(700, side, seed, weighted);
        let b = random_points(500, side, seed + 100, weighted);
        for bins in [
            Bins::log(0.05, 4.9, 9).unwrap(),
            Bins::linear(0.0, 5.0, 7).unwrap(),
        ] {
            for boundary in [Boundary::Open, Boundary::periodic_cube(side)] {
                let what = format!("seed {seed} w {weighted} {boundary:?} {:?}", bins.edges());
                let brute = count_pairs_brute(&a, None, &bins, &boundary).unwrap();
                let fast = count_pairs_auto(&a, &bins, &boundary, &params()).unwrap();
                assert_same(&fast, &brute, &format!("auto {what}"));
                let brute = count_pairs_brute(&a, Some(&b), &bins, &boundary).unwrap();
                let fast = count_pairs_cross(&a, &b, &bins, &boundary, &params()).unwrap();
                assert_same(&fast, &brute, &format!("cross {what}"));
            }
        }
    }
}

#[test]
fn clustered_points_every_refinement_and_no_ravg() {
    let side = 20.0;
    let a = clustered_points(1200, side, 7);
    let bins = Bins::log(0.01, 10.0, 12).unwrap();
    for boundary in [Boundary::Open, Boundary::periodic_cube(side)] {
        let brute = count_pairs_brute(&a, None, &bins, &boundary).unwrap();
        for refine in 1..=5 {
            for ravg in [false, true] {
                let p = CountParams {
                    ravg,
                    refine,
                    nregions: 1,
                };
                let fast = count_pairs_auto(&a, &bins, &boundary, &p).unwrap();
                assert_eq!(
                    fast.npairs, brute.npairs,
                    "{boundary:?} refine {refine} ravg {ravg}"
                );
            }
        }
    }
}

#[test]
fn thread_counts_give_identical_bits() {
    let a = random_points(3000, 50.0, 11, true);
    let b = random_points(2000, 50.0, 12, true);
    let bins = Bins::log(0.5, 20.0, 10).unwrap();
    for boundary in [Boundary::Open, Boundary::periodic_cube(50.0)] {
        let run = |t: usize| {
            pool(t).install(|| {
                (
                    count_pairs_auto(&a, &bins, &boundary, &params()).unwrap(),
                    count_pairs_cross(&a, &b, &bins, &boundary, &params()).unwrap(),
                )
            })
        };
        let one = run(1);
        for t in [2, 3] {
            let other = run(t);
            assert_eq!(one.0.npairs, other.0.npairs);
            assert_eq!(one.1.npairs, other.1.npairs);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&one.0.rsum), bits(&other.0.rsum), "rsum, {t} threads");
            assert_eq!(bits(&one.0.wsum), bits(&other.0.wsum), "wsum, {t} threads");
            assert_eq!(
                bits(&one.1.wsum),
                bits(&other.1.wsum),
                "cross wsum, {t} threads"
            );
        }
    }
}

#[test]
fn auto_equals_cross_with_itself_including_self_pairs() {
    let a = random_points(400, 5.0, 21, true);
    let bins = Bins::linear(0.0, 2.0, 5).unwrap();
    for boundary in [Boundary::Open, Boundary::periodic_cube(5.0)] {
        let auto = count_pairs_auto(&a, &bins, &boundary, &params()).unwrap();
        let cross = count_pairs_cross(&a, &a, &bins, &boundary, &params()).unwrap();
        assert_same(&auto, &cross, "auto vs cross(A, A)");
        // the self pairs are in the first bin
        assert!(auto.npairs[0] >= 400);
    }
}

#[test]
fn points_exactly_at_bin_edges() {
    // Integer coordinates: every r² is an exact integer; edges 1, 2, 3, 5 have exact squares.
    let mut p = Vec::new();
    for i in 0..6 {
        for j in 0..6 {
            for k in 0..6 {
                p.push([i as f64, j as f64, k as f64]);
            }
        }
    }
    let pts = Points::from_xyz(&p).unwrap();
    let bins = Bins::from_edges(vec![1.0, 2.0, 3.0, 5.0]).unwrap();
    let c = count_pairs_auto(&pts, &bins, &Boundary::Open, &params()).unwrap();
    let brute = count_pairs_brute(&pts, None, &bins, &Boundary::Open).unwrap();
    assert_eq!(c.npairs, brute.npairs);
    // Independent count by integer arithmetic with the convention lo² ≤ r² < hi².
    let mut expect = [0u64; 3];
    let e2 = [1i64, 4, 9, 25];
    for a in &p {
        for b in &p {
            let r2: i64 = (0..3).map(|k| ((a[k] - b[k]) as i64).pow(2)).sum();
            for bin in 0..3 {
                if r2 >= e2[bin] && r2 < e2[bin + 1] {
                    expect[bin] += 1;
                }
            }
        }
    }
    assert_eq!(c.npairs, expect.to_vec());
    // Pairs at distance exactly 2 (r² = 4) are in bin 1, at exactly 5 (r² = 25) in none.
    // Periodic: side 12 (a 6³ lattice of spacing 2 would do too); edges at exact distances.
    let q: Vec<[f64; 3]> = p
        .iter()
        .map(|a| [a[0] * 2.0, a[1] * 2.0, a[2] * 2.0])
        .collect();
    let pts = Points::from_xyz(&q).unwrap();
    let bins = Bins::from_edges(vec![0.0, 2.0, 4.0, 6.0]).unwrap();
    let boundary = Boundary::periodic_cube(12.0);
    let c = count_pairs_auto(&pts, &bins, &boundary, &params()).unwrap();
    let brute = count_pairs_brute(&pts, None, &bins, &boundary).unwrap();
    assert_eq!(c.npairs, brute.npairs);
    // Lattice offsets (a, b, c)·2: bin 0 = [0, 2) holds only the point itself; bin 1 = [2, 4)
    // holds a²+b²+c² ∈ {1, 2, 3}: 6 + 12 + 8; bin 2 = [4, 6) holds {4, 5, 6, 8}: 6 + 24 + 24 +
    // 12 (r = 4 is an edge: the bin above it); r = 6 (offset 3 = L/2, and (2,2,1)) is rmax:
    // not counted.
    let n = 216u64;
    assert_eq!(c.npairs, vec![n, 26 * n, 66 * n]);
}

#[test]
fn jackknife_region_counts_add_up() {
    let a = random_points(2000, 30.0, 31, true);
    let labels: Vec<u32> = (0..a.len())
        .map(|i| ((a.x[i] / 10.0) as u32).min(2) * 3 + ((a.y[i] / 10.0) as u32).min(2))
        .collect();
    let a = a.with_regions(labels.clone()).unwrap();
    let bins = Bins::log(0.5, 12.0, 6).unwrap();
    let p = CountParams {
        nregions: 9,
        ..CountParams::default()
    };
    for boundary in [Boundary::Open, Boundary::periodic_cube(30.0)] {
        let c = count_pairs_auto(&a, &bins, &boundary, &p).unwrap();
        for k in 0..9 {
            let keep: Vec<usize> = (0..a.len()).filter(|&i| labels[i] != k as u32).collect();
            let sub = a.select(&keep);
            let direct = count_pairs_auto(&sub, &bins, &boundary, &CountParams::default()).unwrap();
            for b in 0..bins.nbins() {
                let x = c.weighted_count_without(b, k);
                let y = direct.weighted_count(b);
                assert!(
                    (x - y).abs() <= 1e-9 * y.max(1.0),
                    "region {k} bin {b}: {x} vs {y}"
                );
            }
        }
    }
}

#[test]
fn bad_inputs_are_refused() {
    let a = random_points(10, 10.0, 1, false);
    let bins = Bins::log(0.1, 6.0, 3).unwrap();
    // rmax beyond half the period
    assert!(count_pairs_auto(&a, &bins, &Boundary::periodic_cube(10.0), &params()).is_err());
    // empty catalogue
    let e = Points::default();
    assert!(count_pairs_auto(&e, &bins, &Boundary::Open, &params()).is_err());
    // point outside the periodic box
    let out = Points::from_xyz(&[[1.0, 1.0, 1.0], [21.0, 1.0, 1.0]]).unwrap();
    assert!(count_pairs_auto(&out, &bins, &Boundary::periodic_cube(20.0), &params()).is_err());
    // NaN and negative weights
    assert!(Points::from_xyz(&[[f64::NAN, 0.0, 0.0]]).is_err());
    assert!(Points::new(vec![0.0], vec![0.0], vec![0.0], Some(vec![-1.0])).is_err());
}
