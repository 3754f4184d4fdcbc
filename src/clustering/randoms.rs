//! Random catalogues (box, survey footprint with the paper's z² radial draw, ra/dec shuffled
//! from the data) and jackknife regions (box sub-volumes, equal-count sky regions).
//!
//! Every generator takes an explicit RNG seed (`Pcg64::seed_from_u64`); the same seed gives the
//! same catalogue on every machine.

use super::points::Points;
use crate::error::{Error, Result};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

/// Speed of light (km/s).
pub const C_KM_S: f64 = 299_792.458;

/// Sky coordinates of a catalogue: ra, dec in degrees and comoving distance (length unit).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sky {
    /// Right ascension (degrees).
    pub ra: Vec<f64>,
    /// Declination (degrees).
    pub dec: Vec<f64>,
    /// Comoving distance (e.g. Mpc/h).
    pub dist: Vec<f64>,
}

impl Sky {
    /// Cartesian positions of an observer at the origin: `x = D cos δ cos α`, `y = D cos δ sin α`,
    /// `z = D sin δ`, with the given weights.
    ///
    /// # Errors
    /// As [`Points::new`].
    pub fn to_points(&self, w: Option<Vec<f64>>) -> Result<Points> {
        let n = self.ra.len();
        let (mut x, mut y, mut z) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            let (a, d) = (self.ra[i].to_radians(), self.dec[i].to_radians());
            x[i] = self.dist[i] * d.cos() * a.cos();
            y[i] = self.dist[i] * d.cos() * a.sin();
            z[i] = self.dist[i] * d.sin();
        }
        Points::new(x, y, z, w)
    }

    /// Number of objects.
    pub fn len(&self) -> usize {
        self.ra.len()
    }

    /// `true` when empty.
    pub fn is_empty(&self) -> bool {
        self.ra.is_empty()
    }
}

/// The paper's Euclidean distance `D = c z / H0` with H0 = 100 h km/s/Mpc, in Mpc/h.
pub fn distance_euclid_mpc_h(z: f64) -> f64 {
    C_KM_S * z / 100.0
}

/// `n` uniform random points in the box `[lo, hi)`.
///
/// # Errors
/// [`Error::InvalidParameter`] for `n = 0` or an empty box.
pub fn random_box(n: usize, lo: [f64; 3], hi: [f64; 3], seed: u64) -> Result<Points> {
    if n == 0 {
        return Err(Error::param("randoms", "need at least one random point"));
    }
    if (0..3).any(|k| hi[k].partial_cmp(&lo[k]) != Some(std::cmp::Ordering::Greater)) {
        return Err(Error::param("box", "the box has a non-positive side"));
    }
    let mut rng = Pcg64::seed_from_u64(seed);
    let (mut x, mut y, mut z) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for _ in 0..n {
        for (k, col) in [&mut x, &mut y, &mut z].into_iter().enumerate() {
            // [lo, hi): u ∈ [0, 1), and a sum rounded up to hi is wrapped to lo.
            let v = lo[k] + rng.random::<f64>() * (hi[k] - lo[k]);
            col.push(if v >= hi[k] { lo[k] } else { v });
        }
    }
    Points::new(x, y, z, None)
}

/// An angular footprint: an ra range, a dec range and optionally a mask of occupied cells of
/// an equal-area grid in (ra, sin dec) taken from a catalogue.
#[derive(Clone, Debug, PartialEq)]
pub struct Footprint {
    /// ra range (degrees; `ra_min > ra_max` means the range wraps through 0).
    pub ra: (f64, f64),
    /// dec range (degrees).
    pub dec: (f64, f64),
    /// Mask grid: `(n_ra, n_sindec, occupied)`; `None` accepts the whole ra/dec box.
    pub mask: Option<(usize, usize, Vec<bool>)>,
}

impl Footprint {
    /// The ra/dec box `[ra0, ra1] × [dec0, dec1]` (degrees).
    pub fn rect(ra: (f64, f64), dec: (f64, f64)) -> Footprint {
        Footprint {
            ra,
            dec,
            mask: None,
        }
    }

    fn cell(&self, ra: f64, dec: f64, nra: usize, nsd: usize) -> usize {
        let span = (self.ra.1 - self.ra.0).rem_euclid(360.0).max(1e-300);
        let u = ((ra - self.ra.0).rem_euclid(360.0) / span).clamp(0.0, 1.0 - 1e-16);
        let (s0, s1) = (self.dec.0.to_radians().sin(), self.dec.1.to_radians().sin());
        let v = ((dec.to_radians().sin() - s0) / (s1 - s0)).clamp(0.0, 1.0 - 1e-16);
        (u * nra as f64) as usize * nsd + (v * nsd as f64) as usize
    }

    /// The footprint of a catalogue: its ra/dec bounding ranges and the cells of an
    /// `n_ra × n_sindec` equal-area grid that hold at least `min_count` objects.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an empty catalogue or a zero grid.
    pub fn from_data(
        sky: &Sky,
        n_ra: usize,
        n_sindec: usize,
        min_count: usize,
    ) -> Result<Footprint> {
        if sky.is_empty() || n_ra == 0 || n_sindec == 0 {
            return Err(Error::param(
                "footprint",
                "needs objects and a non-empty grid",
            ));
        }
        let (mut d0, mut d1) = (f64::INFINITY, f64::NEG_INFINITY);
        for &d in &sky.dec {
            d0 = d0.min(d);
            d1 = d1.max(d);
        }
        // The ra range: the complement of the largest gap between sorted ra values.
        let mut ra: Vec<f64> = sky.ra.iter().map(|a| a.rem_euclid(360.0)).collect();
        ra.sort_by(f64::total_cmp);
        let mut best = (ra[0] + 360.0 - ra[ra.len() - 1], ra[ra.len() - 1], ra[0]);
        for w in ra.windows(2) {
            if w[1] - w[0] > best.0 {
                best = (w[1] - w[0], w[0], w[1]);
            }
        }
        let mut f = Footprint {
            ra: (best.2, best.1),
            dec: (d0, d1),
            mask: None,
        };
        let mut counts = vec![0usize; n_ra * n_sindec];
        for i in 0..sky.len() {
            counts[f.cell(sky.ra[i], sky.dec[i], n_ra, n_sindec)] += 1;
        }
        f.mask = Some((
            n_ra,
            n_sindec,
            counts.iter().map(|&c| c >= min_count.max(1)).collect(),
        ));
        Ok(f)
    }

    /// Whether a direction lies in the footprint.
    pub fn contains(&self, ra: f64, dec: f64) -> bool {
        let span = (self.ra.1 - self.ra.0).rem_euclid(360.0);
        if (ra - self.ra.0).rem_euclid(360.0) > span || dec < self.dec.0 || dec > self.dec.1 {
            return false;
        }
        match &self.mask {
            None => true,
            Some((nra, nsd, occ)) => occ[self.cell(ra, dec, *nra, *nsd)],
        }
    }

    /// A uniform random direction in the footprint (rejection from the ra/dec box, uniform in
    /// ra and sin dec).
    fn draw(&self, rng: &mut Pcg64) -> (f64, f64) {
        let span = (self.ra.1 - self.ra.0).rem_euclid(360.0);
        let (s0, s1) = (self.dec.0.to_radians().sin(), self.dec.1.to_radians().sin());
        loop {
            let ra = (self.ra.0 + rng.random::<f64>() * span).rem_euclid(360.0);
            let dec = (s0 + rng.random::<f64>() * (s1 - s0)).asin().to_degrees();
            if self.contains(ra, dec) {
                return (ra, dec);
            }
        }
    }
}

/// The paper's survey randoms: directions uniform in the footprint and distances drawn with
/// density ∝ D² (uniform in volume) between `dmin` and `dmax`.
///
/// # Errors
/// [`Error::InvalidParameter`] for `n = 0`, `dmin < 0`, `dmax ≤ dmin` or an empty mask.
pub fn random_survey(n: usize, foot: &Footprint, dmin: f64, dmax: f64, seed: u64) -> Result<Sky> {
    if n == 0 || !(dmin >= 0.0 && dmax > dmin) {
        return Err(Error::param(
            "randoms",
            format!("need n > 0 and 0 ≤ dmin < dmax (n = {n}, dmin = {dmin}, dmax = {dmax})"),
        ));
    }
    if foot.mask.as_ref().is_some_and(|m| !m.2.iter().any(|&b| b)) {
        return Err(Error::param("footprint", "the mask is empty"));
    }
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut s = Sky::default();
    let (a, b) = (dmin.powi(3), dmax.powi(3));
    for _ in 0..n {
        let (ra, dec) = foot.draw(&mut rng);
        s.ra.push(ra);
        s.dec.push(dec);
        s.dist.push((a + rng.random::<f64>() * (b - a)).cbrt());
    }
    Ok(s)
}

/// Randoms for a real survey: each random takes the direction of one data object and the
/// distance (and weight) of another, both drawn uniformly — the footprint and N(z) of the
/// data without its clustering.
///
/// # Errors
/// [`Error::InvalidParameter`] for `n = 0` or no data.
pub fn random_shuffled(
    data: &Sky,
    weights: Option<&[f64]>,
    n: usize,
    seed: u64,
) -> Result<(Sky, Option<Vec<f64>>)> {
    if n == 0 || data.is_empty() {
        return Err(Error::param("randoms", "need data and n > 0"));
    }
    let mut rng = Pcg64::seed_from_u64(seed);
    let m = data.len();
    let mut s = Sky::default();
    let mut w = weights.map(|_| Vec::with_capacity(n));
    for _ in 0..n {
        let i = rng.random_range(0..m);
        let j = rng.random_range(0..m);
        s.ra.push(data.ra[i]);
        s.dec.push(data.dec[i]);
        s.dist.push(data.dist[j]);
        if let (Some(w), Some(src)) = (w.as_mut(), weights) {
            w.push(src[j]);
        }
    }
    Ok((s, w))
}

/// Splits a number of regions K into `kx·ky·kz = K` as close to a cube as possible.
pub fn factor_regions(k: usize) -> [usize; 3] {
    let mut best = [k, 1, 1];
    let mut score = usize::MAX;
    for a in 1..=k {
        if !k.is_multiple_of(a) {
            continue;
        }
        for b in 1..=k / a {
            if !(k / a).is_multiple_of(b) {
                continue;
            }
            let c = k / a / b;
            let s = a.max(b).max(c) - a.min(b).min(c);
            if s < score {
                score = s;
                best = [a, b, c];
            }
        }
    }
    best
}

/// Box jackknife labels: the box `[lo, hi]` cut into `k[0]·k[1]·k[2]` equal sub-volumes.
pub fn box_regions(p: &Points, lo: [f64; 3], hi: [f64; 3], k: [usize; 3]) -> Vec<u32> {
    let idx = |v: f64, a: usize| -> usize {
        let t = (v - lo[a]) / (hi[a] - lo[a]);
        ((t * k[a] as f64).floor().max(0.0) as usize).min(k[a] - 1)
    };
    (0..p.len())
        .map(|i| (idx(p.x[i], 0) * k[1] * k[2] + idx(p.y[i], 1) * k[2] + idx(p.z[i], 2)) as u32)
        .collect()
}

/// Sky jackknife regions: `nd` bands of declination with equal counts of the reference
/// catalogue (usually the randoms), each cut into `K/nd` equal-count ra segments.
#[derive(Clone, Debug, PartialEq)]
pub struct SkyRegions {
    /// Declination band edges (nd + 1, degrees).
    pub dec_edges: Vec<f64>,
    /// Per band, the ra cut points (K/nd − 1 values, degrees, in the footprint's ra order
    /// measured from `ra0`).
    pub ra_cuts: Vec<Vec<f64>>,
    /// Origin of ra (degrees) from which ra is measured (so a range through 0 works).
    pub ra0: f64,
}

impl SkyRegions {
    /// Equal-count regions of `reference` (K = `nd · nra`).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for fewer reference objects than regions.
    pub fn new(reference: &Sky, nd: usize, nra: usize, ra0: f64) -> Result<SkyRegions> {
        let k = nd * nra;
        if k == 0 || reference.len() < 10 * k {
            return Err(Error::param(
                "jackknife",
                format!(
                    "{} reference objects are too few for {k} regions",
                    reference.len()
                ),
            ));
        }
        let mut order: Vec<usize> = (0..reference.len()).collect();
        order.sort_by(|&a, &b| reference.dec[a].total_cmp(&reference.dec[b]));
        let n = order.len();
        let mut dec_edges = vec![f64::NEG_INFINITY];
        for b in 1..nd {
            dec_edges.push(reference.dec[order[b * n / nd]]);
        }
        dec_edges.push(f64::INFINITY);
        let mut ra_cuts = Vec::new();
        for b in 0..nd {
            let mut ras: Vec<f64> = order[b * n / nd..(b + 1) * n / nd]
                .iter()
                .map(|&i| (reference.ra[i] - ra0).rem_euclid(360.0))
                .collect();
            ras.sort_by(f64::total_cmp);
            let m = ras.len();
            ra_cuts.push((1..nra).map(|s| ras[s * m / nra]).collect());
        }
        Ok(SkyRegions {
            dec_edges,
            ra_cuts,
            ra0,
        })
    }

    /// Number of regions.
    pub fn len(&self) -> usize {
        self.ra_cuts.len() * (self.ra_cuts.first().map_or(0, |c| c.len()) + 1)
    }

    /// `true` when there is no region.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The region label of a direction.
    pub fn label(&self, ra: f64, dec: f64) -> u32 {
        let nd = self.ra_cuts.len();
        let band = (self.dec_edges.partition_point(|&e| e <= dec).max(1) - 1).min(nd - 1);
        let a = (ra - self.ra0).rem_euclid(360.0);
        let seg = self.ra_cuts[band].partition_point(|&c| c <= a);
        (band * (self.ra_cuts[band].len() + 1) + seg) as u32
    }

    /// Labels of a catalogue.
    pub fn labels(&self, sky: &Sky) -> Vec<u32> {
        (0..sky.len())
            .map(|i| self.label(sky.ra[i], sky.dec[i]))
            .collect()
    }
}
