//! The 3D lattice, streamed layer by layer: labels, face pixels, voxel counts.
//!
//! The paper stores the whole `pixels³` label array (0.9 GB as `u32` for 600³). Here layers of
//! constant z are labelled in groups of [`GROUP`] layers (tiles of `TILE × TILE × GROUP` points in
//! parallel) and handed to a consumer one layer at a time together with its face flags; memory
//! is two groups and one layer: `(2·GROUP + 1)·pixels²·4` bytes plus the seed grid.

use super::grid::LatticeSpec;
use super::label::{Labeller, TileScratch, NO_LABEL};
use crate::error::{Error, Result};
use crate::geom::Aabb;
use rayon::prelude::*;

/// Layers per group (the z size of a tile).
pub const GROUP: usize = 8;
/// x and y size of a tile (points).
pub const TILE: usize = 8;

/// Which lattice neighbours decide whether a point is a face pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Neighbourhood {
    /// The 6 face-adjacent points (±x, ±y, ±z). A face pixel then lies within δ of the face it
    /// marks (its differing neighbour is on the other side, at distance δ), and the faces are
    /// marked one pixel deep on each side.
    Six,
    /// All 26 surrounding points: thicker faces (within √3·δ of the face), about 2× more face
    /// pixels.
    TwentySix,
}

impl std::str::FromStr for Neighbourhood {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "6" | "six" => Ok(Neighbourhood::Six),
            "26" | "twenty-six" => Ok(Neighbourhood::TwentySix),
            _ => Err(format!("unknown neighbourhood '{s}' (expected 6 or 26)")),
        }
    }
}

impl Neighbourhood {
    /// 6 or 26.
    pub fn count(self) -> usize {
        match self {
            Neighbourhood::Six => 6,
            Neighbourhood::TwentySix => 26,
        }
    }

    /// The largest distance, in units of the spacing, from a face pixel to the face it marks.
    pub fn max_face_distance(self) -> f64 {
        match self {
            Neighbourhood::Six => 1.0,
            Neighbourhood::TwentySix => 3f64.sqrt(),
        }
    }
}

/// A box of lattice indices, half-open `[lo, hi)` per axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct IndexBox {
    /// First index per axis.
    pub lo: [usize; 3],
    /// One past the last index per axis.
    pub hi: [usize; 3],
}

impl IndexBox {
    /// The whole lattice.
    pub fn all(spec: &LatticeSpec) -> IndexBox {
        IndexBox {
            lo: [0; 3],
            hi: [spec.pixels; 3],
        }
    }

    /// Extent per axis.
    pub fn size(&self) -> [usize; 3] {
        std::array::from_fn(|k| self.hi[k] - self.lo[k])
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        let s = self.size();
        s[0] * s[1] * s[2]
    }

    /// Whether the box holds no point.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One labelled group of layers, laid out `(i, j, z)` with z fastest.
struct Group {
    z0: usize,
    nz: usize,
    labels: Vec<u32>,
}

/// One layer of the scan, as handed to the consumer.
#[derive(Debug)]
pub struct Layer<'a> {
    /// Its z index (absolute lattice index).
    pub z: usize,
    /// Labels, `(i − lo_x)·ny + (j − lo_y)`.
    pub labels: &'a [u32],
    /// Face flags, same layout (1 for a face pixel).
    pub face: &'a [u8],
    /// Extent in x and y.
    pub nx: usize,
    /// Extent in y.
    pub ny: usize,
}

/// The streaming scan of a 3D box of lattice points.
#[derive(Debug, Clone, Copy)]
pub struct VolumeScan<'a> {
    /// The labeller.
    pub labeller: &'a Labeller,
    /// The lattice.
    pub spec: &'a LatticeSpec,
    /// The points scanned.
    pub range: IndexBox,
    /// Face definition.
    pub neighbourhood: Neighbourhood,
}

impl<'a> VolumeScan<'a> {
    /// Bytes this scan holds at once (two groups, one layer of labels and one of face flags).
    pub fn memory_bytes(range: &IndexBox) -> u64 {
        let s = range.size();
        let layer = (s[0] * s[1]) as u64;
        layer * (2 * GROUP as u64 + 1) * 4 + layer * 5
    }

    fn label_group(&self, z0: usize, nz: usize) -> Group {
        let r = &self.range;
        let (nx, ny) = (r.hi[0] - r.lo[0], r.hi[1] - r.lo[1]);
        let mut labels = vec![NO_LABEL; nx * ny * nz];
        let tile = self.labeller.tile_points(self.spec.min_delta(), TILE);
        let chunk = tile * ny * nz;
        labels
            .par_chunks_mut(chunk.max(1))
            .enumerate()
            .for_each_init(TileScratch::default, |sc, (tx, out)| {
                let i0 = r.lo[0] + tx * tile;
                let i1 = (i0 + tile).min(r.hi[0]);
                let mut j0 = r.lo[1];
                while j0 < r.hi[1] {
                    let j1 = (j0 + tile).min(r.hi[1]);
                    let mut d0 = 0;
                    while d0 < nz {
                        let d1 = (d0 + tile).min(nz);
                        let lo = self.spec.point(i0, j0, z0 + d0);
                        let hi = self.spec.point(i1 - 1, j1 - 1, z0 + d1 - 1);
                        self.labeller.tile_candidates(&Aabb::new(lo, hi), sc);
                        for i in i0..i1 {
                            let x = self.spec.coord(0, i);
                            for j in j0..j1 {
                                let y = self.spec.coord(1, j);
                                let base = ((i - i0) * ny + (j - r.lo[1])) * nz;
                                for dz in d0..d1 {
                                    let p = [x, y, self.spec.coord(2, z0 + dz)];
                                    out[base + dz] = self.labeller.label_with(&p, sc);
                                }
                            }
                        }
                        d0 = d1;
                    }
                    j0 = j1;
                }
            });
        Group { z0, nz, labels }
    }

    /// Labels the whole range and hands each layer, in increasing z, to `sink`.
    ///
    /// # Errors
    /// The first error of `sink`.
    pub fn run<S>(&self, mut sink: S) -> Result<()>
    where
        S: FnMut(&Layer<'_>) -> Result<()>,
    {
        let r = self.range;
        if r.is_empty() {
            return Err(Error::param("lattice", "empty range of lattice points"));
        }
        let (nx, ny) = (r.hi[0] - r.lo[0], r.hi[1] - r.lo[1]);
        let at =
            |g: &Group, i: usize, j: usize, z: usize| g.labels[(i * ny + j) * g.nz + (z - g.z0)];
        let mut groups: Vec<Group> = Vec::with_capacity(3);
        let mut z_next = r.lo[2];
        let mut face = vec![0u8; nx * ny];
        let mut lab = vec![0u32; nx * ny];
        for z in r.lo[2]..r.hi[2] {
            // Make sure layers z and z + 1 are labelled; drop groups below z − 1.
            while z_next < r.hi[2] && z_next <= z + 1 {
                let nz = GROUP.min(r.hi[2] - z_next);
                groups.push(self.label_group(z_next, nz));
                z_next += nz;
            }
            groups.retain(|g| g.z0 + g.nz + 1 > z);
            let find = |zz: usize| groups.iter().find(|g| zz >= g.z0 && zz < g.z0 + g.nz);
            let cur = find(z).ok_or_else(|| Error::Internal("lattice layer missing".into()))?;
            let prev = if z > r.lo[2] { find(z - 1) } else { None };
            let next = if z + 1 < r.hi[2] { find(z + 1) } else { None };
            let nbh = self.neighbourhood;
            lab.par_chunks_mut(ny)
                .zip(face.par_chunks_mut(ny))
                .enumerate()
                .for_each(|(i, (lrow, frow))| {
                    for j in 0..ny {
                        let c = at(cur, i, j, z);
                        lrow[j] = c;
                        let mut f = false;
                        match nbh {
                            Neighbourhood::Six => {
                                f |= i > 0 && at(cur, i - 1, j, z) != c;
                                f |= i + 1 < nx && at(cur, i + 1, j, z) != c;
                                f |= j > 0 && at(cur, i, j - 1, z) != c;
                                f |= j + 1 < ny && at(cur, i, j + 1, z) != c;
                                if let Some(p) = prev {
                                    f |= at(p, i, j, z - 1) != c;
                                }
                                if let Some(n) = next {
                                    f |= at(n, i, j, z + 1) != c;
                                }
                            }
                            Neighbourhood::TwentySix => {
                                'o: for (dz, g) in [(-1i64, prev), (0, Some(cur)), (1, next)] {
                                    let Some(g) = g else { continue };
                                    let zz = (z as i64 + dz) as usize;
                                    for di in -1i64..=1 {
                                        let ii = i as i64 + di;
                                        if ii < 0 || ii >= nx as i64 {
                                            continue;
                                        }
                                        for dj in -1i64..=1 {
                                            let jj = j as i64 + dj;
                                            if jj < 0
                                                || jj >= ny as i64
                                                || (di, dj, dz) == (0, 0, 0)
                                            {
                                                continue;
                                            }
                                            if at(g, ii as usize, jj as usize, zz) != c {
                                                f = true;
                                                break 'o;
                                            }
                                        }
                                    }
                                }
                            }
                        }
                        frow[j] = f as u8;
                    }
                });
            sink(&Layer {
                z,
                labels: &lab,
                face: &face,
                nx,
                ny,
            })?;
        }
        Ok(())
    }
}
