//! Geometry: small vector helpers, convex polygons, and the exact predicates.
//!
//! Points are `[f64; 3]` everywhere (no linear-algebra crate is needed: the few 3-vector
//! operations are the helpers below). Everything here is I/O-free and sequential.

mod expansion;
pub mod predicates;

pub use expansion::Expansion;

/// A point or vector in 3D.
pub type Vec3 = [f64; 3];

/// `a − b`.
#[inline]
pub fn sub(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a + b`.
#[inline]
pub fn add(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `s·a`.
#[inline]
pub fn scale(a: &Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// Dot product.
#[inline]
pub fn dot(a: &Vec3, b: &Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Cross product.
#[inline]
pub fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Euclidean norm.
#[inline]
pub fn norm(a: &Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// Axis-aligned box `[lo, hi]`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Aabb {
    /// Lower corner.
    pub lo: Vec3,
    /// Upper corner.
    pub hi: Vec3,
}

impl Aabb {
    /// The box `[lo, hi]`.
    pub fn new(lo: Vec3, hi: Vec3) -> Self {
        Aabb { lo, hi }
    }

    /// Side lengths.
    pub fn size(&self) -> Vec3 {
        sub(&self.hi, &self.lo)
    }

    /// Volume.
    pub fn volume(&self) -> f64 {
        let s = self.size();
        s[0] * s[1] * s[2]
    }

    /// Centre.
    pub fn center(&self) -> Vec3 {
        scale(&add(&self.lo, &self.hi), 0.5)
    }

    /// Whether `p` lies in the closed box.
    pub fn contains(&self, p: &Vec3) -> bool {
        (0..3).all(|k| p[k] >= self.lo[k] && p[k] <= self.hi[k])
    }

    /// Whether `p` lies in the half-open box `[lo, hi)`.
    pub fn contains_half_open(&self, p: &Vec3) -> bool {
        (0..3).all(|k| p[k] >= self.lo[k] && p[k] < self.hi[k])
    }
}

/// Area vector (½ Σ vᵢ × vᵢ₊₁, Newell's method) of a closed polygon; its norm is the area and
/// its direction the normal for a counter-clockwise loop.
pub fn polygon_area_vector(pts: &[Vec3]) -> Vec3 {
    let mut a = [0.0; 3];
    if pts.len() < 3 {
        return a;
    }
    // Relative to the first vertex for accuracy.
    let o = pts[0];
    for k in 1..pts.len() - 1 {
        let u = sub(&pts[k], &o);
        let w = sub(&pts[k + 1], &o);
        let c = cross(&u, &w);
        a = add(&a, &c);
    }
    scale(&a, 0.5)
}

/// Perimeter of a closed polygon.
pub fn polygon_perimeter(pts: &[Vec3]) -> f64 {
    let n = pts.len();
    (0..n).map(|k| norm(&sub(&pts[(k + 1) % n], &pts[k]))).sum()
}
