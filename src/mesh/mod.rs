//! Exact face meshes of a tessellation: the mesh model ([`Mesh`]), the streaming mesh visitor,
//! the combinatorial weld and the cell subsets. The file formats are in `io` ([`crate::io::mesh`]
//! dispatches to [`crate::io::vtk`], [`crate::io::ply`], [`crate::io::obj`]).
//!
//! # What is written
//! * **Polyhedra** (`faces_only = false`): every selected cell with all its faces, each face in
//!   the cell's own orientation (counter-clockwise seen from outside the cell, so the right-hand
//!   normal points out of the cell). A face shared by two selected cells therefore appears twice,
//!   once in each cell. VTK/VTU write one `VTK_POLYHEDRON` per cell; PLY and OBJ write the face
//!   polygons of each cell (OBJ: one group `cell_<id>` per cell).
//! * **Faces only** (`faces_only = true`): each face of the selected cells **once**, with both
//!   cell ids: `cell` (the side it is written from) and `neighbor` (the other cell's seed id, or a
//!   wall −1 … −6 for x0, x1, y0, y1, z0, z1). A face between two selected cells is written from
//!   the lower id; a face towards an unselected cell or a wall from the selected cell. The loop is
//!   counter-clockwise seen from outside `cell`: its right-hand normal points from `cell` into
//!   `neighbor`.
//!
//! # Welding
//! Points are welded **combinatorially**: a Voronoi vertex is identified by its generators (the
//! [`VertexKey`]s of the perturbed tessellation), never by rounding coordinates. A degenerate
//! vertex (e.g. the corner of eight cubes) carries several keys; all keys met at one vertex of any
//! cell are united (union-find), so every copy of it welds to one point. The resulting face mesh
//! is watertight and manifold exactly where the tessellation is. The coordinates of a welded point
//! are those of its first occurrence; in a box with walls the copies are bit-identical
//! ([`Mesh::max_weld_offset`] reports the largest difference seen, 0 there).
//!
//! # Periodic domains
//! Each cell is written around its own seed (its vertices may lie outside the box), as
//! [`Cell::vertices`] are. A point is identified by its generators **and** its periodic image
//! (the absolute shift of the key's frame seed), so faces and cells are welded where they touch
//! in space, and the copies of a vertex at different images stay separate points. In face mode a
//! face across the boundary is written once, from the lower-id side (for a cell adjacent to its
//! own image: from the face whose image shift is lexicographically positive), at that cell's
//! image, with both ids.
//!
//! # Memory
//! Cells are streamed ([`Tessellation::visit`]); a cell's geometry is dropped once its faces are
//! appended. The formats need counts and point indices before the connectivity (VTK legacy,
//! PLY), and a degenerate vertex may only be recognised as one point after later cells are seen,
//! so the output itself is buffered: points (24 bytes each), the key → point table (36 bytes per
//! perturbed vertex key, packed, plus hash-table slack), the face loops (4 bytes per face vertex)
//! and the per-face and per-cell data. For a Poisson tessellation of 1e5 cells that measured
//! 1.6 kB per cell at the builder's peak in polyhedra mode (1.2 kB in face mode), 2.3 kB of
//! resident memory per cell in all ([`Mesh::heap_bytes`], [`Mesh::builder_bytes`] and the
//! `vorocosm mesh` summary report the actual figures; docs/mesh.md has the table).

use crate::cells::{Cell, Order, Selection, Tessellation, VertexKey};
use crate::error::{Error, Result};
use crate::geom::{norm, sub, Aabb, Vec3};
use rustc_hash::FxHashMap as HashMap;

/// Which cells to write.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshSelection {
    /// Every reported cell (under an amplify guard: the cells whose seeds are in the inner box).
    All,
    /// The reported cells whose seed lies in the closed box.
    Box(Aabb),
    /// The reported cells whose seed lies in the closed ball `|s − center| ≤ radius` (evaluated
    /// in `f64`; this picks cells, it decides no topology). In a periodic box the distance is not
    /// wrapped: the ball is taken in the box's coordinates.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius (> 0).
        radius: f64,
    },
    /// The reported cells cut by the plane `normal·x = offset`: cells with vertices strictly on
    /// both sides, decided exactly by [`Tessellation::vertex_plane_side`] (the plane symbolically
    /// shifted by +ε, so a cell merely touching the plane from below is not cut, and every point
    /// of the plane lies in exactly the cut cells).
    Plane {
        /// Normal (need not be unit).
        normal: Vec3,
        /// Offset `d` in `n·x = d`.
        offset: f64,
    },
    /// These seed ids (sorted and deduplicated before use).
    Ids(Vec<u32>),
}

/// One cell of a [`Mesh`]: its numbers and its range of faces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshCell {
    /// Seed id.
    pub id: u32,
    /// Volume of the Voronoi cell (from the engine).
    pub volume: f64,
    /// Surface area of the cell.
    pub area: f64,
    /// Number of faces of the cell (all of them, also in face mode).
    pub n_faces: u32,
}

/// A welded polygon mesh of selected cells.
///
/// Faces are in CSR form: face `f` has point indices
/// `face_verts[face_start[f]..face_start[f+1]]`, written from cell `face_cell[f]`
/// towards `face_neighbor[f]`. The faces written from `cells[c]` are
/// `cell_face_start[c]..cell_face_start[c+1]` (in polyhedra mode: all its faces).
///
/// ```
/// use vorocosm::prelude::*;
/// use vorocosm::mesh::{build_mesh, MeshSelection};
/// let t = Tessellation::new(
///     SeedSet::lattice(Lattice::Sc, 2, &Aabb::new([0.0; 3], [1.0; 3])).unwrap(),
///     Domain::cube(1.0),
/// ).unwrap();
/// let m = build_mesh(&t, &MeshSelection::All, true).unwrap();
/// assert_eq!(m.points.len(), 27); // (K+1)³ welded corners
/// assert_eq!(m.n_faces(), 12 + 24); // 12 interior squares, 24 wall squares
/// ```
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Face mode (each face once) or polyhedra mode (each cell with all its faces).
    pub faces_only: bool,
    /// Whether the tessellation was periodic.
    pub periodic: bool,
    /// Welded points.
    pub points: Vec<Vec3>,
    /// CSR starts of the face loops (`n_faces() + 1` entries).
    pub face_start: Vec<u32>,
    /// Face loops (point indices), counter-clockwise seen from outside `face_cell`.
    pub face_verts: Vec<u32>,
    /// The cell each face is written from.
    pub face_cell: Vec<u32>,
    /// The other side: a seed id, or a wall (−1 … −6).
    pub face_neighbor: Vec<i64>,
    /// Face areas (from the engine; twin faces have identical areas).
    pub face_area: Vec<f64>,
    /// Selected cells, in increasing id order.
    pub cells: Vec<MeshCell>,
    /// CSR starts of each cell's faces (`cells.len() + 1` entries).
    pub cell_face_start: Vec<u32>,
    /// Number of distinct perturbed-vertex keys (with their image) seen.
    pub n_keys: usize,
    /// Largest coordinate difference (max norm) between a welded point and any copy of it:
    /// 0 in boxes with walls (positions are canonical); in periodic domains rounding of the
    /// period translation.
    pub max_weld_offset: f64,
    /// Peak heap bytes of the builder (points, key table, faces) when the weld was resolved.
    pub builder_bytes: usize,
}

impl Mesh {
    /// Number of faces.
    pub fn n_faces(&self) -> usize {
        self.face_cell.len()
    }

    /// Point indices of face `f`.
    pub fn face(&self, f: usize) -> &[u32] {
        &self.face_verts[self.face_start[f] as usize..self.face_start[f + 1] as usize]
    }

    /// The faces written from cell number `c` (index into `cells`).
    pub fn cell_faces(&self, c: usize) -> std::ops::Range<usize> {
        self.cell_face_start[c] as usize..self.cell_face_start[c + 1] as usize
    }

    /// Distinct points of cell number `c`, in order of first use. `seen` is scratch of
    /// `points.len()` entries, initially `u32::MAX` (reused across cells without clearing, as the
    /// VTK writers do when they stream the connectivity).
    pub fn cell_points(&self, c: usize, seen: &mut [u32]) -> Vec<u32> {
        let mut out = Vec::new();
        for f in self.cell_faces(c) {
            for &p in self.face(f) {
                if seen[p as usize] != c as u32 {
                    seen[p as usize] = c as u32;
                    out.push(p);
                }
            }
        }
        out
    }

    /// Largest number of vertices of a face.
    pub fn max_face_len(&self) -> usize {
        self.face_start
            .windows(2)
            .map(|w| (w[1] - w[0]) as usize)
            .max()
            .unwrap_or(0)
    }

    /// Heap bytes held by the mesh.
    pub fn heap_bytes(&self) -> usize {
        self.points.capacity() * 24
            + (self.face_start.capacity()
                + self.face_verts.capacity()
                + self.face_cell.capacity()
                + self.cell_face_start.capacity())
                * 4
            + (self.face_neighbor.capacity() + self.face_area.capacity()) * 8
            + self.cells.capacity() * std::mem::size_of::<MeshCell>()
    }
}

impl CellPiece {
    /// The heap memory of the piece (bytes): its vectors' capacities, and 16 bytes of allocator
    /// overhead per vector.
    fn heap_bytes(&self) -> usize {
        16 * 4
            + self.verts.capacity() * std::mem::size_of::<(Vec3, u32)>()
            + self.keys.capacity() * std::mem::size_of::<(VertexKey, [i32; 3])>()
            + self.faces.capacity() * std::mem::size_of::<(i64, f64, u32)>()
            + self.loops.capacity() * 4
    }
}

/// What the parallel map extracts from a cell: the faces to write and the vertices they use.
#[derive(Clone, Debug)]
pub struct CellPiece {
    cell: MeshCell,
    /// The vertices as the weld sees them: position, and the end of the vertex's weld nodes in
    /// `keys` (they start where the previous vertex's end).
    verts: Vec<(Vec3, u32)>,
    /// The weld nodes of the vertices: each key with its absolute image
    /// ([`FaceFilter::vertex_nodes`]).
    keys: Vec<(VertexKey, [i32; 3])>,
    /// (neighbor, area, start in `loops`).
    faces: Vec<(i64, f64, u32)>,
    loops: Vec<u32>,
}

/// The face-ownership rule and the per-cell extraction (the parallel half of the visitor).
#[derive(Clone, Debug)]
pub struct FaceFilter {
    faces_only: bool,
    periodic: bool,
    selected: Vec<bool>,
}

impl FaceFilter {
    /// A filter for the given selected ids among `n` seeds.
    pub fn new(faces_only: bool, periodic: bool, ids: &[u32], n: usize) -> Self {
        let mut selected = vec![false; n];
        for &i in ids {
            if let Some(s) = selected.get_mut(i as usize) {
                *s = true;
            }
        }
        FaceFilter {
            faces_only,
            periodic,
            selected,
        }
    }

    /// Whether cell `id` writes its face towards `(neighbor, shift)` (face mode rule above).
    pub fn writes_face(&self, id: u32, neighbor: i64, shift: [i32; 3]) -> bool {
        if !self.faces_only || neighbor < 0 {
            return true;
        }
        if neighbor == id as i64 {
            return shift > [0, 0, 0];
        }
        let nsel = self
            .selected
            .get(neighbor as usize)
            .copied()
            .unwrap_or(false);
        !nsel || (id as i64) < neighbor
    }

    /// Extracts the faces to write from `cell` (runs in parallel inside the visit).
    ///
    /// # Errors
    /// [`Error::Internal`] if a key does not contain the cell's own seed (a broken cell).
    pub fn extract(&self, t: &Tessellation, cell: &Cell) -> Result<CellPiece> {
        let mut local = vec![u32::MAX; cell.n_vertices()];
        let mut verts = Vec::new();
        let mut keys = Vec::new();
        let mut faces = Vec::new();
        let mut loops = Vec::new();
        for (f, face) in cell.faces.iter().enumerate() {
            if !self.writes_face(cell.id, face.neighbor, face.shift) {
                continue;
            }
            faces.push((face.neighbor, face.area, loops.len() as u32));
            for &k in cell.face_vertices(f) {
                let k = k as usize;
                if local[k] == u32::MAX {
                    local[k] = verts.len() as u32;
                    self.vertex_nodes(t, cell, k, &mut keys)?;
                    verts.push((cell.vertices[k], keys.len() as u32));
                }
                loops.push(local[k]);
            }
        }
        Ok(CellPiece {
            cell: MeshCell {
                id: cell.id,
                volume: cell.volume,
                area: cell.area,
                n_faces: cell.n_faces() as u32,
            },
            verts,
            keys,
            faces,
            loops,
        })
    }

    /// [`FaceFilter::extract`] with the cell's volume and area taken from its `numbers`
    /// ([`Tessellation::visit_with_numbers`]): the cells table's numbers (`cells --out`, the
    /// Python `cells`), so that a mesh's cell volumes are the same bits as the table's.
    ///
    /// # Errors
    /// As [`FaceFilter::extract`].
    pub fn extract_numbered(
        &self,
        t: &Tessellation,
        numbers: &crate::cells::stats::CellNumbers,
        cell: &Cell,
    ) -> Result<CellPiece> {
        let mut p = self.extract(t, cell)?;
        p.cell.volume = numbers.volume;
        p.cell.area = numbers.area;
        Ok(p)
    }

    /// The weld nodes of vertex `k`, appended to `out`: each key with the absolute image (shift
    /// relative to the cell's seed, the seed being in the box) of the key's frame seed.
    fn vertex_nodes(
        &self,
        t: &Tessellation,
        cell: &Cell,
        k: usize,
        out: &mut Vec<(VertexKey, [i32; 3])>,
    ) -> Result<()> {
        let keys = cell.vertex_keys(k);
        if !self.periodic {
            out.extend(keys.iter().map(|&key| (key, [0; 3])));
            return Ok(());
        }
        for (j, &key) in keys.iter().enumerate() {
            if j == 0 {
                out.push((key, cell.vframe[k]));
                continue;
            }
            // The key is written relative to its frame; the cell's own seed (at shift 0) appears
            // in it with shift −frame.
            let cands: Vec<[i32; 3]> = key
                .0
                .iter()
                .filter(|g| g.0 == cell.id as i64)
                .map(|g| [-g.1[0], -g.1[1], -g.1[2]])
                .collect();
            let frame = match cands.len() {
                0 => {
                    return Err(Error::Internal(format!(
                        "cell {}: vertex key without the cell's seed",
                        cell.id
                    )))
                }
                1 => cands[0],
                // The cell touches its own image at this vertex (tiny periodic boxes): the
                // candidates are whole periods apart, so the one whose generators are
                // equidistant from the vertex is unambiguous.
                _ => *cands
                    .iter()
                    .min_by(|a, b| {
                        Self::spread(t, cell, k, &key, a)
                            .total_cmp(&Self::spread(t, cell, k, &key, b))
                    })
                    .unwrap_or(&cands[0]),
            };
            out.push((key, frame));
        }
        Ok(())
    }

    /// Spread of the distances from vertex `k` to the seed generators of `key` placed at image
    /// `frame` (only used to pick among candidates a whole period apart, never to decide
    /// topology: the wrong candidates are off by at least a period).
    fn spread(t: &Tessellation, cell: &Cell, k: usize, key: &VertexKey, frame: &[i32; 3]) -> f64 {
        let p = cell.vertices[k];
        let l = t.domain().period();
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for g in key.0.iter().filter(|g| g.0 >= 0) {
            let q = t.seed(g.0 as u32);
            let q: Vec3 = std::array::from_fn(|a| q[a] + (g.1[a] + frame[a]) as f64 * l[a]);
            let d = norm(&sub(&p, &q));
            lo = lo.min(d);
            hi = hi.max(d);
        }
        hi - lo
    }
}

/// A weld node packed into 32 bytes (ids as `u32`, walls as `u32::MAX − k`, shifts as `i8`):
/// a third of the unpacked key's size, which dominates the builder's memory. Nodes that do not
/// fit (shifts beyond ±127 periods, ids within 6 of `u32::MAX`) stay unpacked in a second table;
/// a node always takes the same branch, so the two tables never hold the same node.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct PackedNode {
    ids: [u32; 4],
    shifts: [[i8; 3]; 4],
    frame: [i8; 3],
}

fn pack_node(node: &(VertexKey, [i32; 3])) -> Option<PackedNode> {
    let i8_of = |v: &[i32; 3]| -> Option<[i8; 3]> {
        Some([
            i8::try_from(v[0]).ok()?,
            i8::try_from(v[1]).ok()?,
            i8::try_from(v[2]).ok()?,
        ])
    };
    let mut ids = [0u32; 4];
    let mut shifts = [[0i8; 3]; 4];
    for (k, g) in node.0 .0.iter().enumerate() {
        ids[k] = if g.0 >= 0 {
            let id = u32::try_from(g.0).ok()?;
            if id >= u32::MAX - 6 {
                return None;
            }
            id
        } else {
            // Walls −1 … −6 → u32::MAX … u32::MAX − 5.
            let w = u32::try_from(-g.0).ok()?;
            if w > 6 {
                return None;
            }
            u32::MAX - (w - 1)
        };
        shifts[k] = i8_of(&g.1)?;
    }
    Some(PackedNode {
        ids,
        shifts,
        frame: i8_of(&node.1)?,
    })
}

/// The sequential half of the visitor: interns keys, unites the keys of a vertex, appends faces.
///
/// [`build_mesh`] is this loop; write it yourself to mesh cells you pick on the fly:
/// ```
/// use vorocosm::prelude::*;
/// use vorocosm::mesh::{FaceFilter, MeshBuilder};
/// let d = Domain::cube(1.0);
/// let t = Tessellation::new(SeedSet::poisson(100, &d.bounds, 1).unwrap(), d).unwrap();
/// let ids: Vec<u32> = (0..100).filter(|&i| t.seed(i)[2] < 0.5).collect();
/// let filter = FaceFilter::new(true, false, &ids, t.len());
/// let mut b = MeshBuilder::new(true, false);
/// t.visit(&Selection::Ids(ids.clone()), Order::Id, |c| filter.extract(&t, c), |p| {
///     b.push(p?);
///     Ok(())
/// }).unwrap();
/// let m = b.finish().unwrap();
/// assert_eq!(m.cells.len(), ids.len());
/// ```
#[derive(Debug, Default)]
pub struct MeshBuilder {
    faces_only: bool,
    periodic: bool,
    node_of: HashMap<PackedNode, u32>,
    node_of_wide: HashMap<(VertexKey, [i32; 3]), u32>,
    parent: Vec<u32>,
    node_pos: Vec<Vec3>,
    mesh: Mesh,
}

impl MeshBuilder {
    /// An empty builder.
    pub fn new(faces_only: bool, periodic: bool) -> Self {
        MeshBuilder {
            faces_only,
            periodic,
            mesh: Mesh {
                face_start: vec![0],
                cell_face_start: vec![0],
                ..Mesh::default()
            },
            ..MeshBuilder::default()
        }
    }

    fn find(&mut self, x: u32) -> u32 {
        let mut r = x;
        while self.parent[r as usize] != r {
            r = self.parent[r as usize];
        }
        let mut y = x;
        while self.parent[y as usize] != r {
            let n = self.parent[y as usize];
            self.parent[y as usize] = r;
            y = n;
        }
        r
    }

    fn intern(&mut self, node: (VertexKey, [i32; 3]), pos: Vec3) -> u32 {
        let next = self.parent.len() as u32;
        let id = match pack_node(&node) {
            Some(p) => *self.node_of.entry(p).or_insert(next),
            None => *self.node_of_wide.entry(node).or_insert(next),
        };
        if id == next {
            self.parent.push(next);
            self.node_pos.push(pos);
        }
        id
    }

    /// Appends the faces of one cell (cells must come in increasing id order for the
    /// documented `cells` order; any order gives a valid mesh).
    pub fn push(&mut self, piece: CellPiece) {
        let mut node = Vec::with_capacity(piece.verts.len());
        let mut from = 0;
        for &(pos, end) in &piece.verts {
            let keys = &piece.keys[from..end as usize];
            from = end as usize;
            let first = self.intern(keys[0], pos);
            for &key in &keys[1..] {
                let other = self.intern(key, pos);
                let (ra, rb) = (self.find(first), self.find(other));
                if ra != rb {
                    let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
                    self.parent[hi as usize] = lo;
                }
            }
            node.push(first);
        }
        let m = &mut self.mesh;
        let n_loops = piece.loops.len() as u32;
        for (i, &(nb, area, start)) in piece.faces.iter().enumerate() {
            let end = piece.faces.get(i + 1).map(|f| f.2).unwrap_or(n_loops);
            m.face_verts.extend(
                piece.loops[start as usize..end as usize]
                    .iter()
                    .map(|&l| node[l as usize]),
            );
            m.face_start.push(m.face_verts.len() as u32);
            m.face_cell.push(piece.cell.id);
            m.face_neighbor.push(nb);
            m.face_area.push(area);
        }
        m.cells.push(piece.cell);
        m.cell_face_start.push(m.face_cell.len() as u32);
    }

    /// Heap bytes held so far (points, key table, faces).
    pub fn heap_bytes(&self) -> usize {
        // Entry plus one control byte; capacity() is a lower bound of the allocated buckets.
        let entry = std::mem::size_of::<(PackedNode, u32)>() + 1;
        let wide = std::mem::size_of::<((VertexKey, [i32; 3]), u32)>() + 1;
        self.mesh.heap_bytes()
            + self.node_of.capacity() * entry
            + self.node_of_wide.capacity() * wide
            + self.parent.capacity() * 4
            + self.node_pos.capacity() * 24
    }

    /// Resolves the weld: one point per class of united keys, numbered in order of first use.
    ///
    /// # Errors
    /// [`Error::Internal`] if a face loses vertices in the weld (would mean two distinct vertices
    /// of one face share a generator class: a bug).
    pub fn finish(mut self) -> Result<Mesh> {
        let builder_bytes = self.heap_bytes();
        let n_nodes = self.parent.len();
        let mut point_of_root = vec![u32::MAX; n_nodes];
        let mut points: Vec<Vec3> = Vec::new();
        let mut max_off = 0.0f64;
        let mut fv = std::mem::take(&mut self.mesh.face_verts);
        for x in fv.iter_mut() {
            let r = self.find(*x) as usize;
            if point_of_root[r] == u32::MAX {
                point_of_root[r] = points.len() as u32;
                points.push(self.node_pos[*x as usize]);
            }
            let p = point_of_root[r];
            let a = self.node_pos[*x as usize];
            let b = points[p as usize];
            for k in 0..3 {
                max_off = max_off.max((a[k] - b[k]).abs());
            }
            *x = p;
        }
        let mut m = self.mesh;
        m.face_verts = fv;
        for f in 0..m.n_faces() {
            let l = m.face(f);
            let mut s = l.to_vec();
            s.sort_unstable();
            s.dedup();
            if s.len() != l.len() || l.len() < 3 {
                return Err(Error::Internal(format!(
                    "mesh: face {f} of cell {} (neighbour {}) has repeated welded vertices",
                    m.face_cell[f], m.face_neighbor[f]
                )));
            }
        }
        m.points = points;
        m.n_keys = n_nodes;
        m.builder_bytes = builder_bytes;
        m.max_weld_offset = max_off;
        m.faces_only = self.faces_only;
        m.periodic = self.periodic;
        Ok(m)
    }
}

/// Whether `cell` is cut by the plane `n·x = d`: it has vertices strictly on both sides, decided
/// exactly (see [`Tessellation::vertex_plane_side`]).
///
/// # Errors
/// Only on an inconsistent cell.
pub fn cell_cut_by_plane(t: &Tessellation, cell: &Cell, n: &Vec3, d: f64) -> Result<bool> {
    let (mut above, mut below) = (false, false);
    for k in 0..cell.n_vertices() {
        if t.vertex_plane_side(cell, k, n, d)? > 0 {
            above = true;
        } else {
            below = true;
        }
        if above && below {
            return Ok(true);
        }
    }
    Ok(false)
}

/// The seed ids of a selection, in increasing order.
///
/// # Errors
/// Invalid parameters (non-positive radius, zero or non-finite normal, id out of range), or a
/// failure computing the cells (plane selection builds the cells whose certified ball meets
/// the plane, see [`Tessellation::visit_where`]).
pub fn selection_ids(t: &Tessellation, sel: &MeshSelection) -> Result<Vec<u32>> {
    let n = t.len() as u32;
    Ok(match sel {
        MeshSelection::All => t.selection_ids(&Selection::All, Order::Id)?,
        MeshSelection::Box(b) => {
            if !(0..3).all(|k| b.lo[k].is_finite() && b.hi[k].is_finite() && b.lo[k] <= b.hi[k]) {
                return Err(Error::param("select", "box needs x0<=x1, y0<=y1, z0<=z1"));
            }
            (0..n)
                .filter(|&i| t.is_reported(i) && b.contains(&t.seed(i)))
                .collect()
        }
        MeshSelection::Sphere { center, radius } => {
            if !(*radius > 0.0 && radius.is_finite() && center.iter().all(|c| c.is_finite())) {
                return Err(Error::param(
                    "select",
                    format!("sphere radius must be a positive finite number, got {radius}"),
                ));
            }
            let r2 = radius * radius;
            (0..n)
                .filter(|&i| {
                    let d = sub(&t.seed(i), center);
                    t.is_reported(i) && d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= r2
                })
                .collect()
        }
        MeshSelection::Plane { normal, offset } => {
            if !(normal.iter().all(|c| c.is_finite()) && offset.is_finite())
                || normal.iter().all(|&c| c == 0.0)
            {
                return Err(Error::param(
                    "select",
                    "plane needs a finite, non-zero normal and a finite offset",
                ));
            }
            // Only the cells whose certified ball meets the plane are built: the exact vertices
            // of any other cell lie strictly on one side (the seed's own image: cells and the
            // plane are in unwrapped coordinates, see `cell_cut_by_plane`).
            let un = norm(normal);
            let mut ids = Vec::new();
            t.visit_where(
                &Selection::All,
                Order::Id,
                |seed, r| {
                    let dist = (crate::geom::dot(normal, seed) - offset) / un;
                    dist.abs() <= r + 1e-9 * (r + norm(seed) + offset.abs() / un)
                },
                |c| cell_cut_by_plane(t, c, normal, *offset).map(|cut| (c.id, cut)),
                |r| {
                    if let Some(r) = r {
                        let (id, cut) = r?;
                        if cut {
                            ids.push(id);
                        }
                    }
                    Ok(())
                },
            )?;
            ids
        }
        MeshSelection::Ids(v) => {
            let mut v = v.clone();
            v.sort_unstable();
            v.dedup();
            if let Some(&bad) = v.iter().find(|&&i| i >= n) {
                return Err(Error::param(
                    "select",
                    format!("{bad} is not a seed id (there are {n} seeds)"),
                ));
            }
            v
        }
    })
}

/// Builds the welded mesh of the selected cells by streaming them through
/// [`Tessellation::visit_with_numbers`] (parallel extraction, sequential weld, deterministic for
/// any thread count); cell volumes and areas are the cells table's numbers.
///
/// # Errors
/// See [`selection_ids`]; [`Error::Internal`] on a broken cell.
pub fn build_mesh(t: &Tessellation, sel: &MeshSelection, faces_only: bool) -> Result<Mesh> {
    let ids = selection_ids(t, sel)?;
    let periodic = t.domain().periodic;
    let filter = FaceFilter::new(faces_only, periodic, &ids, t.len());
    let mut b = MeshBuilder::new(faces_only, periodic);
    t.visit_with_numbers_sized(
        &Selection::Ids(ids),
        Order::Id,
        |n, c| filter.extract_numbered(t, n, c),
        |p| p.as_ref().map_or(0, CellPiece::heap_bytes),
        |p| {
            b.push(p?);
            Ok(())
        },
    )?;
    b.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plane selection builds only the cells near the plane and selects exactly the cells
    /// that building every cell selects (Poisson seeds with walls and periodic, and an exact
    /// lattice whose vertices and faces lie on the planes).
    #[test]
    fn plane_selection_equals_testing_every_cell() {
        use crate::cells::Domain;
        use crate::seeds::{Lattice, SeedSet};
        let mut ts = Vec::new();
        for d in [
            Domain::walls([0.0; 3], [3.0; 3]),
            Domain::periodic([0.0; 3], [3.0; 3]),
        ] {
            let s = SeedSet::poisson(800, &d.bounds, 5).unwrap();
            ts.push(Tessellation::new(s, d).unwrap());
            ts.push(Tessellation::lattice(Lattice::Bcc, 3, d).unwrap());
        }
        for t in &ts {
            for (normal, offset) in [
                ([0.0, 0.0, 1.0], 1.5),
                ([1.0, 1.0, 0.0], 2.0),
                ([0.3, -0.2, 0.9], 1.1),
            ] {
                let fast = selection_ids(t, &MeshSelection::Plane { normal, offset }).unwrap();
                let mut all = Vec::new();
                t.visit(
                    &Selection::All,
                    Order::Id,
                    |c| (c.id, cell_cut_by_plane(t, c, &normal, offset).unwrap()),
                    |(id, cut)| {
                        if cut {
                            all.push(id);
                        }
                        Ok(())
                    },
                )
                .unwrap();
                assert!(!all.is_empty());
                assert_eq!(fast, all);
            }
        }
    }

    fn node(g: [(i64, [i32; 3]); 4], frame: [i32; 3]) -> (VertexKey, [i32; 3]) {
        (VertexKey(g), frame)
    }

    #[test]
    fn packed_nodes_are_injective_and_wide_ones_fall_back() {
        let z = [0; 3];
        let a = node([(-6, z), (-1, z), (0, z), (7, [1, 0, -1])], z);
        let b = node([(-5, z), (-1, z), (0, z), (7, [1, 0, -1])], z);
        let c = node([(-6, z), (-1, z), (0, z), (7, [1, 0, -1])], [0, 0, 1]);
        let d = node([(-6, z), (-1, z), (0, z), (7, [1, 0, 0])], z);
        let e = node([(-6, z), (-1, z), (1, z), (7, [1, 0, -1])], z);
        let p: Vec<PackedNode> = [a, b, c, d, e]
            .iter()
            .map(|n| pack_node(n).unwrap())
            .collect();
        for i in 0..p.len() {
            for j in 0..i {
                assert_ne!(p[i], p[j], "{i} {j}");
            }
        }
        assert_eq!(p[0].ids, [u32::MAX - 5, u32::MAX, 0, 7]);
        assert!(pack_node(&node([(0, z), (1, [128, 0, 0]), (2, z), (3, z)], z)).is_none());
        assert!(pack_node(&node([(0, z), (1, z), (2, z), (3, z)], [0, -129, 0])).is_none());
        assert!(pack_node(&node([(0, z), (1, z), (2, z), (u32::MAX as i64 - 3, z)], z)).is_none());
        // The builder interns packed and wide nodes alike.
        let mut bld = MeshBuilder::new(true, true);
        let w = node([(0, z), (1, [300, 0, 0]), (2, z), (3, z)], z);
        let i0 = bld.intern(w, [0.0; 3]);
        let i1 = bld.intern(a, [1.0; 3]);
        assert_eq!(bld.intern(w, [0.0; 3]), i0);
        assert_eq!(bld.intern(a, [1.0; 3]), i1);
        assert_ne!(i0, i1);
    }
}
