//! Photometric selection of mock galaxies: luminosities from a luminosity function and a flux
//! (apparent-magnitude) band.
//!
//! Two routes:
//! * **Physical** ([`Route::Physical`], the default): each galaxy draws an absolute magnitude
//!   M − 5 log10 h from the LF on [`Photometry::abs_min`, `Photometry::abs_max`] and is kept
//!   when its apparent magnitude m = M + 5 log10 D_L + 25 (D_L in Mpc) lies in
//!   [`Photometry::mag_min`, `Photometry::mag_max`], i.e. its flux in [f_min, f_max]. It is a
//!   per-galaxy decision from the galaxy's own random stream: streaming, thread-independent,
//!   valid for any distance–redshift relation, and the magnitudes of the kept galaxies follow
//!   the LF at every distance. For a homogeneous population it reproduces N(z) (eq.
//!   integrale_schechter) up to the LF's magnitude cut — which is why it is the default.
//! * **Paper** ([`Route::Paper`]): the paper's extraction — keep a galaxy at redshift z with
//!   probability ∝ N(z)/z² (N(z) the paper's Euclidean N(z) for the flux band, z² the density of
//!   a homogeneous population per unit z and solid angle), scaled so that a target number is
//!   kept on average, then give it an LF magnitude inside the band at its distance. It needs
//!   the whole (survey) sample for the scale (in memory), and a target count.
//!
//! Both are compared with the analytic N(z) in `docs/catalogs.md` and `vorocosm reproduce`.

use crate::cosmo::nz;
use crate::cosmo::photometry::{flux_from_apparent, Cosmology};
use crate::cosmo::LuminosityFunction;
use crate::error::{Error, Result};
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// The selection route.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Route {
    /// Draw a luminosity per galaxy, keep it when its flux is in the band.
    Physical,
    /// Keep galaxies so that N(z) follows the paper's curve for the band.
    Paper,
}

impl std::str::FromStr for Route {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "physical" => Ok(Route::Physical),
            "paper" => Ok(Route::Paper),
            o => Err(format!("unknown route '{o}' (expected physical or paper)")),
        }
    }
}

/// Default brightest absolute magnitude M − 5 log10 h of the drawn luminosities (mag).
pub const DEFAULT_ABS_MIN: f64 = -24.0;
/// Default faintest absolute magnitude M − 5 log10 h of the drawn luminosities (mag).
pub const DEFAULT_ABS_MAX: f64 = -14.0;

/// Photometric parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Photometry {
    /// The luminosity function.
    pub lf: LuminosityFunction,
    /// Brightest absolute magnitude M − 5 log10 h drawn (mag).
    pub abs_min: f64,
    /// Faintest absolute magnitude M − 5 log10 h drawn (mag).
    pub abs_max: f64,
    /// Brightest apparent magnitude kept (mag): the band's f_max.
    pub mag_min: f64,
    /// Faintest apparent magnitude kept (mag): the band's f_min.
    pub mag_max: f64,
    /// Selection route.
    pub route: Route,
}

impl Photometry {
    /// Checks the ranges.
    ///
    /// # Errors
    /// An empty or non-finite magnitude range (absolute or apparent), or an invalid LF.
    pub fn validate(&self) -> Result<()> {
        self.lf.validate()?;
        if !(self.abs_min.is_finite() && self.abs_max.is_finite() && self.abs_min < self.abs_max) {
            return Err(Error::param(
                "abs-min",
                format!(
                    "the absolute magnitude range is empty ({} .. {})",
                    self.abs_min, self.abs_max
                ),
            ));
        }
        if !(self.mag_min.is_finite() && self.mag_max.is_finite() && self.mag_min < self.mag_max) {
            return Err(Error::param(
                "mag-min",
                format!(
                    "the flux range is empty: mag-min {} must be below mag-max {}",
                    self.mag_min, self.mag_max
                ),
            ));
        }
        Ok(())
    }

    /// The band's fluxes (f_min, f_max) in L_sun/Mpc².
    pub fn flux_range(&self) -> (f64, f64) {
        (
            flux_from_apparent(self.mag_max, self.lf.msun),
            flux_from_apparent(self.mag_min, self.lf.msun),
        )
    }
}

/// Nodes of the tabulated magnitude CDF of [`MagSampler`].
pub const MAG_TABLE_NODES: usize = 1025;

/// Draws absolute magnitudes from an LF on a range: a tabulated CDF inverted by interpolation,
/// then polished by Newton steps on the exact CDF (error ≪ 1e-9 mag).
#[derive(Clone, Debug)]
pub struct MagSampler {
    lf: LuminosityFunction,
    m1: f64,
    m2: f64,
    total: f64,
    m: Vec<f64>,
    cdf: Vec<f64>,
}

impl MagSampler {
    /// The sampler of `lf` on [m1, m2] (M − 5 log10 h).
    ///
    /// # Errors
    /// An empty range or an LF that cannot be normalised there.
    pub fn new(lf: &LuminosityFunction, m1: f64, m2: f64) -> Result<Self> {
        if m1 >= m2 || m1.is_nan() || m2.is_nan() {
            return Err(Error::param("abs-min", "needs abs-min < abs-max"));
        }
        let total = lf.density_between_magnitudes(m1, m2)?;
        if !(total > 0.0 && total.is_finite()) {
            return Err(Error::param(
                "lf",
                "the LF has no galaxies in the magnitude range",
            ));
        }
        let n = MAG_TABLE_NODES;
        let m: Vec<f64> = (0..n)
            .map(|i| m1 + (m2 - m1) * i as f64 / (n - 1) as f64)
            .collect();
        let mut cdf = Vec::with_capacity(n);
        for &x in &m {
            cdf.push(if x <= m1 {
                0.0
            } else {
                (lf.density_between_magnitudes(m1, x)? / total).clamp(0.0, 1.0)
            });
        }
        cdf[n - 1] = 1.0;
        Ok(MagSampler {
            lf: *lf,
            m1,
            m2,
            total,
            m,
            cdf,
        })
    }

    /// The CDF at magnitude `x` (exact, from the incomplete gamma functions).
    pub fn cdf(&self, x: f64) -> f64 {
        if x <= self.m1 {
            return 0.0;
        }
        if x >= self.m2 {
            return 1.0;
        }
        self.lf
            .density_between_magnitudes(self.m1, x)
            .map(|v| (v / self.total).clamp(0.0, 1.0))
            .unwrap_or(f64::NAN)
    }

    /// The magnitude whose CDF is `u` ∈ [0, 1].
    pub fn quantile(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let k = self
            .cdf
            .partition_point(|&c| c <= u)
            .clamp(1, self.m.len() - 1);
        let (c0, c1) = (self.cdf[k - 1], self.cdf[k]);
        let (a, b) = (self.m[k - 1], self.m[k]);
        let mut x = if c1 > c0 {
            a + (b - a) * (u - c0) / (c1 - c0)
        } else {
            a
        };
        for _ in 0..3 {
            let pdf = self.lf.phi_m_h(x) / self.total;
            if pdf.is_nan() || pdf <= 0.0 {
                break;
            }
            let step = (self.cdf(x) - u) / pdf;
            let nx = (x - step).clamp(a, b);
            if (nx - x).abs() < 1e-13 {
                x = nx;
                break;
            }
            x = nx;
        }
        x
    }

    /// The magnitude range.
    pub fn range(&self) -> (f64, f64) {
        (self.m1, self.m2)
    }
}

/// Apparent magnitude of absolute magnitude `m_h` (M − 5 log10 h) at luminosity distance
/// `d_l` (box unit: Mpc for H0 = 100 h): m = M_h + 5 log10 h + 5 log10 D_L + 25.
pub fn apparent_magnitude(m_h: f64, d_l: f64, h: f64) -> f64 {
    m_h + 5.0 * h.log10() + 5.0 * d_l.log10() + 25.0
}

/// The physical route for one galaxy: draws its absolute magnitude with `rng` and returns
/// `(M − 5 log10 h, m, kept)`.
pub fn select_physical<R: rand::Rng + ?Sized>(
    s: &MagSampler,
    p: &Photometry,
    d_l: f64,
    h: f64,
    rng: &mut R,
) -> (f64, f64, bool) {
    let u: f64 = rng.random();
    let mh = s.quantile(u);
    let m = apparent_magnitude(mh, d_l, h);
    (mh, m, m >= p.mag_min && m <= p.mag_max)
}

/// The paper's N(z)/z² weight of a galaxy at redshift `z` for the band of `p` (Euclidean
/// N(z), galaxies sr⁻¹ per unit z, divided by z²).
///
/// # Errors
/// Errors of the N(z) quadrature.
pub fn paper_weight(p: &Photometry, z: f64, h: f64) -> Result<f64> {
    if z.is_nan() || z <= 0.0 {
        return Ok(0.0);
    }
    let (f1, f2) = p.flux_range();
    let c = Cosmology::euclidean(h)?;
    Ok(nz::n_z_closed_form(&p.lf, z, f1, f2, &c)? / (z * z))
}

/// The paper's route on a whole sample: given the redshifts, uniforms `u` (one per galaxy, from
/// its own stream) and a target count, returns which galaxies are kept — galaxy i is kept when
/// `u_i < min(1, C w(z_i))` with w = N(z)/z² ([`paper_weight`]) and C chosen (bisection) so
/// that Σ min(1, C w_i) equals the target.
///
/// # Errors
/// A target larger than the sample, or errors of N(z).
pub fn select_paper(
    p: &Photometry,
    z: &[f64],
    u: &[f64],
    target: usize,
    h: f64,
) -> Result<Vec<bool>> {
    if target > z.len() {
        return Err(Error::param(
            "target",
            format!(
                "cannot keep {target} galaxies out of {} (raise --density/--galaxies)",
                z.len()
            ),
        ));
    }
    let w: Vec<f64> = z
        .iter()
        .map(|&zi| paper_weight(p, zi, h))
        .collect::<Result<_>>()?;
    let expected = |c: f64| w.iter().map(|&x| (c * x).min(1.0)).sum::<f64>();
    let wmax = w.iter().copied().fold(0.0, f64::max);
    if wmax.is_nan() || wmax <= 0.0 {
        return Ok(vec![false; z.len()]);
    }
    let (mut lo, mut hi) = (0.0, 1.0 / wmax);
    while expected(hi) < target as f64 && hi < 1e300 {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if expected(mid) < target as f64 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let c = hi;
    Ok(w.iter()
        .zip(u)
        .map(|(&x, &ui)| ui < (c * x).min(1.0))
        .collect())
}

/// A magnitude for a galaxy kept by the paper's route: M − 5 log10 h drawn from the LF
/// restricted to the absolute magnitudes that fall in the band at luminosity distance `d_l`
/// (intersected with the sampler's range). Returns `(M − 5 log10 h, m)`, or `None` when the
/// band and the range do not overlap at that distance.
pub fn paper_magnitude(
    s: &MagSampler,
    p: &Photometry,
    d_l: f64,
    h: f64,
    u: f64,
) -> Option<(f64, f64)> {
    let mu = apparent_magnitude(0.0, d_l, h);
    let (r1, r2) = s.range();
    let a = (p.mag_min - mu).max(r1);
    let b = (p.mag_max - mu).min(r2);
    if a.is_nan() || b.is_nan() || a >= b {
        return None;
    }
    let (ca, cb) = (s.cdf(a), s.cdf(b));
    let mh = s.quantile(ca + u * (cb - ca)).clamp(a, b);
    Some((mh, mh + mu))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantile_inverts_cdf() {
        let lf = LuminosityFunction::schechter_2dfgrs();
        let s = MagSampler::new(&lf, -23.0, -15.0).unwrap();
        for &u in &[1e-6, 0.01, 0.3, 0.5, 0.77, 0.999] {
            let x = s.quantile(u);
            assert!((s.cdf(x) - u).abs() < 1e-11, "u = {u}");
            let y = lf.quantile_magnitude(u, -23.0, -15.0).unwrap();
            assert!((x - y).abs() < 1e-9, "u = {u}: {x} vs Brent {y}");
        }
    }

    #[test]
    fn empty_band_rejected() {
        let p = Photometry {
            lf: LuminosityFunction::schechter_2dfgrs(),
            abs_min: -23.0,
            abs_max: -15.0,
            mag_min: 17.0,
            mag_max: 17.0,
            route: Route::Physical,
        };
        assert!(p.validate().is_err());
    }
}
