//! Survey slices: what a redshift survey observes — an observer, a right-ascension range (a
//! dihedral wedge about the polar axis through the observer), a declination band (bounded by
//! two cones) and a distance range.
//!
//! * [`Slice::contains`] is an exact point test (signs of polynomials in the input numbers,
//!   evaluated with expansions): use it to sample galaxies.
//! * [`slice_face_pieces`]: the face polygons of a cell meeting the slice. Each face is first
//!   clipped exactly by the RA wedge ([`super::wedge`]); the area inside the declination band
//!   and the distance range is then computed by adaptive triangle subdivision with exact point
//!   tests, with a stated error (see [`SlicePiece::area_error`]).
//! * Presets: [`preset_2dfgrs`] (two slices 75° × 3°) and [`preset_cfa2`] (130° × 6°), on the
//!   equator of an observer at the given position, as in the paper's simulated slices; for an
//!   equatorial slice the half-thickness at cylindrical radius `ρ` is `ρ tan(α/2)`
//!   ([`Slice::half_thickness`]; the paper's ΔZ).
//!
//! RA is the azimuth about +z measured from +x towards +y; Dec the elevation above the x–y
//! plane through the observer.

use super::wedge::{wedge_face_pieces, Wedge};
use crate::cells::{Cell, Order, Selection, Tessellation};
use crate::error::{Error, Result};
use crate::geom::{add, norm, scale, sub, Expansion, Vec3};

/// A survey slice.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Slice {
    /// Observer position.
    pub observer: Vec3,
    /// RA range (radians), opening in (0, π].
    pub ra_min: f64,
    /// Upper RA (radians).
    pub ra_max: f64,
    /// Lower declination (radians).
    pub dec_min: f64,
    /// Upper declination (radians).
    pub dec_max: f64,
    /// Minimum distance from the observer.
    pub r_min: f64,
    /// Maximum distance from the observer.
    pub r_max: f64,
}

impl Slice {
    /// A slice from its ranges (angles in radians).
    ///
    /// # Errors
    /// Non-finite input, an RA opening outside (0, π], `dec_min ≥ dec_max` or outside
    /// [−π/2, π/2], or a distance range not `0 ≤ r_min < r_max`.
    pub fn new(observer: Vec3, ra: (f64, f64), dec: (f64, f64), r: (f64, f64)) -> Result<Slice> {
        let s = Slice {
            observer,
            ra_min: ra.0,
            ra_max: ra.1,
            dec_min: dec.0,
            dec_max: dec.1,
            r_min: r.0,
            r_max: r.1,
        };
        let all = [ra.0, ra.1, dec.0, dec.1, r.0, r.1];
        if !(observer.iter().chain(all.iter()).all(|x| x.is_finite())) {
            return Err(Error::param("slice", "all parameters must be finite"));
        }
        let h = std::f64::consts::FRAC_PI_2;
        if !(dec.0 < dec.1 && dec.0 >= -h && dec.1 <= h) {
            return Err(Error::param(
                "slice",
                "needs -90° ≤ dec_min < dec_max ≤ 90°",
            ));
        }
        if !(r.0 >= 0.0 && r.0 < r.1) {
            return Err(Error::param("slice", "needs 0 ≤ r_min < r_max"));
        }
        s.wedge()?;
        Ok(s)
    }

    /// An equatorial slice: RA `centre ± width/2`, Dec `±alpha/2` (degrees), distances
    /// `[r_min, r_max]`.
    ///
    /// # Errors
    /// As [`Slice::new`].
    pub fn equatorial(
        observer: Vec3,
        ra_center_deg: f64,
        width_deg: f64,
        alpha_deg: f64,
        r: (f64, f64),
    ) -> Result<Slice> {
        let c = ra_center_deg.to_radians();
        let w = 0.5 * width_deg.to_radians();
        let a = 0.5 * alpha_deg.to_radians();
        Slice::new(observer, (c - w, c + w), (-a, a), r)
    }

    /// The RA wedge about the polar axis through the observer.
    ///
    /// # Errors
    /// An RA opening outside (0, π].
    pub fn wedge(&self) -> Result<Wedge> {
        Wedge::about_axis(
            self.observer,
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
            self.ra_min,
            self.ra_max,
        )
    }

    /// Half-thickness in z of an equatorial slice (`dec = ±α/2`) at cylindrical radius `rho`:
    /// `ΔZ = ρ tan(α/2)`.
    pub fn half_thickness(&self, rho: f64) -> f64 {
        rho * (0.5 * (self.dec_max - self.dec_min)).tan()
    }

    /// Exact test: is the input point `p` in the slice (RA strictly inside the wedge, Dec and
    /// distance in their closed ranges, with the range ends as the given `f64` numbers)?
    pub fn contains(&self, p: &Vec3) -> bool {
        let Ok(w) = self.wedge() else { return false };
        // Filter: the same polynomials in f64 with a margin far above their rounding errors
        // (relative 1e-10 of the magnitudes involved); the exact evaluation below otherwise.
        let r: Vec3 = sub(p, &self.observer);
        let rr = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        let mag = rr
            + p.iter()
                .chain(self.observer.iter())
                .fold(0.0f64, |m, x| m.max(x * x));
        let tol = 1e-10 * mag;
        let tol1 = 1e-10 * mag.sqrt();
        let mut margins = [0.0f64; 6];
        for (j, pl) in w.planes.iter().enumerate() {
            let l1 = pl.n[0].abs() + pl.n[1].abs() + pl.n[2].abs();
            margins[j] = (pl.n[0] * p[0] + pl.n[1] * p[1] + pl.n[2] * p[2] - pl.d)
                / (l1 * tol1 + pl.d.abs() * 1e-10 + f64::MIN_POSITIVE);
        }
        margins[2] = (rr - self.r_min * self.r_min) / (tol + 1e-10 * self.r_min * self.r_min);
        margins[3] = (self.r_max * self.r_max - rr) / (tol + 1e-10 * self.r_max * self.r_max);
        let cone = |z: f64, s: f64| {
            // z − s|r| (the sign of the exact test), in units of its error scale.
            (z - s * rr.sqrt()) / tol1
        };
        margins[4] = cone(r[2], self.dec_min.sin());
        margins[5] = cone(-r[2], -self.dec_max.sin());
        if margins.iter().all(|&m| m > 1.0) {
            return true;
        }
        if margins.iter().any(|&m| m < -1.0) {
            return false;
        }
        if !w.contains(p) {
            return false;
        }
        let r: [Expansion; 3] = std::array::from_fn(|k| Expansion::diff2(p[k], self.observer[k]));
        let rr = r[0].mul(&r[0]).add(&r[1].mul(&r[1])).add(&r[2].mul(&r[2]));
        if rr.sub(&Expansion::product2(self.r_min, self.r_min)).sign() < 0 {
            return false;
        }
        if rr.sub(&Expansion::product2(self.r_max, self.r_max)).sign() > 0 {
            return false;
        }
        // z ≥ s|r| with s = sin(dec_min); −z ≥ −sin(dec_max)|r|.
        let z = r[2].clone();
        above_cone(&z, &rr, self.dec_min.sin()) && above_cone(&z.neg(), &rr, -self.dec_max.sin())
    }
}

/// Exact `z ≥ s·√rr`.
fn above_cone(z: &Expansion, rr: &Expansion, s: f64) -> bool {
    let q = z.mul(z).sub(&rr.mul(&Expansion::product2(s, s))); // z² − s² rr
    if s >= 0.0 {
        z.sign() >= 0 && q.sign() >= 0
    } else {
        z.sign() >= 0 || q.sign() <= 0
    }
}

/// The paper's 2dFGRS geometry: two equatorial slices 75° long and 3° wide on opposite sides of
/// the observer (RA centred on 0° and 180°), distances `[0, r_max]`.
///
/// # Errors
/// `r_max ≤ 0` or non-finite input.
pub fn preset_2dfgrs(observer: Vec3, r_max: f64) -> Result<[Slice; 2]> {
    Ok([
        Slice::equatorial(observer, 0.0, 75.0, 3.0, (0.0, r_max))?,
        Slice::equatorial(observer, 180.0, 75.0, 3.0, (0.0, r_max))?,
    ])
}

/// The paper's CfA2 geometry: one equatorial slice 130° long and 6° wide (RA centred on 0°).
///
/// # Errors
/// `r_max ≤ 0` or non-finite input.
pub fn preset_cfa2(observer: Vec3, r_max: f64) -> Result<Slice> {
    Slice::equatorial(observer, 0.0, 130.0, 6.0, (0.0, r_max))
}

/// A face polygon meeting a slice.
#[derive(Clone, Debug, PartialEq)]
pub struct SlicePiece {
    /// Cell (seed id).
    pub cell: u32,
    /// Face index in the cell.
    pub face: usize,
    /// Neighbour across the face.
    pub neighbor: i64,
    /// The face clipped exactly by the RA wedge.
    pub wedge_piece: Vec<Vec3>,
    /// Area of the face inside the slice (estimate).
    pub area: f64,
    /// Error bound of `area`: half the area of the finest triangles whose sample points
    /// disagree. It bounds the error when the slice's boundary curves are resolved by the
    /// subdivision (triangles smaller than `tol` where they cross a boundary, and no boundary
    /// passing through a triangle of size `coarse` without separating its samples).
    pub area_error: f64,
}

/// The faces of `cell` meeting the slice, with their areas inside the slice (every face of the
/// cell; [`visit_slice`] reports each face once). `tol` is the finest triangle size near the
/// slice boundary and `coarse` the largest triangle accepted without subdivision.
///
/// # Errors
/// `tol` or `coarse` not positive, and errors of the wedge clipping.
pub fn slice_face_pieces(
    t: &Tessellation,
    cell: &Cell,
    s: &Slice,
    tol: f64,
    coarse: f64,
) -> Result<Vec<SlicePiece>> {
    if !(tol > 0.0 && coarse >= tol) {
        return Err(Error::param("tol", "needs 0 < tol ≤ coarse"));
    }
    let w = s.wedge()?;
    let mut out = Vec::new();
    for fp in wedge_face_pieces(t, cell, &w)? {
        let mut acc = (0.0, 0.0, false);
        let v = &fp.vertices;
        for k in 1..v.len() - 1 {
            subdivide(s, [v[0], v[k], v[k + 1]], tol, coarse, 0, &mut acc);
        }
        if acc.2 || acc.0 > 0.0 {
            out.push(SlicePiece {
                cell: fp.cell,
                face: fp.face,
                neighbor: fp.neighbor,
                wedge_piece: fp.vertices.clone(),
                area: acc.0,
                area_error: acc.1,
            });
        }
    }
    Ok(out)
}

fn tri_area(t: &[Vec3; 3]) -> f64 {
    0.5 * norm(&crate::geom::cross(&sub(&t[1], &t[0]), &sub(&t[2], &t[0])))
}

fn subdivide(
    s: &Slice,
    t: [Vec3; 3],
    tol: f64,
    coarse: f64,
    depth: u32,
    acc: &mut (f64, f64, bool),
) {
    let c = scale(&add(&add(&t[0], &t[1]), &t[2]), 1.0 / 3.0);
    let ins = [
        s.contains(&t[0]),
        s.contains(&t[1]),
        s.contains(&t[2]),
        s.contains(&c),
    ];
    let n_in = ins.iter().filter(|&&b| b).count();
    if n_in > 0 {
        acc.2 = true;
    }
    let diam = norm(&sub(&t[0], &t[1]))
        .max(norm(&sub(&t[1], &t[2])))
        .max(norm(&sub(&t[2], &t[0])));
    let a = tri_area(&t);
    if (n_in == 0 || n_in == 4) && diam <= coarse {
        if n_in == 4 {
            acc.0 += a;
        }
        return;
    }
    if diam <= tol || depth >= 40 {
        acc.0 += a * n_in as f64 / 4.0;
        acc.1 += 0.5 * a;
        return;
    }
    let m01 = scale(&add(&t[0], &t[1]), 0.5);
    let m12 = scale(&add(&t[1], &t[2]), 0.5);
    let m20 = scale(&add(&t[2], &t[0]), 0.5);
    for tt in [
        [t[0], m01, m20],
        [m01, t[1], m12],
        [m20, m12, t[2]],
        [m01, m12, m20],
    ] {
        subdivide(s, tt, tol, coarse, depth + 1, acc);
    }
}

/// Whether `cell` is the one that reports face `f` (walls: always; shared faces: the cell of
/// smaller id; a face with a periodic image of the cell itself: the positive shift).
pub fn owns_face(cell: &Cell, f: usize) -> bool {
    let fc = &cell.faces[f];
    if fc.neighbor < 0 {
        return true;
    }
    let n = fc.neighbor as u32;
    n > cell.id || (n == cell.id && fc.shift > [0; 3])
}

/// Streams the face pieces of all cells (each face once; all seeds, including any amplify guard)
/// meeting the slice, one cell at a time. Periodic cells are used as they are (no images).
///
/// # Errors
/// As [`slice_face_pieces`] and errors of the sink.
pub fn visit_slice<S>(
    t: &Tessellation,
    s: &Slice,
    tol: f64,
    coarse: f64,
    order: Order,
    mut sink: S,
) -> Result<()>
where
    S: FnMut(Vec<SlicePiece>) -> Result<()>,
{
    // Cells whose certified ball misses the slice are not finished: they give no piece.
    t.visit_where(
        &Selection::SeedsIn(t.domain().bounds),
        order,
        |seed, r| slice_may_meet(s, seed, r),
        |c| {
            let mut v = slice_face_pieces(t, c, s, tol, coarse)?;
            v.retain(|p| owns_face(c, p.face));
            Ok(v)
        },
        |r| match r {
            Some(r) => sink(r?),
            None => sink(Vec::new()),
        },
    )
}

/// Whether the ball of radius `r` about `seed` may meet the slice: `false` only when the ball
/// lies certainly outside its distance range, its declination band or its RA range, with
/// margins (10⁻⁹ relative in distance, 10⁻⁶ rad in angle) far above the rounding of these
/// tests and of the slice's own boundary (whose ends are rounded through `sin`/`cos`).
pub fn slice_may_meet(s: &Slice, seed: &Vec3, r: f64) -> bool {
    let d = sub(seed, &s.observer);
    let rho = norm(&d);
    let m = 1e-9 * (rho + r + norm(&s.observer) + norm(seed));
    if rho - r > s.r_max + m || rho + r < s.r_min - m {
        return false;
    }
    let ang = 1e-6;
    if rho > r + m {
        let delta = (r / rho).min(1.0).asin() + ang;
        let dec = (d[2] / rho).clamp(-1.0, 1.0).asin();
        if dec - delta > s.dec_max || dec + delta < s.dec_min {
            return false;
        }
    }
    let rc = d[0].hypot(d[1]);
    if rc > r + m {
        let delta = (r / rc).min(1.0).asin() + ang;
        let ra = d[1].atan2(d[0]);
        let (mid, half) = (0.5 * (s.ra_min + s.ra_max), 0.5 * (s.ra_max - s.ra_min));
        let tau = std::f64::consts::TAU;
        let mut diff = (ra - mid).rem_euclid(tau);
        if diff > 0.5 * tau {
            diff -= tau;
        }
        if diff.abs() - half > delta {
            return false;
        }
    }
    true
}
