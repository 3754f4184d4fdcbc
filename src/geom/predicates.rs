//! The exact predicates: the **only** place where vorocosm decides a sign.
//!
//! # Model
//! A Voronoi cell is built in *cell-relative* coordinates: the cell's seed `p` is the origin.
//! Every bounding plane is written `n·x = d`, and a point is **clipped** (outside the cell) when
//! `n·x − d > 0`:
//! * the bisector with a neighbour `q` (possibly a periodic image `q + s∘L`): `n = q + s∘L − p`,
//!   `d = |n|²/2`;
//! * a wall `x_k ≥ w` (lower) or `x_k ≤ w` (upper): `n = ∓e_k`, `d = ∓(w − p_k)`.
//!
//! These coefficients are polynomials in the *input* numbers (seed coordinates, wall positions,
//! periods), so they are known exactly (as [`Expansion`]s) even though their `f64` roundings are
//! not. A cell vertex is the intersection of three planes `a, b, c`; it is stored in homogeneous
//! form `H = (H_x, H_y, H_z, H_w)`, the cofactors of the fourth row of the 4×4 matrix with rows
//! `(n, −d)`; `v = H_xyz / H_w` and `H_w = det(n_a, n_b, n_c)`. The question "is vertex (a,b,c)
//! beyond plane e?" is the sign of `n_e·H_xyz − d_e H_w` (vertices are kept with `H_w > 0` by the
//! clipping code's orientation invariant).
//!
//! # Evaluation
//! 1. **Filter** ([`side_filtered`]): the `f64` value with a certified bound on its error,
//!    propagated from per-plane and per-vertex error bounds ([`FPlane`], [`FVertex`]). When the
//!    value exceeds the bound the sign is returned; this is the common case (a few flops).
//! 2. **Exact** ([`side_exact`]): the same polynomial in expansion arithmetic on the exact plane
//!    coefficients ([`XPlane`]).
//! 3. **Symbolic perturbation** ([`side_exact_sos`]): when the exact value is zero, the tie is
//!    broken by perturbing every generator's power weight (seeds) or offset (walls) by
//!    `ε^{rank}` where the rank depends only on the global generator id ([`Gen::rank`]): seeds in
//!    id order, then walls. The perturbed configuration is a genuine power diagram inside a
//!    slightly moved box, so all cells see one consistent, non-degenerate geometry. The sign of
//!    the perturbed determinant is the sign of the first non-zero coefficient of the
//!    perturbation polynomial in rank order (the determinant is linear in the `d` column, so
//!    each coefficient is a 3×3 cofactor of normals).
//!
//! Floating-point contraction: Rust never fuses `a*b + c` into an FMA, so the filter's error
//! analysis (which assumes one rounding per operation) holds on every target; the tests include
//! ulp-grid sweeps that would expose a changed rounding.
//!
//! # Sign conventions of `robust` (a dev-dependency: the tests' independent oracle)
//! `robust::orient3d(a,b,c,d) > 0` when `d` lies *below* the plane of `a,b,c` (those three
//! counter-clockwise seen from above); `robust::insphere(a,b,c,d,e) > 0` when `e` is inside the
//! sphere and `orient3d(a,b,c,d) > 0`. The sign helpers over it live in `tests/oracles/mod.rs`
//! (shared by these unit tests, `tests/predicates.rs` and `benches/cells.rs`).

use super::expansion::{det3, two_diff, two_product, two_sum, Dd, Expansion};
use std::sync::atomic::{AtomicU64, Ordering};

/// Unit roundoff of binary64, 2^-53.
pub const U: f64 = f64::EPSILON / 2.0;

/// Inflation applied to every computed error bound, covering the rounding of the bound's own
/// evaluation (a sum of at most ~16 non-negative products).
const BOUND_INFLATION: f64 = 1.0 + 64.0 * U;

/// Bound on `rho` of every unshifted bisector (see [`FPlane::bisector_unshifted`]):
/// `max(c, ((1+√3)c + 3c²)/(1 − 3u) + γ₃)·inflation·(1 + 2u)` with `c = u(1+4u)`, about
/// `5.74u`, rounded up to `6u`.
pub const BISECTOR_RHO: f64 = 6.0 * U;

/// Relative accuracy of canonical vertex positions: every position the engine outputs
/// ([`canonical_vertex_position`]) is within `CANONICAL_POSITION_BOUND·|v|` of the exact vertex
/// `v` (in its frame). Certified filters on output positions (e.g. the plane sections' extent
/// tests) rely on this bound.
pub const CANONICAL_POSITION_BOUND: f64 = 1024.0 * U;

/// A bound on the error (per coordinate) of a stored output vertex position `x` (a periodic
/// image included) from the exact vertex, given `xm = max |x_k|`, `sm = max |seed_k|` of its
/// cell's seed and `lmax`, the largest period plus the largest absolute coordinate of the
/// domain's bounds: [`CANONICAL_POSITION_BOUND`] of the vertex's offset from its frame seed
/// (at most `2(xm + sm + 2·lmax)`), plus the rounding of the frame origin, of an exact lattice's
/// similarity and of the image shift (`8u(xm + lmax)`); four times that. What every certified
/// filter on output positions (plane and sphere sections) allows.
#[inline]
pub fn stored_position_error(xm: f64, sm: f64, lmax: f64) -> f64 {
    4.0 * (CANONICAL_POSITION_BOUND * 2.0 * (xm + sm + 2.0 * lmax) + 8.0 * U * (xm + lmax))
}

/// Certified filter of the side of an output vertex `x` against the plane `n·x = d`:
/// `Some(±1)` when `n·x − d` is certainly of that sign for the exact vertex, given
/// `pos_err` ([`stored_position_error`]); `None` when the exact predicate must decide.
#[inline]
pub fn stored_vertex_plane_side(x: &[f64; 3], pos_err: f64, n: &[f64; 3], d: f64) -> Option<i8> {
    let val = n[0] * x[0] + n[1] * x[1] + n[2] * x[2] - d;
    let l1 = n[0].abs() + n[1].abs() + n[2].abs();
    let xm = x[0].abs().max(x[1].abs()).max(x[2].abs());
    let bound = stored_plane_filter_bound(l1, pos_err, xm, d);
    certified_sign(val, bound)
}

/// The bound on the error of `fl(n·x − d)` for an output vertex `x` (`xm = max |x_k|`, or a
/// bound on it), from its position error `pos_err` ([`stored_position_error`]) and the rounding
/// of the evaluation, with `l1 = |n|₁`.
#[inline]
pub fn stored_plane_filter_bound(l1: f64, pos_err: f64, xm: f64, d: f64) -> f64 {
    l1 * pos_err + 8.0 * U * (l1 * xm + d.abs())
}

/// The slack of the clipping's bisector rejection pass (see `ClipCell::clip_bisector`): with
/// the plane's normal `r` (`l1 = |r|₁`, each component within `tol` of the exact offset),
/// `d2 = fl(|r|²)`, vertices within `rb` of the seed and within `e_max` of their exact
/// positions, `fl(r·pos)` is certainly below (above) the exact `n_e·v_e` comparison value
/// `d2/2` minus (plus) this slack only if the exact vertex is inside (beyond) the plane:
/// `|n_e·v_e − fl(r·pos)| ≤ √3·tol·rb + |r|₁·e_max + γ₃|r|₁·rb` and
/// `||n_e|²/2 − d2/2| ≤ |r|₁·tol + 1.5·tol² + 1.01u·d2`; the slack exceeds the sum term by
/// term (√3 ≤ 1.75) and is doubled to cover the rounding of its own evaluation.
#[inline(always)]
pub fn bisector_rejection_slack(tol: f64, rb: f64, l1: f64, e_max: f64, d2: f64) -> f64 {
    2.0 * (1.75 * tol * (rb + l1 + tol) + l1 * (e_max + 8.0 * U * rb) + 4.0 * U * d2)
}

/// Whether an exact vertex may lie in the closed ball of squared radius `vr2` around a point
/// `|gap|` away from a box, without square roots, for a whole cell's vertices: `g2` is
/// `fl(|gap|²)`, `t` the vertex's position error plus `1.75·slack`, `rmax` a bound on the
/// radius of every vertex ball (`√vr2 ≤ rmax`). The ball misses the box when
/// `|gap|(1 − 4u) − t > √vr2`, which follows from `|gap|²(1 − 4u)² > vr2 + t(2·rmax + t)`
/// (`≥ (√vr2 + t)²`); the factors cover the rounding of `g2` (its gaps and sum) and of the
/// right side. `false` certifies that the ball misses the box; it is `true` in a few more
/// cases than the square-root test itself (when `t` is not negligible beside `rmax`).
#[inline(always)]
pub fn vertex_ball_may_meet_box_sq(g2: f64, t: f64, rmax: f64, vr2: f64) -> bool {
    g2 * (1.0 - 16.0 * U) <= (vr2 + t * (2.0 * rmax + t)) * (1.0 + 8.0 * U)
}

/// The sign of a value computed as `val` within `bound` of the exact one: `Some(±1)` when
/// `|val| > bound` proves it, else `None` (an exact zero is never certified).
#[inline(always)]
pub fn certified_sign(val: f64, bound: f64) -> Option<SideSign> {
    if val > bound {
        Some(1)
    } else if val < -bound {
        Some(-1)
    } else {
        None
    }
}

/// `γ_k = k u / (1 − k u)`, the classic bound on k chained roundings; slightly enlarged.
#[inline]
const fn gamma(k: f64) -> f64 {
    k * U * (1.0 + 1e-6)
}

static FILTER_FAILURES: AtomicU64 = AtomicU64::new(0);
static SOS_DECISIONS: AtomicU64 = AtomicU64::new(0);
static UNRESOLVED: AtomicU64 = AtomicU64::new(0);

/// Counters of the exact path, for tests and benchmarks: (exact evaluations, ties broken by the
/// symbolic perturbation, ties the perturbation could not resolve).
///
/// The last must stay 0 for any input with at least two distinct seeds per period; tests assert
/// it.
pub fn exact_path_counters() -> (u64, u64, u64) {
    (
        FILTER_FAILURES.load(Ordering::Relaxed),
        SOS_DECISIONS.load(Ordering::Relaxed),
        UNRESOLVED.load(Ordering::Relaxed),
    )
}

/// A generator of a cell plane: a seed (or a periodic image of one), or a box wall.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Gen {
    /// Seed `id` translated by `shift` periods (`shift = [0,0,0]` outside periodic domains).
    Seed {
        /// Global seed id.
        id: u32,
        /// Image shift in periods, relative to the cell's own seed.
        shift: [i32; 3],
    },
    /// Wall `k` in 0..6: x0, x1, y0, y1, z0, z1.
    Wall(u8),
}

impl Gen {
    /// Rank in the global symbolic-perturbation order (smaller rank = larger perturbation):
    /// seeds by id, then walls.
    #[inline]
    pub fn rank(&self) -> u64 {
        match *self {
            Gen::Seed { id, .. } => id as u64,
            Gen::Wall(k) => (1u64 << 40) + k as u64,
        }
    }
}

/// How a plane's exact coefficients are derived from input numbers (cell-relative).
#[derive(Clone, Copy, Debug)]
pub enum PlaneSrc {
    /// Bisector of the cell's seed `p` and `q + shift∘period`.
    Bisector {
        /// The neighbour seed's input coordinates.
        q: [f64; 3],
        /// Image shift (periods).
        shift: [i32; 3],
    },
    /// Wall on `axis` at coordinate `w`; `upper` keeps `x ≤ w`, otherwise `x ≥ w`.
    Wall {
        /// Axis 0, 1, 2.
        axis: usize,
        /// Upper (`x ≤ w`) or lower (`x ≥ w`) wall.
        upper: bool,
        /// Wall coordinate.
        w: f64,
    },
}

/// A plane in `f64` with certified bounds on the errors of its coefficients.
///
/// `mn ≥ max_k |n_k|`, `en ≥ max_k |n_k − n_exact,k|`, `md ≥ |d|`, `ed ≥ |d − d_exact|`.
#[derive(Clone, Copy, Debug, Default)]
pub struct FPlane {
    /// Normal (not normalised).
    pub n: [f64; 3],
    /// Offset.
    pub d: f64,
    /// Bound on |n| components.
    pub mn: f64,
    /// Bound on the error of each n component.
    pub en: f64,
    /// |d|.
    pub md: f64,
    /// Bound on the error of d.
    pub ed: f64,
    /// Relative error bound of the row: `en ≤ rho·mn` and `ed ≤ rho·md`.
    pub rho: f64,
}

/// A bisector plane `n·x = |n|²/2` from its normal `n`, the bound `en` on the error of each
/// component and `s = fl(|n|²)`: `d = s/2` with its error bound, and `rho` (given, or computed
/// from the bounds).
#[inline(always)]
fn bisector_plane(n: [f64; 3], en: f64, s: f64, rho: Option<f64>) -> FPlane {
    let mn = n[0].abs().max(n[1].abs()).max(n[2].abs());
    let d = 0.5 * s;
    let l1 = n[0].abs() + n[1].abs() + n[2].abs();
    let ed = (0.5 * en * (2.0 * l1 + 3.0 * en) + gamma(3.0) * d) * BOUND_INFLATION;
    FPlane {
        n,
        d,
        mn,
        en,
        md: d.abs(),
        ed,
        rho: rho.unwrap_or_else(|| ratio(en, mn).max(ratio(ed, d.abs()))),
    }
}

/// `max(e/m)` with `0/0 = 0`.
#[inline]
fn ratio(e: f64, m: f64) -> f64 {
    if e == 0.0 {
        0.0
    } else {
        e / m * (1.0 + 2.0 * U)
    }
}

impl FPlane {
    /// The `f64` plane of `src` for a cell with seed `p` in a domain with `period` (ignored for
    /// non-periodic shifts of zero).
    pub fn new(src: &PlaneSrc, p: &[f64; 3], period: &[f64; 3]) -> FPlane {
        match *src {
            PlaneSrc::Bisector { q, shift } => {
                let mut n = [0.0; 3];
                let mut en: f64 = 0.0;
                for k in 0..3 {
                    if shift[k] == 0 {
                        let x = q[k] - p[k];
                        n[k] = x;
                        en = en.max(U * (1.0 + 4.0 * U) * x.abs());
                    } else {
                        // q + s L - p with compensated sums: error u|n| + second order.
                        let (sl, sl_lo) = two_product(shift[k] as f64, period[k]);
                        let (t, t_lo) = two_sum(q[k], sl);
                        let (a, a_lo) = two_diff(t, p[k]);
                        let rest = (t_lo + sl_lo) + a_lo;
                        let x = a + rest;
                        n[k] = x;
                        let second = 3.0 * U * (t_lo.abs() + sl_lo.abs() + a_lo.abs());
                        en = en.max(U * (1.0 + 4.0 * U) * x.abs() + second * (1.0 + 4.0 * U));
                    }
                }
                let s = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
                bisector_plane(n, en, s, None)
            }
            PlaneSrc::Wall { axis, upper, w } => {
                let mut n = [0.0; 3];
                let x = w - p[axis];
                let (nk, d) = if upper { (1.0, x) } else { (-1.0, -x) };
                n[axis] = nk;
                let ed = U * (1.0 + 4.0 * U) * d.abs();
                FPlane {
                    n,
                    d,
                    mn: 1.0,
                    en: 0.0,
                    md: d.abs(),
                    ed,
                    rho: ratio(ed, d.abs()),
                }
            }
        }
    }

    /// [`FPlane::new`] of an unshifted bisector, given `r = fl(q − p)` (componentwise) and
    /// `s = fl(r₀² + r₁² + r₂²)` as the caller already computed them: the same `n`, `d`, `mn`,
    /// `en`, `md` and `ed`, and instead of the two divisions of `rho` a constant bound on it.
    ///
    /// With `c = u(1+4u)`: `en = c·mn`, so `en/mn = c`; and, as
    /// `ed = (c·mn·|n|₁ + 1.5c²mn² + γ₃d)·inflation` and `d ≥ |n|²(1 − 3u)/2`,
    /// `ed/|d| ≤ (2c·mn|n|₁/|n|² + 3c²)/(1 − 3u) + γ₃` (inflated), where `mn|n|₁/|n|² ≤ (1+√3)/2`
    /// (the maximum of `(1+a+b)/(1+a²+b²)` over `a, b ∈ [0, 1]`, at `a = b = (√3−1)/2`).
    /// [`BISECTOR_RHO`] exceeds both with the rounding of `ratio` and of its own evaluation.
    #[inline(always)]
    pub fn bisector_unshifted(r: &[f64; 3], s: f64) -> FPlane {
        let mn = r[0].abs().max(r[1].abs()).max(r[2].abs());
        bisector_plane(*r, U * (1.0 + 4.0 * U) * mn, s, Some(BISECTOR_RHO))
    }

    /// The bisector of the cell's seed and its own periodic image `shift∘period`, independent
    /// of the seed's position: `n = shift∘period` exactly (`shift` has entries in −1..=1),
    /// `d = |n|²/2` with one rounding per product and sum. Equal in exact arithmetic to
    /// [`FPlane::new`] of `PlaneSrc::Bisector { q: p, shift }`.
    pub fn self_image(shift: [i32; 3], period: &[f64; 3]) -> FPlane {
        let n: [f64; 3] = std::array::from_fn(|k| shift[k] as f64 * period[k]);
        let mn = n[0].abs().max(n[1].abs()).max(n[2].abs());
        let d = 0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        let ed = gamma(3.0) * d * BOUND_INFLATION;
        FPlane {
            n,
            d,
            mn,
            en: 0.0,
            md: d.abs(),
            ed,
            rho: ratio(ed, d.abs()),
        }
    }

    /// `n·x − d` in floating point (no guarantee on its sign).
    #[inline]
    pub fn eval(&self, x: &[f64; 3]) -> f64 {
        self.n[0] * x[0] + self.n[1] * x[1] + self.n[2] * x[2] - self.d
    }
}

/// A plane with exact coefficients (expansions), cell-relative.
#[derive(Clone, Debug)]
pub struct XPlane {
    /// Normal.
    pub n: [Expansion; 3],
    /// Offset.
    pub d: Expansion,
}

impl XPlane {
    /// Exact coefficients of `src` for a cell with seed `p`.
    pub fn new(src: &PlaneSrc, p: &[f64; 3], period: &[f64; 3]) -> XPlane {
        match *src {
            PlaneSrc::Bisector { q, shift } => {
                let n: [Expansion; 3] = std::array::from_fn(|k| {
                    let base = Expansion::diff2(q[k], p[k]);
                    if shift[k] == 0 {
                        base
                    } else {
                        base.add(&Expansion::product2(shift[k] as f64, period[k]))
                    }
                });
                let s = n[0].mul(&n[0]).add(&n[1].mul(&n[1])).add(&n[2].mul(&n[2]));
                XPlane { n, d: s.scale(0.5) }
            }
            PlaneSrc::Wall { axis, upper, w } => {
                let x = Expansion::diff2(w, p[axis]);
                let (nk, d) = if upper { (1.0, x) } else { (-1.0, x.neg()) };
                let n = std::array::from_fn(|k| {
                    if k == axis {
                        Expansion::from_f64(nk)
                    } else {
                        Expansion::zero()
                    }
                });
                XPlane { n, d }
            }
        }
    }
}

/// A vertex in homogeneous `f64` form with certified error bounds for the side filter.
#[derive(Clone, Copy, Debug, Default)]
pub struct FVertex {
    /// Homogeneous coordinates (H_x, H_y, H_z, H_w); `v = H_xyz / H_w`.
    pub h: [f64; 4],
    /// Filter coefficient multiplying a plane's `en`.
    pub a1: f64,
    /// Filter coefficient multiplying a plane's `mn`.
    pub bn: f64,
    /// Filter coefficient multiplying a plane's `ed`.
    pub a3: f64,
    /// Filter coefficient multiplying a plane's `md`.
    pub bd: f64,
    /// Bound on the error of each of H_x, H_y, H_z.
    pub e_hxyz: f64,
    /// Bound on the error of H_w.
    pub e_hw: f64,
}

impl FVertex {
    /// The homogeneous vertex of planes `a, b, c` (in that order; orientation is the caller's).
    pub fn new(a: &FPlane, b: &FPlane, c: &FPlane) -> FVertex {
        let (h, e_hxyz, e_hw) = homogeneous(a, b, c);
        let [hx, hy, hz, hw] = h;
        let hx1 = hx.abs() + hy.abs() + hz.abs();
        let g4 = gamma(4.0);
        FVertex {
            h,
            a1: hx1 + 3.0 * e_hxyz,
            bn: 3.0 * e_hxyz + g4 * hx1,
            a3: hw.abs() + e_hw,
            bd: e_hw + g4 * hw.abs(),
            e_hxyz,
            e_hw,
        }
    }

    /// The vertex position `H_xyz / H_w` (cell-relative).
    #[inline]
    pub fn position(&self) -> [f64; 3] {
        let w = self.h[3];
        [self.h[0] / w, self.h[1] / w, self.h[2] / w]
    }

    /// A certified bound on `|position() − exact position|` (Euclidean), or `None` when `H_w`
    /// is too uncertain for one (a nearly degenerate vertex).
    pub fn position_error(&self) -> Option<f64> {
        let w = self.h[3].abs();
        if w <= 2.0 * self.e_hw {
            return None;
        }
        let v = self.position();
        let vn = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        // |H/w - H'/w'| <= (|ΔH| + |v'| |Δw|) / (|w'| - |Δw|), plus rounding of the division.
        let err = (3f64.sqrt() * self.e_hxyz + vn * self.e_hw) / (w - self.e_hw);
        Some((err + 4.0 * U * vn) * BOUND_INFLATION)
    }
}

/// The homogeneous vertex `H` of planes `a, b, c` with certified bounds on the errors of
/// `H_x, H_y, H_z` and of `H_w`: `H_xyz = d_a (n_b×n_c) + d_b (n_c×n_a) + d_c (n_a×n_b)`,
/// `H_w = n_a·(n_b×n_c)` (the cofactors of the module docs, evaluated through three cross
/// products).
///
/// Every term of every cofactor is a product of one entry of each row, and each row's entries
/// carry relative errors ≤ ρ: the propagated error of a product is at most `Π(1+ρ) − 1` times its
/// magnitude, expanded without cancellation. Each term passes through at most five roundings
/// (product, difference, scaling, two sums), covered by `γ_6`. The sums of term magnitudes are
/// bounded by `6 mn_a mn_b mn_c` (for `H_w`) and `2 Σ md mn mn` (for each of `H_xyz`).
#[inline]
pub fn homogeneous(a: &FPlane, b: &FPlane, c: &FPlane) -> ([f64; 4], f64, f64) {
    let (na, nb, nc) = (&a.n, &b.n, &c.n);
    let cbc = [
        nb[1] * nc[2] - nb[2] * nc[1],
        nb[2] * nc[0] - nb[0] * nc[2],
        nb[0] * nc[1] - nb[1] * nc[0],
    ];
    let cca = [
        nc[1] * na[2] - nc[2] * na[1],
        nc[2] * na[0] - nc[0] * na[2],
        nc[0] * na[1] - nc[1] * na[0],
    ];
    let cab = [
        na[1] * nb[2] - na[2] * nb[1],
        na[2] * nb[0] - na[0] * nb[2],
        na[0] * nb[1] - na[1] * nb[0],
    ];
    let hw = na[0] * cbc[0] + na[1] * cbc[1] + na[2] * cbc[2];
    let (da, db, dc) = (a.d, b.d, c.d);
    let h = [
        da * cbc[0] + db * cca[0] + dc * cab[0],
        da * cbc[1] + db * cca[1] + dc * cab[1],
        da * cbc[2] + db * cca[2] + dc * cab[2],
        hw,
    ];
    let (ra, rb, rc) = (a.rho, b.rho, c.rho);
    let g = (ra + rb + rc) + (ra * rb + rb * rc + ra * rc) + ra * rb * rc + gamma(6.0);
    let mnn = a.mn * b.mn;
    let e_hw = 6.0 * mnn * c.mn * g * BOUND_INFLATION;
    let pxyz = 2.0 * (a.md * b.mn * c.mn + a.mn * (b.md * c.mn + b.mn * c.md));
    let e_hxyz = pxyz * g * BOUND_INFLATION;
    (h, e_hxyz, e_hw)
}

/// [`homogeneous`] with error bounds from the actual magnitudes of the cofactor terms instead of
/// `6·mn³` and `2Σ md·mn·mn`: the same `H`, bounds that are usually several times smaller
/// (used where a bound decides between a cheap and an expensive construction, not in the
/// clipping's hot loop).
///
/// Every cofactor is a signed sum of products of one entry per row (the permanent of the
/// absolute values sums their magnitudes). With `|n_k| ≤ A_k = |n_k| + en` and
/// `|d| ≤ D = md + ed` for the exact coefficients too, the data error of a sum is at most
/// `perm(A, D) − perm(|n|, |d|)` (each term's `Π(x + e) − Πx`, summed), and the rounding error of
/// its evaluation (five roundings per term) at most `γ₆·perm(|n|, |d|)`; the permanents
/// themselves are evaluated with at most five roundings each, covered by the factors `1 ± 8u`.
#[inline]
pub fn homogeneous_tight(a: &FPlane, b: &FPlane, c: &FPlane) -> ([f64; 4], f64, f64) {
    let (h, _, _) = homogeneous(a, b, c);
    let (e_hxyz, e_hw) = homogeneous_tight_bounds(a, b, c);
    (h, e_hxyz, e_hw)
}

/// The bounds `(e_hxyz, e_hw)` of [`homogeneous_tight`] without `H` (for callers that have it).
#[inline]
pub fn homogeneous_tight_bounds(a: &FPlane, b: &FPlane, c: &FPlane) -> (f64, f64) {
    let abs3 = |n: &[f64; 3], e: f64| [n[0].abs() + e, n[1].abs() + e, n[2].abs() + e];
    let acr = |x: &[f64; 3], y: &[f64; 3]| {
        [
            x[1] * y[2] + x[2] * y[1],
            x[2] * y[0] + x[0] * y[2],
            x[0] * y[1] + x[1] * y[0],
        ]
    };
    // (perm of the w column, max over k of perm of the k column) for entries |n| + e, |d| + e'.
    let perms = |ea: f64, eb: f64, ec: f64, da: f64, db: f64, dc: f64| {
        let (na, nb, nc) = (abs3(&a.n, ea), abs3(&b.n, eb), abs3(&c.n, ec));
        let (abc, aca, aab) = (acr(&nb, &nc), acr(&nc, &na), acr(&na, &nb));
        let pw = na[0] * abc[0] + na[1] * abc[1] + na[2] * abc[2];
        let px: [f64; 3] = std::array::from_fn(|k| da * abc[k] + db * aca[k] + dc * aab[k]);
        (pw, px)
    };
    let (pw0, px0) = perms(0.0, 0.0, 0.0, a.md, b.md, c.md);
    let (pw1, px1) = perms(a.en, b.en, c.en, a.md + a.ed, b.md + b.ed, c.md + c.ed);
    let (lo, hi) = (1.0 - 8.0 * U, 1.0 + 8.0 * U);
    let g6 = gamma(6.0) * hi;
    let e_hw = (pw1 * hi - pw0 * lo + g6 * pw0) * BOUND_INFLATION;
    let mut e_hxyz = 0.0f64;
    for k in 0..3 {
        e_hxyz = e_hxyz.max((px1[k] * hi - px0[k] * lo + g6 * px0[k]) * BOUND_INFLATION);
    }
    (e_hxyz, e_hw)
}

/// The position of the vertex of planes `a, b, c` with a certified bound on its error and a
/// certified upper bound on its exact squared distance from the origin: `Some((pos, err, r2))`,
/// or `None` when `H_w` is too uncertain (a nearly degenerate vertex: use the exact form).
///
/// Cheaper than [`FVertex::new`] + [`FVertex::position_error`]: one division, no square root
/// (`|v|` is bounded by its 1-norm, and `(|v| + e)² ≤ (1+10⁻⁶)|v|² + (1+10⁶)e²`).
#[inline(always)]
pub fn vertex_position(a: &FPlane, b: &FPlane, c: &FPlane) -> Option<([f64; 3], f64, f64)> {
    let (h, e_hxyz, e_hw) = homogeneous(a, b, c);
    let w = h[3];
    // (Written so that a NaN `w` also takes the exact route.)
    let decided = w.abs() > 2.0 * e_hw;
    if !decided {
        return None;
    }
    let inv = 1.0 / w;
    let v = [h[0] * inv, h[1] * inv, h[2] * inv];
    let vn1 = v[0].abs() + v[1].abs() + v[2].abs();
    // With v = H/w (computed H, w) and v' = H'/w' (exact): v − v' = ΔH/w + v'·Δw/w, so
    // |v − v'| ≤ (|ΔH| + (|v| + |v − v'|)|Δw|)/|w|, i.e. (as |Δw|/|w| < 1/2)
    // |v − v'| ≤ 2(|ΔH| + |v||Δw|)/|w|, with |ΔH|₂ ≤ √3·e_hxyz ≤ 1.75·e_hxyz and |v| ≤ vn1 (up
    // to the rounding covered by the factors). Rounding 1/w and the three products adds
    // ≤ (2u + u²)|v| per component, covered by 4u·vn1.
    let err = (2.0 * (1.75 * e_hxyz + vn1 * e_hw) * inv.abs() * (1.0 + 8.0 * U) + 4.0 * U * vn1)
        * (1.0 + 1e-9)
        * BOUND_INFLATION;
    let n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    let e2 = err * err;
    let r2 = if e2 * 1e12 <= n2 {
        // 2|v|e ≤ 10⁻⁶|v|² + 10⁶e² ≤ 2·10⁻⁶|v|²: no square root needed.
        (n2 * (1.0 + 1e-6) + e2 * (1.0 + 1e6)) * (1.0 + 8.0 * U)
    } else {
        let r = n2.sqrt() * (1.0 + 2.0 * U) + err;
        r * r * (1.0 + 8.0 * U)
    };
    Some((v, err, r2))
}

/// The canonical position of the vertex of planes `srcs` (in this order) in the frame of the
/// seed at `origin`, within [`CANONICAL_POSITION_BOUND`]`·|v|` of the exact vertex `v`: the `f64`
/// construction when its certified error is within that bound; otherwise the double-double
/// evaluation of the same formula from the planes' exact coefficients, when its error bound
/// (below) is; otherwise the exact homogeneous coordinates. A function of its arguments only, so
/// every cell that computes a vertex from the same key (same planes, same order, same frame)
/// gets the same bits.
///
/// The `f64` construction is [`homogeneous`] times `1/H_w`; unshifted bisectors are built as
/// [`FPlane::bisector_unshifted`] (the bits of [`FPlane::new`]).
///
/// Double-double bound: the planes' coefficients are within `32u²` (relative) of the exact ones
/// and each of the at most five chained operations of a cofactor term adds at most `7u²`, so the
/// `g` of [`homogeneous`] becomes at most `256u²`; since the `f64` bounds use `g ≥ γ₆ ≥ 6u`, the
/// double-double bounds are at most `43u` times the `f64` ones (`64u` is used), and the final roundings
/// (of `hi + lo` and the division) add `4u|v|`.
pub fn canonical_vertex_position(
    srcs: &[PlaneSrc; 3],
    origin: &[f64; 3],
    period: &[f64; 3],
) -> [f64; 3] {
    let f = [
        canonical_plane(&srcs[0], origin, period),
        canonical_plane(&srcs[1], origin, period),
        canonical_plane(&srcs[2], origin, period),
    ];
    let Ok(v) = canonical_vertex_position_with(
        &f,
        || Ok::<_, std::convert::Infallible>(*srcs),
        origin,
        period,
    );
    v
}

/// [`canonical_vertex_position`] from the planes `f[i] = canonical_plane(srcs[i], origin,
/// period)` (e.g. cached: a plane is shared by several vertices of a cell); `srcs` is asked for
/// only by the rare double-double and exact stages. The same bits as
/// [`canonical_vertex_position`] for the same sources.
///
/// # Errors
/// Only the error of `srcs`.
#[inline]
pub fn canonical_vertex_position_with<E>(
    f: &[FPlane; 3],
    srcs: impl FnOnce() -> std::result::Result<[PlaneSrc; 3], E>,
    origin: &[f64; 3],
    period: &[f64; 3],
) -> std::result::Result<[f64; 3], E> {
    // The quick bounds first, the tight ones only when those do not suffice (about one vertex
    // in six of a Poisson tessellation), then double-double, then exact.
    let (h, e_hxyz, e_hw) = homogeneous(&f[0], &f[1], &f[2]);
    let w = h[3];
    // (Written so that a NaN `w` also takes the exact route.)
    let decided = w.abs() > 2.0 * e_hw;
    if !decided {
        return Ok(exact_position(&srcs()?, origin, period));
    }
    let inv = 1.0 / w;
    let v = [h[0] * inv, h[1] * inv, h[2] * inv];
    let vn = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    // As `FVertex::position_error`, with 1/(|w| − e_hw) ≤ (1 + 2e_hw/|w|)/|w| (e_hw ≤ |w|/2) and
    // the roundings of 1/w, the products and the square root in the last two factors.
    let ia = inv.abs();
    let err_of = |e_hxyz: f64, e_hw: f64| {
        ((1.7321 * e_hxyz + vn * e_hw) * ia * (1.0 + 2.0 * e_hw * ia) * (1.0 + 8.0 * U)
            + 6.0 * U * vn)
            * BOUND_INFLATION
    };
    if err_of(e_hxyz, e_hw) <= CANONICAL_POSITION_BOUND * vn {
        return Ok(v);
    }
    let (e_hxyz, e_hw) = homogeneous_tight_bounds(&f[0], &f[1], &f[2]);
    let err = err_of(e_hxyz, e_hw);
    if err <= CANONICAL_POSITION_BOUND * vn {
        return Ok(v);
    }
    // Ill-conditioned (condition ≳ 10³): double-double, so volumes stay accurate for clustered
    // seeds. With `err ≤ |v|/2` the exact `|v_e| ≥ |v|/2`, and the bound `64u·err + 4u|v_dd|` is
    // below `70u|v_e|`.
    let srcs = srcs()?;
    if err <= 0.5 * vn {
        let x: [DdPlane; 3] = std::array::from_fn(|i| DdPlane::new(&srcs[i], origin, period));
        let h = dd_homogeneous(&x[0], &x[1], &x[2]);
        let w = h[3].to_f64();
        return Ok([h[0].to_f64() / w, h[1].to_f64() / w, h[2].to_f64() / w]);
    }
    Ok(exact_position(&srcs, origin, period))
}

/// The plane of `src` in the frame `origin` as canonical positions build it: [`FPlane::new`];
/// unshifted bisectors through [`FPlane::bisector_unshifted`] (the same bits of `n` and `d`,
/// without the divisions).
#[inline(always)]
pub fn canonical_plane(src: &PlaneSrc, origin: &[f64; 3], period: &[f64; 3]) -> FPlane {
    if let PlaneSrc::Bisector {
        q,
        shift: [0, 0, 0],
    } = *src
    {
        let r = [q[0] - origin[0], q[1] - origin[1], q[2] - origin[2]];
        FPlane::bisector_unshifted(&r, r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
    } else {
        FPlane::new(src, origin, period)
    }
}

/// The position from the exact homogeneous coordinates (nearly degenerate vertices).
#[cold]
#[inline(never)]
fn exact_position(srcs: &[PlaneSrc; 3], origin: &[f64; 3], period: &[f64; 3]) -> [f64; 3] {
    let x: [XPlane; 3] = std::array::from_fn(|i| XPlane::new(&srcs[i], origin, period));
    let h = exact_vertex(&x[0], &x[1], &x[2]);
    let w = h[3].estimate();
    [
        h[0].estimate() / w,
        h[1].estimate() / w,
        h[2].estimate() / w,
    ]
}

/// A plane in double-double: coefficients within `32u²` (relative) of the exact ones.
#[derive(Clone, Copy, Debug)]
pub struct DdPlane {
    n: [Dd; 3],
    d: Dd,
}

impl DdPlane {
    /// The plane of `src` for a cell with seed `p`.
    pub fn new(src: &PlaneSrc, p: &[f64; 3], period: &[f64; 3]) -> DdPlane {
        match *src {
            PlaneSrc::Bisector { q, shift } => {
                let n: [Dd; 3] = std::array::from_fn(|k| {
                    let base = Dd::pair(two_diff(q[k], p[k]));
                    if shift[k] == 0 {
                        base
                    } else {
                        base.add(Dd::pair(two_product(shift[k] as f64, period[k])))
                    }
                });
                let s = n[0].mul(n[0]).add(n[1].mul(n[1])).add(n[2].mul(n[2]));
                DdPlane { n, d: s.half() }
            }
            PlaneSrc::Wall { axis, upper, w } => {
                let x = Dd::pair(two_diff(w, p[axis]));
                let (nk, d) = if upper { (1.0, x) } else { (-1.0, x.neg()) };
                let n = std::array::from_fn(|k| Dd::from_f64(if k == axis { nk } else { 0.0 }));
                DdPlane { n, d }
            }
        }
    }
}

/// [`homogeneous`] in double-double (same formula, same order of operations).
fn dd_homogeneous(a: &DdPlane, b: &DdPlane, c: &DdPlane) -> [Dd; 4] {
    let (na, nb, nc) = (&a.n, &b.n, &c.n);
    let cr = |x: &[Dd; 3], y: &[Dd; 3]| -> [Dd; 3] {
        [
            x[1].mul(y[2]).sub(x[2].mul(y[1])),
            x[2].mul(y[0]).sub(x[0].mul(y[2])),
            x[0].mul(y[1]).sub(x[1].mul(y[0])),
        ]
    };
    let (cbc, cca, cab) = (cr(nb, nc), cr(nc, na), cr(na, nb));
    let hw = na[0]
        .mul(cbc[0])
        .add(na[1].mul(cbc[1]))
        .add(na[2].mul(cbc[2]));
    let h: [Dd; 3] =
        std::array::from_fn(|k| a.d.mul(cbc[k]).add(b.d.mul(cca[k])).add(c.d.mul(cab[k])));
    [h[0], h[1], h[2], hw]
}

/// Result of a side test: the sign of `n_e·v − d_e` (+1: clipped, −1: kept).
pub type SideSign = i8;

/// The filtered side test: `Some(sign)` when the `f64` evaluation is certified, else `None`.
#[inline]
pub fn side_filtered(v: &FVertex, e: &FPlane) -> Option<SideSign> {
    let val = e.n[0] * v.h[0] + e.n[1] * v.h[1] + e.n[2] * v.h[2] - e.d * v.h[3];
    let bound = (e.en * v.a1 + e.mn * v.bn + e.ed * v.a3 + e.md * v.bd) * BOUND_INFLATION;
    certified_sign(val, bound)
}

/// The second stage of the side test, between the `f64` filter and the exact evaluation: the
/// sign of `(n_e·H_xyz − d_e H_w)·sign(H_w)` for the vertex of planes `a, b, c` against plane
/// `e` (`srcs = [a, b, c, e]`, cell seed `p`), evaluated in double-double from the planes' exact
/// coefficients, when certified; `None` otherwise (then the exact evaluation decides; an exact
/// zero can never be certified here).
///
/// Bound: each term of the polynomial is a product of one coefficient of each of the four
/// planes; the double-double coefficients are within `32u²` (relative) of the exact ones, so a
/// term's data error is below `129u²` of its magnitude, and its evaluation passes through at most
/// eight double-word operations of relative error `≤ 7u²` (Joldes–Muller–Popescu), together
/// below `256u²·P` with `P` the sum of the terms' magnitudes (computed in `f64` from the leading
/// parts, inflated for their rounding). The same for `H_w`, whose sign is needed too. Used for
/// nearly degenerate inputs (near-cospherical seeds, tight clusters), where it replaces most exact
/// evaluations at a few percent of their cost.
pub fn side_dd(srcs: [&PlaneSrc; 4], p: &[f64; 3], period: &[f64; 3]) -> Option<SideSign> {
    let x: [DdPlane; 4] = std::array::from_fn(|i| DdPlane::new(srcs[i], p, period));
    side_dd_vertex(&DdVertex::new(&x[0], &x[1], &x[2]), &x[3])
}

/// A vertex in double-double for [`side_dd_vertex`]: its homogeneous coordinates and the
/// magnitude sums of their terms (cached by the clipping code per vertex).
#[derive(Clone, Copy, Debug)]
pub struct DdVertex {
    h: [Dd; 4],
    pw: f64,
    pxyz: [f64; 3],
}

impl DdVertex {
    /// The vertex of planes `a, b, c`.
    pub fn new(a: &DdPlane, b: &DdPlane, c: &DdPlane) -> DdVertex {
        let h = dd_homogeneous(a, b, c);
        let ab = |n: &[Dd; 3]| [n[0].hi.abs(), n[1].hi.abs(), n[2].hi.abs()];
        let (na, nb, nc) = (ab(&a.n), ab(&b.n), ab(&c.n));
        let (da, db, dc) = (a.d.hi.abs(), b.d.hi.abs(), c.d.hi.abs());
        let acr = |x: &[f64; 3], y: &[f64; 3]| {
            [
                x[1] * y[2] + x[2] * y[1],
                x[2] * y[0] + x[0] * y[2],
                x[0] * y[1] + x[1] * y[0],
            ]
        };
        let (abc, aca, aab) = (acr(&nb, &nc), acr(&nc, &na), acr(&na, &nb));
        let pw = na[0] * abc[0] + na[1] * abc[1] + na[2] * abc[2];
        let pxyz: [f64; 3] = std::array::from_fn(|k| da * abc[k] + db * aca[k] + dc * aab[k]);
        DdVertex { h, pw, pxyz }
    }
}

impl DdVertex {
    /// A certified `f64` position of the vertex from its double-double form: `Some((pos,
    /// err))` with `|pos − v| ≤ err` for the exact vertex `v` (Euclidean), or `None` when
    /// `H_w` is too uncertain. Far tighter than [`vertex_position`] for the vertices of nearly
    /// parallel planes (its error is a few `u|v|`), so that the clipping's cheap filters
    /// ([`point_side_filtered`], the rejection pass and the box test) can decide them.
    ///
    /// Bound: the double-double `H` is within `k·P` of the exact one (`k = 256u²` inflated, `P`
    /// the magnitude sums of the terms, as in [`side_dd_vertex`]); rounding `hi + lo` to `f64`
    /// adds `u|H|` (taken as `2u|fl(H)|`). With those bounds `e_hxyz` (each of `H_x, H_y, H_z`)
    /// and `e_hw`, the propagation is that of [`vertex_position`].
    pub fn position(&self) -> Option<([f64; 3], f64)> {
        let k = 256.0 * U * U * (1.0 + 64.0 * U);
        let h: [f64; 4] = std::array::from_fn(|i| self.h[i].to_f64());
        let w = h[3];
        let e_hw = (k * self.pw + 2.0 * U * w.abs()) * BOUND_INFLATION;
        let mut e_hxyz = 0.0f64;
        for (&p, &x) in self.pxyz.iter().zip(h.iter()) {
            e_hxyz = e_hxyz.max((k * p + 2.0 * U * x.abs()) * BOUND_INFLATION);
        }
        // (Written so that NaN is never certified.)
        let decided = w.abs() > 2.0 * e_hw;
        if !decided || !e_hxyz.is_finite() {
            return None;
        }
        let v = [h[0] / w, h[1] / w, h[2] / w];
        let vn1 = v[0].abs() + v[1].abs() + v[2].abs();
        // As in `vertex_position` (division instead of a reciprocal: `4u·vn1` covers both).
        let err = (2.0 * (1.75 * e_hxyz + vn1 * e_hw) / w.abs() * (1.0 + 8.0 * U) + 4.0 * U * vn1)
            * (1.0 + 1e-9)
            * BOUND_INFLATION;
        if !err.is_finite() {
            return None;
        }
        Some((v, err))
    }
}

/// The side of a vertex given by a position `x` within `err` (Euclidean) of the exact vertex,
/// against the `f64` plane `e` with its certified bounds: `Some(sign)` when certified, else
/// `None`. With `n_e = n + δn` (`|δn_k| ≤ en`), `d_e = d + δd` (`|δd| ≤ ed`) and
/// `v_e = x + δx` (`|δx| ≤ err`): `n_e·v_e − d_e − (n·x − d) = n·δx + δn·x + δn·δx − δd`,
/// at most `|n|₁·err + en(|x|₁ + 1.75·err) + ed`, and the evaluation of `n·x − d` rounds by at
/// most `γ₄(mn·|x|₁ + md) ≤ 5u(mn·|x|₁ + md)`.
#[inline]
pub fn point_side_filtered(x: &[f64; 3], err: f64, e: &FPlane) -> Option<SideSign> {
    let val = e.n[0] * x[0] + e.n[1] * x[1] + e.n[2] * x[2] - e.d;
    let l1 = e.n[0].abs() + e.n[1].abs() + e.n[2].abs();
    let x1 = x[0].abs() + x[1].abs() + x[2].abs();
    let bound = (l1 * err + e.en * (x1 + 1.75 * err) + e.ed + 5.0 * U * (e.mn * x1 + e.md))
        * BOUND_INFLATION;
    certified_sign(val, bound)
}

/// [`side_dd`] for a cached vertex and plane.
pub fn side_dd_vertex(v: &DdVertex, e: &DdPlane) -> Option<SideSign> {
    let h = &v.h;
    let val = e.n[0]
        .mul(h[0])
        .add(e.n[1].mul(h[1]))
        .add(e.n[2].mul(h[2]))
        .sub(e.d.mul(h[3]));
    let ne = [e.n[0].hi.abs(), e.n[1].hi.abs(), e.n[2].hi.abs()];
    let pv = ne[0] * v.pxyz[0] + ne[1] * v.pxyz[1] + ne[2] * v.pxyz[2] + e.d.hi.abs() * v.pw;
    let k = 256.0 * U * U * (1.0 + 64.0 * U);
    let (bw, bv) = (k * v.pw, k * pv);
    let (w, x) = (h[3].to_f64(), val.to_f64());
    // (Written so that NaN or an underflowing bound is never certified.)
    if !(w.abs() > 2.0 * bw && x.abs() > 2.0 * bv && bv > 1e-290) {
        return None;
    }
    let sg = |x: f64| if x > 0.0 { 1 } else { -1 };
    Some(sg(x) * sg(w))
}

/// Exact homogeneous vertex of three exact planes (cofactors; see module docs).
pub fn exact_vertex(a: &XPlane, b: &XPlane, c: &XPlane) -> [Expansion; 4] {
    let (na, nb, nc) = (&a.n, &b.n, &c.n);
    let hw = det3(
        [&na[0], &na[1], &na[2]],
        [&nb[0], &nb[1], &nb[2]],
        [&nc[0], &nc[1], &nc[2]],
    );
    let hx = det3(
        [&na[1], &na[2], &a.d],
        [&nb[1], &nb[2], &b.d],
        [&nc[1], &nc[2], &c.d],
    );
    let hy = det3(
        [&na[0], &na[2], &a.d],
        [&nb[0], &nb[2], &b.d],
        [&nc[0], &nc[2], &c.d],
    )
    .neg();
    let hz = det3(
        [&na[0], &na[1], &a.d],
        [&nb[0], &nb[1], &b.d],
        [&nc[0], &nc[1], &c.d],
    );
    [hx, hy, hz, hw]
}

/// Exact, unperturbed side of vertex `(a,b,c)` w.r.t. plane `e`: the sign of
/// `(n_e·H_xyz − d_e H_w)·sign(H_w)`, which is 0 when the vertex lies on the plane.
pub fn side_exact(a: &XPlane, b: &XPlane, c: &XPlane, e: &XPlane) -> SideSign {
    FILTER_FAILURES.fetch_add(1, Ordering::Relaxed);
    let h = exact_vertex(a, b, c);
    let val = e.n[0]
        .mul(&h[0])
        .add(&e.n[1].mul(&h[1]))
        .add(&e.n[2].mul(&h[2]))
        .sub(&e.d.mul(&h[3]));
    val.sign() * h[3].sign()
}

fn det_normals(a: &XPlane, b: &XPlane, c: &XPlane) -> Expansion {
    det3(
        [&a.n[0], &a.n[1], &a.n[2]],
        [&b.n[0], &b.n[1], &b.n[2]],
        [&c.n[0], &c.n[1], &c.n[2]],
    )
}

/// Exact side with the global symbolic perturbation: never 0.
///
/// `rows = [a, b, c, e]` are the vertex's planes and the query plane, `gens` their generators,
/// `own` the cell's seed id. Returns `(unperturbed sign, perturbed sign)`; the perturbed sign is
/// 0 in the one case the perturbation cannot resolve (see [`exact_path_counters`]): a tie among
/// planes that all come from periodic images of the cell's own seed or of one other seed, whose
/// power weights cancel. The caller must then refuse the cell.
pub fn side_exact_sos(rows: [&XPlane; 4], gens: [Gen; 4], own: u32) -> (SideSign, SideSign) {
    let s = side_exact(rows[0], rows[1], rows[2], rows[3]);
    if s != 0 {
        return (s, s);
    }
    SOS_DECISIONS.fetch_add(1, Ordering::Relaxed);
    let [a, b, c, e] = rows;
    // Cofactors of the d column of M = rows (n, -d) in order a, b, c, e.
    let cof = [
        det_normals(b, c, e).neg(),
        det_normals(a, c, e),
        det_normals(a, b, e).neg(),
        det_normals(a, b, c),
    ];
    let hw_sign = cof[3].sign();
    // det M(ε) = det M + Σ_g w_g κ_g with
    //   κ_own = −Σ_{seed rows, id ≠ own} C_r,  κ_j = +Σ_{rows of seed j} C_r,  κ_W = −2 C_W
    // (all scaled by 2, which does not change signs).
    let mut keys: Vec<(u64, Gen)> = Vec::with_capacity(5);
    keys.push((
        own as u64,
        Gen::Seed {
            id: own,
            shift: [0; 3],
        },
    ));
    for g in gens.iter() {
        match *g {
            Gen::Seed { id, .. } if id == own => {}
            _ => keys.push((g.rank(), *g)),
        }
    }
    keys.sort_by_key(|k| k.0);
    keys.dedup_by_key(|k| k.0);
    for (rank, _) in keys {
        let mut kappa = Expansion::zero();
        for (r, g) in gens.iter().enumerate() {
            match *g {
                Gen::Seed { id, .. } if id == own => {}
                Gen::Seed { id, .. } => {
                    if rank == own as u64 {
                        kappa = kappa.sub(&cof[r]);
                    } else if rank == id as u64 {
                        kappa = kappa.add(&cof[r]);
                    }
                }
                Gen::Wall(_) => {
                    if rank == g.rank() {
                        kappa = kappa.sub(&cof[r]);
                    }
                }
            }
        }
        let sg = kappa.sign();
        if sg != 0 {
            return (0, sg * hw_sign);
        }
    }
    UNRESOLVED.fetch_add(1, Ordering::Relaxed);
    (0, 0)
}

/// Side of an exact vertex against an input plane `n·x = d` (absolute coordinates), with the
/// plane symbolically shifted by `+ε`: returns +1 when `n·v > d`, −1 when `n·v ≤ d` (a vertex
/// exactly on the plane counts as below, the same way in every cell that has it).
///
/// The vertex is given by its three planes in the frame of a seed whose absolute position is
/// `origin` (an exact sum of input numbers: seed coordinates plus period multiples), and `hint`
/// is its `f64` homogeneous form for the filter.
pub fn vertex_plane_side(
    planes: [&XPlane; 3],
    hint: &FVertex,
    origin: &[Expansion; 3],
    n: &[f64; 3],
    d: f64,
) -> SideSign {
    // Filter: val = n·(o + v) − d with v = H/Hw.
    if let Some(err) = hint.position_error() {
        let v = hint.position();
        let o: [f64; 3] = std::array::from_fn(|k| origin[k].estimate());
        let x: [f64; 3] = std::array::from_fn(|k| o[k] + v[k]);
        let val = n[0] * x[0] + n[1] * x[1] + n[2] * x[2] - d;
        let l1 = n[0].abs() + n[1].abs() + n[2].abs();
        let mag = l1 * (x[0].abs().max(x[1].abs()).max(x[2].abs()) + err) + d.abs();
        let bound = (l1 * err + gamma(8.0) * mag) * BOUND_INFLATION;
        if val > bound {
            return 1;
        }
        if val < -bound {
            return -1;
        }
    }
    FILTER_FAILURES.fetch_add(1, Ordering::Relaxed);
    let h = exact_vertex(planes[0], planes[1], planes[2]);
    // n·H_xyz + (n·o − d)·H_w, times sign(H_w).
    let no = origin[0]
        .scale(n[0])
        .add(&origin[1].scale(n[1]))
        .add(&origin[2].scale(n[2]))
        .sub(&Expansion::from_f64(d));
    let val = h[0]
        .scale(n[0])
        .add(&h[1].scale(n[1]))
        .add(&h[2].scale(n[2]))
        .add(&no.mul(&h[3]));
    let s = val.sign() * h[3].sign();
    if s == 0 {
        -1
    } else {
        s
    }
}

/// Exact sign of `n·x − d` for an input point `x` (absolute coordinates) against plane `src` of
/// the cell with seed `p`: used for classifying input points (e.g. a section plane's points)
/// without constructing anything.
pub fn point_side_exact(src: &PlaneSrc, p: &[f64; 3], period: &[f64; 3], x: &[f64; 3]) -> SideSign {
    let pl = XPlane::new(src, p, period);
    let rel: [Expansion; 3] = std::array::from_fn(|k| Expansion::diff2(x[k], p[k]));
    pl.n[0]
        .mul(&rel[0])
        .add(&pl.n[1].mul(&rel[1]))
        .add(&pl.n[2].mul(&rel[2]))
        .sub(&pl.d)
        .sign()
}

// ---------------------------------------------------------------------------------------------
// Nearest-seed comparisons (the pixel-lattice method, `crate::lattice`).

/// A bound on `|fl(d²) − d²|` for `d² = Σ_k (x_k − y_k)²` evaluated in `f64` as
/// `Σ fl(x_k − y_k)²` (three differences, three squares, two sums), where the `y_k` used carry an
/// absolute error of at most `e` each (0 when they are exact input numbers, e.g. seeds in a box
/// with walls; the rounding of `q + s·L` for a periodic image). `d2` is the computed value.
///
/// Derivation: each term `t_k = (δ_k + η_k)²(1 + θ)` with `|η_k| ≤ e + u|δ_k + η_k|` and
/// `|θ| ≤ γ₃`; summing non-negative terms, the relative part is at most `γ₆ d²` and the absolute
/// part at most `2e·Σ|δ_k| + 3e² ≤ 2√3·e·√d² + 3e²`, all inflated by `1 + 10⁻⁶` to cover the
/// evaluation of this bound.
#[inline]
pub fn dist2_error_bound(d2: f64, e: f64) -> f64 {
    let rel = gamma(6.0) * d2;
    if e == 0.0 {
        rel * (1.0 + 1e-6)
    } else {
        (rel + 3.5 * e * d2.sqrt() + 3.0 * e * e) * (1.0 + 1e-6) + f64::MIN_POSITIVE
    }
}

/// Filtered comparison of two computed squared distances `da = fl(|x − a|²)`,
/// `db = fl(|x − b|²)` whose positions carry absolute errors `e` (see [`dist2_error_bound`]):
/// `Some(Less)` when `a` is certainly strictly closer, `Some(Greater)` when `b` is, `None` when
/// the `f64` values cannot decide (then use [`cmp_dist2_exact`]).
#[inline]
pub fn cmp_dist2_filtered(da: f64, db: f64, e: f64) -> Option<std::cmp::Ordering> {
    let m = dist2_error_bound(da, e) + dist2_error_bound(db, e);
    // The subtraction of two doubles is exact or off by at most u|db − da| (covered by the
    // slack of the γ₆ bound, which counts one rounding more than the evaluation performs).
    let diff = db - da;
    if diff > m {
        Some(std::cmp::Ordering::Less)
    } else if -diff > m {
        Some(std::cmp::Ordering::Greater)
    } else {
        None
    }
}

/// Exact comparison of `|x − a'|²` with `|x − b'|²`, where `a' = a + sa∘L` and `b' = b + sb∘L`
/// are (periodic images of) seeds, `L` the period (use zero shifts for walls). All inputs are the
/// exact input numbers; the images are formed exactly. `Less` means `a'` is strictly closer.
///
/// ```
/// use std::cmp::Ordering;
/// use vorocosm::geom::predicates::cmp_dist2_exact;
/// let (x, a, b) = ([0.5, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
/// assert_eq!(cmp_dist2_exact(&x, &a, [0; 3], &b, [0; 3], &[1.0; 3]), Ordering::Equal);
/// // The image of b one period to the right, at 2.0, is farther; one to the left, at 0.0, ties.
/// assert_eq!(cmp_dist2_exact(&x, &a, [0; 3], &b, [1, 0, 0], &[1.0; 3]), Ordering::Less);
/// assert_eq!(cmp_dist2_exact(&x, &a, [0; 3], &b, [-1, 0, 0], &[1.0; 3]), Ordering::Equal);
/// ```
pub fn cmp_dist2_exact(
    x: &[f64; 3],
    a: &[f64; 3],
    sa: [i32; 3],
    b: &[f64; 3],
    sb: [i32; 3],
    period: &[f64; 3],
) -> std::cmp::Ordering {
    let d2 = |q: &[f64; 3], s: [i32; 3]| {
        let mut acc = Expansion::zero();
        for k in 0..3 {
            let mut d = Expansion::diff2(x[k], q[k]);
            if s[k] != 0 {
                d = d.sub(&Expansion::product2(s[k] as f64, period[k]));
            }
            acc = acc.add(&d.mul(&d));
        }
        acc
    };
    match d2(a, sa).sub(&d2(b, sb)).sign() {
        s if s < 0 => std::cmp::Ordering::Less,
        0 => std::cmp::Ordering::Equal,
        _ => std::cmp::Ordering::Greater,
    }
}

/// The tests' independent oracle (`robust`), shared with `tests/predicates.rs`.
#[cfg(test)]
#[path = "../../tests/oracles/mod.rs"]
mod oracles;

#[cfg(test)]
mod tests {
    use super::oracles::{insphere_sign, orient3d_sign};
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn bis(q: [f64; 3]) -> PlaneSrc {
        PlaneSrc::Bisector { q, shift: [0; 3] }
    }

    /// The filtered and exact side tests against robust's insphere on seed-only inputs.
    #[test]
    fn side_matches_insphere_on_random_seeds() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let per = [1.0; 3];
        let mut certified = 0;
        for _ in 0..20_000 {
            let pts: Vec<[f64; 3]> = (0..5)
                .map(|_| {
                    [
                        rng.random::<f64>(),
                        rng.random::<f64>(),
                        rng.random::<f64>(),
                    ]
                })
                .collect();
            let p = pts[0];
            let src: Vec<PlaneSrc> = pts[1..].iter().map(|&q| bis(q)).collect();
            let f: Vec<FPlane> = src.iter().map(|s| FPlane::new(s, &p, &per)).collect();
            let x: Vec<XPlane> = src.iter().map(|s| XPlane::new(s, &p, &per)).collect();
            let v = FVertex::new(&f[0], &f[1], &f[2]);
            let exact = side_exact(&x[0], &x[1], &x[2], &x[3]);
            // Vertex (a,b,c) of cell p is the circumcentre of p,a,b,c: it is clipped by e exactly
            // when e is inside the circumsphere.
            let ins = insphere_sign(p, pts[1], pts[2], pts[3], pts[4]);
            let hw = orient3d_sign(p, pts[1], pts[2], pts[3]);
            if hw == 0 {
                continue;
            }
            assert_eq!(exact, ins, "exact side disagrees with insphere");
            if let Some(s) = side_filtered(&v, &f[3]) {
                certified += 1;
                assert_eq!(s * if v.h[3] > 0.0 { 1 } else { -1 }, exact);
            }
        }
        assert!(certified > 19_000);
    }

    /// Half-ulp grid sweep: seeds on a lattice of tiny offsets around a degenerate configuration;
    /// the filter must never certify a wrong sign.
    #[test]
    fn filter_never_wrong_on_ulp_grid() {
        let per = [1.0; 3];
        let p = [0.5, 0.5, 0.5];
        let (a, b, c) = ([1.5, 0.5, 0.5], [0.5, 1.5, 0.5], [0.5, 0.5, 1.5]);
        // Vertex (a,b,c) of p is (1,1,1); e = (1.5,1.5,1.5) + δ is (nearly) cospherical.
        let src = [bis(a), bis(b), bis(c)];
        let f: Vec<FPlane> = src.iter().map(|s| FPlane::new(s, &p, &per)).collect();
        let x: Vec<XPlane> = src.iter().map(|s| XPlane::new(s, &p, &per)).collect();
        let v = FVertex::new(&f[0], &f[1], &f[2]);
        let mut zeros = 0;
        let mut pos = 0;
        let mut neg = 0;
        for i in -24i32..=24 {
            for j in -24i32..=24 {
                let e = [
                    1.5 + i as f64 * f64::EPSILON,
                    1.5 + j as f64 * f64::EPSILON,
                    1.5,
                ];
                let es = bis(e);
                let fe = FPlane::new(&es, &p, &per);
                let xe = XPlane::new(&es, &p, &per);
                let exact = side_exact(&x[0], &x[1], &x[2], &xe);
                let ins = insphere_sign(p, a, b, c, e);
                assert_eq!(exact, ins);
                match exact {
                    0 => zeros += 1,
                    1 => pos += 1,
                    _ => neg += 1,
                }
                if let Some(s) = side_filtered(&v, &fe) {
                    assert_eq!(s, exact, "filter certified a wrong sign at ({i},{j})");
                }
            }
        }
        assert!(zeros >= 1 && pos > 0 && neg > 0, "{zeros} {pos} {neg}");
    }

    /// The double-double stage never certifies a wrong sign, and decides nearly degenerate
    /// configurations that the `f64` filter cannot (offsets of a few ulps from cospherical).
    #[test]
    fn dd_stage_agrees_with_exact() {
        let per = [1.0; 3];
        let p = [0.5, 0.5, 0.5];
        let (a, b, c) = ([1.5, 0.5, 0.5], [0.5, 1.5, 0.5], [0.5, 0.5, 1.5]);
        let src = [bis(a), bis(b), bis(c)];
        let x: Vec<XPlane> = src.iter().map(|s| XPlane::new(s, &p, &per)).collect();
        let f: Vec<FPlane> = src.iter().map(|s| FPlane::new(s, &p, &per)).collect();
        let v = FVertex::new(&f[0], &f[1], &f[2]);
        let (mut dd_only, mut zeros) = (0, 0);
        for i in -30i32..=30 {
            for j in -30i32..=30 {
                let e = [
                    1.5 + i as f64 * f64::EPSILON,
                    1.5 + j as f64 * f64::EPSILON,
                    1.5,
                ];
                let es = bis(e);
                let exact = side_exact(&x[0], &x[1], &x[2], &XPlane::new(&es, &p, &per));
                let dd = side_dd([&src[0], &src[1], &src[2], &es], &p, &per);
                if exact == 0 {
                    zeros += 1;
                    assert_eq!(dd, None, "dd certified a sign on an exact zero");
                } else if let Some(s) = dd {
                    assert_eq!(s, exact);
                    if side_filtered(&v, &FPlane::new(&es, &p, &per)).is_none() {
                        dd_only += 1;
                    }
                }
            }
        }
        assert!(zeros > 0 && dd_only > 100, "{zeros} {dd_only}");
        let mut rng = rand_pcg::Pcg64::seed_from_u64(8);
        for _ in 0..5000 {
            let pt = |rng: &mut rand_pcg::Pcg64| -> [f64; 3] {
                std::array::from_fn(|_| rng.random::<f64>())
            };
            let p = pt(&mut rng);
            let s: Vec<PlaneSrc> = (0..4).map(|_| bis(pt(&mut rng))).collect();
            let x: Vec<XPlane> = s.iter().map(|q| XPlane::new(q, &p, &per)).collect();
            let exact = side_exact(&x[0], &x[1], &x[2], &x[3]);
            if let Some(d) = side_dd([&s[0], &s[1], &s[2], &s[3]], &p, &per) {
                assert_eq!(d, exact);
            }
        }
    }

    #[test]
    fn walls_are_exact_at_any_position() {
        // Seed at 0.1 (inexact in binary), wall at 0.3: the vertex of three walls is the box
        // corner, and a bisector through it must give exactly zero.
        let per = [1.0; 3];
        let p = [0.1, 0.1, 0.1];
        let w = |axis, upper, w| PlaneSrc::Wall { axis, upper, w };
        let src = [w(0, true, 0.3), w(1, true, 0.3), w(2, true, 0.3)];
        let x: Vec<XPlane> = src.iter().map(|s| XPlane::new(s, &p, &per)).collect();
        // The mirror image of p through the corner (0.3,0.3,0.3): the bisector passes through the
        // corner exactly only in exact arithmetic (2*0.3-0.1 rounds), so test a point that is
        // exactly equidistant instead: q = (0.5, 0.1, 0.1)... equidistant iff 0.3-0.1 == 0.5-0.3,
        // which is false in binary; the exact sign must be the sign of the true difference.
        let q = [0.5, 0.1, 0.1];
        let xe = XPlane::new(&bis(q), &p, &per);
        let s = side_exact(&x[0], &x[1], &x[2], &xe);
        // Corner at x=0.3: |c-q|^2 - |c-p|^2 = (0.3-0.5)^2 - (0.3-0.1)^2 in exact binary values.
        let e = Expansion::diff2(0.3, 0.5);
        let g = Expansion::diff2(0.3, 0.1);
        let diff = e.mul(&e).sub(&g.mul(&g));
        // clipped (s=+1) iff closer to q: |c-q|^2 < |c-p|^2.
        assert_eq!(s, -diff.sign());
        assert_ne!(s, 0);
    }

    #[test]
    fn sos_breaks_cubic_lattice_ties_consistently() {
        // Cubic lattice: vertex (1,1,1)/2 of the cell at origin is shared by 8 seeds.
        let per = [1.0; 3];
        let p = [0.0, 0.0, 0.0];
        let srcs = [
            bis([1.0, 0.0, 0.0]),
            bis([0.0, 1.0, 0.0]),
            bis([0.0, 0.0, 1.0]),
        ];
        let x: Vec<XPlane> = srcs.iter().map(|s| XPlane::new(s, &p, &per)).collect();
        let gens = [
            Gen::Seed {
                id: 1,
                shift: [0; 3],
            },
            Gen::Seed {
                id: 2,
                shift: [0; 3],
            },
            Gen::Seed {
                id: 3,
                shift: [0; 3],
            },
        ];
        let e = XPlane::new(&bis([1.0, 1.0, 1.0]), &p, &per);
        let (s0, s) = side_exact_sos(
            [&x[0], &x[1], &x[2], &e],
            [
                gens[0],
                gens[1],
                gens[2],
                Gen::Seed {
                    id: 7,
                    shift: [0; 3],
                },
            ],
            0,
        );
        assert_eq!(s0, 0);
        assert_ne!(s, 0);
    }
}
