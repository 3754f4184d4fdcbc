//! Domains: a box with walls, a fully periodic box, and the paper's `amplify` guard.
//!
//! # The amplify guard (one concept)
//! The paper inserts its seeds "in a volume pixels³ × amplify" bigger than the box it analyses,
//! to keep the analysed cells away from the walls. A guarded [`Domain`] knows both boxes:
//! [`Domain::bounds`] is the **outer** box (seeds and walls), [`Domain::inner_box`] the
//! **inner** (analysis) box whose seeds' cells are reported. Build one with
//! [`Domain::with_amplify`]; a [`Tessellation`](crate::cells::Tessellation) of a guarded domain
//! reports the inner cells without further calls.
//!
//! The factor has two readings ([`AmplifyOf`]): the paper's text multiplies the **volume**
//! (sides × F^{1/3}: with F = 1.2 the inner box holds 1/1.2 = 83 % of the seeds), an older
//! reading of this code multiplied the **sides** (volume × F³ = 1.728: 58 % of the seeds inside).
//!
//! ```
//! use vorocosm::cells::{Amplify, Domain};
//! let d = Domain::cube(1.0).with_amplify(Amplify::volume(1.2)).unwrap();
//! assert!((d.volume() - 1.2).abs() < 1e-12);
//! assert_eq!(d.inner_box(), Domain::cube(1.0).bounds);
//! let s = Domain::cube(1.0).with_amplify(Amplify::side(1.2)).unwrap();
//! assert!((s.volume() - 1.728).abs() < 1e-12);
//! ```

use crate::error::{Error, Result};
use crate::geom::{Aabb, Vec3};

/// What the amplify factor multiplies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AmplifyOf {
    /// The volume (the paper's text: "a volume pixels³ × amplify"); sides × F^{1/3}.
    Volume,
    /// The sides (volume × F³).
    Side,
}

impl std::str::FromStr for AmplifyOf {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "volume" | "vol" => Ok(AmplifyOf::Volume),
            "side" | "sides" => Ok(AmplifyOf::Side),
            _ => Err(format!(
                "unknown amplify reading '{s}' (expected side or volume)"
            )),
        }
    }
}

impl AmplifyOf {
    /// The name used on the command line and in summaries (`volume`, `side`).
    pub fn name(self) -> &'static str {
        match self {
            AmplifyOf::Volume => "volume",
            AmplifyOf::Side => "side",
        }
    }
}

/// An amplify factor with its reading.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Amplify {
    /// The factor F (≥ 1).
    pub factor: f64,
    /// What it multiplies.
    pub of: AmplifyOf,
}

impl Amplify {
    /// F multiplies the volume (the paper's reading).
    pub fn volume(factor: f64) -> Amplify {
        Amplify {
            factor,
            of: AmplifyOf::Volume,
        }
    }

    /// F multiplies the sides.
    pub fn side(factor: f64) -> Amplify {
        Amplify {
            factor,
            of: AmplifyOf::Side,
        }
    }

    /// The factor applied to each side: F or F^{1/3}.
    pub fn side_factor(&self) -> f64 {
        match self.of {
            AmplifyOf::Side => self.factor,
            AmplifyOf::Volume => self.factor.cbrt(),
        }
    }

    /// The ratio of outer to inner volume: F³ or F.
    pub fn volume_factor(&self) -> f64 {
        match self.of {
            AmplifyOf::Side => self.factor.powi(3),
            AmplifyOf::Volume => self.factor,
        }
    }
}

/// The amplify guard of a domain: the inner (analysis) box and the factor that made the outer
/// box from it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Guard {
    /// The inner box: only the cells of seeds inside it are reported.
    pub inner: Aabb,
    /// The factor and its reading.
    pub amplify: Amplify,
}

/// The region a tessellation fills.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Domain {
    /// The box (for periodic domains: one period, seeds in `[lo, hi)`); under an amplify guard
    /// the outer box, where the seeds are.
    pub bounds: Aabb,
    /// Periodic in all three axes (otherwise the six faces are walls).
    pub periodic: bool,
    /// The amplify guard, if any (walls only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guard: Option<Guard>,
}

impl Domain {
    /// A box with walls.
    pub fn walls(lo: Vec3, hi: Vec3) -> Domain {
        Domain {
            bounds: Aabb::new(lo, hi),
            periodic: false,
            guard: None,
        }
    }

    /// A fully periodic box.
    pub fn periodic(lo: Vec3, hi: Vec3) -> Domain {
        Domain {
            bounds: Aabb::new(lo, hi),
            periodic: true,
            guard: None,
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

    /// The paper's guard with the sides multiplied by `factor`: the same as
    /// `self.with_amplify(Amplify::side(factor))`.
    ///
    /// # Errors
    /// As [`Domain::with_amplify`].
    pub fn amplified(&self, factor: f64) -> Result<Domain> {
        self.with_amplify(Amplify::side(factor))
    }

    /// The paper's guard: seeds fill this box scaled about its centre (sides × F, or
    /// × F^{1/3} when F multiplies the volume), cells are reported for the seeds in this box
    /// (the inner box of the result).
    ///
    /// # Errors
    /// A factor not finite or below 1, a periodic domain (it needs no guard), or a domain that
    /// already has a guard.
    pub fn with_amplify(&self, amplify: Amplify) -> Result<Domain> {
        let factor = amplify.factor;
        if !(factor.is_finite() && factor >= 1.0) {
            return Err(Error::param(
                "amplify",
                format!("must be a finite number >= 1, got {factor}"),
            ));
        }
        if self.periodic {
            return Err(Error::param(
                "amplify",
                "is a guard for boxes with walls; a periodic box needs none",
            ));
        }
        if self.guard.is_some() {
            return Err(Error::param("amplify", "the domain already has a guard"));
        }
        let f = amplify.side_factor();
        let c = self.bounds.center();
        let s = self.bounds.size();
        // Rounding of the scaled sides must not cut the inner box.
        let lo: Vec3 = std::array::from_fn(|k| f64::min(c[k] - 0.5 * f * s[k], self.bounds.lo[k]));
        let hi: Vec3 = std::array::from_fn(|k| f64::max(c[k] + 0.5 * f * s[k], self.bounds.hi[k]));
        Ok(Domain {
            bounds: Aabb::new(lo, hi),
            periodic: false,
            guard: Some(Guard {
                inner: self.bounds,
                amplify,
            }),
        })
    }

    /// The analysis box: the inner box under a guard, else [`Domain::bounds`].
    pub fn inner_box(&self) -> Aabb {
        self.guard.map(|g| g.inner).unwrap_or(self.bounds)
    }

    /// The outer box (seeds and walls): [`Domain::bounds`].
    pub fn outer_box(&self) -> Aabb {
        self.bounds
    }

    /// The amplify factor and reading, if the domain has a guard.
    pub fn amplify(&self) -> Option<Amplify> {
        self.guard.map(|g| g.amplify)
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
