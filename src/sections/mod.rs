//! Sections of the tessellation by planes, wedges and spheres.
//!
//! * [`plane`]: exact plane ∩ cell polygons (V_p(2,3)), many planes in one pass, plane families
//!   (explicit, axis, the paper's random perpendicular triples).
//! * [`power2d`]: the independent check — a plane section is the 2D power diagram of the
//!   projected seeds with weights −(distance to the plane)².
//! * [`sphere`]: sphere ∩ cells (V_s(2,3)): circular-arc regions with exact topology (a
//!   symbolically shrunk sphere), solid angles as sums of face terms.
//! * [`wedge`], [`slice`](mod@slice): dihedral wedges (exact clipping of face polygons) and survey slices
//!   (RA range × Dec band × distance range; 2dFGRS and CfA2 presets).
//! * [`polygon`]: convex polygon clipping helpers.

mod canon_cache;
pub mod plane;
mod plane_reach;
pub mod polygon;
pub mod power2d;
pub mod slice;
pub mod sphere;
pub mod wedge;

pub use plane::{section_planes, visit_sections, Plane, SectionPolygon};
