//! Special functions: the gamma function (real and complex), the regularized incomplete gamma
//! functions with logarithmic forms for far tails, and their inverses.
//!
//! Accuracy (measured against mpmath at 30 digits, see `tests/analytic_special.rs`):
//! * [`ln_gamma`] and [`ln_gamma_complex`]: absolute error ≲ 4e-15 × max(1, |ln Γ|).
//! * [`gamma_p`], [`gamma_q`]: relative error ≲ 1e-13 for shapes 1e-2 … 1e4; for shapes
//!   1e4 … 1e300 ≲ 1e-15 (against a 50-digit quadrature, `tests/analytic_special.rs`).
//! * [`ln_gamma_q`]: relative error of the logarithm ≲ 1e-14 even where Q underflows (e.g.
//!   ln Q(5, 6858.7) = −6826.55…).
//!
//! Methods: Stirling's series with upward recurrence and reflection for ln Γ; for P and Q the
//! power series (x < a + 1) or Lentz's continued fraction (x ≥ a + 1), both multiplied by the
//! prefactor xᵃ e⁻ˣ / Γ(a + 1) computed as exp(a·log1pmx((x − a)/a) − Stirling correction) so
//! that large shapes keep their accuracy (Temme's form of the prefactor). For shapes ≥ 1e4 near
//! the transition (0.3 ≲ x/a ≲ 2.2), where the series and the fraction need ~9√a terms,
//! Temme's uniform asymptotic expansion with four terms (DLMF 8.12.3–8.12.13).

use num_complex::Complex;
use std::f64::consts::PI;

/// ½ ln(2π).
const HALF_LN_2PI: f64 = 0.918_938_533_204_672_8;

/// Bernoulli-number coefficients B_{2k} / (2k (2k − 1)) of Stirling's series, k = 1…10.
const STIRLING: [f64; 10] = [
    1.0 / 12.0,
    -1.0 / 360.0,
    1.0 / 1260.0,
    -1.0 / 1680.0,
    1.0 / 1188.0,
    -691.0 / 360_360.0,
    1.0 / 156.0,
    -3617.0 / 122_400.0,
    43_867.0 / 244_188.0,
    -174_611.0 / 125_400.0,
];

/// Threshold of |z| above which Stirling's series is used directly (10 terms: error < 1e-17).
const STIRLING_MIN: f64 = 12.0;

/// sin(πx) with exact argument reduction (zero at the integers).
pub fn sin_pi(x: f64) -> f64 {
    let r = x - 2.0 * (x / 2.0).round(); // r in [-1, 1]
    if r.abs() <= 0.25 {
        (PI * r).sin()
    } else if r > 0.75 {
        (PI * (1.0 - r)).sin()
    } else if r < -0.75 {
        -(PI * (1.0 + r)).sin()
    } else if r > 0.0 {
        (PI * (0.5 - r)).cos()
    } else {
        -(PI * (0.5 + r)).cos()
    }
}

/// Stirling correction ln Γ(x) − [(x − ½) ln x − x + ½ ln 2π] for x ≥ [`STIRLING_MIN`].
fn stirling_tail(x: f64) -> f64 {
    let z2 = 1.0 / (x * x);
    let mut s = 0.0;
    for c in STIRLING.iter().rev() {
        s = s * z2 + c;
    }
    s / x
}

/// ln |Γ(x)| for real x (+∞ at the poles x = 0, −1, −2, …).
pub fn ln_gamma(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x <= 0.0 && x == x.floor() {
        return f64::INFINITY;
    }
    if x < 0.5 {
        // Reflection: Γ(x) Γ(1 − x) = π / sin(πx).
        return (PI / sin_pi(x).abs()).ln() - ln_gamma(1.0 - x);
    }
    if x >= STIRLING_MIN {
        return (x - 0.5) * x.ln() - x + HALF_LN_2PI + stirling_tail(x);
    }
    if x < 1.0 {
        return ln_gamma_1p(x) - x.ln();
    }
    // x = 1 + f + n with f in [0, 1): Γ(x) = Γ(1 + f) (f + 1)(f + 2)…(f + n).
    let n = x.floor() as i64 - 1;
    let f = x - 1.0 - n as f64;
    let mut prod = 1.0;
    for k in 1..=n {
        prod *= f + k as f64;
    }
    ln_gamma_1p(f) + prod.ln()
}

/// Chebyshev coefficients (on f ∈ [0, 1], t = 2f − 1) of h(f) = ln Γ(1 + f)/(f (f − 1)),
/// computed with mpmath at 40 digits.
#[allow(clippy::excessive_precision)] // mpmath digits, kept as generated
const LNGAMMA1P_CHEB: [f64; 22] = [
    0.491_415_393_029_387_127_48,
    -0.076_114_161_670_435_843_041,
    0.008_432_324_965_932_777_958_8,
    -0.001_079_493_726_328_608_151_1,
    0.000_149_007_480_036_929_645_05,
    -0.000_021_512_399_888_556_785_352,
    3.197_932_986_086_218_644_9e-6,
    -4.851_693_012_139_926_191_1e-7,
    7.471_487_821_163_159_759_1e-8,
    -1.163_829_670_017_051_855e-8,
    1.829_400_437_118_667_959_5e-9,
    -2.896_918_060_712_960_642_9e-10,
    4.615_701_406_209_090_099_8e-11,
    -7.392_810_230_497_982_456_1e-12,
    1.189_428_000_833_308_556_9e-12,
    -1.921_206_867_652_280_446e-13,
    3.113_975_526_387_164_004e-14,
    -5.062_843_298_448_611_240_7e-15,
    8.254_150_281_631_142_256_3e-16,
    -1.349_057_898_757_472_236_5e-16,
    2.209_876_116_781_899_990_8e-17,
    -3.627_412_954_880_710_287_3e-18,
];

/// ln Γ(1 + f) for f ∈ [0, 1], relative accuracy ~1e-16 (also near the zeros f = 0, 1).
fn ln_gamma_1p(f: f64) -> f64 {
    let t = 2.0 * f - 1.0;
    let (mut b1, mut b2) = (0.0, 0.0);
    for &c in LNGAMMA1P_CHEB.iter().skip(1).rev() {
        let b0 = 2.0 * t * b1 - b2 + c;
        b2 = b1;
        b1 = b0;
    }
    let h = t * b1 - b2 + LNGAMMA1P_CHEB[0];
    f * (f - 1.0) * h
}

/// Γ(x) for real x (signed; ±∞ at the poles, overflow to ±∞ beyond x ≈ 171.6).
pub fn gamma(x: f64) -> f64 {
    if x <= 0.0 && x == x.floor() {
        return f64::NAN;
    }
    let s = gamma_sign(x);
    s * ln_gamma(x).exp()
}

/// 1/Γ(x) for real x (zero at the poles of Γ).
pub fn rgamma(x: f64) -> f64 {
    if x <= 0.0 && x == x.floor() {
        return 0.0;
    }
    gamma_sign(x) * (-ln_gamma(x)).exp()
}

/// Sign of Γ(x) (+1 for x > 0; alternating on the negative intervals).
pub fn gamma_sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else {
        // On (−k−1, −k) the sign is (−1)^(k+1).
        let k = (-x).floor() as i64;
        if k % 2 == 0 {
            -1.0
        } else {
            1.0
        }
    }
}

/// A complex logarithm of Γ(z): exp of the result is Γ(z) (the branch of the imaginary part is
/// not the principal one of ln Γ; only the exponential is meaningful). −∞ real part at the poles.
pub fn ln_gamma_complex(z: Complex<f64>) -> Complex<f64> {
    if z.re < 0.5 {
        // Reflection: ln Γ(z) = ln π − ln sin(πz) − ln Γ(1 − z).
        return Complex::new(PI.ln(), 0.0)
            - ln_sin_pi_complex(z)
            - ln_gamma_complex(Complex::new(1.0 - z.re, -z.im));
    }
    let mut w = z;
    let mut prod = Complex::new(1.0, 0.0);
    let mut shifted = false;
    while w.norm() < STIRLING_MIN {
        prod *= w;
        w.re += 1.0;
        shifted = true;
    }
    let inv = w.inv();
    let inv2 = inv * inv;
    let mut s = Complex::new(0.0, 0.0);
    for c in STIRLING.iter().rev() {
        s = s * inv2 + c;
    }
    let mut r = (w - 0.5) * w.ln() - w + HALF_LN_2PI + s * inv;
    if shifted {
        r -= prod.ln();
    }
    r
}

/// A logarithm of sin(πz), stable for large |Im z| (no overflow of sinh/cosh).
fn ln_sin_pi_complex(z: Complex<f64>) -> Complex<f64> {
    let x = z.re - 2.0 * (z.re / 2.0).round();
    let y = z.im;
    if y.abs() < 1.0 {
        let s = Complex::new(sin_pi(x) * (PI * y).cosh(), cos_pi(x) * (PI * y).sinh());
        return s.ln();
    }
    // w = π z; for Im w > 0: sin w = (i/2) e^{−iw} (1 − e^{2iw}); for Im w < 0:
    // sin w = −(i/2) e^{iw} (1 − e^{−2iw}).
    let w = Complex::new(PI * x, PI * y);
    let i = Complex::new(0.0, 1.0);
    if y > 0.0 {
        let e2 = (i * w * 2.0).exp();
        Complex::new(0.5f64.ln(), PI / 2.0) - i * w + (Complex::new(1.0, 0.0) - e2).ln()
    } else {
        let e2 = (-i * w * 2.0).exp();
        Complex::new(0.5f64.ln(), -PI / 2.0) + i * w + (Complex::new(1.0, 0.0) - e2).ln()
    }
}

/// cos(πx) with exact argument reduction.
fn cos_pi(x: f64) -> f64 {
    sin_pi(x + 0.5)
}

/// ln(1 + u) − u, accurate for small |u| (u > −1).
pub fn log1pmx(u: f64) -> f64 {
    if u.abs() < 0.25 {
        // −u²/2 + u³/3 − u⁴/4 + …
        let mut term = -u;
        let mut s = 0.0;
        let mut k = 2.0;
        loop {
            term *= -u;
            let t = term / k;
            s -= t;
            if t.abs() <= 1e-17 * s.abs() || k > 200.0 {
                break;
            }
            k += 1.0;
        }
        s
    } else {
        u.ln_1p() - u
    }
}

/// ln of the prefactor xᵃ e⁻ˣ / Γ(a + 1), accurate for large a (x > 0, a > 0).
fn ln_prefactor(a: f64, x: f64) -> f64 {
    if a < 10.0 {
        return a * x.ln() - x - ln_gamma(a + 1.0);
    }
    // a ln x − x − ln Γ(a+1) = a [ln(x/a) − (x/a − 1)] − ½ ln(2πa) − stirling_tail(a)
    // using ln Γ(a+1) = ln a + ln Γ(a) and Stirling for Γ(a).
    let u = (x - a) / a;
    let core = if u.abs() < 0.5 {
        a * log1pmx(u)
    } else {
        // ln(x/a) directly: 1 + u would lose the digits of x/a when x ≪ a.
        a * (x / a).ln() - (x - a)
    };
    core - 0.5 * (2.0 * PI * a).ln() - stirling_tail_any(a)
}

/// ln Γ(a) − [(a − ½) ln a − a + ½ ln 2π] for any a ≥ 10.
fn stirling_tail_any(a: f64) -> f64 {
    if a >= STIRLING_MIN {
        stirling_tail(a)
    } else {
        ln_gamma(a) - ((a - 0.5) * a.ln() - a + HALF_LN_2PI)
    }
}

/// Maximum number of terms of the series and the continued fraction.
const MAX_ITER: usize = 200_000;

/// Series Σ xⁿ / ((a+1)…(a+n)) (multiplied by the prefactor it gives P(a, x)).
fn p_series(a: f64, x: f64) -> f64 {
    let mut sum = 1.0;
    let mut term = 1.0;
    let mut ap = a;
    for _ in 0..MAX_ITER {
        ap += 1.0;
        term *= x / ap;
        sum += term;
        if term < sum * 1e-17 {
            break;
        }
    }
    sum
}

/// Continued fraction for Q(a, x)·Γ(a)·eˣ·x⁻ᵃ (modified Lentz), x ≥ a + 1.
fn q_cf(a: f64, x: f64) -> f64 {
    q_cf_counted(a, x).0
}

/// [`q_cf`] and the number of terms it took.
fn q_cf_counted(a: f64, x: f64) -> (f64, usize) {
    let tiny = 1e-300;
    let mut terms = MAX_ITER;
    let mut b = x + 1.0 - a;
    let mut c = 1.0 / tiny;
    let mut d = 1.0 / b;
    let mut h = d;
    for i in 1..MAX_ITER {
        let an = -(i as f64) * (i as f64 - a);
        b += 2.0;
        d = an * d + b;
        if d.abs() < tiny {
            d = tiny;
        }
        c = b + an / c;
        if c.abs() < tiny {
            c = tiny;
        }
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        // Within two ulps of 1: `1e-16` (below half an ulp above 1) demanded exactly 1, which
        // rounding may never give (x ≫ a: `d·c` alternates 1 − 2⁻⁵³ and 1), so the loop ran
        // all MAX_ITER iterations (~10 ms per call; `fit` on data ~1e300 took seconds).
        if (del - 1.0).abs() <= 2.0 * f64::EPSILON {
            terms = i;
            break;
        }
    }
    (h, terms)
}

/// Shapes from which P and Q near the transition x ≈ a come from Temme's uniform expansion
/// ([`temme_ln_pq`]). There the series and the continued fraction need ~9√a terms (at a = 1e10
/// more than [`MAX_ITER`]: they returned wrong values), and the expansion's first omitted term,
/// c₄(η)/a⁴, is below 1e-19.
const TEMME_MIN_SHAPE: f64 = 1e4;

/// Largest ½η² = λ − 1 − ln λ (λ = x/a) for which the expansion is used: |η| ≤ 1, i.e.
/// 0.30 ≲ λ ≲ 2.2, inside the radius 2√π of the Maclaurin series of the c_k. Beyond, the
/// power series (λ < 0.3: ratio < 0.3 per term) or the continued fraction converge quickly.
const TEMME_MAX_HALF_ETA2: f64 = 0.5;

/// Maclaurin coefficients in η of Temme's c₀ … c₃ (DLMF 8.12.9–8.12.12), computed exactly in
/// rational arithmetic from λ − 1 = η + η²/3 + η³/36 − … (DLMF 8.12.13) and the recurrence
/// c_k = c′_{k−1}/η + (−1)^k g_k/(λ − 1), g = 1, 1/12, 1/288, −139/51840, then rounded
/// (`scripts/temme_coefficients.py`). At |η| ≤ 1 the terms left out are below 1e-18 of c₀ (and
/// c_k is divided by a^k ≥ 1e4k).
const TEMME_C: [&[f64]; 4] = [
    &[
        -0.3333333333333333,
        0.08333333333333333,
        -0.014814814814814815,
        0.0011574074074074073,
        0.0003527336860670194,
        -0.0001787551440329218,
        3.919263178522438e-05,
        -2.185448510679992e-06,
        -1.85406221071516e-06,
        8.296711340953087e-07,
        -1.7665952736826078e-07,
        6.707853543401498e-09,
        1.0261809784240309e-08,
        -4.382036018453353e-09,
        9.14769958223679e-10,
        -2.5514193994946248e-11,
        -5.830772132550426e-11,
        2.4361948020667415e-11,
        -5.0276692801141755e-12,
        1.1004392031956135e-13,
        3.371763262400985e-13,
        -1.392388722418162e-13,
        2.8534893807047445e-14,
        -5.139111834242572e-16,
        -1.9752288294349442e-15,
        8.099521156704561e-16,
        -1.6522531216398162e-16,
        2.5305430097478883e-18,
        1.1686939738559576e-17,
        -4.770037049820485e-18,
        9.699126059056237e-19,
        -1.2932565538038175e-20,
    ],
    &[
        -0.001851851851851852,
        -0.003472222222222222,
        0.0026455026455026454,
        -0.0009902263374485596,
        0.00020576131687242798,
        -4.018775720164609e-07,
        -1.8098550334489977e-05,
        7.64916091608111e-06,
        -1.6120900894563446e-06,
        4.647127802807434e-09,
        1.378633446915721e-07,
        -5.752545603517705e-08,
        1.1951628599778148e-08,
        -1.7543241719747647e-11,
        -1.0091543710600413e-09,
        4.162792991842583e-10,
        -8.56390702649298e-11,
        6.067215101604758e-14,
        7.1624989648114856e-12,
        -2.933186643771437e-12,
        5.996696365683689e-13,
        -2.1671786527323313e-16,
        -4.978339972369262e-14,
        2.0291628823713425e-14,
    ],
    &[
        0.004133597883597883,
        -0.0026813271604938273,
        0.0007716049382716049,
        2.0093878600823047e-06,
        -0.0001073665322636516,
        5.2923448829120125e-05,
        -1.2760635188618728e-05,
        3.423578734096138e-08,
        1.3721957309062934e-06,
        -6.298992138380055e-07,
        1.4280614206064242e-07,
        -2.0477098421990866e-10,
        -1.409252991086752e-08,
        6.228974084922022e-09,
        -1.3670488396617114e-09,
        9.428356159014678e-13,
    ],
    &[
        0.0006494341563786008,
        0.00022947209362139917,
        -0.0004691894943952557,
        0.00026772063206283885,
        -7.561801671883977e-05,
        -2.396505113867297e-07,
        1.1082654115347302e-05,
        -5.6749528269915965e-06,
    ],
];

/// ln(½ erfc(√t)) + t for t ≥ 0, from ½ erfc(√t) = ½ Q(½, t), with the prefactor's −t left
/// out where the continued fraction is used (no cancellation for huge t).
fn ln_half_erfc_scaled(t: f64) -> f64 {
    if t < 1.5 {
        -std::f64::consts::LN_2 + ln_gamma_pq(0.5, t).1 + t
    } else {
        // ln Q(½, t) = ln_prefactor(½, t) + ln ½ + ln cf, ln_prefactor(½, t) = ½ ln t − t − ln Γ(3/2).
        -std::f64::consts::LN_2 + 0.5 * t.ln() - ln_gamma(1.5) - std::f64::consts::LN_2
            + q_cf(0.5, t).ln()
    }
}

/// ln P(a, x) and ln Q(a, x) by Temme's uniform asymptotic expansion (DLMF 8.12.3–8.12.7),
/// for `a` ≥ [`TEMME_MIN_SHAPE`] and `half_eta2` = ½η² = −log1pmx(μ) ≤ [`TEMME_MAX_HALF_ETA2`]
/// with μ = (x − a)/a:
///
/// Q = ½ erfc(y) + S,  P = ½ erfc(−y) − S,  S = e^{−y²}/√(2πa) · Σₖ c_k(η) a^{−k},
///
/// y = η√(a/2), y² = a·½η². Here ½ erfc(|y|) = ½ Q(½, y²) (its logarithm stays finite far below
/// the smallest double), and Σ < 0 (c₀ ∈ [−0.41, −0.25] for |η| ≤ 1), so the tail that is the
/// smaller one is ½ erfc(|y|) ∓ |S|, summed in logarithms without overflow or underflow.
fn temme_ln_pq(a: f64, mu: f64, half_eta2: f64) -> (f64, f64) {
    let eta = (2.0 * half_eta2).sqrt().copysign(mu);
    let poly = |c: &[f64]| c.iter().rev().fold(0.0, |acc, &v| acc * eta + v);
    let inv_a = 1.0 / a;
    let sum = poly(TEMME_C[0])
        + inv_a * (poly(TEMME_C[1]) + inv_a * (poly(TEMME_C[2]) + inv_a * poly(TEMME_C[3])));
    debug_assert!(sum < 0.0, "Temme sum {sum} at a = {a}, eta = {eta}");
    let y2 = a * half_eta2;
    // ln ½ erfc(|y|) and ln |S|, both without their common −y² (at a = 1e50 and x one ulp from
    // a, y² ≈ 2e18, whose ulp is 256: the difference of the two logarithms must not contain it).
    let ln_half_erfc = ln_half_erfc_scaled(y2);
    let ln_s = (-sum).ln() - 0.5 * (2.0 * PI * a).ln();
    let r = (ln_s - ln_half_erfc).exp();
    // The smaller tail: Q = ½ erfc(y) − |S| for x ≥ a, P = ½ erfc(−y) + |S| below.
    let small = -y2 + ln_half_erfc + if mu >= 0.0 { (-r).ln_1p() } else { r.ln_1p() };
    let v = small.exp();
    let other = if v < 0.5 {
        (-v).ln_1p()
    } else {
        (1.0 - v).ln()
    };
    if mu >= 0.0 {
        (other, small)
    } else {
        (small, other)
    }
}

/// Both ln P(a, x) and ln Q(a, x) (natural logarithms; −∞ for a zero).
///
/// `a > 0`, `x ≥ 0`. Each logarithm is accurate even when its value is far below the
/// smallest double.
pub fn ln_gamma_pq(a: f64, x: f64) -> (f64, f64) {
    if x <= 0.0 {
        return (f64::NEG_INFINITY, 0.0);
    }
    if x.is_infinite() {
        return (0.0, f64::NEG_INFINITY);
    }
    if a >= TEMME_MIN_SHAPE {
        let mu = (x - a) / a;
        let half_eta2 = -log1pmx(mu);
        if half_eta2 <= TEMME_MAX_HALF_ETA2 {
            return temme_ln_pq(a, mu, half_eta2);
        }
    }
    if x < a + 1.0 {
        // P(a,x) = xᵃ e⁻ˣ/Γ(a+1) · series.
        let lp = ln_prefactor(a, x) + p_series(a, x).ln();
        let p = lp.exp();
        let lq = if p < 0.5 {
            (-p).ln_1p()
        } else {
            (1.0 - p).ln()
        };
        (lp, lq)
    } else {
        // Q(a,x) = xᵃ e⁻ˣ/Γ(a) · cf = a · prefactor · cf.
        let lq = ln_prefactor(a, x) + a.ln() + q_cf(a, x).ln();
        let q = lq.exp();
        let lp = if q < 0.5 {
            (-q).ln_1p()
        } else {
            (1.0 - q).ln()
        };
        (lp, lq)
    }
}

/// Regularized lower incomplete gamma P(a, x) = γ(a, x)/Γ(a).
pub fn gamma_p(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x < a + 1.0 && a < TEMME_MIN_SHAPE {
        (ln_prefactor(a, x) + p_series(a, x).ln()).exp()
    } else {
        let (lp, lq) = ln_gamma_pq(a, x);
        if x < a {
            lp.exp()
        } else {
            -lq.exp_m1()
        }
    }
}

/// Regularized upper incomplete gamma Q(a, x) = Γ(a, x)/Γ(a), without 1 − P cancellation.
pub fn gamma_q(a: f64, x: f64) -> f64 {
    ln_gamma_pq(a, x).1.exp()
}

/// ln Q(a, x), finite far below the smallest double (the Eridanus tail).
pub fn ln_gamma_q(a: f64, x: f64) -> f64 {
    ln_gamma_pq(a, x).1
}

/// ln P(a, x).
pub fn ln_gamma_p(a: f64, x: f64) -> f64 {
    ln_gamma_pq(a, x).0
}

/// ln of the gamma density yᵃ⁻¹ e⁻ʸ / Γ(a) (the derivative of P(a, y) in y).
pub fn ln_gamma_density(a: f64, y: f64) -> f64 {
    if y <= 0.0 {
        return if a < 1.0 {
            f64::INFINITY
        } else if a == 1.0 {
            0.0
        } else {
            f64::NEG_INFINITY
        };
    }
    ln_prefactor(a, y) + a.ln() - y.ln()
}

/// Inverse of the regularized incomplete gamma in either tail: the y ≥ 0 with P(a, y) = p
/// (`upper = false`) or Q(a, y) = q (`upper = true`), the target given by its logarithm
/// `ln_target` (so q ≪ 1e-300 is fine). Halley iterations on the logarithm of the tail
/// probability from a Wilson–Hilferty / small-y start, safeguarded by bisection.
pub fn gamma_tail_inv(a: f64, ln_target: f64, upper: bool) -> f64 {
    if ln_target >= 0.0 {
        return if upper { 0.0 } else { f64::INFINITY };
    }
    if ln_target == f64::NEG_INFINITY {
        return if upper { f64::INFINITY } else { 0.0 };
    }
    let ln_tail = |y: f64| {
        let (lp, lq) = ln_gamma_pq(a, y);
        if upper {
            lq
        } else {
            lp
        }
    };
    // Initial guess.
    let lp_target = if upper {
        // p = 1 − q
        let q = ln_target.exp();
        (-q).ln_1p()
    } else {
        ln_target
    };
    let mut y = initial_guess(a, lp_target, ln_target, upper);
    if !(y.is_finite() && y > 0.0) {
        y = a.max(1e-300);
    }
    // Bracket [lo, hi] maintained from the monotonicity of the tail.
    let mut lo = 0.0f64;
    let mut hi = f64::INFINITY;
    for _ in 0..200 {
        let f = ln_tail(y) - ln_target; // increasing in y for P, decreasing for Q
        let increasing = !upper;
        if f == 0.0 {
            return y;
        }
        if (f > 0.0) == increasing {
            hi = hi.min(y);
        } else {
            lo = lo.max(y);
        }
        // d/dy ln T = ±density/T.
        let ln_dens = ln_gamma_density(a, y);
        let t = ln_tail(y);
        let g = (ln_dens - t).exp() * if increasing { 1.0 } else { -1.0 };
        // Second derivative of ln T: g·((a−1)/y − 1) − g².
        let h = g * ((a - 1.0) / y - 1.0) - g * g;
        let mut step = f / g;
        let corr = 1.0 - 0.5 * step * h / g;
        if corr.is_finite() && corr > 0.5 && corr < 2.0 {
            step /= corr;
        }
        let mut y_new = (y - step).clamp(0.125 * y, 8.0 * y);
        if !(y_new.is_finite()) || y_new <= lo || y_new >= hi {
            y_new = if hi.is_finite() {
                if lo > 0.0 {
                    0.5 * (lo + hi)
                } else {
                    hi * 0.5
                }
            } else {
                (y * 2.0).max(lo * 2.0)
            };
        }
        if (y_new - y).abs() <= 4.0 * f64::EPSILON * y_new.abs() {
            return y_new;
        }
        y = y_new;
    }
    y
}

/// Starting point for [`gamma_tail_inv`].
fn initial_guess(a: f64, ln_p: f64, ln_target: f64, upper: bool) -> f64 {
    // Small-y branch: P ≈ yᵃ/Γ(a+1)  ⇒  y ≈ (p Γ(a+1))^{1/a}.
    let y_small = ((ln_p + ln_gamma(a + 1.0)) / a).exp();
    if upper && ln_target < (0.5f64).ln() {
        let q = ln_target.exp();
        if ln_target < -600.0 || q == 0.0 {
            // Far tail: Q ≈ y^{a−1} e^{−y}/Γ(a); Newton on y − (a−1) ln y = −ln q − ln Γ(a).
            let rhs = -ln_target - ln_gamma(a);
            let mut y = (-ln_target + a).max(1.0);
            for _ in 0..50 {
                let g = y - (a - 1.0) * y.ln() - rhs;
                let d = 1.0 - (a - 1.0) / y;
                let yn = y - g / d;
                y = if yn > 0.0 { yn } else { 0.5 * y };
            }
            return y;
        }
        // Wilson–Hilferty with the upper normal quantile.
        let t = -normal_quantile(q);
        let w = 1.0 - 1.0 / (9.0 * a) + t / (3.0 * a.sqrt());
        let y = a * w * w * w;
        return if y > 0.0 { y } else { y_small };
    }
    if (ln_p < -5.0 && a < 10.0) || (a < 1.0 && ln_p < -1.0) {
        return y_small;
    }
    // Wilson–Hilferty: y ≈ a (1 − 1/(9a) + t/(3√a))³ with t the normal quantile of p.
    let p = ln_p.exp();
    let t = normal_quantile(p);
    let w = 1.0 - 1.0 / (9.0 * a) + t / (3.0 * a.sqrt());
    let y = a * w * w * w;
    if y > 0.0 {
        y
    } else {
        y_small
    }
}

/// Approximate standard normal quantile (Acklam's rational approximation, |error| < 1.2e-9;
/// used only as a starting point).
fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let p = p.clamp(1e-300, 1.0 - 1e-16);
    let plow = 0.02425;
    if p < plow {
        let q = (-2.0 * p.ln()).sqrt();
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    } else if p <= 1.0 - plow {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        let q = (-2.0 * (1.0 - p).ln()).sqrt();
        -(((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The continued fraction converges in a few terms for x ≫ a (it ran all 200,000 terms
    /// before: rounding kept `del` one ulp below 1), and still agrees with the asymptotic
    /// ln Q(a, x) = −x + (a − 1) ln x − ln Γ(a) + ln(1 + (a − 1)/x + …).
    #[test]
    fn q_continued_fraction_converges_for_huge_x() {
        for &(a, x) in &[
            (5.0, 1e30),
            (0.5, 3e298),
            (2.0, 1.5e308),
            (3.0, 1e8),
            (0.01, 1e15),
        ] {
            let (_, terms) = q_cf_counted(a, x);
            assert!(terms < 100, "a = {a}, x = {x}: {terms} terms");
            let lq = ln_gamma_q(a, x);
            let asym = -x + (a - 1.0) * x.ln() - ln_gamma(a) + ((a - 1.0) / x).ln_1p();
            assert!(
                (lq - asym).abs() <= 1e-15 * asym.abs(),
                "a = {a}, x = {x}: {lq} vs {asym}"
            );
        }
        // moderate arguments converge as before
        let (_, terms) = q_cf_counted(2.5, 4.0);
        assert!(terms < 100);
    }

    #[test]
    fn gamma_integers_and_half() {
        assert!((gamma(5.0) - 24.0).abs() < 24.0 * 1e-14);
        assert!((gamma(0.5) - PI.sqrt()).abs() < 1e-15);
        assert!((gamma(-0.5) + 2.0 * PI.sqrt()).abs() < 1e-14);
        assert_eq!(rgamma(-2.0), 0.0);
    }

    #[test]
    fn complex_matches_real() {
        for &x in &[0.1, 0.7, 1.5, 3.3, 11.9, 25.0, -2.5, -0.3] {
            let c = ln_gamma_complex(Complex::new(x, 0.0)).exp().re;
            assert!((c - gamma(x)).abs() < 1e-13 * gamma(x).abs(), "{x}");
        }
    }

    #[test]
    fn incomplete_gamma_simple() {
        // P(1, x) = 1 − e^{−x}
        for &x in &[1e-5, 0.3, 1.0, 5.0, 40.0] {
            let q = gamma_q(1.0, x);
            assert!((q - (-x).exp()).abs() < 2e-14 * (-x).exp());
            let p = gamma_p(1.0, x);
            assert!((p - (-(-x).exp_m1())).abs() < 1e-15);
        }
    }

    #[test]
    fn inverse_round_trip() {
        for &a in &[0.3, 1.0, 2.5, 5.0, 40.0, 1000.0] {
            for &p in &[1e-12, 1e-3, 0.1, 0.5, 0.9, 0.999] {
                let y = gamma_tail_inv(a, f64::ln(p), false);
                assert!((gamma_p(a, y) - p).abs() < 1e-12 * p, "a={a} p={p}");
                let y = gamma_tail_inv(a, f64::ln(p), true);
                assert!((gamma_q(a, y) - p).abs() < 1e-12 * p, "a={a} q={p}");
            }
            let y = gamma_tail_inv(a, -2000.0, true);
            assert!((ln_gamma_q(a, y) + 2000.0).abs() < 1e-10);
        }
    }
}
