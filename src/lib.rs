//! # vorocosm
//!
//! An exact computational-geometry engine for the Voronoi model of the large-scale structure of
//! the universe: exact 3D Voronoi cells of seeds by half-space clipping (topology decided by exact
//! predicates with a global symbolic perturbation), their sections by planes, survey wedges and
//! spheres, the analytic statistics the Voronoi model is compared with, luminosity functions and
//! mock catalogs.
//!
//! ```text
//! seeds ──► tessellation ──► cells (streamed, in parallel)
//!   ──► statistics / sections / meshes / catalogs / lattice method
//!   ──► analytic models, stats ──► reports and plots
//! ```
//!
//! ## Quick start
//! ```
//! use vorocosm::prelude::*;
//! let domain = Domain::cube(1.0);
//! let seeds = SeedSet::poisson(50, &domain.bounds, 7).unwrap();
//! let tess = Tessellation::new(seeds, domain).unwrap();
//! let cell = tess.cell(0).unwrap();
//! assert!(cell.volume > 0.0 && cell.n_faces() >= 4);
//! let total: f64 = tess.cells().map(|c| c.unwrap().volume).sum();
//! assert!((total - 1.0).abs() < 1e-12);
//! ```
//!
//! ## Numerical contract
//! * **Topology is exact** for any finite `f64` input inside the supported range (coordinate
//!   magnitudes 0 or within [1e-40, 1e50], so that the degree-5 predicate polynomials neither overflow nor underflow): every combinatorial decision is the exact sign of a
//!   polynomial in the input coordinates, and exact ties are broken by a symbolic perturbation
//!   keyed by global generator ids, so neighbouring cells agree.
//! * **Positions, areas and volumes are constructions** in `f64`, accurate to O(ε·scale).
//! * **Generated lattices are exact** at any `K` and side: `Tessellation::lattice` computes them
//!   in integer lattice units and maps every output to user coordinates
//!   ([`cells::frame`], [`geom::Similarity`]); seeds read from a file keep their own exact answer.
//!
#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![deny(rustdoc::broken_intra_doc_links)]

pub mod analytic;
pub mod catalogs;
pub mod cells;
pub mod clustering;
pub mod config;
pub mod cosmo;
pub mod error;
pub mod geom;
pub mod io;
pub mod lattice;
pub mod mesh;
pub mod plot;
pub mod reproduce;
pub mod sections;
pub mod seeds;
pub mod stats;

pub use error::{Error, Result};

/// The most used types, for `use vorocosm::prelude::*`.
pub mod prelude {
    pub use crate::cells::{Cell, Domain, Face, Order, Selection, Tessellation};
    pub use crate::error::{Error, Result};
    pub use crate::geom::Aabb;
    pub use crate::seeds::{Lattice, SeedSet};
}
