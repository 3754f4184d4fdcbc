//! The exact predicates against two independent exact implementations (robust's adaptive
//! insphere/orient3d and geogram_predicates' side4_3d), near and at degeneracy.

use rand::{RngExt, SeedableRng};
use vorocosm::geom::predicates::{
    insphere_sign, side_exact, side_filtered, FPlane, FVertex, PlaneSrc, XPlane,
};

fn bis(q: [f64; 3]) -> PlaneSrc {
    PlaneSrc::Bisector { q, shift: [0; 3] }
}

/// Our side of vertex (a,b,c) of cell p against e: filter if certified, else exact.
fn ours(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3], e: [f64; 3]) -> (i8, Option<i8>) {
    let per = [1.0; 3];
    let srcs = [bis(a), bis(b), bis(c), bis(e)];
    let f: Vec<FPlane> = srcs.iter().map(|s| FPlane::new(s, &p, &per)).collect();
    let x: Vec<XPlane> = srcs.iter().map(|s| XPlane::new(s, &p, &per)).collect();
    let v = FVertex::new(&f[0], &f[1], &f[2]);
    let hw = if v.h[3] > 0.0 { 1 } else { -1 };
    let filt = side_filtered(&v, &f[3]).map(|s| s * hw);
    (side_exact(&x[0], &x[1], &x[2], &x[3]), filt)
}

fn geogram(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3], e: [f64; 3]) -> i8 {
    // side4_3d is +1 when the vertex is on p's side of the bisector (p, e) for a positively
    // oriented tetrahedron (p,a,b,c) in geogram's convention (robust's orient3d < 0), so ours is
    // −side4_3d · orientation.
    let s = match geogram_predicates::side4_3d(&p, &a, &b, &c, &e) {
        geogram_predicates::Sign::Positive => -1,
        geogram_predicates::Sign::Negative => 1,
        geogram_predicates::Sign::Zero => 0,
    };
    s * -vorocosm::geom::predicates::orient3d_sign(p, a, b, c)
}

fn check(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3], e: [f64; 3]) -> i8 {
    if vorocosm::geom::predicates::orient3d_sign(p, a, b, c) == 0 {
        return 2;
    }
    let (exact, filt) = ours(p, a, b, c, e);
    assert_eq!(
        exact,
        insphere_sign(p, a, b, c, e),
        "vs robust at {p:?} {a:?} {b:?} {c:?} {e:?}"
    );
    assert_eq!(
        exact,
        geogram(p, a, b, c, e),
        "vs geogram at {p:?} {a:?} {b:?} {c:?} {e:?}"
    );
    if let Some(s) = filt {
        assert_eq!(s, exact, "filter certified a wrong sign");
    }
    // The vertex does not depend on the order of its planes.
    let (e2, _) = ours(p, b, a, c, e);
    let (e3, _) = ours(p, c, b, a, e);
    assert_eq!((e2, e3), (exact, exact));
    exact
}

#[test]
fn random_configurations_agree() {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(17);
    let mut r3 = |s: f64| {
        [
            rng.random::<f64>() * s,
            rng.random::<f64>() * s,
            rng.random::<f64>() * s,
        ]
    };
    for _ in 0..5000 {
        let scale = [1e-3, 1.0, 1e3][(r3(3.0)[0] as usize).min(2)];
        check(r3(scale), r3(scale), r3(scale), r3(scale), r3(scale));
    }
}

#[test]
fn near_cospherical_ulp_sweep_agrees() {
    // The cube corner (1,1,1) is the vertex of p = 0 and a,b,c on the axes; e on a grid of
    // ulps around the cospherical point (2,2,0)... the sphere through p,a,b,c centred at (1,1,1)
    // has radius √3, and e = (2, 2, 0)+δ lies on it for δ = 0.
    let p = [0.0, 0.0, 0.0];
    let (a, b, c) = ([2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]);
    let mut counts = [0usize; 3];
    for i in -16i32..=16 {
        for j in -16i32..=16 {
            let e = [
                2.0 + i as f64 * 2.0 * f64::EPSILON,
                2.0 + j as f64 * 2.0 * f64::EPSILON,
                0.0,
            ];
            let s = check(p, a, b, c, e);
            counts[(s + 1) as usize] += 1;
        }
    }
    assert!(counts.iter().all(|&n| n > 0), "{counts:?}");
}

#[test]
fn exact_degeneracies_are_zero() {
    // Cubic lattice: 8 cospherical seeds around (0.5,0.5,0.5).
    let p = [0.0, 0.0, 0.0];
    let s = check(
        p,
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
    );
    assert_eq!(s, 0);
    let s = check(
        p,
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 1.0, 0.0],
    );
    assert_eq!(s, 0);
    // Inexact decimal coordinates that are nevertheless exactly cospherical in binary:
    // translations by exactly representable offsets keep the tie.
    let t = 0.375;
    let sh = |q: [f64; 3]| [q[0] + t, q[1] + t, q[2] + t];
    let s = check(
        sh(p),
        sh([1.0, 0.0, 0.0]),
        sh([0.0, 1.0, 0.0]),
        sh([0.0, 0.0, 1.0]),
        sh([1.0, 1.0, 1.0]),
    );
    assert_eq!(s, 0);
}

#[test]
fn naive_determinant_errs_where_we_do_not() {
    // The naive f64 sign of the circumsphere test is wrong on a sizeable share of a sweep near
    // degeneracy; the exact predicate never is (checked against two exact oracles above).
    let p = [0.5, 0.5, 0.5];
    let (a, b, c) = ([1.5, 0.5, 0.5], [0.5, 1.5, 0.5], [0.5, 0.5, 1.5]);
    let mut naive_wrong = 0;
    let mut n = 0;
    for i in -20i32..=20 {
        for j in -20i32..=20 {
            let e = [
                1.5 + i as f64 * f64::EPSILON,
                1.5 + j as f64 * f64::EPSILON,
                1.5,
            ];
            let exact = check(p, a, b, c, e);
            // naive: |v - e|^2 - |v - p|^2 with v = (1,1,1) computed in f64 from the planes.
            let v = [1.0, 1.0, 1.0];
            let d =
                |x: [f64; 3]| (v[0] - x[0]).powi(2) + (v[1] - x[1]).powi(2) + (v[2] - x[2]).powi(2);
            let naive = d(p) - d(e);
            let ns = if naive > 0.0 {
                1
            } else if naive < 0.0 {
                -1
            } else {
                0
            };
            naive_wrong += (ns != exact) as usize;
            n += 1;
        }
    }
    // Measured: the naive sign is wrong on 40 of 1681 points of this sweep (2.4%).
    assert!(
        naive_wrong >= n / 100,
        "naive wrong on {naive_wrong} of {n}"
    );
}
