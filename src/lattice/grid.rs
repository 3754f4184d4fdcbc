//! The pixel lattice: `pixels³` points over the analysis box.

use crate::error::{Error, Result};
use crate::geom::{Aabb, Vec3};

/// Where the lattice points sit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PixelGrid {
    /// The paper's: `pixels` points per axis from `lo` to `hi` inclusive, spacing
    /// `δ = side/(pixels − 1)` ("the conversion to the physical lattice is obtained by
    /// multiplying the unit by δ = side/(pixels − 1)"). A pixel stands for a `δ³` voxel, so the
    /// voxels of the boundary points stick out of the box by `δ/2`.
    Nodes,
    /// Voxel centres: `pixels` voxels of side `δ = side/pixels`, points at `lo + (i + ½)δ`; the
    /// voxels tile the box exactly.
    Centres,
}

impl std::str::FromStr for PixelGrid {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "nodes" | "paper" => Ok(PixelGrid::Nodes),
            "centres" | "centers" | "voxels" => Ok(PixelGrid::Centres),
            _ => Err(format!(
                "unknown pixel grid '{s}' (expected nodes or centres)"
            )),
        }
    }
}

/// A `pixels³` lattice over a box (the same number of points on each axis, as in the paper;
/// a non-cubic box gets a different spacing per axis).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct LatticeSpec {
    /// The box the lattice covers (the analysis box: the inner box under an amplify guard).
    pub bounds: Aabb,
    /// Points per axis.
    pub pixels: usize,
    /// Where the points sit.
    pub grid: PixelGrid,
    /// Spacing per axis.
    pub delta: Vec3,
}

impl LatticeSpec {
    /// The lattice of `pixels` points per axis over `bounds`.
    ///
    /// # Errors
    /// `pixels < 2`, more than 2^20 points per axis, or a degenerate box.
    pub fn new(bounds: Aabb, pixels: usize, grid: PixelGrid) -> Result<LatticeSpec> {
        if pixels < 2 {
            return Err(Error::param(
                "pixels",
                format!("must be at least 2, got {pixels}"),
            ));
        }
        if pixels > 1 << 20 {
            return Err(Error::param(
                "pixels",
                format!("{pixels} points per axis is beyond the supported 2^20"),
            ));
        }
        let s = bounds.size();
        if !s.iter().all(|x| x.is_finite() && *x > 0.0) {
            return Err(Error::DegenerateDomain(format!(
                "lattice box {bounds:?} has a non-positive side"
            )));
        }
        let div = match grid {
            PixelGrid::Nodes => (pixels - 1) as f64,
            PixelGrid::Centres => pixels as f64,
        };
        Ok(LatticeSpec {
            bounds,
            pixels,
            grid,
            delta: std::array::from_fn(|k| s[k] / div),
        })
    }

    /// Coordinate of index `i` on axis `k`. Nodes: `lo + i·δ`, the last index exactly `hi`;
    /// centres: `lo + (i + ½)·δ`.
    #[inline]
    pub fn coord(&self, k: usize, i: usize) -> f64 {
        match self.grid {
            PixelGrid::Nodes => {
                if i + 1 == self.pixels {
                    self.bounds.hi[k]
                } else {
                    self.bounds.lo[k] + i as f64 * self.delta[k]
                }
            }
            PixelGrid::Centres => self.bounds.lo[k] + (i as f64 + 0.5) * self.delta[k],
        }
    }

    /// The point of indices `(i, j, l)`.
    #[inline]
    pub fn point(&self, i: usize, j: usize, l: usize) -> Vec3 {
        [self.coord(0, i), self.coord(1, j), self.coord(2, l)]
    }

    /// Number of points.
    pub fn n_points(&self) -> u128 {
        (self.pixels as u128).pow(3)
    }

    /// Area of one pixel of an axis-aligned cut perpendicular to `axis` (δ_a δ_b), or of the
    /// planar lattice of an oblique cut (the smallest δ squared).
    pub fn pixel_area(&self, axis: Option<usize>) -> f64 {
        match axis {
            Some(a) => {
                let (b, c) = ((a + 1) % 3, (a + 2) % 3);
                self.delta[b] * self.delta[c]
            }
            None => self.min_delta().powi(2),
        }
    }

    /// Volume of one voxel.
    pub fn voxel_volume(&self) -> f64 {
        self.delta[0] * self.delta[1] * self.delta[2]
    }

    /// The smallest spacing.
    pub fn min_delta(&self) -> f64 {
        self.delta[0].min(self.delta[1]).min(self.delta[2])
    }

    /// Index of the lattice point nearest to coordinate `x` on axis `k` (clamped).
    pub fn nearest_index(&self, k: usize, x: f64) -> usize {
        let t = match self.grid {
            PixelGrid::Nodes => (x - self.bounds.lo[k]) / self.delta[k],
            PixelGrid::Centres => (x - self.bounds.lo[k]) / self.delta[k] - 0.5,
        };
        (t.round().max(0.0) as usize).min(self.pixels - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nodes_reach_both_ends_and_centres_tile() {
        let b = Aabb::new([0.0; 3], [1.0, 2.0, 3.0]);
        let l = LatticeSpec::new(b, 11, PixelGrid::Nodes).unwrap();
        assert_eq!(l.coord(0, 0), 0.0);
        assert_eq!(l.coord(2, 10), 3.0);
        assert!((l.delta[1] - 0.2).abs() < 1e-15);
        let c = LatticeSpec::new(b, 10, PixelGrid::Centres).unwrap();
        assert!((c.coord(0, 0) - 0.05).abs() < 1e-15);
        assert!((c.voxel_volume() * 1000.0 - 6.0).abs() < 1e-12);
        assert!(LatticeSpec::new(b, 1, PixelGrid::Nodes).is_err());
        assert_eq!(l.nearest_index(0, 0.26), 3);
    }
}
