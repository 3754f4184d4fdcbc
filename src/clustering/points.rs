//! Point catalogues for pair counting (structure of arrays) and the box they live in.

use crate::error::{Error, Result};

/// A catalogue of points with optional per-object weights, as structure-of-arrays `f64`
/// columns (the layout the pair-count kernel reads).
///
/// Invariants (checked by [`Points::new`]): the columns have one length, every coordinate and
/// weight is finite, and weights are ≥ 0.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Points {
    /// x coordinates (length unit of the catalogue, e.g. Mpc/h).
    pub x: Vec<f64>,
    /// y coordinates.
    pub y: Vec<f64>,
    /// z coordinates.
    pub z: Vec<f64>,
    /// Per-object weights (pair weight = product, Corrfunc's `pair_product`), or `None`.
    pub w: Option<Vec<f64>>,
    /// Jackknife region label of each point (`0..K`), or `None`.
    pub region: Option<Vec<u32>>,
}

impl Points {
    /// Builds a catalogue from columns, checking lengths and values.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for unequal lengths; [`Error::InvalidCoordinate`] for a NaN
    /// or infinite coordinate; [`Error::InvalidParameter`] for a negative or non-finite weight.
    pub fn new(x: Vec<f64>, y: Vec<f64>, z: Vec<f64>, w: Option<Vec<f64>>) -> Result<Points> {
        let n = x.len();
        if y.len() != n || z.len() != n || w.as_ref().is_some_and(|w| w.len() != n) {
            return Err(Error::param(
                "points",
                "coordinate and weight columns must have the same length",
            ));
        }
        for (i, ((&a, &b), &c)) in x.iter().zip(&y).zip(&z).enumerate() {
            for v in [a, b, c] {
                if !v.is_finite() {
                    return Err(Error::InvalidCoordinate { index: i, value: v });
                }
            }
        }
        if let Some(w) = &w {
            if let Some((i, &v)) = w
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
            {
                return Err(Error::param(
                    "weights",
                    format!("weight of object {i} is {v}; weights must be finite and ≥ 0"),
                ));
            }
        }
        Ok(Points {
            x,
            y,
            z,
            w,
            region: None,
        })
    }

    /// Builds a catalogue from `[x, y, z]` rows without weights.
    ///
    /// # Errors
    /// As [`Points::new`].
    pub fn from_xyz(p: &[[f64; 3]]) -> Result<Points> {
        Points::new(
            p.iter().map(|q| q[0]).collect(),
            p.iter().map(|q| q[1]).collect(),
            p.iter().map(|q| q[2]).collect(),
            None,
        )
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// `true` when there is no point.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Weight of point `i` (1 without weights).
    pub fn weight(&self, i: usize) -> f64 {
        self.w.as_ref().map_or(1.0, |w| w[i])
    }

    /// Σ w and Σ w² (N and N without weights).
    pub fn weight_sums(&self) -> (f64, f64) {
        match &self.w {
            None => (self.len() as f64, self.len() as f64),
            Some(w) => (w.iter().sum(), w.iter().map(|v| v * v).sum()),
        }
    }

    /// The bounding box `(lo, hi)` of the points (`None` when empty).
    pub fn bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        if self.is_empty() {
            return None;
        }
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for i in 0..self.len() {
            for (k, v) in [self.x[i], self.y[i], self.z[i]].into_iter().enumerate() {
                lo[k] = lo[k].min(v);
                hi[k] = hi[k].max(v);
            }
        }
        Some((lo, hi))
    }

    /// The points with indices `idx`, in that order.
    pub fn select(&self, idx: &[usize]) -> Points {
        Points {
            x: idx.iter().map(|&i| self.x[i]).collect(),
            y: idx.iter().map(|&i| self.y[i]).collect(),
            z: idx.iter().map(|&i| self.z[i]).collect(),
            w: self.w.as_ref().map(|w| idx.iter().map(|&i| w[i]).collect()),
            region: self
                .region
                .as_ref()
                .map(|r| idx.iter().map(|&i| r[i]).collect()),
        }
    }

    /// Attaches jackknife region labels (one per point).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if the number of labels differs from the number of points.
    pub fn with_regions(mut self, labels: Vec<u32>) -> Result<Points> {
        if labels.len() != self.len() {
            return Err(Error::param(
                "jackknife",
                format!("{} region labels for {} points", labels.len(), self.len()),
            ));
        }
        self.region = Some(labels);
        Ok(self)
    }
}

/// Where the points live: an open region (no wrap; distances are Euclidean) or a periodic box
/// (distances by the minimum image).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Boundary {
    /// No periodicity.
    Open,
    /// A fully periodic box `[lo, hi)` (every point must lie in `[lo, hi]`).
    Periodic {
        /// Lower corner.
        lo: [f64; 3],
        /// Upper corner.
        hi: [f64; 3],
    },
}

impl Boundary {
    /// A periodic cube `[0, side)³`.
    pub fn periodic_cube(side: f64) -> Boundary {
        Boundary::Periodic {
            lo: [0.0; 3],
            hi: [side; 3],
        }
    }

    /// The periods (`None` when open).
    pub fn periods(&self) -> Option<[f64; 3]> {
        match self {
            Boundary::Open => None,
            Boundary::Periodic { lo, hi } => Some([hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]]),
        }
    }

    /// Checks that the box is valid, that `rmax` does not exceed half of any period and that
    /// every point lies in the box.
    ///
    /// # Errors
    /// [`Error::DegenerateDomain`], [`Error::InvalidParameter`] (`rmax`), or
    /// [`Error::InvalidParameter`] for the first point outside.
    pub fn validate(&self, rmax: f64, sets: &[&Points]) -> Result<()> {
        let Boundary::Periodic { lo, hi } = self else {
            return Ok(());
        };
        for k in 0..3 {
            if !(lo[k].is_finite() && hi[k].is_finite() && hi[k] > lo[k]) {
                return Err(Error::DegenerateDomain(format!(
                    "periodic box [{lo:?}, {hi:?}] has a non-positive or non-finite side"
                )));
            }
            let l = hi[k] - lo[k];
            if rmax > 0.5 * l {
                return Err(Error::param(
                    "rmax",
                    format!(
                        "{rmax} exceeds half the period {l} of axis {k}; the minimum image is \
                         ambiguous beyond L/2"
                    ),
                ));
            }
        }
        for p in sets {
            for i in 0..p.len() {
                let c = [p.x[i], p.y[i], p.z[i]];
                if (0..3).any(|k| c[k] < lo[k] || c[k] > hi[k]) {
                    return Err(Error::param(
                        "points",
                        format!(
                            "point {i} at ({}, {}, {}) lies outside the periodic box \
                             [{lo:?}, {hi:?}]",
                            c[0], c[1], c[2]
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}
