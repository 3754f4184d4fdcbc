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

/// Checks `vertex_position`'s certificates exactly: with `v' = H'/w'` the exact vertex,
/// `|pos − v'|² ≤ err²` and `|v'|² ≤ r2`, both decided in expansion arithmetic as
/// `Σ (pos_k w' − H'_k)² ≤ (err w')²` and `Σ H'_k² ≤ r2 w'²`. Returns false when the function
/// declined (`None`: the caller then uses the exact form).
fn position_certified(p: [f64; 3], srcs: [PlaneSrc; 3]) -> bool {
    use vorocosm::geom::predicates::{exact_vertex, vertex_position};
    use vorocosm::geom::Expansion;
    let per = [1.0; 3];
    let f: Vec<FPlane> = srcs.iter().map(|s| FPlane::new(s, &p, &per)).collect();
    let x: Vec<XPlane> = srcs.iter().map(|s| XPlane::new(s, &p, &per)).collect();
    let Some((pos, err, r2)) = vertex_position(&f[0], &f[1], &f[2]) else {
        return false;
    };
    let h = exact_vertex(&x[0], &x[1], &x[2]);
    let w = &h[3];
    let mut dev = Expansion::zero();
    let mut norm = Expansion::zero();
    for k in 0..3 {
        let a = w.scale(pos[k]).sub(&h[k]);
        dev = dev.add(&a.mul(&a));
        norm = norm.add(&h[k].mul(&h[k]));
    }
    let ew = w.scale(err);
    let w2 = w.mul(w);
    assert!(
        ew.mul(&ew).sub(&dev).sign() >= 0,
        "position error bound violated: p {p:?} planes {srcs:?} pos {pos:?} err {err:e}"
    );
    assert!(
        w2.scale(r2).sub(&norm).sign() >= 0,
        "squared-radius bound violated: p {p:?} planes {srcs:?} r2 {r2:e}"
    );
    true
}

#[test]
fn vertex_position_bounds_are_certified() {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(41);
    let mut certified = 0;
    let mut declined = 0;
    for i in 0..20_000 {
        let scale = [1e-3, 1.0, 1e3][i % 3];
        let off = [0.0, 1e2, -7e4][i % 3];
        let pt = |rng: &mut rand_pcg::Pcg64| -> [f64; 3] {
            std::array::from_fn(|_| off + scale * rng.random_range(-1.0..1.0))
        };
        let p = pt(&mut rng);
        let a = pt(&mut rng);
        let b = pt(&mut rng);
        let c = if i % 4 == 0 {
            // Nearly coplanar with p, a, b: an ill-conditioned vertex.
            let t: f64 = rng.random_range(-2.0..2.0);
            let e = scale * 1e-9 * rng.random_range(-1.0..1.0);
            std::array::from_fn(|k| p[k] + t * (a[k] - p[k]) + (1.0 - t) * (b[k] - p[k]) + e)
        } else {
            pt(&mut rng)
        };
        let srcs = if i % 5 == 0 {
            // One wall among the planes, at an inexact position.
            let w = p[2] + scale * 0.3;
            [
                bis(a),
                bis(b),
                PlaneSrc::Wall {
                    axis: 2,
                    upper: true,
                    w,
                },
            ]
        } else {
            [bis(a), bis(b), bis(c)]
        };
        if position_certified(p, srcs) {
            certified += 1;
        } else {
            declined += 1;
        }
    }
    // The ill-conditioned quarter must still mostly be certified (declining is for |H_w| at
    // the level of its own error bound only).
    assert!(
        certified > 19_000,
        "certified {certified}, declined {declined}"
    );
}

#[test]
fn unshifted_bisector_shortcut_matches_the_general_plane() {
    // `FPlane::bisector_unshifted` (from the gatherer's offset and squared norm) must give the
    // same plane as `FPlane::new`, and a `rho` that bounds the general one.
    let mut rng = rand_pcg::Pcg64::seed_from_u64(43);
    for i in 0..20_000 {
        let scale = [1e-3, 1.0, 1e3, 1e-9][i % 4];
        let off = [0.0, 1e2, -7e4, 3.0][i % 4];
        let pt = |rng: &mut rand_pcg::Pcg64| -> [f64; 3] {
            std::array::from_fn(|_| off + scale * rng.random_range(-1.0..1.0))
        };
        let (p, q) = (pt(&mut rng), pt(&mut rng));
        let r: [f64; 3] = std::array::from_fn(|k| q[k] - p[k]);
        let s = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        let fast = FPlane::bisector_unshifted(&r, s);
        let full = FPlane::new(&bis(q), &p, &[0.0; 3]);
        assert_eq!(
            (fast.n, fast.d, fast.mn, fast.en, fast.md, fast.ed),
            (full.n, full.d, full.mn, full.en, full.md, full.ed)
        );
        assert!(fast.rho >= full.rho, "{} < {}", fast.rho, full.rho);
        assert!(fast.rho <= 4.0 * full.rho.max(f64::EPSILON), "{}", fast.rho);
    }
    // The worst directions of the bound: n ∝ (1, a, a) near a = (√3 − 1)/2, every sign and
    // axis order, at several scales.
    for i in 0..4000 {
        let a = 0.366_025_403_784_438_6 + (i as f64 - 2000.0) * 1e-5;
        let scale = [1e-7, 1.0, 3.7e5][i % 3];
        let mut n = [
            scale,
            a * scale,
            a * scale * (1.0 + 1e-3 * ((i % 7) as f64 - 3.0)),
        ];
        n.rotate_left(i % 3);
        for (k, x) in n.iter_mut().enumerate() {
            if (i >> k) & 1 == 1 {
                *x = -*x;
            }
        }
        let p = [0.25, -1.5, 2.0];
        let q: [f64; 3] = std::array::from_fn(|k| p[k] + n[k]);
        let r: [f64; 3] = std::array::from_fn(|k| q[k] - p[k]);
        let s = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        let fast = FPlane::bisector_unshifted(&r, s);
        let full = FPlane::new(&bis(q), &p, &[0.0; 3]);
        assert!(fast.rho >= full.rho, "{} < {} at {n:?}", fast.rho, full.rho);
    }
}
