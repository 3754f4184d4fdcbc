//! Inputs shared by the functions of the package: points borrowed from numpy, the domain, and
//! numpy arrays handed out without copies.

use crate::errors::value_error;
use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vorocosm::cells::{Amplify, AmplifyOf, Domain, Tessellation};
use vorocosm::geom::Vec3;
use vorocosm::seeds::Lattice;
use vorocosm::Error;

/// The `(N, 3)` float64 C-contiguous array as seed coordinates, borrowed (no copy).
///
/// # Errors
/// `ValueError` for another shape or a non-contiguous array (the Python layer converts
/// anything else once with `numpy.ascontiguousarray` before calling).
pub fn points_slice<'a>(points: &'a PyReadonlyArray2<'_, f64>) -> PyResult<&'a [Vec3]> {
    let shape = points.shape();
    if shape[1] != 3 {
        return Err(value_error(format!(
            "points must be an (N, 3) array, got shape ({}, {})",
            shape[0], shape[1]
        )));
    }
    let flat = points
        .as_slice()
        .map_err(|_| value_error("points must be C-contiguous"))?;
    Ok(bytemuck::cast_slice(flat))
}

/// The domain options of `cells`, `sections` and `mesh`: the box, periodicity and the paper's
/// amplify guard, as the command line's `--box`, `--periodic` and `--amplify`.
#[derive(Clone, Copy, Debug)]
pub struct DomainArgs {
    /// The analysis box.
    pub lo: Vec3,
    /// The analysis box.
    pub hi: Vec3,
    /// Fully periodic box.
    pub periodic: bool,
    /// The guard: seeds fill the box scaled about its centre (sides × F^(1/3) when F multiplies
    /// the volume, the command line's default; sides × F otherwise); only cells of seeds in the
    /// analysis box are reported.
    pub amplify: Option<Amplify>,
    /// The seeds are the generated lattice `(kind, k)` of the domain the seeds fill, tessellated
    /// in its exact integer frame ([`Tessellation::lattice`], the command line's `--lattice KIND
    /// --per-side K`): every cell the exact polyhedron at any `k` and side. The points handed
    /// in are then that lattice's rounded coordinates (for ids and counts only).
    pub lattice: Option<(Lattice, usize)>,
}

impl DomainArgs {
    /// The domain options as the Python wrappers pass them (`amplify` as `(factor, reading)`).
    ///
    /// # Errors
    /// An unknown amplify reading (see [`amplify_arg`]).
    pub fn from_py(
        lo: Vec3,
        hi: Vec3,
        periodic: bool,
        amplify: Option<(f64, String)>,
    ) -> PyResult<DomainArgs> {
        Ok(DomainArgs {
            lo,
            hi,
            periodic,
            amplify: amplify_arg(amplify)?,
            lattice: None,
        })
    }

    /// The same options with the exact lattice `(kind, k)` as the seeds (see
    /// [`DomainArgs::lattice`]); `None` keeps the points as given.
    ///
    /// # Errors
    /// `ValueError` for an unknown lattice kind.
    pub fn with_lattice(mut self, lattice: Option<(String, usize)>) -> PyResult<DomainArgs> {
        if let Some((kind, k)) = lattice {
            let kind: Lattice = kind.parse().map_err(|e: String| value_error(e))?;
            self.lattice = Some((kind, k));
        }
        Ok(self)
    }

    /// The analysis domain (the box the user gave).
    pub fn base(&self) -> Domain {
        if self.periodic {
            Domain::periodic(self.lo, self.hi)
        } else {
            Domain::walls(self.lo, self.hi)
        }
    }

    /// The domain the seeds fill (the amplified box under a guard).
    ///
    /// # Errors
    /// A degenerate box, an invalid factor, or a guard on a periodic box.
    pub fn domain(&self) -> vorocosm::Result<Domain> {
        let base = self.base();
        base.validate()?;
        match self.amplify {
            Some(_) if self.periodic => Err(Error::param(
                "amplify",
                "the guard is for boxes with walls; a periodic box needs none",
            )),
            Some(a) => {
                let d = base.with_amplify(a)?;
                d.validate()?;
                Ok(d)
            }
            None => Ok(base),
        }
    }

    /// Validates `xyz` in the domain and builds the tessellation (ids = rows of `xyz`); under a
    /// guard only the cells of seeds in the analysis box are reported.
    ///
    /// # Errors
    /// Any invalid input, with the command line's messages.
    pub fn tessellation(&self, xyz: &[Vec3]) -> vorocosm::Result<Tessellation> {
        // A guarded domain carries its inner box: the tessellation reports those cells only.
        match self.lattice {
            Some((kind, k)) => {
                let t = Tessellation::lattice(kind, k, self.domain()?)?;
                if t.len() != xyz.len() {
                    return Err(Error::Internal(format!(
                        "the lattice has {} seeds but {} points were passed",
                        t.len(),
                        xyz.len()
                    )));
                }
                Ok(t)
            }
            None => Tessellation::from_points(xyz, self.domain()?),
        }
    }

    /// The amplify factor alone (for metadata), `None` without a guard.
    pub fn amplify_factor(&self) -> Option<f64> {
        self.amplify.map(|a| a.factor)
    }

    /// Records the domain in a result dictionary (`box`, `periodic`, `amplify`).
    pub fn record(&self, d: &Bound<'_, PyDict>) -> PyResult<()> {
        d.set_item("box", (self.lo.to_vec(), self.hi.to_vec()))?;
        d.set_item("periodic", self.periodic)?;
        d.set_item("amplify", self.amplify_factor())?;
        d.set_item("amplify_of", self.amplify.map(|a| a.of.name()))?;
        d.set_item(
            "lattice",
            self.lattice
                .map(|(kind, k)| (format!("{kind:?}").to_lowercase(), k)),
        )?;
        Ok(())
    }
}

/// The `amplify` argument of the native functions, `(factor, "volume" | "side")` or `None`.
///
/// # Errors
/// `ValueError` for an unknown reading.
pub fn amplify_arg(a: Option<(f64, String)>) -> PyResult<Option<Amplify>> {
    match a {
        None => Ok(None),
        Some((factor, of)) => {
            let of: AmplifyOf = of.parse().map_err(value_error)?;
            Ok(Some(Amplify { factor, of }))
        }
    }
}

/// Moves a vector into a 1-D numpy array (no copy) stored under `key`.
pub fn put<T: numpy::Element>(d: &Bound<'_, PyDict>, key: &str, v: Vec<T>) -> PyResult<()> {
    d.set_item(key, v.into_pyarray(d.py()))
}

/// Moves a vector of triples into an `(n, 3)` numpy array (no copy: the buffer is reinterpreted
/// and reshaped in place) stored under `key`.
pub fn put3<T: numpy::Element + bytemuck::Pod>(
    d: &Bound<'_, PyDict>,
    key: &str,
    v: Vec<[T; 3]>,
) -> PyResult<()> {
    let n = v.len();
    let flat: Vec<T> = bytemuck::allocation::cast_vec(v);
    let a = flat.into_pyarray(d.py()).reshape([n, 3])?;
    d.set_item(key, a)
}

/// `Vec<u32>`-style counts as the int64 offsets numpy indexes with.
pub fn offsets_i64(counts: impl Iterator<Item = usize>) -> Vec<i64> {
    let mut out = vec![0i64];
    let mut at = 0i64;
    for c in counts {
        at += c as i64;
        out.push(at);
    }
    out
}
