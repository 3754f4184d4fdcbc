//! Face pixels as galaxies, and how far they sit from the exact faces.
//!
//! The paper extracts its galaxies from the pixels of the faces (a random subset of them, in a
//! slice or in the whole box). Each face pixel lies in the cell of its label; its distance to
//! the nearest exact face ([`FaceDistance`]) is the displacement the lattice gives that galaxy.
//! With the 6-neighbourhood it is at most δ (the differing neighbour is at distance δ on the
//! other side of a face), with the 26-neighbourhood at most √3·δ.

use super::compare::ErrorStats;
use super::cut::{scan_slice, FacePixel};
use super::exact::FaceDistance;
use super::grid::LatticeSpec;
use super::label::Labeller;
use super::volume::{IndexBox, Neighbourhood, VolumeScan};
use crate::cells::Tessellation;
use crate::error::{Error, Result};
use crate::sections::slice::Slice;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Instant;

/// Bins of the displacement histogram per δ.
const BINS_PER_DELTA: usize = 100;
/// Range of the histogram (δ).
const HIST_MAX: usize = 2;

/// Distribution of the face pixels' distances to the exact faces, in units of δ.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Displacement {
    /// Face pixels measured.
    pub n: u64,
    /// Mean distance.
    pub mean: f64,
    /// RMS distance.
    pub rms: f64,
    /// Largest distance.
    pub max: f64,
    /// Median (from a histogram of 0.01 δ bins).
    pub median: f64,
    /// 90th percentile.
    pub p90: f64,
    /// Fraction farther than δ/2.
    pub frac_above_half: f64,
    /// The bound the neighbourhood implies (1 or √3).
    pub bound: f64,
    /// Counts per 0.01 δ bin up to 2 δ (last bin: beyond).
    #[serde(skip)]
    pub histogram: Vec<u64>,
    #[serde(skip)]
    sum: f64,
    #[serde(skip)]
    sum2: f64,
}

impl Displacement {
    fn new(bound: f64) -> Displacement {
        Displacement {
            bound,
            histogram: vec![0; BINS_PER_DELTA * HIST_MAX + 1],
            ..Default::default()
        }
    }

    fn add(&mut self, d: f64) {
        self.n += 1;
        self.sum += d;
        self.sum2 += d * d;
        self.max = self.max.max(d);
        let b = ((d * BINS_PER_DELTA as f64) as usize).min(self.histogram.len() - 1);
        self.histogram[b] += 1;
    }

    fn finish(&mut self) {
        if self.n == 0 {
            return;
        }
        let n = self.n as f64;
        self.mean = self.sum / n;
        self.rms = (self.sum2 / n).sqrt();
        let q = |f: f64| {
            let target = (f * n).ceil() as u64;
            let mut c = 0;
            for (i, &h) in self.histogram.iter().enumerate() {
                c += h;
                if c >= target {
                    return (i as f64 + 0.5) / BINS_PER_DELTA as f64;
                }
            }
            HIST_MAX as f64
        };
        self.median = q(0.5);
        self.p90 = q(0.9);
        let above: u64 = self.histogram[BINS_PER_DELTA / 2..].iter().sum();
        self.frac_above_half = above as f64 / n;
    }
}

/// What a 3D scan of the lattice measured.
#[derive(Clone, Debug, Serialize)]
pub struct VolumeReport {
    /// Lattice points scanned.
    pub points: u64,
    /// Face pixels.
    pub face_pixels: u64,
    /// Distinct labels seen.
    pub cells: usize,
    /// Voxel volumes against exact volumes (cells not touching the lattice boundary).
    pub volume_errors: Option<ErrorStats>,
    /// Face-pixel displacement from the exact faces.
    pub displacement: Option<Displacement>,
    /// Seconds of the labelling scan (including face flags).
    pub label_seconds: f64,
    /// Seconds of the exact cells and distances.
    pub exact_seconds: f64,
    /// Bytes held by the scan.
    pub memory_bytes: u64,
}

/// Face pixels with the exact distance (None unless exact distances were asked for).
pub type FaceSink<'a> = &'a mut dyn FnMut(&FacePixel, Option<f64>) -> Result<()>;

/// Scans the whole 3D lattice: voxel counts per label, face pixels; with `exact`, the exact
/// volumes of the interior cells and the displacement of every face pixel from the exact faces;
/// each face pixel goes to `sink` if given.
///
/// # Errors
/// An error of the engine or of `sink`.
pub fn scan_volume(
    t: &Tessellation,
    l: &Labeller,
    spec: &LatticeSpec,
    nbh: Neighbourhood,
    exact: bool,
    mut sink: Option<FaceSink<'_>>,
) -> Result<VolumeReport> {
    let range = IndexBox::all(spec);
    let scan = VolumeScan {
        labeller: l,
        spec,
        range,
        neighbourhood: nbh,
    };
    let p = spec.pixels;
    let mut counts = vec![0u64; t.len()];
    let mut edge = vec![false; t.len()];
    let mut faces = 0u64;
    let mut fd = FaceDistance::new(t);
    let mut disp = Displacement::new(nbh.max_face_distance());
    let dmin = spec.min_delta();
    let t0 = Instant::now();
    let mut exact_s = 0.0;
    scan.run(|ly| {
        for i in 0..ly.nx {
            for j in 0..ly.ny {
                let k = i * ly.ny + j;
                let c = ly.labels[k] as usize;
                counts[c] += 1;
                if i == 0 || j == 0 || i + 1 == p || j + 1 == p || ly.z == 0 || ly.z + 1 == p {
                    edge[c] = true;
                }
            }
        }
        let fpx: Vec<FacePixel> = (0..ly.nx * ly.ny)
            .filter(|&k| ly.face[k] != 0)
            .map(|k| {
                let (i, j) = (k / ly.ny, k % ly.ny);
                FacePixel {
                    index: [i, j, ly.z],
                    pos: spec.point(i, j, ly.z),
                    label: ly.labels[k],
                }
            })
            .collect();
        faces += fpx.len() as u64;
        let dist: Vec<Option<f64>> = if exact {
            let te = Instant::now();
            let mut ids: Vec<u32> = fpx.iter().map(|f| f.label).collect();
            ids.sort_unstable();
            ids.dedup();
            fd.ensure(t, &ids)?;
            let fdr = &fd;
            let d: Vec<Option<f64>> = fpx
                .par_iter()
                .map(|f| fdr.distance(f.label, &f.pos))
                .collect();
            exact_s += te.elapsed().as_secs_f64();
            d
        } else {
            vec![None; fpx.len()]
        };
        for (f, d) in fpx.iter().zip(&dist) {
            if let Some(d) = d {
                disp.add(d / dmin);
            }
            if let Some(s) = sink.as_mut() {
                s(f, *d)?;
            }
        }
        Ok(())
    })?;
    let label_seconds = t0.elapsed().as_secs_f64() - exact_s;
    let seen: Vec<(u32, u64, bool)> = counts
        .iter()
        .enumerate()
        .filter(|(_, &c)| c > 0)
        .map(|(i, &c)| (i as u32, c, edge[i]))
        .collect();
    let mut volume_errors = None;
    let mut displacement = None;
    if exact {
        let te = Instant::now();
        volume_errors = Some(super::compare::compare_volumes(t, spec, &seen)?);
        exact_s += te.elapsed().as_secs_f64();
        disp.finish();
        displacement = Some(disp);
    }
    Ok(VolumeReport {
        points: spec.n_points() as u64,
        face_pixels: faces,
        cells: seen.len(),
        volume_errors,
        displacement,
        label_seconds,
        exact_seconds: exact_s,
        memory_bytes: VolumeScan::memory_bytes(&range)
            + t.len() as u64 * 9
            + l.heap_bytes() as u64
            + fd.heap_bytes() as u64,
    })
}

/// What a slice scan measured.
#[derive(Clone, Debug, Serialize)]
pub struct SliceReport {
    /// Lattice points in the slice.
    pub points: u64,
    /// Face pixels in the slice.
    pub face_pixels: u64,
    /// Face pixels kept as galaxies.
    pub galaxies: usize,
    /// Displacement of the face pixels from the exact faces.
    pub displacement: Displacement,
    /// Seconds.
    pub seconds: f64,
}

/// A deterministic hash of (seed, lattice index) for the random choice of galaxies.
fn pick_hash(seed: u64, idx: &[usize; 3]) -> u64 {
    let mut h = seed ^ 0x9E37_79B9_7F4A_7C15;
    for &i in idx {
        h ^= i as u64;
        h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
        h ^= h >> 31;
    }
    h
}

/// The paper's slice: the face pixels in `slice`, their displacement from the exact faces, and
/// `galaxies` of them chosen at random (the `galaxies` smallest hashes of `(rng_seed, index)`:
/// deterministic for any thread count), returned with their exact displacement.
///
/// # Errors
/// A slice outside the lattice box, or an error of the engine.
#[allow(clippy::too_many_arguments)]
pub fn slice_galaxies(
    t: &Tessellation,
    l: &Labeller,
    spec: &LatticeSpec,
    slice: &Slice,
    nbh: Neighbourhood,
    galaxies: usize,
    rng_seed: u64,
) -> Result<(SliceReport, Vec<(FacePixel, f64)>)> {
    let t0 = Instant::now();
    let mut all: Vec<FacePixel> = Vec::new();
    let points = scan_slice(l, spec, slice, nbh, |f| {
        all.push(f);
        Ok(())
    })?;
    let mut ids: Vec<u32> = all.iter().map(|f| f.label).collect();
    ids.sort_unstable();
    ids.dedup();
    let mut fd = FaceDistance::new(t);
    fd.ensure(t, &ids)?;
    let dmin = spec.min_delta();
    let dist: Vec<f64> = all
        .par_iter()
        .map(|f| fd.distance(f.label, &f.pos).unwrap_or(f64::NAN))
        .collect();
    if dist.iter().any(|d| d.is_nan()) {
        return Err(Error::Internal("a face pixel's cell is missing".into()));
    }
    let mut disp = Displacement::new(nbh.max_face_distance());
    for d in &dist {
        disp.add(d / dmin);
    }
    disp.finish();
    let mut pick: BTreeMap<u64, usize> = BTreeMap::new();
    for (k, f) in all.iter().enumerate() {
        let h = pick_hash(rng_seed, &f.index);
        if pick.len() < galaxies {
            pick.insert(h, k);
        } else if let Some((&top, _)) = pick.iter().next_back() {
            if h < top {
                pick.remove(&top);
                pick.insert(h, k);
            }
        }
    }
    let mut chosen: Vec<usize> = pick.into_values().collect();
    chosen.sort_unstable();
    let out: Vec<(FacePixel, f64)> = chosen.iter().map(|&k| (all[k], dist[k])).collect();
    Ok((
        SliceReport {
            points,
            face_pixels: all.len() as u64,
            galaxies: out.len(),
            displacement: disp,
            seconds: t0.elapsed().as_secs_f64(),
        },
        out,
    ))
}
