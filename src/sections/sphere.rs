//! Sphere sections (V_s(2,3)): the part of a sphere inside each Voronoi cell.
//!
//! Each face plane of a cell cuts the sphere in a circle; the part of the sphere inside the cell
//! is a spherical region bounded by arcs of those circles. For each cell meeting the sphere we
//! compute the arcs (exact circle–circle intersection points in `f64`), link them into boundary
//! loops with the region on the left (seen from outside), and the region's solid angle by
//! Gauss–Bonnet. For one loop `C`, the area to its left is
//!
//! `A(C) = 2π − Σ_corners ψ − Σ_arcs Δθ · cos β'`
//!
//! where `ψ` is the signed turning angle at a corner, `Δθ` the angular extent of an arc about
//! its circle's axis and `β'` the angular radius of the circle seen from the side the region is
//! on (`cos β' = −δ/R`, `δ` the distance from the sphere's centre to the face plane, positive
//! when the centre is inside the cell's half-space), so that `∫ k_g ds = Δθ cos β'` on the unit
//! sphere. A region with `m` loops in `c` connected components (convex cells can give annuli or
//! several caps) has `Ω = Σ A(C_i) − 4π (m − c)`; loops are grouped into components by mutual
//! containment (each loop's left side contains the other loops of its component), decided by a
//! winding number in the stereographic projection from the antipode of a point of the other
//! loop (on sampled polylines: an `f64` topological decision, needed only for regions with
//! several loops). The area is `R² Ω`.
//!
//! Numerical contract: these are `f64` constructions (not exact predicates): ΣΩ = 4π holds to
//! rounding (~1e-13) for spheres in general position.
//!
//! ```
//! use vorocosm::prelude::*;
//! use vorocosm::sections::sphere::{section_spheres, Sphere};
//! let d = Domain::cube(1.0);
//! let t = Tessellation::new(SeedSet::poisson(200, &d.bounds, 3).unwrap(), d).unwrap();
//! let s = Sphere::new([0.5, 0.5, 0.5], 0.3).unwrap();
//! let regions = section_spheres(&t, &[s]).unwrap();
//! let omega: f64 = regions.iter().map(|r| r.solid_angle).sum();
//! assert!((omega - 4.0 * std::f64::consts::PI).abs() < 1e-10);
//! ```

use super::plane::{basis, cell_radius};
use crate::cells::{Cell, GenKey, Order, Selection, Tessellation};
use crate::error::{Error, Result};
use crate::geom::{add, cross, dot, norm, scale, sub, Vec3};
use std::f64::consts::{PI, TAU};

/// A sphere (centre, radius).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sphere {
    /// Centre.
    pub c: Vec3,
    /// Radius (> 0).
    pub r: f64,
}

impl Sphere {
    /// The sphere of centre `c` and radius `r`.
    ///
    /// # Errors
    /// Non-finite input or `r ≤ 0`.
    pub fn new(c: Vec3, r: f64) -> Result<Sphere> {
        if !(c.iter().all(|x| x.is_finite()) && r.is_finite() && r > 0.0) {
            return Err(Error::param(
                "sphere",
                format!("needs a finite centre and a positive radius, got {c:?}, {r}"),
            ));
        }
        Ok(Sphere { c, r })
    }
}

/// An arc of a boundary loop: part of the circle where the face plane with generator `face`
/// cuts the sphere, traversed with the region on the left (seen from outside).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arc {
    /// Generator of the face (neighbour seed id and periodic shift, or wall id < 0).
    pub face: GenKey,
    /// Outward unit normal of the face plane (the circle's axis).
    pub axis: Vec3,
    /// Centre of the circle (absolute).
    pub center: Vec3,
    /// Radius of the circle.
    pub radius: f64,
    /// In-plane basis: points are `center + radius (cos θ e1 + sin θ e2)`, `e1 × e2 = axis`.
    pub e1: Vec3,
    /// Second basis vector.
    pub e2: Vec3,
    /// Start angle; the arc runs with decreasing θ from `theta0` to `theta0 − span`.
    pub theta0: f64,
    /// Angular extent (0, 2π]; 2π for a whole circle.
    pub span: f64,
}

impl Arc {
    /// The point at parameter `θ`.
    pub fn point(&self, theta: f64) -> Vec3 {
        add(
            &self.center,
            &add(
                &scale(&self.e1, self.radius * theta.cos()),
                &scale(&self.e2, self.radius * theta.sin()),
            ),
        )
    }

    /// `n + 1` points along the arc, start to end.
    pub fn polyline(&self, n: usize) -> Vec<Vec3> {
        (0..=n)
            .map(|i| self.point(self.theta0 - self.span * i as f64 / n as f64))
            .collect()
    }
}

/// The part of one sphere inside one cell (image).
#[derive(Clone, Debug, PartialEq)]
pub struct SphereRegion {
    /// Index of the sphere.
    pub sphere: usize,
    /// Cell (seed id).
    pub cell: u32,
    /// Periodic image of the cell.
    pub shift: [i32; 3],
    /// Solid angle about the sphere's centre (sr).
    pub solid_angle: f64,
    /// Area `R² Ω`.
    pub area: f64,
    /// Boundary loops (empty when the whole sphere is inside the cell).
    pub loops: Vec<Vec<Arc>>,
}

impl SphereRegion {
    /// Number of arcs.
    pub fn n_arcs(&self) -> usize {
        self.loops.iter().map(|l| l.len()).sum()
    }

    /// The boundary as polylines in (longitude, latitude) radians about the sphere's centre, one
    /// per arc (so that plots show cusps where arcs meet), for Hammer–Aitoff maps.
    pub fn arcs_lonlat(&self, sphere: &Sphere, points_per_turn: usize) -> Vec<Vec<(f64, f64)>> {
        let mut out = Vec::new();
        for l in &self.loops {
            for a in l {
                let n = ((a.span / TAU) * points_per_turn as f64).ceil().max(2.0) as usize;
                out.push(
                    a.polyline(n)
                        .iter()
                        .map(|p| lonlat(&sub(p, &sphere.c)))
                        .collect(),
                );
            }
        }
        out
    }
}

/// (longitude, latitude) in radians of a direction.
pub fn lonlat(z: &Vec3) -> (f64, f64) {
    let r = norm(z);
    (z[1].atan2(z[0]), (z[2] / r).clamp(-1.0, 1.0).asin())
}

/// The Hammer–Aitoff projection of (longitude, latitude) in radians:
/// `x = 2√2 cos φ sin(λ/2) / √(1 + cos φ cos(λ/2))`, `y = √2 sin φ / √(1 + cos φ cos(λ/2))`;
/// the whole sphere maps into the ellipse `x²/8 + y²/2 ≤ 1`.
///
/// ```
/// use vorocosm::sections::sphere::hammer_aitoff;
/// let (x, y) = hammer_aitoff(std::f64::consts::PI, 0.0);
/// assert!((x - 2.0 * 2f64.sqrt()).abs() < 1e-15 && y == 0.0);
/// ```
pub fn hammer_aitoff(lon: f64, lat: f64) -> (f64, f64) {
    let c = lat.cos();
    let d = (1.0 + c * (0.5 * lon).cos()).sqrt();
    let s2 = std::f64::consts::SQRT_2;
    (2.0 * s2 * c * (0.5 * lon).sin() / d, s2 * lat.sin() / d)
}

/// A face half-space relative to the cell image's seed: `m̂·y ≤ h`.
struct HalfSpace {
    face: GenKey,
    m: Vec3,
    h: f64,
}

fn half_spaces(t: &Tessellation, cell: &Cell) -> Vec<HalfSpace> {
    let per = t.domain().period();
    let b = &t.domain().bounds;
    cell.faces
        .iter()
        .map(|f| {
            if f.neighbor >= 0 {
                let q = t.seed(f.neighbor as u32);
                let m: Vec3 =
                    std::array::from_fn(|k| (q[k] - cell.seed[k]) + f.shift[k] as f64 * per[k]);
                let l = norm(&m);
                HalfSpace {
                    face: (f.neighbor, f.shift),
                    m: scale(&m, 1.0 / l),
                    h: 0.5 * l,
                }
            } else {
                let w = (-f.neighbor - 1) as usize;
                let (axis, upper) = (w / 2, w % 2 == 1);
                let mut m = [0.0; 3];
                m[axis] = if upper { 1.0 } else { -1.0 };
                let x = if upper { b.hi[axis] } else { b.lo[axis] } - cell.seed[axis];
                HalfSpace {
                    face: (f.neighbor, [0; 3]),
                    m,
                    h: if upper { x } else { -x },
                }
            }
        })
        .collect()
}

/// Identity of a circle–circle intersection point: (circle, circle, which of the two).
type PointId = (usize, usize, bool);

struct Circle {
    hs: usize,
    delta: f64,
    cc: Vec3, // relative to the sphere centre
    rc: f64,
    e1: Vec3,
    e2: Vec3,
}

impl Circle {
    fn theta(&self, z: &Vec3) -> f64 {
        let w = sub(z, &self.cc);
        dot(&w, &self.e2).atan2(dot(&w, &self.e1))
    }
    fn point(&self, th: f64) -> Vec3 {
        add(
            &self.cc,
            &add(
                &scale(&self.e1, self.rc * th.cos()),
                &scale(&self.e2, self.rc * th.sin()),
            ),
        )
    }
}

/// The region of `sphere` inside the image `cell + shift∘L`, or `None` when they do not meet.
///
/// # Errors
/// Inconsistent arc linking (only for degenerate configurations, e.g. three face circles
/// through one point of the sphere).
pub fn sphere_cell(
    t: &Tessellation,
    cell: &Cell,
    sphere: &Sphere,
    shift: [i32; 3],
) -> Result<Option<SphereRegion>> {
    let per = t.domain().period();
    let origin: Vec3 = std::array::from_fn(|k| cell.seed[k] + shift[k] as f64 * per[k]);
    let c_rel = sub(&sphere.c, &origin);
    let rho = sphere.r;
    let hs = half_spaces(t, cell);
    let mut circles: Vec<Circle> = Vec::new();
    for (i, h) in hs.iter().enumerate() {
        let delta = h.h - dot(&h.m, &c_rel);
        if delta <= -rho {
            return Ok(None);
        }
        if delta >= rho {
            continue;
        }
        let (e1, e2) = basis(&h.m);
        circles.push(Circle {
            hs: i,
            delta,
            cc: scale(&h.m, delta),
            rc: (rho * rho - delta * delta).sqrt(),
            e1,
            e2,
        });
    }
    let make = |loops: Vec<Vec<Arc>>, omega: f64| SphereRegion {
        sphere: 0,
        cell: cell.id,
        shift,
        solid_angle: omega,
        area: rho * rho * omega,
        loops,
    };
    if circles.is_empty() {
        return Ok(Some(make(Vec::new(), 4.0 * PI)));
    }
    let inside = |z: &Vec3, skip: usize| {
        circles
            .iter()
            .enumerate()
            .all(|(j, c)| j == skip || dot(&hs[c.hs].m, z) <= c.delta)
    };
    // Breakpoints: (circle, θ, id) with id = (min, max, ±).
    let nc = circles.len();
    let mut bps: Vec<Vec<(f64, PointId)>> = vec![Vec::new(); nc];
    let mut pts: Vec<((usize, usize, bool), Vec3)> = Vec::new();
    for f in 0..nc {
        for g in f + 1..nc {
            let (mf, mg) = (hs[circles[f].hs].m, hs[circles[g].hs].m);
            let u = cross(&mf, &mg);
            let uu = dot(&u, &u);
            if uu < 1e-28 {
                continue;
            }
            let z0 = scale(
                &add(
                    &scale(&cross(&mg, &u), circles[f].delta),
                    &scale(&cross(&u, &mf), circles[g].delta),
                ),
                1.0 / uu,
            );
            let t2 = (rho * rho - dot(&z0, &z0)) / uu;
            if t2 <= 0.0 {
                continue;
            }
            let tt = t2.sqrt();
            for (sgn, pos) in [(1.0, true), (-1.0, false)] {
                let z = add(&z0, &scale(&u, sgn * tt));
                let id = (f, g, pos);
                bps[f].push((circles[f].theta(&z), id));
                bps[g].push((circles[g].theta(&z), id));
                pts.push((id, z));
            }
        }
    }
    // Arcs (decreasing θ) kept when their midpoint is inside all other half-spaces.
    struct RawArc {
        circle: usize,
        th0: f64,
        span: f64,
        start: Option<(usize, usize, bool)>,
        end: Option<(usize, usize, bool)>,
    }
    let mut arcs: Vec<RawArc> = Vec::new();
    for f in 0..nc {
        let b = &mut bps[f];
        b.sort_by(|a, c| a.0.total_cmp(&c.0));
        if b.is_empty() {
            if inside(&circles[f].point(0.0), f) {
                arcs.push(RawArc {
                    circle: f,
                    th0: 0.0,
                    span: TAU,
                    start: None,
                    end: None,
                });
            }
            continue;
        }
        let m = b.len();
        for i in 0..m {
            let (th0, id0) = b[i];
            let (th1, id1) = b[(i + m - 1) % m];
            let mut span = th0 - th1;
            if span <= 0.0 {
                span += TAU;
            }
            let mid = circles[f].point(th0 - 0.5 * span);
            if inside(&mid, f) {
                arcs.push(RawArc {
                    circle: f,
                    th0,
                    span,
                    start: Some(id0),
                    end: Some(id1),
                });
            }
        }
    }
    if arcs.is_empty() {
        return Ok(None);
    }
    let to_arc = |a: &RawArc| {
        let c = &circles[a.circle];
        let h = &hs[c.hs];
        Arc {
            face: h.face,
            axis: h.m,
            center: add(&sphere.c, &c.cc),
            radius: c.rc,
            e1: c.e1,
            e2: c.e2,
            theta0: a.th0,
            span: a.span,
        }
    };
    // Link into loops and apply Gauss–Bonnet per loop.
    let mut used = vec![false; arcs.len()];
    let mut loops: Vec<Vec<Arc>> = Vec::new();
    let mut loop_area: Vec<f64> = Vec::new();
    let tangent = |ci: usize, z: &Vec3| {
        let c = &circles[ci];
        let tv = cross(&sub(z, &c.cc), &hs[c.hs].m);
        scale(&tv, 1.0 / norm(&tv))
    };
    for s in 0..arcs.len() {
        if used[s] {
            continue;
        }
        let mut lp = vec![s];
        used[s] = true;
        let mut cur = s;
        while let Some(end) = arcs[cur].end {
            let next = (0..arcs.len())
                .find(|&j| arcs[j].start == Some(end) && arcs[j].circle != arcs[cur].circle)
                .or_else(|| (0..arcs.len()).find(|&j| arcs[j].start == Some(end)));
            match next {
                Some(j) if j == s => break,
                Some(j) if !used[j] => {
                    used[j] = true;
                    lp.push(j);
                    cur = j;
                }
                _ => {
                    return Err(Error::Numerical(format!(
                        "cell {}: sphere boundary arcs do not close (degenerate configuration)",
                        cell.id
                    )))
                }
            }
        }
        let mut a = TAU;
        for (k, &ai) in lp.iter().enumerate() {
            let arc = &arcs[ai];
            a -= arc.span * (-circles[arc.circle].delta / rho);
            if let Some(end) = arc.end {
                let nx = &arcs[lp[(k + 1) % lp.len()]];
                let z = pts
                    .iter()
                    .find(|p| p.0 == end)
                    .map(|p| p.1)
                    .unwrap_or([0.0; 3]);
                let tin = tangent(arc.circle, &z);
                let tout = tangent(nx.circle, &z);
                let nrm = scale(&z, 1.0 / norm(&z));
                let psi = dot(&nrm, &cross(&tin, &tout)).atan2(dot(&tin, &tout));
                a -= psi;
            }
        }
        loops.push(lp.iter().map(|&i| to_arc(&arcs[i])).collect());
        loop_area.push(a);
    }
    let m = loops.len();
    let comps = if m == 1 {
        1
    } else {
        components(&loops, sphere)
    };
    let omega = loop_area.iter().sum::<f64>() - 4.0 * PI * (m - comps) as f64;
    Ok(Some(make(loops, omega)))
}

/// Whether the point `q` (on the sphere) lies to the left of loop `lp`.
fn left_of(lp: &[Arc], q: &Vec3, sphere: &Sphere) -> bool {
    let qh = {
        let z = sub(q, &sphere.c);
        scale(&z, 1.0 / norm(&z))
    };
    let (b1, b2) = basis(&qh);
    let mut poly: Vec<[f64; 2]> = Vec::new();
    for a in lp {
        let n = ((a.span / TAU) * 256.0).ceil().max(8.0) as usize;
        let pl = a.polyline(n);
        for p in &pl[..n] {
            let y = scale(&sub(p, &sphere.c), 1.0 / sphere.r);
            let yq = dot(&y, &qh);
            let w = sub(&y, &scale(&qh, yq));
            let s = 1.0 / (1.0 + yq);
            poly.push([dot(&w, &b1) * s, dot(&w, &b2) * s]);
        }
    }
    let area = super::polygon::area2d(&poly);
    let n = poly.len();
    let mut wind = 0.0;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        wind += (a[0] * b[1] - a[1] * b[0]).atan2(a[0] * b[0] + a[1] * b[1]);
    }
    let encloses = (wind / TAU).round() != 0.0;
    if area > 0.0 {
        encloses
    } else {
        !encloses
    }
}

/// Number of connected components of a region with several boundary loops.
fn components(loops: &[Vec<Arc>], sphere: &Sphere) -> usize {
    let m = loops.len();
    let mut parent: Vec<usize> = (0..m).collect();
    fn find(p: &mut [usize], x: usize) -> usize {
        let mut r = x;
        while p[r] != r {
            r = p[r];
        }
        r
    }
    let start = |l: &Vec<Arc>| l[0].point(l[0].theta0 - 0.5 * l[0].span);
    for i in 0..m {
        for j in i + 1..m {
            if left_of(&loops[i], &start(&loops[j]), sphere)
                && left_of(&loops[j], &start(&loops[i]), sphere)
            {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    (0..m).filter(|&i| find(&mut parent, i) == i).count()
}

/// Checks spheres against the domain: inside the analysis box (walls, amplify guard), or with a
/// diameter below the smallest period (periodic).
///
/// # Errors
/// A sphere that does not satisfy the check.
pub fn check_spheres(t: &Tessellation, spheres: &[Sphere]) -> Result<()> {
    let b = super::plane::analysis_box(t);
    for (i, s) in spheres.iter().enumerate() {
        Sphere::new(s.c, s.r)?;
        if t.domain().periodic {
            let p = t.domain().period();
            if 2.0 * s.r >= p[0].min(p[1]).min(p[2]) {
                return Err(Error::param(
                    "sphere",
                    format!(
                        "sphere {i}: diameter {} not below the smallest period",
                        2.0 * s.r
                    ),
                ));
            }
        } else if (0..3).any(|k| s.c[k] - s.r < b.lo[k] || s.c[k] + s.r > b.hi[k]) {
            return Err(Error::param(
                "sphere",
                format!(
                    "sphere {i} (centre {:?}, radius {}) is not inside the domain box",
                    s.c, s.r
                ),
            ));
        }
    }
    Ok(())
}

/// The regions of all spheres in one cell (all periodic images meeting each sphere).
///
/// # Errors
/// As [`sphere_cell`].
pub fn sphere_cell_all(
    t: &Tessellation,
    cell: &Cell,
    spheres: &[Sphere],
) -> Result<Vec<SphereRegion>> {
    let r = cell_radius(cell);
    let per = t.domain().period();
    let periodic = t.domain().periodic;
    let mut out = Vec::new();
    for (i, s) in spheres.iter().enumerate() {
        let mut c = s.c;
        if periodic {
            // Wrap the centre into the box.
            let b = &t.domain().bounds;
            for k in 0..3 {
                c[k] = b.lo[k] + (c[k] - b.lo[k]).rem_euclid(per[k]);
            }
        }
        let sp = Sphere { c, r: s.r };
        let range = if periodic { -1..=1 } else { 0..=0 };
        for sx in range.clone() {
            for sy in range.clone() {
                for sz in range.clone() {
                    let sh = [sx, sy, sz];
                    let o: Vec3 = std::array::from_fn(|k| cell.seed[k] + sh[k] as f64 * per[k]);
                    let dcen = norm(&sub(&o, &sp.c));
                    let slack = 1e-9 * (r + sp.r + dcen);
                    if dcen > r + sp.r + slack || dcen + r < sp.r - slack {
                        continue;
                    }
                    if let Some(mut reg) = sphere_cell(t, cell, &sp, sh)? {
                        reg.sphere = i;
                        out.push(reg);
                    }
                }
            }
        }
    }
    Ok(out)
}

/// Streams the sphere regions of all cells (all seeds, also those in an amplify guard), one cell
/// at a time.
///
/// # Errors
/// An invalid sphere (see [`check_spheres`]), errors of the cells or of the sink.
pub fn visit_sphere_sections<S>(
    t: &Tessellation,
    spheres: &[Sphere],
    order: Order,
    mut sink: S,
) -> Result<()>
where
    S: FnMut(Vec<SphereRegion>) -> Result<()>,
{
    check_spheres(t, spheres)?;
    // Cells whose certified ball meets no sphere (image) are not finished: they give no region.
    t.visit_where(
        &Selection::SeedsIn(t.domain().bounds),
        order,
        |seed, r| spheres_may_meet(t, seed, r, spheres),
        |c| sphere_cell_all(t, c, spheres),
        |r| match r {
            Some(r) => sink(r?),
            None => sink(Vec::new()),
        },
    )
}

/// Whether a cell with seed `seed`, all of whose points lie within `r` of it, may meet one of
/// `spheres`: the image tests of [`sphere_cell_all`] with `r` in place of the radius of the
/// cell's vertices (a `false` when `r` bounds that radius means no region).
pub fn spheres_may_meet(t: &Tessellation, seed: &Vec3, r: f64, spheres: &[Sphere]) -> bool {
    let per = t.domain().period();
    let periodic = t.domain().periodic;
    let b = &t.domain().bounds;
    for s in spheres {
        let mut c = s.c;
        if periodic {
            for k in 0..3 {
                c[k] = b.lo[k] + (c[k] - b.lo[k]).rem_euclid(per[k]);
            }
        }
        let range = if periodic { -1..=1 } else { 0..=0 };
        for sx in range.clone() {
            for sy in range.clone() {
                for sz in range.clone() {
                    let sh = [sx, sy, sz];
                    let o: Vec3 = std::array::from_fn(|k| seed[k] + sh[k] as f64 * per[k]);
                    let dcen = norm(&sub(&o, &c));
                    let slack = 1e-9 * (r + s.r + dcen);
                    if !(dcen > r + s.r + slack || dcen + r < s.r - slack) {
                        return true;
                    }
                }
            }
        }
    }
    false
}

/// All sphere regions, in cell-id order.
///
/// # Errors
/// As [`visit_sphere_sections`].
pub fn section_spheres(t: &Tessellation, spheres: &[Sphere]) -> Result<Vec<SphereRegion>> {
    let mut out = Vec::new();
    visit_sphere_sections(t, spheres, Order::Id, |v| {
        out.extend(v);
        Ok(())
    })?;
    Ok(out)
}
