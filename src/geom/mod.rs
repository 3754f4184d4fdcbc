//! Geometry: small vector helpers, convex polygons, and the exact predicates.
//!
//! Points are `[f64; 3]` everywhere (no linear-algebra crate is needed: the few 3-vector
//! operations are the helpers below). Everything here is I/O-free and sequential.

mod expansion;
pub mod predicates;
pub mod similarity;
pub mod sphere_predicates;

pub use expansion::Expansion;
pub use similarity::Similarity;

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

/// `x·2^k`, exact unless the result overflows or falls below the normal range (applied in
/// steps, so `2^k` need not be representable).
pub fn mul_pow2(x: f64, k: i32) -> f64 {
    let mut x = x;
    let mut k = k;
    while k > 1000 {
        x *= 2f64.powi(1000);
        k -= 1000;
    }
    while k < -1000 {
        x *= 2f64.powi(-1000);
        k += 1000;
    }
    x * 2f64.powi(k)
}

/// The exponent `e` with `2^e ≤ |x| < 2^(e+1)` of a finite non-zero `x` (subnormals included).
pub fn exponent(x: f64) -> i32 {
    let b = x.abs().to_bits();
    let e = ((b >> 52) & 0x7ff) as i32;
    if e == 0 {
        // Subnormal: 2^-1074 · mantissa.
        let m = b & ((1u64 << 52) - 1);
        -1074 + (63 - m.leading_zeros() as i32)
    } else {
        e - 1023
    }
}

/// The plane `n·x = d` rescaled by a power of two so that `max |n_k|` lies in `[1, 2)`: the
/// same plane, exactly (a power-of-two scaling rounds only components that fall below the
/// normal range, i.e. normals whose components differ by more than ~2^1021 in magnitude), so
/// that norms, dot products and exact predicates of it neither overflow nor underflow for
/// normals of any magnitude. `None` for a zero or non-finite normal, or when the rescaled
/// offset is not finite (a plane farther than ~1e308 times its normal's scale from the origin).
///
/// ```
/// use vorocosm::geom::normalize_plane_pow2;
/// assert_eq!(normalize_plane_pow2(&[1e300, 0.0, 0.0], 5e299).map(|p| p.1 / p.0[0]), Some(0.5));
/// assert_eq!(normalize_plane_pow2(&[0.0, -3.0, 0.0], 6.0), Some(([0.0, -1.5, 0.0], 3.0)));
/// ```
pub fn normalize_plane_pow2(n: &Vec3, d: f64) -> Option<(Vec3, f64)> {
    let m = n[0].abs().max(n[1].abs()).max(n[2].abs());
    if !(m.is_finite() && m > 0.0 && d.is_finite()) {
        return None;
    }
    let k = -exponent(m);
    let ns: Vec3 = std::array::from_fn(|a| mul_pow2(n[a], k));
    let ds = mul_pow2(d, k);
    ds.is_finite().then_some((ns, ds))
}
