//! Galaxies sampled on the exact faces, edges and vertices of a tessellation.
//!
//! # What is sampled
//! * **Faces**: points uniform by area on the exact face polygons. A face is convex; it is split
//!   into the fan triangles `(v0, v_k, v_k+1)`, a triangle is chosen with probability
//!   proportional to its area and a point is drawn uniformly in it (two uniforms, folded back
//!   into the triangle when their sum exceeds one): exact uniformity, no rejection.
//! * **Edges**: points uniform along the exact edge segments.
//! * **Vertices**: galaxies at the Voronoi vertices (the paper's vertex pair correlation).
//!
//! # Each element once
//! A face, edge or vertex is shared by the cells around it; it is sampled once, by the cell that
//! *owns* it, with a rule every cell around it evaluates the same way:
//! * a shared face belongs to the reported cell of smaller seed id (a face between a cell and
//!   its own periodic image: the image with the positive shift); when the other cell is not
//!   reported (outside the inner box of an amplify guard) the reported cell takes it;
//! * an edge or a vertex belongs to the reported seed of smallest id among its generators
//!   (the seeds whose cells meet there, from the exact vertex keys, so merged degenerate
//!   vertices — e.g. the 8 cubes around a lattice vertex — are one vertex); in a periodic
//!   domain, of the copies of the element around the owner, the one whose canonical frame is
//!   the owner itself.
//!
//! Faces on the domain's walls (and edges and vertices on walls) are excluded unless
//! [`SampleParams::walls`] is set.
//!
//! # Reproducible and thread-independent
//! Every element has a canonical key (faces: the two seed ids and the image shift, seen from
//! the smaller id; edges and vertices: their exact vertex keys), hashed with the RNG seed into
//! the seed of its own PCG-64 stream. An element's galaxies depend only on the RNG seed, its
//! key and its count. In density mode the count is a Poisson draw from the same stream. In
//! fixed-total mode the counts are a multinomial(N; m_e / M) over the elements, drawn
//! hierarchically: the cells (seed-id order) are cut into pieces of [`total_piece_cells`]
//! cells (a function of the cell and galaxy counts only); N is split over the pieces by
//! sequential conditional binomials n_c ~ Bin(N_rem, M_c / M_rem) from one stream; inside a
//! piece, its n_c galaxies go to the elements as n_c sorted uniforms on [0, M_c) (normalised
//! partial sums of exponentials, from the piece's own stream) falling into the elements'
//! measure intervals. The last piece of positive measure takes what remains, so the total is
//! exact. So a catalog is byte-identical for any number of threads, and memory is O(one piece
//! of cells), never the whole face list — except that a fixed-total run keeps, from its first
//! pass (the total measure M), the elements of up to [`SampleParams::cache_bytes`] of leading
//! pieces so that those cells are not computed twice.
//!
//! # Thick faces
//! With `thick = σ > 0` each face galaxy is displaced along the face normal by N(0, σ) (the
//! paper's Gaussian profile across a face); an edge galaxy by an isotropic 2D Gaussian in the
//! plane perpendicular to the edge; a vertex galaxy by an isotropic 3D Gaussian.
//!
//! ```
//! use vorocosm::catalogs::sample::{sample_galaxies, Amount, SampleParams, Structure};
//! use vorocosm::cells::{Domain, Tessellation};
//! use vorocosm::seeds::SeedSet;
//! let d = Domain::cube(10.0);
//! let t = Tessellation::new(SeedSet::poisson(100, &d.bounds, 1).unwrap(), d).unwrap();
//! let p = SampleParams { amount: Amount::Total(500), ..SampleParams::default() };
//! let g = sample_galaxies(&t, &p).unwrap();
//! assert_eq!(g.len(), 500);
//! assert!(g.iter().all(|g| g.neighbor() >= 0)); // walls excluded by default
//! ```

use crate::cells::stats::KahanSum;
use crate::cells::{Cell, Order, Selection, Tessellation, VertexKey};
use crate::error::{Error, Result};
use crate::geom::{cross, dot, norm, scale, sub, Vec3};
use rand::{RngExt, SeedableRng};
use rand_distr::{Binomial, Distribution, Exp1, Poisson, StandardNormal};
use rand_pcg::Pcg64;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Which structure of the tessellation carries the galaxies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Structure {
    /// Face polygons (uniform by area).
    Faces,
    /// Edges (uniform by length).
    Edges,
    /// Vertices.
    Vertices,
}

impl std::str::FromStr for Structure {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "faces" | "face" => Ok(Structure::Faces),
            "edges" | "edge" => Ok(Structure::Edges),
            "vertices" | "vertex" => Ok(Structure::Vertices),
            o => Err(format!(
                "unknown structure '{o}' (expected faces, edges or vertices)"
            )),
        }
    }
}

impl Structure {
    /// Lower-case name (`faces`, `edges`, `vertices`).
    pub fn name(&self) -> &'static str {
        match self {
            Structure::Faces => "faces",
            Structure::Edges => "edges",
            Structure::Vertices => "vertices",
        }
    }
}

/// How many galaxies.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Amount {
    /// Mean galaxies per unit measure (faces: per unit area; edges: per unit length; vertices:
    /// per vertex); each element gets a Poisson count of mean `density × measure`.
    Density(f64),
    /// Exactly this many galaxies in all, multinomial over the elements with probabilities
    /// proportional to their measure.
    Total(u64),
}

/// Parameters of a sampling run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleParams {
    /// Faces, edges or vertices.
    pub on: Structure,
    /// Density or total count.
    pub amount: Amount,
    /// Standard deviation σ of the Gaussian offset from the structure (length unit); 0 = thin.
    pub thick: f64,
    /// Include elements on the domain's walls.
    pub walls: bool,
    /// RNG seed.
    pub seed: u64,
    /// The most galaxies a run may hold in memory at once (galaxies, not bytes): one cell's
    /// galaxies are drawn together, and a catalogue's in-memory routes
    /// ([`crate::catalogs::catalog::collect_catalog`]) keep every row. A run that would exceed
    /// it stops with [`Error::InvalidParameter`] before it allocates, instead of exhausting
    /// memory; the command line derives it from the memory limit. At most `u32::MAX`.
    pub max_in_memory: u64,
    /// Bytes of sampled elements a fixed-total run may keep from its first pass so that those
    /// cells are not computed twice (see [`FIXED_TOTAL_CACHE_BYTES`], the default). A memory
    /// budget, not a correctness knob: the catalogue is the same for any value (0 computes
    /// every cell twice). The command line derives it from the memory limit.
    pub cache_bytes: u64,
}

/// Default of [`SampleParams::max_in_memory`]: 2^26 galaxies (≈ 6.4 GB of [`Galaxy`] records).
pub const DEFAULT_MAX_IN_MEMORY: u64 = 1 << 26;

impl Default for SampleParams {
    /// Thin faces, one galaxy per unit area, walls excluded, the project's default RNG seed.
    fn default() -> Self {
        SampleParams {
            on: Structure::Faces,
            amount: Amount::Density(1.0),
            thick: 0.0,
            walls: false,
            seed: crate::config::DEFAULT_RNG_SEED,
            max_in_memory: DEFAULT_MAX_IN_MEMORY,
            cache_bytes: FIXED_TOTAL_CACHE_BYTES as u64,
        }
    }
}

impl SampleParams {
    /// Checks the parameters.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for σ < 0 or not finite, a density that is not positive
    /// and finite, or `max_in_memory` outside 1 ..= `u32::MAX`.
    pub fn validate(&self) -> Result<()> {
        if self.max_in_memory == 0 || self.max_in_memory > u32::MAX as u64 {
            return Err(Error::param(
                "max_in_memory",
                format!("must be in 1 ..= {}, got {}", u32::MAX, self.max_in_memory),
            ));
        }
        if !(self.thick.is_finite() && self.thick >= 0.0) {
            return Err(Error::param(
                "thick",
                format!("σ must be ≥ 0, got {}", self.thick),
            ));
        }
        if let Amount::Density(d) = self.amount {
            if !(d.is_finite() && d > 0.0) {
                return Err(Error::param(
                    "density",
                    format!("must be positive, got {d}"),
                ));
            }
        }
        Ok(())
    }

    /// The error of a run that would hold `n` galaxies in memory at once (`what`: where).
    pub fn too_many(&self, n: u64, what: &str) -> Error {
        let (name, fix) = match self.amount {
            Amount::Density(_) => ("density", "a lower density"),
            Amount::Total(_) => ("galaxies", "fewer galaxies"),
        };
        Error::param(
            name,
            format!(
                "{what} would hold {n} galaxies in memory at once, more than the {} that fit \
                 (the memory limit; see --max-memory): use {fix} or more seeds",
                self.max_in_memory
            ),
        )
    }
}

/// Marks an unused slot of [`Galaxy::gens`].
pub const NO_GEN: i64 = i64::MIN;

/// One sampled galaxy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Galaxy {
    /// Position (domain length unit). Periodic domains: may lie up to a cell size outside the
    /// box (the owner cell's frame); wrap it if needed.
    pub pos: Vec3,
    /// Generators: faces `[owner cell, neighbour]` (neighbour < 0: a wall); edges and vertices
    /// the sorted ids of the seeds (and walls, < 0) whose cells meet there, the smallest four.
    /// Unused slots are [`NO_GEN`].
    pub gens: [i64; 4],
    /// Number of generators of the element (may exceed 4 for degenerate vertices and edges).
    pub n_gens: u8,
    /// The owner cell (the cell that sampled the element).
    pub cell: u32,
    /// Measure of the element: face area, edge length, or 0 for a vertex.
    pub measure: f64,
    /// Faces: signed offset along the face normal pointing out of the smaller-id cell of the
    /// two (thick faces); edges and vertices: length of the offset. 0 for thin structures.
    pub offset: f64,
    /// The element's stream key (hash of the RNG seed and the element's canonical key).
    pub key: u64,
    /// Index of the galaxy within its element.
    pub index: u32,
}

impl Galaxy {
    /// For a face galaxy the neighbour across the face (for edges and vertices the second
    /// generator).
    pub fn neighbor(&self) -> i64 {
        self.gens[1]
    }

    /// A per-galaxy random stream (for later random decisions about this galaxy, e.g. its
    /// luminosity), derived from its element key, its index and a purpose tag: thread- and
    /// order-independent.
    pub fn rng(&self, purpose: u64) -> Pcg64 {
        Pcg64::seed_from_u64(mix(&[self.key, self.index as u64, purpose]))
    }
}

/// SplitMix64 finaliser.
#[inline]
fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Hash of a sequence of words (SplitMix64 chained; fixed across platforms and versions).
pub fn mix(words: &[u64]) -> u64 {
    let mut h = 0x6A09_E667_F3BC_C908u64;
    for &w in words {
        h = splitmix(h ^ w);
    }
    h
}

fn mix_vkey(words: &mut Vec<u64>, k: &VertexKey) {
    for g in &k.0 {
        words.push(g.0 as u64);
        for s in g.1 {
            words.push(s as i64 as u64);
        }
    }
}

/// One element (face, edge or vertex) owned by a cell, ready to be sampled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Element {
    /// Generators (as in [`Galaxy::gens`]).
    pub gens: [i64; 4],
    /// Number of generators.
    pub n_gens: u8,
    /// Stream key.
    pub key: u64,
    /// Area, length, or 1 for a vertex (the weight of the multinomial).
    pub measure: f64,
    /// Faces: unit normal pointing out of the smaller-id cell (walls: out of the cell); edges:
    /// unit direction; vertices: zero.
    pub dir: Vec3,
    /// Start of the element's points in [`CellElements::pts`].
    pub start: u32,
    /// Number of points (face polygon vertices, 2 edge endpoints, 1 vertex).
    pub len: u32,
    /// Centre of a bounding sphere of the element (for survey pre-filters).
    pub center: Vec3,
    /// Radius of that sphere.
    pub radius: f64,
}

/// The elements a cell owns, with their points in one flat array.
#[derive(Clone, Debug, Default)]
pub struct CellElements {
    /// The owner cell.
    pub cell: u32,
    /// The elements.
    pub elems: Vec<Element>,
    /// Their points (see [`Element::start`]).
    pub pts: Vec<Vec3>,
}

impl CellElements {
    /// The points of element `e`.
    pub fn points(&self, e: &Element) -> &[Vec3] {
        &self.pts[e.start as usize..(e.start + e.len) as usize]
    }
}

fn shift_positive(s: [i32; 3]) -> bool {
    s > [0; 3]
}

/// Whether `cell` owns its face `f` (see the module docs): walls only when `walls`; a shared
/// face by the reported cell of smaller id (the positive image shift for a face with the cell's
/// own image), or by the reported side when the other is not reported.
pub fn owns_face(t: &Tessellation, cell: &Cell, f: usize, walls: bool) -> bool {
    let fc = &cell.faces[f];
    if fc.neighbor < 0 {
        return walls;
    }
    let n = fc.neighbor as u32;
    if n == cell.id {
        return shift_positive(fc.shift);
    }
    n > cell.id || !t.is_reported(n)
}

fn bounding(pts: &[Vec3]) -> (Vec3, f64) {
    let n = pts.len() as f64;
    let c = pts
        .iter()
        .fold([0.0; 3], |s, p| [s[0] + p[0], s[1] + p[1], s[2] + p[2]]);
    let c = scale(&c, 1.0 / n);
    let r = pts.iter().map(|p| norm(&sub(p, &c))).fold(0.0, f64::max);
    (c, r * (1.0 + 1e-12) + 1e-300)
}

fn fill_gens(ids: &[i64]) -> ([i64; 4], u8) {
    let mut g = [NO_GEN; 4];
    for (k, &x) in ids.iter().take(4).enumerate() {
        g[k] = x;
    }
    (g, ids.len().min(255) as u8)
}

/// The owner of an edge or a vertex: the reported seed of smallest id among `gens` (sorted).
fn owner_of(t: &Tessellation, gens: &[i64]) -> Option<u32> {
    gens.iter()
        .filter(|&&g| g >= 0)
        .map(|&g| g as u32)
        .find(|&g| t.is_reported(g))
}

/// Lists the elements of `cell` that it owns for a sampling run on `on` (see the module docs
/// for the rule), appending to `out` (cleared first).
pub fn cell_elements(t: &Tessellation, cell: &Cell, p: &SampleParams, out: &mut CellElements) {
    out.cell = cell.id;
    out.elems.clear();
    out.pts.clear();
    match p.on {
        Structure::Faces => face_elements(t, cell, p, out),
        Structure::Edges => edge_elements(t, cell, p, out),
        Structure::Vertices => vertex_elements(t, cell, p, out),
    }
}

fn face_elements(t: &Tessellation, cell: &Cell, p: &SampleParams, out: &mut CellElements) {
    for (f, fc) in cell.faces.iter().enumerate() {
        if !owns_face(t, cell, f, p.walls) {
            continue;
        }
        let start = out.pts.len() as u32;
        let c = cell.id as i64;
        // Canonical vertex order, so that the face's galaxies do not depend on which side
        // samples it: start at the vertex of smallest key, counter-clockwise seen from outside
        // the smaller-id cell (this cell's loop reversed when the owner is the larger id).
        let fv = cell.face_vertices(f);
        let m = (0..fv.len())
            .min_by_key(|&i| min_key(cell, fv[i] as usize))
            .unwrap_or(0);
        let flip = fc.neighbor >= 0 && fc.neighbor < c;
        for i in 0..fv.len() {
            let j = if flip {
                (m + fv.len() - i) % fv.len()
            } else {
                (m + i) % fv.len()
            };
            out.pts.push(cell.vertices[fv[j] as usize]);
        }
        let len = out.pts.len() as u32 - start;
        let key = if fc.neighbor < 0 {
            mix(&[p.seed, 1, c as u64, fc.neighbor as u64])
        } else if fc.neighbor >= c {
            let s = fc.shift;
            mix(&[
                p.seed,
                1,
                c as u64,
                fc.neighbor as u64,
                s[0] as i64 as u64,
                s[1] as i64 as u64,
                s[2] as i64 as u64,
            ])
        } else {
            let s = fc.shift;
            mix(&[
                p.seed,
                1,
                fc.neighbor as u64,
                c as u64,
                (-s[0]) as i64 as u64,
                (-s[1]) as i64 as u64,
                (-s[2]) as i64 as u64,
            ])
        };
        let (center, radius) = bounding(&out.pts[start as usize..]);
        out.elems.push(Element {
            gens: [c, fc.neighbor, NO_GEN, NO_GEN],
            n_gens: 2,
            key,
            measure: fc.area,
            dir: if flip {
                scale(&fc.normal, -1.0)
            } else {
                fc.normal
            },
            start,
            len,
            center,
            radius,
        });
    }
}

fn min_key(cell: &Cell, k: usize) -> VertexKey {
    // Keys of a vertex are canonical; the smallest is the same in every cell.
    *cell
        .vertex_keys(k)
        .iter()
        .min()
        .expect("every vertex has a key")
}

fn edge_elements(t: &Tessellation, cell: &Cell, p: &SampleParams, out: &mut CellElements) {
    // Directed edges (u, v) with their face; each undirected edge is taken from u < v.
    let mut dir: Vec<(u32, u32, u32)> = Vec::with_capacity(cell.face_verts.len());
    for f in 0..cell.n_faces() {
        let l = cell.face_vertices(f);
        for k in 0..l.len() {
            dir.push((l[k], l[(k + 1) % l.len()], f as u32));
        }
    }
    let mut sorted: Vec<(u32, u32, u32)> = dir.clone();
    sorted.sort_unstable();
    let mut words = Vec::with_capacity(40);
    for &(u, v, f) in &dir {
        if u > v {
            continue;
        }
        let g = match sorted.binary_search_by(|e| (e.0, e.1).cmp(&(v, u))) {
            Ok(i) => sorted[i].2,
            Err(_) => continue, // not a closed cell (cannot happen for a validated cell)
        };
        let (fa, fb) = (&cell.faces[f as usize], &cell.faces[g as usize]);
        // Generators: the seeds whose cells meet along the edge = those shared by both
        // endpoints' keys (merged degenerate vertices carry several keys).
        let gu = cell.vertex_generators(u as usize);
        let gv = cell.vertex_generators(v as usize);
        let gens: Vec<i64> = gu.iter().copied().filter(|x| gv.contains(x)).collect();
        if !p.walls && gens.iter().any(|&x| x < 0) {
            continue;
        }
        if owner_of(t, &gens) != Some(cell.id) {
            continue;
        }
        // Periodic copies of the edge around the owner: take the copy whose own-image faces
        // have positive shifts.
        if (fa.neighbor == cell.id as i64 && !shift_positive(fa.shift))
            || (fb.neighbor == cell.id as i64 && !shift_positive(fb.shift))
        {
            continue;
        }
        let (ku, kv) = (min_key(cell, u as usize), min_key(cell, v as usize));
        let (a, b, ka, kb) = if ku <= kv {
            (u, v, ku, kv)
        } else {
            (v, u, kv, ku)
        };
        words.clear();
        words.extend_from_slice(&[p.seed, 2]);
        mix_vkey(&mut words, &ka);
        mix_vkey(&mut words, &kb);
        let pa = cell.vertices[a as usize];
        let pb = cell.vertices[b as usize];
        let d = sub(&pb, &pa);
        let len = norm(&d);
        let start = out.pts.len() as u32;
        out.pts.push(pa);
        out.pts.push(pb);
        let (center, radius) = bounding(&[pa, pb]);
        let (gg, n) = fill_gens(&gens);
        out.elems.push(Element {
            gens: gg,
            n_gens: n,
            key: mix(&words),
            measure: len,
            dir: if len > 0.0 {
                scale(&d, 1.0 / len)
            } else {
                [0.0; 3]
            },
            start,
            len: 2,
            center,
            radius,
        });
    }
}

fn vertex_elements(t: &Tessellation, cell: &Cell, p: &SampleParams, out: &mut CellElements) {
    let mut words = Vec::with_capacity(20);
    for k in 0..cell.n_vertices() {
        let gens = cell.vertex_generators(k);
        if !p.walls && gens.iter().any(|&x| x < 0) {
            continue;
        }
        if owner_of(t, &gens) != Some(cell.id) {
            continue;
        }
        if cell.vframe.get(k).is_some_and(|s| *s != [0; 3]) {
            continue;
        }
        words.clear();
        words.extend_from_slice(&[p.seed, 3]);
        mix_vkey(&mut words, &min_key(cell, k));
        let start = out.pts.len() as u32;
        let pos = cell.vertices[k];
        out.pts.push(pos);
        let (gg, n) = fill_gens(&gens);
        out.elems.push(Element {
            gens: gg,
            n_gens: n,
            key: mix(&words),
            measure: 1.0,
            dir: [0.0; 3],
            start,
            len: 1,
            center: pos,
            radius: 1e-300,
        });
    }
}

/// A uniform point in the convex polygon `v` (exact uniformity: fan triangles weighted by
/// area, then uniform in the triangle).
pub fn uniform_in_polygon<R: rand::Rng + ?Sized>(v: &[Vec3], rng: &mut R) -> Vec3 {
    let n = v.len();
    if n < 3 {
        return v[0];
    }
    let mut tot = 0.0;
    let mut areas = [0.0f64; 64];
    let big = n - 2 > areas.len();
    let mut heap: Vec<f64> = Vec::new();
    for k in 1..n - 1 {
        let a = norm(&cross(&sub(&v[k], &v[0]), &sub(&v[k + 1], &v[0])));
        tot += a;
        if big {
            heap.push(tot);
        } else {
            areas[k - 1] = tot;
        }
    }
    let cum: &[f64] = if big { &heap } else { &areas[..n - 2] };
    let u: f64 = rng.random::<f64>() * tot;
    let k = cum.iter().position(|&c| u < c).unwrap_or(n - 3) + 1;
    let (mut r1, mut r2): (f64, f64) = (rng.random(), rng.random());
    if r1 + r2 > 1.0 {
        r1 = 1.0 - r1;
        r2 = 1.0 - r2;
    }
    let (a, b, c) = (v[0], v[k], v[k + 1]);
    std::array::from_fn(|i| a[i] + r1 * (b[i] - a[i]) + r2 * (c[i] - a[i]))
}

/// Two unit vectors perpendicular to the unit vector `d` (and to each other).
fn perpendiculars(d: &Vec3) -> (Vec3, Vec3) {
    let a = if d[0].abs() < 0.6 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let e1 = cross(d, &a);
    let e1 = scale(&e1, 1.0 / norm(&e1));
    (e1, cross(d, &e1))
}

/// Draws `count` galaxies on element `e` (points `pts`) from `rng`, appending to `out`.
pub fn sample_element(
    e: &Element,
    pts: &[Vec3],
    cell: u32,
    count: u64,
    thick: f64,
    rng: &mut Pcg64,
    out: &mut Vec<Galaxy>,
) {
    let perp = if pts.len() == 2 && thick > 0.0 && e.measure > 0.0 {
        Some(perpendiculars(&e.dir))
    } else {
        None
    };
    for i in 0..count {
        let mut pos = match pts.len() {
            1 => pts[0],
            2 => {
                let u: f64 = rng.random();
                std::array::from_fn(|k| pts[0][k] + u * (pts[1][k] - pts[0][k]))
            }
            _ => uniform_in_polygon(pts, rng),
        };
        let mut offset = 0.0;
        if thick > 0.0 {
            match pts.len() {
                1 => {
                    let g: [f64; 3] =
                        std::array::from_fn(|_| thick * rng.sample::<f64, _>(StandardNormal));
                    offset = norm(&g);
                    pos = std::array::from_fn(|k| pos[k] + g[k]);
                }
                2 => {
                    let (e1, e2) = perp.unwrap_or(([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]));
                    let a = thick * rng.sample::<f64, _>(StandardNormal);
                    let b = thick * rng.sample::<f64, _>(StandardNormal);
                    offset = a.hypot(b);
                    pos = std::array::from_fn(|k| pos[k] + a * e1[k] + b * e2[k]);
                }
                _ => {
                    let a = thick * rng.sample::<f64, _>(StandardNormal);
                    offset = a;
                    pos = std::array::from_fn(|k| pos[k] + a * e.dir[k]);
                }
            }
        }
        out.push(Galaxy {
            pos,
            gens: e.gens,
            n_gens: e.n_gens,
            cell,
            measure: if pts.len() == 1 { 0.0 } else { e.measure },
            offset,
            key: e.key,
            index: i as u32,
        });
    }
}

/// Poisson count of mean `lambda` (0 for `lambda` ≤ 0).
fn poisson<R: rand::Rng + ?Sized>(lambda: f64, rng: &mut R) -> u64 {
    if lambda <= 0.0 {
        return 0;
    }
    match Poisson::new(lambda) {
        Ok(d) => d.sample(rng) as u64,
        Err(_) => 0,
    }
}

/// Galaxies held in memory at once by a streaming run (about; galaxies): the visit works on
/// pieces of cells sized to hold this many.
pub const GALAXY_CHUNK: usize = 1 << 16;

/// How far a thick structure's galaxies may stray from the element for pre-filters: 10 σ
/// (probability below 1e-23 per galaxy).
pub const THICK_FILTER_SIGMAS: f64 = 10.0;

/// Counters of a sampling run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct SampleStats {
    /// Cells visited.
    pub cells: u64,
    /// Elements owned (over all visited cells).
    pub elements: u64,
    /// Their total measure (area, length or vertex count).
    pub total_measure: f64,
    /// Galaxies drawn (before any filter downstream).
    pub galaxies: u64,
}

/// Total measure and number of the elements owned by the cells of `sel` (a first pass for
/// [`Amount::Total`]; the sum is compensated, in seed-id order).
///
/// # Errors
/// Errors of the tessellation.
pub fn total_measure(t: &Tessellation, sel: &Selection, p: &SampleParams) -> Result<(f64, u64)> {
    let mut sum = KahanSum::default();
    let mut n = 0u64;
    t.visit(
        sel,
        Order::Id,
        |c| {
            let mut ce = CellElements::default();
            cell_elements(t, c, p, &mut ce);
            ce.elems.iter().map(|e| e.measure).collect::<Vec<f64>>()
        },
        |m| {
            for x in &m {
                sum.add(*x);
            }
            n += m.len() as u64;
            Ok(())
        },
    )?;
    Ok((sum.value(), n))
}

/// The total measure for [`Amount::Total`]: for faces of a whole domain (no amplify guard)
/// from the engine's fast per-cell numbers — Σ areas of the cells is twice the shared-face
/// area plus the wall area, and the walls tile the box surface — else a full pass
/// ([`total_measure`]). The fast value agrees with the face sum to rounding; the sampler's last
/// element absorbs the difference, so the total count is exact either way.
///
/// # Errors
/// Errors of the tessellation.
pub fn total_measure_for(t: &Tessellation, sel: &Selection, p: &SampleParams) -> Result<f64> {
    if p.on == Structure::Faces && *sel == Selection::All && t.inner().is_none() {
        let mut sum = KahanSum::default();
        t.visit_numbers(sel, Order::Id, |n| {
            sum.add(n.area);
            Ok(())
        })?;
        let d = t.domain();
        let walls = if d.periodic {
            0.0
        } else {
            let e = d.bounds.size();
            2.0 * (e[0] * e[1] + e[1] * e[2] + e[2] * e[0])
        };
        let shared = 0.5 * (sum.value() - walls);
        return Ok(if p.walls { shared + walls } else { shared });
    }
    Ok(total_measure(t, sel, p)?.0)
}

/// Streams the galaxies of the cells of `sel`, cell by cell in seed-id order, to `sink`.
/// `keep(center, radius)` may reject elements whose bounding sphere (grown by
/// [`THICK_FILTER_SIGMAS`] σ for thick structures) cannot meet the region of interest; it only
/// saves work — the galaxies handed over are exactly those of an unfiltered run whose
/// elements it keeps.
///
/// # Errors
/// Invalid parameters; errors of the tessellation or of the sink.
pub fn visit_galaxies<K, S>(
    t: &Tessellation,
    sel: &Selection,
    p: &SampleParams,
    keep: K,
    mut sink: S,
) -> Result<SampleStats>
where
    K: Fn(&Vec3, f64) -> bool + Sync,
    S: FnMut(&[Galaxy]) -> Result<()>,
{
    visit_galaxies_with(t, sel, p, keep, |g: &[Galaxy]| g.to_vec(), |g| sink(&g))
}

/// [`visit_galaxies`] with a per-cell `transform` of the galaxies (run in parallel, on the
/// worker threads) whose results go to `sink` in seed-id order.
///
/// # Errors
/// Invalid parameters; errors of the tessellation or of the sink.
pub fn visit_galaxies_with<K, F, T, S>(
    t: &Tessellation,
    sel: &Selection,
    p: &SampleParams,
    keep: K,
    transform: F,
    mut sink: S,
) -> Result<SampleStats>
where
    K: Fn(&Vec3, f64) -> bool + Sync,
    F: Fn(&[Galaxy]) -> T + Sync,
    T: Send,
    S: FnMut(T) -> Result<()>,
{
    p.validate()?;
    let grow = THICK_FILTER_SIGMAS * p.thick;
    let mut stats = SampleStats::default();
    match p.amount {
        Amount::Density(d) => {
            let mut total = KahanSum::default();
            // Pieces of cells sized so that a piece holds about GALAXY_CHUNK galaxies: memory
            // stays independent of the number of galaxies (the output does not depend on the
            // piece sizes: every element has its own stream).
            let ids = t.selection_ids(sel, Order::Id)?;
            let mut at = 0usize;
            let mut piece = 256usize;
            while at < ids.len() {
                let end = (at + piece).min(ids.len());
                let piece_sel = Selection::Ids(ids[at..end].to_vec());
                let before = stats.galaxies;
                t.visit(
                    &piece_sel,
                    Order::Id,
                    |c| {
                        with_elements_scratch(|ce| {
                            cell_elements(t, c, p, ce);
                            with_galaxy_scratch(|out| {
                                let mut m = KahanSum::default();
                                for e in &ce.elems {
                                    m.add(e.measure);
                                    if !keep(&e.center, e.radius + grow) {
                                        continue;
                                    }
                                    let mut rng = Pcg64::seed_from_u64(e.key);
                                    let n = poisson(d * e.measure, &mut rng);
                                    let held = (out.len() as u64).saturating_add(n);
                                    if held > p.max_in_memory {
                                        return Err(p.too_many(held, &format!("cell {}", c.id)));
                                    }
                                    sample_element(
                                        e,
                                        ce.points(e),
                                        c.id,
                                        n,
                                        p.thick,
                                        &mut rng,
                                        out,
                                    );
                                }
                                Ok((
                                    ce.elems.len() as u64,
                                    m.value(),
                                    out.len() as u64,
                                    transform(out),
                                ))
                            })
                        })
                    },
                    |r| {
                        let (ne, m, ng, g) = r?;
                        stats.cells += 1;
                        stats.elements += ne;
                        total.add(m);
                        stats.galaxies += ng;
                        sink(g)
                    },
                )?;
                let per_cell = (stats.galaxies - before) as f64 / (end - at) as f64;
                piece = ((GALAXY_CHUNK as f64 / per_cell.max(1e-9)) as usize)
                    .clamp(MIN_PIECE_CELLS, crate::config::STREAM_CHUNK);
                at = end;
            }
            stats.total_measure = total.value();
        }
        // Nothing to draw: no pass over the cells at all.
        Amount::Total(0) => {}
        Amount::Total(n_total) => {
            let ids = t.selection_ids(sel, Order::Id)?;
            // Some cell would hold more than max_in_memory (pigeonhole): refuse before any pass.
            if n_total > p.max_in_memory.saturating_mul(ids.len() as u64) {
                return Err(p.too_many(
                    n_total.div_ceil(ids.len().max(1) as u64),
                    "each cell, on average,",
                ));
            }
            let piece = total_piece_cells(ids.len(), n_total);
            // The first pass (the total measure) keeps the elements of its first pieces while
            // they fit in `p.cache_bytes`, so those cells are computed once.
            let (m_total, mut cached) = first_pass(t, sel, p, &ids, piece)?;
            if n_total > 0 && (m_total.is_nan() || m_total <= 0.0) {
                return Err(Error::param(
                    "galaxies",
                    format!(
                        "the region has no {} to put galaxies on (total measure 0)",
                        p.on.name()
                    ),
                ));
            }
            // The split of N over the pieces: sequential conditional binomials
            // n_c ~ Bin(N_rem, M_c / M_rem) from one stream, in piece order. A piece whose
            // measure is positive is held back until the next such piece arrives, so that the
            // last one takes exactly what remains (the total is exact whatever the rounding of
            // M); pieces of measure 0 behind it wait with it (the output stays in id order).
            let mut rng = Pcg64::seed_from_u64(mix(&[p.seed, 0x6d75_6c74_696e_6f6d]));
            let mut n_rem = n_total;
            let mut done = KahanSum::default();
            let mut held: Vec<Piece> = Vec::new();
            let mut held_measure = 0.0;
            let draw_piece = |pc: Piece,
                              k: u64,
                              stats: &mut SampleStats,
                              sink: &mut S|
             -> Result<()> {
                if k > p.max_in_memory.saturating_mul(pc.cells.len() as u64) {
                    return Err(p.too_many(
                        k.div_ceil(pc.cells.len().max(1) as u64),
                        "a cell, on average over its piece,",
                    ));
                }
                let counts = split_piece(&pc, k, p.seed);
                for (ce, ks) in pc.cells.iter().zip(&counts) {
                    let held = ks.iter().fold(0u64, |a, &b| a.saturating_add(b));
                    if held > p.max_in_memory {
                        return Err(p.too_many(held, &format!("cell {}", ce.cell)));
                    }
                }
                let out: Vec<(u64, u64, T)> = pc
                    .cells
                    .par_iter()
                    .zip(counts.par_iter())
                    .map(|(ce, ks)| {
                        with_galaxy_scratch(|g| {
                            for (e, &k) in ce.elems.iter().zip(ks) {
                                if k > 0 && keep(&e.center, e.radius + grow) {
                                    let mut r = Pcg64::seed_from_u64(e.key);
                                    sample_element(e, ce.points(e), ce.cell, k, p.thick, &mut r, g);
                                }
                            }
                            (ce.elems.len() as u64, g.len() as u64, transform(g))
                        })
                    })
                    .collect();
                for (ne, ng, x) in out {
                    stats.cells += 1;
                    stats.elements += ne;
                    stats.galaxies += ng;
                    sink(x)?;
                }
                Ok(())
            };
            for (index, chunk) in ids.chunks(piece).enumerate() {
                let pc = match cached.pop_front() {
                    Some(pc) => pc,
                    None => Piece::new(index as u64, piece_elements(t, p, chunk)?.0),
                };
                if pc.measure > 0.0 {
                    if held_measure > 0.0 {
                        // Decide the held pieces now that a later piece of positive measure
                        // exists.
                        let rest = m_total - done.value();
                        let q = if rest > 0.0 { held_measure / rest } else { 1.0 };
                        let k = binomial(n_rem, q, &mut rng);
                        n_rem -= k;
                        done.add(held_measure);
                        let mut first = true;
                        for h in held.drain(..) {
                            let kh = if first { k } else { 0 };
                            first = false;
                            draw_piece(h, kh, &mut stats, &mut sink)?;
                        }
                    } else {
                        for h in held.drain(..) {
                            draw_piece(h, 0, &mut stats, &mut sink)?;
                        }
                    }
                    held_measure = pc.measure;
                }
                held.push(pc);
            }
            if n_rem > 0 && held_measure <= 0.0 {
                return Err(Error::param(
                    "galaxies",
                    format!(
                        "the region has no {} to put galaxies on (total measure 0)",
                        p.on.name()
                    ),
                ));
            }
            let mut first = true;
            for h in held.drain(..) {
                let kh = if first && held_measure > 0.0 {
                    n_rem
                } else {
                    0
                };
                first = false;
                draw_piece(h, kh, &mut stats, &mut sink)?;
            }
            stats.total_measure = m_total;
        }
    }
    Ok(stats)
}

/// Default of [`SampleParams::cache_bytes`]: bytes of sampled elements a fixed-total run keeps from its first pass (the pass that sums
/// the total measure) so that those cells are not computed twice: the first pieces, in id
/// order, up to this budget (≈ 1.9 kB per cell for faces: 10^5 cells fit). Beyond it the first
/// pass only sums measures (for faces of a whole domain, the engine's fast cell areas) and the
/// second computes those cells again. Memory does not depend on the number of galaxies.
pub const FIXED_TOTAL_CACHE_BYTES: usize = 256 << 20;

fn elements_bytes(ce: &CellElements) -> usize {
    std::mem::size_of::<CellElements>()
        + ce.elems.len() * std::mem::size_of::<Element>()
        + ce.pts.len() * std::mem::size_of::<Vec3>()
}

/// The elements of the cells `chunk` (id order), each at its exact size, with the sum of the
/// cells' surface areas (compensated, id order).
fn piece_elements(
    t: &Tessellation,
    p: &SampleParams,
    chunk: &[u32],
) -> Result<(Vec<CellElements>, KahanSum)> {
    let mut cells = Vec::with_capacity(chunk.len());
    let mut area = KahanSum::default();
    t.visit(
        &Selection::Ids(chunk.to_vec()),
        Order::Id,
        |c| {
            // Built in the thread's buffer, kept at its exact size.
            with_elements_scratch(|ce| {
                cell_elements(t, c, p, ce);
                (ce.clone(), c.area)
            })
        },
        |(ce, a)| {
            cells.push(ce);
            area.add(a);
            Ok(())
        },
    )?;
    Ok((cells, area))
}

/// The first pass of a fixed-total run: the total measure of the elements of `ids` (pieces
/// of `piece` cells) and the leading pieces whose elements fit in [`SampleParams::cache_bytes`].
/// Faces of a whole domain (no amplify guard): from the cells' surface areas (Σ areas = twice
/// the shared-face area plus the wall area; the walls tile the box surface), full cells for
/// the kept pieces and the engine's fast numbers for the rest; otherwise the sum of the
/// elements' measures.
fn first_pass(
    t: &Tessellation,
    sel: &Selection,
    p: &SampleParams,
    ids: &[u32],
    piece: usize,
) -> Result<(f64, std::collections::VecDeque<Piece>)> {
    let mut cached = std::collections::VecDeque::new();
    let mut bytes = 0usize;
    let mut area = KahanSum::default();
    let mut owned = KahanSum::default();
    let mut at = 0usize;
    for (index, chunk) in ids.chunks(piece).enumerate() {
        if bytes as u64 >= p.cache_bytes {
            break;
        }
        let (cells, a) = piece_elements(t, p, chunk)?;
        bytes += cells.iter().map(elements_bytes).sum::<usize>();
        area.add(a.value());
        for c in &cells {
            for e in &c.elems {
                owned.add(e.measure);
            }
        }
        cached.push_back(Piece::new(index as u64, cells));
        at += chunk.len();
    }
    let rest = Selection::Ids(ids[at..].to_vec());
    let fast_faces = p.on == Structure::Faces && *sel == Selection::All && t.inner().is_none();
    if !fast_faces || at == ids.len() {
        if at < ids.len() {
            owned.add(total_measure(t, &rest, p)?.0);
        }
        return Ok((owned.value(), cached));
    }
    if at < ids.len() {
        t.visit_numbers(&rest, Order::Id, |n| {
            area.add(n.area);
            Ok(())
        })?;
    }
    let d = t.domain();
    let walls = if d.periodic {
        0.0
    } else {
        let e = d.bounds.size();
        2.0 * (e[0] * e[1] + e[1] * e[2] + e[2] * e[0])
    };
    let shared = 0.5 * (area.value() - walls);
    Ok((if p.walls { shared + walls } else { shared }, cached))
}

/// Cells per piece of a fixed-total run on `cells` cells with `n` galaxies: about
/// [`GALAXY_CHUNK`] galaxies per piece, between [`MIN_PIECE_CELLS`] and [`crate::config::STREAM_CHUNK`] cells. It
/// depends only on the two counts (never on the thread count), so the pieces — and the
/// catalog — are the same for any number of threads.
pub fn total_piece_cells(cells: usize, n: u64) -> usize {
    let per = (GALAXY_CHUNK as f64 * cells as f64 / n.max(1) as f64).floor();
    (per.min(crate::config::STREAM_CHUNK as f64) as usize).max(MIN_PIECE_CELLS)
}

/// Fewest cells of a piece ([`total_piece_cells`], and the density mode's adaptive pieces):
/// a piece holds about [`GALAXY_CHUNK`] galaxies, or this many cells when a cell holds more
/// (so a piece in flight holds at most this many cells' galaxies).
pub const MIN_PIECE_CELLS: usize = 8;

/// The elements of one piece of consecutive cells (id order) of a fixed-total run.
struct Piece {
    /// Index of the piece in the run (the key of its own stream).
    index: u64,
    /// The cells' elements, in id order.
    cells: Vec<CellElements>,
    /// Total measure of the piece's elements (plain sum in element order: the same sum
    /// [`split_piece`] cuts into intervals).
    measure: f64,
}

impl Piece {
    fn new(index: u64, cells: Vec<CellElements>) -> Self {
        let measure = cells
            .iter()
            .flat_map(|c| c.elems.iter())
            .fold(0.0, |s, e| s + e.measure);
        Piece {
            index,
            cells,
            measure,
        }
    }
}

/// A Bin(n, q) draw (q clamped to [0, 1]).
fn binomial(n: u64, q: f64, rng: &mut Pcg64) -> u64 {
    if n == 0 || q <= 0.0 {
        return 0;
    }
    if q >= 1.0 {
        return n;
    }
    match Binomial::new(n, q) {
        Ok(b) => b.sample(rng),
        Err(_) => 0,
    }
}

/// Counts per element of a piece holding `k` galaxies: a multinomial(k; m_e / M_piece),
/// drawn as `k` sorted uniforms on [0, M_piece) (normalised partial sums of k + 1 standard
/// exponentials: the uniform order statistics) merged with the elements' cumulative measures.
/// One stream per piece (the RNG seed and the piece index); O(k + elements).
fn split_piece(pc: &Piece, k: u64, seed: u64) -> Vec<Vec<u64>> {
    let mut counts: Vec<Vec<u64>> = pc.cells.iter().map(|c| vec![0; c.elems.len()]).collect();
    if k == 0 {
        return counts;
    }
    let mut rng = Pcg64::seed_from_u64(mix(&[seed, 0x7069_6563_6573, pc.index]));
    let mut s: Vec<f64> = Vec::with_capacity(k as usize);
    let mut acc = 0.0f64;
    for _ in 0..k {
        acc += rng.sample::<f64, _>(Exp1);
        s.push(acc);
    }
    acc += rng.sample::<f64, _>(Exp1);
    let scale = pc.measure / acc;
    // The last element of positive measure takes the points that rounding puts at or beyond
    // the piece's total.
    let mut last = None;
    let mut j = 0usize;
    let mut cum = 0.0f64;
    for (ci, c) in pc.cells.iter().enumerate() {
        for (ei, e) in c.elems.iter().enumerate() {
            if e.measure <= 0.0 {
                continue;
            }
            cum += e.measure;
            let mut n = 0u64;
            while j < s.len() && s[j] * scale < cum {
                n += 1;
                j += 1;
            }
            counts[ci][ei] = n;
            last = Some((ci, ei));
        }
    }
    if let Some((ci, ei)) = last {
        counts[ci][ei] += (s.len() - j) as u64;
    }
    counts
}

thread_local! {
    static GALAXY_SCRATCH: std::cell::RefCell<Vec<Galaxy>> = const { std::cell::RefCell::new(Vec::new()) };
    static ELEMENTS_SCRATCH: std::cell::RefCell<CellElements> = std::cell::RefCell::new(CellElements::default());
}

/// Runs `f` on a cell-elements buffer reused by the thread (as [`with_galaxy_scratch`]).
fn with_elements_scratch<R>(f: impl FnOnce(&mut CellElements) -> R) -> R {
    let mut ce = ELEMENTS_SCRATCH.with(|s| std::mem::take(&mut *s.borrow_mut()));
    let r = f(&mut ce);
    ELEMENTS_SCRATCH.with(|s| *s.borrow_mut() = ce);
    r
}

/// Runs `f` on an empty galaxy buffer reused by the thread (taken out of its slot while in use,
/// so a nested call simply gets a new one).
fn with_galaxy_scratch<R>(f: impl FnOnce(&mut Vec<Galaxy>) -> R) -> R {
    let mut g = GALAXY_SCRATCH.with(|s| std::mem::take(&mut *s.borrow_mut()));
    g.clear();
    let r = f(&mut g);
    g.clear();
    GALAXY_SCRATCH.with(|s| *s.borrow_mut() = g);
    r
}

/// All galaxies of the reported cells, collected (convenience for small runs and tests; large
/// runs stream with [`visit_galaxies`]).
///
/// # Errors
/// As [`visit_galaxies`].
pub fn sample_galaxies(t: &Tessellation, p: &SampleParams) -> Result<Vec<Galaxy>> {
    let mut all = Vec::new();
    visit_galaxies(
        t,
        &Selection::All,
        p,
        |_, _| true,
        |g| {
            let held = (all.len() + g.len()) as u64;
            if held > p.max_in_memory {
                return Err(p.too_many(held, "the collected sample"));
            }
            all.extend_from_slice(g);
            Ok(())
        },
    )?;
    Ok(all)
}

/// Signed distance of `x` from the plane through `a` with unit normal `n`.
pub fn plane_distance(x: &Vec3, a: &Vec3, n: &Vec3) -> f64 {
    dot(&sub(x, a), n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygon_sampling_stays_inside_and_is_uniform() {
        // Unit square split unevenly by its fan: quadrant counts must be equal.
        let sq = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let mut rng = Pcg64::seed_from_u64(3);
        let mut q = [0usize; 4];
        let n = 40_000;
        for _ in 0..n {
            let p = uniform_in_polygon(&sq, &mut rng);
            assert!(p[0] >= 0.0 && p[0] <= 1.0 && p[1] >= 0.0 && p[1] <= 1.0 && p[2] == 0.0);
            q[(p[0] > 0.5) as usize + 2 * (p[1] > 0.5) as usize] += 1;
        }
        let e = n as f64 / 4.0;
        let chi2: f64 = q.iter().map(|&o| (o as f64 - e).powi(2) / e).sum();
        assert!(chi2 < 16.3, "χ²(3) = {chi2}"); // p = 0.001
    }

    #[test]
    fn mix_depends_on_order() {
        assert_ne!(mix(&[1, 2]), mix(&[2, 1]));
        assert_ne!(mix(&[0]), mix(&[0, 0]));
    }
}
