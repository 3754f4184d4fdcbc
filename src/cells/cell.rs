//! The finished Voronoi cell, and the exact merge of what the perturbation split.

use super::clip::ClipCell;
use crate::error::{Error, Result};
use crate::geom::predicates::{exact_vertex, FPlane, FVertex, Gen, PlaneSrc, XPlane};
use crate::geom::{add, cross, dot, norm, polygon_area_vector, scale, sub, Vec3};

/// A generator in a vertex key: `id ≥ 0` a seed (with its periodic image shift), `id < 0` a wall
/// (−1 … −6 for x0, x1, y0, y1, z0, z1; shift zero).
pub type GenKey = (i64, [i32; 3]);

/// A Voronoi vertex of the perturbed (simple) tessellation, identified by its four generators
/// (the cell's seed and the three planes through it), sorted and translated so that the
/// smallest seed id has shift zero. The same vertex has the same key in every cell it belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VertexKey(pub [GenKey; 4]);

/// A face of a cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Face {
    /// Neighbour seed id (≥ 0) or wall id (−1 … −6 for x0, x1, y0, y1, z0, z1).
    pub neighbor: i64,
    /// Periodic image shift of the neighbour (in periods; zero for walls and non-periodic).
    pub shift: [i32; 3],
    /// Area.
    pub area: f64,
    /// Outward unit normal.
    pub normal: Vec3,
}

/// A finished Voronoi cell: a convex polyhedron around its seed.
///
/// Invariants (checked by [`Cell::validate`]): faces are convex polygons listed
/// counter-clockwise seen from outside, `face_start` has `faces.len() + 1` entries and indexes
/// `face_verts`, each vertex index is `< vertices.len()`, V − E + F = 2, and the face area
/// vectors sum to zero.
///
/// Numerical contract: the combinatorics (which faces, which vertices, which vertices coincide)
/// are exact; positions, areas and volumes are `f64` constructions accurate to O(ε·size).
#[derive(Clone, Debug, Default)]
pub struct Cell {
    /// Seed id.
    pub id: u32,
    /// Seed position.
    pub seed: Vec3,
    /// Volume.
    pub volume: f64,
    /// Surface area.
    pub area: f64,
    /// Centroid.
    pub centroid: Vec3,
    /// Vertex positions (absolute; periodic cells may extend beyond the box).
    pub vertices: Vec<Vec3>,
    /// For vertex `k`, `vkeys[vkey_start[k]..vkey_start[k+1]]` are the keys of the perturbed
    /// vertices that coincide there (one key for a non-degenerate vertex).
    pub vkey_start: Vec<u32>,
    /// Perturbed vertex keys (see `vkey_start`).
    pub vkeys: Vec<VertexKey>,
    /// For vertex `k`: the periodic shift, relative to this cell's seed, of the frame seed (the
    /// smallest seed) of its first key `vkeys[vkey_start[k]]` (zero outside periodic domains).
    /// Together they locate the exact vertex: see `Tessellation::vertex_plane_side`.
    pub vframe: Vec<[i32; 3]>,
    /// Faces.
    pub faces: Vec<Face>,
    /// CSR start of each face's vertex loop in `face_verts`.
    pub face_start: Vec<u32>,
    /// Vertex loops of the faces (indices into `vertices`), counter-clockwise from outside.
    pub face_verts: Vec<u32>,
    /// Number of edges.
    pub n_edges: usize,
    /// Whether any face is a wall.
    pub touches_wall: bool,
}

impl Cell {
    /// Number of faces.
    pub fn n_faces(&self) -> usize {
        self.faces.len()
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.vertices.len()
    }

    /// Vertex indices of face `f`, counter-clockwise seen from outside.
    pub fn face_vertices(&self, f: usize) -> &[u32] {
        &self.face_verts[self.face_start[f] as usize..self.face_start[f + 1] as usize]
    }

    /// Keys of vertex `k` (one per coinciding perturbed vertex).
    pub fn vertex_keys(&self, k: usize) -> &[VertexKey] {
        &self.vkeys[self.vkey_start[k] as usize..self.vkey_start[k + 1] as usize]
    }

    /// The generator ids of vertex `k` (seeds ≥ 0, walls < 0), sorted and unique.
    pub fn vertex_generators(&self, k: usize) -> Vec<i64> {
        let mut g: Vec<i64> = self
            .vertex_keys(k)
            .iter()
            .flat_map(|key| key.0.iter().map(|x| x.0))
            .collect();
        g.sort_unstable();
        g.dedup();
        g
    }

    /// Checks the cell's invariants: Euler's formula, closed surface (every edge in exactly two
    /// faces, opposite directions), outward normals, area vectors summing to ~0.
    ///
    /// # Errors
    /// [`Error::Internal`] describing the first violation.
    pub fn validate(&self) -> Result<()> {
        let v = self.n_vertices() as i64;
        let f = self.n_faces() as i64;
        let e = self.n_edges as i64;
        if v - e + f != 2 {
            return Err(Error::Internal(format!(
                "cell {}: Euler V-E+F = {}-{}+{} != 2",
                self.id, v, e, f
            )));
        }
        let mut dir: Vec<(u32, u32)> = Vec::with_capacity(self.face_verts.len());
        for fi in 0..self.faces.len() {
            let l = self.face_vertices(fi);
            if l.len() < 3 {
                return Err(Error::Internal(format!(
                    "cell {}: face with {} vertices",
                    self.id,
                    l.len()
                )));
            }
            for k in 0..l.len() {
                dir.push((l[k], l[(k + 1) % l.len()]));
            }
        }
        dir.sort_unstable();
        for w in dir.windows(2) {
            if w[0] == w[1] {
                return Err(Error::Internal(format!(
                    "cell {}: edge {:?} used twice in one direction",
                    self.id, w[0]
                )));
            }
        }
        for &(a, b) in &dir {
            if dir.binary_search(&(b, a)).is_err() {
                return Err(Error::Internal(format!(
                    "cell {}: edge ({a},{b}) has no opposite",
                    self.id
                )));
            }
        }
        if dir.len() != 2 * self.n_edges {
            return Err(Error::Internal(format!(
                "cell {}: edge count mismatch",
                self.id
            )));
        }
        let mut sum = [0.0; 3];
        for (fi, face) in self.faces.iter().enumerate() {
            let pts: Vec<Vec3> = self
                .face_vertices(fi)
                .iter()
                .map(|&k| self.vertices[k as usize])
                .collect();
            let a = polygon_area_vector(&pts);
            sum = add(&sum, &a);
            let c = pts.iter().fold([0.0; 3], |s, p| add(&s, p));
            let c = scale(&c, 1.0 / pts.len() as f64);
            // Outward: the seed is not beyond the face (it may lie on it: seeds on walls).
            let scale = norm(&sub(&c, &self.seed)) + self.area.sqrt();
            if face.area > 1e-9 * self.area
                && dot(&sub(&c, &self.seed), &face.normal) < -1e-9 * scale
            {
                return Err(Error::Internal(format!(
                    "cell {}: face {} normal points inward",
                    self.id, fi
                )));
            }
        }
        if norm(&sum) > 1e-9 * self.area.max(f64::MIN_POSITIVE) {
            return Err(Error::Internal(format!(
                "cell {}: surface not closed (Σ area vectors = {:?})",
                self.id, sum
            )));
        }
        Ok(())
    }
}

fn gen_key(g: Gen) -> GenKey {
    match g {
        Gen::Seed { id, shift } => (id as i64, shift),
        Gen::Wall(k) => (-(k as i64) - 1, [0; 3]),
    }
}

/// Canonical key of the perturbed vertex `own ∪ gens`.
fn vertex_key(own: u32, gens: [Gen; 3]) -> (VertexKey, [i32; 3]) {
    let mut k = [
        (own as i64, [0i32; 3]),
        gen_key(gens[0]),
        gen_key(gens[1]),
        gen_key(gens[2]),
    ];
    // Translate so that the smallest seed (id, then shift) has shift zero.
    let base = k
        .iter()
        .filter(|g| g.0 >= 0)
        .min()
        .map(|g| g.1)
        .unwrap_or([0; 3]);
    for g in k.iter_mut() {
        if g.0 >= 0 {
            g.1 = [g.1[0] - base[0], g.1[1] - base[1], g.1[2] - base[2]];
        }
    }
    k.sort_unstable();
    (VertexKey(k), base)
}

/// Whether perturbed vertex `key` lies on the face between the cell's seed (shift 0, i.e. `base`
/// in key coordinates is −`base_shift`) and generator `(neighbor, shift)`.
fn key_on_face(key: &VertexKey, base: [i32; 3], own: u32, neighbor: i64, shift: [i32; 3]) -> bool {
    let own_k: [i32; 3] = std::array::from_fn(|k| -base[k]);
    let has = |id: i64, sh: [i32; 3]| key.0.iter().any(|g| g.0 == id && (id < 0 || g.1 == sh));
    if !has(own as i64, own_k) {
        return false;
    }
    if neighbor < 0 {
        has(neighbor, [0; 3])
    } else {
        has(neighbor, std::array::from_fn(|k| own_k[k] + shift[k]))
    }
}

/// The smallest key of a vertex group that lies on the given face (both cells of the face see
/// the same set), or the smallest key overall.
fn face_key(
    group: &[(VertexKey, [i32; 3])],
    own: u32,
    neighbor: i64,
    shift: [i32; 3],
) -> (VertexKey, [i32; 3]) {
    group
        .iter()
        .copied()
        .filter(|(k, b)| key_on_face(k, *b, own, neighbor, shift))
        .min()
        .unwrap_or(group[0])
}

struct Dsu(Vec<u32>);
impl Dsu {
    fn find(&mut self, x: u32) -> u32 {
        let mut r = x;
        while self.0[r as usize] != r {
            r = self.0[r as usize];
        }
        let mut y = x;
        while self.0[y as usize] != r {
            let n = self.0[y as usize];
            self.0[y as usize] = r;
            y = n;
        }
        r
    }
    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            // Smaller index is the representative, for determinism.
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.0[hi as usize] = lo;
        }
    }
}

impl ClipCell {
    /// Input coordinates of seed `id` (the cell's own seed or one of its plane generators).
    fn seed_coords(&self, id: i64) -> Vec3 {
        if id == self.own as i64 {
            return self.p;
        }
        match self.coord_cache.binary_search_by_key(&id, |x| x.0) {
            Ok(i) => self.coord_cache[i].1,
            Err(_) => self.p,
        }
    }

    /// Builds the id → coordinates table used by `seed_coords`.
    fn build_coord_cache(&mut self) {
        self.coord_cache.clear();
        for pl in &self.planes {
            if let (Gen::Seed { id, .. }, PlaneSrc::Bisector { q, .. }) = (pl.gen, pl.src) {
                self.coord_cache.push((id as i64, q));
            }
        }
        self.coord_cache.sort_unstable_by_key(|x| x.0);
        self.coord_cache.dedup_by_key(|x| x.0);
    }

    fn wall_src(&self, wall: i64) -> Option<PlaneSrc> {
        self.planes
            .iter()
            .find(|pl| gen_key(pl.gen).0 == wall)
            .map(|pl| pl.src)
    }

    /// Absolute position of the image `frame` (an (id, shift) relative to the cell's seed).
    fn frame_origin(&self, frame: &GenKey) -> Vec3 {
        let q = self.seed_coords(frame.0);
        std::array::from_fn(|k| q[k] + frame.1[k] as f64 * self.period[k])
    }

    /// Offset from the image `to` to the image `from` (both relative to the cell's seed):
    /// `(q_from − q_to) + (s_from − s_to)∘L`, evaluated identically in every cell.
    fn frame_offset(&self, from: &GenKey, to: &GenKey) -> Vec3 {
        let a = self.seed_coords(from.0);
        let b = self.seed_coords(to.0);
        std::array::from_fn(|k| (a[k] - b[k]) + (from.1[k] - to.1[k]) as f64 * self.period[k])
    }

    /// The position of the vertex with `key`, computed in the frame of the key's smallest seed;
    /// returns it with that frame expressed relative to the cell's seed.
    /// `base` is the shift, relative to the cell's seed, of the key's frame seed.
    fn canonical_position(&mut self, key: &VertexKey, base: [i32; 3]) -> (Vec3, GenKey) {
        let m = key
            .0
            .iter()
            .copied()
            .filter(|g| g.0 >= 0)
            .min()
            .unwrap_or((self.own as i64, [0; 3]));
        // Frame m relative to the cell's seed.
        let frame: GenKey = (m.0, base);
        let pm = self.seed_coords(m.0);
        let mut srcs = [PlaneSrc::Wall {
            axis: 0,
            upper: false,
            w: 0.0,
        }; 3];
        let mut ns = 0;
        let mut skipped = false;
        for g in key.0.iter() {
            if *g == m && !skipped {
                skipped = true;
                continue;
            }
            if ns == 3 {
                break;
            }
            if g.0 >= 0 {
                srcs[ns] = PlaneSrc::Bisector {
                    q: self.seed_coords(g.0),
                    shift: std::array::from_fn(|k| g.1[k] - m.1[k]),
                };
                ns += 1;
            } else if let Some(src) = self.wall_src(g.0) {
                srcs[ns] = src;
                ns += 1;
            }
        }
        if ns != 3 {
            return (
                sub(&self.verts[0].pos, &[0.0; 3]),
                (self.own as i64, [0; 3]),
            );
        }
        let f: Vec<FPlane> = srcs
            .iter()
            .map(|s| FPlane::new(s, &pm, &self.period))
            .collect();
        let fv = FVertex::new(&f[0], &f[1], &f[2]);
        if let Some(err) = fv.position_error() {
            let v = fv.position();
            // Well-conditioned: keep the f64 construction. Ill-conditioned (condition ≳ 1e3):
            // take the exact homogeneous coordinates, so volumes stay accurate for clustered seeds.
            if err <= 1024.0 * crate::geom::predicates::U * norm(&v) {
                return (v, frame);
            }
        }
        let x: Vec<XPlane> = srcs
            .iter()
            .map(|s| XPlane::new(s, &pm, &self.period))
            .collect();
        let h = exact_vertex(&x[0], &x[1], &x[2]);
        let w = h[3].estimate();
        (
            [
                h[0].estimate() / w,
                h[1].estimate() / w,
                h[2].estimate() / w,
            ],
            frame,
        )
    }

    /// Position of vertex `i` for the area of the face with `neighbor`/`shift`: from the
    /// smallest key on that face, so that both cells of the face use the same bits.
    fn face_vertex_position(
        &mut self,
        canon: &[(Vec3, GenKey)],
        groups: &[&[(VertexKey, [i32; 3])]],
        i: usize,
        neighbor: i64,
        shift: [i32; 3],
    ) -> (Vec3, GenKey) {
        let g = groups[i];
        if g.len() == 1 {
            return canon[i];
        }
        let (k, b) = face_key(g, self.own, neighbor, shift);
        if k == g[0].0 {
            return canon[i];
        }
        self.canonical_position(&k, b)
    }

    /// Builds the output cell: face loops from the dual triangles, exact merge of coincident
    /// vertices (zero-length edges known from exact zero signs), removal of zero-area faces,
    /// and the geometric measures.
    pub(crate) fn finish(&mut self) -> Result<Cell> {
        self.build_coord_cache();
        let nv = self.verts.len();
        let np = self.planes.len();
        // Corners of each plane: (vertex, the plane after, the plane before) in CCW order
        // around the vertex, i.e. for t rotated to (x, y, z): entry (k, y, z) under x.
        let mut cstart = vec![0u32; np + 1];
        for v in &self.verts {
            for &p in &v.t {
                cstart[p as usize + 1] += 1;
            }
        }
        for i in 0..np {
            cstart[i + 1] += cstart[i];
        }
        let mut fill = cstart.clone();
        let mut corners = vec![(0u32, 0u16, 0u16); 3 * nv];
        for (k, v) in self.verts.iter().enumerate() {
            let t = v.t;
            for r in 0..3 {
                let (x, y, z) = (t[r], t[(r + 1) % 3], t[(r + 2) % 3]);
                corners[fill[x as usize] as usize] = (k as u32, y, z);
                fill[x as usize] += 1;
            }
        }
        // Face loops over perturbed vertices.
        let mut loops: Vec<(u16, Vec<u32>)> = Vec::new();
        let mut dsu = Dsu((0..nv as u32).collect());
        for x in 0..np {
            let cs = &corners[cstart[x] as usize..cstart[x + 1] as usize];
            if cs.is_empty() {
                continue;
            }
            let mut lp = Vec::with_capacity(cs.len());
            let (mut k, _, mut z) = cs[0];
            for _ in 0..cs.len() {
                lp.push(k);
                // Next corner around x: the one whose "after" plane is our "before" plane.
                match cs.iter().find(|c| c.1 == z) {
                    Some(&(k2, _, z2)) => {
                        k = k2;
                        z = z2;
                    }
                    None => {
                        return Err(Error::Internal(format!(
                            "cell {}: broken face fan",
                            self.own
                        )));
                    }
                }
                if k == cs[0].0 {
                    break;
                }
            }
            if lp.len() != cs.len() || k != cs[0].0 {
                return Err(Error::Internal(format!(
                    "cell {}: face fan is not one cycle",
                    self.own
                )));
            }
            loops.push((x as u16, lp));
        }
        // Zero-length edges: consecutive vertices k1 = (x, y, z), k2 = (x, z, w) coincide iff k1
        // lies exactly on plane w. Each edge is seen from both faces; test it once.
        let mut merges: Vec<(u32, u32)> = Vec::new();
        for (x, lp) in &loops {
            let x = *x;
            let n = lp.len();
            for i in 0..n {
                let k1 = lp[i] as usize;
                let k2 = lp[(i + 1) % n] as usize;
                let t1 = self.verts[k1].t;
                let t2 = self.verts[k2].t;
                // The shared planes are x and z; w is the plane of t2 not in t1.
                let w = match t2.iter().find(|p| !t1.contains(p)) {
                    Some(&w) => w,
                    None => {
                        return Err(Error::Internal(format!(
                            "cell {}: duplicate vertex",
                            self.own
                        )))
                    }
                };
                let z = match t1.iter().find(|&&p| p != x && t2.contains(&p)) {
                    Some(&z) => z,
                    None => return Err(Error::Internal(format!("cell {}: broken edge", self.own))),
                };
                if x < z {
                    merges.push((k1 as u32, ((k2 as u32) << 16) | w as u32));
                }
            }
        }
        for (k1, packed) in merges {
            let (k2, w) = (packed >> 16, (packed & 0xffff) as u16);
            if self.unperturbed_side(k1 as usize, w) == 0 {
                dsu.union(k1, k2);
            }
        }
        // Merged vertex classes, numbered in order of first appearance.
        let mut class_of = vec![u32::MAX; nv];
        let mut reps: Vec<u32> = Vec::new();
        for k in 0..nv as u32 {
            let r = dsu.find(k);
            if class_of[r as usize] == u32::MAX {
                class_of[r as usize] = reps.len() as u32;
                reps.push(r);
            }
        }
        let cls = |dsu: &mut Dsu, class_of: &[u32], k: u32| class_of[dsu.find(k) as usize];
        let mut cell = Cell {
            id: self.own,
            seed: self.p,
            ..Default::default()
        };
        let mut used = vec![false; reps.len()];
        let mut rel_faces: Vec<(u16, Vec<u32>)> = Vec::with_capacity(loops.len());
        for (x, lp) in &loops {
            let mut c: Vec<u32> = Vec::with_capacity(lp.len());
            for &k in lp {
                let ck = cls(&mut dsu, &class_of, k);
                if c.last() != Some(&ck) {
                    c.push(ck);
                }
            }
            while c.len() > 1 && c.first() == c.last() {
                c.pop();
            }
            if c.len() < 3 {
                continue; // zero-area face
            }
            let mut sorted = c.clone();
            sorted.sort_unstable();
            if sorted.windows(2).any(|w| w[0] == w[1]) {
                return Err(Error::Internal(format!(
                    "cell {}: merged face loop revisits a vertex",
                    self.own
                )));
            }
            for &ck in &c {
                used[ck as usize] = true;
            }
            rel_faces.push((*x, c));
        }
        // Renumber the classes that remain on faces.
        let mut newid = vec![u32::MAX; reps.len()];
        let mut nfinal = 0u32;
        for ci in 0..reps.len() {
            if used[ci] {
                newid[ci] = nfinal;
                nfinal += 1;
            }
        }
        // Vertex keys grouped by final vertex (flat CSR: group i is gflat[gstart[i]..gstart[i+1]]).
        let mut gtmp: Vec<(u32, VertexKey, [i32; 3])> = Vec::with_capacity(nv);
        for k in 0..nv as u32 {
            let c = cls(&mut dsu, &class_of, k);
            let nid = newid[c as usize];
            if nid != u32::MAX {
                let t = self.verts[k as usize].t;
                let g = [
                    self.planes[t[0] as usize].gen,
                    self.planes[t[1] as usize].gen,
                    self.planes[t[2] as usize].gen,
                ];
                let (key, base) = vertex_key(self.own, g);
                gtmp.push((nid, key, base));
            }
        }
        gtmp.sort_unstable();
        gtmp.dedup();
        let mut gstart: Vec<usize> = Vec::with_capacity(nfinal as usize + 1);
        let gflat: Vec<(VertexKey, [i32; 3])> = gtmp.iter().map(|x| (x.1, x.2)).collect();
        for (i, x) in gtmp.iter().enumerate() {
            while gstart.len() <= x.0 as usize {
                gstart.push(i);
            }
        }
        gstart.push(gtmp.len());
        let groups: Vec<&[(VertexKey, [i32; 3])]> = (0..nfinal as usize)
            .map(|i| &gflat[gstart[i]..gstart[i + 1]])
            .collect();
        // Canonical positions: each vertex is computed from its smallest key, in the frame of
        // that key's smallest seed, so every cell sharing the vertex gets the same bits.
        let mut canon: Vec<(Vec3, GenKey)> = Vec::with_capacity(nfinal as usize);
        cell.vkey_start.push(0);
        for g in groups.iter() {
            canon.push(self.canonical_position(&g[0].0, g[0].1));
            cell.vframe.push(g[0].1);
            cell.vkeys.extend(g.iter().map(|x| x.0));
            cell.vkey_start.push(cell.vkeys.len() as u32);
        }
        // Cell-relative positions (for the volume and centroid) and absolute ones.
        let rel_pos: Vec<Vec3> = canon
            .iter()
            .map(|(v, frame)| add(v, &self.frame_offset(frame, &(self.own as i64, [0; 3]))))
            .collect();
        let mut vol = 0.0;
        let mut cen = [0.0; 3];
        let mut area = 0.0;
        let mut halfedges = 0usize;
        cell.face_start.push(0);
        for (x, c) in &rel_faces {
            let ids: Vec<u32> = c.iter().map(|&ck| newid[ck as usize]).collect();
            let pts: Vec<Vec3> = ids.iter().map(|&i| rel_pos[i as usize]).collect();
            // Tetrahedra (seed, v0, vk, vk+1).
            for k in 1..pts.len() - 1 {
                let t6 = dot(&pts[0], &cross(&pts[k], &pts[k + 1]));
                vol += t6;
                let s = add(&add(&pts[0], &pts[k]), &pts[k + 1]);
                cen = add(&cen, &scale(&s, t6));
            }
            let gen = self.planes[*x as usize].gen;
            let (neighbor, shift) = gen_key(gen);
            // Face area in a frame and vertex order both cells of the face agree on, so that
            // twin faces get bit-identical areas.
            let own_key: GenKey = (self.own as i64, [0; 3]);
            let frame = if neighbor >= 0 {
                own_key.min((neighbor, shift))
            } else {
                own_key
            };
            let own_is_frame = frame == own_key;
            let mut order: Vec<u32> = ids.clone();
            if !own_is_frame {
                order.reverse();
            }
            let start = (0..order.len())
                .min_by_key(|&i| face_key(groups[order[i] as usize], self.own, neighbor, shift).0)
                .unwrap_or(0);
            order.rotate_left(start);
            let fpts: Vec<Vec3> = order
                .iter()
                .map(|&i| {
                    let (v, vf) =
                        self.face_vertex_position(&canon, &groups, i as usize, neighbor, shift);
                    add(&v, &self.frame_offset(&vf, &frame))
                })
                .collect();
            let av = polygon_area_vector(&fpts);
            let a = norm(&av);
            let normal = if a > 0.0 {
                scale(&av, if own_is_frame { 1.0 / a } else { -1.0 / a })
            } else {
                let n = self.pf[*x as usize].n;
                scale(&n, 1.0 / norm(&n))
            };
            area += a;
            halfedges += c.len();
            if neighbor < 0 {
                cell.touches_wall = true;
            }
            cell.faces.push(Face {
                neighbor,
                shift,
                area: a,
                normal,
            });
            cell.face_verts.extend_from_slice(&ids);
            cell.face_start.push(cell.face_verts.len() as u32);
        }
        cell.volume = vol / 6.0;
        // Centroid of the tetrahedra: Σ (v0+vk+vk+1)/4 · 6V_t / (6V) (the seed is the origin).
        cell.centroid = if vol != 0.0 {
            add(&self.p, &scale(&cen, 1.0 / (4.0 * vol)))
        } else {
            self.p
        };
        cell.area = area;
        cell.n_edges = halfedges / 2;
        cell.vertices = canon
            .iter()
            .map(|(v, frame)| add(&self.frame_origin(frame), v))
            .collect();
        Ok(cell)
    }
}
