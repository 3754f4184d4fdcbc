//! Named curves: the interface of `vorocosm curve NAME --at X,… --param NAME=VALUE`.
//!
//! | name | parameters (default) | function |
//! |---|---|---|
//! | `kiang-pdf`, `kiang-sf` | c (or d, c = 2d) | H(x; c), S_K |
//! | `gengamma-pdf`, `gengamma-sf` | a, b, c | eq. gammag, S_GG |
//! | `gengamma4-pdf`, `gengamma4-sf` | a (0), b, c, k | eq. base5 (LF form) |
//! | `fn-pdf`, `fn-sf` | d | FN(x; d), S_FN |
//! | `exp-pdf`, `exp-sf` | b (1) | p(x), e^{−x/b} |
//! | `kiang-radius-pdf`, `kiang-radius-sf` | c, rho (1) | H_R(R; c), S_KR |
//! | `fn-radius-pdf`, `fn-radius-sf` | rho (1) | FN_R(R), S_FN3R |
//! | `kiang-radius23-pdf`, `kiang-radius23-sf` | c, rho (1) | H_R23, S_KR23 (corrected) |
//! | `exp-radius23-pdf`, `exp-radius23-sf` | rho (1); c accepted, no effect | p_R23, S_ER23 |
//! | `npvt-radius-pdf`, `npvt-radius-sf` | b (1), c | F_K(R, b, c) |
//! | `pvt-section-radius-pdf`, `-df`, `-sf` | b (1) | f(x, b), DF, SF(x, b) |
//! | `pvt-section-area-pdf`, `-df`, `-sf` | — | f_A(A), F_A(A), 1 − F_A |
//! | `npvt-section-radius-pdf`, `-df`, `-sf` | b (1) | f(x, b)_NPVTK, DF, SF_NPVTK |
//!
//! Every curve is defined for x ≥ 0 (gengamma4: x ≥ a); x below that is an error, as is an
//! infinite density at the lower end.

use super::distribution::Distribution1D;
use super::gamma_family::{
    ExpRadius23, Exponential, FerencNeda, FerencNedaRadius, GenGamma, GenGamma4, Kiang,
    KiangRadius, KiangRadius23,
};
use super::stereology::{SectionArea, SectionRadius};
use crate::{Error, Result};
use std::collections::BTreeMap;

/// What a curve evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveKind {
    /// The density.
    Pdf,
    /// The distribution function.
    Df,
    /// The survival function.
    Sf,
}

/// (family, parameters with defaults (None = required), extra accepted-but-unused names).
type Family = (
    &'static str,
    &'static [(&'static str, Option<f64>)],
    &'static [&'static str],
);

const FAMILIES: &[Family] = &[
    ("kiang", &[("c", None)], &["d"]),
    ("gengamma", &[("a", None), ("b", None), ("c", None)], &[]),
    (
        "gengamma4",
        &[("a", Some(0.0)), ("b", None), ("c", None), ("k", None)],
        &[],
    ),
    ("fn", &[("d", None)], &[]),
    ("exp", &[("b", Some(1.0))], &[]),
    ("kiang-radius", &[("c", None), ("rho", Some(1.0))], &[]),
    ("fn-radius", &[("rho", Some(1.0))], &[]),
    ("kiang-radius23", &[("c", None), ("rho", Some(1.0))], &[]),
    ("exp-radius23", &[("rho", Some(1.0))], &["c"]),
    ("npvt-radius", &[("b", Some(1.0)), ("c", None)], &[]),
    ("pvt-section-radius", &[("b", Some(1.0))], &[]),
    ("pvt-section-area", &[], &[]),
    ("npvt-section-radius", &[("b", Some(1.0))], &[]),
];

/// All curve names.
pub fn curve_names() -> Vec<String> {
    let mut v = Vec::new();
    for (f, _, _) in FAMILIES {
        v.push(format!("{f}-pdf"));
        if f.contains("section") {
            v.push(format!("{f}-df"));
        }
        v.push(format!("{f}-sf"));
    }
    v
}

/// A resolved curve: a distribution and which of its functions to evaluate.
pub struct NamedCurve {
    dist: Box<dyn Distribution1D>,
    kind: CurveKind,
}

impl NamedCurve {
    /// Resolves `name` with parameters `params` (unknown names and missing parameters are errors).
    pub fn new(name: &str, params: &BTreeMap<String, f64>) -> Result<Self> {
        let (family, kind) = if let Some(f) = name.strip_suffix("-pdf") {
            (f, CurveKind::Pdf)
        } else if let Some(f) = name.strip_suffix("-sf") {
            (f, CurveKind::Sf)
        } else if let Some(f) = name.strip_suffix("-df") {
            (f, CurveKind::Df)
        } else {
            ("", CurveKind::Pdf)
        };
        let fam = FAMILIES.iter().find(|(f, _, _)| *f == family);
        let known = curve_names();
        let Some(&(_, spec, extra)) = fam.filter(|_| known.iter().any(|k| k == name)) else {
            return Err(Error::param(
                "NAME",
                format!(
                    "unknown curve '{}' (`vorocosm curve --list` lists the {} names)",
                    name.chars().take(40).collect::<String>(),
                    known.len()
                ),
            ));
        };
        for k in params.keys() {
            if !spec.iter().any(|(p, _)| p == k) && !extra.contains(&k.as_str()) {
                let names: Vec<&str> = spec
                    .iter()
                    .map(|p| p.0)
                    .chain(extra.iter().copied())
                    .collect();
                return Err(Error::param(
                    k.clone(),
                    format!(
                        "curve '{name}' has no parameter '{k}' (its parameters: {})",
                        if names.is_empty() {
                            "none".to_string()
                        } else {
                            names.join(", ")
                        }
                    ),
                ));
            }
        }
        let get = |p: &str| -> Result<f64> {
            if let Some(&v) = params.get(p) {
                return Ok(v);
            }
            let def = spec.iter().find(|(q, _)| *q == p).and_then(|(_, d)| *d);
            def.ok_or_else(|| Error::param(p, format!("curve '{name}' needs --param {p}=VALUE")))
        };
        let dist: Box<dyn Distribution1D> = match family {
            "kiang" => match (params.get("c"), params.get("d")) {
                (Some(_), Some(_)) => {
                    return Err(Error::param("d", "give either c or d (c = 2d), not both"))
                }
                (None, Some(&d)) => Box::new(Kiang::from_dimension(d)?),
                _ => Box::new(Kiang::new(get("c")?)?),
            },
            "gengamma" => Box::new(GenGamma::new(get("a")?, get("b")?, get("c")?)?),
            "gengamma4" => Box::new(GenGamma4::new(get("a")?, get("b")?, get("c")?, get("k")?)?),
            "fn" => Box::new(FerencNeda::new(get("d")?)?),
            "exp" => Box::new(Exponential::new(get("b")?)?),
            "kiang-radius" => Box::new(KiangRadius::new(get("c")?, get("rho")?)?),
            "fn-radius" => Box::new(FerencNedaRadius::new(get("rho")?)?),
            "kiang-radius23" => Box::new(KiangRadius23::new(get("c")?, get("rho")?)?),
            "exp-radius23" => {
                if let Some(&c) = params.get("c") {
                    if !(c.is_finite() && c > 0.0) {
                        return Err(Error::param("c", format!("must be > 0, got {c}")));
                    }
                }
                Box::new(ExpRadius23::new(get("rho")?)?)
            }
            "npvt-radius" => Box::new(KiangRadius::new(get("c")?, get("b")?)?),
            "pvt-section-radius" => Box::new(SectionRadius::pvt(get("b")?)?),
            "pvt-section-area" => Box::new(SectionArea::pvt()),
            "npvt-section-radius" => Box::new(SectionRadius::npvt(get("b")?)?),
            _ => return Err(Error::Internal(format!("curve family {family} not wired"))),
        };
        Ok(NamedCurve { dist, kind })
    }

    /// Value at x ≥ 0.
    pub fn eval(&self, x: f64) -> Result<f64> {
        Ok(self.eval_with_ln(x)?.0)
    }

    /// (value, ln value) at x ≥ 0; the logarithm stays finite where the value underflows.
    pub fn eval_with_ln(&self, x: f64) -> Result<(f64, f64)> {
        let (lo, _) = self.dist.support();
        if !x.is_finite() {
            return Err(Error::param(
                "x",
                format!("must be a finite number, got {x}"),
            ));
        }
        if x < lo {
            return Err(Error::param(
                "x",
                format!("x = {x} is outside the domain x ≥ {lo} of the curve"),
            ));
        }
        let ln = match self.kind {
            CurveKind::Pdf => self.dist.ln_pdf(x),
            CurveKind::Df => self.dist.cdf(x).ln(),
            CurveKind::Sf => self.dist.ln_sf(x),
        };
        if ln == f64::INFINITY || ln.is_nan() {
            return Err(Error::param(
                "x",
                format!(
                    "the curve is not finite at x = {x} (an integrable singularity of the density)"
                ),
            ));
        }
        let v = match self.kind {
            CurveKind::Df => self.dist.cdf(x),
            _ => ln.exp(),
        };
        Ok((v, ln))
    }
}

/// Evaluates the named curve at each x.
pub fn evaluate_curve(name: &str, params: &BTreeMap<String, f64>, xs: &[f64]) -> Result<Vec<f64>> {
    let c = NamedCurve::new(name, params)?;
    xs.iter().map(|&x| c.eval(x)).collect()
}
