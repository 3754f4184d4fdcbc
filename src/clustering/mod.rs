//! Two-point correlation functions of point catalogues: exact pair counts, estimators,
//! randoms, jackknife errors and power-law fits.
//!
//! * [`bins`] — separation bins (linear, log, Corrfunc bins files) and the bin convention.
//! * [`points`] — the catalogue type ([`Points`], SoA with weights and jackknife labels) and
//!   the [`Boundary`] (open or periodic box).
//! * [`kernel`] — the vectorised pair kernel and its exact arithmetic.
//! * [`paircount`] — DD/DR/RR on a grid of columns ([`count_pairs_auto`],
//!   [`count_pairs_cross`]) and the brute-force oracle.
//! * [`estimators`] — natural and Landy–Szalay ξ, analytic RR, jackknife covariance.
//! * [`fit`] — the power-law fit (r_G, γ) by generalised least squares.
//! * [`experiments`] — the SDSS DR7 ξ(s) and γ, r_G over mock realisations.
//! * [`randoms`] — random catalogues (box, survey footprint, shuffled) and jackknife regions.
//! * [`voronoi`] — ξ of galaxies on the exact Voronoi faces, edges and vertices (the paper's
//!   thick-face experiment over realisations; the vertex pair correlation).
//!
//! See `docs/clustering.md` for conventions, the Corrfunc comparison and the SDSS result.

pub mod analysis;
pub mod bins;
pub mod catalogue;
pub mod estimators;
pub mod experiments;
pub mod fit;
pub mod kernel;
pub mod paircount;
pub mod points;
pub mod randoms;
pub mod voronoi;

pub use analysis::{correlate, Analysis, XiResult};
pub use bins::Bins;
pub use estimators::{estimate_xi, Correlation, Estimator, XiInputs};
pub use fit::{fit_power_law, PowerLawFit};
pub use paircount::{
    count_pairs_auto, count_pairs_brute, count_pairs_cross, CountParams, PairCounts,
};
pub use points::{Boundary, Points};

pub use crate::config::{PAIRCOUNT_MAX_COLUMNS_PER_AXIS, PAIRCOUNT_REFINE};
