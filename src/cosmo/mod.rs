//! Cosmology and photometry: magnitudes, fluxes, luminosity functions, N(z), the photometric
//! maximum, Malmquist completeness and counts in slices and bands.
//!
//! Formulas and conventions follow the paper's sections "Useful formulas", "Luminosity function
//! for galaxies", "Malmquist bias" and "Photometric maximum", with the corrections listed in
//! `docs/cosmo.md`:
//! * H0 = 100 h km s⁻¹ Mpc⁻¹; LF parameters are quoted as M* − 5 log10 h and Φ*, Ψ* in
//!   h³ Mpc⁻³ (then h cancels in z_crit, z_pos-max, N(z) and the completeness redshift).
//! * Flux in L_sun/Mpc²: f = 10^10/(4π) · 10^{0.4 (M_sun − m)}.
//! * N(z) uses the paper's Euclidean D = c z/H0; magnitude conversions can also use Mattig's
//!   Λ = 0 luminosity distance.
//!
//! ```
//! use vorocosm::cosmo::{lf::LuminosityFunction, nz, photometry::flux_from_apparent, Cosmology};
//! let lf = LuminosityFunction::schechter_2dfgrs();
//! let c = Cosmology::euclidean(0.623).unwrap();
//! let f = flux_from_apparent(15.46, lf.msun);
//! let z = nz::z_pos_max_analytic(&lf, f, &c).unwrap();
//! assert!(z > 0.02 && z < 0.04);
//! ```

pub mod counts;
pub mod lf;
pub mod malmquist;
pub mod nz;
pub mod photometry;
pub mod sample;

pub use lf::{LfShape, LuminosityFunction};
pub use photometry::{Cosmology, DistanceModel};
