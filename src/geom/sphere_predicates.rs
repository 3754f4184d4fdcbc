//! Exact predicates of sphere sections: the companion of [`super::predicates`] for the signs a
//! sphere section decides (is a cell vertex inside the sphere, does a cell edge cross it twice,
//! does a face plane meet it, is the foot of its centre inside a face).
//!
//! # Model
//! Every quantity is written in coordinates **centred on the sphere's centre** `c` and scaled by
//! a power of two `σ` (exact; it keeps the polynomials of degree up to 8 far from overflow and
//! underflow whatever the coordinate scale): a face plane `n·y ≤ d` ([`CPlane`]), a vertex in
//! homogeneous form `(H_x, H_y, H_z, H_w)`, the sphere by its squared radius `ρ = (σR)²`
//! ([`XBall`]). All are exact [`Expansion`]s of the input numbers (seed coordinates, periods,
//! walls, the sphere's centre and radius in the tessellation's frame).
//!
//! # Symbolic perturbation
//! The sphere is shrunk by an infinitesimal amount: `R² → R² − ε`. So a vertex exactly on the
//! sphere is **outside**, and an edge or a face plane exactly tangent to it does **not** meet
//! it; every other contact is a transversal crossing. The perturbation is a property of the
//! sphere alone, so every cell sharing a vertex, an edge or a face gets the same answer, and the
//! regions of all cells tile the sphere.
//!
//! # Evaluation
//! Each predicate has an `f64` filter with a certified error bound ([`vertex_inside_filtered`],
//! [`segment_meets_filtered`], [`plane_meets_filtered`] and [`centre_inside_filtered`] with
//! [`bisector_distance`]) fed from constructed positions with a bound on their error, and
//! an exact evaluation ([`vertex_inside`], [`edge_meets`], [`plane_meets`], [`foot_inside`],
//! [`centre_inside`]).

use super::expansion::Expansion;
use super::predicates::{exact_vertex, XPlane, U};
use super::Vec3;

/// The sphere in centred, scaled coordinates: its squared radius `(σR)²`.
#[derive(Clone, Debug)]
pub struct XBall {
    r2: Expansion,
    sigma: f64,
}

impl XBall {
    /// The sphere of radius `r`, scaled by `sigma` (a power of two).
    pub fn new(r: f64, sigma: f64) -> XBall {
        let rs = r * sigma;
        XBall {
            r2: Expansion::product2(rs, rs),
            sigma,
        }
    }

    /// The power of two `σ` of the scaled coordinates.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }
}

/// A half-space `n·y ≤ d` in centred, scaled coordinates.
#[derive(Clone, Debug)]
pub struct CPlane {
    /// Normal.
    pub n: [Expansion; 3],
    /// Offset.
    pub d: Expansion,
}

impl CPlane {
    /// The half-space `n·x ≤ d` of `x` relative to a point `o` (an [`XPlane`] of a cell whose
    /// seed image is `o`), centred on `c` with `c_rel = c − o` (exact) and scaled by
    /// `ball.sigma()`: `n·y ≤ d − n·c_rel` for `y = x − c_rel`.
    pub fn new(x: &XPlane, c_rel: &[Expansion; 3], ball: &XBall) -> CPlane {
        let s = ball.sigma;
        let nc = x.n[0]
            .mul(&c_rel[0])
            .add(&x.n[1].mul(&c_rel[1]))
            .add(&x.n[2].mul(&c_rel[2]));
        CPlane {
            n: std::array::from_fn(|k| x.n[k].scale(s)),
            d: x.d.sub(&nc).scale(s * s),
        }
    }
}

fn dot3(a: &[Expansion; 3], b: &[Expansion; 3]) -> Expansion {
    a[0].mul(&b[0]).add(&a[1].mul(&b[1])).add(&a[2].mul(&b[2]))
}

fn cross3(a: &[Expansion; 3], b: &[Expansion; 3]) -> [Expansion; 3] {
    [
        a[1].mul(&b[2]).sub(&a[2].mul(&b[1])),
        a[2].mul(&b[0]).sub(&a[0].mul(&b[2])),
        a[0].mul(&b[1]).sub(&a[1].mul(&b[0])),
    ]
}

/// The exact homogeneous vertex of three planes given in the frame of a seed whose exact
/// position relative to the sphere's centre is `o_rel = origin − c`, in centred, scaled
/// coordinates: `(H_xyz + σ·o_rel·H_w, H_w)` for the scaled planes `(σn, σ²d)`.
pub fn centred_vertex(
    planes: [&XPlane; 3],
    o_rel: &[Expansion; 3],
    ball: &XBall,
) -> [Expansion; 4] {
    let s = ball.sigma;
    let sc = |p: &XPlane| XPlane {
        n: std::array::from_fn(|k| p.n[k].scale(s)),
        d: p.d.scale(s * s),
    };
    let (a, b, c) = (sc(planes[0]), sc(planes[1]), sc(planes[2]));
    let h = exact_vertex(&a, &b, &c);
    let w = h[3].clone();
    [
        h[0].add(&o_rel[0].scale(s).mul(&w)),
        h[1].add(&o_rel[1].scale(s).mul(&w)),
        h[2].add(&o_rel[2].scale(s).mul(&w)),
        w,
    ]
}

/// Exact: is the vertex `h` (centred, scaled, homogeneous) strictly inside the sphere
/// (`|y|² < R²`; on the sphere counts as outside)?
pub fn vertex_inside(h: &[Expansion; 4], ball: &XBall) -> bool {
    let hh = h[0].mul(&h[0]).add(&h[1].mul(&h[1])).add(&h[2].mul(&h[2]));
    hh.sub(&ball.r2.mul(&h[3].mul(&h[3]))).sign() < 0
}

/// Exact: does the plane of `f` cut the sphere in a circle of positive radius
/// (`d² < R²|n|²`; a tangent plane does not)?
pub fn plane_meets(f: &CPlane, ball: &XBall) -> bool {
    let nn = dot3(&f.n, &f.n);
    f.d.mul(&f.d).sub(&ball.r2.mul(&nn)).sign() < 0
}

/// Exact: is the centre strictly inside the half-space of `f` (`d > 0`)?
pub fn centre_inside(f: &CPlane) -> bool {
    f.d.sign() > 0
}

/// Exact: is the foot of the centre on the plane of `f` strictly inside the half-space of `g`
/// (`d_f (n_g·n_f) < d_g |n_f|²`)? With `g` ranging over the faces adjacent to face `f`, this
/// decides whether the centre of the circle of `f` lies inside the face polygon.
pub fn foot_inside(f: &CPlane, g: &CPlane) -> bool {
    let ff = dot3(&f.n, &f.n);
    let gf = dot3(&g.n, &f.n);
    f.d.mul(&gf).sub(&g.d.mul(&ff)).sign() < 0
}

/// Exact: does the edge from vertex `a` to vertex `b` (both outside the sphere), on the line
/// where the planes of `f` and `g` meet, cross the sphere (twice)? True when the foot of the
/// centre on the line lies strictly between `a` and `b` and the line's squared distance from the
/// centre is below `R²` (a tangent edge does not cross).
///
/// With `u = n_f × n_g`, the foot has `y·u = 0`, so it lies between the end points exactly when
/// `a·u` and `b·u` have strictly opposite signs (degree 6); the squared distance is
/// `(d_f² G_gg − 2 d_f d_g G_fg + d_g² G_ff) / det G` with `G` the Gram matrix of the normals
/// (degree 6 after clearing `det G > 0`).
pub fn edge_meets(
    f: &CPlane,
    g: &CPlane,
    a: &[Expansion; 4],
    b: &[Expansion; 4],
    ball: &XBall,
) -> bool {
    let u = cross3(&f.n, &g.n);
    let side = |h: &[Expansion; 4]| {
        let xyz = [h[0].clone(), h[1].clone(), h[2].clone()];
        dot3(&xyz, &u).sign() * h[3].sign()
    };
    if side(a) * side(b) >= 0 {
        return false;
    }
    let gff = dot3(&f.n, &f.n);
    let ggg = dot3(&g.n, &g.n);
    let gfg = dot3(&f.n, &g.n);
    let det = gff.mul(&ggg).sub(&gfg.mul(&gfg));
    let q =
        f.d.mul(&f.d)
            .mul(&ggg)
            .sub(&f.d.mul(&g.d).mul(&gfg).scale(2.0))
            .add(&g.d.mul(&g.d).mul(&gff));
    q.sub(&ball.r2.mul(&det)).sign() < 0
}

/// Certified filter of [`vertex_inside`] from an `f64` position: `x` is within `err` (per
/// coordinate) of the exact vertex, and the exact sphere is within `err_c` (per coordinate) of
/// centre `c` and within `err_r` of radius `r`. `Some(inside)` when certain.
pub fn vertex_inside_filtered(
    x: &Vec3,
    c: &Vec3,
    r: f64,
    err: f64,
    err_c: f64,
    err_r: f64,
) -> Option<bool> {
    let y = [x[0] - c[0], x[1] - c[1], x[2] - c[2]];
    let d2 = y[0] * y[0] + y[1] * y[1] + y[2] * y[2];
    let f = d2 - r * r;
    // |y| changes by at most e = √3(err + err_c) (plus the rounding of y), R by err_r:
    // |Δ(|y|² − R²)| ≤ 2|y|e + e² + 2R err_r + err_r², plus the rounding of the evaluation.
    let e = 1.75 * (err + err_c)
        + 2.0 * U * (x[0].abs() + c[0].abs() + x[1].abs() + c[1].abs() + x[2].abs() + c[2].abs());
    let yn = d2.sqrt();
    let bound =
        2.0 * (2.0 * yn * e + e * e + 2.0 * r * err_r + err_r * err_r + 8.0 * U * (d2 + r * r));
    if f > bound {
        Some(false)
    } else if f < -bound {
        Some(true)
    } else {
        None
    }
}

/// Certified filter of [`edge_meets`] for an edge whose end points are (exactly) outside the
/// sphere: the distance from `c` to the segment `[a, b]` changes by at most the end points'
/// error (it is 1-Lipschitz in them). `Some(crosses)` when certain.
pub fn segment_meets_filtered(
    a: &Vec3,
    b: &Vec3,
    c: &Vec3,
    r: f64,
    err: f64,
    err_c: f64,
    err_r: f64,
) -> Option<bool> {
    let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let ac = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let l2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    let t = if l2 > 0.0 {
        ((ac[0] * ab[0] + ac[1] * ab[1] + ac[2] * ab[2]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let p = [a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]];
    let q = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
    let dist = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
    let mag = a
        .iter()
        .chain(b.iter())
        .chain(c.iter())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let e = 2.0 * (1.75 * (err + err_c) + err_r + 32.0 * U * (mag + dist + r));
    if dist > r + e {
        Some(false)
    } else if dist < r - e {
        Some(true)
    } else {
        None
    }
}

/// The signed distance `δ = |n|/2 − n·w/|n|` from the centre to a bisector plane `n·x ≤ |n|²/2`
/// (`n` the neighbour's offset from the cell's seed, `w = c − seed`), positive on the cell's
/// side, with a certified bound on its error when every component of `n` is within `e_n` and of
/// `w` within `e_w` of the exact values; `None` when `n` is too uncertain for a bound.
pub fn bisector_distance(n: &Vec3, w: &Vec3, e_n: f64, e_w: f64) -> Option<(f64, f64)> {
    let ln = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    let lw = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    let dn = 1.75 * e_n;
    if !(ln > 0.0 && dn <= 0.01 * ln) {
        return None;
    }
    let delta = 0.5 * ln - (n[0] * w[0] + n[1] * w[1] + n[2] * w[2]) / ln;
    // |∂δ/∂n| ≤ 1/2 + 2|w|/|n|, |∂δ/∂w| = 1; the second-order terms are covered by the factor
    // 1.1 (|Δn| ≤ |n|/100); the evaluation's rounding by 8u(|n| + |w|).
    let bound = 2.0 * (1.1 * ((0.5 + 2.0 * lw / ln) * dn + 1.75 * e_w) + 8.0 * U * (ln + lw));
    Some((delta, bound))
}

/// Filter of [`plane_meets`] from a distance `delta` known to within `bound` and a radius known
/// to within `err_r`.
pub fn plane_meets_filtered(delta: f64, bound: f64, r: f64, err_r: f64) -> Option<bool> {
    let a = delta.abs();
    if a - bound > r + err_r {
        Some(false)
    } else if a + bound < r - err_r {
        Some(true)
    } else {
        None
    }
}

/// Filter of [`centre_inside`] from a distance known to within `bound`.
pub fn centre_inside_filtered(delta: f64, bound: f64) -> Option<bool> {
    if delta > bound {
        Some(true)
    } else if delta < -bound {
        Some(false)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::predicates::PlaneSrc;

    fn xp(src: PlaneSrc, p: &Vec3) -> XPlane {
        XPlane::new(&src, p, &[1.0; 3])
    }

    fn rel(c: &Vec3, o: &Vec3) -> [Expansion; 3] {
        std::array::from_fn(|k| Expansion::diff2(c[k], o[k]))
    }

    /// The box cell `[−3, 3] × [−4, 4] × [−12, 12]` of the seed at the origin (neighbours at
    /// ±6, ±8, ±24): vertices at distance 13, the edges along z at distance 5, the faces
    /// x = ±3 at distance 3. At exactly those radii the perturbed sphere (R² − ε) has the
    /// vertices outside, does not cross the edges and does not meet the faces; one ulp larger it
    /// does.
    #[test]
    fn box_cell_signs_at_exact_degeneracies() {
        let p = [0.0; 3];
        let bis = |q: Vec3| xp(PlaneSrc::Bisector { q, shift: [0; 3] }, &p);
        let (fx, fy, fz, fnz) = (
            bis([6.0, 0.0, 0.0]),
            bis([0.0, 8.0, 0.0]),
            bis([0.0, 0.0, 24.0]),
            bis([0.0, 0.0, -24.0]),
        );
        let up = |r: f64| r.next_up();
        for c in [[0.0; 3], [0.0, 0.0, 0.5]] {
            // The centre moved along z changes no distance to a z-edge or an x-face.
            for (r, v_in, e_cross, f_meet) in [
                // Moved along z, the centre has the vertex (3, 4, 12) inside at R = 13.
                (13.0, c[2] != 0.0, true, true),
                (up(13.0), true, true, true),
                (5.0, false, false, true),
                (up(5.0), false, true, true),
                (3.0, false, false, false),
                (up(3.0), false, false, true),
            ] {
                let ball = XBall::new(r, 0.125);
                let o = rel(&p, &c);
                let v = centred_vertex([&fx, &fy, &fz], &o, &ball);
                let a = centred_vertex([&fx, &fy, &fnz], &o, &ball);
                assert_eq!(vertex_inside(&v, &ball), v_in, "c {c:?} r = {r}");
                let cf = |x: &XPlane| CPlane::new(x, &rel(&c, &p), &ball);
                let (cx, cy, cz) = (cf(&fx), cf(&fy), cf(&fz));
                assert_eq!(plane_meets(&cx, &ball), f_meet, "c {c:?} r = {r}");
                assert!(centre_inside(&cx) && centre_inside(&cz));
                assert!(foot_inside(&cx, &cy) && foot_inside(&cx, &cz) && foot_inside(&cz, &cx));
                if !vertex_inside(&a, &ball) && !vertex_inside(&v, &ball) {
                    assert_eq!(
                        edge_meets(&cx, &cy, &a, &v, &ball),
                        e_cross,
                        "c {c:?} r = {r}"
                    );
                    assert_eq!(edge_meets(&cy, &cx, &v, &a, &ball), e_cross);
                }
            }
        }
        // A foot outside a face: the centre beyond the face x = 3 in y.
        let ball = XBall::new(5.0, 1.0);
        let c = [0.0, 9.0, 0.0];
        let cf = |x: &XPlane| CPlane::new(x, &rel(&c, &p), &ball);
        assert!(!foot_inside(&cf(&fx), &cf(&fy)));
        assert!(!centre_inside(&cf(&fy)));
    }

    #[test]
    fn plane_filters_agree_with_the_exact_signs() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(8);
        let mut decided = 0;
        for _ in 0..5_000 {
            let p: Vec3 = std::array::from_fn(|_| rng.random::<f64>());
            let q: Vec3 = std::array::from_fn(|_| rng.random::<f64>());
            let c: Vec3 = std::array::from_fn(|_| rng.random::<f64>());
            let x = xp(PlaneSrc::Bisector { q, shift: [0; 3] }, &p);
            let n: Vec3 = std::array::from_fn(|k| q[k] - p[k]);
            let w: Vec3 = std::array::from_fn(|k| c[k] - p[k]);
            let e = 2.0 * U * 2.0;
            let (delta, bound) = bisector_distance(&n, &w, e, e).unwrap();
            for r in [
                delta.abs(),
                delta.abs() * (1.0 + 1e-14),
                0.5 * delta.abs(),
                0.3,
            ] {
                let ball = XBall::new(r, 1.0);
                let cp = CPlane::new(&x, &rel(&c, &p), &ball);
                if let Some(m) = plane_meets_filtered(delta, bound, r, 0.0) {
                    assert_eq!(m, plane_meets(&cp, &ball));
                    decided += 1;
                }
                if let Some(m) = centre_inside_filtered(delta, bound) {
                    assert_eq!(m, centre_inside(&cp));
                }
            }
        }
        assert!(decided > 9_000);
    }

    #[test]
    fn filters_never_contradict_the_exact_signs() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let mut decided = 0;
        for _ in 0..20_000 {
            let x: Vec3 = std::array::from_fn(|_| rng.random::<f64>());
            let c: Vec3 = std::array::from_fn(|_| rng.random::<f64>());
            let d = ((x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2) + (x[2] - c[2]).powi(2)).sqrt();
            // Radii at, just below and just above the distance.
            for r in [d, d * (1.0 + 1e-15), d * (1.0 - 1e-15), d * 0.9] {
                let exact = {
                    let y: [Expansion; 3] = std::array::from_fn(|k| Expansion::diff2(x[k], c[k]));
                    dot3(&y, &y).sub(&Expansion::product2(r, r)).sign() < 0
                };
                if let Some(s) = vertex_inside_filtered(&x, &c, r, 0.0, 0.0, 0.0) {
                    assert_eq!(s, exact);
                    decided += 1;
                }
            }
        }
        // Only the clear cases (r = 0.9 d) are certain; the ties within 1e-15 go exact.
        assert!(decided >= 20_000);
    }
}
