//! Exact lattices: tessellations computed in an exact frame and reported in user coordinates.
//!
//! [`Tessellation::lattice`] builds the lattice a user asks for in exact lattice units
//! ([`ExactLattice`]: seeds at small integers), tessellates it there — so its exact degeneracies
//! (8 cospherical seeds of SC, the 4-valent vertices of FCC, walls through BCC vertices) are
//! exact and merged into the true polyhedra at every `K` and side — and maps what it hands out
//! back to user coordinates with the tessellation's [`Similarity`]:
//!
//! * cells ([`cell_to_user`]): seed, vertices and centroid mapped as points, areas scaled by
//!   `s²`, volumes by `s³`; normals, vertex keys and frames are unchanged (a similarity with a
//!   positive scale preserves directions and combinatorics). Twin faces stay bit-identical: both
//!   copies are the same frame numbers mapped by the same operations;
//! * summary numbers ([`numbers_to_user`]);
//! * [`Tessellation::seed`], [`Tessellation::domain`] and [`Tessellation::inner`];
//! * user primitives handed *in* (section planes, spheres, the inner box of an amplify guard)
//!   are mapped into the frame with one correct rounding per number
//!   ([`Similarity::plane_to_frame`] etc.), so the exact predicates decide in the frame.
//!
//! This is the one place the frame is applied; a tessellation of user-given seeds has the
//! identity frame and every map is a no-op.

use super::build::Tessellation;
use super::cell::Cell;
use super::domain::Domain;
use super::stats::CellNumbers;
use crate::error::Result;
use crate::geom::Similarity;
use crate::seeds::{ExactLattice, Lattice};

/// Maps a cell computed in frame coordinates to user coordinates (in place).
pub fn cell_to_user(frame: &Similarity, c: &mut Cell) {
    if frame.is_identity() {
        return;
    }
    c.seed = frame.point_to_user(&c.seed);
    c.centroid = frame.point_to_user(&c.centroid);
    for v in c.vertices.iter_mut() {
        *v = frame.point_to_user(v);
    }
    c.volume = frame.volume_to_user(c.volume);
    c.area = frame.area_to_user(c.area);
    for f in c.faces.iter_mut() {
        f.area = frame.area_to_user(f.area);
    }
}

/// Maps a cell's summary numbers from frame to user units.
pub fn numbers_to_user(frame: &Similarity, n: CellNumbers) -> CellNumbers {
    CellNumbers {
        volume: frame.volume_to_user(n.volume),
        area: frame.area_to_user(n.area),
        ..n
    }
}

impl Tessellation {
    /// The exact tessellation of a generated lattice of `kind` with `k` cells per side filling
    /// `domain` (walls or periodic): computed in exact lattice units and reported in the
    /// domain's coordinates. Every cell is the exact polyhedron — cube, truncated octahedron or
    /// rhombic dodecahedron (with walls: the exact truncated pieces) — at any `k` and side,
    /// which a tessellation of the rounded coordinates ([`crate::seeds::SeedSet::lattice`]) is
    /// not unless they are exact binary numbers.
    ///
    /// ```
    /// use vorocosm::prelude::*;
    /// let t = Tessellation::lattice(Lattice::Fcc, 6, Domain::periodic([0.0; 3], [1.0; 3])).unwrap();
    /// let c = t.cell(0).unwrap();
    /// assert_eq!((c.n_faces(), c.n_vertices()), (12, 14));
    /// assert!((c.volume - 1.0 / 864.0).abs() < 1e-16);
    /// assert_eq!(t.seed(0), [1.0 / 24.0; 3]);
    /// ```
    ///
    /// # Errors
    /// As [`ExactLattice::new`] and [`Tessellation::new`].
    pub fn lattice(kind: Lattice, k: usize, domain: Domain) -> Result<Tessellation> {
        domain.validate()?;
        let l = ExactLattice::new(kind, k, &domain.bounds)?;
        Tessellation::from_lattice(&l, domain)
    }

    /// The tessellation of a lattice (exact or perturbed, see [`ExactLattice::perturbed`]) in
    /// its frame, reported in the coordinates of `domain`, whose box must be the one the lattice
    /// was generated in.
    ///
    /// # Errors
    /// `domain`'s box is not the lattice's; errors of [`Tessellation::new`].
    pub fn from_lattice(l: &ExactLattice, domain: Domain) -> Result<Tessellation> {
        domain.validate()?;
        let frame_box = if l.frame.is_identity() {
            domain.bounds
        } else {
            let back = crate::geom::Aabb::new(
                l.frame.point_to_user(&l.bounds.lo),
                l.frame.point_to_user(&l.bounds.hi),
            );
            let tol = 1e-12 * domain.bounds.size().iter().fold(0.0f64, |m, x| m.max(*x));
            let same = (0..3).all(|a| {
                (back.lo[a] - domain.bounds.lo[a]).abs() <= tol
                    && (back.hi[a] - domain.bounds.hi[a]).abs() <= tol
            });
            if !same {
                return Err(crate::Error::param(
                    "lattice",
                    "the domain is not the box the lattice was generated in",
                ));
            }
            l.bounds
        };
        let fd = Domain {
            bounds: frame_box,
            periodic: domain.periodic,
            guard: domain.guard.map(|g| super::domain::Guard {
                inner: l.frame.box_to_frame(&g.inner),
                amplify: g.amplify,
            }),
        };
        let mut t = Tessellation::new(l.seeds.clone(), fd)?;
        t.set_frame(l.frame, domain);
        Ok(t)
    }
}
