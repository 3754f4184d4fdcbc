//! Which cells may meet a plane, from the seeds near the plane, before any clipping
//! (crate-internal; plane sections of few planes outside periodic domains).
//!
//! A point `x` of the cell of seed `p` is at least as close to `p` as to any other seed:
//! `|x − p| = D(x)`, the distance from `x` to the nearest seed. [`PlaneReach`] holds, on a
//! square lattice of points `z` of spacing `δ` on the plane (covering the plane's part in the
//! box), an upper bound `D̂(z) ≥ D(z)`: the distance to the nearest seed within `R` of `z`
//! (when there is none: for the points near the box, the distance to a seed found on the grid,
//! [`crate::seeds::grid::Grid::seed_distance_bound`]; ∞ elsewhere). Every point `x` of the plane
//! in the box is within `ρ = δ/√2` of a lattice point `z`, so if `x` lies in the cell of `p`,
//!
//! `|z − p| ≤ |x − p| + ρ = D(x) + ρ ≤ D(z) + 2ρ ≤ D̂(z) + 2ρ`,
//!
//! and `|z − p| ≤ r + ρ` when the cell lies within `r` of `p`. A cell none of whose nearby
//! lattice points passes the test does not meet the plane: it needs no clipping (it has no
//! polygon). The pre-clip radius bound (`cells/reach.rs`) is a maximum over grid blocks; this
//! test follows the nearest-seed distance along the plane itself, so it rejects about half of
//! the cells that bound keeps near a plane (those whose cells end short of it).
//!
//! The same numbers bound the plane's slab ([`PlaneReach::slab`]): the largest `D̂ + 2ρ + ε`
//! over the lattice points near the box bounds `D(x)` on the plane in the box, so only the seeds
//! within it of the plane may have a cell meeting the plane. Few-plane sections clip only the
//! seeds of the slabs that pass the test (`sections::plane::slab_candidates`), found from the
//! grid's blocks near the planes: no work at all for the cells elsewhere, and no pre-clip bound.
//!
//! Rounding: the lattice frame (unit normal, in-plane basis, origin) is computed in `f64`, so
//! the lattice lies on a plane within ~10⁻¹⁶ rad and ~10⁻¹³ of the exact one over the box, and
//! the distances are computed to ~10⁻¹⁵ L²/s (`L` the largest coordinate of the box, `s` the
//! mean seed spacing; no test when `L > 10⁵ s`); every comparison is enlarged by
//! `ε = 10⁻⁸(1 + L) + 10⁻³ s`, far above all of it, and the stored bounds are rounded up to
//! `f32`. The test only skips cells a later exact computation would give no
//! polygon for, so a bound that is too large costs time, never a result.

use crate::cells::Tessellation;
use crate::geom::{dot, Vec3};

use super::plane::{basis, Plane};

/// Lattice spacing and seed search radius, in units of the mean seed spacing `(V/n)^(1/3)`.
const SPACING: f64 = 0.2;
const SEARCH: f64 = 1.6;
/// Largest lattice (points) built per plane (beyond: no test, every cell is kept).
const MAX_POINTS: usize = 1 << 22;

/// Nearest-seed distance bounds on a lattice on one plane: see the module docs.
#[derive(Debug)]
pub(crate) struct PlaneReach {
    /// Origin (a point of the plane) and orthonormal frame: `u` the unit normal.
    o: Vec3,
    e1: Vec3,
    e2: Vec3,
    u: Vec3,
    delta: f64,
    /// Lattice index ranges: point `(i, j)` is `o + iδ e1 + jδ e2`, `i0 ≤ i < i0 + ni`.
    i0: i64,
    j0: i64,
    ni: usize,
    nj: usize,
    /// Per point (`(i − i0)·nj + (j − j0)`): `(D̂ + 2ρ + ε)²` rounded up (∞: no seed found).
    thr: Vec<f32>,
    /// `ρ + ε`: the reach added to a cell's radius.
    slack: f64,
    /// The slab's half-width ([`PlaneReach::slab`]).
    far: Option<f64>,
    /// The plane's offset along `u` (`o = u·off`).
    off: f64,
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

impl PlaneReach {
    /// The bounds for plane `pl` of `t` (walls, identity frame), or `None` when the lattice
    /// would be too large or the numbers are not finite.
    pub(crate) fn new(t: &Tessellation, pl: &Plane) -> Option<PlaneReach> {
        let b = t.domain().bounds;
        let n = t.len();
        let vol = b.volume();
        if n == 0 || !vol.is_finite() || vol <= 0.0 {
            return None;
        }
        let s = (vol / n as f64).cbrt();
        let delta = SPACING * s;
        let big_r = SEARCH * s;
        let u = pl.unit_normal();
        let (e1, e2) = basis(&u);
        let off = pl.d / crate::geom::norm(&pl.n);
        let o: Vec3 = std::array::from_fn(|k| u[k] * off);
        let l = (0..3)
            .map(|k| b.lo[k].abs().max(b.hi[k].abs()))
            .fold(off.abs(), f64::max);
        // Coordinates far larger than the seed spacing: the distances' rounding (~10⁻¹⁵ L²/s)
        // would need a larger ε; no test.
        if !l.is_finite() || !s.is_finite() || l > 1e5 * s {
            return None;
        }
        let eps = 1e-8 * (1.0 + l) + 1e-3 * s;
        // The lattice covers the box's projection onto the plane (a point of the plane in the
        // box has its coordinates there), with a spare row on each side.
        let (mut amin, mut amax, mut bmin, mut bmax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for c in super::plane::corners(&b) {
            let w = crate::geom::sub(&c, &o);
            let (a, bb) = (dot(&w, &e1), dot(&w, &e2));
            amin = amin.min(a);
            amax = amax.max(a);
            bmin = bmin.min(bb);
            bmax = bmax.max(bb);
        }
        if ![amin, amax, bmin, bmax, delta, eps]
            .iter()
            .all(|v| v.is_finite())
            || delta <= 0.0
        {
            return None;
        }
        let i0 = (amin / delta).floor() as i64 - 1;
        let i1 = (amax / delta).ceil() as i64 + 1;
        let j0 = (bmin / delta).floor() as i64 - 1;
        let j1 = (bmax / delta).ceil() as i64 + 1;
        let ni = (i1 - i0 + 1) as usize;
        let nj = (j1 - j0 + 1) as usize;
        if ni.checked_mul(nj).is_none_or(|m| m > MAX_POINTS) {
            return None;
        }
        // Squared distance to the nearest seed within R (∞: none).
        let mut d2 = vec![f64::INFINITY; ni * nj];
        let rr0 = big_r * big_r;
        // The seeds within R of the plane, from the grid's blocks near it (the minimum does not
        // depend on the order); the slab's half-width is enlarged far above the rounding of `h`.
        t.for_each_seed_near_plane(&u, off, big_r + eps, |_, q| {
            let w = crate::geom::sub(q, &o);
            let h = dot(&w, &u);
            let hh = h * h;
            if hh.is_nan() || hh >= rr0 {
                return;
            }
            let (a, bb) = (dot(&w, &e1), dot(&w, &e2));
            let rr = rr0 - hh;
            let rad = rr.sqrt();
            let ia = (((a - rad) / delta).ceil() as i64).max(i0);
            let ib = (((a + rad) / delta).floor() as i64).min(i1);
            for i in ia..=ib {
                let dx = i as f64 * delta - a;
                let rem = rr - dx * dx;
                if rem < 0.0 {
                    continue;
                }
                let rj = rem.sqrt();
                let ja = (((bb - rj) / delta).ceil() as i64).max(j0);
                let jb = (((bb + rj) / delta).floor() as i64).min(j1);
                let row = (i - i0) as usize * nj;
                let base = hh + dx * dx;
                for j in ja..=jb {
                    let dy = j as f64 * delta - bb;
                    let v = base + dy * dy;
                    let cell = &mut d2[row + (j - j0) as usize];
                    if v < *cell {
                        *cell = v;
                    }
                }
            }
        });
        // The lattice points within δ of the box (per coordinate): the nearest lattice point to
        // a point `x` of the plane in the box is within `ρ < δ` of `x`, so it is one of them (the
        // margin `δ − ρ` is far above the rounding of `z`). Those without a seed within `R`
        // (near the box's edges, or in sparse regions) take the distance to a seed found on the
        // grid instead (any seed's distance bounds `D`).
        let mut near_box = vec![false; ni * nj];
        for i in 0..ni {
            let zi: Vec3 = std::array::from_fn(|k| o[k] + (i0 + i as i64) as f64 * delta * e1[k]);
            for j in 0..nj {
                let jd = (j0 + j as i64) as f64 * delta;
                let z: Vec3 = std::array::from_fn(|k| zi[k] + jd * e2[k]);
                if (0..3).all(|k| z[k] >= b.lo[k] - delta && z[k] <= b.hi[k] + delta) {
                    near_box[i * nj + j] = true;
                    if !d2[i * nj + j].is_finite() {
                        let d = t.seed_distance_bound(&z);
                        d2[i * nj + j] = d * d * (1.0 + 1e-12);
                    }
                }
            }
        }
        let two_rho = delta * std::f64::consts::SQRT_2;
        let thr: Vec<f32> = d2
            .iter()
            .map(|&v| {
                if v.is_finite() {
                    let t = v.sqrt() * (1.0 + 1e-12) + two_rho + eps;
                    f32_up(t * t * (1.0 + 1e-12))
                } else {
                    f32::INFINITY
                }
            })
            .collect();
        // The slab: the largest threshold over the lattice points near the box.
        let far = thr
            .iter()
            .zip(&near_box)
            .filter(|(_, &n)| n)
            .fold(0.0f64, |m, (&v, _)| m.max(v as f64))
            .sqrt()
            * (1.0 + 1e-12);
        Some(PlaneReach {
            o,
            e1,
            e2,
            u,
            off,
            delta,
            i0,
            j0,
            ni,
            nj,
            thr,
            slack: 0.5 * two_rho + eps,
            far: (far.is_finite() && far > 0.0).then_some(far),
        })
    }

    /// The slab of the cells that may meet the plane: a bound `W` with `D(x) + ρ + ε ≤ W` for
    /// every point `x` of the plane in the box (`W` is the largest `√thr` over the lattice
    /// points near the box, `√thr ≥ D̂(z) + 2ρ + ε ≥ D(x) + ρ + ε` for the lattice point `z`
    /// nearest `x`), so that the seed `p` of a cell meeting the plane at `x` has
    /// `|x − p| = D(x) ≤ W` and lies within `W` of the plane; `None` when the plane misses the
    /// box or a bound is not finite. The seeds farther from the plane need no
    /// clipping, and for the others [`PlaneReach::may_meet`] holds with `r = W` (the test needs
    /// `r` to bound `|x − p|` at the points `x` where the cell meets the plane only).
    pub(crate) fn slab(&self) -> Option<f64> {
        self.far
    }

    /// The signed distance of `p` from the plane in the lattice's frame (`(p − o)·u`: within
    /// rounding of the plane's, far below `ε`).
    pub(crate) fn height(&self, p: &Vec3) -> f64 {
        dot(&crate::geom::sub(p, &self.o), &self.u)
    }

    /// The plane's unit normal and offset in the lattice's frame (`o = u·off`).
    pub(crate) fn normal_offset(&self) -> (Vec3, f64) {
        (self.u, self.off)
    }

    /// Whether the cell of the seed at `p`, all of whose points lie within `r` of `p`, may meet
    /// the plane (`false`: certainly not; a NaN gives `true`).
    pub(crate) fn may_meet(&self, p: &Vec3, r: f64) -> bool {
        let w = crate::geom::sub(p, &self.o);
        let h = dot(&w, &self.u);
        let reach = r + self.slack;
        let rr = reach * reach - h * h;
        if rr < 0.0 {
            // Farther than its radius from every lattice point.
            return false;
        }
        if rr.is_nan() {
            return true;
        }
        let (a, b) = (dot(&w, &self.e1), dot(&w, &self.e2));
        let hh = h * h;
        let delta = self.delta;
        let rad = rr.sqrt();
        let i1 = self.i0 + self.ni as i64 - 1;
        let j1 = self.j0 + self.nj as i64 - 1;
        let ia = ((a - rad) / delta).floor() as i64;
        let ib = ((a + rad) / delta).ceil() as i64;
        if !(a.is_finite() && b.is_finite() && rad.is_finite()) {
            return true;
        }
        // First the lattice point nearest the seed's projection, which passes for most cells
        // that meet the plane (any lattice point that passes proves the answer `true`).
        let (ic, jc) = ((a / delta + 0.5) as i64, (b / delta + 0.5) as i64);
        if (self.i0..=i1).contains(&ic) && (self.j0..=j1).contains(&jc) {
            let (dx, dy) = (ic as f64 * delta - a, jc as f64 * delta - b);
            let t = self.thr[(ic - self.i0) as usize * self.nj + (jc - self.j0) as usize];
            if hh + dx * dx + dy * dy <= t as f64 {
                return true;
            }
        }
        for i in ia.max(self.i0)..=ib.min(i1) {
            let dx = i as f64 * delta - a;
            let rem = rr - dx * dx;
            if rem < 0.0 {
                continue;
            }
            let rj = rem.sqrt();
            let ja = (((b - rj) / delta).floor() as i64).max(self.j0);
            let jb = (((b + rj) / delta).ceil() as i64).min(j1);
            let row = &self.thr[(i - self.i0) as usize * self.nj..][..self.nj];
            let base = hh + dx * dx;
            for j in ja..=jb {
                let dy = j as f64 * delta - b;
                if base + dy * dy <= row[(j - self.j0) as usize] as f64 {
                    return true;
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prelude::*;
    use crate::sections::plane::{
        cell_radius, random_triples, section_cell_all, section_planes, PlaneScratch,
    };

    /// Every cell a plane cuts passes the test with its radius; the sections of few planes
    /// (which use it) are those of every finished cell; and it rejects cells the ball keeps.
    #[test]
    fn plane_reach_keeps_every_cut_cell() {
        for case in 0..3 {
            let inner = Domain::cube(12.0);
            let d = match case {
                0 => inner,
                1 => inner
                    .with_amplify(crate::cells::Amplify::volume(1.2))
                    .unwrap(),
                _ => Domain::walls([-3.0, 1.0, 2.0], [5.0, 9.0, 7.0]),
            };
            let seeds = SeedSet::poisson(1728, &d.bounds, 9 + case).unwrap();
            let t = Tessellation::new(seeds, d).unwrap();
            let b = t.domain().bounds;
            // Planes must cut the analysis box (the inner box under an amplify guard).
            let ab = crate::sections::plane::analysis_box(&t);
            let c: Vec3 = std::array::from_fn(|k| 0.5 * (b.lo[k] + b.hi[k]));
            let mut sets = vec![
                vec![Plane::axis(2, c[2]).unwrap()],
                vec![Plane::through([0.3, -0.5, 0.8], &c).unwrap()],
                vec![Plane::axis(0, ab.lo[0] + 0.01).unwrap()],
            ];
            sets.push(random_triples(1, &ab, 4).unwrap());
            let mut s = PlaneScratch::default();
            let mut rejected = 0usize;
            for planes in &sets {
                let got = section_planes(&t, planes).unwrap();
                let mut want = Vec::new();
                for id in 0..t.len() as u32 {
                    if !t.is_reported(id) {
                        continue;
                    }
                    let cell = t.cell(id).unwrap();
                    let polys = section_cell_all(&t, &cell, planes, &mut s).unwrap();
                    let r = cell_radius(&cell);
                    for (ip, pl) in planes.iter().enumerate() {
                        let pr = PlaneReach::new(&t, pl).unwrap();
                        let cut = polys.iter().any(|p| p.plane == ip);
                        let meet = pr.may_meet(&cell.seed, r * (1.0 + 1e-9));
                        assert!(meet || !cut, "case {case}: cell {id} cut by plane {ip}");
                        // The slab: a cut cell's seed is within it and passes the lattice
                        // test with its half-width as the reach.
                        let w = pr.slab().unwrap();
                        if cut {
                            assert!(pr.height(&cell.seed).abs() <= w, "case {case}: {id}");
                            assert!(pr.may_meet(&cell.seed, w), "case {case}: {id}");
                        }
                        let ball = crate::geom::dot(&pl.unit_normal(), &cell.seed)
                            - pl.d / crate::geom::norm(&pl.n);
                        if !meet && ball.abs() <= r {
                            rejected += 1;
                        }
                    }
                    want.extend(polys);
                }
                assert!(!got.is_empty());
                assert_eq!(format!("{got:?}"), format!("{want:?}"), "case {case}");
            }
            assert!(rejected > 50, "case {case}: {rejected} rejected");
        }
    }

    /// The slab's candidates hold every seed whose cell a plane cuts, and far fewer than all
    /// (walls, an off-origin box, a sparse region, planes through the box's faces).
    #[test]
    fn slab_candidates_hold_every_cut_cell() {
        for case in 0..3 {
            let d = if case == 1 {
                Domain::walls([-3.0, 1.0, 2.0], [5.0, 9.0, 7.0])
            } else {
                Domain::cube(10.0)
            };
            let mut seeds = SeedSet::poisson(1500, &d.bounds, 40 + case).unwrap();
            if case == 2 {
                seeds
                    .xyz
                    .retain(|p| !(p[2] > 4.0 && p[2] < 6.0) || p[1] > 7.0);
            }
            let t = Tessellation::new(seeds, d).unwrap();
            let b = t.domain().bounds;
            let c: Vec3 = std::array::from_fn(|k| 0.5 * (b.lo[k] + b.hi[k]));
            let cells: Vec<_> = (0..t.len() as u32).map(|i| t.cell(i).unwrap()).collect();
            for pl in [
                Plane::axis(2, c[2]).unwrap(),
                Plane::through([0.4, 0.7, -0.2], &c).unwrap(),
                Plane::axis(0, b.lo[0] + 0.01).unwrap(),
                Plane::axis(1, b.hi[1] - 1e-3).unwrap(),
            ] {
                let pr = PlaneReach::new(&t, &pl).unwrap();
                let Some(cands) =
                    crate::sections::plane::slab_candidates(&t, std::slice::from_ref(&Some(pr)))
                else {
                    assert_eq!(case, 2, "no slab");
                    continue;
                };
                let mut s = PlaneScratch::default();
                let planes = [pl];
                let mut cut = 0;
                for (id, cell) in cells.iter().enumerate() {
                    let id = id as u32;
                    if section_cell_all(&t, cell, &planes, &mut s)
                        .unwrap()
                        .is_empty()
                    {
                        continue;
                    }
                    cut += 1;
                    let pos = t.grid_position(id);
                    assert!(cands.binary_search(&pos).is_ok(), "case {case}: cell {id}");
                }
                assert!(cut > 0, "case {case}: {pl:?}");
                assert!(cands.len() < t.len() / 3, "case {case}: {}", cands.len());
            }
        }
    }
}
