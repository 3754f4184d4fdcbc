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
