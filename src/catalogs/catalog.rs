//! A mock catalog: galaxies sampled on the tessellation, seen by an observer, cut by a survey
//! footprint and a photometric selection, as rows of a table.

use super::mags::{paper_magnitude, select_paper, select_physical, MagSampler, Photometry, Route};
use super::sample::{visit_galaxies_with, Galaxy, SampleParams, SampleStats, Structure, NO_GEN};
use super::sky::{galactic_from_vector, sky_from_cartesian, SkyCosmology};
use super::survey::{latitude_band, select_per_band, Survey, SurveyKind};
use crate::cells::{Selection, Tessellation};
use crate::error::{Error, Result};
use crate::geom::Vec3;
use crate::io::table::{Column, Dtype, RowEncoder};
use rand::RngExt;
use serde::Serialize;

/// Purpose tags of the per-galaxy random streams ([`Galaxy::rng`]).
pub mod purpose {
    /// The luminosity draw.
    pub const MAGNITUDE: u64 = 1;
    /// The paper route's acceptance uniform.
    pub const PAPER: u64 = 2;
    /// The radio-source draw (p_rs).
    pub const RADIO: u64 = 3;
    /// The latitude-band selection key (RC3).
    pub const BAND: u64 = 4;
}

/// One catalog row.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CatalogRow {
    /// Position (box unit).
    pub pos: Vec3,
    /// Right ascension (degrees).
    pub ra: f64,
    /// Declination (degrees).
    pub dec: f64,
    /// Comoving distance from the observer (box unit).
    pub distance: f64,
    /// Redshift (cosmological, from the distance).
    pub redshift: f64,
    /// Galactic longitude (degrees).
    pub l: f64,
    /// Galactic latitude (degrees).
    pub b: f64,
    /// Apparent magnitude (NaN without photometry).
    pub mag: f64,
    /// Absolute magnitude M − 5 log10 h (NaN without photometry).
    pub abs_mag: f64,
    /// Owner cell.
    pub cell: u32,
    /// Generators (see [`Galaxy::gens`]).
    pub gens: [i64; 4],
    /// Number of generators.
    pub n_gens: u8,
    /// Face area or edge length (0 for vertices).
    pub measure: f64,
    /// Offset from the structure (thick sampling).
    pub offset: f64,
    /// Random key of the galaxy's stream (for later selections).
    pub key: u64,
    /// Index in its element.
    pub index: u32,
}

impl CatalogRow {
    fn galaxy_rng(&self, purpose: u64) -> rand_pcg::Pcg64 {
        Galaxy {
            pos: self.pos,
            gens: self.gens,
            n_gens: self.n_gens,
            cell: self.cell,
            measure: self.measure,
            offset: self.offset,
            key: self.key,
            index: self.index,
        }
        .rng(purpose)
    }
}

/// What a catalog run needs besides the tessellation.
#[derive(Clone, Debug)]
pub struct CatalogParams {
    /// Sampling on the tessellation.
    pub sample: SampleParams,
    /// The survey (observer, footprint, distances).
    pub survey: Survey,
    /// Distance–redshift relation.
    pub cosmology: SkyCosmology,
    /// Photometric selection (`None`: every galaxy in the footprint is kept, no magnitudes).
    pub photometry: Option<Photometry>,
    /// The radio-source probability p_rs: keep each galaxy with this probability (the paper's
    /// N_rs = p_rs N_g subset).
    pub radio: Option<f64>,
}

/// Counters of a catalog run.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct CatalogStats {
    /// Sampling counters (galaxies drawn on the elements the survey may meet).
    pub sample: SampleStats,
    /// Galaxies inside the footprint.
    pub in_footprint: u64,
    /// Galaxies kept (after the photometric and radio selections).
    pub kept: u64,
}

impl CatalogParams {
    /// Checks the parameters.
    ///
    /// # Errors
    /// Bad sampling or photometric parameters, p_rs outside (0, 1].
    pub fn validate(&self) -> Result<()> {
        self.sample.validate()?;
        if let Some(p) = &self.photometry {
            p.validate()?;
        }
        if let Some(p) = self.radio {
            if !(p > 0.0 && p <= 1.0) {
                return Err(Error::param(
                    "radio",
                    format!("p_rs must be in (0, 1], got {p}"),
                ));
            }
        }
        Ok(())
    }
}

/// [`Survey::may_meet`] for an element whose galaxies are wrapped into a periodic box by
/// [`wrap`]: the element's ball may stick out of the period (faces crossing the box's faces), so
/// every periodic image of its (wrapped) centre is tried. With walls, the ball itself.
fn may_meet_periodic(survey: &Survey, t: &Tessellation, c: &Vec3, r: f64) -> bool {
    let d = t.domain();
    if !d.periodic {
        return survey.may_meet(c, r);
    }
    let w = wrap(c, t);
    let l = d.bounds.size();
    (0..27).any(|k| {
        let s = [k % 3, (k / 3) % 3, k / 9];
        let img: Vec3 = std::array::from_fn(|a| w[a] + (s[a] as f64 - 1.0) * l[a]);
        survey.may_meet(&img, r)
    })
}

fn wrap(p: &Vec3, t: &Tessellation) -> Vec3 {
    let d = t.domain();
    if !d.periodic {
        return *p;
    }
    let b = &d.bounds;
    std::array::from_fn(|k| {
        let l = b.hi[k] - b.lo[k];
        let mut x = p[k];
        if x < b.lo[k] {
            x += l * ((b.lo[k] - x) / l).ceil();
        }
        if x >= b.hi[k] {
            x -= l * ((x - b.hi[k]) / l).floor() + l;
        }
        x.clamp(b.lo[k], b.hi[k])
    })
}

/// Streams the catalog in seed-id order (the physical photometric route, or none) to `sink`,
/// one chunk of rows per cell. The paper's route and RC3's latitude bands need the whole
/// footprint sample: use [`collect_catalog`].
///
/// # Errors
/// Invalid parameters; errors of the tessellation, of redshifts or of the sink.
pub fn visit_catalog<S>(t: &Tessellation, cp: &CatalogParams, sink: S) -> Result<CatalogStats>
where
    S: FnMut(&[CatalogRow]) -> Result<()>,
{
    visit_catalog_in(t, &Selection::All, cp, sink)
}

/// [`visit_catalog`] on the cells of a selection (e.g. only the cells that can reach the
/// survey).
///
/// # Errors
/// As [`visit_catalog`].
pub fn visit_catalog_in<S>(
    t: &Tessellation,
    sel: &Selection,
    cp: &CatalogParams,
    mut sink: S,
) -> Result<CatalogStats>
where
    S: FnMut(&[CatalogRow]) -> Result<()>,
{
    visit_catalog_with(t, sel, cp, |_| (), |rows, _| sink(rows))
}

/// [`visit_catalog_in`] with a per-cell `post` step on the rows (run in parallel, e.g. to
/// format table rows) whose result goes to `sink` with the rows, in seed-id order.
///
/// # Errors
/// As [`visit_catalog`].
pub fn visit_catalog_with<P, T, S>(
    t: &Tessellation,
    sel: &Selection,
    cp: &CatalogParams,
    post: P,
    mut sink: S,
) -> Result<CatalogStats>
where
    P: Fn(&[CatalogRow]) -> T + Sync,
    T: Send,
    S: FnMut(&[CatalogRow], T) -> Result<()>,
{
    cp.validate()?;
    let sampler = match &cp.photometry {
        Some(p) => Some(MagSampler::new(&p.lf, p.abs_min, p.abs_max)?),
        None => None,
    };
    let paper = matches!(
        cp.photometry,
        Some(Photometry {
            route: Route::Paper,
            ..
        })
    );
    let physical = matches!(
        cp.photometry,
        Some(Photometry {
            route: Route::Physical,
            ..
        })
    );
    let survey = &cp.survey;
    let mut stats = CatalogStats::default();
    let h = cp.cosmology.h;
    let s = visit_galaxies_with(
        t,
        sel,
        &cp.sample,
        |c, r| may_meet_periodic(survey, t, c, r),
        |gals: &[Galaxy]| -> Result<(u64, Vec<CatalogRow>, T)> {
            let mut rows = Vec::new();
            let mut inside = 0u64;
            for g in gals {
                let pos = wrap(&g.pos, t);
                if !survey.contains(&pos) {
                    continue;
                }
                inside += 1;
                let sp = sky_from_cartesian(&pos, &survey.observer);
                let z = cp.cosmology.redshift(sp.distance)?;
                let (l, b) = galactic_from_vector(&crate::geom::sub(&pos, &survey.observer));
                let mut row = CatalogRow {
                    pos,
                    ra: sp.ra,
                    dec: sp.dec,
                    distance: sp.distance,
                    redshift: z,
                    l,
                    b,
                    mag: f64::NAN,
                    abs_mag: f64::NAN,
                    cell: g.cell,
                    gens: g.gens,
                    n_gens: g.n_gens,
                    measure: g.measure,
                    offset: g.offset,
                    key: g.key,
                    index: g.index,
                };
                if physical {
                    if let (Some(smp), Some(p)) = (&sampler, &cp.photometry) {
                        let dl = cp.cosmology.luminosity_distance(z);
                        let mut rng = g.rng(purpose::MAGNITUDE);
                        let (mh, m, keep) = select_physical(smp, p, dl, h, &mut rng);
                        if !keep {
                            continue;
                        }
                        row.abs_mag = mh;
                        row.mag = m;
                    }
                }
                if let (Some(prs), false) = (cp.radio, paper) {
                    let u: f64 = g.rng(purpose::RADIO).random();
                    if u >= prs {
                        continue;
                    }
                }
                rows.push(row);
            }
            let x = post(&rows);
            Ok((inside, rows, x))
        },
        |r| {
            let (inside, rows, x) = r?;
            stats.in_footprint += inside;
            stats.kept += rows.len() as u64;
            sink(&rows, x)
        },
    )?;
    stats.sample = s;
    Ok(stats)
}

/// The whole catalog in memory, with the in-memory selections applied: the paper's
/// photometric route (keeping `target` galaxies on average; default: all in the footprint
/// times the mean acceptance is not defined, so a target is required) and, for RC3, the
/// paper's latitude bands of `band_deg` with N_i = M ΔΩ_i (an isotropic sky of the surviving
/// count: the "no ZOA" simulation; bands inside the ZOA get zero).
///
/// # Errors
/// As [`visit_catalog`]; the paper route without a target.
pub fn collect_catalog(
    t: &Tessellation,
    cp: &CatalogParams,
    target: Option<usize>,
    band_deg: Option<f64>,
) -> Result<(Vec<CatalogRow>, CatalogStats)> {
    collect_catalog_in(t, &Selection::All, cp, target, band_deg)
}

/// [`collect_catalog`] on the cells of a selection.
///
/// # Errors
/// As [`collect_catalog`].
pub fn collect_catalog_in(
    t: &Tessellation,
    sel: &Selection,
    cp: &CatalogParams,
    target: Option<usize>,
    band_deg: Option<f64>,
) -> Result<(Vec<CatalogRow>, CatalogStats)> {
    let mut rows = Vec::new();
    let mut stats = visit_catalog_in(t, sel, cp, |r| {
        let held = (rows.len() + r.len()) as u64;
        if held > cp.sample.max_in_memory {
            return Err(cp.sample.too_many(held, "the in-memory catalogue"));
        }
        rows.extend_from_slice(r);
        Ok(())
    })?;
    if let Some(p) = &cp.photometry {
        if p.route == Route::Paper {
            let target = target.ok_or_else(|| {
                Error::param(
                    "target",
                    "the paper route needs a target count (--target N)",
                )
            })?;
            rows = apply_paper_route(&rows, p, target, &cp.cosmology)?;
            if let Some(prs) = cp.radio {
                rows = apply_radio(&rows, prs);
            }
        }
    }
    if let (Some(db), SurveyKind::Rc3) = (band_deg, cp.survey.kind) {
        rows = apply_latitude_bands(&rows, db, cp.survey.zoa_deg)?;
    }
    stats.kept = rows.len() as u64;
    Ok((rows, stats))
}

/// The physical photometric route on rows without magnitudes (what [`visit_catalog`] does per
/// galaxy): each row draws M − 5 log10 h from its own stream and is kept when m is in the band.
///
/// # Errors
/// An LF that cannot be normalised on the absolute range.
pub fn apply_physical_route(
    rows: &[CatalogRow],
    p: &Photometry,
    c: &SkyCosmology,
) -> Result<Vec<CatalogRow>> {
    let smp = MagSampler::new(&p.lf, p.abs_min, p.abs_max)?;
    let mut out = Vec::new();
    for r in rows {
        let dl = c.luminosity_distance(r.redshift);
        let mut rng = r.galaxy_rng(purpose::MAGNITUDE);
        let (mh, m, keep) = select_physical(&smp, p, dl, c.h, &mut rng);
        if keep {
            let mut r = *r;
            r.abs_mag = mh;
            r.mag = m;
            out.push(r);
        }
    }
    Ok(out)
}

/// The paper's photometric route on a whole sample (see [`super::mags::select_paper`]): keeps
/// `target` rows on average with probability ∝ N(z)/z² and gives each an LF magnitude inside
/// the band at its distance.
///
/// # Errors
/// A target larger than the sample, or errors of N(z).
pub fn apply_paper_route(
    rows: &[CatalogRow],
    p: &Photometry,
    target: usize,
    c: &SkyCosmology,
) -> Result<Vec<CatalogRow>> {
    let sampler = MagSampler::new(&p.lf, p.abs_min, p.abs_max)?;
    let z: Vec<f64> = rows.iter().map(|r| r.redshift).collect();
    let u: Vec<f64> = rows
        .iter()
        .map(|r| r.galaxy_rng(purpose::PAPER).random::<f64>())
        .collect();
    let keep = select_paper(p, &z, &u, target, c.h)?;
    let mut out = Vec::with_capacity(target + target / 10);
    for (r, k) in rows.iter().zip(keep) {
        if !k {
            continue;
        }
        let dl = c.luminosity_distance(r.redshift);
        let uu: f64 = r.galaxy_rng(purpose::MAGNITUDE).random();
        if let Some((mh, m)) = paper_magnitude(&sampler, p, dl, c.h, uu) {
            let mut r = *r;
            r.abs_mag = mh;
            r.mag = m;
            out.push(r);
        }
    }
    Ok(out)
}

/// The radio-source subset: each row kept with probability p_rs (its own stream).
pub fn apply_radio(rows: &[CatalogRow], prs: f64) -> Vec<CatalogRow> {
    rows.iter()
        .filter(|r| r.galaxy_rng(purpose::RADIO).random::<f64>() < prs)
        .copied()
        .collect()
}

/// A Zone of Avoidance: drops the rows with |b| < `zoa_deg`.
pub fn apply_zoa(rows: &[CatalogRow], zoa_deg: f64) -> Vec<CatalogRow> {
    rows.iter()
        .filter(|r| r.b.abs() >= zoa_deg)
        .copied()
        .collect()
}

/// The paper's latitude weighting (eqs. solid, nteorico): bands of `db` degrees in galactic
/// latitude, band counts F_i, M = max F_i / max ΔΩ_i, and N_i = M ΔΩ_i rows kept in each band
/// (all of a band's rows when it holds fewer; zero inside a ZOA of half-width `zoa_deg`), the
/// rows with the smallest per-galaxy keys.
///
/// # Errors
/// A band width outside (0, 180].
pub fn apply_latitude_bands(rows: &[CatalogRow], db: f64, zoa_deg: f64) -> Result<Vec<CatalogRow>> {
    let bands: Vec<usize> = rows.iter().map(|r| latitude_band(r.b, db)).collect();
    let nb = (180.0 / db).round() as usize;
    let mut f = vec![0.0; nb];
    for &b in &bands {
        f[b] += 1.0;
    }
    let (_, mut ni) = super::survey::latitude_weights(db, Some(&f), 0.0)?;
    for (i, n) in ni.iter_mut().enumerate() {
        let b1 = -90.0 + i as f64 * db;
        let b2 = b1 + db;
        if !(b2 <= -zoa_deg || b1 >= zoa_deg) {
            *n = 0.0;
        }
    }
    let keys: Vec<f64> = rows
        .iter()
        .map(|r| r.galaxy_rng(purpose::BAND).random::<f64>())
        .collect();
    let keep = select_per_band(&bands, &keys, &ni);
    Ok(rows
        .iter()
        .zip(keep)
        .filter(|(_, k)| *k)
        .map(|(r, _)| *r)
        .collect())
}

/// The catalog table's columns for a run on `on` (edges add `gen3`, vertices `gen3`, `gen4`;
/// both add `ngens`), with the length unit.
pub fn catalog_columns(unit: &str, on: Structure) -> Vec<Column> {
    let mut c = vec![
        Column::new("x", Dtype::F64)
            .unit(unit.to_string())
            .description("Cartesian x (box frame = equatorial frame)"),
        Column::new("y", Dtype::F64)
            .unit(unit.to_string())
            .description("Cartesian y"),
        Column::new("z", Dtype::F64)
            .unit(unit.to_string())
            .description("Cartesian z (towards the north celestial pole)"),
        Column::new("ra", Dtype::F64)
            .unit("deg".to_string())
            .description("right ascension seen from the observer"),
        Column::new("dec", Dtype::F64)
            .unit("deg".to_string())
            .description("declination seen from the observer"),
        Column::new("distance", Dtype::F64)
            .unit(unit.to_string())
            .description("comoving distance from the observer"),
        Column::new("redshift", Dtype::F64).description("cosmological redshift of the distance"),
        Column::new("l", Dtype::F64)
            .unit("deg".to_string())
            .description("galactic longitude (Hipparcos ICRS->galactic)"),
        Column::new("b", Dtype::F64)
            .unit("deg".to_string())
            .description("galactic latitude"),
        Column::new("mag", Dtype::F64)
            .unit("mag".to_string())
            .description("apparent magnitude (NaN without --lf)"),
        Column::new("abs_mag", Dtype::F64)
            .unit("mag".to_string())
            .description("absolute magnitude M - 5 log10 h (NaN without --lf)"),
        Column::new("cell", Dtype::I64)
            .description("owner cell (seed id) that sampled the element"),
        Column::new("neighbor", Dtype::I64)
            .description("faces: cell across the face (< 0: wall); edges, vertices: 2nd generator"),
        Column::new("measure", Dtype::F64)
            .description("face area [unit^2] or edge length [unit]; 0 for vertices"),
        Column::new("offset", Dtype::F64)
            .unit(unit.to_string())
            .description("offset from the structure (thick sampling)"),
    ];
    if on != Structure::Faces {
        c.push(
            Column::new("gen3", Dtype::I64)
                .description("3rd generator (sorted seed ids, walls < 0)"),
        );
    }
    if on == Structure::Vertices {
        c.push(Column::new("gen4", Dtype::I64).description("4th generator"));
    }
    if on != Structure::Faces {
        c.push(
            Column::new("ngens", Dtype::I64)
                .description("number of generators (degenerate elements: > 3 or 4)"),
        );
    }
    c
}

/// Appends the row of `r` in [`catalog_columns`] order (`ids`: the input's id of each seed, for
/// the cell and generator columns; `None`: seed rows). Walls stay −1 … −6, a missing generator
/// is `i64::MIN`.
pub fn encode_catalog_row(
    enc: &mut RowEncoder,
    r: &CatalogRow,
    on: Structure,
    ids: Option<&[i64]>,
) {
    let id = |g: i64| -> i64 {
        if g == NO_GEN {
            i64::MIN
        } else {
            match (ids, usize::try_from(g)) {
                (Some(v), Ok(i)) => v.get(i).copied().unwrap_or(g),
                _ => g,
            }
        }
    };
    enc.f64(r.pos[0])
        .f64(r.pos[1])
        .f64(r.pos[2])
        .f64(r.ra)
        .f64(r.dec)
        .f64(r.distance)
        .f64(r.redshift)
        .f64(r.l)
        .f64(r.b)
        .f64(r.mag)
        .f64(r.abs_mag)
        .i64(id(r.cell as i64))
        .i64(id(r.gens[1]))
        .f64(r.measure)
        .f64(r.offset);
    if on != Structure::Faces {
        enc.i64(id(r.gens[2]));
    }
    if on == Structure::Vertices {
        enc.i64(id(r.gens[3]));
    }
    if on != Structure::Faces {
        enc.i64(r.n_gens as i64);
    }
    enc.end_row();
}

/// Summary numbers of a catalog's redshifts, as in the paper's tables zvalori and rc3catalog:
/// count, z_min, z_pos-max (the centre of the fullest bin of `bins` equal bins on
/// [0, z_max]), mean and z_max.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct RedshiftSummary {
    /// Galaxies.
    pub elements: usize,
    /// Smallest redshift.
    pub z_min: f64,
    /// Position of the maximum of the redshift histogram.
    pub z_pos_max: f64,
    /// Mean redshift.
    pub z_ave: f64,
    /// Largest redshift.
    pub z_max: f64,
}

/// A streaming [`RedshiftSummary`]: min, max, compensated mean and a histogram of `bins` bins
/// on a fixed range [0, z_cap] (memory independent of the number of galaxies).
#[derive(Clone, Debug)]
pub struct RedshiftAcc {
    n: usize,
    min: f64,
    max: f64,
    sum: crate::cells::stats::KahanSum,
    cap: f64,
    hist: Vec<u64>,
}

impl RedshiftAcc {
    /// An accumulator with `bins` bins on [0, z_cap].
    pub fn new(z_cap: f64, bins: usize) -> Self {
        RedshiftAcc {
            n: 0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            sum: Default::default(),
            cap: z_cap.max(f64::MIN_POSITIVE),
            hist: vec![0; bins.max(1)],
        }
    }

    /// Adds a redshift.
    pub fn add(&mut self, z: f64) {
        self.n += 1;
        self.min = self.min.min(z);
        self.max = self.max.max(z);
        self.sum.add(z);
        let b = self.hist.len();
        self.hist[((z / self.cap * b as f64).max(0.0) as usize).min(b - 1)] += 1;
    }

    /// The summary (z_pos-max: the centre of the fullest bin of [0, z_cap]).
    pub fn summary(&self) -> RedshiftSummary {
        if self.n == 0 {
            return RedshiftSummary::default();
        }
        let b = self.hist.len();
        let k = (0..b)
            .max_by_key(|&k| (self.hist[k], std::cmp::Reverse(k)))
            .unwrap_or(0);
        RedshiftSummary {
            elements: self.n,
            z_min: self.min,
            z_pos_max: (k as f64 + 0.5) * self.cap / b as f64,
            z_ave: self.sum.value() / self.n as f64,
            z_max: self.max,
        }
    }
}

/// [`RedshiftSummary`] of redshifts `z` with a histogram of `bins` bins on [0, max z].
pub fn redshift_summary(z: &[f64], bins: usize) -> RedshiftSummary {
    if z.is_empty() || bins == 0 {
        return RedshiftSummary::default();
    }
    let zmin = z.iter().copied().fold(f64::INFINITY, f64::min);
    let zmax = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut h = vec![0usize; bins];
    for &x in z {
        let k = ((x / zmax * bins as f64) as usize).min(bins - 1);
        h[k] += 1;
    }
    let kmax = (0..bins)
        .max_by_key(|&k| (h[k], std::cmp::Reverse(k)))
        .unwrap_or(0);
    let mut s = crate::cells::stats::KahanSum::default();
    for &x in z {
        s.add(x);
    }
    RedshiftSummary {
        elements: z.len(),
        z_min: zmin,
        z_pos_max: (kmax as f64 + 0.5) * zmax / bins as f64,
        z_ave: s.value() / z.len() as f64,
        z_max: zmax,
    }
}
