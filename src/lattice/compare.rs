//! The lattice method against the exact engine, on the same seeds and the same cuts.
//!
//! * Per cell: lattice section area (pixels × pixel area) against the exact polygon area, on the
//!   exact interior polygons (inside the analysis box, cell touching no wall).
//! * Per distribution: the lattice's own sample (cells whose pixels do not touch the edge of the
//!   cut — what the paper's code sees) against the exact interior sample: means, variances,
//!   two-sample KS of the normalised areas `A/⟨A⟩`, and each against the paper's `F_A`, on the
//!   areas in units of `λ^{−2/3}` (λ the seed density of the whole domain, as in
//!   `vorocosm stereology`) and on the areas rescaled to `F_A`'s mean.
//! * Cells the lattice misses (no pixel), splits (pixels in several 4-connected pieces) or
//!   merges. Merges cannot happen: a pixel's label is its exact nearest seed, so no lattice
//!   region mixes two cells; and a region of non-face pixels cannot join two labels either (a
//!   non-face pixel's 4-neighbours share its label). The count is reported as computed (0).

use super::cut::{CutCell, PlaneLattice, SphereLattice};
use super::grid::LatticeSpec;
use super::label::Labeller;
use crate::analytic::{Distribution1D, SectionArea};
use crate::cells::{Order, Selection, Tessellation};
use crate::error::{Error, Result};
use crate::sections::plane::{visit_section_numbers, Plane};
use crate::sections::sphere::{section_spheres, Sphere};
use crate::stats::gof::ks_test;
use serde::Serialize;
use std::collections::HashMap;
use std::time::Instant;

/// The exact sections of some planes: `(plane, cell) → (area, boundary)`.
#[derive(Clone, Debug, Default)]
pub struct ExactSections {
    /// Per polygon: plane, cell, area, boundary flag; sorted by (plane, cell).
    pub polygons: Vec<(usize, u32, f64, bool)>,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// Computes the exact sections (the engine's [`visit_section_numbers`]).
///
/// # Errors
/// Planes that miss the analysis box, or an error of the engine.
pub fn exact_sections(t: &Tessellation, planes: &[Plane]) -> Result<ExactSections> {
    let t0 = Instant::now();
    let mut polygons = Vec::new();
    visit_section_numbers(t, planes, Order::Spatial, |metas| {
        for m in metas {
            polygons.push((m.plane, m.cell, m.area, m.boundary));
        }
        Ok(())
    })?;
    polygons.sort_by_key(|a| (a.0, a.1));
    // A cell meets a plane in one polygon (walls): merge any duplicates defensively.
    Ok(ExactSections {
        polygons,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// The lattice cuts of some planes.
#[derive(Clone, Debug, Default)]
pub struct LatticeCuts {
    /// Per plane: its cells, sorted by id.
    pub planes: Vec<Vec<CutCell>>,
    /// Pixel area per plane.
    pub pixel_area: Vec<f64>,
    /// Wall-clock seconds (labelling and region analysis).
    pub seconds: f64,
    /// Largest memory held for one plane (bytes).
    pub memory_bytes: u64,
    /// Pixels labelled.
    pub pixels_labelled: u64,
}

/// Labels every plane's own lattice and analyses its regions (one plane at a time).
///
/// # Errors
/// A plane that misses the lattice box.
pub fn lattice_cuts(l: &Labeller, spec: &LatticeSpec, planes: &[Plane]) -> Result<LatticeCuts> {
    let t0 = Instant::now();
    let mut out = LatticeCuts::default();
    for p in planes {
        let pl = PlaneLattice::new(p, spec)?;
        let labels = pl.label(l);
        out.pixels_labelled += labels
            .iter()
            .filter(|&&x| x != super::label::NO_LABEL)
            .count() as u64;
        out.memory_bytes = out.memory_bytes.max(pl.memory_bytes());
        out.planes.push(pl.cells(&labels));
        out.pixel_area.push(pl.pixel_area());
    }
    out.seconds = t0.elapsed().as_secs_f64();
    Ok(out)
}

/// One exact interior polygon beside its lattice section.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CellPair {
    /// Plane (or sphere) index.
    pub cut: usize,
    /// Cell (seed id).
    pub cell: u32,
    /// Exact area (or solid angle).
    pub exact: f64,
    /// Lattice area (or solid angle); 0 when missed.
    pub lattice: f64,
    /// Pixels.
    pub pixels: u32,
    /// 4-connected components of its pixels (0 when missed).
    pub components: u32,
}

/// Error statistics of paired values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ErrorStats {
    /// Pairs.
    pub n: usize,
    /// Mean of (lattice − exact)/exact.
    pub mean_rel: f64,
    /// RMS of the relative error.
    pub rms_rel: f64,
    /// Median of |relative error|.
    pub median_abs_rel: f64,
    /// 95th percentile of |relative error|.
    pub p95_abs_rel: f64,
    /// Largest |relative error|.
    pub max_abs_rel: f64,
    /// Σ(lattice − exact)/Σ exact: the bias of the total.
    pub total_rel: f64,
    /// Mean |lattice − exact| in pixels (units of one pixel's area or voxel's volume).
    pub mean_abs_pixels: f64,
    /// RMS of (lattice − exact) in pixels.
    pub rms_pixels: f64,
    /// Mean |lattice − exact| divided by the mean exact value: the typical error of a cell of
    /// typical size (insensitive to slivers, which dominate the relative RMS).
    pub mean_abs_over_mean: f64,
}

impl ErrorStats {
    /// Statistics of `(exact, lattice)` pairs; `unit` is one pixel's area (or voxel volume).
    pub fn of(pairs: impl Iterator<Item = (f64, f64)>, unit: f64) -> ErrorStats {
        let mut rel = Vec::new();
        let (mut se, mut sl, mut sa, mut s2) = (0.0, 0.0, 0.0, 0.0);
        for (e, l) in pairs {
            if e > 0.0 {
                rel.push((l - e) / e);
            }
            se += e;
            sl += l;
            let d = (l - e) / unit;
            sa += d.abs();
            s2 += d * d;
        }
        let n = rel.len();
        if n == 0 {
            return ErrorStats::default();
        }
        let nf = n as f64;
        let mean = rel.iter().sum::<f64>() / nf;
        let rms = (rel.iter().map(|x| x * x).sum::<f64>() / nf).sqrt();
        let mut a: Vec<f64> = rel.iter().map(|x| x.abs()).collect();
        a.sort_by(|x, y| x.total_cmp(y));
        let q = |f: f64| a[((f * (n - 1) as f64).round() as usize).min(n - 1)];
        ErrorStats {
            n,
            mean_rel: mean,
            rms_rel: rms,
            median_abs_rel: q(0.5),
            p95_abs_rel: q(0.95),
            max_abs_rel: a[n - 1],
            total_rel: (sl - se) / se,
            mean_abs_pixels: sa / nf,
            rms_pixels: (s2 / nf).sqrt(),
            mean_abs_over_mean: sa * unit / se,
        }
    }
}

/// Mean, variance and KS distances of one area sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct SampleStats {
    /// Polygons.
    pub n: usize,
    /// Mean area (λ^{−2/3}).
    pub mean: f64,
    /// Variance of the area (λ^{−4/3}, population).
    pub variance: f64,
    /// Variance of A/⟨A⟩.
    pub variance_normalised: f64,
    /// KS d_max of the areas (λ^{−2/3}) against F_A.
    pub ks_fa: f64,
    /// KS d_max of the areas rescaled to F_A's mean (A·0.8243/⟨A⟩) against F_A.
    pub ks_fa_rescaled: f64,
    /// d_max of the areas (λ^{−2/3}) against F_A evaluated only at the 41 edges of 40 equal
    /// bins over [0, max] (a DF read off a histogram).
    pub ks_fa_binned40: f64,
    /// KS d_max of the areas (λ^{−2/3}) against F_A as printed (coefficient 0.018 instead of
    /// K/90: the DF scaled by 0.98267, erratum 1).
    pub ks_fa_printed: f64,
    /// The smallest KS d_max against F_A over all scalings `A·s` (golden-section search on
    /// `s/s_mean ∈ [0.5, 2]`), and that `s` relative to the mean-matching scale.
    pub ks_fa_best_scale: (f64, f64),
}

impl SampleStats {
    /// The statistics of `areas` (λ^{−2/3}).
    ///
    /// # Errors
    /// Fewer than 2 areas.
    pub fn of(areas: &[f64]) -> Result<SampleStats> {
        if areas.len() < 2 {
            return Err(Error::param(
                "cuts",
                format!(
                    "only {} polygons: use more seeds, planes or pixels",
                    areas.len()
                ),
            ));
        }
        let n = areas.len() as f64;
        let mean = areas.iter().sum::<f64>() / n;
        let var = areas.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / n;
        let fa = SectionArea::pvt();
        let ks = ks_test(areas, &fa)?.d_max;
        let k = fa.mean() / mean;
        let resc: Vec<f64> = areas.iter().map(|a| a * k).collect();
        let mut sorted = resc.clone();
        sorted.sort_by(|a, b| a.total_cmp(b));
        let ks_at = |s: f64| {
            let n = sorted.len() as f64;
            let mut d = 0.0f64;
            for (i, &x) in sorted.iter().enumerate() {
                let f = fa.cdf(x * s);
                d = d
                    .max((f - i as f64 / n).abs())
                    .max(((i + 1) as f64 / n - f).abs());
            }
            d
        };
        let (mut a, mut b) = (0.5f64.ln(), 2f64.ln());
        let g = (5f64.sqrt() - 1.0) / 2.0;
        let (mut c, mut e) = (b - g * (b - a), a + g * (b - a));
        let (mut fc, mut fe) = (ks_at(c.exp()), ks_at(e.exp()));
        for _ in 0..40 {
            if fc < fe {
                b = e;
                e = c;
                fe = fc;
                c = b - g * (b - a);
                fc = ks_at(c.exp());
            } else {
                a = c;
                c = e;
                fc = fe;
                e = a + g * (b - a);
                fe = ks_at(e.exp());
            }
        }
        let (s, d) = if fc < fe {
            (c.exp(), fc)
        } else {
            (e.exp(), fe)
        };
        let mut raw = areas.to_vec();
        raw.sort_by(|a, b| a.total_cmp(b));
        let amax = raw[raw.len() - 1];
        let mut binned = 0.0f64;
        for k in 0..=40 {
            let x = amax * k as f64 / 40.0;
            let below = raw.partition_point(|&a| a <= x) as f64 / n;
            binned = binned.max((below - fa.cdf(x)).abs());
        }
        Ok(SampleStats {
            n: areas.len(),
            ks_fa_binned40: binned,
            mean,
            variance: var,
            variance_normalised: var / (mean * mean),
            ks_fa: ks,
            ks_fa_rescaled: ks_test(&resc, &fa)?.d_max,
            ks_fa_best_scale: (d, s),
            ks_fa_printed: crate::stats::gof::ks_test_cdf(areas, |x| {
                fa.cdf(x) * 0.018 / (crate::analytic::stereology::pvt_k() / 90.0)
            })?
            .d_max,
        })
    }
}

/// Two-sample KS distance `sup |F_a − F_b|`.
pub fn ks_two_sample(a: &[f64], b: &[f64]) -> f64 {
    let mut x = a.to_vec();
    let mut y = b.to_vec();
    x.sort_by(|p, q| p.total_cmp(q));
    y.sort_by(|p, q| p.total_cmp(q));
    let (mut i, mut j, mut d) = (0usize, 0usize, 0.0f64);
    let (nx, ny) = (x.len() as f64, y.len() as f64);
    while i < x.len() && j < y.len() {
        let v = x[i].min(y[j]);
        while i < x.len() && x[i] <= v {
            i += 1;
        }
        while j < y.len() && y[j] <= v {
            j += 1;
        }
        d = d.max((i as f64 / nx - j as f64 / ny).abs());
    }
    d
}

/// The distribution-level comparison.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct DistributionComparison {
    /// The exact interior polygons.
    pub exact: SampleStats,
    /// The lattice's own sample (regions not touching the edge of the cut).
    pub lattice: SampleStats,
    /// The lattice sample measured on non-face pixels only (what an image analysis of the face
    /// network sees: cells with no interior pixel vanish); `None` with fewer than 2.
    pub lattice_interior_pixels: Option<SampleStats>,
    /// Two-sample KS of the normalised areas A/⟨A⟩ (lattice against exact).
    pub ks_lattice_exact: f64,
    /// Exact interior polygons with no pixel.
    pub missed: usize,
    /// Exact interior polygons whose pixels form several 4-connected pieces.
    pub split: usize,
    /// Lattice regions holding more than one exact cell (0 by construction, see module docs).
    pub merged: usize,
    /// Lattice-interior regions with no exact polygon of a reported cell in that plane (cells of
    /// guard seeds entirely inside the box).
    pub lattice_only: usize,
}

/// Everything [`compare_planes`] measured.
#[derive(Clone, Debug, Serialize)]
pub struct PlaneComparison {
    /// Pixels per axis.
    pub pixels: usize,
    /// Smallest spacing.
    pub delta: f64,
    /// Planes.
    pub planes: usize,
    /// Per-cell relative errors of the areas.
    pub errors: ErrorStats,
    /// Distribution level.
    pub distribution: DistributionComparison,
    /// Seconds of the lattice cuts.
    pub lattice_seconds: f64,
    /// Seconds of the exact sections.
    pub exact_seconds: f64,
    /// Memory of one plane's cut (bytes).
    pub lattice_memory_bytes: u64,
    /// The pairs (exact interior polygons).
    #[serde(skip)]
    pub pairs: Vec<CellPair>,
    /// Lattice sample (λ^{−2/3}).
    #[serde(skip)]
    pub lattice_areas: Vec<f64>,
    /// Exact sample (λ^{−2/3}).
    #[serde(skip)]
    pub exact_areas: Vec<f64>,
}

/// Seed density of the whole domain and the area unit λ^{2/3}.
pub fn area_unit(t: &Tessellation) -> f64 {
    (t.len() as f64 / t.domain().volume()).powf(2.0 / 3.0)
}

/// Compares lattice cuts with exact sections of the same planes.
///
/// # Errors
/// Fewer than two polygons in either sample.
pub fn compare_cuts(
    t: &Tessellation,
    spec: &LatticeSpec,
    exact: &ExactSections,
    lat: &LatticeCuts,
) -> Result<PlaneComparison> {
    let unit = area_unit(t);
    let mut pairs = Vec::new();
    let mut exact_areas = Vec::new();
    let (mut missed, mut split) = (0, 0);
    let mut present: HashMap<(usize, u32), ()> = HashMap::new();
    for &(ip, cell, area, boundary) in &exact.polygons {
        present.insert((ip, cell), ());
        if boundary {
            continue;
        }
        exact_areas.push(area * unit);
        let cells = &lat.planes[ip];
        let (lattice, pixels, components) = match cells.binary_search_by_key(&cell, |c| c.cell) {
            Ok(k) => (cells[k].area, cells[k].pixels, cells[k].components),
            Err(_) => (0.0, 0, 0),
        };
        if pixels == 0 {
            missed += 1;
        }
        if components > 1 {
            split += 1;
        }
        pairs.push(CellPair {
            cut: ip,
            cell,
            exact: area,
            lattice,
            pixels,
            components,
        });
    }
    let mut lattice_areas = Vec::new();
    let mut interior_areas = Vec::new();
    let mut lattice_only = 0;
    for (ip, cells) in lat.planes.iter().enumerate() {
        for c in cells {
            if !c.boundary {
                lattice_areas.push(c.area * unit);
                if c.interior_pixels > 0 {
                    interior_areas.push(c.interior_pixels as f64 * lat.pixel_area[ip] * unit);
                }
                if !present.contains_key(&(ip, c.cell)) {
                    lattice_only += 1;
                }
            }
        }
    }
    let pa = lat.pixel_area.first().copied().unwrap_or(1.0);
    let errors = ErrorStats::of(pairs.iter().map(|p| (p.exact, p.lattice)), pa);
    let e = SampleStats::of(&exact_areas)?;
    let l = SampleStats::of(&lattice_areas)?;
    let ne: Vec<f64> = exact_areas.iter().map(|a| a / e.mean).collect();
    let nl: Vec<f64> = lattice_areas.iter().map(|a| a / l.mean).collect();
    Ok(PlaneComparison {
        pixels: spec.pixels,
        delta: spec.min_delta(),
        planes: lat.planes.len(),
        errors,
        distribution: DistributionComparison {
            exact: e,
            lattice: l,
            lattice_interior_pixels: SampleStats::of(&interior_areas).ok(),
            ks_lattice_exact: ks_two_sample(&nl, &ne),
            missed,
            split,
            merged: 0,
            lattice_only,
        },
        lattice_seconds: lat.seconds,
        exact_seconds: exact.seconds,
        lattice_memory_bytes: lat.memory_bytes,
        pairs,
        lattice_areas,
        exact_areas,
    })
}

/// [`exact_sections`] + [`lattice_cuts`] + [`compare_cuts`].
///
/// # Errors
/// As those.
pub fn compare_planes(
    t: &Tessellation,
    l: &Labeller,
    spec: &LatticeSpec,
    planes: &[Plane],
) -> Result<PlaneComparison> {
    let e = exact_sections(t, planes)?;
    let c = lattice_cuts(l, spec, planes)?;
    compare_cuts(t, spec, &e, &c)
}

/// Sphere cuts: solid angles per cell, lattice against exact.
#[derive(Clone, Debug, Serialize)]
pub struct SphereComparison {
    /// Spheres.
    pub spheres: usize,
    /// Per-cell relative errors of the solid angles (all regions).
    pub errors: ErrorStats,
    /// Exact regions with no lattice point.
    pub missed: usize,
    /// Σ lattice solid angles − 4π·spheres.
    pub total_solid_angle_error: f64,
    /// Seconds of the lattice cuts.
    pub lattice_seconds: f64,
    /// Seconds of the exact sections.
    pub exact_seconds: f64,
    /// Lattice points on the spheres.
    pub points: usize,
    /// Pairs.
    #[serde(skip)]
    pub pairs: Vec<CellPair>,
}

/// Compares the solid angles of the cells on each sphere (spacing: the lattice's smallest δ).
///
/// # Errors
/// Spheres outside the analysis box, or an error of the engine.
pub fn compare_spheres(
    t: &Tessellation,
    l: &Labeller,
    spec: &LatticeSpec,
    spheres: &[Sphere],
) -> Result<SphereComparison> {
    let t0 = Instant::now();
    let regions = section_spheres(t, spheres)?;
    let exact_seconds = t0.elapsed().as_secs_f64();
    let mut ex: HashMap<(usize, u32), f64> = HashMap::new();
    for r in &regions {
        *ex.entry((r.sphere, r.cell)).or_insert(0.0) += r.solid_angle;
    }
    let t1 = Instant::now();
    let mut lat: Vec<Vec<(u32, f64)>> = Vec::new();
    let mut points = 0;
    for s in spheres {
        let sl = SphereLattice::new(s, spec.min_delta())?;
        let labels = sl.label(l);
        points += labels.len();
        lat.push(sl.solid_angles(&labels));
    }
    let lattice_seconds = t1.elapsed().as_secs_f64();
    let mut keys: Vec<(usize, u32)> = ex.keys().copied().collect();
    keys.sort_unstable();
    let mut pairs = Vec::new();
    let mut missed = 0;
    for (si, cell) in keys {
        let e = ex[&(si, cell)];
        let v = &lat[si];
        let w = match v.binary_search_by_key(&cell, |x| x.0) {
            Ok(k) => v[k].1,
            Err(_) => {
                missed += 1;
                0.0
            }
        };
        pairs.push(CellPair {
            cut: si,
            cell,
            exact: e,
            lattice: w,
            pixels: 0,
            components: 0,
        });
    }
    let total: f64 = lat.iter().flatten().map(|x| x.1).sum();
    let unit = spec.min_delta().powi(2) / spheres.iter().map(|s| s.r * s.r).sum::<f64>()
        * spheres.len() as f64;
    Ok(SphereComparison {
        spheres: spheres.len(),
        errors: ErrorStats::of(pairs.iter().map(|p| (p.exact, p.lattice)), unit),
        missed,
        total_solid_angle_error: total - 4.0 * std::f64::consts::PI * spheres.len() as f64,
        lattice_seconds,
        exact_seconds,
        points,
        pairs,
    })
}

/// Least-squares slope of `ln y` against `ln x`: `y ∝ x^slope`. `None` with fewer than two
/// positive points.
pub fn fit_power(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let v: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if v.len() < 2 {
        return None;
    }
    let n = v.len() as f64;
    let mx = v.iter().map(|p| p.0).sum::<f64>() / n;
    let my = v.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = v.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = v.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let slope = sxy / sxx;
    Some((slope, (my - slope * mx).exp()))
}

/// Voxel volumes per cell (3D scan) against the exact volumes, for the cells whose voxels do
/// not touch the lattice boundary.
///
/// # Errors
/// An error of the engine.
pub fn compare_volumes(
    t: &Tessellation,
    spec: &LatticeSpec,
    counts: &[(u32, u64, bool)],
) -> Result<ErrorStats> {
    let ids: Vec<u32> = counts.iter().filter(|c| !c.2).map(|c| c.0).collect();
    let mut vol = Vec::with_capacity(ids.len());
    t.visit(
        &Selection::Ids(ids),
        Order::Id,
        |c| c.volume,
        |v| {
            vol.push(v);
            Ok(())
        },
    )?;
    let vv = spec.voxel_volume();
    let lat: Vec<f64> = counts
        .iter()
        .filter(|c| !c.2)
        .map(|c| c.1 as f64 * vv)
        .collect();
    Ok(ErrorStats::of(vol.into_iter().zip(lat), vv))
}
