//! Stereology: the distributions of the radii and areas of plane sections of Voronoi cells
//! modelled as spheres (the paper's section "Stereology").
//!
//! A plane hits a sphere of radius R with probability ∝ R, and cuts a disc of radius r with
//! density r/(R√(R² − r²)) on [0, R], so the section radii have the density (Blower et al. A7,
//! the paper's eq. fundamental, normalized by 1/⟨R⟩)
//!
//! ```text
//! f(r)  = (1/⟨R⟩) ∫_r^∞ F(R) r/√(R² − r²) dR  = (r/⟨R⟩) ∫_0^∞ F(r cosh u) du,
//! SF(r) = (1/⟨R⟩) ∫_r^∞ F(R) √(R² − r²) dR    = (r²/⟨R⟩) ∫_0^∞ F(r cosh u) sinh²u du,
//! DF(r) = (1/⟨R⟩) [∫_0^r F(R) R dR + ∫_0^∞ F(r cosh u) r² sinh u e^{−u} du],
//! E[r^k] = (1/⟨R⟩) √π Γ(k/2 + 1)/(2Γ(k/2 + 3/2)) E[R^{k+1}],
//! ```
//!
//! where the substitution R = r cosh u removes the endpoint singularity and
//! R − √(R² − r²) = r²/(R + √(R² − r²)) removes the cancellation of DF for small r. These are the
//! "quadrature route" ([`section_pdf_by_quadrature`] etc.) for any radius distribution F.
//!
//! With F the Ferenc–Neda radius density (PVT, d = 3, ρ = 1) or Kiang's with c = 2 (NPVT), the
//! integrals are Meijer G-functions (the "Meijer-G route"); the paper's forms are verified
//! here, with the corrected constants (NOTES errata 1, 2):
//!
//! * PVT, z = (100/9)π² r⁶, K = 1/⟨R⟩ = 1.6485657 (paper: 1.6485):
//!   f(r) = (2/3)K 3^{1/6}10^{1/3}π^{1/3} r G^{4,1}_{3,5}(z | 5/6; 1/6, 1/2 | 7/3, 2/3, 1/3, 0; 17/6),
//!   DF(r) = (K/90) 3^{5/6}10^{2/3}π^{−1/3} G^{4,2}_{4,6}(z | 1, 7/6; 1/2, 5/6 | 8/3, 1, 2/3, 1/3; 19/6, 0),
//!   and (derived here, tail-accurate) SF(r) = (K/90) 3^{5/6}10^{2/3}π^{−1/3}
//!   G^{4,1}_{3,5}(z | 7/6; 1/2, 5/6 | 8/3, 2/3, 1/3, 0; 19/6);
//! * f_A(A) = f(√(A/π))/(2√(πA)) = (K/3)3^{1/6}10^{1/3}π^{−2/3} G^{4,1}_{3,5}((100/9)A³/π | …),
//!   F_A(A) = DF(√(A/π)) with coefficient K/90 = 0.0183174 (paper: 0.018);
//! * NPVT (Kiang c = 2, b = 1), z = (16/9)π² r⁶, ⟨R⟩_K = 0.5862381:
//!   f(r) = (2/⟨R⟩_K) 3^{1/6}π^{1/3}2^{2/3} r G^{4,0}_{2,4}(z | —; 1/6, 1/2 | 4/3, 2/3, 1/3, 0; —)
//!   (paper: 3.4148 instead of 2/⟨R⟩_K = 3.411583),
//!   DF(r) = (1/(6⟨R⟩_K)) 3^{5/6}2^{1/3}π^{−1/3} G^{4,1}_{3,5}(z | 1; 1/2, 5/6 | 5/3, 1, 2/3, 1/3; 0)
//!   (paper: 0.2845 instead of 0.2842986), and (derived here)
//!   SF(r) = (1/(6⟨R⟩_K)) 3^{5/6}2^{1/3}π^{−1/3} G^{4,0}_{2,4}(z | —; 1/2, 5/6 | 5/3, 2/3, 1/3, 0; —).
//!
//! The SF forms follow from the DF integrand: Γ(s)/Γ(1+s) = 1/s = −Γ(−s)/Γ(1−s), so the
//! MB integral of DF on a line left of s = 0 (whose residue is the constant 1) is −SF.
//!
//! The supports are [0, ∞) (the paper's "0 ≤ r ≤ 1" is approximate; nothing is truncated).
//!
//! Speed: one Mellin–Barnes evaluation costs ~0.1–1 ms, so the distribution types below
//! evaluate through [`CurveTable`]s: piecewise Chebyshev interpolants of ln(f(r)/r),
//! ln(DF(r)/r²) and ln SF(r) on [0, r_max] (r_max = 4 for PVT, 5 for NPVT, where ln f < −1000),
//! built once per process from the Meijer-G route (relative error ≲ 1e-12, checked in tests);
//! beyond r_max the quadrature route is used.

use super::distribution::{Distribution1D, Moments};
use super::gamma_family::{FerencNedaRadius, KiangRadius, PowerGamma};
use super::meijer::{MeijerG, Scaled};
use super::quad::{integrate_with, QuadTol};
use super::special::ln_gamma;
use crate::{Error, Result};
use std::f64::consts::PI;
use std::sync::OnceLock;

// ---------------------------------------------------------------------------------------------
// Constants and Meijer-G objects
// ---------------------------------------------------------------------------------------------

/// ⟨R⟩ of the Ferenc–Neda radius density (d = 3, ρ = 1): (3/(4π))^{1/3}Γ(16/3)/(Γ(5)5^{1/3}).
pub fn pvt_mean_radius() -> f64 {
    FerencNedaRadius::new(1.0)
        .map(|d| d.mean())
        .unwrap_or(f64::NAN)
}

/// K = 1/⟨R⟩ of the PVT section curves (1.648566; the paper rounds it to 1.6485).
pub fn pvt_k() -> f64 {
    1.0 / pvt_mean_radius()
}

/// ⟨R⟩_K of Kiang's radius density with c = 2, b = 1 (0.5862381).
pub fn npvt_mean_radius() -> f64 {
    KiangRadius::new(2.0, 1.0)
        .map(|d| d.mean())
        .unwrap_or(f64::NAN)
}

/// The six G-functions (built once).
struct Gs {
    pvt_f: MeijerG,
    pvt_df: MeijerG,
    pvt_sf: MeijerG,
    npvt_f: MeijerG,
    npvt_df: MeijerG,
    npvt_sf: MeijerG,
}

fn gs() -> &'static Gs {
    static G: OnceLock<Gs> = OnceLock::new();
    G.get_or_init(|| {
        let t = 1.0 / 3.0;
        let s = 1.0 / 6.0;
        // Parameters are valid by construction (checked by the tests).
        let mk = |m, n, a: &[f64], b: &[f64]| match MeijerG::new(m, n, a, b) {
            Ok(g) => g,
            Err(e) => panic!("built-in Meijer G parameters rejected: {e}"),
        };
        Gs {
            pvt_f: mk(
                4,
                1,
                &[5.0 * s, s, 0.5],
                &[7.0 * t, 2.0 * t, t, 0.0, 17.0 * s],
            ),
            pvt_df: mk(
                4,
                2,
                &[1.0, 7.0 * s, 0.5, 5.0 * s],
                &[8.0 * t, 1.0, 2.0 * t, t, 19.0 * s, 0.0],
            ),
            pvt_sf: mk(
                4,
                1,
                &[7.0 * s, 0.5, 5.0 * s],
                &[8.0 * t, 2.0 * t, t, 0.0, 19.0 * s],
            ),
            npvt_f: mk(4, 0, &[s, 0.5], &[4.0 * t, 2.0 * t, t, 0.0]),
            npvt_df: mk(4, 1, &[1.0, 0.5, 5.0 * s], &[5.0 * t, 1.0, 2.0 * t, t, 0.0]),
            npvt_sf: mk(4, 0, &[0.5, 5.0 * s], &[5.0 * t, 2.0 * t, t, 0.0]),
        }
    })
}

/// Which section curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Model {
    /// PVT: Ferenc–Neda radii (d = 3).
    Pvt,
    /// NPVT: Kiang radii with c = 2.
    Npvt,
}

/// Which function of the section radius.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Curve {
    /// Density f(r).
    Pdf,
    /// Distribution function.
    Df,
    /// Survival function.
    Sf,
}

impl Model {
    fn z(self, r: f64) -> f64 {
        match self {
            Model::Pvt => 100.0 / 9.0 * PI * PI * r.powi(6),
            Model::Npvt => 16.0 / 9.0 * PI * PI * r.powi(6),
        }
    }

    /// ln of the constant in front of the G-function of the given curve (without the r of f).
    fn ln_coef(self, c: Curve) -> f64 {
        match (self, c) {
            (Model::Pvt, Curve::Pdf) => {
                (2.0 / 3.0 * pvt_k()).ln() + 3f64.ln() / 6.0 + 10f64.ln() / 3.0 + PI.ln() / 3.0
            }
            (Model::Pvt, _) => {
                (pvt_k() / 90.0).ln() + 5.0 / 6.0 * 3f64.ln() + 2.0 / 3.0 * 10f64.ln()
                    - PI.ln() / 3.0
            }
            (Model::Npvt, Curve::Pdf) => {
                (2.0 / npvt_mean_radius()).ln()
                    + 3f64.ln() / 6.0
                    + PI.ln() / 3.0
                    + 2.0 / 3.0 * 2f64.ln()
            }
            (Model::Npvt, _) => {
                (1.0 / (6.0 * npvt_mean_radius())).ln() + 5.0 / 6.0 * 3f64.ln() + 2f64.ln() / 3.0
                    - PI.ln() / 3.0
            }
        }
    }

    fn g(self, c: Curve) -> &'static MeijerG {
        let g = gs();
        match (self, c) {
            (Model::Pvt, Curve::Pdf) => &g.pvt_f,
            (Model::Pvt, Curve::Df) => &g.pvt_df,
            (Model::Pvt, Curve::Sf) => &g.pvt_sf,
            (Model::Npvt, Curve::Pdf) => &g.npvt_f,
            (Model::Npvt, Curve::Df) => &g.npvt_df,
            (Model::Npvt, Curve::Sf) => &g.npvt_sf,
        }
    }

    /// The radius distribution F(R) of the model (ρ = b = 1).
    pub fn radius_distribution(self) -> PowerGamma {
        match self {
            Model::Pvt => FerencNedaRadius::new(1.0).map(|d| d.power_gamma()),
            Model::Npvt => KiangRadius::new(2.0, 1.0).map(|d| d.power_gamma()),
        }
        .unwrap_or(PowerGamma {
            shape: f64::NAN,
            kappa: f64::NAN,
            power: f64::NAN,
            loc: 0.0,
        })
    }

    /// lim_{r→0} f(r)/r = E[1/R]/⟨R⟩.
    pub fn pdf_slope_at_zero(self) -> f64 {
        let d = self.radius_distribution();
        d.raw_moment_about_loc(-1.0) / d.raw_moment_about_loc(1.0)
    }

    /// lim_{r→0} DF(r)/r² = f'(0)/2.
    pub fn df_curvature_at_zero(self) -> f64 {
        0.5 * self.pdf_slope_at_zero()
    }
}

/// A section curve (b = 1) by the Meijer-G route, as mantissa·exp(scale). Pdf returns f(r),
/// Df the DF, Sf the SF.
pub fn section_curve_meijer(model: Model, curve: Curve, r: f64) -> Result<Scaled> {
    if !(r.is_finite()) || r < 0.0 {
        return Err(Error::param("r", format!("must be ≥ 0, got {r}")));
    }
    if r == 0.0 {
        let v = match curve {
            Curve::Pdf | Curve::Df => 0.0,
            Curve::Sf => 1.0,
        };
        return Ok(Scaled {
            mantissa: v,
            ln_scale: 0.0,
        });
    }
    let g = model.g(curve).eval_scaled(model.z(r))?;
    let mut ln = model.ln_coef(curve);
    if curve == Curve::Pdf {
        ln += r.ln();
    }
    Ok(g.mul_ln(ln))
}

// ---------------------------------------------------------------------------------------------
// Quadrature route
// ---------------------------------------------------------------------------------------------

/// ∫ exp(ln F(r cosh u) − L0) w(u) du over the region where the integrand matters, returned
/// with the scale L0.
fn cosh_integral<D: Distribution1D + ?Sized, W: Fn(f64) -> f64>(
    radius: &D,
    r: f64,
    w: W,
) -> Result<(f64, f64)> {
    let mode = radius.mode();
    let r_peak = r.max(mode);
    let l0 = radius.ln_pdf(r_peak);
    let lnf = |u: f64| radius.ln_pdf(r * u.cosh());
    let cut = -90.0;
    let u_peak = if mode > r { (mode / r).acosh() } else { 0.0 };
    // Upper end: ln F falls below l0 + cut.
    let mut u_hi = u_peak + 0.5;
    if lnf(u_hi) - l0 < cut {
        // A narrow peak (far tails: ln F(r cosh u) falls like r³ u²): bracket the crossing so
        // that the quadrature sees the peak at its own scale.
        let (mut a, mut b) = (u_peak, u_hi);
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if lnf(m) - l0 < cut {
                b = m;
            } else {
                a = m;
            }
        }
        u_hi = b;
    } else {
        let mut k = 0;
        while lnf(u_hi) - l0 > cut && k < 200 {
            u_hi = u_hi * 1.5 + 0.5;
            k += 1;
        }
    }
    // Lower end.
    let mut u_lo = 0.0;
    if u_peak > 0.0 && lnf(0.0) - l0 < cut {
        let (mut a, mut b) = (0.0, u_peak);
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if lnf(m) - l0 < cut {
                a = m;
            } else {
                b = m;
            }
        }
        u_lo = a;
    }
    let breaks = [u_peak];
    // ln F(r cosh u) − l0 carries a rounding error of a few ε·|l0|: in the far tails (|l0| up
    // to 1e10) that, not 1e-13, bounds the relative accuracy the integrand allows.
    let tol = QuadTol {
        abs: 0.0,
        rel: 1e-13f64.max(16.0 * f64::EPSILON * l0.abs()),
        rel_abs: 0.0,
        max_panels: 4000,
    };
    let res = integrate_with(
        |u| {
            let v = lnf(u) - l0;
            if v < -745.0 {
                0.0
            } else {
                v.exp() * w(u)
            }
        },
        u_lo,
        u_hi,
        &breaks,
        tol,
    )?;
    Ok((res.value, l0))
}

/// f(r) = (1/⟨R⟩) ∫_r^∞ F(R) r/√(R² − r²) dR by quadrature (substitution R = r cosh u).
pub fn section_pdf_by_quadrature<D: Distribution1D + ?Sized>(radius: &D, r: f64) -> Result<f64> {
    Ok(section_ln_pdf_by_quadrature(radius, r)?.exp())
}

/// ln f(r) by quadrature (finite where f underflows).
pub fn section_ln_pdf_by_quadrature<D: Distribution1D + ?Sized>(radius: &D, r: f64) -> Result<f64> {
    if r <= 0.0 {
        return Ok(f64::NEG_INFINITY);
    }
    let (v, l0) = cosh_integral(radius, r, |_| 1.0)?;
    Ok((r / radius.mean() * v).ln() + l0)
}

/// SF(r) = (1/⟨R⟩) ∫_r^∞ F(R) √(R² − r²) dR by quadrature, as (value, ln value).
pub fn section_sf_by_quadrature<D: Distribution1D + ?Sized>(
    radius: &D,
    r: f64,
) -> Result<(f64, f64)> {
    if r <= 0.0 {
        return Ok((1.0, 0.0));
    }
    let (v, l0) = cosh_integral(radius, r, |u| {
        let s = u.sinh();
        s * s
    })?;
    let ln = (r * r / radius.mean() * v).ln() + l0;
    Ok((ln.exp(), ln))
}

/// DF(r) = (1/⟨R⟩)[∫_0^r F(R) R dR + ∫_r^∞ F(R)(R − √(R²−r²)) dR] by quadrature (no
/// cancellation for small r).
pub fn section_df_by_quadrature<D: Distribution1D + ?Sized>(radius: &D, r: f64) -> Result<f64> {
    if r <= 0.0 {
        return Ok(0.0);
    }
    let mean = radius.mean();
    // ∫_0^r F(R) R dR
    let lo = radius.quantile(1e-30).min(r);
    let mode = radius.mode();
    let breaks: Vec<f64> = if mode > lo && mode < r {
        vec![mode]
    } else {
        vec![]
    };
    let inner = integrate_with(
        |x| radius.pdf(x) * x,
        lo,
        r,
        &breaks,
        QuadTol::new(0.0, 1e-13),
    )?
    .value;
    let (v, l0) = cosh_integral(radius, r, |u| u.sinh() * (-u).exp())?;
    Ok((inner + r * r * v * l0.exp()) / mean)
}

/// E[r^k] of the section radii from the moments of F: (1/⟨R⟩)√πΓ(k/2+1)/(2Γ(k/2+3/2))E[R^{k+1}].
pub fn section_raw_moment(radius: &PowerGamma, k: f64) -> f64 {
    let c = 0.5 * PI.sqrt() * (ln_gamma(0.5 * k + 1.0) - ln_gamma(0.5 * k + 1.5)).exp();
    c * radius.raw_moment_about_loc(k + 1.0) / radius.raw_moment_about_loc(1.0)
}

// ---------------------------------------------------------------------------------------------
// Tables (fast evaluation)
// ---------------------------------------------------------------------------------------------

/// Chebyshev degree per panel of a [`CurveTable`].
const CHEB_N: usize = 24;

/// A piecewise Chebyshev interpolant of a smooth function g on [0, r_max] in `panels` equal
/// panels (CHEB_N Chebyshev points of the first kind per panel).
#[derive(Debug, Clone)]
pub struct CurveTable {
    r_max: f64,
    h: f64,
    coefs: Vec<[f64; CHEB_N]>,
}

impl CurveTable {
    /// Tabulates g on [0, r_max] with `panels` panels.
    pub fn build<G: FnMut(f64) -> Result<f64>>(
        mut g: G,
        r_max: f64,
        panels: usize,
    ) -> Result<Self> {
        let h = r_max / panels as f64;
        let mut coefs = Vec::with_capacity(panels);
        for p in 0..panels {
            let (a, b) = (p as f64 * h, (p + 1) as f64 * h);
            let mut vals = [0.0; CHEB_N];
            for (j, v) in vals.iter_mut().enumerate() {
                let t = (PI * (j as f64 + 0.5) / CHEB_N as f64).cos();
                *v = g(0.5 * (a + b) + 0.5 * (b - a) * t)?;
            }
            let mut c = [0.0; CHEB_N];
            for (k, ck) in c.iter_mut().enumerate() {
                let mut s = 0.0;
                for (j, v) in vals.iter().enumerate() {
                    s += v * (PI * k as f64 * (j as f64 + 0.5) / CHEB_N as f64).cos();
                }
                *ck = 2.0 * s / CHEB_N as f64;
            }
            c[0] *= 0.5;
            coefs.push(c);
        }
        Ok(CurveTable { r_max, h, coefs })
    }

    /// Upper end of the table.
    pub fn r_max(&self) -> f64 {
        self.r_max
    }

    /// g(r) for 0 ≤ r ≤ r_max (Clenshaw).
    pub fn eval(&self, r: f64) -> f64 {
        let p = ((r / self.h) as usize).min(self.coefs.len() - 1);
        let a = p as f64 * self.h;
        let t = (2.0 * (r - a) / self.h - 1.0).clamp(-1.0, 1.0);
        let c = &self.coefs[p];
        let (mut b1, mut b2) = (0.0, 0.0);
        for &ck in c.iter().skip(1).rev() {
            let b0 = 2.0 * t * b1 - b2 + ck;
            b2 = b1;
            b1 = b0;
        }
        t * b1 - b2 + c[0]
    }
}

/// Upper end of the tables in r (b = 1): beyond it ln f, ln SF < −1000 and the quadrature
/// route is used.
fn table_r_max(model: Model) -> f64 {
    match model {
        Model::Pvt => 4.0,
        Model::Npvt => 5.0,
    }
}

/// Panels per table (24 Chebyshev points each; |Δ ln| ≲ 1e-12·max(1, |ln|), see tests).
const TABLE_PANELS: usize = 12;

fn build_table(model: Model, curve: Curve) -> CurveTable {
    let rmax = table_r_max(model);
    let g = |r: f64| -> Result<f64> {
        match curve {
            Curve::Pdf if r == 0.0 => Ok(model.pdf_slope_at_zero().ln()),
            Curve::Pdf => Ok(section_curve_meijer(model, curve, r)?.ln_abs() - r.ln()),
            Curve::Df if r == 0.0 => Ok(model.df_curvature_at_zero().ln()),
            Curve::Df => Ok(section_curve_meijer(model, curve, r)?.ln_abs() - 2.0 * r.ln()),
            Curve::Sf => Ok(section_curve_meijer(model, curve, r)?.ln_abs()),
        }
    };
    match CurveTable::build(g, rmax, TABLE_PANELS) {
        Ok(t) => t,
        Err(e) => panic!("tabulating a built-in section curve failed: {e}"),
    }
}

/// The table of ln(f/r), ln(DF/r²) or ln SF of a model, built on first use (40–140 ms).
pub fn section_table(model: Model, curve: Curve) -> &'static CurveTable {
    static T: [OnceLock<CurveTable>; 6] = [
        OnceLock::new(),
        OnceLock::new(),
        OnceLock::new(),
        OnceLock::new(),
        OnceLock::new(),
        OnceLock::new(),
    ];
    let i = match model {
        Model::Pvt => 0,
        Model::Npvt => 3,
    } + match curve {
        Curve::Pdf => 0,
        Curve::Df => 1,
        Curve::Sf => 2,
    };
    T[i].get_or_init(|| build_table(model, curve))
}

/// Fast evaluation (b = 1): ln f(r), ln DF(r), ln SF(r), from the tables or, beyond them, the
/// direct Meijer-G route.
pub fn section_curve_ln(model: Model, curve: Curve, r: f64) -> f64 {
    if r.is_nan() {
        return f64::NAN;
    }
    if r <= 0.0 {
        return match curve {
            Curve::Pdf | Curve::Df => f64::NEG_INFINITY,
            Curve::Sf => 0.0,
        };
    }
    let rmax = table_r_max(model);
    if r > rmax {
        if curve == Curve::Df {
            // DF = 1 − SF with SF < 1e-200.
            let lsf = section_curve_ln(model, Curve::Sf, r);
            return (-lsf.exp()).ln_1p();
        }
        // Far tail (ln f < −1000): the quadrature route, faster than Mellin–Barnes at huge z.
        let radius = model.radius_distribution();
        let v = match curve {
            Curve::Pdf => section_ln_pdf_by_quadrature(&radius, r),
            _ => section_sf_by_quadrature(&radius, r).map(|x| x.1),
        };
        return v.unwrap_or(f64::NAN);
    }
    if curve == Curve::Df {
        // In the upper half DF = 1 − SF from the (relatively accurate) SF: DF ≤ 1 and
        // DF + SF = 1 to rounding.
        let lsf = section_table(model, Curve::Sf).eval(r);
        if lsf < -std::f64::consts::LN_2 {
            return (-lsf.exp()).ln_1p();
        }
    }
    let t = section_table(model, curve).eval(r);
    match curve {
        Curve::Pdf => t + r.ln(),
        Curve::Df => t + 2.0 * r.ln(),
        Curve::Sf => t,
    }
}

// ---------------------------------------------------------------------------------------------
// Distribution types
// ---------------------------------------------------------------------------------------------

/// The section radius of a Voronoi model with scale b: f(x, b) = f(x/b)/b, DF(x/b), SF(x/b).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionRadius {
    /// Which radius distribution.
    pub model: Model,
    /// Scale b > 0 (b = 1: the paper's f(r); b = 2.051 gives mean 1).
    pub b: f64,
}

impl SectionRadius {
    /// PVT f(x, b) / SF(x, b) (eq. FRMEIJERB, sfb).
    pub fn pvt(b: f64) -> Result<Self> {
        check_b(b)?;
        Ok(SectionRadius {
            model: Model::Pvt,
            b,
        })
    }

    /// NPVT (Kiang c = 2) f(x, b)_NPVTK / SF_NPVTK (eq. frmeijerbnpvtk, sfbnpvtk).
    pub fn npvt(b: f64) -> Result<Self> {
        check_b(b)?;
        Ok(SectionRadius {
            model: Model::Npvt,
            b,
        })
    }

    /// The b that makes the mean 1 (normalized radii).
    pub fn unit_mean_b(model: Model) -> f64 {
        1.0 / section_raw_moment(&model.radius_distribution(), 1.0)
    }
}

fn check_b(b: f64) -> Result<()> {
    if b.is_finite() && b > 0.0 {
        Ok(())
    } else {
        Err(Error::param(
            "b",
            format!("must be a finite number > 0, got {b}"),
        ))
    }
}

impl Distribution1D for SectionRadius {
    fn pdf(&self, x: f64) -> f64 {
        self.ln_pdf(x).exp()
    }
    fn ln_pdf(&self, x: f64) -> f64 {
        if x < 0.0 {
            return f64::NEG_INFINITY;
        }
        section_curve_ln(self.model, Curve::Pdf, x / self.b) - self.b.ln()
    }
    fn cdf(&self, x: f64) -> f64 {
        section_curve_ln(self.model, Curve::Df, x / self.b).exp()
    }
    fn sf(&self, x: f64) -> f64 {
        self.ln_sf(x).exp()
    }
    fn ln_sf(&self, x: f64) -> f64 {
        section_curve_ln(self.model, Curve::Sf, x / self.b)
    }
    fn mean(&self) -> f64 {
        self.raw_moment(1)
    }
    fn variance(&self) -> f64 {
        let m = self.raw_moment(1);
        self.raw_moment(2) - m * m
    }
    fn raw_moment(&self, k: u32) -> f64 {
        self.b.powi(k as i32) * section_raw_moment(&self.model.radius_distribution(), k as f64)
    }
}

/// The area A = πr² of PVT sections (eq. FAREAG, dfa), in units where λ = 1 (λ^{-2/3}), with an
/// optional scale s: f_A(A/s)/s (s = 1 is the paper's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionArea {
    /// Which radius distribution.
    pub model: Model,
    /// Scale s > 0 of the area.
    pub scale: f64,
}

impl SectionArea {
    /// PVT f_A(A) (scale 1).
    pub fn pvt() -> Self {
        SectionArea {
            model: Model::Pvt,
            scale: 1.0,
        }
    }

    /// Area distribution with scale s.
    pub fn with_scale(model: Model, s: f64) -> Result<Self> {
        if !(s.is_finite() && s > 0.0) {
            return Err(Error::param(
                "s",
                format!("must be a finite number > 0, got {s}"),
            ));
        }
        Ok(SectionArea { model, scale: s })
    }

    fn r(&self, a: f64) -> f64 {
        (a / (PI * self.scale)).sqrt()
    }

    /// f_A(0) = f'(0)/(2π) (0.4433 for PVT).
    pub fn pdf_at_zero(&self) -> f64 {
        self.model.pdf_slope_at_zero() / (2.0 * PI) / self.scale
    }
}

impl Distribution1D for SectionArea {
    fn pdf(&self, x: f64) -> f64 {
        self.ln_pdf(x).exp()
    }
    fn ln_pdf(&self, a: f64) -> f64 {
        if a < 0.0 {
            return f64::NEG_INFINITY;
        }
        if a == 0.0 {
            return self.pdf_at_zero().ln();
        }
        // f_A(A) = f(r)/(2√(πA)) = [f(r)/r] / (2π), r = √(A/π).
        let r = self.r(a);
        section_curve_ln(self.model, Curve::Pdf, r) - r.ln() - (2.0 * PI).ln() - self.scale.ln()
    }
    fn cdf(&self, a: f64) -> f64 {
        if a <= 0.0 {
            return 0.0;
        }
        section_curve_ln(self.model, Curve::Df, self.r(a)).exp()
    }
    fn sf(&self, a: f64) -> f64 {
        self.ln_sf(a).exp()
    }
    fn ln_sf(&self, a: f64) -> f64 {
        if a <= 0.0 {
            return 0.0;
        }
        section_curve_ln(self.model, Curve::Sf, self.r(a))
    }
    fn mean(&self) -> f64 {
        self.raw_moment(1)
    }
    fn variance(&self) -> f64 {
        let m = self.raw_moment(1);
        self.raw_moment(2) - m * m
    }
    fn raw_moment(&self, k: u32) -> f64 {
        (PI * self.scale).powi(k as i32)
            * section_raw_moment(&self.model.radius_distribution(), 2.0 * k as f64)
    }
}

/// Moments of a section radius (b = 1) by the closed form (the paper's tables).
pub fn section_radius_moments(model: Model) -> Moments {
    let d = model.radius_distribution();
    let m: Vec<f64> = (1..=4).map(|k| section_raw_moment(&d, k as f64)).collect();
    Moments::from_raw(m[0], m[1], m[2], m[3])
}

/// Moments of the PVT section area (λ = 1) by the closed form.
pub fn section_area_moments(model: Model) -> Moments {
    let d = model.radius_distribution();
    let m: Vec<f64> = (1..=4)
        .map(|k| PI.powi(k) * section_raw_moment(&d, 2.0 * k as f64))
        .collect();
    Moments::from_raw(m[0], m[1], m[2], m[3])
}
