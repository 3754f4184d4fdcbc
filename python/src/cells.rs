//! `cells`: every reported cell's numbers and its face table as flat arrays.

use crate::common::{points_slice, put, put3, DomainArgs};
use crate::run::{run, Cancel};
use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vorocosm::cells::stats::CellNumbers;
use vorocosm::cells::{Cell, Order, Selection};
use vorocosm::geom::Vec3;

/// What to compute besides the per-cell numbers.
#[derive(Clone, Copy, Debug)]
pub struct CellsWant {
    /// The face table (neighbours, areas, normals, vertex counts).
    pub faces: bool,
    /// The face polygons (cell vertices and the faces' vertex loops).
    pub polygons: bool,
}

/// The arrays of `cells` (columns; CSR for the faces and vertices).
#[derive(Debug, Default)]
pub struct CellArrays {
    /// Seed id (row of the input) of each reported cell, increasing.
    pub ids: Vec<i64>,
    /// Volumes.
    pub volumes: Vec<f64>,
    /// Surface areas.
    pub areas: Vec<f64>,
    /// Centroids.
    pub centroids: Vec<Vec3>,
    /// Numbers of faces, vertices and edges.
    pub n_faces: Vec<i32>,
    /// See `n_faces`.
    pub n_vertices: Vec<i32>,
    /// See `n_faces`.
    pub n_edges: Vec<i32>,
    /// Whether a face is a wall.
    pub touches_wall: Vec<bool>,
    /// Faces of cell `i`: `face_offsets[i]..face_offsets[i+1]`.
    pub face_offsets: Vec<i64>,
    /// Neighbour seed id, or wall −1 … −6 (x0, x1, y0, y1, z0, z1).
    pub face_neighbors: Vec<i64>,
    /// Face areas.
    pub face_areas: Vec<f64>,
    /// Outward unit normals.
    pub face_normals: Vec<Vec3>,
    /// Vertices per face.
    pub face_n_vertices: Vec<i32>,
    /// Periodic image of the neighbour (periodic domains only).
    pub face_shifts: Vec<[i32; 3]>,
    /// Vertices of cell `i`: `vertex_offsets[i]..vertex_offsets[i+1]` (polygons only).
    pub vertex_offsets: Vec<i64>,
    /// Vertex positions (polygons only).
    pub vertices: Vec<Vec3>,
    /// Loop of face `f`: `face_vertices[face_vertex_offsets[f]..face_vertex_offsets[f+1]]`,
    /// indices into `vertices`, counter-clockwise seen from outside (polygons only).
    pub face_vertex_offsets: Vec<i64>,
    /// See `face_vertex_offsets`.
    pub face_vertices: Vec<i64>,
}

/// One cell as the parallel map extracts it (the sink appends it to the columns).
struct CellRecord {
    id: u32,
    volume: f64,
    area: f64,
    centroid: Vec3,
    n_faces: i32,
    n_vertices: i32,
    n_edges: i32,
    touches_wall: bool,
    faces: Vec<(i64, f64, Vec3, i32, [i32; 3])>,
    vertices: Vec<Vec3>,
    /// Face loops (local vertex indices), concatenated in face order.
    loops: Vec<u32>,
}

/// The record of cell `c`; its volume, area and counts are the summary's numbers `n` of the same
/// clipping (the bits of the command line's `cells.csv`), its centroid and faces the full cell's.
fn record(n: &CellNumbers, c: &Cell, want: CellsWant) -> CellRecord {
    let faces = if want.faces {
        c.faces
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let nv = (c.face_start[i + 1] - c.face_start[i]) as i32;
                (f.neighbor, f.area, f.normal, nv, f.shift)
            })
            .collect()
    } else {
        Vec::new()
    };
    let (vertices, loops) = if want.polygons {
        (c.vertices.clone(), c.face_verts.clone())
    } else {
        (Vec::new(), Vec::new())
    };
    CellRecord {
        id: c.id,
        volume: n.volume,
        area: n.area,
        centroid: c.centroid,
        n_faces: n.faces as i32,
        n_vertices: n.vertices as i32,
        n_edges: n.edges as i32,
        touches_wall: n.touches_wall,
        faces,
        vertices,
        loops,
    }
}

impl CellArrays {
    fn with_capacity(m: usize, want: CellsWant) -> Self {
        let mut a = CellArrays {
            ids: Vec::with_capacity(m),
            volumes: Vec::with_capacity(m),
            areas: Vec::with_capacity(m),
            centroids: Vec::with_capacity(m),
            n_faces: Vec::with_capacity(m),
            n_vertices: Vec::with_capacity(m),
            n_edges: Vec::with_capacity(m),
            touches_wall: Vec::with_capacity(m),
            ..CellArrays::default()
        };
        if want.faces {
            a.face_offsets.reserve(m + 1);
            a.face_offsets.push(0);
        }
        if want.polygons {
            a.vertex_offsets.reserve(m + 1);
            a.vertex_offsets.push(0);
            a.face_vertex_offsets.push(0);
        }
        a
    }

    fn push(&mut self, r: CellRecord, want: CellsWant, periodic: bool) {
        self.ids.push(i64::from(r.id));
        self.volumes.push(r.volume);
        self.areas.push(r.area);
        self.centroids.push(r.centroid);
        self.n_faces.push(r.n_faces);
        self.n_vertices.push(r.n_vertices);
        self.n_edges.push(r.n_edges);
        self.touches_wall.push(r.touches_wall);
        if want.faces {
            for &(nb, area, normal, nv, shift) in &r.faces {
                self.face_neighbors.push(nb);
                self.face_areas.push(area);
                self.face_normals.push(normal);
                self.face_n_vertices.push(nv);
                if periodic {
                    self.face_shifts.push(shift);
                }
            }
            self.face_offsets.push(self.face_neighbors.len() as i64);
        }
        if want.polygons {
            let base = self.vertices.len() as i64;
            self.vertices.extend_from_slice(&r.vertices);
            self.vertex_offsets.push(self.vertices.len() as i64);
            let mut at = 0usize;
            for &(_, _, _, nv, _) in &r.faces {
                let nv = nv as usize;
                self.face_vertices
                    .extend(r.loops[at..at + nv].iter().map(|&k| base + i64::from(k)));
                at += nv;
                self.face_vertex_offsets
                    .push(self.face_vertices.len() as i64);
            }
        }
    }

    /// Releases the unused capacity (large buffers shrink in place).
    fn shrink(&mut self) {
        self.face_neighbors.shrink_to_fit();
        self.face_areas.shrink_to_fit();
        self.face_normals.shrink_to_fit();
        self.face_n_vertices.shrink_to_fit();
        self.face_shifts.shrink_to_fit();
        self.vertices.shrink_to_fit();
        self.face_vertex_offsets.shrink_to_fit();
        self.face_vertices.shrink_to_fit();
    }
}

/// Computes the arrays of every reported cell, in id order (the rows of the command line's
/// `cells.csv` and `faces.csv`). Stops at the next cell once `cancel` is set.
///
/// # Errors
/// Invalid input (see [`DomainArgs::tessellation`]), a failing cell, or cancellation.
pub fn compute_cells(
    xyz: &[Vec3],
    dom: &DomainArgs,
    want: CellsWant,
    cancel: &Cancel,
) -> vorocosm::Result<CellArrays> {
    let want = CellsWant {
        faces: want.faces || want.polygons,
        ..want
    };
    let t = dom.tessellation(xyz)?;
    let m = (0..t.len() as u32).filter(|&i| t.is_reported(i)).count();
    let mut out = CellArrays::with_capacity(m, want);
    let periodic = dom.periodic;
    t.visit_with_numbers(
        &Selection::All,
        Order::Id,
        |n, c| record(n, c, want),
        |r| {
            cancel.check()?;
            out.push(r, want, periodic);
            Ok(())
        },
    )?;
    out.shrink();
    Ok(out)
}

/// The Python entry point (the public wrapper is `vorocosm.cells`).
#[pyfunction]
#[pyo3(signature = (points, lo, hi, periodic, amplify, threads, faces, polygons, lattice=None))]
#[allow(clippy::too_many_arguments)]
pub fn _cells<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    lo: [f64; 3],
    hi: [f64; 3],
    periodic: bool,
    amplify: Option<(f64, String)>,
    threads: Option<usize>,
    faces: bool,
    polygons: bool,
    lattice: Option<(String, usize)>,
) -> PyResult<Bound<'py, PyDict>> {
    let xyz = points_slice(&points)?;
    let dom = DomainArgs::from_py(lo, hi, periodic, amplify)?.with_lattice(lattice)?;
    let want = CellsWant { faces, polygons };
    let n_seeds = xyz.len();
    let a = run(py, threads, |cancel| compute_cells(xyz, &dom, want, cancel))?;
    let d = PyDict::new(py);
    dom.record(&d)?;
    d.set_item("n_seeds", n_seeds)?;
    put(&d, "ids", a.ids)?;
    put(&d, "volumes", a.volumes)?;
    put(&d, "areas", a.areas)?;
    put3(&d, "centroids", a.centroids)?;
    put(&d, "n_faces", a.n_faces)?;
    put(&d, "n_vertices", a.n_vertices)?;
    put(&d, "n_edges", a.n_edges)?;
    put(&d, "touches_wall", a.touches_wall)?;
    if faces || polygons {
        put(&d, "face_offsets", a.face_offsets)?;
        put(&d, "face_neighbors", a.face_neighbors)?;
        put(&d, "face_areas", a.face_areas)?;
        put3(&d, "face_normals", a.face_normals)?;
        put(&d, "face_n_vertices", a.face_n_vertices)?;
        if periodic {
            put3(&d, "face_shifts", a.face_shifts)?;
        }
    }
    if polygons {
        put(&d, "vertex_offsets", a.vertex_offsets)?;
        put3(&d, "vertices", a.vertices)?;
        put(&d, "face_vertex_offsets", a.face_vertex_offsets)?;
        put(&d, "face_vertices", a.face_vertices)?;
    }
    Ok(d)
}
