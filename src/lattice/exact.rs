//! Distances to the exact Voronoi faces, from the cells themselves.
//!
//! A point `x` in cell `V_i` has its nearest Voronoi face on the boundary of `V_i` (any path to
//! another face leaves `V_i` through a face of its own, the domain being convex). For a cell
//! with no wall face that distance is `min_f (h_f − n_f·x)` over its face planes (inside a convex
//! polytope the distance to the boundary is the distance to the nearest supporting plane). For a
//! cell that touches a wall, walls are not Voronoi faces: the distance is the smallest
//! point-to-polygon distance over its non-wall faces. With the point's label (its exact nearest
//! seed) this makes the exact distance to the nearest face cost one short loop — no spatial
//! index of all face polygons is needed.

use crate::cells::{Cell, Order, Selection, Tessellation};
use crate::error::{Error, Result};
use crate::geom::{cross, dot, norm, sub, Vec3};

/// The faces of one cell, reduced to what distances need.
#[derive(Clone, Debug, Default)]
struct CellFaces {
    seed: Vec3,
    /// Non-wall face planes `(n, h)`: `n` the outward unit normal, `h = n·v` for a vertex.
    planes: Vec<[f64; 4]>,
    /// For wall cells: the non-wall face polygons (start offsets into `verts`).
    poly_start: Vec<u32>,
    verts: Vec<Vec3>,
    walls: bool,
}

impl CellFaces {
    fn from_cell(c: &Cell) -> CellFaces {
        let mut cf = CellFaces {
            seed: c.seed,
            walls: c.touches_wall,
            ..Default::default()
        };
        for (f, face) in c.faces.iter().enumerate() {
            if face.neighbor < 0 {
                continue;
            }
            let vs = c.face_vertices(f);
            let n = face.normal;
            // h from the mean of the face's vertices (robust to the rounding of any one).
            let mut h = 0.0;
            for &v in vs {
                h += dot(&n, &c.vertices[v as usize]);
            }
            h /= vs.len() as f64;
            cf.planes.push([n[0], n[1], n[2], h]);
            if cf.walls {
                cf.poly_start.push(cf.verts.len() as u32);
                cf.verts.extend(vs.iter().map(|&v| c.vertices[v as usize]));
            }
        }
        cf.poly_start.push(cf.verts.len() as u32);
        cf
    }

    fn distance(&self, x: &Vec3) -> f64 {
        if !self.walls {
            let mut d = f64::INFINITY;
            for p in &self.planes {
                let v = p[3] - (p[0] * x[0] + p[1] * x[1] + p[2] * x[2]);
                d = d.min(v);
            }
            return d.max(0.0);
        }
        let mut d = f64::INFINITY;
        for (f, p) in self.planes.iter().enumerate() {
            let r = self.poly_start[f] as usize..self.poly_start[f + 1] as usize;
            d = d.min(point_polygon_distance(
                x,
                &self.verts[r],
                &[p[0], p[1], p[2]],
            ));
        }
        d
    }
}

/// Distance from `x` to a convex polygon with unit normal `n` (vertices counter-clockwise about
/// `n`).
pub fn point_polygon_distance(x: &Vec3, poly: &[Vec3], n: &Vec3) -> f64 {
    if poly.is_empty() {
        return f64::INFINITY;
    }
    let h = dot(n, &sub(x, &poly[0]));
    let proj = [x[0] - h * n[0], x[1] - h * n[1], x[2] - h * n[2]];
    let m = poly.len();
    let mut inside = true;
    for i in 0..m {
        let a = poly[i];
        let b = poly[(i + 1) % m];
        if dot(&cross(&sub(&b, &a), &sub(&proj, &a)), n) < 0.0 {
            inside = false;
            break;
        }
    }
    if inside {
        return h.abs();
    }
    let mut d = f64::INFINITY;
    for i in 0..m {
        let a = poly[i];
        let b = poly[(i + 1) % m];
        let ab = sub(&b, &a);
        let l2 = dot(&ab, &ab);
        let t = if l2 > 0.0 {
            (dot(&sub(x, &a), &ab) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = [a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]];
        d = d.min(norm(&sub(x, &q)));
    }
    d
}

/// Exact-face distances for the cells of the seeds it has been given (see the module docs).
/// Memory: about 40 B per face of the cells held (plus the polygons of wall cells) and 4 B per
/// seed for the index.
#[derive(Debug)]
pub struct FaceDistance {
    slot: Vec<u32>,
    cells: Vec<CellFaces>,
    periodic: bool,
    period: Vec3,
}

impl FaceDistance {
    /// An empty table for the seeds of `t`.
    pub fn new(t: &Tessellation) -> FaceDistance {
        FaceDistance {
            slot: vec![u32::MAX; t.len()],
            cells: Vec::new(),
            periodic: t.domain().periodic,
            period: t.domain().period(),
        }
    }

    /// Computes (in parallel, with the exact engine) the cells of those `ids` not yet held.
    ///
    /// # Errors
    /// An id out of range or an error of the engine.
    pub fn ensure(&mut self, t: &Tessellation, ids: &[u32]) -> Result<()> {
        let mut need: Vec<u32> = Vec::new();
        for &i in ids {
            if i as usize >= self.slot.len() {
                return Err(Error::param("label", format!("{i} is not a seed id")));
            }
            if self.slot[i as usize] == u32::MAX {
                need.push(i);
            }
        }
        need.sort_unstable();
        need.dedup();
        if need.is_empty() {
            return Ok(());
        }
        let base = self.cells.len() as u32;
        for (k, &i) in need.iter().enumerate() {
            self.slot[i as usize] = base + k as u32;
        }
        t.visit(
            &Selection::Ids(need),
            Order::Id,
            CellFaces::from_cell,
            |c| {
                self.cells.push(c);
                Ok(())
            },
        )
    }

    /// Number of cells held.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether no cell is held.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Bytes held (approximate).
    pub fn heap_bytes(&self) -> usize {
        self.slot.len() * 4
            + self
                .cells
                .iter()
                .map(|c| 64 + c.planes.len() * 32 + c.verts.len() * 24 + c.poly_start.len() * 4)
                .sum::<usize>()
    }

    /// Distance from `x` to the nearest exact Voronoi face, `x` being in the cell of seed
    /// `label` (its exact nearest seed); `None` if that cell has not been computed.
    pub fn distance(&self, label: u32, x: &Vec3) -> Option<f64> {
        let s = *self.slot.get(label as usize)?;
        let c = self.cells.get(s as usize)?;
        if self.periodic {
            // Bring x to the image nearest the seed (a cell lies within half a period of it).
            let y: Vec3 = std::array::from_fn(|k| {
                x[k] - self.period[k] * ((x[k] - c.seed[k]) / self.period[k]).round()
            });
            Some(c.distance(&y))
        } else {
            Some(c.distance(x))
        }
    }
}
