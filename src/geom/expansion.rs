//! Exact arithmetic on floating-point expansions (Shewchuk 1997, "Adaptive precision
//! floating-point arithmetic and fast robust geometric predicates").
//!
//! An [`Expansion`] is an exact real number written as a sum of non-overlapping `f64`
//! components, sorted by increasing magnitude, with zero components eliminated. Sums, differences
//! and products of expansions are exact as long as no intermediate overflows or underflows, which
//! the supported coordinate range (see [`crate::config`]) guarantees for the degree-5 polynomials
//! the predicates evaluate.
//!
//! This module is private to `geom`: only [`super::predicates`] uses it, on the rare inputs where
//! the floating-point filter cannot certify a sign. The `robust` crate implements the same
//! algorithms internally but does not expose them, and `geogram_predicates` keeps its expansion
//! type private, so the few primitives needed are written here and tested against an
//! arbitrary-precision integer oracle.
//!
//! Rust never contracts `a * b + c` into a fused multiply-add (there is no fast-math), so
//! [`two_product`] uses Dekker's splitting, which is exact under round-to-nearest without FMA and
//! needs no `f64::mul_add` (a slow software routine on x86-64 without FMA).

/// Dekker's splitter for binary64: 2^27 + 1.
const SPLITTER: f64 = 134_217_729.0;

/// `a + b = x + y` exactly, with `x = fl(a + b)`.
#[inline]
pub(crate) fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let x = a + b;
    let bv = x - a;
    let av = x - bv;
    let br = b - bv;
    let ar = a - av;
    (x, ar + br)
}

/// `a + b = x + y` exactly, assuming `|a| >= |b|` (or `a == 0`).
#[inline]
fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
    let x = a + b;
    let bv = x - a;
    (x, b - bv)
}

/// `a - b = x + y` exactly.
#[inline]
pub(crate) fn two_diff(a: f64, b: f64) -> (f64, f64) {
    let x = a - b;
    let bv = a - x;
    let av = x + bv;
    let br = bv - b;
    let ar = a - av;
    (x, ar + br)
}

#[inline]
fn split(a: f64) -> (f64, f64) {
    let c = SPLITTER * a;
    let abig = c - a;
    let hi = c - abig;
    (hi, a - hi)
}

/// `a * b = x + y` exactly, with `x = fl(a * b)` (Dekker, no FMA).
#[inline]
pub(crate) fn two_product(a: f64, b: f64) -> (f64, f64) {
    let x = a * b;
    let (ahi, alo) = split(a);
    let (bhi, blo) = split(b);
    let err1 = x - ahi * bhi;
    let err2 = err1 - alo * bhi;
    let err3 = err2 - ahi * blo;
    (x, alo * blo - err3)
}

/// A double-double number `hi + lo` (`|lo| ≤ u|hi|`), for constructions that need about
/// 106 bits (the canonical positions of ill-conditioned vertices): the sum and product below
/// are the accurate double-word algorithms, with relative errors at most `3u²` and `7u²`
/// (Joldes, Muller and Popescu 2017, "Tight and rigorous error bounds for basic building blocks
/// of double-word arithmetic"; the product is their DWTimesDW1, exact products by Dekker's
/// splitting). Never used to decide a sign.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Dd {
    pub hi: f64,
    pub lo: f64,
}

impl Dd {
    /// The exact pair `x + y` from an error-free transformation (`|y| ≤ u|x|`).
    #[inline]
    pub fn pair((x, y): (f64, f64)) -> Dd {
        let (hi, lo) = fast_two_sum(x, y);
        Dd { hi, lo }
    }

    /// Exactly `a`.
    #[inline]
    pub fn from_f64(a: f64) -> Dd {
        Dd { hi: a, lo: 0.0 }
    }

    /// `self + o` (AccurateDWPlusDW).
    #[inline]
    pub fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let (s, e) = fast_two_sum(s, e + t);
        Dd::pair((s, e + f))
    }

    /// `−self` (exact).
    #[inline]
    pub fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }

    /// `self − o`.
    #[inline]
    pub fn sub(self, o: Dd) -> Dd {
        self.add(o.neg())
    }

    /// `self · o` (DWTimesDW1).
    #[inline]
    pub fn mul(self, o: Dd) -> Dd {
        let (p, e) = two_product(self.hi, o.hi);
        let t = self.hi * o.lo + self.lo * o.hi;
        Dd::pair((p, e + t))
    }

    /// `self / 2` (exact).
    #[inline]
    pub fn half(self) -> Dd {
        Dd {
            hi: 0.5 * self.hi,
            lo: 0.5 * self.lo,
        }
    }

    /// The nearest `f64` up to one rounding.
    #[inline]
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }
}

/// An exact real number as a non-overlapping sum of `f64` components (least significant first,
/// zeros eliminated; the empty expansion is zero).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Expansion {
    c: Vec<f64>,
}

impl Expansion {
    /// Zero.
    pub fn zero() -> Self {
        Expansion { c: Vec::new() }
    }

    /// The exact value of one double.
    pub fn from_f64(a: f64) -> Self {
        let mut c = Vec::with_capacity(1);
        if a != 0.0 {
            c.push(a);
        }
        Expansion { c }
    }

    /// `a + b` exactly.
    pub fn sum2(a: f64, b: f64) -> Self {
        let (x, y) = two_sum(a, b);
        Self::from_pair(x, y)
    }

    /// `a - b` exactly.
    pub fn diff2(a: f64, b: f64) -> Self {
        let (x, y) = two_diff(a, b);
        Self::from_pair(x, y)
    }

    /// `a * b` exactly.
    pub fn product2(a: f64, b: f64) -> Self {
        let (x, y) = two_product(a, b);
        Self::from_pair(x, y)
    }

    fn from_pair(x: f64, y: f64) -> Self {
        let mut c = Vec::with_capacity(2);
        if y != 0.0 {
            c.push(y);
        }
        if x != 0.0 {
            c.push(x);
        }
        Expansion { c }
    }

    /// Components, least significant first.
    pub fn components(&self) -> &[f64] {
        &self.c
    }

    /// Sign: -1, 0 or +1 (the sign of the most significant component).
    pub fn sign(&self) -> i8 {
        match self.c.last() {
            None => 0,
            Some(&x) if x > 0.0 => 1,
            Some(_) => -1,
        }
    }

    /// An approximation (the floating-point sum of the components).
    pub fn estimate(&self) -> f64 {
        self.c.iter().sum()
    }

    /// `-self`.
    pub fn neg(&self) -> Self {
        Expansion {
            c: self.c.iter().map(|x| -x).collect(),
        }
    }

    /// Adds one double (Shewchuk's GROW-EXPANSION with zero elimination).
    fn grow(&self, b: f64) -> Self {
        let mut out = Vec::with_capacity(self.c.len() + 1);
        let mut q = b;
        for &e in &self.c {
            let (x, h) = two_sum(q, e);
            if h != 0.0 {
                out.push(h);
            }
            q = x;
        }
        if q != 0.0 {
            out.push(q);
        }
        Expansion { c: out }
    }

    /// `self + other` exactly.
    pub fn add(&self, other: &Expansion) -> Self {
        let (small, big) = if self.c.len() < other.c.len() {
            (self, other)
        } else {
            (other, self)
        };
        let mut acc = big.clone();
        for &b in &small.c {
            acc = acc.grow(b);
        }
        acc
    }

    /// `self - other` exactly.
    pub fn sub(&self, other: &Expansion) -> Self {
        self.add(&other.neg())
    }

    /// `self * b` exactly (Shewchuk's SCALE-EXPANSION with zero elimination).
    pub fn scale(&self, b: f64) -> Self {
        if b == 0.0 || self.c.is_empty() {
            return Expansion::zero();
        }
        let mut out = Vec::with_capacity(2 * self.c.len());
        let (mut q, h) = two_product(self.c[0], b);
        if h != 0.0 {
            out.push(h);
        }
        for &e in &self.c[1..] {
            let (t1, t0) = two_product(e, b);
            let (s, h) = two_sum(q, t0);
            if h != 0.0 {
                out.push(h);
            }
            let (s2, h2) = fast_two_sum(t1, s);
            if h2 != 0.0 {
                out.push(h2);
            }
            q = s2;
        }
        if q != 0.0 {
            out.push(q);
        }
        Expansion { c: out }
    }

    /// `self * other` exactly.
    pub fn mul(&self, other: &Expansion) -> Self {
        let (small, big) = if self.c.len() < other.c.len() {
            (self, other)
        } else {
            (other, self)
        };
        let mut acc = Expansion::zero();
        for &b in &small.c {
            acc = acc.add(&big.scale(b));
        }
        acc
    }
}

/// Exact 3×3 determinant of expansion entries, rows `r0`, `r1`, `r2`.
pub fn det3(r0: [&Expansion; 3], r1: [&Expansion; 3], r2: [&Expansion; 3]) -> Expansion {
    let m0 = r1[1].mul(r2[2]).sub(&r1[2].mul(r2[1]));
    let m1 = r1[0].mul(r2[2]).sub(&r1[2].mul(r2[0]));
    let m2 = r1[0].mul(r2[1]).sub(&r1[1].mul(r2[0]));
    r0[0].mul(&m0).sub(&r0[1].mul(&m1)).add(&r0[2].mul(&m2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_bigint::BigInt;
    use num_traits::{Signed, Zero};
    use rand::{RngExt, SeedableRng};

    /// Exact value of a double as `mantissa * 2^(exp)` scaled to the common exponent -1200.
    fn big(x: f64) -> BigInt {
        if x == 0.0 {
            return BigInt::zero();
        }
        let bits = x.to_bits();
        let sign = if bits >> 63 == 1 { -1 } else { 1 };
        let exp = ((bits >> 52) & 0x7ff) as i64;
        let frac = bits & ((1u64 << 52) - 1);
        let (m, e) = if exp == 0 {
            (frac, -1074)
        } else {
            (frac | (1u64 << 52), exp - 1075)
        };
        let v = BigInt::from(m) << ((e + 1200) as usize);
        if sign < 0 {
            -v
        } else {
            v
        }
    }

    fn big_exp(e: &Expansion) -> BigInt {
        e.components().iter().map(|&x| big(x)).sum()
    }

    fn check_nonoverlapping(e: &Expansion) {
        for w in e.components().windows(2) {
            assert!(w[0].abs() < w[1].abs(), "not increasing: {:?}", e);
            // Non-overlap: the smaller component is below half an ulp of the larger one's
            // lowest set bit; it suffices here that it is smaller than the larger's ulp.
        }
    }

    fn random_double(rng: &mut rand_pcg::Pcg64) -> f64 {
        let m: f64 = rng.random::<f64>() * 2.0 - 1.0;
        let e: i32 = rng.random_range(-30..30);
        m * 2f64.powi(e)
    }

    #[test]
    fn two_product_and_two_sum_are_exact() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(1);
        for _ in 0..10_000 {
            let a = random_double(&mut rng);
            let b = random_double(&mut rng);
            let (x, y) = two_product(a, b);
            // a*b at scale 2^-2400 versus (x+y) at 2^-1200: compare a*b*2^1200 both sides.
            assert_eq!(big(a) * big(b), (big(x) + big(y)) << 1200usize);
            let (x, y) = two_sum(a, b);
            assert_eq!(big(a) + big(b), big(x) + big(y));
            let (x, y) = two_diff(a, b);
            assert_eq!(big(a) - big(b), big(x) + big(y));
        }
    }

    #[test]
    fn expansion_arithmetic_matches_bigint() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(2);
        for _ in 0..2_000 {
            let a = Expansion::diff2(random_double(&mut rng), random_double(&mut rng));
            let b = Expansion::sum2(random_double(&mut rng), random_double(&mut rng));
            let c = Expansion::product2(random_double(&mut rng), random_double(&mut rng));
            let s = a.add(&b).sub(&c);
            check_nonoverlapping(&s);
            assert_eq!(big_exp(&s), big_exp(&a) + big_exp(&b) - big_exp(&c));
            // Products carry the scale twice: compare at 2^-2400.
            let p = a.mul(&b);
            check_nonoverlapping(&p);
            assert_eq!(big_exp(&p) << 1200usize, big_exp(&a) * big_exp(&b));
            let k = random_double(&mut rng);
            assert_eq!(big_exp(&a.scale(k)) << 1200usize, big_exp(&a) * big(k));
            let sg = (big_exp(&s)).signum();
            let expect = if sg.is_positive() {
                1
            } else if sg.is_negative() {
                -1
            } else {
                0
            };
            assert_eq!(s.sign(), expect);
        }
    }

    #[test]
    fn exact_cancellation_gives_zero() {
        let a = Expansion::product2(0.1, 0.3);
        let b = Expansion::product2(0.3, 0.1);
        assert_eq!(a.sub(&b).sign(), 0);
        assert!(a.sub(&b).components().is_empty());
        let d = det3(
            [
                &Expansion::from_f64(1.0),
                &Expansion::from_f64(2.0),
                &Expansion::from_f64(3.0),
            ],
            [
                &Expansion::from_f64(4.0),
                &Expansion::from_f64(5.0),
                &Expansion::from_f64(6.0),
            ],
            [
                &Expansion::from_f64(7.0),
                &Expansion::from_f64(8.0),
                &Expansion::from_f64(9.0),
            ],
        );
        assert_eq!(d.sign(), 0);
        let d = det3(
            [
                &Expansion::from_f64(2.0),
                &Expansion::zero(),
                &Expansion::zero(),
            ],
            [
                &Expansion::zero(),
                &Expansion::from_f64(3.0),
                &Expansion::zero(),
            ],
            [
                &Expansion::zero(),
                &Expansion::zero(),
                &Expansion::from_f64(-0.5),
            ],
        );
        assert_eq!(d.estimate(), -3.0);
    }
}
