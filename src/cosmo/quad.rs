//! Numerical kernels of the cosmology module: adaptive Gauss–Kronrod quadrature and Brent's
//! root finder.
//!
//! Both are small, dependency-free and deterministic (no threads, fixed subdivision order).

use crate::error::{Error, Result};

/// Abscissae of the 15-point Kronrod rule on [−1, 1] (non-negative half, descending).
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
/// Weights of the 15-point Kronrod rule.
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
/// Weights of the embedded 7-point Gauss rule (nodes XGK[1], XGK[3], XGK[5], XGK[7]).
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// Integrals whose ∫|f| is below this are returned as computed, without the relative-accuracy
/// test: their integrands are near the subnormal range, where relative error estimates are
/// meaningless (absolute value).
pub const TINY_INTEGRAL: f64 = 1e-280;

/// One Gauss–Kronrod (7, 15) panel: (Kronrod estimate, |K − G| error, ∫|f| estimate).
fn gk15<F: Fn(f64) -> f64>(f: &F, a: f64, b: f64) -> (f64, f64, f64) {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let fc = f(c);
    let mut rk = fc * WGK[7];
    let mut rg = fc * WG[3];
    let mut rabs = fc.abs() * WGK[7];
    for j in 0..7 {
        let x = h * XGK[j];
        let f1 = f(c - x);
        let f2 = f(c + x);
        rk += WGK[j] * (f1 + f2);
        rabs += WGK[j] * (f1.abs() + f2.abs());
        if j % 2 == 1 {
            rg += WG[j / 2] * (f1 + f2);
        }
    }
    (rk * h, ((rk - rg) * h).abs(), rabs * h.abs())
}

/// Adaptive Gauss–Kronrod (7, 15) quadrature of `f` over `[a, b]`.
///
/// Subdivides the panel with the largest error estimate until the total error estimate is at most
/// `rel_tol · ∫|f|`, so that integrands that change sign (derivatives near a maximum) are held
/// to the scale of their magnitude; integrals with ∫|f| < [`TINY_INTEGRAL`] are accepted as
/// computed. Returns the integral.
///
/// # Errors
/// [`Error::Numerical`] if the tolerance is not reached within `max_panels` panels or the
/// integrand returns a non-finite value.
///
/// # Examples
/// ```
/// use vorocosm::cosmo::quad::integrate;
/// let v = integrate(|x: f64| x.exp(), 0.0, 1.0, 1e-12, 200).unwrap();
/// assert!((v - (1f64.exp() - 1.0)).abs() < 1e-13);
/// ```
pub fn integrate<F: Fn(f64) -> f64>(
    f: F,
    a: f64,
    b: f64,
    rel_tol: f64,
    max_panels: usize,
) -> Result<f64> {
    if a == b {
        return Ok(0.0);
    }
    let mut panels: Vec<(f64, f64, f64, f64, f64)> = Vec::new(); // (a, b, value, err, abs)
    let (v, e, ab) = gk15(&f, a, b);
    panels.push((a, b, v, e, ab));
    loop {
        let total: f64 = panels.iter().map(|p| p.2).sum();
        let err: f64 = panels.iter().map(|p| p.3).sum();
        let absum: f64 = panels.iter().map(|p| p.4).sum();
        if !total.is_finite() || !err.is_finite() {
            return Err(Error::Numerical(format!(
                "quadrature on [{a}, {b}]: non-finite integrand"
            )));
        }
        if err <= rel_tol * absum || absum < TINY_INTEGRAL {
            return Ok(total);
        }
        if panels.len() >= max_panels {
            return Err(Error::Numerical(format!(
                "quadrature on [{a}, {b}] did not reach relative accuracy {rel_tol:e} in {max_panels} panels (error estimate {:e} of {absum:e})",
                err
            )));
        }
        // Split the worst panel (first in case of ties: deterministic).
        let mut worst = 0;
        for (i, p) in panels.iter().enumerate() {
            if p.3 > panels[worst].3 {
                worst = i;
            }
        }
        let (pa, pb, _, _, _) = panels.swap_remove(worst);
        let m = 0.5 * (pa + pb);
        let (v1, e1, a1) = gk15(&f, pa, m);
        let (v2, e2, a2) = gk15(&f, m, pb);
        panels.push((pa, m, v1, e1, a1));
        panels.push((m, pb, v2, e2, a2));
    }
}

/// Brent's method: a root of `f` in `[a, b]`, where `f(a)` and `f(b)` have opposite signs (or
/// one is zero), to an absolute tolerance `tol` in x.
///
/// # Errors
/// [`Error::Numerical`] if the bracket does not change sign or if 200 iterations do not
/// converge; errors of `f` propagate.
///
/// # Examples
/// ```
/// use vorocosm::cosmo::quad::find_root_brent;
/// let r = find_root_brent(|x: f64| Ok(x * x - 2.0), 0.0, 2.0, 1e-15).unwrap();
/// assert!((r - 2f64.sqrt()).abs() < 1e-14);
/// ```
pub fn find_root_brent<F: FnMut(f64) -> Result<f64>>(
    f: F,
    a: f64,
    b: f64,
    tol: f64,
) -> Result<f64> {
    crate::analytic::solve::find_root_try(f, a, b, tol)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_kronrod_integrates_polynomials_and_peaks() {
        // Degree-20 polynomial: exact value 1/21.
        let v = integrate(|x: f64| x.powi(20), 0.0, 1.0, 1e-14, 100).unwrap();
        assert!((v - 1.0 / 21.0).abs() < 1e-15);
        // A narrow Gaussian peak: ∫ exp(−(x−0.3)²/(2·0.001²)) = 0.001·√(2π) (tails negligible).
        let s = 1e-3;
        let v = integrate(
            |x: f64| (-(x - 0.3) * (x - 0.3) / (2.0 * s * s)).exp(),
            0.0,
            1.0,
            1e-12,
            2000,
        )
        .unwrap();
        let exact = s * (2.0 * std::f64::consts::PI).sqrt();
        assert!(((v - exact) / exact).abs() < 1e-11, "{v} vs {exact}");
    }

    #[test]
    fn quadrature_reports_failure() {
        let r = integrate(|x: f64| 1.0 / x, 0.0, 1.0, 1e-10, 50);
        assert!(r.is_err());
    }

    #[test]
    fn brent_finds_roots() {
        let r = find_root_brent(|x: f64| Ok(x.cos() - x), 0.0, 1.0, 1e-15).unwrap();
        assert!((r - 0.739_085_133_215_160_6).abs() < 1e-15);
        assert!(find_root_brent(|x: f64| Ok(x * x + 1.0), -1.0, 1.0, 1e-12).is_err());
    }
}
