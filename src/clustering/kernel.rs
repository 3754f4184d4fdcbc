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

use pulp::Simd;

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
        let full = full || ne > MAX_FAST_EDGES;
        let slots = if full { LANES * (ne + 1) } else { 0 };
        Acc {
            ne,
            below: if full {
                Vec::new()
            } else {
                vec![[0; LANES]; ne]
            },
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

/// Largest number of edges of the counts-only fast path (more edges use the scatter path).
pub const MAX_FAST_EDGES: usize = 17;

/// Loads secondaries `j..j + LANES` (padded with far-away points past the end) as
/// `LANES / S::F64_LANES` vectors per coordinate.
#[inline(always)]
fn load_chunk(
    xs: &[f64],
    ys: &[f64],
    zs: &[f64],
    j: usize,
) -> ([f64; LANES], [f64; LANES], [f64; LANES]) {
    let n = xs.len().min(ys.len()).min(zs.len());
    let mut px = [f64::INFINITY; LANES];
    let mut py = [0.0; LANES];
    let mut pz = [0.0; LANES];
    let m = (n - j).min(LANES);
    px[..m].copy_from_slice(&xs[j..j + m]);
    py[..m].copy_from_slice(&ys[j..j + m]);
    pz[..m].copy_from_slice(&zs[j..j + m]);
    (px, py, pz)
}

/// Squared separations of vector `k` of a chunk.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn vec_r2<S: Simd, const SHIFT: bool>(
    simd: S,
    pv: [S::f64s; 3],
    sv: [S::f64s; 3],
    x: S::f64s,
    y: S::f64s,
    z: S::f64s,
) -> S::f64s {
    let (mut dx, mut dy, mut dz) = (
        simd.sub_f64s(x, pv[0]),
        simd.sub_f64s(y, pv[1]),
        simd.sub_f64s(z, pv[2]),
    );
    if SHIFT {
        dx = simd.sub_f64s(dx, sv[0]);
        dy = simd.sub_f64s(dy, sv[1]);
        dz = simd.sub_f64s(dz, sv[2]);
    }
    // fma(dz, dz, fma(dy, dy, dx·dx)): exact fused multiply–adds (`_e`), as in Corrfunc.
    let x2 = simd.mul_f64s(dx, dx);
    let x2py2 = simd.mul_add_e_f64s(dy, dy, x2);
    simd.mul_add_e_f64s(dz, dz, x2py2)
}

/// Counts-only kernel with `NE` edges known at compile time, so that the per-edge lane
/// counters stay in vector registers for the whole run.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn run_counts<S: Simd, const SHIFT: bool, const NE: usize>(
    simd: S,
    p: [f64; 3],
    s: [f64; 3],
    xs: &[f64],
    ys: &[f64],
    zs: &[f64],
    e2: &[f64],
    below: &mut [[u64; LANES]],
) {
    let l = S::F64_LANES;
    let nsub = LANES / l;
    let t: [S::f64s; NE] = std::array::from_fn(|e| simd.splat_f64s(e2[e]));
    let zero = simd.splat_u64s(0);
    let one = simd.splat_u64s(1);
    let mut acc: [[S::u64s; LANES]; NE] = [[zero; LANES]; NE];
    let pv = [
        simd.splat_f64s(p[0]),
        simd.splat_f64s(p[1]),
        simd.splat_f64s(p[2]),
    ];
    let sv = [
        simd.splat_f64s(s[0]),
        simd.splat_f64s(s[1]),
        simd.splat_f64s(s[2]),
    ];
    let n = xs.len().min(ys.len()).min(zs.len());
    let mut j = 0;
    while j < n {
        let full_chunk = j + LANES <= n;
        let pad;
        let (cx, cy, cz): (&[f64], &[f64], &[f64]) = if full_chunk {
            (&xs[j..j + LANES], &ys[j..j + LANES], &zs[j..j + LANES])
        } else {
            pad = load_chunk(xs, ys, zs, j);
            (&pad.0[..], &pad.1[..], &pad.2[..])
        };
        let (vx, _) = S::as_simd_f64s(cx);
        let (vy, _) = S::as_simd_f64s(cy);
        let (vz, _) = S::as_simd_f64s(cz);
        for k in 0..nsub {
            let r2 = vec_r2::<S, SHIFT>(simd, pv, sv, vx[k], vy[k], vz[k]);
            for e in 0..NE {
                let m = simd.less_than_f64s(r2, t[e]);
                acc[e][k] = simd.add_u64s(acc[e][k], simd.select_u64s(m, one, zero));
            }
        }
        j += LANES;
    }
    for e in 0..NE {
        for k in 0..nsub {
            let v: &[u64] = bytemuck::cast_slice(std::slice::from_ref(&acc[e][k]));
            for (i, c) in v.iter().enumerate() {
                below[e][k * l + i] += c;
            }
        }
    }
}

/// Scatter kernel: per lane, the slot of each candidate (number of squared edges ≤ r²), and
/// counts, Σ r and Σ w_i w_j by slot.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn run_full<S: Simd, const SHIFT: bool, const RAVG: bool, const W: bool>(
    simd: S,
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
    let l = S::F64_LANES;
    let nsub = LANES / l;
    let pv = [
        simd.splat_f64s(p[0]),
        simd.splat_f64s(p[1]),
        simd.splat_f64s(p[2]),
    ];
    let sv = [
        simd.splat_f64s(s[0]),
        simd.splat_f64s(s[1]),
        simd.splat_f64s(s[2]),
    ];
    let ne = acc.ne;
    let stride = ne + 1;
    let (zero, one) = (simd.splat_u64s(0), simd.splat_u64s(1));
    let n = xs.len().min(ys.len()).min(zs.len());
    let mut j = 0;
    while j < n {
        let full_chunk = j + LANES <= n;
        let pad;
        let (cx, cy, cz): (&[f64], &[f64], &[f64]) = if full_chunk {
            (&xs[j..j + LANES], &ys[j..j + LANES], &zs[j..j + LANES])
        } else {
            pad = load_chunk(xs, ys, zs, j);
            (&pad.0[..], &pad.1[..], &pad.2[..])
        };
        let (vx, _) = S::as_simd_f64s(cx);
        let (vy, _) = S::as_simd_f64s(cy);
        let (vz, _) = S::as_simd_f64s(cz);
        for k in 0..nsub {
            let r2 = vec_r2::<S, SHIFT>(simd, pv, sv, vx[k], vy[k], vz[k]);
            let mut idx = simd.splat_u64s(0);
            for &t in &e2[..ne] {
                let m = simd.greater_than_or_equal_f64s(r2, simd.splat_f64s(t));
                idx = simd.add_u64s(idx, simd.select_u64s(m, one, zero));
            }
            let rv = if RAVG { simd.sqrt_f64s(r2) } else { r2 };
            let iv: &[u64] = bytemuck::cast_slice(std::slice::from_ref(&idx));
            let rs: &[f64] = bytemuck::cast_slice(std::slice::from_ref(&rv));
            for i in 0..l {
                let lane = k * l + i;
                let slot = lane * stride + (iv[i] as usize).min(ne);
                acc.cnt[slot] += 1;
                if RAVG {
                    acc.rsum[slot] += rs[i];
                }
                if W {
                    let jj = j + lane;
                    let wj = if jj < n && jj < ws.len() { ws[jj] } else { 0.0 };
                    acc.wsum[slot] += pw * wj;
                }
            }
        }
        j += LANES;
    }
}

/// Bins the pairs of primary `p` (weight `pw`, image shift `s`) with the secondaries
/// `xs, ys, zs` (weights `ws`, empty without weights) into `acc`.
///
/// `SHIFT = false` is the fast path for an unshifted image (`s` ignored; identical results,
/// since `d − 0 = d`). `RAVG` / `W` (only in full mode) accumulate Σ r and Σ w_i w_j.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn bin_run<S: Simd, const SHIFT: bool, const RAVG: bool, const W: bool>(
    simd: S,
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
    if acc.full {
        run_full::<S, SHIFT, RAVG, W>(simd, p, s, pw, xs, ys, zs, ws, e2, acc);
        return;
    }
    macro_rules! dispatch {
        ($($ne:literal)*) => {
            match e2.len() {
                $($ne => run_counts::<S, SHIFT, $ne>(simd, p, s, xs, ys, zs, e2, &mut acc.below),)*
                // Acc::new selects the full mode beyond MAX_FAST_EDGES.
                _ => {}
            }
        };
    }
    dispatch!(2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17);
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
            bin_run::<pulp::Scalar, false, true, false>(
                pulp::Scalar,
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
