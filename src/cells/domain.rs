//! Domains: a box with walls, a fully periodic box, and the paper's `amplify` guard.

use crate::error::{Error, Result};
use crate::geom::{Aabb, Vec3};

/// The region a tessellation fills.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Domain {
    /// The box (for periodic domains: one period, seeds in `[lo, hi)`).
    pub bounds: Aabb,
    /// Periodic in all three axes (otherwise the six faces are walls).
    pub periodic: bool,
}

impl Domain {
    /// A box with walls.
    pub fn walls(lo: Vec3, hi: Vec3) -> Domain {
        Domain {
            bounds: Aabb::new(lo, hi),
            periodic: false,
        }
    }

    /// A fully periodic box.
    pub fn periodic(lo: Vec3, hi: Vec3) -> Domain {
        Domain {
            bounds: Aabb::new(lo, hi),
            periodic: true,
        }
    }

    /// The cube `[0, side]³` with walls.
    pub fn cube(side: f64) -> Domain {
        Domain::walls([0.0; 3], [side; 3])
    }

    /// The period (side lengths).
    pub fn period(&self) -> Vec3 {
        self.bounds.size()
    }

    /// Volume of the box.
    pub fn volume(&self) -> f64 {
        self.bounds.volume()
    }

    /// Checks that the box has finite, positive sides within the supported coordinate range.
    ///
    /// # Errors
    /// [`Error::DegenerateDomain`].
    pub fn validate(&self) -> Result<()> {
        use crate::config::{MAX_COORDINATE_MAGNITUDE, MIN_COORDINATE_MAGNITUDE};
        let b = &self.bounds;
        for k in 0..3 {
            let (lo, hi) = (b.lo[k], b.hi[k]);
            if !(lo.is_finite() && hi.is_finite()) {
                return Err(Error::DegenerateDomain(format!(
                    "box bound on axis {k} is not finite ({lo}, {hi})"
                )));
            }
            if hi <= lo {
                return Err(Error::DegenerateDomain(format!(
                    "box has zero or negative extent on axis {k} ({lo} .. {hi})"
                )));
            }
            for x in [lo, hi] {
                if x != 0.0
                    && !(MIN_COORDINATE_MAGNITUDE..=MAX_COORDINATE_MAGNITUDE).contains(&x.abs())
                {
                    return Err(Error::DegenerateDomain(format!(
                        "box bound {x:e} on axis {k} is outside the supported range [1e-40, 1e50] (or 0)"
                    )));
                }
            }
            let side = hi - lo;
            if !(MIN_COORDINATE_MAGNITUDE..=MAX_COORDINATE_MAGNITUDE).contains(&side) {
                return Err(Error::DegenerateDomain(format!(
                    "box side {side:e} on axis {k} is outside the supported range [1e-40, 1e50]"
                )));
            }
        }
        Ok(())
    }

    /// The paper's guard: the box scaled by `factor` (> 1) about its centre, for generating seeds
    /// of which only those in `self` are reported.
    ///
    /// # Errors
    /// `factor` not finite or below 1.
    pub fn amplified(&self, factor: f64) -> Result<Domain> {
        if !(factor.is_finite() && factor >= 1.0) {
            return Err(Error::param(
                "amplify",
                format!("must be a finite number >= 1, got {factor}"),
            ));
        }
        let c = self.bounds.center();
        let s = self.bounds.size();
        let lo = std::array::from_fn(|k| c[k] - 0.5 * factor * s[k]);
        let hi = std::array::from_fn(|k| c[k] + 0.5 * factor * s[k]);
        Ok(Domain {
            bounds: Aabb::new(lo, hi),
            periodic: self.periodic,
        })
    }
}

/// Name of a wall id (−1 … −6).
pub fn wall_name(id: i64) -> &'static str {
    match id {
        -1 => "x0",
        -2 => "x1",
        -3 => "y0",
        -4 => "y1",
        -5 => "z0",
        -6 => "z1",
        _ => "?",
    }
}
