//! Dihedral wedges: the region strictly above two planes (between two half-planes through a
//! common line when the planes share it). Face polygons of the cells are clipped by a wedge
//! with exact topology: every cell vertex is classified exactly against each plane (the
//! symbolic `+ε` rule of plane sections: a point on a plane is outside), and the crossing
//! points created by the first plane are classified exactly against the second (a sign of a
//! polynomial in the exact homogeneous vertex coordinates); positions are `f64` constructions.

use super::plane::{classify, exact_vertex_abs, Plane};
use crate::cells::{Cell, Tessellation};
use crate::error::{Error, Result};
use crate::geom::{add, cross, dot, norm, polygon_area_vector, scale, sub, Expansion, Vec3};

/// A wedge: the points strictly above both planes (`n·x > d`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Wedge {
    /// The two bounding planes; inside is above both.
    pub planes: [Plane; 2],
}

impl Wedge {
    /// The wedge above both planes.
    pub fn new(p1: Plane, p2: Plane) -> Wedge {
        Wedge { planes: [p1, p2] }
    }

    /// The dihedral wedge of azimuths `φ ∈ (φ_min, φ_max)` about the line `o + t·axis`, with
    /// azimuth measured from `ref_dir` (projected orthogonally to the axis) towards
    /// `axis × ref_dir`. The opening `φ_max − φ_min` must be in (0, π].
    ///
    /// # Errors
    /// A zero axis, a reference direction parallel to it, or an opening outside (0, π].
    pub fn about_axis(
        o: Vec3,
        axis: Vec3,
        ref_dir: Vec3,
        phi_min: f64,
        phi_max: f64,
    ) -> Result<Wedge> {
        // Directions of any magnitude: rescaled by a power of two before any norm.
        let pow2 = |v: Vec3| crate::geom::normalize_plane_pow2(&v, 0.0).map_or(v, |x| x.0);
        let (axis, ref_dir) = (pow2(axis), pow2(ref_dir));
        let la = norm(&axis);
        if !(la > 0.0 && la.is_finite()) {
            return Err(Error::param("wedge", "the axis is zero or not finite"));
        }
        let a = scale(&axis, 1.0 / la);
        let r = sub(&ref_dir, &scale(&a, dot(&ref_dir, &a)));
        let lr = norm(&r);
        if lr.is_nan() || lr <= 1e-12 * norm(&ref_dir) {
            return Err(Error::param(
                "wedge",
                "the reference direction is parallel to the axis",
            ));
        }
        let span = phi_max - phi_min;
        if !(span > 0.0 && span <= std::f64::consts::PI) {
            return Err(Error::param(
                "wedge",
                format!(
                    "the opening must be in (0, 180] degrees, got {}",
                    span.to_degrees()
                ),
            ));
        }
        let e1 = scale(&r, 1.0 / lr);
        let e2 = cross(&a, &e1);
        let n1 = add(&scale(&e1, -phi_min.sin()), &scale(&e2, phi_min.cos()));
        let n2 = add(&scale(&e1, phi_max.sin()), &scale(&e2, -phi_max.cos()));
        Ok(Wedge {
            planes: [Plane::through(n1, &o)?, Plane::through(n2, &o)?],
        })
    }

    /// Exact test of an input point: strictly above both planes.
    pub fn contains(&self, p: &Vec3) -> bool {
        self.planes.iter().all(|pl| point_above(pl, p))
    }
}

/// Exact `n·p > d` for an input point.
pub fn point_above(pl: &Plane, p: &Vec3) -> bool {
    let v = Expansion::product2(pl.n[0], p[0])
        .add(&Expansion::product2(pl.n[1], p[1]))
        .add(&Expansion::product2(pl.n[2], p[2]))
        .sub(&Expansion::from_f64(pl.d));
    v.sign() > 0
}

/// A face polygon of a cell clipped by a wedge.
#[derive(Clone, Debug, PartialEq)]
pub struct FacePiece {
    /// Cell (seed id).
    pub cell: u32,
    /// Face index in the cell.
    pub face: usize,
    /// Neighbour across the face (seed id ≥ 0, or wall id < 0).
    pub neighbor: i64,
    /// The clipped polygon (counter-clockwise seen from outside the cell).
    pub vertices: Vec<Vec3>,
    /// Its area.
    pub area: f64,
    /// Whether the whole face is inside the wedge.
    pub whole: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Pt {
    V(u32),
    C1(u32, u32),
}

/// Lazily computed exact homogeneous vertices of a cell.
struct ExactCache<'a> {
    t: &'a Tessellation,
    cell: &'a Cell,
    v: Vec<Option<([Expansion; 3], Expansion)>>,
}

impl ExactCache<'_> {
    /// `(n·N − d·W, W)` for vertex k: the value of the plane's linear form is their ratio.
    /// The exact vertex is in the tessellation's frame, so the plane is mapped into it the way
    /// [`Tessellation::vertex_plane_side`] maps it (the same plane for every decision).
    fn form(&mut self, k: u32, pl: &Plane) -> Result<(Expansion, Expansion)> {
        if self.v[k as usize].is_none() {
            self.v[k as usize] = Some(exact_vertex_abs(self.t, self.cell, k as usize, [0; 3])?);
        }
        let (n, w) = self.v[k as usize]
            .as_ref()
            .ok_or_else(|| Error::Internal("cache".into()))?;
        let (pn, pd) = crate::geom::normalize_plane_pow2(&pl.n, pl.d).unwrap_or((pl.n, pl.d));
        let (pn, pd) = self.t.frame().plane_to_frame(&pn, pd);
        let val = n[0]
            .scale(pn[0])
            .add(&n[1].scale(pn[1]))
            .add(&n[2].scale(pn[2]))
            .sub(&w.scale(pd));
        Ok((val, w.clone()))
    }
}

/// Exact side (+1 above, −1 below or on) of the crossing of edge `(a, b)` with plane `p1`
/// against plane `p2`: the sign of `(A2 B1 − A1 B2) / (B1 − A1)` with `A = form(a)`,
/// `B = form(b)` in homogeneous form.
fn cross_side(ec: &mut ExactCache, a: u32, b: u32, p1: &Plane, p2: &Plane) -> Result<i8> {
    let (a1, wa) = ec.form(a, p1)?;
    let (b1, wb) = ec.form(b, p1)?;
    let (a2, _) = ec.form(a, p2)?;
    let (b2, _) = ec.form(b, p2)?;
    // A_i = a_i / wa, B_i = b_i / wb.
    let num = a2.mul(&b1).sub(&a1.mul(&b2)); // (A2 B1 − A1 B2)·wa·wb
    let den = b1.mul(&wa).sub(&a1.mul(&wb)); // (B1 − A1)·wa·wb
    let s = num.sign() * den.sign();
    Ok(if s > 0 { 1 } else { -1 })
}

fn crossing(va: &Vec3, vb: &Vec3, pl: &Plane) -> Vec3 {
    let dv = sub(vb, va);
    let den = dot(&pl.n, &dv);
    let t = if den != 0.0 {
        ((pl.d - dot(&pl.n, va)) / den).clamp(0.0, 1.0)
    } else {
        0.5
    };
    add(va, &scale(&dv, t))
}

/// The pieces of the faces of `cell` inside the wedge (faces missing it are left out). Cells of
/// periodic domains are used as they are (no periodic images).
///
/// # Errors
/// Errors of the exact predicates (malformed vertex keys; never expected).
pub fn wedge_face_pieces(t: &Tessellation, cell: &Cell, w: &Wedge) -> Result<Vec<FacePiece>> {
    let nv = cell.n_vertices();
    let lmax = super::plane::coordinate_reach(t);
    let mut side = [vec![0i8; nv], vec![0i8; nv]];
    for (j, pl) in w.planes.iter().enumerate() {
        for (k, sk) in side[j].iter_mut().enumerate() {
            *sk = classify(t, cell, k, pl, [0; 3], lmax)?.0;
        }
    }
    let [p1, p2] = w.planes;
    let pos_of = |p: &Pt| -> Vec3 {
        match *p {
            Pt::V(k) => cell.vertices[k as usize],
            Pt::C1(a, b) => {
                let (x, y) = if cell.vertex_keys(a as usize)[0] <= cell.vertex_keys(b as usize)[0] {
                    (a, b)
                } else {
                    (b, a)
                };
                crossing(&cell.vertices[x as usize], &cell.vertices[y as usize], &p1)
            }
        }
    };
    let mut ec = ExactCache {
        t,
        cell,
        v: vec![None; nv],
    };
    let mut out = Vec::new();
    for f in 0..cell.n_faces() {
        let l = cell.face_vertices(f);
        let m = l.len();
        if l.iter()
            .all(|&k| side[0][k as usize] > 0 && side[1][k as usize] > 0)
        {
            let vs: Vec<Vec3> = l.iter().map(|&k| cell.vertices[k as usize]).collect();
            out.push(FacePiece {
                cell: cell.id,
                face: f,
                neighbor: cell.faces[f].neighbor,
                vertices: vs,
                area: cell.faces[f].area,
                whole: true,
            });
            continue;
        }
        if l.iter().all(|&k| side[0][k as usize] < 0) || l.iter().all(|&k| side[1][k as usize] < 0)
        {
            continue;
        }
        // Clip by p1 (combinatorial).
        let mut q: Vec<Pt> = Vec::with_capacity(m + 2);
        for i in 0..m {
            let (a, b) = (l[i], l[(i + 1) % m]);
            let (sa, sb) = (side[0][a as usize], side[0][b as usize]);
            if sa > 0 {
                q.push(Pt::V(a));
            }
            if (sa > 0) != (sb > 0) {
                q.push(Pt::C1(a.min(b), a.max(b)));
            }
        }
        if q.len() < 3 {
            continue;
        }
        let s2: Vec<i8> = q
            .iter()
            .map(|p| match *p {
                Pt::V(k) => Ok(side[1][k as usize]),
                Pt::C1(a, b) => cross_side(&mut ec, a, b, &p1, &p2),
            })
            .collect::<Result<_>>()?;
        let qp: Vec<Vec3> = q.iter().map(pos_of).collect();
        let n = q.len();
        let mut vs: Vec<Vec3> = Vec::with_capacity(n + 2);
        for i in 0..n {
            let j = (i + 1) % n;
            if s2[i] > 0 {
                vs.push(qp[i]);
            }
            if (s2[i] > 0) != (s2[j] > 0) {
                vs.push(crossing(&qp[i], &qp[j], &p2));
            }
        }
        if vs.len() < 3 {
            continue;
        }
        let area = norm(&polygon_area_vector(&vs));
        out.push(FacePiece {
            cell: cell.id,
            face: f,
            neighbor: cell.faces[f].neighbor,
            vertices: vs,
            area,
            whole: false,
        });
    }
    Ok(out)
}
