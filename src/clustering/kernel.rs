//! The pair-count kernel: one primary point against a run of secondaries (structure-of-arrays
//! `f64`), binned by comparing squared separations with squared edges.
//!
//! # The arithmetic (what "exactly equal" means)
//! For a primary `i` and a secondary `j` seen through the periodic image shift `s` (0 in an open
//! region), each separation component is `d = (a_j − a_i) − s` and the squared separation is
//! `r² = fma(dz, dz, fma(dy, dy, dx·dx))` — the operations, order and fused multiply–adds of
//! Corrfunc's AVX-512 kernel (`countpairs_avx512_intrinsics`: `x2py2 = FMA(dy, dy, dx²)`,
//! `r2 = FMA(dz, dz, x2py2)`), the kernel Corrfunc dispatches to on a CPU with AVX-512F such as
//! this project's machines. Every operation is IEEE-754 correctly rounded (`f64::mul_add` is a
//! true fused multiply–add on every target), so the counts are the same bits on every machine,
//! whatever the vector width the kernel was compiled for, and for every thread count.
//!
//! In an open region `(a_j − a_i) − 0` is `a_j − a_i`, Corrfunc's `x1 − (x0 + 0)`. For a
//! periodic image Corrfunc computes `x_j − (x_i + off)` while we compute `(x_j − x_i) − s`: both
//! are correctly rounded forms of the same number and can differ by one ulp, which changes a
//! count only for a pair within an ulp of a bin edge across the period. We keep our form because
//! it is exactly antisymmetric (`(a_i − a_j) + s = −((a_j − a_i) − s)`), so the count does not
//! depend on which point the grid happens to treat as primary, and because with `|a_j − a_i| ≤ L`
//! Sterbenz's lemma makes `(a_j − a_i) ∓ L` exact, so at most one image of a pair can be closer
//! than `L/2` and no pair is ever counted twice when `rmax ≤ L/2`.
//!
//! # Vectorisation
//! The loops work on fixed chunks of [`LANES`] secondaries with straight-line lane-wise code
//! (subtractions, fused multiply–adds, comparisons turned into 0/1 integers), which LLVM
//! vectorises for whatever SIMD width the caller was compiled for (the pair counter dispatches
//! to AVX-512 / AVX2+FMA builds at run time through `pulp`). Counts without averages are
//! accumulated per edge as "pairs with r² below this edge" (no scatter, no branch); with `ravg`
//! or weights each lane scatters into its own bin array, so floating-point sums run in a fixed
//! order per lane.

/// Secondaries per chunk of the kernel (a multiple of every SIMD width in use).
pub const LANES: usize = 8;

/// The squared separation of a pair from its (already shifted) component differences, as
/// Corrfunc's AVX-512 kernel computes it.
///
/// # Examples
/// ```
/// use vorocosm::clustering::kernel::squared_separation;
/// assert_eq!(squared_separation(3.0, 4.0, 12.0), 169.0);
/// ```
#[inline(always)]
pub fn squared_separation(dx: f64, dy: f64, dz: f64) -> f64 {
    dz.mul_add(dz, dy.mul_add(dy, dx * dx))
}

/// One separation component `(a_j − a_i) − s` (see the module documentation).
#[inline(always)]
pub fn separation_component(aj: f64, ai: f64, shift: f64) -> f64 {
    (aj - ai) - shift
}

/// Per-lane accumulators of one work item (reset by [`Acc::flush`]).
#[derive(Clone, Debug)]
pub struct Acc {
    /// Number of edges (`nbins + 1`).
    ne: usize,
    /// Counts-only mode: for each edge `e`, per lane, the number of candidates with `r² < e²`.
    below: Vec<[u64; LANES]>,
    /// Full mode: per lane (lane-major, `ne + 1` slots each), counts by slot, where slot `k`
    /// holds the candidates with exactly `k` squared edges `≤ r²` (bin `k − 1` for
    /// `1 ≤ k ≤ nbins`).
    cnt: Vec<u64>,
    /// Full mode: Σ r by slot.
    rsum: Vec<f64>,
    /// Full mode: Σ w_i w_j by slot.
    wsum: Vec<f64>,
    /// Whether the full (scatter) mode is in use.
    pub full: bool,
}

/// Binned sums: pair counts, Σ r and Σ w_i w_j for each bin.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BinSums {
    /// Pair counts per bin.
    pub npairs: Vec<u64>,
    /// Σ r per bin (0 when averages were not requested).
    pub rsum: Vec<f64>,
    /// Σ w_i w_j per bin (0 without weights).
    pub wsum: Vec<f64>,
}

impl BinSums {
    /// Zeros for `nbins` bins.
    pub fn zeros(nbins: usize) -> BinSums {
        BinSums {
            npairs: vec![0; nbins],
            rsum: vec![0.0; nbins],
            wsum: vec![0.0; nbins],
        }
    }

    /// Adds `o` bin by bin.
    pub fn add(&mut self, o: &BinSums) {
        for b in 0..self.npairs.len() {
            self.npairs[b] += o.npairs[b];
            self.rsum[b] += o.rsum[b];
            self.wsum[b] += o.wsum[b];
        }
    }

    /// Adds `f` times `o` (used to double unordered auto-correlation counts).
    pub fn add_scaled(&mut self, o: &BinSums, f: u64) {
        for b in 0..self.npairs.len() {
            self.npairs[b] += f * o.npairs[b];
            self.rsum[b] += f as f64 * o.rsum[b];
            self.wsum[b] += f as f64 * o.wsum[b];
        }
    }

    /// `true` when every count is zero.
    pub fn is_zero(&self) -> bool {
        self.npairs.iter().all(|&c| c == 0)
    }
}

impl Acc {
    /// Accumulators for `ne` edges; `full` selects the scatter mode (needed for `ravg` and
    /// weights).
    pub fn new(ne: usize, full: bool) -> Acc {
        let slots = if full { LANES * (ne + 1) } else { 0 };
        Acc {
            ne,
            below: if full { Vec::new() } else { vec![[0; LANES]; ne] },
            cnt: vec![0; slots],
            rsum: vec![0.0; slots],
            wsum: vec![0.0; slots],
            full,
        }
    }

    /// Adds the accumulated pairs into `out` (bin by bin, lanes in order) and resets.
    pub fn flush(&mut self, out: &mut BinSums) {
        let nb = self.ne - 1;
        if self.full {
            let stride = self.ne + 1;
            for l in 0..LANES {
                for b in 0..nb {
                    let k = l * stride + b + 1;
                    out.npairs[b] += self.cnt[k];
                    out.rsum[b] += self.rsum[k];
                    out.wsum[b] += self.wsum[k];
                }
            }
            self.cnt.iter_mut().for_each(|c| *c = 0);
            self.rsum.iter_mut().for_each(|c| *c = 0.0);
            self.wsum.iter_mut().for_each(|c| *c = 0.0);
        } else {
            for b in 0..nb {
                let (lo, hi) = (&self.below[b], &self.below[b + 1]);
                let n: u64 = (0..LANES).map(|l| hi[l] - lo[l]).sum();
                out.npairs[b] += n;
            }
            self.below.iter_mut().for_each(|c| *c = [0; LANES]);
        }
    }
}

#[inline(always)]
fn chunk_counts(r2: &[f64; LANES], e2: &[f64], below: &mut [[u64; LANES]]) {
    for (c, &t) in below.iter_mut().zip(e2) {
        for l in 0..LANES {
            c[l] += u64::from(r2[l] < t);
        }
    }
}

#[inline(always)]
fn chunk_full<const RAVG: bool, const W: bool>(
    r2: &[f64; LANES],
    pw: f64,
    wj: &[f64; LANES],
    e2: &[f64],
    acc: &mut Acc,
) {
    let mut idx = [0u64; LANES];
    for &t in e2 {
        for l in 0..LANES {
            idx[l] += u64::from(r2[l] >= t);
        }
    }
    let stride = acc.ne + 1;
    for l in 0..LANES {
        let k = l * stride + (idx[l] as usize).min(acc.ne);
        acc.cnt[k] += 1;
        if RAVG {
            acc.rsum[k] += r2[l].sqrt();
        }
        if W {
            acc.wsum[k] += pw * wj[l];
        }
    }
}

/// Squared separations of one chunk.
#[inline(always)]
fn chunk_r2<const SHIFT: bool>(
    p: [f64; 3],
    s: [f64; 3],
    xs: &[f64],
    ys: &[f64],
    zs: &[f64],
) -> [f64; LANES] {
    let mut r2 = [0.0; LANES];
    for l in 0..LANES {
        let (dx, dy, dz) = if SHIFT {
            (
                separation_component(xs[l], p[0], s[0]),
                separation_component(ys[l], p[1], s[1]),
                separation_component(zs[l], p[2], s[2]),
            )
        } else {
            (xs[l] - p[0], ys[l] - p[1], zs[l] - p[2])
        };
        r2[l] = squared_separation(dx, dy, dz);
    }
    r2
}

/// Bins the pairs of primary `p` (weight `pw`, image shift `s`) with the secondaries
/// `xs, ys, zs` (weights `ws`, empty without weights) into `acc`.
///
/// `SHIFT = false` is the fast path for an unshifted image (`s` ignored; identical results,
/// since `d − 0 = d`). `RAVG` / `W` (only in full mode) accumulate Σ r and Σ w_i w_j.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn bin_run<const SHIFT: bool, const RAVG: bool, const W: bool>(
    p: [f64; 3],
    s: [f64; 3],
    pw: f64,
    xs: &[f64],
    ys: &[f64],
    zs: &[f64],
    ws: &[f64],
    e2: &[f64],
    acc: &mut Acc,
) {
    let n = xs.len().min(ys.len()).min(zs.len());
    let (xs, ys, zs) = (&xs[..n], &ys[..n], &zs[..n]);
    let full = acc.full;
    let mut xc = xs.chunks_exact(LANES);
    let mut yc = ys.chunks_exact(LANES);
    let mut zc = zs.chunks_exact(LANES);
    let mut wc = ws.chunks_exact(LANES);
    let mut wbuf = [0.0; LANES];
    for ((x, y), z) in (&mut xc).zip(&mut yc).zip(&mut zc) {
        let r2 = chunk_r2::<SHIFT>(p, s, x, y, z);
        if full {
            if W {
                if let Some(w) = wc.next() {
                    wbuf.copy_from_slice(w);
                }
            }
            chunk_full::<RAVG, W>(&r2, pw, &wbuf, e2, acc);
        } else {
            chunk_counts(&r2, e2, &mut acc.below);
        }
    }
    let rem = xc.remainder().len();
    if rem == 0 {
        return;
    }
    // The tail, padded with far-away secondaries (r² = ∞ falls in no bin).
    let mut px = [f64::INFINITY; LANES];
    let mut py = [0.0; LANES];
    let mut pz = [0.0; LANES];
    px[..rem].copy_from_slice(xc.remainder());
    py[..rem].copy_from_slice(yc.remainder());
    pz[..rem].copy_from_slice(zc.remainder());
    let r2 = chunk_r2::<SHIFT>(p, s, &px, &py, &pz);
    if full {
        let mut wt = [0.0; LANES];
        if W {
            let tail = wc.remainder();
            wt[..tail.len().min(rem)].copy_from_slice(&tail[..tail.len().min(rem)]);
        }
        chunk_full::<RAVG, W>(&r2, pw, &wt, e2, acc);
    } else {
        chunk_counts(&r2, e2, &mut acc.below);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padding_lanes_fall_in_no_bin() {
        let e2 = [0.0, 1.0, 4.0];
        for full in [false, true] {
            let mut acc = Acc::new(3, full);
            // three secondaries at distances 0.5, 1 (an edge: bin 1) and 3 (outside)
            let xs = [0.5, 1.0, 3.0];
            bin_run::<false, true, false>(
                [0.0; 3],
                [0.0; 3],
                1.0,
                &xs,
                &[0.0; 3],
                &[0.0; 3],
                &[],
                &e2,
                &mut acc,
            );
            let mut out = BinSums::zeros(2);
            acc.flush(&mut out);
            assert_eq!(out.npairs, vec![1, 1]);
            if full {
                assert_eq!(out.rsum, vec![0.5, 1.0]);
            }
        }
    }

    #[test]
    fn shifted_component_is_antisymmetric() {
        let (a, b, l) = (0.1f64, 0.7f64, 1.0f64);
        assert_eq!(
            separation_component(b, a, l),
            -separation_component(a, b, -l)
        );
    }
}
