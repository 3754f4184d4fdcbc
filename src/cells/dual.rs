//! A clipped cell in its dual form, read without finishing it (crate-internal).
//!
//! [`DualCell`] is the view [`Tessellation::visit_where_dual`] hands to visitors that need only
//! a few vertices of a cell (plane sections): the clipping's vertices (plane triples with their
//! neighbours across the polytope's edges) with their `f64` cell-relative positions and a
//! certified bound on those positions' error, and, per vertex on demand, what the finished
//! [`super::Cell`] would hold for it — its key, its frame and its canonical position, computed by
//! the same functions as the finish (`finish::vertex_key`, `finish::canonical_of`), so the same
//! bits — and the exact side of a plane through the same predicate as
//! [`Tessellation::vertex_plane_side_shifted`].
//!
//! Only a cell whose clipping met no exact tie (`ClipCell::degenerate` false) is handed over in
//! this form: then the perturbed polytope is the true one, its vertices are the finished cell's
//! vertices in the same order (one key each), and its faces are the planes that have vertices, in
//! plane order. The others, and every cell of a tessellation with a non-identity frame, are
//! finished as before ([`super::Cell`]).

use super::build::Tessellation;
use super::cell::GenKey;
use super::clip::ClipPoly;
use super::finish::{canonical_of, gen_key, pack_gen, vertex_key, PGen, PKey, PVert};
use crate::error::{Error, Result};
use crate::geom::predicates::{FPlane, FVertex, Gen, PlaneSrc, XPlane};
use crate::geom::{Expansion, Vec3};

/// A non-degenerate clipped cell of an identity-frame tessellation, in its dual form (see the
/// module docs). Vertex `k` here is vertex `k` of the finished cell.
#[derive(Clone, Copy, Debug)]
pub(crate) struct DualCell<'a> {
    cc: &'a ClipPoly,
    t: &'a Tessellation,
}

/// What the finished cell knows of one vertex: its (only) key and its frame (the shift of the
/// key's smallest seed relative to the cell's seed), with the local plane of each key entry.
#[derive(Clone, Copy, Debug)]
pub(crate) struct DualKey(PVert);

impl DualKey {
    /// The vertex key (the finished cell's `vertex_keys(k)[0]`), packed (the same order).
    #[inline]
    pub(crate) fn key(&self) -> &PKey {
        &self.0.key
    }

    /// The packed key's four words (a cache key: equal for the vertex in every cell).
    #[inline]
    pub(crate) fn packed(&self) -> &[u64; 4] {
        &self.0.key.0
    }
}

impl Default for DualKey {
    fn default() -> DualKey {
        DualKey(PVert {
            fin: 0,
            key: PKey([0; 4]),
            base: [0; 3],
            loc: [0; 4],
        })
    }
}

impl<'a> DualCell<'a> {
    /// The view of `cc` (the copy of a non-degenerate cell clipped in `t`, whose frame is the
    /// identity).
    pub(crate) fn new(cc: &'a ClipPoly, t: &'a Tessellation) -> DualCell<'a> {
        debug_assert!(t.frame().is_identity());
        DualCell { cc, t }
    }

    /// Seed id.
    #[inline]
    pub(crate) fn id(&self) -> u32 {
        self.cc.own
    }

    /// Seed position.
    #[inline]
    pub(crate) fn seed(&self) -> Vec3 {
        self.cc.p
    }

    /// Number of vertices.
    #[inline]
    pub(crate) fn n_vertices(&self) -> usize {
        self.cc.verts.len()
    }

    /// Vertex `k`'s planes `t` (counter-clockwise seen from outside) and its neighbours:
    /// `adj[r]` across the polytope edge on planes `t[r]` and `t[r+1]`. The edge from `k` to
    /// `adj[r]` runs along face `t[r+1]` in that face's loop order (counter-clockwise seen from
    /// outside), and the other way along face `t[r]`.
    #[inline]
    pub(crate) fn vertex(&self, k: usize) -> ([u16; 3], [u16; 3]) {
        let v = &self.cc.verts[k];
        (v.t, v.adj)
    }

    /// Every vertex's cell-relative `f64` position, in vertex order (each within
    /// [`DualCell::position_error`] of the exact vertex minus the seed).
    #[inline]
    pub(crate) fn rel_positions(&self) -> impl ExactSizeIterator<Item = Vec3> + '_ {
        self.cc.verts.iter().map(|v| v.pos)
    }

    /// Certified bound on every vertex's `|rel_position − (exact vertex − seed)|`.
    pub(crate) fn position_error(&self) -> f64 {
        self.cc.e_pos
    }

    /// Certified upper bound on the distance from the seed to every exact vertex.
    #[inline]
    pub(crate) fn radius_bound(&self) -> f64 {
        self.cc.rmax
    }

    /// The generator of plane `x` as a face key `(neighbor, shift)` ([`super::Face`]).
    #[inline]
    pub(crate) fn plane_key(&self, x: u16) -> GenKey {
        gen_key(self.cc.planes[x as usize].gen)
    }

    /// Whether a face of the cell is a wall (the finished cell's `touches_wall`).
    pub(crate) fn touches_wall(&self) -> bool {
        self.cc.verts.iter().any(|v| {
            v.t.iter()
                .any(|&x| matches!(self.cc.planes[x as usize].gen, Gen::Wall(_)))
        })
    }

    /// Vertex `k`'s key and frame, as the finish computes them (`finish::key_groups`).
    #[inline]
    ///
    /// # Errors
    /// A plane's image shift beyond what a packed key holds (as the finish; never expected).
    #[cfg(test)]
    pub(crate) fn key(&self, k: usize) -> Result<DualKey> {
        let t = self.cc.verts[k].t;
        let pack = |x: u16| {
            let (id, sh) = self.plane_key(x);
            pack_gen(id, sh).ok_or_else(|| {
                Error::Internal(format!("cell {}: image shift out of range", self.cc.own))
            })
        };
        let pkey = [pack(t[0])?, pack(t[1])?, pack(t[2])?];
        let own = pack_gen(self.cc.own as i64, [0; 3])
            .ok_or_else(|| Error::Internal("seed id out of range".into()))?;
        // `vertex_key` reads the generator keys through the local planes: with `pkey` of the
        // three planes and the triple (0, 1, 2) it gives the same key and frame; the entries'
        // planes are mapped back to the cell's.
        let (key, base, l) = vertex_key(own, &pkey, [0, 1, 2]);
        let loc = l.map(|i| if i == u16::MAX { i } else { t[i as usize] });
        Ok(DualKey(PVert {
            fin: k as u32,
            key,
            base,
            loc,
        }))
    }

    /// Number of local planes (the range of the planes of [`DualCell::vertex`]).
    #[inline]
    pub(crate) fn n_planes(&self) -> usize {
        self.cc.planes.len()
    }

    /// The packed generator of the cell's own seed (as in [`DualCell::key`]).
    ///
    /// # Errors
    /// A seed id beyond what a packed key holds (never expected).
    pub(crate) fn own_packed(&self) -> Result<PGen> {
        pack_gen(self.cc.own as i64, [0; 3])
            .ok_or_else(|| Error::Internal("seed id out of range".into()))
    }

    /// [`DualCell::key`] with the packed generators of the local planes kept in `pgen` (one
    /// entry per local plane, 0 until packed: no packed generator is 0) and the own seed's
    /// packed generator `own` ([`DualCell::own_packed`]): the same key and frame.
    ///
    /// # Errors
    /// As [`DualCell::key`].
    #[inline]
    pub(crate) fn key_with(&self, k: usize, pgen: &mut [PGen], own: PGen) -> Result<DualKey> {
        let t = self.cc.verts[k].t;
        for x in t {
            let g = &mut pgen[x as usize];
            if *g == 0 {
                let (id, sh) = self.plane_key(x);
                *g = pack_gen(id, sh).ok_or_else(|| {
                    Error::Internal(format!("cell {}: image shift out of range", self.cc.own))
                })?;
            }
        }
        // `vertex_key` with the cell's planes: the same swaps as with the triple (0, 1, 2) in
        // `key`, so the same key and frame, and the entries' planes directly.
        let (key, base, loc) = vertex_key(own, pgen, t);
        Ok(DualKey(PVert {
            fin: k as u32,
            key,
            base,
            loc,
        }))
    }

    /// The canonical position `v` of the vertex of key `k` and the coordinates `q` of its frame
    /// seed (`finish::canonical_of`): functions of the key alone (the same bits in every cell
    /// of the vertex).
    ///
    /// # Errors
    /// As `finish::canonical_of` (a malformed key: never expected).
    #[inline(never)]
    pub(crate) fn canonical(&self, k: &DualKey) -> Result<(Vec3, Vec3)> {
        let c = canonical_of(self.cc, &k.0)?;
        Ok((c.v, c.q))
    }

    /// The finished cell's position of the vertex of key `k` (absolute, as
    /// `finish::absolute_positions` computes it) from the key's [`DualCell::canonical`]
    /// `(v, q)`: `q` plus the frame's shift (`k`'s, relative to this cell's seed), plus `v`.
    #[inline]
    pub(crate) fn absolute(&self, k: &DualKey, v: &Vec3, q: &Vec3) -> Vec3 {
        let per = &self.cc.period;
        let base = &k.0.base;
        let o: Vec3 = std::array::from_fn(|a| q[a] + base[a] as f64 * per[a]);
        [o[0] + v[0], o[1] + v[1], o[2] + v[2]]
    }

    /// Exact side of the vertex of key `k`, translated by `shift` periods, against the plane
    /// `n·x = d` shifted by +ε: [`Tessellation::vertex_plane_side_shifted`] of the finished
    /// cell's vertex (the same frame, planes and predicate).
    ///
    /// # Errors
    /// A malformed key (never expected).
    pub(crate) fn plane_side_shifted(
        &self,
        k: &DualKey,
        n: &Vec3,
        d: f64,
        shift: [i32; 3],
    ) -> Result<i8> {
        let t = self.t;
        let domain = t.frame_domain();
        let period = domain.period();
        let base: [i32; 3] = std::array::from_fn(|a| k.0.base[a] + shift[a]);
        // As `Tessellation::vertex_frame`, from the key and frame.
        let key = &k.0.key.unpack();
        let m = key
            .0
            .iter()
            .copied()
            .filter(|g| g.0 >= 0)
            .min()
            .unwrap_or((self.cc.own as i64, [0; 3]));
        let pm = t.seed_in_frame(m.0 as u32);
        let b = &domain.bounds;
        let mut srcs: [Option<PlaneSrc>; 3] = [None; 3];
        let (mut ns, mut skipped) = (0usize, false);
        for g in key.0.iter() {
            if *g == m && !skipped {
                skipped = true;
                continue;
            }
            if ns == 3 {
                return Err(Error::Internal("malformed vertex key".into()));
            }
            srcs[ns] = Some(if g.0 >= 0 {
                PlaneSrc::Bisector {
                    q: t.seed_in_frame(g.0 as u32),
                    shift: std::array::from_fn(|a| g.1[a] - m.1[a]),
                }
            } else {
                let w = (-g.0 - 1) as usize;
                let (axis, upper) = (w / 2, w % 2 == 1);
                PlaneSrc::Wall {
                    axis,
                    upper,
                    w: if upper { b.hi[axis] } else { b.lo[axis] },
                }
            });
            ns += 1;
        }
        let srcs = match srcs {
            [Some(a), Some(b), Some(c)] => [a, b, c],
            _ => return Err(Error::Internal("malformed vertex key".into())),
        };
        let f: [FPlane; 3] = std::array::from_fn(|i| FPlane::new(&srcs[i], &pm, &period));
        let planes: [XPlane; 3] = std::array::from_fn(|i| XPlane::new(&srcs[i], &pm, &period));
        let origin: [Expansion; 3] = std::array::from_fn(|a| {
            let e = Expansion::from_f64(pm[a]);
            if base[a] == 0 {
                e
            } else {
                e.add(&Expansion::product2(base[a] as f64, period[a]))
            }
        });
        let hint = FVertex::new(&f[0], &f[1], &f[2]);
        let (n, d) = crate::geom::normalize_plane_pow2(n, d).unwrap_or((*n, d));
        let [a, b, c] = &planes;
        Ok(crate::geom::predicates::vertex_plane_side(
            [a, b, c],
            &hint,
            &origin,
            &n,
            d,
        ))
    }
}

/// A cell as [`Tessellation::visit_where_dual`] hands it over: in its dual form when that is the
/// finished polytope, else finished without its measures (as `visit_where_skeleton`).
#[derive(Clone, Copy, Debug)]
pub(crate) enum CellForm<'a> {
    /// A non-degenerate cell of an identity-frame tessellation.
    Dual(DualCell<'a>),
    /// Any other cell: the skeleton [`super::Cell`] (user coordinates).
    Skeleton(&'a super::Cell),
}
