//! The Meijer G-function G^{m,n}_{p,q}(z | a_1…a_p; b_1…b_q) for real parameters and real
//! z > 0, in the convention of DLMF §16.17 and mpmath's `meijerg`:
//!
//! ```text
//! G(z) = 1/(2πi) ∫_L  Π_{j≤m} Γ(b_j − s) Π_{j≤n} Γ(1 − a_j + s)
//!                    / [Π_{j>m} Γ(1 − b_j + s) Π_{j>n} Γ(a_j − s)]  z^s ds
//! ```
//!
//! ## Method
//! **Mellin–Barnes contour integration** (used whenever c* = m + n − (p+q)/2 > 0, which covers
//! every G-function of the paper, c* = 1):
//! 1. *True poles.* The poles of Γ(b_j − s) (j ≤ m, "right" poles b_j + k) and of
//!    Γ(1 − a_j + s) (j ≤ n, "left" poles a_j − 1 − k) are counted with the zeros of the
//!    reciprocal gammas of the denominator; a pole cancelled by a zero is not a pole (in the
//!    paper's f(r) every left pole is cancelled, so the contour may move arbitrarily far left).
//!    A left and a right pole at the same point make G undefined (error).
//! 2. *Contour.* A vertical line Re s = σ. σ is chosen between the largest true left pole and
//!    the smallest true right pole at the saddle point of |integrand·z^s| (minimum over σ of
//!    |I(σ + i)|, which for an analytic integrand locates the real saddle to second order), so
//!    that the integral has no cancellation: e.g. for large z the line moves left to σ ≈ −√z.
//!    When true poles interleave (no separating line), σ is put in the widest gap and the
//!    residues of the poles on the wrong side are added (left poles right of σ) or subtracted
//!    (right poles left of σ). Residues of any order are computed as contour integrals over a
//!    small circle with the 64-point trapezoidal rule (geometrically convergent).
//! 3. *Quadrature.* For real data the integrand at σ − it is the conjugate of that at σ + it, so
//!    G = (1/π) ∫_0^T Re[I(σ+it) z^{σ+it}] dt, integrated by adaptive Gauss–Kronrod (G10/K21)
//!    to 1e-15 relative to ∫|·|, with T where the integrand (decaying like e^{−πc*t}) has fallen
//!    below 1e-18 of its scale. Gamma ratios whose arguments differ by an integer are replaced by
//!    the equivalent rational functions before integration.
//!
//! All arithmetic is done with a common logarithmic scale, so values far below 1e-300 are
//! returned as a logarithm by [`MeijerG::eval_scaled`].
//!
//! **Slater's series** (sum of the residues at the right poles, a finite sum of
//! hypergeometric pF_{q−1} series) is provided by [`meijer_g_slater`] for generic parameters
//! (no two b_1…b_m differing by an integer); it is the fallback when c* ≤ 0 and p < q (or p = q
//! and z < 1). p > q is reduced to q > p by G^{m,n}_{p,q}(z | a; b) = G^{n,m}_{q,p}(1/z | 1−b; 1−a).
//!
//! ## Accuracy (see `tests/analytic_meijer.rs`, against mpmath at 30 digits)
//! Relative error ≲ 1e-13 on the paper's G-functions for 1e-12 ≤ z ≤ 1e7 and on the elementary
//! cases (z^b e^{−z}, Γ(1−a+b) z^b (1+z)^{a−b−1}, ln(1+z), 2 z^{(b1+b2)/2} K_{b1−b2}(2√z)).

use super::quad::{integrate_with, QuadTol};
use super::special::{gamma, ln_gamma_complex, rgamma};
use crate::{Error, Result};
use num_complex::Complex;
use std::f64::consts::PI;

type C64 = Complex<f64>;

/// A value represented as `mantissa · exp(ln_scale)` (to carry results below 1e-300).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scaled {
    /// Mantissa (sign and, when normalised, magnitude 1).
    pub mantissa: f64,
    /// Natural logarithm of the scale.
    pub ln_scale: f64,
}

impl Scaled {
    /// The value as an `f64` (may underflow to 0 or overflow to ±∞).
    pub fn value(&self) -> f64 {
        if self.mantissa == 0.0 {
            0.0
        } else {
            self.mantissa * self.ln_scale.exp()
        }
    }

    /// ln |value| (−∞ for zero).
    pub fn ln_abs(&self) -> f64 {
        if self.mantissa == 0.0 {
            f64::NEG_INFINITY
        } else {
            self.mantissa.abs().ln() + self.ln_scale
        }
    }

    /// Multiplies by a positive factor given by its logarithm.
    pub fn mul_ln(self, ln_factor: f64) -> Scaled {
        Scaled {
            mantissa: self.mantissa,
            ln_scale: self.ln_scale + ln_factor,
        }
    }
}

/// How a value was computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Mellin–Barnes integral on a vertical line (plus residue corrections).
    MellinBarnes,
    /// Slater's sum of hypergeometric series.
    Slater,
}

/// A Meijer G-function with fixed real parameters.
#[derive(Debug, Clone)]
pub struct MeijerG {
    m: usize,
    n: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    /// Gamma factors Γ(α + s) in the numerator (after cancelling integer-spaced pairs).
    plus_num: Vec<f64>,
    /// Gamma factors Γ(α + s) in the denominator.
    plus_den: Vec<f64>,
    /// Gamma factors Γ(β − s) in the numerator.
    minus_num: Vec<f64>,
    /// Gamma factors Γ(β − s) in the denominator.
    minus_den: Vec<f64>,
    /// Linear factors (c + s) in the numerator (from Γ(x+k)/Γ(x) = (x)_k).
    lin_plus_num: Vec<f64>,
    /// Linear factors (c + s) in the denominator.
    lin_plus_den: Vec<f64>,
    /// Linear factors (c − s) in the numerator.
    lin_minus_num: Vec<f64>,
    /// Linear factors (c − s) in the denominator.
    lin_minus_den: Vec<f64>,
    /// Largest true left pole (−∞ if none).
    left_max: f64,
    /// Smallest true right pole (+∞ if none).
    right_min: f64,
}

/// Tolerance of "is an integer" tests on parameter differences.
fn int_tol(x: f64) -> f64 {
    1e-9 * x.abs().max(1.0)
}

/// Returns Some(k) if x is within tolerance of the integer k.
fn as_integer(x: f64) -> Option<i64> {
    let r = x.round();
    if (x - r).abs() <= int_tol(x) && r.abs() < 1e12 {
        Some(r as i64)
    } else {
        None
    }
}

/// True if x is (within tolerance) a non-negative integer.
fn is_nonneg_int(x: f64) -> bool {
    matches!(as_integer(x), Some(k) if k >= 0)
}

impl MeijerG {
    /// G^{m,n}_{p,q} with p = a.len(), q = b.len(). Errors for m > q, n > p, m = n = 0,
    /// non-finite parameters, or coincident left and right poles (G undefined).
    pub fn new(m: usize, n: usize, a: &[f64], b: &[f64]) -> Result<Self> {
        let (p, q) = (a.len(), b.len());
        if m > q {
            return Err(Error::param(
                "m",
                format!("m = {m} exceeds q = {q} (the number of b's)"),
            ));
        }
        if n > p {
            return Err(Error::param(
                "n",
                format!("n = {n} exceeds p = {p} (the number of a's)"),
            ));
        }
        if m == 0 && n == 0 {
            return Err(Error::param("m", "m and n cannot both be 0"));
        }
        if let Some(x) = a.iter().chain(b.iter()).find(|x| !x.is_finite()) {
            return Err(Error::param("a/b", format!("parameter {x} is not finite")));
        }
        // Gamma factors.
        let mut plus_num: Vec<f64> = a[..n].iter().map(|&x| 1.0 - x).collect();
        let mut plus_den: Vec<f64> = b[m..].iter().map(|&x| 1.0 - x).collect();
        let mut minus_num: Vec<f64> = b[..m].to_vec();
        let mut minus_den: Vec<f64> = a[n..].to_vec();
        let mut lin_plus_num = Vec::new();
        let mut lin_plus_den = Vec::new();
        let mut lin_minus_num = Vec::new();
        let mut lin_minus_den = Vec::new();
        cancel_pairs(
            &mut plus_num,
            &mut plus_den,
            &mut lin_plus_num,
            &mut lin_plus_den,
        );
        cancel_pairs(
            &mut minus_num,
            &mut minus_den,
            &mut lin_minus_num,
            &mut lin_minus_den,
        );
        let mut g = MeijerG {
            m,
            n,
            a: a.to_vec(),
            b: b.to_vec(),
            plus_num,
            plus_den,
            minus_num,
            minus_den,
            lin_plus_num,
            lin_plus_den,
            lin_minus_num,
            lin_minus_den,
            left_max: f64::NEG_INFINITY,
            right_min: f64::INFINITY,
        };
        let (lm, rm) = g.pole_bounds()?;
        g.left_max = lm;
        g.right_min = rm;
        Ok(g)
    }

    /// (m, n, p, q).
    pub fn orders(&self) -> (usize, usize, usize, usize) {
        (self.m, self.n, self.a.len(), self.b.len())
    }

    /// c* = m + n − (p + q)/2: the line integral converges (exponentially) iff c* > 0.
    pub fn c_star(&self) -> f64 {
        (self.m + self.n) as f64 - 0.5 * (self.a.len() + self.b.len()) as f64
    }

    /// The method [`MeijerG::eval`] uses for these orders (the inversion used for p > q keeps
    /// c*).
    pub fn method(&self) -> Method {
        if self.c_star() > 0.0 {
            Method::MellinBarnes
        } else {
            Method::Slater
        }
    }

    /// G(z) for real z ≥ 0.
    pub fn eval(&self, z: f64) -> Result<f64> {
        Ok(self.eval_scaled(z)?.value())
    }

    /// G(z) as mantissa·exp(scale) (no underflow).
    pub fn eval_scaled(&self, z: f64) -> Result<Scaled> {
        if !(z.is_finite()) || z < 0.0 {
            return Err(Error::param(
                "z",
                format!("Meijer G is evaluated for real z ≥ 0 only, got {z}"),
            ));
        }
        if z == 0.0 {
            if self.right_min > 0.0 {
                return Ok(Scaled {
                    mantissa: 0.0,
                    ln_scale: 0.0,
                });
            }
            return Err(Error::param(
                "z",
                "z = 0 is supported only where G vanishes there (all of b_1…b_m > 0)",
            ));
        }
        let (p, q) = (self.a.len(), self.b.len());
        if p > q {
            let a2: Vec<f64> = self.b.iter().map(|x| 1.0 - x).collect();
            let b2: Vec<f64> = self.a.iter().map(|x| 1.0 - x).collect();
            return MeijerG::new(self.n, self.m, &a2, &b2)?.eval_scaled(1.0 / z);
        }
        if self.c_star() > 0.0 {
            self.eval_mellin_barnes(z)
        } else if p < q || z < 1.0 {
            let v = slater(self.m, self.n, &self.a, &self.b, z)?;
            Ok(to_scaled(v))
        } else {
            Err(Error::Numerical(format!(
                "G^{{{},{}}}_{{{},{}}} at z = {z} ≥ 1 with c* ≤ 0 is not supported",
                self.m, self.n, p, q
            )))
        }
    }

    /// Order of the pole of the integrand at real s: (left count, right count, order).
    fn pole_order(&self, s: f64) -> (i32, i32, i32) {
        let (m, n) = (self.m, self.n);
        let left = self.a[..n]
            .iter()
            .filter(|&&a| is_nonneg_int(a - 1.0 - s))
            .count() as i32;
        let right = self.b[..m]
            .iter()
            .filter(|&&b| is_nonneg_int(s - b))
            .count() as i32;
        let zeros = self.b[m..]
            .iter()
            .filter(|&&b| is_nonneg_int(b - 1.0 - s))
            .count() as i32
            + self.a[n..]
                .iter()
                .filter(|&&a| is_nonneg_int(s - a))
                .count() as i32;
        (left, right, left + right - zeros)
    }

    /// Number of steps after which a family's pole order is constant.
    fn stable_steps(&self, start: f64, leftward: bool) -> usize {
        let all: Vec<f64> = self
            .a
            .iter()
            .map(|&a| a - 1.0)
            .chain(self.a.iter().copied())
            .chain(self.b.iter().copied())
            .chain(self.b.iter().map(|&b| b - 1.0))
            .collect();
        let ext = if leftward {
            all.iter().fold(f64::INFINITY, |x, &y| x.min(y))
        } else {
            all.iter().fold(f64::NEG_INFINITY, |x, &y| x.max(y))
        };
        let span = if leftward { start - ext } else { ext - start };
        (span.max(0.0).ceil() as usize + 2).min(100_000)
    }

    /// Largest true left pole and smallest true right pole.
    fn pole_bounds(&self) -> Result<(f64, f64)> {
        let mut left_max = f64::NEG_INFINITY;
        for j in 0..self.n {
            let x0 = self.a[j] - 1.0;
            let kmax = self.stable_steps(x0, true);
            for k in 0..=kmax {
                let s = x0 - k as f64;
                if s <= left_max {
                    break;
                }
                let (l, r, o) = self.pole_order(s);
                if o > 0 {
                    if r > 0 && l > 0 {
                        return Err(Error::param(
                            "a/b",
                            format!("a left and a right pole of the integrand coincide at s = {s}: G is undefined (some a_k − b_j, k ≤ n, j ≤ m, is a positive integer)"),
                        ));
                    }
                    left_max = left_max.max(s);
                    break;
                }
            }
        }
        let mut right_min = f64::INFINITY;
        for j in 0..self.m {
            let x0 = self.b[j];
            let kmax = self.stable_steps(x0, false);
            for k in 0..=kmax {
                let s = x0 + k as f64;
                if s >= right_min {
                    break;
                }
                let (l, r, o) = self.pole_order(s);
                if o > 0 {
                    if r > 0 && l > 0 {
                        return Err(Error::param(
                            "a/b",
                            format!("a left and a right pole of the integrand coincide at s = {s}: G is undefined"),
                        ));
                    }
                    right_min = right_min.min(s);
                    break;
                }
            }
        }
        Ok((left_max, right_min))
    }

    /// True poles strictly between lo and hi, with their side (true = left family).
    fn poles_between(&self, lo: f64, hi: f64) -> Result<Vec<(f64, bool)>> {
        let mut out: Vec<(f64, bool)> = Vec::new();
        let push = |s: f64, left: bool, out: &mut Vec<(f64, bool)>| {
            if !out.iter().any(|&(x, _)| (x - s).abs() <= int_tol(s)) {
                out.push((s, left));
            }
        };
        for j in 0..self.n {
            let mut s = self.a[j] - 1.0;
            while s > lo {
                if s < hi {
                    let (l, r, o) = self.pole_order(s);
                    if o > 0 {
                        if l > 0 && r > 0 {
                            return Err(Error::param("a/b", "coincident left and right poles"));
                        }
                        push(s, true, &mut out);
                    }
                }
                s -= 1.0;
                if out.len() > 10_000 {
                    return Err(Error::Numerical("too many poles to correct".into()));
                }
            }
        }
        for j in 0..self.m {
            let mut s = self.b[j];
            while s < hi {
                if s > lo {
                    let (l, r, o) = self.pole_order(s);
                    if o > 0 {
                        if l > 0 && r > 0 {
                            return Err(Error::param("a/b", "coincident left and right poles"));
                        }
                        push(s, false, &mut out);
                    }
                }
                s += 1.0;
                if out.len() > 10_000 {
                    return Err(Error::Numerical("too many poles to correct".into()));
                }
            }
        }
        out.sort_by(|x, y| x.0.partial_cmp(&y.0).unwrap_or(std::cmp::Ordering::Equal));
        Ok(out)
    }

    /// ln of the integrand without z^s (any branch).
    fn ln_integrand(&self, s: C64) -> C64 {
        let mut acc = C64::new(0.0, 0.0);
        for &al in &self.plus_num {
            acc += ln_gamma_complex(s + al);
        }
        for &al in &self.plus_den {
            acc -= ln_gamma_complex(s + al);
        }
        for &be in &self.minus_num {
            acc += ln_gamma_complex(C64::new(be, 0.0) - s);
        }
        for &be in &self.minus_den {
            acc -= ln_gamma_complex(C64::new(be, 0.0) - s);
        }
        for &c in &self.lin_plus_num {
            acc += (s + c).ln();
        }
        for &c in &self.lin_plus_den {
            acc -= (s + c).ln();
        }
        for &c in &self.lin_minus_num {
            acc += (C64::new(c, 0.0) - s).ln();
        }
        for &c in &self.lin_minus_den {
            acc -= (C64::new(c, 0.0) - s).ln();
        }
        acc
    }

    /// Mellin–Barnes evaluation (c* > 0).
    fn eval_mellin_barnes(&self, z: f64) -> Result<Scaled> {
        let lnz = z.ln();
        let phi = |sig: f64| -> f64 {
            let v = self.ln_integrand(C64::new(sig, 1.0)).re + sig * lnz;
            if v.is_nan() {
                f64::INFINITY
            } else {
                v
            }
        };
        let (lo, hi) = (self.left_max, self.right_min);
        let mut corrections: Vec<(f64, bool)> = Vec::new();
        let sigma = if lo < hi {
            choose_sigma(&phi, lo, hi, lnz)
        } else {
            // Interleaved true poles: line in the widest gap between rightmost-left and
            // leftmost-right region, then residue corrections.
            let poles = self.poles_between(hi - 1.0, lo + 1.0)?;
            let mut best = (0.0, hi - 0.5);
            for w in poles.windows(2) {
                let gap = w[1].0 - w[0].0;
                if gap > best.0 {
                    best = (gap, 0.5 * (w[0].0 + w[1].0));
                }
            }
            let sigma = best.1;
            corrections.extend(
                poles
                    .iter()
                    .copied()
                    .filter(|&(s, left)| (left && s > sigma) || (!left && s < sigma)),
            );
            sigma
        };
        // Reference scale.
        let mut ln_ref = f64::NEG_INFINITY;
        for &t in &[0.05, 0.5, 1.0, 2.0] {
            let v = self.ln_integrand(C64::new(sigma, t)).re + sigma * lnz;
            if v.is_finite() {
                ln_ref = ln_ref.max(v);
            }
        }
        if !ln_ref.is_finite() {
            return Err(Error::Numerical(
                "Meijer G integrand is not finite on the contour".into(),
            ));
        }
        let integrand = |t: f64| -> f64 {
            let s = C64::new(sigma, t);
            let l = self.ln_integrand(s) + s * lnz - ln_ref;
            if l.re < -745.0 {
                0.0
            } else {
                l.exp().re
            }
        };
        // Truncation point; breakpoints at multiples of the distance to the nearest pole.
        let thresh = (1e-18f64).ln();
        let mut t = 0.5;
        let mut prev = f64::INFINITY;
        let mut breaks = Vec::new();
        let dpole = (sigma - lo).abs().min((hi - sigma).abs());
        let mut tb = dpole;
        while tb < 0.5 {
            breaks.push(tb);
            tb *= 3.0;
        }
        loop {
            let v = self.ln_integrand(C64::new(sigma, t)).re + sigma * lnz - ln_ref;
            if (v < thresh && v < prev) || t > 1e6 {
                break;
            }
            breaks.push(t);
            prev = v;
            t *= 2.0;
        }
        if t > 1e6 {
            return Err(Error::Numerical("Meijer G integrand does not decay".into()));
        }
        let tol = QuadTol {
            abs: 0.0,
            rel: 1e-13,
            rel_abs: 1e-13,
            max_panels: 1000,
        };
        let r = integrate_with(integrand, 0.0, t, &breaks, tol)?;
        let mut total = r.value / PI;
        // Residue corrections.
        if !corrections.is_empty() {
            let all = self.poles_between(
                corrections.iter().fold(f64::INFINITY, |x, p| x.min(p.0)) - 2.0,
                corrections
                    .iter()
                    .fold(f64::NEG_INFINITY, |x, p| x.max(p.0))
                    + 2.0,
            )?;
            for &(p, left) in &corrections {
                let mut dmin = (p - sigma).abs();
                for &(q, _) in &all {
                    if (q - p).abs() > int_tol(p) {
                        dmin = dmin.min((q - p).abs());
                    }
                }
                let rho = 0.45 * dmin.min(1.0);
                let res = self.residue(p, rho, lnz, ln_ref);
                if left {
                    total += res;
                } else {
                    total -= res;
                }
            }
        }
        Ok(to_scaled_ln(total, ln_ref))
    }

    /// Residue of I(s) z^s at a pole p (times exp(−ln_ref)) by a circle integral of radius rho.
    fn residue(&self, p: f64, rho: f64, lnz: f64, ln_ref: f64) -> f64 {
        const N: usize = 64;
        let mut acc = C64::new(0.0, 0.0);
        for k in 0..N {
            let th = 2.0 * PI * (k as f64 + 0.5) / N as f64;
            let e = C64::new(th.cos(), th.sin());
            let s = C64::new(p, 0.0) + e * rho;
            let l = self.ln_integrand(s) + s * lnz - ln_ref;
            acc += e * rho * l.exp();
        }
        (acc / N as f64).re
    }
}

/// Chooses σ in (lo, hi) at the saddle of |I(σ + i)|. The line keeps a distance δ from the
/// bounding poles with δ = 1/|ln z| (clamped to [0.02, 0.5]): then the factor |z^σ| on the line
/// exceeds its value at the pole by at most e, so no digits are lost to cancellation when the
/// saddle lies beyond the pole (z → 0 or z → ∞).
fn choose_sigma<F: Fn(f64) -> f64>(phi: &F, lo: f64, hi: f64, lnz: f64) -> f64 {
    use super::solve::minimize;
    let delta = (1.0 / lnz.abs().max(1e-300)).clamp(0.02, 0.5);
    let (a, b) = if lo.is_finite() && hi.is_finite() {
        let w = hi - lo;
        let d = (0.25 * w).min(delta);
        (lo + d, hi - d)
    } else if lo.is_finite() {
        // Search rightwards from lo + δ.
        let a = lo + delta;
        (a, expand(phi, a, 1.0))
    } else if hi.is_finite() {
        let b = hi - delta;
        (expand(phi, b, -1.0), b)
    } else {
        let l = expand(phi, 0.0, -1.0);
        let r = expand(phi, 0.0, 1.0);
        (l, r)
    };
    if a >= b {
        return 0.5 * (a + b);
    }
    let (x, _) = minimize(phi, a, b, 1e-3 * (b - a).min(1.0));
    x
}

/// Walks from x0 in direction dir with doubling steps until phi increases; returns the far end.
fn expand<F: Fn(f64) -> f64>(phi: &F, x0: f64, dir: f64) -> f64 {
    let mut step = 1.0;
    let mut x = x0;
    let mut fx = phi(x);
    for _ in 0..60 {
        let xn = x + dir * step;
        let fxn = phi(xn);
        if fxn > fx {
            return xn;
        }
        x = xn;
        fx = fxn;
        step *= 2.0;
    }
    x
}

/// Replaces numerator/denominator gamma pairs Γ(x+k)/Γ(x) (same sign of s, integer k with
/// |k| ≤ 64) by the linear factors of the Pochhammer symbol.
fn cancel_pairs(
    num: &mut Vec<f64>,
    den: &mut Vec<f64>,
    lin_num: &mut Vec<f64>,
    lin_den: &mut Vec<f64>,
) {
    let mut i = 0;
    while i < num.len() {
        let mut matched = None;
        for (j, &d) in den.iter().enumerate() {
            if let Some(k) = as_integer(num[i] - d) {
                if k.abs() <= 64 {
                    matched = Some((j, k));
                    break;
                }
            }
        }
        if let Some((j, k)) = matched {
            let x_num = num[i];
            let x_den = den[j];
            if k >= 0 {
                // Γ(x_den + k ± s)/Γ(x_den ± s) = Π_{i<k} (x_den + i ± s)
                for t in 0..k {
                    lin_num.push(x_den + t as f64);
                }
            } else {
                for t in 0..(-k) {
                    lin_den.push(x_num + t as f64);
                }
            }
            num.swap_remove(i);
            den.swap_remove(j);
        } else {
            i += 1;
        }
    }
}

fn to_scaled(v: f64) -> Scaled {
    if v == 0.0 {
        Scaled {
            mantissa: 0.0,
            ln_scale: 0.0,
        }
    } else {
        Scaled {
            mantissa: v.signum(),
            ln_scale: v.abs().ln(),
        }
    }
}

fn to_scaled_ln(v: f64, ln_scale: f64) -> Scaled {
    if v == 0.0 {
        Scaled {
            mantissa: 0.0,
            ln_scale: 0.0,
        }
    } else {
        Scaled {
            mantissa: v.signum(),
            ln_scale: v.abs().ln() + ln_scale,
        }
    }
}

/// G^{m,n}_{p,q}(z | a; b) for real parameters and z ≥ 0 (see the module docs for the method).
pub fn meijer_g(m: usize, n: usize, a: &[f64], b: &[f64], z: f64) -> Result<f64> {
    MeijerG::new(m, n, a, b)?.eval(z)
}

/// Slater's series for G (p ≤ q; for p = q only z < 1), requiring b_1…b_m pairwise
/// non-integer-spaced. Errors when the series is degenerate or loses more than 8 digits to
/// cancellation.
pub fn meijer_g_slater(m: usize, n: usize, a: &[f64], b: &[f64], z: f64) -> Result<f64> {
    MeijerG::new(m, n, a, b)?; // validation
    slater(m, n, a, b, z)
}

fn slater(m: usize, n: usize, a: &[f64], b: &[f64], z: f64) -> Result<f64> {
    let (p, q) = (a.len(), b.len());
    if p > q || (p == q && z >= 1.0) {
        return Err(Error::Numerical(
            "Slater series needs p < q, or p = q and z < 1".into(),
        ));
    }
    if z == 0.0 {
        return Err(Error::Numerical("Slater series at z = 0".into()));
    }
    let sign_x = if (p + m + n).is_multiple_of(2) {
        1.0
    } else {
        -1.0
    }; // (−1)^{p−m−n}
    let x = sign_x * z;
    let mut total = 0.0;
    let mut scale = 0.0f64;
    for h in 0..m {
        let bh = b[h];
        let mut coef = 1.0;
        for (j, &bj) in b.iter().enumerate().take(m) {
            if j != h {
                if as_integer(bj - bh).is_some() {
                    return Err(Error::Numerical(format!(
                        "Slater series is degenerate: b_{} − b_{} = {} is an integer",
                        j + 1,
                        h + 1,
                        bj - bh
                    )));
                }
                coef *= gamma(bj - bh);
            }
        }
        for &aj in &a[..n] {
            let arg = 1.0 + bh - aj;
            if let Some(k) = as_integer(arg) {
                if k <= 0 {
                    return Err(Error::Numerical(
                        "Slater series: pole in Γ(1 + b_h − a_j)".into(),
                    ));
                }
            }
            coef *= gamma(arg);
        }
        for &bj in &b[m..] {
            coef *= rgamma(1.0 + bh - bj);
        }
        for &aj in &a[n..] {
            coef *= rgamma(aj - bh);
        }
        if coef == 0.0 {
            continue;
        }
        let num: Vec<f64> = a.iter().map(|&aj| 1.0 + bh - aj).collect();
        let den: Vec<f64> = b
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != h)
            .map(|(_, &bj)| 1.0 + bh - bj)
            .collect();
        for &d in &den {
            if let Some(k) = as_integer(d) {
                if k <= 0 {
                    return Err(Error::Numerical(
                        "Slater series: non-positive integer lower parameter".into(),
                    ));
                }
            }
        }
        let (f, maxterm) = hyper_pfq(&num, &den, x)?;
        let term = coef * z.powf(bh) * f;
        scale = scale.max((coef * z.powf(bh)).abs() * maxterm);
        total += term;
    }
    if total != 0.0 && scale / total.abs() > 1e8 {
        return Err(Error::Numerical(format!(
            "Slater series lost {:.0} digits to cancellation at z = {z}",
            (scale / total.abs()).log10()
        )));
    }
    Ok(total)
}

/// pFq(num; den; x) by direct summation; returns (sum, max |term|).
fn hyper_pfq(num: &[f64], den: &[f64], x: f64) -> Result<(f64, f64)> {
    let mut term = 1.0f64;
    let mut sum = 1.0f64;
    let mut maxterm = 1.0f64;
    let mut small = 0;
    for k in 0..100_000usize {
        let kf = k as f64;
        let mut r = x / (kf + 1.0);
        for &a in num {
            r *= a + kf;
        }
        for &b in den {
            r /= b + kf;
        }
        term *= r;
        if term == 0.0 {
            return Ok((sum, maxterm));
        }
        sum += term;
        maxterm = maxterm.max(term.abs());
        if !sum.is_finite() {
            return Err(Error::Numerical("hypergeometric series overflow".into()));
        }
        if term.abs() <= 1e-17 * sum.abs() {
            small += 1;
            if small >= 3 {
                return Ok((sum, maxterm));
            }
        } else {
            small = 0;
        }
    }
    Err(Error::Numerical(
        "hypergeometric series did not converge".into(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_case() {
        for &z in &[0.01, 0.5, 1.0, 3.0, 10.0, 50.0] {
            for &b in &[0.0, 0.3, 1.0, 2.5] {
                let v = meijer_g(1, 0, &[], &[b], z).unwrap();
                let e = z.powf(b) * (-z).exp();
                assert!((v - e).abs() <= 1e-13 * e, "z={z} b={b}: {v} vs {e}");
            }
        }
    }

    #[test]
    fn interleaved_poles() {
        // G^{1,1}_{1,1}(z | a; b) = Γ(1 − a + b) z^b (1 + z)^{a − b − 1}; a = 2.5, b = 0.3 puts
        // left poles 1.5, 0.5 to the right of the right pole 0.3.
        let (a, b) = (2.5, 0.3);
        for &z in &[0.2, 1.0, 4.0] {
            let v = meijer_g(1, 1, &[a], &[b], z).unwrap();
            let e = gamma(1.0 - a + b) * z.powf(b) * (1.0 + z).powf(a - b - 1.0);
            assert!((v - e).abs() <= 1e-12 * e.abs(), "z={z}: {v} vs {e}");
        }
    }
}
