//! Luminosity functions (the paper's "Luminosity function for galaxies"): Schechter,
//! mass–luminosity (M–L) and the four-parameter generalized gamma, in L and in M.
//!
//! # Conventions
//! * `mstar` is M* − 5 log10 h and `norm` (Φ* or Ψ*) is in h³ Mpc⁻³, as in the paper's tables.
//!   With H0 = 100 h the physical values are M* = mstar + 5 log10 h, Φ* = norm · h³, and
//!   L* = 10^{0.4 (M_sun − M*)} L_sun. Functions taking a [`Cosmology`] return physical values
//!   (per Mpc³, per L_sun); functions of x = L/L* are h-free.
//! * All three shapes share one form, Φ(L) = (norm/L*) · A x^p exp(−x^k) with x = L/L*:
//!   Schechter A = 1, p = α, k = 1; M–L A = 1/(a Γ(c)), p = (c − a)/a, k = 1/a; generalized
//!   gamma A = k/Γ(c), p = c k − 1. Hence the M–L LF *is* the generalized gamma with k = 1/a.
//! * In magnitudes, Φ(M) = 0.4 ln 10 · L Φ(L) (Jacobian of L = L* 10^{0.4 (M* − M)}).
//! * ∫ Φ dL over [L1, L2] = norm · (A/k) [Γ(s, x1^k) − Γ(s, x2^k)] with s = (p + 1)/k
//!   (Schechter s = α + 1, M–L and generalized gamma s = c). For the M–L and generalized-gamma
//!   LFs ∫₀^∞ Ψ dL = Ψ*; for Schechter ∫₀^∞ Φ dL = Φ* Γ(α + 1), finite only for α > −1 — with
//!   α < −1 normalise over the magnitude range in use ([`LuminosityFunction::density_between_magnitudes`]).

use super::photometry::{luminosity_from_absolute, Cosmology};
use crate::analytic::special::{gamma, ln_gamma, ln_gamma_q};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// 0.4 ln 10, the Jacobian factor between magnitudes and ln L.
pub const LN10_04: f64 = 0.921_034_037_197_618_3;

/// The shape of a luminosity function and its shape parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum LfShape {
    /// Schechter (1976): Φ(L) = (Φ*/L*) x^α e^{−x}.
    Schechter {
        /// Faint-end slope α (the photometric maximum needs α > −2).
        alpha: f64,
    },
    /// Mass–luminosity LF (Zaninetti 2008): Ψ(L) = Ψ*/(a Γ(c) L*) x^{(c−a)/a} e^{−x^{1/a}}.
    MassLuminosity {
        /// 1/a is the exponent of the mass–luminosity relation (a > 0).
        a: f64,
        /// Shape c = 2d (c > 0).
        c: f64,
    },
    /// Four-parameter generalized gamma: Ψ(L) = Ψ* k x^{ck−1} e^{−x^k} / (L* Γ(c)).
    GeneralizedGamma {
        /// Shape c (c > 0).
        c: f64,
        /// Shape k (k > 0).
        k: f64,
    },
}

/// A luminosity function with its normalisation, characteristic magnitude and the band's M_sun.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LuminosityFunction {
    /// Shape and shape parameters.
    pub shape: LfShape,
    /// M* − 5 log10 h (mag).
    pub mstar: f64,
    /// Φ* or Ψ* in h³ Mpc⁻³.
    pub norm: f64,
    /// Absolute magnitude of the sun in the band (mag).
    pub msun: f64,
}

/// M_sun in the bJ band adopted by the paper (mag).
pub const MSUN_BJ_PAPER: f64 = 5.33;

impl LuminosityFunction {
    /// Builds and validates a luminosity function.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if a parameter is not finite, norm ≤ 0, a ≤ 0, c ≤ 0 or k ≤ 0.
    /// (Schechter α may be any finite value; functions that need α > −1 or α > −2 say so.)
    ///
    /// # Examples
    /// ```
    /// use vorocosm::cosmo::lf::*;
    /// let lf = LuminosityFunction::new(LfShape::Schechter { alpha: -1.19 }, -19.79, 1.59e-2, 5.33).unwrap();
    /// assert!(LuminosityFunction::new(LfShape::MassLuminosity { a: -1.0, c: 0.1 }, -19.0, 0.4, 5.33).is_err());
    /// # let _ = lf;
    /// ```
    pub fn new(shape: LfShape, mstar: f64, norm: f64, msun: f64) -> Result<Self> {
        let lf = LuminosityFunction {
            shape,
            mstar,
            norm,
            msun,
        };
        lf.validate()?;
        Ok(lf)
    }

    /// The paper's 2dFGRS Schechter LF (Table "parameters", Madgwick et al. 2002):
    /// M* − 5 log10 h = −19.79, α = −1.19, Φ* = 1.59e-2 h³ Mpc⁻³, M_sun = 5.33.
    pub fn schechter_2dfgrs() -> Self {
        LuminosityFunction {
            shape: LfShape::Schechter { alpha: -1.19 },
            mstar: -19.79,
            norm: 1.59e-2,
            msun: MSUN_BJ_PAPER,
        }
    }

    /// The paper's 2dFGRS mass–luminosity LF (Table "para_physical"): c = 0.1,
    /// M* − 5 log10 h = −19, Ψ* = 0.4 h³ Mpc⁻³, a = 1.3, M_sun = 5.33.
    pub fn mass_luminosity_2dfgrs() -> Self {
        LuminosityFunction {
            shape: LfShape::MassLuminosity { a: 1.3, c: 0.1 },
            mstar: -19.0,
            norm: 0.4,
            msun: MSUN_BJ_PAPER,
        }
    }

    /// Generalized gamma LF equivalent to the paper's M–L 2dFGRS LF: k = 1/a = 1/1.3, c = 0.1,
    /// M* − 5 log10 h = −19, Ψ* = 0.4 h³ Mpc⁻³. The paper prints no generalized-gamma 2dFGRS
    /// parameters (its figure refers to the M–L table), so this is the documented default.
    pub fn generalized_gamma_2dfgrs() -> Self {
        LuminosityFunction {
            shape: LfShape::GeneralizedGamma {
                c: 0.1,
                k: 1.0 / 1.3,
            },
            mstar: -19.0,
            norm: 0.4,
            msun: MSUN_BJ_PAPER,
        }
    }

    /// Checks the parameter domain.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the offending parameter.
    pub fn validate(&self) -> Result<()> {
        let finite = |name: &str, v: f64| -> Result<()> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(Error::param(name, format!("must be finite, got {v}")))
            }
        };
        let positive = |name: &str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::param(name, format!("must be positive, got {v}")))
            }
        };
        finite("mstar", self.mstar)?;
        finite("msun", self.msun)?;
        match self.shape {
            LfShape::Schechter { alpha } => {
                finite("alpha", alpha)?;
                positive("phistar", self.norm)?;
            }
            LfShape::MassLuminosity { a, c } => {
                positive("a", a)?;
                positive("c", c)?;
                positive("psistar", self.norm)?;
            }
            LfShape::GeneralizedGamma { c, k } => {
                positive("c", c)?;
                positive("k", k)?;
                positive("psistar", self.norm)?;
            }
        }
        Ok(())
    }

    /// The unified form (A, p, k) of Φ(L) = (norm/L*) A x^p e^{−x^k}.
    pub fn unified(&self) -> (f64, f64, f64) {
        match self.shape {
            LfShape::Schechter { alpha } => (1.0, alpha, 1.0),
            LfShape::MassLuminosity { a, c } => (1.0 / (a * gamma(c)), (c - a) / a, 1.0 / a),
            LfShape::GeneralizedGamma { c, k } => (k / gamma(c), c * k - 1.0, k),
        }
    }

    /// L* in L_sun for the cosmology's h: 10^{0.4 (M_sun − M* − 5 log10 h)}.
    pub fn lstar(&self, cosmo: &Cosmology) -> f64 {
        luminosity_from_absolute(cosmo.absolute_from_h_scaled(self.mstar), self.msun)
    }

    /// Physical normalisation norm · h³ (Mpc⁻³).
    pub fn norm_physical(&self, cosmo: &Cosmology) -> f64 {
        self.norm * cosmo.h.powi(3)
    }

    /// Dimensionless shape φ(x) = A x^p e^{−x^k}, so that Φ(L) dL = norm φ(x) dx.
    pub fn shape_x(&self, x: f64) -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        let (a, p, k) = self.unified();
        a * (p * x.ln() - x.powf(k)).exp()
    }

    /// x φ'(x) / φ(x) = p − k x^k, the logarithmic slope of the shape.
    pub fn log_slope_x(&self, x: f64) -> f64 {
        let (_, p, k) = self.unified();
        p - k * x.powf(k)
    }

    /// Φ(L) in Mpc⁻³ L_sun⁻¹ (physical, for the cosmology's h), L in L_sun.
    ///
    /// # Examples
    /// ```
    /// use vorocosm::cosmo::{lf::LuminosityFunction, Cosmology};
    /// let lf = LuminosityFunction::schechter_2dfgrs();
    /// let c = Cosmology::euclidean(1.0).unwrap();
    /// let ls = lf.lstar(&c);
    /// // Φ(L*) = Φ*/L* · e^{-1}.
    /// assert!((lf.phi_l(ls, &c) * ls / (1.59e-2 * (-1f64).exp()) - 1.0).abs() < 1e-12);
    /// ```
    pub fn phi_l(&self, l: f64, cosmo: &Cosmology) -> f64 {
        let ls = self.lstar(cosmo);
        self.norm_physical(cosmo) / ls * self.shape_x(l / ls)
    }

    /// Φ(M) in Mpc⁻³ mag⁻¹ as printed by the paper (eqs. equation_schechter_M, equation_mia,
    /// pdf4magni), M physical. Equals 0.4 ln 10 · L Φ(L).
    pub fn phi_m(&self, m_abs: f64, cosmo: &Cosmology) -> f64 {
        let ms = cosmo.absolute_from_h_scaled(self.mstar);
        let n = self.norm_physical(cosmo);
        let t = 10f64.powf(0.4 * (ms - m_abs)); // x = L/L*
        match self.shape {
            LfShape::Schechter { alpha } => {
                LN10_04 * n * 10f64.powf(0.4 * (alpha + 1.0) * (ms - m_abs)) * (-t).exp()
            }
            LfShape::MassLuminosity { a, c } => {
                LN10_04 / (a * gamma(c))
                    * n
                    * 10f64.powf(0.4 * (c / a) * (ms - m_abs))
                    * (-(10f64.powf(0.4 * (ms - m_abs) / a))).exp()
            }
            LfShape::GeneralizedGamma { c, k } => {
                n * LN10_04
                    * k
                    * 10f64.powf(-0.4 * c * k * (m_abs - ms))
                    * (-(10f64.powf(-0.4 * (m_abs - ms) * k))).exp()
                    / gamma(c)
            }
        }
    }

    /// The Φ(M) of [`Self::phi_m`] with M quoted as M − 5 log10 h, in h³ Mpc⁻³ mag⁻¹.
    pub fn phi_m_h(&self, m_h: f64) -> f64 {
        let c = Cosmology::default();
        self.phi_m(m_h, &c)
    }

    /// ∫_{x1}^{x2} φ(x) dx in closed form: (A/k)[Γ(s, x1^k) − Γ(s, x2^k)], s = (p+1)/k.
    /// `x2 = f64::INFINITY` is allowed. Works for s ≤ 0 (Schechter α ≤ −1) when x1 > 0.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if x1 < 0, x1 > x2, or x1 = 0 with s ≤ 0 (divergent).
    pub fn shape_integral(&self, x1: f64, x2: f64) -> Result<f64> {
        if !(x1 >= 0.0 && x2 >= x1) {
            return Err(Error::param(
                "x range",
                format!("need 0 ≤ x1 ≤ x2, got [{x1}, {x2}]"),
            ));
        }
        let (a, p, k) = self.unified();
        let s = (p + 1.0) / k;
        if x1 == 0.0 && s <= 0.0 {
            return Err(Error::param(
                "alpha",
                format!("the LF diverges at L → 0 (s = {s}); normalise over a magnitude range"),
            ));
        }
        let u1 = x1.powf(k);
        let u2 = x2.powf(k);
        Ok(a / k * upper_gamma_diff(s, u1, u2))
    }

    /// Number density (Mpc⁻³, physical) of galaxies with L1 ≤ L ≤ L2 (L in L_sun).
    ///
    /// # Errors
    /// As [`Self::shape_integral`].
    pub fn density_between_luminosities(&self, l1: f64, l2: f64, cosmo: &Cosmology) -> Result<f64> {
        let ls = self.lstar(cosmo);
        Ok(self.norm_physical(cosmo) * self.shape_integral(l1 / ls, l2 / ls)?)
    }

    /// Number density (h³ Mpc⁻³) of galaxies with magnitudes (M − 5 log10 h) in [m1, m2]; this
    /// is the normalisation to use for a Schechter LF with α < −1 (NOTES.md).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if m1 ≥ m2.
    ///
    /// # Examples
    /// ```
    /// use vorocosm::cosmo::lf::LuminosityFunction;
    /// let lf = LuminosityFunction::schechter_2dfgrs();
    /// let n = lf.density_between_magnitudes(-23.0, -16.0).unwrap();
    /// assert!(n > 0.0);
    /// ```
    pub fn density_between_magnitudes(&self, m1: f64, m2: f64) -> Result<f64> {
        if m1.is_nan() || m2.is_nan() || m1 >= m2 {
            return Err(Error::param(
                "magnitude range",
                format!("need m1 < m2, got [{m1}, {m2}]"),
            ));
        }
        // Brighter magnitude ↔ larger x.
        let x_lo = 10f64.powf(0.4 * (self.mstar - m2));
        let x_hi = 10f64.powf(0.4 * (self.mstar - m1));
        Ok(self.norm * self.shape_integral(x_lo, x_hi)?)
    }

    /// Total density ∫₀^∞ Φ dL in h³ Mpc⁻³: Ψ* for M–L and generalized gamma, Φ* Γ(α+1) for
    /// Schechter.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for Schechter with α ≤ −1 (not normalisable).
    pub fn total_density(&self) -> Result<f64> {
        Ok(self.norm * self.shape_integral(0.0, f64::INFINITY)?)
    }

    /// Mean luminosity over 0 < L < ∞ in units of L*: Γ((p+2)/k)/Γ((p+1)/k), i.e.
    /// Γ(c + 1/k)/Γ(c) for the generalized gamma (eq. lmedio4), Γ(c + a)/Γ(c) for M–L, α + 1 for
    /// Schechter.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for Schechter with α ≤ −1.
    pub fn mean_luminosity_over_lstar(&self) -> Result<f64> {
        let (_, p, k) = self.unified();
        let s = (p + 1.0) / k;
        if s <= 0.0 {
            return Err(Error::param(
                "alpha",
                "the mean needs α > −1 (normalisable LF)",
            ));
        }
        Ok((ln_gamma(s + 1.0 / k) - ln_gamma(s)).exp())
    }

    /// Mode of Φ(L) in units of L*: (p/k)^{1/k}, i.e. ((ck − 1)/k)^{1/k} for the generalized
    /// gamma (eq. mode4). `None` when Φ(L) decreases monotonically (p ≤ 0: Schechter α ≤ 0,
    /// generalized gamma ck ≤ 1).
    pub fn mode_luminosity_over_lstar(&self) -> Option<f64> {
        let (_, p, k) = self.unified();
        (p > 0.0).then(|| (p / k).powf(1.0 / k))
    }

    /// Mode of Φ(M) as M − 5 log10 h: the maximum of x^{p+1} e^{−x^k} at x = ((p+1)/k)^{1/k},
    /// i.e. M* − 2.5 log10(c)/k for the generalized gamma and M* − 2.5 log10(α+1) for Schechter.
    /// `None` when Φ(M) has no interior maximum (p + 1 ≤ 0).
    ///
    /// The paper's eq. (mode4magni), M* − 1.0857 ln((ck − 1)/k)/k, is the magnitude of the mode
    /// in L ([`Self::mode_luminosity_over_lstar`]), not the mode of Φ(M); see
    /// [`Self::magnitude_of_luminosity_mode`].
    pub fn mode_magnitude(&self) -> Option<f64> {
        let (_, p, k) = self.unified();
        (p + 1.0 > 0.0).then(|| self.mstar - 2.5 * ((p + 1.0) / k).powf(1.0 / k).log10())
    }

    /// The paper's eq. (mode4magni): the magnitude (M − 5 log10 h) of the mode of Φ(L).
    pub fn magnitude_of_luminosity_mode(&self) -> Option<f64> {
        self.mode_luminosity_over_lstar()
            .map(|x| self.mstar - 2.5 * x.log10())
    }

    /// Cumulative distribution of magnitudes (M − 5 log10 h) for galaxies restricted to
    /// [m1, m2]: the fraction with magnitude ≤ m (brighter than m), in closed form. This is the
    /// normalisation "over the magnitude range in use" that a Schechter LF with α < −1 needs,
    /// and what a mock catalog samples from ([`Self::quantile_magnitude`]).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if m1 ≥ m2.
    ///
    /// # Examples
    /// ```
    /// use vorocosm::cosmo::lf::LuminosityFunction;
    /// let lf = LuminosityFunction::schechter_2dfgrs();
    /// assert_eq!(lf.cdf_magnitude(-23.0, -23.0, -16.0).unwrap(), 0.0);
    /// assert!((lf.cdf_magnitude(-16.0, -23.0, -16.0).unwrap() - 1.0).abs() < 1e-15);
    /// ```
    pub fn cdf_magnitude(&self, m: f64, m1: f64, m2: f64) -> Result<f64> {
        let total = self.density_between_magnitudes(m1, m2)?;
        if m <= m1 {
            return Ok(0.0);
        }
        if m >= m2 {
            return Ok(1.0);
        }
        Ok((self.density_between_magnitudes(m1, m)? / total).clamp(0.0, 1.0))
    }

    /// The magnitude (M − 5 log10 h) whose [`Self::cdf_magnitude`] on [m1, m2] is `u` ∈ [0, 1],
    /// by Brent's method to 1e-12 mag: maps uniform deviates to LF-distributed magnitudes.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if m1 ≥ m2 or u ∉ [0, 1].
    pub fn quantile_magnitude(&self, u: f64, m1: f64, m2: f64) -> Result<f64> {
        if !(0.0..=1.0).contains(&u) {
            return Err(Error::param("u", format!("must be in [0, 1], got {u}")));
        }
        let total = self.density_between_magnitudes(m1, m2)?;
        if u == 0.0 {
            return Ok(m1);
        }
        if u == 1.0 {
            return Ok(m2);
        }
        crate::analytic::solve::find_root_try(
            |m| {
                if m <= m1 {
                    return Ok(-u);
                }
                Ok(self.density_between_magnitudes(m1, m)? / total - u)
            },
            m1,
            m2,
            1e-12,
        )
    }
}

/// Γ(s, u1) − Γ(s, u2) (unregularised upper incomplete gamma) for any real s when u1 > 0, and
/// for s > 0 when u1 = 0. u2 may be +∞. Negative s uses the recurrence
/// Γ(s, u) = (Γ(s + 1, u) − u^s e^{−u}) / s.
pub fn upper_gamma_diff(s: f64, u1: f64, u2: f64) -> f64 {
    upper_gamma(s, u1) - upper_gamma(s, u2)
}

/// Unregularised upper incomplete gamma Γ(s, u) for u > 0 and any real s (s > 0 also u = 0),
/// Γ(s, ∞) = 0.
pub fn upper_gamma(s: f64, u: f64) -> f64 {
    if u.is_infinite() {
        return 0.0;
    }
    if s > 0.0 {
        if u == 0.0 {
            return gamma(s);
        }
        // Γ(s, u) = Γ(s)·Q(s, u), from logarithms (no overflow of Γ(s) for large s).
        return (ln_gamma(s) + ln_gamma_q(s, u)).exp();
    }
    if s.fract() == 0.0 {
        // Integer s ≤ 0 (e.g. Γ(0, u) = E1(u)) would divide by zero in the recurrence:
        // integrate directly instead.
        return upper_gamma_by_quadrature(s, u);
    }
    (upper_gamma(s + 1.0, u) - (s * u.ln() - u).exp()) / s
}

fn upper_gamma_by_quadrature(s: f64, u: f64) -> f64 {
    // ∫_u^∞ t^{s−1} e^{−t} dt = ∫_0^∞ (u + y)^{s-1} e^{-u-y} dy, split in unit panels.
    let mut total = 0.0;
    let mut a = 0.0;
    let mut width = 1.0;
    while a < 800.0 {
        let f = |y: f64| ((s - 1.0) * (u + y).ln() - u - y).exp();
        match crate::analytic::quad::integrate_rel_abs(f, a, a + width, 1e-14, 400) {
            Ok(v) => total += v,
            Err(_) => return f64::NAN,
        }
        a += width;
        width *= 2.0;
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analytic::quad::integrate_rel_abs as integrate;

    fn c1() -> Cosmology {
        Cosmology::euclidean(1.0).unwrap()
    }

    #[test]
    fn ml_equals_generalized_gamma_with_k_one_over_a() {
        let ml = LuminosityFunction::mass_luminosity_2dfgrs();
        let gg = LuminosityFunction::generalized_gamma_2dfgrs();
        let c = Cosmology::euclidean(0.623).unwrap();
        for &l in &[1e7, 1e9, 1e10, 3e10, 1e11] {
            let a = ml.phi_l(l, &c);
            let b = gg.phi_l(l, &c);
            assert!(((a - b) / a).abs() < 1e-13, "{l}: {a} {b}");
        }
        for &m in &[-22.0, -19.0, -16.0] {
            let a = ml.phi_m(m, &c);
            let b = gg.phi_m(m, &c);
            assert!(((a - b) / a).abs() < 1e-12);
        }
    }

    #[test]
    fn magnitude_form_is_the_jacobian_of_the_luminosity_form() {
        for lf in [
            LuminosityFunction::schechter_2dfgrs(),
            LuminosityFunction::mass_luminosity_2dfgrs(),
            LuminosityFunction::new(
                LfShape::GeneralizedGamma { c: 2.3, k: 0.6 },
                -20.3,
                0.01,
                5.33,
            )
            .unwrap(),
        ] {
            let c = Cosmology::euclidean(0.7).unwrap();
            for &m in &[-23.0, -20.0, -17.0] {
                let l = luminosity_from_absolute(m, lf.msun);
                let from_l = LN10_04 * l * lf.phi_l(l, &c);
                let printed = lf.phi_m(m, &c);
                assert!(
                    ((from_l - printed) / printed).abs() < 1e-12,
                    "{from_l} {printed}"
                );
            }
        }
    }

    #[test]
    fn normalisations_match_quadrature() {
        // ∫ Ψ dL = Ψ* for M–L and generalized gamma; ∫ Φ dL = Φ* Γ(α+1) for Schechter α > −1.
        let c = Cosmology::euclidean(0.623).unwrap();
        let cases = [
            (LuminosityFunction::mass_luminosity_2dfgrs(), 1.0),
            (
                LuminosityFunction::new(
                    LfShape::GeneralizedGamma { c: 1.7, k: 0.8 },
                    -20.0,
                    0.02,
                    5.33,
                )
                .unwrap(),
                1.0,
            ),
            (
                LuminosityFunction::new(LfShape::Schechter { alpha: -0.7 }, -20.0, 0.02, 5.33)
                    .unwrap(),
                gamma(0.3),
            ),
        ];
        for (lf, factor) in cases {
            let closed = lf.total_density().unwrap();
            assert!((closed / (lf.norm * factor) - 1.0).abs() < 1e-13);
            // Quadrature in ln L over a range wide enough to capture everything but the
            // analytically known L → 0 tail.
            let ls = lf.lstar(&c);
            let (a, p, k) = lf.unified();
            let s = (p + 1.0) / k;
            let u_lo: f64 = 1e-12;
            let lo_tail = a / k * u_lo.powf(s) / s; // ∫_0^{u_lo} u^{s-1} du (e^{-u} ≈ 1)
            let g = |t: f64| {
                let l = t.exp();
                l * lf.phi_l(l, &c)
            };
            let t_lo = (ls * u_lo.powf(1.0 / k)).ln();
            let t_hi = (ls * 800f64.powf(1.0 / k)).ln();
            let q = integrate(g, t_lo, t_hi, 1e-12, 2000).unwrap() / lf.norm_physical(&c);
            let expect = lf.norm * factor / lf.norm - lo_tail;
            assert!((q / expect - 1.0).abs() < 1e-9, "{q} vs {expect}");
        }
    }

    #[test]
    fn schechter_steep_slope_is_normalised_over_a_range() {
        let lf = LuminosityFunction::schechter_2dfgrs();
        assert!(lf.total_density().is_err());
        let n = lf.density_between_magnitudes(-23.0, -16.0).unwrap();
        let q = integrate(|m| lf.phi_m_h(m), -23.0, -16.0, 1e-13, 500).unwrap();
        assert!((n / q - 1.0).abs() < 1e-11, "{n} {q}");
    }

    #[test]
    fn means_and_modes_match_quadrature() {
        let lf = LuminosityFunction::new(
            LfShape::GeneralizedGamma { c: 2.3, k: 0.6 },
            -20.3,
            0.01,
            5.33,
        )
        .unwrap();
        // Mean: ∫ x φ / ∫ φ.
        let num = integrate(|x| x * lf.shape_x(x), 0.0, 3000.0, 1e-13, 4000).unwrap();
        let den = integrate(|x| lf.shape_x(x), 0.0, 3000.0, 1e-13, 4000).unwrap();
        let mean = lf.mean_luminosity_over_lstar().unwrap();
        assert!((num / den / mean - 1.0).abs() < 1e-9);
        // Mode of Φ(L): zero of the log-slope; mode of Φ(M): zero of p + 1 − k x^k.
        let xm = lf.mode_luminosity_over_lstar().unwrap();
        assert!(lf.log_slope_x(xm).abs() < 1e-12);
        // ... and a maximum of Φ(L) itself, evaluated from the printed eq. (lf4).
        let (c, k) = (2.3f64, 0.6f64);
        let printed = |x: f64| k * x.powf(c * k - 1.0) * (-x.powf(k)).exp() / gamma(c);
        assert!((printed(xm) / lf.shape_x(xm) - 1.0).abs() < 1e-13);
        assert!(
            printed(xm) > printed(xm * (1.0 + 1e-4)) && printed(xm) > printed(xm * (1.0 - 1e-4))
        );
        assert!((xm - ((c * k - 1.0) / k).powf(1.0 / k)).abs() < 1e-14);
        let phi_m = |m: f64| lf.phi_m_h(m);
        let mm = lf.mode_magnitude().unwrap();
        assert!((mm - (-20.3 - 2.5 * 2.3f64.log10() / 0.6)).abs() < 1e-12);
        let d = 1e-4;
        assert!(phi_m(mm) > phi_m(mm - d) && phi_m(mm) > phi_m(mm + d));
        // The paper's eq. (mode4magni) is a different magnitude (the L-mode), not the Φ(M) mode.
        let paper = lf.magnitude_of_luminosity_mode().unwrap();
        assert!((paper - mm).abs() > 0.1);
        assert!(phi_m(paper) < phi_m(mm));
        // Schechter α > −1: Φ(M) peaks at x = α + 1 (textbook result).
        let s =
            LuminosityFunction::new(LfShape::Schechter { alpha: -0.5 }, -20.0, 0.01, 5.33).unwrap();
        let expect = -20.0 - 2.5 * 0.5f64.log10();
        assert!((s.mode_magnitude().unwrap() - expect).abs() < 1e-13);
    }

    #[test]
    fn magnitude_cdf_and_quantile() {
        let lf = LuminosityFunction::schechter_2dfgrs();
        let (m1, m2) = (-23.0, -16.0);
        let total = integrate(|m| lf.phi_m_h(m), m1, m2, 1e-13, 500).unwrap();
        for &m in &[-22.0, -20.5, -19.79, -17.0] {
            let q = integrate(|t| lf.phi_m_h(t), m1, m, 1e-13, 500).unwrap() / total;
            let c = lf.cdf_magnitude(m, m1, m2).unwrap();
            assert!((q - c).abs() < 1e-12, "{m}: {q} {c}");
            let back = lf.quantile_magnitude(c, m1, m2).unwrap();
            assert!((back - m).abs() < 1e-9, "{m}: {back}");
        }
        assert!(lf.quantile_magnitude(1.5, m1, m2).is_err());
        assert!(lf.cdf_magnitude(-20.0, m2, m1).is_err());
    }

    #[test]
    fn incomplete_gamma_negative_order() {
        // Γ(−0.19, u) by recurrence vs direct quadrature.
        for &u in &[0.01, 0.5, 3.0, 20.0] {
            let a = upper_gamma(-0.19, u);
            let b = upper_gamma_by_quadrature(-0.19, u);
            assert!((a / b - 1.0).abs() < 1e-11, "u={u}: {a} {b}");
        }
        // Γ(0, u) = E1(u); E1(1) = 0.21938393439552029.
        assert!((upper_gamma(0.0, 1.0) - 0.219_383_934_395_520_3).abs() < 1e-13);
    }

    #[test]
    fn h_scaling() {
        // h cancels in x = L/L* of a galaxy of given M − 5 log10 h, and Φ* scales as h³.
        let lf = LuminosityFunction::schechter_2dfgrs();
        let a = Cosmology::euclidean(0.623).unwrap();
        let b = c1();
        let ratio = lf.lstar(&a) / lf.lstar(&b);
        assert!((ratio - 0.623f64.powi(-2)).abs() < 1e-12);
        assert!((lf.norm_physical(&a) / lf.norm_physical(&b) - 0.623f64.powi(3)).abs() < 1e-15);
        assert!(lf.validate().is_ok());
        assert!(LuminosityFunction::new(
            LfShape::GeneralizedGamma { c: 1.0, k: 0.0 },
            -19.0,
            0.4,
            5.33
        )
        .is_err());
        assert!(
            LuminosityFunction::new(LfShape::Schechter { alpha: -1.2 }, -19.0, -1.0, 5.33).is_err()
        );
    }
}
