//! Mock galaxy catalogs on the exact Voronoi structure, the observer's sky, survey geometries,
//! photometric selection and catalog tables (see `docs/catalogs.md`).
//!
//! * [`sample`] — galaxies uniform on the exact faces (by area), edges (by length) or at the
//!   vertices, each element once, thin or Gaussian-thick, density or fixed-total modes,
//!   thread-independent and streaming. This is the library entry point for other modules
//!   (e.g. correlation functions): [`sample::visit_galaxies`] / [`sample::sample_galaxies`].
//! * [`sky`] — Cartesian ↔ (ra, dec, distance) ↔ redshift (Euclidean or flat ΛCDM) and the
//!   ICRS → galactic rotation.
//! * [`survey`] — 2dFGRS, CfA2, RC3 (Zone of Avoidance, latitude weighting), SDSS DR7 footprint
//!   from the data, box.
//! * [`mags`] — luminosities from an LF and the flux band: the physical route and the paper's.
//! * [`catalog`] — the pipeline from a tessellation to catalog rows; [`output`] — CSV, ECSV and
//!   FITS tables written atomically; [`real`] — real catalogs in (FITS/ECSV/CSV, sky columns)
//!   and the survey-boundary flags of their Voronoi cells.

pub mod catalog;
pub mod mags;
pub mod output;
pub mod real;
pub mod sample;
pub mod sky;
pub mod survey;

pub use catalog::{collect_catalog, visit_catalog, CatalogParams, CatalogRow};
pub use sample::{sample_galaxies, visit_galaxies, Amount, Galaxy, SampleParams, Structure};
pub use sky::SkyCosmology;
pub use survey::{Survey, SurveyKind};
