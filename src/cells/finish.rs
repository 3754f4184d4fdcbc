//! Finishing a clipped cell: the phases that turn the dual form of a [`ClipCell`] into a
//! [`Cell`], each a function of its own (and unit-tested below).
//!
//! 1. [`face_loops`]: the face loops over the perturbed vertices, walked on the dual adjacency.
//! 2. [`zero_edge_merges`]: the edges of zero length (exactly: a vertex lies on the next plane
//!    of its face with a zero *unperturbed* sign), contracted by union–find. Only a cell whose
//!    clipping met an exact tie (`ClipCell::degenerate`) can have any; the others skip this.
//! 3. [`merge_classes`]: the merged vertices (classes), the faces over them (faces left with
//!    fewer than three vertices have zero area and are dropped) and the final numbering.
//! 4. [`key_groups`]: every final vertex's perturbed keys ([`VertexKey`]), sorted.
//! 5. [`canonical_positions`]: each final vertex from its smallest key, in the frame of that
//!    key's smallest seed, with its planes in key order — the same bits in every cell.
//! 6. [`measures`]: the output [`Cell`]: positions, faces with areas computed in a frame and a
//!    vertex order both cells of the face agree on (bit-identical twins), volume, centroid.
//!
//! All buffers live in a reusable [`FinishScratch`] and the output [`Cell`] is refilled in place,
//! so finishing a cell allocates nothing once the buffers have grown.

use super::cell::{Cell, Face, GenKey, VertexKey};
use super::clip::{CellPlanes, ClipCell};
use crate::error::{Error, Result};
use crate::geom::predicates::{
    canonical_plane, canonical_vertex_position_with, FPlane, Gen, PlaneSrc,
};
use crate::geom::{add, cross, dot, norm, polygon_area_vector, scale, sub, Vec3};

const NONE: u32 = u32::MAX;

/// Bits of one image-shift component in a [`PGen`], and its bias.
const SH_BITS: u32 = 10;
const SH_BIAS: i32 = 1 << (SH_BITS - 1);
/// Bits of the three shift components (the low bits of a [`PGen`]).
const SH_ALL: u32 = 3 * SH_BITS;
const SH_MASK: u64 = (1 << SH_ALL) - 1;
/// Bias of the id field (walls −1 … −6 become 7 … 2, seeds `id + 8`).
const ID_BIAS: i64 = 8;
/// The smallest packed seed (id 0, any shift).
const SEED_MIN: u64 = (ID_BIAS as u64) << SH_ALL;
/// Largest magnitude of a local plane's image shift that [`PGen`] packs: translated key entries
/// (differences of two such shifts) stay within the field's `−512 … 511`. A cell's planes come
/// from images within about one period (`|shift| ≤ 3`), so this is never the limit.
const SH_LIMIT: i32 = SH_BIAS / 2 - 1;

/// A [`GenKey`] packed into one `u64` with the same order: `(id + 8) << 30` above three
/// 10-bit shift components biased by 512 (most significant first). Valid for `id ≥ −8` and
/// shift components in `−512 … 511`; ids are `u32` seeds or walls −1 … −6.
pub(crate) type PGen = u64;

/// Packs `(id, shift)` ([`PGen`]): `None` when a shift component is out of range.
#[inline]
pub(crate) fn pack_gen(id: i64, shift: [i32; 3]) -> Option<PGen> {
    let mut x = (id + ID_BIAS) as u64;
    for s in shift {
        if !(-SH_BIAS..SH_BIAS).contains(&s) {
            return None;
        }
        x = (x << SH_BITS) | (s + SH_BIAS) as u64;
    }
    Some(x)
}

/// The id of a packed generator.
#[inline]
fn gen_id(x: PGen) -> i64 {
    (x >> SH_ALL) as i64 - ID_BIAS
}

/// The image shift of a packed generator.
#[inline(always)]
fn gen_shift(x: PGen) -> [i32; 3] {
    let m = (1u64 << SH_BITS) - 1;
    [
        ((x >> (2 * SH_BITS)) & m) as i32 - SH_BIAS,
        ((x >> SH_BITS) & m) as i32 - SH_BIAS,
        (x & m) as i32 - SH_BIAS,
    ]
}

/// The packed form of `shift` as an offset to add to (or subtract from) a packed seed: the
/// packing is linear in the fields, so `pack(id, s) − offset(b) = pack(id, s − b)` whenever
/// every component of `s − b` is in range.
#[inline]
fn shift_offset(b: [i32; 3]) -> i64 {
    ((b[0] as i64) << (2 * SH_BITS)) + ((b[1] as i64) << SH_BITS) + b[2] as i64
}

/// A [`VertexKey`] with its generators packed ([`PGen`]): the same order, compared as four
/// `u64`s.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(crate) struct PKey(pub [PGen; 4]);

impl PKey {
    /// Packs a key (`None` when a shift is out of range).
    #[cfg(test)]
    pub(crate) fn pack(k: &VertexKey) -> Option<PKey> {
        let g = |i: usize| pack_gen(k.0[i].0, k.0[i].1);
        Some(PKey([g(0)?, g(1)?, g(2)?, g(3)?]))
    }

    /// The key.
    #[inline(always)]
    pub(crate) fn unpack(&self) -> VertexKey {
        let g = |x: PGen| (gen_id(x), gen_shift(x));
        VertexKey([g(self.0[0]), g(self.0[1]), g(self.0[2]), g(self.0[3])])
    }
}

/// A perturbed vertex of the finished cell: its final vertex, its key, the shift (relative to
/// the cell's seed) of the key's frame seed, and for each of the key's four generators (in key
/// order) the local plane it comes from (`u16::MAX` for the cell's own seed).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct PVert {
    pub fin: u32,
    pub key: PKey,
    pub base: [i32; 3],
    pub loc: [u16; 4],
}

/// A final vertex's canonical position: `v` in the frame of seed image `frame` (id, shift
/// relative to the cell's seed) whose input coordinates are `q`.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Canon {
    pub v: Vec3,
    pub frame: GenKey,
    pub q: Vec3,
}

/// What [`canonical_positions`] needs of a local plane, gathered once per cell: the generator's
/// coordinates (a seed's; zero for walls), whether it is a seed's bisector, and whether the
/// clipping's own `f64` plane is the canonical plane in the cell's own frame (the condition of
/// [`entry_plane`]'s shortcut).
#[derive(Clone, Copy, Debug, Default)]
struct PlaneInfo {
    q: Vec3,
    seed: bool,
    reuse: bool,
}

/// log₂ of the number of slots of a [`CanonCache`].
const CANON_CACHE_BITS: u32 = 14;

/// Lookups between two checks of a [`CanonCache`]'s hit rate.
const CANON_CACHE_PROBE: u32 = 1 << 16;

/// A [`CanonCache`] whose hits stay below `1 / CANON_CACHE_MIN_RATE` of its lookups over a
/// probe period turns itself off for the rest of its binding: a miss costs the hash, the slot's
/// cache line (the table is larger than the L2) and the store, and below ~8 % hits that is more
/// than the hits save (session 10: 10⁶ seeds `cells --faces`, ~3 % hits, 4.5 % faster off;
/// 5·10⁴ seeds ~33 % hits, kept).
const CANON_CACHE_MIN_RATE: u32 = 12;

/// A per-thread cache of canonical vertex positions, keyed by the packed vertex key.
///
/// A canonical position is a function of the vertex key alone (and of the tessellation whose
/// seeds, walls and period the key names): every cell of the vertex computes the same bits. So
/// a position computed in one cell can be handed to the next cell that meets the same key. The
/// cache is direct-mapped (a slot per hash of the key, the newest key wins) and belongs to one
/// tessellation at a time ([`CanonCache::bind`] with its tag empties it when the tag changes;
/// tag `0`, the default, turns it off). Cells visited close in time share vertices when they
/// are close in space (grid-order visits).
#[derive(Debug, Default)]
pub(crate) struct CanonCache {
    /// The tessellation the entries belong to (`0`: none, the cache is off).
    tag: u64,
    /// `2^CANON_CACHE_BITS` slots (empty while off); an all-zero key is an empty slot (no
    /// vertex key packs to it: its entries are distinct generators).
    slots: Vec<(PKey, Vec3)>,
    /// Lookups and hits since the last hit-rate check ([`CANON_CACHE_PROBE`]).
    lookups: u32,
    hits: u32,
}

impl CanonCache {
    /// Binds the cache to the tessellation `tag` (`0`: off), emptying it if it held another's.
    pub(crate) fn bind(&mut self, tag: u64) {
        if self.tag != tag {
            self.tag = tag;
            self.slots.clear();
            (self.lookups, self.hits) = (0, 0);
            if tag != 0 {
                self.slots
                    .resize(1 << CANON_CACHE_BITS, (PKey([0; 4]), [0.0; 3]));
            }
        }
    }

    /// The slot of `key`.
    #[inline(always)]
    fn slot(key: &PKey) -> usize {
        let k = &key.0;
        let h = k[0].wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ k[1].wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
            ^ k[2].wrapping_mul(0x1656_67B1_9E37_79F9)
            ^ k[3].wrapping_mul(0xD6E8_FEB8_6659_FD93);
        (h >> (64 - CANON_CACHE_BITS)) as usize
    }

    /// The canonical position of `key`: the cached bits, or `compute()`'s (then cached).
    ///
    /// # Errors
    /// Those of `compute` (nothing is cached then).
    #[inline(always)]
    pub(crate) fn get_or_compute<E>(
        &mut self,
        key: &PKey,
        compute: impl FnOnce() -> std::result::Result<Vec3, E>,
    ) -> std::result::Result<Vec3, E> {
        if self.slots.is_empty() {
            return compute();
        }
        self.lookups += 1;
        if self.lookups == CANON_CACHE_PROBE {
            if self.hits.saturating_mul(CANON_CACHE_MIN_RATE) < self.lookups {
                // Off for the rest of this binding (`bind` with the same tag keeps it off).
                self.slots = Vec::new();
                return compute();
            }
            (self.lookups, self.hits) = (0, 0);
        }
        let i = Self::slot(key);
        let e = &mut self.slots[i];
        if e.0 == *key {
            self.hits += 1;
            return Ok(e.1);
        }
        let v = compute()?;
        *e = (*key, v);
        Ok(v)
    }

    /// Whether the cache holds entries (bound to a tessellation and not switched off).
    #[cfg(test)]
    fn is_on(&self) -> bool {
        !self.slots.is_empty()
    }
}

/// Reusable buffers of the finishing phases.
#[derive(Debug, Default)]
pub struct FinishScratch {
    /// Face loops over perturbed vertices (CSR): plane of each loop, starts, vertices.
    pub(crate) loop_plane: Vec<u16>,
    pub(crate) loop_start: Vec<u32>,
    pub(crate) loop_verts: Vec<u32>,
    /// Per plane: number of vertices on it, and the first (smallest) one.
    pcount: Vec<u32>,
    pfirst: Vec<u32>,
    /// Union–find parents over perturbed vertices (smaller index = representative).
    pub(crate) dsu: Vec<u32>,
    /// Whether any merge happened.
    pub(crate) merged: bool,
    /// Per perturbed vertex: its final vertex, or `NONE` when it is on no face any more.
    pub(crate) final_of: Vec<u32>,
    /// Final faces (CSR over final vertices) and their planes.
    pub(crate) face_plane: Vec<u16>,
    pub(crate) face_start: Vec<u32>,
    pub(crate) face_verts: Vec<u32>,
    /// Number of final vertices.
    pub(crate) nfinal: usize,
    /// Perturbed vertices sorted by final vertex then key; group `i` is
    /// `pverts[gstart[i]..gstart[i+1]]`.
    pub(crate) pverts: Vec<PVert>,
    pub(crate) gstart: Vec<u32>,
    /// Canonical position of each final vertex (from its group's first key).
    pub(crate) canon: Vec<Canon>,
    rel: Vec<Vec3>,
    fpts: Vec<Vec3>,
    order: Vec<u32>,
    cls: Vec<u32>,
    used: Vec<bool>,
    /// Packed generator key of each local plane.
    pkey: Vec<PGen>,
    /// Per local plane, what canonical positions read of it (see [`PlaneInfo`]).
    pinfo: Vec<PlaneInfo>,
    /// Whether a local plane's image shift is beyond what [`PGen`] packs (never, in practice:
    /// then [`canonical_positions`] reports an internal error).
    pub(crate) wide: bool,
    /// Canonical positions of recently finished cells' vertices (see [`CanonCache`]).
    cache: CanonCache,
}

pub(crate) fn gen_key(g: Gen) -> GenKey {
    match g {
        Gen::Seed { id, shift } => (id as i64, shift),
        Gen::Wall(k) => (-(k as i64) - 1, [0; 3]),
    }
}

/// The canonical key of the perturbed vertex `own ∪ planes t` (generators translated so that the
/// smallest seed has shift zero, then sorted), that smallest seed's shift relative to the cell's
/// seed, and the local plane of each key entry (`u16::MAX` for the cell's own seed). `pkey[i]` is
/// the packed generator key of local plane `i`, `own` the packed cell seed.
///
/// Translating every seed by one shift keeps their lexicographic order, and walls (negative ids)
/// come first either way: so the entries are sorted before the translation.
#[inline]
pub(crate) fn vertex_key(own: PGen, pkey: &[PGen], t: [u16; 3]) -> (PKey, [i32; 3], [u16; 4]) {
    let mut k: [PGen; 4] = [
        own,
        pkey[t[0] as usize],
        pkey[t[1] as usize],
        pkey[t[2] as usize],
    ];
    let mut l: [u16; 4] = [u16::MAX, t[0], t[1], t[2]];
    // Sorting network for four (the entries are distinct generators).
    for (i, j) in [(0, 1), (2, 3), (0, 2), (1, 3), (1, 2)] {
        if k[j] < k[i] {
            k.swap(i, j);
            l.swap(i, j);
        }
    }
    // The smallest seed is the first entry with a non-negative id (there is one: the own seed).
    let m = k.iter().position(|&e| e >= SEED_MIN).unwrap_or(0);
    let base = gen_shift(k[m]);
    if base != [0; 3] {
        let off = shift_offset(base);
        for g in k.iter_mut() {
            if *g >= SEED_MIN {
                *g = (*g as i64 - off) as u64;
            }
        }
    }
    (PKey(k), base, l)
}

/// Whether perturbed vertex `key` (frame shift `base` relative to the cell's seed) lies on the
/// face between the cell's seed and generator `(neighbor, shift)`.
fn key_on_face(key: &PKey, base: [i32; 3], own: u32, neighbor: i64, shift: [i32; 3]) -> bool {
    let own_k: [i32; 3] = std::array::from_fn(|k| -base[k]);
    let has = |x: Option<PGen>| x.is_some_and(|x| key.0.contains(&x));
    if !has(pack_gen(own as i64, own_k)) {
        return false;
    }
    if neighbor < 0 {
        has(pack_gen(neighbor, [0; 3]))
    } else {
        has(pack_gen(
            neighbor,
            std::array::from_fn(|k| own_k[k] + shift[k]),
        ))
    }
}

/// The perturbed vertex of a group to use on the given face: the one with the smallest key
/// among those on the face (both cells of the face see the same set), or the group's first.
fn face_pvert(group: &[PVert], own: u32, neighbor: i64, shift: [i32; 3]) -> PVert {
    group
        .iter()
        .copied()
        .filter(|p| key_on_face(&p.key, p.base, own, neighbor, shift))
        .min_by_key(|p| (p.key, p.base))
        .unwrap_or(group[0])
}

fn dsu_find(d: &mut [u32], x: u32) -> u32 {
    let mut r = x;
    while d[r as usize] != r {
        r = d[r as usize];
    }
    let mut y = x;
    while d[y as usize] != r {
        let n = d[y as usize];
        d[y as usize] = r;
        y = n;
    }
    r
}

fn dsu_union(d: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (dsu_find(d, a), dsu_find(d, b));
    if ra != rb {
        // Smaller index is the representative, for determinism.
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        d[hi as usize] = lo;
    }
}

fn internal<C: CellPlanes>(cc: &C, what: &str) -> Error {
    Error::Internal(format!("cell {}: {what}", cc.own()))
}

/// Phase 1: the loop of every face over the perturbed vertices, counter-clockwise seen from
/// outside, starting at the face's smallest vertex; faces in plane order.
///
/// From vertex `k` with `t[r] = x`, the next vertex of face `x` is the one across the dual edge
/// `t[r+2] → t[r]` (it shares planes `x` and `t[r+2]`), i.e. `adj[r+2]`.
///
/// # Errors
/// [`Error::Internal`] when the dual adjacency is broken (a face fan is not one cycle).
pub(crate) fn face_loops(cc: &ClipCell, fs: &mut FinishScratch) -> Result<()> {
    let nv = cc.verts.len();
    let np = cc.planes.len();
    fs.pcount.clear();
    fs.pcount.resize(np, 0);
    fs.pfirst.clear();
    fs.pfirst.resize(np, NONE);
    for (k, v) in cc.verts.iter().enumerate() {
        for &x in &v.t {
            let x = x as usize;
            if x >= np {
                return Err(internal(cc, "vertex on a missing plane"));
            }
            fs.pcount[x] += 1;
            if fs.pfirst[x] == NONE {
                fs.pfirst[x] = k as u32;
            }
        }
    }
    fs.loop_plane.clear();
    fs.loop_start.clear();
    fs.loop_verts.clear();
    fs.loop_start.push(0);
    for x in 0..np {
        let count = fs.pcount[x] as usize;
        if count == 0 {
            continue;
        }
        let start = fs.pfirst[x];
        let mut k = start;
        let mut len = 0usize;
        loop {
            fs.loop_verts.push(k);
            len += 1;
            let v = &cc.verts[k as usize];
            let r = match v.t.iter().position(|&p| p as usize == x) {
                Some(r) => r,
                None => return Err(internal(cc, "broken face fan")),
            };
            let j = v.adj[(r + 2) % 3] as usize;
            if j >= nv {
                return Err(internal(cc, "dangling vertex adjacency"));
            }
            k = j as u32;
            if k == start || len > count {
                break;
            }
        }
        if len != count || k != start {
            return Err(internal(cc, "face fan is not one cycle"));
        }
        fs.loop_plane.push(x as u16);
        fs.loop_start.push(fs.loop_verts.len() as u32);
    }
    Ok(())
}

/// Phase 2: contracts the zero-length edges. Consecutive vertices `k1 = (x, y, z)`,
/// `k2 = (x, z, w)` of face `x` coincide iff `k1` lies exactly on plane `w` (zero unperturbed
/// sign). Each edge is seen from both of its faces and tested once. A cell without exact ties
/// has none: then this only resets the union–find.
///
/// # Errors
/// [`Error::Internal`] on a malformed loop (consecutive vertices not sharing two planes).
pub(crate) fn zero_edge_merges(cc: &mut ClipCell, fs: &mut FinishScratch) -> Result<()> {
    let nv = cc.verts.len();
    fs.dsu.clear();
    fs.dsu.extend(0..nv as u32);
    fs.merged = false;
    if !cc.degenerate {
        return Ok(());
    }
    for li in 0..fs.loop_plane.len() {
        let x = fs.loop_plane[li];
        let (a, b) = (fs.loop_start[li] as usize, fs.loop_start[li + 1] as usize);
        let n = b - a;
        for i in 0..n {
            let k1 = fs.loop_verts[a + i] as usize;
            let k2 = fs.loop_verts[a + (i + 1) % n] as usize;
            let t1 = cc.verts[k1].t;
            let t2 = cc.verts[k2].t;
            // The shared planes are x and z; w is the plane of t2 not in t1.
            let w = match t2.iter().find(|p| !t1.contains(p)) {
                Some(&w) => w,
                None => return Err(internal(cc, "duplicate vertex")),
            };
            let z = match t1.iter().find(|&&p| p != x && t2.contains(&p)) {
                Some(&z) => z,
                None => return Err(internal(cc, "broken edge")),
            };
            if x < z && cc.unperturbed_side(k1, w) == 0 {
                dsu_union(&mut fs.dsu, k1 as u32, k2 as u32);
                fs.merged = true;
            }
        }
    }
    Ok(())
}

/// Phase 3: the merged vertex classes, the faces over them (consecutive repeats removed; faces
/// left with fewer than three vertices dropped: zero area) and the final numbering: classes in
/// order of their smallest perturbed vertex, keeping those still on a face.
///
/// # Errors
/// [`Error::Internal`] when a merged face loop revisits a vertex (a broken invariant).
pub(crate) fn merge_classes(cc: &ClipCell, fs: &mut FinishScratch) -> Result<()> {
    let nv = cc.verts.len();
    fs.face_plane.clear();
    fs.face_start.clear();
    fs.face_verts.clear();
    fs.face_start.push(0);
    fs.final_of.clear();
    if !fs.merged {
        // Identity: every perturbed vertex is a final vertex, every loop a face.
        fs.final_of.extend(0..nv as u32);
        fs.face_plane.extend_from_slice(&fs.loop_plane);
        fs.face_start.extend_from_slice(&fs.loop_start[1..]);
        fs.face_verts.extend_from_slice(&fs.loop_verts);
        fs.nfinal = nv;
        return Ok(());
    }
    // Classes numbered by their representative (the smallest member).
    fs.cls.clear();
    fs.cls.resize(nv, NONE);
    let mut ncls = 0u32;
    for k in 0..nv as u32 {
        let r = dsu_find(&mut fs.dsu, k) as usize;
        if fs.cls[r] == NONE {
            fs.cls[r] = ncls;
            ncls += 1;
        }
    }
    let class = |fs: &mut FinishScratch, k: u32| fs.cls[dsu_find(&mut fs.dsu, k) as usize];
    fs.used.clear();
    fs.used.resize(ncls as usize, false);
    for li in 0..fs.loop_plane.len() {
        let (a, b) = (fs.loop_start[li] as usize, fs.loop_start[li + 1] as usize);
        let f0 = fs.face_verts.len();
        for i in a..b {
            let c = class(fs, fs.loop_verts[i]);
            if fs.face_verts.len() == f0 || fs.face_verts.last() != Some(&c) {
                fs.face_verts.push(c);
            }
        }
        while fs.face_verts.len() > f0 + 1 && fs.face_verts.last() == Some(&fs.face_verts[f0]) {
            fs.face_verts.pop();
        }
        let len = fs.face_verts.len() - f0;
        if len < 3 {
            fs.face_verts.truncate(f0);
            continue; // zero-area face
        }
        let f = &fs.face_verts[f0..];
        for i in 0..len {
            if f[i + 1..].contains(&f[i]) {
                return Err(internal(cc, "merged face loop revisits a vertex"));
            }
        }
        for i in f0..fs.face_verts.len() {
            let c = fs.face_verts[i] as usize;
            fs.used[c] = true;
        }
        fs.face_plane.push(fs.loop_plane[li]);
        fs.face_start.push(fs.face_verts.len() as u32);
    }
    // Final numbering of the classes still on a face (reusing `order` as class → final id).
    fs.order.clear();
    let mut nfinal = 0u32;
    for c in 0..ncls as usize {
        if fs.used[c] {
            fs.order.push(nfinal);
            nfinal += 1;
        } else {
            fs.order.push(NONE);
        }
    }
    for v in fs.face_verts.iter_mut() {
        *v = fs.order[*v as usize];
    }
    for k in 0..nv as u32 {
        let c = class(fs, k);
        let f = fs.order[c as usize];
        fs.final_of.push(f);
    }
    fs.nfinal = nfinal as usize;
    Ok(())
}

/// Phase 4: the perturbed keys of every final vertex, sorted (CSR in `pverts`/`gstart`).
pub(crate) fn key_groups(cc: &ClipCell, fs: &mut FinishScratch) {
    fs.pverts.clear();
    fs.pkey.clear();
    fs.wide = false;
    for pl in &cc.planes {
        let (id, sh) = gen_key(pl.gen);
        if sh.iter().any(|s| s.abs() > SH_LIMIT) {
            fs.wide = true;
        }
        fs.pkey.push(pack_gen(id, sh).unwrap_or(0));
    }
    if fs.wide {
        return;
    }
    let own = pack_gen(cc.own as i64, [0; 3]).unwrap_or(0);
    for (k, v) in cc.verts.iter().enumerate() {
        let fin = fs.final_of[k];
        if fin == NONE {
            continue;
        }
        let (key, base, loc) = vertex_key(own, &fs.pkey, v.t);
        fs.pverts.push(PVert {
            fin,
            key,
            base,
            loc,
        });
    }
    if fs.merged {
        fs.pverts.sort_unstable();
        fs.pverts
            .dedup_by(|a, b| (a.fin, a.key, a.base) == (b.fin, b.key, b.base));
    }
    fs.gstart.clear();
    for (i, p) in fs.pverts.iter().enumerate() {
        while fs.gstart.len() <= p.fin as usize {
            fs.gstart.push(i as u32);
        }
    }
    fs.gstart.push(fs.pverts.len() as u32);
}

/// Input coordinates of the generator behind local plane `loc` (`u16::MAX`: the cell's seed).
fn seed_coords<C: CellPlanes>(cc: &C, loc: u16) -> Result<Vec3> {
    if loc == u16::MAX {
        return Ok(cc.p());
    }
    match cc.planes().get(loc as usize).map(|pl| pl.src) {
        Some(PlaneSrc::Bisector { q, .. }) => Ok(q),
        _ => Err(internal(
            cc,
            "vertex key names a seed that is not a plane's generator",
        )),
    }
}

/// The source of key entry `i` of `pv` (local plane `pv.loc[i]`) in the frame of entry `mi`.
///
/// # Errors
/// [`Error::Internal`] when the key names a generator the cell does not have.
fn entry_src<C: CellPlanes>(cc: &C, pv: &PVert, i: usize, mi: usize) -> Result<PlaneSrc> {
    let key = &pv.key.0;
    let g = key[i];
    if g >= SEED_MIN {
        let (gs, ms) = (gen_shift(g), gen_shift(key[mi]));
        Ok(PlaneSrc::Bisector {
            q: seed_coords(cc, pv.loc[i])?,
            shift: std::array::from_fn(|k| gs[k] - ms[k]),
        })
    } else {
        match cc.planes().get(pv.loc[i] as usize).map(|pl| pl.src) {
            Some(src @ PlaneSrc::Wall { .. }) => Ok(src),
            _ => Err(internal(
                cc,
                "vertex key names a wall the cell does not have",
            )),
        }
    }
}

/// The plane of key entry `i` of `pv` in the frame `pm` of entry `mi`: `canonical_plane` of
/// [`entry_src`], without building the source for the common unshifted bisector.
///
/// # Errors
/// As [`entry_src`].
#[inline(always)]
fn entry_plane<C: CellPlanes>(
    cc: &C,
    pv: &PVert,
    i: usize,
    mi: usize,
    pm: &Vec3,
) -> Result<FPlane> {
    let key = &pv.key.0;
    let g = key[i];
    if pv.loc[mi] == u16::MAX {
        // The cell's own frame: the clipping built this plane with the same expression
        // (walls and shifted bisectors by `FPlane::new`; an unshifted bisector from the
        // gatherer's `fl(fl(q + 0) − p)`, which is `fl(q − p)` unless `q` has a −0 component),
        // except the seed's own periodic images (`FPlane::self_image` there).
        let l = pv.loc[i] as usize;
        if let (Some(pl), Some(f)) = (cc.planes().get(l), cc.pf().get(l)) {
            let same = match (pl.gen, pl.src) {
                (Gen::Seed { id, .. }, _) if id == cc.own() => false,
                (_, PlaneSrc::Bisector { q, .. }) => {
                    g >= SEED_MIN && !q.iter().any(|x| x.to_bits() == (-0.0f64).to_bits())
                }
                (_, PlaneSrc::Wall { .. }) => g < SEED_MIN,
            };
            if same {
                return Ok(*f);
            }
        }
    }
    if g >= SEED_MIN && (g ^ key[mi]) & SH_MASK == 0 {
        let q = seed_coords(cc, pv.loc[i])?;
        let r = [q[0] - pm[0], q[1] - pm[1], q[2] - pm[2]];
        return Ok(FPlane::bisector_unshifted(
            &r,
            r[0] * r[0] + r[1] * r[1] + r[2] * r[2],
        ));
    }
    Ok(canonical_plane(
        &entry_src(cc, pv, i, mi)?,
        pm,
        &cc.period(),
    ))
}

/// The canonical position of perturbed vertex `pv`: computed from its key alone, in the frame of
/// the key's smallest seed, with its three other generators' planes in key order.
///
/// # Errors
/// [`Error::Internal`] for a malformed key (no seed, or generators that are not the cell's).
pub(crate) fn canonical_of<C: CellPlanes>(cc: &C, pv: &PVert) -> Result<Canon> {
    let (mi, others) = key_frame(cc, pv)?;
    let pm = seed_coords(cc, pv.loc[mi])?;
    let f = [
        entry_plane(cc, pv, others[0], mi, &pm)?,
        entry_plane(cc, pv, others[1], mi, &pm)?,
        entry_plane(cc, pv, others[2], mi, &pm)?,
    ];
    Ok(Canon {
        v: position_from_planes(cc, pv, mi, others, &pm, &f)?,
        frame: (gen_id(pv.key.0[mi]), pv.base),
        q: pm,
    })
}

/// The frame entry of `pv`'s key (its smallest seed) and the other three entries in key order:
/// the head shared by [`canonical_of`] and [`canonical_with_info`].
///
/// # Errors
/// [`Error::Internal`] for a key without a seed.
#[inline(always)]
fn key_frame<C: CellPlanes>(cc: &C, pv: &PVert) -> Result<(usize, [usize; 3])> {
    let mi = match pv.key.0.iter().position(|&g| g >= SEED_MIN) {
        Some(i) => i,
        None => return Err(internal(cc, "vertex key without a seed")),
    };
    let others: [usize; 3] = match mi {
        0 => [1, 2, 3],
        1 => [0, 2, 3],
        2 => [0, 1, 3],
        _ => [0, 1, 2],
    };
    Ok((mi, others))
}

/// The canonical position of `pv` in the frame `pm` of key entry `mi` from the `f64` planes `f`
/// of the `others` entries (in key order), the exact sources built only when the position
/// needs them: the tail shared by [`canonical_of`] and [`canonical_with_info`].
///
/// # Errors
/// As [`entry_src`].
#[inline(always)]
fn position_from_planes<C: CellPlanes>(
    cc: &C,
    pv: &PVert,
    mi: usize,
    others: [usize; 3],
    pm: &Vec3,
    f: &[FPlane; 3],
) -> Result<Vec3> {
    let srcs = || -> Result<[PlaneSrc; 3]> {
        Ok([
            entry_src(cc, pv, others[0], mi)?,
            entry_src(cc, pv, others[1], mi)?,
            entry_src(cc, pv, others[2], mi)?,
        ])
    };
    canonical_vertex_position_with(f, srcs, pm, &cc.period())
}

/// Phase 5: the canonical position of every final vertex (from its group's first key).
///
/// # Errors
/// As [`canonical_of`].
pub(crate) fn canonical_positions(cc: &ClipCell, fs: &mut FinishScratch) -> Result<()> {
    fs.canon.clear();
    if fs.wide {
        return Err(internal(
            cc,
            "a plane's image shift is out of the key's range",
        ));
    }
    fs.pinfo.clear();
    fs.pinfo.extend(cc.planes.iter().map(|pl| {
        let (q, seed) = match pl.src {
            PlaneSrc::Bisector { q, .. } => (q, true),
            PlaneSrc::Wall { .. } => ([0.0; 3], false),
        };
        // As in `entry_plane`: the own seed's periodic images are rebuilt, a seed's bisector
        // is reused unless `q` has a −0 component, a wall is.
        let reuse = match (pl.gen, pl.src) {
            (Gen::Seed { id, .. }, _) if id == cc.own => false,
            (Gen::Seed { .. }, PlaneSrc::Bisector { q, .. }) => {
                !q.iter().any(|x| x.to_bits() == (-0.0f64).to_bits())
            }
            (Gen::Wall(_), PlaneSrc::Wall { .. }) => true,
            _ => false,
        };
        PlaneInfo { q, seed, reuse }
    }));
    let cache = &mut fs.cache;
    if fs.merged {
        for i in 0..fs.nfinal {
            let pv = fs.pverts[fs.gstart[i] as usize];
            let c = canonical_with_info(cc, &fs.pinfo, cache, &pv)?;
            fs.canon.push(c);
        }
    } else {
        // One key per final vertex.
        for pv in &fs.pverts {
            let c = canonical_with_info(cc, &fs.pinfo, cache, pv)?;
            fs.canon.push(c);
        }
    }
    Ok(())
}

/// [`seed_coords`] from the gathered [`PlaneInfo`] (the same coordinates and errors).
#[inline(always)]
fn info_coords(cc: &ClipCell, info: &[PlaneInfo], l: u16) -> Result<Vec3> {
    if l == u16::MAX {
        return Ok(cc.p);
    }
    match info.get(l as usize) {
        Some(e) if e.seed => Ok(e.q),
        _ => seed_coords(cc, l),
    }
}

/// [`entry_plane`] from the gathered [`PlaneInfo`]: the same three cases with the same
/// conditions and expressions, so the same plane.
///
/// # Errors
/// As [`entry_plane`].
#[inline(always)]
fn info_plane(
    cc: &ClipCell,
    info: &[PlaneInfo],
    pv: &PVert,
    i: usize,
    mi: usize,
    pm: &Vec3,
) -> Result<FPlane> {
    let key = &pv.key.0;
    let l = pv.loc[i];
    if pv.loc[mi] == u16::MAX {
        if let (Some(e), Some(f)) = (info.get(l as usize), cc.pf.get(l as usize)) {
            if e.reuse {
                return Ok(*f);
            }
        }
    }
    let g = key[i];
    if g >= SEED_MIN && (g ^ key[mi]) & SH_MASK == 0 {
        let q = info_coords(cc, info, l)?;
        let r = [q[0] - pm[0], q[1] - pm[1], q[2] - pm[2]];
        return Ok(FPlane::bisector_unshifted(
            &r,
            r[0] * r[0] + r[1] * r[1] + r[2] * r[2],
        ));
    }
    Ok(canonical_plane(&entry_src(cc, pv, i, mi)?, pm, &cc.period))
}

/// [`canonical_of`] with the local planes' [`PlaneInfo`] gathered: the same planes, built by the
/// same expressions ([`entry_plane`]'s three cases), so the same bits; the errors of a
/// malformed key are those of [`canonical_of`].
///
/// # Errors
/// As [`canonical_of`].
#[inline]
fn canonical_with_info(
    cc: &ClipCell,
    info: &[PlaneInfo],
    cache: &mut CanonCache,
    pv: &PVert,
) -> Result<Canon> {
    let (mi, others) = key_frame(cc, pv)?;
    let pm = info_coords(cc, info, pv.loc[mi])?;
    let v = cache.get_or_compute(&pv.key, || {
        let f = [
            info_plane(cc, info, pv, others[0], mi, &pm)?,
            info_plane(cc, info, pv, others[1], mi, &pm)?,
            info_plane(cc, info, pv, others[2], mi, &pm)?,
        ];
        position_from_planes(cc, pv, mi, others, &pm, &f)
    })?;
    Ok(Canon {
        v,
        frame: (gen_id(pv.key.0[mi]), pv.base),
        q: pm,
    })
}

/// Offset from the image `from` (coordinates `qa`) to the image `to` (coordinates `qb`), both
/// relative to the cell's seed: `(q_from − q_to) + (s_from − s_to)∘L`, evaluated identically in
/// every cell.
#[inline]
fn frame_offset(period: &Vec3, from: &GenKey, qa: &Vec3, to: &GenKey, qb: &Vec3) -> Vec3 {
    std::array::from_fn(|k| (qa[k] - qb[k]) + (from.1[k] - to.1[k]) as f64 * period[k])
}

/// `cell`'s identity, its buffers emptied (the head of [`begin_cell`], and all of it for
/// [`face_measures`]).
fn clear_cell(cc: &ClipCell, cell: &mut Cell) {
    cell.id = cc.own;
    cell.seed = cc.p;
    cell.vertices.clear();
    cell.vkey_start.clear();
    cell.vkeys.clear();
    cell.vframe.clear();
    cell.faces.clear();
    cell.face_start.clear();
    cell.face_verts.clear();
    cell.touches_wall = false;
}

/// The start of phase 6, shared by [`measures`] and [`skeleton`]: `cell`'s identity, its
/// buffers emptied, and every output vertex's key group and frame.
fn begin_cell(cc: &ClipCell, fs: &FinishScratch, cell: &mut Cell) {
    clear_cell(cc, cell);
    cell.vkeys.reserve(fs.pverts.len());
    for x in &fs.pverts {
        cell.vkeys.push(x.key.unpack());
    }
    if !fs.merged {
        // One key per final vertex (`pverts[i]` is vertex `i`).
        cell.vkey_start.extend(0..=fs.nfinal as u32);
        cell.vframe.extend(fs.pverts.iter().map(|x| x.base));
    } else {
        cell.vkey_start.extend_from_slice(&fs.gstart[..=fs.nfinal]);
        for i in 0..fs.nfinal {
            cell.vframe.push(fs.pverts[fs.gstart[i] as usize].base);
        }
    }
}

/// The end of phase 6, shared by [`measures`] and [`skeleton`]: the absolute vertex positions
/// (canonical position plus its frame's origin, periodic images shifted by whole periods).
fn absolute_positions(cc: &ClipCell, fs: &FinishScratch, cell: &mut Cell) {
    for c in &fs.canon {
        let o: Vec3 = std::array::from_fn(|k| c.q[k] + c.frame.1[k] as f64 * cc.period[k]);
        cell.vertices.push(add(&o, &c.v));
    }
}

/// Phase 6: fills `cell` (its buffers reused): absolute positions, keys, faces with their areas
/// and normals, volume, centroid, edge count.
///
/// # Errors
/// As [`canonical_of`] (positions of merged vertices on a face).
pub(crate) fn measures(cc: &ClipCell, fs: &mut FinishScratch, cell: &mut Cell) -> Result<()> {
    measures_of::<true>(cc, fs, cell)
}

/// Phase 6 for visitors of the faces only (the face rows of `cells --faces`): fills `cell`'s
/// faces — neighbours, shifts, areas, normals — and their loops, its surface area, edge count
/// and wall flag as [`measures`] does, bit for bit (the same code), but leaves the vertices,
/// keys and frames empty and the volume and centroid `NaN` (they are not computed).
///
/// # Errors
/// As [`measures`].
pub(crate) fn face_measures(cc: &ClipCell, fs: &mut FinishScratch, cell: &mut Cell) -> Result<()> {
    measures_of::<false>(cc, fs, cell)
}

/// [`measures`] (`FULL`) or [`face_measures`]: the faces' areas and normals by the same
/// operations either way.
#[inline(always)]
fn measures_of<const FULL: bool>(
    cc: &ClipCell,
    fs: &mut FinishScratch,
    cell: &mut Cell,
) -> Result<()> {
    if FULL {
        begin_cell(cc, fs, cell);
    } else {
        clear_cell(cc, cell);
    }
    let own_key: GenKey = (cc.own as i64, [0; 3]);
    // Cell-relative positions (for the volume and centroid, and the areas of the faces in the
    // cell's own frame).
    fs.rel.clear();
    for c in &fs.canon {
        fs.rel.push(add(
            &c.v,
            &frame_offset(&cc.period, &c.frame, &c.q, &own_key, &cc.p),
        ));
    }
    let (mut vol, mut cen, mut area) = (0.0, [0.0; 3], 0.0);
    let mut halfedges = 0usize;
    cell.face_start.push(0);
    for fi in 0..fs.face_plane.len() {
        let x = fs.face_plane[fi] as usize;
        let (a, b) = (fs.face_start[fi] as usize, fs.face_start[fi + 1] as usize);
        let ids = &fs.face_verts[a..b];
        if FULL {
            // Tetrahedra (seed, v0, vk, vk+1).
            let p0 = fs.rel[ids[0] as usize];
            for k in 1..ids.len() - 1 {
                let (pk, pk1) = (fs.rel[ids[k] as usize], fs.rel[ids[k + 1] as usize]);
                let t6 = dot(&p0, &cross(&pk, &pk1));
                vol += t6;
                let s = add(&add(&p0, &pk), &pk1);
                cen = add(&cen, &scale(&s, t6));
            }
        }
        let pl = &cc.planes[x];
        let (neighbor, shift) = gen_key(pl.gen);
        // Face area in a frame and vertex order both cells of the face agree on, so that twin
        // faces get bit-identical areas: the frame of the smaller of the two seeds (images),
        // the loop in that seed's orientation, starting at the smallest key on the face.
        let (frame, qf) = match pl.src {
            PlaneSrc::Bisector { q, .. } if (neighbor, shift) < own_key => ((neighbor, shift), q),
            _ => (own_key, cc.p),
        };
        let own_is_frame = frame == own_key;
        fs.fpts.clear();
        let av = if !fs.merged {
            // One key per vertex (`pverts[i]` is vertex `i`): the loop in the frame's
            // orientation from its smallest key, read off `ids` cyclically (forwards when the
            // cell's seed is the frame, else backwards).
            let n = ids.len();
            let mut s0 = 0usize;
            let mut best = &fs.pverts[ids[0] as usize].key;
            for (j, &v) in ids.iter().enumerate().skip(1) {
                let k = &fs.pverts[v as usize].key;
                let lt = key_lt(k, best);
                s0 = if lt { j } else { s0 };
                best = if lt { k } else { best };
            }
            if own_is_frame {
                // In the cell's own frame the positions are `rel` (the same expression).
                let rel = &fs.rel;
                area_vector_by(n, |j| {
                    let at = if s0 + j < n { s0 + j } else { s0 + j - n };
                    rel[ids[at] as usize]
                })
            } else {
                let canon = &fs.canon;
                area_vector_by(n, |j| {
                    let at = if j <= s0 { s0 - j } else { s0 + n - j };
                    let c = &canon[ids[at] as usize];
                    let o = frame_offset(&cc.period, &c.frame, &c.q, &frame, &qf);
                    add(&c.v, &o)
                })
            }
        } else {
            fs.order.clear();
            fs.order.extend_from_slice(ids);
            if !own_is_frame {
                fs.order.reverse();
            }
            let on_face = |fs: &FinishScratch, i: u32| -> PVert {
                let g =
                    &fs.pverts[fs.gstart[i as usize] as usize..fs.gstart[i as usize + 1] as usize];
                if g.len() == 1 {
                    g[0]
                } else {
                    face_pvert(g, cc.own, neighbor, shift)
                }
            };
            let mut start = 0usize;
            let mut best: Option<PKey> = None;
            for (j, &i) in fs.order.iter().enumerate() {
                let k = on_face(fs, i).key;
                if best.is_none_or(|b| k < b) {
                    best = Some(k);
                    start = j;
                }
            }
            fs.order.rotate_left(start);
            for j in 0..fs.order.len() {
                let i = fs.order[j];
                let g0 = fs.pverts[fs.gstart[i as usize] as usize];
                let pv = on_face(fs, i);
                let c = if pv.key == g0.key {
                    fs.canon[i as usize]
                } else {
                    canonical_of(cc, &pv)?
                };
                fs.fpts.push(add(
                    &c.v,
                    &frame_offset(&cc.period, &c.frame, &c.q, &frame, &qf),
                ));
            }
            polygon_area_vector(&fs.fpts)
        };
        face_done(
            cc,
            cell,
            x,
            ids,
            av,
            own_is_frame,
            &mut area,
            &mut halfedges,
        );
    }
    cell.area = area;
    cell.n_edges = halfedges / 2;
    if FULL {
        cell.volume = vol / 6.0;
        // Centroid of the tetrahedra: Σ (v0+vk+vk+1)/4 · 6V_t / (6V) (the seed is the origin).
        cell.centroid = if vol != 0.0 {
            add(&cc.p, &scale(&cen, 1.0 / (4.0 * vol)))
        } else {
            cc.p
        };
        absolute_positions(cc, fs, cell);
    } else {
        cell.volume = f64::NAN;
        cell.centroid = [f64::NAN; 3];
    }
    Ok(())
}

/// `a < b` (the keys' order) without branches: the lexicographic comparison of the four
/// packed generators as one boolean expression (in [`measures`]' search of a face's smallest
/// key, a branch per comparison mispredicts).
#[inline(always)]
fn key_lt(a: &PKey, b: &PKey) -> bool {
    let (a, b) = (&a.0, &b.0);
    (a[0] < b[0])
        | ((a[0] == b[0])
            & ((a[1] < b[1])
                | ((a[1] == b[1]) & ((a[2] < b[2]) | ((a[2] == b[2]) & (a[3] < b[3]))))))
}

/// [`polygon_area_vector`] of the `n` points `pt(0), …, pt(n − 1)`, each point evaluated
/// once: the same operations in the same order, so the same bits.
#[inline(always)]
fn area_vector_by(n: usize, pt: impl Fn(usize) -> Vec3) -> Vec3 {
    let mut a = [0.0; 3];
    if n < 3 {
        return a;
    }
    let o = pt(0);
    let mut u = sub(&pt(1), &o);
    for k in 1..n - 1 {
        let w = sub(&pt(k + 1), &o);
        a = add(&a, &cross(&u, &w));
        u = w;
    }
    scale(&a, 0.5)
}

/// The end of a face in [`measures`]: its area and normal from the area vector `av` (in the
/// frame of the smaller seed: outward when `own_is_frame`), appended to `cell`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn face_done(
    cc: &ClipCell,
    cell: &mut Cell,
    x: usize,
    ids: &[u32],
    av: Vec3,
    own_is_frame: bool,
    area: &mut f64,
    halfedges: &mut usize,
) {
    let (neighbor, shift) = gen_key(cc.planes[x].gen);
    let a = norm(&av);
    let normal = if a > 0.0 {
        scale(&av, if own_is_frame { 1.0 / a } else { -1.0 / a })
    } else {
        let n = cc.pf[x].n;
        scale(&n, 1.0 / norm(&n))
    };
    *area += a;
    *halfedges += ids.len();
    if neighbor < 0 {
        cell.touches_wall = true;
    }
    cell.faces.push(Face {
        neighbor,
        shift,
        area: a,
        normal,
    });
    cell.face_verts.extend_from_slice(ids);
    cell.face_start.push(cell.face_verts.len() as u32);
}

/// Phase 6 without the measures (for visitors that need only the combinatorics and the
/// positions, e.g. plane sections): fills `cell` as [`measures`] does — the same vertex
/// positions, keys, frames, faces and loops, bit for bit — but leaves the volume, surface area,
/// centroid and each face's area and normal `NaN` (they are not computed).
pub(crate) fn skeleton(cc: &ClipCell, fs: &FinishScratch, cell: &mut Cell) {
    begin_cell(cc, fs, cell);
    cell.face_start.push(0);
    for fi in 0..fs.face_plane.len() {
        let (neighbor, shift) = gen_key(cc.planes[fs.face_plane[fi] as usize].gen);
        if neighbor < 0 {
            cell.touches_wall = true;
        }
        cell.faces.push(Face {
            neighbor,
            shift,
            area: f64::NAN,
            normal: [f64::NAN; 3],
        });
    }
    cell.face_verts.extend_from_slice(&fs.face_verts);
    cell.face_start.extend(fs.face_start[1..].iter().copied());
    cell.n_edges = fs.face_verts.len() / 2;
    cell.volume = f64::NAN;
    cell.area = f64::NAN;
    cell.centroid = [f64::NAN; 3];
    absolute_positions(cc, fs, cell);
}

impl ClipCell {
    /// Phases 1–5, shared by [`ClipCell::finish_into`] and [`ClipCell::finish_skeleton_into`]:
    /// face loops, zero-edge merges, merge classes, key groups and canonical positions.
    ///
    /// # Errors
    /// As [`ClipCell::finish_into`].
    fn topology_and_positions(&mut self, fs: &mut FinishScratch, tess: u64) -> Result<()> {
        fs.cache.bind(tess);
        face_loops(self, fs)?;
        zero_edge_merges(self, fs)?;
        merge_classes(self, fs)?;
        key_groups(self, fs);
        canonical_positions(self, fs)
    }

    /// [`ClipCell::finish_into`] without the measures (see [`skeleton`]): the output cell's
    /// combinatorics, keys and vertex positions, identical to the full cell's; volume, areas,
    /// centroid and face normals are `NaN`. `tess` as in [`ClipCell::finish_into`].
    ///
    /// # Errors
    /// As [`ClipCell::finish_into`].
    pub(crate) fn finish_skeleton_into(
        &mut self,
        fs: &mut FinishScratch,
        cell: &mut Cell,
        tess: u64,
    ) -> Result<()> {
        self.topology_and_positions(fs, tess)?;
        skeleton(self, fs, cell);
        Ok(())
    }

    /// Builds the output cell into `cell` (its buffers reused), running the phases of this
    /// module in order. `tess` tags the tessellation the cell belongs to (see [`CanonCache`]:
    /// `fs` may reuse the canonical positions of earlier cells with the same tag; `0` reuses
    /// none). Cells of different tessellations must not share a non-zero tag.
    ///
    /// # Errors
    /// [`Error::Internal`] on a broken invariant of the dual form or a malformed vertex key.
    pub(crate) fn finish_into(
        &mut self,
        fs: &mut FinishScratch,
        cell: &mut Cell,
        tess: u64,
    ) -> Result<()> {
        self.topology_and_positions(fs, tess)?;
        measures(self, fs, cell)
    }

    /// [`ClipCell::finish_into`] with the faces only (see [`face_measures`]): the output
    /// cell's faces (areas, normals, loops), surface area and edge count, identical to the full
    /// cell's; no vertices or keys, volume and centroid `NaN`. `tess` as in
    /// [`ClipCell::finish_into`].
    ///
    /// # Errors
    /// As [`ClipCell::finish_into`].
    pub(crate) fn finish_faces_into(
        &mut self,
        fs: &mut FinishScratch,
        cell: &mut Cell,
        tess: u64,
    ) -> Result<()> {
        self.topology_and_positions(fs, tess)?;
        face_measures(self, fs, cell)
    }

    /// [`ClipCell::finish_into`] with fresh buffers (tests).
    ///
    /// # Errors
    /// As [`ClipCell::finish_into`].
    #[cfg(test)]
    pub(crate) fn finish(&mut self) -> Result<Cell> {
        let mut cell = Cell::default();
        self.finish_into(&mut FinishScratch::default(), &mut cell, 0)?;
        Ok(cell)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::predicates::U;

    /// The cell of seed `p` in the walls `[0, 1]³`, before any cut.
    fn unit_box(p: Vec3) -> ClipCell {
        unit_box_of(p, 0)
    }

    fn unit_box_of(p: Vec3, own: u32) -> ClipCell {
        let mut cc = ClipCell::default();
        let planes: [(Gen, PlaneSrc); 6] = std::array::from_fn(|i| {
            let (axis, upper) = (i / 2, i % 2 == 1);
            (
                Gen::Wall(i as u8),
                PlaneSrc::Wall {
                    axis,
                    upper,
                    w: if upper { 1.0 } else { 0.0 },
                },
            )
        });
        cc.reset_box(p, own, [1.0; 3], planes);
        cc
    }

    fn clip(cc: &mut ClipCell, id: u32, q: Vec3) -> bool {
        let p = cc.p;
        let r: Vec3 = std::array::from_fn(|k| q[k] - p[k]);
        let d2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        cc.clip_bisector(id, q, [0; 3], &r, d2, 16.0 * U).unwrap()
    }

    #[test]
    fn box_cell_has_six_square_faces() {
        let mut cc = unit_box([0.25, 0.5, 0.75]);
        let mut fs = FinishScratch::default();
        face_loops(&cc, &mut fs).unwrap();
        assert_eq!(fs.loop_plane, vec![0, 1, 2, 3, 4, 5]);
        assert!(fs.loop_start.windows(2).all(|w| w[1] - w[0] == 4));
        zero_edge_merges(&mut cc, &mut fs).unwrap();
        assert!(!fs.merged);
        let c = cc.finish().unwrap();
        assert_eq!((c.n_faces(), c.n_vertices(), c.n_edges), (6, 8, 12));
        assert_eq!(c.volume, 1.0);
        assert_eq!(c.area, 6.0);
        assert_eq!(c.centroid, [0.5; 3]);
        assert!(c.touches_wall);
        c.validate().unwrap();
        // Every vertex is a box corner, with a key of the seed and three walls.
        for k in 0..8 {
            let key = c.vertex_keys(k)[0];
            assert_eq!(key.0.iter().filter(|g| g.0 < 0).count(), 3);
            assert!(c.vertices[k].iter().all(|&x| x == 0.0 || x == 1.0));
        }
    }

    #[test]
    fn one_cut_gives_the_slab() {
        let mut cc = unit_box([0.5; 3]);
        // Neighbour at x = 0.9: the bisector is x = 0.7.
        assert!(clip(&mut cc, 1, [0.9, 0.5, 0.5]));
        // A far neighbour does not cut.
        assert!(!clip(&mut cc, 2, [0.5, 0.5, 3.0]));
        assert!(cc.radius_bound() >= (0.2f64 * 0.2 + 0.5).sqrt());
        let c = cc.finish().unwrap();
        assert_eq!((c.n_faces(), c.n_vertices()), (6, 8));
        assert!((c.volume - 0.7).abs() < 1e-15);
        assert_eq!(c.faces.iter().filter(|f| f.neighbor == 1).count(), 1);
        let f = c.faces.iter().find(|f| f.neighbor == 1).unwrap();
        assert_eq!(f.normal, [1.0, 0.0, 0.0]);
        c.validate().unwrap();
    }

    #[test]
    fn exact_ties_are_merged() {
        // The bisector with (1.5, 1.5, 0.5) is x + y = 2: it touches the box only along the
        // edge x = y = 1, exactly. The perturbation splits that edge; the merge restores the cube.
        // Which side the perturbation takes depends on the ids: with one order the edge's
        // vertices are cut (zero-length edges, a zero-area face, merged), with the other they
        // stay (nothing to merge). Both must give the cube.
        let mut merged = 0;
        for (own, nb) in [(0u32, 1u32), (1, 0)] {
            let mut cc = unit_box_of([0.5; 3], own);
            clip(&mut cc, nb, [1.5, 1.5, 0.5]);
            assert!(cc.degenerate);
            let mut fs = FinishScratch::default();
            let mut c = Cell::default();
            cc.finish_into(&mut fs, &mut c, 0).unwrap();
            assert_eq!((c.n_faces(), c.n_vertices(), c.n_edges), (6, 8, 12));
            assert_eq!(c.volume, 1.0);
            assert!(c.faces.iter().all(|f| f.neighbor < 0));
            c.validate().unwrap();
            if fs.merged {
                merged += 1;
                // Merged vertices keep every key.
                assert!(c.vkeys.len() > 8);
            }
        }
        assert_eq!(merged, 1);
    }

    #[test]
    fn malformed_keys_are_errors() {
        let cc = unit_box([0.5; 3]);
        let wall = (-1i64, [0; 3]);
        let pv = PVert {
            fin: 0,
            key: PKey::pack(&VertexKey([wall, (-2, [0; 3]), (-3, [0; 3]), (-4, [0; 3])])).unwrap(),
            base: [0; 3],
            loc: [0, 1, 2, 3],
        };
        assert!(canonical_of(&cc, &pv).is_err(), "a key without a seed");
        let pv = PVert {
            fin: 0,
            key: PKey::pack(&VertexKey([wall, (-3, [0; 3]), (0, [0; 3]), (5, [0; 3])])).unwrap(),
            base: [0; 3],
            loc: [0, 2, u16::MAX, 4],
        };
        assert!(
            canonical_of(&cc, &pv).is_err(),
            "a seed whose plane is a wall"
        );
    }

    /// The own-frame shortcut of `entry_plane` (the clipping's planes) must not change a bit:
    /// with seeds whose coordinates are −0 and +0 (where `fl(fl(q + 0) − p)` and `fl(q − p)`
    /// differ in the sign of a zero), every vertex has the same position in every cell.
    #[test]
    fn signed_zero_coordinates_keep_vertex_bits_across_cells() {
        use crate::cells::{Domain, Tessellation};
        let mut pts: Vec<Vec3> = vec![
            [0.0, 0.1, 0.2],
            [-0.0, 0.6, -0.3],
            [0.3, -0.0, 0.5],
            [-0.5, 0.0, -0.0],
            [-0.0, -0.0, 0.7],
            [0.0, -0.6, 0.0],
        ];
        let mut x = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..40 {
            let mut c = [0.0; 3];
            for v in c.iter_mut() {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                *v = (x >> 11) as f64 / (1u64 << 53) as f64 * 1.8 - 0.9;
            }
            pts.push(c);
        }
        let t = Tessellation::from_points(&pts, Domain::walls([-1.0; 3], [1.0; 3])).unwrap();
        let mut seen: std::collections::HashMap<VertexKey, [u64; 3]> = Default::default();
        let mut shared = 0;
        for id in 0..pts.len() as u32 {
            let c = t.cell(id).unwrap();
            for k in 0..c.n_vertices() {
                let bits = c.vertices[k].map(f64::to_bits);
                for key in c.vertex_keys(k) {
                    if let Some(b) = seen.insert(*key, bits) {
                        shared += 1;
                        assert_eq!(b, bits, "vertex {key:?} differs between cells");
                    }
                }
            }
        }
        assert!(shared > 100, "only {shared} shared vertices");
    }

    /// A small xorshift generator for the invariant tests.
    fn xorshift(x: &mut u64) -> u64 {
        *x ^= *x << 13;
        *x ^= *x >> 7;
        *x ^= *x << 17;
        *x
    }

    fn random_gen(x: &mut u64, lim: i32) -> GenKey {
        let r = xorshift(x);
        let id = match r % 4 {
            0 => -(((r >> 8) % 6) as i64) - 1,
            1 => ((r >> 8) % 5) as i64,
            2 => u32::MAX as i64 - ((r >> 8) % 3) as i64,
            _ => ((r >> 8) % (1 << 32)) as i64,
        };
        let span = (2 * lim + 1) as u64;
        let sh = if id < 0 {
            [0; 3]
        } else {
            std::array::from_fn(|k| ((r >> (40 + 7 * k)) % span) as i32 - lim)
        };
        (id, sh)
    }

    /// The cache switches itself off after a probe period with too few hits (and stays off
    /// for the binding, still computing every position), and stays on with enough hits.
    #[test]
    fn canon_cache_switches_off_at_a_low_hit_rate() {
        let key_of = |i: u64| PKey([1, 2, 3, 4 + i]);
        let mut calls = 0u64;
        let mut c = CanonCache::default();
        c.bind(3);
        // All distinct keys: no hits.
        for i in 0..CANON_CACHE_PROBE as u64 {
            let v = c
                .get_or_compute(&key_of(i), || -> Result<Vec3> {
                    calls += 1;
                    Ok([i as f64; 3])
                })
                .unwrap();
            assert_eq!(v, [i as f64; 3]);
        }
        assert!(!c.is_on(), "no hits in a probe period: off");
        assert_eq!(calls, CANON_CACHE_PROBE as u64);
        let v = c.get_or_compute(&key_of(0), || -> Result<Vec3> { Ok([-1.0; 3]) });
        assert_eq!(v.unwrap(), [-1.0; 3], "off: computed, not cached");
        c.bind(3);
        assert!(!c.is_on(), "the same binding stays off");
        c.bind(4);
        assert!(c.is_on(), "a new binding starts on");
        // One key in five repeated right away: 20 % hits, kept on over several periods.
        let mut hits = 0u64;
        for i in 0..3 * CANON_CACHE_PROBE as u64 {
            let k = key_of(i - i % 5 * (i % 5 == 1) as u64);
            let mut computed = false;
            let v = c
                .get_or_compute(&k, || -> Result<Vec3> {
                    computed = true;
                    Ok([k.0[3] as f64; 3])
                })
                .unwrap();
            assert_eq!(v, [k.0[3] as f64; 3]);
            hits += !computed as u64;
        }
        assert!(c.is_on(), "{hits} hits: on");
        assert!(hits > (3 * CANON_CACHE_PROBE / 6) as u64, "{hits}");
    }

    /// Packed generators round-trip and compare exactly as the `(id, shift)` tuples, over the
    /// whole range (walls, seed 0 and `u32::MAX`, shifts to ±511/−512); out-of-range shifts do
    /// not pack.
    #[test]
    fn canon_cache_is_off_until_bound_and_forgets_on_rebind() {
        let key = PKey([1, 2, 3, 4]);
        let other = PKey([1, 2, 3, 5]);
        let mut c = CanonCache::default();
        let mut calls = 0;
        let mut get = |c: &mut CanonCache, k: &PKey, v: f64| {
            c.get_or_compute(k, || -> Result<Vec3> {
                calls += 1;
                Ok([v; 3])
            })
            .unwrap()
        };
        // Off (tag 0): always computed.
        assert_eq!(get(&mut c, &key, 1.0), [1.0; 3]);
        assert_eq!(get(&mut c, &key, 2.0), [2.0; 3]);
        c.bind(7);
        assert_eq!(get(&mut c, &key, 3.0), [3.0; 3]);
        assert_eq!(get(&mut c, &key, 4.0), [3.0; 3], "cached");
        assert_eq!(get(&mut c, &other, 5.0), [5.0; 3], "another key");
        c.bind(7);
        assert_eq!(
            get(&mut c, &key, 6.0),
            [3.0; 3],
            "the same tag keeps the entries"
        );
        c.bind(8);
        assert_eq!(get(&mut c, &key, 7.0), [7.0; 3], "another tag forgets them");
        c.bind(0);
        assert_eq!(get(&mut c, &key, 8.0), [8.0; 3]);
        assert_eq!(get(&mut c, &key, 9.0), [9.0; 3], "off again");
        // An error is returned and not cached.
        c.bind(9);
        assert!(c
            .get_or_compute(&key, || Err(Error::Internal("x".into())))
            .is_err());
        assert_eq!(get(&mut c, &key, 10.0), [10.0; 3]);
        assert_eq!(calls, 8);
    }

    #[test]
    fn packed_generators_keep_the_tuple_order() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut gens: Vec<GenKey> = (0..4000).map(|_| random_gen(&mut x, 511)).collect();
        gens.push((0, [-512, -512, -512]));
        gens.push((u32::MAX as i64, [511; 3]));
        for a in &gens {
            let pa = pack_gen(a.0, a.1).unwrap();
            assert_eq!((gen_id(pa), gen_shift(pa)), *a);
            assert_eq!(pa >= SEED_MIN, a.0 >= 0);
        }
        for w in gens.windows(2) {
            let (pa, pb) = (
                pack_gen(w[0].0, w[0].1).unwrap(),
                pack_gen(w[1].0, w[1].1).unwrap(),
            );
            assert_eq!(pa.cmp(&pb), w[0].cmp(&w[1]), "{:?} {:?}", w[0], w[1]);
        }
        assert!(pack_gen(3, [0, 512, 0]).is_none());
        assert!(pack_gen(3, [-513, 0, 0]).is_none());
        let k = VertexKey([gens[0], gens[1], gens[2], gens[3]]);
        assert_eq!(PKey::pack(&k).unwrap().unpack(), k);
    }

    /// `vertex_key` on packed generators is the tuple construction: sort the four entries,
    /// translate the seeds by the smallest seed's shift (the order does not change).
    #[test]
    fn packed_vertex_key_is_the_tuple_key() {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..3000 {
            let own = (xorshift(&mut x) % 50) as u32;
            // Distinct generators, none the own seed unshifted.
            let mut g: Vec<GenKey> = Vec::new();
            while g.len() < 3 {
                let c = random_gen(&mut x, SH_LIMIT);
                if c != (own as i64, [0; 3]) && !g.contains(&c) {
                    g.push(c);
                }
            }
            let pkey: Vec<PGen> = g.iter().map(|a| pack_gen(a.0, a.1).unwrap()).collect();
            let own_p = pack_gen(own as i64, [0; 3]).unwrap();
            let (key, base, loc) = vertex_key(own_p, &pkey, [0, 1, 2]);
            // The reference.
            let mut e: Vec<(GenKey, u16)> = vec![((own as i64, [0; 3]), u16::MAX)];
            e.extend(g.iter().enumerate().map(|(i, a)| (*a, i as u16)));
            e.sort();
            let m = e.iter().position(|a| a.0 .0 >= 0).unwrap();
            let b = e[m].0 .1;
            for a in e.iter_mut() {
                if a.0 .0 >= 0 {
                    a.0 .1 = std::array::from_fn(|k| a.0 .1[k] - b[k]);
                }
            }
            assert_eq!(key.unpack(), VertexKey(std::array::from_fn(|i| e[i].0)));
            assert_eq!(base, b);
            assert_eq!(loc, std::array::from_fn(|i| e[i].1));
        }
    }

    /// The branch-free comparison of `measures` is the keys' order, on keys sharing prefixes
    /// of every length (as the keys of one face do).
    #[test]
    fn branch_free_key_order_is_the_key_order() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..20_000 {
            let mut g = || xorshift(&mut x) % 3;
            let a = PKey([g(), g(), g(), g()]);
            let b = PKey([g(), g(), g(), g()]);
            assert_eq!(key_lt(&a, &b), a < b, "{a:?} {b:?}");
            assert!(!key_lt(&a, &a));
        }
    }

    #[test]
    fn box_test_never_prunes_a_clipping_seed() {
        let mut cc = unit_box([0.5; 3]);
        clip(&mut cc, 1, [0.9, 0.5, 0.5]);
        let slack = 64.0 * U;
        // A box holding a seed that clips (x = 0.6 cuts the slab [0, 0.7]).
        let lo = [0.05, -0.05, -0.05];
        let hi = [0.15, 0.05, 0.05];
        assert!(cc.box_may_clip(&lo, &hi, slack));
        // A box far away: no seed in it can clip.
        assert!(!cc.box_may_clip(&[5.0; 3], &[6.0; 3], slack));
    }
}
