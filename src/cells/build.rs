//! The tessellation builder: neighbour order from the grid, the security radius, and the
//! parallel, streaming visit of cells.

use super::cell::Cell;
use super::clip::{ClipCell, ClipPoly};
use super::domain::Domain;
use super::finish::FinishScratch;
use super::stats::CellNumbers;
use crate::config::{
    ID_WINDOW_BYTES, PRE_CLIP_MIN_REJECTED, PRE_CLIP_PROBES, PRE_CLIP_PROBE_SPACINGS,
    PROGRESS_MIN_CELLS, SECTION_BATCH_CELLS, STREAM_CHUNK,
};
use crate::error::{Error, Result};
use crate::geom::predicates::{Gen, PlaneSrc, U};
use crate::geom::{Aabb, Similarity, Vec3};
use crate::seeds::grid::{Grid, KdNode, KdTree, FAR_SHELL, KD_LEAF};
use crate::seeds::SeedSet;
use rayon::prelude::*;

/// The exact description of a cell vertex (see [`Tessellation::vertex_frame`]).
#[derive(Clone, Debug)]
pub struct VertexFrame {
    /// The vertex's three planes, exact, in the frame of its key's smallest seed.
    pub planes: [crate::geom::predicates::XPlane; 3],
    /// Their `f64` homogeneous vertex with certified error bounds (for filters).
    pub hint: crate::geom::predicates::FVertex,
    /// Exact absolute position of the frame's origin.
    pub origin: [crate::geom::Expansion; 3],
}

/// Which cells to compute.
#[derive(Clone, Debug, PartialEq)]
pub enum Selection {
    /// Every reported cell (all seeds, or the inner-box seeds under an amplify guard).
    All,
    /// The cells of these seed ids, in this order.
    Ids(Vec<u32>),
    /// The cells whose seed lies in this closed box.
    SeedsIn(Aabb),
}

/// Order in which a visit hands cells to its sink.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    /// Increasing seed id (or the order of [`Selection::Ids`]).
    Id,
    /// Grid (spatial) order: faster for large runs whose sink does not care about order.
    /// Still deterministic.
    Spatial,
}

/// A tessellation of validated seeds in a domain. Cells are computed on demand, never stored.
///
/// ```
/// use vorocosm::cells::{Domain, Tessellation};
/// use vorocosm::seeds::SeedSet;
/// let d = Domain::cube(1.0);
/// let s = SeedSet::poisson(200, &d.bounds, 1).unwrap();
/// let t = Tessellation::new(s, d).unwrap();
/// let v: f64 = t.cells().map(|c| c.unwrap().volume).sum();
/// assert!((v - 1.0).abs() < 1e-12);
/// ```
#[derive(Debug)]
pub struct Tessellation {
    /// The domain in frame coordinates (the engine works in the frame; see `frame`).
    domain: Domain,
    grid: Grid,
    period: Vec3,
    /// Under an amplify guard: the inner box whose seeds are reported (frame coordinates).
    inner: Option<Aabb>,
    /// Frame → user coordinates (identity unless built by [`Tessellation::lattice`]): applied
    /// to every cell and number handed out, and to every user primitive handed in.
    frame: Similarity,
    /// The domain and the inner box in user coordinates (what [`Tessellation::domain`] and
    /// [`Tessellation::inner`] return).
    user_domain: Domain,
    user_inner: Option<Aabb>,
    /// Largest absolute coordinate of the domain's bounds (part of every cell's error scale).
    bound_scale: f64,
    n: usize,
    progress: bool,
    /// Memory of one window of an id-order visit of small products, bytes (see `run`).
    id_window_bytes: usize,
    /// The pre-clip radius bounds of `visit_where` (built on its first use).
    reach: std::sync::OnceLock<super::reach::Reach>,
    /// Cells per batch of a dual-form visit ([`Tessellation::visit_where_dual`]): clipped one
    /// after the other before any is handed to the visitor (at least 1).
    dual_batch: usize,
    /// Whether a filtered dual-form visit tests its filter before clipping each cell: `None`
    /// decided per visit ([`Tessellation::pre_clip_pays`]), else forced (tests, measurements).
    pre_clip: Option<bool>,
    /// This tessellation's tag for the finish's cache of canonical positions (unique in the
    /// process, never 0: see `finish::CanonCache`).
    tag: u64,
}

/// The next [`Tessellation`]'s tag.
static NEXT_TAG: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

/// Per-thread scratch buffers.
#[derive(Debug, Default)]
pub struct Scratch {
    cc: ClipCell,
    /// Buffers of the finishing phases, and the output cell (refilled in place).
    fin: FinishScratch,
    cell: Cell,
    /// Candidates of the current shell: squared distance, position in the grid, run.
    cand: Vec<(f64, u32, u32)>,
    /// Runs of blocks of the current shell with their image shift.
    segs: Vec<Seg>,
    /// Distance class of each candidate of `cand`.
    class: Vec<u8>,
    /// Candidates of `cand` by distance class.
    order: Vec<u32>,
    /// Per-axis data of the current shell (see `clip_at`).
    axis: [Vec<(usize, i32, f64)>; 3],
    /// Nodes and images to visit of a k-d tree search (see `tree_search`).
    heap: std::collections::BinaryHeap<std::cmp::Reverse<(u64, u32, [i16; 3])>>,
    /// Candidate seeds of a k-d tree search in exact nearest-first order.
    pheap: std::collections::BinaryHeap<std::cmp::Reverse<(u64, u32, [i16; 3])>>,
    /// The clipped polytopes of the current batch of a dual-form visit (see `KeptDual`).
    polys: Vec<ClipPoly>,
    /// Per polytope of `polys`: its cell's place in the batch.
    held: Vec<u32>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// Runs `f` with this thread's reusable [`Scratch`] (its tables are allocated once per thread,
/// not once per parallel job).
fn with_scratch<R>(f: impl FnOnce(&mut Scratch) -> R) -> R {
    SCRATCH.with(|s| match s.try_borrow_mut() {
        Ok(mut g) => f(&mut g),
        Err(_) => f(&mut Scratch::default()),
    })
}

/// Offset of the image `q + sl` (`sl = shift∘period`) from the seed `p`, as the gatherer and the
/// rejection pass both compute it: [`ClipCell::clip_bisector`]'s slack assumes `d2` is the
/// rounded squared norm of exactly this vector.
#[inline(always)]
fn offset(q: &Vec3, sl: &Vec3, p: &Vec3) -> Vec3 {
    std::array::from_fn(|a| (q[a] + sl[a]) - p[a])
}

/// Two seeds at one position (a candidate at distance 0 without image shift).
fn duplicate(own: u32, id: u32, p: &Vec3) -> Error {
    Error::DuplicateSeed {
        first: own.min(id) as usize,
        second: own.max(id) as usize,
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

/// Squared norm, as the gatherer computes it (the rejection pass's slack assumes these bits).
#[inline(always)]
fn norm2(r: &Vec3) -> f64 {
    r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
}

/// The fixed data of one cell's neighbour search (see `Tessellation::clip_at`).
struct Search {
    /// The far tree's candidates in exact nearest-first order.
    exact_order: bool,
    /// Grid position of the seed.
    pos: usize,
    /// Its block, and the blocks per axis.
    pb: [usize; 3],
    nb: [i64; 3],
    periodic: bool,
    /// Last shell that exists (walls) or `i64::MAX` (periodic).
    max_shell: i64,
    /// Distance from the seed to its block's boundary; smallest block width.
    gap: f64,
    bw_min: f64,
    /// Absolute slack of the distance pruning; coordinate scale of the offsets' errors.
    slack: f64,
    scale: f64,
}

/// The image shift of runs of blocks gathered with it (consecutive runs of one shift share
/// one record).
#[derive(Clone, Copy, Debug, Default)]
struct Seg {
    shift: [i32; 3],
    /// `shift∘period`.
    sl: Vec3,
    /// Bound on the error of each component of an offset computed with `sl`.
    tol: f64,
}

/// Certified vertex position error, in units of u·max|v|, above which the summary fast path
/// takes the full cell (exact positions for ill-conditioned vertices).
const SUMMARY_EXACT_THRESHOLD: f64 = (1u64 << 20) as f64;

/// Fewest candidates within the reach of a k-d tree leaf for which the tree search first tests
/// the leaf's box against the cell (one pass over the vertices instead of one per candidate).
const LEAF_BOX_MIN: usize = 6;

/// A binary heap whose greatest element may be held apart: a push of an element greater than
/// every other keeps it out of the heap until it is popped (the k-d tree search pops a node
/// and pushes its children, the nearer of which is often the next node: one heap push and pop
/// fewer). Pops give the same sequence as the heap alone (the greatest element each time).
struct HeldHeap<'a, T: Ord + Copy> {
    heap: &'a mut std::collections::BinaryHeap<T>,
    held: Option<T>,
}

impl<'a, T: Ord + Copy> HeldHeap<'a, T> {
    /// The empty heap on `heap`'s buffer.
    fn new(heap: &'a mut std::collections::BinaryHeap<T>) -> Self {
        heap.clear();
        HeldHeap { heap, held: None }
    }

    #[inline]
    fn peek(&self) -> Option<&T> {
        match (&self.held, self.heap.peek()) {
            (Some(h), Some(t)) => Some(if h >= t { h } else { t }),
            (Some(h), None) => Some(h),
            (None, t) => t,
        }
    }

    #[inline]
    fn pop(&mut self) -> Option<T> {
        match self.held {
            Some(h) if self.heap.peek().is_none_or(|t| h >= *t) => {
                self.held = None;
                Some(h)
            }
            _ => self.heap.pop(),
        }
    }

    #[inline]
    fn push(&mut self, x: T) {
        match self.held {
            None => self.held = Some(x),
            Some(h) if x > h => {
                self.heap.push(h);
                self.held = Some(x);
            }
            Some(_) => self.heap.push(x),
        }
    }
}

/// Distance classes of a shell's candidates (see `shells`).
const BUCKETS: usize = 32;

/// Fewest candidates within the reach of a run of blocks (beyond a cell's first shell) that the
/// gather tests as a whole against the cell (`ClipCell::box_may_clip`, one pass over the
/// vertices, against one per candidate), see `Tessellation::gather_shell`.
const RUN_BOX_MIN: usize = 16;

/// Cells per window of an id-order visit of small products of `slot` bytes each: the slot, and
/// the window's order and ranks (8 bytes; 16 when sorted, see `WindowOrder`), within `bytes`;
/// never fewer than [`STREAM_CHUNK`].
fn id_window(bytes: usize, slot: usize) -> usize {
    (bytes / (slot + 12)).max(STREAM_CHUNK)
}

/// What the cell loop ([`Tessellation::run`]) produces per cell: the one place where `visit`
/// and `visit_numbers` differ.
trait Produce: Sync {
    /// The value handed to the sink.
    type Out: Send;
    /// Whether `Out` is small and owns no heap memory (numbers): an id-order visit then
    /// computes a much larger window of cells in grid order ([`ID_WINDOW_BYTES`]).
    const SMALL: bool = false;
    /// Whether [`Produce::bytes`] measures the products (owned buffers, e.g. encoded rows): an
    /// id-order visit then sizes its windows so that their products fit in the window bytes.
    const SIZED: bool = false;
    /// The memory a product holds beyond its own `size_of` (heap bytes), when `SIZED`.
    fn bytes(&self, _out: &Self::Out) -> usize {
        0
    }
    /// Computes the value for the seed at grid position `pos`.
    fn produce(&self, t: &Tessellation, pos: usize, s: &mut Scratch) -> Result<Self::Out>;
    /// Cells per call of [`Produce::produce_batch`] (1: the cells one at a time).
    fn batch(&self, _t: &Tessellation) -> usize {
        1
    }
    /// Appends to `out` the values of the seeds at grid positions `pos(0..n)`, in that order:
    /// those of [`Produce::produce`] (a producer may compute them in phases over the batch).
    fn produce_batch(
        &self,
        t: &Tessellation,
        n: usize,
        pos: impl Fn(usize) -> usize,
        s: &mut Scratch,
        out: &mut Vec<Result<Self::Out>>,
    ) {
        for j in 0..n {
            out.push(self.produce(t, pos(j), s));
        }
    }
}

/// A producer whose products are measured by `bytes` ([`Produce::SIZED`]).
struct Budgeted<P, B> {
    prod: P,
    bytes: B,
}

impl<P: Produce, B: Fn(&P::Out) -> usize + Sync> Produce for Budgeted<P, B> {
    type Out = P::Out;
    const SIZED: bool = true;
    fn bytes(&self, out: &P::Out) -> usize {
        (self.bytes)(out)
    }
    fn produce(&self, t: &Tessellation, pos: usize, s: &mut Scratch) -> Result<P::Out> {
        self.prod.produce(t, pos, s)
    }
}

/// The full [`Cell`], mapped by the visitor's function.
struct FullCells<M>(M);

impl<T: Send, M: Fn(&Cell) -> T + Sync> Produce for FullCells<M> {
    type Out = T;
    fn produce(&self, t: &Tessellation, pos: usize, s: &mut Scratch) -> Result<T> {
        t.compute_into(pos, s)?;
        Ok((self.0)(&s.cell))
    }
}

/// The [`Cell`] with its faces only (`ClipCell::finish_faces_into`), mapped by the visitor's
/// function.
struct FaceCells<M>(M);

impl<T: Send, M: Fn(&Cell) -> T + Sync> Produce for FaceCells<M> {
    type Out = T;
    fn produce(&self, t: &Tessellation, pos: usize, s: &mut Scratch) -> Result<T> {
        t.clip_at(pos, s)?;
        s.cc.finish_faces_into(&mut s.fin, &mut s.cell, t.tag)?;
        super::frame::cell_to_user(&t.frame, &mut s.cell);
        Ok((self.0)(&s.cell))
    }
}

/// The [`Cell`] with its faces only and the summary's numbers of the same clipping (see
/// [`Tessellation::visit_faces_with_numbers_sized`]): a cell whose numbers need the finished
/// cell (degenerate or ill-conditioned) is finished in full.
struct NumberedFaceCells<M>(M);

impl<T: Send, M: Fn(&CellNumbers, &Cell) -> T + Sync> Produce for NumberedFaceCells<M> {
    type Out = T;
    fn produce(&self, t: &Tessellation, pos: usize, s: &mut Scratch) -> Result<T> {
        t.clip_at(pos, s)?;
        let fast = t.clipped_numbers(s)?;
        let n = match fast {
            Some(n) => {
                s.cc.finish_faces_into(&mut s.fin, &mut s.cell, t.tag)?;
                super::frame::cell_to_user(&t.frame, &mut s.cell);
                n
            }
            None => {
                s.cc.finish_into(&mut s.fin, &mut s.cell, t.tag)?;
                super::frame::cell_to_user(&t.frame, &mut s.cell);
                CellNumbers::from(&s.cell)
            }
        };
        Ok((self.0)(&n, &s.cell))
    }
}

/// The full [`Cell`] with the summary's numbers of the same clipping (see
/// [`Tessellation::visit_with_numbers`]), mapped by the visitor's function.
struct NumberedCells<M>(M);

impl<T: Send, M: Fn(&CellNumbers, &Cell) -> T + Sync> Produce for NumberedCells<M> {
    type Out = T;
    fn produce(&self, t: &Tessellation, pos: usize, s: &mut Scratch) -> Result<T> {
        t.clip_at(pos, s)?;
        // The fast numbers before the finish (which rewrites the clipped cell); a degenerate or
        // ill-conditioned cell takes the finished cell's, as `numbers_at` does.
        let fast = t.clipped_numbers(s)?;
        s.cc.finish_into(&mut s.fin, &mut s.cell, t.tag)?;
        super::frame::cell_to_user(&t.frame, &mut s.cell);
        let n = fast.unwrap_or_else(|| CellNumbers::from(&s.cell));
        Ok((self.0)(&n, &s.cell))
    }
}

/// The full [`Cell`] of the cells a filter keeps (see [`Tessellation::visit_where`]).
struct KeptCells<K, M> {
    keep: K,
    map: M,
    /// Finish the kept cells without their measures (`ClipCell::finish_skeleton_into`).
    skeleton: bool,
}

impl<T, K, M> Produce for KeptCells<K, M>
where
    T: Send,
    K: Fn(&Vec3, f64) -> bool + Sync,
    M: Fn(&Cell) -> T + Sync,
{
    type Out = Option<T>;
    fn produce(&self, t: &Tessellation, pos: usize, s: &mut Scratch) -> Result<Option<T>> {
        if !clip_if_kept(t, pos, s, &self.keep)? {
            return Ok(None);
        }
        if self.skeleton {
            s.cc.finish_skeleton_into(&mut s.fin, &mut s.cell, t.tag)?;
        } else {
            s.cc.finish_into(&mut s.fin, &mut s.cell, t.tag)?;
        }
        super::frame::cell_to_user(&t.frame, &mut s.cell);
        Ok(Some((self.map)(&s.cell)))
    }
}

/// Clips the cell at grid position `pos` unless `keep` rejects it: a cell certified before
/// clipping to miss the region (its pre-clip ball) is not clipped; after clipping the filter sees
/// the seed and the clipping's certified radius (user units). `false` when rejected.
fn clip_if_kept<K>(t: &Tessellation, pos: usize, s: &mut Scratch, keep: &K) -> Result<bool>
where
    K: Fn(&Vec3, f64) -> bool,
{
    if let Some(rho) = t.pre_clip_bound(pos) {
        let (p, r) = t.filter_ball(&t.grid.pts[pos], rho);
        if !keep(&p, r) {
            return Ok(false);
        }
    }
    t.clip_at(pos, s)?;
    let (p, r) = t.filter_ball(&s.cc.p, s.cc.radius_bound());
    Ok(keep(&p, r))
}

/// The cells a filter keeps, in their dual form when that is the finished polytope (see
/// [`Tessellation::visit_where_dual`]).
struct KeptDual<K, M> {
    keep: K,
    map: M,
    /// Cells per batch (1: one at a time).
    batch: usize,
    /// Test `keep` with the pre-clip bound before clipping (`false`: the visit's cells were
    /// chosen by the caller, see [`Tessellation::visit_dual_candidates`]).
    pre_clip: bool,
}

/// What the clipping phase of [`KeptDual`] leaves for one cell.
enum DualStep<T> {
    /// The value (rejected, finished or failed).
    Done(Result<Option<T>>),
    /// A dual-form cell, left clipped in the scratch's cell.
    Clipped,
}

impl<K, M> KeptDual<K, M> {
    /// Filters and clips the cell at grid position `pos`; the cells that are not in dual form
    /// are finished and mapped here.
    fn clip<T>(&self, t: &Tessellation, pos: usize, s: &mut Scratch) -> DualStep<T>
    where
        K: Fn(&Vec3, f64) -> bool,
        M: Fn(super::dual::CellForm<'_>) -> T,
    {
        if self.pre_clip {
            if let Some(rho) = t.pre_clip_bound(pos) {
                let (p, r) = t.filter_ball(&t.grid.pts[pos], rho);
                if !(self.keep)(&p, r) {
                    return DualStep::Done(Ok(None));
                }
            }
        }
        if let Err(e) = t.clip_at(pos, s) {
            return DualStep::Done(Err(e));
        }
        if s.cc.degenerate || !t.frame.is_identity() {
            // The post-clip filter of `clip_if_kept` before finishing the cell.
            let (p, r) = t.filter_ball(&s.cc.p, s.cc.radius_bound());
            if !(self.keep)(&p, r) {
                return DualStep::Done(Ok(None));
            }
            if let Err(e) = s.cc.finish_skeleton_into(&mut s.fin, &mut s.cell, t.tag) {
                return DualStep::Done(Err(e));
            }
            super::frame::cell_to_user(&t.frame, &mut s.cell);
            return DualStep::Done(Ok(Some((self.map)(super::dual::CellForm::Skeleton(
                &s.cell,
            )))));
        }
        DualStep::Clipped
    }
}

impl<T, K, M> Produce for KeptDual<K, M>
where
    T: Send,
    K: Fn(&Vec3, f64) -> bool + Sync,
    M: Fn(super::dual::CellForm<'_>) -> T + Sync,
{
    type Out = Option<T>;
    fn produce(&self, t: &Tessellation, pos: usize, s: &mut Scratch) -> Result<Option<T>> {
        match self.clip(t, pos, s) {
            DualStep::Done(r) => r,
            DualStep::Clipped => {
                if s.polys.is_empty() {
                    s.polys.push(ClipPoly::default());
                }
                s.polys[0].take_from(&mut s.cc);
                let dc = super::dual::DualCell::new(&s.polys[0], t);
                Ok(Some((self.map)(super::dual::CellForm::Dual(dc))))
            }
        }
    }

    fn batch(&self, _t: &Tessellation) -> usize {
        self.batch
    }

    /// The batch in two phases: every cell clipped (its polytope moved aside), then every
    /// dual-form cell mapped (sectioned), so that neither phase's code and tables are evicted
    /// once per cell by the other's.
    fn produce_batch(
        &self,
        t: &Tessellation,
        n: usize,
        pos: impl Fn(usize) -> usize,
        s: &mut Scratch,
        out: &mut Vec<Result<Option<T>>>,
    ) {
        let base = out.len();
        s.held.clear();
        for j in 0..n {
            match self.clip(t, pos(j), s) {
                DualStep::Done(r) => out.push(r),
                DualStep::Clipped => {
                    let h = s.held.len();
                    if s.polys.len() <= h {
                        s.polys.push(ClipPoly::default());
                    }
                    s.polys[h].take_from(&mut s.cc);
                    s.held.push(j as u32);
                    out.push(Ok(None));
                }
            }
        }
        for (h, &j) in s.held.iter().enumerate() {
            let dc = super::dual::DualCell::new(&s.polys[h], t);
            out[base + j as usize] = Ok(Some((self.map)(super::dual::CellForm::Dual(dc))));
        }
    }
}

/// The summary numbers of the fast path.
struct Numbers;

impl Produce for Numbers {
    type Out = CellNumbers;
    const SMALL: bool = true;
    fn produce(&self, t: &Tessellation, pos: usize, s: &mut Scratch) -> Result<CellNumbers> {
        t.numbers_at(pos, s)
    }
}

/// The summary numbers of the fast path with the cell's seed id and position (user
/// coordinates): the rows of a cells table.
struct SeedNumbers;

impl Produce for SeedNumbers {
    type Out = (u32, Vec3, CellNumbers);
    const SMALL: bool = true;
    fn produce(&self, t: &Tessellation, pos: usize, s: &mut Scratch) -> Result<Self::Out> {
        let n = t.numbers_at(pos, s)?;
        let g = &t.grid;
        Ok((g.ids[pos], t.frame.point_to_user(&g.pts[pos]), n))
    }
}

/// The computing order of a window of an unsorted visit ([`Tessellation::run`]): its grid
/// positions in increasing order (`sorted`, each once) and, for each cell of the window in the
/// visit order, the place of its position in `sorted` (`rank`). Dense windows are ordered by a
/// bitmap of the grid (with a count of the set bits before each word), others (and windows that
/// name a cell twice) by sorting.
#[derive(Default)]
struct WindowOrder {
    sorted: Vec<u32>,
    rank: Vec<u32>,
    /// One bit per grid position, and the set bits before each word.
    bits: Vec<u64>,
    before: Vec<u32>,
    /// (position, place) pairs of the sorting path.
    pairs: Vec<(u32, u32)>,
}

impl WindowOrder {
    /// Orders `chunk`, grid positions below `n`.
    fn set(&mut self, chunk: &[u32], n: usize) {
        let words = n.div_ceil(64);
        self.sorted.clear();
        self.rank.clear();
        // The bitmap is scanned whole: worth it when the window has a cell per ~16 words.
        if chunk.len().saturating_mul(16) >= words && self.set_by_bitmap(chunk, words) {
            return;
        }
        self.pairs.clear();
        self.pairs
            .extend(chunk.iter().enumerate().map(|(i, &k)| (k, i as u32)));
        self.pairs.sort_unstable();
        self.rank.resize(chunk.len(), 0);
        // A position named twice is computed twice (each place takes its own product).
        for (r, &(k, i)) in self.pairs.iter().enumerate() {
            self.sorted.push(k);
            self.rank[i as usize] = r as u32;
        }
    }

    /// The bitmap path of [`WindowOrder::set`]; `false` (nothing set) when a position repeats.
    fn set_by_bitmap(&mut self, chunk: &[u32], words: usize) -> bool {
        self.bits.clear();
        self.bits.resize(words, 0);
        let mut twice = false;
        for &k in chunk {
            let (w, b) = ((k >> 6) as usize, 1u64 << (k & 63));
            twice |= self.bits[w] & b != 0;
            self.bits[w] |= b;
        }
        if twice {
            return false;
        }
        self.before.clear();
        let mut c = 0u32;
        for (w, &word) in self.bits.iter().enumerate() {
            self.before.push(c);
            c += word.count_ones();
            let mut m = word;
            while m != 0 {
                self.sorted.push((w * 64) as u32 + m.trailing_zeros());
                m &= m - 1;
            }
        }
        self.rank.extend(chunk.iter().map(|&k| {
            let (w, b) = ((k >> 6) as usize, k & 63);
            self.before[w] + (self.bits[w] & ((1u64 << b) - 1)).count_ones()
        }));
        true
    }
}

impl Tessellation {
    /// Validates `seeds` in `domain` and builds the neighbour grid.
    ///
    /// # Errors
    /// Any invalid input: see [`SeedSet::validate`] and [`Domain::validate`].
    pub fn new(seeds: SeedSet, domain: Domain) -> Result<Tessellation> {
        Self::from_points(&seeds.xyz, domain)
    }

    /// As [`Tessellation::new`], from borrowed coordinates (seed id = index in `xyz`): the
    /// neighbour grid copies what it needs, so callers holding the points elsewhere (a numpy
    /// array in the Python package) need no copy of their own.
    ///
    /// # Errors
    /// As [`Tessellation::new`].
    pub fn from_points(xyz: &[Vec3], domain: Domain) -> Result<Tessellation> {
        domain.validate()?;
        crate::seeds::validate_points(xyz, &domain.bounds, domain.periodic)?;
        let n = xyz.len();
        let grid = Grid::new(xyz, domain.bounds);
        Ok(Self::from_grid(grid, n, domain))
    }

    fn from_grid(grid: Grid, n: usize, domain: Domain) -> Tessellation {
        let b = &domain.bounds;
        let bound_scale =
            b.lo.iter()
                .chain(b.hi.iter())
                .fold(0.0f64, |m, x| m.max(x.abs()));
        Tessellation {
            period: domain.period(),
            bound_scale,
            domain,
            grid,
            inner: domain.guard.map(|g| g.inner),
            frame: Similarity::identity(),
            user_domain: domain,
            user_inner: domain.guard.map(|g| g.inner),
            n,
            progress: false,
            id_window_bytes: ID_WINDOW_BYTES,
            reach: std::sync::OnceLock::new(),
            dual_batch: SECTION_BATCH_CELLS,
            pre_clip: None,
            tag: NEXT_TAG.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        }
    }

    /// As [`Tessellation::new`], with the neighbour search of clustered seeds (a k-d tree)
    /// whatever the seeds' distribution (the automatic choice is made by the grid; this is for
    /// tests and benchmarks comparing the two searches: the cells are the same).
    ///
    /// # Errors
    /// As [`Tessellation::new`].
    pub fn new_kd(seeds: SeedSet, domain: Domain) -> Result<Tessellation> {
        domain.validate()?;
        seeds.validate(&domain.bounds, domain.periodic)?;
        let n = seeds.len();
        let grid = Grid::clustered(&seeds.xyz, domain.bounds);
        Ok(Self::from_grid(grid, n, domain))
    }

    /// As [`Tessellation::new`], with the uniform grid's neighbour search whatever the seeds'
    /// distribution (for tests and benchmarks comparing the searches: the cells are the same).
    ///
    /// # Errors
    /// As [`Tessellation::new`].
    pub fn new_grid(seeds: SeedSet, domain: Domain) -> Result<Tessellation> {
        domain.validate()?;
        seeds.validate(&domain.bounds, domain.periodic)?;
        let n = seeds.len();
        let grid = Grid::uniform(&seeds.xyz, domain.bounds);
        Ok(Self::from_grid(grid, n, domain))
    }

    /// Whether the neighbour search is the k-d tree of clustered seeds (else the uniform grid).
    pub fn uses_kd_tree(&self) -> bool {
        self.grid.tree.is_some()
    }

    /// Whether the grid was adapted to unevenly filled space: blocks sized by the occupied
    /// density, and a k-d tree for the searches that reach beyond the first shells of blocks.
    pub fn uses_far_tree(&self) -> bool {
        self.grid.far.is_some()
    }

    /// Declares the seeds and domain given to [`Tessellation::new`] to be frame coordinates of
    /// `user_domain` under `frame` (see `cells/frame.rs`).
    pub(crate) fn set_frame(&mut self, frame: Similarity, user_domain: Domain) {
        self.frame = frame;
        self.user_domain = user_domain;
        self.user_inner = user_domain.guard.map(|g| g.inner);
    }

    /// The similarity from the frame the cells are computed in to the user's coordinates
    /// (the identity unless the tessellation was built by [`Tessellation::lattice`]).
    pub fn frame(&self) -> &Similarity {
        &self.frame
    }

    /// The domain in frame coordinates.
    pub fn frame_domain(&self) -> &Domain {
        &self.domain
    }

    /// Position of seed `id` in frame coordinates (exact input numbers of the predicates).
    pub fn seed_in_frame(&self, id: u32) -> Vec3 {
        self.grid.pts[self.grid.pos_of[id as usize] as usize]
    }

    /// Reports only the cells whose seeds lie in `inner` (the paper's amplify guard: seeds were
    /// generated in the enlarged domain, statistics are taken on the inner box). A domain made
    /// by [`Domain::with_amplify`] already sets it.
    ///
    /// # Errors
    /// `inner` not inside the domain.
    pub fn with_inner(mut self, inner: Aabb) -> Result<Self> {
        let b = &self.user_domain.bounds;
        if !(0..3)
            .all(|k| inner.lo[k] >= b.lo[k] && inner.hi[k] <= b.hi[k] && inner.lo[k] < inner.hi[k])
        {
            return Err(Error::param(
                "amplify",
                "inner box must lie inside the domain",
            ));
        }
        self.user_inner = Some(inner);
        self.inner = Some(self.frame.box_to_frame(&inner));
        Ok(self)
    }

    /// Shows an indicatif progress bar on stderr for long visits (hidden when not a terminal).
    pub fn with_progress(mut self, on: bool) -> Self {
        self.progress = on;
        self
    }

    /// Sets the memory of one window of an id-order visit of small per-cell products
    /// ([`Tessellation::visit_numbers`], [`Tessellation::visit_seed_numbers`] in
    /// [`Order::Id`] or a [`Selection::Ids`] not in grid order) or of measured ones
    /// ([`Tessellation::visit_sized`], [`Tessellation::visit_with_numbers_sized`]), in bytes (default
    /// [`crate::config::ID_WINDOW_BYTES`]; at least [`STREAM_CHUNK`] cells). The cells of a
    /// window are computed in grid order and handed out in the visit order: a larger window
    /// touches the neighbour grid with more locality. The output does not depend on it.
    pub fn with_id_window_bytes(mut self, bytes: usize) -> Self {
        self.id_window_bytes = bytes;
        self
    }

    /// Sets the number of cells a dual-form visit (the plane sections) clips before it
    /// sections them (default [`crate::config::SECTION_BATCH_CELLS`]; 0 is taken as 1: one cell
    /// at a time). The output does not depend on it.
    pub fn with_section_batch(mut self, cells: usize) -> Self {
        self.dual_batch = cells.max(1);
        self
    }

    /// Forces (`Some`) or leaves to the visit (`None`, the default) whether a plane-section
    /// visit tests each cell's pre-clip bound against its planes before clipping it (see
    /// [`crate::config::PRE_CLIP_MIN_REJECTED`]), for tests and measurements. The output does
    /// not depend on it.
    pub fn with_pre_clip_test(mut self, on: Option<bool>) -> Self {
        self.pre_clip = on;
        self
    }

    /// The domain (user coordinates).
    // The `domain` field is the frame domain the engine works in; the user's is returned.
    #[allow(clippy::misnamed_getters)]
    pub fn domain(&self) -> &Domain {
        &self.user_domain
    }

    /// The inner (reported) box under an amplify guard (user coordinates).
    pub fn inner(&self) -> Option<&Aabb> {
        self.user_inner.as_ref()
    }

    /// Number of seeds.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether the tessellation has no seeds (never true for a valid one).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Position of seed `id` (user coordinates).
    pub fn seed(&self, id: u32) -> Vec3 {
        self.frame.point_to_user(&self.seed_in_frame(id))
    }

    /// Heap bytes held (grid and seeds), for memory reports.
    pub fn heap_bytes(&self) -> usize {
        self.grid.heap_bytes()
    }

    /// Whether seed `id` is reported (inside the inner box, if any).
    pub fn is_reported(&self, id: u32) -> bool {
        self.reported_at(self.grid.pos_of[id as usize] as usize)
    }

    /// Whether the seed at grid position `pos` is reported.
    fn reported_at(&self, pos: usize) -> bool {
        match &self.inner {
            None => true,
            Some(b) => b.contains(&self.grid.pts[pos]),
        }
    }

    /// The cell of seed `id`.
    ///
    /// # Errors
    /// `id` out of range, or an internal failure.
    pub fn cell(&self, id: u32) -> Result<Cell> {
        with_scratch(|s| self.cell_with(id, s))
    }

    /// The cell of seed `id`, reusing scratch buffers.
    ///
    /// # Errors
    /// `id` out of range, or an internal failure.
    pub fn cell_with(&self, id: u32, scratch: &mut Scratch) -> Result<Cell> {
        if id as usize >= self.n {
            return Err(Error::param(
                "id",
                format!("{id} is not a seed id (n = {})", self.n),
            ));
        }
        let pos = self.grid.pos_of[id as usize] as usize;
        self.compute(pos, scratch)
    }

    /// All reported cells in id order, computed sequentially.
    pub fn cells(&self) -> impl Iterator<Item = Result<Cell>> + '_ {
        let mut s = Scratch::default();
        (0..self.n as u32)
            .filter(|&i| self.is_reported(i))
            .map(move |i| self.cell_with(i, &mut s))
    }

    /// The seed ids of a selection, in the visit order.
    pub fn selection_ids(&self, sel: &Selection, order: Order) -> Result<Vec<u32>> {
        let ids: Vec<u32> = match sel {
            Selection::All => match order {
                Order::Id => (0..self.n as u32)
                    .filter(|&i| self.is_reported(i))
                    .collect(),
                Order::Spatial => self
                    .grid
                    .ids
                    .iter()
                    .copied()
                    .filter(|&i| self.is_reported(i))
                    .collect(),
            },
            Selection::Ids(v) => {
                for &i in v {
                    if i as usize >= self.n {
                        return Err(Error::param(
                            "ids",
                            format!("{i} is not a seed id (n = {})", self.n),
                        ));
                    }
                }
                v.clone()
            }
            Selection::SeedsIn(b) => {
                let it = |i: &u32| b.contains(&self.seed(*i));
                match order {
                    Order::Id => (0..self.n as u32).filter(it).collect(),
                    Order::Spatial => self.grid.ids.iter().copied().filter(it).collect(),
                }
            }
        };
        Ok(ids)
    }

    /// Computes the selected cells in parallel (rayon) and hands `map(cell)` to `sink` in a
    /// deterministic order, chunk by chunk; memory stays O(chunk). The output is identical for
    /// any number of threads.
    ///
    /// # Errors
    /// The first error of a cell or of the sink.
    pub fn visit<T, M, S>(&self, sel: &Selection, order: Order, map: M, sink: S) -> Result<()>
    where
        T: Send,
        M: Fn(&Cell) -> T + Sync,
        S: FnMut(T) -> Result<()>,
    {
        self.run(sel, order, &FullCells(map), sink)
    }

    /// As [`Tessellation::visit`], for products that are compact owned buffers (encoded table
    /// rows) whose heap bytes `bytes(&product)` measures: an id-order visit (or a
    /// [`Selection::Ids`] not in grid order) then computes windows of about
    /// [`Tessellation::with_id_window_bytes`] bytes of products in grid order, instead of
    /// [`STREAM_CHUNK`] cells, and hands them out in the visit order. Each window's number of cells
    /// is set from the bytes per cell of the window before it (the first is [`STREAM_CHUNK`]
    /// cells), so the memory of a window exceeds the budget only by the ratio of two
    /// consecutive windows' mean product sizes. Neighbouring cells then share more of their
    /// work (memory, canonical vertex positions); the products are the same.
    ///
    /// # Errors
    /// As [`Tessellation::visit`].
    pub fn visit_sized<T, M, B, S>(
        &self,
        sel: &Selection,
        order: Order,
        map: M,
        bytes: B,
        sink: S,
    ) -> Result<()>
    where
        T: Send,
        M: Fn(&Cell) -> T + Sync,
        B: Fn(&T) -> usize + Sync,
        S: FnMut(T) -> Result<()>,
    {
        let prod = Budgeted {
            prod: FullCells(map),
            bytes,
        };
        self.run(sel, order, &prod, sink)
    }

    /// As [`Tessellation::visit_sized`], for visitors of the faces only (face tables): `map`
    /// sees a cell whose faces (neighbours, shifts, areas, normals), face loops
    /// (`face_start`, `face_verts`), surface area, edge count and wall flag are the full
    /// cell's, bit for bit, while its vertices, keys and frames are empty and its volume and
    /// centroid `NaN` (not computed: the finish skips them).
    ///
    /// # Errors
    /// As [`Tessellation::visit`].
    pub fn visit_faces_sized<T, M, B, S>(
        &self,
        sel: &Selection,
        order: Order,
        map: M,
        bytes: B,
        sink: S,
    ) -> Result<()>
    where
        T: Send,
        M: Fn(&Cell) -> T + Sync,
        B: Fn(&T) -> usize + Sync,
        S: FnMut(T) -> Result<()>,
    {
        let prod = Budgeted {
            prod: FaceCells(map),
            bytes,
        };
        self.run(sel, order, &prod, sink)
    }

    /// Like [`Tessellation::visit`], but a cell is finished (and mapped) only when
    /// `keep(seed, r)` is true, where `r` is a certified bound, known right after clipping, on
    /// the distance from the seed to every point of the cell (exact or as output: it covers the
    /// rounding of the output vertex positions). `sink` receives `None` for the other cells.
    /// A visitor that needs only the cells meeting some region (a plane, a sphere, a slice)
    /// skips the cost of finishing the others; when `keep` is false only for cells whose ball
    /// misses the region, the results are the same as visiting every cell.
    ///
    /// # Errors
    /// The first error of a cell or of the sink.
    pub fn visit_where<T, K, M, S>(
        &self,
        sel: &Selection,
        order: Order,
        keep: K,
        map: M,
        sink: S,
    ) -> Result<()>
    where
        T: Send,
        K: Fn(&Vec3, f64) -> bool + Sync,
        M: Fn(&Cell) -> T + Sync,
        S: FnMut(Option<T>) -> Result<()>,
    {
        self.run(
            sel,
            order,
            &KeptCells {
                keep,
                map,
                skeleton: false,
            },
            sink,
        )
    }

    /// As [`Tessellation::visit_where`], but the cells handed to `map` are finished without
    /// their measures: the same combinatorics, vertex keys and vertex positions as the full
    /// [`Cell`] (bit for bit), with `volume`, `area`, `centroid` and every face's `area` and
    /// `normal` left `NaN`. For visitors that use only the polyhedron's combinatorics and
    /// positions (plane sections), which then skip the volume, centroid and face areas.
    ///
    /// # Errors
    /// As [`Tessellation::visit_where`].
    pub fn visit_where_skeleton<T, K, M, S>(
        &self,
        sel: &Selection,
        order: Order,
        keep: K,
        map: M,
        sink: S,
    ) -> Result<()>
    where
        T: Send,
        K: Fn(&Vec3, f64) -> bool + Sync,
        M: Fn(&Cell) -> T + Sync,
        S: FnMut(Option<T>) -> Result<()>,
    {
        self.run(
            sel,
            order,
            &KeptCells {
                keep,
                map,
                skeleton: true,
            },
            sink,
        )
    }

    /// As [`Tessellation::visit_where_skeleton`], but a kept cell whose clipping met no exact tie
    /// (in a tessellation with the identity frame) is handed to `map` unfinished, in its dual
    /// form ([`super::dual::DualCell`]: vertices with `f64` positions and certified bounds, and
    /// per vertex on demand the finished cell's key, canonical position and exact plane sides);
    /// the other kept cells are finished without their measures, as `visit_where_skeleton` does.
    /// For visitors that need only a few vertices of each cell (plane sections).
    ///
    /// `keep` is tested before the clipping (with the pre-clip bound, when there is one) for
    /// every cell and after it only for the cells to finish: a dual-form cell is cheap to hand
    /// over, and its visitor tests its own (post-clip) ball anyway, so `map` may receive dual
    /// cells the post-clip `keep` would reject (it must treat them as it treats the cells it
    /// keeps: the plane sections find no image near them and give no polygon).
    ///
    /// With `batched`, the cells are clipped in batches of [`Tessellation::with_section_batch`]
    /// cells before the batch's dual-form cells are mapped (worth it when most cells are
    /// mapped: many planes); otherwise one cell at a time. The products are the same.
    ///
    /// # Errors
    /// As [`Tessellation::visit_where`].
    pub(crate) fn visit_where_dual<T, K, M, S>(
        &self,
        sel: &Selection,
        order: Order,
        batched: bool,
        keep: K,
        map: M,
        sink: S,
    ) -> Result<()>
    where
        T: Send,
        K: Fn(&Vec3, f64) -> bool + Sync,
        M: Fn(super::dual::CellForm<'_>) -> T + Sync,
        S: FnMut(Option<T>) -> Result<()>,
    {
        let batch = if batched { self.dual_batch } else { 1 };
        let pre_clip = self.pre_clip.unwrap_or_else(|| self.pre_clip_pays(&keep));
        let prod = KeptDual {
            keep,
            map,
            batch,
            pre_clip,
        };
        self.run(sel, order, &prod, sink)
    }

    /// Whether a visit filtered by `keep` gains from testing each cell's pre-clip bound before
    /// clipping it: whether at least [`PRE_CLIP_MIN_REJECTED`] of [`PRE_CLIP_PROBES`] seeds
    /// spread over the grid fail `keep` with a radius of [`PRE_CLIP_PROBE_SPACINGS`] mean
    /// spacings (less than most pre-clip bounds, so more fail here than would there). Without
    /// the test every cell is clipped and `keep` tested after the clipping, as for the cells
    /// the test keeps: the same cells are kept (the test only ever rejects cells that the
    /// post-clip test rejects too), so the output does not depend on this. With many planes
    /// (the paper's 123) nearly every cell is cut and the test was pure cost.
    pub(crate) fn pre_clip_pays<K>(&self, keep: &K) -> bool
    where
        K: Fn(&Vec3, f64) -> bool,
    {
        if self.grid.tree.is_some() || self.n == 0 {
            // No pre-clip bound (k-d tree searches): nothing to decide.
            return false;
        }
        let spacing = (self.domain.volume() / self.n as f64).cbrt();
        let r0 = PRE_CLIP_PROBE_SPACINGS * spacing;
        let step = (self.n / PRE_CLIP_PROBES).max(1);
        let (mut probed, mut rejected) = (0usize, 0usize);
        for pos in (0..self.n).step_by(step) {
            if !self.reported_at(pos) {
                continue;
            }
            probed += 1;
            let (p, r) = self.filter_ball(&self.grid.pts[pos], r0);
            if !keep(&p, r) {
                rejected += 1;
            }
        }
        // No finite spacing (or no reported probe): keep the test.
        !r0.is_finite() || rejected as f64 >= PRE_CLIP_MIN_REJECTED * probed as f64
    }

    /// As [`Tessellation::visit_where_dual`] of every reported cell, one cell at a time, with
    /// the cells to clip chosen by the caller: the cells at the grid positions `cands` (those
    /// that are reported; any order, no repeats) are clipped without a pre-clip test, `keep`
    /// being tested after the clipping for the cells to finish, and mapped; every other
    /// reported cell gives `None`, with no work of its own beyond the call of `sink`. For
    /// visitors that know from the seeds alone which cells may give them something (plane
    /// sections: the seeds near few planes), so that the others, most of them, are not
    /// touched.
    ///
    /// # Errors
    /// As [`Tessellation::visit_where`].
    pub(crate) fn visit_dual_candidates<T, K, M, S>(
        &self,
        order: Order,
        mut cands: Vec<u32>,
        keep: K,
        map: M,
        mut sink: S,
    ) -> Result<()>
    where
        T: Send,
        K: Fn(&Vec3, f64) -> bool + Sync,
        M: Fn(super::dual::CellForm<'_>) -> T + Sync,
        S: FnMut(Option<T>) -> Result<()>,
    {
        cands.retain(|&k| self.reported_at(k as usize));
        // The candidates in the visit order, each with its place in that order's sequence of
        // every seed (grid position or id; the unreported ones are skipped).
        let key = |k: u32| match order {
            Order::Spatial => k,
            Order::Id => self.grid.ids[k as usize],
        };
        cands.sort_unstable_by_key(|&k| key(k));
        let keys: Vec<u32> = cands.iter().map(|&k| key(k)).collect();
        let ids: Vec<u32> = cands.iter().map(|&k| self.grid.ids[k as usize]).collect();
        let reported = |j: u32| match order {
            Order::Spatial => self.reported_at(j as usize),
            Order::Id => self.is_reported(j),
        };
        let prod = KeptDual {
            keep,
            map,
            batch: 1,
            pre_clip: false,
        };
        // `None` for the reported seeds of `*next..upto`.
        let skip = |next: &mut u32, upto: u32, sink: &mut S| -> Result<()> {
            for j in *next..upto {
                if reported(j) {
                    sink(None)?;
                }
            }
            *next = upto;
            Ok(())
        };
        let mut next = 0u32;
        let mut at = 0usize;
        self.run(&Selection::Ids(ids), Order::Id, &prod, |r| {
            let c = keys[at];
            at += 1;
            skip(&mut next, c, &mut sink)?;
            next = c + 1;
            sink(r)
        })?;
        skip(&mut next, self.n as u32, &mut sink)
    }

    /// An upper bound on the distance from `z` (frame coordinates) to its nearest seed: see
    /// [`Grid::seed_distance_bound`].
    pub(crate) fn seed_distance_bound(&self, z: &Vec3) -> f64 {
        self.grid.seed_distance_bound(z)
    }

    /// Calls `f` with the grid position and frame coordinates of every seed within `half` of
    /// the plane `u·x = off` (`u` a unit normal, frame coordinates), and of some others near
    /// it: see [`Grid::for_each_block_near_plane`].
    pub(crate) fn for_each_seed_near_plane(
        &self,
        u: &Vec3,
        off: f64,
        half: f64,
        mut f: impl FnMut(usize, &Vec3),
    ) {
        let g = &self.grid;
        g.for_each_block_near_plane(u, off, half, |r| {
            for k in r {
                f(k, &g.pts[k]);
            }
        });
    }

    /// The pre-clip bound on the radius of the cell at grid position `pos` (frame units), or
    /// `None` (k-d tree searches, or a neighbourhood that certifies none): see `cells/reach.rs`.
    fn pre_clip_bound(&self, pos: usize) -> Option<f64> {
        if self.grid.tree.is_some() {
            return None;
        }
        let reach = self.reach.get_or_init(|| {
            super::reach::Reach::new(&self.grid, self.domain.periodic, &self.period)
        });
        reach.cell_bound(&self.grid, &self.grid.pts[pos])
    }

    /// A seed (frame units) and a bound `rho` on its cell's exact radius as the user-unit ball
    /// handed to a `visit_where` filter: enlarged by 10⁻⁹ of the cell's scale to cover the output
    /// positions' rounding, then mapped through the frame (with the similarity's rounding).
    fn filter_ball(&self, p: &Vec3, rho: f64) -> (Vec3, f64) {
        let pm = p[0].abs().max(p[1].abs()).max(p[2].abs());
        let per = self.period;
        let lm = per[0].abs().max(per[1].abs()).max(per[2].abs());
        let r = rho * (1.0 + 1e-9) + 1e-9 * (pm + self.bound_scale + lm);
        if self.frame.is_identity() {
            (*p, r)
        } else {
            let p = self.frame.point_to_user(p);
            let pm = p[0].abs().max(p[1].abs()).max(p[2].abs());
            (p, self.frame.length_to_user(r) * (1.0 + 1e-9) + 1e-9 * pm)
        }
    }

    /// Test support: the grid position of seed `id`.
    #[cfg(test)]
    pub(crate) fn grid_position(&self, id: u32) -> u32 {
        self.grid.pos_of[id as usize]
    }

    /// Test support: the pre-clip bound of seed `id`'s cell and the largest distance from its
    /// seed to one of its vertices (frame units).
    #[cfg(test)]
    pub(crate) fn pre_and_clip_radius(&self, id: u32) -> Result<(Option<f64>, f64)> {
        let pos = self.grid.pos_of[id as usize] as usize;
        let pre = self.pre_clip_bound(pos);
        let c = with_scratch(|s| self.compute(pos, s))?;
        let r = c
            .vertices
            .iter()
            .map(|v| crate::geom::norm(&crate::geom::sub(v, &c.seed)))
            .fold(0.0f64, f64::max);
        Ok((pre, r))
    }

    /// Grid positions of the selected seeds, in the visit order (in spatial order of all cells
    /// these are increasing: no lookup of a seed's position per cell).
    fn selection_positions(&self, sel: &Selection, order: Order) -> Result<Vec<u32>> {
        Ok(
            if matches!((sel, order), (Selection::All, Order::Spatial)) {
                (0..self.n as u32)
                    .filter(|&k| self.reported_at(k as usize))
                    .collect()
            } else {
                let ids = self.selection_ids(sel, order)?;
                ids.iter().map(|&i| self.grid.pos_of[i as usize]).collect()
            },
        )
    }

    /// The one cell loop of every visit: windows of cells computed in parallel (rayon, one
    /// scratch per thread) by `prod`, handed to `sink` in the visit order. Inside a window the
    /// cells are computed in grid order (neighbouring cells share memory) and put back in the
    /// visit order. A window is [`STREAM_CHUNK`] cells, or for small products
    /// ([`Produce::SMALL`]) in a visit that is not in grid order, as many cells as fit in
    /// [`ID_WINDOW_BYTES`] (the ids of random seeds are spread over the whole grid: a small
    /// window of them touches all of its memory).
    fn run<P, S>(&self, sel: &Selection, order: Order, prod: &P, mut sink: S) -> Result<()>
    where
        P: Produce,
        S: FnMut(P::Out) -> Result<()>,
    {
        let pos = self.selection_positions(sel, order)?;
        let sorted = pos.windows(2).all(|w| w[0] <= w[1]);
        let bar = self.progress_bar(pos.len());
        // Cells per `produce_batch` call (1: one `produce` per cell).
        let batch = prod.batch(self).max(1);
        if sorted {
            for chunk in pos.chunks(STREAM_CHUNK) {
                let out: Vec<Result<P::Out>> = if batch > 1 {
                    chunk
                        .par_chunks(batch)
                        .flat_map_iter(|c| {
                            let mut v = Vec::with_capacity(c.len());
                            with_scratch(|s| {
                                prod.produce_batch(self, c.len(), |j| c[j] as usize, s, &mut v)
                            });
                            v
                        })
                        .collect()
                } else {
                    chunk
                        .par_iter()
                        .map(|&k| with_scratch(|s| prod.produce(self, k as usize, s)))
                        .collect()
                };
                for r in out {
                    sink(r?)?;
                }
                if let Some(b) = &bar {
                    b.inc(chunk.len() as u64);
                }
            }
        } else {
            let slot = std::mem::size_of::<Option<P::Out>>();
            // Cells of the next window: fixed for small products, from the bytes per cell of the
            // previous window for measured ones (the first is `STREAM_CHUNK` cells).
            let mut window = if P::SMALL {
                id_window(self.id_window_bytes, slot)
            } else {
                STREAM_CHUNK
            };
            // The window's grid positions in increasing order, and the rank (place in that
            // order) of each of its cells.
            let mut order = WindowOrder::default();
            let mut at = 0;
            while at < pos.len() {
                let chunk = &pos[at..pos.len().min(at + window)];
                at += chunk.len();
                order.set(chunk, self.n);
                let sorted = &order.sorted;
                // The failures of the window, by grid position (the sink reports the one of the
                // first failed cell in the visit order).
                let failed: std::sync::Mutex<Vec<(u32, Error)>> = std::sync::Mutex::new(Vec::new());
                let kept = |r: Result<P::Out>, k: u32| match r {
                    Ok(v) => Some(v),
                    Err(e) => {
                        failed
                            .lock()
                            .unwrap_or_else(|p| p.into_inner())
                            .push((k, e));
                        None
                    }
                };
                let mut done: Vec<Option<P::Out>> = if batch > 1 {
                    sorted
                        .par_chunks(batch)
                        .flat_map_iter(|c| {
                            let mut v = Vec::with_capacity(c.len());
                            with_scratch(|s| {
                                prod.produce_batch(self, c.len(), |j| c[j] as usize, s, &mut v)
                            });
                            v.into_iter()
                                .zip(c)
                                .map(|(r, &k)| kept(r, k))
                                .collect::<Vec<_>>()
                        })
                        .collect()
                } else {
                    sorted
                        .par_iter()
                        .map(|&k| kept(with_scratch(|s| prod.produce(self, k as usize, s)), k))
                        .collect()
                };
                let mut heap = 0usize;
                for (&r, &k) in order.rank.iter().zip(chunk) {
                    match done[r as usize].take() {
                        Some(v) => {
                            if P::SIZED {
                                heap = heap.saturating_add(prod.bytes(&v));
                            }
                            sink(v)?
                        }
                        None => {
                            let mut f = failed.into_inner().unwrap_or_else(|p| p.into_inner());
                            return Err(match f.iter().position(|&(j, _)| j == k) {
                                Some(j) => f.swap_remove(j).1,
                                None => Error::Internal("visit lost a cell".into()),
                            });
                        }
                    }
                }
                if P::SIZED {
                    window = id_window(self.id_window_bytes, slot + heap.div_ceil(chunk.len()));
                }
                if let Some(b) = &bar {
                    b.inc(chunk.len() as u64);
                }
            }
        }
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        Ok(())
    }

    /// The exact description of vertex `k` of `cell`, translated by `shift` periods: its three
    /// planes in the frame of its key's smallest seed (exact and `f64` forms) and the exact
    /// absolute position of that frame's origin, all in the tessellation's frame coordinates
    /// ([`Tessellation::frame`]). Combinatorial questions about the vertex are
    /// answered from this, never from its `f64` position.
    ///
    /// # Errors
    /// `k` out of range or a malformed vertex key.
    pub fn vertex_frame(&self, cell: &Cell, k: usize, shift: [i32; 3]) -> Result<VertexFrame> {
        use crate::geom::predicates::{FPlane, FVertex, XPlane};
        use crate::geom::Expansion;
        if k >= cell.n_vertices() {
            return Err(Error::param("vertex", format!("{k} out of range")));
        }
        let key = cell.vertex_keys(k)[0];
        let base: [i32; 3] = std::array::from_fn(|a| cell.vframe[k][a] + shift[a]);
        let m = key
            .0
            .iter()
            .copied()
            .filter(|g| g.0 >= 0)
            .min()
            .unwrap_or((cell.id as i64, [0; 3]));
        let pm = self.seed_in_frame(m.0 as u32);
        let b = &self.domain.bounds;
        let mut srcs: Vec<PlaneSrc> = Vec::with_capacity(3);
        let mut skipped = false;
        for g in key.0.iter() {
            if *g == m && !skipped {
                skipped = true;
                continue;
            }
            if g.0 >= 0 {
                srcs.push(PlaneSrc::Bisector {
                    q: self.seed_in_frame(g.0 as u32),
                    shift: std::array::from_fn(|a| g.1[a] - m.1[a]),
                });
            } else {
                let w = (-g.0 - 1) as usize;
                let (axis, upper) = (w / 2, w % 2 == 1);
                srcs.push(PlaneSrc::Wall {
                    axis,
                    upper,
                    w: if upper { b.hi[axis] } else { b.lo[axis] },
                });
            }
        }
        if srcs.len() != 3 {
            return Err(Error::Internal("malformed vertex key".into()));
        }
        let f: [FPlane; 3] = std::array::from_fn(|i| FPlane::new(&srcs[i], &pm, &self.period));
        let planes: [XPlane; 3] = std::array::from_fn(|i| XPlane::new(&srcs[i], &pm, &self.period));
        // Frame origin: the frame seed's image at `base` periods from the cell's seed.
        let origin: [Expansion; 3] = std::array::from_fn(|a| {
            let e = Expansion::from_f64(pm[a]);
            if base[a] == 0 {
                e
            } else {
                e.add(&Expansion::product2(base[a] as f64, self.period[a]))
            }
        });
        Ok(VertexFrame {
            planes,
            hint: FVertex::new(&f[0], &f[1], &f[2]),
            origin,
        })
    }

    /// Exact side of vertex `k` of `cell` against the plane `n·x = d` (absolute coordinates,
    /// exact input numbers), the plane symbolically shifted by +ε: +1 above, −1 on or below.
    /// Every cell that has the vertex gets the same answer, so sections built on it have no gaps
    /// or duplicates even when the plane passes exactly through vertices, edges or faces.
    ///
    /// # Errors
    /// `k` out of range.
    pub fn vertex_plane_side(&self, cell: &Cell, k: usize, n: &Vec3, d: f64) -> Result<i8> {
        self.vertex_plane_side_shifted(cell, k, n, d, [0; 3])
    }

    /// [`Tessellation::vertex_plane_side`] for the vertex translated by `shift` periods (the
    /// periodic image of the cell that a section meets; the test of `v + shift∘L` is exact: the
    /// period multiple enters the exact origin of the vertex's frame).
    ///
    /// # Errors
    /// `k` out of range or a malformed vertex key.
    pub fn vertex_plane_side_shifted(
        &self,
        cell: &Cell,
        k: usize,
        n: &Vec3,
        d: f64,
        shift: [i32; 3],
    ) -> Result<i8> {
        let vf = self.vertex_frame(cell, k, shift)?;
        let [a, b, c] = &vf.planes;
        // The same plane rescaled by a power of two (normals of any magnitude neither overflow
        // nor underflow), then in the frame (one correctly rounded offset; identity: unchanged).
        let (n, d) = crate::geom::normalize_plane_pow2(n, d).unwrap_or((*n, d));
        let (n, d) = self.frame.plane_to_frame(&n, d);
        Ok(crate::geom::predicates::vertex_plane_side(
            [a, b, c],
            &vf.hint,
            &vf.origin,
            &n,
            d,
        ))
    }

    fn box_planes(&self, p: &Vec3, own: u32) -> [(Gen, PlaneSrc); 6] {
        let b = &self.domain.bounds;
        std::array::from_fn(|i| {
            let axis = i / 2;
            let upper = i % 2 == 1;
            if self.domain.periodic {
                let mut shift = [0i32; 3];
                shift[axis] = if upper { 1 } else { -1 };
                (
                    Gen::Seed { id: own, shift },
                    PlaneSrc::Bisector { q: *p, shift },
                )
            } else {
                let w = if upper { b.hi[axis] } else { b.lo[axis] };
                (Gen::Wall(i as u8), PlaneSrc::Wall { axis, upper, w })
            }
        })
    }

    fn compute(&self, pos: usize, s: &mut Scratch) -> Result<Cell> {
        self.compute_into(pos, s)?;
        Ok(std::mem::take(&mut s.cell))
    }

    /// Computes the cell of the seed at grid position `pos` into `s.cell`.
    fn compute_into(&self, pos: usize, s: &mut Scratch) -> Result<()> {
        self.clip_at(pos, s)?;
        s.cc.finish_into(&mut s.fin, &mut s.cell, self.tag)?;
        super::frame::cell_to_user(&self.frame, &mut s.cell);
        Ok(())
    }

    /// The numbers of the cell of seed `id` (volume, area, faces, vertices, edges), without
    /// building the full [`Cell`]: the fast path of summaries. Identical combinatorics to
    /// [`Tessellation::cell`]; volumes and areas agree to rounding (they use cell-frame rather
    /// than canonical vertex positions).
    ///
    /// # Errors
    /// As [`Tessellation::cell_with`].
    pub fn numbers_with(&self, id: u32, s: &mut Scratch) -> Result<CellNumbers> {
        if id as usize >= self.n {
            return Err(Error::param(
                "id",
                format!("{id} is not a seed id (n = {})", self.n),
            ));
        }
        let pos = self.grid.pos_of[id as usize] as usize;
        self.numbers_at(pos, s)
    }

    /// [`Tessellation::numbers_with`] for the seed at position `pos` of the grid.
    fn numbers_at(&self, pos: usize, s: &mut Scratch) -> Result<CellNumbers> {
        self.clip_at(pos, s)?;
        if let Some(n) = self.clipped_numbers(s)? {
            return Ok(n);
        }
        // The frame's cell, not the user's: `numbers_to_user` maps the numbers once.
        s.cc.finish_into(&mut s.fin, &mut s.cell, self.tag)?;
        Ok(super::frame::numbers_to_user(
            &self.frame,
            CellNumbers::from(&s.cell),
        ))
    }

    /// The fast-path numbers of the cell just clipped into `s.cc` (user units), or `None` when
    /// they must come from the finished cell: a degenerate cell (perturbation splits to merge)
    /// or an ill-conditioned one.
    #[inline(always)]
    fn clipped_numbers(&self, s: &mut Scratch) -> Result<Option<CellNumbers>> {
        // Ill-conditioned vertices (clustered seeds: nearly parallel bisectors) take exact
        // positions in the full cell; from the dual form's f64 positions the volume would be off
        // by ~(position error) × area. The certified bounds of well-conditioned vertices stay
        // below 2^20 u·max|v| (Poisson seeds: max 5.6e5 u·max|v| over 2e4 cells, median 6e3);
        // clustered seeds (σ = 1e-5 … 1e-11) put ~4 % of their cells at 1e11 … 1e15.
        let ill = s.cc.max_position_error()
            > SUMMARY_EXACT_THRESHOLD * crate::geom::predicates::U * s.cc.r2max.sqrt();
        if s.cc.degenerate || ill {
            return Ok(None);
        }
        let (volume, area, faces, vertices, edges, touches_wall) = s.cc.fast_numbers()?;
        Ok(Some(super::frame::numbers_to_user(
            &self.frame,
            CellNumbers {
                volume,
                area,
                faces,
                vertices,
                edges,
                touches_wall,
            },
        )))
    }

    /// Like [`Tessellation::visit`] but hands each cell's [`CellNumbers`] (fast path, no full
    /// cell is built) to `sink`.
    ///
    /// # Errors
    /// The first error of a cell or of the sink.
    pub fn visit_numbers<S>(&self, sel: &Selection, order: Order, sink: S) -> Result<()>
    where
        S: FnMut(CellNumbers) -> Result<()>,
    {
        self.run(sel, order, &Numbers, sink)
    }

    /// Like [`Tessellation::visit_numbers`], with each cell's seed id and seed position (user
    /// coordinates): `sink(id, seed, numbers)`. The rows of a cells table (`vorocosm cells
    /// --out`): an id-order visit computes large windows of cells in grid order, so that it
    /// runs at about the speed of a spatial-order one.
    ///
    /// # Errors
    /// The first error of a cell or of the sink.
    pub fn visit_seed_numbers<S>(&self, sel: &Selection, order: Order, mut sink: S) -> Result<()>
    where
        S: FnMut(u32, &Vec3, &CellNumbers) -> Result<()>,
    {
        self.run(sel, order, &SeedNumbers, |(id, p, n)| sink(id, &p, &n))
    }

    /// Like [`Tessellation::visit`], with each cell's [`CellNumbers`] from the same clipping:
    /// exactly the numbers [`Tessellation::visit_numbers`] gives (the fast path's cell-frame
    /// volume and area for a well-conditioned cell, the full cell's otherwise), so that a table
    /// of numbers is the same bits whether or not the full cells are also asked for. They agree
    /// with the cell's `volume` and `area` to rounding (~1e-15 relative), not bit for bit.
    ///
    /// # Errors
    /// The first error of a cell or of the sink.
    pub fn visit_with_numbers<T, M, S>(
        &self,
        sel: &Selection,
        order: Order,
        map: M,
        sink: S,
    ) -> Result<()>
    where
        T: Send,
        M: Fn(&CellNumbers, &Cell) -> T + Sync,
        S: FnMut(T) -> Result<()>,
    {
        self.run(sel, order, &NumberedCells(map), sink)
    }

    /// [`Tessellation::visit_with_numbers`] with the windows of [`Tessellation::visit_sized`]
    /// (products measured by `bytes`).
    ///
    /// # Errors
    /// As [`Tessellation::visit_with_numbers`].
    pub fn visit_with_numbers_sized<T, M, B, S>(
        &self,
        sel: &Selection,
        order: Order,
        map: M,
        bytes: B,
        sink: S,
    ) -> Result<()>
    where
        T: Send,
        M: Fn(&CellNumbers, &Cell) -> T + Sync,
        B: Fn(&T) -> usize + Sync,
        S: FnMut(T) -> Result<()>,
    {
        let prod = Budgeted {
            prod: NumberedCells(map),
            bytes,
        };
        self.run(sel, order, &prod, sink)
    }

    /// [`Tessellation::visit_with_numbers_sized`] for visitors of the faces only: `map` sees the
    /// numbers of [`Tessellation::visit_with_numbers`] and a cell as in
    /// [`Tessellation::visit_faces_sized`] (a cell whose numbers come from its finished form —
    /// a degenerate or ill-conditioned one — is finished in full; its faces are the same).
    ///
    /// # Errors
    /// As [`Tessellation::visit_with_numbers`].
    pub fn visit_faces_with_numbers_sized<T, M, B, S>(
        &self,
        sel: &Selection,
        order: Order,
        map: M,
        bytes: B,
        sink: S,
    ) -> Result<()>
    where
        T: Send,
        M: Fn(&CellNumbers, &Cell) -> T + Sync,
        B: Fn(&T) -> usize + Sync,
        S: FnMut(T) -> Result<()>,
    {
        let prod = Budgeted {
            prod: NumberedFaceCells(map),
            bytes,
        };
        self.run(sel, order, &prod, sink)
    }

    fn progress_bar(&self, len: usize) -> Option<indicatif::ProgressBar> {
        if self.progress && len >= PROGRESS_MIN_CELLS {
            let b = indicatif::ProgressBar::with_draw_target(
                Some(len as u64),
                indicatif::ProgressDrawTarget::stderr(),
            );
            if let Ok(st) = indicatif::ProgressStyle::with_template(
                "{spinner} cells {pos}/{len} [{elapsed_precise}, eta {eta}] {per_sec}",
            ) {
                b.set_style(st);
            }
            Some(b)
        } else {
            None
        }
    }

    fn clip_at(&self, pos: usize, s: &mut Scratch) -> Result<()> {
        match self.clip_search(pos, s, false) {
            // The k-d tree's leaf-by-leaf order met a tie its perturbation cannot break: the
            // cell again with candidates in exact nearest-first order (as the tree search was
            // before; the grid's order is unchanged by the flag).
            Err(Error::UnresolvedDegeneracy { .. })
                if self.grid.tree.is_some() || self.grid.far.is_some() =>
            {
                self.clip_search(pos, s, true)
            }
            r => r,
        }
    }

    /// The clipping of the cell at grid position `pos` (see `clip_at`); `exact_order`: the k-d
    /// tree's candidates in exact nearest-first order.
    fn clip_search(&self, pos: usize, s: &mut Scratch, exact_order: bool) -> Result<()> {
        let g = &self.grid;
        let p = g.pts[pos];
        let own = g.ids[pos];
        let planes = self.box_planes(&p, own);
        s.cc.reset_box(p, own, self.period, planes);
        if let Some(tree) = &g.tree {
            self.tree_search(tree, pos, s, None, exact_order)?;
            if s.cc.unresolved {
                return Err(Error::UnresolvedDegeneracy { seed: own as usize });
            }
            return Ok(());
        }
        let periodic = self.domain.periodic;
        let pb = g.block_of(&p);
        let nb = [g.nb[0] as i64, g.nb[1] as i64, g.nb[2] as i64];
        let bw_min = g.bw[0].min(g.bw[1]).min(g.bw[2]);
        // Distance from p to the boundary of its own block (lower bound for shell 1).
        let gap = (0..3)
            .map(|k| {
                let lo = g.block_lo(k, pb[k] as i64);
                let hi = g.block_lo(k, pb[k] as i64 + 1);
                (p[k] - lo).min(hi - p[k]).max(0.0)
            })
            .fold(f64::INFINITY, f64::min);
        let scale = p[0].abs().max(p[1].abs()).max(p[2].abs()) + self.bound_scale;
        // Absolute slack covering the rounding of distances computed in f64 (pruning only).
        let slack = 64.0 * U * scale;
        let max_shell = if periodic {
            i64::MAX
        } else {
            (0..3)
                .map(|k| (pb[k] as i64).max(nb[k] - 1 - pb[k] as i64))
                .max()
                .unwrap_or(0)
        };
        // Per-axis data of the current shell: for each offset d in -shell..=shell, the block
        // index, the image shift and the squared gap from p to that block slab.
        let mut axis = std::mem::take(&mut s.axis);
        let search = Search {
            exact_order,
            pos,
            pb,
            nb,
            periodic,
            max_shell,
            gap,
            bw_min,
            slack,
            scale,
        };
        let r = self.shells(&mut axis, s, &search);
        s.axis = axis;
        r?;
        if s.cc.unresolved {
            return Err(Error::UnresolvedDegeneracy { seed: own as usize });
        }
        Ok(())
    }

    /// The neighbour search of clustered seeds: nearest-first over the k-d tree (a binary heap
    /// of nodes and periodic images keyed by their squared distance lower bound), each leaf's
    /// candidates clipped in increasing distance, until the next node is beyond the reach
    /// (inner nodes are first asked whether any vertex ball meets their box). In a
    /// periodic domain the images of the tree are added ring by ring (ring `s + 1` is at least
    /// `s` periods away).
    ///
    /// With `done = Some(shell)` it continues a grid search (`tree` is the grid's far tree)
    /// whose shells `1..=shell` were searched: the seed images in those blocks are skipped
    /// (decided per seed from its block, exactly as the grid placed it), and so are nodes whose
    /// box lies inside them with a margin.
    fn tree_search(
        &self,
        tree: &KdTree,
        pos: usize,
        s: &mut Scratch,
        done: Option<i64>,
        exact_order: bool,
    ) -> Result<()> {
        use std::cmp::Reverse;
        let g = &self.grid;
        let p = s.cc.p;
        let own = s.cc.own;
        let scale = p[0].abs().max(p[1].abs()).max(p[2].abs()) + self.bound_scale;
        let slack = 64.0 * U * scale;
        let reach_of = |cc: &ClipCell| {
            let r = (2.0 * cc.radius_bound() + slack) * (1.0 + 1e-9);
            r * r
        };
        let mut reach2 = reach_of(&s.cc);
        let periodic = self.domain.periodic;
        let per = self.period;
        let lmin = per[0].min(per[1]).min(per[2]);
        // The searched cube of blocks (block coordinates, unwrapped) and its box with a margin.
        let pb = g.block_of(&p);
        let nb = [g.nb[0] as i64, g.nb[1] as i64, g.nb[2] as i64];
        // The box of the blocks within `k` of the seed's, shrunk by `m` on every side.
        let searched_box = |k: i64, m: f64| -> (i64, Vec3, Vec3) {
            let lo: Vec3 = std::array::from_fn(|a| g.block_lo(a, pb[a] as i64 - k) + m);
            let hi: Vec3 = std::array::from_fn(|a| g.block_lo(a, pb[a] as i64 + k + 1) - m);
            (k, lo, hi)
        };
        let cube = done.map(|k| searched_box(k, 1e-9 * scale));
        // Outer box of the cube (margin outwards): a seed image outside it is not in the cube,
        // one inside is decided from its block as the grid placed it.
        let outer = done.map(|k| searched_box(k, -1e-9 * scale));
        let in_cube = |q: &Vec3, sh: &[i32; 3], sl: &Vec3| -> bool {
            match &outer {
                None => false,
                Some((k, lo, hi)) => {
                    if !(0..3).all(|a| q[a] + sl[a] >= lo[a] && q[a] + sl[a] <= hi[a]) {
                        return false;
                    }
                    let b = g.block_of(q);
                    (0..3).all(|a| (b[a] as i64 + sh[a] as i64 * nb[a] - pb[a] as i64).abs() <= *k)
                }
            }
        };
        let lb2 = |n: &KdNode, sl: &Vec3| -> f64 {
            let mut d2 = 0.0;
            for k in 0..3 {
                let (lo, hi) = (n.lo[k] + sl[k], n.hi[k] + sl[k]);
                let gk = if p[k] < lo {
                    lo - p[k]
                } else if p[k] > hi {
                    p[k] - hi
                } else {
                    0.0
                };
                d2 += gk * gk;
            }
            // Pruning only: shrink for the rounding of the shifted box and of the sum.
            (d2 * (1.0 - 1e-12) - 4.0 * slack * slack).max(0.0)
        };
        let key = |d2: f64| d2.to_bits();
        let heap = &mut HeldHeap::new(&mut s.heap);
        let mut ring: i64 = 0;
        let push_ring = |heap: &mut HeldHeap<Reverse<(u64, u32, [i16; 3])>>, r: i64| {
            for sx in -r..=r {
                for sy in -r..=r {
                    for sz in -r..=r {
                        if sx.abs().max(sy.abs()).max(sz.abs()) != r {
                            continue;
                        }
                        let sh = [sx as i16, sy as i16, sz as i16];
                        let sl: Vec3 = std::array::from_fn(|k| sh[k] as f64 * per[k]);
                        heap.push(Reverse((key(lb2(&tree.nodes[0], &sl)), 0, sh)));
                    }
                }
            }
        };
        push_ring(heap, 0);
        // In exact order, a second heap holds the points of the leaves reached so far, and a
        // point is taken only when no node (or image ring) left could hold a nearer one.
        let pheap = &mut s.pheap;
        pheap.clear();
        loop {
            let nt = heap
                .peek()
                .map_or(f64::INFINITY, |Reverse((k, _, _))| f64::from_bits(*k));
            let ring_lb2 = if periodic {
                // Ring r + 1 is at least r·L_min away.
                let rl = ring as f64 * lmin;
                (rl * rl * (1.0 - 1e-12) - 4.0 * slack * slack).max(0.0)
            } else {
                f64::INFINITY
            };
            let pt = pheap
                .peek()
                .map_or(f64::INFINITY, |Reverse((k, _, _))| f64::from_bits(*k));
            if pt <= nt && pt <= ring_lb2 {
                if pt > reach2 {
                    break;
                }
                let Some(Reverse((_, k, sh))) = pheap.pop() else {
                    break;
                };
                let shift = [sh[0] as i32, sh[1] as i32, sh[2] as i32];
                let sl: Vec3 = std::array::from_fn(|a| shift[a] as f64 * per[a]);
                let sl_max = sl[0].abs().max(sl[1].abs()).max(sl[2].abs());
                let tol = 4.0 * U * (2.0 * scale + 2.0 * sl_max) * (1.0 + 1e-6);
                let q = g.pts[k as usize];
                let id = g.ids[k as usize];
                let r = offset(&q, &sl, &p);
                let d2 = norm2(&r);
                if d2 == 0.0 && shift == [0; 3] {
                    return Err(duplicate(own, id, &p));
                }
                if s.cc.clip_bisector(id, q, shift, &r, d2, tol)? {
                    reach2 = reach_of(&s.cc);
                }
                continue;
            }
            if ring_lb2 < nt {
                if ring_lb2 > reach2 {
                    break;
                }
                ring += 1;
                if ring > 1 << 14 {
                    return Err(Error::Internal(format!(
                        "cell {own}: periodic search runs away"
                    )));
                }
                push_ring(heap, ring);
                continue;
            }
            let Some(Reverse((kb, ni, sh))) = heap.pop() else {
                break;
            };
            if f64::from_bits(kb) > reach2 {
                break;
            }
            let n = tree.nodes[ni as usize];
            let shift = [sh[0] as i32, sh[1] as i32, sh[2] as i32];
            let sl: Vec3 = std::array::from_fn(|k| shift[k] as f64 * per[k]);
            if let Some((_, lo, hi)) = &cube {
                // Every seed of a node inside the searched blocks was seen by the grid.
                if (0..3).all(|a| n.lo[a] + sl[a] > lo[a] && n.hi[a] + sl[a] < hi[a]) {
                    continue;
                }
            }
            if n.left != u32::MAX {
                // A group (more than a leaf's seeds): first ask whether any of it can clip the
                // cell at all (the reach 2R is weak beside a dense cluster, whose seeds are
                // nearly all within it). Every inner node is tested: against only those of
                // ≥ 16 seeds, this saves 1–4 % of the instructions (tight cluster, Thomas σ =
                // 0.03, SDSS in a cube).
                let lo: Vec3 = std::array::from_fn(|k| (n.lo[k] + sl[k]) - p[k]);
                let hi: Vec3 = std::array::from_fn(|k| (n.hi[k] + sl[k]) - p[k]);
                if !s.cc.box_may_clip(&lo, &hi, slack) {
                    continue;
                }
                for c in [n.left, n.right] {
                    let d = lb2(&tree.nodes[c as usize], &sl);
                    if d <= reach2 {
                        heap.push(Reverse((key(d), c, sh)));
                    }
                }
                continue;
            }
            // A leaf: its points within the reach, clipped nearest first (leaves come off the
            // heap nearest first, so the order is nearly the global one; the exact order of a
            // second heap of points cost more than the extra cuts it saved: 12.3 vs 10.1·10⁹
            // instructions on the tight cluster of 2·10⁴ seeds) — or, in exact order, to the
            // point heap.
            let self_axis = shift.iter().filter(|&&x| x != 0).count() <= 1;
            let mut buf = [(0.0f64, 0u32); KD_LEAF];
            let mut m = 0;
            for j in n.start as usize..n.end as usize {
                let k = tree.grid_pos(j);
                if k == pos && self_axis {
                    continue;
                }
                let d2 = norm2(&offset(&g.pts[k], &sl, &p));
                if d2 <= reach2 && !in_cube(&g.pts[k], &shift, &sl) {
                    buf[m] = (d2, k as u32);
                    m += 1;
                }
            }
            let buf = &mut buf[..m];
            if m >= LEAF_BOX_MIN {
                // Several candidates: first whether the leaf's box can clip the cell at all.
                let lo: Vec3 = std::array::from_fn(|k| (n.lo[k] + sl[k]) - p[k]);
                let hi: Vec3 = std::array::from_fn(|k| (n.hi[k] + sl[k]) - p[k]);
                if !s.cc.box_may_clip(&lo, &hi, slack) {
                    continue;
                }
            }
            if exact_order {
                for &(d2, k) in buf.iter() {
                    pheap.push(Reverse((key(d2), k, sh)));
                }
                continue;
            }
            buf.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
            let sl_max = sl[0].abs().max(sl[1].abs()).max(sl[2].abs());
            // Error of each component of an offset: as the grid's runs (`Seg::tol`).
            let tol = 4.0 * U * (2.0 * scale + 2.0 * sl_max) * (1.0 + 1e-6);
            for &(d2, k) in buf.iter() {
                if d2 > reach2 {
                    continue;
                }
                let q = g.pts[k as usize];
                let id = g.ids[k as usize];
                if d2 == 0.0 && shift == [0; 3] {
                    return Err(duplicate(own, id, &p));
                }
                let r = offset(&q, &sl, &p);
                if s.cc.clip_bisector(id, q, shift, &r, d2, tol)? {
                    reach2 = reach_of(&s.cc);
                }
            }
        }
        Ok(())
    }

    /// Gathers the candidates of shell `shell` (the surface of the (2·shell+1)³ cube of blocks
    /// around the seed's block; for shell 1 the whole cube) within `reach2` into `s.cand`, with
    /// their runs in `s.segs`. Returns their number and the largest `d2` within `reach2` of the
    /// seeds left out (see below; 0 when none).
    ///
    /// Beyond the first shell, the candidates of a run (blocks of one row with one image
    /// shift), when at least [`RUN_BOX_MIN`] of them are within the reach and their bounding
    /// box certainly cannot clip the cell (`ClipCell::box_may_clip`: no vertex ball meets it,
    /// and the cell only shrinks), are left out: each of them would have been rejected by its
    /// own pass over the vertices. Their distances still count in the shell's distance classes
    /// (the returned maximum), so the classes, hence the order of the other candidates and the
    /// sequence of cuts, are those of the full gather (bit-identical cells).
    #[inline(never)]
    fn gather_shell(
        &self,
        axis: &mut [Vec<(usize, i32, f64)>; 3],
        s: &mut Scratch,
        sr: &Search,
        shell: i64,
        reach2: f64,
    ) -> (usize, f64) {
        let g = &self.grid;
        let p = s.cc.p;
        let (pos, pb, nb, periodic, scale) = (sr.pos, sr.pb, sr.nb, sr.periodic, sr.scale);
        for k in 0..3 {
            axis[k].clear();
            for d in -shell..=shell {
                let c = pb[k] as i64 + d;
                let (q, r) = if periodic {
                    let (mut q, mut r) = (0i64, c);
                    while r < 0 {
                        r += nb[k];
                        q -= 1;
                    }
                    while r >= nb[k] {
                        r -= nb[k];
                        q += 1;
                    }
                    (q, r)
                } else if c < 0 || c >= nb[k] {
                    (0, -1)
                } else {
                    (0, c)
                };
                let lo = g.block_lo(k, c);
                let hi = g.block_lo(k, c + 1);
                let gk = if p[k] < lo {
                    lo - p[k]
                } else if p[k] > hi {
                    p[k] - hi
                } else {
                    0.0
                };
                axis[k].push((
                    if r < 0 { usize::MAX } else { r as usize },
                    q as i32,
                    gk * gk,
                ));
            }
        }
        let mut nc = 0usize;
        let mut dmax_out = 0.0f64;
        s.segs.clear();
        // The record of the last image shift (shift, index, offset, its largest component).
        let mut cur: Option<([i32; 3], u32, Vec3, f64)> = None;
        let w = (2 * shell + 1) as usize;
        let (nb1, nb2) = (g.nb[1], g.nb[2]);
        for ix in 0..w {
            let (bx, sx, gx) = axis[0][ix];
            if bx == usize::MAX || gx * (1.0 - 1e-12) > reach2 {
                continue;
            }
            for iy in 0..w {
                let (by, sy, gy) = axis[1][iy];
                let gxy = gx + gy;
                if by == usize::MAX || gxy * (1.0 - 1e-12) > reach2 {
                    continue;
                }
                // Only the shell's surface: interior blocks were done before. A row of
                // blocks along z is contiguous in `pts`: runs of blocks with one image shift
                // are gathered as one range.
                let row = (bx * nb1 + by) * nb2;
                let edge_xy = w <= 3 || ix == 0 || ix == w - 1 || iy == 0 || iy == w - 1;
                let ends: [(usize, usize); 2] = if edge_xy {
                    [(0, w - 1), (1, 0)]
                } else {
                    [(0, 0), (w - 1, w - 1)]
                };
                for &(z0, z1) in &ends {
                    let mut iz = z0;
                    while iz <= z1 {
                        let (bz, sz, gz) = axis[2][iz];
                        if bz == usize::MAX || (gxy + gz) * (1.0 - 1e-12) > reach2 {
                            iz += 1;
                            continue;
                        }
                        let mut jz = iz;
                        while jz < z1 {
                            let (b2, s2, g2) = axis[2][jz + 1];
                            if b2 != usize::MAX
                                && b2 == bz + (jz + 1 - iz)
                                && s2 == sz
                                && (gxy + g2) * (1.0 - 1e-12) <= reach2
                            {
                                jz += 1;
                            } else {
                                break;
                            }
                        }
                        let bz_last = bz + (jz - iz);
                        let a = g.start[row + bz] as usize;
                        let b = g.start[row + bz_last + 1] as usize;
                        iz = jz + 1;
                        if a == b {
                            continue;
                        }
                        let shift = [sx, sy, sz];
                        // One record per image shift while consecutive runs share it (every
                        // run of a domain with walls): the same values as one per run.
                        let (seg, sl, sl_max) = match cur {
                            Some((sh, seg, sl, sl_max)) if sh == shift => (seg, sl, sl_max),
                            _ => {
                                let sl: Vec3 =
                                    std::array::from_fn(|k| shift[k] as f64 * self.period[k]);
                                let sl_max = sl[0].abs().max(sl[1].abs()).max(sl[2].abs());
                                let seg = s.segs.len() as u32;
                                s.segs.push(Seg {
                                    shift,
                                    sl,
                                    // Error of each component of the offset: two roundings of
                                    // sums and one of the product.
                                    tol: 4.0 * U * (2.0 * scale + 2.0 * sl_max) * (1.0 + 1e-6),
                                });
                                cur = Some((shift, seg, sl, sl_max));
                                (seg, sl, sl_max)
                            }
                        };
                        // Self images: the six axis images are already the initial box.
                        let self_axis = shift.iter().filter(|&&x| x != 0).count() <= 1;
                        let has_self = self_axis && (a..b).contains(&pos);
                        let parts = if has_self {
                            [(a, pos), (pos + 1, b)]
                        } else {
                            [(a, b), (b, b)]
                        };
                        for (a, b) in parts {
                            if a == b {
                                continue;
                            }
                            let len = b - a;
                            if s.cand.len() < nc + len {
                                s.cand.resize(2 * (nc + len) + 64, (0.0, 0, 0));
                            }
                            let out = &mut s.cand[nc..nc + len];
                            let mut m = 0usize;
                            for (i, q) in g.pts[a..b].iter().enumerate() {
                                let d2 = norm2(&offset(q, &sl, &p));
                                // Branch-free append (the test is data-dependent).
                                out[m] = (d2, (a + i) as u32, seg);
                                m += (d2 <= reach2) as usize;
                            }
                            if shell > 1 && m >= RUN_BOX_MIN {
                                let out = &out[..m];
                                let (mut lo, mut hi) =
                                    (g.pts[out[0].1 as usize], g.pts[out[0].1 as usize]);
                                for c in out {
                                    let q = &g.pts[c.1 as usize];
                                    for k in 0..3 {
                                        lo[k] = if q[k] < lo[k] { q[k] } else { lo[k] };
                                        hi[k] = if q[k] > hi[k] { q[k] } else { hi[k] };
                                    }
                                }
                                // The candidates' bounding box, cell-relative, grown by a
                                // margin far above the rounding of these sums.
                                let mg = 1e-9 * (scale + sl_max);
                                let lo: Vec3 = std::array::from_fn(|k| (lo[k] + sl[k]) - p[k] - mg);
                                let hi: Vec3 = std::array::from_fn(|k| (hi[k] + sl[k]) - p[k] + mg);
                                if !s.cc.box_may_clip(&lo, &hi, sr.slack) {
                                    for c in out {
                                        dmax_out = if c.0 > dmax_out { c.0 } else { dmax_out };
                                    }
                                    continue;
                                }
                            }
                            nc += m;
                        }
                    }
                }
            }
        }
        (nc, dmax_out)
    }

    /// The shell loop of [`Tessellation::clip_at`]: gathers the candidates of each shell of
    /// blocks, nearest first, and clips until the security radius closes the cell.
    fn shells(
        &self,
        axis: &mut [Vec<(usize, i32, f64)>; 3],
        s: &mut Scratch,
        sr: &Search,
    ) -> Result<()> {
        let g = &self.grid;
        let (max_shell, gap, bw_min, slack) = (sr.max_shell, sr.gap, sr.bw_min, sr.slack);
        let p = s.cc.p;
        let own = s.cc.own;
        // Reach: candidates farther than 2R (+ slack for the rounding of distances) can never
        // clip; R only shrinks, so the reach is refreshed only after a cut.
        let reach_of = |cc: &ClipCell| {
            let r = (2.0 * cc.radius_bound() + slack) * (1.0 + 1e-9);
            r * r
        };
        let mut reach2 = reach_of(&s.cc);
        // The first shell is the seed's block with its 26 neighbours (ordered together); shell
        // s > 1 is the surface of the (2s+1)³ cube.
        let mut shell: i64 = 1;
        loop {
            if shell > max_shell.max(1) {
                break;
            }
            let lb_shell = if shell == 1 {
                0.0
            } else {
                (shell - 1) as f64 * bw_min + gap
            };
            if lb_shell * lb_shell * (1.0 - 1e-12) > reach2 {
                break;
            }
            if shell > FAR_SHELL {
                if let Some(far) = &g.far {
                    // A cell reaching far beyond its blocks (into sparsely filled space): the
                    // rest of the search on the k-d tree, skipping the shells already done.
                    return self.tree_search(far, sr.pos, s, Some(shell - 1), sr.exact_order);
                }
            }
            let (nc, dmax_out) = self.gather_shell(axis, s, sr, shell, reach2);
            // Nearest first, up to buckets: the candidates are distributed into BUCKETS
            // equal-width classes of d2 (a counting sort, no comparisons) and visited class by
            // class, in gather order inside a class. The visit stops at the first class whose
            // lower bound exceeds the reach (with a margin for the rounding of the class
            // index); candidates beyond the reach inside a class are skipped.
            // (Runs left out by the gather count with their distances: the classes are those
            // of every candidate within the reach.)
            let mut dmax = dmax_out;
            for c in &s.cand[..nc] {
                dmax = if c.0 > dmax { c.0 } else { dmax };
            }
            let scale_b = if dmax > 0.0 {
                BUCKETS as f64 / dmax
            } else {
                0.0
            };
            let mut count = [0u32; BUCKETS + 1];
            s.class.clear();
            s.class.extend(s.cand[..nc].iter().map(|c| {
                let b = ((c.0 * scale_b) as usize).min(BUCKETS - 1);
                count[b + 1] += 1;
                b as u8
            }));
            for b in 0..BUCKETS {
                count[b + 1] += count[b];
            }
            s.order.resize(nc, 0);
            for (i, &b) in s.class.iter().enumerate() {
                let b = b as usize;
                s.order[count[b] as usize] = i as u32;
                count[b] += 1;
            }
            // One loop over the classes in order (no loop per class: their lengths are
            // data-dependent and every loop exit would be mispredicted).
            for oi in 0..nc {
                let ci = s.order[oi] as usize;
                if (s.class[ci] as f64) * (1.0 - 1e-9) > reach2 * scale_b {
                    break;
                }
                let (d2, k, seg) = s.cand[ci];
                if d2 > reach2 {
                    continue;
                }
                let sg = s.segs[seg as usize];
                let q = g.pts[k as usize];
                let id = g.ids[k as usize];
                if d2 == 0.0 && sg.shift == [0; 3] {
                    return Err(duplicate(own, id, &p));
                }
                let r = offset(&q, &sg.sl, &p);
                if s.cc.clip_bisector(id, q, sg.shift, &r, d2, sg.tol)? {
                    reach2 = reach_of(&s.cc);
                }
            }
            shell += 1;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::WindowOrder;
    use crate::geom::Vec3;
    use crate::prelude::*;

    /// The pre-clip decision follows the probes' failure rate: on when at least 1/16 of them
    /// fail the filter, off below, off without a grid (k-d tree searches).
    #[test]
    fn pre_clip_pays_when_the_probes_fail_the_filter() {
        let d = Domain::walls([0.0; 3], [10.0; 3]);
        let s = SeedSet::poisson(20_000, &d.bounds, 5).unwrap();
        let t = Tessellation::new(s.clone(), d).unwrap();
        assert!(!t.pre_clip_pays(&|_: &Vec3, _: f64| true));
        assert!(t.pre_clip_pays(&|_: &Vec3, _: f64| false));
        // Slabs of seeds rejected: 1/5 of the box (pays), 1/100 (does not).
        assert!(t.pre_clip_pays(&|p: &Vec3, _: f64| p[0] > 2.0));
        assert!(!t.pre_clip_pays(&|p: &Vec3, _: f64| p[0] > 0.1));
        // The radius handed to the filter is 2 mean spacings (here (1000/20000)^(1/3)), enlarged
        // only by the filter ball's rounding slack.
        let sp = (1000.0f64 / 20_000.0).cbrt();
        assert!(!t.pre_clip_pays(&|_: &Vec3, r: f64| r >= 2.0 * sp && r < 2.0 * sp * 1.001));
        let k = Tessellation::new_kd(s, d).unwrap();
        assert!(!k.pre_clip_pays(&|_: &Vec3, _: f64| false));
    }

    /// `WindowOrder` gives every window's positions in increasing order and each cell's place
    /// in it, by its bitmap (dense windows) and its sorting path (sparse windows, and windows
    /// naming a position twice, where each place gets its own entry).
    #[test]
    fn window_order_sorts_and_ranks_every_window() {
        let mut rng = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = |m: u64| {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            rng % m
        };
        let mut o = WindowOrder::default();
        for &(n, len, dup) in &[
            (1usize, 1usize, false),
            (64, 64, false),
            (65, 3, false),
            (1000, 700, false),
            (1000, 10, false),
            (100_000, 20, false),
            (100_000, 50_000, false),
            (1000, 500, true),
            (100_000, 30, true),
        ] {
            // Distinct positions by a partial shuffle of 0..n, then a repeat if asked.
            let mut all: Vec<u32> = (0..n as u32).collect();
            for i in 0..len {
                let j = i + next((n - i) as u64) as usize;
                all.swap(i, j);
            }
            let mut chunk = all[..len].to_vec();
            if dup && len > 2 {
                chunk[len - 1] = chunk[len / 3];
            }
            o.set(&chunk, n);
            assert_eq!(o.sorted.len(), chunk.len());
            assert_eq!(o.rank.len(), chunk.len());
            assert!(o.sorted.windows(2).all(|w| w[0] <= w[1]), "n {n} len {len}");
            let mut ranks = o.rank.clone();
            ranks.sort_unstable();
            ranks.dedup();
            assert_eq!(ranks.len(), chunk.len(), "each place its own rank");
            for (i, &k) in chunk.iter().enumerate() {
                assert_eq!(o.sorted[o.rank[i] as usize], k);
            }
        }
    }
}
