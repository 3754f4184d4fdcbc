//! A certified bound on every cell's radius *before* the cell is clipped: what lets a section
//! skip the cells far from its planes without clipping them (see
//! [`super::Tessellation::visit_where`]).
//!
//! Let `D(x)` be the distance from `x` to the nearest seed (periodic images included). A point
//! `x` of the cell of seed `p` has `|x − p| = D(x)`. For each grid block `b`, `M(b)` bounds `D`
//! on the block: `M(b) = min_q max_{x ∈ b} |x − q|` over the seeds `q` of the blocks around `b`
//! (the distance from `q` to `b`'s farthest corner; the seeds of `b` itself when it has any). For a seed `p` in block `B`, let `m_c` be
//! the largest `M` over the blocks within Chebyshev distance `c` of `B` and `d_c` the distance
//! from `p` to the boundary of that union of blocks (a side that is a wall counts as infinitely
//! far: the cell does not cross it). If `m_c ≤ d_c`, the cell lies within `m_c` of `p`: the cell
//! is convex and contains `p`, so were it to reach farther, it would contain a point `x` with
//! `m_c < |x − p| ≤ d_c` — inside the union, where `D(x) ≤ m_c < |x − p|`, a contradiction.
//!
//! The block values are stored as `f32` rounded up; the distances are computed in `f64` and
//! enlarged by `1e-12` relative, far above their rounding. The bound is only ever used to skip a
//! cell that a later, exact computation would also give nothing for, so a bound that is too
//! large costs time, never a result.

use crate::geom::Vec3;
use crate::seeds::grid::Grid;
use rayon::prelude::*;

/// Neighbourhood radii (in blocks) tried for a seed's bound.
const MAX_RING: usize = 3;

/// Per-block bounds of the distance to the nearest seed, and their neighbourhood maxima.
#[derive(Debug)]
pub(crate) struct Reach {
    nb: [usize; 3],
    periodic: bool,
    /// `ring[c - 1][b]`: the largest `M` within Chebyshev distance `c` of block `b`.
    ring: [Vec<f32>; MAX_RING],
}

/// `x` as an `f32` not below it.
fn f32_up(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) < x {
        f.next_up()
    } else {
        f
    }
}

impl Reach {
    /// The bounds for the seeds of `grid` in a box with the given periodicity and `period`.
    pub(crate) fn new(grid: &Grid, periodic: bool, period: &Vec3) -> Reach {
        let nb = grid.nb;
        let nblocks = nb[0] * nb[1] * nb[2];
        let m: Vec<f32> = (0..nblocks)
            .into_par_iter()
            .with_min_len(256)
            .map(|lin| f32_up(block_bound(grid, periodic, period, lin)))
            .collect();
        // Chebyshev maxima by separable 1D maxima of radius 1, applied c times.
        let mut ring: [Vec<f32>; MAX_RING] = Default::default();
        let mut cur = m;
        for r in ring.iter_mut() {
            for axis in 0..3 {
                cur = max_filter(&cur, nb, axis, periodic);
            }
            *r = cur.clone();
        }
        Reach { nb, periodic, ring }
    }

    /// A certified bound on the radius of the cell of the seed at `p` (frame coordinates, a
    /// seed of `grid`), or `None` when the neighbourhood does not certify one.
    pub(crate) fn cell_bound(&self, grid: &Grid, p: &Vec3) -> Option<f64> {
        let b = grid.block_of(p);
        let lin = grid.block_index(&b);
        for c in 1..=MAX_RING {
            let m = self.ring[c - 1][lin] as f64 * (1.0 + 1e-12);
            if !m.is_finite() {
                return None;
            }
            // Distance from p to the union's boundary (walls: a clamped side is not a boundary).
            let mut d = f64::INFINITY;
            for k in 0..3 {
                let lo = b[k] as i64 - c as i64;
                let hi = b[k] as i64 + c as i64 + 1;
                if self.periodic || lo >= 0 {
                    d = d.min(p[k] - grid.block_lo(k, lo));
                }
                if self.periodic || hi <= self.nb[k] as i64 {
                    d = d.min(grid.block_lo(k, hi) - p[k]);
                }
            }
            if m <= d * (1.0 - 1e-12) {
                return Some(m);
            }
        }
        None
    }
}

/// `M(b)`: the smallest distance from a seed of block `lin` (of its neighbours within two
/// blocks when it has none) to the block's farthest corner; infinite when there is none.
fn block_bound(grid: &Grid, periodic: bool, period: &Vec3, lin: usize) -> f64 {
    let nb = grid.nb;
    let b = [lin / (nb[1] * nb[2]), (lin / nb[2]) % nb[1], lin % nb[2]];
    let corner = |k: usize, j: usize| -> f64 {
        // The last block's upper face is the box's (block_lo may round below it).
        if j == nb[k] {
            grid.block_lo(k, j as i64).max(grid.bounds.hi[k])
        } else {
            grid.block_lo(k, j as i64)
        }
    };
    let lo: Vec3 = std::array::from_fn(|k| corner(k, b[k]));
    let hi: Vec3 = std::array::from_fn(|k| corner(k, b[k] + 1));
    let far2 = |q: &Vec3, shift: &[f64; 3]| -> f64 {
        let mut s = 0.0;
        for k in 0..3 {
            let qk = q[k] + shift[k];
            let e = (qk - lo[k]).abs().max((hi[k] - qk).abs());
            s += e * e;
        }
        s
    };
    // A seed of the block itself bounds it (within the block's diagonal); a neighbour's seed is
    // seldom better, and only empty blocks (e^-2 of them at two seeds per block) look farther.
    let mut best = grid.pts[grid.block_range(lin)]
        .iter()
        .map(|q| far2(q, &[0.0; 3]))
        .fold(f64::INFINITY, f64::min);
    if best.is_finite() {
        return best.sqrt() * (1.0 + 1e-12);
    }
    for reach in 1..=2i64 {
        for dx in -reach..=reach {
            for dy in -reach..=reach {
                for dz in -reach..=reach {
                    let dd = [dx, dy, dz];
                    // Only the new ring's blocks at the second pass.
                    if reach == 2 && dd.iter().all(|v| v.abs() < 2) {
                        continue;
                    }
                    let mut nbk = [0usize; 3];
                    let mut shift = [0.0f64; 3];
                    let mut ok = true;
                    for k in 0..3 {
                        let j = b[k] as i64 + dd[k];
                        let n = nb[k] as i64;
                        if (0..n).contains(&j) {
                            nbk[k] = j as usize;
                        } else if periodic {
                            let w = j.rem_euclid(n);
                            nbk[k] = w as usize;
                            shift[k] = ((j - w) / n) as f64 * period[k];
                        } else {
                            ok = false;
                        }
                    }
                    if !ok {
                        continue;
                    }
                    for q in &grid.pts[grid.block_range(grid.block_index(&nbk))] {
                        best = best.min(far2(q, &shift));
                    }
                }
            }
        }
        if best.is_finite() {
            break;
        }
    }
    best.sqrt() * (1.0 + 1e-12)
}

/// The maximum of each block and its two neighbours along `axis` (wrapped when periodic).
fn max_filter(v: &[f32], nb: [usize; 3], axis: usize, periodic: bool) -> Vec<f32> {
    let stride = match axis {
        0 => nb[1] * nb[2],
        1 => nb[2],
        _ => 1,
    };
    let n = nb[axis];
    v.par_iter()
        .enumerate()
        .with_min_len(4096)
        .map(|(lin, &x)| {
            let j = (lin / stride) % n;
            let mut m = x;
            if j > 0 {
                m = m.max(v[lin - stride]);
            } else if periodic {
                m = m.max(v[lin + (n - 1) * stride]);
            }
            if j + 1 < n {
                m = m.max(v[lin + stride]);
            } else if periodic {
                m = m.max(v[lin - (n - 1) * stride]);
            }
            m
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use crate::cells::{Domain, Tessellation};
    use crate::seeds::SeedSet;

    /// The pre-clip bound is never below a cell's certified radius bound (Poisson seeds, walls
    /// and periodic, and a sparse corner that leaves blocks empty).
    #[test]
    fn pre_clip_bound_covers_every_cell() {
        for d in [
            Domain::walls([0.0; 3], [5.0; 3]),
            Domain::periodic([-1.0; 3], [4.0; 3]),
        ] {
            let mut s = SeedSet::poisson(3000, &d.bounds, 7).unwrap();
            // Thin out one corner: larger cells, empty blocks.
            s.xyz.retain(|p| !(p[0] < 1.0 && p[1] < 1.0) || p[2] > 3.0);
            let t = Tessellation::new(s, d).unwrap();
            let mut bounded = 0;
            for id in 0..t.len() as u32 {
                let (pre, r) = t.pre_and_clip_radius(id).unwrap();
                if let Some(pre) = pre {
                    bounded += 1;
                    assert!(pre >= r, "cell {id}: pre-clip bound {pre} < radius {r}");
                }
            }
            assert!(bounded > t.len() / 2, "{bounded} of {}", t.len());
        }
    }
}
