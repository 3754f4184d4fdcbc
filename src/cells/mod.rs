//! Voronoi cells: domains, half-space clipping with exact signs, the parallel streaming builder,
//! and tessellation-wide validation.
//!
//! * [`Domain`]: a box with walls, a periodic box; [`Domain::with_amplify`] for the paper's
//!   guard (the domain knows its inner and outer box; [`AmplifyOf`] says what the factor multiplies).
//! * [`Tessellation`]: validated seeds plus the neighbour grid; [`Tessellation::visit`] computes
//!   cells in parallel and streams them, in a deterministic order, to a sink.
//!   [`Tessellation::lattice`] computes a generated lattice in exact lattice units and reports
//!   it in user coordinates ([`frame`]).
//! * [`Cell`], [`Face`], [`VertexKey`]: a finished cell with ordered face loops and the
//!   combinatorial identity of its vertices.
//! * [`validate`]: the invariants a tessellation must satisfy.

mod build;
mod cell;
mod clip;
mod domain;
mod dual;
mod finish;
pub mod frame;
mod reach;
pub mod stats;
pub mod validate;

pub use build::{Order, Scratch, Selection, Tessellation, VertexFrame};
pub use cell::{Cell, Face, GenKey, VertexKey};
pub use domain::{wall_name, Amplify, AmplifyOf, Domain, Guard};
pub(crate) use dual::{CellForm, DualCell, DualKey};
