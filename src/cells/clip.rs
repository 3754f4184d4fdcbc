//! Half-space clipping of a convex cell with exact signs.
//!
//! The cell is kept in the *dual* form used by meshless Voronoi codes: a list of planes and a
//! list of vertices, each vertex an oriented triple of plane indices `(a, b, c)` (the three faces
//! around it, counter-clockwise seen from outside, so that `H_w = det(n_a, n_b, n_c) > 0`). The
//! triples form a triangulated sphere dual to the polytope. Because every decision is a
//! perturbed exact sign, the polytope is always *simple* (exactly three planes per vertex).
//!
//! Clipping by plane `e`: the vertices beyond `e` are removed; the boundary of the removed
//! triangles is one cycle of dual edges `x → y` (each a polytope edge crossing `e`), and each
//! becomes a new vertex `(x, y, e)`, keeping the orientation of the removed triangle.

use crate::error::{Error, Result};
use crate::geom::predicates::{
    exact_vertex, side_exact_sos, side_filtered, FPlane, FVertex, Gen, PlaneSrc, XPlane, U,
};
use crate::geom::Vec3;

/// A plane of a cell under construction.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LPlane {
    pub gen: Gen,
    pub src: PlaneSrc,
    pub f: FPlane,
}

/// A vertex of a cell under construction.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Vert {
    /// Local plane indices, counter-clockwise seen from outside.
    pub t: [u16; 3],
    pub fv: FVertex,
    /// Cell-relative position.
    pub pos: Vec3,
    /// Certified upper bound on |exact position|².
    pub r2: f64,
    /// Certified bound on |position − exact position|.
    pub err: f64,
}

/// A convex cell under construction, with reusable buffers.
#[derive(Debug)]
pub(crate) struct ClipCell {
    pub p: Vec3,
    pub own: u32,
    pub period: Vec3,
    pub planes: Vec<LPlane>,
    exact: Vec<Option<XPlane>>,
    pub verts: Vec<Vert>,
    /// Certified upper bound on max |v|² over vertices.
    pub r2max: f64,
    /// Seed id → coordinates of the planes' generators (built by `finish`).
    pub(crate) coord_cache: Vec<(i64, Vec3)>,
    /// Set when a tie could not be resolved by the symbolic perturbation.
    pub unresolved: bool,
    /// Set when any exact tie (zero unperturbed sign) occurred: only then can the perturbed
    /// polytope have zero-length edges or zero-area faces to merge.
    pub degenerate: bool,
    /// Scratch of the fast measures: per-plane corner starts, corners.
    m_start: Vec<u32>,
    m_corners: Vec<(u32, u16, u16)>,
    /// Largest vertex position error bound.
    pub e_max: f64,
    px: Vec<f64>,
    py: Vec<f64>,
    pz: Vec<f64>,
    vals: Vec<f64>,
    side: Vec<i8>,
    edges: Vec<(u16, u16)>,
    ekeys: Vec<u32>,
    ekey: [u32; ETAB],
    estamp: [u32; ETAB],
    estamp_gen: u32,
    nxt: Vec<u16>,
}

impl Default for ClipCell {
    fn default() -> Self {
        ClipCell {
            p: [0.0; 3],
            own: 0,
            period: [0.0; 3],
            planes: Vec::new(),
            exact: Vec::new(),
            verts: Vec::new(),
            r2max: 0.0,
            unresolved: false,
            degenerate: false,
            m_start: Vec::new(),
            m_corners: Vec::new(),
            coord_cache: Vec::new(),
            e_max: 0.0,
            px: Vec::new(),
            py: Vec::new(),
            pz: Vec::new(),
            vals: Vec::new(),
            side: Vec::new(),
            edges: Vec::new(),
            ekeys: Vec::new(),
            ekey: [0; ETAB],
            estamp: [0; ETAB],
            estamp_gen: 0,
            nxt: Vec::new(),
        }
    }
}

const NONE16: u16 = u16::MAX;
/// Slots of the per-clip edge hash table (a power of two).
const ETAB: usize = 128;

impl ClipCell {
    /// Resets to the box `[lo, hi]` around seed `p` (cell-relative planes). `gens` and `srcs`
    /// give the six planes in order x-lo, x-hi, y-lo, y-hi, z-lo, z-hi.
    pub fn reset_box(&mut self, p: Vec3, own: u32, period: Vec3, box_planes: [(Gen, PlaneSrc); 6]) {
        self.p = p;
        self.own = own;
        self.period = period;
        self.planes.clear();
        self.exact.clear();
        self.verts.clear();
        self.unresolved = false;
        self.degenerate = false;
        for (gen, src) in box_planes {
            let f = FPlane::new(&src, &p, &period);
            self.planes.push(LPlane { gen, src, f });
            self.exact.push(None);
        }
        for sx in 0..2u16 {
            for sy in 0..2u16 {
                for sz in 0..2u16 {
                    let (a, b, c) = (sx, 2 + sy, 4 + sz);
                    // det(n_x, n_y, n_z) = product of the three signs; swap to make it positive.
                    let neg = (sx == 0) ^ (sy == 0) ^ (sz == 0);
                    let t = if neg { [b, a, c] } else { [a, b, c] };
                    let v = self.make_vertex(t);
                    self.verts.push(v);
                }
            }
        }
        self.update_r2max();
    }

    fn make_vertex(&mut self, t: [u16; 3]) -> Vert {
        let (a, b, c) = (
            &self.planes[t[0] as usize].f,
            &self.planes[t[1] as usize].f,
            &self.planes[t[2] as usize].f,
        );
        let fv = FVertex::new(a, b, c);
        let (pos, r2, err) = match fv.position_error() {
            Some(err) => {
                let pos = fv.position();
                let r = (pos[0] * pos[0] + pos[1] * pos[1] + pos[2] * pos[2]).sqrt() + err;
                (pos, r * r * (1.0 + 8.0 * U), err)
            }
            None => {
                // Nearly degenerate vertex: take the position from the exact homogeneous form.
                let h = self.exact_homogeneous(t);
                let w = h[3];
                let pos = [h[0] / w, h[1] / w, h[2] / w];
                let r = (pos[0] * pos[0] + pos[1] * pos[1] + pos[2] * pos[2]).sqrt();
                let err = 16.0 * U * r;
                let r = r * (1.0 + 16.0 * U);
                (pos, r * r * (1.0 + 8.0 * U), err)
            }
        };
        Vert {
            t,
            fv,
            pos,
            r2,
            err,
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
    pub fn fast_numbers(&mut self) -> Result<(f64, f64, u32, u32, u32, bool)> {
        let nv = self.verts.len();
        let np = self.planes.len();
        self.m_start.clear();
        self.m_start.resize(np + 2, 0);
        for v in &self.verts {
            for &p in &v.t {
                self.m_start[p as usize + 2] += 1;
            }
        }
        for i in 0..np {
            self.m_start[i + 2] += self.m_start[i + 1];
        }
        self.m_corners.clear();
        self.m_corners.resize(3 * nv, (0, 0, 0));
        for (k, v) in self.verts.iter().enumerate() {
            let t = v.t;
            for r in 0..3 {
                let (x, y, z) = (t[r], t[(r + 1) % 3], t[(r + 2) % 3]);
                let slot = &mut self.m_start[x as usize + 1];
                self.m_corners[*slot as usize] = (k as u32, y, z);
                *slot += 1;
            }
        }
        let (mut vol, mut area) = (0.0, 0.0);
        let mut faces = 0u32;
        let mut wall = false;
        for x in 0..np {
            let cs = &self.m_corners[self.m_start[x] as usize..self.m_start[x + 1] as usize];
            if cs.is_empty() {
                continue;
            }
            if cs.len() < 3 {
                return Err(Error::Internal(format!(
                    "cell {}: face with {} corners",
                    self.own,
                    cs.len()
                )));
            }
            faces += 1;
            if matches!(self.planes[x].gen, Gen::Wall(_)) {
                wall = true;
            }
            let o = self.verts[cs[0].0 as usize].pos;
            let (mut z, mut prev) = (cs[0].2, [0.0f64; 3]);
            let mut first = true;
            let mut a = [0.0f64; 3];
            let mut steps = 0usize;
            loop {
                let Some(&(k, _, z2)) = cs.iter().find(|c| c.1 == z) else {
                    return Err(Error::Internal(format!(
                        "cell {}: broken face fan",
                        self.own
                    )));
                };
                steps += 1;
                if k == cs[0].0 || steps > cs.len() {
                    break;
                }
                let p = self.verts[k as usize].pos;
                let rel = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
                if !first {
                    let c = crate::geom::cross(&prev, &rel);
                    a = [a[0] + c[0], a[1] + c[1], a[2] + c[2]];
                    vol += crate::geom::dot(&o, &c);
                }
                first = false;
                prev = rel;
                z = z2;
            }
            if steps != cs.len() {
                return Err(Error::Internal(format!(
                    "cell {}: face fan is not one cycle",
                    self.own
                )));
            }
            area += 0.5 * crate::geom::norm(&a);
        }
        Ok((vol / 6.0, area, faces, nv as u32, (3 * nv / 2) as u32, wall))
    }

    /// Unperturbed exact sign of vertex `k` against plane `e` (0 when it lies on the plane).
    pub fn unperturbed_side(&mut self, k: usize, e: u16) -> i8 {
        let v = self.verts[k];
        if let Some(s) = side_filtered(&v.fv, &self.planes[e as usize].f) {
            return s;
        }
        self.exact_side(v.t, e).0
    }

    fn update_maxima(&mut self) {
        let (mut r2, mut e) = (0.0f64, 0.0f64);
        for v in &self.verts {
            r2 = r2.max(v.r2);
            e = e.max(v.err);
        }
        self.r2max = r2;
        self.e_max = e;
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
    }

    fn update_r2max(&mut self) {
        let n = self.verts.len();
        self.px.resize(n, 0.0);
        self.py.resize(n, 0.0);
        self.pz.resize(n, 0.0);
        let (mut r2, mut e) = (0.0f64, 0.0f64);
        for (k, v) in self.verts.iter().enumerate() {
            r2 = r2.max(v.r2);
            e = e.max(v.err);
            self.px[k] = v.pos[0];
            self.py[k] = v.pos[1];
            self.pz[k] = v.pos[2];
        }
        self.r2max = r2;
        self.e_max = e;
    }

    /// Certified classification from the vertex positions alone: `side[k]` = +1 (certainly
    /// beyond the plane), −1 (certainly inside) or 0 (undecided: the per-vertex filter and the
    /// exact test decide). Returns (number certainly beyond, any undecided). The slack bounds
    /// |n_exact·v_exact − n·pos| + |d_exact − d| + the rounding of `n·pos`, using the global
    /// bounds on vertex distances and position errors.
    #[inline]
    fn classify_by_position(&mut self, f: &FPlane) -> (usize, bool) {
        let [nx, ny, nz] = f.n;
        let l2 = (nx * nx + ny * ny + nz * nz).sqrt();
        let l1 = nx.abs() + ny.abs() + nz.abs();
        let r = self.radius_bound();
        let e = self.e_max;
        let slack = (l2 * (1.0 + 4.0 * U) * e
            + 1.75 * f.en * (r + e)
            + f.ed
            + 4.0 * U * (1.0 + 1e-6) * (l1 * (r + e) + f.md))
            * (1.0 + 64.0 * U);
        let (lo, hi) = (f.d - slack, f.d + slack);
        let n = self.px.len();
        self.vals.resize(n, 0.0);
        {
            let (px, py, pz) = (&self.px[..n], &self.py[..n], &self.pz[..n]);
            let vals = &mut self.vals[..n];
            for k in 0..n {
                vals[k] = nx * px[k] + ny * py[k] + nz * pz[k];
            }
        }
        self.side.clear();
        if !self.vals.iter().any(|&v| v >= lo) {
            // Every vertex certainly inside: the common case of a plane that misses the cell.
            return (0, false);
        }
        self.side.resize(n, 0);
        let mut nout = 0usize;
        let mut undecided = 0usize;
        for (sd, &v) in self.side.iter_mut().zip(self.vals.iter()) {
            let out = (v > hi) as i8;
            let inn = (v < lo) as i8;
            *sd = out - inn;
            nout += out as usize;
            undecided += (1 - out - inn) as usize;
        }
        (nout, undecided > 0)
    }

    /// Certified upper bound on the distance from the seed to the farthest vertex.
    #[inline]
    pub fn radius_bound(&self) -> f64 {
        self.r2max.sqrt() * (1.0 + 4.0 * U)
    }

    /// Clips by the plane of `gen`/`src`. Returns whether the cell changed.
    ///
    /// # Errors
    /// [`Error::Internal`] if the removed region is not a disk (a broken invariant).
    pub fn clip(&mut self, gen: Gen, src: PlaneSrc) -> Result<bool> {
        let f = FPlane::new(&src, &self.p, &self.period);
        let nv = self.verts.len();
        let (mut nout, mut pending) = self.classify_by_position(&f);
        if pending {
            // The per-vertex filter (tighter: each vertex's own error bounds).
            pending = false;
            for k in 0..nv {
                if self.side[k] == 0 {
                    let s = side_filtered(&self.verts[k].fv, &f).unwrap_or(0);
                    pending |= s == 0;
                    self.side[k] = s;
                    nout += (s > 0) as usize;
                }
            }
        }
        if nout == 0 && !pending {
            return Ok(false);
        }
        if self.planes.len() >= NONE16 as usize - 1 {
            return Err(Error::Internal("cell has too many planes".into()));
        }
        let e = self.planes.len() as u16;
        self.planes.push(LPlane { gen, src, f });
        self.exact.push(None);
        if pending {
            for k in 0..nv {
                if self.side[k] == 0 {
                    let t = self.verts[k].t;
                    let mut s = self.exact_side(t, e).1;
                    if s == 0 {
                        // Unresolvable tie: keep the vertex (a consistent choice for this
                        // cell); the builder refuses the cell afterwards.
                        self.unresolved = true;
                        s = -1;
                    }
                    self.side[k] = s;
                    nout += (s > 0) as usize;
                }
            }
            if nout == 0 {
                self.planes.pop();
                self.exact.pop();
                return Ok(false);
            }
        }
        if nout == nv {
            return Err(Error::Internal(format!(
                "plane {:?} removes every vertex of cell {}",
                gen, self.own
            )));
        }
        // Dual edges of removed triangles; interior ones come in opposite pairs.
        self.edges.clear();
        for k in 0..nv {
            if self.side[k] > 0 {
                let t = self.verts[k].t;
                self.edges.push((t[0], t[1]));
                self.edges.push((t[1], t[2]));
                self.edges.push((t[2], t[0]));
            }
        }
        let m = self.edges.len();
        let mut boundary = 0usize;
        if self.nxt.len() < self.planes.len() {
            self.nxt.resize(self.planes.len(), NONE16);
        }
        let mut first = NONE16;
        // Interior dual edges come in opposite pairs: detect them with a small open-addressing
        // table stamped per clip (no clearing), or by sorting when the removed region is large.
        let small = m <= ETAB / 2;
        if small {
            self.estamp_gen = self.estamp_gen.wrapping_add(1);
            if self.estamp_gen == 0 {
                self.estamp = [0; ETAB];
                self.estamp_gen = 1;
            }
            for &(a, b) in &self.edges {
                let key = ((a as u32) << 16) | b as u32;
                let mut h = (key.wrapping_mul(0x9E37_79B1) >> 25) as usize & (ETAB - 1);
                while self.estamp[h] == self.estamp_gen {
                    h = (h + 1) & (ETAB - 1);
                }
                self.estamp[h] = self.estamp_gen;
                self.ekey[h] = key;
            }
        } else {
            self.ekeys.clear();
            self.ekeys.extend(
                self.edges
                    .iter()
                    .map(|&(a, b)| ((a as u32) << 16) | b as u32),
            );
            self.ekeys.sort_unstable();
        }
        for i in 0..m {
            let (a, b) = self.edges[i];
            let rev = ((b as u32) << 16) | a as u32;
            let interior = if small {
                let mut h = (rev.wrapping_mul(0x9E37_79B1) >> 25) as usize & (ETAB - 1);
                let mut found = false;
                while self.estamp[h] == self.estamp_gen {
                    if self.ekey[h] == rev {
                        found = true;
                        break;
                    }
                    h = (h + 1) & (ETAB - 1);
                }
                found
            } else {
                self.ekeys.binary_search(&rev).is_ok()
            };
            if !interior {
                if self.nxt[a as usize] != NONE16 {
                    self.reset_nxt();
                    return Err(Error::Internal(format!(
                        "removed region of cell {} is not a disk",
                        self.own
                    )));
                }
                self.nxt[a as usize] = b;
                boundary += 1;
                if first == NONE16 {
                    first = a;
                }
            }
        }
        // New vertices along the cycle take the slots of removed ones (in index order), then
        // are appended; the inside vertices stay where they are.
        let mut hole = 0usize;
        let mut x = first;
        let mut count = 0usize;
        loop {
            let y = self.nxt[x as usize];
            if y == NONE16 || count > boundary {
                self.reset_nxt();
                return Err(Error::Internal(format!(
                    "boundary of removed region of cell {} is not a cycle",
                    self.own
                )));
            }
            let v = self.make_vertex([x, y, e]);
            while hole < nv && self.side[hole] <= 0 {
                hole += 1;
            }
            if hole < nv {
                self.verts[hole] = v;
                self.px[hole] = v.pos[0];
                self.py[hole] = v.pos[1];
                self.pz[hole] = v.pos[2];
                hole += 1;
            } else {
                self.verts.push(v);
                self.px.push(v.pos[0]);
                self.py.push(v.pos[1]);
                self.pz.push(v.pos[2]);
            }
            count += 1;
            x = y;
            if x == first {
                break;
            }
        }
        // Removed vertices left over (fewer new than removed): compact them away.
        while hole < nv && self.side[hole] <= 0 {
            hole += 1;
        }
        if hole < nv {
            let mut w = hole;
            for k in hole..self.verts.len() {
                let keep = k >= nv || self.side[k] <= 0;
                if keep {
                    self.verts[w] = self.verts[k];
                    w += 1;
                }
            }
            self.verts.truncate(w);
            self.rebuild_soa();
        }
        self.reset_nxt();
        if count != boundary {
            return Err(Error::Internal(format!(
                "removed region of cell {} has {} boundary edges but a cycle of {}",
                self.own, boundary, count
            )));
        }
        self.update_maxima();
        Ok(true)
    }

    fn reset_nxt(&mut self) {
        for &(a, _) in &self.edges {
            self.nxt[a as usize] = NONE16;
        }
    }
}
