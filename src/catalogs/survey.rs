//! Survey geometries: the paper's 2dFGRS, CfA2 and RC3 presets, an SDSS DR7 footprint taken
//! from the real data, and a plain box.
//!
//! The sky frame is the box's (see [`super::sky`]): slices are equatorial about the observer,
//! as the paper simulates them. Galactic latitudes (RC3's Zone of Avoidance) use the ICRS →
//! galactic rotation.

use super::sky::{galactic_from_vector, lon_lat, sky_from_cartesian, SkyCosmology};
use crate::cosmo::photometry::C_KM_S;
use crate::error::{Error, Result};
use crate::geom::{Aabb, Vec3};
use crate::sections::slice::{preset_2dfgrs, preset_cfa2, Slice};
use serde::Serialize;

/// The paper's mean observed void diameter ⟨DV_obs⟩ ≈ 36.46 Mpc/h (twice the mean effective
/// radius 18.23 Mpc/h of the SDSS DR7 voids, eq. dvobserved).
pub const DV_OBS_MPC_H: f64 = 36.46;
/// The paper's 2dFGRS box side: 131,908 km/s (= 1,319.08 Mpc/h with H0 = 100 h).
pub const PAPER_2DFGRS_SIDE_KM_S: f64 = 131_908.0;
/// The paper's printed seed count for that box (N_s = 137,998; compared, not used).
pub const PAPER_2DFGRS_SEEDS: usize = 137_998;

/// Number of Poisson seeds that make the mean Voronoi cell volume equal the mean volume of a
/// void of diameter `dv`, (π/6) dv³, in a volume `volume` (same length unit): N = V / ((π/6) dv³),
/// rounded. The paper applies it with the seeds in the amplified box; see `docs/catalogs.md` for
/// how our count compares with its printed N_s = 137,998.
pub fn seeds_for_void_diameter(volume: f64, dv: f64) -> Result<usize> {
    if !(volume.is_finite() && volume > 0.0 && dv.is_finite() && dv > 0.0) {
        return Err(Error::param(
            "void diameter",
            "volume and diameter must be positive",
        ));
    }
    let v = std::f64::consts::PI / 6.0 * dv * dv * dv;
    Ok((volume / v).round() as usize)
}

/// The survey kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum SurveyKind {
    /// The analysis box itself (no sky cut).
    Box,
    /// Two equatorial slices 75° × 3° (the paper's 2dFGRS).
    TwoDfgrs,
    /// One equatorial slice 130° × 6°, m ≤ 16.5 (CfA2).
    Cfa2,
    /// All sky with a Zone of Avoidance |b| < b_ZOA (RC3).
    Rc3,
    /// The SDSS DR7 footprint from the real data (ra/dec mask and redshift range).
    Sdss,
}

impl std::str::FromStr for SurveyKind {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "box" => Ok(SurveyKind::Box),
            "2dfgrs" | "2df" => Ok(SurveyKind::TwoDfgrs),
            "cfa2" => Ok(SurveyKind::Cfa2),
            "rc3" => Ok(SurveyKind::Rc3),
            "sdss" => Ok(SurveyKind::Sdss),
            o => Err(format!(
                "unknown survey '{o}' (expected 2dfgrs, cfa2, rc3, sdss or box)"
            )),
        }
    }
}

impl SurveyKind {
    /// Lower-case name.
    pub fn name(&self) -> &'static str {
        match self {
            SurveyKind::Box => "box",
            SurveyKind::TwoDfgrs => "2dfgrs",
            SurveyKind::Cfa2 => "cfa2",
            SurveyKind::Rc3 => "rc3",
            SurveyKind::Sdss => "sdss",
        }
    }

    /// The preset's default largest redshift: 2dFGRS 0.2 (the paper's table zvalori), CfA2
    /// 0.05 (cz ≤ 15,000 km/s), RC3 0.14 (the paper's simulated z_max, table rc3catalog); SDSS
    /// from the data; box none.
    pub fn default_zmax(&self) -> Option<f64> {
        match self {
            SurveyKind::TwoDfgrs => Some(0.2),
            SurveyKind::Cfa2 => Some(0.05),
            SurveyKind::Rc3 => Some(0.14),
            _ => None,
        }
    }

    /// The preset's default faintest apparent magnitude (CfA2: m ≤ 16.5).
    pub fn default_mag_max(&self) -> Option<f64> {
        match self {
            SurveyKind::Cfa2 => Some(16.5),
            SurveyKind::TwoDfgrs => Some(19.45),
            SurveyKind::Rc3 => Some(15.5),
            _ => None,
        }
    }
}

/// A sky mask on an equal-area grid in (ra, sin dec): `n_ra × n_dec` cells, a cell is inside
/// when it holds at least `min_count` of the points it was built from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SkyMask {
    /// Cells in ra.
    pub n_ra: usize,
    /// Cells in sin(dec).
    pub n_dec: usize,
    /// Inside flags, row-major (dec rows).
    pub inside: Vec<bool>,
}

impl SkyMask {
    fn index(&self, ra: f64, dec: f64) -> usize {
        let i = ((ra / 360.0 * self.n_ra as f64).floor() as isize).clamp(0, self.n_ra as isize - 1);
        let s = dec.to_radians().sin();
        let j = (((s + 1.0) * 0.5 * self.n_dec as f64).floor() as isize)
            .clamp(0, self.n_dec as isize - 1);
        j as usize * self.n_ra + i as usize
    }

    /// The mask of the cells holding at least `min_count` of the points (ra, dec in degrees).
    ///
    /// # Errors
    /// Zero cells, or no cell selected.
    pub fn from_points(
        ra: &[f64],
        dec: &[f64],
        n_ra: usize,
        n_dec: usize,
        min_count: usize,
    ) -> Result<Self> {
        if n_ra == 0 || n_dec == 0 {
            return Err(Error::param("mask", "needs at least one cell"));
        }
        let mut m = SkyMask {
            n_ra,
            n_dec,
            inside: vec![false; n_ra * n_dec],
        };
        let mut count = vec![0usize; n_ra * n_dec];
        for (&a, &d) in ra.iter().zip(dec) {
            count[m.index(a, d)] += 1;
        }
        for (f, &c) in m.inside.iter_mut().zip(&count) {
            *f = c >= min_count.max(1);
        }
        if !m.inside.iter().any(|&b| b) {
            return Err(Error::param("mask", "no sky cell holds enough points"));
        }
        Ok(m)
    }

    /// Whether (ra, dec) in degrees is inside.
    pub fn contains(&self, ra: f64, dec: f64) -> bool {
        self.inside[self.index(ra, dec)]
    }

    /// Covered solid angle (sr).
    pub fn solid_angle(&self) -> f64 {
        let cell = 4.0 * std::f64::consts::PI / (self.n_ra * self.n_dec) as f64;
        self.inside.iter().filter(|&&b| b).count() as f64 * cell
    }
}

/// A survey: an observer, a footprint and a distance range.
#[derive(Clone, Debug, Serialize)]
pub struct Survey {
    /// Which preset.
    pub kind: SurveyKind,
    /// Observer position.
    pub observer: Vec3,
    /// Nearest distance (box unit).
    pub r_min: f64,
    /// Farthest distance (box unit).
    pub r_max: f64,
    /// Slices (2dFGRS, CfA2).
    pub slices: Vec<Slice>,
    /// Half-width of the Zone of Avoidance in galactic latitude (degrees; RC3; 0 = none).
    pub zoa_deg: f64,
    /// The sky mask (SDSS).
    pub mask: Option<SkyMask>,
    /// The analysis box (galaxies outside it are never kept).
    pub bounds: Aabb,
}

impl Survey {
    /// A preset survey seen from `observer` inside `bounds`, out to redshift `z_max` (the
    /// preset's default when `None`) with the cosmology `c`. For [`SurveyKind::Sdss`] use
    /// [`Survey::sdss`].
    ///
    /// # Errors
    /// The observer outside the box, a survey that needs a z_max without one, or a survey
    /// sphere reaching outside the box (all presets but `box` must fit: the paper's slices lie
    /// inside its box).
    pub fn preset(
        kind: SurveyKind,
        observer: Vec3,
        bounds: Aabb,
        z_max: Option<f64>,
        zoa_deg: f64,
        c: &SkyCosmology,
    ) -> Result<Survey> {
        check_observer(&observer, &bounds)?;
        if !(zoa_deg.is_finite() && (0.0..90.0).contains(&zoa_deg)) {
            return Err(Error::param(
                "zoa",
                format!("must be in [0, 90) degrees, got {zoa_deg}"),
            ));
        }
        let mut s = Survey {
            kind,
            observer,
            r_min: 0.0,
            r_max: f64::INFINITY,
            slices: Vec::new(),
            zoa_deg: 0.0,
            mask: None,
            bounds,
        };
        if kind == SurveyKind::Box {
            return Ok(s);
        }
        if kind == SurveyKind::Sdss {
            return Err(Error::param(
                "survey",
                "the sdss survey needs the real catalog's footprint (Survey::sdss)",
            ));
        }
        let z = z_max
            .or(kind.default_zmax())
            .ok_or_else(|| Error::param("zmax", "this survey needs --zmax"))?;
        if !(z.is_finite() && z > 0.0) {
            return Err(Error::param("zmax", format!("must be positive, got {z}")));
        }
        s.r_max = c.comoving_distance(z);
        check_fits(&s)?;
        match kind {
            SurveyKind::TwoDfgrs => s.slices = preset_2dfgrs(observer, s.r_max)?.to_vec(),
            SurveyKind::Cfa2 => s.slices = vec![preset_cfa2(observer, s.r_max)?],
            SurveyKind::Rc3 => s.zoa_deg = zoa_deg,
            _ => {}
        }
        Ok(s)
    }

    /// The SDSS DR7 footprint from a real catalog (ra, dec in degrees, redshift): a sky mask of
    /// 1°-wide cells in ra (360 × 180 equal-area cells) holding at least one galaxy, and the
    /// catalog's redshift range.
    ///
    /// # Errors
    /// An empty catalog, the observer outside the box, or a footprint reaching outside it.
    pub fn sdss(
        observer: Vec3,
        bounds: Aabb,
        ra: &[f64],
        dec: &[f64],
        z: &[f64],
        c: &SkyCosmology,
    ) -> Result<Survey> {
        check_observer(&observer, &bounds)?;
        if z.is_empty() {
            return Err(Error::param("sdss", "the catalog is empty"));
        }
        let (zmin, zmax) = z
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let s = Survey {
            kind: SurveyKind::Sdss,
            observer,
            r_min: c.comoving_distance(zmin.max(0.0)),
            r_max: c.comoving_distance(zmax),
            slices: Vec::new(),
            zoa_deg: 0.0,
            mask: Some(SkyMask::from_points(ra, dec, 360, 180, 1)?),
            bounds,
        };
        check_mask_fits(&s)?;
        Ok(s)
    }

    /// Whether a point is in the survey (exact slice tests for 2dFGRS and CfA2).
    pub fn contains(&self, p: &Vec3) -> bool {
        if !self.bounds.contains(p) {
            return false;
        }
        match self.kind {
            SurveyKind::Box => true,
            SurveyKind::TwoDfgrs | SurveyKind::Cfa2 => self.slices.iter().any(|s| s.contains(p)),
            SurveyKind::Rc3 | SurveyKind::Sdss => {
                let sp = sky_from_cartesian(p, &self.observer);
                if sp.distance < self.r_min || sp.distance > self.r_max {
                    return false;
                }
                if let Some(m) = &self.mask {
                    return m.contains(sp.ra, sp.dec);
                }
                if self.zoa_deg > 0.0 {
                    let (_, b) = galactic_from_vector(&crate::geom::sub(p, &self.observer));
                    return b.abs() >= self.zoa_deg;
                }
                true
            }
        }
    }

    /// A conservative test: can a ball (centre, radius) meet the survey? (Distance range, and
    /// for slices the declination band.)
    pub fn may_meet(&self, c: &Vec3, radius: f64) -> bool {
        let b = &self.bounds;
        if (0..3).any(|k| c[k] + radius < b.lo[k] || c[k] - radius > b.hi[k]) {
            return false;
        }
        if self.kind == SurveyKind::Box {
            return true;
        }
        let r: Vec3 = std::array::from_fn(|k| c[k] - self.observer[k]);
        let d = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        if d - radius > self.r_max || d + radius < self.r_min {
            return false;
        }
        if self.slices.is_empty() {
            return true;
        }
        // Any point x of the ball has |x| ≤ d + radius and x_z ∈ [r_z − radius, r_z + radius];
        // it is in the band sin(dec_min) |x| ≤ x_z ≤ sin(dec_max) |x| only if the ball reaches it.
        let far = d + radius;
        self.slices.iter().any(|s| {
            let (s1, s2) = (s.dec_min.sin(), s.dec_max.sin());
            !(r[2] - radius > s2.max(0.0) * far || r[2] + radius < s1.min(0.0) * far)
        })
    }

    /// Solid angle of the footprint (sr): slices from their ra × dec boxes, RC3 the sphere
    /// minus the ZOA band, SDSS the mask's cells, box 4π.
    pub fn solid_angle(&self) -> f64 {
        let pi4 = 4.0 * std::f64::consts::PI;
        match self.kind {
            SurveyKind::Box => pi4,
            SurveyKind::TwoDfgrs | SurveyKind::Cfa2 => self
                .slices
                .iter()
                .map(|s| (s.ra_max - s.ra_min) * (s.dec_max.sin() - s.dec_min.sin()))
                .sum(),
            SurveyKind::Rc3 => pi4 * (1.0 - self.zoa_deg.to_radians().sin()),
            SurveyKind::Sdss => self.mask.as_ref().map_or(0.0, |m| m.solid_angle()),
        }
    }
}

/// The footprint of a masked survey must fit in the box: every corner of every inside mask
/// cell, at the largest distance (and the box must hold the observer).
fn check_mask_fits(s: &Survey) -> Result<()> {
    let Some(m) = &s.mask else {
        return check_fits(s);
    };
    let b = &s.bounds;
    let slack = 1e-9 * s.r_max;
    for j in 0..m.n_dec {
        for i in 0..m.n_ra {
            if !m.inside[j * m.n_ra + i] {
                continue;
            }
            for (di, dj) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
                let ra = (i as f64 + di) / m.n_ra as f64 * 360.0;
                let sd = ((j as f64 + dj) / m.n_dec as f64 * 2.0 - 1.0).clamp(-1.0, 1.0);
                let p = super::sky::cartesian_from_sky(
                    ra,
                    sd.asin().to_degrees(),
                    s.r_max,
                    &s.observer,
                );
                if (0..3).any(|k| p[k] < b.lo[k] - slack || p[k] > b.hi[k] + slack) {
                    return Err(Error::param(
                        "survey",
                        format!(
                            "the sdss footprint reaches ({:.3}, {:.3}, {:.3}) at distance {:.3}, outside the box {:?} .. {:?}",
                            p[0], p[1], p[2], s.r_max, b.lo, b.hi
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

fn check_observer(o: &Vec3, b: &Aabb) -> Result<()> {
    if !o.iter().all(|x| x.is_finite()) || !b.contains(o) {
        return Err(Error::param(
            "observer",
            format!(
                "({}, {}, {}) is outside the box {:?} .. {:?}",
                o[0], o[1], o[2], b.lo, b.hi
            ),
        ));
    }
    Ok(())
}

fn check_fits(s: &Survey) -> Result<()> {
    let b = &s.bounds;
    let room = (0..3)
        .map(|k| (s.observer[k] - b.lo[k]).min(b.hi[k] - s.observer[k]))
        .fold(f64::INFINITY, f64::min);
    if s.r_max > room * (1.0 + 1e-12) {
        return Err(Error::param(
            "survey",
            format!(
                "the {} survey reaches distance {:.6} but the box leaves only {:.6} around the observer (a larger box, a central observer or a smaller --zmax)",
                s.kind.name(),
                s.r_max,
                room
            ),
        ));
    }
    Ok(())
}

/// The paper's latitude weighting (eqs. solid, nteorico): for bands of width `db_deg` in
/// galactic latitude from −90° up, the solid angle ΔΩ_i of each band, and N_i = M ΔΩ_i with
/// M = max(F_i)/max(ΔΩ_i) from the observed band counts `freqs` (`None`: M = ΣF/4π… i.e. an
/// isotropic sky holding `total` galaxies).
pub fn latitude_weights(
    db_deg: f64,
    freqs: Option<&[f64]>,
    total: f64,
) -> Result<(Vec<f64>, Vec<f64>)> {
    if !(db_deg > 0.0 && db_deg <= 180.0) {
        return Err(Error::param("db", "band width must be in (0, 180]"));
    }
    let n = (180.0 / db_deg).round() as usize;
    let omega: Vec<f64> = (0..n)
        .map(|i| {
            let b1 = -90.0 + i as f64 * db_deg;
            let b2 = (b1 + db_deg).min(90.0);
            crate::cosmo::counts::solid_angle_latitude_band(b1, b2)
        })
        .collect();
    let m = match freqs {
        Some(f) => {
            if f.len() != n {
                return Err(Error::param("freqs", format!("needs {n} bands")));
            }
            let fmax = f.iter().copied().fold(0.0, f64::max);
            let omax = omega.iter().copied().fold(0.0, f64::max);
            fmax / omax
        }
        None => total / (4.0 * std::f64::consts::PI),
    };
    let ni = omega.iter().map(|&o| m * o).collect();
    Ok((omega, ni))
}

/// The band index of galactic latitude `b_deg` for bands of width `db_deg` from −90°.
pub fn latitude_band(b_deg: f64, db_deg: f64) -> usize {
    let n = (180.0 / db_deg).round() as usize;
    (((b_deg + 90.0) / db_deg).floor() as usize).min(n - 1)
}

/// Keeps exactly `min(target_i, available)` galaxies in each latitude band `i`: those with the
/// smallest `keys` (independent uniforms, one per galaxy — thread- and order-independent).
pub fn select_per_band(bands: &[usize], keys: &[f64], targets: &[f64]) -> Vec<bool> {
    let mut keep = vec![false; bands.len()];
    for (i, &t) in targets.iter().enumerate() {
        let mut idx: Vec<usize> = (0..bands.len()).filter(|&k| bands[k] == i).collect();
        idx.sort_by(|&a, &b| keys[a].total_cmp(&keys[b]).then(a.cmp(&b)));
        for &k in idx.iter().take(t.round().max(0.0) as usize) {
            keep[k] = true;
        }
    }
    keep
}

/// The paper's confusion distance DV_c = ⟨DV_obs⟩ / (2 tan α) of a slice of opening α.
pub fn confusion_distance(dv: f64, alpha_deg: f64) -> f64 {
    0.5 * dv / alpha_deg.to_radians().tan()
}

/// Converts km/s to the box unit (Mpc for H0 = 100 h): d = v / (100 h).
pub fn km_s_to_box(v: f64, h: f64) -> f64 {
    v / (100.0 * h)
}

/// The redshift of a velocity cz in km/s (Euclidean).
pub fn z_of_cz(cz: f64) -> f64 {
    cz / C_KM_S
}

/// The observer's (ra, dec) of a direction vector (degrees).
pub fn direction_radec(v: &Vec3) -> (f64, f64) {
    lon_lat(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solid_angles() {
        let c = SkyCosmology::euclidean(1.0).unwrap();
        let b = Aabb::new([0.0; 3], [2000.0; 3]);
        let s = Survey::preset(SurveyKind::TwoDfgrs, [1000.0; 3], b, None, 0.0, &c).unwrap();
        // The paper: two slices of 75° × 3° cover 0.13 sr (1414/π deg²).
        assert!(
            (s.solid_angle() - 0.137).abs() < 0.001,
            "{}",
            s.solid_angle()
        );
        let sum: f64 = latitude_weights(6.0, None, 1.0).unwrap().0.iter().sum();
        assert!((sum - 4.0 * std::f64::consts::PI).abs() < 1e-12);
    }

    #[test]
    fn survey_must_fit() {
        let c = SkyCosmology::euclidean(1.0).unwrap();
        let b = Aabb::new([0.0; 3], [100.0; 3]);
        assert!(Survey::preset(SurveyKind::Rc3, [50.0; 3], b, None, 10.0, &c).is_err());
        assert!(Survey::preset(SurveyKind::Box, [150.0; 3], b, None, 0.0, &c).is_err());
    }
}
