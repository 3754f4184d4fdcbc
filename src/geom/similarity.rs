//! The similarity between a tessellation's exact frame and the user's coordinates.
//!
//! A Voronoi diagram is invariant under similarities (a translation and a uniform positive
//! scale map every bisector to the bisector of the images). So a lattice the user asks for in a
//! box `[lo, lo + L]` is tessellated in *frame* coordinates where its seeds are small integers
//! (exact binary numbers, whatever `K` and `L`), and every output is mapped back:
//!
//! `x_user = origin + (length / units)·x_frame`.
//!
//! Mapping outputs (positions, areas, volumes) back to user units is a construction: a few
//! roundings, like any `f64` output. Mapping a user's *input* primitive (a section plane, a
//! sphere, a box) into the frame costs exactly **one rounding** per number: each mapped number is
//! the correctly rounded value of its exact image (see [`Similarity::coord_to_frame`]). So a
//! plane or sphere whose exact image is a representable frame number (e.g. the plane `z = 1/2`
//! of a unit box, whose image is the integer `units/2`) stays exactly degenerate, and a number
//! the user could only type rounded (`1/3`) snaps to the frame number it rounds to when it is
//! within half an ulp of it.

use super::expansion::Expansion;
use super::{Aabb, Vec3};

/// `x_user = origin + (length / units)·x_frame`, with `length > 0` and `units > 0`.
///
/// The identity ([`Similarity::identity`]) is what a tessellation of user-given seeds uses; a
/// generated lattice (`Tessellation::lattice`) uses `origin = lo`, `length = L` (the box side)
/// and `units` = the side of the box in lattice units (`2K` for SC, `4K` for BCC and FCC).
///
/// ```
/// use vorocosm::geom::Similarity;
/// let s = Similarity::new([1.0, 0.0, 0.0], 3.0, 12.0).unwrap();
/// assert_eq!(s.point_to_user(&[4.0, 0.0, 8.0]), [2.0, 0.0, 2.0]);
/// // The plane x = 2 (user) is x = 4 in the frame: one correctly rounded number.
/// assert_eq!(s.plane_to_frame(&[1.0, 0.0, 0.0], 2.0), ([1.0, 0.0, 0.0], 4.0));
/// assert_eq!(s.coord_to_frame(2, 2.0), 8.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Similarity {
    origin: Vec3,
    length: f64,
    units: f64,
    /// `fl(length / units)`.
    s: f64,
    identity: bool,
}

impl Default for Similarity {
    fn default() -> Self {
        Similarity::identity()
    }
}

impl Similarity {
    /// The identity map.
    pub fn identity() -> Similarity {
        Similarity {
            origin: [0.0; 3],
            length: 1.0,
            units: 1.0,
            s: 1.0,
            identity: true,
        }
    }

    /// `x_user = origin + (length / units)·x_frame`.
    ///
    /// # Errors
    /// `length` or `units` not finite and positive, or a non-finite origin.
    pub fn new(origin: Vec3, length: f64, units: f64) -> crate::Result<Similarity> {
        let ok = length.is_finite() && length > 0.0 && units.is_finite() && units > 0.0;
        if !(ok && origin.iter().all(|x| x.is_finite())) {
            return Err(crate::Error::param(
                "frame",
                format!("needs a finite origin and positive length and units, got {origin:?}, {length}, {units}"),
            ));
        }
        let identity = origin == [0.0; 3] && length == units;
        Ok(Similarity {
            origin,
            length,
            units,
            s: length / units,
            identity,
        })
    }

    /// Whether this is the identity (then every map below returns its input unchanged).
    pub fn is_identity(&self) -> bool {
        self.identity
    }

    /// The user position of the frame origin.
    pub fn origin(&self) -> Vec3 {
        self.origin
    }

    /// The user length of `units` frame units.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The number of frame units in `length`.
    pub fn units(&self) -> f64 {
        self.units
    }

    /// The scale factor `fl(length / units)` (user length of one frame unit).
    pub fn scale(&self) -> f64 {
        self.s
    }

    /// A frame point in user coordinates: `origin + s·x` (a construction: two roundings per
    /// coordinate).
    #[inline]
    pub fn point_to_user(&self, x: &Vec3) -> Vec3 {
        if self.identity {
            return *x;
        }
        std::array::from_fn(|a| self.origin[a] + self.s * x[a])
    }

    /// A frame length (or displacement component) in user units.
    #[inline]
    pub fn length_to_user(&self, l: f64) -> f64 {
        if self.identity {
            l
        } else {
            l * self.s
        }
    }

    /// A frame area in user units.
    #[inline]
    pub fn area_to_user(&self, a: f64) -> f64 {
        if self.identity {
            a
        } else {
            a * self.s * self.s
        }
    }

    /// A frame volume in user units.
    #[inline]
    pub fn volume_to_user(&self, v: f64) -> f64 {
        if self.identity {
            v
        } else {
            v * self.s * self.s * self.s
        }
    }

    /// User coordinate `x` on `axis` in the frame: the correctly rounded value of
    /// `(x − origin)·units / length` (one rounding).
    pub fn coord_to_frame(&self, axis: usize, x: f64) -> f64 {
        if self.identity {
            return x;
        }
        let e = Expansion::diff2(x, self.origin[axis]).scale(self.units);
        div_round(&e, self.length)
    }

    /// A user point in the frame (one rounding per coordinate).
    pub fn point_to_frame(&self, x: &Vec3) -> Vec3 {
        std::array::from_fn(|a| self.coord_to_frame(a, x[a]))
    }

    /// A user length in the frame: `RN(l·units / length)`.
    pub fn length_to_frame(&self, l: f64) -> f64 {
        if self.identity {
            return l;
        }
        div_round(&Expansion::product2(l, self.units), self.length)
    }

    /// A user box in the frame (one rounding per bound).
    pub fn box_to_frame(&self, b: &Aabb) -> Aabb {
        Aabb::new(self.point_to_frame(&b.lo), self.point_to_frame(&b.hi))
    }

    /// The user plane `n·x = d` in the frame: `n·x' = d'` with the same normal and
    /// `d' = RN((d − n·origin)·units / length)` (one rounding; `d − n·origin` is exact).
    pub fn plane_to_frame(&self, n: &Vec3, d: f64) -> (Vec3, f64) {
        if self.identity {
            return (*n, d);
        }
        let e = Expansion::from_f64(d)
            .sub(&Expansion::product2(n[0], self.origin[0]))
            .sub(&Expansion::product2(n[1], self.origin[1]))
            .sub(&Expansion::product2(n[2], self.origin[2]))
            .scale(self.units);
        (*n, div_round(&e, self.length))
    }
}

/// The correctly rounded (to nearest, ties to even) quotient `e / den` for `den > 0`: an
/// estimate, then exact residuals `e − q·den` move `q` by one ulp until it is the nearest double.
/// Returns the (infinite or NaN) estimate unchanged when it is not finite.
pub(crate) fn div_round(e: &Expansion, den: f64) -> f64 {
    debug_assert!(den > 0.0);
    let mut q = e.estimate() / den;
    for _ in 0..16 {
        if !q.is_finite() {
            return q;
        }
        // The exact quotient minus q has the sign of r = e − q·den.
        let r = e.sub(&Expansion::product2(q, den));
        let dir = r.sign();
        if dir == 0 {
            return q;
        }
        let nb = if dir > 0 { q.next_up() } else { q.next_down() };
        // Half the gap towards the exact quotient, times den (exact: a power-of-two scaling).
        let half = Expansion::product2(0.5 * (nb - q), den);
        // (r − half)·dir < 0: q is nearer; > 0: nb is nearer; 0: a tie.
        let c = r.sub(&half).sign() * dir;
        if c < 0 {
            return q;
        }
        if c == 0 {
            // Ties to even: the one whose last significand bit is 0.
            return if q.to_bits() & 1 == 0 { q } else { nb };
        }
        q = nb;
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// Correct rounding against an exact rational oracle: for `a/b` with small integers the
    /// division `a as f64 / b as f64` is correctly rounded by IEEE, so both must agree; and for
    /// sums of two doubles divided by `den`, the residual of the result is at most half an ulp.
    #[test]
    fn div_round_is_correctly_rounded() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(1);
        for _ in 0..20_000 {
            let a: i64 = rng.random_range(-1_000_000..1_000_000);
            let b: i64 = rng.random_range(1..100_000);
            let q = div_round(&Expansion::from_f64(a as f64), b as f64);
            assert_eq!(q, a as f64 / b as f64, "{a}/{b}");
        }
        for _ in 0..20_000 {
            let x: f64 = rng.random::<f64>() * 10.0;
            let y: f64 = rng.random::<f64>() * 1e-17;
            let den: f64 = 0.1 + rng.random::<f64>();
            let e = Expansion::sum2(x, y);
            let q = div_round(&e, den);
            // |e − q·den| ≤ half the gap to each neighbour, times den.
            for nb in [q.next_up(), q.next_down()] {
                let r = e.sub(&Expansion::product2(q, den));
                let half = Expansion::product2(0.5 * (nb - q).abs(), den);
                let abs_r = if r.sign() < 0 { r.neg() } else { r };
                assert!(abs_r.sub(&half).sign() <= 0, "{x} + {y} over {den}");
            }
        }
        // Ties go to even: 3·2^-53·... (1 + 2^-53) is exactly halfway between 1 and next_up(1).
        let e = Expansion::sum2(1.0, f64::EPSILON / 2.0);
        assert_eq!(div_round(&e, 1.0), 1.0);
        let e = Expansion::sum2(1.0 + f64::EPSILON, f64::EPSILON / 2.0);
        assert_eq!(div_round(&e, 1.0), 1.0 + 2.0 * f64::EPSILON);
    }

    #[test]
    fn maps_to_frame_and_back() {
        // K = 6 FCC in a box [0.1, 1.1]^3 (length 1): frame units 24.
        let s = Similarity::new([0.1; 3], 1.0, 24.0).unwrap();
        for t in 0..=24 {
            let x = s.point_to_user(&[t as f64; 3]);
            let back = s.point_to_frame(&x);
            // A construction and one rounding back: within a few ulps of the frame number.
            assert!(
                (back[0] - t as f64).abs() <= 8.0 * f64::EPSILON * 24.0,
                "t = {t}"
            );
        }
        // The user plane z = 0.6 maps to 12: fl(0.6) − fl(0.1) is 0.5 − 2.8e-17 exactly, and the
        // one correct rounding of 24 times that is 12.
        assert_eq!(s.plane_to_frame(&[0.0, 0.0, 1.0], 0.6).1, 12.0);
        assert_eq!(s.length_to_frame(1.0 / 3.0), 8.0);
        assert!(Similarity::identity().is_identity());
        assert!(Similarity::new([0.0; 3], 0.0, 1.0).is_err());
        assert!(Similarity::new([0.0; 3], 2.0, 2.0).unwrap().is_identity());
    }
}
