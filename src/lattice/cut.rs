//! 2D cuts on their own lattices: planes (pixel counting in the plane), spheres (pixel counting
//! on the sphere), and the paper's slices of opening angle α (3D lattice points with
//! `|Z − Z_obs| ≤ √(X² + Y²) tan(α/2)`).
//!
//! Only the cut's own points are labelled (streaming: memory is the cut's pixels, never the
//! `pixels³` array).

use super::grid::LatticeSpec;
use super::label::{Labeller, TileScratch, NO_LABEL};
use super::volume::{IndexBox, Neighbourhood, VolumeScan};
use crate::error::{Error, Result};
use crate::geom::{add, dot, scale, sub, Aabb, Vec3};
use crate::sections::plane::{basis, Plane};
use crate::sections::slice::Slice;
use crate::sections::sphere::Sphere;
use rayon::prelude::*;
use std::collections::HashMap;

/// Side of a square tile of plane pixels labelled together.
const PLANE_TILE: usize = 16;

/// The 2D lattice of a plane: points `origin + (a0 + a)·d1·e1 + (b0 + b)·d2·e2` inside the box.
///
/// For an axis-aligned plane the points are those of the 3D lattice (same coordinates, bit for
/// bit, when the plane passes through a lattice layer); for an oblique plane `(e1, e2)` is
/// [`basis`] of its unit normal, the spacing is the lattice's smallest δ and the origin is the
/// projection of the box centre onto the plane.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PlaneLattice {
    /// The plane.
    pub plane: Plane,
    /// Axis of an axis-aligned plane.
    pub axis: Option<usize>,
    /// Origin (oblique planes).
    pub origin: Vec3,
    /// In-plane unit directions.
    pub e1: Vec3,
    /// Second in-plane direction.
    pub e2: Vec3,
    /// Spacings along `e1`, `e2`.
    pub d: [f64; 2],
    /// First index along `e1`, `e2` (oblique planes: may be negative).
    pub first: [i64; 2],
    /// Number of points along `e1`, `e2`.
    pub n: [usize; 2],
    /// The box (points outside it are not labelled).
    pub bounds: Aabb,
    spec: LatticeSpec,
}

impl PlaneLattice {
    /// The lattice of `plane` over the box of `spec`.
    ///
    /// # Errors
    /// A plane that does not cut the interior of the box.
    pub fn new(plane: &Plane, spec: &LatticeSpec) -> Result<PlaneLattice> {
        let b = spec.bounds;
        if !plane.meets_interior(&b) {
            return Err(Error::param(
                "plane",
                format!(
                    "{:?}·x = {} does not cut the interior of the lattice box",
                    plane.n, plane.d
                ),
            ));
        }
        if let Some(k) = plane.aligned_axis() {
            let (a1, a2) = ((k + 1) % 3, (k + 2) % 3);
            let mut e1 = [0.0; 3];
            e1[a1] = 1.0;
            let mut e2 = [0.0; 3];
            e2[a2] = 1.0;
            let mut origin = b.lo;
            origin[k] = plane.d / plane.n[k];
            return Ok(PlaneLattice {
                plane: *plane,
                axis: Some(k),
                origin,
                e1,
                e2,
                d: [spec.delta[a1], spec.delta[a2]],
                first: [0, 0],
                n: [spec.pixels, spec.pixels],
                bounds: b,
                spec: *spec,
            });
        }
        let u = plane.unit_normal();
        let (e1, e2) = basis(&u);
        let c = b.center();
        let origin = sub(&c, &scale(&u, plane.signed_distance(&c)));
        let dlt = spec.min_delta();
        let poly = plane.box_polygon(&b);
        let (mut umin, mut umax, mut vmin, mut vmax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in &poly {
            let r = sub(p, &origin);
            let (x, y) = (dot(&r, &e1), dot(&r, &e2));
            umin = umin.min(x);
            umax = umax.max(x);
            vmin = vmin.min(y);
            vmax = vmax.max(y);
        }
        let a0 = (umin / dlt).floor() as i64 - 1;
        let a1 = (umax / dlt).ceil() as i64 + 1;
        let b0 = (vmin / dlt).floor() as i64 - 1;
        let b1 = (vmax / dlt).ceil() as i64 + 1;
        Ok(PlaneLattice {
            plane: *plane,
            axis: None,
            origin,
            e1,
            e2,
            d: [dlt, dlt],
            first: [a0, b0],
            n: [(a1 - a0 + 1) as usize, (b1 - b0 + 1) as usize],
            bounds: b,
            spec: *spec,
        })
    }

    /// The point of indices `(a, b)` (0-based in the lattice's rectangle).
    #[inline]
    pub fn point(&self, a: usize, b: usize) -> Vec3 {
        match self.axis {
            Some(k) => {
                let (a1, a2) = ((k + 1) % 3, (k + 2) % 3);
                let mut p = [0.0; 3];
                p[k] = self.origin[k];
                p[a1] = self.spec.coord(a1, a);
                p[a2] = self.spec.coord(a2, b);
                p
            }
            None => {
                let u = (self.first[0] + a as i64) as f64 * self.d[0];
                let v = (self.first[1] + b as i64) as f64 * self.d[1];
                add(&self.origin, &add(&scale(&self.e1, u), &scale(&self.e2, v)))
            }
        }
    }

    /// Area of one pixel.
    pub fn pixel_area(&self) -> f64 {
        self.d[0] * self.d[1]
    }

    /// Number of points of the rectangle (inside and outside the box).
    pub fn len(&self) -> usize {
        self.n[0] * self.n[1]
    }

    /// Whether the rectangle is empty (never for a constructed lattice).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Bytes of the label image.
    pub fn memory_bytes(&self) -> u64 {
        self.len() as u64 * 8
    }

    /// Labels of every point, `a·n[1] + b`; [`NO_LABEL`] outside the box.
    pub fn label(&self, l: &Labeller) -> Vec<u32> {
        let (na, nb) = (self.n[0], self.n[1]);
        let tile = l.tile_points(self.d[0].min(self.d[1]), PLANE_TILE);
        let mut out = vec![NO_LABEL; na * nb];
        out.par_chunks_mut(tile * nb).enumerate().for_each_init(
            TileScratch::default,
            |sc, (ta, chunk)| {
                let a0 = ta * tile;
                let a1 = (a0 + tile).min(na);
                let mut b0 = 0;
                while b0 < nb {
                    let b1 = (b0 + tile).min(nb);
                    let mut lo = [f64::MAX; 3];
                    let mut hi = [f64::MIN; 3];
                    let mut any = false;
                    for (a, b) in [(a0, b0), (a1 - 1, b0), (a0, b1 - 1), (a1 - 1, b1 - 1)] {
                        let p = self.point(a, b);
                        for k in 0..3 {
                            lo[k] = lo[k].min(p[k]);
                            hi[k] = hi[k].max(p[k]);
                        }
                    }
                    // Clip the tile box to the lattice box (points outside are skipped), with
                    // a margin for the rounding of the affine points.
                    let m = 1e-9 * (self.d[0] + self.d[1]);
                    for k in 0..3 {
                        lo[k] = (lo[k] - m).max(self.bounds.lo[k]);
                        hi[k] = (hi[k] + m).min(self.bounds.hi[k]);
                        any |= lo[k] > hi[k];
                    }
                    if !any {
                        l.tile_candidates(&Aabb::new(lo, hi), sc);
                        for a in a0..a1 {
                            for b in b0..b1 {
                                let p = self.point(a, b);
                                if self.bounds.contains(&p) {
                                    chunk[(a - a0) * nb + b] = l.label_with(&p, sc);
                                }
                            }
                        }
                    }
                    b0 = b1;
                }
            },
        );
        out
    }

    /// Face pixels of a label image (a labelled pixel with a differently labelled 4-neighbour).
    pub fn face_pixels(&self, labels: &[u32]) -> Vec<bool> {
        let (na, nb) = (self.n[0], self.n[1]);
        let mut f = vec![false; labels.len()];
        for a in 0..na {
            for b in 0..nb {
                let c = labels[a * nb + b];
                if c == NO_LABEL {
                    continue;
                }
                let diff = |o: u32| o != NO_LABEL && o != c;
                let mut x = false;
                x |= a > 0 && diff(labels[(a - 1) * nb + b]);
                x |= a + 1 < na && diff(labels[(a + 1) * nb + b]);
                x |= b > 0 && diff(labels[a * nb + b - 1]);
                x |= b + 1 < nb && diff(labels[a * nb + b + 1]);
                f[a * nb + b] = x;
            }
        }
        f
    }

    /// The cells of a label image: pixel counts, areas, 4-connected components and whether the
    /// region touches the edge of the cut (a pixel with a 4-neighbour outside the box). Sorted
    /// by cell id.
    pub fn cells(&self, labels: &[u32]) -> Vec<CutCell> {
        region_stats(labels, self.n[0], self.n[1], self.pixel_area())
    }
}

/// One cell of a 2D cut as the lattice sees it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct CutCell {
    /// Seed id (the label).
    pub cell: u32,
    /// Number of pixels.
    pub pixels: u32,
    /// Area: pixels × pixel area.
    pub area: f64,
    /// Number of 4-connected components of its pixels (> 1: the lattice splits the cell).
    pub components: u32,
    /// Whether a pixel of it has a 4-neighbour outside the box (the cell is cut by the box).
    pub boundary: bool,
    /// Its pixels that are not face pixels (no 4-neighbour with another label): the area an
    /// image analysis of the drawn face network would measure.
    pub interior_pixels: u32,
}

/// Union–find root with path halving.
fn root(p: &mut [u32], mut i: u32) -> u32 {
    while p[i as usize] != i {
        let g = p[p[i as usize] as usize];
        p[i as usize] = g;
        i = g;
    }
    i
}

fn region_stats(labels: &[u32], na: usize, nb: usize, pixel_area: f64) -> Vec<CutCell> {
    let mut parent: Vec<u32> = (0..labels.len() as u32).collect();
    let mut map: HashMap<u32, CutCell> = HashMap::new();
    for a in 0..na {
        for b in 0..nb {
            let i = a * nb + b;
            let c = labels[i];
            if c == NO_LABEL {
                continue;
            }
            let e = map.entry(c).or_insert(CutCell {
                cell: c,
                pixels: 0,
                area: 0.0,
                components: 0,
                boundary: false,
                interior_pixels: 0,
            });
            e.pixels += 1;
            let other = |o: Option<usize>| {
                o.map(|j| labels[j] != NO_LABEL && labels[j] != c)
                    .unwrap_or(false)
            };
            if !(other(a.checked_sub(1).map(|x| x * nb + b))
                || other((a + 1 < na).then(|| (a + 1) * nb + b))
                || other(b.checked_sub(1).map(|x| a * nb + x))
                || other((b + 1 < nb).then(|| a * nb + b + 1)))
            {
                e.interior_pixels += 1;
            }
            let out = |o: Option<usize>| o.map(|j| labels[j] == NO_LABEL).unwrap_or(true);
            if out(a.checked_sub(1).map(|x| x * nb + b))
                || out((a + 1 < na).then(|| (a + 1) * nb + b))
                || out(b.checked_sub(1).map(|x| a * nb + x))
                || out((b + 1 < nb).then(|| a * nb + b + 1))
            {
                e.boundary = true;
            }
            for j in [
                a.checked_sub(1).map(|x| x * nb + b),
                b.checked_sub(1).map(|x| a * nb + x),
            ]
            .into_iter()
            .flatten()
            {
                if labels[j] == c {
                    let (r1, r2) = (root(&mut parent, i as u32), root(&mut parent, j as u32));
                    if r1 != r2 {
                        parent[r1.max(r2) as usize] = r1.min(r2);
                    }
                }
            }
        }
    }
    for (i, &c) in labels.iter().enumerate() {
        if c != NO_LABEL && root(&mut parent, i as u32) == i as u32 {
            if let Some(e) = map.get_mut(&c) {
                e.components += 1;
            }
        }
    }
    let mut v: Vec<CutCell> = map
        .into_values()
        .map(|mut c| {
            c.area = c.pixels as f64 * pixel_area;
            c
        })
        .collect();
    v.sort_by_key(|c| c.cell);
    v
}

/// The 2D lattice of a sphere: rings of constant colatitude `θ_i = (i + ½)π/n_r`,
/// `n_r = round(πR/δ)`, ring `i` with `m_i = round(2πR sin θ_i/δ)` points at longitudes
/// `(j + ½)2π/m_i`; each point carries the area of its ring's band divided by `m_i`, so the
/// weights sum to `4πR²` exactly (to rounding) and each is close to `δ²`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SphereLattice {
    /// The sphere.
    pub sphere: Sphere,
    /// Per ring: colatitude, first point, number of points, weight (area) of each point.
    pub rings: Vec<(f64, usize, usize, f64)>,
    /// Total number of points.
    pub n: usize,
}

impl SphereLattice {
    /// The lattice of spacing about `delta` on `sphere`.
    ///
    /// # Errors
    /// A non-positive spacing or more than 2^31 points.
    pub fn new(sphere: &Sphere, delta: f64) -> Result<SphereLattice> {
        if !(delta.is_finite() && delta > 0.0) {
            return Err(Error::param("delta", "must be positive"));
        }
        let r = sphere.r;
        let nr = ((std::f64::consts::PI * r / delta).round() as usize).max(1);
        if (nr as f64).powi(2) > 1e9 {
            return Err(Error::param(
                "sphere",
                "too many lattice points on the sphere",
            ));
        }
        let mut rings = Vec::with_capacity(nr);
        let mut n = 0;
        for i in 0..nr {
            let t0 = std::f64::consts::PI * i as f64 / nr as f64;
            let t1 = std::f64::consts::PI * (i + 1) as f64 / nr as f64;
            let t = 0.5 * (t0 + t1);
            let m = ((std::f64::consts::TAU * r * t.sin() / delta).round() as usize).max(1);
            let band = std::f64::consts::TAU * r * r * (t0.cos() - t1.cos());
            rings.push((t, n, m, band / m as f64));
            n += m;
        }
        Ok(SphereLattice {
            sphere: *sphere,
            rings,
            n,
        })
    }

    /// Point `j` of ring `i`.
    pub fn point(&self, i: usize, j: usize) -> Vec3 {
        let (t, _, m, _) = self.rings[i];
        let ph = std::f64::consts::TAU * (j as f64 + 0.5) / m as f64;
        let r = self.sphere.r;
        let c = self.sphere.c;
        [
            c[0] + r * t.sin() * ph.cos(),
            c[1] + r * t.sin() * ph.sin(),
            c[2] + r * t.cos(),
        ]
    }

    /// Labels of all points, ring by ring.
    pub fn label(&self, l: &Labeller) -> Vec<u32> {
        let mut out = vec![NO_LABEL; self.n];
        let tile = l.tile_points(
            std::f64::consts::TAU * self.sphere.r
                / self.rings.iter().map(|r| r.2).max().unwrap_or(1) as f64,
            PLANE_TILE * PLANE_TILE / 8,
        );
        let chunks: Vec<(usize, usize, usize)> = self
            .rings
            .iter()
            .enumerate()
            .flat_map(|(i, &(_, s, m, _))| {
                (0..m)
                    .step_by(tile)
                    .map(move |j| (i, s + j, (m - j).min(tile)))
            })
            .collect();
        let res: Vec<(usize, Vec<u32>)> = chunks
            .par_iter()
            .map_init(TileScratch::default, |sc, &(i, start, len)| {
                let j0 = start - self.rings[i].1;
                let pts: Vec<Vec3> = (j0..j0 + len).map(|j| self.point(i, j)).collect();
                let mut lo = [f64::MAX; 3];
                let mut hi = [f64::MIN; 3];
                for p in &pts {
                    for k in 0..3 {
                        lo[k] = lo[k].min(p[k]);
                        hi[k] = hi[k].max(p[k]);
                    }
                }
                l.tile_candidates(&Aabb::new(lo, hi), sc);
                (start, pts.iter().map(|p| l.label_with(p, sc)).collect())
            })
            .collect();
        for (s, v) in res {
            out[s..s + v.len()].copy_from_slice(&v);
        }
        out
    }

    /// Solid angle of each label (Σ weights / R²), sorted by cell id.
    pub fn solid_angles(&self, labels: &[u32]) -> Vec<(u32, f64)> {
        let mut m: HashMap<u32, f64> = HashMap::new();
        for &(_, s, n, w) in &self.rings {
            for &c in &labels[s..s + n] {
                *m.entry(c).or_insert(0.0) += w;
            }
        }
        let r2 = self.sphere.r * self.sphere.r;
        let mut v: Vec<(u32, f64)> = m.into_iter().map(|(c, a)| (c, a / r2)).collect();
        v.sort_by_key(|x| x.0);
        v
    }
}

/// A face pixel of a slice (or of any 3D region): its lattice indices, position and label.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FacePixel {
    /// Lattice indices.
    pub index: [usize; 3],
    /// Position.
    pub pos: Vec3,
    /// Label (seed id of the cell it is in).
    pub label: u32,
}

/// The lattice points of the paper's slice: the 3D lattice points inside `slice` (RA range,
/// `|Dec| ≤ α/2` i.e. `|Z − Z_obs| ≤ √(X² + Y²) tan(α/2)`, distance range), scanned over the
/// slice's bounding box only; `sink` gets every face pixel in the slice, and the function
/// returns the number of slice points.
///
/// # Errors
/// A slice that misses the lattice box, or an error of `sink`.
pub fn scan_slice<S>(
    l: &Labeller,
    spec: &LatticeSpec,
    slice: &Slice,
    nbh: Neighbourhood,
    mut sink: S,
) -> Result<u64>
where
    S: FnMut(FacePixel) -> Result<()>,
{
    let rng = slice_index_box(spec, slice)?;
    let scan = VolumeScan {
        labeller: l,
        spec,
        range: rng,
        neighbourhood: nbh,
    };
    let mut n = 0u64;
    scan.run(|layer| {
        for i in 0..layer.nx {
            for j in 0..layer.ny {
                let idx = [rng.lo[0] + i, rng.lo[1] + j, layer.z];
                let p = spec.point(idx[0], idx[1], idx[2]);
                if !slice.contains(&p) {
                    continue;
                }
                n += 1;
                let k = i * layer.ny + j;
                if layer.face[k] != 0 {
                    sink(FacePixel {
                        index: idx,
                        pos: p,
                        label: layer.labels[k],
                    })?;
                }
            }
        }
        Ok(())
    })?;
    Ok(n)
}

/// The lattice indices bounding a slice, one point of margin on each side (for the
/// neighbours of the face test), clipped to the lattice.
///
/// # Errors
/// A slice outside the lattice box.
pub fn slice_index_box(spec: &LatticeSpec, s: &Slice) -> Result<IndexBox> {
    let o = s.observer;
    let mut lo = o;
    let mut hi = o;
    let steps = 720;
    let dec = s.dec_min.abs().max(s.dec_max.abs());
    for k in 0..=steps {
        let ph = s.ra_min + (s.ra_max - s.ra_min) * k as f64 / steps as f64;
        for r in [s.r_min, s.r_max] {
            let p = [o[0] + r * ph.cos(), o[1] + r * ph.sin(), o[2]];
            for a in 0..2 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
    }
    // The polyline misses the arc's bulge by at most r(1 − cos(Δφ/2)): add it and one δ.
    let bulge = s.r_max * (1.0 - (0.5 * (s.ra_max - s.ra_min) / steps as f64).cos());
    let zext = s.r_max * dec.sin();
    lo[2] = o[2] - zext;
    hi[2] = o[2] + zext;
    let mut b = IndexBox {
        lo: [0; 3],
        hi: [0; 3],
    };
    for k in 0..3 {
        let m = bulge + 2.0 * spec.delta[k];
        let (a, c) = (lo[k] - m, hi[k] + m);
        if c < spec.bounds.lo[k] || a > spec.bounds.hi[k] {
            return Err(Error::param(
                "slice",
                "the slice does not meet the lattice box",
            ));
        }
        b.lo[k] = spec.nearest_index(k, a).saturating_sub(1);
        b.hi[k] = (spec.nearest_index(k, c) + 2).min(spec.pixels);
    }
    Ok(b)
}
