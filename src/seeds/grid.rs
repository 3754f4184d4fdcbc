//! The cell-sorted uniform grid of buckets used for neighbour search.
//!
//! Seeds are counting-sorted by block (CSR: `start[b]..start[b+1]` indexes `pts`/`ids`), and their
//! coordinates are copied in block order, so a shell search reads contiguous memory (the layout
//! that made the grid 6–8× faster than a scattered one in the ECOSYSTEM measurements).
//! Memory: 24 B (coordinates) + 8 B (ids, inverse) + ~2 B (block starts) per seed.
//!
//! Strongly clustered seeds overfill the blocks (which are sized by the *mean* density), and a
//! cell's candidates become every seed of its crowded block: quadratic. When the blocks are
//! unbalanced ([`CLUSTER_THRESHOLD`], also after resizing the blocks to where the seeds are),
//! the grid is one block and the seeds are ordered by a k-d tree instead ([`KdTree`], leaves of
//! at most [`KD_LEAF`] seeds, tight bounding boxes), which the builder searches nearest-first:
//! time per cell then follows the local density.
//!
//! Between the two, seeds that fill only part of their box (a survey's footprint in its bounding
//! box, [`UNEVEN_THRESHOLD`]) keep the grid, with blocks resized to the occupied density
//! ([`UNEVEN_FILL`]) and a k-d tree over the grid's seeds ([`Grid::far`]) on which the cells that
//! reach beyond [`FAR_SHELL`] shells of blocks (into the empty part) finish their search.

use crate::config::{GRID_MAX_BLOCKS_PER_AXIS, GRID_SEEDS_PER_BLOCK};
use crate::geom::{Aabb, Vec3};

/// Largest number of seeds in a k-d tree leaf.
pub const KD_LEAF: usize = 8;

/// The blocks are "unbalanced" (and a k-d tree is used) when the mean number of seeds sharing a
/// seed's block, `Σ c_b² / n`, exceeds this many times the target per block (uniform seeds give
/// about `1 + 1/target` times) both on the grid sized for the mean density and on the grid
/// resized to the occupied density (see [`UNEVEN_FILL`]): seeds that are balanced where they are
/// but fill only part of the box keep the resized grid (a survey padded to a cube). Measured
/// (one thread, `--summary`, tree / resized grid, a shared machine): the SDSS DR7 sample in its cube 2.47 / 1.90 s
/// (`Σ c_b² / n` 31 → 12.7), uniform seeds in an eighth of a cube 1.53 / 0.98 s (16.0 → 9.4),
/// Thomas σ = 0.1 spacings 2.20 / 2.13 s (17.2 → 15.1), σ = 0.03 2.28 / 2.39 s (20.8 → 19.1), a
/// tight cluster 0.46 / 4.76 s.
pub const CLUSTER_THRESHOLD: f64 = 8.0;

/// Below [`CLUSTER_THRESHOLD`], blocks are "unevenly filled" (seeds occupy part of the box, as a
/// survey in its bounding box) when `Σ c_b² / n` exceeds this many times `1 + target`, what
/// uniform seeds give: the blocks are then resized to the occupied density and a k-d tree takes
/// over the searches that go beyond [`FAR_SHELL`] shells of blocks.
pub const UNEVEN_THRESHOLD: f64 = 1.5;

/// An unevenly filled grid's blocks are resized to hold about this many times the target where
/// the seeds are (by the `Σ c_b² / n` estimate, which clustering inflates). Chosen by callgrind
/// on the SDSS DR7 sample (`Σ c_b² / n` = 14 there), whole run: 1, 2, 4 and ≥ 6.5 (no
/// resizing) gave 20.3, 18.9, 18.4 and 18.8·10⁹ instructions.
pub const UNEVEN_FILL: f64 = 4.0;

/// Shells of blocks searched on an adapted grid before the search continues on its k-d tree.
pub const FAR_SHELL: i64 = 3;

/// Most blocks per seed of an adapted grid (memory: 4 bytes per block).
pub const MAX_BLOCKS_PER_SEED: f64 = 4.0;

/// `Σ c_b² / n` of the block counts `count`: the mean number of seeds sharing a seed's block.
fn crowd_of(count: &[u32], n: f64) -> f64 {
    count.iter().map(|&c| c as f64 * c as f64).sum::<f64>() / n
}

/// A node of the k-d tree: the tight bounding box of its seeds `start..end` (positions in the
/// grid's arrays) and its children (`left == u32::MAX` for a leaf). Aligned to a cache line
/// (its size): a node read by the search is one line, not two.
#[derive(Clone, Copy, Debug)]
#[repr(align(64))]
pub struct KdNode {
    /// Lower corner of the seeds' bounding box.
    pub lo: Vec3,
    /// Upper corner.
    pub hi: Vec3,
    /// First seed (position in `pts`).
    pub start: u32,
    /// One past the last seed.
    pub end: u32,
    /// Children (node indices), or `u32::MAX` for a leaf.
    pub left: u32,
    /// Second child.
    pub right: u32,
}

/// A k-d tree over the grid's seeds; node 0 is the root. A node's seeds are the leaf-order
/// positions `start..end`, i.e. the grid positions `perm[start..end]` (or `start..end` itself
/// when `perm` is empty: the clustered grid stores its seeds in leaf order).
#[derive(Clone, Debug, Default)]
pub struct KdTree {
    /// Nodes.
    pub nodes: Vec<KdNode>,
    /// Grid position of each leaf-order position (empty: the identity).
    pub perm: Vec<u32>,
}

impl KdTree {
    /// Builds the tree, reordering `order` (indices into `xyz`) in leaf order.
    fn build(xyz: &[Vec3], order: &mut [u32]) -> KdTree {
        let mut t = KdTree {
            nodes: Vec::with_capacity(2 * order.len() / KD_LEAF + 2),
            perm: Vec::new(),
        };
        t.node(xyz, order, 0);
        t
    }

    /// The tree over the seeds of a block-sorted grid (`pts` in grid order), for the far part
    /// of the searches of cells that reach beyond the grid's first shells.
    fn over_grid(pts: &[Vec3]) -> KdTree {
        let mut order: Vec<u32> = (0..pts.len() as u32).collect();
        let mut t = Self::build(pts, &mut order);
        t.perm = order;
        t
    }

    /// Grid position of leaf-order position `k`.
    #[inline(always)]
    pub fn grid_pos(&self, k: usize) -> usize {
        if self.perm.is_empty() {
            k
        } else {
            self.perm[k] as usize
        }
    }

    fn node(&mut self, xyz: &[Vec3], order: &mut [u32], start: usize) -> u32 {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for &i in order.iter() {
            let p = xyz[i as usize];
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let id = self.nodes.len() as u32;
        self.nodes.push(KdNode {
            lo,
            hi,
            start: start as u32,
            end: (start + order.len()) as u32,
            left: u32::MAX,
            right: u32::MAX,
        });
        if order.len() > KD_LEAF {
            let axis = (0..3)
                .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
                .unwrap_or(0);
            let mid = order.len() / 2;
            order.select_nth_unstable_by(mid, |&a, &b| {
                xyz[a as usize][axis].total_cmp(&xyz[b as usize][axis])
            });
            let (l, r) = order.split_at_mut(mid);
            let left = self.node(xyz, l, start);
            let right = self.node(xyz, r, start + mid);
            self.nodes[id as usize].left = left;
            self.nodes[id as usize].right = right;
        }
        id
    }

    /// Bytes of heap memory held.
    pub fn heap_bytes(&self) -> usize {
        self.nodes.capacity() * std::mem::size_of::<KdNode>() + self.perm.capacity() * 4
    }
}

/// Uniform grid over a box, seeds sorted by block.
#[derive(Clone, Debug)]
pub struct Grid {
    /// The gridded box.
    pub bounds: Aabb,
    /// Blocks per axis.
    pub nb: [usize; 3],
    /// Block widths.
    pub bw: Vec3,
    inv_bw: Vec3,
    /// CSR starts, `nb[0]*nb[1]*nb[2] + 1` entries.
    pub start: Vec<u32>,
    /// Coordinates in block order.
    pub pts: Vec<Vec3>,
    /// Seed id of `pts[k]`.
    pub ids: Vec<u32>,
    /// Position in `pts` of seed id `i`.
    pub pos_of: Vec<u32>,
    /// The k-d tree of strongly clustered seeds (then the grid is a single block and `pts` is
    /// in the tree's leaf order).
    pub tree: Option<KdTree>,
    /// The k-d tree of a grid adapted to unevenly filled space (see [`Grid::with_density`]):
    /// cells whose search goes beyond [`FAR_SHELL`] shells of blocks continue on it.
    pub far: Option<KdTree>,
}

impl Grid {
    /// Builds the grid for `xyz` (all inside `bounds`) with about
    /// [`GRID_SEEDS_PER_BLOCK`] seeds per block.
    pub fn new(xyz: &[Vec3], bounds: Aabb) -> Grid {
        Self::with_density(xyz, bounds, GRID_SEEDS_PER_BLOCK)
    }

    /// Builds the grid with about `per_block` seeds per block (or the k-d tree of
    /// [`Grid::clustered`] when the blocks are unbalanced).
    pub fn with_density(xyz: &[Vec3], bounds: Aabb, per_block: f64) -> Grid {
        Self::build(xyz, bounds, per_block, true)
    }

    /// The uniform grid whatever the seeds' distribution (for tests and benchmarks that compare
    /// the searches: the cells are the same).
    pub fn uniform(xyz: &[Vec3], bounds: Aabb) -> Grid {
        Self::build(xyz, bounds, GRID_SEEDS_PER_BLOCK, false)
    }

    fn build(xyz: &[Vec3], bounds: Aabb, per_block: f64, adapt: bool) -> Grid {
        Self::build_sized(xyz, bounds, per_block, per_block, adapt)
    }

    /// The grid with blocks sized for `size_for` seeds per block, judged against the target
    /// `per_block` (they differ when an unevenly filled grid is resized).
    fn build_sized(xyz: &[Vec3], bounds: Aabb, per_block: f64, size_for: f64, adapt: bool) -> Grid {
        let n = xyz.len().max(1) as f64;
        let mut g = Self::blocks(bounds, n, size_for);
        // (No per-seed array of block indices: each is computed twice, in the count and in the
        // scatter, so that the peak memory of the build is the grid's own arrays and the
        // caller's points — it sets the peak RSS of large summaries.)
        let mut count = g.counts(xyz);
        let crowd = crowd_of(&count, n);
        let adapt = adapt && xyz.len() > 4 * KD_LEAF;
        let uneven = adapt && crowd > UNEVEN_THRESHOLD * (1.0 + per_block);
        if uneven && size_for == per_block {
            // Seeds fill part of the box: `crowd − 1` estimates the seeds per block where they
            // are. Blocks shrink by `(crowd − 1) / (UNEVEN_FILL · target)` (never grow; within
            // the memory cap): smaller blocks for the dense part, the far tree for the cells
            // that reach into the empty part.
            let size_for = (UNEVEN_FILL * per_block * per_block / (crowd - 1.0))
                .clamp(1.0 / MAX_BLOCKS_PER_SEED, per_block);
            let unbalanced = CLUSTER_THRESHOLD * per_block.max(1.0);
            // Unbalanced at the mean density: the k-d tree, unless the seeds only fill part of
            // the box and are balanced at the density where they are (a survey padded to a
            // cube: the SDSS sample in its cube has `Σ c_b² / n` = 31 at the mean density,
            // 12.7 on the resized blocks; a tight cluster stays unbalanced on any grid).
            if crowd > unbalanced && Self::blocks(bounds, n, size_for).crowd(xyz) > unbalanced {
                return Self::clustered(xyz, bounds);
            }
            return Self::build_sized(xyz, bounds, per_block, size_for, false).with_far_tree();
        }
        // Exclusive prefix sums in `count[1..]`, shifted: `count[b + 1]` is the fill position
        // of block `b`, and after the scatter it is block `b`'s end, i.e. `start[b + 1]`.
        let mut total = 0u32;
        for c in count.iter_mut().skip(1) {
            let x = *c;
            *c = total;
            total += x;
        }
        let mut pts = vec![[0.0; 3]; xyz.len()];
        let mut ids = vec![0u32; xyz.len()];
        let mut pos_of = vec![0u32; xyz.len()];
        for (i, p) in xyz.iter().enumerate() {
            let b = g.block_index(&g.block_of(p));
            let k = count[b + 1] as usize;
            count[b + 1] += 1;
            pts[k] = *p;
            ids[k] = i as u32;
            pos_of[i] = k as u32;
        }
        g.start = count;
        g.pts = pts;
        g.ids = ids;
        g.pos_of = pos_of;
        g
    }

    /// The empty grid of `bounds` with blocks sized for `size_for` of `n` seeds per block.
    fn blocks(bounds: Aabb, n: f64, size_for: f64) -> Grid {
        let size = bounds.size();
        let b = (bounds.volume() * size_for / n).cbrt();
        let nb: [usize; 3] = std::array::from_fn(|k| {
            ((size[k] / b).round() as usize).clamp(1, GRID_MAX_BLOCKS_PER_AXIS)
        });
        Grid {
            bounds,
            nb,
            bw: std::array::from_fn(|k| size[k] / nb[k] as f64),
            inv_bw: std::array::from_fn(|k| nb[k] as f64 / size[k]),
            start: Vec::new(),
            pts: Vec::new(),
            ids: Vec::new(),
            pos_of: Vec::new(),
            tree: None,
            far: None,
        }
    }

    /// Seeds per block, shifted by one (`count[b + 1]` for block `b`; `count[0] = 0`).
    fn counts(&self, xyz: &[Vec3]) -> Vec<u32> {
        let mut count = vec![0u32; self.nb[0] * self.nb[1] * self.nb[2] + 1];
        for p in xyz {
            count[self.block_index(&self.block_of(p)) + 1] += 1;
        }
        count
    }

    /// `Σ c_b² / n` of `xyz` on these blocks: the mean number of seeds sharing a seed's block.
    fn crowd(&self, xyz: &[Vec3]) -> f64 {
        crowd_of(&self.counts(xyz), xyz.len().max(1) as f64)
    }

    /// The single-block grid of clustered seeds, ordered by a k-d tree (chosen by
    /// [`Grid::with_density`] when the blocks are unbalanced; public for tests and benchmarks
    /// that compare the two searches).
    pub fn clustered(xyz: &[Vec3], bounds: Aabb) -> Grid {
        let size = bounds.size();
        let mut order: Vec<u32> = (0..xyz.len() as u32).collect();
        let tree = KdTree::build(xyz, &mut order);
        let mut pos_of = vec![0u32; xyz.len()];
        for (k, &i) in order.iter().enumerate() {
            pos_of[i as usize] = k as u32;
        }
        Grid {
            bounds,
            nb: [1; 3],
            bw: size,
            inv_bw: std::array::from_fn(|k| 1.0 / size[k]),
            start: vec![0, xyz.len() as u32],
            pts: order.iter().map(|&i| xyz[i as usize]).collect(),
            ids: order,
            pos_of,
            tree: Some(tree),
            far: None,
        }
    }

    /// Adds the k-d tree for far searches (see [`Grid::far`]).
    fn with_far_tree(mut self) -> Grid {
        self.far = Some(KdTree::over_grid(&self.pts));
        self
    }

    /// Block coordinates of a point (clamped into the grid).
    #[inline]
    pub fn block_of(&self, p: &Vec3) -> [usize; 3] {
        std::array::from_fn(|k| {
            let t = ((p[k] - self.bounds.lo[k]) * self.inv_bw[k]).floor();
            if t <= 0.0 {
                0
            } else {
                (t as usize).min(self.nb[k] - 1)
            }
        })
    }

    /// Linear index of block coordinates.
    #[inline]
    pub fn block_index(&self, b: &[usize; 3]) -> usize {
        (b[0] * self.nb[1] + b[1]) * self.nb[2] + b[2]
    }

    /// Range of `pts` indices in a block.
    #[inline]
    pub fn block_range(&self, lin: usize) -> std::ops::Range<usize> {
        self.start[lin] as usize..self.start[lin + 1] as usize
    }

    /// Lower corner of block `b` along axis `k` (`lo + b·bw`).
    #[inline]
    pub fn block_lo(&self, k: usize, b: i64) -> f64 {
        self.bounds.lo[k] + b as f64 * self.bw[k]
    }

    /// Calls `f` with the `pts` range of every block that may hold a point `p` with
    /// `|u·p − off| ≤ half` (a slab around a plane: `u` a unit normal, `off` the offset): every
    /// such seed of the grid is in one of the ranges (some ranges hold seeds outside the slab).
    /// The blocks are taken by columns along the axis closest to `u`, each column's range
    /// widened by one block on either side (far above the rounding of the blocks' bounds and of
    /// the slab's range); a column whose range is not finite is taken whole. Work: the columns
    /// and the blocks near the slab, not the seeds elsewhere.
    pub fn for_each_block_near_plane(
        &self,
        u: &Vec3,
        off: f64,
        half: f64,
        mut f: impl FnMut(std::ops::Range<usize>),
    ) {
        let a = (0..3)
            .max_by(|&i, &j| u[i].abs().total_cmp(&u[j].abs()))
            .unwrap_or(0);
        let (b, c) = ((a + 1) % 3, (a + 2) % 3);
        let ua = u[a];
        for jb in 0..self.nb[b] {
            let (lb, hb) = (self.block_lo(b, jb as i64), self.block_lo(b, jb as i64 + 1));
            for jc in 0..self.nb[c] {
                let (lc, hc) = (self.block_lo(c, jc as i64), self.block_lo(c, jc as i64 + 1));
                // The range of u_b x_b + u_c x_c over the column's cross-section.
                let (rb0, rb1) = (u[b] * lb, u[b] * hb);
                let (rc0, rc1) = (u[c] * lc, u[c] * hc);
                let rmin = rb0.min(rb1) + rc0.min(rc1);
                let rmax = rb0.max(rb1) + rc0.max(rc1);
                // u_a x_a ∈ [off − half − rmax, off + half − rmin].
                let (e0, e1) = ((off - half - rmax) / ua, (off + half - rmin) / ua);
                let (xlo, xhi) = (e0.min(e1), e0.max(e1));
                let n = self.nb[a] as i64;
                let (ja, jz) = if xlo.is_finite() && xhi.is_finite() {
                    let t0 = ((xlo - self.bounds.lo[a]) * self.inv_bw[a]).floor() - 1.0;
                    let t1 = ((xhi - self.bounds.lo[a]) * self.inv_bw[a]).floor() + 1.0;
                    if t1 < 0.0 || t0 >= n as f64 {
                        continue;
                    }
                    ((t0.max(0.0)) as i64, (t1 as i64).min(n - 1))
                } else {
                    (0, n - 1)
                };
                for ja in ja..=jz {
                    let mut blk = [0usize; 3];
                    blk[a] = ja as usize;
                    blk[b] = jb;
                    blk[c] = jc;
                    let r = self.block_range(self.block_index(&blk));
                    if !r.is_empty() {
                        f(r);
                    }
                }
            }
        }
    }

    /// An upper bound on the distance from `z` (anywhere) to its nearest seed of the grid: the
    /// distance to the nearest seed of the first non-empty Chebyshev ring of blocks around the
    /// block of `z` (clamped into the grid) and of the ring after it (the distance to some
    /// seed, so never below the nearest's). Infinite without seeds.
    pub fn seed_distance_bound(&self, z: &Vec3) -> f64 {
        let c = self.block_of(z);
        let n = self.nb.iter().copied().max().unwrap_or(1) as i64;
        let mut best = f64::INFINITY;
        let mut last = n;
        let mut ring = 0i64;
        while ring <= last {
            let lo: [i64; 3] = std::array::from_fn(|k| (c[k] as i64 - ring).max(0));
            let hi: [i64; 3] =
                std::array::from_fn(|k| (c[k] as i64 + ring).min(self.nb[k] as i64 - 1));
            for i in lo[0]..=hi[0] {
                for j in lo[1]..=hi[1] {
                    for k in lo[2]..=hi[2] {
                        let d = [i - c[0] as i64, j - c[1] as i64, k - c[2] as i64];
                        if d.iter().map(|v| v.abs()).max() != Some(ring) {
                            continue;
                        }
                        let lin = self.block_index(&[i as usize, j as usize, k as usize]);
                        for q in &self.pts[self.block_range(lin)] {
                            let e = [q[0] - z[0], q[1] - z[1], q[2] - z[2]];
                            best = best.min(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
                        }
                    }
                }
            }
            if best.is_finite() && last == n {
                last = ring + 1;
            }
            ring += 1;
        }
        best.sqrt()
    }

    /// Bytes of heap memory held by the grid.
    pub fn heap_bytes(&self) -> usize {
        self.start.capacity() * 4
            + self.pts.capacity() * 24
            + self.ids.capacity() * 4
            + self.pos_of.capacity() * 4
            + self.tree.as_ref().map_or(0, KdTree::heap_bytes)
            + self.far.as_ref().map_or(0, KdTree::heap_bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seeds::SeedSet;

    /// The blocks near a plane hold every seed of its slab (planes along and across the axes,
    /// on block boundaries and outside the box), and few of the others.
    #[test]
    fn blocks_near_plane_hold_the_slab() {
        let b = Aabb::new([-1.0, 2.0, 0.5], [4.0, 5.0, 3.5]);
        let s = SeedSet::poisson(4000, &b, 8).unwrap();
        let g = Grid::new(&s.xyz, b);
        let unit = |n: [f64; 3]| {
            let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            [n[0] / l, n[1] / l, n[2] / l]
        };
        for (n, off, half) in [
            ([0.0, 0.0, 1.0], 2.0, 0.3),
            ([0.0, 0.0, 1.0], g.block_lo(2, 3), 0.0),
            ([1.0, 0.0, 0.0], g.block_lo(0, 2), g.bw[0]),
            ([0.3, -0.5, 0.8], 1.0, 0.7),
            ([-1.0, 1.0, 1.0], 2.0, 0.05),
            ([0.0, 1.0, 0.0], 9.0, 1.0),
            ([0.0, -1.0, 1e-3], -2.0, 0.5),
        ] {
            let u = unit(n);
            let mut seen = vec![false; g.pts.len()];
            g.for_each_block_near_plane(&u, off, half, |r| {
                for k in r {
                    assert!(!seen[k], "a block twice");
                    seen[k] = true;
                }
            });
            let mut inside = 0;
            for (k, p) in g.pts.iter().enumerate() {
                let h = u[0] * p[0] + u[1] * p[1] + u[2] * p[2] - off;
                if h.abs() <= half {
                    inside += 1;
                    assert!(seen[k], "{n:?} {off}: seed {k} at {h}");
                }
            }
            let taken = seen.iter().filter(|&&x| x).count();
            assert!(taken <= inside + 1500, "{n:?}: {taken} for {inside}");
        }
    }

    #[test]
    fn grid_is_a_permutation_sorted_by_block() {
        let b = Aabb::new([0.0; 3], [3.0, 2.0, 1.0]);
        let s = SeedSet::poisson(1000, &b, 3).unwrap();
        let g = Grid::new(&s.xyz, b);
        let mut seen = vec![false; 1000];
        for lin in 0..g.nb[0] * g.nb[1] * g.nb[2] {
            for k in g.block_range(lin) {
                let p = g.pts[k];
                assert_eq!(g.block_index(&g.block_of(&p)), lin);
                assert_eq!(s.xyz[g.ids[k] as usize], p);
                assert_eq!(g.pos_of[g.ids[k] as usize] as usize, k);
                seen[g.ids[k] as usize] = true;
            }
        }
        assert!(seen.iter().all(|&x| x));
        let blocks = (g.nb[0] * g.nb[1] * g.nb[2]) as f64;
        assert!((1000.0 / blocks - GRID_SEEDS_PER_BLOCK).abs() < 1.5);
    }
}
