//! Half-space clipping of a convex cell with exact signs.
//!
//! The cell is kept in the *dual* form used by meshless Voronoi codes: a list of planes and a
//! list of vertices, each vertex an oriented triple of plane indices `(a, b, c)` (the three faces
//! around it, counter-clockwise seen from outside, so that `H_w = det(n_a, n_b, n_c) > 0`). The
//! triples form a triangulated sphere dual to the polytope; each vertex also knows its three
//! neighbours across the dual edges `a→b`, `b→c`, `c→a` (the polytope's edges), so the
//! topology of a cut is found by looking at the removed vertices' neighbours only. Because every
//! decision is a perturbed exact sign, the polytope is always *simple* (exactly three planes per
//! vertex).
//!
//! Clipping by plane `e`: the vertices beyond `e` are removed; the boundary of the removed
//! triangles is one cycle of dual edges `x → y` (each a polytope edge crossing `e`), and each
//! becomes a new vertex `(x, y, e)`, keeping the orientation of the removed triangle. Its
//! neighbours are the kept vertex across `x → y` and the previous and next new vertices.

use crate::error::{Error, Result};
use crate::geom::predicates::{
    exact_vertex, point_side_filtered, side_dd_vertex, side_exact_sos, side_filtered,
    vertex_position, DdPlane, DdVertex, FPlane, FVertex, Gen, PlaneSrc, XPlane, U,
};
use crate::geom::Vec3;
use std::hint::select_unpredictable;

/// A plane of a cell under construction: what generates it (its `f64` form is in
/// [`ClipCell::pf`], apart: the hot loops read only that).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LPlane {
    pub gen: Gen,
    pub src: PlaneSrc,
}

/// A vertex of a cell under construction.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Vert {
    /// Local plane indices, counter-clockwise seen from outside.
    pub t: [u16; 3],
    /// `adj[r]`: the vertex across the dual edge `t[r] → t[r+1]`.
    pub adj: [u16; 3],
    /// Cell-relative position.
    pub pos: Vec3,
}

/// The initial cell of a periodic domain: its planes and vertices depend only on the period.
#[derive(Clone, Debug)]
struct PeriodicBox {
    period: Vec3,
    f: [FPlane; 6],
    verts: [Vert; 8],
    r2: [f64; 8],
    err: [f64; 8],
}

/// A convex cell under construction, with reusable buffers.
#[derive(Debug)]
pub(crate) struct ClipCell {
    pub p: Vec3,
    pub own: u32,
    pub period: Vec3,
    pub planes: Vec<LPlane>,
    /// The `f64` planes with their error bounds (synchronised with `planes`).
    pub pf: Vec<FPlane>,
    exact: Vec<Option<XPlane>>,
    /// Double-double planes (cached; index = local plane, cleared with the planes).
    ddp: Vec<Option<DdPlane>>,
    /// Double-double vertices (cached by slot, valid while the slot holds the same triple).
    ddv: Vec<Option<([u16; 3], DdVertex)>>,
    /// Filter forms of vertices (cached by slot like `ddv`: the vertices of tight clusters stay
    /// undecided by the position pass for many planes).
    fvc: Vec<Option<([u16; 3], FVertex)>>,
    pub verts: Vec<Vert>,
    /// Certified upper bound on max |v|² over vertices.
    pub r2max: f64,
    /// Certified upper bound on max |v| (from `r2max`).
    rmax: f64,
    /// Set when a tie could not be resolved by the symbolic perturbation.
    pub unresolved: bool,
    /// Set when any exact tie (zero unperturbed sign) occurred: only then can the perturbed
    /// polytope have zero-length edges or zero-area faces to merge.
    pub degenerate: bool,
    /// Bound on every current vertex's position error (the largest over all vertices made
    /// for this cell so far).
    pub e_max: f64,
    /// Filter positions of the vertices, structure of arrays (synchronised with `verts`): the
    /// vertex's own `pos`, or, once it has needed its double-double form, the tighter position
    /// from that form (`ferr` gives the error of each).
    px: Vec<f64>,
    py: Vec<f64>,
    pz: Vec<f64>,
    /// Per vertex: certified bound on |filter position − exact position| — kept only once a
    /// vertex of the cell has been tightened (`has_ferr`; until then it is `verr`, and the cuts
    /// of ordinary cells do not maintain a second array).
    ferr: Vec<f64>,
    has_ferr: bool,
    /// Bound on `ferr` over the current vertices (what the rejection pass allows).
    fe_max: f64,
    /// Set when a vertex's filter position was tightened (`fe_max` is then recomputed).
    refined: bool,
    /// Per vertex: certified upper bound on |exact position|².
    vr2: Vec<f64>,
    /// Per vertex: certified bound on |position − exact position|.
    verr: Vec<f64>,
    /// `n·pos` of the plane being tested (fixed capacity: no resize per plane).
    vals: Box<[f64; IDX]>,
    /// Per vertex: equal to `stamp` when removed by the current cut.
    mark: Box<[u32; IDX]>,
    stamp: u32,
    /// Removed vertices of the current cut, increasing (the first `nout`).
    outs: Vec<u16>,
    nout: usize,
    /// Vertices the position pass could not classify (the first `nund`).
    undec: Vec<u16>,
    nund: usize,
    /// Per plane `x` on the cut's boundary: the next plane `y` (dual edge `x → y`).
    nxt: Box<[u16; IDX]>,
    /// Per plane `x` on the cut's boundary: the kept vertex across `x → y` (bits 8..24) and
    /// the index of that edge in the kept vertex's `adj` (bits 0..8).
    kept: Box<[u32; IDX]>,
    /// Per plane: a face of the cell (scratch of `fast_numbers`).
    pdone: Vec<bool>,
    /// Per plane: unit normal, distance from the seed, doubled area (scratch of `fast_numbers`).
    pacc: Vec<[f64; 5]>,
    box_adj: Option<[[u16; 3]; 8]>,
    pbox: Option<Box<PeriodicBox>>,
    /// The vertex whose ball met the last box of [`ClipCell::box_may_clip`] (where the next
    /// test starts; any value is valid).
    box_hint: usize,
}

impl Default for ClipCell {
    fn default() -> Self {
        ClipCell {
            p: [0.0; 3],
            own: 0,
            period: [0.0; 3],
            planes: Vec::new(),
            pf: Vec::new(),
            exact: Vec::new(),
            ddp: Vec::new(),
            ddv: Vec::new(),
            fvc: Vec::new(),
            verts: Vec::new(),
            r2max: 0.0,
            rmax: 0.0,
            unresolved: false,
            degenerate: false,
            e_max: 0.0,
            px: Vec::new(),
            py: Vec::new(),
            pz: Vec::new(),
            ferr: Vec::new(),
            has_ferr: false,
            fe_max: 0.0,
            refined: false,
            vr2: Vec::new(),
            verr: Vec::new(),
            vals: boxed(0.0),
            mark: boxed(0),
            stamp: 0,
            outs: Vec::new(),
            nout: 0,
            undec: Vec::new(),
            nund: 0,
            nxt: boxed(NONE16),
            kept: boxed(0),
            pdone: Vec::new(),
            pacc: Vec::new(),
            box_adj: None,
            pbox: None,
            box_hint: 0,
        }
    }
}

/// What the canonical vertex positions read of a clipped cell (`finish::canonical_of`): its
/// seed, id and period and its planes in both forms. Implemented by the cell under
/// construction and by its copy [`ClipPoly`], so both give the same bits.
pub(crate) trait CellPlanes {
    /// Seed position (the cell's frame origin).
    fn p(&self) -> Vec3;
    /// Seed id.
    fn own(&self) -> u32;
    /// Period of the domain (zero where not periodic).
    fn period(&self) -> Vec3;
    /// The local planes' generators.
    fn planes(&self) -> &[LPlane];
    /// The local planes' `f64` forms (synchronised with [`CellPlanes::planes`]).
    fn pf(&self) -> &[FPlane];
}

/// [`CellPlanes`] of a type with the fields `p`, `own`, `period`, `planes` and `pf`.
macro_rules! impl_cell_planes {
    ($t:ty) => {
        impl CellPlanes for $t {
            #[inline(always)]
            fn p(&self) -> Vec3 {
                self.p
            }
            #[inline(always)]
            fn own(&self) -> u32 {
                self.own
            }
            #[inline(always)]
            fn period(&self) -> Vec3 {
                self.period
            }
            #[inline(always)]
            fn planes(&self) -> &[LPlane] {
                &self.planes
            }
            #[inline(always)]
            fn pf(&self) -> &[FPlane] {
                &self.pf
            }
        }
    };
}

impl_cell_planes!(ClipCell);

/// The finished polytope of a clipped cell, moved out of its [`ClipCell`] (which the next cell
/// reuses): what the cell's dual form ([`super::dual::DualCell`]) reads, so that a
/// batch of cells can be clipped before any of them is sectioned. Every field is the clipped
/// cell's (the same bits); `e_pos` and `rmax` are its `max_position_error()` and
/// `radius_bound()`.
#[derive(Clone, Debug, Default)]
pub(crate) struct ClipPoly {
    pub p: Vec3,
    pub own: u32,
    pub period: Vec3,
    pub planes: Vec<LPlane>,
    pub pf: Vec<FPlane>,
    pub verts: Vec<Vert>,
    /// Certified bound on every vertex's position error ([`ClipCell::max_position_error`]).
    pub e_pos: f64,
    /// Certified bound on the distance from the seed to every vertex ([`ClipCell::radius_bound`]).
    pub rmax: f64,
}

impl ClipPoly {
    /// Moves the polytope of `cc` into `self` by swapping the buffers: `cc` gets `self`'s
    /// previous ones (another cell's), which its next [`ClipCell::reset_box`] clears — no copy,
    /// and the buffers of a batch rotate among its cells. `cc` must be reset before it is read
    /// again.
    pub(crate) fn take_from(&mut self, cc: &mut ClipCell) {
        self.p = cc.p;
        self.own = cc.own;
        self.period = cc.period;
        self.e_pos = cc.max_position_error();
        self.rmax = cc.radius_bound();
        std::mem::swap(&mut self.planes, &mut cc.planes);
        std::mem::swap(&mut self.pf, &mut cc.pf);
        std::mem::swap(&mut self.verts, &mut cc.verts);
    }
}

impl_cell_planes!(ClipPoly);

const NONE16: u16 = u16::MAX;

/// Length of the per-plane and per-vertex scratch tables: every `u16` index fits, so indexing
/// them needs no bounds check.
const IDX: usize = 1 << 16;

/// A boxed table of `IDX` copies of `v` (built on the heap).
fn boxed<T: Copy>(v: T) -> Box<[T; IDX]> {
    vec![v; IDX]
        .into_boxed_slice()
        .try_into()
        .unwrap_or_else(|_| unreachable!("length is IDX"))
}

/// The rejection pass of [`ClipCell::clip_bisector`]: `vals[k] = n·pos_k` (in this order of
/// operations) and the number of values at or above `lo`. (A function of its slices: the
/// compiler knows that `vals` does not overlap the columns, so the loop needs no run-time
/// overlap test.)
#[inline(always)]
fn rejection_pass(
    (px, py, pz): (&[f64], &[f64], &[f64]),
    normal: &Vec3,
    lo: f64,
    vals: &mut [f64],
) -> usize {
    let [nx, ny, nz] = *normal;
    let n = vals.len();
    let (px, py, pz) = (&px[..n], &py[..n], &pz[..n]);
    let mut hit = 0usize;
    for k in 0..n {
        let v = nx * px[k] + ny * py[k] + nz * pz[k];
        vals[k] = v;
        hit += (v >= lo) as usize;
    }
    hit
}

/// The columns of the vertices that [`ClipCell::box_may_clip`] reads.
struct BoxCols<'a> {
    px: &'a [f64],
    py: &'a [f64],
    pz: &'a [f64],
    vr2: &'a [f64],
    errs: &'a [f64],
}

impl BoxCols<'_> {
    /// Whether the ball of vertex `k` may meet the box `[lo, hi]`: dist(v_exact, box) ≥
    /// |gap| − ferr − √3·slack (`ts` = 1.75·slack; the rounding of the norm covered), against
    /// the vertex's radius, without square roots.
    #[inline(always)]
    fn meets(&self, k: usize, lo: &Vec3, hi: &Vec3, ts: f64, rmax: f64) -> bool {
        #[inline(always)]
        fn gap(x: f64, l: f64, h: f64) -> f64 {
            if x < l {
                l - x
            } else if x > h {
                x - h
            } else {
                0.0
            }
        }
        let (gx, gy, gz) = (
            gap(self.px[k], lo[0], hi[0]),
            gap(self.py[k], lo[1], hi[1]),
            gap(self.pz[k], lo[2], hi[2]),
        );
        let g2 = gx * gx + gy * gy + gz * gz;
        crate::geom::predicates::vertex_ball_may_meet_box_sq(
            g2,
            self.errs[k] + ts,
            rmax,
            self.vr2[k],
        )
    }
}

/// The eight box corners as plane triples `(x-plane, y-plane, z-plane)` with x-lo/x-hi = 0/1,
/// y = 2/3, z = 4/5, ordered so that `det(n_a, n_b, n_c) > 0`.
fn box_triangles() -> [[u16; 3]; 8] {
    let mut out = [[0u16; 3]; 8];
    let mut i = 0;
    for sx in 0..2u16 {
        for sy in 0..2u16 {
            for sz in 0..2u16 {
                let (a, b, c) = (sx, 2 + sy, 4 + sz);
                // det(n_x, n_y, n_z) = product of the three signs; swap to make it positive.
                let neg = (sx == 0) ^ (sy == 0) ^ (sz == 0);
                out[i] = if neg { [b, a, c] } else { [a, b, c] };
                i += 1;
            }
        }
    }
    out
}

/// Adjacency of a closed triangulation given as oriented triples (quadratic; for the box).
fn adjacency_of(tris: &[[u16; 3]]) -> Option<Vec<[u16; 3]>> {
    let mut adj = vec![[NONE16; 3]; tris.len()];
    for (k, t) in tris.iter().enumerate() {
        for r in 0..3 {
            let (a, b) = (t[r], t[(r + 1) % 3]);
            let j = tris
                .iter()
                .position(|u| (0..3).any(|s| u[s] == b && u[(s + 1) % 3] == a))?;
            adj[k][r] = j as u16;
        }
    }
    Some(adj)
}

impl ClipCell {
    /// Resets to the box `[lo, hi]` around seed `p` (cell-relative planes). `gens` and `srcs`
    /// give the six planes in order x-lo, x-hi, y-lo, y-hi, z-lo, z-hi. In a periodic domain
    /// the six planes are the seed's own images and the box is the same for every cell (cached).
    pub fn reset_box(&mut self, p: Vec3, own: u32, period: Vec3, box_planes: [(Gen, PlaneSrc); 6]) {
        self.p = p;
        self.own = own;
        self.period = period;
        self.planes.clear();
        self.pf.clear();
        self.exact.clear();
        self.ddp.clear();
        self.ddv.clear();
        self.fvc.clear();
        self.verts.clear();
        self.unresolved = false;
        self.degenerate = false;
        let self_images = box_planes
            .iter()
            .all(|(g, _)| matches!(g, Gen::Seed { id, .. } if *id == own));
        if self_images {
            let fresh = !matches!(&self.pbox, Some(b) if b.period == period);
            if fresh {
                self.pbox = Some(Box::new(self.periodic_box(period, &box_planes)));
            }
            let pb = self.pbox.as_ref().expect("just built");
            for (i, (gen, src)) in box_planes.into_iter().enumerate() {
                self.planes.push(LPlane { gen, src });
                self.pf.push(pb.f[i]);
                self.exact.push(None);
            }
            self.verts.extend_from_slice(&pb.verts);
            self.vr2.clear();
            self.vr2.extend_from_slice(&pb.r2);
            self.verr.clear();
            self.verr.extend_from_slice(&pb.err);
        } else {
            for (gen, src) in box_planes {
                self.pf.push(FPlane::new(&src, &p, &period));
                self.planes.push(LPlane { gen, src });
                self.exact.push(None);
            }
            self.push_box_vertices();
        }
        self.update_maxima();
        self.rebuild_soa();
    }

    fn push_box_vertices(&mut self) {
        self.vr2.clear();
        self.verr.clear();
        let tris = box_triangles();
        let adj = match self.box_adj {
            Some(a) => a,
            None => {
                let v = adjacency_of(&tris).expect("the box is a closed triangulation");
                let a: [[u16; 3]; 8] = std::array::from_fn(|k| v[k]);
                self.box_adj = Some(a);
                a
            }
        };
        for k in 0..8 {
            let (mut v, r2, err) = self.make_vertex(tris[k]);
            v.adj = adj[k];
            self.verts.push(v);
            self.vr2.push(r2);
            self.verr.push(err);
        }
    }

    fn periodic_box(&mut self, period: Vec3, box_planes: &[(Gen, PlaneSrc); 6]) -> PeriodicBox {
        let f: [FPlane; 6] = std::array::from_fn(|i| match box_planes[i].1 {
            PlaneSrc::Bisector { shift, .. } => FPlane::self_image(shift, &period),
            src => FPlane::new(&src, &self.p, &period),
        });
        for (i, (gen, src)) in box_planes.iter().enumerate() {
            self.planes.push(LPlane {
                gen: *gen,
                src: *src,
            });
            self.pf.push(f[i]);
            self.exact.push(None);
        }
        self.push_box_vertices();
        let verts: [Vert; 8] = std::array::from_fn(|k| self.verts[k]);
        let r2: [f64; 8] = std::array::from_fn(|k| self.vr2[k]);
        let err: [f64; 8] = std::array::from_fn(|k| self.verr[k]);
        self.planes.clear();
        self.pf.clear();
        self.exact.clear();
        self.verts.clear();
        PeriodicBox {
            period,
            f,
            verts,
            r2,
            err,
        }
    }

    /// A new vertex of planes `t` with its certified squared-distance bound and position error.
    #[inline(always)]
    fn make_vertex(&mut self, t: [u16; 3]) -> (Vert, f64, f64) {
        let (a, b, c) = (
            &self.pf[t[0] as usize],
            &self.pf[t[1] as usize],
            &self.pf[t[2] as usize],
        );
        let (pos, err, r2) = match vertex_position(a, b, c) {
            Some(x) => x,
            None => self.exact_position(t),
        };
        (
            Vert {
                t,
                adj: [NONE16; 3],
                pos,
            },
            r2,
            err,
        )
    }

    /// Nearly degenerate vertex: the position from the exact homogeneous form.
    #[cold]
    #[inline(never)]
    fn exact_position(&mut self, t: [u16; 3]) -> (Vec3, f64, f64) {
        let h = self.exact_homogeneous(t);
        let w = h[3];
        let pos = [h[0] / w, h[1] / w, h[2] / w];
        let r = (pos[0] * pos[0] + pos[1] * pos[1] + pos[2] * pos[2]).sqrt();
        let err = 16.0 * U * r;
        let r = r * (1.0 + 16.0 * U);
        (pos, err, r * r * (1.0 + 8.0 * U))
    }

    /// The filter form of vertex `k` (computed from its planes when the position pass cannot
    /// decide, and cached by slot while the slot holds the same triple).
    fn fvertex(&mut self, k: usize) -> FVertex {
        let t = self.verts[k].t;
        if self.fvc.len() <= k {
            self.fvc.resize(k + 1, None);
        }
        match self.fvc[k] {
            Some((tag, v)) if tag == t => v,
            _ => {
                let v = FVertex::new(
                    &self.pf[t[0] as usize],
                    &self.pf[t[1] as usize],
                    &self.pf[t[2] as usize],
                );
                self.fvc[k] = Some((t, v));
                v
            }
        }
    }

    fn exact_plane(&mut self, i: usize) -> &XPlane {
        if self.exact[i].is_none() {
            let pl = &self.planes[i];
            self.exact[i] = Some(XPlane::new(&pl.src, &self.p, &self.period));
        }
        self.exact[i].as_ref().expect("just set")
    }

    fn ensure_exact(&mut self, ids: &[u16]) {
        for &i in ids {
            self.exact_plane(i as usize);
        }
    }

    fn exact_homogeneous(&mut self, t: [u16; 3]) -> [f64; 4] {
        self.ensure_exact(&t);
        let x = |i: u16| self.exact[i as usize].as_ref().expect("ensured");
        let h = exact_vertex(x(t[0]), x(t[1]), x(t[2]));
        [
            h[0].estimate(),
            h[1].estimate(),
            h[2].estimate(),
            h[3].estimate(),
        ]
    }

    /// Exact side of vertex `t` against plane `e`: (unperturbed, perturbed) signs.
    pub fn exact_side(&mut self, t: [u16; 3], e: u16) -> (i8, i8) {
        self.ensure_exact(&[t[0], t[1], t[2], e]);
        let x = |i: u16| self.exact[i as usize].as_ref().expect("ensured");
        let g = |i: u16| self.planes[i as usize].gen;
        let r = side_exact_sos(
            [x(t[0]), x(t[1]), x(t[2]), x(e)],
            [g(t[0]), g(t[1]), g(t[2]), g(e)],
            self.own,
        );
        if r.0 == 0 {
            self.degenerate = true;
        }
        r
    }

    /// The cell's numbers without building a [`crate::cells::Cell`]: valid only when
    /// `!self.degenerate` (then the perturbed polytope is the true one: no merging needed).
    /// Returns (volume, area, faces, vertices, edges, touches_wall), using cell-frame positions.
    ///
    /// No face is walked: each vertex `k` with planes `(a, b, c)` owns the three half-edges
    /// `k → adj[r]`, and the half-edge across the dual edge `t[r] → t[r+1]` is an edge of face
    /// `t[r]`, traversed in that face's (consistent) orientation. So `Σ (pos_k × pos_j)·n̂_f`
    /// over the half-edges of face `f` is twice its signed area, and the volume is
    /// `Σ_f h_f A_f / 3` with `h_f` the distance of the seed (the origin) from plane `f`.
    pub fn fast_numbers(&mut self) -> Result<(f64, f64, u32, u32, u32, bool)> {
        let nv = self.verts.len();
        let np = self.planes.len();
        self.pdone.clear();
        self.pdone.resize(np, false);
        for v in &self.verts {
            for &x in &v.t {
                self.pdone[x as usize] = true;
            }
        }
        // Per face: unit normal, distance of the origin, doubled signed area.
        self.pacc.clear();
        self.pacc.resize(np, [0.0; 5]);
        let (mut faces, mut wall) = (0u32, false);
        for (i, pl) in self.planes.iter().enumerate() {
            if !self.pdone[i] {
                continue;
            }
            faces += 1;
            wall |= matches!(pl.gen, Gen::Wall(_));
            let n = self.pf[i].n;
            let inv = 1.0 / (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            self.pacc[i] = [n[0] * inv, n[1] * inv, n[2] * inv, self.pf[i].d * inv, 0.0];
        }
        for k in 0..nv {
            let v = self.verts[k];
            let o = v.pos;
            for r in 0..3 {
                let j = v.adj[r] as usize;
                if j >= nv {
                    return Err(Error::Internal(format!(
                        "cell {}: dangling vertex adjacency",
                        self.own
                    )));
                }
                let c = crate::geom::cross(&o, &self.verts[j].pos);
                let f = &mut self.pacc[v.t[r] as usize];
                f[4] += c[0] * f[0] + c[1] * f[1] + c[2] * f[2];
            }
        }
        let (mut vol, mut area) = (0.0, 0.0);
        for f in &self.pacc {
            let a = 0.5 * f[4].abs();
            area += a;
            vol += f[3] * a;
        }
        if faces < 4 {
            return Err(Error::Internal(format!(
                "cell {}: {} faces",
                self.own, faces
            )));
        }
        Ok((vol / 3.0, area, faces, nv as u32, (3 * nv / 2) as u32, wall))
    }

    /// The double-double plane `i` (cached).
    fn dd_plane(&mut self, i: u16) -> DdPlane {
        let i = i as usize;
        if self.ddp.len() <= i {
            self.ddp.resize(i + 1, None);
        }
        if let Some(d) = self.ddp[i] {
            return d;
        }
        let d = DdPlane::new(&self.planes[i].src, &self.p, &self.period);
        self.ddp[i] = Some(d);
        d
    }

    /// The double-double stage of the side test of vertex `k` against plane `e`
    /// ([`side_dd_vertex`]; planes and the vertex cached, since a nearly degenerate vertex is
    /// usually tested against many planes): `None` when it cannot certify the sign.
    fn side_dd(&mut self, k: usize, e: u16) -> Option<i8> {
        let t = self.verts[k].t;
        if self.ddv.len() <= k {
            self.ddv.resize(k + 1, None);
        }
        let v = match self.ddv[k] {
            Some((tag, v)) if tag == t => v,
            _ => {
                let (a, b, c) = (
                    self.dd_plane(t[0]),
                    self.dd_plane(t[1]),
                    self.dd_plane(t[2]),
                );
                let v = DdVertex::new(&a, &b, &c);
                self.ddv[k] = Some((t, v));
                self.refine_filter_position(k, &v);
                v
            }
        };
        let pe = self.dd_plane(e);
        side_dd_vertex(&v, &pe)
    }

    /// Unperturbed exact sign of vertex `k` against plane `e` (0 when it lies on the plane).
    pub fn unperturbed_side(&mut self, k: usize, e: u16) -> i8 {
        let fv = self.fvertex(k);
        if let Some(s) = side_filtered(&fv, &self.pf[e as usize]).or_else(|| self.side_dd(k, e)) {
            return s;
        }
        let t = self.verts[k].t;
        self.exact_side(t, e).0
    }

    /// The largest certified position error of the current vertices (unlike `e_max`, removed
    /// vertices do not count).
    pub fn max_position_error(&self) -> f64 {
        let n = self.verts.len();
        self.verr[..n]
            .iter()
            .fold(0.0f64, |a, &b| if b > a { b } else { a })
    }

    fn update_maxima(&mut self) {
        let n = self.verts.len();
        let (mut r2, mut e) = (0.0f64, 0.0f64);
        for (&a, &b) in self.vr2[..n].iter().zip(self.verr[..n].iter()) {
            // Select form (not f64::max): vectorises; the values are never NaN.
            r2 = if a > r2 { a } else { r2 };
            e = if b > e { b } else { e };
        }
        self.r2max = r2;
        self.rmax = r2.sqrt() * (1.0 + 4.0 * U);
        self.e_max = e;
        self.fe_max = e;
    }

    /// Recomputes the radius bound only. `e_max` is kept as the largest error bound of any
    /// vertex of this cell so far (still a bound for the current vertices; the error bounds
    /// are ~10⁻¹⁵ relative, so keeping the largest costs the filters nothing).
    fn update_radius(&mut self) {
        let n = self.verts.len();
        let mut r2 = 0.0f64;
        for &a in &self.vr2[..n] {
            r2 = if a > r2 { a } else { r2 };
        }
        self.r2max = r2;
        self.rmax = r2.sqrt() * (1.0 + 4.0 * U);
    }

    fn rebuild_soa(&mut self) {
        let n = self.verts.len();
        self.px.resize(n, 0.0);
        self.py.resize(n, 0.0);
        self.pz.resize(n, 0.0);
        for (k, v) in self.verts.iter().enumerate() {
            self.px[k] = v.pos[0];
            self.py[k] = v.pos[1];
            self.pz[k] = v.pos[2];
        }
        self.has_ferr = false;
        self.refined = false;
    }

    /// The filter position error of vertex `k`.
    #[inline(always)]
    fn filter_error(&self, k: usize) -> f64 {
        if self.has_ferr {
            self.ferr[k]
        } else {
            self.verr[k]
        }
    }

    /// Tightens the filter position of vertex `k` from its double-double form `v` (when that
    /// is tighter than the current one).
    fn refine_filter_position(&mut self, k: usize, v: &DdVertex) {
        if let Some((x, err)) = v.position() {
            if err < self.filter_error(k) {
                if !self.has_ferr {
                    let n = self.verts.len();
                    self.ferr.clear();
                    self.ferr.extend_from_slice(&self.verr[..n]);
                    self.has_ferr = true;
                }
                self.px[k] = x[0];
                self.py[k] = x[1];
                self.pz[k] = x[2];
                self.ferr[k] = err;
                self.refined = true;
            }
        }
    }

    /// Recomputes `fe_max` over the current vertices after tightened filter positions.
    fn update_filter_error(&mut self) {
        if !self.refined {
            return;
        }
        self.refined = false;
        let n = self.verts.len();
        let mut e = 0.0f64;
        let errs = if self.has_ferr {
            &self.ferr
        } else {
            &self.verr
        };
        for &b in &errs[..n] {
            e = if b > e { b } else { e };
        }
        self.fe_max = e;
    }

    /// Certified classification from the values in `vals` (a certified form of the plane's
    /// `n·pos − d`, see [`ClipCell::clip_bisector`]): below `lo` a vertex is certainly inside,
    /// above `hi` certainly beyond. Fills `outs` with the vertices certainly beyond (increasing)
    /// and `undec` with those in between (the per-vertex filter and the exact test decide them).
    #[inline]
    fn classify(&mut self, lo: f64, hi: f64) {
        let n = self.px.len();
        // The buffers only grow (no fill per cut); `nout`/`nund` give their used lengths.
        if self.outs.len() < n {
            self.outs.resize(n, 0);
            self.undec.resize(n, 0);
        }
        // Candidates (value ≥ lo) are few: a bit mask per 64 vertices (branch-free), then only
        // its set bits are visited (in increasing order, as `outs` must be).
        let (mut no, mut nu) = (0usize, 0usize);
        {
            let (outs, undec) = (&mut self.outs[..n], &mut self.undec[..n]);
            let vals = &self.vals[..n];
            for (c, chunk) in vals.chunks(64).enumerate() {
                let mut m = 0u64;
                for (i, &v) in chunk.iter().enumerate() {
                    m |= ((v >= lo) as u64) << i;
                }
                while m != 0 {
                    let k = c * 64 + m.trailing_zeros() as usize;
                    m &= m - 1;
                    if vals[k] > hi {
                        outs[no] = k as u16;
                        no += 1;
                    } else {
                        undec[nu] = k as u16;
                        nu += 1;
                    }
                }
            }
        }
        self.nout = no;
        self.nund = nu;
    }

    /// Whether a seed in the box `[lo, hi]` (cell-relative, each coordinate within `slack` of
    /// the exact box) may clip the cell. A seed `q` clips the cell exactly when it lies in the
    /// ball `B(v, |v|)` of some vertex `v` (the bisector's open half-space meets a polytope
    /// exactly when it contains one of its vertices), so `false` — certified from the vertices'
    /// error bound and squared-distance bounds — means no seed in the box can ever clip it (the
    /// cell only shrinks). Costs one pass over the vertices: for whole groups of far candidates.
    pub fn box_may_clip(&mut self, lo: &Vec3, hi: &Vec3, slack: f64) -> bool {
        let n = self.px.len();
        let cols = BoxCols {
            px: &self.px[..n],
            py: &self.py[..n],
            pz: &self.pz[..n],
            vr2: &self.vr2[..n],
            errs: if self.has_ferr {
                &self.ferr[..n]
            } else {
                &self.verr[..n]
            },
        };
        let (ts, rmax) = (1.75 * slack, self.rmax);
        // The answer does not depend on the order of the vertices: start at the one that met
        // the last box (the boxes a search tests one after the other are near each other, and
        // so is the vertex whose ball meets them).
        let h = if self.box_hint < n { self.box_hint } else { 0 };
        for k in h..n {
            if cols.meets(k, lo, hi, ts, rmax) {
                self.box_hint = k;
                return true;
            }
        }
        for k in 0..h {
            if cols.meets(k, lo, hi, ts, rmax) {
                self.box_hint = k;
                return true;
            }
        }
        false
    }

    /// Sets the vertex where the next [`ClipCell::box_may_clip`] starts (tests).
    #[cfg(test)]
    pub(crate) fn set_box_hint(&mut self, k: usize) {
        self.box_hint = k;
    }

    /// Certified upper bound on the distance from the seed to the farthest vertex.
    #[inline]
    pub fn radius_bound(&self) -> f64 {
        self.rmax
    }

    /// Clips by the bisector of the cell's seed and the image `q + shift∘period` of seed `id`,
    /// given `r`, that image's offset from the seed as the gatherer computed it in `f64`, and
    /// `d2 = fl(|r|²)`. `tol` bounds the error of each component of `r` (`|r − r_exact|∞`).
    ///
    /// A cheap pass rejects the plane when every vertex is certainly inside it (the common
    /// case): `r·pos < d2/2 − slack` for every vertex, the slack covering the errors of `r`,
    /// `d2`, the vertex positions and the rounding of the dot products. Otherwise the same
    /// values classify the vertices (certainly beyond above `d2/2 + slack`), the plane is built
    /// with its certified bounds for the new vertices and the undecided ones, and the cell is
    /// cut.
    ///
    /// # Errors
    /// As [`ClipCell::clip_plane`].
    // Not `#[inline]`: an instance in a caller's codegen unit (the cell loop's, `build.rs`)
    // calls `clip_plane` across units, not inlined, when the units split differently (+1 % of
    // the cell loop's instructions, session 12); compiled here, it inlines `clip_plane` always.
    pub fn clip_bisector(
        &mut self,
        id: u32,
        q: Vec3,
        shift: [i32; 3],
        r: &Vec3,
        d2: f64,
        tol: f64,
    ) -> Result<bool> {
        let l1 = r[0].abs() + r[1].abs() + r[2].abs();
        let rb = self.rmax + self.fe_max;
        // With n_e = r + δ (|δ|∞ ≤ tol) and exact vertices v_e (|v_e| ≤ rmax, filter positions
        // within `fe_max` of them, so |pos| ≤ rb): the certified slack of the predicates (its
        // derivation is at the function).
        let slack = crate::geom::predicates::bisector_rejection_slack(tol, rb, l1, self.fe_max, d2);
        let lo = 0.5 * d2 - slack;
        let [nx, ny, nz] = *r;
        let n = self.px.len();
        let hit = rejection_pass(
            (&self.px[..n], &self.py[..n], &self.pz[..n]),
            &[nx, ny, nz],
            lo,
            &mut self.vals[..n],
        );
        if hit == 0 {
            return Ok(false);
        }
        // The bound is symmetric: above `d2/2 + slack` a vertex is certainly beyond the plane,
        // so these values also classify the cut (no second pass with the plane's own bounds).
        let hi = 0.5 * d2 + slack;
        let src = PlaneSrc::Bisector { q, shift };
        let f = if shift == [0; 3] {
            // The gatherer's `r` and `d2` are `fl(q − p)` and its rounded squared norm.
            FPlane::bisector_unshifted(r, d2)
        } else {
            FPlane::new(&src, &self.p, &self.period)
        };
        self.clip_plane(Gen::Seed { id, shift }, src, f, (lo, hi))
    }

    /// Clips by the plane `f` of `gen`/`src`, its vertices classified by `vals` and the bounds
    /// `(lo, hi)` of [`ClipCell::classify`]. Returns whether the cell changed.
    ///
    /// # Errors
    /// [`Error::Internal`] if the removed region is not a disk (a broken invariant).
    fn clip_plane(
        &mut self,
        gen: Gen,
        src: PlaneSrc,
        f: FPlane,
        (lo, hi): (f64, f64),
    ) -> Result<bool> {
        let nv = self.verts.len();
        self.classify(lo, hi);
        if self.nout == 0 && self.nund == 0 {
            return Ok(false);
        }
        if self.planes.len() >= NONE16 as usize - 1 {
            return Err(Error::Internal("cell has too many planes".into()));
        }
        let e = self.planes.len() as u16;
        self.planes.push(LPlane { gen, src });
        self.pf.push(f);
        self.exact.push(None);
        if self.nund != 0 {
            self.resolve_undecided(e);
            if self.nout == 0 {
                self.planes.pop();
                self.pf.pop();
                self.exact.pop();
                if let Some(d) = self.ddp.get_mut(e as usize) {
                    *d = None;
                }
                return Ok(false);
            }
        }
        if self.nout == nv {
            return Err(Error::Internal(format!(
                "plane {:?} removes every vertex of cell {}",
                gen, self.own
            )));
        }
        self.cut(e, nv)
    }

    /// Decides the vertices of `undec` against plane `e` with the per-vertex filter, then the
    /// exact perturbed predicate; adds the clipped ones to `outs` (kept increasing).
    #[cold]
    #[inline(never)]
    fn resolve_undecided(&mut self, e: u16) {
        let f = self.pf[e as usize];
        for i in 0..self.nund {
            let k = self.undec[i] as usize;
            // The filter position with its own error first (a vertex made tight by its
            // double-double form, or a well-conditioned one beside an ill-conditioned `fe_max`),
            // then the homogeneous filter, double-double and exact.
            let x = [self.px[k], self.py[k], self.pz[k]];
            let s = match point_side_filtered(&x, self.filter_error(k), &f)
                .or_else(|| side_filtered(&self.fvertex(k), &f))
                .or_else(|| self.side_dd(k, e))
            {
                Some(s) => s,
                None => {
                    let t = self.verts[k].t;
                    let mut s = self.exact_side(t, e).1;
                    if s == 0 {
                        // Unresolvable tie: keep the vertex (a consistent choice for this
                        // cell); the builder refuses the cell afterwards.
                        self.unresolved = true;
                        s = -1;
                    }
                    s
                }
            };
            if s > 0 {
                // `outs` and `undec` hold disjoint vertices: room for every vertex.
                self.outs[self.nout] = k as u16;
                self.nout += 1;
            }
        }
        self.nund = 0;
        self.outs[..self.nout].sort_unstable();
        self.update_filter_error();
    }

    /// Replaces the removed vertices (`outs`) by the new vertices on plane `e`.
    fn cut(&mut self, e: u16, nv: usize) -> Result<bool> {
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.mark.fill(0);
            self.stamp = 1;
        }
        let stamp = self.stamp;
        // Whether a removed vertex attains the radius bound (then it is recomputed; otherwise
        // the new vertices can only raise it).
        let mut stale = false;
        for &k in &self.outs[..self.nout] {
            let k = k as usize;
            self.mark[k] = stamp;
            stale |= self.vr2[k] >= self.r2max;
        }
        let (mut r2n, mut en) = (0.0f64, 0.0f64);
        // Boundary dual edges: from a removed vertex to a kept neighbour.
        let mut boundary = 0usize;
        let mut first = NONE16;
        // Branch-free (which neighbours are kept is data-dependent): entries of removed
        // neighbours rewrite their old values; inconsistencies are collected in `bad`.
        let mut bad = false;
        for oi in 0..self.nout {
            let k = self.outs[oi] as usize;
            let v = self.verts[k];
            for r in 0..3 {
                let j = v.adj[r] as usize;
                let keep = self.mark[j] != stamp;
                let (a, b) = (v.t[r] as usize, v.t[(r + 1) % 3]);
                let aj = self.verts[j].adj;
                let (m0, m1, m2) = (
                    aj[0] as usize == k,
                    aj[1] as usize == k,
                    aj[2] as usize == k,
                );
                let rj = m1 as u8 + 2 * m2 as u8;
                let old = self.nxt[a];
                bad |= keep & (!(m0 | m1 | m2) | (old != NONE16));
                // (A plain `if`, even masks, is compiled to a branch here.)
                self.nxt[a] = select_unpredictable(keep, b, old);
                let kp = self.kept[a];
                self.kept[a] = select_unpredictable(keep, ((j as u32) << 8) | rj as u32, kp);
                boundary += keep as usize;
                first = select_unpredictable(keep, a as u16, first);
            }
        }
        if bad {
            self.reset_nxt_all();
            return Err(Error::Internal(format!(
                "removed region of cell {} is not a disk",
                self.own
            )));
        }
        if first == NONE16 {
            return Err(Error::Internal(format!(
                "removed region of cell {} has no boundary",
                self.own
            )));
        }
        // Vertex indices are u16: refuse a cut that would overflow them.
        if nv - self.nout + boundary >= NONE16 as usize {
            self.reset_nxt_all();
            return Err(Error::Internal(format!(
                "cell {} would have more than {} vertices",
                self.own,
                NONE16 - 1
            )));
        }
        // New vertices along the cycle take the slots of removed ones, then are appended; each
        // is linked to the kept vertex across its first edge and to its predecessor.
        let nouts = self.nout;
        let mut x = first;
        let mut count = 0usize;
        let mut first_slot = NONE16;
        let mut prev = NONE16;
        loop {
            let y = self.nxt[x as usize];
            if y == NONE16 || count >= boundary {
                self.reset_nxt_all();
                return Err(Error::Internal(format!(
                    "boundary of removed region of cell {} is not a cycle",
                    self.own
                )));
            }
            self.nxt[x as usize] = NONE16;
            let (mut v, r2, err) = self.make_vertex([x, y, e]);
            // Select form (never NaN).
            r2n = if r2 > r2n { r2 } else { r2n };
            en = if err > en { err } else { en };
            let kx = self.kept[x as usize];
            let (j, rj) = ((kx >> 8) as u16, kx & 0xff);
            v.adj[0] = j;
            v.adj[2] = prev;
            let slot = if count < nouts {
                let s = self.outs[count] as usize;
                self.verts[s] = v;
                self.px[s] = v.pos[0];
                self.py[s] = v.pos[1];
                self.pz[s] = v.pos[2];
                if self.has_ferr {
                    self.ferr[s] = err;
                }
                self.vr2[s] = r2;
                self.verr[s] = err;
                s
            } else {
                self.verts.push(v);
                self.px.push(v.pos[0]);
                self.py.push(v.pos[1]);
                self.pz.push(v.pos[2]);
                if self.has_ferr {
                    self.ferr.push(err);
                }
                self.vr2.push(r2);
                self.verr.push(err);
                self.verts.len() - 1
            } as u16;
            self.verts[j as usize].adj[rj as usize] = slot;
            if prev == NONE16 {
                first_slot = slot;
            } else {
                self.verts[prev as usize].adj[1] = slot;
            }
            prev = slot;
            count += 1;
            x = y;
            if x == first {
                break;
            }
        }
        if count != boundary {
            self.reset_nxt_all();
            return Err(Error::Internal(format!(
                "removed region of cell {} has {} boundary edges but a cycle of {}",
                self.own, boundary, count
            )));
        }
        self.verts[prev as usize].adj[1] = first_slot;
        self.verts[first_slot as usize].adj[2] = prev;
        // Removed vertices left over (fewer new than removed): move the last vertices into the
        // holes, re-pointing their neighbours.
        let (mut lo, mut hi) = (count, nouts);
        while lo < hi {
            let last = self.verts.len() - 1;
            if self.outs[hi - 1] as usize == last {
                self.verts.pop();
                hi -= 1;
                continue;
            }
            let h = self.outs[lo] as usize;
            let v = self.verts[last];
            self.verts[h] = v;
            self.px[h] = self.px[last];
            self.py[h] = self.py[last];
            self.pz[h] = self.pz[last];
            if self.has_ferr {
                self.ferr[h] = self.ferr[last];
            }
            self.vr2[h] = self.vr2[last];
            self.verr[h] = self.verr[last];
            for &nb in &v.adj {
                let a = &mut self.verts[nb as usize].adj;
                for s in a.iter_mut() {
                    if *s as usize == last {
                        *s = h as u16;
                    }
                }
            }
            self.verts.pop();
            lo += 1;
        }
        let n = self.verts.len();
        self.px.truncate(n);
        self.py.truncate(n);
        self.pz.truncate(n);
        if self.has_ferr {
            self.ferr.truncate(n);
        }
        self.vr2.truncate(n);
        self.verr.truncate(n);
        self.e_max = if en > self.e_max { en } else { self.e_max };
        self.fe_max = if en > self.fe_max { en } else { self.fe_max };
        if stale {
            self.update_radius();
        } else if r2n > self.r2max {
            self.r2max = r2n;
            self.rmax = r2n.sqrt() * (1.0 + 4.0 * U);
        }
        Ok(true)
    }

    /// Clears every boundary mark (error paths only).
    fn reset_nxt_all(&mut self) {
        self.nxt.fill(NONE16);
    }
}
