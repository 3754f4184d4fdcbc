//! Seed generators: Poisson (uniform), lattices, perturbed lattices and clustered sets.
//!
//! Every generator takes an explicit RNG seed (`rand_pcg::Pcg64::seed_from_u64`): same seed,
//! same points, on every machine and thread count.

use super::SeedSet;
use crate::error::{Error, Result};
use crate::geom::{Aabb, Expansion, Similarity, Vec3};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

/// Lattice types.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Lattice {
    /// Simple cubic: cells are cubes (6 faces).
    Sc,
    /// Body-centred cubic: cells are truncated octahedra (14 faces: 6 squares, 8 hexagons).
    Bcc,
    /// Face-centred cubic: cells are rhombic dodecahedra (12 faces).
    Fcc,
}

impl std::str::FromStr for Lattice {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "sc" | "cubic" => Ok(Lattice::Sc),
            "bcc" => Ok(Lattice::Bcc),
            "fcc" => Ok(Lattice::Fcc),
            _ => Err(format!("unknown lattice '{s}' (expected sc, bcc or fcc)")),
        }
    }
}

impl Lattice {
    /// Offsets of the sub-lattices in units of the spacing h.
    pub fn offsets(&self) -> &'static [[f64; 3]] {
        match self {
            Lattice::Sc => &[[0.5, 0.5, 0.5]],
            Lattice::Bcc => &[[0.25, 0.25, 0.25], [0.75, 0.75, 0.75]],
            Lattice::Fcc => &[
                [0.25, 0.25, 0.25],
                [0.75, 0.75, 0.25],
                [0.75, 0.25, 0.75],
                [0.25, 0.75, 0.75],
            ],
        }
    }
}

/// A lattice generated in exact lattice units: the seeds are small integers (times an exact
/// side ratio on each axis) in a *frame* box, and [`ExactLattice::frame`] maps the frame to the
/// user's box. A Voronoi diagram is similarity-invariant, so tessellating the frame points and
/// mapping the cells back gives the exact cells of the lattice the user asked for at any `k` and
/// side (`Tessellation::lattice` does this).
///
/// Frame units: SC seeds at `2i + 1` (one lattice cell is 2 units), BCC at `4i + 1` and `4i + 3`,
/// FCC at `4i + {1, 3}` (4 units per cell), so every Voronoi vertex is an integer too. The frame
/// box of axis `a` is `[0, m·r_a]` with `m = 2k` (SC) or `4k`, and `r_a = side_a / side_x`; the
/// similarity is `x_user = lo + (side_x / m)·x_frame`.
///
/// A box with unequal sides is exact when every `r_a` and its products with the frame integers
/// are exact binary numbers (e.g. sides 1 × 2 × 3, or 5 × 5 × 50); otherwise (a box whose side
/// ratios are not such numbers, e.g. 1 × 1.1 × 1) there is no exact frame: the seeds are then the
/// rounded user coordinates, the frame is the identity and `exact` is false.
///
/// ```
/// use vorocosm::geom::Aabb;
/// use vorocosm::seeds::{ExactLattice, Lattice};
/// let l = ExactLattice::new(Lattice::Fcc, 6, &Aabb::new([0.0; 3], [1.0; 3])).unwrap();
/// assert!(l.exact && l.seeds.len() == 4 * 216);
/// assert_eq!(l.seeds.xyz[1], [3.0, 3.0, 1.0]);
/// assert_eq!(l.bounds.hi, [24.0; 3]);
/// assert_eq!(l.user_seeds().xyz[0], [1.0 / 24.0; 3]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ExactLattice {
    /// The lattice type.
    pub kind: Lattice,
    /// Lattice cells per side.
    pub per_side: usize,
    /// The seeds in frame coordinates (same order as [`SeedSet::lattice`]).
    pub seeds: SeedSet,
    /// The box in frame coordinates.
    pub bounds: Aabb,
    /// Frame → user coordinates.
    pub frame: Similarity,
    /// Whether the frame points are the exact lattice (false only for a box whose side ratios
    /// admit no exact frame; see the type's docs).
    pub exact: bool,
}

impl Lattice {
    /// Frame units per lattice cell and the sub-lattice offsets in frame units.
    fn frame_offsets(&self) -> (u32, &'static [[u32; 3]]) {
        match self {
            Lattice::Sc => (2, &[[1, 1, 1]]),
            Lattice::Bcc => (4, &[[1, 1, 1], [3, 3, 3]]),
            Lattice::Fcc => (4, &[[1, 1, 1], [3, 3, 1], [3, 1, 3], [1, 3, 3]]),
        }
    }
}

impl ExactLattice {
    /// The lattice of `kind` with `k` cells per side in `bounds` (see the type's docs).
    ///
    /// # Errors
    /// `k == 0`, more than 2^31 points, or a degenerate box.
    pub fn new(kind: Lattice, k: usize, bounds: &Aabb) -> Result<ExactLattice> {
        check_box(bounds)?;
        if k == 0 {
            return Err(Error::param("per-side", "must be at least 1"));
        }
        let (unit, offs) = kind.frame_offsets();
        let total = (k as u128).pow(3) * offs.len() as u128;
        if total > (1u128 << 31) {
            return Err(Error::param(
                "per-side",
                format!("{k} gives {total} points, too many"),
            ));
        }
        let size = bounds.size();
        let m = (unit as u64 * k as u64) as f64;
        // Side ratios to the x side; exact when r·side_x == side_a and r has at most
        // 53 − bitlength(m) significant bits (then every frame integer j ≤ m times r is exact).
        let ratio: [f64; 3] = std::array::from_fn(|a| size[a] / size[0]);
        let exact = (0..3).all(|a| {
            Expansion::product2(ratio[a], size[0])
                .sub(&Expansion::from_f64(size[a]))
                .sign()
                == 0
                && significant_bits(ratio[a]) + (64 - (unit as u64 * k as u64).leading_zeros())
                    <= 53
        });
        let frame = if exact {
            Similarity::new(bounds.lo, size[0], m)?
        } else {
            Similarity::identity()
        };
        let (fbounds, coord): (Aabb, Box<dyn Fn(usize, u64) -> f64>) = if exact {
            (
                Aabb::new([0.0; 3], std::array::from_fn(|a| m * ratio[a])),
                Box::new(move |a, j| j as f64 * ratio[a]),
            )
        } else {
            // No exact frame: the rounded user coordinates, lo + (j / unit)·h.
            let h: [f64; 3] = std::array::from_fn(|a| size[a] / k as f64);
            let lo = bounds.lo;
            let u = unit as f64;
            (*bounds, Box::new(move |a, j| lo[a] + (j as f64 / u) * h[a]))
        };
        let mut xyz = Vec::with_capacity(total as usize);
        let u = unit as u64;
        for i in 0..k as u64 {
            for j in 0..k as u64 {
                for l in 0..k as u64 {
                    for o in offs {
                        xyz.push([
                            coord(0, u * i + o[0] as u64),
                            coord(1, u * j + o[1] as u64),
                            coord(2, u * l + o[2] as u64),
                        ]);
                    }
                }
            }
        }
        Ok(ExactLattice {
            kind,
            per_side: k,
            seeds: SeedSet { xyz },
            bounds: fbounds,
            frame,
            exact,
        })
    }

    /// The seeds in user coordinates (each frame point mapped by the frame: rounded).
    pub fn user_seeds(&self) -> SeedSet {
        SeedSet {
            xyz: self
                .seeds
                .xyz
                .iter()
                .map(|p| self.frame.point_to_user(p))
                .collect(),
        }
    }

    /// The lattice spacing on each axis in frame units.
    pub fn frame_spacing(&self) -> Vec3 {
        let s = self.bounds.size();
        std::array::from_fn(|a| s[a] / self.per_side as f64)
    }

    /// A perturbed lattice in the same frame: every frame coordinate moved by a uniform amount in
    /// `[−a·h, a·h)` (`h` the spacing on that axis), as [`SeedSet::perturbed`] does in user
    /// coordinates. Amplitude 0 gives the exact lattice back; the result is tessellated in the
    /// same frame and reported in the same user coordinates.
    ///
    /// # Errors
    /// A negative or non-finite amplitude.
    pub fn perturbed(&self, amplitude: f64, seed: u64) -> Result<ExactLattice> {
        let seeds = self
            .seeds
            .perturbed(amplitude, self.frame_spacing(), &self.bounds, seed)?;
        Ok(ExactLattice {
            seeds,
            exact: false,
            ..self.clone()
        })
    }
}

/// Number of significant bits of a finite double's significand (0 for zero).
fn significant_bits(x: f64) -> u32 {
    if x == 0.0 || !x.is_finite() {
        return 0;
    }
    let bits = x.abs().to_bits();
    let exp = (bits >> 52) & 0x7ff;
    let mant = bits & ((1u64 << 52) - 1);
    let full = if exp == 0 { mant } else { mant | (1u64 << 52) };
    64 - full.leading_zeros() - full.trailing_zeros()
}

fn check_box(b: &Aabb) -> Result<()> {
    for k in 0..3 {
        if !(b.lo[k].is_finite() && b.hi[k].is_finite()) || b.hi[k] <= b.lo[k] {
            return Err(Error::DegenerateDomain(format!(
                "box [{:?}, {:?}] has a non-positive or non-finite side",
                b.lo, b.hi
            )));
        }
    }
    Ok(())
}

/// One uniform coordinate in `[lo, hi)` (rejects the rare rounding onto `hi`).
fn uniform_in(rng: &mut Pcg64, lo: f64, hi: f64) -> f64 {
    loop {
        let x = lo + rng.random::<f64>() * (hi - lo);
        if x >= lo && x < hi {
            return x;
        }
    }
}

impl SeedSet {
    /// `n` independent uniform points in the half-open box (a binomial/Poisson point process with
    /// fixed count), ids in generation order.
    ///
    /// ```
    /// use vorocosm::{geom::Aabb, seeds::SeedSet};
    /// let b = Aabb::new([0.0; 3], [2.0, 1.0, 1.0]);
    /// let s = SeedSet::poisson(100, &b, 42).unwrap();
    /// assert_eq!(s.len(), 100);
    /// assert_eq!(s, SeedSet::poisson(100, &b, 42).unwrap());
    /// ```
    ///
    /// # Errors
    /// A degenerate box.
    pub fn poisson(n: usize, bounds: &Aabb, seed: u64) -> Result<SeedSet> {
        check_box(bounds)?;
        let mut rng = Pcg64::seed_from_u64(seed);
        let xyz = (0..n)
            .map(|_| {
                [
                    uniform_in(&mut rng, bounds.lo[0], bounds.hi[0]),
                    uniform_in(&mut rng, bounds.lo[1], bounds.hi[1]),
                    uniform_in(&mut rng, bounds.lo[2], bounds.hi[2]),
                ]
            })
            .collect();
        Ok(SeedSet { xyz })
    }

    /// A lattice with `k` cells per side (spacing `h_a = side_a / k` on each axis) in user
    /// coordinates: SC has `k³` points at `((i+½)h, (j+½)h, (l+½)h)`, BCC two such sets at
    /// offsets ¼h and ¾h, FCC four at (¼,¼,¼), (¾,¾,¼), (¾,¼,¾), (¼,¾,¾)·h, so no point lies on
    /// a wall. Order: i (x) slowest, then j, l, then the sub-lattice.
    ///
    /// These are the *rounded* user coordinates of [`ExactLattice::new`] (its frame points
    /// mapped by its similarity, the same numbers a tessellation of it reports as seeds). Unless
    /// they happen to be exact binary numbers (e.g. side 1 and `k` a power of two), a
    /// tessellation of them is a tessellation of a slightly *perturbed* lattice, with the tiny
    /// faces that perturbation really creates: for the exact lattice use
    /// `Tessellation::lattice`, which tessellates the exact frame points.
    ///
    /// # Errors
    /// As [`ExactLattice::new`].
    pub fn lattice(kind: Lattice, k: usize, bounds: &Aabb) -> Result<SeedSet> {
        Ok(ExactLattice::new(kind, k, bounds)?.user_seeds())
    }

    /// Moves every coordinate by a uniform amount in `[−a·h, a·h)` where `h` is `spacing` on that
    /// axis, keeping points inside `bounds` (half-open). Used to test near-degenerate inputs.
    ///
    /// # Errors
    /// A negative or non-finite amplitude.
    pub fn perturbed(
        &self,
        amplitude: f64,
        spacing: Vec3,
        bounds: &Aabb,
        seed: u64,
    ) -> Result<SeedSet> {
        if !(amplitude.is_finite() && amplitude >= 0.0) {
            return Err(Error::param("amplitude", "must be finite and non-negative"));
        }
        let mut rng = Pcg64::seed_from_u64(seed);
        let xyz = self
            .xyz
            .iter()
            .map(|p| {
                std::array::from_fn(|a| {
                    let d = (rng.random::<f64>() * 2.0 - 1.0) * amplitude * spacing[a];
                    let x = p[a] + d;
                    if x >= bounds.lo[a] && x < bounds.hi[a] {
                        x
                    } else {
                        p[a]
                    }
                })
            })
            .collect();
        Ok(SeedSet { xyz })
    }

    /// A clustered (Thomas) process: `n_clusters` uniform parents, `n` points spread around
    /// randomly chosen parents with isotropic Gaussian offsets of standard deviation `sigma`,
    /// wrapped periodically into the box.
    ///
    /// # Errors
    /// A degenerate box, `n_clusters == 0`, or `sigma` not positive.
    pub fn clustered(
        n: usize,
        n_clusters: usize,
        sigma: f64,
        bounds: &Aabb,
        seed: u64,
    ) -> Result<SeedSet> {
        check_box(bounds)?;
        if n_clusters == 0 {
            return Err(Error::param("clusters", "must be at least 1"));
        }
        if !(sigma.is_finite() && sigma > 0.0) {
            return Err(Error::param("sigma", "must be positive"));
        }
        let mut rng = Pcg64::seed_from_u64(seed);
        let parents = SeedSet::poisson(n_clusters, bounds, seed ^ 0x9e37_79b9_7f4a_7c15)?;
        let normal = rand_distr::Normal::new(0.0, sigma)
            .map_err(|e| Error::param("sigma", e.to_string()))?;
        let size = bounds.size();
        let xyz = (0..n)
            .map(|_| {
                let c = parents.xyz[rng.random_range(0..n_clusters)];
                std::array::from_fn(|a| {
                    let off: f64 = rng.sample(normal);
                    let mut x = (c[a] - bounds.lo[a] + off).rem_euclid(size[a]) + bounds.lo[a];
                    if !(x >= bounds.lo[a] && x < bounds.hi[a]) {
                        x = bounds.lo[a];
                    }
                    x
                })
            })
            .collect();
        Ok(SeedSet { xyz })
    }
}
