//! The library core of the paper's V_p(2,3) stereology check: given the areas of the polygons cut
//! from a Poisson–Voronoi tessellation by planes (in units of λ^{−2/3}, λ the seed density), it
//! reports what the `vorocosm stereology` command prints and writes:
//!
//! * moments of the areas, the normalized areas A/⟨A⟩, the radii r = √(A/π) and the normalized
//!   radii, each beside the model's (f_A, f(r) of the PVT stereology);
//! * the Kolmogorov–Smirnov d_max of the areas against F_A (the paper: 0.039 for 100,168
//!   polygons of its pixel lattice);
//! * the χ² tables of the paper: Kiang, exponential and Ferenc–Neda fits to the normalized areas
//!   (Table tablev23), f(x, b) (and f(x, b)_NPVTK) fits to the normalized radii (Table
//!   tablechisquare), and the parameter-free f_A on the areas;
//!
//! It computes and never writes: `vorocosm::reproduce::stereology` writes the tables and figures.

use super::fit::{evaluate_model, fit_model, FitMethod, FitModel, FitOptions, FitResult};
use super::gof::ks_test;
use super::histogram::ExpectedRule;
use super::moments::sample_moments;
use crate::analytic::stereology::{section_area_moments, section_radius_moments, Model};
use crate::analytic::{Moments, SectionArea};
use crate::{Error, Result};
use serde::Serialize;
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// Options of [`analyze_section_areas`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StereologyParams {
    /// Bins of the histograms and χ² tables (the paper uses 30 and 40).
    pub bins: usize,
    /// Fit objective.
    pub method: FitMethod,
    /// Theoretical frequencies rule.
    pub rule: ExpectedRule,
}

impl Default for StereologyParams {
    fn default() -> Self {
        StereologyParams {
            bins: 30,
            method: FitMethod::MaxLikelihood,
            rule: ExpectedRule::Integral,
        }
    }
}

/// A statistic of the sample beside the model's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MomentsComparison {
    /// Moments of the sample.
    pub sample: Moments,
    /// Moments of the model.
    pub model: Moments,
}

/// The four moment tables.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StereologyMoments {
    /// Areas A (λ^{−2/3}) against f_A.
    pub area: MomentsComparison,
    /// A/⟨A⟩ against f_A scaled to mean 1.
    pub normalized_area: MomentsComparison,
    /// r = √(A/π) against f(r).
    pub radius: MomentsComparison,
    /// r/⟨r⟩ against f(x, b) with mean 1 (b = 2.0514).
    pub normalized_radius: MomentsComparison,
}

/// One row of the χ² tables.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelRow {
    /// Model name (as in `vorocosm fit`).
    pub model: String,
    /// The variable the model is compared with: `normalized_area`, `normalized_radius`, `area`.
    pub variable: String,
    /// Parameters (fitted, or fixed for `pvt-area`).
    pub parameters: BTreeMap<String, f64>,
    /// `ml`, `lsq`, `chi2` or `fixed`.
    pub method: String,
    /// The paper's χ².
    pub chi2: f64,
    /// Bins in χ².
    pub bins: usize,
    /// KS distance against the model's DF.
    pub d_max: f64,
}

impl ModelRow {
    fn new(r: FitResult, variable: &str) -> Self {
        ModelRow {
            model: r.model,
            variable: variable.into(),
            parameters: r.parameters,
            method: r.method,
            chi2: r.chi2,
            bins: r.bins,
            d_max: r.d_max,
        }
    }
}

/// What the stereology command reports (serialized as its JSON summary).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StereologySummary {
    /// Number of polygons.
    pub polygons: usize,
    /// KS d_max of the areas against F_A.
    pub ks_dmax_area: f64,
    /// Its asymptotic p-value.
    pub ks_pvalue_area: f64,
    /// Moments of the sample beside the model's.
    pub moments: StereologyMoments,
    /// χ² table rows.
    pub models: Vec<ModelRow>,
    /// Bins used.
    pub bins: usize,
    /// The fitted parameter of each fitted model (for drawing the fitted curves).
    #[serde(skip)]
    pub fitted: Vec<(FitModel, f64)>,
}

/// Analyzes a sample of section areas (units of λ^{−2/3}). Computes only: the tables and
/// figures of a run are written by `vorocosm::reproduce::stereology`.
///
/// # Errors
/// Fewer than two areas, an area that is not finite and positive, or a failed fit.
pub fn analyze_section_areas(
    areas: &[f64],
    params: &StereologyParams,
) -> Result<StereologySummary> {
    if areas.len() < 2 {
        return Err(Error::param(
            "areas",
            format!("need at least 2 polygon areas, got {}", areas.len()),
        ));
    }
    if let Some(a) = areas.iter().find(|a| !a.is_finite() || **a <= 0.0) {
        return Err(Error::param(
            "areas",
            format!("areas must be finite and > 0, got {a}"),
        ));
    }
    let fa = SectionArea::pvt();
    let area_m = sample_moments(areas)?;
    let norm_area: Vec<f64> = areas.iter().map(|a| a / area_m.mean).collect();
    let radii: Vec<f64> = areas.iter().map(|a| (a / PI).sqrt()).collect();
    let radius_m = sample_moments(&radii)?;
    let norm_radii: Vec<f64> = radii.iter().map(|r| r / radius_m.mean).collect();

    let model_area = section_area_moments(Model::Pvt);
    let model_radius = section_radius_moments(Model::Pvt);
    let moments = StereologyMoments {
        area: MomentsComparison {
            sample: area_m,
            model: model_area,
        },
        normalized_area: MomentsComparison {
            sample: sample_moments(&norm_area)?,
            model: model_area.scaled(1.0 / model_area.mean),
        },
        radius: MomentsComparison {
            sample: radius_m,
            model: model_radius,
        },
        normalized_radius: MomentsComparison {
            sample: sample_moments(&norm_radii)?,
            model: model_radius.scaled(1.0 / model_radius.mean),
        },
    };

    let ks = ks_test(areas, &fa)?;
    let opts = FitOptions {
        method: params.method,
        bins: params.bins,
        rule: params.rule,
    };
    let mut rows = Vec::new();
    let mut fitted = Vec::new();
    for (model, var, data) in [
        (FitModel::Kiang, "normalized_area", &norm_area),
        (FitModel::Exponential, "normalized_area", &norm_area),
        (FitModel::FerencNeda, "normalized_area", &norm_area),
        (FitModel::PvtRadius, "normalized_radius", &norm_radii),
        (FitModel::NpvtRadius, "normalized_radius", &norm_radii),
    ] {
        let r = fit_model(data, model, &opts)?;
        fitted.push((model, r.parameters[model.parameter()]));
        rows.push(ModelRow::new(r, var));
    }
    rows.push(ModelRow::new(
        evaluate_model(areas, FitModel::PvtArea, 1.0, &opts)?,
        "area",
    ));

    Ok(StereologySummary {
        polygons: areas.len(),
        ks_dmax_area: ks.d_max,
        ks_pvalue_area: ks.p_value,
        moments,
        models: rows,
        bins: params.bins,
        fitted,
    })
}
