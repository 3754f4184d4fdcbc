//! Statistics: histograms, the paper's χ², Kolmogorov–Smirnov, moments, parameter fits, and
//! the stereology report of a sample of section areas.

pub mod fit;
pub mod gof;
pub mod histogram;
pub mod moments;
pub mod stereology;

pub use fit::{fit_model, FitMethod, FitModel, FitOptions, FitResult};
pub use gof::{chi_square, ks_test, ChiSquare, KsTest};
pub use histogram::{ExpectedRule, Histogram};
pub use moments::sample_moments;
