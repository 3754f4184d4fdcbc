//! Magnitudes, luminosities, fluxes and distances (the paper's "Useful formulas").
//!
//! Conventions:
//! * H0 = 100 h km s⁻¹ Mpc⁻¹; distances in Mpc (physical, i.e. for the given h).
//! * Absolute magnitudes here are *physical* (for the given h). Luminosity-function parameters
//!   and magnitude ranges are quoted as M − 5 log10 h (see [`crate::cosmo::lf`]); convert with
//!   [`Cosmology::absolute_from_h_scaled`].
//! * Luminosity in solar units of the band: L/L_sun = 10^{0.4 (M_sun − M)}.
//! * Flux in L_sun/Mpc²: f = L / (4π D²), which with m = M + 5 log10(D/Mpc) + 25 gives
//!   f = 10^10/(4π) · 10^{0.4 (M_sun − m)}, independent of the distance model. The paper's
//!   eq. (damaf) 7.957e8 · exp(0.921 (M_sun − m)) and eq. (dafam)
//!   m = M_sun − 1.0857 ln(0.1256e-8 f) are rounded forms of this (10^10/(4π) = 7.9577e8,
//!   0.4 ln 10 = 0.92103, 2.5/ln 10 = 1.08574, 4π/10^10 = 1.25664e-9); they are available as
//!   [`flux_from_apparent_paper`] and [`apparent_from_flux_paper`] for comparison.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Speed of light in km/s.
pub const C_KM_S: f64 = 299_792.458;

/// The paper's h (H0 = 62.3 km s⁻¹ Mpc⁻¹, Sandage et al. 2006), dimensionless. The paper also
/// uses h = 1; with magnitudes quoted as M − 5 log10 h the photometric maximum does not depend
/// on the choice.
pub const H_PAPER: f64 = 0.623;

/// Distance model used to convert a redshift into a luminosity distance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum DistanceModel {
    /// Euclidean Hubble law D = c z / H0 (the paper's choice up to z ≈ 0.1).
    Euclidean,
    /// Mattig's luminosity distance for Λ = 0 with deceleration parameter q0:
    /// D_L = (c z / H0) {1 + z (1 − q0) / (√(1 + 2 q0 z) + 1 + q0 z)}.
    Mattig {
        /// Deceleration parameter q0 (q0 ≥ 0; ½ is Einstein–de Sitter).
        q0: f64,
    },
}

/// The cosmology of the photometric formulas: h and the distance model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cosmology {
    /// Dimensionless Hubble parameter, H0 = 100 h km s⁻¹ Mpc⁻¹.
    pub h: f64,
    /// Redshift → luminosity distance.
    pub distance: DistanceModel,
}

impl Default for Cosmology {
    /// h = 1, Euclidean distances.
    fn default() -> Self {
        Cosmology {
            h: 1.0,
            distance: DistanceModel::Euclidean,
        }
    }
}

impl Cosmology {
    /// Euclidean cosmology with the given h.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if h is not a positive finite number.
    ///
    /// # Examples
    /// ```
    /// let c = vorocosm::cosmo::Cosmology::euclidean(0.623).unwrap();
    /// assert!((c.hubble_distance_mpc() - 299_792.458 / 62.3).abs() < 1e-9);
    /// ```
    pub fn euclidean(h: f64) -> Result<Self> {
        let c = Cosmology {
            h,
            distance: DistanceModel::Euclidean,
        };
        c.validate()?;
        Ok(c)
    }

    /// Mattig (Λ = 0) cosmology with the given h and q0.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if h ≤ 0 or q0 < 0 or either is not finite.
    pub fn mattig(h: f64, q0: f64) -> Result<Self> {
        let c = Cosmology {
            h,
            distance: DistanceModel::Mattig { q0 },
        };
        c.validate()?;
        Ok(c)
    }

    /// Checks h > 0 (finite) and, for Mattig, q0 ≥ 0 (finite).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the bad parameter.
    pub fn validate(&self) -> Result<()> {
        if !(self.h.is_finite() && self.h > 0.0) {
            return Err(Error::param(
                "h",
                format!("must be positive, got {}", self.h),
            ));
        }
        if let DistanceModel::Mattig { q0 } = self.distance {
            if !(q0.is_finite() && q0 >= 0.0) {
                return Err(Error::param("q0", format!("must be ≥ 0, got {q0}")));
            }
        }
        Ok(())
    }

    /// H0 in km s⁻¹ Mpc⁻¹.
    pub fn h0(&self) -> f64 {
        100.0 * self.h
    }

    /// The Hubble distance c/H0 in Mpc.
    pub fn hubble_distance_mpc(&self) -> f64 {
        C_KM_S / self.h0()
    }

    /// Luminosity distance in Mpc at redshift z (z ≥ 0).
    ///
    /// # Examples
    /// ```
    /// use vorocosm::cosmo::Cosmology;
    /// let e = Cosmology::euclidean(1.0).unwrap();
    /// assert!((e.luminosity_distance_mpc(0.1) - 299.792458).abs() < 1e-9);
    /// ```
    pub fn luminosity_distance_mpc(&self, z: f64) -> f64 {
        let d = self.hubble_distance_mpc() * z;
        match self.distance {
            DistanceModel::Euclidean => d,
            DistanceModel::Mattig { q0 } => {
                d * (1.0 + z * (1.0 - q0) / ((1.0 + 2.0 * q0 * z).sqrt() + 1.0 + q0 * z))
            }
        }
    }

    /// Physical absolute magnitude from a magnitude quoted as M − 5 log10 h:
    /// M = (M − 5 log10 h) + 5 log10 h.
    pub fn absolute_from_h_scaled(&self, m_h: f64) -> f64 {
        m_h + 5.0 * self.h.log10()
    }

    /// Magnitude quoted as M − 5 log10 h from a physical absolute magnitude.
    pub fn h_scaled_from_absolute(&self, m_abs: f64) -> f64 {
        m_abs - 5.0 * self.h.log10()
    }

    /// Distance modulus μ = 5 log10(D_L/Mpc) + 25 at redshift z (z > 0).
    pub fn distance_modulus(&self, z: f64) -> f64 {
        5.0 * self.luminosity_distance_mpc(z).log10() + 25.0
    }

    /// Apparent magnitude of a galaxy of absolute magnitude `m_abs` at redshift z (eq. absolute).
    ///
    /// # Examples
    /// ```
    /// use vorocosm::cosmo::Cosmology;
    /// let c = Cosmology::euclidean(1.0).unwrap();
    /// let m = c.apparent_from_absolute(-20.0, 0.05);
    /// assert!((c.absolute_from_apparent(m, 0.05) + 20.0).abs() < 1e-12);
    /// ```
    pub fn apparent_from_absolute(&self, m_abs: f64, z: f64) -> f64 {
        m_abs + self.distance_modulus(z)
    }

    /// Absolute magnitude of a galaxy of apparent magnitude `m_app` at redshift z:
    /// M = m − 5 log10(D_L/Mpc) − 25 (eq. absolute; the Euclidean case has D_L = c z/H0).
    pub fn absolute_from_apparent(&self, m_app: f64, z: f64) -> f64 {
        m_app - self.distance_modulus(z)
    }
}

/// Luminosity in L_sun from an absolute magnitude: L/L_sun = 10^{0.4 (M_sun − M)} (eq. mlrelation).
///
/// # Examples
/// ```
/// use vorocosm::cosmo::photometry::*;
/// assert!((luminosity_from_absolute(5.33, 5.33) - 1.0).abs() < 1e-15);
/// assert!((absolute_from_luminosity(1e10, 5.33) - (5.33 - 25.0)).abs() < 1e-12);
/// ```
pub fn luminosity_from_absolute(m_abs: f64, msun: f64) -> f64 {
    10f64.powf(0.4 * (msun - m_abs))
}

/// Absolute magnitude from a luminosity in L_sun: M = M_sun − 2.5 log10(L/L_sun).
pub fn absolute_from_luminosity(l: f64, msun: f64) -> f64 {
    msun - 2.5 * l.log10()
}

/// Flux in L_sun/Mpc² of a source of luminosity `l` (L_sun) at distance `d_mpc`: f = L/(4π D²).
pub fn flux_from_luminosity(l: f64, d_mpc: f64) -> f64 {
    l / (4.0 * std::f64::consts::PI * d_mpc * d_mpc)
}

/// Flux in L_sun/Mpc² from an apparent magnitude: f = 10^10/(4π) · 10^{0.4 (M_sun − m)}.
///
/// # Examples
/// ```
/// use vorocosm::cosmo::photometry::*;
/// let f = flux_from_apparent(15.65, 5.33);
/// assert!((apparent_from_flux(f, 5.33) - 15.65).abs() < 1e-12);
/// ```
pub fn flux_from_apparent(m_app: f64, msun: f64) -> f64 {
    1e10 / (4.0 * std::f64::consts::PI) * 10f64.powf(0.4 * (msun - m_app))
}

/// Apparent magnitude from a flux in L_sun/Mpc²: m = M_sun − 2.5 log10(4π f / 10^10).
pub fn apparent_from_flux(f: f64, msun: f64) -> f64 {
    msun - 2.5 * (4.0 * std::f64::consts::PI * f / 1e10).log10()
}

/// The paper's rounded eq. (damaf): f = 7.957e8 · exp(0.921 M_sun − 0.921 m).
pub fn flux_from_apparent_paper(m_app: f64, msun: f64) -> f64 {
    7.957e8 * (0.921 * msun - 0.921 * m_app).exp()
}

/// The paper's rounded eq. (dafam): m = M_sun − 1.0857 ln(0.1256e-8 f).
pub fn apparent_from_flux_paper(f: f64, msun: f64) -> f64 {
    msun - 1.0857 * (0.1256e-8 * f).ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flux_of_a_galaxy_equals_l_over_4_pi_d2() {
        // Independent route: L from M, D from z, f = L/(4πD²), versus f from the apparent m.
        for &h in &[0.623, 1.0] {
            let c = Cosmology::euclidean(h).unwrap();
            for &(m_abs, z) in &[(-20.0, 0.03), (-17.5, 0.1), (-22.3, 0.001)] {
                let l = luminosity_from_absolute(m_abs, 5.33);
                let d = c.luminosity_distance_mpc(z);
                let f1 = flux_from_luminosity(l, d);
                let f2 = flux_from_apparent(c.apparent_from_absolute(m_abs, z), 5.33);
                assert!(((f1 - f2) / f1).abs() < 1e-13, "{f1} {f2}");
            }
        }
    }

    #[test]
    fn mattig_reduces_to_closed_forms() {
        // q0 = 1/2 (Einstein–de Sitter): D_L = 2 c/H0 (1 + z − √(1+z)).
        let c = Cosmology::mattig(0.7, 0.5).unwrap();
        let dh = c.hubble_distance_mpc();
        for &z in &[0.01f64, 0.1, 0.5, 2.0] {
            let exact = 2.0 * dh * (1.0 + z - (1.0 + z).sqrt());
            assert!(((c.luminosity_distance_mpc(z) - exact) / exact).abs() < 1e-12);
        }
        // General q0 > 0: D_L = c/(H0 q0²) [q0 z + (q0 − 1)(√(1 + 2 q0 z) − 1)].
        for &q0 in &[0.1f64, 0.3, 1.0] {
            let c = Cosmology::mattig(1.0, q0).unwrap();
            let dh = c.hubble_distance_mpc();
            for &z in &[0.05f64, 0.3, 1.0] {
                let exact =
                    dh / (q0 * q0) * (q0 * z + (q0 - 1.0) * ((1.0 + 2.0 * q0 * z).sqrt() - 1.0));
                assert!(((c.luminosity_distance_mpc(z) - exact) / exact).abs() < 1e-12);
            }
        }
        // q0 = 0 (empty universe): D_L = c z/H0 (1 + z/2).
        let c = Cosmology::mattig(1.0, 0.0).unwrap();
        let z = 0.2;
        let exact = c.hubble_distance_mpc() * z * (1.0 + z / 2.0);
        assert!(((c.luminosity_distance_mpc(z) - exact) / exact).abs() < 1e-15);
    }

    #[test]
    fn paper_constants_are_rounded_forms() {
        assert!((1e10 / (4.0 * std::f64::consts::PI) / 7.957e8 - 1.0).abs() < 1e-4);
        assert!((0.4 * 10f64.ln() - 0.921).abs() < 1e-4);
        assert!((2.5 / 10f64.ln() - 1.0857).abs() < 1e-4);
        assert!((4.0 * std::f64::consts::PI / 1e10 / 0.1256e-8 - 1.0).abs() < 1e-3);
        // The rounded forms agree with the exact ones to 0.04 % in flux over 10 < m < 20.
        for &m in &[10.0, 15.27, 20.0] {
            let r = flux_from_apparent_paper(m, 5.33) / flux_from_apparent(m, 5.33);
            assert!((r - 1.0).abs() < 5e-4, "{r}");
        }
    }

    #[test]
    fn bad_h_is_rejected() {
        assert!(Cosmology::euclidean(0.0).is_err());
        assert!(Cosmology::euclidean(-1.0).is_err());
        assert!(Cosmology::euclidean(f64::NAN).is_err());
        assert!(Cosmology::mattig(1.0, -0.1).is_err());
    }
}
