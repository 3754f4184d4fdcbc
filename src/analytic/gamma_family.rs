//! The paper's volume/area/radius distributions. All of them are monotone transforms of a
//! standard gamma variate Y ~ Γ(k, 1): X = loc + (Y/κ)^{1/p}, so one engine
//! ([`PowerGamma`]) gives every density, DF, SF (through the regularized incomplete gamma
//! functions, no 1 − DF cancellation), log-SF (finite far below 1e-300), raw moments
//! E[(X − loc)^j] = κ^{−j/p} Γ(k + j/p)/Γ(k), and exact inverse-CDF variates.
//!
//! | type | paper | k | κ | p |
//! |---|---|---|---|---|
//! | [`Kiang`] H(x;c), H(x;d) (c = 2d) | eq. kiang, kiangd | c | c | 1 |
//! | [`GenGamma`] f(x; a, b, c) | eq. gammag | a/c | b | c |
//! | [`GenGamma4`] G(x; a, b, c, k) | eq. base5 (LF form) | c | b^{−k} | k |
//! | [`FerencNeda`] FN(x;d) | eq. rumeni | (3d+1)/2 | (3d+1)/2 | 1 |
//! | [`Exponential`] p(x) | eq. exponential | 1 | 1/b | 1 |
//! | [`KiangRadius`] H_R(R;c), F_K(R,b,c) | eq. kiangr, KIANGVARC | c | 4cπ/(3ρ³) | 3 |
//! | [`FerencNedaRadius`] FN_R(R) (d = 3) | eq. rumenir | 5 | 20π/(3ρ³) | 3 |
//! | [`KiangRadius23`] H_R23(R;c) | eq. kiang23 | c | cπ/ρ² | 2 |
//! | [`ExpRadius23`] p_R23(R) | eq. exponential23 | 1 | π/ρ² | 2 |

use super::distribution::{Distribution1D, Moments};
use super::special::{gamma_tail_inv, ln_gamma, ln_gamma_density, ln_gamma_pq};
use crate::{Error, Result};
use std::f64::consts::PI;

/// X = loc + (Y/κ)^{1/p} with Y ~ Γ(k, 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerGamma {
    /// Shape k of the gamma variate.
    pub shape: f64,
    /// κ in Y = κ (X − loc)^p.
    pub kappa: f64,
    /// Power p.
    pub power: f64,
    /// Location (lower end of the support).
    pub loc: f64,
}

impl PowerGamma {
    /// Y for a given x (x > loc).
    #[inline]
    fn y(&self, x: f64) -> f64 {
        self.kappa * (x - self.loc).powf(self.power)
    }

    /// x for a given y.
    #[inline]
    fn x(&self, y: f64) -> f64 {
        self.loc + (y / self.kappa).powf(1.0 / self.power)
    }

    /// ln density of X.
    pub fn ln_pdf(&self, x: f64) -> f64 {
        if x <= self.loc {
            if x == self.loc {
                // Limit: finite only when k·p = 1.
                let e = self.shape * self.power - 1.0;
                if e.abs() < 1e-15 {
                    return (self.kappa.ln() * self.shape) - ln_gamma(self.shape) + self.power.ln();
                }
                return if e < 0.0 {
                    f64::INFINITY
                } else {
                    f64::NEG_INFINITY
                };
            }
            return f64::NEG_INFINITY;
        }
        let u = x - self.loc;
        let y = self.y(x);
        // f_X = f_Y(y) · dy/dx = f_Y(y) · κ p u^{p−1} = f_Y(y) · p y / u.
        ln_gamma_density(self.shape, y) + self.power.ln() + y.ln() - u.ln()
    }

    /// Density of X.
    pub fn pdf(&self, x: f64) -> f64 {
        self.ln_pdf(x).exp()
    }

    /// DF.
    pub fn cdf(&self, x: f64) -> f64 {
        if x <= self.loc {
            return 0.0;
        }
        ln_gamma_pq(self.shape, self.y(x)).0.exp()
    }

    /// SF.
    pub fn sf(&self, x: f64) -> f64 {
        self.ln_sf(x).exp()
    }

    /// ln SF.
    pub fn ln_sf(&self, x: f64) -> f64 {
        if x <= self.loc {
            return 0.0;
        }
        ln_gamma_pq(self.shape, self.y(x)).1
    }

    /// E[(X − loc)^j] for real j > −k p.
    pub fn raw_moment_about_loc(&self, j: f64) -> f64 {
        let e = j / self.power;
        (ln_gamma(self.shape + e) - ln_gamma(self.shape) - e * self.kappa.ln()).exp()
    }

    /// E[X^j] (binomial expansion about loc).
    pub fn raw_moment(&self, j: u32) -> f64 {
        if self.loc == 0.0 {
            return self.raw_moment_about_loc(j as f64);
        }
        let mut s = 0.0;
        let mut binom = 1.0;
        for i in 0..=j {
            s += binom * self.loc.powi((j - i) as i32) * self.raw_moment_about_loc(i as f64);
            binom = binom * (j - i) as f64 / (i + 1) as f64;
        }
        s
    }

    /// Mean.
    pub fn mean(&self) -> f64 {
        self.loc + self.raw_moment_about_loc(1.0)
    }

    /// Variance (computed from Γ ratios, about loc).
    pub fn variance(&self) -> f64 {
        let m1 = self.raw_moment_about_loc(1.0);
        self.raw_moment_about_loc(2.0) - m1 * m1
    }

    /// Moments about loc, shifted.
    pub fn moments(&self) -> Moments {
        let m: Vec<f64> = (1..=4)
            .map(|j| self.raw_moment_about_loc(j as f64))
            .collect();
        let mo = Moments::from_raw(m[0], m[1], m[2], m[3]);
        Moments {
            mean: mo.mean + self.loc,
            ..mo
        }
    }

    /// DF⁻¹(p).
    pub fn quantile(&self, p: f64) -> f64 {
        if p <= 0.0 {
            return self.loc;
        }
        if p >= 1.0 {
            return f64::INFINITY;
        }
        self.x(gamma_tail_inv(self.shape, p.ln(), false))
    }

    /// SF⁻¹(q).
    pub fn quantile_sf(&self, q: f64) -> f64 {
        if q >= 1.0 {
            return self.loc;
        }
        if q <= 0.0 {
            return f64::INFINITY;
        }
        self.x(gamma_tail_inv(self.shape, q.ln(), true))
    }

    /// SF⁻¹ from ln q (for q below 1e-300).
    pub fn quantile_ln_sf(&self, ln_q: f64) -> f64 {
        self.x(gamma_tail_inv(self.shape, ln_q, true))
    }

    /// Mode of X (maximum of the density).
    pub fn mode(&self) -> f64 {
        // d/dx ln f = 0 ⇔ (k p − 1)/u − κ p u^{p−1} = 0 ⇔ y = (k p − 1)/p.
        let yk = (self.shape * self.power - 1.0) / self.power;
        if yk <= 0.0 {
            self.loc
        } else {
            self.x(yk)
        }
    }
}

impl Distribution1D for PowerGamma {
    fn pdf(&self, x: f64) -> f64 {
        PowerGamma::pdf(self, x)
    }
    fn ln_pdf(&self, x: f64) -> f64 {
        PowerGamma::ln_pdf(self, x)
    }
    fn cdf(&self, x: f64) -> f64 {
        PowerGamma::cdf(self, x)
    }
    fn sf(&self, x: f64) -> f64 {
        PowerGamma::sf(self, x)
    }
    fn ln_sf(&self, x: f64) -> f64 {
        PowerGamma::ln_sf(self, x)
    }
    fn mean(&self) -> f64 {
        PowerGamma::mean(self)
    }
    fn variance(&self) -> f64 {
        PowerGamma::variance(self)
    }
    fn raw_moment(&self, k: u32) -> f64 {
        PowerGamma::raw_moment(self, k)
    }
    fn moments(&self) -> Moments {
        PowerGamma::moments(self)
    }
    fn support(&self) -> (f64, f64) {
        (self.loc, f64::INFINITY)
    }
    fn quantile(&self, p: f64) -> f64 {
        PowerGamma::quantile(self, p)
    }
    fn quantile_sf(&self, q: f64) -> f64 {
        PowerGamma::quantile_sf(self, q)
    }
    fn mode(&self) -> f64 {
        PowerGamma::mode(self)
    }
}

macro_rules! delegate_distribution {
    ($t:ty) => {
        impl Distribution1D for $t {
            fn pdf(&self, x: f64) -> f64 {
                self.core.pdf(x)
            }
            fn ln_pdf(&self, x: f64) -> f64 {
                self.core.ln_pdf(x)
            }
            fn cdf(&self, x: f64) -> f64 {
                self.core.cdf(x)
            }
            fn sf(&self, x: f64) -> f64 {
                self.core.sf(x)
            }
            fn ln_sf(&self, x: f64) -> f64 {
                self.core.ln_sf(x)
            }
            fn mean(&self) -> f64 {
                self.core.mean()
            }
            fn variance(&self) -> f64 {
                self.core.variance()
            }
            fn raw_moment(&self, k: u32) -> f64 {
                self.core.raw_moment(k)
            }
            fn moments(&self) -> Moments {
                self.core.moments()
            }
            fn support(&self) -> (f64, f64) {
                (self.core.loc, f64::INFINITY)
            }
            fn quantile(&self, p: f64) -> f64 {
                self.core.quantile(p)
            }
            fn quantile_sf(&self, q: f64) -> f64 {
                self.core.quantile_sf(q)
            }
            fn mode(&self) -> f64 {
                self.core.mode()
            }
        }
        impl $t {
            /// The underlying power-gamma representation.
            pub fn power_gamma(&self) -> PowerGamma {
                self.core
            }
        }
    };
}

fn positive(name: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Error::param(
            name,
            format!("must be a finite number > 0, got {v}"),
        ))
    }
}

/// Kiang's gamma variate H(x; c) = c/Γ(c) (cx)^{c−1} e^{−cx} (mean 1, variance 1/c).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kiang {
    /// Shape c > 0.
    pub c: f64,
    core: PowerGamma,
}

impl Kiang {
    /// H(x; c), c > 0.
    pub fn new(c: f64) -> Result<Self> {
        let c = positive("c", c)?;
        Ok(Kiang {
            c,
            core: PowerGamma {
                shape: c,
                kappa: c,
                power: 1.0,
                loc: 0.0,
            },
        })
    }

    /// H(x; d) with c = 2d (d > 0; d = 1, 2, 3 for the 1D, 2D, 3D PVT).
    pub fn from_dimension(d: f64) -> Result<Self> {
        let d = positive("d", d)?;
        Kiang::new(2.0 * d)
    }
}
delegate_distribution!(Kiang);

/// The three-parameter generalized gamma of eq. gammag,
/// f(x; a, b, c) = c b^{a/c}/Γ(a/c) x^{a−1} e^{−b x^c} (the paper labels it f(x; b, c, d) but its
/// parameters are a, b, c: NOTES erratum 8). SF = Γ(a/c, b x^c)/Γ(a/c).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GenGamma {
    /// Power of x, a > 0.
    pub a: f64,
    /// Rate b > 0.
    pub b: f64,
    /// Exponent c > 0.
    pub c: f64,
    core: PowerGamma,
}

impl GenGamma {
    /// f(x; a, b, c), all parameters > 0.
    pub fn new(a: f64, b: f64, c: f64) -> Result<Self> {
        let a = positive("a", a)?;
        let b = positive("b", b)?;
        let c = positive("c", c)?;
        Ok(GenGamma {
            a,
            b,
            c,
            core: PowerGamma {
                shape: a / c,
                kappa: b,
                power: c,
                loc: 0.0,
            },
        })
    }

    /// The paper's mean b^{−1/c} Γ((1+a)/c)/Γ(a/c).
    pub fn paper_mean(&self) -> f64 {
        let (a, b, c) = (self.a, self.b, self.c);
        b.powf(-1.0 / c) * (ln_gamma((1.0 + a) / c) - ln_gamma(a / c)).exp()
    }

    /// The paper's variance b^{−2/c}[Γ((2+a)/c)Γ(a/c) − Γ((1+a)/c)²]/Γ(a/c)².
    pub fn paper_variance(&self) -> f64 {
        let (a, b, c) = (self.a, self.b, self.c);
        let g0 = ln_gamma(a / c);
        let g1 = ln_gamma((1.0 + a) / c);
        let g2 = ln_gamma((2.0 + a) / c);
        b.powf(-2.0 / c) * ((g2 - g0).exp() - (2.0 * (g1 - g0)).exp())
    }
}
delegate_distribution!(GenGamma);

/// The four-parameter generalized gamma of Evans et al. (eq. base5), the luminosity-function
/// form G(x; a, b, c, k) = k ((x−a)/b)^{ck−1} e^{−((x−a)/b)^k}/(b Γ(c)), x ≥ a. With a = 0,
/// x = L, b = L* it is the LF Ψ(L)/Ψ* of eq. lf4; mean a + b Γ(c + 1/k)/Γ(c), mode
/// a + b ((ck − 1)/k)^{1/k}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GenGamma4 {
    /// Location a.
    pub loc: f64,
    /// Scale b > 0.
    pub scale: f64,
    /// Shape c > 0.
    pub c: f64,
    /// Shape k > 0.
    pub k: f64,
    core: PowerGamma,
}

impl GenGamma4 {
    /// G(x; a, b, c, k) with b, c, k > 0 and finite a.
    pub fn new(loc: f64, scale: f64, c: f64, k: f64) -> Result<Self> {
        if !loc.is_finite() {
            return Err(Error::param(
                "a",
                format!("location must be finite, got {loc}"),
            ));
        }
        let scale = positive("b", scale)?;
        let c = positive("c", c)?;
        let k = positive("k", k)?;
        Ok(GenGamma4 {
            loc,
            scale,
            c,
            k,
            core: PowerGamma {
                shape: c,
                kappa: scale.powf(-k),
                power: k,
                loc,
            },
        })
    }

    /// The equivalent three-parameter form f(x; a' = ck, b' = b^{−k}, c' = k) (for loc = 0).
    pub fn to_gengamma3(&self) -> Result<GenGamma> {
        GenGamma::new(self.c * self.k, self.scale.powf(-self.k), self.k)
    }
}
delegate_distribution!(GenGamma4);

/// The Ferenc–Neda density FN(x; d) = C x^{(3d−1)/2} e^{−(3d+1)x/2} (mean 1, variance
/// 2/(3d+1)): a Kiang function with c = (3d+1)/2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FerencNeda {
    /// Dimension d > 0 (1, 2, 3 in the paper; fits give non-integer values).
    pub d: f64,
    core: PowerGamma,
}

impl FerencNeda {
    /// FN(x; d), d > 0.
    pub fn new(d: f64) -> Result<Self> {
        let d = positive("d", d)?;
        let k = (3.0 * d + 1.0) / 2.0;
        Ok(FerencNeda {
            d,
            core: PowerGamma {
                shape: k,
                kappa: k,
                power: 1.0,
                loc: 0.0,
            },
        })
    }

    /// The paper's constant C = √2 √(3d+1) / (2·2^{3d/2} (3d+1)^{−3d/2} Γ(3d/2 + 1/2)).
    pub fn paper_constant(&self) -> f64 {
        let d = self.d;
        let ln_c = 0.5 * 2f64.ln() + 0.5 * (3.0 * d + 1.0).ln()
            - (2f64.ln() + 1.5 * d * 2f64.ln() - 1.5 * d * (3.0 * d + 1.0).ln()
                + ln_gamma(1.5 * d + 0.5));
        ln_c.exp()
    }

    /// The paper's closed-form survival function for d = 3 (eq. survivalfn3),
    /// e^{−5x}(1 + 5x + 25x²/2 + 125x³/6 + 625x⁴/24).
    pub fn paper_sf_d3(x: f64) -> f64 {
        (-5.0 * x).exp()
            * (1.0 + 5.0 * x + 12.5 * x * x + 125.0 / 6.0 * x.powi(3) + 625.0 / 24.0 * x.powi(4))
    }
}
delegate_distribution!(FerencNeda);

/// The exponential density p(x) = e^{−x/b}/b (mean b).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exponential {
    /// Mean b > 0.
    pub b: f64,
    core: PowerGamma,
}

impl Exponential {
    /// p(x; b), b > 0.
    pub fn new(b: f64) -> Result<Self> {
        let b = positive("b", b)?;
        Ok(Exponential {
            b,
            core: PowerGamma {
                shape: 1.0,
                kappa: 1.0 / b,
                power: 1.0,
                loc: 0.0,
            },
        })
    }
}
delegate_distribution!(Exponential);

/// Kiang's function in the radius of a 3D cell, v = (4/3)π(R/ρ)³ (eq. kiangr):
/// H_R(R; c) = 4c((4/3)cπR³/ρ³)^{c−1} e^{−(4/3)cπR³/ρ³} πR²/(Γ(c)ρ³). With ρ = b this is the
/// NPVT radius distribution F_K(R, b, c) (eq. KIANGVARC). SF S_KR = Γ(c, (4/3)cπ(R/ρ)³)/Γ(c).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KiangRadius {
    /// Shape c > 0.
    pub c: f64,
    /// Length scale ρ (the paper's b for NPVT) > 0.
    pub rho: f64,
    core: PowerGamma,
}

impl KiangRadius {
    /// H_R(R; c) with scale ρ.
    pub fn new(c: f64, rho: f64) -> Result<Self> {
        let c = positive("c", c)?;
        let rho = positive("rho", rho)?;
        Ok(KiangRadius {
            c,
            rho,
            core: PowerGamma {
                shape: c,
                kappa: 4.0 * c * PI / (3.0 * rho.powi(3)),
                power: 3.0,
                loc: 0.0,
            },
        })
    }

    /// The paper's mean ρ 2^{1/3}3^{1/3}Γ(c+1/3)/(2 c^{1/3}π^{1/3}Γ(c)).
    pub fn paper_mean(&self) -> f64 {
        let c = self.c;
        self.rho * 6f64.cbrt() * (ln_gamma(c + 1.0 / 3.0) - ln_gamma(c)).exp()
            / (2.0 * c.cbrt() * PI.cbrt())
    }

    /// The paper's variance ρ² 3^{2/3}2^{2/3}(Γ(c+2/3)Γ(c) − Γ(c+1/3)²)/(4 c^{2/3}π^{2/3}Γ(c)²).
    pub fn paper_variance(&self) -> f64 {
        let c = self.c;
        let r1 = (ln_gamma(c + 1.0 / 3.0) - ln_gamma(c)).exp();
        let r2 = (ln_gamma(c + 2.0 / 3.0) - ln_gamma(c)).exp();
        self.rho * self.rho * 6f64.powf(2.0 / 3.0) * (r2 - r1 * r1)
            / (4.0 * c.powf(2.0 / 3.0) * PI.powf(2.0 / 3.0))
    }

    /// The paper's skewness of F_K: (Γ(c)³c − 3Γ(c)Γ(c+1/3)Γ(c+2/3) + 2Γ(c+1/3)³) /
    /// (Γ(c+2/3)Γ(c) − Γ(c+1/3)²)^{3/2}.
    pub fn paper_skewness(&self) -> f64 {
        let c = self.c;
        let r1 = (ln_gamma(c + 1.0 / 3.0) - ln_gamma(c)).exp();
        let r2 = (ln_gamma(c + 2.0 / 3.0) - ln_gamma(c)).exp();
        (c - 3.0 * r1 * r2 + 2.0 * r1.powi(3)) / (r2 - r1 * r1).powf(1.5)
    }
}
delegate_distribution!(KiangRadius);

/// The Ferenc–Neda function in the radius for d = 3 (eq. rumenir):
/// FN_R(R) = 400000 π⁵ R¹⁴ e^{−(20/3)πR³/ρ³}/(243 ρ¹⁵) (mean 0.6065879 ρ, variance 0.0085329 ρ²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FerencNedaRadius {
    /// Length scale ρ > 0.
    pub rho: f64,
    core: PowerGamma,
}

impl FerencNedaRadius {
    /// FN_R(R) with scale ρ.
    pub fn new(rho: f64) -> Result<Self> {
        let rho = positive("rho", rho)?;
        Ok(FerencNedaRadius {
            rho,
            core: PowerGamma {
                shape: 5.0,
                kappa: 20.0 * PI / (3.0 * rho.powi(3)),
                power: 3.0,
                loc: 0.0,
            },
        })
    }

    /// The paper's printed density formula, evaluated literally.
    pub fn paper_pdf(&self, r: f64) -> f64 {
        let rho = self.rho;
        400_000.0 * PI.powi(5) * r.powi(14) * (-20.0 / 3.0 * PI * r.powi(3) / rho.powi(3)).exp()
            / (243.0 * rho.powi(15))
    }

    /// The paper's closed-form survival function (eq. survivalfn3r).
    pub fn paper_sf(&self, r: f64) -> f64 {
        let u = PI * r.powi(3) / self.rho.powi(3);
        (-20.0 / 3.0 * u).exp()
            * (1.0
                + 20.0 / 3.0 * u
                + 200.0 / 9.0 * u * u
                + 4000.0 / 81.0 * u.powi(3)
                + 20000.0 / 243.0 * u.powi(4))
    }
}
delegate_distribution!(FerencNedaRadius);

/// Kiang's function for the area of V_p(2,3) in the radius, a = πR²/ρ² (eq. kiang23):
/// H_R23(R; c) = 2c(cπR²/ρ²)^{c−1} e^{−cπR²/ρ²} πR/(Γ(c)ρ²). Its SF is Γ(c, cπR²/ρ²)/Γ(c) —
/// the paper's eq. survival_kiangr23 has a spurious factor 2 in the argument (NOTES
/// erratum 4); [`KiangRadius23::paper_sf_as_printed`] keeps the printed form for comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KiangRadius23 {
    /// Shape c > 0.
    pub c: f64,
    /// Length scale ρ > 0.
    pub rho: f64,
    core: PowerGamma,
}

impl KiangRadius23 {
    /// H_R23(R; c) with scale ρ.
    pub fn new(c: f64, rho: f64) -> Result<Self> {
        let c = positive("c", c)?;
        let rho = positive("rho", rho)?;
        Ok(KiangRadius23 {
            c,
            rho,
            core: PowerGamma {
                shape: c,
                kappa: c * PI / (rho * rho),
                power: 2.0,
                loc: 0.0,
            },
        })
    }

    /// The SF exactly as printed, Γ(c, 2cπR²/ρ²)/Γ(c) (wrong: it is not 1 − DF).
    pub fn paper_sf_as_printed(&self, r: f64) -> f64 {
        ln_gamma_pq(self.c, 2.0 * self.c * PI * r * r / (self.rho * self.rho))
            .1
            .exp()
    }

    /// The paper's mean ρΓ(c + 1/2)/(√c √π Γ(c)).
    pub fn paper_mean(&self) -> f64 {
        let c = self.c;
        self.rho * (ln_gamma(c + 0.5) - ln_gamma(c)).exp() / (c * PI).sqrt()
    }

    /// The paper's variance ρ²(cΓ(c)² − Γ(c + 1/2)²)/(cπΓ(c)²).
    pub fn paper_variance(&self) -> f64 {
        let c = self.c;
        let r = (ln_gamma(c + 0.5) - ln_gamma(c)).exp();
        self.rho * self.rho * (c - r * r) / (c * PI)
    }
}
delegate_distribution!(KiangRadius23);

/// The exponential distribution of the normalized area of V_p(2,3) in the radius
/// (eq. exponential23): p_R23(R) = 2πR e^{−πR²/ρ²}/ρ², SF e^{−πR²/ρ²}, mean ρ/2, variance
/// ρ²(4 − π)/(4π).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExpRadius23 {
    /// Length scale ρ > 0.
    pub rho: f64,
    core: PowerGamma,
}

impl ExpRadius23 {
    /// p_R23(R) with scale ρ.
    pub fn new(rho: f64) -> Result<Self> {
        let rho = positive("rho", rho)?;
        Ok(ExpRadius23 {
            rho,
            core: PowerGamma {
                shape: 1.0,
                kappa: PI / (rho * rho),
                power: 2.0,
                loc: 0.0,
            },
        })
    }
}
delegate_distribution!(ExpRadius23);
