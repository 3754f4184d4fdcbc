//! The cell-sorted uniform grid of buckets used for neighbour search.
//!
//! Seeds are counting-sorted by block (CSR: `start[b]..start[b+1]` indexes `pts`/`ids`), and their
//! coordinates are copied in block order, so a shell search reads contiguous memory (the layout
//! that made the grid 6–8× faster than a scattered one in the ECOSYSTEM measurements).
//! Memory: 24 B (coordinates) + 8 B (ids, inverse) + ~2 B (block starts) per seed.
//!
//! Strongly clustered seeds overfill the blocks (which are sized by the *mean* density), and a
//! cell's candidates become every seed of its crowded block: quadratic. When the blocks are
//! unbalanced ([`CLUSTER_THRESHOLD`]), the grid is one block and the seeds are ordered by a k-d
//! tree instead ([`KdTree`], leaves of at most [`KD_LEAF`] seeds, tight bounding boxes), which the
//! builder searches nearest-first: time per cell then follows the local density.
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
/// about `1 + 1/target` times).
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
        let size = bounds.size();
        let n = xyz.len().max(1) as f64;
        let b = (bounds.volume() * size_for / n).cbrt();
        let nb: [usize; 3] = std::array::from_fn(|k| {
            ((size[k] / b).round() as usize).clamp(1, GRID_MAX_BLOCKS_PER_AXIS)
        });
        let bw: Vec3 = std::array::from_fn(|k| size[k] / nb[k] as f64);
        let inv_bw: Vec3 = std::array::from_fn(|k| nb[k] as f64 / size[k]);
        let mut g = Grid {
            bounds,
            nb,
            bw,
            inv_bw,
            start: Vec::new(),
            pts: Vec::new(),
            ids: Vec::new(),
            pos_of: Vec::new(),
            tree: None,
            far: None,
        };
        let nblocks = nb[0] * nb[1] * nb[2];
        // (No per-seed array of block indices: each is computed twice, in the count and in the
        // scatter, so that the peak memory of the build is the grid's own arrays and the
        // caller's points — it sets the peak RSS of large summaries.)
        let mut count = vec![0u32; nblocks + 1];
        for p in xyz {
            count[g.block_index(&g.block_of(p)) + 1] += 1;
        }
        let crowd: f64 = count.iter().map(|&c| c as f64 * c as f64).sum::<f64>() / n;
        let adapt = adapt && xyz.len() > 4 * KD_LEAF;
        if adapt && crowd > CLUSTER_THRESHOLD * per_block.max(1.0) {
            return Self::clustered(xyz, bounds);
        }
        let uneven = adapt && crowd > UNEVEN_THRESHOLD * (1.0 + per_block);
        if uneven && size_for == per_block {
            // Seeds fill part of the box: `crowd − 1` estimates the seeds per block where they
            // are. Blocks shrink by `(crowd − 1) / (UNEVEN_FILL · target)` (never grow; within
            // the memory cap): smaller blocks for the dense part, the far tree for the cells
            // that reach into the empty part.
            let size_for = (UNEVEN_FILL * per_block * per_block / (crowd - 1.0))
                .clamp(1.0 / MAX_BLOCKS_PER_SEED, per_block);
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
