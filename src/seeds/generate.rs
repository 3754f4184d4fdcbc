//! Seed generators: Poisson (uniform), lattices, perturbed lattices and clustered sets.
//!
//! Every generator takes an explicit RNG seed (`rand_pcg::Pcg64::seed_from_u64`): same seed,
//! same points, on every machine and thread count.

use super::SeedSet;
use crate::error::{Error, Result};
use crate::geom::{Aabb, Vec3};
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

    /// A lattice with `k` cells per side (spacing `h_a = side_a / k` on each axis): SC has `k³`
    /// points at `((i+½)h, (j+½)h, (l+½)h)`, BCC two such sets at offsets ¼h and ¾h, FCC four at
    /// (¼,¼,¼), (¾,¾,¼), (¾,¼,¾), (¼,¾,¾)·h, so no point lies on a wall. Order: i (x) slowest,
    /// then j, l, then the sub-lattice.
    ///
    /// # Errors
    /// `k == 0`, more than 2^31 points, or a degenerate box.
    pub fn lattice(kind: Lattice, k: usize, bounds: &Aabb) -> Result<SeedSet> {
        check_box(bounds)?;
        if k == 0 {
            return Err(Error::param("per-side", "must be at least 1"));
        }
        let offs = kind.offsets();
        let total = (k as u128).pow(3) * offs.len() as u128;
        if total > (1u128 << 31) {
            return Err(Error::param(
                "per-side",
                format!("{k} gives {total} points, too many"),
            ));
        }
        let size = bounds.size();
        let h = [size[0] / k as f64, size[1] / k as f64, size[2] / k as f64];
        let mut xyz = Vec::with_capacity(total as usize);
        for i in 0..k {
            for j in 0..k {
                for l in 0..k {
                    for o in offs {
                        let c = [i as f64 + o[0], j as f64 + o[1], l as f64 + o[2]];
                        xyz.push([
                            bounds.lo[0] + c[0] * h[0],
                            bounds.lo[1] + c[1] * h[1],
                            bounds.lo[2] + c[2] * h[2],
                        ]);
                    }
                }
            }
        }
        Ok(SeedSet { xyz })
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
