//! Exact plane sections of Voronoi cells (V_p(2,3)).
//!
//! A plane `n·x = d` cuts a convex cell in a convex polygon. Its combinatorics — which cell
//! vertices lie above the plane, hence which cell edges are crossed and in which order — are
//! decided exactly, with the plane symbolically shifted by `+ε` (a vertex exactly on the plane is
//! below it, in every cell that has it): see [`Tessellation::vertex_plane_side_shifted`]. Only then are the crossing points
//! computed in `f64`, each from the two endpoints of its edge taken in a canonical order (by
//! vertex key), so that the polygons of two adjacent cells share their common edge
//! bit-for-bit in non-periodic domains.
//!
//! Many planes are handled in one pass over the cells ([`section_planes`],
//! [`visit_sections`]): each cell is computed once and tested against every plane, after a
//! bounding-sphere filter (every vertex of a cell lies within `max |v − seed|` of its seed).
//!
//! ```
//! use vorocosm::prelude::*;
//! use vorocosm::sections::plane::{section_planes, Plane};
//! let d = Domain::cube(1.0);
//! let t = Tessellation::new(SeedSet::poisson(300, &d.bounds, 3).unwrap(), d).unwrap();
//! let polys = section_planes(&t, &[Plane::new([0.0, 0.0, 1.0], 0.4).unwrap()]).unwrap();
//! let area: f64 = polys.iter().map(|p| p.area).sum();
//! assert!((area - 1.0).abs() < 1e-12);
//! ```

use crate::cells::{Cell, CellForm, DualCell, DualKey, GenKey, Order, Selection, Tessellation};
use crate::error::{Error, Result};
use crate::geom::predicates;
use crate::geom::Expansion;
use crate::geom::{add, dot, norm, polygon_area_vector, polygon_perimeter, scale, sub, Aabb, Vec3};
use rand::{RngExt, SeedableRng};

use super::canon_cache::{self, CanonCache};
use super::plane_reach::PlaneReach;

/// Plane sections with at most this many planes (outside periodic domains) test each cell
/// against the nearest-seed distances along the planes ([`PlaneReach`]) before clipping it.
const MAX_REACH_PLANES: usize = 3;

// The polygon types live with the polygon helpers (no plane ↔ polygon import circle); the old
// paths stay valid.
pub use super::polygon::{PointTag, SectionPolygon};

/// A section plane `n·x = d` (the normal need not be a unit vector; the exact predicates use
/// `n` and `d` as given). [`Plane::new`] stores a plane whose normal is of extreme magnitude
/// (`max |n_k|` outside `[2^-400, 2^400]`, e.g. 1e-300 or 1e±160) rescaled by a power of two so
/// that `max |n_k|` lies in `[1, 2)` — the same plane exactly — so that normals of any magnitude
/// neither overflow nor underflow in norms, filters and predicates; other normals are kept.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Plane {
    /// Normal (non-zero).
    pub n: Vec3,
    /// Offset.
    pub d: f64,
}

impl Plane {
    /// The plane `n·x = d` (a normal of extreme magnitude stored rescaled by a power of two:
    /// exactly the same plane; see the type's docs).
    ///
    /// ```
    /// use vorocosm::sections::plane::Plane;
    /// let p = Plane::new([1e300, 0.0, 0.0], 5e299).unwrap();
    /// assert_eq!(p.n[0].log2().floor(), 0.0);
    /// assert_eq!(p.d / p.n[0], 0.5);
    /// assert_eq!(p.unit_normal(), [1.0, 0.0, 0.0]);
    /// ```
    ///
    /// # Errors
    /// A zero or non-finite normal, a non-finite offset, or an offset so large relative to the
    /// normal that the rescaled plane is not finite.
    pub fn new(n: Vec3, d: f64) -> Result<Plane> {
        if !(n.iter().all(|x| x.is_finite()) && d.is_finite()) {
            return Err(Error::param(
                "plane",
                format!("coefficients must be finite, got {n:?}, {d}"),
            ));
        }
        if n == [0.0; 3] {
            return Err(Error::param("plane", "the normal is the zero vector"));
        }
        // Normals of ordinary magnitude are kept as given (their squares and products with any
        // supported coordinate are far inside the f64 range); the others are rescaled.
        let m = n[0].abs().max(n[1].abs()).max(n[2].abs());
        if (2f64.powi(-400)..=2f64.powi(400)).contains(&m) {
            return Ok(Plane { n, d });
        }
        match crate::geom::normalize_plane_pow2(&n, d) {
            Some((n, d)) => Ok(Plane { n, d }),
            None => Err(Error::param(
                "plane",
                format!("offset {d:e} is too large for the normal {n:?} (the plane lies beyond the f64 range)"),
            )),
        }
    }

    /// The axis-aligned plane `x_axis = c` (axis 0, 1, 2).
    ///
    /// # Errors
    /// `axis > 2` or `c` not finite.
    pub fn axis(axis: usize, c: f64) -> Result<Plane> {
        if axis > 2 {
            return Err(Error::param(
                "axis",
                format!("must be 0, 1 or 2, got {axis}"),
            ));
        }
        let mut n = [0.0; 3];
        n[axis] = 1.0;
        Plane::new(n, c)
    }

    /// The plane through `p` with normal `n`.
    ///
    /// # Errors
    /// As [`Plane::new`].
    pub fn through(n: Vec3, p: &Vec3) -> Result<Plane> {
        Plane::new(n, dot(&n, p))
    }

    /// The axis when the plane is axis-aligned (exactly one non-zero normal component).
    pub fn aligned_axis(&self) -> Option<usize> {
        let mut axis = None;
        for k in 0..3 {
            if self.n[k] != 0.0 {
                if axis.is_some() {
                    return None;
                }
                axis = Some(k);
            }
        }
        axis
    }

    /// Unit normal (rescaled before the norm: exact for normals of any magnitude).
    pub fn unit_normal(&self) -> Vec3 {
        let (n, _) = self.rescaled();
        scale(&n, 1.0 / norm(&n))
    }

    /// Signed distance of `p` from the plane (positive on the side `n` points to).
    pub fn signed_distance(&self, p: &Vec3) -> f64 {
        let (n, d) = self.rescaled();
        (dot(&n, p) - d) / norm(&n)
    }

    /// The plane rescaled by a power of two (a no-op for planes made by [`Plane::new`]).
    fn rescaled(&self) -> (Vec3, f64) {
        crate::geom::normalize_plane_pow2(&self.n, self.d).unwrap_or((self.n, self.d))
    }

    /// Whether the plane cuts the interior of the box (some corner strictly on each side).
    pub fn meets_interior(&self, b: &Aabb) -> bool {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for c in corners(b) {
            let v = dot(&self.n, &c) - self.d;
            lo = lo.min(v);
            hi = hi.max(v);
        }
        lo < 0.0 && hi > 0.0
    }

    /// The convex polygon `plane ∩ box` (counter-clockwise seen from the side `n` points to),
    /// empty when the plane misses the box interior.
    pub fn box_polygon(&self, b: &Aabb) -> Vec<Vec3> {
        if !self.meets_interior(b) {
            return Vec::new();
        }
        let u = self.unit_normal();
        // A square in the plane, larger than the box, clipped by the six box faces.
        let c = b.center();
        let p0 = sub(&c, &scale(&u, self.signed_distance(&c)));
        let (e1, e2) = basis(&u);
        let r = 2.0 * norm(&b.size()) + norm(&sub(&p0, &c));
        let mut poly: Vec<Vec3> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .iter()
            .map(|&(a, bb)| add(&p0, &add(&scale(&e1, a * r), &scale(&e2, bb * r))))
            .collect();
        for axis in 0..3 {
            poly = crate::sections::polygon::clip_axis(&poly, axis, b.lo[axis], false);
            poly = crate::sections::polygon::clip_axis(&poly, axis, b.hi[axis], true);
        }
        poly
    }
}

/// The eight corners of a box.
pub(crate) fn corners(b: &Aabb) -> [Vec3; 8] {
    std::array::from_fn(|i| {
        [
            if i & 1 == 0 { b.lo[0] } else { b.hi[0] },
            if i & 2 == 0 { b.lo[1] } else { b.hi[1] },
            if i & 4 == 0 { b.lo[2] } else { b.hi[2] },
        ]
    })
}

/// A plane with the numbers the section loops use for every cell computed once: its norm, unit
/// normal, 1-norm and axis (the same expressions as before, so the same bits).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PreparedPlane {
    pub(crate) pl: Plane,
    /// `norm(n)` (the image filter's divisor).
    un: f64,
    /// [`Plane::unit_normal`] (polygon areas).
    unit: Vec3,
    /// `|n|₁` (the certified side filter).
    l1: f64,
    /// [`Plane::aligned_axis`].
    axis: Option<usize>,
}

impl PreparedPlane {
    pub(crate) fn new(pl: &Plane) -> PreparedPlane {
        PreparedPlane {
            pl: *pl,
            un: norm(&pl.n),
            unit: pl.unit_normal(),
            l1: pl.n[0].abs() + pl.n[1].abs() + pl.n[2].abs(),
            axis: pl.aligned_axis(),
        }
    }
}

/// The domain's numbers the section loops use (read once per cell or per visit).
#[derive(Clone, Copy, Debug)]
pub(crate) struct SectionEnv {
    periodic: bool,
    per: Vec3,
    /// The largest period.
    per_max: f64,
    bounds: Aabb,
    /// [`coordinate_reach`].
    lmax: f64,
    /// Whether the records keep the polygons' vertices and tags ([`CellSections::push`]) or
    /// only their numbers ([`CellSections::push_meta`]).
    vertices: bool,
}

impl SectionEnv {
    pub(crate) fn new(t: &Tessellation) -> SectionEnv {
        let per = t.domain().period();
        SectionEnv {
            periodic: t.domain().periodic,
            per,
            per_max: per[0].max(per[1]).max(per[2]),
            bounds: t.domain().bounds,
            lmax: coordinate_reach(t),
            vertices: true,
        }
    }

    /// The slack of the image tests of a cell with seed `seed` and radius `r`: 10⁻⁹ of the scale.
    #[inline]
    fn slack(&self, seed: &Vec3, r: f64) -> f64 {
        1e-9 * (r + self.per_max + norm(seed))
    }
}

/// An orthonormal basis `(e1, e2)` of the plane orthogonal to the unit vector `u`, with
/// `e1 × e2 = u`.
pub fn basis(u: &Vec3) -> (Vec3, Vec3) {
    let a = if u[0].abs() <= u[1].abs() && u[0].abs() <= u[2].abs() {
        [1.0, 0.0, 0.0]
    } else if u[1].abs() <= u[2].abs() {
        [0.0, 1.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    };
    let e1 = crate::geom::cross(&a, u);
    let e1 = scale(&e1, 1.0 / norm(&e1));
    let e2 = crate::geom::cross(u, &e1);
    (e1, e2)
}

/// The paper's stereology protocol: `k` triples of mutually perpendicular planes, each triple
/// with a uniformly random orientation (a Haar-random rotation) through a uniformly random point
/// of `bounds`. Plane `3i + j` is axis `j` of triple `i`. Deterministic for a given `rng_seed`.
///
/// # Errors
/// `k == 0`.
pub fn random_triples(k: usize, bounds: &Aabb, rng_seed: u64) -> Result<Vec<Plane>> {
    if k == 0 {
        return Err(Error::param("triples", "K must be at least 1"));
    }
    let mut rng = rand_pcg::Pcg64::seed_from_u64(rng_seed);
    let mut out = Vec::with_capacity(3 * k);
    for _ in 0..k {
        // Uniform random unit quaternion (Shoemake).
        let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
        let tau = std::f64::consts::TAU;
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        let q = [
            a * (tau * u2).sin(),
            a * (tau * u2).cos(),
            b * (tau * u3).sin(),
            b * (tau * u3).cos(),
        ];
        let (x, y, z, w) = (q[0], q[1], q[2], q[3]);
        let cols = [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y + w * z),
                2.0 * (x * z - w * y),
            ],
            [
                2.0 * (x * y - w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z + w * x),
            ],
            [
                2.0 * (x * z + w * y),
                2.0 * (y * z - w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ];
        let p: Vec3 = std::array::from_fn(|i| {
            let r: f64 = rng.random();
            bounds.lo[i] + r * (bounds.hi[i] - bounds.lo[i])
        });
        for c in cols {
            out.push(Plane::through(c, &p)?);
        }
    }
    Ok(out)
}

/// The exact position of vertex `k` of `cell` (translated by `shift` periods) in homogeneous
/// form: `x = N / W` with `N` and `W` exact expansions of the input numbers, in the
/// tessellation's frame coordinates (the user's, unless it is an exact lattice: then map user
/// primitives in with [`Tessellation::frame`], as [`Tessellation::vertex_plane_side`] does).
///
/// # Errors
/// `k` out of range or a malformed vertex key.
pub fn exact_vertex_abs(
    t: &Tessellation,
    cell: &Cell,
    k: usize,
    shift: [i32; 3],
) -> Result<([Expansion; 3], Expansion)> {
    let vf = t.vertex_frame(cell, k, shift)?;
    let [a, b, c] = &vf.planes;
    let h = crate::geom::predicates::exact_vertex(a, b, c);
    let origin = vf.origin;
    let w = h[3].clone();
    let n: [Expansion; 3] = std::array::from_fn(|a| h[a].add(&origin[a].mul(&w)));
    Ok((n, w))
}

/// Side of a vertex with an exact "on the plane" flag: `(side, on)` where `side` is as in
/// [`Tessellation::vertex_plane_side_shifted`] and `on` is true when the vertex lies exactly on
/// the plane.
///
/// A certified `f64` filter decides clear cases from the stored vertex position: the engine's
/// canonical positions are within `1024·u·|v − p_m|` of the exact vertex (`p_m` the frame seed;
/// exact-fallback positions are closer), plus the rounding of the frame origin; the filter
/// allows four times that plus the rounding of `n·x − d`. Otherwise the exact predicate is
/// evaluated for the plane and for its opposite.
pub(crate) fn classify(
    t: &Tessellation,
    cell: &Cell,
    k: usize,
    pl: &Plane,
    shift: [i32; 3],
    lmax: f64,
) -> Result<(i8, bool)> {
    let v = cell.vertices[k];
    let x: Vec3 = if shift == [0; 3] {
        v
    } else {
        let per = t.domain().period();
        std::array::from_fn(|a| v[a] + shift[a] as f64 * per[a])
    };
    let xm = x[0].abs().max(x[1].abs()).max(x[2].abs());
    let sm = cell.seed[0]
        .abs()
        .max(cell.seed[1].abs())
        .max(cell.seed[2].abs());
    // Position error bound (absolute, per coordinate), then the certified filter.
    let pos_err = stored_position_error(xm, sm, lmax);
    if let Some(side) = predicates::stored_vertex_plane_side(&x, pos_err, &pl.n, pl.d) {
        return Ok((side, false));
    }
    let s = t.vertex_plane_side_shifted(cell, k, &pl.n, pl.d, shift)?;
    if s > 0 {
        return Ok((1, false));
    }
    let neg = [-pl.n[0], -pl.n[1], -pl.n[2]];
    let s2 = t.vertex_plane_side_shifted(cell, k, &neg, -pl.d, shift)?;
    // n·v ≤ d and −n·v ≤ −d: exactly on.
    Ok((-1, s2 < 0))
}

/// The largest period plus the largest absolute coordinate of the domain's bounds (user
/// units): the scale, with a vertex's own coordinates, of the error of stored positions.
pub(crate) fn coordinate_reach(t: &Tessellation) -> f64 {
    let per = t.domain().period();
    let b = &t.domain().bounds;
    per[0].max(per[1]).max(per[2])
        + b.lo
            .iter()
            .chain(b.hi.iter())
            .fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The bound of [`predicates::stored_position_error`] (user units), re-exported for the
/// section modules.
pub(crate) use crate::geom::predicates::stored_position_error;

fn face_key(cell: &Cell, f: usize) -> GenKey {
    (cell.faces[f].neighbor, cell.faces[f].shift)
}

/// A crossed face: (start edge, end edge, face index).
type FaceCrossing = ((u32, u32), (u32, u32), u32);

/// Scratch for [`section_cell`].
#[derive(Debug, Default)]
pub struct PlaneScratch {
    side: Vec<i8>,
    on: Vec<bool>,
    // (start edge, end edge, face)
    fe: Vec<FaceCrossing>,
    order: Vec<usize>,
    /// For `order[j]`: the crossed face whose polygon side starts where `order[j]`'s ends.
    nexts: Vec<usize>,
    pv: Vec<Vec3>,
    pt: Vec<PointTag>,
    /// Whether the per-cell caches below belong to the cell being sectioned (set by the loop
    /// over one cell's planes, false for single calls).
    cache_on: bool,
    /// `max_k |v_k|` over the cell's vertices (the filter scale of the unshifted image).
    xm0: Option<f64>,
    /// Per face: the bit mask of its vertices (cells of at most 64 vertices), valid when
    /// `fmask_built`.
    fmask: Vec<u64>,
    fmask_built: bool,
    /// Dual-form cells ([`section_dual_cell`]): per vertex, its key and its finished position,
    /// computed on first use for the cell being sectioned.
    dc: DualCache,
    /// The cell's certified position error and whether it touches a wall (on first use).
    derr: Option<f64>,
    dwall: Option<bool>,
    /// Crossed edges of the current image: (face the polygon side ends on, face it starts on,
    /// vertex above, vertex below).
    dedges: Vec<(u16, u16, u16, u16)>,
    /// The record of the cell being sectioned ([`visit_sections_flat`]).
    out: CellSections,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<PlaneScratch> = std::cell::RefCell::new(PlaneScratch::default());
}

/// Runs `f` with this thread's reusable [`PlaneScratch`] (no allocations per cell).
pub fn with_scratch<R>(f: impl FnOnce(&mut PlaneScratch) -> R) -> R {
    SCRATCH.with(|s| match s.try_borrow_mut() {
        Ok(mut g) => f(&mut g),
        Err(_) => f(&mut PlaneScratch::default()),
    })
}

/// Radius of the bounding sphere of a cell about its seed.
pub fn cell_radius(cell: &Cell) -> f64 {
    cell.vertices
        .iter()
        .map(|v| norm(&sub(v, &cell.seed)))
        .fold(0.0, f64::max)
}

/// The section of one cell image (`cell + shift∘L`) by one plane, or `None` when the plane
/// misses it (or touches it only in a point or a segment). `boundary` and the plane index are
/// filled in by the caller.
///
/// # Errors
/// Internal inconsistencies of the cell (never expected).
pub fn section_cell(
    t: &Tessellation,
    cell: &Cell,
    pl: &Plane,
    shift: [i32; 3],
    s: &mut PlaneScratch,
) -> Result<Option<SectionPolygon>> {
    s.cache_on = false;
    section_image(
        t,
        &SectionEnv::new(t),
        cell,
        &PreparedPlane::new(pl),
        shift,
        s,
    )
}

/// [`section_cell`] with the plane's and the domain's numbers computed by the caller.
fn section_image(
    t: &Tessellation,
    env: &SectionEnv,
    cell: &Cell,
    pp: &PreparedPlane,
    shift: [i32; 3],
    s: &mut PlaneScratch,
) -> Result<Option<SectionPolygon>> {
    let pl = &pp.pl;
    let per = env.per;
    let lmax = env.lmax;
    let nv = cell.vertices.len();
    s.side.clear();
    s.side.resize(nv, 0);
    s.on.clear();
    s.on.resize(nv, false);
    // One filter bound for the whole cell (as in `classify`, with the largest vertex
    // coordinate of the cell image in place of the vertex's own).
    let sh: Vec3 = std::array::from_fn(|a| shift[a] as f64 * per[a]);
    let image_xm = || {
        cell.vertices
            .iter()
            .map(|v| {
                (v[0] + sh[0])
                    .abs()
                    .max((v[1] + sh[1]).abs())
                    .max((v[2] + sh[2]).abs())
            })
            .fold(0.0f64, f64::max)
    };
    // The unshifted image's value is the same for every plane of the cell (`sh` is zero).
    let xm = match (s.cache_on && shift == [0; 3], s.xm0) {
        (true, Some(x)) => x,
        (true, None) => {
            let x = image_xm();
            s.xm0 = Some(x);
            x
        }
        (false, _) => image_xm(),
    };
    let sm = cell.seed[0]
        .abs()
        .max(cell.seed[1].abs())
        .max(cell.seed[2].abs());
    let l1 = pp.l1;
    let pos_err = stored_position_error(xm, sm, lmax);
    let bound = predicates::stored_plane_filter_bound(l1, pos_err, xm, pl.d);
    let dsh = pl.d - dot(&pl.n, &sh);
    let mut n_above = 0usize;
    // Bit k: vertex k is above (used with the face masks, cells of at most 64 vertices).
    let mut above = 0u64;
    let sides = s.side.iter_mut().zip(s.on.iter_mut());
    for (k, (v, (side, on))) in cell.vertices.iter().zip(sides).enumerate() {
        // n·(v + sh) − d, evaluated as n·v − (d − n·sh); the filter bound covers both roundings.
        let val = dot(&pl.n, v) - dsh;
        if val > 2.0 * bound {
            *side = 1;
        } else if val < -2.0 * bound {
            *side = -1;
        } else {
            (*side, *on) = classify(t, cell, k, pl, shift, lmax)?;
        }
        if *side > 0 {
            n_above += 1;
            above |= 1u64 << (k & 63);
        }
    }
    if n_above == 0 || n_above == nv {
        return Ok(None);
    }
    // Per face: the (+ → −) edge starts its polygon side, the (− → +) edge ends it. A face
    // whose vertices are all on one side has neither: with the faces' vertex masks (built once
    // per cell) such faces are skipped without walking their edges.
    if s.cache_on && !s.fmask_built {
        s.fmask.clear();
        if cell.n_vertices() <= 64 {
            for f in 0..cell.n_faces() {
                let m = cell
                    .face_vertices(f)
                    .iter()
                    .fold(0u64, |m, &v| m | (1u64 << v));
                s.fmask.push(m);
            }
        }
        s.fmask_built = true;
    }
    let masks = s.cache_on && s.fmask.len() == cell.n_faces();
    s.fe.clear();
    for f in 0..cell.n_faces() {
        if masks {
            let m = s.fmask[f];
            if m & above == 0 || m & !above == 0 {
                continue;
            }
        }
        let l = cell.face_vertices(f);
        let mut st = None;
        let mut en = None;
        // The edges (l[m-1], l[0]), (l[0], l[1]), …: each of `st`, `en` is set at most once, so
        // the order they are visited in does not matter.
        let mut a = l[l.len() - 1];
        for &b in l {
            let (sa, sb) = (s.side[a as usize], s.side[b as usize]);
            if sa > 0 && sb < 0 {
                if st.is_some() {
                    return Err(Error::Internal(format!(
                        "cell {}: face {f} crossed more than twice",
                        cell.id
                    )));
                }
                st = Some((a.min(b), a.max(b)));
            } else if sa < 0 && sb > 0 {
                if en.is_some() {
                    return Err(Error::Internal(format!(
                        "cell {}: face {f} crossed more than twice",
                        cell.id
                    )));
                }
                en = Some((a.min(b), a.max(b)));
            }
            a = b;
        }
        match (st, en) {
            (Some(a), Some(b)) => s.fe.push((a, b, f as u32)),
            (None, None) => {}
            _ => {
                return Err(Error::Internal(format!(
                    "cell {}: face {f} crossed once",
                    cell.id
                )))
            }
        }
    }
    let m = s.fe.len();
    let mut order = std::mem::take(&mut s.order);
    let mut nexts = std::mem::take(&mut s.nexts);
    order.clear();
    nexts.clear();
    let mut cur = 0usize;
    for _ in 0..m {
        order.push(cur);
        let end = s.fe[cur].1;
        match s.fe.iter().position(|e| e.0 == end) {
            Some(nx) => {
                nexts.push(nx);
                cur = nx
            }
            None => {
                return Err(Error::Internal(format!(
                    "cell {}: open section polygon",
                    cell.id
                )))
            }
        }
        if cur == 0 {
            break;
        }
    }
    if order.len() != m || cur != 0 {
        return Err(Error::Internal(format!(
            "cell {}: section polygon is not one cycle",
            cell.id
        )));
    }
    let mut verts = std::mem::take(&mut s.pv);
    let mut tags = std::mem::take(&mut s.pt);
    verts.clear();
    tags.clear();
    let ok = polygon_points(t, cell, pl, shift, s, &order, &nexts, &mut verts, &mut tags);
    s.order = order;
    s.nexts = nexts;
    if ok {
        Ok(Some(finish(&pp.unit, cell.id, shift, verts, tags, false)))
    } else {
        s.pv = verts;
        s.pt = tags;
        Ok(None)
    }
}

#[allow(clippy::too_many_arguments)]
fn polygon_points(
    t: &Tessellation,
    cell: &Cell,
    pl: &Plane,
    shift: [i32; 3],
    s: &PlaneScratch,
    order: &[usize],
    nexts: &[usize],
    verts: &mut Vec<Vec3>,
    tags: &mut Vec<PointTag>,
) -> bool {
    let per = t.domain().period();
    let shifted = |v: &Vec3| -> Vec3 {
        if shift == [0; 3] {
            *v
        } else {
            std::array::from_fn(|a| v[a] + shift[a] as f64 * per[a])
        }
    };
    let mut last_on: Option<u32> = None;
    for (&i, &inext) in order.iter().zip(nexts) {
        // The edge where face i's side ends: between face i and the next face.
        let (a, b) = s.fe[i].1;
        let below = if s.side[a as usize] < 0 { a } else { b };
        if s.on[below as usize] {
            if last_on == Some(below) {
                continue;
            }
            last_on = Some(below);
            verts.push(shifted(&cell.vertices[below as usize]));
            tags.push(PointTag::Vertex(below));
            continue;
        }
        last_on = None;
        // Canonical endpoint order: by vertex key.
        let (p, q) = if cell.vertex_keys(a as usize)[0] <= cell.vertex_keys(b as usize)[0] {
            (a, b)
        } else {
            (b, a)
        };
        let vp = shifted(&cell.vertices[p as usize]);
        let vq = shifted(&cell.vertices[q as usize]);
        verts.push(edge_point(pl, &vp, &vq));
        tags.push(PointTag::Edge(
            face_key(cell, s.fe[i].2 as usize),
            face_key(cell, s.fe[inext].2 as usize),
        ));
    }
    drop_closing_repeat(verts, tags);
    verts.len() >= 3
}

/// The point where the plane crosses the edge from `vp` to `vq` (endpoints in canonical order,
/// on opposite sides): `vp + t·(vq − vp)` with `t` clamped to `[0, 1]` (the midpoint for an edge
/// parallel to the plane).
#[inline]
fn edge_point(pl: &Plane, vp: &Vec3, vq: &Vec3) -> Vec3 {
    let dv = sub(vq, vp);
    let den = dot(&pl.n, &dv);
    let tt = if den != 0.0 {
        ((pl.d - dot(&pl.n, vp)) / den).clamp(0.0, 1.0)
    } else {
        0.5
    };
    add(vp, &scale(&dv, tt))
}

/// Drops the last point of a polygon when it repeats the first (the same cell vertex on the
/// plane, met at both ends of the walk).
#[inline]
fn drop_closing_repeat(verts: &mut Vec<Vec3>, tags: &mut Vec<PointTag>) {
    if verts.len() > 1 {
        if let (Some(PointTag::Vertex(a)), Some(PointTag::Vertex(b))) = (tags.first(), tags.last())
        {
            if a == b {
                verts.pop();
                tags.pop();
            }
        }
    }
}

fn finish(
    unit: &Vec3,
    cell: u32,
    shift: [i32; 3],
    vertices: Vec<Vec3>,
    tags: Vec<PointTag>,
    boundary: bool,
) -> SectionPolygon {
    let av = polygon_area_vector(&vertices);
    let area = dot(&av, unit).abs();
    SectionPolygon {
        plane: 0,
        cell,
        shift,
        n_sides: vertices.len(),
        perimeter: polygon_perimeter(&vertices),
        area,
        vertices,
        tags,
        boundary,
    }
}

/// Clips a section polygon to a box; returns whether anything was cut.
fn clip_to_box(p: &mut SectionPolygon, b: &Aabb, unit: &Vec3) -> bool {
    let inside = p.vertices.iter().all(|v| b.contains(v));
    if inside {
        return false;
    }
    let mut poly = p.vertices.clone();
    let mut tg = p.tags.clone();
    for axis in 0..3 {
        (poly, tg) =
            crate::sections::polygon::clip_axis_tagged(&poly, &tg, axis, b.lo[axis], false);
        (poly, tg) = crate::sections::polygon::clip_axis_tagged(&poly, &tg, axis, b.hi[axis], true);
    }
    let mut q = finish(unit, p.cell, p.shift, poly, tg, true);
    q.plane = p.plane;
    *p = q;
    true
}

/// Checks a list of planes against the analysis box (the inner box under an amplify guard).
///
/// # Errors
/// A plane that does not cut the interior of the box.
pub fn check_planes(t: &Tessellation, planes: &[Plane]) -> Result<()> {
    let b = analysis_box(t);
    for (i, p) in planes.iter().enumerate() {
        Plane::new(p.n, p.d)?;
        if !p.meets_interior(&b) {
            return Err(Error::param(
                "plane",
                format!(
                    "plane {i} ({:?}·x = {}) does not cut the interior of the domain",
                    p.n, p.d
                ),
            ));
        }
    }
    Ok(())
}

/// The box sections refer to: the inner box under an amplify guard, else the domain box.
pub fn analysis_box(t: &Tessellation) -> Aabb {
    match t.inner() {
        Some(b) => *b,
        None => t.domain().bounds,
    }
}

/// All section polygons of one cell with all planes (bounding-sphere filter first).
///
/// Conventions: walls — polygons lie in the box; `boundary` when the cell touches a wall.
/// Periodic — every periodic image of the cell that meets the plane is sectioned; polygons of
/// axis-aligned planes are kept whole (they tile one period of the plane, `boundary` false);
/// polygons of oblique planes are clipped to the box (`boundary` true when clipped). Amplify
/// guard — only the cells of inner-box seeds are visited; polygons reaching outside the inner
/// box are kept whole and flagged `boundary`.
///
/// # Errors
/// As [`section_cell`].
pub fn section_cell_all(
    t: &Tessellation,
    cell: &Cell,
    planes: &[Plane],
    s: &mut PlaneScratch,
) -> Result<Vec<SectionPolygon>> {
    let mut out = CellSections::default();
    section_cell_into(t, cell, planes, s, &mut out)?;
    Ok(out.into_polys())
}

/// As [`section_cell_all`], appending to flat buffers (no allocation per polygon).
///
/// # Errors
/// As [`section_cell`].
pub fn section_cell_into(
    t: &Tessellation,
    cell: &Cell,
    planes: &[Plane],
    s: &mut PlaneScratch,
    out: &mut CellSections,
) -> Result<()> {
    let pps: Vec<PreparedPlane> = planes.iter().map(PreparedPlane::new).collect();
    section_cell_prepared(t, &SectionEnv::new(t), cell, &pps, s, out)
}

/// [`section_cell_into`] with the planes' and the domain's numbers computed by the caller.
fn section_cell_prepared(
    t: &Tessellation,
    env: &SectionEnv,
    cell: &Cell,
    planes: &[PreparedPlane],
    s: &mut PlaneScratch,
    out: &mut CellSections,
) -> Result<()> {
    let r = cell_radius(cell);
    let slack = env.slack(&cell.seed, r);
    s.cache_on = true;
    s.xm0 = None;
    s.fmask_built = false;
    let res = section_planes_of_cell(t, env, cell, planes, r, slack, s, out);
    s.cache_on = false;
    res
}

#[allow(clippy::too_many_arguments)]
fn section_planes_of_cell(
    t: &Tessellation,
    env: &SectionEnv,
    cell: &Cell,
    planes: &[PreparedPlane],
    r: f64,
    slack: f64,
    s: &mut PlaneScratch,
    out: &mut CellSections,
) -> Result<()> {
    for (ip, pp) in planes.iter().enumerate() {
        if !env.periodic {
            // One image: the test of `images_near` inlined.
            if near_unshifted(&cell.seed, r, slack, pp) {
                section_one_image(t, env, cell, ip, pp, [0; 3], s, out)?;
            }
            continue;
        }
        for sh in images_near(env, &cell.seed, r, slack, pp) {
            section_one_image(t, env, cell, ip, pp, sh, s, out)?;
        }
    }
    Ok(())
}

/// The polygon of one image of a cell with plane `ip`, with the domain's conventions (see
/// [`section_cell_all`]), appended to `out`.
#[allow(clippy::too_many_arguments)]
fn section_one_image(
    t: &Tessellation,
    env: &SectionEnv,
    cell: &Cell,
    ip: usize,
    pp: &PreparedPlane,
    sh: [i32; 3],
    s: &mut PlaneScratch,
    out: &mut CellSections,
) -> Result<()> {
    if let Some(p) = section_image(t, env, cell, pp, sh, s)? {
        emit_polygon(t, env, ip, pp, p, cell.touches_wall, s, out);
    }
    Ok(())
}

/// Appends the polygon `p` of plane `ip` with the domain's conventions (see
/// [`section_cell_all`]) to `out`, given whether its cell touches a wall.
#[allow(clippy::too_many_arguments)]
fn emit_polygon(
    t: &Tessellation,
    env: &SectionEnv,
    ip: usize,
    pp: &PreparedPlane,
    mut p: SectionPolygon,
    touches_wall: bool,
    s: &mut PlaneScratch,
    out: &mut CellSections,
) {
    p.plane = ip;
    if env.periodic {
        if pp.axis.is_none() {
            clip_to_box(&mut p, &env.bounds, &pp.unit);
            if p.vertices.len() < 3 || p.area == 0.0 {
                return;
            }
        }
    } else {
        p.boundary = touches_wall;
        if let Some(inner) = t.inner() {
            if !p.vertices.iter().all(|v| inner.contains(v)) {
                p.boundary = true;
            }
        }
    }
    if env.vertices {
        out.push(&p);
    } else {
        out.push_meta(&p);
    }
    s.pv = p.vertices;
    s.pt = p.tags;
}

/// [`section_cell_prepared`] for a cell in its dual form ([`DualCell`]: non-degenerate, identity
/// frame): the same polygons, bit for bit, without finishing the cell.
///
/// The vertices' sides are decided from the clipping's `f64` positions with their certified
/// error bound, the undecided ones by the exact predicate of [`classify`]; the polygon is walked
/// on the dual adjacency; keys and canonical positions (the finished cell's) are computed only
/// for the endpoints of crossed edges. The radius of the image filter is the clipping's
/// certified bound instead of the finished vertices' largest distance: both are within rounding
/// of the exact radius, far inside the filter's slack, and an image the filter keeps but the
/// plane misses gives no polygon.
fn section_dual_cell(
    t: &Tessellation,
    env: &SectionEnv,
    near: &NearPlanes,
    dc: &DualCell<'_>,
    planes: &[PreparedPlane],
    s: &mut PlaneScratch,
    out: &mut CellSections,
) -> Result<()> {
    let seed = dc.seed();
    let r = dc.radius_bound();
    let slack = env.slack(&seed, r);
    s.dc.reset(dc, near.owner)?;
    s.derr = None;
    s.dwall = None;
    if !env.periodic {
        // One image: the planes within reach of the ball (see `NearPlanes`).
        let reach = NearPlanes::reach(&seed, r, slack);
        for (ip, u) in near.u.iter().enumerate() {
            if NearPlanes::far(u, &seed, reach) {
                continue;
            }
            section_dual_one_image(t, env, dc, ip, &planes[ip], [0; 3], r, s, out)?;
        }
        return Ok(());
    }
    for (ip, pp) in planes.iter().enumerate() {
        for sh in images_near(env, &seed, r, slack, pp) {
            section_dual_one_image(t, env, dc, ip, pp, sh, r, s, out)?;
        }
    }
    Ok(())
}

/// The planes' numbers of the image filter of dual-form cells outside periodic domains, once per
/// visit: unit normal `n/|n|`, offset `d/|n|` and the bound `8u·|d/|n||` of their rounding's
/// effect. With them `|u·p − δ|` is within `8u(|p|₁ + |δ|)` of the exact distance of the seed
/// `p` from the plane: a plane that cuts a cell of radius ≤ `r` passes the test
/// `|u·p − δ| ≤ r + slack + 8u|p|₁ + 8u|δ|` (with any `slack ≥ 0`).
#[derive(Clone, Debug, Default)]
pub(crate) struct NearPlanes {
    u: Vec<[f64; 5]>,
    /// The visit's id for the canonical-position cache ([`CanonCache`]).
    owner: u64,
}

impl NearPlanes {
    pub(crate) fn new(planes: &[PreparedPlane]) -> NearPlanes {
        NearPlanes {
            u: planes
                .iter()
                .map(|pp| {
                    let n = pp.pl.n;
                    let un = pp.un;
                    let du = pp.pl.d / un;
                    [
                        n[0] / un,
                        n[1] / un,
                        n[2] / un,
                        du,
                        8.0 * predicates::U * du.abs(),
                    ]
                })
                .collect(),
            owner: canon_cache::new_owner(),
        }
    }

    /// The test's bound `r + slack + 8u|p|₁` for a ball of radius `r` around `seed`, without
    /// the plane's term.
    #[inline]
    fn reach(seed: &Vec3, r: f64, slack: f64) -> f64 {
        r + slack + 8.0 * predicates::U * (seed[0].abs() + seed[1].abs() + seed[2].abs())
    }

    /// Whether the plane of `u` is certainly farther than `reach` ([`NearPlanes::reach`]) from
    /// `seed`: rejected only when certainly farther (a NaN is kept, as in `near_unshifted`).
    #[inline]
    fn far(u: &[f64; 5], seed: &Vec3, reach: f64) -> bool {
        let dist = u[0] * seed[0] + u[1] * seed[1] + u[2] * seed[2] - u[3];
        dist.abs() > reach + u[4]
    }

    /// [`planes_may_cut_prepared`] of the same planes outside periodic domains by this test (no
    /// division per plane): `true` for every ball a plane cuts (so for every cell with a polygon,
    /// when `r` bounds its radius); a ball kept here and not there, or there and not here, is
    /// within rounding of a plane's reach and gives no polygon either way.
    /// With `reaches` (one per plane, or none), a plane near the ball must also pass its
    /// [`PlaneReach`] test (the nearest-seed distances along the plane).
    #[inline]
    fn may_cut_unshifted(
        &self,
        env: &SectionEnv,
        reaches: &[Option<PlaneReach>],
        seed: &Vec3,
        r: f64,
    ) -> bool {
        let reach = Self::reach(seed, r, env.slack(seed, r));
        self.u.iter().enumerate().any(|(ip, u)| {
            !Self::far(u, seed, reach)
                && reaches
                    .get(ip)
                    .and_then(Option::as_ref)
                    .is_none_or(|pr| pr.may_meet(seed, r))
        })
    }
}

/// [`section_one_image`] of a dual-form cell (`r`: its radius bound).
#[allow(clippy::too_many_arguments)]
fn section_dual_one_image(
    t: &Tessellation,
    env: &SectionEnv,
    dc: &DualCell<'_>,
    ip: usize,
    pp: &PreparedPlane,
    sh: [i32; 3],
    r: f64,
    s: &mut PlaneScratch,
    out: &mut CellSections,
) -> Result<()> {
    if let Some(p) = section_dual_image(env, dc, pp, sh, r, s)? {
        let wall = match s.dwall {
            Some(w) => w,
            None => {
                let w = dc.touches_wall();
                s.dwall = Some(w);
                w
            }
        };
        emit_polygon(t, env, ip, pp, p, wall, s, out);
    }
    Ok(())
}

/// No crossed edge ([`DualCache::edge_at`]). A section polygon has one crossed edge per crossed
/// face, so fewer than the cell's planes (< 2¹⁶ − 1: `u16` indices with `u16::MAX` reserved);
/// more crossed edges than that are reported as a polygon that is not one cycle.
const NO_EDGE: u16 = u16::MAX;

/// Per vertex of the dual-form cell being sectioned: its position in structure-of-arrays form
/// (the side tests), and its key and finished position, computed on first use.
#[derive(Debug, Default)]
struct DualCache {
    px: Vec<f64>,
    py: Vec<f64>,
    pz: Vec<f64>,
    /// Bit 0: `key[k]` is set; bit 1: `pos[k]` is set.
    flag: Vec<u8>,
    key: Vec<DualKey>,
    pos: Vec<Vec3>,
    /// Per local plane: the first crossed edge of the current image whose polygon side ends on
    /// it ([`NO_EDGE`] outside [`section_dual_image`]'s walk).
    edge_at: Vec<u16>,
    /// Per 64 vertices: those above the current plane, and those exactly on it.
    above: Vec<u64>,
    on: Vec<u64>,
    /// Canonical positions across the cells of one visit, and that visit's id.
    canon: CanonCache,
    owner: u64,
    /// Per local plane: its packed generator, 0 until needed; the own seed's (keys).
    pgen: Vec<u64>,
    own: u64,
}

impl DualCache {
    fn reset(&mut self, dc: &DualCell<'_>, owner: u64) -> Result<()> {
        self.owner = owner;
        self.own = dc.own_packed()?;
        self.pgen.clear();
        self.pgen.resize(dc.n_planes(), 0);
        let nv = dc.n_vertices();
        self.flag.clear();
        self.flag.resize(nv, 0);
        if self.key.len() < nv {
            self.key.resize(nv, DualKey::default());
            self.pos.resize(nv, [0.0; 3]);
        }
        self.px.clear();
        self.py.clear();
        self.pz.clear();
        self.px.extend(dc.rel_positions().map(|q| q[0]));
        self.py.extend(dc.rel_positions().map(|q| q[1]));
        self.pz.extend(dc.rel_positions().map(|q| q[2]));
        self.edge_at.clear();
        self.edge_at.resize(dc.n_planes(), NO_EDGE);
        Ok(())
    }

    /// Computes the key of vertex `k` if it is not known yet.
    #[inline(always)]
    fn ensure_key(&mut self, dc: &DualCell<'_>, k: usize) -> Result<()> {
        if self.flag[k] & 1 == 0 {
            self.compute_key(dc, k)?;
        }
        Ok(())
    }

    #[inline(never)]
    fn compute_key(&mut self, dc: &DualCell<'_>, k: usize) -> Result<()> {
        self.key[k] = dc.key_with(k, &mut self.pgen, self.own)?;
        self.flag[k] |= 1;
        Ok(())
    }

    /// The finished position of vertex `k` (absolute, unshifted).
    #[inline(always)]
    fn position(&mut self, dc: &DualCell<'_>, k: usize) -> Result<Vec3> {
        if self.flag[k] & 2 == 0 {
            self.compute_position(dc, k)?;
        }
        Ok(self.pos[k])
    }

    #[inline(never)]
    fn compute_position(&mut self, dc: &DualCell<'_>, k: usize) -> Result<()> {
        self.ensure_key(dc, k)?;
        let key = &self.key[k];
        let (v, q) = self
            .canon
            .get_or_compute(self.owner, key.packed(), || dc.canonical(key))?;
        self.pos[k] = dc.absolute(key, &v, &q);
        self.flag[k] |= 2;
        Ok(())
    }

    #[inline]
    fn is_above(&self, k: usize) -> bool {
        (self.above[k >> 6] >> (k & 63)) & 1 != 0
    }

    #[inline]
    fn is_on(&self, k: usize) -> bool {
        (self.on[k >> 6] >> (k & 63)) & 1 != 0
    }
}

/// [`section_image`] of a dual-form cell (`r`: its radius bound): the same polygon.
fn section_dual_image(
    env: &SectionEnv,
    dc: &DualCell<'_>,
    pp: &PreparedPlane,
    shift: [i32; 3],
    r: f64,
    s: &mut PlaneScratch,
) -> Result<Option<SectionPolygon>> {
    let pl = &pp.pl;
    let per = env.per;
    let nv = dc.n_vertices();
    let seed = dc.seed();
    let e = match s.derr {
        Some(e) => e,
        None => {
            let e = dc.position_error();
            s.derr = Some(e);
            e
        }
    };
    // The image's vertices are x = fl(c + pos) with c = fl(seed + fl(shift∘L)) (c = seed for
    // the unshifted image) and pos the clipping's cell-relative position: within `e` of the
    // exact vertex minus the seed, and |pos_a| ≤ r + e. `xmb` bounds |x_a|, |c_a| and
    // |(shift∘L)_a|; each of the (at most three) roundings is within u·xmb, so every x_a is
    // within `pos_err` of the exact image vertex, and the filter bound of the stored positions
    // applies (doubled, as in `section_image`, for the rounding of the bound itself).
    let (c, shm): (Vec3, f64) = if shift == [0; 3] {
        (seed, 0.0)
    } else {
        let shv: Vec3 = std::array::from_fn(|a| shift[a] as f64 * per[a]);
        (
            std::array::from_fn(|a| seed[a] + shv[a]),
            shv[0].abs().max(shv[1].abs()).max(shv[2].abs()),
        )
    };
    let amax = |v: &Vec3| v[0].abs().max(v[1].abs()).max(v[2].abs());
    let u = predicates::U;
    let xmb = (amax(&c) + amax(&seed) + shm + r + e) * (1.0 + 8.0 * u);
    let pos_err = e + 8.0 * u * xmb;
    let bound = 2.0 * predicates::stored_plane_filter_bound(pp.l1, pos_err, xmb, pl.d);
    let n = pl.n;
    let dcache = &mut s.dc;
    // Bit masks of the vertices certainly above and certainly below, from `n·x − d` of each
    // vertex (computed and compared in one pass, 64 vertices a word).
    let words = nv.div_ceil(64);
    dcache.above.clear();
    dcache.on.clear();
    dcache.on.resize(words, 0);
    let mut n_above = 0usize;
    let mut undecided = false;
    let (px, py, pz) = (&dcache.px[..nv], &dcache.py[..nv], &dcache.pz[..nv]);
    for ((cx, cy), cz) in px.chunks(64).zip(py.chunks(64)).zip(pz.chunks(64)) {
        let (mut a, mut b) = (0u64, 0u64);
        for (i, ((&x, &y), &z)) in cx.iter().zip(cy).zip(cz).enumerate() {
            let v = n[0] * (c[0] + x) + n[1] * (c[1] + y) + n[2] * (c[2] + z) - pl.d;
            a |= ((v > bound) as u64) << i;
            b |= ((v < -bound) as u64) << i;
        }
        let full = if cx.len() == 64 {
            u64::MAX
        } else {
            (1u64 << cx.len()) - 1
        };
        // Undecided: neither (|val| ≤ bound, or a NaN).
        undecided |= (a | b) != full;
        n_above += a.count_ones() as usize;
        dcache.above.push(a);
        if undecided {
            // Marked below for now (bit in `b` kept apart): decided below.
            dcache.on[dcache.above.len() - 1] = full & !(a | b);
        }
    }
    if undecided {
        // As `classify`: the exact predicate for the plane, then for its opposite. `on` holds
        // the undecided vertices on entry and those exactly on the plane on exit.
        for w in 0..words {
            let mut m = dcache.on[w];
            dcache.on[w] = 0;
            while m != 0 {
                let k = w * 64 + m.trailing_zeros() as usize;
                m &= m - 1;
                dcache.ensure_key(dc, k)?;
                let key = dcache.key[k];
                if dc.plane_side_shifted(&key, &n, pl.d, shift)? > 0 {
                    dcache.above[w] |= 1u64 << (k & 63);
                    n_above += 1;
                } else {
                    let neg = [-n[0], -n[1], -n[2]];
                    if dc.plane_side_shifted(&key, &neg, -pl.d, shift)? < 0 {
                        dcache.on[w] |= 1u64 << (k & 63);
                    }
                }
            }
        }
    }
    if n_above == 0 || n_above == nv {
        return Ok(None);
    }
    // Crossed edges, from the smaller side: from each vertex above to its neighbours below, or
    // from each vertex below to its neighbours above (the same edges; their order here does not
    // matter, the walk below orders them). The edge k → adj[r] runs along face t[r+1] in its
    // loop order and the other way along face t[r]: from a vertex k above, the polygon side on
    // face t[r+1] starts on it and the side on face t[r] ends on it; from a vertex k below, the
    // side on face t[r+1] ends on it and the side on face t[r] starts on it.
    // Written at `m` and kept when crossed (no branch per neighbour): at most 3 per vertex.
    if s.dedges.len() < 3 * nv {
        s.dedges.resize(3 * nv, (0, 0, 0, 0));
    }
    let mut m = 0usize;
    let from_below = 2 * n_above > nv;
    for w in 0..words {
        let mut bits = if from_below {
            let valid = if w + 1 < words || nv.is_multiple_of(64) {
                u64::MAX
            } else {
                (1u64 << (nv % 64)) - 1
            };
            !dcache.above[w] & valid
        } else {
            dcache.above[w]
        };
        while bits != 0 {
            let k = w * 64 + bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let (tk, adj) = dc.vertex(k);
            for rr in 0..3 {
                let j = adj[rr];
                let rn = if rr == 2 { 0 } else { rr + 1 };
                s.dedges[m] = if from_below {
                    (tk[rn], tk[rr], j, k as u16)
                } else {
                    (tk[rr], tk[rn], k as u16, j)
                };
                m += (dcache.is_above(j as usize) == from_below) as usize;
            }
        }
    }
    if m >= NO_EDGE as usize {
        return Err(Error::Internal(format!(
            "cell {}: section polygon is not one cycle",
            dc.id()
        )));
    }
    let dedges = &s.dedges[..m];
    // The polygon from the crossed face of smallest plane (the finished cell's first crossed
    // face), each side's end edge in turn: the order of `section_image`. The next edge is the
    // first one whose side ends on the face the current one's starts on (`edge_at`: per face,
    // the first such edge, filled backwards, emptied again below).
    let mut order = std::mem::take(&mut s.order);
    order.clear();
    let mut first = 0usize;
    for i in 1..m {
        first = if dedges[i].0 < dedges[first].0 {
            i
        } else {
            first
        };
    }
    let edge_at = &mut dcache.edge_at;
    for (i, e) in dedges.iter().enumerate().rev() {
        edge_at[e.0 as usize] = i as u16;
    }
    let mut cur = first;
    let mut open = false;
    for _ in 0..m {
        order.push(cur);
        let nx = edge_at[dedges[cur].1 as usize];
        if nx == NO_EDGE {
            open = true;
            break;
        }
        cur = nx as usize;
        if cur == first {
            break;
        }
    }
    for e in dedges {
        edge_at[e.0 as usize] = NO_EDGE;
    }
    if open {
        s.order = order;
        return Err(Error::Internal(format!(
            "cell {}: open section polygon",
            dc.id()
        )));
    }
    if order.len() != m || cur != first {
        s.order = order;
        return Err(Error::Internal(format!(
            "cell {}: section polygon is not one cycle",
            dc.id()
        )));
    }
    let mut verts = std::mem::take(&mut s.pv);
    let mut tags = std::mem::take(&mut s.pt);
    verts.clear();
    tags.clear();
    let shifted = |v: Vec3| -> Vec3 {
        if shift == [0; 3] {
            v
        } else {
            std::array::from_fn(|a| v[a] + shift[a] as f64 * per[a])
        }
    };
    // As `polygon_points`.
    let mut last_on: Option<u16> = None;
    let mut res = Ok(());
    for &i in &order {
        let (fend, fstart, a, below) = dedges[i];
        if undecided && dcache.is_on(below as usize) {
            if last_on == Some(below) {
                continue;
            }
            last_on = Some(below);
            match dcache.position(dc, below as usize) {
                Ok(v) => verts.push(shifted(v)),
                Err(e) => {
                    res = Err(e);
                    break;
                }
            }
            tags.push(PointTag::Vertex(below as u32));
            continue;
        }
        last_on = None;
        if let Err(e) = dcache
            .ensure_key(dc, a as usize)
            .and_then(|_| dcache.ensure_key(dc, below as usize))
        {
            res = Err(e);
            break;
        }
        let (p, q) = if dcache.key[a as usize].key() <= dcache.key[below as usize].key() {
            (a, below)
        } else {
            (below, a)
        };
        let (vp, vq) = match (
            dcache.position(dc, p as usize),
            dcache.position(dc, q as usize),
        ) {
            (Ok(vp), Ok(vq)) => (shifted(vp), shifted(vq)),
            (Err(e), _) | (_, Err(e)) => {
                res = Err(e);
                break;
            }
        };
        verts.push(edge_point(pl, &vp, &vq));
        tags.push(PointTag::Edge(dc.plane_key(fend), dc.plane_key(fstart)));
    }
    s.order = order;
    if let Err(e) = res {
        s.pv = verts;
        s.pt = tags;
        return Err(e);
    }
    drop_closing_repeat(&mut verts, &mut tags);
    if verts.len() >= 3 {
        Ok(Some(finish(&pp.unit, dc.id(), shift, verts, tags, false)))
    } else {
        s.pv = verts;
        s.pt = tags;
        Ok(None)
    }
}

/// Streams the sections of all reported cells by all planes, one cell at a time in id order:
/// `sink` receives each cell's polygons (possibly none). One pass over the cells.
///
/// # Errors
/// An invalid plane (see [`check_planes`]), errors of the cells, or of the sink.
pub fn visit_sections<S>(
    t: &Tessellation,
    planes: &[Plane],
    order: Order,
    mut sink: S,
) -> Result<()>
where
    S: FnMut(Vec<SectionPolygon>) -> Result<()>,
{
    // The polygons cross from the worker threads to the sink's thread as one flat record per
    // cell (three buffers instead of two per polygon).
    visit_sections_flat(t, planes, order, |f| sink(f.into_polys()))
}

/// Per-polygon numbers of a [`CellSections`] record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolygonMeta {
    /// Plane index.
    pub plane: usize,
    /// Cell (seed id).
    pub cell: u32,
    /// Periodic image of the cell.
    pub shift: [i32; 3],
    /// Area.
    pub area: f64,
    /// Perimeter.
    pub perimeter: f64,
    /// Boundary flag (see [`SectionPolygon::boundary`]).
    pub boundary: bool,
    /// Number of sides; the vertices are the next `n_sides` entries of the flat buffers.
    pub n_sides: usize,
}

/// The section polygons of one cell in flat buffers: cheap to stream between threads.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellSections {
    /// One entry per polygon, in order.
    pub meta: Vec<PolygonMeta>,
    /// The polygons' vertices, concatenated.
    pub vertices: Vec<Vec3>,
    /// The vertices' tags, concatenated.
    pub tags: Vec<PointTag>,
}

impl CellSections {
    /// An empty record with room for `polygons` polygons of up to eight sides.
    pub fn with_capacity(polygons: usize) -> CellSections {
        CellSections {
            meta: Vec::with_capacity(polygons),
            vertices: Vec::with_capacity(8 * polygons),
            tags: Vec::with_capacity(8 * polygons),
        }
    }

    /// Appends a polygon.
    pub fn push(&mut self, p: &SectionPolygon) {
        self.push_meta(p);
        self.vertices.extend_from_slice(&p.vertices);
        self.tags.extend_from_slice(&p.tags);
    }

    /// Appends a polygon's numbers only (a record of numbers: its vertices and tags are not
    /// kept, so [`CellSections::iter`] and [`CellSections::into_polys`] do not apply).
    fn push_meta(&mut self, p: &SectionPolygon) {
        self.meta.push(PolygonMeta {
            plane: p.plane,
            cell: p.cell,
            shift: p.shift,
            area: p.area,
            perimeter: p.perimeter,
            boundary: p.boundary,
            n_sides: p.vertices.len(),
        });
    }

    /// The polygons as (numbers, vertices, tags).
    pub fn iter(&self) -> impl Iterator<Item = (&PolygonMeta, &[Vec3], &[PointTag])> + '_ {
        let mut at = 0usize;
        self.meta.iter().map(move |m| {
            let r = at..at + m.n_sides;
            at += m.n_sides;
            (m, &self.vertices[r.clone()], &self.tags[r])
        })
    }

    /// Converts to [`SectionPolygon`]s.
    pub fn into_polys(self) -> Vec<SectionPolygon> {
        self.iter()
            .map(|(m, v, tg)| SectionPolygon {
                plane: m.plane,
                cell: m.cell,
                shift: m.shift,
                vertices: v.to_vec(),
                tags: tg.to_vec(),
                area: m.area,
                perimeter: m.perimeter,
                n_sides: m.n_sides,
                boundary: m.boundary,
            })
            .collect()
    }
}

/// Streams the sections of all reported cells as flat per-cell records (the fastest form:
/// no allocation per polygon). One pass over the cells.
///
/// # Errors
/// As [`visit_sections`].
pub fn visit_sections_flat<S>(
    t: &Tessellation,
    planes: &[Plane],
    order: Order,
    sink: S,
) -> Result<()>
where
    S: FnMut(CellSections) -> Result<()>,
{
    visit_section_records(t, planes, order, true, sink)
}

/// As [`visit_sections_flat`], handing each cell's polygons' numbers only (the same numbers,
/// bit for bit; none of the vertices): `sink` receives each cell's [`PolygonMeta`]s (possibly
/// none). For summaries and tables of numbers: the records crossing from the worker threads to
/// the sink's hold ~60 bytes a polygon instead of ~550.
///
/// # Errors
/// As [`visit_sections`].
pub fn visit_section_numbers<S>(
    t: &Tessellation,
    planes: &[Plane],
    order: Order,
    mut sink: S,
) -> Result<()>
where
    S: FnMut(&[PolygonMeta]) -> Result<()>,
{
    visit_section_records(t, planes, order, false, |r| sink(&r.meta))
}

/// The records of [`visit_sections_flat`] (`vertices`) or of [`visit_section_numbers`] (only
/// the `meta` of each record is filled).
fn visit_section_records<S>(
    t: &Tessellation,
    planes: &[Plane],
    order: Order,
    vertices: bool,
    mut sink: S,
) -> Result<()>
where
    S: FnMut(CellSections) -> Result<()>,
{
    check_planes(t, planes)?;
    // Planes built as literals get the rescaling of `Plane::new` (a no-op for the others).
    let planes = &planes
        .iter()
        .map(|p| Plane::new(p.n, p.d).map(|p| PreparedPlane::new(&p)))
        .collect::<Result<Vec<PreparedPlane>>>()?;
    let env = &SectionEnv {
        vertices,
        ..SectionEnv::new(t)
    };
    let near = &NearPlanes::new(planes);
    // Few planes in walls: the cells that may meet them, from the seeds near each plane (see
    // `PlaneReach`); the rest need no clipping. (Many planes reach most cells anyway.)
    let reaches: &Vec<Option<PlaneReach>> = &if !env.periodic
        && planes.len() <= MAX_REACH_PLANES
        && t.frame().is_identity()
        && !t.uses_kd_tree()
    {
        planes.iter().map(|pp| PlaneReach::new(t, &pp.pl)).collect()
    } else {
        Vec::new()
    };
    // Cells whose certified ball misses every plane (image) are not finished: they would give
    // no polygon (see `planes_may_cut`). Sections use the cells' combinatorics and positions
    // only: the kept cells are finished without their measures.
    // Non-degenerate cells are sectioned in their clipping's dual form (`section_dual_cell`:
    // the same polygons, without finishing the cell).
    // Many planes: clip a batch of cells, then section it (most cells are sectioned; each
    // phase's code stays in the instruction cache). Few planes: most cells are not clipped,
    // one cell at a time.
    let keep = |seed: &Vec3, r: f64| {
        if env.periodic {
            planes_may_cut_prepared(env, seed, r, planes)
        } else {
            near.may_cut_unshifted(env, reaches, seed, r)
        }
    };
    let map = |c: CellForm<'_>| {
        with_scratch(|s| {
            // Built in this thread's buffers, handed over in exact-size copies (none for a
            // cell without polygons).
            let mut out = std::mem::take(&mut s.out);
            out.meta.clear();
            out.vertices.clear();
            out.tags.clear();
            let res = match c {
                CellForm::Dual(dc) => section_dual_cell(t, env, near, &dc, planes, s, &mut out),
                CellForm::Skeleton(c) => section_cell_prepared(t, env, c, planes, s, &mut out),
            };
            let rec = res.map(|_| out.clone());
            s.out = out;
            rec
        })
    };
    let sink = |r: Option<Result<CellSections>>| match r {
        Some(r) => sink(r?),
        None => sink(CellSections::default()),
    };
    // Few planes whose slabs are known: only the seeds near them, chosen without any
    // per-cell work elsewhere (see `slab_candidates`).
    match slab_candidates(t, reaches) {
        Some(cands) => t.visit_dual_candidates(order, cands, keep, map, sink),
        None => t.visit_where_dual(
            &Selection::All,
            order,
            planes.len() > MAX_REACH_PLANES,
            keep,
            map,
            sink,
        ),
    }
}

/// The grid positions of the seeds whose cells may meet one of the planes of `reaches` (one
/// [`PlaneReach`] per plane), from the seeds in each plane's slab ([`PlaneReach::slab`]) and
/// its lattice test ([`PlaneReach::may_meet`] with the slab's half-width as the reach): every
/// cell with a polygon is among them. `None` when a plane has no test or no slab (then every
/// cell goes through the pre-clip filters), or without planes.
pub(crate) fn slab_candidates(
    t: &Tessellation,
    reaches: &[Option<PlaneReach>],
) -> Option<Vec<u32>> {
    use rayon::prelude::*;
    if reaches.is_empty() {
        return None;
    }
    let mut cands: Vec<u32> = Vec::new();
    let mut near: Vec<(u32, Vec3)> = Vec::new();
    for pr in reaches {
        let pr = pr.as_ref()?;
        let w = pr.slab()?;
        let (u, off) = pr.normal_offset();
        near.clear();
        t.for_each_seed_near_plane(&u, off, w, |k, p| {
            if pr.height(p).abs() <= w {
                near.push((k as u32, *p));
            }
        });
        cands.par_extend(
            near.par_iter()
                .with_min_len(256)
                .filter(|(_, p)| pr.may_meet(p, w))
                .map(|&(k, _)| k),
        );
    }
    cands.sort_unstable();
    cands.dedup();
    Some(cands)
}

/// Whether a cell with seed `seed`, all of whose points lie within `r` of it, may be cut by one
/// of `planes`: the image tests of [`section_cell_into`] with `r` in place of the radius of the
/// cell's vertices. When `r` bounds that radius, a `false` here means [`section_cell_into`]
/// tests no image, so the cell has no polygon.
pub fn planes_may_cut(t: &Tessellation, seed: &Vec3, r: f64, planes: &[Plane]) -> bool {
    let pps: Vec<PreparedPlane> = planes.iter().map(PreparedPlane::new).collect();
    planes_may_cut_prepared(&SectionEnv::new(t), seed, r, &pps)
}

/// [`planes_may_cut`] with the planes' and the domain's numbers computed by the caller.
pub(crate) fn planes_may_cut_prepared(
    env: &SectionEnv,
    seed: &Vec3,
    r: f64,
    planes: &[PreparedPlane],
) -> bool {
    let slack = env.slack(seed, r);
    if !env.periodic {
        return planes.iter().any(|pp| near_unshifted(seed, r, slack, pp));
    }
    planes
        .iter()
        .any(|pp| images_near(env, seed, r, slack, pp).next().is_some())
}

/// The test of [`images_near`] for the unshifted image (`seed + 0·L = seed`), on its own: the
/// only image outside periodic domains.
#[inline]
fn near_unshifted(seed: &Vec3, r: f64, slack: f64, pp: &PreparedPlane) -> bool {
    let dist = (dot(&pp.pl.n, seed) - pp.pl.d) / pp.un;
    // As `images_near`: rejected only when certainly farther (a NaN is kept).
    dist.abs() <= r + slack || dist.is_nan()
}

/// The periodic images (shifts) of a cell with seed `seed` and radius `r` that [`section_cell_into`]
/// sections with plane `pl`: all 27 for oblique planes or the 3 along the axis of an aligned one
/// (one without periodicity), those whose ball reaches the plane (and, for oblique planes in a
/// periodic box, the box), with a slack of 10⁻⁹ of the scale.
fn images_near<'a>(
    env: &'a SectionEnv,
    seed: &'a Vec3,
    r: f64,
    slack: f64,
    pp: &'a PreparedPlane,
) -> impl Iterator<Item = [i32; 3]> + 'a {
    let periodic = env.periodic;
    let per = env.per;
    let b = &env.bounds;
    let pl = &pp.pl;
    let un = pp.un;
    let axis = pp.axis;
    let n_sh = if periodic { 27 } else { 1 };
    (0..n_sh).filter_map(move |si| {
        let sh: [i32; 3] = if periodic {
            [si / 9 - 1, (si / 3) % 3 - 1, si % 3 - 1]
        } else {
            [0; 3]
        };
        if let Some(a) = axis {
            if periodic && (0..3).any(|k| k != a && sh[k] != 0) {
                return None;
            }
        }
        let c: Vec3 = std::array::from_fn(|k| seed[k] + sh[k] as f64 * per[k]);
        let dist = (dot(&pl.n, &c) - pl.d) / un;
        if dist.abs() > r + slack {
            return None;
        }
        if periodic
            && axis.is_none()
            && (0..3).any(|k| c[k] + r + slack < b.lo[k] || c[k] - r - slack > b.hi[k])
        {
            return None;
        }
        Some(sh)
    })
}

/// All section polygons of all planes, in cell-id order (within a cell: plane order).
///
/// # Errors
/// As [`visit_sections`].
pub fn section_planes(t: &Tessellation, planes: &[Plane]) -> Result<Vec<SectionPolygon>> {
    let mut out = Vec::new();
    visit_sections(t, planes, Order::Id, |v| {
        out.extend(v);
        Ok(())
    })?;
    Ok(out)
}

/// Summary statistics of plane sections.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct SectionSummary {
    /// Number of interior polygons (`boundary` false).
    pub polygons: usize,
    /// Total area of the interior polygons.
    pub total_area: f64,
    /// Mean number of sides of the interior polygons.
    pub mean_vertices: f64,
    /// Mean area of the interior polygons.
    pub mean_area: f64,
    /// Variance of area / mean area over the interior polygons (unbiased, n − 1).
    pub var_area_normalized: f64,
    /// Number of all polygons.
    pub polygons_all: usize,
    /// Total area of all polygons.
    pub total_area_all: f64,
    /// Mean number of sides of all polygons (under an amplify guard: all polygons of the cells
    /// of inner-box seeds, a selection by seed position that does not favour small polygons,
    /// unlike the interior-only mean).
    pub mean_vertices_all: f64,
}

/// Accumulates a [`SectionSummary`].
#[derive(Clone, Debug, Default)]
pub struct SummaryAcc {
    n: usize,
    sa: f64,
    sa2: f64,
    sv: f64,
    n_all: usize,
    sa_all: f64,
    sv_all: f64,
}

impl SummaryAcc {
    /// Adds a polygon.
    pub fn add(&mut self, p: &SectionPolygon) {
        self.add_numbers(p.area, p.n_sides, p.boundary);
    }

    /// Adds a polygon given by its numbers.
    pub fn add_meta(&mut self, m: &PolygonMeta) {
        self.add_numbers(m.area, m.n_sides, m.boundary);
    }

    fn add_numbers(&mut self, area: f64, n_sides: usize, boundary: bool) {
        self.n_all += 1;
        self.sa_all += area;
        self.sv_all += n_sides as f64;
        if !boundary {
            self.n += 1;
            self.sa += area;
            self.sa2 += area * area;
            self.sv += n_sides as f64;
        }
    }

    /// The summary.
    pub fn summary(&self) -> SectionSummary {
        let n = self.n as f64;
        let mean = if self.n > 0 { self.sa / n } else { f64::NAN };
        let var = if self.n > 1 {
            (self.sa2 - self.sa * self.sa / n) / (n - 1.0)
        } else {
            f64::NAN
        };
        SectionSummary {
            polygons: self.n,
            total_area: self.sa,
            mean_vertices: if self.n > 0 { self.sv / n } else { f64::NAN },
            mean_area: mean,
            var_area_normalized: var / (mean * mean),
            polygons_all: self.n_all,
            total_area_all: self.sa_all,
            mean_vertices_all: if self.n_all > 0 {
                self.sv_all / self.n_all as f64
            } else {
                f64::NAN
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prelude::*;

    /// The dual-form sections (`section_dual_cell`) are those of the finished cells, bit for
    /// bit, also for planes through vertices and faces of non-degenerate cells (seeds on a grid
    /// of eighths: bisectors through faces are exact planes, whose face vertices lie exactly on
    /// them and are corners of the polygons of the other cells at those vertices).
    /// The sections of a visit (dual-form cells, the canonical-position cache shared across
    /// cells, whose hits test builds check against a recomputation) are those of the finished
    /// cells, on Poisson seeds with walls, periodic and under an amplify guard.
    #[test]
    fn visit_sections_equal_finished_cell_sections() {
        for case in 0..3 {
            let inner = Domain::cube(12.0);
            let d = match case {
                0 => inner,
                1 => Domain::periodic([0.0; 3], [12.0; 3]),
                _ => inner
                    .with_amplify(crate::cells::Amplify::volume(1.2))
                    .unwrap(),
            };
            let seeds = SeedSet::poisson(1728, &d.bounds, 5).unwrap();
            let t = Tessellation::new(seeds, d).unwrap();
            let mut planes = random_triples(4, &analysis_box(&t), 3).unwrap();
            planes.push(Plane::new([0.3, -0.2, 0.9], 4.0).unwrap());
            let got = section_planes(&t, &planes).unwrap();
            let mut want = Vec::new();
            let mut s = PlaneScratch::default();
            for id in 0..t.len() as u32 {
                if t.is_reported(id) {
                    let c = t.cell(id).unwrap();
                    want.extend(section_cell_all(&t, &c, &planes, &mut s).unwrap());
                }
            }
            assert!(got.len() > 1000, "{} polygons", got.len());
            assert_eq!(format!("{got:?}"), format!("{want:?}"), "case {case}");
        }
    }

    #[test]
    fn dual_sections_equal_finished_cell_sections() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) % 128
        };
        let mut pts: Vec<Vec3> = Vec::new();
        while pts.len() < 500 {
            let p = [
                0.125 * next() as f64,
                0.125 * next() as f64,
                0.125 * next() as f64,
            ];
            if !pts.contains(&p) {
                pts.push(p);
            }
        }
        for periodic in [false, true] {
            let d = if periodic {
                Domain::periodic([0.0; 3], [16.0; 3])
            } else {
                Domain::walls([0.0; 3], [16.0; 3])
            };
            let t = Tessellation::from_points(&pts, d).unwrap();
            // Bisectors of seeds and their nearest neighbours (through a face of each), axis
            // planes, random triples.
            let mut planes = Vec::new();
            for a in pts.iter().take(12) {
                let b = pts
                    .iter()
                    .filter(|b| *b != a)
                    .min_by(|p, q| {
                        let dp = norm(&sub(p, a));
                        let dq = norm(&sub(q, a));
                        dp.partial_cmp(&dq).unwrap()
                    })
                    .unwrap();
                let n = sub(b, a);
                planes.push(Plane::new(n, 0.5 * (dot(b, b) - dot(a, a))).unwrap());
            }
            planes.push(Plane::axis(2, 8.0).unwrap());
            planes.push(Plane::axis(0, 4.0625).unwrap());
            planes.extend(random_triples(3, &d.bounds, 11).unwrap());
            let pps: Vec<PreparedPlane> = planes.iter().map(PreparedPlane::new).collect();
            let env = SectionEnv::new(&t);
            let mut dual: Vec<(u32, CellSections)> = Vec::new();
            let mut skeleton = 0usize;
            // One visit: the canonical-position cache is shared by the cells of a thread (its
            // hits are checked against a recomputation in test builds).
            let near = NearPlanes::new(&pps);
            t.visit_where_dual(
                &Selection::All,
                Order::Id,
                true,
                |_, _| true,
                |c| match c {
                    CellForm::Dual(dc) => {
                        // The keys from the packed planes are those of `DualCell::key`.
                        let (mut pgen, own) = (vec![0; dc.n_planes()], dc.own_packed().unwrap());
                        for k in 0..dc.n_vertices() {
                            let (a, b) = (dc.key(k).unwrap(), dc.key_with(k, &mut pgen, own));
                            assert_eq!(format!("{a:?}"), format!("{:?}", b.unwrap()));
                        }
                        let mut out = CellSections::default();
                        with_scratch(|s| {
                            section_dual_cell(&t, &env, &near, &dc, &pps, s, &mut out)
                        })
                        .unwrap();
                        Some((dc.id(), out))
                    }
                    CellForm::Skeleton(_) => None,
                },
                |r| {
                    match r {
                        Some(Some(x)) => dual.push(x),
                        _ => skeleton += 1,
                    }
                    Ok(())
                },
            )
            .unwrap();
            let (mut polys, mut on) = (0usize, 0usize);
            for (id, got) in &dual {
                let c = t.cell(*id).unwrap();
                let mut want = CellSections::default();
                let mut s = PlaneScratch::default();
                section_cell_prepared(&t, &env, &c, &pps, &mut s, &mut want).unwrap();
                // Debug formatting shows every bit of the numbers (and the sign of zeros).
                assert_eq!(format!("{got:?}"), format!("{want:?}"), "cell {id}");
                polys += got.meta.len();
                on += got
                    .tags
                    .iter()
                    .filter(|g| matches!(g, PointTag::Vertex(_)))
                    .count();
            }
            assert!(
                dual.len() > 400,
                "{} dual cells, {skeleton} others",
                dual.len()
            );
            assert!(
                polys > 500 && on > 10,
                "{polys} polygons, {on} vertices on planes"
            );
        }
    }

    /// The f64 filter of `classify` never disagrees with the exact predicate, also for planes
    /// through vertices; the translated test equals the untranslated one on a translated plane.
    #[test]
    fn filter_agrees_with_exact_predicate() {
        for periodic in [false, true] {
            let d = if periodic {
                Domain::periodic([0.0; 3], [1.0; 3])
            } else {
                Domain::cube(1.0)
            };
            let t = Tessellation::new(SeedSet::poisson(60, &d.bounds, 4).unwrap(), d).unwrap();
            let lmax = 2.0;
            for id in 0..20u32 {
                let c = t.cell(id).unwrap();
                let mut planes = random_triples(2, &d.bounds, id as u64).unwrap();
                // Planes through a vertex of the cell (in f64 these are within rounding of it).
                let v = c.vertices[0];
                planes.push(Plane::through([0.3, 0.5, -0.2], &v).unwrap());
                planes.push(Plane::axis(2, v[2]).unwrap());
                for pl in &planes {
                    for k in 0..c.n_vertices() {
                        let (s, on) = classify(&t, &c, k, pl, [0; 3], lmax).unwrap();
                        let e = t.vertex_plane_side(&c, k, &pl.n, pl.d).unwrap();
                        assert_eq!(s, e);
                        if on {
                            assert!((dot(&pl.n, &c.vertices[k]) - pl.d).abs() < 1e-14);
                        }
                    }
                }
                // Axis plane z = 0.5 vs the image translated by one period: z + 1 > 1.5.
                for k in 0..c.n_vertices() {
                    let a = t
                        .vertex_plane_side_shifted(&c, k, &[0.0, 0.0, 1.0], 1.5, [0, 0, 1])
                        .unwrap();
                    let b = t.vertex_plane_side(&c, k, &[0.0, 0.0, 1.0], 0.5).unwrap();
                    assert_eq!(a, b);
                }
            }
        }
    }
}
