//! Malmquist bias: the limiting absolute magnitude M_L(z) of a catalog with limiting apparent
//! magnitude m_L, the completeness ε(z) in percent for an absolute-magnitude range of the LF, and
//! the redshift where the catalog stops being complete (the paper's "Malmquist bias").
//!
//! M_L(z) = m_L − 5 log10(D_L(z)/Mpc) − 25 (eq. absolutel). The LF range [M_min, M_max] is quoted
//! as M − 5 log10 h, so the comparison is made in those units, where h cancels:
//! M_L − 5 log10 h = m_L − 5 log10(D_L h / Mpc) − 25. ε(z) = (M_L − M_min)/(M_max − M_min) × 100
//! (eq. range), clamped to [0, 100] (the paper's ratio exceeds 100 % while the whole range is
//! observable). The catalog is complete while M_L(z) ≥ M_max.

use super::photometry::{Cosmology, DistanceModel};
use crate::analytic::solve::find_root_try as find_root_brent;
use crate::error::{Error, Result};
use serde::Serialize;

/// Limiting absolute magnitude M_L(z) (physical, for the cosmology's h).
///
/// # Examples
/// ```
/// use vorocosm::cosmo::{malmquist::limiting_absolute_magnitude, Cosmology};
/// let c = Cosmology::euclidean(1.0).unwrap();
/// // D = 100 Mpc gives the distance modulus μ = 35.
/// let z = 100.0 / c.hubble_distance_mpc();
/// assert!((limiting_absolute_magnitude(19.61, z, &c) - (19.61 - 35.0)).abs() < 1e-12);
/// ```
pub fn limiting_absolute_magnitude(m_lim: f64, z: f64, cosmo: &Cosmology) -> f64 {
    cosmo.absolute_from_apparent(m_lim, z)
}

/// Completeness ε(z) in percent for an LF range [m_min, m_max] quoted as M − 5 log10 h.
///
/// # Errors
/// [`Error::InvalidParameter`] if m_min ≥ m_max or z ≤ 0.
pub fn completeness_percent(
    m_lim: f64,
    z: f64,
    m_min: f64,
    m_max: f64,
    cosmo: &Cosmology,
) -> Result<f64> {
    check_range(m_min, m_max)?;
    if !(z > 0.0 && z.is_finite()) {
        return Err(Error::param("z", format!("must be positive, got {z}")));
    }
    let ml_h = cosmo.h_scaled_from_absolute(limiting_absolute_magnitude(m_lim, z, cosmo));
    Ok((100.0 * (ml_h - m_min) / (m_max - m_min)).clamp(0.0, 100.0))
}

fn check_range(m_min: f64, m_max: f64) -> Result<()> {
    if !(m_min.is_finite() && m_max.is_finite() && m_min < m_max) {
        return Err(Error::param(
            "m-min",
            format!("must be smaller than m-max (got {m_min} ≥ {m_max})"),
        ));
    }
    Ok(())
}

/// The redshift where M_L(z) (as M − 5 log10 h) equals `m_abs_h`. For Euclidean distances this
/// is z = 10^{(m_L − M − 25)/5} · 100/c (h-free); for Mattig it is found by Brent's method.
///
/// # Errors
/// [`Error::Numerical`] if the root cannot be bracketed below z = 1e3.
pub fn redshift_of_limit(m_lim: f64, m_abs_h: f64, cosmo: &Cosmology) -> Result<f64> {
    let d_h = 10f64.powf((m_lim - m_abs_h - 25.0) / 5.0); // Mpc/h
    let z_e = d_h / (cosmo.hubble_distance_mpc() * cosmo.h);
    match cosmo.distance {
        DistanceModel::Euclidean => Ok(z_e),
        DistanceModel::Mattig { .. } => {
            // D_L ≥ c z/H0 for q0 ≤ 1 and D_L is increasing: bracket [z_e/100, z_e] widened as needed.
            let g = |z: f64| {
                Ok(
                    cosmo.h_scaled_from_absolute(limiting_absolute_magnitude(m_lim, z, cosmo))
                        - m_abs_h,
                )
            };
            let mut lo = z_e * 1e-3;
            let mut hi = z_e.max(1e-300);
            while g(hi)? > 0.0 {
                hi *= 2.0;
                if hi > 1e3 {
                    return Err(Error::Numerical(
                        "completeness limit beyond z = 1000".into(),
                    ));
                }
            }
            while g(lo)? < 0.0 {
                lo *= 0.5;
            }
            find_root_brent(g, lo, hi, 1e-15 * hi)
        }
    }
}

/// The redshift up to which the catalog is complete for the LF range (ε = 100 % for z ≤ z_complete):
/// where M_L(z) = m_max.
///
/// # Errors
/// As [`redshift_of_limit`].
///
/// # Examples
/// ```
/// use vorocosm::cosmo::{malmquist::z_complete, Cosmology};
/// // 2dFGRS, m_L = 19.61, M_max − 5 log10 h = −16: the paper's "complete for z ≤ 0.0442".
/// let z = z_complete(19.61, -16.0, &Cosmology::euclidean(1.0).unwrap()).unwrap();
/// assert!((z - 0.0442).abs() < 5e-5);
/// ```
pub fn z_complete(m_lim: f64, m_max: f64, cosmo: &Cosmology) -> Result<f64> {
    redshift_of_limit(m_lim, m_max, cosmo)
}

/// The completeness curve ε(z) and the completeness redshifts (what `vorocosm lf completeness`
/// prints).
#[derive(Debug, Clone, Serialize)]
pub struct CompletenessResult {
    /// Redshift grid.
    pub z: Vec<f64>,
    /// ε(z) in percent.
    pub epsilon: Vec<f64>,
    /// Last redshift with ε = 100 %.
    pub z_complete: f64,
    /// First redshift with ε = 0 % (M_L = m_min).
    pub z_empty: f64,
}

/// ε(z) on `points` redshifts in (0, z_max], with z_complete and z_empty.
///
/// # Errors
/// [`Error::InvalidParameter`] for a bad range, h, z_max or points.
pub fn completeness_curve(
    m_lim: f64,
    m_min: f64,
    m_max: f64,
    z_max: f64,
    points: usize,
    cosmo: &Cosmology,
) -> Result<CompletenessResult> {
    cosmo.validate()?;
    check_range(m_min, m_max)?;
    if !m_lim.is_finite() {
        return Err(Error::param("mag-limit", "must be finite"));
    }
    let z = super::nz::z_grid(z_max, points)?;
    let epsilon = z
        .iter()
        .map(|&zi| completeness_percent(m_lim, zi, m_min, m_max, cosmo))
        .collect::<Result<Vec<_>>>()?;
    Ok(CompletenessResult {
        z,
        epsilon,
        z_complete: z_complete(m_lim, m_max, cosmo)?,
        z_empty: redshift_of_limit(m_lim, m_min, cosmo)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn completeness_is_linear_in_magnitude_and_h_free() {
        for &h in &[0.623, 1.0] {
            let c = Cosmology::euclidean(h).unwrap();
            let zc = z_complete(19.61, -16.0, &c).unwrap();
            let z0 = redshift_of_limit(19.61, -22.0, &c).unwrap();
            assert!(
                (completeness_percent(19.61, zc * 0.999, -22.0, -16.0, &c).unwrap() - 100.0).abs()
                    < 1e-12
            );
            assert!(completeness_percent(19.61, zc * 1.01, -22.0, -16.0, &c).unwrap() < 100.0);
            assert!(completeness_percent(19.61, z0 * 1.001, -22.0, -16.0, &c).unwrap() == 0.0);
            // Half-way in magnitude: M_L = −19 ⇒ ε = 50 %.
            let zh = redshift_of_limit(19.61, -19.0, &c).unwrap();
            assert!(
                (completeness_percent(19.61, zh, -22.0, -16.0, &c).unwrap() - 50.0).abs() < 1e-9
            );
            // Distance modulus check: at z_complete, m_L − M_max − 25 = 5 log10(c z/(100)).
            assert!((5.0 * (zc * C_KM_S_OVER_100).log10() - (19.61 + 16.0 - 25.0)).abs() < 1e-12);
        }
    }
    const C_KM_S_OVER_100: f64 = 2_997.924_58;

    #[test]
    fn mattig_completeness_is_found_by_root() {
        let c = Cosmology::mattig(1.0, 0.5).unwrap();
        let z = z_complete(19.61, -16.0, &c).unwrap();
        let ml = c.h_scaled_from_absolute(limiting_absolute_magnitude(19.61, z, &c));
        assert!((ml + 16.0).abs() < 1e-10);
        // D_L > cz/H0 for q0 < 1 ⇒ the Mattig catalog stops being complete earlier.
        assert!(z < z_complete(19.61, -16.0, &Cosmology::euclidean(1.0).unwrap()).unwrap());
    }

    #[test]
    fn bad_ranges_are_rejected() {
        let c = Cosmology::euclidean(1.0).unwrap();
        assert!(completeness_percent(19.61, 0.01, -16.0, -22.0, &c).is_err());
        assert!(completeness_curve(19.61, -22.0, -16.0, 0.0, 10, &c).is_err());
    }
}
