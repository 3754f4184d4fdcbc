//! Sphere sections (V_s(2,3)): the part of a sphere inside each Voronoi cell.
//!
//! Each face plane of a cell cuts the sphere in a circle; the part of the sphere inside the cell
//! is a spherical region bounded by arcs of those circles, between the points where the sphere
//! crosses the cell's edges.
//!
//! **Topology is exact** ([`crate::geom::sphere_predicates`]), with the same model as the cells
//! and the plane sections: which cell vertices are inside the sphere, which edges it crosses
//! (once, or twice for an edge with both ends outside), which faces hold a whole circle and
//! whether the sphere lies wholly inside a cell are signs of polynomials in the input numbers
//! (the exact vertices of the tessellation, the sphere's centre and radius), decided by a
//! certified `f64` filter and an exact expansion fallback. Ties are broken by one symbolic
//! perturbation of the sphere, **its radius shrunk by an infinitesimal amount** (`R² → R² − ε`):
//! a vertex exactly on the sphere is outside, an edge or a face plane exactly tangent to it does
//! not meet it. Every cell sharing a vertex, edge or face gets the same answers, so the arcs of
//! neighbouring cells are the same arcs (each arc on a face between two cells belongs to both
//! regions, reversed) and the regions tile the sphere, also for lattices and for spheres through
//! vertices, tangent to edges or faces, or centred on seeds, vertices or faces. (A cell the
//! sphere only touches from inside — the ball containing it, its vertices on the sphere — keeps
//! infinitesimal regions of solid angle 0 there, so that its neighbours' arcs have their twins.)
//!
//! The arcs of a face lie between its crossings: walking the face loop counter-clockwise (seen
//! from outside the cell), the sphere's crossings alternate between exits (the loop leaves the
//! ball) and entries; the region's arc on that face runs from each entry clockwise about the
//! face's outward normal back to the exit before it (the region on the left seen from outside the
//! sphere), and continues on the face across that exit's edge. An arc's angular span is the angle
//! the face loop sweeps about the circle's centre between the two crossings (the arc and that
//! part of the loop, outside the disk, enclose no point of the disk), a sum of angles each in
//! (−π, π), robust also for arcs of zero length.
//!
//! **The solid angle** needs no loop orientation, components or spans: for any point `c` and
//! convex cell `C`, `Ω(S ∩ C) = Σ_faces Ω̃_f(face_f ∖ D_f)`, the signed solid angle seen from
//! the centre of the part of each face outside the disk `D_f` where the face plane cuts the ball
//! (directions from `c` reach the sphere inside `C` exactly when the ray leaves `C` beyond the
//! sphere). Each term is a sum over the face's edges of Van Oosterom–Strackee triangle solid
//! angles from the disk's centre and sectors `sgn(δ)(1 − |δ|/R)·φ`, continuous in all inputs
//! (also for the centre on a face plane), so ΣΩ = 4π to rounding (~1e-13). The area is `R² Ω`.
//!
//! Numerical contract: topology exact for spheres of radius at least [`MIN_RELATIVE_RADIUS`] of
//! the domain side (given in user units and mapped into the tessellation's frame with one
//! rounding per number: see [`crate::geom::Similarity`]); positions, spans and solid angles are
//! `f64` constructions.
//!
//! ```
//! use vorocosm::prelude::*;
//! use vorocosm::sections::sphere::{section_spheres, Sphere};
//! let d = Domain::cube(1.0);
//! let t = Tessellation::new(SeedSet::poisson(200, &d.bounds, 3).unwrap(), d).unwrap();
//! let s = Sphere::new([0.5, 0.5, 0.5], 0.3).unwrap();
//! let regions = section_spheres(&t, &[s]).unwrap();
//! let omega: f64 = regions.iter().map(|r| r.solid_angle).sum();
//! assert!((omega - 4.0 * std::f64::consts::PI).abs() < 1e-10);
//! ```

use super::plane::{basis, cell_radius, coordinate_reach, stored_position_error};
use crate::cells::{Cell, GenKey, Order, Selection, Tessellation};
use crate::error::{Error, Result};
use crate::geom::predicates::{PlaneSrc, XPlane, U};
use crate::geom::sphere_predicates::{
    bisector_distance, centre_inside, centre_inside_filtered, centred_vertex, edge_meets,
    foot_inside, plane_meets, plane_meets_filtered, segment_meets_filtered, vertex_inside,
    vertex_inside_filtered, CPlane, XBall,
};
use crate::geom::{add, cross, dot, norm, scale, sub, Expansion, Vec3};
use std::f64::consts::{PI, TAU};

/// A sphere (centre, radius).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sphere {
    /// Centre.
    pub c: Vec3,
    /// Radius (> 0).
    pub r: f64,
}

impl Sphere {
    /// The sphere of centre `c` and radius `r`.
    ///
    /// # Errors
    /// Non-finite input or `r ≤ 0`.
    pub fn new(c: Vec3, r: f64) -> Result<Sphere> {
        if !(c.iter().all(|x| x.is_finite()) && r.is_finite() && r > 0.0) {
            return Err(Error::param(
                "sphere",
                format!("needs a finite centre and a positive radius, got {c:?}, {r}"),
            ));
        }
        Ok(Sphere { c, r })
    }
}

/// An arc of a boundary loop: part of the circle where the face plane with generator `face`
/// cuts the sphere, traversed with the region on the left (seen from outside).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arc {
    /// Generator of the face (neighbour seed id and periodic shift, or wall id < 0).
    pub face: GenKey,
    /// Outward unit normal of the face plane (the circle's axis).
    pub axis: Vec3,
    /// Centre of the circle (absolute).
    pub center: Vec3,
    /// Radius of the circle.
    pub radius: f64,
    /// In-plane basis: points are `center + radius (cos θ e1 + sin θ e2)`, `e1 × e2 = axis`.
    pub e1: Vec3,
    /// Second basis vector.
    pub e2: Vec3,
    /// Start angle; the arc runs with decreasing θ from `theta0` to `theta0 − span`.
    pub theta0: f64,
    /// Angular extent (0, 2π]; 2π for a whole circle.
    pub span: f64,
}

impl Arc {
    /// The point at parameter `θ`.
    pub fn point(&self, theta: f64) -> Vec3 {
        add(
            &self.center,
            &add(
                &scale(&self.e1, self.radius * theta.cos()),
                &scale(&self.e2, self.radius * theta.sin()),
            ),
        )
    }

    /// `n + 1` points along the arc, start to end.
    pub fn polyline(&self, n: usize) -> Vec<Vec3> {
        (0..=n)
            .map(|i| self.point(self.theta0 - self.span * i as f64 / n as f64))
            .collect()
    }
}

/// The part of one sphere inside one cell (image). `loops` are the boundary loops, each arc
/// with the region on its left seen from outside the sphere.
#[derive(Clone, Debug, PartialEq)]
pub struct SphereRegion {
    /// Index of the sphere.
    pub sphere: usize,
    /// Cell (seed id).
    pub cell: u32,
    /// Periodic image of the cell.
    pub shift: [i32; 3],
    /// Solid angle about the sphere's centre (sr).
    pub solid_angle: f64,
    /// Area `R² Ω`.
    pub area: f64,
    /// Boundary loops (empty when the whole sphere is inside the cell).
    pub loops: Vec<Vec<Arc>>,
}

impl SphereRegion {
    /// Number of arcs.
    pub fn n_arcs(&self) -> usize {
        self.loops.iter().map(|l| l.len()).sum()
    }

    /// The boundary as polylines in (longitude, latitude) radians about the sphere's centre, one
    /// per arc (so that plots show cusps where arcs meet), for Hammer–Aitoff maps.
    pub fn arcs_lonlat(&self, sphere: &Sphere, points_per_turn: usize) -> Vec<Vec<(f64, f64)>> {
        let mut out = Vec::new();
        for l in &self.loops {
            for a in l {
                let n = ((a.span / TAU) * points_per_turn as f64).ceil().max(2.0) as usize;
                out.push(
                    a.polyline(n)
                        .iter()
                        .map(|p| lonlat(&sub(p, &sphere.c)))
                        .collect(),
                );
            }
        }
        out
    }
}

/// (longitude, latitude) in radians of a direction.
pub fn lonlat(z: &Vec3) -> (f64, f64) {
    let r = norm(z);
    (z[1].atan2(z[0]), (z[2] / r).clamp(-1.0, 1.0).asin())
}

/// The Hammer–Aitoff projection of (longitude, latitude) in radians:
/// `x = 2√2 cos φ sin(λ/2) / √(1 + cos φ cos(λ/2))`, `y = √2 sin φ / √(1 + cos φ cos(λ/2))`;
/// the whole sphere maps into the ellipse `x²/8 + y²/2 ≤ 1`.
///
/// ```
/// use vorocosm::sections::sphere::hammer_aitoff;
/// let (x, y) = hammer_aitoff(std::f64::consts::PI, 0.0);
/// assert!((x - 2.0 * 2f64.sqrt()).abs() < 1e-15 && y == 0.0);
/// ```
pub fn hammer_aitoff(lon: f64, lat: f64) -> (f64, f64) {
    let c = lat.cos();
    let d = (1.0 + c * (0.5 * lon).cos()).sqrt();
    let s2 = std::f64::consts::SQRT_2;
    (2.0 * s2 * c * (0.5 * lon).sin() / d, s2 * lat.sin() / d)
}

/// A sphere prepared for the exact tests of a tessellation: its centre and radius mapped into
/// the tessellation's frame (one correct rounding each; the identity frame keeps them), the
/// exact ball in centred, scaled coordinates, and the bounds (user units) on how far the mapped
/// sphere is from the user's, for the filters.
struct Prepared {
    user: Sphere,
    /// Centre in frame coordinates.
    cf: Vec3,
    ball: XBall,
    err_c: f64,
    err_r: f64,
    /// Skip every filter (tests: the filtered and the exact-only answers must agree).
    exact_only: bool,
}

impl Prepared {
    fn new(t: &Tessellation, s: &Sphere) -> Prepared {
        let fr = t.frame();
        let cf = fr.point_to_frame(&s.c);
        let rf = fr.length_to_frame(s.r);
        // Power-of-two scale: the predicates' polynomials are homogeneous in lengths, so this
        // keeps their magnitudes near 1 without changing a sign.
        let sigma = if rf > 0.0 && rf.is_finite() {
            crate::geom::mul_pow2(1.0, -crate::geom::exponent(rf))
        } else {
            1.0
        };
        let (err_c, err_r) = if fr.is_identity() {
            (0.0, 0.0)
        } else {
            let o = fr.origin();
            let m = (0..3).fold(0.0f64, |m, k| m.max(s.c[k].abs() + o[k].abs()));
            (8.0 * U * m, 8.0 * U * s.r)
        };
        Prepared {
            user: *s,
            cf,
            ball: XBall::new(rf, sigma),
            err_c,
            err_r,
            exact_only: false,
        }
    }
}

/// The exact data of one cell image, computed on demand (filters decide most signs).
struct ExactCell<'a> {
    t: &'a Tessellation,
    cell: &'a Cell,
    shift: [i32; 3],
    sp: &'a Prepared,
    verts: Vec<Option<[Expansion; 4]>>,
    planes: Vec<Option<CPlane>>,
}

impl ExactCell<'_> {
    fn vertex(&mut self, k: usize) -> Result<&[Expansion; 4]> {
        if self.verts[k].is_none() {
            let vf = self.t.vertex_frame(self.cell, k, self.shift)?;
            let o_rel: [Expansion; 3] =
                std::array::from_fn(|a| vf.origin[a].sub(&Expansion::from_f64(self.sp.cf[a])));
            let [a, b, c] = &vf.planes;
            self.verts[k] = Some(centred_vertex([a, b, c], &o_rel, &self.sp.ball));
        }
        self.verts[k]
            .as_ref()
            .ok_or_else(|| Error::Internal("vertex cache".into()))
    }

    fn plane(&mut self, f: usize) -> Result<&CPlane> {
        if self.planes[f].is_none() {
            let t = self.t;
            let fd = t.frame_domain();
            let per = fd.period();
            let p = t.seed_in_frame(self.cell.id);
            let face = &self.cell.faces[f];
            let src = if face.neighbor >= 0 {
                PlaneSrc::Bisector {
                    q: t.seed_in_frame(face.neighbor as u32),
                    shift: face.shift,
                }
            } else {
                let w = (-face.neighbor - 1) as usize;
                let (axis, upper) = (w / 2, w % 2 == 1);
                PlaneSrc::Wall {
                    axis,
                    upper,
                    w: if upper {
                        fd.bounds.hi[axis]
                    } else {
                        fd.bounds.lo[axis]
                    },
                }
            };
            let x = XPlane::new(&src, &p, &per);
            // c − (p + shift∘L), exactly.
            let c_rel: [Expansion; 3] = std::array::from_fn(|a| {
                Expansion::diff2(self.sp.cf[a], p[a])
                    .sub(&Expansion::product2(self.shift[a] as f64, per[a]))
            });
            self.planes[f] = Some(CPlane::new(&x, &c_rel, &self.sp.ball));
        }
        self.planes[f]
            .as_ref()
            .ok_or_else(|| Error::Internal("plane cache".into()))
    }
}

/// A crossing of the sphere with a cell edge: the edge's end points (cell vertex indices, the
/// one with the smaller key first) and which crossing along it (0 or 1, from the first).
type CrossingId = (u32, u32, u8);

#[derive(Clone, Copy, Debug, PartialEq)]
enum Event {
    /// The face loop leaves the ball here.
    Exit,
    /// The face loop enters the ball here.
    Entry,
}

/// An arc of a face circle: from `start` (an entry of the face loop) clockwise about the face's
/// outward normal to `end` (the exit before it), i.e. with the region on the left seen from
/// outside the sphere; `chain` are the face vertices from `end` counter-clockwise to `start`.
struct RawArc {
    face: usize,
    start: Option<CrossingId>,
    end: Option<CrossingId>,
    chain: Vec<u32>,
}

/// The region of `sphere` inside the image `cell + shift∘L`, or `None` when they do not meet.
///
/// Topology is exact (see the module docs): which vertices are inside, which edges the sphere
/// crosses, which faces hold a whole circle and how the arcs link into loops are decided by
/// exact predicates with the sphere shrunk by an infinitesimal amount; positions, spans and the
/// solid angle are `f64` constructions.
///
/// # Errors
/// A malformed cell (never expected).
pub fn sphere_cell(
    t: &Tessellation,
    cell: &Cell,
    sphere: &Sphere,
    shift: [i32; 3],
) -> Result<Option<SphereRegion>> {
    let sp = Prepared::new(t, sphere);
    sphere_cell_prepared(t, cell, &sp, shift)
}

fn sphere_cell_prepared(
    t: &Tessellation,
    cell: &Cell,
    sp: &Prepared,
    shift: [i32; 3],
) -> Result<Option<SphereRegion>> {
    let c = sp.user.c;
    let rho = sp.user.r;
    let per = t.domain().period();
    let sh: Vec3 = std::array::from_fn(|k| shift[k] as f64 * per[k]);
    let verts: Vec<Vec3> = cell.vertices.iter().map(|v| add(v, &sh)).collect();
    let nv = verts.len();
    let nf = cell.n_faces();
    let mut ex = ExactCell {
        t,
        cell,
        shift,
        sp,
        verts: vec![None; nv],
        planes: vec![None; nf],
    };
    // Error bounds of the stored positions (the plane sections' bound).
    let lmax = coordinate_reach(t);
    let sm = cell.seed.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let pos_err = |x: &Vec3| {
        let xm = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        stored_position_error(xm, sm, lmax)
    };
    let errs: Vec<f64> = verts.iter().map(pos_err).collect();
    // The signed distance (user units) from a point `x` (known to within `e_x` per coordinate)
    // to face f's plane, positive on the cell's side, with a certified bound, and the face's
    // unit normal with a bound on its error: from the seeds (bisectors) or the wall. User seeds
    // are within 4u(|x| + lmax) of the exact frame seeds mapped back; images add the rounding of
    // the shift.
    let p_img = add(&cell.seed, &sh);
    let e_of = |x: &Vec3| 8.0 * U * (x.iter().fold(0.0f64, |m, v| m.max(v.abs())) + 3.0 * lmax);
    let e_p = e_of(&p_img);
    let dist_to = |f: usize, x: &Vec3, e_x: f64| -> Option<(f64, f64, Vec3, f64)> {
        let face = &cell.faces[f];
        if face.neighbor >= 0 {
            let q = t.seed(face.neighbor as u32);
            let q_img: Vec3 =
                std::array::from_fn(|k| q[k] + (shift[k] + face.shift[k]) as f64 * per[k]);
            let n = sub(&q_img, &p_img);
            let w = sub(x, &p_img);
            let nm = n.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let wm = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let e_n = e_p + e_of(&q_img) + U * nm;
            let (d, b) = bisector_distance(&n, &w, e_n, e_x + e_p + U * wm)?;
            let ln = norm(&n);
            Some((d, b, scale(&n, 1.0 / ln), 4.0 * e_n / ln + 4.0 * U))
        } else {
            let wi = (-face.neighbor - 1) as usize;
            let (axis, upper) = (wi / 2, wi % 2 == 1);
            let bx = &t.domain().bounds;
            let mut nh = [0.0; 3];
            let (wall, delta) = if upper {
                nh[axis] = 1.0;
                (bx.hi[axis], bx.hi[axis] - x[axis])
            } else {
                nh[axis] = -1.0;
                (bx.lo[axis], x[axis] - bx.lo[axis])
            };
            let bound = 2.0 * (4.0 * U * lmax + e_x + 2.0 * U * (wall.abs() + x[axis].abs()));
            Some((delta, bound, nh, 0.0))
        }
    };
    let face_delta = |f: usize| dist_to(f, &c, sp.err_c).map(|x| (x.0, x.1));
    // Filter of `foot_inside(f, g)`: the foot F = c + δ_f n̂_f of the centre on face f's plane,
    // strictly inside face g's half-space.
    let foot_in = |f: usize, g: usize| -> Option<bool> {
        let (d, b, nh, e_nh) = dist_to(f, &c, sp.err_c)?;
        let foot = add(&c, &scale(&nh, d));
        let fm = foot.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let e_f = sp.err_c + b + d.abs() * e_nh + 4.0 * U * fm;
        let (dg, bg, _, _) = dist_to(g, &foot, e_f)?;
        centre_inside_filtered(dg, bg)
    };
    // 1. Vertices inside the (shrunk) sphere.
    let mut inside = vec![false; nv];
    for k in 0..nv {
        let filtered = vertex_inside_filtered(&verts[k], &c, rho, errs[k], sp.err_c, sp.err_r);
        inside[k] = match filtered.filter(|_| !sp.exact_only) {
            Some(s) => s,
            None => vertex_inside(ex.vertex(k)?, &sp.ball),
        };
    }
    // Directed edge → face, for the face across an edge.
    let mut dir: Vec<(u32, u32, u32)> = Vec::with_capacity(cell.face_verts.len());
    for f in 0..nf {
        let l = cell.face_vertices(f);
        for i in 0..l.len() {
            dir.push((l[i], l[(i + 1) % l.len()], f as u32));
        }
    }
    dir.sort_unstable();
    let face_across = |a: u32, b: u32| -> Result<usize> {
        match dir.binary_search_by(|e| (e.0, e.1).cmp(&(b, a))) {
            Ok(i) => Ok(dir[i].2 as usize),
            Err(_) => Err(Error::Internal(format!(
                "cell {}: edge ({a},{b}) has no twin face",
                cell.id
            ))),
        }
    };
    // Canonical order of an edge's end points (by first vertex key, as plane sections do).
    let ordered = |a: u32, b: u32| {
        if cell.vertex_keys(a as usize)[0] <= cell.vertex_keys(b as usize)[0] {
            (a, b)
        } else {
            (b, a)
        }
    };
    // 2. Crossings per edge: 1 where the ends differ, 0 or 2 where both are outside.
    let mut ncross: Vec<((u32, u32), u8)> = Vec::new();
    let mut count = |ex: &mut ExactCell, a: u32, b: u32, f: usize| -> Result<u8> {
        let (p, q) = ordered(a, b);
        if let Some(x) = ncross.iter().find(|x| x.0 == (p, q)) {
            return Ok(x.1);
        }
        let (ia, ib) = (inside[a as usize], inside[b as usize]);
        let n = if ia != ib {
            1
        } else if ia {
            0
        } else {
            let err = errs[a as usize].max(errs[b as usize]);
            let (va, vb) = (&verts[a as usize], &verts[b as usize]);
            let filtered = segment_meets_filtered(va, vb, &c, rho, err, sp.err_c, sp.err_r);
            let meets = match filtered.filter(|_| !sp.exact_only) {
                Some(m) => m,
                None => {
                    let g = face_across(a, b)?;
                    let pf = ex.plane(f)?.clone();
                    let pg = ex.plane(g)?.clone();
                    let ha = ex.vertex(a as usize)?.clone();
                    let hb = ex.vertex(b as usize)?.clone();
                    edge_meets(&pf, &pg, &ha, &hb, &sp.ball)
                }
            };
            if meets {
                2
            } else {
                0
            }
        };
        ncross.push(((p, q), n));
        Ok(n)
    };
    // 3. Events of each face loop (counter-clockwise from outside), and its arcs.
    let mut arcs: Vec<RawArc> = Vec::new();
    let mut any_event = false;
    for f in 0..nf {
        let l = cell.face_vertices(f);
        let m = l.len();
        // (event, crossing, index of the edge in the loop)
        let mut ev: Vec<(Event, CrossingId, usize)> = Vec::new();
        for i in 0..m {
            let (a, b) = (l[i], l[(i + 1) % m]);
            let n = count(&mut ex, a, b, f)?;
            let (p, q) = ordered(a, b);
            match n {
                1 => {
                    let e = if inside[a as usize] {
                        Event::Exit
                    } else {
                        Event::Entry
                    };
                    ev.push((e, (p, q, 0), i));
                }
                2 => {
                    // Entry first along a → b.
                    let (first, second) = if a == p { (0, 1) } else { (1, 0) };
                    ev.push((Event::Entry, (p, q, first), i));
                    ev.push((Event::Exit, (p, q, second), i));
                }
                _ => {}
            }
        }
        if ev.is_empty() {
            // A whole circle of this face inside the polygon (the polygon's boundary misses
            // the ball): the plane meets the sphere and the circle's centre is inside.
            if l.iter().any(|&k| inside[k as usize]) {
                continue;
            }
            let meets = match face_delta(f)
                .and_then(|(d, b)| plane_meets_filtered(d, b, rho, sp.err_r))
                .filter(|_| !sp.exact_only)
            {
                Some(m) => m,
                None => plane_meets(ex.plane(f)?, &sp.ball),
            };
            if !meets {
                continue;
            }
            let mut centre_in = true;
            for i in 0..m {
                let g = face_across(l[i], l[(i + 1) % m])?;
                let inside_g = match foot_in(f, g).filter(|_| !sp.exact_only) {
                    Some(x) => x,
                    None => {
                        let pf = ex.plane(f)?.clone();
                        foot_inside(&pf, ex.plane(g)?)
                    }
                };
                if !inside_g {
                    centre_in = false;
                    break;
                }
            }
            if centre_in {
                arcs.push(RawArc {
                    face: f,
                    start: None,
                    end: None,
                    chain: Vec::new(),
                });
            }
            continue;
        }
        any_event = true;
        let k = ev.len();
        for j in 0..k {
            if ev[j].0 == ev[(j + 1) % k].0 {
                return Err(Error::Internal(format!(
                    "cell {}: face {f}: sphere crossings do not alternate",
                    cell.id
                )));
            }
        }
        for j in 0..k {
            if ev[j].0 != Event::Entry {
                continue;
            }
            let x = ev[(j + k - 1) % k];
            let (ix, ie) = (x.2, ev[j].2);
            let nchain = (ie + m - ix - 1) % m + 1;
            let chain = (0..nchain).map(|s| l[(ix + 1 + s) % m]).collect();
            arcs.push(RawArc {
                face: f,
                start: Some(ev[j].1),
                end: Some(x.1),
                chain,
            });
        }
    }
    let make = |loops: Vec<Vec<Arc>>, omega: f64| SphereRegion {
        sphere: 0,
        cell: cell.id,
        shift,
        solid_angle: omega,
        area: rho * rho * omega,
        loops,
    };
    if arcs.is_empty() {
        if any_event {
            return Err(Error::Internal(format!(
                "cell {}: sphere crossings without arcs",
                cell.id
            )));
        }
        // The sphere misses the boundary: it is wholly inside the cell (the centre inside and
        // the cell not inside the ball) or wholly outside.
        if inside.iter().any(|&x| x) {
            return Ok(None);
        }
        for f in 0..nf {
            let inside_f = match face_delta(f)
                .and_then(|(d, b)| centre_inside_filtered(d, b))
                .filter(|_| !sp.exact_only)
            {
                Some(x) => x,
                None => centre_inside(ex.plane(f)?),
            };
            if !inside_f {
                return Ok(None);
            }
        }
        return Ok(Some(make(Vec::new(), 4.0 * PI)));
    }
    // 4. Crossing points (f64) from the edge's end points in canonical order.
    let mut points: Vec<(CrossingId, Vec3)> = Vec::new();
    for &((p, q), n) in &ncross {
        if n == 0 {
            continue;
        }
        let (vp, vq) = (verts[p as usize], verts[q as usize]);
        let ts = edge_roots(&vp, &vq, &c, rho, n, inside[p as usize]);
        for (j, tt) in ts.iter().take(n as usize).enumerate() {
            let d = sub(&vq, &vp);
            points.push(((p, q, j as u8), add(&vp, &scale(&d, *tt))));
        }
    }
    let point = |id: &CrossingId| -> Result<Vec3> {
        points
            .iter()
            .find(|x| x.0 == *id)
            .map(|x| x.1)
            .ok_or_else(|| Error::Internal(format!("cell {}: missing crossing", cell.id)))
    };
    // 5. Face circles and arcs.
    let circle = |f: usize| {
        let face = &cell.faces[f];
        let nh = face.normal;
        let l = cell.face_vertices(f);
        let delta = l
            .iter()
            .map(|&k| dot(&nh, &sub(&verts[k as usize], &c)))
            .sum::<f64>()
            / l.len() as f64;
        let center = add(&c, &scale(&nh, delta));
        let radius = (rho * rho - delta * delta).max(0.0).sqrt();
        let (e1, e2) = basis(&nh);
        (face, nh, center, radius, e1, e2)
    };
    let mut out_arcs: Vec<Arc> = Vec::with_capacity(arcs.len());
    for a in &arcs {
        let (face, nh, center, radius, e1, e2) = circle(a.face);
        let (theta0, span) = match (a.start, a.end) {
            (Some(s), Some(e)) => {
                let ps = point(&s)?;
                let pe = point(&e)?;
                let w = sub(&ps, &center);
                let theta0 = dot(&w, &e2).atan2(dot(&w, &e1));
                // The arc's counter-clockwise sweep from `end` to `start` equals the chain's
                // (the closed curve arc + reversed chain winds zero times about the centre).
                let mut pts = vec![pe];
                pts.extend(a.chain.iter().map(|&k| verts[k as usize]));
                pts.push(ps);
                let mut sw = 0.0;
                for wp in pts.windows(2) {
                    let (u, v) = (sub(&wp[0], &center), sub(&wp[1], &center));
                    sw += dot(&nh, &cross(&u, &v)).atan2(dot(&u, &v));
                }
                (theta0, sw.clamp(0.0, TAU))
            }
            _ => (0.0, TAU),
        };
        out_arcs.push(Arc {
            face: (face.neighbor, face.shift),
            axis: nh,
            center,
            radius,
            e1,
            e2,
            theta0,
            span,
        });
    }
    // 6. Loops: an arc ends at an exit of its face, which is an entry of the face across.
    let mut used = vec![false; arcs.len()];
    let mut loops: Vec<Vec<Arc>> = Vec::new();
    for s in 0..arcs.len() {
        if used[s] {
            continue;
        }
        used[s] = true;
        let mut lp = vec![out_arcs[s]];
        let mut cur = s;
        while let Some(end) = arcs[cur].end {
            let next = (0..arcs.len()).find(|&j| arcs[j].start == Some(end));
            match next {
                Some(j) if j == s => break,
                Some(j) if !used[j] => {
                    used[j] = true;
                    lp.push(out_arcs[j]);
                    cur = j;
                }
                _ => {
                    return Err(Error::Internal(format!(
                        "cell {}: sphere boundary arcs do not close",
                        cell.id
                    )))
                }
            }
        }
        loops.push(lp);
    }
    // 7. Solid angle: Σ over faces of the signed solid angle of (face ∖ disk) seen from the
    // centre (continuous, needs no loop components; see the module docs).
    let mut omega = 0.0;
    for f in 0..nf {
        let l = cell.face_vertices(f);
        let poly: Vec<Vec3> = l.iter().map(|&k| verts[k as usize]).collect();
        omega += face_term(&poly, &cell.faces[f].normal, &c, rho);
    }
    Ok(Some(make(loops, omega.clamp(0.0, 4.0 * PI))))
}

/// Parameters along `p → q` of the `n` crossings (1 or 2) of the segment with the sphere, in
/// increasing order; for one crossing the root consistent with `p` being inside or outside.
fn edge_roots(p: &Vec3, q: &Vec3, c: &Vec3, r: f64, n: u8, p_inside: bool) -> [f64; 2] {
    let d = sub(q, p);
    let w = sub(p, c);
    let a = dot(&d, &d);
    let b = 2.0 * dot(&d, &w);
    let cc = dot(&w, &w) - r * r;
    let disc = (b * b - 4.0 * a * cc).max(0.0).sqrt();
    // Stable roots: q = −(b + sign(b)·√disc)/2, t = q/a and cc/q.
    let qq = -0.5 * (b + if b >= 0.0 { disc } else { -disc });
    let (mut t1, mut t2) = if qq != 0.0 && a > 0.0 {
        (qq / a, cc / qq)
    } else if a > 0.0 {
        (-b / (2.0 * a), -b / (2.0 * a))
    } else {
        (0.5, 0.5)
    };
    if t1 > t2 {
        std::mem::swap(&mut t1, &mut t2);
    }
    let (t1, t2) = (t1.clamp(0.0, 1.0), t2.clamp(0.0, 1.0));
    if n == 1 {
        let t = if p_inside { t2 } else { t1 };
        [t, t]
    } else {
        [t1, t2]
    }
}

/// Signed solid angle, seen from `c`, of the triangle `(f, p, q)` (positive when it is
/// counter-clockwise seen from the side opposite `c`), by the Van Oosterom–Strackee formula;
/// `a = f − c` is given (it is `δ·n̂`, known without cancellation).
fn triangle_solid_angle(a: &Vec3, p: &Vec3, q: &Vec3, c: &Vec3) -> f64 {
    let b = sub(p, c);
    let e = sub(q, c);
    let num = dot(a, &cross(&b, &e));
    let (la, lb, le) = (norm(a), norm(&b), norm(&e));
    let den = la * lb * le + dot(a, &b) * le + dot(a, &e) * lb + dot(&b, &e) * la;
    2.0 * num.atan2(den)
}

/// The signed solid angle seen from `c` of the part of a face polygon (counter-clockwise seen
/// along its outward unit normal `nh`) outside the disk where the face plane cuts the ball of
/// radius `r`: `Σ_edges [Ω(F, P, Q) − sgn(δ)(1 − |δ|/r)·φ(P → Q)]` over the pieces `P → Q` of
/// the edges outside the disk, with `F` the disk's centre (the foot of `c`), `δ` the signed
/// distance of `c` from the plane (positive on the cell's side) and `φ` the angle swept about
/// `F`. Positive from the cell's side.
fn face_term(poly: &[Vec3], nh: &Vec3, c: &Vec3, r: f64) -> f64 {
    let m = poly.len();
    let delta = poly.iter().map(|v| dot(nh, &sub(v, c))).sum::<f64>() / m as f64;
    let a = scale(nh, delta);
    let f = add(c, &a);
    let rc2 = r * r - delta * delta;
    // sgn(δ)(1 − |δ|/r); 0 in a plane through the centre (then every term vanishes).
    let w = if delta > 0.0 {
        1.0 - delta / r
    } else if delta < 0.0 {
        -(1.0 + delta / r)
    } else {
        0.0
    };
    let mut s = 0.0;
    let sweep = |p: &Vec3, q: &Vec3| {
        let (u, v) = (sub(p, &f), sub(q, &f));
        dot(nh, &cross(&u, &v)).atan2(dot(&u, &v))
    };
    for i in 0..m {
        let (p, q) = (poly[i], poly[(i + 1) % m]);
        if rc2 <= 0.0 {
            s += triangle_solid_angle(&a, &p, &q, c);
            continue;
        }
        // The edge's pieces outside the disk |x − F| < rc (x in the plane).
        let d = sub(&q, &p);
        let g = sub(&p, &f);
        let aa = dot(&d, &d);
        let bb = 2.0 * dot(&d, &g);
        let cc = dot(&g, &g) - rc2;
        let disc = bb * bb - 4.0 * aa * cc;
        let mut pieces: [(f64, f64); 2] = [(0.0, 1.0), (1.0, 1.0)];
        if disc > 0.0 && aa > 0.0 {
            let sq = disc.sqrt();
            let qq = -0.5 * (bb + if bb >= 0.0 { sq } else { -sq });
            let (mut t1, mut t2) = if qq != 0.0 {
                (qq / aa, cc / qq)
            } else {
                (0.0, 0.0)
            };
            if t1 > t2 {
                std::mem::swap(&mut t1, &mut t2);
            }
            pieces = [(0.0, t1.clamp(0.0, 1.0)), (t2.clamp(0.0, 1.0), 1.0)];
        }
        for (t0, t1) in pieces {
            if t1 <= t0 {
                continue;
            }
            let x0 = if t0 == 0.0 {
                p
            } else {
                add(&p, &scale(&d, t0))
            };
            let x1 = if t1 == 1.0 {
                q
            } else {
                add(&p, &scale(&d, t1))
            };
            s += triangle_solid_angle(&a, &x0, &x1, c) - w * sweep(&x0, &x1);
        }
    }
    s
}

/// Smallest sphere radius relative to the domain's largest side: below it the exact
/// predicates' polynomials (degree 8 in the scaled lengths) could leave the `f64` exponent range,
/// and the centre itself is only known to ~1e-16 of the coordinates.
pub const MIN_RELATIVE_RADIUS: f64 = 1e-12;

/// Checks spheres against the domain: inside the analysis box (walls, amplify guard), or with a
/// diameter below the smallest period (periodic); a radius of at least
/// [`MIN_RELATIVE_RADIUS`] times the domain's largest side.
///
/// # Errors
/// A sphere that does not satisfy the check.
pub fn check_spheres(t: &Tessellation, spheres: &[Sphere]) -> Result<()> {
    let b = super::plane::analysis_box(t);
    let side = t.domain().period().iter().fold(0.0f64, |m, x| m.max(*x));
    for (i, s) in spheres.iter().enumerate() {
        Sphere::new(s.c, s.r)?;
        if s.r < MIN_RELATIVE_RADIUS * side {
            return Err(Error::param(
                "sphere",
                format!(
                    "sphere {i}: radius {:e} is below {MIN_RELATIVE_RADIUS:e} of the domain side {side:e}",
                    s.r
                ),
            ));
        }
        if t.domain().periodic {
            let p = t.domain().period();
            if 2.0 * s.r >= p[0].min(p[1]).min(p[2]) {
                return Err(Error::param(
                    "sphere",
                    format!(
                        "sphere {i}: diameter {} not below the smallest period",
                        2.0 * s.r
                    ),
                ));
            }
        } else if (0..3).any(|k| s.c[k] - s.r < b.lo[k] || s.c[k] + s.r > b.hi[k]) {
            return Err(Error::param(
                "sphere",
                format!(
                    "sphere {i} (centre {:?}, radius {}) is not inside the domain box",
                    s.c, s.r
                ),
            ));
        }
    }
    Ok(())
}

/// The regions of all spheres in one cell (all periodic images meeting each sphere).
///
/// # Errors
/// As [`sphere_cell`].
pub fn sphere_cell_all(
    t: &Tessellation,
    cell: &Cell,
    spheres: &[Sphere],
) -> Result<Vec<SphereRegion>> {
    let prepared: Vec<Prepared> = spheres.iter().map(|s| Prepared::new(t, s)).collect();
    sphere_cell_all_prepared(t, cell, &prepared)
}

fn sphere_cell_all_prepared(
    t: &Tessellation,
    cell: &Cell,
    spheres: &[Prepared],
) -> Result<Vec<SphereRegion>> {
    let r = cell_radius(cell);
    let per = t.domain().period();
    let periodic = t.domain().periodic;
    let mut out = Vec::new();
    for (i, sp) in spheres.iter().enumerate() {
        let s = &sp.user;
        // Periodic: the images of the cell around the sphere's centre (the sphere is not
        // wrapped into the box, which would round its centre).
        let base: [i32; 3] = if periodic {
            std::array::from_fn(|k| ((s.c[k] - cell.seed[k]) / per[k]).round() as i32)
        } else {
            [0; 3]
        };
        let range = if periodic { -1..=1 } else { 0..=0 };
        for sx in range.clone() {
            for sy in range.clone() {
                for sz in range.clone() {
                    let sh = [base[0] + sx, base[1] + sy, base[2] + sz];
                    let o: Vec3 = std::array::from_fn(|k| cell.seed[k] + sh[k] as f64 * per[k]);
                    let dcen = norm(&sub(&o, &s.c));
                    let slack = 1e-9 * (r + s.r + dcen);
                    if dcen > r + s.r + slack || dcen + r < s.r - slack {
                        continue;
                    }
                    if let Some(mut reg) = sphere_cell_prepared(t, cell, sp, sh)? {
                        reg.sphere = i;
                        out.push(reg);
                    }
                }
            }
        }
    }
    Ok(out)
}

/// Streams the sphere regions of all cells (all seeds, also those in an amplify guard), one cell
/// at a time.
///
/// # Errors
/// An invalid sphere (see [`check_spheres`]), errors of the cells or of the sink.
pub fn visit_sphere_sections<S>(
    t: &Tessellation,
    spheres: &[Sphere],
    order: Order,
    mut sink: S,
) -> Result<()>
where
    S: FnMut(Vec<SphereRegion>) -> Result<()>,
{
    check_spheres(t, spheres)?;
    let prepared: Vec<Prepared> = spheres.iter().map(|s| Prepared::new(t, s)).collect();
    // Cells whose certified ball meets no sphere (image) are not finished: they give no region.
    t.visit_where(
        &Selection::SeedsIn(t.domain().bounds),
        order,
        |seed, r| spheres_may_meet(t, seed, r, spheres),
        |c| sphere_cell_all_prepared(t, c, &prepared),
        |r| match r {
            Some(r) => sink(r?),
            None => sink(Vec::new()),
        },
    )
}

/// Whether a cell with seed `seed`, all of whose points lie within `r` of it, may meet one of
/// `spheres`: the image tests of [`sphere_cell_all`] with `r` in place of the radius of the
/// cell's vertices (a `false` when `r` bounds that radius means no region).
pub fn spheres_may_meet(t: &Tessellation, seed: &Vec3, r: f64, spheres: &[Sphere]) -> bool {
    let per = t.domain().period();
    let periodic = t.domain().periodic;
    for s in spheres {
        // The images of `sphere_cell_all_prepared`: around the unwrapped centre.
        let base: [i32; 3] = if periodic {
            std::array::from_fn(|k| ((s.c[k] - seed[k]) / per[k]).round() as i32)
        } else {
            [0; 3]
        };
        let range = if periodic { -1..=1 } else { 0..=0 };
        for sx in range.clone() {
            for sy in range.clone() {
                for sz in range.clone() {
                    let sh = [base[0] + sx, base[1] + sy, base[2] + sz];
                    let o: Vec3 = std::array::from_fn(|k| seed[k] + sh[k] as f64 * per[k]);
                    let dcen = norm(&sub(&o, &s.c));
                    let slack = 1e-9 * (r + s.r + dcen);
                    if !(dcen > r + s.r + slack || dcen + r < s.r - slack) {
                        return true;
                    }
                }
            }
        }
    }
    false
}

/// All sphere regions, in cell-id order.
///
/// # Errors
/// As [`visit_sphere_sections`].
pub fn section_spheres(t: &Tessellation, spheres: &[Sphere]) -> Result<Vec<SphereRegion>> {
    let mut out = Vec::new();
    visit_sphere_sections(t, spheres, Order::Id, |v| {
        out.extend(v);
        Ok(())
    })?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prelude::*;
    use rand::{RngExt, SeedableRng};

    /// The certified filters never change an answer: every region (cell, image, loops, arcs,
    /// solid angle) is the same with all filters skipped, on Poisson seeds (walls, periodic)
    /// with spheres in general position and through cell vertices (computed in `f64`, so within
    /// rounding of them: the filters must step aside there), and on an exact lattice.
    #[test]
    fn filters_agree_with_exact_only() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(4);
        let mut cases: Vec<(Tessellation, Vec<Sphere>)> = Vec::new();
        for periodic in [false, true] {
            let d = if periodic {
                Domain::periodic([0.0; 3], [1.0; 3])
            } else {
                Domain::cube(1.0)
            };
            let t = Tessellation::new(SeedSet::poisson(150, &d.bounds, 11).unwrap(), d).unwrap();
            let mut sph = Vec::new();
            for i in 0..6 {
                let r = 0.05 + 0.2 * rng.random::<f64>();
                let c: Vec3 = std::array::from_fn(|_| r + (1.0 - 2.0 * r) * rng.random::<f64>());
                sph.push(Sphere::new(c, r).unwrap());
                // Through a vertex of some cell.
                let cell = t.cell(i * 7).unwrap();
                let v = cell.vertices[0];
                let c2 = [0.5, 0.5, 0.5];
                let r2 = norm(&sub(&v, &c2));
                if r2 < 0.45 {
                    sph.push(Sphere::new(c2, r2).unwrap());
                }
            }
            cases.push((t, sph));
        }
        let t = Tessellation::lattice(Lattice::Fcc, 6, Domain::cube(1.0)).unwrap();
        cases.push((
            t,
            vec![
                Sphere::new([0.5; 3], 1.0 / 12.0).unwrap(),
                Sphere::new([0.5, 0.5, 0.5 - 1.0 / 24.0], 0.2).unwrap(),
            ],
        ));
        let mut n = 0;
        for (t, sph) in &cases {
            for s in sph {
                let a = Prepared::new(t, s);
                let mut b = Prepared::new(t, s);
                b.exact_only = true;
                for c in t.cells() {
                    let c = c.unwrap();
                    let ra = sphere_cell_all_prepared(t, &c, std::slice::from_ref(&a)).unwrap();
                    let rb = sphere_cell_all_prepared(t, &c, std::slice::from_ref(&b)).unwrap();
                    assert_eq!(ra.len(), rb.len(), "cell {}", c.id);
                    for (x, y) in ra.iter().zip(&rb) {
                        assert_eq!(x, y, "cell {}", c.id);
                    }
                    n += ra.len();
                }
            }
        }
        assert!(n > 300, "{n}");
    }
}
