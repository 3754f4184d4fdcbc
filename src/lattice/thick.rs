//! The paper's thick faces: the probability grid `P(i,j,k) = p(x)`, `x` the distance of lattice
//! point `(i,j,k)` to the nearest face and `p` a Gaussian of standard deviation σ (eq.
//! gaussian: `p(x) = exp(−x²/2σ²)/(σ√(2π))`), computed both ways:
//!
//! * **the paper's**: `x` = distance to the nearest *face pixel* — an exact Euclidean distance
//!   transform of the face-pixel mask (Felzenszwalb–Huttenlocher lower envelopes, one pass per
//!   axis, anisotropic spacings allowed);
//! * **exact**: `x` = distance to the nearest exact face polygon ([`FaceDistance`]).
//!
//! The distance transform needs the whole grid: 4 bytes per lattice point (`f32`), refused
//! beforehand when that exceeds the memory limit. The exact distances stream with a second
//! labelling pass.

use super::exact::FaceDistance;
use super::grid::LatticeSpec;
use super::label::Labeller;
use super::volume::{IndexBox, Neighbourhood, VolumeScan};
use crate::cells::Tessellation;
use crate::error::{Error, Result};
use rayon::prelude::*;

/// Squared distances along one line: `d[q] = min_p w(q − p)² + f[p]` (lower envelope of
/// parabolas; `f[p] = ∞` where there is no site). `v`, `z` are scratch of `n` and `n + 1`.
pub fn edt_1d(f: &[f64], w: f64, d: &mut [f64], v: &mut Vec<usize>, z: &mut Vec<f64>) {
    let n = f.len();
    v.clear();
    z.clear();
    for q in 0..n {
        if !f[q].is_finite() {
            continue;
        }
        let fq = f[q] + w * (q * q) as f64;
        while let Some(&p) = v.last() {
            let fp = f[p] + w * (p * p) as f64;
            let s = (fq - fp) / (2.0 * w * (q - p) as f64);
            if s <= *z.last().unwrap_or(&f64::NEG_INFINITY) {
                v.pop();
                z.pop();
            } else {
                break;
            }
        }
        let s = match v.last() {
            None => f64::NEG_INFINITY,
            Some(&p) => {
                let fp = f[p] + w * (p * p) as f64;
                (fq - fp) / (2.0 * w * (q - p) as f64)
            }
        };
        v.push(q);
        z.push(s);
    }
    if v.is_empty() {
        d.iter_mut().for_each(|x| *x = f64::INFINITY);
        return;
    }
    let mut j = 0;
    for (q, dq) in d.iter_mut().enumerate() {
        while j + 1 < v.len() && z[j + 1] < q as f64 {
            j += 1;
        }
        let p = v[j];
        let t = q as f64 - p as f64;
        *dq = w * t * t + f[p];
    }
}

/// Options of [`thick_faces`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ThickParams {
    /// σ of the Gaussian (length units of the domain).
    pub sigma: f64,
    /// Face-pixel definition.
    pub neighbourhood: Neighbourhood,
}

/// The two probability grids compared (see the module docs). Distances in units of the
/// smallest spacing δ unless named otherwise.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ThickReport {
    /// Lattice points.
    pub points: u64,
    /// σ.
    pub sigma: f64,
    /// Mean distance to the nearest face pixel (δ).
    pub mean_distance_paper: f64,
    /// Mean distance to the nearest exact face (δ).
    pub mean_distance_exact: f64,
    /// Mean of (paper − exact) (δ).
    pub mean_difference: f64,
    /// RMS of (paper − exact) (δ).
    pub rms_difference: f64,
    /// Largest |paper − exact| (δ).
    pub max_abs_difference: f64,
    /// Mean of P over the lattice, paper's.
    pub mean_p_paper: f64,
    /// Mean of P, exact.
    pub mean_p_exact: f64,
    /// `√(Σ(P_paper − P_exact)²/Σ P_exact²)`.
    pub relative_l2_p: f64,
    /// Cells whose faces were computed for the exact distances.
    pub cells: usize,
    /// Bytes of the distance-transform grid.
    pub grid_bytes: u64,
    /// The middle layer of both grids (for figures).
    #[serde(skip)]
    pub mid_cut: Option<MidCut>,
}

/// One layer of both probability grids.
#[derive(Clone, Debug, PartialEq)]
pub struct MidCut {
    /// Its z index.
    pub z: usize,
    /// Extent in x.
    pub nx: usize,
    /// Extent in y.
    pub ny: usize,
    /// P the paper's way, `(i, j)` order, i slowest.
    pub paper: Vec<f32>,
    /// P exactly, same order.
    pub exact: Vec<f32>,
}

/// Per-row partial sums of the comparison (see `thick_faces`).
type RowAcc = ([f64; 8], f64, Vec<(f32, f32)>);

/// Bytes [`thick_faces`] allocates for its grid.
pub fn thick_grid_bytes(spec: &LatticeSpec) -> u64 {
    spec.n_points() as u64 * 4
}

/// Computes both probability grids over the whole lattice and compares them.
///
/// # Errors
/// σ not positive, a lattice larger than `memory_limit` bytes (checked before allocating), or
/// an error of the engine.
pub fn thick_faces(
    t: &Tessellation,
    l: &Labeller,
    spec: &LatticeSpec,
    params: &ThickParams,
    memory_limit: u64,
) -> Result<ThickReport> {
    if !(params.sigma.is_finite() && params.sigma > 0.0) {
        return Err(Error::param("sigma", "must be positive"));
    }
    let need = thick_grid_bytes(spec) + VolumeScan::memory_bytes(&IndexBox::all(spec));
    if need > memory_limit {
        return Err(Error::param(
            "pixels",
            format!(
                "the thick-face grid of {}^3 points needs {:.2} GB, more than the {:.2} GB available",
                spec.pixels,
                need as f64 / 1e9,
                memory_limit as f64 / 1e9
            ),
        ));
    }
    let p = spec.pixels;
    let range = IndexBox::all(spec);
    let scan = VolumeScan {
        labeller: l,
        spec,
        range,
        neighbourhood: params.neighbourhood,
    };
    // Layout (z, i, j): j fastest.
    let layer = p * p;
    let mut g = vec![f32::INFINITY; p * layer];
    scan.run(|ly| {
        let base = ly.z * layer;
        for (k, &f) in ly.face.iter().enumerate() {
            if f != 0 {
                g[base + k] = 0.0;
            }
        }
        Ok(())
    })?;
    let w = spec.delta.map(|d| d * d);
    // Along j (contiguous) and i (stride p), layer by layer.
    g.par_chunks_mut(layer).for_each(|lay| {
        let (mut f, mut d) = (vec![0.0; p], vec![0.0; p]);
        let (mut v, mut z) = (Vec::new(), Vec::new());
        for i in 0..p {
            for j in 0..p {
                f[j] = lay[i * p + j] as f64;
            }
            edt_1d(&f, w[1], &mut d, &mut v, &mut z);
            for j in 0..p {
                lay[i * p + j] = d[j] as f32;
            }
        }
        for j in 0..p {
            for i in 0..p {
                f[i] = lay[i * p + j] as f64;
            }
            edt_1d(&f, w[0], &mut d, &mut v, &mut z);
            for i in 0..p {
                lay[i * p + j] = d[i] as f32;
            }
        }
    });
    // Along z (stride p²): columns in parallel batches, scattered back in order.
    let batch = 4096usize;
    let mut c0 = 0;
    while c0 < layer {
        let c1 = (c0 + batch).min(layer);
        let cols: Vec<Vec<f32>> = (c0..c1)
            .into_par_iter()
            .map(|c| {
                let f: Vec<f64> = (0..p).map(|zz| g[zz * layer + c] as f64).collect();
                let mut d = vec![0.0; p];
                let (mut v, mut z) = (Vec::new(), Vec::new());
                edt_1d(&f, w[2], &mut d, &mut v, &mut z);
                d.into_iter().map(|x| x as f32).collect()
            })
            .collect();
        for (k, col) in cols.into_iter().enumerate() {
            for (zz, x) in col.into_iter().enumerate() {
                g[zz * layer + c0 + k] = x;
            }
        }
        c0 = c1;
    }
    // Second pass: exact distances, compared point by point.
    let dmin = spec.min_delta();
    let s2 = 2.0 * params.sigma * params.sigma;
    let norm = 1.0 / (params.sigma * (2.0 * std::f64::consts::PI).sqrt());
    let prob = |x: f64| norm * (-(x * x) / s2).exp();
    let mut fd = FaceDistance::new(t);
    let mut acc = [0.0f64; 8];
    let mut maxd = 0.0f64;
    let zmid = p / 2;
    let mut mid = None;
    scan.run(|ly| {
        let mut labels: Vec<u32> = ly.labels.to_vec();
        labels.sort_unstable();
        labels.dedup();
        fd.ensure(t, &labels)?;
        let base = ly.z * layer;
        let fdr = &fd;
        let rows: Vec<Result<RowAcc>> = (0..ly.nx)
            .into_par_iter()
            .map(|i| {
                let mut a = [0.0f64; 8];
                let mut mx = 0.0f64;
                let mut cut = Vec::new();
                for j in 0..ly.ny {
                    let k = i * ly.ny + j;
                    let x = spec.point(i, j, ly.z);
                    let de = fdr
                        .distance(ly.labels[k], &x)
                        .ok_or_else(|| Error::Internal("cell missing for a label".into()))?;
                    let dp = (g[base + k] as f64).sqrt();
                    let (pp, pe) = (prob(dp), prob(de));
                    let diff = (dp - de) / dmin;
                    a[0] += dp / dmin;
                    a[1] += de / dmin;
                    a[2] += diff;
                    a[3] += diff * diff;
                    a[4] += pp;
                    a[5] += pe;
                    a[6] += (pp - pe) * (pp - pe);
                    a[7] += pe * pe;
                    mx = mx.max(diff.abs());
                    if ly.z == zmid {
                        cut.push((pp as f32, pe as f32));
                    }
                }
                Ok((a, mx, cut))
            })
            .collect();
        let mut cut_p = Vec::new();
        let mut cut_e = Vec::new();
        for r in rows {
            let (a, mx, cut) = r?;
            for (s, x) in acc.iter_mut().zip(a) {
                *s += x;
            }
            maxd = maxd.max(mx);
            for (pp, pe) in cut {
                cut_p.push(pp);
                cut_e.push(pe);
            }
        }
        if ly.z == zmid {
            mid = Some(MidCut {
                z: ly.z,
                nx: ly.nx,
                ny: ly.ny,
                paper: cut_p,
                exact: cut_e,
            });
        }
        Ok(())
    })?;
    let n = spec.n_points() as f64;
    Ok(ThickReport {
        points: spec.n_points() as u64,
        sigma: params.sigma,
        mean_distance_paper: acc[0] / n,
        mean_distance_exact: acc[1] / n,
        mean_difference: acc[2] / n,
        rms_difference: (acc[3] / n).sqrt(),
        max_abs_difference: maxd,
        mean_p_paper: acc[4] / n,
        mean_p_exact: acc[5] / n,
        relative_l2_p: (acc[6] / acc[7]).sqrt(),
        cells: fd.len(),
        grid_bytes: thick_grid_bytes(spec),
        mid_cut: mid,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edt_1d_matches_brute_force() {
        let f = [
            f64::INFINITY,
            0.0,
            f64::INFINITY,
            f64::INFINITY,
            2.0,
            f64::INFINITY,
            0.0,
            f64::INFINITY,
        ];
        let mut d = vec![0.0; f.len()];
        let (mut v, mut z) = (Vec::new(), Vec::new());
        edt_1d(&f, 0.25, &mut d, &mut v, &mut z);
        for (q, &dq) in d.iter().enumerate() {
            let b = (0..f.len())
                .map(|p| 0.25 * ((q as f64) - p as f64).powi(2) + f[p])
                .fold(f64::INFINITY, f64::min);
            assert!((dq - b).abs() < 1e-12, "{q}: {dq} vs {b}");
        }
        let none = [f64::INFINITY; 4];
        let mut d = vec![0.0; 4];
        edt_1d(&none, 1.0, &mut d, &mut v, &mut z);
        assert!(d.iter().all(|x| x.is_infinite()));
    }
}
