//! Numerical quadrature: globally adaptive Gauss–Kronrod (10-point Gauss, 21-point Kronrod, the
//! QUADPACK `qk21` rule) on finite intervals, and a mapping for [a, ∞).
//!
//! The error estimate is QUADPACK's (|K21 − G10| scaled by 200·|.|^{3/2} when it is small);
//! the interval with the largest estimate is bisected until the total estimate is below
//! max(abs_tol, rel_tol·|result|).

#![allow(clippy::excessive_precision)] // QUADPACK constants, kept as published

use crate::{Error, Result};

/// Kronrod abscissae (positive half, descending), QUADPACK qk21.
const XGK: [f64; 11] = [
    0.995_657_163_025_808_080_735_527_280_689_003,
    0.973_906_528_517_171_720_077_964_012_084_452,
    0.930_157_491_355_708_226_001_207_180_059_508,
    0.865_063_366_688_984_510_732_096_688_423_493,
    0.780_817_726_586_416_897_063_717_578_345_042,
    0.679_409_568_299_024_406_234_327_365_114_874,
    0.562_757_134_668_604_683_339_000_099_272_694,
    0.433_395_394_129_247_190_799_265_943_165_784,
    0.294_392_862_701_460_198_131_126_603_103_866,
    0.148_874_338_981_631_210_884_826_001_129_720,
    0.0,
];
/// Kronrod weights.
const WGK: [f64; 11] = [
    0.011_694_638_867_371_874_278_064_396_062_192,
    0.032_558_162_307_964_727_478_818_972_459_390,
    0.054_755_896_574_351_996_031_381_300_244_580,
    0.075_039_674_810_919_952_767_043_140_916_190,
    0.093_125_454_583_697_605_535_065_465_083_366,
    0.109_387_158_802_297_641_899_210_590_325_805,
    0.123_491_976_262_065_851_077_958_109_831_074,
    0.134_709_217_311_473_325_928_054_001_771_707,
    0.142_775_938_577_060_080_797_094_273_138_717,
    0.147_739_104_901_338_491_374_841_515_972_068,
    0.149_445_554_002_916_905_664_936_468_389_821,
];
/// Gauss weights (for the odd-indexed Kronrod nodes 1, 3, …, 9).
const WG: [f64; 5] = [
    0.066_671_344_308_688_137_593_568_809_893_332,
    0.149_451_349_150_580_593_145_776_339_657_697,
    0.219_086_362_515_982_043_995_534_934_228_163,
    0.269_266_719_309_996_355_091_226_921_569_469,
    0.295_524_224_714_752_870_173_892_994_651_338,
];

/// One Gauss–Kronrod 21 panel: (integral, error estimate, integral of |f|).
fn gk21<F: FnMut(f64) -> f64>(f: &mut F, a: f64, b: f64) -> (f64, f64, f64) {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let fc = f(c);
    let mut rk = fc * WGK[10];
    let mut rabs = rk.abs();
    let mut rg = 0.0;
    let mut fv = [0.0f64; 21];
    fv[10] = fc;
    for (j, (&x, &w)) in XGK.iter().zip(WGK.iter()).take(10).enumerate() {
        let dx = h * x;
        let f1 = f(c - dx);
        let f2 = f(c + dx);
        fv[j] = f1;
        fv[20 - j] = f2;
        rk += w * (f1 + f2);
        rabs += w * (f1.abs() + f2.abs());
        if j % 2 == 1 {
            rg += WG[j / 2] * (f1 + f2);
        }
    }
    let mean = rk * 0.5;
    let mut rasc = WGK[10] * (fc - mean).abs();
    for j in 0..10 {
        rasc += WGK[j] * ((fv[j] - mean).abs() + (fv[20 - j] - mean).abs());
    }
    let result = rk * h;
    let resabs = rabs * h.abs();
    let resasc = rasc * h.abs();
    let mut err = ((rk - rg) * h).abs();
    if resasc != 0.0 && err != 0.0 {
        err = resasc * (200.0 * err / resasc).powf(1.5).min(1.0);
    }
    let round = 50.0 * f64::EPSILON * resabs;
    if resabs > f64::MIN_POSITIVE / (50.0 * f64::EPSILON) {
        err = err.max(round);
    }
    (result, err, resabs)
}

/// Result of an adaptive integration.
#[derive(Debug, Clone, Copy)]
pub struct Integral {
    /// Estimate of the integral.
    pub value: f64,
    /// Estimate of the absolute error.
    pub error: f64,
    /// Estimate of ∫|f| (a measure of cancellation).
    pub abs_integral: f64,
}

/// Tolerances of [`integrate`].
#[derive(Debug, Clone, Copy)]
pub struct QuadTol {
    /// Absolute tolerance.
    pub abs: f64,
    /// Relative tolerance (to |result|).
    pub rel: f64,
    /// Tolerance relative to ∫|f| (for integrands with cancellation); 0 disables it.
    pub rel_abs: f64,
    /// Maximum number of panels.
    pub max_panels: usize,
}

impl Default for QuadTol {
    fn default() -> Self {
        QuadTol {
            abs: 0.0,
            rel: 1e-13,
            rel_abs: 0.0,
            max_panels: 2000,
        }
    }
}

impl QuadTol {
    /// Relative tolerance `rel` and absolute tolerance `abs`.
    pub fn new(abs: f64, rel: f64) -> Self {
        QuadTol {
            abs,
            rel,
            ..Default::default()
        }
    }
}

/// Integrates f over [a, b] (finite), starting from `initial` equal panels (or the panels
/// given by the sorted `breaks` inside (a, b) when not empty).
pub fn integrate_with<F: FnMut(f64) -> f64>(
    mut f: F,
    a: f64,
    b: f64,
    breaks: &[f64],
    tol: QuadTol,
) -> Result<Integral> {
    if !(a.is_finite() && b.is_finite()) {
        return Err(Error::Numerical(format!(
            "integration limits must be finite, got [{a}, {b}]"
        )));
    }
    if a == b {
        return Ok(Integral {
            value: 0.0,
            error: 0.0,
            abs_integral: 0.0,
        });
    }
    let mut pts = vec![a];
    for &x in breaks {
        if x > a.min(b) && x < a.max(b) {
            pts.push(x);
        }
    }
    if a > b {
        pts[1..].sort_by(|x, y| y.total_cmp(x));
    } else {
        pts[1..].sort_by(|x, y| x.total_cmp(y));
    }
    pts.push(b);
    // panels: (a, b, value, err, abs)
    let mut panels: Vec<(f64, f64, f64, f64, f64)> = Vec::with_capacity(64);
    for w in pts.windows(2) {
        let (v, e, r) = gk21(&mut f, w[0], w[1]);
        panels.push((w[0], w[1], v, e, r));
    }
    loop {
        let total: f64 = panels.iter().map(|p| p.2).sum();
        let err: f64 = panels.iter().map(|p| p.3).sum();
        let abs_int: f64 = panels.iter().map(|p| p.4).sum();
        if !total.is_finite() {
            return Err(Error::Numerical(
                "integrand is not finite on the interval".into(),
            ));
        }
        if err
            <= tol
                .abs
                .max(tol.rel * total.abs())
                .max(tol.rel_abs * abs_int)
        {
            return Ok(Integral {
                value: total,
                error: err,
                abs_integral: abs_int,
            });
        }
        if panels.len() >= tol.max_panels {
            // Accept if the error is at the level of rounding of ∫|f|.
            if err <= 1e3 * f64::EPSILON * abs_int {
                return Ok(Integral {
                    value: total,
                    error: err,
                    abs_integral: abs_int,
                });
            }
            return Err(Error::Numerical(format!(
                "adaptive quadrature did not converge: estimate {total:e}, error {err:e} after {} panels",
                panels.len()
            )));
        }
        // Bisect the panel with the largest error.
        let (imax, _) = panels
            .iter()
            .enumerate()
            .fold(
                (0usize, -1.0f64),
                |acc, (i, p)| if p.3 > acc.1 { (i, p.3) } else { acc },
            );
        let (pa, pb, _, perr, _) = panels[imax];
        let m = 0.5 * (pa + pb);
        if m == pa || m == pb {
            // Cannot split further: accept if the rest is converged.
            if err - perr <= tol.abs.max(tol.rel * total.abs()) {
                return Ok(Integral {
                    value: total,
                    error: err,
                    abs_integral: abs_int,
                });
            }
            return Err(Error::Numerical("quadrature interval underflow".into()));
        }
        let (v1, e1, r1) = gk21(&mut f, pa, m);
        let (v2, e2, r2) = gk21(&mut f, m, pb);
        panels[imax] = (pa, m, v1, e1, r1);
        panels.push((m, pb, v2, e2, r2));
    }
}

/// Integrates f over [a, b] with tolerances `tol` (one initial panel).
pub fn integrate<F: FnMut(f64) -> f64>(f: F, a: f64, b: f64, tol: QuadTol) -> Result<Integral> {
    integrate_with(f, a, b, &[], tol)
}

/// Integrates f over [a, b] to a tolerance relative to ∫|f| (`rel_tol`), within `max_panels`
/// panels; an integral whose ∫|f| is below [`TINY_INTEGRAL`] counts as converged (deep tails
/// of the luminosity functions). The value only.
///
/// # Errors
/// [`Error::Numerical`] for a non-finite integrand or no convergence.
pub fn integrate_rel_abs<F: FnMut(f64) -> f64>(
    f: F,
    a: f64,
    b: f64,
    rel_tol: f64,
    max_panels: usize,
) -> Result<f64> {
    integrate(
        f,
        a,
        b,
        QuadTol {
            abs: TINY_INTEGRAL * rel_tol,
            rel: 0.0,
            rel_abs: rel_tol,
            max_panels,
        },
    )
    .map(|r| r.value)
}

/// ∫|f| below which [`integrate_rel_abs`] stops refining (the integral is negligible).
pub const TINY_INTEGRAL: f64 = 1e-280;

/// Integrates f over [a, ∞) through x = a + t/(1 − t), t ∈ [0, 1). The integrand must decay
/// faster than 1/x.
pub fn integrate_to_inf<F: FnMut(f64) -> f64>(mut f: F, a: f64, tol: QuadTol) -> Result<Integral> {
    integrate(
        |t: f64| {
            if t >= 1.0 {
                return 0.0;
            }
            let u = 1.0 - t;
            let x = a + t / u;
            let v = f(x) / (u * u);
            if v.is_finite() {
                v
            } else {
                0.0
            }
        },
        0.0,
        1.0,
        tol,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polynomials_and_exponentials() {
        let r = integrate(|x| x.powi(7), 0.0, 2.0, QuadTol::default()).unwrap();
        assert!((r.value - 32.0).abs() < 1e-13);
        let r = integrate_to_inf(|x| (-x).exp(), 0.0, QuadTol::default()).unwrap();
        assert!((r.value - 1.0).abs() < 1e-13);
        let r = integrate(|x| 1.0 / x.sqrt(), 0.0, 1.0, QuadTol::new(0.0, 1e-10)).unwrap();
        assert!((r.value - 2.0).abs() < 1e-9);
    }
}
