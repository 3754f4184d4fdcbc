//! The independent route to a plane section: a plane section of a 3D Voronoi tessellation is
//! the 2D power (Laguerre) diagram of the seeds projected onto the plane with weights
//! `−(distance to the plane)²`, since for `x` in the plane `|x − p|² = |x − p'|² + dist(p)²`.
//!
//! [`power_cells`] builds the diagram by brute-force clipping (`O(n²)`, meant for tests and
//! small inputs): the cell of site `i` is the window clipped by the half-planes
//! `2 x·(s_j − s_i) ≤ |s_j|² − w_j − |s_i|² + w_i` of all other sites.
//!
//! ```
//! use vorocosm::sections::power2d::power_cells;
//! // Equal weights: the ordinary Voronoi diagram of two sites splits the square in halves.
//! let win = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
//! let cells = power_cells(&[[0.25, 0.5], [0.75, 0.5]], &[0.0, 0.0], &win);
//! let a = vorocosm::sections::polygon::area2d(&cells[0]);
//! assert!((a - 0.5).abs() < 1e-15);
//! ```

use super::plane::{basis, Plane};
use crate::geom::{add, dot, scale, sub, Vec3};

/// Clips a convex 2D polygon by `a·x ≤ b`.
pub fn clip_halfplane(poly: &[[f64; 2]], a: [f64; 2], b: f64) -> Vec<[f64; 2]> {
    let n = poly.len();
    let mut out = Vec::with_capacity(n + 1);
    let val = |p: &[f64; 2]| b - (a[0] * p[0] + a[1] * p[1]);
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let (vp, vq) = (val(&p), val(&q));
        if vp >= 0.0 {
            out.push(p);
        }
        if (vp >= 0.0) != (vq >= 0.0) {
            let t = vp / (vp - vq);
            out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
        }
    }
    if out.len() < 3 {
        out.clear();
    }
    out
}

/// The power cells of weighted sites within a convex window (counter-clockwise). Cell `i` is
/// empty when site `i` has no cell in the window.
pub fn power_cells(sites: &[[f64; 2]], weights: &[f64], window: &[[f64; 2]]) -> Vec<Vec<[f64; 2]>> {
    let pw: Vec<f64> = sites
        .iter()
        .zip(weights)
        .map(|(s, w)| s[0] * s[0] + s[1] * s[1] - w)
        .collect();
    (0..sites.len())
        .map(|i| {
            let mut poly = window.to_vec();
            for j in 0..sites.len() {
                if j == i || poly.is_empty() {
                    continue;
                }
                let a = [
                    2.0 * (sites[j][0] - sites[i][0]),
                    2.0 * (sites[j][1] - sites[i][1]),
                ];
                poly = clip_halfplane(&poly, a, pw[j] - pw[i]);
            }
            poly
        })
        .collect()
}

/// A plane's 2D frame: origin on the plane and an orthonormal basis with `e1 × e2` along `n`.
#[derive(Clone, Copy, Debug)]
pub struct PlaneFrame {
    /// Origin (the point of the plane closest to 0).
    pub origin: Vec3,
    /// First basis vector.
    pub e1: Vec3,
    /// Second basis vector.
    pub e2: Vec3,
    /// Unit normal.
    pub u: Vec3,
}

impl PlaneFrame {
    /// The frame of `plane`.
    pub fn new(plane: &Plane) -> PlaneFrame {
        let u = plane.unit_normal();
        let (e1, e2) = basis(&u);
        let nn = dot(&plane.n, &plane.n).sqrt();
        PlaneFrame {
            origin: scale(&u, plane.d / nn),
            e1,
            e2,
            u,
        }
    }

    /// 2D coordinates of the projection of `p`, and the signed distance of `p` to the plane.
    pub fn project(&self, p: &Vec3) -> ([f64; 2], f64) {
        let r = sub(p, &self.origin);
        ([dot(&r, &self.e1), dot(&r, &self.e2)], dot(&r, &self.u))
    }

    /// The 3D point of 2D coordinates `x`.
    pub fn lift(&self, x: &[f64; 2]) -> Vec3 {
        add(
            &self.origin,
            &add(&scale(&self.e1, x[0]), &scale(&self.e2, x[1])),
        )
    }
}

/// Sites and weights `−dist²` of 3D seeds projected on a plane.
pub fn project_seeds(frame: &PlaneFrame, seeds: &[Vec3]) -> (Vec<[f64; 2]>, Vec<f64>) {
    seeds
        .iter()
        .map(|p| {
            let (x, dd) = frame.project(p);
            (x, -dd * dd)
        })
        .unzip()
}
