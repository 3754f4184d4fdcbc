//! The finished Voronoi cell, and the exact merge of what the perturbation split.

use crate::error::{Error, Result};
use crate::geom::{add, dot, norm, polygon_area_vector, scale, sub, Vec3};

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
