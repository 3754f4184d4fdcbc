//! Section polygons ([`SectionPolygon`], [`PointTag`]) and convex-polygon helpers: clipping by
//! axis-aligned half-spaces (Sutherland–Hodgman on a convex polygon, an `f64` construction) and
//! 2D areas.

use crate::cells::GenKey;
use crate::geom::Vec3;

/// Where a vertex of a section polygon comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointTag {
    /// The crossing of the cell edge between the faces with these two generators (neighbour
    /// seed id ≥ 0 with its periodic shift, or wall id < 0), in the cell's frame.
    Edge(GenKey, GenKey),
    /// A cell vertex lying exactly on the plane (its index in the cell; its global identity is
    /// `cell.vertex_keys(k)`).
    Vertex(u32),
    /// A corner created by clipping to the box (periodic oblique planes) or the inner box.
    Clip,
}

/// One polygon of a plane section: plane ∩ cell (or ∩ a periodic image of the cell).
#[derive(Clone, Debug, PartialEq)]
pub struct SectionPolygon {
    /// Index of the plane in the list given.
    pub plane: usize,
    /// Cell (seed id).
    pub cell: u32,
    /// Periodic image of the cell the polygon belongs to (zero outside periodic domains).
    pub shift: [i32; 3],
    /// Vertices in 3D, counter-clockwise seen from the side the plane normal points to.
    pub vertices: Vec<Vec3>,
    /// Origin of each vertex.
    pub tags: Vec<PointTag>,
    /// Area.
    pub area: f64,
    /// Perimeter.
    pub perimeter: f64,
    /// Number of sides (distinct vertices).
    pub n_sides: usize,
    /// Cut by the domain boundary, cell touching a wall, or in the amplify guard.
    pub boundary: bool,
}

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
