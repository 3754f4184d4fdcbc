//! Mock galaxy catalogs (`vorocosm catalog`): galaxies sampled on the exact faces, edges or
//! vertices, seen by an observer through a survey geometry and a photometric selection.
//!
//! The parameters are checked as the command line checks them (same messages); the rows
//! stream in seed-id order into column vectors that become numpy arrays without copies. Each
//! element's random stream is keyed by the sampling seed and the element itself, so a catalog
//! is the same bits for any thread count and equal to the command line's for the same seeds.

use crate::common::{points_slice, put, put3, DomainArgs};
use crate::errors::value_error;
use crate::run::run;
use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use vorocosm::catalogs::catalog::{collect_catalog, visit_catalog_with, CatalogParams, CatalogRow};
use vorocosm::catalogs::mags::{Photometry, Route};
use vorocosm::catalogs::real::read_columns;
use vorocosm::catalogs::sample::{mix, Amount, SampleParams, Structure};
use vorocosm::catalogs::survey::{Survey, SurveyKind};
use vorocosm::catalogs::SkyCosmology;
use vorocosm::cells::Selection;
use vorocosm::cosmo::LuminosityFunction;
use vorocosm::Error;

/// The stream tag the command line mixes into `--seed` for the default sampling seed.
const CATALOG_TAG: u64 = 0x0063_6174_616c_6f67;

/// The sampling seed the command line uses without `--sample-seed` (from its `--seed S`).
#[pyfunction]
pub fn _default_sample_seed(seed: u64) -> u64 {
    mix(&[seed, CATALOG_TAG])
}

fn lf_named(s: &str) -> PyResult<LuminosityFunction> {
    Ok(match s.trim().to_ascii_lowercase().as_str() {
        "schechter" => LuminosityFunction::schechter_2dfgrs(),
        "ml" | "mass-luminosity" => LuminosityFunction::mass_luminosity_2dfgrs(),
        "gengamma" | "generalized-gamma" => LuminosityFunction::generalized_gamma_2dfgrs(),
        o => {
            return Err(value_error(format!(
                "unknown luminosity function '{o}' (expected schechter, ml or gengamma)"
            )))
        }
    })
}

/// The columns of a catalog, filled in seed-id order.
#[derive(Default)]
struct Columns {
    pos: Vec<[f64; 3]>,
    ra: Vec<f64>,
    dec: Vec<f64>,
    distance: Vec<f64>,
    redshift: Vec<f64>,
    l: Vec<f64>,
    b: Vec<f64>,
    mag: Vec<f64>,
    abs_mag: Vec<f64>,
    cell: Vec<i64>,
    gens: Vec<[i64; 4]>,
    n_gens: Vec<i32>,
    measure: Vec<f64>,
    offset: Vec<f64>,
    key: Vec<u64>,
    index: Vec<u32>,
}

impl Columns {
    fn push(&mut self, r: &CatalogRow) {
        self.pos.push(r.pos);
        self.ra.push(r.ra);
        self.dec.push(r.dec);
        self.distance.push(r.distance);
        self.redshift.push(r.redshift);
        self.l.push(r.l);
        self.b.push(r.b);
        self.mag.push(r.mag);
        self.abs_mag.push(r.abs_mag);
        self.cell.push(r.cell as i64);
        self.gens.push(r.gens);
        self.n_gens.push(r.n_gens as i32);
        self.measure.push(r.measure);
        self.offset.push(r.offset);
        self.key.push(r.key);
        self.index.push(r.index);
    }
}

/// A mock catalog of the tessellation of `points` (the command line's `vorocosm catalog`).
#[pyfunction]
#[pyo3(signature = (points, lo, hi, periodic, amplify, threads, on, density, galaxies, thick, walls, survey, observer, zmax, zoa, lf, mag_min, mag_max, abs_min, abs_max, select, target, lat_bands, radio, cosmology, footprint, sample_seed, lattice=None))]
#[allow(clippy::too_many_arguments)]
pub fn _catalog<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    lo: [f64; 3],
    hi: [f64; 3],
    periodic: bool,
    amplify: Option<(f64, String)>,
    threads: Option<usize>,
    on: &str,
    density: Option<f64>,
    galaxies: Option<u64>,
    thick: f64,
    walls: bool,
    survey: &str,
    observer: Option<[f64; 3]>,
    zmax: Option<f64>,
    zoa: f64,
    lf: Option<String>,
    mag_min: Option<f64>,
    mag_max: Option<f64>,
    abs_min: f64,
    abs_max: f64,
    select: &str,
    target: Option<usize>,
    lat_bands: Option<f64>,
    radio: Option<f64>,
    cosmology: &str,
    footprint: Option<PathBuf>,
    sample_seed: u64,
    lattice: Option<(String, usize)>,
) -> PyResult<Bound<'py, PyDict>> {
    let xyz = points_slice(&points)?;
    let dom = DomainArgs::from_py(lo, hi, periodic, amplify)?.with_lattice(lattice)?;
    let kind: SurveyKind = survey.parse().map_err(value_error)?;
    let on: Structure = on.parse().map_err(value_error)?;
    let route: Route = select.parse().map_err(value_error)?;
    if !(thick.is_finite() && thick >= 0.0) {
        return Err(value_error(format!("thick must be ≥ 0, got {thick}")));
    }
    if let Some(d) = density {
        if !(d.is_finite() && d > 0.0) {
            return Err(value_error(format!("density must be positive, got {d}")));
        }
    }
    let amount = match (density, galaxies) {
        (Some(_), Some(_)) => return Err(value_error("give density or galaxies, not both")),
        (Some(d), None) => Amount::Density(d),
        (None, Some(n)) => Amount::Total(n),
        (None, None) => return Err(value_error("give density=D or galaxies=N")),
    };
    let cosmology = SkyCosmology::parse(cosmology).map_err(crate::errors::to_py)?;
    let photometry = match &lf {
        Some(name) => {
            let mag_max = mag_max.or(kind.default_mag_max()).ok_or_else(|| {
                value_error("lf needs mag_max (this survey has no default limit)")
            })?;
            let p = Photometry {
                lf: lf_named(name)?,
                abs_min,
                abs_max,
                mag_min: mag_min.unwrap_or(0.0),
                mag_max,
                route,
            };
            p.validate().map_err(crate::errors::to_py)?;
            Some(p)
        }
        None => {
            if mag_min.is_some() || mag_max.is_some() {
                return Err(value_error("mag_min/mag_max need lf"));
            }
            None
        }
    };
    if route == Route::Paper && photometry.is_none() {
        return Err(value_error("select='paper' needs lf"));
    }
    if route == Route::Paper && target.is_none() {
        return Err(value_error("select='paper' needs target=N"));
    }
    if lat_bands.is_some() && kind != SurveyKind::Rc3 {
        return Err(value_error("lat_bands applies to survey='rc3'"));
    }
    let cosmology_name = cosmology.describe();
    let in_memory = (route == Route::Paper && photometry.is_some()) || lat_bands.is_some();
    let (cols, stats, survey) = run(py, threads, |cancel| {
        let t = dom.tessellation(xyz)?;
        let bounds = t.inner().copied().unwrap_or(t.domain().bounds);
        let observer = observer.unwrap_or_else(|| bounds.center());
        let survey = if kind == SurveyKind::Sdss {
            let path = footprint.clone().ok_or_else(|| {
                Error::param(
                    "footprint",
                    "survey='sdss' needs footprint=PATH (the SDSS DR7 catalog: ra, dec, z)",
                )
            })?;
            let ft = read_columns(&path, &["ra", "dec", "z"])?;
            Survey::sdss(observer, bounds, &ft[0], &ft[1], &ft[2], &cosmology)?
        } else {
            Survey::preset(kind, observer, bounds, zmax, zoa, &cosmology)?
        };
        let cp = CatalogParams {
            sample: SampleParams {
                on,
                amount,
                thick,
                walls,
                seed: sample_seed,
                ..SampleParams::default()
            },
            survey,
            cosmology,
            photometry,
            radio,
        };
        cp.validate()?;
        let mut cols = Columns::default();
        let stats = if in_memory {
            let (rows, st) = collect_catalog(&t, &cp, target, lat_bands)?;
            cancel.check()?;
            rows.iter().for_each(|r| cols.push(r));
            st
        } else {
            visit_catalog_with(
                &t,
                &Selection::All,
                &cp,
                |_| (),
                |rows, _| {
                    cancel.check()?;
                    rows.iter().for_each(|r| cols.push(r));
                    Ok(())
                },
            )?
        };
        Ok((cols, stats, cp.survey))
    })?;
    let d = PyDict::new(py);
    dom.record(&d)?;
    d.set_item("n_seeds", xyz.len())?;
    put3(&d, "positions", cols.pos)?;
    put(&d, "ra", cols.ra)?;
    put(&d, "dec", cols.dec)?;
    put(&d, "distance", cols.distance)?;
    put(&d, "redshift", cols.redshift)?;
    put(&d, "l", cols.l)?;
    put(&d, "b", cols.b)?;
    put(&d, "mag", cols.mag)?;
    put(&d, "abs_mag", cols.abs_mag)?;
    put(&d, "cell", cols.cell)?;
    let n = cols.gens.len();
    let flat: Vec<i64> = cols.gens.into_iter().flatten().collect();
    d.set_item("generators", flat.into_pyarray(py).reshape([n, 4])?)?;
    put(&d, "n_generators", cols.n_gens)?;
    put(&d, "measure", cols.measure)?;
    put(&d, "offset", cols.offset)?;
    put(&d, "key", cols.key)?;
    put(&d, "index", cols.index)?;
    let s = PyDict::new(py);
    s.set_item("cells", stats.sample.cells)?;
    s.set_item("elements", stats.sample.elements)?;
    s.set_item("total_measure", stats.sample.total_measure)?;
    s.set_item("galaxies_sampled", stats.sample.galaxies)?;
    s.set_item("in_footprint", stats.in_footprint)?;
    s.set_item("kept", stats.kept)?;
    s.set_item("solid_angle_sr", survey.solid_angle())?;
    s.set_item("r_min", survey.r_min)?;
    s.set_item(
        "r_max",
        if survey.r_max.is_finite() {
            Some(survey.r_max)
        } else {
            None
        },
    )?;
    d.set_item("stats", s)?;
    d.set_item("survey", survey.kind.name())?;
    d.set_item("structure", on.name())?;
    d.set_item("observer", survey.observer.to_vec())?;
    d.set_item("cosmology", cosmology_name)?;
    d.set_item("sample_seed", sample_seed)?;
    Ok(d)
}
