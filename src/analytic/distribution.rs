//! The common interface of the paper's one-dimensional distributions, and numerical defaults
//! (quantiles by safeguarded root finding, moments from raw moments, the mode by maximization).

use super::solve::{find_root, minimize_scan};
use rand::{Rng, RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

/// Mean, variance, skewness and both kurtoses of a distribution or a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Moments {
    /// Mean.
    pub mean: f64,
    /// Variance (population convention μ₂ for a sample).
    pub variance: f64,
    /// Standard deviation √variance.
    pub std_dev: f64,
    /// Skewness μ₃/μ₂^{3/2}.
    pub skewness: f64,
    /// Excess kurtosis μ₄/μ₂² − 3 (0 for a normal distribution; the paper's PVT tables).
    pub kurtosis_excess: f64,
    /// Pearson kurtosis μ₄/μ₂² (3 for a normal distribution; the paper's NPVT table).
    pub kurtosis_pearson: f64,
}

impl Moments {
    /// From the raw moments E(X), E(X²), E(X³), E(X⁴).
    pub fn from_raw(m1: f64, m2: f64, m3: f64, m4: f64) -> Moments {
        let var = m2 - m1 * m1;
        let mu3 = m3 - 3.0 * m1 * m2 + 2.0 * m1 * m1 * m1;
        let mu4 = m4 - 4.0 * m1 * m3 + 6.0 * m1 * m1 * m2 - 3.0 * m1.powi(4);
        Moments::from_central(m1, var, mu3, mu4)
    }

    /// From the mean and the central moments μ₂, μ₃, μ₄.
    pub fn from_central(mean: f64, mu2: f64, mu3: f64, mu4: f64) -> Moments {
        let kp = mu4 / (mu2 * mu2);
        Moments {
            mean,
            variance: mu2,
            std_dev: mu2.sqrt(),
            skewness: mu3 / mu2.powf(1.5),
            kurtosis_excess: kp - 3.0,
            kurtosis_pearson: kp,
        }
    }

    /// The moments of c·X (skewness and kurtoses unchanged).
    pub fn scaled(&self, c: f64) -> Moments {
        Moments {
            mean: self.mean * c,
            variance: self.variance * c * c,
            std_dev: self.std_dev * c.abs(),
            ..*self
        }
    }
}

/// A continuous distribution on an interval of the real line.
///
/// Every implementation of the crate gives the density, the distribution function (DF), the
/// survival function (SF) computed directly (no 1 − DF cancellation), the logarithm of the SF
/// (finite far below 1e-300 where the implementation says so), mean and variance, raw moments
/// and inverse-CDF sampling.
pub trait Distribution1D {
    /// Probability density at x (0 outside the support).
    fn pdf(&self, x: f64) -> f64;

    /// ln of the density (−∞ outside the support).
    fn ln_pdf(&self, x: f64) -> f64 {
        self.pdf(x).ln()
    }

    /// Distribution function P(X ≤ x).
    fn cdf(&self, x: f64) -> f64;

    /// Survival function P(X > x), accurate in the upper tail.
    fn sf(&self, x: f64) -> f64;

    /// ln P(X > x).
    fn ln_sf(&self, x: f64) -> f64 {
        self.sf(x).ln()
    }

    /// Mean.
    fn mean(&self) -> f64;

    /// Variance.
    fn variance(&self) -> f64;

    /// Raw moment E[X^k].
    fn raw_moment(&self, k: u32) -> f64;

    /// Mean, variance, skewness and kurtoses from the raw moments.
    fn moments(&self) -> Moments {
        let m1 = self.raw_moment(1);
        let m2 = self.raw_moment(2);
        let m3 = self.raw_moment(3);
        let m4 = self.raw_moment(4);
        Moments::from_raw(m1, m2, m3, m4)
    }

    /// Support [lo, hi].
    fn support(&self) -> (f64, f64) {
        (0.0, f64::INFINITY)
    }

    /// The x with P(X ≤ x) = p (0 ≤ p ≤ 1).
    fn quantile(&self, p: f64) -> f64 {
        numeric_quantile(self, p, false)
    }

    /// The x with P(X > x) = q (0 ≤ q ≤ 1), accurate for tiny q.
    fn quantile_sf(&self, q: f64) -> f64 {
        numeric_quantile(self, q, true)
    }

    /// The mode (numerical maximization of the density between the 1e-9 quantiles).
    fn mode(&self) -> f64 {
        let lo = self.quantile(1e-9);
        let hi = self.quantile_sf(1e-9);
        let (x, _) = minimize_scan(|x| -self.pdf(x), lo, hi, 400, 1e-12 * hi.abs().max(1e-300));
        x
    }

    /// One variate by inversion of the distribution function: u ~ U[0, 1),
    /// x = DF⁻¹(u) for u < ½ and SF⁻¹(1 − u) otherwise (both tails accurate).
    fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64
    where
        Self: Sized,
    {
        let u: f64 = rng.random();
        if u < 0.5 {
            self.quantile(u)
        } else {
            self.quantile_sf(1.0 - u)
        }
    }

    /// n variates from `rand_pcg::Pcg64::seed_from_u64(seed)` (reproducible).
    fn sample_n(&self, n: usize, seed: u64) -> Vec<f64>
    where
        Self: Sized,
    {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        (0..n).map(|_| self.sample(&mut rng)).collect()
    }

    /// n variates conditioned on lo ≤ X ≤ hi (inversion restricted to [DF(lo), DF(hi)], on the
    /// survival side when lo is above the median), reproducible from `seed`. The paper draws
    /// NPVT radii with a lower bound of 10/h Mpc this way.
    fn sample_truncated_n(&self, n: usize, lo: f64, hi: f64, seed: u64) -> Vec<f64>
    where
        Self: Sized,
    {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let upper_side = self.sf(lo) < 0.5;
        (0..n)
            .map(|_| {
                let u: f64 = rng.random();
                if upper_side {
                    let (s_lo, s_hi) = (self.sf(lo), self.sf(hi));
                    self.quantile_sf(s_lo - u * (s_lo - s_hi))
                } else {
                    let (c_lo, c_hi) = (self.cdf(lo), self.cdf(hi));
                    self.quantile(c_lo + u * (c_hi - c_lo))
                }
            })
            .collect()
    }
}

/// Numerical inversion of the DF (`upper = false`) or SF (`upper = true`) by bracketing and
/// Brent's method.
pub fn numeric_quantile<D: Distribution1D + ?Sized>(d: &D, p: f64, upper: bool) -> f64 {
    let (lo, hi) = d.support();
    if p.is_nan() {
        return f64::NAN;
    }
    if p <= 0.0 {
        return if upper { hi } else { lo };
    }
    if p >= 1.0 {
        return if upper { lo } else { hi };
    }
    let g = |x: f64| if upper { p - d.sf(x) } else { d.cdf(x) - p }; // increasing in x
                                                                     // Bracket.
    let scale = d.mean().abs() + d.variance().sqrt();
    let mut a = lo;
    let mut b = if hi.is_finite() {
        hi
    } else {
        lo.max(0.0) + scale.max(1e-300)
    };
    if !hi.is_finite() {
        let mut k = 0;
        while g(b) < 0.0 && k < 2000 {
            a = b;
            b = lo.max(0.0) + (b - lo.max(0.0)) * 2.0;
            k += 1;
        }
    }
    if !a.is_finite() {
        a = b - scale;
        let mut k = 0;
        while g(a) > 0.0 && k < 2000 {
            a -= (b - a) * 2.0;
            k += 1;
        }
    }
    find_root(g, a, b, 0.0).unwrap_or(f64::NAN)
}
