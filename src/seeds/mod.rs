//! Seeds: the point sets that generate tessellations, and the grid used to find neighbours.
//!
//! * [`SeedSet`] holds coordinates in input order (the seed id is the index).
//! * [`generate`] makes Poisson (uniform), lattice (SC, BCC, FCC, perturbed) and clustered sets
//!   from an explicit RNG seed.
//! * [`grid::Grid`] is the cell-sorted uniform grid of buckets (CSR) for neighbour search.

pub mod generate;
pub mod grid;

pub use generate::{ExactLattice, Lattice};

use crate::error::{Error, Result};
use crate::geom::{Aabb, Vec3};

/// An indexed set of seed points; the id of a seed is its index in [`SeedSet::xyz`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SeedSet {
    /// Coordinates, in input (or generation) order.
    pub xyz: Vec<Vec3>,
}

impl SeedSet {
    /// Wraps coordinates (no validation; [`SeedSet::validate`] or the tessellation does it).
    pub fn new(xyz: Vec<Vec3>) -> Self {
        SeedSet { xyz }
    }

    /// Number of seeds.
    pub fn len(&self) -> usize {
        self.xyz.len()
    }

    /// Whether there are no seeds.
    pub fn is_empty(&self) -> bool {
        self.xyz.is_empty()
    }

    /// Checks every coordinate: finite, within the supported range, inside `bounds` (closed box,
    /// or half-open `[lo, hi)` when `half_open`), and no two seeds identical.
    ///
    /// # Errors
    /// [`Error::InvalidCoordinate`], [`Error::CoordinateRange`], [`Error::SeedOutsideDomain`],
    /// [`Error::DuplicateSeed`], [`Error::TooFewSeeds`] (fewer than 2).
    pub fn validate(&self, bounds: &Aabb, half_open: bool) -> Result<()> {
        validate_points(&self.xyz, bounds, half_open)
    }
}

/// [`SeedSet::validate`] on borrowed coordinates (seed id = index in `xyz`).
///
/// # Errors
/// As [`SeedSet::validate`].
pub fn validate_points(xyz: &[Vec3], bounds: &Aabb, half_open: bool) -> Result<()> {
    use crate::config::{MAX_COORDINATE_MAGNITUDE, MIN_COORDINATE_MAGNITUDE};
    if xyz.len() < 2 {
        return Err(Error::TooFewSeeds {
            needed: 2,
            got: xyz.len(),
        });
    }
    if xyz.len() >= u32::MAX as usize {
        return Err(Error::param("seeds", "more than 2^32 - 1 seeds"));
    }
    for (i, p) in xyz.iter().enumerate() {
        for &x in p {
            if !x.is_finite() {
                return Err(Error::InvalidCoordinate { index: i, value: x });
            }
            let a = x.abs();
            if a != 0.0 && !(MIN_COORDINATE_MAGNITUDE..=MAX_COORDINATE_MAGNITUDE).contains(&a) {
                return Err(Error::CoordinateRange { index: i, value: x });
            }
        }
        let inside = if half_open {
            bounds.contains_half_open(p)
        } else {
            bounds.contains(p)
        };
        if !inside {
            return Err(Error::SeedOutsideDomain {
                index: i,
                x: p[0],
                y: p[1],
                z: p[2],
                domain: format!(
                    "[{}, {}{} x [{}, {}{} x [{}, {}{}",
                    bounds.lo[0],
                    bounds.hi[0],
                    if half_open { ")" } else { "]" },
                    bounds.lo[1],
                    bounds.hi[1],
                    if half_open { ")" } else { "]" },
                    bounds.lo[2],
                    bounds.hi[2],
                    if half_open { ")" } else { "]" }
                ),
            });
        }
    }
    let mut order: Vec<u32> = (0..xyz.len() as u32).collect();
    let key = |i: u32| {
        let p = xyz[i as usize];
        // -0.0 == 0.0 as a seed position: normalise before comparing bit patterns.
        [p[0] + 0.0, p[1] + 0.0, p[2] + 0.0]
    };
    order.sort_unstable_by(|&a, &b| {
        let (pa, pb) = (key(a), key(b));
        pa.partial_cmp(&pb)
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(a.cmp(&b))
    });
    for w in order.windows(2) {
        if key(w[0]) == key(w[1]) {
            let (a, b) = (w[0].min(w[1]) as usize, w[0].max(w[1]) as usize);
            let p = xyz[a];
            return Err(Error::DuplicateSeed {
                first: a,
                second: b,
                x: p[0],
                y: p[1],
                z: p[2],
            });
        }
    }
    Ok(())
}
