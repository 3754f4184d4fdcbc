//! The joint distribution of galaxies in redshift and flux, N(z) between two fluxes, and the
//! photometric maximum (the paper's "Photometric maximum").
//!
//! With D = c z/H0 (Euclidean, as in the paper) and L = 4π D² f,
//!
//! dN/dΩ dz df = 4π (c/H0)⁵ z⁴ Φ(L)        (eqs. nfunctionz, nfunctionz_mia, nfunctionz_gammagene)
//!
//! in galaxies sr⁻¹ per unit z per (L_sun/Mpc²). x = L/L* = z²/z_crit² with
//! z_crit² = H0² L*/(4π f c²). N(z) = ∫_{f_min}^{f_max} dN/dΩ dz df df is computed by adaptive
//! quadrature over f ([`n_z`]); because df = dL/(4π D²) it also equals
//! (c/H0)³ z² ∫_{L(f_min)}^{L(f_max)} Φ dL, an incomplete-gamma closed form ([`n_z_closed_form`])
//! used as an independent check.
//!
//! The maximum of dN/dΩ dz df at fixed f is where d(x²φ(x))/dx = 0, i.e. k x^k = p + 2:
//! z_pos-max = z_crit √(α + 2) (Schechter), z_crit (c + a)^{a/2} (M–L),
//! z_crit ((1 + c k)/k)^{1/(2k)} (generalized gamma; the paper's re-expressed form
//! eq. zmax_gammagene has a spurious factor k, NOTES.md erratum 6). h cancels: z_crit depends on
//! H0² L* which is h-free when M* is quoted as M* − 5 log10 h.

use super::lf::{LfShape, LuminosityFunction};
use super::photometry::{flux_from_apparent, Cosmology, C_KM_S};
use crate::analytic::quad::integrate_rel_abs as integrate;
use crate::analytic::solve::find_root_try as find_root_brent;
use crate::error::{Error, Result};
use serde::Serialize;
use std::f64::consts::PI;

/// Relative accuracy of the flux quadrature of N(z) (dimensionless).
pub const NZ_REL_TOL: f64 = 1e-8;
/// Maximum number of Gauss–Kronrod panels of one flux quadrature (panels).
pub const NZ_MAX_PANELS: usize = 2000;
/// Absolute tolerance in z of the numeric photometric maximum (redshift).
pub const ZMAX_TOL: f64 = 1e-13;

/// z_crit for a flux f (L_sun/Mpc²): z_crit² = H0² L*/(4π f c²).
pub fn z_crit(lf: &LuminosityFunction, f: f64, cosmo: &Cosmology) -> f64 {
    let ls = lf.lstar(cosmo);
    (cosmo.h0() * cosmo.h0() * ls / (4.0 * PI * f * C_KM_S * C_KM_S)).sqrt()
}

/// dN/dΩ dz df at (z, f): 4π (c/H0)⁵ z⁴ Φ(L = 4π (c z/H0)² f).
pub fn dn_dz_df(lf: &LuminosityFunction, z: f64, f: f64, cosmo: &Cosmology) -> f64 {
    let dh = cosmo.hubble_distance_mpc();
    let d = dh * z;
    let l = 4.0 * PI * d * d * f;
    4.0 * PI * dh.powi(5) * z.powi(4) * lf.phi_l(l, cosmo)
}

/// ∂/∂z of [`dn_dz_df`]: 4π (c/H0)⁵ z³ Φ(L) · 2 (p + 2 − k x^k), from dL/dz = 2L/z.
pub fn d_dn_dz_df_dz(lf: &LuminosityFunction, z: f64, f: f64, cosmo: &Cosmology) -> f64 {
    let dh = cosmo.hubble_distance_mpc();
    let d = dh * z;
    let l = 4.0 * PI * d * d * f;
    let x = l / lf.lstar(cosmo);
    let phi = lf.phi_l(l, cosmo);
    4.0 * PI * dh.powi(5) * z.powi(3) * phi * (4.0 + 2.0 * lf.log_slope_x(x))
}

fn check_fluxes(f_min: f64, f_max: f64) -> Result<()> {
    if !(f_min.is_finite() && f_min > 0.0) {
        return Err(Error::param(
            "flux_min",
            format!("must be positive, got {f_min}"),
        ));
    }
    if !(f_max.is_finite() && f_max > f_min) {
        return Err(Error::param(
            "flux_max",
            format!("must exceed flux_min = {f_min}, got {f_max}"),
        ));
    }
    Ok(())
}

/// N(z) = ∫_{f_min}^{f_max} dN/dΩ dz df df (galaxies sr⁻¹ per unit z) by adaptive
/// Gauss–Kronrod quadrature over f to relative accuracy [`NZ_REL_TOL`].
///
/// # Errors
/// [`Error::InvalidParameter`] for bad fluxes or z < 0; [`Error::Numerical`] if the quadrature
/// fails.
///
/// # Examples
/// ```
/// use vorocosm::cosmo::{lf::LuminosityFunction, nz, Cosmology};
/// let lf = LuminosityFunction::schechter_2dfgrs();
/// let c = Cosmology::euclidean(1.0).unwrap();
/// let a = nz::n_z(&lf, 0.03, 5.9e4, 8.4e4, &c).unwrap();
/// let b = nz::n_z_closed_form(&lf, 0.03, 5.9e4, 8.4e4, &c).unwrap();
/// assert!(((a - b) / b).abs() < 1e-8);
/// ```
pub fn n_z(
    lf: &LuminosityFunction,
    z: f64,
    f_min: f64,
    f_max: f64,
    cosmo: &Cosmology,
) -> Result<f64> {
    check_fluxes(f_min, f_max)?;
    if !(z >= 0.0 && z.is_finite()) {
        return Err(Error::param("z", format!("must be ≥ 0, got {z}")));
    }
    if z == 0.0 {
        return Ok(0.0);
    }
    integrate(
        |f| dn_dz_df(lf, z, f, cosmo),
        f_min,
        f_max,
        NZ_REL_TOL,
        NZ_MAX_PANELS,
    )
}

/// dN/dz = ∫ ∂(dN/dΩ dz df)/∂z df by the same adaptive quadrature (tolerance relative to ∫|·|).
///
/// # Errors
/// As [`n_z`].
pub fn dn_z_dz(
    lf: &LuminosityFunction,
    z: f64,
    f_min: f64,
    f_max: f64,
    cosmo: &Cosmology,
) -> Result<f64> {
    check_fluxes(f_min, f_max)?;
    integrate(
        |f| d_dn_dz_df_dz(lf, z, f, cosmo),
        f_min,
        f_max,
        NZ_REL_TOL,
        NZ_MAX_PANELS,
    )
}

/// N(z) in closed form: (c/H0)³ z² ∫_{4πD²f_min}^{4πD²f_max} Φ dL (incomplete gamma functions).
///
/// # Errors
/// As [`n_z`].
pub fn n_z_closed_form(
    lf: &LuminosityFunction,
    z: f64,
    f_min: f64,
    f_max: f64,
    cosmo: &Cosmology,
) -> Result<f64> {
    check_fluxes(f_min, f_max)?;
    if z <= 0.0 {
        return Ok(0.0);
    }
    let dh = cosmo.hubble_distance_mpc();
    let d = dh * z;
    let a = 4.0 * PI * d * d;
    Ok(dh.powi(3) * z * z * lf.density_between_luminosities(a * f_min, a * f_max, cosmo)?)
}

/// The analytic position of the maximum of dN/dΩ dz df at flux f (the paper's three formulas,
/// with erratum 6 corrected).
///
/// # Errors
/// [`Error::InvalidParameter`] if f ≤ 0 or the LF has no maximum (Schechter α ≤ −2).
///
/// # Examples
/// ```
/// use vorocosm::cosmo::{lf::LuminosityFunction, nz, Cosmology};
/// let lf = LuminosityFunction::schechter_2dfgrs();
/// let c = Cosmology::euclidean(1.0).unwrap();
/// let z = nz::z_pos_max_analytic(&lf, 7.0e4, &c).unwrap();
/// assert!((z - nz::z_crit(&lf, 7.0e4, &c) * 0.81f64.sqrt()).abs() < 1e-15);
/// ```
pub fn z_pos_max_analytic(lf: &LuminosityFunction, f: f64, cosmo: &Cosmology) -> Result<f64> {
    if !(f.is_finite() && f > 0.0) {
        return Err(Error::param("flux", format!("must be positive, got {f}")));
    }
    let zc = z_crit(lf, f, cosmo);
    match lf.shape {
        LfShape::Schechter { alpha } => {
            if alpha <= -2.0 {
                return Err(Error::param(
                    "alpha",
                    format!("the photometric maximum needs alpha > -2, got {alpha}"),
                ));
            }
            Ok(zc * (alpha + 2.0).sqrt())
        }
        LfShape::MassLuminosity { a, c } => Ok(zc * (c + a).powf(a / 2.0)),
        LfShape::GeneralizedGamma { c, k } => {
            Ok((0.5 * ((1.0 + c * k).ln() - k.ln()) / k).exp() * zc)
        }
    }
}

/// The paper's re-expressed forms (eqs. zmax_sch, zmax_mia, zmax_gammagene) as printed, in
/// terms of M_sun, M*, H0, f and c — including the spurious factor k of eq. zmax_gammagene
/// (erratum 6). Kept for the comparison in the tests and docs.
pub fn z_pos_max_paper_printed(lf: &LuminosityFunction, f: f64, cosmo: &Cosmology) -> f64 {
    let ms = cosmo.absolute_from_h_scaled(lf.mstar);
    let common = (10f64.powf(0.4 * lf.msun - 0.4 * ms)).sqrt() * cosmo.h0()
        / (2.0 * PI.sqrt() * f.sqrt() * C_KM_S);
    match lf.shape {
        LfShape::Schechter { alpha } => (2.0 + alpha).sqrt() * common,
        LfShape::MassLuminosity { a, c } => (a + c).powf(0.5 * a) * common,
        LfShape::GeneralizedGamma { c, k } => {
            (0.5 * ((1.0 + c * k).ln() - k.ln()) / k).exp() * common * k
        }
    }
}

/// Locates the maximum of a smooth unimodal function sampled on `zs` (the grid argmax,
/// refined by Brent on its derivative in the neighbouring grid interval).
fn refine_max<G, D>(zs: &[f64], g: G, mut dg: D) -> Result<f64>
where
    G: Fn(f64) -> Result<f64>,
    D: FnMut(f64) -> Result<f64>,
{
    let mut best = 0;
    let mut best_v = f64::NEG_INFINITY;
    for (i, &z) in zs.iter().enumerate() {
        let v = g(z)?;
        if v > best_v {
            best_v = v;
            best = i;
        }
    }
    if best == 0 || best + 1 == zs.len() {
        return Err(Error::Numerical(format!(
            "the maximum of N(z) is at the edge of the grid [{}, {}]: widen --zmax",
            zs[0],
            zs[zs.len() - 1]
        )));
    }
    find_root_brent(&mut dg, zs[best - 1], zs[best + 1], ZMAX_TOL)
}

/// The numeric position of the maximum of dN/dΩ dz df at fixed flux f: the argmax on a grid of
/// `points` redshifts in (0, z_max], refined by Brent's method on ∂/∂z (no use of the analytic
/// formula).
///
/// # Errors
/// [`Error::Numerical`] if the maximum lies at the grid edge.
pub fn z_pos_max_numeric_at_flux(
    lf: &LuminosityFunction,
    f: f64,
    z_max: f64,
    points: usize,
    cosmo: &Cosmology,
) -> Result<f64> {
    let zs = z_grid(z_max, points)?;
    refine_max(
        &zs,
        |z| Ok(dn_dz_df(lf, z, f, cosmo)),
        |z| Ok(d_dn_dz_df_dz(lf, z, f, cosmo)),
    )
}

/// The numeric position of the maximum of N(z) between two fluxes: grid argmax of the
/// quadrature N(z), refined by Brent's method on the quadrature of ∂/∂z.
///
/// # Errors
/// As [`n_z`]; [`Error::Numerical`] if the maximum lies at the grid edge.
pub fn z_pos_max_numeric(
    lf: &LuminosityFunction,
    f_min: f64,
    f_max: f64,
    z_max: f64,
    points: usize,
    cosmo: &Cosmology,
) -> Result<f64> {
    let zs = z_grid(z_max, points)?;
    refine_max(
        &zs,
        |z| n_z(lf, z, f_min, f_max, cosmo),
        |z| dn_z_dz(lf, z, f_min, f_max, cosmo),
    )
}

/// `points` redshifts z_i = z_max · i/points, i = 1..=points.
///
/// # Errors
/// [`Error::InvalidParameter`] if z_max ≤ 0 or points < 3.
pub fn z_grid(z_max: f64, points: usize) -> Result<Vec<f64>> {
    if !(z_max.is_finite() && z_max > 0.0) {
        return Err(Error::param(
            "zmax",
            format!("must be positive, got {z_max}"),
        ));
    }
    if points < 3 {
        return Err(Error::param(
            "points",
            format!("need at least 3, got {points}"),
        ));
    }
    Ok((1..=points)
        .map(|i| z_max * i as f64 / points as f64)
        .collect())
}

/// Inputs of [`compute_nz`]: an LF, a band of apparent magnitudes and the z grid.
#[derive(Debug, Clone, Serialize)]
pub struct NzParams {
    /// The luminosity function.
    pub lf: LuminosityFunction,
    /// The cosmology (h; distances are Euclidean as in the paper's formula).
    pub cosmo: Cosmology,
    /// Brightest apparent magnitude of the band (mag).
    pub mag_min: f64,
    /// Faintest apparent magnitude of the band (mag).
    pub mag_max: f64,
    /// Largest redshift of the grid.
    pub z_max: f64,
    /// Number of grid points.
    pub points: usize,
}

/// Result of [`compute_nz`].
#[derive(Debug, Clone, Serialize)]
pub struct NzResult {
    /// Redshift grid.
    pub z: Vec<f64>,
    /// N(z) (galaxies sr⁻¹ per unit z) on the grid.
    pub n: Vec<f64>,
    /// Flux of `mag_max` (L_sun/Mpc²).
    pub flux_min: f64,
    /// Flux of `mag_min` (L_sun/Mpc²).
    pub flux_max: f64,
    /// The flux of the band's central magnitude (mag_min + mag_max)/2, at which the analytic
    /// z_pos-max is evaluated (L_sun/Mpc²).
    pub flux_mid: f64,
    /// Analytic z_pos-max at `flux_mid`.
    pub z_pos_max_analytic: f64,
    /// Analytic z_pos-max at `flux_max` (a lower bound of the numeric maximum of N(z)).
    pub z_pos_max_analytic_at_flux_max: f64,
    /// Analytic z_pos-max at `flux_min` (an upper bound of the numeric maximum of N(z)).
    pub z_pos_max_analytic_at_flux_min: f64,
    /// Numeric maximum of N(z) between the two fluxes.
    pub z_pos_max_numeric: f64,
    /// N at the numeric maximum.
    pub n_max: f64,
}

/// N(z) for a band of apparent magnitudes and its photometric maximum (what `vorocosm lf nz`
/// prints).
///
/// # Errors
/// [`Error::InvalidParameter`] if mag_min ≥ mag_max or a parameter is out of its domain;
/// [`Error::Numerical`] as in [`z_pos_max_numeric`].
pub fn compute_nz(p: &NzParams) -> Result<NzResult> {
    p.lf.validate()?;
    p.cosmo.validate()?;
    if !(p.mag_min.is_finite() && p.mag_max.is_finite()) || p.mag_min >= p.mag_max {
        return Err(Error::param(
            "mag-min",
            format!(
                "must be smaller than mag-max (got {} ≥ {})",
                p.mag_min, p.mag_max
            ),
        ));
    }
    let flux_min = flux_from_apparent(p.mag_max, p.lf.msun);
    let flux_max = flux_from_apparent(p.mag_min, p.lf.msun);
    let flux_mid = flux_from_apparent(0.5 * (p.mag_min + p.mag_max), p.lf.msun);
    let za_mid = z_pos_max_analytic(&p.lf, flux_mid, &p.cosmo)?;
    let za_fmax = z_pos_max_analytic(&p.lf, flux_max, &p.cosmo)?;
    let za_fmin = z_pos_max_analytic(&p.lf, flux_min, &p.cosmo)?;
    let zs = z_grid(p.z_max, p.points)?;
    let n = zs
        .iter()
        .map(|&z| n_z(&p.lf, z, flux_min, flux_max, &p.cosmo))
        .collect::<Result<Vec<_>>>()?;
    let zn = z_pos_max_numeric(&p.lf, flux_min, flux_max, p.z_max, p.points, &p.cosmo)?;
    Ok(NzResult {
        n_max: n_z(&p.lf, zn, flux_min, flux_max, &p.cosmo)?,
        z: zs,
        n,
        flux_min,
        flux_max,
        flux_mid,
        z_pos_max_analytic: za_mid,
        z_pos_max_analytic_at_flux_max: za_fmax,
        z_pos_max_analytic_at_flux_min: za_fmin,
        z_pos_max_numeric: zn,
    })
}
