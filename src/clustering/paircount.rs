//! Exact pair counts DD, DR, RR on a grid of columns (the Corrfunc approach, refined).
//!
//! # Algorithm
//! The points (of both catalogues, in a common frame) are put in a grid of columns in x–y whose
//! width is about `rmax / refine`; inside a column, points are grouped by jackknife region and
//! each group (a *run*) is sorted by z and stored as structure-of-arrays `f64`. A work item is
//! one primary run; for every run within reach (periodic images by column shifts), the runs'
//! bounding boxes are compared first, then, for every primary point, the z-window that can hold
//! partners closer than `rmax` is computed from the point's own x–y distance to the secondary
//! run's bounding box, found by binary search, and handed to the vectorised kernel
//! ([`super::kernel`]), which decides every pair by comparing `r²` with the squared edges. All
//! the pruning bounds carry a slack far above rounding, so they only ever include extra
//! candidates; the kernel's exact test decides, and the counts equal a brute-force count over
//! every pair. With `refine = 3` about 1.55 candidates are examined per pair found (Corrfunc's
//! default cells, `rmax/2` in x–y, examine about 1.9).
//!
//! Auto-correlations count each unordered pair once and double it (as Corrfunc does); with
//! `rmin = 0` the N self-pairs are added to the first bin (Corrfunc's convention, which makes
//! an auto-count equal to the cross-count of a catalogue with itself). Work items run in
//! parallel (rayon) and their sums are reduced in item order, so counts, Σ r and Σ w are the
//! same bits for any thread count.

use super::bins::Bins;
use super::kernel::{bin_run, Acc, BinSums};
use super::points::{Boundary, Points};
use crate::error::{Error, Result};
use rayon::prelude::*;

/// Options of a pair count.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CountParams {
    /// Accumulate Σ r per bin (the `ravg` column); costs a square root per candidate.
    pub ravg: bool,
    /// Column width is `rmax / refine` (≥ 1; 3 is a good default, see the module docs).
    pub refine: usize,
    /// Number of jackknife regions (labels in [`Points::region`]); 1 = no jackknife.
    pub nregions: usize,
}

impl Default for CountParams {
    fn default() -> Self {
        CountParams {
            ravg: true,
            refine: super::PAIRCOUNT_REFINE,
            nregions: 1,
        }
    }
}

/// Pair counts in bins, with the sums behind Corrfunc's `ravg` and `weightavg` columns.
///
/// `npairs` counts **ordered** pairs, as Corrfunc does: an auto-correlation counts every pair
/// twice (plus the self-pairs when `rmin = 0`); a cross-correlation counts each (i ∈ 1, j ∈ 2)
/// once.
#[derive(Clone, Debug, PartialEq)]
pub struct PairCounts {
    /// The bins.
    pub bins: Bins,
    /// Ordered pair counts per bin.
    pub npairs: Vec<u64>,
    /// Σ r per bin over the ordered pairs (zeros unless `ravg` was requested).
    pub rsum: Vec<f64>,
    /// Σ w_i w_j per bin over the ordered pairs (equal to `npairs` without weights).
    pub wsum: Vec<f64>,
    /// Whether the counts were weighted.
    pub weighted: bool,
    /// Whether Σ r was accumulated.
    pub has_ravg: bool,
    /// Auto (one catalogue) or cross (two).
    pub autocorr: bool,
    /// Per jackknife region pair `(a, b)`, the weighted ordered counts per bin
    /// (`nregions² × nbins`, index `(a·K + b)·nbins + bin`; `a` labels the first catalogue's
    /// point). Empty when `nregions = 1`.
    pub regions: Vec<f64>,
    /// Number of jackknife regions.
    pub nregions: usize,
}

impl PairCounts {
    /// Mean separation of the pairs of bin `b` (Corrfunc's `ravg`; 0 for an empty bin or when
    /// not requested).
    pub fn ravg(&self, b: usize) -> f64 {
        if self.npairs[b] == 0 || !self.has_ravg {
            0.0
        } else {
            self.rsum[b] / self.npairs[b] as f64
        }
    }

    /// Mean pair weight of bin `b` (Corrfunc's `weightavg`; 0 for an empty bin or without
    /// weights, as Corrfunc reports it).
    pub fn weightavg(&self, b: usize) -> f64 {
        if self.npairs[b] == 0 || !self.weighted {
            0.0
        } else {
            self.wsum[b] / self.npairs[b] as f64
        }
    }

    /// The weighted count of bin `b`: Σ w_i w_j (= npairs without weights).
    pub fn weighted_count(&self, b: usize) -> f64 {
        if self.weighted {
            self.wsum[b]
        } else {
            self.npairs[b] as f64
        }
    }

    /// The weighted counts of bin `b` with jackknife region `k` removed (pairs with either
    /// point in `k` dropped).
    ///
    /// # Panics
    /// If the counts were made without regions or `k ≥ nregions`.
    pub fn weighted_count_without(&self, b: usize, k: usize) -> f64 {
        let kk = self.nregions;
        let nb = self.bins.nbins();
        assert!(kk > 1 && k < kk, "no jackknife region {k}");
        let at = |a: usize, c: usize| self.regions[(a * kk + c) * nb + b];
        let row: f64 = (0..kk).map(|c| at(k, c)).sum();
        let col: f64 = (0..kk).map(|a| at(a, k)).sum();
        self.weighted_count(b) - row - col + at(k, k)
    }
}

/// Counts the pairs of one catalogue (auto-correlation, e.g. DD or RR).
///
/// # Errors
/// [`Error::InvalidParameter`] for an empty catalogue, `rmax > L/2` in a periodic box, a point
/// outside the periodic box, region labels missing or out of range; [`Error::DegenerateDomain`]
/// for a bad box.
///
/// # Examples
/// ```
/// use vorocosm::clustering::{count_pairs_auto, Bins, Boundary, CountParams, Points};
/// let p = Points::from_xyz(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0]]).unwrap();
/// let bins = Bins::from_edges(vec![0.5, 1.5, 3.0]).unwrap();
/// let c = count_pairs_auto(&p, &bins, &Boundary::Open, &CountParams::default()).unwrap();
/// assert_eq!(c.npairs, vec![2, 4]); // ordered pairs: (0,1) at 1; (0,2) at 2 and (1,2) at √5
/// assert!((c.ravg(0) - 1.0).abs() < 1e-15);
/// ```
pub fn count_pairs_auto(
    points: &Points,
    bins: &Bins,
    boundary: &Boundary,
    params: &CountParams,
) -> Result<PairCounts> {
    count_pairs_impl(points, None, bins, boundary, params)
}

/// Counts the pairs (i in `points1`, j in `points2`), e.g. DR.
///
/// # Errors
/// As [`count_pairs_auto`], for either catalogue.
pub fn count_pairs_cross(
    points1: &Points,
    points2: &Points,
    bins: &Bins,
    boundary: &Boundary,
    params: &CountParams,
) -> Result<PairCounts> {
    count_pairs_impl(points1, Some(points2), bins, boundary, params)
}

fn check_inputs(
    sets: &[&Points],
    bins: &Bins,
    boundary: &Boundary,
    params: &CountParams,
) -> Result<()> {
    for (k, p) in sets.iter().enumerate() {
        if p.is_empty() {
            return Err(Error::param(
                "catalog",
                format!("catalogue {} is empty", k + 1),
            ));
        }
        if params.nregions > 1 {
            match &p.region {
                None => {
                    return Err(Error::param(
                        "jackknife",
                        format!("catalogue {} has no region labels", k + 1),
                    ))
                }
                Some(r) => {
                    if r.len() != p.len() {
                        return Err(Error::param(
                            "jackknife",
                            "one region label per point needed",
                        ));
                    }
                    if let Some(&bad) = r.iter().find(|&&v| v as usize >= params.nregions) {
                        return Err(Error::param(
                            "jackknife",
                            format!("region label {bad} ≥ number of regions {}", params.nregions),
                        ));
                    }
                }
            }
        }
    }
    if params.refine == 0 || params.nregions == 0 {
        return Err(Error::param("refine/nregions", "must be at least 1"));
    }
    boundary.validate(bins.rmax(), sets)
}

/// One run: the points of one column and one region, sorted by z.
#[derive(Clone, Copy, Debug)]
struct Run {
    col: u32,
    region: u32,
    start: usize,
    end: usize,
    /// x–y–z bounding box of the run's points: xlo, xhi, ylo, yhi, zlo, zhi.
    bb: [f64; 6],
}

/// Points of one catalogue sorted into the columns of a shared frame.
struct Grid {
    runs: Vec<Run>,
    /// CSR: the runs of column c are `col_runs[c]..col_runs[c + 1]`.
    col_runs: Vec<usize>,
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    w: Vec<f64>,
}

/// The column geometry shared by the catalogues of one count.
#[derive(Clone, Copy, Debug)]
struct Frame {
    origin: [f64; 2],
    width: [f64; 2],
    n: [usize; 2],
    /// Reach in columns along x and y.
    reach: [i64; 2],
    periods: Option<[f64; 3]>,
    /// Absolute slack of every pruning bound (length unit).
    slack: f64,
}

impl Frame {
    fn new(sets: &[&Points], rmax: f64, boundary: &Boundary, refine: usize) -> Frame {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in sets {
            if let Some((l, h)) = p.bounds() {
                for k in 0..3 {
                    lo[k] = lo[k].min(l[k]);
                    hi[k] = hi[k].max(h[k]);
                }
            }
        }
        let (origin, extent, periods) = match boundary {
            Boundary::Open => ([lo[0], lo[1]], [hi[0] - lo[0], hi[1] - lo[1]], None),
            Boundary::Periodic { lo: blo, hi: bhi } => (
                [blo[0], blo[1]],
                [bhi[0] - blo[0], bhi[1] - blo[1]],
                boundary.periods(),
            ),
        };
        let total: usize = sets.iter().map(|p| p.len()).sum();
        let scale = lo
            .iter()
            .chain(hi.iter())
            .fold(0.0f64, |m, v| m.max(v.abs()))
            .max(rmax)
            .max(periods.map_or(0.0, |p| p[0].max(p[1]).max(p[2])));
        let slack = 1e-9 * scale;
        let h = rmax / refine as f64;
        let mut n = [1usize; 2];
        for k in 0..2 {
            if extent[k] > 0.0 && h > 0.0 {
                n[k] = ((extent[k] / h).floor() as usize)
                    .clamp(1, super::PAIRCOUNT_MAX_COLUMNS_PER_AXIS);
            }
        }
        // No more columns than points (empty columns cost a visit each).
        while n[0] * n[1] > total.max(1) && (n[0] > 1 || n[1] > 1) {
            for v in &mut n {
                *v = (*v).div_ceil(2).max(1);
            }
        }
        let width = [
            if extent[0] > 0.0 {
                extent[0] / n[0] as f64
            } else {
                1.0
            },
            if extent[1] > 0.0 {
                extent[1] / n[1] as f64
            } else {
                1.0
            },
        ];
        let reach = [
            ((rmax / width[0]).ceil() as i64 + 1).min(n[0] as i64 + 1),
            ((rmax / width[1]).ceil() as i64 + 1).min(n[1] as i64 + 1),
        ];
        Frame {
            origin,
            width,
            n,
            reach,
            periods,
            slack,
        }
    }

    fn column(&self, x: f64, y: f64) -> usize {
        let cx =
            (((x - self.origin[0]) / self.width[0]).floor().max(0.0) as usize).min(self.n[0] - 1);
        let cy =
            (((y - self.origin[1]) / self.width[1]).floor().max(0.0) as usize).min(self.n[1] - 1);
        cx * self.n[1] + cy
    }
}

/// Maps an f64 to a u64 with the same total order (for sorting keys).
fn order_key(v: f64) -> u64 {
    let b = v.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | (1 << 63)
    }
}

impl Grid {
    fn new(p: &Points, frame: &Frame, nregions: usize) -> Grid {
        let ncol = frame.n[0] * frame.n[1];
        let region = |i: usize| -> u32 {
            if nregions > 1 {
                p.region.as_ref().map_or(0, |r| r[i])
            } else {
                0
            }
        };
        let mut keys: Vec<(u64, u64, u32)> = (0..p.len())
            .into_par_iter()
            .map(|i| {
                let c = frame.column(p.x[i], p.y[i]) as u64;
                (
                    c * nregions as u64 + region(i) as u64,
                    order_key(p.z[i]),
                    i as u32,
                )
            })
            .collect();
        keys.par_sort_unstable();
        let idx: Vec<usize> = keys.iter().map(|k| k.2 as usize).collect();
        let x: Vec<f64> = idx.iter().map(|&i| p.x[i]).collect();
        let y: Vec<f64> = idx.iter().map(|&i| p.y[i]).collect();
        let z: Vec<f64> = idx.iter().map(|&i| p.z[i]).collect();
        let w: Vec<f64> = match &p.w {
            Some(w) => idx.iter().map(|&i| w[i]).collect(),
            None => Vec::new(),
        };
        let mut runs: Vec<Run> = Vec::new();
        let mut col_runs = vec![0usize; ncol + 1];
        let mut s = 0;
        while s < keys.len() {
            let key = keys[s].0;
            let mut e = s;
            let mut bb = [
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ];
            while e < keys.len() && keys[e].0 == key {
                bb[0] = bb[0].min(x[e]);
                bb[1] = bb[1].max(x[e]);
                bb[2] = bb[2].min(y[e]);
                bb[3] = bb[3].max(y[e]);
                bb[4] = bb[4].min(z[e]);
                bb[5] = bb[5].max(z[e]);
                e += 1;
            }
            let col = (key / nregions as u64) as u32;
            runs.push(Run {
                col,
                region: (key % nregions as u64) as u32,
                start: s,
                end: e,
                bb,
            });
            col_runs[col as usize + 1] += 1;
            s = e;
        }
        for c in 0..ncol {
            col_runs[c + 1] += col_runs[c];
        }
        Grid {
            runs,
            col_runs,
            x,
            y,
            z,
            w,
        }
    }
}

/// A secondary run seen through one periodic image.
#[derive(Clone, Copy)]
struct Image {
    run: usize,
    shift: [f64; 3],
    /// For an auto-count within one run: only j > i (unshifted) — handled by the caller.
    same_run_unshifted: bool,
}

/// The (run, shift) images of secondary runs within reach of primary run `a`.
fn images_of(a: &Run, ai: usize, sec: &Grid, frame: &Frame, rmax: f64, auto: bool) -> Vec<Image> {
    let mut out = Vec::new();
    let (nx, ny) = (frame.n[0] as i64, frame.n[1] as i64);
    let (cx, cy) = (a.col as i64 / ny, a.col as i64 % ny);
    let lim = rmax + frame.slack;
    let zs: Vec<f64> = match frame.periods {
        Some(p) => vec![-p[2], 0.0, p[2]],
        None => vec![0.0],
    };
    for ox in -frame.reach[0]..=frame.reach[0] {
        let (qx, bx) = ((cx + ox).div_euclid(nx), (cx + ox).rem_euclid(nx));
        let sx = match frame.periods {
            Some(p) => {
                if qx.abs() > 1 {
                    continue;
                }
                -(qx as f64) * p[0]
            }
            None => {
                if qx != 0 {
                    continue;
                }
                0.0
            }
        };
        for oy in -frame.reach[1]..=frame.reach[1] {
            let (qy, by) = ((cy + oy).div_euclid(ny), (cy + oy).rem_euclid(ny));
            let sy = match frame.periods {
                Some(p) => {
                    if qy.abs() > 1 {
                        continue;
                    }
                    -(qy as f64) * p[1]
                }
                None => {
                    if qy != 0 {
                        continue;
                    }
                    0.0
                }
            };
            let col = (bx * ny + by) as usize;
            for bi in sec.col_runs[col]..sec.col_runs[col + 1] {
                let b = &sec.runs[bi];
                // The components (x_j − x_i) − s lie in [b.lo − a.hi − s, b.hi − a.lo − s].
                let gap = |blo: f64, bhi: f64, alo: f64, ahi: f64, s: f64| -> f64 {
                    ((blo - ahi) - s).max(s - (bhi - alo)).max(0.0)
                };
                let gx = gap(b.bb[0], b.bb[1], a.bb[0], a.bb[1], sx);
                let gy = gap(b.bb[2], b.bb[3], a.bb[2], a.bb[3], sy);
                if gx > lim || gy > lim || gx * gx + gy * gy > lim * lim {
                    continue;
                }
                for &sz in &zs {
                    let gz = gap(b.bb[4], b.bb[5], a.bb[4], a.bb[5], sz);
                    if gx * gx + gy * gy + gz * gz > lim * lim {
                        continue;
                    }
                    let unshifted = sx == 0.0 && sy == 0.0 && sz == 0.0;
                    if auto {
                        // Each unordered pair of images once: runs in order; within one run,
                        // the unshifted image with j > i, and one of each pair of opposite
                        // shifts.
                        if bi < ai {
                            continue;
                        }
                        if bi == ai && !unshifted {
                            let s = [sx, sy, sz];
                            let first = s.iter().find(|v| **v != 0.0).copied().unwrap_or(0.0);
                            if first < 0.0 {
                                continue;
                            }
                        }
                    }
                    out.push(Image {
                        run: bi,
                        shift: [sx, sy, sz],
                        same_run_unshifted: auto && bi == ai && unshifted,
                    });
                }
            }
        }
    }
    out
}

/// Counts the pairs of one primary run against all its images; returns per secondary region
/// the unordered (auto) or ordered (cross) sums.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn work_item<S: pulp::Simd, const RAVG: bool, const W: bool>(
    simd: S,
    ai: usize,
    prim: &Grid,
    sec: &Grid,
    frame: &Frame,
    e2: &[f64],
    rmax: f64,
    auto: bool,
    full: bool,
) -> Vec<(u32, BinSums)> {
    let a = prim.runs[ai];
    let nb = e2.len() - 1;
    let mut acc = Acc::new(e2.len(), full);
    let mut out: Vec<(u32, BinSums)> = Vec::new();
    let rmax2 = rmax * rmax;
    let slack = frame.slack;
    for img in images_of(&a, ai, sec, frame, rmax, auto) {
        let b = sec.runs[img.run];
        let s = img.shift;
        let shifted = s != [0.0; 3];
        let (bx, by, bz) = (
            &sec.x[b.start..b.end],
            &sec.y[b.start..b.end],
            &sec.z[b.start..b.end],
        );
        let bw = if W {
            &sec.w[b.start..b.end]
        } else {
            &sec.w[0..0]
        };
        for i in a.start..a.end {
            let p = [prim.x[i], prim.y[i], prim.z[i]];
            let pw = if W { prim.w[i] } else { 1.0 };
            // Lower bounds of |dx|, |dy| from this point to the run's box, minus the slack.
            let gx = ((b.bb[0] - p[0]) - s[0])
                .max(s[0] - (b.bb[1] - p[0]))
                .max(0.0);
            let gy = ((b.bb[2] - p[1]) - s[1])
                .max(s[1] - (b.bb[3] - p[1]))
                .max(0.0);
            let (gx, gy) = ((gx - slack).max(0.0), (gy - slack).max(0.0));
            let rest = rmax2 - gx * gx - gy * gy;
            if rest < -slack * rmax {
                continue;
            }
            let w = rest.max(0.0).sqrt() + slack;
            let zc = p[2] + s[2];
            let mut lo = bz.partition_point(|&z| z < zc - w);
            let hi = bz.partition_point(|&z| z <= zc + w);
            if img.same_run_unshifted {
                lo = lo.max(i - a.start + 1);
            }
            if lo >= hi {
                continue;
            }
            let (xs, ys, zs) = (&bx[lo..hi], &by[lo..hi], &bz[lo..hi]);
            let ws = if W { &bw[lo..hi] } else { &bw[0..0] };
            if shifted {
                bin_run::<S, true, RAVG, W>(simd, p, s, pw, xs, ys, zs, ws, e2, &mut acc);
            } else {
                bin_run::<S, false, RAVG, W>(simd, p, s, pw, xs, ys, zs, ws, e2, &mut acc);
            }
        }
        let slot = match out.iter().position(|(r, _)| *r == b.region) {
            Some(k) => k,
            None => {
                out.push((b.region, BinSums::zeros(nb)));
                out.len() - 1
            }
        };
        acc.flush(&mut out[slot].1);
    }
    if !W {
        // Without weights the weighted count is the count (kept in wsum for uniformity).
        for (_, s) in &mut out {
            for b in 0..nb {
                s.wsum[b] = s.npairs[b] as f64;
            }
        }
    }
    out
}

/// The arguments of one work item, for the SIMD dispatch.
struct Item<'a> {
    ai: usize,
    prim: &'a Grid,
    sec: &'a Grid,
    frame: &'a Frame,
    e2: &'a [f64],
    rmax: f64,
    auto: bool,
    full: bool,
    ravg: bool,
    w: bool,
}

/// A work item with its mode fixed at compile time.
struct TypedItem<'a, const RAVG: bool, const W: bool>(Item<'a>);

impl<'a> Item<'a> {
    fn typed<const RAVG: bool, const W: bool>(self) -> TypedItem<'a, RAVG, W> {
        debug_assert!(self.ravg == RAVG && self.w == W);
        TypedItem(self)
    }
}

impl<const RAVG: bool, const W: bool> pulp::WithSimd for TypedItem<'_, RAVG, W> {
    type Output = Vec<(u32, BinSums)>;
    // Inlined into pulp's `#[target_feature]` entry points (AVX-512, AVX2+FMA, or none), so
    // that the kernel is vectorised for the CPU it runs on and `mul_add` is one instruction.
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Self::Output {
        let it = self.0;
        work_item::<S, RAVG, W>(
            simd, it.ai, it.prim, it.sec, it.frame, it.e2, it.rmax, it.auto, it.full,
        )
    }
}

fn count_pairs_impl(
    p1: &Points,
    p2: Option<&Points>,
    bins: &Bins,
    boundary: &Boundary,
    params: &CountParams,
) -> Result<PairCounts> {
    let sets: Vec<&Points> = match p2 {
        Some(q) => vec![p1, q],
        None => vec![p1],
    };
    check_inputs(&sets, bins, boundary, params)?;
    let weighted = match p2 {
        None => p1.w.is_some(),
        Some(q) => {
            if p1.w.is_some() != q.w.is_some() {
                return Err(Error::param(
                    "weights",
                    "either both catalogues carry weights or neither does",
                ));
            }
            p1.w.is_some()
        }
    };
    let auto = p2.is_none();
    let rmax = bins.rmax();
    let e2 = bins.squared_edges();
    let nb = bins.nbins();
    let kk = params.nregions;
    let frame = Frame::new(&sets, rmax, boundary, params.refine);
    let g1 = Grid::new(p1, &frame, kk);
    let g2_owned;
    let g2 = match p2 {
        Some(q) => {
            g2_owned = Grid::new(q, &frame, kk);
            &g2_owned
        }
        None => &g1,
    };
    let full = params.ravg || weighted;
    let arch = pulp::Arch::new();
    let items: Vec<Vec<(u32, BinSums)>> = (0..g1.runs.len())
        .into_par_iter()
        .map(|ai| {
            let item = |ravg, w| Item {
                ai,
                prim: &g1,
                sec: g2,
                frame: &frame,
                e2: &e2,
                rmax,
                auto,
                full,
                ravg,
                w,
            };
            match (params.ravg, weighted) {
                (true, true) => arch.dispatch(item(true, true).typed::<true, true>()),
                (true, false) => arch.dispatch(item(true, false).typed::<true, false>()),
                (false, true) => arch.dispatch(item(false, true).typed::<false, true>()),
                (false, false) => arch.dispatch(item(false, false).typed::<false, false>()),
            }
        })
        .collect();
    let mut total = BinSums::zeros(nb);
    let mut regions = if kk > 1 {
        vec![0.0; kk * kk * nb]
    } else {
        Vec::new()
    };
    let factor = if auto { 2 } else { 1 };
    for (ai, item) in items.iter().enumerate() {
        let ra = g1.runs[ai].region as usize;
        for (rb, s) in item {
            total.add_scaled(s, factor);
            if kk > 1 {
                let rb = *rb as usize;
                for b in 0..nb {
                    if auto {
                        regions[(ra * kk + rb) * nb + b] += s.wsum[b];
                        regions[(rb * kk + ra) * nb + b] += s.wsum[b];
                    } else {
                        regions[(ra * kk + rb) * nb + b] += s.wsum[b];
                    }
                }
            }
        }
    }
    if auto && bins.rmin() <= 0.0 {
        // Self-pairs (r = 0) go to the first bin, as in Corrfunc.
        total.npairs[0] += p1.len() as u64;
        for i in 0..p1.len() {
            let w2 = if weighted {
                p1.weight(i) * p1.weight(i)
            } else {
                1.0
            };
            total.wsum[0] += w2;
            if kk > 1 {
                let r = p1.region.as_ref().map_or(0, |r| r[i] as usize);
                regions[(r * kk + r) * nb] += w2;
            }
        }
    }
    Ok(PairCounts {
        bins: bins.clone(),
        npairs: total.npairs,
        rsum: if params.ravg {
            total.rsum
        } else {
            vec![0.0; nb]
        },
        wsum: total.wsum,
        weighted,
        has_ravg: params.ravg,
        autocorr: auto,
        regions,
        nregions: kk,
    })
}

/// The brute-force O(N²) count, the oracle of the tests: every ordered pair (i, j) of
/// `points1 × points2` (of `points1 × points1`, self-pairs included, when `points2` is
/// `None`), every periodic image shift in {−L, 0, L}³, with the kernel's arithmetic.
///
/// # Errors
/// As [`count_pairs_auto`].
pub fn count_pairs_brute(
    points1: &Points,
    points2: Option<&Points>,
    bins: &Bins,
    boundary: &Boundary,
) -> Result<PairCounts> {
    let q = points2.unwrap_or(points1);
    check_inputs(&[points1, q], bins, boundary, &CountParams::default())?;
    let weighted = points1.w.is_some() && q.w.is_some();
    let nb = bins.nbins();
    let e2 = bins.squared_edges();
    let mut out = BinSums::zeros(nb);
    let shifts: Vec<[f64; 3]> = match boundary.periods() {
        None => vec![[0.0; 3]],
        Some(l) => {
            let mut v = Vec::new();
            for a in [-1.0, 0.0, 1.0] {
                for b in [-1.0, 0.0, 1.0] {
                    for c in [-1.0, 0.0, 1.0] {
                        v.push([a * l[0], b * l[1], c * l[2]]);
                    }
                }
            }
            v
        }
    };
    for i in 0..points1.len() {
        for j in 0..q.len() {
            for s in &shifts {
                let dx = super::kernel::separation_component(q.x[j], points1.x[i], s[0]);
                let dy = super::kernel::separation_component(q.y[j], points1.y[i], s[1]);
                let dz = super::kernel::separation_component(q.z[j], points1.z[i], s[2]);
                let r2 = super::kernel::squared_separation(dx, dy, dz);
                if r2 >= e2[0] && r2 < e2[nb] {
                    let b = e2.partition_point(|&e| e <= r2) - 1;
                    out.npairs[b] += 1;
                    out.rsum[b] += r2.sqrt();
                    out.wsum[b] += if weighted {
                        points1.weight(i) * q.weight(j)
                    } else {
                        1.0
                    };
                }
            }
        }
    }
    Ok(PairCounts {
        bins: bins.clone(),
        npairs: out.npairs,
        rsum: out.rsum,
        wsum: out.wsum,
        weighted,
        has_ravg: true,
        autocorr: points2.is_none(),
        regions: Vec::new(),
        nregions: 1,
    })
}
