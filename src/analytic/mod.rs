//! Analytic models of the paper: distributions (Kiang, generalized gamma, Ferenc–Neda,
//! exponential), their radius transforms, Meijer-G and the stereology curves.
//!
//! * [`special`] — Γ (real and complex), regularized incomplete gamma with log forms, inverses.
//! * [`quad`], [`solve`] — adaptive Gauss–Kronrod quadrature, Brent root finding/minimization.
//! * [`distribution`] — the [`Distribution1D`] trait (pdf, cdf, sf, ln_sf, moments, variates).
//! * [`gamma_family`] — Kiang, generalized gamma (3 and 4 parameters), Ferenc–Neda,
//!   exponential and their radius forms, all exact transforms of a gamma variate.
//! * [`meijer`] — Meijer G^{m,n}_{p,q} for real parameters (Mellin–Barnes; Slater).
//! * [`stereology`] — section radius/area curves (Meijer-G and quadrature routes).
//! * [`curves`] — the named curves of `vorocosm curve`.

pub mod curves;
pub mod distribution;
pub mod gamma_family;
pub mod meijer;
pub mod quad;
pub mod solve;
pub mod special;
pub mod stereology;

pub use distribution::{Distribution1D, Moments};
pub use gamma_family::{
    ExpRadius23, Exponential, FerencNeda, FerencNedaRadius, GenGamma, GenGamma4, Kiang,
    KiangRadius, KiangRadius23, PowerGamma,
};
pub use meijer::{meijer_g, MeijerG};
pub use stereology::{SectionArea, SectionRadius};
