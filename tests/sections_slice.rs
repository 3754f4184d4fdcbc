//! Wedges and survey slices: exact wedge clipping of face polygons, exact point tests, slice
//! areas against closed forms, presets.

use std::f64::consts::PI;
use vorocosm::prelude::*;
use vorocosm::sections::plane::Plane;
use vorocosm::sections::slice::{
    preset_2dfgrs, preset_cfa2, slice_face_pieces, visit_slice, Slice,
};
use vorocosm::sections::wedge::{wedge_face_pieces, Wedge};

fn area(v: &[[f64; 3]]) -> f64 {
    let n = vorocosm::geom::polygon_area_vector(v);
    vorocosm::geom::norm(&n)
}

/// Plain f64 Sutherland–Hodgman clipping of a 3D polygon by `n·x > d` (reference for generic
/// inputs, where f64 signs are reliable).
fn clip_f64(poly: &[[f64; 3]], pl: &Plane) -> Vec<[f64; 3]> {
    let f = |p: &[f64; 3]| pl.n[0] * p[0] + pl.n[1] * p[1] + pl.n[2] * p[2] - pl.d;
    let mut out = Vec::new();
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let (fa, fb) = (f(&a), f(&b));
        if fa > 0.0 {
            out.push(a);
        }
        if (fa > 0.0) != (fb > 0.0) {
            let t = fa / (fa - fb);
            out.push(std::array::from_fn(|k| a[k] + t * (b[k] - a[k])));
        }
    }
    if out.len() < 3 {
        out.clear();
    }
    out
}

#[test]
fn wedge_pieces_agree_with_plain_clipping() {
    let d = Domain::cube(1.0);
    let t = Tessellation::new(SeedSet::poisson(300, &d.bounds, 4).unwrap(), d).unwrap();
    let w = Wedge::about_axis(
        [0.43, 0.51, 0.5],
        [0.1, 0.2, 1.0],
        [1.0, 0.0, 0.0],
        0.3,
        0.3 + 75f64.to_radians(),
    )
    .unwrap();
    let mut n_cut = 0;
    let mut total = 0.0;
    for c in t.cells() {
        let c = c.unwrap();
        let pieces = wedge_face_pieces(&t, &c, &w).unwrap();
        for f in 0..c.n_faces() {
            let poly: Vec<[f64; 3]> = c
                .face_vertices(f)
                .iter()
                .map(|&k| c.vertices[k as usize])
                .collect();
            let r = clip_f64(&clip_f64(&poly, &w.planes[0]), &w.planes[1]);
            let want = if r.is_empty() { 0.0 } else { area(&r) };
            let got: f64 = pieces.iter().filter(|p| p.face == f).map(|p| p.area).sum();
            assert!(
                (got - want).abs() < 1e-12,
                "cell {} face {f}: {got} vs {want}",
                c.id
            );
            if pieces.iter().any(|p| p.face == f && !p.whole) {
                n_cut += 1;
            }
            total += got;
        }
    }
    assert!(n_cut > 20 && total > 1.0);
}

#[test]
fn wedge_along_lattice_faces() {
    // Quadrant x > 1/2, y > 1/2 of a 4³ cubic lattice: the wedge planes contain faces, which
    // are outside (points on a plane are outside); 16 cubes keep 80 faces of area 1/16.
    let d = Domain::cube(1.0);
    let t = Tessellation::new(SeedSet::lattice(Lattice::Sc, 4, &d.bounds).unwrap(), d).unwrap();
    let w = Wedge::new(Plane::axis(0, 0.5).unwrap(), Plane::axis(1, 0.5).unwrap());
    let mut total = 0.0;
    let mut faces = 0;
    for c in t.cells() {
        let c = c.unwrap();
        for p in wedge_face_pieces(&t, &c, &w).unwrap() {
            total += p.area;
            faces += 1;
            assert!((p.area - 1.0 / 16.0).abs() < 1e-15);
        }
    }
    assert_eq!(faces, 80);
    assert!((total - 5.0).abs() < 1e-13);
}

#[test]
fn slice_point_tests_are_exact_and_match_spherical_coordinates() {
    let o = [0.5, 0.5, 0.5];
    let s = Slice::equatorial(o, 10.0, 75.0, 3.0, (0.05, 0.45)).unwrap();
    // ΔZ = ρ tan(α/2): just inside / just outside.
    let rho = 0.3;
    let dz = s.half_thickness(rho);
    assert!((dz - rho * (1.5f64).to_radians().tan()).abs() < 1e-17);
    let dir = 10f64.to_radians();
    let p = |z: f64| [o[0] + rho * dir.cos(), o[1] + rho * dir.sin(), o[2] + z];
    assert!(s.contains(&p(0.999 * dz)));
    assert!(s.contains(&p(-0.999 * dz)));
    assert!(!s.contains(&p(1.001 * dz)));
    assert!(!s.contains(&p(-1.001 * dz)));
    // Random points: agree with f64 spherical coordinates away from the boundaries.
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_pcg::Pcg64::seed_from_u64(1);
    let mut n_in = 0;
    for _ in 0..20000 {
        let q: [f64; 3] = std::array::from_fn(|_| rng.random::<f64>());
        let r: [f64; 3] = std::array::from_fn(|k| q[k] - o[k]);
        let dist = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        let ra = r[1].atan2(r[0]);
        let dec = (r[2] / dist).asin();
        let margin = 1e-9;
        let in_ra = ra > s.ra_min + margin && ra < s.ra_max - margin;
        let out_ra = ra < s.ra_min - margin || ra > s.ra_max + margin;
        let in_dec = dec > s.dec_min + margin && dec < s.dec_max - margin;
        let out_dec = dec < s.dec_min - margin || dec > s.dec_max + margin;
        let in_r = dist > s.r_min + margin && dist < s.r_max - margin;
        let out_r = dist < s.r_min - margin || dist > s.r_max + margin;
        if in_ra && in_dec && in_r {
            assert!(s.contains(&q));
            n_in += 1;
        } else if out_ra || out_dec || out_r {
            assert!(!s.contains(&q));
        }
    }
    assert!(n_in > 10);
}

#[test]
fn slice_area_on_a_face_perpendicular_to_the_line_of_sight() {
    // Seeds (0,0,0) and (1,0,0): the face x = 1/2, |y|, |z| ≤ 1. Observer at the origin,
    // RA ±37.5°, Dec ±1.5°: on the face |y| < Y = tan(37.5°)/2 and |z| ≤ √(1/4 + y²) tan(1.5°),
    // area = 2 tan(1.5°) ∫_{−Y}^{Y} √(a² + y²) dy, a = 1/2.
    let d = Domain::walls([-1.0, -1.0, -1.0], [2.0, 1.0, 1.0]);
    let t = Tessellation::new(SeedSet::new(vec![[0.0; 3], [1.0, 0.0, 0.0]]), d).unwrap();
    let s = Slice::equatorial([0.0; 3], 0.0, 75.0, 3.0, (0.0, 10.0)).unwrap();
    let a = 0.5f64;
    let y = 0.5 * 37.5f64.to_radians().tan();
    let prim =
        |y: f64| 0.5 * (y * (a * a + y * y).sqrt() + a * a * (y + (a * a + y * y).sqrt()).ln());
    let want = 2.0 * 1.5f64.to_radians().tan() * (prim(y) - prim(-y));
    let c = t.cell(0).unwrap();
    let pieces = slice_face_pieces(&t, &c, &s, 2e-4, 1e-2).unwrap();
    let p = pieces.iter().find(|p| p.neighbor == 1).unwrap();
    assert!(
        p.area_error < 0.02 * want,
        "error bound {} vs {want}",
        p.area_error
    );
    assert!(
        (p.area - want).abs() <= p.area_error,
        "{} vs {want} ± {}",
        p.area,
        p.area_error
    );
}

#[test]
fn slice_area_on_the_equatorial_plane_is_a_sector() {
    // Seeds (0,0,±1/2): the face z = 0 contains the observer's equator, entirely inside the
    // Dec band; its part in the slice is the sector of radius 0.9 and opening 75°.
    let d = Domain::walls([-1.0; 3], [1.0; 3]);
    let t = Tessellation::new(SeedSet::new(vec![[0.0, 0.0, -0.5], [0.0, 0.0, 0.5]]), d).unwrap();
    let s = Slice::equatorial([0.0; 3], 0.0, 75.0, 3.0, (0.0, 0.9)).unwrap();
    let want = 0.5 * 75f64.to_radians() * 0.81;
    let mut got = (0.0, 0.0);
    visit_slice(&t, &s, 2e-4, 2e-2, Order::Id, |v| {
        for p in v {
            if p.neighbor >= 0 {
                got.0 += p.area;
                got.1 += p.area_error;
            }
        }
        Ok(())
    })
    .unwrap();
    assert!(got.1 < 0.01 * want);
    assert!(
        (got.0 - want).abs() <= got.1,
        "{} vs {want} ± {}",
        got.0,
        got.1
    );
}

#[test]
fn presets() {
    let o = [0.5; 3];
    let [a, b] = preset_2dfgrs(o, 0.5).unwrap();
    for s in [a, b] {
        assert!(((s.ra_max - s.ra_min).to_degrees() - 75.0).abs() < 1e-12);
        assert!(((s.dec_max - s.dec_min).to_degrees() - 3.0).abs() < 1e-12);
    }
    assert!((b.ra_min - a.ra_min - PI).abs() < 1e-15);
    let c = preset_cfa2(o, 0.5).unwrap();
    assert!(((c.ra_max - c.ra_min).to_degrees() - 130.0).abs() < 1e-12);
    assert!(((c.dec_max - c.dec_min).to_degrees() - 6.0).abs() < 1e-12);
    assert!(Slice::equatorial(o, 0.0, 200.0, 3.0, (0.0, 1.0)).is_err());
    assert!(Slice::equatorial(o, 0.0, 75.0, 3.0, (1.0, 0.5)).is_err());
}
