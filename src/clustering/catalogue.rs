//! ξ(r) of a catalogue from end to end — the one implementation behind `vorocosm corr` and the
//! Python package's `xi`: randoms (given, uniform in the box, or with sky input shuffled from
//! the data), jackknife labels (box sub-volumes, or equal-count sky regions with sky input), the
//! default estimator, then [`correlate`].
//!
//! ```
//! use vorocosm::clustering::catalogue::{xi_of_catalogue, Catalogue, Randoms, XiRequest};
//! use vorocosm::clustering::{randoms::random_box, Bins};
//! let p = random_box(2000, [0.0; 3], [100.0; 3], 5).unwrap();
//! let req = XiRequest::new(Bins::linear(2.0, 20.0, 4).unwrap(), Some(([0.0; 3], [100.0; 3])), true);
//! let out = xi_of_catalogue(Catalogue::cartesian(p), None, Randoms::None, &req).unwrap();
//! assert!(out.result.xi.xi.iter().all(|x| x.abs() < 0.2)); // unclustered: ξ ≈ 0
//! ```

use super::randoms::{
    box_regions, distance_euclid_mpc_h, factor_regions, random_box, random_shuffled, Sky,
    SkyRegions,
};
use super::{correlate, Analysis, Bins, Boundary, Estimator, Points, XiResult};
use crate::error::{Error, Result};

/// A catalogue: Cartesian points, or sky coordinates with their Cartesian points (observer at
/// the origin).
#[derive(Clone, Debug)]
pub struct Catalogue {
    /// Positions (and weights, and jackknife labels once labelled).
    pub points: Points,
    /// The sky coordinates, for sky input.
    pub sky: Option<Sky>,
}

impl Catalogue {
    /// Cartesian points.
    pub fn cartesian(points: Points) -> Catalogue {
        Catalogue { points, sky: None }
    }

    /// Sky input: right ascension and declination (degrees) and redshift, at the paper's
    /// Euclidean distances `D = c z / H0` in Mpc/h (H0 = 100 h km/s/Mpc), with optional weights.
    ///
    /// # Errors
    /// Columns of different lengths, an empty catalogue, a value that is not finite, a
    /// declination outside [−90°, 90°], or bad weights ([`Points::new`]); the message names the
    /// row.
    pub fn from_sky(
        ra: Vec<f64>,
        dec: Vec<f64>,
        z: Vec<f64>,
        w: Option<Vec<f64>>,
    ) -> Result<Catalogue> {
        if ra.len() != dec.len() || ra.len() != z.len() {
            return Err(Error::param(
                "sky",
                format!(
                    "ra, dec and z have {}, {} and {} rows",
                    ra.len(),
                    dec.len(),
                    z.len()
                ),
            ));
        }
        if ra.is_empty() {
            return Err(Error::param("sky", "the catalogue is empty"));
        }
        for (name, c) in [("ra", &ra), ("dec", &dec), ("z", &z)] {
            if let Some((i, v)) = c.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(Error::param("sky", format!("row {i}: {name} is {v}")));
            }
        }
        if let Some((i, d)) = dec.iter().enumerate().find(|(_, d)| d.abs() > 90.0) {
            return Err(Error::param(
                "sky",
                format!("row {i}: declination {d} is outside [-90, 90]"),
            ));
        }
        let sky = Sky {
            ra,
            dec,
            dist: z.iter().map(|&z| distance_euclid_mpc_h(z)).collect(),
        };
        let points = sky.to_points(w)?;
        Ok(Catalogue {
            points,
            sky: Some(sky),
        })
    }
}

/// Where the randoms come from.
#[derive(Clone, Debug)]
pub enum Randoms {
    /// No randoms: the analytic RR of a periodic box.
    None,
    /// A given random catalogue.
    Given(Catalogue),
    /// K × N randoms drawn from the request's seed: uniform in the box, or with sky input
    /// directions and redshifts shuffled from the data (each random takes the direction of one
    /// data object and the distance — and weight — of another).
    Factor(f64),
}

/// The analysis of [`xi_of_catalogue`].
#[derive(Clone, Debug)]
pub struct XiRequest {
    /// Separation bins.
    pub bins: Bins,
    /// The box (periodic box, box of uniform randoms and of jackknife sub-volumes).
    pub bx: Option<([f64; 3], [f64; 3])>,
    /// Periodic box (minimum image); needs `bx`.
    pub periodic: bool,
    /// The estimator; `None`: Landy–Szalay with randoms and one catalogue, natural otherwise.
    pub estimator: Option<Estimator>,
    /// Jackknife regions (1: Poisson errors).
    pub jackknife: usize,
    /// Power-law fit range.
    pub fit: Option<(f64, f64)>,
    /// RNG seed of generated randoms.
    pub seed: u64,
}

impl XiRequest {
    /// A request with the defaults: default estimator, no jackknife, no fit, the project's RNG
    /// seed.
    pub fn new(bins: Bins, bx: Option<([f64; 3], [f64; 3])>, periodic: bool) -> XiRequest {
        XiRequest {
            bins,
            bx,
            periodic,
            estimator: None,
            jackknife: 1,
            fit: None,
            seed: crate::config::DEFAULT_RNG_SEED,
        }
    }

    /// The boundary of the pair counts.
    ///
    /// # Errors
    /// Periodic without a box.
    pub fn boundary(&self) -> Result<Boundary> {
        match (self.periodic, self.bx) {
            (true, Some((lo, hi))) => Ok(Boundary::Periodic { lo, hi }),
            (true, None) => Err(Error::param("periodic", "a periodic box needs the box")),
            (false, _) => Ok(Boundary::Open),
        }
    }
}

/// What [`xi_of_catalogue`] computed.
#[derive(Clone, Debug)]
pub struct XiOutcome {
    /// Pair counts, ξ, errors and the fit.
    pub result: XiResult,
    /// The estimator used.
    pub estimator: Estimator,
    /// The boundary of the pair counts.
    pub boundary: Boundary,
    /// Number of data objects.
    pub n_data: usize,
    /// Number of randoms (0 without).
    pub n_randoms: usize,
    /// (Σw, Σw²) of the data.
    pub weight_sums: (f64, f64),
}

/// ξ(r) of `data` (and the cross-correlation with `data2`), the command line's `corr` from its
/// inputs on: randoms, jackknife labels, default estimator, then [`correlate`]. Identical
/// numbers for identical inputs, whichever front end calls it.
///
/// # Errors
/// Bad parameters (a non-positive random factor, generated Cartesian randoms without a box,
/// zero jackknife regions, periodic without a box, a periodic rmax beyond half the period),
/// errors of the pair counts, or a failed power-law fit.
pub fn xi_of_catalogue(
    data: Catalogue,
    data2: Option<Catalogue>,
    randoms: Randoms,
    req: &XiRequest,
) -> Result<XiOutcome> {
    let boundary = req.boundary()?;
    if let Boundary::Periodic { lo, hi } = boundary {
        if data.sky.is_some() {
            return Err(Error::param(
                "periodic",
                "a periodic box does not apply to sky catalogues",
            ));
        }
        for k in 0..3 {
            if req.bins.rmax() > 0.5 * (hi[k] - lo[k]) {
                return Err(Error::param(
                    "rmax",
                    format!(
                        "{} exceeds half the period {} (the minimum image is ambiguous beyond L/2)",
                        req.bins.rmax(),
                        hi[k] - lo[k]
                    ),
                ));
            }
        }
    }
    if req.jackknife == 0 {
        return Err(Error::param("jackknife", "needs at least 1 region"));
    }
    let mut data = data;
    let mut data2 = data2;
    let mut randoms = match randoms {
        Randoms::None => None,
        Randoms::Given(c) => Some(c),
        Randoms::Factor(k) => {
            if !(k.is_finite() && k > 0.0) {
                return Err(Error::param(
                    "random_factor",
                    format!("must be positive, got {k}"),
                ));
            }
            let n = ((data.points.len() as f64) * k).round().max(1.0) as usize;
            Some(if let Some(sky) = &data.sky {
                let (s, w) = random_shuffled(sky, data.points.w.as_deref(), n, req.seed)?;
                let points = s.to_points(w)?;
                Catalogue {
                    points,
                    sky: Some(s),
                }
            } else {
                let (lo, hi) = req.bx.ok_or_else(|| {
                    Error::param(
                        "random_factor",
                        "generated randoms with Cartesian data need the box",
                    )
                })?;
                let mut p = random_box(n, lo, hi, req.seed)?;
                if data.points.w.is_some() {
                    p.w = Some(vec![1.0; n]);
                }
                Catalogue::cartesian(p)
            })
        }
    };
    let estimator = req.estimator.unwrap_or(match (&randoms, &data2) {
        (Some(_), None) => Estimator::LandySzalay,
        _ => Estimator::Natural,
    });
    let k = req.jackknife;
    if k > 1 {
        if let Some(sky) = &data.sky {
            // Equal-count sky regions: nd declination bands × k / nd right-ascension cuts, of
            // the randoms' footprint when they are on the sky.
            let reference = randoms
                .as_ref()
                .and_then(|r| r.sky.clone())
                .unwrap_or_else(|| sky.clone());
            let nd = (1..=k)
                .filter(|d| k.is_multiple_of(*d) && d * d <= k)
                .max()
                .unwrap_or(1);
            let regions = SkyRegions::new(
                &reference,
                nd,
                k / nd,
                super::experiments::ra_origin(&reference),
            )?;
            let sky = sky.clone();
            let label = |c: &mut Catalogue| -> Result<()> {
                let l = regions.labels(c.sky.as_ref().unwrap_or(&sky));
                c.points = c.points.clone().with_regions(l)?;
                Ok(())
            };
            label(&mut data)?;
            if let Some(r) = randoms.as_mut() {
                label(r)?;
            }
            if let Some(d2) = data2.as_mut() {
                label(d2)?;
            }
        } else {
            // Box sub-volumes of the box, else of the bounds of data and randoms.
            let (lo, hi) = match req.bx {
                Some(b) => b,
                None => {
                    let (mut lo, mut hi) = data.points.bounds().unwrap_or(([0.0; 3], [1.0; 3]));
                    for s in std::iter::once(&data).chain(randoms.as_ref()) {
                        if let Some((l, h)) = s.points.bounds() {
                            for a in 0..3 {
                                lo[a] = lo[a].min(l[a]);
                                hi[a] = hi[a].max(h[a]);
                            }
                        }
                    }
                    (lo, hi)
                }
            };
            let f = factor_regions(k);
            let label = |c: &mut Catalogue| -> Result<()> {
                let l = box_regions(&c.points, lo, hi, f);
                c.points = c.points.clone().with_regions(l)?;
                Ok(())
            };
            label(&mut data)?;
            if let Some(r) = randoms.as_mut() {
                label(r)?;
            }
            if let Some(d2) = data2.as_mut() {
                label(d2)?;
            }
        }
    }
    let analysis = Analysis {
        bins: req.bins.clone(),
        estimator,
        boundary,
        jackknife: k,
        fit: req.fit,
        refine: super::PAIRCOUNT_REFINE,
    };
    let result = correlate(
        &data.points,
        data2.as_ref().map(|d| &d.points),
        randoms.as_ref().map(|r| &r.points),
        &analysis,
    )?;
    if let Some(Err(e)) = &result.fit {
        return Err(Error::Numerical(format!("power-law fit: {e}")));
    }
    Ok(XiOutcome {
        result,
        estimator,
        boundary,
        n_data: data.points.len(),
        n_randoms: randoms.as_ref().map_or(0, |r| r.points.len()),
        weight_sums: data.points.weight_sums(),
    })
}
