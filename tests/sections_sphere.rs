//! Sphere sections: solid angles tile 4π, closed forms on lattices (octants, caps, a cube with
//! six holes, two caps of a rod).

use std::f64::consts::PI;
use vorocosm::prelude::*;
use vorocosm::sections::sphere::{section_spheres, Sphere};

fn total(regs: &[vorocosm::sections::sphere::SphereRegion], i: usize) -> f64 {
    regs.iter()
        .filter(|r| r.sphere == i)
        .map(|r| r.solid_angle)
        .sum()
}

#[test]
fn poisson_solid_angles_sum_to_four_pi() {
    let d = Domain::cube(1.0);
    let t = Tessellation::new(SeedSet::poisson(400, &d.bounds, 17).unwrap(), d).unwrap();
    let spheres = vec![
        Sphere::new([0.5, 0.5, 0.5], 0.3).unwrap(),
        Sphere::new([0.31, 0.62, 0.44], 0.05).unwrap(),
        Sphere::new([0.5, 0.45, 0.52], 0.45).unwrap(),
        Sphere::new([0.2, 0.2, 0.7], 0.17).unwrap(),
    ];
    let regs = section_spheres(&t, &spheres).unwrap();
    for (i, s) in spheres.iter().enumerate() {
        let om = total(&regs, i);
        assert!((om - 4.0 * PI).abs() < 1e-10, "sphere {i}: {om}");
        let a: f64 = regs.iter().filter(|r| r.sphere == i).map(|r| r.area).sum();
        assert!((a - 4.0 * PI * s.r * s.r).abs() < 1e-10 * s.r * s.r);
        for r in regs.iter().filter(|r| r.sphere == i) {
            assert!(r.solid_angle > 0.0 && r.solid_angle <= 4.0 * PI + 1e-12);
            // Arc endpoints lie on the sphere and loops close.
            for l in &r.loops {
                for k in 0..l.len() {
                    let a = &l[k];
                    let b = &l[(k + 1) % l.len()];
                    let pe = a.point(a.theta0 - a.span);
                    let ps = b.point(b.theta0);
                    let dd: f64 = (0..3).map(|j| (pe[j] - ps[j]).powi(2)).sum::<f64>().sqrt();
                    assert!(dd < 1e-12, "loop does not close: {dd}");
                    let rr: f64 = (0..3).map(|j| (pe[j] - s.c[j]).powi(2)).sum::<f64>().sqrt();
                    assert!((rr - s.r).abs() < 1e-12);
                }
            }
        }
    }
}

#[test]
fn periodic_sphere_across_the_box_boundary() {
    let d = Domain::periodic([0.0; 3], [1.0; 3]);
    let t = Tessellation::new(SeedSet::poisson(300, &d.bounds, 2).unwrap(), d).unwrap();
    let spheres = vec![
        Sphere::new([0.03, 0.97, 0.5], 0.2).unwrap(),
        Sphere::new([1.02, -0.1, 0.0], 0.3).unwrap(),
    ];
    let regs = section_spheres(&t, &spheres).unwrap();
    for i in 0..2 {
        assert!((total(&regs, i) - 4.0 * PI).abs() < 1e-10);
    }
}

#[test]
fn sphere_inside_one_cell_is_one_region() {
    let d = Domain::cube(1.0);
    let t = Tessellation::new(SeedSet::poisson(100, &d.bounds, 5).unwrap(), d).unwrap();
    let mut done = 0;
    for c in t.cells() {
        let c = c.unwrap();
        if c.touches_wall {
            continue;
        }
        // Distance from the seed to its nearest face: half the nearest neighbour distance.
        let dmin = c
            .faces
            .iter()
            .map(|f| {
                let q = t.seed(f.neighbor as u32);
                0.5 * (0..3)
                    .map(|k| (q[k] - c.seed[k]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .fold(f64::INFINITY, f64::min);
        let s = Sphere::new(c.seed, 0.5 * dmin).unwrap();
        let regs = section_spheres(&t, &[s]).unwrap();
        assert_eq!(regs.len(), 1);
        assert_eq!(regs[0].cell, c.id);
        assert_eq!(regs[0].solid_angle, 4.0 * PI);
        assert_eq!(regs[0].n_arcs(), 0);
        done += 1;
        if done == 5 {
            break;
        }
    }
    assert_eq!(done, 5);
}

#[test]
fn cubic_lattice_closed_forms() {
    let d = Domain::cube(1.0);
    let k = 4;
    let h = 0.25;
    let t = Tessellation::new(SeedSet::lattice(Lattice::Sc, k, &d.bounds).unwrap(), d).unwrap();
    let cases: Vec<(Sphere, Vec<f64>)> = vec![
        // At a lattice vertex: 8 octants.
        (Sphere::new([0.5; 3], 0.3 * h).unwrap(), vec![PI / 2.0; 8]),
        // At a face centre: two hemispheres.
        (
            Sphere::new([0.625, 0.625, 0.5], 0.3 * h).unwrap(),
            vec![2.0 * PI; 2],
        ),
        // At an edge midpoint: four quarters.
        (
            Sphere::new([0.5, 0.5, 0.625], 0.3 * h).unwrap(),
            vec![PI; 4],
        ),
        // A cap: centre 0.4h from the seed towards x, radius 0.2h: δ = 0.1h, cap 2π(1 − δ/R).
        (
            Sphere::new([0.625 + 0.1, 0.625, 0.625], 0.2 * h).unwrap(),
            vec![3.0 * PI, PI],
        ),
        // Radius 0.6h about a seed: the cube keeps the sphere minus six caps (one component,
        // six loops): 4π − 12π(1 − 5/6) = 2π; each neighbour gets a cap of π/3.
        (
            Sphere::new([0.625; 3], 0.6 * h).unwrap(),
            vec![
                2.0 * PI,
                PI / 3.0,
                PI / 3.0,
                PI / 3.0,
                PI / 3.0,
                PI / 3.0,
                PI / 3.0,
            ],
        ),
    ];
    for (ci, (s, want)) in cases.iter().enumerate() {
        let regs = section_spheres(&t, &[*s]).unwrap();
        let mut got: Vec<f64> = regs.iter().map(|r| r.solid_angle).collect();
        got.sort_by(|a, b| b.total_cmp(a));
        let mut w = want.clone();
        w.sort_by(|a, b| b.total_cmp(a));
        assert_eq!(got.len(), w.len(), "case {ci}: {got:?}");
        for (g, e) in got.iter().zip(&w) {
            assert!((g - e).abs() < 1e-12, "case {ci}: {g} vs {e}");
        }
    }
}

#[test]
fn rod_cell_gives_two_caps() {
    // Cells 1 × 1 × 10 (cubic lattice in a stretched box); a sphere of radius 2 about the centre
    // of the middle rod meets the rod in two disjoint square caps.
    let d = Domain::walls([0.0; 3], [5.0, 5.0, 50.0]);
    let t = Tessellation::new(SeedSet::lattice(Lattice::Sc, 5, &d.bounds).unwrap(), d).unwrap();
    let s = Sphere::new([2.5, 2.5, 25.0], 2.0).unwrap();
    let regs = section_spheres(&t, &[s]).unwrap();
    assert!((total(&regs, 0) - 4.0 * PI).abs() < 1e-10);
    let mid = regs
        .iter()
        .find(|r| {
            let p = t.seed(r.cell);
            p[0] == 2.5 && p[1] == 2.5 && p[2] == 25.0
        })
        .unwrap();
    assert_eq!(mid.loops.len(), 2);
    // Independent value: Ω = 2 ∫∫_{|x|,|y| ≤ 1/2} R / (R √(R² − x² − y²)) dx dy / R... i.e.
    // area / R² with area = 2 ∫∫ R / √(R² − x² − y²) dx dy (midpoint rule, smooth integrand).
    let (r, a, n) = (2.0f64, 0.5f64, 2000usize);
    let hq = 2.0 * a / n as f64;
    let mut sum = 0.0;
    for i in 0..n {
        let x = -a + (i as f64 + 0.5) * hq;
        for j in 0..n {
            let y = -a + (j as f64 + 0.5) * hq;
            sum += r / (r * r - x * x - y * y).sqrt();
        }
    }
    let omega = 2.0 * sum * hq * hq / (r * r);
    assert!(
        (mid.solid_angle - omega).abs() < 1e-6 * omega,
        "{} vs {omega}",
        mid.solid_angle
    );
}

#[test]
fn lonlat_polylines_and_bad_spheres() {
    let d = Domain::cube(1.0);
    let t = Tessellation::new(SeedSet::poisson(100, &d.bounds, 9).unwrap(), d).unwrap();
    let s = Sphere::new([0.5; 3], 0.2).unwrap();
    let regs = section_spheres(&t, &[s]).unwrap();
    for r in &regs {
        let pl = r.arcs_lonlat(&s, 64);
        assert_eq!(pl.len(), r.n_arcs());
        for p in pl.iter().flatten() {
            assert!(p.0.abs() <= PI && p.1.abs() <= PI / 2.0);
        }
    }
    use vorocosm::sections::sphere::hammer_aitoff;
    let (x, y) = hammer_aitoff(0.0, PI / 2.0);
    assert!(x.abs() < 1e-15 && (y - 2f64.sqrt()).abs() < 1e-15);
    for r in &regs {
        for p in r.arcs_lonlat(&s, 32).iter().flatten() {
            let (x, y) = hammer_aitoff(p.0, p.1);
            assert!(x * x / 8.0 + y * y / 2.0 <= 1.0 + 1e-12);
        }
    }
    assert!(Sphere::new([0.5; 3], 0.0).is_err());
    assert!(section_spheres(&t, &[Sphere::new([0.9, 0.5, 0.5], 0.2).unwrap()]).is_err());
}

// ---------------------------------------------------------------------------------------------
// Exact topology on degenerate configurations (issue 11, part 4).

mod sphere_old;
use vorocosm::sections::sphere::{sphere_cell_all, Arc, SphereRegion};

type V3 = [f64; 3];

fn d3(a: &V3, b: &V3) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// A user coordinate on `axis` whose image in the tessellation's frame is exactly `x` (the
/// frame map rounds once; a nearby double maps exactly, unless the map skips `x`).
fn user_coord(t: &Tessellation, axis: usize, x: f64) -> Option<f64> {
    let fr = t.frame();
    let u0 = fr.origin()[axis] + fr.scale() * x;
    let mut u = u0;
    for _ in 0..8 {
        u = u.next_down();
    }
    (0..17).find_map(|_| {
        let r = (fr.coord_to_frame(axis, u) == x).then_some(u);
        u = u.next_up();
        r
    })
}

/// A user point mapping exactly to frame point `x` or to a translate of it by `step` frame
/// units (one lattice cell) on some axes, with the translation used.
fn user_point(t: &Tessellation, x: V3, step: f64) -> (V3, V3) {
    for o in 0..27 {
        let d = [
            (o % 3) as f64 - 1.0,
            ((o / 3) % 3) as f64 - 1.0,
            (o / 9) as f64 - 1.0,
        ];
        let d = [d[0] * step, d[1] * step, d[2] * step];
        let y = [x[0] + d[0], x[1] + d[1], x[2] + d[2]];
        if let (Some(a), Some(b), Some(c)) = (
            user_coord(t, 0, y[0]),
            user_coord(t, 1, y[1]),
            user_coord(t, 2, y[2]),
        ) {
            return ([a, b, c], y);
        }
    }
    panic!("no user point maps to {x:?} or a lattice translate");
}

/// A user length mapping exactly to frame length `l`, if any double does.
fn user_length(t: &Tessellation, l: f64) -> Option<f64> {
    let fr = t.frame();
    let mut u = fr.scale() * l;
    for _ in 0..8 {
        u = u.next_down();
    }
    (0..17).find_map(|_| {
        let r = (fr.length_to_frame(u) == l).then_some(u);
        u = u.next_up();
        r
    })
}

/// Gauss–Bonnet from a loop's arcs (an independent use of the arc geometry):
/// `2π − Σ ψ − Σ span·cos β'`, with `ψ ∈ [0, π]` the turning at each corner.
fn gauss_bonnet(lp: &[Arc], s: &Sphere) -> f64 {
    let mut a = 2.0 * PI;
    for (k, arc) in lp.iter().enumerate() {
        let delta = (0..3)
            .map(|j| arc.axis[j] * (arc.center[j] - s.c[j]))
            .sum::<f64>();
        a -= arc.span * (-delta / s.r);
        if lp.len() == 1 && arc.span == 2.0 * PI {
            continue;
        }
        let nx = &lp[(k + 1) % lp.len()];
        let z = arc.point(arc.theta0 - arc.span);
        let tangent = |ar: &Arc| {
            let w: V3 = std::array::from_fn(|j| z[j] - ar.center[j]);
            let t = [
                w[1] * ar.axis[2] - w[2] * ar.axis[1],
                w[2] * ar.axis[0] - w[0] * ar.axis[2],
                w[0] * ar.axis[1] - w[1] * ar.axis[0],
            ];
            let l = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
            [t[0] / l, t[1] / l, t[2] / l]
        };
        let (ti, to) = (tangent(arc), tangent(nx));
        let nr: V3 = std::array::from_fn(|j| (z[j] - s.c[j]) / s.r);
        let cr = [
            ti[1] * to[2] - ti[2] * to[1],
            ti[2] * to[0] - ti[0] * to[2],
            ti[0] * to[1] - ti[1] * to[0],
        ];
        let sn = (nr[0] * cr[0] + nr[1] * cr[1] + nr[2] * cr[2]).max(0.0);
        a -= sn.atan2(ti[0] * to[0] + ti[1] * to[1] + ti[2] * to[2]);
    }
    a
}

/// The invariants of a complete sphere section: ΣΩ = 4π, the areas, every arc's end points on
/// the sphere and loops closed, every arc on a face between cells has its twin (reversed) in
/// the region of the cell across, and single-loop regions agree with Gauss–Bonnet.
fn check_tiling(t: &Tessellation, regs: &[SphereRegion], s: &Sphere, tag: &str) {
    let om: f64 = regs.iter().map(|r| r.solid_angle).sum();
    assert!((om - 4.0 * PI).abs() < 1e-10, "{tag}: ΣΩ = {om}");
    let tol = 1e-9 * s.r;
    let per = t.domain().period();
    for r in regs {
        assert!(r.solid_angle >= 0.0 && r.solid_angle <= 4.0 * PI);
        for l in &r.loops {
            for k in 0..l.len() {
                let (a, b) = (&l[k], &l[(k + 1) % l.len()]);
                let pe = a.point(a.theta0 - a.span);
                assert!(d3(&pe, &b.point(b.theta0)) < tol, "{tag}: loop open");
                assert!((d3(&pe, &s.c) - s.r).abs() < tol, "{tag}: off the sphere");
            }
            // Its twin: the cell across, reversed, same end points.
            for a in l {
                let (nb, sh) = a.face;
                assert!(nb >= 0, "{tag}: an arc on a wall");
                let img: [i32; 3] = std::array::from_fn(|j| r.shift[j] + sh[j]);
                let back: [i32; 3] = std::array::from_fn(|j| -sh[j]);
                let (ps, pe) = (a.point(a.theta0), a.point(a.theta0 - a.span));
                let whole = l.len() == 1 && a.span == 2.0 * PI;
                let twins = regs
                    .iter()
                    .filter(|q| q.cell == nb as u32 && q.shift == img)
                    .flat_map(|q| q.loops.iter().flatten())
                    .filter(|b| {
                        b.face == (r.cell as i64, back)
                            && (b.span - a.span).abs() < 1e-9
                            && (whole && d3(&b.center, &a.center) < tol
                                || d3(&b.point(b.theta0), &pe) < tol
                                    && d3(&b.point(b.theta0 - b.span), &ps) < tol)
                    })
                    .count();
                assert_eq!(
                    twins, 1,
                    "{tag}: arc of cell {} on face {:?}",
                    r.cell, a.face
                );
            }
        }
        if r.loops.len() == 1 {
            let gb = gauss_bonnet(&r.loops[0], s);
            assert!(
                (gb - r.solid_angle).abs() < 1e-9,
                "{tag}: cell {} Gauss–Bonnet {gb} vs {}",
                r.cell,
                r.solid_angle
            );
        }
    }
    let _ = per;
}

fn sorted_omegas(regs: &[SphereRegion]) -> Vec<f64> {
    let mut v: Vec<f64> = regs.iter().map(|r| r.solid_angle).collect();
    v.sort_by(|a, b| b.total_cmp(a));
    v
}

fn assert_omegas(regs: &[SphereRegion], want: &[f64], tag: &str) {
    let got = sorted_omegas(regs);
    let mut w = want.to_vec();
    w.sort_by(|a, b| b.total_cmp(a));
    assert_eq!(got.len(), w.len(), "{tag}: {got:?} vs {w:?}");
    for (g, e) in got.iter().zip(&w) {
        assert!((g - e).abs() < 1e-11, "{tag}: {got:?} vs {w:?}");
    }
}

/// Spheres exactly through lattice vertices, tangent to faces, centred on seeds, vertices and
/// face centres — SC, BCC, FCC, K = 4 (binary) and 6 (not), three sides, walls and periodic —
/// close, tile 4π with twinned arcs, and give the closed forms.
#[test]
fn degenerate_lattice_spheres_close_and_tile() {
    // Side 4K: every lattice number is a user number (an exact power-of-two frame); side 1 with
    // K = 6: the frame map rounds (frame unit 1/24).
    degenerate_sweep(&[(4, 16.0), (6, 1.0)]);
}

#[test]
#[ignore = "heavy: cargo test --release --test sections_sphere -- --ignored"]
fn degenerate_lattice_spheres_all_scales() {
    let mut cfg = Vec::new();
    for k in [4usize, 6] {
        for side in [4.0 * k as f64, 1e-3, 1.0, 1e3] {
            cfg.push((k, side));
        }
    }
    degenerate_sweep(&cfg);
}

fn degenerate_sweep(cfg: &[(usize, f64)]) {
    let (s3, pi) = (3f64.sqrt(), PI);
    let (mut exact, mut near) = (0usize, 0usize);
    for &(k, side) in cfg {
        {
            for periodic in [false, true] {
                let dom = if periodic {
                    Domain::periodic([0.0; 3], [side; 3])
                } else {
                    Domain::cube(side)
                };
                // Frame units per lattice cell: SC 2, BCC and FCC 4. Points near the middle.
                let mid = (k / 2) as f64;
                let cases: Vec<(Lattice, V3, f64, Vec<f64>, &str)> = vec![
                    // SC: seed at 2·mid+1; R = 1 (h/2) is tangent to the 6 faces at their centres.
                    (
                        Lattice::Sc,
                        [2.0 * mid + 1.0; 3],
                        1.0,
                        vec![4.0 * pi],
                        "sc tangent",
                    ),
                    // SC: at a vertex, R = 2 (h) passes through the 6 vertices at ±h: 8 octants.
                    (
                        Lattice::Sc,
                        [2.0 * mid; 3],
                        2.0,
                        vec![pi / 2.0; 8],
                        "sc vertex R=h",
                    ),
                    (
                        Lattice::Sc,
                        [2.0 * mid; 3],
                        0.5,
                        vec![pi / 2.0; 8],
                        "sc vertex",
                    ),
                    (
                        Lattice::Sc,
                        [2.0 * mid + 1.0, 2.0 * mid + 1.0, 2.0 * mid],
                        0.5,
                        vec![2.0 * pi; 2],
                        "sc face centre",
                    ),
                    // BCC: seed (4·mid+1)·(1,1,1); R = 2 (a/2) tangent to the 6 squares; the 8
                    // hexagons (distance √3) cut caps of 2π(1 − √3/2).
                    (
                        Lattice::Bcc,
                        [4.0 * mid + 1.0; 3],
                        2.0,
                        {
                            let cap = 2.0 * pi * (1.0 - s3 / 2.0);
                            let mut v = vec![cap; 8];
                            v.push(4.0 * pi - 8.0 * cap);
                            v
                        },
                        "bcc tangent",
                    ),
                    // BCC: a vertex (seed + (2, 1, 0)) is shared by 4 equivalent cells.
                    (
                        Lattice::Bcc,
                        [4.0 * mid + 3.0, 4.0 * mid + 2.0, 4.0 * mid + 1.0],
                        0.5,
                        vec![pi; 4],
                        "bcc vertex",
                    ),
                    // BCC: the centre of a square face (seed + (2, 0, 0)).
                    (
                        Lattice::Bcc,
                        [4.0 * mid + 3.0, 4.0 * mid + 1.0, 4.0 * mid + 1.0],
                        0.5,
                        vec![2.0 * pi; 2],
                        "bcc square centre",
                    ),
                    // FCC: seed (4·mid+1)·(1,1,1); R = 2 passes exactly through its 6 four-valent
                    // vertices: the 12 nearest cells get π/3 each, the seed's cell six
                    // infinitesimal regions (one region of six loops, Ω = 0).
                    (
                        Lattice::Fcc,
                        [4.0 * mid + 1.0; 3],
                        2.0,
                        {
                            let mut v = vec![pi / 3.0; 12];
                            v.push(0.0);
                            v
                        },
                        "fcc through vertices",
                    ),
                    // FCC: a 4-valent vertex (6 cells, 2π/3) and a 3-valent one (4 cells, π).
                    (
                        Lattice::Fcc,
                        [4.0 * mid + 3.0, 4.0 * mid + 1.0, 4.0 * mid + 1.0],
                        0.5,
                        vec![2.0 * pi / 3.0; 6],
                        "fcc 4-valent vertex",
                    ),
                    (
                        Lattice::Fcc,
                        [4.0 * mid + 2.0; 3],
                        0.5,
                        vec![pi; 4],
                        "fcc 3-valent vertex",
                    ),
                    // FCC: the centre of a rhombus (seed + (1, 1, 0)).
                    (
                        Lattice::Fcc,
                        [4.0 * mid + 2.0, 4.0 * mid + 2.0, 4.0 * mid + 1.0],
                        0.5,
                        vec![2.0 * pi; 2],
                        "fcc rhombus centre",
                    ),
                ];
                for (kind, c, r, want, name) in cases {
                    let t = Tessellation::lattice(kind, k, dom).unwrap();
                    let step = if kind == Lattice::Sc { 2.0 } else { 4.0 };
                    let (cu, _) = user_point(&t, c, step);
                    // The frame radius is posed exactly when some double maps onto it (always in
                    // the identity frame side = frame units); otherwise the sphere is only near
                    // the degeneracy (then the region count may differ by tiny regions).
                    let ru = user_length(&t, r);
                    let s = Sphere::new(cu, ru.unwrap_or(t.frame().scale() * r)).unwrap();
                    let tag = format!("{name} K={k} side {side} periodic {periodic}");
                    let regs = section_spheres(&t, &[s]).unwrap_or_else(|e| panic!("{tag}: {e}"));
                    check_tiling(&t, &regs, &s, &tag);
                    if ru.is_none() {
                        near += 1;
                        continue;
                    }
                    exact += 1;
                    assert_omegas(&regs, &want, &tag);
                    if name == "fcc through vertices" {
                        let z = regs.iter().find(|r| r.solid_angle < 1e-12).unwrap();
                        assert_eq!(z.loops.len(), 6, "{tag}");
                    }
                }
            }
        }
    }
    eprintln!("{exact} cases posed exactly, {near} only near the degeneracy");
    assert!(
        exact >= 3 * near && exact >= 40,
        "{exact} exact, {near} near"
    );
}

/// Random spheres in Poisson tessellations (walls and periodic): the exact-topology regions
/// agree with the old `f64` algorithm cell by cell wherever the old one succeeds.
#[test]
fn poisson_spheres_agree_with_the_old_algorithm() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_pcg::Pcg64::seed_from_u64(21);
    let mut compared = 0usize;
    for (periodic, n) in [(false, 300usize), (true, 250)] {
        let d = if periodic {
            Domain::periodic([0.0; 3], [1.0; 3])
        } else {
            Domain::cube(1.0)
        };
        let t = Tessellation::new(SeedSet::poisson(n, &d.bounds, 7).unwrap(), d).unwrap();
        let cells: Vec<Cell> = t.cells().map(|c| c.unwrap()).collect();
        for _ in 0..12 {
            let r = 0.03 + 0.2 * rng.random::<f64>();
            let c: V3 = std::array::from_fn(|_| r + (1.0 - 2.0 * r) * rng.random::<f64>());
            let s = Sphere::new(c, r).unwrap();
            let regs = section_spheres(&t, &[s]).unwrap();
            check_tiling(&t, &regs, &s, &format!("poisson {c:?} {r}"));
            for cell in &cells {
                let new = sphere_cell_all(&t, cell, &[s]).unwrap();
                let Ok(old) = sphere_old::sphere_cell_all_old(&t, cell, &[s]) else {
                    continue;
                };
                let key = |v: &SphereRegion| (v.shift, v.loops.len(), v.n_arcs());
                let mut a: Vec<_> = new.iter().map(|v| (key(v), v.solid_angle)).collect();
                let mut b: Vec<_> = old.iter().map(|v| (key(v), v.solid_angle)).collect();
                // The old code wrapped the centre into the box: compare image-free keys.
                a.iter_mut().for_each(|x| x.0 .0 = [0; 3]);
                b.iter_mut().for_each(|x| x.0 .0 = [0; 3]);
                a.sort_by(|x, y| x.0.cmp(&y.0).then(x.1.total_cmp(&y.1)));
                b.sort_by(|x, y| x.0.cmp(&y.0).then(x.1.total_cmp(&y.1)));
                assert_eq!(a.len(), b.len(), "cell {}", cell.id);
                for (x, y) in a.iter().zip(&b) {
                    assert_eq!(x.0, y.0, "cell {}", cell.id);
                    assert!(
                        (x.1 - y.1).abs() < 1e-9,
                        "cell {}: {} vs {}",
                        cell.id,
                        x.1,
                        y.1
                    );
                }
                compared += new.len();
            }
        }
    }
    assert!(compared > 500, "{compared}");
}

/// The old algorithm refused these (main: "sphere boundary arcs do not close"); the new one
/// tiles them. SC K = 4 in the unit cube, a sphere about a seed through the 8 corners of its
/// cube; FCC K = 4, radii h and h/2 about the centre of the box.
#[test]
fn old_refusals_now_tile() {
    let d = Domain::cube(1.0);
    for (kind, s) in [
        (
            Lattice::Sc,
            Sphere::new([0.625; 3], 3f64.sqrt() / 8.0).unwrap(),
        ),
        (Lattice::Fcc, Sphere::new([0.5; 3], 0.25).unwrap()),
        (Lattice::Fcc, Sphere::new([0.5; 3], 0.125).unwrap()),
    ] {
        // The coordinates main tessellated (binary numbers here, so also the exact lattice).
        let t = Tessellation::new(SeedSet::lattice(kind, 4, &d.bounds).unwrap(), d).unwrap();
        let refused = t
            .cells()
            .any(|c| sphere_old::sphere_cell_all_old(&t, &c.unwrap(), &[s]).is_err());
        assert!(
            refused,
            "{kind:?}: the old algorithm refused this configuration"
        );
        let regs = section_spheres(&t, &[s]).unwrap();
        check_tiling(&t, &regs, &s, &format!("{kind:?}"));
        let t = Tessellation::lattice(kind, 4, d).unwrap();
        let regs = section_spheres(&t, &[s]).unwrap();
        check_tiling(&t, &regs, &s, &format!("{kind:?} frame"));
    }
    let t = Tessellation::lattice(Lattice::Sc, 4, d).unwrap();
    let bad = Sphere::new([0.5; 3], 1e-14).unwrap();
    assert!(section_spheres(&t, &[bad]).is_err());
}
