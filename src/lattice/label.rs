//! Nearest-seed labelling of lattice points: the heart of the paper's method.
//!
//! **Rule.** A point `x` gets the id of the seed `q` minimising `|x − q|²` *exactly* (for the
//! `f64` numbers `x` and `q` as given); among exactly equidistant seeds the smallest id wins. The
//! label of a point strictly inside an exact Voronoi cell is therefore that cell's seed, and a
//! point exactly on a face gets the smaller of the two ids — every point gets one well-defined
//! answer, whatever the thread count or traversal order.
//!
//! **Algorithm.** Points are processed in *tiles* (small boxes of nearby points). For a tile
//! with bounding box `B`, any seed `p` gives the bound `U = max_{x∈B} |x − p|` on the nearest
//! distance of every point of the tile, so the nearest seed of each point (and every seed tied
//! with it) lies among the seeds `q` with `min_{x∈B} |x − q| ≤ U`. The bound is tightened over
//! those candidates (`U ← min_q max_{x∈B} |x − q|`) and the list filtered again; typically a
//! few dozen seeds remain for a tile of hundreds of points. Each point then scans the
//! candidates in `f64`; when the two best squared distances are closer than their certified
//! rounding bound ([`crate::geom::predicates::cmp_dist2_filtered`]) the exact predicate
//! ([`crate::geom::predicates::cmp_dist2_exact`]) decides. The seeds are held in the project's
//! cell-sorted grid ([`crate::seeds::grid::Grid`]); periodic domains search periodic images.

use crate::cells::{Domain, Tessellation};
use crate::error::{Error, Result};
use crate::geom::predicates::{cmp_dist2_exact, cmp_dist2_filtered, U};
use crate::geom::{Aabb, Vec3};
use crate::seeds::grid::Grid;
use std::cmp::Ordering;

/// Label of a point that is not labelled (outside the analysed box).
pub const NO_LABEL: u32 = u32::MAX;

/// Width of a tile in seed spacings (see [`Labeller::tile_points`]).
const TILE_SPACINGS: f64 = 1.0;

/// Seeds per block of the labeller's grid (fewer than the engine's: tiles gather by boxes).
const LABEL_GRID_SEEDS_PER_BLOCK: f64 = 1.0;

/// The nearest-seed oracle over a seed set (see the module docs for the rule).
#[derive(Debug, Clone)]
pub struct Labeller {
    grid: Grid,
    periodic: bool,
    period: Vec3,
    /// Absolute error bound on the `f64` coordinates of periodic images (0 for walls).
    image_err: f64,
}

/// Candidate seeds of one tile, as structure of arrays.
#[derive(Debug, Default, Clone)]
pub struct TileScratch {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    id: Vec<u32>,
    /// Grid position of the seed (for its exact coordinates) and its image shift.
    pos: Vec<u32>,
    shift: Vec<[i32; 3]>,
    d2: Vec<f64>,
    lo_d2: Vec<f64>,
    hi_d2: Vec<f64>,
    /// Number of candidates of the last tile.
    pub last_candidates: usize,
}

impl Labeller {
    /// A labeller of `seeds` in `domain` (periodic domains search images).
    ///
    /// # Errors
    /// Fewer than one seed.
    pub fn new(seeds: &[Vec3], domain: &Domain) -> Result<Labeller> {
        if seeds.is_empty() {
            return Err(Error::TooFewSeeds { needed: 1, got: 0 });
        }
        let grid = Grid::with_density(seeds, domain.bounds, LABEL_GRID_SEEDS_PER_BLOCK);
        let period = domain.period();
        let scale = domain
            .bounds
            .lo
            .iter()
            .chain(domain.bounds.hi.iter())
            .fold(0.0f64, |m, x| m.max(x.abs()));
        Ok(Labeller {
            grid,
            periodic: domain.periodic,
            period,
            // |q + s·L| ≤ 3·scale for |s| ≤ 1; one rounding of the sum (the product s·L is
            // exact for |s| = 1) — doubled for margin.
            image_err: if domain.periodic {
                2.0 * U * 3.0 * scale
            } else {
                0.0
            },
        })
    }

    /// The labeller of a tessellation's seeds and domain.
    ///
    /// # Errors
    /// As [`Labeller::new`].
    pub fn from_tessellation(t: &Tessellation) -> Result<Labeller> {
        let seeds: Vec<Vec3> = (0..t.len() as u32).map(|i| t.seed(i)).collect();
        Labeller::new(&seeds, t.domain())
    }

    /// Mean seed spacing `(V/n)^{1/3}` of the domain.
    pub fn spacing(&self) -> f64 {
        (self.grid.bounds.volume() / self.len() as f64).cbrt()
    }

    /// Points per side of a tile for lattice spacing `delta`: a tile about one seed spacing
    /// wide (then a few dozen seeds are candidates), between 1 and `max`.
    pub fn tile_points(&self, delta: f64, max: usize) -> usize {
        ((TILE_SPACINGS * self.spacing() / delta) as usize).clamp(1, max)
    }

    /// Number of seeds.
    pub fn len(&self) -> usize {
        self.grid.ids.len()
    }

    /// Whether there are no seeds (never for a constructed labeller).
    pub fn is_empty(&self) -> bool {
        self.grid.ids.is_empty()
    }

    /// Position of seed `id`.
    pub fn seed(&self, id: u32) -> Vec3 {
        self.grid.pts[self.grid.pos_of[id as usize] as usize]
    }

    /// Heap bytes held (seed grid).
    pub fn heap_bytes(&self) -> usize {
        self.grid.heap_bytes()
    }

    /// Visits every seed image within the blocks overlapping `[lo − r, hi + r]`: `f(grid
    /// position, shift)`.
    fn for_blocks(&self, b: &Aabb, r: f64, mut f: impl FnMut(usize, [i32; 3])) {
        let g = &self.grid;
        let mut rng = [(0i64, 0i64); 3];
        for (k, rk) in rng.iter_mut().enumerate() {
            let w = g.bw[k];
            let lo = ((b.lo[k] - r - g.bounds.lo[k]) / w).floor() as i64;
            let hi = ((b.hi[k] + r - g.bounds.lo[k]) / w).floor() as i64;
            let nb = g.nb[k] as i64;
            *rk = if self.periodic {
                // At most one image on each side (a tile and its reach are smaller than a period
                // in practice; larger reaches are clamped to one full period of images).
                (lo.max(-nb), hi.min(2 * nb - 1))
            } else {
                (lo.clamp(0, nb - 1), hi.clamp(0, nb - 1))
            };
        }
        for bx in rng[0].0..=rng[0].1 {
            for by in rng[1].0..=rng[1].1 {
                for bz in rng[2].0..=rng[2].1 {
                    let bb = [bx, by, bz];
                    let mut shift = [0i32; 3];
                    let mut idx = [0usize; 3];
                    for k in 0..3 {
                        let nb = g.nb[k] as i64;
                        shift[k] = bb[k].div_euclid(nb) as i32;
                        idx[k] = bb[k].rem_euclid(nb) as usize;
                    }
                    let lin = g.block_index(&idx);
                    for pos in g.block_range(lin) {
                        f(pos, shift);
                    }
                }
            }
        }
    }

    #[inline]
    fn image(&self, pos: usize, s: [i32; 3]) -> Vec3 {
        let p = self.grid.pts[pos];
        if s == [0; 3] {
            p
        } else {
            std::array::from_fn(|k| p[k] + s[k] as f64 * self.period[k])
        }
    }

    /// Fills `sc` with the candidate seeds of the tile with bounding box `b`.
    pub fn tile_candidates(&self, b: &Aabb, sc: &mut TileScratch) {
        let c = b.center();
        // A first seed near the centre: grow the search until one is found.
        let g = &self.grid;
        let bw = g.bw[0].max(g.bw[1]).max(g.bw[2]);
        let mut r = 0.0;
        let mut best = f64::INFINITY;
        let mut best_hi = f64::INFINITY;
        let cb = Aabb::new(c, c);
        loop {
            self.for_blocks(&cb, r, |pos, s| {
                let q = self.image(pos, s);
                let d = dist2(&c, &q);
                if d < best {
                    best = d;
                    best_hi = max_dist2(&q, b);
                }
            });
            if best.is_finite() || r > 4.0 * self.max_extent() {
                break;
            }
            r = if r == 0.0 { bw } else { 2.0 * r };
        }
        let slack = 1.0 + 1e-9;
        let mut u2 = best_hi * slack + self.image_err_sq(b);
        sc.x.clear();
        sc.y.clear();
        sc.z.clear();
        sc.id.clear();
        sc.pos.clear();
        sc.shift.clear();
        sc.lo_d2.clear();
        sc.hi_d2.clear();
        let reach = u2.sqrt();
        self.for_blocks(b, reach, |pos, s| {
            let q = self.image(pos, s);
            let lo = min_dist2(&q, b);
            if lo <= u2 {
                let hi = max_dist2(&q, b);
                sc.x.push(q[0]);
                sc.y.push(q[1]);
                sc.z.push(q[2]);
                sc.id.push(self.grid.ids[pos]);
                sc.pos.push(pos as u32);
                sc.shift.push(s);
                sc.lo_d2.push(lo);
                sc.hi_d2.push(hi);
            }
        });
        // Tighten the bound over the candidates and drop those that cannot be nearest.
        let tight = sc.hi_d2.iter().copied().fold(f64::INFINITY, f64::min);
        u2 = u2.min(tight * slack + self.image_err_sq(b));
        let mut w = 0;
        for i in 0..sc.id.len() {
            if sc.lo_d2[i] <= u2 {
                sc.x[w] = sc.x[i];
                sc.y[w] = sc.y[i];
                sc.z[w] = sc.z[i];
                sc.id[w] = sc.id[i];
                sc.pos[w] = sc.pos[i];
                sc.shift[w] = sc.shift[i];
                w += 1;
            }
        }
        for v in [&mut sc.x, &mut sc.y, &mut sc.z] {
            v.truncate(w);
        }
        sc.id.truncate(w);
        sc.pos.truncate(w);
        sc.shift.truncate(w);
        sc.d2.resize(w, 0.0);
        sc.last_candidates = w;
    }

    fn max_extent(&self) -> f64 {
        let s = self.grid.bounds.size();
        s[0].max(s[1]).max(s[2])
    }

    /// Extra slack for the rounding of image coordinates and box distances (absolute, squared
    /// units).
    fn image_err_sq(&self, b: &Aabb) -> f64 {
        if self.image_err == 0.0 {
            0.0
        } else {
            let ext = self.max_extent() + b.size().iter().fold(0.0f64, |m, x| m.max(*x));
            4.0 * self.image_err * ext
        }
    }

    /// The label of point `x` among the candidates in `sc` (filled for a tile containing `x`).
    #[inline]
    pub fn label_with(&self, x: &Vec3, sc: &mut TileScratch) -> u32 {
        let n = sc.id.len();
        let (px, py, pz) = (x[0], x[1], x[2]);
        let mut best = f64::INFINITY;
        let mut bi = 0usize;
        for j in 0..n {
            let dx = px - sc.x[j];
            let dy = py - sc.y[j];
            let dz = pz - sc.z[j];
            let d = dx * dx + dy * dy + dz * dz;
            sc.d2[j] = d;
            if d < best {
                best = d;
                bi = j;
            }
        }
        // Any other candidate the filter cannot separate from the best goes to the exact test.
        let e = self.image_err;
        let mut win = bi;
        for j in 0..n {
            if j == bi {
                continue;
            }
            if cmp_dist2_filtered(best, sc.d2[j], e) != Some(Ordering::Less) {
                win = self.exact_min(x, sc, win, j);
            }
        }
        sc.id[win]
    }

    /// The smaller of candidates `a` and `b` by (exact squared distance, id).
    fn exact_min(&self, x: &Vec3, sc: &TileScratch, a: usize, b: usize) -> usize {
        let pa = self.grid.pts[sc.pos[a] as usize];
        let pb = self.grid.pts[sc.pos[b] as usize];
        match cmp_dist2_exact(x, &pa, sc.shift[a], &pb, sc.shift[b], &self.period) {
            Ordering::Less => a,
            Ordering::Greater => b,
            Ordering::Equal => {
                if sc.id[b] < sc.id[a] {
                    b
                } else {
                    a
                }
            }
        }
    }

    /// The label of one point (its own one-point tile; for tests and sparse queries).
    pub fn label(&self, x: &Vec3) -> u32 {
        let mut sc = TileScratch::default();
        self.tile_candidates(&Aabb::new(*x, *x), &mut sc);
        self.label_with(x, &mut sc)
    }

    /// The label by brute force over every seed (and, periodic, its 27 images), without tiles
    /// or grid: the reference the tests compare with. The `f64` distances select the seeds the
    /// filter cannot separate from the best; the exact rule decides among those.
    pub fn label_brute_force(&self, x: &Vec3) -> u32 {
        let shifts: Vec<[i32; 3]> = if self.periodic {
            (0..27)
                .map(|i| [i / 9 - 1, (i / 3) % 3 - 1, i % 3 - 1])
                .collect()
        } else {
            vec![[0; 3]]
        };
        let mut all: Vec<(usize, [i32; 3], f64)> = Vec::new();
        for pos in 0..self.grid.pts.len() {
            for &s in &shifts {
                all.push((pos, s, dist2(x, &self.image(pos, s))));
            }
        }
        let best = all.iter().map(|c| c.2).fold(f64::INFINITY, f64::min);
        let mut win: Option<(usize, [i32; 3])> = None;
        for &(pos, s, d) in &all {
            if cmp_dist2_filtered(best, d, self.image_err) == Some(Ordering::Less) {
                continue;
            }
            win = Some(match win {
                None => (pos, s),
                Some((bp, bs)) => {
                    let o = cmp_dist2_exact(
                        x,
                        &self.grid.pts[pos],
                        s,
                        &self.grid.pts[bp],
                        bs,
                        &self.period,
                    );
                    let better = match o {
                        Ordering::Less => true,
                        Ordering::Greater => false,
                        Ordering::Equal => self.grid.ids[pos] < self.grid.ids[bp],
                    };
                    if better {
                        (pos, s)
                    } else {
                        (bp, bs)
                    }
                }
            });
        }
        win.map(|(p, _)| self.grid.ids[p]).unwrap_or(NO_LABEL)
    }
}

#[inline]
fn dist2(a: &Vec3, b: &Vec3) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}

/// Squared distance from `q` to the nearest point of box `b` (rounded down slightly so that the
/// candidate test stays conservative).
#[inline]
fn min_dist2(q: &Vec3, b: &Aabb) -> f64 {
    let mut s = 0.0;
    for ((&x, &lo), &hi) in q.iter().zip(&b.lo).zip(&b.hi) {
        let d = if x < lo {
            lo - x
        } else if x > hi {
            x - hi
        } else {
            0.0
        };
        s += d * d;
    }
    s * (1.0 - 8.0 * U)
}

/// Squared distance from `q` to the farthest corner of box `b` (rounded up slightly).
#[inline]
fn max_dist2(q: &Vec3, b: &Aabb) -> f64 {
    let mut s = 0.0;
    for ((&x, &lo), &hi) in q.iter().zip(&b.lo).zip(&b.hi) {
        let d = (x - lo).abs().max((hi - x).abs());
        s += d * d;
    }
    s * (1.0 + 8.0 * U)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seeds::SeedSet;

    #[test]
    fn tile_labels_equal_brute_force() {
        for periodic in [false, true] {
            let d = if periodic {
                Domain::periodic([0.0; 3], [1.0; 3])
            } else {
                Domain::cube(1.0)
            };
            let s = SeedSet::poisson(300, &d.bounds, 9).unwrap();
            let l = Labeller::new(&s.xyz, &d).unwrap();
            let mut sc = TileScratch::default();
            let b = Aabb::new([0.1, 0.2, 0.0], [0.3, 0.35, 0.12]);
            l.tile_candidates(&b, &mut sc);
            assert!(sc.last_candidates < 300);
            for i in 0..6 {
                for j in 0..6 {
                    for k in 0..6 {
                        let x = [
                            0.1 + 0.04 * i as f64,
                            0.2 + 0.03 * j as f64,
                            0.024 * k as f64,
                        ];
                        assert_eq!(l.label_with(&x, &mut sc), l.label_brute_force(&x));
                    }
                }
            }
        }
    }
}
