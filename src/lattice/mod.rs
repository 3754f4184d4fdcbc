//! The paper's pixel-lattice method (section "The adopted algorithm"), and its error measured
//! against the exact engine on the same seeds and the same cuts.
//!
//! The paper works on a lattice of `pixels³` points over the box ([`LatticeSpec`]; spacing
//! `δ = side/(pixels − 1)`), with its seeds in a volume `pixels³ × amplify`
//! ([`crate::cells::Domain::with_amplify`]). Each lattice point is labelled with its nearest
//! seed ([`Labeller`]: exact, ties to the smallest id); a *face pixel* is a point with a
//! differently labelled neighbour ([`Neighbourhood`]: 6 or 26). On top of that:
//!
//! * 2D cuts on their own lattices ([`cut`]): planes, whose section areas are pixel counts;
//!   spheres (V_s(2,3), solid angles by pixel counting); the paper's slices of opening angle α;
//! * galaxies extracted from face pixels and their displacement from the exact faces
//!   ([`faces`]);
//! * the thick-face probability grid `P(i,j,k)` the paper's way and exactly ([`thick`]);
//! * the comparison with the exact engine ([`compare`]).
//!
//! Everything streams: a 3D scan holds a few layers ([`volume`]), a cut only its own pixels;
//! only the thick-face grid needs the whole lattice (4 bytes per point). [`memory`] states the
//! budgets and refuses before allocating.
//!
//! ```
//! use vorocosm::prelude::*;
//! use vorocosm::lattice::{compare::compare_planes, Labeller, LatticeSpec, PixelGrid};
//! use vorocosm::sections::plane::Plane;
//! let d = Domain::cube(1.0);
//! let t = Tessellation::new(SeedSet::poisson(200, &d.bounds, 1).unwrap(), d).unwrap();
//! let l = Labeller::from_tessellation(&t).unwrap();
//! let spec = LatticeSpec::new(d.bounds, 101, PixelGrid::Nodes).unwrap();
//! let c = compare_planes(&t, &l, &spec, &[Plane::axis(2, 0.5).unwrap()]).unwrap();
//! // The typical cell is off by a few per cent at 101 pixels (slivers by more).
//! assert!(c.errors.mean_abs_over_mean < 0.05);
//! ```

pub mod compare;
pub mod cut;
pub mod exact;
pub mod faces;
pub mod grid;
pub mod label;
pub mod memory;
pub mod thick;
pub mod volume;

pub use grid::{LatticeSpec, PixelGrid};
pub use label::{Labeller, NO_LABEL};
pub use volume::{IndexBox, Neighbourhood, VolumeScan};
