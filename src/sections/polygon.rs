//! Convex-polygon helpers for sections: clipping by axis-aligned half-spaces (Sutherland–
//! Hodgman on a convex polygon, an `f64` construction) and 2D areas.

use super::plane::PointTag;
use crate::geom::Vec3;

/// Clips a convex polygon to `x_axis ≥ c` (`upper = false`) or `x_axis ≤ c` (`upper = true`).
pub fn clip_axis(poly: &[Vec3], axis: usize, c: f64, upper: bool) -> Vec<Vec3> {
    let tags = vec![PointTag::Clip; poly.len()];
    clip_axis_tagged(poly, &tags, axis, c, upper).0
}

/// As [`clip_axis`], carrying the vertex tags (new corners are tagged [`PointTag::Clip`]).
pub fn clip_axis_tagged(
    poly: &[Vec3],
    tags: &[PointTag],
    axis: usize,
    c: f64,
    upper: bool,
) -> (Vec<Vec3>, Vec<PointTag>) {
    let n = poly.len();
    let mut out = Vec::with_capacity(n + 2);
    let mut otags = Vec::with_capacity(n + 2);
    if n == 0 {
        return (out, otags);
    }
    let val = |p: &Vec3| if upper { c - p[axis] } else { p[axis] - c };
    for i in 0..n {
        let a = &poly[i];
        let b = &poly[(i + 1) % n];
        let (va, vb) = (val(a), val(b));
        if va >= 0.0 {
            out.push(*a);
            otags.push(tags[i]);
        }
        if (va >= 0.0) != (vb >= 0.0) {
            let t = va / (va - vb);
            let mut p: Vec3 = std::array::from_fn(|k| a[k] + t * (b[k] - a[k]));
            p[axis] = c;
            out.push(p);
            otags.push(PointTag::Clip);
        }
    }
    // Drop consecutive duplicates created by vertices lying on the clipping plane.
    let mut k = 0;
    while out.len() > 1 && k < out.len() {
        let j = (k + 1) % out.len();
        if out[k] == out[j] {
            out.remove(j);
            otags.remove(j);
        } else {
            k += 1;
        }
    }
    if out.len() < 3 {
        out.clear();
        otags.clear();
    }
    (out, otags)
}

/// Signed area of a 2D polygon (positive counter-clockwise).
pub fn area2d(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    if n < 3 {
        return 0.0;
    }
    let o = p[0];
    let mut s = 0.0;
    for k in 1..n - 1 {
        let (a, b) = (p[k], p[k + 1]);
        s += (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    }
    0.5 * s
}
