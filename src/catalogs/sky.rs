//! The observer's sky: Cartesian ↔ (ra, dec, distance) ↔ redshift, and galactic coordinates.
//!
//! # Frames and units
//! * The box axes are the equatorial (ICRS) axes: +x points to ra = 0, dec = 0; +z to the north
//!   celestial pole. ra ∈ [0°, 360°), dec ∈ [−90°, 90°]; distances are comoving, in the box's
//!   length unit, which is **Mpc for H0 = 100 h km s⁻¹ Mpc⁻¹** — with h = 1 (the default) that is
//!   Mpc/h, the unit of the paper's boxes (131,908 km/s = 1,319.08 Mpc/h).
//! * Distance–redshift: the paper's Euclidean Hubble law D = c z / H0 (D_L = D), or a flat ΛCDM
//!   model (Ω_m, Ω_Λ = 1 − Ω_m, radiation neglected): D_C = (c/H0) ∫₀^z dz′/E(z′),
//!   E = √(Ω_m (1+z)³ + Ω_Λ), D_L = (1 + z) D_C.
//! * Galactic (l, b): the rotation ICRS → galactic of the Hipparcos catalogue (ESA 1997, vol. 1,
//!   §1.5.3): the north galactic pole at (α, δ) = (192.85948°, 27.12825°) and the galactic
//!   longitude of the north celestial pole l = 122.93192°, defined directly in ICRS. The matrix
//!   is built from these three angles ([`icrs_to_galactic_matrix`]).
//!
//! ```
//! use vorocosm::catalogs::sky::{galactic_from_icrs, SkyCosmology};
//! let (l, b) = galactic_from_icrs(192.85948, 27.12825);
//! assert!((b - 90.0).abs() < 1e-9);
//! let c = SkyCosmology::flat_lcdm(1.0, 0.3).unwrap();
//! let d = c.comoving_distance(0.1);
//! assert!((c.redshift(d).unwrap() - 0.1).abs() < 1e-13);
//! # let _ = l;
//! ```

use crate::analytic::quad::{integrate, QuadTol};
use crate::cosmo::photometry::C_KM_S;
use crate::error::{Error, Result};
use crate::geom::Vec3;
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Right ascension of the north galactic pole in ICRS (degrees; Hipparcos, ESA 1997).
pub const NGP_RA_DEG: f64 = 192.859_48;
/// Declination of the north galactic pole in ICRS (degrees; Hipparcos, ESA 1997).
pub const NGP_DEC_DEG: f64 = 27.128_25;
/// Galactic longitude of the north celestial pole (degrees; Hipparcos, ESA 1997).
pub const NCP_L_DEG: f64 = 122.931_92;

/// The rotation matrix taking ICRS unit vectors to galactic unit vectors, built from the
/// Hipparcos defining angles: its rows are the galactic x axis (towards the galactic centre),
/// y axis (l = 90°) and z axis (the north galactic pole), in ICRS.
pub fn icrs_to_galactic_matrix() -> Rotation3<f64> {
    let (a, d) = (NGP_RA_DEG.to_radians(), NGP_DEC_DEG.to_radians());
    let zg = Vector3::new(d.cos() * a.cos(), d.cos() * a.sin(), d.sin());
    // The NCP's component perpendicular to the pole points to galactic longitude l_NCP.
    let ncp = Vector3::z();
    let u = (ncp - zg * ncp.dot(&zg)).normalize();
    let w = zg.cross(&u);
    let l = NCP_L_DEG.to_radians();
    let xg = u * l.cos() - w * l.sin();
    let yg = u * l.sin() + w * l.cos();
    let m = Matrix3::from_rows(&[xg.transpose(), yg.transpose(), zg.transpose()]);
    Rotation3::from_matrix_unchecked(m)
}

fn rotation() -> &'static Rotation3<f64> {
    static R: std::sync::OnceLock<Rotation3<f64>> = std::sync::OnceLock::new();
    R.get_or_init(icrs_to_galactic_matrix)
}

/// Unit vector of (lon, lat) in degrees.
pub fn unit_vector(lon_deg: f64, lat_deg: f64) -> Vec3 {
    let (a, d) = (lon_deg.to_radians(), lat_deg.to_radians());
    [d.cos() * a.cos(), d.cos() * a.sin(), d.sin()]
}

/// (lon, lat) in degrees of a non-zero vector, lon ∈ [0, 360).
pub fn lon_lat(v: &Vec3) -> (f64, f64) {
    let rho = v[0].hypot(v[1]);
    let mut lon = v[1].atan2(v[0]).to_degrees();
    if lon < 0.0 {
        lon += 360.0;
    }
    if lon >= 360.0 {
        lon -= 360.0;
    }
    (lon, v[2].atan2(rho).to_degrees())
}

/// Galactic (l, b) in degrees of the ICRS direction (ra, dec) in degrees.
pub fn galactic_from_icrs(ra_deg: f64, dec_deg: f64) -> (f64, f64) {
    let v = unit_vector(ra_deg, dec_deg);
    let g = rotation() * Vector3::new(v[0], v[1], v[2]);
    lon_lat(&[g.x, g.y, g.z])
}

/// Galactic (l, b) in degrees of the ICRS direction of the non-zero vector `v` (any length):
/// the rotation applied to the vector itself, without the round trip through (ra, dec) of
/// [`galactic_from_icrs`] (the two agree to rounding, ~1e-14 degrees).
pub fn galactic_from_vector(v: &Vec3) -> (f64, f64) {
    let g = rotation() * Vector3::new(v[0], v[1], v[2]);
    lon_lat(&[g.x, g.y, g.z])
}

/// ICRS (ra, dec) in degrees of the galactic direction (l, b) in degrees.
pub fn icrs_from_galactic(l_deg: f64, b_deg: f64) -> (f64, f64) {
    let v = unit_vector(l_deg, b_deg);
    let e = rotation().inverse() * Vector3::new(v[0], v[1], v[2]);
    lon_lat(&[e.x, e.y, e.z])
}

/// How comoving distance and redshift are related.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum DistanceRelation {
    /// The paper's Euclidean Hubble law z = H0 D / c, D_L = D.
    Euclidean,
    /// Flat ΛCDM with matter density Ω_m (Ω_Λ = 1 − Ω_m, no radiation).
    FlatLcdm {
        /// Ω_m ∈ [0, 1].
        omega_m: f64,
    },
}

/// Redshift step of the ΛCDM distance table (nodes; distances between nodes by 8-point
/// Gauss–Legendre on the sub-interval).
pub const LCDM_TABLE_DZ: f64 = 1.0 / 128.0;
/// Largest redshift of the ΛCDM distance table.
pub const LCDM_TABLE_ZMAX: f64 = 20.0;

#[derive(Debug)]
struct LcdmTable {
    om: f64,
    /// D_C / D_H at z_k = k · LCDM_TABLE_DZ.
    d: Vec<f64>,
}

impl LcdmTable {
    fn e(&self, z: f64) -> f64 {
        let a = 1.0 + z;
        (self.om * a * a * a + (1.0 - self.om)).sqrt()
    }

    fn new(om: f64) -> Result<Self> {
        let n = (LCDM_TABLE_ZMAX / LCDM_TABLE_DZ).round() as usize;
        let mut t = LcdmTable {
            om,
            d: Vec::with_capacity(n + 1),
        };
        t.d.push(0.0);
        let mut acc = crate::cells::stats::KahanSum::default();
        for k in 0..n {
            let (a, b) = (k as f64 * LCDM_TABLE_DZ, (k + 1) as f64 * LCDM_TABLE_DZ);
            acc.add(gauss_legendre8(|z| 1.0 / t.e(z), a, b));
            t.d.push(acc.value());
        }
        // Cross-check against the project's adaptive Gauss–Kronrod quadrature.
        let whole = integrate(
            |z| 1.0 / t.e(z),
            0.0,
            LCDM_TABLE_ZMAX,
            QuadTol::new(0.0, 1e-13),
        )?;
        let last = t.d[n];
        if (whole.value - last).abs() > 1e-12 * last {
            return Err(Error::Numerical(format!(
                "ΛCDM distance table: {last} vs adaptive quadrature {}",
                whole.value
            )));
        }
        Ok(t)
    }

    /// D_C / D_H at z ∈ [0, LCDM_TABLE_ZMAX].
    fn dc(&self, z: f64) -> f64 {
        let k = ((z / LCDM_TABLE_DZ).floor() as usize).min(self.d.len() - 2);
        let a = k as f64 * LCDM_TABLE_DZ;
        self.d[k] + gauss_legendre8(|x| 1.0 / self.e(x), a, z)
    }
}

/// 8-point Gauss–Legendre rule on [a, b] (exact for polynomials of degree 15; on the table's
/// sub-intervals of width ≤ 1/128 the ΛCDM integrand's error is far below 1e-16).
fn gauss_legendre8<F: Fn(f64) -> f64>(f: F, a: f64, b: f64) -> f64 {
    const X: [f64; 4] = [
        0.183_434_642_495_649_8,
        0.525_532_409_916_329,
        0.796_666_477_413_626_7,
        0.960_289_856_497_536_3,
    ];
    const W: [f64; 4] = [
        0.362_683_783_378_362,
        0.313_706_645_877_887_3,
        0.222_381_034_453_374_5,
        0.101_228_536_290_376_3,
    ];
    let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
    let mut s = 0.0;
    for k in 0..4 {
        s += W[k] * (f(c - h * X[k]) + f(c + h * X[k]));
    }
    s * h
}

/// Distance–redshift relation with h (the box unit is Mpc for H0 = 100 h; h = 1: Mpc/h).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SkyCosmology {
    /// Dimensionless Hubble parameter.
    pub h: f64,
    /// The relation.
    pub relation: DistanceRelation,
    #[serde(skip)]
    table: Option<Arc<LcdmTable>>,
}

impl PartialEq for SkyCosmology {
    fn eq(&self, o: &Self) -> bool {
        self.h == o.h && self.relation == o.relation
    }
}

impl SkyCosmology {
    /// The paper's Euclidean relation with this h.
    ///
    /// # Errors
    /// h not positive and finite.
    pub fn euclidean(h: f64) -> Result<Self> {
        check_h(h)?;
        Ok(SkyCosmology {
            h,
            relation: DistanceRelation::Euclidean,
            table: None,
        })
    }

    /// Flat ΛCDM with this h and Ω_m (the distance table is computed here, by the project's
    /// adaptive Gauss–Kronrod quadrature).
    ///
    /// # Errors
    /// h not positive, Ω_m outside [0, 1], or a quadrature failure.
    pub fn flat_lcdm(h: f64, omega_m: f64) -> Result<Self> {
        check_h(h)?;
        if !(omega_m.is_finite() && (0.0..=1.0).contains(&omega_m)) {
            return Err(Error::param(
                "om",
                format!("Ω_m must be in [0, 1], got {omega_m}"),
            ));
        }
        Ok(SkyCosmology {
            h,
            relation: DistanceRelation::FlatLcdm { omega_m },
            table: Some(Arc::new(LcdmTable::new(omega_m)?)),
        })
    }

    /// Parses `euclid`, `euclid:h=0.623`, or `flat:h=0.7,om=0.3` (h defaults to 1, Ω_m to 0.3).
    ///
    /// # Errors
    /// An unknown form or bad numbers.
    pub fn parse(s: &str) -> Result<Self> {
        let s = s.trim();
        let (kind, rest) = s.split_once(':').unwrap_or((s, ""));
        let mut h = 1.0;
        let mut om = 0.3;
        for kv in rest.split(',').filter(|t| !t.trim().is_empty()) {
            let (k, v) = kv
                .split_once('=')
                .ok_or_else(|| Error::param("cosmology", format!("'{kv}' is not key=value")))?;
            let v: f64 = v
                .trim()
                .parse()
                .map_err(|_| Error::param("cosmology", format!("'{v}' is not a number")))?;
            match k.trim() {
                "h" => h = v,
                "om" | "omega_m" => om = v,
                o => {
                    return Err(Error::param(
                        "cosmology",
                        format!("unknown parameter '{o}' (expected h, om)"),
                    ))
                }
            }
        }
        match kind.to_ascii_lowercase().as_str() {
            "euclid" | "euclidean" => {
                if rest.contains("om") {
                    return Err(Error::param("cosmology", "euclid takes only h"));
                }
                SkyCosmology::euclidean(h)
            }
            "flat" | "lcdm" | "flat-lcdm" => SkyCosmology::flat_lcdm(h, om),
            o => Err(Error::param(
                "cosmology",
                format!("unknown cosmology '{o}' (expected euclid or flat:h=..,om=..)"),
            )),
        }
    }

    /// A short description for headers (`euclid h=1` or `flat-LCDM h=0.7 Om=0.3`).
    pub fn describe(&self) -> String {
        match self.relation {
            DistanceRelation::Euclidean => format!("euclid h={}", self.h),
            DistanceRelation::FlatLcdm { omega_m } => {
                format!("flat-LCDM h={} Om={}", self.h, omega_m)
            }
        }
    }

    /// The Hubble distance c/H0 in the box unit (Mpc for H0 = 100 h).
    pub fn hubble_distance(&self) -> f64 {
        C_KM_S / (100.0 * self.h)
    }

    /// Comoving distance at redshift z ≥ 0 (box unit). ΛCDM beyond the table's reach
    /// ([`LCDM_TABLE_ZMAX`]) is integrated directly.
    pub fn comoving_distance(&self, z: f64) -> f64 {
        let dh = self.hubble_distance();
        match (&self.relation, &self.table) {
            (DistanceRelation::FlatLcdm { .. }, Some(t)) if z <= LCDM_TABLE_ZMAX => dh * t.dc(z),
            (DistanceRelation::FlatLcdm { omega_m }, _) => {
                let om = *omega_m;
                let f = |x: f64| 1.0 / (om * (1.0 + x).powi(3) + 1.0 - om).sqrt();
                dh * integrate(f, 0.0, z, QuadTol::new(0.0, 1e-14))
                    .map(|i| i.value)
                    .unwrap_or(f64::NAN)
            }
            _ => dh * z,
        }
    }

    /// Luminosity distance at redshift z (box unit): D (Euclidean) or (1 + z) D_C.
    pub fn luminosity_distance(&self, z: f64) -> f64 {
        match self.relation {
            DistanceRelation::Euclidean => self.comoving_distance(z),
            DistanceRelation::FlatLcdm { .. } => (1.0 + z) * self.comoving_distance(z),
        }
    }

    /// Redshift of a comoving distance d ≥ 0 (the inverse of [`Self::comoving_distance`]; for
    /// ΛCDM by Newton's method on the tabulated integral, to rounding).
    ///
    /// # Errors
    /// d negative or not finite, or beyond the table's reach.
    pub fn redshift(&self, d: f64) -> Result<f64> {
        if !(d.is_finite() && d >= 0.0) {
            return Err(Error::param("distance", format!("must be ≥ 0, got {d}")));
        }
        let dh = self.hubble_distance();
        let t = match (&self.relation, &self.table) {
            (DistanceRelation::FlatLcdm { .. }, Some(t)) => t,
            _ => return Ok(d / dh),
        };
        let x = d / dh;
        if x > *t.d.last().unwrap_or(&0.0) {
            return Err(Error::param(
                "distance",
                format!("{d} is beyond z = {LCDM_TABLE_ZMAX}"),
            ));
        }
        // Bracket on the nodes, then Newton (dD/dz = 1/E).
        let k = t.d.partition_point(|&v| v <= x).saturating_sub(1);
        let (za, zb) = (k as f64 * LCDM_TABLE_DZ, (k + 1) as f64 * LCDM_TABLE_DZ);
        let mut z = za + (x - t.d[k]) * t.e(za);
        for _ in 0..8 {
            let step = (t.dc(z) - x) * t.e(z);
            z = (z - step).clamp(za, zb);
            if step.abs() <= 1e-17 * z.max(1e-300) {
                break;
            }
        }
        Ok(z)
    }
}

fn check_h(h: f64) -> Result<()> {
    if h.is_finite() && h > 0.0 {
        Ok(())
    } else {
        Err(Error::param("h", format!("must be positive, got {h}")))
    }
}

/// A position seen from an observer.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SkyPosition {
    /// Right ascension (degrees, [0, 360)).
    pub ra: f64,
    /// Declination (degrees).
    pub dec: f64,
    /// Comoving distance (box unit).
    pub distance: f64,
}

/// (ra, dec, distance) of `p` seen from `observer` (box axes = equatorial axes).
pub fn sky_from_cartesian(p: &Vec3, observer: &Vec3) -> SkyPosition {
    let r = [p[0] - observer[0], p[1] - observer[1], p[2] - observer[2]];
    let (ra, dec) = lon_lat(&r);
    SkyPosition {
        ra,
        dec,
        distance: (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt(),
    }
}

/// The Cartesian position of (ra, dec, distance) seen from `observer`.
pub fn cartesian_from_sky(ra_deg: f64, dec_deg: f64, distance: f64, observer: &Vec3) -> Vec3 {
    let u = unit_vector(ra_deg, dec_deg);
    std::array::from_fn(|k| observer[k] + distance * u[k])
}

/// Converts sky coordinates (ra, dec in degrees, redshift z) to comoving Cartesian positions
/// about `observer` with the cosmology `c` (what `--sky ra,dec,z` does to a real catalog).
///
/// # Errors
/// [`Error::InvalidCoordinate`] for a non-finite value or z < 0 (row index reported), dec
/// outside [−90°, 90°], or lengths that differ.
pub fn cartesian_from_redshifts(
    ra: &[f64],
    dec: &[f64],
    z: &[f64],
    c: &SkyCosmology,
    observer: &Vec3,
) -> Result<Vec<Vec3>> {
    if ra.len() != dec.len() || ra.len() != z.len() {
        return Err(Error::param(
            "sky",
            "ra, dec and z columns have different lengths",
        ));
    }
    let mut out = Vec::with_capacity(ra.len());
    for i in 0..ra.len() {
        for v in [ra[i], dec[i], z[i]] {
            if !v.is_finite() {
                return Err(Error::InvalidCoordinate { index: i, value: v });
            }
        }
        if !(-90.0..=90.0).contains(&dec[i]) {
            return Err(Error::param(
                "dec",
                format!("row {i}: declination {} outside [-90, 90]", dec[i]),
            ));
        }
        if z[i] < 0.0 {
            return Err(Error::param(
                "z",
                format!("row {i}: negative redshift {}", z[i]),
            ));
        }
        let d = c.comoving_distance(z[i]);
        out.push(cartesian_from_sky(ra[i], dec[i], d, observer));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_is_orthonormal() {
        let r = icrs_to_galactic_matrix();
        let m = r.matrix();
        let i = m * m.transpose();
        assert!((i - Matrix3::identity()).abs().max() < 1e-15);
        assert!((m.determinant() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn parse_forms() {
        assert_eq!(
            SkyCosmology::parse("euclid").unwrap().relation,
            DistanceRelation::Euclidean
        );
        let c = SkyCosmology::parse("flat:h=0.7,om=0.25").unwrap();
        assert_eq!(c.h, 0.7);
        assert_eq!(c.relation, DistanceRelation::FlatLcdm { omega_m: 0.25 });
        assert!(SkyCosmology::parse("open:h=1").is_err());
        assert!(SkyCosmology::parse("flat:om=2").is_err());
        assert!(SkyCosmology::parse("flat:h=-1").is_err());
    }
}
