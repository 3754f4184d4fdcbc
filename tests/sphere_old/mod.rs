//! The sphere-section algorithm of `vorocosm` before its exact rewrite (main @ 4ba4896,
//! `src/sections/sphere.rs`), kept verbatim as a test oracle: `f64` circle–circle
//! intersections, arcs kept by their midpoints, Gauss–Bonnet per loop and an `f64` winding
//! number for loop components. It refuses degenerate configurations ("arcs do not close") and
//! is only compared where it succeeds.
#![allow(dead_code)]

use std::f64::consts::{PI, TAU};
use vorocosm::cells::{Cell, GenKey, Tessellation};
use vorocosm::error::{Error, Result};
use vorocosm::geom::{add, cross, dot, norm, scale, sub, Vec3};
use vorocosm::sections::plane::{basis, cell_radius};
use vorocosm::sections::sphere::{Arc, Sphere, SphereRegion};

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
pub fn sphere_cell_old(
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
    let area = vorocosm::sections::polygon::area2d(&poly);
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

/// The regions of all spheres in one cell (old: the centre wrapped into the box).
pub fn sphere_cell_all_old(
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
                    if let Some(mut reg) = sphere_cell_old(t, cell, &sp, sh)? {
                        reg.sphere = i;
                        out.push(reg);
                    }
                }
            }
        }
    }
    Ok(out)
}
